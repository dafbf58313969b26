//! `g1cc._core.Surface`: a built surface and everything asked of it (evaluation, tessellation,
//! analysis, export), and building one.

use std::path::PathBuf;

use g1cc::patches::evaluation::{OutputFloat, PointError, ShadingWriter};
use g1cc::patches::tessellation::{tessellation_connectivity, tessellation_size};
use g1cc::patches::{BuildOptions, NetScratch, Surface};
use g1cc::subdivision::DEFAULT_CREASE_STEPS;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyIndexError;
use pyo3::prelude::*;

use crate::errors::{exceptions, guarded, point_error, tessellation_error, to_py_error};
use crate::evaluation::{
    contiguous, curvature_arrays, derivative_arrays, normal_array, points_mut, scalars_mut, warn_of_vanished_normals, CurvatureArrays, Evaluation, OutputBlock,
    Grids, Points, MAX_POINTS_PER_CALL,
};
use crate::mesh::{boundary_rule, PyMesh};
use crate::schemes::scheme_from_name;
use crate::{report_to_python, points_to_numpy};

/// A built surface of Bézier patches (patch k on face k of `mesh`).
#[pyclass(name = "Surface", module = "g1cc._core")]
pub(crate) struct PySurface {
    pub(crate) surface: Surface,
}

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
        // Every entry of every array is written below before they reach Python; one block per
        // element type (see `OutputBlock`).
        let mut floats = OutputBlock::<F>::new(py, n * if curvatures { 10 } else { 8 })?;
        let (positions, normals, uv) = (floats.points(n), floats.points(n), floats.take(numpy::ndarray::Ix2(n, 2)));
        let curvature = curvatures.then(|| (floats.scalars(n), floats.scalars(n)));
        let mut integers = OutputBlock::<i64>::new(py, n + 3 * triangle_count)?;
        let (patch_ids, triangles) = (integers.scalars(n), integers.points(triangle_count));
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
        self.surface.valence_two_fallback().into_iter().map(|v| i64::from(v.0)).collect::<Vec<_>>().into_pyarray(py)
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
            report_to_python(py, self.surface.preparation())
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
        let neighbor: Vec<i64> = a.neighbor.iter().flatten().map(|&n| n.map_or(-1, i64::from)).collect();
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
            report_to_python(py, &study.finish())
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

/// Builds a surface on `mesh` with `scheme`.
#[pyfunction]
#[pyo3(signature = (mesh, scheme="g1", strategy="cs-s", theta=None, prepare=true, boundary=None, uniform_quintic=false, strict=false, crease_steps=DEFAULT_CREASE_STEPS))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn build_surface(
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
