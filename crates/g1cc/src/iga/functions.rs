//! The basis functions that are nonzero on one patch, and the surface derivatives of a function
//! from its parametric ones.

use crate::patches::bezier::{PatchBasis, PointDerivatives};
use crate::patches::evaluation::ParameterBasis;
use crate::patches::Surface;
use crate::stencils::operator::Stencil;

/// A scalar function's value and parametric derivatives at one (u, v), in the order
/// `[φ, φ_u, φ_v, φ_uu, φ_uv, φ_vv]`.
pub type Jet = [f64; 6];

/// The functions of the basis that are nonzero on one patch, one per stencil slot s of the
/// patch's row block S_p of the smoothing operator: `ψ_s = Σ_r S_p[r, s] B_r`. A stencil may
/// name a vertex twice; its basis function on the patch is then the sum of its slots'.
///
/// A B-spline patch (a regular face) has the 16 vertices of its 4×4 grid as stencil and the
/// cubic B-splines `N_a(u) N_b(v)` as its ψ (the same polynomials as S_p times the Bernstein
/// basis, without the conversion).
pub struct PatchFunctions<'a> {
    kind: PatchBasis,
    stencil: Stencil<'a>,
    /// (control point, slot, weight) of S_p; empty for a B-spline patch (ψ_s = B_s).
    entries: &'a [(u16, u32, f64)],
    /// The number of basis polynomials along one direction: d + 1, or 4 for the B-splines.
    width: usize,
}

impl<'a> PatchFunctions<'a> {
    /// The functions nonzero on patch `patch` of `surface`.
    pub fn new(surface: &'a Surface, patch: usize) -> Self {
        let operator = surface.operator();
        let kind = surface.patches().evaluation_basis(patch);
        let stencil = operator.stencil(patch);
        let (entries, width) = match kind {
            PatchBasis::CubicBSpline => (&[][..], 4),
            PatchBasis::Bernstein(d) => (&operator.mask(patch).entries[..], d as usize + 1),
        };
        Self { kind, stencil, entries, width }
    }

    /// How many slot functions the patch has (its stencil's length).
    pub fn len(&self) -> usize {
        self.stencil.len()
    }
    /// Whether the patch has no function (never for a built surface).
    pub fn is_empty(&self) -> bool {
        self.stencil.is_empty()
    }
    /// The mesh vertex (of `Surface::mesh`) slot `s` belongs to.
    pub fn vertex(&self, slot: usize) -> u32 {
        self.stencil[slot]
    }
    /// The mesh vertex of every slot, in slot order.
    pub fn vertices(&self) -> &[u32] {
        &self.stencil
    }

    /// The jets of every slot function at (u, v), written over `out[..self.len()]`.
    pub fn jets(&self, u: f64, v: f64, out: &mut [Jet]) {
        let (bu, bv) = (ParameterBasis::new(self.kind, u), ParameterBasis::new(self.kind, v));
        let jet = |r: usize| -> Jet {
            let (i, j) = (r / self.width, r % self.width);
            [
                bu.value[i] * bv.value[j],
                bu.first[i] * bv.value[j],
                bu.value[i] * bv.first[j],
                bu.second[i] * bv.value[j],
                bu.first[i] * bv.first[j],
                bu.value[i] * bv.second[j],
            ]
        };
        let out = &mut out[..self.len()];
        if self.entries.is_empty() {
            for (r, slot) in out.iter_mut().enumerate() {
                *slot = jet(r);
            }
            return;
        }
        out.fill([0.0; 6]);
        for &(r, slot, w) in self.entries {
            let b = jet(r as usize);
            for (target, value) in out[slot as usize].iter_mut().zip(b) {
                *target += w * value;
            }
        }
    }

    /// The surface point and its parametric derivatives from the slot jets: the geometry is the
    /// function whose coefficients are the vertex positions (`positions` of `Surface::mesh`).
    pub fn geometry(&self, jets: &[Jet], positions: &[[f64; 3]]) -> PointDerivatives {
        let mut d = [[0.0; 3]; 6];
        for (slot, jet) in jets[..self.len()].iter().enumerate() {
            let x = positions[self.stencil[slot] as usize];
            for (k, derivative) in d.iter_mut().enumerate() {
                for c in 0..3 {
                    derivative[c] += jet[k] * x[c];
                }
            }
        }
        PointDerivatives { p: d[0], pu: d[1], pv: d[2], puu: d[3], puv: d[4], pvv: d[5] }
    }
}

