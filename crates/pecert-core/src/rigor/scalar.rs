//! Scalar interval helpers.

use inari::Interval;

/// The point interval `[x, x]` (exact). Panics only on NaN/∞, which never reach here.
pub fn point(x: f64) -> Interval {
    Interval::try_from((x, x)).expect("finite point")
}

/// `[a, b]` (exact). Requires `a ≤ b`, both finite.
pub fn iv(a: f64, b: f64) -> Interval {
    Interval::try_from((a, b)).expect("ordered finite bounds")
}

/// `[−r, r]` for `r ≥ 0`.
pub fn pm(r: f64) -> Interval {
    iv(-r, r)
}

/// The interval `[max(0, lo), hi]`: the part of `x` that is non-negative (exact).
/// Used when a quantity is known to be ≥ 0 by a mathematical argument.
pub fn clamp_nonneg(x: Interval) -> Interval {
    iv(x.inf().max(0.0), x.sup().max(0.0))
}

/// `√x` enclosed (inari's correctly rounded sqrt), for `x ≥ 0`.
pub fn sqrt(x: Interval) -> Interval {
    x.sqrt()
}

/// Enclosure of `√n` for an integer `n`.
pub fn sqrt_int(n: usize) -> Interval {
    point(n as f64).sqrt()
}

/// `x^n` by repeated multiplication (enclosed; inari's `powi` needs MPFR).
pub fn pow_int(x: Interval, n: u32) -> Interval {
    (0..n).fold(point(1.0), |acc, _| acc * x)
}
