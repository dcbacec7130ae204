//! `--bounds LIST` on `certify` and `compare`: each bound alone, combinations, bad names
//! (exit 2 naming the flag and the valid names), and the certificate's `bounds` list, which
//! `check` holds against the claims present (a tampered list is refused).
//!
//! Every selection is compared with the full certification: a bound computed alone must
//! claim the same numbers as when every bound is computed (the selection skips work, never
//! changes a proof), and a bound not asked for must not appear anywhere.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::{json, Value};

use pecert::certificate::format::BOUND_NAMES;

const FIXTURE: &str = "fixtures/paper-4-agents";
/// Every bound name: `pe`, then the keys of `rates`, then `settle`.
const ALL: [&str; 8] = BOUND_NAMES;
fn rates() -> &'static [&'static str] {
    &BOUND_NAMES[1..]
}

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A fresh folder with copies of the fixtures (`fixtures/…`), the working folder of the runs.
fn scratch(test: &str) -> PathBuf {
    let root = std::env::temp_dir().join(format!("pecert-bounds-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    for fx in ["paper-4-agents", "finite-log"] {
        let dir = root.join("fixtures").join(fx);
        std::fs::create_dir_all(&dir).unwrap();
        for f in std::fs::read_dir(repo().join("fixtures").join(fx)).unwrap() {
            let f = f.unwrap();
            std::fs::copy(f.path(), dir.join(f.file_name())).unwrap();
        }
    }
    root
}

fn pecert(root: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pecert"))
        .args(args)
        .current_dir(root)
        .output()
        .expect("run pecert")
}

fn code(o: &Output) -> i32 {
    o.status.code().expect("exited")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// `certify FIXTURE --bounds LIST --out NAME.json` (no `--bounds` for `None`); returns the
/// report and the certificate.
fn certify(root: &Path, bounds: Option<&str>, extra: &[&str], name: &str) -> (String, Value) {
    let net = format!("{FIXTURE}/network.toml");
    let out = format!("{name}.json");
    let mut args = vec!["certify", net.as_str(), "--out", out.as_str(), "-q"];
    if let Some(b) = bounds {
        args.extend(["--bounds", b]);
    }
    args.extend(extra);
    let o = pecert(root, &args);
    assert_eq!(code(&o), 0, "certify {args:?}: {}", text(&o.stderr));
    let cert = serde_json::from_str(&std::fs::read_to_string(root.join(&out)).unwrap()).unwrap();
    (text(&o.stdout), cert)
}

fn check(root: &Path, name: &str) -> Output {
    pecert(root, &["check", &format!("{name}.json")])
}

fn write(root: &Path, name: &str, v: &Value) {
    let s = serde_json::to_string_pretty(v).unwrap() + "\n";
    std::fs::write(root.join(format!("{name}.json")), s).unwrap();
}

fn asked(cert: &Value) -> Vec<String> {
    cert["bounds"]["asked"]
        .as_array()
        .expect("bounds.asked")
        .iter()
        .map(|x| x.as_str().unwrap().to_string())
        .collect()
}

/// The claims present by bound name (`settle` is a top-level key, the others keys of
/// `rates`).
fn claimed(cert: &Value) -> Vec<&str> {
    rates()
        .iter()
        .copied()
        .filter(|k| claim(cert, k).is_some())
        .collect()
}

fn claim<'v>(cert: &'v Value, key: &str) -> Option<&'v Value> {
    if key == "settle" {
        cert.get("settle")
    } else {
        cert["rates"].get(key)
    }
}

/// The report's rate table rows (first word of each line after the `rate` heading).
fn report_rows(report: &str) -> Vec<String> {
    report
        .lines()
        .skip_while(|l| !l.starts_with("rate "))
        .skip(1)
        .map(|l| l.split_whitespace().next().unwrap_or("").to_string())
        .take_while(|w| rates().contains(&w.as_str()) || w == "floquet")
        .collect()
}

