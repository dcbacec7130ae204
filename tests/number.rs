//! The reports' number formatter (`report::number`): every directed decimal is on its side of
//! the value and the tightest such decimal, judged by exact integer arithmetic on the binary64
//! (`mant·2^exp`) and the decimal (`digits·10^k`) — not by the formatter's own parse-back —
//! on random values and the edge cases (short decimals such as 0.3 whose nearest decimal
//! parses back to the value itself, carries to a new power of ten, subnormals, extremes).

use std::cmp::Ordering;

use pecert::report::number::{compact, round_sig, sci, short, short_dir, sig_down, sig_up, Round};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A natural number in base 2³², least significant limb first (no leading zero limbs).
#[derive(Clone, Debug, PartialEq, Eq)]
struct Big(Vec<u32>);

impl Big {
    fn from_u64(v: u64) -> Big {
        let mut b = Big(vec![v as u32, (v >> 32) as u32]);
        b.trim();
        b
    }
    fn trim(&mut self) {
        while self.0.last() == Some(&0) {
            self.0.pop();
        }
    }
    fn mul_small(&mut self, f: u32) {
        let mut carry = 0u64;
        for limb in self.0.iter_mut() {
            let v = *limb as u64 * f as u64 + carry;
            *limb = v as u32;
            carry = v >> 32;
        }
        if carry > 0 {
            self.0.push(carry as u32);
        }
        self.trim();
    }
    /// `self·base^exp`, in factors `base^c` that fit a limb.
    fn times_pow(mut self, base: u32, mut exp: u32) -> Big {
        let chunk = (31.0 / (base as f64).log2()).floor() as u32;
        while exp > 0 {
            let c = exp.min(chunk);
            self.mul_small(base.pow(c));
            exp -= c;
        }
        self
    }
    fn cmp(&self, o: &Big) -> Ordering {
        self.0
            .len()
            .cmp(&o.0.len())
            .then_with(|| self.0.iter().rev().cmp(o.0.iter().rev()))
    }
}

/// `m·10^k` compared with the finite, positive binary64 `x`, exactly.
fn cmp_exact(m: u64, k: i32, x: f64) -> Ordering {
    assert!(x.is_finite() && x > 0.0);
    let bits = x.to_bits();
    let raw_exp = ((bits >> 52) & 0x7ff) as i32;
    let frac = bits & ((1u64 << 52) - 1);
    let (mant, exp2) = if raw_exp == 0 {
        (frac, -1074)
    } else {
        (frac | (1u64 << 52), raw_exp - 1075)
    };
    // m·10^k·2^{−exp2} against mant·2^{exp2}·10^{−k}, each with non-negative exponents only.
    let lhs = Big::from_u64(m)
        .times_pow(10, k.max(0) as u32)
        .times_pow(2, (-exp2).max(0) as u32);
    let rhs = Big::from_u64(mant)
        .times_pow(2, exp2.max(0) as u32)
        .times_pow(10, (-k).max(0) as u32);
    lhs.cmp(&rhs)
}

/// A printed decimal (`-1.234e-5`, `0.01234`, `1234`) as its sign, digits and exponent `k`
/// (the value is `±digits·10^k`), parsed here without going through a float.
fn parse_decimal(s: &str) -> (bool, u64, i32) {
    let (neg, s) = match s.strip_prefix('-') {
        Some(rest) => (true, rest),
        None => (false, s),
    };
    let (mant, exp) = match s.split_once('e') {
        Some((m, e)) => (m, e.parse::<i32>().expect("exponent")),
        None => (s, 0),
    };
    let (int, frac) = mant.split_once('.').unwrap_or((mant, ""));
    assert!(
        int.chars().chain(frac.chars()).all(|c| c.is_ascii_digit()),
        "not a decimal: {s}"
    );
    let digits: u64 = format!("{int}{frac}").parse().expect("digits");
    (neg, digits, exp - frac.len() as i32)
}

/// Values that exercise the formatter: random mantissas over the whole exponent range,
/// subnormals, short decimals and their float neighbours, powers of two and ten, and values
/// next to a carry into the next power of ten.
fn samples() -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(0x6e75_6d62_6572);
    let mut v = Vec::new();
    for _ in 0..1500 {
        let m: f64 = rng.gen_range(1.0..10.0);
        let e: i32 = rng.gen_range(-300..300);
        v.push(m * 10f64.powi(e));
    }
    for _ in 0..200 {
        v.push(f64::from_bits(rng.gen_range(1..(1u64 << 52))));
    }
    for j in 1..400u32 {
        let short = j as f64 / 10f64.powi((j % 7) as i32);
        v.extend([short, next(short, -1), next(short, 1)]);
    }
    for p in -20..20 {
        let ten = 10f64.powi(p);
        v.extend([2f64.powi(p * 3), ten, next(ten, -1), next(ten, 1)]);
        v.extend([9.9995 * ten, 9.99999999995 * ten, 0.99999999995 * ten]);
    }
    v.extend([
        f64::MIN_POSITIVE,
        f64::from_bits(1),
        f64::MAX,
        0.1,
        0.2,
        0.3,
        1.0 / 3.0,
        2.0 / 3.0,
        std::f64::consts::PI,
        std::f64::consts::E,
    ]);
    v
}

/// The float `steps` ulps above (`> 0`) or below `x > 0`.
fn next(x: f64, steps: i64) -> f64 {
    f64::from_bits((x.to_bits() as i64 + steps) as u64)
}

