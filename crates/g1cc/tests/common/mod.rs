//! Helpers shared by the integration tests.
#![allow(dead_code)]

use g1cc::mesh::PolygonMesh;
use g1cc::patches::adjacency::side_point;
use g1cc::patches::bezier::PointDerivatives;
use g1cc::patches::differential::unit_normal;
use g1cc::patches::Surface;

pub fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// Moves every vertex by a deterministic pseudo-random offset of size about `amount`.
pub fn jittered(mut polygons: PolygonMesh, amount: f64) -> PolygonMesh {
    for (k, p) in polygons.positions.iter_mut().enumerate() {
        for (c, x) in p.iter_mut().enumerate() {
            *x += amount * ((k * 3 + c) as f64 * 1.618).sin();
        }
    }
    polygons
}

/// Inward cross-boundary derivative and along-edge derivative of a side.
pub fn side_derivatives(d: &PointDerivatives, side: usize) -> ([f64; 3], [f64; 3]) {
    let neg = |a: [f64; 3]| a.map(|x| -x);
    match side {
        0 => (d.pv, d.pu),
        1 => (neg(d.pu), d.pv),
        2 => (neg(d.pv), d.pu),
        _ => (d.pu, d.pv),
    }
}

/// Largest C0 gap, C1 mismatch (|cross_A + cross_B| and |along_A ∓ along_B|) and normal angle
/// across the sides for which `select(patch, side)` holds, sampled at `samples` points.
pub fn continuity(surface: &Surface, samples: usize, select: impl Fn(usize, usize) -> bool) -> (f64, f64, f64) {
    let (patches, adjacency) = (surface.patches(), surface.adjacency());
    let (mut gap, mut c1, mut angle) = (0.0f64, 0.0f64, 0.0f64);
    for p in 0..patches.patch_count() {
        for s in 0..4 {
            let Some(q) = adjacency.neighbor[p][s].filter(|_| select(p, s)) else { continue };
            let (qs, reversed) = (adjacency.neighbor_side[p][s] as usize, adjacency.reversed[p][s]);
            for k in 0..samples {
                let t = k as f64 / (samples - 1) as f64;
                let (u, v) = side_point(s, t);
                let (qu, qv) = side_point(qs, if reversed { 1.0 - t } else { t });
                let a = patches.evaluate(p, u, v, 1);
                let b = patches.evaluate(q as usize, qu, qv, 1);
                gap = gap.max(distance(a.p, b.p));
                let (cross_a, along_a) = side_derivatives(&a, s);
                let (cross_b, along_b) = side_derivatives(&b, qs);
                let along_b = if reversed { along_b.map(|x| -x) } else { along_b };
                c1 = c1.max(distance(cross_a, cross_b.map(|x| -x))).max(distance(along_a, along_b));
                // 2 asin(|a − b| / 2) keeps full precision at small angles, unlike acos(a · b).
                angle = angle.max(2.0 * (0.5 * distance(unit_normal(&a), unit_normal(&b))).min(1.0).asin());
            }
        }
    }
    (gap, c1, angle)
}

