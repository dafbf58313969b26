//! Half-edge topology over flat arrays (OpenSubdiv Vtr style), built in O(E · max valence).
//!
//! Half-edge `h` is face corner `h` of `PolygonMesh::face_vertices`: it runs from that corner's
//! vertex to the next corner's vertex of the same face, so the half-edges of face `f` are
//! `face_offsets[f]..face_offsets[f + 1]` and no index array is stored for `next`/`prev`.
//! Boundary half-edges have no twin (`NONE`). Conventions: `docs/conventions.md`.

use super::error::{MeshError, MeshResult};
use super::polygon_mesh::PolygonMesh;

/// Marks a missing half-edge, face or vertex.
pub const NONE: u32 = u32::MAX;

#[derive(Clone, Debug)]
pub struct Topology {
    face_offsets: Vec<u32>,
    face_vertices: Vec<u32>,
    /// Face of each half-edge.
    face_of: Vec<u32>,
    /// Opposite half-edge, `NONE` on the boundary.
    twin: Vec<u32>,
    /// Undirected edge id of each half-edge.
    edge_of: Vec<u32>,
    /// One half-edge per edge (the one with the smaller index when interior).
    edge_halfedge: Vec<u32>,
    /// Outgoing half-edge per vertex: the boundary one for a boundary vertex (so that turning
    /// counter-clockwise from it sweeps the whole fan), `NONE` for a vertex no face uses.
    vertex_halfedge: Vec<u32>,
}

impl Topology {
    /// Builds and validates the topology: non-manifold edges, inconsistent orientation and
    /// non-manifold vertices are errors. `polygons` must have passed `validate_arrays`.
    pub fn build(polygons: &PolygonMesh) -> MeshResult<Self> {
        let vertex_count = polygons.vertex_count();
        let halfedge_count = polygons.face_vertices.len();
        let face_offsets = polygons.face_offsets.clone();
        let face_vertices = polygons.face_vertices.clone();

        let mut face_of = vec![0u32; halfedge_count];
        for f in 0..polygons.face_count() {
            face_of[face_offsets[f] as usize..face_offsets[f + 1] as usize].fill(f as u32);
        }
        let next = |h: usize| -> usize {
            let f = face_of[h] as usize;
            if h + 1 == face_offsets[f + 1] as usize { face_offsets[f] as usize } else { h + 1 }
        };

        // Outgoing half-edges grouped by origin vertex (counting sort).
        let mut out_start = vec![0u32; vertex_count + 1];
        for &v in &face_vertices {
            out_start[v as usize + 1] += 1;
        }
        for v in 0..vertex_count {
            out_start[v + 1] += out_start[v];
        }
        let mut fill = out_start.clone();
        let mut outgoing = vec![0u32; halfedge_count];
        for (h, &v) in face_vertices.iter().enumerate() {
            outgoing[fill[v as usize] as usize] = h as u32;
            fill[v as usize] += 1;
        }
        let outgoing_of = |v: usize| &outgoing[out_start[v] as usize..out_start[v + 1] as usize];

        let mut twin = vec![NONE; halfedge_count];
        for h in 0..halfedge_count {
            let a = face_vertices[h] as usize;
            let b = face_vertices[next(h)] as usize;
            let mut other_same = NONE;
            let mut same_count = 0;
            let mut opposite_count = 0;
            for &g in outgoing_of(a) {
                if face_vertices[next(g as usize)] as usize == b {
                    same_count += 1;
                    if g as usize != h {
                        other_same = g;
                    }
                }
            }
            for &g in outgoing_of(b) {
                if face_vertices[next(g as usize)] as usize == a {
                    opposite_count += 1;
                    twin[h] = g;
                }
            }
            if same_count + opposite_count > 2 {
                let mut faces: Vec<usize> = outgoing_of(a).iter().chain(outgoing_of(b))
                    .filter(|&&g| {
                        let d = face_vertices[next(g as usize)] as usize;
                        (face_vertices[g as usize] as usize == a && d == b) || (face_vertices[g as usize] as usize == b && d == a)
                    })
                    .map(|&g| face_of[g as usize] as usize)
                    .collect();
                faces.sort_unstable();
                return Err(MeshError::NonManifoldEdge { a: a.min(b), b: a.max(b), faces });
            }
            if same_count == 2 {
                let (fa, fb) = (face_of[h], face_of[other_same as usize]);
                return Err(MeshError::InconsistentOrientation {
                    face_a: fa.min(fb) as usize,
                    face_b: fa.max(fb) as usize,
                    a: a.min(b),
                    b: a.max(b),
                    orientable: super::orientation::is_orientable(polygons),
                });
            }
        }

        let mut edge_of = vec![NONE; halfedge_count];
        let mut edge_halfedge = Vec::with_capacity(halfedge_count / 2 + 1);
        for h in 0..halfedge_count {
            if twin[h] == NONE || (h as u32) < twin[h] {
                edge_of[h] = edge_halfedge.len() as u32;
                if twin[h] != NONE {
                    edge_of[twin[h] as usize] = edge_halfedge.len() as u32;
                }
                edge_halfedge.push(h as u32);
            }
        }

        let mut topology = Topology {
            face_offsets,
            face_vertices,
            face_of,
            twin,
            edge_of,
            edge_halfedge,
            vertex_halfedge: vec![NONE; vertex_count],
        };
        for v in 0..vertex_count {
            let out = outgoing_of(v);
            let Some(&first) = out.first() else { continue };
            let mut boundary = out.iter().copied().filter(|&g| topology.twin[g as usize] == NONE);
            let start = boundary.next().unwrap_or(first);
            if boundary.next().is_some() || topology.fan_from(start).count() != out.len() {
                return Err(MeshError::NonManifoldVertex { vertex: v });
            }
            topology.vertex_halfedge[v] = start;
        }
        Ok(topology)
    }

