//! Quality across patch edges (Section 6.1 of the paper): `[[n̂]] = sqrt(Σ_e ∫_e ‖n̂_L − n̂_R‖²)`
//! by Gauss–Legendre quadrature along each shared edge, the largest jumps of Gauss and mean
//! curvature `⟨c_G⟩`, `⟨c_M⟩`, and per edge the C0 gap, the largest angle between unit normals,
//! and, on edges at an extraordinary vertex, the residual of eq. (2) with the gluing data of
//! eq. (3) (`a0 = 2cos(2π/N)` inside, `2cos(π/κ)` across the inner edges of a boundary EV with
//! κ faces; `docs/scheme.md`). Reads a surface; changes nothing.

use rayon::prelude::*;
use serde::Serialize;

use crate::mesh::{FaceId, HalfEdgeId, Mesh, VertexId};
use crate::patches::adjacency::{side_point, PatchAdjacency};
use crate::patches::bezier::{BezierPatches, PointDerivatives};
use crate::patches::differential::{curvature, unit_normal};
use crate::patches::Surface;

/// Nodes and weights of n-point Gauss–Legendre quadrature on [0, 1] (Newton on P_n).
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut nodes = Vec::with_capacity(n);
    let mut weights = Vec::with_capacity(n);
    for i in 0..n {
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut derivative = 0.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            let pn = if n == 0 { 1.0 } else if n == 1 { x } else { p1 };
            derivative = n as f64 * (x * pn - p0) / (x * x - 1.0);
            let step = pn / derivative;
            x -= step;
            if step.abs() < 1e-16 {
                break;
            }
        }
        nodes.push(0.5 * (1.0 - x));
        weights.push(1.0 / ((1.0 - x * x) * derivative * derivative));
    }
    (nodes, weights)
}

/// Everything measured along one shared edge.
#[derive(Clone, Debug, Default, Serialize)]
pub struct EdgeQuality {
    /// The patch on one side.
    pub patch: u32,
    /// Its side along the edge (0: v = 0, 1: u = 1, 2: v = 1, 3: u = 0).
    pub side: u8,
    /// The patch on the other side.
    pub neighbor: u32,
    /// Its side along the edge.
    pub neighbor_side: u8,
    /// The edge's end vertices in the surface's mesh.
    pub vertices: [u32; 2],
    /// Largest distance between the two patches along the edge.
    pub c0_gap: f64,
    /// Largest angle between their unit normals, in degrees.
    pub normal_angle_max_deg: f64,
    /// `sqrt(∫_e ‖n̂_L − n̂_R‖²)` over this edge.
    pub normal_jump_l2: f64,
    /// Largest jump of Gaussian curvature across the edge.
    pub gauss_jump_max: f64,
    /// Largest jump of mean curvature across the edge.
    pub mean_jump_max: f64,
    /// Largest residual of eq. (2) along the edge (only for edges at an EV; NaN otherwise).
    pub g1_residual: f64,
}

/// Per extraordinary vertex: the worst of its edges.
#[derive(Clone, Debug, Default, Serialize)]
pub struct VertexQuality {
    /// The vertex, in the surface's mesh.
    pub vertex: u32,
    /// Its valence.
    pub valence: usize,
    /// Whether it is on the boundary.
    pub is_boundary: bool,
    /// Largest normal angle along its edges, in degrees.
    pub normal_angle_max_deg: f64,
    /// Largest residual of eq. (2) along its edges.
    pub g1_residual_max: f64,
}

