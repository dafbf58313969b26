//! Mesh statistics as in Table 2 of the paper, under the key names that the statistics of the
//! test meshes use (the sweep over them compares the two key by key).

use std::collections::BTreeMap;

use serde::Serialize;

use super::precondition::{self, PreconditionReport};
use super::Mesh;

/// A mesh's statistics, as Table 2 of the paper counts them, with the key names of the statistics
/// that come with the test meshes (so the two can be compared key by key).
#[derive(Clone, Debug, Serialize)]
pub struct MeshStatistics {
    /// Every vertex of the input, used or not.
    pub vertices: usize,
    /// Vertices no face uses.
    pub unused_vertices: usize,
    /// Faces.
    pub faces: usize,
    /// Undirected edges.
    pub edges: usize,
    /// Faces by number of sides.
    #[serde(serialize_with = "histogram_with_string_keys")]
    pub face_sizes: BTreeMap<usize, usize>,
    /// Whether every face is a quad.
    pub all_quads: bool,
    /// Degenerate faces (0: a mesh with one is refused).
    pub degenerate_faces: usize,
    /// Interior extraordinary vertices by valence.
    #[serde(serialize_with = "histogram_with_string_keys")]
    pub interior_ev_by_valence: BTreeMap<usize, usize>,
    /// Interior extraordinary vertices (valence ≠ 4).
    pub interior_evs: usize,
    /// Boundary extraordinary vertices (three faces or more) by valence (faces + 1).
    #[serde(serialize_with = "histogram_with_string_keys")]
    pub boundary_ev_by_valence: BTreeMap<usize, usize>,
    /// Boundary extraordinary vertices.
    pub boundary_evs: usize,
    /// Boundary vertices with one face.
    pub corners: usize,
    /// Whether the mesh has a boundary.
    pub boundary: bool,
    /// Edges with one face.
    pub boundary_edges: usize,
    /// Closed loops of boundary edges.
    pub boundary_loops: usize,
    /// Edges whose two ends are extraordinary.
    pub ev_ev_edges: usize,
    /// Faces with two or more extraordinary vertices.
    pub faces_with_2plus_evs: usize,
    /// Whether no face has two extraordinary vertices.
    pub evs_isolated: bool,
    /// Non-manifold edges (0: a mesh with one is refused; the key is the test meshes').
    pub nonmanifold_edges: usize,
    /// Non-manifold vertices (0, as above).
    pub nonmanifold_vertices: usize,
    /// Edges across which faces disagree on orientation (0, as above).
    pub inconsistent_orientation_edges: usize,
    /// Connected components (through shared edges).
    pub components: usize,
    /// V − E + F over the used vertices.
    pub euler_characteristic: i64,
    /// Genus of each closed component, in component order.
    pub genus_of_closed_components: Vec<i64>,
    /// The genus when the mesh is one closed component.
    pub genus: Option<i64>,
    /// The largest valence (edges at a vertex).
    pub max_valence: usize,
    /// Interior vertices with two faces (no G1 construction: ACC3 patches around them).
    pub valence_two_vertices: usize,
    /// Pinch vertices split into one vertex per fan when the mesh was made
    /// (`PolygonMesh::pinch_copies`).
    pub pinch_vertices_split: usize,
    /// The vertices those splits added.
    pub pinch_copies: usize,
    /// Tag lines g1cc does not apply, by name.
    pub tags: BTreeMap<String, usize>,
    /// Creased edges (sharpness > 0).
    pub crease_edges: usize,
    /// Creased edges that are infinitely sharp.
    pub infinitely_sharp_edges: usize,
    /// The largest sharpness below infinite (0 when none): the Catmull–Clark steps, rounded
    /// up, until every crease is smooth or infinitely sharp.
    pub largest_semi_sharpness: f64,
    /// The steps `prepare` takes for the semi-sharp creases: the largest semi-sharpness rounded
    /// up, at most `features::DEFAULT_CREASE_STEPS` (a build's default).
    pub crease_steps: usize,
    /// Vertices with a sharpness of their own (`t corner`).
    pub sharp_vertices: usize,
    /// Hole faces.
    pub holes: usize,
    /// The boundary rule the mesh asks for ("edge-only", "edge-and-corner"), if it says.
    pub interpolate_boundary: Option<&'static str>,
    /// Lowest and highest corner.
    #[serde(serialize_with = "corners_as_lists")]
    pub bbox: [[f64; 3]; 2],
    /// Whether the paper's precondition holds (see `precondition`).
    pub precondition_ok: bool,
    /// What breaks the precondition, face by face and vertex by vertex.
    pub precondition: PreconditionReport,
    /// The steps `subdivision::prepare` takes, predicted from the topology and the semi-sharp
    /// creases: one more when cutting along an infinitely sharp crease puts a boundary next to
    /// an extraordinary vertex, fewer when the faces that needed them are holes (the prediction
    /// looks for neither).
    pub prepare_steps: usize,
}

