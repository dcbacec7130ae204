//! The certificate file format (JSON, schema-versioned). Plain data: no logic lives here.
//!
//! Every number is a binary64 written by serde_json in shortest round-trip form and read back
//! exactly. Every claim is an inequality: an object `{"lower": a, "upper": b}` claims
//! `a ≤ quantity ≤ b`.

use serde::{Deserialize, Serialize};

/// The schema this build writes and checks.
pub const SCHEMA: &str = "pecert-certificate/1";

/// The bound names of `bounds.asked` (and of `pecert certify --bounds`): `pe`, then the keys
/// of `rates` in order, then `settle`. `periodic` also covers `limit.floquet`.
pub const BOUND_NAMES: [&str; 8] = [
    "pe",
    "paper",
    "paper_best",
    "gramian",
    "contraction",
    "periodic",
    "lyapunov",
    "settle",
];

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
    /// Witnesses the checker uses to re-prove the claim (transition-based rates).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub witness: Option<Witness>,
}

/// The witness of a rate claim, by kind.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Witness {
    Contraction(ContractionWitness),
    Gramian(GramianWitness),
    /// A periodic chain of pieces and metrics (`rigor::chain`).
    Chain(ChainWitness),
    /// The paper's formula for another tree and window, with that pair's own constants.
    PaperBest(PaperBestWitness),
}

/// The witness of a periodic chain of `rates.periodic`: breaks of the period, a metric at
/// each break and the contraction factor of each piece (proved by `rigor::chain`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChainWitness {
    /// Segment indices `b_0 = 0 < b_1 < … < b_N = S` (`S` = number of held segments in the
    /// period); piece `j` covers the segments `[b_{j−1}, b_j)`.
    pub breaks: Vec<usize>,
    /// `P_0, …, P_{N−1}` ((n−1)×(n−1), symmetric, coordinates `z` of `1⊥`); `P_j` is the metric
    /// at the break `b_j`, and `P_N = P_0`.
    pub metrics: Vec<Vec<Vec<f64>>>,
    /// `ρ_1, …, ρ_N`: `A_jᵀ P_j A_j ≺ ρ_j² P_{j−1}`.
    pub rhos: Vec<f64>,
    /// `c₁,₀, …, c₁,N−1`: `c₁,ⱼ G₀ ≺ P_j`.
    pub c1: Vec<f64>,
    /// `c₂,₀, …, c₂,N−1`: `P_j ≺ c₂,ⱼ G₀`.
    pub c2: Vec<f64>,
}

impl ChainWitness {
    /// Number of pieces `N` (as the breaks say).
    pub fn pieces(&self) -> usize {
        self.breaks.len().saturating_sub(1)
    }
}

/// Witness of `rates.paper_best`: the tree and window that maximise the paper's formula, and
/// the `λ` and `μ` claims for them (each proved like the main ones).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PaperBestWitness {
    pub tree: Vec<String>,
    pub window: Bound,
    pub lambda: LambdaClaims,
    pub pe: PeClaims,
    /// How the pair was found (informational): every spanning tree, or a local search.
    pub exhaustive: bool,
    pub trees_searched: usize,
    pub windows_searched: usize,
}

/// Witness of the exact-gramian claim: `‖δ₀‖² − ‖Φ_jδ₀‖² ≥ γ‖x_T₀‖²` for every grid window.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GramianWitness {
    pub gamma: f64,
    /// Number of grid windows (`1` for the monodromy of a periodic signal).
    pub windows: usize,
}

/// Witness of a contraction claim `Aᵀ P A ⪯ ρ² P` on `1⊥` for every grid window, with
/// `c₁ G₀ ⪯ P ⪯ c₂ G₀` (coordinates `z` of `1⊥`: `δ = [I; −1ᵀ] z`, `G₀ = I + 11ᵀ`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContractionWitness {
    pub rho: f64,
    /// `P` row by row; absent means `P = G₀` (the Euclidean norm, `c₁ = c₂ = 1`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub metric: Option<Vec<Vec<f64>>>,
    pub c1: f64,
    pub c2: f64,
    /// Number of grid windows the claim covers (`1` for the monodromy of a periodic signal).
    pub windows: usize,
}

/// A quantity computed in floating point and *not* proved: labelled as such.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Estimate {
    pub estimate: f64,
    pub note: String,
}

/// The yardsticks every rate is compared against.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Limits {
    /// The Floquet rate `−ln ρ(M_τ|₁⊥)/τ`: no uniform rate exceeds it (periodic signals).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub floquet: Option<Estimate>,
}

