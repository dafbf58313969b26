//! Where evaluated points go: the caller's output arrays, written entry by entry from several
//! threads (each entry once), in the quantities the public calls return.

use super::PointError;
use crate::patches::bezier::PointDerivatives;
#[cfg(target_arch = "x86_64")]
use crate::patches::differential::{curvature_lanes_avx2, normal_gauss_mean_lanes_avx2, unit_normal_lanes_avx2};
use crate::patches::differential::{curvature, normal_gauss_mean, unit_normal, Curvature, LaneGroups};
use super::kernels::lane_point;

/// Where evaluated points go. Implementations hold the caller's output arrays.
///
/// # Safety
/// `write` must only store into the entry `index` of its outputs (one entry per point), so
/// that calls with distinct indices from several threads never touch the same memory; the
/// evaluators call it at most once per index, with `index < len()`. A [`PointWriter::part`]
/// must write entry `offset + index` of the same outputs for its `index`.
pub unsafe trait PointWriter: Sync {
    /// The highest derivative order the writer reads (0, 1 or 2).
    const ORDER: usize;
    /// How many points the outputs hold.
    fn len(&self) -> usize;
    /// Whether the outputs hold no point.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Stores what point `index` becomes.
    ///
    /// # Safety
    /// `index < self.len()`, and no other thread writes the same index at the same time
    /// (through this writer or any part of it).
    unsafe fn write(&self, index: usize, point: &PointDerivatives);

    /// A writer of the points `offset .. offset + len` of this one, as `0 .. len` (what one
    /// part of a call evaluated in parts, between checks for Ctrl-C, writes through), sharing
    /// its counts; `None` when they do not lie inside it. A writer of its own type, so that the
    /// evaluation reaches the outputs as directly as through the whole: a wrapper adding the
    /// offset at each write cost 2–4 ns a point (its outputs reloaded through one more
    /// reference after every store; Spot, one thread, curvatures in random order 68.8–69.9
    /// against 72.0–72.3, P, Pu, Pv on 8×8 grids of the 10k torus 14.3–14.6 against 17.0–17.2).
    fn part(&self, offset: usize, len: usize) -> Option<Self>
    where
        Self: Sized;

    /// Whether the writer's quantity has an eight-lane form ([`PointWriter::write_lanes`])
    /// worth gathering points into lanes for.
    const GATHERS_LANES: bool = false;

    /// Stores the eight points `indices`, given in two groups of four lanes:
    /// `groups[h][k][c][l]` is coordinate c of derivative k (P, Pu, Pv, Puu, Puv, Pvv) of point
    /// `indices[4 h + l]`. The same as eight [`PointWriter::write`]s; a writer whose quantity has
    /// an eight-lane form overrides it (with the same bits). `AVX2`: the caller runs on a CPU
    /// with AVX2.
    ///
    /// # Safety
    /// As [`PointWriter::write`] for each of the eight indices; `AVX2` only where the CPU has it.
    #[inline(always)]
    unsafe fn write_lanes<const AVX2: bool>(&self, indices: [usize; 8], groups: &LaneGroups) {
        for (lane, index) in indices.into_iter().enumerate() {
            unsafe { self.write(index, &group_point(groups, lane)) };
        }
    }
}

/// Point `lane` (0..8) of two groups of lanes.
#[inline(always)]
pub(super) fn group_point(groups: &LaneGroups, lane: usize) -> PointDerivatives {
    lane_point(&groups[lane / 4], lane % 4)
}

/// [`PointWriter::write_lanes`] of a writer whose quantity has an eight-lane form: with AVX2,
/// `formula` on the eight points and `store(lane, index, value)` of each; otherwise the points
/// one at a time through `write`. (Off x86-64 the writers pass the scalar formula lane by lane,
/// which `AVX2`, never true there, does not reach.)
///
/// # Safety
/// As [`PointWriter::write_lanes`]; `formula` may only be called where `AVX2` holds.
#[inline(always)]
unsafe fn through_lanes<const AVX2: bool, W: PointWriter, T>(
    writer: &W,
    indices: [usize; 8],
    groups: &LaneGroups,
    formula: impl FnOnce(&LaneGroups) -> [T; 8],
    store: impl Fn(usize, usize, T),
) {
    if AVX2 {
        for (lane, (value, index)) in formula(groups).into_iter().zip(indices).enumerate() {
            store(lane, index, value);
        }
    } else {
        for (lane, index) in indices.into_iter().enumerate() {
            unsafe { writer.write(index, &group_point(groups, lane)) };
        }
    }
}

