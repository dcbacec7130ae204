//! `rates.paper_best`: the paper's boxed formula maximised over the spanning tree and the
//! window `T` (docs/design.md, "Tree coordinates": both are free), searched in floating point and proved for the
//! winner only.
//!
//! **Candidates.** Trees: every spanning tree when the graph has at most
//! [`EXHAUSTIVE_TREE_LIMIT`] of them (counted first with Kirchhoff's matrix-tree theorem in
//! `f64`, then enumerated exactly with that cap); otherwise the maximum-weight tree on the
//! integrated weights ([`default_tree`]) improved by edge swaps (local search, first
//! improvement of the float rate maximised over the windows; quick passes judge a swap at
//! the incumbent's window only, a full pass over all windows confirms the local optimum, see
//! `Search::local_search`), bounded by [`MAX_LOCAL_TREES`] trees and [`MAX_LOCAL_EVALUATIONS`]
//! gramian evaluations: on large inputs the search stops at that budget and proves the best
//! pair found so far ([`PaperBest::budget_exhausted`]). Windows: `T_j = t_j − t_0` in
//! binary64 (`j = 1 … N`, `t_N` the end), i.e. the multiples `j·h` of the sample step for
//! uniform samples; for periodic signals these run up to one period, and `2τ` (`τ = t_N − t_0`
//! in binary64, doubled exactly) is added; for finite horizons `T_N` is the whole horizon (a
//! window that rounds past the horizon is moved down to the float below until it fits).
//! The window of the answer is the *point interval of that float*: the claim is for that `T`.
//!
//! **Float evaluation** of one (tree, window) pair: `M(t₀) = Σ_e (∫_{t₀}^{t₀+T} w_e) r_e r_eᵀ`
//! at every breakpoint start (`t₀` or `t₀ + T` a sample time, as
//! [`WindowProblem::candidates`](crate::rigor::pe::WindowProblem::candidates) lists them),
//! the integrals from prefix sums of the nominal `∫w` (`O(m)` per start after a binary
//! search), `μ₁ = min λ_min`, `μ₂ = max λ_max`. Most starts cost two `p × p` Cholesky tests
//! (`M − μ₁I ≻ 0` and `μ₂I − M ≻ 0` with the running values): only a start that fails one
//! gets an eigenvalue computation, and before that one more Cholesky test at the `μ₁`
//! (or `μ₂`) where the rate falls to the incumbent's: failing it ends the scan (or prunes the
//! bound) without eigenvalues. With uncertain samples `μ₁` is taken from the band's lower
//! signal and `μ₂` from its upper one (`M_lo ⪯ M ⪯ M_hi`, what the proof can show), so the
//! search optimises the provable rate. Kirchhoff's count costs `O(n³)`, below the `O(N p³)`
//! of one proof.
//!
//! **Pruning** (every bound below is an upper bound on the float rate of every pruned pair,
//! so nothing better than the incumbent is lost, up to rounding):
//! * the rate `ln(1/(1−q))/(2T)` with `q = 2kλ_min(Λ)μ₁/(1 + k√p λ_max(Λ)μ₂)²` increases with
//!   `μ₁` and decreases with `μ₂` and with `T`;
//! * for *any* start `s`, `μ₁ ≤ λ_min(M(s))` and `μ₂ ≥ λ_max(M(s))` (inf/sup over starts);
//! * `M(s, T)` is non-decreasing in `T` (Loewner order: `∫w ≥ 0`), so for every window
//!   `T ∈ [T_a, T_b]`: `μ₁(T) ≤ λ_min(M(s, T_b))` and `μ₂(T) ≥ λ_max(M(s, T_a))` (for finite
//!   horizons `s` must be a start of the longest window, `s ≤ t_N − T_b`);
//! * periodic signals: the mean of `M(s, T)` over one period of starts is `(T/τ) M_τ`, so by
//!   concavity of `λ_min` (convexity of `λ_max`) `μ₁(T) ≤ (T/τ) λ_min(M_τ)`,
//!   `μ₂(T) ≥ (T/τ) λ_max(M_τ)`.
//!
//! Hence `rate(T) ≤ f(min_s λ_min(M(s,T_b)), max_s λ_max(M(s,T_a)), T_a)` over a few probe
//! starts `s` (a fixed grid plus the starts that attained `μ₁`/`μ₂` in earlier scans).
//! The search is best-first branch and bound over (tree, window-index range) nodes: a node
//! whose bound is at most the incumbent's rate is dropped (a tree's root node covers all its
//! windows, so whole trees are dropped the same way), others are halved; a node of one or two
//! windows is scanned, and the scan itself stops as soon as the rate from its running
//! `μ₁`, `μ₂` (an upper bound on the pair's rate) falls to the incumbent.
//!
//! A window leaves a rate only when `μ₁ > 0`; in floats `μ₁ ≤ 10⁻¹²·μ₂` counts as 0 (a silent
//! window's float eigenvalues are rounding noise). The winner is then proved by
//! [`paper_analysis`] (all window starts, interval arithmetic); should its `μ₁` not be proved
//! positive, that pair is excluded and the search repeats.

use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashSet};
use std::sync::Arc;

use rayon::prelude::*;

use inari::Interval;

use crate::model::decimal::next_down;
use crate::model::{Network, TreeCoords};
use crate::rigor::eigen::{float_extremes, float_extremes_lower};
use crate::rigor::scalar::point;
use crate::rigor::window::CumulativeIntegrals;

use super::choice::default_tree;
use super::float::shifted_pd;
use super::paper::{paper_analysis, PaperAnalysis};
pub use super::trees::{enumerate_spanning_trees, spanning_tree_count};
use crate::model::TreePaths;

/// Most spanning trees searched exhaustively; above this, the local search runs.
pub const EXHAUSTIVE_TREE_LIMIT: usize = 10_000;

/// Float `μ₁ ≤ ZERO_REL · μ₂` counts as `μ₁ = 0` (no rate).
const ZERO_REL: f64 = 1e-12;

/// Probe starts remembered as the last to dismiss a node ([`Search::range_bound`]).
const KILLERS: usize = 4;
/// Fixed probe starts per period (or horizon); adaptive probes are added by the scans.
const FIXED_PROBES: usize = 8;
/// Most probe starts [`Search::range_bound`] takes for a node of three or more windows (one
/// that is halved, not scanned, when it survives). In the final full pass on tier2 four
/// bounds in five that dismiss a node do so within the first twelve probes, while the nodes
/// that survive (half of the 7 199 bounds) took all of them, so most of that pass's 144 795
/// gramians went to nodes that were split anyway. Capped, the pass evaluates 69 806 (same
/// answer and certificate: every bound is still a bound, the scans decide).
const WIDE_PROBES: usize = 12;
/// Most adaptive probes kept (oldest replaced first).
const ADAPTIVE_PROBES: usize = 24;
/// Local search: most trees examined and most accepted swaps.
pub const MAX_LOCAL_TREES: usize = 4_000;
pub const MAX_LOCAL_MOVES: usize = 200;
/// Work budget of the local search: most gramian evaluations (one `∫w` vector, one `p × p`
/// gramian and its tests; a block test of `Search::scan` counts as one) over the whole local search and the searches on its winner. When
/// it runs out the local search stops at its current tree and the branch and bound returns its
/// incumbent (a fully scanned pair); the search is then bounded, not a local optimum
/// ([`PaperBest::budget_exhausted`]). The exhaustive search has no budget.
pub const MAX_LOCAL_EVALUATIONS: usize = 1_500_000;
/// Proof attempts (a winner whose `μ₁` is not proved positive is excluded, then retry).
const MAX_PROOFS: usize = 4;

