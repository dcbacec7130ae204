//! The periodic chain (`rigor::chain`, `bounds::chain`): rates and constants on the paper
//! fixture against the Floquet rate for k = 0.1, 1, 10, 50; tampered witnesses (ρ's, metrics,
//! breaks, each c₁,ⱼ and c₂,ⱼ) refused with a reason; random periodic networks give chain
//! rates at most an independent float Floquet rate; and the envelopes hold on exact float
//! flows from random real start times (not only grid points), on the fixture at k = 10 and on
//! the random networks.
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
use pecert::certificate::format::ChainWitness;
use pecert::model::{load_network, parse_decimal, Network};
use pecert::rigor::chain::{
    piece_lengths, piece_transitions, prove_chain, segment_factors, verify_chain,
};
use pecert::rigor::window::CumulativeIntegrals;
use pecert::rigor::{IMatrix, Interval};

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

/// The exact flow on `1⊥` in floats: each held segment's Laplacian on `1⊥` (orthonormal Helmert
/// basis, where the Euclidean norm is `‖δ‖`) eigen-decomposed once, so that
/// `exp(−k s L̃_i) = V diag(e^{−k s λ}) Vᵀ` for any part `s` of a segment — start times need not
/// be sample times.
struct Flow {
    eig: Vec<(DVector<f64>, DMatrix<f64>)>,
    h: f64,
    k: f64,
}

impl Flow {
    fn new(n: usize, edges: &[(usize, usize)], w: &[Vec<f64>], h: f64, k: f64) -> Self {
        let u = helmert(n);
        let eig = w
            .iter()
            .map(|row| {
                let mut l: DMatrix<f64> = DMatrix::zeros(n, n);
                for (e, &(a, b)) in edges.iter().enumerate() {
                    l[(a, a)] += row[e];
                    l[(b, b)] += row[e];
                    l[(a, b)] -= row[e];
                    l[(b, a)] -= row[e];
                }
                let lt = u.transpose() * l * &u;
                let e = SymmetricEigen::new((&lt + lt.transpose()) * 0.5);
                (e.eigenvalues, e.eigenvectors)
            })
            .collect();
        Flow { eig, h, k }
    }

    fn period(&self) -> f64 {
        self.h * self.eig.len() as f64
    }

    /// `exp(−k s L̃_i)` (`i` taken modulo the period's segments).
    fn factor(&self, i: usize, s: f64) -> DMatrix<f64> {
        let (lam, v) = &self.eig[i % self.eig.len()];
        v * DMatrix::from_diagonal(&lam.map(|x| (-self.k * s * x).exp())) * v.transpose()
    }

    /// From `t₀` for `periods` periods, at every sample time and at a random time inside every
    /// segment: the largest `‖Φ(t, t₀)‖ / (C e^{−r(t−t₀)})` (the worst initial state) and the
    /// largest `‖Φ(t, t₀)δ₀‖ / (C e^{−r(t−t₀)} ‖δ₀‖)` for one random `δ₀`.
    fn envelope_ratios(
        &self,
        t0: f64,
        periods: f64,
        r: f64,
        c: f64,
        rng: &mut ChaCha8Rng,
    ) -> (f64, f64) {
        let n1 = self.eig[0].0.len();
        let d0 = DVector::from_fn(n1, |_, _| rng.gen_range(-1.0..1.0));
        let mut phi = DMatrix::<f64>::identity(n1, n1);
        let (mut worst, mut random) = (0.0f64, 0.0f64);
        let mut check = |m: &DMatrix<f64>, t: f64| {
            let env = c * (-r * (t - t0)).exp();
            worst = worst.max(m.singular_values().max() / env);
            random = random.max((m * &d0).norm() / d0.norm() / env);
        };
        let mut i = (t0 / self.h).floor() as usize;
        let mut t = t0;
        let end = t0 + periods * self.period();
        while t < end {
            let seg_end = (i + 1) as f64 * self.h;
            let s = seg_end - t;
            let u = rng.gen_range(0.0..1.0) * s;
            check(&(self.factor(i, u) * &phi), t + u);
            phi = self.factor(i, s) * phi;
            t = seg_end;
            check(&phi, t);
            i += 1;
        }
        (worst, random)
    }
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
        // Every break is a grid point of the envelope: C stays within a few times what the
        // dynamics force (the quiet second half of the period alone forces C ≥ e^{rπ}), where
        // one grid point per period gave 86, 2.3·10⁴, 4·10²⁴ and 8·10¹¹².
        let (forced, most) = (
            (rate.inf() * std::f64::consts::PI).exp(),
            [10.0, 100.0, 1e9, 1e41],
        );
        let most = most[["0.1", "1", "10", "50"]
            .iter()
            .position(|g| *g == gain)
            .unwrap()];
        assert!(
            constant.sup() <= most && constant.inf() >= forced,
            "k = {gain}: constant {} (forced ≥ {forced:e})",
            constant.sup()
        );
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

/// The checker's verdict on a witness for the fixture: [`verify_chain`], with the enclosed
/// piece transitions and lengths of the untampered breaks computed once (exactly what
/// `verify_chain` computes for those breaks), so that many tamperings stay cheap.
struct Verifier {
    net: Network,
    cum: CumulativeIntegrals,
    breaks: Vec<usize>,
    pieces: Vec<IMatrix>,
    lengths: Vec<Interval>,
}

impl Verifier {
    fn new(net: &Network, cum: &CumulativeIntegrals, w: &ChainWitness) -> Self {
        let factors = segment_factors(&net.graph, cum, net.gain.enclosure).unwrap();
        Verifier {
            net: net.clone(),
            cum: cum.clone(),
            breaks: w.breaks.clone(),
            pieces: piece_transitions(&factors, &w.breaks).unwrap(),
            lengths: piece_lengths(cum, &w.breaks).unwrap(),
        }
    }

