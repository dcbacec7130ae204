//! Stage timings on stderr (`--timings`): the wall time of each stage of a command and the
//! process's peak resident memory when it ends, one line per stage as it finishes. Off by
//! default; measurement only, never part of a result. Stages that run in parallel (the
//! `paper_best` search beside the PE analysis) print on their own lines, so their times
//! overlap.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

static ENABLED: AtomicBool = AtomicBool::new(false);

/// Turns the stage lines on for the rest of the process.
pub fn enable() {
    ENABLED.store(true, Ordering::Relaxed);
}

/// Runs `f`; when timings are on, prints `timing: NAME  S s  peak RSS M MiB` after it.
pub fn stage<T>(name: &str, f: impl FnOnce() -> T) -> T {
    if !ENABLED.load(Ordering::Relaxed) {
        return f();
    }
    let start = Instant::now();
    let out = f();
    let secs = start.elapsed().as_secs_f64();
    match peak_rss_kib() {
        Some(kib) => eprintln!(
            "timing: {name:<28} {secs:>9.3} s   peak RSS {:>7.1} MiB",
            kib as f64 / 1024.0
        ),
        None => eprintln!("timing: {name:<28} {secs:>9.3} s"),
    }
    out
}

/// The process's peak resident set size so far (`VmHWM` of `/proc/self/status`, Linux);
/// `None` where that file is not there.
fn peak_rss_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}
