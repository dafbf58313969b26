//! Tessellation: a k×k grid of samples per patch (vertices repeated along patch edges, so each
//! patch can be coloured and outlined on its own), with exact normals and curvatures from the
//! derivatives, and two triangles per grid cell, counter-clockwise like the patch.

use rayon::prelude::*;

use super::bezier::{BernsteinBasis, BezierPatches, PointDerivatives};
use super::differential::normal_gauss_mean;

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
/// `p k² + a k + b` is patch p's sample (a, b). Patches are evaluated in parallel straight into
/// the output arrays.
pub fn tessellate(patches: &BezierPatches, k: usize) -> Tessellation {
    assert!(k >= 2, "a tessellation needs at least 2 samples per side");
    let parameters: Vec<f64> = (0..k).map(|a| a as f64 / (k - 1) as f64).collect();
    let mut bases: Vec<Option<Vec<BernsteinBasis>>> = vec![None; super::bezier::MAX_DEGREE + 1];
    for &d in patches.degrees() {
        bases[d as usize].get_or_insert_with(|| parameters.iter().map(|&t| BernsteinBasis::new(d as usize, t)).collect());
    }
    let (count, per_patch) = (patches.patch_count() * k * k, k * k);
    let cells = 2 * (k - 1) * (k - 1);
    let mut out = Tessellation {
        positions: vec![[0.0; 3]; count],
        normals: vec![[0.0; 3]; count],
        gauss: vec![0.0; count],
        mean: vec![0.0; count],
        patch_ids: vec![0; count],
        uv: vec![[0.0; 2]; count],
        triangles: vec![[0; 3]; cells * patches.patch_count()],
    };
    out.positions
        .par_chunks_mut(per_patch)
        .zip(out.normals.par_chunks_mut(per_patch))
        .zip(out.gauss.par_chunks_mut(per_patch))
        .zip(out.mean.par_chunks_mut(per_patch))
        .zip(out.patch_ids.par_chunks_mut(per_patch))
        .zip(out.uv.par_chunks_mut(per_patch))
        .zip(out.triangles.par_chunks_mut(cells))
        .enumerate()
        .with_min_len(64)
        .for_each_init(
            || vec![PointDerivatives::default(); per_patch],
            |grid, (p, ((((((positions, normals), gauss), mean), ids), uv), triangles))| {
                let basis = bases[patches.degree(p)].as_ref().unwrap();
                patches.evaluate_grid_with(p, basis, basis, 2, grid);
                for (s, d) in grid.iter().enumerate() {
                    positions[s] = d.p;
                    (normals[s], gauss[s], mean[s]) = normal_gauss_mean(d);
                    ids[s] = p as u32;
                    uv[s] = [parameters[s / k], parameters[s % k]];
                }
                let base = (p * per_patch) as u32;
                let at = |a: usize, b: usize| base + (a * k + b) as u32;
                let mut t = 0;
                for a in 0..k - 1 {
                    for b in 0..k - 1 {
                        triangles[t] = [at(a, b), at(a + 1, b), at(a + 1, b + 1)];
                        triangles[t + 1] = [at(a, b), at(a + 1, b + 1), at(a, b + 1)];
                        t += 2;
                    }
                }
            },
        );
    out
}
