//! `prepare`: Catmull–Clark steps until a scheme can use the mesh. For the G1 scheme that is
//! the paper's precondition (all quads, at most one extraordinary vertex per face, regular
//! first rings): one step suffices for an all-quad mesh, two for a polygon mesh whose non-quad
//! faces touch extraordinary vertices or the boundary. A mesh with sharp features also takes the
//! steps that turn its semi-sharp creases smooth or infinitely sharp (up to a budget), and the
//! precondition is checked on the mesh the patches see: cut along its creases
//! ([`patch_mesh`]).

use serde::Serialize;

use super::catmull_clark::{refine, BoundaryInterpolation, VertexEdges, VertexRule};
use crate::mesh::precondition::{self, PreconditionReport};
use crate::mesh::sheets::{cut_along, CutMesh};
use crate::mesh::{Mesh, MeshError, MeshResult};

/// The steps taken, and for each step why it was needed; and how the sharp features reached
/// the patches.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct PrepareReport {
    /// Catmull–Clark steps taken.
    pub steps: usize,
    /// Per step, why it was needed.
    pub reasons: Vec<Vec<String>>,
    /// What became of the sharp features.
    pub features: FeatureReport,
}

/// What became of the sharp features of the prepared mesh in the patches (all zero for a mesh
/// without any).
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct FeatureReport {
    /// Crease edges the patches are cut along (each side gets boundary rules there).
    pub cut_edges: usize,
    /// Crease edges still semi-sharp when the crease steps ran out, made infinitely sharp (in
    /// the prepared mesh too; cut unless they end at darts).
    pub semi_sharp_made_sharp: usize,
    /// Crease edges of chains that end inside the surface (at darts): the patches are smooth
    /// across them (the refined control points keep their crease).
    pub smoothed_dart_edges: usize,
    /// Sharp vertices on no cut and not on the boundary: the patches are smooth there.
    pub smoothed_corners: usize,
    /// Vertices the patches interpolate as corners.
    pub corners: usize,
    /// Corners of two faces whose fans keep ACC3 patches in the G1 surface (C0 across their
    /// inner edge), because a face is shared with another fan (`stencils::two_face_corner_fans`;
    /// filled in by the G1 build).
    pub c0_corner_fans: usize,
    /// Hole faces, which make no patches.
    pub hole_faces: usize,
}

pub use crate::mesh::features::{DEFAULT_CREASE_STEPS, MAX_CREASE_STEPS};

/// More steps than this beyond the crease steps would mean the precondition logic is broken,
/// not the mesh.
const MAX_STEPS: usize = 3;

