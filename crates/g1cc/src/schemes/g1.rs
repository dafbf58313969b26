//! The paper's G1 masks (Sections 4–5) for patch 1 around an interior extraordinary vertex of
//! valence N ≥ 3, for every strategy, computed once per (N, strategy) and cached.
//!
//! Quadratic gluing data `a(u) = a0 B²_0(u)`, `b = −1`, `a0 = 2 cos(2π/N)` (eq. 3) give the
//! relations (5)–(11) between the masks of patch 1 and patch 0 = C·(patch 1). They are solved
//! order by order:
//! - order 0: `M00 = M̲00`, the Catmull–Clark limit point (eq. 1);
//! - order 1 (Section 5.1): `M10` is the solution of the circulant system (13) closest to `M̲10`,
//!   the orthogonal projection of Theorem 1 / eq. (15)–(16), in closed form (the kernel of (13)
//!   is spanned by cos and sin of `2πk/N` on the e and f blocks);
//! - order 2, CS (Section 5.2.1): `M20` from eq. (18) with the new `M10` for both parities
//!   (`docs/scheme.md`, "Misprints corrected", 1), for even N then projected onto the vertex enclosure relation (21)
//!   (Corollary 2, here the equivalent orthogonal projection against `w1, w2`); `M11` from the
//!   circulant system (17): Proposition 2 / Corollary 1 for odd N, Proposition 3 / Corollary 3
//!   for even N;
//! - order 2, NCS (Section 5.2.2): `M11 = M̲11` and `M20` from eq. (29);
//! - orders 3–4 (Section 5.3): `M30` from eq. (11), then `M21, M12` and `M31, M13` from
//!   eq. (30)–(32) with the corrected second line of (31) (`docs/scheme.md`, "Misprints corrected", 2), θ = 1 (S), θ = 0
//!   (AS), any θ ≠ −1, or θ = ∞ (`M21 = M̲21`);
//! - the `b_0j` edge masks are the `b_i0` ones rotated (`M0j = C⁻¹ Mj0`); all other masks are
//!   ACC5.

use std::collections::HashMap;
use std::f64::consts::PI;
use std::sync::{Arc, Mutex, OnceLock};

use super::acc5::{acc5_patch1, MaskNet};
use super::ev_neighbourhood::EvNeighbourhood;

/// How the order-2 relation (6) is solved.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SecondOrder {
    /// CS: assign `M20`, solve the circulant system for `M11`.
    Circulant,
    /// NCS: keep `M11 = M̲11`, solve directly for `M20`.
    Direct,
}

/// The split parameter θ of eq. (31): `M12⁽⁰⁾ − M̲12⁽⁰⁾ = θ (M21 − M̲21)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Theta {
    /// θ, any real number but −1.
    Finite(f64),
    /// θ = ±∞: `M21 = M̲21`.
    Infinite,
}

/// A G1 strategy: the paper's four are CS-S, CS-AS, NCS-S and NCS-AS.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Strategy {
    /// How the second-order masks are chosen.
    pub second_order: SecondOrder,
    /// The split parameter θ.
    pub theta: Theta,
}

impl Strategy {
    /// CS-S: circulant, symmetric (θ = 1); the paper's choice and the default.
    pub const CS_S: Strategy = Strategy { second_order: SecondOrder::Circulant, theta: Theta::Finite(1.0) };
    /// CS-AS: circulant, asymmetric (θ = 0).
    pub const CS_AS: Strategy = Strategy { second_order: SecondOrder::Circulant, theta: Theta::Finite(0.0) };
    /// NCS-S: non-circulant, symmetric (θ = 1).
    pub const NCS_S: Strategy = Strategy { second_order: SecondOrder::Direct, theta: Theta::Finite(1.0) };
    /// NCS-AS: non-circulant, asymmetric (θ = 0).
    pub const NCS_AS: Strategy = Strategy { second_order: SecondOrder::Direct, theta: Theta::Finite(0.0) };

    /// The paper's four strategies by name, in the order of [`Strategy::NAMED`].
    pub const NAMES: [&'static str; 4] = ["cs-s", "cs-as", "ncs-s", "ncs-as"];
    /// The strategies [`Strategy::NAMES`] name.
    pub const NAMED: [Strategy; 4] = [Self::CS_S, Self::CS_AS, Self::NCS_S, Self::NCS_AS];

    /// The paper's name of this strategy, or None for a θ of one's own.
    pub fn name(self) -> Option<&'static str> {
        Self::NAMED.iter().position(|s| s.key() == self.key()).map(|k| Self::NAMES[k])
    }

