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
use crate::patches::tessellation::TessellationError;
use crate::patches::{tessellate_with, BezierPatches, Surface, Tessellation};

/// What [`save_surface`] may be asked besides the path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SaveOptions {
    /// Samples per patch side of the tessellated formats (at least 2).
    pub samples: usize,
    /// The STEP header's schema and unit.
    pub step: step::StepOptions,
    /// `.xml`: add the smoothing matrix S.
    pub smoothing_matrix: bool,
    /// `.vtu`: a tessellation with point data instead of exact Bézier cells.
    pub tessellated: bool,
}

impl Default for SaveOptions {
    fn default() -> Self {
        Self { samples: 8, step: step::StepOptions::default(), smoothing_matrix: false, tessellated: false }
    }
}

/// Writes `surface` in the format of the path's extension (lower or upper case), atomically:
/// `.step`/`.stp`, `.igs`/`.iges`, `.xml` (G+Smo), `.bv` (BezierView), `.vtu` (exact Bézier
/// cells, or a tessellation), `.obj`, `.ply`, `.stl`, `.glb` (tessellations with
/// `options.samples` per side; OBJ and STL store no curvature, so none is computed for them).
/// Every writer refuses non-finite numbers (and STL and glTF numbers beyond single precision)
/// before writing anything. Errors name the path.
pub fn save_surface(surface: &Surface, path: &Path, options: &SaveOptions) -> MeshResult<()> {
    let extension = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).unwrap_or_default();
    let patches = surface.patches();
    let tessellation = |curvatures: bool| -> MeshResult<Tessellation> {
        tessellate_with(patches, options.samples, curvatures).map_err(|e| refused(path, tessellation_refused(e)))
    };
    match extension.as_str() {
        "step" | "stp" => step::write_step(surface, path, options.step),
        "igs" | "iges" => iges::write_iges(surface, path),
        "xml" => gismo_xml::write_gismo_xml(surface, path, options.smoothing_matrix),
        "bv" => bezierview::write_bezierview(surface, path),
        "vtu" if options.tessellated => {
            let t = tessellation(true)?;
            ensure_finite_tessellation(&t, path, Precision::Double)?;
            vtk::write_vtu(path, |out| vtk::write_tessellation_vtu_text(&t, out))
        }
        "vtu" => {
            ensure_finite_nets(patches, path)?;
            vtk::write_vtu(path, |out| vtk::write_bezier_vtu_text(patches, out))
        }
        "obj" | "ply" | "stl" | "glb" => tessellation_files::write_tessellation(&tessellation(!matches!(extension.as_str(), "obj" | "stl"))?, path),
        _ => Err(refused(
            path,
            MeshError::UnknownFormat {
                what: "a surface",
                extension,
                accepted: ".step, .stp, .igs, .iges, .xml, .bv, .vtu, .obj, .ply, .stl, .glb",
            },
        )),
    }
}

/// `fmt::Write` onto an `io::Write`: the text formats are written as they are formatted, never
/// held whole in memory. The first I/O error is kept (formatting then stops at the next write)
/// and is what [`stream_text`] returns.
struct TextSink<'a> {
    out: &'a mut dyn std::io::Write,
    error: Option<std::io::Error>,
}

impl std::fmt::Write for TextSink<'_> {
    fn write_str(&mut self, text: &str) -> std::fmt::Result {
        if self.error.is_some() {
            return Err(std::fmt::Error);
        }
        self.out.write_all(text.as_bytes()).map_err(|e| {
            self.error = Some(e);
            std::fmt::Error
        })
    }
}

/// Runs a text writer on `out` (what `mesh::io::write_atomically` hands over: buffered).
pub(crate) fn stream_text(out: &mut dyn std::io::Write, write: impl FnOnce(&mut dyn std::fmt::Write) -> std::fmt::Result) -> std::io::Result<()> {
    let mut sink = TextSink { out, error: None };
    match write(&mut sink) {
        Ok(()) => Ok(()),
        Err(_) => Err(sink.error.unwrap_or_else(|| std::io::Error::other("a text writer failed to format its output"))),
    }
}

/// The error of a write refused before anything was written, located at `path`.
/// A tessellation an export asked for and could not have, as the export's error: too few or
/// too many samples are a bad option, a size beyond the memory is refused as too large.
fn tessellation_refused(error: TessellationError) -> MeshError {
    match error {
        TessellationError::TooFewSamples { samples } => {
            MeshError::BadOption { option: "samples", value: samples.to_string(), accepted: "2 or more" }
        }
        TessellationError::TooLarge { patch_count, samples } => MeshError::TooManySamples { patch_count, samples },
        TessellationError::Memory(error) => *error,
        // The tessellation's own points and outputs: a mismatch is a defect, not an input.
        TessellationError::Points(error) => MeshError::Internal(error.to_string()),
    }
}

pub(crate) fn refused(path: &Path, error: MeshError) -> MeshError {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::patches::{BuildOptions, Scheme};

    /// An `io::Write` that takes `room` bytes, then fails as a full disk does; it counts the
    /// writes tried after that.
    struct FullDisk {
        room: usize,
        refused: usize,
    }

    impl std::io::Write for FullDisk {
        fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
            if self.room == 0 {
                self.refused += 1;
                return Err(std::io::Error::from_raw_os_error(28)); // ENOSPC
            }
            let taken = bytes.len().min(self.room);
            self.room -= taken;
            Ok(taken)
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn a_failing_disk_stops_every_text_writer_with_its_own_error() {
        let mesh = crate::mesh::Mesh::new(crate::mesh::primitives::torus(12, 10, 3.0, 1.0)).unwrap();
        let surface = Surface::build(&mesh, BuildOptions { scheme: Scheme::Acc3, ..Default::default() }).unwrap();
        let writers: [(&str, &dyn Fn(&mut dyn std::fmt::Write) -> std::fmt::Result); 4] = [
            ("step", &|out| step::write_step_text(&surface, "torus", step::StepOptions::default(), out)),
            ("iges", &|out| iges::write_iges_text(&surface, "torus", out)),
            ("xml", &|out| gismo_xml::write_gismo_xml_text(&surface, true, out)),
            ("vtu", &|out| vtk::write_bezier_vtu_text(surface.patches(), out)),
        ];
        for (name, writer) in writers {
            let mut whole = Vec::new();
            stream_text(&mut whole, writer).unwrap();
            assert!(whole.len() > 20_000, "{name}: {} bytes", whole.len());
            let mut disk = FullDisk { room: 10_000, refused: 0 };
            let error = stream_text(&mut disk, writer).expect_err(name);
            assert_eq!(error.raw_os_error(), Some(28), "{name}: {error}");
            assert_eq!(disk.refused, 1, "{name}: went on writing after the disk was full");
        }
    }
}
