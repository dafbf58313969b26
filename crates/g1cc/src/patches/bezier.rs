//! Tensor-product Bézier patches of any degree (up to `MAX_DEGREE`), one degree per patch,
//! nets indexed `[i][j]` with i along u, stored row by row (`b_ij` at `i (d + 1) + j`).
//! Evaluation with derivatives up to second order, and degree elevation.

use std::sync::{Arc, OnceLock};

use super::evaluation::evaluate_patch_on_this_cpu;
use crate::mesh::{Mesh, MeshError, MeshResult};
use crate::schemes::acc3::bspline_patch_net;
use crate::stencils::operator::for_each_net;
use crate::stencils::SmoothingOperator;

thread_local! {
    static NETS_COMPUTED: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
}

fn count_nets(count: usize) {
    NETS_COMPUTED.with(|n| n.set(n.get() + count as u64));
}

/// How many Bézier nets of factored patches were computed (`S_p · V`) by calls made on this
/// thread: one for each net computed alone, and every net of a bulk computation
/// ([`BezierPatches::points`], [`BezierPatches::remember_irregular_nets`]) counted on the
/// thread that asked for it, whichever threads did the work. A work counter, not a timing: a
/// test can check that an accessor about one patch computes no more than that patch's net.
/// Thread-local, so it costs no synchronisation on the evaluation paths that count.
pub fn nets_computed_on_this_thread() -> u64 {
    NETS_COMPUTED.with(|n| n.get())
}

/// The largest degree the fixed-size evaluation buffers hold.
pub const MAX_DEGREE: usize = 15;

/// Position and derivatives at one parameter point; unrequested orders stay zero.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PointDerivatives {
    /// Position.
    pub p: [f64; 3],
    /// ∂P/∂u.
    pub pu: [f64; 3],
    /// ∂P/∂v.
    pub pv: [f64; 3],
    /// ∂²P/∂u².
    pub puu: [f64; 3],
    /// ∂²P/∂u∂v.
    pub puv: [f64; 3],
    /// ∂²P/∂v².
    pub pvv: [f64; 3],
}

/// How a patch's evaluation points are combined (see [`BezierPatches::evaluation_points`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PatchBasis {
    /// Bernstein polynomials of this degree over the patch's Bézier net.
    Bernstein(u8),
    /// The uniform cubic B-spline basis over a regular face's 4×4 vertex grid (the same
    /// polynomial patch as its bicubic Bézier net).
    CubicBSpline,
}

/// See [`BezierPatches::remembered_points`].
#[derive(Clone, Copy)]
pub(crate) struct RememberedPoints<'a> {
    /// The mesh's vertices, which the grids index.
    pub positions: &'a [[f64; 3]],
    grids: &'a [[u32; 16]],
    offsets: &'a [u32],
    points: &'a [[f64; 3]],
}

