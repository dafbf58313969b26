//! Schemes layer: per-valence masks that turn a vertex neighbourhood into Bézier control
//! points (ACC3, ACC5, and the paper's G1 masks for every strategy), computed once and cached. Masks know
//! nothing of a particular mesh: they are weights over ring vectors (`docs/conventions.md`).

pub mod acc3;
pub mod acc5;
pub mod ev_neighbourhood;
pub mod frames;
pub mod g1;
pub mod g1_boundary;
