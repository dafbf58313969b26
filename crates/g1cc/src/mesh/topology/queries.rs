//! Queries over a whole mesh's topology: boundary loops and connected components.

use super::{Topology, NONE};

impl Topology<'_> {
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
