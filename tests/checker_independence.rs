//! The trusted checker depends on the model, the certificate format, its words
//! (`statements`), the requirement verdicts (`requirements`) and the interval layer only —
//! never on the analysis (`bounds`), the optimiser (`optimize`), the reports or the
//! application layer. This test reads the sources, so the rule cannot erode unnoticed.

fn crate_imports(path: &str) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines()
        .filter(|l| !l.trim_start().starts_with("//") && l.contains("crate::"))
        .map(|l| l.trim().to_string())
        .collect()
}

#[test]
fn checker_and_format_reach_only_model_format_and_rigor() {
    for file in [
        "src/certificate/checker.rs",
        "src/certificate/format.rs",
        "src/certificate/statements.rs",
        "src/certificate/requirements.rs",
    ] {
        let lines = crate_imports(file);
        assert!(
            !lines.is_empty() || file.ends_with("format.rs") || file.ends_with("statements.rs")
        );
        for l in &lines {
            for forbidden in [
                "crate::bounds",
                "crate::optimize",
                "crate::report",
                "crate::app",
                "clarabel",
            ] {
                assert!(!l.contains(forbidden), "{file} reaches {forbidden}: {l}");
            }
        }
        let text = std::fs::read_to_string(file).unwrap();
        let code = text
            .lines()
            .filter(|l| !l.trim_start().starts_with("//"))
            .any(|l| l.contains("clarabel::"));
        assert!(!code, "{file} uses the solver crate");
    }
    // And the rigor layer the checker relies on never reaches up either.
    for entry in std::fs::read_dir("src/rigor").unwrap() {
        let path = entry.unwrap().path();
        let text: String = std::fs::read_to_string(&path)
            .unwrap()
            .lines()
            .filter(|l| !l.trim_start().starts_with("//"))
            .collect::<Vec<_>>()
            .join("\n");
        for forbidden in [
            "crate::bounds",
            "crate::optimize",
            "crate::app",
            "crate::report",
        ] {
            assert!(
                !text.contains(forbidden),
                "{} reaches {forbidden}",
                path.display()
            );
        }
    }
}

/// The CLI layer (`app`, and the binary over it) sits on top: nothing below it imports it —
/// the pipeline, the writer and the reports take their inputs as values.
#[test]
fn nothing_below_the_cli_imports_app() {
    fn walk(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(&path, out);
            } else if path.extension().is_some_and(|e| e == "rs") {
                out.push(path);
            }
        }
    }
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    walk(&root, &mut files);
    for path in files {
        let name = path
            .strip_prefix(&root)
            .unwrap()
            .to_string_lossy()
            .to_string();
        if name == "app.rs" || name == "main.rs" {
            continue;
        }
        for l in crate_imports(path.to_str().unwrap()) {
            assert!(
                !l.contains("crate::app"),
                "src/{name} imports the CLI layer: {l}"
            );
        }
    }
}
