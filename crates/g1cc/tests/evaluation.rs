//! Evaluation at many points as the public API calls it (`patches::evaluation`): every path —
//! points grouped by patch, scattered, one per patch, grids, any thread count — gives the same
//! bits as evaluating each point alone, and that equals an independent formula: the Bézier
//! net's de Casteljau evaluation (to round-off) and finite differences of positions.

mod common;

use common::distance;
use g1cc::mesh::io::read_mesh;
use g1cc::mesh::primitives::torus_with_evs;
use g1cc::mesh::Mesh;
use g1cc::patches::bezier::{PatchBasis, PointDerivatives};
use g1cc::patches::differential::{curvature, unit_normal};
use g1cc::patches::evaluation::{
    check_points, evaluate_checked_points, evaluate_grids, evaluate_points, CheckedPoints, CurvatureOutputs, CurvatureWriter, DerivativeWriter, NormalWriter, PointError,
    PointWriter, PointsWriter, ShadingWriter,
};
use g1cc::patches::{BezierPatches, BuildOptions, GridBases, Scheme, Surface};
use g1cc::schemes::g1::Strategy;
use g1cc::subdivision::{refine, BoundaryInterpolation};

/// The G1 surface of a mesh of `tests/data`.
fn g1_surface(mesh: &str) -> Surface {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data").join(mesh);
    let mesh = read_mesh(&path, false).unwrap().0;
    Surface::build(&mesh, BuildOptions { scheme: Scheme::G1(Strategy::CS_S), ..Default::default() }).unwrap()
}

/// The G1 surface of Spot (B-spline patches, biquintic patches around 80 EVs).
fn spot() -> Surface {
    g1_surface("keenan/spot_quadrangulated.obj")
}

/// A deterministic pseudo-random sequence in [0, 1).
fn uniform(seed: u64) -> impl FnMut() -> f64 {
    let mut x = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407) | 1;
    move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// (ids, u, v) for the three layouts users call with: a k×k grid per patch in patch order, the
/// same points shuffled, and one random point per patch.
fn layouts(patch_count: usize, k: usize) -> Vec<(&'static str, Vec<u32>, Vec<f64>, Vec<f64>)> {
    let t = |a: usize| a as f64 / (k - 1) as f64;
    let n = patch_count * k * k;
    let ids: Vec<u32> = (0..n).map(|i| (i / (k * k)) as u32).collect();
    let u: Vec<f64> = (0..n).map(|i| t((i / k) % k)).collect();
    let v: Vec<f64> = (0..n).map(|i| t(i % k)).collect();
    let mut order: Vec<usize> = (0..n).collect();
    let mut random = uniform(3);
    for i in (1..n).rev() {
        order.swap(i, (random() * (i + 1) as f64) as usize);
    }
    let shuffled = (order.iter().map(|&i| ids[i]).collect(), order.iter().map(|&i| u[i]).collect(), order.iter().map(|&i| v[i]).collect());
    let one = ((0..patch_count as u32).collect(), (0..patch_count).map(|_| random()).collect(), (0..patch_count).map(|_| random()).collect());
    // A few points on a few patches of a large surface, in no order: each patch is met several
    // times, so their nets are cached, found among the touched patches by search.
    let few: Vec<u32> = (0..6 * k * k).map(|_| (random() * 12.0) as u32 * (patch_count as u32 / 12)).collect();
    let few_u = few.iter().map(|_| random()).collect();
    let few_v = few.iter().map(|_| random()).collect();
    // Runs of one, two and three points on every patch, in patch order: too short for the lanes,
    // long enough to be more than the first point of a run.
    let short: Vec<u32> = (0..patch_count as u32).flat_map(|p| std::iter::repeat_n(p, 1 + p as usize % 3)).collect();
    let short_u = short.iter().map(|_| random()).collect();
    let short_v = short.iter().map(|_| random()).collect();
    vec![
        ("grouped", ids, u, v),
        ("shuffled", shuffled.0, shuffled.1, shuffled.2),
        ("one per patch", one.0, one.1, one.2),
        ("a few patches, scattered", few, few_u, few_v),
        ("short runs", short, short_u, short_v),
    ]
}

