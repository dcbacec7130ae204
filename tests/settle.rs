//! Settling times (`settle`): the certified `T*(ε)` against an independent float computation
//! (exact exponentials of each held Laplacian from symmetric eigen-decompositions, products
//! walked from every sample start with the ends on a fine grid, the norm on `1⊥` from a
//! singular value decomposition), on random periodic and finite-horizon networks and on the
//! paper fixture at k = 1 and k = 50; and tampering with a settle claim refused.

use std::path::{Path, PathBuf};

use nalgebra::DMatrix;
use pecert::certificate::check_certificate;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde_json::Value;

use crate::common::{certify_out, temp, Draw, Net};

/// Whether `‖Φ − 11ᵀ/n‖₂ ≤ eps`, the norm of a doubly stochastic `Φ` on `1⊥`
/// (`Φ·11ᵀ/n = 11ᵀ/n`): by the Frobenius norm when it decides (`‖C‖₂ ≤ ‖C‖_F ≤ √n‖C‖₂`),
/// else by the singular values.
fn settled(phi: &DMatrix<f64>, eps: f64) -> bool {
    let n = phi.nrows();
    let c = phi - DMatrix::from_element(n, n, 1.0 / n as f64);
    let f = c.norm();
    if f <= eps {
        return true;
    }
    if f > eps * (n as f64).sqrt() {
        return false;
    }
    c.singular_values().max() <= eps
}

/// A float estimate of `T*(ε)`: with `stride = 1` from every start on a grid of `fine` parts
/// per hold (`T*` is then within one fine step of this), otherwise from every `stride`-th
/// sample start (`T*` is at least this less one fine step, and at most this plus `stride`
/// sample steps): from each start, the first point of the fine grid where the norm on `1⊥`
/// is at most `ε`;
/// on a finite horizon a start that never gets there counts `t_N − t_i`. `None` when a
/// periodic start needs more than `max_periods` periods.
fn tstar(net: &Net, eps: f64, fine: usize, max_periods: usize, stride: usize) -> Option<f64> {
    let n_seg = net.times.len();
    let len = |j: usize| net.times.get(j + 1).copied().unwrap_or(net.end) - net.times[j];
    let steps: Vec<DMatrix<f64>> = (0..n_seg)
        .map(|j| net.step(j, len(j) / fine as f64, net.gain))
        .collect();
    let tau = net.end - net.times[0];
    let mut worst = 0.0f64;
    // With stride 1, the starts are every point of the fine grid; otherwise every `stride`-th
    // sample time.
    let offsets = if stride == 1 { fine } else { 1 };
    for (i, r0) in (0..n_seg)
        .step_by(stride)
        .flat_map(|i| (0..offsets).map(move |r| (i, r)))
    {
        let from = net.times[i] + r0 as f64 * len(i) / fine as f64;
        let mut phi = DMatrix::identity(net.n, net.n);
        let mut j = i;
        let settled = loop {
            if !net.periodic && j >= n_seg {
                break None;
            }
            if j >= i + max_periods * n_seg {
                return None;
            }
            let seg = j % n_seg;
            let h = len(seg) / fine as f64;
            let mut done = None;
            let first = if j == i { r0 + 1 } else { 1 };
            for r in first..=fine {
                phi = &steps[seg] * &phi;
                if settled(&phi, eps) {
                    done = Some(net.times[seg] + (j / n_seg) as f64 * tau + r as f64 * h);
                    break;
                }
            }
            if let Some(at) = done {
                break Some(at);
            }
            j += 1;
        };
        worst = worst.max(match settled {
            Some(at) => at - from,
            None => net.end - from,
        });
    }
    Some(worst)
}

/// The certificate's settle claims as `(eps, lower, upper)`.
fn claims(path: &Path) -> Vec<(f64, f64, f64)> {
    let v: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    v["settle"]
        .as_array()
        .map(|a| {
            a.iter()
                .map(|c| {
                    (
                        c["eps"].as_f64().unwrap(),
                        c["time"]["lower"].as_f64().unwrap(),
                        c["time"]["upper"].as_f64().unwrap(),
                    )
                })
                .collect()
        })
        .unwrap_or_default()
}

