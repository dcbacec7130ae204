//! Plain-text reports.

use std::fmt::Write;

use inari::Interval;

use crate::bounds::selection::BoundName;
use crate::certificate::format::RequirementVerdict;
use crate::certificate::requirements;
use crate::optimize::lmi::RunKind;
use crate::pipeline::Certified;

use super::number::{compact_up, sig_down, sig_up};

/// `[lo, hi]` with 10 significant digits, rounded outward so the printed interval still
/// encloses the proved one.
pub fn show(x: Interval) -> String {
    format!("[{}, {}]", sig_down(x.inf()), sig_up(x.sup()))
}

/// The report `pecert certify` prints: the choices, `λ` and the PE constants, then the rate
/// of each bound asked for (`--bounds`), proved or not and why. Each part is written by its
/// own function below, in the order printed.
pub fn certify_text(c: &Certified) -> String {
    let mut o = String::new();
    choices_text(&mut o, c);
    paper_text(&mut o, c);
    rate_table(&mut o, c);
    settle_table(&mut o, c);
    envelope_text(&mut o, c);
    not_proved_text(&mut o, c);
    paper_best_text(&mut o, c);
    optimizer_text(&mut o, c);
    o
}

/// The network, the gain, the tree and window chosen, `λ(Λ)` and the PE constants.
fn choices_text(o: &mut String, c: &Certified) {
    let net = &c.network;
    let a = &c.analysis;
    let s = &net.signals;
    let tree: Vec<&str> = a
        .coords
        .tree
        .iter()
        .map(|&e| net.graph.edges[e].name.as_str())
        .collect();
    let _ = writeln!(
        o,
        "network   {}: {} agents, {} edges, {} samples on [{}, {}], {}",
        net.name,
        net.graph.n(),
        net.graph.m(),
        s.len(),
        s.times[0].nearest,
        s.end.nearest,
        if s.periodic {
            "periodic"
        } else {
            "finite horizon"
        }
    );
    let _ = writeln!(o, "gain      k ∈ {}", show(net.gain.enclosure));
    let _ = writeln!(o, "tree      {} ({})", tree.join(","), c.tree_source);
    let _ = writeln!(o, "window    T ∈ {} ({})", show(a.window), c.window_source);
    let _ = writeln!(
        o,
        "λ(Λ)      λ_min ∈ {}, λ_max ∈ {}",
        show(a.lambda_min),
        show(a.lambda_max)
    );
    let _ = writeln!(
        o,
        "PE        μ₁ ∈ {} (attained at t₀ = {})",
        show(a.pe.mu1.enclosure),
        a.pe.mu1.start
    );
    let _ = writeln!(
        o,
        "          μ₂ ∈ {} (attained at t₀ = {})",
        show(a.pe.mu2.enclosure),
        a.pe.mu2.start
    );
}

/// The paper's rate with its `q` and constant and the guarantee it gives, or why there is
/// none (if `paper` was asked for).
fn paper_text(o: &mut String, c: &Certified) {
    if !c.bounds.contains(BoundName::Paper) {
        return;
    }
    match &c.analysis.rate {
        Some(r) => {
            let _ = writeln!(o, "paper     q ∈ {}", show(r.q));
            let _ = writeln!(o, "          rate ∈ {}", show(r.rate));
            let _ = writeln!(o, "          constant C ∈ {}", show(r.constant));
            let _ = writeln!(
                o,
                "guarantee ‖x_T(t)‖₂ ≤ {} · exp(−{} · (t − t₀)) · ‖x_T(t₀)‖₂ for {}",
                sig_up(r.constant.sup()),
                sig_down(r.rate.inf()),
                if c.network.signals.periodic {
                    "all real t₀ ≤ t (the signals repeat with period t_N − t_0)"
                } else {
                    "all t_0 ≤ t₀ ≤ t ≤ t_N (finite horizon)"
                }
            );
        }
        None => {
            let note = c
                .certificate
                .notes
                .first()
                .cloned()
                .unwrap_or_else(|| "μ₁ is not proved positive; no rate is claimed".into());
            let _ = writeln!(o, "paper     no rate: {note}");
        }
    }
}

/// `x ÷ Floquet` for the table's last column (`-` without a Floquet estimate).
fn floquet_ratio(x: f64, floquet: Option<f64>) -> String {
    floquet.map_or("-".to_string(), |f| format!("{:.3e}", x / f))
}

