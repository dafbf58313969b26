//! Mesh layer: half-edge topology, validation errors, orientation repair, statistics, one-rings
//! and the 2N+8 stencil.

use g1cc::mesh::primitives::{cube, grid, torus, torus_vertex};
use g1cc::mesh::rings::{ev_patch_stencil, one_ring};
use g1cc::mesh::statistics::statistics;
use g1cc::mesh::{FaceId, HalfEdgeId, Mesh, MeshError, PolygonMesh, VertexId};

fn mesh(positions: usize, faces: &[Vec<u32>]) -> Result<Mesh, MeshError> {
    let positions = (0..positions).map(|i| [i as f64, (i * i) as f64 * 0.1, 0.0]).collect();
    Mesh::new(PolygonMesh::from_faces(positions, faces))
}

#[test]
fn cube_counts_and_genus() {
    let m = Mesh::new(cube()).unwrap();
    let s = statistics(&m);
    assert_eq!((s.vertices, s.edges, s.faces), (8, 12, 6));
    assert_eq!(s.euler_characteristic, 2);
    assert_eq!(s.genus, Some(0));
    assert_eq!(s.interior_ev_by_valence.get(&3), Some(&8));
    assert!(!s.boundary);
    assert_eq!(s.ev_ev_edges, 12);
    assert!(!s.precondition_ok);
    assert_eq!(s.prepare_steps, 1);
}

#[test]
fn torus_is_regular_genus_one() {
    let m = Mesh::new(torus(8, 6, 3.0, 1.0)).unwrap();
    let s = statistics(&m);
    assert_eq!(s.genus, Some(1));
    assert_eq!(s.interior_evs, 0);
    assert!(s.precondition_ok);
    assert_eq!(s.prepare_steps, 0);
    for v in VertexId::all(48) {
        assert_eq!(m.topology().valence(v), 4);
    }
}

#[test]
fn grid_boundary_loop_and_corners() {
    let m = Mesh::new(grid(3, 2)).unwrap();
    let s = statistics(&m);
    assert_eq!(s.boundary_loops, 1);
    assert_eq!(s.boundary_edges, 10);
    assert_eq!(s.corners, 4);
    assert_eq!(s.boundary_evs, 0);
    assert_eq!(s.euler_characteristic, 1);
    assert_eq!(s.genus, None);
    let loops = m.topology().boundary_loops();
    assert_eq!(loops[0].len(), 10);
}

#[test]
fn three_faces_on_an_edge_is_non_manifold() {
    let faces = vec![vec![0, 1, 2], vec![1, 0, 3], vec![0, 1, 4]];
    match mesh(5, &faces) {
        Err(MeshError::NonManifoldEdge { a: 0, b: 1, faces }) => assert_eq!(faces, vec![0, 1, 2]),
        other => panic!("expected a non-manifold edge, got {other:?}"),
    }
}

#[test]
fn bowtie_vertex_is_non_manifold() {
    let faces = vec![vec![0, 1, 2], vec![0, 3, 4]];
    assert!(matches!(mesh(5, &faces), Err(MeshError::NonManifoldVertex { vertex: 0 })));
}

#[test]
fn degenerate_and_out_of_range_faces() {
    assert!(matches!(mesh(4, &[vec![0, 1, 1, 2]]), Err(MeshError::DegenerateFace { face: 0, .. })));
    assert!(matches!(mesh(4, &[vec![0, 1, 1]]), Err(MeshError::DegenerateFace { face: 0, .. })));
    assert!(matches!(mesh(3, &[vec![0, 1, 2], vec![0, 2, 7]]), Err(MeshError::IndexOutOfRange { face: 1, index: 7, .. })));
    let nan = PolygonMesh::from_faces(vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, f64::NAN, 0.0]], &[[0u32, 1, 2]]);
    assert!(matches!(Mesh::new(nan), Err(MeshError::NonFiniteVertex { vertex: 2, .. })));
}

