//! Isogeometric analysis on built surfaces: the basis is a partition of unity, reproduces the
//! geometry's coordinates (so linear functions in the plane), is C1 across every edge of a G1
//! surface (and not of an ACC3 one), and the assembled matrices are symmetric, annihilate what
//! they must, and are the same bits for any number of threads. Python checks definiteness and
//! convergence (`tests/test_iga.py`).

mod common;

use g1cc::iga::{assemble, evaluate_function, integrate_against_basis, quadrature_points, Operator};
use g1cc::mesh::io::read_mesh;
use g1cc::mesh::Mesh;
use g1cc::patches::adjacency::side_point;
use g1cc::patches::{BuildOptions, Scheme, Surface};
use g1cc::schemes::g1::Strategy;

fn mesh(name: &str) -> Mesh {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data").join(name);
    read_mesh(&path, false).unwrap().0
}

/// The mesh pressed into the plane of two coordinates (the third set to 0).
fn flattened(mesh: &Mesh, zero: usize) -> Mesh {
    mesh.with_positions(mesh.positions().iter().map(|p| { let mut q = *p; q[zero] = 0.0; q }).collect()).unwrap()
}

fn build(mesh: &Mesh, scheme: Scheme) -> Surface {
    Surface::build(mesh, BuildOptions { scheme, ..BuildOptions::default() }).unwrap()
}

fn g1() -> Scheme {
    Scheme::G1(Strategy::from_name("cs-s", None).unwrap())
}

/// Meshes with interior EVs of valence 3, 5 and 6 (carpets), boundary EVs of valence 4–7, and
/// a closed genus-2 surface.
fn surfaces() -> Vec<(String, Surface)> {
    let mut all = Vec::new();
    for (name, zero) in [("gismo/ev_valence3_carpet.obj", None), ("gismo/ev_valence5_carpet.obj", Some(2)), ("gismo/ev_valence6_carpet.obj", None),
        ("opensubdiv/catmark_xord_boundary.obj", Some(1)), ("gismo/bitorus.obj", None)] {
        let m = mesh(name);
        let m = zero.map_or(m.clone(), |z| flattened(&m, z));
        for scheme in [g1(), Scheme::Acc3] {
            all.push((format!("{name} {}", scheme.name()), build(&m, scheme)));
        }
    }
    all
}

fn pseudo_random(n: usize, seed: usize) -> Vec<f64> {
    (0..n).map(|k| ((k * 7919 + seed * 104729) as f64 * 0.618).sin()).collect()
}

/// Largest jump of the surface gradient of `coefficients`' function across interior patch
/// sides, at `samples` points of each side, relative to the largest gradient seen.
fn gradient_jump(surface: &Surface, coefficients: &[f64], samples: usize) -> f64 {
    let adjacency = surface.adjacency();
    let (mut ids, mut us, mut vs) = (vec![], vec![], vec![]);
    for p in 0..surface.patches().patch_count() {
        for s in 0..4 {
            let Some(q) = adjacency.neighbor[p][s] else { continue };
            let (qs, reversed) = (adjacency.neighbor_side[p][s] as usize, adjacency.reversed[p][s]);
            for k in 1..samples - 1 {
                let t = k as f64 / (samples - 1) as f64;
                let (a, b) = (side_point(s, t), side_point(qs, if reversed { 1.0 - t } else { t }));
                ids.extend([p as i64, q as i64]);
                us.extend([a.0, b.0]);
                vs.extend([a.1, b.1]);
            }
        }
    }
    let values = evaluate_function(surface, coefficients, &ids, &us, &vs).unwrap();
    let largest = values.iter().map(|f| common::distance(f.gradient, [0.0; 3])).fold(0.0, f64::max);
    let jump = values.chunks(2).map(|pair| common::distance(pair[0].gradient, pair[1].gradient)).fold(0.0, f64::max);
    jump / largest
}

#[test]
fn the_g1_basis_is_c1_on_the_surface_and_the_acc3_basis_is_not() {
    for (name, surface) in surfaces() {
        let count = surface.prepared().vertex_count();
        let mut worst = 0.0f64;
        // Random coefficients, and single functions (of an EV's one-ring and the corner of the mesh).
        for seed in 0..3 {
            worst = worst.max(gradient_jump(&surface, &pseudo_random(count, seed), 7));
        }
        for vertex in [0, count / 2, count - 1] {
            let mut e = vec![0.0; count];
            e[vertex] = 1.0;
            worst = worst.max(gradient_jump(&surface, &e, 7));
        }
        if name.ends_with("g1") {
            assert!(worst <= 1e-10, "{name}: gradient jump {worst:e} of the largest gradient");
        } else {
            // ACC3 is C0 only around EVs: the basis is not conforming for fourth-order problems.
            assert!(worst >= 1e-4, "{name}: ACC3 gradient jump only {worst:e}");
        }
    }
}

