//! The periodic rate as a *chain* of pieces (DESIGN §3, "the precision floor, and the way past
//! it"): a strongly contracting period cannot be proved from one enclosure of its product, so the
//! period is split into pieces of consecutive held segments, each piece's transition is
//! enclosed on its own, and the contraction is proved piece by piece in metrics that change
//! along the period.
//!
//! # The claim and its proof
//!
//! Let the period `[t_0, t_0 + τ)` hold the segments `0 … S−1` (segment `i` is `[t_i, t_{i+1})`).
//! A witness ([`ChainWitness`]) gives breaks `0 = b_0 < b_1 < … < b_N = S`, float symmetric
//! matrices `P_0, …, P_{N−1}` (put `P_N = P_0`), floats `ρ_1, …, ρ_N > 0` and `0 < c₁, c₂`.
//! Piece `j` (`1 ≤ j ≤ N`) covers the segments `[b_{j−1}, b_j)`; its transition on `1⊥` in the
//! exact basis `δ = [I; −1ᵀ] z` ([`on_disagreement`]) is `A_j`, enclosed as the interval product
//! of the held factors `exp(−k h_i L_i)` ([`expm_neg_laplacian`]). [`prove_chain`] proves, by
//! interval Cholesky, for every member of the enclosures,
//!
//! 1. `ρ_j² P_{j−1} − A_jᵀ P_j A_j ≻ 0` for `j = 1 … N` (with `P_N = P_0`), and
//! 2. `c₁ G₀ ≺ P_0 ≺ c₂ G₀`, `G₀ = I + 11ᵀ` (so `c₁ ‖δ‖² < zᵀP_0z < c₂ ‖δ‖²` for `δ ≠ 0`).
//!
//! *One period.* Let `z` be the disagreement at a grid point `g = t_0 + mτ` (`m` any integer; the
//! signals repeat, so the true piece transitions from `g` are the same `A_j`), `z_j = A_j z_{j−1}`,
//! `z_0 = z`, and `q_j = z_jᵀ P_j z_j`. Item 1 gives `q_j ≤ ρ_j² q_{j−1}` (no sign of `q_j` is
//! needed: only positive factors `ρ_j²` are multiplied), so `q_N ≤ ρ² q_0` with `ρ = ∏ ρ_j`,
//! i.e. `‖M z‖_{P_0} ≤ ρ ‖z‖_{P_0}` for the monodromy `M = A_N ⋯ A_1` (`P_N = P_0`, and
//! `P_0 ≻ 0` by item 2).
//!
//! *All times.* Require `ρ < 1` and put `r = −ln ρ / τ = −Σ ln ρ_j / τ`, `C = √(c₂/c₁) / ρ²`. Let
//! `t₀ ≤ t`. The disagreement never grows in the Euclidean norm (`d/dt ‖δ‖² = −2k δᵀLδ ≤ 0`).
//! If some grid points lie in `[t₀, t]`, let `g` be the first and `g' = g + mτ` the last; then
//! `g − t₀ < τ`, `t − g' < τ`, so `m > (t − t₀)/τ − 2`, and
//! `‖δ(t)‖ ≤ ‖δ(g')‖ ≤ c₁^{−½} ‖z(g')‖_{P_0} ≤ c₁^{−½} ρ^m ‖z(g)‖_{P_0} ≤ √(c₂/c₁) ρ^m ‖δ(g)‖
//! ≤ √(c₂/c₁) ρ^{(t−t₀)/τ − 2} ‖δ(t₀)‖ = C e^{−r(t−t₀)} ‖δ(t₀)‖`.
//! Otherwise `t − t₀ < τ`, so `C e^{−r(t−t₀)} > √(c₂/c₁)/ρ > 1` (item 2 forces `c₁ < c₂`) and
//! `‖δ(t)‖ ≤ ‖δ(t₀)‖` suffices. Hence `‖δ(t)‖ ≤ C e^{−r(t−t₀)} ‖δ(t₀)‖` for all `t₀ ≤ t`: the
//! same argument as for the single-product periodic rate ([`super::rates::contraction_rate`]),
//! with `ρ = ∏ ρ_j`.
//!
//! *Enclosures.* `r` is enclosed as `−(Σ_j ln ρ_j)/τ` with [`ln`] of each float `ρ_j` (sums of
//! logarithms keep full accuracy however small `ρ` is) and `τ` the enclosed period; `C` as
//! `√(c₂/c₁) / (∏ ρ_j)²` in interval arithmetic. A lower end of the rate enclosure and an upper
//! end of the constant enclosure are therefore valid in the statement above.
//!
//! Every step is a small, well-conditioned interval proof when the pieces contract moderately
//! and the metrics follow the dynamics; finding such witnesses is the untrusted proposer's job
//! (`crate::bounds::chain`). Here nothing is assumed about the witness: malformed witnesses
//! (wrong sizes, non-symmetric or non-finite metrics, `ρ_j ≤ 0`, breaks that do not increase
//! or do not cover the period) are refused with a reason, never a panic.

