//! `g1cc._core` functions of the isogeometric-analysis layer (`g1cc.iga` wraps them): matrices
//! as compressed-row arrays for scipy.sparse, points and values as numpy arrays. Each runs with
//! the GIL released.

use g1cc::iga::{self, IgaError, Operator};
use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyReadonlyArray1};
use pyo3::exceptions::PyIndexError;
use pyo3::prelude::*;

use crate::errors::{exceptions, guarded};
use crate::evaluation::contiguous;
use crate::points_to_numpy;
use crate::surface::PySurface;

fn iga_error(error: IgaError) -> PyErr {
    match error {
        IgaError::PatchOutOfRange { .. } | IgaError::DomainOutOfRange { .. } => PyIndexError::new_err(error.to_string()),
        IgaError::DegenerateMetric { .. } => exceptions::new_err("BuildError", error.to_string()),
        IgaError::TooLarge(_) => exceptions::new_err("TooLargeError", error.to_string()),
        _ => exceptions::new_err("UsageError", error.to_string()),
    }
}

type Csr<'py> = (Bound<'py, PyArray1<u64>>, Bound<'py, PyArray1<u32>>, Vec<Bound<'py, PyArray1<f64>>>, (usize, usize));

/// The matrices of `operators` (names of `OPERATORS`) as one CSR pattern with a value array
/// each: (indptr, indices, [values], shape).
#[pyfunction]
#[pyo3(signature = (surface, operators, points_per_direction=None, domain=None))]
pub fn iga_assemble<'py>(
    py: Python<'py>,
    surface: &PySurface,
    operators: Vec<String>,
    points_per_direction: Option<usize>,
    domain: Option<Vec<u32>>,
) -> PyResult<Csr<'py>> {
    guarded(|| {
        let operators = operators.iter().map(|name| Operator::from_name(name)).collect::<Result<Vec<_>, _>>().map_err(|message| exceptions::new_err("UsageError", message))?;
        let surface = &surface.surface;
        let assembled = py.detach(|| iga::assemble(surface, &operators, points_per_direction, domain.as_deref())).map_err(iga_error)?;
        let values = assembled.values.into_iter().map(|v| v.into_pyarray(py)).collect();
        Ok((assembled.indptr.into_pyarray(py), assembled.indices.into_pyarray(py), values, (assembled.size, assembled.size)))
    })
}

/// (patch_ids, u, v, weights, positions) of the Gauss rule on every patch.
#[pyfunction]
#[pyo3(signature = (surface, points_per_direction=None, domain=None))]
#[allow(clippy::type_complexity)]
pub fn iga_quadrature<'py>(
    py: Python<'py>,
    surface: &PySurface,
    points_per_direction: Option<usize>,
    domain: Option<Vec<u32>>,
) -> PyResult<(Bound<'py, PyArray1<i64>>, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>)> {
    guarded(|| {
        let surface = &surface.surface;
        let q = py.detach(|| iga::quadrature_points(surface, points_per_direction, domain.as_deref())).map_err(iga_error)?;
        let ids: Vec<i64> = q.patches.iter().map(|&p| p as i64).collect();
        Ok((ids.into_pyarray(py), q.u.into_pyarray(py), q.v.into_pyarray(py), q.weights.into_pyarray(py), points_to_numpy(py, &q.positions)))
    })
}

/// `Σ_q weights[q] φ_i(q)` for every basis function i.
#[pyfunction]
pub fn iga_integrate<'py>(
    py: Python<'py>,
    surface: &PySurface,
    patch_ids: PyReadonlyArray1<'py, i64>,
    u: PyReadonlyArray1<'py, f64>,
    v: PyReadonlyArray1<'py, f64>,
    weights: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    guarded(|| {
        let (ids, u, v, w) = (contiguous(&patch_ids, "patch_ids")?, contiguous(&u, "u")?, contiguous(&v, "v")?, contiguous(&weights, "weights")?);
        let surface = &surface.surface;
        Ok(py.detach(|| iga::integrate_against_basis(surface, ids, u, v, w)).map_err(iga_error)?.into_pyarray(py))
    })
}

/// (value (n,), gradient (n, 3), hessian (n, 3, 3), laplacian (n,)) of `Σ coefficients[i] φ_i`.
#[pyfunction]
#[allow(clippy::type_complexity)]
pub fn iga_evaluate<'py>(
    py: Python<'py>,
    surface: &PySurface,
    coefficients: PyReadonlyArray1<'py, f64>,
    patch_ids: PyReadonlyArray1<'py, i64>,
    u: PyReadonlyArray1<'py, f64>,
    v: PyReadonlyArray1<'py, f64>,
) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>, Bound<'py, PyArray3<f64>>, Bound<'py, PyArray1<f64>>)> {
    guarded(|| {
        let (c, ids, u, v) = (contiguous(&coefficients, "coefficients")?, contiguous(&patch_ids, "patch_ids")?, contiguous(&u, "u")?, contiguous(&v, "v")?);
        let surface = &surface.surface;
        let values = py.detach(|| iga::evaluate_function(surface, c, ids, u, v)).map_err(iga_error)?;
        let n = values.len();
        let value: Vec<f64> = values.iter().map(|f| f.value).collect();
        let gradient = Array2::from_shape_vec((n, 3), values.iter().flat_map(|f| f.gradient).collect()).map_err(|e| exceptions::new_err("UsageError", e.to_string()))?;
        let hessian = Array3::from_shape_vec((n, 3, 3), values.iter().flat_map(|f| f.hessian.into_iter().flatten()).collect())
            .map_err(|e| exceptions::new_err("UsageError", e.to_string()))?;
        let laplacian: Vec<f64> = values.iter().map(|f| f.laplacian).collect();
        Ok((value.into_pyarray(py), gradient.into_pyarray(py), hessian.into_pyarray(py), laplacian.into_pyarray(py)))
    })
}

/// The basis at points as CSR rows (indptr, indices, [values, and with `gradients` ∂x, ∂y, ∂z],
/// shape).
#[pyfunction]
pub fn iga_basis_at<'py>(
    py: Python<'py>,
    surface: &PySurface,
    patch_ids: PyReadonlyArray1<'py, i64>,
    u: PyReadonlyArray1<'py, f64>,
    v: PyReadonlyArray1<'py, f64>,
    gradients: bool,
) -> PyResult<Csr<'py>> {
    guarded(|| {
        let (ids, u, v) = (contiguous(&patch_ids, "patch_ids")?, contiguous(&u, "u")?, contiguous(&v, "v")?);
        let surface = &surface.surface;
        let rows = py.detach(|| iga::basis_at_points(surface, ids, u, v, gradients)).map_err(iga_error)?;
        let shape = (rows.indptr.len() - 1, rows.columns);
        let values = rows.values.into_iter().map(|v| v.into_pyarray(py)).collect();
        Ok((rows.indptr.into_pyarray(py), rows.indices.into_pyarray(py), values, shape))
    })
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(iga_assemble, m)?)?;
    m.add_function(wrap_pyfunction!(iga_quadrature, m)?)?;
    m.add_function(wrap_pyfunction!(iga_integrate, m)?)?;
    m.add_function(wrap_pyfunction!(iga_evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(iga_basis_at, m)?)?;
    m.add("OPERATORS", Operator::NAMES.to_vec())?;
    Ok(())
}
