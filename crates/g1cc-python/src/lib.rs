//! `g1cc._core`: the PyO3 face of the Rust core. Arrays cross the boundary as numpy arrays
//! (positions (V, 3) float64, faces as offsets + indices), never as per-vertex Python objects.
//! The Python package `g1cc` wraps these in its documented API.

use std::path::PathBuf;

mod iga;

use g1cc::mesh::io::write_polygons;
use g1cc::mesh::rings::{ev_patch_stencil, one_ring};
use g1cc::mesh::statistics::statistics;
use g1cc::mesh::{precondition, Corner, Crease, ErrorFamily, Features, Mesh, MeshError, PolygonMesh};
use g1cc::patches::evaluation::{
    check_points, evaluate_checked_points, evaluate_grids, CurvatureOutputs, CurvatureWriter, DerivativeWriter, NormalWriter, OutputFloat, PartWriter, PointError,
    PointWriter, ShadingWriter,
};
use g1cc::patches::tessellation::{tessellation_connectivity, tessellation_size, TessellationError};
use g1cc::patches::{BezierPatches, BuildOptions, NetScratch, Scheme, Surface};
use g1cc::schemes::acc5::{acc3_patch1, acc5_patch1};
use g1cc::schemes::ev_neighbourhood::EvNeighbourhood;
use g1cc::schemes::g1::{g1_stencil_masks, Strategy};
use g1cc::subdivision::{
    limit_frames, prepare, refine_levels, vertex_rules, BoundaryInterpolation, VertexRule, DEFAULT_CREASE_STEPS, MAX_CREASE_STEPS,
};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyIndexError;
use pyo3::prelude::*;

/// The Python exception classes (a module of their own: `MeshError` is also the core's type).
/// The error families need two bases each (`g1cc.Error` and the built-in class code catches
/// today: `ValueError`, `OSError`, `MemoryError`), which `create_exception!` cannot give, so they
/// are defined in Python when the module loads and raised by name.
mod exceptions {
    use pyo3::prelude::*;
    use pyo3::sync::PyOnceLock;
    use pyo3::types::{PyDict, PyType};

    /// One family per layer of `g1cc::mesh::ErrorFamily`; `MeshError` and its subclasses are
    /// those of g1cc 0.1, now also `Error`s.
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
class WriteError(ExportError, OSError):
    'The system refused to write the file (permissions, space, a missing folder).'
class UsageError(Error, ValueError):
    'A call the API does not accept: a wrong count, an unknown option value, an operation the object does not support.'
class TooLargeError(Error, MemoryError):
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
static LAST_PANIC: std::sync::Mutex<String> = std::sync::Mutex::new(String::new());

/// Runs the body of a binding, turning a Rust panic (a defect: no input should reach one) into
/// `g1cc.InternalError`, an `Exception` that asks for a report, instead of pyo3's
/// `PanicException`, a `BaseException` that `except Exception` and `except g1cc.MeshError`
/// miss. Panics in rayon's threads reach here too (rayon re-raises them in the caller).
fn guarded<T>(body: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(body)).unwrap_or_else(|_| {
        let place = LAST_PANIC.lock().map(|m| m.clone()).unwrap_or_default();
        Err(exceptions::InternalError::new_err(format!(
            "internal error in g1cc ({place}); this is a bug, please report it with the input that caused it"
        )))
    })
}

fn to_py_error(error: MeshError) -> PyErr {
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

/// The boundary rule named, or, for `None`, the one the mesh asks for (its
/// `interpolateboundary` tag), else edge-only.
fn boundary_rule(name: Option<&str>, mesh: &Mesh) -> PyResult<BoundaryInterpolation> {
    name.map_or(Ok(mesh.sharpness().boundary.unwrap_or_default()), boundary_named)
}

fn boundary_named(name: &str) -> PyResult<BoundaryInterpolation> {
    BoundaryInterpolation::from_name(name).map_err(|message| exceptions::new_err("UsageError", message))
}

fn points_to_numpy<'py>(py: Python<'py>, points: &[[f64; 3]]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = points.iter().flatten().copied().collect();
    Array2::from_shape_vec((points.len(), 3), flat).unwrap().into_pyarray(py)
}