#[test]
fn the_basis_sums_to_one_and_reproduces_the_coordinates() {
    for (name, surface) in surfaces() {
        let count = surface.prepared().vertex_count();
        let q = quadrature_points(&surface, None, None).unwrap();
        let ids: Vec<i64> = q.patches.iter().map(|&p| p as i64).collect();
        let ones = evaluate_function(&surface, &vec![1.0; count], &ids, &q.u, &q.v).unwrap();
        for f in &ones {
            assert!((f.value - 1.0).abs() <= 1e-13, "{name}: Σφ = {}", f.value);
            assert!(f.gradient.iter().all(|g| g.abs() <= 1e-11), "{name}: ∇Σφ = {:?}", f.gradient);
        }
        // x = Σ x_w φ_w: the geometry is in the span, so is each coordinate function.
        let positions = surface.prepared().positions();
        for c in 0..3 {
            let coordinate: Vec<f64> = positions.iter().map(|p| p[c]).collect();
            let values = evaluate_function(&surface, &coordinate, &ids, &q.u, &q.v).unwrap();
            for (f, x) in values.iter().zip(&q.positions) {
                assert!((f.value - x[c]).abs() <= 1e-12, "{name}: coordinate {c}: {} vs {}", f.value, x[c]);
            }
        }
    }
}

#[test]
fn linear_functions_in_the_plane_have_constant_gradient_and_no_second_derivatives() {
    let carpet = build(&flattened(&mesh("gismo/ev_valence5_carpet.obj"), 2), g1());
    let (a, b, c) = (0.7, -1.3, 0.25);
    let coefficients: Vec<f64> = carpet.prepared().positions().iter().map(|p| a * p[0] + b * p[1] + c).collect();
    let q = quadrature_points(&carpet, None, None).unwrap();
    let ids: Vec<i64> = q.patches.iter().map(|&p| p as i64).collect();
    for f in evaluate_function(&carpet, &coefficients, &ids, &q.u, &q.v).unwrap() {
        assert!(common::distance(f.gradient, [a, b, 0.0]) <= 1e-12, "{:?}", f.gradient);
        assert!(f.hessian.iter().flatten().all(|h| h.abs() <= 1e-10), "{:?}", f.hessian);
        assert!(f.laplacian.abs() <= 1e-10);
    }
    // ∫ |∇(a x + b y)|² = (a² + b²) area; the bilaplacian form vanishes on linear functions.
    let matrices = assemble(&carpet, &Operator::ALL, None, None).unwrap();
    let area: f64 = q.weights.iter().sum();
    let quadratic = |values: &[f64]| -> f64 {
        (0..matrices.size)
            .map(|i| {
                let range = matrices.indptr[i] as usize..matrices.indptr[i + 1] as usize;
                coefficients[i] * range.map(|k| values[k] * coefficients[matrices.indices[k] as usize]).sum::<f64>()
            })
            .sum()
    };
    assert!((quadratic(&matrices.values[1]) - (a * a + b * b) * area).abs() <= 1e-12 * area);
    // Round-off of a form whose entries reach `largest`, on coefficients of norm² `norm2`.
    let largest = matrices.values[2].iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let norm2: f64 = coefficients.iter().map(|c| c * c).sum();
    let bending = quadratic(&matrices.values[2]);
    assert!(bending.abs() <= 1e-13 * largest * norm2, "{bending:e} against {:e}", largest * norm2);
}

