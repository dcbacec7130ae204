//! The periodic chain (`rigor::chain`, `bounds::chain`): rates on the paper fixture against the
//! Floquet rate for k = 0.1, 1, 10, 50; tampered witnesses refused with a reason; random
//! periodic networks give chain rates at most an independent float Floquet rate, and their
//! envelopes hold on simulations.
//!
//! The reference Floquet rate here is computed independently of the crate: each held factor is
//! `exp(−k h L̃)` with `L̃ = UᵀLU` the Laplacian on `1⊥` in an orthonormal (Helmert) basis `U`,
//! from a symmetric eigen-decomposition (nalgebra), and the monodromy is the product of these
//! factors renormalised by a scalar at every step (in a basis of `1⊥` the dominant Floquet part
//! keeps its relative accuracy; only the scale would underflow).

use nalgebra::{DMatrix, DVector, SymmetricEigen};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use pecert::bounds::chain::periodic_chain;
use pecert::model::{load_network, parse_decimal, Network};
use pecert::rigor::chain::{verify_chain, ChainWitness};
use pecert::rigor::window::CumulativeIntegrals;

const FIXTURE: &str = "fixtures/paper-4-agents/network.toml";
const PAPER_EDGES: [(usize, usize); 5] = [(0, 1), (1, 2), (2, 3), (3, 1), (0, 2)];

fn fixture(gain: &str) -> (Network, CumulativeIntegrals) {
    let mut net = load_network(FIXTURE.as_ref()).unwrap();
    net.gain = parse_decimal(gain).unwrap();
    let cum = CumulativeIntegrals::new(&net.signals);
    (net, cum)
}

fn fixture_weights() -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string("fixtures/paper-4-agents/weights.csv").unwrap();
    text.lines()
        .skip(1)
        .map(|l| l.split(',').skip(1).map(|x| x.parse().unwrap()).collect())
        .collect()
}

/// Orthonormal basis of `1⊥` (Helmert): column `j` is `(1, …, 1, −j, 0, …)/√(j(j+1))`.
fn helmert(n: usize) -> DMatrix<f64> {
    DMatrix::from_fn(n, n - 1, |i, j| {
        let j1 = (j + 1) as f64;
        let s = (j1 * (j1 + 1.0)).sqrt();
        if i <= j {
            1.0 / s
        } else if i == j + 1 {
            -j1 / s
        } else {
            0.0
        }
    })
}

/// The held factors on `1⊥` (orthonormal basis), `exp(−k h UᵀLU)` by eigen-decomposition.
fn factors_on_complement(
    n: usize,
    edges: &[(usize, usize)],
    w: &[Vec<f64>],
    h: f64,
    k: f64,
) -> Vec<DMatrix<f64>> {
    let u = helmert(n);
    w.iter()
        .map(|row| {
            let mut l: DMatrix<f64> = DMatrix::zeros(n, n);
            for (e, &(a, b)) in edges.iter().enumerate() {
                l[(a, a)] += row[e];
                l[(b, b)] += row[e];
                l[(a, b)] -= row[e];
                l[(b, a)] -= row[e];
            }
            let lt = u.transpose() * l * &u;
            let lt = (&lt + lt.transpose()) * 0.5;
            let eig = SymmetricEigen::new(lt);
            let d = DMatrix::from_diagonal(&eig.eigenvalues.map(|x: f64| (-k * h * x).exp()));
            &eig.eigenvectors * d * eig.eigenvectors.transpose()
        })
        .collect()
}

/// Independent float Floquet rate `−ln ρ(M|₁⊥)/τ`.
fn floquet_rate(factors: &[DMatrix<f64>], tau: f64) -> f64 {
    let n1 = factors[0].nrows();
    let mut c = DMatrix::<f64>::identity(n1, n1);
    let mut log_scale = 0.0;
    for f in factors {
        c = f * c;
        let s = c.amax();
        c /= s;
        log_scale += s.ln();
    }
    let rho = c
        .complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max);
    -(rho.ln() + log_scale) / tau
}

