//! Differential geometry of a parametric surface point from its derivatives: unit normal, Gauss
//! and mean curvature, principal curvatures and directions.
//!
//! Sign convention: the normal is `n = Pu × Pv / |Pu × Pv|` and the second fundamental form is
//! `L = Puu·n, M = Puv·n, N = Pvv·n`, so a sphere whose normals point outward has H = −1/r,
//! K = 1/r². Principal curvatures are ordered `k1 ≥ k2`.

use super::bezier::PointDerivatives;

#[inline(always)]
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
#[inline(always)]
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// A power of two `2^-e` that brings the largest |component| of `values` into [1, 2) (1 when
/// they are all zero or one is not finite). Multiplying by it is exact, so quantities computed
/// from scaled vectors and scaled back have the bits they would have unscaled, wherever those
/// did not overflow or underflow: normals and curvatures do not depend on the size of the mesh
/// (a mesh scaled by 1e100 or 1e-80 keeps its normals instead of getting zeros or NaN).
#[inline(always)]
fn power_of_two_scale<const K: usize>(values: [[f64; 3]; K]) -> f64 {
    // Indexed loops, as in the eight-lane form (`flatten` does not unroll).
    let mut largest = 0.0f64;
    for vector in &values {
        for x in vector {
            largest = largest.max(x.abs());
        }
    }
    if !(largest > 0.0 && largest.is_finite()) {
        return 1.0;
    }
    // The binary exponent of `largest` (-1023 for a subnormal), kept where 2^-e is normal.
    let exponent = (((largest.to_bits() >> 52) & 0x7ff) as i64 - 1023).clamp(-1022, 1022);
    f64::from_bits(((1023 - exponent) as u64) << 52)
}

#[inline(always)]
fn scaled(a: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

#[inline(always)]
fn unit(a: [f64; 3]) -> [f64; 3] {
    let a = scaled(a, power_of_two_scale([a]));
    let length = dot(a, a).sqrt();
    if length > 0.0 { [a[0] / length, a[1] / length, a[2] / length] } else { [0.0; 3] }
}

/// Unit normal `Pu × Pv / |Pu × Pv|` (zero where the parametrisation degenerates), from the
/// tangents scaled by powers of two first, so that their cross product cannot overflow.
#[inline(always)]
pub fn unit_normal(d: &PointDerivatives) -> [f64; 3] {
    unit(cross(scaled(d.pu, power_of_two_scale([d.pu])), scaled(d.pv, power_of_two_scale([d.pv]))))
}

/// Curvature quantities at a point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Curvature {
    /// Gaussian curvature K = k1 k2.
    pub gauss: f64,
    /// Mean curvature H = (k1 + k2) / 2.
    pub mean: f64,
    /// The larger principal curvature.
    pub k1: f64,
    /// The smaller principal curvature.
    pub k2: f64,
    /// The unit principal direction (a tangent vector) of k1.
    pub direction1: [f64; 3],
    /// The unit principal direction of k2.
    pub direction2: [f64; 3],
}

/// The unit normal and the two fundamental forms `(E, F, G)`, `(L, M, N)` at a point, `None`
/// where the first is degenerate.
#[inline(always)]
fn fundamental_forms(d: &PointDerivatives) -> ([f64; 3], Option<([f64; 3], [f64; 3])>) {
    let n = unit_normal(d);
    let (e, f, g) = (dot(d.pu, d.pu), dot(d.pu, d.pv), dot(d.pv, d.pv));
    if e * g - f * f <= 0.0 {
        return (n, None);
    }
    (n, Some(([e, f, g], [dot(d.puu, n), dot(d.puv, n), dot(d.pvv, n)])))
}

#[inline(always)]
fn gauss_and_mean([e, f, g]: [f64; 3], [l, m, nn]: [f64; 3]) -> (f64, f64) {
    let det = e * g - f * f;
    ((l * nn - m * m) / det, (e * nn - 2.0 * f * m + g * l) / (2.0 * det))
}

