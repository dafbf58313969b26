//! Patches layer: Bézier patches of any degree and their evaluation (positions, derivatives,
//! normals, curvatures), degree elevation, patch adjacency, tessellation, and the built
//! `Surface` that ties a mesh, its smoothing operator and its patches together.

pub mod adjacency;
pub mod bezier;
pub mod differential;
pub mod evaluation;
pub mod surface;
pub mod tessellation;

pub use adjacency::PatchAdjacency;
pub use bezier::{BezierPatches, NetScratch, PatchBasis, PointDerivatives};
pub use evaluation::{GridBases, ParameterBasis};
pub use surface::{BuildOptions, Scheme, Surface};
pub use tessellation::{tessellate, tessellate_with, Tessellation};
