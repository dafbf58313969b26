//! Applying S: a patch's net `S_p · V`, all nets at once in parallel, and the column kernels
//! (portable, and AVX2 chosen at run time: the same bits).

use rayon::prelude::*;

use super::{SmoothingOperator, MAX_DENSE_ROWS, PATCHES_PER_TASK};

impl SmoothingOperator {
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
        if crate::cpu::use_avx2_fma() {
            // SAFETY: the CPU has AVX2, checked by use_avx2_fma.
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
        for_each_net(self.control_offsets(), &mut points, |p, net| self.patch_net_into(p, positions, net));
        points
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