#[test]
fn paper_fixture_chain_rates_within_one_percent_of_floquet() {
    let w = fixture_weights();
    let h = std::f64::consts::TAU / 2000.0;
    let known = [
        ("0.1", 0.08301),
        ("1", 0.6001),
        ("10", 4.312),
        ("50", 20.50),
    ];
    for (gain, known) in known {
        let k: f64 = gain.parse().unwrap();
        let floquet = floquet_rate(
            &factors_on_complement(4, &PAPER_EDGES, &w, h, k),
            std::f64::consts::TAU,
        );
        assert!(
            (floquet - known).abs() <= 1e-3 * known,
            "k = {gain}: reference Floquet {floquet} vs known {known}"
        );
        let (net, cum) = fixture(gain);
        let (witness, rate, constant) = periodic_chain(&net, &cum).expect("chain proved");
        assert!(
            rate.sup() <= floquet * (1.0 + 1e-6),
            "k = {gain}: chain rate {} above Floquet {floquet}",
            rate.sup()
        );
        assert!(
            rate.inf() >= 0.99 * floquet,
            "k = {gain}: chain rate {} vs Floquet {floquet}",
            rate.inf()
        );
        assert!(constant.sup().is_finite() && constant.inf() >= 1.0);
        // The single-product periodic rate at k = 1 is 0.5997: the chain is not worse.
        if gain == "1" {
            assert!(rate.inf() >= 0.5997, "k = 1: {}", rate.inf());
        }
        // Strong contraction needs several pieces; the checker's entry point agrees.
        if k >= 10.0 {
            assert!(witness.pieces() > 1, "k = {gain}: one piece");
        }
        let (r2, c2) =
            verify_chain(&net.graph, &cum, net.gain.enclosure, &witness).expect("verifies");
        assert_eq!((r2, c2), (rate, constant));
    }
}

/// A proved witness for the fixture at k = 10 (several pieces).
fn witness_k10() -> (Network, CumulativeIntegrals, ChainWitness) {
    let (net, cum) = fixture("10");
    let (w, _, _) = periodic_chain(&net, &cum).expect("chain proved");
    assert!(w.pieces() >= 3, "want several pieces, got {}", w.pieces());
    (net, cum, w)
}

fn refusal(net: &Network, cum: &CumulativeIntegrals, w: &ChainWitness) -> String {
    verify_chain(&net.graph, cum, net.gain.enclosure, w).expect_err("tampered witness refused")
}

#[test]
fn tampered_chain_witnesses_are_refused_with_a_reason() {
    let (net, cum, w) = witness_k10();
    assert!(verify_chain(&net.graph, &cum, net.gain.enclosure, &w).is_ok());
    let n = w.pieces();

    // Each ρ_j lowered by 10⁻⁶ (relative): refused at that piece.
    for j in 0..n {
        let mut t = w.clone();
        t.rhos[j] *= 1.0 - 1e-6;
        let why = refusal(&net, &cum, &t);
        assert!(
            why.starts_with(&format!("piece {} ", j + 1)),
            "ρ_{}: {why}",
            j + 1
        );
    }

    // Each metric scaled by 1 ± 10⁻⁴: the links next to it are tight, so one of them fails.
    for j in 0..n {
        for f in [1.0 + 1e-4, 1.0 - 1e-4] {
            let mut t = w.clone();
            for row in t.metrics[j].iter_mut() {
                for x in row.iter_mut() {
                    *x *= f;
                }
            }
            let why = refusal(&net, &cum, &t);
            assert!(
                why.starts_with("piece") || why.contains("c₁G₀"),
                "P_{j} × {f}: {why}"
            );
        }
    }

    // One metric entry changed (symmetrically, so the witness stays well formed): refused
    // whenever an independent float evaluation says an inequality became false, accepted
    // whenever it says all still hold with a clear margin (the tampered claim is still true).
    let float_pieces = float_pieces_z(&w.breaks, "10");
    let mut refused = 0;
    for j in 0..n {
        for a in 0..3 {
            for b in a..3 {
                for f in [1.0 + 1e-4, 1.0 - 1e-4, 1.01, 0.99] {
                    let mut t = w.clone();
                    t.metrics[j][a][b] *= f;
                    t.metrics[j][b][a] = t.metrics[j][a][b];
                    let verdict = verify_chain(&net.graph, &cum, net.gain.enclosure, &t);
                    let Some(worst) = float_worst_ratio(&float_pieces, &t) else {
                        continue;
                    };
                    if worst > 1.0 + 1e-9 {
                        let why = verdict.expect_err("a false inequality is refused");
                        assert!(
                            why.starts_with("piece") || why.contains("c₁G₀"),
                            "P_{j}[{a}][{b}] × {f}: {why}"
                        );
                        refused += 1;
                    } else if worst < 1.0 - 1e-7 {
                        assert!(
                            verdict.is_ok(),
                            "P_{j}[{a}][{b}] × {f}: still true, refused"
                        );
                    }
                }
            }
        }
    }
    assert!(
        refused >= 6 * n * 2,
        "only {refused} entry tamperings made a claim false"
    );

    // … or asymmetrically: refused as not symmetric.
    let mut t = w.clone();
    t.metrics[1][0][1] *= 1.0 + 1e-15;
    assert!(refusal(&net, &cum, &t).contains("not symmetric"));

    // A break moved by one segment either way: refused at a piece next to it.
    for j in 1..n {
        for d in [-1i64, 1] {
            let mut t = w.clone();
            t.breaks[j] = (t.breaks[j] as i64 + d) as usize;
            let why = refusal(&net, &cum, &t);
            assert!(
                why.starts_with(&format!("piece {j} "))
                    || why.starts_with(&format!("piece {} ", j + 1)),
                "break {j} moved by {d}: {why}"
            );
        }
    }

    // c₁ raised, c₂ lowered (by 10⁻⁶, relative): refused at the sandwich.
    let mut t = w.clone();
    t.c1 *= 1.0 + 1e-6;
    assert!(refusal(&net, &cum, &t).contains("c₁G₀ ≺ P_0 ≺ c₂G₀"));
    let mut t = w.clone();
    t.c2 *= 1.0 - 1e-6;
    assert!(refusal(&net, &cum, &t).contains("c₁G₀ ≺ P_0 ≺ c₂G₀"));
}

