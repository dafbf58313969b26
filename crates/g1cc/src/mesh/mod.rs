//! Mesh layer (bottom of the stack): polygon meshes, half-edge topology, validation, one-rings
//! and stencils, statistics, the paper's precondition, and the readers and writers. Nothing here
//! knows about subdivision or patches.

pub mod error;
pub mod features;
pub mod ids;
pub mod io;
pub mod limits;
pub mod orientation;
pub mod polygon_mesh;
pub mod precondition;
pub mod primitives;
pub mod rings;
pub mod pinches;
pub mod sheets;
pub mod statistics;
pub mod topology;

pub use error::{ErrorFamily, MeshError, MeshResult};
pub use features::{BoundaryInterpolation, Corner, Crease, Features, Sharpness, INFINITELY_SHARP};
pub use polygon_mesh::{PolygonMesh, Tag};
pub use ids::{EdgeId, FaceId, HalfEdgeId, VertexId};
pub use topology::{HalfEdges, Topology};
pub(crate) use topology::NONE;
use topology::VertexFlags;

use std::sync::Arc;

/// A validated manifold, consistently oriented polygon mesh with its topology. Vertices no face
/// uses are kept (so indices match the input) but stay out of the topology.
///
/// Cloning is cheap: the arrays are shared (a surface keeps the mesh it was built on without
/// copying it), and moving the vertices of one clone copies what it shares first.
#[derive(Clone, Debug)]
pub struct Mesh {
    polygons: Arc<PolygonMesh>,
    half_edges: Arc<HalfEdges>,
    /// `polygons.features` by element.
    sharpness: Arc<Sharpness>,
}

impl Mesh {
    /// Validates `polygons` and builds the topology. An inconsistently oriented mesh is an error
    /// (see [`Mesh::new_reoriented`]).
    pub fn new(polygons: PolygonMesh) -> MeshResult<Self> {
        polygons.validate_arrays()?;
        let half_edges = HalfEdges::build(&polygons)?;
        Self::with_features(polygons, half_edges)
    }

    /// Validates the features against the topology (the error names the crease, corner or hole
    /// by its index in `polygons.features`).
    fn with_features(polygons: PolygonMesh, half_edges: HalfEdges) -> MeshResult<Self> {
        let sharpness = resolve_features(Topology { polygons: &polygons, half_edges: &half_edges })?;
        Ok(Self { polygons: Arc::new(polygons), half_edges: Arc::new(half_edges), sharpness: Arc::new(sharpness) })
    }

    /// Like [`Mesh::new`], but flips faces of orientable components into agreement first.
    /// Returns the mesh and the number of faces flipped.
    pub fn new_reoriented(polygons: PolygonMesh) -> MeshResult<(Self, usize)> {
        Self::new_repaired(polygons, true, false)
    }

    /// Like [`Mesh::new`] with repairs: with `reorient` as [`Mesh::new_reoriented`], and with
    /// `split_pinches` a vertex whose faces form several fans gets one vertex per fan
    /// ([`pinches::split_pinch_vertices`]; `polygons().pinch_copies` says which) instead of
    /// being a `NonManifoldVertex` error. Returns the mesh and the number of faces flipped.
    pub fn new_repaired(mut polygons: PolygonMesh, reorient: bool, split_pinches: bool) -> MeshResult<(Self, usize)> {
        polygons.validate_arrays()?;
        let (mut flipped, mut reoriented, mut split) = (0, false, false);
        loop {
            match HalfEdges::build(&polygons) {
                Ok(half_edges) => return Ok((Self::with_features(polygons, half_edges)?, flipped)),
                Err(MeshError::InconsistentOrientation { orientable: true, .. }) if reorient && !reoriented => {
                    flipped = orientation::orient_consistently(&mut polygons)?;
                    reoriented = true;
                }
                Err(MeshError::NonManifoldVertex { .. }) if split_pinches && !split => {
                    pinches::split_pinch_vertices(&mut polygons);
                    split = true;
                }
                Err(other) => return Err(other),
            }
        }
    }

    /// The same connectivity with new vertex positions (same count, all finite).
    pub fn with_positions(&self, positions: Vec<[f64; 3]>) -> MeshResult<Self> {
        let mut moved = self.clone();
        moved.set_positions(positions)?;
        Ok(moved)
    }