#[test]
fn each_bound_alone_claims_what_the_full_run_claims() {
    let root = scratch("single");
    let (full_report, full) = certify(&root, None, &["--optimize"], "full");
    // The fixture is periodic: with --optimize every bound applies, and every one is proved.
    assert_eq!(asked(&full), ALL);
    assert_eq!(claimed(&full), rates());
    assert_eq!(code(&check(&root, "full")), 0);
    assert!(full_report.contains("Lyapunov SDP"));
    for name in ALL {
        let extra: &[&str] = if name == "lyapunov" {
            &["--optimize"]
        } else {
            &[]
        };
        let (report, cert) = certify(&root, Some(name), extra, name);
        let want: Vec<&str> = if name == "pe" {
            vec!["pe"]
        } else {
            vec!["pe", name]
        };
        assert_eq!(asked(&cert), want, "{name}");
        let rates: Vec<&str> = want.iter().copied().filter(|&k| k != "pe").collect();
        assert_eq!(claimed(&cert), rates, "{name}: claims only what was asked");
        // The same numbers as in the full run: the selection skips work, never changes it.
        assert_eq!(cert["pe"], full["pe"], "{name}");
        assert_eq!(cert["lambda"], full["lambda"], "{name}");
        for k in &rates {
            assert_eq!(claim(&cert, k), claim(&full, k), "{name}: {k}");
        }
        // The Floquet estimate belongs to `periodic`.
        assert_eq!(cert.get("limit").is_some(), name == "periodic", "{name}");
        assert_eq!(
            report_rows(&report).contains(&name.to_string()),
            name != "pe" && name != "settle"
        );
        assert_eq!(report.contains("settle at ε"), name == "settle", "{name}");
        let others: Vec<String> = report_rows(&report)
            .into_iter()
            .filter(|r| r != name && r != "floquet")
            .collect();
        assert!(others.is_empty(), "{name}: report rows {others:?}");
        assert_eq!(
            report.contains("Lyapunov SDP"),
            name == "lyapunov",
            "{name}"
        );
        let c = check(&root, name);
        assert_eq!(code(&c), 0, "check {name}: {}", text(&c.stdout));
        assert!(text(&c.stdout).contains("holds    bounds: the claims are the ones asked for"));
    }
}

#[test]
fn combinations_and_the_implied_pe() {
    let root = scratch("combo");
    // `paper` alone computes and records pe too (the formula rests on it).
    let (report, cert) = certify(&root, Some("paper,pe"), &[], "pe-paper");
    assert_eq!(asked(&cert), ["pe", "paper"]);
    assert_eq!(claimed(&cert), ["paper"]);
    assert!(cert.get("limit").is_none());
    assert_eq!(report_rows(&report), ["paper"]);
    assert!(report.contains("paper     q ∈"));
    let c = check(&root, "pe-paper");
    assert_eq!(code(&c), 0, "{}", text(&c.stdout));
    // No transition was re-proved: the check has no transition claim either.
    assert!(!text(&c.stdout).contains("rates.gramian"));
    let (report, cert) = certify(&root, Some("periodic,gramian"), &[], "gp");
    assert_eq!(asked(&cert), ["pe", "gramian", "periodic"]);
    assert_eq!(claimed(&cert), ["gramian", "periodic"]);
    assert_eq!(report_rows(&report), ["gramian", "periodic", "floquet"]);
    assert!(!report.contains("paper     q ∈"));
    assert_eq!(code(&check(&root, "gp")), 0);
}

#[test]
fn unknown_and_inapplicable_names_are_bad_input() {
    let root = scratch("bad");
    let net = format!("{FIXTURE}/network.toml");
    for cmd in ["certify", "compare"] {
        let o = pecert(&root, &[cmd, &net, "--bounds", "pe,paperr"]);
        assert_eq!(code(&o), 2, "{cmd}");
        let err = text(&o.stderr);
        assert!(err.contains("--bounds"), "{cmd}: {err}");
        assert!(err.contains("paperr"), "{cmd}: {err}");
        for name in ALL {
            assert!(err.contains(name), "{cmd}: {name} not listed in {err}");
        }
    }
    let o = pecert(&root, &["compare", &net, "--bounds", "pe"]);
    assert_eq!(code(&o), 2);
    assert!(text(&o.stderr).contains("--bounds"), "{}", text(&o.stderr));
    let o = pecert(&root, &["certify", &net, "--bounds", "lyapunov"]);
    assert_eq!(code(&o), 2);
    assert!(
        text(&o.stderr).contains("--optimize"),
        "{}",
        text(&o.stderr)
    );
    let finite = "fixtures/finite-log/network.toml";
    let o = pecert(&root, &["certify", finite, "--bounds", "periodic"]);
    assert_eq!(code(&o), 2);
    assert!(
        text(&o.stderr).contains("periodic signals"),
        "{}",
        text(&o.stderr)
    );
    // The Lyapunov SDP asked for by name above its size limit is refused before any work.
    let o = pecert(
        &root,
        &[
            "certify",
            &net,
            "--optimize",
            "--bounds",
            "lyapunov",
            "--limit",
            "lyapunov_dim=2",
        ],
    );
    assert_eq!(code(&o), 2);
    assert!(
        text(&o.stderr).contains("lyapunov_dim"),
        "{}",
        text(&o.stderr)
    );
}

