//! Ordered one-rings, boundary fans and the 2N+8 stencil of a face next to an extraordinary
//! vertex, in the labelling of `docs/conventions.md` ("One-rings, fans and the 2N+8 stencil").

use super::error::{MeshError, MeshResult};
use super::ids::{FaceId, HalfEdgeId, VertexId};
use super::topology::Topology;

/// The one-ring of a vertex `v` in a quad neighbourhood, counter-clockwise.
///
/// Interior vertex of valence N: `edge_neighbors = [e_1..e_N]`, `face_neighbors = [f_1..f_N]`
/// with face `F_i = (v, e_i, f_i, e_{i+1})`, and `outgoing[i]` the half-edge `v → e_{i+1}`.
/// Boundary vertex with k faces (a fan): `edge_neighbors = [e_0..e_k]`, where `e_0` and `e_k`
/// lie on the boundary, and `face_neighbors = [f_0..f_{k-1}]`, with `F_i = (v, e_i, f_i, e_{i+1})`.
/// The neighbours are vertex indices, as a stencil holds them.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OneRing {
    /// The vertex `v`.
    pub center: VertexId,
    /// `e_i`, the vertices at the other end of `v`'s edges.
    pub edge_neighbors: Vec<u32>,
    /// `f_i`, the vertices of `F_i` opposite `v`.
    pub face_neighbors: Vec<u32>,
    /// `F_i`.
    pub faces: Vec<FaceId>,
    /// The half-edge `v → e_i` of `F_i`.
    pub outgoing: Vec<HalfEdgeId>,
    /// Whether `v` is on the boundary (a fan, not a ring).
    pub is_boundary: bool,
}

impl OneRing {
    /// Number of faces around the centre.
    pub fn face_count(&self) -> usize {
        self.faces.len()
    }

    /// The mask-vector layout `[v, e…, f…]` of eq. (1).
    pub fn stencil(&self) -> Vec<u32> {
        let mut s = Vec::with_capacity(1 + self.edge_neighbors.len() + self.face_neighbors.len());
        s.push(self.center.0);
        s.extend_from_slice(&self.edge_neighbors);
        s.extend_from_slice(&self.face_neighbors);
        s
    }
}

/// The one-ring of `origin(start)` beginning with the face of `start`; for a boundary vertex
/// `start` must be its boundary half-edge (`Topology::vertex_halfedge`). Every face around the
/// vertex must be a quad.
pub fn one_ring_from(topology: Topology<'_>, start: HalfEdgeId) -> MeshResult<OneRing> {
    let center = topology.origin(start);
    let mut ring = OneRing {
        center,
        edge_neighbors: Vec::new(),
        face_neighbors: Vec::new(),
        faces: Vec::new(),
        outgoing: Vec::new(),
        is_boundary: topology.is_boundary_vertex(center),
    };
    for h in topology.fan_from(start) {
        let face = topology.face(h);
        if topology.face_size(face) != 4 {
            return Err(MeshError::RingNotOfQuads { vertex: center.index(), face: face.index(), sides: topology.face_size(face) as usize });
        }
        ring.edge_neighbors.push(topology.dest(h).0);
        ring.face_neighbors.push(topology.dest(topology.next(h)).0);
        ring.faces.push(face);
        ring.outgoing.push(h);
    }
    if let Some(&last) = ring.outgoing.last().filter(|_| ring.is_boundary) {
        ring.edge_neighbors.push(topology.origin(topology.prev(last)).0);
    }
    Ok(ring)
}

/// Where a face corner sits in its vertex's ring, as [`append_ring_stencil`] reports it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RingPosition {
    /// An interior vertex; the ring is labelled from the corner's face.
    Interior {
        /// Faces around the vertex.
        faces: usize,
    },
    /// A boundary vertex: a fan of faces.
    Boundary {
        /// Faces of the fan.
        faces: usize,
        /// The corner's face is `F_position` of the fan.
        position: usize,
        /// The vertex is interpolated (a sharp vertex); [`append_ring_stencil`], which sees
        /// only the topology, says `false`, and the assemblies set it from the mesh's features.
        corner: bool,
    },
}

