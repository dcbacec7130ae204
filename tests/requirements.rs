//! Requirements (`[require]` of the network file): parsed exactly and refused with a located
//! error when malformed (exit 2, naming the field); judged by `certify` (exit 1 when one is not
//! met, the certificate still written with the verdicts) and again by `check` from the claims
//! it accepted (exit 1 when one is not met, even if every claim holds), which refuses recorded
//! verdicts that are not the ones the accepted claims give.
//!
//! The network of the end-to-end tests is two agents joined by one edge of constant weight 1,
//! gain 1: `δ(t) = e^{−2(t−s)}δ(s)` exactly (`Lδ = 2δ` on `1⊥`), so no valid rate exceeds 2 and
//! the worst-case settling time to `ε` is `ln(1/ε)/2` — known without pecert.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::{json, Value};

use pecert::app::{self, settle_eps};
use pecert::certificate::format::{
    Bound, RateClaim, Required, RequiredSettle, RequiredValue, SettleClaim, SettleWitness,
};
use pecert::certificate::requirements::{self, verdict};
use pecert::certificate::{check_certificate, CheckReport};
use pecert::model::{load_network, parse_decimal, InputError, Location};

/// Lines 1–9; a `[require]` section appended starts at line 10.
const NET: &str = "name = \"two\"\ngain = 1\nnodes = [\"a\", \"b\"]\nedges = [[\"a\", \"b\"]]\n\n\
                   [signals]\nfile = \"w.csv\"\nend = 1\nperiodic = true\n";
const CSV: &str = "t,e1\n0,1\n0.5,1\n";

fn folder(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pecert-require-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Writes the network with `require` appended (and its signals) into a fresh folder.
fn write(test: &str, require: &str) -> PathBuf {
    let dir = folder(test);
    std::fs::write(dir.join("network.toml"), format!("{NET}{require}")).unwrap();
    std::fs::write(dir.join("w.csv"), CSV).unwrap();
    dir.join("network.toml")
}

fn refused(test: &str, require: &str) -> InputError {
    match load_network(&write(test, require)) {
        Ok(_) => panic!("{test}: loaded, expected a refusal"),
        Err(e) => e,
    }
}

fn field(name: &str, line: usize) -> Location {
    Location::Field {
        field: name.into(),
        line: Some(line),
    }
}

fn has(e: &InputError, phrase: &str) {
    assert!(e.message.contains(phrase), "expected {phrase:?} in: {e}");
}

/// Runs the binary in `dir` (check reads inputs only inside its working directory's tree):
/// (exit code, stdout, stderr).
fn run(dir: &Path, args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_pecert"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run pecert");
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    (out.status.code().expect("exit code"), stdout, stderr)
}

fn read_json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn write_json(path: &Path, v: &Value) {
    std::fs::write(path, serde_json::to_string_pretty(v).unwrap() + "\n").unwrap();
}

/// Certifies the two-agent network with `require` into `c.json` beside it; returns the
/// certificate's path, the exit code and stdout.
fn certified(test: &str, require: &str) -> (PathBuf, i32, String) {
    let net = write(test, require);
    let dir = net.parent().unwrap().to_path_buf();
    let (code, stdout, stderr) = run(&dir, &["certify", "network.toml", "--out", "c.json", "-q"]);
    assert_ne!(code, 2, "{stderr}");
    (dir.join("c.json"), code, stdout)
}

fn show(r: &CheckReport) -> String {
    let mut s: String = r.results.iter().map(|c| format!("  {c}\n")).collect();
    s.extend(r.requirements.iter().map(|q| format!("  {q}\n")));
    s
}

/// The refusal of the requirements claim, if any.
fn requirements_refusal(r: &CheckReport) -> Option<String> {
    r.results
        .iter()
        .find(|c| c.claim.starts_with("requirements:"))
        .unwrap_or_else(|| panic!("no requirements claim:\n{}", show(r)))
        .refusal
        .clone()
}

fn next_down(x: f64) -> f64 {
    f64::from_bits(x.to_bits() - 1)
}

// ---------------------------------------------------------------------------------------------
// Parsing

