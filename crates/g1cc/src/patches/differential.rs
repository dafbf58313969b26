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
    let largest = values.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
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

/// [`curvature`] of four points at once, the points in the lanes of AVX2 registers:
/// `lanes[k][c][l]` is coordinate c of derivative k (P, Pu, Pv, Puu, Puv, Pvv) of point l. Every
/// step is the scalar one on four lanes, in the same order (no FMA; square roots, divisions and
/// comparisons are exact operations, NaN handled as `f64::max` and the comparisons handle it),
/// and each branch is taken per lane by a blend: the same bits as [`curvature`] point by point.
///
/// # Safety
/// The CPU has AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(crate) unsafe fn curvature_lanes_avx2(lanes: &[[[f64; 4]; 3]; 6]) -> [Curvature; 4] {
    use std::arch::x86_64::*;
    type V = __m256d;
    type V3 = [V; 3];
    unsafe {
        let zero = _mm256_setzero_pd();
        let one = _mm256_set1_pd(1.0);
        let sign = _mm256_set1_pd(-0.0);
        let add = |a: V, b: V| _mm256_add_pd(a, b);
        let sub = |a: V, b: V| _mm256_sub_pd(a, b);
        let mul = |a: V, b: V| _mm256_mul_pd(a, b);
        let div = |a: V, b: V| _mm256_div_pd(a, b);
        let neg = |a: V| _mm256_xor_pd(a, sign);
        // Lanes where `mask` is set take `yes`, the others `no`.
        let select = |mask: V, yes: V, no: V| _mm256_blendv_pd(no, yes, mask);
        let dot = |a: V3, b: V3| add(add(mul(a[0], b[0]), mul(a[1], b[1])), mul(a[2], b[2]));
        let cross = |a: V3, b: V3| {
            [sub(mul(a[1], b[2]), mul(a[2], b[1])), sub(mul(a[2], b[0]), mul(a[0], b[2])), sub(mul(a[0], b[1]), mul(a[1], b[0]))]
        };
        let scaled = |a: V3, s: V| [mul(a[0], s), mul(a[1], s), mul(a[2], s)];
        // `power_of_two_scale`: the largest |x| with NaN passed over (`_mm256_max_pd` returns its
        // second operand when either is NaN, as `f64::max` keeps the number), then 2^-e from
        // the exponent bits, clamped to [-1022, 1022], or 1 where the largest is 0 or infinite.
        let power_of_two_scale = |values: &[V3]| {
            let mut largest = zero;
            for x in values.iter().flatten() {
                largest = _mm256_max_pd(_mm256_andnot_pd(sign, *x), largest);
            }
            let bits = _mm256_castpd_si256(largest);
            let exponent = _mm256_sub_epi64(_mm256_and_si256(_mm256_srli_epi64(bits, 52), _mm256_set1_epi64x(0x7ff)), _mm256_set1_epi64x(1023));
            let (low, high) = (_mm256_set1_epi64x(-1022), _mm256_set1_epi64x(1022));
            let exponent = _mm256_blendv_epi8(exponent, low, _mm256_cmpgt_epi64(low, exponent));
            let exponent = _mm256_blendv_epi8(exponent, high, _mm256_cmpgt_epi64(exponent, high));
            let scale = _mm256_castsi256_pd(_mm256_slli_epi64(_mm256_sub_epi64(_mm256_set1_epi64x(1023), exponent), 52));
            let finite_positive = _mm256_and_pd(_mm256_cmp_pd(largest, zero, _CMP_GT_OQ), _mm256_cmp_pd(largest, _mm256_set1_pd(f64::INFINITY), _CMP_LT_OQ));
            select(finite_positive, scale, one)
        };
        let unit = |a: V3| {
            let a = scaled(a, power_of_two_scale(&[a]));
            let length = _mm256_sqrt_pd(dot(a, a));
            let positive = _mm256_cmp_pd(length, zero, _CMP_GT_OQ);
            [select(positive, div(a[0], length), zero), select(positive, div(a[1], length), zero), select(positive, div(a[2], length), zero)]
        };
        let load = |k: usize| -> V3 { std::array::from_fn(|c| _mm256_loadu_pd(lanes[k][c].as_ptr())) };
        let (pu, pv) = (load(1), load(2));
        // `scaled_derivatives`.
        let s = power_of_two_scale(&[pu, pv]);
        let (pu, pv, puu, puv, pvv) = (scaled(pu, s), scaled(pv, s), scaled(load(3), s), scaled(load(4), s), scaled(load(5), s));
        // `fundamental_forms`.
        let n = unit(cross(scaled(pu, power_of_two_scale(&[pu])), scaled(pv, power_of_two_scale(&[pv]))));
        let (e, f, g) = (dot(pu, pu), dot(pu, pv), dot(pv, pv));
        // `e g − f² <= 0` is the degenerate case; a NaN is not, as in the scalar comparison.
        let regular = _mm256_cmp_pd(sub(mul(e, g), mul(f, f)), zero, _CMP_NLE_UQ);
        let (l, m, nn) = (dot(puu, n), dot(puv, n), dot(pvv, n));
        // `gauss_and_mean`.
        let det = sub(mul(e, g), mul(f, f));
        let gauss = div(sub(mul(l, nn), mul(m, m)), det);
        let two = _mm256_set1_pd(2.0);
        let mean = div(add(sub(mul(e, nn), mul(mul(two, f), m)), mul(g, l)), mul(two, det));
        let root = _mm256_sqrt_pd(_mm256_max_pd(sub(mul(mean, mean), gauss), zero));
        let (k1, k2) = (add(mean, root), sub(mean, root));
        let first = [sub(m, mul(k1, f)), neg(sub(l, mul(k1, e)))];
        let second = [sub(nn, mul(k1, g)), neg(sub(m, mul(k1, f)))];
        let norm2 = |x: [V; 2]| add(mul(x[0], x[0]), mul(x[1], x[1]));
        let take_first = _mm256_cmp_pd(norm2(first), norm2(second), _CMP_GE_OQ);
        let (du, dv) = (select(take_first, first[0], second[0]), select(take_first, first[1], second[1]));
        let both_zero = _mm256_and_pd(_mm256_cmp_pd(du, zero, _CMP_EQ_OQ), _mm256_cmp_pd(dv, zero, _CMP_EQ_OQ));
        let (du, dv) = (select(both_zero, one, du), select(both_zero, zero, dv));
        let direction1 = unit(std::array::from_fn(|c| add(mul(du, pu[c]), mul(dv, pv[c]))));
        let direction2 = unit(cross(n, direction1));
        let store = |x: V| {
            let mut a = [0.0; 4];
            _mm256_storeu_pd(a.as_mut_ptr(), select(regular, x, zero));
            a
        };
        let (gauss, mean, k1, k2) = (store(mul(mul(gauss, s), s)), store(mul(mean, s)), store(mul(k1, s)), store(mul(k2, s)));
        let (d1, d2) = (direction1.map(store), direction2.map(store));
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

    /// The four-lane curvature has the bits of the scalar one on every kind of point: random
    /// derivatives at every scale, degenerate and parallel tangents, umbilics, zeros, NaN and
    /// infinite components. Compared bit for bit (NaN payloads included).
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn four_lane_curvature_has_the_bits_of_the_scalar_one() {
        if !crate::cpu::use_avx2() {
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
        while points.len() % 4 != 0 {
            points.push(base);
        }
        let bits = |k: &Curvature| {
            let mut all = vec![k.gauss.to_bits(), k.mean.to_bits(), k.k1.to_bits(), k.k2.to_bits()];
            all.extend(k.direction1.iter().chain(&k.direction2).map(|x| x.to_bits()));
            all
        };
        for (group, four) in points.chunks(4).enumerate() {
            let mut lanes = [[[0.0; 4]; 3]; 6];
            for (l, d) in four.iter().enumerate() {
                for (k, vector) in [d.p, d.pu, d.pv, d.puu, d.puv, d.pvv].iter().enumerate() {
                    for c in 0..3 {
                        lanes[k][c][l] = vector[c];
                    }
                }
            }
            // SAFETY: the CPU has AVX2 (checked above).
            let together = unsafe { curvature_lanes_avx2(&lanes) };
            for (l, d) in four.iter().enumerate() {
                assert_eq!(bits(&together[l]), bits(&curvature(d)), "point {}: {d:?}", 4 * group + l);
            }
        }
    }
}
