//! The step envelope (`envelope`): every step against an independent float computation of the
//! worst case over sample starts (exact exponentials of each held Laplacian, partial holds
//! included, the norm on `1⊥` from a singular value decomposition), on random periodic and
//! finite-horizon networks; tampering refused; `simulate` draws and checks it.

use std::path::Path;

use nalgebra::DMatrix;
use pecert::certificate::{check_certificate, Certificate};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde_json::Value;

use crate::common::{certify_out, run_bin, temp, Draw, Net};

/// An orthonormal basis `U` (`n × (n − 1)`) of `1⊥`: the last `n − 1` columns of the
/// Householder reflector that maps `1/√n` to `e_1`.
fn basis_perp(n: usize) -> DMatrix<f64> {
    let mut v = nalgebra::DVector::from_element(n, 1.0 / (n as f64).sqrt());
    v[0] -= 1.0;
    let h = DMatrix::identity(n, n) - (&v * v.transpose()) * (2.0 / v.norm_squared());
    h.columns(1, n - 1).into_owned()
}

/// Below this factor the float reference is not trusted to resolve the worst case (its
/// rounding is relative to the product of the factors' norms, not to the product's norm;
/// unprojected, `‖Φ − 11ᵀ/n‖` already fails near 1e-13): steps with smaller factors follow
/// from the larger ones by the same composition and are not compared.
const FLOAT_FLOOR: f64 = 1e-12;

/// `max_i ‖Φ(t_i + θ, t_i)‖` over the sample starts `t_i` (on a finite horizon, those with
/// `t_i + θ ≤ t_N`; `None` when there is none): products of exact float exponentials, the
/// last hold cut where `t_i + θ` falls.
fn worst_over_samples(net: &Net, theta: f64) -> Option<f64> {
    let n_seg = net.times.len();
    let tau = net.end - net.times[0];
    let start = |j: usize| net.times[j % n_seg] + (j / n_seg) as f64 * tau;
    let u = basis_perp(net.n);
    let mut worst: Option<f64> = None;
    for i in 0..n_seg {
        let t = net.times[i] + theta;
        if !net.periodic && t > net.end {
            continue;
        }
        // The product restricted to 1⊥ (each factor is symmetric and maps 1⊥ into itself).
        let mut phi = DMatrix::identity(net.n - 1, net.n - 1);
        let mut j = i;
        loop {
            let (a, b) = (start(j), start(j + 1));
            let until = b.min(t);
            if until > a {
                phi = u.transpose() * net.step(j % n_seg, until - a, net.gain) * &u * phi;
            }
            if b >= t {
                break;
            }
            j += 1;
        }
        let v = phi.singular_values().max();
        worst = Some(worst.map_or(v, |w: f64| w.max(v)));
    }
    worst
}

fn draw(samples: usize) -> Draw {
    crate::common::small_draw(3..=5, 0..=3, samples)
}

