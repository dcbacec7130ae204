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