/// `pecert certify NETWORK --bounds pe,settle EXTRA… --out OUT`, which must succeed, and
/// `check` of the result, which must hold.
fn certify_settle(network: &Path, out: &Path, extra: &[&str], tag: &str) {
    let mut args: Vec<&std::ffi::OsStr> = vec!["certify".as_ref(), network.as_os_str()];
    args.extend(extra.iter().map(|a| std::ffi::OsStr::new(*a)));
    args.extend([
        "--bounds".as_ref(),
        "pe,settle".as_ref(),
        "--out".as_ref(),
        out.as_os_str(),
        "-q".as_ref(),
    ]);
    let run = crate::common::run_bin(&args, std::time::Duration::from_secs(120));
    assert_eq!(run.code, Some(0), "{tag}: certify failed: {}", run.stderr);
    let report = check_certificate(out).expect("checkable");
    assert!(report.all_hold(), "{tag}: {:?}", report.results);
}

/// Certifies `net`'s settling times only, checks the certificate, and compares each claim
/// with the float estimate: `lower ≤ T* ≤ upper` within the estimate's resolution, and
/// `upper` within 2 % of the estimate. Returns the number of claims compared.
fn compare(net: &Net, tag: &str) -> usize {
    let dir = temp(tag);
    let network = net.write(&dir, tag);
    let out = dir.join("c.json");
    certify_settle(&network, &out, &[], tag);
    let h = (0..net.times.len())
        .map(|j| net.times.get(j + 1).copied().unwrap_or(net.end) - net.times[j])
        .fold(0.0, f64::max);
    let fine = 32;
    let mut compared = 0;
    for (eps, lower, upper) in claims(&out) {
        let Some(t) = tstar(net, eps, fine, 40, 1) else {
            continue;
        };
        let tol = 1e-9 * (1.0 + t);
        assert!(
            upper >= t - h / fine as f64 - tol,
            "{tag} ε = {eps}: upper {upper} below the float T* ≈ {t}"
        );
        assert!(
            lower <= t + h + tol,
            "{tag} ε = {eps}: lower {lower} above the float T* ≈ {t} (+ one step {h})"
        );
        assert!(
            upper <= 1.02 * t,
            "{tag} ε = {eps}: upper {upper} more than 2 % above the float T* ≈ {t}"
        );
        if lower > 0.0 {
            assert!(upper <= 1.02 * lower, "{tag} ε = {eps}: [{lower}, {upper}]");
        }
        compared += 1;
    }
    let _ = std::fs::remove_dir_all(&dir);
    compared
}

fn draw(samples: usize) -> Draw {
    crate::common::small_draw(3..=6, 0..=4, samples)
}

#[test]
fn settling_times_match_a_float_computation_periodic() {
    let mut rng = ChaCha8Rng::seed_from_u64(41);
    let mut compared = 0;
    for (case, gain) in [1.0, 4.0, 20.0].into_iter().enumerate() {
        let net = Net::random(&mut rng, &draw(30), true, gain);
        compared += compare(&net, &format!("settle-periodic-{case}"));
    }
    assert!(compared >= 4, "only {compared} claims compared");
}

#[test]
fn settling_times_match_a_float_computation_finite_horizon() {
    let mut rng = ChaCha8Rng::seed_from_u64(43);
    let mut compared = 0;
    for (case, gain) in [2.0, 10.0].into_iter().enumerate() {
        let net = Net::random(&mut rng, &draw(120), false, gain);
        compared += compare(&net, &format!("settle-finite-{case}"));
    }
    assert!(compared >= 2, "only {compared} claims compared");
}

/// The paper fixture's signals as a test network (edge weights 4 sin²(i t) while
/// `t < d_i·2π`, sampled at `t_j = j·2π/2000`), for the float estimate.
fn paper_net(gain: f64) -> Net {
    let n_samples = 2000;
    let h = 2.0 * std::f64::consts::PI / n_samples as f64;
    let d = [0.1, 0.2, 0.3, 0.4, 0.5];
    let times: Vec<f64> = (0..n_samples).map(|j| j as f64 * h).collect();
    let csv = std::fs::read_to_string("fixtures/paper-4-agents/weights.csv").unwrap();
    let w: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').skip(1).map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(w.len(), n_samples);
    assert!(w[0].len() == d.len());
    Net {
        n: 4,
        edges: vec![(0, 1), (1, 2), (2, 3), (3, 1), (0, 2)],
        times,
        end: 2.0 * std::f64::consts::PI,
        w,
        periodic: true,
        gain,
        window: None,
    }
}

