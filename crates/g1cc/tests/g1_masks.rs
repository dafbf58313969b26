//! The schemes layer: golden masks of the paper (with the corrections of `docs/scheme.md`), the G1 relations (5)–(11) for every
//! strategy and valence 3..64, sums, mirror symmetry.

use std::f64::consts::PI;

use g1cc::schemes::acc3::interior_corner;
use g1cc::schemes::acc5::acc5_patch1;
use g1cc::schemes::ev_neighbourhood::EvNeighbourhood;
use g1cc::schemes::g1::{g1_patch1, g1_stencil_masks, Strategy, Theta};

fn scaled(denominator: f64, numerators: &[f64]) -> Vec<f64> {
    numerators.iter().map(|x| x / denominator).collect()
}

fn assert_close(got: &[f64], expected: &[f64], tolerance: f64, what: &str) {
    assert_eq!(got.len(), expected.len(), "{what}: length");
    for (k, (g, e)) in got.iter().zip(expected).enumerate() {
        assert!((g - e).abs() <= tolerance, "{what}[{k}]: {g} vs {e}");
    }
}

/// The first 2N+1 entries of a patch-1 stencil mask, checking the rest are zero.
fn one_ring(mask: &[f64], n: usize) -> Vec<f64> {
    assert!(mask[2 * n + 1..].iter().all(|&w| w == 0.0), "expected a one-ring mask");
    mask[..2 * n + 1].to_vec()
}

const STRATEGIES: [Strategy; 6] = [
    Strategy::CS_S,
    Strategy::CS_AS,
    Strategy::NCS_S,
    Strategy::NCS_AS,
    Strategy { second_order: g1cc::schemes::g1::SecondOrder::Circulant, theta: Theta::Infinite },
    Strategy { second_order: g1cc::schemes::g1::SecondOrder::Direct, theta: Theta::Finite(0.3) },
];

/// The patch of a regular face over its 16-vertex stencil, built here from the textbook: the
/// cubic B-spline to Bézier matrix per direction, then two degree elevations
/// (`b'_k = k/(n+1) b_(k−1) + (1 − k/(n+1)) b_k`). Row k of the result gives quintic Bézier
/// point k in terms of B-spline vertices 0..3.
fn regular_quintic_operator() -> Vec<[f64; 4]> {
    let mut operator: Vec<[f64; 4]> =
        vec![[1. / 6., 4. / 6., 1. / 6., 0.], [0., 4. / 6., 2. / 6., 0.], [0., 2. / 6., 4. / 6., 0.], [0., 1. / 6., 4. / 6., 1. / 6.]];
    for n in 3..5 {
        let elevated = (0..n + 2)
            .map(|k| {
                let mut row = [0.0; 4];
                for (c, value) in row.iter_mut().enumerate() {
                    let below = if k > 0 { k as f64 / (n + 1) as f64 * operator[k - 1][c] } else { 0.0 };
                    let here = if k <= n { (1.0 - k as f64 / (n + 1) as f64) * operator[k][c] } else { 0.0 };
                    *value = below + here;
                }
                row
            })
            .collect();
        operator = elevated;
    }
    operator
}

#[test]
fn valence_4_masks_are_the_degree_elevated_bicubic_b_spline() {
    // Stencil order v, e1..e4, f1..f4, (3,0), (3,1), (3,2), (3,3), (2,3), (1,3), (0,3), as grid
    // cells (u, v) of the face's 4×4 B-spline vertices: v at (1, 1), e1 along u, e2 along v.
    let cells = [(1, 1), (2, 1), (1, 2), (0, 1), (1, 0), (2, 2), (0, 2), (0, 0), (2, 0), (3, 0), (3, 1), (3, 2), (3, 3), (2, 3), (1, 3), (0, 3)];
    let operator = regular_quintic_operator();
    for strategy in STRATEGIES {
        let masks = g1_stencil_masks(4, strategy);
        assert_eq!(masks.len(), 6);
        for (i, row) in masks.iter().enumerate() {
            assert_eq!(row.len(), 6);
            for (j, mask) in row.iter().enumerate() {
                let expected: Vec<f64> = cells.iter().map(|&(a, b)| operator[i][a] * operator[j][b]).collect();
                assert_close(mask, &expected, 1e-15, &format!("{strategy:?} b{i}{j}"));
            }
        }
    }
}

