//! The figure `pecert simulate --plot` writes.

use crate::model::Network;
use crate::report::plot::{palette, Figure, Panel, Scale, Series};

use super::dynamics::{SimSpec, Trace};
use super::envelope::{Envelope, Norm};
use crate::report::number::{short, short_dir};

/// The figure `pecert simulate --plot` writes: the agents (2-D paths with `y0`, otherwise
/// `x_i(t)`), then `‖x_T‖₂` and `‖δ‖₂` on log axes, each under every certified envelope on it.
///
/// `lower_ends` are the proved lower ends `(time.lower, ε)` of the settle claims: from some
/// start `s` and some `δ(s)`, `‖δ(s + θ)‖₂ > ε‖δ(s)‖₂` for all `θ ≤ time.lower`; drawn beside
/// the step envelope (scaled to the trace's `‖δ(t₀)‖₂`), they show how close it is to the
/// worst case.
pub fn simulation_svg(
    net: &Network,
    spec: &SimSpec,
    trace: &Trace,
    envs: &[Envelope],
    lower_ends: &[(f64, f64)],
) -> String {
    let mut fig = Figure::new(format!(
        "{} — {} agents, gain k = {}, simulated on [{}, {}]",
        net.name,
        trace.n,
        short(spec.gain),
        trace.times[0],
        spec.until
    ));
    fig.panels.push(agents_panel(net, spec, trace));
    for norm in norm_panels(net, trace, envs) {
        fig.panels.push(norm_panel(norm, spec, trace, lower_ends));
    }
    fig.render()
}

/// The agents' panel: each agent's path (2-D) or state over time, its start, and the
/// consensus (the conserved mean).
fn agents_panel(net: &Network, spec: &SimSpec, trace: &Trace) -> Panel {
    let t0 = trace.times[0];
    let mut agents = match &trace.y {
        Some(_) => Panel::new("Agent positions (x, y)", "x", "y").equal_aspect(),
        None => Panel::new("Agent states", "t", "x_i(t)"),
    };
    for a in 0..trace.n {
        let color = palette(a);
        let pts: Vec<(f64, f64)> = match &trace.y {
            Some(y) => trace.x.iter().zip(y).map(|(x, y)| (x[a], y[a])).collect(),
            None => trace
                .times
                .iter()
                .zip(&trace.x)
                .map(|(&t, x)| (t, x[a]))
                .collect(),
        };
        let start = pts[0];
        agents.series.push(
            Series::line(format!("agent:{}", net.graph.nodes[a]), pts)
                .label(format!("agent {}", net.graph.nodes[a]))
                .color(color),
        );
        agents.series.push(
            Series::markers(format!("start:{}", net.graph.nodes[a]), vec![start]).color(color),
        );
    }
    if trace.y.is_some() {
        agents.series.push(
            Series::markers(
                "consensus".to_string(),
                vec![(trace.mean[0], trace.mean[1])],
            )
            .label("consensus (mean), ○ = start".to_string())
            .color("#000000")
            .cross(),
        );
    } else {
        agents.series.push(
            Series::line(
                "consensus".to_string(),
                vec![(t0, trace.mean[0]), (spec.until, trace.mean[0])],
            )
            .label("consensus (mean)".to_string())
            .color("#000000")
            .dashed("2,3"),
        );
    }
    agents
}

/// One norm's panel, before drawing: the simulated values and the envelopes on them.
struct NormPanel<'a> {
    title: String,
    /// The norm's symbol (the y axis).
    sym: String,
    values: &'a [f64],
    /// The series id of the simulated values.
    key: String,
    envelopes: Vec<&'a Envelope>,
    /// The note shown when no envelope is on this norm.
    note: &'static str,
}

/// The norms' panels: the trace's `‖x_T‖₂` and `‖δ‖₂`, then `‖x_T'‖₂` for each other tree an
/// envelope bounds.
fn norm_panels<'a>(net: &Network, trace: &'a Trace, envs: &'a [Envelope]) -> Vec<NormPanel<'a>> {
    let two_d = trace.y.is_some();
    let names = |t: &[usize]| -> String {
        t.iter()
            .map(|&e| net.graph.edges[e].name.as_str())
            .collect::<Vec<_>>()
            .join(",")
    };
    let mut panels = Vec::new();
    for norm in [Norm::TreeEdges, Norm::Disagreement] {
        let sym = norm_label(norm, two_d);
        let (title, note) = match norm {
            Norm::TreeEdges => (
                format!(
                    "Tree-edge states {sym} (tree {}) under the certified envelopes",
                    names(&trace.tree)
                ),
                "no envelope on the tree-edge states is certified",
            ),
            Norm::Disagreement => (
                format!("Disagreement {sym} under the certified envelopes"),
                "no envelope on the disagreement is certified",
            ),
        };
        let envelopes: Vec<&Envelope> = envs
            .iter()
            .filter(|e| e.norm == norm && e.tree.is_none())
            .collect();
        let key = format!("norm:{}", norm.key());
        panels.push(NormPanel {
            title,
            sym,
            values: trace.norm(norm),
            key,
            envelopes,
            note,
        });
    }
    for (i, (t, values)) in trace.witness_norms.iter().enumerate() {
        let envelopes: Vec<&Envelope> =
            envs.iter().filter(|e| e.tree.as_ref() == Some(t)).collect();
        if envelopes.is_empty() {
            continue;
        }
        let sym = witness_label(two_d);
        let by: Vec<&str> = envelopes.iter().map(|e| e.name.as_str()).collect();
        let title = format!(
            "Tree-edge states {sym} of the tree T' = {} of {} under its envelope",
            names(t),
            by.join(", ")
        );
        let key = format!("norm:tree_edges:{}", i + 1);
        panels.push(NormPanel {
            title,
            sym,
            values,
            key,
            envelopes,
            note: "",
        });
    }
    panels
}