#[test]
fn compare_shows_only_the_bounds_asked_for() {
    let root = scratch("compare");
    let net = format!("{FIXTURE}/network.toml");
    let o = pecert(
        &root,
        &[
            "compare",
            &net,
            "--gains",
            "1,2",
            "--bounds",
            "paper,contraction",
            "--json",
            "-q",
        ],
    );
    assert_eq!(code(&o), 0, "{}", text(&o.stderr));
    let v: Value = serde_json::from_str(&text(&o.stdout)).unwrap();
    assert_eq!(v["computed"], json!(["paper", "contraction"]));
    for row in v["rows"].as_array().unwrap() {
        assert!(row["paper"]["lower"].as_f64().unwrap() > 0.0);
        assert!(row["contraction"]["lower"].as_f64().unwrap() > 0.0);
        for k in ["paper_best", "gramian", "periodic", "lyapunov", "floquet"] {
            assert!(row[k].is_null(), "{k} in {row}");
        }
    }
    let o = pecert(
        &root,
        &["compare", &net, "--gains", "1", "--bounds", "gramian", "-q"],
    );
    assert_eq!(code(&o), 0, "{}", text(&o.stderr));
    let table = text(&o.stdout);
    let heading = table
        .lines()
        .find(|l| l.starts_with("gain "))
        .expect("table heading");
    assert_eq!(
        heading.split_whitespace().collect::<Vec<_>>(),
        ["gain", "gramian"]
    );
    assert!(table.contains("`periodic` not in --bounds"), "{table}");
}

#[test]
fn a_tampered_asked_for_list_is_refused() {
    let root = scratch("tamper");
    let (_, cert) = certify(&root, Some("pe,paper"), &[], "base");
    let (_, full) = certify(&root, None, &[], "all");
    assert_eq!(code(&check(&root, "base")), 0);
    let refused = |name: &str, v: &Value, why: &str| {
        write(&root, name, v);
        let o = check(&root, name);
        let out = text(&o.stdout);
        assert_eq!(code(&o), 1, "{name}: {out}");
        let line = out
            .lines()
            .find(|l| l.contains("bounds: the claims are the ones asked for"))
            .unwrap_or_else(|| panic!("{name}: no bounds line in {out}"));
        assert!(
            line.contains("REFUSED") && line.contains(why),
            "{name}: {line}"
        );
    };
    // A claim dropped from the list.
    let mut v = cert.clone();
    v["bounds"]["asked"] = json!(["pe"]);
    refused("dropped", &v, "rates.paper is claimed but not asked for");
    // A bound added to the list but neither claimed nor declared unproved.
    let mut v = cert.clone();
    v["bounds"]["asked"] = json!(["pe", "paper", "gramian"]);
    refused("added", &v, "rates.gramian is asked for");
    // A true claim pasted in from another certificate, outside the list.
    let mut v = cert.clone();
    v["rates"]["contraction"] = full["rates"]["contraction"].clone();
    refused(
        "pasted",
        &v,
        "rates.contraction is claimed but not asked for",
    );
    // The Floquet estimate without `periodic`.
    let mut v = cert.clone();
    v["limit"] = full["limit"].clone();
    refused("floquet", &v, "limit.floquet");
    // Names that are no bounds, repeats, pe missing or unproved.
    let mut v = cert.clone();
    v["bounds"]["asked"] = json!(["pe", "paper", "mu1_program"]);
    refused("unknown", &v, "`mu1_program` is not a bound");
    let mut v = cert.clone();
    v["bounds"]["asked"] = json!(["paper", "pe"]);
    refused("order", &v, "in the order");
    let mut v = cert.clone();
    v["bounds"]["asked"] = json!(["paper"]);
    refused("no-pe", &v, "`pe` is claimed");
    let mut v = cert.clone();
    v["bounds"]["unproved"] = json!(["paper"]);
    refused("unproved", &v, "claimed but listed as unproved");
    // Declaring a claim unproved and dropping it is a weakening: accepted (no claim is false).
    let mut v = cert.clone();
    v["bounds"]["unproved"] = json!(["paper"]);
    v["rates"] = json!({});
    write(&root, "weakened", &v);
    assert_eq!(code(&check(&root, "weakened")), 0);
    // Without the list (a certificate written before --bounds) nothing is checked about it.
    let mut v = full.clone();
    v.as_object_mut().unwrap().remove("bounds");
    write(&root, "legacy", &v);
    let o = check(&root, "legacy");
    assert_eq!(code(&o), 0);
    assert!(!text(&o.stdout).contains("bounds:"));
}