    /// "cs-s", "cs-as", "ncs-s", "ncs-as", with an optional θ replacing the named one.
    pub fn from_name(name: &str, theta: Option<f64>) -> Result<Self, String> {
        let Some(k) = Self::NAMES.iter().position(|&n| n == name) else {
            return Err(format!("unknown G1 strategy {name:?}; use cs-s, cs-as, ncs-s or ncs-as"));
        };
        let mut strategy = Self::NAMED[k];
        if let Some(t) = theta {
            strategy.theta = Self::theta_from(t)?;
        }
        Ok(strategy)
    }

    /// θ = ±∞ means `M21 = M̲21`; θ = −1 has no solution (projection parallel to the solution space).
    pub fn theta_from(t: f64) -> Result<Theta, String> {
        if t.is_infinite() {
            Ok(Theta::Infinite)
        } else if t.is_nan() || t == -1.0 {
            Err(format!("θ = {t} gives no solution of eq. (31); any other value (or infinity) does"))
        } else {
            Ok(Theta::Finite(t))
        }
    }

    fn key(&self) -> (SecondOrder, u64) {
        let bits = match self.theta {
            Theta::Finite(t) => (t + 0.0).to_bits(),
            Theta::Infinite => f64::INFINITY.to_bits(),
        };
        (self.second_order, bits)
    }
}

