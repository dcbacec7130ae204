//! `cargo bench --bench certify`: wall-clock time of `pecert::app::certify` on the paper
//! fixture (tree e1,e2,e3, T = 2π, from its network file) and of `check_certificate` on the
//! checked-in certificate, 30 runs each; prints min / median / max in milliseconds.
//! No benchmark framework (no extra dependencies): plain `Instant` timing after one warm-up.

use std::hint::black_box;
use std::path::Path;

use pecert::app::{certify, CertifyArgs};
use pecert::certificate::check_certificate;

const RUNS: usize = 30;

mod support;

fn time(name: &str, mut f: impl FnMut()) {
    let ms = support::samples_ms(RUNS, &mut f);
    let median = support::median(&ms);
    println!(
        "{name:<18} {RUNS} runs: min {:9.3} ms   median {:9.3} ms   max {:9.3} ms",
        ms[0],
        median,
        ms[RUNS - 1]
    );
}

fn main() {
    // `cargo bench` passes `--bench`; nothing to parse.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let args = CertifyArgs {
        network: root.join("fixtures/paper-4-agents/network.toml"),
        ..CertifyArgs::default()
    };
    let cert = root.join("certificates/paper-4-agents.json");
    // Both must succeed, or the timings are of error paths.
    assert!(certify(&args).is_ok(), "certify failed on the fixture");
    assert!(
        check_certificate(&cert).expect("checkable").all_hold(),
        "the checked-in certificate does not hold"
    );
    time("certify", || {
        black_box(certify(black_box(&args)).unwrap());
    });
    time("check_certificate", || {
        black_box(check_certificate(black_box(&cert)).unwrap());
    });
}
