//! Persistence-of-excitation constants over *all* real window starts, proved.
//!
//! `M(t₀) = ∫_{t₀}^{t₀+T} R W(s) Rᵀ ds = Σ_e (∫ w_e) r_e r_eᵀ`. With held samples `M` is affine
//! in `t₀` between breakpoints (`t₀` or `t₀ + T` a sample time, modulo the period), `λ_min` is
//! concave and `λ_max` convex on each piece, so `inf λ_min` and `sup λ_max` are attained at
//! breakpoints. Sample times are enclosures, so each breakpoint is an interval `S` and the
//! gramian is enclosed for every `t₀ ∈ S` ([`CumulativeIntegrals::window_integral`]). A
//! lower bound proved at every candidate interval is therefore a lower bound on `μ₁`; every
//! true breakpoint lies in some candidate.

use inari::Interval;

use crate::model::TreeCoords;

use std::ops::Range;
use std::sync::atomic::{AtomicUsize, Ordering as AtomicOrdering};

use rayon::prelude::*;

use super::cholesky::{prove_pd_shifted, prove_positive_definite, PdFailure};
use super::eigen::{extreme_vector, rayleigh, VectorSolver};
use super::matrix::IMatrix;
use super::scalar::{point, sub_dir};
use super::window::CumulativeIntegrals;

/// The window-start domain: all reals for periodic signals, `[t_0, t_N − T]` otherwise.
#[derive(Clone, Debug)]
pub struct WindowProblem<'a> {
    pub cum: &'a CumulativeIntegrals,
    pub coords: &'a TreeCoords,
    /// Window length `T`, enclosed.
    pub window: Interval,
}

impl WindowProblem<'_> {
    fn periodic(&self) -> bool {
        self.cum.period.is_some()
    }

    /// Candidate window-start intervals covering every breakpoint in the domain (and, for
    /// finite horizons, both ends of the domain).
    pub fn candidates(&self) -> Vec<Interval> {
        let times = &self.cum.times;
        let n = self.cum.segments();
        let mut out = Vec::with_capacity(2 * n + 2);
        if self.periodic() {
            for t in &times[..n] {
                out.push(*t);
                out.push(*t - self.window);
            }
        } else {
            let last = times[n] - self.window; // t_N − T, the domain's right end
            for t in &times[..=n] {
                if t.inf() <= last.sup() {
                    out.push(*t);
                }
                let s = *t - self.window;
                if s.sup() >= times[0].inf() && s.inf() <= last.sup() {
                    out.push(s);
                }
            }
            out.push(times[0]);
            out.push(last);
        }
        out
    }

    /// Integrals `∫ w_e` over the window, for every start in `s` (enclosed).
    pub fn integrals(&self, s: Interval) -> Vec<Interval> {
        let mut w = vec![point(0.0); self.cum.edges];
        self.cum.window_integral(s, self.window, &mut w);
        w
    }

    /// The gramian `Σ_e (∫ w_e) r_e r_eᵀ` enclosed for every start in `s`.
    pub fn gramian(&self, s: Interval) -> IMatrix {
        gramian_of(self.coords, &self.integrals(s))
    }

    /// The gramians at the lower and at the upper ends of the integrals, for every start in
    /// `s`: `M_lo ⪯ M(t₀) ⪯ M_hi` in the Loewner order for every true `t₀ ∈ s` and every
    /// signal in the band, because `M(ω) = Σ_e ω_e r_e r_eᵀ` is monotone in each `ω_e ≥ 0`
    /// (each term is positive semidefinite). So `λ_min(M(t₀)) ≥ λ_min(M_lo)` and
    /// `λ_max(M(t₀)) ≤ λ_max(M_hi)` — much tighter than treating the entries of `M`
    /// independently when the band is wide.
    pub fn gramian_ends(&self, s: Interval) -> (IMatrix, IMatrix) {
        let w = self.integrals(s);
        let end = |x: f64| {
            if x.is_finite() {
                point(x)
            } else {
                Interval::ENTIRE // an unbounded enclosure proves nothing, and says so
            }
        };
        let lo: Vec<Interval> = w.iter().map(|x| end(x.inf())).collect();
        let hi: Vec<Interval> = w.iter().map(|x| end(x.sup())).collect();
        (gramian_of(self.coords, &lo), gramian_of(self.coords, &hi))
    }

    /// Is the float `s` provably a window start in the domain?
    pub fn start_in_domain(&self, s: f64) -> bool {
        if self.periodic() {
            return s.is_finite();
        }
        let times = &self.cum.times;
        let last = times[times.len() - 1] - self.window;
        s >= times[0].sup() && s <= last.inf()
    }
}

/// `Σ_e w_e r_e r_eᵀ` for tree coordinates and enclosed integrals (enclosed).
pub fn gramian_of(coords: &TreeCoords, w: &[Interval]) -> IMatrix {
    let p = coords.p();
    let mut m = IMatrix::zeros(p, p);
    for (e, &we) in w.iter().enumerate() {
        for a in 0..p {
            let ra = coords.r[a][e];
            if ra == 0 {
                continue;
            }
            for b in 0..p {
                let rb = coords.r[b][e];
                if rb != 0 {
                    m[(a, b)] = m[(a, b)] + point((ra * rb) as f64) * we;
                }
            }
        }
    }
    m
}