    /// Moves the vertices in place (same count, all finite); the topology stays.
    pub fn set_positions(&mut self, positions: Vec<[f64; 3]>) -> MeshResult<()> {
        if positions.len() != self.vertex_count() {
            return Err(MeshError::WrongCount { what: "vertex positions".into(), expected: self.vertex_count(), got: positions.len() });
        }
        if let Some((vertex, value)) =
            positions.iter().enumerate().find_map(|(v, p)| p.iter().find(|x| !x.is_finite()).map(|&x| (v, x)))
        {
            return Err(MeshError::NonFiniteVertex { vertex, value });
        }
        match Arc::get_mut(&mut self.polygons) {
            Some(polygons) => polygons.positions = positions,
            None => {
                let shared = &self.polygons;
                self.polygons = Arc::new(PolygonMesh {
                    positions,
                    face_offsets: shared.face_offsets.clone(),
                    face_vertices: shared.face_vertices.clone(),
                    features: shared.features.clone(),
                    tags: shared.tags.clone(),
                    pinch_copies: shared.pinch_copies.clone(),
                })
            }
        }
        Ok(())
    }

    /// A mesh whose twins and sharpness are already known, as Catmull–Clark refinement knows
    /// them: skips the checks, which hold by construction. `polygons.features` must list what
    /// `sharpness` holds.
    pub(crate) fn from_known_twins(polygons: PolygonMesh, twin: Vec<u32>, sharpness: Sharpness) -> Self {
        let half_edges = HalfEdges::from_twins(&polygons, twin);
        Self { polygons: Arc::new(polygons), half_edges: Arc::new(half_edges), sharpness: Arc::new(sharpness) }
    }

    /// The sharp features by element (creases per half-edge, corners per vertex, holes per face).
    pub fn sharpness(&self) -> &Sharpness {
        &self.sharpness
    }
    /// The sharp features as given (by vertex pairs and ids, as in the file).
    pub fn features(&self) -> &Features {
        &self.polygons.features
    }

    /// The same mesh with every semi-sharp crease and corner made infinitely sharp (what
    /// `prepare` hands on once its crease steps are spent, so that preparing again changes
    /// nothing), and how many crease edges that changed.
    pub fn with_semi_sharp_made_infinite(&self) -> (Self, usize) {
        let semi = |s: f32| s > 0.0 && s < INFINITELY_SHARP;
        let mut polygons = (*self.polygons).clone();
        let mut sharpness = (*self.sharpness).clone();
        let topology = self.topology();
        let changed = topology
            .halfedges()
            .filter(|&h| semi(sharpness.halfedge(h)) && topology.is_edge_representative(h))
            .count();
        for s in sharpness.halfedge.iter_mut().chain(sharpness.vertex.iter_mut()).filter(|s| semi(**s)) {
            *s = INFINITELY_SHARP;
        }
        for crease in polygons.features.creases.iter_mut().filter(|c| semi(c.sharpness)) {
            crease.sharpness = INFINITELY_SHARP;
        }
        for corner in polygons.features.corners.iter_mut().filter(|c| semi(c.sharpness)) {
            corner.sharpness = INFINITELY_SHARP;
        }
        (Self { polygons: Arc::new(polygons), half_edges: self.half_edges.clone(), sharpness: Arc::new(sharpness) }, changed)
    }

    /// The same mesh with no sharp features (what `ignore_creases` builds on): tags not
    /// applied stay as they were.
    pub fn without_features(&self) -> Self {
        if self.polygons.features == Features::default() {
            return self.clone();
        }
        let mut polygons = (*self.polygons).clone();
        polygons.features = Features::default();
        Self { polygons: Arc::new(polygons), half_edges: self.half_edges.clone(), sharpness: Arc::default() }
    }

