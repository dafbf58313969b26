//! IGES 5.3: one entity 128 (rational B-spline surface, here polynomial: all weights 1) per
//! patch, with Bézier knots and its own degree. Fixed 80-column records: Start, Global, Directory
//! Entry (two lines per entity), Parameter Data, Terminate. Conventions: `docs/formats.md`.

use std::io::Write;
use std::path::Path;

use super::step::{step_real, utc_now};
use crate::mesh::io::write_atomically;
use rayon::prelude::*;

use crate::mesh::MeshResult;
use crate::patches::{BezierPatches, Surface};

/// An IGES string: Hollerith form `nHtext`.
fn hollerith(text: &str) -> String {
    format!("{}H{text}", text.len())
}

/// Cuts `fields` (already joined by commas, ending with `;`) into 64-column parameter lines.
fn parameter_lines(data: &str) -> Vec<String> {
    let mut lines = Vec::new();
    let mut current = String::new();
    for token in data.split_inclusive([',', ';']) {
        if current.len() + token.len() > 64 {
            lines.push(std::mem::take(&mut current));
        }
        current.push_str(token);
    }
    if !current.is_empty() {
        lines.push(current);
    }
    lines
}

/// Global-section text cut into 72-column lines.
fn section_lines(text: &str, width: usize) -> Vec<String> {
    text.as_bytes().chunks(width).map(|c| String::from_utf8_lossy(c).into_owned()).collect()
}

/// The parameter data of patch `p`'s entity 128, fields joined by commas, ending with `;`.
fn patch_parameters(patches: &BezierPatches, p: usize) -> String {
    let d = patches.degree(p);
    let net = patches.net(p);
    let mut fields: Vec<String> = vec!["128".into(), d.to_string(), d.to_string(), d.to_string(), d.to_string()];
    fields.extend(["0", "0", "1", "0", "0"].map(String::from));
    for _ in 0..2 {
        fields.extend((0..=d).map(|_| step_real(0.0)));
        fields.extend((0..=d).map(|_| step_real(1.0)));
    }
    fields.extend((0..(d + 1) * (d + 1)).map(|_| step_real(1.0)));
    // Control points with the first (u) index fastest: b_ij for j, then i.
    for j in 0..=d {
        for i in 0..=d {
            fields.extend(net[i * (d + 1) + j].iter().map(|&x| step_real(x)));
        }
    }
    fields.extend([0.0, 1.0, 0.0, 1.0].map(step_real));
    fields.join(",") + ";"
}

/// Writes the IGES text of a surface to `out`, section by section. The directory section comes
/// before the parameter data and gives each entity's first parameter line and line count, so
/// the parameters are formatted twice (first to count their lines, in parallel): the memory
/// held is one count per patch, not the text.
pub fn write_iges_text(surface: &Surface, name: &str, out: &mut dyn std::fmt::Write) -> std::fmt::Result {
    let patches = surface.patches();
    let start = ["g1cc: Bezier patches of a G1 approximation of a Catmull-Clark surface"];
    for (k, line) in start.iter().enumerate() {
        writeln!(out, "{line:<72}S{:>7}", k + 1)?;
    }
    let [year, month, day, hour, minute, second] = utc_now();
    let date = format!("{year:04}{month:02}{day:02}.{hour:02}{minute:02}{second:02}");
    let max_coordinate = patches.points().iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    let global = [
        "1H,".to_string(),
        "1H;".to_string(),
        hollerith(name),
        hollerith(&format!("{name}.igs")),
        hollerith("g1cc"),
        hollerith(env!("CARGO_PKG_VERSION")),
        "32".into(),
        "38".into(),
        "6".into(),
        "308".into(),
        "15".into(),
        hollerith(name),
        step_real(1.0),
        "2".into(), // millimetres
        hollerith("MM"),
        "1".into(),
        step_real(1.0),
        hollerith(&date),
        step_real(1e-7),
        step_real(max_coordinate.max(1.0)),
        hollerith("g1cc"),
        hollerith("g1cc"),
        "11".into(), // IGES 5.3
        "0".into(),
        hollerith(&date),
        String::new(),
    ]
    .join(",")
        + ";";
    let global_lines = section_lines(&global, 72);
    for (k, line) in global_lines.iter().enumerate() {
        writeln!(out, "{line:<72}G{:>7}", k + 1)?;
    }

    let line_counts: Vec<usize> =
        (0..patches.patch_count()).into_par_iter().map(|p| parameter_lines(&patch_parameters(patches, p)).len()).collect();
    let mut first_line = 1;
    for (p, &lines) in line_counts.iter().enumerate() {
        let entry = 2 * p + 1;
        writeln!(out, "{:>8}{first_line:>8}{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}D{:>7}", 128, 0, 0, 0, 0, 0, 0, "00000000", entry)?;
        let label: String = format!("PATCH{p}").chars().take(8).collect();
        writeln!(out, "{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}D{:>7}", 128, 0, 0, lines, 0, "", "", label, 0, entry + 1)?;
        first_line += lines;
    }
    let mut parameter_line = 1;
    for p in 0..patches.patch_count() {
        let entry = 2 * p + 1;
        for line in parameter_lines(&patch_parameters(patches, p)) {
            writeln!(out, "{line:<64}{entry:>8}P{parameter_line:>7}")?;
            parameter_line += 1;
        }
    }
    writeln!(
        out,
        "{:<72}T{:>7}",
        format!("S{:>7}G{:>7}D{:>7}P{:>7}", start.len(), global_lines.len(), 2 * patches.patch_count(), parameter_line - 1),
        1
    )
}

/// Writes the IGES file of a surface, atomically.
pub fn write_iges(surface: &Surface, path: &Path) -> MeshResult<()> {
    super::ensure_finite_nets(surface.patches(), path)?;

    let name: String = path.file_stem().and_then(|s| s.to_str()).unwrap_or("g1cc").chars().filter(|c| c.is_ascii_alphanumeric()).collect();
    let name = if name.is_empty() { "g1cc" } else { &name };
    write_atomically(path, |out: &mut dyn Write| super::stream_text(out, |text| write_iges_text(surface, name, text)))
}