/// Appends the ring vector `[v, e…, f…]` of corner `h` (the half-edge leaving the corner's
/// vertex in its face) to `out`, without allocating: labelled from the corner's face for an
/// interior vertex, as the whole fan for a boundary vertex. Faces around it must be quads.
pub fn append_ring_stencil(topology: Topology<'_>, h: HalfEdgeId, out: &mut Vec<u32>) -> MeshResult<RingPosition> {
    let center = topology.origin(h);
    let boundary = topology.is_boundary_vertex(center);
    // A boundary fan starts at the vertex's boundary half-edge, which is its stored first.
    let start = if boundary { topology.vertex_halfedge(center).unwrap_or(h) } else { h };
    let base = out.len();
    out.push(center.0);
    let mut faces = 0;
    let mut position = 0;
    for g in topology.fan_from(start) {
        let face = topology.face(g);
        if topology.face_size(face) != 4 {
            out.truncate(base);
            return Err(MeshError::RingNotOfQuads { vertex: center.index(), face: face.index(), sides: topology.face_size(face) as usize });
        }
        if g == h {
            position = faces;
        }
        out.push(topology.dest(g).0);
        faces += 1;
    }
    if boundary {
        let mut last = start;
        for g in topology.fan_from(start) {
            last = g;
        }
        out.push(topology.origin(topology.prev(last)).0);
    }
    for g in topology.fan_from(start) {
        out.push(topology.dest(topology.next(g)).0);
    }
    Ok(if boundary { RingPosition::Boundary { faces, position, corner: false } } else { RingPosition::Interior { faces } })
}

/// The 4×4 vertex grid of quad `f` when its four corners are regular interior vertices (four
/// quads each), `None` otherwise: `grid[4 a + b]` with the face's corners at (1, 1), (2, 1),
/// (2, 2), (1, 2) in its own order, a along its first edge (the patch's u). Each corner
/// contributes itself and the three vertices beyond it, placed by `corner_frame(corner, a, b)`
/// (the frame map of `schemes::frames::corner_to_patch` at degree 3, which the caller passes so
/// that this layer stays free of patches). Faces around the corners must be quads.
pub fn regular_grid(
    topology: Topology<'_>,
    f: FaceId,
    corner_frame: impl Fn(usize, usize, usize) -> (usize, usize),
) -> Option<[u32; 16]> {
    // Around a corner with outgoing half-edge s in this face, turning counter-clockwise
    // (`rotate_ccw`) gives r1, r2, r3 and back to s exactly when it has four faces. r1 is the
    // twin of the face's previous edge and r3 follows the twin of s, so one twin per face edge
    // and two more per corner decide everything (the chains stay short, which is what a
    // million faces cost: twelve loads, not sixteen one after the other).
    let edges = topology.face_halfedges(f);
    let mut twins = [HalfEdgeId::default(); 4];
    for (c, h) in edges.clone().enumerate() {
        twins[c] = topology.twin(h)?;
    }
    let mut grid = [0u32; 16];
    for (c, s) in edges.enumerate() {
        let r1 = twins[(c + 3) % 4];
        let r3 = topology.next(twins[c]);
        let r2 = topology.rotate_ccw(r1)?;
        if topology.rotate_ccw(r2) != Some(r3) {
            return None;
        }
        let place = |a: usize, b: usize| {
            let (i, j) = corner_frame(c, a, b);
            4 * i + j
        };
        grid[place(1, 1)] = topology.origin(s).0;
        grid[place(0, 1)] = topology.dest(r2).0;
        grid[place(1, 0)] = topology.dest(r3).0;
        grid[place(0, 0)] = topology.dest(topology.next(r2)).0;
    }
    Some(grid)
}

