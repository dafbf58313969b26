//! Half-edge topology over flat arrays (OpenSubdiv Vtr style), built in O(E log max valence):
//! the arrays ([`HalfEdges`]) and the navigation over them ([`Topology`]).
//!
//! Half-edge `h` is face corner `h` of `PolygonMesh::face_vertices`: it runs from that corner's
//! vertex to the next corner's vertex of the same face, so the half-edges of face `f` are
//! `face_offsets[f]..face_offsets[f + 1]` and no index array is stored for `next`/`prev`.
//! Boundary half-edges have no twin (`NONE`). Conventions: `docs/conventions.md`.

use rayon::prelude::*;

use super::error::{MeshError, MeshResult};
use super::polygon_mesh::PolygonMesh;

/// Marks a missing half-edge, face or vertex.
pub const NONE: u32 = u32::MAX;

/// Two classes of vertex the surface layers ask about for every face.
#[derive(Clone, Debug, Default)]
pub(crate) struct VertexFlags {
    pub(crate) extraordinary: Vec<bool>,
    /// Interior with four faces.
    pub(crate) regular: Vec<bool>,
}

impl VertexFlags {
    /// `(extraordinary, regular)` of a vertex in `faces` faces (0: unused), on the boundary
    /// or not.
    #[inline]
    pub(crate) fn classify(faces: usize, boundary: bool) -> (bool, bool) {
        let used = faces > 0;
        (used && if boundary { faces >= 3 } else { faces != 4 }, used && !boundary && faces == 4)
    }
}

/// Undirected edges: edges are numbered in the order of their first half-edge.
#[derive(Clone, Debug)]
struct Edges {
    /// Edge id of each half-edge.
    edge_of: Vec<u32>,
    /// Per edge, its half-edge with the smaller index.
    edge_halfedge: Vec<u32>,
}

impl Edges {
    fn number(twin: &[u32]) -> Self {
        // Pushed in order, never pre-filled: at this size, touching memory twice costs more
        // than the arithmetic.
        let mut edge_of = Vec::with_capacity(twin.len());
        let mut edge_halfedge = Vec::with_capacity(twin.len() / 2 + 1);
        for (h, &t) in twin.iter().enumerate() {
            if t == NONE || (h as u32) < t {
                edge_of.push(edge_halfedge.len() as u32);
                edge_halfedge.push(h as u32);
            } else {
                edge_of.push(edge_of[t as usize]);
            }
        }
        Self { edge_of, edge_halfedge }
    }
}

/// Up to this many corners of a vertex are compared pairwise, above it sorted and searched.
const SCANNED_VALENCE: usize = 16;

/// Vertices per task of the parallel twin search.
const VERTICES_PER_TASK: usize = 1 << 12;

/// Below this many vertices (under a millisecond of matching), or with one rayon thread, the
/// twin search runs on the calling thread: handing work to rayon's threads and waiting for
/// them costs 0.1–0.5 ms on a VM, as much as a small mesh's whole search, and a lone worker
/// thread only moves the work to another core.
const SEQUENTIAL_BELOW_VERTICES: usize = 1 << 15;

/// The half-edge arrays of a mesh. They hold no face data of their own: [`Topology`] views
/// them together with the mesh's [`PolygonMesh`].
#[derive(Clone, Debug)]
pub struct HalfEdges {
    /// Face size when every face has it (then the face of `h` is `h / size`), else 0.
    uniform_face_size: u32,
    /// Face of each half-edge; empty when the face size is uniform.
    face_of: Vec<u32>,
    /// Opposite half-edge, `NONE` on the boundary.
    twin: Vec<u32>,
    /// The undirected edges, numbered when first asked for (building a surface never asks).
    edges: std::sync::OnceLock<Edges>,
    /// Outgoing half-edge per vertex: the boundary one for a boundary vertex (so that turning
    /// counter-clockwise from it sweeps the whole fan), else the one with the smallest index;
    /// `NONE` for a vertex no face uses.
    vertex_halfedge: Vec<u32>,
    /// `Mesh::extraordinary_flags` and `Mesh::regular_flags`: found with the twins when these
    /// are searched (each vertex's faces are counted there anyway), else when first asked for.
    pub(crate) vertex_flags: std::sync::OnceLock<VertexFlags>,
}

