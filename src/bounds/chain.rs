//! The periodic rate as a chain of pieces: the untrusted proposer for
//! [`crate::rigor::chain`].
//!
//! Floating point chooses the breaks, the metrics `P_j` and the factors `ρ_j`; every number
//! returned has been proved by [`prove_chain`] (interval Cholesky on interval enclosures).
//!
//! # Strategy
//!
//! 1. *Local contraction.* The float held factors on `1⊥` (midpoints of the enclosures) are
//!    applied to one vector for a few periods (power iteration, renormalised in the Euclidean
//!    norm of `δ` at every segment), so that it follows the slowest (Floquet-dominant) direction;
//!    the last period records the log-contraction `ln g_i ≤ 0` of each segment.
//! 2. *Breaks.* A piece ends once it has contracted that direction by `e^{−θ}` (default
//!    `θ = 4`); a short remainder is merged into the last piece. Weak periods (`k = 0.1` on the
//!    paper fixture) are then a single piece, strong ones (`k = 50`: `e^{−129}`) about 30.
//! 3. *Scaling.* With `μ_j = ∏_{i ∈ piece j} g_i`, the product of `A_j/μ_j` is formed with
//!    scalar renormalisation (no underflow; in the coordinates `z` the dominant Floquet part keeps
//!    its relative accuracy), giving the Floquet multiplier `ρ(M)` as `e^{ln σ + Σ ln μ_j}`.
//!    The pieces get `ρ_j = μ_j e^{s}`, with `s` chosen so that `∏ρ_j = ρ(M)^{1−η}`.
//! 4. *Metrics.* The periodic Stein equation `P_{j−1} = B_jᵀ P_j B_j + G₀`, `B_j = A_j/ρ_j`,
//!    `P_N = P_0`: `P_0` solves the Stein equation of the scaled monodromy
//!    `M̃ = B_N ⋯ B_1` (spectral radius `e^{−ηL}` < 1 with `L = −ln ρ(M)`; Smith doubling) with the accumulated
//!    right-hand side, and `P_{N−1}, …, P_1` follow backwards by the recursion (sums of positive
//!    semidefinite terms: no cancellation). Then `ρ_j² P_{j−1} − A_jᵀ P_j A_j = ρ_j² G₀ ≻ 0`
//!    with a margin far above the enclosure widths. No inverse is needed, and the only
//!    whole-period products are of the scaled pieces `B_j` (of size about 1), never of the
//!    unscaled monodromy (`e^{−129}` at `k = 50`).
//! 5. *Tight factors.* Each `ρ_j` is replaced by the float generalised eigenvalue
//!    `√λ_max(A_jᵀP_jA_j, P_{j−1})` times `1 + 10⁻¹²·4^i`, the least `i` that proves; `c₁, c₂`
//!    likewise from the generalised eigenvalues of `(P_0, G₀)`. If a step cannot be proved, `η`
//!    is doubled (a few times) before giving up.

use inari::Interval;
use nalgebra::{DMatrix, SymmetricEigen};

use crate::model::Network;
use crate::rigor::chain::{
    piece_transitions, prove_chain, prove_link, segment_factors, ChainWitness,
};
use crate::rigor::matrix::IMatrix;
use crate::rigor::transition::{euclidean_metric, on_disagreement, prove_sandwich};
use crate::rigor::window::CumulativeIntegrals;

/// Tuning of the proposer (defaults: [`ChainOptions::default`]).
#[derive(Clone, Debug)]
pub struct ChainOptions {
    /// `θ`: a piece ends once it has contracted the dominant direction by `e^{−θ}`.
    pub piece_log_contraction: f64,
    /// `η`: the fraction of the Floquet rate given up for well-conditioned metrics (first try).
    pub eta: f64,
    /// Periods of power iteration before the local contractions are recorded.
    pub warmup_periods: usize,
}

impl Default for ChainOptions {
    fn default() -> Self {
        ChainOptions {
            piece_log_contraction: 4.0,
            eta: 1e-3,
            warmup_periods: 4,
        }
    }
}

