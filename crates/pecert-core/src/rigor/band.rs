//! Transitions of an uncertainty band in *centred form*: the transition of the band's centre
//! signal, enclosed, plus a proved bound on how far any signal inside the band can move it in
//! the Euclidean norm of `1⊥`. Entrywise interval exponentials and products of a wide band
//! lose the contraction (each entry is bounded on its own, and interval products never
//! contract a radius); the centred form keeps it, because the perturbation of a product is
//! itself damped by the contraction of the factors around it.
//!
//! # What is enclosed, what is exact
//!
//! A held factor is `E(w) = exp(−τ L(w))`, `L(w) = D diag(w) Dᵀ`, for a duration `τ` (the true
//! `k·h`, inside an enclosure `𝛕`) and weights `w` inside the enclosures `𝐰_e = [w̲_e, w̄_e]`
//! (the band, including the enclosure of the decimals). Put `c_e` = the float midpoint of
//! `𝐰_e` (exact float, `≥ 0`) and `r_e ≥ max(c_e − w̲_e, w̄_e − c_e)` (rounded up), so
//! `|w_e − c_e| ≤ r_e` for every admissible `w`. [`centred_product`] returns, for factors
//! `1 … N` (the first applied first), an interval matrix `𝐂` and a float `ε` with
//!
//! - `Φ(c) = E_N(c) ⋯ E_1(c) ∈ 𝐂` (the same `τ_i` as the true signal, any `τ_i ∈ 𝛕_i`), and
//! - `‖Φ(w) − Φ(c)‖₂ ≤ ε` for every admissible `w` (each factor its own weights).
//!
//! # Proof
//!
//! All `E(w)` are symmetric, fix `1` and map `1⊥` into itself, with `‖E(w)|₁⊥‖₂ =
//! e^{−τλ₂(L(w))}`. Let `a ≥ 0` be a proved lower bound of `τ λ₂(L(w̲))`; as `w ≥ w̲ ≥ 0`,
//! `L(w) ⪰ L(w̲)` and so `τλ₂(L(w)) ≥ a` for every admissible `w`, the centre included.
//!
//! *One factor (Duhamel).* `d/ds [e^{−(1−s)τL(w)} e^{−sτL(c)}] = e^{−(1−s)τL(w)} τ(L(w) −
//! L(c)) e^{−sτL(c)}`, so `E(c) − E(w) = ∫₀¹ e^{−(1−s)τL(w)} τ L(w − c) e^{−sτL(c)} ds`.
//! `L(w − c)` kills `1` and maps into `1⊥`, so only the restrictions to `1⊥` matter and
//! `‖E(w) − E(c)‖₂ ≤ ∫₀¹ e^{−(1−s)a} τ‖L(w − c)‖₂ e^{−sa} ds = τ ‖L(w − c)‖₂ e^{−a}`.
//! For a signed `d = w − c`, `|xᵀL(d)x| = |Σ_e d_e (Dᵀx)_e²| ≤ xᵀL(r)x`, so `‖L(d)‖₂ ≤
//! λ_max(L(r)) ≤ g(r)`, with `g(r)` Gershgorin's `max_v 2 Σ_{e ∋ v} r_e` or a Cholesky proof of
//! `g I − L(r) ≻ 0`. Hence `‖Δ‖₂ ≤ δ := τ̄ · g(r) · e^{−a}`.
//!
//! *Products (telescoping).* With `Φ_k = E_k Φ_{k−1}`, `Φ_0 = I`:
//! `Φ_k(w) − Φ_k(c) = E_k(w) (Φ_{k−1}(w) − Φ_{k−1}(c)) + (E_k(w) − E_k(c)) Φ_{k−1}(c)`.
//! All terms kill `1` and map into `1⊥`, so with `σ_{k−1} ≥ ‖Φ_{k−1}(c)|₁⊥‖₂`,
//! `ε_k = e^{−a_k} ε_{k−1} + δ_k σ_{k−1}` bounds `‖Φ_k(w) − Φ_k(c)‖₂` (`ε_0 = 0`).
//! `σ` is bounded from the enclosure `𝐂_{k−1}`: `‖X|₁⊥‖₂ = ‖X − 11ᵀ/n‖₂` (as `X1 = 1`), at
//! most its Frobenius norm and at most `√(‖·‖₁‖·‖_∞)`, both from entry magnitudes; and at
//! most `1` (a product of contractions of `1⊥`). Each `ε_k` is also capped by the trivial
//! `‖Φ_k(w)|₁⊥‖ + ‖Φ_k(c)|₁⊥‖ ≤ 1 + σ_k`.
//!
//! Every bound is computed in interval arithmetic and its upper end taken; `e^{−a}` is
//! `1/e^{a}` with `e^{a}` from the scaled Taylor enclosure of [`expm_enclosure`], and the
//! lower bound `a` is a Cholesky proof of `QᵀL(w̲)Q − μG₀ ≻ 0` on `1⊥` (`Q = [I; −1ᵀ]`,
//! `G₀ = QᵀQ`), i.e. `δᵀL(w̲)δ > μ‖δ‖²` for `δ ∈ 1⊥`, with `a = τ̲ μ`.
//!
//! # Using it
//!
//! With `A = [I 0] Φ Q` the action on the coordinates `z` of `1⊥` (`‖δ‖² = zᵀG₀z`, `δ = Qz`),
//! `(A(w) − A(c))z` has `G₀`-norm `‖(Φ(w) − Φ(c))δ‖₂ ≤ ε‖z‖_{G₀}`. For metrics with proved
//! `P_prev ≻ c₁G₀` and `P_next ≺ c₂G₀` this gives `‖(A(w) − A(c))z‖_{P_next} ≤ √(c₂/c₁) ε
//! ‖z‖_{P_prev}`; so a proof of `‖A(c)z‖_{P_next} < ρ_c ‖z‖_{P_prev}` (interval Cholesky on the
//! centre's enclosure) gives `‖A(w)z‖_{P_next} < (ρ_c + √(c₂/c₁)ε) ‖z‖_{P_prev}` for every
//! signal of the band ([`centred_rho`]; `P_prev = P_next = G₀` needs no `c`'s).
//!
//! What is not covered: signals that vary *inside* a hold interval (each factor holds one `w`
//! for its whole segment), as everywhere in pecert.