impl HalfEdges {
    /// Builds and validates the half-edges: non-manifold edges, inconsistent orientation and
    /// non-manifold vertices are errors. `polygons` must have passed `validate_arrays`.
    pub fn build(polygons: &PolygonMesh) -> MeshResult<Self> {
        let mut half_edges = Self::without_twins(polygons);
        let (twin, vertex_halfedge, flags) = link_corners(Topology { polygons, half_edges: &half_edges })?;
        half_edges.twin = twin;
        half_edges.vertex_halfedge = vertex_halfedge;
        half_edges.vertex_flags = flags.into();
        Ok(half_edges)
    }

    /// Completes the arrays from known twins (of a mesh known to be manifold and oriented).
    pub(crate) fn from_twins(polygons: &PolygonMesh, twin: Vec<u32>) -> Self {
        let mut vertex_halfedge = vec![NONE; polygons.vertex_count()];
        for h in 0..twin.len() {
            let t = twin[h];
            let v = polygons.face_vertices[h] as usize;
            let current = vertex_halfedge[v];
            if current == NONE || (t == NONE && twin[current as usize] != NONE) {
                vertex_halfedge[v] = h as u32;
            }
        }
        Self { twin, vertex_halfedge, ..Self::without_twins(polygons) }
    }

    /// The face arrays, which `next` and `prev` need, with no twins and no vertices yet.
    fn without_twins(polygons: &PolygonMesh) -> Self {
        let sizes = polygons.face_offsets.windows(2).map(|w| w[1] - w[0]);
        let first_size = polygons.face_offsets[1] - polygons.face_offsets[0];
        let uniform_face_size = if sizes.clone().all(|s| s == first_size) { first_size } else { 0 };
        let mut face_of = Vec::new();
        if uniform_face_size == 0 {
            face_of = Vec::with_capacity(polygons.face_vertices.len());
            for (f, size) in sizes.enumerate() {
                face_of.extend(std::iter::repeat(f as u32).take(size as usize));
            }
        }
        Self {
            uniform_face_size,
            face_of,
            twin: Vec::new(),
            edges: Default::default(),
            vertex_halfedge: Vec::new(),
            vertex_flags: Default::default(),
        }
    }

    /// Known from the face sizes, which were compared once at build.
    pub(crate) fn is_all_quads(&self) -> bool {
        self.uniform_face_size == 4
    }

    fn edges(&self) -> &Edges {
        self.edges.get_or_init(|| Edges::number(&self.twin))
    }
}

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
fn link_corners(topology: Topology) -> MeshResult<(Vec<u32>, Vec<u32>, VertexFlags)> {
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

/// `next` and `prev` within a face, with quads answered by bit operations: the twin search is
/// compiled once for them (nearly every mesh after a subdivision step) and once for any mesh.
trait FaceCycle: Copy + Send + Sync {
    fn next(self, h: u32) -> u32;
    fn prev(self, h: u32) -> u32;
}

#[derive(Clone, Copy)]
struct Quads;

impl FaceCycle for Quads {
    #[inline]
    fn next(self, h: u32) -> u32 {
        (h & !3) | ((h + 1) & 3)
    }
    #[inline]
    fn prev(self, h: u32) -> u32 {
        (h & !3) | (h.wrapping_sub(1) & 3)
    }
}

impl FaceCycle for Topology<'_> {
    #[inline]
    fn next(self, h: u32) -> u32 {
        Topology::next(&self, h)
    }
    #[inline]
    fn prev(self, h: u32) -> u32 {
        Topology::prev(&self, h)
    }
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
    let mut outgoing: Vec<Vec<(u32, u32)>> = vec![Vec::new(); polygons.vertex_count()];
    for h in 0..topology.halfedge_count() as u32 {
        outgoing[topology.origin(h) as usize].push((topology.dest(h), h));
    }
    for out in &mut outgoing {
        out.sort_unstable();
    }
    let between = |from: usize, to: usize| {
        let out = &outgoing[from];
        let begin = out.partition_point(|g| (g.0 as usize) < to);
        let end = out.partition_point(|g| (g.0 as usize) <= to);
        out[begin..end].iter().map(|g| g.1)
    };
    let face_of = |h: u32| topology.face(h) as usize;
    for h in 0..topology.halfedge_count() as u32 {
        let (a, b) = (topology.origin(h) as usize, topology.dest(h) as usize);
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
                orientable: super::orientation::is_orientable(polygons),
            };
        }
    }
    unreachable!("an edge defect was reported but no half-edge shows it")
}

