//! Tampering with the transition-based claims (rates.contraction, rates.periodic and their
//! witnesses) must make the checker refuse them; tampering that keeps them true must not.

use std::path::PathBuf;

use pecert::certificate::check_certificate;
use serde_json::Value;

fn layout(tag: &str) -> PathBuf {
    crate::common::paper_layout(&format!("tamper-tr-{tag}"), true)
}

/// Applies `edit` to the certificate and returns the checker's verdict line for `claim`.
fn verdict(tag: &str, claim: &str, edit: impl Fn(&mut Value)) -> Option<String> {
    crate::common::paper_verdict(&format!("tamper-tr-{tag}"), claim, edit).expect("checkable")
}

fn scale(v: &mut Value, f: f64) {
    *v = Value::from(v.as_f64().unwrap() * f);
}

#[test]
fn untampered_transition_claims_hold() {
    for claim in ["rates.contraction", "rates.periodic"] {
        assert_eq!(verdict("ok", claim, |_| {}), None, "{claim}");
    }
}

#[test]
fn raised_rates_are_refused() {
    for claim in ["contraction", "periodic"] {
        let r = verdict(&format!("rate-{claim}"), &format!("rates.{claim}"), |v| {
            scale(&mut v["rates"][claim]["lower"], 1.01)
        });
        assert!(r.unwrap().contains("rate proved only ≥"), "{claim}");
    }
}

#[test]
fn lowered_constants_are_refused() {
    for claim in ["contraction", "periodic"] {
        let r = verdict(&format!("const-{claim}"), &format!("rates.{claim}"), |v| {
            scale(&mut v["rates"][claim]["constant"]["upper"], 0.99)
        });
        assert!(r.unwrap().contains("constant proved only"), "{claim}");
    }
}

#[test]
fn a_smaller_rho_is_refused() {
    let r = verdict("rho-contraction", "rates.contraction", |v| {
        scale(
            &mut v["rates"]["contraction"]["witness"]["contraction"]["rho"],
            0.99,
        )
    });
    assert!(r.unwrap().contains("not provably positive definite"));
    // The periodic claim on the fixture is a chain: lower one piece's ρ_j.
    let r = verdict("rho-chain", "rates.periodic", |v| {
        scale(
            &mut v["rates"]["periodic"]["witness"]["chain"]["rhos"][0],
            0.99,
        )
    });
    assert!(r.unwrap().contains("piece"));
}

/// `P₀` of the fixture's periodic chain witness.
fn chain_metric0(v: &mut Value) -> &mut Value {
    &mut v["rates"]["periodic"]["witness"]["chain"]["metrics"][0]
}

#[test]
fn a_tampered_metric_is_refused() {
    // Shrinking one off-diagonal entry of P breaks symmetry: refused outright.
    let r = verdict("metric-asym", "rates.periodic", |v| {
        let m = chain_metric0(v);
        scale(&mut m[0][1], 0.5)
    });
    assert!(r.is_some());
    // A metric scaled by 2 breaks the sandwich c₁G₀ ≺ P₀ ≺ c₂G₀.
    let r = verdict("metric-scale", "rates.periodic", |v| {
        let m = chain_metric0(v);
        for row in m.as_array_mut().unwrap() {
            for x in row.as_array_mut().unwrap() {
                scale(x, 2.0);
            }
        }
    });
    assert!(r.is_some());
}

#[test]
fn sandwich_constants_and_structure_are_checked() {
    // c₁,₀ raised, c₂,₀ lowered (the sandwich constants are per metric).
    for key in ["c1", "c2"] {
        let f = if key == "c1" { 1.5 } else { 0.5 };
        let r = verdict(&format!("chain-{key}"), "rates.periodic", |v| {
            scale(&mut v["rates"]["periodic"]["witness"]["chain"][key][0], f)
        });
        assert!(r.is_some(), "{key}");
    }
    let r = verdict("breaks", "rates.periodic", |v| {
        v["rates"]["periodic"]["witness"]["chain"]["breaks"] = serde_json::json!([0, 1000])
    });
    assert!(r.is_some());
    let r = verdict("windows", "rates.contraction", |v| {
        v["rates"]["contraction"]["witness"]["contraction"]["windows"] = Value::from(2)
    });
    assert!(r.unwrap().contains("grid windows"));
}

#[test]
fn tampering_that_keeps_the_claim_true_holds() {
    // A lower rate, a larger constant, a larger ρ (still < 1) are all still proved.
    for claim in ["contraction", "periodic"] {
        assert_eq!(
            verdict(&format!("weaker-{claim}"), &format!("rates.{claim}"), |v| {
                scale(&mut v["rates"][claim]["lower"], 0.9);
                scale(&mut v["rates"][claim]["constant"]["upper"], 1.1);
            }),
            None,
            "{claim}"
        );
    }
}

#[test]
fn gramian_claim_and_witness_are_checked() {
    assert_eq!(verdict("g-ok", "rates.gramian", |_| {}), None);
    let r = verdict("g-rate", "rates.gramian", |v| {
        scale(&mut v["rates"]["gramian"]["lower"], 1.01)
    });
    assert!(r.unwrap().contains("rate proved only ≥"));
    let r = verdict("g-const", "rates.gramian", |v| {
        scale(&mut v["rates"]["gramian"]["constant"]["upper"], 0.99)
    });
    assert!(r.unwrap().contains("constant proved only"));
    let r = verdict("g-gamma", "rates.gramian", |v| {
        scale(
            &mut v["rates"]["gramian"]["witness"]["gramian"]["gamma"],
            1.01,
        )
    });
    assert!(r.unwrap().contains("not provably positive definite"));
    // A smaller γ is still proved but then gives a smaller rate than claimed.
    let r = verdict("g-gamma-low", "rates.gramian", |v| {
        scale(
            &mut v["rates"]["gramian"]["witness"]["gramian"]["gamma"],
            0.99,
        )
    });
    assert!(r.unwrap().contains("rate proved only ≥"));
    // Swapping in a contraction witness is refused by kind.
    let r = verdict("g-kind", "rates.gramian", |v| {
        v["rates"]["gramian"]["witness"] = v["rates"]["contraction"]["witness"].clone()
    });
    assert!(r.unwrap().contains("no gramian witness"));
}