/// The best paper bound found, proved.
#[derive(Clone, Debug)]
pub struct PaperBest {
    /// The tree (edge indices, ascending), rows of the tree coordinates in this order.
    pub tree: Vec<usize>,
    /// The chosen window: the exact point of the binary64 `T` (the claim is for this `T`).
    pub window: Interval,
    /// [`paper_analysis`] of the pair: `λ(Λ)`, `μ₁`, `μ₂` over all window starts and the rate.
    pub analysis: PaperAnalysis,
    /// Spanning trees considered (all of them when `exhaustive`).
    pub trees_searched: usize,
    /// Candidate windows per tree (`N`, plus `2τ` for periodic signals).
    pub windows_searched: usize,
    /// True when every spanning tree was searched (the optimum over the candidate set, up to
    /// float rounding in the search); false for the local search.
    pub exhaustive: bool,
    /// (tree, window) pairs whose breakpoint scan ran (possibly stopped early); every other
    /// pair was pruned by an upper bound.
    pub scans: usize,
    /// True when the local search stopped at [`MAX_LOCAL_EVALUATIONS`] (its tree need not be
    /// a local optimum); always false for the exhaustive search.
    pub budget_exhausted: bool,
}

/// The paper's rate maximised over spanning trees and candidate windows (module doc), the
/// winner proved by [`paper_analysis`]. `None` when no candidate leaves `μ₁ > 0` (or none
/// can be proved to).
pub fn paper_best(net: &Network, cum: &CumulativeIntegrals) -> Option<PaperBest> {
    let graph = &net.graph;
    if graph.n() < 2 || net.signals.is_empty() {
        return None;
    }
    let mut search = Search::new(net);
    if search.windows.is_empty() {
        return None;
    }
    let count = spanning_tree_count(graph);
    let enumerated = if count <= EXHAUSTIVE_TREE_LIMIT as f64 + 0.5 {
        enumerate_spanning_trees(graph, EXHAUSTIVE_TREE_LIMIT)
    } else {
        None
    };
    let exhaustive = enumerated.is_some();
    let (trees, trees_searched, mut found): (Vec<TreeF>, usize, Option<Best>) = match enumerated {
        Some(list) => {
            let trees: Vec<TreeF> = list.into_iter().map(|t| search.tree(t)).collect();
            let n = trees.len();
            (trees, n, None)
        }
        None => {
            search.budget = Some(MAX_LOCAL_EVALUATIONS);
            let (best_tree, visited, best) = search.local_search(default_tree(net));
            (vec![best_tree], visited, Some(best))
        }
    };
    let mut excluded: HashSet<(usize, usize)> = HashSet::new();
    for _ in 0..MAX_PROOFS {
        // The local search's incumbent is its winner's branch and bound: not searched twice.
        let best = match found.take() {
            Some(b) => b,
            None => search.branch_and_bound(&trees, Best::none(), &excluded),
        };
        let (ti, j) = best.at?;
        let tree = trees[ti].edges.clone();
        let window = point(search.windows[j]);
        let analysis = paper_analysis(net, cum, &tree, window);
        if analysis.rate.is_some() {
            return Some(PaperBest {
                tree,
                window,
                analysis,
                trees_searched,
                windows_searched: search.windows.len(),
                exhaustive,
                scans: search.scans,
                budget_exhausted: search.exhausted(),
            });
        }
        excluded.insert((ti, j));
    }
    None
}

/// Float signals with prefix sums of `∫ w_e`: the nominal samples, or for uncertain samples
/// (bands) the band's lower and upper signals, since the proof bounds `μ₁` from the lower and
/// `μ₂` from the upper one (`M_lo ⪯ M ⪯ M_hi`); the search then optimises what is provable.
struct Flt {
    /// `t_0 … t_N` (nearest floats).
    times: Vec<f64>,
    /// `bands[0]` (lower or nominal) and, for banded samples, `bands[1]` (upper).
    bands: Vec<Band>,
    m: usize,
    period: Option<f64>,
}

/// One float signal: `cum[i·m + e] = ∫_{t_0}^{t_i} w_e`, `w[i·m + e]` on `[t_i, t_{i+1})`.
struct Band {
    cum: Vec<f64>,
    w: Vec<f64>,
}

impl Band {
    fn new(times: &[f64], m: usize, value: impl Fn(usize, usize) -> f64) -> Band {
        let n = times.len() - 1;
        let mut w = Vec::with_capacity(n * m);
        let mut cum = vec![0.0; (n + 1) * m];
        for i in 0..n {
            let h = times[i + 1] - times[i];
            for e in 0..m {
                let x = value(i, e).max(0.0);
                w.push(x);
                cum[(i + 1) * m + e] = cum[i * m + e] + x * h;
            }
        }
        Band { cum, w }
    }
}

impl Flt {
    fn new(net: &Network) -> Flt {
        let s = &net.signals;
        let m = net.graph.m();
        let mut times: Vec<f64> = s.times.iter().map(|d| d.nearest).collect();
        times.push(s.end.nearest);
        let n = s.len();
        // Banded when some enclosure is wider than the few ulps of an inexact decimal.
        let banded = s.weights.wider_than(1e-12);
        let bands = if banded {
            vec![
                Band::new(&times, m, |i, e| s.weights.lo(i, e)),
                Band::new(&times, m, |i, e| s.weights.hi(i, e)),
            ]
        } else {
            vec![Band::new(&times, m, |i, e| s.weights.nominal(i, e))]
        };
        let period = s.periodic.then(|| times[n] - times[0]);
        Flt {
            times,
            bands,
            m,
            period,
        }
    }

    fn banded(&self) -> bool {
        self.bands.len() > 1
    }

    /// `∫` over the whole horizon of band `b`, per edge.
    fn total(&self, b: usize) -> &[f64] {
        let (n, m) = (self.segments(), self.m);
        &self.bands[b].cum[n * m..(n + 1) * m]
    }

    fn segments(&self) -> usize {
        self.times.len() - 1
    }

    /// `∫_{t_0}^{x} w_e` of band `b` for every edge (periodic: wraps; finite: constant
    /// outside).
    fn cum_at(&self, b: usize, x: f64, out: &mut [f64]) {
        let n = self.segments();
        let m = self.m;
        let (t0, tn) = (self.times[0], self.times[n]);
        let mut x = x;
        let mut wraps = 0.0;
        if let Some(tau) = self.period {
            let k = ((x - t0) / tau).floor();
            x -= k * tau;
            wraps = k;
            if x >= tn {
                x -= tau;
                wraps += 1.0;
            }
            if x < t0 {
                x += tau;
                wraps -= 1.0;
            }
        } else {
            x = x.clamp(t0, tn);
        }
        let j = self.segment_of(x);
        let off = x - self.times[j];
        let band = &self.bands[b];
        let (c, w, total) = (
            &band.cum[j * m..(j + 1) * m],
            &band.w[j * m..(j + 1) * m],
            &band.cum[n * m..(n + 1) * m],
        );
        for e in 0..m {
            out[e] = c[e] + w[e] * off + wraps * total[e];
        }
    }

