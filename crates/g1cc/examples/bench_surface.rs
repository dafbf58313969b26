//! Benchmark of the ACC3 surface (driven by `bench/bench_surface.py`).
//!
//! `bench_surface FACES THREADS [REPEATS] [dense]`: on a jittered torus of about FACES quads with 96
//! EVs, refined once so that they are isolated (the paper's precondition), times (median of
//! REPEATS) the ACC3 build, the G1 (CS-S) build, `update` (S applied to moved vertices),
//! evaluation of P, Pu, Pv on a 16×16 grid per patch, tessellation with normals and curvatures
//! (8×8 per patch), and a copy of the control points (the memory-bandwidth floor); prints one
//! JSON line. With a path `MESH.obj` as fourth argument, that mesh is used as it is (it must meet
//! the paper's precondition; FACES is then ignored). With `dense`, the mesh is instead a torus with 60% of its quads split into
//! triangles, refined once (all quads, about a third of the vertices EVs of valence 3 to 8) and
//! prepared by one more step.

use g1cc::mesh::primitives::{torus_with_evs, torus_with_triangles};
use g1cc::mesh::Mesh;
use g1cc::patches::{tessellate, BuildOptions, GridBases, PointDerivatives, Scheme, Surface};
use g1cc::schemes::g1::Strategy;
use g1cc::subdivision::{refine, BoundaryInterpolation};
use rayon::prelude::*;

mod bench_support;
use bench_support::{median, peak_resident_bytes};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let faces: usize = args.get(1).and_then(|a| a.parse().ok()).expect("usage: bench_surface FACES THREADS [REPEATS]");
    let threads: usize = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(1);
    let repeats: usize = args.get(3).and_then(|a| a.parse().ok()).unwrap_or(3);
    rayon::ThreadPoolBuilder::new().num_threads(threads).build_global().unwrap();

    let dense = args.get(4).map(String::as_str) == Some("dense");
    let from_file = args.get(4).map(String::as_str).filter(|a| a.ends_with(".obj")).map(std::path::PathBuf::from);
    let (mut polygons, steps) = if let Some(path) = &from_file {
        (g1cc::mesh::io::read_polygons(path).unwrap().polygons, 0)
    } else if dense {
        // About 4 × 4 × 1.6 faces per quad after two steps.
        let side = ((faces as f64 / 25.6).sqrt()).round() as usize;
        (torus_with_triangles(side, side, 0.6, 7), 2)
    } else {
        let side = ((faces as f64).sqrt() / 2.0).round() as usize;
        (torus_with_evs(side, side, 3.0, 1.0, 32), 1)
    };
    if from_file.is_none() {
        for (k, p) in polygons.positions.iter_mut().enumerate() {
            p[2] += 1e-3 * ((k as f64) * 0.618).sin();
        }
    }
    let mut mesh = Mesh::new(polygons).unwrap();
    let mut ev_fraction = 0.0;
    for step in 0..steps {
        mesh = refine(&mesh, BoundaryInterpolation::EdgeOnly).unwrap();
        if step == 0 {
            ev_fraction = mesh.extraordinary_flags().iter().filter(|&&e| e).count() as f64 / mesh.vertex_count() as f64;
        }
    }
    assert!(g1cc::mesh::precondition::check(&mesh).holds());
    let options = BuildOptions { scheme: Scheme::Acc3, prepare: false, ..Default::default() };
    let g1_options = BuildOptions { scheme: Scheme::G1(Strategy::CS_S), ..options };
    let g1_build = median(repeats, || {
        std::hint::black_box(Surface::build(&mesh, g1_options).unwrap());
    });
    let mut operators = (None, None);
    let acc3_assembly = median(repeats, || operators.0 = Some(g1cc::stencils::assemble_acc3(&mesh).unwrap()));
    let g1_assembly = median(repeats, || operators.1 = Some(g1cc::stencils::assemble_g1(&mesh, Strategy::CS_S, false, true).unwrap()));
    let acc3_apply = median(repeats, || {
        std::hint::black_box(operators.0.as_ref().unwrap().apply(mesh.positions()));
    });
    let g1_apply = median(repeats, || {
        std::hint::black_box(operators.1.as_ref().unwrap().apply(mesh.positions()));
    });

    let mut surface = Surface::build(&mesh, options).unwrap();
    let build = median(repeats, || {
        surface = Surface::build(&mesh, options).unwrap();
    });
    let moved: Vec<[f64; 3]> = mesh.positions().iter().map(|p| [p[0] * 1.01, p[1], p[2] + 0.01]).collect();
    let update = median(repeats, || surface.update(&moved).unwrap());

    let patches = surface.patches();
    let grid = 16;
    let parameters: Vec<f64> = (0..grid).map(|a| a as f64 / (grid - 1) as f64).collect();
    let bases = GridBases::new(parameters.clone(), parameters);
    let mut checksum = 0.0;
    let evaluation = median(repeats, || {
        checksum = (0..patches.patch_count())
            .into_par_iter()
            .with_min_len(64)
            .map_init(
                || vec![PointDerivatives::default(); grid * grid],
                |out, p| {
                    patches.evaluate_grid_with(p, &bases, 1, out);
                    out.iter().map(|d| d.p[0] + d.pu[1] + d.pv[2]).sum::<f64>()
                },
            )
            .sum();
    });
    let tessellation = median(repeats, || {
        std::hint::black_box(tessellate(patches, 8).unwrap());
    });
    let points = patches.points().to_vec();
    let copy = median(repeats, || {
        std::hint::black_box(points.clone());
    });
    let evaluated = (patches.patch_count() * grid * grid) as f64;
    println!(
        "{{\"faces\": {}, \"ev_fraction_before_prepare\": {ev_fraction:.3}, \"threads\": {threads}, \"build_s\": {build:.6}, \"g1_build_s\": {g1_build:.6}, \"acc3_assembly_s\": {acc3_assembly:.6}, \"g1_assembly_s\": {g1_assembly:.6}, \"acc3_apply_s\": {acc3_apply:.6}, \"g1_apply_s\": {g1_apply:.6}, \"update_s\": {update:.6}, \
         \"evaluation_s\": {evaluation:.6}, \"evaluation_points_per_s\": {:.0}, \"tessellation_s\": {tessellation:.6}, \
         \"tessellation_points_per_s\": {:.0}, \"copy_s\": {copy:.6}, \"control_point_bytes\": {}, \"peak_bytes\": {}, \"checksum\": {checksum}}}",
        mesh.face_count(),
        evaluated / evaluation,
        (patches.patch_count() * 64) as f64 / tessellation,
        24 * points.len(),
        peak_resident_bytes()
    );
}
