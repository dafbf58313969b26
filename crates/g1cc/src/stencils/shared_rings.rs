//! Stencils that share the one-ring of a high-valence vertex, so that S stays linear in the size
//! of a face. Every patch with a corner at a vertex of N faces has that vertex's 2N + 1 (or
//! 2N + 2) ring vector in its stencil; around one vertex of valence N (what one face of N
//! vertices becomes once refined) the N patches would hold N copies, N² indices in all
//! (288 MB at N = 6000). A vertex with at least [`SHARED_RING_FACES`] faces keeps its ring
//! once instead, and each patch's stencil records where that ring goes and from which face it is
//! labelled. [`SmoothingOperator::stencil`](super::operator::SmoothingOperator::stencil) spells
//! such a stencil out when asked, in the same order, so every sum over it is the same.

use std::collections::HashMap;

use crate::mesh::rings::{append_ring_stencil, RingPosition};
use crate::mesh::{HalfEdgeId, Mesh, MeshResult, VertexId};

/// Vertices with at least this many faces share their ring: below it a stencil of its own
/// costs less than spelling one out per use, and the usual meshes (valences up to a few dozen)
/// keep stencils of their own.
pub const SHARED_RING_FACES: usize = 64;

/// The rings of the vertices with at least [`SHARED_RING_FACES`] faces, each stored once.
#[derive(Clone, Debug, Default)]
pub struct SharedRings {
    /// Ring r is `vertices[starts[r]..starts[r + 1]]`: the ring vector `[v, e…, f…]` labelled
    /// from the vertex's first outgoing half-edge (for a boundary vertex, the whole fan).
    starts: Vec<usize>,
    vertices: Vec<u32>,
    /// Per shared ring: whether its vertex is interior (its ring turns with the corner's face).
    interior: Vec<bool>,
    /// Per outgoing half-edge of a shared ring's vertex: the ring, the index of the half-edge's
    /// face in the fan, and the corner's ring position.
    corners: HashMap<HalfEdgeId, (u32, u32, RingPosition)>,
}

impl SharedRings {
    /// The rings of `mesh`'s vertices with at least [`SHARED_RING_FACES`] faces (only irregular
    /// vertices are looked at). A vertex whose ring cannot be formed (a face that is not a quad)
    /// is left out: the gathering of its patches reports the error as it would without sharing.
    pub fn of(mesh: &Mesh) -> Self {
        let topology = mesh.topology();
        let mut rings = Self { starts: vec![0], ..Self::default() };
        for (v, _) in mesh.regular_flags().iter().enumerate().filter(|(_, &regular)| !regular) {
            let v = VertexId(v as u32);
            let Some(start) = topology.vertex_halfedge(v).filter(|_| topology.face_valence(v) >= SHARED_RING_FACES) else {
                continue;
            };
            let base = rings.vertices.len();
            if append_ring_stencil(topology, start, &mut rings.vertices).is_err() {
                rings.vertices.truncate(base);
                continue;
            }
            let ring = (rings.starts.len() - 1) as u32;
            let interior = !topology.is_boundary_vertex(v);
            let faces = topology.face_valence(v);
            for (index, h) in topology.fan_from(start).enumerate() {
                let position = if interior {
                    RingPosition::Interior { faces }
                } else {
                    RingPosition::Boundary { faces, position: index, corner: false }
                };
                rings.corners.insert(h, (ring, index as u32, position));
            }
            rings.starts.push(rings.vertices.len());
            rings.interior.push(interior);
        }
        rings
    }

    /// Whether no vertex has a shared ring.
    pub fn is_empty(&self) -> bool {
        self.interior.is_empty()
    }

    /// The indices the rings take.
    pub fn word_count(&self) -> usize {
        self.vertices.len()
    }