fn evaluate_all(patches: &BezierPatches, ids: &[u32], u: &[f64], v: &[f64], order: usize) -> Vec<PointDerivatives> {
    let mut out = vec![PointDerivatives::default(); ids.len()];
    match order {
        0 => evaluate_points(patches, ids, u, v, &PointsWriter::<0>::new(&mut out)),
        1 => evaluate_points(patches, ids, u, v, &PointsWriter::<1>::new(&mut out)),
        _ => evaluate_points(patches, ids, u, v, &PointsWriter::<2>::new(&mut out)),
    }
    .unwrap();
    out
}

/// The G1 surface of Blub refined once (28 416 patches): its vertices and grids (2.5 MB) are
/// more than scattered evaluation reads through without gathering the touched patches' points
/// first.
fn refined_blub() -> Surface {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/keenan/blub_quadrangulated.obj");
    let mesh = refine(&read_mesh(&path, false).unwrap().0, BoundaryInterpolation::default()).unwrap();
    Surface::build(&mesh, BuildOptions { scheme: Scheme::G1(Strategy::CS_S), ..Default::default() }).unwrap()
}

/// A 40×40 torus with 120 collapsed quads (360 EVs), prepared: more than 1 MiB of kept
/// biquintic nets, which lone points fetch ahead (`MIN_BYTES_OF_NETS_FETCHED_AHEAD`).
fn torus_of_many_nets() -> Surface {
    let mesh = Mesh::new(torus_with_evs(40, 40, 3.0, 1.0, 120)).unwrap();
    let surface = Surface::build(&mesh, BuildOptions { scheme: Scheme::G1(Strategy::CS_S), ..Default::default() }).unwrap();
    let patches = surface.patches();
    let biquintic = (0..patches.patch_count()).filter(|&p| patches.degree(p) == 5).count();
    assert!(biquintic * 36 * 24 > 1 << 20, "{biquintic} biquintic patches: under 1 MiB of nets");
    surface
}

#[test]
fn every_layout_and_thread_count_gives_the_bits_of_one_point_at_a_time() {
    // Spot is read through its kept grids and nets, refined Blub through gathered copies of
    // the touched patches' points (2×2 points a patch: enough, 113 664, for the threads to
    // mark the touched patches in parallel), the torus of many nets through its kept grids
    // and nets with each lone point's net fetched ahead.
    for (surface, k) in [(spot(), 5), (refined_blub(), 2), (torus_of_many_nets(), 2)] {
        every_layout_gives_the_bits_of_one_point_at_a_time(surface.patches(), k);
    }
}

fn every_layout_gives_the_bits_of_one_point_at_a_time(patches: &BezierPatches, k: usize) {
    for (name, ids, u, v) in layouts(patches.patch_count(), k) {
        for order in 0..=2 {
            let alone: Vec<PointDerivatives> = (0..ids.len()).map(|i| patches.evaluate(ids[i] as usize, u[i], v[i], order)).collect();
            for threads in [1, 4] {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
                let together = pool.install(|| evaluate_all(patches, &ids, &u, &v, order));
                assert!(together == alone, "{name}, order {order}, {threads} threads");
            }
            // From outside any pool, as Python calls: the caller's thread takes tasks beside the
            // global pool's threads (`run_tasks`), which rayon's own scheduling never does.
            assert!(evaluate_all(patches, &ids, &u, &v, order) == alone, "{name}, order {order}, from outside the pool");
        }
    }
}

/// The G1 surface of an open carpet around a valence-5 vertex: biquintic patches, and bicubic
/// boundary patches with masks (and kept nets) of their own; no B-spline patch.
fn carpet() -> Surface {
    g1_surface("gismo/ev_valence5_carpet.obj")
}

