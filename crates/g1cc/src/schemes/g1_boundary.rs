//! G1 masks around an extraordinary vertex on the boundary (Section 5.4 of the paper, which
//! leaves it underspecified; our decisions and their derivation are in `docs/scheme.md`).
//!
//! The EV has κ ≥ 3 faces `F_i = (v, e_i, f_i, e_{i+1})`, i = 0..κ−1, with `e_0`, `e_κ` on the
//! boundary; patch i sits on `F_i` in the EV's frame (i towards `e_i`, j towards `e_{i+1}`). The
//! boundary masks stay ACC5 (so the boundary curve is the cubic B-spline of the boundary
//! polygon) and relations (5)–(11) are imposed across the κ − 1 inner edges `v e_1 … v e_{κ−1}`,
//! with `a0 = 2 cos(π/κ)` (the sector angle π/κ of Loop & Schaefer's pseudo-valence 2κ; 0 for
//! the regular κ = 2). A corner's fan (two boundary curves meeting at an angle) spans a quarter
//! turn instead, `a0 = 2 cos(π/(2κ))` ([`sector_angle`]). Masks are dense vectors over any
//! common set of vertices.
//!
//! - Order 1: (5) is the recurrence `E_{j−1} − a0 E_j + E_{j+1} = (2 − a0) V` for the edge masks,
//!   whose solutions are `E_j = V + cos(jπ/κ) A + sin(jπ/κ) B`. `E_0 = V + A` and
//!   `E_κ = V − A` are ACC5 (consistent because the boundary curve is C1 at v), and the singular
//!   direction B is chosen by orthogonal projection of the ACC5 masks, as in Section 5.1.
//! - Order 2, CS: `M20` along each inner edge from (11), then the cross masks from the
//!   underdetermined system (34), `M11 = M̲11 + Rᵀρ`, `R Rᵀ ρ = g − R M̲11` (the paper's choice).
//!   NCS: `M11 = M̲11` and `M20` directly from (6).
//! - Orders 3–4: (30)–(32) across each inner edge with the θ split of eq. (31), as inside.

use std::f64::consts::PI;

use super::acc5::MaskNet;
use super::g1::{SecondOrder, Strategy, Theta};

fn combine(terms: &[(f64, &[f64])]) -> Vec<f64> {
    let mut out = vec![0.0; terms[0].1.len()];
    for &(w, x) in terms {
        for (o, &v) in out.iter_mut().zip(x) {
            *o += w * v;
        }
    }
    out
}

/// The angle a fan spans in the parameter plane of its vertex: π for a vertex on a smooth
/// boundary curve (or crease), a quarter turn at a corner, where two boundary curves meet at an
/// angle (as a regular quad corner does), which is how the ACC3 corner block spreads the inner
/// edges (`acc3::boundary_corner`).
pub fn sector_angle(corner: bool) -> f64 {
    if corner { PI / 2.0 } else { PI }
}

/// Solves the tridiagonal system with 2 on the diagonal and 1 beside it, for vector right-hand
/// sides (Thomas algorithm).
fn solve_two_one_tridiagonal(rhs: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let m = rhs.len();
    let mut diagonal = vec![2.0; m];
    let mut right: Vec<Vec<f64>> = rhs.to_vec();
    for k in 1..m {
        let factor = 1.0 / diagonal[k - 1];
        diagonal[k] -= factor;
        let previous = right[k - 1].clone();
        for (x, p) in right[k].iter_mut().zip(&previous) {
            *x -= factor * p;
        }
    }
    let mut solution = vec![Vec::new(); m];
    for k in (0..m).rev() {
        let mut x = right[k].clone();
        if k + 1 < m {
            for (value, next) in x.iter_mut().zip(&solution[k + 1]) {
                *value -= next;
            }
        }
        solution[k] = x.iter().map(|value| value / diagonal[k]).collect();
    }
    solution
}

