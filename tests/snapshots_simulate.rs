//! Snapshots of what `pecert simulate` prints for every fixture, as text and as JSON. Both come
//! from the binary, run in a fresh folder with relative `--plot`/`--csv` names, so nothing in
//! them depends on where the test runs. The simulated values are exact propagations (rounded
//! to 10 significant digits in the JSON); review a changed snapshot by checking that every
//! envelope still holds and that the consensus means are the means of the initial states.

use std::path::{Path, PathBuf};
use std::process::Command;

fn network(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures")
        .join(name)
        .join("network.toml")
}

/// Runs `pecert simulate` for a fixture in a fresh folder; returns stdout.
fn simulate(test: &str, fixture: &str, args: &[&str]) -> String {
    let dir = std::env::temp_dir().join(format!("pecert-snap-sim-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_pecert"))
        .arg("simulate")
        .arg(network(fixture))
        .args(args)
        .args(["--plot", "plot.svg", "--csv", "trace.csv"])
        .current_dir(&dir)
        .output()
        .expect("run pecert");
    assert_eq!(
        out.status.code(),
        Some(0),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(dir.join("plot.svg").is_file() && dir.join("trace.csv").is_file());
    let _ = std::fs::remove_dir_all(&dir);
    String::from_utf8(out.stdout).expect("UTF-8 output")
}

const PAPER: [&str; 6] = [
    "--x0",
    "0.1,0.1,0.77,0.8",
    "--y0",
    "0.8,0.1,0.78,0",
    "--until",
    "20",
];
const SWITCHING: [&str; 6] = ["--x0", "0,1,2,3,4", "--y0", "4,0,3,1,2", "--until", "15"];
const FINITE_LOG: [&str; 4] = ["--x0", "1,-1,0.5,2,-2,0", "--until", "29.048"];

fn json(test: &str, fixture: &str, args: &[&str]) -> serde_json::Value {
    let mut all = args.to_vec();
    all.push("--json");
    serde_json::from_str(&simulate(test, fixture, &all)).expect("JSON output")
}

#[test]
fn simulate_paper_text() {
    insta::assert_snapshot!(
        "simulate_paper_text",
        simulate("paper-text", "paper-4-agents", &PAPER)
    );
}

#[test]
fn simulate_paper_json() {
    insta::assert_json_snapshot!(
        "simulate_paper_json",
        json("paper-json", "paper-4-agents", &PAPER)
    );
}

#[test]
fn simulate_switching_text() {
    insta::assert_snapshot!(
        "simulate_switching_text",
        simulate("switching-text", "switching", &SWITCHING)
    );
}

#[test]
fn simulate_switching_json() {
    insta::assert_json_snapshot!(
        "simulate_switching_json",
        json("switching-json", "switching", &SWITCHING)
    );
}

#[test]
fn simulate_finite_log_text() {
    insta::assert_snapshot!(
        "simulate_finite_log_text",
        simulate("finite-log-text", "finite-log", &FINITE_LOG)
    );
}

#[test]
fn simulate_finite_log_json() {
    insta::assert_json_snapshot!(
        "simulate_finite_log_json",
        json("finite-log-json", "finite-log", &FINITE_LOG)
    );
}
