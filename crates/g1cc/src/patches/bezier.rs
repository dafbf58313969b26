//! Tensor-product Bézier patches of any degree (up to `MAX_DEGREE`), one degree per patch,
//! nets indexed `[i][j]` with i along u, stored row by row (`b_ij` at `i (d + 1) + j`).
//! Evaluation with derivatives up to second order, and degree elevation.

use std::sync::{Arc, OnceLock};

use rayon::prelude::*;

use crate::mesh::{Mesh, MeshError, MeshResult};
use crate::schemes::acc3::bspline_patch_net;
use crate::stencils::operator::for_each_net;
use crate::stencils::SmoothingOperator;

/// The largest degree the fixed-size evaluation buffers hold.
pub const MAX_DEGREE: usize = 15;

/// Position and derivatives at one parameter point; unrequested orders stay zero.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PointDerivatives {
    pub p: [f64; 3],
    pub pu: [f64; 3],
    pub pv: [f64; 3],
    pub puu: [f64; 3],
    pub puv: [f64; 3],
    pub pvv: [f64; 3],
}

/// Bernstein values of degree `d` at `t`, with first and second derivatives.
#[derive(Clone, Copy, Debug)]
pub struct BernsteinBasis {
    pub value: [f64; MAX_DEGREE + 1],
    pub first: [f64; MAX_DEGREE + 1],
    pub second: [f64; MAX_DEGREE + 1],
}

impl BernsteinBasis {
    pub fn new(d: usize, t: f64) -> Self {
        const N: usize = MAX_DEGREE + 1;
        // The Bernstein triangle up to degree d, keeping the rows of degrees d − 1 and d − 2.
        let (mut row, mut minus1, mut minus2) = ([0.0; N], [0.0; N], [0.0; N]);
        row[0] = 1.0;
        for degree in 1..=d {
            minus2 = minus1;
            minus1 = row;
            let mut next = [0.0; N];
            for i in 0..=degree {
                next[i] = if i < degree { (1.0 - t) * row[i] } else { 0.0 } + if i > 0 { t * row[i - 1] } else { 0.0 };
            }
            row = next;
        }
        let below = |b: &[f64; N], i: usize, k: usize| if i >= k { b[i - k] } else { 0.0 };
        let df = d as f64;
        let mut first = [0.0; N];
        let mut second = [0.0; N];
        for i in 0..=d {
            first[i] = df * (below(&minus1, i, 1) - minus1[i]);
            second[i] = df * (df - 1.0) * (below(&minus2, i, 2) - 2.0 * below(&minus2, i, 1) + minus2[i]);
        }
        Self { value: row, first, second }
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
}

impl FactoredNets {
    /// `S_p · V` into `scratch`.
    fn net_into<'a>(&self, patch: usize, scratch: &'a mut NetScratch) -> &'a [[f64; 3]] {
        let (operator, positions) = (&self.operator, self.operator.mesh().positions());
        if operator.is_bspline_patch(patch) {
            let stencil = operator.stencil(patch);
            scratch[..16].copy_from_slice(&bspline_patch_net(&std::array::from_fn(|k| positions[stencil[k] as usize])));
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
        Self { nets: Nets::Factored(Box::new(FactoredNets { operator, all: OnceLock::new() })) }
    }

