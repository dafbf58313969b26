//! Exact Catmull–Clark limit positions, tangents and unit normals at the vertices.
//!
//! Interior vertex of valence n (quads): position eq. (1) of the paper,
//! `(n² v + 4 Σ e_i + Σ f_i) / (n (n + 5))`; tangents from the eigen-analysis masks (Halstead et
//! al. 1993) `Σ 4 cos(2πi/n) e_i + (4 / A_n)(cos(2πi/n) + cos(2π(i+1)/n)) f_i` and the same with
//! sines, `A_n = 1 + cos(2π/n) + cos(π/n) √(2 (9 + cos(2π/n)))`. Boundary vertex with k faces:
//! the cubic B-spline rule `(e_0 + 4 v + e_k) / 6` and the tangent along the boundary
//! `(e_0 − e_k) / 2`; across it the B-spline mask for k = 2 and Biermann et al. (2000) for
//! k ≥ 3. The tangent scales are OpenSubdiv's, so the two can be compared.
//! Around non-quad faces the mesh is refined once first: vertex points keep their index and
//! their limit, and their neighbourhoods are then quads.

use std::f64::consts::PI;

use super::catmull_clark::{refine, BoundaryInterpolation};
use crate::mesh::rings::one_ring;
use crate::mesh::{Mesh, MeshResult};

/// Limit position, the two tangents and the unit normal `t1 × t2 / |t1 × t2|` (pointing to the
/// side the faces' counter-clockwise order faces). Vertices no face uses keep their position and
/// get zero tangents and normal.
#[derive(Clone, Debug, Default)]
pub struct LimitFrames {
    pub positions: Vec<[f64; 3]>,
    pub tangents_u: Vec<[f64; 3]>,
    pub tangents_v: Vec<[f64; 3]>,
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
    let mut position = vec![0.0; len];
    let mut tangent_u = vec![0.0; len];
    let mut tangent_v = vec![0.0; len];
    if k == 1 && boundary == BoundaryInterpolation::EdgeAndCorner {
        position[0] = 1.0;
        tangent_u[0] = -1.0;
        tangent_u[e0] = 1.0;
        tangent_v[0] = -1.0;
        tangent_v[ek] = 1.0;
        return VertexMasks { position, tangent_u, tangent_v };
    }
    position[0] = 4.0 / 6.0;
    position[e0] = 1.0 / 6.0;
    position[ek] = 1.0 / 6.0;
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
        _ => {
            let kf = k as f64;
            let theta = PI / kf;
            let (sin_t, cos_t) = theta.sin_cos();
            let denominator = kf * (3.0 + cos_t);
            let r = (cos_t + 1.0) / sin_t;
            tangent_v[0] = 4.0 * r * (cos_t - 1.0) / denominator;
            tangent_v[e0] = -r * (1.0 + 2.0 * cos_t) / denominator;
            tangent_v[ek] = tangent_v[e0];
            for i in 1..k {
                let s = (i as f64 * theta).sin();
                tangent_v[e0 + i] = 4.0 * s / denominator;
            }
            for i in 0..k {
                tangent_v[f0 + i] = ((i as f64 * theta).sin() + ((i + 1) as f64 * theta).sin()) / denominator;
            }
        }
    }
    VertexMasks { position, tangent_u, tangent_v }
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
    for v in 0..mesh.vertex_count() as u32 {
        if !topology.is_used(v) {
            frames.positions.push(positions[v as usize]);
            frames.tangents_u.push([0.0; 3]);
            frames.tangents_v.push([0.0; 3]);
            frames.normals.push([0.0; 3]);
            continue;
        }
        let ring = one_ring(topology, v)?;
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
        let stencil = ring.stencil();
        let tangent_u = apply(&masks.tangent_u, &stencil, positions);
        let tangent_v = apply(&masks.tangent_v, &stencil, positions);
        frames.positions.push(apply(&masks.position, &stencil, positions));
        frames.normals.push(unit_cross(tangent_u, tangent_v));
        frames.tangents_u.push(tangent_u);
        frames.tangents_v.push(tangent_v);
    }
    Ok(frames)
}

/// Limit positions of every vertex.
pub fn limit_points(mesh: &Mesh, boundary: BoundaryInterpolation) -> MeshResult<Vec<[f64; 3]>> {
    Ok(limit_frames(mesh, boundary)?.positions)
}
