//! Distance to the true Catmull–Clark limit surface (Section 6.3 of the paper). The limit is
//! sampled exactly: the limit points and normals of the surface's mesh refined k times. Each
//! sample knows the face of the surface's mesh it descends from and where in it (the children
//! of a face corner fill that corner's quarter of the parent), so it is projected onto the
//! surface by a Newton closest-point iteration started there, moving to a neighbouring patch
//! when it leaves its own. Non-converged projections are counted, not hidden.

use rayon::prelude::*;
use serde::Serialize;

use crate::mesh::{MeshResult, VertexId};
use crate::patches::Surface;
use crate::subdivision::{limit_frames, refine, BoundaryInterpolation};

/// How far a surface is from the Catmull–Clark limit of its mesh: positions and normals of the
/// limit at the vertices of the mesh refined `refinement_levels` times, each projected onto the
/// surface (see `limit_distance`).
#[derive(Clone, Debug, Default, Serialize)]
pub struct LimitDistance {
    /// Samples measured.
    pub samples: usize,
    /// Largest distance from a limit point to the surface.
    pub geometry_max: f64,
    /// Root mean square of those distances.
    pub geometry_rms: f64,
    /// Geometry errors divided by the bounding-box diagonal of the mesh.
    pub geometry_max_relative: f64,
    /// `geometry_rms` over the bounding-box diagonal.
    pub geometry_rms_relative: f64,
    /// `‖n̂_CC − n̂(P_⊥)‖`.
    pub normal_max: f64,
    /// Root mean square of the normal errors.
    pub normal_rms: f64,
    /// Samples whose projection did not converge (their distance is from where it stopped).
    pub projection_failures: usize,
    /// Samples whose closest point has no surface normal (`Pu ∥ Pv`, as at the corner of a
    /// mesh corner's patch, where the smooth boundary curve runs through both sides): left out
    /// of the normal errors.
    pub degenerate_normals: usize,
    /// The Catmull–Clark steps of the refined mesh whose vertices are the samples.
    pub refinement_levels: usize,
}

/// Where a sample starts: patch, and (u, v) in it.
type Start = (u32, f64, f64);

/// The limit samples of a surface: per sample its exact limit position and unit normal, where
/// it starts in the surface (the face of the surface's mesh it descends from, and its natural
/// Catmull–Clark parameter there), and where it is in the refined mesh: a face of it, the
/// corner the sample is, and the determinant of the map from that face's (s, t) into the
/// patch's (u, v) (±4^−levels).
struct LimitSamples {
    positions: Vec<[f64; 3]>,
    normals: Vec<[f64; 3]>,
    starts: Vec<Start>,
    fine: Vec<(u32, usize, f64)>,
    refined: crate::mesh::Mesh,
}

/// Bytes a face of the refined mesh costs while the limit is sampled (see [`limit_samples`]).
const LIMIT_SAMPLE_BYTES_PER_FACE: u128 = 360;

const CORNER_POSITIONS: [(f64, f64); 4] = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)];

/// Per face: its patch, and the affine map of its (s, t) into the patch: origin + s · a + t · b.
type FaceMap = (u32, [f64; 2], [f64; 2], [f64; 2]);