/// A norm's panel on a log axis: the simulated values, the step envelopes (with the settle
/// claims' proved lower ends), then the exponential envelopes.
fn norm_panel(np: NormPanel, spec: &SimSpec, trace: &Trace, lower_ends: &[(f64, f64)]) -> Panel {
    let t0 = trace.times[0];
    let mut p = Panel::new(&np.title, "t", &np.sym).y_scale(Scale::Log10);
    let n0 = np.values[0];
    p.series.push(
        Series::line(
            np.key,
            trace
                .times
                .iter()
                .copied()
                .zip(np.values.iter().copied())
                .collect(),
        )
        .label(format!("{} simulated", np.sym))
        .color("#111111")
        .width(1.6),
    );
    for env in np.envelopes.iter().filter(|e| !e.steps.is_empty()) {
        p.series.push(step_envelope_series(env, t0, n0, spec.until));
        if !lower_ends.is_empty() {
            let marks: Vec<(f64, f64)> = lower_ends
                .iter()
                .filter(|(lo, _)| t0 + lo <= spec.until)
                .map(|&(lo, e)| (t0 + lo, e * n0))
                .collect();
            p.series.push(
                Series::markers("settle:lower".to_string(), marks)
                    .label(
                        "proved worst case: from some start, still above ε·‖δ(s)‖₂ after \
                         this long"
                            .to_string(),
                    )
                    .color(envelope_color(&env.name)),
            );
        }
    }
    for env in np.envelopes.iter().filter(|e| e.steps.is_empty()) {
        p.series
            .push(exp_envelope_series(env, t0, n0, spec.until, &np.sym));
    }
    if np.envelopes.is_empty() {
        p.notes.push(np.note.to_string());
    }
    p
}

/// A step envelope `E(t − t₀)·n₀` as a staircase from `t0`, cut at `until`.
fn step_envelope_series(env: &Envelope, t0: f64, n0: f64, until: f64) -> Series {
    let mut pts = vec![(t0, n0)];
    let mut level = n0;
    for &(tau, f) in &env.steps {
        let t = t0 + tau;
        if t > until {
            break;
        }
        pts.push((t, level));
        level = f * n0;
        pts.push((t, level));
    }
    pts.push((until, level));
    Series::line(format!("envelope:{}", env.name), pts)
        .label(format!(
            "certified envelope E({})·{}: settle claims composed",
            if t0 == 0.0 {
                "t".to_string()
            } else {
                format!("t − {}", short(t0))
            },
            env.norm_at(&short(t0))
        ))
        .color(envelope_color(&env.name))
        .width(1.6)
}

/// An exponential envelope `C e^{−r(t−t₀)}·n₀` on `[t0, until]`, sampled at 129 points.
fn exp_envelope_series(env: &Envelope, t0: f64, n0: f64, until: f64, sym: &str) -> Series {
    let k = 128;
    let pts: Vec<(f64, f64)> = (0..=k)
        .map(|j| {
            let t = t0 + (until - t0) * j as f64 / k as f64;
            (t, env.bound(t0, n0, t))
        })
        .collect();
    Series::line(format!("envelope:{}", env.name), pts)
        .label(format!(
            "{} envelope: {} · e^(−{}·{}) · {}({})",
            env.name,
            short_dir(env.constant, true),
            short_dir(env.rate, false),
            if t0 == 0.0 {
                "t".to_string()
            } else {
                format!("(t − {})", short(t0))
            },
            sym,
            short(t0)
        ))
        .color(envelope_color(&env.name))
        .dashed("7,4")
        .width(1.6)
}

/// The symbol of `‖x_T'‖₂`, the tree-edge states of another tree.
pub(super) fn witness_label(two_d: bool) -> String {
    if two_d {
        "‖(x_T', y_T')‖₂".into()
    } else {
        "‖x_T'‖₂".into()
    }
}

/// The symbol of the norm `norm` (of both coordinates when `two_d`).
pub(super) fn norm_label(norm: Norm, two_d: bool) -> String {
    match (norm, two_d) {
        (Norm::TreeEdges, false) => "‖x_T‖₂".into(),
        (Norm::TreeEdges, true) => "‖(x_T, y_T)‖₂".into(),
        (Norm::Disagreement, false) => "‖δ‖₂".into(),
        (Norm::Disagreement, true) => "‖(δ_x, δ_y)‖₂".into(),
    }
}

/// The colour of an envelope (the same in every plot).
pub fn envelope_color(name: &str) -> &'static str {
    match name {
        "paper" => "#d62728",
        "paper_best" => "#8c564b",
        "gramian" => "#ff7f0e",
        "contraction" => "#1f77b4",
        "periodic" => "#2ca02c",
        "settle" => "#000080",
        _ => "#9467bd",
    }
}
