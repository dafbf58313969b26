//! Evaluation of Bézier patches at many points, as the public API calls it: arrays of
//! (patch, u, v) in any order, or a k×k grid on a list of patches, written straight into the
//! caller's output arrays (positions and derivatives, unit normals, or curvatures).
//!
//! Contract shared by every entry point:
//! - the value at a point depends only on its patch's net and its (u, v): results are the same
//!   bits for any point order and any number of threads, and equal those of
//!   [`BezierPatches::evaluate`] and of the grid kernel [`BezierPatches::evaluate_grid_with`];
//! - a patch's points (its Bézier net `S_p · V`, or the 4×4 vertex grid of a B-spline patch,
//!   evaluated with the B-spline basis itself) are gathered once per run of consecutive points
//!   on that patch, and runs of four or more are evaluated four points at a time;
//! - when the points are scattered (far more runs than patches touched), the points of every
//!   patch touched are gathered once into a cache first (never more than one net per two
//!   points), and read from there in input order;
//! - outputs are written once, in input order, by rayon's threads in blocks of points.

mod kernels;
mod writers;

use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use rayon::prelude::*;
use thiserror::Error;

pub use kernels::{GridBases, ParameterBasis};
pub(crate) use kernels::{evaluate_patch, evaluate_patch_on_this_cpu};
#[cfg(target_arch = "x86_64")]
use kernels::point_on_rows_avx2;
use kernels::{contract_grid, contract_lanes, lane_point, net_columns, point_on_columns, point_on_rows, Bernstein, CubicBSpline, GridOfPatch, LaneBasis, NetColumns};
pub use writers::{
    CurvatureOutputs, CurvatureWriter, DerivativeWriter, NormalWriter, OutputFloat, PointWriter, PointsWriter, ShadingWriter,
};
use writers::{group_point, Column};

use super::bezier::{BezierPatches, NetScratch, PatchBasis, PatchPoints, PointDerivatives};
use super::differential::LaneGroups;

/// Points of one call that cannot be evaluated; indices are positions in the caller's arrays.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum PointError {
    /// Point arrays of different lengths.
    #[error("patch ids, u and v must have the same length ({ids}, {u}, {v})")]
    LengthMismatch {
        /// Patch ids given.
        ids: usize,
        /// u values given.
        u: usize,
        /// v values given.
        v: usize,
    },
    /// A point on a patch the surface does not have.
    #[error("point {index}: patch id {patch} is out of range (the surface has {patch_count} patches)")]
    PatchOutOfRange {
        /// Its position in the caller's arrays.
        index: usize,
        /// The patch id as given.
        patch: i128,
        /// The patches of the surface.
        patch_count: usize,
    },
    /// A parameter outside [0, 1].
    #[error("point {index}: parameters must lie in [0, 1], found {value}")]
    ParameterOutOfRange {
        /// Its position in the caller's arrays.
        index: usize,
        /// The parameter found.
        value: f64,
    },
    /// An output array of the wrong size.
    #[error("output {name} holds {got} points, expected {expected}")]
    OutputSize {
        /// The output.
        name: &'static str,
        /// Points it holds.
        got: usize,
        /// Points it must hold.
        expected: usize,
    },
    /// A count of output arrays that does not match the derivatives asked for.
    #[error("derivatives up to order {order} are written into {expected} arrays, not {got}")]
    OutputCount {
        /// The highest derivative order asked for.
        order: usize,
        /// Arrays given.
        got: usize,
        /// Arrays needed.
        expected: usize,
    },
    /// Points checked against a surface with a different number of patches.
    #[error("the points were checked for a surface of {checked} patches, not {now}")]
    PatchCountChanged {
        /// Patches when the points were checked.
        checked: usize,
        /// Patches now.
        now: usize,
    },
    /// A grid of no samples.
    #[error("grid of {samples} samples per side: at least 1 is needed")]
    EmptyGrid {
        /// Samples asked for.
        samples: usize,
    },
}

/// An integer type patch ids come in (u32 from Rust, i64 from numpy): read without a copy.
pub trait PatchId: Copy + PartialEq + Send + Sync {
    /// The id as a wide integer, so that negative and huge ids can be reported as given.
    fn wide(self) -> i128;
    /// Whether `0 <= self < count`, in one unsigned comparison (so that a pass checking many
    /// ids vectorises).
    fn is_below(self, count: usize) -> bool;
}
impl PatchId for u32 {
    fn wide(self) -> i128 {
        self as i128
    }
    fn is_below(self, count: usize) -> bool {
        (self as usize) < count
    }
}
impl PatchId for i64 {
    fn wide(self) -> i128 {
        self as i128
    }
    fn is_below(self, count: usize) -> bool {
        // A negative id wraps to 2^63 or more, above any count.
        (self as u64) < count as u64
    }
}
impl PatchId for usize {
    fn wide(self) -> i128 {
        self as i128
    }
    fn is_below(self, count: usize) -> bool {
        self < count
    }
}

/// The most points a parallel task takes: enough that a task's overhead is noise.
const POINTS_PER_TASK: usize = 2048;

/// The fewest points a parallel task takes (some microseconds of work).
const MIN_POINTS_PER_TASK: usize = 256;

/// Points per parallel task of a pass over `n` points: at most [`POINTS_PER_TASK`], and few
/// enough that every thread has four tasks or more, so that the threads share the pass evenly
/// (tasks of 2048 split 3 000 points 2048 + 952 between two threads: 1.5× at best).
fn points_per_task(n: usize) -> usize {
    n.div_ceil(4 * rayon::current_num_threads()).clamp(MIN_POINTS_PER_TASK, POINTS_PER_TASK)
}

/// Points per task of the passes that only read a query (checking it, counting its runs,
/// marking the patches it touches): a nanosecond or two a point.
const QUERY_POINTS_PER_TASK: usize = 1 << 15;

/// Whether a pass over `n` points (or grid samples), in tasks of at least `per_task`, is handed
/// to rayon's threads. Otherwise it runs on the caller's thread: waking the pool's threads and
/// waiting for them costs microseconds (tens on a busy VM), more than a few hundred points
/// take, and all of it is lost when the pool has one thread.
fn worth_threads(n: usize, per_task: usize) -> bool {
    n >= 2 * per_task && rayon::current_num_threads() > 1
}

/// Runs `task(t)` for every `t < tasks`, each once, on the caller's thread and on as many of
/// rayon's threads as make up the pool's thread count, each taking the next task as it
/// finishes one. Called from outside the pool (Python's thread, a user's), rayon's own
/// parallel iterators put the caller to sleep and wake every pool thread, then the caller:
/// three hand-offs of tens of microseconds each on a busy VM, against calls of a fraction of a
/// millisecond. Here the caller starts on the tasks at once, pool threads join when they wake
/// ([`TaskShare`]), and the caller returns as soon as every task is done: it never waits for a
/// helper that wakes after the work is over. Helpers stay awake a little after their last task
/// ([`help_and_linger`]), so that the next call finds them at once: a sleeping thread woke too
/// late for most calls of a Python loop (one point on each of Spot's 2 928 patches, 70 µs a
/// call: the woken helper ran 37 of 16 000 tasks). Inside the pool, rayon's own scheduling.
fn run_tasks(tasks: usize, task: impl Fn(usize) + Sync) {
    if rayon::current_thread_index().is_some() {
        (0..tasks).into_par_iter().for_each(&task);
        return;
    }
    let task: &(dyn Fn(usize) + Sync) = &task;
    // More tasks than a share counts (a query of a trillion points) go in shares of the most.
    run_in_shares(tasks, MAX_SHARED_TASKS, task);
}

/// [`share_tasks`] over `tasks`, `per_share` at a time.
fn run_in_shares(tasks: usize, per_share: usize, task: &(dyn Fn(usize) + Sync)) {
    for first in (0..tasks).step_by(per_share) {
        share_tasks(per_share.min(tasks - first), &|t| task(first + t));
    }
}

