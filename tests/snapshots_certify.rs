//! Snapshots of what `pecert certify` produces for the paper fixture: the certificate JSON
//! and the human-readable report. Both come from the binary, run in a fresh folder with
//! `--out cert.json`, so nothing in them depends on where the test runs except the
//! certificate's input paths (relative to the certificate's folder), which are replaced by
//! the file names. Review a changed snapshot against the reference numbers
//! (μ₁ ≈ 2.03396, μ₂ ≈ 19.3404, paper rate ≈ 1.4248e-5, C ≈ 2.41) before accepting it.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

fn network() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/paper-4-agents/network.toml")
}

/// Runs `pecert certify <fixture> --out cert.json` in a fresh folder; returns (stdout, folder).
fn certify_fixture(test: &str) -> (String, PathBuf) {
    let dir = std::env::temp_dir().join(format!("pecert-snap-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_pecert"))
        .arg("certify")
        .arg(network())
        .args(["--out", "cert.json"])
        .current_dir(&dir)
        .output()
        .expect("run pecert");
    assert_eq!(
        out.status.code(),
        Some(0),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    (String::from_utf8(out.stdout).expect("UTF-8 report"), dir)
}

#[test]
fn certificate_json() {
    let (_, dir) = certify_fixture("json");
    let text = std::fs::read_to_string(dir.join("cert.json")).unwrap();
    let mut cert: Value = serde_json::from_str(&text).unwrap();
    for input in cert["inputs"].as_array_mut().unwrap() {
        let path = input["path"].as_str().unwrap();
        // The relative path from the temp folder to the fixture ends with the fixture's own.
        assert!(
            path.ends_with("fixtures/paper-4-agents/network.toml")
                || path.ends_with("fixtures/paper-4-agents/weights.csv"),
            "{path}"
        );
        let name = Path::new(path).file_name().unwrap().to_str().unwrap();
        input["path"] = Value::from(name);
    }
    insta::assert_json_snapshot!("certificate_json", cert);
    // The written certificate checks (exit 0) where it was written, once the fixture's folder
    // (outside the working directory's tree) is allowed.
    let out = Command::new(env!("CARGO_BIN_EXE_pecert"))
        .args(["check", "cert.json", "--allow-inputs"])
        .arg(network().parent().unwrap())
        .current_dir(&dir)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn certify_report_text() {
    let (stdout, dir) = certify_fixture("text");
    insta::assert_snapshot!("certify_report_text", stdout);
    let _ = std::fs::remove_dir_all(&dir);
}
