//! Cutting a mesh along chosen edges: every vertex on a cut gets one copy per sector (the fans
//! of faces between consecutive cut edges around it), so that the cut edges become boundary
//! edges. This is how infinitely sharp creases reach the patch schemes: a crease curve is to each
//! side what a boundary is (`docs/conventions.md`, "Creases, corners and holes").
//!
//! Hole faces are left out (their edges become boundary edges); the other faces keep their order
//! and size. Vertex `v` of the mesh stays vertex `v` (its first sector), and the other copies
//! follow the mesh's vertices.

use super::features::{Corner, Crease, Features, INFINITELY_SHARP};
use super::{FaceId, HalfEdgeId, Mesh, MeshResult, PolygonMesh, VertexId};

/// A mesh cut along some of its edges, and where each of its vertices came from.
#[derive(Clone, Debug)]
pub struct CutMesh {
    /// The cut mesh: no creases, the vertices asked to be corners infinitely sharp, the
    /// boundary rule edge-only (mesh corners that are to stay sharp are among the corners).
    pub mesh: Mesh,
    /// `origin[w]`: the vertex of the uncut mesh that vertex `w` copies (`w` itself for
    /// `w < vertex_count` of the uncut mesh).
    pub origin: Vec<u32>,
    /// `faces[f]`: the face of the uncut mesh that face `f` is (the faces that are not holes,
    /// in order).
    pub faces: Vec<u32>,
}

impl CutMesh {
    /// Positions of the cut mesh's vertices from those of the uncut mesh.
    pub fn positions_from(&self, positions: &[[f64; 3]]) -> Vec<[f64; 3]> {
        self.origin.iter().map(|&v| positions[v as usize]).collect()
    }
}

/// Cuts `mesh` along the edges whose half-edges `cut` marks (twins marked alike; boundary
/// half-edges are boundaries already). A vertex with fewer than two cut or boundary edges cannot
/// be cut apart and keeps its fan whole, so a cut should not end inside the surface.
/// `corners[v]` makes every copy of `v` a sharp vertex of the cut mesh. Sharp edges and vertices
/// not cut or cornered keep their sharpness (the patch schemes pass them by, but the cut mesh's
/// own refinement and limit stay those of `mesh`); hole faces are left out.
pub fn cut_along(mesh: &Mesh, cut: &[bool], corners: &[bool]) -> MeshResult<CutMesh> {
    let topology = mesh.topology();
    let vertex_count = mesh.vertex_count();
    let mut origin: Vec<u32> = (0..vertex_count as u32).collect();
    // The vertex each face corner (half-edge, by origin) uses in the cut mesh.
    let mut corner_vertex: Vec<u32> = mesh.polygons().face_vertices.clone();
    let sharpness = mesh.sharpness();
    let is_hole = |h: Option<HalfEdgeId>| h.is_some_and(|h| sharpness.is_hole(topology.face(h)));
    for v in topology.vertices() {
        if !topology.is_used(v) {
            continue;
        }
        let boundary = topology.is_boundary_vertex(v);
        // Crossing from face(h) to face(rotate_ccw(h)) crosses the edge of prev(h): a new sector
        // starts there at a cut, and around a hole (whose faces are left out, so that the faces
        // on either side of it become separate fans of v).
        let crosses_cut = |h: HalfEdgeId| cut[topology.prev(h).index()] && !topology.is_boundary_halfedge(topology.prev(h));
        let breaks_after = |h: HalfEdgeId| crosses_cut(h) || is_hole(Some(h)) || is_hole(topology.rotate_ccw(h));
        let fan: Vec<HalfEdgeId> = topology.outgoing(v).collect();
        let cuts = fan.iter().filter(|&&h| crosses_cut(h)).count();
        let holes = fan.iter().any(|&h| is_hole(Some(h)));
        if (cuts == 0 && !holes) || (!boundary && !holes && cuts < 2) {
            continue;
        }
        // Start right after a break (interior) or at the boundary half-edge: v's first sector keeps v.
        let start = if boundary { 0 } else { (fan.iter().position(|&h| breaks_after(h)).unwrap_or(0) + 1) % fan.len() };
        let (mut copy, mut used, mut pending) = (v.0, false, false);
        for step in 0..fan.len() {
            let h = fan[(start + step) % fan.len()];
            if !is_hole(Some(h)) {
                if pending && used {
                    copy = origin.len() as u32;
                    origin.push(v.0);
                }
                pending = false;
                used = true;
                corner_vertex[h.index()] = copy;
            }
            pending |= breaks_after(h);
        }
    }
    let kept_creases = topology
        .halfedges()
        .filter_map(|h| Some((h, topology.twin(h).filter(|&t| h < t)?)))
        .filter(|&(h, _)| !cut[h.index()] && sharpness.halfedge(h) > 0.0)
        .filter_map(|(h, t)| {
            // Named from a side that is not a hole (an edge between two holes is gone).
            let side = [h, t].into_iter().find(|&g| !sharpness.is_hole(topology.face(g)))?;
            Some(Crease {
                vertices: [corner_vertex[side.index()], corner_vertex[topology.next(side).index()]],
                sharpness: sharpness.halfedge(h),
            })
        })
        .collect();
    let faces: Vec<u32> = topology.faces().filter(|&f| !sharpness.is_hole(f)).map(|f| f.0).collect();
    let mut face_offsets = vec![0u32];
    let mut face_vertices = Vec::with_capacity(corner_vertex.len());
    for &f in &faces {
        face_vertices.extend(topology.face_halfedges(FaceId(f)).map(|h| corner_vertex[h.index()]));
        face_offsets.push(face_vertices.len() as u32);
    }
    let positions = origin.iter().map(|&v| mesh.positions()[v as usize]).collect();
    let mut polygons = PolygonMesh::new(positions, face_offsets, face_vertices)?;
    polygons.features = Features {
        creases: kept_creases,
        corners: (0..origin.len() as u32)
            .filter_map(|w| {
                let v = origin[w as usize];
                let s = if corners[v as usize] { INFINITELY_SHARP } else { sharpness.vertex(VertexId(v)) };
                (s > 0.0).then_some(Corner { vertex: w, sharpness: s })
            })
            .collect(),
        ..Features::default()
    };
    polygons.tags = mesh.tags().to_vec();
    Ok(CutMesh { mesh: Mesh::new(polygons)?, origin, faces })
}
