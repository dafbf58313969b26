//! The analysis layer: the edge measures on hand-made patch pairs with known jumps, and zero on
//! a patch cut in two; the distance to the limit on surfaces that reproduce it exactly.

use g1cc::analysis::{edge_quality, edge_quality_of, limit_distance};
use g1cc::mesh::primitives::{cube, torus};
use g1cc::mesh::{Mesh, PolygonMesh};
use g1cc::patches::{BezierPatches, BuildOptions, PatchAdjacency, Scheme, Surface};
use g1cc::schemes::g1::Strategy;
use g1cc::subdivision::BoundaryInterpolation;

/// Two quads side by side: face 0 = (0, 1, 4, 3), face 1 = (1, 2, 5, 4); face 0's side 1 is
/// face 1's side 3.
fn strip() -> Mesh {
    let positions = (0..6).map(|k| [(k % 3) as f64, (k / 3) as f64, 0.0]).collect();
    Mesh::new(PolygonMesh::from_faces(positions, &[[0u32, 1, 4, 3], [1, 2, 5, 4]])).unwrap()
}

#[test]
fn a_fold_of_known_angle_gives_the_known_jump() {
    let mesh = strip();
    let alpha: f64 = 0.3;
    let (c, s) = (alpha.cos(), alpha.sin());
    // Degree 1 nets, b_ij at i·2 + j: b00, b01, b10, b11.
    let net0 = vec![[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]];
    let net1 = vec![[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [1.0 + c, 0.0, s], [1.0 + c, 1.0, s]];
    let patches = BezierPatches::new(vec![1, 1], [net0, net1].concat());
    let quality = edge_quality_of(&mesh, &patches, &PatchAdjacency::of_quad_mesh(&mesh), 8);
    assert_eq!(quality.edges.len(), 1);
    let jump = 2.0 * (alpha / 2.0).sin();
    assert!((quality.normal_jump_l2 - jump).abs() < 1e-15, "{} vs {jump}", quality.normal_jump_l2);
    assert!((quality.normal_angle_max_deg - alpha.to_degrees()).abs() < 1e-12);
    assert!(quality.gauss_jump_max < 1e-15 && quality.c0_gap_max == 0.0);
}

/// Splits a bicubic net at u = 1/2 (de Casteljau along i).
fn split_at_half(net: &[[f64; 3]]) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let mut left = vec![[0.0; 3]; 16];
    let mut right = vec![[0.0; 3]; 16];
    for j in 0..4 {
        let mut column: Vec<[f64; 3]> = (0..4).map(|i| net[4 * i + j]).collect();
        let mut first = vec![column[0]];
        let mut last = vec![column[3]];
        for _ in 0..3 {
            column = column.windows(2).map(|w| std::array::from_fn(|c| 0.5 * (w[0][c] + w[1][c]))).collect();
            first.push(column[0]);
            last.push(*column.last().unwrap());
        }
        for i in 0..4 {
            left[4 * i + j] = first[i];
            right[4 * i + j] = last[3 - i];
        }
    }
    (left, right)
}

#[test]
fn a_patch_cut_in_two_has_no_jump() {
    let mesh = strip();
    let net: Vec<[f64; 3]> = (0..16).map(|k| {
        let (i, j) = ((k / 4) as f64, (k % 4) as f64);
        [i, j, 0.3 * (i * j).sin() + 0.1 * i * i]
    }).collect();
    let (left, right) = split_at_half(&net);
    let patches = BezierPatches::new(vec![3, 3], [left, right].concat());
    let quality = edge_quality_of(&mesh, &patches, &PatchAdjacency::of_quad_mesh(&mesh), 8);
    assert!(quality.normal_jump_l2 < 1e-15 && quality.c0_gap_max < 1e-15, "{quality:?}");
    assert!(quality.gauss_jump_max < 1e-11 && quality.mean_jump_max < 1e-11, "{quality:?}");
}

