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

/// Every position, normal and curvature of a tessellation is finite; otherwise the first
/// sample that is not, as the error of writing `path`.
pub fn ensure_finite_tessellation(t: &Tessellation, path: &Path) -> MeshResult<()> {
    fn first_bad(name: &str, mut values: impl Iterator<Item = f64>, per_sample: usize) -> Option<(String, usize)> {
        values.position(|x| !x.is_finite()).map(|k| (name.to_string(), k / per_sample))
    }
    let found = first_bad("position", t.positions.iter().flatten().copied(), 3)
        .or_else(|| first_bad("normal", t.normals.iter().flatten().copied(), 3))
        .or_else(|| first_bad("Gauss curvature", t.gauss.iter().copied(), 1))
        .or_else(|| first_bad("mean curvature", t.mean.iter().copied(), 1));
    let Some((name, sample)) = found else { return Ok(()) };
    let value = [t.positions[sample], t.normals[sample]]
        .into_iter()
        .flatten()
        .chain([t.gauss.get(sample).copied().unwrap_or(0.0), t.mean.get(sample).copied().unwrap_or(0.0)])
        .find(|x: &f64| !x.is_finite())
        .unwrap_or(f64::NAN);
    let patch = t.patch_ids.get(sample).copied().unwrap_or(0);
    Err(refused(path, MeshError::NonFiniteResult { what: format!("the {name} of tessellation sample {sample} (patch {patch})"), value }))
}
