//! Window transition matrices of the held dynamics `ẋ = −k L(t) x`, enclosed, and the
//! contraction proofs built on them.
//!
//! On segment `i` the Laplacian is `L_i = D diag(w_i) Dᵀ`; the transition over a time `s` in
//! that segment is `exp(−k s L_i)` ([`held_factor`]: float GEMMs with proved error bounds). A
//! window's transition is the ordered product over the segments it overlaps, each for the
//! length of the overlap ([`product_doubly_stochastic`]).
//!
//! The disagreement `δ = x − mean(x)·1` lives in `1⊥`; we use the exact integer basis
//! `Q = [I_{n−1}; −1ᵀ]` of `1⊥` (`δ = Q z`, `z` = first `n − 1` entries of `δ`). A transition
//! `Φ` (which fixes `1` and `1⊥`) acts on `z` as `A = [I 0] Φ Q`, i.e. `A_ab = Φ_ab − Φ_a,n−1`,
//! and `‖δ‖₂² = zᵀ G₀ z` with `G₀ = QᵀQ = I + 11ᵀ` (exact).

use inari::Interval;

use crate::model::{Graph, TreeCoords};

use super::cholesky::{prove_positive_definite, prove_positive_definite_fast, PdFailure};
use rayon::prelude::*;

use super::expm::{held_factor, product_doubly_stochastic};
use super::matrix::IMatrix;
use super::mr::{MrMatrix, NonNegMr};
use super::scalar::{iv, point, sub_dir};
use super::window::CumulativeIntegrals;

/// The node-coordinate Laplacian `D diag(w) Dᵀ` (enclosed).
///
/// With finite weights the interval sums are formed on their ends in floats, each end rounded
/// outward exactly as interval addition rounds it ([`sub_dir`]); the result is the same,
/// bit for bit, as interval arithmetic's (which runs when a weight or a sum is not finite).
pub fn laplacian(graph: &Graph, w: &[Interval]) -> IMatrix {
    let n = graph.n();
    let finite = |x: &Interval| !x.is_empty() && x.inf().is_finite() && x.sup().is_finite();
    if w.iter().take(graph.m()).all(finite) {
        let (mut lo, mut hi) = (vec![0.0f64; n * n], vec![0.0f64; n * n]);
        for (e, ed) in graph.edges.iter().enumerate() {
            let (a, b) = (w[e].inf(), w[e].sup());
            let (h, t) = (ed.head, ed.tail);
            for d in [h * n + h, t * n + t] {
                lo[d] = sub_dir(lo[d], -a, false);
                hi[d] = sub_dir(hi[d], -b, true);
            }
            for o in [h * n + t, t * n + h] {
                lo[o] = sub_dir(lo[o], b, false);
                hi[o] = sub_dir(hi[o], a, true);
            }
        }
        if lo.iter().chain(&hi).all(|x| x.is_finite()) {
            return IMatrix::from_fn(n, n, |i, j| iv(lo[i * n + j], hi[i * n + j]));
        }
    }
    laplacian_intervals(graph, w)
}

/// [`laplacian`] in interval arithmetic.
fn laplacian_intervals(graph: &Graph, w: &[Interval]) -> IMatrix {
    let n = graph.n();
    let mut l = IMatrix::zeros(n, n);
    for (e, ed) in graph.edges.iter().enumerate() {
        let (h, t) = (ed.head, ed.tail);
        l[(h, h)] = l[(h, h)] + w[e];
        l[(t, t)] = l[(t, t)] + w[e];
        l[(h, t)] = l[(h, t)] - w[e];
        l[(t, h)] = l[(t, h)] - w[e];
    }
    l
}