/// [`run_tasks`] from outside the pool, of at most [`MAX_SHARED_TASKS`] tasks.
fn share_tasks(tasks: usize, task: &(dyn Fn(usize) + Sync)) {
    let helpers = rayon::current_num_threads().min(tasks).saturating_sub(1);
    if helpers == 0 {
        return (0..tasks).for_each(task);
    }
    // SAFETY: the share is closed, and every helper that entered it has left, before this
    // function returns (`TaskShare::close_and_wait`), and a helper calls `task` only between
    // entering and leaving: the erased lifetime is never outlived (a lingering helper may
    // still hold the share, closed, and never enters it again).
    let task: &'static (dyn Fn(usize) + Sync) = unsafe { std::mem::transmute(task) };
    let share = Arc::new(TaskShare { tasks, taken: AtomicU64::new(0), state: AtomicUsize::new(0), panic: Mutex::new(None), task });
    // Helpers still awake from an earlier call take the share from the mailbox; the others are
    // woken through rayon. (A count that is out of date costs speed, never a task: the caller
    // works through whatever no helper takes.)
    let awake = MAILBOX.lingering.load(Ordering::Acquire).min(helpers);
    if awake > 0 {
        MAILBOX.post(&share);
    }
    for _ in awake..helpers {
        let share = share.clone();
        rayon::spawn(move || help_and_linger(share));
    }
    let caller = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| share.work(End::Front)));
    share.close_and_wait();
    if awake > 0 {
        MAILBOX.withdraw(&share);
    }
    if let Err(payload) = caller {
        std::panic::resume_unwind(payload);
    }
    let helper_panic = share.panic.lock().unwrap_or_else(std::sync::PoisonError::into_inner).take();
    if let Some(payload) = helper_panic {
        std::panic::resume_unwind(payload);
    }
}

/// The most tasks one [`TaskShare`] counts (those taken from each end in 32 bits of one word).
const MAX_SHARED_TASKS: usize = u32::MAX as usize;

/// How long a helper of [`run_tasks`] stays awake after its last task, looking for the next
/// call's: longer than a Python loop takes between two calls (a few microseconds), short
/// enough that a program that stopped calling gets the core back at once.
const LINGER: std::time::Duration = std::time::Duration::from_micros(200);

/// Where a [`run_tasks`] call leaves its share for the helpers still awake from an earlier call.
struct Mailbox {
    share: Mutex<Option<Arc<TaskShare>>>,
    /// Shares posted so far, so that a lingering helper sees a new one without the lock.
    posts: AtomicUsize,
    /// Helpers lingering now.
    lingering: AtomicUsize,
}

static MAILBOX: Mailbox = Mailbox { share: Mutex::new(None), posts: AtomicUsize::new(0), lingering: AtomicUsize::new(0) };

impl Mailbox {
    fn post(&self, share: &Arc<TaskShare>) {
        *self.share.lock().unwrap_or_else(std::sync::PoisonError::into_inner) = Some(share.clone());
        self.posts.fetch_add(1, Ordering::Release);
    }

    /// Takes `share` out once its call is over, unless a newer call's replaced it.
    fn withdraw(&self, share: &Arc<TaskShare>) {
        let mut posted = self.share.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        if posted.as_ref().is_some_and(|p| Arc::ptr_eq(p, share)) {
            *posted = None;
        }
    }

    fn posted(&self) -> Option<Arc<TaskShare>> {
        self.share.lock().unwrap_or_else(std::sync::PoisonError::into_inner).clone()
    }
}

/// On a pool thread: helps with `share`, then lingers for [`LINGER`] after each share it helps
/// with, taking every share posted meanwhile. While it waits it runs the pool's other work
/// (`rayon::yield_now`), so that lingering never keeps a pool thread from the rest of the
/// program.
fn help_and_linger(share: Arc<TaskShare>) {
    share.help();
    drop(share);
    MAILBOX.lingering.fetch_add(1, Ordering::AcqRel);
    let mut seen = MAILBOX.posts.load(Ordering::Acquire);
    let mut deadline = std::time::Instant::now() + LINGER;
    loop {
        // About a microsecond between looks at the pool's work and the clock.
        for _ in 0..32 {
            if MAILBOX.posts.load(Ordering::Acquire) != seen {
                break;
            }
            std::hint::spin_loop();
        }
        let posts = MAILBOX.posts.load(Ordering::Acquire);
        if posts != seen {
            seen = posts;
            if let Some(share) = MAILBOX.posted() {
                MAILBOX.lingering.fetch_sub(1, Ordering::AcqRel);
                share.help();
                MAILBOX.lingering.fetch_add(1, Ordering::AcqRel);
                deadline = std::time::Instant::now() + LINGER;
            }
            continue;
        }
        rayon::yield_now();
        if std::time::Instant::now() >= deadline {
            break;
        }
    }
    MAILBOX.lingering.fetch_sub(1, Ordering::AcqRel);
}

/// Which end of a share's tasks a thread takes them from.
#[derive(Clone, Copy)]
enum End {
    Front,
    Back,
}

/// The tasks of one [`run_tasks`] call, shared with the pool threads sent to help: a helper
/// works only if it enters before the caller closes the share, and the caller waits (spinning:
/// the rest of one task at most) only for helpers that entered. The caller takes tasks from
/// the front, helpers from the back: with helpers awake, each thread meets the same part of a
/// query (and of the surface) call after call, in its own core's cache (one point on each of
/// Spot's patches, two threads: 12.5–13.2 ns a point against 13.9–16.5 with every thread
/// taking the next task).
struct TaskShare {
    tasks: usize,
    /// Tasks taken from the front (low 32 bits) and from the back (high 32 bits).
    taken: AtomicU64,
    /// Helpers inside, times two, plus one once closed.
    state: AtomicUsize,
    /// A helper's panic, raised again on the caller's thread.
    panic: Mutex<Option<Box<dyn std::any::Any + Send>>>,
    task: &'static (dyn Fn(usize) + Sync),
}

impl TaskShare {
    /// Runs tasks taken from `end` until none is left.
    fn work(&self, end: End) {
        while let Some(t) = self.take(end) {
            (self.task)(t);
        }
    }

    fn take(&self, end: End) -> Option<usize> {
        let mut taken = self.taken.load(Ordering::Relaxed);
        loop {
            let (front, back) = ((taken & u64::from(u32::MAX)) as usize, (taken >> 32) as usize);
            if front + back >= self.tasks {
                return None;
            }
            let (next, t) = match end {
                End::Front => (taken + 1, front),
                End::Back => (taken + (1 << 32), self.tasks - 1 - back),
            };
            match self.taken.compare_exchange_weak(taken, next, Ordering::Relaxed, Ordering::Relaxed) {
                Ok(_) => return Some(t),
                Err(now) => taken = now,
            }
        }
    }

    /// On a pool thread: enters unless the share is closed, works, leaves.
    fn help(&self) {
        let mut state = self.state.load(Ordering::Acquire);
        loop {
            if state & 1 == 1 {
                return;
            }
            match self.state.compare_exchange_weak(state, state + 2, Ordering::Acquire, Ordering::Acquire) {
                Ok(_) => break,
                Err(now) => state = now,
            }
        }
        if let Err(payload) = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| self.work(End::Back))) {
            *self.panic.lock().unwrap_or_else(std::sync::PoisonError::into_inner) = Some(payload);
        }
        self.state.fetch_sub(2, Ordering::Release);
    }

    /// On the caller's thread, its own work done: closes the share and waits until no helper
    /// is inside.
    fn close_and_wait(&self) {
        self.state.fetch_or(1, Ordering::AcqRel);
        while self.state.load(Ordering::Acquire) != 1 {
            std::hint::spin_loop();
        }
    }
}

/// A query that passed [`check_points`] for a surface of `patch_count` patches: it can be
/// evaluated ([`evaluate_checked_points`]), whole or in parts, without being checked again.
#[derive(Clone, Copy, Debug)]
pub struct CheckedPoints<'a, I> {
    patch_count: usize,
    ids: &'a [I],
    u: &'a [f64],
    v: &'a [f64],
}