/// The table of rates asked for (proved lower end, constant, ratio to the Floquet estimate),
/// then the Floquet estimate itself.
fn rate_table(o: &mut String, c: &Certified) {
    let t = &c.transitions;
    let floquet = t.floquet;
    if c.bounds
        .iter()
        .any(|b| b != BoundName::Pe && b != BoundName::Settle)
    {
        let _ = writeln!(o);
        let _ = writeln!(
            o,
            "{:<13} {:>16} {:>16} {:>12}",
            "rate", "proved ≥", "constant ≤", "÷ Floquet"
        );
    }
    let mut row = |name: &str, r: Option<(f64, f64)>| {
        let b = BoundName::ALL.into_iter().find(|b| b.key() == name);
        if !b.is_some_and(|b| c.bounds.contains(b)) {
            return;
        }
        let _ = match r {
            Some((rate, constant)) => writeln!(
                o,
                "{name:<13} {:>16} {:>16} {:>12}",
                sig_down(rate),
                sig_up(constant),
                floquet_ratio(rate, floquet)
            ),
            None => writeln!(o, "{name:<13} {:>16}", "not proved"),
        };
    };
    row(
        "paper",
        c.analysis
            .rate
            .as_ref()
            .map(|r| (r.rate.inf(), r.constant.sup())),
    );
    row(
        "paper_best",
        c.paper_best
            .as_ref()
            .and_then(|b| b.analysis.rate.as_ref())
            .map(|r| (r.rate.inf(), r.constant.sup())),
    );
    row(
        "gramian",
        t.gramian.as_ref().map(|r| (r.rate.inf(), r.constant.sup())),
    );
    row(
        "contraction",
        t.contraction
            .as_ref()
            .map(|r| (r.rate.inf(), r.constant.sup())),
    );
    if c.network.signals.periodic {
        row(
            "periodic",
            t.best_periodic()
                .map(|r| (r.rate().inf(), r.constant().sup())),
        );
    }
    if let Some(opt) = &c.optimized {
        row(
            "lyapunov",
            opt.lyapunov
                .rate
                .as_ref()
                .map(|r| (r.rate.inf(), r.constant.sup())),
        );
    }
    if let Some(f) = floquet {
        let _ = writeln!(
            o,
            "{:<13} {:>16} {:>16} {:>12}",
            "floquet",
            format!("≈ {}", sig_down(f)),
            "(estimate)",
            "1"
        );
    }
}

/// The table of settling times `T*` at each `ε` (if settle was asked for): proved lower and
/// upper ends and their ratio.
fn settle_table(o: &mut String, c: &Certified) {
    if !c.bounds.contains(BoundName::Settle) || c.settle.is_empty() {
        return;
    }
    let _ = writeln!(o);
    let _ = writeln!(
        o,
        "{:<13} {:>16} {:>16} {:>12}",
        "settle at ε", "T* ≥", "T* ≤ (proved)", "upper/lower"
    );
    for (eps, r) in &c.settle {
        let _ = match r {
            Ok(t) => writeln!(
                o,
                "{:<13} {:>16} {:>16} {:>12}",
                format!("settle {eps:.0e}"),
                sig_down(t.lower),
                sig_up(t.upper),
                if t.lower > 0.0 {
                    format!("{:.4}", t.upper / t.lower)
                } else {
                    "-".to_string()
                }
            ),
            Err(_) => writeln!(
                o,
                "{:<13} {:>16}",
                format!("settle {eps:.0e}"),
                "not proved"
            ),
        };
    }
}

/// The step envelope `E(τ)` composed from the settle claims (its first steps and where it
/// ends), and its rate if it has one.
fn envelope_text(o: &mut String, c: &Certified) {
    let Some(env) = &c.certificate.envelope else {
        return;
    };
    // The first steps of E(τ), then where it ends.
    let shown: Vec<String> = env
        .points
        .iter()
        .take(6)
        .map(|p| format!("{} at {}", compact_up(p.factor, 4), compact_up(p.tau, 4)))
        .collect();
    let last = env.points.last().expect("an envelope has points");
    let _ = writeln!(
        o,
        "envelope      E(τ) ≤ {}{} ({} steps, composed from the settle claims; E(τ) ≤ {} \
         for τ ≥ {})",
        shown.join(", "),
        if env.points.len() > 6 { ", …" } else { "" },
        env.points.len(),
        compact_up(last.factor, 4),
        compact_up(last.tau, 4)
    );
    if let Some(r) = env.rate {
        // ‖δ(s + θ)‖₂ ≤ C·e^{−rθ}·‖δ(s)‖₂, from the steps alone (no grid-window constant).
        let _ = writeln!(
            o,
            "{:<13} {:>16} {:>16} {:>12}",
            "envelope rate",
            sig_down(r.rate),
            sig_up(r.constant),
            floquet_ratio(r.rate, c.transitions.floquet)
        );
    }
}

/// Every "not proved" says why: which inequality failed, with the float numbers.
fn not_proved_text(o: &mut String, c: &Certified) {
    let asked = |b: BoundName| c.bounds.contains(b);
    let mut why: Vec<(&str, String)> = Vec::new();
    if c.analysis.rate.is_none() && asked(BoundName::Paper) {
        why.push((
            "paper",
            "μ₁ is not proved positive (see PE above)".to_string(),
        ));
    }
    if asked(BoundName::PaperBest)
        && c.paper_best
            .as_ref()
            .and_then(|b| b.analysis.rate.as_ref())
            .is_none()
    {
        why.push((
            "paper_best",
            "no spanning tree and window searched left μ₁ > 0 provable".to_string(),
        ));
    }
    why.extend(c.transitions.unproved.iter().map(|(k, r)| (*k, r.clone())));
    if asked(BoundName::Settle) {
        why.extend(c.settle.iter().filter_map(|(eps, r)| {
            r.as_ref()
                .err()
                .map(|e| ("settle", format!("ε = {eps:e}: {e}")))
        }));
    }
    if !why.is_empty() {
        let _ = writeln!(o, "\nnot proved, and why:");
        for (k, r) in why {
            let _ = writeln!(o, "  {k:<12} {r}");
        }
    }
}