fn json_to_python<'py>(py: Python<'py>, value: &impl serde::Serialize) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| exceptions::new_err("UsageError", e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// A validated polygon mesh with its half-edge topology.
#[pyclass(name = "Mesh", module = "g1cc._core", frozen)]
struct PyMesh {
    mesh: Mesh,
}

#[pymethods]
impl PyMesh {
    /// vertices: (V, 3) float64; face_offsets: (F+1,) with face f at
    /// face_indices[face_offsets[f]:face_offsets[f+1]]; reorient flips faces into agreement.
    /// creases: (E, 2) vertex pairs with crease_sharpness (E,); corners: (C,) vertices with
    /// corner_sharpness (C,); holes: (H,) faces; boundary: the mesh's own boundary rule;
    /// split_pinches gives a vertex one copy per fan of its faces (else a NonManifoldError).
    #[new]
    #[pyo3(signature = (vertices, face_offsets, face_indices, reorient=false, creases=None, crease_sharpness=None, corners=None, corner_sharpness=None, holes=None, boundary=None, split_pinches=true))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        vertices: PyReadonlyArray2<f64>,
        face_offsets: PyReadonlyArray1<i64>,
        face_indices: PyReadonlyArray1<i64>,
        reorient: bool,
        creases: Option<PyReadonlyArray2<i64>>,
        crease_sharpness: Option<PyReadonlyArray1<f64>>,
        corners: Option<PyReadonlyArray1<i64>>,
        corner_sharpness: Option<PyReadonlyArray1<f64>>,
        holes: Option<PyReadonlyArray1<i64>>,
        boundary: Option<&str>,
        split_pinches: bool,
    ) -> PyResult<Self> {
        guarded(|| {
            let vertices = vertices.as_array();
            if vertices.ncols() != 3 {
                return Err(exceptions::new_err("UsageError", format!("vertices must have shape (V, 3), not {:?}", vertices.shape())));
            }
            let positions: Vec<[f64; 3]> = vertices.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect();
            let to_u32 = |values: PyReadonlyArray1<i64>, what: &str| -> PyResult<Vec<u32>> {
                values
                    .as_array()
                    .iter()
                    .map(|&i| {
                        u32::try_from(i).map_err(|_| exceptions::new_err("InvalidFaceError", format!("{what} value {i} is negative or too large")))
                    })
                    .collect()
            };
            let offsets = to_u32(face_offsets, "face offset")?;
            let indices = to_u32(face_indices, "face index")?;
            let mut polygons = PolygonMesh::new(positions, offsets, indices).map_err(to_py_error)?;
            polygons.features = features_from_arrays(creases, crease_sharpness, corners, corner_sharpness, holes, boundary)?;
            let (mesh, _) = Mesh::new_repaired(polygons, reorient, split_pinches).map_err(to_py_error)?;
            Ok(Self { mesh })
        })
    }

    #[getter]
    fn vertices<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        points_to_numpy(py, self.mesh.positions())
    }

    #[getter]
    fn face_offsets<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        self.mesh.polygons().face_offsets.iter().map(|&o| o as i64).collect::<Vec<_>>().into_pyarray(py)
    }

    #[getter]
    fn face_indices<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        self.mesh.polygons().face_vertices.iter().map(|&o| o as i64).collect::<Vec<_>>().into_pyarray(py)
    }

    /// (K,) int64: the vertex each vertex after the input's copies, where pinch vertices were
    /// split (vertex V + k copies pinch_copies[k]).
    #[getter]
    fn pinch_copies<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        self.mesh.polygons().pinch_copies.iter().map(|&v| v as i64).collect::<Vec<_>>().into_pyarray(py)
    }

    #[getter]
    fn vertex_count(&self) -> usize {
        self.mesh.vertex_count()
    }

    #[getter]
    fn face_count(&self) -> usize {
        self.mesh.face_count()
    }

    /// ((E, 2) int64 vertex pairs, (E,) float64 sharpness) of the creased edges.
    #[getter]
    fn creases<'py>(&self, py: Python<'py>) -> (Bound<'py, PyArray2<i64>>, Bound<'py, PyArray1<f64>>) {
        let creases = &self.mesh.features().creases;
        let pairs = Array2::from_shape_fn((creases.len(), 2), |(i, j)| i64::from(creases[i].vertices[j])).into_pyarray(py);
        (pairs, creases.iter().map(|c| c.sharpness as f64).collect::<Vec<_>>().into_pyarray(py))
    }

    /// ((C,) int64 vertices, (C,) float64 sharpness) of the sharp vertices.
    #[getter]
    fn corners<'py>(&self, py: Python<'py>) -> (Bound<'py, PyArray1<i64>>, Bound<'py, PyArray1<f64>>) {
        let corners = &self.mesh.features().corners;
        (
            corners.iter().map(|c| c.vertex as i64).collect::<Vec<_>>().into_pyarray(py),
            corners.iter().map(|c| c.sharpness as f64).collect::<Vec<_>>().into_pyarray(py),
        )
    }

    /// (H,) int64 faces that are holes.
    #[getter]
    fn holes<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        self.mesh.features().holes.iter().map(|&f| f as i64).collect::<Vec<_>>().into_pyarray(py)
    }

    /// The boundary rule the mesh asks for ('edge-only', 'edge-and-corner'), or None.
    #[getter]
    fn interpolate_boundary(&self) -> Option<&'static str> {
        self.mesh.sharpness().boundary.map(BoundaryInterpolation::name)
    }

    /// The same mesh without creases, corners or holes.
    fn without_features(&self) -> Self {
        Self { mesh: self.mesh.without_features() }
    }

    /// OpenSubdiv tags as a list of dicts (name, ints, floats, strings).
    #[getter]
    fn tags<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        guarded(|| {
            json_to_python(py, &self.mesh.tags())
        })
    }

    /// Table 2 statistics, with the key names of shared/meshes/manifest.json.
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        guarded(|| {
            json_to_python(py, &statistics(&self.mesh))
        })
    }

    fn precondition<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        guarded(|| {
            json_to_python(py, &precondition::check(&self.mesh))
        })
    }

    #[pyo3(signature = (levels=1, boundary=None))]
    fn subdivide(&self, py: Python<'_>, levels: usize, boundary: Option<&str>) -> PyResult<Self> {
        guarded(|| {
            let rule = boundary_rule(boundary, &self.mesh)?;
            let mesh = &self.mesh;
            let refined = py.detach(|| refine_levels(mesh, levels, rule, |_| {})).map_err(to_py_error)?;
            Ok(Self { mesh: refined })
        })
    }

    /// (prepared mesh, {"steps": int, "reasons": [[str]]})
    #[pyo3(signature = (boundary=None, crease_steps=DEFAULT_CREASE_STEPS))]
    fn prepare<'py>(&self, py: Python<'py>, boundary: Option<&str>, crease_steps: usize) -> PyResult<(Self, Bound<'py, PyAny>)> {
        guarded(|| {
            let rule = boundary_rule(boundary, &self.mesh)?;
            let mesh = &self.mesh;
            let (prepared, report) = py.detach(|| prepare(mesh, rule, crease_steps)).map_err(to_py_error)?;
            Ok((Self { mesh: prepared }, json_to_python(py, &report)?))
        })
    }

    /// (positions, tangents_u, tangents_v, normals), each (V, 3).
    #[pyo3(signature = (boundary=None))]
    #[allow(clippy::type_complexity)]
    fn limit_frames<'py>(
        &self,
        py: Python<'py>,
        boundary: Option<&str>,
    ) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>)> {
        guarded(|| {
            let rule = boundary_rule(boundary, &self.mesh)?;
            let mesh = &self.mesh;
            let frames = py.detach(|| limit_frames(mesh, rule)).map_err(to_py_error)?;
            Ok((
                points_to_numpy(py, &frames.positions),
                points_to_numpy(py, &frames.tangents_u),
                points_to_numpy(py, &frames.tangents_v),
                points_to_numpy(py, &frames.normals),
            ))
        })
    }

    /// (used, on the boundary, number of faces, extraordinary) per vertex.
    #[allow(clippy::type_complexity)]
    fn vertex_classes<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray1<bool>>, Bound<'py, PyArray1<bool>>, Bound<'py, PyArray1<i64>>, Bound<'py, PyArray1<bool>>) {
        let t = self.mesh.topology();
        let n = self.mesh.vertex_count() as u32;
        let used: Vec<bool> = (0..n).map(|v| t.is_used(v)).collect();
        let boundary: Vec<bool> = (0..n).map(|v| t.is_boundary_vertex(v)).collect();
        let faces: Vec<i64> = (0..n).map(|v| if t.is_used(v) { t.face_valence(v) as i64 } else { 0 }).collect();
        (used.into_pyarray(py), boundary.into_pyarray(py), faces.into_pyarray(py), self.mesh.extraordinary_flags().to_vec().into_pyarray(py))
    }

    /// Per vertex, OpenSubdiv's rule: 0 smooth (or unused), 1 dart, 2 crease, 3 corner.
    #[pyo3(signature = (boundary=None))]
    fn vertex_rules<'py>(&self, py: Python<'py>, boundary: Option<&str>) -> PyResult<Bound<'py, PyArray1<u8>>> {
        guarded(|| {
            let rules = vertex_rules(&self.mesh, boundary_rule(boundary, &self.mesh)?);
            Ok(rules
                .into_iter()
                .map(|r| match r {
                    VertexRule::Smooth => 0u8,
                    VertexRule::Dart => 1,
                    VertexRule::Crease => 2,
                    VertexRule::Corner => 3,
                })
                .collect::<Vec<_>>()
                .into_pyarray(py))
        })
    }

    /// {"center", "edge_neighbors", "face_neighbors", "faces", "is_boundary"}
    fn one_ring<'py>(&self, py: Python<'py>, vertex: i64) -> PyResult<Bound<'py, PyAny>> {
        guarded(|| {
            let v = self.vertex_id(vertex)?;
            let ring = one_ring(self.mesh.topology(), v).map_err(to_py_error)?;
            let dict = pyo3::types::PyDict::new(py);
            dict.set_item("center", ring.center)?;
            dict.set_item("edge_neighbors", ring.edge_neighbors.clone().into_pyarray(py))?;
            dict.set_item("face_neighbors", ring.face_neighbors.clone().into_pyarray(py))?;
            dict.set_item("faces", ring.faces.clone().into_pyarray(py))?;
            dict.set_item("is_boundary", ring.is_boundary)?;
            Ok(dict.into_any())
        })
    }

    /// The 2N+8 stencil of `face` with its extraordinary vertex at corner `corner`.
    fn ev_patch_stencil<'py>(&self, py: Python<'py>, face: i64, corner: i64) -> PyResult<Bound<'py, PyArray1<u32>>> {
        guarded(|| {
            let topology = self.mesh.topology();
            let f = usize::try_from(face).ok().filter(|&f| f < self.mesh.face_count()).ok_or_else(|| {
                PyIndexError::new_err(format!("face {face} is out of range (the mesh has {} faces)", self.mesh.face_count()))
            })? as u32;
            let corners = topology.face_halfedges(f);
            let h = u32::try_from(corner).ok().map(|c| corners.start + c).filter(|h| corners.contains(h)).ok_or_else(|| {
                PyIndexError::new_err(format!("corner {corner} is out of range for face {face} of {} sides", corners.len()))
            })?;
            Ok(ev_patch_stencil(topology, h).map_err(to_py_error)?.into_pyarray(py))
        })
    }

    /// Writes the mesh; format from the extension (.obj, .off, .ply).
    fn write(&self, path: PathBuf) -> PyResult<()> {
        guarded(|| {
            write_polygons(self.mesh.polygons(), &path).map_err(to_py_error)
        })
    }

    fn __repr__(&self) -> String {
        format!("Mesh(vertices={}, faces={})", self.mesh.vertex_count(), self.mesh.face_count())
    }
}

