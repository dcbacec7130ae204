//! Every integration test, as one test binary (one link of the library instead of one per
//! file: most of a cold CI build was compiling and linking 34 binaries). Each file of `tests/`
//! is a module here; run one with `cargo test --release --test all MODULE::`.

mod common;

mod bad_input;
mod band_tightness;
mod bounds_flag;
mod certificate_schema;
mod chain;
mod check_format;
mod checker_independence;
mod cli_bad_input;
mod cli_conventions;
mod compare;
mod envelope;
mod expm;
mod fixture_paper;
mod input_files;
mod large_gains;
mod limits;
mod mr_transitions;
mod not_proved;
mod number;
mod optimize;
mod paper_best;
mod paper_values;
mod pe_fast;
mod prefix_sums;
mod prop_certify;
mod prop_inputs;
mod prop_mutation;
mod readme;
mod requirements;
mod settle;
mod simulate;
mod snapshots_certify;
mod snapshots_compare;
mod snapshots_simulate;
mod soundness_aperiodic;
mod soundness_transition;
mod tamper;
mod tamper_transition;
mod tamper_words;
mod uncertainty;

/// A file of `tests/` without its `mod` line above would silently not be compiled.
#[test]
fn every_test_file_is_a_module_of_this_binary() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests");
    let all = std::fs::read_to_string(dir.join("all.rs")).unwrap();
    let mut missing = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        if let Some(module) = name.strip_suffix(".rs") {
            if module != "all" && !all.contains(&format!("\nmod {module};\n")) {
                missing.push(module.to_string());
            }
        }
    }
    assert!(missing.is_empty(), "not in tests/all.rs: {missing:?}");
}