/// The mesh the patch schemes see for `mesh`: cut along every sharp edge (semi-sharp ones
/// count as infinitely sharp) except chains that end inside the surface, with the vertices whose
/// rule is a corner marked sharp, and without its hole faces; `None` when nothing needs cutting,
/// marking or leaving out (a mesh without features under the edge-only rule).
pub fn patch_mesh(mesh: &Mesh, boundary: BoundaryInterpolation) -> MeshResult<Option<(CutMesh, FeatureReport)>> {
    let sharpness = mesh.sharpness();
    if !sharpness.has_sharp_elements() && sharpness.hole.is_empty() && boundary == BoundaryInterpolation::EdgeOnly {
        return Ok(None);
    }
    let topology = mesh.topology();
    let mut cut: Vec<bool> =
        topology.halfedges().map(|h| !topology.is_boundary_halfedge(h) && sharpness.halfedge(h) > 0.0).collect();
    // A cut must not end inside the surface: an interior vertex with one cut edge (a dart)
    // gives that edge back, which may leave its other end with one, and so on.
    let mut cuts_at = vec![0usize; mesh.vertex_count()];
    for h in topology.halfedges() {
        if cut[h.index()] {
            cuts_at[topology.origin(h).index()] += 1;
        }
    }
    let mut report = FeatureReport::default();
    let mut loose: Vec<_> =
        topology.vertices().filter(|&v| cuts_at[v.index()] == 1 && !topology.is_boundary_vertex(v)).collect();
    while let Some(v) = loose.pop() {
        // Only interior half-edges are cut, so the cut one has a twin.
        let Some((h, t)) = topology.outgoing(v).find(|&h| cut[h.index()]).and_then(|h| Some((h, topology.twin(h)?))) else {
            continue;
        };
        let w = topology.dest(h);
        cut[h.index()] = false;
        cut[t.index()] = false;
        cuts_at[v.index()] -= 1;
        cuts_at[w.index()] -= 1;
        report.smoothed_dart_edges += 1;
        if cuts_at[w.index()] == 1 && !topology.is_boundary_vertex(w) {
            loose.push(w);
        }
    }
    let corners: Vec<bool> = topology
        .vertices()
        .map(|v| {
            let corner =
                topology.is_used(v) && VertexEdges::of(topology, sharpness, boundary, v).rule() == VertexRule::Corner;
            let on_cut = topology.is_boundary_vertex(v) || cuts_at[v.index()] >= 2;
            if corner && !on_cut {
                report.smoothed_corners += 1;
            }
            corner && on_cut
        })
        .collect();
    report.corners = corners.iter().filter(|&&c| c).count();
    report.hole_faces = sharpness.hole.iter().filter(|&&h| h).count();
    report.cut_edges = topology.halfedges().filter(|&h| cut[h.index()] && topology.is_edge_representative(h)).count();
    Ok(Some((cut_along(mesh, &cut, &corners)?, report)))
}

/// Steps until the G1 scheme can use the mesh, with at most `crease_steps` (at most
/// [`MAX_CREASE_STEPS`]; [`DEFAULT_CREASE_STEPS`] is the builds' default) for semi-sharp creases.
pub fn prepare(mesh: &Mesh, boundary: BoundaryInterpolation, crease_steps: usize) -> MeshResult<(Mesh, PrepareReport)> {
    prepare_for(mesh, boundary, crease_steps, precondition::check)
}

/// Steps until `needs` holds on the mesh the patches see and no semi-sharp crease is left (or
/// `crease_steps` were taken: what is semi-sharp then is made infinitely sharp and counted).
/// Returns the prepared mesh (uncut) and the report. More than [`MAX_CREASE_STEPS`] crease
/// steps are never taken (no crease is semi-sharp after them).
pub fn prepare_for(
    mesh: &Mesh,
    boundary: BoundaryInterpolation,
    crease_steps: usize,
    needs: impl Fn(&Mesh) -> PreconditionReport,
) -> MeshResult<(Mesh, PrepareReport)> {
    let crease_steps = crease_steps.min(MAX_CREASE_STEPS);
    let mut current = mesh.clone();
    let mut report = PrepareReport::default();
    loop {
        let semi_sharpness = current.sharpness().largest_semi_sharpness();
        let crease_step = semi_sharpness > 0.0 && report.steps < crease_steps;
        let cut = patch_mesh(&current, boundary)?;
        let check = needs(cut.as_ref().map_or(&current, |(cut, _)| &cut.mesh));
        if check.holds() && !crease_step {
            report.features = cut.map(|(_, features)| features).unwrap_or_default();
            if semi_sharpness > 0.0 {
                // The crease steps are spent: what is still semi-sharp becomes infinitely sharp
                // in the mesh handed on (the patches already cut it so), and counted.
                let (sharpened, changed) = current.with_semi_sharp_made_infinite();
                current = sharpened;
                report.features.semi_sharp_made_sharp = changed;
            }
            return Ok((current, report));
        }
        if report.steps == crease_steps + MAX_STEPS {
            return Err(MeshError::PreparationDidNotConverge { steps: report.steps, reasons: check.reasons() });
        }
        let mut reasons = check.reasons();
        if crease_step {
            reasons.push(format!("semi-sharp creases are left (largest sharpness {semi_sharpness})"));
        }
        report.reasons.push(reasons);
        current = refine(&current, boundary)?;
        report.steps += 1;
    }
}
