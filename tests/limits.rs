//! No crash, no runaway (issue E, items 2–4; resource limits as a contract; nothing lost).
//!
//! Every input here used to panic (exit 101), hang, run out of memory, or write a certificate
//! the checker cannot read. Each is now refused before any work starts: exit 2, the message
//! naming the field (network file field, CSV file, flag or certificate JSON path) and the
//! limit — and each test finishes in a fraction of a second, which `fast` asserts (with a
//! margin for a loaded machine).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use serde_json::{json, Value};

use pecert::app::{self, exit, CertifyArgs};
use pecert::model::limits::LIMITS;
use pecert::model::{InputError, Location, WorkLimits};

/// A triangle with four held samples; `{PERIODIC}`, `{END}` and `{EXTRA}` are filled in.
const NET: &str = r#"name = "triangle"
gain = 1.0
nodes = ["a", "b", "c"]
edges = [["a", "b"], ["b", "c"], ["c", "a"]]

[signals]
file = "w.csv"
end = {END}
periodic = {PERIODIC}
{EXTRA}
"#;

const CSV: &str = "t,e1,e2,e3\n0,1,0,0.5\n1,0,1,0.5\n2,1,1,0\n3,0.5,0,1\n";

/// Writes the network (and `csv`) into a fresh folder; returns the network file's path.
fn write(test: &str, periodic: bool, end: &str, extra: &str, csv: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pecert-limits-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let net = NET
        .replace("{END}", end)
        .replace("{PERIODIC}", if periodic { "true" } else { "false" })
        .replace("{EXTRA}", extra);
    std::fs::write(dir.join("network.toml"), net).unwrap();
    std::fs::write(dir.join("w.csv"), csv).unwrap();
    dir.join("network.toml")
}

/// Asserts that `f` returns within a bound far below what the refused work would take.
fn fast<T>(what: &str, f: impl FnOnce() -> T) -> T {
    let start = Instant::now();
    let out = f();
    let took = start.elapsed();
    assert!(
        took < Duration::from_secs(3),
        "{what} took {took:?}: the refusal must come before the work"
    );
    out
}

/// Runs the binary; returns (exit code, stdout, stderr), asserting no panic and a fast exit.
/// It runs in the temporary folder, so `check` admits the inputs of the certificates there.
fn run(args: &[&str]) -> (i32, String, String) {
    let out = fast(&format!("pecert {}", args.join(" ")), || {
        Command::new(env!("CARGO_BIN_EXE_pecert"))
            .args(args)
            .current_dir(std::env::temp_dir())
            .output()
            .expect("run pecert")
    });
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(
        !stderr.contains("panicked") && out.status.code() != Some(101),
        "panic: {stderr}"
    );
    (out.status.code().unwrap_or(-1), stdout, stderr)
}

/// `pecert certify NET extra…` must exit 2 with every phrase in stderr.
fn certify_refused(net: &Path, extra: &[&str], phrases: &[&str]) -> String {
    let mut args = vec!["certify", "-q", net.to_str().unwrap()];
    args.extend_from_slice(extra);
    let (code, _, stderr) = run(&args);
    assert_eq!(code, exit::BAD_INPUT, "stderr: {stderr}");
    for p in phrases {
        assert!(stderr.contains(p), "expected {p:?} in stderr: {stderr}");
    }
    stderr
}

fn field_of(e: &InputError) -> &str {
    match &e.location {
        Location::Field { field, .. } => field,
        other => panic!("expected a field location, found {other:?} ({e})"),
    }
}

fn certify_args(net: &Path) -> CertifyArgs {
    CertifyArgs {
        network: net.to_path_buf(),
        ..Default::default()
    }
}

/// Certifies `net` and writes its certificate next to it; returns the certificate's path.
fn certificate(net: &Path) -> PathBuf {
    let out = net.parent().unwrap().join("cert.json");
    let c = app::certify(&CertifyArgs {
        out: Some(out.clone()),
        ..certify_args(net)
    })
    .unwrap();
    app::write_certificate(&out, &c).unwrap();
    out
}

fn edit_json(path: &Path, edit: impl FnOnce(&mut Value)) {
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    edit(&mut v);
    std::fs::write(path, serde_json::to_string_pretty(&v).unwrap()).unwrap();
}

