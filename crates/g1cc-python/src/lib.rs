//! `g1cc._core`: the PyO3 face of the Rust core. Arrays cross the boundary as numpy arrays
//! (positions (V, 3) float64, faces as offsets + indices), never as per-vertex Python objects.
//! The Python package `g1cc` wraps these in its documented API.
//!
//! By topic: `errors.rs` (the exception families, panics), `mesh.rs` (`Mesh`, reading),
//! `surface.rs` (`Surface`, building), `evaluation.rs` (outputs written in place, part by part),
//! `schemes.rs` (masks and scheme names), `iga.rs` (isogeometric analysis); this file registers
//! them with the vocabulary.

mod errors;
mod evaluation;
mod iga;
mod mesh;
mod schemes;
mod surface;

use g1cc::patches::Scheme;
use g1cc::schemes::g1::Strategy;
use g1cc::subdivision::{BoundaryInterpolation, DEFAULT_CREASE_STEPS, MAX_CREASE_STEPS};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;

use crate::errors::{exceptions, guarded, LAST_PANIC};
use crate::mesh::{read_mesh_file, PyMesh};
use crate::schemes::patch_masks;
use crate::surface::{build_surface, PySurface};

pub(crate) fn points_to_numpy<'py>(py: Python<'py>, points: &[[f64; 3]]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = points.iter().flatten().copied().collect();
    Array2::from_shape_vec((points.len(), 3), flat).unwrap().into_pyarray(py)
}

/// A report of the core as plain Python objects, converted directly (no JSON text on the way):
/// structs become dicts, sequences lists, fixed-size arrays tuples.
pub(crate) fn report_to_python<'py>(py: Python<'py>, value: &impl serde::Serialize) -> PyResult<Bound<'py, PyAny>> {
    pythonize::pythonize(py, value).map_err(|e| exceptions::InternalError::new_err(e.to_string()))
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
    m.add_function(wrap_pyfunction!(evaluation::_recycled_output_blocks, m)?)?;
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