#[test]
fn requirements_are_parsed_exactly_and_kept_as_written() {
    let net = load_network(&write(
        "parsed",
        "[require]\nrate = 0.5\nsettle = [{ eps = 1e-3, within = 10.0 }, { eps = 0.1, within = 2 }]\n",
    ))
    .unwrap();
    let r = &net.require;
    assert_eq!(r.len(), 3);
    let rate = r.rate.as_ref().unwrap();
    assert_eq!(rate.written, "0.5");
    assert!(rate.value.enclosure.is_singleton() && rate.value.nearest == 0.5);
    assert_eq!(r.settle[0].eps.written, "1e-3");
    assert_eq!(r.settle[0].within.written, "10.0");
    assert_eq!(r.settle[1].within.written, "2");
    // 1/10 lies strictly between the binary64 below 0.1 and 0.1f64 = 0.1000000000000000055…
    let e = r.settle[1].eps.value.enclosure;
    assert_eq!((e.inf(), e.sup()), (next_down(0.1), 0.1));
    // The format records the same: the text and both ends.
    let req = requirements::required(r);
    assert_eq!(
        req[2],
        Required::Settle(RequiredSettle {
            eps: RequiredValue {
                written: "0.1".into(),
                lower: next_down(0.1),
                upper: 0.1
            },
            within: RequiredValue {
                written: "2".into(),
                lower: 2.0,
                upper: 2.0
            },
        })
    );
    // Without [require], nothing is required.
    assert!(load_network(&write("none", "")).unwrap().require.is_empty());
}

#[test]
fn settle_items_may_be_written_as_tables() {
    let net = load_network(&write(
        "tables",
        "[[require.settle]]\neps = 1e-6\nwithin = 30\n\n[[require.settle]]\neps = 0.01\nwithin = 5.5\n",
    ))
    .unwrap();
    let s = &net.require.settle;
    assert_eq!(s.len(), 2);
    assert!(net.require.rate.is_none());
    assert_eq!(
        (s[0].eps.written.as_str(), s[1].within.written.as_str()),
        ("1e-6", "5.5")
    );
}

#[test]
fn out_of_range_values_are_refused_naming_the_field_and_line() {
    for (require, name, line, phrase) in [
        ("[require]\nrate = 0\n", "require.rate", 11, "> 0"),
        ("[require]\nrate = -0.5\n", "require.rate", 11, "> 0"),
        ("[require]\nrate = \"fast\"\n", "require.rate", 11, "expected a number"),
        ("[require]\nrate = nan\n", "require.rate", 11, "finite"),
        (
            "[require]\nsettle = [{ eps = 1, within = 1 }]\n",
            "require.settle[0].eps",
            11,
            "ε must be > 0 and < 1",
        ),
        (
            "[require]\nsettle = [{ eps = 0, within = 1 }]\n",
            "require.settle[0].eps",
            11,
            "ε must be > 0 and < 1",
        ),
        (
            "[require]\nsettle = [\n  { eps = 0.5, within = 1 },\n  { eps = 0.5, within = 0 },\n]\n",
            "require.settle[1].within",
            13,
            "> 0",
        ),
        (
            "[require]\nsettle = [{ eps = 0.5, within = true }]\n",
            "require.settle[0].within",
            11,
            "expected a number",
        ),
        (
            "[require]\nsettle = [{ eps = 0.5 }]\n",
            "require.settle[0].within",
            11,
            "missing field `require.settle[0].within`",
        ),
        (
            "[[require.settle]]\nwithin = 3\n",
            "require.settle[0].eps",
            10,
            "missing field `require.settle[0].eps`",
        ),
    ] {
        let e = refused("range", require);
        assert_eq!(e.location, field(name, line), "{require}: {e}");
        has(&e, phrase);
        assert!(e.file.ends_with("network.toml"), "{e}");
    }
}

#[test]
fn unknown_keys_and_wrong_types_are_refused_at_their_line_and_column() {
    for (require, line, phrase) in [
        ("[require]\nrates = 0.5\n", 11, "unknown field `rates`"),
        (
            "[require]\nsettle = [{ eps = 0.5, within = 1, by = 2 }]\n",
            11,
            "unknown field `by`",
        ),
        ("[require]\nsettle = 5\n", 11, "require.settle"),
        ("[require]\nsettle = [5]\n", 11, "require.settle"),
    ] {
        let e = refused("keys", require);
        match e.location {
            Location::Line { line: l, .. } => assert_eq!(l, line, "{require}: {e}"),
            _ => panic!("{require}: not located by line: {e}"),
        }
        has(&e, phrase);
    }
    // Not a table: `require = 3` above [signals].
    let net = write("keys_table", "");
    std::fs::write(&net, format!("require = 3\n{NET}")).unwrap();
    let e = load_network(&net).unwrap_err();
    assert_eq!(
        e.location,
        Location::Line {
            line: 1,
            column: Some(11)
        },
        "{e}"
    );
    has(&e, "expected a table [require]");
}

