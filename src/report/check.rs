//! What `pecert check` prints: text (one line per claim and per requirement), a JSON report,
//! or JUnit XML for CI systems (`--format text|json|junit`).

use std::fmt::Write;
use std::path::PathBuf;

use serde::Serialize;

use crate::certificate::checker::{CheckError, CheckReport};

/// The `version` of the JSON report.
pub const JSON_VERSION: &str = "pecert-check-report/1";

/// The output format of `pecert check`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum CheckFormat {
    /// One line per claim and per requirement, a summary per certificate.
    #[default]
    Text,
    /// One JSON object: `version`, `exit_code`, and per certificate its claims and
    /// requirements.
    Json,
    /// JUnit XML: one test suite per certificate, one test case per claim and per
    /// requirement.
    Junit,
}

/// The outcome of checking one certificate: its report, or why it could not be checked.
pub type Outcome = (PathBuf, Result<CheckReport, CheckError>);

/// The exit code of a check: 2 if any certificate could not be checked, else 1 if any claim
/// was refused or any requirement is not met, else 0 (the worst code wins).
pub fn exit_code(outcomes: &[Outcome]) -> i32 {
    use crate::exit;
    outcomes.iter().fold(exit::OK, |code, (_, o)| {
        let this = match o {
            Err(_) => exit::BAD_INPUT,
            Ok(r) if !r.passed() => exit::REFUSED,
            Ok(_) => exit::OK,
        };
        code.max(this)
    })
}

/// The report in `format`, ending with a newline.
pub fn render(outcomes: &[Outcome], format: CheckFormat) -> String {
    match format {
        CheckFormat::Text => text(outcomes),
        CheckFormat::Json => {
            let mut s = serde_json::to_string_pretty(&json_report(outcomes)).expect("JSON");
            s.push('\n');
            s
        }
        CheckFormat::Junit => junit(outcomes),
    }
}

fn refused(r: &CheckReport) -> usize {
    r.results.iter().filter(|c| c.refusal.is_some()).count()
}

fn unmet(r: &CheckReport) -> usize {
    r.requirements.iter().filter(|q| !q.met()).count()
}

/// Why each certificate that could not be checked could not, as `FILE[:LINE[:COL]]: message`
/// (`pecert check` prints them on stderr, each after `pecert: `); an error in another file
/// than the certificate (an input it names) ends with `(checking CERT)`.
pub fn errors(outcomes: &[Outcome]) -> Vec<String> {
    outcomes
        .iter()
        .filter_map(|(p, o)| {
            let CheckError::Input(e) = o.as_ref().err()?;
            Some(if e.file == *p {
                e.to_string()
            } else {
                format!("{e} (checking {})", p.display())
            })
        })
        .collect()
}

/// The text report: per certificate that could be checked its path, a line per claim and per
/// requirement, and a summary (`ok: N claims, 0 refused`, with `; R requirements, U unmet`
/// when the network file has requirements). A certificate that could not be checked has no
/// lines here: its error is one of [`errors`].
pub fn text(outcomes: &[Outcome]) -> String {
    let mut out = String::new();
    for (p, o) in outcomes {
        if let Ok(report) = o {
            let _ = writeln!(out, "{}", p.display());
            for r in &report.results {
                let _ = writeln!(out, "  {r}");
            }
            for q in &report.requirements {
                let _ = writeln!(out, "  {q}");
            }
            let requirements = if report.requirements.is_empty() {
                String::new()
            } else {
                format!(
                    "; {} requirements, {} unmet",
                    report.requirements.len(),
                    unmet(report)
                )
            };
            let _ = writeln!(
                out,
                "  {}: {} claims, {} refused{requirements}",
                if report.passed() { "ok" } else { "FAILED" },
                report.results.len(),
                refused(report)
            );
        }
    }
    out
}

/// The JSON report of `pecert check --format json`, in this key order:
///
/// ```text
/// { "version": "pecert-check-report/1", "exit_code": 0 | 1 | 2,
///   "certificates": [ { "path": …, "status": "ok" | "failed" | "error",
///       "error": string | null,                       (why it could not be checked)
///       "claims": [ { "claim": …, "ok": bool, "reason": string | null } ],
///       "requirements": [ { "requirement": …, "met": bool, "by": string | null,
///                           "reason": string | null } ] } ] }
/// ```
#[derive(Clone, Debug, Serialize)]
pub struct JsonReport {
    pub version: &'static str,
    pub exit_code: i32,
    pub certificates: Vec<JsonCertificate>,
}

/// One certificate of the [`JsonReport`].
#[derive(Clone, Debug, Serialize)]
pub struct JsonCertificate {
    pub path: String,
    /// `ok` (every claim holds, every requirement is met), `failed`, or `error` (it could not
    /// be checked: exit 2).
    pub status: &'static str,
    pub error: Option<String>,
    pub claims: Vec<JsonClaim>,
    pub requirements: Vec<JsonRequirement>,
}

