//! μ₁ and μ₂ for one tree and window: float branch and bound over blocks of breakpoint
//! candidates, then proofs of the best bounds by covering all of them with blocks.

use std::ops::Range;

use inari::Interval;

use rayon::prelude::*;

use crate::rigor::cholesky::float_cholesky;
use crate::rigor::eigen::float_extremes;
use crate::rigor::pe::{
    mu1_upper_at, mu2_lower_at, silent_window, PeCover, PeScratch, Span, WindowProblem, COVER_BLOCK,
};
use crate::rigor::scalar::iv;

/// A proved enclosure of a PE constant, with the window start that attains it.
#[derive(Clone, Debug)]
pub struct MuBound {
    /// `lower ≤ μ ≤ upper`, proved.
    pub enclosure: Interval,
    /// A window start (in the domain) where the bound on the far side is attained (witness).
    pub start: f64,
}

/// Both PE constants; `silent` is set when `μ₁ = 0` exactly.
#[derive(Clone, Debug)]
pub struct PeBounds {
    pub mu1: MuBound,
    pub mu2: MuBound,
    /// When `μ₁ = 0`: tree rows (indices into the tree) whose edges are silent in the window
    /// starting at `mu1.start`.
    pub silent: Option<Vec<usize>>,
}

/// Computes and proves `μ₁`, `μ₂` for the window problem.
///
/// The candidate starts sorted and cut into blocks ([`PeCover`]); float branch-and-bound
/// searches for `min λ_min(M_lo)` and `max λ_max(M_hi)` (what the proofs can show), where a
/// block is dismissed by one float Cholesky of its hull's bounding gramian and only a start
/// that beats the running extreme gets an eigenvalue computation ([`scan`]); then the proofs
/// of the backed-off values by covering the starts with blocks, each block one fast
/// positive-definiteness test of its hull.
pub fn pe_bounds(pb: &WindowProblem<'_>) -> PeBounds {
    let cover = PeCover::new(pb);
    let silent = silent_window(pb);
    let banded = cover.is_banded();
    let start_of = |i: usize| witness_start(pb, cover.starts[i]);

    let mu1 = match &silent {
        Some(w) => MuBound {
            enclosure: iv(0.0, 0.0),
            start: w.start,
        },
        None => {
            let (est, at) = scan(&cover, false, false, None);
            // The Rayleigh side is best where λ_min(M_hi) is least (searched from the start
            // where λ_min(M_lo) is).
            let at = if banded {
                scan(&cover, true, false, Some(at)).1
            } else {
                at
            };
            let s = start_of(at);
            let upper = mu1_upper_at(pb, s);
            let lower = if est.is_finite() {
                back_off(est, |a| cover.prove_mu1_at_least(a).is_ok(), -1.0)
            } else {
                0.0
            };
            MuBound {
                enclosure: iv(lower.max(0.0).min(upper) + 0.0, upper),
                start: s,
            }
        }
    };
    let (est2, at2) = scan(&cover, true, true, None);
    // The Rayleigh side: the best over the starts within rounding of the float maximum.
    let (est2_lo, at2) = if banded {
        scan(&cover, false, true, Some(at2))
    } else {
        (est2, at2)
    };
    // The witness at the float maximum first. Another start's witness is at most its own
    // `λ_max`, so at most the float maximum (up to rounding): when the first is within
    // [`NEAR_GAP`] of it, no other start can add more than that and none is searched.
    let at_witness = mu2_lower_at(pb, start_of(at2));
    let near = if est2_lo.is_finite() && at_witness >= est2_lo - NEAR_GAP * est2_lo.abs() {
        vec![at2]
    } else {
        near_extreme(&cover, false, true, est2_lo, at2)
    };
    let (s2, lower2) = near
        .into_iter()
        .map(|k| {
            let s = start_of(k);
            (
                s,
                if k == at2 {
                    at_witness
                } else {
                    mu2_lower_at(pb, s)
                },
            )
        })
        .fold(
            (f64::NAN, f64::NEG_INFINITY),
            |b, x| if x.1 > b.1 { x } else { b },
        );
    let s2 = if s2.is_nan() { start_of(at2) } else { s2 };
    let upper2 = if est2.is_nan() {
        f64::INFINITY
    } else {
        back_off(est2, |b| cover.prove_mu2_at_most(b).is_ok(), 1.0)
    };
    PeBounds {
        mu1,
        mu2: MuBound {
            enclosure: iv(lower2, upper2.max(lower2)),
            start: s2,
        },
        silent: silent.map(|w| w.silent_rows),
    }
}

