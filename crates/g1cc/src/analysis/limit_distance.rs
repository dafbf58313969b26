//! Distance to the true Catmull–Clark limit surface (Section 6.3 of the paper). The limit is
//! sampled exactly: the limit points and normals of the surface's mesh refined k times. Each
//! sample knows the face of the surface's mesh it descends from and where in it (the children
//! of a face corner fill that corner's quarter of the parent), so it is projected onto the
//! surface by a Newton closest-point iteration started there, moving to a neighbouring patch
//! when it leaves its own. Non-converged projections are counted, not hidden.

use rayon::prelude::*;
use serde::Serialize;

use crate::mesh::{MeshResult, NONE};
use crate::patches::Surface;
use crate::subdivision::{limit_frames, refine, BoundaryInterpolation};

#[derive(Clone, Debug, Default, Serialize)]
pub struct LimitDistance {
    pub samples: usize,
    pub geometry_max: f64,
    pub geometry_rms: f64,
    /// Geometry errors divided by the bounding-box diagonal of the mesh.
    pub geometry_max_relative: f64,
    pub geometry_rms_relative: f64,
    /// `‖n̂_CC − n̂(P_⊥)‖`.
    pub normal_max: f64,
    pub normal_rms: f64,
    pub projection_failures: usize,
    /// Samples whose closest point has no surface normal (`Pu ∥ Pv`, as at the corner of a
    /// mesh corner's patch, where the smooth boundary curve runs through both sides): left out
    /// of the normal errors.
    pub degenerate_normals: usize,
    pub refinement_levels: usize,
}

/// Where a sample starts: patch, and (u, v) in it.
type Start = (u32, f64, f64);

/// Limit samples of the surface's mesh refined `levels` times: positions, normals and starts.
fn limit_samples(surface: &Surface, levels: usize, boundary: BoundaryInterpolation) -> MeshResult<(Vec<[f64; 3]>, Vec<[f64; 3]>, Vec<Start>)> {
    let corner_positions = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)];
    // Per face of the current level: its patch, and the affine map of its (s, t) into the patch:
    // origin + s · a + t · b.
    let mut mesh = surface.mesh().clone();
    let mut maps: Vec<(u32, [f64; 2], [f64; 2], [f64; 2])> =
        (0..mesh.face_count() as u32).map(|f| (f, [0.0, 0.0], [1.0, 0.0], [0.0, 1.0])).collect();
    for _ in 0..levels {
        let mut next = Vec::with_capacity(4 * maps.len());
        for (f, &(patch, origin, a, b)) in maps.iter().enumerate() {
            let size = mesh.polygons().face(f).len();
            for c in 0..size {
                // Child c: from parent corner c towards the middles of sides c and c − 1.
                let (p, n, m) = (corner_positions[c], corner_positions[(c + 1) % 4], corner_positions[(c + 3) % 4]);
                let to_patch = |x: f64, y: f64| [origin[0] + x * a[0] + y * b[0], origin[1] + x * a[1] + y * b[1]];
                let o = to_patch(p.0, p.1);
                let along = to_patch(0.5 * (p.0 + n.0), 0.5 * (p.1 + n.1));
                let across = to_patch(0.5 * (p.0 + m.0), 0.5 * (p.1 + m.1));
                next.push((patch, o, [along[0] - o[0], along[1] - o[1]], [across[0] - o[0], across[1] - o[1]]));
            }
        }
        mesh = refine(&mesh, boundary)?;
        maps = next;
    }
    let frames = limit_frames(&mesh, boundary)?;
    let topology = mesh.topology();
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let mut starts = Vec::new();
    for v in 0..mesh.vertex_count() as u32 {
        let h = topology.vertex_halfedge(v);
        if h == NONE {
            continue;
        }
        let f = topology.face(h) as usize;
        let corner = (h - topology.face_halfedges(f as u32).start) as usize;
        let (patch, origin, a, b) = maps[f];
        let (x, y) = corner_positions[corner];
        starts.push((patch, origin[0] + x * a[0] + y * b[0], origin[1] + x * a[1] + y * b[1]));
        positions.push(frames.positions[v as usize]);
        normals.push(frames.normals[v as usize]);
    }
    Ok((positions, normals, starts))
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Closest point of the surface to `target`, from `start`: (patch, u, v, converged).
pub fn project(surface: &Surface, target: [f64; 3], start: Start) -> (u32, f64, f64, bool) {
    let (patches, adjacency) = (surface.patches(), surface.adjacency());
    let (mut patch, mut u, mut v) = start;
    let mut hops = 0;
    for _ in 0..60 {
        let d = patches.evaluate(patch as usize, u, v, 2);
        let r = sub(d.p, target);
        let g = [dot(r, d.pu), dot(r, d.pv)];
        let h = [[dot(d.pu, d.pu) + dot(r, d.puu), dot(d.pu, d.pv) + dot(r, d.puv)], [dot(d.pu, d.pv) + dot(r, d.puv), dot(d.pv, d.pv) + dot(r, d.pvv)]];
        let det = h[0][0] * h[1][1] - h[0][1] * h[1][0];
        let (du, dv) = if det.abs() > 1e-300 && h[0][0] > 0.0 && det > 0.0 {
            (-(h[1][1] * g[0] - h[0][1] * g[1]) / det, -(-h[1][0] * g[0] + h[0][0] * g[1]) / det)
        } else {
            // Not a descent Newton step: fall back to a gradient step of Gauss–Newton size.
            let scale = 1.0 / (dot(d.pu, d.pu) + dot(d.pv, d.pv)).max(1e-300);
            (-g[0] * scale, -g[1] * scale)
        };
        let (nu, nv) = (u + du, v + dv);
        // Leaving the patch across a side with a neighbour: continue there.
        let outside = [(nv < 0.0, 0usize, -nv), (nu > 1.0, 1, nu - 1.0), (nv > 1.0, 2, nv - 1.0), (nu < 0.0, 3, -nu)];
        if let Some(&(_, side, depth)) = outside.iter().filter(|o| o.0).max_by(|a, b| a.2.total_cmp(&b.2)) {
            let neighbor = adjacency.neighbor[patch as usize][side];
            if neighbor != NONE && depth > 1e-12 && hops < 16 {
                let their_side = adjacency.neighbor_side[patch as usize][side] as usize;
                let along = if side % 2 == 0 { nu } else { nv }.clamp(0.0, 1.0);
                let t = if adjacency.reversed[patch as usize][side] { 1.0 - along } else { along };
                let depth = depth.min(1.0);
                (u, v) = match their_side {
                    0 => (t, depth),
                    1 => (1.0 - depth, t),
                    2 => (t, 1.0 - depth),
                    _ => (depth, t),
                };
                patch = neighbor;
                hops += 1;
                continue;
            }
        }
        let (cu, cv) = (nu.clamp(0.0, 1.0), nv.clamp(0.0, 1.0));
        let step = ((cu - u).powi(2) + (cv - v).powi(2)).sqrt();
        (u, v) = (cu, cv);
        if step < 1e-13 {
            return (patch, u, v, true);
        }
    }
    (patch, u, v, false)
}