    /// Moves the vertices of a factored surface's mesh (same count, all finite) and follows
    /// them. The patches of [`BezierPatches::new`] have no vertices to move.
    pub fn move_vertices(&mut self, positions: Vec<[f64; 3]>) -> MeshResult<()> {
        match &mut self.nets {
            Nets::Factored(nets) => {
                // Shared only with clones of this surface, which keep their own vertices.
                Arc::make_mut(&mut nets.operator).move_vertices(positions)?;
                nets.all = OnceLock::new();
                Ok(())
            }
            Nets::Stored { .. } => Err(MeshError::Invalid("patches given as nets have no vertices to move".into())),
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

    pub fn patch_count(&self) -> usize {
        match &self.nets {
            Nets::Stored { degrees, .. } => degrees.len(),
            Nets::Factored(nets) => nets.operator.patch_count(),
        }
    }
    pub fn degree(&self, patch: usize) -> usize {
        match &self.nets {
            Nets::Stored { degrees, .. } => degrees[patch] as usize,
            Nets::Factored(nets) => nets.operator.degree(patch),
        }
    }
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
                let mut points = vec![[0.0; 3]; *offsets.last().unwrap() as usize];
                for_each_net(offsets, &mut points, |p, net| {
                    let mut scratch: NetScratch = [[0.0; 3]; 36];
                    net.copy_from_slice(self.net_with(p, &mut scratch));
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
            Nets::Factored(nets) => match nets.all.get() {
                Some(all) => &all[range(nets.operator.control_offsets())],
                None => nets.net_into(patch, scratch),
            },
        }
    }

    /// Position and derivatives of `patch` at (u, v) from precomputed bases.
    pub fn evaluate_with(&self, patch: usize, bu: &BernsteinBasis, bv: &BernsteinBasis, order: usize) -> PointDerivatives {
        let d = self.degree(patch);
        let mut scratch: NetScratch = [[0.0; 3]; 36];
        let net = self.net_with(patch, &mut scratch);
        let mut out = PointDerivatives::default();
        for i in 0..=d {
            let row = &net[i * (d + 1)..(i + 1) * (d + 1)];
            // Contract over j first: q = Σ_j B_j(v) b_ij and its v derivatives.
            let mut q = [0.0; 3];
            let mut qv = [0.0; 3];
            let mut qvv = [0.0; 3];
            for (j, b) in row.iter().enumerate() {
                for c in 0..3 {
                    q[c] += bv.value[j] * b[c];
                    if order >= 1 {
                        qv[c] += bv.first[j] * b[c];
                    }
                    if order >= 2 {
                        qvv[c] += bv.second[j] * b[c];
                    }
                }
            }
            for c in 0..3 {
                out.p[c] += bu.value[i] * q[c];
                if order >= 1 {
                    out.pu[c] += bu.first[i] * q[c];
                    out.pv[c] += bu.value[i] * qv[c];
                }
                if order >= 2 {
                    out.puu[c] += bu.second[i] * q[c];
                    out.puv[c] += bu.first[i] * qv[c];
                    out.pvv[c] += bu.value[i] * qvv[c];
                }
            }
        }
        out
    }

    /// Position and derivatives (up to `order` ≤ 2) of `patch` at (u, v).
    pub fn evaluate(&self, patch: usize, u: f64, v: f64, order: usize) -> PointDerivatives {
        let d = self.degree(patch);
        self.evaluate_with(patch, &BernsteinBasis::new(d, u), &BernsteinBasis::new(d, v), order)
    }

    /// Evaluation of `patch` on the tensor grid of parameters whose bases are `bu` × `bv`, into
    /// `out[a · bv.len() + b]`: each net row is contracted with the v bases once, so a grid
    /// costs about (d + 1) multiply-adds per point and output.
    pub fn evaluate_grid_with(
        &self,
        patch: usize,
        bu: &[BernsteinBasis],
        bv: &[BernsteinBasis],
        order: usize,
        out: &mut [PointDerivatives],
    ) {
        assert_eq!(out.len(), bu.len() * bv.len());
        // One kernel per order, so that the loops carry no tests of what to compute.
        match order {
            0 => self.grid_kernel::<0>(patch, bu, bv, out),
            1 => self.grid_kernel::<1>(patch, bu, bv, out),
            _ => self.grid_kernel::<2>(patch, bu, bv, out),
        }
    }

    fn grid_kernel<const ORDER: usize>(&self, patch: usize, bu: &[BernsteinBasis], bv: &[BernsteinBasis], out: &mut [PointDerivatives]) {
        thread_local! {
            // rows[i · nv + b] = (Σ_j B_j(v_b) b_ij, its first and second v derivatives), kept
            // per thread: a fresh buffer per patch costs as much as a small grid.
            static ROWS: std::cell::RefCell<Vec<[[f64; 3]; 3]>> = const { std::cell::RefCell::new(Vec::new()) };
        }
        let mut scratch: NetScratch = [[0.0; 3]; 36];
        let net = self.net_with(patch, &mut scratch);
        let grid = GridOfPatch { net, degree: self.degree(patch), bu, bv };
        ROWS.with_borrow_mut(|rows| {
            #[cfg(target_arch = "x86_64")]
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU has AVX2, checked just above.
                unsafe { contract_grid_avx2::<ORDER>(grid, rows, out) };
                return;
            }
            contract_grid::<ORDER>(grid, rows, out);
        });
    }

    /// Evaluation at many (patch, u, v) at once, in parallel.
    pub fn evaluate_many(&self, patches: &[u32], u: &[f64], v: &[f64], order: usize) -> Vec<PointDerivatives> {
        assert!(patches.len() == u.len() && u.len() == v.len(), "patch ids, u and v must have the same length");
        patches
            .par_iter()
            .zip(u.par_iter().zip(v.par_iter()))
            .with_min_len(1024)
            .map(|(&p, (&u, &v))| self.evaluate(p as usize, u, v, order))
            .collect()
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

/// One patch's net and degree, and the bases of a grid's parameters along u and v.
#[derive(Clone, Copy)]
struct GridOfPatch<'a> {
    net: &'a [[f64; 3]],
    degree: usize,
    bu: &'a [BernsteinBasis],
    bv: &'a [BernsteinBasis],
}

/// The grid evaluation (see [`BezierPatches::evaluate_grid_with`]), with `rows` as scratch.
/// Degrees 3 and 5 (a surface's patches) get code of their own, whose loops the compiler
/// unrolls: the same arithmetic in the same order, so the same bits.
#[inline(always)]
fn contract_grid<const ORDER: usize>(grid: GridOfPatch, rows: &mut Vec<[[f64; 3]; 3]>, out: &mut [PointDerivatives]) {
    match grid.degree {
        3 => contract_net_rows::<ORDER>(GridOfPatch { degree: 3, ..grid }, rows, out),
        5 => contract_net_rows::<ORDER>(GridOfPatch { degree: 5, ..grid }, rows, out),
        _ => contract_net_rows::<ORDER>(grid, rows, out),
    }
}

/// [`contract_grid`] at one degree: each net row contracted with the v bases once, then those
/// with the u bases.
#[inline(always)]
fn contract_net_rows<const ORDER: usize>(grid: GridOfPatch, rows: &mut Vec<[[f64; 3]; 3]>, out: &mut [PointDerivatives]) {
    let GridOfPatch { net, degree: d, bu, bv } = grid;
    let nv = bv.len();
    rows.resize((d + 1) * nv, [[0.0; 3]; 3]);
    for i in 0..=d {
        let row = &net[i * (d + 1)..(i + 1) * (d + 1)];
        for (b, basis) in bv.iter().enumerate() {
            let mut q = [[0.0; 3]; 3];
            for (j, point) in row.iter().enumerate() {
                for c in 0..3 {
                    q[0][c] += basis.value[j] * point[c];
                    if ORDER >= 1 {
                        q[1][c] += basis.first[j] * point[c];
                    }
                    if ORDER >= 2 {
                        q[2][c] += basis.second[j] * point[c];
                    }
                }
            }
            rows[i * nv + b] = q;
        }
    }
    for (a, basis) in bu.iter().enumerate() {
        for b in 0..nv {
            let mut result = PointDerivatives::default();
            for i in 0..=d {
                let q = &rows[i * nv + b];
                let (value, first, second) = (basis.value[i], basis.first[i], basis.second[i]);
                for c in 0..3 {
                    result.p[c] += value * q[0][c];
                    if ORDER >= 1 {
                        result.pu[c] += first * q[0][c];
                        result.pv[c] += value * q[1][c];
                    }
                    if ORDER >= 2 {
                        result.puu[c] += second * q[0][c];
                        result.puv[c] += first * q[1][c];
                        result.pvv[c] += value * q[2][c];
                    }
                }
            }
            out[a * nv + b] = result;
        }
    }
}

/// [`contract_grid`] compiled for AVX2 (four lanes instead of two), chosen at run time so that
/// the binary still runs on any x86-64. Multiplies and adds stay separate (no FMA), so the
/// results are the same bits on either path.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn contract_grid_avx2<const ORDER: usize>(grid: GridOfPatch, rows: &mut Vec<[[f64; 3]; 3]>, out: &mut [PointDerivatives]) {
    contract_grid::<ORDER>(grid, rows, out)
}
