//! ASCII Object File Format: `[C][N][ST]OFF`, counts `V F E`, one vertex per record (extra
//! per-vertex values such as colours ignored), faces `k i_1 … i_k` (a trailing colour ignored),
//! 0-based indices, `#` comments.
//!
//! Sharp edges, as some research codes write them: when records follow the faces, the header's
//! third count is the number of sharp edges and each record is `v1 v2` (0-based), an infinitely
//! sharp crease. Written back the same way; a plain OFF (nothing after the faces, the third
//! count ignored) reads as before.

use std::io::Write;
use std::path::Path;

use super::{lines, parse_f64, parse_i64, show, tokens, FeatureLines, ParsedMesh};
use crate::mesh::error::{MeshError, MeshResult};
use crate::mesh::features::{Crease, INFINITELY_SHARP};
use crate::mesh::polygon_mesh::PolygonMesh;

/// Parses an OFF file's bytes (`path` names it in errors).
pub fn parse(bytes: &[u8], path: &Path) -> MeshResult<ParsedMesh> {
    let error = |line: usize, message: String| MeshError::Parse { path: path.to_path_buf(), line, message };
    // Records are line-based; a record's trailing values (colours) are skipped.
    let mut records = lines(bytes).filter_map(|(number, raw)| {
        let line = memchr::memchr(b'#', raw).map_or(raw, |i| &raw[..i]);
        let words: Vec<&[u8]> = tokens(line).collect();
        (!words.is_empty()).then_some((number, words))
    });
    let Some((header_line, mut header)) = records.next() else {
        return Err(MeshError::Empty { path: path.to_path_buf(), message: "the file is empty".into() });
    };
    let keyword = header[0];
    let known = [&b"OFF"[..], b"COFF", b"NOFF", b"CNOFF", b"STOFF", b"STCOFF", b"STNOFF", b"STCNOFF"];
    if !known.contains(&keyword) {
        return Err(error(header_line, format!("expected the OFF header, found '{}'", show(keyword))));
    }
    if header.get(1) == Some(&&b"BINARY"[..]) {
        return Err(error(header_line, "binary OFF is not supported; convert it to ASCII OFF, OBJ or PLY".into()));
    }
    let (counts_line, counts) = if header.len() > 1 {
        (header_line, header.split_off(1))
    } else {
        records.next().ok_or_else(|| error(header_line, "missing the vertex and face counts".into()))?
    };
    let count = |k: usize, what: &str| -> MeshResult<usize> {
        let word = counts.get(k).ok_or_else(|| error(counts_line, format!("missing the {what} count")))?;
        parse_i64(word)
            .filter(|&n| n >= 0 && n < u32::MAX as i64)
            .map(|n| n as usize)
            .ok_or_else(|| error(counts_line, format!("{what} count '{}' is not a non-negative integer", show(word))))
    };
    let (vertex_count, face_count) = (count(0, "vertex")?, count(1, "face")?);
    let capacity = bytes.len() / 8;

    let mut polygons = PolygonMesh { face_offsets: vec![0], ..Default::default() };
    polygons.positions.reserve(vertex_count.min(capacity));
    let mut vertex_lines = Vec::with_capacity(vertex_count.min(capacity));
    let mut last_line = counts_line;
    for k in 0..vertex_count {
        let (number, words) = records
            .next()
            .ok_or_else(|| error(last_line, format!("the file ends after {k} of {vertex_count} vertices")))?;
        last_line = number;
        if words.len() < 3 {
            return Err(error(number, format!("a vertex needs 3 coordinates, found {}", words.len())));
        }
        let mut xyz = [0.0; 3];
        for (c, word) in words.iter().enumerate() {
            let value = parse_f64(word)
                .ok_or_else(|| error(number, format!("vertex value '{}' is not a number", show(word))))?;
            if c < 3 {
                xyz[c] = value;
            }
        }
        polygons.positions.push(xyz);
        vertex_lines.push(number as u32);
    }
    let mut face_lines = Vec::with_capacity(face_count.min(capacity));
    for k in 0..face_count {
        let (number, words) =
            records.next().ok_or_else(|| error(last_line, format!("the file ends after {k} of {face_count} faces")))?;
        last_line = number;
        let size = parse_i64(words[0])
            .filter(|&n| n >= 0)
            .ok_or_else(|| error(number, format!("face size '{}' is not a non-negative integer", show(words[0]))))?
            as usize;
        if size < 3 {
            return Err(error(number, format!("a face needs at least 3 vertices, found {size}")));
        }
        if words.len() < 1 + size {
            return Err(error(number, format!("the face announces {size} vertices but lists {}", words.len() - 1)));
        }
        for word in &words[1..=size] {
            let index = parse_i64(word)
                .ok_or_else(|| error(number, format!("face index '{}' is not an integer", show(word))))?;
            if index < 0 || index >= vertex_count as i64 {
                return Err(error(
                    number,
                    format!("face index {index} is out of range (the file has {vertex_count} vertices, 0-based)"),
                ));
            }
            polygons.face_vertices.push(index as u32);
        }
        polygons.face_offsets.push(polygons.face_vertices.len() as u32);
        face_lines.push(number as u32);
    }
    let mut feature_lines = FeatureLines::default();
    let rest: Vec<(usize, Vec<&[u8]>)> = records.collect();
    if let Some((first, _)) = rest.first() {
        let sharp_edges = counts.get(2).and_then(|w| parse_i64(w)).filter(|&n| n > 0).ok_or_else(|| {
            error(*first, "unexpected data after the last face (sharp edges need their count as the header's third number)".into())
        })? as usize;
        if rest.len() != sharp_edges {
            return Err(error(*first, format!("the header announces {sharp_edges} sharp edges but {} records follow the faces", rest.len())));
        }
        for (number, words) in &rest {
            let pair: Option<Vec<u32>> = words.iter().map(|w| parse_i64(w).and_then(|i| u32::try_from(i).ok())).collect();
            let Some(&[a, b]) = pair.as_deref() else {
                return Err(error(*number, "a sharp edge is two 0-based vertex ids 'v1 v2'".into()));
            };
            polygons.features.creases.push(Crease { vertices: [a, b], sharpness: INFINITELY_SHARP });
            feature_lines.creases.push(*number as u32);
        }
    }
    Ok(ParsedMesh { polygons, vertex_lines: Some(vertex_lines), face_lines: Some(face_lines), feature_lines: Some(feature_lines) })
}

/// Writes `polygons` as OFF.
pub fn write(polygons: &PolygonMesh, out: &mut dyn Write) -> std::io::Result<()> {
    // Only infinitely sharp creases have an OFF form.
    let sharp: Vec<&Crease> = polygons.features.creases.iter().filter(|c| c.sharpness >= INFINITELY_SHARP).collect();
    writeln!(out, "OFF")?;
    writeln!(out, "{} {} {}", polygons.vertex_count(), polygons.face_count(), sharp.len())?;
    for p in &polygons.positions {
        writeln!(out, "{} {} {}", p[0], p[1], p[2])?;
    }
    for face in polygons.faces() {
        write!(out, "{}", face.len())?;
        for &v in face {
            write!(out, " {v}")?;
        }
        out.write_all(b"\n")?;
    }
    for crease in sharp {
        writeln!(out, "{} {}", crease.vertices[0], crease.vertices[1])?;
    }
    Ok(())
}