use inari::Interval;

use crate::model::Graph;

use super::cholesky::prove_positive_definite;
use super::eigen::{float_eigen, prove_lambda_max_below};
use super::expm::{expm_enclosure, expm_neg_laplacian};
use super::matrix::IMatrix;
use super::scalar::{iv, point};
use super::transition::{euclidean_metric, laplacian};
use super::window::CumulativeIntegrals;

/// One held factor `exp(−τ L(w))`: the weight enclosures (the band) and the duration `τ = k h`
/// (enclosed, `≥ 0`).
#[derive(Clone, Debug)]
pub struct HeldFactor {
    pub weights: Vec<Interval>,
    pub tau: Interval,
}

/// A band's transition in centred form (module documentation): `Φ(c) ∈ centre` and
/// `‖Φ(w) − Φ(c)‖₂ ≤ eps` for every signal `w` of the band (node coordinates).
#[derive(Clone, Debug)]
pub struct CentredTransition {
    pub centre: IMatrix,
    pub eps: f64,
}

/// True when some weight enclosure is wider than a decimal's enclosure (relative width above
/// `10⁻¹²`): only then do the proposers try the centred form (the checker always may).
pub fn has_band(cum: &CumulativeIntegrals) -> bool {
    cum.weights.wider_than(1e-12)
}

/// `c` (float midpoints, `≥ 0`) and `r` (radii, rounded up) of weight enclosures.
fn centre_radius(w: &[Interval]) -> (Vec<f64>, Vec<f64>) {
    let c: Vec<f64> = w.iter().map(|x| x.mid().max(x.inf()).max(0.0)).collect();
    let r = w
        .iter()
        .zip(&c)
        .map(|(x, &ci)| {
            let below = (point(ci) - point(x.inf())).sup();
            let above = (point(x.sup()) - point(ci)).sup();
            below.max(above).max(0.0)
        })
        .collect();
    (c, r)
}

