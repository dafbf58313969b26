//! Catmull–Clark refinement of any manifold polygon mesh, with the standard boundary rules
//! (boundary edges become uniform cubic B-spline curves). The reference surface of g1cc.
//!
//! Vertex order of the refined mesh: the V vertex points first (so vertex `v` of level k is
//! vertex `v` of level k+1), then one edge point per edge (in edge-id order), then one face
//! point per face. Child quad `h` (one per parent half-edge, so the children of face `f` are
//! numbered as its corners) is `(vertex point of origin(h), edge point of h, face point,
//! edge point of prev(h))`, which keeps the orientation.

use crate::mesh::{Mesh, MeshResult, PolygonMesh, NONE};

/// What happens at a mesh corner (a boundary vertex with one face), as OpenSubdiv's
/// `VTX_BOUNDARY_EDGE_ONLY` and `VTX_BOUNDARY_EDGE_AND_CORNER`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BoundaryInterpolation {
    /// The boundary polygon, corners included, gives one smooth cubic B-spline curve. This is
    /// the default because the ACC3 and G1 Bézier boundary rules (`docs/scheme.md`) use it.
    #[default]
    EdgeOnly,
    /// Corners are interpolated (kept sharp).
    EdgeAndCorner,
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// The refined positions of one Catmull–Clark step of `mesh` with its vertices moved to
/// `positions` (so a surface can follow a moving cage without rebuilding any topology).
pub fn refine_positions(mesh: &Mesh, positions: &[[f64; 3]], boundary: BoundaryInterpolation) -> Vec<[f64; 3]> {
    assert_eq!(positions.len(), mesh.vertex_count(), "one position per mesh vertex");
    let topology = mesh.topology();
    let (vertex_count, edge_count, face_count) = (mesh.vertex_count(), topology.edge_count(), mesh.face_count());
    // Built by pushing, in vertex order: vertex points, edge points, face points.
    let mut refined: Vec<[f64; 3]> = Vec::with_capacity(vertex_count + edge_count + face_count);
    let face_points: Vec<[f64; 3]> = (0..face_count as u32)
        .map(|f| {
            let vertices = topology.face_vertices(f);
            let sum = vertices.iter().fold([0.0; 3], |acc, &v| add(acc, positions[v as usize]));
            scale(sum, 1.0 / vertices.len() as f64)
        })
        .collect();

    refined.extend((0..vertex_count as u32).map(|v| {
        let p = positions[v as usize];
        if !topology.is_used(v) {
            p
        } else if topology.is_boundary_vertex(v) {
            let first = topology.vertex_halfedge(v);
            let last = topology.outgoing(v).last().unwrap();
            if first == last && boundary == BoundaryInterpolation::EdgeAndCorner {
                p
            } else {
                let e0 = positions[topology.dest(first) as usize];
                let ek = positions[topology.origin(topology.prev(last)) as usize];
                scale(add(add(e0, ek), scale(p, 6.0)), 0.125)
            }
        } else {
            // (Q + 2R + (n − 3) v) / n with Q the mean face point and R the mean edge midpoint.
            let mut face_sum = [0.0; 3];
            let mut neighbour_sum = [0.0; 3];
            let mut n = 0usize;
            for h in topology.outgoing(v) {
                face_sum = add(face_sum, face_points[topology.face(h) as usize]);
                neighbour_sum = add(neighbour_sum, positions[topology.dest(h) as usize]);
                n += 1;
            }
            let n = n as f64;
            let q = scale(face_sum, 1.0 / n);
            let r = scale(add(scale(p, n), neighbour_sum), 0.5 / n);
            scale(add(add(q, scale(r, 2.0)), scale(p, n - 3.0)), 1.0 / n)
        }
    }));

    refined.extend((0..edge_count as u32).map(|e| {
        let h = topology.edge_halfedge(e);
        let ends = add(positions[topology.origin(h) as usize], positions[topology.dest(h) as usize]);
        let t = topology.twin(h);
        if t == NONE {
            scale(ends, 0.5)
        } else {
            let centres = add(face_points[topology.face(h) as usize], face_points[topology.face(t) as usize]);
            scale(add(ends, centres), 0.25)
        }
    }));
    refined.extend_from_slice(&face_points);
    refined
}

/// One Catmull–Clark step.
pub fn refine(mesh: &Mesh, boundary: BoundaryInterpolation) -> MeshResult<Mesh> {
    let topology = mesh.topology();
    let refined = refine_positions(mesh, mesh.positions(), boundary);
    let edge_base = mesh.vertex_count();
    let face_base = edge_base + topology.edge_count();
    // Child quad h has half-edges 4h + c: c = 0 (vertex point → edge point of h), 1 (→ face
    // point), 2 (→ edge point of prev(h)), 3 (→ back to the vertex point).
    let halfedge_count = topology.halfedge_count();
    let mut face_vertices = Vec::with_capacity(4 * halfedge_count);
    let mut twin = Vec::with_capacity(4 * halfedge_count);
    for h in 0..halfedge_count as u32 {
        let p = topology.prev(h);
        face_vertices.extend_from_slice(&[
            topology.origin(h),
            (edge_base as u32) + topology.edge(h),
            (face_base as u32) + topology.face(h),
            (edge_base as u32) + topology.edge(p),
        ]);
        let (t, tp) = (topology.twin(h), topology.twin(p));
        twin.extend_from_slice(&[
            if t == NONE { NONE } else { 4 * topology.next(t) + 3 },
            4 * topology.next(h) + 2,
            4 * p + 1,
            if tp == NONE { NONE } else { 4 * tp },
        ]);
    }
    let face_offsets = (0..=halfedge_count as u32).map(|k| 4 * k).collect();
    let polygons = PolygonMesh::new(refined, face_offsets, face_vertices)?;
    Ok(Mesh::from_known_twins(polygons, twin))
}

/// `levels` Catmull–Clark steps; `on_level` is told each finished level (for progress bars).
pub fn refine_levels(
    mesh: &Mesh,
    levels: usize,
    boundary: BoundaryInterpolation,
    mut on_level: impl FnMut(usize),
) -> MeshResult<Mesh> {
    // Each level turns an n-gon into n quads, then each quad into four: the corners (face
    // indices) of the last level are known before the first is made.
    let corners = mesh.polygons().face_vertices.len() as u128;
    let final_corners = 4u128.checked_pow(levels.saturating_sub(1) as u32).and_then(|g| g.checked_mul(4 * corners)).unwrap_or(u128::MAX);
    if levels > 0 {
        let what = || format!("{levels} Catmull-Clark steps of a mesh of {} faces", mesh.face_count());
        crate::mesh::limits::ensure_u32_ids(final_corners, what)?;
        // Per corner: its index, a half-edge's twin and a position at most (about 40 bytes).
        crate::mesh::limits::ensure_memory(final_corners.saturating_mul(40), what)?;
    }
    let mut current = mesh.clone();
    for level in 1..=levels {
        current = refine(&current, boundary)?;
        on_level(level);
    }
    Ok(current)
}