#[derive(Clone, Debug, Serialize)]
pub struct JsonClaim {
    pub claim: String,
    pub ok: bool,
    pub reason: Option<String>,
}

#[derive(Clone, Debug, Serialize)]
pub struct JsonRequirement {
    pub requirement: String,
    pub met: bool,
    pub by: Option<String>,
    pub reason: Option<String>,
}

/// The [`JsonReport`] of the outcomes.
pub fn json_report(outcomes: &[Outcome]) -> JsonReport {
    let certificates = outcomes
        .iter()
        .map(|(p, o)| {
            let path = p.display().to_string();
            match o {
                Ok(r) => JsonCertificate {
                    path,
                    status: if r.passed() { "ok" } else { "failed" },
                    error: None,
                    claims: r
                        .results
                        .iter()
                        .map(|c| JsonClaim {
                            claim: c.claim.clone(),
                            ok: c.refusal.is_none(),
                            reason: c.refusal.clone(),
                        })
                        .collect(),
                    requirements: r
                        .requirements
                        .iter()
                        .map(|q| JsonRequirement {
                            requirement: q.requirement.clone(),
                            met: q.met(),
                            by: q.by.clone(),
                            reason: q.reason.clone(),
                        })
                        .collect(),
                },
                Err(e) => JsonCertificate {
                    path,
                    status: "error",
                    error: Some(e.to_string()),
                    claims: Vec::new(),
                    requirements: Vec::new(),
                },
            }
        })
        .collect();
    JsonReport {
        version: JSON_VERSION,
        exit_code: exit_code(outcomes),
        certificates,
    }
}

/// `text` escaped for XML character data and attribute values (quoted with `"`): the five
/// special characters as entities, and the characters XML 1.0 cannot hold at all (most
/// control characters) as `�`.
pub fn xml_escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for ch in text.chars() {
        match ch {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            // Tab, newline and carriage return as references: attribute values keep them.
            '\t' => out.push_str("&#9;"),
            '\n' => out.push_str("&#10;"),
            '\r' => out.push_str("&#13;"),
            c if (c as u32) < 0x20 || c == '\u{FFFE}' || c == '\u{FFFF}' => out.push('\u{FFFD}'),
            c => out.push(c),
        }
    }
    out
}

/// JUnit XML: `<testsuites>` with one `<testsuite>` per certificate (named by its path), one
/// `<testcase>` per claim and per requirement (`requirement: LABEL`). A refused claim or an
/// unmet requirement is a `<failure message="REASON">`; a certificate that cannot be checked
/// is one test case `check` with an `<error message="…">`.
pub fn junit(outcomes: &[Outcome]) -> String {
    let mut suites = String::new();
    let (mut all_tests, mut all_failures, mut all_errors) = (0usize, 0usize, 0usize);
    for (p, o) in outcomes {
        let name = xml_escape(&p.display().to_string());
        let mut cases = String::new();
        let (mut tests, mut failures, mut errors) = (0usize, 0usize, 0usize);
        // `failure`: the element (`failure` or `error`), its `type` and its message.
        let mut case = |cases: &mut String, title: &str, failure: Option<(&str, &str, &str)>| {
            tests += 1;
            let title = xml_escape(title);
            match failure {
                None => {
                    let _ = writeln!(
                        cases,
                        "    <testcase classname=\"{name}\" name=\"{title}\"/>"
                    );
                }
                Some((kind, what, message)) => {
                    if kind == "error" {
                        errors += 1;
                    } else {
                        failures += 1;
                    }
                    let m = xml_escape(message);
                    let _ = writeln!(
                        cases,
                        "    <testcase classname=\"{name}\" name=\"{title}\">\n      \
                         <{kind} type=\"{what}\" message=\"{m}\">{m}</{kind}>\n    \
                         </testcase>"
                    );
                }
            }
        };
        match o {
            Ok(r) => {
                for c in &r.results {
                    case(
                        &mut cases,
                        &c.claim,
                        c.refusal.as_deref().map(|m| ("failure", "refused", m)),
                    );
                }
                for q in &r.requirements {
                    let failure = (!q.met()).then(|| {
                        let reason = q.reason.as_deref().unwrap_or("not met");
                        ("failure", "unmet", reason)
                    });
                    case(
                        &mut cases,
                        &format!("requirement: {}", q.requirement),
                        failure,
                    );
                }
            }
            Err(e) => {
                let message = e.to_string();
                case(&mut cases, "check", Some(("error", "bad input", &message)));
            }
        }
        all_tests += tests;
        all_failures += failures;
        all_errors += errors;
        let _ = write!(
            suites,
            "  <testsuite name=\"{name}\" tests=\"{tests}\" failures=\"{failures}\" \
             errors=\"{errors}\">\n{cases}  </testsuite>\n"
        );
    }
    format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites name=\"pecert check\" \
         tests=\"{all_tests}\" failures=\"{all_failures}\" errors=\"{all_errors}\">\n{suites}\
         </testsuites>\n"
    )
}
