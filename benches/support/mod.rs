//! Timing shared by the benchmarks (no benchmark framework): wall-clock samples after one
//! warm-up run, and their median.

use std::time::Instant;

/// `runs` wall-clock times of `f` in milliseconds, sorted, after one warm-up call (page
/// cache, allocator).
pub fn samples_ms(runs: usize, mut f: impl FnMut()) -> Vec<f64> {
    f();
    let mut ms: Vec<f64> = (0..runs)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    ms.sort_by(f64::total_cmp);
    ms
}

/// The median of sorted samples (the mean of the middle two for an even count).
pub fn median(sorted: &[f64]) -> f64 {
    let n = sorted.len();
    (sorted[(n - 1) / 2] + sorted[n / 2]) / 2.0
}

/// Median of 3 runs after a warm-up, in milliseconds.
#[allow(dead_code)]
pub fn median_ms(f: impl FnMut()) -> f64 {
    median(&samples_ms(3, f))
}
