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
use std::sync::OnceLock;

use rayon::prelude::*;

use crate::mesh::rings::regular_grid;
use crate::mesh::{Mesh, MeshResult};
use crate::schemes::acc3::bspline_patch_rows;
use crate::schemes::frames::corner_to_patch;
use super::shared_rings::{SharedRings, StencilBuilder};

/// The most control points of a mask applied dense (a biquintic net).
const MAX_DENSE_ROWS: usize = 36;

/// The masks of one patch over its stencil, by control point `r = i (d + 1) + j` (i along u).
#[derive(Clone, Debug, PartialEq)]
pub struct PatchMask {
    pub degree: usize,
    /// (control point, stencil slot, weight), sorted by control point; zero weights left out.
    /// Slots are 32-bit: a stencil has 2N + 8 slots or more around a vertex of valence N.
    pub entries: Vec<(u16, u32, f64)>,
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
                    entries.push((r as u16, slot as u32, w));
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
    /// Per patch: 0 for a B-spline patch, else one more than its index in `stored`. Zeroed
    /// memory comes from the system untouched, and only the patches near extraordinary
    /// vertices and the boundary are written, so a million B-spline patches cost no pass.
    patch_slots: Vec<u32>,
    /// The patches that are not B-spline patches, in patch order.
    stored: Vec<StoredPatch>,
    /// Their stencils, in blocks as the parallel assembly gathered them (joining them would
    /// copy a quarter of a gigabyte on a 4M-face mesh of quintic patches for nothing).
    stencil_blocks: Vec<Vec<u32>>,
    /// The rings of high-valence vertices that stencils refer to instead of copying them.
    shared_rings: SharedRings,
    pub(crate) masks: Vec<PatchMask>,
    /// Per patch: the first control point (P + 1 entries), made when first asked for.
    control_offsets: OnceLock<Vec<u32>>,
    /// Per patch: its degree, made when first asked for.
    degrees: OnceLock<Vec<u8>>,
    /// Per patch: the 4×4 vertex grid of a B-spline patch (unused entries for the others),
    /// made when first asked for ([`SmoothingOperator::remember_bspline_grids`]): scattered
    /// evaluation then reads 64 bytes instead of walking twelve twins a point.
    bspline_grids: OnceLock<Vec<[u32; 16]>>,
}

/// A patch of S with a stencil of its own.
#[derive(Clone, Copy, Debug)]
struct StoredPatch {
    /// The id of its mask in `masks`.
    mask: u32,
    /// Its stencil: the block, and where it ends there (it starts where the stored patch
    /// before it ends, or at 0 if that one is in another block).
    block: u32,
    stencil_end: u32,
    /// Whether the stencil refers to shared rings (its words are then records that
    /// `SharedRings::spell_out` reads).
    refers_to_rings: bool,
}

/// The id of the mask of B-spline patches in every operator: a regular face's ACC3 patch, over
/// its 4×4 vertex grid (`schemes::acc3::bspline_patch_net`).
pub const BSPLINE_MASK: u32 = 0;

/// The stencil of one patch: stored, or the 4×4 grid of a B-spline patch's face, found in the
/// mesh when asked (sixteen indices a patch that a million-face surface need not keep), or
/// spelled out from the shared ring of a high-valence vertex (as long as the patch's mask is
/// wide, so no more work than using it).
pub enum Stencil<'a> {
    Stored(&'a [u32]),
    Grid([u32; 16]),
    SpelledOut(Vec<u32>),
}

impl std::ops::Deref for Stencil<'_> {
    type Target = [u32];
    fn deref(&self) -> &[u32] {
        match self {
            Stencil::Stored(vertices) => vertices,
            Stencil::Grid(grid) => grid,
            Stencil::SpelledOut(vertices) => vertices,
        }
    }
}

/// Patches per task of the parallel assembly and application: large enough that a task's
/// overhead is noise, small enough that two cores share a 10k-patch mesh evenly.
const PATCHES_PER_TASK: usize = 2048;

/// Below this many patches to gather (about a millisecond), the assembly runs on the calling
/// thread.
const SEQUENTIAL_BELOW_PATCHES: usize = 4 * PATCHES_PER_TASK;

/// What one task of [`SmoothingOperator::assemble`] gathered: the patches with a stencil of
/// their own, where each stencil ends, whether it refers to shared rings, and its mask key.
struct GatheredPatches<K> {
    stencil_words: Vec<u32>,
    keyed: Vec<(u32, u32, bool, K)>,
}

