//! The smoothing operator S (Definition 3 of the paper): all Bézier control points are
//! `S · V` for the mesh vertices V. It is stored factored, as OpenSubdiv stores stencil tables:
//! per patch a list of mesh vertices (its stencil) and the id of a mask shared by every patch with
//! the same local configuration (valences, boundary position, scheme), so the dense
//! per-configuration masks are computed once. A B-spline patch (a face with four regular
//! corners, almost every face of a large mesh) stores not even its stencil: its 4×4 vertex grid
//! is read off the mesh when asked, so S costs a few bytes per patch plus the stencils of the
//! patches near extraordinary vertices and the boundary.

use std::collections::HashMap;
use std::hash::Hash;

use rayon::prelude::*;

use crate::mesh::rings::regular_grid;
use crate::mesh::{Mesh, MeshResult};
use crate::schemes::acc3::bspline_patch_rows;
use crate::schemes::frames::corner_to_patch;

/// The most control points of a mask applied dense (a biquintic net).
const MAX_DENSE_ROWS: usize = 36;

/// The masks of one patch over its stencil, by control point `r = i (d + 1) + j` (i along u).
#[derive(Clone, Debug, PartialEq)]
pub struct PatchMask {
    pub degree: usize,
    /// (control point, stencil slot, weight), sorted by control point; zero weights left out.
    pub entries: Vec<(u16, u16, f64)>,
    /// For a mostly dense mask (the G1 masks of an EV patch), the same weights dense, stencil
    /// slot after stencil slot (`columns[slot · rows + r]`, `rows` = control points): applying
    /// it is then one multiply-add per weight in loops the compiler vectorises, with no index
    /// to decode. Each control point still sums its terms in slot order, and a zero weight adds
    /// exactly nothing, so the result is the sum over `entries` to the last bit. Empty for a
    /// sparse mask (ACC3 over four rings), where the entries are cheaper.
    columns: Vec<f64>,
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
        let width = rows.iter().map(Vec::len).max().unwrap_or(0);
        let mut columns = Vec::new();
        if rows.len() <= MAX_DENSE_ROWS && 2 * entries.len() >= width * rows.len() {
            columns = vec![0.0; width * rows.len()];
            for &(r, slot, w) in &entries {
                columns[slot as usize * rows.len() + r as usize] = w;
            }
        }
        Self { degree, entries, columns }
    }

    pub fn control_point_count(&self) -> usize {
        (self.degree + 1) * (self.degree + 1)
    }
}

/// S in factored form; see the module documentation.
#[derive(Clone, Debug)]
pub struct SmoothingOperator {
    /// The mesh S applies to: its vertices are the columns, and its faces give the grids of
    /// the B-spline patches, which are found when asked instead of stored.
    mesh: Mesh,
    /// Per patch: the first control point (P + 1 entries).
    pub(crate) control_offsets: Vec<u32>,
    /// The stencils, in blocks of `PATCHES_PER_TASK` patches as the parallel assembly gathered
    /// them (joining them would copy a quarter of a gigabyte on a 4M-face mesh for nothing).
    stencil_blocks: Vec<Vec<u32>>,
    /// Per patch: where its stencil ends in its block.
    stencil_ends: Vec<u32>,
    /// Per patch: the id of its mask in `masks`.
    pub(crate) patch_masks: Vec<u32>,
    pub(crate) masks: Vec<PatchMask>,
}

/// The id of the mask of B-spline patches in every operator: a regular face's ACC3 patch, over
/// its 4×4 vertex grid (`schemes::acc3::bspline_patch_net`).
pub const BSPLINE_MASK: u32 = 0;

/// The stencil of one patch: stored, or the 4×4 grid of a B-spline patch's face, found in the
/// mesh when asked (sixteen indices a patch that a million-face surface need not keep).
pub enum Stencil<'a> {
    Stored(&'a [u32]),
    Grid([u32; 16]),
}

impl std::ops::Deref for Stencil<'_> {
    type Target = [u32];
    fn deref(&self) -> &[u32] {
        match self {
            Stencil::Stored(vertices) => vertices,
            Stencil::Grid(grid) => grid,
        }
    }
}

/// Patches per task of the parallel assembly and application: large enough that a task's
/// overhead is noise, small enough that two cores share a 10k-patch mesh evenly.
const PATCHES_PER_TASK: usize = 2048;

/// What one task of [`SmoothingOperator::assemble`] gathered.
struct GatheredPatches<K> {
    stencil_ends: Vec<u32>,
    stencil_vertices: Vec<u32>,
    keyed: Vec<(u32, K)>,
}

