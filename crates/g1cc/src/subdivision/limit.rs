//! Exact Catmull–Clark limit positions, tangents and unit normals at the vertices.
//!
//! Interior vertex of valence n (quads): position eq. (1) of the paper,
//! `(n² v + 4 Σ e_i + Σ f_i) / (n (n + 5))`; tangents from the eigen-analysis masks (Halstead et
//! al. 1993) `Σ 4 cos(2πi/n) e_i + (4 / A_n)(cos(2πi/n) + cos(2π(i+1)/n)) f_i` and the same with
//! sines, `A_n = 1 + cos(2π/n) + cos(π/n) √(2 (9 + cos(2π/n)))`. Boundary vertex with k faces:
//! the cubic B-spline rule `(e_0 + 4 v + e_k) / 6` and the tangent along the boundary
//! `(e_0 − e_k) / 2`; across it the B-spline mask for k = 2, OpenSubdiv's for a corner (k = 1),
//! and for k ≥ 3 the exact left eigenvector of the fan's subdivision matrix (see
//! `boundary_cross_tangent`). Tangent scales follow OpenSubdiv's masks.
//! Around non-quad faces the mesh is refined once first: vertex points keep their index and
//! their limit, and their neighbourhoods are then quads.
//!
//! Sharp vertices take OpenSubdiv's limit rule for their sharpness at this level (semi-sharp
//! counts as sharp, as `Far::PrimvarRefiner::Limit` does; the exact limit of a semi-sharp
//! feature is reached once it has been refined away): a crease vertex `(e_a + 4 v + e_b) / 6`
//! over its two sharp edges, a corner the vertex itself, a dart the smooth masks. Their frame is
//! that of the first sector counter-clockwise from the first sharp edge, as at a boundary.

use std::f64::consts::PI;

use super::catmull_clark::{refine, BoundaryInterpolation, VertexEdges, VertexRule};
use crate::mesh::rings::{one_ring, OneRing};
use crate::mesh::{Mesh, MeshResult};

/// Limit position, the two tangents and the unit normal `t1 × t2 / |t1 × t2|` (pointing to the
/// side the faces' counter-clockwise order faces). Vertices no face uses keep their position and
/// get zero tangents and normal.
#[derive(Clone, Debug, Default)]
pub struct LimitFrames {
    /// Limit positions.
    pub positions: Vec<[f64; 3]>,
    /// Limit tangents of the first direction (the `tangent_u` mask).
    pub tangents_u: Vec<[f64; 3]>,
    /// Limit tangents of the second direction (the `tangent_v` mask).
    pub tangents_v: Vec<[f64; 3]>,
    /// Unit normals.
    pub normals: Vec<[f64; 3]>,
}

/// Weights over `[v, e…, f…]` of a one-ring.
struct VertexMasks {
    position: Vec<f64>,
    tangent_u: Vec<f64>,
    tangent_v: Vec<f64>,
}

fn interior_masks(n: usize) -> VertexMasks {
    let nf = n as f64;
    let mut position = vec![0.0; 2 * n + 1];
    position[0] = nf * nf / (nf * (nf + 5.0));
    position[1..=n].fill(4.0 / (nf * (nf + 5.0)));
    position[n + 1..].fill(1.0 / (nf * (nf + 5.0)));
    let theta = 2.0 * PI / nf;
    let a = 1.0 + theta.cos() + (theta / 2.0).cos() * (2.0 * (9.0 + theta.cos())).sqrt();
    let mut tangent_u = vec![0.0; 2 * n + 1];
    let mut tangent_v = vec![0.0; 2 * n + 1];
    for i in 0..n {
        let (s0, c0) = (i as f64 * theta).sin_cos();
        let (s1, c1) = ((i + 1) as f64 * theta).sin_cos();
        tangent_u[1 + i] = 4.0 * c0;
        tangent_v[1 + i] = 4.0 * s0;
        tangent_u[1 + n + i] = 4.0 / a * (c0 + c1);
        tangent_v[1 + n + i] = 4.0 / a * (s0 + s1);
    }
    VertexMasks { position, tangent_u, tangent_v }
}

