//! ACC5: the ACC3 net degree-elevated twice (`docs/scheme.md`, "The starting nets"), `M̲_ij = Σ_kl E_ik E_jl M̂_kl`, and the
//! ACC3 / ACC5 masks of patch 1 of an interior EV over its neighbourhood (the starting point of
//! the paper's construction, Section 3).

use super::acc3::interior_corner;
use super::ev_neighbourhood::EvNeighbourhood;
use super::frames::corner_to_patch;

/// The 6×4 matrix of degree elevation 3 → 5.
pub const ELEVATE_3_TO_5: [[f64; 4]; 6] = [
    [1.0, 0.0, 0.0, 0.0],
    [0.4, 0.6, 0.0, 0.0],
    [0.1, 0.6, 0.3, 0.0],
    [0.0, 0.3, 0.6, 0.1],
    [0.0, 0.0, 0.6, 0.4],
    [0.0, 0.0, 0.0, 1.0],
];

/// A net of masks `net[i][j]`, each a weight vector.
pub type MaskNet = Vec<Vec<Vec<f64>>>;

/// Elevates a bicubic net of masks to a biquintic one.
pub fn elevate_masks(cubic: &MaskNet) -> MaskNet {
    let len = cubic[0][0].len();
    let mut quintic = vec![vec![vec![0.0; len]; 6]; 6];
    for i in 0..6 {
        for j in 0..6 {
            for k in 0..4 {
                for l in 0..4 {
                    let w = ELEVATE_3_TO_5[i][k] * ELEVATE_3_TO_5[j][l];
                    if w != 0.0 {
                        for (q, &x) in quintic[i][j].iter_mut().zip(&cubic[k][l]) {
                            *q += w * x;
                        }
                    }
                }
            }
        }
    }
    quintic
}

/// ACC3 masks of patch 1 around an interior EV of valence n, over the neighbourhood: the EV's
/// corner block with valence n, the three other corners regular (valence 4).
pub fn acc3_patch1(space: EvNeighbourhood) -> MaskNet {
    let n = space.n;
    let mut net = vec![vec![vec![0.0; space.len()]; 4]; 4];
    // Grid position of each face corner and the direction to the face's next corner.
    let corners = [(1isize, 1isize), (2, 1), (2, 2), (1, 2)];
    for c in 0..4 {
        let (ring, block) = if c == 0 {
            ((0..2 * n + 1).collect::<Vec<usize>>(), interior_corner(n))
        } else {
            let (x, y) = corners[c];
            let next = corners[(c + 1) % 4];
            let mut direction = (next.0 - x, next.1 - y);
            let mut edges = Vec::new();
            let mut directions = Vec::new();
            for _ in 0..4 {
                directions.push(direction);
                direction = (-direction.1, direction.0); // a quarter turn counter-clockwise
            }
            for d in &directions {
                edges.push(space.grid((x + d.0) as usize, (y + d.1) as usize));
            }
            let faces: Vec<usize> = (0..4)
                .map(|i| {
                    let (a, b) = (directions[i], directions[(i + 1) % 4]);
                    space.grid((x + a.0 + b.0) as usize, (y + a.1 + b.1) as usize)
                })
                .collect();
            let mut ring = vec![space.grid(x as usize, y as usize)];
            ring.extend(edges);
            ring.extend(faces);
            (ring, interior_corner(4))
        };
        for ((a, b), mask) in [((0, 0), &block.corner), ((1, 0), &block.edge_next), ((0, 1), &block.edge_previous), ((1, 1), &block.interior)] {
            let (i, j) = corner_to_patch(c, a, b, 3);
            for (&slot, &w) in ring.iter().zip(mask) {
                net[i][j][slot] += w;
            }
        }
    }
    net
}

/// ACC5 masks of patch 1 over the neighbourhood.
pub fn acc5_patch1(space: EvNeighbourhood) -> MaskNet {
    elevate_masks(&acc3_patch1(space))
}
