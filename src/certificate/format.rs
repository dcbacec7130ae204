//! The certificate file format (JSON, schema-versioned). Plain data: no logic lives here.
//!
//! Every number is a binary64 written by serde_json in shortest round-trip form and read back
//! exactly. Every claim is an inequality: an object `{"lower": a, "upper": b}` claims
//! `a ≤ quantity ≤ b`.

use serde::{Deserialize, Serialize};

/// The schema this build writes and checks.
pub const SCHEMA: &str = "pecert-certificate/1";

/// `lower ≤ quantity ≤ upper`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bound {
    pub lower: f64,
    pub upper: f64,
}

/// A PE constant's enclosure and the window start at which its far side is attained.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WitnessedBound {
    pub lower: f64,
    pub upper: f64,
    /// Window start `t₀` whose gramian attains the bound opposite to the infimum/supremum
    /// (for `μ₁` the upper end, for `μ₂` the lower end).
    pub start: f64,
}

/// An input file, with the SHA-256 of its bytes.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputRef {
    /// `network` or `signals`.
    pub role: String,
    /// Relative to the certificate file's folder.
    pub path: String,
    pub sha256: String,
}

/// What the claims assume (each is re-read from the inputs or checked against them).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Assumptions {
    /// The gain `k` (an interval: an inexact decimal is enclosed by its neighbours).
    pub gain: Bound,
    /// Spanning tree edges, in tree-coordinate order.
    pub tree: Vec<String>,
    /// Window length `T`.
    pub window: Bound,
    /// Hold between samples (`zoh`).
    pub hold: String,
    /// Periodic extension with period `t_N − t_0`.
    pub periodic: bool,
    /// Relative uncertainty band applied to every weight, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub uncertainty: Option<f64>,
    /// In words: for which window starts and times the claims hold.
    pub window_starts: String,
}

/// The PE constants of `R W Rᵀ` for the window.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PeClaims {
    /// `μ₁ = inf_{t₀} λ_min(M(t₀))`.
    pub mu1: WitnessedBound,
    /// `μ₂ = sup_{t₀} λ_max(M(t₀))`.
    pub mu2: WitnessedBound,
}

/// Extreme eigenvalues of `L_e = D_TᵀD_T = ΓΛΓᵀ`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LambdaClaims {
    pub min: Bound,
    pub max: Bound,
}

/// A certified exponential rate with its envelope.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RateClaim {
    /// Enclosure of the rate `r` the bound gives.
    pub lower: f64,
    pub upper: f64,
    /// Enclosure of the envelope constant `C`.
    pub constant: Bound,
    /// The guaranteed inequality in words (norm, constant, times).
    pub statement: String,
}

/// All rate claims. Absent entries are not claimed.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RateClaims {
    /// The paper's boxed formula.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub paper: Option<RateClaim>,
}

/// A certificate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Certificate {
    pub schema: String,
    /// Producer, e.g. `pecert 0.1.0` (informational).
    pub tool: String,
    /// The network's `name`.
    pub name: String,
    pub inputs: Vec<InputRef>,
    pub assumptions: Assumptions,
    pub lambda: LambdaClaims,
    pub pe: PeClaims,
    pub rates: RateClaims,
    /// Plain-language remarks (e.g. why no rate is claimed). Not claims.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}
