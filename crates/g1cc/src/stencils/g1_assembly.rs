//! Assembly of the G1 smoothing operator (the paper's surface): a biquintic patch from the G1
//! masks on every face with an extraordinary vertex — over that face's 2N+8 stencil for an
//! interior EV (masks cached per valence), over the union of its fan's stencils for a boundary
//! EV (computed per vertex, since they depend on the fan's boundary configuration) — and ACC3 on
//! every other face (bicubic, or elevated to degree 5 on request). The mesh must meet the
//! paper's precondition (`mesh::precondition`).

use std::collections::HashMap;

use super::acc3_assembly::{acc3_patch_mask, append_corner_rings};
use super::operator::{Candidates, PatchMask, SmoothingOperator};
use super::shared_rings::{SharedRings, StencilBuilder};
use crate::mesh::precondition;
use crate::mesh::rings::{append_ev_patch_extras, RingPosition};
use crate::mesh::{FaceId, HalfEdgeId, Mesh, MeshError, MeshResult, VertexId};
use crate::schemes::acc5::{elevate_masks, MaskNet};
use crate::schemes::frames::corner_to_patch;
use crate::schemes::g1::{g1_stencil_masks, Strategy};
use crate::schemes::g1_boundary::{g1_boundary_fan, sector_angle};

/// The 36-point mask of the EV patch whose EV is face corner `corner`: the patch-1 masks, given
/// in the EV's frame, placed in the face's frame.
fn ev_patch_mask(valence: usize, corner: usize, strategy: Strategy) -> PatchMask {
    let masks = g1_stencil_masks(valence, strategy);
    let mut rows = vec![Vec::new(); 36];
    for (a, row) in masks.iter().enumerate() {
        for (b, mask) in row.iter().enumerate() {
            let (i, j) = corner_to_patch(corner, a, b, 5);
            rows[6 * i + j] = mask.clone();
        }
    }
    PatchMask::from_dense(5, &rows)
}

/// A bicubic patch mask raised to degree 5.
fn elevated(mask: &PatchMask) -> PatchMask {
    let width = mask.entries.iter().map(|e| e.1 as usize + 1).max().unwrap_or(0);
    let mut cubic = vec![vec![vec![0.0; width]; 4]; 4];
    for &(r, slot, w) in &mask.entries {
        cubic[r as usize / 4][r as usize % 4][slot as usize] += w;
    }
    let quintic = elevate_masks(&cubic);
    PatchMask::from_dense(5, &quintic.into_iter().flatten().collect::<Vec<_>>())
}

/// The κ biquintic patches around boundary EV `v`: ACC5 of the fan's ACC3 patches, made G1
/// across the inner edges (schemes::g1_boundary). Each gets the union of the fan's stencils.
fn boundary_fan_patches(mesh: &Mesh, v: VertexId, strategy: Strategy, corner: bool) -> MeshResult<Vec<(FaceId, Vec<u32>, PatchMask)>> {
    let topology = mesh.topology();
    let fan: Vec<HalfEdgeId> = topology.outgoing(v).collect();
    let mut union: Vec<u32> = Vec::new();
    let mut per_face = Vec::new();
    let no_shared_rings = SharedRings::default();
    let mut builder = StencilBuilder::new(&no_shared_rings);
    for &h in &fan {
        let f = topology.face(h);
        let positions = append_corner_rings(mesh, f, &mut builder)?;
        let stencil = builder.take_vertices();
        union.extend_from_slice(&stencil);
        per_face.push((f, topology.position_in_face(h), stencil, acc3_patch_mask(&positions)));
    }
    union.sort_unstable();
    union.dedup();
    let slot = |vertex: u32| union.binary_search(&vertex).unwrap();
    let acc5: Vec<MaskNet> = per_face
        .iter()
        .map(|(_, corner, stencil, mask)| {
            let mut face_frame = vec![vec![0.0; union.len()]; 16];
            for &(r, s, w) in &mask.entries {
                face_frame[r as usize][slot(stencil[s as usize])] += w;
            }
            let ev_frame: MaskNet =
                (0..4).map(|a| (0..4).map(|b| { let (i, j) = corner_to_patch(*corner, a, b, 3); face_frame[4 * i + j].clone() }).collect()).collect();
            elevate_masks(&ev_frame)
        })
        .collect();
    let nets = g1_boundary_fan(&acc5, strategy, sector_angle(corner));
    Ok(per_face
        .iter()
        .zip(nets)
        .map(|((f, corner, _, _), net)| {
            let mut rows = vec![Vec::new(); 36];
            for (a, row) in net.into_iter().enumerate() {
                for (b, mask) in row.into_iter().enumerate() {
                    let (i, j) = corner_to_patch(*corner, a, b, 5);
                    rows[6 * i + j] = mask;
                }
            }
            (*f, union.clone(), PatchMask::from_dense(5, &rows))
        })
        .collect())
}