/// Certifies `net` with every default bound, checks it, and compares each step of the
/// envelope with the float worst case: never below it, and each step made of one settle
/// claim tight (3 % earlier the float worst case is still above its factor). Returns the
/// number of steps compared.
fn compare(net: &Net, tag: &str) -> usize {
    let dir = temp(tag);
    let network = net.write(&dir, tag);
    let out = dir.join("c.json");
    let cert = certify_out(&network, &out, false);
    let report = check_certificate(&out).expect("checkable");
    assert!(report.all_hold(), "{tag}: {:?}", report.results);
    let env = cert.envelope.as_ref().expect("an envelope");
    let h = (0..net.times.len())
        .map(|j| net.times.get(j + 1).copied().unwrap_or(net.end) - net.times[j])
        .fold(0.0, f64::max);
    let mut compared = 0;
    for (j, p) in env.points.iter().enumerate() {
        if p.factor < FLOAT_FLOOR {
            break;
        }
        let Some(w) = worst_over_samples(net, p.tau) else {
            continue;
        };
        assert!(
            w <= p.factor * (1.0 + 1e-6),
            "{tag} point {j}: E({}) ≤ {:e} but a sample start gives {w:e}",
            p.tau,
            p.factor
        );
        if p.from.len() == 1 && p.from[0].1 == 1 {
            // T* ≥ tau/1.02 (the settle claims' tightness), and the sample starts' own T* is
            // at most one hold shorter (a start between samples needs at most the later
            // sample's time plus the rest of the hold).
            if let Some(early) = worst_over_samples(net, 0.97 * p.tau - h) {
                assert!(
                    early > p.factor,
                    "{tag} point {j}: at 0.97·tau − h the worst case {early:e} is already \
                     below the factor {:e}: the step is not within 3 % of T*",
                    p.factor
                );
            }
        }
        compared += 1;
    }
    // The rate the steps imply, at lags up to twice the last step (past it, the last step
    // repeats), wherever the float reference resolves the bound.
    let rate = env.rate.expect("a rate from the steps");
    let last = env.points.last().unwrap().tau;
    for i in 1..=40 {
        let theta = 2.0 * last * i as f64 / 40.0;
        let bound = rate.constant * (-rate.rate * theta).exp();
        if bound < FLOAT_FLOOR {
            break;
        }
        if let Some(w) = worst_over_samples(net, theta) {
            assert!(
                w <= bound * (1.0 + 1e-6),
                "{tag}: C·exp(−rθ) = {bound:e} at θ = {theta} but a sample start gives {w:e}"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    compared
}

/// [`compare`] on random networks drawn from `seed`, one per gain; at least `min` steps.
fn compare_random(seed: u64, samples: usize, periodic: bool, gains: &[f64], min: usize) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let kind = if periodic { "periodic" } else { "finite" };
    let mut compared = 0;
    for (case, &gain) in gains.iter().enumerate() {
        let net = Net::random(&mut rng, &draw(samples), periodic, gain);
        compared += compare(&net, &format!("envelope-{kind}-{case}"));
    }
    assert!(compared >= min, "only {compared} steps compared");
}

#[test]
fn envelope_steps_bound_the_float_worst_case_periodic() {
    compare_random(61, 30, true, &[1.0, 6.0], 10);
}

#[test]
fn envelope_steps_bound_the_float_worst_case_finite_horizon() {
    compare_random(67, 150, false, &[3.0, 12.0], 4);
}

/// The checker's verdict on `envelope` after `edit` (`Err`: the check stopped, with its
/// message).
fn verdict(tag: &str, edit: impl Fn(&mut Value)) -> Result<Option<String>, String> {
    crate::common::paper_verdict(&format!("envelope-tamper-{tag}"), "envelope", edit)
}

fn scale(v: &mut Value, f: f64) {
    *v = Value::from(v.as_f64().unwrap() * f);
}

/// The index of the first point composing more than one settle claim.
fn composite(v: &Value) -> usize {
    v["envelope"]["points"]
        .as_array()
        .unwrap()
        .iter()
        .position(|p| p["from"].as_array().unwrap().len() > 1)
        .expect("a composed point")
}

#[test]
fn the_checked_in_envelope_holds_and_weakened_still_holds() {
    assert_eq!(verdict("plain", |_| {}), Ok(None));
    // Every factor raised (still decreasing), every tau raised (still increasing), and the
    // rate they imply weakened to match.
    let weaker = verdict("weaker", |v| {
        for p in v["envelope"]["points"].as_array_mut().unwrap() {
            scale(&mut p["factor"], 1.0 + 1e-3);
            scale(&mut p["tau"], 1.0 + 1e-3);
        }
        scale(&mut v["envelope"]["rate"]["rate"], 0.99);
        scale(&mut v["envelope"]["rate"]["constant"], 1.01);
    });
    assert_eq!(weaker, Ok(None));
}

#[test]
fn a_cut_or_misattributed_step_is_refused() {
    let text = std::fs::read_to_string("certificates/paper-4-agents.json").unwrap();
    let v: Value = serde_json::from_str(&text).unwrap();
    let c = composite(&v);
    let refused = |tag: &str, edit: &dyn Fn(&mut Value), needle: &str| {
        let r = verdict(tag, edit).expect("checked, not bad input");
        assert!(
            r.as_deref().is_some_and(|r| r.contains(needle)),
            "{tag}: {r:?} should name {needle}"
        );
    };
    // A composed point 1 % early, or with a factor 1 % too small.
    refused(
        "tau",
        &|v| scale(&mut v["envelope"]["points"][c]["tau"], 0.99),
        &format!("points[{c}]"),
    );
    refused(
        "factor",
        &|v| scale(&mut v["envelope"]["points"][c]["factor"], 0.99),
        &format!("points[{c}]"),
    );
    // The first point attributed to a faster claim than it is made of.
    refused(
        "from",
        &|v| {
            let p = &mut v["envelope"]["points"][0];
            let i = p["from"][0][0].as_u64().unwrap();
            p["from"] = serde_json::json!([[(i + 1) % 4, 1]]);
        },
        "points[0]",
    );
    // Out of order.
    refused(
        "order",
        &|v| {
            let pts = v["envelope"]["points"].as_array_mut().unwrap();
            pts.swap(0, 1);
        },
        "points[1]",
    );
    // A point resting on a settle claim that is refused.
    refused(
        "unsound-settle",
        &|v| {
            scale(&mut v["settle"][0]["time"]["upper"], 0.9);
            scale(&mut v["settle"][0]["time"]["lower"], 0.5);
        },
        "does not hold",
    );
    refused(
        "words",
        &|v| {
            let s = v["envelope"]["statement"]
                .as_str()
                .unwrap()
                .replace("factor ≥", "factor ≥ ½·");
            v["envelope"]["statement"] = Value::from(s);
        },
        "statement",
    );
}

#[test]
fn a_raised_envelope_rate_is_refused_and_a_weakened_one_holds() {
    let raised = verdict("rate-up", |v| {
        scale(&mut v["envelope"]["rate"]["rate"], 1.01);
    });
    assert!(
        raised
            .as_ref()
            .is_ok_and(|r| r.as_deref().is_some_and(|r| r.contains("rate:"))),
        "{raised:?}"
    );
    let cut = verdict("constant-cut", |v| {
        scale(&mut v["envelope"]["rate"]["constant"], 0.99);
    });
    assert!(
        cut.as_ref()
            .is_ok_and(|r| r.as_deref().is_some_and(|r| r.contains("rate:"))),
        "{cut:?}"
    );
    let weaker = verdict("rate-weaker", |v| {
        scale(&mut v["envelope"]["rate"]["rate"], 0.9);
        scale(&mut v["envelope"]["rate"]["constant"], 1.1);
    });
    assert_eq!(weaker, Ok(None));
}

/// On the finite log at high gain the grid-window contraction is past the precision floor and
/// not proved, while the envelope's rate is, with a modest constant: it rests on settling
/// times, which compose below any single product's width.
#[test]
fn the_finite_log_at_high_gain_gets_a_rate_from_the_envelope() {
    let network = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/finite-log/network.toml");
    for gain in [20.0, 50.0] {
        let c = pecert::app::certify(&pecert::app::CertifyArgs {
            network: network.clone(),
            gain: Some(format!("{gain}")),
            ..Default::default()
        })
        .unwrap();
        let cert = &c.certificate;
        assert!(cert.rates.contraction.is_none(), "k = {gain}");
        let env = cert.envelope.as_ref().expect("an envelope");
        let rate = env.rate.expect("a rate from the envelope");
        let gramian = cert.rates.gramian.as_ref().unwrap().lower;
        assert!(
            rate.rate > 100.0 * gramian,
            "k = {gain}: {rate:?} vs {gramian}"
        );
        assert!(rate.constant <= 1e3 * (1.0 + 1e-9), "k = {gain}: {rate:?}");
    }
}

#[test]
fn an_envelope_beyond_the_point_limit_is_bad_input() {
    let err = verdict("many", |v| {
        let p = v["envelope"]["points"][0].clone();
        v["envelope"]["points"] = Value::Array(vec![p; 257]);
    })
    .expect_err("refused before any proof");
    assert!(
        err.contains("envelope.points") && err.contains("256"),
        "{err}"
    );
    let err = verdict("long-from", |v| {
        v["envelope"]["points"][0]["from"] = Value::Array(vec![serde_json::json!([0, 1]); 65]);
    })
    .expect_err("refused before any proof");
    assert!(err.contains("envelope.points[0].from"), "{err}");
}

#[test]
fn simulate_draws_and_checks_the_envelope() {
    let dir = temp("envelope-simulate");
    std::fs::create_dir_all(&dir).unwrap();
    let plot = dir.join("sim.svg");
    let run = run_bin(
        &[
            "simulate".as_ref(),
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("fixtures/paper-4-agents/network.toml")
                .as_os_str(),
            "--x0".as_ref(),
            "0.1,0.1,0.77,0.8".as_ref(),
            "--until".as_ref(),
            "40".as_ref(),
            "--json".as_ref(),
            "-q".as_ref(),
            "--plot".as_ref(),
            plot.as_os_str(),
        ],
        std::time::Duration::from_secs(120),
    );
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let v: Value = serde_json::from_str(&run.stdout).unwrap();
    let env = v["envelopes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["name"] == "settle")
        .expect("the step envelope is checked");
    assert_eq!(env["held"], true);
    assert!(env["rate"].is_null());
    let steps = env["steps"].as_array().unwrap();
    let cert: Certificate =
        serde_json::from_str(&std::fs::read_to_string("certificates/paper-4-agents.json").unwrap())
            .unwrap();
    assert_eq!(steps.len(), cert.envelope.unwrap().points.len());
    // Measured from the first step on, the trajectory comes within a factor 20 of the
    // envelope (the initial state is not the worst one).
    let closest = env["closest_ratio"].as_f64().unwrap();
    assert!(closest > 0.05 && closest <= 1.0, "{closest}");
    let svg = std::fs::read_to_string(&plot).unwrap();
    assert!(svg.contains("envelope:settle") && svg.contains("settle:lower"));
    let _ = std::fs::remove_dir_all(&dir);
}
