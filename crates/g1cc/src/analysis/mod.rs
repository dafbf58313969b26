//! Analysis layer: the paper's quality measures (Section 6), read from a built surface and
//! never changing it: continuity across edges (`edges`) and distance to the exact
//! Catmull–Clark limit (`limit_distance`).

pub mod edges;
pub mod limit_distance;

pub use edges::{edge_quality, edge_quality_of, EdgeQuality, SurfaceQuality, VertexQuality};
pub use limit_distance::{limit_distance, limit_errors, project, LimitDistance, LimitDistanceStudy, LimitErrors, LimitErrorsStudy};