/// Which window an integral over a set `S` of starts is taken on: the intersection
/// `[S.sup, S.inf + T.inf]` of all windows `[t₀, t₀ + T]` with `t₀ ∈ S` ([`Span::Inner`]: a
/// lower bound on each of their integrals, since weights are `≥ 0`), or their union
/// `[S.inf, S.sup + T.sup]` ([`Span::Outer`]: an upper bound).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Span {
    Inner,
    Outer,
}

/// `[x, x]` for a finite `x`, the whole line otherwise.
fn fp(x: f64) -> Interval {
    if x.is_finite() {
        point(x)
    } else {
        Interval::ENTIRE
    }
}

/// The integrals of the band's lower (`upper = false`) or upper signal over the window `span`
/// of the starts `s`, one float per edge into `out`: for [`Span::Inner`]
/// `Cum(S.inf + T.inf) − Cum(S.sup)` rounded down and clamped at `≥ 0` (an empty intersection
/// gives 0), for [`Span::Outer`] `Cum(S.sup + T.sup) − Cum(S.inf)` rounded up (`+∞` when
/// unbounded), each from the two ends of `Cum` it needs
/// ([`CumulativeIntegrals::cum_bound`](crate::rigor::window::CumulativeIntegrals::cum_bound),
/// the ends of [`CumulativeIntegrals::cum_at`](crate::rigor::window::CumulativeIntegrals::cum_at)'s
/// enclosure up to a few ulps outward) — `Cum` is non-decreasing (periodic signals included:
/// `Cum(x + τ) = Cum(x) + C_N`), so the true integral of every signal between the two band
/// signals over every window `[t₀, t₀ + T]`, `t₀ ∈ S`, `T ∈ T_iv`, is at least the first and at
/// most the second. The difference is rounded exactly in the direction asked ([`sub_dir`]).
fn window_ends(
    cover: &PeCover<'_>,
    s: Interval,
    upper: bool,
    span: Span,
    cum: &mut [Vec<f64>; 2],
    out: &mut Vec<f64>,
) {
    let pb = cover.pb;
    let m = pb.cum.edges;
    let t = pb.window;
    let [a, b] = cum;
    a.resize(m, 0.0);
    b.resize(m, 0.0);
    out.clear();
    match span {
        Span::Inner => {
            let end = fp(s.inf()) + fp(t.inf());
            pb.cum.cum_bound(upper, end.inf(), false, a);
            pb.cum.cum_bound(upper, s.sup(), true, b);
            out.extend(a.iter().zip(b.iter()).map(|(&x, &y)| {
                let lo = sub_dir(x, y, false).max(0.0);
                if lo.is_finite() {
                    lo
                } else {
                    0.0
                }
            }));
        }
        Span::Outer => {
            let end = fp(s.sup()) + fp(t.sup());
            pb.cum.cum_bound(upper, end.sup(), true, a);
            pb.cum.cum_bound(upper, s.inf(), false, b);
            out.extend(a.iter().zip(b.iter()).map(|(&x, &y)| {
                let hi = sub_dir(x, y, true).max(0.0);
                if hi.is_finite() {
                    hi
                } else {
                    f64::INFINITY
                }
            }));
        }
    }
    // Both bounds hold for every start: keep the better one.
    if let Some(p) = &cover.periods {
        let side = usize::from(upper);
        match span {
            Span::Inner => out
                .iter_mut()
                .zip(&p.lo[side])
                .for_each(|(o, &l)| *o = o.max(l)),
            Span::Outer => out
                .iter_mut()
                .zip(&p.hi[side])
                .for_each(|(o, &h)| *o = o.min(h)),
        }
    }
}

/// Bounds on the window integrals that hold for *every* start, for periodic signals and a
/// window near a whole number `k ≥ 1` of periods. With the true period `τ = t_N − t_0`,
/// `Cum(x + τ) = Cum(x) + C_N`, so for every real `t₀` and true `T`
/// `∫_{t₀}^{t₀+T} w = k C_N + σ` with `σ = ∫_{t₀+kτ}^{t₀+T} w` (signed), and `0 ≤ w ≤ W`
/// gives `−W (kτ − T)⁺ ≤ σ ≤ W (T − kτ)⁺`. Hence, per edge and side of the band,
/// `lo = inf(k C_N) − W·sup((kτ − T)⁺)` and `hi = sup(k C_N) + W·sup((T − kτ)⁺)`, in interval
/// arithmetic over the enclosures of `C_N`, `τ`, `T` (rounded outward). [`window_ends`] takes
/// the larger lower and the smaller upper bound: over a block of starts the span bounds lose
/// the mass of the weights over the block, these lose only `W|T − kτ|`, so when the window is
/// (within rounding) a whole number of periods one test covers every start. The paper's
/// example is such a case: its window is its period, and every window has the same gramian.
#[derive(Clone, Debug)]
pub struct PeriodEnds {
    /// `lo[side][e]`, `hi[side][e]` (`side` 0 the band's lower signal, 1 its upper one).
    lo: [Vec<f64>; 2],
    hi: [Vec<f64>; 2],
}