#[test]
fn lone_points_read_from_the_kept_grids_and_nets_have_the_bits_of_one_point_at_a_time() {
    // Shuffled points make the surface keep its grids and irregular nets; then one point per
    // patch, and runs of one to three points, read each patch's points from them (the grid of
    // a B-spline patch, the kept net of a bicubic boundary or biquintic patch), at every order.
    for (name, surface) in [("carpet", carpet()), ("spot", spot())] {
        let patches = surface.patches();
        let bases: Vec<PatchBasis> = (0..patches.patch_count()).map(|p| patches.evaluation_basis(p)).collect();
        // Between them, every kind of patch a lone point can meet.
        let kinds = if name == "carpet" { [PatchBasis::Bernstein(3), PatchBasis::Bernstein(5)] } else { [PatchBasis::CubicBSpline, PatchBasis::Bernstein(5)] };
        assert!(kinds.iter().all(|kind| bases.contains(kind)), "{name} has patches of each kind {kinds:?}: {bases:?}");
        let all = layouts(patches.patch_count(), 3);
        let layout = |name: &str| all.iter().find(|(layout, ..)| *layout == name).unwrap();
        let (_, ids, u, v) = layout("shuffled");
        evaluate_all(patches, ids, u, v, 0);
        assert_eq!(layout("one per patch").1.len(), patches.patch_count(), "one point per patch");
        for (layout, ids, u, v) in [layout("one per patch"), layout("short runs")] {
            for order in 0..=2 {
                let alone: Vec<PointDerivatives> = (0..ids.len()).map(|i| patches.evaluate(ids[i] as usize, u[i], v[i], order)).collect();
                assert!(evaluate_all(patches, ids, u, v, order) == alone, "{name}, {layout}, order {order}");
            }
        }
    }
}

#[test]
fn the_cached_irregular_nets_and_grids_change_no_bit() {
    // Scattered points over the whole surface make it keep its grids and biquintic nets; the
    // values are those of a surface that never did, and after `update` those of the new
    // vertices.
    let mut surface = spot();
    let fresh = surface.clone();
    let (_, ids, u, v) = layouts(surface.patches().patch_count(), 3).swap_remove(1);
    let first = evaluate_all(surface.patches(), &ids, &u, &v, 2);
    let alone: Vec<PointDerivatives> = (0..ids.len()).map(|i| fresh.patches().evaluate(ids[i] as usize, u[i], v[i], 2)).collect();
    assert!(first == alone);
    let moved: Vec<[f64; 3]> = surface.mesh().positions().iter().map(|p| [p[0] + 0.3 * p[2], 1.1 * p[1], p[2]]).collect();
    surface.update(&moved).unwrap();
    let mut rebuilt = fresh.clone();
    rebuilt.update(&moved).unwrap();
    let after = evaluate_all(surface.patches(), &ids, &u, &v, 2);
    let expected: Vec<PointDerivatives> = (0..ids.len()).map(|i| rebuilt.patches().evaluate(ids[i] as usize, u[i], v[i], 2)).collect();
    assert!(after == expected, "after update");
}

/// de Casteljau's algorithm on a net (independent of the Bernstein code), for positions.
fn de_casteljau(net: &[[f64; 3]], d: usize, u: f64, v: f64) -> [f64; 3] {
    let lerp = |a: [f64; 3], b: [f64; 3], t: f64| [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2])];
    let reduce = |mut points: Vec<[f64; 3]>, t: f64| {
        while points.len() > 1 {
            points = points.windows(2).map(|w| lerp(w[0], w[1], t)).collect();
        }
        points[0]
    };
    let rows: Vec<[f64; 3]> = (0..=d).map(|i| reduce(net[i * (d + 1)..(i + 1) * (d + 1)].to_vec(), v)).collect();
    reduce(rows, u)
}

