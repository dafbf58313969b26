//! `g1cc._core`: the PyO3 face of the Rust core. Arrays cross the boundary as numpy arrays
//! (positions (V, 3) float64, faces as offsets + indices), never as per-vertex Python objects.
//! The Python package `g1cc` wraps these in its documented API.

use std::path::PathBuf;

use g1cc::mesh::io::{read_mesh, write_polygons};
use g1cc::mesh::rings::{ev_patch_stencil, one_ring};
use g1cc::mesh::statistics::statistics;
use g1cc::mesh::{precondition, Mesh, MeshError, PolygonMesh};
use g1cc::subdivision::{limit_frames, prepare, refine_levels, BoundaryInterpolation};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::{PyIndexError, PyValueError};
use pyo3::prelude::*;

pyo3::create_exception!(_core, MeshErrorPy, PyValueError, "A mesh that could not be read, built or validated.");
pyo3::create_exception!(_core, MeshReadError, MeshErrorPy, "The file is unreadable, empty or not valid syntax.");
pyo3::create_exception!(_core, InvalidFaceError, MeshErrorPy, "A face is out of range, degenerate, or there is none.");
pyo3::create_exception!(_core, NonFiniteVertexError, MeshErrorPy, "A vertex coordinate is NaN or infinite.");
pyo3::create_exception!(_core, NonManifoldError, MeshErrorPy, "An edge with 3+ faces, or a vertex where fans meet.");
pyo3::create_exception!(_core, OrientationError, MeshErrorPy, "Neighbouring faces are oriented inconsistently.");

fn to_py_error(error: MeshError) -> PyErr {
    let message = error.to_string();
    match error.root() {
        MeshError::Io { .. } | MeshError::Empty { .. } | MeshError::Parse { .. } => MeshReadError::new_err(message),
        MeshError::NoFaces | MeshError::IndexOutOfRange { .. } | MeshError::DegenerateFace { .. } => {
            InvalidFaceError::new_err(message)
        }
        MeshError::NonFiniteVertex { .. } => NonFiniteVertexError::new_err(message),
        MeshError::NonManifoldEdge { .. } | MeshError::NonManifoldVertex { .. } => NonManifoldError::new_err(message),
        MeshError::InconsistentOrientation { .. } => OrientationError::new_err(message),
        _ => MeshErrorPy::new_err(message),
    }
}

fn boundary_rule(name: &str) -> PyResult<BoundaryInterpolation> {
    match name {
        "edge-only" => Ok(BoundaryInterpolation::EdgeOnly),
        "edge-and-corner" => Ok(BoundaryInterpolation::EdgeAndCorner),
        other => Err(PyValueError::new_err(format!("boundary must be 'edge-only' or 'edge-and-corner', not {other:?}"))),
    }
}

fn points_to_numpy<'py>(py: Python<'py>, points: &[[f64; 3]]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = points.iter().flatten().copied().collect();
    Array2::from_shape_vec((points.len(), 3), flat).unwrap().into_pyarray(py)
}