#[test]
fn the_cli_exits_2_naming_the_file_line_and_field() {
    let net = write(
        "cli",
        "[require]\nrate = 1\nsettle = [{ eps = 2e-3, within = 1 }, { eps = 1.5, within = 1 }]\n",
    );
    let (code, _, stderr) = run(net.parent().unwrap(), &["certify", "network.toml"]);
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("network.toml:12: field `require.settle[1].eps`: ε must be > 0 and < 1"),
        "{stderr}"
    );
    let net = write("cli_key", "[require]\nrate = 1\nwithin = 3\n");
    let (code, _, stderr) = run(net.parent().unwrap(), &["certify", "network.toml"]);
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("network.toml:12:1: unknown field `within`"),
        "{stderr}"
    );
}

// ---------------------------------------------------------------------------------------------
// Verdicts, on hand-made claims

fn value(text: &str) -> RequiredValue {
    let d = parse_decimal(text).unwrap();
    RequiredValue {
        written: text.into(),
        lower: d.enclosure.inf(),
        upper: d.enclosure.sup(),
    }
}

fn settle_claim(eps: f64, upper: f64) -> SettleClaim {
    SettleClaim {
        eps,
        time: Bound { lower: 0.0, upper },
        statement: String::new(),
        witness: SettleWitness {
            substeps: 1,
            below: None,
        },
    }
}

fn rate_claim(lower: f64) -> RateClaim {
    RateClaim {
        lower,
        upper: lower,
        constant: Bound {
            lower: 1.0,
            upper: 1.0,
        },
        statement: String::new(),
        witness: None,
    }
}

fn settle_required(eps: &str, within: &str) -> Required {
    Required::Settle(RequiredSettle {
        eps: value(eps),
        within: value(within),
    })
}

#[test]
fn a_settle_requirement_is_met_by_a_small_enough_eps_within_the_time() {
    let r = settle_required("1e-3", "10");
    let met = settle_claim(1e-3, 9.5);
    let eps_too_large = settle_claim(1e-2, 1.0);
    let too_long = settle_claim(1e-6, 12.0);
    // Met: ε = 1e-3 ≤ 1e-3 — the binary64 1e-3 is above the decimal, and certify writes the
    // largest binary64 below it, which is what this claim has.
    let met = settle_claim(next_down(1e-3), met.time.upper);
    let v = verdict(&r, true, &[], &[(0, &eps_too_large), (1, &met)]);
    assert!(v.met, "{v:?}");
    assert_eq!(v.by.as_deref(), Some("settle[1]"));
    assert!(v.reason.is_none());
    // ε too large: 1e-2 > 1e-3, and the binary64 1e-3 itself is above the decimal 1e-3.
    let v = verdict(
        &r,
        true,
        &[],
        &[(0, &eps_too_large), (1, &settle_claim(1e-3, 1.0))],
    );
    assert!(!v.met && v.by.is_none(), "{v:?}");
    assert_eq!(
        v.reason.as_deref(),
        Some("no settle claim for an ε ≤ 1e-3 is proved")
    );
    // Time too long: ε = 1e-6 is small enough, 12 > 10.
    let v = verdict(&r, false, &[], &[(0, &eps_too_large), (3, &too_long)]);
    assert!(!v.met, "{v:?}");
    assert_eq!(
        v.reason.as_deref(),
        Some(
            "the shortest proved settling time for an ε ≤ 1e-3 is settle[3].time.upper = 12, \
             above 10"
        )
    );
    // Of two claims that meet it, the shorter time is named.
    let short = settle_claim(1e-4, 3.0);
    let v = verdict(&r, true, &[], &[(0, &met), (1, &short)]);
    assert_eq!(v.by.as_deref(), Some("settle[1]"));
    // `within` is compared exactly too: 0.1f64 is above the decimal 0.1.
    let r = settle_required("0.5", "0.1");
    assert!(!verdict(&r, true, &[], &[(0, &settle_claim(0.5, 0.1))]).met);
    assert!(verdict(&r, true, &[], &[(0, &settle_claim(0.5, next_down(0.1)))]).met);
}