#[test]
fn points_equal_de_casteljau_on_the_nets_and_derivatives_equal_finite_differences() {
    let surface = spot();
    let patches = surface.patches();
    let scale = 1.0; // Spot fits in a unit box.
    let mut random = uniform(11);
    for p in (0..patches.patch_count()).step_by(7) {
        let (u, v) = (0.05 + 0.9 * random(), 0.05 + 0.9 * random());
        let d = patches.evaluate(p, u, v, 2);
        // Positions: the patch's Bézier net (B-spline patches are evaluated from their grid).
        let reference = de_casteljau(patches.net(p), patches.degree(p), u, v);
        assert!(distance(d.p, reference) <= 1e-14 * scale, "patch {p}: {:?} vs {reference:?}", d.p);
        // Derivatives: central differences of positions (error O(h²) plus round-off / h).
        let h = 1e-4;
        let at = |u: f64, v: f64| patches.evaluate(p, u, v, 0).p;
        let difference = |a: [f64; 3], b: [f64; 3], step: f64| [(a[0] - b[0]) / step, (a[1] - b[1]) / step, (a[2] - b[2]) / step];
        assert!(distance(d.pu, difference(at(u + h, v), at(u - h, v), 2.0 * h)) <= 1e-6, "patch {p}: Pu");
        assert!(distance(d.pv, difference(at(u, v + h), at(u, v - h), 2.0 * h)) <= 1e-6, "patch {p}: Pv");
        let first = |u: f64, v: f64| patches.evaluate(p, u, v, 1);
        assert!(distance(d.puu, difference(first(u + h, v).pu, first(u - h, v).pu, 2.0 * h)) <= 1e-5, "patch {p}: Puu");
        assert!(distance(d.puv, difference(first(u, v + h).pu, first(u, v - h).pu, 2.0 * h)) <= 1e-5, "patch {p}: Puv");
        assert!(distance(d.pvv, difference(first(u, v + h).pv, first(u, v - h).pv, 2.0 * h)) <= 1e-5, "patch {p}: Pvv");
    }
}

#[test]
fn writers_store_what_their_quantity_is_at_each_index() {
    // Every layout: runs of nine points on a patch go through the four-point kernels as two
    // groups of lanes, which the normal and curvature writers take together as eight points, and
    // one point alone; runs of 36 as four pairs of groups and a ninth group left alone.
    let surface = spot();
    let patches = surface.patches();
    for (layout, ids, u, v) in [3, 6].into_iter().flat_map(|k| layouts(patches.patch_count(), k)) {
        let n = ids.len();
        let alone: Vec<PointDerivatives> = (0..n).map(|i| patches.evaluate(ids[i] as usize, u[i], v[i], 2)).collect();
        let mut columns: Vec<Vec<[f64; 3]>> = (0..6).map(|_| vec![[f64::NAN; 3]; n]).collect();
        let outputs: Vec<&mut [[f64; 3]]> = columns.iter_mut().map(|c| c.as_mut_slice()).collect();
        evaluate_points(patches, &ids, &u, &v, &DerivativeWriter::<2>::new(outputs, n).unwrap()).unwrap();
        for i in 0..n {
            let d = &alone[i];
            assert_eq!([columns[0][i], columns[1][i], columns[2][i], columns[3][i], columns[4][i], columns[5][i]], [d.p, d.pu, d.pv, d.puu, d.puv, d.pvv], "{layout}");
        }
        let mut normals = vec![[f64::NAN; 3]; n];
        evaluate_points(patches, &ids, &u, &v, &NormalWriter::new(&mut normals, n).unwrap()).unwrap();
        let (mut g, mut h, mut k1, mut k2) = (vec![f64::NAN; n], vec![f64::NAN; n], vec![f64::NAN; n], vec![f64::NAN; n]);
        let (mut d1, mut d2) = (vec![[f64::NAN; 3]; n], vec![[f64::NAN; 3]; n]);
        let outputs = CurvatureOutputs { gauss: &mut g, mean: &mut h, k1: &mut k1, k2: &mut k2, direction1: &mut d1, direction2: &mut d2 };
        evaluate_points(patches, &ids, &u, &v, &CurvatureWriter::new(outputs, n).unwrap()).unwrap();
        for i in 0..n {
            assert_eq!(normals[i], unit_normal(&alone[i]), "{layout}");
            let c = curvature(&alone[i]);
            assert_eq!((g[i], h[i], k1[i], k2[i], d1[i], d2[i]), (c.gauss, c.mean, c.k1, c.k2, c.direction1, c.direction2), "{layout}, point {i}");
        }
    }
}