/// The float search of [`pe_bounds`], for tests: `min_k λ_min(M_lo(k))` (`largest = false`,
/// `upper = false`), `max_k λ_max(M_hi(k))` (`true`, `true`), or the mixed pairs, with the
/// candidate attaining it first in [`WindowProblem::candidates`] order (as an index into
/// [`PeCover::starts`]); NaN when some gramian is not finite.
pub fn float_extreme(pb: &WindowProblem<'_>, upper: bool, largest: bool) -> (f64, usize) {
    scan(&PeCover::new(pb), upper, largest, None)
}

/// Does the float Cholesky show that no gramian bounded by `g` (lower triangle) goes beyond
/// `level`: `g − level·I ≻ 0` for a minimum (`largest = false`), `level·I − g ≻ 0` for a
/// maximum? (A proposal: plain floats.)
fn dismissed(g: &[f64], l: &mut [f64], p: usize, level: f64, largest: bool) -> bool {
    let sign = if largest { -1.0 } else { 1.0 };
    for i in 0..p {
        for j in 0..=i {
            l[i * p + j] = sign * g[i * p + j];
        }
        l[i * p + i] -= sign * level;
    }
    float_cholesky(l, p).is_ok()
}

/// The span whose gramian over a block bounds every candidate's side gramian on the side
/// searched: from below ([`Span::Inner`]) for a minimum, from above for a maximum.
fn bounding_span(largest: bool) -> Span {
    if largest {
        Span::Outer
    } else {
        Span::Inner
    }
}

/// Top-level blocks in the first wave of [`scan`]; each next wave is twice as large, up to
/// [`SCAN_WAVE_MAX`].
const SCAN_WAVE: usize = 4;
const SCAN_WAVE_MAX: usize = 64;

/// Float `min_k λ_min` (`largest = false`) or `max_k λ_max` of the gramians of side `upper`
/// over the candidates, with the first index attaining it (a proposal), by branch and bound
/// over blocks of consecutive candidates: a block whose hull's bounding gramian
/// ([`bounding_span`]; `⪯`, resp. `⪰`, each candidate's, [`PeCover`]) passes the float
/// Cholesky test against the running value (`G − μI ≻ 0`, resp. `μI − G ≻ 0`) holds no start
/// that can beat it and is skipped; otherwise it is split in two, down to single candidates,
/// where a start that passes the same test against its own gramian skips the eigenvalue
/// computation. The same value as evaluating every candidate, up to the float Cholesky's
/// rounding near ties (which the proofs decide anyway) and [`SCAN_TIE`].
///
/// The running value starts from a few fixed probes (and the candidate `probe`, e.g. the
/// other side's extreme), and the top-level blocks of [`COVER_BLOCK`] run in waves of fixed,
/// growing size: the blocks of a wave in parallel from the value reached before it, reduced
/// in candidate order. So later blocks start near the extreme (few eigenvalue computations)
/// and the result does not depend on the thread count. NaN when some gramian met is not
/// finite.
fn scan(cover: &PeCover<'_>, upper: bool, largest: bool, probe: Option<usize>) -> (f64, usize) {
    let n = cover.len();
    if n == 0 {
        return (f64::NAN, 0);
    }
    let probes = (n / COVER_BLOCK).clamp(1, 32);
    let mut best = (f64::NAN, 0usize);
    let mut sc = cover.scratch();
    let mut l = vec![0.0; cover.p() * cover.p()];
    for k in (0..probes)
        .map(|i| i * n / probes)
        .chain(probe.filter(|&k| k < n))
    {
        let mut r = (f64::NAN, k);
        if !scan_block(cover, upper, largest, k..k + 1, &mut r, &mut sc, &mut l) {
            return r;
        }
        if best.0.is_nan() || better(cover, largest, r, best) {
            best = r;
        }
    }
    let blocks = cover.blocks();
    let (mut done, mut wave) = (0, SCAN_WAVE);
    while done < blocks.len() {
        let next = (done + wave).min(blocks.len());
        let seed = best;
        let results: Vec<(bool, (f64, usize))> = blocks[done..next]
            .par_iter()
            .map_init(
                || (cover.scratch(), vec![0.0; cover.p() * cover.p()]),
                |(sc, l), range| {
                    let mut b = seed;
                    let ok = scan_group(cover, upper, largest, range.clone(), &mut b, sc, l);
                    (ok, b)
                },
            )
            .collect();
        for (ok, r) in results {
            if !ok {
                return r;
            }
            if better(cover, largest, r, best) {
                best = r;
            }
        }
        done = next;
        wave = (2 * wave).min(SCAN_WAVE_MAX);
    }
    best
}

