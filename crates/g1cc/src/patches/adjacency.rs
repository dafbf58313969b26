//! Patch adjacency of a surface with one quad patch per mesh face.
//!
//! Side s of a patch is the edge from its corner s to corner s + 1: side 0 is v = 0 (u from 0
//! to 1), side 1 is u = 1, side 2 is v = 1, side 3 is u = 0. Along a side its own parameter (u
//! on sides 0 and 2, v on sides 1 and 3) runs from the lower corner, so it follows the side on
//! sides 0 and 1 and runs against it on sides 2 and 3. Two neighbours run in opposite
//! directions along their shared edge, hence `reversed` below.

use crate::mesh::Mesh;

/// Across each side of each patch: the neighbouring patch, the side of it that is shared, and
/// whether its side parameter runs against ours.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct PatchAdjacency {
    /// Per patch and side, the patch across (`None` on the boundary).
    pub neighbor: Vec<[Option<u32>; 4]>,
    /// Per patch and side, the side of the patch across (0 on the boundary).
    pub neighbor_side: Vec<[u8; 4]>,
    /// Per patch and side, whether the patch across runs the other way along the side.
    pub reversed: Vec<[bool; 4]>,
}

impl PatchAdjacency {
    /// Requires an all-quad mesh: patch p is face p.
    pub fn of_quad_mesh(mesh: &Mesh) -> Self {
        let topology = mesh.topology();
        let count = mesh.face_count();
        let mut adjacency = Self {
            neighbor: vec![[None; 4]; count],
            neighbor_side: vec![[0; 4]; count],
            reversed: vec![[false; 4]; count],
        };
        let follows_side = |s: usize| s < 2;
        for f in topology.faces() {
            for (s, h) in topology.face_halfedges(f).enumerate() {
                let Some(t) = topology.twin(h) else { continue };
                let side = topology.position_in_face(t);
                adjacency.neighbor[f.index()][s] = Some(topology.face(t).0);
                adjacency.neighbor_side[f.index()][s] = side as u8;
                adjacency.reversed[f.index()][s] = follows_side(s) == follows_side(side);
            }
        }
        adjacency
    }

    /// Whether side `side` of patch `patch` has no patch across.
    pub fn is_boundary(&self, patch: usize, side: usize) -> bool {
        self.neighbor[patch][side].is_none()
    }
}

/// (u, v) on side `side` of a patch at side parameter `t` (u on sides 0 and 2, v on 1 and 3).
pub fn side_point(side: usize, t: f64) -> (f64, f64) {
    match side {
        0 => (t, 0.0),
        1 => (1.0, t),
        2 => (t, 1.0),
        3 => (0.0, t),
        _ => panic!("a patch has sides 0..3, not {side}"),
    }
}
