//! Sharp features: OpenSubdiv's rules checked against formulas written out here, and creased
//! surfaces checked for what a crease promises (one shared curve, corners interpolated, G1
//! everywhere else). The agreement with OpenSubdiv itself is `tests/test_opensubdiv.py`.

use g1cc::mesh::io::read_mesh;
use g1cc::mesh::primitives::grid;
use g1cc::mesh::{Crease, Mesh, MeshError, PolygonMesh};
use g1cc::patches::adjacency::{side_point, PatchAdjacency};
use g1cc::patches::{BuildOptions, Scheme, Surface};
use g1cc::schemes::g1::Strategy;
use g1cc::subdivision::{limit_points, refine, BoundaryInterpolation};

fn data(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/opensubdiv").join(name)
}

/// A 4×4 grid of quads (vertex (i, j) = 5 j + i) creased along its middle row j = 2 with
/// `sharpness`, bumped so that the crease is visible.
fn creased_grid(sharpness: f32) -> Mesh {
    let mut polygons: PolygonMesh = grid(4, 4);
    for (k, p) in polygons.positions.iter_mut().enumerate() {
        p[2] = ((k * 7919) % 13) as f64 / 13.0;
    }
    polygons.features.creases = (0..4).map(|i| Crease { vertices: [10 + i, 11 + i], sharpness }).collect();
    Mesh::new(polygons).unwrap()
}

fn close(a: [f64; 3], b: [f64; 3], tolerance: f64) -> bool {
    (0..3).all(|k| (a[k] - b[k]).abs() <= tolerance)
}

#[test]
fn crease_vertex_and_edge_rules() {
    let mesh = creased_grid(10.0);
    let p = |v: usize| mesh.positions()[v];
    let fine = refine(&mesh, BoundaryInterpolation::EdgeOnly).unwrap();
    // Vertex 12 is inside the crease: (e_a + 6 v + e_b) / 8 along it, whatever its faces do.
    let expected: Vec<f64> = (0..3).map(|k| (p(11)[k] + 6.0 * p(12)[k] + p(13)[k]) / 8.0).collect();
    assert!(close(fine.positions()[12], [expected[0], expected[1], expected[2]], 1e-15));
    // Its limit: (e_a + 4 v + e_b) / 6 over the refined crease neighbours.
    let limit = limit_points(&mesh, BoundaryInterpolation::EdgeOnly).unwrap();
    let expected: Vec<f64> = (0..3).map(|k| (p(11)[k] + 4.0 * p(12)[k] + p(13)[k]) / 6.0).collect();
    assert!(close(limit[12], [expected[0], expected[1], expected[2]], 1e-15));
    // The crease's children are creased, with the same sharpness (infinite stays infinite).
    assert_eq!(fine.features().creases.len(), 8);
    assert!(fine.features().creases.iter().all(|c| c.sharpness == 10.0));
}

#[test]
fn semi_sharp_edges_blend_by_their_sharpness() {
    // Sharpness 0.5: the edge point is halfway between the midpoint and the smooth edge point.
    let (sharp, smooth, half) = (creased_grid(10.0), creased_grid(0.0), creased_grid(0.5));
    let refined = |m: &Mesh| refine(m, BoundaryInterpolation::EdgeOnly).unwrap();
    let (sharp, smooth, half) = (refined(&sharp), refined(&smooth), refined(&half));
    let edge_points = 25..25 + 40; // after the 25 vertex points
    let mut blended_somewhere = false;
    for e in edge_points {
        let expected: Vec<f64> = (0..3).map(|k| 0.5 * sharp.positions()[e][k] + 0.5 * smooth.positions()[e][k]).collect();
        let is_crease = (sharp.positions()[e][2] - smooth.positions()[e][2]).abs() > 1e-12;
        if is_crease {
            blended_somewhere = true;
            assert!(close(half.positions()[e], [expected[0], expected[1], expected[2]], 1e-15), "edge point {e}");
        }
    }
    assert!(blended_somewhere);
    // Sharpness 0.5 is gone after one step.
    assert!(half.features().creases.is_empty());
}