    /// The segment `j < N` of `x`: the largest `j ≤ N − 1` with `t_j ≤ x`, else 0 (also for
    /// NaN), as a binary search over the times gives it. Found from the guess
    /// `(x − t_0)/h̄` (`h̄` the mean step) by a few steps either way, which is exact for
    /// uniform samples in `O(1)`; the binary search when the guess is further off.
    fn segment_of(&self, x: f64) -> usize {
        let n = self.segments();
        let times = &self.times;
        let guess = (x - times[0]) / (times[n] - times[0]) * n as f64;
        // `as` saturates (NaN → 0); clamp to a segment.
        let mut g = (guess as usize).min(n - 1);
        for _ in 0..4 {
            if g > 0 && !(times[g] <= x) {
                g -= 1;
            } else if g + 1 < n && times[g + 1] <= x {
                g += 1;
            } else {
                return g;
            }
        }
        match times.partition_point(|&t| t <= x) {
            0 => 0,
            k => (k - 1).min(n - 1),
        }
    }

    /// `∫_s^{s+T} w_e` of band `band` for every edge, into `out` (`tmp`: work space).
    fn integrals(&self, band: usize, s: f64, t: f64, tmp: &mut [f64], out: &mut [f64]) {
        self.cum_at(band, s + t, out);
        self.cum_at(band, s, tmp);
        for e in 0..self.m {
            out[e] = (out[e] - tmp[e]).max(0.0);
        }
    }

    /// Is `s` a window start for windows of length `t`?
    fn in_domain(&self, s: f64, t: f64) -> bool {
        self.period.is_some() || (s >= self.times[0] && s <= self.times[self.segments()] - t)
    }

    /// The breakpoint starts of window `t` (as `WindowProblem::candidates`, in floats).
    fn starts(&self, t: f64, out: &mut Vec<f64>) {
        out.clear();
        let n = self.segments();
        let times = &self.times;
        match self.period {
            Some(tau) => {
                let t0 = times[0];
                out.extend_from_slice(&times[..n]);
                for &ti in &times[..n] {
                    let x = ti - t;
                    out.push(x - ((x - t0) / tau).floor() * tau);
                }
            }
            None => {
                // Two ascending runs (the sample times, then the times less `t`) and two ends.
                let last = times[n] - t;
                out.extend(times[..=n].iter().copied().filter(|&ti| ti <= last));
                out.extend(
                    times[..=n]
                        .iter()
                        .map(|&ti| ti - t)
                        .filter(|&x| x >= times[0] && x <= last),
                );
                out.push(times[0]);
                out.push(last);
            }
        }
    }
}

/// One spanning tree, ready for float gramians.
struct TreeF {
    edges: Vec<usize>,
    /// A hash of `edges`: the tree's part of a [`ProbeKey`].
    id: u64,
    p: usize,
    /// The terms of `M = Σ_e w_e r_e r_eᵀ`'s lower triangle, edge by edge: for edge `e`,
    /// `terms[ends[e]..ends[e + 1]]` holds `(a·p + b, r_ae r_be)` for the nonzeros `a ≥ b`
    /// of `r_e` (rows ascending, then `b` ascending up to `a`).
    terms: Vec<(u32, f64)>,
    ends: Vec<usize>,
    /// `2 k λ_min(Λ)` and `k √p λ_max(Λ)`: `q = c1 μ₁ / (1 + c2 μ₂)²`.
    c1: f64,
    c2: f64,
    /// Periodic: `λ_min`, `λ_max` of the whole period's gramian `M_τ`.
    period_extremes: Option<(f64, f64)>,
}

impl TreeF {
    /// The float rate for `μ₁`, `μ₂` (monotone: up in `μ₁`, down in `μ₂` and `T`). Also
    /// used with bounds (`μ₁ = +∞`, `μ₂ = −∞` when nothing is known yet: then `q ≤ 1/2`).
    fn rate(&self, mu1: f64, mu2: f64, t: f64) -> f64 {
        let mu2 = mu2.max(0.0);
        if mu1.is_nan() || mu1 <= 0.0 || mu1 <= ZERO_REL * mu2 {
            return 0.0;
        }
        let d = 1.0 + self.c2 * mu2;
        let q = if mu1.is_finite() {
            (self.c1 * mu1 / (d * d)).min(0.5)
        } else {
            0.5
        };
        -(-q).ln_1p() / (2.0 * t)
    }

    /// A `μ₁*` with `rate(μ₁*, μ₂, t) ≤ floor` (the inverse of [`TreeF::rate`], checked and
    /// nudged down), or `−∞`: a start with `λ_min(M) < μ₁*` leaves the pair at most `floor`
    /// (`μ₁` only falls, `μ₂` only rises over the starts), so one Cholesky test of
    /// `M − μ₁*I` stands in for an eigenvalue computation.
    fn mu1_kill(&self, mu2: f64, t: f64, floor: f64) -> f64 {
        let mu2c = mu2.max(0.0);
        let q = -(-2.0 * t * floor).exp_m1();
        let d = 1.0 + self.c2 * mu2c;
        let mut x = (q * d * d / self.c1).max(ZERO_REL * mu2c);
        for _ in 0..4 {
            if !x.is_finite() {
                break;
            }
            if self.rate(x, mu2, t) <= floor {
                return x;
            }
            x *= 1.0 - 1e-12;
        }
        f64::NEG_INFINITY
    }

    /// A `μ₂*` with `rate(μ₁, μ₂*, t) ≤ floor` (checked and nudged up), or `+∞`: a start with
    /// `λ_max(M) > μ₂*` leaves the pair at most `floor`.
    fn mu2_kill(&self, mu1: f64, t: f64, floor: f64) -> f64 {
        if !mu1.is_finite() {
            return f64::INFINITY;
        }
        let q = -(-2.0 * t * floor).exp_m1();
        let zero = mu1 / ZERO_REL;
        let mut y = if q > 0.0 {
            ((self.c1 * mu1 / q).sqrt() - 1.0) / self.c2
        } else {
            zero
        };
        y = y.min(zero).max(0.0);
        for _ in 0..4 {
            if !y.is_finite() {
                break;
            }
            if self.rate(mu1, y, t) <= floor {
                return y;
            }
            y = y * (1.0 + 1e-12) + f64::MIN_POSITIVE;
        }
        f64::INFINITY
    }

    /// The lower triangle (row-major, `b ≤ a`) of `M = Σ_e w_e r_e r_eᵀ` into `m`; the upper
    /// triangle is left as it was (every reader takes the lower one).
    fn gramian(&self, w: &[f64], m: &mut [f64]) {
        let p = self.p;
        let m = &mut m[..p * p];
        m.iter_mut().for_each(|x| *x = 0.0);
        for (e, &we) in w.iter().enumerate().take(self.ends.len() - 1) {
            if we == 0.0 {
                continue;
            }
            // `s = ±1`, so `we · s` is exact: the same sums, in the same order, as
            // `we · r_ae · r_be` over the nonzeros of `r_e`.
            for &(k, s) in &self.terms[self.ends[e]..self.ends[e + 1]] {
                m[k as usize] += we * s;
            }
        }
    }
}

