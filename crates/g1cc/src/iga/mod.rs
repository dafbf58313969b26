//! Isogeometric analysis on a built surface (a consumer layer, like `analysis` and `export`:
//! it reads the patches and S and changes neither).
//!
//! The basis is the one that makes the geometry: one function per vertex `w` of the prepared
//! mesh, `φ_w = Σ_r S[(p, r), w] B_r` on patch p (B_r the patch's Bernstein polynomials, or
//! the cubic B-splines of a regular face's 4×4 vertex grid, which are the same polynomials).
//! The geometry itself is `x = Σ_w x_w φ_w`. For a G1 surface every φ_w is C1 on the surface
//! (the argument is in `docs/iga.md`); for ACC3 it is only C0.
//!
//! - [`quadrature`]: Gauss–Legendre rules on [0, 1];
//! - [`functions`]: the functions nonzero on one patch, their parametric derivatives, and the
//!   surface gradient, Hessian and Laplace–Beltrami operator from them;
//! - [`assembly`]: mass, Laplace–Beltrami stiffness and bilaplacian matrices, load vectors,
//!   evaluation of a function given by its coefficients, and the basis at given points.

pub mod assembly;
pub mod functions;
pub mod quadrature;

pub use assembly::{
    assemble, basis_at_points, evaluate_function, integrate_against_basis, quadrature_points, Assembled, FunctionValues,
    Operator, QuadraturePoints, SparseRows,
};
pub use functions::{PatchFunctions, TangentFrame};
pub use quadrature::gauss_legendre;

use thiserror::Error;

/// What stops an analysis on a surface.
#[derive(Debug, Error, PartialEq)]
pub enum IgaError {
    /// The tangents of a patch are parallel (or vanish) at a point where an integrand or a
    /// surface derivative needs the metric: no surface gradient exists there.
    #[error("patch {patch} is degenerate at (u, v) = ({u}, {v}): its tangents are parallel there, so the surface metric is singular")]
    DegenerateMetric {
        /// The patch.
        patch: usize,
        /// The u parameter.
        u: f64,
        /// The v parameter.
        v: f64,
    },

    /// Coefficients (one per basis function) in a different number than the basis functions.
    #[error("{what} has {got} entries, but the surface has {expected} basis functions (one per vertex of the prepared mesh)")]
    CoefficientCount {
        /// What was being made or checked, in words.
        what: &'static str,
        /// The count expected.
        expected: usize,
        /// The count given.
        got: usize,
    },

    /// A point on a patch the surface does not have.
    #[error("point {index}: patch id {patch} is out of range (the surface has {patch_count} patches)")]
    PatchOutOfRange {
        /// Its position in the caller's arrays.
        index: usize,
        /// The patch id given.
        patch: i64,
        /// The patches of the surface.
        patch_count: usize,
    },

    /// A domain that names a patch the surface does not have.
    #[error("domain entry {index}: patch {patch} is out of range (the surface has {patch_count} patches)")]
    DomainOutOfRange {
        /// Its position in the caller's arrays.
        index: usize,
        /// The patch id given.
        patch: i64,
        /// The patches of the surface.
        patch_count: usize,
    },

    /// A domain whose patches are not in increasing order, each once.
    #[error("domain entry {index}: patch {patch} does not come after the entry before it (a domain lists patches in increasing order, each once)")]
    UnsortedDomain {
        /// Its position in the caller's arrays.
        index: usize,
        /// The patch id given.
        patch: i64,
    },

    /// A point outside the unit square of its patch.
    #[error("point {index}: (u, v) = ({u}, {v}) is not in [0, 1]²")]
    ParameterOutOfRange {
        /// Its position in the caller's arrays.
        index: usize,
        /// The u parameter.
        u: f64,
        /// The v parameter.
        v: f64,
    },

    /// Point arrays of different lengths.
    #[error("the point arrays differ in length: {patches} patch ids, {u} u, {v} v, {weights} weights")]
    LengthMismatch {
        /// Patch ids given.
        patches: usize,
        /// u values given.
        u: usize,
        /// v values given.
        v: usize,
        /// Weights given.
        weights: usize,
    },

    /// A Gauss rule of more points than there are tabulated, or none.
    #[error("a Gauss rule needs 1 to {max} points per direction, not {points}")]
    QuadratureOrder {
        /// Points asked for.
        points: usize,
        /// The most points a rule has.
        max: usize,
    },

    /// A result the machine's memory cannot hold (the message gives what and how much).
    #[error("{0}")]
    TooLarge(String),
}

/// The result of an analysis that can fail.
pub type IgaResult<T> = Result<T, IgaError>;