/// Grid windows `[g_j, g_j + T]`, `g_j = t_0 + jT`: [`Grid::new`] gives for periodic signals
/// the single window of one period (`T = τ`, the monodromy), otherwise every full window
/// inside `[t_0, t_N]`; [`Grid::for_claims`] gives for periodic signals whose period is an
/// exact multiple `qT` of the certify window the `q` windows of length `T` in one period.
#[derive(Clone, Debug)]
pub struct Grid {
    pub window: Interval,
    pub starts: Vec<Interval>,
    /// How many windows' worth of time an envelope must allow for outside full grid
    /// windows: 2 (the wait until the first grid point, and the part after the last one)
    /// when the horizon after the last grid window is provably shorter than `T` (always for
    /// periodic signals), else 3 (it is then shorter than `2T`, as the next window did not
    /// provably fit).
    pub waits: u32,
}

impl Grid {
    /// An upper bound, computed in O(1) before any work, on the number of grid windows
    /// [`Grid::for_claims`] builds for the certify window `T`: for periodic signals `q` when
    /// `τ = qT` exactly ([`period_multiple`]), else 1; otherwise `⌊sup(t_N − t_0) / inf T⌋`
    /// (every full window fits the horizon); `+∞` for a window not provably positive.
    pub fn count_bound(cum: &CumulativeIntegrals, window: Interval) -> f64 {
        let horizon = cum.times[cum.times.len() - 1] - cum.times[0];
        grid_count_bound(cum.period.is_some(), horizon, window)
    }

    /// The grid of the window claims (`rates.gramian`, `rates.contraction`,
    /// `rates.lyapunov`) for the certify window `T`: for periodic signals with `T < τ` and
    /// `τ = q·T` proved exactly (`T` and `τ` point floats, `q` an integer, `fl(qT) = τ`
    /// exactly), the `q` windows `[t_0 + jT, t_0 + (j+1)T]`, `j = 0 … q−1` — by periodicity
    /// they are every grid window `t_0 + jT`, `j ∈ ℤ`, of the periodic signal, and the grid
    /// leaves at most one window before and after any time interval (`waits = 2`);
    /// otherwise [`Grid::new`] with `τ` (periodic: the monodromy) or `T`.
    pub fn for_claims(cum: &CumulativeIntegrals, window: Interval) -> Grid {
        match (cum.period, period_multiple(cum.period, window)) {
            (Some(_), Some(q)) => {
                let t0 = cum.times[0];
                let starts = (0..q).map(|j| t0 + point(j as f64) * window).collect();
                Grid {
                    window,
                    starts,
                    waits: 2,
                }
            }
            (Some(tau), None) => Grid::new(cum, tau),
            (None, _) => Grid::new(cum, window),
        }
    }

    pub fn new(cum: &CumulativeIntegrals, window: Interval) -> Grid {
        let t0 = cum.times[0];
        let tn = cum.times[cum.times.len() - 1];
        let mut starts = vec![t0];
        if cum.period.is_none() {
            let mut j = 1.0;
            loop {
                let g = t0 + point(j) * window;
                if (g + window).sup() > tn.inf() {
                    break;
                }
                starts.push(g);
                j += 1.0;
            }
            // The first window itself must fit.
            if (t0 + window).sup() > tn.inf() {
                starts.clear();
            }
        }
        let waits = match (cum.period, starts.last()) {
            (Some(_), _) => 2,
            // The tail t_N − (g + T) < T  ⇔  t_N − g < 2T, proved on the enclosures.
            (None, Some(&g)) if (tn - g).sup() < (window + window).inf() => 2,
            _ => 3,
        };
        Grid {
            window,
            starts,
            waits,
        }
    }
}

/// Most bytes the cached held factors of [`HeldFactors::new`] may take (`segments · n² · 8`):
/// above it every window computes its own factors (the work is the same per window; only the
/// sharing between windows, the monodromy and the chain is lost).
pub const FACTOR_CACHE_BYTES: usize = 512 << 20;

/// The held factors `exp(−k h_i L_i)` of every whole segment, computed once
/// ([`super::chain::segment_factors`]) and shared by the window products, the monodromy and
/// the periodic chain — or none, when they would exceed [`FACTOR_CACHE_BYTES`] or the
/// segments cannot be factored (then each product computes its own, as
/// [`window_transition`] does).
///
/// Sharing changes no enclosure: a segment surely inside a window `[g, g + T]`
/// (`t_i ≥ sup g`, `t_{i+1} ≤ inf(g + T)`) has overlap `min(t_{i+1}, g+T) − max(t_i, g)
/// = t_{i+1} − t_i` in interval arithmetic, its length as `segment_factors` encloses it,
/// and an all-zero segment's factor is `I` either way.
#[derive(Clone, Debug, Default)]
pub struct HeldFactors(Option<Vec<NonNegMr>>);

