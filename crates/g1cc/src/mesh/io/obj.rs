//! Wavefront OBJ: `v` and `f` (with `v`, `v/vt`, `v//vn`, `v/vt/vn` and negative indices),
//! OpenSubdiv `t` tag lines; texture, normal, grouping and material statements are ignored.
//!
//! The tags `crease`, `corner`, `hole` and `interpolateboundary` become the mesh's
//! [`Features`], read as OpenSubdiv's own OBJ reader reads them: a crease lists vertex pairs
//! with one sharpness for all or one per pair, a corner lists vertices likewise, a hole lists
//! faces (0-based ids throughout). `creasemethod normal` is the rule g1cc applies. Every other
//! tag is kept in `tags`, so that a build can say it is not applied.

use std::io::{BufRead, Write};
use std::path::Path;

use super::{parse_f64, parse_i64, show, strip_line_end, tokens, FeatureLines, ParsedMesh};
use crate::mesh::error::{MeshError, MeshResult};
use crate::mesh::features::{checked_sharpness, BoundaryInterpolation, Corner, Crease, Features};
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
    let mut feature_lines = FeatureLines::default();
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
            b"t" => {
                let tag = parse_tag(words).map_err(|m| error(number, m))?;
                if !apply_tag(&tag, &mut polygons.features, &mut feature_lines, number as u32).map_err(|m| error(number, m))? {
                    polygons.tags.push(tag);
                }
            }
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
    Ok(ParsedMesh { polygons, vertex_lines: Some(vertex_lines), face_lines: Some(face_lines), feature_lines: Some(feature_lines) })
}

/// Adds what `tag` says to `features` and returns true, or returns false for a tag g1cc does not
/// apply. The error says what is wrong with a tag it applies.
fn apply_tag(tag: &Tag, features: &mut Features, lines: &mut FeatureLines, line: u32) -> Result<bool, String> {
    let name = tag.name.as_str();
    // One sharpness for every element, or one each.
    let sharpness_of = |count: usize| -> Result<Vec<f32>, String> {
        let values = match tag.floats.len() {
            1 => vec![tag.floats[0]; count],
            n if n == count => tag.floats.clone(),
            n => return Err(format!("tag '{name}' has {count} elements but {n} sharpness values (give 1, or 1 per element)")),
        };
        values.into_iter().map(|x| checked_sharpness(x).map_err(|m| format!("tag '{name}': {m}"))).collect()
    };
    let index = |i: i64, what: &str| -> Result<u32, String> {
        u32::try_from(i).map_err(|_| format!("tag '{name}': {what} {i} is not a valid 0-based id"))
    };
    match name {
        "crease" => {
            if tag.ints.is_empty() || tag.ints.len() % 2 != 0 {
                return Err(format!("tag 'crease' needs vertex pairs, found {} vertex ids", tag.ints.len()));
            }
            let sharpness = sharpness_of(tag.ints.len() / 2)?;
            for (pair, s) in tag.ints.chunks_exact(2).zip(sharpness) {
                features.creases.push(Crease { vertices: [index(pair[0], "vertex")?, index(pair[1], "vertex")?], sharpness: s });
                lines.creases.push(line);
            }
        }
        "corner" => {
            if tag.ints.is_empty() {
                return Err("tag 'corner' lists no vertex".into());
            }
            let sharpness = sharpness_of(tag.ints.len())?;
            for (&v, s) in tag.ints.iter().zip(sharpness) {
                features.corners.push(Corner { vertex: index(v, "vertex")?, sharpness: s });
                lines.corners.push(line);
            }
        }
        "hole" => {
            for &f in &tag.ints {
                features.holes.push(index(f, "face")?);
                lines.holes.push(line);
            }
        }
        "interpolateboundary" => {
            let [mode] = tag.ints[..] else {
                return Err(format!("tag 'interpolateboundary' needs 1 integer, found {}", tag.ints.len()));
            };
            features.boundary = Some(BoundaryInterpolation::from_tag(mode).ok_or_else(|| match mode {
                0 => "interpolateboundary 0 (boundary faces left out of the surface) is not supported: use 1 (edges and corners \
                      sharp) or 2 (edges only)"
                    .to_string(),
                m => format!("interpolateboundary {m} is not a mode (1: edges and corners, 2: edges only)"),
            })?);
        }
        "creasemethod" if tag.strings == ["normal"] => {}
        _ => return Ok(false),
    }
    Ok(true)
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

/// Writes `polygons` as OBJ, with its features as `t` tag lines.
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
    let features = &polygons.features;
    if let Some(boundary) = features.boundary {
        writeln!(out, "t interpolateboundary 1/0/0 {}", boundary.tag())?;
    }
    for crease in &features.creases {
        writeln!(out, "t crease 2/1/0 {} {} {}", crease.vertices[0], crease.vertices[1], crease.sharpness)?;
    }
    for corner in &features.corners {
        writeln!(out, "t corner 1/1/0 {} {}", corner.vertex, corner.sharpness)?;
    }
    for hole in &features.holes {
        writeln!(out, "t hole 1/0/0 {hole}")?;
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
