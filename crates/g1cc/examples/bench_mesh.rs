//! Benchmark of the mesh and subdivision layers (driven by `bench/bench_mesh.py`).
//!
//! `bench_mesh generate N OUT.obj`: writes a jittered N×N-quad torus.
//! `bench_mesh generate-evs N OUT.obj`: a jittered N×N torus with 32 collapsed quads (96 EVs),
//! refined once so that the EVs are isolated (about 4N² quads).
//! `bench_mesh generate-dense N OUT.obj`: a torus with 60% of its N×N quads split into
//! triangles, refined twice (all quads, a third of the vertices EVs before the second step).
//! `bench_mesh write-prepared MESH OUT.obj`: writes MESH prepared for the paper (`prepare`).
//! `bench_mesh read|prepare MESH [REPEATS]`, `bench_mesh refine N [REPEATS]` (one step of the
//! generated N×N torus): times the step (median of REPEATS runs) and
//! prints one JSON line with the seconds, this process's peak resident memory and the size of
//! the step's output arrays.

use std::path::Path;
use std::time::Instant;

use g1cc::mesh::io::{read_mesh, write_polygons};
use g1cc::mesh::primitives::torus;
use g1cc::mesh::Mesh;
use g1cc::subdivision::{prepare, refine, BoundaryInterpolation, DEFAULT_CREASE_STEPS};

mod bench_support;
use bench_support::peak_resident_bytes;

/// Bytes of the arrays that describe a mesh: positions, face offsets, face indices.
fn array_bytes(mesh: &Mesh) -> usize {
    let p = mesh.polygons();
    24 * p.positions.len() + 4 * (p.face_offsets.len() + p.face_vertices.len())
}

/// Median time of `repeats` runs; each result is dropped before the next run starts, so the
/// peak memory is that of one run.
fn median_seconds<T>(repeats: usize, mut step: impl FnMut() -> T) -> (f64, T) {
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..repeats.max(1) {
        drop(last.take());
        let start = Instant::now();
        let result = step();
        times.push(start.elapsed().as_secs_f64());
        last = Some(result);
    }
    times.sort_by(f64::total_cmp);
    (times[times.len() / 2], last.unwrap())
}

/// A jittered n×n-quad torus (every vertex regular).
fn jittered_torus(n: usize) -> g1cc::mesh::PolygonMesh {
    let mut polygons = torus(n, n, 3.0, 1.0);
    for (k, p) in polygons.positions.iter_mut().enumerate() {
        p[2] += 1e-3 * ((k as f64) * 0.618).sin();
    }
    polygons
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let usage = "usage: bench_mesh generate N OUT.obj | bench_mesh read|prepare MESH [REPEATS] | bench_mesh refine N [REPEATS]";
    if args.len() < 3 {
        eprintln!("{usage}");
        std::process::exit(2);
    }
    let repeats = args.get(3).and_then(|r| r.parse().ok()).unwrap_or(3);
    let path = Path::new(&args[2]);
    let load = || read_mesh(path, false).unwrap_or_else(|e| panic!("{e}")).0;
    let (seconds, output) = match args[1].as_str() {
        "generate" => {
            let n: usize = args[2].parse().expect(usage);
            write_polygons(&jittered_torus(n), Path::new(&args[3])).unwrap();
            return;
        }
        "generate-evs" | "generate-dense" => {
            let n: usize = args[2].parse().expect(usage);
            let (polygons, steps) = if args[1] == "generate-evs" {
                (g1cc::mesh::primitives::torus_with_evs(n, n, 3.0, 1.0, 32), 1)
            } else {
                (g1cc::mesh::primitives::torus_with_triangles(n, n, 0.6, 7), 2)
            };
            let mut polygons = polygons;
            for (k, p) in polygons.positions.iter_mut().enumerate() {
                p[2] += 1e-3 * ((k as f64) * 0.618).sin();
            }
            let mut mesh = Mesh::new(polygons).unwrap();
            for _ in 0..steps {
                mesh = refine(&mesh, BoundaryInterpolation::EdgeOnly).unwrap();
            }
            write_polygons(mesh.polygons(), Path::new(&args[3])).unwrap();
            return;
        }
        "write-prepared" => {
            write_polygons(prepare(&load(), BoundaryInterpolation::EdgeOnly, DEFAULT_CREASE_STEPS).unwrap().0.polygons(), Path::new(&args[3])).unwrap();
            return;
        }
        "read" => median_seconds(repeats, load),
        "refine" => {
            let n: usize = args[2].parse().expect(usage);
            let mesh = Mesh::new(jittered_torus(n)).unwrap();
            median_seconds(repeats, || refine(&mesh, BoundaryInterpolation::EdgeOnly).unwrap())
        }
        "prepare" => {
            let mesh = load();
            median_seconds(repeats, || prepare(&mesh, BoundaryInterpolation::EdgeOnly, DEFAULT_CREASE_STEPS).unwrap().0)
        }
        other => panic!("unknown step {other}; {usage}"),
    };
    println!(
        "{{\"step\": \"{}\", \"seconds\": {seconds:.6}, \"peak_bytes\": {}, \"output_array_bytes\": {}, \"faces\": {}}}",
        args[1],
        peak_resident_bytes(),
        array_bytes(&output),
        output.face_count()
    );
}