#[test]
fn a_rate_requirement_is_met_by_a_lower_bound_at_least_the_decimal() {
    let r = Required::Rate(value("0.1"));
    // 0.1f64 = 0.1000000000000000055… ≥ 1/10; the binary64 below it is < 1/10.
    let (above, below) = (rate_claim(0.1), rate_claim(next_down(0.1)));
    let rates = vec![("rates.paper".to_string(), &below)];
    let v = verdict(&r, true, &rates, &[]);
    assert!(!v.met);
    assert_eq!(
        v.reason.as_deref(),
        Some(&*format!(
            "the largest proved rate is rates.paper.lower = {}, below 0.1",
            next_down(0.1)
        ))
    );
    let rates = vec![
        ("rates.paper".to_string(), &below),
        ("rates.contraction".to_string(), &above),
    ];
    let v = verdict(&r, true, &rates, &[]);
    assert!(v.met);
    assert_eq!(v.by.as_deref(), Some("rates.contraction"));
    let v = verdict(&r, true, &[], &[]);
    assert_eq!(v.reason.as_deref(), Some("no rate claim is proved"));
}

// ---------------------------------------------------------------------------------------------
// --eps

#[test]
fn the_settle_eps_are_the_flag_s_then_the_required_ones() {
    let net = load_network(&write(
        "eps",
        "[require]\nsettle = [{ eps = 0.001, within = 1 }, { eps = 0.5, within = 1 }, \
         { eps = 0.5, within = 2 }]\n",
    ))
    .unwrap();
    let flag: Vec<_> = ["1e-3", "1e-6"]
        .iter()
        .map(|t| app::parse_eps(t).unwrap())
        .collect();
    let eps: Vec<f64> = settle_eps(&flag, &net).iter().map(|d| d.nearest).collect();
    // 0.001 is the same ε as 1e-3; 0.5 is required twice and computed once.
    assert_eq!(eps, [1e-3, 1e-6, 0.5]);
    assert_eq!(settle_eps(&[], &net).len(), 2);
}

#[test]
fn bad_eps_lists_are_refused_naming_the_flag() {
    let net = write("eps_cli", "");
    for bad in ["0", "1", "-1e-3", "abc", "1e-3,,1e-6", "inf"] {
        let (code, _, stderr) = run(
            net.parent().unwrap(),
            &["certify", "network.toml", "--eps", bad],
        );
        assert_eq!(code, 2, "--eps {bad}: {stderr}");
        assert!(stderr.contains("'--eps <LIST>'"), "--eps {bad}: {stderr}");
    }
}

// ---------------------------------------------------------------------------------------------
// certify and check, end to end

#[test]
fn a_met_rate_requirement_passes_certify_and_check() {
    let (cert, code, stdout) = certified("met", "[require]\nrate = 1.9\n");
    assert_eq!(code, 0, "{stdout}");
    assert!(stdout.contains("requirements ([require] of the network file): 1 of 1 met"));
    let v = read_json(&cert);
    let r = &v["requirements"][0];
    assert_eq!(r["met"], json!(true));
    assert_eq!(r["require"]["rate"]["written"], json!("1.9"));
    // The claim named does prove a rate ≥ 1.9 (and ≤ 2, the exact rate).
    let by = r["by"].as_str().unwrap();
    let key = by.strip_prefix("rates.").unwrap();
    let lower = v["rates"][key]["lower"].as_f64().unwrap();
    assert!((1.9..=2.0).contains(&lower), "{by}.lower = {lower}");
    let report = check_certificate(&cert).unwrap();
    assert!(report.passed(), "{}", show(&report));
    assert_eq!(report.requirements.len(), 1);
    assert_eq!(report.requirements[0].by.as_deref(), Some(by));
    let (code, out, _) = run(cert.parent().unwrap(), &["check", "c.json"]);
    assert_eq!(code, 0, "{out}");
    assert!(
        out.contains("  met      require rate ≥ 1.9: by rates."),
        "{out}"
    );
    assert!(out.contains("; 1 requirements, 0 unmet"), "{out}");
}