use inari::Interval;
use serde::{Deserialize, Serialize};

use crate::model::Graph;

use super::cholesky::{prove_positive_definite, PdFailure};
use super::expm::{expm_neg_laplacian, product};
use super::log::ln;
use super::matrix::IMatrix;
use super::scalar::{iv, point};
use super::transition::{euclidean_metric, laplacian, on_disagreement, prove_sandwich};
use super::window::CumulativeIntegrals;

/// The witness of a periodic chain (see the module documentation).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChainWitness {
    /// Segment indices `b_0 = 0 < b_1 < … < b_N = S` (`S` = number of held segments in the
    /// period); piece `j` covers the segments `[b_{j−1}, b_j)`.
    pub breaks: Vec<usize>,
    /// `P_0, …, P_{N−1}` ((n−1)×(n−1), symmetric, coordinates `z` of `1⊥`); `P_j` is the metric
    /// at the break `b_j`, and `P_N = P_0`.
    pub metrics: Vec<Vec<Vec<f64>>>,
    /// `ρ_1, …, ρ_N`: `A_jᵀ P_j A_j ≺ ρ_j² P_{j−1}`.
    pub rhos: Vec<f64>,
    /// `c₁ G₀ ≺ P_0`.
    pub c1: f64,
    /// `P_0 ≺ c₂ G₀`.
    pub c2: f64,
}

impl ChainWitness {
    /// Number of pieces `N` (as the breaks say).
    pub fn pieces(&self) -> usize {
        self.breaks.len().saturating_sub(1)
    }
}

/// The held factors `exp(−k h_i L_i)` of every segment of the signals, in node coordinates
/// (enclosed), `h_i = t_{i+1} − t_i` enclosed and clamped to `≥ 0`. A segment whose weights are
/// all exactly zero has `L_i = 0` and the factor `I` (exact).
///
/// `Err` when the gain enclosure is not a finite non-negative interval.
pub fn segment_factors(
    graph: &Graph,
    cum: &CumulativeIntegrals,
    gain: Interval,
) -> Result<Vec<IMatrix>, String> {
    if gain.is_empty() || !(gain.inf() >= 0.0) || !gain.sup().is_finite() {
        return Err("the gain must be a finite non-negative interval".into());
    }
    let n = graph.n();
    let segments = cum.segments();
    if cum.times.len() != segments + 1 {
        return Err("the signals need one more time than segments".into());
    }
    let mut factors = Vec::with_capacity(segments);
    for i in 0..segments {
        let w = &cum.weights[i];
        if w.len() != graph.m() {
            return Err(format!(
                "segment {i} has {} weights, the graph {} edges",
                w.len(),
                graph.m()
            ));
        }
        if w.iter().all(|x| *x == point(0.0)) {
            factors.push(IMatrix::identity(n));
            continue;
        }
        let h = cum.times[i + 1] - cum.times[i];
        if h.is_empty() || !h.sup().is_finite() {
            return Err(format!("segment {i} has no finite length"));
        }
        let h = iv(h.inf().max(0.0), h.sup().max(0.0));
        factors.push(expm_neg_laplacian(&laplacian(graph, w), gain * h));
    }
    Ok(factors)
}

/// Checks that `breaks` are `0 = b_0 < … < b_N = segments` with `N ≥ 1`.
pub fn check_breaks(breaks: &[usize], segments: usize) -> Result<(), String> {
    if breaks.len() < 2 {
        return Err("the breaks need at least two entries (0 and the number of segments)".into());
    }
    if breaks[0] != 0 {
        return Err(format!("the first break is {}, not 0", breaks[0]));
    }
    if let Some(j) = (1..breaks.len()).find(|&j| breaks[j] <= breaks[j - 1]) {
        return Err(format!(
            "the breaks do not increase at piece {j} ({} then {})",
            breaks[j - 1],
            breaks[j]
        ));
    }
    let last = breaks[breaks.len() - 1];
    if last != segments {
        return Err(format!(
            "the breaks end at segment {last}, the period has {segments} segments"
        ));
    }
    Ok(())
}