/// Which patches [`SmoothingOperator::assemble`] asks about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Candidates {
    /// The faces with a corner that is not a regular interior vertex: every other face is a
    /// B-spline patch.
    NearIrregularVertices,
    /// Every face (when every patch has a mask of its own, as when all are quintic).
    All,
}

impl SmoothingOperator {
    /// Assembles S over the faces of an all-quad `mesh` (patch p on face p) in parallel.
    /// `gather(p, stencil)` is called on the `candidates`, in patch order: it writes patch p's
    /// stencil (the rings of high-valence vertices shared, see `shared_rings`) and returns the
    /// key of its mask; every other face is a B-spline patch (four
    /// regular corners: its stencil is its grid, its mask `BSPLINE_MASK`). `mask_of` makes the
    /// mask of each distinct key once.
    /// Keys are numbered in patch order and the first error in patch order is returned, so the
    /// operator and the error are the same with any number of threads.
    pub fn assemble<K, G, M>(mesh: &Mesh, candidates: Candidates, gather: G, mut mask_of: M) -> MeshResult<Self>
    where
        K: Hash + Eq + Send + Sync,
        G: Fn(u32, &mut StencilBuilder) -> MeshResult<K> + Sync,
        M: FnMut(&K) -> MeshResult<PatchMask>,
    {
        let patch_count = mesh.face_count();
        let asked: Vec<u32> = match candidates {
            Candidates::All => (0..patch_count as u32).collect(),
            Candidates::NearIrregularVertices => faces_near_irregular_vertices(mesh),
        };
        let shared_rings = SharedRings::of(mesh);
        let gather_task = |patches: &[u32]| {
            let mut gathered = GatheredPatches { stencil_words: Vec::new(), keyed: Vec::new() };
            let mut builder = StencilBuilder::new(&shared_rings);
            for &p in patches {
                let key = gather(p, &mut builder)?;
                let refers_to_rings = builder.finish(&mut gathered.stencil_words);
                gathered.keyed.push((p, gathered.stencil_words.len() as u32, refers_to_rings, key));
            }
            Ok(gathered)
        };
        // A few tasks (a large mesh with few EVs asks about a few hundred faces) run on the
        // calling thread, as does everything with one rayon thread: handing them over would
        // cost more than they do.
        let tasks: Vec<MeshResult<GatheredPatches<K>>> = if asked.len() < SEQUENTIAL_BELOW_PATCHES || rayon::current_num_threads() == 1 {
            asked.chunks(PATCHES_PER_TASK).map(gather_task).collect()
        } else {
            asked.par_chunks(PATCHES_PER_TASK).map(gather_task).collect()
        };
        let tasks = tasks.into_iter().collect::<MeshResult<Vec<_>>>()?;

        let mut masks = vec![PatchMask::from_dense(3, &bspline_patch_rows())];
        let mut patch_slots = vec![0u32; patch_count];
        let mut stored = Vec::with_capacity(tasks.iter().map(|t| t.keyed.len()).sum());
        let mut ids: HashMap<&K, u32> = HashMap::new();
        for (block, task) in tasks.iter().enumerate() {
            for (p, stencil_end, refers_to_rings, key) in &task.keyed {
                let mask = match ids.get(key) {
                    Some(&id) => id,
                    None => {
                        masks.push(mask_of(key)?);
                        let id = (masks.len() - 1) as u32;
                        ids.insert(key, id);
                        id
                    }
                };
                stored.push(StoredPatch { mask, block: block as u32, stencil_end: *stencil_end, refers_to_rings: *refers_to_rings });
                patch_slots[*p as usize] = stored.len() as u32;
            }
        }
        drop(ids);
        let stencil_blocks = tasks.into_iter().map(|t| t.stencil_words).collect();
        Ok(Self {
            mesh: mesh.clone(),
            patch_slots,
            stored,
            stencil_blocks,
            shared_rings,
            masks,
            control_offsets: OnceLock::new(),
            degrees: OnceLock::new(),
            bspline_grids: OnceLock::new(),
        })
    }

