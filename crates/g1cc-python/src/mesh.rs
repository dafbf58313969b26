//! `g1cc._core.Mesh`: a validated polygon mesh with its features, and reading one from a file.

use std::path::PathBuf;

use g1cc::mesh::io::write_polygons;
use g1cc::mesh::rings::{ev_patch_stencil, one_ring};
use g1cc::mesh::statistics::statistics;
use g1cc::mesh::{precondition, Corner, Crease, FaceId, Features, HalfEdgeId, Mesh, PolygonMesh, VertexId};
use g1cc::subdivision::{
    limit_frames, prepare, refine_levels, vertex_rules, BoundaryInterpolation, VertexRule, DEFAULT_CREASE_STEPS,
};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyIndexError;
use pyo3::prelude::*;

use crate::errors::{exceptions, guarded, to_py_error};
use crate::{report_to_python, points_to_numpy};

/// The boundary rule named, or, for `None`, the one the mesh asks for (its
/// `interpolateboundary` tag), else edge-only.
pub(crate) fn boundary_rule(name: Option<&str>, mesh: &Mesh) -> PyResult<BoundaryInterpolation> {
    name.map_or(Ok(mesh.sharpness().boundary.unwrap_or_default()), boundary_named)
}

pub(crate) fn boundary_named(name: &str) -> PyResult<BoundaryInterpolation> {
    BoundaryInterpolation::from_name(name).map_err(|message| exceptions::new_err("UsageError", message))
}

/// A validated polygon mesh with its half-edge topology.
#[pyclass(name = "Mesh", module = "g1cc._core", frozen)]
pub(crate) struct PyMesh {
    pub(crate) mesh: Mesh,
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
            report_to_python(py, &self.mesh.tags())
        })
    }

    /// Table 2 statistics (`docs/conventions.md`, "Statistics").
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        guarded(|| {
            report_to_python(py, &statistics(&self.mesh))
        })
    }

    fn precondition<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        guarded(|| {
            report_to_python(py, &precondition::check(&self.mesh))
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
            Ok((Self { mesh: prepared }, report_to_python(py, &report)?))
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
        let used: Vec<bool> = t.vertices().map(|v| t.is_used(v)).collect();
        let boundary: Vec<bool> = t.vertices().map(|v| t.is_boundary_vertex(v)).collect();
        let faces: Vec<i64> = t.vertices().map(|v| t.face_valence(v) as i64).collect();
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
            dict.set_item("center", ring.center.0)?;
            dict.set_item("edge_neighbors", ring.edge_neighbors.clone().into_pyarray(py))?;
            dict.set_item("face_neighbors", ring.face_neighbors.clone().into_pyarray(py))?;
            dict.set_item("faces", ring.faces.iter().map(|f| f.0).collect::<Vec<u32>>().into_pyarray(py))?;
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
            let sides = topology.face_size(FaceId(f));
            let h = u32::try_from(corner).ok().filter(|&c| c < sides).map(|c| HalfEdgeId(topology.first_halfedge(FaceId(f)).0 + c)).ok_or_else(|| {
                PyIndexError::new_err(format!("corner {corner} is out of range for face {face} of {sides} sides"))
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
    fn vertex_id(&self, vertex: i64) -> PyResult<VertexId> {
        usize::try_from(vertex).ok().filter(|&v| v < self.mesh.vertex_count()).map(|v| VertexId(v as u32)).ok_or_else(|| {
            PyIndexError::new_err(format!("vertex {vertex} is out of range (the mesh has {} vertices)", self.mesh.vertex_count()))
        })
    }
}

/// The features of the arrays `Mesh(...)` takes (checked against the topology by `Mesh::new`).
pub(crate) fn features_from_arrays(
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

/// Reads a mesh file (.obj, .off, .ply); returns (mesh, number of faces flipped by reorient).
#[pyfunction]
#[pyo3(signature = (path, reorient=false, split_pinches=true))]
pub(crate) fn read_mesh_file(py: Python<'_>, path: PathBuf, reorient: bool, split_pinches: bool) -> PyResult<(PyMesh, usize)> {
    guarded(|| {
        let read = || g1cc::mesh::io::build_mesh_repaired(g1cc::mesh::io::read_polygons(&path)?, &path, reorient, split_pinches);
        let (mesh, flipped) = py.detach(read).map_err(to_py_error)?;
        Ok((PyMesh { mesh }, flipped))
    })
}
