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

/// The `m × n` torus of [`torus`] with `collapses` quads removed by merging two opposite
/// corners, spread over the grid: each makes one vertex of valence 6 beside two of valence 3,
/// an all-quad mesh with extraordinary vertices (not isolated: `prepare` separates them).
pub fn torus_with_evs(m: usize, n: usize, major: f64, minor: f64, collapses: usize) -> PolygonMesh {
    let base = torus(m, n, major, minor);
    let side = (collapses as f64).sqrt().ceil().max(1.0) as usize;
    let mut chosen = Vec::new();
    'outer: for a in 0..side {
        for b in 0..side {
            if chosen.len() == collapses {
                break 'outer;
            }
            let (i, j) = ((2 * a + 1) * m / (2 * side), (2 * b + 1) * n / (2 * side));
            chosen.push(i * n + j);
        }
    }
    // Merge corner 2 of each chosen face into its corner 0, then drop the face.
    let mut merged: Vec<u32> = (0..base.vertex_count() as u32).collect();
    for &f in &chosen {
        let face = base.face(f);
        merged[face[2] as usize] = face[0];
    }
    let mut removed = vec![false; base.face_count()];
    for &f in &chosen {
        removed[f] = true;
    }
    let mut keep = vec![false; base.vertex_count()];
    let faces: Vec<Vec<u32>> = (0..base.face_count())
        .filter(|&f| !removed[f])
        .map(|f| base.face(f).iter().map(|&v| merged[v as usize]).collect())
        .collect();
    for &v in faces.iter().flatten() {
        keep[v as usize] = true;
    }
    let mut new_index = vec![u32::MAX; base.vertex_count()];
    let mut positions = Vec::new();
    for (v, &k) in keep.iter().enumerate() {
        if k {
            new_index[v] = positions.len() as u32;
            positions.push(base.positions[v]);
        }
    }
    let faces: Vec<Vec<u32>> = faces.into_iter().map(|f| f.into_iter().map(|v| new_index[v as usize]).collect()).collect();
    PolygonMesh::from_faces(positions, &faces)
}

/// The `m × n` torus of [`torus`] with about `fraction` of its quads split into two triangles
/// along a pseudo-randomly chosen diagonal (deterministic in `seed`). One Catmull–Clark step
/// turns it into an all-quad mesh dense with EVs: valence 3 at triangle centres, 4 to 8 at the
/// old vertices (one more per diagonal through them).
pub fn torus_with_triangles(m: usize, n: usize, fraction: f64, seed: u64) -> PolygonMesh {
    let base = torus(m, n, 3.0, 1.0);
    let mut state = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    let mut next = move || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut faces: Vec<Vec<u32>> = Vec::with_capacity(2 * base.face_count());
    for face in base.faces() {
        if next() < fraction {
            let r = if next() < 0.5 { 0 } else { 1 };
            faces.push(vec![face[r], face[r + 1], face[(r + 2) % 4]]);
            faces.push(vec![face[r], face[(r + 2) % 4], face[(r + 3) % 4]]);
        } else {
            faces.push(face.to_vec());
        }
    }
    PolygonMesh::from_faces(base.positions.clone(), &faces)
}
