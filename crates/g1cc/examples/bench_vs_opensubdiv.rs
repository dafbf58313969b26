//! g1cc side of `bench/bench_vs_opensubdiv.py`, the twin of `bench/opensubdiv/osd_bench.cpp`.
//!
//! `bench_vs_opensubdiv MESH.obj acc3|g1 K REPEATS time|tessellate|memory`: on a mesh that
//! meets the paper's precondition, with `RAYON_NUM_THREADS` threads. `time` prints one JSON line
//! with the medians of REPEATS runs of (1) the build from the arrays in memory (topology +
//! surface) and from a mesh with its topology (surface only), (2) evaluation of P, Pu, Pv on a
//! K×K grid per face, (3) re-evaluation after the vertices move (`update` + evaluation);
//! `tessellate` the same for (4) tessellation, K×K samples per face with exact normals (and
//! Gauss and mean curvature); `memory` builds once and prints the peak resident memory.
//! (2)–(4) run more often than REPEATS when short ([`bench_support::median_of_enough`]).

use g1cc::mesh::Mesh;
use g1cc::patches::evaluation::{self, DerivativeWriter};
use g1cc::patches::{tessellate, BezierPatches, BuildOptions, GridBases, PointDerivatives, Scheme, Surface};
use g1cc::schemes::g1::Strategy;
use rayon::prelude::*;

mod bench_support;
use bench_support::{median, median_of_enough, peak_resident_bytes};

/// The sum of P, Pu, Pv over a K×K grid on every patch of `selection` (every patch when
/// `None`), each grid summed in a buffer that stays in cache (a checksum the optimiser must
/// keep).
fn evaluate_grids(patches: &BezierPatches, selection: Option<&[u32]>, k: usize) -> f64 {
    let parameters: Vec<f64> = (0..k).map(|a| a as f64 / (k - 1) as f64).collect();
    let bases = GridBases::new(parameters.clone(), parameters);
    let count = selection.map_or(patches.patch_count(), <[u32]>::len);
    (0..count)
        .into_par_iter()
        .with_min_len(64)
        .map_init(
            || vec![PointDerivatives::default(); k * k],
            |out, s| {
                patches.evaluate_grid_with(selection.map_or(s, |sel| sel[s] as usize), &bases, 1, out);
                out.iter().map(|d| d.p[0] + d.pu[1] + d.pv[2]).sum::<f64>()
            },
        )
        .sum()
}

/// Every s-th patch, s the smallest stride that keeps K×K grids on them within a million
/// points: the selection of `Surface.evaluate_grid` in bench/python_api_timing.py.
fn grid_selection(patches: &BezierPatches, k: usize) -> Vec<u32> {
    let count = patches.patch_count();
    (0..count as u32).step_by((count * k * k).div_ceil(1_000_000).max(1)).collect()
}

/// What `Surface.evaluate_grid(k, selection, derivatives=1)` runs under the bindings: the
/// library's `evaluate_grids` writing P, Pu, Pv into arrays (allocated once and written again
/// at every run, as Python's `out=` does) on the patches of `selection`. Returns the median
/// seconds and the points.
fn grids_into_arrays(patches: &BezierPatches, selection: &[u32], k: usize, repeats: usize) -> (f64, usize) {
    let n = selection.len() * k * k;
    let mut outputs = [vec![[0.0; 3]; n], vec![[0.0; 3]; n], vec![[0.0; 3]; n]];
    let seconds = median_of_enough(repeats, || {
        let [p, pu, pv] = &mut outputs;
        let writer = DerivativeWriter::<1>::new(vec![&mut p[..], &mut pu[..], &mut pv[..]], n).unwrap();
        evaluation::evaluate_grids(patches, Some(selection), k, &writer).unwrap();
    });
    std::hint::black_box(&outputs);
    (seconds, n)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let usage = "usage: bench_vs_opensubdiv MESH.obj acc3|g1 K REPEATS time|tessellate|memory";
    if args.len() != 6 {
        eprintln!("{usage}");
        std::process::exit(2);
    }
    let polygons = g1cc::mesh::io::read_polygons(std::path::Path::new(&args[1])).unwrap_or_else(|e| panic!("{e}")).polygons;
    let scheme = match args[2].as_str() {
        "acc3" => Scheme::Acc3,
        "g1" => Scheme::G1(Strategy::CS_S),
        other => panic!("unknown scheme {other}; {usage}"),
    };
    let k: usize = args[3].parse().expect(usage);
    let repeats: usize = args[4].parse().expect(usage);
    let options = BuildOptions { scheme, prepare: false, ..Default::default() };
    if args[5] == "memory" {
        let mesh = Mesh::new(polygons).unwrap();
        let surface = Surface::build(&mesh, options).unwrap();
        println!("{{\"patches\": {}, \"peak_bytes\": {}}}", surface.patches().patch_count(), peak_resident_bytes());
        return;
    }
    let mesh = Mesh::new(polygons.clone()).unwrap();
    if args[5] == "tessellate" {
        let surface = Surface::build(&mesh, options).unwrap();
        let tessellation_s = median_of_enough(repeats, || {
            std::hint::black_box(tessellate(surface.patches(), k).unwrap());
        });
        println!("{{\"faces\": {}, \"k\": {k}, \"tessellation_s\": {tessellation_s:.6}}}", mesh.face_count());
        return;
    }
    assert!(g1cc::mesh::precondition::check(&mesh).holds(), "{} does not meet the paper's precondition", args[1]);
    // The arrays are handed over, not copied (OpenSubdiv reads its descriptor in place), so
    // the copies each run consumes are made before the clock starts.
    let mut inputs: Vec<_> = (0..repeats.max(1)).map(|_| polygons.clone()).collect();
    let build_s = median(repeats, || {
        let mesh = Mesh::new(inputs.pop().unwrap()).unwrap();
        std::hint::black_box(Surface::build(&mesh, options).unwrap());
    });
    let mut surface = Surface::build(&mesh, options).unwrap();
    let surface_s = median(repeats, || surface = Surface::build(&mesh, options).unwrap());
    let mut checksum = 0.0;
    let evaluation_s = median_of_enough(repeats, || checksum = evaluate_grids(surface.patches(), None, k));
    let selection = grid_selection(surface.patches(), k);
    let grid_selection_s = median_of_enough(repeats, || checksum += evaluate_grids(surface.patches(), Some(&selection), k));
    let (grid_arrays_s, grid_arrays_points) = grids_into_arrays(surface.patches(), &selection, k, repeats);
    let moved: Vec<[f64; 3]> = mesh.positions().iter().map(|p| [p[0] * 1.01, p[1], p[2]]).collect();
    let reevaluation_s = median_of_enough(repeats, || {
        surface.update(&moved).unwrap();
        checksum += evaluate_grids(surface.patches(), None, k);
    });
    println!(
        "{{\"faces\": {}, \"threads\": {}, \"k\": {k}, \"build_s\": {build_s:.6}, \"surface_s\": {surface_s:.6}, \
         \"evaluation_s\": {evaluation_s:.6}, \"reevaluation_s\": {reevaluation_s:.6}, \
         \"grid_selection_s\": {grid_selection_s:.6}, \"grid_arrays_s\": {grid_arrays_s:.6}, \
         \"grid_arrays_points\": {grid_arrays_points}, \
         \"checksum\": {checksum}}}",
        mesh.face_count(),
        rayon::current_num_threads(),
    );
}
