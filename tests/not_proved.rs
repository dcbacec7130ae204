//! Every "not proved" in the certify report says why (issue I.2): which inequality failed and
//! the numbers that decided it.

use std::path::Path;

use pecert::app::{certify, certify_report, CertifyArgs};

fn report(gain: &str) -> String {
    let net = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/paper-4-agents/network.toml");
    let args = CertifyArgs {
        network: net,
        gain: Some(gain.to_string()),
        ..Default::default()
    };
    certify_report(&certify(&args).expect("certify"))
}

/// Each row `NAME not proved` of the rate table has a line `  NAME <reason>` below it.
fn every_not_proved_has_a_reason(text: &str) -> usize {
    let missing: Vec<&str> = text
        .lines()
        .filter(|l| l.trim_end().ends_with("not proved"))
        .map(|l| l.split_whitespace().next().unwrap())
        .collect();
    let reasons = text
        .split("not proved, and why:\n")
        .nth(1)
        .unwrap_or("")
        .lines()
        .take_while(|l| l.starts_with("  "))
        .collect::<Vec<_>>();
    for name in &missing {
        let line = reasons
            .iter()
            .find(|l| l.split_whitespace().next() == Some(name))
            .unwrap_or_else(|| panic!("`{name}` not proved without a reason:\n{text}"));
        assert!(
            line.len() > name.len() + 20,
            "a reason without words: {line}"
        );
    }
    missing.len()
}

#[test]
fn contraction_past_the_precision_floor_says_so() {
    let text = report("50");
    assert_eq!(every_not_proved_has_a_reason(&text), 1, "{text}");
    let line = text
        .lines()
        .find(|l| l.starts_with("  contraction"))
        .unwrap();
    assert!(line.contains("ρ²G₀ − AᵀG₀A ≻ 0 was not proved"), "{line}");
    assert!(line.contains("precision floor"), "{line}");
}

#[test]
fn overflowing_gain_says_why_for_every_claim() {
    let text = report("1e5");
    assert!(every_not_proved_has_a_reason(&text) >= 3, "{text}");
    assert!(text.contains("not finite"), "{text}");
}

#[test]
fn nothing_unproved_prints_no_reasons() {
    let text = report("1");
    assert_eq!(every_not_proved_has_a_reason(&text), 0);
    assert!(!text.contains("not proved, and why"), "{text}");
}
