//! Stencils layer: the smoothing operator S (mesh vertices → Bézier control points), assembled
//! from a mesh and a scheme, and its application.

pub mod acc3_assembly;
pub mod g1_assembly;
pub mod operator;
pub mod shared_rings;

pub use acc3_assembly::assemble_acc3;
pub use g1_assembly::{assemble_g1, two_face_corner_fans, valence_two_vertices};
pub use operator::{PatchMask, SmoothingOperator};