#[test]
fn flipped_face_is_detected_and_repaired() {
    let mut polygons = grid(3, 3);
    let f = 4;
    let (start, end) = (polygons.face_offsets[f] as usize, polygons.face_offsets[f + 1] as usize);
    polygons.face_vertices[start..end].reverse();
    match Mesh::new(polygons.clone()) {
        Err(MeshError::InconsistentOrientation { orientable: true, .. }) => {}
        other => panic!("expected an orientation error, got {other:?}"),
    }
    let (repaired, flipped) = Mesh::new_reoriented(polygons).unwrap();
    assert_eq!(flipped, 1);
    let (original, fixed) = (grid(3, 3).face(f).to_vec(), repaired.polygons().face(f).to_vec());
    assert!((0..4).any(|r| { let mut c = original.clone(); c.rotate_left(r); c == fixed }), "{fixed:?} is not a rotation of {original:?}");
}

#[test]
fn moebius_strip_is_not_orientable() {
    // A strip of 4 quads whose ends are glued with a half twist.
    let n = 4;
    let positions: Vec<[f64; 3]> = (0..2 * n).map(|i| [i as f64, 0.0, 0.0]).collect();
    let top = |i: usize| (i % n) as u32;
    let bottom = |i: usize| (n + i % n) as u32;
    let mut faces: Vec<Vec<u32>> = (0..n - 1).map(|i| vec![top(i), top(i + 1), bottom(i + 1), bottom(i)]).collect();
    faces.push(vec![top(n - 1), bottom(0), top(0), bottom(n - 1)]);
    let polygons = PolygonMesh::from_faces(positions, &faces);
    match Mesh::new_reoriented(polygons) {
        Err(MeshError::InconsistentOrientation { orientable: false, .. }) => {}
        other => panic!("expected a non-orientable error, got {other:?}"),
    }
}

#[test]
fn one_ring_is_counter_clockwise_on_the_torus() {
    let (m, n) = (6, 5);
    let mesh = Mesh::new(torus(m, n, 3.0, 1.0)).unwrap();
    let v = torus_vertex(2, 3, m, n);
    let ring = one_ring(mesh.topology(), VertexId(v)).unwrap();
    let expected_edges = [(3, 3), (2, 4), (1, 3), (2, 2)].map(|(i, j)| torus_vertex(i, j, m, n));
    let expected_faces = [(3, 4), (1, 4), (1, 2), (3, 2)].map(|(i, j)| torus_vertex(i, j, m, n));
    let start = ring.edge_neighbors.iter().position(|&e| e == expected_edges[0]).unwrap();
    for k in 0..4 {
        assert_eq!(ring.edge_neighbors[(start + k) % 4], expected_edges[k]);
        assert_eq!(ring.face_neighbors[(start + k) % 4], expected_faces[k]);
    }
}

#[test]
fn stencil_of_a_regular_face_is_its_4x4_grid() {
    let (m, n) = (7, 6);
    let mesh = Mesh::new(torus(m, n, 3.0, 1.0)).unwrap();
    let t = mesh.topology();
    // Face (2, 2) starts at vertex (2, 2) with u towards (3, 2): grid (1, 1) is vertex (2, 2).
    let face = FaceId((2 * n + 2) as u32);
    let h = t.first_halfedge(face);
    let stencil = ev_patch_stencil(t, h).unwrap();
    assert_eq!(stencil.len(), 2 * 4 + 8);
    let at = |gi: usize, gj: usize| torus_vertex(1 + gi, 1 + gj, m, n);
    assert_eq!(stencil[0], at(1, 1));
    assert_eq!(&stencil[1..5], &[at(2, 1), at(1, 2), at(0, 1), at(1, 0)]);
    assert_eq!(&stencil[5..9], &[at(2, 2), at(0, 2), at(0, 0), at(2, 0)]);
    assert_eq!(&stencil[9..], &[at(3, 0), at(3, 1), at(3, 2), at(3, 3), at(2, 3), at(1, 3), at(0, 3)]);
}

#[test]
fn precondition_names_the_offending_faces() {
    let mesh = Mesh::new(cube()).unwrap();
    let report = g1cc::mesh::precondition::check(&mesh);
    assert_eq!(report.faces_with_several_evs, vec![0, 1, 2, 3, 4, 5]);
    assert_eq!(report.evs_with_irregular_ring.len(), 8);
    assert!(report.reasons()[0].contains("6 faces hold two or more extraordinary vertices"));
}

