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

/// `x − y` rounded down (`up = false`) or up, exactly (as interval subtraction): the rounded
/// difference `d` and its exact error by Knuth's TwoSum (`x − y = d + err`, binary64 round to
/// nearest, no overflow in the finite case), moved one float when the error points that way.
/// Not finite in, not finite out (NaN or `±∞`), which the callers map to "unknown".
pub fn sub_dir(x: f64, y: f64, up: bool) -> f64 {
    let d = x - y;
    if !d.is_finite() {
        return d;
    }
    let yy = -y;
    let bb = d - x;
    let err = (x - (d - bb)) + (yy - bb);
    if up && err > 0.0 {
        d.next_up()
    } else if !up && err < 0.0 {
        d.next_down()
    } else {
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// `sub_dir` is interval subtraction's end, bit for bit (inari rounds the ends of `x − y`
    /// outward independently), on differences of every scale, with cancellation, exact
    /// differences, subnormal results, signed zeros and overflow.
    #[test]
    fn sub_dir_is_the_interval_difference_end() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(13);
        let mut next = || rng.gen::<u64>();
        let mut cases = vec![
            (1.0, 1.0),
            (0.0, -0.0),
            (1.0, f64::EPSILON / 4.0),
            (f64::MAX, -f64::MAX),
            (f64::MIN_POSITIVE, f64::MIN_POSITIVE / 3.0),
            (0.1, 0.3),
        ];
        for _ in 0..20_000 {
            let a = f64::from_bits(next() >> 2) * if next() & 1 == 0 { 1.0 } else { -1.0 };
            // Same scale half the time (cancellation), any scale otherwise.
            let b = if next() & 1 == 0 {
                a * (1.0 + (next() >> 11) as f64 * f64::EPSILON * 1e3)
            } else {
                f64::from_bits(next() >> 2)
            };
            cases.push((a, b));
        }
        for (x, y) in cases {
            if !(x.is_finite() && y.is_finite()) {
                continue;
            }
            let d = point(x) - point(y);
            if !(x - y).is_finite() {
                // Overflow: not finite out (documented); rounded up, that is still a bound.
                assert!(!sub_dir(x, y, true).is_finite() && !sub_dir(x, y, false).is_finite());
                assert!(sub_dir(x, y, true) >= d.sup());
                continue;
            }
            assert_eq!(
                sub_dir(x, y, true).to_bits(),
                d.sup().to_bits(),
                "{x:e} − {y:e} up"
            );
            let lo = sub_dir(x, y, false);
            // inari's lower end of an exact zero difference is −0 or +0 alike.
            assert!(
                lo == d.inf() && (lo != 0.0 || d.inf() == 0.0),
                "{x:e} − {y:e} down"
            );
        }
    }
}