/// `mesh` refined `levels` times, with the map of every face of the result into the patch its
/// ancestor's map gives (the children of a face corner fill that corner's quarter).
fn refine_with_maps(mut mesh: crate::mesh::Mesh, mut maps: Vec<FaceMap>, levels: usize, boundary: BoundaryInterpolation) -> MeshResult<(crate::mesh::Mesh, Vec<FaceMap>)> {
    for _ in 0..levels {
        let mut next = Vec::with_capacity(4 * maps.len());
        for (f, &(patch, origin, a, b)) in maps.iter().enumerate() {
            let size = mesh.polygons().face(f).len();
            for c in 0..size {
                // Child c: from parent corner c towards the middles of sides c and c − 1.
                let (p, n, m) = (CORNER_POSITIONS[c], CORNER_POSITIONS[(c + 1) % 4], CORNER_POSITIONS[(c + 3) % 4]);
                let to_patch = |x: f64, y: f64| [origin[0] + x * a[0] + y * b[0], origin[1] + x * a[1] + y * b[1]];
                let o = to_patch(p.0, p.1);
                let along = to_patch(0.5 * (p.0 + n.0), 0.5 * (p.1 + n.1));
                let across = to_patch(0.5 * (p.0 + m.0), 0.5 * (p.1 + m.1));
                next.push((patch, o, [along[0] - o[0], along[1] - o[1]], [across[0] - o[0], across[1] - o[1]]));
            }
        }
        mesh = refine(&mesh, boundary)?;
        maps = next;
    }
    Ok((mesh, maps))
}

/// Limit samples of a surface's mesh refined `levels` times, of the vertices that descend from
/// the patches `keep` accepts.
fn limit_samples(surface: &Surface, levels: usize, boundary: BoundaryInterpolation, keep: &dyn Fn(u32) -> bool) -> MeshResult<LimitSamples> {
    // The whole mesh is refined: one face of the mesh refined `levels` times, with its limit
    // frame, sample and map, held about 360 bytes (measured: Spot refined 5 times, 3.0M faces,
    // 1.03 GB at the peak). Refuse what the machine cannot hold before refining.
    let refined_faces = refined_face_count(surface.mesh(), levels);
    crate::mesh::limits::ensure_memory(refined_faces.saturating_mul(LIMIT_SAMPLE_BYTES_PER_FACE), || {
        format!("sampling the limit of {} faces refined {levels} times ({refined_faces} faces)", surface.mesh().face_count())
    })?;
    let maps = (0..surface.mesh().face_count() as u32).map(|f| (f, [0.0, 0.0], [1.0, 0.0], [0.0, 1.0])).collect();
    let (mesh, maps) = refine_with_maps(surface.mesh().clone(), maps, levels, boundary)?;
    collect_samples(mesh, &maps, boundary, keep)
}