#[test]
fn collapsed_torus_has_valence_six_and_three_evs() {
    let mesh = Mesh::new(g1cc::mesh::primitives::torus_with_evs(20, 16, 3.0, 1.0, 4)).unwrap();
    let s = statistics(&mesh);
    assert_eq!(s.faces, 20 * 16 - 4);
    assert_eq!(s.interior_ev_by_valence.get(&6), Some(&4));
    assert_eq!(s.interior_ev_by_valence.get(&3), Some(&8));
    assert_eq!(s.euler_characteristic, 0);
    assert_eq!(s.prepare_steps, 1);
}

#[test]
fn a_vertex_with_200000_faces_is_handled() {
    // A triangle fan (a disc). With a search quadratic in the valence this would not finish.
    let n = 200_000u32;
    let mut positions = vec![[0.0, 0.0, 0.0]];
    positions.extend((0..n).map(|k| {
        let t = std::f64::consts::TAU * k as f64 / n as f64;
        [t.cos(), t.sin(), 0.0]
    }));
    let faces: Vec<[u32; 3]> = (0..n).map(|k| [0, 1 + k, 1 + (k + 1) % n]).collect();
    let mesh = Mesh::new(PolygonMesh::from_faces(positions, &faces)).unwrap();
    assert_eq!(mesh.topology().valence(VertexId(0)), n as usize);
    assert_eq!(statistics(&mesh).boundary_loops, 1);
}

/// Every twin, and every vertex's first outgoing half-edge, of `mesh` as it was built.
fn half_edge_arrays(mesh: &Mesh) -> (Vec<Option<HalfEdgeId>>, Vec<Option<HalfEdgeId>>) {
    let t = mesh.topology();
    (t.halfedges().map(|h| t.twin(h)).collect(), t.vertices().map(|v| t.vertex_halfedge(v)).collect())
}

#[test]
fn twins_found_from_the_arrays_match_those_refinement_knows() {
    // Refinement derives its twins from the parent's; the search from the faces alone must
    // find the same ones, the same first half-edge per vertex and the same vertex classes,
    // with and without boundary and with faces of mixed sizes before refinement.
    use g1cc::subdivision::{refine, BoundaryInterpolation};
    for polygons in [torus_with_triangles_for_tests(), grid(5, 4), cube(), g1cc::mesh::primitives::torus_with_evs(12, 10, 3.0, 1.0, 3)] {
        let parent = Mesh::new(polygons).unwrap();
        let refined = refine(&parent, BoundaryInterpolation::EdgeOnly).unwrap();
        let searched = Mesh::new(refined.polygons().clone()).unwrap();
        assert_eq!(half_edge_arrays(&searched), half_edge_arrays(&refined));
        // The search classifies the vertices as it goes; refinement's mesh counts faces later.
        assert_eq!(searched.extraordinary_flags(), refined.extraordinary_flags());
        assert_eq!(searched.regular_flags(), refined.regular_flags());
        let t = searched.topology();
        for h in t.halfedges() {
            if let Some(g) = t.twin(h) {
                assert_eq!((t.twin(g), t.origin(g), t.dest(g)), (Some(h), t.dest(h), t.origin(h)));
            }
        }
    }
}

fn torus_with_triangles_for_tests() -> PolygonMesh {
    g1cc::mesh::primitives::torus_with_triangles(9, 7, 0.5, 3)
}

#[test]
fn mixed_faces_have_consistent_twins_and_fans() {
    let mesh = Mesh::new(torus_with_triangles_for_tests()).unwrap();
    let t = mesh.topology();
    let mut corners = vec![0usize; t.vertex_count()];
    for h in t.halfedges() {
        let g = t.twin(h).expect("a closed torus has no boundary");
        assert_eq!((t.twin(g), t.origin(g), t.dest(g)), (Some(h), t.dest(h), t.origin(h)));
        corners[t.origin(h).index()] += 1;
    }
    for v in t.vertices() {
        assert_eq!(t.face_valence(v), corners[v.index()]);
    }
}

/// A closed fan (a cone without its base) of `n` triangles around `apex`, rim vertices
/// `first..first + n`.
fn cone(apex: u32, first: u32, n: u32) -> Vec<Vec<u32>> {
    (0..n).map(|k| vec![apex, first + k, first + (k + 1) % n]).collect()
}

