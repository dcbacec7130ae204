//! Decimal numerals from input files, entered exactly.
//!
//! A decimal `s` is parsed with Rust's correctly rounded parser to the nearest binary64 `x`.
//! If the decimal *is* that binary64 value, the enclosure is the point `[x, x]` (exact);
//! otherwise the true value lies strictly between the neighbours of `x`, and the enclosure is
//! `[pred(x), succ(x)]` (enclosed, width two ulps). Exactness is decided with integer
//! arithmetic on the digits, never by a floating-point comparison.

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
    let parts = split_numeral(s).ok_or(DecimalError::NotANumber)?;
    let x: f64 = s.parse().map_err(|_| DecimalError::NotANumber)?;
    if !x.is_finite() {
        return Err(DecimalError::NotFinite);
    }
    if is_exact(&parts, x) {
        return Ok(Decimal::exact(x));
    }
    let lo = next_down(x);
    let hi = next_up(x);
    Ok(Decimal {
        nearest: x,
        enclosure: Interval::try_from((lo, hi)).map_err(|_| DecimalError::NotFinite)?,
    })
}

/// Encloses the exact value of a TOML float or integer whose source text is `raw`.
/// Integers and underscores are accepted as TOML allows.
pub fn parse_toml_number(raw: &str) -> Result<Decimal, DecimalError> {
    let cleaned: String = raw.chars().filter(|c| *c != '_').collect();
    parse_decimal(&cleaned)
}

struct Numeral<'a> {
    digits: String, // integer and fraction digits, concatenated
    frac_len: i64,
    exp: i64,
    _src: &'a str,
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
        digits: format!("{int_digits}{frac_digits}"),
        frac_len: frac_digits.len() as i64,
        exp,
        _src: s,
    })
}

/// Is the numeral's exact value the binary64 `x` (its correctly rounded parse)?
///
/// The value is `M · 10^E` with integer `M`. It is a binary64 value iff it is dyadic and fits;
/// since `x` is the correctly rounded parse, "dyadic with ≤ 53 significant bits and in range"
/// implies `x` equals it (checked below by reconstruction anyway). Dyadicity is decided exactly
/// in big-integer decimal arithmetic: `M · 10^E` with `E < 0` is dyadic iff `5^(−E)` divides `M`.
/// Numerals with more than 1200 significant digits are treated as inexact (sound: the enclosure
/// is then merely two ulps wide).
fn is_exact(n: &Numeral<'_>, x: f64) -> bool {
    let trimmed = n.digits.trim_start_matches('0');
    if x == 0.0 || trimmed.is_empty() {
        // An all-zero numeral is exactly zero; a nonzero one that underflowed to 0 is not.
        return x == 0.0 && trimmed.is_empty();
    }
    let sig = trimmed.trim_end_matches('0');
    let e10 = n.exp - n.frac_len + (trimmed.len() - sig.len()) as i64;
    if sig.len() > 1200 || e10.abs() > 400 {
        return false;
    }
    let mut m = BigDec::from_digits(sig);
    // value = m · 10^e10 = m · 5^e10 · 2^e10
    if e10 < 0 {
        for _ in 0..(-e10) {
            if !m.div_small_exact(5) {
                return false;
            }
        }
    } else {
        for _ in 0..e10 {
            m.mul_small(5);
        }
    }
    let mut e2 = e10;
    while m.div_small_exact(2) {
        e2 += 1;
    }
    let Some(mi) = m.to_u64() else { return false };
    if mi >= 1 << 53 {
        return false;
    }
    // m < 2^53 is exact in binary64; scaling by powers of two is exact unless it leaves the
    // range, which the comparison with x then catches.
    scale_pow2(mi as f64, e2) == x.abs()
}

/// A non-negative integer as decimal digits, most significant first; just enough arithmetic
/// for [`is_exact`].
struct BigDec(Vec<u8>);

impl BigDec {
    fn from_digits(s: &str) -> Self {
        BigDec(s.bytes().map(|b| b - b'0').collect())
    }
    /// Divides by `d` if it divides exactly; otherwise leaves `self` unchanged and says false.
    fn div_small_exact(&mut self, d: u32) -> bool {
        let mut q = Vec::with_capacity(self.0.len());
        let mut r = 0u32;
        for &digit in &self.0 {
            let cur = r * 10 + digit as u32;
            q.push((cur / d) as u8);
            r = cur % d;
        }
        if r != 0 {
            return false;
        }
        let lead = q.iter().position(|&v| v != 0).unwrap_or(q.len());
        q.drain(..lead);
        self.0 = q;
        true
    }
    fn mul_small(&mut self, f: u32) {
        let mut carry = 0u32;
        for digit in self.0.iter_mut().rev() {
            let cur = *digit as u32 * f + carry;
            *digit = (cur % 10) as u8;
            carry = cur / 10;
        }
        while carry > 0 {
            self.0.insert(0, (carry % 10) as u8);
            carry /= 10;
        }
    }
    fn to_u64(&self) -> Option<u64> {
        self.0
            .iter()
            .try_fold(0u64, |acc, &d| acc.checked_mul(10)?.checked_add(d as u64))
    }
}

fn scale_pow2(mut v: f64, mut e: i64) -> f64 {
    while e > 0 {
        let s = e.min(1000);
        v *= 2f64.powi(s as i32);
        e -= s;
    }
    while e < 0 {
        let s = (-e).min(1000);
        v /= 2f64.powi(s as i32);
        e += s;
    }
    v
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

    #[test]
    fn inexact_decimals_are_enclosed_by_neighbours() {
        let d = parse_decimal("0.1").unwrap();
        assert!(d.enclosure.inf() < 0.1 && 0.1 < d.enclosure.sup());
        // 0.1 = 1/10 lies strictly between the neighbours of 0.1f64 – and 0.1f64 itself is
        // above 1/10, so pred(x) < 1/10 < x.
        let d = parse_decimal("6.283185307179586").unwrap();
        assert!(d.enclosure.inf() < d.nearest && d.nearest < d.enclosure.sup());
        // A binary64 printed in full is exact.
        let d = parse_decimal("0.1000000000000000055511151231257827021181583404541015625").unwrap();
        assert!(d.enclosure.is_singleton());
        // 5e-324 is not 2^-1074 exactly: enclosed.
        let d = parse_decimal("5e-324").unwrap();
        assert!(d.enclosure.inf() <= 5e-324 && 5e-324 <= d.enclosure.sup());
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