impl PeriodEnds {
    /// The bounds for `pb`, or `None` unless the signals are periodic and `T` is nearest a
    /// multiple `k ≥ 1` of the period (other `k` would only give bounds the spans beat).
    pub fn new(pb: &WindowProblem<'_>) -> Option<PeriodEnds> {
        let cum = pb.cum;
        let tau = cum.period?;
        let k = (pb.window.mid() / tau.mid()).round();
        if !(k >= 1.0 && k <= (1u64 << 40) as f64) {
            return None;
        }
        let d = point(k) * tau - pb.window; // kτ − T
        let short = d.sup().max(0.0); // ≥ (kτ − T)⁺
        let long = (-d).sup().max(0.0); // ≥ (T − kτ)⁺
        let w = point(cum.w_max);
        let n = cum.segments();
        let (mut lo, mut hi) = ([Vec::new(), Vec::new()], [Vec::new(), Vec::new()]);
        for side in 0..2 {
            for e in 0..cum.edges {
                let kc = point(k) * cum.cum_sample(side == 1, n, e);
                let l = (kc - w * point(short)).inf();
                let h = (kc + w * point(long)).sup();
                lo[side].push(if l.is_finite() { l.max(0.0) } else { 0.0 });
                hi[side].push(if h.is_finite() { h } else { f64::INFINITY });
            }
        }
        Some(PeriodEnds { lo, hi })
    }
}

/// Why a PE claim was refused: the window start where the proof failed.
#[derive(Clone, Debug, PartialEq)]
pub struct PeRefusal {
    pub start: Interval,
    pub reason: String,
}

/// Proves `μ₁ ≥ a`: `M(t₀) − aI ≻ 0` for every true window start, by covering the candidates
/// with blocks ([`PeCover`]; for `a ≤ 0`: `M ⪰ 0` always holds, since `M = R diag(∫w) Rᵀ` with
/// `∫w ≥ 0`).
pub fn prove_mu1_at_least(pb: &WindowProblem<'_>, a: f64) -> Result<(), PeRefusal> {
    if a <= 0.0 {
        return Ok(());
    }
    PeCover::new(pb).prove_mu1_at_least(a)
}

/// Proves `μ₂ ≤ b`: `bI − M(t₀) ≻ 0` for every true window start (as [`prove_mu1_at_least`]).
pub fn prove_mu2_at_most(pb: &WindowProblem<'_>, b: f64) -> Result<(), PeRefusal> {
    PeCover::new(pb).prove_mu2_at_most(b)
}

/// Candidates per block of [`PeCover`]'s proofs and of the float scans below the top level:
/// fixed, so that the blocks, their splits and every result are the same on any thread
/// count.
pub const COVER_BLOCK: usize = 128;

/// Blocks of [`COVER_BLOCK`] per top-level block: a top-level block is tested once as a
/// whole, and only when that fails block by block (then halved as before). Where the margin
/// allows (most of a long signal) one test covers `8 × 128` candidates instead of eight; where
/// it does not, the cost is one test more per eight.
pub const COVER_GROUP: usize = 8;

/// Reused space of one task: cumulative integrals, window integrals, a gramian, a Cholesky.
pub struct PeScratch {
    cum: [Vec<f64>; 2],
    w: Vec<f64>,
    g: Vec<f64>,
    work: Vec<f64>,
}

/// The candidate starts sorted by start, and proofs over them by covering them with blocks
/// of consecutive candidates. Nothing per candidate is stored but its start: the window
/// integrals of a block are computed when asked ([`window_ends`], `O(m)` from the cumulative
/// integrals), so memory does not grow with candidates × edges.
///
/// *The covering argument* (issue F.2: "the rest are covered by proved perturbation bounds
/// between neighbouring breakpoints"). For a block of candidates let `S` be its hull, an
/// interval of real starts. Every true `t₀ ∈ S` (and true `T`) has a window `[t₀, t₀ + T]` that
/// contains the intersection window `[S.sup, S.inf + T.inf]` and lies in the union window
/// `[S.inf, S.sup + T.sup]` ([`Span`]). Weights are `≥ 0`, so `lo_e(S) ≤ ∫_{t₀}^{t₀+T} w_e ≤
/// hi_e(S)` for every edge (`lo_e` the lower band signal over the intersection, `hi_e` the
/// upper one over the union, [`window_ends`]), and since each `r_e r_eᵀ ⪰ 0`,
/// `M_lo(S) = Σ_e lo_e r_e r_eᵀ ⪯ M(t₀) ⪯ Σ_e hi_e r_e r_eᵀ = M_hi(S)` in the Loewner order.
/// One proof of `M_lo(S) − aI ≻ 0` therefore proves `λ_min(M(t₀)) > a` for every real start
/// in `S` — a whole block of breakpoints at the cost of one test — and `bI − M_hi(S) ≻ 0`
/// likewise for `λ_max < b`. The price is the mass of the weights over a piece of length
/// `|S|` (the difference of the two windows), not a norm: a Loewner bound rather than Weyl's
/// `|λ(M(t₀)) − λ(M(t₁))| ≤ ‖M(t₀) − M(t₁)‖₂` between neighbouring breakpoints, which was
/// measured too weak — one sample step changes `M` by about 2.5 in norm on tier2 while
/// `μ₁ ≈ 1.8`, whereas the mass lost over 16 samples still leaves 617 of 625 blocks provable
/// at the true `μ₁`. Every candidate start (and so every true breakpoint, and by the
/// concavity/convexity argument of the module doc every real start) lies in some block's
/// hull.
///
/// *The proof.* The candidates are cut into top-level blocks of [`COVER_BLOCK`]; a block
/// whose hull test fails is split in two, down to single candidates, whose tests are the
/// per-candidate ones (the fast test, then the interval proof). A single candidate that fails
/// both refuses the claim. Top-level blocks run in parallel; the refusal reported is the first
/// failing single candidate in candidate order.
///
/// *The fast test.* `lo_e(S)`, `hi_e(S)` are floats (exact numbers), so `M_lo(S) = Σ_e lo_e r_e
/// r_eᵀ` is a real matrix known exactly through its coefficients. Its float assembly `G =
/// fl(Σ_e lo_e r_e r_eᵀ)` (each entry a sum of at most `m` terms `(lo_e r_ae) r_be`, any
/// order) has, by the dot product bound (Higham, §3.1, `γ_k = ku/(1 − ku)`, round to nearest,
/// any order, FMA allowed; the products of a float by ±1 are exact, so no underflow term),
/// `|G − M_lo| ≤ γ_{m+2} |R| diag(lo) |R|ᵀ` entrywise, hence `‖G − M_lo‖₂ ≤ γ_{m+2} ‖|R|
/// diag(lo) |R|ᵀ‖₂ ≤ γ_{m+2} tr(|R| diag(lo)|R|ᵀ) = γ_{m+2} Σ_e lo_e ‖r_e‖²` (a positive
/// semidefinite matrix's norm is at most its trace), computed rounded up in interval
/// arithmetic. Rump's fast test ([`prove_pd_shifted`]) with that radius then proves `M_lo −
/// aI ≻ 0` (resp. `bI − M_hi ≻ 0`) at the cost of a float Cholesky.
pub struct PeCover<'a> {
    pb: &'a WindowProblem<'a>,
    /// The candidate starts ([`WindowProblem::candidates`]), sorted by lower end (then upper
    /// end): the order of the blocks and of refusals.
    pub starts: Vec<Interval>,
    /// `rank[k]`: the position of `starts[k]` in [`WindowProblem::candidates`] — the order in
    /// which the float searches break ties, as before the sort (periodic candidates `t_i` and
    /// `t_i − T` interleaved), so tied extremes keep the witness starts they had.
    pub rank: Vec<usize>,
    /// Bounds on the window integrals for every start ([`PeriodEnds`]), when they apply.
    periods: Option<PeriodEnds>,
    /// Nonzeros `(row, r_ae)` of each column `r_e`, and `‖r_e‖²`.
    cols: Vec<Vec<(usize, f64)>>,
    norm2: Vec<f64>,
    m: usize,
    p: usize,
    /// The candidate where the last proof failed: tried first by the next one (a failing
    /// claim is then refused after one test).
    hint: AtomicUsize,
}

