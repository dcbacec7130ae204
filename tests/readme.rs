//! The README's examples are tests: every command shown with its output is run, and what it
//! prints must be what the README says (issue I: the README cannot drift again).
//!
//! A README example is a fenced ```` ```text ```` block preceded by a marker line
//!
//! ```text
//! <!-- readme-test: run `pecert ARGS…` [exit N] [no-holds] -->
//! ```
//!
//! The command runs in a scratch copy of `fixtures/`, `certificates/` and `docs/` (so a
//! `--plot docs/…` writes there, not into the repository), `pecert` being this build's binary
//! and `*` in an argument expanded like a shell glob (sorted). Its standard output, then its
//! standard error, must match the block line by line (trailing blanks ignored); a line `…`
//! in the block stands for any number of lines. `no-holds` leaves the `holds` lines of
//! `check` out, as the README's failure sample does. The marker
//! `<!-- readme-test: scenario check-failure -->` first applies the edits the README's failure
//! sample describes (one weight of `fixtures/switching/weights.csv`, a raised periodic rate,
//! a truncated certificate). An unmarked ```` ```text ```` block fails the test, so a new
//! example cannot silently go untested; a block that is not an example is marked
//! `<!-- readme-test: none -->`.

use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[derive(Debug)]
struct Example {
    line: usize,
    directive: String,
    expected: Vec<String>,
}

fn examples(readme: &str) -> Vec<Example> {
    let lines: Vec<&str> = readme.lines().collect();
    let mut out = Vec::new();
    let mut pending: Option<String> = None;
    let mut i = 0;
    while i < lines.len() {
        let l = lines[i].trim();
        if let Some(rest) = l.strip_prefix("<!-- readme-test:") {
            let d = rest.trim_end_matches("-->").trim().to_string();
            assert!(pending.is_none(), "README:{}: two markers in a row", i + 1);
            pending = Some(d);
        } else if l == "```text" {
            let start = i + 1;
            let mut j = start;
            while j < lines.len() && lines[j].trim() != "```" {
                j += 1;
            }
            assert!(j < lines.len(), "README:{start}: unclosed ```text block");
            let directive = pending.take().unwrap_or_else(|| {
                panic!("README:{start}: a ```text block without a `<!-- readme-test: … -->` marker")
            });
            out.push(Example {
                line: start,
                directive,
                expected: lines[start..j].iter().map(|s| s.to_string()).collect(),
            });
            i = j;
        }
        i += 1;
    }
    assert!(pending.is_none(), "README: a marker with no block after it");
    out
}

/// `expected` matches `actual` with `…` lines as wildcards (any number of lines).
fn matches(expected: &[String], actual: &[String]) -> bool {
    match expected.split_first() {
        None => actual.is_empty(),
        Some((e, rest)) if e.trim() == "…" => {
            (0..=actual.len()).any(|k| matches(rest, &actual[k..]))
        }
        Some((e, rest)) => actual
            .split_first()
            .is_some_and(|(a, more)| a.trim_end() == e.trim_end() && matches(rest, more)),
    }
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), target).unwrap();
        }
    }
}

fn scratch(name: &str) -> PathBuf {
    let root = std::env::temp_dir().join(format!("pecert-readme-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    for d in ["fixtures", "certificates", "docs"] {
        copy_dir(&repo().join(d), &root.join(d));
    }
    root
}

/// Expands `dir/*suffix` arguments against `cwd`, sorted like a shell glob.
fn expand(arg: &str, cwd: &Path) -> Vec<String> {
    let Some((dir, pattern)) = arg.rsplit_once('/').filter(|(_, p)| p.starts_with('*')) else {
        return vec![arg.to_string()];
    };
    let suffix = &pattern[1..];
    let mut names: Vec<String> = std::fs::read_dir(cwd.join(dir))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(suffix))
        .map(|n| format!("{dir}/{n}"))
        .collect();
    names.sort();
    names
}

