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
#[derive(Clone, Debug)]
pub(crate) struct VertexFlags {
    pub(crate) extraordinary: Vec<bool>,
    /// Interior with four faces.
    pub(crate) regular: Vec<bool>,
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

/// Up to this many outgoing half-edges a vertex's are scanned, above it sorted and searched.
const SCANNED_VALENCE: usize = 16;

/// Half-edges per task of the parallel twin search.
const HALFEDGES_PER_TASK: usize = 1 << 14;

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
    /// `Mesh::extraordinary_flags` and `Mesh::regular_flags`, kept once asked for (the
    /// topology never changes).
    pub(crate) vertex_flags: std::sync::OnceLock<VertexFlags>,
}

impl HalfEdges {
    /// Builds and validates the half-edges: non-manifold edges, inconsistent orientation and
    /// non-manifold vertices are errors. `polygons` must have passed `validate_arrays`.
    pub fn build(polygons: &PolygonMesh) -> MeshResult<Self> {
        let (twin, out_start) = find_twins(polygons)?;
        let half_edges = Self::from_twins(polygons, twin);
        half_edges.check_manifold_vertices(polygons, &out_start)?;
        Ok(half_edges)
    }

    /// Completes the arrays from known twins (of a mesh known to be manifold and oriented).
    pub(crate) fn from_twins(polygons: &PolygonMesh, twin: Vec<u32>) -> Self {
        let halfedge_count = twin.len();
        let sizes = polygons.face_offsets.windows(2).map(|w| w[1] - w[0]);
        let first_size = polygons.face_offsets[1] - polygons.face_offsets[0];
        let uniform_face_size = if sizes.clone().all(|s| s == first_size) { first_size } else { 0 };
        let mut face_of = Vec::new();
        if uniform_face_size == 0 {
            face_of = vec![0u32; halfedge_count];
            for (f, w) in polygons.face_offsets.windows(2).enumerate() {
                face_of[w[0] as usize..w[1] as usize].fill(f as u32);
            }
        }
        let mut vertex_halfedge = vec![NONE; polygons.vertex_count()];
        for h in 0..halfedge_count {
            let t = twin[h];
            let v = polygons.face_vertices[h] as usize;
            let current = vertex_halfedge[v];
            if current == NONE || (t == NONE && twin[current as usize] != NONE) {
                vertex_halfedge[v] = h as u32;
            }
        }
        Self { uniform_face_size, face_of, twin, edges: Default::default(), vertex_halfedge, vertex_flags: Default::default() }
    }

    fn edges(&self) -> &Edges {
        self.edges.get_or_init(|| Edges::number(&self.twin))
    }

    /// Every used vertex has one fan: at most one boundary outgoing half-edge, and turning
    /// around it from its first outgoing half-edge meets all its corners.
    /// `out_start[v]..out_start[v + 1]` counts the corners of v. A second boundary half-edge
    /// leaving v would start a fan of its own, which the turn from the first cannot reach, so
    /// counting the turn's steps finds both kinds of non-manifold vertex.
    fn check_manifold_vertices(&self, polygons: &PolygonMesh, out_start: &[u32]) -> MeshResult<()> {
        let topology = Topology { polygons, half_edges: self };
        let non_manifold = (0..polygons.vertex_count()).into_par_iter().with_min_len(4096).find_first(|&v| {
            let start = self.vertex_halfedge[v];
            start != NONE && topology.fan_from(start).count() != (out_start[v + 1] - out_start[v]) as usize
        });
        match non_manifold {
            Some(vertex) => Err(MeshError::NonManifoldVertex { vertex }),
            None => Ok(()),
        }
    }
}

