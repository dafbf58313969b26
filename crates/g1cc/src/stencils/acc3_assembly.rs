//! Assembly of the ACC3 smoothing operator of an all-quad mesh: each face gets a bicubic patch
//! whose four corner blocks come from the ACC3 masks of its corners (schemes::acc3), with each
//! corner's own valence and boundary rules. Stencil of a patch: the four corners' ring vectors,
//! corner 0 first, except on a face whose corners are all regular: that is a B-spline patch,
//! which stores no stencil (the operator reads its 4×4 grid off the mesh) and shares the one
//! B-spline mask.

use super::operator::{Candidates, PatchMask, SmoothingOperator};
use super::shared_rings::StencilBuilder;
use crate::mesh::rings::RingPosition;
use crate::mesh::{FaceId, Mesh, MeshError, MeshResult};
use crate::schemes::acc3::{boundary_corner, interior_corner, CornerBlock};
use crate::schemes::frames::corner_to_patch;

fn corner_block(position: RingPosition) -> CornerBlock {
    match position {
        RingPosition::Interior { faces } => interior_corner(faces),
        RingPosition::Boundary { faces, position, corner } => boundary_corner(faces, position, corner),
    }
}

/// The 16-point mask of a bicubic patch whose corners have these ring positions, over the
/// concatenation of their ring vectors.
pub fn acc3_patch_mask(corners: &[RingPosition; 4]) -> PatchMask {
    let ring_lengths: Vec<usize> = corners
        .iter()
        .map(|c| match *c {
            RingPosition::Interior { faces } => 2 * faces + 1,
            RingPosition::Boundary { faces, .. } => 2 * faces + 2,
        })
        .collect();
    let width: usize = ring_lengths.iter().sum();
    let mut rows = vec![vec![0.0; width]; 16];
    let mut offset = 0;
    for (c, &position) in corners.iter().enumerate() {
        let block = corner_block(position);
        for ((a, b), mask) in [((0, 0), &block.corner), ((1, 0), &block.edge_next), ((0, 1), &block.edge_previous), ((1, 1), &block.interior)] {
            let (i, j) = corner_to_patch(c, a, b, 3);
            rows[4 * i + j][offset..offset + mask.len()].copy_from_slice(mask);
        }
        offset += ring_lengths[c];
    }
    PatchMask::from_dense(3, &rows)
}

/// The ACC3 operator: patch k is face k. Faces must all be quads (the error names the others).
pub fn assemble_acc3(mesh: &Mesh) -> MeshResult<SmoothingOperator> {
    if !mesh.is_all_quads() {
        let non_quads: Vec<usize> = (0..mesh.face_count()).filter(|&f| mesh.polygons().face(f).len() != 4).collect();
        let shown: Vec<String> = non_quads.iter().take(10).map(usize::to_string).collect();
        let reason = format!("{} faces are not quads: {}{}", non_quads.len(), shown.join(", "), if non_quads.len() > 10 { ", …" } else { "" });
        return Err(MeshError::PreconditionNotMet { scheme: "ACC3", needs: "an all-quad mesh", reasons: vec![reason] });
    }
    SmoothingOperator::assemble(mesh, Candidates::NearIrregularVertices, |f, stencil| append_corner_rings(mesh, FaceId(f), stencil), |corners| {
        Ok(acc3_patch_mask(corners))
    })
}

/// Appends the ring vectors of face f's corners, corner 0 first, and returns their positions
/// (a sharp boundary vertex of the mesh is a corner).
pub(crate) fn append_corner_rings(mesh: &Mesh, f: FaceId, stencil: &mut StencilBuilder) -> MeshResult<[RingPosition; 4]> {
    let topology = mesh.topology();
    let mut corners = [RingPosition::Interior { faces: 0 }; 4];
    for (c, h) in topology.face_halfedges(f).enumerate() {
        corners[c] = match stencil.push_ring(mesh, h)? {
            RingPosition::Boundary { faces, position, .. } => {
                RingPosition::Boundary { faces, position, corner: mesh.sharpness().vertex(topology.origin(h)) > 0.0 }
            }
            interior => interior,
        };
    }
    Ok(corners)
}