impl SmoothingOperator {
    /// Assembles S over the faces of an all-quad `mesh` (patch p on face p) in parallel.
    /// `gather(p, stencil)` appends patch p's stencil and returns the key of its mask, or
    /// returns `None`, appending nothing, for a B-spline patch (a face with four regular
    /// corners, whose stencil is its grid); `mask_of` makes the mask of each distinct key
    /// once. Keys are numbered in patch order and the first error in patch order is returned,
    /// so the operator and the error are the same with any number of threads.
    pub fn assemble<K, G, M>(mesh: &Mesh, gather: G, mut mask_of: M) -> MeshResult<Self>
    where
        K: Hash + Eq + Send + Sync,
        G: Fn(u32, &mut Vec<u32>) -> MeshResult<Option<K>> + Sync,
        M: FnMut(&K) -> MeshResult<PatchMask>,
    {
        let patch_count = mesh.face_count();
        let tasks: Vec<MeshResult<GatheredPatches<K>>> = (0..patch_count.div_ceil(PATCHES_PER_TASK))
            .into_par_iter()
            .map(|task| {
                let patches = task * PATCHES_PER_TASK..patch_count.min((task + 1) * PATCHES_PER_TASK);
                let mut gathered = GatheredPatches {
                    stencil_ends: Vec::with_capacity(patches.len()),
                    stencil_vertices: Vec::with_capacity(16 * patches.len()),
                    keyed: Vec::new(),
                };
                for p in patches {
                    if let Some(key) = gather(p as u32, &mut gathered.stencil_vertices)? {
                        gathered.keyed.push((p as u32, key));
                    }
                    gathered.stencil_ends.push(gathered.stencil_vertices.len() as u32);
                }
                Ok(gathered)
            })
            .collect();
        let tasks = tasks.into_iter().collect::<MeshResult<Vec<_>>>()?;

        let mut masks = vec![PatchMask::from_dense(3, &bspline_patch_rows())];
        let mut patch_masks = vec![BSPLINE_MASK; patch_count];
        let mut ids: HashMap<&K, u32> = HashMap::new();
        for (p, key) in tasks.iter().flat_map(|t| &t.keyed) {
            let id = match ids.get(key) {
                Some(&id) => id,
                None => {
                    masks.push(mask_of(key)?);
                    let id = (masks.len() - 1) as u32;
                    ids.insert(key, id);
                    id
                }
            };
            patch_masks[*p as usize] = id;
        }
        drop(ids);

        let mut stencil_ends = Vec::with_capacity(patch_count);
        let mut stencil_blocks = Vec::with_capacity(tasks.len());
        for task in tasks {
            stencil_ends.extend_from_slice(&task.stencil_ends);
            stencil_blocks.push(task.stencil_vertices);
        }

        let mut control_offsets = Vec::with_capacity(patch_count + 1);
        control_offsets.push(0u32);
        for &id in &patch_masks {
            let last = *control_offsets.last().unwrap();
            control_offsets.push(last + masks[id as usize].control_point_count() as u32);
        }
        Ok(Self { mesh: mesh.clone(), control_offsets, stencil_blocks, stencil_ends, patch_masks, masks })
    }