    pub fn patch_count(&self) -> usize {
        self.patch_slots.len()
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
    /// Total number of control points (rows of S): sixteen a B-spline patch and those of the
    /// stored patches' masks, without making the per-patch offsets.
    pub fn control_point_count(&self) -> usize {
        let bspline = self.masks[BSPLINE_MASK as usize].control_point_count();
        let stored: usize = self.stored.iter().map(|s| self.masks[s.mask as usize].control_point_count()).sum();
        bspline * (self.patch_count() - self.stored.len()) + stored
    }
    /// Per patch, its first control point (P + 1 entries): where its net starts in `S · V`.
    pub fn control_offsets(&self) -> &[u32] {
        self.control_offsets.get_or_init(|| {
            let mut offsets = Vec::with_capacity(self.patch_count() + 1);
            offsets.push(0u32);
            for p in 0..self.patch_count() {
                offsets.push(offsets[p] + self.mask(p).control_point_count() as u32);
            }
            offsets
        })
    }
    pub fn degree(&self, patch: usize) -> usize {
        self.mask(patch).degree
    }
    pub fn degrees(&self) -> &[u8] {
        self.degrees.get_or_init(|| (0..self.patch_count()).map(|p| self.degree(p) as u8).collect())
    }
    pub fn stencil(&self, patch: usize) -> Stencil<'_> {
        let Some(index) = self.stored_index(patch) else {
            if let Some(grids) = self.bspline_grids.get() {
                return Stencil::Grid(grids[patch]);
            }
            let grid = regular_grid(self.mesh.topology(), patch as u32, |c, a, b| corner_to_patch(c, a, b, 3));
            return Stencil::Grid(grid.expect("a B-spline patch's face has four regular corners"));
        };
        let patch = self.stored[index];
        let start = match index.checked_sub(1).map(|i| self.stored[i]) {
            Some(before) if before.block == patch.block => before.stencil_end as usize,
            _ => 0,
        };
        let words = &self.stencil_blocks[patch.block as usize][start..patch.stencil_end as usize];
        if patch.refers_to_rings {
            return Stencil::SpelledOut(self.shared_rings.spell_out(words));
        }
        Stencil::Stored(words)
    }
    /// How many indices the stored stencils take (shared rings included): linear in the mesh,
    /// even around a vertex of many faces (`stencils::shared_rings`).
    pub fn stored_stencil_words(&self) -> usize {
        self.stencil_blocks.iter().map(Vec::len).sum::<usize>() + self.shared_rings.word_count()
    }
    /// Finds and keeps the grid of every B-spline patch (64 bytes a patch, in parallel), so
    /// that [`SmoothingOperator::stencil`] reads them from then on; the stencils are the same.
    pub fn remember_bspline_grids(&self) {
        self.bspline_grids.get_or_init(|| {
            let mut grids = vec![[0u32; 16]; self.patch_count()];
            grids.par_chunks_mut(PATCHES_PER_TASK).enumerate().for_each(|(task, chunk)| {
                for (k, grid) in chunk.iter_mut().enumerate() {
                    let patch = task * PATCHES_PER_TASK + k;
                    if let Stencil::Grid(found) = self.stencil(patch) {
                        *grid = found;
                    }
                }
            });
            grids
        });
    }

    /// The grids [`SmoothingOperator::remember_bspline_grids`] keeps (per patch; meaningful for
    /// the B-spline patches), if it was called.
    pub fn remembered_bspline_grids(&self) -> Option<&[[u32; 16]]> {
        self.bspline_grids.get().map(Vec::as_slice)
    }

    pub fn mask(&self, patch: usize) -> &PatchMask {
        let id = self.stored_index(patch).map_or(BSPLINE_MASK, |index| self.stored[index].mask);
        &self.masks[id as usize]
    }
    /// Whether patch p is a B-spline patch: its stencil is its 4×4 grid and its net
    /// `schemes::acc3::bspline_patch_net` of it.
    pub fn is_bspline_patch(&self, patch: usize) -> bool {
        self.patch_slots[patch] == 0
    }
    /// Where patch p is among the patches that are not B-spline patches (in patch order), if it
    /// is one of them.
    pub fn stored_patch_index(&self, patch: usize) -> Option<usize> {
        self.stored_index(patch)
    }
    fn stored_index(&self, patch: usize) -> Option<usize> {
        (self.patch_slots[patch] as usize).checked_sub(1)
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
        if crate::cpu::use_avx2() {
            // SAFETY: the CPU has AVX2, checked by use_avx2.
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

/// The faces with a corner that is not a regular interior vertex, in increasing order: those
/// around each such vertex, marked, so that the cost follows those vertices, not the faces.
fn faces_near_irregular_vertices(mesh: &Mesh) -> Vec<u32> {
    let topology = mesh.topology();
    let mut near = vec![false; mesh.face_count()];
    for (v, _) in mesh.regular_flags().iter().enumerate().filter(|(_, &regular)| !regular) {
        for h in topology.outgoing(v as u32) {
            near[topology.face(h) as usize] = true;
        }
    }
    near.iter().enumerate().filter(|(_, &n)| n).map(|(f, _)| f as u32).collect()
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
