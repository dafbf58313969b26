//! glTF 2.0 binary (`.glb`): the tessellation as one triangle mesh with `POSITION`, `NORMAL`
//! (the exact normals; where the parametrisation degenerates and there is none, the mean of the
//! adjacent triangles' normals) and the custom attributes `_GAUSS`, `_MEAN`, `_PATCH` (float
//! scalars), indices as unsigned ints. Conventions: `docs/formats.md`.

use std::io::Write;
use std::path::Path;

use crate::mesh::io::write_atomically;
use crate::mesh::MeshResult;
use crate::patches::Tessellation;

/// Unit normals in single precision, vertex by vertex: the exact normal, or where there is none
/// (`fallback` given, see [`fallback_normals`]) the mean of the adjacent triangles' normals.
fn vertex_normal(exact: [f64; 3], fallback: Option<&[f64; 3]>) -> [f32; 3] {
    let use_exact = exact.iter().map(|x| x * x).sum::<f64>() > 0.25;
    let n = match fallback {
        Some(fallback) if !use_exact => *fallback,
        _ => exact,
    };
    let length = n.iter().map(|x| x * x).sum::<f64>().sqrt();
    if length > 0.0 { n.map(|x| (x / length) as f32) } else { [0.0, 0.0, 1.0] }
}

/// The sums of the adjacent triangles' normals at every vertex, made only when some exact normal
/// is missing (24 bytes a sample that the usual tessellation does not need).
fn fallback_normals(t: &Tessellation) -> Option<Vec<[f64; 3]>> {
    if t.normals.iter().all(|n| n.iter().map(|x| x * x).sum::<f64>() > 0.25) {
        return None;
    }
    let mut fallback = vec![[0.0f64; 3]; t.positions.len()];
    for tri in &t.triangles {
        let [a, b, c] = tri.map(|i| t.positions[i as usize]);
        let (u, v) = ([b[0] - a[0], b[1] - a[1], b[2] - a[2]], [c[0] - a[0], c[1] - a[1], c[2] - a[2]]);
        let n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
        for &i in tri {
            for k in 0..3 {
                fallback[i as usize][k] += n[k];
            }
        }
    }
    Some(fallback)
}

/// Writes the GLB of a tessellation to `out` as it goes: the layout follows from the counts,
/// so the JSON chunk is written first and the arrays are then converted sample by sample.
pub fn write_glb_to(t: &Tessellation, out: &mut dyn Write) -> std::io::Result<()> {
    let count = t.positions.len();
    let mut min = [f64::INFINITY; 3];
    let mut max = [f64::NEG_INFINITY; 3];
    for p in &t.positions {
        for k in 0..3 {
            let x = p[k] as f32 as f64;
            min[k] = min[k].min(x);
            max[k] = max[k].max(x);
        }
    }
    let (normals_at, scalars_at) = (12 * count, 24 * count);
    let scalar_bytes = 4 * count;
    let indices_at = scalars_at + 3 * scalar_bytes;
    let total = indices_at + 12 * t.triangles.len();
    let view = |offset: usize, length: usize, target: u32| {
        format!("{{\"buffer\":0,\"byteOffset\":{offset},\"byteLength\":{length},\"target\":{target}}}")
    };
    let views = [
        view(0, 12 * count, 34962),
        view(normals_at, 12 * count, 34962),
        view(scalars_at, scalar_bytes, 34962),
        view(scalars_at + scalar_bytes, scalar_bytes, 34962),
        view(scalars_at + 2 * scalar_bytes, scalar_bytes, 34962),
        view(indices_at, total - indices_at, 34963),
    ];
    let f = |x: f64| format!("{x:?}");
    let accessors = [
        format!(
            "{{\"bufferView\":0,\"componentType\":5126,\"count\":{count},\"type\":\"VEC3\",\"min\":[{},{},{}],\"max\":[{},{},{}]}}",
            f(min[0]), f(min[1]), f(min[2]), f(max[0]), f(max[1]), f(max[2])
        ),
        format!("{{\"bufferView\":1,\"componentType\":5126,\"count\":{count},\"type\":\"VEC3\"}}"),
        format!("{{\"bufferView\":2,\"componentType\":5126,\"count\":{count},\"type\":\"SCALAR\"}}"),
        format!("{{\"bufferView\":3,\"componentType\":5126,\"count\":{count},\"type\":\"SCALAR\"}}"),
        format!("{{\"bufferView\":4,\"componentType\":5126,\"count\":{count},\"type\":\"SCALAR\"}}"),
        format!("{{\"bufferView\":5,\"componentType\":5125,\"count\":{},\"type\":\"SCALAR\"}}", 3 * t.triangles.len()),
    ];
    let json = format!(
        "{{\"asset\":{{\"version\":\"2.0\",\"generator\":\"g1cc\"}},\"scene\":0,\"scenes\":[{{\"nodes\":[0]}}],\
         \"nodes\":[{{\"mesh\":0,\"name\":\"g1cc surface\"}}],\"meshes\":[{{\"name\":\"tessellation\",\"primitives\":[{{\
         \"attributes\":{{\"POSITION\":0,\"NORMAL\":1,\"_GAUSS\":2,\"_MEAN\":3,\"_PATCH\":4}},\"indices\":5,\"mode\":4}}]}}],\
         \"buffers\":[{{\"byteLength\":{total}}}],\"bufferViews\":[{}],\"accessors\":[{}]}}",
        views.join(","),
        accessors.join(",")
    );
    let mut json = json.into_bytes();
    while json.len() % 4 != 0 {
        json.push(b' ');
    }
    let binary_length = total.next_multiple_of(4); // already a multiple: every item is 4 bytes
    let length = 12 + 8 + json.len() + 8 + binary_length;
    out.write_all(b"glTF")?;
    out.write_all(&2u32.to_le_bytes())?;
    out.write_all(&(length as u32).to_le_bytes())?;
    out.write_all(&(json.len() as u32).to_le_bytes())?;
    out.write_all(b"JSON")?;
    out.write_all(&json)?;
    out.write_all(&(binary_length as u32).to_le_bytes())?;
    out.write_all(b"BIN\0")?;
    let f32_bytes = |x: f64| (x as f32).to_le_bytes();
    for p in &t.positions {
        for x in p {
            out.write_all(&f32_bytes(*x))?;
        }
    }
    let fallback = fallback_normals(t);
    for (k, &exact) in t.normals.iter().enumerate() {
        for x in vertex_normal(exact, fallback.as_ref().map(|f| &f[k])) {
            out.write_all(&x.to_le_bytes())?;
        }
    }
    for values in [&t.gauss, &t.mean] {
        for &x in values.iter() {
            out.write_all(&f32_bytes(if x.is_finite() { x } else { 0.0 }))?;
        }
    }
    for &p in &t.patch_ids {
        out.write_all(&f32_bytes(p as f64))?;
    }
    for tri in &t.triangles {
        for &i in tri {
            out.write_all(&i.to_le_bytes())?;
        }
    }
    Ok(())
}

/// Writes a tessellation to `path` as binary glTF (single precision; checked to fit it first).
pub fn write_glb(t: &Tessellation, path: &Path) -> MeshResult<()> {
    super::ensure_finite_tessellation(t, path, super::Precision::Single)?;
    write_atomically(path, |out: &mut dyn Write| write_glb_to(t, out))
}