/// The one-ring of `v` starting at its first outgoing half-edge.
pub fn one_ring(topology: Topology<'_>, v: VertexId) -> MeshResult<OneRing> {
    let h = topology.vertex_halfedge(v).ok_or(MeshError::UnusedVertex { vertex: v.index() })?;
    one_ring_from(topology, h)
}

/// Checks that `origin(h)` is a regular interior vertex (4 quads) for the 2N+8 stencil.
fn require_regular(topology: Topology<'_>, h: HalfEdgeId) -> MeshResult<()> {
    let v = topology.origin(h);
    let quads = topology.outgoing(v).all(|g| topology.face_size(topology.face(g)) == 4);
    if topology.is_boundary_vertex(v) || topology.face_valence(v) != 4 || !quads {
        return Err(MeshError::StencilNotAvailable { vertex: v.index(), on_boundary: false });
    }
    Ok(())
}

/// Appends the 2N+8 stencil of the quad `F_1 = (v, e_1, f_1, e_2)` whose half-edge `h` runs
/// `v → e_1` (`docs/conventions.md`) to `out`: the 2N+1 one-ring of `v` labelled from `e_1`, then the 7
/// vertices that complete the 4×4 grid of the patch's three regular corners, in patch-grid
/// positions `(3,0), (3,1), (3,2), (3,3), (2,3), (1,3), (0,3)` (grid (i, j) with `v` at (1,1),
/// `e_1` at (2,1), `e_2` at (1,2); i along `v → e_1`). `v` must be interior and `e_1`, `f_1`,
/// `e_2` regular interior vertices.
pub fn append_ev_patch_stencil(topology: Topology<'_>, h: HalfEdgeId, out: &mut Vec<u32>) -> MeshResult<()> {
    let base = out.len();
    append_ring_stencil(topology, h, out)?;
    append_ev_patch_extras(topology, h, out).inspect_err(|_| out.truncate(base))
}

/// Appends the last 7 vertices of [`append_ev_patch_stencil`] (those beyond the patch's three
/// regular corners) to `out`, after checking that `v` is interior and `e_1`, `f_1`, `e_2` are
/// regular interior vertices; nothing is appended on an error.
pub fn append_ev_patch_extras(topology: Topology<'_>, h: HalfEdgeId, out: &mut Vec<u32>) -> MeshResult<()> {
    let v = topology.origin(h);
    let not_available = MeshError::StencilNotAvailable { vertex: v.index(), on_boundary: true };
    // An interior vertex's half-edges all have twins.
    let e1 = topology.twin(h).ok_or(not_available)?;
    let (f1, e2) = (topology.next(topology.next(h)), topology.prev(h));
    for corner in [e1, f1, e2] {
        require_regular(topology, corner)?;
    }
    // Around a regular interior vertex, from outgoing half-edge s: the k-th edge neighbour is
    // dest(rotate^k(s)) and the k-th diagonal dest(next(rotate^k(s))); every turn has a twin
    // there (checked just above), so the fallback of `unwrap_or` is never taken.
    let rotate = |s: HalfEdgeId, k: usize| (0..k).fold(s, |g, _| topology.rotate_ccw(g).unwrap_or(g));
    let edge = |s: HalfEdgeId, k: usize| topology.dest(rotate(s, k)).0;
    let diagonal = |s: HalfEdgeId, k: usize| topology.dest(topology.next(rotate(s, k))).0;
    out.extend_from_slice(&[
        diagonal(e1, 1),
        diagonal(f1, 1),
        edge(f1, 2),
        diagonal(f1, 2),
        edge(f1, 3),
        diagonal(f1, 3),
        diagonal(e2, 2),
    ]);
    Ok(())
}

/// The 2N+8 stencil of [`append_ev_patch_stencil`] as a vector.
pub fn ev_patch_stencil(topology: Topology<'_>, h: HalfEdgeId) -> MeshResult<Vec<u32>> {
    let mut stencil = Vec::new();
    append_ev_patch_stencil(topology, h, &mut stencil)?;
    Ok(stencil)
}
