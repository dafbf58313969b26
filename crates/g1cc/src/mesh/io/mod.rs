//! Mesh readers and writers (OBJ, ASCII OFF, ASCII and binary PLY), chosen by file extension.
//! Readers keep the source line of every vertex and face, so that errors found after parsing
//! (bad indices, non-manifold edges, …) name the line to look at.

pub mod obj;
pub mod off;
pub mod ply;

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use super::error::{MeshError, MeshResult};
use super::polygon_mesh::PolygonMesh;
use super::Mesh;

/// The file formats g1cc reads and writes for polygon meshes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshFormat {
    /// Wavefront OBJ (with OpenSubdiv's `t` tag lines).
    Obj,
    /// Object File Format.
    Off,
    /// Polygon File Format, ASCII or binary.
    Ply,
}

impl MeshFormat {
    /// The format `path`'s extension names (an error naming the file otherwise).
    pub fn from_path(path: &Path) -> MeshResult<Self> {
        let extension = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        match extension.as_deref() {
            Some("obj") => Ok(MeshFormat::Obj),
            Some("off") => Ok(MeshFormat::Off),
            Some("ply") => Ok(MeshFormat::Ply),
            _ => Err(MeshError::Parse {
                path: path.to_path_buf(),
                line: 0,
                message: "unknown mesh format: the name must end in .obj, .off or .ply".into(),
            }),
        }
    }
}

/// A parsed file: the polygons, and the 1-based line of each vertex, face and feature (`None`
/// for binary data).
#[derive(Clone, Debug, Default)]
pub struct ParsedMesh {
    /// The mesh as read (not yet validated).
    pub polygons: PolygonMesh,
    /// The line of each vertex.
    pub vertex_lines: Option<Vec<u32>>,
    /// The line of each face.
    pub face_lines: Option<Vec<u32>>,
    /// The line of each feature.
    pub feature_lines: Option<FeatureLines>,
}

/// The line of each crease, corner and hole of `PolygonMesh::features`, in their order.
#[derive(Clone, Debug, Default)]
pub struct FeatureLines {
    /// The line of each crease.
    pub creases: Vec<u32>,
    /// The line of each corner.
    pub corners: Vec<u32>,
    /// The line of each hole.
    pub holes: Vec<u32>,
}

/// Adds the file, and the line of the face, vertex or feature the error names.
fn locate(error: MeshError, path: &Path, parsed: &ParsedMesh) -> MeshError {
    let line_of = |lines: Option<&Vec<u32>>, id: Option<usize>| -> Option<usize> { Some(*lines?.get(id?)? as usize) };
    let feature_line = match &error {
        MeshError::BadFeature { kind, index, .. } => parsed.feature_lines.as_ref().and_then(|lines| {
            let list = match *kind {
                "crease" => &lines.creases,
                "corner" => &lines.corners,
                _ => &lines.holes,
            };
            line_of(Some(list), Some(*index))
        }),
        _ => None,
    };
    let line = feature_line
        .or_else(|| line_of(parsed.face_lines.as_ref(), error.face()))
        .or_else(|| line_of(parsed.vertex_lines.as_ref(), error.vertex()));
    MeshError::InFile { path: path.to_path_buf(), line, source: Box::new(error) }
}

/// Reads the polygons of a mesh file without building its topology.
pub fn read_polygons(path: &Path) -> MeshResult<ParsedMesh> {
    let format = MeshFormat::from_path(path)?;
    let io_error = |source| MeshError::Io { path: path.to_path_buf(), source };
    if format == MeshFormat::Obj {
        let file = std::fs::File::open(path).map_err(io_error)?;
        return check_not_empty(obj::parse(std::io::BufReader::with_capacity(1 << 20, file), path)?, path);
    }
    let bytes = std::fs::read(path).map_err(io_error)?;
    parse_bytes(&bytes, format, path)
}

/// Parses file contents; `path` is only used in messages.
pub fn parse_bytes(bytes: &[u8], format: MeshFormat, path: &Path) -> MeshResult<ParsedMesh> {
    let parsed = match format {
        MeshFormat::Obj => obj::parse(bytes, path)?,
        MeshFormat::Off => off::parse(bytes, path)?,
        MeshFormat::Ply => ply::parse(bytes, path)?,
    };
    check_not_empty(parsed, path)
}

