//! The checked-in paper fixture equals what its generator writes, and loads.

use std::path::{Path, PathBuf};

use pecert::fixture::write_paper_fixture;
use pecert::model::load_network;

fn checked_in() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/paper-4-agents")
}

/// Rewrites the checked-in fixture: `cargo test --test fixture_paper -- --ignored regenerate`.
#[test]
#[ignore = "writes fixtures/paper-4-agents; run by hand to regenerate"]
fn regenerate() {
    write_paper_fixture(&checked_in()).unwrap();
}

#[test]
fn checked_in_fixture_matches_generator() {
    let dir = std::env::temp_dir().join(format!("pecert-fixture-paper-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    write_paper_fixture(&dir).unwrap();
    for name in ["network.toml", "weights.csv"] {
        let fresh = std::fs::read(dir.join(name)).unwrap();
        let kept = std::fs::read(checked_in().join(name))
            .unwrap_or_else(|e| panic!("fixtures/paper-4-agents/{name}: {e}"));
        assert!(
            fresh == kept,
            "fixtures/paper-4-agents/{name} differs from the generator's output; \
             regenerate with `cargo test --test fixture_paper -- --ignored regenerate`"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn paper_fixture_loads() {
    let net = load_network(&checked_in().join("network.toml")).unwrap();
    assert_eq!(net.name, "paper-4-agents");
    assert_eq!(net.graph.n(), 4);
    assert_eq!(net.graph.m(), 5);
    assert_eq!(net.signals.len(), 2000);
    assert!(net.signals.periodic);
    assert!(net.gain.enclosure.is_singleton());
    assert_eq!(net.gain.nearest, 1.0);
    let tau = std::f64::consts::TAU;
    assert_eq!(net.signals.end.nearest, tau);
    assert!(net.signals.end.enclosure.contains(tau));
    assert_eq!(
        net.certify.tree.as_deref(),
        Some(&["e1".to_string(), "e2".into(), "e3".into()][..])
    );
    assert_eq!(net.certify.window.unwrap().nearest, tau);
    // e1 is on for j < 200, e5 for j < 1000.
    assert!(net.signals.weights.nominal(199, 0) > 0.0);
    assert_eq!(net.signals.weights.nominal(200, 0), 0.0);
    assert!(net.signals.weights.nominal(999, 4) > 0.0);
    assert_eq!(net.signals.weights.nominal(1000, 4), 0.0);
    assert_eq!(net.inputs.len(), 2);
    assert_eq!(net.inputs[1].path, Path::new("weights.csv"));
    assert_eq!(net.inputs[0].sha256.len(), 64);
}