/// The samples of a refined mesh (with the maps of its faces): one per vertex, starting in the
/// face of the vertex's first half-edge (the topology's choice, which depends only on the order
/// of the half-edges around it), kept when `keep` accepts that face's patch.
fn collect_samples(mesh: crate::mesh::Mesh, maps: &[FaceMap], boundary: BoundaryInterpolation, keep: &dyn Fn(u32) -> bool) -> MeshResult<LimitSamples> {
    let frames = limit_frames(&mesh, boundary)?;
    let topology = mesh.topology();
    let mut samples = LimitSamples { positions: Vec::new(), normals: Vec::new(), starts: Vec::new(), fine: Vec::new(), refined: mesh.clone() };
    for v in topology.vertices() {
        let Some(h) = topology.vertex_halfedge(v) else { continue };
        let f = topology.face(h).index();
        let corner = topology.position_in_face(h);
        let (patch, origin, a, b) = maps[f];
        if !keep(patch) {
            continue;
        }
        let (x, y) = CORNER_POSITIONS[corner];
        samples.starts.push((patch, origin[0] + x * a[0] + y * b[0], origin[1] + x * a[1] + y * b[1]));
        samples.positions.push(frames.positions[v.index()]);
        samples.normals.push(frames.normals[v.index()]);
        samples.fine.push((f as u32, corner, a[0] * b[1] - a[1] * b[0]));
    }
    Ok(samples)
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Moves (u, v) of `patch` by (du, dv); a step that leaves the patch across a side with a
/// neighbour continues in that neighbour (by the depth it went out), otherwise it is clamped to
/// the patch. Returns the new place and whether it changed patch.
fn step_across(surface: &Surface, patch: u32, u: f64, v: f64, du: f64, dv: f64) -> (u32, f64, f64, bool) {
    let adjacency = surface.adjacency();
    let (nu, nv) = (u + du, v + dv);
    let outside = [(nv < 0.0, 0usize, -nv), (nu > 1.0, 1, nu - 1.0), (nv > 1.0, 2, nv - 1.0), (nu < 0.0, 3, -nu)];
    if let Some(&(_, side, depth)) = outside.iter().filter(|o| o.0).max_by(|a, b| a.2.total_cmp(&b.2)) {
        if let Some(neighbor) = adjacency.neighbor[patch as usize][side].filter(|_| depth > 1e-12) {
            let their_side = adjacency.neighbor_side[patch as usize][side] as usize;
            let along = if side % 2 == 0 { nu } else { nv }.clamp(0.0, 1.0);
            let t = if adjacency.reversed[patch as usize][side] { 1.0 - along } else { along };
            let depth = depth.min(1.0);
            let (u, v) = match their_side {
                0 => (t, depth),
                1 => (1.0 - depth, t),
                2 => (t, 1.0 - depth),
                _ => (depth, t),
            };
            return (neighbor, u, v, true);
        }
    }
    (patch, nu.clamp(0.0, 1.0), nv.clamp(0.0, 1.0), false)
}

/// Closest point of the surface to `target`, from `start`: (patch, u, v, converged). Damped
/// Newton on the squared distance: a step is halved until it does not move away from the
/// target, so the iteration cannot jump to a farther stationary point of another patch.
pub fn project(surface: &Surface, target: [f64; 3], start: Start) -> (u32, f64, f64, bool) {
    let patches = surface.patches();
    let (mut patch, mut u, mut v) = start;
    let distance = |patch: u32, u: f64, v: f64| {
        let r = sub(patches.evaluate(patch as usize, u, v, 0).p, target);
        dot(r, r)
    };
    let mut current = distance(patch, u, v);
    let mut hops = 0;
    for _ in 0..60 {
        let d = patches.evaluate(patch as usize, u, v, 2);
        let r = sub(d.p, target);
        let g = [dot(r, d.pu), dot(r, d.pv)];
        let h = [[dot(d.pu, d.pu) + dot(r, d.puu), dot(d.pu, d.pv) + dot(r, d.puv)], [dot(d.pu, d.pv) + dot(r, d.puv), dot(d.pv, d.pv) + dot(r, d.pvv)]];
        let det = h[0][0] * h[1][1] - h[0][1] * h[1][0];
        let (du, dv) = if det.abs() > 1e-300 && h[0][0] > 0.0 && det > 0.0 {
            (-(h[1][1] * g[0] - h[0][1] * g[1]) / det, -(-h[1][0] * g[0] + h[0][0] * g[1]) / det)
        } else {
            // Not a descent Newton step: fall back to a gradient step of Gauss–Newton size.
            let scale = 1.0 / (dot(d.pu, d.pu) + dot(d.pv, d.pv)).max(1e-300);
            (-g[0] * scale, -g[1] * scale)
        };
        let mut accepted = None;
        let mut fraction = 1.0;
        for _ in 0..40 {
            let (p, nu, nv, hopped) = step_across(surface, patch, u, v, fraction * du, fraction * dv);
            if hopped && hops >= 16 {
                break;
            }
            let candidate = distance(p, nu, nv);
            if candidate <= current * (1.0 + 1e-12) {
                accepted = Some((p, nu, nv, hopped, candidate));
                break;
            }
            fraction *= 0.5;
        }
        let Some((p, nu, nv, hopped, candidate)) = accepted else {
            return (patch, u, v, true);
        };
        let step = if hopped { f64::INFINITY } else { ((nu - u).powi(2) + (nv - v).powi(2)).sqrt() };
        hops += usize::from(hopped);
        (patch, u, v, current) = (p, nu, nv, candidate);
        if step < 1e-13 {
            return (patch, u, v, true);
        }
    }
    (patch, u, v, false)
}

/// Per-sample errors against the limit (see [`limit_errors`]).
#[derive(Clone, Debug, Default)]
pub struct LimitErrors {
    /// Where each sample starts in the surface: patch and natural parameter (u, v).
    pub patch: Vec<u32>,
    /// The sample's natural u in its patch.
    pub u: Vec<f64>,
    /// The sample's natural v in its patch.
    pub v: Vec<f64>,
    /// Distance from the limit point to its closest point on the surface.
    pub geometry: Vec<f64>,
    /// `‖n̂_CC − n̂(P_⊥)‖`; NaN where the closest point has no normal (`Pu ∥ Pv`).
    pub normal: Vec<f64>,
    /// `‖N_S(u, v) − N_CC(u, v)‖` with `N = ∂u × ∂v` in the patch's parameter, both surfaces at
    /// the sample's natural parameter (no projection: the comparison the non-normalised normal
    /// needs). NaN unless asked for, and at samples that are not a regular interior vertex of
    /// the refined mesh (where the natural parametrisation of the limit has no derivative).
    pub non_normalised_normal: Vec<f64>,
    /// Whether the projection onto the surface converged.
    pub converged: Vec<bool>,
}

/// Per sample of `samples`: the geometry error, the unit-normal error (NaN where the closest
/// point has no normal), the non-normalised-normal error (NaN unless `exact`, the ACC3 surface
/// of the refined mesh, is given) and whether the projection converged.
fn sample_errors(surface: &Surface, samples: &LimitSamples, exact: Option<&Surface>) -> Vec<(f64, f64, f64, bool)> {
    let topology = samples.refined.topology();
    // The projections evaluate patches many times at scattered points: make every net once.
    surface.patches().points();
    (0..samples.positions.len())
        .into_par_iter()
        .with_min_len(256)
        .map(|k| {
            let (patch, u, v, converged) = project(surface, samples.positions[k], samples.starts[k]);
            let d = surface.patches().evaluate(patch as usize, u, v, 1);
            let area = cross(d.pu, d.pv);
            let regular = dot(area, area).sqrt() > 1e-8 * (dot(d.pu, d.pu) * dot(d.pv, d.pv)).sqrt();
            let normal = crate::patches::differential::unit_normal(&d);
            let normal_error = if regular { dot(sub(normal, samples.normals[k]), sub(normal, samples.normals[k])).sqrt() } else { f64::NAN };
            let non_normalised_error = exact.map_or(f64::NAN, |exact| {
                let (face, corner, determinant) = samples.fine[k];
                let vertex = VertexId(samples.refined.polygons().face(face as usize)[corner]);
                if topology.is_boundary_vertex(vertex) || topology.valence(vertex) != 4 {
                    return f64::NAN;
                }
                let (s, t) = CORNER_POSITIONS[corner];
                let limit = exact.patches().evaluate(face as usize, s, t, 1);
                let limit_normal = cross(limit.pu, limit.pv).map(|c| c / determinant);
                let (start_patch, su, sv) = samples.starts[k];
                let here = surface.patches().evaluate(start_patch as usize, su, sv, 1);
                let difference = sub(cross(here.pu, here.pv), limit_normal);
                dot(difference, difference).sqrt()
            });
            (dot(sub(d.p, samples.positions[k]), sub(d.p, samples.positions[k])).sqrt(), normal_error, non_normalised_error, converged)
        })
        .collect()
}

/// Errors of the surface against the limit of its mesh refined `levels` times (about 4^levels
/// samples per face), at the samples descending from `patches` (all when `None`). With
/// `non_normalised`, also the error of `∂u × ∂v`: the limit's derivatives at a regular vertex of
/// the refined mesh are those of its bicubic B-spline patch, read from the ACC3 patch of a face
/// there (ACC3's corner derivatives at a valence-4 vertex are the B-spline's) and carried to the
/// patch's parameter by the refinement map. Beyond [`REFINED_FACES_AT_A_TIME`] refined faces the
/// faces are sampled chunk by chunk ([`LimitErrorsStudy`]): the memory is then the returned
/// arrays and one chunk's refinement.
pub fn limit_errors(
    surface: &Surface,
    levels: usize,
    boundary: BoundaryInterpolation,
    patches: Option<&[u32]>,
    non_normalised: bool,
) -> MeshResult<LimitErrors> {
    LimitErrorsStudy::new(surface, levels, boundary, patches, non_normalised).run()
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// Refined faces the limit sampling of [`limit_distance`] holds at a time (about
/// 360 bytes each, `LIMIT_SAMPLE_BYTES_PER_FACE`: 1.5 GB). A larger study samples the faces of the
/// surface's mesh in chunks, each refined with its one-ring only.
pub const REFINED_FACES_AT_A_TIME: u128 = 1 << 22;

/// Faces of `mesh` refined `levels` times (the first step makes a quad per corner).
fn refined_face_count(mesh: &crate::mesh::Mesh, levels: usize) -> u128 {
    let corners = mesh.polygons().face_vertices.len() as u128;
    if levels == 0 { mesh.face_count() as u128 } else { corners.saturating_mul(4u128.saturating_pow(levels as u32 - 1)) }
}

/// The limit samples of the faces `chunk` (in increasing order) of the surface's mesh, from the faces around them
/// (every face sharing a vertex with one of them: the limit over a face depends on no other)
/// refined `levels` times on their own. The faces keep their order, so a refined vertex of a
/// chunk face has the half-edges around it in the same order as in the whole refined mesh and
/// starts in the same face: each vertex is sampled once over all chunks, as by the whole.
fn limit_samples_near(
    surface: &Surface,
    levels: usize,
    boundary: BoundaryInterpolation,
    chunk: &[u32],
    faces_of_vertex: &[Vec<u32>],
) -> MeshResult<LimitSamples> {
    let mesh = surface.mesh();
    let polygons = mesh.polygons();
    let mut ring: Vec<u32> = chunk.iter().flat_map(|&f| polygons.face(f as usize).iter().flat_map(|&v| faces_of_vertex[v as usize].iter().copied())).collect();
    ring.sort_unstable();
    ring.dedup();
    let mut local = std::collections::HashMap::new();
    let mut positions = Vec::new();
    let faces: Vec<Vec<u32>> = ring
        .iter()
        .map(|&f| {
            polygons.face(f as usize).iter().map(|&v| *local.entry(v).or_insert_with(|| {
                positions.push(polygons.positions[v as usize]);
                (positions.len() - 1) as u32
            })).collect()
        })
        .collect();
    let mut sub = crate::mesh::PolygonMesh::from_faces(positions, &faces);
    let edges: std::collections::HashSet<(u32, u32)> =
        faces.iter().flat_map(|f| (0..f.len()).map(move |k| (f[k].min(f[(k + 1) % f.len()]), f[k].max(f[(k + 1) % f.len()])))).collect();
    let features = &polygons.features;
    sub.features.creases = features
        .creases
        .iter()
        .filter_map(|c| {
            let [a, b] = [local.get(&c.vertices[0])?, local.get(&c.vertices[1])?];
            edges.contains(&(*a.min(b), *a.max(b))).then_some(crate::mesh::Crease { vertices: [*a, *b], sharpness: c.sharpness })
        })
        .collect();
    sub.features.corners =
        features.corners.iter().filter_map(|c| Some(crate::mesh::Corner { vertex: *local.get(&c.vertex)?, sharpness: c.sharpness })).collect();
    sub.features.holes = features.holes.iter().filter_map(|h| ring.binary_search(h).ok().map(|k| k as u32)).collect();
    sub.features.boundary = features.boundary;
    // Faces of the ring that touch only at an outer vertex make a pinch there: split it (the
    // outer vertices do not reach the chunk's limit).
    let (sub, _) = crate::mesh::Mesh::new_repaired(sub, false, true)?;
    let maps = ring.iter().map(|&f| (f, [0.0, 0.0], [1.0, 0.0], [0.0, 1.0])).collect();
    let (refined, maps) = refine_with_maps(sub, maps, levels, boundary)?;
    collect_samples(refined, &maps, boundary, &|patch| chunk.binary_search(&patch).is_ok())
}

/// Geometry and normal errors of the surface against the limit of its mesh refined `levels`
/// times (about 4^levels samples per face). Beyond [`REFINED_FACES_AT_A_TIME`] refined faces the
/// faces are sampled chunk by chunk, so that the memory held stays bounded whatever `levels`.
pub fn limit_distance(surface: &Surface, levels: usize, boundary: BoundaryInterpolation) -> MeshResult<LimitDistance> {
    LimitDistanceStudy::new(surface, levels, boundary).run()
}

/// The limit samples of a surface taken part by part: the whole refined mesh at once when it
/// fits the budget of refined faces, else chunks of the sampled faces, each refined with its
/// one-ring only ([`limit_samples_near`]).
struct LimitSampling<'a> {
    surface: &'a Surface,
    levels: usize,
    boundary: BoundaryInterpolation,
    /// Per patch, whether its samples are taken (all when `None`).
    selected: Option<Vec<bool>>,
    /// The chunks of sampled faces, each in increasing order (none when none is sampled);
    /// `None` when the whole is sampled at once.
    chunks: Option<Vec<Vec<u32>>>,
    faces_of_vertex: Vec<Vec<u32>>,
    /// Refined faces per face of the surface's mesh.
    per_face: u128,
}

impl<'a> LimitSampling<'a> {
    /// A sampling of the faces `patches` (all when `None`; ids beyond the surface are ignored)
    /// that holds at most `refined_faces` refined faces at a time (one face's ring at the least).
    fn new(surface: &'a Surface, levels: usize, boundary: BoundaryInterpolation, patches: Option<&[u32]>, refined_faces: u128) -> Self {
        let mesh = surface.mesh();
        let per_face = refined_face_count(mesh, levels) / mesh.face_count().max(1) as u128;
        let selected = patches.map(|list| {
            let mut selected = vec![false; mesh.face_count()];
            for &p in list {
                if let Some(slot) = selected.get_mut(p as usize) {
                    *slot = true;
                }
            }
            selected
        });
        let mut sampling = Self { surface, levels, boundary, selected, chunks: None, faces_of_vertex: Vec::new(), per_face };
        if refined_face_count(mesh, levels) > refined_faces {
            sampling.faces_of_vertex = vec![Vec::new(); mesh.vertex_count()];
            for f in 0..mesh.face_count() {
                for &v in mesh.polygons().face(f) {
                    sampling.faces_of_vertex[v as usize].push(f as u32);
                }
            }
            // A chunk's ring is a few times the chunk: a quarter of the budget for the chunk itself.
            let chunk_faces = (refined_faces / 4 / per_face.max(1)).clamp(1, u32::MAX as u128) as usize;
            let sampled: Vec<u32> = (0..mesh.face_count() as u32).filter(|&f| sampling.keeps(f)).collect();
            sampling.chunks = Some(sampled.chunks(chunk_faces).map(<[u32]>::to_vec).collect());
        }
        sampling
    }

    fn keeps(&self, patch: u32) -> bool {
        self.selected.as_ref().map_or(true, |s| s[patch as usize])
    }

    fn part_count(&self) -> usize {
        self.chunks.as_ref().map_or(1, Vec::len)
    }

    /// The samples of part `part` (below [`Self::part_count`]) and their errors (see
    /// [`sample_errors`]; `non_normalised` asks for the third).
    fn sample_part(&self, part: usize, non_normalised: bool) -> MeshResult<(LimitSamples, Vec<(f64, f64, f64, bool)>)> {
        let (surface, levels, boundary) = (self.surface, self.levels, self.boundary);
        let samples = match self.chunks.as_ref().map(|chunks| &chunks[part]) {
            None => limit_samples(surface, levels, boundary, &|patch| self.keeps(patch))?,
            Some(chunk) => {
                let mesh = surface.mesh();
                let ring_faces: u128 = chunk.iter().map(|&f| mesh.polygons().face(f as usize).len() as u128).sum::<u128>() * 9;
                crate::mesh::limits::ensure_memory(ring_faces.saturating_mul(self.per_face).saturating_mul(LIMIT_SAMPLE_BYTES_PER_FACE), || {
                    let (first, last, all) = (chunk[0], chunk[chunk.len() - 1], mesh.face_count());
                    match chunk.len() {
                        1 => format!("sampling the limit of face {first} (of {all}) with its neighbours refined {levels} times"),
                        n => format!("sampling the limit of {n} faces ({first} to {last}, of {all}) with their neighbours refined {levels} times"),
                    }
                })?;
                limit_samples_near(surface, levels, boundary, chunk, &self.faces_of_vertex)?
            }
        };
        let exact = if non_normalised {
            let options = crate::patches::BuildOptions { scheme: crate::patches::Scheme::Acc3, prepare: false, boundary, ..Default::default() };
            Some(Surface::build(&samples.refined, options)?)
        } else {
            None
        };
        let errors = sample_errors(surface, &samples, exact.as_ref());
        Ok((samples, errors))
    }
}

/// [`limit_distance`] one part at a time, so that a caller can stop between parts (the Python
/// bindings answer Ctrl-C there): one part when the whole refined mesh fits the budget, else
/// one per chunk of faces. Parts may be sampled in any order; the totals are sums and maxima.
pub struct LimitDistanceStudy<'a> {
    sampling: LimitSampling<'a>,
    totals: Totals,
}

