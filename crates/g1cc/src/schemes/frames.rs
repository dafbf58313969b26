//! Where a point of a corner's own frame sits in the net of a quad's patch.
//!
//! A patch's net `b_ij` has `b_00` at the face's first vertex, i along the face's first edge
//! (u) and j along its last edge (v). A corner's frame has its origin at that corner, its first
//! axis along the edge to the face's next vertex and its second axis along the edge to the
//! previous one, so corner 0's frame is the patch's own, and the masks of the paper (b_ij of
//! patch 1, i from the EV towards `e_1`) are given in the EV corner's frame.

/// Net index `(i, j)` of the point `(a, b)` of corner `corner`'s frame, in a net of `degree`.
pub fn corner_to_patch(corner: usize, a: usize, b: usize, degree: usize) -> (usize, usize) {
    let d = degree;
    match corner {
        0 => (a, b),
        1 => (d - b, a),
        2 => (d - a, d - b),
        3 => (b, d - a),
        _ => panic!("a quad has corners 0..3, not {corner}"),
    }
}