impl<'a> PeCover<'a> {
    /// The sorted candidates of `pb` and the columns of `R`.
    pub fn new(pb: &'a WindowProblem<'a>) -> Self {
        let all = pb.candidates();
        let mut rank: Vec<usize> = (0..all.len()).collect();
        rank.sort_by(|&i, &j| {
            (all[i].inf().total_cmp(&all[j].inf()))
                .then(all[i].sup().total_cmp(&all[j].sup()))
                .then(i.cmp(&j))
        });
        let starts = rank.iter().map(|&i| all[i]).collect();
        let m = pb.cum.edges;
        let p = pb.coords.p();
        let cols: Vec<Vec<(usize, f64)>> = (0..m)
            .map(|e| {
                (0..p)
                    .filter(|&a| pb.coords.r[a][e] != 0)
                    .map(|a| (a, pb.coords.r[a][e] as f64))
                    .collect()
            })
            .collect();
        let norm2 = cols
            .iter()
            .map(|c| c.iter().map(|(_, v)| v * v).sum())
            .collect();
        PeCover {
            pb,
            starts,
            rank,
            periods: PeriodEnds::new(pb),
            cols,
            norm2,
            m,
            p,
            hint: AtomicUsize::new(0),
        }
    }

    /// Number of candidates.
    pub fn len(&self) -> usize {
        self.starts.len()
    }

    pub fn is_empty(&self) -> bool {
        self.starts.is_empty()
    }

    /// Size `p` of the gramians.
    pub fn p(&self) -> usize {
        self.p
    }

    /// Fresh reused space for the methods below.
    pub fn scratch(&self) -> PeScratch {
        PeScratch {
            cum: [Vec::new(), Vec::new()],
            w: Vec::with_capacity(self.m),
            g: vec![0.0; self.p * self.p],
            work: Vec::new(),
        }
    }

    /// The top-level blocks (groups of [`COVER_GROUP`] blocks), in candidate order.
    pub fn blocks(&self) -> Vec<Range<usize>> {
        let (n, size) = (self.len(), COVER_BLOCK * COVER_GROUP);
        (0..n.div_ceil(size))
            .map(|c| c * size..((c + 1) * size).min(n))
            .collect()
    }

    /// The blocks of [`COVER_BLOCK`] candidates that make up the top-level block `range`, in
    /// order.
    pub fn chunks(range: Range<usize>) -> impl Iterator<Item = Range<usize>> {
        range
            .clone()
            .step_by(COVER_BLOCK)
            .map(move |a| a..(a + COVER_BLOCK).min(range.end))
    }

    /// The hull of the candidates in `range` (non-empty).
    pub fn hull(&self, range: Range<usize>) -> Interval {
        self.starts[range]
            .iter()
            .fold(Interval::EMPTY, |h, s| h.convex_hull(*s))
    }

    /// The span a candidate's own side uses: the lower signal's inner integral (`M_lo`) or
    /// the upper signal's outer one (`M_hi`).
    fn own_span(upper: bool) -> Span {
        if upper {
            Span::Outer
        } else {
            Span::Inner
        }
    }