/// The tree and window the `paper_best` search found, and how it searched.
fn paper_best_text(o: &mut String, c: &Certified) {
    let Some(b) = &c.paper_best else {
        return;
    };
    let tree: Vec<&str> = b
        .tree
        .iter()
        .map(|&e| c.network.graph.edges[e].name.as_str())
        .collect();
    let _ = writeln!(
        o,
        "\npaper_best  tree {} and window T = {}: the largest paper rate the search found \
         (searched {} trees{} and {} windows, compared in floating point{}; the rate of \
         this pair is proved)",
        tree.join(","),
        b.window.mid(),
        b.trees_searched,
        if b.exhaustive {
            ": every spanning tree"
        } else {
            " by local search"
        },
        b.windows_searched,
        if b.budget_exhausted {
            "; the search stopped at its work budget, so the pair need not be a local optimum"
        } else {
            ""
        }
    );
}

/// What the optimiser found: the `μ₁` program's estimate and bottleneck windows, then (if
/// `lyapunov` was asked for) the Lyapunov SDP's solves.
fn optimizer_text(o: &mut String, c: &Certified) {
    let Some(opt) = &c.optimized else {
        return;
    };
    let _ = writeln!(o);
    let m = &opt.mu1;
    match (m.value, m.proved) {
        (Some(v), Some(pr)) => {
            let _ = writeln!(
                o,
                "μ₁ program  {} windows, solver {} ({} iterations): μ₁ ≈ {v}, proved ≥ {}",
                m.windows,
                m.run.status,
                m.run.iterations,
                sig_down(pr)
            );
        }
        _ => {
            let _ = writeln!(o, "μ₁ program  solver {}: no value", m.run.status);
        }
    }
    for b in &m.bottlenecks {
        let edges: Vec<String> = b
            .weakest
            .iter()
            .map(|(e, s)| format!("{e} ({:.0}%)", 100.0 * s))
            .collect();
        let _ = writeln!(
            o,
            "  bottleneck [{:.6}, {:.6}]  weight {:.3}  weakest tree edges {}",
            b.start,
            b.end,
            b.weight,
            edges.join(", ")
        );
    }
    if c.bounds.contains(BoundName::Lyapunov) {
        lyapunov_text(o, &opt.lyapunov);
    }
}

/// The Lyapunov SDP's solves: how many, how many failed, the time spent, the smallest
/// feasible `ρ` — or why every solve was skipped.
fn lyapunov_text(o: &mut String, l: &crate::optimize::lyapunov::LyapunovResult) {
    let skipped: Vec<&str> = l
        .runs
        .iter()
        .filter(|r| r.kind == RunKind::Skipped)
        .map(|r| r.status.strip_prefix("Skipped: ").unwrap_or(&r.status))
        .collect();
    if let (Some(why), true) = (skipped.first(), skipped.len() == l.runs.len()) {
        let _ = writeln!(o, "Lyapunov SDP skipped ({why}): no rates.lyapunov claim");
        return;
    }
    let failed = l.runs.iter().filter(|r| r.kind != RunKind::Solved).count();
    let _ = writeln!(
        o,
        "Lyapunov SDP {} solves ({} not solved: infeasible ρ or solver status; solver \
         {:.1} s, proofs {:.1} s){}",
        l.runs.len(),
        failed,
        l.solve_seconds,
        l.prove_seconds,
        l.rho_feasible.map_or(String::new(), |r| format!(
            ", smallest feasible ρ ≈ {r:.6e}"
        ))
    );
}

/// The verdicts on the network file's `[require]`, as `certify` prints them after the report
/// (empty when there are none): one line each, `met` with the claim that meets it, `UNMET`
/// with the reason.
pub fn requirements_text(verdicts: &[RequirementVerdict]) -> String {
    if verdicts.is_empty() {
        return String::new();
    }
    let unmet = verdicts.iter().filter(|v| !v.met).count();
    let mut o = String::new();
    let _ = writeln!(
        o,
        "\nrequirements ([require] of the network file): {} of {} met",
        verdicts.len() - unmet,
        verdicts.len()
    );
    for v in verdicts {
        let label = requirements::label(&v.require);
        let _ = match (&v.by, &v.reason) {
            (Some(by), _) if v.met => writeln!(o, "  met      {label}: by {by}"),
            (_, reason) => writeln!(
                o,
                "  UNMET    {label}: {}",
                reason.as_deref().unwrap_or("not met")
            ),
        };
    }
    o
}
