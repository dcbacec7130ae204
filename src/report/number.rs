//! Numbers as the reports print them: one directed-rounding core ([`round_sig`]) and the
//! styles the reports use — `d.ddddddddde±x` ([`sci`], `certify`), plain-or-exponent
//! ([`compact`], `compare`), short ([`short`], [`short_dir`], `simulate`).
//!
//! A report prints a proved lower end rounded down and an upper end rounded up, so that the
//! printed decimal still bounds the proved value: [`round_sig`] moves the nearest decimal
//! one unit at a time until it lies on the asked side, judged by parsing it back (rounding to
//! the nearest float is monotone, so a parsed value strictly below `x` is a decimal below
//! `x`), and, when it parses back to `x` itself, by comparing the decimal with the exact
//! decimal expansion of `x`.

use std::cmp::Ordering;

/// Which way to round a printed decimal.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Round {
    /// The printed decimal is `≤ x`.
    Down,
    /// The nearest decimal (ties as Rust's formatting: on the exact expansion).
    Near,
    /// The printed decimal is `≥ x`.
    Up,
}

impl Round {
    /// The rounding of `−x` that gives `−(the rounding of x)`.
    fn flip(self) -> Round {
        match self {
            Round::Down => Round::Up,
            Round::Near => Round::Near,
            Round::Up => Round::Down,
        }
    }
}

/// The decimal `m·10^(e − digits + 1)` with `digits` significant digits
/// (`10^(digits−1) ≤ m < 10^digits`, `1 ≤ digits ≤ 18`) nearest `x`, or for [`Round::Down`]
/// ([`Round::Up`]) the largest (smallest) such decimal `≤ x` (`≥ x`). `x` must be finite and
/// positive.
pub fn round_sig(x: f64, digits: usize, round: Round) -> (i64, i32) {
    debug_assert!(x.is_finite() && x > 0.0);
    let digits = digits.clamp(1, 18);
    let s = format!("{:.*e}", digits - 1, x);
    let (mant, exp) = s.split_once('e').expect("exponent form");
    let mut m: i64 = mant.replace('.', "").parse().expect("mantissa digits");
    let mut e: i32 = exp.parse().expect("exponent");
    let low = 10i64.pow(digits as u32 - 1);
    let shift = digits as i32 - 1;
    while round == Round::Down && cmp_decimal(m, e - shift, x) == Ordering::Greater {
        m -= 1;
        if m < low {
            m = 10 * low - 1;
            e -= 1;
        }
    }
    while round == Round::Up && cmp_decimal(m, e - shift, x) == Ordering::Less {
        m += 1;
        if m >= 10 * low {
            m = low;
            e += 1;
        }
    }
    (m, e)
}

/// The decimal `m·10^k` (`m > 0`) compared with `x > 0`, exactly.
fn cmp_decimal(m: i64, k: i32, x: f64) -> Ordering {
    let v = decimal_value(m, k);
    match v.partial_cmp(&x) {
        Some(Ordering::Equal) | None => cmp_exact(m, k, x),
        Some(o) => o,
    }
}

/// The float nearest `m·10^k`.
fn decimal_value(m: i64, k: i32) -> f64 {
    format!("{m}e{k}").parse().expect("decimal")
}

/// `m·10^k` compared with the exact decimal expansion of `x > 0` (at most 767 significant
/// digits for a binary64, so 800 printed digits are exact: Rust's formatting is exact).
fn cmp_exact(m: i64, k: i32, x: f64) -> Ordering {
    let s = format!("{x:.800e}");
    let (mant, exp) = s.split_once('e').expect("exponent form");
    let x_exp: i32 = exp.parse().expect("exponent");
    let x_digits = mant.replace('.', "");
    let x_digits = x_digits.trim_end_matches('0');
    let m_digits = m.to_string();
    let m_exp = k + m_digits.len() as i32 - 1;
    m_exp.cmp(&x_exp).then_with(|| {
        let m_digits = m_digits.trim_end_matches('0');
        let width = m_digits.len().max(x_digits.len());
        let pad = |d: &str| format!("{d:0<width$}");
        pad(m_digits).cmp(&pad(x_digits))
    })
}