impl<'a, I> CheckedPoints<'a, I> {
    /// Points in the query.
    pub fn len(&self) -> usize {
        self.ids.len()
    }
    /// Whether the query has no point.
    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }
    /// The points `range` of the query (`None` beyond its end): checked as part of the whole.
    pub fn part(&self, range: std::ops::Range<usize>) -> Option<Self> {
        Some(Self { patch_count: self.patch_count, ids: self.ids.get(range.clone())?, u: self.u.get(range.clone())?, v: self.v.get(range)? })
    }
}

/// Checks a query: equal lengths, ids below the patch count, parameters in [0, 1]. Reports the
/// first bad point in array order whatever the thread count.
pub fn check_points<'a, I: PatchId>(patch_count: usize, ids: &'a [I], u: &'a [f64], v: &'a [f64]) -> Result<CheckedPoints<'a, I>, PointError> {
    if ids.len() != u.len() || u.len() != v.len() {
        return Err(PointError::LengthMismatch { ids: ids.len(), u: u.len(), v: v.len() });
    }
    let check_block = |(block, range): (usize, &[I])| -> Result<(), PointError> {
        let first = block * QUERY_POINTS_PER_TASK;
        let (u, v) = (&u[first..first + range.len()], &v[first..first + range.len()]);
        if all_good(patch_count, range, u, v) {
            return Ok(());
        }
        for (k, id) in range.iter().enumerate() {
            let index = first + k;
            let patch = id.wide();
            if patch < 0 || patch >= patch_count as i128 {
                return Err(PointError::PatchOutOfRange { index, patch, patch_count });
            }
            for value in [u[k], v[k]] {
                if !(0.0..=1.0).contains(&value) {
                    return Err(PointError::ParameterOutOfRange { index, value });
                }
            }
        }
        Ok(())
    };
    if worth_threads(ids.len(), QUERY_POINTS_PER_TASK) {
        let results: Vec<Result<(), PointError>> = ids.par_chunks(QUERY_POINTS_PER_TASK).enumerate().map(check_block).collect();
        results.into_iter().collect::<Result<(), PointError>>()?;
    } else {
        check_block((0, ids))?;
    }
    Ok(CheckedPoints { patch_count, ids, u, v })
}

/// Whether every id is below `patch_count` and every parameter in [0, 1] (NaN fails both
/// comparisons): one branch-free pass, compiled for AVX2 where the CPU has it (the baseline
/// x86-64 has no 64-bit integer comparison in its vector unit).
fn all_good<I: PatchId>(patch_count: usize, ids: &[I], u: &[f64], v: &[f64]) -> bool {
    #[inline(always)]
    fn pass<I: PatchId>(patch_count: usize, ids: &[I], u: &[f64], v: &[f64]) -> bool {
        ids.iter().zip(u.iter().zip(v)).fold(true, |good, (id, (&u, &v))| good & id.is_below(patch_count) & (u >= 0.0) & (u <= 1.0) & (v >= 0.0) & (v <= 1.0))
    }
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn pass_avx2<I: PatchId>(patch_count: usize, ids: &[I], u: &[f64], v: &[f64]) -> bool {
        pass(patch_count, ids, u, v)
    }
    #[cfg(target_arch = "x86_64")]
    if crate::cpu::use_avx2_fma() {
        // SAFETY: the CPU has AVX2 (use_avx2_fma checks it).
        return unsafe { pass_avx2(patch_count, ids, u, v) };
    }
    pass(patch_count, ids, u, v)
}

/// Evaluates the points `(ids[i], u[i], v[i])` and hands each to `writer` at index i (see the
/// module contract). The query is checked first ([`check_points`]); nothing is written then.
///
/// ```
/// use g1cc::mesh::{primitives, Mesh};
/// use g1cc::patches::bezier::PointDerivatives;
/// use g1cc::patches::evaluation::{evaluate_points, PointError, PointsWriter};
/// use g1cc::patches::{BuildOptions, Surface};
///
/// let surface = Surface::build(&Mesh::new(primitives::cube())?, BuildOptions::default())?;
/// let (ids, u, v) = ([0u32, 5, 23], [0.0, 0.25, 1.0], [0.5, 0.75, 1.0]);
/// let mut points = vec![PointDerivatives::default(); ids.len()];
/// evaluate_points(surface.patches(), &ids, &u, &v, &PointsWriter::<1>::new(&mut points))?;
/// // The same as one point at a time.
/// assert_eq!(points[1], surface.patches().evaluate(5, 0.25, 0.75, 1));
/// // A point outside [0, 1]² is an error naming it; nothing is written.
/// let refused = evaluate_points(surface.patches(), &[0u32], &[1.5], &[0.0], &PointsWriter::<0>::new(&mut points[..1]));
/// assert_eq!(refused, Err(PointError::ParameterOutOfRange { index: 0, value: 1.5 }));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn evaluate_points<I: PatchId, W: PointWriter>(
    patches: &BezierPatches,
    ids: &[I],
    u: &[f64],
    v: &[f64],
    writer: &W,
) -> Result<(), PointError> {
    evaluate_checked_points(patches, check_points(patches.patch_count(), ids, u, v)?, writer)
}

/// [`evaluate_points`] of a query checked before (the surface must have the patch count it was
/// checked for).
pub fn evaluate_checked_points<I: PatchId, W: PointWriter>(
    patches: &BezierPatches,
    points: CheckedPoints<'_, I>,
    writer: &W,
) -> Result<(), PointError> {
    let CheckedPoints { patch_count, ids, u, v } = points;
    if patch_count != patches.patch_count() {
        return Err(PointError::PatchCountChanged { checked: patch_count, now: patches.patch_count() });
    }
    if writer.len() != ids.len() {
        return Err(PointError::OutputSize { name: "outputs", got: writer.len(), expected: ids.len() });
    }
    let order = QueryOrder::of(ids);
    let cache = NetCache::for_scattered_points(patches, ids, order);
    let query = Query { patches, cache: cache.as_ref(), shuffled: order.is_shuffled(), ids, u, v };
    if !worth_threads(ids.len(), MIN_POINTS_PER_TASK) {
        // SAFETY: every index is written once, on this thread.
        unsafe { evaluate_runs_dispatch(&query, 0..ids.len(), writer) };
        return Ok(());
    }
    let per_task = points_per_task(ids.len());
    run_tasks(ids.len().div_ceil(per_task), |block| {
        let range = block * per_task..ids.len().min((block + 1) * per_task);
        // SAFETY: every index of the range is written once, and blocks are disjoint.
        unsafe { evaluate_runs_dispatch(&query, range, writer) };
    });
    Ok(())
}

/// One call's points and what they are evaluated on.
#[derive(Clone, Copy)]
struct Query<'a, I> {
    patches: &'a BezierPatches,
    /// The points of the patches a scattered query touches, when it pays to gather them first.
    cache: Option<&'a NetCache>,
    /// [`QueryOrder::is_shuffled`].
    shuffled: bool,
    ids: &'a [I],
    u: &'a [f64],
    v: &'a [f64],
}

/// How a query's patch ids follow one another: the runs of consecutive points on one patch,
/// and, for a scattered query (more than one run per two points), how many runs start on a
/// lower patch than the run before (about half of them for points in random order, none for
/// points in patch order). Grouped queries skip that count: 0.4 ns a point, a few percent of a
/// grouped call, for a prefetch that only lone points make.
#[derive(Clone, Copy, Debug)]
struct QueryOrder {
    runs: usize,
    descents: usize,
}

impl QueryOrder {
    fn of<I: PatchId>(ids: &[I]) -> Self {
        if ids.len() < 2 {
            return Self { runs: ids.len(), descents: 0 };
        }
        let runs = 1 + count_pairs(ids, |next, id| next != id);
        let descents = if runs * 2 > ids.len() { count_pairs(ids, |next, id| next.wide() < id.wide()) } else { 0 };
        Self { runs, descents }
    }

    /// Whether the patches come in no order that a hardware prefetcher follows (a scattered
    /// query, a quarter of whose runs or more start on a lower patch).
    fn is_shuffled(&self) -> bool {
        self.descents * 4 >= self.runs && self.descents > 0
    }
}

