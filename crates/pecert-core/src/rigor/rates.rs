//! Rate formulas evaluated in interval arithmetic from proved constants.

use inari::Interval;

use super::log::{ln, ln_inv_one_minus_any};
use super::scalar::{iv, point, pow_int, sqrt_int};

/// The paper's contraction factor per window (its boxed formula, with `k²` in `K_δ` as its
/// final formula requires):
///
/// `q = 2 k λ_min(Λ) μ₁ / (1 + k √p λ_max(Λ) μ₂)²`
///
/// Enclosed over the boxes of its arguments, then intersected with `[0, 1/2]`, where `q`
/// provably lies (`(1 + x)² ≥ 4x` with `x = k√p λ_max μ₂ ≥ k λ_min μ₁`).
pub fn paper_q(
    k: Interval,
    lambda_min: Interval,
    lambda_max: Interval,
    mu1: Interval,
    mu2: Interval,
    p: usize,
) -> Interval {
    let denom = (point(1.0) + k * sqrt_int(p) * lambda_max * mu2).sqr();
    let q = point(2.0) * k * lambda_min * mu1 / denom;
    // Empty only for inconsistent inputs; the empty interval then propagates to an empty
    // rate, which the checker refuses.
    q.intersection(iv(0.0, 0.5))
}

/// `rate = ln(1/(1 − q)) / (2T)` (enclosed; empty when `q` is empty).
pub fn paper_rate(q: Interval, window: Interval) -> Interval {
    ln_inv_one_minus_any(q) / (point(2.0) * window)
}

/// The paper's envelope constant `√(λ_max / (λ_min (1 − q)))` (enclosed).
pub fn paper_constant(lambda_min: Interval, lambda_max: Interval, q: Interval) -> Interval {
    (lambda_max / (lambda_min * (point(1.0) - q))).sqrt()
}

/// A contraction `ρ` per window `T` in a metric with `c₁G₀ ⪯ P ⪯ c₂G₀`:
/// rate `r = −ln ρ / T` and constant `C = √(c₂/c₁) / ρ^w` (enclosed), `w` = [`Grid::waits`]:
/// between `t₀` and `t` at least `(t − t₀)/T − w` grid windows lie, because `δ` never grows
/// while we wait for the next grid point and after the last one (`w = 2` when the part of
/// the horizon after the last grid window is provably shorter than `T`, else `3`).
///
/// [`Grid::waits`]: super::transition::Grid::waits
pub fn contraction_rate(
    rho: f64,
    c1: f64,
    c2: f64,
    window: Interval,
    waits: u32,
) -> (Interval, Interval) {
    let r = -ln(point(rho)) / window;
    let c = (point(c2) / point(c1)).sqrt() / pow_int(point(rho), waits);
    (r, c)
}

/// The exact-gramian rate: `q = λ_min(Λ)·γ` per grid window, where `γ` is proved by
/// [`super::transition::prove_gramian`]; `V = ‖δ‖²` then shrinks by `1 − q` per window and
/// never grows between, so `‖x_T(t)‖ ≤ C e^{−r(t−t₀)} ‖x_T(t₀)‖` with
/// `r = ln(1/(1 − q))/(2T)` and `C = √(λ_max/λ_min)·(1 − q)^{−w/2}` (`w` as in
/// [`contraction_rate`]: the wait until the next grid point and the partial window at the
/// end). Returns `(q, r, C)`, empty when `q` cannot be shown `< 1`.
pub fn gramian_rate(
    gamma: f64,
    lambda_min: Interval,
    lambda_max: Interval,
    window: Interval,
    waits: u32,
) -> (Interval, Interval, Interval) {
    let q = (lambda_min * point(gamma)).intersection(iv(0.0, 1.0));
    let r = ln_inv_one_minus_any(q) / (point(2.0) * window);
    let shrink = point(1.0) - q; // 1 − q = ρ² for V = ‖δ‖²
    let c = (lambda_max / lambda_min).sqrt() / pow_int(shrink, waits).sqrt();
    (q, r, c)
}