    pub fn vertex_count(&self) -> usize {
        self.vertex_halfedge.len()
    }
    pub fn face_count(&self) -> usize {
        self.face_offsets.len() - 1
    }
    pub fn halfedge_count(&self) -> usize {
        self.face_vertices.len()
    }
    pub fn edge_count(&self) -> usize {
        self.edge_halfedge.len()
    }

    #[inline]
    pub fn origin(&self, h: u32) -> u32 {
        self.face_vertices[h as usize]
    }
    #[inline]
    pub fn dest(&self, h: u32) -> u32 {
        self.face_vertices[self.next(h) as usize]
    }
    #[inline]
    pub fn face(&self, h: u32) -> u32 {
        self.face_of[h as usize]
    }
    #[inline]
    pub fn twin(&self, h: u32) -> u32 {
        self.twin[h as usize]
    }
    #[inline]
    pub fn edge(&self, h: u32) -> u32 {
        self.edge_of[h as usize]
    }
    #[inline]
    pub fn next(&self, h: u32) -> u32 {
        let f = self.face_of[h as usize] as usize;
        if h + 1 == self.face_offsets[f + 1] { self.face_offsets[f] } else { h + 1 }
    }
    #[inline]
    pub fn prev(&self, h: u32) -> u32 {
        let f = self.face_of[h as usize] as usize;
        if h == self.face_offsets[f] { self.face_offsets[f + 1] - 1 } else { h - 1 }
    }
    #[inline]
    pub fn is_boundary_halfedge(&self, h: u32) -> bool {
        self.twin[h as usize] == NONE
    }

    /// Half-edges of face `f`, in order.
    pub fn face_halfedges(&self, f: u32) -> std::ops::Range<u32> {
        self.face_offsets[f as usize]..self.face_offsets[f as usize + 1]
    }
    pub fn face_size(&self, f: u32) -> u32 {
        self.face_offsets[f as usize + 1] - self.face_offsets[f as usize]
    }
    pub fn face_vertices(&self, f: u32) -> &[u32] {
        &self.face_vertices[self.face_offsets[f as usize] as usize..self.face_offsets[f as usize + 1] as usize]
    }

    /// The half-edge of edge `e` (either direction).
    pub fn edge_halfedge(&self, e: u32) -> u32 {
        self.edge_halfedge[e as usize]
    }
    pub fn is_boundary_edge(&self, e: u32) -> bool {
        self.is_boundary_halfedge(self.edge_halfedge[e as usize])
    }

    /// The first outgoing half-edge of `v` (its boundary one if `v` is on the boundary), `NONE`
    /// when no face uses `v`.
    pub fn vertex_halfedge(&self, v: u32) -> u32 {
        self.vertex_halfedge[v as usize]
    }
    pub fn is_used(&self, v: u32) -> bool {
        self.vertex_halfedge[v as usize] != NONE
    }
    pub fn is_boundary_vertex(&self, v: u32) -> bool {
        let h = self.vertex_halfedge[v as usize];
        h != NONE && self.twin[h as usize] == NONE
    }

    /// The next outgoing half-edge counter-clockwise around `origin(h)`, `NONE` past the last face
    /// of a boundary fan.
    #[inline]
    pub fn rotate_ccw(&self, h: u32) -> u32 {
        self.twin(self.prev(h))
    }

    /// Outgoing half-edges around `origin(start)`, counter-clockwise from `start`, each once.
    pub fn fan_from(&self, start: u32) -> impl Iterator<Item = u32> + '_ {
        let mut current = start;
        let mut steps = 0usize;
        let limit = self.halfedge_count();
        std::iter::from_fn(move || {
            if current == NONE || steps > limit {
                return None;
            }
            let h = current;
            steps += 1;
            let next = self.rotate_ccw(h);
            current = if next == start { NONE } else { next };
            Some(h)
        })
    }

    /// Outgoing half-edges of `v` counter-clockwise, starting at `vertex_halfedge(v)`.
    pub fn outgoing(&self, v: u32) -> impl Iterator<Item = u32> + '_ {
        self.fan_from(self.vertex_halfedge[v as usize])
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
                g = self.vertex_halfedge[self.dest(g) as usize];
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