#[test]
fn creased_surfaces_share_the_crease_curve_interpolate_corners_and_are_g1_elsewhere() {
    let (mesh, _) = read_mesh(&data("catmark_cube_creases2.obj"), false).unwrap();
    let size = mesh.positions().iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    for scheme in [Scheme::Acc3, Scheme::G1(Strategy::CS_S)] {
        let surface = Surface::build(&mesh, BuildOptions { scheme, ..Default::default() }).unwrap();
        let features = &surface.preparation().features;
        assert!(features.cut_edges > 0 && features.corners > 0);
        let patches = surface.patches();
        // Across the cut: the two sides of each crease edge of the prepared mesh.
        let prepared = PatchAdjacency::of_quad_mesh(surface.prepared());
        let cut = surface.adjacency();
        let (mut crease_sides, mut gap, mut smooth_angle, mut crease_angle) = (0, 0.0f64, 0.0f64, f64::INFINITY);
        for p in 0..patches.patch_count() {
            for side in 0..4 {
                let Some(q) = prepared.neighbor[p][side].map(|q| q as usize) else { continue };
                for k in 0..=8 {
                    let t = k as f64 / 8.0;
                    let (u, v) = side_point(side, t);
                    let tq = if prepared.reversed[p][side] { 1.0 - t } else { t };
                    let (uq, vq) = side_point(prepared.neighbor_side[p][side] as usize, tq);
                    let (a, b) = (patches.evaluate(p, u, v, 1), patches.evaluate(q, uq, vq, 1));
                    gap = gap.max((0..3).map(|c| (a.p[c] - b.p[c]).abs()).fold(0.0, f64::max));
                    let normal = |d: &g1cc::patches::PointDerivatives| {
                        let n = [d.pu[1] * d.pv[2] - d.pu[2] * d.pv[1], d.pu[2] * d.pv[0] - d.pu[0] * d.pv[2], d.pu[0] * d.pv[1] - d.pu[1] * d.pv[0]];
                        let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
                        [n[0] / l, n[1] / l, n[2] / l]
                    };
                    let (na, nb) = (normal(&a), normal(&b));
                    // atan2 of |na × nb| and na · nb: exact for small angles, where acos is not.
                    let cross = [na[1] * nb[2] - na[2] * nb[1], na[2] * nb[0] - na[0] * nb[2], na[0] * nb[1] - na[1] * nb[0]];
                    let sine = (cross[0] * cross[0] + cross[1] * cross[1] + cross[2] * cross[2]).sqrt();
                    let angle = sine.atan2(na[0] * nb[0] + na[1] * nb[1] + na[2] * nb[2]);
                    if cut.is_boundary(p, side) {
                        crease_sides += usize::from(k == 0);
                        if k > 0 && k < 8 {
                            crease_angle = crease_angle.min(angle);
                        }
                    } else if k > 0 && k < 8 {
                        smooth_angle = smooth_angle.max(angle);
                    }
                }
            }
        }
        assert!(crease_sides >= 2 * features.cut_edges);
        // A crease: the normals differ across it, by a right angle at the cube's edges and less
        // where it rounds the corner whose third edge was only semi-sharp (0.1).
        assert!(crease_angle > 0.3, "smallest angle across a crease {crease_angle}");
        assert!(gap <= 1e-14 * size, "C0 gap {gap}");
        if scheme != Scheme::Acc3 {
            // (ACC3 is only C0 at extraordinary vertices, boundary ones included.)
            assert!(smooth_angle <= 1e-10, "normal angle {smooth_angle} across a smooth edge");
        }
        // The cube's corners with three infinitely sharp edges are sharp: the surface passes
        // through them (3 and 5 share the semi-sharp edge: creases there, not corners).
        for corner in [0usize, 1, 2, 4, 6, 7] {
            let target = mesh.positions()[corner];
            let hit = (0..patches.patch_count()).any(|p| {
                [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)].iter().any(|&(u, v)| close(patches.evaluate(p, u, v, 0).p, target, 1e-14))
            });
            assert!(hit, "cage corner {corner} is interpolated");
        }
    }
}

#[test]
fn bad_features_are_errors_naming_them() {
    let mut polygons: PolygonMesh = grid(2, 2);
    polygons.features.creases = vec![Crease { vertices: [0, 4], sharpness: 1.0 }];
    let error = Mesh::new(polygons.clone()).unwrap_err();
    assert!(matches!(error, MeshError::BadFeature { kind: "crease", index: 0, .. }), "{error}");
    assert!(error.to_string().contains("vertices 0 and 4 are not the ends of an edge"));
    polygons.features.creases = vec![Crease { vertices: [0, 1], sharpness: f32::NAN }];
    assert!(Mesh::new(polygons.clone()).unwrap_err().to_string().contains("sharpness is NaN"));
    polygons.features.creases.clear();
    polygons.features.holes = vec![4];
    assert!(Mesh::new(polygons).unwrap_err().to_string().contains("hole 0: face 4 is out of range"));
}

#[test]
fn crease_steps_bound_the_steps_spent_on_semi_sharp_creases() {
    use g1cc::subdivision::{prepare, MAX_CREASE_STEPS};
    // Sharpness 4.5 needs 5 steps: with k < 5 the crease is left at 4.5 - k and made infinitely
    // sharp (4 edges doubling at each step); 5 or more (up to the clamp) take exactly 5.
    let mesh = creased_grid(4.5);
    for crease_steps in [0, 2, 5, 7, MAX_CREASE_STEPS, usize::MAX] {
        let (prepared, report) = prepare(&mesh, BoundaryInterpolation::EdgeOnly, crease_steps).unwrap();
        assert_eq!(report.steps, crease_steps.min(5), "crease_steps {crease_steps}");
        let made_sharp = if crease_steps < 5 { 4 << crease_steps } else { 0 };
        assert_eq!(report.features.semi_sharp_made_sharp, made_sharp, "crease_steps {crease_steps}");
        assert_eq!(prepared.sharpness().largest_semi_sharpness(), 0.0);
    }
}