/// All rate claims. Absent entries are not claimed.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RateClaims {
    /// The paper's boxed formula.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub paper: Option<RateClaim>,
    /// The paper's formula maximised over spanning trees and windows.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub paper_best: Option<RateClaim>,
    /// The paper's Lyapunov argument with the exact window gramian (grid windows).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gramian: Option<RateClaim>,
    /// Euclidean contraction of the disagreement over grid windows (`P = I`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contraction: Option<RateClaim>,
    /// Periodic signals: contraction of the monodromy in a metric `P` (near the Floquet rate).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub periodic: Option<RateClaim>,
    /// Contraction over the grid windows in the metric `P` of the Lyapunov SDP (`--optimize`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lyapunov: Option<RateClaim>,
}

impl RateClaims {
    /// Whether the rate named `key` (a key of `rates`, e.g. `paper_best`) is claimed.
    pub fn has(&self, key: &str) -> bool {
        match key {
            "paper" => self.paper.is_some(),
            "paper_best" => self.paper_best.is_some(),
            "gramian" => self.gramian.is_some(),
            "contraction" => self.contraction.is_some(),
            "periodic" => self.periodic.is_some(),
            "lyapunov" => self.lyapunov.is_some(),
            _ => false,
        }
    }
}

/// What the optimiser did (`--optimize`). Informational: no claim rests on it — whatever it
/// proposed is proved in `pe` or `rates` or not claimed at all.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OptimizerReport {
    /// e.g. `clarabel 0.11`.
    pub solver: String,
    pub settings: SolverSettingsRecord,
    /// Every solve, in order, with its status.
    pub runs: Vec<SolverRunRecord>,
    /// The μ₁ program: the solver's value (an estimate), and the binding windows.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mu1: Option<Mu1Report>,
}

/// The solver settings used (a record: the format does not depend on the optimiser).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSettingsRecord {
    pub max_iter: u32,
    pub max_lyapunov_dim: usize,
    pub tol_gap_abs: f64,
    pub tol_gap_rel: f64,
    pub tol_feas: f64,
    /// Clarabel's KKT factorisation (`faer` or `qdldl`); absent in older certificates.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub direct_solve_method: Option<String>,
}

/// One solve: what, the solver's status in its own words, iterations.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverRunRecord {
    pub problem: String,
    pub status: String,
    pub iterations: u32,
}

/// Diagnostics of the μ₁ program.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mu1Report {
    /// The solver's optimum (floating point, not a bound; `pe.mu1` is the proved claim).
    pub estimate: f64,
    /// Windows in the program (near-binding breakpoints).
    pub windows: usize,
    /// Binding windows, by dual weight.
    pub bottlenecks: Vec<BottleneckReport>,
}

/// A binding window of the μ₁ program.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BottleneckReport {
    pub start: f64,
    pub end: f64,
    pub weight: f64,
    /// Tree edges carrying the least-excited direction, with their share of it.
    pub weakest_edges: Vec<(String, f64)>,
}

/// `settle[i]`: a settling time of the disagreement `δ = x − mean(x)·1` for one `ε`.
///
/// Claims (docs/certificate-v1.md, "settle"): `‖δ(t)‖₂ ≤ ε·‖δ(s)‖₂` whenever
/// `t − s ≥ time.upper` (all real `s ≤ t` for periodic signals, `t_0 ≤ s ≤ t ≤ t_N` on a finite
/// horizon), and, when `time.lower > 0`, that the worst start needs more than `time.lower`:
/// some start `s` and some `δ(s)` have `‖δ(s + τ)‖₂ > ε·‖δ(s)‖₂` for every `τ < time.lower`.
/// So the worst-case settling time `T*(ε)` lies in `[time.lower, time.upper]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SettleClaim {
    /// `ε` (the binary64 value, exactly; `0 < ε < 1`). `certify --eps D` writes the largest
    /// binary64 `≤ D`, so the claim also holds for the decimal `D`.
    pub eps: f64,
    /// `T*(ε) ∈ [lower, upper]`.
    pub time: Bound,
    pub statement: String,
    pub witness: SettleWitness,
}

/// How `check` re-proves a [`SettleClaim`]: the time grid (every sample time, each hold
/// interval cut into `substeps` equal parts) and, for `time.lower`, the grid points of the
/// worst start found.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SettleWitness {
    /// Equal parts per hold interval (`1`: the sample times alone).
    pub substeps: usize,
    /// Grid indices `(start, end)`, `start < end`, with `‖Φ(τ_end, τ_start)‖₂ > ε` on `1⊥`
    /// and `τ_end − τ_start ≥ time.lower`; absent when `time.lower = 0`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub below: Option<(usize, usize)>,
}