/// `pecert check CERT extra…` must exit 2 naming every phrase (stderr carries the error,
/// stdout nothing).
fn check_refused(cert: &Path, extra: &[&str], phrases: &[&str]) {
    let mut args = vec!["check", cert.to_str().unwrap()];
    args.extend_from_slice(extra);
    let (code, stdout, stderr) = run(&args);
    assert_eq!(code, exit::BAD_INPUT, "stderr: {stderr}");
    assert!(stdout.is_empty(), "stdout: {stdout}");
    for p in phrases {
        assert!(stderr.contains(p), "expected {p:?} in: {stderr}");
    }
}

// ---------------------------------------------------------------------------------------------
// Defect 2: panics (exit 101) on numbers whose sums overflow to +∞.

#[test]
fn checker_window_upper_1e308_no_panic() {
    let net = write("window_upper_1e308", false, "4", "", CSV);
    let cert = certificate(&net);
    edit_json(&cert, |v| {
        v["assumptions"]["window"]["upper"] = json!(1.797e308)
    });
    // Library: exit 2, naming the JSON path and the magnitude limit.
    let checked = fast("check", || {
        app::check(
            std::slice::from_ref(&cert),
            &Default::default(),
            &Default::default(),
        )
    });
    let text = checked.errors.join("\n");
    assert_eq!(checked.code, exit::BAD_INPUT, "{text}");
    assert!(
        text.contains("assumptions.window.upper") && text.contains("1e101"),
        "{text}"
    );
    // Binary: the same, no panic.
    check_refused(
        &cert,
        &[],
        &["assumptions.window.upper", "1.797e308", "1e101"],
    );
}

#[test]
fn checker_mu_window_start_1e308_no_panic() {
    let net = write("mu_start_1e308", true, "4", "", CSV);
    let cert = certificate(&net);
    let checked = app::check(
        std::slice::from_ref(&cert),
        &Default::default(),
        &Default::default(),
    );
    assert_eq!(checked.code, exit::OK, "the unedited certificate holds");
    for (key, x) in [("mu1", 1.797e308), ("mu2", -1.797e308)] {
        edit_json(&cert, |v| v["pe"][key]["start"] = json!(x));
        check_refused(&cert, &[], &[&format!("pe.{key}.start"), "1e101"]);
        edit_json(&cert, |v| v["pe"][key]["start"] = json!(0.0));
    }
}

/// Below the checker's guard, the interval layer itself answers an overflowing window start
/// with the trivial enclosure instead of panicking (defence in depth).
#[test]
fn rigor_window_start_overflow_no_panic() {
    use pecert::rigor::pe::{mu1_upper_at, WindowProblem};
    use pecert::rigor::scalar::point;
    use pecert::rigor::window::CumulativeIntegrals;
    for periodic in [true, false] {
        let net = write("rigor_overflow", periodic, "4", "", CSV);
        let net = pecert::model::load_network(&net).unwrap();
        let cum = CumulativeIntegrals::new(&net.signals);
        let coords = pecert::model::TreeCoords::new(&net.graph, &[0, 1]);
        let pb = WindowProblem {
            cum: &cum,
            coords: &coords,
            window: point(1.797e308),
        };
        let m = pb.gramian(point(1.797e308));
        assert!(
            m[(0, 0)].sup() == f64::INFINITY,
            "an overflow encloses nothing finite"
        );
        assert!(!(mu1_upper_at(&pb, 1.797e308) < f64::INFINITY));
    }
}

#[test]
fn certify_uncertainty_1e308_no_panic() {
    for band in ["1e308", "1e10", "1.5", "-0.1"] {
        let net = write(
            "uncertainty",
            true,
            "4",
            &format!("uncertainty = {band}"),
            CSV,
        );
        let e = fast("certify", || app::certify(&certify_args(&net))).unwrap_err();
        assert_eq!(field_of(&e), "signals.uncertainty", "{e}");
        assert!(e.message.contains("[0, 1]"), "{e}");
        certify_refused(&net, &[], &["signals.uncertainty", band]);
    }
    // The limit itself is accepted: every weight is then in [0, 2w].
    let net = write("uncertainty_one", true, "4", "uncertainty = 1", CSV);
    fast("certify", || app::certify(&certify_args(&net))).unwrap();
}

