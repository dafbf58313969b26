//! Catmull–Clark refinement of any manifold polygon mesh, with the standard boundary rules
//! (boundary edges become uniform cubic B-spline curves) and OpenSubdiv's rules for sharp
//! features (`Sdc` with uniform creasing: crease, corner and dart vertices, semi-sharp edges and
//! vertices blended by their fractional sharpness). The reference surface of g1cc.
//!
//! Vertex order of the refined mesh: the V vertex points first (so vertex `v` of level k is
//! vertex `v` of level k+1), then one edge point per edge (in edge-id order), then one face
//! point per face. Child quad `h` (one per parent half-edge, so the children of face `f` are
//! numbered as its corners) is `(vertex point of origin(h), edge point of h, face point,
//! edge point of prev(h))`, which keeps the orientation.

pub use crate::mesh::BoundaryInterpolation;
use crate::mesh::features::decremented;
use crate::mesh::{Corner, Crease, Features, Mesh, MeshResult, PolygonMesh, Sharpness, Topology, VertexId, INFINITELY_SHARP, NONE};

/// OpenSubdiv's vertex rules (`Sdc::Crease::Rule`), decided by the vertex's sharpness and how
/// many of its edges are sharp (boundary edges always are).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VertexRule {
    /// No sharp edge: the Catmull–Clark vertex rule.
    Smooth,
    /// One sharp edge: the smooth rule too.
    Dart,
    /// Two sharp edges: the cubic B-spline rule along them.
    Crease,
    /// A sharp vertex, or three or more sharp edges: the vertex stays.
    Corner,
}

impl VertexRule {
    /// The rule of a vertex of sharpness `vertex_sharpness` with edges of `edge_sharpness`.
    pub fn of(vertex_sharpness: f32, edge_sharpness: impl Iterator<Item = f32>) -> Self {
        if vertex_sharpness > 0.0 {
            return Self::Corner;
        }
        match edge_sharpness.filter(|&s| s > 0.0).count() {
            0 => Self::Smooth,
            1 => Self::Dart,
            2 => Self::Crease,
            _ => Self::Corner,
        }
    }
}

/// The Catmull–Clark vertex point of an interior vertex: `(Q + 2R + (n − 3) v) / n` with Q the
/// mean face point and R the mean edge midpoint.
#[inline(always)]
fn smooth_vertex_point(topology: Topology<'_>, positions: &[[f64; 3]], face_points: &[[f64; 3]], v: VertexId) -> [f64; 3] {
    let p = positions[v.index()];
    let mut face_sum = [0.0; 3];
    let mut neighbour_sum = [0.0; 3];
    let mut n = 0usize;
    for h in topology.outgoing(v) {
        face_sum = add(face_sum, face_points[topology.face(h).index()]);
        neighbour_sum = add(neighbour_sum, positions[topology.dest(h).index()]);
        n += 1;
    }
    let n = n as f64;
    let q = scale(face_sum, 1.0 / n);
    let r = scale(add(scale(p, n), neighbour_sum), 0.5 / n);
    scale(add(add(q, scale(r, 2.0)), scale(p, n - 3.0)), 1.0 / n)
}

/// The vertex point of every vertex of an untagged mesh, and of the vertices of a tagged one
/// that have no sharp interior edge and no sharpness of their own.
#[inline(always)]
fn ordinary_vertex_point(
    topology: Topology<'_>,
    positions: &[[f64; 3]],
    face_points: &[[f64; 3]],
    boundary: BoundaryInterpolation,
    v: VertexId,
) -> [f64; 3] {
    let p = positions[v.index()];
    match topology.vertex_halfedge(v) {
        None => p,
        Some(first) if topology.is_boundary_halfedge(first) => {
            let last = topology.outgoing(v).last().unwrap_or(first);
            if first == last && boundary == BoundaryInterpolation::EdgeAndCorner {
                p
            } else {
                crease_vertex_point(positions, p, [topology.dest(first).0, topology.origin(topology.prev(last)).0])
            }
        }
        Some(_) => smooth_vertex_point(topology, positions, face_points, v),
    }
}

/// `(e_a + 6 v + e_b) / 8`: the cubic B-spline rule along a crease or boundary.
#[inline(always)]
fn crease_vertex_point(positions: &[[f64; 3]], p: [f64; 3], [a, b]: [u32; 2]) -> [f64; 3] {
    scale(add(add(positions[a as usize], positions[b as usize]), scale(p, 6.0)), 0.125)
}