#[test]
fn unmet_requirements_are_exit_1_and_still_written() {
    // No valid rate exceeds 2, and δ decays at exactly rate 2, so T*(1e-3) = ln(1000)/2 ≈ 3.45
    // is more than 3 s.
    let (cert, code, stdout) = certified(
        "unmet",
        "[require]\nrate = 2.5\nsettle = [{ eps = 1e-3, within = 3.0 }]\n",
    );
    assert_eq!(code, 1, "{stdout}");
    assert!(stdout.contains("certificate written to c.json"), "{stdout}");
    assert!(stdout.contains("0 of 2 met"), "{stdout}");
    assert!(stdout.contains("  UNMET    rate ≥ 2.5: the largest proved rate is rates."));
    let v = read_json(&cert);
    let req = v["requirements"].as_array().unwrap();
    assert_eq!(req.len(), 2);
    assert!(req
        .iter()
        .all(|r| r["met"] == json!(false) && r.get("by").is_none()));
    let reason = req[1]["reason"].as_str().unwrap();
    assert!(
        reason.starts_with(
            "the shortest proved settling time for an ε ≤ 1e-3 is settle[0].time.upper = "
        ) && reason.ends_with(", above 3.0"),
        "{reason}"
    );
    // The settling time claimed encloses the exact ln(1000)/2 (and is within 2 % of it).
    let t = &v["settle"][0]["time"];
    let exact = 1000f64.ln() / 2.0;
    let (lo, up) = (t["lower"].as_f64().unwrap(), t["upper"].as_f64().unwrap());
    assert!(
        lo <= exact && exact <= up && up <= 1.02 * exact,
        "[{lo}, {up}] vs {exact}"
    );
    // check: every claim holds, the requirements are not met: exit 1.
    let report = check_certificate(&cert).unwrap();
    assert!(report.all_hold(), "{}", show(&report));
    assert!(!report.requirements_met() && !report.passed());
    let (code, out, _) = run(cert.parent().unwrap(), &["check", "c.json"]);
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("  UNMET    require settle to ε = 1e-3 within 3.0: the shortest proved"));
    assert!(out.contains("FAILED: "), "{out}");
    assert!(out.contains(" 0 refused; 2 requirements, 2 unmet"), "{out}");
}

/// Certifies with a met rate and an unmet settle requirement (within 3 s, T* ≈ 3.45 s), edits
/// the certificate, checks.
fn tampered(test: &str, edit: impl FnOnce(&mut Value)) -> CheckReport {
    let (cert, code, _) = certified(
        test,
        "[require]\nrate = 1.9\nsettle = [{ eps = 1e-3, within = 3.0 }]\n",
    );
    assert_eq!(code, 1);
    let mut v = read_json(&cert);
    edit(&mut v);
    write_json(&cert, &v);
    check_certificate(&cert).unwrap()
}

/// Records `requirements[i]` as met by `by`.
fn record_met(v: &mut Value, i: usize, by: &str) {
    let r = v["requirements"][i].as_object_mut().unwrap();
    r.insert("met".into(), json!(true));
    r.insert("by".into(), json!(by));
    r.remove("reason");
}

#[test]
fn a_flipped_verdict_is_refused() {
    let r = tampered("flip", |v| {
        record_met(v, 1, "settle[0]");
    });
    let why = requirements_refusal(&r).expect("refused");
    assert!(why.contains("requirements[1].met is true"), "{why}");
    let r = tampered("flip_rate", |v| v["requirements"][0]["met"] = json!(false));
    let why = requirements_refusal(&r).expect("refused");
    assert!(why.contains("requirements[0].met is false"), "{why}");
    // The derived verdicts stand whatever was recorded.
    assert!(r.requirements[0].met() && !r.requirements[1].met());
}

#[test]
fn requirements_other_than_the_network_file_s_are_refused() {
    let r = tampered("within", |v| {
        v["requirements"][1]["require"]["settle"]["within"]["written"] = json!("20");
    });
    let why = requirements_refusal(&r).expect("refused");
    assert!(
        why.contains("requirements[1].require is not the network file's requirement settle to ε = 1e-3 within 3.0"),
        "{why}"
    );
    let r = tampered("within_value", |v| {
        v["requirements"][1]["require"]["settle"]["within"]["lower"] = json!(20.0);
    });
    assert!(requirements_refusal(&r).is_some());
    let r = tampered("dropped", |v| {
        v["requirements"].as_array_mut().unwrap().pop();
    });
    let why = requirements_refusal(&r).expect("refused");
    assert!(why.contains("records 1 requirements"), "{why}");
    let r = tampered("statement", |v| {
        v["requirements"][0]["statement"] = json!("anything goes");
    });
    assert!(requirements_refusal(&r).unwrap().contains("statement"));
    let r = tampered("reason", |v| {
        v["requirements"][1]["reason"] = json!("deferred");
    });
    assert!(requirements_refusal(&r).unwrap().contains("reason"));
}