    /// Whether the two sides at some candidate differ by more than rounding (a band of
    /// signals, or wide enclosures): then `M_lo` and `M_hi` are searched separately.
    pub fn is_banded(&self) -> bool {
        if let Some(p) = &self.periods {
            // Every candidate's two sides lie between the period bounds (`window_ends`): when
            // those agree to rounding, so do the sides at every candidate.
            if p.lo[0]
                .iter()
                .zip(&p.hi[1])
                .all(|(&lo, &hi)| hi - lo <= 1e-12 * lo.abs())
            {
                return false;
            }
        }
        (0..self.len())
            .into_par_iter()
            .map_init(
                || (self.scratch(), Vec::with_capacity(self.m)),
                |(sc, lo), k| {
                    let s = self.starts[k];
                    window_ends(self, s, false, Span::Inner, &mut sc.cum, lo);
                    window_ends(self, s, true, Span::Outer, &mut sc.cum, &mut sc.w);
                    lo.iter()
                        .zip(&sc.w)
                        .any(|(&lo, &hi)| !(hi - lo <= 1e-12 * hi.abs()))
                },
            )
            .any(|b| b)
    }

    /// The lower triangle of the float gramian `fl(Σ_e w_e r_e r_eᵀ)` (row-major `p × p`, in
    /// `sc`) of the band's lower (`upper = false`) or upper signal integrated over the window
    /// `span` of the hull of the candidates `range` ([`window_ends`]); `None` when an
    /// integral is not finite. For a single candidate and its own span
    /// ([`PeCover::side_gramian`]) this is the float `M_lo` or `M_hi` of that candidate; over
    /// a block, [`Span::Inner`] gives a matrix `⪯` each candidate's gramian of that signal
    /// and [`Span::Outer`] one `⪰` it (up to the float assembly's rounding).
    pub fn gramian_over<'s>(
        &self,
        range: Range<usize>,
        upper: bool,
        span: Span,
        sc: &'s mut PeScratch,
    ) -> Option<&'s [f64]> {
        window_ends(self, self.hull(range), upper, span, &mut sc.cum, &mut sc.w);
        if sc.w.iter().any(|x| !x.is_finite()) {
            return None;
        }
        self.gramian(&sc.w, &mut sc.g, false);
        Some(&sc.g)
    }

    /// Side `upper` (`M_hi`, else `M_lo`) of candidate `k` ([`PeCover::gramian_over`]).
    pub fn side_gramian<'s>(
        &self,
        k: usize,
        upper: bool,
        sc: &'s mut PeScratch,
    ) -> Option<&'s [f64]> {
        self.gramian_over(k..k + 1, upper, Self::own_span(upper), sc)
    }

    /// Lower triangle of the float gramian `fl(Σ_e w_e r_e r_eᵀ)` into `g` (row-major
    /// `p × p`; the upper triangle is left as it was unless `full`, then mirrored).
    pub fn gramian(&self, w: &[f64], g: &mut [f64], full: bool) {
        let p = self.p;
        g[..p * p].iter_mut().for_each(|x| *x = 0.0);
        for (col, &we) in self.cols.iter().zip(w) {
            if we == 0.0 {
                continue;
            }
            for (i, &(a, sa)) in col.iter().enumerate() {
                let x = we * sa;
                for &(b, sb) in &col[..=i] {
                    // Rows are listed ascending, so a ≥ b: the lower triangle.
                    g[a * p + b] += x * sb;
                }
            }
        }
        if full {
            for a in 0..p {
                for b in 0..a {
                    g[b * p + a] = g[a * p + b];
                }
            }
        }
    }

    /// `γ_{m+2} Σ_e w_e ‖r_e‖²`, rounded up: bounds `‖fl(Σ w_e r_e r_eᵀ) − Σ w_e r_e r_eᵀ‖₂`
    /// (type doc). `+∞` when some `w_e` is.
    fn assembly_error(&self, w: &[f64]) -> f64 {
        let mut tr = point(0.0);
        for (&we, &n2) in w.iter().zip(&self.norm2) {
            if n2 == 0.0 || we == 0.0 {
                continue;
            }
            if !we.is_finite() {
                return f64::INFINITY;
            }
            tr = point(we).mul_add(point(n2), tr);
        }
        // γ_{m+2}: m terms, each a product of a float by two integers (±1 in tree
        // coordinates, when both products are exact; the bound holds for any integers).
        let k = point((self.m + 2) as f64 * (f64::EPSILON / 2.0));
        let gamma = k / (point(1.0) - k);
        (gamma * tr).sup()
    }

    /// The fast test over the hull of `range`: `M_lo(S) − aI ≻ 0` (`upper = false`) or
    /// `bI − M_hi(S) ≻ 0` (`upper`, `x = b`), which covers every real start in the hull
    /// (type doc).
    fn fast_over(&self, range: Range<usize>, x: f64, upper: bool, sc: &mut PeScratch) -> bool {
        let (s, span) = (self.hull(range), Self::own_span(upper));
        window_ends(self, s, upper, span, &mut sc.cum, &mut sc.w);
        let rad = self.assembly_error(&sc.w);
        if !rad.is_finite() {
            return false;
        }
        self.gramian(&sc.w, &mut sc.g, false);
        let (p, g) = (self.p, &sc.g);
        if upper {
            prove_pd_shifted(p, |i, j| -g[i * p + j], -x, rad, &mut sc.work).is_ok()
        } else {
            prove_pd_shifted(p, |i, j| g[i * p + j], x, rad, &mut sc.work).is_ok()
        }
    }

    /// The interval proof at candidate `k` (when the fast test failed).
    fn interval_at(&self, k: usize, x: f64, upper: bool) -> Result<f64, PdFailure> {
        let (lo, hi) = self.pb.gramian_ends(self.starts[k]);
        let m = if upper {
            IMatrix::identity(self.p).scale(point(x)).sub(&hi)
        } else {
            lo.shift(point(x))
        };
        prove_positive_definite(&m)
    }

    /// Covers `range`: the hull's fast test, else the two halves (left first), down to single
    /// candidates, which also get the interval proof. The first single candidate (in order)
    /// that fails both, with the failure; `None` when the whole range is covered.
    fn cover(
        &self,
        range: Range<usize>,
        x: f64,
        upper: bool,
        sc: &mut PeScratch,
    ) -> Option<(usize, PdFailure)> {
        if self.fast_over(range.clone(), x, upper, sc) {
            return None;
        }
        if range.len() == 1 {
            let k = range.start;
            return self.interval_at(k, x, upper).err().map(|e| (k, e));
        }
        let mid = range.start + range.len() / 2;
        self.cover(range.start..mid, x, upper, sc)
            .or_else(|| self.cover(mid..range.end, x, upper, sc))
    }

    fn prove(&self, x: f64, upper: bool) -> Result<(), PeRefusal> {
        let name = if upper { "μ₂" } else { "μ₁" };
        if !x.is_finite() {
            return Err(PeRefusal {
                start: Interval::ENTIRE,
                reason: format!("{x} is not a finite bound for {name}"),
            });
        }
        let n = self.len();
        if n == 0 {
            return Ok(());
        }
        // The candidate that refused the last claim first (a refused claim is then refused
        // after one test), then every top-level block in parallel; the refusal reported is
        // the first in candidate order, whatever the thread count.
        let first = self.hint.load(AtomicOrdering::Relaxed).min(n - 1);
        let bad = self
            .cover(first..first + 1, x, upper, &mut self.scratch())
            .or_else(|| {
                self.blocks()
                    .into_par_iter()
                    .map_init(
                        || self.scratch(),
                        |sc, r| {
                            if r.len() > COVER_BLOCK && self.fast_over(r.clone(), x, upper, sc) {
                                return None;
                            }
                            Self::chunks(r).find_map(|c| self.cover(c, x, upper, sc))
                        },
                    )
                    .find_first(|r| r.is_some())
                    .flatten()
            });
        match bad {
            None => Ok(()),
            Some((k, e)) => {
                self.hint.store(k, AtomicOrdering::Relaxed);
                let what = if upper {
                    format!("{x}·I − M(t₀)")
                } else {
                    format!("M(t₀) − {x}·I")
                };
                Err(PeRefusal {
                    start: self.starts[k],
                    reason: format!("{what} is not provably positive definite ({e:?})"),
                })
            }
        }
    }

    /// Proves `μ₁ ≥ a` ([`prove_mu1_at_least`]) over these candidates.
    pub fn prove_mu1_at_least(&self, a: f64) -> Result<(), PeRefusal> {
        if a <= 0.0 {
            return Ok(());
        }
        self.prove(a, false)
    }

    /// Proves `μ₂ ≤ b` ([`prove_mu2_at_most`]) over these candidates.
    pub fn prove_mu2_at_most(&self, b: f64) -> Result<(), PeRefusal> {
        self.prove(b, true)
    }
}

