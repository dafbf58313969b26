//! Generated meshes for tests, benchmarks and examples: the unit cube, a regular quad torus
//! (every vertex of valence 4), and a planar quad grid with boundary.

use std::f64::consts::TAU;

use super::polygon_mesh::PolygonMesh;

/// The cube `[-1, 1]³` as 6 outward-oriented quads (8 vertices of valence 3).
pub fn cube() -> PolygonMesh {
    let positions = (0..8)
        .map(|i| [if i & 1 == 0 { -1.0 } else { 1.0 }, if i & 2 == 0 { -1.0 } else { 1.0 }, if i & 4 == 0 { -1.0 } else { 1.0 }])
        .collect();
    let faces: [[u32; 4]; 6] = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
    PolygonMesh::from_faces(positions, &faces)
}

/// Grid vertex index `(i, j)` of [`torus`] (both indices wrap around).
pub fn torus_vertex(i: usize, j: usize, m: usize, n: usize) -> u32 {
    ((i % m) * n + (j % n)) as u32
}

/// A torus of `m × n` quads (`m, n ≥ 3`) around the z axis, radii `major > minor`; vertex
/// `(i, j)` sits at angle `i/m` around the axis and `j/n` around the tube, and face `(i, j)` is
/// `((i, j), (i+1, j), (i+1, j+1), (i, j+1))`, oriented outward.
pub fn torus(m: usize, n: usize, major: f64, minor: f64) -> PolygonMesh {
    let mut positions = Vec::with_capacity(m * n);
    for i in 0..m {
        for j in 0..n {
            let (s, c) = (TAU * i as f64 / m as f64).sin_cos();
            let (sv, cv) = (TAU * j as f64 / n as f64).sin_cos();
            let rho = major + minor * cv;
            positions.push([rho * c, rho * s, minor * sv]);
        }
    }
    let faces: Vec<[u32; 4]> = (0..m)
        .flat_map(|i| (0..n).map(move |j| (i, j)))
        .map(|(i, j)| [torus_vertex(i, j, m, n), torus_vertex(i + 1, j, m, n), torus_vertex(i + 1, j + 1, m, n), torus_vertex(i, j + 1, m, n)])
        .collect();
    PolygonMesh::from_faces(positions, &faces)
}

/// A planar `m × n` quad grid on `[0, m] × [0, n]` in z = 0, counter-clockwise seen from +z.
pub fn grid(m: usize, n: usize) -> PolygonMesh {
    let index = |i: usize, j: usize| (j * (m + 1) + i) as u32;
    let positions = (0..=n).flat_map(|j| (0..=m).map(move |i| [i as f64, j as f64, 0.0])).collect();
    let faces: Vec<[u32; 4]> = (0..n)
        .flat_map(|j| (0..m).map(move |i| (i, j)))
        .map(|(i, j)| [index(i, j), index(i + 1, j), index(i + 1, j + 1), index(i, j + 1)])
        .collect();
    PolygonMesh::from_faces(positions, &faces)
}
