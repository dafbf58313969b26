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
