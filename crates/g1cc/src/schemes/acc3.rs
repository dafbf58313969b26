//! ACC3: Loop & Schaefer's bicubic approximation of Catmull–Clark (ACM TOG 27(1), 2008), as
//! per-corner masks (`docs/scheme.md`, "The starting nets"). Each face corner owns the 2×2 block of the bicubic net at its
//! corner and computes it from its own one-ring, with its own valence.
//!
//! Masks are over the ring vector `[v, e…, f…]` (`docs/conventions.md`): for an interior corner
//! labelled from the face, so the face is `F_1 = (v, e_1, f_1, e_2)`; for a boundary corner over
//! its fan `[v, e_0..e_k, f_0..f_{k-1}]`, the face being `F_i`.

/// The four Bézier points a corner owns, each a mask over the corner's ring vector.
#[derive(Clone, Debug, PartialEq)]
pub struct CornerBlock {
    /// `b00`: the corner point (the Catmull–Clark limit point).
    pub corner: Vec<f64>,
    /// `b10`: on the edge towards the face's next vertex (`e_1`, or `e_i` on a fan).
    pub edge_next: Vec<f64>,
    /// `b01`: on the edge towards the face's previous vertex (`e_2`, or `e_{i+1}` on a fan).
    pub edge_previous: Vec<f64>,
    /// `b11`: the interior point in the face.
    pub interior: Vec<f64>,
}

/// `(n v + 2 e_j + 2 e_{j+1} + f_j) / (n + 5)` for face `F_j`; `edge(j)` and `face(j)` give the
/// ring-vector slots of `e_j` and `f_j`.
fn interior_point(len: usize, n: f64, edges: [usize; 2], face: usize) -> Vec<f64> {
    let mut mask = vec![0.0; len];
    let d = n + 5.0;
    mask[0] = n / d;
    mask[edges[0]] += 2.0 / d;
    mask[edges[1]] += 2.0 / d;
    mask[face] += 1.0 / d;
    mask
}

fn mean(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| 0.5 * (x + y)).collect()
}

/// Corner block of an interior vertex of valence `n`, for face `F_1`.
pub fn interior_corner(n: usize) -> CornerBlock {
    let len = 2 * n + 1;
    let (edge, face) = (|i: usize| 1 + (i + n - 1) % n, |i: usize| 1 + n + (i + n - 1) % n); // 1-based labels
    let nf = n as f64;
    let in_face = |j: usize| interior_point(len, nf, [edge(j), edge(j + 1)], face(j));
    let mut corner = vec![0.0; len];
    corner[0] = nf / (nf + 5.0);
    corner[1..=n].fill(4.0 / (nf * (nf + 5.0)));
    corner[n + 1..].fill(1.0 / (nf * (nf + 5.0)));
    let (previous_face, this_face, next_face) = (in_face(n), in_face(1), in_face(2));
    CornerBlock {
        corner,
        edge_next: mean(&previous_face, &this_face),
        edge_previous: mean(&this_face, &next_face),
        interior: this_face,
    }
}

