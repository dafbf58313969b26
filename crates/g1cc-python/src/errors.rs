//! The exceptions: one Python class per error family of the core, a panic as `InternalError`.

use g1cc::mesh::{ErrorFamily, MeshError};
use g1cc::patches::evaluation::PointError;
use g1cc::patches::tessellation::TessellationError;
use pyo3::exceptions::PyIndexError;
use pyo3::prelude::*;

/// The Python exception classes (a module of their own: `MeshError` is also the core's type).
/// The error families need two bases each (`g1cc.Error` and the built-in class code catches
/// today: `ValueError`, `OSError`, `MemoryError`), which `create_exception!` cannot give, so they
/// are defined in Python when the module loads and raised by name.
pub(crate) mod exceptions {
    use pyo3::prelude::*;
    use pyo3::sync::PyOnceLock;
    use pyo3::types::{PyDict, PyType};

    /// One family per layer of `g1cc::mesh::ErrorFamily`; `MeshError` and its subclasses are
    /// those of g1cc 0.1, now also `Error`s. A built-in base with a layout or a `__new__` of its
    /// own (`OSError`, `MemoryError`) comes first, so that `cls.__new__(cls)` is that base's, as
    /// unpicklers that skip `__init__` (tblib's, which Dask installs) call it.
    const CLASSES: &std::ffi::CStr = c"
class Error(Exception):
    'Every error g1cc raises on purpose (its defects are InternalError).'
class MeshError(Error, ValueError):
    'A mesh that could not be read or validated, or that the chosen scheme cannot build as it is.'
class MeshReadError(MeshError):
    'The file is unreadable, empty or not valid syntax.'
class InvalidFaceError(MeshError):
    'A face is out of range, degenerate, or there is none.'
class NonFiniteVertexError(MeshError):
    'A vertex coordinate is NaN or infinite.'
class NonManifoldError(MeshError):
    'An edge with 3+ faces, or a vertex where fans meet.'
class OrientationError(MeshError):
    'Neighbouring faces are oriented inconsistently.'
class BuildError(MeshError):
    'A valid mesh the scheme cannot build as it is: the precondition (prepare it), a ring beyond the scheme, valence 2 under strict.'
class ExportError(Error, ValueError):
    'A file that was not written: its format, an option, or a number the format cannot hold. Nothing was written.'
class WriteError(OSError, ExportError):
    'The system refused to write the file (permissions, space, a missing folder).'
class UsageError(Error, ValueError):
    'A call the API does not accept: a wrong count, an unknown option value, an operation the object does not support.'
class TooLargeError(MemoryError, Error):
    'An output refused before it was allocated: it would need more memory than there is.'
for _class in (Error, MeshError, MeshReadError, InvalidFaceError, NonFiniteVertexError, NonManifoldError,
               OrientationError, BuildError, ExportError, WriteError, UsageError, TooLargeError):
    _class.__module__ = 'g1cc'
";

    /// The names `CLASSES` defines, in the order `g1cc.errors` documents them.
    pub const NAMES: [&str; 12] = [
        "Error",
        "MeshError",
        "MeshReadError",
        "InvalidFaceError",
        "NonFiniteVertexError",
        "NonManifoldError",
        "OrientationError",
        "BuildError",
        "ExportError",
        "WriteError",
        "UsageError",
        "TooLargeError",
    ];

    static DEFINED: PyOnceLock<Py<PyDict>> = PyOnceLock::new();

    /// Defines the classes and adds them to the module.
    pub fn define(module: &Bound<'_, PyModule>) -> PyResult<()> {
        let py = module.py();
        let namespace = PyDict::new(py);
        py.run(CLASSES, Some(&namespace), None)?;
        for name in NAMES {
            module.add(name, namespace.get_item(name)?)?;
        }
        let _ = DEFINED.set(py, namespace.unbind());
        Ok(())
    }

    /// An exception of the class `name` (one of [`NAMES`]) with `message`.
    pub fn new_err(name: &'static str, message: impl Into<String>) -> PyErr {
        let message = message.into();
        Python::attach(|py| {
            let class = DEFINED
                .get(py)
                .and_then(|namespace| namespace.bind(py).get_item(name).ok().flatten())
                .and_then(|class| class.cast_into::<PyType>().ok());
            match class {
                Some(class) => PyErr::from_type(class, message),
                None => InternalError::new_err(format!("exception class {name} is not defined: {message}")),
            }
        })
    }

    pyo3::create_exception!(
        g1cc,
        DegenerateNormalsWarning,
        pyo3::exceptions::PyUserWarning,
        "Some normals are zero: the patch's tangents vanish or are parallel there."
    );
    pyo3::create_exception!(
        g1cc,
        InternalError,
        pyo3::exceptions::PyException,
        "A defect of g1cc itself (a Rust panic): no input should cause one; please report it with the input."
    );
}

/// The message and place of the last Rust panic, recorded by the hook [`_core`] installs (the
/// default hook would print a backtrace to stderr; the message travels in the exception).
pub(crate) static LAST_PANIC: std::sync::Mutex<String> = std::sync::Mutex::new(String::new());

/// Runs the body of a binding, turning a Rust panic (a defect: no input should reach one) into
/// `g1cc.InternalError`, an `Exception` that asks for a report, instead of pyo3's
/// `PanicException`, a `BaseException` that `except Exception` and `except g1cc.MeshError`
/// miss. Panics in rayon's threads reach here too (rayon re-raises them in the caller).
pub(crate) fn guarded<T>(body: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(body)).unwrap_or_else(|_| {
        let place = LAST_PANIC.lock().map(|m| m.clone()).unwrap_or_default();
        Err(exceptions::InternalError::new_err(format!(
            "internal error in g1cc ({place}); this is a bug, please report it with the input that caused it"
        )))
    })
}

pub(crate) fn to_py_error(error: MeshError) -> PyErr {
    let message = error.to_string();
    let class = match error.root() {
        MeshError::NoFaces | MeshError::IndexOutOfRange { .. } | MeshError::DegenerateFace { .. } => "InvalidFaceError",
        MeshError::NonFiniteVertex { .. } => "NonFiniteVertexError",
        MeshError::NonManifoldEdge { .. } | MeshError::NonManifoldVertex { .. } => "NonManifoldError",
        MeshError::InconsistentOrientation { .. } => "OrientationError",
        MeshError::Write { .. } => "WriteError",
        MeshError::Internal(_) => return exceptions::InternalError::new_err(message),
        _ => match error.family() {
            ErrorFamily::Read => "MeshReadError",
            ErrorFamily::Mesh => "MeshError",
            ErrorFamily::Build => "BuildError",
            ErrorFamily::Export => "ExportError",
            ErrorFamily::Usage => "UsageError",
            ErrorFamily::Resources => "TooLargeError",
            ErrorFamily::Internal => return exceptions::InternalError::new_err(message),
        },
    };
    exceptions::new_err(class, message)
}

pub(crate) fn point_error(error: PointError) -> PyErr {
    match error {
        PointError::PatchOutOfRange { .. } => PyIndexError::new_err(error.to_string()),
        _ => exceptions::new_err("UsageError", error.to_string()),
    }
}

pub(crate) fn tessellation_error(error: TessellationError) -> PyErr {
    match error {
        TessellationError::Points(e) => point_error(e),
        TessellationError::Memory(error) => to_py_error(*error),
        other => exceptions::new_err("UsageError", other.to_string()),
    }
}
