//! The arithmetic of evaluation, in one place: the bases (Bernstein of any degree, uniform
//! cubic B-spline) and the tensor contractions for one point, for a few points of one patch
//! at once, and for a grid.
//!
//! Every path sums the same products in the same order: `q_i = Σ_j B_j(v) p_ij` over j
//! ascending from 0, then `Σ_i B_i(u) q_i` over i ascending from 0, each term added by a fused
//! multiply-add (`mul_add`, one rounding per term: the AVX2 kernels' FMA instructions do the
//! same), with each basis value computed by one function. So a point has the same bits
//! whichever path evaluates it.
//! (Terms with a zero basis value beyond a patch's degree add exactly nothing: a sum started at
//! +0 is never −0.)

use std::sync::OnceLock;

use crate::patches::bezier::{PatchBasis, PointDerivatives, MAX_DEGREE};

/// Basis values at one parameter with first and second derivatives, `MAX_DEGREE + 1` entries
/// (zero beyond the basis' size): Bernstein polynomials of a degree, or the four uniform cubic
/// B-splines.
#[derive(Clone, Copy, Debug)]
pub struct ParameterBasis {
    /// The basis functions.
    pub value: [f64; MAX_DEGREE + 1],
    /// Their first derivatives.
    pub first: [f64; MAX_DEGREE + 1],
    /// Their second derivatives.
    pub second: [f64; MAX_DEGREE + 1],
}

impl ParameterBasis {
    /// The basis of `kind` at `t`.
    pub fn new(kind: PatchBasis, t: f64) -> Self {
        let [value, first, second] = match kind {
            PatchBasis::Bernstein(d) => bernstein_lanes::<{ MAX_DEGREE + 1 }, 1>(d as usize, [t]),
            PatchBasis::CubicBSpline => pad(bspline_lanes::<1>([t])),
        }
        .map(|basis| basis.map(|[value]| value));
        Self { value, first, second }
    }
}

fn pad<const L: usize>(basis: [[[f64; L]; 4]; 3]) -> [[[f64; L]; MAX_DEGREE + 1]; 3] {
    basis.map(|b| std::array::from_fn(|i| if i < 4 { b[i] } else { [0.0; L] }))
}

/// Bernstein values of degree `d` with first and second derivatives at `L` parameters at once,
/// `[order][i][lane]`, in `N ≥ d + 1` entries (zero beyond d). Each lane is computed alone, so
/// L only changes the speed, never the bits.
#[inline(always)]
pub(crate) fn bernstein_lanes<const N: usize, const L: usize>(d: usize, t: [f64; L]) -> [[[f64; L]; N]; 3] {
    // The Bernstein triangle up to degree d, keeping the rows of degrees d − 1 and d − 2.
    let (mut row, mut minus1, mut minus2) = ([[0.0; L]; N], [[0.0; L]; N], [[0.0; L]; N]);
    row[0] = [1.0; L];
    let s = t.map(|t| 1.0 - t);
    // Half-open ranges: the compiler unrolls them completely for a constant degree (inclusive
    // ranges kept the loops, and the rows in memory).
    for degree in 1..d + 1 {
        minus2 = minus1;
        minus1 = row;
        let mut next = [[0.0; L]; N];
        for i in 0..degree + 1 {
            for lane in 0..L {
                next[i][lane] = if i < degree { s[lane] * row[i][lane] } else { 0.0 }
                    + if i > 0 { t[lane] * row[i - 1][lane] } else { 0.0 };
            }
        }
        row = next;
    }
    let below = |b: &[[f64; L]; N], i: usize, k: usize, lane: usize| if i >= k { b[i - k][lane] } else { 0.0 };
    let df = d as f64;
    let mut first = [[0.0; L]; N];
    let mut second = [[0.0; L]; N];
    for i in 0..d + 1 {
        for lane in 0..L {
            first[i][lane] = df * (below(&minus1, i, 1, lane) - minus1[i][lane]);
            second[i][lane] =
                df * (df - 1.0) * (below(&minus2, i, 2, lane) - 2.0 * below(&minus2, i, 1, lane) + minus2[i][lane]);
        }
    }
    [row, first, second]
}

