//! The precondition of the paper (Section 3): all faces are quads, no face holds more than one
//! extraordinary vertex, and every extraordinary vertex's first ring is regular: no other EV
//! among the vertices of its faces and, for an interior EV, none of them on the boundary (the
//! 2N+8 stencil needs the full 3×3 neighbourhoods of its regular corners); for a boundary EV,
//! the ends of its inner edges are interior (the G1 relations (9)–(10) hold there).

use serde::Serialize;

use super::{FaceId, Mesh, VertexId};

/// What breaks the precondition, by face and vertex id; empty lists mean it holds.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct PreconditionReport {
    /// Faces that are not quads.
    pub non_quad_faces: Vec<u32>,
    /// Faces with two or more extraordinary vertices.
    pub faces_with_several_evs: Vec<u32>,
    /// EVs with another EV among the vertices of their faces, interior EVs with a boundary
    /// vertex among them, or boundary EVs with an inner edge ending on the boundary.
    pub evs_with_irregular_ring: Vec<u32>,
}

impl PreconditionReport {
    /// Whether the precondition holds (every list empty).
    pub fn holds(&self) -> bool {
        self.non_quad_faces.is_empty() && self.faces_with_several_evs.is_empty() && self.evs_with_irregular_ring.is_empty()
    }

    /// One sentence per broken condition, naming the first few offenders.
    pub fn reasons(&self) -> Vec<String> {
        fn listed(ids: &[u32]) -> String {
            let shown: Vec<String> = ids.iter().take(8).map(u32::to_string).collect();
            let more = if ids.len() > 8 { format!(", … ({} in all)", ids.len()) } else { String::new() };
            format!("{}{more}", shown.join(", "))
        }
        let mut reasons = Vec::new();
        if !self.non_quad_faces.is_empty() {
            reasons.push(format!("{} faces are not quads: {}", self.non_quad_faces.len(), listed(&self.non_quad_faces)));
        }
        if !self.faces_with_several_evs.is_empty() {
            reasons.push(format!(
                "{} faces hold two or more extraordinary vertices: {}",
                self.faces_with_several_evs.len(),
                listed(&self.faces_with_several_evs)
            ));
        }
        if !self.evs_with_irregular_ring.is_empty() {
            reasons.push(format!(
                "{} extraordinary vertices have another one, or the boundary, in their first ring: {}",
                self.evs_with_irregular_ring.len(),
                listed(&self.evs_with_irregular_ring)
            ));
        }
        reasons
    }
}

/// The paper's precondition on `mesh` (`docs/conventions.md`), visiting only the faces
/// around extraordinary vertices.
pub fn check(mesh: &Mesh) -> PreconditionReport {
    let topology = mesh.topology();
    let extraordinary = mesh.extraordinary_flags();
    let mut report = PreconditionReport::default();
    if !mesh.is_all_quads() {
        report.non_quad_faces = topology.faces().filter(|&f| topology.face_size(f) != 4).map(|f| f.0).collect();
    }
    // Everything asked is about the faces around EVs, so only those are visited: a mesh of a
    // million faces with a few dozen EVs costs a few hundred faces.
    let evs: Vec<VertexId> = topology.vertices().filter(|&v| extraordinary[v.index()]).collect();
    for &v in &evs {
        for h in topology.outgoing(v) {
            let f = topology.face(h);
            if topology.face_vertices(f).iter().filter(|&&w| extraordinary[w as usize]).count() >= 2 {
                report.faces_with_several_evs.push(f.0);
            }
        }
    }
    report.faces_with_several_evs.sort_unstable();
    report.faces_with_several_evs.dedup();
    for &v in &evs {
        let interior = !topology.is_boundary_vertex(v);
        let ring_breaks = topology.outgoing(v).any(|h| {
            topology
                .face_vertices(topology.face(h))
                .iter()
                .any(|&w| w != v.0 && (extraordinary[w as usize] || (interior && topology.is_boundary_vertex(VertexId(w)))))
        });
        let inner_edge_on_boundary = !interior
            && topology.outgoing(v).any(|h| !topology.is_boundary_halfedge(h) && topology.is_boundary_vertex(topology.dest(h)));
        if ring_breaks || inner_edge_on_boundary {
            report.evs_with_irregular_ring.push(v.0);
        }
    }
    report
}

/// How many Catmull–Clark steps `subdivision::prepare` will take, predicted from the topology
/// alone: after one step every face is a quad and the extraordinary vertices are the old
/// vertices (valences unchanged) and the centres of old non-quad faces. An old EV's new ring is
/// made of edge and face points, interior where it was; a centre's ring is its old face's
/// vertices and edge points. So a second step is needed exactly when a non-quad face has an
/// extraordinary vertex or a boundary vertex.
pub fn prepare_steps_needed(mesh: &Mesh, report: &PreconditionReport) -> usize {
    if report.holds() {
        return 0;
    }
    let topology = mesh.topology();
    let needs_second_step = report
        .non_quad_faces
        .iter()
        .map(|&f| topology.face_vertices(FaceId(f)))
        .any(|vertices| vertices.iter().map(|&v| VertexId(v)).any(|v| mesh.is_extraordinary(v) || topology.is_boundary_vertex(v)));
    if needs_second_step { 2 } else { 1 }
}