impl PyMesh {
    fn vertex_id(&self, vertex: i64) -> PyResult<u32> {
        usize::try_from(vertex).ok().filter(|&v| v < self.mesh.vertex_count()).map(|v| v as u32).ok_or_else(|| {
            PyIndexError::new_err(format!("vertex {vertex} is out of range (the mesh has {} vertices)", self.mesh.vertex_count()))
        })
    }
}

fn scheme_from_name(name: &str, strategy: &str, theta: Option<f64>) -> PyResult<Scheme> {
    Scheme::from_names(name, strategy, theta).map_err(|message| exceptions::new_err("UsageError", message))
}

/// The largest valence `patch_masks` computes (its arrays grow as 36 × (2N + 8); a mesh's EVs
/// are not limited by it).
const MAX_MASK_VALENCE: usize = 4096;

/// Patch-1 masks around a vertex of valence `n` over the 2N+8 stencil, as a (d+1, d+1, 2N+8)
/// array, and the stencil labels: strategy "acc3", "acc5", or a G1 strategy.
#[pyfunction]
#[pyo3(signature = (valence, strategy="cs-s", theta=None))]
fn patch_masks<'py>(
    py: Python<'py>,
    valence: usize,
    strategy: &str,
    theta: Option<f64>,
) -> PyResult<(Bound<'py, numpy::PyArray3<f64>>, Vec<String>)> {
    guarded(|| {
        if !(3..=MAX_MASK_VALENCE).contains(&valence) {
            return Err(exceptions::new_err("UsageError", format!("valence must be between 3 and {MAX_MASK_VALENCE}, not {valence}")));
        }
        let space = EvNeighbourhood::new(valence);
        let [acc3, acc5] = g1cc::schemes::BASELINE_NAMES;
        let net = match strategy {
            name if name == acc3 => space.net_to_patch_stencil(&acc3_patch1(space)),
            name if name == acc5 => space.net_to_patch_stencil(&acc5_patch1(space)),
            name => Some(g1_stencil_masks(valence, Strategy::from_name(name, theta).map_err(|message| exceptions::new_err("UsageError", message))?).to_vec()),
        }
        .ok_or_else(|| exceptions::InternalError::new_err("patch-1 masks reach beyond the 2N+8 stencil"))?;
        let (size, width) = (net.len(), net.first().and_then(|row| row.first()).map_or(0, Vec::len));
        let array = numpy::ndarray::Array3::from_shape_fn((size, size, width), |(i, j, k)| net[i][j][k]).into_pyarray(py);
        Ok((array, space.stencil_labels()))
    })
}

/// A built surface of Bézier patches (patch k on face k of `mesh`).
#[pyclass(name = "Surface", module = "g1cc._core")]
struct PySurface {
    surface: Surface,
}

/// A fresh (n, 3) float64 array, for the caller to fill entirely before it is returned.
fn empty_points<'py>(py: Python<'py>, n: usize) -> Bound<'py, PyArray2<f64>> {
    // SAFETY: every caller writes all n × 3 entries before handing the array to Python (or
    // drops it on error).
    unsafe { PyArray2::<f64>::new(py, [n, 3], false) }
}

/// The entries of a fresh C-contiguous (n, 3) array as points (no other reference to it exists
/// yet, so the mutable view is unique).
fn points_mut<'a, T: numpy::Element>(array: &'a Bound<'_, PyArray2<T>>) -> &'a mut [[T; 3]] {
    // SAFETY: arrays from `empty_points`/`empty_array` are C-contiguous, owned here only, and
    // laid out as n rows of 3 entries.
    unsafe {
        let flat = array.as_slice_mut().expect("a fresh array is contiguous");
        std::slice::from_raw_parts_mut(flat.as_mut_ptr().cast::<[T; 3]>(), flat.len() / 3)
    }
}

fn scalars_mut<'a, T: numpy::Element>(array: &'a Bound<'_, PyArray1<T>>) -> &'a mut [T] {
    // SAFETY: as `points_mut`.
    unsafe { array.as_slice_mut().expect("a fresh array is contiguous") }
}

fn point_error(error: PointError) -> PyErr {
    match error {
        PointError::PatchOutOfRange { .. } => PyIndexError::new_err(error.to_string()),
        _ => exceptions::new_err("UsageError", error.to_string()),
    }
}

fn tessellation_error(error: TessellationError) -> PyErr {
    match error {
        TessellationError::Points(e) => point_error(e),
        TessellationError::Memory(error) => to_py_error(*error),
        other => exceptions::new_err("UsageError", other.to_string()),
    }
}

/// What one evaluation call computes, for any writer: points or grids.
/// Points evaluated per part of a call: the GIL is released while a part runs, and Ctrl-C is
/// looked at between parts (a part takes tens of milliseconds), so a long call answers it
/// promptly with `KeyboardInterrupt`.
const POINTS_PER_PART: usize = 1 << 20;