/// Upper bound on `μ₁ ≤ λ_min(M(s)) ≤ λ_min(M_hi(s))` at the window start `s` (a float in the
/// domain): the Rayleigh quotient of the float eigenvector (enclosed), made by `certify`'s
/// solver ([`VectorSolver::Tridiagonal`]).
pub fn mu1_upper_at(pb: &WindowProblem<'_>, s: f64) -> f64 {
    mu1_upper_at_with(pb, s, VectorSolver::Tridiagonal)
}

/// [`mu1_upper_at`] with the eigenvector from `solver` (the checker tries each).
pub fn mu1_upper_at_with(pb: &WindowProblem<'_>, s: f64, solver: VectorSolver) -> f64 {
    let m = pb.gramian_ends(point(s)).1;
    match extreme_vector(&m, false, solver) {
        Some(v) => rayleigh(&m, &v).sup(),
        None => f64::INFINITY,
    }
}

/// Lower bound on `μ₂ ≥ λ_max(M(s)) ≥ λ_max(M_lo(s))` at the window start `s` (enclosed,
/// Rayleigh; [`VectorSolver::Tridiagonal`]).
pub fn mu2_lower_at(pb: &WindowProblem<'_>, s: f64) -> f64 {
    mu2_lower_at_with(pb, s, VectorSolver::Tridiagonal)
}

/// [`mu2_lower_at`] with the eigenvector from `solver`.
pub fn mu2_lower_at_with(pb: &WindowProblem<'_>, s: f64, solver: VectorSolver) -> f64 {
    let m = pb.gramian_ends(point(s)).0;
    match extreme_vector(&m, true, solver) {
        Some(v) => rayleigh(&m, &v).inf().max(0.0),
        None => 0.0,
    }
}

/// A window start at which `M(t₀)` is exactly singular (so `μ₁ = 0`).
#[derive(Clone, Debug, PartialEq)]
pub struct SilentWindow {
    /// The window is `[t_i, t_i + T]` (`at_start`) or `[t_i − T, t_i]` (otherwise).
    pub sample: usize,
    pub at_start: bool,
    /// Window start (the nominal float of `t_i` or `t_i − T`; informational).
    pub start: f64,
    /// Tree rows (indices into `coords.tree`) whose edges are silent in the window.
    pub silent_rows: Vec<usize>,
}

