//! The smoothing operator S (Definition 3 of the paper) as a plain table: all Bézier control points are
//! `S · V` for the mesh vertices V. It is stored factored, as OpenSubdiv stores stencil tables:
//! per patch a list of mesh vertices (its stencil) and the id of a mask shared by every patch with
//! the same local configuration (valences, boundary position, scheme), so the dense
//! per-configuration masks are computed once. A B-spline patch (a face with four regular
//! corners, almost every face of a large mesh) stores not even its stencil: its 4×4 vertex grid
//! is read off the mesh when asked, so S costs a few bytes per patch plus the stencils of the
//! patches near extraordinary vertices and the boundary.
//!
//! This file is the table and its queries; `factory.rs` fills it from a mesh (the assemblies of
//! `stencils::acc3_assembly` and `g1_assembly` drive it), `application.rs` applies it to
//! positions (the one place of its vector kernels).

mod application;
mod factory;

use std::num::NonZeroU32;
use std::sync::OnceLock;

use rayon::prelude::*;

pub(crate) use application::for_each_net;
pub use factory::Candidates;

use super::shared_rings::SharedRings;
use crate::mesh::rings::regular_grid;
use crate::mesh::{FaceId, Mesh, MeshResult};
use crate::schemes::frames::corner_to_patch;

/// The most control points of a mask applied dense (a biquintic net).
const MAX_DENSE_ROWS: usize = 36;

/// The masks of one patch over its stencil, by control point `r = i (d + 1) + j` (i along u).
#[derive(Clone, Debug, PartialEq)]
pub struct PatchMask {
    /// The patch's degree (3 or 5).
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

    /// Control points of the patch: (degree + 1)².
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
    /// Per patch: `None` for a B-spline patch, else where it is in `stored`
    /// ([`stored_slot`], [`slot_index`]). `None` is zero, so the vector comes from the system
    /// as zeroed memory, untouched, and only the patches near extraordinary vertices and the
    /// boundary are written: a million B-spline patches cost no pass.
    patch_slots: Vec<Option<NonZeroU32>>,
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

/// The slot of the patch at `index` in `stored` (slots count from 1, so that no slot is zero).
fn stored_slot(index: usize) -> NonZeroU32 {
    NonZeroU32::MIN.saturating_add(index as u32)
}

/// The index in `stored` of the patch in `slot`.
fn slot_index(slot: NonZeroU32) -> usize {
    slot.get() as usize - 1
}

/// The id of the mask of B-spline patches in every operator: a regular face's ACC3 patch, over
/// its 4×4 vertex grid (`schemes::acc3::bspline_patch_net`).
pub const BSPLINE_MASK: u32 = 0;

/// The stencil of one patch: stored, or the 4×4 grid of a B-spline patch's face, found in the
/// mesh when asked (sixteen indices a patch that a million-face surface need not keep), or
/// spelled out from the shared ring of a high-valence vertex (as long as the patch's mask is
/// wide, so no more work than using it).
pub enum Stencil<'a> {
    /// Stored with the operator.
    Stored(&'a [u32]),
    /// A B-spline patch's 4×4 vertex grid.
    Grid([u32; 16]),
    /// Spelled out from a shared ring.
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

impl SmoothingOperator {
    /// Patches: one per face of the mesh.
    pub fn patch_count(&self) -> usize {
        self.patch_slots.len()
    }
    /// Vertices of the mesh (the columns of S).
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
    /// The degree of patch `patch`'s net.
    pub fn degree(&self, patch: usize) -> usize {
        self.mask(patch).degree
    }
    /// Every patch's degree.
    pub fn degrees(&self) -> &[u8] {
        self.degrees.get_or_init(|| (0..self.patch_count()).map(|p| self.degree(p) as u8).collect())
    }
    /// Patch `patch`'s stencil: the mesh vertices its mask weighs, in slot order.
    pub fn stencil(&self, patch: usize) -> Stencil<'_> {
        let Some(index) = self.stored_index(patch) else {
            if let Some(grids) = self.bspline_grids.get() {
                return Stencil::Grid(grids[patch]);
            }
            let grid = regular_grid(self.mesh.topology(), FaceId(patch as u32), |c, a, b| corner_to_patch(c, a, b, 3));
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
            debug_assert!(grids.iter().flatten().all(|&v| (v as usize) < self.mesh.vertex_count()));
            grids
        });
    }

    /// The grids [`SmoothingOperator::remember_bspline_grids`] keeps (per patch; meaningful for
    /// the B-spline patches), if it was called. Every entry, the others' included, is a vertex
    /// of [`SmoothingOperator::mesh`] (below its vertex count, which moving the vertices
    /// keeps): evaluation reads positions through them without a bounds check.
    pub fn remembered_bspline_grids(&self) -> Option<&[[u32; 16]]> {
        self.bspline_grids.get().map(Vec::as_slice)
    }

    /// Patch `patch`'s mask over its stencil.
    pub fn mask(&self, patch: usize) -> &PatchMask {
        let id = self.stored_index(patch).map_or(BSPLINE_MASK, |index| self.stored[index].mask);
        &self.masks[id as usize]
    }
    /// Whether patch p is a B-spline patch: its stencil is its 4×4 grid and its net
    /// `schemes::acc3::bspline_patch_net` of it.
    pub fn is_bspline_patch(&self, patch: usize) -> bool {
        self.patch_slots[patch].is_none()
    }
    fn stored_index(&self, patch: usize) -> Option<usize> {
        self.patch_slots[patch].map(slot_index)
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