/// Twins through the outgoing half-edges of each vertex (counting sort by origin), with the
/// non-manifold-edge and orientation checks; also where each vertex's outgoing half-edges start
/// in that sort (V + 1 entries).
fn find_twins(polygons: &PolygonMesh) -> MeshResult<(Vec<u32>, Vec<u32>)> {
    let vertex_count = polygons.vertex_count();
    let face_vertices = &polygons.face_vertices;
    let face_offsets = &polygons.face_offsets;
    let halfedge_count = face_vertices.len();
    // The vertex a half-edge points to, via its face's offsets.
    let mut dest = vec![0u32; halfedge_count];
    for w in face_offsets.windows(2) {
        let (start, end) = (w[0] as usize, w[1] as usize);
        for h in start..end {
            dest[h] = face_vertices[if h + 1 == end { start } else { h + 1 }];
        }
    }
    let mut out_start = vec![0u32; vertex_count + 1];
    for &v in face_vertices {
        out_start[v as usize + 1] += 1;
    }
    for v in 0..vertex_count {
        out_start[v + 1] += out_start[v];
    }
    // Each vertex's outgoing half-edges as (destination, half-edge) pairs, so that looking for
    // the half-edges between two vertices reads one short run of memory.
    let mut fill = out_start.clone();
    let mut outgoing = vec![(0u32, 0u32); halfedge_count];
    for (h, &v) in face_vertices.iter().enumerate() {
        outgoing[fill[v as usize] as usize] = (dest[h], h as u32);
        fill[v as usize] += 1;
    }
    drop(fill);
    // Half-edges between two vertices are found by scanning the origin's outgoing half-edges
    // when it has few, by binary search once they are sorted by destination when it has many:
    // O(E log max valence) even around a vertex with a million faces, and no sorting at all
    // for the usual valences.
    for v in 0..vertex_count {
        let out = &mut outgoing[out_start[v] as usize..out_start[v + 1] as usize];
        if out.len() > SCANNED_VALENCE {
            out.sort_unstable();
        }
    }
    let outgoing = &outgoing;
    let dest = &dest;
    // The half-edges from `from` to `to`: how many, and the first two.
    let towards = |from: usize, to: usize| -> (usize, [u32; 2]) {
        let mut out = &outgoing[out_start[from] as usize..out_start[from + 1] as usize];
        if out.len() > SCANNED_VALENCE {
            let begin = out.partition_point(|g| (g.0 as usize) < to);
            let end = out.partition_point(|g| (g.0 as usize) <= to);
            out = &out[begin..end];
        }
        let mut found = (0, [NONE; 2]);
        for &(d, g) in out {
            if d as usize == to {
                if found.0 < 2 {
                    found.1[found.0] = g;
                }
                found.0 += 1;
            }
        }
        found
    };
    let face_of_halfedge = |h: u32| face_offsets.partition_point(|&o| o <= h) - 1;

    // What is wrong at half-edge h, if anything: the edge it lies on has more than two
    // half-edges, or two running the same way.
    let check = |h: usize| -> MeshResult<()> {
        let (a, b) = (face_vertices[h] as usize, dest[h] as usize);
        let (same_count, same) = towards(a, b);
        let (opposite_count, _) = towards(b, a);
        if same_count + opposite_count > 2 {
            let between = |from: usize, to: usize| {
                outgoing[out_start[from] as usize..out_start[from + 1] as usize].iter().filter(move |g| g.0 as usize == to)
            };
            let mut faces: Vec<usize> = between(a, b).chain(between(b, a)).map(|g| face_of_halfedge(g.1)).collect();
            faces.sort_unstable();
            return Err(MeshError::NonManifoldEdge { a: a.min(b), b: a.max(b), faces });
        }
        if same_count == 2 {
            let other_same = if same[0] as usize == h { same[1] } else { same[0] };
            let (fa, fb) = (face_of_halfedge(h as u32), face_of_halfedge(other_same));
            return Err(MeshError::InconsistentOrientation {
                face_a: fa.min(fb),
                face_b: fa.max(fb),
                a: a.min(b),
                b: a.max(b),
                orientable: super::orientation::is_orientable(polygons),
            });
        }
        Ok(())
    };
    // Every edge with something wrong has a half-edge that does not see exactly one opposite
    // (two a → b half-edges: the b → a ones see two, or, if there are none, the a → b ones see
    // none), so only those are checked in the parallel pass; the usual interior half-edge
    // costs one scan.
    let mut twin = vec![NONE; halfedge_count];
    let tasks: Vec<MeshResult<()>> = twin
        .par_chunks_mut(HALFEDGES_PER_TASK)
        .enumerate()
        .map(|(task, twins)| {
            for (k, twin) in twins.iter_mut().enumerate() {
                let h = task * HALFEDGES_PER_TASK + k;
                let (opposite_count, opposite) = towards(dest[h] as usize, face_vertices[h] as usize);
                *twin = opposite[0];
                if opposite_count != 1 {
                    check(h)?;
                }
            }
            Ok(())
        })
        .collect();
    if tasks.iter().any(Result::is_err) {
        // The error users see is the first in half-edge order, whatever the threads found.
        (0..halfedge_count).try_for_each(check)?;
    }
    Ok((twin, out_start))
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
            4 => (h & !3) | ((h + 1) & 3),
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
            4 => (h & !3) | (h.wrapping_sub(1) & 3),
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