/// `envelope`: the certified envelope `E(τ)` of the disagreement, composed from the settle
/// claims (docs/certificate-v1.md, "envelope"; the proof is in `rigor::envelope`).
///
/// Claims `‖δ(s + θ)‖₂ ≤ E(θ)·‖δ(s)‖₂` for every start `s` and `θ ≥ 0` (all real `s` for
/// periodic signals, `t_0 ≤ s ≤ s + θ ≤ t_N` on a finite horizon), where
/// `E(θ) = min{points[j].factor : points[j].tau ≤ θ}` and `E(θ) = 1` before the first point.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvelopeClaim {
    pub statement: String,
    /// `tau` strictly increasing, `factor` strictly decreasing.
    pub points: Vec<EnvelopePoint>,
    /// The exponential bound the points imply, when one with a positive rate is claimed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate: Option<EnvelopeRate>,
}

/// `envelope.rate`: `‖δ(s + θ)‖₂ ≤ constant·exp(−rate·θ)·‖δ(s)‖₂` for the same starts as the
/// envelope, proved from its points (`rigor::envelope::verify_rate`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvelopeRate {
    pub rate: f64,
    pub constant: f64,
}

/// One step of an [`EnvelopeClaim`]: `E(θ) ≤ factor` for `θ ≥ tau`, because
/// `tau ≥ Σ m·settle[i].time.upper` and `factor ≥ Π settle[i].eps^m` over `from = [[i, m], …]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvelopePoint {
    pub tau: f64,
    pub factor: f64,
    /// The settle claims composed, `[index, multiplicity]`, each index once.
    pub from: Vec<(usize, u32)>,
}

/// A number of a requirement: the decimal as written in the network file's `[require]`, and
/// its exact value: `lower ≤ value ≤ upper` (`lower = upper` when the decimal is a binary64
/// value, else the two binary64 neighbours of the decimal).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RequiredValue {
    pub written: String,
    pub lower: f64,
    pub upper: f64,
}

/// `[require] settle` item: `‖δ(t)‖₂ ≤ ε·‖δ(s)‖₂` whenever `t − s ≥ within`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RequiredSettle {
    pub eps: RequiredValue,
    pub within: RequiredValue,
}

/// What a requirement asks for, by kind (one key naming it, like a witness).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Required {
    /// `[require] rate`: some claim of `rates` has `lower ≥` this value.
    Rate(RequiredValue),
    /// An item of `[require] settle`: some `settle[i]` has `eps ≤ eps` and
    /// `time.upper ≤ within`.
    Settle(RequiredSettle),
}

/// `requirements[i]`: the verdict on one requirement of the network file's `[require]` (the
/// rate first, then each settle item in order). Exactly one of `by` (when `met`) and `reason`
/// (when not) is present.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RequirementVerdict {
    pub require: Required,
    /// The requirement in words (`statements::requirement`).
    pub statement: String,
    pub met: bool,
    /// The claim that meets it: `rates.KEY` or `settle[i]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub by: Option<String>,
    /// Why no claim meets it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

/// Which bounds the producer was asked for (`--bounds`), and which of them it could not
/// prove. Names are [`BOUND_NAMES`]; both lists in that order, without repeats. The claims
/// present (`pe`, each key of `rates`, `limit.floquet` under `periodic`) must be exactly
/// `asked` less `unproved`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundsRecord {
    pub asked: Vec<String>,
    /// Asked for, but no claim is made (no positive rate was proved).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub unproved: Vec<String>,
}

impl Limits {
    pub fn is_empty(&self) -> bool {
        self.floquet.is_none()
    }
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
    /// The bounds asked for (absent in certificates written before `--bounds`: then no
    /// list is checked).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bounds: Option<BoundsRecord>,
    pub lambda: LambdaClaims,
    pub pe: PeClaims,
    pub rates: RateClaims,
    #[serde(default, skip_serializing_if = "Limits::is_empty")]
    pub limit: Limits,
    /// Settling times, one per `ε` asked for (`certify --eps`), in that order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub settle: Vec<SettleClaim>,
    /// The settle claims composed into a step envelope (absent without settle claims).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub envelope: Option<EnvelopeClaim>,
    /// The verdicts on the network file's `[require]` (absent when it has none).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub requirements: Vec<RequirementVerdict>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub optimizer: Option<OptimizerReport>,
    /// Plain-language remarks (e.g. why no rate is claimed). Not claims.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}