impl<'a> LimitDistanceStudy<'a> {
    /// A study that holds at most [`REFINED_FACES_AT_A_TIME`] refined faces at a time.
    pub fn new(surface: &'a Surface, levels: usize, boundary: BoundaryInterpolation) -> Self {
        Self::with_budget(surface, levels, boundary, REFINED_FACES_AT_A_TIME)
    }

    /// A study that holds at most `refined_faces` refined faces at a time (one face's ring at
    /// the least).
    pub fn with_budget(surface: &'a Surface, levels: usize, boundary: BoundaryInterpolation, refined_faces: u128) -> Self {
        Self { sampling: LimitSampling::new(surface, levels, boundary, None, refined_faces), totals: Totals::default() }
    }

    /// The parts the samples are taken in (each within the refined-face budget).
    pub fn part_count(&self) -> usize {
        self.sampling.part_count()
    }

    /// Samples part `part` (below [`Self::part_count`]) and adds its errors to the totals.
    pub fn sample_part(&mut self, part: usize) -> MeshResult<()> {
        for (geometry, normal, _, converged) in self.sampling.sample_part(part, false)?.1 {
            self.totals.add(geometry, normal, converged);
        }
        Ok(())
    }

    /// The totals over the parts sampled.
    pub fn finish(self) -> LimitDistance {
        self.totals.finish(self.sampling.surface, self.sampling.levels)
    }

