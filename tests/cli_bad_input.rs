//! Bad inputs through the binary: `pecert certify NET.toml` exits with code 2 and prints the
//! located error on stderr, never a panic. Ignored until the CLI is wired up.

use std::path::PathBuf;
use std::process::Command;

const NET: &str = r#"name = "square"
gain = 1.0
nodes = ["a", "b", "c", "d"]
edges = [["a", "b"], ["b", "c"], ["c", "d"], ["d", "a"]]

[signals]
file = "w.csv"
hold = "zoh"
end = 3
periodic = false
"#;

const CSV: &str = "t,e1,e2,e3,e4\n0,1,0,1,0\n1,0,1,0,1\n2,1,1,1,1\n";

fn write(test: &str, net: &str, csv: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pecert-cli-bad-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("network.toml"), net).unwrap();
    std::fs::write(dir.join("w.csv"), csv).unwrap();
    dir.join("network.toml")
}

/// Runs `pecert certify <net> <extra…>` in the network's folder; asserts exit code 2 and
/// returns stderr.
fn certify_fails(net: &PathBuf, extra: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_pecert"))
        .arg("certify")
        .arg(net)
        .args(extra)
        .current_dir(net.parent().unwrap())
        .output()
        .expect("run pecert");
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(2), "stderr: {stderr}");
    assert!(!stderr.contains("panicked"), "stderr: {stderr}");
    stderr
}

fn expect(stderr: &str, phrases: &[&str]) {
    for p in phrases {
        assert!(stderr.contains(p), "expected {p:?} in stderr: {stderr}");
    }
}

#[test]
#[ignore = "needs CLI"]
fn cli_missing_network_file() {
    let path = std::env::temp_dir().join("pecert-cli-bad-absent/network.toml");
    let out = Command::new(env!("CARGO_BIN_EXE_pecert"))
        .arg("certify")
        .arg(&path)
        .output()
        .expect("run pecert");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "stderr: {stderr}");
    expect(&stderr, &["network.toml", "cannot read the network file"]);
}

#[test]
#[ignore = "needs CLI"]
fn cli_toml_syntax_error() {
    let net = write("syntax", &NET.replace("end = 3", "end = = 3"), CSV);
    let stderr = certify_fails(&net, &[]);
    expect(&stderr, &["network.toml:9:7:"]);
}

#[test]
#[ignore = "needs CLI"]
fn cli_unknown_key() {
    let net = write(
        "unknown_key",
        &NET.replace("gain = 1.0\n", "gain = 1.0\ncolour = 1\n"),
        CSV,
    );
    expect(&certify_fails(&net, &[]), &["network.toml:3:1:", "colour"]);
}

#[test]
#[ignore = "needs CLI"]
fn cli_disconnected_graph() {
    let net = NET.replace(
        "edges = [[\"a\", \"b\"], [\"b\", \"c\"], [\"c\", \"d\"], [\"d\", \"a\"]]",
        "edges = [[\"a\", \"b\"], [\"d\", \"c\"]]",
    );
    let net = write("disconnected", &net, "t,e1,e2\n0,1,1\n");
    expect(
        &certify_fails(&net, &[]),
        &["graph is not connected: components {a, b} and {c, d}"],
    );
}

#[test]
#[ignore = "needs CLI"]
fn cli_negative_weight() {
    let net = write(
        "negative_weight",
        NET,
        "t,e1,e2,e3,e4\n0,1,0,1,0\n1,0,-1,0,1\n",
    );
    expect(&certify_fails(&net, &[]), &["w.csv:3:", "negative"]);
}

#[test]
#[ignore = "needs CLI"]
fn cli_time_not_increasing() {
    let net = write("time", NET, "t,e1,e2,e3,e4\n0,1,0,1,0\n0,0,1,0,1\n");
    expect(&certify_fails(&net, &[]), &["w.csv:3:", "line 2"]);
}

#[test]
#[ignore = "needs CLI"]
fn cli_gain_override_not_positive() {
    let net = write("gain_override", NET, CSV);
    expect(
        &certify_fails(&net, &["--gain", "0"]),
        &["command line", "--gain", "> 0"],
    );
}

#[test]
#[ignore = "needs CLI"]
fn cli_window_override_too_long() {
    let net = write("window_override", NET, CSV);
    expect(
        &certify_fails(&net, &["--window", "3.5"]),
        &["command line", "--window", "longer than the horizon"],
    );
}
