//! Large gains (issue I.1): gains up to the input limit 1e100 finish (nalgebra's unbounded
//! Schur iteration used to spin forever on monodromies at the precision floor), never print a
//! Floquet estimate that is not positive or that falls below a proved rate, and what they
//! certify checks.

use std::path::Path;

use pecert::app::{certify, CertifyArgs};
use pecert::certificate::check_certificate;

#[test]
fn large_gains_finish_with_no_negative_floquet_estimate() {
    let dir = std::env::temp_dir().join(format!("pecert-large-gains-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let net = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/paper-4-agents/network.toml");
    for gain in ["3e4", "1e5", "1e100"] {
        let out = dir.join(format!("k{gain}.json"));
        let args = CertifyArgs {
            network: net.clone(),
            gain: Some(gain.to_string()),
            out: Some(out.clone()),
            ..Default::default()
        };
        let started = std::time::Instant::now();
        let c = certify(&args).unwrap_or_else(|e| panic!("k = {gain}: {e}"));
        // Generous: ~1 s here; the runaway took more than 10 minutes.
        assert!(
            started.elapsed().as_secs() < 60,
            "k = {gain} took {:?}",
            started.elapsed()
        );
        let rates = &c.certificate.rates;
        let proved = [&rates.contraction, &rates.periodic, &rates.lyapunov]
            .into_iter()
            .flatten()
            .map(|r| r.lower)
            .fold(0.0, f64::max);
        if let Some(f) = &c.certificate.limit.floquet {
            assert!(
                f.estimate > 0.0,
                "k = {gain}: Floquet estimate {}",
                f.estimate
            );
            assert!(
                f.estimate >= proved * (1.0 - 1e-6),
                "k = {gain}: estimate below a proof"
            );
        }
        std::fs::write(&out, serde_json::to_string_pretty(&c.certificate).unwrap()).unwrap();
        let report = check_certificate(&out).unwrap();
        assert!(report.all_hold(), "k = {gain}: {:?}", report.results);
    }
}
