//! Schemes layer: per-valence masks that turn a vertex neighbourhood into Bézier control
//! points (ACC3, ACC5, and the paper's G1 masks for every strategy), computed once and cached. Masks know
//! nothing of a particular mesh: they are weights over ring vectors (`docs/conventions.md`).

pub mod acc3;
pub mod acc5;
pub mod ev_neighbourhood;
pub mod frames;
pub mod g1;
pub mod g1_boundary;

use g1::Strategy;

/// Which approximation of the Catmull–Clark limit to build.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scheme {
    /// Loop & Schaefer's bicubic patches (C0 at extraordinary vertices).
    Acc3,
    /// The paper's surface: G1 biquintic patches around EVs, ACC3 elsewhere.
    G1(Strategy),
}

impl Scheme {
    /// The scheme names every front end accepts, in this order.
    pub const NAMES: [&'static str; 2] = ["acc3", "g1"];

    /// The most faces around one vertex the scheme builds patches for (refinement turns a face
    /// of N vertices into a vertex of N faces). Each patch at a vertex of N faces depends on
    /// its whole ring, so the N nets there take time N² (their memory is linear,
    /// `stencils::shared_rings`): at these limits a tessellation of one such face takes 30–40 s
    /// on one core (ACC3: three ring-wide rows a patch; G1: 36, and its masks themselves take
    /// time N²; `docs/reliability.md`).
    pub fn max_faces_around_a_vertex(self) -> usize {
        match self {
            Self::Acc3 => 1 << 16,
            Self::G1(_) => 1 << 14,
        }
    }

    /// The most faces around one boundary vertex (or a vertex on a crease or next to a hole,
    /// which become boundary vertices of the patches) the scheme builds patches for. The fan's
    /// corner masks depend on its position in the fan and span the fan, and G1 makes the whole
    /// fan's patches together over the union of their stencils: a fan of K faces takes memory
    /// K² and time K³ (G1 at K = 1000: 3.5 GB, 11 s; ACC3 at K = 8000: 10 s). At these limits
    /// the build takes about a second and G1 a quarter of a gigabyte.
    pub fn max_faces_around_a_boundary_vertex(self) -> usize {
        match self {
            Self::Acc3 => 1 << 12,
            Self::G1(_) => 1 << 8,
        }
    }

    /// "acc3" or "g1" (the strategy is named apart: [`Strategy::name`]).
    pub fn name(self) -> &'static str {
        match self {
            Self::Acc3 => "acc3",
            Self::G1(_) => "g1",
        }
    }

    /// The scheme called `name`, with the G1 strategy `strategy` and optional θ (ignored for ACC3).
    pub fn from_names(name: &str, strategy: &str, theta: Option<f64>) -> Result<Self, String> {
        match name {
            "acc3" => Ok(Self::Acc3),
            "g1" => Ok(Self::G1(Strategy::from_name(strategy, theta)?)),
            other => Err(format!("unknown scheme {other:?}; available: {}", quoted(&Self::NAMES))),
        }
    }
}

/// The mask families that are not a G1 strategy: the starting nets of the construction.
pub const BASELINE_NAMES: [&str; 2] = ["acc3", "acc5"];

/// `'a', 'b'` for error messages.
fn quoted(names: &[&str]) -> String {
    names.iter().map(|n| format!("'{n}'")).collect::<Vec<_>>().join(", ")
}