/// Evaluates the checked query in parts of `part` points, each through `whole.part`, as the
/// Python calls do between their checks for Ctrl-C.
fn evaluate_in_parts<W: PointWriter>(patches: &BezierPatches, checked: &CheckedPoints<'_, u32>, part: usize, whole: &W) {
    for start in (0..checked.len()).step_by(part) {
        let end = checked.len().min(start + part);
        evaluate_checked_points(patches, checked.part(start..end).unwrap(), &whole.part(start, end - start).unwrap()).unwrap();
    }
}

#[test]
fn the_parts_of_every_writer_write_their_own_entries_of_the_whole() {
    // Shuffled points on Spot in parts of 1 000 give the bits of one call, for every writer
    // (lone points gathered into lanes too: the parts' lanes index their own entries).
    let surface = spot();
    let patches = surface.patches();
    let (_, ids, u, v) = layouts(patches.patch_count(), 3).swap_remove(1);
    let n = ids.len();
    let checked = check_points(patches.patch_count(), &ids, &u, &v).unwrap();
    let alone: Vec<PointDerivatives> = (0..n).map(|i| patches.evaluate(ids[i] as usize, u[i], v[i], 2)).collect();
    let mut columns: Vec<Vec<[f64; 3]>> = (0..6).map(|_| vec![[f64::NAN; 3]; n]).collect();
    let writer = DerivativeWriter::<2>::new(columns.iter_mut().map(|c| c.as_mut_slice()).collect(), n).unwrap();
    evaluate_in_parts(patches, &checked, 1000, &writer);
    assert!(writer.part(n - 10, 11).is_none() && writer.part(usize::MAX, 2).is_none() && writer.part(n, 0).is_some());
    drop(writer);
    let mut normals = vec![[f64::NAN; 3]; n];
    let writer = NormalWriter::new(&mut normals, n).unwrap();
    evaluate_in_parts(patches, &checked, 1000, &writer);
    assert!(writer.part(1, n).is_none());
    drop(writer);
    let (mut g, mut h, mut k1, mut k2) = (vec![f64::NAN; n], vec![f64::NAN; n], vec![f64::NAN; n], vec![f64::NAN; n]);
    let (mut d1, mut d2) = (vec![[f64::NAN; 3]; n], vec![[f64::NAN; 3]; n]);
    let outputs = CurvatureOutputs { gauss: &mut g, mean: &mut h, k1: &mut k1, k2: &mut k2, direction1: &mut d1, direction2: &mut d2 };
    let writer = CurvatureWriter::new(outputs, n).unwrap();
    evaluate_in_parts(patches, &checked, 1000, &writer);
    assert!(writer.part(n, 1).is_none());
    drop(writer);
    let (mut positions, mut shading_normals, mut gauss, mut mean) = (vec![[f32::NAN; 3]; n], vec![[f32::NAN; 3]; n], vec![f32::NAN; n], vec![f32::NAN; n]);
    let writer = ShadingWriter::with_curvature(&mut positions, &mut shading_normals, &mut gauss, &mut mean, n).unwrap();
    evaluate_in_parts(patches, &checked, 1000, &writer);
    drop(writer);
    let mut points = vec![PointDerivatives::default(); n];
    evaluate_in_parts(patches, &checked, 1000, &PointsWriter::<1>::new(&mut points));
    for (i, d) in alone.iter().enumerate() {
        assert_eq!([columns[0][i], columns[1][i], columns[2][i], columns[3][i], columns[4][i], columns[5][i]], [d.p, d.pu, d.pv, d.puu, d.puv, d.pvv], "point {i}");
        assert_eq!(normals[i], unit_normal(d), "point {i}");
        let c = curvature(d);
        assert_eq!((g[i], h[i], k1[i], k2[i], d1[i], d2[i]), (c.gauss, c.mean, c.k1, c.k2, c.direction1, c.direction2), "point {i}");
        assert_eq!((positions[i], shading_normals[i]), (d.p.map(|x| x as f32), unit_normal(d).map(|x| x as f32)), "point {i}");
        assert_eq!((gauss[i], mean[i]), (c.gauss as f32, c.mean as f32), "point {i}");
        assert!(points[i].p == d.p && points[i].pu == d.pu && points[i].pv == d.pv, "point {i}");
    }
    // Zero normals counted by the parts are the whole's count: a cube with every vertex in one
    // place has no normal anywhere.
    let mut collapsed = g1cc::mesh::primitives::cube();
    collapsed.positions.iter_mut().for_each(|p| *p = [0.0; 3]);
    let collapsed = Surface::build(&g1cc::mesh::Mesh::new(collapsed).unwrap(), BuildOptions { scheme: Scheme::Acc3, ..Default::default() }).unwrap();
    let count = collapsed.patches().patch_count();
    let (ids, u): (Vec<u32>, Vec<f64>) = (0..count as u32).map(|p| (p, 0.5)).unzip();
    let checked = check_points(count, &ids, &u, &u).unwrap();
    let mut normals = vec![[f64::NAN; 3]; count];
    let writer = NormalWriter::new(&mut normals, count).unwrap();
    evaluate_in_parts(collapsed.patches(), &checked, 4, &writer);
    assert_eq!(writer.vanished(), count);
    let (mut positions, mut shading_normals) = (vec![[0.0f64; 3]; count], vec![[0.0f64; 3]; count]);
    let writer = ShadingWriter::new(&mut positions, &mut shading_normals, count).unwrap();
    evaluate_in_parts(collapsed.patches(), &checked, 4, &writer);
    assert_eq!(writer.vanished(), count);
}

