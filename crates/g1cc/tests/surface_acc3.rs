//! The ACC3 surface: reproduction of bicubic B-splines, continuity across edges, corner points
//! on the limit surface, the smoothing operator, evaluation, elevation, tessellation.

mod common;

use common::{continuity, distance, jittered};
use g1cc::mesh::primitives::{cube, grid, torus, torus_vertex};
use g1cc::mesh::rings::{append_ring_stencil, ev_patch_stencil, regular_grid, RingPosition};
use g1cc::mesh::{FaceId, HalfEdgeId, Mesh, MeshError, PolygonMesh};
use g1cc::schemes::acc3::{bspline_patch_net, bspline_patch_rows};
use g1cc::schemes::frames::corner_to_patch;
use g1cc::stencils::acc3_assembly::acc3_patch_mask;
use g1cc::patches::bezier::PointDerivatives;
use g1cc::patches::differential::curvature;
use g1cc::patches::{tessellate, BuildOptions, Scheme, Surface};
use g1cc::schemes::g1::Strategy;
use g1cc::subdivision::{limit_points, prepare, BoundaryInterpolation, DEFAULT_CREASE_STEPS};



fn build(polygons: PolygonMesh) -> Surface {
    Surface::build(&Mesh::new(polygons).unwrap(), BuildOptions { scheme: Scheme::Acc3, ..Default::default() }).unwrap()
}

/// Pseudo-random parameters in [0, 1], deterministic.
fn parameters(count: usize) -> Vec<(f64, f64)> {
    (0..count).map(|k| (((k as f64 + 0.5) * 0.754877666).fract(), ((k as f64 + 0.5) * 0.569840291).fract())).collect()
}

fn bspline_basis(t: f64) -> [f64; 4] {
    let s = 1.0 - t;
    [s * s * s / 6.0, (3.0 * t * t * t - 6.0 * t * t + 4.0) / 6.0, (-3.0 * t * t * t + 3.0 * t * t + 3.0 * t + 1.0) / 6.0, t * t * t / 6.0]
}

#[test]
fn acc3_on_a_regular_torus_is_the_uniform_bicubic_bspline() {
    let (m, n) = (7, 6);
    let surface = build(jittered(torus(m, n, 3.0, 1.0), 0.1));
    let p = surface.mesh().positions();
    for i in 0..m {
        for j in 0..n {
            let patch = i * n + j;
            for (u, v) in parameters(12) {
                let (bu, bv) = (bspline_basis(u), bspline_basis(v));
                let mut expected = [0.0; 3];
                for a in 0..4 {
                    for b in 0..4 {
                        let q = p[torus_vertex(i + m + a - 1, j + n + b - 1, m, n) as usize];
                        for c in 0..3 {
                            expected[c] += bu[a] * bv[b] * q[c];
                        }
                    }
                }
                let got = surface.patches().evaluate(patch, u, v, 0).p;
                assert!(distance(got, expected) <= 1e-13 * 4.0, "patch {patch} at ({u}, {v})");
            }
        }
    }
}

#[test]
fn acc3_is_c2_across_every_edge_of_a_regular_torus() {
    let (m, n) = (6, 5);
    let surface = build(jittered(torus(m, n, 3.0, 1.0), 0.1));
    let patches = surface.patches();
    for i in 0..m {
        for j in 0..n {
            let (here, right) = (i * n + j, ((i + 1) % m) * n + j);
            for (_, t) in parameters(5) {
                let a = patches.evaluate(here, 1.0, t, 2);
                let b = patches.evaluate(right, 0.0, t, 2);
                for (x, y) in [(a.p, b.p), (a.pu, b.pu), (a.pv, b.pv), (a.puu, b.puu), (a.puv, b.puv), (a.pvv, b.pvv)] {
                    assert!(distance(x, y) < 1e-12, "patches {here} and {right}");
                }
            }
        }
    }
}

fn prepared_spot_like() -> Mesh {
    // A jittered cube prepared once: valence-3 EVs, each isolated.
    let mesh = Mesh::new(jittered(cube(), 0.15)).unwrap();
    prepare(&mesh, BoundaryInterpolation::EdgeOnly, DEFAULT_CREASE_STEPS).unwrap().0
}