/// Where a patch's points are: the 4×4 vertex grid of a B-spline patch (indices into
/// [`RememberedPoints::positions`], each below its length), or a Bézier net.
pub(crate) enum PatchPoints<'a> {
    Grid(&'a [u32; 16]),
    Net(&'a [[f64; 3]]),
}

impl<'a> RememberedPoints<'a> {
    /// The bytes of vertices and grids that evaluating every B-spline patch reads.
    pub fn bytes_through_grids(&self) -> usize {
        size_of_val(self.positions) + size_of_val(self.grids)
    }

    /// Asks the CPU to bring the grid of `patch` towards the core (a hint; for a patch with a
    /// net, an unused grid entry).
    #[inline(always)]
    pub fn prefetch_grid(&self, patch: usize) {
        #[cfg(target_arch = "x86_64")]
        if let Some(grid) = self.grids.get(patch) {
            use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
            // SAFETY: a prefetch never faults; both addresses lie inside the grid (64 bytes,
            // over two cache lines unless aligned).
            unsafe {
                _mm_prefetch::<_MM_HINT_T0>(grid.as_ptr().cast());
                _mm_prefetch::<_MM_HINT_T0>(grid[15..].as_ptr().cast());
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = patch;
    }

    /// The bytes of the kept nets (those of the patches that are not B-spline patches).
    pub fn bytes_of_nets(&self) -> usize {
        size_of_val(self.points)
    }

    /// Asks the CPU to bring the kept net of `patch` towards the core, every cache line of it (a
    /// hint; nothing for a B-spline patch, whose net is not kept).
    #[inline(always)]
    pub fn prefetch_net(&self, patch: usize) {
        #[cfg(target_arch = "x86_64")]
        if let (Some(&start), Some(&end)) = (self.offsets.get(patch), self.offsets.get(patch + 1)) {
            use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
            if let Some(net) = self.points.get(start as usize..end as usize) {
                let bytes = size_of_val(net);
                let first = net.as_ptr().cast::<u8>();
                // Every line the net touches: from its first byte, a line apart, and its last.
                for offset in (0..bytes).step_by(64).chain(bytes.checked_sub(1)) {
                    // SAFETY: a prefetch never faults, and the address lies inside the net.
                    unsafe { _mm_prefetch::<_MM_HINT_T0>(first.wrapping_add(offset).cast()) };
                }
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = patch;
    }

    /// Where the points of `patch` (below the patch count) are: the grid of a B-spline patch,
    /// the kept net of another; what [`BezierPatches::evaluation_points`] gives, uncopied.
    #[inline(always)]
    pub fn of(&self, patch: usize) -> PatchPoints<'a> {
        let (start, end) = (self.offsets[patch] as usize, self.offsets[patch + 1] as usize);
        if start == end { PatchPoints::Grid(&self.grids[patch]) } else { PatchPoints::Net(&self.points[start..end]) }
    }
}

/// Patches of (possibly) different degrees.
///
/// A surface's patches are stored factored: each patch is its row block `S_p` of the smoothing
/// operator (a stencil of mesh vertices and a mask shared by every patch of the same
/// configuration), and its net `S_p · V` is computed when the patch is evaluated. A B-spline
/// patch (a regular face's ACC3 patch) is just its face: its 4×4 vertex grid is found in the
/// mesh (twelve twin look-ups and 80 multiply-adds, against 384 bytes a net to store, or the
/// 64 bytes of indices OpenSubdiv keeps); a biquintic patch costs 36 × (2N + 8) multiply-adds
/// per coordinate, against 864 bytes of fresh memory a net, which at build time cost more than
/// the arithmetic (a page fault per 4 KiB). All nets come into being together the first time
/// `points` or `net` asks for them.
#[derive(Clone, Debug)]
pub struct BezierPatches {
    nets: Nets,
}

/// Room for the net of any patch a smoothing operator makes (biquintic: 36 points), which
/// [`BezierPatches::net_with`] computes into.
pub type NetScratch = [[f64; 3]; 36];

#[derive(Clone, Debug)]
enum Nets {
    /// Nets given one after the other, with each patch's degree and first point.
    Stored { degrees: Vec<u8>, offsets: Vec<u32>, points: Vec<[f64; 3]> },
    /// The degrees and offsets are those of S (made when first asked for: evaluation needs
    /// neither).
    Factored(Box<FactoredNets>),
}

#[derive(Clone, Debug)]
struct FactoredNets {
    /// S, with the mesh it applies to.
    operator: Arc<SmoothingOperator>,
    /// Every net, the first time they are asked for together.
    all: OnceLock<Vec<[f64; 3]>>,
    /// The nets of the patches that are not B-spline patches (those with masks of their own,
    /// around extraordinary vertices and the boundary), one after the other in patch order,
    /// and where each patch's net starts (P + 1 offsets; a B-spline patch's range is empty, so
    /// that a patch's net is found with two reads): kept when scattered evaluation asks
    /// ([`BezierPatches::remember_irregular_nets`]), until the vertices move.
    irregular: OnceLock<(Vec<u32>, Vec<[f64; 3]>)>,
}

impl FactoredNets {
    /// The 4×4 vertex positions of B-spline patch `patch`, `g[4 a + b]` with a along u.
    fn grid(&self, patch: usize) -> [[f64; 3]; 16] {
        let positions = self.operator.mesh().positions();
        let stencil = self.operator.stencil(patch);
        std::array::from_fn(|k| positions[stencil[k] as usize])
    }

    /// `S_p · V` into `scratch`, counted by [`nets_computed_on_this_thread`].
    fn net_into<'a>(&self, patch: usize, scratch: &'a mut NetScratch) -> &'a [[f64; 3]] {
        count_nets(1);
        self.uncounted_net_into(patch, scratch)
    }

    /// [`FactoredNets::net_into`] for the bulk paths, which count their nets once, up front.
    fn uncounted_net_into<'a>(&self, patch: usize, scratch: &'a mut NetScratch) -> &'a [[f64; 3]] {
        let (operator, positions) = (&self.operator, self.operator.mesh().positions());
        if operator.is_bspline_patch(patch) {
            scratch[..16].copy_from_slice(&bspline_patch_net(&self.grid(patch)));
            return &scratch[..16];
        }
        let net = &mut scratch[..operator.mask(patch).control_point_count()];
        operator.patch_net_into(patch, positions, net);
        net
    }
}