/// A raw view of a caller's output array, written entry by entry from several threads.
pub(super) struct Column<T> {
    start: *mut T,
    pub(super) len: usize,
}
impl<T> Clone for Column<T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<T> Copy for Column<T> {}
// SAFETY: a `Column` only hands out writes to distinct entries (see `PointWriter`).
unsafe impl<T: Send> Sync for Column<T> {}
unsafe impl<T: Send> Send for Column<T> {}

impl<T> Column<T> {
    pub(super) fn new(values: &mut [T]) -> Self {
        Self { start: values.as_mut_ptr(), len: values.len() }
    }
    /// Entries `offset .. offset + len` as a column of their own, `None` beyond this one.
    pub(super) fn part(&self, offset: usize, len: usize) -> Option<Self> {
        // SAFETY: offset <= offset + len <= self.len, so the start stays inside the array.
        (offset.checked_add(len)? <= self.len).then(|| Self { start: unsafe { self.start.add(offset) }, len })
    }
    /// # Safety
    /// `index < len`, and no concurrent write to the same index.
    #[inline(always)]
    pub(super) unsafe fn set(&self, index: usize, value: T) {
        debug_assert!(index < self.len);
        unsafe { self.start.add(index).write(value) }
    }
}

fn checked_column<'a, T>(name: &'static str, values: &'a mut [T], expected: usize) -> Result<Column<T>, PointError> {
    if values.len() != expected {
        return Err(PointError::OutputSize { name, got: values.len(), expected });
    }
    Ok(Column::new(values))
}

/// Positions and derivatives up to `ORDER` (0: P; 1: P, Pu, Pv; 2: and Puu, Puv, Pvv), each an
/// (n, 3) array.
pub struct DerivativeWriter<'a, const ORDER: usize> {
    columns: Vec<Column<[f64; 3]>>,
    len: usize,
    _outputs: std::marker::PhantomData<&'a mut [[f64; 3]]>,
}

impl<'a, const ORDER: usize> DerivativeWriter<'a, ORDER> {
    /// `outputs`: `[P]` for order 0, `[P, Pu, Pv]` for 1, `[P, Pu, Pv, Puu, Puv, Pvv]` for 2, each of
    /// `len` points.
    pub fn new(outputs: Vec<&'a mut [[f64; 3]]>, len: usize) -> Result<Self, PointError> {
        const NAMES: [&str; 6] = ["P", "Pu", "Pv", "Puu", "Puv", "Pvv"];
        let wanted = [1, 3, 6][ORDER.min(2)];
        if outputs.len() != wanted {
            return Err(PointError::OutputCount { order: ORDER, got: outputs.len(), expected: wanted });
        }
        let columns = outputs.into_iter().zip(NAMES).map(|(o, name)| checked_column(name, o, len)).collect::<Result<_, _>>()?;
        Ok(Self { columns, len, _outputs: std::marker::PhantomData })
    }
}

unsafe impl<const ORDER: usize> PointWriter for DerivativeWriter<'_, ORDER> {
    const ORDER: usize = ORDER;
    fn len(&self) -> usize {
        self.len
    }
    fn part(&self, offset: usize, len: usize) -> Option<Self> {
        let columns = self.columns.iter().map(|column| column.part(offset, len)).collect::<Option<_>>()?;
        Some(Self { columns, len, _outputs: std::marker::PhantomData })
    }
    #[inline(always)]
    unsafe fn write(&self, index: usize, d: &PointDerivatives) {
        let c = &self.columns;
        unsafe {
            c[0].set(index, d.p);
            if ORDER >= 1 {
                c[1].set(index, d.pu);
                c[2].set(index, d.pv);
            }
            if ORDER >= 2 {
                c[3].set(index, d.puu);
                c[4].set(index, d.puv);
                c[5].set(index, d.pvv);
            }
        }
    }
}

/// Every derivative up to `ORDER` as [`PointDerivatives`] (higher orders zero), for Rust callers.
pub struct PointsWriter<'a, const ORDER: usize> {
    points: Column<PointDerivatives>,
    _outputs: std::marker::PhantomData<&'a mut [PointDerivatives]>,
}

