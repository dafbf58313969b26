//! Consistent orientation of faces: detection of orientable components and the repair that
//! flips faces so that every interior edge is used once in each direction.

use super::error::{MeshError, MeshResult};
use super::polygon_mesh::PolygonMesh;

/// Faces around each undirected edge, as (face, runs from the smaller to the larger vertex).
fn edge_uses(polygons: &PolygonMesh) -> Vec<(u32, u32, u32, bool)> {
    let mut uses = Vec::with_capacity(polygons.face_vertices.len());
    for (f, face) in polygons.faces().enumerate() {
        for (k, &a) in face.iter().enumerate() {
            let b = face[(k + 1) % face.len()];
            uses.push((a.min(b), a.max(b), f as u32, a < b));
        }
    }
    uses.sort_unstable();
    uses
}

/// Per face, whether it must be flipped; `Err((face_a, face_b, a, b))` names an edge where no
/// choice works (the component is not orientable) or where more than two faces meet.
fn flips(polygons: &PolygonMesh) -> Result<Vec<bool>, (usize, usize, usize, usize)> {
    let uses = edge_uses(polygons);
    let face_count = polygons.face_count();
    // Adjacency as (neighbour, same direction along the shared edge).
    let mut adjacency: Vec<Vec<(u32, bool, u32, u32)>> = vec![Vec::new(); face_count];
    for group in uses.chunk_by(|x, y| x.0 == y.0 && x.1 == y.1) {
        if group.len() > 2 {
            return Err((group[0].2 as usize, group[2].2 as usize, group[0].0 as usize, group[0].1 as usize));
        }
        if let [(a, b, f, df), (_, _, g, dg)] = *group {
            adjacency[f as usize].push((g, df == dg, a, b));
            adjacency[g as usize].push((f, df == dg, a, b));
        }
    }
    let mut flip: Vec<Option<bool>> = vec![None; face_count];
    let mut stack = Vec::new();
    for seed in 0..face_count {
        if flip[seed].is_some() {
            continue;
        }
        flip[seed] = Some(false);
        stack.push(seed as u32);
        while let Some(f) = stack.pop() {
            let flip_f = flip[f as usize].unwrap();
            for &(g, same_direction, a, b) in &adjacency[f as usize] {
                let wanted = flip_f ^ same_direction;
                match flip[g as usize] {
                    None => {
                        flip[g as usize] = Some(wanted);
                        stack.push(g);
                    }
                    Some(existing) if existing != wanted => {
                        return Err((f.min(g) as usize, f.max(g) as usize, a as usize, b as usize))
                    }
                    Some(_) => {}
                }
            }
        }
    }
    Ok(flip.into_iter().map(|f| f.unwrap_or(false)).collect())
}

/// Whether every connected component can be oriented consistently.
pub fn is_orientable(polygons: &PolygonMesh) -> bool {
    flips(polygons).is_ok()
}

/// Flips faces so that neighbours agree, keeping the first face of each component as it is.
/// A flipped face keeps its first vertex and reverses the rest. Returns the number flipped.
pub fn orient_consistently(polygons: &mut PolygonMesh) -> MeshResult<usize> {
    let flip = flips(polygons).map_err(|(face_a, face_b, a, b)| MeshError::InconsistentOrientation {
        face_a,
        face_b,
        a,
        b,
        orientable: false,
    })?;
    let mut flipped = 0;
    for (f, &must_flip) in flip.iter().enumerate() {
        if must_flip {
            let (start, end) = (polygons.face_offsets[f] as usize, polygons.face_offsets[f + 1] as usize);
            polygons.face_vertices[start + 1..end].reverse();
            flipped += 1;
        }
    }
    Ok(flipped)
}