/// Fan `[v, e_0..e_k, f_0..f_{k-1}]` of a boundary vertex with k faces.
fn boundary_masks(k: usize, boundary: BoundaryInterpolation) -> VertexMasks {
    let len = 2 * k + 2;
    let (e0, ek, f0) = (1, 1 + k, 2 + k);
    let mut position = boundary_masks_position(k);
    let mut tangent_u = vec![0.0; len];
    let mut tangent_v = vec![0.0; len];
    if k == 1 && boundary == BoundaryInterpolation::EdgeAndCorner {
        position = vec![0.0; len];
        position[0] = 1.0;
        tangent_u[0] = -1.0;
        tangent_u[e0] = 1.0;
        tangent_v[0] = -1.0;
        tangent_v[ek] = 1.0;
        return VertexMasks { position, tangent_u, tangent_v };
    }
    tangent_u[e0] = 0.5;
    tangent_u[ek] = -0.5;
    match k {
        1 => {
            tangent_v[0] = -6.0;
            tangent_v[e0] = 3.0;
            tangent_v[ek] = 3.0;
        }
        2 => {
            tangent_v[0] = -4.0 / 6.0;
            tangent_v[e0] = -1.0 / 6.0;
            tangent_v[e0 + 1] = 4.0 / 6.0;
            tangent_v[ek] = -1.0 / 6.0;
            tangent_v[f0] = 1.0 / 6.0;
            tangent_v[f0 + 1] = 1.0 / 6.0;
        }
        _ => tangent_v = boundary_cross_tangent(k),
    }
    VertexMasks { position, tangent_u, tangent_v }
}

/// Biermann et al.'s cross-boundary tangent mask over the fan `[v, e_0..e_k, f_0..f_{k-1}]`.
fn biermann_cross_tangent(k: usize) -> Vec<f64> {
    let kf = k as f64;
    let theta = PI / kf;
    let (sin_t, cos_t) = theta.sin_cos();
    let denominator = kf * (3.0 + cos_t);
    let r = (cos_t + 1.0) / sin_t;
    let mut mask = vec![0.0; 2 * k + 2];
    mask[0] = 4.0 * r * (cos_t - 1.0) / denominator;
    mask[1] = -r * (1.0 + 2.0 * cos_t) / denominator;
    mask[1 + k] = mask[1];
    for i in 1..k {
        mask[1 + i] = 4.0 * (i as f64 * theta).sin() / denominator;
    }
    for i in 0..k {
        mask[k + 2 + i] = ((i as f64 * theta).sin() + ((i + 1) as f64 * theta).sin()) / denominator;
    }
    mask
}

/// The local Catmull–Clark matrix of a boundary fan: row r gives refined point r of the fan
/// `[v, e_0..e_k, f_0..f_{k-1}]` from the old ones (standard boundary rules).
fn boundary_fan_subdivision(k: usize) -> Vec<Vec<f64>> {
    let n = 2 * k + 2;
    let (edge, face) = (|i: usize| 1 + i, |i: usize| k + 2 + i);
    let face_point = |i: usize| {
        let mut row = vec![0.0; n];
        for j in [0, edge(i), face(i), edge(i + 1)] {
            row[j] += 0.25;
        }
        row
    };
    let mut rows = vec![vec![0.0; n]; n];
    rows[0][0] = 0.75;
    rows[0][edge(0)] = 0.125;
    rows[0][edge(k)] = 0.125;
    for i in [0, k] {
        rows[edge(i)][0] = 0.5;
        rows[edge(i)][edge(i)] = 0.5;
    }
    for i in 1..k {
        let (left, right) = (face_point(i - 1), face_point(i));
        for j in 0..n {
            rows[edge(i)][j] = 0.25 * (left[j] + right[j]);
        }
        rows[edge(i)][0] += 0.25;
        rows[edge(i)][edge(i)] += 0.25;
    }
    for i in 0..k {
        rows[face(i)] = face_point(i);
    }
    rows
}