#[test]
fn c1_across_regular_edges_and_only_c0_at_extraordinary_vertices() {
    let mesh = prepared_spot_like();
    let surface = Surface::build(&mesh, BuildOptions { scheme: Scheme::Acc3, ..Default::default() }).unwrap();
    let t = mesh.topology();
    let extraordinary = mesh.extraordinary_flags();
    let touches_ev = |p: usize, s: usize| {
        let h = t.face_halfedges(FaceId(p as u32)).nth(s).unwrap();
        extraordinary[t.origin(h).index()] || extraordinary[t.dest(h).index()]
    };
    let (gap, c1, _) = continuity(&surface, 9, |p, s| !touches_ev(p, s));
    assert!(gap < 1e-13 && c1 < 1e-12, "regular edges: gap {gap}, C1 mismatch {c1}");
    let (gap, _, angle) = continuity(&surface, 9, touches_ev);
    assert!(gap < 1e-13, "C0 at EVs: gap {gap}");
    assert!(angle > 1e-3, "ACC3 should have a visible normal jump at EVs, got {angle} rad");
}

#[test]
fn corner_points_are_catmull_clark_limit_points() {
    let boundary_mesh = Mesh::new(jittered(grid(4, 3), 0.2)).unwrap();
    for mesh in [prepared_spot_like(), boundary_mesh] {
        let surface = Surface::build(&mesh, BuildOptions { scheme: Scheme::Acc3, ..Default::default() }).unwrap();
        let limit = limit_points(&mesh, BoundaryInterpolation::EdgeOnly).unwrap();
        for f in 0..mesh.face_count() {
            let net = surface.patches().net(f);
            for (c, &v) in mesh.polygons().face(f).iter().enumerate() {
                let corner = [0, 12, 15, 3][c];
                assert!(distance(net[corner], limit[v as usize]) < 1e-14, "face {f} corner {c}");
            }
        }
    }
}

#[test]
fn boundary_curves_are_the_cubic_bspline_of_the_boundary_polygon() {
    let mesh = Mesh::new(jittered(grid(4, 3), 0.2)).unwrap();
    let surface = Surface::build(&mesh, BuildOptions { scheme: Scheme::Acc3, ..Default::default() }).unwrap();
    let t = mesh.topology();
    let p = mesh.positions();
    for boundary in t.boundary_loops() {
        let ring: Vec<usize> = boundary.iter().map(|&h| t.origin(h).index()).collect();
        let len = ring.len();
        for (k, &h) in boundary.iter().enumerate() {
            let (a, b, c, d) = (ring[(k + len - 1) % len], ring[k], ring[(k + 1) % len], ring[(k + 2) % len]);
            let mix = |w: [f64; 4]| -> [f64; 3] { std::array::from_fn(|x| w[0] * p[a][x] + w[1] * p[b][x] + w[2] * p[c][x] + w[3] * p[d][x]) };
            let expected = [mix([1.0, 4.0, 1.0, 0.0].map(|w| w / 6.0)), mix([0.0, 2.0, 1.0, 0.0].map(|w| w / 3.0)), mix([0.0, 1.0, 2.0, 0.0].map(|w| w / 3.0)), mix([0.0, 1.0, 4.0, 1.0].map(|w| w / 6.0))];
            let f = t.face(h).index();
            let side = t.position_in_face(h);
            let net = surface.patches().net(f);
            let along: [usize; 4] = match side {
                0 => [0, 4, 8, 12],
                1 => [12, 13, 14, 15],
                2 => [15, 11, 7, 3],
                _ => [3, 2, 1, 0],
            };
            for (e, &index) in expected.iter().zip(&along) {
                assert!(distance(*e, net[index]) < 1e-14, "boundary side {side} of face {f}");
            }
        }
    }
}

#[test]
fn smoothing_operator_rows_sum_to_one_and_update_equals_a_fresh_build() {
    let mesh = prepared_spot_like();
    let mut surface = Surface::build(&mesh, BuildOptions { scheme: Scheme::Acc3, ..Default::default() }).unwrap();
    let (indptr, _, data) = surface.operator().to_csr();
    assert_eq!(indptr.len() - 1, 16 * mesh.face_count());
    for r in 0..indptr.len() - 1 {
        let sum: f64 = data[indptr[r] as usize..indptr[r + 1] as usize].iter().sum();
        assert!((sum - 1.0).abs() < 1e-14, "row {r} sums to {sum}");
    }
    let moved: Vec<[f64; 3]> = mesh.positions().iter().enumerate().map(|(k, p)| [p[0] + 0.1 * (k as f64).cos(), p[1], p[2] * 1.1]).collect();
    surface.update(&moved).unwrap();
    let fresh = Surface::build(&mesh.with_positions(moved).unwrap(), BuildOptions { scheme: Scheme::Acc3, ..Default::default() }).unwrap();
    assert_eq!(surface.patches(), fresh.patches());
}