/// What one start did to the running extremes.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Pushed {
    /// Neither `μ₁` nor `μ₂` moved.
    Same,
    /// `μ₁` or `μ₂` moved (eigenvalues computed).
    Moved,
    /// The start leaves the pair at most the floor (one Cholesky test, no eigenvalues).
    Killed,
}

/// A floor for [`Extremes::push`]: the tree, the window at which the rate is taken and the
/// incumbent's rate.
#[derive(Clone, Copy)]
struct Kill<'t> {
    tree: &'t TreeF,
    t: f64,
    floor: f64,
}

/// Running `min λ_min` and `max λ_max` over gramians, with the starts attaining them.
struct Extremes {
    mu1: f64,
    mu2: f64,
    arg1: f64,
    arg2: f64,
}

impl Extremes {
    fn new() -> Self {
        Extremes {
            mu1: f64::INFINITY,
            mu2: f64::NEG_INFINITY,
            arg1: f64::NAN,
            arg2: f64::NAN,
        }
    }

    /// Takes `M(s)` into account (`λ_min` of `m_lo` for `μ₁` when `lo`, `λ_max` of `m_hi`
    /// for `μ₂` when `hi`; `same` when they are one matrix). With `kill`, a start that
    /// provably (in floats) leaves the rate at most the floor is reported as such before any
    /// eigenvalue is computed ([`TreeF::mu1_kill`], [`TreeF::mu2_kill`]).
    #[allow(clippy::too_many_arguments)]
    fn push(
        &mut self,
        m_lo: &[f64],
        m_hi: &[f64],
        same: bool,
        p: usize,
        s: f64,
        l: &mut [f64],
        lo: bool,
        hi: bool,
        kill: Option<Kill>,
    ) -> Pushed {
        let need_lo = lo && !shifted_pd(m_lo, p, self.mu1, false, l);
        if let (true, Some(k)) = (need_lo, kill) {
            let x = k.tree.mu1_kill(self.mu2, k.t, k.floor);
            if x.is_finite() && !shifted_pd(m_lo, p, x, false, l) {
                return Pushed::Killed;
            }
        }
        let need_hi = hi && !shifted_pd(m_hi, p, self.mu2, true, l);
        if let (true, Some(k)) = (need_hi, kill) {
            let y = k.tree.mu2_kill(self.mu1, k.t, k.floor);
            if y.is_finite() && !shifted_pd(m_hi, p, y, true, l) {
                return Pushed::Killed;
            }
        }
        if !(need_lo || need_hi) {
            return Pushed::Same;
        }
        // Only the extremes whose Cholesky test failed are computed (the gramians hold their
        // lower triangles, [`TreeF::gramian`]).
        let (a, b) = if same {
            float_extremes_lower(m_lo, p, need_lo, need_hi)
        } else {
            (
                float_extremes_lower(m_lo, p, need_lo, false).0,
                float_extremes_lower(m_hi, p, false, need_hi).1,
            )
        };
        let mut moved = false;
        if lo && a < self.mu1 {
            self.mu1 = a;
            self.arg1 = s;
            moved = true;
        }
        if hi && b > self.mu2 {
            self.mu2 = b;
            self.arg2 = s;
            moved = true;
        }
        if moved {
            Pushed::Moved
        } else {
            Pushed::Same
        }
    }
}

/// The incumbent: float rate and (tree index, window index).
#[derive(Clone, Copy, Debug)]
struct Best {
    rate: f64,
    at: Option<(usize, usize)>,
}

impl Best {
    fn none() -> Best {
        Best {
            rate: 0.0,
            at: None,
        }
    }
}

/// A branch-and-bound node: an upper bound on the rate of tree `tree` over windows `a..=b`.
struct Node {
    ub: f64,
    tree: usize,
    a: usize,
    b: usize,
}

impl PartialEq for Node {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o) == Ordering::Equal
    }
}
impl Eq for Node {}
impl PartialOrd for Node {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Node {
    fn cmp(&self, o: &Self) -> Ordering {
        // Highest bound first; ties: lower tree index, then earlier windows.
        self.ub
            .total_cmp(&o.ub)
            .then(o.tree.cmp(&self.tree))
            .then(o.a.cmp(&self.a))
    }
}

/// The search state. `sig` and `windows` are shared (read only), so a clone is a cheap fork
/// with its own work buffers and probes ([`Search::local_search`] evaluates swaps on forks in
/// parallel).
/// A probe: (tree id, start bits, window index, `λ_min` side).
type ProbeKey = (u64, u64, usize, bool);

/// What the float tests have shown of one probe's extreme eigenvalue `λ` ([`Search::probe`]):
/// `λ > lo` and `λ < hi` (a float Cholesky test passed or failed at that level), or `λ`
/// itself. Only steers the search (which the proof of the winner does not rely on); the same
/// answers as testing again, up to the float tests' rounding at their levels.
#[derive(Clone, Copy, Debug)]
struct Known {
    lo: f64,
    hi: f64,
    exact: Option<f64>,
}

impl Known {
    const NONE: Known = Known {
        lo: f64::NEG_INFINITY,
        hi: f64::INFINITY,
        exact: None,
    };

    /// Would the running value's test pass: `λ_min > level` (`min`), `λ_max < level`?
    fn clear_of(&self, level: f64, min: bool) -> bool {
        if min {
            self.lo >= level
        } else {
            self.hi <= level
        }
    }

    /// Is `λ` surely beyond `level`: `λ_min < level` (`min`), `λ_max > level`?
    fn beyond(&self, level: f64, min: bool) -> bool {
        if min {
            self.hi <= level
        } else {
            self.lo >= level
        }
    }
}

/// Most probes one search remembers ([`Probes`]); past it the table starts afresh. An entry
/// is 64 bytes (32 of key, 32 of knowledge), so a full table is about 9 MB with the hash
/// table's own overhead, once per search running (a batch of the local search judges up to
/// 16 neighbours at once). On tier2 this cap was as fast as one of 2²⁰.
const MAX_KNOWN_PROBES: usize = 1 << 16;

/// The probes' knowledge for one search; a fork starts with none (cloning it per neighbour
/// would cost more than it saves).
#[derive(Default)]
struct Probes(std::collections::HashMap<ProbeKey, Known>);

impl Clone for Probes {
    fn clone(&self) -> Self {
        Probes::default()
    }
}

impl Probes {
    fn get(&self, key: ProbeKey) -> Known {
        self.0.get(&key).copied().unwrap_or(Known::NONE)
    }

    fn entry(&mut self, key: ProbeKey) -> &mut Known {
        if self.0.len() >= MAX_KNOWN_PROBES {
            self.0.clear();
        }
        self.0.entry(key).or_insert(Known::NONE)
    }

