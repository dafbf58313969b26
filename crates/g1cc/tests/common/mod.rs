//! Helpers shared by the integration tests.
#![allow(dead_code)]

use g1cc::mesh::PolygonMesh;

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