    /// Every part, then the totals.
    pub fn run(mut self) -> MeshResult<LimitDistance> {
        for part in 0..self.part_count() {
            self.sample_part(part)?;
        }
        Ok(self.finish())
    }
}

/// [`limit_errors`] one part at a time, as [`LimitDistanceStudy`]: the samples of each part are
/// appended to the arrays in the order of the parts (the whole sampling's order when there is
/// one part; chunk after chunk otherwise, each in its own order).
pub struct LimitErrorsStudy<'a> {
    sampling: LimitSampling<'a>,
    non_normalised: bool,
    errors: LimitErrors,
}

impl<'a> LimitErrorsStudy<'a> {
    /// A study that holds at most [`REFINED_FACES_AT_A_TIME`] refined faces at a time.
    pub fn new(surface: &'a Surface, levels: usize, boundary: BoundaryInterpolation, patches: Option<&[u32]>, non_normalised: bool) -> Self {
        Self::with_budget(surface, levels, boundary, patches, non_normalised, REFINED_FACES_AT_A_TIME)
    }

    /// A study that holds at most `refined_faces` refined faces at a time.
    pub fn with_budget(
        surface: &'a Surface,
        levels: usize,
        boundary: BoundaryInterpolation,
        patches: Option<&[u32]>,
        non_normalised: bool,
        refined_faces: u128,
    ) -> Self {
        Self { sampling: LimitSampling::new(surface, levels, boundary, patches, refined_faces), non_normalised, errors: LimitErrors::default() }
    }

