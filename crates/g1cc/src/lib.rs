//! g1cc: Catmull–Clark control meshes to CAD-ready polynomial Bézier surfaces, bicubic on
//! regular faces and exactly G1 biquintic around extraordinary vertices (Marsala, Mantzaflaris,
//! Mourrain, CAGD 99, 2022).
//!
//! Layers, each depending only on those above it in this list:
//! - [`mesh`]: polygon meshes, half-edge topology, validation, one-rings and stencils, readers;
//! - [`subdivision`]: Catmull–Clark refinement and limit masks;
//! - [`schemes`]: every mask (Catmull–Clark limit, ACC3, ACC5, the G1 masks of interior and
//!   boundary EVs) as pure functions of a valence or fan;
//! - [`stencils`]: the smoothing operator S, assembled from a mesh and a scheme;
//! - [`patches`]: Bézier patches, evaluation, tessellation, the built `Surface`;
//! - [`analysis`], [`export`], [`iga`]: consumers of patches (quality measures; files;
//!   isogeometric analysis on the basis of S);
//! - [`cpu`]: the choice of vector kernels, used by any layer.
//!
//! From a cage to a G1 surface, its points and a STEP file:
//!
//! ```
//! use g1cc::mesh::{primitives, Mesh};
//! use g1cc::patches::{BuildOptions, Surface};
//!
//! // A cube: eight extraordinary vertices of valence 3; the default scheme is the paper's G1
//! // construction (CS-S), after the preparation step its precondition needs (one face of the
//! // cube may not hold two EVs).
//! let cage = Mesh::new(primitives::cube())?;
//! let surface = Surface::build(&cage, BuildOptions::default())?;
//! assert_eq!(surface.preparation().steps, 1);
//! assert_eq!(surface.patches().patch_count(), 24);
//!
//! // Patch 0 at (u, v) = (0.5, 0.5), with first derivatives.
//! let point = surface.patches().evaluate(0, 0.5, 0.5, 1);
//! assert!(point.p.iter().chain(&point.pu).all(|x| x.is_finite()));
//!
//! let path = std::env::temp_dir().join(format!("g1cc-doctest-{}.step", std::process::id()));
//! g1cc::export::save_surface(&surface, &path, &Default::default())?;
//! assert!(std::fs::read_to_string(&path)?.starts_with("ISO-10303-21;"));
//! std::fs::remove_file(&path)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![warn(missing_docs)]

pub mod analysis;
pub mod cpu;
pub mod export;
pub mod iga;
pub mod mesh;
pub mod patches;
pub mod schemes;
pub mod stencils;
pub mod subdivision;
