//! Tessellations as OBJ (positions, normals, faces `v//vn`), binary little-endian PLY
//! (positions, normals, and per-vertex `gauss`, `mean`, `patch`, `u`, `v` properties) and
//! binary STL (triangles with the mean of their vertices' exact normals).

use std::io::Write;
use std::path::Path;

use crate::mesh::io::write_atomically;
use crate::mesh::{MeshError, MeshResult};
use crate::patches::Tessellation;

/// Writes a tessellation to `path` in the format its extension names (checked finite first).
pub fn write_tessellation(tessellation: &Tessellation, path: &Path) -> MeshResult<()> {
    let extension = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let precision = if matches!(extension.as_deref(), Some("stl") | Some("glb")) { super::Precision::Single } else { super::Precision::Double };
    super::ensure_finite_tessellation(tessellation, path, precision)?;

    match extension.as_deref() {
        Some("obj") => write_atomically(path, |out| write_obj(tessellation, out)),
        Some("ply") => write_atomically(path, |out| write_ply(tessellation, out)),
        Some("stl") => write_atomically(path, |out| write_stl(tessellation, out)),
        Some("glb") => super::gltf::write_glb(tessellation, path),
        _ => Err(super::refused(
            path,
            MeshError::UnknownFormat {
                what: "a tessellation",
                extension: extension.unwrap_or_default(),
                accepted: ".obj, .ply, .stl, .glb",
            },
        )),
    }
}

fn write_obj(t: &Tessellation, out: &mut dyn Write) -> std::io::Result<()> {
    writeln!(out, "# g1cc tessellation: {} vertices, {} triangles", t.positions.len(), t.triangles.len())?;
    for p in &t.positions {
        writeln!(out, "v {} {} {}", p[0], p[1], p[2])?;
    }
    for n in &t.normals {
        writeln!(out, "vn {} {} {}", n[0], n[1], n[2])?;
    }
    for tri in &t.triangles {
        let [a, b, c] = tri.map(|i| i as u64 + 1);
        writeln!(out, "f {a}//{a} {b}//{b} {c}//{c}")?;
    }
    Ok(())
}

fn write_ply(t: &Tessellation, out: &mut dyn Write) -> std::io::Result<()> {
    write!(
        out,
        "ply\nformat binary_little_endian 1.0\ncomment g1cc tessellation\nelement vertex {}\n\
         property double x\nproperty double y\nproperty double z\nproperty double nx\nproperty double ny\n\
         property double nz\nproperty double gauss\nproperty double mean\nproperty int patch\n\
         property double u\nproperty double v\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
        t.positions.len(),
        t.triangles.len()
    )?;
    for k in 0..t.positions.len() {
        for x in t.positions[k].iter().chain(&t.normals[k]).chain([&t.gauss[k], &t.mean[k]]) {
            out.write_all(&x.to_le_bytes())?;
        }
        out.write_all(&(t.patch_ids[k] as i32).to_le_bytes())?;
        out.write_all(&t.uv[k][0].to_le_bytes())?;
        out.write_all(&t.uv[k][1].to_le_bytes())?;
    }
    for tri in &t.triangles {
        out.write_all(&[3u8])?;
        for &i in tri {
            out.write_all(&(i as i32).to_le_bytes())?;
        }
    }
    Ok(())
}

fn write_stl(t: &Tessellation, out: &mut dyn Write) -> std::io::Result<()> {
    let mut header = [0u8; 80];
    let title = b"g1cc tessellation";
    header[..title.len()].copy_from_slice(title);
    out.write_all(&header)?;
    out.write_all(&(t.triangles.len() as u32).to_le_bytes())?;
    for tri in &t.triangles {
        let n: [f64; 3] = std::array::from_fn(|c| tri.iter().map(|&i| t.normals[i as usize][c]).sum::<f64>());
        let length = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt().max(f64::MIN_POSITIVE);
        for c in 0..3 {
            out.write_all(&((n[c] / length) as f32).to_le_bytes())?;
        }
        for &i in tri {
            for &x in &t.positions[i as usize] {
                out.write_all(&(x as f32).to_le_bytes())?;
            }
        }
        out.write_all(&[0, 0])?;
    }
    Ok(())
}