    /// Appends ring `ring` labelled from its face `index` to `out`: what
    /// [`append_ring_stencil`] appends for that corner.
    fn append_ring(&self, ring: u32, index: u32, out: &mut Vec<u32>) {
        let words = &self.vertices[self.starts[ring as usize]..self.starts[ring as usize + 1]];
        if !self.interior[ring as usize] {
            out.extend_from_slice(words);
            return;
        }
        let faces = (words.len() - 1) / 2;
        let (edges, diagonals) = words[1..].split_at(faces);
        let k = index as usize;
        out.push(words[0]);
        for run in [edges, diagonals] {
            out.extend_from_slice(&run[k..]);
            out.extend_from_slice(&run[..k]);
        }
    }

    /// Spells out a stencil [`StencilBuilder::finish`] recorded with shared rings.
    pub fn spell_out(&self, words: &[u32]) -> Vec<u32> {
        let mut out = Vec::new();
        let mut at = 0;
        loop {
            let own = words[at] as usize;
            out.extend_from_slice(&words[at + 1..at + 1 + own]);
            at += 1 + own;
            if at == words.len() {
                return out;
            }
            self.append_ring(words[at], words[at + 1], &mut out);
            at += 2;
        }
    }
}

/// What an assembly's gathering writes one patch's stencil into: vertices of its own, and the
/// rings of its corners (shared where the corner's vertex has a shared ring).
pub struct StencilBuilder<'a> {
    rings: &'a SharedRings,
    /// The patch's own vertices, in stencil order.
    own: Vec<u32>,
    /// The shared rings in the stencil: (where in `own` it goes, ring, face index).
    shared: Vec<(usize, u32, u32)>,
}

impl<'a> StencilBuilder<'a> {
    /// A builder that refers to `rings` where it can.
    pub fn new(rings: &'a SharedRings) -> Self {
        Self { rings, own: Vec::new(), shared: Vec::new() }
    }

    /// Appends vertices of the patch's own.
    pub fn extend(&mut self, vertices: &[u32]) {
        self.own.extend_from_slice(vertices);
    }

    /// The vertices appended so far, for code that appends with a `Vec` (the 2N+8 stencil's
    /// extra vertices).
    pub fn own_vertices(&mut self) -> &mut Vec<u32> {
        &mut self.own
    }

    /// Appends the ring vector of corner `h` (as [`append_ring_stencil`]), by reference when
    /// its vertex has a shared ring.
    pub fn push_ring(&mut self, mesh: &Mesh, h: HalfEdgeId) -> MeshResult<RingPosition> {
        if let Some(&(ring, index, position)) = (!self.rings.is_empty()).then(|| self.rings.corners.get(&h)).flatten() {
            self.shared.push((self.own.len(), ring, index));
            return Ok(position);
        }
        append_ring_stencil(mesh.topology(), h, &mut self.own)
    }

    /// The whole stencil spelled out (for assemblies that combine stencils, as a boundary
    /// fan's union), and the builder emptied.
    pub fn take_vertices(&mut self) -> Vec<u32> {
        let mut words = Vec::new();
        if self.finish(&mut words) {
            words = self.rings.spell_out(&words);
        }
        words
    }

    /// Appends the stencil to `words` and empties the builder for the next patch. Returns
    /// whether it has shared rings: then the words are records (a count of own vertices, those
    /// vertices, a ring and its face index, and so on, ending with own vertices, perhaps none)
    /// that [`SharedRings::spell_out`] reads; else they are the stencil itself.
    pub fn finish(&mut self, words: &mut Vec<u32>) -> bool {
        if self.shared.is_empty() {
            words.extend_from_slice(&self.own);
            self.own.clear();
            return false;
        }
        let mut from = 0;
        for &(at, ring, index) in &self.shared {
            words.push((at - from) as u32);
            words.extend_from_slice(&self.own[from..at]);
            words.extend_from_slice(&[ring, index]);
            from = at;
        }
        words.push((self.own.len() - from) as u32);
        words.extend_from_slice(&self.own[from..]);
        self.own.clear();
        self.shared.clear();
        true
    }
}
