//! Subdivision layer: Catmull–Clark refinement, limit masks and `prepare`.

mod common;

use common::distance;
use g1cc::mesh::primitives::{cube, grid, torus, torus_vertex};
use g1cc::mesh::statistics::statistics;
use g1cc::mesh::{Mesh, PolygonMesh};
use g1cc::subdivision::{limit_frames, limit_points, prepare, refine, refine_levels, BoundaryInterpolation, DEFAULT_CREASE_STEPS};

const EDGE_ONLY: BoundaryInterpolation = BoundaryInterpolation::EdgeOnly;


/// A square pyramid: one quad and four triangles (a polygon mesh, apex of valence 4 over
/// triangles, base corners of valence 3).
fn pyramid() -> PolygonMesh {
    let positions = vec![[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [1.0, 1.0, 0.0], [-1.0, 1.0, 0.0], [0.2, 0.1, 1.5]];
    let faces: Vec<Vec<u32>> = vec![vec![0, 3, 2, 1], vec![0, 1, 4], vec![1, 2, 4], vec![2, 3, 4], vec![3, 0, 4]];
    PolygonMesh::from_faces(positions, &faces)
}

/// A jittered, warped 4×3 grid: boundary edges, corners, regular boundary vertices.
fn bumpy_grid() -> Mesh {
    let mut polygons = grid(4, 3);
    for (k, p) in polygons.positions.iter_mut().enumerate() {
        p[2] = (0.7 * k as f64).sin() * 0.4;
        p[0] += 0.1 * (1.3 * k as f64).cos();
    }
    Mesh::new(polygons).unwrap()
}

#[test]
fn one_step_of_the_cube_is_the_textbook_one() {
    let refined = refine(&Mesh::new(cube()).unwrap(), EDGE_ONLY).unwrap();
    assert_eq!(refined.vertex_count(), 26);
    assert_eq!(refined.face_count(), 24);
    assert!(refined.is_all_quads());
    let p = refined.positions();
    for v in 0..8 {
        for c in 0..3 {
            assert!((p[v][c].abs() - 5.0 / 9.0).abs() < 1e-15, "vertex point {v}: {:?}", p[v]);
        }
    }
    for e in 8..20 {
        let mut sorted = p[e].map(f64::abs);
        sorted.sort_by(f64::total_cmp);
        assert_eq!(sorted, [0.0, 0.75, 0.75], "edge point {e}");
    }
    for f in 20..26 {
        let mut sorted = p[f].map(f64::abs);
        sorted.sort_by(f64::total_cmp);
        assert_eq!(sorted, [0.0, 0.0, 1.0], "face point {f}");
    }
    let s = statistics(&refined);
    assert_eq!(s.interior_ev_by_valence.get(&3), Some(&8));
    assert!(s.precondition_ok);
}

#[test]
fn euler_characteristic_is_preserved() {
    for polygons in [cube(), torus(5, 4, 3.0, 1.0), grid(2, 3), pyramid()] {
        let mesh = Mesh::new(polygons).unwrap();
        let chi = statistics(&mesh).euler_characteristic;
        let refined = refine_levels(&mesh, 3, EDGE_ONLY, |_| {}).unwrap();
        assert_eq!(statistics(&refined).euler_characteristic, chi);
        assert_eq!(refined.face_count(), mesh.topology().halfedge_count() * 16);
    }
}

/// Uniform bicubic B-spline of the periodic control grid at the knot of vertex (i, j):
/// position, and the unit normal from the u and v derivatives, computed from grid indices.
fn bspline_at_knot(p: &[[f64; 3]], i: usize, j: usize, m: usize, n: usize) -> ([f64; 3], [f64; 3]) {
    let basis = [1.0 / 6.0, 4.0 / 6.0, 1.0 / 6.0];
    let derivative = [-0.5, 0.0, 0.5];
    let mut position = [0.0; 3];
    let mut du = [0.0; 3];
    let mut dv = [0.0; 3];
    for a in 0..3 {
        for b in 0..3 {
            let q = p[torus_vertex(i + m + a - 1, j + n + b - 1, m, n) as usize];
            for c in 0..3 {
                position[c] += basis[a] * basis[b] * q[c];
                du[c] += derivative[a] * basis[b] * q[c];
                dv[c] += basis[a] * derivative[b] * q[c];
            }
        }
    }
    let cross = [du[1] * dv[2] - du[2] * dv[1], du[2] * dv[0] - du[0] * dv[2], du[0] * dv[1] - du[1] * dv[0]];
    let length = distance(cross, [0.0; 3]);
    (position, cross.map(|x| x / length))
}

#[test]
fn limit_on_a_regular_torus_is_the_bicubic_bspline() {
    let (m, n) = (9, 7);
    let mut polygons = torus(m, n, 3.0, 1.0);
    for (k, p) in polygons.positions.iter_mut().enumerate() {
        p[2] += 0.05 * (k as f64 * 0.9).sin();
    }
    let mesh = Mesh::new(polygons).unwrap();
    let frames = limit_frames(&mesh, EDGE_ONLY).unwrap();
    for i in 0..m {
        for j in 0..n {
            let v = torus_vertex(i, j, m, n) as usize;
            let (position, normal) = bspline_at_knot(mesh.positions(), i, j, m, n);
            assert!(distance(frames.positions[v], position) < 1e-14, "position at ({i}, {j})");
            assert!(distance(frames.normals[v], normal) < 1e-14, "normal at ({i}, {j})");
        }
    }
}

/// Vertex points keep their index, so the limit points of level k are the first ones of k+1.
fn assert_nested_limits(mesh: &Mesh, boundary: BoundaryInterpolation) {
    let mut coarse = mesh.clone();
    let mut coarse_limit = limit_frames(&coarse, boundary).unwrap();
    for _ in 0..3 {
        let fine = refine(&coarse, boundary).unwrap();
        let fine_limit = limit_frames(&fine, boundary).unwrap();
        let scale = 1.0 + coarse.positions().iter().flatten().fold(0.0f64, |a, &x| a.max(x.abs()));
        for v in 0..coarse.vertex_count() {
            assert!(distance(coarse_limit.positions[v], fine_limit.positions[v]) < 1e-13 * scale, "position of {v}");
            assert!(distance(coarse_limit.normals[v], fine_limit.normals[v]) < 1e-12, "normal of {v}");
        }
        coarse = fine;
        coarse_limit = fine_limit;
    }
}

#[test]
fn limits_are_nested_across_levels() {
    let mut jittered_cube = cube();
    for (k, p) in jittered_cube.positions.iter_mut().enumerate() {
        p[k % 3] += 0.2 * (k as f64).sin();
    }
    assert_nested_limits(&Mesh::new(jittered_cube).unwrap(), EDGE_ONLY);
    assert_nested_limits(&bumpy_grid(), EDGE_ONLY);
    assert_nested_limits(&bumpy_grid(), BoundaryInterpolation::EdgeAndCorner);
    assert_nested_limits(&Mesh::new(pyramid()).unwrap(), EDGE_ONLY);
}

#[test]
fn boundary_limit_is_the_cubic_bspline_of_the_boundary_polygon() {
    let mesh = bumpy_grid();
    let limit = limit_points(&mesh, EDGE_ONLY).unwrap();
    let t = mesh.topology();
    let p = mesh.positions();
    for boundary in t.boundary_loops() {
        let ring: Vec<usize> = boundary.iter().map(|&h| t.origin(h).index()).collect();
        for k in 0..ring.len() {
            let (a, v, b) = (ring[(k + ring.len() - 1) % ring.len()], ring[k], ring[(k + 1) % ring.len()]);
            let expected: [f64; 3] = std::array::from_fn(|c| (p[a][c] + 4.0 * p[v][c] + p[b][c]) / 6.0);
            assert!(distance(limit[v], expected) < 1e-15);
        }
    }
    let corners = limit_points(&mesh, BoundaryInterpolation::EdgeAndCorner).unwrap();
    assert_eq!(corners[0], p[0]);
}

#[test]
fn prepare_takes_the_predicted_number_of_steps() {
    for (polygons, expected) in [(cube(), 1), (torus(4, 4, 2.0, 1.0), 0), (pyramid(), 2)] {
        let mesh = Mesh::new(polygons).unwrap();
        let predicted = statistics(&mesh).prepare_steps;
        let (prepared, report) = prepare(&mesh, EDGE_ONLY, DEFAULT_CREASE_STEPS).unwrap();
        assert_eq!(report.steps, expected);
        assert_eq!(predicted, expected);
        assert_eq!(report.reasons.len(), expected);
        assert!(statistics(&prepared).precondition_ok);
    }
}

#[test]
fn refined_topology_equals_the_topology_built_from_scratch() {
    for polygons in [cube(), grid(3, 2), pyramid(), torus(4, 3, 2.0, 1.0)] {
        let refined = refine(&Mesh::new(polygons).unwrap(), EDGE_ONLY).unwrap();
        let rebuilt = Mesh::new(refined.polygons().clone()).unwrap();
        let (fast, slow) = (refined.topology(), rebuilt.topology());
        assert_eq!(fast.edge_count(), slow.edge_count());
        for h in fast.halfedges() {
            assert_eq!((fast.twin(h), fast.edge(h), fast.face(h)), (slow.twin(h), slow.edge(h), slow.face(h)), "half-edge {h}");
        }
        for v in fast.vertices() {
            assert_eq!(fast.vertex_halfedge(v), slow.vertex_halfedge(v), "vertex {v}");
        }
        for e in fast.edges() {
            assert_eq!(fast.edge_halfedge(e), slow.edge_halfedge(e), "edge {e}");
        }
    }
}
