//! Tessellation: a k×k grid of samples per patch (vertices repeated along patch edges, so each
//! patch can be coloured and outlined on its own), with exact normals and curvatures from the
//! derivatives, and two triangles per grid cell, counter-clockwise like the patch.
//!
//! Layout: vertex `p k² + a k + b` is patch p's sample (u, v) = (a, b)/(k − 1); cell (a, b)
//! of patch p gives triangles `2 (p (k−1)² + a (k−1) + b)` and the one after it.

use rayon::prelude::*;

use crate::mesh::MeshError;
use super::bezier::BezierPatches;
use super::evaluation::{evaluate_grids, OutputFloat, PointError, ShadingWriter};

/// `gauss` and `mean` are empty when made without curvatures ([`tessellate_with`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Tessellation {
    /// Sample positions, in the layout of the module doc.
    pub positions: Vec<[f64; 3]>,
    /// Unit normals at the samples (zero where the tangents are parallel).
    pub normals: Vec<[f64; 3]>,
    /// Gaussian curvature at the samples.
    pub gauss: Vec<f64>,
    /// Mean curvature at the samples.
    pub mean: Vec<f64>,
    /// The patch of each sample.
    pub patch_ids: Vec<u32>,
    /// The (u, v) of each sample in its patch.
    pub uv: Vec<[f64; 2]>,
    /// Two triangles per grid cell, counter-clockwise like the patch (layout in the module doc).
    pub triangles: Vec<[u32; 3]>,
}

/// The sizes of a tessellation: (vertices, triangles), or an error when `k < 2` or the vertex
/// ids would not fit in 32 bits (the limit of the formats written from it).
pub fn tessellation_size(patch_count: usize, k: usize) -> Result<(usize, usize), TessellationError> {
    if k < 2 {
        return Err(TessellationError::TooFewSamples { samples: k });
    }
    let vertices = k.checked_mul(k).and_then(|s| s.checked_mul(patch_count));
    let (vertices, triangles) = match vertices {
        Some(vertices) if vertices <= u32::MAX as usize => (vertices, 2 * (k - 1) * (k - 1) * patch_count),
        _ => return Err(TessellationError::TooLarge { patch_count, samples: k }),
    };
    // 88 bytes a sample (positions 24, normals 24, Gauss and mean curvature 16, id 8, (u, v) 16)
    // and 24 a triangle at most.
    crate::mesh::limits::ensure_memory(88 * vertices as u128 + 24 * triangles as u128, || {
        format!("a tessellation of {patch_count} patches with {k}x{k} samples")
    })
    .map_err(|e| TessellationError::Memory(Box::new(e)))?;
    Ok((vertices, triangles))
}

/// Why a tessellation cannot be made.
#[derive(Debug, thiserror::Error)]
pub enum TessellationError {
    /// Fewer than two samples per side.
    #[error("samples must be at least 2, not {samples}")]
    TooFewSamples {
        /// Samples per patch side asked for.
        samples: usize,
    },
    /// More vertices than 32-bit ids number.
    #[error(
        "a tessellation of {patch_count} patches with {samples}x{samples} samples would have more than 2^32 vertices; use fewer samples"
    )]
    TooLarge {
        /// The patches.
        patch_count: usize,
        /// Samples per patch side asked for.
        samples: usize,
    },
    /// Refused against the memory there is (a [`MeshError::TooLarge`]).
    #[error(transparent)]
    Memory(Box<MeshError>),
    /// A sample the evaluation refused.
    #[error(transparent)]
    Points(#[from] PointError),
}

/// An integer type of vertex ids in a tessellation's outputs.
pub trait OutputIndex: Copy + Send + Sync + From<u32> {}
impl OutputIndex for u32 {}
impl OutputIndex for i64 {}

/// Fills the parts of a tessellation that depend only on the layout (see the module): each
/// vertex's patch id and (u, v), and the triangles. Sizes as [`tessellation_size`] gives them.
pub fn tessellation_connectivity<I: OutputIndex, F: OutputFloat>(
    k: usize,
    patch_ids: &mut [I],
    uv: &mut [[F; 2]],
    triangles: &mut [[I; 3]],
) {
    let per_patch = k * k;
    let cells = 2 * (k - 1) * (k - 1);
    let parameters: Vec<F> = (0..k).map(|a| F::from_f64(a as f64 / (k - 1) as f64)).collect();
    patch_ids.par_chunks_mut(per_patch).zip(uv.par_chunks_mut(per_patch)).enumerate().with_min_len(64).for_each(|(p, (ids, uv))| {
        let id = I::from(p as u32);
        ids.fill(id);
        for (s, uv) in uv.iter_mut().enumerate() {
            *uv = [parameters[s / k], parameters[s % k]];
        }
    });
    triangles.par_chunks_mut(cells).enumerate().with_min_len(64).for_each(|(p, triangles)| {
        let base = (p * per_patch) as u32;
        let at = |a: usize, b: usize| I::from(base + (a * k + b) as u32);
        let mut t = 0;
        for a in 0..k - 1 {
            for b in 0..k - 1 {
                triangles[t] = [at(a, b), at(a + 1, b), at(a + 1, b + 1)];
                triangles[t + 1] = [at(a, b), at(a + 1, b + 1), at(a, b + 1)];
                t += 2;
            }
        }
    });
}

/// Sample `u = a/(k−1)`, `v = b/(k−1)` for a, b in 0..k on every patch (k ≥ 2), with exact unit
/// normals, Gauss and mean curvature. Patches are evaluated in parallel straight into the output
/// arrays.
pub fn tessellate(patches: &BezierPatches, k: usize) -> Result<Tessellation, TessellationError> {
    tessellate_with(patches, k, true)
}

/// [`tessellate`], with `gauss` and `mean` left empty (and no second derivatives computed)
/// unless `curvatures`: what the formats that store no curvature ask for.
pub fn tessellate_with(patches: &BezierPatches, k: usize, curvatures: bool) -> Result<Tessellation, TessellationError> {
    let (count, triangle_count) = tessellation_size(patches.patch_count(), k)?;
    let scalars = if curvatures { count } else { 0 };
    let mut out = Tessellation {
        positions: vec![[0.0; 3]; count],
        normals: vec![[0.0; 3]; count],
        gauss: vec![0.0; scalars],
        mean: vec![0.0; scalars],
        patch_ids: vec![0; count],
        uv: vec![[0.0; 2]; count],
        triangles: vec![[0; 3]; triangle_count],
    };
    if curvatures {
        let writer = ShadingWriter::with_curvature(&mut out.positions, &mut out.normals, &mut out.gauss, &mut out.mean, count)?;
        evaluate_grids(patches, None, k, &writer)?;
    } else {
        evaluate_grids(patches, None, k, &ShadingWriter::new(&mut out.positions, &mut out.normals, count)?)?;
    }
    tessellation_connectivity(k, &mut out.patch_ids, &mut out.uv, &mut out.triangles);
    Ok(out)
}