#[test]
fn certify_end_1e308_no_panic() {
    for end in ["1e308", "1.5e100", "-1e101"] {
        let net = write("end_1e308", false, end, "", CSV);
        let e = fast("certify", || app::certify(&certify_args(&net))).unwrap_err();
        assert_eq!(field_of(&e), "signals.end", "{e}");
        assert!(e.message.contains("1e100"), "{e}");
        certify_refused(&net, &[], &["signals.end", "1e100"]);
    }
}

// ---------------------------------------------------------------------------------------------
// Defect 3: runaways, refused before the work starts.

#[test]
fn check_window_1e_7_bounded() {
    // The triangle over [0, 4] with T = 1e-7: 4·10⁷ grid windows (the checker used to
    // allocate until it ran out of memory).
    let net = write("check_window_1e-7", false, "4", "", CSV);
    let cert = certificate(&net);
    edit_json(&cert, |v| {
        v["assumptions"]["window"] = json!({"lower": 1e-7, "upper": 1e-7});
    });
    check_refused(
        &cert,
        &[],
        &[
            "assumptions.window",
            "40000000 grid windows",
            "limit 10000",
            "--limit grid_windows",
        ],
    );
    // Lowering the limit refuses the certificate as written (4 grid windows of T = 1):
    // the checker obeys --limit too.
    let cert = certificate(&write("check_window_limit", false, "4", "", CSV));
    let window = serde_json::from_str::<Value>(&std::fs::read_to_string(&cert).unwrap()).unwrap()
        ["assumptions"]["window"]["lower"]
        .as_f64()
        .unwrap();
    let windows = (4.0 / window).floor() as u64;
    assert!(windows >= 1);
    let (code, stdout, _) = run(&["check", cert.to_str().unwrap()]);
    assert_eq!(code, exit::OK, "{stdout}");
    let below = format!("grid_windows={}", windows.max(2) - 1);
    if windows >= 2 {
        check_refused(
            &cert,
            &["--limit", &below],
            &["assumptions.window", "grid windows"],
        );
    }
}

#[test]
fn certify_end_1e100_bounded() {
    // A window of 1 on a horizon of 1e100: 1e100 grid windows.
    let net = write("end_1e100", false, "1e100", "[certify]\nwindow = 1", CSV);
    let e = fast("certify", || app::certify(&certify_args(&net))).unwrap_err();
    assert_eq!(field_of(&e), "certify.window", "{e}");
    assert!(
        e.message.contains("grid windows") && e.message.contains("10000"),
        "{e}"
    );
    certify_refused(
        &net,
        &[],
        &["certify.window", "e100 grid windows", "limit 10000"],
    );
}

#[test]
fn certify_sample_times_near_1e99_bounded() {
    let csv = "t,e1,e2,e3\n0,1,0,0.5\n1e99,0,1,0.5\n2e99,1,1,0\n";
    let net = write("times_1e99", false, "3e99", "[certify]\nwindow = 1e94", csv);
    certify_refused(&net, &[], &["certify.window", "grid windows"]);
    // Times beyond 1e100 are refused as cells of the CSV.
    let csv = "t,e1,e2,e3\n-2e100,1,0,0.5\n0,0,1,0.5\n";
    let net = write("times_2e100", false, "1", "", csv);
    certify_refused(&net, &[], &["w.csv", "1e100"]);
}

#[test]
fn certify_window_1e_320_refused() {
    for periodic in [true, false] {
        let net = write("window_1e-320", periodic, "4", "", CSV);
        let e = fast("certify", || {
            app::certify(&CertifyArgs {
                window: Some("1e-320".into()),
                ..certify_args(&net)
            })
        })
        .unwrap_err();
        assert_eq!(field_of(&e), "--window", "{e}");
        assert!(e.message.contains("too short"), "{e}");
        let net_file = write(
            "window_1e-320_file",
            periodic,
            "4",
            "[certify]\nwindow = 1e-320",
            CSV,
        );
        certify_refused(&net_file, &[], &["certify.window", "too short", "1e-6"]);
    }
}

