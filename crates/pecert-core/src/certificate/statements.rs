//! The words of a certificate: every statement text, built from the data it describes.
//!
//! A statement is part of its claim. The writer takes its texts from here and the checker
//! rebuilds each one from the data it has just proved and refuses a certificate whose text
//! differs, so a certificate cannot pair true numbers with false words (e.g. a Euclidean
//! contraction of `δ` restated as a decay of `x`, or a finite-horizon claim restated for all
//! times). Trusted: the checker depends on this file; it depends on nothing.

/// The times a rate claim covers: every real `t₀ ≤ t` for periodic signals, the horizon
/// otherwise.
pub fn times(periodic: bool) -> &'static str {
    if periodic {
        "all real t₀ ≤ t"
    } else {
        "all t_0 ≤ t₀ ≤ t ≤ t_N"
    }
}

/// `assumptions.window_starts`: for which window starts the PE claims hold.
pub fn window_starts(periodic: bool) -> String {
    if periodic {
        "every real window start t₀ (the signals repeat with period t_N − t_0)".to_string()
    } else {
        "every window start t₀ in [t_0, t_N − T] (finite horizon)".to_string()
    }
}

/// `rates.paper`: the paper's theorem in the certificate's tree coordinates.
pub fn paper(periodic: bool) -> String {
    format!(
        "‖x_T(t)‖₂ ≤ C·exp(−r·(t − t₀))·‖x_T(t₀)‖₂ for {}, with r = rates.paper.lower, \
         C = rates.paper.constant.upper, x_T = D_Tᵀx the tree-edge states (the paper's Theorem, \
         boxed formula with k² in K_δ)",
        times(periodic)
    )
}

/// `rates.paper_best`: the paper's theorem for the witness's tree and window. It says how the
/// pair was chosen, not that it is optimal: the checker proves the rate for this pair only.
pub fn paper_best(periodic: bool, tree: &[String]) -> String {
    format!(
        "‖x_T(t)‖₂ ≤ C·exp(−r·(t − t₀))·‖x_T(t₀)‖₂ for {}, with r = rates.paper_best.lower, \
         C = rates.paper_best.constant.upper, x_T = D_Tᵀx for the tree {} (the paper's Theorem \
         for the tree and window in the witness, chosen by a search for the largest value of its \
         formula)",
        times(periodic),
        tree.join(",")
    )
}

/// `rates.gramian`: the paper's Lyapunov argument with the exact window gramian.
pub fn gramian(periodic: bool) -> String {
    format!(
        "‖x_T(t)‖₂ ≤ C·exp(−r·(t − t₀))·‖x_T(t₀)‖₂ for {}, with r = rates.gramian.lower, \
         C = rates.gramian.constant.upper, x_T = D_Tᵀx the tree-edge states: the paper's \
         Lyapunov function V = yᵀΛ⁻¹y (= ‖δ‖²) decreases by the factor 1 − λ_min(Λ)·γ over \
         every grid window, γ from the exact window gramian, and never grows in between",
        times(periodic)
    )
}

/// A contraction claim with one metric `P` over every grid window; `name` is the claim's key
/// (`contraction`, `periodic`, `lyapunov`).
pub fn contraction(name: &str, periodic: bool) -> String {
    format!(
        "‖δ(t)‖₂ ≤ C·exp(−r·(t − t₀))·‖δ(t₀)‖₂ for {}, with r = rates.{name}.lower, \
         C = rates.{name}.constant.upper, δ = x − mean(x)·1 the disagreement (every grid \
         window [t_0 + jT, t_0 + (j+1)T] contracts δ by ρ in the norm of P; δ never grows \
         in between)",
        times(periodic)
    )
}

/// A contraction claim proved by a periodic chain of `pieces` pieces.
pub fn chain(name: &str, periodic: bool, pieces: usize) -> String {
    format!(
        "‖δ(t)‖₂ ≤ C·exp(−r·(t − t₀))·‖δ(t₀)‖₂ for {}, with r = rates.{name}.lower, \
         C = rates.{name}.constant.upper, δ = x − mean(x)·1 the disagreement (each \
         period is a chain of {pieces} pieces, piece j contracting from the metric P_(j−1) to \
         P_j by ρ_j, P_N = P_0; δ never grows)",
        times(periodic)
    )
}

