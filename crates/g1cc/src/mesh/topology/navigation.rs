//! Half-edge navigation: [`Topology`] views a mesh's faces with its half-edges.

use super::{HalfEdges, NONE};
use crate::mesh::ids::{EdgeId, FaceId, HalfEdgeId, VertexId};
use crate::mesh::polygon_mesh::PolygonMesh;

/// Half-edge navigation over a mesh: its faces ([`PolygonMesh`]) with their [`HalfEdges`].
#[derive(Clone, Copy, Debug)]
pub struct Topology<'a> {
    pub(crate) polygons: &'a PolygonMesh,
    pub(crate) half_edges: &'a HalfEdges,
}

impl<'a> Topology<'a> {
    /// Every vertex of the mesh, used by a face or not.
    pub fn vertex_count(&self) -> usize {
        self.half_edges.vertex_halfedge.len()
    }
    /// Faces of the mesh.
    pub fn face_count(&self) -> usize {
        self.polygons.face_offsets.len() - 1
    }
    /// Half-edges, which are the face corners.
    pub fn halfedge_count(&self) -> usize {
        self.polygons.face_vertices.len()
    }
    /// Undirected edges (numbered when first asked for).
    pub fn edge_count(&self) -> usize {
        self.half_edges.edges().edge_halfedge.len()
    }

    /// Every vertex, in order.
    pub fn vertices(&self) -> impl DoubleEndedIterator<Item = VertexId> + ExactSizeIterator + Clone {
        VertexId::all(self.vertex_count())
    }
    /// Every face, in order.
    pub fn faces(&self) -> impl DoubleEndedIterator<Item = FaceId> + ExactSizeIterator + Clone {
        FaceId::all(self.face_count())
    }
    /// Every half-edge, in order (face by face, corner by corner).
    pub fn halfedges(&self) -> impl DoubleEndedIterator<Item = HalfEdgeId> + ExactSizeIterator + Clone {
        HalfEdgeId::all(self.halfedge_count())
    }
    /// Every undirected edge, in order.
    pub fn edges(&self) -> impl DoubleEndedIterator<Item = EdgeId> + ExactSizeIterator + Clone {
        EdgeId::all(self.edge_count())
    }

    /// The vertex `h` starts at: its face corner's vertex.
    #[inline]
    pub fn origin(&self, h: HalfEdgeId) -> VertexId {
        VertexId(self.polygons.face_vertices[h.index()])
    }
    /// The vertex `h` ends at: the next corner's vertex.
    #[inline]
    pub fn dest(&self, h: HalfEdgeId) -> VertexId {
        self.origin(self.next(h))
    }
    /// The face `h` belongs to.
    #[inline]
    pub fn face(&self, h: HalfEdgeId) -> FaceId {
        FaceId(self.face_index(h.0))
    }
    /// The opposite half-edge, `None` on the boundary.
    #[inline]
    pub fn twin(&self, h: HalfEdgeId) -> Option<HalfEdgeId> {
        let t = self.half_edges.twin[h.index()];
        (t != NONE).then_some(HalfEdgeId(t))
    }
    /// The undirected edge of `h`.
    #[inline]
    pub fn edge(&self, h: HalfEdgeId) -> EdgeId {
        EdgeId(self.half_edges.edges().edge_of[h.index()])
    }
    /// The next half-edge of `h`'s face (counter-clockwise).
    #[inline]
    pub fn next(&self, h: HalfEdgeId) -> HalfEdgeId {
        HalfEdgeId(self.next_index(h.0))
    }
    /// The previous half-edge of `h`'s face.
    #[inline]
    pub fn prev(&self, h: HalfEdgeId) -> HalfEdgeId {
        HalfEdgeId(self.prev_index(h.0))
    }
    /// Whether `h` stands for its edge when edges are counted once: it has the smaller index
    /// of the two half-edges, or no twin.
    #[inline]
    pub fn is_edge_representative(&self, h: HalfEdgeId) -> bool {
        self.twin(h).is_none_or(|t| h < t)
    }
    /// Whether `h` has no twin.
    #[inline]
    pub fn is_boundary_halfedge(&self, h: HalfEdgeId) -> bool {
        self.half_edges.twin[h.index()] == NONE
    }