/// `faces` (triangles over `vertex_count` vertices) as they are, or each made a quad by a new
/// vertex between its second and third corners: the twin search has its own code for quads.
fn triangles_or_quads(vertex_count: usize, faces: Vec<Vec<u32>>, quads: bool) -> Result<Mesh, MeshError> {
    if !quads {
        return mesh(vertex_count, &faces);
    }
    let faces: Vec<Vec<u32>> =
        faces.iter().enumerate().map(|(k, f)| vec![f[0], f[1], (vertex_count + k) as u32, f[2]]).collect();
    mesh(vertex_count + faces.len(), &faces)
}

#[test]
fn defects_around_vertices_of_high_valence_are_found() {
    // Above 16 faces a vertex's corners are sorted and searched rather than compared pairwise;
    // both ways must find the same defects, around triangles and around quads.
    for (n, quads) in [(5u32, false), (40, false), (5, true), (40, true)] {
        let mesh = |vertex_count: usize, faces: &[Vec<u32>]| triangles_or_quads(vertex_count, faces.to_vec(), quads);
        let case = format!("n = {n}, quads: {quads}");
        // Two closed fans around one vertex (a double cone, each with its own rim).
        let mut faces = cone(0, 1, n);
        faces.extend(cone(0, 1 + n, n).into_iter().map(|mut f| {
            f.swap(1, 2);
            f
        }));
        assert!(matches!(mesh(1 + 2 * n as usize, &faces), Err(MeshError::NonManifoldVertex { vertex: 0 })), "{case}");
        // Two open fans (a bowtie of fans).
        let faces: Vec<Vec<u32>> = (0..n).map(|k| vec![0, 1 + k, 2 + k]).chain((0..n).map(|k| vec![0, 3 + n + k, 4 + n + k])).collect();
        assert!(matches!(mesh(5 + 2 * n as usize, &faces), Err(MeshError::NonManifoldVertex { vertex: 0 })), "{case}");
        // A third face on a spoke of a closed fan.
        let mut faces = cone(0, 1, n);
        faces.push(vec![0, 1, 1 + n]);
        match mesh(2 + n as usize, &faces) {
            Err(MeshError::NonManifoldEdge { a: 0, b: 1, faces }) => assert_eq!(faces, vec![0, n as usize - 1, n as usize]),
            other => panic!("{case}: expected a non-manifold edge, got {other:?}"),
        }
        // One face of a closed fan flipped.
        let mut faces = cone(0, 1, n);
        faces[2].swap(1, 2);
        match mesh(1 + n as usize, &faces) {
            Err(MeshError::InconsistentOrientation { face_a: 1, face_b: 2, a: 0, b: 3, .. }) => {}
            other => panic!("{case}: expected an orientation error, got {other:?}"),
        }
        // Two faces running along one edge the same way, with nothing on their other sides:
        // neither half-edge from vertex 0 to vertex 1 has a twin.
        match mesh(4, &[vec![0, 1, 2], vec![0, 1, 3]]) {
            Err(MeshError::InconsistentOrientation { face_a: 0, face_b: 1, a: 0, b: 1, .. }) => {}
            other => panic!("{case}: expected an orientation error on edge 0-1, got {other:?}"),
        }
        // A closed fan alone is fine, and its apex has all n faces.
        let fan = mesh(1 + n as usize, &cone(0, 1, n)).unwrap_or_else(|e| panic!("{case}: {e}"));
        assert_eq!(fan.topology().valence(VertexId(0)), n as usize, "{case}");
        assert!(!fan.topology().is_boundary_vertex(VertexId(0)), "{case}");
    }
}

#[test]
fn large_meshes_get_the_same_topology_and_errors_with_one_thread_and_with_several() {
    // Above 32768 vertices, and with more than one thread, the twin search runs in parallel
    // tasks; below, or with one thread, on the calling thread. Both must agree, for quads and
    // for mixed faces, on the arrays, the vertex classes and the first error.
    let in_pool = |threads: usize, polygons: PolygonMesh| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| Mesh::new(polygons))
    };
    let quads = torus(200, 200, 3.0, 1.0);
    let mixed = g1cc::mesh::primitives::torus_with_triangles(200, 200, 0.5, 3);
    for polygons in [quads, mixed] {
        assert!(polygons.vertex_count() > 1 << 15);
        let (one, four) = (in_pool(1, polygons.clone()).unwrap(), in_pool(4, polygons.clone()).unwrap());
        assert_eq!(half_edge_arrays(&one), half_edge_arrays(&four));
        assert_eq!((one.extraordinary_flags(), one.regular_flags()), (four.extraordinary_flags(), four.regular_flags()));
        let faces: Vec<Vec<u32>> = polygons.faces().map(<[u32]>::to_vec).collect();
        let last = faces.len() - 1;
        // One late face flipped, and a late face repeated (three faces on each of its edges).
        let mut flipped = faces.clone();
        flipped[last - 7].reverse();
        let mut repeated = faces.clone();
        repeated.push(faces[last - 3].clone());
        for broken in [flipped, repeated] {
            let broken = PolygonMesh::from_faces(polygons.positions.clone(), &broken);
            let errors = [1, 4].map(|threads| in_pool(threads, broken.clone()).unwrap_err().to_string());
            assert_eq!(errors[0], errors[1]);
        }
    }
}

