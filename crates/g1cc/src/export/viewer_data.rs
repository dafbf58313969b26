//! The data the interactive viewer evaluates on the GPU (`python/g1cc/viewer_assets/viewer.js`):
//! the patches themselves, not a tessellation. Little endian:
//!
//! - the magic `G1CCVIEW`, then u32: version (2), vertex count V, patch count P, B-spline patch
//!   count B, explicit bicubic nets N3, explicit biquintic nets N5, EV count E; then f64 ×3: the
//!   centre every position below is relative to (so single precision keeps the mesh's own
//!   resolution); f32 ×2: the Gauss and mean curvature ranges of the colour maps;
//! - u8 ×P, padded with zeros to a multiple of 4: each patch's kind in patch order in the low
//!   four bits (0: a B-spline patch, evaluated from a 4×4 grid of mesh vertices with the uniform
//!   cubic B-spline basis; 3 or 5: a Bézier net of that degree), and in bit 4 + s whether its
//!   side s (0: v = 0, 1: u = 1, 2: v = 1, 3: u = 0) lies on a crease;
//! - u32 ×16B: the grids of the B-spline patches in patch order (`p_ij` at `4i + j`, i along u),
//!   each as its first vertex and then the other fifteen minus the first (wrapping): on a mesh
//!   numbered in rows the differences repeat, and deflate makes 64 MB of them 2 MB, 4× faster;
//! - then the part an update re-sends ([`viewer_nets`]): f32 ×3V the mesh vertices; f32 ×48N3 and
//!   ×108N5 the explicit nets in patch order (`b_ij` at `i(d + 1) + j`); f32 ×3E the limit points
//!   of the EVs.
//!
//! A regular face costs 64 bytes of indices instead of 192 of a float32 bicubic net, and its
//! vertices are shared with its neighbours.

use std::path::Path;

use crate::mesh::{MeshError, MeshResult};
use crate::patches::{NetScratch, Surface};

/// The version of the viewer's data layout; the viewer refuses data of another version.
pub const VERSION: u32 = 2;

/// What a patch is in the viewer's data.
fn kind(surface: &Surface, patch: usize) -> u8 {
    match surface.patches().operator() {
        Some(operator) if operator.is_bspline_patch(patch) => 0,
        _ => surface.patches().degree(patch) as u8,
    }
}

/// Single precision, relative to `centre`; an error naming `what` where a number would not fit.
fn push_points(
    out: &mut Vec<u8>,
    points: &[[f64; 3]],
    centre: [f64; 3],
    what: &dyn Fn(usize) -> String,
) -> MeshResult<()> {
    for (k, p) in points.iter().enumerate() {
        for c in 0..3 {
            let x = p[c] - centre[c];
            let storable = x.abs() <= f32::MAX as f64; // false for NaN too
            if !storable {
                let what = format!("the position of {}", what(k));
                return Err(if x.is_finite() {
                    MeshError::OutOfSinglePrecision { what, value: x }
                } else {
                    MeshError::NonFiniteResult { what, value: p[c] }
                });
            }
            out.extend_from_slice(&(x as f32).to_le_bytes());
        }
    }
    Ok(())
}

/// The centre of the bounding box of the mesh's vertices (of the nets' points without one).
pub fn centre(surface: &Surface) -> [f64; 3] {
    let mut low = [f64::INFINITY; 3];
    let mut high = [f64::NEG_INFINITY; 3];
    let points: &[[f64; 3]] = match surface.patches().mesh() {
        Some(mesh) => mesh.positions(),
        None => surface.patches().points(),
    };
    for p in points.iter().filter(|p| p.iter().all(|x| x.is_finite())) {
        for c in 0..3 {
            low[c] = low[c].min(p[c]);
            high[c] = high[c].max(p[c]);
        }
    }
    std::array::from_fn(|c| {
        if low[c] <= high[c] {
            0.5 * (low[c] + high[c])
        } else {
            0.0
        }
    })
}