/// Proposes and proves a periodic chain for a periodic network (default options). Returns the
/// witness and the proved enclosures of the rate and of the constant; `None` for non-periodic
/// signals, no contraction, or when no proof was found.
pub fn periodic_chain(
    net: &Network,
    cum: &CumulativeIntegrals,
) -> Option<(ChainWitness, Interval, Interval)> {
    periodic_chain_with(net, cum, &ChainOptions::default())
}

/// [`periodic_chain`] with explicit options.
pub fn periodic_chain_with(
    net: &Network,
    cum: &CumulativeIntegrals,
    opt: &ChainOptions,
) -> Option<(ChainWitness, Interval, Interval)> {
    chain_outcome_with(net, cum, opt).proved
}

/// What the chain search found: the proved chain, if any, and the float Floquet estimate it
/// computed on the way (the renormalised product of the pieces — accurate where the float
/// monodromy itself is swamped by rounding, e.g. k = 50 on the paper fixture).
#[derive(Clone, Debug, Default)]
pub struct ChainOutcome {
    pub proved: Option<(ChainWitness, Interval, Interval)>,
    /// `−ln ρ(M_τ|₁⊥)/τ` in floating point (an estimate).
    pub floquet_estimate: Option<f64>,
}

/// [`periodic_chain`] with the Floquet estimate.
pub fn chain_outcome(net: &Network, cum: &CumulativeIntegrals) -> ChainOutcome {
    chain_outcome_with(net, cum, &ChainOptions::default())
}

fn chain_outcome_with(
    net: &Network,
    cum: &CumulativeIntegrals,
    opt: &ChainOptions,
) -> ChainOutcome {
    let mut out = ChainOutcome::default();
    let Some(tau) = cum.period else { return out };
    let n = net.graph.n();
    if n < 2 || cum.segments() == 0 {
        return out;
    }
    let Ok(factors) = segment_factors(&net.graph, cum, net.gain.enclosure) else {
        return out;
    };
    let zf: Vec<DMatrix<f64>> = factors.iter().map(|f| on_disagreement(f).mid()).collect();
    let g0 = euclidean_metric(n).mid();
    let Some(growth) = local_growth(&zf, &g0, opt.warmup_periods) else {
        return out;
    };
    let breaks = choose_breaks(&growth, opt.piece_log_contraction);
    let Ok(pieces) = piece_transitions(&factors, &breaks) else {
        return out;
    };
    let am: Vec<DMatrix<f64>> = pieces.iter().map(|a| a.mid()).collect();
    let log_mu: Vec<f64> = breaks
        .windows(2)
        .map(|b| growth[b[0]..b[1]].iter().sum())
        .collect();
    let Some(log_sigma) = log_spectral_radius(&am, &log_mu) else {
        return out;
    };
    let log_floquet = log_sigma + log_mu.iter().sum::<f64>();
    if !(log_floquet < 0.0 && log_floquet.is_finite()) {
        return out;
    }
    out.floquet_estimate = Some(-log_floquet / tau.mid());
    let l = -log_floquet;
    let mut eta = opt.eta;
    for _ in 0..6 {
        if eta >= 0.5 {
            break;
        }
        // ∏ρ_j = ρ(M)^{1−η}: each piece gets its local contraction times a common factor.
        let shift = (log_sigma + eta * l) / am.len() as f64;
        let log_rho: Vec<f64> = log_mu.iter().map(|m| m + shift).collect();
        let found = periodic_stein(&am, &log_rho, &g0)
            .and_then(|p| prove_witness(&pieces, &am, p, &g0, breaks.clone(), tau));
        if found.is_some() {
            out.proved = found;
            return out;
        }
        eta *= 2.0;
    }
    out
}

