//! Cutting a mesh along chosen edges: every vertex on a cut gets one copy per sector (the fans
//! of faces between consecutive cut edges around it), so that the cut edges become boundary
//! edges. This is how infinitely sharp creases reach the patch schemes: a crease curve is to each
//! side what a boundary is (`docs/conventions.md`, "Creases, corners and holes").
//!
//! The faces keep their order and size; vertex `v` of the mesh stays vertex `v` (its first
//! sector), and the other copies follow the mesh's vertices.

use super::features::{Corner, Crease, Features, INFINITELY_SHARP};
use super::{Mesh, MeshResult, PolygonMesh, NONE};

/// A mesh cut along some of its edges, and where each of its vertices came from.
#[derive(Clone, Debug)]
pub struct CutMesh {
    /// The cut mesh: no creases, the vertices asked to be corners infinitely sharp, the
    /// boundary rule edge-only (mesh corners that are to stay sharp are among the corners).
    pub mesh: Mesh,
    /// `origin[w]`: the vertex of the uncut mesh that vertex `w` copies (`w` itself for
    /// `w < vertex_count` of the uncut mesh).
    pub origin: Vec<u32>,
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
/// own refinement and limit stay those of `mesh`), and holes are kept.
pub fn cut_along(mesh: &Mesh, cut: &[bool], corners: &[bool]) -> MeshResult<CutMesh> {
    let topology = mesh.topology();
    let vertex_count = mesh.vertex_count();
    let mut origin: Vec<u32> = (0..vertex_count as u32).collect();
    // The vertex each face corner (half-edge, by origin) uses in the cut mesh.
    let mut corner_vertex: Vec<u32> = mesh.polygons().face_vertices.clone();
    for v in 0..vertex_count as u32 {
        if !topology.is_used(v) {
            continue;
        }
        let boundary = topology.is_boundary_vertex(v);
        // Crossing from face(h) to face(rotate_ccw(h)) crosses the edge of prev(h).
        let crosses_cut = |h: u32| cut[topology.prev(h) as usize] && topology.twin(topology.prev(h)) != NONE;
        let fan: Vec<u32> = topology.outgoing(v).collect();
        let cuts = fan.iter().filter(|&&h| crosses_cut(h)).count();
        if cuts == 0 || (!boundary && cuts < 2) {
            continue;
        }
        // Start right after a cut (interior) or at the boundary half-edge: sector 0 keeps v.
        let start = if boundary { 0 } else { (fan.iter().position(|&h| crosses_cut(h)).unwrap_or(0) + 1) % fan.len() };
        let mut copy = v;
        for step in 0..fan.len() {
            let h = fan[(start + step) % fan.len()];
            corner_vertex[h as usize] = copy;
            if crosses_cut(h) && step + 1 < fan.len() {
                copy = origin.len() as u32;
                origin.push(v);
            }
        }
    }
    let sharpness = mesh.sharpness();
    let kept_creases = (0..topology.halfedge_count() as u32)
        .filter(|&h| {
            let t = topology.twin(h);
            t != NONE && h < t && !cut[h as usize] && sharpness.halfedge(h) > 0.0
        })
        .map(|h| Crease {
            vertices: [corner_vertex[h as usize], corner_vertex[topology.next(h) as usize]],
            sharpness: sharpness.halfedge(h),
        })
        .collect();
    let positions = origin.iter().map(|&v| mesh.positions()[v as usize]).collect();
    let mut polygons = PolygonMesh::new(positions, mesh.polygons().face_offsets.clone(), corner_vertex)?;
    polygons.features = Features {
        creases: kept_creases,
        corners: (0..origin.len() as u32)
            .filter_map(|w| {
                let v = origin[w as usize];
                let s = if corners[v as usize] { INFINITELY_SHARP } else { sharpness.vertex(v) };
                (s > 0.0).then_some(Corner { vertex: w, sharpness: s })
            })
            .collect(),
        holes: mesh.features().holes.clone(),
        ..Features::default()
    };
    polygons.tags = mesh.tags().to_vec();
    Ok(CutMesh { mesh: Mesh::new(polygons)?, origin })
}
