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
