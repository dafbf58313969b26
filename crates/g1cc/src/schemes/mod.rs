//! Schemes layer: per-valence masks that turn a vertex neighbourhood into Bézier control
//! points (ACC3 now; ACC5 and the paper's G1 masks next), computed once and cached. Masks know
//! nothing of a particular mesh: they are weights over ring vectors (`docs/conventions.md`).

pub mod acc3;
pub mod frames;