/// How many neighbours `(ids[i], ids[i − 1])` satisfy `pair(next, previous)`.
fn count_pairs<I: PatchId>(ids: &[I], pair: impl Fn(&I, &I) -> bool + Sync) -> usize {
    if worth_threads(ids.len(), QUERY_POINTS_PER_TASK) {
        ids.par_windows(2).with_min_len(QUERY_POINTS_PER_TASK).filter(|w| pair(&w[1], &w[0])).count()
    } else {
        ids[1..].iter().zip(ids).filter(|(next, previous)| pair(next, previous)).count()
    }
}

/// `$body` on each point `$i` of a short run (never empty: the first point is evaluated
/// unconditionally), the first outside any loop: most runs of scattered points are one point
/// long, and in a loop the compiler computes the patch's N² point addresses once before it
/// (invariants of the loop), keeps them on the stack and reads them back at every point (20 to
/// 40 instructions a point for a run of one, by `callgrind`).
/// A macro, not a function taking a closure: a closure called from two places is not inlined,
/// and outside the AVX2 function its intrinsics become calls.
macro_rules! each_point {
    ($run:expr, |$i:ident| $body:expr) => {{
        let run: std::ops::Range<usize> = $run;
        {
            let $i = run.start;
            $body;
        }
        for $i in run.start + 1..run.end {
            $body;
        }
    }};
}

/// [`evaluate_runs`] compiled for AVX2 and FMA when the CPU has them (chosen at run time, so the
/// binary runs on any x86-64). The sums are fused multiply-adds on either path (`mul_add` in
/// the portable one): the same bits either way.
///
/// # Safety
/// As [`evaluate_runs`].
#[inline(always)]
unsafe fn evaluate_runs_dispatch<I: PatchId, W: PointWriter>(
    query: &Query<'_, I>,
    points: std::ops::Range<usize>,
    writer: &W,
) {
    #[cfg(target_arch = "x86_64")]
    if crate::cpu::use_avx2_fma() {
        // SAFETY: the CPU has AVX2 and FMA, checked by use_avx2_fma; the rest as the caller guarantees.
        return unsafe { evaluate_runs_avx2(query, points, writer) };
    }
    unsafe { evaluate_runs::<false, I, W>(query, points, writer) }
}

/// # Safety
/// The CPU has AVX2 and FMA, and as [`evaluate_runs`].
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn evaluate_runs_avx2<I: PatchId, W: PointWriter>(
    query: &Query<'_, I>,
    points: std::ops::Range<usize>,
    writer: &W,
) {
    unsafe { evaluate_runs::<true, I, W>(query, points, writer) }
}

/// Evaluates the points `points` (indices into the query), taking each run of consecutive
/// points on one patch together: its points from `cache`, or gathered once for the run.
///
/// # Safety
/// The indices are below `writer.len()` and not written concurrently elsewhere.
#[inline(always)]
unsafe fn evaluate_runs<const AVX2: bool, I: PatchId, W: PointWriter>(
    query: &Query<'_, I>,
    points: std::ops::Range<usize>,
    writer: &W,
) {
    let Query { patches, cache, shuffled, ids, u, v } = *query;
    let ids = &ids[..points.end];
    // Once the surface keeps its grids and irregular nets, a lone point finds its patch's
    // points with two reads (without asking the operator what kind of patch it is).
    let remembered = if cache.is_none() { patches.remembered_points() } else { None };
    let fetch_nets = remembered.is_some_and(|r| r.bytes_of_nets() > MIN_BYTES_OF_NETS_FETCHED_AHEAD);
    let mut scratch: NetScratch = [[0.0; 3]; 36];
    let mut lone = LonePoints::new();
    let mut k = points.start;
    while k < points.end {
        let id = ids[k];
        let patch = id.wide() as usize;
        let end = k + 1 + ids[k + 1..].iter().take_while(|&&next| next == id).count();
        let run = k..end;
        if let Some(c) = cache {
            // The cached points a few points ahead, fetched while this one is evaluated
            // (scattered points meet their patches in no order a hardware prefetcher guesses).
            if let Some(&ahead) = ids.get(end + PREFETCH_DISTANCE) {
                c.prefetch(ahead.wide() as usize);
            }
            if let Some(&far) = ids.get(end + SLOT_PREFETCH_DISTANCE) {
                c.prefetch_slot(far.wide() as usize);
            }
        }
        let cached = cache.and_then(|c| c.slots.get(patch).map(|slot| (c, slot)));
        // A few points on a patch of a surface that keeps its grids and nets: a B-spline
        // patch's read straight from the mesh through its grid, another's from its kept net.
        let lone_points = match remembered {
            Some(r) if end - k < LANES => {
                // Shuffled points meet their patches in no order the hardware prefetcher
                // follows: the grid of the patch a few points ahead is fetched while this one
                // is evaluated (Spot, shuffled: curvatures 75 → 67 ns a point, positions 24 →
                // 21). In patch order it cost a nanosecond a point for nothing.
                if let Some(&ahead) = ids.get(end + PREFETCH_DISTANCE) {
                    if shuffled {
                        r.prefetch_grid(ahead.wide() as usize);
                    }
                    if fetch_nets {
                        r.prefetch_net(ahead.wide() as usize);
                    }
                }
                Some((r.positions, r.of(patch)))
            }
            _ => None,
        };
        unsafe {
            match (cached, lone_points) {
                (Some((c, CachedNet::Bernstein3(n))), _) => run_on_rows::<AVX2, 4, Bernstein, W>(&c.four[n as usize], run, u, v, writer, &mut lone),
                (Some((c, CachedNet::BSpline(n))), _) => run_on_rows::<AVX2, 4, CubicBSpline, W>(&c.four[n as usize], run, u, v, writer, &mut lone),
                (Some((c, CachedNet::Bernstein5(n))), _) => run_on_rows::<AVX2, 6, Bernstein, W>(&c.six[n as usize], run, u, v, writer, &mut lone),
                (None, Some((_, PatchPoints::Net(net)))) => {
                    let basis = match net.len() {
                        16 => PatchBasis::Bernstein(3),
                        36 => PatchBasis::Bernstein(5),
                        _ => patches.evaluation_basis(patch),
                    };
                    each_point!(run, |i| lone.push::<AVX2, W>(writer, i, &lone_point::<AVX2, W>(basis, net, u[i], v[i])));
                }
                (None, Some((positions, PatchPoints::Grid(grid)))) => {
                    each_point!(run, |i| {
                        let point = if AVX2 {
                            // The grid's entries are vertices of the operator's mesh, below
                            // `positions.len()` (`remembered_bspline_grids`): each pointer
                            // lies inside `positions`, unchecked at every point.
                            let at = |k: usize| positions.as_ptr().wrapping_add(grid[k] as usize).cast::<f64>();
                            single_point_avx2::<4, CubicBSpline, W>(at, u[i], v[i])
                        } else {
                            let at = |k: usize| positions[grid[k] as usize];
                            match W::ORDER {
                                0 => point_on_rows::<4, CubicBSpline, 0>(at, u[i], v[i]),
                                1 => point_on_rows::<4, CubicBSpline, 1>(at, u[i], v[i]),
                                _ => point_on_rows::<4, CubicBSpline, 2>(at, u[i], v[i]),
                            }
                        };
                        lone.push::<AVX2, W>(writer, i, &point);
                    });
                }
                (None, None) => {
                    let (basis, net) = patches.evaluation_points(patch, &mut scratch);
                    if end - k < LANES {
                        // Too few points to pay for arranging the patch's points by column.
                        each_point!(run, |i| lone.push::<AVX2, W>(writer, i, &lone_point::<AVX2, W>(basis, net, u[i], v[i])));
                        k = end;
                        continue;
                    }
                    match basis {
                        PatchBasis::CubicBSpline => run_on_columns::<AVX2, 4, CubicBSpline, W>(&net_columns::<4>(net, 3), run, u, v, writer),
                        PatchBasis::Bernstein(3) => run_on_columns::<AVX2, 4, Bernstein, W>(&net_columns::<4>(net, 3), run, u, v, writer),
                        PatchBasis::Bernstein(5) => run_on_columns::<AVX2, 6, Bernstein, W>(&net_columns::<6>(net, 5), run, u, v, writer),
                        other => {
                            for i in run {
                                let point = match W::ORDER {
                                    0 => evaluate_patch::<0>(other, net, u[i], v[i]),
                                    1 => evaluate_patch::<1>(other, net, u[i], v[i]),
                                    _ => evaluate_patch::<2>(other, net, u[i], v[i]),
                                };
                                writer.write(i, &point);
                            }
                        }
                    }
                }
            }
        }
        k = end;
    }
    unsafe { lone.flush(writer) };
}

