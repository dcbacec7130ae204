//! The periodic rate as a *chain* of pieces (docs/design.md, "The precision floor, and the way past
//! it"): a strongly contracting period cannot be proved from one enclosure of its product, so the
//! period is split into pieces of consecutive held segments, each piece's transition is
//! enclosed on its own, and the contraction is proved piece by piece in metrics that change
//! along the period. Every break between pieces is then a grid point of the envelope, which
//! keeps its constant close to what the dynamics force.
//!
//! # The claim and its proof
//!
//! Let the period `[t_0, t_0 + τ)` hold the segments `0 … S−1` (segment `i` is `[t_i, t_{i+1})`).
//! A witness ([`ChainWitness`]) gives breaks `0 = b_0 < b_1 < … < b_N = S`, float symmetric
//! matrices `P_0, …, P_{N−1}`, floats `ρ_1, …, ρ_N > 0` and, per metric, `0 < c₁,ⱼ, c₂,ⱼ`.
//! Piece `j` (`1 ≤ j ≤ N`) covers the segments `[b_{j−1}, b_j)`, lasts `ℓ_j = t_{b_j} − t_{b_{j−1}}`,
//! and its transition on `1⊥` in the exact basis `δ = [I; −1ᵀ] z` ([`on_disagreement`]) is `A_j`,
//! enclosed as the product of the held factors `exp(−k h_i L_i)` ([`held_factor`],
//! [`product_doubly_stochastic`]). [`prove_chain`] proves, by interval Cholesky, for every member of
//! the enclosures,
//!
//! 1. `ρ_j² P_{j−1} − A_jᵀ P_j A_j ≻ 0` for `j = 1 … N` (with `P_N = P_0`), and
//! 2. `c₁,ⱼ G₀ ≺ P_j ≺ c₂,ⱼ G₀` for `j = 0 … N−1`, `G₀ = I + 11ᵀ` (so
//!    `c₁,ⱼ ‖δ‖² < zᵀP_jz < c₂,ⱼ ‖δ‖²` for `δ ≠ 0`).
//!
//! *Periodic indexing.* The signals repeat, so extend everything to all integers: break `j ∈ ℤ`
//! sits at `T_j = t_{b_{j mod N}} + ⌊j/N⌋τ` with metric `P_j = P_{j mod N}` and constants
//! `c_{·,j} = c_{·,j mod N}`; piece `j ∈ ℤ` is `[T_{j−1}, T_j)`, with length `ℓ_j`, factor `ρ_j`
//! and transition `A_j` of piece `((j−1) mod N) + 1`.
//!
//! *From break to break.* For breaks `a ≤ b` let `z_j` be the disagreement at `T_j` and
//! `q_j = z_jᵀ P_j z_j`. Item 1 gives `q_j ≤ ρ_j² q_{j−1}` (no sign of `q_j` is needed: only
//! positive factors `ρ_j²` are multiplied), so `q_b ≤ (∏_{a<j≤b} ρ_j)² q_a`, and item 2 at both
//! ends gives
//!
//! `(E)  ‖δ(T_b)‖ ≤ √(c₂,ₐ/c₁,_b) · ∏_{a<j≤b} ρ_j · ‖δ(T_a)‖.`
//!
//! *The rate.* Require `ρ = ∏_{j=1}^{N} ρ_j < 1` and put `r = −ln ρ / τ = −Σ ln ρ_j / τ > 0`.
//!
//! *The constant.* For breaks `a ≤ b` put
//!
//! `K(a, b) = ½ ln(c₂,ₐ/c₁,_b) + Σ_{a<j≤b} (ln ρ_j + r ℓ_j) + r (ℓ_a + ℓ_{b+1})`.
//!
//! `K(a + N, b + N) = K(a, b)` (periodicity), and `K(a, b + N) = K(a, b)`: the extra pieces are
//! one whole period, `Σ (ln ρ_j + r ℓ_j) = ln ρ + r τ = 0` over it by the definition of `r`.
//! So `K` takes only the finitely many values `K(a, b)`, `0 ≤ a < N`, `a ≤ b < a + N`. Let
//! `K*` be the largest of them and of `r · max_j ℓ_j`, and `C = e^{K*}`.
//!
//! *The envelope.* `‖δ(t)‖ ≤ C e^{−r(t−t₀)} ‖δ(t₀)‖` for all real `t₀ ≤ t`. The disagreement
//! never grows in the Euclidean norm (`d/dt ‖δ‖² = −2k δᵀLδ ≤ 0`). If some break lies in
//! `[t₀, t]`, let `T_a` be the first and `T_b` the last (`a ≤ b`). Then `T_{a−1} < t₀ ≤ T_a`
//! and `T_b ≤ t < T_{b+1}`, so `t − t₀ < ℓ_a + (T_b − T_a) + ℓ_{b+1}` with
//! `T_b − T_a = Σ_{a<j≤b} ℓ_j`, and by (E), waiting before `T_a` and after `T_b`,
//! `‖δ(t)‖ ≤ ‖δ(T_b)‖ ≤ √(c₂,ₐ/c₁,_b) ∏_{a<j≤b} ρ_j ‖δ(T_a)‖
//! = e^{K(a,b) − r(ℓ_a + T_b − T_a + ℓ_{b+1})} ‖δ(T_a)‖ ≤ C e^{−r(t−t₀)} ‖δ(t₀)‖`.
//! Otherwise `t₀` and `t` lie in one piece `j`, `t − t₀ < ℓ_j`, and
//! `‖δ(t)‖ ≤ ‖δ(t₀)‖ ≤ e^{r ℓ_j} e^{−r(t−t₀)} ‖δ(t₀)‖ ≤ C e^{−r(t−t₀)} ‖δ(t₀)‖` (this case is
//! already covered by `K(j, j)`, as `c₂,ⱼ > c₁,ⱼ`). A claimed rate below `r` with a claimed
//! constant above `C` is then true as well.
//!
//! With one break per period (`N = 1`) this is the classical grid argument,
//! `C = √(c₂/c₁)/ρ²`. With many breaks `C` is set by the worst stretch of the period: the
//! terms `ln ρ_j + r ℓ_j` add up how far the chain's contraction falls behind the average
//! rate between two breaks (e.g. while the network is silent), and `ℓ_a`, `ℓ_{b+1}` are the
//! waits, at most one piece each.
//!
//! *Enclosures.* `r` is enclosed as `−(Σ_j ln ρ_j)/τ` with [`ln`] of each float `ρ_j` (sums of
//! logarithms keep full accuracy however small `ρ` is) and `τ` the enclosed period. Each
//! `K(a, b)` is an interval sum (for each `a` the sums over `b` are accumulated once, `O(N²)`
//! in all) of [`ln`] of the float `c`'s, the `ln ρ_j`, the enclosure of `r` and the enclosed
//! lengths `ℓ_j` (differences of the enclosed sample times); their maximum lies in
//! `[max inf, max sup]`, and `C` is enclosed by the scaled Taylor series with tail bound and
//! squaring of [`expm_enclosure`] on that 1×1 interval (`exp` is increasing). A lower end of
//! the rate enclosure and an upper end of the constant enclosure are therefore valid in the
//! statement above.
//!
//! Every step is a small, well-conditioned interval proof when the pieces contract moderately
//! and the metrics follow the dynamics; finding such witnesses is the untrusted proposer's job
//! (`crate::bounds::chain`). Here nothing is assumed about the witness: malformed witnesses
//! (wrong sizes, non-symmetric or non-finite metrics, `ρ_j ≤ 0`, `c`'s that are not positive,
//! breaks that do not increase or do not cover the period) are refused with a reason, never a
//! panic.