/// The uniform cubic B-spline basis `N_0..N_3` on one knot span with first and second
/// derivatives at `L` parameters, `[order][i][lane]`: the basis of a regular face's 4×4
/// vertex grid (`N_0(t) = (1 − t)³/6`, `N_1(t) = t³/2 − t² + 2/3`, `N_3(t) = t³/6`).
/// Multiplications by the rounded 1/6 and 2/3, never divisions: eight divisions a point waited
/// for the divider (the hottest instructions of a lone point under `perf annotate`).
#[inline(always)]
pub(crate) fn bspline_lanes<const L: usize>(t: [f64; L]) -> [[[f64; L]; 4]; 3] {
    const SIXTH: f64 = 1.0 / 6.0;
    const TWO_THIRDS: f64 = 2.0 / 3.0;
    let mut out = [[[0.0; L]; 4]; 3];
    for lane in 0..L {
        let t = t[lane];
        let s = 1.0 - t;
        let (t2, s2) = (t * t, s * s);
        let (t3, s3) = (t2 * t, s2 * s);
        out[0][0][lane] = s3 * SIXTH;
        out[0][1][lane] = (0.5 * t3 - t2) + TWO_THIRDS;
        out[0][2][lane] = (0.5 * s3 - s2) + TWO_THIRDS;
        out[0][3][lane] = t3 * SIXTH;
        out[1][0][lane] = -0.5 * s2;
        out[1][1][lane] = 1.5 * t2 - 2.0 * t;
        out[1][2][lane] = 2.0 * s - 1.5 * s2;
        out[1][3][lane] = 0.5 * t2;
        out[2][0][lane] = s;
        out[2][1][lane] = 3.0 * t - 2.0;
        out[2][2][lane] = 3.0 * s - 2.0;
        out[2][3][lane] = t;
    }
    out
}

/// A basis of `N` functions, evaluated at `L` parameters at once.
pub(crate) trait LaneBasis<const N: usize> {
    fn at<const L: usize>(t: [f64; L]) -> [[[f64; L]; N]; 3];
}

/// Bernstein polynomials of degree `N − 1`.
pub(crate) struct Bernstein;
impl<const N: usize> LaneBasis<N> for Bernstein {
    #[inline(always)]
    fn at<const L: usize>(t: [f64; L]) -> [[[f64; L]; N]; 3] {
        bernstein_lanes::<N, L>(N - 1, t)
    }
}

/// The uniform cubic B-splines.
pub(crate) struct CubicBSpline;
impl LaneBasis<4> for CubicBSpline {
    #[inline(always)]
    fn at<const L: usize>(t: [f64; L]) -> [[[f64; L]; 4]; 3] {
        bspline_lanes::<L>(t)
    }
}

/// A patch's points by coordinate and column: `columns[c][j][i]` is coordinate c of `p_ij`, so
/// that the rows i of one column are consecutive in memory.
pub(crate) type NetColumns<const N: usize> = [[[f64; N]; N]; 3];

/// `points` (`p_ij` at `i N + j`, fewer than N² left zero) as [`NetColumns`].
#[inline(always)]
pub(crate) fn net_columns<const N: usize>(points: &[[f64; 3]], degree: usize) -> NetColumns<N> {
    let mut columns = [[[0.0; N]; N]; 3];
    let n = degree + 1;
    for i in 0..n {
        for j in 0..n {
            for c in 0..3 {
                columns[c][j][i] = points[i * n + j][c];
            }
        }
    }
    columns
}

/// Position and derivatives up to `ORDER` at `L` points of one patch, from their bases
/// `[order][i][lane]`: `out[derivative][c][lane]`, derivatives in the order of
/// [`PointDerivatives`].
#[inline(always)]
pub(crate) fn contract_lanes<const N: usize, const L: usize, const ORDER: usize>(
    columns: &NetColumns<N>,
    bu: &[[[f64; L]; N]; 3],
    bv: &[[[f64; L]; N]; 3],
) -> [[[f64; L]; 3]; 6] {
    contract::<N, L, ORDER>(|c, j| std::array::from_fn(|i| [columns[c][j][i]; L]), bu, bv)
}

