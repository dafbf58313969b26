//! Queries over a whole mesh's topology: boundary loops and connected components.

use super::Topology;
use crate::mesh::ids::HalfEdgeId;

impl Topology<'_> {
    /// Boundary loops, each as its boundary half-edges in order (the faces lie on their left).
    pub fn boundary_loops(&self) -> Vec<Vec<HalfEdgeId>> {
        let mut seen = vec![false; self.halfedge_count()];
        let mut loops = Vec::new();
        for h in self.halfedges() {
            if !self.is_boundary_halfedge(h) || seen[h.index()] {
                continue;
            }
            let mut cycle = Vec::new();
            let mut g = h;
            while !seen[g.index()] {
                seen[g.index()] = true;
                cycle.push(g);
                // The next boundary half-edge starts where this one ends: the boundary one of
                // a boundary vertex is its stored first.
                g = HalfEdgeId(self.half_edges.vertex_halfedge[self.dest(g).index()]);
            }
            loops.push(cycle);
        }
        loops
    }

    /// Connected component id of every face (through shared edges), and the component count.
    pub fn face_components(&self) -> (Vec<u32>, usize) {
        let mut component: Vec<Option<u32>> = vec![None; self.face_count()];
        let mut count = 0u32;
        let mut stack = Vec::new();
        for seed in self.faces() {
            if component[seed.index()].is_some() {
                continue;
            }
            component[seed.index()] = Some(count);
            stack.push(seed);
            while let Some(f) = stack.pop() {
                for t in self.face_halfedges(f).filter_map(|h| self.twin(h)) {
                    let g = self.face(t);
                    if component[g.index()].is_none() {
                        component[g.index()] = Some(count);
                        stack.push(g);
                    }
                }
            }
            count += 1;
        }
        (component.into_iter().map(|c| c.unwrap_or_default()).collect(), count as usize)
    }
}
