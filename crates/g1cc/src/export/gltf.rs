//! glTF 2.0 binary (`.glb`): the tessellation as one triangle mesh with `POSITION`, `NORMAL`
//! (the exact normals; where the parametrisation degenerates and there is none, the mean of the
//! adjacent triangles' normals) and the custom attributes `_GAUSS`, `_MEAN`, `_PATCH` (float
//! scalars), indices as unsigned ints. Conventions: `docs/formats.md`.

use std::io::Write;
use std::path::Path;

use crate::mesh::io::write_atomically;
use crate::mesh::MeshResult;
use crate::patches::Tessellation;

fn push_f32(buffer: &mut Vec<u8>, x: f64) {
    buffer.extend_from_slice(&(x as f32).to_le_bytes());
}

/// Unit normals for every vertex, in single precision.
fn vertex_normals(t: &Tessellation) -> Vec<[f32; 3]> {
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
    t.normals
        .iter()
        .zip(&fallback)
        .map(|(exact, fallback)| {
            let use_exact = exact.iter().map(|x| x * x).sum::<f64>() > 0.25;
            let n = if use_exact { *exact } else { *fallback };
            let length = n.iter().map(|x| x * x).sum::<f64>().sqrt();
            if length > 0.0 { n.map(|x| (x / length) as f32) } else { [0.0, 0.0, 1.0] }
        })
        .collect()
}

pub fn glb_bytes(t: &Tessellation) -> Vec<u8> {
    let count = t.positions.len();
    let mut binary = Vec::with_capacity(count * 36 + t.triangles.len() * 12);
    let mut min = [f64::INFINITY; 3];
    let mut max = [f64::NEG_INFINITY; 3];
    for p in &t.positions {
        for k in 0..3 {
            let x = p[k] as f32 as f64;
            min[k] = min[k].min(x);
            max[k] = max[k].max(x);
            push_f32(&mut binary, p[k]);
        }
    }
    let normals_at = binary.len();
    for n in vertex_normals(t) {
        for x in n {
            binary.extend_from_slice(&x.to_le_bytes());
        }
    }
    let scalars_at = binary.len();
    for values in [&t.gauss, &t.mean] {
        for &x in values.iter() {
            push_f32(&mut binary, if x.is_finite() { x } else { 0.0 });
        }
    }
    for &p in &t.patch_ids {
        push_f32(&mut binary, p as f64);
    }
    let indices_at = binary.len();
    for tri in &t.triangles {
        for &i in tri {
            binary.extend_from_slice(&i.to_le_bytes());
        }
    }
    let total = binary.len();
    let view = |offset: usize, length: usize, target: u32| {
        format!("{{\"buffer\":0,\"byteOffset\":{offset},\"byteLength\":{length},\"target\":{target}}}")
    };
    let scalar_bytes = 4 * count;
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
    while binary.len() % 4 != 0 {
        binary.push(0);
    }
    let length = 12 + 8 + json.len() + 8 + binary.len();
    let mut out = Vec::with_capacity(length);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(length as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    out.extend_from_slice(&(binary.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&binary);
    out
}

pub fn write_glb(t: &Tessellation, path: &Path) -> MeshResult<()> {
    super::ensure_finite_tessellation(t, path, super::Precision::Single)?;

    let bytes = glb_bytes(t);
    write_atomically(path, |out: &mut dyn Write| out.write_all(&bytes))
}
