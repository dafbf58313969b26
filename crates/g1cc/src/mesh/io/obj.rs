//! Wavefront OBJ: `v` and `f` (with `v`, `v/vt`, `v//vn`, `v/vt/vn` and negative indices),
//! OpenSubdiv `t` tag lines; texture, normal, grouping and material statements are ignored.

use std::io::{BufRead, Write};
use std::path::Path;

use super::{parse_f64, parse_i64, show, strip_line_end, tokens, ParsedMesh};
use crate::mesh::error::{MeshError, MeshResult};
use crate::mesh::polygon_mesh::{PolygonMesh, Tag};

/// OBJ statements that carry nothing g1cc uses (texture and normal data, grouping, materials,
/// free-form geometry, display attributes).
const IGNORED: &[&[u8]] = &[
    b"vt", b"vn", b"vp", b"g", b"o", b"s", b"mg", b"mtllib", b"usemtl", b"l", b"p", b"cstype", b"deg", b"bmat",
    b"step", b"curv", b"curv2", b"surf", b"parm", b"trim", b"hole", b"scrv", b"sp", b"end", b"con", b"bevel",
    b"c_interp", b"d_interp", b"lod", b"maplib", b"usemap", b"shadow_obj", b"trace_obj", b"ctech", b"stech",
    b"call", b"csh",
];

/// Parses OBJ text streamed from `input` (a file is never held in memory whole).
pub fn parse(mut input: impl BufRead, path: &Path) -> MeshResult<ParsedMesh> {
    let error = |line: usize, message: String| MeshError::Parse { path: path.to_path_buf(), line, message };
    let mut polygons = PolygonMesh { face_offsets: vec![0], ..Default::default() };
    let mut vertex_lines = Vec::new();
    let mut face_lines = Vec::new();
    let mut number = 0;
    let mut buffer = Vec::new();
    // One logical line: physical lines ending in `\` continue on the next (as OBJ allows); it
    // is reported at the number of its first physical line.
    let mut logical = Vec::new();
    let mut physical = 0;
    loop {
        buffer.clear();
        let read = input.read_until(b'\n', &mut buffer).map_err(|source| MeshError::Io { path: path.to_path_buf(), source })?;
        if read == 0 && logical.is_empty() {
            break;
        }
        if read > 0 {
            physical += 1;
            let mut piece = strip_line_end(&buffer);
            if physical == 1 {
                // A UTF-8 byte-order mark, as some Windows editors write.
                piece = piece.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(piece);
            }
            if logical.is_empty() {
                number = physical;
            }
            if let Some(head) = piece.strip_suffix(b"\\") {
                logical.extend_from_slice(head);
                logical.push(b' ');
                continue;
            }
            logical.extend_from_slice(piece);
        }
        // A complete logical line (or, at the end of the file, one its last line continued).
        let raw = std::mem::take(&mut logical);
        let raw = raw.as_slice();
        let line = match memchr::memchr(b'#', raw) {
            Some(i) => &raw[..i],
            None => raw,
        };
        let mut words = tokens(line);
        let Some(keyword) = words.next() else { continue };
        match keyword {
            b"v" => {
                let mut xyz = [0.0; 3];
                let mut count = 0;
                for word in words {
                    let value = parse_f64(word)
                        .ok_or_else(|| error(number, format!("vertex coordinate '{}' is not a number", show(word))))?;
                    if count < 3 {
                        xyz[count] = value;
                    }
                    count += 1;
                }
                if count < 3 {
                    return Err(error(number, format!("a vertex needs 3 coordinates, found {count}")));
                }
                polygons.positions.push(xyz);
                vertex_lines.push(number as u32);
            }
            b"f" => {
                let start = polygons.face_vertices.len();
                let vertex_count = polygons.positions.len() as i64;
                for word in words {
                    let index_text = word.split(|&b| b == b'/').next().unwrap_or(word);
                    let index = parse_i64(index_text)
                        .ok_or_else(|| error(number, format!("face index '{}' is not an integer", show(word))))?;
                    let resolved = match index {
                        0 => return Err(error(number, "face index 0 is invalid (OBJ indices start at 1)".into())),
                        i if i > 0 => i - 1,
                        i => vertex_count + i,
                    };
                    if resolved < 0 {
                        return Err(error(
                            number,
                            format!("relative face index {index} points before the first vertex ({vertex_count} defined so far)"),
                        ));
                    }
                    if resolved >= u32::MAX as i64 {
                        return Err(error(number, format!("face index {index} is too large")));
                    }
                    polygons.face_vertices.push(resolved as u32);
                }
                let size = polygons.face_vertices.len() - start;
                if size < 3 {
                    return Err(error(number, format!("a face needs at least 3 vertices, found {size}")));
                }
                polygons.face_offsets.push(polygons.face_vertices.len() as u32);
                face_lines.push(number as u32);
            }
            b"t" => polygons.tags.push(parse_tag(words).map_err(|m| error(number, m))?),
            other if IGNORED.contains(&other) => {}
            other => return Err(error(number, format!("unknown OBJ statement '{}'", show(other)))),
        }
    }
    let vertex_count = polygons.positions.len();
    for (f, face) in polygons.faces().enumerate() {
        if let Some(&index) = face.iter().find(|&&v| v as usize >= vertex_count) {
            return Err(error(
                face_lines[f] as usize,
                format!("face index {} is out of range (the file has {vertex_count} vertices)", index as u64 + 1),
            ));
        }
    }
    Ok(ParsedMesh { polygons, vertex_lines: Some(vertex_lines), face_lines: Some(face_lines) })
}

