//! Decimal numerals from input files, entered exactly.
//!
//! A decimal `s` is parsed with Rust's correctly rounded parser to the nearest binary64 `x`.
//! If the decimal *is* that binary64 value, the enclosure is the point `[x, x]` (exact);
//! otherwise its true value lies strictly between `x` and one neighbour of `x`, and the
//! enclosure is `[pred(x), x]` or `[x, succ(x)]` (enclosed, one ulp wide: the tightest
//! binary64 interval). Which side is decided exactly, with integer arithmetic on the digits
//! and the bits of `x`, never by a floating-point comparison.

use std::cmp::Ordering;

use inari::Interval;

/// A number read from a file: the nearest binary64 (for proposals) and a rigorous enclosure
/// of the decimal's exact value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Decimal {
    /// Nearest binary64 to the decimal (round to nearest, ties to even).
    pub nearest: f64,
    /// Encloses the exact value of the decimal; a point when the decimal is a binary64 value.
    pub enclosure: Interval,
}

impl Decimal {
    /// An exact binary64 value.
    pub fn exact(x: f64) -> Decimal {
        Decimal {
            nearest: x,
            enclosure: Interval::try_from((x, x)).expect("finite"),
        }
    }
}

/// Why a numeral was refused.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum DecimalError {
    /// Not a decimal numeral (`[+-]digits[.digits][(e|E)[+-]digits]`).
    NotANumber,
    /// A NaN or infinity, spelled out or overflowing binary64.
    NotFinite,
}

/// Parses a decimal numeral and encloses its exact value (see the module doc).
///
/// Accepts `[+-]d+[.d*][(e|E)[+-]d+]` and `[+-].d+[...]`; refuses `nan`, `inf`, hex and empty
/// strings, and numerals whose magnitude overflows binary64.
pub fn parse_decimal(text: &str) -> Result<Decimal, DecimalError> {
    let s = text.trim();
    if is_plain_zero(s) {
        // Unsigned zero numerals (`0`, `0.0`, `.0`, `00.`, …): exactly 0, the commonest cell
        // of sparse signals, without the general path.
        return Ok(Decimal::exact(0.0));
    }
    let parts = split_numeral(s).ok_or(DecimalError::NotANumber)?;
    let negative = s.starts_with('-');
    let small = parts.small_significand();
    let (x, order) = match small.and_then(|(m, e)| clinger(m, e)) {
        Some((x, order)) => (if negative { -x } else { x }, Some(order)),
        None => {
            let x: f64 = s.parse().map_err(|_| DecimalError::NotANumber)?;
            (x, None)
        }
    };
    if !x.is_finite() {
        return Err(DecimalError::NotFinite);
    }
    // The exact value lies on one side of x: the enclosure is x and that neighbour.
    let above = |v_above_x: bool| {
        if v_above_x {
            (x, next_up(x))
        } else {
            (next_down(x), x)
        }
    };
    let (lo, hi) = match order.or_else(|| compare_exact(&parts, small, x)) {
        Some(Ordering::Equal) => return Ok(Decimal::exact(x)),
        // |v| > |x|: v is above x when positive, below when negative.
        Some(Ordering::Greater) => above(!negative),
        Some(Ordering::Less) => above(negative),
        None => (next_down(x), next_up(x)),
    };
    Ok(Decimal {
        nearest: x,
        enclosure: Interval::try_from((lo, hi)).map_err(|_| DecimalError::NotFinite)?,
    })
}