    /// The test of side `min` at `level` passed (`pd`) or failed.
    fn learn(&mut self, key: ProbeKey, level: f64, min: bool, pd: bool) {
        let k = self.entry(key);
        // λ_min side: pass ⇒ λ > level, fail ⇒ λ ≤ level; λ_max side: pass ⇒ λ < level.
        match (min, pd) {
            (true, true) | (false, false) => k.lo = k.lo.max(level),
            (true, false) | (false, true) => k.hi = k.hi.min(level),
        }
    }

    fn exact(&mut self, key: ProbeKey, v: f64) {
        self.entry(key).exact = Some(v);
    }
}

#[derive(Clone)]
struct Search<'a> {
    net: &'a Network,
    sig: Arc<Flt>,
    /// Candidate windows, ascending.
    windows: Arc<Vec<f64>>,
    k: f64,
    fixed_probes: Vec<f64>,
    adaptive: Vec<f64>,
    next_adaptive: usize,
    /// The probe starts that last dismissed branch-and-bound nodes, most recent first (NaN:
    /// none yet), tried first by [`Search::range_bound`]: only the order of the probes, never
    /// the answer.
    killers: [f64; KILLERS],
    /// What the probes of [`Search::range_bound`] have shown of `λ_min(M(s, T_j))` and
    /// `λ_max(M(s, T_j))` ([`Probes`]; not carried into forks).
    probes: Probes,
    /// Probes added since the fork (replayed in order into the parent, [`Search::absorb`]),
    /// and the counters at the fork.
    added: Vec<f64>,
    forked_at: (usize, usize),
    scans: usize,
    /// Gramian evaluations so far, and the most allowed ([`MAX_LOCAL_EVALUATIONS`]; `None`:
    /// unbounded).
    evaluations: usize,
    budget: Option<usize>,
    // Work buffers.
    tmp: Vec<f64>,
    ints: Vec<f64>,
    /// Gramians of the lower (or only) and upper band.
    mat: Vec<f64>,
    mat_hi: Vec<f64>,
    chol: Vec<f64>,
    starts: Vec<f64>,
    cands: Vec<f64>,
}

