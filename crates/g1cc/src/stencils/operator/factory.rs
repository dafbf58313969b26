//! The factory of S: a mesh's patches gathered in parallel, each stencil written and its mask
//! keyed, and the masks made once per distinct key.

use std::collections::HashMap;
use std::hash::Hash;
use std::sync::OnceLock;

use rayon::prelude::*;

use super::{stored_slot, PatchMask, SmoothingOperator, StoredPatch, PATCHES_PER_TASK};
use crate::mesh::{Mesh, MeshResult, VertexId};
use crate::schemes::acc3::bspline_patch_rows;
use crate::stencils::shared_rings::{SharedRings, StencilBuilder};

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
        let mut patch_slots = vec![None; patch_count];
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
                patch_slots[*p as usize] = Some(stored_slot(stored.len()));
                stored.push(StoredPatch { mask, block: block as u32, stencil_end: *stencil_end, refers_to_rings: *refers_to_rings });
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
}

/// The faces with a corner that is not a regular interior vertex, in increasing order: those
/// around each such vertex, marked, so that the cost follows those vertices, not the faces.
fn faces_near_irregular_vertices(mesh: &Mesh) -> Vec<u32> {
    let topology = mesh.topology();
    let mut near = vec![false; mesh.face_count()];
    for (v, _) in mesh.regular_flags().iter().enumerate().filter(|(_, &regular)| !regular) {
        for h in topology.outgoing(VertexId(v as u32)) {
            near[topology.face(h).index()] = true;
        }
    }
    near.iter().enumerate().filter(|(_, &n)| n).map(|(f, _)| f as u32).collect()
}
