//! Sharp features of a mesh, as OpenSubdiv's `Sdc` defines them: edge sharpness (creases),
//! vertex sharpness (corners), holes, and the boundary interpolation mode.
//!
//! Sharpness is a non-negative `f32` (OpenSubdiv's precision, so that fractional weights agree
//! with it bit for bit): 0 is smooth, [`INFINITELY_SHARP`] (10) or more is infinitely sharp, and
//! a value in between is semi-sharp: it loses 1 at each Catmull–Clark step. `docs/conventions.md`
//! ("Creases, corners and holes") states the rules these values drive.
//!
//! [`Features`] is the input form (vertex pairs, as files and Python give them); a [`super::Mesh`]
//! turns it into [`Sharpness`], indexed by half-edge, vertex and face, at validation.

use serde::Serialize;

use super::ids::{FaceId, HalfEdgeId, VertexId};

/// Sharpness at and above which a feature never smooths out (OpenSubdiv's `SHARPNESS_INFINITE`).
pub const INFINITELY_SHARP: f32 = 10.0;

/// The most Catmull–Clark steps `prepare` spends by default on turning semi-sharp creases
/// smooth or infinitely sharp: each step quadruples the faces, and a crease of sharpness 3 is
/// within an eighth of a face of an infinitely sharp one. Creases still semi-sharp after them
/// are made infinitely sharp in the patches (and counted in the build's report); a build may
/// ask for up to [`MAX_CREASE_STEPS`].
pub const DEFAULT_CREASE_STEPS: usize = 3;

/// The crease steps after which no crease is semi-sharp (each step takes 1 from every
/// sharpness below [`INFINITELY_SHARP`]): more would never be taken.
pub const MAX_CREASE_STEPS: usize = INFINITELY_SHARP as usize;

/// What happens on the boundary, as OpenSubdiv's `VTX_BOUNDARY_EDGE_ONLY` and
/// `VTX_BOUNDARY_EDGE_AND_CORNER`: boundary edges are infinitely sharp in both.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub enum BoundaryInterpolation {
    /// The boundary polygon, corners included, gives one smooth cubic B-spline curve. This is
    /// the default because the ACC3 and G1 Bézier boundary rules (`docs/scheme.md`) use it.
    #[default]
    EdgeOnly,
    /// Corners (boundary vertices with one face) are interpolated (kept sharp).
    EdgeAndCorner,
}

impl BoundaryInterpolation {
    /// The mode of an OpenSubdiv `t interpolateboundary 1/0/0 m` tag, numbered as OpenSubdiv's
    /// own OBJ reader (`regression/common/far_utils.h`) and RenderMan number it: 1 edges and
    /// corners, 2 edges only. 0 ("none": boundary faces are not part of the surface) is `None`.
    pub fn from_tag(mode: i64) -> Option<Self> {
        match mode {
            1 => Some(Self::EdgeAndCorner),
            2 => Some(Self::EdgeOnly),
            _ => None,
        }
    }

    /// The rule names every front end accepts, in the order edge-only, edge-and-corner.
    pub const NAMES: [&'static str; 2] = ["edge-only", "edge-and-corner"];

    /// "edge-only" or "edge-and-corner".
    pub fn name(self) -> &'static str {
        match self {
            Self::EdgeOnly => Self::NAMES[0],
            Self::EdgeAndCorner => Self::NAMES[1],
        }
    }

    /// The rule called `name` ([`BoundaryInterpolation::NAMES`]).
    pub fn from_name(name: &str) -> Result<Self, String> {
        match name {
            "edge-only" => Ok(Self::EdgeOnly),
            "edge-and-corner" => Ok(Self::EdgeAndCorner),
            other => Err(format!("boundary must be 'edge-only' or 'edge-and-corner', not {other:?}")),
        }
    }

    /// The tag value [`BoundaryInterpolation::from_tag`] reads.
    pub fn tag(self) -> i64 {
        match self {
            Self::EdgeAndCorner => 1,
            Self::EdgeOnly => 2,
        }
    }
}

