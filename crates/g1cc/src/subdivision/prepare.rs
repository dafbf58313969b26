//! `prepare`: Catmull–Clark steps until the paper's precondition holds (all quads, at most one
//! extraordinary vertex per face, regular first rings). One step suffices for an all-quad mesh,
//! two for a polygon mesh whose non-quad faces touch extraordinary vertices or the boundary.

use serde::Serialize;

use super::catmull_clark::{refine, BoundaryInterpolation};
use crate::mesh::precondition;
use crate::mesh::{Mesh, MeshError, MeshResult};

/// The steps taken, and for each step why it was needed.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct PrepareReport {
    pub steps: usize,
    pub reasons: Vec<Vec<String>>,
}

/// More steps than this would mean the precondition logic is broken, not the mesh.
const MAX_STEPS: usize = 3;

pub fn prepare(mesh: &Mesh, boundary: BoundaryInterpolation) -> MeshResult<(Mesh, PrepareReport)> {
    let mut current = mesh.clone();
    let mut report = PrepareReport::default();
    loop {
        let check = precondition::check(&current);
        if check.holds() {
            return Ok((current, report));
        }
        if report.steps == MAX_STEPS {
            return Err(MeshError::Invalid(format!(
                "the precondition still fails after {MAX_STEPS} Catmull–Clark steps: {}",
                check.reasons().join("; ")
            )));
        }
        report.reasons.push(check.reasons());
        current = refine(&current, boundary)?;
        report.steps += 1;
    }
}