fn check_not_empty(parsed: ParsedMesh, path: &Path) -> MeshResult<ParsedMesh> {
    if parsed.polygons.face_count() == 0 {
        let what = if parsed.polygons.vertex_count() == 0 { "no vertices and no faces" } else { "no faces" };
        return Err(MeshError::Empty { path: path.to_path_buf(), message: format!("the file has {what}") });
    }
    Ok(parsed)
}

/// Builds and validates the mesh of parsed data, locating errors in the file.
/// With `reorient`, faces of orientable components are flipped into agreement; the number
/// flipped is returned.
pub fn build_mesh(parsed: ParsedMesh, path: &Path, reorient: bool) -> MeshResult<(Mesh, usize)> {
    build_mesh_repaired(parsed, path, reorient, false)
}

/// [`build_mesh`], and with `split_pinches` one vertex per fan at pinch vertices
/// ([`Mesh::new_repaired`]).
pub fn build_mesh_repaired(mut parsed: ParsedMesh, path: &Path, reorient: bool, split_pinches: bool) -> MeshResult<(Mesh, usize)> {
    let polygons = std::mem::take(&mut parsed.polygons);
    Mesh::new_repaired(polygons, reorient, split_pinches).map_err(|e| locate(e, path, &parsed))
}

/// Reads, validates and builds a mesh file; with `reorient`, faces of orientable components
/// are flipped into agreement first. Returns the mesh and the number of faces flipped. Errors
/// name the file and the line of the face or vertex at fault.
///
/// ```
/// use g1cc::mesh::io::{read_mesh, write_polygons};
/// use g1cc::mesh::{primitives, MeshError};
///
/// let path = std::env::temp_dir().join(format!("g1cc-doctest-{}.obj", std::process::id()));
/// write_polygons(&primitives::cube(), &path)?;
/// let (mesh, flipped) = read_mesh(&path, false)?;
/// assert_eq!((mesh.vertex_count(), mesh.face_count(), flipped), (8, 6, 0));
///
/// // A face naming a vertex the file does not have: the error names the file and its line.
/// std::fs::write(&path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n")?;
/// let error = read_mesh(&path, false).unwrap_err();
/// assert!(matches!(error, MeshError::Parse { line: 4, .. }), "{error}");
/// std::fs::remove_file(&path)?;
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn read_mesh(path: &Path, reorient: bool) -> MeshResult<(Mesh, usize)> {
    let parsed = read_polygons(path)?;
    build_mesh(parsed, path, reorient)
}

/// Writes `polygons` in the format of the path's extension, atomically: the data goes to a
/// temporary file in the same folder, renamed over `path` only when complete.
pub fn write_polygons(polygons: &PolygonMesh, path: &Path) -> MeshResult<()> {
    let format = MeshFormat::from_path(path)?;
    write_atomically(path, |out| match format {
        MeshFormat::Obj => obj::write(polygons, out),
        MeshFormat::Off => off::write(polygons, out),
        MeshFormat::Ply => ply::write(polygons, out),
    })
}

/// The prefix of the temporary files [`write_atomically`] makes beside a target: `.g1cc-`, the
/// target's name, a random part, `.tmp`, so that they can be recognised.
const TEMPORARY_PREFIX: &str = ".g1cc-";

/// A temporary file older than this is left from a process that died while writing (a write
/// of the largest files takes seconds), and is removed by the next write of the same target.
const STALE_AFTER: std::time::Duration = std::time::Duration::from_secs(3600);

