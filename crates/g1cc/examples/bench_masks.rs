//! Cold-cache computation time of the G1 masks (CS-S and NCS-S) for every valence 3..=64, in one
//! fresh process (driven by `bench/bench_surface.py`); prints one JSON line.

use std::time::Instant;

use g1cc::schemes::g1::{g1_stencil_masks, Strategy};

fn main() {
    let start = Instant::now();
    for n in 3..=64 {
        std::hint::black_box(g1_stencil_masks(n, Strategy::CS_S));
    }
    let cs = start.elapsed().as_secs_f64();
    let start = Instant::now();
    for n in 3..=64 {
        std::hint::black_box(g1_stencil_masks(n, Strategy::NCS_S));
    }
    let ncs = start.elapsed().as_secs_f64();
    println!("{{\"valences\": \"3..=64\", \"cs_s_seconds\": {cs:.6}, \"ncs_s_seconds\": {ncs:.6}}}");
}