#[test]
fn paper_fixture_settling_times_within_two_percent_at_k_1_and_50() {
    for gain in [1.0f64, 50.0] {
        let dir = crate::common::paper_layout(&format!("settle-paper-{gain}"), false);
        let out: PathBuf = dir.join("c.json");
        let g = format!("{gain}");
        certify_settle(
            &dir.join("fixtures/paper-4-agents/network.toml"),
            &out,
            &["--gain", &g],
            &format!("paper k = {gain}"),
        );
        let net = paper_net(gain);
        let c = claims(&out);
        assert_eq!(
            c.len(),
            4,
            "both default ε and the envelope's two levels are claimed at k = {gain}"
        );
        let h = 2.0 * std::f64::consts::PI / 2000.0;
        // Every 8th sample start, ends on a grid of 2 parts per hold.
        let (fine, stride) = (2, 8);
        for (eps, lower, upper) in c {
            let t = tstar(&net, eps, fine, 10, stride).expect("settles within ten periods");
            let tol = 1e-9;
            assert!(
                upper >= t - h / fine as f64 - tol,
                "k = {gain}, ε = {eps}: {upper} < {t}"
            );
            assert!(
                lower <= t + stride as f64 * h + tol,
                "k = {gain}, ε = {eps}: {lower} > {t}"
            );
            assert!(upper <= 1.02 * t, "k = {gain}, ε = {eps}: {upper} vs {t}");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}

/// The finite-log fixture as a test network (its CSV read directly; edges as its network
/// file lists them: the ring s1 … s6, then s1-s4, s2-s5, s3-s6).
fn finite_log_net(gain: f64) -> Net {
    let csv = std::fs::read_to_string("fixtures/finite-log/weights.csv").unwrap();
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    Net {
        n: 6,
        edges: vec![
            (0, 1),
            (1, 2),
            (2, 3),
            (3, 4),
            (4, 5),
            (5, 0),
            (0, 3),
            (1, 4),
            (2, 5),
        ],
        times: rows.iter().map(|r| r[0]).collect(),
        end: 29.048,
        w: rows.iter().map(|r| r[1..].to_vec()).collect(),
        periodic: false,
        gain,
        window: None,
    }
}

/// At k = 50 a single hold of the log contracts by up to e⁻³⁰: the search's float filter
/// must still see settled windows (it once lost them to rounding along 1 and to subnormal
/// centring, and claimed only the horizon).
#[test]
fn finite_log_settling_times_within_two_percent_at_k_50() {
    let dir = temp("settle-finite-log-50");
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("c.json");
    certify_settle(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/finite-log/network.toml"),
        &out,
        &["--gain", "50"],
        "finite-log k = 50",
    );
    let net = finite_log_net(50.0);
    let mut compared = 0;
    for (eps, lower, upper) in claims(&out) {
        let t = tstar(&net, eps, 32, 1, 1).expect("a finite horizon");
        assert!(upper >= t - 0.2 / 32.0, "ε = {eps}: {upper} < {t}");
        assert!(upper <= 1.02 * t, "ε = {eps}: {upper} vs the float T* {t}");
        assert!(
            lower > 0.0 && upper <= 1.02 * lower,
            "ε = {eps}: [{lower}, {upper}]"
        );
        compared += 1;
    }
    assert_eq!(compared, 4);
    let _ = std::fs::remove_dir_all(&dir);
}

fn layout(tag: &str) -> PathBuf {
    crate::common::paper_layout(&format!("settle-tamper-{tag}"), true)
}

/// The checker's verdict on `settle[0]` after `edit`.
fn verdict(tag: &str, edit: impl Fn(&mut Value)) -> Option<String> {
    crate::common::paper_verdict(&format!("settle-tamper-{tag}"), "settle[0]", edit)
        .expect("checkable")
}

fn scale(v: &mut Value, f: f64) {
    *v = Value::from(v.as_f64().unwrap() * f);
}

#[test]
fn settle_claims_hold_untampered_and_weakened() {
    assert_eq!(verdict("ok", |_| {}), None);
    // A longer time, a shorter lower end, a larger ε: weaker claims, still true.
    assert_eq!(
        verdict("weaker-up", |v| scale(
            &mut v["settle"][0]["time"]["upper"],
            1.05
        )),
        None
    );
    assert_eq!(
        verdict("weaker-lo", |v| scale(
            &mut v["settle"][0]["time"]["lower"],
            0.9
        )),
        None
    );
}

#[test]
fn cut_settle_times_and_false_words_are_refused() {
    // The time cut by 3 % (the lower end lowered too, so that the pair stays ordered).
    let cut = verdict("cut", |v| {
        scale(&mut v["settle"][0]["time"]["upper"], 0.97);
        scale(&mut v["settle"][0]["time"]["lower"], 0.9);
    });
    assert!(
        cut.as_deref().is_some_and(|r| r.contains("time.upper")),
        "{cut:?}"
    );
    // The lower end raised by 3 % (the upper end raised too, so that the pair stays ordered
    // and the upper claim, now weaker, still holds).
    let raised = verdict("raised", |v| {
        scale(&mut v["settle"][0]["time"]["lower"], 1.03);
        scale(&mut v["settle"][0]["time"]["upper"], 1.05);
    });
    assert!(
        raised.as_deref().is_some_and(|r| r.contains("time.lower")),
        "{raised:?}"
    );
    let eps = verdict("eps", |v| scale(&mut v["settle"][0]["eps"], 0.5));
    assert!(
        eps.is_some(),
        "a smaller ε with the same time must be refused"
    );
    let words = verdict("words", |v| {
        let s = v["settle"][0]["statement"]
            .as_str()
            .unwrap()
            .replace("≤ ε", "≤ ε/2");
        v["settle"][0]["statement"] = Value::from(s);
    });
    assert!(
        words.as_deref().is_some_and(|r| r.contains("statement")),
        "{words:?}"
    );
    let no_witness = verdict("below", |v| {
        v["settle"][0]["witness"]
            .as_object_mut()
            .unwrap()
            .remove("below");
    });
    assert!(
        no_witness.is_some(),
        "a lower end without its witness is refused"
    );
    let shifted = verdict("shift", |v| {
        let b = &mut v["settle"][0]["witness"]["below"];
        let (a, e) = (b[0].as_u64().unwrap(), b[1].as_u64().unwrap());
        *b = serde_json::json!([a, e / 2 + a / 2]);
    });
    assert!(
        shifted.is_some(),
        "a witness window too short for the lower end is refused"
    );
}

#[test]
fn a_settle_claim_beyond_the_work_limit_is_bad_input() {
    let root = layout("limit");
    let path = root.join("certificates/paper-4-agents.json");
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    v["settle"][0]["time"]["upper"] = Value::from(1e15);
    std::fs::write(&path, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    let err = check_certificate(&path).expect_err("refused before any proof");
    let msg = err.to_string();
    assert!(
        msg.contains("settle[0].time.upper") && msg.contains("settle_work"),
        "{msg}"
    );
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn certify_out_has_settle_claims_by_default() {
    let dir = temp("settle-default");
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let net = Net::random(&mut rng, &draw(20), true, 2.0);
    let network = net.write(&dir, "settle-default");
    let cert = certify_out(&network, &dir.join("c.json"), false);
    assert_eq!(
        cert.settle.len(),
        4,
        "the default ε are 1e-3 and 1e-6, then the envelope's levels 1e-1 and 1e-2"
    );
    assert!(cert.settle[0].eps <= 1e-3 && cert.settle[1].eps <= 1e-6);
    assert!(cert.settle[2].eps <= 1e-1 && cert.settle[3].eps <= 1e-2);
    assert!(cert.settle[2].eps > 0.0999 && cert.settle[3].eps > 0.00999);
    assert!(cert.envelope.is_some());
    assert!(cert.settle[0].time.upper < cert.settle[1].time.upper);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn too_many_eps_are_bad_input_naming_the_flag() {
    let dir = temp("settle-many-eps");
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let network = Net::random(&mut rng, &draw(10), true, 1.0).write(&dir, "many");
    let list: Vec<String> = (1..=17).map(|i| format!("{i}e-3")).collect();
    let list = list.join(",");
    let run = crate::common::run_bin(
        &[
            "certify".as_ref(),
            network.as_os_str(),
            "--eps".as_ref(),
            list.as_ref(),
        ],
        std::time::Duration::from_secs(60),
    );
    assert_eq!(run.code, Some(2), "{}", run.stderr);
    assert!(
        run.stderr.contains("--eps") && run.stderr.contains("16"),
        "{}",
        run.stderr
    );
    let _ = std::fs::remove_dir_all(&dir);
}