/// The quality measures of a surface over its shared edges: the worst of every edge, each edge,
/// and each extraordinary vertex.
#[derive(Clone, Debug, Default, Serialize)]
pub struct SurfaceQuality {
    /// `sqrt(Σ_e ∫_e ‖n̂_L − n̂_R‖²)` over the shared edges.
    pub normal_jump_l2: f64,
    /// Largest jump of Gaussian curvature.
    pub gauss_jump_max: f64,
    /// Largest jump of mean curvature.
    pub mean_jump_max: f64,
    /// Largest gap between neighbouring patches.
    pub c0_gap_max: f64,
    /// Largest normal angle, in degrees.
    pub normal_angle_max_deg: f64,
    /// Largest residual of eq. (2) (edges at an EV).
    pub g1_residual_max: f64,
    /// Each shared edge.
    pub edges: Vec<EdgeQuality>,
    /// Each extraordinary vertex.
    pub extraordinary_vertices: Vec<VertexQuality>,
}

/// Derivatives in the frame of face corner `corner` (origin there, x along the corner's side,
/// y along the side before it), from the patch's (u, v) derivatives at the same point.
fn corner_frame(d: &PointDerivatives, corner: usize) -> ([f64; 3], [f64; 3]) {
    let neg = |a: [f64; 3]| a.map(|x| -x);
    match corner {
        0 => (d.pu, d.pv),
        1 => (d.pv, neg(d.pu)),
        2 => (neg(d.pu), neg(d.pv)),
        _ => (neg(d.pv), d.pu),
    }
}