trait Evaluation: Sync {
    /// Points the outputs hold.
    fn len(&self) -> usize;
    /// Evaluates every point into `writer`, part after part.
    fn run<W: PointWriter>(&self, py: Python<'_>, writer: &W) -> PyResult<()>;
}

/// Runs `part(range, writer of that range)` over `0..count` in parts of `per_part`, each with
/// the GIL released, checking for signals between them.
fn in_parts<W: PointWriter>(
    py: Python<'_>,
    count: usize,
    per_part: usize,
    points_per_item: usize,
    writer: &W,
    part: impl Fn(std::ops::Range<usize>, &PartWriter<'_, W>) -> Result<(), PointError> + Sync,
) -> PyResult<()> {
    let mut start = 0;
    loop {
        let range = start..count.min(start + per_part.max(1));
        let Some(piece) = PartWriter::new(writer, range.start * points_per_item, range.len() * points_per_item) else {
            return Err(point_error(PointError::OutputSize { name: "outputs", got: writer.len(), expected: count * points_per_item }));
        };
        py.detach(|| part(range.clone(), &piece)).map_err(point_error)?;
        py.check_signals()?;
        start = range.end;
        if start >= count {
            return Ok(());
        }
    }
}

/// Scattered points (patch, u, v), read from numpy's arrays in place.
struct Points<'a> {
    patches: &'a BezierPatches,
    ids: &'a [i64],
    u: &'a [f64],
    v: &'a [f64],
}

impl Evaluation for Points<'_> {
    fn len(&self) -> usize {
        self.ids.len()
    }
    fn run<W: PointWriter>(&self, py: Python<'_>, writer: &W) -> PyResult<()> {
        // The whole query is checked first, so that a bad point anywhere writes nothing.
        let (ids, u, v) = (self.ids, self.u, self.v);
        let checked = py.detach(|| check_points(self.patches.patch_count(), ids, u, v)).map_err(point_error)?;
        in_parts(py, ids.len(), POINTS_PER_PART, 1, writer, |r, piece| match checked.part(r) {
            Some(part) => evaluate_checked_points(self.patches, part, piece),
            None => Err(PointError::LengthMismatch { ids: ids.len(), u: u.len(), v: v.len() }),
        })
    }
}

/// A k×k grid on each patch of a selection (all patches when `None`).
struct Grids<'a> {
    patches: &'a BezierPatches,
    selection: Option<&'a [u32]>,
    samples: usize,
}

impl Evaluation for Grids<'_> {
    fn len(&self) -> usize {
        self.selection.map_or(self.patches.patch_count(), <[u32]>::len) * self.samples * self.samples
    }
    fn run<W: PointWriter>(&self, py: Python<'_>, writer: &W) -> PyResult<()> {
        let per_patch = self.samples * self.samples;
        let count = self.selection.map_or(self.patches.patch_count(), <[u32]>::len);
        in_parts(py, count, POINTS_PER_PART / per_patch.max(1), per_patch, writer, |r, piece| match self.selection {
            Some(selection) => evaluate_grids(self.patches, Some(&selection[r]), self.samples, piece),
            None => {
                let ids: Vec<u32> = (r.start as u32..r.end as u32).collect();
                evaluate_grids(self.patches, Some(&ids), self.samples, piece)
            }
        })
    }
}

fn contiguous<'a, T: numpy::Element>(array: &'a PyReadonlyArray1<'_, T>, name: &str) -> PyResult<&'a [T]> {
    array.as_slice().map_err(|_| exceptions::new_err("UsageError", format!("{name} must be a contiguous 1-D array")))
}

/// [P], [P, Pu, Pv] or [P, Pu, Pv, Puu, Puv, Pvv] by `order`, each a fresh (n, 3) array filled
/// with the GIL released.
/// With `out`, the given (n, 3) float64 C-contiguous arrays are written instead (and
/// returned): they are borrowed for writing, so an array given twice, or sharing memory with
/// the inputs, is refused by numpy's borrow checking.
fn derivative_arrays<'py>(
    py: Python<'py>,
    order: usize,
    evaluation: &impl Evaluation,
    out: Option<Vec<Bound<'py, PyArray2<f64>>>>,
) -> PyResult<Vec<Bound<'py, PyArray2<f64>>>> {
    if order > 2 {
        return Err(exceptions::new_err("UsageError", format!("derivatives must be 0, 1 or 2, not {order}")));
    }
    let n = evaluation.len();
    let wanted = [1, 3, 6][order];
    let arrays: Vec<_> = match out {
        None => (0..wanted).map(|_| empty_points(py, n)).collect(),
        Some(given) if given.len() == wanted => given,
        Some(given) => return Err(exceptions::new_err("UsageError", format!("out must hold {wanted} arrays for derivatives={order}, not {}", given.len()))),
    };
    let mut borrows = Vec::with_capacity(arrays.len());
    for array in &arrays {
        if array.shape() != [n, 3] {
            return Err(exceptions::new_err("UsageError", format!("out arrays must have shape ({n}, 3), not {:?}", array.shape())));
        }
        borrows.push(array.try_readwrite().map_err(|e| exceptions::new_err("UsageError", format!("out: {e}")))?);
    }
    let mut outputs: Vec<&mut [[f64; 3]]> = Vec::with_capacity(borrows.len());
    for borrow in borrows.iter_mut() {
        let flat = borrow.as_slice_mut().map_err(|_| exceptions::new_err("UsageError", "out arrays must be C-contiguous"))?;
        // SAFETY: n rows of 3 contiguous float64 each, borrowed for writing above.
        outputs.push(unsafe { std::slice::from_raw_parts_mut(flat.as_mut_ptr().cast::<[f64; 3]>(), n) });
    }
    match order {
        0 => evaluation.run(py, &DerivativeWriter::<0>::new(outputs, n).map_err(point_error)?)?,
        1 => evaluation.run(py, &DerivativeWriter::<1>::new(outputs, n).map_err(point_error)?)?,
        _ => evaluation.run(py, &DerivativeWriter::<2>::new(outputs, n).map_err(point_error)?)?,
    }
    Ok(arrays)
}

fn normal_array<'py>(py: Python<'py>, evaluation: &impl Evaluation) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let n = evaluation.len();
    let array = empty_points(py, n);
    let normals = points_mut(&array);
    let writer = NormalWriter::new(normals, n).map_err(point_error)?;
    evaluation.run(py, &writer)?;
    warn_of_vanished_normals(py, writer.vanished(), n)?;
    Ok(array)
}

/// One `g1cc.DegenerateNormalsWarning` when some of the `total` normals are zero: never a
/// silent zero normal.
fn warn_of_vanished_normals(py: Python<'_>, vanished: usize, total: usize) -> PyResult<()> {
    if vanished == 0 {
        return Ok(());
    }
    let message = format!(
        "{vanished} of {total} normals are zero: the tangents Pu, Pv vanish or are parallel there (coincident vertices, \
         or a corner of the mesh's boundary, where the boundary patches meet with parallel tangents)"
    );
    let category = py.get_type::<exceptions::DegenerateNormalsWarning>();
    PyErr::warn(py, &category, &std::ffi::CString::new(message).unwrap_or_default(), 1)
}

type CurvatureArrays<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
);

fn curvature_arrays<'py>(py: Python<'py>, evaluation: &impl Evaluation) -> PyResult<CurvatureArrays<'py>> {
    let n = evaluation.len();
    // SAFETY: every entry is written below before the arrays reach Python.
    let scalar = || unsafe { PyArray1::<f64>::new(py, [n], false) };
    let (gauss, mean, k1, k2) = (scalar(), scalar(), scalar(), scalar());
    let (direction1, direction2) = (empty_points(py, n), empty_points(py, n));
    let outputs = CurvatureOutputs {
        gauss: scalars_mut(&gauss),
        mean: scalars_mut(&mean),
        k1: scalars_mut(&k1),
        k2: scalars_mut(&k2),
        direction1: points_mut(&direction1),
        direction2: points_mut(&direction2),
    };
    evaluation.run(py, &CurvatureWriter::new(outputs, n).map_err(point_error)?)?;
    Ok((gauss, mean, k1, k2, direction1, direction2))
}