/// The G1 nets of the κ patches of a boundary EV from their ACC5 nets (EV frames); `angle` is
/// the fan's [`sector_angle`]. At a corner (a quarter turn) the two boundary curves fix both
/// directions of order 1 (`E_κ = V + B`), and the ACC5 inner edges already lie on the
/// recurrence's solution, so the projection keeps them; the higher orders are the same
/// relations across each inner edge with that fan's `a0`.
pub fn g1_boundary_fan(acc5: &[MaskNet], strategy: Strategy, angle: f64) -> Vec<MaskNet> {
    let kappa = acc5.len();
    assert!(kappa >= 2, "a fan with an inner edge has 2 or more faces");
    let theta = angle / kappa as f64;
    let a0 = 2.0 * theta.cos();
    let acc = |i: usize, a: usize, b: usize| acc5[i][a][b].as_slice();
    let vertex = acc5[0][0][0].clone();

    // Order 1: edge masks E_0..E_κ.
    let along = combine(&[(1.0, acc(0, 1, 0)), (-1.0, &vertex)]);
    let numerator = (1..kappa).fold(vec![0.0; vertex.len()], |sum, j| {
        let (s, c) = (j as f64 * theta).sin_cos();
        combine(&[(1.0, &sum), (s, acc(j, 1, 0)), (-s, &vertex), (-s * c, &along)])
    });
    let denominator: f64 = (1..kappa).map(|j| (j as f64 * theta).sin().powi(2)).sum();
    let free = numerator.iter().map(|x| x / denominator).collect::<Vec<_>>();
    let mut edge: Vec<Vec<f64>> = (0..=kappa)
        .map(|j| {
            let (s, c) = (j as f64 * theta).sin_cos();
            combine(&[(1.0, &vertex), (c, &along), (s, &free)])
        })
        .collect();
    edge[0] = acc(0, 1, 0).to_vec();
    edge[kappa] = acc(kappa - 1, 0, 1).to_vec();

    // Order 2 along the inner edges j = 1..κ−1, and the cross masks X_i = M11 of patch i.
    let mut second: Vec<Vec<f64>> = (0..=kappa)
        .map(|j| if j < kappa { acc(j, 2, 0).to_vec() } else { acc(kappa - 1, 0, 2).to_vec() })
        .collect();
    let mut cross: Vec<Vec<f64>> = (0..kappa).map(|i| acc(i, 1, 1).to_vec()).collect();
    match strategy.second_order {
        SecondOrder::Circulant => {
            for j in 1..kappa {
                second[j] = combine(&[(-0.1, &vertex), (0.5, &edge[j]), (1.0, acc(j, 3, 0)), (-0.5, acc(j, 4, 0)), (0.1, acc(j, 5, 0))]);
            }
            // (6) across edge j: X_j + X_{j−1} = g_j; minimal change from ACC5 (eq. 34).
            let defect: Vec<Vec<f64>> = (1..kappa)
                .map(|j| {
                    combine(&[
                        (a0 / 5.0, &vertex),
                        (2.0 - a0, &edge[j]),
                        (4.0 * a0 / 5.0, &second[j]),
                        (-1.0, &cross[j]),
                        (-1.0, &cross[j - 1]),
                    ])
                })
                .collect();
            let rho = solve_two_one_tridiagonal(&defect);
            for (k, r) in rho.iter().enumerate() {
                let j = k + 1;
                for i in [j - 1, j] {
                    for (x, y) in cross[i].iter_mut().zip(r) {
                        *x += y;
                    }
                }
            }
        }
        SecondOrder::Direct => {
            for j in 1..kappa {
                second[j] = combine(&[
                    (1.25 / a0, &cross[j]),
                    (1.25 / a0, &cross[j - 1]),
                    (-0.25, &vertex),
                    (-1.25 * (2.0 - a0) / a0, &edge[j]),
                ]);
            }
        }
    }

    // Orders 3 and 4 across the inner edges.
    let third: Vec<Vec<f64>> = (0..=kappa)
        .map(|j| match j {
            0 => acc(0, 3, 0).to_vec(),
            j if j == kappa => acc(kappa - 1, 0, 3).to_vec(),
            j => combine(&[(0.1, &vertex), (-0.5, &edge[j]), (1.0, &second[j]), (0.5, acc(j, 4, 0)), (-0.1, acc(j, 5, 0))]),
        })
        .collect();
    let split = |rhs: &[f64], acc_ji: &[f64], acc_ij_previous: &[f64]| -> (Vec<f64>, Vec<f64>) {
        let m_ji = match strategy.theta {
            Theta::Finite(t) => combine(&[(1.0 / (t + 1.0), rhs), (t / (t + 1.0), acc_ji), (-1.0 / (t + 1.0), acc_ij_previous)]),
            Theta::Infinite => acc_ji.to_vec(),
        };
        let m_ij_previous = combine(&[(1.0, rhs), (-1.0, &m_ji)]);
        (m_ji, m_ij_previous)
    };
    let mut nets: Vec<MaskNet> = acc5.to_vec();
    for j in 1..kappa {
        let r = combine(&[(-0.1 * a0, &vertex), (0.5 * a0, &edge[j]), (-(a0 - 2.0), &second[j]), (0.6 * a0, &third[j])]);
        let r_tilde = combine(&[
            (0.1 * a0, &vertex),
            (-0.5 * a0, &edge[j]),
            (a0, &second[j]),
            (-(a0 - 2.0), &third[j]),
            (0.4 * a0, acc(j, 4, 0)),
        ]);
        let (m21, m12_previous) = split(&r, acc(j, 2, 1), acc(j - 1, 1, 2));
        let (m31, m13_previous) = split(&r_tilde, acc(j, 3, 1), acc(j - 1, 1, 3));
        nets[j][2][1] = m21;
        nets[j - 1][1][2] = m12_previous;
        nets[j][3][1] = m31;
        nets[j - 1][1][3] = m13_previous;
    }
    for (i, net) in nets.iter_mut().enumerate() {
        net[1][0] = edge[i].clone();
        net[0][1] = edge[i + 1].clone();
        net[2][0] = second[i].clone();
        net[0][2] = second[i + 1].clone();
        net[3][0] = third[i].clone();
        net[0][3] = third[i + 1].clone();
        net[1][1] = cross[i].clone();
    }
    nets
}