/// The refined position of a vertex with sharp edges or a sharpness of its own: OpenSubdiv's
/// rule for it, blended with the rule after the step by the fractional weight when they differ.
/// (Apart from the usual vertex loop, which it would slow down.)
#[inline(never)]
fn sharp_vertex_point(
    topology: Topology<'_>,
    sharpness: &Sharpness,
    boundary: BoundaryInterpolation,
    v: VertexId,
    positions: &[[f64; 3]],
    face_points: &[[f64; 3]],
) -> [f64; 3] {
    let p = positions[v.index()];
    let edges = VertexEdges::of(topology, sharpness, boundary, v);
    let point_of = |rule: VertexRule, after_step: bool| match rule {
        VertexRule::Smooth | VertexRule::Dart => smooth_vertex_point(topology, positions, face_points, v),
        VertexRule::Crease => crease_vertex_point(positions, p, edges.crease_ends(after_step)),
        VertexRule::Corner => p,
    };
    let (rule, child) = (edges.rule(), edges.child_rule());
    if rule == child || matches!(rule, VertexRule::Smooth | VertexRule::Dart) {
        point_of(rule, false)
    } else {
        let w = edges.fractional_weight() as f64;
        add(scale(point_of(rule, false), w), scale(point_of(child, true), 1.0 - w))
    }
}

/// The rule of every vertex (`Smooth` for vertices no face uses), under `boundary`.
pub fn vertex_rules(mesh: &Mesh, boundary: BoundaryInterpolation) -> Vec<VertexRule> {
    let topology = mesh.topology();
    topology
        .vertices()
        .map(|v| if topology.is_used(v) { VertexEdges::of(topology, mesh.sharpness(), boundary, v).rule() } else { VertexRule::Smooth })
        .collect()
}

/// The edges at a vertex in counter-clockwise order: the vertex at the other end and the edge's
/// sharpness, boundary edges counting as infinitely sharp; and the vertex's own sharpness (a mesh
/// corner under `EdgeAndCorner` counts as infinitely sharp).
pub(crate) struct VertexEdges {
    /// Vertex indices.
    pub ends: Vec<u32>,
    pub sharpness: Vec<f32>,
    pub vertex_sharpness: f32,
}

impl VertexEdges {
    pub fn of(topology: Topology<'_>, sharpness: &Sharpness, boundary: BoundaryInterpolation, v: VertexId) -> Self {
        let mut edges = Self { ends: Vec::new(), sharpness: Vec::new(), vertex_sharpness: sharpness.vertex(v) };
        let mut last = None;
        for h in topology.outgoing(v) {
            edges.ends.push(topology.dest(h).0);
            edges.sharpness.push(if topology.is_boundary_halfedge(h) { INFINITELY_SHARP } else { sharpness.halfedge(h) });
            last = Some(h);
        }
        if let Some(last) = last.filter(|_| topology.is_boundary_vertex(v)) {
            edges.ends.push(topology.origin(topology.prev(last)).0);
            edges.sharpness.push(INFINITELY_SHARP);
            if edges.ends.len() == 2 && boundary == BoundaryInterpolation::EdgeAndCorner {
                edges.vertex_sharpness = INFINITELY_SHARP;
            }
        }
        edges
    }

    pub fn rule(&self) -> VertexRule {
        VertexRule::of(self.vertex_sharpness, self.sharpness.iter().copied())
    }

    /// The rule after one step, when every sharpness has lost 1.
    pub fn child_rule(&self) -> VertexRule {
        VertexRule::of(decremented(self.vertex_sharpness), self.sharpness.iter().map(|&s| decremented(s)))
    }

    /// The two sharp edges of a crease: the first and the last sharp one in order (as
    /// OpenSubdiv's `GetSharpEdgePairOfCrease`), before the step or (`after_step`) after it.
    pub fn crease_ends(&self, after_step: bool) -> [u32; 2] {
        let sharp = |s: &f32| if after_step { decremented(*s) > 0.0 } else { *s > 0.0 };
        let first = self.sharpness.iter().position(sharp).unwrap_or(0);
        let last = self.sharpness.iter().rposition(sharp).unwrap_or(0);
        [self.ends[first], self.ends[last]]
    }