/// One point of a patch given by its evaluation points (`basis`, `points` as
/// [`BezierPatches::evaluation_points`] gives them), at the writer's order.
///
/// # Safety
/// `AVX2` only from [`evaluate_runs_avx2`].
#[inline(always)]
unsafe fn lone_point<const AVX2: bool, W: PointWriter>(basis: PatchBasis, points: &[[f64; 3]], u: f64, v: f64) -> PointDerivatives {
    unsafe {
        match (AVX2, basis) {
            (true, PatchBasis::CubicBSpline) => single_point_on_rows_avx2::<4, CubicBSpline, W>(points, u, v),
            (true, PatchBasis::Bernstein(3)) => single_point_on_rows_avx2::<4, Bernstein, W>(points, u, v),
            (true, PatchBasis::Bernstein(5)) => single_point_on_rows_avx2::<6, Bernstein, W>(points, u, v),
            _ => match W::ORDER {
                0 => evaluate_patch::<0>(basis, points, u, v),
                1 => evaluate_patch::<1>(basis, points, u, v),
                _ => evaluate_patch::<2>(basis, points, u, v),
            },
        }
    }
}

/// Points evaluated one at a time, waiting to be handed to the writer eight at a time in lanes
/// when its quantity has an eight-lane form ([`PointWriter::GATHERS_LANES`], with AVX2); other
/// writers get each point at once.
struct LonePoints {
    indices: [usize; GATHERED],
    groups: LaneGroups,
    count: usize,
}

impl LonePoints {
    fn new() -> Self {
        Self { indices: [0; GATHERED], groups: [[[[0.0; LANES]; 3]; 6]; 2], count: 0 }
    }

    /// Hands point `index` to `writer`, now or with the next seven.
    ///
    /// # Safety
    /// As [`PointWriter::write`]; `AVX2` only where the CPU has it; [`LonePoints::flush`] before
    /// the writer's outputs are read.
    #[inline(always)]
    unsafe fn push<const AVX2: bool, W: PointWriter>(&mut self, writer: &W, index: usize, d: &PointDerivatives) {
        if !(AVX2 && W::GATHERS_LANES) {
            return unsafe { writer.write(index, d) };
        }
        let (group, lane) = (self.count / LANES, self.count % LANES);
        self.indices[self.count] = index;
        // The derivatives up to the writer's order; the others stay as they are, unread.
        let vectors = [d.p, d.pu, d.pv, d.puu, d.puv, d.pvv];
        for (k, vector) in vectors.iter().enumerate().take([1, 3, 6][W::ORDER.min(2)]) {
            for c in 0..3 {
                self.groups[group][k][c][lane] = vector[c];
            }
        }
        self.count += 1;
        if self.count == GATHERED {
            unsafe { writer.write_lanes::<AVX2>(self.indices, &self.groups) };
            self.count = 0;
        }
    }

    /// Hands the points still waiting to `writer`, one at a time.
    ///
    /// # Safety
    /// As [`PointWriter::write`].
    #[inline(always)]
    unsafe fn flush<W: PointWriter>(&mut self, writer: &W) {
        for lane in 0..self.count {
            unsafe { writer.write(self.indices[lane], &group_point(&self.groups, lane)) };
        }
        self.count = 0;
    }
}

/// The points `run` of a patch given by its points row by row: one at a time when few, else
/// arranged by column for [`run_on_columns`].
///
/// # Safety
/// As [`evaluate_runs`]; `AVX2` only from [`evaluate_runs_avx2`].
#[inline(always)]
unsafe fn run_on_rows<const AVX2: bool, const N: usize, B: LaneBasis<N>, W: PointWriter>(
    points: &[[f64; 3]],
    run: std::ops::Range<usize>,
    u: &[f64],
    v: &[f64],
    writer: &W,
    lone: &mut LonePoints,
) {
    if run.len() >= LANES {
        return unsafe { run_on_columns::<AVX2, N, B, W>(&net_columns::<N>(points, N - 1), run, u, v, writer) };
    }
    each_point!(run, |i| {
        let point = if AVX2 {
            unsafe { single_point_on_rows_avx2::<N, B, W>(points, u[i], v[i]) }
        } else {
            match W::ORDER {
                0 => point_on_rows::<N, B, 0>(|k| points[k], u[i], v[i]),
                1 => point_on_rows::<N, B, 1>(|k| points[k], u[i], v[i]),
                _ => point_on_rows::<N, B, 2>(|k| points[k], u[i], v[i]),
            }
        };
        unsafe { lone.push::<AVX2, W>(writer, i, &point) };
    });
}

/// One point through [`point_on_rows_avx2`] at the writer's order.
///
/// # Safety
/// Only reached with `AVX2` true, that is from [`evaluate_runs_avx2`] (the CPU has AVX2), and
/// `point(k)` points at three f64 for every k < N².
#[inline(always)]
unsafe fn single_point_avx2<const N: usize, B: LaneBasis<N>, W: PointWriter>(point: impl Fn(usize) -> *const f64, u: f64, v: f64) -> PointDerivatives {
    #[cfg(target_arch = "x86_64")]
    unsafe {
        match W::ORDER {
            0 => point_on_rows_avx2::<N, B, 0>(point, u, v),
            1 => point_on_rows_avx2::<N, B, 1>(point, u, v),
            _ => point_on_rows_avx2::<N, B, 2>(point, u, v),
        }
    }
    // Elsewhere `AVX2` is never true; the portable kernel keeps this total all the same.
    #[cfg(not(target_arch = "x86_64"))]
    {
        // SAFETY: `point(k)` points at three f64, as the caller guarantees.
        let at = |k: usize| unsafe { std::ptr::read(point(k).cast::<[f64; 3]>()) };
        match W::ORDER {
            0 => point_on_rows::<N, B, 0>(at, u, v),
            1 => point_on_rows::<N, B, 1>(at, u, v),
            _ => point_on_rows::<N, B, 2>(at, u, v),
        }
    }
}

/// [`single_point_avx2`] on a patch's N² points given row by row (`p_ij` at `i N + j`), as
/// [`BezierPatches::evaluation_points`] and the cache give them (N² is the count of the
/// patch's basis; fewer would panic at the slicing, as any index beyond them did before).
///
/// # Safety
/// As [`single_point_avx2`].
#[inline(always)]
unsafe fn single_point_on_rows_avx2<const N: usize, B: LaneBasis<N>, W: PointWriter>(points: &[[f64; 3]], u: f64, v: f64) -> PointDerivatives {
    // Sliced to its N² points once, so that none of the N² reads is checked again.
    let points = &points[..N * N];
    unsafe { single_point_avx2::<N, B, W>(|k| points[k].as_ptr(), u, v) }
}

/// Points evaluated together on one patch: the lanes of the vector units, a point each.
const LANES: usize = 4;

/// Points handed together to a writer's eight-lane formula: two groups of [`LANES`].
const GATHERED: usize = 2 * LANES;

