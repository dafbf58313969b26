//! Measuring helpers shared by the benchmark examples.
#![allow(dead_code)]

use std::time::Instant;

/// This process's peak resident memory (`VmHWM`), in bytes.
pub fn peak_resident_bytes() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
        .map_or(0, |kb| kb * 1024)
}

/// Median time of `repeats` runs of `step`.
pub fn median(repeats: usize, mut step: impl FnMut()) -> f64 {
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

/// Timed runs of a short call add up to at least this many seconds (see [`median_of_enough`]).
pub const MIN_TIMED_SECONDS: f64 = 0.2;
/// The most runs [`median_of_enough`] makes: enough that the shortest calls of the harness
/// (Spot, one point per patch, 57 µs) are timed over [`MIN_TIMED_SECONDS`] too (at 200 runs
/// they took 11 ms, which one slow spell of a shared machine covers).
pub const MAX_RUNS: usize = 5000;

/// Median time of at least `repeats` runs of `step`, and of more, up to [`MAX_RUNS`], until the
/// runs add up to [`MIN_TIMED_SECONDS`]: a call of a fraction of a millisecond timed three
/// times on a shared machine gives a median that moves by 2× between runs. osd_bench's
/// `median_of_enough` follows the same rule.
pub fn median_of_enough(repeats: usize, mut step: impl FnMut()) -> f64 {
    let mut times = Vec::new();
    let mut total = 0.0;
    while times.len() < repeats.max(1) || (total < MIN_TIMED_SECONDS && times.len() < MAX_RUNS) {
        let start = Instant::now();
        step();
        let seconds = start.elapsed().as_secs_f64();
        total += seconds;
        times.push(seconds);
    }
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}