#[test]
fn matrices_are_symmetric_sum_to_the_area_and_annihilate_constants() {
    for (name, surface) in surfaces() {
        let m = assemble(&surface, &Operator::ALL, None, None).unwrap();
        let q = quadrature_points(&surface, None, None).unwrap();
        let area: f64 = q.weights.iter().sum();
        let entry = |values: &[f64], i: usize, j: u32| -> f64 {
            let range = m.indptr[i] as usize..m.indptr[i + 1] as usize;
            m.indices[range.clone()].binary_search(&j).map_or(0.0, |k| values[range.start + k])
        };
        for (op, values) in Operator::ALL.iter().zip(&m.values) {
            let scale = values.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            for i in 0..m.size {
                for k in m.indptr[i] as usize..m.indptr[i + 1] as usize {
                    let j = m.indices[k];
                    assert_eq!(values[k], entry(values, j as usize, i as u32), "{name} {op:?}: ({i}, {j}) symmetric to the bit");
                }
                let row_sum: f64 = values[m.indptr[i] as usize..m.indptr[i + 1] as usize].iter().sum();
                if *op != Operator::Mass {
                    assert!(row_sum.abs() <= 1e-12 * scale, "{name} {op:?}: row {i} sums to {row_sum:e}");
                }
            }
        }
        let total: f64 = m.values[0].iter().sum();
        assert!((total - area).abs() <= 1e-13 * area, "{name}: Σ mass {total} vs area {area}");
        // The load of f = 1 is each function's integral: the mass matrix's row sums.
        let ids: Vec<i64> = q.patches.iter().map(|&p| p as i64).collect();
        let load = integrate_against_basis(&surface, &ids, &q.u, &q.v, &q.weights).unwrap();
        for (i, b) in load.iter().enumerate() {
            let row_sum: f64 = m.values[0][m.indptr[i] as usize..m.indptr[i + 1] as usize].iter().sum();
            assert!((b - row_sum).abs() <= 1e-14 * area, "{name}: load {i}");
        }
    }
}

#[test]
fn assembly_is_the_same_bits_for_any_thread_count() {
    let surface = build(&mesh("keenan/spot_quadrangulated.obj"), g1());
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let q = quadrature_points(&surface, None, None).unwrap();
            let ids: Vec<i64> = q.patches.iter().map(|&p| p as i64).collect();
            let load = integrate_against_basis(&surface, &ids, &q.u, &q.v, &q.weights).unwrap();
            (assemble(&surface, &Operator::ALL, None, None).unwrap(), load)
        })
    };
    let one = run(1);
    for threads in [2, 3, 8] {
        assert!(one == run(threads), "{threads} threads differ from one");
    }
}

#[test]
fn bad_queries_are_errors_that_say_what_is_wrong() {
    let surface = build(&mesh("gismo/ev_valence3_carpet.obj"), g1());
    let n = surface.prepared().vertex_count();
    let message = |e: g1cc::iga::IgaError| e.to_string();
    let short = evaluate_function(&surface, &vec![0.0; n - 1], &[0], &[0.5], &[0.5]).unwrap_err();
    assert!(message(short).contains(&format!("{} entries, but the surface has {n}", n - 1)));
    let out = evaluate_function(&surface, &vec![0.0; n], &[0, 99], &[0.5, 0.5], &[0.5, 0.5]).unwrap_err();
    assert!(message(out).starts_with("point 1: patch id 99 is out of range"));
    let nan = evaluate_function(&surface, &vec![0.0; n], &[0], &[f64::NAN], &[0.5]).unwrap_err();
    assert!(message(nan).contains("not in [0, 1]"));
    assert!(assemble(&surface, &[Operator::Mass], Some(0), None).is_err());
    assert!(integrate_against_basis(&surface, &[0], &[0.5], &[0.5], &[]).is_err());
}

#[test]
fn a_domain_integrates_over_its_patches_only() {
    let surface = build(&mesh("gismo/ev_valence5_carpet.obj"), g1());
    let all: Vec<u32> = (0..surface.patches().patch_count() as u32).collect();
    assert_eq!(assemble(&surface, &Operator::ALL, None, Some(&all)).unwrap(), assemble(&surface, &Operator::ALL, None, None).unwrap());
    let half: Vec<u32> = all.iter().copied().filter(|p| p % 2 == 0).collect();
    let q = quadrature_points(&surface, None, Some(&half)).unwrap();
    assert!(q.patches.iter().all(|p| p % 2 == 0));
    let area: f64 = q.weights.iter().sum();
    let m = assemble(&surface, &[Operator::Mass], None, Some(&half)).unwrap();
    assert!((m.values[0].iter().sum::<f64>() - area).abs() <= 1e-14 * area);
    // Functions that vanish on the domain have empty rows; the others keep their patterns.
    let whole = quadrature_points(&surface, None, None).unwrap();
    assert!(area < 0.7 * whole.weights.iter().sum::<f64>());
    let message = |domain: &[u32]| assemble(&surface, &[Operator::Mass], None, Some(domain)).unwrap_err().to_string();
    assert!(message(&[2, 1]).starts_with("domain entry 1: patch 1 does not come after"), "{}", message(&[2, 1]));
    assert!(message(&[0, 0]).starts_with("domain entry 1"));
    assert!(message(&[0, 20]).starts_with("domain entry 1: patch 20 is out of range"));
}
