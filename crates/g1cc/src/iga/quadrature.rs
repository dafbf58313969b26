//! Gauss–Legendre rules on [0, 1]: n nodes integrate polynomials of degree 2n − 1 exactly.

use super::{IgaError, IgaResult};

/// The most points per direction a rule may have (far beyond what patches of degree ≤ 15 need;
/// a bound, so that a mistyped order cannot ask for an absurd amount of work).
pub const MAX_POINTS: usize = 64;

/// Nodes (increasing) and weights (summing to 1) of the n-point Gauss–Legendre rule on [0, 1].
///
/// The nodes are the roots of the Legendre polynomial P_n, found by Newton's method from the
/// Chebyshev-like first guesses `cos(π (k + 3/4) / (n + 1/2))`, which converge for every n;
/// the weights are `2 / ((1 − x²) P_n'(x)²)` on [−1, 1], halved for [0, 1].
pub fn gauss_legendre(n: usize) -> IgaResult<(Vec<f64>, Vec<f64>)> {
    if n == 0 || n > MAX_POINTS {
        return Err(IgaError::QuadratureOrder { points: n, max: MAX_POINTS });
    }
    let mut nodes = vec![0.0; n];
    let mut weights = vec![0.0; n];
    for k in 0..n.div_ceil(2) {
        let mut x = (std::f64::consts::PI * (k as f64 + 0.75) / (n as f64 + 0.5)).cos();
        for _ in 0..100 {
            let (p, dp) = legendre(n, x);
            let step = p / dp;
            x -= step;
            if step.abs() <= 1e-16 {
                break;
            }
        }
        let (_, derivative) = legendre(n, x);
        let w = 1.0 / ((1.0 - x * x) * derivative * derivative);
        // Symmetric pair on [0, 1]: (1 ∓ x) / 2, each with weight w (= 2 / (…) halved).
        nodes[k] = (1.0 - x) / 2.0;
        nodes[n - 1 - k] = (1.0 + x) / 2.0;
        weights[k] = w;
        weights[n - 1 - k] = w;
    }
    Ok((nodes, weights))
}

/// P_n(x) and P_n'(x) by the three-term recurrence.
fn legendre(n: usize, x: f64) -> (f64, f64) {
    let (mut previous, mut current) = (1.0, x);
    for k in 2..=n {
        let next = ((2 * k - 1) as f64 * x * current - (k - 1) as f64 * previous) / k as f64;
        previous = current;
        current = next;
    }
    if n == 0 {
        return (1.0, 0.0);
    }
    (current, n as f64 * (x * current - previous) / (x * x - 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rules_integrate_polynomials_up_to_degree_2n_minus_1_exactly() {
        for n in 1..=20 {
            let (nodes, weights) = gauss_legendre(n).unwrap();
            assert!(nodes.windows(2).all(|w| w[0] < w[1]), "n = {n}: nodes increase");
            assert!(nodes.iter().all(|&x| x > 0.0 && x < 1.0));
            for degree in 0..2 * n {
                let integral: f64 = nodes.iter().zip(&weights).map(|(x, w)| w * x.powi(degree as i32)).sum();
                let exact = 1.0 / (degree as f64 + 1.0);
                assert!((integral - exact).abs() <= 1e-14, "n = {n}, x^{degree}: {integral} vs {exact}");
            }
            // Degree 2n is not integrated exactly: the rule is no better than it claims (its
            // error there, (n!)⁴ / ((2n + 1) ((2n)!)²) on [0, 1], is below round-off from n = 13).
            if n <= 12 {
                let integral: f64 = nodes.iter().zip(&weights).map(|(x, w)| w * x.powi(2 * n as i32)).sum();
                assert!((integral - 1.0 / (2.0 * n as f64 + 1.0)).abs() > 1e-15, "n = {n}");
            }
        }
    }

    #[test]
    fn nodes_are_symmetric_and_the_odd_rule_has_the_midpoint() {
        let (nodes, weights) = gauss_legendre(7).unwrap();
        for k in 0..7 {
            assert!((nodes[k] + nodes[6 - k] - 1.0).abs() <= 1e-15);
            assert_eq!(weights[k], weights[6 - k]);
        }
        assert!((nodes[3] - 0.5).abs() <= 1e-16);
    }

    #[test]
    fn orders_out_of_range_are_refused() {
        assert_eq!(gauss_legendre(0), Err(IgaError::QuadratureOrder { points: 0, max: MAX_POINTS }));
        assert!(gauss_legendre(MAX_POINTS + 1).is_err());
        assert!(gauss_legendre(MAX_POINTS).is_ok());
    }
}