impl<'a, const ORDER: usize> PointsWriter<'a, ORDER> {
    /// A writer into `points` (one per point of the query).
    pub fn new(points: &'a mut [PointDerivatives]) -> Self {
        Self { points: Column::new(points), _outputs: std::marker::PhantomData }
    }
}

unsafe impl<const ORDER: usize> PointWriter for PointsWriter<'_, ORDER> {
    const ORDER: usize = ORDER;
    fn len(&self) -> usize {
        self.points.len
    }
    fn part(&self, offset: usize, len: usize) -> Option<Self> {
        Some(Self { points: self.points.part(offset, len)?, _outputs: std::marker::PhantomData })
    }
    #[inline(always)]
    unsafe fn write(&self, index: usize, d: &PointDerivatives) {
        unsafe { self.points.set(index, *d) }
    }
}

/// Unit normals `Pu × Pv / |Pu × Pv|`, (n, 3).
pub struct NormalWriter<'a> {
    normals: Column<[f64; 3]>,
    vanished: VanishedNormals,
    _outputs: std::marker::PhantomData<&'a mut [[f64; 3]]>,
}

impl<'a> NormalWriter<'a> {
    /// A writer into `normals`, which must hold `len` points.
    pub fn new(normals: &'a mut [[f64; 3]], len: usize) -> Result<Self, PointError> {
        Ok(Self { normals: checked_column("normals", normals, len)?, vanished: VanishedNormals::default(), _outputs: std::marker::PhantomData })
    }
    /// How many points got a zero normal (their tangents vanish or are parallel: a degenerate
    /// parametrisation), so that the caller can say so instead of returning zeros silently.
    pub fn vanished(&self) -> usize {
        self.vanished.count()
    }
}

/// A count of the zero normals written, shared by the threads and the parts of a writer
/// (touched only when one occurs).
#[derive(Default, Clone)]
struct VanishedNormals(std::sync::Arc<std::sync::atomic::AtomicUsize>);

impl VanishedNormals {
    #[inline(always)]
    fn note(&self, normal: &[f64; 3]) {
        if *normal == [0.0; 3] {
            self.0.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        }
    }
    fn count(&self) -> usize {
        self.0.load(std::sync::atomic::Ordering::Relaxed)
    }
}

unsafe impl PointWriter for NormalWriter<'_> {
    const ORDER: usize = 1;
    fn len(&self) -> usize {
        self.normals.len
    }
    fn part(&self, offset: usize, len: usize) -> Option<Self> {
        Some(Self { normals: self.normals.part(offset, len)?, vanished: self.vanished.clone(), _outputs: std::marker::PhantomData })
    }
    #[inline(always)]
    unsafe fn write(&self, index: usize, d: &PointDerivatives) {
        unsafe { self.store(index, unit_normal(d)) }
    }
    // Two square roots and five divisions a point, against nine numbers to arrange in lanes.
    const GATHERS_LANES: bool = true;
    #[inline(always)]
    unsafe fn write_lanes<const AVX2: bool>(&self, indices: [usize; 8], groups: &LaneGroups) {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: AVX2 as the caller guarantees; the indices as for `write`.
        let formula = |groups: &LaneGroups| unsafe { unit_normal_lanes_avx2(groups) };
        #[cfg(not(target_arch = "x86_64"))]
        let formula = |groups: &LaneGroups| std::array::from_fn(|lane| unit_normal(&group_point(groups, lane)));
        unsafe { through_lanes::<AVX2, _, _>(self, indices, groups, formula, |_, index, normal| self.store(index, normal)) }
    }
}

impl NormalWriter<'_> {
    /// # Safety
    /// As [`PointWriter::write`].
    #[inline(always)]
    unsafe fn store(&self, index: usize, normal: [f64; 3]) {
        self.vanished.note(&normal);
        unsafe { self.normals.set(index, normal) }
    }
}

/// Gauss, mean, principal curvatures k1 ≥ k2 (n,) and principal directions (n, 3), as
/// [`crate::patches::differential::curvature`] defines them.
pub struct CurvatureWriter<'a> {
    scalars: [Column<f64>; 4],
    directions: [Column<[f64; 3]>; 2],
    _outputs: std::marker::PhantomData<&'a mut [f64]>,
}