/// Finds a breakpoint window in which the edges with a possibly nonzero weight do not
/// connect the graph, which makes `M(t₀)` singular *exactly*: `λ_min = 0`.
///
/// A window anchored at a sample time (`t₀ = t_i`, or `t₀ + T = t_i`) has one exact end; on the
/// other end every segment that may overlap is included (a superset), so "every included
/// sample of edge `e` is exactly 0" proves `∫ w_e = 0` over the true window.
pub fn silent_window(pb: &WindowProblem<'_>) -> Option<SilentWindow> {
    let cum = pb.cum;
    let n = cum.segments();
    let tau = cum.period;
    // Time of sample index k (unwrapped when periodic; 0 ≤ k ≤ N on a finite horizon), as an
    // enclosure.
    let time = |k: i64| -> Interval {
        match tau {
            Some(t) => {
                let (q, r) = (k.div_euclid(n as i64), k.rem_euclid(n as i64) as usize);
                cum.times[r] + point(q as f64) * t
            }
            None => cum.times[k.clamp(0, n as i64) as usize],
        }
    };
    let periodic = tau.is_some();
    let max_wraps = if periodic {
        (pb.window.sup() / tau.expect("periodic").inf()).ceil() as i64 + 2
    } else {
        1
    };
    // The segment range [a, b) (unwrapped, indices modulo N) that may overlap the window
    // anchored at sample i, or None when that window leaves a finite horizon. Both ends are
    // non-decreasing in i, so each search starts from the previous end (`from`), galloping.
    let range = |i: usize, at_start: bool, from: i64| -> Option<(i64, i64)> {
        if at_start {
            // Segments j ≥ i with t_j < t_i + T (possibly).
            let end = cum.times[i] + pb.window;
            if !periodic && end.sup() > cum.times[n].inf() {
                return None;
            }
            // First k > i with t_k ≥ t_i + T surely not below: binary search (monotone). On a
            // finite horizon k ≤ N (t_N is not below the end, checked above): the search
            // must not reach indices past N, whose times would wrap.
            let hi = if periodic {
                i as i64 + max_wraps * n as i64
            } else {
                n as i64
            };
            let b = gallop((i as i64 + 1).max(from), hi, |k| time(k).inf() >= end.sup());
            Some((i as i64, b))
        } else {
            // Segments j < i with t_{j+1} > t_i − T (possibly).
            let start = cum.times[i] - pb.window;
            if !periodic && (i == 0 || start.inf() < cum.times[0].sup()) {
                return None;
            }
            // Smallest a < i such that segments a … i−1 may overlap: t_{a+1} > t_i − T (on a
            // finite horizon a ≥ 0, as t_0 is not above the start, checked above).
            let lo = if periodic {
                i as i64 - max_wraps * n as i64
            } else {
                0
            };
            let a = gallop(lo.max(from), i as i64 - 1, |k| {
                time(k + 1).sup() > start.inf()
            });
            Some((a, i as i64))
        }
    };
    // Both ends of either kind of range are non-decreasing in i, so each kind is one pass of
    // a sliding window of per-edge counts; the first silent window of each pass, then the
    // first in the order (i, at_start first).
    let first = |at_start: bool| -> Option<(usize, Vec<bool>)> {
        let mut counts = SlidingCounts::new(pb);
        let mut from = i64::MIN;
        (0..n).find_map(|i| {
            let (a, b) = range(i, at_start, from)?;
            from = if at_start { b } else { a };
            counts.slide_to(a, b);
            counts.deficient().map(|act| (i, act))
        })
    };
    let (i, at_start, act) = match (first(true), first(false)) {
        (Some((i, act)), Some((j, _))) if i <= j => (i, true, act),
        (_, Some((j, act))) => (j, false, act),
        (Some((i, act)), None) => (i, true, act),
        (None, None) => return None,
    };
    let silent_rows = (0..pb.coords.p())
        .filter(|&r| !act[pb.coords.tree[r]])
        .collect();
    let mut start = if at_start {
        cum.nominal_times[i]
    } else {
        (cum.times[i] - pb.window).mid()
    };
    if let Some(t) = tau {
        // Report the start within the first period.
        while start < cum.nominal_times[0] {
            start += t.mid();
        }
    }
    Some(SilentWindow {
        sample: i,
        at_start,
        start,
        silent_rows,
    })
}

/// Per edge, the number of segments in an unwrapped range `[a, b)` (indices modulo `N`) in
/// which the edge may be nonzero (upper weight `> 0`), kept as the range slides forward:
/// each segment is added once and removed once per pass, row by row (`O(N·m)` per pass,
/// `O(m)` memory). The tree edges with a zero count are counted too, so the common case —
/// every tree edge active, hence full rank — is decided without looking at the edges.
struct SlidingCounts<'a> {
    pb: &'a WindowProblem<'a>,
    counts: Vec<u64>,
    in_tree: Vec<bool>,
    /// Tree edges whose count is zero.
    idle_tree: usize,
    a: i64,
    b: i64,
}

impl<'a> SlidingCounts<'a> {
    fn new(pb: &'a WindowProblem<'a>) -> Self {
        let m = pb.cum.edges;
        let mut in_tree = vec![false; m];
        for &e in &pb.coords.tree {
            in_tree[e] = true;
        }
        let idle_tree = in_tree.iter().filter(|&&t| t).count();
        SlidingCounts {
            pb,
            counts: vec![0; m],
            in_tree,
            idle_tree,
            a: 0,
            b: 0,
        }
    }