/// The fixture's float piece transitions in the witness coordinates `z` (first `n − 1` entries
/// of `δ`): `A_z = S A_U S⁻¹` with `S = [I 0] U`.
fn float_pieces_z(breaks: &[usize], gain: &str) -> Vec<DMatrix<f64>> {
    let h = std::f64::consts::TAU / 2000.0;
    let f = factors_on_complement(
        4,
        &PAPER_EDGES,
        &fixture_weights(),
        h,
        gain.parse().unwrap(),
    );
    let u = helmert(4);
    let s = u.rows(0, 3).into_owned();
    let si = s.clone().try_inverse().unwrap();
    breaks
        .windows(2)
        .map(|b| {
            let a = f[b[0]..b[1]]
                .iter()
                .fold(DMatrix::identity(3, 3), |acc, fi| fi * acc);
            &s * a * &si
        })
        .collect()
}

/// The largest ratio "left side / right side" over the witness's inequalities, in floats:
/// `λ_max(A_jᵀP_jA_j, ρ_j²P_{j−1})`, `λ_max(c₁G₀, P_0)`, `λ_max(P_0, c₂G₀)` (all `< 1` when
/// the claims hold). `None` if some right side is not positive definite in floats.
fn float_worst_ratio(pieces: &[DMatrix<f64>], w: &ChainWitness) -> Option<f64> {
    let m = |rows: &Vec<Vec<f64>>| DMatrix::from_fn(3, 3, |a, b| rows[a][b]);
    let ratio = |x: &DMatrix<f64>, y: &DMatrix<f64>| -> Option<f64> {
        let l = y.clone().cholesky()?.l();
        let li = l.try_inverse()?;
        let s = &li * x * li.transpose();
        let s = (&s + s.transpose()) * 0.5;
        Some(SymmetricEigen::new(s).eigenvalues.max())
    };
    let n = pieces.len();
    let g0 = DMatrix::from_fn(3, 3, |a, b| if a == b { 2.0 } else { 1.0 });
    let p0 = m(&w.metrics[0]);
    let mut worst = ratio(&(&g0 * w.c1), &p0)?.max(ratio(&p0, &(&g0 * w.c2))?);
    for j in 1..=n {
        let a = &pieces[j - 1];
        let lhs = a.transpose() * m(&w.metrics[j % n]) * a;
        let rhs = m(&w.metrics[j - 1]) * w.rhos[j - 1].powi(2);
        worst = worst.max(ratio(&lhs, &rhs)?);
    }
    Some(worst)
}

