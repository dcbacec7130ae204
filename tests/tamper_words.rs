//! A claim is its numbers and its words: tampering with any text the checker vouches for —
//! a rate's statement, `assumptions.window_starts`, the notes, the estimate's label — is
//! refused, whatever the numbers say (issue E, item 1).
//!
//! Each test copies a checked-in certificate and its fixture into a fresh folder with the same
//! relative layout, edits one text, and checks the copy in-process.

use std::path::{Path, PathBuf};

use serde_json::{json, Value};

use pecert::app::{certify, CertifyArgs};
use pecert::certificate::{check_certificate, CheckReport};

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Copies `certificates/<fixture>.json` and `fixtures/<fixture>/` into a fresh folder.
fn scratch(test: &str, fixture: &str) -> PathBuf {
    let root = std::env::temp_dir().join(format!("pecert-words-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let fix = format!("fixtures/{fixture}");
    std::fs::create_dir_all(root.join("certificates")).unwrap();
    std::fs::create_dir_all(root.join(&fix)).unwrap();
    let cert = format!("certificates/{fixture}.json");
    std::fs::copy(repo().join(&cert), root.join(&cert)).unwrap();
    for f in ["network.toml", "weights.csv"] {
        std::fs::copy(repo().join(&fix).join(f), root.join(&fix).join(f)).unwrap();
    }
    root
}

fn read_json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn write_json(path: &Path, v: &Value) {
    std::fs::write(path, serde_json::to_string_pretty(v).unwrap() + "\n").unwrap();
}

fn text(v: &Value, ptr: &str) -> String {
    v.pointer(ptr)
        .unwrap_or_else(|| panic!("no {ptr}"))
        .as_str()
        .unwrap_or_else(|| panic!("{ptr} is not a string"))
        .to_string()
}

fn set(v: &mut Value, ptr: &str, x: Value) {
    *v.pointer_mut(ptr).unwrap_or_else(|| panic!("no {ptr}")) = x;
}

fn check_edited(path: &Path, edit: impl FnOnce(&mut Value)) -> CheckReport {
    let mut v = read_json(path);
    edit(&mut v);
    write_json(path, &v);
    check_certificate(path).unwrap_or_else(|e| panic!("not checkable: {e}"))
}

fn tampered(test: &str, fixture: &str, edit: impl FnOnce(&mut Value)) -> CheckReport {
    let root = scratch(test, fixture);
    check_edited(&root.join(format!("certificates/{fixture}.json")), edit)
}

fn show(report: &CheckReport) -> String {
    report.results.iter().map(|r| format!("  {r}\n")).collect()
}

/// Asserts that the claim starting with `claim` is refused for a reason containing `reason`.
fn refused(report: &CheckReport, claim: &str, reason: &str) {
    let hit = report
        .results
        .iter()
        .find(|r| r.claim.starts_with(claim) && r.refusal.is_some())
        .unwrap_or_else(|| panic!("no refused claim `{claim}…`:\n{}", show(report)));
    let why = hit.refusal.as_deref().unwrap();
    assert!(why.contains(reason), "`{}` refused for {why:?}", hit.claim);
}

#[test]
fn untampered_words_hold() {
    for fixture in ["paper-4-agents", "switching", "finite-log"] {
        let root = scratch("untampered", fixture);
        let report = check_edited(&root.join(format!("certificates/{fixture}.json")), |_| {});
        assert!(report.all_hold(), "{fixture}:\n{}", show(&report));
        assert!(
            report
                .results
                .iter()
                .filter(|r| r.claim.starts_with("rates."))
                .count()
                >= 4,
            "{fixture}: too few rate claims to test the statements"
        );
    }
}

/// The defect as found: the finite-log contraction statement restated for `x` (not `δ`) and
/// for all real times — false, since `x = 1` never decays — was accepted.
#[test]
fn false_statement_in_words_is_refused() {
    let report = tampered("x-norm", "finite-log", |v| {
        set(
            v,
            "/rates/contraction/statement",
            json!("‖x(t)‖₂ ≤ C·exp(−r·(t − t₀))·‖x(t₀)‖₂ for all real t₀ ≤ t"),
        )
    });
    refused(&report, "rates.contraction", "rates.contraction.statement");
}

/// Every rate statement of every checked-in certificate: any edit of the text is refused,
/// also the smallest (one character appended) and a swap of the time domain.
#[test]
fn every_rate_statement_edited_is_refused() {
    for fixture in ["paper-4-agents", "switching", "finite-log"] {
        let original = read_json(&repo().join(format!("certificates/{fixture}.json")));
        let names: Vec<String> = original["rates"]
            .as_object()
            .unwrap()
            .keys()
            .cloned()
            .collect();
        for name in names {
            let ptr = format!("/rates/{name}/statement");
            let words = text(&original, &ptr);
            let swapped = if words.contains("all real t₀ ≤ t") {
                words.replace("all real t₀ ≤ t", "all t_0 ≤ t₀ ≤ t ≤ t_N")
            } else {
                words.replace("all t_0 ≤ t₀ ≤ t ≤ t_N", "all real t₀ ≤ t")
            };
            assert_ne!(
                swapped, words,
                "{fixture} {name}: no time domain in {words}"
            );
            for edited in [format!("{words}."), swapped, String::new()] {
                let report = tampered(&format!("stmt-{name}"), fixture, |v| {
                    set(v, &ptr, json!(edited))
                });
                refused(&report, &format!("rates.{name}"), "statement");
            }
        }
    }
}

/// A periodic `window_starts` text on a finite horizon (one of the 261 accepted mutants).
#[test]
fn periodic_window_starts_on_a_finite_horizon_is_refused() {
    let periodic_text = text(
        &read_json(&repo().join("certificates/paper-4-agents.json")),
        "/assumptions/window_starts",
    );
    let report = tampered("starts-finite", "finite-log", |v| {
        set(v, "/assumptions/window_starts", json!(periodic_text))
    });
    refused(&report, "assumption: hold", "assumptions.window_starts");
}

#[test]
fn finite_window_starts_on_periodic_signals_is_refused() {
    let finite_text = text(
        &read_json(&repo().join("certificates/finite-log.json")),
        "/assumptions/window_starts",
    );
    let report = tampered("starts-periodic", "paper-4-agents", |v| {
        set(v, "/assumptions/window_starts", json!(finite_text))
    });
    refused(&report, "assumption: hold", "assumptions.window_starts");
}

/// `paper_best` names its tree in words: a statement naming another tree is refused.
#[test]
fn paper_best_statement_naming_another_tree_is_refused() {
    let report = tampered("best-tree", "paper-4-agents", |v| {
        let words = text(v, "/rates/paper_best/statement");
        let tree: Vec<String> = v["rates"]["paper_best"]["witness"]["paper_best"]["tree"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_str().unwrap().to_string())
            .collect();
        let other = words.replace(&tree.join(","), "e1,e2,e3");
        assert_ne!(other, words);
        set(v, "/rates/paper_best/statement", json!(other));
    });
    refused(&report, "rates.paper_best", "statement");
}

/// The Floquet number is an estimate and must say so.
#[test]
fn floquet_label_claiming_a_bound_is_refused() {
    let report = tampered("floquet", "paper-4-agents", |v| {
        set(
            v,
            "/limit/floquet/note",
            json!("proved upper bound on every uniform rate"),
        )
    });
    refused(&report, "words:", "limit.floquet.note");
}

#[test]
fn invented_note_is_refused() {
    let report = tampered("note-added", "paper-4-agents", |v| {
        v["notes"] = json!(["every rate above is the best possible"]);
    });
    refused(&report, "words:", "no note follows");
}

/// At T = π the paper's example has a window with no spanning set of active edges: μ₁ = 0 and
/// the certificate says so in a note. The note must name the window the checker finds.
#[test]
fn silent_window_note_is_rebuilt_and_a_changed_one_refused() {
    let root = scratch("silent", "paper-4-agents");
    let out = root.join("certificates/silent.json");
    let net = root.join("fixtures/paper-4-agents/network.toml");
    let args = CertifyArgs {
        network: net,
        window: Some(std::f64::consts::PI.to_string()),
        out: Some(out.clone()),
        ..Default::default()
    };
    let certified = certify(&args).expect("certify at T = π");
    std::fs::write(
        &out,
        serde_json::to_string_pretty(&certified.certificate).unwrap(),
    )
    .unwrap();
    let original = read_json(&out);
    let note = text(&original, "/notes/0");
    assert!(note.starts_with("μ₁ = 0"), "{note}");
    let report = check_edited(&out, |_| {});
    assert!(report.all_hold(), "{}", show(&report));
    let report = check_edited(&out, |v| {
        set(v, "/notes/0", json!(note.replace("μ₁ = 0", "μ₁ > 0")))
    });
    refused(&report, "words:", "the notes must be exactly");
    write_json(&out, &original);
    let report = check_edited(&out, |v| v["notes"] = json!([]));
    refused(&report, "words:", "the notes must be exactly");
}

/// The certificate's `name` says which network it is about (found by the mutation suite).
#[test]
fn certificate_name_of_another_network_is_refused() {
    let report = tampered("name", "paper-4-agents", |v| {
        set(v, "/name", json!("switching"))
    });
    refused(
        &report,
        "inputs parsed are the certified ones",
        "name `switching`",
    );
}
