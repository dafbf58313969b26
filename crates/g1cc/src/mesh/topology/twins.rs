//! The search for twins: every half-edge's opposite, each vertex's first outgoing half-edge and
//! the vertex flags, found vertex by vertex in parallel, with the manifold and orientation
//! checks. The tasks write one shared array at disjoint indices: that is the `unsafe` part, and
//! [`link_corners`] is its one safe entry.

use rayon::prelude::*;

use super::navigation::{FaceCycle, Quads};
use super::{Topology, VertexFlags, NONE};
use crate::mesh::error::{MeshError, MeshResult};
use crate::mesh::ids::{HalfEdgeId, VertexId};

/// Up to this many corners of a vertex are compared pairwise, above it sorted and searched.
const SCANNED_VALENCE: usize = 16;

/// Vertices per task of the parallel twin search.
const VERTICES_PER_TASK: usize = 1 << 12;

/// Below this many vertices (under a millisecond of matching), or with one rayon thread, the
/// twin search runs on the calling thread: handing work to rayon's threads and waiting for
/// them costs 0.1–0.5 ms on a VM, as much as a small mesh's whole search, and a lone worker
/// thread only moves the work to another core.
const SEQUENTIAL_BELOW_VERTICES: usize = 1 << 15;

/// What the search for twins found wrong around a vertex; the error users see is worked out
/// from it by [`link_corners`].
#[derive(Clone, Copy, PartialEq, Eq)]
enum Defect {
    /// Two half-edges run between the vertex and one neighbour in the same direction (three
    /// faces on an edge, or two faces disagreeing on orientation).
    Edge,
    /// The faces around the vertex form more than one fan.
    Fans,
}

/// The defects one task found: whether any edge is wrong, and the first vertex with fans.
#[derive(Clone, Copy, Default)]
struct TaskDefects {
    edge: bool,
    first_fans: Option<usize>,
}

/// `twin`, `vertex_halfedge` and the vertex flags, found vertex by vertex: every edge at `v` has its half-edges
/// among `v`'s corners (the outgoing one is a corner, the incoming one precedes a corner in its
/// face), so each vertex is matched on its own and the manifold checks are local too.
///
/// The corners of each vertex are first chained through the two output arrays themselves
/// (`vertex_halfedge[v]` the first, `twin[h]` the one after `h`), and a vertex's chain is
/// replaced by its results once read: no other memory is touched, and fresh memory is what
/// costs most at this size (a page fault per 4 KiB).
pub(super) fn link_corners(topology: Topology) -> MeshResult<(Vec<u32>, Vec<u32>, VertexFlags)> {
    let face_vertices = &topology.polygons.face_vertices;
    // Zeroed memory comes from the system as it is, where a fill would touch it twice.
    let mut twin = vec![0u32; face_vertices.len()];
    let mut vertex_halfedge = vec![NONE; topology.polygons.vertex_count()];
    // Chained from the last half-edge to the first, so that each chain runs in increasing order.
    for (h, &v) in face_vertices.iter().enumerate().rev() {
        twin[h] = vertex_halfedge[v as usize];
        vertex_halfedge[v as usize] = h as u32;
    }
    let twin_access = DisjointAccess(twin.as_mut_ptr());
    let vertex_count = vertex_halfedge.len();
    let mut flags = VertexFlags { extraordinary: vec![false; vertex_count], regular: vec![false; vertex_count] };
    let defects = match topology.half_edges.uniform_face_size {
        4 => link_vertices(face_vertices, Quads, &mut vertex_halfedge, &mut flags, &twin_access),
        _ => link_vertices(face_vertices, topology, &mut vertex_halfedge, &mut flags, &twin_access),
    };
    // Edge errors come first, in half-edge order, then the first non-manifold vertex: the
    // same error whatever the threads found first.
    if defects.iter().any(|d| d.edge) {
        return Err(first_edge_error(topology));
    }
    match defects.iter().find_map(|d| d.first_fans) {
        Some(vertex) => Err(MeshError::NonManifoldVertex { vertex }),
        None => Ok((twin, vertex_halfedge, flags)),
    }
}

/// One task of [`link_vertices`]: its number, and its vertices' chain starts and flags.
type VertexTask<'a> = (usize, ((&'a mut [u32], &'a mut [bool]), &'a mut [bool]));