/// Log-contraction of each segment along the dominant direction (power iteration in the
/// Euclidean norm of `δ`, `‖δ‖² = zᵀG₀z`), recorded in the period after `warmup` periods.
fn local_growth(zf: &[DMatrix<f64>], g0: &DMatrix<f64>, warmup: usize) -> Option<Vec<f64>> {
    let n1 = g0.nrows();
    // A generic start (no special relation to the graph).
    let mut v = DMatrix::from_fn(n1, 1, |a, _| {
        ((a as f64 + 1.0) * 0.754_877_666).fract() - 0.4
    });
    let norm = |v: &DMatrix<f64>| (v.transpose() * g0 * v)[(0, 0)].sqrt();
    let s = norm(&v);
    v /= s;
    let mut growth = vec![0.0; zf.len()];
    for p in 0..=warmup {
        for (i, a) in zf.iter().enumerate() {
            v = a * &v;
            let g = norm(&v);
            if !(g > 0.0 && g.is_finite()) {
                return None;
            }
            v /= g;
            if p == warmup {
                growth[i] = g.ln().min(0.0);
            }
        }
    }
    Some(growth)
}

/// Breaks where the accumulated contraction reaches `e^{−θ}`; a last piece contracting by less
/// than `e^{−θ/2}` is merged into the one before.
fn choose_breaks(growth: &[f64], theta: f64) -> Vec<usize> {
    let s = growth.len();
    let mut breaks = vec![0];
    let mut acc = 0.0;
    for (i, g) in growth.iter().enumerate() {
        acc -= g;
        if acc >= theta && i + 1 < s {
            breaks.push(i + 1);
            acc = 0.0;
        }
    }
    if breaks.len() > 1 && acc < theta / 2.0 {
        breaks.pop();
    }
    breaks.push(s);
    breaks
}

/// `ln ρ(∏_j A_j e^{−log_mu_j})`, the product formed with scalar renormalisation.
fn log_spectral_radius(am: &[DMatrix<f64>], log_mu: &[f64]) -> Option<f64> {
    let n1 = am.first()?.nrows();
    let mut c = DMatrix::<f64>::identity(n1, n1);
    let mut acc = 0.0;
    for (a, m) in am.iter().zip(log_mu) {
        c = a * c * (-m).exp();
        let s = c.amax();
        if !(s > 0.0 && s.is_finite()) {
            return None;
        }
        c /= s;
        acc += s.ln();
    }
    let sigma = c
        .complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max);
    (sigma > 0.0 && sigma.is_finite()).then(|| sigma.ln() + acc)
}

/// The periodic Stein chain `P_{j−1} = B_jᵀ P_j B_j + G₀` (`B_j = A_j e^{−log_rho_j}`,
/// `P_N = P_0`), returned as `P_0, …, P_{N−1}` (floats, symmetrised).
fn periodic_stein(
    am: &[DMatrix<f64>],
    log_rho: &[f64],
    g0: &DMatrix<f64>,
) -> Option<Vec<DMatrix<f64>>> {
    let n = am.len();
    let b: Vec<DMatrix<f64>> = am
        .iter()
        .zip(log_rho)
        .map(|(a, r)| a * (-r).exp())
        .collect();
    // P_0 = Q̂ + M̃ᵀ P_0 M̃ with Q̂ = Σ_j Ψ_{j−1}ᵀ G₀ Ψ_{j−1}, Ψ_j = B_j ⋯ B_1, M̃ = Ψ_N.
    let mut psi = DMatrix::<f64>::identity(g0.nrows(), g0.nrows());
    let mut qhat = DMatrix::<f64>::zeros(g0.nrows(), g0.nrows());
    for bj in &b {
        qhat += psi.transpose() * g0 * &psi;
        psi = bj * psi;
    }
    let p0 = stein(&psi, &qhat)?;
    let mut p = vec![p0.clone(); n];
    // Backwards: P_{j−1} = B_jᵀ P_j B_j + G₀ for j = N … 2 (P_N = P_0).
    let mut next = p0;
    for j in (2..=n).rev() {
        let bj = &b[j - 1];
        let prev = symmetric(&(bj.transpose() * &next * bj + g0));
        p[j - 1] = prev.clone();
        next = prev;
    }
    p.iter()
        .all(|m| m.iter().all(|x| x.is_finite()))
        .then_some(p)
}

/// Solves `P = Q + MᵀPM` by Smith's doubling (`ρ(M) < 1`): `P = Σ_k (Mᵀ)^k Q M^k`.
fn stein(m: &DMatrix<f64>, q: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let mut p = q.clone();
    let mut mk = m.clone();
    for _ in 0..64 {
        let next = &p + mk.transpose() * &p * &mk;
        mk = &mk * &mk;
        let done = (&next - &p).norm() <= 1e-17 * next.norm();
        p = next;
        if !p.iter().all(|x| x.is_finite()) {
            return None;
        }
        if done {
            return Some(symmetric(&p));
        }
    }
    None
}