#[test]
fn grids_equal_their_points_on_a_selection_and_on_every_patch() {
    let surface = spot();
    let patches = surface.patches();
    let k = 4;
    let selection: Vec<u32> = (0..patches.patch_count() as u32).rev().step_by(5).collect();
    let t = |a: usize| a as f64 / (k - 1) as f64;
    for chosen in [Some(selection.as_slice()), None] {
        let list: Vec<u32> = chosen.map_or_else(|| (0..patches.patch_count() as u32).collect(), <[u32]>::to_vec);
        let mut grid = vec![PointDerivatives::default(); list.len() * k * k];
        evaluate_grids(patches, chosen, k, &PointsWriter::<2>::new(&mut grid)).unwrap();
        for (s, &p) in list.iter().enumerate() {
            for a in 0..k {
                for b in 0..k {
                    assert_eq!(grid[(s * k + a) * k + b], patches.evaluate(p as usize, t(a), t(b), 2), "patch {p} ({a}, {b})");
                }
            }
        }
    }
    // One patch's grid through the single-patch entry point, with distinct parameters along u and v.
    let bases = GridBases::new(vec![0.0, 0.25, 1.0], vec![0.5, 0.75]);
    let mut out = vec![PointDerivatives::default(); 6];
    patches.evaluate_grid_with(17, &bases, 1, &mut out);
    assert_eq!(out[2 * 2 + 1], patches.evaluate(17, 1.0, 0.75, 1));
}