/// Cross-boundary limit tangent at a boundary vertex with k ≥ 3 faces: the left eigenvector of
/// the fan's subdivision matrix for its dominant mirror-symmetric subdominant eigenvalue, so it
/// is the same at every level (OpenSubdiv's Biermann et al. mask is exact only for Biermann's
/// modified rules). Found by power iteration in the symmetric, zero-sum subspace, which the
/// matrix keeps; scaled to agree with Biermann's mask in direction and size. See
/// `docs/conventions.md` for why, for k ≥ 5, no other choice is better defined.
fn boundary_cross_tangent(k: usize) -> Vec<f64> {
    let n = 2 * k + 2;
    let matrix = boundary_fan_subdivision(k);
    let reference = biermann_cross_tangent(k);
    let mirror = |i: usize| match i {
        0 => 0,
        i if i <= k + 1 => k + 2 - i,
        i => 3 * k + 3 - i,
    };
    let position = boundary_masks_position(k);
    let l = power_iteration(&matrix, reference.clone(), |next| {
        let symmetric: Vec<f64> = (0..n).map(|i| 0.5 * (next[i] + next[mirror(i)])).collect();
        let drift = symmetric.iter().sum::<f64>();
        symmetric.iter().zip(&position).map(|(x, p)| x - drift * p).collect()
    });
    let along: f64 = l.iter().zip(&reference).map(|(a, b)| a * b).sum();
    let size: f64 = reference.iter().map(|x| x * x).sum();
    l.iter().map(|x| x * size / along).collect()
}

/// The dominant left eigenvector of `matrix` within the subspace `project` maps onto (applied
/// after each product), from `start`, with unit length.
fn power_iteration(matrix: &[Vec<f64>], start: Vec<f64>, project: impl Fn(Vec<f64>) -> Vec<f64>) -> Vec<f64> {
    let mut l = start;
    for _ in 0..20_000 {
        let mut next = vec![0.0; l.len()];
        for (r, row) in matrix.iter().enumerate() {
            for (c, &m) in row.iter().enumerate() {
                next[c] += l[r] * m;
            }
        }
        let cleaned = project(next);
        let norm = cleaned.iter().map(|x| x * x).sum::<f64>().sqrt();
        let next: Vec<f64> = cleaned.iter().map(|x| x / norm).collect();
        let change = next.iter().zip(&l).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        l = next;
        if change < 1e-15 {
            break;
        }
    }
    l
}

/// The limit masks of a dart (an interior vertex of valence n whose edge `e_1` alone is sharp)
/// over its ring `[v, e_1..e_n, f_1..f_n]`, from the left eigenvectors of the ring's subdivision
/// matrix (smooth rules, except the midpoint on the sharp edge): for eigenvalue 1 the position
/// (summing to 1); the dominant other one mirror-symmetric about the sharp edge, the tangent
/// along it; the dominant antisymmetric one, the tangent across. Tangents are scaled to agree
/// with the smooth masks in direction and size. OpenSubdiv gives a dart the smooth masks, which
/// ignore the sharp edge and so are not where a dart goes in the limit (by 1 % of the mesh size
/// on `catmark_inf_crease0`); see `docs/conventions.md`.
fn dart_masks(n: usize) -> VertexMasks {
    let len = 2 * n + 1;
    let (edge, face) = (|i: usize| 1 + i % n, |i: usize| 1 + n + i % n);
    // Face i is (v, e_i, f_i, e_{i+1}).
    let face_point = |i: usize| {
        let mut row = vec![0.0; len];
        for j in [0, edge(i), face(i), edge(i + 1)] {
            row[j] += 0.25;
        }
        row
    };
    let nf = n as f64;
    let mut matrix = vec![vec![0.0; len]; len];
    // v' = (Q + 2R + (n − 3) v) / n, Q the mean face point, R the mean edge midpoint.
    for i in 0..n {
        for (j, w) in face_point(i).into_iter().enumerate() {
            matrix[0][j] += w / (nf * nf);
        }
        matrix[0][edge(i)] += 1.0 / (nf * nf);
    }
    matrix[0][0] += 1.0 / nf + (nf - 3.0) / nf;
    for i in 0..n {
        let row = &mut matrix[edge(i)];
        if i == 0 {
            row[0] = 0.5;
            row[edge(0)] = 0.5;
        } else {
            let (left, right) = (face_point(i + n - 1), face_point(i));
            for j in 0..len {
                row[j] = 0.25 * (left[j] + right[j]);
            }
            row[0] += 0.25;
            row[edge(i)] += 0.25;
        }
    }
    for i in 0..n {
        matrix[face(i)] = face_point(i);
    }
    // The reflection across the sharp edge: e_i ↔ e_{−i}, face i ↔ face −1 − i (0-based).
    let mirror = |j: usize| match j {
        0 => 0,
        j if j <= n => edge(n - (j - 1)),
        j => face(2 * n - 1 - (j - 1 - n)),
    };
    let smooth = interior_masks(n);
    let position = power_iteration(&matrix, smooth.position.clone(), |next| next);
    let total: f64 = position.iter().sum();
    let position: Vec<f64> = position.iter().map(|x| x / total).collect();
    let tangent = |reference: &[f64], sign: f64| {
        let l = power_iteration(&matrix, reference.to_vec(), |next| {
            let half: Vec<f64> = (0..len).map(|j| 0.5 * (next[j] + sign * next[mirror(j)])).collect();
            let drift = half.iter().sum::<f64>();
            half.iter().zip(&position).map(|(x, p)| x - drift * p).collect()
        });
        let along: f64 = l.iter().zip(reference).map(|(a, b)| a * b).sum();
        let size: f64 = reference.iter().map(|x| x * x).sum();
        l.iter().map(|x| x * size / along).collect::<Vec<f64>>()
    };
    VertexMasks { tangent_u: tangent(&smooth.tangent_u, 1.0), tangent_v: tangent(&smooth.tangent_v, -1.0), position }
}

