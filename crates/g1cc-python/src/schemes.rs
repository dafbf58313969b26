//! The masks of a scheme for one valence, and the names of schemes.

use g1cc::patches::Scheme;
use g1cc::schemes::acc5::{acc3_patch1, acc5_patch1};
use g1cc::schemes::ev_neighbourhood::EvNeighbourhood;
use g1cc::schemes::g1::{g1_stencil_masks, Strategy};
use numpy::IntoPyArray;
use pyo3::prelude::*;

use crate::errors::{exceptions, guarded};

pub(crate) fn scheme_from_name(name: &str, strategy: &str, theta: Option<f64>) -> PyResult<Scheme> {
    Scheme::from_names(name, strategy, theta).map_err(|message| exceptions::new_err("UsageError", message))
}

/// The largest valence `patch_masks` computes (its arrays grow as 36 × (2N + 8); a mesh's EVs
/// are not limited by it).
pub(crate) const MAX_MASK_VALENCE: usize = 4096;

/// Patch-1 masks around a vertex of valence `n` over the 2N+8 stencil, as a (d+1, d+1, 2N+8)
/// array, and the stencil labels: strategy "acc3", "acc5", or a G1 strategy.
#[pyfunction]
#[pyo3(signature = (valence, strategy="cs-s", theta=None))]
pub(crate) fn patch_masks<'py>(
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
