//! `cargo bench --bench paper_best`: wall-clock time of `paper_best` (search over the 8
//! spanning trees and 2001 windows, then the proof of the winner) on the paper fixture at
//! k = 1 and k = 50, and of one `paper_analysis` (the proof alone) for comparison; 30 runs
//! each after one warm-up, min / median / max in milliseconds. Prints the winners.
//! No benchmark framework (no extra dependencies), like benches/certify.rs.

use std::hint::black_box;
use std::path::Path;

use pecert::bounds::paper_analysis;
use pecert::bounds::paper_best::paper_best;
use pecert::model::{load_network, Decimal, Network};
use pecert::rigor::scalar::point;
use pecert::rigor::window::CumulativeIntegrals;

const RUNS: usize = 30;

mod support;

fn time(name: &str, mut f: impl FnMut()) {
    let ms = support::samples_ms(RUNS, &mut f);
    let median = support::median(&ms);
    println!(
        "{name:<28} {RUNS} runs: min {:9.3} ms   median {:9.3} ms   max {:9.3} ms",
        ms[0],
        median,
        ms[RUNS - 1]
    );
}

fn report(net: &Network, cum: &CumulativeIntegrals) {
    let b = paper_best(net, cum).expect("the fixture has a paper rate");
    let names: Vec<&str> = b
        .tree
        .iter()
        .map(|&e| net.graph.edges[e].name.as_str())
        .collect();
    let r = b.analysis.rate.as_ref().expect("proved");
    println!(
        "k = {}: best tree {} T = {:?} (T/h = {:.3}) rate ∈ [{:e}, {:e}]  μ₁ ∈ [{:e}, {:e}] μ₂ ∈ [{:e}, {:e}]  \
         trees {} windows {} scans {} exhaustive {}",
        net.gain.nearest,
        names.join(","),
        b.window.inf(),
        b.window.inf() / (std::f64::consts::TAU / 2000.0),
        r.rate.inf(),
        r.rate.sup(),
        b.analysis.pe.mu1.enclosure.inf(),
        b.analysis.pe.mu1.enclosure.sup(),
        b.analysis.pe.mu2.enclosure.inf(),
        b.analysis.pe.mu2.enclosure.sup(),
        b.trees_searched,
        b.windows_searched,
        b.scans,
        b.exhaustive
    );
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut net = load_network(&root.join("fixtures/paper-4-agents/network.toml")).unwrap();
    let cum = CumulativeIntegrals::new(&net.signals);
    report(&net, &cum);
    time("paper_best (k = 1)", || {
        black_box(paper_best(black_box(&net), &cum).unwrap());
    });
    time("paper_analysis e1,e2,e3 2π", || {
        black_box(paper_analysis(
            &net,
            &cum,
            &[0, 1, 2],
            point(std::f64::consts::TAU),
        ));
    });
    net.gain = Decimal::exact(50.0);
    report(&net, &cum);
    time("paper_best (k = 50)", || {
        black_box(paper_best(black_box(&net), &cum).unwrap());
    });
    // The same samples as a finite horizon (no periodic mean bound; windows up to 2π).
    let dir = std::env::temp_dir().join(format!("pecert-bench-best-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let fixture = root.join("fixtures/paper-4-agents");
    let toml = std::fs::read_to_string(fixture.join("network.toml")).unwrap();
    std::fs::write(
        dir.join("network.toml"),
        toml.replace("periodic = true", "periodic = false"),
    )
    .unwrap();
    std::fs::copy(fixture.join("weights.csv"), dir.join("weights.csv")).unwrap();
    let net = load_network(&dir.join("network.toml")).unwrap();
    let cum = CumulativeIntegrals::new(&net.signals);
    report(&net, &cum);
    time("paper_best (finite, k = 1)", || {
        black_box(paper_best(black_box(&net), &cum).unwrap());
    });
    let _ = std::fs::remove_dir_all(&dir);
}