#[test]
fn paper_best_claim_and_witness_are_checked() {
    assert_eq!(verdict("pb-ok", "rates.paper_best ∈", |_| {}), None);
    let r = verdict("pb-rate", "rates.paper_best ∈", |v| {
        scale(&mut v["rates"]["paper_best"]["lower"], 1.01)
    });
    assert!(r.unwrap().contains("rate proved only ≥"));
    // The witness's μ₁ raised: its own line is refused, and the rate depends on it.
    let r = verdict("pb-mu1", "rates.paper_best: pe.mu1 ≥", |v| {
        scale(
            &mut v["rates"]["paper_best"]["witness"]["paper_best"]["pe"]["mu1"]["lower"],
            1.01,
        )
    });
    assert!(r.unwrap().contains("not provably positive definite"));
    let r = verdict("pb-mu1-rate", "rates.paper_best ∈", |v| {
        scale(
            &mut v["rates"]["paper_best"]["witness"]["paper_best"]["pe"]["mu1"]["lower"],
            1.01,
        )
    });
    assert!(r.unwrap().contains("depends on a refused"));
    // A tree that is not spanning, and another (valid) tree the constants do not belong to.
    let r = verdict("pb-tree", "rates.paper_best ∈", |v| {
        v["rates"]["paper_best"]["witness"]["paper_best"]["tree"] = serde_json::json!(["e1", "e2"])
    });
    assert!(r.unwrap().contains("witness tree"));
    let r = verdict("pb-tree2", "rates.paper_best ∈", |v| {
        v["rates"]["paper_best"]["witness"]["paper_best"]["tree"] =
            serde_json::json!(["e1", "e2", "e3"])
    });
    assert!(r.unwrap().contains("depends on a refused"));
    // Half the window: μ₁ = 0 there, the witness constants are false.
    let r = verdict("pb-window", "rates.paper_best ∈", |v| {
        let w = &mut v["rates"]["paper_best"]["witness"]["paper_best"]["window"];
        scale(&mut w["lower"], 0.5);
        scale(&mut w["upper"], 0.5);
    });
    assert!(r.is_some());
}

#[test]
fn a_re_pointed_signals_file_is_refused() {
    // network.toml now names another CSV (same columns, one weight changed); the certificate's
    // network hash is updated to match, but the signals it certified are not what is parsed.
    let root = layout("repoint");
    let fx = root.join("fixtures/paper-4-agents");
    let csv = std::fs::read_to_string(fx.join("weights.csv")).unwrap();
    let mut lines: Vec<String> = csv.lines().map(String::from).collect();
    lines[10] = lines[10].replacen(",0.", ",1.", 1);
    std::fs::write(fx.join("other.csv"), lines.join("\n") + "\n").unwrap();
    let toml = std::fs::read_to_string(fx.join("network.toml"))
        .unwrap()
        .replace("file = \"weights.csv\"", "file = \"other.csv\"");
    std::fs::write(fx.join("network.toml"), &toml).unwrap();
    let path = root.join("certificates/paper-4-agents.json");
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    use sha2::Digest;
    let digest: String = sha2::Sha256::digest(toml.as_bytes())
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    for input in v["inputs"].as_array_mut().unwrap() {
        if input["role"] == "network" {
            input["sha256"] = Value::from(digest.clone());
        }
    }
    std::fs::write(&path, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    let report = check_certificate(&path).expect("checkable");
    let line = report
        .results
        .iter()
        .find(|r| r.claim.starts_with("inputs parsed"))
        .expect("line");
    assert!(line.refusal.as_ref().unwrap().contains("signals file"));
    assert!(!report.all_hold());
    let _ = std::fs::remove_dir_all(&root);
}

/// Issue E item 6: the single-metric witness `P` of a contraction claim must be exactly
/// symmetric (interval Cholesky's mirror intersection is only valid for symmetric members).
/// The fixture's Euclidean witness is given an explicit metric `P = G₀ = I + 11ᵀ` with one
/// off-diagonal entry changed on one side only: refused as not symmetric. The same change on
/// both sides is a symmetric metric and is not refused for symmetry.
#[test]
fn asymmetric_metric_refused() {
    let with_metric = |asymmetric: bool| {
        move |v: &mut Value| {
            let w = &mut v["rates"]["contraction"]["witness"]["contraction"];
            let mut p: Vec<Vec<f64>> = (0..3)
                .map(|a| (0..3).map(|b| if a == b { 2.0 } else { 1.0 }).collect())
                .collect();
            p[0][1] = 1.0 + 1e-3;
            if !asymmetric {
                p[1][0] = 1.0 + 1e-3;
            }
            w["metric"] = serde_json::json!(p);
            w["c1"] = Value::from(0.99);
            w["c2"] = Value::from(1.01);
        }
    };
    let r = verdict("metric-asym-single", "rates.contraction", with_metric(true));
    assert!(
        r.as_deref().is_some_and(|r| r.contains("not symmetric")),
        "{r:?}"
    );
    let r = verdict("metric-sym-single", "rates.contraction", with_metric(false));
    assert!(
        !r.as_deref().is_some_and(|r| r.contains("symmetric")),
        "{r:?}"
    );
}
