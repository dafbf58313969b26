//! Subdivision layer: Catmull–Clark refinement and its exact limit masks (the reference surface
//! every approximation is measured against), and `prepare`, which refines until the paper's
//! precondition holds.

pub mod catmull_clark;
pub mod limit;
pub mod prepare;

pub use catmull_clark::{refine, refine_levels, refine_positions, vertex_rules, BoundaryInterpolation, VertexRule};
pub use limit::{limit_frames, limit_points, LimitFrames};
pub use prepare::{patch_mesh, prepare, prepare_for, FeatureReport, PrepareReport, DEFAULT_CREASE_STEPS, MAX_CREASE_STEPS};
