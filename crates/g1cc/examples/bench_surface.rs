//! Benchmark of the ACC3 surface (driven by `bench/bench_surface.py`).
//!
//! `bench_surface FACES THREADS [REPEATS]`: on a jittered torus of about FACES quads with EVs,
//! times (median of REPEATS) the ACC3 build, `update` (S applied to moved vertices), evaluation
//! of P, Pu, Pv on a 16×16 grid per patch, tessellation with normals and curvatures (8×8 per
//! patch), and a copy of the control points (the memory-bandwidth floor); prints one JSON line.

use std::time::Instant;

use g1cc::mesh::primitives::torus_with_evs;
use g1cc::mesh::Mesh;
use g1cc::patches::{tessellate, BernsteinBasis, BuildOptions, PointDerivatives, Surface};
use rayon::prelude::*;

fn median(repeats: usize, mut step: impl FnMut()) -> f64 {
    let mut times: Vec<f64> = (0..repeats.max(1))
        .map(|_| {
            let start = Instant::now();
            step();
            start.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

fn peak_resident_bytes() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
        .map_or(0, |kb| kb * 1024)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let faces: usize = args.get(1).and_then(|a| a.parse().ok()).expect("usage: bench_surface FACES THREADS [REPEATS]");
    let threads: usize = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(1);
    let repeats: usize = args.get(3).and_then(|a| a.parse().ok()).unwrap_or(3);
    rayon::ThreadPoolBuilder::new().num_threads(threads).build_global().unwrap();

    let side = (faces as f64).sqrt().round() as usize;
    let mut polygons = torus_with_evs(side, side, 3.0, 1.0, 32);
    for (k, p) in polygons.positions.iter_mut().enumerate() {
        p[2] += 1e-3 * ((k as f64) * 0.618).sin();
    }
    let mesh = Mesh::new(polygons).unwrap();
    let options = BuildOptions::default();

    let mut surface = Surface::build(&mesh, options).unwrap();
    let build = median(repeats, || {
        surface = Surface::build(&mesh, options).unwrap();
    });
    let moved: Vec<[f64; 3]> = mesh.positions().iter().map(|p| [p[0] * 1.01, p[1], p[2] + 0.01]).collect();
    let update = median(repeats, || surface.update(&moved).unwrap());

    let patches = surface.patches();
    let grid = 16;
    let bases: Vec<BernsteinBasis> = (0..grid).map(|a| BernsteinBasis::new(3, a as f64 / (grid - 1) as f64)).collect();
    let mut checksum = 0.0;
    let evaluation = median(repeats, || {
        checksum = (0..patches.patch_count())
            .into_par_iter()
            .with_min_len(64)
            .map_init(
                || vec![PointDerivatives::default(); grid * grid],
                |out, p| {
                    patches.evaluate_grid_with(p, &bases, &bases, 1, out);
                    out.iter().map(|d| d.p[0] + d.pu[1] + d.pv[2]).sum::<f64>()
                },
            )
            .sum();
    });
    let tessellation = median(repeats, || {
        std::hint::black_box(tessellate(patches, 8));
    });
    let points = patches.points().to_vec();
    let copy = median(repeats, || {
        std::hint::black_box(points.clone());
    });
    let evaluated = (patches.patch_count() * grid * grid) as f64;
    println!(
        "{{\"faces\": {}, \"threads\": {threads}, \"build_s\": {build:.6}, \"update_s\": {update:.6}, \
         \"evaluation_s\": {evaluation:.6}, \"evaluation_points_per_s\": {:.0}, \"tessellation_s\": {tessellation:.6}, \
         \"tessellation_points_per_s\": {:.0}, \"copy_s\": {copy:.6}, \"control_point_bytes\": {}, \"peak_bytes\": {}, \"checksum\": {checksum}}}",
        mesh.face_count(),
        evaluated / evaluation,
        (patches.patch_count() * 64) as f64 / tessellation,
        24 * points.len(),
        peak_resident_bytes()
    );
}