impl<'a> Search<'a> {
    fn new(net: &'a Network) -> Search<'a> {
        let sig = Flt::new(net);
        let n = sig.segments();
        let times = &sig.times;
        let t0 = times[0];
        let mut windows: Vec<f64> = Vec::with_capacity(n + 1);
        let horizon_lo = (net.signals.end.enclosure - net.signals.times[0].enclosure).inf();
        for &tj in &times[1..] {
            let mut t = tj - t0;
            if sig.period.is_none() {
                // The window must provably fit the horizon.
                let mut tries = 0;
                while t > horizon_lo && tries < 8 {
                    t = next_down(t);
                    tries += 1;
                }
                if t > horizon_lo {
                    continue;
                }
            }
            if t > 0.0 && windows.last().is_none_or(|&l| t > l) {
                windows.push(t);
            }
        }
        if let Some(tau) = sig.period {
            windows.push(2.0 * tau);
        }
        let span = times[n] - t0;
        let fixed_probes = (0..FIXED_PROBES)
            .map(|i| t0 + span * i as f64 / FIXED_PROBES as f64)
            .collect();
        let p = net.graph.n().saturating_sub(1);
        let m = net.graph.m();
        Search {
            net,
            sig: Arc::new(sig),
            windows: Arc::new(windows),
            k: net.gain.nearest,
            fixed_probes,
            adaptive: Vec::with_capacity(ADAPTIVE_PROBES),
            next_adaptive: 0,
            killers: [f64::NAN; KILLERS],
            probes: Probes::default(),
            added: Vec::new(),
            forked_at: (0, 0),
            scans: 0,
            evaluations: 0,
            budget: None,
            tmp: vec![0.0; m],
            ints: vec![0.0; m],
            mat: vec![0.0; p * p],
            mat_hi: vec![0.0; p * p],
            chol: vec![0.0; p * p],
            starts: Vec::new(),
            cands: Vec::new(),
        }
    }

    fn tree(&mut self, edges: Vec<usize>) -> TreeF {
        let graph = &self.net.graph;
        let coords = TreeCoords::new(graph, &edges);
        let p = coords.p();
        let cols: Vec<Vec<(usize, f64)>> = (0..graph.m())
            .map(|e| {
                (0..p)
                    .filter(|&a| coords.r[a][e] != 0)
                    .map(|a| (a, coords.r[a][e] as f64))
                    .collect()
            })
            .collect();
        let le: Vec<f64> = coords.le.iter().flatten().map(|&x| x as f64).collect();
        let (lmin, lmax) = float_extremes(&le, p);
        let id = {
            use std::hash::{Hash, Hasher};
            let mut h = std::collections::hash_map::DefaultHasher::new();
            edges.hash(&mut h);
            h.finish()
        };
        let (mut terms, mut ends) = (Vec::new(), vec![0]);
        for col in &cols {
            // `col` is sorted by row: `b ≤ a` are the entries up to `a`'s own.
            for (i, &(a, sa)) in col.iter().enumerate() {
                for &(b, sb) in &col[..=i] {
                    terms.push(((a * p + b) as u32, sa * sb));
                }
            }
            ends.push(terms.len());
        }
        let mut t = TreeF {
            edges,
            id,
            p,
            terms,
            ends,
            c1: 2.0 * self.k * lmin,
            c2: self.k * (p as f64).sqrt() * lmax,
            period_extremes: None,
        };
        if self.sig.period.is_some() {
            t.gramian(self.sig.total(0), &mut self.mat);
            // One signal: both ends from one tridiagonal form (the same floats as apart).
            let (lo, hi) = if self.sig.banded() {
                let lo = float_extremes_lower(&self.mat, p, true, false).0;
                t.gramian(self.sig.total(1), &mut self.mat);
                (lo, float_extremes_lower(&self.mat, p, false, true).1)
            } else {
                float_extremes_lower(&self.mat, p, true, true)
            };
            t.period_extremes = Some((lo, hi));
        }
        t
    }

    /// Moves `s` to the front of the killers.
    fn note_killer(&mut self, s: f64) {
        let at = self
            .killers
            .iter()
            .position(|k| k.to_bits() == s.to_bits())
            .unwrap_or(KILLERS - 1);
        self.killers.copy_within(0..at, 1);
        self.killers[0] = s;
    }

    /// True when the work budget is spent.
    fn exhausted(&self) -> bool {
        self.budget.is_some_and(|b| self.evaluations >= b)
    }

    fn add_probe(&mut self, s: f64) {
        if !s.is_finite() || self.adaptive.contains(&s) || self.fixed_probes.contains(&s) {
            return;
        }
        self.added.push(s);
        if self.adaptive.len() < ADAPTIVE_PROBES {
            self.adaptive.push(s);
        } else {
            self.adaptive[self.next_adaptive] = s;
            self.next_adaptive = (self.next_adaptive + 1) % ADAPTIVE_PROBES;
        }
    }

    /// Gramians of `tree` for the window `[s, s + t]` into `self.mat` (lower band or nominal)
    /// and, when banded and `upper`, `self.mat_hi` (upper band).
    fn gramian_at(&mut self, tree: &TreeF, s: f64, t: f64, lower: bool, upper: bool) {
        self.evaluations += 1;
        if lower || !self.sig.banded() {
            self.sig.integrals(0, s, t, &mut self.tmp, &mut self.ints);
            tree.gramian(&self.ints, &mut self.mat);
        }
        if upper && self.sig.banded() {
            self.sig.integrals(1, s, t, &mut self.tmp, &mut self.ints);
            tree.gramian(&self.ints, &mut self.mat_hi);
        }
    }

    /// Takes the gramians just computed into `ex`.
    fn push(
        &mut self,
        ex: &mut Extremes,
        p: usize,
        s: f64,
        lo: bool,
        hi: bool,
        kill: Kill,
    ) -> Pushed {
        let same = !self.sig.banded();
        let m_hi = if same { &self.mat } else { &self.mat_hi };
        ex.push(
            &self.mat,
            m_hi,
            same,
            p,
            s,
            &mut self.chol,
            lo,
            hi,
            Some(kill),
        )
    }

    /// One probe of [`Search::range_bound`]: `λ_min(M(s, T_j))` taken into `ex.mu1` (`lo`) or
    /// `λ_max(M(s, T_j))` into `ex.mu2`, as [`Extremes::push`] takes them (the running value's
    /// Cholesky test, then the kill level's, then the eigenvalue), but answered from what
    /// earlier probes of the same tree, start and window showed when that decides it
    /// ([`Probes`]): neighbouring nodes share their end windows, so about half the probes of a
    /// search repeat one (measured on tier2: 297 314 distinct of 563 135).
    fn probe(
        &mut self,
        tree: &TreeF,
        ex: &mut Extremes,
        s: f64,
        j: usize,
        lo: bool,
        kill: Kill,
    ) -> Pushed {
        let key = (tree.id, s.to_bits(), j, lo);
        let (level, kill_at) = if lo {
            (ex.mu1, kill.tree.mu1_kill(ex.mu2, kill.t, kill.floor))
        } else {
            (ex.mu2, kill.tree.mu2_kill(ex.mu1, kill.t, kill.floor))
        };
        let k = self.probes.get(key);
        let known = match k.exact {
            Some(v) => Some(v),
            None if k.clear_of(level, lo) => return Pushed::Same,
            None if kill_at.is_finite() && k.beyond(kill_at, lo) => return Pushed::Killed,
            None => None,
        };
        let v = match known {
            Some(v) => v,
            None => {
                let t = self.windows[j];
                self.gramian_at(tree, s, t, lo, !lo);
                let same = !self.sig.banded();
                let m = if lo || same { &self.mat } else { &self.mat_hi };
                let p = tree.p;
                if shifted_pd(m, p, level, !lo, &mut self.chol) {
                    self.probes.learn(key, level, lo, true);
                    return Pushed::Same;
                }
                self.probes.learn(key, level, lo, false);
                if kill_at.is_finite() {
                    let pd = shifted_pd(m, p, kill_at, !lo, &mut self.chol);
                    self.probes.learn(key, kill_at, lo, pd);
                    if !pd {
                        return Pushed::Killed;
                    }
                }
                let (a, b) = float_extremes_lower(m, p, lo, !lo);
                let v = if lo { a } else { b };
                self.probes.exact(key, v);
                v
            }
        };
        // The decisions of `Extremes::push` for a known eigenvalue.
        let (beyond_level, beyond_kill) = if lo {
            (v < level, v < kill_at)
        } else {
            (v > level, v > kill_at)
        };
        if !beyond_level {
            Pushed::Same
        } else if kill_at.is_finite() && beyond_kill {
            Pushed::Killed
        } else {
            if lo {
                ex.mu1 = v;
                ex.arg1 = s;
            } else {
                ex.mu2 = v;
                ex.arg2 = s;
            }
            Pushed::Moved
        }
    }

    /// Upper bound on the float rate of `tree` for every window `a..=b` (module doc); stops
    /// early once it is at most `floor`.
    fn range_bound(&mut self, tree: &TreeF, a: usize, b: usize, floor: f64) -> f64 {
        let (ta, tb) = (self.windows[a], self.windows[b]);
        let mut ex = Extremes::new();
        if let (Some(tau), Some((lo, hi))) = (self.sig.period, tree.period_extremes) {
            ex.mu1 = tb / tau * lo;
            ex.mu2 = ta / tau * hi;
        }
        if tree.rate(ex.mu1, ex.mu2, ta) <= floor {
            return tree.rate(ex.mu1, ex.mu2, ta);
        }
        // The probe that last dismissed a node first (neighbouring nodes and trees are often
        // dismissed by the same start), then the others in order.
        let killers = self.killers;
        let is_killer = |s: f64| killers.iter().any(|k| k.to_bits() == s.to_bits());
        let probes: Vec<f64> = killers
            .iter()
            .copied()
            .filter(|k| !k.is_nan())
            .chain(
                self.adaptive
                    .iter()
                    .chain(&self.fixed_probes)
                    .copied()
                    .filter(|&s| !is_killer(s)),
            )
            .collect();
        let kill = Kill { tree, t: ta, floor };
        // A node of three or more windows is halved unless dismissed, and its bound only
        // orders the heap: past the first few probes the rest of the list rarely dismisses
        // it, so it is split instead (the bound from the probes taken is still a bound).
        let cap = if b - a >= 2 { WIDE_PROBES } else { usize::MAX };
        for s in probes.into_iter().take(cap) {
            if !self.sig.in_domain(s, tb) {
                continue;
            }
            let moved1 = self.probe(tree, &mut ex, s, b, true, kill);
            if moved1 == Pushed::Killed {
                self.note_killer(s);
                return floor;
            }
            let moved2 = self.probe(tree, &mut ex, s, a, false, kill);
            if moved2 == Pushed::Killed {
                self.note_killer(s);
                return floor;
            }
            if (moved1 == Pushed::Moved || moved2 == Pushed::Moved)
                && tree.rate(ex.mu1, ex.mu2, ta) <= floor
            {
                self.note_killer(s);
                break;
            }
        }
        tree.rate(ex.mu1, ex.mu2, ta)
    }

    /// Float rate of (tree, window `j`) over every breakpoint start, or `None` as soon as it
    /// is provably (in floats) at most `floor`.
    ///
    /// The probes are taken one by one; the breakpoint starts, sorted, by blocks
    /// ([`Search::block_clear`]): one test for a block whose every start surely leaves `μ₁`
    /// and `μ₂` where they are, halved when that test fails, down to single starts, and
    /// doubled after one that passes ([`BLOCK_FIRST`]).
    fn scan(&mut self, tree: &TreeF, j: usize, floor: f64) -> Option<f64> {
        self.scans += 1;
        let t = self.windows[j];
        let p = tree.p;
        let mut probes = std::mem::take(&mut self.starts);
        probes.clear();
        probes.extend(
            self.adaptive
                .iter()
                .chain(&self.fixed_probes)
                .copied()
                .filter(|&s| self.sig.in_domain(s, t)),
        );
        let mut cands = std::mem::take(&mut self.cands);
        self.sig.starts(t, &mut cands);
        // A few sorted runs (`Flt::starts`): the stable sort merges runs in linear time; equal
        // keys under `total_cmp` are equal bits, so any sort gives these floats in this order.
        cands.sort_by(f64::total_cmp);
        cands.dedup();
        let mut ex = Extremes::new();
        let kill = Kill { tree, t, floor };
        // `Some(killer)` when the pair is dismissed (`killer`: a breakpoint start, kept as a
        // probe since it likely dismisses its neighbours' pairs too).
        let mut aborted: Option<Option<f64>> = None;
        let single = |me: &mut Self, ex: &mut Extremes, s: f64| -> bool {
            me.gramian_at(tree, s, t, true, true);
            let pushed = me.push(ex, p, s, true, true, kill);
            pushed == Pushed::Killed
                || (pushed == Pushed::Moved && tree.rate(ex.mu1, ex.mu2, t) <= floor)
        };
        for &s in &probes {
            if single(self, &mut ex, s) {
                aborted = Some(None);
                break;
            }
        }
        if aborted.is_none() {
            // Blocks from left to right, of `len` starts (within `BLOCK_SPAN · t`): doubled
            // after a block clears, halved (same left end) when it does not, down to single
            // starts.
            let mut a = 0;
            let mut len = BLOCK_FIRST;
            while a < cands.len() {
                let mut b = a + 1;
                while b < cands.len() && b - a < len && cands[b] - cands[a] <= BLOCK_SPAN * t {
                    b += 1;
                }
                if b - a == 1 {
                    if single(self, &mut ex, cands[a]) {
                        aborted = Some(Some(cands[a]));
                        break;
                    }
                    a += 1;
                    len = len.max(2);
                } else if self.block_clear(tree, &cands[a..b], t, &ex) {
                    a = b;
                    len = (2 * len).min(BLOCK_STARTS);
                } else {
                    len = (b - a) / 2;
                }
            }
        }
        self.starts = probes;
        self.cands = cands;
        if let Some(killer) = aborted {
            if let Some(s) = killer {
                self.add_probe(s);
            }
            return None;
        }
        self.add_probe(ex.arg1);
        self.add_probe(ex.arg2);
        Some(tree.rate(ex.mu1, ex.mu2, t))
    }

    /// True when no start `s` of the sorted block `starts` can move the running extremes (in
    /// floats): the window `[s, s + t]` contains the intersection `[s_last, s_first + t]`
    /// and lies in the union `[s_first, s_last + t]`, and `∫w ≥ 0`, so
    /// `M_∩ ⪯ M(s) ⪯ M_∪` (Loewner order); `M_∩ − μ₁I ≻ 0` and `μ₂I − M_∪ ≻ 0` then hold
    /// `λ_min(M(s)) > μ₁` and `λ_max(M(s)) < μ₂` for the whole block. (With bands, `μ₁` is
    /// taken from the lower and `μ₂` from the upper signal, as for single starts.)
    fn block_clear(&mut self, tree: &TreeF, starts: &[f64], t: f64, ex: &Extremes) -> bool {
        let (first, last) = (starts[0], starts[starts.len() - 1]);
        let span = last - first;
        if !(span < t) || !ex.mu1.is_finite() || !ex.mu2.is_finite() {
            return false;
        }
        let p = tree.p;
        self.evaluations += 1;
        self.sig
            .integrals(0, last, t - span, &mut self.tmp, &mut self.ints);
        tree.gramian(&self.ints, &mut self.mat);
        if !shifted_pd(&self.mat, p, ex.mu1, false, &mut self.chol) {
            return false;
        }
        let top = self.sig.bands.len() - 1;
        self.sig
            .integrals(top, first, t + span, &mut self.tmp, &mut self.ints);
        tree.gramian(&self.ints, &mut self.mat);
        shifted_pd(&self.mat, p, ex.mu2, true, &mut self.chol)
    }

    /// Best-first branch and bound over `trees × windows`, starting from `incumbent`.
    fn branch_and_bound(
        &mut self,
        trees: &[TreeF],
        mut best: Best,
        excluded: &HashSet<(usize, usize)>,
    ) -> Best {
        let w = self.windows.len();
        let mut heap = BinaryHeap::new();
        for (ti, tree) in trees.iter().enumerate() {
            let ub = self.range_bound(tree, 0, w - 1, best.rate);
            if ub > best.rate {
                heap.push(Node {
                    ub,
                    tree: ti,
                    a: 0,
                    b: w - 1,
                });
            }
        }
        while let Some(node) = heap.pop() {
            if node.ub <= best.rate || (best.at.is_some() && self.exhausted()) {
                break;
            }
            let tree = &trees[node.tree];
            if node.b - node.a < 2 {
                for j in node.a..=node.b {
                    if excluded.contains(&(node.tree, j)) {
                        continue;
                    }
                    if let Some(r) = self.scan(tree, j, best.rate) {
                        if r > best.rate {
                            best = Best {
                                rate: r,
                                at: Some((node.tree, j)),
                            };
                        }
                    }
                }
                continue;
            }
            let mid = node.a + (node.b - node.a) / 2;
            for (a, b) in [(node.a, mid), (mid + 1, node.b)] {
                let ub = self.range_bound(tree, a, b, best.rate).min(node.ub);
                if ub > best.rate {
                    heap.push(Node {
                        ub,
                        tree: node.tree,
                        a,
                        b,
                    });
                }
            }
        }
        best
    }

    /// A fork for one evaluation of a batch: the same probes, counters and budget, its own
    /// buffers and an empty log of added probes.
    fn fork(&self) -> Search<'a> {
        let mut f = self.clone();
        f.added.clear();
        f.forked_at = (self.evaluations, self.scans);
        f
    }