#[test]
fn certify_window_1e100_periodic_refused() {
    let net = write("window_1e100", true, "4", "", CSV);
    for w in ["1e100", "4.1e6"] {
        certify_refused(
            &net,
            &["--window", w],
            &["--window", "too long", "1e6 periods"],
        );
    }
    certify_refused(
        &net,
        &["--window", "1e300"],
        &["--window", "too large", "1e100"],
    );
    // Non-periodic: a window longer than the horizon was always refused.
    let net = write("window_1e100_finite", false, "4", "", CSV);
    certify_refused(&net, &["--window", "1e100"], &["--window"]);
}

// ---------------------------------------------------------------------------------------------
// Defect 4: no non-finite number reaches the JSON; certify never writes what check cannot read.

#[test]
fn certify_window_1e100_never_writes_null() {
    let net = write("never_null", true, "4", "", CSV);
    let out = net.parent().unwrap().join("c.json");
    certify_refused(
        &net,
        &["--window", "1e100", "--out", out.to_str().unwrap()],
        &["--window"],
    );
    assert!(!out.exists(), "nothing is written on refusal");
    // The writer's own guard: a non-finite number anywhere is refused, naming its JSON path.
    let mut c = app::certify(&certify_args(&net)).unwrap();
    c.certificate.pe.mu1.upper = f64::INFINITY;
    let e = app::write_certificate(&out, &c).unwrap_err();
    assert!(
        e.message.contains("pe.mu1.upper") && e.message.contains("non-finite"),
        "{e}"
    );
    assert!(!out.exists(), "nothing is written");
    assert!(app::certificate_json(&c.certificate).is_err());
    // A finite certificate is written and its own checker reads it and every claim holds.
    let c = app::certify(&CertifyArgs {
        out: Some(out.clone()),
        ..certify_args(&net)
    })
    .unwrap();
    app::write_certificate(&out, &c).unwrap();
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(!text.contains(": null"), "{text}");
    let checked = app::check(
        std::slice::from_ref(&out),
        &Default::default(),
        &Default::default(),
    );
    assert_eq!(checked.code, exit::OK, "{}", checked.report);
}

// ---------------------------------------------------------------------------------------------
// Resource limits as a contract.

#[test]
fn limits_readme_table_lists_every_limit() {
    let readme =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
    let defaults = WorkLimits::default();
    for l in LIMITS {
        assert_eq!(defaults.get(l.name), Some(l.default));
        let row = readme
            .lines()
            .find(|line| line.starts_with(&format!("| `{}` |", l.name)))
            .unwrap_or_else(|| panic!("README has no row for the limit {}", l.name));
        let digits: String = row
            .split('|')
            .nth(2)
            .unwrap()
            .chars()
            .filter(char::is_ascii_digit)
            .collect();
        assert_eq!(
            digits,
            l.default.to_string(),
            "README default of {}",
            l.name
        );
    }
}

#[test]
fn limit_flag_bad_spec_refused() {
    let net = write("limit_bad_spec", false, "4", "", CSV);
    for (spec, phrase) in [
        ("foo=3", "unknown limit `foo`"),
        ("grid_windows", "not NAME=VALUE"),
        ("grid_windows=0", "not a positive integer"),
        ("grid_windows=-4", "not a positive integer"),
        ("grid_windows=1e3", "not a positive integer"),
    ] {
        certify_refused(&net, &["--limit", spec], &["--limit", phrase]);
        let e = WorkLimits::from_specs(&[spec]).unwrap_err();
        assert_eq!(field_of(&e), "--limit");
    }
    let cert = certificate(&net);
    let (code, _, stderr) = run(&["check", cert.to_str().unwrap(), "--limit", "foo=1"]);
    assert_eq!(code, exit::BAD_INPUT);
    assert!(
        stderr.contains("--limit") && stderr.contains("unknown limit"),
        "{stderr}"
    );
    let l = WorkLimits::from_specs(&["grid_windows=1_000_000", "nodes=7"]).unwrap();
    assert_eq!((l.grid_windows, l.nodes), (1_000_000, 7));
}