    pub fn patch_count(&self) -> usize {
        self.patch_masks.len()
    }
    pub fn vertex_count(&self) -> usize {
        self.mesh.vertex_count()
    }
    /// The mesh S applies to (with the positions it was last given).
    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }
    /// Moves the mesh's vertices (same count, all finite): S stays, `S · V` changes.
    pub fn move_vertices(&mut self, positions: Vec<[f64; 3]>) -> MeshResult<()> {
        self.mesh.set_positions(positions)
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
    pub fn stencil(&self, patch: usize) -> Stencil<'_> {
        if self.is_bspline_patch(patch) {
            let grid = regular_grid(self.mesh.topology(), patch as u32, |c, a, b| corner_to_patch(c, a, b, 3));
            return Stencil::Grid(grid.expect("a B-spline patch's face has four regular corners"));
        }
        let start = if patch % PATCHES_PER_TASK == 0 { 0 } else { self.stencil_ends[patch - 1] as usize };
        Stencil::Stored(&self.stencil_blocks[patch / PATCHES_PER_TASK][start..self.stencil_ends[patch] as usize])
    }
    pub fn mask(&self, patch: usize) -> &PatchMask {
        &self.masks[self.patch_masks[patch] as usize]
    }
    /// Whether patch p is a B-spline patch: its stencil is its 4×4 grid and its net
    /// `schemes::acc3::bspline_patch_net` of it.
    pub fn is_bspline_patch(&self, patch: usize) -> bool {
        self.patch_masks[patch] == BSPLINE_MASK
    }

    /// The net of one patch, `S_p · positions`, written over `net`.
    pub fn patch_net_into(&self, patch: usize, positions: &[[f64; 3]], net: &mut [[f64; 3]]) {
        let stencil = self.stencil(patch);
        let mask = self.mask(patch);
        let rows = mask.control_point_count();
        if mask.columns.is_empty() {
            net.fill([0.0; 3]);
            for &(row, slot, w) in &mask.entries {
                let q = positions[stencil[slot as usize] as usize];
                let target = &mut net[row as usize];
                target[0] += w * q[0];
                target[1] += w * q[1];
                target[2] += w * q[2];
            }
            return;
        }
        let mut sums = [[0.0; MAX_DENSE_ROWS]; 3];
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2, checked just above.
            unsafe { accumulate_columns_avx2(&mask.columns, rows, &stencil, positions, &mut sums) };
        } else {
            accumulate_columns(&mask.columns, rows, &stencil, positions, &mut sums);
        }
        #[cfg(not(target_arch = "x86_64"))]
        accumulate_columns(&mask.columns, rows, &stencil, positions, &mut sums);
        for (r, point) in net.iter_mut().enumerate().take(rows) {
            *point = [sums[0][r], sums[1][r], sums[2][r]];
        }
    }

    /// Control points `S · positions`, patch after patch (in parallel over patches).
    pub fn apply(&self, positions: &[[f64; 3]]) -> Vec<[f64; 3]> {
        assert_eq!(positions.len(), self.vertex_count(), "one position per mesh vertex");
        let mut points = vec![[0.0; 3]; self.control_point_count()];
        for_each_net(&self.control_offsets, &mut points, |p, net| self.patch_net_into(p, positions, net));
        points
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

/// Calls `fill(p, net)` on every patch's part of `points` (`offsets` as
/// `SmoothingOperator::control_offsets`), in parallel over blocks of patches.
pub(crate) fn for_each_net(offsets: &[u32], points: &mut [[f64; 3]], fill: impl Fn(usize, &mut [[f64; 3]]) + Sync) {
    let patch_count = offsets.len() - 1;
    let starts: Vec<usize> = (0..patch_count).step_by(PATCHES_PER_TASK).map(|p| offsets[p] as usize).collect();
    split_at_starts(points, &starts).into_par_iter().enumerate().for_each(|(task, nets)| {
        let first = task * PATCHES_PER_TASK;
        let base = offsets[first] as usize;
        for p in first..patch_count.min(first + PATCHES_PER_TASK) {
            fill(p, &mut nets[offsets[p] as usize - base..offsets[p + 1] as usize - base]);
        }
    });
}

/// Rows of a dense mask summed together: the three coordinates of 12 rows are nine AVX2
/// registers, which stay in registers across all the columns (all 36 rows at once would need
/// 27 and spill to memory at every column).
const ROW_BLOCK: usize = 12;

/// `sums[c][r] = Σ_slot columns[slot · rows + r] · positions[stencil[slot]][c]`, summed slot
/// after slot (the order, hence the bits, of the sparse entries), a block of rows at a time.
#[inline(always)]
fn accumulate_columns(columns: &[f64], rows: usize, stencil: &[u32], positions: &[[f64; 3]], sums: &mut [[f64; MAX_DENSE_ROWS]; 3]) {
    let mut first = 0;
    while rows - first >= ROW_BLOCK {
        accumulate_row_block::<ROW_BLOCK>(columns, rows, first, stencil, positions, sums);
        first += ROW_BLOCK;
    }
    while rows - first >= 4 {
        accumulate_row_block::<4>(columns, rows, first, stencil, positions, sums);
        first += 4;
    }
    while first < rows {
        accumulate_row_block::<1>(columns, rows, first, stencil, positions, sums);
        first += 1;
    }
}

/// Rows `first..first + W` of [`accumulate_columns`].
#[inline(always)]
fn accumulate_row_block<const W: usize>(
    columns: &[f64],
    rows: usize,
    first: usize,
    stencil: &[u32],
    positions: &[[f64; 3]],
    sums: &mut [[f64; MAX_DENSE_ROWS]; 3],
) {
    let mut block = [[0.0; W]; 3];
    for (column, &vertex) in columns.chunks_exact(rows).zip(stencil) {
        let q = positions[vertex as usize];
        let weights: &[f64; W] = column[first..first + W].try_into().unwrap();
        for r in 0..W {
            block[0][r] += weights[r] * q[0];
            block[1][r] += weights[r] * q[1];
            block[2][r] += weights[r] * q[2];
        }
    }
    for (sum, part) in sums.iter_mut().zip(&block) {
        sum[first..first + W].copy_from_slice(part);
    }
}

/// [`accumulate_columns`] compiled for AVX2 (four lanes instead of two), chosen at run time so
/// that the binary still runs on any x86-64. Multiplies and adds stay separate (no FMA), so the
/// sums are the same bits on either path.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn accumulate_columns_avx2(
    columns: &[f64],
    rows: usize,
    stencil: &[u32],
    positions: &[[f64; 3]],
    sums: &mut [[f64; MAX_DENSE_ROWS]; 3],
) {
    accumulate_columns(columns, rows, stencil, positions, sums)
}

/// `values` cut at the given starts (the first must be 0) into consecutive mutable parts.
fn split_at_starts<'a, T>(mut values: &'a mut [T], starts: &[usize]) -> Vec<&'a mut [T]> {
    let mut parts = Vec::with_capacity(starts.len());
    for (k, &start) in starts.iter().enumerate() {
        let end = starts.get(k + 1).copied().unwrap_or(start + values.len());
        let (head, tail) = values.split_at_mut(end - start);
        parts.push(head);
        values = tail;
    }
    parts
}