fn combine(terms: &[(f64, &[f64])]) -> Vec<f64> {
    let mut out = vec![0.0; terms[0].1.len()];
    for &(w, x) in terms {
        for (o, &v) in out.iter_mut().zip(x) {
            *o += w * v;
        }
    }
    out
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// `Σ_j c_j Ĉ^j` applied to the e and f blocks of a one-ring vector (`(Ĉ x)_i = x_{i+1}`),
/// and `vertex_factor` times the vertex weight.
fn circulant(space: EvNeighbourhood, x: &[f64], coefficients: &[f64], vertex_factor: f64) -> Vec<f64> {
    let n = space.n;
    let mut out = vec![0.0; space.len()];
    out[0] = vertex_factor * x[0];
    for block in 0..2 {
        for i in 0..n {
            out[1 + block * n + i] = (0..n).map(|j| coefficients[j] * x[1 + block * n + (i + j) % n]).sum();
        }
    }
    out
}

/// The G1 masks of patch 1 (`net[i][j]`, 6×6) over the EV neighbourhood.
pub fn g1_patch1(n: usize, strategy: Strategy) -> MaskNet {
    let space = EvNeighbourhood::new(n);
    let acc5 = acc5_patch1(space);
    if n == 4 {
        return acc5; // the regular case: ACC5 is the bicubic B-spline, already C2
    }
    let a0 = 2.0 * (2.0 * PI / n as f64).cos();
    let m = |i: usize, j: usize| acc5[i][j].as_slice();
    let rotate = |x: &[f64], s: isize| space.rotate(x, s);

    // Order 0.
    let m00 = acc5[0][0].clone();

    // Order 1: M10 = M00 + projection of (M̲10 − M00) onto ker(−a0 I + C + C⁻¹), eq. (15)–(16).
    let difference = combine(&[(1.0, m(1, 0)), (-1.0, &m00)]);
    let mut m10 = m00.clone();
    for block in 0..2 {
        for trig in [f64::cos, f64::sin] {
            let mut k = vec![0.0; space.len()];
            for i in 1..=n {
                k[1 + block * n + i - 1] = trig(2.0 * PI * i as f64 / n as f64);
            }
            let mu = dot(&difference, &k) / dot(&k, &k);
            for (x, y) in m10.iter_mut().zip(&k) {
                *x += mu * y;
            }
        }
    }
    let m10 = space.one_ring_part(&m10);

    // Order 2.
    let alternating: Vec<f64> = (0..n).map(|i| if i % 2 == 0 { 1.0 } else { -1.0 }).collect();
    let (m20, m11) = match strategy.second_order {
        SecondOrder::Circulant => {
            // Eq. (18) with the new M10 (docs/scheme.md, "Misprints corrected", 1).
            let m20 = space.one_ring_part(&combine(&[(-0.1, &m00), (0.5, &m10), (1.0, m(3, 0)), (-0.5, m(4, 0)), (0.1, m(5, 0))]));
            let w: Vec<Vec<f64>> = (0..2)
                .map(|block| {
                    let mut w = vec![0.0; space.len()];
                    w[1 + block * n..1 + (block + 1) * n].copy_from_slice(&alternating);
                    w
                })
                .collect();
            let m20 = if n % 2 == 0 {
                // Corollary 2: the closest mask satisfying the vertex enclosure relation (21).
                let mut projected = m20.clone();
                for w in &w {
                    let c = dot(&m20, w) / dot(w, w);
                    for (x, y) in projected.iter_mut().zip(w) {
                        *x -= c * y;
                    }
                }
                projected
            } else {
                m20
            };
            // Eq. (17): (I + C) M11 = d.
            let d = combine(&[(a0 / 5.0, &m00), (-(a0 - 2.0), &m10), (4.0 * a0 / 5.0, &m20)]);
            let m11 = if n % 2 == 1 {
                // Proposition 2: B̂⁻¹ = ½ Σ_j (−1)^(j−1) Ĉ^(j−1).
                let coefficients: Vec<f64> = alternating.iter().map(|s| 0.5 * s).collect();
                circulant(space, &d, &coefficients, 0.5)
            } else {
                // Proposition 3 / Corollary 3: B_1 d plus the w-components of M̲11.
                let coefficients: Vec<f64> =
                    (0..n).map(|j| alternating[j] * (n as f64 - 2.0 * j as f64 - 1.0) / (2.0 * n as f64)).collect();
                let mut m11 = circulant(space, &d, &coefficients, 0.5);
                for w in &w {
                    let c = dot(m(1, 1), w) / dot(w, w);
                    for (x, y) in m11.iter_mut().zip(w) {
                        *x += c * y;
                    }
                }
                m11
            };
            (m20, m11)
        }
        SecondOrder::Direct => {
            // Eq. (29).
            let m11_previous = rotate(m(1, 1), 1);
            let m20 = combine(&[(-0.25, &m00), (5.0 * (a0 - 2.0) / (4.0 * a0), &m10), (5.0 / (4.0 * a0), m(1, 1)), (5.0 / (4.0 * a0), &m11_previous)]);
            (space.one_ring_part(&m20), acc5[1][1].clone())
        }
    };

    // Orders 3 and 4 (Section 5.3).
    let m30 = combine(&[(0.1, &m00), (-0.5, &m10), (1.0, &m20), (0.5, m(4, 0)), (-0.1, m(5, 0))]);
    let r = combine(&[(-0.1 * a0, &m00), (0.5 * a0, &m10), (-(a0 - 2.0), &m20), (0.6 * a0, &m30)]);
    let r_tilde = combine(&[(0.1 * a0, &m00), (-0.5 * a0, &m10), (a0, &m20), (-(a0 - 2.0), &m30), (0.4 * a0, m(4, 0))]);
    // Eq. (31) with its corrected second line: M_ij⁽⁰⁾ = r − M_ji.
    let split = |rhs: &[f64], acc_ji: &[f64], acc_ij_previous: &[f64]| -> (Vec<f64>, Vec<f64>) {
        let m_ji = match strategy.theta {
            Theta::Finite(t) => combine(&[(1.0 / (t + 1.0), rhs), (t / (t + 1.0), acc_ji), (-1.0 / (t + 1.0), acc_ij_previous)]),
            Theta::Infinite => acc_ji.to_vec(),
        };
        let m_ij_previous = combine(&[(1.0, rhs), (-1.0, &m_ji)]);
        (m_ji, rotate(&m_ij_previous, -1))
    };
    let (m21, m12) = split(&r, m(2, 1), &rotate(m(1, 2), 1));
    let (m31, m13) = split(&r_tilde, m(3, 1), &rotate(m(1, 3), 1));

    let mut net = acc5;
    net[0][0] = m00;
    net[0][1] = rotate(&m10, -1);
    net[0][2] = rotate(&m20, -1);
    net[0][3] = rotate(&m30, -1);
    net[1][0] = m10;
    net[2][0] = m20;
    net[3][0] = m30;
    net[1][1] = m11;
    net[2][1] = m21;
    net[1][2] = m12;
    net[3][1] = m31;
    net[1][3] = m13;
    net
}

/// Patch-1 masks restricted to the 2N+8 stencil, `net[i][j]` (shared, computed once).
pub type StencilMasks = Arc<Vec<Vec<Vec<f64>>>>;

/// The G1 masks of patch 1 over its 2N+8 stencil, from a process-wide cache.
pub fn g1_stencil_masks(n: usize, strategy: Strategy) -> StencilMasks {
    static CACHE: OnceLock<Mutex<HashMap<(usize, (SecondOrder, u64)), StencilMasks>>> = OnceLock::new();
    let cache = CACHE.get_or_init(Default::default);
    if let Some(masks) = cache.lock().unwrap().get(&(n, strategy.key())) {
        return masks.clone();
    }
    let space = EvNeighbourhood::new(n);
    let restricted = space.net_to_patch_stencil(&g1_patch1(n, strategy)).expect("patch-1 masks use only the 2N+8 stencil");
    let masks = Arc::new(restricted);
    cache.lock().unwrap().insert((n, strategy.key()), masks.clone());
    masks
}