/// The most points one evaluation call writes (each at least 24 bytes): beyond it the call is
/// refused before anything is allocated.
const MAX_POINTS_PER_CALL: usize = 1 << 32;

impl PySurface {
    fn points<'a>(
        &'a self,
        ids: &'a PyReadonlyArray1<'_, i64>,
        u: &'a PyReadonlyArray1<'_, f64>,
        v: &'a PyReadonlyArray1<'_, f64>,
    ) -> PyResult<Points<'a>> {
        Ok(Points {
            patches: self.surface.patches(),
            ids: contiguous(ids, "patch_ids")?,
            u: contiguous(u, "u")?,
            v: contiguous(v, "v")?,
        })
    }

    fn tessellate_as<'py, F: OutputFloat + numpy::Element>(&self, py: Python<'py>, samples: usize, curvatures: bool) -> PyResult<Bound<'py, PyAny>> {
        let patches = self.surface.patches();
        let (n, triangle_count) = tessellation_size(patches.patch_count(), samples).map_err(tessellation_error)?;
        // SAFETY: every entry of every array is written below before they reach Python.
        let (positions, normals, uv, patch_ids, triangles) = unsafe {
            (
                PyArray2::<F>::new(py, [n, 3], false),
                PyArray2::<F>::new(py, [n, 3], false),
                PyArray2::<F>::new(py, [n, 2], false),
                PyArray1::<i64>::new(py, [n], false),
                PyArray2::<i64>::new(py, [triangle_count, 3], false),
            )
        };
        let curvature = curvatures.then(|| unsafe { (PyArray1::<F>::new(py, [n], false), PyArray1::<F>::new(py, [n], false)) });
        {
            let (p, nn) = (points_mut(&positions), points_mut(&normals));
            // SAFETY: as `points_mut`, with rows of 2.
            let uv_rows = unsafe {
                let flat = uv.as_slice_mut().expect("a fresh array is contiguous");
                std::slice::from_raw_parts_mut(flat.as_mut_ptr().cast::<[F; 2]>(), n)
            };
            let (ids, tris) = (scalars_mut(&patch_ids), points_mut(&triangles));
            let curvature_slices = curvature.as_ref().map(|(g, m)| (scalars_mut(g), scalars_mut(m)));
            let grids = Grids { patches, selection: None, samples };
            let vanished = match curvature_slices {
                Some((gauss, mean)) => {
                    let writer = ShadingWriter::with_curvature(p, nn, gauss, mean, n).map_err(point_error)?;
                    grids.run(py, &writer)?;
                    writer.vanished()
                }
                None => {
                    let writer = ShadingWriter::new(p, nn, n).map_err(point_error)?;
                    grids.run(py, &writer)?;
                    writer.vanished()
                }
            };
            warn_of_vanished_normals(py, vanished, n)?;
            py.detach(|| tessellation_connectivity(samples, ids, uv_rows, tris));
        }
        let (gauss, mean) = match curvature {
            Some((g, m)) => (g.into_any(), m.into_any()),
            None => (py.None().into_bound(py), py.None().into_bound(py)),
        };
        Ok((positions, normals, gauss, mean, patch_ids, uv, triangles).into_pyobject(py)?.into_any())
    }
}

#[pymethods]
impl PySurface {
    #[getter]
    fn mesh(&self) -> PyMesh {
        PyMesh { mesh: self.surface.mesh().clone() }
    }

    #[getter]
    fn cage(&self) -> PyMesh {
        PyMesh { mesh: self.surface.cage().clone() }
    }