/// Runs `write` on a buffered temporary file beside `path` and renames it to `path`, so a
/// failure never leaves a truncated file. A symbolic link is written through (its target is
/// replaced, the link kept), and an existing file keeps its permissions (new files get 0644).
/// Errors name `path`.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> MeshResult<()> {
    let write_error = |source| MeshError::Write { path: path.to_path_buf(), source };
    let target = resolve_links(path);
    let folder = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    remove_stale_temporaries(&folder, &name);
    let existing = std::fs::metadata(&target).ok().map(|m| m.permissions());
    let mut builder = tempfile::Builder::new();
    let prefix = format!("{TEMPORARY_PREFIX}{name}.");
    builder.prefix(&prefix).suffix(".tmp");
    // A finished file gets the usual permissions (or those of the file it replaces), not the
    // temporary file's private ones.
    #[cfg(unix)]
    builder.permissions(existing.clone().unwrap_or_else(|| std::os::unix::fs::PermissionsExt::from_mode(0o644)));
    let temporary = builder.tempfile_in(&folder).map_err(write_error)?;
    {
        let mut out = BufWriter::new(temporary.as_file());
        write(&mut out).map_err(write_error)?;
        out.flush().map_err(write_error)?;
    }
    #[cfg(not(unix))]
    if let Some(permissions) = existing {
        let _ = temporary.as_file().set_permissions(permissions);
    }
    temporary.persist(&target).map_err(|e| write_error(e.error))?;
    Ok(())
}

/// `path` with symbolic links followed (up to 40, as the kernel does), so that writing replaces
/// the file a link points at instead of the link; `path` itself when it is not a link.
fn resolve_links(path: &Path) -> PathBuf {
    let mut current = path.to_path_buf();
    for _ in 0..40 {
        match std::fs::read_link(&current) {
            Ok(next) if next.is_absolute() => current = next,
            Ok(next) => current = current.parent().map_or(next.clone(), |folder| folder.join(&next)),
            Err(_) => return current,
        }
    }
    current
}

/// Removes this target's temporary files older than [`STALE_AFTER`] (best effort: a failure
/// to list or remove them changes nothing else).
fn remove_stale_temporaries(folder: &Path, name: &str) {
    let Ok(entries) = std::fs::read_dir(folder) else { return };
    let prefix = format!("{TEMPORARY_PREFIX}{name}.");
    for entry in entries.flatten() {
        let file = entry.file_name().to_string_lossy().into_owned();
        // The Python writers put the target's extension after `.tmp`.
        if !(file.starts_with(&prefix) && file[prefix.len()..].contains(".tmp")) {
            continue;
        }
        let old = entry.metadata().ok().and_then(|m| m.modified().ok()).and_then(|t| t.elapsed().ok()).is_some_and(|age| age > STALE_AFTER);
        if old {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// Splits `bytes` into lines (LF or CRLF), numbered from 1.
pub(crate) fn lines(bytes: &[u8]) -> impl Iterator<Item = (usize, &[u8])> {
    let mut start = 0;
    let mut number = 0;
    std::iter::from_fn(move || {
        if start >= bytes.len() {
            return None;
        }
        let end = memchr::memchr(b'\n', &bytes[start..]).map_or(bytes.len(), |i| start + i);
        let line = strip_line_end(&bytes[start..end]);
        start = end + 1;
        number += 1;
        Some((number, line))
    })
}

/// A line without its `\n` or `\r\n`.
pub(crate) fn strip_line_end(line: &[u8]) -> &[u8] {
    let line = line.strip_suffix(b"\n").unwrap_or(line);
    line.strip_suffix(b"\r").unwrap_or(line)
}

/// Whitespace-separated tokens of one line.
pub(crate) fn tokens(line: &[u8]) -> impl Iterator<Item = &[u8]> {
    line.split(|b| b.is_ascii_whitespace()).filter(|t| !t.is_empty())
}

/// Shows a token in a message, escaping bytes that are not printable text.
pub(crate) fn show(token: &[u8]) -> String {
    let text = String::from_utf8_lossy(&token[..token.len().min(40)]).escape_debug().to_string();
    if token.len() > 40 { format!("{text}…") } else { text }
}

pub(crate) fn parse_f64(token: &[u8]) -> Option<f64> {
    std::str::from_utf8(token).ok()?.parse().ok()
}

pub(crate) fn parse_i64(token: &[u8]) -> Option<i64> {
    std::str::from_utf8(token).ok()?.parse().ok()
}