#[test]
fn update_of_a_polygon_cage_follows_the_preparation() {
    let pyramid = PolygonMesh::from_faces(
        vec![[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [1.0, 1.0, 0.0], [-1.0, 1.0, 0.0], [0.2, 0.1, 1.5]],
        &[vec![0u32, 3, 2, 1], vec![0, 1, 4], vec![1, 2, 4], vec![2, 3, 4], vec![3, 0, 4]],
    );
    let cage = Mesh::new(pyramid).unwrap();
    let mut surface = Surface::build(&cage, BuildOptions { scheme: Scheme::Acc3, ..Default::default() }).unwrap();
    assert_eq!(surface.preparation().steps, 1);
    let moved: Vec<[f64; 3]> = cage.positions().iter().map(|p| [p[0] * 2.0, p[1] + 1.0, p[2]]).collect();
    surface.update(&moved).unwrap();
    let fresh = Surface::build(&cage.with_positions(moved).unwrap(), BuildOptions { scheme: Scheme::Acc3, ..Default::default() }).unwrap();
    assert_eq!(surface.patches(), fresh.patches());
    let unprepared = Surface::build(&cage, BuildOptions { scheme: Scheme::Acc3, prepare: false, ..Default::default() }).unwrap_err();
    assert!(unprepared.to_string().contains("4 faces are not quads: 1, 2, 3, 4"), "{unprepared}");
}

#[test]
fn surfaces_transform_with_the_mesh() {
    let mesh = prepared_spot_like();
    let surface = Surface::build(&mesh, BuildOptions { scheme: Scheme::Acc3, ..Default::default() }).unwrap();
    let (c, s) = (0.6f64.cos(), 0.6f64.sin());
    let transform = |p: [f64; 3]| [2.5 * (c * p[0] - s * p[1]) + 1.0, 2.5 * (s * p[0] + c * p[1]) - 3.0, 2.5 * p[2] + 0.5];
    let moved = mesh.with_positions(mesh.positions().iter().map(|&p| transform(p)).collect()).unwrap();
    let other = Surface::build(&moved, BuildOptions { scheme: Scheme::Acc3, ..Default::default() }).unwrap();
    for (a, b) in surface.patches().points().iter().zip(other.patches().points()) {
        assert!(distance(transform(*a), *b) < 1e-13);
    }
}

#[test]
fn a_planar_mesh_gives_planar_patches() {
    let mut polygons = jittered(grid(4, 4), 0.2);
    for p in &mut polygons.positions {
        p[2] = 0.5 * p[0] - 0.25 * p[1] + 1.0;
    }
    let surface = build(polygons);
    for q in surface.patches().points() {
        assert!((q[2] - (0.5 * q[0] - 0.25 * q[1] + 1.0)).abs() < 1e-14);
    }
}

#[test]
fn derivatives_agree_with_finite_differences_and_elevation_changes_nothing() {
    let surface = Surface::build(&prepared_spot_like(), BuildOptions { scheme: Scheme::Acc3, ..Default::default() }).unwrap();
    let patches = surface.patches();
    let elevated = patches.elevated(5);
    let h = 1e-5;
    for p in [0, 7, 19] {
        for (u, v) in parameters(6).into_iter().map(|(u, v)| (0.1 + 0.8 * u, 0.1 + 0.8 * v)) {
            let d = patches.evaluate(p, u, v, 2);
            let at = |u: f64, v: f64| patches.evaluate(p, u, v, 1);
            let fd = |a: [f64; 3], b: [f64; 3]| a.iter().zip(&b).map(|(x, y)| (x - y) / (2.0 * h)).collect::<Vec<_>>();
            let checks = [
                (d.pu, fd(at(u + h, v).p, at(u - h, v).p)),
                (d.pv, fd(at(u, v + h).p, at(u, v - h).p)),
                (d.puu, fd(at(u + h, v).pu, at(u - h, v).pu)),
                (d.puv, fd(at(u, v + h).pu, at(u, v - h).pu)),
                (d.pvv, fd(at(u, v + h).pv, at(u, v - h).pv)),
            ];
            for (exact, approx) in checks {
                for c in 0..3 {
                    assert!((exact[c] - approx[c]).abs() < 1e-6 * (1.0 + exact[c].abs()), "patch {p} ({u}, {v})");
                }
            }
            let e = elevated.evaluate(p, u, v, 2);
            for (x, y) in [(d.p, e.p), (d.pu, e.pu), (d.pv, e.pv), (d.puu, e.puu), (d.puv, e.puv), (d.pvv, e.pvv)] {
                assert!(distance(x, y) < 1e-13, "elevated patch {p}");
            }
            assert!(distance(d.p, e.p) < 1e-14);
        }
    }
}

#[test]
fn curvature_of_a_paraboloid_patch() {
    // The biquadratic net of (x, y, (x² + y²)/2) over [−1, 1]² (x = 2u − 1): 1D Bernstein
    // coefficients of (2t − 1)² are (1, −1, 1). At the centre n = +z and the surface bends towards
    // it: K = 1, H = +1.
    let c = [1.0, -1.0, 1.0];
    let net = (0..3).flat_map(|i| (0..3).map(move |j| [i as f64 - 1.0, j as f64 - 1.0, 0.5 * (c[i] + c[j])])).collect();
    let patch = g1cc::patches::BezierPatches::new(vec![2], net);
    let k = curvature(&patch.evaluate(0, 0.5, 0.5, 2));
    assert!((k.gauss - 1.0).abs() < 1e-14 && (k.mean - 1.0).abs() < 1e-14, "K = {}, H = {}", k.gauss, k.mean);
    assert!((k.k1 - 1.0).abs() < 1e-7 && (k.k2 - 1.0).abs() < 1e-7);
    let t = tessellate(&patch.elevated(3), 3).unwrap();
    assert_eq!((t.positions.len(), t.triangles.len()), (9, 8));
    assert!((t.gauss[4] - 1.0).abs() < 1e-13 && distance(t.normals[4], [0.0, 0.0, 1.0]) < 1e-15, "{:?}", t.normals[4]);
    assert_eq!(t.uv[5], [0.5, 1.0]);
}

#[test]
fn grid_evaluation_equals_pointwise_evaluation() {
    // Same sums in the same order: equal to the bit, for the degrees with kernels of their own
    // (3, 5) and any other, at every order, on whichever path (AVX2 or not) this CPU takes.
    let surface = Surface::build(&prepared_spot_like(), BuildOptions { scheme: Scheme::Acc3, ..Default::default() }).unwrap();
    let (us, vs) = ([0.0, 0.3, 1.0], [0.1, 0.5, 0.7, 0.95, 0.99]);
    for patches in [surface.patches().clone(), surface.patches().elevated(4), surface.patches().elevated(5)] {
        for p in [0, 5, 11] {
            let d = patches.degree(p);
            let bases = g1cc::patches::GridBases::new(us.to_vec(), vs.to_vec());
            for order in 0..=2 {
                let mut grid = vec![PointDerivatives::default(); us.len() * vs.len()];
                patches.evaluate_grid_with(p, &bases, order, &mut grid);
                for (a, &u) in us.iter().enumerate() {
                    for (b, &v) in vs.iter().enumerate() {
                        assert_eq!(grid[a * vs.len() + b], patches.evaluate(p, u, v, order), "degree {d}, patch {p}, order {order}");
                    }
                }
            }
        }
    }
}

#[test]
fn bspline_patches_equal_the_acc3_corner_masks_of_a_regular_face() {
    // The centre face of a 3×3 grid has four regular corners and 16 distinct grid vertices.
    let mesh = Mesh::new(jittered(grid(3, 3), 0.2)).unwrap();
    let topology = mesh.topology();
    let centre = FaceId(4);
    let grid_stencil =
        regular_grid(topology, centre, |c, a, b| corner_to_patch(c, a, b, 3)).expect("the centre face is regular");
    let mut ring_stencil = Vec::new();
    for h in topology.face_halfedges(centre) {
        append_ring_stencil(topology, h, &mut ring_stencil).unwrap();
    }
    let ring_mask = acc3_patch_mask(&[RingPosition::Interior { faces: 4 }; 4]);
    let mut from_rings = [[0.0; 3]; 16];
    for &(r, slot, w) in &ring_mask.entries {
        let q = mesh.positions()[ring_stencil[slot as usize] as usize];
        for c in 0..3 {
            from_rings[r as usize][c] += w * q[c];
        }
    }
    let from_grid = bspline_patch_net(&std::array::from_fn(|k| mesh.positions()[grid_stencil[k] as usize]));
    for k in 0..16 {
        assert!(distance(from_grid[k], from_rings[k]) <= 1e-14, "control point {k}");
    }
    // Masks summing to one, as every ACC3 mask does.
    for row in bspline_patch_rows() {
        assert!((row.iter().sum::<f64>() - 1.0).abs() <= 1e-15);
    }
}

#[test]
fn nets_computed_patch_by_patch_equal_s_applied_to_the_vertices() {
    let mesh = g1cc::subdivision::refine(&prepared_spot_like(), BoundaryInterpolation::EdgeOnly).unwrap();
    let mut surface = Surface::build(&mesh, BuildOptions { scheme: Scheme::Acc3, prepare: false, ..Default::default() }).unwrap();
    assert!(std::ptr::eq(surface.patches().mesh().unwrap(), surface.mesh()), "the patches' mesh is the surface's");
    let operator = surface.operator();
    let bspline = (0..operator.patch_count()).filter(|&p| operator.is_bspline_patch(p)).count();
    assert!(bspline > 0 && bspline < operator.patch_count(), "both kinds of patch: {bspline}");
    let moved: Vec<[f64; 3]> = mesh.positions().iter().map(|p| [p[0] + 0.1 * p[1], p[1], 1.2 * p[2]]).collect();
    surface.update(&moved).unwrap();
    // Before anything asked for all nets, evaluation computes each patch's net on its own
    // (B-spline patches from their grid, the others from their mask).
    let before: Vec<PointDerivatives> =
        (0..surface.patches().patch_count()).map(|p| surface.patches().evaluate(p, 0.3, 0.8, 2)).collect();
    let applied = surface.operator().apply(&moved);
    let stored = surface.patches().points();
    for (k, (a, b)) in stored.iter().zip(&applied).enumerate() {
        assert!(distance(*a, *b) <= 1e-13, "control point {k}");
    }
    for (p, d) in before.iter().enumerate() {
        assert_eq!(*d, surface.patches().evaluate(p, 0.3, 0.8, 2), "patch {p}: the same numbers either way");
    }
}

/// One planar-ish face of `n` vertices (a disk): once refined, a vertex of valence n at its
/// centre, which every patch touches.
fn disk(n: usize) -> PolygonMesh {
    let positions = (0..n)
        .map(|k| {
            let t = std::f64::consts::TAU * k as f64 / n as f64;
            [t.cos(), t.sin(), 0.1 * (3.0 * t).sin()]
        })
        .collect();
    PolygonMesh::new(positions, vec![0, n as u32], (0..n as u32).collect()).unwrap()
}

#[test]
fn around_a_vertex_of_many_faces_the_stencils_share_its_ring_and_stay_linear() {
    // 300 faces around the centre: the 300 patches would hold 300 rings of 601 vertices (180 300
    // indices); shared, the ring is kept once and each patch stores its other corners' rings.
    let n = 300;
    for scheme in [Scheme::Acc3, Scheme::G1(Strategy::CS_S)] {
        let surface = Surface::build(&Mesh::new(disk(n)).unwrap(), BuildOptions { scheme, ..Default::default() }).unwrap();
        let (mesh, operator) = (surface.mesh(), surface.operator());
        let words = operator.stored_stencil_words();
        assert!(words < 32 * operator.patch_count(), "{scheme:?}: {words} stencil indices for {} patches", operator.patch_count());
        // Each spelled-out stencil is the stencil gathered vertex by vertex.
        let topology = mesh.topology();
        let centre = topology.vertices().find(|&v| topology.face_valence(v) == n).unwrap();
        let mut checked = 0;
        for p in 0..operator.patch_count() {
            let corners: Vec<HalfEdgeId> = topology.face_halfedges(FaceId(p as u32)).collect();
            let Some(c) = corners.iter().position(|&h| topology.origin(h) == centre) else { continue };
            let expected = match scheme {
                Scheme::Acc3 => {
                    let mut rings = Vec::new();
                    for &h in &corners {
                        append_ring_stencil(topology, h, &mut rings).unwrap();
                    }
                    rings
                }
                _ => ev_patch_stencil(topology, corners[c]).unwrap(),
            };
            assert_eq!(&*operator.stencil(p), &expected[..], "{scheme:?}, patch {p}");
            checked += 1;
        }
        assert_eq!(checked, n, "{scheme:?}: the patches at the centre");
        // The patches at the centre meet at its limit point.
        let limit = limit_points(mesh, BoundaryInterpolation::EdgeOnly).unwrap()[centre.index()];
        for p in 0..operator.patch_count() {
            for corner in topology.face_halfedges(FaceId(p as u32)).filter(|&h| topology.origin(h) == centre) {
                let c = topology.position_in_face(corner);
                let at = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)][c];
                let point = surface.patches().evaluate(p, at.0, at.1, 0).p;
                assert!(distance(point, limit) < 1e-13, "{scheme:?}, patch {p}: {point:?} against {limit:?}");
            }
        }
    }
}