    /// Adds (`add`) or removes segment `k` (unwrapped).
    fn step(&mut self, k: i64, add: bool) {
        let w = &self.pb.cum.weights;
        let n = w.rows() as i64;
        let r = k.rem_euclid(n) as usize;
        let (counts, in_tree) = (&mut self.counts, &self.in_tree);
        // Branch-free: every count moves by 0 or 1, and a tree edge's count turns idle when
        // it leaves (or reaches) 0.
        let mut idle = self.idle_tree as i64;
        w.for_row(r, |e, _, _, hi| {
            let d = u64::from(hi > 0.0);
            let c = &mut counts[e];
            let before = *c == 0;
            *c = if add { *c + d } else { *c - d };
            let after = *c == 0;
            idle += i64::from(in_tree[e]) * (i64::from(after) - i64::from(before));
        });
        self.idle_tree = idle as usize;
    }

    /// Moves the range to `[a, b)` (`a ≤ b`): by sliding when both ends are at or after the
    /// current ones, else (never for the passes of [`silent_window`], whose ends are
    /// monotone) by starting again from the empty range.
    fn slide_to(&mut self, a: i64, b: i64) {
        if self.a == self.b || a < self.a || b < self.b {
            self.counts.iter_mut().for_each(|c| *c = 0);
            self.idle_tree = self.in_tree.iter().filter(|&&t| t).count();
            (self.a, self.b) = (a, a);
        }
        // Add before removing, so that no count goes below zero.
        while self.b < b {
            self.step(self.b, true);
            self.b += 1;
        }
        while self.a < a {
            self.step(self.a, false);
            self.a += 1;
        }
    }

    /// The active flags when the active edges do not span `ℝ^p`; `None` when they do.
    fn deficient(&self) -> Option<Vec<bool>> {
        if self.idle_tree == 0 {
            return None; // every tree edge active: full rank (see `rank_deficient`)
        }
        let act: Vec<bool> = self.counts.iter().map(|&c| c > 0).collect();
        rank_deficient(self.pb.coords, &act).then_some(act)
    }
}

/// The first `k` in `[lo, hi]` with `pred(k)` for a monotone predicate (false … true);
/// `hi` if none below it.
/// [`first_true`] by galloping from `lo`: `lo`, `lo + 1`, `lo + 3`, … until `pred` holds,
/// then bisection in the last gap; the same answer for a monotone `pred`, in `O(log d)`
/// tests for an answer `d` past `lo` (so `O(1)` amortised along a sliding range).
fn gallop(lo: i64, hi: i64, pred: impl Fn(i64) -> bool) -> i64 {
    let (mut prev, mut probe, mut step) = (lo, lo, 1i64);
    loop {
        if probe >= hi {
            return first_true(prev, hi, &pred);
        }
        if pred(probe) {
            return first_true(prev, probe, &pred);
        }
        prev = probe + 1;
        probe = probe.saturating_add(step);
        step = step.saturating_mul(2);
    }
}

fn first_true(mut lo: i64, mut hi: i64, pred: impl Fn(i64) -> bool) -> i64 {
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if pred(mid) {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    lo
}

/// Do the columns `r_e` of the active edges fail to span `ℝ^p`? (Equivalently: the active
/// edges do not connect the graph.) Decided by exact integer elimination.
fn rank_deficient(coords: &TreeCoords, active: &[bool]) -> bool {
    // A tree edge's column is the unit vector of its own row (`R = [I Tc]`): when every tree
    // edge is active they span ℝ^p (the common case, decided in O(p)).
    if coords.tree.iter().all(|&e| active[e]) {
        return false;
    }
    let p = coords.p();
    // An active column with a single nonzero (a tree edge's own column) spans its row's
    // coordinate; the rank is then the number of such rows plus the rank of the other active
    // columns restricted to the rows left (exact integers throughout).
    let mut covered = vec![false; p];
    for (e, _) in active.iter().enumerate().filter(|(_, &a)| a) {
        let mut nz = (0..p).filter(|&a| coords.r[a][e] != 0);
        if let (Some(a), None) = (nz.next(), nz.next()) {
            covered[a] = true;
        }
    }
    let left: Vec<usize> = (0..p).filter(|&a| !covered[a]).collect();
    if left.is_empty() {
        return false;
    }
    let mut rows: Vec<Vec<i64>> = (0..active.len())
        .filter(|&e| active[e])
        .map(|e| {
            left.iter()
                .map(|&a| coords.r[a][e] as i64)
                .collect::<Vec<i64>>()
        })
        .filter(|row| row.iter().any(|&x| x != 0))
        .collect();
    let p = left.len();
    let mut rank = 0;
    for col in 0..p {
        let Some(piv) = (rank..rows.len()).find(|&i| rows[i][col] != 0) else {
            continue;
        };
        rows.swap(rank, piv);
        let pr = rows[rank].clone();
        for row in rows.iter_mut().skip(rank + 1) {
            if row[col] != 0 {
                let f = row[col];
                for c in 0..p {
                    row[c] = row[c] * pr[col] - pr[c] * f;
                }
                let g = row.iter().fold(0i64, |g, &x| gcd(g, x.abs()));
                if g > 1 {
                    row.iter_mut().for_each(|x| *x /= g);
                }
            }
        }
        rank += 1;
    }
    rank < p
}

fn gcd(a: i64, b: i64) -> i64 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// Encloses `λ` for an exact integer symmetric matrix (as an interval matrix).
pub fn integer_matrix(a: &[Vec<i32>]) -> IMatrix {
    IMatrix::from_fn(a.len(), a.len(), |i, j| point(a[i][j] as f64))
}
