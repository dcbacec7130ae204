//! Bad inputs through the binary: `pecert certify NET.toml` exits with code 2 and prints the
//! located error on stderr, never a panic: clap's `error: invalid value 'V' for '--flag <FLAG>'`
//! for a value refused as given, else `pecert: FILE[:LINE[:COL]]: message` (`pecert: --flag:
//! message` for a command-line value that the network refuses).

use std::path::PathBuf;
use std::process::Command;

pub(crate) const NET: &str = r#"name = "square"
gain = 1.0
nodes = ["a", "b", "c", "d"]
edges = [["a", "b"], ["b", "c"], ["c", "d"], ["d", "a"]]

[signals]
file = "w.csv"
hold = "zoh"
end = 3
periodic = false
"#;

pub(crate) const CSV: &str = "t,e1,e2,e3,e4\n0,1,0,1,0\n1,0,1,0,1\n2,1,1,1,1\n";

/// A fresh folder holding `network.toml` (`net`) and `w.csv` (`csv`); returns the network
/// file's path.
pub(crate) fn write(test: &str, net: &str, csv: &str) -> PathBuf {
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
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.is_empty(),
        "an error prints nothing on stdout: {stdout}"
    );
    stderr
}

fn expect(stderr: &str, phrases: &[&str]) {
    for p in phrases {
        assert!(stderr.contains(p), "expected {p:?} in stderr: {stderr}");
    }
}

#[test]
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
fn cli_toml_syntax_error() {
    let net = write("syntax", &NET.replace("end = 3", "end = = 3"), CSV);
    let stderr = certify_fails(&net, &[]);
    expect(&stderr, &["network.toml:9:7:"]);
}

#[test]
fn cli_unknown_key() {
    let net = write(
        "unknown_key",
        &NET.replace("gain = 1.0\n", "gain = 1.0\ncolour = 1\n"),
        CSV,
    );
    expect(&certify_fails(&net, &[]), &["network.toml:3:1:", "colour"]);
}

#[test]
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
fn cli_negative_weight() {
    let net = write(
        "negative_weight",
        NET,
        "t,e1,e2,e3,e4\n0,1,0,1,0\n1,0,-1,0,1\n",
    );
    expect(&certify_fails(&net, &[]), &["w.csv:3:", "negative"]);
}

#[test]
fn cli_time_not_increasing() {
    let net = write("time", NET, "t,e1,e2,e3,e4\n0,1,0,1,0\n0,0,1,0,1\n");
    expect(&certify_fails(&net, &[]), &["w.csv:3:", "line 2"]);
}

#[test]
fn cli_gain_override_not_positive() {
    let net = write("gain_override", NET, CSV);
    expect(
        &certify_fails(&net, &["--gain", "0"]),
        &["error: invalid value '0' for '--gain <GAIN>'", "> 0"],
    );
}

#[test]
fn cli_window_override_too_long() {
    let net = write("window_override", NET, CSV);
    expect(
        &certify_fails(&net, &["--window", "3.5"]),
        &["pecert: --window: ", "longer than the horizon"],
    );
}

/// A triangle plus a pendant node: `e1,e2,e3` is a cycle, so not a spanning tree.
const TRIANGLE: &str = r#"name = "triangle"
gain = 1.0
nodes = ["a", "b", "c", "d"]
edges = [["a", "b"], ["b", "c"], ["c", "a"], ["c", "d"]]

[signals]
file = "w.csv"
hold = "zoh"
end = 3
periodic = false
"#;

#[test]
fn cli_tree_override_unknown_edge() {
    let net = write("tree_unknown", NET, CSV);
    expect(
        &certify_fails(&net, &["--tree", "e1,e9,e3"]),
        &["pecert: --tree: ", "unknown edge `e9`", "e1, e2, e3, e4"],
    );
}

#[test]
fn cli_tree_override_too_few_edges() {
    let net = write("tree_short", NET, CSV);
    expect(
        &certify_fails(&net, &["--tree", "e1,e2"]),
        &["pecert: --tree: ", "not a spanning tree", "3 edges"],
    );
}