    /// Interior vertices of valence 2 of `mesh` whose faces have ACC3 patches (G1 surfaces).
    #[getter]
    fn valence_two_fallback<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        self.surface.valence_two_fallback().into_iter().map(i64::from).collect::<Vec<_>>().into_pyarray(py)
    }

    #[getter]
    fn prepared(&self) -> PyMesh {
        PyMesh { mesh: self.surface.prepared().clone() }
    }

    /// (V,) int64: the vertex of `prepared` each vertex of `mesh` copies (the identity when
    /// the surface is not cut along creases).
    #[getter]
    fn vertex_origin<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        match self.surface.vertex_origin() {
            Some(origin) => origin.iter().map(|&v| v as i64).collect::<Vec<_>>().into_pyarray(py),
            None => (0..self.surface.mesh().vertex_count() as i64).collect::<Vec<_>>().into_pyarray(py),
        }
    }

    #[getter]
    fn patch_count(&self) -> usize {
        self.surface.patches().patch_count()
    }

    #[getter]
    fn degrees<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        self.surface.patches().degrees().iter().map(|&d| d as i64).collect::<Vec<_>>().into_pyarray(py)
    }

    #[getter]
    fn face_of_patch<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        self.surface.face_of_patch().into_iter().map(i64::from).collect::<Vec<_>>().into_pyarray(py)
    }

    #[getter]
    fn scheme(&self) -> &'static str {
        self.surface.scheme().name()
    }

    /// The corner rule the surface was built with ("edge-only" or "edge-and-corner").
    #[getter]
    fn boundary(&self) -> &'static str {
        self.surface.boundary().name()
    }

    #[getter]
    fn preparation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        guarded(|| {
            json_to_python(py, self.surface.preparation())
        })
    }

    /// All control points (N, 3), nets one after the other, and the (P+1,) offsets.
    fn control_points<'py>(&self, py: Python<'py>) -> (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<i64>>) {
        let patches = self.surface.patches();
        (
            points_to_numpy(py, patches.points()),
            patches.offsets().iter().map(|&o| o as i64).collect::<Vec<_>>().into_pyarray(py),
        )
    }

    /// (neighbor (P, 4) with -1 on the boundary, neighbor_side (P, 4), reversed (P, 4))
    #[allow(clippy::type_complexity)]
    fn adjacency<'py>(&self, py: Python<'py>) -> (Bound<'py, PyArray2<i64>>, Bound<'py, PyArray2<i64>>, Bound<'py, PyArray2<bool>>) {
        let a = self.surface.adjacency();
        let count = a.neighbor.len();
        let neighbor: Vec<i64> = a.neighbor.iter().flatten().map(|&n| if n == g1cc::mesh::NONE { -1 } else { n as i64 }).collect();
        let side: Vec<i64> = a.neighbor_side.iter().flatten().map(|&s| s as i64).collect();
        let reversed: Vec<bool> = a.reversed.iter().flatten().copied().collect();
        (
            Array2::from_shape_vec((count, 4), neighbor).unwrap().into_pyarray(py),
            Array2::from_shape_vec((count, 4), side).unwrap().into_pyarray(py),
            Array2::from_shape_vec((count, 4), reversed).unwrap().into_pyarray(py),
        )
    }

    /// The patch sides on a crease: (patch, side, neighbor, neighbor_side, reversed), each
    /// (C,), one entry per side (so each crease edge twice), from the adjacency of the prepared
    /// mesh where the cut mesh has a boundary.
    #[allow(clippy::type_complexity)]
    fn crease_sides<'py>(&self, py: Python<'py>) -> Vec<Bound<'py, PyArray1<i64>>> {
        let mut columns: [Vec<i64>; 5] = Default::default();
        for (p, s, q, side, reversed) in self.surface.crease_sides() {
            for (column, value) in columns.iter_mut().zip([p as i64, s as i64, q as i64, side as i64, reversed as i64]) {
                column.push(value);
            }
        }
        columns.into_iter().map(|c| c.into_pyarray(py)).collect()
    }

    /// [P, Pu, Pv, Puu, Puv, Pvv] truncated to the requested order, each (n, 3).
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        patch_ids: PyReadonlyArray1<'py, i64>,
        u: PyReadonlyArray1<'py, f64>,
        v: PyReadonlyArray1<'py, f64>,
        order: usize,
        out: Option<Vec<Bound<'py, PyArray2<f64>>>>,
    ) -> PyResult<Vec<Bound<'py, PyArray2<f64>>>> {
        guarded(|| {
            derivative_arrays(py, order, &self.points(&patch_ids, &u, &v)?, out)
        })
    }

    fn normals<'py>(
        &self,
        py: Python<'py>,
        patch_ids: PyReadonlyArray1<'py, i64>,
        u: PyReadonlyArray1<'py, f64>,
        v: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        guarded(|| {
            normal_array(py, &self.points(&patch_ids, &u, &v)?)
        })
    }

    /// (gauss, mean, k1, k2, direction1, direction2)
    fn curvatures<'py>(
        &self,
        py: Python<'py>,
        patch_ids: PyReadonlyArray1<'py, i64>,
        u: PyReadonlyArray1<'py, f64>,
        v: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<CurvatureArrays<'py>> {
        guarded(|| {
            curvature_arrays(py, &self.points(&patch_ids, &u, &v)?)
        })
    }

    /// Grid evaluation: `quantity` "derivatives" (a list as `evaluate`), "normals" or
    /// "curvatures", on `samples`×`samples` points of each patch of `patches` (all if None),
    /// rows in the order (patch, a, b).
    #[pyo3(signature = (samples, patches, quantity, order, out=None))]
    fn evaluate_grid<'py>(
        &self,
        py: Python<'py>,
        samples: usize,
        patches: Option<PyReadonlyArray1<'py, i64>>,
        quantity: &str,
        order: usize,
        out: Option<Vec<Bound<'py, PyArray2<f64>>>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        guarded(|| {
            let count = self.surface.patches().patch_count();
            let selection: Option<Vec<u32>> = match &patches {
                None => None,
                Some(ids) => Some(
                    ids.as_array()
                        .iter()
                        .enumerate()
                        .map(|(index, &p)| {
                            u32::try_from(p).ok().filter(|&p| (p as usize) < count).ok_or_else(|| {
                                point_error(PointError::PatchOutOfRange { index, patch: p as i128, patch_count: count })
                            })
                        })
                        .collect::<PyResult<_>>()?,
                ),
            };
            let selected = selection.as_ref().map_or(count, Vec::len);
            if samples == 0 || selected.checked_mul(samples * samples).is_none_or(|n| n > MAX_POINTS_PER_CALL) {
                return Err(exceptions::new_err("UsageError", format!(
                    "a grid of {samples}x{samples} samples on {selected} patches is {}; at least 1 and at most {MAX_POINTS_PER_CALL} points a call",
                    if samples == 0 { "empty".to_string() } else { format!("{} points", selected as u128 * (samples * samples) as u128) }
                )));
            }
            g1cc::mesh::limits::ensure_memory((selected * samples * samples) as u128 * 144, || {
            format!("a grid of {samples}x{samples} samples on {selected} patches")
        })
        .map_err(to_py_error)?;
        let grids = Grids { patches: self.surface.patches(), selection: selection.as_deref(), samples };
            Ok(match quantity {
                "derivatives" => derivative_arrays(py, order, &grids, out)?.into_pyobject(py)?.into_any(),
                "normals" => normal_array(py, &grids)?.into_any(),
                "curvatures" => curvature_arrays(py, &grids)?.into_pyobject(py)?.into_any(),
                other => return Err(exceptions::new_err("UsageError", format!("unknown quantity {other:?}"))),
            })
        })
    }

    /// The (d+1)², 3) net of one patch, computed alone.
    fn control_net<'py>(&self, py: Python<'py>, patch: i64) -> PyResult<Bound<'py, PyArray2<f64>>> {
        guarded(|| {
            let patches = self.surface.patches();
            let p = usize::try_from(patch).ok().filter(|&p| p < patches.patch_count()).ok_or_else(|| {
                PyIndexError::new_err(format!("patch {patch} is out of range (the surface has {} patches)", patches.patch_count()))
            })?;
            let mut scratch: NetScratch = [[0.0; 3]; 36];
            Ok(points_to_numpy(py, patches.net_with(p, &mut scratch)))
        })
    }

    /// S as (indptr, indices, data, (rows, columns)).
    #[allow(clippy::type_complexity)]
    fn smoothing_matrix_csr<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray1<i64>>, Bound<'py, PyArray1<i32>>, Bound<'py, PyArray1<f64>>, (usize, usize)) {
        let operator = self.surface.operator();
        let (indptr, indices, data) = py.detach(|| operator.to_csr());
        let shape = (operator.control_point_count(), operator.vertex_count());
        (indptr.into_pyarray(py), indices.into_pyarray(py), data.into_pyarray(py), shape)
    }

    fn update(&mut self, py: Python<'_>, vertices: PyReadonlyArray2<f64>) -> PyResult<()> {
        guarded(|| {
            let vertices = vertices.as_array();
            if vertices.ncols() != 3 {
                return Err(exceptions::new_err("UsageError", format!("vertices must have shape (V, 3), not {:?}", vertices.shape())));
            }
            let positions: Vec<[f64; 3]> = vertices.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect();
            let surface = &mut self.surface;
            py.detach(|| surface.update(&positions)).map_err(to_py_error)
        })
    }

    /// (positions, normals, gauss, mean, patch_ids, uv, triangles): gauss and mean None without
    /// `curvatures`; floats in float32 with `single`.
    #[pyo3(signature = (samples, curvatures=true, single=false))]
    fn tessellate<'py>(&self, py: Python<'py>, samples: usize, curvatures: bool, single: bool) -> PyResult<Bound<'py, PyAny>> {
        guarded(|| {
            if single {
                self.tessellate_as::<f32>(py, samples, curvatures)
            } else {
                self.tessellate_as::<f64>(py, samples, curvatures)
            }
        })
    }

    /// The edge measures (see g1cc.analysis.edge_quality): the surface's maxima, `edges` a dict
    /// of (E,) arrays (`vertices` (E, 2)), `extraordinary_vertices` a list of dicts.
    fn edge_quality<'py>(&self, py: Python<'py>, quadrature: usize) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        guarded(|| {
            let surface = &self.surface;
            let quality = py.detach(|| g1cc::analysis::edge_quality(surface, quadrature));
            let dict = pyo3::types::PyDict::new(py);
            for (key, value) in [
                ("normal_jump_l2", quality.normal_jump_l2),
                ("gauss_jump_max", quality.gauss_jump_max),
                ("mean_jump_max", quality.mean_jump_max),
                ("c0_gap_max", quality.c0_gap_max),
                ("normal_angle_max_deg", quality.normal_angle_max_deg),
                ("g1_residual_max", quality.g1_residual_max),
            ] {
                dict.set_item(key, value)?;
            }
            let edges = &quality.edges;
            let ids = |id: fn(&g1cc::analysis::EdgeQuality) -> i64| edges.iter().map(id).collect::<Vec<i64>>().into_pyarray(py);
            let values = |value: fn(&g1cc::analysis::EdgeQuality) -> f64| edges.iter().map(value).collect::<Vec<f64>>().into_pyarray(py);
            let columns = pyo3::types::PyDict::new(py);
            columns.set_item("patch", ids(|e| i64::from(e.patch)))?;
            columns.set_item("side", ids(|e| i64::from(e.side)))?;
            columns.set_item("neighbor", ids(|e| i64::from(e.neighbor)))?;
            columns.set_item("neighbor_side", ids(|e| i64::from(e.neighbor_side)))?;
            columns.set_item("c0_gap", values(|e| e.c0_gap))?;
            columns.set_item("normal_angle_max_deg", values(|e| e.normal_angle_max_deg))?;
            columns.set_item("normal_jump_l2", values(|e| e.normal_jump_l2))?;
            columns.set_item("gauss_jump_max", values(|e| e.gauss_jump_max))?;
            columns.set_item("mean_jump_max", values(|e| e.mean_jump_max))?;
            columns.set_item("g1_residual", values(|e| e.g1_residual))?;
            let vertices = Array2::from_shape_fn((edges.len(), 2), |(i, j)| i64::from(edges[i].vertices[j]));
            columns.set_item("vertices", vertices.into_pyarray(py))?;
            dict.set_item("edges", columns)?;
            let vertices = pyo3::types::PyList::empty(py);
            for v in &quality.extraordinary_vertices {
                let entry = pyo3::types::PyDict::new(py);
                entry.set_item("vertex", v.vertex)?;
                entry.set_item("valence", v.valence)?;
                entry.set_item("is_boundary", v.is_boundary)?;
                entry.set_item("normal_angle_max_deg", v.normal_angle_max_deg)?;
                entry.set_item("g1_residual_max", v.g1_residual_max)?;
                vertices.append(entry)?;
            }
            dict.set_item("extraordinary_vertices", vertices)?;
            Ok(dict)
        })
    }

    /// Distance to the Catmull–Clark limit of `mesh` refined `levels` times.
    fn limit_distance<'py>(&self, py: Python<'py>, levels: usize) -> PyResult<Bound<'py, PyAny>> {
        guarded(|| {
            // Part by part (chunks of faces on a large study), answering Ctrl-C between parts.
            let surface = &self.surface;
            let mut study = g1cc::analysis::LimitDistanceStudy::new(surface, levels, surface.boundary());
            for part in 0..study.part_count() {
                py.detach(|| study.sample_part(part)).map_err(to_py_error)?;
                py.check_signals()?;
            }
            json_to_python(py, &study.finish())
        })
    }

    /// Per-sample errors against the limit of `mesh` refined `levels` times, at the samples of
    /// the given patches (all when None): a dict of arrays `patch`, `u`, `v` (where each sample
    /// starts), `geometry`, `normal`, `non_normalised_normal` (NaN where not defined) and
    /// `converged` (see g1cc.analysis.ev_convergence).
    #[pyo3(signature = (levels, patches=None, non_normalised=false))]
    fn limit_errors<'py>(
        &self,
        py: Python<'py>,
        levels: usize,
        patches: Option<PyReadonlyArray1<'py, i64>>,
        non_normalised: bool,
    ) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        guarded(|| {
            let surface = &self.surface;
            let count = surface.patches().patch_count();
            let selected = match patches {
                Some(list) => Some(
                    list.as_slice()?
                        .iter()
                        .map(|&p| {
                            u32::try_from(p).ok().filter(|&p| (p as usize) < count).ok_or_else(|| {
                                PyIndexError::new_err(format!("patch {p} is out of range: the surface has {count} patches"))
                            })
                        })
                        .collect::<PyResult<Vec<u32>>>()?,
                ),
                None => None,
            };
            // Part by part (chunks of faces on a large study), answering Ctrl-C between parts.
            let mut study = g1cc::analysis::LimitErrorsStudy::new(surface, levels, surface.boundary(), selected.as_deref(), non_normalised);
            for part in 0..study.part_count() {
                py.detach(|| study.sample_part(part)).map_err(to_py_error)?;
                py.check_signals()?;
            }
            let errors = study.finish();
            let dict = pyo3::types::PyDict::new(py);
            dict.set_item("patch", errors.patch.into_pyarray(py))?;
            dict.set_item("u", errors.u.into_pyarray(py))?;
            dict.set_item("v", errors.v.into_pyarray(py))?;
            dict.set_item("geometry", errors.geometry.into_pyarray(py))?;
            dict.set_item("normal", errors.normal.into_pyarray(py))?;
            dict.set_item("non_normalised_normal", errors.non_normalised_normal.into_pyarray(py))?;
            dict.set_item("converged", errors.converged.into_pyarray(py))?;
            Ok(dict)
        })
    }

    /// Writes the surface in the format of the path's extension (`export::save_surface`):
    /// `samples` per side for tessellations, STEP `schema` ("ap214", "ap242") and `unit` ("mm",
    /// "cm", "m", "in"), S in `.xml` with `smoothing_matrix`, a tessellated `.vtu` with
    /// `tessellated`.
    #[allow(clippy::too_many_arguments)]
    fn save(&self, py: Python<'_>, path: PathBuf, samples: usize, schema: &str, unit: &str, smoothing_matrix: bool, tessellated: bool) -> PyResult<()> {
        guarded(|| {
            use g1cc::export::step::{LengthUnit, StepOptions, StepSchema};
            let step = StepOptions { schema: StepSchema::named(schema).map_err(to_py_error)?, unit: LengthUnit::named(unit).map_err(to_py_error)? };
            let options = g1cc::export::SaveOptions { samples, step, smoothing_matrix, tessellated };
            let surface = &self.surface;
            py.detach(|| g1cc::export::save_surface(surface, &path, &options)).map_err(to_py_error)
        })
    }

    /// The viewer's data (export/viewer_data.rs: the patches, for the GPU to evaluate), with the
    /// colour ranges of the Gauss and mean curvature maps.
    fn viewer_bytes<'py>(&self, py: Python<'py>, gauss_range: f32, mean_range: f32) -> PyResult<Bound<'py, pyo3::types::PyBytes>> {
        guarded(|| {
            let surface = &self.surface;
            let bytes = py
                .detach(|| g1cc::export::viewer_data::viewer_bytes_for(surface, [gauss_range, mean_range], std::path::Path::new("the viewer's data")))
                .map_err(to_py_error)?;
            Ok(pyo3::types::PyBytes::new(py, &bytes))
        })
    }

    /// The part of the viewer's data an update re-sends (vertices, explicit nets, EV points),
    /// relative to `centre` (that of the first data: `viewer_centre`).
    fn viewer_nets<'py>(&self, py: Python<'py>, centre: [f64; 3]) -> PyResult<Bound<'py, pyo3::types::PyBytes>> {
        guarded(|| {
            let surface = &self.surface;
            let bytes = py
                .detach(|| g1cc::export::viewer_data::viewer_nets(surface, centre, &g1cc::export::viewer_data::ev_points(surface)))
                .map_err(to_py_error)?;
            Ok(pyo3::types::PyBytes::new(py, &bytes))
        })
    }

    /// The centre the viewer's positions are relative to.
    fn viewer_centre(&self) -> [f64; 3] {
        g1cc::export::viewer_data::centre(&self.surface)
    }
}

