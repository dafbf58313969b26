//! Half-edge topology over flat arrays (OpenSubdiv Vtr style), built in O(E log max valence),
//! in four parts: the arrays ([`HalfEdges`], this file), the search for twins that fills them
//! (`twins.rs`, the one place with `unsafe`, behind the safe `link_corners`), the navigation over
//! them ([`Topology`], `navigation.rs`) and the queries over a whole mesh (`queries.rs`).
//!
//! Half-edge `h` is face corner `h` of `PolygonMesh::face_vertices`: it runs from that corner's
//! vertex to the next corner's vertex of the same face, so the half-edges of face `f` are
//! `face_offsets[f]..face_offsets[f + 1]` and no index array is stored for `next`/`prev`.
//! Boundary half-edges have no twin (stored as `NONE`; [`Topology::twin`] says `None`). Conventions: `docs/conventions.md`.

mod navigation;
mod queries;
mod twins;

pub use navigation::Topology;

use super::error::MeshResult;
use super::polygon_mesh::PolygonMesh;

/// Marks a missing half-edge in the stored arrays (the API answers `None`).
pub(crate) const NONE: u32 = u32::MAX;

/// Two classes of vertex the surface layers ask about for every face.
#[derive(Clone, Debug, Default)]
pub(crate) struct VertexFlags {
    pub(crate) extraordinary: Vec<bool>,
    /// Interior with four faces.
    pub(crate) regular: Vec<bool>,
}

impl VertexFlags {
    /// `(extraordinary, regular)` of a vertex in `faces` faces (0: unused), on the boundary
    /// or not.
    #[inline]
    pub(crate) fn classify(faces: usize, boundary: bool) -> (bool, bool) {
        let used = faces > 0;
        (used && if boundary { faces >= 3 } else { faces != 4 }, used && !boundary && faces == 4)
    }
}

/// Undirected edges: edges are numbered in the order of their first half-edge.
#[derive(Clone, Debug)]
struct Edges {
    /// Edge id of each half-edge.
    edge_of: Vec<u32>,
    /// Per edge, its half-edge with the smaller index.
    edge_halfedge: Vec<u32>,
}

impl Edges {
    fn number(twin: &[u32]) -> Self {
        // Pushed in order, never pre-filled: at this size, touching memory twice costs more
        // than the arithmetic.
        let mut edge_of = Vec::with_capacity(twin.len());
        let mut edge_halfedge = Vec::with_capacity(twin.len() / 2 + 1);
        for (h, &t) in twin.iter().enumerate() {
            if t == NONE || (h as u32) < t {
                edge_of.push(edge_halfedge.len() as u32);
                edge_halfedge.push(h as u32);
            } else {
                edge_of.push(edge_of[t as usize]);
            }
        }
        Self { edge_of, edge_halfedge }
    }
}

/// The half-edge arrays of a mesh. They hold no face data of their own: [`Topology`] views
/// them together with the mesh's [`PolygonMesh`].
#[derive(Clone, Debug)]
pub struct HalfEdges {
    /// Face size when every face has it (then the face of `h` is `h / size`), else 0.
    uniform_face_size: u32,
    /// Face of each half-edge; empty when the face size is uniform.
    face_of: Vec<u32>,
    /// Opposite half-edge, `NONE` on the boundary.
    twin: Vec<u32>,
    /// The undirected edges, numbered when first asked for (building a surface never asks).
    edges: std::sync::OnceLock<Edges>,
    /// Outgoing half-edge per vertex: the boundary one for a boundary vertex (so that turning
    /// counter-clockwise from it sweeps the whole fan), else the one with the smallest index;
    /// `NONE` for a vertex no face uses.
    vertex_halfedge: Vec<u32>,
    /// `Mesh::extraordinary_flags` and `Mesh::regular_flags`: found with the twins when these
    /// are searched (each vertex's faces are counted there anyway), else when first asked for.
    pub(crate) vertex_flags: std::sync::OnceLock<VertexFlags>,
}

impl HalfEdges {
    /// Builds and validates the half-edges: non-manifold edges, inconsistent orientation and
    /// non-manifold vertices are errors. `polygons` must have passed `validate_arrays`.
    pub fn build(polygons: &PolygonMesh) -> MeshResult<Self> {
        let mut half_edges = Self::without_twins(polygons);
        let (twin, vertex_halfedge, flags) = twins::link_corners(Topology { polygons, half_edges: &half_edges })?;
        half_edges.twin = twin;
        half_edges.vertex_halfedge = vertex_halfedge;
        half_edges.vertex_flags = flags.into();
        Ok(half_edges)
    }

    /// Completes the arrays from known twins (of a mesh known to be manifold and oriented).
    pub(crate) fn from_twins(polygons: &PolygonMesh, twin: Vec<u32>) -> Self {
        let mut vertex_halfedge = vec![NONE; polygons.vertex_count()];
        for h in 0..twin.len() {
            let t = twin[h];
            let v = polygons.face_vertices[h] as usize;
            let current = vertex_halfedge[v];
            if current == NONE || (t == NONE && twin[current as usize] != NONE) {
                vertex_halfedge[v] = h as u32;
            }
        }
        Self { twin, vertex_halfedge, ..Self::without_twins(polygons) }
    }

    /// The face arrays, which `next` and `prev` need, with no twins and no vertices yet.
    fn without_twins(polygons: &PolygonMesh) -> Self {
        let sizes = polygons.face_offsets.windows(2).map(|w| w[1] - w[0]);
        let first_size = polygons.face_offsets[1] - polygons.face_offsets[0];
        let uniform_face_size = if sizes.clone().all(|s| s == first_size) { first_size } else { 0 };
        let mut face_of = Vec::new();
        if uniform_face_size == 0 {
            face_of = Vec::with_capacity(polygons.face_vertices.len());
            for (f, size) in sizes.enumerate() {
                face_of.extend(std::iter::repeat(f as u32).take(size as usize));
            }
        }
        Self {
            uniform_face_size,
            face_of,
            twin: Vec::new(),
            edges: Default::default(),
            vertex_halfedge: Vec::new(),
            vertex_flags: Default::default(),
        }
    }

    /// Known from the face sizes, which were compared once at build.
    pub(crate) fn is_all_quads(&self) -> bool {
        self.uniform_face_size == 4
    }

    fn edges(&self) -> &Edges {
        self.edges.get_or_init(|| Edges::number(&self.twin))
    }
}
