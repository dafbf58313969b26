//! The smoothing operator S (Definition 3 of the paper): all Bézier control points are
//! `S · V` for the mesh vertices V. It is stored factored, as OpenSubdiv stores stencil tables:
//! per patch a list of mesh vertices (its stencil) and the id of a mask shared by every patch with
//! the same local configuration (valences, boundary position, scheme), so a million-patch S costs
//! about one stencil per patch, and the dense per-configuration masks are computed once.

use rayon::prelude::*;

/// The masks of one patch over its stencil, by control point `r = i (d + 1) + j` (i along u).
#[derive(Clone, Debug, PartialEq)]
pub struct PatchMask {
    pub degree: usize,
    /// (control point, stencil slot, weight), sorted by control point; zero weights left out.
    pub entries: Vec<(u16, u16, f64)>,
}

impl PatchMask {
    /// From dense rows (one per control point, each over the stencil slots).
    pub fn from_dense(degree: usize, rows: &[Vec<f64>]) -> Self {
        assert_eq!(rows.len(), (degree + 1) * (degree + 1));
        let mut entries = Vec::new();
        for (r, row) in rows.iter().enumerate() {
            for (slot, &w) in row.iter().enumerate() {
                if w != 0.0 {
                    entries.push((r as u16, slot as u16, w));
                }
            }
        }
        Self { degree, entries }
    }

    pub fn control_point_count(&self) -> usize {
        (self.degree + 1) * (self.degree + 1)
    }
}

/// S in factored form; see the module documentation.
#[derive(Clone, Debug, Default)]
pub struct SmoothingOperator {
    pub(crate) vertex_count: usize,
    /// Per patch: the first control point (P + 1 entries).
    pub(crate) control_offsets: Vec<u32>,
    /// Per patch: its stencil, `stencil_vertices[stencil_offsets[p]..stencil_offsets[p + 1]]`.
    pub(crate) stencil_offsets: Vec<u32>,
    pub(crate) stencil_vertices: Vec<u32>,
    /// Per patch: the id of its mask in `masks`.
    pub(crate) patch_masks: Vec<u32>,
    pub(crate) masks: Vec<PatchMask>,
}

impl SmoothingOperator {
    /// Starts an operator over `vertex_count` mesh vertices.
    pub fn new(vertex_count: usize) -> Self {
        Self { vertex_count, control_offsets: vec![0], stencil_offsets: vec![0], ..Default::default() }
    }

    /// Adds a mask to the shared table and returns its id.
    pub fn add_mask(&mut self, mask: PatchMask) -> u32 {
        self.masks.push(mask);
        (self.masks.len() - 1) as u32
    }

    /// Appends a patch: its stencil and the id of its mask.
    pub fn push_patch(&mut self, stencil: &[u32], mask: u32) {
        let degree = self.masks[mask as usize].degree;
        let last = *self.control_offsets.last().unwrap();
        self.control_offsets.push(last + ((degree + 1) * (degree + 1)) as u32);
        self.stencil_vertices.extend_from_slice(stencil);
        self.stencil_offsets.push(self.stencil_vertices.len() as u32);
        self.patch_masks.push(mask);
    }

    pub fn patch_count(&self) -> usize {
        self.patch_masks.len()
    }
    pub fn vertex_count(&self) -> usize {
        self.vertex_count
    }
    /// Total number of control points (rows of S).
    pub fn control_point_count(&self) -> usize {
        *self.control_offsets.last().unwrap() as usize
    }
    pub fn degree(&self, patch: usize) -> usize {
        self.masks[self.patch_masks[patch] as usize].degree
    }
    pub fn degrees(&self) -> Vec<u8> {
        (0..self.patch_count()).map(|p| self.degree(p) as u8).collect()
    }
    pub fn stencil(&self, patch: usize) -> &[u32] {
        &self.stencil_vertices[self.stencil_offsets[patch] as usize..self.stencil_offsets[patch + 1] as usize]
    }
    pub fn mask(&self, patch: usize) -> &PatchMask {
        &self.masks[self.patch_masks[patch] as usize]
    }

    /// Control points `S · positions`, patch after patch (in parallel over patches).
    pub fn apply(&self, positions: &[[f64; 3]]) -> Vec<[f64; 3]> {
        let mut points = vec![[0.0; 3]; self.control_point_count()];
        self.apply_into(positions, &mut points);
        points
    }

    /// `S · positions` written over `points` (one per control point): re-evaluation after the
    /// vertices move reuses the memory of the previous control points, which at these sizes
    /// costs less than fresh pages.
    pub fn apply_into(&self, positions: &[[f64; 3]], points: &mut [[f64; 3]]) {
        assert_eq!(positions.len(), self.vertex_count, "one position per mesh vertex");
        assert_eq!(points.len(), self.control_point_count(), "one output per control point");
        let mut slices: Vec<&mut [[f64; 3]]> = Vec::with_capacity(self.patch_count());
        let mut rest = points;
        for p in 0..self.patch_count() {
            let (head, tail) = rest.split_at_mut((self.control_offsets[p + 1] - self.control_offsets[p]) as usize);
            slices.push(head);
            rest = tail;
        }
        slices.into_par_iter().enumerate().with_min_len(256).for_each(|(p, net)| {
            net.fill([0.0; 3]);
            let stencil = self.stencil(p);
            for &(row, slot, w) in &self.mask(p).entries {
                let q = positions[stencil[slot as usize] as usize];
                let target = &mut net[row as usize];
                target[0] += w * q[0];
                target[1] += w * q[1];
                target[2] += w * q[2];
            }
        });
    }

    /// S as compressed sparse rows `(indptr, indices, data)`, rows = control points, columns =
    /// mesh vertices; repeated stencil vertices are summed, columns sorted within a row.
    pub fn to_csr(&self) -> (Vec<i64>, Vec<i32>, Vec<f64>) {
        let mut indptr = Vec::with_capacity(self.control_point_count() + 1);
        let mut indices = Vec::new();
        let mut data = Vec::new();
        indptr.push(0i64);
        let mut row: Vec<(u32, f64)> = Vec::new();
        for p in 0..self.patch_count() {
            let stencil = self.stencil(p);
            let mask = self.mask(p);
            let mut entries = mask.entries.iter().peekable();
            for r in 0..mask.control_point_count() as u16 {
                row.clear();
                while let Some(&(_, slot, w)) = entries.next_if(|e| e.0 == r) {
                    row.push((stencil[slot as usize], w));
                }
                row.sort_unstable_by_key(|e| e.0);
                for group in row.chunk_by(|a, b| a.0 == b.0) {
                    let w: f64 = group.iter().map(|e| e.1).sum();
                    if w != 0.0 {
                        indices.push(group[0].0 as i32);
                        data.push(w);
                    }
                }
                indptr.push(indices.len() as i64);
            }
        }
        (indptr, indices, data)
    }
}