use inari::Interval;

use crate::certificate::format::ChainWitness;
use crate::model::Graph;

use super::band::{centred_product, centred_rho, has_band, segment_held_factors};
use super::cholesky::PdFailure;
use rayon::prelude::*;

use super::expm::{expm_enclosure, held_factor, product_doubly_stochastic};
use super::log::ln;
use super::matrix::IMatrix;
use super::mr::NonNegMr;
use super::scalar::{iv, point};
use super::transition::{
    euclidean_metric, laplacian, on_disagreement, prove_sandwich, Congruence, HeldFactors,
};
use super::window::CumulativeIntegrals;

/// The held factors `exp(−k h_i L_i)` of every segment of the signals, in node coordinates
/// (enclosed, [`held_factor`]; computed in parallel and collected in order), `h_i = t_{i+1} − t_i` enclosed and clamped to `≥ 0`. A segment whose weights are
/// all exactly zero has `L_i = 0` and the factor `I` (exact).
///
/// `Err` when the gain enclosure is not a finite non-negative interval.
pub fn segment_factors(
    graph: &Graph,
    cum: &CumulativeIntegrals,
    gain: Interval,
) -> Result<Vec<NonNegMr>, String> {
    segment_part_factors(graph, cum, gain, 1)
}

/// [`segment_factors`] for one of `parts` equal parts of each segment: `exp(−k (h_i/parts) L_i)`
/// (`h_i/parts` enclosed; for `parts = 1` the division is exact and the factors are
/// [`segment_factors`]'s). `Err` also for `parts = 0`.
pub fn segment_part_factors(
    graph: &Graph,
    cum: &CumulativeIntegrals,
    gain: Interval,
    parts: usize,
) -> Result<Vec<NonNegMr>, String> {
    if parts == 0 {
        return Err("a segment has at least one part".into());
    }
    if gain.is_empty() || !(gain.inf() >= 0.0) || !gain.sup().is_finite() {
        return Err("the gain must be a finite non-negative interval".into());
    }
    let n = graph.n();
    let segments = cum.segments();
    if cum.times.len() != segments + 1 {
        return Err("the signals need one more time than segments".into());
    }
    // The checks in order, then the factors in parallel (collected in order).
    let mut jobs = Vec::with_capacity(segments);
    for i in 0..segments {
        let w = cum.weights.row(i);
        if w.len() != graph.m() {
            return Err(format!(
                "segment {i} has {} weights, the graph {} edges",
                w.len(),
                graph.m()
            ));
        }
        if w.iter().all(|x| *x == point(0.0)) {
            jobs.push(None);
            continue;
        }
        let h = cum.times[i + 1] - cum.times[i];
        if h.is_empty() || !h.sup().is_finite() {
            return Err(format!("segment {i} has no finite length"));
        }
        let h = iv(h.inf().max(0.0), h.sup().max(0.0));
        jobs.push(Some(gain * (h / point(parts as f64))));
    }
    Ok(jobs
        .par_iter()
        .enumerate()
        .map(|(i, job)| match job {
            None => NonNegMr::identity(n),
            Some(t) => held_factor(&laplacian(graph, &cum.weights.row(i)), *t),
        })
        .collect())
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
/// product ([`product_doubly_stochastic`]) of the node-coordinate `factors` of each piece
/// (pieces in parallel, collected in order), then [`on_disagreement`].
/// `Err` when the breaks are malformed (see [`check_breaks`]).
pub fn piece_transitions(factors: &[NonNegMr], breaks: &[usize]) -> Result<Vec<IMatrix>, String> {
    check_breaks(breaks, factors.len())?;
    let n = factors.first().map_or(0, |f| f.rows());
    Ok(breaks
        .par_windows(2)
        .map(|b| on_disagreement(&product_doubly_stochastic(n, &factors[b[0]..b[1]])))
        .collect())
}

/// Proves `ρ² P_prev − Aᵀ P_next A ≻ 0` for every `A` in the enclosure `a`
/// ([`Congruence::prove_below`]).
pub fn prove_link(
    a: &IMatrix,
    p_prev: &IMatrix,
    p_next: &IMatrix,
    rho: f64,
) -> Result<f64, PdFailure> {
    Congruence::new(a, p_next).prove_below(p_prev, rho)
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

/// The lengths `ℓ_1, …, ℓ_N` of the pieces, enclosed: `t_{b_j} − t_{b_{j−1}}` from the enclosed
/// sample times, clamped to `≥ 0` (the times increase). `Err` when the breaks are malformed
/// (see [`check_breaks`]) or a length is not finite.
pub fn piece_lengths(cum: &CumulativeIntegrals, breaks: &[usize]) -> Result<Vec<Interval>, String> {
    if cum.times.len() != cum.segments() + 1 {
        return Err("the signals need one more time than segments".into());
    }
    check_breaks(breaks, cum.segments())?;
    breaks
        .windows(2)
        .enumerate()
        .map(|(j, b)| {
            let l = cum.times[b[1]] - cum.times[b[0]];
            if l.is_empty() || !l.sup().is_finite() {
                return Err(format!("piece {} has no finite length", j + 1));
            }
            Ok(iv(l.inf().max(0.0), l.sup().max(0.0)))
        })
        .collect()
}

/// Why an interval Cholesky failed, for messages.
fn pd_reason(f: PdFailure) -> String {
    match f {
        PdFailure::NotSymmetric => "not symmetric".to_string(),
        PdFailure::Pivot { index, enclosure } => format!(
            "pivot {index} only in [{:e}, {:e}]",
            enclosure.inf(),
            enclosure.sup()
        ),
    }
}

/// `e^x` for every `x ∈ x` (enclosed): [`expm_enclosure`] of the 1×1 matrix `[x]`.
fn exp_enclosure(x: Interval) -> Interval {
    expm_enclosure(&IMatrix::from_fn(1, 1, |_, _| x))[(0, 0)]
}

/// The enclosure of `K* = max(max_{0≤a<N, a≤b<a+N} K(a, b), r·max_j ℓ_j)` (module
/// documentation) from the enclosures of `ln ρ_j`, `ℓ_j` (`j = 1 … N`, 0-based here), `r`, and
/// `ln c₁,ⱼ`, `ln c₂,ⱼ` (`j = 0 … N−1`). The maximum of values lying in the intervals `k_i`
/// lies in `[max_i inf k_i, max_i sup k_i]`.
fn log_constant(
    log_rho: &[Interval],
    lengths: &[Interval],
    rate: Interval,
    log_c1: &[Interval],
    log_c2: &[Interval],
) -> Interval {
    let n = log_rho.len();
    // e_j = ln ρ_j + r ℓ_j: the lag of piece j behind the average rate.
    let lag: Vec<Interval> = log_rho
        .iter()
        .zip(lengths)
        .map(|(&lr, &l)| lr + rate * l)
        .collect();
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    let mut take = |k: Interval| {
        lo = lo.max(k.inf());
        hi = hi.max(k.sup());
    };
    for &l in lengths {
        take(rate * l);
    }
    let half = point(0.5);
    for a in 0..n {
        // ℓ_a: the piece ending at break a (piece N for a = 0).
        let wait_before = lengths[(a + n - 1) % n];
        let mut acc = point(0.0);
        for m in 0..n {
            let b = a + m;
            if m > 0 {
                // piece b (1-based) is entry (b − 1) mod N.
                acc += lag[(b - 1) % n];
            }
            // ℓ_{b+1}: the piece starting at break b, entry b mod N.
            let wait_after = lengths[b % n];
            take(half * (log_c2[a] - log_c1[b % n]) + acc + rate * (wait_before + wait_after));
        }
    }
    if lo.is_nan() || hi.is_nan() || lo > hi {
        return Interval::ENTIRE;
    }
    Interval::try_from((lo, hi)).unwrap_or(Interval::ENTIRE)
}

/// Re-proves a chain witness against enclosed piece transitions `pieces`, enclosed piece lengths
/// `lengths` and the enclosed period `period`; returns the enclosures of the rate
/// `r = −Σ ln ρ_j / τ` and of the constant `C = e^{K*}` (module documentation). `Err` names what
/// is malformed or which proof fails.
///
/// The caller vouches that `pieces[j−1]` encloses the true transition of piece `j` and
/// `lengths[j−1]` its true length (as [`piece_transitions`] of [`segment_factors`] and
/// [`piece_lengths`] at the witness's breaks do), and that the lengths add up to the period; the
/// breaks themselves are only used in messages here. [`verify_chain`] is the entry point from
/// the inputs; this split lets a proposer enclose the pieces once and try several witnesses.
pub fn prove_chain(
    pieces: &[IMatrix],
    lengths: &[Interval],
    period: Interval,
    w: &ChainWitness,
) -> Result<(Interval, Interval), String> {
    prove_chain_centred(pieces, None, lengths, period, w)
}

/// [`prove_chain`] for a band in centred form ([`super::band`]): `pieces[j−1]` encloses the
/// transition of piece `j` for the band's *centre* signal and `eps[j−1]` bounds, in the
/// Euclidean norm of `1⊥`, how far any signal of the band moves it. Item 1 is then proved on
/// the centre with the factor `ρ_c,j ≤ ρ_j − √(c₂,ⱼ/c₁,ⱼ₋₁)·ε_j` (rounded down): for every `z`,
/// `‖A_j(w)z‖_{P_j} ≤ ‖A_j(c)z‖_{P_j} + √c₂,ⱼ ε_j ‖z‖_{G₀} < (ρ_c,j + √(c₂,ⱼ/c₁,ⱼ₋₁) ε_j)
/// ‖z‖_{P_{j−1}}`, using the sandwiches of item 2 (proved first). With `eps = None` this is
/// [`prove_chain`].
pub fn prove_chain_centred(
    pieces: &[IMatrix],
    eps: Option<&[f64]>,
    lengths: &[Interval],
    period: Interval,
    w: &ChainWitness,
) -> Result<(Interval, Interval), String> {
    let n_pieces = w.pieces();
    if eps.is_some_and(|e| e.len() != n_pieces) {
        return Err(format!(
            "the witness has {n_pieces} pieces, {} perturbation bounds were computed",
            eps.map_or(0, |e| e.len())
        ));
    }
    if n_pieces == 0 {
        return Err("the breaks need at least two entries".into());
    }
    if pieces.len() != n_pieces || lengths.len() != n_pieces {
        return Err(format!(
            "the witness has {n_pieces} pieces, {} piece transitions and {} lengths were enclosed",
            pieces.len(),
            lengths.len()
        ));
    }
    if w.metrics.len() != n_pieces
        || w.rhos.len() != n_pieces
        || w.c1.len() != n_pieces
        || w.c2.len() != n_pieces
    {
        return Err(format!(
            "{n_pieces} pieces need {n_pieces} metrics, ρ's, c₁'s and c₂'s, the witness has {}, \
             {}, {} and {}",
            w.metrics.len(),
            w.rhos.len(),
            w.c1.len(),
            w.c2.len()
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
    let positive = |c: &[f64]| c.iter().position(|x| !(x.is_finite() && *x > 0.0));
    if let Some(j) = positive(&w.c1).or(positive(&w.c2)) {
        return Err(format!(
            "c₁,{j} = {} and c₂,{j} = {} must be positive numbers",
            w.c1[j], w.c2[j]
        ));
    }
    if period.is_empty() || !(period.inf() > 0.0) || !period.sup().is_finite() {
        return Err("the period must be a finite positive interval".into());
    }
    if let Some(j) = lengths
        .iter()
        .position(|l| l.is_empty() || !(l.inf() >= 0.0) || !l.sup().is_finite())
    {
        return Err(format!("piece {} has no finite non-negative length", j + 1));
    }
    let p = w
        .metrics
        .iter()
        .enumerate()
        .map(|(j, rows)| metric(rows, n1, j))
        .collect::<Result<Vec<_>, _>>()?;

    let g0 = euclidean_metric(n1 + 1);
    for (j, pj) in p.iter().enumerate() {
        if !prove_sandwich(pj, &g0, w.c1[j], w.c2[j]) {
            return Err(format!(
                "c₁G₀ ≺ P_{j} ≺ c₂G₀ is not proved with c₁,{j} = {:e}, c₂,{j} = {:e}",
                w.c1[j], w.c2[j]
            ));
        }
    }
    for j in 1..=n_pieces {
        let (b0, b1) = (w.breaks[j - 1], w.breaks[j]);
        let rho = match eps {
            None => w.rhos[j - 1],
            Some(e) => {
                match centred_rho(w.rhos[j - 1], e[j - 1], w.c1[j - 1], w.c2[j % n_pieces]) {
                    Some(rc) => rc,
                    None => {
                        return Err(format!(
                            "piece {j} (segments {b0}..{b1}): ρ_{j} = {:e} does not exceed the \
                         band's perturbation √(c₂,{}/c₁,{})·ε = {:e}",
                            w.rhos[j - 1],
                            j % n_pieces,
                            j - 1,
                            (w.c2[j % n_pieces] / w.c1[j - 1]).sqrt() * e[j - 1]
                        ))
                    }
                }
            }
        };
        if let Err(f) = prove_link(&pieces[j - 1], &p[j - 1], &p[j % n_pieces], rho) {
            return Err(format!(
                "piece {j} (segments {b0}..{b1}): ρ_{j}²P_{} − A_{j}ᵀP_{}A_{j} is not provably \
                 positive definite ({})",
                j - 1,
                j % n_pieces,
                pd_reason(f)
            ));
        }
    }

    let log_rhos: Vec<Interval> = w.rhos.iter().map(|&r| ln(point(r))).collect();
    let log_rho = log_rhos.iter().fold(point(0.0), |s, &l| s + l);
    if !(log_rho.sup() < 0.0) {
        return Err(format!(
            "the chain does not contract over the period: Σ ln ρ_j ≤ {:e} is not proved < 0",
            log_rho.sup()
        ));
    }
    let rate = -log_rho / period;
    let log_c1: Vec<Interval> = w.c1.iter().map(|&c| ln(point(c))).collect();
    let log_c2: Vec<Interval> = w.c2.iter().map(|&c| ln(point(c))).collect();
    let log_c = log_constant(&log_rhos, lengths, rate, &log_c1, &log_c2);
    let constant = if log_c.sup().is_finite() {
        exp_enclosure(log_c)
    } else {
        Interval::ENTIRE
    };
    if constant.is_empty() || !constant.sup().is_finite() {
        return Err(format!(
            "the constant e^K* is not representable in binary64 (K* ≤ {:e})",
            log_c.sup()
        ));
    }
    Ok((rate, constant))
}

/// Re-proves a chain witness from the inputs (module documentation): encloses the held factors
/// of the period with the gain enclosure `gain`, the piece transitions and lengths at the
/// witness's breaks, and runs [`prove_chain`]. Returns the enclosures of the rate and of the
/// constant, or the reason for refusing (naming the failing piece or metric when a proof fails).
pub fn verify_chain(
    graph: &Graph,
    cum: &CumulativeIntegrals,
    gain: Interval,
    w: &ChainWitness,
) -> Result<(Interval, Interval), String> {
    verify_chain_with(graph, cum, gain, w, &HeldFactors::none())
}

/// [`verify_chain`] with the held factors taken from `cache` when it holds them (they are the
/// factors [`segment_factors`] computes for the same `cum` and `gain`: the caller built
/// `cache` from those).
pub fn verify_chain_with(
    graph: &Graph,
    cum: &CumulativeIntegrals,
    gain: Interval,
    w: &ChainWitness,
    cache: &HeldFactors,
) -> Result<(Interval, Interval), String> {
    let Some(period) = cum.period else {
        return Err("a periodic chain needs periodic signals".into());
    };
    if graph.n() < 2 {
        return Err("a rate of consensus needs at least two agents".into());
    }
    check_breaks(&w.breaks, cum.segments())?;
    let n = w.pieces();
    if w.metrics.len() != n || w.rhos.len() != n || w.c1.len() != n || w.c2.len() != n {
        return Err(format!(
            "{n} pieces need {n} metrics, ρ's, c₁'s and c₂'s, the witness has {}, {}, {} and {}",
            w.metrics.len(),
            w.rhos.len(),
            w.c1.len(),
            w.c2.len()
        ));
    }
    let lengths = piece_lengths(cum, &w.breaks)?;
    let computed;
    let factors = match cache.get().filter(|f| f.len() == cum.segments()) {
        Some(f) => f,
        None => {
            computed = segment_factors(graph, cum, gain)?;
            &computed[..]
        }
    };
    let pieces = piece_transitions(factors, &w.breaks)?;
    let entrywise = prove_chain(&pieces, &lengths, period, w);
    if entrywise.is_ok() || !has_band(cum) {
        return entrywise;
    }
    // A band: the centred form of every piece (rigor::band).
    let (pieces, eps) = centred_pieces(graph, cum, gain, &w.breaks)?;
    prove_chain_centred(&pieces, Some(&eps), &lengths, period, w).map_err(|e| {
        format!(
            "{} (entrywise enclosures: {})",
            e,
            entrywise.err().unwrap_or_default()
        )
    })
}

/// The centred forms ([`super::band::centred_product`]) of the pieces at `breaks`: the centre
/// signal's piece transitions on `1⊥` (coordinates `z`, enclosed) and their perturbation bounds
/// `ε_j`.
pub fn centred_pieces(
    graph: &Graph,
    cum: &CumulativeIntegrals,
    gain: Interval,
    breaks: &[usize],
) -> Result<(Vec<IMatrix>, Vec<f64>), String> {
    check_breaks(breaks, cum.segments())?;
    let factors =
        segment_held_factors(cum, gain).ok_or("the gain and the segment lengths must be finite")?;
    Ok(breaks
        .windows(2)
        .map(|b| {
            let ct = centred_product(graph, &factors[b[0]..b[1]]);
            (on_disagreement(&ct.centre), ct.eps)
        })
        .unzip())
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
            c1: vec![1.0 - 1e-9],
            c2: vec![1.0 + 1e-9],
        };
        let len = [point(1.0)];
        let (r, c) = prove_chain(std::slice::from_ref(&a), &len, point(1.0), &w).unwrap();
        assert!(r.contains(-(0.5f64 * (1.0 + 1e-12)).ln()));
        // One break per period: C = √(c₂/c₁)/ρ² ≈ 4.
        assert!(c.sup() < 4.1 && c.inf() > 3.9, "{c:?}");
        let mut low = w.clone();
        low.rhos[0] = 0.5;
        assert!(prove_chain(&[a.clone()], &len, point(1.0), &low).is_err());
        let mut bad = w.clone();
        bad.rhos[0] = f64::NAN;
        assert!(prove_chain(&[a.clone()], &len, point(1.0), &bad).is_err());
        let mut bad = w.clone();
        bad.c1 = vec![];
        assert!(prove_chain(&[a], &len, point(1.0), &bad).is_err());
    }
    #[test]
    fn two_piece_chain_constant_is_the_worst_break_pair() {
        // 2 agents (n1 = 1), G₀ = [2] = P_0 = P_1: piece 1 contracts by e⁻² in time 1, piece 2
        // is silent (A = 1) for time 1. r ≈ 1; the lags are ln ρ_j + r ℓ_j ≈ −1 and +1, so
        // K(1, 2) = lag_2 + r(ℓ_1 + ℓ_3) ≈ 3 is the largest: C ≈ e³ (one grid point per
        // period would give √(c₂/c₁)/ρ² ≈ e⁴).
        let e2 = (-2.0f64).exp();
        let a = [
            IMatrix::from_fn(1, 1, |_, _| point(e2)),
            IMatrix::from_fn(1, 1, |_, _| point(1.0)),
        ];
        let w = ChainWitness {
            breaks: vec![0, 1, 2],
            metrics: vec![vec![vec![2.0]], vec![vec![2.0]]],
            rhos: vec![e2 * (1.0 + 1e-12), 1.0 + 1e-12],
            c1: vec![1.0 - 1e-12; 2],
            c2: vec![1.0 + 1e-12; 2],
        };
        let len = [point(1.0), point(1.0)];
        let (r, c) = prove_chain(&a, &len, point(2.0), &w).unwrap();
        assert!((r.mid() - 1.0).abs() < 1e-9, "{r:?}");
        let e3 = 3.0f64.exp();
        assert!(
            c.inf() > e3 * (1.0 - 1e-9) && c.sup() < e3 * (1.0 + 1e-9),
            "{c:?}"
        );
        // A c₁,ⱼ raised or a c₂,ⱼ lowered past P_j is refused at that metric.
        let mut t = w.clone();
        t.c1[1] = 1.0 + 1e-12;
        assert!(prove_chain(&a, &len, point(2.0), &t)
            .unwrap_err()
            .contains("P_1"));
        let mut t = w.clone();
        t.c2[0] = 1.0 - 1e-12;
        assert!(prove_chain(&a, &len, point(2.0), &t)
            .unwrap_err()
            .contains("P_0"));
    }
}