/// Replaces each vertex's chain start in `vertex_halfedge` by its first outgoing half-edge,
/// writes the twins of its corners and its flags, in parallel tasks of consecutive vertices.
fn link_vertices<C: FaceCycle>(
    face_vertices: &[u32],
    cycle: C,
    vertex_halfedge: &mut [u32],
    flags: &mut VertexFlags,
    twin: &DisjointAccess,
) -> Vec<TaskDefects> {
    let link_task = |large: &mut LargeFan, (task, ((starts, extraordinary), regular)): VertexTask| {
        let mut found = TaskDefects::default();
        for (k, start) in starts.iter_mut().enumerate() {
            match link_fan(face_vertices, cycle, *start, twin, large) {
                Ok(fan) => {
                    *start = fan.first;
                    (extraordinary[k], regular[k]) = VertexFlags::classify(fan.faces, fan.boundary);
                }
                Err(Defect::Edge) => found.edge = true,
                Err(Defect::Fans) => found.first_fans = found.first_fans.or(Some(task * VERTICES_PER_TASK + k)),
            }
        }
        found
    };
    let (extraordinary, regular) = (&mut flags.extraordinary, &mut flags.regular);
    if vertex_halfedge.len() < SEQUENTIAL_BELOW_VERTICES || rayon::current_num_threads() == 1 {
        let mut large = LargeFan::default();
        let tasks = vertex_halfedge.chunks_mut(VERTICES_PER_TASK).zip(extraordinary.chunks_mut(VERTICES_PER_TASK));
        return tasks.zip(regular.chunks_mut(VERTICES_PER_TASK)).enumerate().map(|task| link_task(&mut large, task)).collect();
    }
    let tasks = vertex_halfedge.par_chunks_mut(VERTICES_PER_TASK).zip(extraordinary.par_chunks_mut(VERTICES_PER_TASK));
    tasks.zip(regular.par_chunks_mut(VERTICES_PER_TASK)).enumerate().map_init(LargeFan::default, link_task).collect()
}

/// Reads and writes of `twin` from the vertex tasks. Half-edge `h` is a corner of one vertex
/// only (its origin), and `twin[h]` is only read and written by the task of that vertex.
struct DisjointAccess(*mut u32);
// SAFETY: the pointer is only used at disjoint indices (above) while the vector it points into
// is alive and not otherwise accessed.
unsafe impl Sync for DisjointAccess {}

/// The corners of one vertex as columns: per corner `i`, its half-edge `v -> dest`, and the
/// origin `src` of the half-edge before it in its face (`src -> v`).
struct Corners<'c> {
    halfedge: &'c mut [u32],
    dest: &'c mut [u32],
    src: &'c mut [u32],
    /// Per corner `j`: the corner `i` whose twin precedes corner `j` in its face, which is the
    /// next corner counter-clockwise.
    ccw: &'c mut [u32],
}

impl Corners<'_> {
    /// Reads the chain from `h` into the columns, as far as they reach; returns how many
    /// corners were read and the chain's rest (`NONE` when it ended).
    #[inline]
    fn gather<C: FaceCycle>(&mut self, vertices: &[u32], cycle: C, mut h: u32, twin: &DisjointAccess, mut k: usize) -> (usize, u32) {
        while h != NONE && k < self.halfedge.len() {
            // SAFETY: see `DisjointAccess`; `h` is a corner of this vertex.
            let after = unsafe { *twin.0.add(h as usize) };
            self.halfedge[k] = h;
            self.dest[k] = vertices[cycle.next(h) as usize];
            self.src[k] = vertices[cycle.prev(h) as usize];
            k += 1;
            h = after;
        }
        (k, h)
    }

    /// Matches the first `k` corners, given how to find the corners whose `src` is a
    /// destination (their count and the last), writes their twins and checks that they form
    /// one fan.
    #[inline]
    fn link<C: FaceCycle>(
        &mut self,
        k: usize,
        cycle: C,
        twin: &DisjointAccess,
        sources_of: impl Fn(&Self, usize) -> Result<(usize, usize), Defect>,
    ) -> Result<Fan, Defect> {
        self.ccw[..k].fill(NONE);
        // The fan starts at the first outgoing boundary half-edge, else at the first corner.
        let mut first = None;
        for i in 0..k {
            let opposite = match sources_of(self, i)? {
                (0, _) => {
                    first = first.or(Some(i));
                    NONE
                }
                (1, j) => {
                    self.ccw[j] = i as u32;
                    cycle.prev(self.halfedge[j])
                }
                _ => return Err(Defect::Edge),
            };
            // SAFETY: see `DisjointAccess`; the chain through this corner has been read.
            unsafe { *twin.0.add(self.halfedge[i] as usize) = opposite };
        }
        let boundary = first.is_some();
        let first = first.unwrap_or(0);
        // One fan: turning counter-clockwise from the first corner meets all k of them.
        let (mut corner, mut steps) = (first, 1);
        while steps <= k {
            let next = self.ccw[corner];
            if next == NONE || next as usize == first {
                break;
            }
            corner = next as usize;
            steps += 1;
        }
        if steps != k {
            return Err(Defect::Fans);
        }
        Ok(Fan { first: self.halfedge[first], faces: k, boundary })
    }
}

/// What the twin search found around a manifold vertex.
struct Fan {
    /// The first outgoing half-edge (`NONE` for an unused vertex).
    first: u32,
    faces: usize,
    boundary: bool,
}