impl HeldFactors {
    /// The factors of every segment of `cum` with gain `gain`, when they fit.
    pub fn new(graph: &Graph, cum: &CumulativeIntegrals, gain: Interval) -> Self {
        let n = graph.n();
        let bytes = cum
            .segments()
            .saturating_mul(n.saturating_mul(n))
            .saturating_mul(8);
        if bytes > FACTOR_CACHE_BYTES {
            return HeldFactors(None);
        }
        HeldFactors(super::chain::segment_factors(graph, cum, gain).ok())
    }

    /// No cached factors.
    pub fn none() -> Self {
        HeldFactors(None)
    }

    /// The factors, one per segment, when cached.
    pub fn get(&self) -> Option<&[NonNegMr]> {
        self.0.as_deref()
    }
}

/// Encloses the transition `Φ(g + T, g)` for every true window start in `g` (node coordinates).
///
/// Segment `i` contributes `exp(−k·s_i·L_i)` with `s_i = |[t_i, t_{i+1}] ∩ [g, g+T]|` enclosed
/// as `max(0, min(t_{i+1}, g+T) − max(t_i, g))`; segments that surely do not overlap are
/// skipped (their factor is `I`), which requires the overlap enclosure to be exactly `[0, 0]`.
pub fn window_transition(
    graph: &Graph,
    cum: &CumulativeIntegrals,
    gain: Interval,
    g: Interval,
    window: Interval,
) -> IMatrix {
    window_transition_with(graph, cum, gain, g, window, &HeldFactors::none())
}

/// [`window_transition`] with the whole-segment factors taken from `cache` where the segment is
/// surely inside the window (the same enclosure, see [`HeldFactors`]).
pub fn window_transition_with(
    graph: &Graph,
    cum: &CumulativeIntegrals,
    gain: Interval,
    g: Interval,
    window: Interval,
    cache: &HeldFactors,
) -> IMatrix {
    let n = cum.segments();
    let end = g + window;
    let cached = cache.get().filter(|f| f.len() == n);
    let mut held = Vec::new();
    for i in 0..n {
        let (a, b) = (cum.times[i], cum.times[i + 1]);
        if b.sup() <= g.inf() || a.inf() >= end.sup() {
            continue; // surely disjoint (overlap exactly 0)
        }
        if let Some(f) = cached {
            if a.inf() >= g.sup() && b.sup() <= end.inf() {
                held.push(Held::Cached(&f[i]));
                continue;
            }
        }
        let s = b.min(end) - a.max(g);
        let s = iv(s.inf().max(0.0), s.sup().max(0.0));
        if s.sup() == 0.0 {
            continue;
        }
        held.push(Held::Compute(i, gain * s));
    }
    let factors: Vec<std::borrow::Cow<'_, NonNegMr>> = held
        .par_iter()
        .map(|h| match *h {
            Held::Cached(f) => std::borrow::Cow::Borrowed(f),
            Held::Compute(i, t) => {
                std::borrow::Cow::Owned(held_factor(&laplacian(graph, &cum.weights.row(i)), t))
            }
        })
        .collect();
    product_doubly_stochastic(graph.n(), factors.iter().map(|f| f.as_ref()))
}

/// One factor of a window product: cached, or computed for segment `i` held for `t`.
enum Held<'a> {
    Cached(&'a NonNegMr),
    Compute(usize, Interval),
}

/// `A = [I 0] Φ Q`: the action of `Φ` on the coordinates `z` of `1⊥` (enclosed).
pub fn on_disagreement(phi: &IMatrix) -> IMatrix {
    let n = phi.rows();
    IMatrix::from_fn(n - 1, n - 1, |a, b| phi[(a, b)] - phi[(a, n - 1)])
}