impl PartialEq for BezierPatches {
    fn eq(&self, other: &Self) -> bool {
        self.degrees() == other.degrees() && self.points() == other.points()
    }
}

impl BezierPatches {
    /// `points` holds the nets one after the other, `(degree + 1)²` points each.
    pub fn new(degrees: Vec<u8>, points: Vec<[f64; 3]>) -> Self {
        let mut offsets = Vec::with_capacity(degrees.len() + 1);
        offsets.push(0u32);
        for &d in &degrees {
            assert!(d as usize <= MAX_DEGREE, "degree {d} is above the supported {MAX_DEGREE}");
            let n = d as u32 + 1;
            offsets.push(offsets.last().unwrap() + n * n);
        }
        assert_eq!(*offsets.last().unwrap() as usize, points.len(), "one net of (d + 1)² points per patch");
        Self { nets: Nets::Stored { degrees, offsets, points } }
    }

    /// The patches `S · V` of a smoothing operator over the vertices V of its mesh, stored
    /// factored (see the type).
    pub fn factored(operator: Arc<SmoothingOperator>) -> Self {
        Self { nets: Nets::Factored(Box::new(FactoredNets { operator, all: OnceLock::new(), irregular: OnceLock::new() })) }
    }

    /// Moves the vertices of a factored surface's mesh (same count, all finite) and follows
    /// them. The patches of [`BezierPatches::new`] have no vertices to move.
    pub fn move_vertices(&mut self, positions: Vec<[f64; 3]>) -> MeshResult<()> {
        match &mut self.nets {
            Nets::Factored(nets) => {
                // Shared only with clones of this surface, which keep their own vertices.
                Arc::make_mut(&mut nets.operator).move_vertices(positions)?;
                nets.all = OnceLock::new();
                nets.irregular = OnceLock::new();
                Ok(())
            }
            Nets::Stored { .. } => Err(MeshError::NotSupported { reason: "patches given as nets have no vertices to move" }),
        }
    }

    /// The mesh of a factored surface, whose vertices S applies to.
    pub fn mesh(&self) -> Option<&Mesh> {
        self.operator().map(SmoothingOperator::mesh)
    }

    /// The smoothing operator of a factored surface (with the mesh it applies to).
    pub fn operator(&self) -> Option<&SmoothingOperator> {
        match &self.nets {
            Nets::Factored(nets) => Some(&nets.operator),
            Nets::Stored { .. } => None,
        }
    }

