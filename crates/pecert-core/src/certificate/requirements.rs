//! Requirements (the network file's `[require]`) and their verdicts (docs/certificate-v1.md,
//! "requirements").
//!
//! Trusted: the writer records the verdicts this module gives on the claims it wrote, and the
//! checker derives them again here from the claims it accepted, so a requirement is met only by
//! a claim that `check` re-proved. It depends on the model, the format and `statements` only.
//!
//! Every comparison is between binary64 numbers and the enclosure of a decimal, so it is exact:
//!
//! - `rate = R` is met by a claim of `rates` with `lower ≥ sup(R)` (then the proved rate is
//!   `≥ lower ≥ R`). Every key of `rates` counts: `contraction`, `periodic` and `lyapunov`
//!   bound `‖δ‖₂`, and `paper`, `paper_best` and `gramian` bound `‖x_T‖₂` with `x_T = D_Tᵀδ`
//!   (for some spanning tree), which gives `‖δ‖₂` the same rate with the constant multiplied by
//!   `√(λ_max(Λ)/λ_min(Λ))`, since `λ_min(Λ)‖δ‖₂² ≤ ‖x_T‖₂² ≤ λ_max(Λ)‖δ‖₂²`. Of the claims
//!   that meet it, the one with the largest `lower` is named (the first in key order on a tie).
//! - `settle = [{ eps = ε, within = W }]` is met by a `settle[i]` with `eps_i ≤ inf(ε)` and
//!   `time.upper ≤ inf(W)`: then `‖δ(t)‖₂ ≤ eps_i‖δ(s)‖₂ ≤ ε‖δ(s)‖₂` whenever
//!   `t − s ≥ W ≥ time.upper`. (`certify --eps D` writes the largest binary64 `≤ D`, which is
//!   `inf(D)`, so a required `ε` is met by its own claim.) Of the claims that meet it, the one
//!   with the smallest `time.upper` is named (the first on a tie).

use crate::model::{RequireSection, RequiredNumber};

use super::format::{
    Bound, EnvelopeClaim, RateClaim, RateClaims, Required, RequiredSettle, RequiredValue,
    RequirementVerdict, SettleClaim, BOUND_NAMES,
};
use super::statements;

/// The requirements of a `[require]` section, in the order of `requirements`: the rate
/// first, then each settle item as written.
pub fn required(section: &RequireSection) -> Vec<Required> {
    let value = |n: &RequiredNumber| RequiredValue {
        written: n.written.clone(),
        lower: n.value.enclosure.inf(),
        upper: n.value.enclosure.sup(),
    };
    let mut out: Vec<Required> = section
        .rate
        .iter()
        .map(|r| Required::Rate(value(r)))
        .collect();
    out.extend(section.settle.iter().map(|s| {
        Required::Settle(RequiredSettle {
            eps: value(&s.eps),
            within: value(&s.within),
        })
    }));
    out
}

/// A requirement in a few words, as reports name it: `rate ≥ 0.5`,
/// `settle to ε = 1e-3 within 10.0`.
pub fn label(r: &Required) -> String {
    match r {
        Required::Rate(v) => format!("rate ≥ {}", v.written),
        Required::Settle(s) => format!(
            "settle to ε = {} within {}",
            s.eps.written, s.within.written
        ),
    }
}

/// `requirements[i].statement`: the requirement in words.
pub fn statement(r: &Required, periodic: bool) -> String {
    match r {
        Required::Rate(v) => statements::required_rate(&v.written, periodic),
        Required::Settle(s) => {
            statements::required_settle(&s.eps.written, &s.within.written, periodic)
        }
    }
}

/// The claims of `rates`, in key order, each with its name `rates.KEY`.
pub fn rate_claims(rates: &RateClaims) -> Vec<(String, &RateClaim)> {
    let claims = [
        &rates.paper,
        &rates.paper_best,
        &rates.gramian,
        &rates.contraction,
        &rates.periodic,
        &rates.lyapunov,
    ];
    BOUND_NAMES[1..]
        .iter()
        .zip(claims)
        .filter_map(|(key, c)| c.as_ref().map(|c| (format!("rates.{key}"), c)))
        .collect()
}