fn json_to_python<'py>(py: Python<'py>, value: &impl serde::Serialize) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| PyValueError::new_err(e.to_string()))?;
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
    #[new]
    #[pyo3(signature = (vertices, face_offsets, face_indices, reorient=false))]
    fn new(
        vertices: PyReadonlyArray2<f64>,
        face_offsets: PyReadonlyArray1<i64>,
        face_indices: PyReadonlyArray1<i64>,
        reorient: bool,
    ) -> PyResult<Self> {
        let vertices = vertices.as_array();
        if vertices.ncols() != 3 {
            return Err(PyValueError::new_err(format!("vertices must have shape (V, 3), not {:?}", vertices.shape())));
        }
        let positions: Vec<[f64; 3]> = vertices.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect();
        let to_u32 = |values: PyReadonlyArray1<i64>, what: &str| -> PyResult<Vec<u32>> {
            values
                .as_array()
                .iter()
                .map(|&i| {
                    u32::try_from(i).map_err(|_| InvalidFaceError::new_err(format!("{what} value {i} is negative or too large")))
                })
                .collect()
        };
        let offsets = to_u32(face_offsets, "face offset")?;
        let indices = to_u32(face_indices, "face index")?;
        let polygons = PolygonMesh::new(positions, offsets, indices).map_err(to_py_error)?;
        let mesh = if reorient { Mesh::new_reoriented(polygons).map(|(m, _)| m) } else { Mesh::new(polygons) };
        Ok(Self { mesh: mesh.map_err(to_py_error)? })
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

    #[getter]
    fn vertex_count(&self) -> usize {
        self.mesh.vertex_count()
    }

    #[getter]
    fn face_count(&self) -> usize {
        self.mesh.face_count()
    }

    /// OpenSubdiv tags as a list of dicts (name, ints, floats, strings).
    #[getter]
    fn tags<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_python(py, &self.mesh.tags())
    }

    /// Table 2 statistics, with the key names of shared/meshes/manifest.json.
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_python(py, &statistics(&self.mesh))
    }

    fn precondition<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_python(py, &precondition::check(&self.mesh))
    }

    #[pyo3(signature = (levels=1, boundary="edge-only"))]
    fn subdivide(&self, py: Python<'_>, levels: usize, boundary: &str) -> PyResult<Self> {
        let rule = boundary_rule(boundary)?;
        let mesh = &self.mesh;
        let refined = py.detach(|| refine_levels(mesh, levels, rule, |_| {})).map_err(to_py_error)?;
        Ok(Self { mesh: refined })
    }

    /// (prepared mesh, {"steps": int, "reasons": [[str]]})
    #[pyo3(signature = (boundary="edge-only"))]
    fn prepare<'py>(&self, py: Python<'py>, boundary: &str) -> PyResult<(Self, Bound<'py, PyAny>)> {
        let rule = boundary_rule(boundary)?;
        let mesh = &self.mesh;
        let (prepared, report) = py.detach(|| prepare(mesh, rule)).map_err(to_py_error)?;
        Ok((Self { mesh: prepared }, json_to_python(py, &report)?))
    }

    /// (positions, tangents_u, tangents_v, normals), each (V, 3).
    #[pyo3(signature = (boundary="edge-only"))]
    #[allow(clippy::type_complexity)]
    fn limit_frames<'py>(
        &self,
        py: Python<'py>,
        boundary: &str,
    ) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>)> {
        let rule = boundary_rule(boundary)?;
        let mesh = &self.mesh;
        let frames = py.detach(|| limit_frames(mesh, rule)).map_err(to_py_error)?;
        Ok((
            points_to_numpy(py, &frames.positions),
            points_to_numpy(py, &frames.tangents_u),
            points_to_numpy(py, &frames.tangents_v),
            points_to_numpy(py, &frames.normals),
        ))
    }

    /// {"center", "edge_neighbors", "face_neighbors", "faces", "is_boundary"}
    fn one_ring<'py>(&self, py: Python<'py>, vertex: i64) -> PyResult<Bound<'py, PyAny>> {
        let v = self.vertex_id(vertex)?;
        let ring = one_ring(self.mesh.topology(), v).map_err(to_py_error)?;
        let dict = pyo3::types::PyDict::new(py);
        dict.set_item("center", ring.center)?;
        dict.set_item("edge_neighbors", ring.edge_neighbors.clone().into_pyarray(py))?;
        dict.set_item("face_neighbors", ring.face_neighbors.clone().into_pyarray(py))?;
        dict.set_item("faces", ring.faces.clone().into_pyarray(py))?;
        dict.set_item("is_boundary", ring.is_boundary)?;
        Ok(dict.into_any())
    }

    /// The 2N+8 stencil of `face` with its extraordinary vertex at corner `corner`.
    fn ev_patch_stencil<'py>(&self, py: Python<'py>, face: i64, corner: i64) -> PyResult<Bound<'py, PyArray1<u32>>> {
        let topology = self.mesh.topology();
        let f = usize::try_from(face).ok().filter(|&f| f < self.mesh.face_count()).ok_or_else(|| {
            PyIndexError::new_err(format!("face {face} is out of range (the mesh has {} faces)", self.mesh.face_count()))
        })? as u32;
        let corners = topology.face_halfedges(f);
        let h = u32::try_from(corner).ok().map(|c| corners.start + c).filter(|h| corners.contains(h)).ok_or_else(|| {
            PyIndexError::new_err(format!("corner {corner} is out of range for face {face} of {} sides", corners.len()))
        })?;
        Ok(ev_patch_stencil(topology, h).map_err(to_py_error)?.into_pyarray(py))
    }

    /// Writes the mesh; format from the extension (.obj, .off, .ply).
    fn write(&self, path: PathBuf) -> PyResult<()> {
        write_polygons(self.mesh.polygons(), &path).map_err(to_py_error)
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

/// Reads a mesh file (.obj, .off, .ply); returns (mesh, number of faces flipped by reorient).
#[pyfunction]
#[pyo3(signature = (path, reorient=false))]
fn read_mesh_file(py: Python<'_>, path: PathBuf, reorient: bool) -> PyResult<(PyMesh, usize)> {
    let (mesh, flipped) = py.detach(|| read_mesh(&path, reorient)).map_err(to_py_error)?;
    Ok((PyMesh { mesh }, flipped))
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<PyMesh>()?;
    m.add_function(wrap_pyfunction!(read_mesh_file, m)?)?;
    m.add("MeshError", py.get_type::<MeshErrorPy>())?;
    m.add("MeshReadError", py.get_type::<MeshReadError>())?;
    m.add("InvalidFaceError", py.get_type::<InvalidFaceError>())?;
    m.add("NonFiniteVertexError", py.get_type::<NonFiniteVertexError>())?;
    m.add("NonManifoldError", py.get_type::<NonManifoldError>())?;
    m.add("OrientationError", py.get_type::<OrientationError>())?;
    Ok(())
}