    /// The parts the samples are taken in (each within the refined-face budget).
    pub fn part_count(&self) -> usize {
        self.sampling.part_count()
    }

    /// Samples part `part` and appends its samples' errors.
    pub fn sample_part(&mut self, part: usize) -> MeshResult<()> {
        let (samples, results) = self.sampling.sample_part(part, self.non_normalised)?;
        let errors = &mut self.errors;
        for (&(patch, u, v), (geometry, normal, non_normalised, converged)) in samples.starts.iter().zip(results) {
            errors.patch.push(patch);
            errors.u.push(u);
            errors.v.push(v);
            errors.geometry.push(geometry);
            errors.normal.push(normal);
            errors.non_normalised_normal.push(non_normalised);
            errors.converged.push(converged);
        }
        Ok(())
    }

    /// The per-sample errors of the parts sampled, in the order sampled.
    pub fn finish(self) -> LimitErrors {
        self.errors
    }

    /// Every part, then the arrays.
    pub fn run(mut self) -> MeshResult<LimitErrors> {
        for part in 0..self.part_count() {
            self.sample_part(part)?;
        }
        Ok(self.finish())
    }
}

/// The sums [`LimitDistance`] is made of, sample by sample.
#[derive(Default)]
struct Totals {
    samples: usize,
    geometry_max: f64,
    geometry_squares: f64,
    normals: usize,
    normal_max: f64,
    normal_squares: f64,
    failures: usize,
}