#[test]
fn directed_rounding_is_on_its_side_and_tightest() {
    for x in samples() {
        for digits in [1usize, 2, 4, 6, 10, 15, 17] {
            for round in [Round::Down, Round::Up, Round::Near] {
                let (m, e) = round_sig(x, digits, round);
                let low = 10u64.pow(digits as u32 - 1);
                let m = u64::try_from(m).unwrap();
                assert!(
                    (low..10 * low).contains(&m),
                    "{x:e}, {digits} digits: mantissa {m}"
                );
                let k = e - (digits as i32 - 1);
                // The neighbouring decimals with as many significant digits.
                let below = if m == low {
                    (10 * low - 1, k - 1)
                } else {
                    (m - 1, k)
                };
                let above = (m + 1, k);
                match round {
                    Round::Down => {
                        assert_ne!(cmp_exact(m, k, x), Ordering::Greater, "{x:e} down");
                        assert_eq!(cmp_exact(above.0, above.1, x), Ordering::Greater);
                    }
                    Round::Up => {
                        assert_ne!(cmp_exact(m, k, x), Ordering::Less, "{x:e} up");
                        assert_eq!(cmp_exact(below.0, below.1, x), Ordering::Less);
                    }
                    // The nearest decimal is between the two directed ones.
                    Round::Near => {
                        assert_ne!(cmp_exact(below.0, below.1, x), Ordering::Greater);
                        assert_ne!(cmp_exact(above.0, above.1, x), Ordering::Less);
                    }
                }
            }
        }
    }
}

#[test]
fn short_decimals_are_not_taken_for_their_float() {
    // 0.3 parses back to the float 0.299999999999999988…, which is below 0.3: rounded down
    // it is not "0.3". 0.5 is exact, so it is its own bound both ways.
    assert_eq!(compact(0.3, 4, Round::Down), "0.2999");
    assert_eq!(compact(0.3, 4, Round::Up), "0.3000");
    assert_eq!(compact(0.5, 4, Round::Down), "0.5000");
    assert_eq!(compact(0.5, 4, Round::Up), "0.5000");
    assert_eq!(sig_down(0.1), "1.000000000e-1");
    assert_eq!(sig_up(0.1), "1.000000001e-1");
    assert_eq!(short_dir(0.3, false), "0.2999");
    assert_eq!(short_dir(0.3, true), "0.3");
}

/// Checks that `printed` is a decimal on the `round` side of `x` (any sign).
fn check_side(printed: &str, x: f64, round: Round) {
    let (neg, digits, k) = parse_decimal(printed);
    assert_eq!(neg, x < 0.0, "{printed} for {x:e}");
    let c = cmp_exact(digits, k, x.abs());
    let c = if neg { c.reverse() } else { c };
    match round {
        Round::Down => assert_ne!(c, Ordering::Greater, "{printed} > {x:e}"),
        Round::Up => assert_ne!(c, Ordering::Less, "{printed} < {x:e}"),
        Round::Near => {}
    }
}

#[test]
fn every_style_prints_a_decimal_on_its_side() {
    for x in samples() {
        for x in [x, -x] {
            for round in [Round::Down, Round::Up] {
                let s = sci(x, 10, round);
                check_side(&s, x, round);
                // d.ddddddddde±x: ten significant digits.
                let (_, digits, _) = parse_decimal(&s);
                assert_eq!(digits.to_string().len(), 10, "{s}");
                check_side(&short_dir(x, round == Round::Up), x, round);
                if x > 0.0 {
                    for d in [1, 4, 10] {
                        let c = compact(x, d, round);
                        check_side(&c, x, round);
                        let (_, digits, _) = parse_decimal(&c);
                        let significant = digits.to_string().trim_end_matches('0').len();
                        assert!(significant <= d, "{c}: {d} digits");
                    }
                }
            }
        }
    }
    check_side(&sig_down(-2.5e-7), -2.5e-7, Round::Down);
    check_side(&sig_up(-2.5e-7), -2.5e-7, Round::Up);
}

#[test]
fn styles_keep_their_shapes() {
    // Plain notation in [10⁻³, 10⁴) for compare, exponent form outside it.
    assert_eq!(compact(0.0012345, 4, Round::Up), "0.001235");
    assert_eq!(compact(12.5, 4, Round::Near), "12.50");
    assert_eq!(compact(1234.5, 4, Round::Down), "1234");
    assert_eq!(compact(12345.0, 4, Round::Up), "1.235e4");
    assert_eq!(compact(9999.5, 4, Round::Up), "1.000e4");
    assert_eq!(compact(0.00012345, 2, Round::Down), "1.2e-4");
    assert_eq!(compact(2f64.powi(-30), 1, Round::Down), "9e-10");
    // Zero, negatives and non-finite values are not rounded by the compact style.
    assert_eq!(compact(0.0, 4, Round::Up), "0");
    assert_eq!(compact(-0.0, 4, Round::Up), "0");
    assert_eq!(compact(-1.5, 4, Round::Up), "-1.5");
    assert_eq!(compact(f64::INFINITY, 4, Round::Up), "inf");
    // The exponent style: ten digits, −0 as 0, non-finite as Rust prints them.
    assert_eq!(sci(-0.0, 10, Round::Down), "0");
    assert_eq!(sci(f64::NAN, 10, Round::Down), "NaN");
    assert_eq!(sci(f64::NEG_INFINITY, 10, Round::Up), "-inf");
    assert_eq!(sci(9.9999999999, 10, Round::Up), "1.000000000e1");
    assert_eq!(sci(1.00000000001, 10, Round::Down), "1.000000000e0");
    // Short: four digits, no trailing zeros in plain notation.
    assert_eq!(short(0.0), "0");
    assert_eq!(short(2.5), "2.5");
    assert_eq!(short(-1234.56), "-1235");
    assert_eq!(short(123456.0), "1.235e5");
    assert_eq!(short_dir(2.00049, true), "2.001");
    assert_eq!(short_dir(-2.00049, true), "-2");
}