/// The README's failure sample: one weight edited, a raised rate, a truncated certificate.
fn check_failure_setup(root: &Path) {
    let csv = root.join("fixtures/switching/weights.csv");
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let last = lines[1].rfind(',').unwrap();
    lines[1] = format!("{},0.5", &lines[1][..last]);
    std::fs::write(&csv, lines.join("\n") + "\n").unwrap();
    let cert = root.join("certificates/paper-4-agents.json");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&cert).unwrap()).unwrap();
    v["rates"]["periodic"]["lower"] = serde_json::json!(0.61);
    std::fs::write(&cert, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    std::fs::write(root.join("certificates/broken.json"), "{\n").unwrap();
}

fn run(ex: &Example, root: &Path, command: &str, exit: i32, no_holds: bool) -> Option<String> {
    let mut words = command.split_whitespace();
    assert_eq!(
        words.next(),
        Some("pecert"),
        "README:{}: {command}",
        ex.line
    );
    let args: Vec<String> = words.flat_map(|a| expand(a, root)).collect();
    let out = Command::new(env!("CARGO_BIN_EXE_pecert"))
        .args(&args)
        .current_dir(root)
        .env_remove("RUST_BACKTRACE")
        .output()
        .expect("run pecert");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let actual: Vec<String> = text
        .lines()
        .filter(|l| !(no_holds && l.starts_with("  holds ")))
        .map(String::from)
        .collect();
    let code = out.status.code();
    if code != Some(exit) || !matches(&ex.expected, &actual) {
        return Some(format!(
            "README:{}: `{command}` exited {code:?} (README: {exit}) and printed\n{}\n\
             --- the README says ---\n{}",
            ex.line,
            actual.join("\n"),
            ex.expected.join("\n")
        ));
    }
    None
}

#[test]
fn every_readme_example_prints_what_the_readme_says() {
    let readme = std::fs::read_to_string(repo().join("README.md")).unwrap();
    let all = examples(&readme);
    assert!(all.len() >= 3, "too few README examples found: {all:?}");
    let mut failures = Vec::new();
    let mut scenario: Option<&str> = None;
    for (k, ex) in all.iter().enumerate() {
        let d = ex.directive.as_str();
        if d == "none" {
            continue;
        }
        if let Some(name) = d.strip_prefix("scenario ") {
            scenario = Some(name);
            // The scenario applies to the next marked example; its own block is the output.
            assert_eq!(
                name, "check-failure",
                "README:{}: unknown scenario",
                ex.line
            );
            let root = scratch(&format!("{k}"));
            check_failure_setup(&root);
            let command = "pecert check certificates/*.json";
            failures.extend(run(ex, &root, command, 2, true));
            continue;
        }
        let rest = d
            .strip_prefix("run `")
            .unwrap_or_else(|| panic!("README:{}: unknown marker `{d}`", ex.line));
        let (command, flags) = rest.split_once('`').expect("closing backtick");
        let mut exit = 0;
        let mut no_holds = false;
        let mut flags = flags.split_whitespace();
        while let Some(f) = flags.next() {
            match f {
                "exit" => exit = flags.next().and_then(|n| n.parse().ok()).expect("exit N"),
                "no-holds" => no_holds = true,
                other => panic!("README:{}: unknown flag `{other}`", ex.line),
            }
        }
        let root = scratch(&format!("{k}"));
        failures.extend(run(ex, &root, command, exit, no_holds));
    }
    assert!(
        scenario.is_some(),
        "the README's failure sample is not tested"
    );
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn wildcard_matching() {
    let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    assert!(matches(&s(&["a", "…", "d"]), &s(&["a", "b", "c", "d"])));
    assert!(matches(&s(&["a", "…", "d"]), &s(&["a", "d"])));
    assert!(!matches(&s(&["a", "…", "d"]), &s(&["a", "b"])));
    assert!(!matches(&s(&["a", "b"]), &s(&["a", "b", "c"])));
    assert!(matches(&s(&["a  "]), &s(&["a"])));
}