/// (u, v) of corner-frame point (x, y).
fn corner_point(corner: usize, x: f64, y: f64) -> (f64, f64) {
    match corner {
        0 => (x, y),
        1 => (1.0 - y, x),
        2 => (1.0 - x, 1.0 - y),
        _ => (y, 1.0 - x),
    }
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// The measures over every shared edge of a surface, with `quadrature` Gauss points per edge
/// (the maxima are taken over the same points and the two ends).
pub fn edge_quality(surface: &Surface, quadrature: usize) -> SurfaceQuality {
    // Each patch is evaluated along four edges at scattered points: make every net once.
    surface.patches().points();
    edge_quality_of(surface.mesh(), surface.patches(), surface.adjacency(), quadrature)
}

/// [`edge_quality`] for any patches with one patch per face of `mesh` (patch k on face k).
pub fn edge_quality_of(mesh: &Mesh, patches: &BezierPatches, adjacency: &PatchAdjacency, quadrature: usize) -> SurfaceQuality {
    let topology = mesh.topology();
    let extraordinary = mesh.extraordinary_flags();
    let (nodes, weights) = gauss_legendre(quadrature.max(1));
    let mut shared = Vec::new();
    for p in 0..patches.patch_count() {
        for s in 0..4 {
            if adjacency.neighbor[p][s].is_some_and(|q| (p as u32, s as u8) < (q, adjacency.neighbor_side[p][s])) {
                shared.push((p, s));
            }
        }
    }
    let edges: Vec<EdgeQuality> = shared
        .par_iter()
        .filter_map(|&(p, s)| Some((p, s, adjacency.neighbor[p][s]? as usize)))
        .map(|(p, s, q)| {
            let (qs, reversed) = (adjacency.neighbor_side[p][s] as usize, adjacency.reversed[p][s]);
            let h = HalfEdgeId(topology.first_halfedge(FaceId(p as u32)).0 + s as u32);
            let ends = [topology.origin(h).0, topology.dest(h).0];
            let mut e = EdgeQuality { patch: p as u32, side: s as u8, neighbor: q as u32, neighbor_side: qs as u8, vertices: ends, g1_residual: f64::NAN, ..Default::default() };
            let at = |t: f64| {
                let (u, v) = side_point(s, t);
                let (qu, qv) = side_point(qs, if reversed { 1.0 - t } else { t });
                (patches.evaluate(p, u, v, 2), patches.evaluate(q, qu, qv, 2))
            };
            let mut integral = 0.0;
            for (&t, &w) in nodes.iter().zip(&weights) {
                let (a, b) = at(t);
                integral += w * distance(unit_normal(&a), unit_normal(&b)).powi(2);
            }
            e.normal_jump_l2 = integral.sqrt();
            for &t in nodes.iter().chain(&[0.0, 1.0]) {
                let (a, b) = at(t);
                let (na, nb) = (unit_normal(&a), unit_normal(&b));
                let (ka, kb) = (curvature(&a), curvature(&b));
                e.c0_gap = e.c0_gap.max(distance(a.p, b.p));
                e.normal_angle_max_deg = e.normal_angle_max_deg.max((2.0 * (0.5 * distance(na, nb)).min(1.0).asin()).to_degrees());
                e.gauss_jump_max = e.gauss_jump_max.max((ka.gauss - kb.gauss).abs());
                e.mean_jump_max = e.mean_jump_max.max((ka.mean - kb.mean).abs());
            }
            // Eq. (2) at the EV end: patch A has the edge as its corner frame's x axis, B as y.
            if let Some(end) = (0..2).find(|&k| extraordinary[ends[k] as usize]) {
                let v = VertexId(ends[end]);
                let faces = topology.face_valence(v);
                let a0 = if topology.is_boundary_vertex(v) {
                    2.0 * (std::f64::consts::PI / faces as f64).cos()
                } else {
                    2.0 * (2.0 * std::f64::consts::PI / faces as f64).cos()
                };
                let (patch_a, corner_a, patch_b, corner_b) =
                    if end == 0 { (p, s, q, (qs + 1) % 4) } else { (q, qs, p, (s + 1) % 4) };
                let mut residual = 0.0f64;
                for &t in nodes.iter().chain(&[0.0, 1.0]) {
                    let (ua, va) = corner_point(corner_a, t, 0.0);
                    let (ub, vb) = corner_point(corner_b, 0.0, t);
                    let (da, db) = (patches.evaluate(patch_a, ua, va, 1), patches.evaluate(patch_b, ub, vb, 1));
                    let (_, cross_a) = corner_frame(&da, corner_a);
                    let (bx, by) = corner_frame(&db, corner_b);
                    let a = a0 * (1.0 - t) * (1.0 - t);
                    let expected: [f64; 3] = std::array::from_fn(|c| -bx[c] + a * by[c]);
                    residual = residual.max(distance(cross_a, expected)).max(distance(da.p, db.p));
                }
                e.g1_residual = residual;
            }
            e
        })
        .collect();

    let mut quality = SurfaceQuality { ..Default::default() };
    let mut per_vertex: std::collections::BTreeMap<u32, VertexQuality> = std::collections::BTreeMap::new();
    let mut sum = 0.0;
    for e in &edges {
        sum += e.normal_jump_l2 * e.normal_jump_l2;
        quality.gauss_jump_max = quality.gauss_jump_max.max(e.gauss_jump_max);
        quality.mean_jump_max = quality.mean_jump_max.max(e.mean_jump_max);
        quality.c0_gap_max = quality.c0_gap_max.max(e.c0_gap);
        quality.normal_angle_max_deg = quality.normal_angle_max_deg.max(e.normal_angle_max_deg);
        if !e.g1_residual.is_nan() {
            quality.g1_residual_max = quality.g1_residual_max.max(e.g1_residual);
        }
        for &v in &e.vertices {
            if extraordinary[v as usize] {
                let entry = per_vertex.entry(v).or_insert_with(|| VertexQuality {
                    vertex: v,
                    valence: topology.valence(VertexId(v)),
                    is_boundary: topology.is_boundary_vertex(VertexId(v)),
                    ..Default::default()
                });
                entry.normal_angle_max_deg = entry.normal_angle_max_deg.max(e.normal_angle_max_deg);
                if !e.g1_residual.is_nan() {
                    entry.g1_residual_max = entry.g1_residual_max.max(e.g1_residual);
                }
            }
        }
    }
    quality.normal_jump_l2 = sum.sqrt();
    quality.edges = edges;
    quality.extraordinary_vertices = per_vertex.into_values().collect();
    quality
}
