//! Pinch vertices: a vertex where two or more fans of faces meet and share no edge (two cones
//! tip to tip, sheets of a scan touching at a point). The topology refuses them
//! (`MeshError::NonManifoldVertex`); [`split_pinch_vertices`] gives such a vertex one copy per
//! fan, so that each sheet is a manifold of its own with its own smooth surface. OpenSubdiv
//! keeps the vertex and makes it infinitely sharp instead (docs/conventions.md).

use super::features::{Corner, Crease};
use super::PolygonMesh;

/// The root of `i` in a union-find forest, halving the path on the way.
fn root(parent: &mut [u32], mut i: u32) -> u32 {
    while parent[i as usize] != i {
        parent[i as usize] = parent[parent[i as usize] as usize];
        i = parent[i as usize];
    }
    i
}

/// Splits every vertex whose faces form more than one fan (corners linked through the edges
/// they share at the vertex) into one vertex per fan. The fan holding the vertex's first corner
/// keeps the vertex; each other fan gets a new vertex at the same position, appended after the
/// existing ones. A crease on an edge at a split vertex moves to the copy in the edge's fan; a
/// sharp vertex makes every copy sharp. Returns the vertex each added vertex copies, in order
/// (also appended to `polygons.pinch_copies`). O(corners log valence) time, linear memory.
pub fn split_pinch_vertices(polygons: &mut PolygonMesh) -> Vec<u32> {
    let vertex_count = polygons.vertex_count();
    let corner_count = polygons.face_vertices.len();
    // Corners by vertex (counting sort), and each corner's two neighbours in its face.
    let mut starts = vec![0u32; vertex_count + 1];
    for &v in &polygons.face_vertices {
        starts[v as usize + 1] += 1;
    }
    for v in 0..vertex_count {
        starts[v + 1] += starts[v];
    }
    let mut corners = vec![0u32; corner_count];
    let mut fill = starts.clone();
    for (h, &v) in polygons.face_vertices.iter().enumerate() {
        corners[fill[v as usize] as usize] = h as u32;
        fill[v as usize] += 1;
    }
    let mut neighbours = vec![[0u32; 2]; corner_count];
    for f in 0..polygons.face_count() {
        let (begin, end) = (polygons.face_offsets[f] as usize, polygons.face_offsets[f + 1] as usize);
        let size = end - begin;
        for k in 0..size {
            let previous = polygons.face_vertices[begin + (k + size - 1) % size];
            let next = polygons.face_vertices[begin + (k + 1) % size];
            neighbours[begin + k] = [previous, next];
        }
    }

    let mut copies = Vec::new();
    // Per split vertex: its copies (the vertex itself first) and the neighbours of each fan,
    // for moving creases.
    let mut fans_of: std::collections::HashMap<u32, Vec<(u32, Vec<u32>)>> = std::collections::HashMap::new();
    let mut links: Vec<(u32, u32)> = Vec::new();
    let mut parent: Vec<u32> = Vec::new();
    for v in 0..vertex_count {
        let own = &corners[starts[v] as usize..starts[v + 1] as usize];
        if own.len() < 2 {
            continue;
        }
        // Union corners that share a neighbour, that is an edge at v.
        links.clear();
        for (i, &h) in own.iter().enumerate() {
            for w in neighbours[h as usize] {
                links.push((w, i as u32));
            }
        }
        links.sort_unstable();
        parent.clear();
        parent.extend(0..own.len() as u32);
        for pair in links.windows(2) {
            if pair[0].0 == pair[1].0 {
                let (a, b) = (root(&mut parent, pair[0].1), root(&mut parent, pair[1].1));
                if a != b {
                    parent[a.max(b) as usize] = a.min(b);
                }
            }
        }
        let roots: Vec<u32> = (0..own.len() as u32).map(|i| root(&mut parent, i)).collect();
        if roots.iter().all(|&r| r == 0) {
            continue;
        }
        // Fans in the order of their first corner; the first keeps v.
        let mut fan_vertex: Vec<(u32, u32)> = Vec::new(); // (root, vertex)
        let mut fans: Vec<(u32, Vec<u32>)> = Vec::new();
        for (i, &r) in roots.iter().enumerate() {
            let slot = match fan_vertex.iter().position(|&(root, _)| root == r) {
                Some(slot) => slot,
                None => {
                    let id = if fan_vertex.is_empty() {
                        v as u32
                    } else {
                        copies.push(v as u32);
                        (vertex_count + copies.len() - 1) as u32
                    };
                    fan_vertex.push((r, id));
                    fans.push((id, Vec::new()));
                    fan_vertex.len() - 1
                }
            };
            let h = own[i] as usize;
            polygons.face_vertices[h] = fan_vertex[slot].1;
            fans[slot].1.extend(neighbours[h]);
        }
        fans_of.insert(v as u32, fans);
    }
    if copies.is_empty() {
        return copies;
    }
    for &v in &copies {
        let position = polygons.positions[v as usize];
        polygons.positions.push(position);
    }
    // The copy of `v` whose fan has the edge to (original) `w`.
    let copy_towards = |v: u32, w: u32| -> u32 {
        fans_of.get(&v).and_then(|fans| fans.iter().find(|(_, around)| around.contains(&w)).map(|(id, _)| *id)).unwrap_or(v)
    };
    let creases: Vec<Crease> = polygons
        .features
        .creases
        .iter()
        .map(|c| {
            let [a, b] = c.vertices;
            Crease { vertices: [copy_towards(a, b), copy_towards(b, a)], sharpness: c.sharpness }
        })
        .collect();
    polygons.features.creases = creases;
    let mut corners_added: Vec<Corner> = Vec::new();
    for corner in &polygons.features.corners {
        if let Some(fans) = fans_of.get(&corner.vertex) {
            corners_added.extend(fans.iter().skip(1).map(|(id, _)| Corner { vertex: *id, sharpness: corner.sharpness }));
        }
    }
    polygons.features.corners.extend(corners_added);
    polygons.pinch_copies.extend_from_slice(&copies);
    copies
}