/// The features of the arrays `Mesh(...)` takes (checked against the topology by `Mesh::new`).
fn features_from_arrays(
    creases: Option<PyReadonlyArray2<i64>>,
    crease_sharpness: Option<PyReadonlyArray1<f64>>,
    corners: Option<PyReadonlyArray1<i64>>,
    corner_sharpness: Option<PyReadonlyArray1<f64>>,
    holes: Option<PyReadonlyArray1<i64>>,
    boundary: Option<&str>,
) -> PyResult<Features> {
    let id = |i: i64, what: &str| u32::try_from(i).map_err(|_| exceptions::new_err("UsageError", format!("{what} id {i} is negative or too large")));
    let sharpness = |values: Option<PyReadonlyArray1<f64>>, count: usize, what: &str| -> PyResult<Vec<f32>> {
        let values: Vec<f64> = values.map(|v| v.as_array().to_vec()).unwrap_or_else(|| vec![g1cc::mesh::INFINITELY_SHARP as f64; count]);
        if values.len() != count {
            return Err(exceptions::new_err("UsageError", format!("{count} {what}s but {} sharpness values", values.len())));
        }
        values
            .iter()
            .enumerate()
            .map(|(i, &x)| g1cc::mesh::features::checked_sharpness(x).map_err(|m| exceptions::new_err("UsageError", format!("{what} {i}: {m}"))))
            .collect()
    };
    let mut features = Features::default();
    if let Some(creases) = creases {
        let pairs = creases.as_array();
        if pairs.ncols() != 2 {
            return Err(exceptions::new_err("UsageError", format!("creases must have shape (E, 2), not {:?}", pairs.shape())));
        }
        let values = sharpness(crease_sharpness, pairs.nrows(), "crease")?;
        for (row, s) in pairs.rows().into_iter().zip(values) {
            features.creases.push(Crease { vertices: [id(row[0], "crease vertex")?, id(row[1], "crease vertex")?], sharpness: s });
        }
    } else if crease_sharpness.is_some() {
        return Err(exceptions::new_err("UsageError", "crease_sharpness needs creases"));
    }
    if let Some(corners) = corners {
        let vertices = corners.as_array();
        let values = sharpness(corner_sharpness, vertices.len(), "corner")?;
        for (&v, s) in vertices.iter().zip(values) {
            features.corners.push(Corner { vertex: id(v, "corner vertex")?, sharpness: s });
        }
    } else if corner_sharpness.is_some() {
        return Err(exceptions::new_err("UsageError", "corner_sharpness needs corners"));
    }
    if let Some(holes) = holes {
        features.holes = holes.as_array().iter().map(|&f| id(f, "hole face")).collect::<PyResult<_>>()?;
    }
    features.boundary = boundary.map(boundary_named).transpose()?;
    Ok(features)
}

