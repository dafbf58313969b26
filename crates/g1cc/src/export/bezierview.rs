//! BezierView (`.bv`), the format of the subdivision-surface research community and of the
//! paper's test gallery: per patch a line `5 du dv` (a tensor-product Bézier patch of degrees
//! du × dv) followed by its `(du+1)(dv+1)` control points, one `x y z` per line, i (u) outer and
//! j (v) inner, i.e. our net order. No reader exists in the package registries, so the reader
//! here is the check (round trip).

use std::io::Write;
use std::path::Path;

use crate::mesh::io::write_atomically;
use crate::mesh::{MeshError, MeshResult};
use crate::patches::{BezierPatches, Surface};

/// Writes every patch's Bézier net to `path` in BezierView's format (the nets checked finite
/// first; nothing is written otherwise).
pub fn write_bezierview(surface: &Surface, path: &Path) -> MeshResult<()> {
    super::ensure_finite_nets(surface.patches(), path)?;

    let patches = surface.patches();
    write_atomically(path, |out: &mut dyn Write| {
        for p in 0..patches.patch_count() {
            let d = patches.degree(p);
            writeln!(out, "5 {d} {d}")?;
            for b in patches.net(p) {
                writeln!(out, "{} {} {}", b[0], b[1], b[2])?;
            }
        }
        Ok(())
    })
}

/// Reads the tensor-product patches (kind 5, and kind 4 `4 d` with equal degrees) of a `.bv`
/// file; patches of unequal degrees are refused (g1cc's patches have one degree).
pub fn read_bezierview(path: &Path) -> MeshResult<BezierPatches> {
    let text = std::fs::read_to_string(path).map_err(|source| MeshError::Io { path: path.to_path_buf(), source })?;
    let error = |line: usize, message: String| MeshError::Parse { path: path.to_path_buf(), line, message };
    let mut lines = text.lines().enumerate().map(|(k, l)| (k + 1, l)).filter(|(_, l)| !l.trim().is_empty());
    let (mut degrees, mut points) = (Vec::new(), Vec::new());
    while let Some((number, header)) = lines.next() {
        let words: Vec<usize> = header
            .split_whitespace()
            .map(|w| w.parse().map_err(|_| error(number, format!("'{w}' is not a patch kind or degree"))))
            .collect::<MeshResult<_>>()?;
        let degree = match words.as_slice() {
            [5, du, dv] if du == dv => *du,
            [4, d] => *d,
            [5, du, dv] => return Err(error(number, format!("patch of degrees {du} × {dv}: only equal degrees are supported"))),
            _ => return Err(error(number, format!("unsupported patch header '{header}' (expected '5 du dv' or '4 d')"))),
        };
        if degree > crate::patches::bezier::MAX_DEGREE {
            return Err(error(number, format!("degree {degree} is above the supported {}", crate::patches::bezier::MAX_DEGREE)));
        }
        for _ in 0..(degree + 1) * (degree + 1) {
            let (number, line) = lines.next().ok_or_else(|| error(number, "the file ends inside a patch".into()))?;
            let xyz: Vec<f64> = line
                .split_whitespace()
                .map(|w| w.parse().map_err(|_| error(number, format!("'{w}' is not a number"))))
                .collect::<MeshResult<_>>()?;
            if xyz.len() != 3 || xyz.iter().any(|x| !x.is_finite()) {
                return Err(error(number, "a control point needs 3 finite coordinates".into()));
            }
            points.push([xyz[0], xyz[1], xyz[2]]);
        }
        degrees.push(degree as u8);
    }
    Ok(BezierPatches::new(degrees, points))
}