/// [`scan_block`] over a top-level block: dismissed as a whole when its bounding gramian
/// allows, else block by block, each block from the same running value `best` (as blocks of
/// one wave are), the results merged in order by [`better`] — so ties between blocks go to
/// the first candidate in [`PeCover::rank`] order, as between the blocks of a wave.
fn scan_group(
    cover: &PeCover<'_>,
    upper: bool,
    largest: bool,
    range: Range<usize>,
    best: &mut (f64, usize),
    sc: &mut PeScratch,
    l: &mut [f64],
) -> bool {
    let seed = *best;
    if range.len() > COVER_BLOCK
        && seed.0.is_finite()
        && block_dismissed(cover, upper, largest, range.clone(), seed.0, sc, l)
    {
        return true;
    }
    for c in PeCover::chunks(range) {
        let mut b = seed;
        if !scan_block(cover, upper, largest, c, &mut b, sc, l) {
            *best = b;
            return false;
        }
        if best.0.is_nan() || better(cover, largest, b, *best) {
            *best = b;
        }
    }
    true
}

/// Can no candidate of `range` go beyond `level` (side `upper`, extreme `largest`)? The float
/// Cholesky test of the range's bounding gramian ([`dismissed`]); false when that gramian is
/// not finite.
fn block_dismissed(
    cover: &PeCover<'_>,
    upper: bool,
    largest: bool,
    range: Range<usize>,
    level: f64,
    sc: &mut PeScratch,
    l: &mut [f64],
) -> bool {
    let p = cover.p();
    // Within SCAN_TIE of the running value counts as not beating it: a tie at rounding level
    // (every window of a periodic signal whose window is its period has the same gramian, so
    // every candidate ties) would otherwise split every block down to single candidates.
    let tie = SCAN_TIE * level.abs();
    let level = if largest { level + tie } else { level - tie };
    cover
        .gramian_over(range, upper, bounding_span(largest), sc)
        .is_some_and(|g| dismissed(g, l, p, level, largest))
}

/// Relative margin by which a block of candidates must be able to beat the running extreme
/// of [`scan`] to be searched: far below the `10⁻⁹` at which the proofs' bounds are refined,
/// and the `10⁻¹²` at which the search is tested against a full scan.
const SCAN_TIE: f64 = 1e-13;

/// [`scan`] over `range` from the running value `best` (updated); `false` with `best` at the
/// candidate when a gramian is not finite.
fn scan_block(
    cover: &PeCover<'_>,
    upper: bool,
    largest: bool,
    range: Range<usize>,
    best: &mut (f64, usize),
    sc: &mut PeScratch,
    l: &mut [f64],
) -> bool {
    let p = cover.p();
    if range.len() > 1 {
        if best.0.is_finite()
            && block_dismissed(cover, upper, largest, range.clone(), best.0, sc, l)
        {
            return true;
        }
        let mid = range.start + range.len() / 2;
        return scan_block(cover, upper, largest, range.start..mid, best, sc, l)
            && scan_block(cover, upper, largest, mid..range.end, best, sc, l);
    }
    let k = range.start;
    let Some(g) = cover.side_gramian(k, upper, sc) else {
        *best = (f64::NAN, k);
        return false;
    };
    if best.0.is_finite() && dismissed(g, l, p, best.0, largest) {
        return true;
    }
    let mut full = g.to_vec();
    for i in 0..p {
        for j in 0..i {
            full[j * p + i] = full[i * p + j];
        }
    }
    let (lo, hi) = float_extremes(&full, p);
    let v = if largest { hi } else { lo };
    if best.0.is_nan() || better(cover, largest, (v, k), *best) {
        *best = (v, k);
    }
    true
}