/// The derivatives multiplied by one power of two `s` (from the tangents), and `s`: curvatures
/// computed from them are the true ones times `1/s²` (Gauss) or `1/s` (mean, principal), an
/// exact rescaling.
#[inline(always)]
fn scaled_derivatives(d: &PointDerivatives) -> (PointDerivatives, f64) {
    let s = power_of_two_scale([d.pu, d.pv]);
    let scaled_d = PointDerivatives {
        p: d.p,
        pu: scaled(d.pu, s),
        pv: scaled(d.pv, s),
        puu: scaled(d.puu, s),
        puv: scaled(d.puv, s),
        pvv: scaled(d.pvv, s),
    };
    (scaled_d, s)
}

/// Unit normal, Gauss and mean curvature: what a tessellation stores, without the principal
/// directions that [`curvature`] also computes (they cost as much again).
#[inline(always)]
pub fn normal_gauss_mean(d: &PointDerivatives) -> ([f64; 3], f64, f64) {
    let (d, s) = scaled_derivatives(d);
    match fundamental_forms(&d) {
        (n, Some((first, second))) => {
            let (gauss, mean) = gauss_and_mean(first, second);
            (n, gauss * s * s, mean * s)
        }
        (n, None) => (n, 0.0, 0.0),
    }
}

/// Gauss, mean and principal curvatures from second-order derivatives.
#[inline(always)]
pub fn curvature(d: &PointDerivatives) -> Curvature {
    let (d, s) = scaled_derivatives(d);
    let d = &d;
    let (n, Some((first, second))) = fundamental_forms(d) else {
        return Curvature::default();
    };
    let ([e, f, g], [l, m, nn]) = (first, second);
    let (gauss, mean) = gauss_and_mean(first, second);
    let root = (mean * mean - gauss).max(0.0).sqrt();
    let (k1, k2) = (mean + root, mean - root);
    // Principal direction (du, dv) for k: (L − kE) du + (M − kF) dv = 0, or the same with the
    // second row; take whichever row is better conditioned.
    let direction = |k: f64| -> [f64; 3] {
        let first = [m - k * f, -(l - k * e)];
        let second = [nn - k * g, -(m - k * f)];
        let norm2 = |x: [f64; 2]| x[0] * x[0] + x[1] * x[1];
        let [du, dv] = if norm2(first) >= norm2(second) { first } else { second };
        let (du, dv) = if du == 0.0 && dv == 0.0 { (1.0, 0.0) } else { (du, dv) };
        unit([du * d.pu[0] + dv * d.pv[0], du * d.pu[1] + dv * d.pv[1], du * d.pu[2] + dv * d.pv[2]])
    };
    let direction1 = direction(k1);
    // The second direction is perpendicular to the first in the tangent plane (exact even at
    // umbilics, where any direction is principal).
    let direction2 = unit(cross(n, direction1));
    Curvature { gauss: gauss * s * s, mean: mean * s, k1: k1 * s, k2: k2 * s, direction1, direction2 }
}

/// The formulas above on eight points at once, in two groups of four, each group in the lanes of
/// AVX2 registers: `groups[h][k][c][l]` is coordinate c of derivative k (P, Pu, Pv, Puu, Puv,
/// Pvv) of point `4 h + l`. Every step is the scalar one on eight lanes, in the same order (no
/// FMA; square roots, divisions and comparisons are exact operations; NaN handled as `f64::max`
/// and the comparisons handle it), and each branch is taken per lane by a blend: the same bits as
/// the scalar formulas point by point. Each step is issued for both groups before the next: the
/// formulas are one long chain of dependent divisions and square roots (a curvature waits ~270
/// cycles on it), which the CPU runs for two groups at once only when their instructions come
/// interleaved. The helpers are compiled for AVX2 too (so that they, and the closures in them,
/// inline the intrinsics); the callers reach the entry points only on a CPU with AVX2.
#[cfg(target_arch = "x86_64")]
// Arithmetic intrinsics are safe calls inside AVX2 functions from Rust 1.87, unsafe ones on the
// oldest compiler this crate supports (1.82): the blocks stay for those.
#[allow(unused_unsafe)]
mod lanes {
    use std::arch::x86_64::*;