#[test]
fn g1_surfaces_have_no_normal_jump_and_acc3_has_one() {
    let mut polygons = cube();
    for (k, p) in polygons.positions.iter_mut().enumerate() {
        p[k % 3] += 0.2 * (k as f64).sin();
    }
    let mesh = Mesh::new(polygons).unwrap();
    let g1 = Surface::build(&mesh, BuildOptions { scheme: Scheme::G1(Strategy::CS_S), ..Default::default() }).unwrap();
    let quality = edge_quality(&g1, 8);
    assert!(quality.normal_jump_l2 < 1e-12 && quality.g1_residual_max < 1e-12, "{} {}", quality.normal_jump_l2, quality.g1_residual_max);
    assert_eq!(quality.extraordinary_vertices.len(), 8);
    let acc3 = edge_quality(&Surface::build(g1.mesh(), BuildOptions { scheme: Scheme::Acc3, ..Default::default() }).unwrap(), 8);
    assert!(acc3.normal_jump_l2 > 1e-2 && acc3.g1_residual_max > 1e-2);
}

#[test]
fn limit_distance_is_zero_where_the_surface_is_the_limit() {
    // On a regular torus ACC3 is the Catmull–Clark limit (bicubic B-splines).
    let mut polygons = torus(8, 6, 3.0, 1.0);
    for (k, p) in polygons.positions.iter_mut().enumerate() {
        p[2] += 0.1 * (k as f64 * 0.7).sin();
    }
    let surface = Surface::build(&Mesh::new(polygons).unwrap(), BuildOptions { scheme: Scheme::Acc3, ..Default::default() }).unwrap();
    let distance = limit_distance(&surface, 3, BoundaryInterpolation::EdgeOnly).unwrap();
    assert_eq!(distance.projection_failures, 0);
    assert!(distance.samples > 48 * 60);
    assert!(distance.geometry_max < 1e-13 && distance.normal_max < 1e-12, "{distance:?}");
}

#[test]
fn limit_distance_near_evs_moves_with_the_mesh_as_a_distance_must() {
    // The value itself is checked against a closest-point search written apart in
    // tests/test_analysis.py; here the properties any distance has: rigid motions keep it,
    // a uniform scaling by 2^k multiplies it by 2^k (exactly: powers of two round alike), and
    // the relative value stays.
    let mut polygons = cube();
    for (k, p) in polygons.positions.iter_mut().enumerate() {
        p[k % 3] += 0.2 * (k as f64).sin();
    }
    let distance_of = |positions: Vec<[f64; 3]>| {
        let mut moved = polygons.clone();
        moved.positions = positions;
        let g1 = Surface::build(&Mesh::new(moved).unwrap(), BuildOptions { scheme: Scheme::G1(Strategy::CS_S), ..Default::default() }).unwrap();
        limit_distance(&g1, 3, BoundaryInterpolation::EdgeOnly).unwrap()
    };
    let base = distance_of(polygons.positions.clone());
    assert_eq!(base.projection_failures, 0);
    // Polynomial patches miss the limit near the eight valence-3 EVs by about 1e-3 of the size.
    assert!(base.geometry_max_relative > 1e-4 && base.geometry_max_relative < 5e-3, "{base:?}");
    assert!(base.normal_max > 1e-3 && base.normal_max < 0.1, "{base:?}");
    let scaled = distance_of(polygons.positions.iter().map(|p| p.map(|x| 4.0 * x)).collect());
    assert_eq!(scaled.geometry_max, 4.0 * base.geometry_max);
    assert_eq!(scaled.normal_max, base.normal_max);
    let (c, s) = (0.6f64, 0.8f64); // a rotation about z and a shift
    let moved = distance_of(polygons.positions.iter().map(|p| [c * p[0] - s * p[1] + 3.0, s * p[0] + c * p[1] - 1.0, p[2] + 0.5]).collect());
    assert!((moved.geometry_max - base.geometry_max).abs() <= 1e-12 * base.geometry_max.max(1.0), "{moved:?} {base:?}");
    assert!((moved.normal_max - base.normal_max).abs() <= 1e-10, "{moved:?} {base:?}");
    assert_eq!(moved.samples, base.samples);
}

