//! The certified envelopes a simulation is checked against, read from a certificate, and
//! the check itself.

use crate::pipeline::Certified;

use super::dynamics::Trace;

/// Relative tolerance of the envelope check: the float simulation's own rounding (≈ n·10⁻¹⁶
/// per segment, relative to `‖δ‖`) stays far below this for any horizon a plot can show.
pub const REL_TOL: f64 = 1e-8;
/// Which norm an envelope bounds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Norm {
    /// `‖x_T‖₂`, the tree-edge states (the paper's theorem).
    TreeEdges,
    /// `‖δ‖₂`, the disagreement (the transition-based rates).
    Disagreement,
}

impl Norm {
    pub fn key(self) -> &'static str {
        match self {
            Norm::TreeEdges => "tree_edges",
            Norm::Disagreement => "disagreement",
        }
    }
    /// The norm at time `t`, e.g. `‖x_T(t)‖₂`.
    pub fn at(self, t: &str) -> String {
        match self {
            Norm::TreeEdges => format!("‖x_T({t})‖₂"),
            Norm::Disagreement => format!("‖δ({t})‖₂"),
        }
    }
}

/// A certified envelope `‖·(t)‖₂ ≤ C e^{−r(t−t₀)} ‖·(t₀)‖₂`, with the proved lower end of the
/// rate and the proved upper end of the constant.
#[derive(Clone, Debug)]
pub struct Envelope {
    /// The certificate's name of the claim: `paper`, `gramian`, `contraction`, `periodic`, …
    pub name: String,
    pub norm: Norm,
    pub rate: f64,
    pub constant: f64,
    /// `Some(T')` (edge indices) when the claim bounds the tree-edge states `x_T' = D_T'ᵀx`
    /// of a tree `T'` other than the trace's (`paper_best`'s witness tree); `None`: the
    /// trace's own norm ([`Trace::norm`]).
    pub tree: Option<Vec<usize>>,
    /// The steps `(τ_j, f_j)` of the step envelope `E` (the certificate's `envelope`:
    /// `‖δ(t)‖₂ ≤ E(t − t₀)·‖δ(t₀)‖₂`, `E(θ) = min{f_j : τ_j ≤ θ}`, 1 before the first); empty
    /// for an exponential envelope (then `rate` and `constant` define it; for a step envelope
    /// they are NaN).
    pub steps: Vec<(f64, f64)>,
}

impl Envelope {
    /// `E(θ)` of a step envelope (1 before its first step).
    pub fn step_factor(&self, theta: f64) -> f64 {
        self.steps
            .iter()
            .take_while(|(tau, _)| *tau <= theta)
            .map(|&(_, f)| f)
            .fold(1.0, f64::min)
    }

    /// The bounded norm at time `t`: `‖x_T(t)‖₂`, `‖δ(t)‖₂`, or `‖x_T'(t)‖₂` for another tree.
    pub fn norm_at(&self, t: &str) -> String {
        match (&self.tree, self.norm) {
            (Some(_), Norm::TreeEdges) => format!("‖x_T'({t})‖₂"),
            _ => self.norm.at(t),
        }
    }

    /// The bound at `t` for a trajectory starting at `t0` with norm `n0`.
    pub fn bound(&self, t0: f64, n0: f64, t: f64) -> f64 {
        if self.steps.is_empty() {
            self.constant * (-self.rate * (t - t0)).exp() * n0
        } else {
            self.step_factor(t - t0) * n0
        }
    }
}

/// Every envelope the certificate claims, whichever are present (`paper`, `gramian`,
/// `contraction`, `periodic`, …): read from the certificate's rate claims themselves, so a new
/// kind of claim is drawn without changes here. Each claim's statement says which norm it
/// bounds (`‖x_T(t)‖₂ ≤ …` or `‖δ(t)‖₂ ≤ …`); the rate is its proved lower end and the
/// constant its proved upper end. A claim about the tree-edge states of *another* tree `T'`
/// (the witness of `paper_best` names its tree; its statement says `x_T = D_Tᵀx` for that
/// tree) bounds `‖x_T'‖₂`, not the trace's `‖x_T‖₂`: its envelope carries `T'` in
/// [`Envelope::tree`] and is checked against `‖x_T'(t)‖₂` ([`witness_trees`],
/// [`propagate_with_trees`]).
pub fn envelopes(c: &Certified) -> Vec<Envelope> {
    let Ok(serde_json::Value::Object(rates)) = serde_json::to_value(&c.certificate.rates) else {
        return Vec::new();
    };
    let own_tree = serde_json::to_value(&c.certificate.assumptions.tree).unwrap_or_default();
    let edges = &c.network.graph.edges;
    let mut out: Vec<Envelope> = rates
        .iter()
        .filter_map(|(name, claim)| {
            let statement = claim.get("statement")?.as_str()?;
            let tree = match claim.pointer("/witness/paper_best/tree") {
                Some(tree) if *tree != own_tree => Some(
                    tree.as_array()?
                        .iter()
                        .map(|t| {
                            let t = t.as_str()?;
                            edges.iter().position(|e| e.name == t)
                        })
                        .collect::<Option<Vec<usize>>>()?,
                ),
                _ => None,
            };
            let norm = if statement.starts_with("‖x_T(t)‖₂") {
                Norm::TreeEdges
            } else if statement.starts_with("‖δ(t)‖₂") {
                Norm::Disagreement
            } else {
                return None;
            };
            Some(Envelope {
                name: name.clone(),
                norm,
                rate: claim.get("lower")?.as_f64()?,
                constant: claim.get("constant")?.get("upper")?.as_f64()?,
                tree,
                steps: Vec::new(),
            })
        })
        .collect();
    // The step envelope composed from the settle claims, on the disagreement.
    if let Some(env) = &c.certificate.envelope {
        out.push(Envelope {
            name: "settle".to_string(),
            norm: Norm::Disagreement,
            rate: f64::NAN,
            constant: f64::NAN,
            tree: None,
            steps: env.points.iter().map(|p| (p.tau, p.factor)).collect(),
        });
    }
    let order = |n: &str| {
        ["paper", "paper_best", "gramian", "contraction", "periodic"]
            .iter()
            .position(|&k| k == n)
            .unwrap_or(usize::MAX)
    };
    out.sort_by(|a, b| {
        order(&a.name)
            .cmp(&order(&b.name))
            .then(a.name.cmp(&b.name))
    });
    out
}