    /// One quantity of the eight points: the two groups' registers.
    #[derive(Clone, Copy)]
    pub(super) struct V(__m256d, __m256d);
    pub(super) type V3 = [V; 3];
    /// Derivatives of four points in lanes, `[k][c][l]`.
    pub(super) type Lanes = [[[f64; 4]; 3]; 6];

    /// `f` on each group's register.
    #[inline]
    #[target_feature(enable = "avx2")]
    unsafe fn each(a: V, f: impl Fn(__m256d) -> __m256d) -> V {
        V(f(a.0), f(a.1))
    }
    /// `f` on the two groups' registers of `a` and `b`.
    #[inline]
    #[target_feature(enable = "avx2")]
    unsafe fn each2(a: V, b: V, f: impl Fn(__m256d, __m256d) -> __m256d) -> V {
        V(f(a.0, b.0), f(a.1, b.1))
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn splat(x: f64) -> V {
        unsafe { V(_mm256_set1_pd(x), _mm256_set1_pd(x)) }
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn zero() -> V {
        unsafe { V(_mm256_setzero_pd(), _mm256_setzero_pd()) }
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn add(a: V, b: V) -> V {
        unsafe { each2(a, b, |a, b| _mm256_add_pd(a, b)) }
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn sub(a: V, b: V) -> V {
        unsafe { each2(a, b, |a, b| _mm256_sub_pd(a, b)) }
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn mul(a: V, b: V) -> V {
        unsafe { each2(a, b, |a, b| _mm256_mul_pd(a, b)) }
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn div(a: V, b: V) -> V {
        unsafe { each2(a, b, |a, b| _mm256_div_pd(a, b)) }
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn sqrt(a: V) -> V {
        unsafe { each(a, |a| _mm256_sqrt_pd(a)) }
    }
    /// Lanes set in both masks.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn and(a: V, b: V) -> V {
        unsafe { each2(a, b, |a, b| _mm256_and_pd(a, b)) }
    }
    /// `-a`: the sign flipped (as Rust's negation, also of zeros).
    #[inline]
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn neg(a: V) -> V {
        unsafe { each(a, |a| _mm256_xor_pd(a, _mm256_set1_pd(-0.0))) }
    }
    /// `a.max(b)` for `b` not NaN: `a` when it is NaN is passed over, as `f64::max` does.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn max_or_second(a: V, b: V) -> V {
        unsafe { each2(a, b, |a, b| _mm256_max_pd(a, b)) }
    }
    /// Lanes where `mask` is set take `yes`, the others `no`.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn select(mask: V, yes: V, no: V) -> V {
        unsafe { V(_mm256_blendv_pd(no.0, yes.0, mask.0), _mm256_blendv_pd(no.1, yes.1, mask.1)) }
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn compare<const PREDICATE: i32>(a: V, b: V) -> V {
        unsafe { each2(a, b, |a, b| _mm256_cmp_pd::<PREDICATE>(a, b)) }
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn dot(a: V3, b: V3) -> V {
        unsafe { add(add(mul(a[0], b[0]), mul(a[1], b[1])), mul(a[2], b[2])) }
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn cross(a: V3, b: V3) -> V3 {
        unsafe { [sub(mul(a[1], b[2]), mul(a[2], b[1])), sub(mul(a[2], b[0]), mul(a[0], b[2])), sub(mul(a[0], b[1]), mul(a[1], b[0]))] }
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn scaled(a: V3, s: V) -> V3 {
        unsafe { [mul(a[0], s), mul(a[1], s), mul(a[2], s)] }
    }
    /// `power_of_two_scale`: the largest |x|, then 2^-e from its exponent bits (e clamped to
    /// [-1022, 1022]), or 1 where the largest is 0 or infinite.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn power_of_two_scale(values: &[V3]) -> V {
        unsafe {
            let mut largest = zero();
            // Indexed loops, which the compiler unrolls (an iterator's `flatten` kept its state
            // machine: a fifth of the curvature formula's instructions).
            for vector in values {
                for c in 0..3 {
                    largest = max_or_second(each(vector[c], |x| _mm256_andnot_pd(_mm256_set1_pd(-0.0), x)), largest);
                }
            }
            let scale = each(largest, |largest| {
                let bits = _mm256_castpd_si256(largest);
                let exponent = _mm256_sub_epi64(_mm256_and_si256(_mm256_srli_epi64::<52>(bits), _mm256_set1_epi64x(0x7ff)), _mm256_set1_epi64x(1023));
                let (low, high) = (_mm256_set1_epi64x(-1022), _mm256_set1_epi64x(1022));
                let exponent = _mm256_blendv_epi8(exponent, low, _mm256_cmpgt_epi64(low, exponent));
                let exponent = _mm256_blendv_epi8(exponent, high, _mm256_cmpgt_epi64(exponent, high));
                _mm256_castsi256_pd(_mm256_slli_epi64::<52>(_mm256_sub_epi64(_mm256_set1_epi64x(1023), exponent)))
            });
            let finite_positive = and(compare::<_CMP_GT_OQ>(largest, zero()), compare::<_CMP_LT_OQ>(largest, splat(f64::INFINITY)));
            select(finite_positive, scale, splat(1.0))
        }
    }
    /// `unit`.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn unit(a: V3) -> V3 {
        unsafe {
            let a = scaled(a, power_of_two_scale(&[a]));
            let length = sqrt(dot(a, a));
            let positive = compare::<_CMP_GT_OQ>(length, zero());
            a.map(|x| select(positive, div(x, length), zero()))
        }
    }
    /// `unit_normal` of tangents `pu`, `pv`.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn unit_normal(pu: V3, pv: V3) -> V3 {
        unsafe { unit(cross(scaled(pu, power_of_two_scale(&[pu])), scaled(pv, power_of_two_scale(&[pv])))) }
    }
    /// Derivative `k` of the eight points.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn load(groups: &[Lanes; 2], k: usize) -> V3 {
        unsafe { std::array::from_fn(|c| V(_mm256_loadu_pd(groups[0][k][c].as_ptr()), _mm256_loadu_pd(groups[1][k][c].as_ptr()))) }
    }
    /// The eight points' values, point by point.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn store(x: V) -> [f64; 8] {
        let mut a = [0.0; 8];
        unsafe {
            _mm256_storeu_pd(a.as_mut_ptr(), x.0);
            _mm256_storeu_pd(a.as_mut_ptr().add(4), x.1);
        }
        a
    }
    /// The eight points' vectors, point by point.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn store3(x: V3) -> [[f64; 3]; 8] {
        let [a, b, c] = unsafe { x.map(|x| store(x)) };
        std::array::from_fn(|l| [a[l], b[l], c[l]])
    }
    /// `scaled_derivatives` of Pu, Pv, Puu, Puv, Pvv, and the scale.
    #[inline]
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn scaled_derivatives(groups: &[Lanes; 2]) -> ([V3; 5], V) {
        unsafe {
            let (pu, pv) = (load(groups, 1), load(groups, 2));
            let s = power_of_two_scale(&[pu, pv]);
            ([scaled(pu, s), scaled(pv, s), scaled(load(groups, 3), s), scaled(load(groups, 4), s), scaled(load(groups, 5), s)], s)
        }
    }
    /// `fundamental_forms` and `gauss_and_mean` of scaled derivatives: the unit normal, whether
    /// the first form is regular (`e g − f² <= 0` is not; a NaN is, as in the scalar
    /// comparison), (E, F, G), (L, M, N), Gauss and mean curvature (of the scaled derivatives).
    #[inline]
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn forms(d: &[V3; 5]) -> (V3, V, [V; 3], [V; 3], V, V) {
        unsafe {
            let [pu, pv, puu, puv, pvv] = *d;
            let n = unit_normal(pu, pv);
            let (e, f, g) = (dot(pu, pu), dot(pu, pv), dot(pv, pv));
            let regular = compare::<_CMP_NLE_UQ>(sub(mul(e, g), mul(f, f)), zero());
            let (l, m, nn) = (dot(puu, n), dot(puv, n), dot(pvv, n));
            let det = sub(mul(e, g), mul(f, f));
            let gauss = div(sub(mul(l, nn), mul(m, m)), det);
            let two = splat(2.0);
            let mean = div(add(sub(mul(e, nn), mul(mul(two, f), m)), mul(g, l)), mul(two, det));
            (n, regular, [e, f, g], [l, m, nn], gauss, mean)
        }
    }
}

/// Derivatives of eight points in two groups of four lanes (see the `lanes` module).
pub(crate) type LaneGroups = [[[[f64; 4]; 3]; 6]; 2];

/// [`unit_normal`] of eight points (`groups` as in the `lanes` module), the same bits.
///
/// # Safety
/// The CPU has AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(crate) unsafe fn unit_normal_lanes_avx2(groups: &LaneGroups) -> [[f64; 3]; 8] {
    use lanes::*;
    unsafe { store3(unit_normal(load(groups, 1), load(groups, 2))) }
}

/// [`normal_gauss_mean`] of eight points (`groups` as in the `lanes` module), the same bits.
///
/// # Safety
/// The CPU has AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(crate) unsafe fn normal_gauss_mean_lanes_avx2(groups: &LaneGroups) -> [([f64; 3], f64, f64); 8] {
    use lanes::*;
    unsafe {
        let (d, s) = scaled_derivatives(groups);
        let (n, regular, _, _, gauss, mean) = forms(&d);
        let (gauss, mean) = (store(select(regular, mul(mul(gauss, s), s), zero())), store(select(regular, mul(mean, s), zero())));
        let n = store3(n);
        std::array::from_fn(|l| (n[l], gauss[l], mean[l]))
    }
}

