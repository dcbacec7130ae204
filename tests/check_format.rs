//! `pecert check --format json|junit`: the same verdicts as the text report, in a JSON object
//! with a `version` and in JUnit XML (one test case per claim and per requirement, refusals and
//! unmet requirements as failures with the reason, an unreadable certificate as an error),
//! parsed back here with serde_json and roxmltree.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::{json, Value};

use pecert::report::check::xml_escape;

/// Two agents, one edge of weight 1, gain 1, with a met rate requirement (the exact rate is 2)
/// and a settle requirement no claim can meet (δ decays at rate 2: T*(1e-3) = ln(1000)/2 ≈ 3.45 > 1).
const NET: &str = "name = \"two\"\ngain = 1\nnodes = [\"a\", \"b\"]\nedges = [[\"a\", \"b\"]]\n\n\
                   [signals]\nfile = \"w.csv\"\nend = 1\nperiodic = true\n\n[require]\nrate = 1.9\n";
const CSV: &str = "t,e1\n0,1\n0.5,1\n";

fn run(dir: &Path, args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_pecert"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run pecert");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    (
        out.status.code().expect("exit code"),
        String::from_utf8_lossy(&out.stdout).into_owned(),
    )
}

fn read_json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn write_json(path: &Path, v: &Value) {
    std::fs::write(path, serde_json::to_string_pretty(v).unwrap() + "\n").unwrap();
}

