//! g1cc: Catmull–Clark control meshes to CAD-ready polynomial Bézier surfaces, bicubic on
//! regular faces and exactly G1 biquintic around extraordinary vertices (Marsala, Mantzaflaris,
//! Mourrain, CAGD 99, 2022).
//!
//! Layers, each depending only on those above it in this list:
//! - [`mesh`]: polygon meshes, half-edge topology, validation, one-rings and stencils, readers;
//! - [`subdivision`]: Catmull–Clark refinement and limit masks;
//! - [`schemes`]: per-valence masks (ACC3);
//! - [`stencils`]: the smoothing operator S, assembled from a mesh and a scheme;
//! - [`patches`]: Bézier patches, evaluation, tessellation, the built `Surface`;
//! - [`analysis`], [`export`], [`iga`]: consumers of patches (quality measures; files;
//!   isogeometric analysis on the basis of S);
//! - [`cpu`]: the choice of vector kernels, used by any layer.

pub mod analysis;
pub mod cpu;
pub mod export;
pub mod iga;
pub mod mesh;
pub mod patches;
pub mod schemes;
pub mod stencils;
pub mod subdivision;