/// `(e_0 + 4 v + e_k) / 6` over the fan.
fn boundary_masks_position(k: usize) -> Vec<f64> {
    let mut position = vec![0.0; 2 * k + 2];
    position[0] = 4.0 / 6.0;
    position[1] = 1.0 / 6.0;
    position[1 + k] = 1.0 / 6.0;
    position
}

fn apply(weights: &[f64], stencil: &[u32], positions: &[[f64; 3]]) -> [f64; 3] {
    let mut sum = [0.0; 3];
    for (&w, &i) in weights.iter().zip(stencil) {
        let p = positions[i as usize];
        sum = [sum[0] + w * p[0], sum[1] + w * p[1], sum[2] + w * p[2]];
    }
    sum
}

fn unit_cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    let c = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    let length = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
    if length > 0.0 { [c[0] / length, c[1] / length, c[2] / length] } else { [0.0; 3] }
}

/// Appends the frame `masks` give over `stencil`.
fn push_frame(frames: &mut LimitFrames, masks: &VertexMasks, stencil: &[u32], positions: &[[f64; 3]]) {
    let tangent_u = apply(&masks.tangent_u, stencil, positions);
    let tangent_v = apply(&masks.tangent_v, stencil, positions);
    frames.positions.push(apply(&masks.position, stencil, positions));
    frames.normals.push(unit_cross(tangent_u, tangent_v));
    frames.tangents_u.push(tangent_u);
    frames.tangents_v.push(tangent_v);
}

