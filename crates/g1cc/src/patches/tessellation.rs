//! Tessellation: a k×k grid of samples per patch (vertices repeated along patch edges, so each
//! patch can be coloured and outlined on its own), with exact normals and curvatures from the
//! derivatives, and two triangles per grid cell, counter-clockwise like the patch.

use rayon::prelude::*;

use super::bezier::{BernsteinBasis, BezierPatches};
use super::differential::{curvature, unit_normal};

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Tessellation {
    pub positions: Vec<[f64; 3]>,
    pub normals: Vec<[f64; 3]>,
    pub gauss: Vec<f64>,
    pub mean: Vec<f64>,
    pub patch_ids: Vec<u32>,
    pub uv: Vec<[f64; 2]>,
    pub triangles: Vec<[u32; 3]>,
}

/// Sample `u = a/(k−1)`, `v = b/(k−1)` for a, b in 0..k on every patch (k ≥ 2); vertex
/// `p k² + a k + b` is patch p's sample (a, b).
pub fn tessellate(patches: &BezierPatches, k: usize) -> Tessellation {
    assert!(k >= 2, "a tessellation needs at least 2 samples per side");
    let parameters: Vec<f64> = (0..k).map(|a| a as f64 / (k - 1) as f64).collect();
    let mut bases: Vec<Option<Vec<BernsteinBasis>>> = vec![None; super::bezier::MAX_DEGREE + 1];
    for &d in patches.degrees() {
        bases[d as usize].get_or_insert_with(|| parameters.iter().map(|&t| BernsteinBasis::new(d as usize, t)).collect());
    }
    let per_patch: Vec<_> = (0..patches.patch_count())
        .into_par_iter()
        .with_min_len(64)
        .map(|p| {
            let basis = bases[patches.degree(p)].as_ref().unwrap();
            let mut samples = Vec::with_capacity(k * k);
            for a in 0..k {
                for b in 0..k {
                    let d = patches.evaluate_with(p, &basis[a], &basis[b], 2);
                    let c = curvature(&d);
                    samples.push((d.p, unit_normal(&d), c.gauss, c.mean));
                }
            }
            samples
        })
        .collect();
    let count = patches.patch_count() * k * k;
    let mut out = Tessellation {
        positions: Vec::with_capacity(count),
        normals: Vec::with_capacity(count),
        gauss: Vec::with_capacity(count),
        mean: Vec::with_capacity(count),
        patch_ids: Vec::with_capacity(count),
        uv: Vec::with_capacity(count),
        triangles: Vec::with_capacity(2 * patches.patch_count() * (k - 1) * (k - 1)),
    };
    for (p, samples) in per_patch.into_iter().enumerate() {
        let base = (p * k * k) as u32;
        for (s, (position, normal, gauss, mean)) in samples.into_iter().enumerate() {
            out.positions.push(position);
            out.normals.push(normal);
            out.gauss.push(gauss);
            out.mean.push(mean);
            out.patch_ids.push(p as u32);
            out.uv.push([parameters[s / k], parameters[s % k]]);
        }
        for a in 0..k - 1 {
            for b in 0..k - 1 {
                let at = |a: usize, b: usize| base + (a * k + b) as u32;
                out.triangles.push([at(a, b), at(a + 1, b), at(a + 1, b + 1)]);
                out.triangles.push([at(a, b), at(a + 1, b + 1), at(a, b + 1)]);
            }
        }
    }
    out
}