/// Relative gap between the μ₂ witness at the float maximum and that maximum below which
/// [`near_extreme`] is not run: other starts could raise the witness by less than this (on
/// tier3 the search cost a third of the PE stage for nothing).
const NEAR_GAP: f64 = 1e-12;

/// Most starts tried for a Rayleigh side by [`near_extreme`].
const NEAR_TIES: usize = 8;

/// The candidate `at` and up to [`NEAR_TIES`] − 1 others (in [`PeCover::rank`] order) whose float
/// extreme of side `upper` is within `10⁻¹⁰` relative of `est` (float Cholesky test; blocks
/// that cannot reach that level are dismissed as in [`scan`]): the starts worth a Rayleigh
/// bound when the extreme is attained at several (near-)tied starts.
fn near_extreme(
    cover: &PeCover<'_>,
    upper: bool,
    largest: bool,
    est: f64,
    at: usize,
) -> Vec<usize> {
    let mut out = vec![at];
    if !est.is_finite() {
        return out;
    }
    let level = if largest {
        est - 1e-10 * est.abs()
    } else {
        est + 1e-10 * est.abs()
    };
    let found: Vec<Vec<usize>> = cover
        .blocks()
        .into_par_iter()
        .map_init(
            || (cover.scratch(), vec![0.0; cover.p() * cover.p()]),
            |(sc, l), range| {
                // The top-level block as a whole first; else each block with its own list
                // (at most NEAR_TIES from each, as the blocks are the unit).
                let mut found = Vec::new();
                if range.len() > COVER_BLOCK
                    && block_dismissed(cover, upper, largest, range.clone(), level, sc, l)
                {
                    return found;
                }
                for c in PeCover::chunks(range) {
                    let mut part = Vec::new();
                    near_block(cover, upper, largest, level, at, c, sc, l, &mut part);
                    found.extend(part);
                }
                found
            },
        )
        .collect();
    let mut found: Vec<usize> = found.into_iter().flatten().collect();
    found.sort_by_key(|&k| cover.rank[k]);
    out.extend(found.into_iter().take(NEAR_TIES - 1));
    out
}

/// [`near_extreme`] over `range`: appends (in order, at most [`NEAR_TIES`]) the candidates
/// other than `at` whose gramian reaches `level`.
#[allow(clippy::too_many_arguments)]
fn near_block(
    cover: &PeCover<'_>,
    upper: bool,
    largest: bool,
    level: f64,
    at: usize,
    range: Range<usize>,
    sc: &mut PeScratch,
    l: &mut [f64],
    found: &mut Vec<usize>,
) {
    let p = cover.p();
    if found.len() >= NEAR_TIES {
        return;
    }
    if range.len() > 1 {
        if block_dismissed(cover, upper, largest, range.clone(), level, sc, l) {
            return;
        }
        let mid = range.start + range.len() / 2;
        near_block(
            cover,
            upper,
            largest,
            level,
            at,
            range.start..mid,
            sc,
            l,
            found,
        );
        near_block(
            cover,
            upper,
            largest,
            level,
            at,
            mid..range.end,
            sc,
            l,
            found,
        );
        return;
    }
    let k = range.start;
    if k == at {
        return;
    }
    // A gramian that is not finite cannot be dismissed: it counts as reaching the level.
    let reaches = match cover.side_gramian(k, upper, sc) {
        Some(g) => !dismissed(g, l, p, level, largest),
        None => true,
    };
    if reaches {
        found.push(k);
    }
}

/// `a` beats `b`: a more extreme value, or the same value at an earlier candidate in
/// [`WindowProblem::candidates`] order ([`PeCover::rank`]).
fn better(cover: &PeCover<'_>, largest: bool, a: (f64, usize), b: (f64, usize)) -> bool {
    let strictly = if largest { a.0 > b.0 } else { a.0 < b.0 };
    strictly || (a.0 == b.0 && cover.rank[a.1] < cover.rank[b.1])
}