/// Matches the corners of one vertex, chained from `first_corner` through `twin`: writes the
/// twin of each and returns the vertex's fan. Up to `SCANNED_VALENCE` corners live on the
/// stack and are compared pairwise; more are sorted and searched in `large`, so a vertex of k
/// corners costs O(k log k).
#[inline]
fn link_fan<C: FaceCycle>(
    vertices: &[u32],
    cycle: C,
    first_corner: u32,
    twin: &DisjointAccess,
    large: &mut LargeFan,
) -> Result<Fan, Defect> {
    let mut columns = [[0u32; SCANNED_VALENCE]; 4];
    let [halfedge, dest, src, ccw] = &mut columns;
    let mut few = Corners { halfedge, dest, src, ccw };
    let (k, rest) = few.gather(vertices, cycle, first_corner, twin, 0);
    if k == 0 {
        return Ok(Fan { first: NONE, faces: 0, boundary: false });
    }
    if rest == NONE {
        return few.link(k, cycle, twin, |corners, i| {
            let d = corners.dest[i];
            if corners.dest[..i].contains(&d) {
                return Err(Defect::Edge);
            }
            let (src, mut found) = (&corners.src[..k], (0, 0));
            for (j, &s) in src.iter().enumerate() {
                if s == d {
                    found = (found.0 + 1, j);
                }
            }
            Ok(found)
        });
    }
    large.link(vertices, cycle, &few, rest, twin)
}

/// Per-task scratch for vertices of more than `SCANNED_VALENCE` corners, reused from vertex to
/// vertex: the four columns of [`Corners`], `(src, corner)` sorted, and the destinations sorted.
#[derive(Default)]
struct LargeFan {
    columns: [Vec<u32>; 4],
    by_src: Vec<(u32, u32)>,
    sorted_dest: Vec<u32>,
}

impl LargeFan {
    /// Continues the chain after the corners `few` read, then matches them all by search.
    fn link<C: FaceCycle>(&mut self, vertices: &[u32], cycle: C, few: &Corners, mut rest: u32, twin: &DisjointAccess) -> Result<Fan, Defect> {
        for (column, read) in self.columns.iter_mut().zip([&few.halfedge, &few.dest, &few.src]) {
            column.clear();
            column.extend_from_slice(read);
        }
        self.columns[3].resize(SCANNED_VALENCE, 0);
        let mut k = SCANNED_VALENCE;
        while rest != NONE {
            for column in &mut self.columns {
                column.resize(2 * k, 0);
            }
            let [halfedge, dest, src, ccw] = &mut self.columns;
            (k, rest) = Corners { halfedge, dest, src, ccw }.gather(vertices, cycle, rest, twin, k);
        }
        self.by_src.clear();
        self.by_src.extend(self.columns[2][..k].iter().enumerate().map(|(j, &s)| (s, j as u32)));
        self.by_src.sort_unstable();
        self.sorted_dest.clear();
        self.sorted_dest.extend_from_slice(&self.columns[1][..k]);
        self.sorted_dest.sort_unstable();
        if self.sorted_dest.windows(2).any(|w| w[0] == w[1]) {
            return Err(Defect::Edge);
        }
        let by_src = &self.by_src;
        let [halfedge, dest, src, ccw] = &mut self.columns;
        Corners { halfedge, dest, src, ccw }.link(k, cycle, twin, |corners, i| {
            let d = corners.dest[i];
            let begin = by_src.partition_point(|e| e.0 < d);
            let end = by_src.partition_point(|e| e.0 <= d);
            Ok((end - begin, by_src.get(begin).map_or(0, |e| e.1 as usize)))
        })
    }
}

/// The first half-edge, in index order, on an edge with more than two half-edges or with two
/// running the same way, as the error for it. Only called once such an edge is known to exist.
fn first_edge_error(topology: Topology) -> MeshError {
    let polygons = topology.polygons;
    // Each vertex's outgoing half-edges by destination, so that a huge fan costs O(k log k).
    let mut outgoing: Vec<Vec<(VertexId, HalfEdgeId)>> = vec![Vec::new(); polygons.vertex_count()];
    for h in topology.halfedges() {
        outgoing[topology.origin(h).index()].push((topology.dest(h), h));
    }
    for out in &mut outgoing {
        out.sort_unstable();
    }
    let between = |from: usize, to: usize| {
        let out = &outgoing[from];
        let begin = out.partition_point(|g| g.0.index() < to);
        let end = out.partition_point(|g| g.0.index() <= to);
        out[begin..end].iter().map(|g| g.1)
    };
    let face_of = |h: HalfEdgeId| topology.face(h).index();
    for h in topology.halfedges() {
        let (a, b) = (topology.origin(h).index(), topology.dest(h).index());
        let (same, opposite) = (between(a, b).count(), between(b, a).count());
        if same + opposite > 2 {
            let mut faces: Vec<usize> = between(a, b).chain(between(b, a)).map(face_of).collect();
            faces.sort_unstable();
            return MeshError::NonManifoldEdge { a: a.min(b), b: a.max(b), faces };
        }
        if same == 2 {
            let other_same = between(a, b).find(|&g| g != h).unwrap();
            let (fa, fb) = (face_of(h), face_of(other_same));
            return MeshError::InconsistentOrientation {
                face_a: fa.min(fb),
                face_b: fa.max(fb),
                a: a.min(b),
                b: a.max(b),
                orientable: crate::mesh::orientation::is_orientable(polygons),
            };
        }
    }
    unreachable!("an edge defect was reported but no half-edge shows it")
}
