//! Command-line conventions of the `pecert` binary: a value refused as given is clap's
//! `error: invalid value 'V' for '--flag <FLAG>': REASON` (exit 2, before any file is read);
//! every other error is `pecert: FILE[:LINE[:COL]]: message` on stderr, the flag standing for
//! FILE for a command-line value (`pecert: --x0: …`); an error prints nothing on stdout; and
//! every `--help` ends with the exit codes.

use std::path::{Path, PathBuf};
use std::process::Command;

use super::cli_bad_input::{write, CSV, NET};

/// A fresh folder holding the square network (`network.toml`, `w.csv`).
fn scene(test: &str) -> PathBuf {
    let net = write(&format!("conventions-{test}"), NET, CSV);
    net.parent().unwrap().to_path_buf()
}

struct Run {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

fn pecert(cwd: &Path, args: &[&str]) -> Run {
    let out = Command::new(env!("CARGO_BIN_EXE_pecert"))
        .args(args)
        .current_dir(cwd)
        .env_remove("RUST_BACKTRACE")
        .output()
        .expect("run pecert");
    let run = Run {
        code: out.status.code(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    };
    assert!(!run.stderr.contains("panicked"), "{}", run.stderr);
    run
}

/// Exit 2, nothing on stdout, stderr starting with `start` and holding each of `phrases`.
fn refused(run: &Run, start: &str, phrases: &[&str]) {
    assert_eq!(run.code, Some(2), "stderr: {}", run.stderr);
    assert!(run.stdout.is_empty(), "stdout: {}", run.stdout);
    assert!(
        run.stderr.starts_with(start),
        "stderr should start with {start:?}: {}",
        run.stderr
    );
    for p in phrases {
        assert!(run.stderr.contains(p), "expected {p:?} in: {}", run.stderr);
    }
}

/// `args` after `pecert SUBCOMMAND NETWORK`, with NETWORK a file that does not exist: the
/// value is refused by clap, naming the flag and the value, before the file is looked at.
fn refused_before_reading(sub: &str, args: &[&str], value: &str, flag: &str, reason: &str) {
    let dir = scene(&format!("{sub}-{}", flag.trim_start_matches('-')));
    let mut all = vec![sub, "absent/network.toml"];
    all.extend_from_slice(args);
    let run = pecert(&dir, &all);
    refused(
        &run,
        &format!("error: invalid value '{value}' for '{flag}"),
        &[reason],
    );
    assert!(
        !run.stderr.contains("absent/network.toml"),
        "the network file is not read before the flags are parsed: {}",
        run.stderr
    );
}

#[test]
fn certify_values_are_parsed_by_clap_naming_the_flag() {
    let cases: [(&[&str], &str, &str, &str); 8] = [
        (
            &["--gain", "abc"],
            "abc",
            "--gain <GAIN>",
            "`abc` is not a decimal number",
        ),
        (
            &["--gain", "-1"],
            "-1",
            "--gain <GAIN>",
            "the gain must be > 0, found -1",
        ),
        (
            &["--gain", "1e101"],
            "1e101",
            "--gain <GAIN>",
            "too large: at most 1e100",
        ),
        (
            &["--window", "-1"],
            "-1",
            "--window <WINDOW>",
            "the window must be > 0, found -1",
        ),
        (
            &["--window", "inf"],
            "inf",
            "--window <WINDOW>",
            "`inf` is not a decimal number",
        ),
        (
            &["--eps", "2"],
            "2",
            "--eps <LIST>",
            "ε must be > 0 and < 1",
        ),
        (
            &["--limit", "nope=3"],
            "nope=3",
            "--limit <NAME=VALUE>",
            "unknown limit `nope`; the limits are nodes, edges",
        ),
        (
            &["--limit", "grid_windows=0"],
            "grid_windows=0",
            "--limit <NAME=VALUE>",
            "`0` is not a positive integer",
        ),
    ];
    for (args, value, flag, reason) in cases {
        refused_before_reading("certify", args, value, flag, reason);
    }
    refused_before_reading(
        "certify",
        &["--eps", "1e-3,", "--quiet"],
        "",
        "--eps <LIST>",
        "an empty item",
    );
    refused_before_reading(
        "certify",
        &["--max-input-bytes", "0"],
        "0",
        "--max-input-bytes <N>",
        "0 is not in 1..",
    );
}

#[test]
fn simulate_and_compare_values_are_parsed_by_clap_naming_the_flag() {
    let until = ["--until", "1"];
    refused_before_reading(
        "simulate",
        &[&["--x0", "1,abc,2,3"][..], &until].concat(),
        "1,abc,2,3",
        "--x0 <X0>",
        "value 2 `abc` is not a finite number",
    );
    refused_before_reading(
        "simulate",
        &[&["--x0", "1,2,3,4", "--y0", "0,0,1e999,0"][..], &until].concat(),
        "0,0,1e999,0",
        "--y0 <Y0>",
        "value 3 `1e999` is not a finite number",
    );
    refused_before_reading(
        "simulate",
        &["--x0", "1,2,3,4", "--until", "soon"],
        "soon",
        "--until <UNTIL>",
        "`soon` is not a decimal number",
    );
    refused_before_reading(
        "simulate",
        &[&["--x0", "1,2,3,4", "--gain", "0"][..], &until].concat(),
        "0",
        "--gain <GAIN>",
        "the gain must be > 0",
    );
    refused_before_reading(
        "simulate",
        &[
            &["--x0", "1,2,3,4", "--limit", "trace_entries=x"][..],
            &until,
        ]
        .concat(),
        "trace_entries=x",
        "--limit <NAME=VALUE>",
        "`x` is not a positive integer",
    );
    refused_before_reading(
        "compare",
        &["--gains", "1,abc"],
        "1,abc",
        "--gains <GAINS>",
        "item 2: `abc` is not a decimal number",
    );
    refused_before_reading(
        "compare",
        &["--window", "0"],
        "0",
        "--window <WINDOW>",
        "the window must be > 0",
    );
}

/// A value that only the network can refuse is refused after clap, still on stderr, as
/// `pecert: --flag: message`.
#[test]
fn values_the_network_refuses_name_the_flag_as_the_file() {
    let dir = scene("after-clap");
    let run = pecert(
        &dir,
        &["simulate", "network.toml", "--x0", "1,2", "--until", "1"],
    );
    refused(
        &run,
        "pecert: --x0: ",
        &["expected 4 comma-separated values (one per agent), found 2"],
    );
    let run = pecert(
        &dir,
        &[
            "simulate",
            "network.toml",
            "--x0",
            "1,2,3,4",
            "--until",
            "5",
        ],
    );
    refused(
        &run,
        "pecert: --until: ",
        &["beyond the finite horizon t_N = 3"],
    );
    let run = pecert(&dir, &["certify", "network.toml", "--window", "3.5"]);
    refused(&run, "pecert: --window: ", &["longer than the horizon"]);
    let run = pecert(&dir, &["check", "x.json", "--allow-inputs", "nowhere"]);
    refused(&run, "pecert: --allow-inputs: nowhere: ", &[]);
    assert_eq!(run.stderr.lines().count(), 1, "{}", run.stderr);
}

#[test]
fn an_unknown_fixture_is_refused_by_clap() {
    let dir = scene("fixture");
    let run = pecert(&dir, &["fixture", "bogus", "out"]);
    refused(
        &run,
        "error: invalid value 'bogus' for '<WHICH>'",
        &["[possible values: paper, switching, finite-log]"],
    );
    assert!(!dir.join("out").exists(), "nothing is written");
}

#[test]
fn usage_errors_exit_2_on_stderr() {
    let dir = scene("usage");
    for args in [
        &["certify", "network.toml", "--bogus"][..],
        &["simulate", "network.toml", "--until", "1"][..],
        &["check"][..],
        &["frobnicate"][..],
    ] {
        let run = pecert(&dir, args);
        refused(&run, "error: ", &[]);
        assert!(
            run.stderr.contains("Usage: pecert"),
            "{args:?}: {}",
            run.stderr
        );
    }
    // No subcommand: the help, on stderr, and exit 2.
    let run = pecert(&dir, &[]);
    refused(
        &run,
        "",
        &["Usage: pecert [OPTIONS] <COMMAND>", "Exit codes:"],
    );
}

/// `pecert check MISSING.json`: the error on stderr (not in the report), exit 2.
#[test]
fn check_prints_an_unreadable_certificate_s_error_on_stderr() {
    let dir = scene("check-missing");
    let run = pecert(&dir, &["check", "missing.json"]);
    refused(
        &run,
        "pecert: missing.json: ",
        &["cannot read certificate: "],
    );
    assert_eq!(run.stderr.lines().count(), 1, "{}", run.stderr);
}

/// With a good certificate beside it, the report has the good one only and the error goes to
/// stderr; the worst code (2) wins. An unreadable input a certificate names is reported as
/// that file's error, with the certificate it was checked for.
#[test]
fn check_reports_checked_certificates_and_errors_apart() {
    let dir = scene("check-mixed");
    let made = pecert(
        &dir,
        &["certify", "network.toml", "--out", "good.json", "--quiet"],
    );
    assert_eq!(made.code, Some(0), "{}", made.stderr);
    std::fs::write(dir.join("broken.json"), "{\n").unwrap();
    let run = pecert(&dir, &["check", "good.json", "missing.json", "broken.json"]);
    assert_eq!(run.code, Some(2), "{}", run.stderr);
    let first = run.stdout.lines().next();
    assert_eq!(first, Some("good.json"), "{}", run.stdout);
    assert!(run.stdout.contains("  ok: "), "{}", run.stdout);
    assert!(
        !run.stdout.contains("missing.json") && !run.stdout.contains("broken.json"),
        "{}",
        run.stdout
    );
    let lines: Vec<&str> = run.stderr.lines().collect();
    assert_eq!(lines.len(), 2, "{}", run.stderr);
    assert!(
        lines[0].starts_with("pecert: missing.json: "),
        "{}",
        lines[0]
    );
    assert!(
        lines[1].starts_with("pecert: broken.json:2:0: not a pecert certificate"),
        "{}",
        lines[1]
    );
    // The machine-readable reports still list the certificate that could not be checked.
    let run = pecert(
        &dir,
        &["check", "--format", "json", "good.json", "missing.json"],
    );
    assert_eq!(run.code, Some(2));
    let v: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    assert_eq!(v["certificates"][1]["status"], "error");
    assert!(
        run.stderr.starts_with("pecert: missing.json: "),
        "{}",
        run.stderr
    );
    // An input the certificate names that cannot be read: that file, and the certificate.
    std::fs::remove_file(dir.join("w.csv")).unwrap();
    let run = pecert(&dir, &["check", "good.json"]);
    refused(
        &run,
        "pecert: w.csv: cannot read input: ",
        &["(checking good.json)"],
    );
    assert_eq!(run.stderr.lines().count(), 1, "{}", run.stderr);
}

/// Each `--help` ends with its exit codes, and lists only the codes the subcommand can give.
#[test]
fn every_help_ends_with_the_exit_codes() {
    let dir = scene("help");
    let cases: [(&str, &[&str]); 6] = [
        ("", &["0", "1", "2"]),
        ("certify", &["0", "1", "2"]),
        ("check", &["0", "1", "2"]),
        ("simulate", &["0", "1", "2"]),
        ("compare", &["0", "2"]),
        ("fixture", &["0", "2"]),
    ];
    for (sub, codes) in cases {
        let mut forms: Vec<Vec<&str>> = vec![vec!["--help"], vec!["-h"]];
        if !sub.is_empty() {
            forms = vec![vec![sub, "--help"], vec![sub, "-h"], vec!["help", sub]];
        }
        for args in forms {
            let run = pecert(&dir, &args);
            assert_eq!(run.code, Some(0), "{args:?}: {}", run.stderr);
            let help = &run.stdout;
            let at = help
                .rfind("Exit codes")
                .unwrap_or_else(|| panic!("{args:?}: no exit codes in\n{help}"));
            let options = help.rfind("Options:").expect("an Options section");
            assert!(at > options, "{args:?}: the exit codes come last\n{help}");
            let tail = &help[at..];
            for code in ["0", "1", "2"] {
                let listed = tail.contains(&format!("\n  {code}  "));
                assert_eq!(
                    listed,
                    codes.contains(&code),
                    "{args:?}: exit code {code}\n{tail}"
                );
            }
        }
    }
}

/// An unmet requirement (exit 1) is reported on stderr naming the network file; the report
/// and the verdicts are on stdout.
#[test]
fn an_unmet_requirement_names_the_network_file() {
    let dir = scene("unmet");
    let net = std::fs::read_to_string(dir.join("network.toml")).unwrap();
    std::fs::write(
        dir.join("network.toml"),
        format!("{net}\n[require]\nrate = 1e6\n"),
    )
    .unwrap();
    let run = pecert(&dir, &["certify", "network.toml", "--quiet"]);
    assert_eq!(run.code, Some(1), "{}", run.stderr);
    assert_eq!(
        run.stderr,
        "pecert: network.toml: requirements of the network file not met: 1 of 1\n"
    );
    assert!(run.stdout.contains("UNMET"), "{}", run.stdout);
}

/// `--timings` (before or after the command) adds one stderr line per stage — name, wall
/// time, peak memory — and changes nothing else: the same stdout and certificate as without.
#[test]
fn timings_go_to_stderr_and_change_nothing_else() {
    let dir = scene("timings");
    let plain = pecert(&dir, &["certify", "network.toml", "--out", "a.json"]);
    let timed = pecert(
        &dir,
        &["--timings", "certify", "network.toml", "--out", "b.json"],
    );
    let after = pecert(&dir, &["certify", "network.toml", "--timings", "-q"]);
    assert_eq!(
        (plain.code, timed.code, after.code),
        (Some(0), Some(0), Some(0))
    );
    assert!(plain.stderr.is_empty(), "{}", plain.stderr);
    assert_eq!(
        plain.stdout.replace("a.json", "X"),
        timed.stdout.replace("b.json", "X")
    );
    let read = |f: &str| std::fs::read_to_string(dir.join(f)).unwrap();
    assert_eq!(read("a.json"), read("b.json"));
    for run in [&timed, &after] {
        for stage in ["load network and signals", "pe", "certify (all stages)"] {
            let line = run
                .stderr
                .lines()
                .find(|l| l.starts_with(&format!("timing: {stage} ")))
                .unwrap_or_else(|| panic!("no `{stage}` line in {}", run.stderr));
            assert!(line.contains(" s") && line.contains("MiB"), "{line}");
        }
        assert!(
            run.stderr.lines().all(|l| l.starts_with("timing: ")),
            "{}",
            run.stderr
        );
    }
}
