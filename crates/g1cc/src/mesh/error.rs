//! The errors of g1cc, each naming the file and line, or the face, vertex or option, that a user
//! has to look at. Every variant belongs to one [`ErrorFamily`], the layer that finds it:
//! reading a file, validating a mesh, building a surface (preconditions and what a scheme
//! supports), exporting a file, a call the API does not accept, or a size refused before it is
//! allocated. The Python bindings raise one exception class per family (`g1cc.Error` and its
//! subclasses); [`MeshError::family`] says which.

use std::path::PathBuf;

use thiserror::Error;

/// The layer an error comes from, which is what a caller can do about it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorFamily {
    /// A file could not be read or parsed (`mesh::io`).
    Read,
    /// The mesh itself is invalid: indices, degenerate faces, non-finite or non-manifold
    /// input, orientation, features that do not fit it.
    Mesh,
    /// The mesh is valid but the scheme cannot build it as it is: the paper's precondition
    /// (prepare it first), rings of quads, rings larger than the scheme supports.
    Build,
    /// A file could not be written: the format, a number it cannot hold, or the system.
    Export,
    /// A call the API does not accept: a wrong count, an unknown option value, an operation the
    /// object does not support.
    Usage,
    /// An output refused before it was allocated, against the memory there is.
    Resources,
    /// A defect of g1cc (no input should cause one).
    Internal,
}

/// Every error g1cc reports (of every layer: see [`ErrorFamily`]).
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

    /// Flat face arrays whose offsets do not describe faces.
    #[error("face offsets must start at 0, never decrease, and end at the number of face indices")]
    BadFaceOffsets,

    /// A scheme's precondition does not hold on the mesh given to it unprepared.
    #[error("{scheme} needs {needs}, but {} (prepare the mesh first)", reasons.join("; "))]
    PreconditionNotMet { scheme: &'static str, needs: &'static str, reasons: Vec<String> },

    /// Preparation took all its steps and the precondition still fails: a defect of the
    /// preparation logic, not of the mesh.
    #[error("the precondition still fails after {steps} Catmull–Clark steps: {}", reasons.join("; "))]
    PreparationDidNotConverge { steps: usize, reasons: Vec<String> },

    /// A ring asked of a vertex whose faces are not all quads.
    #[error("the one-ring of vertex {vertex} needs quads, but face {face} has {sides} sides")]
    RingNotOfQuads { vertex: usize, face: usize, sides: usize },

    /// The 2N+8 stencil asked where its vertices are not what it needs.
    #[error("{}", if *on_boundary {
        format!("vertex {vertex} is on the boundary: no 2N+8 stencil")
    } else {
        format!("the 2N+8 stencil needs vertex {vertex} to be a regular interior vertex (valence 4, quads)")
    })]
    StencilNotAvailable { vertex: usize, on_boundary: bool },

    /// A vertex-based query for a vertex no face uses.
    #[error("vertex {vertex} is used by no face")]
    UnusedVertex { vertex: usize },

    /// Positions for a mesh, in a different number than its vertices.
    #[error("expected {expected} {what}, got {got}")]
    WrongCount { what: String, expected: usize, got: usize },

    /// An option value outside those accepted (`accepted` lists them).
    #[error("{option} must be {accepted}, not {value:?}")]
    BadOption { option: &'static str, value: String, accepted: &'static str },

    /// A file name whose extension names no format that can be written there.
    #[error("cannot save {what} as {}; use one of {accepted}",
        if extension.is_empty() { "a file without extension".to_string() } else { format!(".{extension}") })]
    UnknownFormat { what: &'static str, extension: String, accepted: &'static str },

    /// Samples per patch side whose tessellation would not fit 32-bit vertex ids.
    #[error("a tessellation of {patch_count} patches with {samples}x{samples} samples would have more than 2^32 vertices; use fewer samples")]
    TooManySamples { patch_count: usize, samples: usize },

    /// An operation the object cannot do (`reason` says why).
    #[error("{reason}")]
    NotSupported { reason: &'static str },

    /// A defect of g1cc itself, found where no input should lead (the message says where).
    #[error("internal error in g1cc ({0}); this is a bug, please report it with the input that caused it")]
    Internal(String),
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

    /// The layer the error comes from (that of its root, for an error located in a file).
    pub fn family(&self) -> ErrorFamily {
        match self.root() {
            MeshError::Io { .. } | MeshError::Empty { .. } | MeshError::Parse { .. } | MeshError::InFile { .. } => {
                ErrorFamily::Read
            }
            MeshError::NoFaces
            | MeshError::IndexOutOfRange { .. }
            | MeshError::DegenerateFace { .. }
            | MeshError::NonFiniteVertex { .. }
            | MeshError::NonManifoldEdge { .. }
            | MeshError::NonManifoldVertex { .. }
            | MeshError::InconsistentOrientation { .. }
            | MeshError::BadFeature { .. }
            | MeshError::BadFaceOffsets => ErrorFamily::Mesh,
            MeshError::UnsupportedVertex { .. }
            | MeshError::UnsupportedFace { .. }
            | MeshError::PreconditionNotMet { .. }
            | MeshError::RingNotOfQuads { .. }
            | MeshError::StencilNotAvailable { .. } => ErrorFamily::Build,
            MeshError::Write { .. }
            | MeshError::NonFiniteResult { .. }
            | MeshError::OutOfSinglePrecision { .. }
            | MeshError::UnknownFormat { .. } => ErrorFamily::Export,
            MeshError::UnusedVertex { .. }
            | MeshError::WrongCount { .. }
            | MeshError::BadOption { .. }
            | MeshError::TooManySamples { .. }
            | MeshError::NotSupported { .. } => ErrorFamily::Usage,
            MeshError::TooLarge { .. } => ErrorFamily::Resources,
            // Preparation that does not reach the precondition is a defect of its logic.
            MeshError::PreparationDidNotConverge { .. } | MeshError::Internal(_) => ErrorFamily::Internal,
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
