//! Snapshots of what `pecert compare` prints for every fixture at k = 0.5, 1, 10, as text and
//! as JSON. Both come from the binary, run in a fresh folder with a relative `--plot` name, so
//! nothing in them depends on where the test runs. Review a changed snapshot against the
//! reference numbers: on the paper fixture at k = 1 the paper's rate ≈ 1.4248e-5, the periodic
//! rate ≈ 0.6000 and the Floquet estimate ≈ 0.6001; no ratio may exceed 1.

use std::path::{Path, PathBuf};
use std::process::Command;

fn network(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures")
        .join(name)
        .join("network.toml")
}

const GAINS: &str = "0.5,1,10";

/// Runs `pecert compare` for a fixture in a fresh folder; returns stdout.
fn compare(test: &str, fixture: &str, extra: &[&str]) -> String {
    let dir = std::env::temp_dir().join(format!("pecert-snap-cmp-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_pecert"))
        .arg("compare")
        .arg(network(fixture))
        .args(["--gains", GAINS, "--plot", "compare.svg"])
        .args(extra)
        .current_dir(&dir)
        .output()
        .expect("run pecert");
    assert_eq!(
        out.status.code(),
        Some(0),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(dir.join("compare.svg").is_file());
    let _ = std::fs::remove_dir_all(&dir);
    String::from_utf8(out.stdout).expect("UTF-8 output")
}

fn json(test: &str, fixture: &str) -> serde_json::Value {
    serde_json::from_str(&compare(test, fixture, &["--json"])).expect("JSON output")
}

#[test]
fn compare_paper_text() {
    insta::assert_snapshot!(
        "compare_paper_text",
        compare("paper-text", "paper-4-agents", &[])
    );
}

#[test]
fn compare_paper_json() {
    insta::assert_json_snapshot!("compare_paper_json", json("paper-json", "paper-4-agents"));
}

#[test]
fn compare_switching_text() {
    insta::assert_snapshot!(
        "compare_switching_text",
        compare("switching-text", "switching", &[])
    );
}

#[test]
fn compare_switching_json() {
    insta::assert_json_snapshot!(
        "compare_switching_json",
        json("switching-json", "switching")
    );
}

#[test]
fn compare_finite_log_text() {
    insta::assert_snapshot!(
        "compare_finite_log_text",
        compare("finite-log-text", "finite-log", &[])
    );
}

#[test]
fn compare_finite_log_json() {
    insta::assert_json_snapshot!(
        "compare_finite_log_json",
        json("finite-log-json", "finite-log")
    );
}
