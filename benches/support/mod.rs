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

/// Interleaved timing of two computations (`a`, `b`, `a`, `b`, … after one warm-up of each),
/// `pairs` times: the median of each side in milliseconds and the median of the per-pair ratios
/// `b / a`. The two runs of a pair are back to back, so slow spells of a shared machine fall on
/// both sides of a ratio rather than on one median.
#[allow(dead_code)]
pub fn paired_ms(pairs: usize, mut a: impl FnMut(), mut b: impl FnMut()) -> (f64, f64, f64) {
    a();
    b();
    let time = |f: &mut dyn FnMut()| {
        let t = Instant::now();
        f();
        t.elapsed().as_secs_f64() * 1e3
    };
    let (mut ta, mut tb, mut ratio) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..pairs {
        let x = time(&mut a);
        let y = time(&mut b);
        ta.push(x);
        tb.push(y);
        ratio.push(y / x);
    }
    for v in [&mut ta, &mut tb, &mut ratio] {
        v.sort_by(f64::total_cmp);
    }
    (median(&ta), median(&tb), median(&ratio))
}

/// Median of 3 runs after a warm-up, in milliseconds.
#[allow(dead_code)]
pub fn median_ms(f: impl FnMut()) -> f64 {
    median(&samples_ms(3, f))
}

/// The network files named on the command line (arguments ending in `.toml`), else the paper
/// fixture.
#[allow(dead_code)]
pub fn network_args() -> Vec<std::path::PathBuf> {
    let mut paths: Vec<std::path::PathBuf> = std::env::args()
        .skip(1)
        .filter(|a| a.ends_with(".toml"))
        .map(std::path::PathBuf::from)
        .collect();
    if paths.is_empty() {
        paths.push(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("fixtures/paper-4-agents/network.toml"),
        );
    }
    paths
}

/// The network's own `[certify]` tree and window, else the default tree and the whole
/// horizon (the period for periodic signals).
#[allow(dead_code)]
pub fn tree_and_window(net: &pecert::model::Network) -> (Vec<usize>, inari::Interval) {
    let tree = match &net.certify.tree {
        Some(names) => names
            .iter()
            .map(|n| net.graph.edges.iter().position(|e| &e.name == n).unwrap())
            .collect(),
        None => pecert::bounds::choice::default_tree(net),
    };
    let window = match net.certify.window {
        Some(w) => w.enclosure,
        None => {
            pecert::rigor::scalar::point(net.signals.end.nearest - net.signals.times[0].nearest)
        }
    };
    (tree, window)
}