#[test]
fn a_face_whose_ring_has_more_than_65536_vertices_keeps_every_weight() {
    // 2N + 1 = 66 001 slots around the centre: beyond 16-bit slot numbers.
    let n = 33_000;
    let surface = Surface::build(&Mesh::new(disk(n)).unwrap(), BuildOptions { scheme: Scheme::Acc3, ..Default::default() }).unwrap();
    let mesh = surface.mesh();
    let topology = mesh.topology();
    let centre = topology.vertices().find(|&v| topology.face_valence(v) == n).unwrap();
    let limit = limit_points(mesh, BoundaryInterpolation::EdgeOnly).unwrap()[centre.index()];
    for p in [0, n / 3, n - 1] {
        let corner = topology.face_halfedges(FaceId(p as u32)).position(|h| topology.origin(h) == centre).unwrap();
        let at = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)][corner];
        let point = surface.patches().evaluate(p, at.0, at.1, 0).p;
        assert!(distance(point, limit) < 1e-13, "patch {p}: {point:?} against {limit:?}");
    }
}

#[test]
fn a_face_beyond_the_schemes_ring_size_is_refused_naming_it() {
    let g1 = BuildOptions { scheme: Scheme::G1(Strategy::CS_S), ..Default::default() };
    let limit = g1.scheme.max_faces_around_a_vertex();
    let error = Surface::build(&Mesh::new(disk(limit + 1)).unwrap(), g1).unwrap_err();
    assert!(
        matches!(error, MeshError::UnsupportedFace { face: 0, .. }) && error.to_string().contains(&format!("{} vertices", limit + 1)),
        "{error}"
    );
    // ACC3 takes it.
    assert!(Surface::build(&Mesh::new(disk(limit + 1)).unwrap(), BuildOptions { scheme: Scheme::Acc3, ..Default::default() }).is_ok());
    // A vertex of too many faces (a fan of triangles around the centre of a disk).
    let n = Scheme::Acc3.max_faces_around_a_vertex() + 1;
    let mut positions = vec![[0.0, 0.0, 0.0]];
    positions.extend(disk(n).positions.iter().copied());
    let faces: Vec<[u32; 3]> = (0..n as u32).map(|k| [0, 1 + k, 1 + (k + 1) % n as u32]).collect();
    let fan = Mesh::new(PolygonMesh::from_faces(positions, &faces)).unwrap();
    let error = Surface::build(&fan, BuildOptions { scheme: Scheme::Acc3, ..Default::default() }).unwrap_err();
    assert!(matches!(error, MeshError::UnsupportedVertex { vertex: 0, .. }) && error.to_string().contains(&format!("{n} faces around it")), "{error}");
    // A boundary vertex of too many faces (half a fan): refused by G1 beyond its lower limit,
    // built by ACC3.
    let n = Scheme::G1(Strategy::CS_S).max_faces_around_a_boundary_vertex() + 1;
    let mut positions = vec![[0.0, 0.0, 0.0]];
    positions.extend((0..=n).map(|k| {
        let t = std::f64::consts::PI * k as f64 / n as f64;
        [t.cos(), t.sin(), 0.1 * (3.0 * t).sin()]
    }));
    let faces: Vec<[u32; 3]> = (0..n as u32).map(|k| [0, 1 + k, 2 + k]).collect();
    let half_fan = Mesh::new(PolygonMesh::from_faces(positions, &faces)).unwrap();
    let error = Surface::build(&half_fan, g1).unwrap_err();
    assert!(
        matches!(error, MeshError::UnsupportedVertex { vertex: 0, .. })
            && error.to_string().contains(&format!("{n} faces around it: the g1 scheme builds patches around at most {} faces at a vertex on the boundary", n - 1)),
        "{error}"
    );
    assert!(Surface::build(&half_fan, BuildOptions { scheme: Scheme::Acc3, ..Default::default() }).is_ok());
}