/// The output arrays of [`CurvatureWriter`].
pub struct CurvatureOutputs<'a> {
    /// Gaussian curvature K.
    pub gauss: &'a mut [f64],
    /// Mean curvature H.
    pub mean: &'a mut [f64],
    /// The larger principal curvature.
    pub k1: &'a mut [f64],
    /// The smaller principal curvature.
    pub k2: &'a mut [f64],
    /// The unit direction of `k1`.
    pub direction1: &'a mut [[f64; 3]],
    /// The unit direction of `k2`.
    pub direction2: &'a mut [[f64; 3]],
}

impl<'a> CurvatureWriter<'a> {
    /// A writer into `out`, each of which must hold `len` points.
    pub fn new(out: CurvatureOutputs<'a>, len: usize) -> Result<Self, PointError> {
        Ok(Self {
            scalars: [
                checked_column("gauss", out.gauss, len)?,
                checked_column("mean", out.mean, len)?,
                checked_column("k1", out.k1, len)?,
                checked_column("k2", out.k2, len)?,
            ],
            directions: [checked_column("direction1", out.direction1, len)?, checked_column("direction2", out.direction2, len)?],
            _outputs: std::marker::PhantomData,
        })
    }
}

unsafe impl PointWriter for CurvatureWriter<'_> {
    const ORDER: usize = 2;
    fn len(&self) -> usize {
        self.scalars[0].len
    }
    fn part(&self, offset: usize, len: usize) -> Option<Self> {
        let [gauss, mean, k1, k2] = self.scalars.map(|column| column.part(offset, len));
        let [direction1, direction2] = self.directions.map(|column| column.part(offset, len));
        Some(Self { scalars: [gauss?, mean?, k1?, k2?], directions: [direction1?, direction2?], _outputs: std::marker::PhantomData })
    }
    #[inline(always)]
    unsafe fn write(&self, index: usize, d: &PointDerivatives) {
        unsafe { self.store(index, &curvature(d)) }
    }
    // The formula costs more than the derivatives it reads, so lone points are worth arranging
    // in lanes for it.
    const GATHERS_LANES: bool = true;
    #[inline(always)]
    unsafe fn write_lanes<const AVX2: bool>(&self, indices: [usize; 8], groups: &LaneGroups) {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: AVX2 as the caller guarantees; the indices as for `write`.
        let formula = |groups: &LaneGroups| unsafe { curvature_lanes_avx2(groups) };
        #[cfg(not(target_arch = "x86_64"))]
        let formula = |groups: &LaneGroups| std::array::from_fn(|lane| curvature(&group_point(groups, lane)));
        unsafe { through_lanes::<AVX2, _, _>(self, indices, groups, formula, |_, index, k| self.store(index, &k)) }
    }
}

impl CurvatureWriter<'_> {
    /// # Safety
    /// As [`PointWriter::write`].
    #[inline(always)]
    unsafe fn store(&self, index: usize, k: &Curvature) {
        unsafe {
            self.scalars[0].set(index, k.gauss);
            self.scalars[1].set(index, k.mean);
            self.scalars[2].set(index, k.k1);
            self.scalars[3].set(index, k.k2);
            self.directions[0].set(index, k.direction1);
            self.directions[1].set(index, k.direction2);
        }
    }
}

/// Positions and unit normals, with Gauss and mean curvature when `CURVATURE` (they need
/// second derivatives): what a tessellation stores, in f64 or f32.
pub struct ShadingWriter<'a, F, const CURVATURE: bool> {
    positions: Column<[F; 3]>,
    normals: Column<[F; 3]>,
    gauss: Option<Column<F>>,
    mean: Option<Column<F>>,
    vanished: VanishedNormals,
    _outputs: std::marker::PhantomData<&'a mut [F]>,
}

impl<F, const CURVATURE: bool> ShadingWriter<'_, F, CURVATURE> {
    /// How many samples got a zero normal (see [`NormalWriter::vanished`]).
    pub fn vanished(&self) -> usize {
        self.vanished.count()
    }
}

/// A float type of tessellation outputs.
pub trait OutputFloat: Copy + Send + Sync + 'static {
    /// `x` rounded to this type.
    fn from_f64(x: f64) -> Self;
}
impl OutputFloat for f64 {
    #[inline(always)]
    fn from_f64(x: f64) -> Self {
        x
    }
}
impl OutputFloat for f32 {
    #[inline(always)]
    fn from_f64(x: f64) -> Self {
        x as f32
    }
}

