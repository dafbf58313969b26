//! Errors of the mesh layer: every way an input mesh can be unreadable or unusable, each naming
//! the file and line, or the face and vertex ids, that a user has to look at.

use std::path::PathBuf;

use thiserror::Error;

/// A mesh that could not be read, built or validated.
#[derive(Debug, Error)]
pub enum MeshError {
    #[error("{}: cannot read: {source}", path.display())]
    Io { path: PathBuf, source: std::io::Error },

    /// Writing failed; `path` is the file asked for (never the temporary file beside it).
    #[error("{}: cannot write: {source}", path.display())]
    Write { path: PathBuf, source: std::io::Error },

    #[error("{}: {message}", path.display())]
    Empty { path: PathBuf, message: String },

    #[error("{}:{line}: {message}", path.display())]
    Parse { path: PathBuf, line: usize, message: String },

    /// A topological or geometric error found after parsing, located at the file line that
    /// defines the offending face or vertex.
    #[error("{}{}: {source}", path.display(), line.map(|l| format!(":{l}")).unwrap_or_default())]
    InFile { path: PathBuf, line: Option<usize>, source: Box<MeshError> },

    #[error("mesh has no faces")]
    NoFaces,

    #[error("face {face}: vertex index {index} is out of range (the mesh has {vertex_count} vertices)")]
    IndexOutOfRange { face: usize, index: i64, vertex_count: usize },

    #[error("face {face} is degenerate: {reason}")]
    DegenerateFace { face: usize, reason: String },

    #[error("vertex {vertex} has a non-finite coordinate ({value})")]
    NonFiniteVertex { vertex: usize, value: f64 },

    #[error("non-manifold edge ({a}, {b}): it is used by {} faces {} (at most 2 allowed; 0-based ids)", faces.len(), first_ids(faces))]
    NonManifoldEdge { a: usize, b: usize, faces: Vec<usize> },

    #[error("non-manifold vertex {vertex}: two or more separate fans of faces meet there")]
    NonManifoldVertex { vertex: usize },

    #[error(
        "faces {face_a} and {face_b} are oriented inconsistently across edge ({a}, {b}); {}",
        if *orientable { "the component is orientable: re-read with reorient=True (CLI: --reorient) to fix it" }
        else { "the component is not orientable (Möbius-like), so it cannot be fixed" }
    )]
    InconsistentOrientation { face_a: usize, face_b: usize, a: usize, b: usize, orientable: bool },

    /// A number that would be written to a file is NaN or infinite.
    #[error(
        "{what} is not finite ({value}): the vertex coordinates are too large (or too small) for double precision once \
         the smoothing weights are applied; scale the mesh towards unit size. Nothing was written"
    )]
    NonFiniteResult { what: String, value: f64 },

    /// A finite number beyond what a single-precision format (STL, glTF) can store.
    #[error(
        "{what} is {value:e}, beyond the largest number this format stores (single precision, about 3.4e38); \
         scale the mesh towards unit size. Nothing was written"
    )]
    OutOfSinglePrecision { what: String, value: f64 },

    /// An output refused before it was allocated (see `mesh::limits`).
    #[error("{what} would need {needed}, but {limit}; ask for less")]
    TooLarge { what: String, needed: String, limit: String },

    /// A vertex the chosen scheme has no construction for (the mesh itself is valid).
    #[error("vertex {vertex}: {reason}")]
    UnsupportedVertex { vertex: usize, reason: String },

    /// A face the chosen scheme has no construction for (the mesh itself is valid).
    #[error("face {face}: {reason}")]
    UnsupportedFace { face: usize, reason: String },

    /// A crease, corner or hole that does not fit the mesh; `index` counts from 0 among the
    /// features of its kind, in the order given.
    #[error("{kind} {index}: {message}")]
    BadFeature { kind: &'static str, index: usize, message: String },

    #[error("{0}")]
    Invalid(String),
}

/// The first few ids of a list, for messages.
fn first_ids(ids: &[usize]) -> String {
    let shown: Vec<String> = ids.iter().take(6).map(usize::to_string).collect();
    format!("[{}{}]", shown.join(", "), if ids.len() > 6 { ", …" } else { "" })
}

impl MeshError {
    /// The first face an error names, used to point at the line that defines it.
    pub(crate) fn face(&self) -> Option<usize> {
        match self {
            MeshError::IndexOutOfRange { face, .. } | MeshError::DegenerateFace { face, .. } | MeshError::UnsupportedFace { face, .. } => {
                Some(*face)
            }
            MeshError::NonManifoldEdge { faces, .. } => faces.first().copied(),
            MeshError::InconsistentOrientation { face_b, .. } => Some(*face_b),
            _ => None,
        }
    }

    /// The vertex an error names, used to point at the line that defines it.
    pub(crate) fn vertex(&self) -> Option<usize> {
        match self {
            MeshError::NonFiniteVertex { vertex, .. }
            | MeshError::NonManifoldVertex { vertex, .. }
            | MeshError::UnsupportedVertex { vertex, .. } => Some(*vertex),
            _ => None,
        }
    }

    /// The error at the root of a chain of `InFile` wrappers.
    pub fn root(&self) -> &MeshError {
        match self {
            MeshError::InFile { source, .. } => source.root(),
            other => other,
        }
    }
}

pub type MeshResult<T> = Result<T, MeshError>;