/// `G₀ = I + 11ᵀ` ((n−1)×(n−1), exact): `‖δ‖₂² = zᵀG₀z`.
pub fn euclidean_metric(n: usize) -> IMatrix {
    IMatrix::from_fn(n - 1, n - 1, |a, b| point(if a == b { 2.0 } else { 1.0 }))
}

/// Proves `Aᵀ P A ≺ ρ² P` for every `A` in the enclosure, i.e. `‖A z‖_P < ρ ‖z‖_P`
/// ([`Congruence::prove_below`]). `P` is taken as given (a point or interval matrix).
pub fn prove_step(a: &IMatrix, p: &IMatrix, rho: f64) -> bool {
    Congruence::new(a, p).prove_below(p, rho).is_ok()
}

/// `{AᵀPA : A ∈ a, P ∈ p}` enclosed once for every `ρ` tried: by midpoint–radius products
/// ([`MrMatrix::mul`], three float GEMMs each, with the a-priori rounding bound stated there),
/// and — only when that enclosure does not prove a bound — by interval matrix products
/// (computed once, on first need). So a bound the interval products prove is never lost.
pub struct Congruence<'a> {
    a: &'a IMatrix,
    p: &'a IMatrix,
    fast: IMatrix,
    interval: std::sync::OnceLock<IMatrix>,
}

impl<'a> Congruence<'a> {
    pub fn new(a: &'a IMatrix, p: &'a IMatrix) -> Self {
        let am = MrMatrix::from_imatrix(a);
        let pm = MrMatrix::from_imatrix(p);
        Congruence {
            a,
            p,
            fast: am.transpose().mul(&pm.mul(&am)).to_imatrix(),
            interval: std::sync::OnceLock::new(),
        }
    }

    /// Proves `ρ²Q − AᵀPA ≻ 0` for every `Q ∈ q` and every `A`, `P` of the enclosure, by
    /// [`prove_positive_definite`] (Rump's verified float Cholesky, else interval Cholesky) of
    /// `ρ²q − C` for the float-GEMM enclosure `C`, else for the interval one (whose failure is
    /// the one reported).
    pub fn prove_below(&self, q: &IMatrix, rho: f64) -> Result<f64, PdFailure> {
        let rho2 = point(rho).sqr();
        let q2 = q.scale(rho2);
        prove_positive_definite(&q2.sub(&self.fast)).or_else(|_| {
            let c = self
                .interval
                .get_or_init(|| self.a.transpose().mul(&self.p.mul(self.a)));
            prove_positive_definite(&q2.sub(c))
        })
    }

    /// [`Congruence::prove_below`]'s first test alone: Rump's fast test of `ρ²q − C` for the
    /// float-GEMM enclosure `C` (no interval Cholesky, no interval products). It proves what
    /// it accepts, and accepts no more than `prove_below` does.
    pub fn prove_below_fast(&self, q: &IMatrix, rho: f64) -> bool {
        let q2 = q.scale(point(rho).sqr());
        prove_positive_definite_fast(&q2.sub(&self.fast)).is_ok()
    }
}

/// Proves `c₁ G ≺ P ≺ c₂ G` (both by interval Cholesky).
pub fn prove_sandwich(p: &IMatrix, g: &IMatrix, c1: f64, c2: f64) -> bool {
    prove_positive_definite(&p.sub(&g.scale(point(c1)))).is_ok()
        && prove_positive_definite(&g.scale(point(c2)).sub(p)).is_ok()
}

/// `D_T` (n × p, exact): the incidence columns of the tree edges, in tree order.
pub fn tree_incidence(graph: &Graph, coords: &TreeCoords) -> IMatrix {
    IMatrix::from_fn(graph.n(), coords.p(), |v, a| {
        let e = &graph.edges[coords.tree[a]];
        point((v == e.head) as i32 as f64 - (v == e.tail) as i32 as f64)
    })
}