/// `settle[i]`: the settling time of the disagreement for `ε = settle[i].eps`, with the lower
/// end's sentence only when `time.lower > 0` (`has_lower`).
pub fn settle(i: usize, periodic: bool, has_lower: bool) -> String {
    let times = if periodic {
        "all real s ≤ t"
    } else {
        "all t_0 ≤ s ≤ t ≤ t_N"
    };
    let mut text = format!(
        "‖δ(t)‖₂ ≤ ε·‖δ(s)‖₂ for {times} with t − s ≥ settle[{i}].time.upper, where ε = \
         settle[{i}].eps and δ = x − mean(x)·1 the disagreement"
    );
    if has_lower {
        text.push_str(&format!(
            "; and the worst start needs longer than settle[{i}].time.lower: for some start s \
             and some δ(s), ‖δ(s + θ)‖₂ > ε·‖δ(s)‖₂ for every 0 ≤ θ ≤ settle[{i}].time.lower"
        ));
    }
    text
}

/// `envelope.statement`: the step envelope composed from the settle claims.
pub fn envelope(periodic: bool, has_rate: bool) -> String {
    let times = if periodic {
        "all real s and θ ≥ 0"
    } else {
        "all t_0 ≤ s ≤ s + θ ≤ t_N"
    };
    let mut text = format!(
        "‖δ(s + θ)‖₂ ≤ E(θ)·‖δ(s)‖₂ for {times}, where E(θ) is the least factor of the points \
         with tau ≤ θ (1 before the first) and δ = x − mean(x)·1 the disagreement; each point \
         composes settle claims: tau ≥ Σ m·settle[i].time.upper and factor ≥ Π settle[i].eps^m \
         over its from = [[i, m], …]"
    );
    if has_rate {
        text.push_str(
            "; hence ‖δ(s + θ)‖₂ ≤ C·exp(−r·θ)·‖δ(s)‖₂ for the same s and θ, r = envelope.rate.rate \
             and C = envelope.rate.constant (E(θ)·exp(rθ) ≤ C up to the last point, which \
             repeats: factor·exp(r·tau) ≤ 1)",
        );
    }
    text
}

/// The note written when a breakpoint window is exactly not persistently exciting.
pub fn silent_note(start: f64, silent_edges: &[&str]) -> String {
    format!(
        "μ₁ = 0: the window starting at t₀ = {start} is not persistently exciting (silent tree \
         edges: {}); no rate is claimed",
        if silent_edges.is_empty() {
            "none, but the active edges do not connect the graph".to_string()
        } else {
            silent_edges.join(", ")
        }
    )
}

/// The label of `limit.floquet`: an estimate, never a bound.
pub const FLOQUET_NOTE: &str = "floating-point estimate, not a bound: −ln ρ(M_τ restricted to \
                                1⊥)/τ; no valid uniform rate exceeds the true value";

/// `requirements[i].statement` of `[require] rate = R` (`rate` as written): what a verdict
/// `met` asserts. Every claim of `rates` counts: those on `‖x_T‖₂` bound `‖δ‖₂` at the same
/// rate, since `√λ_min(Λ)·‖δ‖₂ ≤ ‖x_T‖₂ ≤ √λ_max(Λ)·‖δ‖₂` (`x_T = D_Tᵀδ`).
pub fn required_rate(rate: &str, periodic: bool) -> String {
    format!(
        "‖δ(t)‖₂ ≤ C·exp(−r·(t − t₀))·‖δ(t₀)‖₂ for {} with a rate r ≥ {rate}, δ = x − mean(x)·1 \
         the disagreement: some claim of rates has lower ≥ {rate}, or envelope.rate has \
         rate ≥ {rate} (a claim on ‖x_T‖₂, x_T = D_Tᵀδ, bounds ‖δ‖₂ at the same rate with \
         C·√(λ_max(Λ)/λ_min(Λ)))",
        times(periodic)
    )
}

/// `requirements[i].statement` of `[require] settle = [{ eps = ε, within = W }]` (as written).
pub fn required_settle(eps: &str, within: &str, periodic: bool) -> String {
    let times = if periodic {
        "all real s ≤ t"
    } else {
        "all t_0 ≤ s ≤ t ≤ t_N"
    };
    format!(
        "‖δ(t)‖₂ ≤ {eps}·‖δ(s)‖₂ whenever t − s ≥ {within}, for {times}, δ = x − mean(x)·1 the \
         disagreement: some settle claim has eps ≤ {eps} and time.upper ≤ {within}"
    )
}