/// [`curvature`] of eight points (`groups` as in the `lanes` module), the same bits.
///
/// # Safety
/// The CPU has AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(crate) unsafe fn curvature_lanes_avx2(groups: &LaneGroups) -> [Curvature; 8] {
    use lanes::*;
    use std::arch::x86_64::*;
    unsafe {
        let (d, s) = scaled_derivatives(groups);
        let [pu, pv, ..] = d;
        let (n, regular, [e, f, g], [l, m, nn], gauss, mean) = forms(&d);
        let root = sqrt(max_or_second(sub(mul(mean, mean), gauss), zero()));
        let (k1, k2) = (add(mean, root), sub(mean, root));
        // `direction(k1)`: the better conditioned row, (1, 0) where both vanish.
        let first = [sub(m, mul(k1, f)), neg(sub(l, mul(k1, e)))];
        let second = [sub(nn, mul(k1, g)), neg(sub(m, mul(k1, f)))];
        let norm2 = |x: [V; 2]| add(mul(x[0], x[0]), mul(x[1], x[1]));
        let take_first = compare::<_CMP_GE_OQ>(norm2(first), norm2(second));
        let (du, dv) = (select(take_first, first[0], second[0]), select(take_first, first[1], second[1]));
        let both_zero = and(compare::<_CMP_EQ_OQ>(du, zero()), compare::<_CMP_EQ_OQ>(dv, zero()));
        let (du, dv) = (select(both_zero, splat(1.0), du), select(both_zero, zero(), dv));
        let direction1 = unit(std::array::from_fn(|c| add(mul(du, pu[c]), mul(dv, pv[c]))));
        let direction2 = unit(cross(n, direction1));
        // A degenerate first form gives `Curvature::default()`.
        let kept = |x: V| store(select(regular, x, zero()));
        let (gauss, mean, k1, k2) = (kept(mul(mul(gauss, s), s)), kept(mul(mean, s)), kept(mul(k1, s)), kept(mul(k2, s)));
        let (d1, d2) = (direction1.map(kept), direction2.map(kept));
        std::array::from_fn(|l| Curvature {
            gauss: gauss[l],
            mean: mean[l],
            k1: k1[l],
            k2: k2[l],
            direction1: [d1[0][l], d1[1][l], d1[2][l]],
            direction2: [d2[0][l], d2[1][l], d2[2][l]],
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The eight-lane formulas (curvature, normal, normal with Gauss and mean curvature) have the
    /// bits of the scalar ones on every kind of point: random
    /// derivatives at every scale, degenerate and parallel tangents, umbilics, zeros, NaN and
    /// infinite components. Compared bit for bit (NaN payloads included).
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn lane_formulas_have_the_bits_of_the_scalar_ones() {
        if !crate::cpu::use_avx2_fma() {
            return;
        }
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut random = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut points = Vec::new();
        for scale in [1e-300, 1e-150, 1e-5, 1.0, 3.0, 1e7, 1e150, 1e300] {
            for _ in 0..64 {
                let mut v = || [random() * scale, random() * scale, random() * scale];
                points.push(PointDerivatives { p: v(), pu: v(), pv: v(), puu: v(), puv: v(), pvv: v() });
            }
        }
        let base = points[8];
        let special = [
            PointDerivatives::default(),
            PointDerivatives { pv: base.pu, ..base },
            PointDerivatives { pu: [0.0; 3], ..base },
            PointDerivatives { pu: [1.0, 0.0, 0.0], pv: [0.0, 1.0, 0.0], puu: [0.0, 0.0, 2.0], puv: [0.0; 3], pvv: [0.0, 0.0, 2.0], ..base },
            PointDerivatives { pu: [1.0, 0.0, 0.0], pv: [0.0, 1.0, 0.0], puu: [0.0; 3], puv: [0.0; 3], pvv: [0.0; 3], ..base },
            PointDerivatives { puu: [f64::NAN, 0.0, 1.0], ..base },
            PointDerivatives { pu: [f64::NAN, 0.0, 1.0], ..base },
            PointDerivatives { pv: [f64::INFINITY, 0.0, 1.0], ..base },
            PointDerivatives { pvv: [f64::NEG_INFINITY, 0.0, 1.0], ..base },
            PointDerivatives { pu: [f64::MAX, f64::MIN_POSITIVE, 0.0], pv: [5e-324, 1.0, 0.0], ..base },
            PointDerivatives { pu: [-0.0, 1.0, 0.0], pv: [1.0, -0.0, 0.0], puu: [-0.0; 3], ..base },
        ];
        points.extend(special);
        while points.len() % 8 != 0 {
            points.push(base);
        }
        let bits = |k: &Curvature| {
            let mut all = vec![k.gauss.to_bits(), k.mean.to_bits(), k.k1.to_bits(), k.k2.to_bits()];
            all.extend(k.direction1.iter().chain(&k.direction2).map(|x| x.to_bits()));
            all
        };
        for (group, eight) in points.chunks(8).enumerate() {
            let mut groups = [[[[0.0; 4]; 3]; 6]; 2];
            for (l, d) in eight.iter().enumerate() {
                for (k, vector) in [d.p, d.pu, d.pv, d.puu, d.puv, d.pvv].iter().enumerate() {
                    for c in 0..3 {
                        groups[l / 4][k][c][l % 4] = vector[c];
                    }
                }
            }
            // SAFETY: the CPU has AVX2 (checked above).
            let (together, normals, shading) =
                unsafe { (curvature_lanes_avx2(&groups), unit_normal_lanes_avx2(&groups), normal_gauss_mean_lanes_avx2(&groups)) };
            let vector_bits = |v: [f64; 3]| v.map(f64::to_bits);
            for (l, d) in eight.iter().enumerate() {
                let point = 8 * group + l;
                assert_eq!(bits(&together[l]), bits(&curvature(d)), "point {point}: {d:?}");
                assert_eq!(vector_bits(normals[l]), vector_bits(unit_normal(d)), "normal, point {point}: {d:?}");
                let (n, k, h) = normal_gauss_mean(d);
                let (nl, kl, hl) = shading[l];
                assert_eq!((vector_bits(nl), kl.to_bits(), hl.to_bits()), (vector_bits(n), k.to_bits(), h.to_bits()), "shading, point {point}: {d:?}");
            }
        }
    }
}