/// `x` with `digits` significant digits in exponent form `d.ddde±x` (as Rust's `{:.*e}`),
/// rounded as asked; `0` (also for `−0`), `inf`, `-inf` and `NaN` as Rust prints them.
pub fn sci(x: f64, digits: usize, round: Round) -> String {
    let x = x + 0.0;
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let (sign, m, e) = if x < 0.0 {
        let (m, e) = round_sig(-x, digits, round.flip());
        ("-", m, e)
    } else {
        let (m, e) = round_sig(x, digits, round);
        ("", m, e)
    };
    let ds = m.to_string();
    if ds.len() == 1 {
        format!("{sign}{ds}e{e}")
    } else {
        format!("{sign}{}.{}e{e}", &ds[..1], &ds[1..])
    }
}

/// `x > 0` with `digits` significant digits, rounded as asked: plain notation in
/// `[10⁻³, 10⁴)` (`0.01234`, `12.34`), otherwise `d.ddde±x`. Anything else (`0`, negative,
/// not finite) is printed as Rust prints it, unrounded.
pub fn compact(x: f64, digits: usize, round: Round) -> String {
    let digits = digits.clamp(1, 18);
    if !(x.is_finite() && x > 0.0) {
        return format!("{}", x + 0.0);
    }
    let (m, e) = round_sig(x, digits, round);
    let ds = m.to_string();
    if (-3..4).contains(&e) {
        let decimals = (digits as i32 - 1 - e).max(0) as usize;
        format!("{:.*}", decimals, decimal_value(m, e - (digits as i32 - 1)))
    } else if digits == 1 {
        format!("{ds}e{e}")
    } else {
        format!("{}.{}e{e}", &ds[..1], &ds[1..])
    }
}

/// [`sci`] with 10 significant digits, rounded down: a proved lower end in `certify`'s report.
pub fn sig_down(x: f64) -> String {
    sci(x, 10, Round::Down)
}

/// [`sci`] with 10 significant digits, rounded up: a proved upper end in `certify`'s report.
pub fn sig_up(x: f64) -> String {
    sci(x, 10, Round::Up)
}

/// [`compact`], rounded down (the printed decimal is `≤ x`).
pub fn compact_down(x: f64, digits: usize) -> String {
    compact(x, digits, Round::Down)
}

/// [`compact`], rounded up (the printed decimal is `≥ x`).
pub fn compact_up(x: f64, digits: usize) -> String {
    compact(x, digits, Round::Up)
}

/// [`compact`], rounded to nearest.
pub fn compact_near(x: f64, digits: usize) -> String {
    compact(x, digits, Round::Near)
}

/// A short human-readable number: 4 significant digits, nearest; plain without trailing
/// zeros for `10⁻³ ≤ |x| < 10⁵`, otherwise `d.ddde±x`.
pub fn short(x: f64) -> String {
    let x = x + 0.0;
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if (1e-3..1e5).contains(&a) {
        let digits = (3 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{x:.digits$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{x:.3e}")
    }
}

/// `x` rounded outward to 4 significant digits (`up`: the printed decimal is `≥ x`,
/// otherwise `≤ x`), in the shape [`short`] gives it. The digits are printed as found, not
/// through the nearest float (which [`short`] would round again, the wrong way for a
/// subnormal).
pub fn short_dir(x: f64, up: bool) -> String {
    if x == 0.0 || !x.is_finite() {
        return short(x);
    }
    let round = if up { Round::Up } else { Round::Down };
    let (sign, m, e) = if x < 0.0 {
        let (m, e) = round_sig(-x, 4, round.flip());
        ("-", m, e)
    } else {
        let (m, e) = round_sig(x, 4, round);
        ("", m, e)
    };
    let ds = m.to_string();
    if (-3..5).contains(&e) {
        // Plain, as `short`: the digits around the decimal point, trailing zeros dropped.
        let plain = if e >= 3 {
            format!("{ds}{}", "0".repeat(e as usize - 3))
        } else if e >= 0 {
            let point = e as usize + 1;
            format!("{}.{}", &ds[..point], &ds[point..])
        } else {
            format!("0.{}{ds}", "0".repeat((-e - 1) as usize))
        };
        let plain = if plain.contains('.') {
            plain
                .trim_end_matches('0')
                .trim_end_matches('.')
                .to_string()
        } else {
            plain
        };
        format!("{sign}{plain}")
    } else {
        format!("{sign}{}.{}e{e}", &ds[..1], &ds[1..])
    }
}

/// `x` rounded to 10 significant digits, as a float (for summaries that must not flicker in
/// the last bit); `0` for `−0`, and a non-finite `x` unchanged.
pub fn sig10(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x + 0.0;
    }
    format!("{x:.9e}").parse().unwrap_or(x)
}
