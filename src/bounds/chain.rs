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
//!    the last period records the log-contraction `ln g_i ≤ 0` of each segment, and `r̂ = −Σ ln
//!    g_i / τ` estimates the rate.
//! 2. *Breaks.* A piece ends once it has contracted that direction by `e^{−θ}` (default
//!    `θ = 4`: no piece contracts too strongly to be proved) or has lasted `ω/r̂` (default
//!    `ω = ½`: every break is a grid point of the envelope, and a wait inside a piece costs the
//!    constant at most `e^{ω}`; but at most about 256 pieces by this rule, to keep witnesses
//!    small); a short remainder is merged into the last piece when that stays within both. On the paper fixture: 2 pieces at `k = 0.1`, 8 at `k = 1`, 55 at
//!    `k = 10`, 251 at `k = 50`.
//! 3. *Scaling.* With `μ_j = ∏_{i ∈ piece j} g_i`, the product of `A_j/μ_j` is formed with
//!    scalar renormalisation (no underflow; in the coordinates `z` the dominant Floquet part keeps
//!    its relative accuracy), giving the Floquet multiplier `ρ(M)` as `e^{ln σ + Σ ln μ_j}` and,
//!    by repeated squaring, its eigenvector `v_0`; `v_j ∝ A_j v_{j−1}` is the dominant direction
//!    at break `j`. The pieces get `ρ_j = μ_j e^{s}`, with `s` chosen so that
//!    `∏ρ_j = ρ(M)^{1−η}` (default `η = 10⁻⁴`).
//! 4. *Metrics.* The periodic Stein equation `P_{j−1} = B_jᵀ P_j B_j + Q_j`, `B_j = A_j/ρ_j`,
//!    `P_N = P_0`: `P_0` solves the Stein equation of the scaled monodromy `M̃ = B_N ⋯ B_1`
//!    (spectral radius `e^{−ηL}` < 1 with `L = −ln ρ(M)`; Smith doubling) with the accumulated
//!    right-hand side, and `P_{N−1}, …, P_1` follow backwards by the recursion (sums of positive
//!    semidefinite terms: no cancellation). Then `ρ_j² P_{j−1} − A_jᵀ P_j A_j = ρ_j² Q_j ≻ 0`.
//!    `Q_j = G₀ − (1 − ε) G₀v_{j−1}v_{j−1}ᵀG₀` weighs the dominant direction by only
//!    `ε = γ(1 − e^{−2ηL})/N` (default `γ = 1`): the scaled pieces hardly contract it, so it
//!    sums `Q_j` over about `1/(2ηL)` periods, and with `Q_j = G₀` its weight would be
//!    `N/(2ηL)` times that of the directions the dynamics crush — sandwich ratios
//!    `c₂,ⱼ/c₁,ⱼ` in the thousands, which enter the constant. With this `Q_j` they stay
//!    between 1.5 and about 150 on the paper fixture, for `k = 0.1 … 50`. (If that fails,
//!    `Q_j = G₀` is tried.) No inverse is needed, and the only whole-period products are of
//!    the scaled pieces `B_j` (of size about 1), never of the unscaled monodromy (`e^{−129}` at
//!    `k = 50`).
//! 5. *Tight factors.* Each `ρ_j` is replaced by the float generalised eigenvalue
//!    `√λ_max(A_jᵀP_jA_j, P_{j−1})` times `1 + 10⁻¹²·4^i`, the least `i` that proves (this
//!    recovers most of `η`: the proved rates match the Floquet estimate to about 10⁻⁹); each
//!    `c₁,ⱼ, c₂,ⱼ` likewise from the extreme generalised eigenvalues of `(P_j, G₀)` widened by
//!    `1 ∓ 10⁻⁹·8^i`. If a step cannot be proved, `η` is doubled (a few times) before giving
//!    up.

use inari::Interval;
use nalgebra::DMatrix;

use crate::certificate::format::ChainWitness;
use crate::model::Network;
use crate::rigor::band::{centred_rho, has_band};
use crate::rigor::chain::{
    centred_pieces, piece_lengths, piece_transitions, prove_chain_centred, segment_factors,
};
use crate::rigor::matrix::IMatrix;
use crate::rigor::mr::NonNegMr;
use crate::rigor::scalar::point;
use crate::rigor::transition::{euclidean_metric, prove_sandwich, Congruence, HeldFactors};
use crate::rigor::window::CumulativeIntegrals;