/// Limit frames of every vertex of `mesh`.
pub fn limit_frames(mesh: &Mesh, boundary: BoundaryInterpolation) -> MeshResult<LimitFrames> {
    if !mesh.is_all_quads() {
        let refined = refine(mesh, boundary)?;
        let mut frames = limit_frames(&refined, boundary)?;
        let count = mesh.vertex_count();
        for list in [&mut frames.positions, &mut frames.tangents_u, &mut frames.tangents_v, &mut frames.normals] {
            list.truncate(count);
        }
        return Ok(frames);
    }
    let topology = mesh.topology();
    let positions = mesh.positions();
    let mut interior_cache: Vec<Option<VertexMasks>> = Vec::new();
    let mut boundary_cache: Vec<Option<VertexMasks>> = Vec::new();
    let mut frames = LimitFrames::default();
    for v in topology.vertices() {
        if !topology.is_used(v) {
            frames.positions.push(positions[v.index()]);
            frames.tangents_u.push([0.0; 3]);
            frames.tangents_v.push([0.0; 3]);
            frames.normals.push([0.0; 3]);
            continue;
        }
        let ring = one_ring(topology, v)?;
        if let Some((masks, stencil)) = sharp_vertex_masks(mesh, &ring, boundary) {
            push_frame(&mut frames, &masks, &stencil, positions);
            continue;
        }
        let k = ring.face_count();
        let (cache, make): (&mut Vec<Option<VertexMasks>>, Box<dyn Fn() -> VertexMasks>) = if ring.is_boundary {
            (&mut boundary_cache, Box::new(move || boundary_masks(k, boundary)))
        } else {
            (&mut interior_cache, Box::new(move || interior_masks(k)))
        };
        if cache.len() <= k {
            cache.resize_with(k + 1, || None);
        }
        let masks = cache[k].get_or_insert_with(make);
        push_frame(&mut frames, masks, &ring.stencil(), positions);
    }
    Ok(frames)
}

/// The masks of a vertex whose sharp edges or own sharpness change its limit rule from what its
/// topology alone gives (`None` otherwise), over the fan of its first sector.
fn sharp_vertex_masks(mesh: &Mesh, ring: &OneRing, boundary: BoundaryInterpolation) -> Option<(VertexMasks, Vec<u32>)> {
    let sharpness = mesh.sharpness();
    if !sharpness.has_sharp_elements() {
        return None;
    }
    let topology = mesh.topology();
    let interior_sharp = ring.outgoing.iter().any(|&h| !topology.is_boundary_halfedge(h) && sharpness.halfedge(h) > 0.0);
    if !interior_sharp && sharpness.vertex(ring.center) <= 0.0 {
        return None;
    }
    let edges = VertexEdges::of(topology, sharpness, boundary, ring.center);
    let rule = edges.rule();
    // Edge i of the ring is ring.edge_neighbors[i]; face i lies between edges i and i + 1.
    let n = ring.face_count();
    if rule == VertexRule::Smooth {
        return None;
    }
    if rule == VertexRule::Dart {
        // The ring turned to start at the sharp edge.
        let d = ring.outgoing.iter().position(|&h| sharpness.halfedge(h) > 0.0)?;
        let mut stencil = vec![ring.center.0];
        stencil.extend((0..n).map(|i| ring.edge_neighbors[(d + i) % n]));
        stencil.extend((0..n).map(|i| ring.face_neighbors[(d + i) % n]));
        return Some((dart_masks(n), stencil));
    }
    let sharp = |i: usize| -> bool {
        if ring.is_boundary && (i == 0 || i == n) {
            return true;
        }
        sharpness.halfedge(ring.outgoing[i % n]) > 0.0
    };
    // A corner without sharp edges: the whole ring is its sector.
    let first = (0..n).find(|&i| sharp(i)).unwrap_or(0);
    let last = (first + 1..=first + n).find(|&i| sharp(i)).unwrap_or(first + n);
    let k = last - first;
    let edge = |i: usize| ring.edge_neighbors[if ring.is_boundary { i } else { i % n }];
    let mut stencil = vec![ring.center.0];
    stencil.extend((first..=last).map(edge));
    stencil.extend((first..last).map(|i| ring.face_neighbors[i % n]));
    let masks = if rule == VertexRule::Corner {
        let len = 2 * k + 2;
        let mut position = vec![0.0; len];
        position[0] = 1.0;
        let (mut tangent_u, mut tangent_v) = (vec![0.0; len], vec![0.0; len]);
        tangent_u[0] = -1.0;
        tangent_u[1] = 1.0;
        tangent_v[0] = -1.0;
        tangent_v[1 + k] = 1.0;
        VertexMasks { position, tangent_u, tangent_v }
    } else {
        boundary_masks(k, BoundaryInterpolation::EdgeOnly)
    };
    Some((masks, stencil))
}

/// Limit positions of every vertex.
pub fn limit_points(mesh: &Mesh, boundary: BoundaryInterpolation) -> MeshResult<Vec<[f64; 3]>> {
    Ok(limit_frames(mesh, boundary)?.positions)
}