#[test]
fn the_limit_errors_sampled_in_chunks_equal_the_whole_sampling() {
    // Per-sample errors, of all patches and of a selection, with the non-normalised normal: the
    // chunks give the same samples (the same starts, to the bit) with the same errors, in another
    // order.
    use g1cc::analysis::{limit_errors, LimitErrorsStudy};
    let mesh = Mesh::new(g1cc::mesh::primitives::torus_with_evs(8, 6, 3.0, 1.0, 2)).unwrap();
    for scheme in [Scheme::Acc3, Scheme::G1(Strategy::CS_S)] {
        let surface = Surface::build(&mesh, BuildOptions { scheme, ..Default::default() }).unwrap();
        let boundary = surface.boundary();
        let some: Vec<u32> = (0..surface.patches().patch_count() as u32).filter(|p| p % 3 == 1).collect();
        for patches in [None, Some(&some[..])] {
            let whole = limit_errors(&surface, 2, boundary, patches, true).unwrap();
            let study = LimitErrorsStudy::with_budget(&surface, 2, boundary, patches, true, 64);
            assert!(study.part_count() > 4, "{scheme:?}: {} parts", study.part_count());
            let chunked = study.run().unwrap();
            let case = format!("{scheme:?}, {} patches", patches.map_or(surface.patches().patch_count(), <[u32]>::len));
            let sorted = |e: &g1cc::analysis::LimitErrors| {
                let mut order: Vec<usize> = (0..e.patch.len()).collect();
                order.sort_by(|&a, &b| (e.patch[a], e.u[a], e.v[a]).partial_cmp(&(e.patch[b], e.u[b], e.v[b])).unwrap());
                order
            };
            let (a, b) = (sorted(&whole), sorted(&chunked));
            assert_eq!(a.len(), b.len(), "{case}");
            assert!(a.len() > 16 * patches.map_or(mesh.face_count(), <[u32]>::len) / 2, "{case}");
            let close = |x: f64, y: f64| (x.is_nan() && y.is_nan()) || (x - y).abs() <= 1e-9 * y.abs() + 1e-13;
            for (&i, &j) in a.iter().zip(&b) {
                assert_eq!((whole.patch[i], whole.u[i], whole.v[i]), (chunked.patch[j], chunked.u[j], chunked.v[j]), "{case}");
                assert!(patches.map_or(true, |list| list.contains(&whole.patch[i])), "{case}");
                for (x, y) in [(whole.geometry[i], chunked.geometry[j]), (whole.normal[i], chunked.normal[j]), (whole.non_normalised_normal[i], chunked.non_normalised_normal[j])] {
                    assert!(close(x, y), "{case}: sample {i}: {x} against {y}");
                }
            }
            assert!(whole.non_normalised_normal.iter().any(|x| x.is_finite()), "{case}");
        }
        // No patch selected: no part to sample, nothing refined.
        let none = LimitErrorsStudy::with_budget(&surface, 2, boundary, Some(&[]), true, 64);
        assert_eq!(none.part_count(), 0);
        assert!(none.run().unwrap().patch.is_empty());
    }
}

#[test]
fn the_limit_distance_sampled_in_chunks_equals_the_whole_sampling() {
    // Chunks refine each face's one-ring on its own (the limit over a face depends on no other
    // face): the same samples, so the same count and the same errors, to round-off of the
    // projection (a sample on a patch edge may start on the other side).
    use g1cc::analysis::LimitDistanceStudy;
    let read = |name: &str| {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/opensubdiv").join(name);
        g1cc::mesh::io::read_mesh(&path, false).unwrap().0
    };
    let meshes = [
        ("torus with EVs", Mesh::new(g1cc::mesh::primitives::torus_with_evs(8, 6, 3.0, 1.0, 2)).unwrap()),
        ("creased cube", read("catmark_cube_creases2.obj")),
        ("hole", read("catmark_hole_test2.obj")),
    ];
    for (name, mesh) in meshes {
        for scheme in [Scheme::Acc3, Scheme::G1(Strategy::CS_S)] {
            let surface = Surface::build(&mesh, BuildOptions { scheme, ..Default::default() }).unwrap();
            let boundary = surface.boundary();
            let whole = limit_distance(&surface, 2, boundary).unwrap();
            let chunked = LimitDistanceStudy::with_budget(&surface, 2, boundary, 64).run().unwrap();
            let case = format!("{name}, {scheme:?}");
            assert_eq!((chunked.samples, chunked.degenerate_normals, chunked.projection_failures),
                       (whole.samples, whole.degenerate_normals, whole.projection_failures), "{case}");
            assert!(whole.samples > 16 * mesh.face_count() / 2, "{case}");
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs() + 1e-13; // errors at round-off (1e-16) differ by their round-off
            assert!(close(chunked.geometry_max, whole.geometry_max) && close(chunked.geometry_rms, whole.geometry_rms), "{case}: {chunked:?} {whole:?}");
            assert!(close(chunked.normal_max, whole.normal_max) && close(chunked.normal_rms, whole.normal_rms), "{case}: {chunked:?} {whole:?}");
        }
    }
}
