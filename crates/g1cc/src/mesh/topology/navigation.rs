//! Half-edge navigation: [`Topology`] views a mesh's faces with its half-edges.

use super::{HalfEdges, NONE};
use crate::mesh::polygon_mesh::PolygonMesh;

/// Half-edge navigation over a mesh: its faces ([`PolygonMesh`]) with their [`HalfEdges`].
#[derive(Clone, Copy, Debug)]
pub struct Topology<'a> {
    pub(crate) polygons: &'a PolygonMesh,
    pub(crate) half_edges: &'a HalfEdges,
}

impl<'a> Topology<'a> {
    pub fn vertex_count(&self) -> usize {
        self.half_edges.vertex_halfedge.len()
    }
    pub fn face_count(&self) -> usize {
        self.polygons.face_offsets.len() - 1
    }
    pub fn halfedge_count(&self) -> usize {
        self.polygons.face_vertices.len()
    }
    pub fn edge_count(&self) -> usize {
        self.half_edges.edges().edge_halfedge.len()
    }

    #[inline]
    pub fn origin(&self, h: u32) -> u32 {
        self.polygons.face_vertices[h as usize]
    }
    #[inline]
    pub fn dest(&self, h: u32) -> u32 {
        self.polygons.face_vertices[self.next(h) as usize]
    }
    #[inline]
    pub fn face(&self, h: u32) -> u32 {
        match self.half_edges.uniform_face_size {
            0 => self.half_edges.face_of[h as usize],
            // Quads are the common case, and a shift costs a cycle where a division costs 25.
            4 => h >> 2,
            size => h / size,
        }
    }
    #[inline]
    pub fn twin(&self, h: u32) -> u32 {
        self.half_edges.twin[h as usize]
    }
    #[inline]
    pub fn edge(&self, h: u32) -> u32 {
        self.half_edges.edges().edge_of[h as usize]
    }
    #[inline]
    pub fn next(&self, h: u32) -> u32 {
        match self.half_edges.uniform_face_size {
            0 => {
                let end = self.polygons.face_offsets[self.face(h) as usize + 1];
                if h + 1 == end { self.polygons.face_offsets[self.face(h) as usize] } else { h + 1 }
            }
            4 => Quads.next(h),
            size => if (h + 1) % size == 0 { h + 1 - size } else { h + 1 },
        }
    }
    #[inline]
    pub fn prev(&self, h: u32) -> u32 {
        match self.half_edges.uniform_face_size {
            0 => {
                let start = self.polygons.face_offsets[self.face(h) as usize];
                if h == start { self.polygons.face_offsets[self.face(h) as usize + 1] - 1 } else { h - 1 }
            }
            4 => Quads.prev(h),
            size => if h % size == 0 { h + size - 1 } else { h - 1 },
        }
    }
    #[inline]
    pub fn is_boundary_halfedge(&self, h: u32) -> bool {
        self.half_edges.twin[h as usize] == NONE
    }

    /// Half-edges of face `f`, in order.
    pub fn face_halfedges(&self, f: u32) -> std::ops::Range<u32> {
        self.polygons.face_offsets[f as usize]..self.polygons.face_offsets[f as usize + 1]
    }
    pub fn face_size(&self, f: u32) -> u32 {
        self.polygons.face_offsets[f as usize + 1] - self.polygons.face_offsets[f as usize]
    }
    pub fn face_vertices(&self, f: u32) -> &'a [u32] {
        self.polygons.face(f as usize)
    }

    /// The half-edge of edge `e` (either direction).
    pub fn edge_halfedge(&self, e: u32) -> u32 {
        self.half_edges.edges().edge_halfedge[e as usize]
    }
    pub fn is_boundary_edge(&self, e: u32) -> bool {
        self.is_boundary_halfedge(self.half_edges.edges().edge_halfedge[e as usize])
    }

    /// The first outgoing half-edge of `v` (its boundary one if `v` is on the boundary), `NONE`
    /// when no face uses `v`.
    pub fn vertex_halfedge(&self, v: u32) -> u32 {
        self.half_edges.vertex_halfedge[v as usize]
    }
    pub fn is_used(&self, v: u32) -> bool {
        self.half_edges.vertex_halfedge[v as usize] != NONE
    }
    pub fn is_boundary_vertex(&self, v: u32) -> bool {
        let h = self.half_edges.vertex_halfedge[v as usize];
        h != NONE && self.half_edges.twin[h as usize] == NONE
    }

    /// The next outgoing half-edge counter-clockwise around `origin(h)`, `NONE` past the last face
    /// of a boundary fan.
    #[inline]
    pub fn rotate_ccw(&self, h: u32) -> u32 {
        self.twin(self.prev(h))
    }

    /// Outgoing half-edges around `origin(start)`, counter-clockwise from `start`, each once.
    pub fn fan_from(&self, start: u32) -> impl Iterator<Item = u32> + 'a {
        let topology = *self;
        let mut current = start;
        let mut steps = 0usize;
        let limit = self.halfedge_count();
        std::iter::from_fn(move || {
            if current == NONE || steps > limit {
                return None;
            }
            let h = current;
            steps += 1;
            let next = topology.rotate_ccw(h);
            current = if next == start { NONE } else { next };
            Some(h)
        })
    }

    /// Outgoing half-edges of `v` counter-clockwise, starting at `vertex_halfedge(v)`.
    pub fn outgoing(&self, v: u32) -> impl Iterator<Item = u32> + 'a {
        self.fan_from(self.half_edges.vertex_halfedge[v as usize])
    }

    /// Number of faces around `v`.
    pub fn face_valence(&self, v: u32) -> usize {
        self.outgoing(v).count()
    }

    /// Number of edges at `v` (the paper's valence): faces, plus one on the boundary.
    pub fn valence(&self, v: u32) -> usize {
        let faces = self.face_valence(v);
        faces + usize::from(self.is_boundary_vertex(v))
    }
}

/// `next` and `prev` within a face, with quads answered by bit operations: the twin search is
/// compiled once for them (nearly every mesh after a subdivision step) and once for any mesh.
pub(super) trait FaceCycle: Copy + Send + Sync {
    fn next(self, h: u32) -> u32;
    fn prev(self, h: u32) -> u32;
}

#[derive(Clone, Copy)]
pub(super) struct Quads;

impl FaceCycle for Quads {
    #[inline]
    fn next(self, h: u32) -> u32 {
        (h & !3) | ((h + 1) & 3)
    }
    #[inline]
    fn prev(self, h: u32) -> u32 {
        (h & !3) | (h.wrapping_sub(1) & 3)
    }
}

impl FaceCycle for Topology<'_> {
    #[inline]
    fn next(self, h: u32) -> u32 {
        Topology::next(&self, h)
    }
    #[inline]
    fn prev(self, h: u32) -> u32 {
        Topology::prev(&self, h)
    }
}