    /// Patches.
    pub fn patch_count(&self) -> usize {
        match &self.nets {
            Nets::Stored { degrees, .. } => degrees.len(),
            Nets::Factored(nets) => nets.operator.patch_count(),
        }
    }
    /// The degree of patch `patch` (3 or 5).
    pub fn degree(&self, patch: usize) -> usize {
        match &self.nets {
            Nets::Stored { degrees, .. } => degrees[patch] as usize,
            Nets::Factored(nets) => nets.operator.degree(patch),
        }
    }
    /// Every patch's degree.
    pub fn degrees(&self) -> &[u8] {
        match &self.nets {
            Nets::Stored { degrees, .. } => degrees,
            Nets::Factored(nets) => nets.operator.degrees(),
        }
    }
    /// Every net, one after the other (computed the first time for factored patches).
    pub fn points(&self) -> &[[f64; 3]] {
        match &self.nets {
            Nets::Stored { points, .. } => points,
            Nets::Factored(nets) => nets.all.get_or_init(|| {
                let offsets = self.offsets();
                count_nets(offsets.len() - 1);
                let mut points = vec![[0.0; 3]; *offsets.last().unwrap() as usize];
                for_each_net(offsets, &mut points, |p, net| {
                    let mut scratch: NetScratch = [[0.0; 3]; 36];
                    net.copy_from_slice(nets.uncounted_net_into(p, &mut scratch));
                });
                points
            }),
        }
    }
    /// Where each patch's net starts in [`BezierPatches::points`] (P + 1 entries).
    pub fn offsets(&self) -> &[u32] {
        match &self.nets {
            Nets::Stored { offsets, .. } => offsets,
            Nets::Factored(nets) => nets.operator.control_offsets(),
        }
    }
    /// The net of one patch, `b_ij` at `i (d + 1) + j` (see [`BezierPatches::points`]).
    pub fn net(&self, patch: usize) -> &[[f64; 3]] {
        let offsets = self.offsets();
        &self.points()[offsets[patch] as usize..offsets[patch + 1] as usize]
    }

    /// The net of one patch without computing the others: stored, or computed into `scratch`.
    pub fn net_with<'a>(&'a self, patch: usize, scratch: &'a mut NetScratch) -> &'a [[f64; 3]] {
        let range = |offsets: &[u32]| offsets[patch] as usize..offsets[patch + 1] as usize;
        match &self.nets {
            Nets::Stored { offsets, points, .. } => &points[range(offsets)],
            Nets::Factored(nets) => match (nets.all.get(), nets.irregular.get()) {
                (Some(all), _) => &all[range(nets.operator.control_offsets())],
                (None, Some((offsets, points))) if offsets[patch] < offsets[patch + 1] => &points[range(offsets)],
                _ => nets.net_into(patch, scratch),
            },
        }
    }

    /// Computes and keeps the nets of the patches that are not B-spline patches (a factored
    /// surface's only costly nets: 36 × (2N + 8) multiply-adds a biquintic one), in parallel, so
    /// that evaluation reads them from then on (the same bits as computing them); forgotten when
    /// the vertices move. Nothing to do for other patches.
    pub fn remember_irregular_nets(&self) {
        let Nets::Factored(nets) = &self.nets else { return };
        nets.irregular.get_or_init(|| {
            let operator = &nets.operator;
            let mut offsets = Vec::with_capacity(operator.patch_count() + 1);
            offsets.push(0u32);
            let mut irregular = 0;
            for p in 0..operator.patch_count() {
                let count = if operator.is_bspline_patch(p) { 0 } else { operator.mask(p).control_point_count() as u32 };
                irregular += usize::from(count > 0);
                offsets.push(offsets.last().copied().unwrap_or(0) + count);
            }
            count_nets(irregular);
            let mut points = vec![[0.0; 3]; offsets.last().copied().unwrap_or(0) as usize];
            let positions = operator.mesh().positions();
            for_each_net(&offsets, &mut points, |p, net| {
                if !net.is_empty() {
                    operator.patch_net_into(p, positions, net);
                }
            });
            (offsets, points)
        });
    }