/// The points `run` of one patch of `N` × `N` points with basis `B`, evaluated four at a time
/// while four remain, and handed to `writer` eight at a time where it gathers lanes (a last
/// group of four, and the last points, one at a time).
///
/// # Safety
/// As [`evaluate_runs`].
#[inline(always)]
unsafe fn run_on_columns<const AVX2: bool, const N: usize, B: LaneBasis<N>, W: PointWriter>(
    columns: &NetColumns<N>,
    run: std::ops::Range<usize>,
    u: &[f64],
    v: &[f64],
    writer: &W,
) {
    let mut first = run.start;
    // A group evaluated and waiting for a second one: its first index and its lanes.
    let mut waiting: Option<(usize, [[[f64; LANES]; 3]; 6])> = None;
    while run.end - first >= LANES {
        let (bu, bv) = (B::at(std::array::from_fn::<f64, LANES, _>(|l| u[first + l])), B::at(std::array::from_fn(|l| v[first + l])));
        let out = match W::ORDER {
            0 => contract_lanes::<N, LANES, 0>(columns, &bu, &bv),
            1 => contract_lanes::<N, LANES, 1>(columns, &bu, &bv),
            _ => contract_lanes::<N, LANES, 2>(columns, &bu, &bv),
        };
        if AVX2 && W::GATHERS_LANES {
            match waiting.take() {
                None => waiting = Some((first, out)),
                Some((start, group)) => {
                    let indices = std::array::from_fn(|l| if l < LANES { start + l } else { first + l - LANES });
                    unsafe { writer.write_lanes::<AVX2>(indices, &[group, out]) };
                }
            }
        } else {
            for lane in 0..LANES {
                unsafe { writer.write(first + lane, &lane_point(&out, lane)) };
            }
        }
        first += LANES;
    }
    if let Some((start, group)) = waiting {
        for lane in 0..LANES {
            unsafe { writer.write(start + lane, &lane_point(&group, lane)) };
        }
    }
    for i in first..run.end {
        let point = match W::ORDER {
            0 => point_on_columns::<N, B, 0>(columns, u[i], v[i]),
            1 => point_on_columns::<N, B, 1>(columns, u[i], v[i]),
            _ => point_on_columns::<N, B, 2>(columns, u[i], v[i]),
        };
        unsafe { writer.write(i, &point) };
    }
}

/// Where a patch's points are in a [`NetCache`].
#[derive(Clone, Copy, Debug)]
enum CachedNet {
    Bernstein3(u32),
    BSpline(u32),
    Bernstein5(u32),
}

/// Where the touched patches' points are in a [`NetCache`]: per patch of the surface when the
/// query touches a good part of it, else the touched patches in increasing order, found by
/// search (a query of a few points on a large surface must not cost a pass over its patches).
enum Slots {
    PerPatch(Vec<Option<CachedNet>>),
    Touched(Vec<(u32, CachedNet)>),
}

impl Slots {
    #[inline(always)]
    fn get(&self, patch: usize) -> Option<CachedNet> {
        match self {
            Slots::PerPatch(slots) => slots[patch],
            Slots::Touched(touched) => touched.binary_search_by_key(&(patch as u32), |&(p, _)| p).ok().map(|i| touched[i].1),
        }
    }
}

/// Below one point per this many patches, [`NetCache`] finds the touched patches by sorting
/// the query's ids rather than by marking every patch of the surface.
const PATCHES_PER_POINT_FOR_SORTING: usize = 8;

/// The points of the patches a scattered query touches, gathered once each (bicubic,
/// B-spline and biquintic patches; other degrees are gathered per run).
struct NetCache {
    slots: Slots,
    /// Points row by row (`p_ij` at `i N + j`), as [`BezierPatches::evaluation_points`] gives them.
    four: Vec<[[f64; 3]; 16]>,
    six: Vec<[[f64; 3]; 36]>,
}

/// The most bytes of vertices and grids a surface reads its B-spline patches through without a
/// [`NetCache`]. With the grids of shuffled points fetched ahead, reading through them wins while
/// they stay within about twice the 512 KiB L2 cache of the Zen 3 cores measured on: the 10k
/// torus (0.88 MB) took 24.7–25.4 ns a point for positions in random order through its grids
/// and 26.4–28.3 through the cache, normals 43.8–44.6 and 47.4–49.8, curvatures the same
/// (about 78); the 100k torus (8.8 MB) 42 through its grids and 27.5–31.3 through the cache.
const MAX_BYTES_THROUGH_GRIDS: usize = 1 << 20;

/// How many points ahead [`evaluate_runs`] fetches cached patches (and, for shuffled points
/// read through the kept grids, the grids).
const PREFETCH_DISTANCE: usize = 6;

/// Above this many bytes of kept nets, [`evaluate_runs`] fetches the kept net of the patch a
/// few points ahead of a lone point, in any order: each such point reads its patch's whole net
/// (864 bytes for a biquintic patch), and nets that do not stay near the core stream in from
/// memory. One point per patch, positions, one thread: the dense 100k mesh (37 172 biquintic
/// patches, 31 MB of nets) 65–71 → 35–37 ns a point; the tori (384 biquintic patches,
/// 0.32 MB), fetching their nets too, 15.4–17.0 → 18.0–20.0, so they do not.
const MIN_BYTES_OF_NETS_FETCHED_AHEAD: usize = 1 << 20;

/// How many points ahead [`evaluate_runs`] fetches the slot that says where a patch's cached
/// points are, so that the look-ahead reads it from the L1 cache: the patches' points streaming
/// through the L2 cache evict the slots (8 bytes a patch), and the look-ahead's read of one
/// then held the point's evaluation up (a tenth of its samples under `perf`, curvatures in
/// random order on the 10k torus).
const SLOT_PREFETCH_DISTANCE: usize = 16;

