//! The certified envelope `E(τ)` of the disagreement: settling times composed
//! (docs/design.md, "Settling times").
//!
//! **Claim.** A point `(τ, f)` asserts `‖δ(s + θ)‖₂ ≤ f·‖δ(s)‖₂` for every start `s` and every
//! `θ ≥ τ` (all real `s` for periodic signals; `t_0 ≤ s` and `s + θ ≤ t_N` on a finite
//! horizon). The envelope is `E(θ) = min{f_j : τ_j ≤ θ}` over its points (`1` before the
//! first: `δ` never grows).
//!
//! **Proof.** Each point names settle claims `i` with multiplicities `m_i`; settle claim `i`
//! asserts `‖δ(t)‖₂ ≤ ε_i·‖δ(s)‖₂` whenever `t − s ≥ U_i` (`U_i = settle[i].time.upper`) for
//! the same set of starts. If `τ ≥ Σ m_i U_i`, cut `[s, s + θ]` at
//! `s = r_0 < r_1 < … < r_M = s + θ` (`M = Σ m_i`) so that the pieces have lengths `U_i`
//! (`m_i` pieces each), the last one longer by `θ − Σ m_i U_i ≥ 0`. Every `r_k` lies in
//! `[s, s + θ]`, hence inside the horizon when `s` and `s + θ` are, and each piece is a pair
//! `r_{k−1} ≤ r_k` with `r_k − r_{k−1} ≥ U_i`; so
//! `‖δ(s + θ)‖ ≤ Π_k ε_{i(k)} ‖δ(s)‖ = Π_i ε_i^{m_i} ‖δ(s)‖ ≤ f‖δ(s)‖` when
//! `f ≥ Π_i ε_i^{m_i}`. ([`composed`] encloses both sums and products in interval arithmetic:
//! the comparisons are exact.)
//!
//! **Rate** ([`verify_rate`]). Let `E*(θ)` be the supremum of `‖Φ(s + θ, s)‖₂` on `1⊥` over
//! the admissible starts; the points give `E*(θ) ≤ E(θ)`, and `E*` is submultiplicative,
//! `E*(a + b) ≤ E*(a)E*(b)` (the intermediate time `s + a` lies in `[s, s + a + b]`, so inside
//! the horizon). With the points `(τ_j, f_j)`, `j = 0 … L`, `f_{−1} = 1`, suppose
//! (i) `ln f_L + rτ_L ≤ 0` and (ii) `ln f_{j−1} + rτ_j ≤ ln C` for `j = 0 … L`. For
//! `θ ∈ [τ_{j−1}, τ_j)` (`τ_{−1} = 0`), `E*(θ)e^{rθ} ≤ f_{j−1}e^{rτ_j} ≤ C` by (ii). For
//! `θ = mτ_L + θ′`, `0 ≤ θ′ < τ_L`: `E*(θ) ≤ f_L^m E*(θ′) ≤ (f_L e^{rτ_L})^m C e^{−rθ} ≤
//! C e^{−rθ}` by (i). Hence `‖δ(s + θ)‖₂ ≤ C e^{−rθ}‖δ(s)‖₂` for every admissible `s`, `θ`.
//! Both conditions are decided in interval arithmetic with [`ln`] of the floats.

use inari::Interval;

use super::log::ln;
use super::scalar::point;

/// Most points an envelope may have (the checker refuses more as bad input).
pub const MAX_POINTS: usize = 256;

/// Most settle claims one point may compose (more is bad input: the check of a point is
/// quadratic in its length).
pub const MAX_FROM: usize = 64;

/// `(Σ m_i U_i, Π ε_i^{m_i})` for the composition `from = [(i, m_i), …]` of the levels
/// `levels[i] = (ε_i, U_i)`, as enclosures (interval arithmetic; `x^m` by repeated squaring,
/// `O(log m)` products). `Err` when an index is out of range, repeated, a multiplicity is 0,
/// the list is empty, or a level is not `0 < ε < 1`, `U ≥ 0` finite.
pub fn composed(
    levels: &[(f64, f64)],
    from: &[(usize, u32)],
) -> Result<(Interval, Interval), String> {
    if from.is_empty() {
        return Err("composes no settle claim".into());
    }
    let mut tau = point(0.0);
    let mut factor = point(1.0);
    for (k, &(i, m)) in from.iter().enumerate() {
        let Some(&(eps, upper)) = levels.get(i) else {
            return Err(format!("names settle[{i}], which does not exist"));
        };
        if from[..k].iter().any(|&(j, _)| j == i) {
            return Err(format!("names settle[{i}] twice"));
        }
        if m == 0 {
            return Err(format!("uses settle[{i}] 0 times"));
        }
        if !(eps > 0.0 && eps < 1.0 && upper >= 0.0 && upper.is_finite()) {
            return Err(format!(
                "settle[{i}] has ε = {eps}, time.upper = {upper}: not a settling time"
            ));
        }
        tau = tau + point(m as f64) * point(upper);
        factor = factor * pow(point(eps), m);
    }
    Ok((tau, factor))
}

/// `x^m` for `x ⊆ [0, 1]`, enclosed (repeated squaring).
fn pow(x: Interval, mut m: u32) -> Interval {
    let mut base = x;
    let mut acc = point(1.0);
    while m > 0 {
        if m & 1 == 1 {
            acc = acc * base;
        }
        m >>= 1;
        if m > 0 {
            base = base * base;
        }
    }
    acc
}

