//! μ₁ and μ₂ for one tree and window: float search over the breakpoint candidates, then
//! proofs of the best bounds over all of them.

use inari::Interval;

use crate::rigor::eigen::float_eigen;
use crate::rigor::pe::{
    mu1_upper_at, mu2_lower_at, prove_mu1_at_least, prove_mu2_at_most, silent_window, WindowProblem,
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
pub fn pe_bounds(pb: &WindowProblem<'_>) -> PeBounds {
    let cands = pb.candidates();
    let mut min_est = (f64::INFINITY, 0usize);
    let mut max_est = (f64::NEG_INFINITY, 0usize);
    let silent = silent_window(pb);
    for (i, &s) in cands.iter().enumerate() {
        let m = pb.gramian(s);
        let (vals, _) = float_eigen(&m);
        if vals[0] < min_est.0 {
            min_est = (vals[0], i);
        }
        if vals[vals.len() - 1] > max_est.0 {
            max_est = (vals[vals.len() - 1], i);
        }
    }
    let start_of = |i: usize| witness_start(pb, cands[i]);

    let mu1 = match &silent {
        Some(w) => MuBound {
            enclosure: iv(0.0, 0.0),
            start: w.start,
        },
        None => {
            let s = start_of(min_est.1);
            let upper = mu1_upper_at(pb, s);
            let lower = back_off(min_est.0, |a| prove_mu1_at_least(pb, a).is_ok(), -1.0);
            MuBound {
                enclosure: iv(lower.max(0.0).min(upper) + 0.0, upper),
                start: s,
            }
        }
    };
    let s2 = start_of(max_est.1);
    let lower2 = mu2_lower_at(pb, s2);
    let upper2 = back_off(max_est.0, |b| prove_mu2_at_most(pb, b).is_ok(), 1.0);
    PeBounds {
        mu1,
        mu2: MuBound {
            enclosure: iv(lower2, upper2.max(lower2)),
            start: s2,
        },
        silent: silent.map(|w| w.silent_rows),
    }
}

/// Moves `est` by growing steps in `direction` until `proves` accepts it; for the lower
/// bound on `μ₁` it ends at 0 (always true). When the accepted value lies far from the last
/// refused one (a wide band: the estimate is the band's centre, the proof is on its edge, and
/// the steps grow fourfold), the gap is closed by bisection ([`refine`]), so the result is
/// (nearly) the best bound `proves` accepts. Close to the estimate (exact inputs) the first
/// accepted step is returned unchanged.
fn back_off(est: f64, proves: impl Fn(f64) -> bool, direction: f64) -> f64 {
    let mut delta = est.abs().max(1e-300) * 4.0 * f64::EPSILON;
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
fn witness_start(pb: &WindowProblem<'_>, s: Interval) -> f64 {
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