impl Totals {
    fn add(&mut self, geometry: f64, normal: f64, converged: bool) {
        self.samples += 1;
        self.geometry_max = self.geometry_max.max(geometry);
        self.geometry_squares += geometry * geometry;
        if !normal.is_nan() {
            self.normals += 1;
            self.normal_max = self.normal_max.max(normal);
            self.normal_squares += normal * normal;
        }
        self.failures += usize::from(!converged);
    }

    fn finish(&self, surface: &Surface, levels: usize) -> LimitDistance {
        let mut bbox = [[f64::INFINITY; 3], [f64::NEG_INFINITY; 3]];
        for p in surface.mesh().positions() {
            for c in 0..3 {
                bbox[0][c] = bbox[0][c].min(p[c]);
                bbox[1][c] = bbox[1][c].max(p[c]);
            }
        }
        let diagonal = dot(sub(bbox[1], bbox[0]), sub(bbox[1], bbox[0])).sqrt().max(f64::MIN_POSITIVE);
        let geometry_rms = (self.geometry_squares / self.samples.max(1) as f64).sqrt();
        LimitDistance {
            samples: self.samples,
            geometry_max: self.geometry_max,
            geometry_rms,
            geometry_max_relative: self.geometry_max / diagonal,
            geometry_rms_relative: geometry_rms / diagonal,
            normal_max: self.normal_max,
            normal_rms: (self.normal_squares / self.normals.max(1) as f64).sqrt(),
            projection_failures: self.failures,
            degenerate_normals: self.samples - self.normals,
            refinement_levels: levels,
        }
    }
}
