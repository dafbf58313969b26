//! The vector space of the vertices around an interior extraordinary vertex of valence N, in
//! which the paper's masks and its rotation `C` (`docs/conventions.md`) are written.
//!
//! Layout (length 6N + 1): `[v, e_1..e_N, f_1..f_N, g⁰_1..g⁰_N, g¹_1..g¹_N, g²_1..g²_N,
//! g³_1..g³_N]`, where `gᵇ_k` is the vertex at grid position `(3, b)` of patch k (the patch on
//! face `F_k = (v, e_k, f_k, e_{k+1})`, grid `(i, j)` with v at (1,1), `e_k` at (2,1), `e_{k+1}`
//! at (1,2)). Patch k's positions (2,3), (1,3), (0,3) are patch k+1's (3,0), (3,1), (3,2), so
//! these 6N + 1 vertices are every vertex any of the N patches uses, and rotating by one patch,
//! `(C x)_i = x_{i+1}` in every block, maps the masks of patch k+1 to those of patch k. Patch 1's
//! 2N+8 stencil (`mesh::rings::ev_patch_stencil`) is `[v, e, f, g⁰_1, g¹_1, g²_1, g³_1, g⁰_2, g¹_2,
//! g²_2]`.

/// Index arithmetic of the neighbourhood of an EV of valence `n`.
#[derive(Clone, Copy, Debug)]
pub struct EvNeighbourhood {
    /// The valence.
    pub n: usize,
}

impl EvNeighbourhood {
    /// The neighbourhood of an EV of valence `n` (at least 3).
    pub fn new(n: usize) -> Self {
        assert!(n >= 3, "an extraordinary vertex has valence 3 or more, not {n}");
        Self { n }
    }

    /// Its vertices: `6n + 1`.
    pub fn len(&self) -> usize {
        6 * self.n + 1
    }

    fn wrap(&self, k: isize) -> usize {
        (k - 1).rem_euclid(self.n as isize) as usize
    }
    /// The index of `v` itself.
    pub fn v(&self) -> usize {
        0
    }
    /// `e_k` (1-based, cyclic).
    pub fn e(&self, k: isize) -> usize {
        1 + self.wrap(k)
    }
    /// `f_k` (1-based, cyclic).
    pub fn f(&self, k: isize) -> usize {
        1 + self.n + self.wrap(k)
    }
    /// `gᵇ_k`, grid position (3, b) of patch k.
    pub fn g(&self, b: usize, k: isize) -> usize {
        1 + (2 + b) * self.n + self.wrap(k)
    }

    /// The vertex at grid position (x, y) of patch 1 (any position of the 4×4 grid but (0,0),
    /// which lies behind the EV).
    pub fn grid(&self, x: usize, y: usize) -> usize {
        match (x, y) {
            (1, 1) => self.v(),
            (2, 1) => self.e(1),
            (1, 2) => self.e(2),
            (2, 2) => self.f(1),
            (1, 0) => self.e(0),
            (2, 0) => self.f(0),
            (0, 1) => self.e(3),
            (0, 2) => self.f(2),
            (3, b) => self.g(b, 1),
            (2, 3) => self.g(0, 2),
            (1, 3) => self.g(1, 2),
            (0, 3) => self.g(2, 2),
            _ => panic!("grid position ({x}, {y}) is not in the neighbourhood of patch 1"),
        }
    }

    /// `C^s x`: the masks of patch k + s seen from patch k.
    pub fn rotate(&self, x: &[f64], s: isize) -> Vec<f64> {
        let mut out = vec![0.0; self.len()];
        out[0] = x[0];
        for block in 0..6 {
            for i in 0..self.n {
                let from = (i as isize + s).rem_euclid(self.n as isize) as usize;
                out[1 + block * self.n + i] = x[1 + block * self.n + from];
            }
        }
        out
    }

    /// Neighbourhood index of each slot of patch 1's 2N+8 stencil.
    pub fn patch_stencil(&self) -> Vec<usize> {
        let mut slots: Vec<usize> = (0..2 * self.n + 1).collect();
        slots.extend([self.g(0, 1), self.g(1, 1), self.g(2, 1), self.g(3, 1), self.g(0, 2), self.g(1, 2), self.g(2, 2)]);
        slots
    }

    /// Names of the 2N+8 stencil vertices, in order.
    pub fn stencil_labels(&self) -> Vec<String> {
        let mut labels = vec!["v".to_string()];
        labels.extend((1..=self.n).map(|k| format!("e{k}")));
        labels.extend((1..=self.n).map(|k| format!("f{k}")));
        labels.extend(["(3,0)", "(3,1)", "(3,2)", "(3,3)", "(2,3)", "(1,3)", "(0,3)"].map(String::from));
        labels
    }

    /// Restricts a neighbourhood vector to patch 1's stencil; `None` if it has weight on a
    /// vertex outside the stencil.
    pub fn to_patch_stencil(&self, x: &[f64]) -> Option<Vec<f64>> {
        let slots = self.patch_stencil();
        let mut inside = vec![false; self.len()];
        for &s in &slots {
            inside[s] = true;
        }
        if x.iter().zip(&inside).any(|(&w, &i)| !i && w != 0.0) {
            return None;
        }
        Some(slots.iter().map(|&s| x[s]).collect())
    }

    /// A whole net of masks restricted to patch 1's stencil (`None` if any mask leaves it).
    pub fn net_to_patch_stencil(&self, net: &[Vec<Vec<f64>>]) -> Option<Vec<Vec<Vec<f64>>>> {
        net.iter().map(|row| row.iter().map(|mask| self.to_patch_stencil(mask)).collect()).collect()
    }

    /// Zeroes the outer blocks: for masks that depend on the one-ring only (M10, M20, M11),
    /// whose outer weights are zero in exact arithmetic and round-off in floating point.
    pub fn one_ring_part(&self, x: &[f64]) -> Vec<f64> {
        let mut out = x.to_vec();
        out[2 * self.n + 1..].fill(0.0);
        out
    }
}