/// The G1 operator; `uniform_quintic` elevates the ACC3 patches so every patch has degree 5.
/// An interior vertex of valence 2 has no G1 construction: its faces get ACC3 patches (C0
/// there; [`valence_two_vertices`] lists them), or, with `refuse_valence_two`, it is an error
/// naming the vertex.
pub fn assemble_g1(mesh: &Mesh, strategy: Strategy, uniform_quintic: bool, refuse_valence_two: bool) -> MeshResult<SmoothingOperator> {
    let report = precondition::check(mesh);
    if !report.holds() {
        return Err(MeshError::PreconditionNotMet { scheme: "the G1 scheme", needs: "the paper's precondition", reasons: report.reasons() });
    }
    let topology = mesh.topology();
    let extraordinary = mesh.extraordinary_flags();
    let mut boundary_patches: HashMap<FaceId, (Vec<u32>, PatchMask)> = HashMap::new();
    // A sharp boundary EV (a corner of a crease) gets the same construction over a quarter turn
    // (its two boundary curves meet at an angle; `schemes::g1_boundary::sector_angle`).
    let is_corner = |v: VertexId| mesh.sharpness().vertex(v) > 0.0;
    for v in topology.vertices() {
        if extraordinary[v.index()] && topology.is_boundary_vertex(v) {
            for (f, stencil, mask) in boundary_fan_patches(mesh, v, strategy, is_corner(v))? {
                boundary_patches.insert(f, (stencil, mask));
            }
        }
    }
    for v in two_face_corner_fans(mesh).0 {
        for (f, stencil, mask) in boundary_fan_patches(mesh, v, strategy, true)? {
            boundary_patches.insert(f, (stencil, mask));
        }
    }
    let gather = |f: u32, stencil: &mut StencilBuilder| -> MeshResult<G1Patch> {
        let f = FaceId(f);
        if let Some((c, h)) = topology.face_halfedges(f).enumerate().find(|&(_, h)| extraordinary[topology.origin(h).index()]) {
            if let Some((fan_stencil, _)) = boundary_patches.get(&f) {
                stencil.extend(fan_stencil);
                return Ok(G1Patch::BoundaryFan(f));
            }
            let (ev, valence) = (topology.origin(h), topology.face_valence(topology.origin(h)));
            if valence < 3 && !refuse_valence_two {
                return Ok(G1Patch::Acc3(append_corner_rings(mesh, f, stencil)?));
            }
            if valence < 3 {
                // The paper's masks exist for valence 3 and more; a valence-2 vertex (two faces
                // sharing two edges, as in Blender's Suzanne) has none.
                return Err(MeshError::UnsupportedVertex {
                    vertex: ev.index(),
                    reason: format!(
                        "an interior vertex of valence {valence} has no G1 construction (the paper's masks need valence 3 or more); \
                         build without the strict option (ACC3 patches around it, C0 there), with scheme 'acc3', or dissolve the \
                         vertex in the modeller"
                    ),
                });
            }
            // The 2N+8 stencil: the EV's ring labelled from this face, then the 7 vertices
            // beyond its regular corners (`mesh::rings::append_ev_patch_stencil`).
            stencil.push_ring(mesh, h)?;
            append_ev_patch_extras(topology, h, stencil.own_vertices())?;
            return Ok(G1Patch::Extraordinary { valence, corner: c });
        }
        if let Some((fan_stencil, _)) = boundary_patches.get(&f) {
            stencil.extend(fan_stencil);
            return Ok(G1Patch::BoundaryFan(f));
        }
        Ok(G1Patch::Acc3(append_corner_rings(mesh, f, stencil)?))
    };
    // Quintic everywhere, even the B-spline patches get masks of their own (elevated).
    let candidates = if uniform_quintic { Candidates::All } else { Candidates::NearIrregularVertices };
    SmoothingOperator::assemble(mesh, candidates, gather, |key| {
        Ok(match *key {
            G1Patch::BoundaryFan(f) => boundary_patches[&f].1.clone(),
            G1Patch::Extraordinary { valence, corner } => ev_patch_mask(valence, corner, strategy),
            G1Patch::Acc3(positions) => {
                let cubic = acc3_patch_mask(&positions);
                if uniform_quintic { elevated(&cubic) } else { cubic }
            }
        })
    })
}

/// The corners of two faces (on a cut or the boundary) whose fans the G1 operator gives the
/// corner construction, and those whose fans keep ACC3 patches (C0 across their inner edge).
/// Such a corner is no EV, but its fan spans a quarter turn, not a half, so its inner edge needs
/// the construction too. Its faces must have no EV (whose fan or 2N+8 patches they are) and
/// belong to no other two-face corner's fan: where two share a face, the first in vertex order
/// gets it.
pub fn two_face_corner_fans(mesh: &Mesh) -> (Vec<VertexId>, Vec<VertexId>) {
    let topology = mesh.topology();
    let extraordinary = mesh.extraordinary_flags();
    let (mut given, mut left) = (Vec::new(), Vec::new());
    if mesh.sharpness().vertex.is_empty() {
        return (given, left); // no corner at all: no pass over the vertices of a large mesh
    }
    let mut taken = std::collections::HashSet::new();
    for v in topology.vertices() {
        let corner = mesh.sharpness().vertex(v) > 0.0 && topology.is_boundary_vertex(v);
        if !(corner && !extraordinary[v.index()] && topology.face_valence(v) == 2) {
            continue;
        }
        let faces: Vec<FaceId> = topology.outgoing(v).map(|h| topology.face(h)).collect();
        let free = faces.iter().all(|&f| !taken.contains(&f) && topology.face_halfedges(f).all(|g| !extraordinary[topology.origin(g).index()]));
        if free {
            taken.extend(faces);
            given.push(v);
        } else {
            left.push(v);
        }
    }
    (given, left)
}

/// The interior vertices of valence 2, whose faces the G1 operator gives ACC3 patches.
pub fn valence_two_vertices(mesh: &Mesh) -> Vec<VertexId> {
    let topology = mesh.topology();
    topology
        .vertices()
        .filter(|&v| topology.is_used(v) && !topology.is_boundary_vertex(v) && topology.face_valence(v) == 2)
        .collect()
}

/// The mask key of one patch of the G1 surface.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum G1Patch {
    /// An ACC3 patch (elevated when every patch is quintic), by its corners' ring positions.
    Acc3([RingPosition; 4]),
    /// A face at an interior EV: masks per valence and the EV's corner of the face.
    Extraordinary { valence: usize, corner: usize },
    /// A face of a boundary EV's fan: masks of its own.
    BoundaryFan(FaceId),
}
