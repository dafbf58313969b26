//! IGES 5.3: one entity 128 (rational B-spline surface, here polynomial: all weights 1) per
//! patch, with Bézier knots and its own degree. Fixed 80-column records: Start, Global, Directory
//! Entry (two lines per entity), Parameter Data, Terminate. Conventions: `docs/formats.md`.

use std::io::Write;
use std::path::Path;

use super::step::{step_real, utc_now};
use crate::mesh::io::write_atomically;
use crate::mesh::MeshResult;
use crate::patches::Surface;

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

pub fn iges_text(surface: &Surface, name: &str) -> String {
    let patches = surface.patches();
    let mut out = String::new();
    let start = ["g1cc: Bezier patches of a G1 approximation of a Catmull-Clark surface"];
    for (k, line) in start.iter().enumerate() {
        out.push_str(&format!("{line:<72}S{:>7}\n", k + 1));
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
        out.push_str(&format!("{line:<72}G{:>7}\n", k + 1));
    }

    let mut directory = String::new();
    let mut parameters = String::new();
    let mut parameter_line = 1;
    for p in 0..patches.patch_count() {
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
        let lines = parameter_lines(&(fields.join(",") + ";"));
        let entry = 2 * p + 1;
        for line in &lines {
            parameters.push_str(&format!("{line:<64}{entry:>8}P{parameter_line:>7}\n"));
            parameter_line += 1;
        }
        let first_line = parameter_line - lines.len();
        directory.push_str(&format!(
            "{:>8}{first_line:>8}{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}D{:>7}\n",
            128, 0, 0, 0, 0, 0, 0, "00000000", entry
        ));
        directory.push_str(&format!(
            "{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}D{:>7}\n",
            128,
            0,
            0,
            lines.len(),
            0,
            "",
            "",
            format!("PATCH{p}").chars().take(8).collect::<String>(),
            0,
            entry + 1
        ));
    }
    out.push_str(&directory);
    out.push_str(&parameters);
    out.push_str(&format!(
        "{:<72}T{:>7}\n",
        format!("S{:>7}G{:>7}D{:>7}P{:>7}", start.len(), global_lines.len(), 2 * patches.patch_count(), parameter_line - 1),
        1
    ));
    out
}

/// Writes the IGES file of a surface, atomically.
pub fn write_iges(surface: &Surface, path: &Path) -> MeshResult<()> {
    super::ensure_finite_nets(surface.patches(), path)?;

    let name: String = path.file_stem().and_then(|s| s.to_str()).unwrap_or("g1cc").chars().filter(|c| c.is_ascii_alphanumeric()).collect();
    let text = iges_text(surface, if name.is_empty() { "g1cc" } else { &name });
    write_atomically(path, |out: &mut dyn Write| out.write_all(text.as_bytes()))
}