    /// OpenSubdiv's `ComputeFractionalWeightAtVertex` (uniform creasing), in its `f32`: the weight
    /// of the parent rule when the rule changes in this step.
    fn fractional_weight(&self) -> f32 {
        let mut count = 0;
        let mut sum = 0.0f32;
        if self.vertex_sharpness > 0.0 && decremented(self.vertex_sharpness) <= 0.0 {
            count = 1;
            sum = self.vertex_sharpness;
        }
        for &s in &self.sharpness {
            if s > 0.0 && s <= 1.0 {
                sum += s;
                count += 1;
            }
        }
        if count == 0 { 0.0 } else { (sum / count as f32).min(1.0) }
    }
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// The refined positions of one Catmull–Clark step of `mesh` with its vertices moved to
/// `positions` (so a surface can follow a moving cage without rebuilding any topology).
pub fn refine_positions(mesh: &Mesh, positions: &[[f64; 3]], boundary: BoundaryInterpolation) -> Vec<[f64; 3]> {
    assert_eq!(positions.len(), mesh.vertex_count(), "one position per mesh vertex");
    let topology = mesh.topology();
    let (vertex_count, edge_count, face_count) = (mesh.vertex_count(), topology.edge_count(), mesh.face_count());
    // Built by pushing, in vertex order: vertex points, edge points, face points.
    let mut refined: Vec<[f64; 3]> = Vec::with_capacity(vertex_count + edge_count + face_count);
    let face_points: Vec<[f64; 3]> = topology
        .faces()
        .map(|f| {
            let vertices = topology.face_vertices(f);
            let sum = vertices.iter().fold([0.0; 3], |acc, &v| add(acc, positions[v as usize]));
            scale(sum, 1.0 / vertices.len() as f64)
        })
        .collect();

    let sharpness = mesh.sharpness();
    // Vertices with a sharp interior edge or a sharpness of their own take OpenSubdiv's general
    // rule; every other vertex (all of them in an untagged mesh) the usual one below.
    let mut general = vec![false; if sharpness.has_sharp_elements() { vertex_count } else { 0 }];
    if !general.is_empty() {
        for h in topology.halfedges() {
            if sharpness.halfedge(h) > 0.0 && !topology.is_boundary_halfedge(h) {
                general[topology.origin(h).index()] = true;
            }
        }
        for (v, &s) in sharpness.vertex.iter().enumerate() {
            general[v] |= s > 0.0;
        }
    }
    let ordinary_point = |v: VertexId| ordinary_vertex_point(topology, positions, &face_points, boundary, v);
    // Two loops, so that the untagged one carries no branch for sharp vertices (6 % of a step).
    if general.is_empty() {
        refined.extend(topology.vertices().map(ordinary_point));
    } else {
        refined.extend(topology.vertices().map(|v| {
            if general[v.index()] {
                sharp_vertex_point(topology, sharpness, boundary, v, positions, &face_points)
            } else {
                ordinary_point(v)
            }
        }));
    }

    let creased_edges = !sharpness.halfedge.is_empty();
    refined.extend(topology.edges().map(|e| {
        let h = topology.edge_halfedge(e);
        let ends = add(positions[topology.origin(h).index()], positions[topology.dest(h).index()]);
        let edge_sharpness = if creased_edges { sharpness.halfedge(h) } else { 0.0 };
        match topology.twin(h).filter(|_| edge_sharpness < 1.0) {
            None => scale(ends, 0.5),
            Some(t) => {
                let centres = add(face_points[topology.face(h).index()], face_points[topology.face(t).index()]);
                if edge_sharpness > 0.0 {
                    // OpenSubdiv's blend of the crease and smooth masks by the sharpness.
                    let w = edge_sharpness as f64;
                    add(scale(ends, w * 0.5 + (1.0 - w) * 0.25), scale(centres, 0.25 * (1.0 - w)))
                } else {
                    scale(add(ends, centres), 0.25)
                }
            }
        }
    }));
    refined.extend_from_slice(&face_points);
    refined
}

/// One Catmull–Clark step.
pub fn refine(mesh: &Mesh, boundary: BoundaryInterpolation) -> MeshResult<Mesh> {
    let topology = mesh.topology();
    let refined = refine_positions(mesh, mesh.positions(), boundary);
    let edge_base = mesh.vertex_count();
    let face_base = edge_base + topology.edge_count();
    // Child quad h has half-edges 4h + c: c = 0 (vertex point → edge point of h), 1 (→ face
    // point), 2 (→ edge point of prev(h)), 3 (→ back to the vertex point).
    let halfedge_count = topology.halfedge_count();
    let mut face_vertices = Vec::with_capacity(4 * halfedge_count);
    let mut twin = Vec::with_capacity(4 * halfedge_count);
    // The child arrays are stored as they are written: bare indices, `NONE` for no twin.
    for h in topology.halfedges() {
        let p = topology.prev(h);
        face_vertices.extend_from_slice(&[
            topology.origin(h).0,
            (edge_base as u32) + topology.edge(h).0,
            (face_base as u32) + topology.face(h).0,
            (edge_base as u32) + topology.edge(p).0,
        ]);
        twin.extend_from_slice(&[
            topology.twin(h).map_or(NONE, |t| 4 * topology.next(t).0 + 3),
            4 * topology.next(h).0 + 2,
            4 * p.0 + 1,
            topology.twin(p).map_or(NONE, |tp| 4 * tp.0),
        ]);
    }
    let face_offsets = (0..=halfedge_count as u32).map(|k| 4 * k).collect();
    let mut polygons = PolygonMesh::new(refined, face_offsets, face_vertices)?;
    polygons.tags = mesh.tags().to_vec();
    let sharpness = refined_sharpness(mesh, &twin, &mut polygons.features);
    Ok(Mesh::from_known_twins(polygons, twin, sharpness))
}

/// The sharp features of the refined mesh (indexed as `refine` numbers it), also listed in
/// `features`: each half of a sharp edge and each sharp vertex keeps its sharpness less 1, the
/// children of a hole are holes.
fn refined_sharpness(mesh: &Mesh, twin: &[u32], features: &mut Features) -> Sharpness {
    let topology = mesh.topology();
    let parent = mesh.sharpness();
    let mut child = Sharpness { boundary: parent.boundary, ..Default::default() };
    features.boundary = parent.boundary;
    if !parent.halfedge.is_empty() {
        child.halfedge = vec![0.0; 4 * topology.halfedge_count()];
        for h in topology.halfedges() {
            child.halfedge[4 * h.index()] = decremented(parent.halfedge(h));
            child.halfedge[4 * h.index() + 3] = decremented(parent.halfedge(topology.prev(h)));
        }
        // Only the halves of parent edges (child half-edges 4h and 4h + 3) can be sharp.
        let edge_base = mesh.vertex_count() as u32;
        for h in topology.halfedges() {
            let halves = [
                (4 * h.0, [topology.origin(h).0, edge_base + topology.edge(h).0]),
                (4 * h.0 + 3, [edge_base + topology.edge(topology.prev(h)).0, topology.origin(h).0]),
            ];
            for (g, vertices) in halves {
                let s = child.halfedge[g as usize];
                if s > 0.0 && (twin[g as usize] == NONE || g < twin[g as usize]) {
                    features.creases.push(Crease { vertices, sharpness: s });
                }
            }
        }
    }
    if !parent.vertex.is_empty() {
        child.vertex = parent.vertex.iter().map(|&s| decremented(s)).collect();
        child.vertex.resize(mesh.vertex_count() + topology.edge_count() + mesh.face_count(), 0.0);
        features.corners = (0..mesh.vertex_count() as u32)
            .filter(|&v| child.vertex[v as usize] > 0.0)
            .map(|v| Corner { vertex: v, sharpness: child.vertex[v as usize] })
            .collect();
    }
    if !parent.hole.is_empty() {
        child.hole = topology.halfedges().map(|h| parent.is_hole(topology.face(h))).collect();
        features.holes = (0..child.hole.len() as u32).filter(|&f| child.hole[f as usize]).collect();
    }
    child
}

/// `levels` Catmull–Clark steps; `on_level` is told each finished level (for progress bars).
pub fn refine_levels(
    mesh: &Mesh,
    levels: usize,
    boundary: BoundaryInterpolation,
    mut on_level: impl FnMut(usize),
) -> MeshResult<Mesh> {
    // Each level turns an n-gon into n quads, then each quad into four: the corners (face
    // indices) of the last level are known before the first is made.
    let corners = mesh.polygons().face_vertices.len() as u128;
    let final_corners = 4u128.checked_pow(levels.saturating_sub(1) as u32).and_then(|g| g.checked_mul(4 * corners)).unwrap_or(u128::MAX);
    if levels > 0 {
        let what = || format!("{levels} Catmull-Clark steps of a mesh of {} faces", mesh.face_count());
        crate::mesh::limits::ensure_u32_ids(final_corners, what)?;
        // Per corner: its index, a half-edge's twin and a position at most (about 40 bytes).
        crate::mesh::limits::ensure_memory(final_corners.saturating_mul(40), what)?;
    }
    let mut current = mesh.clone();
    for level in 1..=levels {
        current = refine(&current, boundary)?;
        on_level(level);
    }
    Ok(current)
}