/// Whether the point `(tau, factor)` follows from `levels` by `from` (module doc): `tau` at
/// least the enclosed `Σ m_i U_i` and `factor` at least the enclosed `Π ε_i^{m_i}`, with
/// `0 < factor ≤ 1`. `Err` says which comparison fails.
pub fn verify_point(
    levels: &[(f64, f64)],
    tau: f64,
    factor: f64,
    from: &[(usize, u32)],
) -> Result<(), String> {
    let (need_tau, need_factor) = composed(levels, from)?;
    if !(factor > 0.0 && factor <= 1.0) {
        return Err(format!("factor {factor} is not in (0, 1]"));
    }
    if !(tau >= need_tau.sup()) {
        return Err(format!(
            "tau = {tau} is below Σ m·settle[i].time.upper ≤ {}",
            need_tau.sup()
        ));
    }
    if !(factor >= need_factor.sup()) {
        return Err(format!(
            "factor = {factor:e} is below Π settle[i].eps^m ≤ {:e}",
            need_factor.sup()
        ));
    }
    Ok(())
}

/// Proves the rate `r` with the constant `C` from the envelope's points `(τ_j, f_j)` (module
/// doc, "Rate"): `Err` says which condition fails.
pub fn verify_rate(points: &[(f64, f64)], r: f64, c: f64) -> Result<(), String> {
    let Some(&(tau_last, f_last)) = points.last() else {
        return Err("no points".into());
    };
    if !(r > 0.0 && r.is_finite()) {
        return Err(format!("rate {r} is not positive and finite"));
    }
    if !(c >= 1.0 && c.is_finite()) {
        return Err(format!("constant {c} is not finite and ≥ 1"));
    }
    if points
        .iter()
        .any(|&(t, f)| !(t >= 0.0 && t.is_finite() && f > 0.0 && f <= 1.0))
    {
        return Err("a point is not 0 ≤ tau < ∞, 0 < factor ≤ 1".into());
    }
    let ri = point(r);
    let tail = ri * point(tau_last) + ln(point(f_last));
    if !(tail.sup() <= 0.0) {
        return Err(format!(
            "the last point does not repeat: r·tau + ln factor ≤ {:e} > 0",
            tail.sup()
        ));
    }
    let ln_c = ln(point(c)).inf();
    let mut prev = point(0.0); // ln f_{j−1}, f_{−1} = 1
    for (j, &(tau, f)) in points.iter().enumerate() {
        let term = prev + ri * point(tau);
        if !(term.sup() <= ln_c) {
            return Err(format!(
                "before points[{j}]: E(θ)·exp(rθ) may reach exp({:e}) > constant {c:e}",
                term.sup()
            ));
        }
        prev = ln(point(f));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn powers_enclose_the_exact_values() {
        // 0.5^m is exact in binary64 for m ≤ 1074.
        for m in [1u32, 2, 3, 7, 64, 1000, 1074] {
            let p = pow(point(0.5), m);
            let exact = 0.5f64.powi(m as i32);
            assert!(p.inf() <= exact && exact <= p.sup(), "m = {m}");
            assert_eq!(p.inf(), p.sup(), "exact for m = {m}");
        }
        // Underflow: the upper end stays positive.
        let p = pow(point(0.5), 2000);
        assert_eq!(p.inf(), 0.0);
        assert!(p.sup() > 0.0);
        // 0.1 is not a binary64 value; its powers are enclosed, a few ulps wide.
        let p = pow(point(0.1), 5);
        assert!(p.inf() <= 1e-5 * (1.0 + 1e-15) && 1e-5 * (1.0 - 1e-15) <= p.sup());
        assert!(p.sup() - p.inf() < 1e-19);
    }

    #[test]
    fn a_rate_follows_only_within_the_steps() {
        // Steps 0.5 at 1, 0.25 at 2: the last repeats at rate ln 4 / 2 = ln 2.
        let pts = [(1.0, 0.5), (2.0, 0.25)];
        let r = std::f64::consts::LN_2 * (1.0 - 1e-12);
        // Largest term: max(0 + r·1, ln 0.5 + r·2) = r ≈ ln 2, so C = 2 (rounded up).
        assert!(verify_rate(&pts, r, 2.0).is_ok());
        assert!(verify_rate(&pts, r, 1.99).is_err());
        // A faster rate makes the last step grow.
        assert!(verify_rate(&pts, std::f64::consts::LN_2 * 1.001, 10.0).is_err());
        assert!(verify_rate(&pts, 0.0, 10.0).is_err());
        assert!(verify_rate(&[], r, 10.0).is_err());
    }

    #[test]
    fn points_follow_only_from_valid_compositions() {
        let levels = [(1e-3, 12.5), (1e-6, 24.8)];
        assert!(verify_point(&levels, 25.0, 1.000001e-6, &[(0, 2)]).is_ok());
        assert!(verify_point(&levels, 37.31, 1.000001e-9, &[(0, 1), (1, 1)]).is_ok());
        // (binary64 1e-3)² is a little above binary64 1e-6: the exact comparison sees it.
        assert!(verify_point(&levels, 25.0, 1e-6, &[(0, 2)]).is_err());
        // Too early, too small a factor, bad references.
        assert!(verify_point(&levels, 24.9, 1.000001e-6, &[(0, 2)]).is_err());
        assert!(verify_point(&levels, 25.0, 0.9e-6, &[(0, 2)]).is_err());
        assert!(verify_point(&levels, 99.0, 1e-3, &[(2, 1)]).is_err());
        assert!(verify_point(&levels, 99.0, 1e-3, &[(0, 1), (0, 1)]).is_err());
        assert!(verify_point(&levels, 99.0, 1e-3, &[(0, 0)]).is_err());
        assert!(verify_point(&levels, 99.0, 1.0, &[]).is_err());
        assert!(verify_point(&levels, 99.0, 1.5, &[(0, 1)]).is_err());
    }
}