/// Geometry and normal errors of the surface against the limit of its mesh refined `levels`
/// times (about 4^levels samples per face).
pub fn limit_distance(surface: &Surface, levels: usize, boundary: BoundaryInterpolation) -> MeshResult<LimitDistance> {
    let (positions, normals, starts) = limit_samples(surface, levels, boundary)?;
    // The projections evaluate patches many times at scattered points: make every net once.
    surface.patches().points();
    let results: Vec<(f64, Option<f64>, bool)> = (0..positions.len())
        .into_par_iter()
        .with_min_len(256)
        .map(|k| {
            let (patch, u, v, converged) = project(surface, positions[k], starts[k]);
            let d = surface.patches().evaluate(patch as usize, u, v, 1);
            let cross = [d.pu[1] * d.pv[2] - d.pu[2] * d.pv[1], d.pu[2] * d.pv[0] - d.pu[0] * d.pv[2], d.pu[0] * d.pv[1] - d.pu[1] * d.pv[0]];
            let regular = dot(cross, cross).sqrt() > 1e-8 * (dot(d.pu, d.pu) * dot(d.pv, d.pv)).sqrt();
            let normal = crate::patches::differential::unit_normal(&d);
            let normal_error = regular.then(|| dot(sub(normal, normals[k]), sub(normal, normals[k])).sqrt());
            (dot(sub(d.p, positions[k]), sub(d.p, positions[k])).sqrt(), normal_error, converged)
        })
        .collect();
    let count = results.len().max(1) as f64;
    let mut bbox = [[f64::INFINITY; 3], [f64::NEG_INFINITY; 3]];
    for p in surface.mesh().positions() {
        for c in 0..3 {
            bbox[0][c] = bbox[0][c].min(p[c]);
            bbox[1][c] = bbox[1][c].max(p[c]);
        }
    }
    let diagonal = dot(sub(bbox[1], bbox[0]), sub(bbox[1], bbox[0])).sqrt().max(f64::MIN_POSITIVE);
    let geometry_max = results.iter().map(|r| r.0).fold(0.0, f64::max);
    let geometry_rms = (results.iter().map(|r| r.0 * r.0).sum::<f64>() / count).sqrt();
    Ok(LimitDistance {
        samples: results.len(),
        geometry_max,
        geometry_rms,
        geometry_max_relative: geometry_max / diagonal,
        geometry_rms_relative: geometry_rms / diagonal,
        normal_max: results.iter().filter_map(|r| r.1).fold(0.0, f64::max),
        normal_rms: (results.iter().filter_map(|r| r.1).map(|e| e * e).sum::<f64>()
            / results.iter().filter(|r| r.1.is_some()).count().max(1) as f64)
            .sqrt(),
        projection_failures: results.iter().filter(|r| !r.2).count(),
        degenerate_normals: results.iter().filter(|r| r.1.is_none()).count(),
        refinement_levels: levels,
    })
}
