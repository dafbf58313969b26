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
    /// Reading failed at the system level (missing file, permissions).
    #[error("{}: cannot read: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },

    /// Writing failed; `path` is the file asked for (never the temporary file beside it).
    #[error("{}: cannot write: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },

    /// A file that holds no mesh.
    #[error("{}: {message}", path.display())]
    Empty {
        /// The file.
        path: PathBuf,
        /// What is wrong, in words.
        message: String,
    },

    /// A line of a file that does not parse.
    #[error("{}:{line}: {message}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// The 1-based line of the file.
        line: usize,
        /// What is wrong, in words.
        message: String,
    },

    /// A topological or geometric error found after parsing, located at the file line that
    /// defines the offending face or vertex.
    #[error("{}{}: {source}", path.display(), line.map(|l| format!(":{l}")).unwrap_or_default())]
    InFile {
        /// The file.
        path: PathBuf,
        /// The 1-based line that defines the face or vertex, when the reader knows it.
        line: Option<usize>,
        /// The underlying error.
        source: Box<MeshError>,
    },

    /// A mesh without faces.
    #[error("mesh has no faces")]
    NoFaces,

    /// A face that names a vertex the mesh does not have.
    #[error("face {face}: vertex index {index} is out of range (the mesh has {vertex_count} vertices)")]
    IndexOutOfRange {
        /// The face (0-based).
        face: usize,
        /// The 0-based index among its kind.
        index: i64,
        /// The mesh's vertex count.
        vertex_count: usize,
    },

    /// A face with fewer than three corners, or one that lists a vertex twice.
    #[error("face {face} is degenerate: {reason}")]
    DegenerateFace {
        /// The face (0-based).
        face: usize,
        /// Why, in words.
        reason: String,
    },

    /// A vertex coordinate that is NaN or infinite.
    #[error("vertex {vertex} has a non-finite coordinate ({value})")]
    NonFiniteVertex {
        /// The vertex (0-based).
        vertex: usize,
        /// The value found.
        value: f64,
    },

    /// An edge with more than two faces.
    #[error("non-manifold edge ({a}, {b}): it is used by {} faces {} (at most 2 allowed; 0-based ids)", faces.len(), first_ids(faces))]
    NonManifoldEdge {
        /// One end vertex of the edge (0-based).
        a: usize,
        /// The other end vertex (0-based).
        b: usize,
        /// The faces using the edge (0-based).
        faces: Vec<usize>,
    },

    /// A vertex where separate fans of faces meet.
    #[error("non-manifold vertex {vertex}: two or more separate fans of faces meet there")]
    NonManifoldVertex {
        /// The vertex (0-based).
        vertex: usize,
    },

    /// Two faces that run the same way along their shared edge.
    #[error(
        "faces {face_a} and {face_b} are oriented inconsistently across edge ({a}, {b}); {}",
        if *orientable { "the component is orientable: re-read with reorient=True (CLI: --reorient) to fix it" }
        else { "the component is not orientable (Möbius-like), so it cannot be fixed" }
    )]
    InconsistentOrientation {
        /// The first face (0-based).
        face_a: usize,
        /// The second face (0-based).
        face_b: usize,
        /// One end vertex of the edge (0-based).
        a: usize,
        /// The other end vertex (0-based).
        b: usize,
        /// Whether the component can be oriented consistently (then re-reading with reorientation fixes it).
        orientable: bool,
    },

    /// A number that would be written to a file is NaN or infinite.
    #[error(
        "{what} is not finite ({value}): the vertex coordinates are too large (or too small) for double precision once \
         the smoothing weights are applied; scale the mesh towards unit size. Nothing was written"
    )]
    NonFiniteResult {
        /// What was being made or checked, in words.
        what: String,
        /// The value found.
        value: f64,
    },

    /// A finite number beyond what a single-precision format (STL, glTF) can store.
    #[error(
        "{what} is {value:e}, beyond the largest number this format stores (single precision, about 3.4e38); \
         scale the mesh towards unit size. Nothing was written"
    )]
    OutOfSinglePrecision {
        /// What was being made or checked, in words.
        what: String,
        /// The value found.
        value: f64,
    },

    /// An output refused before it was allocated (see `mesh::limits`).
    #[error("{what} would need {needed}, but {limit}; ask for less")]
    TooLarge {
        /// What was being made or checked, in words.
        what: String,
        /// How much it would need, in words.
        needed: String,
        /// What is available, in words.
        limit: String,
    },

    /// A vertex the chosen scheme has no construction for (the mesh itself is valid).
    #[error("vertex {vertex}: {reason}")]
    UnsupportedVertex {
        /// The vertex (0-based).
        vertex: usize,
        /// Why, in words.
        reason: String,
    },

    /// A face the chosen scheme has no construction for (the mesh itself is valid).
    #[error("face {face}: {reason}")]
    UnsupportedFace {
        /// The face (0-based).
        face: usize,
        /// Why, in words.
        reason: String,
    },

    /// A crease, corner or hole that does not fit the mesh; `index` counts from 0 among the
    /// features of its kind, in the order given.
    #[error("{kind} {index}: {message}")]
    BadFeature {
        /// "crease", "corner" or "hole".
        kind: &'static str,
        /// The 0-based index among its kind.
        index: usize,
        /// What is wrong, in words.
        message: String,
    },

    /// Flat face arrays whose offsets do not describe faces.
    #[error("face offsets must start at 0, never decrease, and end at the number of face indices")]
    BadFaceOffsets,

    /// A scheme's precondition does not hold on the mesh given to it unprepared.
    #[error("{scheme} needs {needs}, but {} (prepare the mesh first)", reasons.join("; "))]
    PreconditionNotMet {
        /// The scheme, in words.
        scheme: &'static str,
        /// What the scheme needs, in words.
        needs: &'static str,
        /// Each way the precondition fails, in words.
        reasons: Vec<String>,
    },

    /// Preparation took all its steps and the precondition still fails: a defect of the
    /// preparation logic, not of the mesh.
    #[error("the precondition still fails after {steps} Catmull–Clark steps: {}", reasons.join("; "))]
    PreparationDidNotConverge {
        /// The Catmull–Clark steps taken.
        steps: usize,
        /// Each way the precondition fails, in words.
        reasons: Vec<String>,
    },

    /// A ring asked of a vertex whose faces are not all quads.
    #[error("the one-ring of vertex {vertex} needs quads, but face {face} has {sides} sides")]
    RingNotOfQuads {
        /// The vertex (0-based).
        vertex: usize,
        /// The face (0-based).
        face: usize,
        /// The face's number of sides.
        sides: usize,
    },

    /// The 2N+8 stencil asked where its vertices are not what it needs.
    #[error("{}", if *on_boundary {
        format!("vertex {vertex} is on the boundary: no 2N+8 stencil")
    } else {
        format!("the 2N+8 stencil needs vertex {vertex} to be a regular interior vertex (valence 4, quads)")
    })]
    StencilNotAvailable {
        /// The vertex (0-based).
        vertex: usize,
        /// Whether the vertex is on the boundary.
        on_boundary: bool,
    },

    /// A vertex-based query for a vertex no face uses.
    #[error("vertex {vertex} is used by no face")]
    UnusedVertex {
        /// The vertex (0-based).
        vertex: usize,
    },

    /// Positions for a mesh, in a different number than its vertices.
    #[error("expected {expected} {what}, got {got}")]
    WrongCount {
        /// What was being made or checked, in words.
        what: String,
        /// The count expected.
        expected: usize,
        /// The count given.
        got: usize,
    },

    /// An option value outside those accepted (`accepted` lists them).
    #[error("{option} must be {accepted}, not {value:?}")]
    BadOption {
        /// The option.
        option: &'static str,
        /// The value found.
        value: String,
        /// The values accepted, in words.
        accepted: &'static str,
    },

    /// A file name whose extension names no format that can be written there.
    #[error("cannot save {what} as {}; use one of {accepted}",
        if extension.is_empty() { "a file without extension".to_string() } else { format!(".{extension}") })]
    UnknownFormat {
        /// What was being made or checked, in words.
        what: &'static str,
        /// The file name's extension (without the dot).
        extension: String,
        /// The values accepted, in words.
        accepted: &'static str,
    },

    /// Samples per patch side whose tessellation would not fit 32-bit vertex ids.
    #[error("a tessellation of {patch_count} patches with {samples}x{samples} samples would have more than 2^32 vertices; use fewer samples")]
    TooManySamples {
        /// The patches of the surface.
        patch_count: usize,
        /// Samples per patch side.
        samples: usize,
    },

    /// An operation the object cannot do (`reason` says why).
    #[error("{reason}")]
    NotSupported {
        /// Why, in words.
        reason: &'static str,
    },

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

/// The result of everything in g1cc that can fail.
pub type MeshResult<T> = Result<T, MeshError>;