#[test]
fn acc3_and_acc5_golden_masks_for_valence_6() {
    let block = interior_corner(6);
    assert_close(&block.edge_next, &scaled(22.0, &[12., 4., 2., 0., 0., 0., 2., 1., 0., 0., 0., 0., 1.]), 1e-15, "ACC3 b10");
    assert_close(&block.interior, &scaled(11.0, &[6., 2., 2., 0., 0., 0., 0., 1., 0., 0., 0., 0., 0.]), 1e-15, "ACC3 b11");
    let space = EvNeighbourhood::new(6);
    let m10 = space.to_patch_stencil(&acc5_patch1(space)[1][0]).unwrap();
    assert_close(&one_ring(&m10, 6), &scaled(660.0, &[360., 88., 52., 16., 16., 16., 52., 22., 4., 4., 4., 4., 22.]), 1e-15, "ACC5 b10");
}

#[test]
fn example_1_and_example_2_of_the_paper() {
    let cs = g1_stencil_masks(6, Strategy::CS_S);
    let m10 = scaled(660.0, &[360., 76., 58., 22., 4., 22., 58., 19., 10., 1., 1., 10., 19.]);
    assert_close(&one_ring(&cs[1][0], 6), &m10, 1e-14, "Example 1 M10");
    let m20 = scaled(1320.0, &[592., 294., 130., -8., 18., -8., 130., 79., 8., -1., -1., 8., 79.]);
    assert_close(&one_ring(&cs[2][0], 6), &m20, 1e-14, "Example 2 M20");
    let m11 = scaled(9900.0, &[5016., 1512., 1512., 258., 144., 144., 258., 604., 185., 43., -4., 43., 185.]);
    assert_close(&one_ring(&cs[1][1], 6), &m11, 1e-14, "Example 2 M11");
    // The NCS strategies share M10 (order one does not depend on the strategy).
    assert_close(&one_ring(&g1_stencil_masks(6, Strategy::NCS_S)[1][0], 6), &m10, 1e-14, "NCS M10");
}

#[test]
fn valence_3_keeps_the_acc5_edge_mask() {
    let m10 = scaled(240.0, &[90., 52., 34., 34., 13., 4., 13.]);
    for strategy in STRATEGIES {
        assert_close(&one_ring(&g1_stencil_masks(3, strategy)[1][0], 3), &m10, 1e-15, "N = 3 M10");
    }
}

/// Residuals of eq. (5)–(11) between patch 1 and patch 0 = C · patch 1.
fn g1_residuals(n: usize, strategy: Strategy) -> [f64; 7] {
    let space = EvNeighbourhood::new(n);
    let m = g1_patch1(n, strategy);
    let p0 = |i: usize, j: usize| space.rotate(&m[i][j], 1);
    let a0 = 2.0 * (2.0 * PI / n as f64).cos();
    let b0 = 2.0 - a0;
    let residual = |lhs: Vec<(f64, Vec<f64>)>, rhs: Vec<(f64, Vec<f64>)>| -> f64 {
        (0..space.len())
            .map(|k| (lhs.iter().map(|(w, x)| w * x[k]).sum::<f64>() - rhs.iter().map(|(w, x)| w * x[k]).sum::<f64>()).abs())
            .fold(0.0, f64::max)
    };
    let q = |i: usize, j: usize| m[i][j].clone();
    [
        residual(vec![(1.0, q(0, 1)), (1.0, p0(1, 0))], vec![(b0, q(0, 0)), (a0, q(1, 0))]),
        residual(vec![(5.0, q(1, 1)), (5.0, p0(1, 1))], vec![(a0, q(0, 0)), (5.0 * b0, q(1, 0)), (4.0 * a0, q(2, 0))]),
        residual(vec![(10.0, q(2, 1)), (10.0, p0(1, 2))], vec![(-a0, q(0, 0)), (5.0 * a0, q(1, 0)), (10.0 * b0, q(2, 0)), (6.0 * a0, q(3, 0))]),
        residual(
            vec![(10.0, q(3, 1)), (10.0, p0(1, 3))],
            vec![(a0, q(0, 0)), (-5.0 * a0, q(1, 0)), (10.0 * a0, q(2, 0)), (10.0 * b0, q(3, 0)), (4.0 * a0, q(4, 0))],
        ),
        residual(vec![(1.0, q(4, 1)), (1.0, p0(1, 4))], vec![(2.0, q(4, 0))]),
        residual(vec![(1.0, q(5, 1)), (1.0, p0(1, 5))], vec![(2.0, q(5, 0))]),
        residual(vec![(10.0, q(3, 0)), (-10.0, q(2, 0))], vec![(1.0, q(0, 0)), (-5.0, q(1, 0)), (5.0, q(4, 0)), (-1.0, q(5, 0))]),
    ]
}