/// Corner block of a boundary vertex with `k` faces, for face `F_i` of its fan: the boundary
/// curve is the cubic B-spline of the boundary polygon; interior points use the pseudo-valence
/// `2k` (4 at a mesh corner). At a `corner` (a sharp vertex, which the limit interpolates) the
/// corner point is the vertex itself: each boundary curve is then the B-spline whose end is
/// interpolated, whose first Bézier points are `v` and `(2 v + e) / 3` (`docs/conventions.md`).
pub fn boundary_corner(k: usize, i: usize, corner: bool) -> CornerBlock {
    assert!(i < k, "face {i} of a fan of {k}");
    let len = 2 * k + 2;
    let (edge, face) = (|j: usize| 1 + j, |j: usize| k + 2 + j);
    let pseudo_valence = if k == 1 { 4.0 } else { 2.0 * k as f64 };
    let in_face = |j: usize| interior_point(len, pseudo_valence, [edge(j), edge(j + 1)], face(j));
    let on_boundary = |j: usize| {
        let mut mask = vec![0.0; len];
        mask[0] = 2.0 / 3.0;
        mask[edge(j)] = 1.0 / 3.0;
        mask
    };
    let mut corner_point = vec![0.0; len];
    if corner {
        corner_point[0] = 1.0;
    } else {
        corner_point[0] = 4.0 / 6.0;
        corner_point[edge(0)] = 1.0 / 6.0;
        corner_point[edge(k)] = 1.0 / 6.0;
    }
    let interior = in_face(i);
    // At a corner the boundary curves leave v in two directions; the inner edges leave it in
    // the plane they span, at the angles of a quarter turn split evenly (as in a regular quad
    // corner), so that every patch of the sector has the same tangent plane at v.
    let inner_edge = |j: usize| -> Vec<f64> {
        let angle = std::f64::consts::FRAC_PI_2 * j as f64 / k as f64;
        let (s, c) = angle.sin_cos();
        let (first, last) = (on_boundary(0), on_boundary(k));
        let mut mask: Vec<f64> = first.iter().zip(&last).map(|(a, b)| c * a + s * b).collect();
        mask[0] += 1.0 - c - s;
        mask
    };
    let edge_next = match i {
        0 => on_boundary(0),
        _ if corner => inner_edge(i),
        _ => mean(&in_face(i - 1), &interior),
    };
    let edge_previous = match i + 1 {
        last if last == k => on_boundary(k),
        _ if corner => inner_edge(i + 1),
        _ => mean(&interior, &in_face(i + 1)),
    };
    CornerBlock { corner: corner_point, edge_next, edge_previous, interior }
}

/// Bézier points of one span of a uniform cubic B-spline from its four de Boor points:
/// `b_i = Σ_k BSPLINE_TO_BEZIER[i][k] d_k`.
pub const BSPLINE_TO_BEZIER: [[f64; 4]; 4] = [
    [1.0 / 6.0, 4.0 / 6.0, 1.0 / 6.0, 0.0],
    [0.0, 4.0 / 6.0, 2.0 / 6.0, 0.0],
    [0.0, 2.0 / 6.0, 4.0 / 6.0, 0.0],
    [0.0, 1.0 / 6.0, 4.0 / 6.0, 1.0 / 6.0],
];

/// On a face whose four corners are regular interior vertices ACC3 is the uniform bicubic
/// B-spline patch of the face's 4×4 vertex grid (`g[4 a + b]`, as `mesh::rings::regular_grid`
/// orders it). Its Bézier net, `M G Mᵀ` for `M = BSPLINE_TO_BEZIER`, computed one direction at
/// a time (80 multiply-adds per coordinate instead of the 100 of the full mask), which is what
/// lets a surface compute these nets when asked instead of storing them.
pub fn bspline_patch_net(grid: &[[f64; 3]; 16]) -> [[f64; 3]; 16] {
    let m = &BSPLINE_TO_BEZIER;
    let mut rows = [[0.0; 3]; 16]; // rows[4 i + b] = Σ_a M[i][a] g[4 a + b]
    for i in 0..4 {
        for a in 0..4 {
            let w = m[i][a];
            if w != 0.0 {
                for b in 0..4 {
                    let g = grid[4 * a + b];
                    let r = &mut rows[4 * i + b];
                    r[0] += w * g[0];
                    r[1] += w * g[1];
                    r[2] += w * g[2];
                }
            }
        }
    }
    let mut net = [[0.0; 3]; 16];
    for i in 0..4 {
        for j in 0..4 {
            let n = &mut net[4 * i + j];
            for b in 0..4 {
                let w = m[j][b];
                if w != 0.0 {
                    let r = rows[4 * i + b];
                    n[0] += w * r[0];
                    n[1] += w * r[1];
                    n[2] += w * r[2];
                }
            }
        }
    }
    net
}

/// The mask form of [`bspline_patch_net`]: row `4 i + j` over the 16 grid slots.
pub fn bspline_patch_rows() -> Vec<Vec<f64>> {
    let m = &BSPLINE_TO_BEZIER;
    let mut rows = vec![vec![0.0; 16]; 16];
    for i in 0..4 {
        for j in 0..4 {
            for a in 0..4 {
                for b in 0..4 {
                    rows[4 * i + j][4 * a + b] = m[i][a] * m[j][b];
                }
            }
        }
    }
    rows
}
