//! G+Smo XML: each patch a `TensorBSpline2` (Bézier knots, its own degree; `<coefs>` one point
//! per line with u fastest, line `i + (d+1) j` = `b_ij`), gathered in a `MultiPatch` with its
//! `interfaces` and `boundary`, and optionally the smoothing matrix S as a `SparseMatrix`
//! (rows: control points patch after patch in that same u-fastest order; columns: mesh
//! vertices) — the G1 spline basis for isogeometric analysis. Conventions: `docs/formats.md`.

use std::io::Write;
use std::path::Path;

use crate::mesh::io::write_atomically;
use crate::mesh::MeshResult;
use crate::patches::Surface;

/// G+Smo's box sides: 1 west (u = 0), 2 east (u = 1), 3 south (v = 0), 4 north (v = 1), from our
/// sides 0 (v = 0), 1 (u = 1), 2 (v = 1), 3 (u = 0).
pub fn gismo_side(side: usize) -> usize {
    [3, 2, 4, 1][side]
}

/// The direction (0: u, 1: v) along side s, and whether the side's parameter is the along one.
fn along(side: usize) -> usize {
    if side % 2 == 0 { 0 } else { 1 }
}

fn real(x: f64) -> String {
    format!("{x:?}")
}

/// Writes the G+Smo XML text of a surface to `out`, patch by patch (S row by row).
pub fn write_gismo_xml_text(surface: &Surface, with_smoothing_matrix: bool, out: &mut dyn std::fmt::Write) -> std::fmt::Result {
    let patches = surface.patches();
    let adjacency = surface.adjacency();
    out.write_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<xml>\n")?;
    let count = patches.patch_count();
    for p in 0..count {
        let d = patches.degree(p);
        let knots = [vec!["0"; d + 1], vec!["1"; d + 1]].concat().join(" ");
        writeln!(out, "<Geometry type=\"TensorBSpline2\" id=\"{p}\">\n<Basis type=\"TensorBSplineBasis2\">")?;
        for direction in 0..2 {
            writeln!(out, "<Basis type=\"BSplineBasis\" index=\"{direction}\"><KnotVector degree=\"{d}\">{knots}</KnotVector></Basis>")?;
        }
        out.write_str("</Basis>\n<coefs geoDim=\"3\">\n")?;
        let net = patches.net(p);
        for j in 0..=d {
            for i in 0..=d {
                let b = net[i * (d + 1) + j];
                writeln!(out, "{} {} {}", real(b[0]), real(b[1]), real(b[2]))?;
            }
        }
        out.write_str("</coefs>\n</Geometry>\n")?;
    }
    writeln!(out, "<MultiPatch parDim=\"2\" id=\"{count}\">\n<patches type=\"id_range\">0 {}</patches>", count.saturating_sub(1))?;
    out.write_str("<interfaces>\n")?;
    for p in 0..count {
        for s in 0..4 {
            let qs = adjacency.neighbor_side[p][s] as usize;
            let Some(q) = adjacency.neighbor[p][s].filter(|&q| (p as u32, s as u8) <= (q, qs as u8)) else { continue };
            // Direction map and orientation of p's (u, v) in q: the along-edge directions map
            // to each other, oriented as `reversed` says; the normal directions map to each
            // other, oriented alike when one side is a u = 0 / v = 0 side and the other a
            // u = 1 / v = 1 side.
            let (pa, qa) = (along(s), along(qs));
            let mut map = [0usize; 2];
            let mut orientation = [true; 2];
            map[pa] = qa;
            map[1 - pa] = 1 - qa;
            orientation[pa] = !adjacency.reversed[p][s];
            let high = |side: usize| side == 1 || side == 2;
            orientation[1 - pa] = high(s) != high(qs);
            writeln!(
                out,
                "{p} {} {q} {} {} {} {} {}",
                gismo_side(s),
                gismo_side(qs),
                map[0],
                map[1],
                u8::from(orientation[0]),
                u8::from(orientation[1])
            )?;
        }
    }
    out.write_str("</interfaces>\n<boundary>\n")?;
    for p in 0..count {
        for s in 0..4 {
            if adjacency.neighbor[p][s].is_none() {
                writeln!(out, "{p} {}", gismo_side(s))?;
            }
        }
    }
    out.write_str("</boundary>\n</MultiPatch>\n")?;
    if with_smoothing_matrix {
        let operator = surface.operator();
        let (indptr, indices, data) = operator.to_csr();
        // Rows of S follow our nets (b_ij at i (d+1) + j); G+Smo's coefs run u fastest.
        writeln!(out, "<SparseMatrix rows=\"{}\" cols=\"{}\" id=\"{}\">", operator.control_point_count(), operator.vertex_count(), count + 1)?;
        for p in 0..count {
            let d = patches.degree(p);
            let base = patches.offsets()[p] as usize;
            for i in 0..=d {
                for j in 0..=d {
                    let (ours, theirs) = (base + i * (d + 1) + j, base + i + (d + 1) * j);
                    for k in indptr[ours] as usize..indptr[ours + 1] as usize {
                        writeln!(out, "{theirs} {} {}", indices[k], real(data[k]))?;
                    }
                }
            }
        }
        out.write_str("</SparseMatrix>\n")?;
    }
    out.write_str("</xml>\n")
}

/// Writes the G+Smo XML multipatch (with S if asked), atomically.
pub fn write_gismo_xml(surface: &Surface, path: &Path, with_smoothing_matrix: bool) -> MeshResult<()> {
    super::ensure_finite_nets(surface.patches(), path)?;

    write_atomically(path, |out: &mut dyn Write| super::stream_text(out, |text| write_gismo_xml_text(surface, with_smoothing_matrix, text)))
}