#[test]
fn g1_relations_hold_for_every_strategy_and_valence_3_to_64() {
    for n in (3..=64).filter(|&n| n != 4) {
        for strategy in STRATEGIES {
            let residuals = g1_residuals(n, strategy);
            assert!(residuals.iter().all(|&r| r <= 1e-12), "N = {n}, {strategy:?}: residuals of (5)–(11) {residuals:?}");
        }
    }
}

#[test]
fn acc5_alone_breaks_the_g1_relations() {
    // The relations are not vacuous: ACC5 (what the G1 masks replace) violates (5) for N ≠ 3.
    let n = 5;
    let space = EvNeighbourhood::new(n);
    let acc5 = acc5_patch1(space);
    let a0 = 2.0 * (2.0 * PI / n as f64).cos();
    let p0 = space.rotate(&acc5[1][0], 1);
    let violation = (0..space.len()).map(|k| (acc5[0][1][k] + p0[k] - (2.0 - a0) * acc5[0][0][k] - a0 * acc5[1][0][k]).abs()).fold(0.0, f64::max);
    assert!(violation > 1e-3, "{violation}");
}

#[test]
fn masks_sum_to_one_and_symmetric_strategies_are_mirror_symmetric() {
    for n in [3, 5, 6, 7, 8, 12, 16, 33] {
        let space = EvNeighbourhood::new(n);
        // Mirror of patch 1 across its diagonal, on the 2N+8 stencil: e_k ↔ e_(3−k), f_k ↔ f_(2−k),
        // outer slots reversed.
        let mut mirror: Vec<usize> = vec![0];
        mirror.extend((1..=n as isize).map(|k| space.e(3 - k)));
        mirror.extend((1..=n as isize).map(|k| space.f(2 - k)));
        mirror.extend((0..7).map(|s| 2 * n + 1 + 6 - s));
        for strategy in STRATEGIES {
            let masks = g1_stencil_masks(n, strategy);
            for i in 0..6 {
                for j in 0..6 {
                    let sum: f64 = masks[i][j].iter().sum();
                    assert!((sum - 1.0).abs() < 1e-13, "N = {n} {strategy:?} b{i}{j} sums to {sum}");
                    if strategy.theta == Theta::Finite(1.0) {
                        let reflected: Vec<f64> = mirror.iter().map(|&s| masks[j][i][s]).collect();
                        assert_close(&masks[i][j], &reflected, 1e-13, &format!("N = {n} {strategy:?} mirror of b{i}{j}"));
                    }
                }
            }
        }
    }
}

#[test]
fn every_name_parses_to_what_it_names_and_back() {
    use g1cc::mesh::BoundaryInterpolation;
    use g1cc::schemes::Scheme;
    for (name, strategy) in Strategy::NAMES.iter().zip(Strategy::NAMED) {
        assert_eq!(Strategy::from_name(name, None), Ok(strategy));
        assert_eq!(strategy.name(), Some(*name));
        assert_eq!(Scheme::from_names("g1", name, None).map(Scheme::name), Ok("g1"));
    }
    assert_eq!(Strategy::NAMED, [Strategy::CS_S, Strategy::CS_AS, Strategy::NCS_S, Strategy::NCS_AS]);
    // A θ of one's own has no paper name; θ = 1 is CS-S's own.
    assert_eq!(Strategy::from_name("cs-s", Some(0.3)).unwrap().name(), None);
    assert_eq!(Strategy::from_name("cs-as", Some(1.0)).unwrap().name(), Some("cs-s"));
    assert_eq!(Scheme::from_names("acc3", "ignored", None), Ok(Scheme::Acc3));
    assert!(Scheme::from_names("loop", "cs-s", None).unwrap_err().contains("available: 'acc3', 'g1'"));
    assert!(Strategy::from_name("cs", None).unwrap_err().contains("unknown G1 strategy"));
    for name in BoundaryInterpolation::NAMES {
        assert_eq!(BoundaryInterpolation::from_name(name).map(BoundaryInterpolation::name), Ok(name));
    }
    assert!(BoundaryInterpolation::from_name("none").is_err());
}
