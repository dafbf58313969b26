//! The flat binary layout the interactive viewer reads (`python/g1cc/viewer_assets/viewer.js`),
//! little endian: the magic `G1CCVIEW`, then u32 version (1), vertex count V, triangle count T,
//! boundary-line vertex count L, EV count E; then float32 positions (3V), normals (3V), Gauss
//! (V), mean (V), uint32 patch ids (V), float32 (u, v) (2V), uint32 triangle indices (3T), float32
//! patch-boundary segments (3L, two points per segment) and EV points (3E).

use crate::patches::Tessellation;

/// Patch-boundary segments of a tessellation with `k` samples per side (each patch's four sides).
fn boundary_segments(t: &Tessellation, k: usize) -> Vec<[f64; 3]> {
    let mut points = Vec::new();
    for p in 0..t.positions.len() / (k * k) {
        let at = |a: usize, b: usize| t.positions[p * k * k + a * k + b];
        for s in 0..k - 1 {
            for (x, y) in [(at(s, 0), at(s + 1, 0)), (at(s, k - 1), at(s + 1, k - 1)), (at(0, s), at(0, s + 1)), (at(k - 1, s), at(k - 1, s + 1))] {
                points.push(x);
                points.push(y);
            }
        }
    }
    points
}

pub fn viewer_bytes(t: &Tessellation, samples: usize, ev_points: &[[f64; 3]]) -> Vec<u8> {
    let lines = boundary_segments(t, samples);
    let v = t.positions.len();
    let mut out = Vec::with_capacity(32 + v * 48 + t.triangles.len() * 12 + lines.len() * 12);
    out.extend_from_slice(b"G1CCVIEW");
    for n in [1, v, t.triangles.len(), lines.len(), ev_points.len()] {
        out.extend_from_slice(&(n as u32).to_le_bytes());
    }
    let floats = |values: &mut dyn Iterator<Item = f64>, out: &mut Vec<u8>| {
        for x in values {
            out.extend_from_slice(&(if x.is_finite() { x } else { 0.0 } as f32).to_le_bytes());
        }
    };
    floats(&mut t.positions.iter().flatten().copied(), &mut out);
    floats(&mut t.normals.iter().flatten().copied(), &mut out);
    floats(&mut t.gauss.iter().copied(), &mut out);
    floats(&mut t.mean.iter().copied(), &mut out);
    for &p in &t.patch_ids {
        out.extend_from_slice(&p.to_le_bytes());
    }
    floats(&mut t.uv.iter().flatten().copied(), &mut out);
    for &i in t.triangles.iter().flatten() {
        out.extend_from_slice(&i.to_le_bytes());
    }
    floats(&mut lines.iter().flatten().copied(), &mut out);
    floats(&mut ev_points.iter().flatten().copied(), &mut out);
    out
}