    /// Takes in what `fork` did: its added probes, in order, and its counters.
    fn absorb(&mut self, fork: &Search<'a>) {
        for &s in &fork.added {
            self.add_probe(s);
        }
        self.killers = fork.killers;
        self.evaluations += fork.evaluations - fork.forked_at.0;
        self.scans += fork.scans - fork.forked_at.1;
    }

    /// One neighbour of the local search against the incumbent `best`: at the incumbent's
    /// window `window` (quick pass: the neighbour's fully scanned pair at that window when it
    /// beats `best`) or over all windows (full pass, `None`: the neighbour's optimised
    /// incumbent when it beats `best`). Returns that incumbent, and whether the branch and
    /// bound over all windows ran (the neighbour then counts as fully judged).
    fn judge(&mut self, tf: &TreeF, window: Option<usize>, best: Best) -> (Option<Best>, bool) {
        let none = HashSet::new();
        if let Some(j) = window {
            let floor = best.rate;
            let r = if self.range_bound(tf, j, j, floor) > floor {
                self.scan(tf, j, floor)
            } else {
                None
            };
            let better = r.filter(|&r| r > floor).map(|rate| Best {
                rate,
                at: Some((0, j)),
            });
            return (better, false);
        }
        let start = Best {
            rate: best.rate,
            at: None,
        };
        let b = self.branch_and_bound(std::slice::from_ref(tf), start, &none);
        let better = (b.at.is_some() && b.rate > best.rate).then_some(b);
        (better, true)
    }