/// A folder with the network (`require` appended to the rate requirement), `good.json`
/// certified from it, `bad.json` (the claim meeting the rate requirement raised to 2.5, which
/// no valid claim reaches) and `broken.json` (`{`).
fn scene(test: &str, require: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("pecert-check-format-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("network.toml"), format!("{NET}{require}")).unwrap();
    std::fs::write(dir.join("w.csv"), CSV).unwrap();
    let (code, out) = run(
        &dir,
        &["certify", "network.toml", "--out", "good.json", "-q"],
    );
    assert_ne!(code, 2, "{out}");
    let mut v = read_json(&dir.join("good.json"));
    let by = v["requirements"][0]["by"].as_str().unwrap().to_string();
    let key = by.strip_prefix("rates.").unwrap().to_string();
    v["rates"][key]["lower"] = json!(2.5);
    write_json(&dir.join("bad.json"), &v);
    std::fs::write(dir.join("broken.json"), "{").unwrap();
    dir
}

/// The claim and requirement lines of the text report of one certificate, as (ok, text).
fn text_lines(text: &str, cert: &str) -> Vec<(bool, String)> {
    let mut lines = text.lines().skip_while(|l| *l != cert).skip(1);
    let mut out = Vec::new();
    for l in lines.by_ref() {
        let Some(l) = l.strip_prefix("  ") else { break };
        for (prefix, ok) in [
            ("holds    ", true),
            ("met      ", true),
            ("REFUSED  ", false),
            ("UNMET    ", false),
        ] {
            if let Some(rest) = l.strip_prefix(prefix) {
                out.push((ok, rest.to_string()));
            }
        }
    }
    out
}

#[test]
fn the_json_report_has_a_version_and_the_text_report_s_verdicts() {
    let dir = scene("json", "settle = [{ eps = 1e-3, within = 1.0 }]\n");
    let certs = ["good.json", "bad.json", "broken.json"];
    let (code, out) = run(&dir, &[&["check", "--format", "json"][..], &certs].concat());
    assert_eq!(code, 2, "the worst code wins: {out}");
    let report: Value = serde_json::from_str(&out).expect("the report is JSON");
    assert_eq!(report["version"], json!("pecert-check-report/1"));
    assert_eq!(report["exit_code"], json!(2));
    let (text_code, text) = run(&dir, &[&["check"][..], &certs].concat());
    assert_eq!(text_code, code);
    let list = report["certificates"].as_array().unwrap();
    assert_eq!(list.len(), 3);
    for (c, name) in list.iter().zip(certs) {
        assert_eq!(c["path"], json!(name));
        let mut lines: Vec<(bool, String)> = Vec::new();
        for claim in c["claims"].as_array().unwrap() {
            let ok = claim["ok"].as_bool().unwrap();
            assert_eq!(ok, claim["reason"].is_null(), "{claim}");
            let t = claim["claim"].as_str().unwrap();
            lines.push(match claim["reason"].as_str() {
                None => (true, t.to_string()),
                Some(r) => (false, format!("{t}: {r}")),
            });
        }
        for q in c["requirements"].as_array().unwrap() {
            let met = q["met"].as_bool().unwrap();
            let r = q["requirement"].as_str().unwrap();
            lines.push(if met {
                (
                    true,
                    format!("require {r}: by {}", q["by"].as_str().unwrap()),
                )
            } else {
                assert!(q["by"].is_null());
                (
                    false,
                    format!("require {r}: {}", q["reason"].as_str().unwrap()),
                )
            });
        }
        assert_eq!(lines, text_lines(&text, name), "{name}");
    }
    // good: every claim holds; the settle requirement (within 1 s) is not met.
    assert_eq!(list[0]["status"], json!("failed"));
    assert!(list[0]["claims"]
        .as_array()
        .unwrap()
        .iter()
        .all(|c| c["ok"] == json!(true)));
    let req = list[0]["requirements"].as_array().unwrap();
    assert_eq!(req.len(), 2);
    assert_eq!(
        (req[0]["met"].clone(), req[1]["met"].clone()),
        (json!(true), json!(false))
    );
    // bad: the raised claim and the recorded verdict resting on it are refused.
    let refused: Vec<&str> = list[1]["claims"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["ok"] == json!(false))
        .map(|c| c["reason"].as_str().unwrap())
        .collect();
    assert_eq!(refused.len(), 2, "{refused:?}");
    assert!(refused[0].starts_with("rate proved only ≥ "), "{refused:?}");
    assert!(
        refused[1].contains("is not an accepted claim that meets it"),
        "{refused:?}"
    );
    // broken: an error, no claims.
    assert_eq!(list[2]["status"], json!("error"));
    assert!(list[2]["error"]
        .as_str()
        .unwrap()
        .contains("not a pecert certificate"));
    // Only good.json: exit 1 (a requirement is not met although every claim holds).
    let (code, out) = run(&dir, &["check", "--format", "json", "good.json"]);
    assert_eq!(code, 1);
    let report: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(report["exit_code"], json!(1));
}

/// The test cases of a suite: (name, failure message, error message).
type Case = (String, Option<String>, Option<String>);

fn cases(suite: roxmltree::Node) -> Vec<Case> {
    suite
        .children()
        .filter(|n| n.has_tag_name("testcase"))
        .map(|tc| {
            let child = |tag: &str| {
                tc.children().find(|n| n.has_tag_name(tag)).map(|n| {
                    let m = n.attribute("message").unwrap().to_string();
                    assert_eq!(n.text().unwrap_or(""), m, "body and message differ");
                    m
                })
            };
            (
                tc.attribute("name").unwrap().to_string(),
                child("failure"),
                child("error"),
            )
        })
        .collect()
}

fn count(node: roxmltree::Node, attr: &str) -> usize {
    node.attribute(attr).unwrap().parse().unwrap()
}

#[test]
fn junit_has_a_test_case_per_claim_and_requirement_and_the_failures() {
    let dir = scene("junit", "");
    let certs = ["good.json", "bad.json", "broken.json"];
    let (code, xml) = run(
        &dir,
        &[&["check", "--format", "junit"][..], &certs].concat(),
    );
    assert_eq!(code, 2);
    let doc = roxmltree::Document::parse(&xml).expect("well-formed XML");
    let root = doc.root_element();
    assert!(root.has_tag_name("testsuites"));
    let suites: Vec<_> = root
        .children()
        .filter(|n| n.has_tag_name("testsuite"))
        .collect();
    assert_eq!(suites.len(), 3);
    let (json_code, json) = run(&dir, &[&["check", "--format", "json"][..], &certs].concat());
    assert_eq!(json_code, code);
    let json: Value = serde_json::from_str(&json).unwrap();
    let (mut tests, mut failures, mut errors) = (0, 0, 0);
    for ((suite, name), c) in suites
        .iter()
        .zip(certs)
        .zip(json["certificates"].as_array().unwrap())
    {
        assert_eq!(suite.attribute("name"), Some(name));
        let cs = cases(*suite);
        let f = cs.iter().filter(|c| c.1.is_some()).count();
        let e = cs.iter().filter(|c| c.2.is_some()).count();
        assert_eq!(count(*suite, "tests"), cs.len(), "{name}");
        assert_eq!(count(*suite, "failures"), f, "{name}");
        assert_eq!(count(*suite, "errors"), e, "{name}");
        (tests, failures, errors) = (tests + cs.len(), failures + f, errors + e);
        // One case per claim, then per requirement, in the JSON report's order.
        let mut expected: Vec<Case> = Vec::new();
        for claim in c["claims"].as_array().unwrap() {
            let reason = claim["reason"].as_str().map(str::to_string);
            expected.push((claim["claim"].as_str().unwrap().to_string(), reason, None));
        }
        for q in c["requirements"].as_array().unwrap() {
            let reason = q["reason"].as_str().map(str::to_string);
            let label = format!("requirement: {}", q["requirement"].as_str().unwrap());
            expected.push((label, reason, None));
        }
        if let Some(e) = c["error"].as_str() {
            expected.push(("check".to_string(), None, Some(e.to_string())));
        }
        assert_eq!(cs, expected, "{name}");
    }
    assert_eq!(count(root, "tests"), tests);
    assert_eq!(count(root, "failures"), failures);
    assert_eq!(count(root, "errors"), errors);
    // good: all pass; bad: the raised rate and the verdict on it; broken: one error.
    let per: Vec<(usize, usize)> = suites
        .iter()
        .map(|s| (count(*s, "failures"), count(*s, "errors")))
        .collect();
    assert_eq!(per, [(0, 0), (2, 0), (0, 1)]);
    let bad = cases(suites[1]);
    assert!(bad
        .iter()
        .any(|c| c.0 == "requirement: rate ≥ 1.9" && c.1.is_none()));
}

#[test]
fn junit_escapes_what_the_certificate_says() {
    let dir = scene("escape", "");
    // The certificate's name is refused, quoted in the reason.
    let mut v = read_json(&dir.join("good.json"));
    let name = "a<b & \"c\" 'd'> ]]> &amp;";
    v["name"] = json!(name);
    write_json(&dir.join("named.json"), &v);
    let (code, xml) = run(&dir, &["check", "--format", "junit", "named.json"]);
    assert_eq!(code, 1);
    let doc = roxmltree::Document::parse(&xml).expect("well-formed XML");
    let suite = doc.root_element().first_element_child().unwrap();
    let cs = cases(suite);
    let failed: Vec<&Case> = cs.iter().filter(|c| c.1.is_some()).collect();
    // The refused claim, then the requirement: not evaluated once the check stopped.
    assert_eq!(failed.len(), 2, "{cs:?}");
    assert!(
        failed[0].1.as_ref().unwrap().contains(&format!("`{name}`")),
        "{failed:?}"
    );
    assert_eq!(failed[1].0, "requirement: rate ≥ 1.9");
    assert_eq!(failed[1].1.as_deref(), Some("no rate claim is proved"));
}

#[test]
fn xml_escape_keeps_every_character_xml_can_hold() {
    let text = "<&>\"' tab\there\nline\r\u{1}\u{1b}[31m\u{7f}é\u{FFFF}";
    let e = xml_escape(text);
    let xml = format!("<a m=\"{e}\">{e}</a>");
    let doc = roxmltree::Document::parse(&xml).unwrap();
    let a = doc.root_element();
    // Characters XML 1.0 cannot carry become U+FFFD; everything else comes back.
    let back = "<&>\"' tab\there\nline\r\u{FFFD}\u{FFFD}[31m\u{7f}é\u{FFFD}";
    assert_eq!(a.attribute("m"), Some(back));
    assert_eq!(a.text(), Some(back));
}