/// `(X + Xᵀ)/2` with the lower triangle copied from the upper one (exactly symmetric floats).
fn symmetric(x: &DMatrix<f64>) -> DMatrix<f64> {
    let mut s = (x + x.transpose()) * 0.5;
    for a in 0..s.nrows() {
        for b in 0..a {
            s[(a, b)] = s[(b, a)];
        }
    }
    s
}

/// Generalised eigenvalues of the pair `(X, P)`, `P ≻ 0` (floats), ascending.
fn generalized_eigs(x: &DMatrix<f64>, p: &DMatrix<f64>) -> Option<Vec<f64>> {
    let l = p.clone().cholesky()?.l();
    let li = l.try_inverse()?;
    let s = &li * x * li.transpose();
    let mut e: Vec<f64> = SymmetricEigen::new(symmetric(&s))
        .eigenvalues
        .iter()
        .copied()
        .collect();
    e.sort_by(f64::total_cmp);
    e.iter().all(|x| x.is_finite()).then_some(e)
}

/// Tight `ρ_j`, `c₁`, `c₂` for the metrics `p`, proved; the witness and its proved enclosures.
fn prove_witness(
    pieces: &[IMatrix],
    am: &[DMatrix<f64>],
    p: Vec<DMatrix<f64>>,
    g0: &DMatrix<f64>,
    breaks: Vec<usize>,
    tau: Interval,
) -> Option<(ChainWitness, Interval, Interval)> {
    let n = am.len();
    // Joint scaling (the chain inequalities are homogeneous in the P_j): c₁ ≈ 1.
    let e0 = generalized_eigs(&p[0], g0)?;
    let lo = e0[0];
    if !(lo > 0.0) {
        return None;
    }
    let p: Vec<DMatrix<f64>> = p.iter().map(|m| symmetric(&(m / lo))).collect();
    let pi: Vec<IMatrix> = p.iter().map(IMatrix::from_f64).collect();
    let mut rhos = Vec::with_capacity(n);
    for j in 1..=n {
        let (prev, next) = (&p[j - 1], &p[j % n]);
        let a = &am[j - 1];
        let e = generalized_eigs(&(a.transpose() * next * a), prev)?;
        let est = e[e.len() - 1].max(0.0).sqrt();
        if !(est > 0.0) {
            return None;
        }
        let rho = prove_factor(est, |rho| {
            prove_link(&pieces[j - 1], &pi[j - 1], &pi[j % n], rho).is_ok()
        })?;
        rhos.push(rho);
    }
    let e0 = generalized_eigs(&p[0], g0)?;
    let (lo, hi) = (e0[0], e0[e0.len() - 1]);
    let g0i = IMatrix::from_f64(g0);
    let mut f = 1e-9;
    let (c1, c2) = loop {
        let (c1, c2) = (lo * (1.0 - f), hi * (1.0 + f));
        if prove_sandwich(&pi[0], &g0i, c1, c2) {
            break (c1, c2);
        }
        f *= 8.0;
        if f > 0.1 {
            return None;
        }
    };
    let witness = ChainWitness {
        breaks,
        metrics: p
            .iter()
            .map(|m| {
                (0..m.nrows())
                    .map(|a| m.row(a).iter().copied().collect())
                    .collect()
            })
            .collect(),
        rhos,
        c1,
        c2,
    };
    let (rate, constant) = prove_chain(pieces, tau, &witness).ok()?;
    Some((witness, rate, constant))
}

/// Smallest proved `est·(1 + 4^i·10⁻¹²)`, `i < 20`.
fn prove_factor(est: f64, proves: impl Fn(f64) -> bool) -> Option<f64> {
    let mut f = 1e-12;
    for _ in 0..20 {
        let rho = est * (1.0 + f);
        if proves(rho) {
            return Some(rho);
        }
        f *= 4.0;
    }
    None
}
