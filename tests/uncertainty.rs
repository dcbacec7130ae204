//! Uncertain samples: claims for a band hold for every signal inside it, so widening the band
//! never raises a certified rate, and any signal drawn from the band certifies at least as well.

use std::path::{Path, PathBuf};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use pecert::app::{certify, Certified, CertifyArgs};

fn copy_fixture(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pecert-unc-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for f in ["network.toml", "weights.csv"] {
        std::fs::copy(Path::new("fixtures/paper-4-agents").join(f), dir.join(f)).unwrap();
    }
    dir
}

fn with_band(tag: &str, band: Option<&str>) -> Certified {
    let dir = copy_fixture(tag);
    if let Some(b) = band {
        let toml = std::fs::read_to_string(dir.join("network.toml")).unwrap();
        let toml = toml.replace(
            "periodic = true",
            &format!("periodic = true\nuncertainty = {b}"),
        );
        std::fs::write(dir.join("network.toml"), toml).unwrap();
    }
    certify(&CertifyArgs {
        network: dir.join("network.toml"),
        ..Default::default()
    })
    .expect("certifies")
}

/// Proved lower ends of every rate (−∞ when not proved).
fn rates(c: &Certified) -> [f64; 4] {
    let lo = |x: Option<f64>| x.unwrap_or(f64::NEG_INFINITY);
    [
        lo(c.analysis.rate.as_ref().map(|r| r.rate.inf())),
        lo(c.transitions.gramian.as_ref().map(|r| r.rate.inf())),
        lo(c.transitions.contraction.as_ref().map(|r| r.rate.inf())),
        lo(c.transitions.periodic.as_ref().map(|r| r.rate.inf())),
    ]
}

#[test]
fn widening_the_band_never_raises_a_rate() {
    let bands = [
        None,
        Some("1e-9"),
        Some("1e-6"),
        Some("1e-4"),
        Some("0.01"),
        Some("0.1"),
    ];
    let mut prev: Option<([f64; 4], (f64, f64))> = None;
    for (i, b) in bands.iter().enumerate() {
        let c = with_band(&format!("w{i}"), *b);
        let r = rates(&c);
        let mu = (
            c.analysis.pe.mu1.enclosure.inf(),
            c.analysis.pe.mu2.enclosure.sup(),
        );
        if let Some((pr, pmu)) = prev {
            for k in 0..4 {
                assert!(
                    r[k] <= pr[k],
                    "band {b:?}: rate {k} rose from {} to {}",
                    pr[k],
                    r[k]
                );
            }
            assert!(
                mu.0 <= pmu.0 && mu.1 >= pmu.1,
                "band {b:?}: PE bounds tightened"
            );
        }
        prev = Some((r, mu));
    }
    // The paper's rate survives a 1 % band (μ₁ moves by about 1 %); report what is proved.
    let c = with_band("one-percent", Some("0.01"));
    let r = rates(&c);
    assert!(
        r[0] > 1.3e-5 && r[0] < 1.4248e-5,
        "paper rate with 1% band: {}",
        r[0]
    );
}

#[test]
fn signals_inside_the_band_certify_at_least_as_well() {
    let band = 0.01;
    let c_band = with_band("band", Some("0.01"));
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for trial in 0..3 {
        // Perturb every weight inside the band and certify that exact signal.
        let dir = copy_fixture(&format!("inside{trial}"));
        let csv = std::fs::read_to_string(dir.join("weights.csv")).unwrap();
        let mut out = String::new();
        for (i, line) in csv.lines().enumerate() {
            if i == 0 {
                out.push_str(line);
            } else {
                let mut cells = line.split(',');
                out.push_str(cells.next().unwrap());
                for x in cells {
                    let w: f64 = x.parse().unwrap();
                    // Stay strictly inside: rounding of the written value must not leave the band.
                    let f = 1.0 + band * 0.999 * rng.gen_range(-1.0..1.0);
                    out.push_str(&format!(",{}", w * f));
                }
            }
            out.push('\n');
        }
        std::fs::write(dir.join("weights.csv"), out).unwrap();
        let c = certify(&CertifyArgs {
            network: dir.join("network.toml"),
            ..Default::default()
        })
        .unwrap();
        let (rb, ri) = (rates(&c_band), rates(&c));
        for k in 0..4 {
            assert!(
                ri[k] >= rb[k],
                "trial {trial}: rate {k}: inside {} < band {}",
                ri[k],
                rb[k]
            );
        }
        let (b1, i1) = (
            c_band.analysis.pe.mu1.enclosure,
            c.analysis.pe.mu1.enclosure,
        );
        assert!(i1.inf() >= b1.inf() && i1.sup() <= c_band.analysis.pe.mu1.enclosure.sup() + 1.0);
        let (b2, i2) = (
            c_band.analysis.pe.mu2.enclosure,
            c.analysis.pe.mu2.enclosure,
        );
        assert!(
            i2.sup() <= b2.sup(),
            "μ₂ inside {} > band {}",
            i2.sup(),
            b2.sup()
        );
    }
}