#[test]
fn limit_grid_windows_raised_by_flag() {
    // T = 0.25 on [0, 4]: 16 grid windows.
    let net = write("grid_windows_flag", false, "4", "", CSV);
    certify_refused(
        &net,
        &["--window", "0.25", "--limit", "grid_windows=15"],
        &[
            "--window",
            "16 grid windows",
            "limit 15",
            "--limit grid_windows=N",
        ],
    );
    let (code, stdout, stderr) = run(&[
        "certify",
        "-q",
        net.to_str().unwrap(),
        "--window",
        "0.25",
        "--limit",
        "grid_windows=16",
    ]);
    assert_eq!(code, exit::OK, "{stdout}{stderr}");
}

#[test]
fn limit_network_size_names_the_field() {
    let net = write("network_size", false, "4", "", CSV);
    for (spec, phrase) in [
        ("nodes=2", "field `nodes`: the network has 3 nodes"),
        ("edges=2", "field `edges`: the network has 3 edges"),
        ("samples=3", "w.csv:5: more than 3 samples"),
        ("window_starts=11", "window starts"),
        ("transition_entries=20", "transition entries"),
        (
            "paper_best_pairs=10",
            "field `edges`: the paper_best search",
        ),
    ] {
        let stderr = certify_refused(&net, &["--limit", spec], &[phrase]);
        let name = spec.split('=').next().unwrap();
        assert!(stderr.contains(&format!("--limit {name}=N")), "{stderr}");
    }
    // The checker reads the network with the same limits.
    let cert = certificate(&net);
    check_refused(
        &cert,
        &["--limit", "nodes=2"],
        &["field `nodes`", "limit 2"],
    );
    check_refused(
        &cert,
        &["--limit", "transition_entries=20"],
        &["transition entries"],
    );
}

#[test]
fn limit_chain_pieces_in_a_witness() {
    let net = write("chain_pieces", true, "4", "", CSV);
    let cert = certificate(&net);
    // A chain witness of three pieces (its proof does not matter: the count is refused
    // before any proof starts).
    edit_json(&cert, |v| {
        let one = json!([[2.0, 1.0], [1.0, 2.0]]);
        v["rates"]["periodic"] = json!({
            "lower": 0.1, "upper": 0.2,
            "constant": {"lower": 1.0, "upper": 2.0},
            "statement": "x",
            "witness": {"chain": {
                "breaks": [0, 1, 2, 4],
                "metrics": [one, one, one],
                "rhos": [0.5, 0.5, 0.5],
                "c1": [0.5, 0.5, 0.5],
                "c2": [2.0, 2.0, 2.0]
            }}
        });
    });
    check_refused(
        &cert,
        &["--limit", "chain_pieces=2"],
        &[
            "rates.periodic.witness.chain.breaks",
            "3 chain pieces",
            "limit 2",
        ],
    );
    // Within the limit the witness is examined (and refused or not on its merits: exit ≠ 2).
    let (code, stdout, _) = run(&["check", cert.to_str().unwrap()]);
    assert_ne!(code, exit::BAD_INPUT, "{stdout}");
}

#[test]
fn limit_trace_entries_simulate_until_1e100() {
    let net = write("simulate_until", true, "4", "", CSV);
    let (code, _, stderr) = run(&[
        "simulate",
        "-q",
        net.to_str().unwrap(),
        "--x0",
        "0,1,2",
        "--until",
        "1e100",
    ]);
    assert_eq!(code, exit::BAD_INPUT, "{stderr}");
    assert!(
        stderr.contains("--until") && stderr.contains("trace entries"),
        "{stderr}"
    );
    let e = fast("simulate", || {
        app::simulate(&app::SimulateArgs {
            network: net.clone(),
            x0: "0,1,2".into(),
            until: "100".into(),
            quiet: true,
            limits: WorkLimits::from_specs(&["trace_entries=100"]).unwrap(),
            ..Default::default()
        })
    })
    .unwrap_err();
    assert_eq!(field_of(&e), "--until", "{e}");
}

#[test]
fn limit_compare_passes_limits() {
    let net = write("compare_limits", false, "4", "", CSV);
    let e = fast("compare", || {
        app::compare(&app::CompareArgs {
            network: net.clone(),
            window: Some("0.25".into()),
            quiet: true,
            limits: WorkLimits::from_specs(&["grid_windows=4"]).unwrap(),
            ..Default::default()
        })
    })
    .unwrap_err();
    assert_eq!(field_of(&e), "--window", "{e}");
    let (code, _, stderr) = run(&[
        "compare",
        "-q",
        net.to_str().unwrap(),
        "--window",
        "0.25",
        "--limit",
        "grid_windows=4",
    ]);
    assert_eq!(code, exit::BAD_INPUT, "{stderr}");
    assert!(stderr.contains("grid windows"), "{stderr}");
}