/// An upper bound on `λ_max(L(r))`: Gershgorin's `max_v 2 Σ_{e ∋ v} r_e` (rounded up), or,
/// when smaller, the float `λ_max` of `L(r)` widened by a relative `10⁻⁹ … 10⁻³` and proved
/// by interval Cholesky of `bI − L(r) ≻ 0`.
fn lambda_max_upper(graph: &Graph, r: &[f64]) -> f64 {
    let mut deg = vec![point(0.0); graph.n()];
    for (e, ed) in graph.edges.iter().enumerate() {
        deg[ed.head] += point(r[e]);
        deg[ed.tail] += point(r[e]);
    }
    let gershgorin = deg
        .iter()
        .map(|d| (point(2.0) * *d).sup())
        .fold(0.0, f64::max);
    if !(gershgorin > 0.0 && gershgorin.is_finite()) {
        return gershgorin;
    }
    let l = laplacian(graph, &r.iter().map(|&x| point(x)).collect::<Vec<_>>());
    let (vals, _) = float_eigen(&l);
    let est = vals.last().copied().unwrap_or(f64::NAN);
    if est.is_finite() && est > 0.0 {
        for f in [1e-9, 1e-6, 1e-3] {
            let b = est * (1.0 + f);
            if b < gershgorin && prove_lambda_max_below(&l, b) {
                return b;
            }
        }
    }
    gershgorin
}

/// A proved `μ ≥ 0` with `δᵀL(w̲)δ ≥ μ‖δ‖²` on `1⊥` (`μ ≤ λ₂(L(w̲))`): the float `λ₂` of the
/// midpoint, backed off until interval Cholesky proves `QᵀLQ − μG₀ ≻ 0`; `0` (always true,
/// `L ⪰ 0`) when no proof succeeds.
pub fn lambda2_lower(graph: &Graph, w_lo: &[f64]) -> f64 {
    let n = graph.n();
    if n < 2 {
        return 0.0;
    }
    let l = laplacian(graph, &w_lo.iter().map(|&x| point(x)).collect::<Vec<_>>());
    let (vals, _) = float_eigen(&l);
    let est = vals.get(1).copied().unwrap_or(0.0);
    if !(est > 0.0 && est.is_finite()) {
        return 0.0;
    }
    let last = n - 1;
    // QᵀLQ: (a, b) ↦ L_ab − L_a,last − L_last,b + L_last,last.
    let qlq = IMatrix::from_fn(last, last, |a, b| {
        l[(a, b)] - l[(a, last)] - l[(last, b)] + l[(last, last)]
    });
    let g0 = euclidean_metric(n);
    for f in [1e-9, 1e-6, 1e-3, 0.1, 0.5] {
        let mu = est * (1.0 - f);
        if prove_positive_definite(&qlq.sub(&g0.scale(point(mu)))).is_ok() {
            return mu;
        }
    }
    0.0
}

/// `e^{x}` enclosed for `x ≥ 0` (1×1 [`expm_enclosure`]).
fn exp_scalar(x: Interval) -> Interval {
    expm_enclosure(&IMatrix::from_fn(1, 1, |_, _| x))[(0, 0)]
}

/// An upper bound on `‖X|₁⊥‖₂ = ‖X − 11ᵀ/n‖₂` over the enclosure `x` of a matrix with `X1 = 1`
/// that contracts `1⊥` (so the bound is also clamped to `≤ 1`).
fn norm_on_perp(x: &IMatrix) -> f64 {
    let n = x.rows();
    let j = point(1.0) / point(n as f64);
    let m = IMatrix::from_fn(n, n, |a, b| x[(a, b)] - j);
    let mut frob = point(0.0);
    let mut rows = vec![point(0.0); n];
    let mut cols = vec![point(0.0); n];
    for a in 0..n {
        for b in 0..n {
            let v = point(m[(a, b)].mag());
            frob = v.mul_add(v, frob);
            rows[a] += v;
            cols[b] += v;
        }
    }
    let max = |v: &[Interval]| v.iter().map(|x| x.sup()).fold(0.0, f64::max);
    let induced = (point(max(&rows)) * point(max(&cols))).sqrt().sup();
    let f = frob.sqrt().sup();
    let s = f.min(induced).min(1.0);
    if s.is_nan() {
        1.0
    } else {
        s
    }
}