    /// The faces, positions, features and tags.
    pub fn polygons(&self) -> &PolygonMesh {
        &self.polygons
    }
    /// Half-edge navigation over the mesh.
    pub fn topology(&self) -> Topology<'_> {
        Topology { polygons: &self.polygons, half_edges: &self.half_edges }
    }
    /// Vertex positions.
    pub fn positions(&self) -> &[[f64; 3]] {
        &self.polygons.positions
    }
    /// Tag lines read and not applied.
    pub fn tags(&self) -> &[Tag] {
        &self.polygons.tags
    }
    /// Vertices, used by a face or not.
    pub fn vertex_count(&self) -> usize {
        self.polygons.vertex_count()
    }
    /// Faces.
    pub fn face_count(&self) -> usize {
        self.polygons.face_count()
    }
    /// Whether every face is a quad.
    pub fn is_all_quads(&self) -> bool {
        self.half_edges.is_all_quads()
    }

    /// An extraordinary vertex: interior with valence ≠ 4, or on the boundary with 3 or more
    /// faces (a corner, with one face, is not one). See `docs/conventions.md`.
    pub fn is_extraordinary(&self, v: VertexId) -> bool {
        self.extraordinary_flags()[v.index()]
    }

    /// [`Mesh::is_extraordinary`] of every vertex (computed once per topology).
    pub fn extraordinary_flags(&self) -> &[bool] {
        &self.vertex_flags().extraordinary
    }

    /// Whether each vertex is a regular interior vertex (four faces around it).
    pub fn regular_flags(&self) -> &[bool] {
        &self.vertex_flags().regular
    }

    /// Found by the twin search; a mesh whose twins refinement derived counts them here. A
    /// manifold vertex has as many faces as corners, so one pass over the faces counts them
    /// all, where turning around each vertex would chase twins.
    fn vertex_flags(&self) -> &VertexFlags {
        self.half_edges.vertex_flags.get_or_init(|| {
            let mut corners = vec![0u32; self.vertex_count()];
            for &v in &self.polygons.face_vertices {
                corners[v as usize] += 1;
            }
            let t = self.topology();
            let (extraordinary, regular) = corners
                .iter()
                .enumerate()
                .map(|(v, &faces)| VertexFlags::classify(faces as usize, t.is_boundary_vertex(VertexId(v as u32))))
                .unzip();
            VertexFlags { extraordinary, regular }
        })
    }
}

/// [`Sharpness`] of `features` on a built topology: every crease must be an edge, every corner a
/// vertex and every hole a face of the mesh, and sharpness values must be ≥ 0 (not NaN).
fn resolve_features(topology: Topology<'_>) -> MeshResult<Sharpness> {
    let features = &topology.polygons.features;
    let bad = |kind: &'static str, index: usize, message: String| MeshError::BadFeature { kind, index, message };
    let mut sharpness = Sharpness { boundary: features.boundary, ..Default::default() };
    let vertex_count = topology.vertex_count();
    let check = |kind: &'static str, index: usize, value: f32| -> MeshResult<f32> {
        features::checked_sharpness(value as f64).map_err(|m| bad(kind, index, m))
    };
    if !features.creases.is_empty() {
        sharpness.halfedge = vec![0.0; topology.halfedge_count()];
        for (index, crease) in features.creases.iter().enumerate() {
            let [a, b] = crease.vertices;
            if a as usize >= vertex_count || b as usize >= vertex_count {
                return Err(bad("crease", index, format!("vertex {} is out of range (the mesh has {vertex_count} vertices; 0-based ids)", a.max(b))));
            }
            let value = check("crease", index, crease.sharpness)?;
            let find = |from: u32, to: u32| topology.outgoing(VertexId(from)).find(|&h| topology.dest(h) == VertexId(to));
            let h = find(a, b).or_else(|| find(b, a)).ok_or_else(|| {
                bad("crease", index, format!("vertices {a} and {b} are not the ends of an edge of the mesh (0-based ids)"))
            })?;
            sharpness.halfedge[h.index()] = value;
            if let Some(t) = topology.twin(h) {
                sharpness.halfedge[t.index()] = value;
            }
        }
    }
    if !features.corners.is_empty() {
        sharpness.vertex = vec![0.0; vertex_count];
        for (index, corner) in features.corners.iter().enumerate() {
            if corner.vertex as usize >= vertex_count {
                return Err(bad("corner", index, format!("vertex {} is out of range (the mesh has {vertex_count} vertices; 0-based ids)", corner.vertex)));
            }
            sharpness.vertex[corner.vertex as usize] = check("corner", index, corner.sharpness)?;
        }
    }
    if !features.holes.is_empty() {
        let face_count = topology.face_count();
        sharpness.hole = vec![false; face_count];
        for (index, &face) in features.holes.iter().enumerate() {
            if face as usize >= face_count {
                return Err(bad("hole", index, format!("face {face} is out of range (the mesh has {face_count} faces; 0-based ids)")));
            }
            sharpness.hole[face as usize] = true;
        }
    }
    Ok(sharpness)
}