    /// Half-edges of face `f`, in order.
    pub fn face_halfedges(&self, f: FaceId) -> impl DoubleEndedIterator<Item = HalfEdgeId> + ExactSizeIterator + Clone {
        let (start, end) = (self.polygons.face_offsets[f.index()], self.polygons.face_offsets[f.index() + 1]);
        (start..end).map(HalfEdgeId)
    }
    /// The first half-edge of face `f` (its first corner).
    pub fn first_halfedge(&self, f: FaceId) -> HalfEdgeId {
        HalfEdgeId(self.polygons.face_offsets[f.index()])
    }
    /// Where `h` is in its face: 0 for the face's first half-edge, and so on (the corner, or
    /// the side, of the face that `h` is).
    #[inline]
    pub fn position_in_face(&self, h: HalfEdgeId) -> usize {
        (h.0 - self.first_halfedge(self.face(h)).0) as usize
    }
    /// Corners of face `f`.
    pub fn face_size(&self, f: FaceId) -> u32 {
        self.polygons.face_offsets[f.index() + 1] - self.polygons.face_offsets[f.index()]
    }
    /// The vertices of face `f`, in order, as the mesh stores them.
    pub fn face_vertices(&self, f: FaceId) -> &'a [u32] {
        self.polygons.face(f.index())
    }

    /// The half-edge of edge `e` with the smaller index (either direction).
    pub fn edge_halfedge(&self, e: EdgeId) -> HalfEdgeId {
        HalfEdgeId(self.half_edges.edges().edge_halfedge[e.index()])
    }
    /// Whether edge `e` has one face.
    pub fn is_boundary_edge(&self, e: EdgeId) -> bool {
        self.is_boundary_halfedge(self.edge_halfedge(e))
    }

    /// The first outgoing half-edge of `v` (its boundary one if `v` is on the boundary), `None`
    /// when no face uses `v`.
    pub fn vertex_halfedge(&self, v: VertexId) -> Option<HalfEdgeId> {
        let h = self.half_edges.vertex_halfedge[v.index()];
        (h != NONE).then_some(HalfEdgeId(h))
    }
    /// Whether a face uses `v`.
    pub fn is_used(&self, v: VertexId) -> bool {
        self.half_edges.vertex_halfedge[v.index()] != NONE
    }
    /// Whether `v` is used and on the boundary.
    pub fn is_boundary_vertex(&self, v: VertexId) -> bool {
        self.vertex_halfedge(v).is_some_and(|h| self.is_boundary_halfedge(h))
    }

    /// The next outgoing half-edge counter-clockwise around `origin(h)`, `None` past the last
    /// face of a boundary fan.
    #[inline]
    pub fn rotate_ccw(&self, h: HalfEdgeId) -> Option<HalfEdgeId> {
        self.twin(self.prev(h))
    }

    /// Outgoing half-edges around `origin(start)`, counter-clockwise from `start`, each once.
    pub fn fan_from(&self, start: HalfEdgeId) -> impl Iterator<Item = HalfEdgeId> + 'a {
        self.fan_from_option(Some(start))
    }

    fn fan_from_option(&self, start: Option<HalfEdgeId>) -> impl Iterator<Item = HalfEdgeId> + 'a {
        let topology = *self;
        let mut current = start;
        let mut steps = 0usize;
        let limit = self.halfedge_count();
        std::iter::from_fn(move || {
            let h = current.filter(|_| steps <= limit)?;
            steps += 1;
            current = topology.rotate_ccw(h).filter(|&next| Some(next) != start);
            Some(h)
        })
    }

    /// Outgoing half-edges of `v` counter-clockwise, starting at `vertex_halfedge(v)` (none for
    /// an unused vertex).
    pub fn outgoing(&self, v: VertexId) -> impl Iterator<Item = HalfEdgeId> + 'a {
        self.fan_from_option(self.vertex_halfedge(v))
    }

    /// Number of faces around `v`.
    pub fn face_valence(&self, v: VertexId) -> usize {
        self.outgoing(v).count()
    }

    /// Number of edges at `v` (the paper's valence): faces, plus one on the boundary.
    pub fn valence(&self, v: VertexId) -> usize {
        let faces = self.face_valence(v);
        faces + usize::from(self.is_boundary_vertex(v))
    }

    /// [`Topology::face`] on a bare index, for the twin search's arrays.
    #[inline]
    pub(super) fn face_index(&self, h: u32) -> u32 {
        match self.half_edges.uniform_face_size {
            0 => self.half_edges.face_of[h as usize],
            // Quads are the common case, and a shift costs a cycle where a division costs 25.
            4 => h >> 2,
            size => h / size,
        }
    }
    /// [`Topology::next`] on a bare index.
    #[inline]
    fn next_index(&self, h: u32) -> u32 {
        match self.half_edges.uniform_face_size {
            0 => {
                let face = self.face_index(h) as usize;
                let end = self.polygons.face_offsets[face + 1];
                if h + 1 == end { self.polygons.face_offsets[face] } else { h + 1 }
            }
            4 => Quads.next(h),
            size => if (h + 1) % size == 0 { h + 1 - size } else { h + 1 },
        }
    }
    /// [`Topology::prev`] on a bare index.
    #[inline]
    fn prev_index(&self, h: u32) -> u32 {
        match self.half_edges.uniform_face_size {
            0 => {
                let face = self.face_index(h) as usize;
                let start = self.polygons.face_offsets[face];
                if h == start { self.polygons.face_offsets[face + 1] - 1 } else { h - 1 }
            }
            4 => Quads.prev(h),
            size => if h % size == 0 { h + size - 1 } else { h - 1 },
        }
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
        self.next_index(h)
    }
    #[inline]
    fn prev(self, h: u32) -> u32 {
        self.prev_index(h)
    }
}
