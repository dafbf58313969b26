//! Stanford PLY, ASCII and binary (both byte orders): the `x y z` properties of `vertex` and the
//! `vertex_indices` (or `vertex_index`) list of `face`; other elements and properties are
//! skipped. Writes binary little-endian with double coordinates.

use std::io::Write;
use std::path::Path;

use super::{lines, parse_f64, parse_i64, show, tokens, ParsedMesh};
use crate::mesh::error::{MeshError, MeshResult};
use crate::mesh::polygon_mesh::PolygonMesh;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(name: &[u8]) -> Option<Self> {
        Some(match name {
            b"char" | b"int8" => Scalar::I8,
            b"uchar" | b"uint8" => Scalar::U8,
            b"short" | b"int16" => Scalar::I16,
            b"ushort" | b"uint16" => Scalar::U16,
            b"int" | b"int32" => Scalar::I32,
            b"uint" | b"uint32" => Scalar::U32,
            b"float" | b"float32" => Scalar::F32,
            b"double" | b"float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    fn is_integer(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }

    fn read(self, bytes: &[u8], big_endian: bool) -> f64 {
        macro_rules! get {
            ($t:ty, $n:expr) => {{
                let raw: [u8; $n] = bytes[..$n].try_into().unwrap();
                (if big_endian { <$t>::from_be_bytes(raw) } else { <$t>::from_le_bytes(raw) }) as f64
            }};
        }
        match self {
            Scalar::I8 => bytes[0] as i8 as f64,
            Scalar::U8 => bytes[0] as f64,
            Scalar::I16 => get!(i16, 2),
            Scalar::U16 => get!(u16, 2),
            Scalar::I32 => get!(i32, 4),
            Scalar::U32 => get!(u32, 4),
            Scalar::F32 => get!(f32, 4),
            Scalar::F64 => get!(f64, 8),
        }
    }
}

#[derive(Clone, Debug)]
enum PropertyKind {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

#[derive(Clone, Debug)]
struct Property {
    name: Vec<u8>,
    kind: PropertyKind,
}

#[derive(Clone, Debug)]
struct Element {
    name: Vec<u8>,
    count: usize,
    properties: Vec<Property>,
}

#[derive(Clone, Copy, PartialEq)]
enum Encoding {
    Ascii,
    Binary { big_endian: bool },
}

/// Parses a PLY file's bytes, ASCII or binary (`path` names it in errors).
pub fn parse(bytes: &[u8], path: &Path) -> MeshResult<ParsedMesh> {
    let error = |line: usize, message: String| MeshError::Parse { path: path.to_path_buf(), line, message };
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    let mut body_start = None;
    let mut header_lines = 0;
    for (number, line) in lines(bytes) {
        header_lines = number;
        let words: Vec<&[u8]> = tokens(line).collect();
        if number == 1 {
            if words != [b"ply"] {
                return Err(error(1, "not a PLY file: the first line must be 'ply'".into()));
            }
            continue;
        }
        match words.first().copied() {
            None | Some(b"comment") | Some(b"obj_info") => {}
            Some(b"format") => {
                encoding = Some(match words.get(1).copied() {
                    Some(b"ascii") => Encoding::Ascii,
                    Some(b"binary_little_endian") => Encoding::Binary { big_endian: false },
                    Some(b"binary_big_endian") => Encoding::Binary { big_endian: true },
                    _ => return Err(error(number, "unknown PLY format (ascii, binary_little_endian or binary_big_endian)".into())),
                })
            }
            Some(b"element") => {
                let (Some(name), Some(count)) = (words.get(1), words.get(2).and_then(|w| parse_i64(w))) else {
                    return Err(error(number, "an element line needs a name and a count".into()));
                };
                if count < 0 || count >= u32::MAX as i64 {
                    return Err(error(number, format!("element count {count} is out of range")));
                }
                elements.push(Element { name: name.to_vec(), count: count as usize, properties: Vec::new() });
            }
            Some(b"property") => {
                let element = elements.last_mut().ok_or_else(|| error(number, "a property before any element".into()))?;
                let bad_type = |w: &[u8]| error(number, format!("unknown property type '{}'", show(w)));
                let property = if words.get(1) == Some(&&b"list"[..]) {
                    let (Some(c), Some(i), Some(name)) = (words.get(2), words.get(3), words.get(4)) else {
                        return Err(error(number, "a list property needs a count type, an item type and a name".into()));
                    };
                    let count = Scalar::parse(c).ok_or_else(|| bad_type(c))?;
                    let item = Scalar::parse(i).ok_or_else(|| bad_type(i))?;
                    if !count.is_integer() {
                        return Err(error(number, "a list count type must be an integer type".into()));
                    }
                    Property { name: name.to_vec(), kind: PropertyKind::List { count, item } }
                } else {
                    let (Some(t), Some(name)) = (words.get(1), words.get(2)) else {
                        return Err(error(number, "a property needs a type and a name".into()));
                    };
                    Property { name: name.to_vec(), kind: PropertyKind::Scalar(Scalar::parse(t).ok_or_else(|| bad_type(t))?) }
                };
                element.properties.push(property);
            }
            Some(b"end_header") => {
                let offset = line.as_ptr() as usize - bytes.as_ptr() as usize + line.len();
                let rest = &bytes[offset..];
                body_start = Some(offset + if rest.starts_with(b"\r\n") { 2 } else { usize::from(!rest.is_empty()) });
                break;
            }
            Some(other) => return Err(error(number, format!("unknown PLY header line '{}'", show(other)))),
        }
    }
    let body_start = body_start.ok_or_else(|| error(header_lines, "the PLY header has no 'end_header'".into()))?;
    let encoding = encoding.ok_or_else(|| error(header_lines, "the PLY header has no 'format' line".into()))?;

    let vertex_element = elements.iter().position(|e| e.name == b"vertex");
    let face_element = elements.iter().position(|e| e.name == b"face");
    let (Some(vertex_element), Some(face_element)) = (vertex_element, face_element) else {
        return Err(error(header_lines, "a PLY mesh needs 'vertex' and 'face' elements".into()));
    };
    let coordinate = |name: &[u8]| {
        elements[vertex_element]
            .properties
            .iter()
            .position(|p| p.name == name && matches!(p.kind, PropertyKind::Scalar(_)))
            .ok_or_else(|| error(header_lines, format!("the vertex element has no '{}' property", show(name))))
    };
    let xyz = [coordinate(b"x")?, coordinate(b"y")?, coordinate(b"z")?];
    let indices = elements[face_element]
        .properties
        .iter()
        .position(|p| (p.name == b"vertex_indices" || p.name == b"vertex_index") && matches!(p.kind, PropertyKind::List { .. }))
        .ok_or_else(|| error(header_lines, "the face element has no 'vertex_indices' list".into()))?;

    let mut reader = match encoding {
        Encoding::Ascii => Reader::Ascii { records: Box::new(lines(&bytes[body_start..]).map(move |(n, l)| (n + header_lines, l))), words: Vec::new(), line: header_lines },
        Encoding::Binary { big_endian } => Reader::Binary { bytes, position: body_start, big_endian },
    };
    let capacity = bytes.len() / 4;
    let mut polygons = PolygonMesh { face_offsets: vec![0], ..Default::default() };
    let mut vertex_lines = Vec::new();
    let mut face_lines = Vec::new();
    let mut row = Vec::new();
    for (e, element) in elements.iter().enumerate() {
        if e == vertex_element {
            polygons.positions.reserve(element.count.min(capacity));
        }
        if element.properties.is_empty() {
            continue;
        }
        for instance in 0..element.count {
            let line = reader.start_record(path, &element.name, instance)?;
            let mut position = [0.0; 3];
            for (p, property) in element.properties.iter().enumerate() {
                row.clear();
                reader.read_property(&property.kind, &mut row, path, &element.name, instance)?;
                if e == vertex_element {
                    if let Some(c) = xyz.iter().position(|&k| k == p) {
                        position[c] = row[0];
                    }
                } else if e == face_element && p == indices {
                    let at = |message: String| match line {
                        0 => MeshError::Parse { path: path.to_path_buf(), line: 0, message: format!("face {instance}: {message}") },
                        l => error(l as usize, message),
                    };
                    if row.len() < 3 {
                        return Err(at(format!("a face needs at least 3 vertices, found {}", row.len())));
                    }
                    for &index in &row {
                        if index < 0.0 || index >= elements[vertex_element].count as f64 {
                            return Err(at(format!(
                                "face index {index} is out of range (the file has {} vertices, 0-based)",
                                elements[vertex_element].count
                            )));
                        }
                        polygons.face_vertices.push(index as u32);
                    }
                    polygons.face_offsets.push(polygons.face_vertices.len() as u32);
                    face_lines.push(line);
                }
            }
            reader.end_record(path)?;
            if e == vertex_element {
                polygons.positions.push(position);
                vertex_lines.push(line);
            }
        }
    }
    let binary = matches!(encoding, Encoding::Binary { .. });
    Ok(ParsedMesh {
        polygons,
        vertex_lines: (!binary).then_some(vertex_lines),
        face_lines: (!binary).then_some(face_lines),
        feature_lines: None,
    })
}

/// Reads element records one property at a time, from text lines or binary data.
enum Reader<'a> {
    Ascii { records: Box<dyn Iterator<Item = (usize, &'a [u8])> + 'a>, words: Vec<&'a [u8]>, line: usize },
    Binary { bytes: &'a [u8], position: usize, big_endian: bool },
}

impl<'a> Reader<'a> {
    /// Begins the next record; returns its line (0 for binary data).
    fn start_record(&mut self, path: &Path, element: &[u8], instance: usize) -> MeshResult<u32> {
        match self {
            Reader::Ascii { records, words, line } => loop {
                let Some((number, text)) = records.next() else {
                    return Err(MeshError::Parse {
                        path: path.to_path_buf(),
                        line: *line,
                        message: format!("the file ends before {} {instance}", show(element)),
                    });
                };
                *line = number;
                words.clear();
                words.extend(tokens(text));
                words.reverse();
                if !words.is_empty() {
                    return Ok(number as u32);
                }
            },
            Reader::Binary { .. } => Ok(0),
        }
    }

    fn end_record(&mut self, path: &Path) -> MeshResult<()> {
        match self {
            Reader::Ascii { words, line, .. } if !words.is_empty() => Err(MeshError::Parse {
                path: path.to_path_buf(),
                line: *line,
                message: format!("unexpected value '{}' at the end of the record", show(words.last().unwrap())),
            }),
            _ => Ok(()),
        }
    }

    fn scalar(&mut self, scalar: Scalar, path: &Path, element: &[u8], instance: usize) -> MeshResult<f64> {
        match self {
            Reader::Ascii { words, line, .. } => {
                let word = words.pop().ok_or_else(|| MeshError::Parse {
                    path: path.to_path_buf(),
                    line: *line,
                    message: format!("{} {instance} has too few values", show(element)),
                })?;
                let value = if scalar.is_integer() { parse_i64(word).map(|i| i as f64) } else { parse_f64(word) };
                value.ok_or_else(|| MeshError::Parse {
                    path: path.to_path_buf(),
                    line: *line,
                    message: format!("'{}' is not a valid {scalar:?} value", show(word)),
                })
            }
            Reader::Binary { bytes, position, big_endian } => {
                let size = scalar.size();
                if *position + size > bytes.len() {
                    return Err(MeshError::Parse {
                        path: path.to_path_buf(),
                        line: 0,
                        message: format!("the binary data ends inside {} {instance} (byte {position})", show(element)),
                    });
                }
                let value = scalar.read(&bytes[*position..], *big_endian);
                *position += size;
                Ok(value)
            }
        }
    }

    fn read_property(
        &mut self,
        kind: &PropertyKind,
        row: &mut Vec<f64>,
        path: &Path,
        element: &[u8],
        instance: usize,
    ) -> MeshResult<()> {
        match *kind {
            PropertyKind::Scalar(s) => row.push(self.scalar(s, path, element, instance)?),
            PropertyKind::List { count, item } => {
                let n = self.scalar(count, path, element, instance)?;
                if n < 0.0 {
                    return Err(MeshError::Parse {
                        path: path.to_path_buf(),
                        line: self.line(),
                        message: format!("{} {instance}: negative list length {n}", show(element)),
                    });
                }
                for _ in 0..n as usize {
                    row.push(self.scalar(item, path, element, instance)?);
                }
            }
        }
        Ok(())
    }

    fn line(&self) -> usize {
        match self {
            Reader::Ascii { line, .. } => *line,
            Reader::Binary { .. } => 0,
        }
    }
}

/// Writes `polygons` as binary (little-endian, double-precision) PLY.
pub fn write(polygons: &PolygonMesh, out: &mut dyn Write) -> std::io::Result<()> {
    let largest_face = polygons.faces().map(<[u32]>::len).max().unwrap_or(0);
    let count_type = if largest_face <= u8::MAX as usize { "uchar" } else { "int" };
    write!(
        out,
        "ply\nformat binary_little_endian 1.0\ncomment written by g1cc\nelement vertex {}\n\
         property double x\nproperty double y\nproperty double z\nelement face {}\n\
         property list {count_type} int vertex_indices\nend_header\n",
        polygons.vertex_count(),
        polygons.face_count()
    )?;
    for p in &polygons.positions {
        for c in p {
            out.write_all(&c.to_le_bytes())?;
        }
    }
    for face in polygons.faces() {
        if count_type == "uchar" {
            out.write_all(&[face.len() as u8])?;
        } else {
            out.write_all(&(face.len() as i32).to_le_bytes())?;
        }
        for &v in face {
            out.write_all(&(v as i32).to_le_bytes())?;
        }
    }
    Ok(())
}