/// The trees of the envelopes in another tree's coordinates ([`Envelope::tree`]), each once:
/// the `others` to give [`propagate_with_trees`] so that [`check_envelopes`] can check them.
pub fn witness_trees(envs: &[Envelope]) -> Vec<Vec<usize>> {
    let mut out: Vec<Vec<usize>> = Vec::new();
    for t in envs.iter().filter_map(|e| e.tree.as_ref()) {
        if !out.contains(t) {
            out.push(t.clone());
        }
    }
    out
}

/// How one envelope fared along a trace.
#[derive(Clone, Debug)]
pub struct EnvelopeCheck {
    pub envelope: Envelope,
    /// Whether `norm(t) ≤ bound(t)·(1 + REL_TOL)` at every output time (`false` also when
    /// the trace has no norm for the envelope's tree: see `checked`).
    pub held: bool,
    /// Whether the trace has the envelope's norm ([`Trace::norm_of`]); `false` only when the
    /// trace was propagated without the envelope's tree, which counts as not held.
    pub checked: bool,
    /// `max_t norm(t)/bound(t)` (0 when the norm is 0 throughout) and where it is attained.
    pub closest: f64,
    pub closest_at: f64,
    /// The first output time where the envelope fails, if any.
    pub first_violation: Option<f64>,
}

impl Trace {
    pub fn norm(&self, which: Norm) -> &[f64] {
        match which {
            Norm::TreeEdges => &self.tree_norm,
            Norm::Disagreement => &self.disagreement,
        }
    }

    /// The norm an envelope bounds along the trace: [`Trace::norm`], or `‖x_T'(t)‖₂` for the
    /// envelope's own tree `T'` (`None` when the trace was propagated without it).
    pub fn norm_of(&self, env: &Envelope) -> Option<&[f64]> {
        match (&env.tree, env.norm) {
            (Some(t), Norm::TreeEdges) if *t != self.tree => self
                .witness_norms
                .iter()
                .find(|(w, _)| w == t)
                .map(|(_, v)| v.as_slice()),
            _ => Some(self.norm(env.norm)),
        }
    }
}

/// Checks every envelope at every output time, with `t₀ = t_0` (the simulation's start).
pub fn check_envelopes(trace: &Trace, envs: &[Envelope]) -> Vec<EnvelopeCheck> {
    let t0 = trace.times[0];
    envs.iter()
        .map(|env| {
            let Some(norm) = trace.norm_of(env) else {
                return EnvelopeCheck {
                    envelope: env.clone(),
                    held: false,
                    checked: false,
                    closest: f64::NAN,
                    closest_at: t0,
                    first_violation: None,
                };
            };
            let n0 = norm[0];
            let mut check = EnvelopeCheck {
                envelope: env.clone(),
                held: true,
                checked: true,
                closest: 0.0,
                closest_at: t0,
                first_violation: None,
            };
            // A step envelope is 1 before its first step (δ never grows): the closest
            // approach is measured from there on.
            let from = env.steps.first().map_or(t0, |s| t0 + s.0);
            for (&t, &v) in trace.times.iter().zip(norm) {
                let b = env.bound(t0, n0, t);
                let ok = v <= b * (1.0 + REL_TOL) || v <= f64::MIN_POSITIVE;
                let ratio = if v == 0.0 { 0.0 } else { v / b };
                if ratio > check.closest && t >= from {
                    check.closest = ratio;
                    check.closest_at = t;
                }
                if !ok && check.held {
                    check.held = false;
                    check.first_violation = Some(t);
                }
            }
            check
        })
        .collect()
}
