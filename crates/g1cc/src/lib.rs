//! g1cc: Catmull–Clark control meshes to CAD-ready polynomial Bézier surfaces, bicubic on
//! regular faces and exactly G1 biquintic around extraordinary vertices (Marsala, Mantzaflaris,
//! Mourrain, CAGD 99, 2022).
//!
//! Layers, each depending only on those above it in this list:
//! - [`mesh`]: polygon meshes, half-edge topology, validation, one-rings and stencils, readers;
//! - [`subdivision`]: Catmull–Clark refinement and limit masks.

pub mod mesh;
pub mod subdivision;