/// Exact powers of ten `10^k`, `k ≤ 22` (the largest binary64 powers of ten that are exact).
const POW10_EXACT: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// Clinger's fast path for `v = M · 10^{e10}` (`M ≥ 1` the significand): when `M < 2⁵³` and
/// `|e10| ≤ 22`, `M` and `P = 10^{|e10|}` are binary64 numbers, so `x = fl(M·P)` or
/// `fl(M/P)` is `v` correctly rounded — the float Rust's parser gives (W. D. Clinger, *How
/// to read floating point numbers accurately*, PLDI 1990). Which side of `x` the decimal
/// lies on, exactly, by one fused multiply–add: with `h = fl(xP)`, `l = xP − h` is a float
/// and `fma(x, P, −h)` gives it exactly (no underflow: `xP ≈ M ≥ 1`), and `h − M` is exact by
/// Sterbenz's lemma (`h` within a relative `2⁻⁵²` of `M`), so `sign((h − M) + l)` — the
/// rounded sum of two floats keeps the sign of their exact sum, and is zero only when that
/// is — is the sign of `xP − M`, and `v < x ⇔ xP > M`. For `e10 ≥ 0`, `v − x = MP − fl(MP)
/// = fma(M, P, −x)` exactly. Returns `(x, v compared with x)`; `None` outside the domain.
fn clinger(m: u64, e10: i64) -> Option<(f64, Ordering)> {
    if m == 0 || m >= 1 << 53 || e10.unsigned_abs() > 22 {
        return None;
    }
    let (mf, p) = (m as f64, POW10_EXACT[e10.unsigned_abs() as usize]);
    if e10 >= 0 {
        let x = mf * p;
        let l = mf.mul_add(p, -x); // v − x, exactly
        Some((x, l.partial_cmp(&0.0)?))
    } else {
        let x = mf / p;
        let h = x * p;
        let l = x.mul_add(p, -h);
        let d = (h - mf) + l; // sign of xP − M
        Some((x, 0.0f64.partial_cmp(&d)?))
    }
}

/// Is `s` an unsigned numeral of zeros with at most one point (`0`, `0.0`, `.00`, `0.`),
/// which [`parse_decimal`] accepts and whose value is exactly 0?
fn is_plain_zero(s: &str) -> bool {
    let b = s.as_bytes();
    b.contains(&b'0')
        && b.iter().all(|&c| c == b'0' || c == b'.')
        && b.iter().filter(|&&c| c == b'.').count() <= 1
}

/// An exact decimal `±D · 10^E` with a small integer `D` (for exact differences of times).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SmallDecimal {
    /// `D`, signed; `|D| < 10^19`.
    pub digits: i128,
    /// `E`.
    pub exp: i64,
}

impl SmallDecimal {
    /// The numeral `text` (as [`parse_decimal`] accepts it) as `D · 10^E`, when its significant digits fit (at most 19) and
    /// `|E| ≤ 340`; `None` otherwise (the caller then works with enclosures).
    pub fn parse(text: &str) -> Option<SmallDecimal> {
        let s = text.trim();
        let n = split_numeral(s)?;
        let (m, e) = match n.small_significand() {
            Some(x) => x,
            None if n.significand().is_none() => (0, 0), // zero
            None => return None,                         // too many digits
        };
        if !(-340..=340).contains(&e) {
            return None;
        }
        let sign = if s.starts_with('-') { -1 } else { 1 };
        Some(SmallDecimal {
            digits: sign * i128::from(m),
            exp: e,
        })
    }

    /// `self − other`, exactly, when it fits (`None` otherwise).
    pub fn minus(self, other: SmallDecimal) -> Option<SmallDecimal> {
        let e = self.exp.min(other.exp);
        let scale = |d: SmallDecimal| -> Option<i128> {
            d.digits
                .checked_mul(10i128.checked_pow(u32::try_from(d.exp - e).ok()?)?)
        };
        Some(SmallDecimal {
            digits: scale(self)?.checked_sub(scale(other)?)?,
            exp: e,
        })
    }

    /// The exact value, enclosed by one ulp ([`parse_decimal`] of its numeral).
    pub fn enclose(self) -> Option<Decimal> {
        parse_decimal(&format!("{}e{}", self.digits, self.exp)).ok()
    }
}

/// Encloses the exact value of a TOML float or integer whose source text is `raw`.
/// Integers and underscores are accepted as TOML allows.
pub fn parse_toml_number(raw: &str) -> Result<Decimal, DecimalError> {
    let cleaned: String = raw.chars().filter(|c| *c != '_').collect();
    parse_decimal(&cleaned)
}