/// Moves `est` by growing steps in `direction` until `proves` accepts it; for the lower
/// bound on `μ₁` it ends at 0 (always true). When the accepted value lies far from the last
/// refused one (a wide band: the estimate is the band's centre, the proof is on its edge, and
/// the steps grow fourfold), the gap is closed by bisection ([`refine`]), so the result is
/// (nearly) the best bound `proves` accepts. Close to the estimate (exact inputs) the first
/// accepted step is returned unchanged.
///
/// The first step is [`FIRST_STEP`] ulps: a claim closer to the float extreme than the fast
/// test's radius (the assembly error `γ_{m+2} tr M` and Rump's a-priori Cholesky term, about
/// `10⁻¹³` relative) is proved, where it is true, only by an interval Cholesky at every
/// candidate that attains the extreme. On the paper fixture, whose windows are whole periods
/// and all attain it, the first step of 4 ulps cost 3 090 interval proofs; 256 ulps
/// (`6·10⁻¹⁴` relative, far below the `10⁻⁹` that [`refine`] aims at) costs none.
fn back_off(est: f64, proves: impl Fn(f64) -> bool, direction: f64) -> f64 {
    let mut delta = est.abs().max(1e-300) * FIRST_STEP * f64::EPSILON;
    let mut refused = est;
    for _ in 0..60 {
        let x = est + direction * delta;
        if !x.is_finite() {
            break;
        }
        if proves(x) {
            return refine(x, refused, &proves);
        }
        refused = x;
        delta *= 4.0;
    }
    let end = if direction < 0.0 { 0.0 } else { f64::INFINITY };
    if direction < 0.0 && refused > 0.0 {
        // μ₁ ≥ 0 always holds: bisect between 0 and the last refused value.
        return refine(end, refused, &proves);
    }
    end
}

/// The first step of [`back_off`], in units of `ε|est|` (`ε` the machine epsilon).
const FIRST_STEP: f64 = 256.0;

/// Relative gap between an accepted and a refused bound below which [`refine`] stops (and
/// above which it starts).
const REFINE_GAP: f64 = 1e-9;

/// At most this many bisection steps (each one proof over every window start): from a gap of
/// the size of the estimate down to `REFINE_GAP` takes about 30.
const REFINE_STEPS: usize = 40;

/// Bisection between an accepted bound `ok` and a refused one `bad` until their gap is below
/// `REFINE_GAP` relative (or `REFINE_STEPS` proofs): returns the best accepted value found.
/// Only values `proves` accepted are returned, so the result is proved whatever the shape of
/// the accepted set; monotonicity only makes it nearly optimal.
fn refine(mut ok: f64, mut bad: f64, proves: &impl Fn(f64) -> bool) -> f64 {
    let gap = |ok: f64, bad: f64| (bad - ok).abs() > REFINE_GAP * bad.abs().max(ok.abs());
    if !gap(ok, bad) {
        return ok;
    }
    for _ in 0..REFINE_STEPS {
        if !gap(ok, bad) {
            break;
        }
        let mid = 0.5 * (ok + bad);
        if mid == ok || mid == bad {
            break;
        }
        if proves(mid) {
            ok = mid;
        } else {
            bad = mid;
        }
    }
    ok
}

/// A float window start inside (or next to) the candidate interval `s` and provably in the
/// domain: the candidate's own floats when they qualify, else the candidate clamped into the
/// provable part of the domain `[sup t_0, inf(t_N − T)]` (ends of a finite horizon).
///
/// Periodic signals: every real start is one; a candidate `t_i − T` below `t_0` is reported
/// shifted by whole periods into `[t_0, t_0 + τ)` (nominally), where the report reads best.
fn witness_start(pb: &WindowProblem<'_>, s: Interval) -> f64 {
    if let Some(tau) = pb.cum.period {
        let (t0, tm) = (pb.cum.nominal_times[0], tau.mid());
        let mut x = s.mid();
        if x.is_finite() && tm > 0.0 {
            let k = ((t0 - x) / tm).ceil().max(0.0);
            x += k * tm;
            if pb.start_in_domain(x) {
                return x;
            }
        }
    }
    for x in [s.mid(), s.sup(), s.inf()] {
        if pb.start_in_domain(x) {
            return x;
        }
    }
    let times = &pb.cum.times;
    let lo = times[0].sup();
    let hi = (times[times.len() - 1] - pb.window).inf();
    let x = s.mid().clamp(lo.min(hi), hi);
    if pb.start_in_domain(x) {
        x
    } else {
        s.mid()
    }
}