/// `t name nint/nfloat/nstring ints… floats… strings…`
fn parse_tag<'a>(mut words: impl Iterator<Item = &'a [u8]>) -> Result<Tag, String> {
    let name = words.next().ok_or("a tag line needs a name")?;
    let name = std::str::from_utf8(name).map_err(|_| format!("tag name '{}' is not text", show(name)))?.to_string();
    let counts_word = words.next().ok_or_else(|| format!("tag '{name}' needs counts nint/nfloat/nstring"))?;
    let counts: Vec<usize> = counts_word
        .split(|&b| b == b'/')
        .map(|c| std::str::from_utf8(c).ok().and_then(|c| c.parse().ok()))
        .collect::<Option<_>>()
        .filter(|c: &Vec<usize>| c.len() == 3)
        .ok_or_else(|| format!("tag '{name}': counts '{}' are not nint/nfloat/nstring", show(counts_word)))?;
    let rest: Vec<&[u8]> = words.collect();
    if rest.len() != counts[0] + counts[1] + counts[2] {
        return Err(format!(
            "tag '{name}' announces {} values but has {}",
            counts[0] + counts[1] + counts[2],
            rest.len()
        ));
    }
    let ints = rest[..counts[0]]
        .iter()
        .map(|w| parse_i64(w).ok_or_else(|| format!("tag '{name}': '{}' is not an integer", show(w))))
        .collect::<Result<_, _>>()?;
    let floats = rest[counts[0]..counts[0] + counts[1]]
        .iter()
        .map(|w| parse_f64(w).ok_or_else(|| format!("tag '{name}': '{}' is not a number", show(w))))
        .collect::<Result<_, _>>()?;
    let strings = rest[counts[0] + counts[1]..].iter().map(|w| String::from_utf8_lossy(w).into_owned()).collect();
    Ok(Tag { name, ints, floats, strings })
}

pub fn write(polygons: &PolygonMesh, out: &mut dyn Write) -> std::io::Result<()> {
    writeln!(out, "# written by g1cc")?;
    for p in &polygons.positions {
        writeln!(out, "v {} {} {}", p[0], p[1], p[2])?;
    }
    for face in polygons.faces() {
        out.write_all(b"f")?;
        for &v in face {
            write!(out, " {}", v as u64 + 1)?;
        }
        out.write_all(b"\n")?;
    }
    for tag in &polygons.tags {
        write!(out, "t {} {}/{}/{}", tag.name, tag.ints.len(), tag.floats.len(), tag.strings.len())?;
        for i in &tag.ints {
            write!(out, " {i}")?;
        }
        for x in &tag.floats {
            write!(out, " {x}")?;
        }
        for s in &tag.strings {
            write!(out, " {s}")?;
        }
        out.write_all(b"\n")?;
    }
    Ok(())
}