impl NetCache {
    /// `None` when evaluating in input order, gathering per run, costs little more than the
    /// cache would: the points come grouped by patch (runs of two or more on average), or
    /// more than one patch is touched per two runs (nearly one point per patch), or the
    /// surface is small enough to be read through its kept grids and nets
    /// ([`MAX_BYTES_THROUGH_GRIDS`]). Otherwise
    /// the points of every patch the query touches, at most one patch per two points: the
    /// cache is never larger than the query's output.
    fn for_scattered_points<I: PatchId>(patches: &BezierPatches, ids: &[I], order: QueryOrder) -> Option<Self> {
        let (n, runs) = (ids.len(), order.runs);
        if n < 2 || runs * 2 <= n {
            return None;
        }
        // Scattered points on a good part of the surface: finding each B-spline patch's grid
        // and computing the other nets once for the surface (until the vertices move) costs
        // less than doing it at every point, and as much as one such call.
        if n * 4 >= patches.patch_count() {
            if let Some(operator) = patches.operator() {
                operator.remember_bspline_grids();
            }
            patches.remember_irregular_nets();
        }
        // A small surface's vertices and grids stay near the core: reading B-spline patches
        // through them beats gathering 384 bytes a patch into a cache that does not fit (Spot,
        // 2 930 vertices, shuffled points: curvatures 86 ns a point with the cache, 80 without;
        // positions 29 and 25); on larger surfaces the gathered copies, fetched ahead, win
        // (measures at `MAX_BYTES_THROUGH_GRIDS`).
        if patches.remembered_points().is_some_and(|r| r.bytes_through_grids() <= MAX_BYTES_THROUGH_GRIDS) {
            return None;
        }
        let (mut four, mut six) = (0u32, 0u32);
        // Each touched patch's place among the cached points, numbered in patch order.
        let mut slot_of = |patch: usize| {
            let next = |count: &mut u32| {
                *count += 1;
                *count - 1
            };
            match patches.evaluation_basis(patch) {
                PatchBasis::CubicBSpline => Some(CachedNet::BSpline(next(&mut four))),
                PatchBasis::Bernstein(3) => Some(CachedNet::Bernstein3(next(&mut four))),
                PatchBasis::Bernstein(5) => Some(CachedNet::Bernstein5(next(&mut six))),
                PatchBasis::Bernstein(_) => None,
            }
        };
        // The patches touched are counted before any slot is made: with more than one per two
        // runs (nearly one point per patch, in any order) there is nothing to build.
        let too_many = |touched: usize| touched * 2 > runs;
        let slots = if n * PATCHES_PER_POINT_FOR_SORTING < patches.patch_count() {
            let mut touched: Vec<u32> = ids.iter().map(|id| id.wide() as u32).collect();
            touched.par_sort_unstable();
            touched.dedup();
            if too_many(touched.len()) {
                return None;
            }
            Slots::Touched(touched.into_iter().filter_map(|patch| slot_of(patch as usize).map(|slot| (patch, slot))).collect())
        } else {
            // One bit per patch of the surface. On one thread the count stops as soon as there
            // are too many (one point per patch: after half the points).
            let words = patches.patch_count().div_ceil(64);
            let touched = if worth_threads(n, QUERY_POINTS_PER_TASK) {
                // Each task marks its own copy, and the copies are merged: marking one shared
                // copy with atomic operations made the cores fight over its cache lines (the
                // cache took 14 ms with two threads against 3 ms with one, 630 000 points on
                // 10 000 patches). Rayon makes a copy per piece of work it splits off (a few
                // per thread), each of at most one word per eight points of the query.
                let touched = ids
                    .par_chunks(QUERY_POINTS_PER_TASK)
                    .fold(
                        || vec![0u64; words],
                        |mut marks, chunk| {
                            for id in chunk {
                                let patch = id.wide() as usize;
                                marks[patch / 64] |= 1 << (patch % 64);
                            }
                            marks
                        },
                    )
                    .reduce(
                        || vec![0u64; words],
                        |mut marks, other| {
                            marks.iter_mut().zip(&other).for_each(|(word, other)| *word |= other);
                            marks
                        },
                    );
                if too_many(touched.iter().map(|word| word.count_ones() as usize).sum()) {
                    return None;
                }
                touched
            } else {
                let (mut touched, mut count) = (vec![0u64; words], 0);
                for id in ids {
                    let patch = id.wide() as usize;
                    let (word, bit) = (&mut touched[patch / 64], 1 << (patch % 64));
                    count += usize::from(*word & bit == 0);
                    *word |= bit;
                    if too_many(count) {
                        return None;
                    }
                }
                touched
            };
            let mut slots = vec![None; patches.patch_count()];
            for (patch, slot) in slots.iter_mut().enumerate().filter(|(p, _)| touched[p / 64] & (1 << (p % 64)) != 0) {
                *slot = slot_of(patch);
            }
            Slots::PerPatch(slots)
        };
        let mut cache = Self { slots, four: vec![[[0.0; 3]; 16]; four as usize], six: vec![[[0.0; 3]; 36]; six as usize] };
        let (four_at, six_at) = (Column::new(&mut cache.four), Column::new(&mut cache.six));
        let fill = |scratch: &mut NetScratch, patch: usize, slot: CachedNet| {
            let (_, points) = patches.evaluation_points(patch, scratch);
            // SAFETY: each cache index belongs to one patch, and is below the counts above.
            // (The slot's basis kind fixes the count of points, 16 or 36, so the conversions
            // always succeed.)
            unsafe {
                match slot {
                    CachedNet::Bernstein3(k) | CachedNet::BSpline(k) => four_at.set(k as usize, points.try_into().unwrap_or([[0.0; 3]; 16])),
                    CachedNet::Bernstein5(k) => six_at.set(k as usize, points.try_into().unwrap_or([[0.0; 3]; 36])),
                }
            }
        };
        let scratch = || [[0.0; 3]; 36];
        match &cache.slots {
            Slots::PerPatch(slots) => slots.par_iter().enumerate().with_min_len(256).for_each_init(scratch, |scratch: &mut NetScratch, (patch, slot)| {
                if let Some(slot) = *slot {
                    fill(scratch, patch, slot);
                }
            }),
            Slots::Touched(touched) => touched
                .par_iter()
                .with_min_len(64)
                .for_each_init(scratch, |scratch: &mut NetScratch, &(patch, slot)| fill(scratch, patch as usize, slot)),
        }
        Some(cache)
    }

