//! Mesh layer (bottom of the stack): polygon meshes, half-edge topology, validation, one-rings
//! and stencils, statistics, the paper's precondition, and the readers and writers. Nothing here
//! knows about subdivision or patches.

pub mod error;
pub mod io;
pub mod limits;
pub mod orientation;
pub mod polygon_mesh;
pub mod precondition;
pub mod primitives;
pub mod rings;
pub mod statistics;
pub mod topology;

pub use error::{MeshError, MeshResult};
pub use polygon_mesh::{PolygonMesh, Tag};
pub use topology::{HalfEdges, Topology, NONE};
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
}

impl Mesh {
    /// Validates `polygons` and builds the topology. An inconsistently oriented mesh is an error
    /// (see [`Mesh::new_reoriented`]).
    pub fn new(polygons: PolygonMesh) -> MeshResult<Self> {
        polygons.validate_arrays()?;
        let half_edges = HalfEdges::build(&polygons)?;
        Ok(Self { polygons: Arc::new(polygons), half_edges: Arc::new(half_edges) })
    }

    /// Like [`Mesh::new`], but flips faces of orientable components into agreement first.
    /// Returns the mesh and the number of faces flipped.
    pub fn new_reoriented(mut polygons: PolygonMesh) -> MeshResult<(Self, usize)> {
        polygons.validate_arrays()?;
        match HalfEdges::build(&polygons) {
            Ok(half_edges) => Ok((Self { polygons: Arc::new(polygons), half_edges: Arc::new(half_edges) }, 0)),
            Err(MeshError::InconsistentOrientation { orientable: true, .. }) => {
                let flipped = orientation::orient_consistently(&mut polygons)?;
                let half_edges = HalfEdges::build(&polygons)?;
                Ok((Self { polygons: Arc::new(polygons), half_edges: Arc::new(half_edges) }, flipped))
            }
            Err(other) => Err(other),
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
            return Err(MeshError::Invalid(format!(
                "expected {} vertex positions, got {}",
                self.vertex_count(),
                positions.len()
            )));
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
                    tags: shared.tags.clone(),
                })
            }
        }
        Ok(())
    }

    /// A mesh whose twins are already known, as Catmull–Clark refinement knows them: skips the
    /// checks, which hold by construction.
    pub(crate) fn from_known_twins(polygons: PolygonMesh, twin: Vec<u32>) -> Self {
        let half_edges = HalfEdges::from_twins(&polygons, twin);
        Self { polygons: Arc::new(polygons), half_edges: Arc::new(half_edges) }
    }

    pub fn polygons(&self) -> &PolygonMesh {
        &self.polygons
    }
    pub fn topology(&self) -> Topology<'_> {
        Topology { polygons: &self.polygons, half_edges: &self.half_edges }
    }
    pub fn positions(&self) -> &[[f64; 3]] {
        &self.polygons.positions
    }
    pub fn tags(&self) -> &[Tag] {
        &self.polygons.tags
    }
    pub fn vertex_count(&self) -> usize {
        self.polygons.vertex_count()
    }
    pub fn face_count(&self) -> usize {
        self.polygons.face_count()
    }
    pub fn is_all_quads(&self) -> bool {
        self.half_edges.is_all_quads()
    }

    /// An extraordinary vertex: interior with valence ≠ 4, or on the boundary with 3 or more
    /// faces (a corner, with one face, is not one). See `shared/meshes/README.md`.
    pub fn is_extraordinary(&self, v: u32) -> bool {
        self.extraordinary_flags()[v as usize]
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
                .map(|(v, &faces)| VertexFlags::classify(faces as usize, t.is_boundary_vertex(v as u32)))
                .unzip();
            VertexFlags { extraordinary, regular }
        })
    }
}