/// The one contraction: `column(c, j)[i][lane]` is coordinate c of point `p_ij` of lane's patch.
///
/// Each coordinate's six sums are made apart ([`coordinate_sums`]) and then put in place: an
/// array of all eighteen (576 bytes at four lanes) made zero first was cleared by a call to
/// `memset` at every group of points (9% of the samples of second derivatives on grouped points
/// of the 10k torus; `docs/performance.md`), and the three coordinates made side by side spilled
/// (twice the time). The sums and their order are the same.
#[inline(always)]
fn contract<const N: usize, const L: usize, const ORDER: usize>(
    column: impl Fn(usize, usize) -> [[f64; L]; N],
    bu: &[[[f64; L]; N]; 3],
    bv: &[[[f64; L]; N]; 3],
) -> [[[f64; L]; 3]; 6] {
    let mut out = std::mem::MaybeUninit::<[[[f64; L]; 3]; 6]>::uninit();
    let entries = out.as_mut_ptr().cast::<[f64; L]>();
    for c in 0..3 {
        let sums = coordinate_sums::<N, L, ORDER>(&column, c, bu, bv);
        for (d, sum) in sums.into_iter().enumerate() {
            // SAFETY: entry (d, c) of the 6 × 3 entries, inside `out`.
            unsafe { entries.add(3 * d + c).write(sum) };
        }
    }
    // SAFETY: the loops above wrote all 6 × 3 entries.
    unsafe { out.assume_init() }
}

/// Coordinate `c` of the six derivatives [`contract`] makes, in its order of derivatives.
#[inline(always)]
fn coordinate_sums<const N: usize, const L: usize, const ORDER: usize>(
    column: &impl Fn(usize, usize) -> [[f64; L]; N],
    c: usize,
    bu: &[[[f64; L]; N]; 3],
    bv: &[[[f64; L]; N]; 3],
) -> [[f64; L]; 6] {
    let mut q = [[[0.0; L]; N]; 3];
    for j in 0..N {
        let column = column(c, j);
        for i in 0..N {
            for lane in 0..L {
                q[0][i][lane] = bv[0][j][lane].mul_add(column[i][lane], q[0][i][lane]);
                if ORDER >= 1 {
                    q[1][i][lane] = bv[1][j][lane].mul_add(column[i][lane], q[1][i][lane]);
                }
                if ORDER >= 2 {
                    q[2][i][lane] = bv[2][j][lane].mul_add(column[i][lane], q[2][i][lane]);
                }
            }
        }
    }
    let mut sums = [[0.0; L]; 6];
    for i in 0..N {
        for lane in 0..L {
            sums[0][lane] = bu[0][i][lane].mul_add(q[0][i][lane], sums[0][lane]);
            if ORDER >= 1 {
                sums[1][lane] = bu[1][i][lane].mul_add(q[0][i][lane], sums[1][lane]);
                sums[2][lane] = bu[0][i][lane].mul_add(q[1][i][lane], sums[2][lane]);
            }
            if ORDER >= 2 {
                sums[3][lane] = bu[2][i][lane].mul_add(q[0][i][lane], sums[3][lane]);
                sums[4][lane] = bu[1][i][lane].mul_add(q[1][i][lane], sums[4][lane]);
                sums[5][lane] = bu[0][i][lane].mul_add(q[2][i][lane], sums[5][lane]);
            }
        }
    }
    sums
}

/// One point of a patch of `N` × `N` points with basis `B`, straight from the points as they
/// are stored (`point(i N + j)` is `p_ij`, coordinates together): the sums of [`contract`] for one
/// lane, without arranging the points by column first (what a lone point on a patch costs).
#[inline(always)]
pub(crate) fn point_on_rows<const N: usize, B: LaneBasis<N>, const ORDER: usize>(
    point: impl Fn(usize) -> [f64; 3],
    u: f64,
    v: f64,
) -> PointDerivatives {
    let (bu, bv) = (B::at([u]), B::at([v]));
    // The three coordinates (and a zero) side by side in one vector.
    let mut out = [[0.0; 4]; 6];
    for i in 0..N {
        let mut q = [[0.0; 4]; 3];
        for j in 0..N {
            let p = point(i * N + j);
            let p = [p[0], p[1], p[2], 0.0];
            for c in 0..4 {
                q[0][c] = bv[0][j][0].mul_add(p[c], q[0][c]);
                if ORDER >= 1 {
                    q[1][c] = bv[1][j][0].mul_add(p[c], q[1][c]);
                }
                if ORDER >= 2 {
                    q[2][c] = bv[2][j][0].mul_add(p[c], q[2][c]);
                }
            }
        }
        for c in 0..4 {
            out[0][c] = bu[0][i][0].mul_add(q[0][c], out[0][c]);
            if ORDER >= 1 {
                out[1][c] = bu[1][i][0].mul_add(q[0][c], out[1][c]);
                out[2][c] = bu[0][i][0].mul_add(q[1][c], out[2][c]);
            }
            if ORDER >= 2 {
                out[3][c] = bu[2][i][0].mul_add(q[0][c], out[3][c]);
                out[4][c] = bu[1][i][0].mul_add(q[1][c], out[4][c]);
                out[5][c] = bu[0][i][0].mul_add(q[2][c], out[5][c]);
            }
        }
    }
    let at = |k: usize| [out[k][0], out[k][1], out[k][2]];
    PointDerivatives { p: at(0), pu: at(1), pv: at(2), puu: at(3), puv: at(4), pvv: at(5) }
}

