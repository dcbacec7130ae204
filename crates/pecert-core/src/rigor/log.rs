//! Natural logarithms enclosed with `+ − × ÷` only (inari without MPFR has no `ln`).

use inari::Interval;

use super::scalar::{iv, point};

/// Number of series terms; with `|z| ≤ 3 − 2√2 < 0.1716` the tail after 14 terms is below
/// `0.1716^29 / 29 < 10^-23`, far under one ulp of the result.
const ATANH_TERMS: usize = 14;

/// An enclosure of `ln a` for one finite `a > 0` (enclosed).
///
/// Write `a = m · 2^e` with `m ∈ [1/√2, √2]` (exact scaling by a power of two). Then
/// `ln a = e · ln 2 + 2 atanh z` with `z = (m − 1)/(m + 1)`, `|z| ≤ 3 − 2√2`, and
/// `atanh z = Σ_{k≥0} z^{2k+1}/(2k+1)`; the tail after `K` terms is bounded in magnitude by
/// `|z|^{2K+1} / ((2K+1)(1 − z²))`, added as `[−t, t]`. `ln 2` is inari's enclosure.
fn ln_point(a: f64) -> Interval {
    assert!(a > 0.0 && a.is_finite());
    let (mut m, mut e) = frexp(a); // a = m·2^e, m ∈ [0.5, 1)
    if m < std::f64::consts::FRAC_1_SQRT_2 {
        m *= 2.0;
        e -= 1;
    }
    let mi = point(m);
    let z = (mi - point(1.0)) / (mi + point(1.0));
    let z2 = z.sqr();
    let mut term = z; // z^{2k+1}
    let mut sum = point(0.0);
    for k in 0..ATANH_TERMS {
        sum = sum + term / point((2 * k + 1) as f64);
        term = term * z2;
    }
    let zmag = z.mag();
    let zm = point(zmag);
    // |z|^{2K+1}: the next odd power, bounded with the magnitude.
    let mut tail_num = zm;
    for _ in 0..ATANH_TERMS {
        tail_num = tail_num * zm.sqr();
    }
    let tail = tail_num / (point((2 * ATANH_TERMS + 1) as f64) * (point(1.0) - zm.sqr()));
    let t = tail.sup();
    let atanh = sum + iv(-t, t);
    point(e as f64) * Interval::LN_2 + point(2.0) * atanh
}

/// Splits finite `a > 0` as `m · 2^e`, `m ∈ [0.5, 1)` (exact).
fn frexp(a: f64) -> (f64, i32) {
    let mut x = a;
    let mut e = 0;
    // Bring subnormals into the normal range first (exact).
    if x < f64::MIN_POSITIVE {
        x *= 2f64.powi(64);
        e -= 64;
    }
    let bits = x.to_bits();
    let exp = ((bits >> 52) & 0x7ff) as i32 - 1022;
    let m = f64::from_bits((bits & !(0x7ffu64 << 52)) | (1022u64 << 52));
    (m, e + exp)
}

/// Enclosure of `ln x` for an interval `x` with `x.inf() > 0` (enclosed; `ln` is increasing,
/// so the enclosure is `[lo(ln x.inf), hi(ln x.sup)]`).
pub fn ln(x: Interval) -> Interval {
    assert!(x.inf() > 0.0, "ln of a non-positive interval");
    let lo = ln_point(x.inf()).inf();
    let hi = ln_point(x.sup()).sup();
    iv(lo, hi)
}

/// Enclosure of `ln(1/(1 − q))` for `q ⊆ [0, 1/2]` (enclosed).
///
/// `ln(1/(1−q)) = Σ_{j≥1} q^j / j`, all terms non-negative; the tail after `J` terms lies in
/// `[0, q^{J+1} / ((J+1)(1−q))]`. For small `q` this keeps full relative accuracy, which
/// `−ln(1−q)` would lose.
pub fn ln_inv_one_minus(q: Interval) -> Interval {
    assert!(q.inf() >= 0.0 && q.sup() <= 0.5, "q outside [0, 1/2]");
    let mut sum = point(0.0);
    let mut pow = q;
    let mut j = 1usize;
    loop {
        sum = sum + pow / point(j as f64);
        pow = pow * q;
        j += 1;
        // Stop when the next term is below 2^-60 of the sum, or after 80 terms (q ≤ 1/2).
        if pow.sup() <= sum.inf() * 1e-18 || j > 80 {
            break;
        }
    }
    let tail = pow / (point(j as f64) * (point(1.0) - q));
    sum + iv(0.0, tail.sup())
}

/// Enclosure of `ln(1/(1 − q))` for `q ⊆ [0, 1)` (enclosed): the series of
/// [`ln_inv_one_minus`] when `q ≤ 1/2`, otherwise `−ln(1 − q)` with [`ln`]. Refuses (returns
/// the empty interval) when `q` may reach 1 or is negative.
pub fn ln_inv_one_minus_any(q: Interval) -> Interval {
    if q.is_empty() || !(q.inf() >= 0.0) || !(q.sup() < 1.0) {
        return Interval::EMPTY;
    }
    if q.sup() <= 0.5 {
        return ln_inv_one_minus(q);
    }
    let one_minus = point(1.0) - q;
    if !(one_minus.inf() > 0.0) {
        return Interval::EMPTY;
    }
    -ln(one_minus)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ln_encloses_std_ln() {
        for &a in &[
            1e-300, 1e-12, 0.001, 0.5, 0.7, 1.0, 1.5, 2.0, 10.0, 1e10, 3e300,
        ] {
            let e = ln(point(a));
            let f = a.ln();
            // std's ln is accurate to < 1 ulp; the enclosure must be within a few ulps of it.
            assert!(
                e.inf() <= f + f.abs() * 1e-15 && f - f.abs() * 1e-15 <= e.sup(),
                "{a}"
            );
            assert!(e.wid() <= 8.0 * f64::EPSILON * f.abs().max(1.0), "{a}");
        }
        assert!(ln(point(1.0)).contains(0.0));
    }

    #[test]
    fn ln_inv_one_minus_matches_series_identity() {
        for &q in &[0.0, 1e-12, 1e-5, 0.1, 0.25, 0.5] {
            let e = ln_inv_one_minus(point(q));
            let f = -(-q as f64).ln_1p();
            assert!(
                e.inf() <= f * (1.0 + 1e-14) && f * (1.0 - 1e-14) <= e.sup(),
                "{q}"
            );
        }
    }
}