/// Half-edge navigation over a mesh: its faces ([`PolygonMesh`]) with their [`HalfEdges`].
#[derive(Clone, Copy, Debug)]
pub struct Topology<'a> {
    pub(crate) polygons: &'a PolygonMesh,
    pub(crate) half_edges: &'a HalfEdges,
}

impl<'a> Topology<'a> {
    pub fn vertex_count(&self) -> usize {
        self.half_edges.vertex_halfedge.len()
    }
    pub fn face_count(&self) -> usize {
        self.polygons.face_offsets.len() - 1
    }
    pub fn halfedge_count(&self) -> usize {
        self.polygons.face_vertices.len()
    }
    pub fn edge_count(&self) -> usize {
        self.half_edges.edges().edge_halfedge.len()
    }

    #[inline]
    pub fn origin(&self, h: u32) -> u32 {
        self.polygons.face_vertices[h as usize]
    }
    #[inline]
    pub fn dest(&self, h: u32) -> u32 {
        self.polygons.face_vertices[self.next(h) as usize]
    }
    #[inline]
    pub fn face(&self, h: u32) -> u32 {
        match self.half_edges.uniform_face_size {
            0 => self.half_edges.face_of[h as usize],
            // Quads are the common case, and a shift costs a cycle where a division costs 25.
            4 => h >> 2,
            size => h / size,
        }
    }
    #[inline]
    pub fn twin(&self, h: u32) -> u32 {
        self.half_edges.twin[h as usize]
    }
    #[inline]
    pub fn edge(&self, h: u32) -> u32 {
        self.half_edges.edges().edge_of[h as usize]
    }
    #[inline]
    pub fn next(&self, h: u32) -> u32 {
        match self.half_edges.uniform_face_size {
            0 => {
                let end = self.polygons.face_offsets[self.face(h) as usize + 1];
                if h + 1 == end { self.polygons.face_offsets[self.face(h) as usize] } else { h + 1 }
            }
            4 => Quads.next(h),
            size => if (h + 1) % size == 0 { h + 1 - size } else { h + 1 },
        }
    }
    #[inline]
    pub fn prev(&self, h: u32) -> u32 {
        match self.half_edges.uniform_face_size {
            0 => {
                let start = self.polygons.face_offsets[self.face(h) as usize];
                if h == start { self.polygons.face_offsets[self.face(h) as usize + 1] - 1 } else { h - 1 }
            }
            4 => Quads.prev(h),
            size => if h % size == 0 { h + size - 1 } else { h - 1 },
        }
    }
    #[inline]
    pub fn is_boundary_halfedge(&self, h: u32) -> bool {
        self.half_edges.twin[h as usize] == NONE
    }