/// The exact-gramian inequality for one window transition `Φ` (node coordinates):
/// proves `‖δ₀‖² − ‖Φδ₀‖² ≥ γ ‖x_T₀‖²` for every initial state, by interval Cholesky of
///
/// `L_e − (Φ D_T)ᵀ(Φ D_T) − γ L_e²  ≻ 0`.
///
/// Why: the paper's Lyapunov function is `V = yᵀΛ⁻¹y = x_Tᵀ L_e⁻¹ x_T = ‖δ‖²` (with
/// `δ = D_T L_e⁻¹ x_T`, since `D_T L_e⁻¹ D_Tᵀ` projects onto `1⊥`). Writing `x_T = L_e u`,
/// `δ = D_T u`, the inequality becomes `uᵀ(L_e − (ΦD_T)ᵀΦD_T − γL_e²)u ≥ 0`. Its best `γ` is
/// `2k · λ_min` of the exact window gramian `(Λ⁻¹ − Φ_yᵀΛ⁻¹Φ_y)/(2k)` (docs/design.md, "Tighter rates", gramian).
pub fn prove_gramian(graph: &Graph, coords: &TreeCoords, phi: &IMatrix, gamma: f64) -> bool {
    let dt = tree_incidence(graph, coords);
    let le = IMatrix::from_fn(coords.p(), coords.p(), |a, b| point(coords.le[a][b] as f64));
    let b = phi.mul(&dt);
    let m = le
        .sub(&b.transpose().mul(&b))
        .sub(&le.mul(&le).scale(point(gamma)));
    prove_positive_definite(&m).is_ok()
}

/// The exact-gramian inequality for a band, from the centred form `Φ(c) ∈ phi_c`,
/// `‖Φ(w) − Φ(c)‖₂ ≤ ε` ([`super::band`]): proves `‖δ₀‖² − ‖Φ(w)δ₀‖² ≥ γ‖x_T₀‖²` for every
/// signal `w` of the band by interval Cholesky of
///
/// `(1 − ε − ε²) L_e − (1 + ε)(Φ_c D_T)ᵀ(Φ_c D_T) − γ L_e² ≻ 0`.
///
/// Why: `‖Φ(w)δ‖ ≤ ‖Φ(c)δ‖ + ε‖δ‖`, and `(x + y)² ≤ (1 + ε)x² + (1 + 1/ε)y²`, so
/// `‖Φ(w)δ‖² ≤ (1 + ε)‖Φ(c)δ‖² + (ε + ε²)‖δ‖²`; with `δ = D_T u`, `‖δ‖² = uᵀL_e u` and
/// `‖x_T‖² = uᵀL_e²u` ([`prove_gramian`]) the matrix above is what remains. With `ε = 0` it
/// is [`prove_gramian`] itself.
pub fn prove_gramian_centred(
    graph: &Graph,
    coords: &TreeCoords,
    phi_c: &IMatrix,
    eps: f64,
    gamma: f64,
) -> bool {
    if !(eps.is_finite() && eps >= 0.0) {
        return false;
    }
    if eps == 0.0 {
        return prove_gramian(graph, coords, phi_c, gamma);
    }
    let e = point(eps);
    let dt = tree_incidence(graph, coords);
    let le = IMatrix::from_fn(coords.p(), coords.p(), |a, b| point(coords.le[a][b] as f64));
    let b = phi_c.mul(&dt);
    let m = le
        .scale(point(1.0) - e - e * e)
        .sub(&b.transpose().mul(&b).scale(point(1.0) + e))
        .sub(&le.mul(&le).scale(point(gamma)));
    prove_positive_definite(&m).is_ok()
}

/// Proves `‖A(w)z‖_P < ρ‖z‖_P` for every signal `w` of a band from the centred form: the
/// centre's action `a_c` on `1⊥` (enclosed), the perturbation bound `ε` in the Euclidean norm,
/// and `c₁G₀ ≺ P ≺ c₂G₀` (proved by the caller; `c₁ = c₂ = 1` for `P = G₀`): interval Cholesky
/// of `ρ_c²P − a_cᵀPa_c` with `ρ_c` = [`super::band::centred_rho`].
pub fn prove_step_centred(
    a_c: &IMatrix,
    eps: f64,
    p: &IMatrix,
    rho: f64,
    c1: f64,
    c2: f64,
) -> bool {
    match super::band::centred_rho(rho, eps, c1, c2) {
        Some(rc) => prove_step(a_c, p, rc),
        None => false,
    }
}

