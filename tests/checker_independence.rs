//! The trusted checker is its own crate (`crates/pecert-check`) over the trusted core
//! (`crates/pecert-core`: model, interval proofs, certificate format): neither may depend on
//! the analysis, the optimiser or the solver, which live in crate `pecert` above them. Cargo
//! forbids a dependency cycle, so the manifests are the rule: these tests read them (and,
//! where cargo is at hand, `cargo tree`), so the rule cannot erode unnoticed.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The names of the `[dependencies]` (and target-specific dependencies) of a manifest.
fn normal_dependencies(manifest: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(manifest).unwrap();
    let v: toml::Value = toml::from_str(&text).unwrap();
    let mut names: Vec<String> = Vec::new();
    let mut add = |t: Option<&toml::Value>| {
        if let Some(t) = t.and_then(|t| t.as_table()) {
            names.extend(t.keys().cloned());
        }
    };
    add(v.get("dependencies"));
    add(v.get("build-dependencies"));
    if let Some(targets) = v.get("target").and_then(|t| t.as_table()) {
        for (_, t) in targets {
            add(t.get("dependencies"));
            add(t.get("build-dependencies"));
        }
    }
    names.sort();
    names
}

#[test]
fn the_checker_and_the_core_depend_only_on_the_trusted_crates() {
    let check = normal_dependencies(&root().join("crates/pecert-check/Cargo.toml"));
    assert_eq!(check, ["inari", "pecert-core", "serde_json", "sha2"]);
    let core = normal_dependencies(&root().join("crates/pecert-core/Cargo.toml"));
    assert_eq!(
        core,
        [
            "csv",
            "inari",
            "libc",
            // Already in this tree through csv-core and serde_json; named for the line ends.
            "memchr",
            "nalgebra",
            "rayon",
            "serde",
            "serde_json",
            "sha2",
            "toml"
        ]
    );
    // The binary's crate uses the checker crate as it is (no copy of it in `src`).
    assert!(!root().join("src/certificate/checker.rs").exists());
    let main = normal_dependencies(&root().join("Cargo.toml"));
    assert!(main.iter().any(|d| d == "pecert-check"));
}

/// `cargo tree` of the checker: the whole trusted base, with no solver, no BLAS/LAPACK
/// provider and no analysis crate in it (run when the tests run under cargo).
#[test]
fn cargo_tree_of_the_checker_holds_no_solver() {
    let Ok(cargo) = std::env::var("CARGO") else {
        return;
    };
    let out = std::process::Command::new(cargo)
        .current_dir(root())
        .args([
            "tree",
            "--offline",
            "-p",
            "pecert-check",
            "-e",
            "normal,build",
            "--prefix",
            "none",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "cargo tree failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let packages: Vec<&str> = text
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .collect();
    assert!(packages.contains(&"pecert-check") && packages.contains(&"pecert-core"));
    assert!(packages.contains(&"inari"));
    for forbidden in ["pecert", "pecert-lapack", "clarabel", "faer", "clap"] {
        assert!(
            !packages.contains(&forbidden),
            "the checker's dependency tree holds {forbidden}:\n{text}"
        );
    }
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The non-comment lines of a source file that name a path of the crate.
fn crate_imports(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines()
        .filter(|l| !l.trim_start().starts_with("//") && l.contains("crate::"))
        .map(|l| l.trim().to_string())
        .collect()
}

/// The CLI layer (`app`, and the binary over it) sits on top: nothing below it imports it —
/// the pipeline, the writer and the reports take their inputs as values.
#[test]
fn nothing_below_the_cli_imports_app() {
    let src = root().join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    assert!(files.len() > 20);
    for path in files {
        let name = path
            .strip_prefix(&src)
            .unwrap()
            .to_string_lossy()
            .to_string();
        if name == "app.rs" || name == "main.rs" {
            continue;
        }
        for l in crate_imports(&path) {
            assert!(
                !l.contains("crate::app"),
                "src/{name} imports the CLI layer: {l}"
            );
        }
    }
}