#[test]
fn cli_tree_override_repeated_edge() {
    let net = write("tree_repeat", NET, CSV);
    expect(
        &certify_fails(&net, &["--tree", "e1,e1,e2"]),
        &["--tree", "not a spanning tree", "e1 is listed twice"],
    );
}

#[test]
fn cli_tree_override_cycle() {
    let net = write("tree_cycle", TRIANGLE, CSV);
    expect(
        &certify_fails(&net, &["--tree", "e1,e2,e3"]),
        &["--tree", "not a spanning tree", "e3 closes a cycle"],
    );
}

#[test]
fn cli_tree_override_valid_is_accepted() {
    // The same graph with a spanning tree: exit 0 (the failures above are about the tree).
    let net = write("tree_ok", TRIANGLE, CSV);
    let out = Command::new(env!("CARGO_BIN_EXE_pecert"))
        .arg("certify")
        .arg(&net)
        .args(["--tree", "e1,e2,e4"])
        .output()
        .expect("run pecert");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("tree      e1,e2,e4 (--tree)"), "{stdout}");
}

#[test]
fn cli_gain_override_not_a_number() {
    let net = write("gain_text", NET, CSV);
    expect(
        &certify_fails(&net, &["--gain", "abc"]),
        &[
            "error: invalid value 'abc' for '--gain <GAIN>'",
            "`abc` is not a decimal number",
        ],
    );
    expect(
        &certify_fails(&net, &["--gain", "1.5x"]),
        &["--gain", "`1.5x` is not a decimal number"],
    );
    expect(
        &certify_fails(&net, &["--gain", "nan"]),
        &["--gain", "`nan` is not a decimal number"],
    );
}

#[test]
fn cli_gain_override_not_finite() {
    let net = write("gain_huge", NET, CSV);
    expect(
        &certify_fails(&net, &["--gain", "1e400"]),
        &["'--gain <GAIN>'", "not a finite number"],
    );
}

#[test]
fn cli_gain_override_negative() {
    // A negative value must reach pecert's own check, not be taken for a flag by clap.
    let net = write("gain_negative", NET, CSV);
    expect(
        &certify_fails(&net, &["--gain", "-1"]),
        &["'-1' for '--gain <GAIN>'", "> 0", "found -1"],
    );
}

#[test]
fn cli_window_override_not_a_number() {
    let net = write("window_text", NET, CSV);
    expect(
        &certify_fails(&net, &["--window", "two"]),
        &[
            "'two' for '--window <WINDOW>'",
            "`two` is not a decimal number",
        ],
    );
    expect(
        &certify_fails(&net, &["--window", "inf"]),
        &["--window", "`inf` is not a decimal number"],
    );
    expect(
        &certify_fails(&net, &["--window", ""]),
        &["--window", "not a decimal number"],
    );
}

#[test]
fn cli_window_override_not_positive() {
    let net = write("window_zero", NET, CSV);
    expect(
        &certify_fails(&net, &["--window", "0"]),
        &["'0' for '--window <WINDOW>'", "> 0"],
    );
    expect(
        &certify_fails(&net, &["--window", "-2.5"]),
        &["'-2.5' for '--window <WINDOW>'", "> 0", "found -2.5"],
    );
}

/// `pecert fixture WHICH` takes one of the known names (a clap value enum): anything else is
/// exit 2 listing the possible values.
#[test]
fn unknown_fixture_lists_the_possible_values() {
    let dir = std::env::temp_dir().join(format!("pecert-cli-fixture-{}", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_pecert"))
        .args(["fixture", "nope"])
        .arg(&dir)
        .output()
        .expect("run pecert");
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("paper, switching, finite-log"), "{stderr}");
    assert!(!dir.exists(), "nothing is written for an unknown fixture");
}

/// The exit codes are part of the contract, so `--help` states them.
#[test]
fn help_states_the_exit_codes() {
    let out = Command::new(env!("CARGO_BIN_EXE_pecert"))
        .arg("--help")
        .output()
        .expect("run pecert");
    assert_eq!(out.status.code(), Some(0));
    let help = String::from_utf8_lossy(&out.stdout);
    for line in [
        "Exit codes:",
        "  0  done",
        "  1  a claim was refused",
        "  2  bad input",
    ] {
        assert!(help.contains(line), "`{line}` missing from --help:\n{help}");
    }
}