/// [`point_on_rows`] with AVX2 intrinsics: the three coordinates of a point are the lanes of
/// one 256-bit register (the fourth is never read back), loaded with a mask so that nothing
/// beyond a point is read. Fused multiply-adds, lane by lane the `mul_add`s of [`point_on_rows`]
/// in its order: the same bits.
///
/// # Safety
/// The CPU has AVX2 and FMA, and `point(k)` points at three readable f64 for every k < N².
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(crate) unsafe fn point_on_rows_avx2<const N: usize, B: LaneBasis<N>, const ORDER: usize>(
    point: impl Fn(usize) -> *const f64,
    u: f64,
    v: f64,
) -> PointDerivatives {
    use std::arch::x86_64::*;
    // Each parameter's basis alone: computed as the two lanes of one array, the values went
    // through memory and were read back across two stores (a stalled store forwarding, the
    // hottest instruction of a lone point under `perf annotate`).
    let (bu, bv) = (B::at([u]), B::at([v]));
    unsafe {
        let mask = _mm256_setr_epi64x(-1, -1, -1, 0);
        let zero = _mm256_setzero_pd();
        let mut out = [zero; 6];
        for i in 0..N {
            let mut q = [zero; 3];
            for j in 0..N {
                let p = _mm256_maskload_pd(point(i * N + j), mask);
                q[0] = _mm256_fmadd_pd(_mm256_set1_pd(bv[0][j][0]), p, q[0]);
                if ORDER >= 1 {
                    q[1] = _mm256_fmadd_pd(_mm256_set1_pd(bv[1][j][0]), p, q[1]);
                }
                if ORDER >= 2 {
                    q[2] = _mm256_fmadd_pd(_mm256_set1_pd(bv[2][j][0]), p, q[2]);
                }
            }
            let (value, first, second) = (_mm256_set1_pd(bu[0][i][0]), _mm256_set1_pd(bu[1][i][0]), _mm256_set1_pd(bu[2][i][0]));
            out[0] = _mm256_fmadd_pd(value, q[0], out[0]);
            if ORDER >= 1 {
                out[1] = _mm256_fmadd_pd(first, q[0], out[1]);
                out[2] = _mm256_fmadd_pd(value, q[1], out[2]);
            }
            if ORDER >= 2 {
                out[3] = _mm256_fmadd_pd(second, q[0], out[3]);
                out[4] = _mm256_fmadd_pd(first, q[1], out[4]);
                out[5] = _mm256_fmadd_pd(value, q[2], out[5]);
            }
        }
        let lanes = |r: __m256d| {
            let mut a = [0.0; 4];
            _mm256_storeu_pd(a.as_mut_ptr(), r);
            [a[0], a[1], a[2]]
        };
        PointDerivatives { p: lanes(out[0]), pu: lanes(out[1]), pv: lanes(out[2]), puu: lanes(out[3]), puv: lanes(out[4]), pvv: lanes(out[5]) }
    }
}

/// Lane `lane` of [`contract_lanes`]' output as one point.
#[inline(always)]
pub(crate) fn lane_point<const L: usize>(out: &[[[f64; L]; 3]; 6], lane: usize) -> PointDerivatives {
    let at = |k: usize| [out[k][0][lane], out[k][1][lane], out[k][2][lane]];
    PointDerivatives { p: at(0), pu: at(1), pv: at(2), puu: at(3), puv: at(4), pvv: at(5) }
}

