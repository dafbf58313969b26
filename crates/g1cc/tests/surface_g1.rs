//! The G1 surface on meshes: C0 and G1 to round-off across every edge, the EV corner on the
//! limit surface, ACC3 away from EV faces, update, and the precondition error.

mod common;

use common::{continuity, distance, jittered};
use g1cc::mesh::primitives::{cube, torus_with_evs};
use g1cc::mesh::Mesh;
use g1cc::patches::{BuildOptions, Scheme, Surface};
use g1cc::schemes::g1::Strategy;
use g1cc::subdivision::{limit_points, BoundaryInterpolation};



fn g1(strategy: Strategy) -> BuildOptions {
    BuildOptions { scheme: Scheme::G1(strategy), ..Default::default() }
}

/// Largest C0 gap and normal angle across all shared edges.
fn gap_and_angle(surface: &Surface, samples: usize) -> (f64, f64) {
    let (gap, _, angle) = continuity(surface, samples, |_, _| true);
    (gap, angle)
}

fn meshes() -> Vec<Mesh> {
    vec![Mesh::new(jittered(cube(), 0.2)).unwrap(), Mesh::new(jittered(torus_with_evs(12, 10, 3.0, 1.0, 4), 0.05)).unwrap()]
}

#[test]
fn g1_surface_is_g1_across_every_edge_for_every_strategy() {
    for mesh in meshes() {
        for strategy in [Strategy::CS_S, Strategy::CS_AS, Strategy::NCS_S, Strategy::NCS_AS] {
            let surface = Surface::build(&mesh, g1(strategy)).unwrap();
            let (gap, angle) = gap_and_angle(&surface, 17);
            assert!(gap < 1e-13 && angle < 1e-10, "{strategy:?}: gap {gap}, angle {angle}");
        }
        let acc3 = Surface::build(&mesh, BuildOptions { scheme: Scheme::Acc3, prepare: true, ..Default::default() }).unwrap();
        assert!(gap_and_angle(&acc3, 17).1 > 1e-3, "ACC3 of the same mesh is not G1");
    }
}

#[test]
fn ev_corners_are_limit_points_and_other_faces_are_acc3() {
    for mesh in meshes() {
        let surface = Surface::build(&mesh, g1(Strategy::CS_S)).unwrap();
        let prepared = surface.mesh();
        let limit = limit_points(prepared, BoundaryInterpolation::EdgeOnly).unwrap();
        let acc3 = Surface::build(prepared, BuildOptions { scheme: Scheme::Acc3, ..Default::default() }).unwrap();
        let extraordinary = prepared.extraordinary_flags();
        for f in 0..prepared.face_count() {
            let face = prepared.polygons().face(f);
            match face.iter().position(|&v| extraordinary[v as usize]) {
                Some(c) => {
                    assert_eq!(surface.patches().degree(f), 5);
                    let corner = [0, 30, 35, 5][c];
                    assert!(distance(surface.patches().net(f)[corner], limit[face[c] as usize]) < 1e-14);
                }
                None => assert_eq!(surface.patches().net(f), acc3.patches().net(f), "face {f}"),
            }
        }
    }
}

#[test]
fn uniform_quintic_changes_no_point_of_the_surface() {
    for mesh in &meshes() {
        let mixed = Surface::build(mesh, g1(Strategy::CS_S)).unwrap();
        let uniform = Surface::build(mesh, BuildOptions { uniform_quintic: true, ..g1(Strategy::CS_S) }).unwrap();
        assert!(uniform.patches().degrees().iter().all(|&d| d == 5));
        for p in 0..mixed.patches().patch_count() {
            for (u, v) in [(0.1, 0.2), (0.5, 0.5), (0.9, 0.3)] {
                assert!(distance(mixed.patches().evaluate(p, u, v, 0).p, uniform.patches().evaluate(p, u, v, 0).p) < 1e-13);
            }
        }
    }
}

#[test]
fn surfaces_are_identical_with_one_thread_and_with_several() {
    // Large enough that the assembly and the nets are split into many tasks.
    let mesh = Mesh::new(jittered(torus_with_evs(120, 100, 3.0, 1.0, 40), 0.05)).unwrap();
    let build = |threads: usize, options: BuildOptions| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let surface = Surface::build(&mesh, options).unwrap();
            let csr = surface.operator().to_csr();
            (surface.patches().points().to_vec(), csr)
        })
    };
    for options in [BuildOptions { scheme: Scheme::Acc3, ..Default::default() }, g1(Strategy::CS_S), BuildOptions { uniform_quintic: true, ..g1(Strategy::NCS_AS) }] {
        let one = build(1, options);
        assert!(one.0.len() > 100_000);
        assert_eq!(one, build(4, options), "{options:?}");
    }
}

#[test]
fn update_equals_a_fresh_build_and_unprepared_meshes_are_refused() {
    let mesh = &meshes()[1];
    let mut surface = Surface::build(mesh, g1(Strategy::NCS_S)).unwrap();
    let moved: Vec<[f64; 3]> = mesh.positions().iter().map(|p| [p[0] + 0.01 * p[1], p[1], p[2] * 0.9]).collect();
    surface.update(&moved).unwrap();
    let fresh = Surface::build(&mesh.with_positions(moved).unwrap(), g1(Strategy::NCS_S)).unwrap();
    assert_eq!(surface.patches(), fresh.patches());
    let error = Surface::build(mesh, BuildOptions { prepare: false, ..g1(Strategy::CS_S) }).unwrap_err();
    assert!(error.to_string().contains("faces hold two or more extraordinary vertices"), "{error}");
}

#[test]
fn dense_g1_masks_give_the_same_bits_as_their_sparse_entries() {
    let mesh = &meshes()[1];
    let surface = Surface::build(mesh, g1(Strategy::CS_S)).unwrap();
    let (operator, positions) = (surface.operator(), surface.mesh().positions());
    let mut checked = 0;
    for p in (0..operator.patch_count()).filter(|&p| operator.degree(p) == 5) {
        let mut net = vec![[0.0; 3]; 36];
        operator.patch_net_into(p, positions, &mut net);
        let stencil = operator.stencil(p);
        let mut sparse = vec![[0.0; 3]; 36];
        for &(r, slot, w) in &operator.mask(p).entries {
            let q = positions[stencil[slot as usize] as usize];
            for c in 0..3 {
                sparse[r as usize][c] += w * q[c];
            }
        }
        assert_eq!(net, sparse, "patch {p}");
        checked += 1;
    }
    assert!(checked >= 16, "{checked} biquintic patches");
}