    /// Asks the CPU to bring `patch`'s slot towards the core (a hint; nothing for slots found by
    /// search).
    #[inline(always)]
    fn prefetch_slot(&self, patch: usize) {
        #[cfg(target_arch = "x86_64")]
        if let Slots::PerPatch(slots) = &self.slots {
            use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
            if let Some(slot) = slots.get(patch) {
                // SAFETY: a prefetch never faults, and the address is the slot's.
                unsafe { _mm_prefetch::<_MM_HINT_T0>((slot as *const Option<CachedNet>).cast()) };
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = patch;
    }

    /// Asks the CPU to bring `patch`'s cached points towards the core (a hint, nothing more).
    #[inline(always)]
    fn prefetch(&self, patch: usize) {
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
            let (start, bytes) = match self.slots.get(patch) {
                Some(CachedNet::Bernstein3(k) | CachedNet::BSpline(k)) => (self.four[k as usize].as_ptr().cast::<u8>(), size_of::<[[f64; 3]; 16]>()),
                Some(CachedNet::Bernstein5(k)) => (self.six[k as usize].as_ptr().cast::<u8>(), size_of::<[[f64; 3]; 36]>()),
                None => return,
            };
            for line in (0..bytes).step_by(64) {
                // SAFETY: a prefetch never faults, and the address lies inside the patch's points.
                unsafe { _mm_prefetch::<_MM_HINT_T0>(start.add(line).cast()) };
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = patch;
    }
}

/// Evaluates a `samples`×`samples` grid, u = a/(k−1), v = b/(k−1) (k = 1: the patch centre),
/// on each patch of `selection` (all patches when `None`), handing sample (a, b) of the s-th
/// selected patch to `writer` at index `(s k + a) k + b`.
pub fn evaluate_grids<W: PointWriter>(
    patches: &BezierPatches,
    selection: Option<&[u32]>,
    samples: usize,
    writer: &W,
) -> Result<(), PointError> {
    if samples == 0 {
        return Err(PointError::EmptyGrid { samples });
    }
    let count = selection.map_or(patches.patch_count(), <[u32]>::len);
    if let Some((index, &patch)) = selection.and_then(|s| s.iter().enumerate().find(|(_, &p)| p as usize >= patches.patch_count())) {
        return Err(PointError::PatchOutOfRange { index, patch: patch as i128, patch_count: patches.patch_count() });
    }
    let per_patch = samples * samples;
    let expected = count.checked_mul(per_patch).unwrap_or(usize::MAX);
    if writer.len() != expected {
        return Err(PointError::OutputSize { name: "outputs", got: writer.len(), expected });
    }
    let parameters: Vec<f64> = (0..samples).map(|a| if samples == 1 { 0.5 } else { a as f64 / (samples - 1) as f64 }).collect();
    let bases = GridBases::new(parameters.clone(), parameters);
    let patches_per_task = points_per_task(expected).div_ceil(per_patch).max(1);
    let grid_of = |rows: &mut Vec<[[f64; 3]; 3]>, s: usize| {
        let patch = selection.map_or(s, |sel| sel[s] as usize);
        // SAFETY: patch slot s owns indices s·k² .. (s + 1)·k², written once each; the points
        // go through `lone` (eight at a time in lanes, with AVX2, for a writer that gathers them)
        // and the rest is flushed before the next patch.
        let mut lone = LonePoints::new();
        let avx2 = crate::cpu::use_avx2_fma();
        let emit = |k: usize, point: &PointDerivatives| unsafe {
            if avx2 {
                lone.push::<true, W>(writer, s * per_patch + k, point)
            } else {
                writer.write(s * per_patch + k, point)
            }
        };
        match W::ORDER {
            0 => patches.evaluate_grid_into::<0>(patch, &bases, rows, emit),
            1 => patches.evaluate_grid_into::<1>(patch, &bases, rows, emit),
            _ => patches.evaluate_grid_into::<2>(patch, &bases, rows, emit),
        }
        unsafe { lone.flush(writer) };
    };
    if worth_threads(expected, MIN_POINTS_PER_TASK) {
        run_tasks(count.div_ceil(patches_per_task), |task| {
            let mut rows = Vec::new();
            (task * patches_per_task..count.min((task + 1) * patches_per_task)).for_each(|s| grid_of(&mut rows, s));
        });
    } else {
        let mut rows = Vec::new();
        (0..count).for_each(|s| grid_of(&mut rows, s));
    }
    Ok(())
}

impl BezierPatches {
    /// Evaluation of `patch` on the grid of `bases` (up to `order` ≤ 2) into
    /// `out[a · v.len() + b]` (see [`evaluate_grids`] for many patches at once).
    pub fn evaluate_grid_with(&self, patch: usize, bases: &GridBases, order: usize, out: &mut [PointDerivatives]) {
        thread_local! {
            // The v-contracted rows, kept per thread: a fresh buffer per patch costs as much
            // as a small grid.
            static ROWS: std::cell::RefCell<Vec<[[f64; 3]; 3]>> = const { std::cell::RefCell::new(Vec::new()) };
        }
        let (u, v) = (bases.u().len(), bases.v().len());
        let out = &mut out[..u * v];
        let emit = |k: usize, point: &PointDerivatives| out[k] = *point;
        ROWS.with_borrow_mut(|rows| match order {
            0 => self.evaluate_grid_into::<0>(patch, bases, rows, emit),
            1 => self.evaluate_grid_into::<1>(patch, bases, rows, emit),
            _ => self.evaluate_grid_into::<2>(patch, bases, rows, emit),
        })
    }

    fn evaluate_grid_into<const ORDER: usize>(
        &self,
        patch: usize,
        bases: &GridBases,
        rows: &mut Vec<[[f64; 3]; 3]>,
        emit: impl FnMut(usize, &PointDerivatives),
    ) {
        let mut scratch: NetScratch = [[0.0; 3]; 36];
        let (basis, points) = self.evaluation_points(patch, &mut scratch);
        let (bu, bv) = bases.of(basis);
        let degree = match basis {
            PatchBasis::Bernstein(d) => d as usize,
            PatchBasis::CubicBSpline => 3,
        };
        contract_grid::<ORDER>(GridOfPatch { points, degree, bu, bv }, rows, emit);
    }
}

#[cfg(test)]
mod tests {
    use super::{run_in_shares, run_tasks, End, QueryOrder, TaskShare};
    use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
    use std::sync::Mutex;

    /// Runs and descents of a query, counted alike on one thread and on several (a query long
    /// enough to be counted in parallel), descents only for a scattered query; shuffled ids are
    /// shuffled, ids in patch order (grouped or one per patch) are not.
    #[test]
    fn a_query_order_counts_runs_and_descents() {
        let order = |ids: &[u32]| {
            let o = QueryOrder::of(ids);
            (o.runs, o.descents, o.is_shuffled())
        };
        assert_eq!(order(&[]), (0, 0, false));
        assert_eq!(order(&[3]), (1, 0, false));
        assert_eq!(order(&[1, 1, 2, 2, 0]), (3, 1, true));
        assert_eq!(order(&[0, 1, 2, 3, 4, 5, 6, 0]), (8, 1, false));
        // Grouped (a run per two points or fewer): descents are not counted.
        assert_eq!(order(&[2, 2, 1, 1, 0, 0]), (3, 0, false));
        let grouped: Vec<u32> = (0..200_000).map(|i| i / 7).collect();
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut shuffled = grouped.clone();
        for i in (1..shuffled.len()).rev() {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            shuffled.swap(i, (state % (i as u64 + 1)) as usize);
        }
        for ids in [&grouped, &shuffled] {
            let counts: Vec<_> = [1, 4]
                .map(|threads| rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("a pool").install(|| order(ids)))
                .into();
            let (runs, descents) = (1 + ids.windows(2).filter(|w| w[0] != w[1]).count(), ids.windows(2).filter(|w| w[1] < w[0]).count());
            assert_eq!(counts[0], counts[1]);
            assert_eq!((counts[0].0, counts[0].1), (runs, descents));
        }
        assert!(!order(&grouped).2 && order(&shuffled).2);
    }

    /// The caller's end counts up from 0, the helpers' down from the last task, and together
    /// they take every task once, then nothing.
    #[test]
    fn a_share_hands_out_each_task_once_from_either_end() {
        for tasks in [0, 1, 2, 7, 64] {
            let share = TaskShare { tasks, taken: AtomicU64::new(0), state: AtomicUsize::new(0), panic: Mutex::new(None), task: &|_| {} };
            let (mut front, mut back) = (Vec::new(), Vec::new());
            for k in 0.. {
                let (end, list) = if k % 3 == 2 { (End::Front, &mut front) } else { (End::Back, &mut back) };
                match share.take(end) {
                    Some(t) => list.push(t),
                    None => break,
                }
            }
            assert!(front.iter().copied().eq(0..front.len()), "{tasks} tasks: front {front:?}");
            assert!(back.iter().copied().eq((front.len()..tasks).rev()), "{tasks} tasks: back {back:?}");
            assert_eq!((share.take(End::Front), share.take(End::Back)), (None, None));
        }
    }

    /// Calls in a row find the helpers of the call before still awake, and calls from several
    /// threads at once share the mailbox: every task of every call runs once, and before its
    /// call returns. Shares of a few tasks (as a query of over 2³² tasks is split) cover the
    /// whole range.
    #[test]
    fn calls_in_a_row_and_at_once_run_each_task_once() {
        let calls = |caller: usize| {
            for call in 0..300 {
                let tasks = 1 + (call * 7 + caller) % 40;
                let runs: Vec<AtomicUsize> = (0..tasks).map(|_| AtomicUsize::new(0)).collect();
                run_tasks(tasks, |t| {
                    runs[t].fetch_add(1, Ordering::Relaxed);
                });
                assert!(runs.iter().all(|r| r.load(Ordering::Relaxed) == 1), "caller {caller}, call {call}: {runs:?}");
            }
        };
        calls(0);
        std::thread::scope(|scope| {
            for caller in 1..5 {
                scope.spawn(move || calls(caller));
            }
        });
        let runs: Vec<AtomicUsize> = (0..100).map(|_| AtomicUsize::new(0)).collect();
        run_in_shares(100, 7, &|t| {
            runs[t].fetch_add(1, Ordering::Relaxed);
        });
        assert!(runs.iter().all(|r| r.load(Ordering::Relaxed) == 1), "{runs:?}");
    }

    /// Every task runs once, from outside any pool and inside one, whatever the thread count;
    /// a task's panic reaches the caller (a helper's too), and the call returns only once no
    /// helper is left inside (the counts are read after it returns).
    #[test]
    fn run_tasks_runs_each_task_once_and_hands_panics_to_the_caller() {
        for threads in [1, 2, 4] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("a pool");
            for tasks in [0, 1, 3, 64, 1000] {
                let runs: Vec<AtomicUsize> = (0..tasks).map(|_| AtomicUsize::new(0)).collect();
                let count = |t: usize| {
                    runs[t].fetch_add(1, Ordering::Relaxed);
                };
                // From the test's thread, outside the pool: rayon's global pool helps.
                run_tasks(tasks, count);
                assert!(runs.iter().all(|r| r.load(Ordering::Relaxed) == 1), "{tasks} tasks, outside a pool");
                pool.install(|| run_tasks(tasks, count));
                assert!(runs.iter().all(|r| r.load(Ordering::Relaxed) == 2), "{tasks} tasks, inside a pool of {threads}");
            }
        }
        for failing in [0, 99] {
            let done = AtomicUsize::new(0);
            let outcome = std::panic::catch_unwind(|| {
                run_tasks(100, |t| {
                    if t == failing {
                        panic!("task {t} fails");
                    }
                    std::thread::sleep(std::time::Duration::from_micros(50));
                    done.fetch_add(1, Ordering::Relaxed);
                })
            });
            let message = outcome.expect_err("the panic reaches the caller");
            assert_eq!(message.downcast_ref::<String>().map(String::as_str), Some(format!("task {failing} fails").as_str()));
            // No helper works on after the call: the count does not move once it returned.
            let after = done.load(Ordering::Relaxed);
            std::thread::sleep(std::time::Duration::from_millis(5));
            assert_eq!(done.load(Ordering::Relaxed), after, "a helper ran on after the call returned");
            assert!(after <= 99);
        }
    }
}