/// The centred form of `E_N ⋯ E_1` (module documentation). Factors whose weights are all
/// exactly zero are the identity (exact, no perturbation).
pub fn centred_product(graph: &Graph, factors: &[HeldFactor]) -> CentredTransition {
    let n = graph.n();
    let mut centre = IMatrix::identity(n);
    let mut sigma = 1.0f64;
    let mut eps = point(0.0);
    for f in factors {
        if f.weights.iter().all(|x| *x == point(0.0)) {
            continue;
        }
        let tau = f.tau.intersection(iv(0.0, f64::INFINITY));
        if tau.is_empty() || !tau.sup().is_finite() {
            return CentredTransition {
                centre: IMatrix::from_fn(n, n, |_, _| iv(0.0, 1.0)),
                eps: f64::INFINITY,
            };
        }
        let (c, r) = centre_radius(&f.weights);
        let cw: Vec<Interval> = c.iter().map(|&x| point(x)).collect();
        let e_c = expm_neg_laplacian(&laplacian(graph, &cw), tau);
        let w_lo: Vec<f64> = f.weights.iter().map(|x| x.inf().max(0.0)).collect();
        let a = point(tau.inf()) * point(lambda2_lower(graph, &w_lo));
        let decay = (point(1.0) / exp_scalar(iv(a.inf().max(0.0), a.inf().max(0.0))))
            .sup()
            .min(1.0);
        let delta = point(tau.sup()) * point(lambda_max_upper(graph, &r)) * point(decay);
        eps = point(decay).mul_add(eps, delta * point(sigma));
        centre = e_c.mul(&centre);
        sigma = norm_on_perp(&centre);
        // Trivially ‖Φ(w) − Φ(c)‖ ≤ ‖Φ(w)|₁⊥‖ + ‖Φ(c)|₁⊥‖ ≤ 1 + σ.
        let cap = (point(1.0) + point(sigma)).sup();
        if eps.sup() > cap {
            eps = point(cap);
        }
    }
    let e = eps.sup();
    CentredTransition {
        centre,
        eps: if e.is_nan() { f64::INFINITY } else { e },
    }
}

/// The held factors of the window `[g, g + T]` (as [`super::transition::window_transition`]
/// takes them: the overlap of each segment, enclosed and clamped to `≥ 0`, times the gain).
pub fn window_factors(
    cum: &CumulativeIntegrals,
    gain: Interval,
    g: Interval,
    window: Interval,
) -> Vec<HeldFactor> {
    let end = g + window;
    let mut out = Vec::new();
    for i in 0..cum.segments() {
        let (a, b) = (cum.times[i], cum.times[i + 1]);
        if b.sup() <= g.inf() || a.inf() >= end.sup() {
            continue;
        }
        let s = b.min(end) - a.max(g);
        let s = iv(s.inf().max(0.0), s.sup().max(0.0));
        if s.sup() == 0.0 {
            continue;
        }
        out.push(HeldFactor {
            weights: cum.weights.row(i),
            tau: gain * s,
        });
    }
    out
}

/// The held factor of every segment (the whole segment length, times the gain); `None` when a
/// length or the gain is not finite.
pub fn segment_held_factors(cum: &CumulativeIntegrals, gain: Interval) -> Option<Vec<HeldFactor>> {
    if gain.is_empty() || !(gain.inf() >= 0.0) || !gain.sup().is_finite() {
        return None;
    }
    (0..cum.segments())
        .map(|i| {
            let h = cum.times[i + 1] - cum.times[i];
            if h.is_empty() || !h.sup().is_finite() {
                return None;
            }
            Some(HeldFactor {
                weights: (i < cum.weights.rows()).then(|| cum.weights.row(i))?,
                tau: gain * iv(h.inf().max(0.0), h.sup().max(0.0)),
            })
        })
        .collect()
}

/// The centred form of the window transition `Φ(g + T, g)`.
pub fn centred_window_transition(
    graph: &Graph,
    cum: &CumulativeIntegrals,
    gain: Interval,
    g: Interval,
    window: Interval,
) -> CentredTransition {
    centred_product(graph, &window_factors(cum, gain, g, window))
}

/// The factor `ρ_c` to prove on the centre so that `ρ` holds for the band: `ρ_c ≤ ρ −
/// √(c₂/c₁)·ε` (rounded down; module documentation, "Using it"), `None` when it is not
/// positive or not finite. `c₂/c₁ = 1` (pass `c1 = c2 = 1`) when the metrics are `G₀` itself.
pub fn centred_rho(rho: f64, eps: f64, c1: f64, c2: f64) -> Option<f64> {
    if !(eps.is_finite() && eps >= 0.0 && rho.is_finite() && c1 > 0.0 && c2 > 0.0) {
        return None;
    }
    let k = if c1 == c2 {
        point(1.0)
    } else {
        (point(c2) / point(c1)).sqrt()
    };
    let rc = (point(rho) - k * point(eps)).inf();
    (rc > 0.0).then_some(rc)
}