/// The transitions `A_1, …, A_N` of the pieces on `1⊥` (coordinates `z`), enclosed: the
/// interval product of the node-coordinate `factors` of each piece, then [`on_disagreement`].
/// `Err` when the breaks are malformed (see [`check_breaks`]).
pub fn piece_transitions(factors: &[IMatrix], breaks: &[usize]) -> Result<Vec<IMatrix>, String> {
    check_breaks(breaks, factors.len())?;
    Ok(breaks
        .windows(2)
        .map(|b| on_disagreement(&product(&factors[b[0]..b[1]])))
        .collect())
}

/// Proves `ρ² P_prev − Aᵀ P_next A ≻ 0` for every `A` in the enclosure `a` (interval Cholesky).
pub fn prove_link(
    a: &IMatrix,
    p_prev: &IMatrix,
    p_next: &IMatrix,
    rho: f64,
) -> Result<f64, PdFailure> {
    let m = p_prev
        .scale(point(rho).sqr())
        .sub(&a.transpose().mul(&p_next.mul(a)));
    prove_positive_definite(&m)
}

/// A float metric from the witness as a point interval matrix: `n1 × n1`, finite, exactly
/// symmetric.
fn metric(rows: &[Vec<f64>], n1: usize, j: usize) -> Result<IMatrix, String> {
    if rows.len() != n1 || rows.iter().any(|r| r.len() != n1) {
        return Err(format!("metric P_{j} must be {n1}×{n1}"));
    }
    if rows.iter().flatten().any(|x| !x.is_finite()) {
        return Err(format!("metric P_{j} has a non-finite entry"));
    }
    for a in 0..n1 {
        for b in 0..a {
            if rows[a][b] != rows[b][a] {
                return Err(format!(
                    "metric P_{j} is not symmetric (entries ({a}, {b}) and ({b}, {a}))"
                ));
            }
        }
    }
    Ok(IMatrix::from_fn(n1, n1, |a, b| point(rows[a][b])))
}

/// Re-proves a chain witness against enclosed piece transitions `pieces` and the enclosed period
/// `period`; returns the enclosures of the rate `r = −Σ ln ρ_j / τ` and of the constant
/// `C = √(c₂/c₁)/(∏ρ_j)²` (module documentation). `Err` names what is malformed or which piece
/// fails.
///
/// The caller vouches that `pieces[j−1]` encloses the true transition of piece `j` (as
/// [`piece_transitions`] of [`segment_factors`] at the witness's breaks does); the breaks
/// themselves are only used in messages here. [`verify_chain`] is the entry point from the
/// inputs; this split lets a proposer enclose the pieces once and try several witnesses.
pub fn prove_chain(
    pieces: &[IMatrix],
    period: Interval,
    w: &ChainWitness,
) -> Result<(Interval, Interval), String> {
    let n_pieces = w.pieces();
    if n_pieces == 0 {
        return Err("the breaks need at least two entries".into());
    }
    if pieces.len() != n_pieces {
        return Err(format!(
            "the witness has {n_pieces} pieces, {} piece transitions were enclosed",
            pieces.len()
        ));
    }
    if w.metrics.len() != n_pieces || w.rhos.len() != n_pieces {
        return Err(format!(
            "{n_pieces} pieces need {n_pieces} metrics and {n_pieces} ρ's, the witness has {} and {}",
            w.metrics.len(),
            w.rhos.len()
        ));
    }
    let n1 = pieces[0].rows();
    if n1 == 0 {
        return Err("a rate of consensus needs at least two agents".into());
    }
    if pieces.iter().any(|a| a.rows() != n1 || a.cols() != n1) {
        return Err("the piece transitions differ in size".into());
    }
    if let Some(j) = w.rhos.iter().position(|r| !(r.is_finite() && *r > 0.0)) {
        return Err(format!(
            "ρ_{} = {} is not a positive number",
            j + 1,
            w.rhos[j]
        ));
    }
    if !(w.c1.is_finite() && w.c1 > 0.0 && w.c2.is_finite() && w.c2 > 0.0) {
        return Err("c₁ and c₂ must be positive numbers".into());
    }
    if period.is_empty() || !(period.inf() > 0.0) || !period.sup().is_finite() {
        return Err("the period must be a finite positive interval".into());
    }
    let p = w
        .metrics
        .iter()
        .enumerate()
        .map(|(j, rows)| metric(rows, n1, j))
        .collect::<Result<Vec<_>, _>>()?;

    let g0 = euclidean_metric(n1 + 1);
    if !prove_sandwich(&p[0], &g0, w.c1, w.c2) {
        return Err("c₁G₀ ≺ P_0 ≺ c₂G₀ is not proved".into());
    }
    for j in 1..=n_pieces {
        let (b0, b1) = (w.breaks[j - 1], w.breaks[j]);
        if let Err(f) = prove_link(&pieces[j - 1], &p[j - 1], &p[j % n_pieces], w.rhos[j - 1]) {
            let why = match f {
                PdFailure::NotSymmetric => "not symmetric".to_string(),
                PdFailure::Pivot { index, enclosure } => format!(
                    "pivot {index} only in [{:e}, {:e}]",
                    enclosure.inf(),
                    enclosure.sup()
                ),
            };
            return Err(format!(
                "piece {j} (segments {b0}..{b1}): ρ_{j}²P_{} − A_{j}ᵀP_{}A_{j} is not provably \
                 positive definite ({why})",
                j - 1,
                j % n_pieces
            ));
        }
    }

    let log_rho = w.rhos.iter().fold(point(0.0), |s, &r| s + ln(point(r)));
    if !(log_rho.sup() < 0.0) {
        return Err(format!(
            "the chain does not contract over the period: Σ ln ρ_j ≤ {:e} is not proved < 0",
            log_rho.sup()
        ));
    }
    let rate = -log_rho / period;
    let rho = w.rhos.iter().fold(point(1.0), |s, &r| s * point(r));
    let constant = (point(w.c2) / point(w.c1)).sqrt() / rho.sqr();
    if constant.is_empty() || !constant.sup().is_finite() || !(rho.inf() > 0.0) {
        return Err(
            "the constant √(c₂/c₁)/(∏ρ_j)² is not representable: ∏ρ_j underflows binary64".into(),
        );
    }
    Ok((rate, constant))
}