    fn verify(&self, w: &ChainWitness) -> Result<(Interval, Interval), String> {
        if w.breaks != self.breaks {
            return verify_chain(&self.net.graph, &self.cum, self.net.gain.enclosure, w);
        }
        prove_chain(&self.pieces, &self.lengths, self.cum.period.unwrap(), w)
    }

    fn refusal(&self, w: &ChainWitness) -> String {
        self.verify(w).expect_err("tampered witness refused")
    }
}

#[test]
fn tampered_chain_witnesses_are_refused_with_a_reason() {
    let (net, cum, w) = witness_k10();
    let v = Verifier::new(&net, &cum, &w);
    let proved = verify_chain(&net.graph, &cum, net.gain.enclosure, &w).unwrap();
    assert_eq!(v.verify(&w).unwrap(), proved);
    let n = w.pieces();

    // Each ρ_j lowered by 10⁻⁶ (relative): refused at that piece.
    for j in 0..n {
        let mut t = w.clone();
        t.rhos[j] *= 1.0 - 1e-6;
        let why = v.refusal(&t);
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
            let why = v.refusal(&t);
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
                    let verdict = v.verify(&t);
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
    assert!(v.refusal(&t).contains("not symmetric"));

    // A break moved by one segment either way: refused at a piece next to it whenever an
    // independent float evaluation of the moved pieces says a link became false, accepted when
    // it says all still hold (e.g. across a silent segment, whose factor is I, the pieces do
    // not change at all).
    let (mut moved_refused, mut moved_true) = (0, 0);
    for j in 1..n {
        for d in [-1i64, 1] {
            let mut t = w.clone();
            t.breaks[j] = (t.breaks[j] as i64 + d) as usize;
            let verdict = v.verify(&t);
            let Some(worst) = float_worst_ratio(&float_pieces_z(&t.breaks, "10"), &t) else {
                continue;
            };
            if worst > 1.0 + 1e-9 {
                let why = verdict.expect_err("a moved break making a link false is refused");
                assert!(
                    why.starts_with(&format!("piece {j} "))
                        || why.starts_with(&format!("piece {} ", j + 1)),
                    "break {j} moved by {d}: {why}"
                );
                moved_refused += 1;
            } else if worst < 1.0 - 1e-7 {
                assert!(
                    verdict.is_ok(),
                    "break {j} moved by {d}: still true, refused"
                );
                moved_true += 1;
            }
        }
    }
    assert!(
        moved_refused >= 10,
        "{moved_refused} moved breaks refused, {moved_true} still true"
    );

    // Each c₁,ⱼ raised, each c₂,ⱼ lowered (by 10⁻⁶, relative): refused at that metric's
    // sandwich.
    for j in 0..n {
        let mut t = w.clone();
        t.c1[j] *= 1.0 + 1e-6;
        let why = v.refusal(&t);
        assert!(
            why.contains(&format!("c₁G₀ ≺ P_{j} ≺ c₂G₀")),
            "c₁,{j}: {why}"
        );
        let mut t = w.clone();
        t.c2[j] *= 1.0 - 1e-6;
        let why = v.refusal(&t);
        assert!(
            why.contains(&format!("c₁G₀ ≺ P_{j} ≺ c₂G₀")),
            "c₂,{j}: {why}"
        );
    }
    // … while a c₁,ⱼ lowered or a c₂,ⱼ raised is still true (a larger constant results).
    let (_, c0) = proved;
    let mut t = w.clone();
    t.c1[n / 2] *= 0.5;
    t.c2[n / 3] *= 2.0;
    let (_, c) = v.verify(&t).expect("still true");
    assert!(c.sup() >= c0.sup(), "{c:?} vs {c0:?}");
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
/// `λ_max(A_jᵀP_jA_j, ρ_j²P_{j−1})`, `λ_max(c₁,ⱼG₀, P_j)`, `λ_max(P_j, c₂,ⱼG₀)` (all `< 1` when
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
    let mut worst: f64 = 0.0;
    for j in 0..n {
        let pj = m(&w.metrics[j]);
        worst = worst
            .max(ratio(&(&g0 * w.c1[j]), &pj)?)
            .max(ratio(&pj, &(&g0 * w.c2[j]))?);
    }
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
    t.c1[0] = 0.0;
    cases.push(("c₁ = 0", t));
    let mut t = w.clone();
    t.c2[2] = f64::NAN;
    cases.push(("c₂ NaN", t));
    let mut t = w.clone();
    t.c1[1] = -1.0;
    cases.push(("c₁ < 0", t));
    let mut t = w.clone();
    t.c2[1] = f64::INFINITY;
    cases.push(("c₂ ∞", t));
    let mut t = w.clone();
    t.c1.pop();
    cases.push(("too few c₁", t));
    let mut t = w.clone();
    t.c2.push(1.0);
    cases.push(("too many c₂", t));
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
fn fixture_k10_flows_from_random_times_stay_under_the_envelope() {
    // The envelope ‖δ(t)‖ ≤ C e^{−r(t−t₀)} ‖δ(t₀)‖ against exact float flows of the fixture at
    // k = 10 over two periods, from 64 start times (random reals in the period, and the start of
    // the long quiet stretch where the worst case begins), for the worst initial state and a
    // random one. The constant is also nearly attained: some flow reaches more than a tenth of
    // it (with one grid point per period C was 10¹⁶ times larger than any flow).
    let (net, cum) = fixture("10");
    let (_, rate, constant) = periodic_chain(&net, &cum).expect("chain proved");
    let (r, c) = (rate.inf(), constant.sup());
    let h = std::f64::consts::TAU / 2000.0;
    let flow = Flow::new(4, &PAPER_EDGES, &fixture_weights(), h, 10.0);
    let mut rng = ChaCha8Rng::seed_from_u64(10);
    let mut reached = 0.0f64;
    for s in 0..64 {
        let t0 = if s < 4 {
            1.85 + 0.01 * s as f64
        } else {
            rng.gen_range(0.0..std::f64::consts::TAU)
        };
        let (worst, random) = flow.envelope_ratios(t0, 2.0, r, c, &mut rng);
        assert!(
            worst <= 1.0 + 1e-9 && random <= worst * (1.0 + 1e-9),
            "envelope ({r}, {c}) exceeded ({worst}, {random}) from t₀ = {t0}"
        );
        reached = reached.max(worst);
    }
    assert!(reached > 0.1, "the flows reach only {reached} of C = {c}");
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
        // Exact float flows from random real start times, for the worst initial state and a
        // random one: under the envelope at every sample time and inside every segment.
        let flow = Flow::new(n, &edges, &w, h, gain);
        let mut rng = ChaCha8Rng::seed_from_u64(1000 + seed);
        let (r, c) = (rate.inf(), constant.sup());
        for _ in 0..8 {
            let t0 = rng.gen_range(0.0..tau);
            let (worst, random) = flow.envelope_ratios(t0, 3.0, r, c, &mut rng);
            assert!(
                worst <= 1.0 + 1e-9 && random <= worst * (1.0 + 1e-9),
                "seed {seed}: envelope ({r}, {c}) exceeded ({worst}, {random}) from t₀ = {t0}"
            );
        }
    }
    assert!(cases >= 16, "too few connected cases: {cases}");
    assert!(proved >= cases - 2, "proved only {proved} of {cases}");
    assert!(multi >= 8, "too few multi-piece chains: {multi}");
}