#[test]
fn a_requirement_is_met_only_by_an_accepted_claim_that_meets_it() {
    // rates.paper proves ≈ 0.29 < 1.9.
    let r = tampered("by_paper", |v| {
        v["requirements"][0]["by"] = json!("rates.paper");
    });
    let why = requirements_refusal(&r).expect("refused");
    assert!(
        why.contains("`rates.paper` is not an accepted claim"),
        "{why}"
    );
    // Another claim that meets it is as good (the verdict is not which claim is best).
    let r = tampered("by_periodic", |v| {
        v["requirements"][0]["by"] = json!("rates.periodic");
    });
    assert_eq!(requirements_refusal(&r), None, "{}", show(&r));
    // A false claim is refused, and does not count: 2.5 cannot be proved.
    let r = tampered("false_claim", |v| {
        let by = v["requirements"][0]["by"].as_str().unwrap().to_string();
        let key = by.strip_prefix("rates.").unwrap().to_string();
        v["rates"][key]["lower"] = json!(2.5);
    });
    let why = requirements_refusal(&r).expect("refused");
    assert!(why.contains("is not an accepted claim"), "{why}");
    // A false settle claim (δ shrinks by e^{−2} ≈ 0.14 in time 1, not by 1e-3) does not meet
    // the settle requirement, whatever the certificate records.
    let r = tampered("false_settle", |v| {
        v["settle"] = json!([{
            "eps": 0.001,
            "time": {"lower": 0.0, "upper": 1.0},
            "statement": "",
            "witness": {"substeps": 1}
        }]);
        record_met(v, 1, "settle[0]");
    });
    assert!(r
        .results
        .iter()
        .any(|c| c.claim.starts_with("settle[0]") && c.refusal.is_some()));
    assert!(requirements_refusal(&r).is_some(), "{}", show(&r));
    assert!(!r.requirements[1].met());
}

#[test]
fn requirements_without_a_require_section_are_refused() {
    let (cert, code, _) = certified("no_section", "");
    assert_eq!(code, 0);
    let mut v = read_json(&cert);
    assert!(v.get("requirements").is_none());
    v["requirements"] = json!([{
        "require": {"rate": {"written": "1", "lower": 1.0, "upper": 1.0}},
        "statement": pecert::certificate::statements::required_rate("1", true),
        "met": true,
        "by": "rates.contraction"
    }]);
    write_json(&cert, &v);
    let r = check_certificate(&cert).unwrap();
    let why = requirements_refusal(&r).expect("refused");
    assert!(why.contains("has 0"), "{why}");
    assert!(r.requirements.is_empty());
}

/// On the finite log at k = 20 only the envelope proves a Euclidean rate above 5 (the grid
/// contraction is past the precision floor): the rate requirement is met by `envelope.rate`,
/// and not once that claim is refused.
#[test]
fn a_rate_requirement_can_be_met_by_the_envelope_rate() {
    let dir = folder("envelope-rate");
    let fixture = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/finite-log");
    let toml = std::fs::read_to_string(fixture.join("network.toml"))
        .unwrap()
        .replace("gain = 1.0", "gain = 20.0");
    assert!(toml.contains("gain = 20.0"));
    std::fs::write(
        dir.join("network.toml"),
        format!("{toml}\n[require]\nrate = 5.0\n"),
    )
    .unwrap();
    std::fs::copy(fixture.join("weights.csv"), dir.join("weights.csv")).unwrap();
    let (code, _, stderr) = run(&dir, &["certify", "network.toml", "--out", "c.json", "-q"]);
    assert_eq!(code, 0, "{stderr}");
    let path = dir.join("c.json");
    let v = read_json(&path);
    assert!(v["rates"].get("contraction").is_none());
    assert_eq!(v["requirements"][0]["met"], true);
    assert_eq!(v["requirements"][0]["by"], "envelope.rate");
    let report = check_certificate(&path).unwrap();
    assert!(report.all_hold(), "{}", show(&report));
    // The envelope's rate raised beyond what its steps prove: the envelope is refused, and
    // the verdict "met by envelope.rate" no longer follows from the accepted claims.
    let mut v = read_json(&path);
    let r = v["envelope"]["rate"]["rate"].as_f64().unwrap();
    v["envelope"]["rate"]["rate"] = json!(r * 1.01);
    write_json(&path, &v);
    let report = check_certificate(&path).unwrap();
    assert!(!report.all_hold());
    assert!(requirements_refusal(&report).is_some(), "{}", show(&report));
}