/// Re-proves a chain witness from the inputs (module documentation): encloses the held factors
/// of the period with the gain enclosure `gain`, the piece transitions at the witness's breaks,
/// and runs [`prove_chain`]. Returns the enclosures of the rate and of the constant, or the
/// reason for refusing (naming the failing piece when a proof fails).
pub fn verify_chain(
    graph: &Graph,
    cum: &CumulativeIntegrals,
    gain: Interval,
    w: &ChainWitness,
) -> Result<(Interval, Interval), String> {
    let Some(period) = cum.period else {
        return Err("a periodic chain needs periodic signals".into());
    };
    if graph.n() < 2 {
        return Err("a rate of consensus needs at least two agents".into());
    }
    check_breaks(&w.breaks, cum.segments())?;
    if w.metrics.len() != w.pieces() || w.rhos.len() != w.pieces() {
        return Err(format!(
            "{} pieces need {} metrics and {} ρ's, the witness has {} and {}",
            w.pieces(),
            w.pieces(),
            w.pieces(),
            w.metrics.len(),
            w.rhos.len()
        ));
    }
    let factors = segment_factors(graph, cum, gain)?;
    let pieces = piece_transitions(&factors, &w.breaks)?;
    prove_chain(&pieces, period, w)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn breaks_are_checked() {
        assert!(check_breaks(&[0, 3, 5], 5).is_ok());
        assert!(check_breaks(&[0, 5], 5).is_ok());
        assert!(check_breaks(&[0], 5).is_err());
        assert!(check_breaks(&[1, 5], 5).is_err());
        assert!(check_breaks(&[0, 3, 3, 5], 5).is_err());
        assert!(check_breaks(&[0, 4], 5).is_err());
        assert!(check_breaks(&[0, 6], 5).is_err());
    }

    #[test]
    fn one_piece_chain_with_a_diagonal_map() {
        // A = ½ I on z (2 agents: n1 = 1), P_0 = G₀ = [2].
        let a = IMatrix::from_fn(1, 1, |_, _| point(0.5));
        let w = ChainWitness {
            breaks: vec![0, 1],
            metrics: vec![vec![vec![2.0]]],
            rhos: vec![0.5 * (1.0 + 1e-12)],
            c1: 1.0 - 1e-9,
            c2: 1.0 + 1e-9,
        };
        let (r, c) = prove_chain(std::slice::from_ref(&a), point(1.0), &w).unwrap();
        assert!(r.contains(-(0.5f64 * (1.0 + 1e-12)).ln()));
        assert!(c.sup() < 4.1);
        let mut low = w.clone();
        low.rhos[0] = 0.5;
        assert!(prove_chain(&[a.clone()], point(1.0), &low).is_err());
        let mut bad = w.clone();
        bad.rhos[0] = f64::NAN;
        assert!(prove_chain(&[a], point(1.0), &bad).is_err());
    }
}