/// The metric of the surface at one point, for the surface derivatives of functions there.
///
/// With tangents x_u, x_v, metric g = [[E, F], [F, G]] and dual tangents
/// `a^u = (G x_u − F x_v) / det g`, `a^v = (E x_v − F x_u) / det g` (so a^i · x_j = δ_ij):
/// - surface gradient `∇φ = φ_u a^u + φ_v a^v`;
/// - covariant Hessian `h_ij = φ_ij − x_ij · ∇φ` (the Christoffel terms Γ^k_ij φ_k are
///   `x_ij · a^k φ_k`), the tangential Hessian `Σ h_ij a^i ⊗ a^j` (3×3), and
/// - Laplace–Beltrami `Δφ = g^ij h_ij`, with `g^ij = a^i · a^j`.
///
/// On a planar surface these are the gradient, Hessian and Laplacian of the plane.
#[derive(Clone, Copy, Debug)]
pub struct TangentFrame {
    dual_u: [f64; 3],
    dual_v: [f64; 3],
    second: [[f64; 3]; 3],
    /// `|x_u × x_v|`: area element of the parametrisation.
    pub area: f64,
    /// The surface point.
    pub point: [f64; 3],
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

impl TangentFrame {
    /// None where the tangents are parallel or vanish (det g is zero to round-off relative to
    /// |x_u|² |x_v|²), so that no surface gradient exists.
    pub fn new(d: &PointDerivatives) -> Option<Self> {
        let (e, f, g) = (dot(d.pu, d.pu), dot(d.pu, d.pv), dot(d.pv, d.pv));
        let det = e * g - f * f;
        if !det.is_finite() || det <= 1e-24 * e * g {
            return None;
        }
        let combine = |a: f64, x: [f64; 3], b: f64, y: [f64; 3]| std::array::from_fn(|c| (a * x[c] + b * y[c]) / det);
        Some(Self {
            dual_u: combine(g, d.pu, -f, d.pv),
            dual_v: combine(e, d.pv, -f, d.pu),
            second: [d.puu, d.puv, d.pvv],
            area: det.sqrt(),
            point: d.p,
        })
    }

    /// The surface gradient of a function with parametric derivatives `jet`.
    pub fn gradient(&self, jet: &Jet) -> [f64; 3] {
        std::array::from_fn(|c| jet[1] * self.dual_u[c] + jet[2] * self.dual_v[c])
    }

    /// Covariant Hessian (h_uu, h_uv, h_vv) and the gradient it used.
    fn covariant_hessian(&self, jet: &Jet) -> ([f64; 3], [f64; 3]) {
        let gradient = self.gradient(jet);
        let h = std::array::from_fn(|k| jet[3 + k] - dot(self.second[k], gradient));
        (h, gradient)
    }

    /// The Laplace–Beltrami of a function with parametric derivatives `jet`.
    pub fn laplacian(&self, jet: &Jet) -> f64 {
        let (h, _) = self.covariant_hessian(jet);
        let (guu, guv, gvv) = (dot(self.dual_u, self.dual_u), dot(self.dual_u, self.dual_v), dot(self.dual_v, self.dual_v));
        guu * h[0] + 2.0 * guv * h[1] + gvv * h[2]
    }

    /// The tangential Hessian, row-major 3×3 (symmetric).
    pub fn hessian(&self, jet: &Jet) -> [[f64; 3]; 3] {
        let (h, _) = self.covariant_hessian(jet);
        let (a, b) = (self.dual_u, self.dual_v);
        std::array::from_fn(|r| std::array::from_fn(|c| h[0] * a[r] * a[c] + h[1] * (a[r] * b[c] + b[r] * a[c]) + h[2] * b[r] * b[c]))
    }

    /// The inverse metric (g^uu, g^uv, g^vv).
    pub fn metric_inverse(&self) -> [f64; 3] {
        [dot(self.dual_u, self.dual_u), dot(self.dual_u, self.dual_v), dot(self.dual_v, self.dual_v)]
    }
}
