//! Export layer: files written from tessellations (and, later, from the exact patches).
//! Every writer goes through `mesh::io::write_atomically`, so a failure never leaves a
//! truncated file.

pub mod bezierview;
pub mod gismo_xml;
pub mod gltf;
pub mod iges;
pub mod step;
pub mod tessellation_files;
pub mod viewer_data;
pub mod vtk;

use std::path::Path;

use crate::mesh::{MeshError, MeshResult};
use crate::patches::{BezierPatches, Tessellation};

/// The error of a write refused before anything was written, located at `path`.
fn refused(path: &Path, error: MeshError) -> MeshError {
    MeshError::InFile { path: path.to_path_buf(), line: None, source: Box::new(error) }
}

/// Every control point is finite; otherwise the first that is not, as the error of writing
/// `path`. Every exact-format writer checks this first: no file ever holds NaN or Inf.
pub fn ensure_finite_nets(patches: &BezierPatches, path: &Path) -> MeshResult<()> {
    let offsets = patches.offsets();
    let points = patches.points();
    let Some(k) = points.iter().position(|p| p.iter().any(|x| !x.is_finite())) else { return Ok(()) };
    let patch = offsets.partition_point(|&o| o as usize <= k) - 1;
    let value = points[k].into_iter().find(|x| !x.is_finite()).unwrap_or(f64::NAN);
    Err(refused(path, MeshError::NonFiniteResult { what: format!("control point {} of patch {patch}", k - offsets[patch] as usize), value }))
}

/// How a format stores its numbers, and so the largest magnitude it can hold.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Precision {
    /// Doubles (or decimal text of them): any finite number.
    Double,
    /// Single precision (STL, glTF, the viewer's data): finite numbers up to `f32::MAX`;
    /// anything larger would be written as infinity.
    Single,
}

/// Every position, normal and curvature of a tessellation is finite and, for a
/// single-precision format, within its range; otherwise the first sample that is not, as the
/// error of writing `path`.
pub fn ensure_finite_tessellation(t: &Tessellation, path: &Path, precision: Precision) -> MeshResult<()> {
    let largest = match precision {
        Precision::Double => f64::MAX,
        Precision::Single => f32::MAX as f64,
    };
    let storable = |x: f64| x.abs() <= largest; // false for NaN too
    let first_bad = |name: &str, values: &mut dyn Iterator<Item = f64>, per_sample: usize| -> Option<(String, usize, f64)> {
        values.enumerate().find(|&(_, x)| !storable(x)).map(|(k, x)| (name.to_string(), k / per_sample, x))
    };
    let found = first_bad("position", &mut t.positions.iter().flatten().copied(), 3)
        .or_else(|| first_bad("normal", &mut t.normals.iter().flatten().copied(), 3))
        .or_else(|| first_bad("Gauss curvature", &mut t.gauss.iter().copied(), 1))
        .or_else(|| first_bad("mean curvature", &mut t.mean.iter().copied(), 1));
    let Some((name, sample, value)) = found else { return Ok(()) };
    let patch = t.patch_ids.get(sample).copied().unwrap_or(0);
    let what = format!("the {name} of tessellation sample {sample} (patch {patch})");
    let error = if value.is_finite() { MeshError::OutOfSinglePrecision { what, value } } else { MeshError::NonFiniteResult { what, value } };
    Err(refused(path, error))
}