/// One point of a patch of `N` × `N` points with basis `B`.
#[inline(always)]
pub(crate) fn point_on_columns<const N: usize, B: LaneBasis<N>, const ORDER: usize>(
    columns: &NetColumns<N>,
    u: f64,
    v: f64,
) -> PointDerivatives {
    lane_point(&contract_lanes::<N, 1, ORDER>(columns, &B::at([u]), &B::at([v])), 0)
}

/// [`evaluate_patch`] with the CPU's fused multiply-add instructions when it has them (a
/// `mul_add` outside code compiled for them is a call into the C library per term).
pub(crate) fn evaluate_patch_on_this_cpu<const ORDER: usize>(basis: PatchBasis, points: &[[f64; 3]], u: f64, v: f64) -> PointDerivatives {
    #[cfg(target_arch = "x86_64")]
    if crate::cpu::use_avx2_fma() {
        // SAFETY: the CPU has AVX2 and FMA, checked by use_avx2_fma.
        return unsafe { evaluate_patch_avx2::<ORDER>(basis, points, u, v) };
    }
    evaluate_patch::<ORDER>(basis, points, u, v)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn evaluate_patch_avx2<const ORDER: usize>(basis: PatchBasis, points: &[[f64; 3]], u: f64, v: f64) -> PointDerivatives {
    evaluate_patch::<ORDER>(basis, points, u, v)
}

/// Position and derivatives up to `ORDER` at (u, v) of a patch given by its basis and points
/// (`p_ij` at `i (d + 1) + j`). Inlined, so that it takes the instruction set of its caller.
#[inline(always)]
pub(crate) fn evaluate_patch<const ORDER: usize>(basis: PatchBasis, points: &[[f64; 3]], u: f64, v: f64) -> PointDerivatives {
    const MAX: usize = MAX_DEGREE + 1;
    match basis {
        PatchBasis::CubicBSpline => point_on_rows::<4, CubicBSpline, ORDER>(|k| points[k], u, v),
        PatchBasis::Bernstein(3) => point_on_rows::<4, Bernstein, ORDER>(|k| points[k], u, v),
        PatchBasis::Bernstein(5) => point_on_rows::<6, Bernstein, ORDER>(|k| points[k], u, v),
        // Other degrees (elevated or given nets) in the largest arrays, zero-padded.
        PatchBasis::Bernstein(d) => {
            let (bu, bv) = (bernstein_lanes::<MAX, 1>(d as usize, [u]), bernstein_lanes::<MAX, 1>(d as usize, [v]));
            lane_point(&contract_lanes::<MAX, 1, ORDER>(&net_columns::<MAX>(points, d as usize), &bu, &bv), 0)
        }
    }
}

/// The bases of a grid's parameters along u and v, for each kind of patch basis, made when a
/// patch of that kind first asks.
pub struct GridBases {
    u: Vec<f64>,
    v: Vec<f64>,
    /// Index: Bernstein degree d at d, the cubic B-spline after them.
    by_kind: [OnceLock<(Vec<ParameterBasis>, Vec<ParameterBasis>)>; MAX_DEGREE + 2],
}

impl GridBases {
    /// The grid `u × v` (row a of the grid at `u[a]`).
    pub fn new(u: Vec<f64>, v: Vec<f64>) -> Self {
        Self { u, v, by_kind: std::array::from_fn(|_| OnceLock::new()) }
    }
    /// The grid's u parameters.
    pub fn u(&self) -> &[f64] {
        &self.u
    }
    /// The grid's v parameters.
    pub fn v(&self) -> &[f64] {
        &self.v
    }
    /// The bases along u and along v for patches of `kind`.
    pub fn of(&self, kind: PatchBasis) -> (&[ParameterBasis], &[ParameterBasis]) {
        let index = match kind {
            PatchBasis::Bernstein(d) => d as usize,
            PatchBasis::CubicBSpline => MAX_DEGREE + 1,
        };
        let (u, v) = self.by_kind[index].get_or_init(|| {
            let bases = |ts: &[f64]| ts.iter().map(|&t| ParameterBasis::new(kind, t)).collect();
            (bases(&self.u), bases(&self.v))
        });
        (u, v)
    }
}

/// One patch's points, their degree (3 for the B-spline grid) and the bases of a grid.
#[derive(Clone, Copy)]
pub(crate) struct GridOfPatch<'a> {
    pub points: &'a [[f64; 3]],
    pub degree: usize,
    pub bu: &'a [ParameterBasis],
    pub bv: &'a [ParameterBasis],
}