    /// Half-edges of face `f`, in order.
    pub fn face_halfedges(&self, f: u32) -> std::ops::Range<u32> {
        self.polygons.face_offsets[f as usize]..self.polygons.face_offsets[f as usize + 1]
    }
    pub fn face_size(&self, f: u32) -> u32 {
        self.polygons.face_offsets[f as usize + 1] - self.polygons.face_offsets[f as usize]
    }
    pub fn face_vertices(&self, f: u32) -> &'a [u32] {
        self.polygons.face(f as usize)
    }

    /// The half-edge of edge `e` (either direction).
    pub fn edge_halfedge(&self, e: u32) -> u32 {
        self.half_edges.edges().edge_halfedge[e as usize]
    }
    pub fn is_boundary_edge(&self, e: u32) -> bool {
        self.is_boundary_halfedge(self.half_edges.edges().edge_halfedge[e as usize])
    }

    /// The first outgoing half-edge of `v` (its boundary one if `v` is on the boundary), `NONE`
    /// when no face uses `v`.
    pub fn vertex_halfedge(&self, v: u32) -> u32 {
        self.half_edges.vertex_halfedge[v as usize]
    }
    pub fn is_used(&self, v: u32) -> bool {
        self.half_edges.vertex_halfedge[v as usize] != NONE
    }
    pub fn is_boundary_vertex(&self, v: u32) -> bool {
        let h = self.half_edges.vertex_halfedge[v as usize];
        h != NONE && self.half_edges.twin[h as usize] == NONE
    }

    /// The next outgoing half-edge counter-clockwise around `origin(h)`, `NONE` past the last face
    /// of a boundary fan.
    #[inline]
    pub fn rotate_ccw(&self, h: u32) -> u32 {
        self.twin(self.prev(h))
    }

    /// Outgoing half-edges around `origin(start)`, counter-clockwise from `start`, each once.
    pub fn fan_from(&self, start: u32) -> impl Iterator<Item = u32> + 'a {
        let topology = *self;
        let mut current = start;
        let mut steps = 0usize;
        let limit = self.halfedge_count();
        std::iter::from_fn(move || {
            if current == NONE || steps > limit {
                return None;
            }
            let h = current;
            steps += 1;
            let next = topology.rotate_ccw(h);
            current = if next == start { NONE } else { next };
            Some(h)
        })
    }

    /// Outgoing half-edges of `v` counter-clockwise, starting at `vertex_halfedge(v)`.
    pub fn outgoing(&self, v: u32) -> impl Iterator<Item = u32> + 'a {
        self.fan_from(self.half_edges.vertex_halfedge[v as usize])
    }

    /// Number of faces around `v`.
    pub fn face_valence(&self, v: u32) -> usize {
        self.outgoing(v).count()
    }

    /// Number of edges at `v` (the paper's valence): faces, plus one on the boundary.
    pub fn valence(&self, v: u32) -> usize {
        let faces = self.face_valence(v);
        faces + usize::from(self.is_boundary_vertex(v))
    }

    /// Boundary loops, each as its boundary half-edges in order (the faces lie on their left).
    pub fn boundary_loops(&self) -> Vec<Vec<u32>> {
        let mut seen = vec![false; self.halfedge_count()];
        let mut loops = Vec::new();
        for h in 0..self.halfedge_count() as u32 {
            if !self.is_boundary_halfedge(h) || seen[h as usize] {
                continue;
            }
            let mut cycle = Vec::new();
            let mut g = h;
            while !seen[g as usize] {
                seen[g as usize] = true;
                cycle.push(g);
                g = self.half_edges.vertex_halfedge[self.dest(g) as usize];
            }
            loops.push(cycle);
        }
        loops
    }

    /// Connected component id of every face (through shared edges), and the component count.
    pub fn face_components(&self) -> (Vec<u32>, usize) {
        let mut component = vec![NONE; self.face_count()];
        let mut count = 0u32;
        let mut stack = Vec::new();
        for seed in 0..self.face_count() as u32 {
            if component[seed as usize] != NONE {
                continue;
            }
            component[seed as usize] = count;
            stack.push(seed);
            while let Some(f) = stack.pop() {
                for h in self.face_halfedges(f) {
                    let t = self.twin(h);
                    if t != NONE {
                        let g = self.face(t);
                        if component[g as usize] == NONE {
                            component[g as usize] = count;
                            stack.push(g);
                        }
                    }
                }
            }
            count += 1;
        }
        (component, count as usize)
    }
}