struct Numeral<'a> {
    int: &'a str,
    frac: &'a str,
    exp: i64,
}

impl Numeral<'_> {
    /// The significant digits (integer and fraction digits without leading or trailing
    /// zeros) and the decimal exponent `E` of the last one: `|v| = sig · 10^E`; `None` for
    /// zero.
    fn significand(&self) -> Option<(String, i64)> {
        let all = format!("{}{}", self.int, self.frac);
        let trimmed = all.trim_start_matches('0');
        let sig = trimmed.trim_end_matches('0');
        (!sig.is_empty()).then(|| {
            let e10 = self.exp - self.frac.len() as i64 + (trimmed.len() - sig.len()) as i64;
            (sig.to_string(), e10)
        })
    }

    /// [`Numeral::significand`] as a `u64` when it has at most 19 digits (no allocation):
    /// the leading and trailing zeros found first (byte scans), then the digits between them
    /// accumulated without a test per digit (19 digits stay below `2⁶⁴`).
    fn small_significand(&self) -> Option<(u64, i64)> {
        let (int, frac) = (self.int.as_bytes(), self.frac.as_bytes());
        let digits = || int.iter().chain(frac).copied();
        let first = digits().position(|c| c != b'0')?;
        let trailing = digits().rev().position(|c| c != b'0')?;
        let len = int.len() + frac.len() - first - trailing;
        if len > 19 {
            return None;
        }
        let m = digits()
            .skip(first)
            .take(len)
            .fold(0u64, |m, c| m * 10 + u64::from(c - b'0'));
        Some((m, self.exp - frac.len() as i64 + trailing as i64))
    }
}

fn split_numeral(s: &str) -> Option<Numeral<'_>> {
    let b = s.as_bytes();
    let mut i = 0;
    if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
        i += 1;
    }
    let int_start = i;
    while i < b.len() && b[i].is_ascii_digit() {
        i += 1;
    }
    let int_digits = &s[int_start..i];
    let mut frac_digits = "";
    if i < b.len() && b[i] == b'.' {
        i += 1;
        let fs = i;
        while i < b.len() && b[i].is_ascii_digit() {
            i += 1;
        }
        frac_digits = &s[fs..i];
    }
    if int_digits.is_empty() && frac_digits.is_empty() {
        return None;
    }
    let mut exp: i64 = 0;
    if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
        i += 1;
        let es = i;
        if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
            i += 1;
        }
        let ds = i;
        while i < b.len() && b[i].is_ascii_digit() {
            i += 1;
        }
        if ds == i {
            return None;
        }
        // Exponents beyond ±10⁹ are clamped: such numerals are 0, overflow, or inexact anyway.
        exp = s[es..i].parse::<i64>().unwrap_or(if b[es] == b'-' {
            -1_000_000_000
        } else {
            1_000_000_000
        });
    }
    if i != b.len() {
        return None;
    }
    Some(Numeral {
        int: int_digits,
        frac: frac_digits,
        exp,
    })
}

/// Compares the numeral's exact value `|v|` with `|x|`, `x` its correctly rounded parse.
///
/// Write `|v| = M · 10^E` (integer `M`, its significant digits) and `|x| = m · 2^e` (integer
/// `m < 2^53`, from the bits of `x`). Multiplying both by `10^max(−E, 0) · 2^max(−e, 0)` gives
/// two integers, `M · 10^max(E, 0) · 2^max(−e, 0)` and `m · 10^max(−E, 0) · 2^max(e, 0)`,
/// compared exactly in big-integer arithmetic — never a floating-point comparison.
/// `None` (undecided; the caller then encloses by both neighbours, which is sound) for
/// numerals with more than 1200 significant digits or a decimal exponent outside
/// `[−1500, 400]`: such numerals are refused as overflowing, or lie below `2^−1074` anyway.
/// `small` is the numeral's [`Numeral::small_significand`] (computed once by [`parse_decimal`]
/// for both of its paths).
fn compare_exact(n: &Numeral<'_>, small: Option<(u64, i64)>, x: f64) -> Option<Ordering> {
    let bits = x.abs().to_bits();
    let (biased, frac) = ((bits >> 52) as i64, bits & ((1 << 52) - 1));
    let (m, e2) = if biased == 0 {
        (frac, -1074)
    } else {
        (frac | (1 << 52), biased - 1075)
    };
    if let Some((big_m, e10)) = small {
        if let Some(ord) = compare_small(big_m, e10, m, e2) {
            return Some(ord);
        }
    }
    let Some((sig, e10)) = n.significand() else {
        // An all-zero numeral is exactly zero.
        return Some(0.0f64.total_cmp(&x.abs()));
    };
    if sig.len() > 1200 || !(-1500..=400).contains(&e10) {
        return None;
    }
    let mut lhs = Big::from_decimal(&sig);
    lhs.mul_pow10(e10.max(0) as u32);
    lhs.shl((-e2).max(0) as u32);
    let mut rhs = Big::from_u64(m);
    rhs.mul_pow10((-e10).max(0) as u32);
    rhs.shl(e2.max(0) as u32);
    Some(lhs.cmp(&rhs))
}