impl<'a, F: OutputFloat> ShadingWriter<'a, F, false> {
    /// A writer of positions and unit normals, each `len` points.
    pub fn new(positions: &'a mut [[F; 3]], normals: &'a mut [[F; 3]], len: usize) -> Result<Self, PointError> {
        Ok(Self {
            positions: checked_column("positions", positions, len)?,
            normals: checked_column("normals", normals, len)?,
            gauss: None,
            mean: None,
            vanished: VanishedNormals::default(),
            _outputs: std::marker::PhantomData,
        })
    }
}

impl<'a, F: OutputFloat> ShadingWriter<'a, F, true> {
    /// A writer of positions, unit normals, Gaussian and mean curvature, each `len` points.
    pub fn with_curvature(
        positions: &'a mut [[F; 3]],
        normals: &'a mut [[F; 3]],
        gauss: &'a mut [F],
        mean: &'a mut [F],
        len: usize,
    ) -> Result<Self, PointError> {
        Ok(Self {
            positions: checked_column("positions", positions, len)?,
            normals: checked_column("normals", normals, len)?,
            gauss: Some(checked_column("gauss", gauss, len)?),
            mean: Some(checked_column("mean", mean, len)?),
            vanished: VanishedNormals::default(),
            _outputs: std::marker::PhantomData,
        })
    }
}

unsafe impl<F: OutputFloat, const CURVATURE: bool> PointWriter for ShadingWriter<'_, F, CURVATURE> {
    const ORDER: usize = if CURVATURE { 2 } else { 1 };
    fn len(&self) -> usize {
        self.positions.len
    }
    fn part(&self, offset: usize, len: usize) -> Option<Self> {
        // `Some(None)` for a quantity not written, `None` for a part beyond the outputs.
        let part = |column: &Option<Column<F>>| match column {
            None => Some(None),
            Some(column) => column.part(offset, len).map(Some),
        };
        Some(Self {
            positions: self.positions.part(offset, len)?,
            normals: self.normals.part(offset, len)?,
            gauss: part(&self.gauss)?,
            mean: part(&self.mean)?,
            vanished: self.vanished.clone(),
            _outputs: std::marker::PhantomData,
        })
    }
    #[inline(always)]
    unsafe fn write(&self, index: usize, d: &PointDerivatives) {
        let shading = if CURVATURE { normal_gauss_mean(d) } else { (unit_normal(d), 0.0, 0.0) };
        unsafe { self.store(index, d.p, shading) }
    }
    const GATHERS_LANES: bool = true;
    #[inline(always)]
    unsafe fn write_lanes<const AVX2: bool>(&self, indices: [usize; 8], groups: &LaneGroups) {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: AVX2 as the caller guarantees.
        let formula = |groups: &LaneGroups| unsafe {
            if CURVATURE {
                normal_gauss_mean_lanes_avx2(groups)
            } else {
                unit_normal_lanes_avx2(groups).map(|normal| (normal, 0.0, 0.0))
            }
        };
        #[cfg(not(target_arch = "x86_64"))]
        let formula = |groups: &LaneGroups| {
            std::array::from_fn(|lane| {
                let d = group_point(groups, lane);
                if CURVATURE { normal_gauss_mean(&d) } else { (unit_normal(&d), 0.0, 0.0) }
            })
        };
        let store = |lane: usize, index: usize, shading| {
            // SAFETY: the indices as for `write`.
            let p = &groups[lane / 4][0];
            unsafe { self.store(index, [p[0][lane % 4], p[1][lane % 4], p[2][lane % 4]], shading) }
        };
        unsafe { through_lanes::<AVX2, _, _>(self, indices, groups, formula, store) }
    }
}

impl<F: OutputFloat, const CURVATURE: bool> ShadingWriter<'_, F, CURVATURE> {
    /// Position `p`, and the normal with Gauss and mean curvature (these two stored only with
    /// `CURVATURE`).
    ///
    /// # Safety
    /// As [`PointWriter::write`].
    #[inline(always)]
    unsafe fn store(&self, index: usize, p: [f64; 3], (normal, k, h): ([f64; 3], f64, f64)) {
        let f = |a: [f64; 3]| a.map(F::from_f64);
        self.vanished.note(&normal);
        unsafe {
            self.positions.set(index, f(p));
            self.normals.set(index, f(normal));
            if let (true, Some(gauss), Some(mean)) = (CURVATURE, &self.gauss, &self.mean) {
                gauss.set(index, F::from_f64(k));
                mean.set(index, F::from_f64(h));
            }
        }
    }
}