/// Builds a surface on `mesh` with `scheme`.
#[pyfunction]
#[pyo3(signature = (mesh, scheme="g1", strategy="cs-s", theta=None, prepare=true, boundary=None, uniform_quintic=false, strict=false, crease_steps=DEFAULT_CREASE_STEPS))]
#[allow(clippy::too_many_arguments)]
fn build_surface(
    py: Python<'_>,
    mesh: &PyMesh,
    scheme: &str,
    strategy: &str,
    theta: Option<f64>,
    prepare: bool,
    boundary: Option<&str>,
    uniform_quintic: bool,
    strict: bool,
    crease_steps: usize,
) -> PyResult<PySurface> {
    guarded(|| {
        let options = BuildOptions {
            scheme: scheme_from_name(scheme, strategy, theta)?,
            prepare,
            crease_steps,
            boundary: boundary_rule(boundary, &mesh.mesh)?,
            uniform_quintic,
            strict,
        };
        let mesh = &mesh.mesh;
        let surface = py.detach(|| Surface::build(mesh, options)).map_err(to_py_error)?;
        Ok(PySurface { surface })
    })
}

/// Reads a mesh file (.obj, .off, .ply); returns (mesh, number of faces flipped by reorient).
#[pyfunction]
#[pyo3(signature = (path, reorient=false, split_pinches=true))]
fn read_mesh_file(py: Python<'_>, path: PathBuf, reorient: bool, split_pinches: bool) -> PyResult<(PyMesh, usize)> {
    guarded(|| {
        let read = || g1cc::mesh::io::build_mesh_repaired(g1cc::mesh::io::read_polygons(&path)?, &path, reorient, split_pinches);
        let (mesh, flipped) = py.detach(read).map_err(to_py_error)?;
        Ok((PyMesh { mesh }, flipped))
    })
}

/// The core's work counter: Bézier nets computed by calls made on this thread (see
/// `g1cc::patches::bezier::nets_computed_on_this_thread`); for the tests' work tripwires.
#[pyfunction]
fn _nets_computed_on_this_thread() -> u64 {
    g1cc::patches::bezier::nets_computed_on_this_thread()
}

/// Panics inside a rayon task with the GIL released, as a defect deep in the core would: the
/// test that `guarded` turns it into `g1cc.InternalError` (never reachable from the API).
#[pyfunction]
fn _panic_for_tests(py: Python<'_>) -> PyResult<()> {
    use rayon::prelude::*;
    guarded(|| {
        py.detach(|| (0..4096).into_par_iter().for_each(|i| assert!(i != 2048, "deliberate panic of the test hook")));
        Ok(())
    })
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<PyMesh>()?;
    m.add_class::<PySurface>()?;
    m.add_function(wrap_pyfunction!(read_mesh_file, m)?)?;
    m.add_function(wrap_pyfunction!(build_surface, m)?)?;
    m.add_function(wrap_pyfunction!(patch_masks, m)?)?;
    m.add_function(wrap_pyfunction!(_panic_for_tests, m)?)?;
    m.add_function(wrap_pyfunction!(_nets_computed_on_this_thread, m)?)?;
    iga::register(m)?;
    // The vocabulary, from the core: the Python layer and the CLI take their names from here.
    m.add("SCHEMES", Scheme::NAMES.to_vec())?;
    m.add("STRATEGIES", Strategy::NAMES.to_vec())?;
    m.add("BASELINES", g1cc::schemes::BASELINE_NAMES.to_vec())?;
    m.add("BOUNDARY_RULES", BoundaryInterpolation::NAMES.to_vec())?;
    m.add("DEFAULT_CREASE_STEPS", DEFAULT_CREASE_STEPS)?;
    m.add("MAX_CREASE_STEPS", MAX_CREASE_STEPS)?;
    exceptions::define(m)?;
    m.add("InternalError", py.get_type::<exceptions::InternalError>())?;
    m.add("DegenerateNormalsWarning", py.get_type::<exceptions::DegenerateNormalsWarning>())?;
    // Load numpy's C API now: loaded on first use instead, a Ctrl-C pending at that moment made
    // the load fail ("Failed to access NumPy array API capsule: KeyboardInterrupt").
    let _ = PyArray1::<f64>::zeros(py, 0, false);
    std::panic::set_hook(Box::new(|info| {
        if let Ok(mut last) = LAST_PANIC.lock() {
            *last = info.to_string().replace('\n', " ");
        }
    }));
    Ok(())
}