// ---------------------------------------------------------------------------------------------
// Nothing lost: atomic --out, never over an input.

fn leftovers(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect()
}

#[test]
fn certify_out_refuses_own_inputs() {
    let net = write("out_inputs", false, "4", "", CSV);
    let dir = net.parent().unwrap().to_path_buf();
    let before = (
        std::fs::read(&net).unwrap(),
        std::fs::read(dir.join("w.csv")).unwrap(),
    );
    let sub = dir.join("sub");
    std::fs::create_dir_all(&sub).unwrap();
    let dotted = sub.join("../w.csv");
    for target in [
        net.clone(),
        dir.join("w.csv"),
        dotted,
        dir.join("./network.toml"),
    ] {
        let stderr = certify_refused(
            &net,
            &["--out", target.to_str().unwrap()],
            &[
                "--out",
                "is an input of this certificate",
                "refusing to overwrite",
            ],
        );
        assert!(stderr.contains(target.to_str().unwrap()), "{stderr}");
    }
    // Also the library writer, when called directly with an input as the target.
    let c = app::certify(&certify_args(&net)).unwrap();
    let e = app::write_certificate(&dir.join("w.csv"), &c).unwrap_err();
    assert!(e.message.contains("refusing to overwrite"), "{e}");
    let after = (
        std::fs::read(&net).unwrap(),
        std::fs::read(dir.join("w.csv")).unwrap(),
    );
    assert!(before == after, "the inputs are untouched");
    assert!(leftovers(&dir).is_empty(), "{:?}", leftovers(&dir));
}

#[cfg(unix)]
#[test]
fn certify_out_refuses_input_through_symlink() {
    let net = write("out_symlink", false, "4", "", CSV);
    let dir = net.parent().unwrap();
    let link = dir.join("alias.json");
    std::os::unix::fs::symlink(dir.join("w.csv"), &link).unwrap();
    certify_refused(
        &net,
        &["--out", link.to_str().unwrap()],
        &["refusing to overwrite"],
    );
    assert_eq!(std::fs::read_to_string(dir.join("w.csv")).unwrap(), CSV);
}

#[test]
fn certify_out_atomic_no_partial_file() {
    let net = write("out_atomic", false, "4", "", CSV);
    let dir = net.parent().unwrap().to_path_buf();
    // An existing certificate is replaced as a whole.
    let out = dir.join("cert.json");
    std::fs::write(&out, "old contents").unwrap();
    let (code, stdout, stderr) = run(&[
        "certify",
        "-q",
        net.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, exit::OK, "{stdout}{stderr}");
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["schema"], "pecert-certificate/1");
    assert!(leftovers(&dir).is_empty(), "{:?}", leftovers(&dir));
    // A target that cannot be replaced (a non-empty folder): exit 2, the folder is kept as it
    // was and no temporary file is left behind.
    let blocked = dir.join("blocked.json");
    std::fs::create_dir_all(blocked.join("inside")).unwrap();
    certify_refused(
        &net,
        &["--out", blocked.to_str().unwrap()],
        &["blocked.json", "cannot write certificate"],
    );
    assert!(blocked.join("inside").is_dir());
    assert!(leftovers(&dir).is_empty(), "{:?}", leftovers(&dir));
    // A refused certification (bad window) leaves an existing certificate untouched.
    let before = std::fs::read(&out).unwrap();
    certify_refused(
        &net,
        &["--window", "1e-320", "--out", out.to_str().unwrap()],
        &["--window"],
    );
    assert_eq!(std::fs::read(&out).unwrap(), before);
}

#[test]
fn limit_samples_refused_while_parsing() {
    // 200 001 rows with the default limit of 50 000: refused at the first row beyond it.
    let mut csv = String::from("t,e1,e2,e3\n");
    for i in 0..200_001 {
        csv.push_str(&format!("{i},1,0,0.5\n"));
    }
    let net = write("samples_parse", false, "300000", "", &csv);
    let e = fast("certify", || app::certify(&certify_args(&net))).unwrap_err();
    assert_eq!(
        e.location,
        Location::Line {
            line: 50_002,
            column: None
        },
        "{e}"
    );
    assert!(e.message.contains("more than 50000 samples"), "{e}");
    certify_refused(&net, &[], &["w.csv:50002", "--limit samples=N"]);
}