/// Largest `q` accepted by [`period_multiple`] (more grid windows than this are refused by
/// the work limits long before).
const MAX_PERIOD_MULTIPLE: f64 = 1e9;

/// `Some(q)` when `period = q·window` exactly with an integer `q ≥ 2`: both point intervals,
/// `q = τ/T` an integer float and the product `q·T` (an interval product, so exact when it is
/// a point) the point `τ`.
pub fn period_multiple(period: Option<Interval>, window: Interval) -> Option<usize> {
    let tau = period?;
    if tau.is_empty() || window.is_empty() || tau.inf() != tau.sup() || window.inf() != window.sup()
    {
        return None;
    }
    let (tau, t) = (tau.inf(), window.inf());
    if !(t > 0.0 && t < tau && tau.is_finite()) {
        return None;
    }
    let q = (tau / t).round();
    if !(q >= 2.0 && q <= MAX_PERIOD_MULTIPLE) {
        return None;
    }
    let prod = point(q) * point(t);
    (prod.inf() == tau && prod.sup() == tau).then_some(q as usize)
}

/// [`Grid::count_bound`] from the horizon `t_N − t_0` (enclosed) alone.
pub fn grid_count_bound(periodic: bool, horizon: Interval, window: Interval) -> f64 {
    if periodic {
        // The period is the horizon t_N − t_0.
        return period_multiple(Some(horizon), window).map_or(1.0, |q| q as f64);
    }
    if window.is_empty() || !(window.inf() > 0.0) || horizon.is_empty() {
        return f64::INFINITY;
    }
    (horizon.sup() / window.inf()).floor().max(1.0)
}

/// An upper bound on the held segment factors (matrix exponentials, `n × n` each) that the
/// transition proofs of a grid of `windows` windows over `segments` held segments compute:
/// the intersections of the two partitions of the horizon (at most `segments + windows`, one
/// more per window for enclosure overlap), and for periodic signals also the `segments`
/// factors of the monodromy and of the periodic chain.
pub fn factor_bound(periodic: bool, segments: usize, windows: f64) -> f64 {
    let s = segments as f64;
    if periodic {
        2.0 * s + 2.0 + 2.0 * windows
    } else {
        s + 2.0 * windows
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::graph::Edge;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The float-ended Laplacian is the interval one, bit for bit: random graphs with
    /// parallel edges, zero, point and wide weights of every scale.
    #[test]
    fn float_ended_laplacian_is_the_interval_one() {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        for case in 0..300 {
            let n = rng.gen_range(2..11);
            let m = rng.gen_range(1..21);
            let edges = (0..m)
                .map(|k| {
                    let head = rng.gen_range(0..n);
                    let tail = (head + rng.gen_range(1..n)) % n;
                    Edge {
                        name: format!("e{k}"),
                        head,
                        tail,
                    }
                })
                .collect();
            let graph = Graph {
                nodes: (0..n).map(|i| i.to_string()).collect(),
                edges,
            };
            let w: Vec<Interval> = (0..m)
                .map(|_| {
                    let x: f64 = rng.gen();
                    let scale = 2f64.powi(rng.gen_range(-30..30));
                    match rng.gen_range(0..4) {
                        0 => point(0.0),
                        1 => point(x * scale),
                        2 => iv(x * scale, (x * scale).next_up()),
                        _ => iv(x * scale, (x + 0.5) * scale),
                    }
                })
                .collect();
            let (a, b) = (laplacian(&graph, &w), laplacian_intervals(&graph, &w));
            for i in 0..n {
                for j in 0..n {
                    let (x, y) = (a[(i, j)], b[(i, j)]);
                    assert_eq!(x.inf(), y.inf(), "case {case} ({i}, {j})");
                    assert_eq!(x.sup(), y.sup(), "case {case} ({i}, {j})");
                }
            }
        }
    }
}