#[test]
fn bad_queries_are_errors_that_name_the_point_and_write_nothing() {
    let surface = spot();
    let patches = surface.patches();
    let count = patches.patch_count();
    let mut out = vec![PointDerivatives::default(); 3];
    let writer = PointsWriter::<0>::new(&mut out);
    let ids: [i64; 3] = [0, count as i64, 1];
    assert_eq!(
        evaluate_points(patches, &ids, &[0.5; 3], &[0.5; 3], &writer),
        Err(PointError::PatchOutOfRange { index: 1, patch: count as i128, patch_count: count })
    );
    assert_eq!(evaluate_points(patches, &[0i64, -1, 0], &[0.5; 3], &[0.5; 3], &writer).unwrap_err().to_string(), format!("point 1: patch id -1 is out of range (the surface has {count} patches)"));
    let nan = evaluate_points(patches, &[0u32; 3], &[0.5, 0.5, f64::NAN], &[0.5; 3], &writer).unwrap_err();
    assert!(matches!(nan, PointError::ParameterOutOfRange { index: 2, .. }), "{nan}");
    assert!(matches!(evaluate_points(patches, &[0u32; 3], &[0.5; 3], &[1.5, 0.5, 0.5], &writer), Err(PointError::ParameterOutOfRange { index: 0, value: 1.5 })));
    assert!(matches!(evaluate_points(patches, &[0u32; 2], &[0.5; 3], &[0.5; 3], &writer), Err(PointError::LengthMismatch { .. })));
    // Far into a long query (past the first block the check takes at once, 2^15 points), the
    // first bad point of several is the one named.
    let n = 100_000;
    let (mut ids, mut u) = (vec![1i64; n], vec![0.25; n]);
    (ids[70_000], u[40_000], u[90_000]) = (-7, f64::INFINITY, -0.5);
    let mut long_out = vec![PointDerivatives::default(); n];
    let long_writer = PointsWriter::<0>::new(&mut long_out);
    assert_eq!(evaluate_points(patches, &ids, &u, &vec![1.0; n], &long_writer), Err(PointError::ParameterOutOfRange { index: 40_000, value: f64::INFINITY }));
    u[40_000] = 0.0;
    assert_eq!(evaluate_points(patches, &ids, &u, &vec![-0.0; n], &long_writer), Err(PointError::PatchOutOfRange { index: 70_000, patch: -7, patch_count: count }));
    drop(long_writer);
    assert!(long_out.iter().all(|d| *d == PointDerivatives::default()), "nothing written");
    assert!(matches!(evaluate_grids(patches, Some(&[count as u32]), 2, &writer), Err(PointError::PatchOutOfRange { .. })));
    assert!(matches!(evaluate_grids(patches, None, 0, &writer), Err(PointError::EmptyGrid { .. })));
    drop(writer);
    assert!(out.iter().all(|d| *d == PointDerivatives::default()), "nothing written");
    // Output arrays that do not match the order asked for are an error, not a panic.
    let mut positions = vec![[0.0; 3]; 3];
    assert_eq!(
        DerivativeWriter::<1>::new(vec![&mut positions[..]], 3).err(),
        Some(PointError::OutputCount { order: 1, got: 1, expected: 3 })
    );
}

#[test]
fn a_checked_query_evaluated_in_parts_gives_the_bits_of_the_whole() {
    let surface = spot();
    let patches = surface.patches();
    let (_, ids, u, v) = layouts(patches.patch_count(), 3).swap_remove(1);
    let whole = evaluate_all(patches, &ids, &u, &v, 1);
    let checked = check_points(patches.patch_count(), &ids, &u, &v).unwrap();
    let mut parts = vec![PointDerivatives::default(); ids.len()];
    for start in (0..ids.len()).step_by(1000) {
        let end = ids.len().min(start + 1000);
        evaluate_checked_points(patches, checked.part(start..end).unwrap(), &PointsWriter::<1>::new(&mut parts[start..end])).unwrap();
    }
    assert!(parts == whole);
    assert!(checked.part(0..ids.len() + 1).is_none(), "a part beyond the query");
    let other = Surface::build(&g1cc::mesh::Mesh::new(g1cc::mesh::primitives::cube()).unwrap(), BuildOptions { scheme: Scheme::Acc3, ..Default::default() }).unwrap();
    let mut out = vec![PointDerivatives::default(); 1];
    assert!(matches!(
        evaluate_checked_points(other.patches(), checked.part(0..1).unwrap(), &PointsWriter::<0>::new(&mut out)),
        Err(PointError::PatchCountChanged { .. })
    ));
}