#[test]
fn lo_hi_columns_equal_to_the_value_are_the_nominal_signal() {
    // A band given as lo = hi = value certifies exactly like the plain file.
    let dir = copy_fixture("lohi");
    let csv = std::fs::read_to_string(dir.join("weights.csv")).unwrap();
    let mut out = String::new();
    for (i, line) in csv.lines().enumerate() {
        let cells: Vec<&str> = line.split(',').collect();
        out.push_str(cells[0]);
        for x in &cells[1..] {
            if i == 0 {
                out.push_str(&format!(",{x}_lo,{x}_hi"));
            } else {
                out.push_str(&format!(",{x},{x}"));
            }
        }
        out.push('\n');
    }
    std::fs::write(dir.join("weights.csv"), out).unwrap();
    let c = certify(&CertifyArgs {
        network: dir.join("network.toml"),
        ..Default::default()
    })
    .unwrap();
    let plain = with_band("plain", None);
    assert_eq!(rates(&c), rates(&plain));
}

/// Issue E item 5: on a wide band `certify` reported μ₁ ∈ [0, …] (its back-off overshot below
/// zero) while the checker's proof accepts μ₁ ≥ 1.4. The certified lower ends of μ₁ and upper
/// ends of μ₂ must be within a small relative tolerance of the best values the checker's
/// proofs accept, found here by an independent bisection on those proofs.
#[test]
fn wide_band_mu_bounds_are_nearly_the_best_provable() {
    use pecert::rigor::pe::{prove_mu1_at_least, prove_mu2_at_most, WindowProblem};
    use pecert::rigor::window::CumulativeIntegrals;

    let c = with_band("wide", Some("0.3"));
    let cum = CumulativeIntegrals::new(&c.network.signals);
    let pb = WindowProblem {
        cum: &cum,
        coords: &c.analysis.coords,
        window: c.analysis.window,
    };
    // Best accepted μ₁ lower bound: bisection between 0 (always accepted) and 2.1, above the
    // nominal signal's μ₁ ≈ 2.034 (refused, as checked).
    let top = 2.1;
    assert!(prove_mu1_at_least(&pb, top).is_err());
    let (mut ok, mut bad) = (0.0f64, top);
    for _ in 0..50 {
        let mid = 0.5 * (ok + bad);
        if prove_mu1_at_least(&pb, mid).is_ok() {
            ok = mid;
        } else {
            bad = mid;
        }
    }
    let mu1 = c.analysis.pe.mu1.enclosure.inf();
    eprintln!("μ₁: certified ≥ {mu1}, best accepted ≈ {ok}");
    assert!(ok > 1.0, "the band still proves μ₁ ≥ {ok}");
    assert!(prove_mu1_at_least(&pb, mu1).is_ok());
    assert!(
        mu1 >= ok * (1.0 - 1e-6),
        "μ₁ ≥ {mu1} certified, {ok} provable"
    );

    // μ₂: the least accepted upper bound, bracketed by the certified one and its half.
    let mu2 = c.analysis.pe.mu2.enclosure.sup();
    assert!(prove_mu2_at_most(&pb, mu2).is_ok());
    let (mut ok2, mut bad2) = (mu2 * 2.0, 0.0f64);
    assert!(prove_mu2_at_most(&pb, ok2).is_ok() && prove_mu2_at_most(&pb, bad2).is_err());
    for _ in 0..50 {
        let mid = 0.5 * (ok2 + bad2);
        if prove_mu2_at_most(&pb, mid).is_ok() {
            ok2 = mid;
        } else {
            bad2 = mid;
        }
    }
    eprintln!("μ₂: certified ≤ {mu2}, best accepted ≈ {ok2}");
    assert!(
        mu2 <= ok2 * (1.0 + 1e-6),
        "μ₂ ≤ {mu2} certified, {ok2} provable"
    );
}