/// [`compare_exact`]'s comparison of `M · 10^{e10}` with `m · 2^{e2}` (`M` the significand
/// `big_m`) in `u128` when both integers fit (at most 19 digits, moderate exponents: every
/// decimal a CSV writer prints from a binary64 in `[10⁻¹⁵, 10¹⁵]`, say) — the same integers
/// as the big-integer path, so the same exact answer; `None` when something would overflow.
fn compare_small(big_m: u64, e10: i64, m: u64, e2: i64) -> Option<Ordering> {
    let big_m = u128::from(big_m);
    let pow10 = |k: i64| -> Option<u128> { 10u128.checked_pow(u32::try_from(k).ok()?) };
    let shl = |v: u128, k: i64| -> Option<u128> {
        let k = u32::try_from(k).ok()?;
        (k < 128 && v.leading_zeros() >= k).then(|| v << k)
    };
    let lhs = shl(big_m.checked_mul(pow10(e10.max(0))?)?, (-e2).max(0))?;
    let rhs = shl(u128::from(m).checked_mul(pow10((-e10).max(0))?)?, e2.max(0))?;
    Some(lhs.cmp(&rhs))
}

/// A non-negative integer in base `2³²`, least significant limb first, without leading zero
/// limbs; just enough arithmetic for [`compare_exact`].
#[derive(PartialEq, Eq)]
struct Big(Vec<u32>);

impl Big {
    fn from_u64(v: u64) -> Self {
        let mut b = Big(vec![v as u32, (v >> 32) as u32]);
        b.trim();
        b
    }
    fn from_decimal(digits: &str) -> Self {
        let mut b = Big(Vec::new());
        // Nine digits at a time: 10⁹ < 2³².
        for chunk in digits.as_bytes().chunks(9) {
            let v = chunk.iter().fold(0u32, |a, &d| a * 10 + (d - b'0') as u32);
            b.mul_add_small(10u32.pow(chunk.len() as u32), v);
        }
        b
    }
    fn trim(&mut self) {
        while self.0.last() == Some(&0) {
            self.0.pop();
        }
    }
    fn mul_add_small(&mut self, f: u32, add: u32) {
        let mut carry = add as u64;
        for limb in self.0.iter_mut() {
            let cur = *limb as u64 * f as u64 + carry;
            *limb = cur as u32;
            carry = cur >> 32;
        }
        if carry > 0 {
            self.0.push(carry as u32);
        }
        self.trim();
    }
    fn mul_pow10(&mut self, mut k: u32) {
        while k > 0 {
            let s = k.min(9);
            self.mul_add_small(10u32.pow(s), 0);
            k -= s;
        }
    }
    fn shl(&mut self, bits: u32) {
        if self.0.is_empty() {
            return;
        }
        let (limbs, rem) = ((bits / 32) as usize, bits % 32);
        if rem > 0 {
            let mut carry = 0u32;
            for limb in self.0.iter_mut() {
                let cur = ((*limb as u64) << rem) | carry as u64;
                *limb = cur as u32;
                carry = (cur >> 32) as u32;
            }
            if carry > 0 {
                self.0.push(carry);
            }
        }
        self.0.splice(0..0, std::iter::repeat_n(0, limbs));
    }
}