#[test]
fn malformed_chain_witnesses_are_refused_without_panicking() {
    let (net, cum, w) = witness_k10();
    let segments = cum.segments();
    let mut cases: Vec<(&str, ChainWitness)> = Vec::new();
    let mut t = w.clone();
    t.rhos[0] = 0.0;
    cases.push(("ρ = 0", t));
    let mut t = w.clone();
    t.rhos[1] = -0.5;
    cases.push(("ρ < 0", t));
    let mut t = w.clone();
    t.rhos[1] = f64::NAN;
    cases.push(("ρ NaN", t));
    let mut t = w.clone();
    t.rhos[1] = f64::INFINITY;
    cases.push(("ρ ∞", t));
    let mut t = w.clone();
    t.rhos.pop();
    cases.push(("too few ρ", t));
    let mut t = w.clone();
    t.metrics.push(t.metrics[0].clone());
    cases.push(("too many metrics", t));
    let mut t = w.clone();
    t.metrics[0].pop();
    cases.push(("metric with a missing row", t));
    let mut t = w.clone();
    t.metrics[2][1].push(1.0);
    cases.push(("metric with a long row", t));
    let mut t = w.clone();
    t.metrics[0][1][1] = f64::NAN;
    cases.push(("metric NaN", t));
    let mut t = w.clone();
    t.metrics[0][2][0] = f64::INFINITY;
    t.metrics[0][0][2] = f64::INFINITY;
    cases.push(("metric ∞", t));
    let mut t = w.clone();
    *t.breaks.last_mut().unwrap() = segments - 1;
    cases.push(("breaks short of the period", t));
    let mut t = w.clone();
    *t.breaks.last_mut().unwrap() = segments + 1;
    cases.push(("breaks beyond the period", t));
    let mut t = w.clone();
    t.breaks[0] = 1;
    cases.push(("first break not 0", t));
    let mut t = w.clone();
    t.breaks.swap(1, 2);
    cases.push(("breaks not increasing", t));
    let mut t = w.clone();
    t.breaks[2] = t.breaks[1];
    cases.push(("empty piece", t));
    let mut t = w.clone();
    t.breaks = vec![0];
    cases.push(("no piece", t));
    let mut t = w.clone();
    t.c1 = 0.0;
    cases.push(("c₁ = 0", t));
    let mut t = w.clone();
    t.c2 = f64::NAN;
    cases.push(("c₂ NaN", t));
    let mut t = w.clone();
    t.rhos = vec![1.5; t.rhos.len()];
    cases.push(("no contraction", t));
    for (what, t) in cases {
        let r = verify_chain(&net.graph, &cum, net.gain.enclosure, &t);
        assert!(r.is_err(), "{what}: accepted");
    }
    // Non-periodic signals: no periodic chain.
    let mut cum2 = cum.clone();
    cum2.period = None;
    assert!(verify_chain(&net.graph, &cum2, net.gain.enclosure, &w).is_err());
}

#[test]
fn witness_serde_round_trip_and_unknown_fields() {
    let (_, _, w) = witness_k10();
    let text = serde_json::to_string(&w).unwrap();
    let back: ChainWitness = serde_json::from_str(&text).unwrap();
    assert_eq!(back, w);
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["extra"] = serde_json::Value::from(1);
    assert!(serde_json::from_value::<ChainWitness>(v).is_err());
}