/// The grid evaluation of one patch, point (a, b) handed to `emit(a · bv.len() + b, point)`
/// as soon as it is computed, with `rows` as scratch: each
/// row of points contracted with the v bases once (about d + 1 multiply-adds per point and
/// output), then with the u bases. Degrees 3 and 5 get code of their own (loops unrolled), and
/// AVX2 and FMA when the CPU has them (fused multiply-adds on either path, `mul_add` in the
/// portable one: the same bits).
pub(crate) fn contract_grid<const ORDER: usize>(grid: GridOfPatch, rows: &mut Vec<[[f64; 3]; 3]>, emit: impl FnMut(usize, &PointDerivatives)) {
    #[cfg(target_arch = "x86_64")]
    if crate::cpu::use_avx2_fma() {
        // SAFETY: the CPU has AVX2 and FMA, checked by use_avx2_fma.
        unsafe { contract_grid_avx2::<ORDER>(grid, rows, emit) };
        return;
    }
    contract_grid_by_degree::<ORDER>(grid, rows, emit);
}

#[inline(always)]
fn contract_grid_by_degree<const ORDER: usize>(grid: GridOfPatch, rows: &mut Vec<[[f64; 3]; 3]>, emit: impl FnMut(usize, &PointDerivatives)) {
    match grid.degree {
        3 => contract_grid_rows::<ORDER>(GridOfPatch { degree: 3, ..grid }, rows, emit),
        5 => contract_grid_rows::<ORDER>(GridOfPatch { degree: 5, ..grid }, rows, emit),
        _ => contract_grid_rows::<ORDER>(grid, rows, emit),
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn contract_grid_avx2<const ORDER: usize>(grid: GridOfPatch, rows: &mut Vec<[[f64; 3]; 3]>, emit: impl FnMut(usize, &PointDerivatives)) {
    contract_grid_by_degree::<ORDER>(grid, rows, emit)
}

#[inline(always)]
fn contract_grid_rows<const ORDER: usize>(grid: GridOfPatch, rows: &mut Vec<[[f64; 3]; 3]>, mut emit: impl FnMut(usize, &PointDerivatives)) {
    let GridOfPatch { points, degree: d, bu, bv } = grid;
    let nv = bv.len();
    rows.resize((d + 1) * nv, [[0.0; 3]; 3]);
    for i in 0..d + 1 {
        let row = &points[i * (d + 1)..(i + 1) * (d + 1)];
        for (b, basis) in bv.iter().enumerate() {
            let mut q = [[0.0; 3]; 3];
            for (j, point) in row.iter().enumerate() {
                for c in 0..3 {
                    q[0][c] = basis.value[j].mul_add(point[c], q[0][c]);
                    if ORDER >= 1 {
                        q[1][c] = basis.first[j].mul_add(point[c], q[1][c]);
                    }
                    if ORDER >= 2 {
                        q[2][c] = basis.second[j].mul_add(point[c], q[2][c]);
                    }
                }
            }
            rows[i * nv + b] = q;
        }
    }
    for (a, basis) in bu.iter().enumerate() {
        for b in 0..nv {
            let mut result = PointDerivatives::default();
            for i in 0..d + 1 {
                let q = &rows[i * nv + b];
                let (value, first, second) = (basis.value[i], basis.first[i], basis.second[i]);
                for c in 0..3 {
                    result.p[c] = value.mul_add(q[0][c], result.p[c]);
                    if ORDER >= 1 {
                        result.pu[c] = first.mul_add(q[0][c], result.pu[c]);
                        result.pv[c] = value.mul_add(q[1][c], result.pv[c]);
                    }
                    if ORDER >= 2 {
                        result.puu[c] = second.mul_add(q[0][c], result.puu[c]);
                        result.puv[c] = first.mul_add(q[1][c], result.puv[c]);
                        result.pvv[c] = value.mul_add(q[2][c], result.pvv[c]);
                    }
                }
            }
            emit(a * nv + b, &result);
        }
    }
}