/// Histograms keyed by text, as the manifest's (and JSON's) are, in whichever format they are
/// written: a reader of the Python dict and of the JSON file then uses the same keys.
fn histogram_with_string_keys<S: serde::Serializer>(histogram: &BTreeMap<usize, usize>, serializer: S) -> Result<S::Ok, S::Error> {
    serializer.collect_map(histogram.iter().map(|(key, count)| (key.to_string(), count)))
}

/// The box's corners as sequences (a fixed-size array is a tuple to serde), so that the
/// Python dict holds lists, as the JSON file does.
fn corners_as_lists<S: serde::Serializer>(corners: &[[f64; 3]; 2], serializer: S) -> Result<S::Ok, S::Error> {
    serializer.collect_seq(corners.iter().map(|corner| corner.as_slice()))
}

/// The statistics of `mesh`.
pub fn statistics(mesh: &Mesh) -> MeshStatistics {
    let topology = mesh.topology();
    let vertex_count = mesh.vertex_count();
    let extraordinary = mesh.extraordinary_flags();

    let mut face_sizes = BTreeMap::new();
    for f in topology.faces() {
        *face_sizes.entry(topology.face_size(f) as usize).or_insert(0) += 1;
    }

    let mut unused = 0;
    let mut corners = 0;
    let mut max_valence = 0;
    let mut interior_ev_by_valence = BTreeMap::new();
    let mut boundary_ev_by_valence = BTreeMap::new();
    for v in topology.vertices() {
        if !topology.is_used(v) {
            unused += 1;
            continue;
        }
        let valence = topology.valence(v);
        max_valence = max_valence.max(valence);
        if topology.is_boundary_vertex(v) {
            if topology.face_valence(v) == 1 {
                corners += 1;
            }
            if extraordinary[v.index()] {
                *boundary_ev_by_valence.entry(valence).or_insert(0) += 1;
            }
        } else if extraordinary[v.index()] {
            *interior_ev_by_valence.entry(valence).or_insert(0) += 1;
        }
    }

    let boundary_edges = topology.edges().filter(|&e| topology.is_boundary_edge(e)).count();
    let ev_ev_edges = topology.edges()
        .filter(|&e| {
            let h = topology.edge_halfedge(e);
            extraordinary[topology.origin(h).index()] && extraordinary[topology.dest(h).index()]
        })
        .count();

    let report = precondition::check(mesh);
    let (component_of_face, components) = topology.face_components();
    let mut per_component = vec![(0i64, 0i64, 0i64, false); components]; // (V, E, F, has boundary)
    for f in 0..mesh.face_count() {
        per_component[component_of_face[f] as usize].2 += 1;
    }
    for e in topology.edges() {
        let h = topology.edge_halfedge(e);
        let c = &mut per_component[component_of_face[topology.face(h).index()] as usize];
        c.1 += 1;
        c.3 |= topology.is_boundary_halfedge(h);
    }
    for h in topology.vertices().filter_map(|v| topology.vertex_halfedge(v)) {
        per_component[component_of_face[topology.face(h).index()] as usize].0 += 1;
    }
    let genus_of_closed_components: Vec<i64> =
        per_component.iter().filter(|c| !c.3).map(|&(v, e, f, _)| (2 - (v - e + f)) / 2).collect();
    let genus = (components == 1 && genus_of_closed_components.len() == 1).then(|| genus_of_closed_components[0]);

    let features = mesh.features();
    // One value per edge (a crease listed twice counts once).
    let edge_sharpness: Vec<f32> = topology.halfedges()
        .filter(|&h| topology.is_edge_representative(h))
        .map(|h| mesh.sharpness().halfedge(h))
        .collect();
    let mut tags = BTreeMap::new();
    for tag in mesh.tags() {
        *tags.entry(tag.name.clone()).or_insert(0) += 1;
    }
    let mut bbox = [[f64::INFINITY; 3], [f64::NEG_INFINITY; 3]];
    for p in mesh.positions() {
        for k in 0..3 {
            bbox[0][k] = bbox[0][k].min(p[k]);
            bbox[1][k] = bbox[1][k].max(p[k]);
        }
    }

    let interior_evs = interior_ev_by_valence.values().sum();
    let boundary_evs = boundary_ev_by_valence.values().sum();
    let used = (vertex_count - unused) as i64;
    MeshStatistics {
        vertices: vertex_count,
        unused_vertices: unused,
        faces: mesh.face_count(),
        edges: topology.edge_count(),
        all_quads: face_sizes.keys().all(|&k| k == 4),
        face_sizes,
        degenerate_faces: 0,
        interior_ev_by_valence,
        interior_evs,
        boundary_ev_by_valence,
        boundary_evs,
        corners,
        boundary: boundary_edges > 0,
        boundary_edges,
        boundary_loops: topology.boundary_loops().len(),
        ev_ev_edges,
        faces_with_2plus_evs: report.faces_with_several_evs.len(),
        evs_isolated: ev_ev_edges == 0 && report.faces_with_several_evs.is_empty(),
        nonmanifold_edges: 0,
        nonmanifold_vertices: 0,
        inconsistent_orientation_edges: 0,
        components,
        euler_characteristic: used - topology.edge_count() as i64 + mesh.face_count() as i64,
        genus_of_closed_components,
        genus,
        max_valence,
        valence_two_vertices: topology
            .vertices()
            .filter(|&v| topology.is_used(v) && !topology.is_boundary_vertex(v) && topology.face_valence(v) == 2)
            .count(),
        pinch_vertices_split: {
            let mut split = mesh.polygons().pinch_copies.clone();
            split.sort_unstable();
            split.dedup();
            split.len()
        },
        pinch_copies: mesh.polygons().pinch_copies.len(),
        tags,
        crease_edges: edge_sharpness.iter().filter(|&&s| s > 0.0).count(),
        infinitely_sharp_edges: edge_sharpness.iter().filter(|&&s| s >= super::INFINITELY_SHARP).count(),
        largest_semi_sharpness: mesh.sharpness().largest_semi_sharpness() as f64,
        crease_steps: (mesh.sharpness().largest_semi_sharpness().ceil() as usize).min(super::features::DEFAULT_CREASE_STEPS),
        sharp_vertices: features.corners.iter().filter(|c| c.sharpness > 0.0).count(),
        holes: features.holes.len(),
        interpolate_boundary: features.boundary.map(super::BoundaryInterpolation::name),
        bbox,
        precondition_ok: report.holds(),
        prepare_steps: precondition::prepare_steps_needed(mesh, &report)
            .max((mesh.sharpness().largest_semi_sharpness().ceil() as usize).min(super::features::DEFAULT_CREASE_STEPS)),
        precondition: report,
    }
}