/// A periodic network with random weights on a random connected graph, written to `dir`.
fn random_network(
    dir: &std::path::Path,
    seed: u64,
    gain: f64,
) -> (usize, Vec<(usize, usize)>, Vec<Vec<f64>>, f64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = rng.gen_range(3..=6);
    let mut edges: Vec<(usize, usize)> = (1..n).map(|v| (rng.gen_range(0..v), v)).collect();
    for _ in 0..rng.gen_range(0..=3) {
        let (a, b) = (rng.gen_range(0..n), rng.gen_range(0..n));
        if a != b && !edges.contains(&(a, b)) && !edges.contains(&(b, a)) {
            edges.push((a, b));
        }
    }
    let samples = rng.gen_range(5..=60);
    let h = 0.125;
    let w: Vec<Vec<f64>> = (0..samples)
        .map(|_| {
            edges
                .iter()
                .map(|_| {
                    if rng.gen_bool(0.5) {
                        0.0
                    } else {
                        rng.gen_range(0.0..3.0f64)
                    }
                })
                .collect()
        })
        .collect();
    std::fs::create_dir_all(dir).unwrap();
    let nodes: Vec<String> = (0..n).map(|i| format!("\"a{i}\"")).collect();
    let es: Vec<String> = edges
        .iter()
        .map(|(a, b)| format!("[\"a{a}\", \"a{b}\"]"))
        .collect();
    let end = h * samples as f64;
    std::fs::write(
        dir.join("network.toml"),
        format!(
            "name = \"random-{seed}\"\ngain = {gain}\nnodes = [{}]\nedges = [{}]\n[signals]\nfile = \"w.csv\"\nend = {end}\nperiodic = true\n",
            nodes.join(", "),
            es.join(", ")
        ),
    )
    .unwrap();
    let mut csv = String::from("t");
    for i in 0..edges.len() {
        csv.push_str(&format!(",e{}", i + 1));
    }
    csv.push('\n');
    for (j, row) in w.iter().enumerate() {
        csv.push_str(&format!("{}", h * j as f64));
        for x in row {
            csv.push_str(&format!(",{x}"));
        }
        csv.push('\n');
    }
    std::fs::write(dir.join("w.csv"), csv).unwrap();
    (n, edges, w, h)
}

#[test]
fn random_periodic_networks_chain_rates_are_sound() {
    let mut proved = 0;
    let mut multi = 0;
    let mut cases = 0;
    for seed in 0..24u64 {
        let gain = [1.0, 4.0, 12.0, 30.0][seed as usize % 4];
        let dir = std::env::temp_dir().join(format!("pecert-chain-{}-{seed}", std::process::id()));
        let (n, edges, w, h) = random_network(&dir, seed, gain);
        let net = load_network(&dir.join("network.toml")).unwrap();
        let cum = CumulativeIntegrals::new(&net.signals);
        let factors = factors_on_complement(n, &edges, &w, h, gain);
        let tau = h * w.len() as f64;
        let floquet = floquet_rate(&factors, tau);
        let _ = std::fs::remove_dir_all(&dir);
        if !(floquet > 1e-9) {
            continue; // the union graph never connects: no rate to compare
        }
        cases += 1;
        let Some((witness, rate, constant)) = periodic_chain(&net, &cum) else {
            continue;
        };
        proved += 1;
        if witness.pieces() > 1 {
            multi += 1;
        }
        assert!(
            rate.inf() <= floquet * (1.0 + 1e-9),
            "seed {seed}: chain rate {} > Floquet {floquet}",
            rate.inf()
        );
        assert!(
            rate.inf() >= 0.99 * floquet,
            "seed {seed}: chain rate {} far below Floquet {floquet}",
            rate.inf()
        );
        // Simulate on 1⊥ (orthonormal coordinates keep relative accuracy): the envelope
        // ‖δ(t)‖ ≤ C e^{−r(t−t₀)} ‖δ(t₀)‖ at every sample time of 3 periods, from t₀ = 0 and
        // from t₀ = a sample time in the first period.
        let (r, c) = (rate.inf(), constant.sup());
        let mut rng = ChaCha8Rng::seed_from_u64(1000 + seed);
        for _ in 0..4 {
            let start = rng.gen_range(0..w.len());
            let mut d = DVector::from_fn(n - 1, |_, _| rng.gen_range(-1.0..1.0));
            let d0 = d.norm();
            for step in 0..3 * w.len() {
                d = &factors[(start + step) % w.len()] * d;
                let t = h * (step + 1) as f64;
                assert!(
                    d.norm() <= c * (-r * t).exp() * d0 * (1.0 + 1e-9),
                    "seed {seed}: envelope ({r}, {c}) violated at t = {t} from sample {start}"
                );
            }
        }
    }
    assert!(cases >= 16, "too few connected cases: {cases}");
    assert!(proved >= cases - 2, "proved only {proved} of {cases}");
    assert!(multi >= 8, "too few multi-piece chains: {multi}");
}