/// Whether `claim` meets `rate = R`: `claim.lower ≥ sup(R)`.
/// `envelope.rate` as a rate claim named `envelope.rate` (its rate and constant as point
/// enclosures), for the rate requirement: it bounds `‖δ‖₂` like the claims of `rates`.
pub fn envelope_rate_claim(env: &EnvelopeClaim) -> Option<RateClaim> {
    env.rate.map(|r| RateClaim {
        lower: r.rate,
        upper: r.rate,
        constant: Bound {
            lower: r.constant,
            upper: r.constant,
        },
        statement: env.statement.clone(),
        witness: None,
    })
}

pub fn rate_meets(rate: &RequiredValue, claim: &RateClaim) -> bool {
    claim.lower >= rate.upper
}

/// Whether `claim` meets a settle requirement: `eps ≤ inf(ε)` and `time.upper ≤ inf(W)`.
pub fn settle_meets(settle: &RequiredSettle, claim: &SettleClaim) -> bool {
    claim.eps <= settle.eps.lower && claim.time.upper <= settle.within.lower
}

/// The verdict on `r` given the claims that count: `rates` (named `rates.KEY`) and `settle`
/// (each with its index in `settle`). The writer passes every claim it wrote, the checker
/// the ones it accepted.
pub fn verdict(
    r: &Required,
    periodic: bool,
    rates: &[(String, &RateClaim)],
    settle: &[(usize, &SettleClaim)],
) -> RequirementVerdict {
    let (by, reason) = match r {
        Required::Rate(v) => {
            // The largest lower bound, the first in key order on a tie.
            let best = rates
                .iter()
                .fold(None::<&(String, &RateClaim)>, |b, c| match b {
                    Some(b) if b.1.lower >= c.1.lower => Some(b),
                    _ => Some(c),
                });
            match best {
                Some((name, c)) if rate_meets(v, c) => (Some(name.clone()), None),
                Some((name, c)) => (
                    None,
                    Some(format!(
                        "the largest proved rate is {name}.lower = {}, below {}",
                        c.lower, v.written
                    )),
                ),
                None => (None, Some("no rate claim is proved".to_string())),
            }
        }
        Required::Settle(s) => {
            // Of the claims for a small enough ε, the shortest time (the first on a tie).
            let best = settle.iter().filter(|(_, c)| c.eps <= s.eps.lower).fold(
                None::<&(usize, &SettleClaim)>,
                |b, c| match b {
                    Some(b) if b.1.time.upper <= c.1.time.upper => Some(b),
                    _ => Some(c),
                },
            );
            match best {
                Some((i, c)) if settle_meets(s, c) => (Some(format!("settle[{i}]")), None),
                Some((i, c)) => (
                    None,
                    Some(format!(
                        "the shortest proved settling time for an ε ≤ {} is \
                         settle[{i}].time.upper = {}, above {}",
                        s.eps.written, c.time.upper, s.within.written
                    )),
                ),
                None => (
                    None,
                    Some(format!(
                        "no settle claim for an ε ≤ {} is proved",
                        s.eps.written
                    )),
                ),
            }
        }
    };
    RequirementVerdict {
        require: r.clone(),
        statement: statement(r, periodic),
        met: by.is_some(),
        by,
        reason,
    }
}

/// The verdict on each requirement of `section`, in order (see [`verdict`]).
pub fn verdicts(
    section: &RequireSection,
    periodic: bool,
    rates: &[(String, &RateClaim)],
    settle: &[(usize, &SettleClaim)],
) -> Vec<RequirementVerdict> {
    required(section)
        .iter()
        .map(|r| verdict(r, periodic, rates, settle))
        .collect()
}

/// Whether the claim named `by` (`rates.KEY` or `settle[i]`) is among the given ones and
/// meets `r`: how the checker judges a recorded `by`, which need not be the claim
/// [`verdict`] would name (weakening another claim must not refuse it).
pub fn met_by(
    r: &Required,
    by: &str,
    rates: &[(String, &RateClaim)],
    settle: &[(usize, &SettleClaim)],
) -> bool {
    match r {
        Required::Rate(v) => rates.iter().any(|(n, c)| n == by && rate_meets(v, c)),
        Required::Settle(s) => settle
            .iter()
            .any(|(i, c)| format!("settle[{i}]") == by && settle_meets(s, c)),
    }
}