#[test]
fn limit_nodes_default_refuses_a_count_of_1000() {
    // A path of 1000 nodes (connected, so only the limit refuses it).
    let mut edges = String::from("[");
    for i in 1..1000 {
        edges.push_str(&format!("[\"{i}\", \"{}\"], ", i + 1));
    }
    edges.push(']');
    let net = write("nodes_1000", false, "4", "", CSV);
    let text = NET
        .replace("{END}", "4")
        .replace("{PERIODIC}", "false")
        .replace("{EXTRA}", "")
        .replace("nodes = [\"a\", \"b\", \"c\"]", "nodes = 1000")
        .replace("[[\"a\", \"b\"], [\"b\", \"c\"], [\"c\", \"a\"]]", &edges);
    std::fs::write(&net, text).unwrap();
    let e = fast("certify", || app::certify(&certify_args(&net))).unwrap_err();
    assert_eq!(field_of(&e), "nodes", "{e}");
    assert!(
        e.message.contains("1000 nodes") && e.message.contains("limit 200"),
        "{e}"
    );
    // Raised, the next limit in line speaks (the CSV names e1..e3 only): no panic, exit 2.
    certify_refused(
        &net,
        &["--limit", "nodes=1000", "--limit", "edges=1000"],
        &["w.csv"],
    );
}

/// At every magnitude limit at once (times ±1e100, a weight 1e100, gain 1e100, window 1e100),
/// `certify` finishes promptly (the float Schur iteration on an unbounded monodromy used to
/// spin forever at gain 1e100) and writes a certificate its own checker reads (exit 0 or 1,
/// never 2: enclosure ends one ulp above 1e100 are within the certificate's magnitudes).
#[test]
fn certify_at_the_magnitude_limits_is_checkable() {
    let csv = "t,e1,e2,e3\n-1e100,1,0,0.5\n0,0,1,0.5\n5e99,1e100,1,0\n";
    for periodic in [true, false] {
        let net = write(
            &format!("extremes_{periodic}"),
            periodic,
            "1e100",
            "[certify]\nwindow = 1e100",
            csv,
        );
        let text = std::fs::read_to_string(&net)
            .unwrap()
            .replace("gain = 1.0", "gain = 1e100");
        std::fs::write(&net, text).unwrap();
        let out = net.parent().unwrap().join("c.json");
        let (code, stdout, stderr) = run(&[
            "certify",
            "-q",
            net.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code, exit::OK, "{stdout}{stderr}");
        let (code, stdout, _) = run(&["check", out.to_str().unwrap()]);
        assert!(code == exit::OK || code == exit::REFUSED, "{stdout}");
    }
}

#[test]
fn spectral_radius_of_a_nan_matrix_returns() {
    use nalgebra::DMatrix;
    use pecert::bounds::float::spectral_radius;
    let m = DMatrix::from_row_slice(2, 2, &[f64::NAN, 1.0, 0.0, 0.5]);
    assert!(fast("spectral radius", || spectral_radius(&m)).is_none());
    // And an ordinary one is right: the rotation by 90° scaled by 1/2 has ρ = 1/2.
    let r = DMatrix::from_row_slice(2, 2, &[0.0, -0.5, 0.5, 0.0]);
    assert!((spectral_radius(&r).unwrap() - 0.5).abs() < 1e-15);
}

#[test]
fn limit_certificate_bytes_refused_before_parsing() {
    let net = write("certificate_bytes", false, "4", "", CSV);
    let cert = certificate(&net);
    let size = std::fs::metadata(&cert).unwrap().len();
    check_refused(
        &cert,
        &["--limit", &format!("certificate_bytes={}", size - 1)],
        &["cert.json", "larger than", "--limit certificate_bytes=N"],
    );
    let (code, stdout, _) = run(&[
        "check",
        cert.to_str().unwrap(),
        "--limit",
        &format!("certificate_bytes={size}"),
    ]);
    assert_eq!(code, exit::OK, "{stdout}");
}