#[test]
fn pinch_vertices_are_split_into_one_vertex_per_fan() {
    use g1cc::mesh::{Corner, Crease};
    // Two closed fans around vertex 0 (cones of 5 triangles, the second turned over), a crease on
    // a spoke of each and the apex sharp; and two open fans (a bowtie).
    let n = 5u32;
    let mut faces = cone(0, 1, n);
    faces.extend(cone(0, 1 + n, n).into_iter().map(|mut f| {
        f.swap(1, 2);
        f
    }));
    let positions: Vec<[f64; 3]> = std::iter::once([0.0, 0.0, 0.0])
        .chain((0..2 * n).map(|k| {
            let angle = std::f64::consts::TAU * (k % n) as f64 / n as f64;
            [angle.cos(), angle.sin(), if k < n { 1.0 } else { -1.0 }]
        }))
        .collect();
    let mut polygons = PolygonMesh::from_faces(positions, &faces);
    polygons.features.creases = vec![Crease { vertices: [0, 1], sharpness: 2.0 }, Crease { vertices: [1 + n, 0], sharpness: 10.0 }];
    polygons.features.corners = vec![Corner { vertex: 0, sharpness: 10.0 }];
    assert!(matches!(Mesh::new_repaired(polygons.clone(), false, false), Err(MeshError::NonManifoldVertex { vertex: 0 })));
    let (split, flipped) = Mesh::new_repaired(polygons, false, true).unwrap();
    assert_eq!(flipped, 0);
    let copy = 1 + 2 * n;
    assert_eq!(split.vertex_count(), copy as usize + 1);
    assert_eq!(split.polygons().pinch_copies, vec![0]);
    assert_eq!(split.positions()[copy as usize], split.positions()[0]);
    // The first fan keeps vertex 0, the second has the copy; the other corners are unchanged.
    for (f, face) in faces.iter().enumerate() {
        let expected: Vec<u32> = face.iter().map(|&v| if v == 0 && f >= n as usize { copy } else { v }).collect();
        assert_eq!(split.polygons().face(f), &expected[..], "face {f}");
    }
    let topology = split.topology();
    assert_eq!((topology.face_valence(VertexId(0)), topology.face_valence(VertexId(copy))), (n as usize, n as usize));
    assert_eq!(split.features().creases[0].vertices, [0, 1]);
    assert_eq!(split.features().creases[1].vertices, [1 + n, copy]);
    assert_eq!(split.features().corners.iter().map(|c| c.vertex).collect::<Vec<_>>(), vec![0, copy]);
    let stats = statistics(&split);
    assert_eq!((stats.pinch_vertices_split, stats.pinch_copies, stats.components), (1, 1, 2));

    // Two open fans of three triangles: each gets its own vertex, a boundary vertex of its sheet.
    let faces: Vec<Vec<u32>> = (0..3).map(|k| vec![0, 1 + k, 2 + k]).chain((0..3).map(|k| vec![0, 5 + k, 6 + k])).collect();
    let positions = (0..9).map(|i| [(i as f64).cos(), (i as f64).sin(), (i / 5) as f64]).collect();
    let (bowtie, _) = Mesh::new_repaired(PolygonMesh::from_faces(positions, &faces), false, true).unwrap();
    assert_eq!(bowtie.polygons().pinch_copies, vec![0]);
    assert!(bowtie.topology().is_boundary_vertex(VertexId(0)) && bowtie.topology().is_boundary_vertex(VertexId(9)));
}