/// The part of the data that follows the vertices: mesh vertices, explicit nets and EV points,
/// relative to `centre` (what `Surface.update` changes, and all an update re-sends).
pub fn viewer_nets(
    surface: &Surface,
    centre: [f64; 3],
    ev_points: &[[f64; 3]],
) -> MeshResult<Vec<u8>> {
    let patches = surface.patches();
    let vertices: &[[f64; 3]] = patches.mesh().map_or(&[], |mesh| mesh.positions());
    let explicit: Vec<usize> = (0..patches.patch_count())
        .filter(|&p| kind(surface, p) != 0)
        .collect();
    let mut out =
        Vec::with_capacity(12 * (vertices.len() + ev_points.len()) + explicit.len() * 432);
    push_points(&mut out, vertices, centre, &|k| format!("vertex {k}"))?;
    for degree in [3, 5] {
        for &p in explicit.iter().filter(|&&p| patches.degree(p) == degree) {
            let mut scratch: NetScratch = [[0.0; 3]; 36];
            let net = patches.net_with(p, &mut scratch);
            push_points(&mut out, net, centre, &|k| {
                format!("control point {k} of patch {p}")
            })?;
        }
    }
    push_points(&mut out, ev_points, centre, &|k| format!("EV point {k}"))?;
    Ok(out)
}

/// The whole data (see the module): header, kinds, grids, then [`viewer_nets`].
pub fn viewer_bytes(
    surface: &Surface,
    ev_points: &[[f64; 3]],
    ranges: [f32; 2],
) -> MeshResult<Vec<u8>> {
    let patches = surface.patches();
    let count = patches.patch_count();
    let kinds: Vec<u8> = (0..count).map(|p| kind(surface, p)).collect();
    let tally = |k: u8| kinds.iter().filter(|&&x| x == k).count();
    let vertex_count = patches.mesh().map_or(0, |mesh| mesh.vertex_count());
    let centre = centre(surface);
    let mut out = Vec::with_capacity(72 + count + 64 * tally(0));
    out.extend_from_slice(b"G1CCVIEW");
    for n in [
        VERSION as usize,
        vertex_count,
        count,
        tally(0),
        tally(3),
        tally(5),
        ev_points.len(),
    ] {
        let n = u32::try_from(n).map_err(|_| MeshError::TooLarge {
            what: "the viewer's data".into(),
            needed: format!("{n} items"),
            limit: "its counts are 32-bit".into(),
        })?;
        out.extend_from_slice(&n.to_le_bytes());
    }
    for c in centre {
        out.extend_from_slice(&c.to_le_bytes());
    }
    for r in ranges {
        out.extend_from_slice(&r.to_le_bytes());
    }
    // The high nibble: which sides lie on a crease (bit 4 + side), drawn apart.
    let mut flags = kinds.clone();
    for (patch, side, ..) in surface.crease_sides() {
        flags[patch as usize] |= 16 << side;
    }
    out.extend_from_slice(&flags);
    out.resize(out.len().next_multiple_of(4), 0);
    if let Some(operator) = patches.operator() {
        for p in (0..count).filter(|&p| kinds[p] == 0) {
            let grid = operator.stencil(p);
            out.extend_from_slice(&grid[0].to_le_bytes());
            for &v in &grid[1..] {
                out.extend_from_slice(&v.wrapping_sub(grid[0]).to_le_bytes());
            }
        }
    }
    out.extend_from_slice(&viewer_nets(surface, centre, ev_points)?);
    Ok(out)
}

/// The limit points of the EVs of the surface's mesh (the viewer's markers): the corner of a
/// patch at each (patch k is face k of `mesh()`, and its corners interpolate the limit points).
pub fn ev_points(surface: &Surface) -> Vec<[f64; 3]> {
    let mesh = surface.mesh();
    let flags = mesh.extraordinary_flags();
    let mut seen = vec![false; mesh.vertex_count()];
    let corners = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)];
    let mut points = Vec::new();
    for f in 0..surface.patches().patch_count() {
        for (c, &v) in mesh.polygons().face(f).iter().enumerate() {
            if flags[v as usize] && !std::mem::replace(&mut seen[v as usize], true) {
                let (u, w) = corners[c];
                points.push(surface.patches().evaluate(f, u, w, 0).p);
            }
        }
    }
    points
}

/// [`viewer_bytes`] as the error of writing `path` when a number does not fit.
pub fn viewer_bytes_for(surface: &Surface, ranges: [f32; 2], path: &Path) -> MeshResult<Vec<u8>> {
    viewer_bytes(surface, &ev_points(surface), ranges).map_err(|error| super::refused(path, error))
}