impl PartialOrd for Big {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Big {
    fn cmp(&self, other: &Self) -> Ordering {
        self.0
            .len()
            .cmp(&other.0.len())
            .then_with(|| self.0.iter().rev().cmp(other.0.iter().rev()))
    }
}

/// The largest binary64 strictly below finite `x`.
pub fn next_down(x: f64) -> f64 {
    -next_up(-x)
}

/// The smallest binary64 strictly above finite `x`.
pub fn next_up(x: f64) -> f64 {
    if x == 0.0 {
        return f64::from_bits(1);
    }
    let b = x.to_bits();
    if x > 0.0 {
        f64::from_bits(b + 1)
    } else {
        f64::from_bits(b - 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn exact_decimals_are_points() {
        for s in [
            "0", "1", "-2.5", "0.125", "6.0", "1e3", "125e-3", "0.5e1", "-0.0",
        ] {
            let d = parse_decimal(s).unwrap();
            assert!(d.enclosure.is_singleton(), "{s}");
            assert_eq!(d.enclosure.inf(), s.parse::<f64>().unwrap(), "{s}");
        }
        for s in ["0.1", "0.3", "1.1", "1e-5", "3.14159", "1024e-3"] {
            assert!(!parse_decimal(s).unwrap().enclosure.is_singleton(), "{s}");
        }
    }

    /// The zero fast path takes exactly the unsigned all-zero numerals (exact +0), and the
    /// general path keeps everything else, zeros included (`-0.0`, `0e5`) and refusals.
    #[test]
    fn zero_numerals() {
        for s in ["0", "0.0", ".0", "00.", "000.000", " 0.0 "] {
            assert!(is_plain_zero(s.trim()), "{s}");
            let d = parse_decimal(s).unwrap();
            assert_eq!(d, Decimal::exact(0.0), "{s}");
            assert!(d.nearest.is_sign_positive(), "{s}");
        }
        for s in ["-0.0", "+0", "0e5", "0.01", "10", "0.0.0", ".", "", "0x0"] {
            assert!(!is_plain_zero(s), "{s}");
        }
        assert!(parse_decimal("0e5").unwrap().enclosure.is_singleton());
        assert!(parse_decimal("-0.0").unwrap().nearest.is_sign_negative());
        for s in ["0.0.0", ".", "", "0x0"] {
            assert!(parse_decimal(s).is_err(), "{s}");
        }
    }

    #[test]
    fn inexact_decimals_are_enclosed_by_neighbours() {
        let d = parse_decimal("0.1").unwrap();
        // 0.1f64 itself is above 1/10, so pred(x) < 1/10 < x = the upper end.
        assert!(d.enclosure.inf() < 0.1 && 0.1 == d.enclosure.sup());
        let d = parse_decimal("6.283185307179586").unwrap();
        assert!(d.enclosure.inf() <= d.nearest && d.nearest <= d.enclosure.sup());
        assert!(!d.enclosure.is_singleton());
        // A binary64 printed in full is exact.
        let d = parse_decimal("0.1000000000000000055511151231257827021181583404541015625").unwrap();
        assert!(d.enclosure.is_singleton());
        // 5e-324 is not 2^-1074 exactly: enclosed.
        let d = parse_decimal("5e-324").unwrap();
        assert!(d.enclosure.inf() <= 5e-324 && 5e-324 <= d.enclosure.sup());
    }

    /// `(negative, significant digits, exponent)` with value `±0.d₁d₂… · 10^exponent`, from a
    /// plain or scientific numeral; zero is `(false, "", 0)`.
    fn exact_parts(s: &str) -> (bool, String, i64) {
        let (neg, s) = match s.strip_prefix('-') {
            Some(r) => (true, r),
            None => (false, s.strip_prefix('+').unwrap_or(s)),
        };
        let (mant, exp) = match s.find(['e', 'E']) {
            Some(i) => (&s[..i], s[i + 1..].parse::<i64>().unwrap()),
            None => (s, 0),
        };
        let (int, frac) = mant.split_once('.').unwrap_or((mant, ""));
        let all = format!("{int}{frac}");
        let lead = all.len() - all.trim_start_matches('0').len();
        let digits = all.trim_matches('0').to_string();
        if digits.is_empty() {
            return (false, String::new(), 0);
        }
        (neg, digits, int.len() as i64 - lead as i64 + exp)
    }

    /// Exact comparison of two numerals, by their digits (independent of `compare_exact`).
    fn cmp_numerals(a: &str, b: &str) -> Ordering {
        let (na, da, ea) = exact_parts(a);
        let (nb, db, eb) = exact_parts(b);
        let mag = |d: &str, e: i64| (!d.is_empty(), e);
        let abs = if da.is_empty() || db.is_empty() {
            (!da.is_empty()).cmp(&!db.is_empty())
        } else {
            mag(&da, ea).cmp(&mag(&db, eb)).then_with(|| {
                let w = da.len().max(db.len());
                format!("{da:0<w$}").cmp(&format!("{db:0<w$}"))
            })
        };
        match (na && !da.is_empty(), nb && !db.is_empty()) {
            (false, false) => abs,
            (true, true) => abs.reverse(),
            (false, true) => Ordering::Greater,
            (true, false) => Ordering::Less,
        }
    }

    /// The exact decimal expansion of a binary64 (at most 767 significant digits: 1100 is exact).
    fn exact_text(x: f64) -> String {
        format!("{x:.1100e}")
    }

    fn assert_tight(s: &str) {
        let d = parse_decimal(s).unwrap();
        let (lo, hi) = (d.enclosure.inf(), d.enclosure.sup());
        assert_ne!(
            cmp_numerals(&exact_text(lo), s),
            Ordering::Greater,
            "{s}: lower end {lo:e} is above the decimal"
        );
        assert_ne!(
            cmp_numerals(&exact_text(hi), s),
            Ordering::Less,
            "{s}: upper end {hi:e} is below the decimal"
        );
        if lo == hi {
            assert_eq!(cmp_numerals(&exact_text(lo), s), Ordering::Equal, "{s}");
        } else {
            assert_eq!(
                hi,
                next_up(lo),
                "{s}: [{lo:e}, {hi:e}] is wider than one ulp"
            );
            assert!(lo == d.nearest || hi == d.nearest, "{s}");
        }
    }

    #[test]
    fn inexact_decimals_are_enclosed_by_one_ulp() {
        // 0.1f64 is above 1/10: the tight enclosure is [pred(0.1), 0.1].
        let d = parse_decimal("0.1").unwrap();
        assert_eq!(
            (d.enclosure.inf(), d.enclosure.sup()),
            (0.09999999999999999, 0.1)
        );
        // 0.3f64 is below 3/10.
        let d = parse_decimal("0.3").unwrap();
        assert_eq!((d.enclosure.inf(), d.enclosure.sup()), (0.3, next_up(0.3)));
        let d = parse_decimal("-0.1").unwrap();
        assert_eq!(
            (d.enclosure.inf(), d.enclosure.sup()),
            (-0.1, -0.09999999999999999)
        );
        for s in [
            "0.1",
            "-0.1",
            "0.3",
            "1.1",
            "1e-5",
            "3.14159",
            "6.283185307179586",
            "1e-320",
            "5e-324",
            "2e-324",
            "1e-400",
            "-1e-400",
            "1.7976931348623157e308",
            "123456789e-30",
            "0.30000000000000004",
            "9007199254740993",
            "1e22",
            "1e23",
            "0.0000",
            "1024e-3",
        ] {
            assert_tight(s);
        }
    }

    /// A seeded xorshift generator: `next(k)` is uniform-ish in `0..k`.
    fn xorshift(mut state: u64) -> impl FnMut(u64) -> u64 {
        move |k: u64| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state % k
        }
    }

    /// The `u128` path against the big-integer path, on the CSV-like numerals it serves
    /// (up to 19 digits, small exponents) and on the edges of where it gives up.
    #[test]
    fn small_significand_is_the_significand() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let digit = |rng: &mut ChaCha8Rng| {
            // Zeros often, so that leading, inner and trailing runs occur.
            if rng.gen_range(0..3) == 0 {
                '0'
            } else {
                char::from(b'0' + rng.gen_range(0..10u8))
            }
        };
        for _ in 0..20_000 {
            let int: String = (0..rng.gen_range(0..12)).map(|_| digit(&mut rng)).collect();
            let frac: String = (0..rng.gen_range(0..24)).map(|_| digit(&mut rng)).collect();
            if int.is_empty() && frac.is_empty() {
                continue;
            }
            let text = format!("{int}.{frac}e{}", rng.gen_range(-30..30));
            let n = split_numeral(&text).expect("a numeral");
            let want = n
                .significand()
                .filter(|(sig, _)| sig.len() <= 19)
                .map(|(sig, e)| (sig.parse::<u64>().expect("19 digits fit"), e));
            assert_eq!(n.small_significand(), want, "{text}");
        }
    }

    #[test]
    fn small_comparison_agrees_with_big_integers() {
        let mut next = xorshift(0x2545_f491_4f6c_dd1d);
        let mut decided = 0;
        for _ in 0..20_000 {
            let len = 1 + next(19) as usize;
            let sig: String = (0..len)
                .map(|i| (b'0' + (next(9) + u64::from(i == 0 || i + 1 == len)) as u8) as char)
                .collect();
            let e10 = next(60) as i64 - 40;
            let v: f64 = format!("{sig}e{e10}").parse().unwrap();
            // x: v itself or a neighbour, so every ordering occurs.
            let x = match next(3) {
                0 => v,
                1 => next_up(v),
                _ => next_down(v),
            };
            let bits = x.to_bits();
            let (biased, frac) = ((bits >> 52) as i64, bits & ((1 << 52) - 1));
            let (m, e2) = (frac | (1 << 52), biased - 1075);
            let numeral = format!("{sig}e{e10}");
            let n = split_numeral(&numeral).expect("a numeral");
            assert_eq!(
                n.small_significand().map(|(_, e)| e),
                n.significand().map(|(_, e)| e)
            );
            let (small, e) = n.small_significand().expect("19 digits at most");
            assert_eq!(small.to_string(), n.significand().expect("nonzero").0);
            let Some(fast) = compare_small(small, e, m, e2) else {
                continue;
            };
            decided += 1;
            let mut lhs = Big::from_decimal(&sig);
            lhs.mul_pow10(e10.max(0) as u32);
            lhs.shl((-e2).max(0) as u32);
            let mut rhs = Big::from_u64(m);
            rhs.mul_pow10((-e10).max(0) as u32);
            rhs.shl(e2.max(0) as u32);
            assert_eq!(fast, lhs.cmp(&rhs), "{sig}e{e10} against {x:e}");
        }
        assert!(decided > 10_000, "the fast path decided only {decided}");
    }

    /// Clinger's fast path (significands below 2⁵³, exponents within ±22: most CSV cells)
    /// against Rust's parser for the float and the independent exact comparison of
    /// [`assert_tight`] for the enclosure, on random numerals of that domain and on its
    /// edges (2⁵³ − 1, 10^±22, exact binary fractions, integers).
    #[test]
    fn clinger_fast_path_is_exact() {
        let mut next = xorshift(0x51_7cc1_b727_220a);
        let mut fast = 0;
        let mut numerals: Vec<String> = (0..20_000)
            .map(|_| {
                let len = 1 + next(16) as usize;
                let digits: String = (0..len).map(|_| (b'0' + next(10) as u8) as char).collect();
                let point = next(len as u64 + 1) as usize;
                let exp = next(30) as i64 - 15;
                let sign = if next(2) == 0 { "" } else { "-" };
                format!("{sign}{}.{}e{exp}", &digits[..point], &digits[point..])
                    .replace(".e", ".0e")
            })
            .map(|s| {
                if s.starts_with('.') || s.starts_with("-.") {
                    s.replacen('.', "0.", 1)
                } else {
                    s
                }
            })
            .collect();
        numerals.extend(
            [
                "9007199254740991",
                "9007199254740991e-22",
                "9007199254740991e22",
                "9007199254740992",
                "1e22",
                "1e-22",
                "1e23",
                "0.5",
                "0.125",
                "0.1",
                "0.3",
                "3",
                "4503599627370497.5",
                "0.7577696378047726",
                "1.9320526712371926",
            ]
            .map(String::from),
        );
        for s in &numerals {
            let n = split_numeral(s).expect("a numeral");
            if let Some((m, e)) = n.small_significand() {
                if let Some((x, order)) = clinger(m, e) {
                    fast += 1;
                    let want: f64 = s.trim_start_matches('-').parse().unwrap();
                    assert_eq!(x.to_bits(), want.to_bits(), "{s}");
                    assert_eq!(Some(order), compare_exact(&n, Some((m, e)), x), "{s}");
                }
            }
            assert_eq!(
                parse_decimal(s).unwrap().nearest,
                s.parse::<f64>().unwrap(),
                "{s}"
            );
            assert_tight(s);
        }
        assert!(fast > 10_000, "the fast path took only {fast}");
    }

    #[test]
    fn differences_of_decimals_are_exact() {
        let d = |s: &str| SmallDecimal::parse(s).expect("small");
        // 0.3 − 0.1 = 0.2 exactly, while the binary64 difference is not 0.2.
        let h = d("0.3").minus(d("0.1")).unwrap().enclose().unwrap();
        assert_eq!(h, parse_decimal("0.2").unwrap());
        assert_ne!(0.3 - 0.1, 0.2);
        let h = d("100.01").minus(d("99.99e0")).unwrap().enclose().unwrap();
        assert_eq!(h, parse_decimal("0.02").unwrap());
        assert_eq!(
            d("-1.5e2")
                .minus(d("0"))
                .unwrap()
                .enclose()
                .unwrap()
                .nearest,
            -150.0
        );
        assert_eq!(d("0.000"), SmallDecimal { digits: 0, exp: 0 });
        assert!(SmallDecimal::parse("1.00000000000000000001").is_none());
        assert!(SmallDecimal::parse("1e400").is_none());
        // Too far apart to scale in i128: no exact difference (the caller falls back).
        assert!(d("1e300").minus(d("1e-30")).is_none());
    }

    /// Seeded random numerals of every shape: every enclosure contains the decimal and is one
    /// ulp wide (or a point exactly when the decimal is a binary64).
    #[test]
    fn random_decimals_are_enclosed_tightly() {
        let mut next = xorshift(0x9e37_79b9_7f4a_7c15);
        for _ in 0..3000 {
            let digits: String = (0..1 + next(25))
                .map(|_| (b'0' + next(10) as u8) as char)
                .collect();
            let point = next(digits.len() as u64 + 1) as usize;
            let exp = next(640) as i64 - 330;
            let sign = if next(2) == 0 { "" } else { "-" };
            let s = format!("{sign}{}.{}e{exp}", &digits[..point], &digits[point..]);
            let s = if s.contains(".e") {
                s.replace(".e", ".0e")
            } else {
                s
            };
            let s = if s.starts_with('.') || s.starts_with("-.") {
                s.replacen('.', "0.", 1)
            } else {
                s
            };
            if s.parse::<f64>().is_ok_and(f64::is_finite) {
                assert_tight(&s);
            }
        }
    }

    #[test]
    fn refuses_non_numbers() {
        for s in [
            "",
            "nan",
            "NaN",
            "inf",
            "-infinity",
            "1.2.3",
            "0x10",
            "1e",
            "abc",
            ".",
        ] {
            assert!(parse_decimal(s).is_err(), "{s}");
        }
        assert_eq!(parse_decimal("1e400"), Err(DecimalError::NotFinite));
    }
}