use super::float::{generalized_eigs, stein, symmetric};

/// Tuning of the proposer (defaults: [`ChainOptions::default`]).
#[derive(Clone, Debug)]
pub struct ChainOptions {
    /// `θ`: a piece ends once it has contracted the dominant direction by `e^{−θ}`.
    pub piece_log_contraction: f64,
    /// `η`: the fraction of the Floquet rate given up for well-conditioned metrics (first try).
    pub eta: f64,
    /// Periods of power iteration before the local contractions are recorded.
    pub warmup_periods: usize,
    /// `ω`: a piece also ends once it lasts `ω / r̂` (`r̂` the power-iteration estimate of the
    /// rate), so that no wait inside a piece costs the constant more than `e^{ω}`.
    pub piece_rate_time: f64,
    /// The duration rule alone makes at most about this many pieces (it then uses
    /// `τ/max_timed_pieces` instead of `ω/r̂`), so that witnesses of fast networks stay small.
    pub max_timed_pieces: usize,
    /// `γ`: the weight the metrics give the dominant (slowest) direction, in units of `G₀`
    /// (`0`: the plain periodic Stein chain with `G₀` at every link, whose dominant weight
    /// grows like `N/(2ηL)`).
    pub dominant_weight: f64,
}

impl Default for ChainOptions {
    fn default() -> Self {
        ChainOptions {
            piece_log_contraction: 4.0,
            eta: 1e-4,
            warmup_periods: 4,
            piece_rate_time: 0.5,
            max_timed_pieces: 256,
            dominant_weight: 1.0,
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
    chain_outcome_with(net, cum, opt, &HeldFactors::none()).proved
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
/// The held factors come from `cache` when it has them and the signals are not a band (a
/// band's chain follows the centre signal's factors).
pub fn chain_outcome(
    net: &Network,
    cum: &CumulativeIntegrals,
    cache: &HeldFactors,
) -> ChainOutcome {
    chain_outcome_with(net, cum, &ChainOptions::default(), cache)
}

fn chain_outcome_with(
    net: &Network,
    cum: &CumulativeIntegrals,
    opt: &ChainOptions,
    cache: &HeldFactors,
) -> ChainOutcome {
    let mut out = ChainOutcome::default();
    let Some(tau) = cum.period else { return out };
    let n = net.graph.n();
    if n < 2 || cum.segments() == 0 {
        return out;
    }
    // A band: propose and prove on the centre signal, with the perturbation bounds of the
    // centred form (rigor::band); the floats below then follow the centre.
    let band = has_band(cum);
    let centre_cum;
    let cum_f = if band {
        let mut c = cum.clone();
        c.weights = c
            .weights
            .map(|w| point(w.mid().max(w.inf()).max(0.0)))
            .shared();
        centre_cum = c;
        &centre_cum
    } else {
        cum
    };
    let computed;
    let factors: &[NonNegMr] = match cache.get().filter(|f| !band && f.len() == cum.segments()) {
        Some(f) => f,
        None => match segment_factors(&net.graph, cum_f, net.gain.enclosure) {
            Ok(f) => {
                computed = f;
                &computed
            }
            Err(_) => return out,
        },
    };
    let zf: Vec<DMatrix<f64>> = factors
        .iter()
        .map(|f| on_disagreement_f64(&f.mid))
        .collect();
    let g0 = euclidean_metric(n).mid();
    let Some((growth, directions)) = local_growth(&zf, &g0, opt.warmup_periods) else {
        return out;
    };
    let durations: Vec<f64> = cum
        .times
        .windows(2)
        .map(|t| (t[1] - t[0]).mid().max(0.0))
        .collect();
    let rate_estimate = -growth.iter().sum::<f64>() / tau.mid();
    let max_duration = if rate_estimate > 0.0 {
        (opt.piece_rate_time / rate_estimate).max(tau.mid() / opt.max_timed_pieces.max(1) as f64)
    } else {
        f64::INFINITY
    };
    let breaks = choose_breaks(&growth, &durations, opt.piece_log_contraction, max_duration);
    let (pieces, eps) = if band {
        match centred_pieces(&net.graph, cum, net.gain.enclosure, &breaks) {
            Ok((p, e)) => (p, Some(e)),
            Err(_) => return out,
        }
    } else {
        match piece_transitions(factors, &breaks) {
            Ok(p) => (p, None),
            Err(_) => return out,
        }
    };
    let Ok(lengths) = piece_lengths(cum, &breaks) else {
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
    // The dominant direction at every break: from the monodromy's dominant eigenvector when it
    // is real and separated, else the power-iteration vectors.
    let dominant = dominant_directions(&am, &log_mu, &g0).unwrap_or_else(|| {
        breaks[..breaks.len() - 1]
            .iter()
            .map(|&b| directions[b].clone())
            .collect()
    });
    let mut eta = opt.eta;
    for _ in 0..6 {
        if eta >= 0.5 {
            break;
        }
        // ∏ρ_j = ρ(M)^{1−η}: each piece gets its local contraction times a common factor.
        let shift = (log_sigma + eta * l) / am.len() as f64;
        let log_rho: Vec<f64> = log_mu.iter().map(|m| m + shift).collect();
        let mut weights = vec![opt.dominant_weight];
        if opt.dominant_weight > 0.0 {
            weights.push(0.0);
        }
        for gamma in weights {
            let q = link_weights(&dominant, &g0, gamma, eta * l);
            let found = periodic_stein(&am, &log_rho, &q).and_then(|p| {
                prove_witness(
                    &pieces,
                    eps.as_deref(),
                    &lengths,
                    &am,
                    p,
                    &g0,
                    breaks.clone(),
                    tau,
                )
            });
            if found.is_some() {
                out.proved = found;
                return out;
            }
        }
        eta *= 2.0;
    }
    out
}

/// `[I 0] Φ Q` in floating point (a proposal): `A_ab = Φ_ab − Φ_a,n−1`, as
/// [`crate::rigor::transition::on_disagreement`] does for enclosures.
fn on_disagreement_f64(phi: &DMatrix<f64>) -> DMatrix<f64> {
    let n = phi.nrows();
    DMatrix::from_fn(n - 1, n - 1, |a, b| phi[(a, b)] - phi[(a, n - 1)])
}

/// Log-contraction of each segment along the dominant direction (power iteration in the
/// Euclidean norm of `δ`, `‖δ‖² = zᵀG₀z`), recorded in the period after `warmup` periods, with
/// the direction (`‖v‖_{G₀} = 1`) at the start of each segment.
#[allow(clippy::type_complexity)]
fn local_growth(
    zf: &[DMatrix<f64>],
    g0: &DMatrix<f64>,
    warmup: usize,
) -> Option<(Vec<f64>, Vec<DMatrix<f64>>)> {
    let n1 = g0.nrows();
    // A generic start (no special relation to the graph).
    let mut v = DMatrix::from_fn(n1, 1, |a, _| {
        ((a as f64 + 1.0) * 0.754_877_666).fract() - 0.4
    });
    let norm = |v: &DMatrix<f64>| (v.transpose() * g0 * v)[(0, 0)].sqrt();
    let s = norm(&v);
    v /= s;
    let mut growth = vec![0.0; zf.len()];
    let mut directions = Vec::with_capacity(zf.len());
    for p in 0..=warmup {
        for (i, a) in zf.iter().enumerate() {
            if p == warmup {
                directions.push(v.clone());
            }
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
    Some((growth, directions))
}

/// The right-hand sides `Q_1, …, Q_N` of the periodic Stein chain
/// `P_{j−1} = B_jᵀ P_j B_j + Q_j`.
///
/// The dominant direction, which the scaled pieces `B_j` hardly contract (by `e^{−ηL}` over a
/// whole period), collects `Q_j` from every link of every earlier period: with every
/// `Q_j = G₀` (`γ = 0`) its weight in the metrics is about `N/(2ηL)` while a direction the
/// dynamics crush within a piece keeps about 1, and the sandwich ratios `c₂,ⱼ/c₁,ⱼ` (hence the
/// constant) grow with the number of pieces and with `1/η`. With `γ > 0` the link at break
/// `j−1` weighs the dominant direction `v` there (`directions[j−1]`, `‖v‖_{G₀} = 1`) by only
/// `ε`: `Q_j = G₀ − (1 − ε) G₀vvᵀG₀` (positive definite for `ε > 0`), with
/// `ε = γ(1 − e^{−2ηL})/N`, so that the accumulated weight is about `γ`.
fn link_weights(
    directions: &[DMatrix<f64>],
    g0: &DMatrix<f64>,
    gamma: f64,
    eta_l: f64,
) -> Vec<DMatrix<f64>> {
    let n = directions.len();
    let eps = (gamma * (-(-2.0 * eta_l).exp_m1()) / n as f64).min(1.0);
    directions
        .iter()
        .map(|v| {
            let gv = g0 * v;
            let vgv = (v.transpose() * &gv)[(0, 0)];
            if !(gamma > 0.0 && eps > 0.0 && vgv > 0.0 && vgv.is_finite()) {
                return g0.clone();
            }
            symmetric(&(g0 - &gv * gv.transpose() * ((1.0 - eps) / vgv)))
        })
        .collect()
}

/// Breaks where the accumulated contraction reaches `e^{−θ}` or the piece has lasted
/// `max_duration`; a last piece contracting by less than `e^{−θ/2}` is merged into the one
/// before when the merged piece still lasts at most `max_duration`.
fn choose_breaks(growth: &[f64], durations: &[f64], theta: f64, max_duration: f64) -> Vec<usize> {
    let s = growth.len();
    let mut breaks = vec![0];
    let (mut acc, mut dur, mut prev_dur) = (0.0, 0.0, 0.0);
    for (i, (g, h)) in growth.iter().zip(durations).enumerate() {
        acc -= g;
        dur += h;
        if (acc >= theta || dur >= max_duration) && i + 1 < s {
            breaks.push(i + 1);
            (acc, prev_dur, dur) = (0.0, dur, 0.0);
        }
    }
    if breaks.len() > 1 && acc < theta / 2.0 && prev_dur + dur <= max_duration {
        breaks.pop();
    }
    breaks.push(s);
    breaks
}

/// `∏_j A_j e^{−log_mu_j} / e^{acc}` with scalar renormalisation, and `acc`.
fn scaled_monodromy(am: &[DMatrix<f64>], log_mu: &[f64]) -> Option<(DMatrix<f64>, f64)> {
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
    Some((c, acc))
}

/// The dominant direction `v_j` (`‖v_j‖_{G₀} = 1`) at every break `j = 0 … N−1`: `v_0` the
/// eigenvector of the monodromy for its largest eigenvalue (repeated squaring of the scaled
/// product), `v_j ∝ A_j v_{j−1}`. `None` unless that eigenvalue is real and separated (the
/// squares become rank one and `v_0` is an eigenvector to 10⁻⁹).
fn dominant_directions(
    am: &[DMatrix<f64>],
    log_mu: &[f64],
    g0: &DMatrix<f64>,
) -> Option<Vec<DMatrix<f64>>> {
    let (m, _) = scaled_monodromy(am, log_mu)?;
    let mut s = m.clone();
    for _ in 0..64 {
        s = &s * &s;
        let a = s.amax();
        if !(a > 0.0 && a.is_finite()) {
            return None;
        }
        s /= a;
    }
    let norm = |v: &DMatrix<f64>| (v.transpose() * g0 * v)[(0, 0)].sqrt();
    let col = (0..s.ncols()).max_by(|&a, &b| s.column(a).norm().total_cmp(&s.column(b).norm()))?;
    let mut v = s.columns(col, 1).into_owned();
    let nv = norm(&v);
    if !(nv > 0.0 && nv.is_finite()) {
        return None;
    }
    v /= nv;
    let mv = &m * &v;
    let lambda = (v.transpose() * g0 * &mv)[(0, 0)];
    if !(lambda > 0.0) || norm(&(&mv - &v * lambda)) > 1e-9 * norm(&mv) {
        return None;
    }
    let mut out = Vec::with_capacity(am.len());
    out.push(v.clone());
    for a in &am[..am.len() - 1] {
        v = a * v;
        let nv = norm(&v);
        if !(nv > 0.0 && nv.is_finite()) {
            return None;
        }
        v /= nv;
        out.push(v.clone());
    }
    Some(out)
}

/// `ln ρ(∏_j A_j e^{−log_mu_j})`, the product formed with scalar renormalisation.
fn log_spectral_radius(am: &[DMatrix<f64>], log_mu: &[f64]) -> Option<f64> {
    let (c, acc) = scaled_monodromy(am, log_mu)?;
    let sigma = super::float::spectral_radius(&c)?;
    (sigma > 0.0 && sigma.is_finite()).then(|| sigma.ln() + acc)
}

/// The periodic Stein chain `P_{j−1} = B_jᵀ P_j B_j + Q_j` (`B_j = A_j e^{−log_rho_j}`,
/// `P_N = P_0`, `Q_j = q[j−1]`), returned as `P_0, …, P_{N−1}` (floats, symmetrised).
fn periodic_stein(
    am: &[DMatrix<f64>],
    log_rho: &[f64],
    q: &[DMatrix<f64>],
) -> Option<Vec<DMatrix<f64>>> {
    let n = am.len();
    let b: Vec<DMatrix<f64>> = am
        .iter()
        .zip(log_rho)
        .map(|(a, r)| a * (-r).exp())
        .collect();
    // P_0 = Q̂ + M̃ᵀ P_0 M̃ with Q̂ = Σ_j Ψ_{j−1}ᵀ Q_j Ψ_{j−1}, Ψ_j = B_j ⋯ B_1, M̃ = Ψ_N.
    let n1 = q.first()?.nrows();
    let mut psi = DMatrix::<f64>::identity(n1, n1);
    let mut qhat = DMatrix::<f64>::zeros(n1, n1);
    for (bj, qj) in b.iter().zip(q) {
        qhat += psi.transpose() * qj * &psi;
        psi = bj * psi;
    }
    let p0 = stein(&psi, &qhat)?;
    let mut p = vec![p0.clone(); n];
    // Backwards: P_{j−1} = B_jᵀ P_j B_j + Q_j for j = N … 2 (P_N = P_0).
    let mut next = p0;
    for j in (2..=n).rev() {
        let bj = &b[j - 1];
        let prev = symmetric(&(bj.transpose() * &next * bj + &q[j - 1]));
        p[j - 1] = prev.clone();
        next = prev;
    }
    p.iter()
        .all(|m| m.iter().all(|x| x.is_finite()))
        .then_some(p)
}

/// Tight `ρ_j`, `c₁,ⱼ`, `c₂,ⱼ` for the metrics `p`, proved; the witness and its proved
/// enclosures.
#[allow(clippy::too_many_arguments)]
fn prove_witness(
    pieces: &[IMatrix],
    eps: Option<&[f64]>,
    lengths: &[Interval],
    am: &[DMatrix<f64>],
    p: Vec<DMatrix<f64>>,
    g0: &DMatrix<f64>,
    breaks: Vec<usize>,
    tau: Interval,
) -> Option<(ChainWitness, Interval, Interval)> {
    let n = am.len();
    // Joint scaling (the chain inequalities are homogeneous in the P_j): c₁,₀ ≈ 1.
    let e0 = generalized_eigs(&p[0], g0)?;
    let lo = e0[0];
    if !(lo > 0.0) {
        return None;
    }
    let p: Vec<DMatrix<f64>> = p.iter().map(|m| symmetric(&(m / lo))).collect();
    let pi: Vec<IMatrix> = p.iter().map(IMatrix::from_f64).collect();
    // c₁,ⱼ, c₂,ⱼ: the extreme generalised eigenvalues of (P_j, G₀), widened until proved.
    let g0i = IMatrix::from_f64(g0);
    let mut c1 = Vec::with_capacity(n);
    let mut c2 = Vec::with_capacity(n);
    for (pj, pij) in p.iter().zip(&pi) {
        let e = generalized_eigs(pj, g0)?;
        let (lo, hi) = (e[0], e[e.len() - 1]);
        if !(lo > 0.0) {
            return None;
        }
        let mut f = 1e-9;
        loop {
            let (a, b) = (lo * (1.0 - f), hi * (1.0 + f));
            if prove_sandwich(pij, &g0i, a, b) {
                c1.push(a);
                c2.push(b);
                break;
            }
            f *= 8.0;
            if f > 0.1 {
                return None;
            }
        }
    }
    let mut rhos = Vec::with_capacity(n);
    for j in 1..=n {
        let (prev, next) = (&p[j - 1], &p[j % n]);
        let a = &am[j - 1];
        let e = generalized_eigs(&(a.transpose() * next * a), prev)?;
        let est = e[e.len() - 1].max(0.0).sqrt();
        if !(est > 0.0) {
            return None;
        }
        // AᵀP_jA enclosed once for every ρ tried.
        let c = Congruence::new(&pieces[j - 1], &pi[j % n]);
        let q = &pi[j - 1];
        let rho = match eps {
            None => prove_factor(
                est,
                |rho| c.prove_below_fast(q, rho),
                |rho| c.prove_below(q, rho).is_ok(),
            )?,
            Some(eps) => {
                // A band: ρ_j = ρ_c + √(c₂,ⱼ/c₁,ⱼ₋₁)·ε_j (rigor::chain::prove_chain_centred).
                let (a1, a2) = (c1[j - 1], c2[j % n]);
                let est = est + (a2 / a1).sqrt() * eps[j - 1];
                let centred = |rho| centred_rho(rho, eps[j - 1], a1, a2);
                prove_factor(
                    est,
                    |rho| centred(rho).is_some_and(|rc| c.prove_below_fast(q, rc)),
                    |rho| centred(rho).is_some_and(|rc| c.prove_below(q, rc).is_ok()),
                )?
            }
        };
        rhos.push(rho);
    }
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
    let (rate, constant) = prove_chain_centred(pieces, eps, lengths, tau, &witness).ok()?;
    Some((witness, rate, constant))
}

/// Smallest proved `est·(1 + 4^i·10⁻¹²)`, `i < 20` (a piece's factor may exceed 1), by
/// `full`; `fast` is a cheaper test that proves no more than `full` (Rump's test alone).
///
/// The rungs are tried with `fast` first, up to the first it proves (`i_f`); `full` is then
/// tried downwards from `i_f − 1` while it proves, so the answer is the smallest rung `full`
/// proves whenever provability rises with `ρ` (it does in exact arithmetic: `ρ²Q − C` grows
/// with `ρ`), and every rung returned is proved by `full` or `fast`. On tier2 the first rung
/// `full` proves was the 5th to 10th; each failed `full` costs two interval Cholesky
/// factorisations (and, once per piece, the interval products), and now about one failure
/// per piece does. When `fast` proves no rung, `full` climbs the rungs as before.
fn prove_factor(est: f64, fast: impl Fn(f64) -> bool, full: impl Fn(f64) -> bool) -> Option<f64> {
    use super::transition::{ladder_rung, LADDER_RUNGS};
    let rung = |i: i32| ladder_rung(est, i);
    let Some(top) = (0..LADDER_RUNGS).find(|&i| {
        let rho = rung(i);
        rho > 0.0 && rho.is_finite() && fast(rho)
    }) else {
        return super::transition::prove_factor_below(est, f64::INFINITY, full);
    };
    let mut best = top;
    while best > 0 && full(rung(best - 1)) {
        best -= 1;
    }
    Some(rung(best))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fast-first ladder returns the rung the plain ladder of `full` returns, for every
    /// threshold of a monotone `full` and every `fast` that proves no more than it (from the
    /// same rung, a later one, or none), and tries `full` at most once where it fails when
    /// `fast` proves a rung.
    #[test]
    fn fast_first_ladder_is_the_plain_ladder() {
        let est = 0.73;
        let rung = |i: i32| est * (1.0 + 1e-12 * 4f64.powi(i));
        for need in 0..22 {
            // `full` proves ρ from rung `need` on (none when `need` ≥ 20).
            let full = |rho: f64| need < 20 && rho >= rung(need);
            let plain = super::super::transition::prove_factor_below(est, f64::INFINITY, full);
            for lag in [0, 1, 3, 25] {
                let fast = |rho: f64| need + lag < 20 && rho >= rung(need + lag);
                let failures = std::cell::Cell::new(0);
                let counted = |rho: f64| {
                    let ok = full(rho);
                    if !ok {
                        failures.set(failures.get() + 1);
                    }
                    ok
                };
                let got = prove_factor(est, fast, counted);
                assert_eq!(
                    got.map(f64::to_bits),
                    plain.map(f64::to_bits),
                    "need {need}, lag {lag}"
                );
                if need + lag < 20 {
                    assert!(failures.get() <= 1, "need {need}, lag {lag}");
                }
            }
        }
    }
}