    /// Local search from `start`: accept the first edge swap whose tree beats the incumbent,
    /// until no swap does. Two kinds of pass over the swaps: a *quick* pass judges a
    /// neighbour at the incumbent's window only (one bound, at most one scan), and an
    /// improvement it finds is accepted at that window (a fully scanned pair); once a quick
    /// pass finds nothing, the current tree's window is optimised (its branch and bound over
    /// all windows), and if that moves the incumbent the quick passes resume at the new
    /// window; otherwise a *full* pass runs each neighbour's branch and bound over all
    /// windows, whose improvement is accepted with its windows optimised. The search ends
    /// after a full pass without improvement, so the answer is a local optimum over all
    /// windows (unless a cap or the work budget stopped it). Optimising the windows only
    /// when the quick passes stall, not after every accepted swap, halved the search on
    /// tier2 (same answer). A tree is judged at most once per kind of pass (the
    /// incumbent only rises). Returns the final tree, the number of distinct trees examined,
    /// and the final tree's incumbent (tree index 0).
    ///
    /// The neighbours are judged in batches (2, 4, … up to [`LOCAL_BATCH`] within a pass) on
    /// forks of the search, in parallel, all against the same incumbent and probes; the results are then taken in
    /// swap order up to the first improvement (the rest of the batch is discarded, counters
    /// and probes included), so the answer does not depend on the number of threads.
    fn local_search(&mut self, start: Vec<usize>) -> (TreeF, usize, Best) {
        let none = HashSet::new();
        let mut cur = self.tree(start);
        let mut best = self.branch_and_bound(std::slice::from_ref(&cur), Best::none(), &none);
        let mut visited: HashSet<Vec<usize>> = HashSet::new();
        let mut quick_seen: HashSet<Vec<usize>> = HashSet::new();
        let mut full_seen: HashSet<Vec<usize>> = HashSet::new();
        visited.insert(cur.edges.clone());
        full_seen.insert(cur.edges.clone());
        let net = self.net;
        let graph = &net.graph;
        let mut moves = 0;
        let mut quick = true;
        'outer: while moves < MAX_LOCAL_MOVES && visited.len() < MAX_LOCAL_TREES {
            if self.exhausted() {
                break;
            }
            let window = match best.at {
                Some((_, j)) if quick => Some(j),
                _ => None,
            };
            // This pass's neighbours, in swap order, each once, not judged before.
            let in_tree: Vec<bool> = (0..graph.m()).map(|e| cur.edges.contains(&e)).collect();
            let mut pass: Vec<Vec<usize>> = Vec::new();
            let mut listed: HashSet<Vec<usize>> = HashSet::new();
            let paths = TreePaths::new(graph, &cur.edges);
            for f in (0..graph.m()).filter(|&f| !in_tree[f]) {
                let path = paths.path(graph.edges[f].head, graph.edges[f].tail);
                for e in path.into_iter().map(|(a, _)| cur.edges[a]) {
                    let mut cand: Vec<usize> = cur
                        .edges
                        .iter()
                        .copied()
                        .filter(|&x| x != e)
                        .chain([f])
                        .collect();
                    cand.sort_unstable();
                    let seen = if window.is_some() {
                        &quick_seen
                    } else {
                        &full_seen
                    };
                    if !seen.contains(&cand) && listed.insert(cand.clone()) {
                        pass.push(cand);
                    }
                }
            }
            // Batches grow from 2 to LOCAL_BATCH while no improvement turns up: little is
            // discarded right after a move, when improvements come quickly.
            let mut size = 2;
            let mut at = 0;
            while at < pass.len() {
                let batch = &pass[at..(at + size).min(pass.len())];
                at += batch.len();
                size = (2 * size).min(LOCAL_BATCH);
                let base = &*self;
                let judged: Vec<(TreeF, Option<Best>, bool, Search<'a>)> = batch
                    .par_iter()
                    .map(|cand| {
                        let mut fork = base.fork();
                        let tf = fork.tree(cand.clone());
                        let (better, full) = fork.judge(&tf, window, best);
                        (tf, better, full, fork)
                    })
                    .collect();
                for (tf, better, full, fork) in judged {
                    let seen = if window.is_some() {
                        &mut quick_seen
                    } else {
                        &mut full_seen
                    };
                    seen.insert(tf.edges.clone());
                    visited.insert(tf.edges.clone());
                    if full {
                        full_seen.insert(tf.edges.clone());
                    }
                    self.absorb(&fork);
                    if let Some(b) = better {
                        best = b;
                        cur = tf;
                        moves += 1;
                        quick = true;
                        continue 'outer;
                    }
                    if visited.len() >= MAX_LOCAL_TREES || self.exhausted() {
                        break 'outer;
                    }
                }
            }
            if window.is_some() {
                // No neighbour beats the incumbent at its window: the window of the current
                // tree is optimised first (its pair may be improved there alone); if that
                // moves it, the quick passes resume at the new window.
                let tuned = self.branch_and_bound(std::slice::from_ref(&cur), best, &none);
                full_seen.insert(cur.edges.clone());
                if tuned.at.is_some() && tuned.rate > best.rate {
                    best = tuned;
                    continue;
                }
                quick = false;
                continue;
            }
            break;
        }
        (cur, visited.len(), best)
    }
}

/// Most neighbours judged together (in parallel) by the local search. The batch sizes
/// depend only on the search's own history, never on the number of threads.
const LOCAL_BATCH: usize = 16;

/// Blocks of [`Search::scan`]: the first has [`BLOCK_FIRST`] starts; each that clears
/// doubles the next, up to [`BLOCK_STARTS`] starts spanning at most `BLOCK_SPAN · t` (the
/// intersection window of a wider block loses too much of the gramian to clear anything
/// near the extremes), and one that does not is halved. Where the extremes are far, blocks
/// grow; near them they shrink to single starts. On tier2 this takes 10 % fewer gramian
/// evaluations than fixed blocks of at most 64 starts within `t/16` halved recursively
/// (218 219 → 196 463), the certificate byte-identical.
const BLOCK_FIRST: usize = 8;
const BLOCK_STARTS: usize = 128;
const BLOCK_SPAN: f64 = 1.0 / 8.0;

#[cfg(test)]
mod tests {
    use super::*;

    /// `segment_of` is the binary search it replaces, on uniform and irregular sample times,
    /// at the times themselves, between them, outside the horizon and at NaN.
    #[test]
    fn segment_of_is_the_binary_search() {
        let uniform: Vec<f64> = (0..=200).map(|i| i as f64 * 0.01).collect();
        let irregular: Vec<f64> = (0..=200).map(|i| (i as f64 / 20.0).powi(3)).collect();
        for times in [uniform, irregular] {
            let n = times.len() - 1;
            let sig = Flt {
                times: times.clone(),
                bands: Vec::new(),
                m: 0,
                period: None,
            };
            let mut xs: Vec<f64> = times.clone();
            xs.extend(times.windows(2).map(|w| 0.5 * (w[0] + w[1])));
            xs.extend(times.iter().map(|t| t.next_down()));
            xs.extend([
                -1.0,
                times[n] + 1.0,
                f64::NAN,
                f64::INFINITY,
                f64::NEG_INFINITY,
            ]);
            for x in xs {
                let want = match times.partition_point(|&t| t <= x) {
                    0 => 0,
                    k => (k - 1).min(n - 1),
                };
                assert_eq!(sig.segment_of(x), want, "x = {x}");
            }
        }
    }
}