/// A creased edge, by its two vertices (either order).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Crease {
    /// Its two vertices (0-based).
    pub vertices: [u32; 2],
    /// Its sharpness: Catmull–Clark steps it stays sharp for (`INFINITELY_SHARP`: always).
    pub sharpness: f32,
}

/// A sharp vertex (a corner).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Corner {
    /// The vertex (0-based).
    pub vertex: u32,
    /// Its sharpness, as a crease's.
    pub sharpness: f32,
}

/// The sharp features given with a mesh. Validated against the topology by `Mesh::new`.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Features {
    /// Creased edges.
    pub creases: Vec<Crease>,
    /// Sharp vertices.
    pub corners: Vec<Corner>,
    /// Faces that are not part of the surface (their vertices still act on their neighbours).
    pub holes: Vec<u32>,
    /// The boundary rule the mesh asks for (`t interpolateboundary`), if it says.
    pub boundary: Option<BoundaryInterpolation>,
}

/// A sharpness value as stored: ≥ 0, and at most [`INFINITELY_SHARP`] (larger values, `inf`
/// included, mean the same and are stored as 10). The error says what is wrong with any other.
pub fn checked_sharpness(value: f64) -> Result<f32, String> {
    if value.is_nan() {
        return Err("sharpness is NaN".into());
    }
    if value < 0.0 {
        return Err(format!("sharpness {value} is negative (0 is smooth, 10 or more infinitely sharp)"));
    }
    Ok(if value >= INFINITELY_SHARP as f64 { INFINITELY_SHARP } else { value as f32 })
}

/// OpenSubdiv's `Crease::decrementSharpness`: the sharpness of a feature's children after one
/// Catmull–Clark step.
#[inline]
pub fn decremented(sharpness: f32) -> f32 {
    if sharpness <= 0.0 {
        0.0
    } else if sharpness >= INFINITELY_SHARP {
        INFINITELY_SHARP
    } else if sharpness > 1.0 {
        sharpness - 1.0
    } else {
        0.0
    }
}

/// The sharp features of a validated mesh, by element. An empty vector means "all smooth" (so a
/// mesh without features stores nothing).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sharpness {
    /// Per half-edge (twins agree); boundary half-edges hold what was given (0 unless tagged),
    /// the boundary rule makes them sharp.
    pub halfedge: Vec<f32>,
    /// Per vertex.
    pub vertex: Vec<f32>,
    /// Per face: whether it is a hole.
    pub hole: Vec<bool>,
    /// The boundary rule the mesh asks for, if it says.
    pub boundary: Option<BoundaryInterpolation>,
}

impl Sharpness {
    /// The sharpness of `h`'s edge (0: smooth).
    #[inline]
    pub fn halfedge(&self, h: HalfEdgeId) -> f32 {
        self.halfedge.get(h.index()).copied().unwrap_or(0.0)
    }
    /// The sharpness of vertex `v` (0: none of its own).
    #[inline]
    pub fn vertex(&self, v: VertexId) -> f32 {
        self.vertex.get(v.index()).copied().unwrap_or(0.0)
    }
    /// Whether face `f` is a hole.
    #[inline]
    pub fn is_hole(&self, f: FaceId) -> bool {
        self.hole.get(f.index()).copied().unwrap_or(false)
    }
    /// Whether any edge or vertex is sharp (holes and the boundary mode aside).
    pub fn has_sharp_elements(&self) -> bool {
        self.halfedge.iter().any(|&s| s > 0.0) || self.vertex.iter().any(|&s| s > 0.0)
    }
    /// The largest sharpness below [`INFINITELY_SHARP`] of any edge or vertex (0 when none is
    /// semi-sharp): how many Catmull–Clark steps, rounded up, until all are 0 or infinite.
    pub fn largest_semi_sharpness(&self) -> f32 {
        self.halfedge.iter().chain(&self.vertex).copied().filter(|&s| s < INFINITELY_SHARP).fold(0.0, f32::max)
    }
}