    /// A factored surface's vertex positions, B-spline grids and irregular nets, once it keeps
    /// the grids and the nets ([`SmoothingOperator::remember_bspline_grids`],
    /// [`BezierPatches::remember_irregular_nets`]): scattered evaluation finds a patch's points
    /// there with two reads, without asking the operator about the patch.
    pub(crate) fn remembered_points(&self) -> Option<RememberedPoints<'_>> {
        let Nets::Factored(nets) = &self.nets else { return None };
        let (offsets, points) = nets.irregular.get()?;
        let grids = nets.operator.remembered_bspline_grids()?;
        Some(RememberedPoints { positions: nets.operator.mesh().positions(), grids, offsets, points })
    }

    /// What evaluation combines for `patch`: its Bézier net with the Bernstein basis, or, for
    /// a B-spline patch of a factored surface, its 4×4 vertex grid with the B-spline basis
    /// (no conversion to a net). Evaluation reads only these, so its results never depend on
    /// whether the nets were computed before.
    pub fn evaluation_points<'a>(&'a self, patch: usize, scratch: &'a mut NetScratch) -> (PatchBasis, &'a [[f64; 3]]) {
        if let Nets::Factored(nets) = &self.nets {
            if nets.operator.is_bspline_patch(patch) {
                scratch[..16].copy_from_slice(&nets.grid(patch));
                return (PatchBasis::CubicBSpline, &scratch[..16]);
            }
        }
        (PatchBasis::Bernstein(self.degree(patch) as u8), self.net_with(patch, scratch))
    }

    /// The basis [`BezierPatches::evaluation_points`] gives `patch`.
    pub fn evaluation_basis(&self, patch: usize) -> PatchBasis {
        match &self.nets {
            Nets::Factored(nets) if nets.operator.is_bspline_patch(patch) => PatchBasis::CubicBSpline,
            _ => PatchBasis::Bernstein(self.degree(patch) as u8),
        }
    }

    /// Position and derivatives (up to `order` ≤ 2) of `patch` at (u, v); many points at once:
    /// [`super::evaluation::evaluate_points`].
    pub fn evaluate(&self, patch: usize, u: f64, v: f64, order: usize) -> PointDerivatives {
        let mut scratch: NetScratch = [[0.0; 3]; 36];
        let (basis, points) = self.evaluation_points(patch, &mut scratch);
        match order {
            0 => evaluate_patch_on_this_cpu::<0>(basis, points, u, v),
            1 => evaluate_patch_on_this_cpu::<1>(basis, points, u, v),
            _ => evaluate_patch_on_this_cpu::<2>(basis, points, u, v),
        }
    }

    /// The same surface with every patch raised to degree `target` (≥ each patch's degree).
    pub fn elevated(&self, target: usize) -> Self {
        let mut points = Vec::new();
        for p in 0..self.patch_count() {
            let d = self.degree(p);
            assert!(target >= d, "cannot elevate degree {d} to {target}");
            let mut scratch: NetScratch = [[0.0; 3]; 36];
            let mut net = self.net_with(p, &mut scratch).to_vec();
            for from in d..target {
                net = elevate_once(&net, from);
            }
            points.extend_from_slice(&net);
        }
        Self::new(vec![target as u8; self.patch_count()], points)
    }
}

/// Degree elevation `d → d + 1` in both directions: `b'_i = (i/(d+1)) b_{i-1} + (1 − i/(d+1)) b_i`.
pub fn elevate_once(net: &[[f64; 3]], d: usize) -> Vec<[f64; 3]> {
    let n = d + 1;
    let at = |i: usize, j: usize| net[i * n + j];
    let elevate = |a: Option<[f64; 3]>, b: Option<[f64; 3]>, k: usize| -> [f64; 3] {
        let t = k as f64 / (d + 1) as f64;
        let (a, b) = (a.unwrap_or([0.0; 3]), b.unwrap_or([0.0; 3]));
        [t * a[0] + (1.0 - t) * b[0], t * a[1] + (1.0 - t) * b[1], t * a[2] + (1.0 - t) * b[2]]
    };
    // Along j, then along i.
    let mut half = vec![[0.0; 3]; n * (n + 1)];
    for i in 0..n {
        for k in 0..=n {
            let a = (k > 0).then(|| at(i, k - 1));
            let b = (k < n).then(|| at(i, k));
            half[i * (n + 1) + k] = elevate(a, b, k);
        }
    }
    let mut out = vec![[0.0; 3]; (n + 1) * (n + 1)];
    for k in 0..=n {
        for j in 0..=n {
            let a = (k > 0).then(|| half[(k - 1) * (n + 1) + j]);
            let b = (k < n).then(|| half[k * (n + 1) + j]);
            out[k * (n + 1) + j] = elevate(a, b, k);
        }
    }
    out
}
