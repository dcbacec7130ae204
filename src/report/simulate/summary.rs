//! What `pecert simulate` prints and writes besides the figure: the summary text and JSON,
//! the trace as CSV (numbers in the styles of [`crate::report::number`]).

use std::fmt::Write as _;
use std::path::Path;

use crate::model::{InputError, Network};

use super::dynamics::{SimSpec, Trace};
use super::envelope::{EnvelopeCheck, Norm};
use super::svg::{norm_label, witness_label};
use crate::report::number::{short, short_dir, sig10};

/// The trace as CSV: header `t,x1..xn[,y1..yn]`, one row per output time, numbers in Rust's
/// shortest round-trip form.
pub fn trace_csv(trace: &Trace) -> String {
    let n = trace.n;
    let mut o = String::with_capacity(trace.times.len() * (n + 1) * 22);
    o.push('t');
    for a in 1..=n {
        let _ = write!(o, ",x{a}");
    }
    if trace.y.is_some() {
        for a in 1..=n {
            let _ = write!(o, ",y{a}");
        }
    }
    o.push('\n');
    for (j, t) in trace.times.iter().enumerate() {
        let _ = write!(o, "{t}");
        for v in &trace.x[j] {
            let _ = write!(o, ",{v}");
        }
        if let Some(y) = &trace.y {
            for v in &y[j] {
                let _ = write!(o, ",{v}");
            }
        }
        o.push('\n');
    }
    o
}

/// Writes `text` to `path` (creating its folder); errors name the file.
pub fn write_output(path: &Path, text: &str, what: &str) -> Result<(), InputError> {
    let res = (|| {
        if let Some(dir) = path.parent() {
            if !dir.as_os_str().is_empty() {
                std::fs::create_dir_all(dir)?;
            }
        }
        std::fs::write(path, text)
    })();
    res.map_err(|e| InputError::file(path, format!("cannot write the {what}: {e}")))
}

/// Files written by a simulation, for the summaries.
#[derive(Clone, Debug, Default)]
pub struct Written {
    pub plot: Option<std::path::PathBuf>,
    pub csv: Option<std::path::PathBuf>,
}

/// The text `pecert simulate` prints.
pub fn summary_text(
    net: &Network,
    spec: &SimSpec,
    trace: &Trace,
    checks: &[EnvelopeCheck],
    written: &Written,
) -> String {
    let mut o = String::new();
    trajectory_lines(&mut o, net, spec, trace, checks);
    envelope_lines(&mut o, trace, checks);
    if let Some(p) = &written.csv {
        let _ = writeln!(
            o,
            "wrote     {} (trace, {} rows)",
            p.display(),
            trace.times.len()
        );
    }
    if let Some(p) = &written.plot {
        let _ = writeln!(o, "wrote     {} (plot)", p.display());
    }
    o
}

/// The run, the consensus mean, the final norms, and the norms on the envelopes' trees.
fn trajectory_lines(
    o: &mut String,
    net: &Network,
    spec: &SimSpec,
    trace: &Trace,
    checks: &[EnvelopeCheck],
) {
    let t0 = trace.times[0];
    let last = trace.times.len() - 1;
    let two_d = trace.y.is_some();
    let _ = writeln!(
        o,
        "simulate  {}: {} agents, {}, gain k = {}, t ∈ [{}, {}] ({})",
        net.name,
        trace.n,
        if two_d { "2-D (x, y)" } else { "1-D" },
        short(spec.gain),
        t0,
        spec.until,
        if net.signals.periodic {
            "periodic signals, repeated"
        } else {
            "finite horizon"
        }
    );
    let _ = writeln!(
        o,
        "          exact: {} held segments (matrix exponentials), {} output times",
        trace.segments,
        trace.times.len()
    );
    let means: Vec<String> = trace.mean.iter().map(|&m| short(m)).collect();
    let _ = writeln!(
        o,
        "consensus mean {} = {}",
        if two_d { "(x̄, ȳ)" } else { "x̄" },
        if two_d {
            format!("({})", means.join(", "))
        } else {
            means.join("")
        }
    );
    for norm in [Norm::Disagreement, Norm::TreeEdges] {
        let v = trace.norm(norm);
        let name = norm_label(norm, two_d);
        let _ = writeln!(
            o,
            "{:<9} {name} = {} at t = {} (from {} at t = {})",
            if norm == Norm::Disagreement {
                "final"
            } else {
                ""
            },
            short(v[last]),
            spec.until,
            short(v[0]),
            t0
        );
    }
    let tree: Vec<&str> = trace
        .tree
        .iter()
        .map(|&e| net.graph.edges[e].name.as_str())
        .collect();
    let _ = writeln!(o, "          tree of x_T: {}", tree.join(","));
    for (t, v) in &trace.witness_norms {
        let by: Vec<&str> = checks
            .iter()
            .filter(|c| c.envelope.tree.as_ref() == Some(t))
            .map(|c| c.envelope.name.as_str())
            .collect();
        let names: Vec<&str> = t
            .iter()
            .map(|&e| net.graph.edges[e].name.as_str())
            .collect();
        let _ = writeln!(
            o,
            "          {} = {} at t = {} (from {} at t = {}), tree T' = {} of {}",
            witness_label(two_d),
            short(v[last]),
            spec.until,
            short(v[0]),
            t0,
            names.join(","),
            by.join(", ")
        );
    }
}

/// One line per certified envelope (held at every output time, or where it was violated),
/// then the verdict over all of them.
fn envelope_lines(o: &mut String, trace: &Trace, checks: &[EnvelopeCheck]) {
    let t0 = trace.times[0];
    if checks.is_empty() {
        let _ = writeln!(o, "envelope  none certified");
    }
    for c in checks {
        let e = &c.envelope;
        let since = if t0 == 0.0 {
            "t".to_string()
        } else {
            format!("(t − {})", short(t0))
        };
        let shape = if e.steps.is_empty() {
            format!(
                "{} · exp(−{} · {since})",
                short_dir(e.constant, true),
                short_dir(e.rate, false)
            )
        } else {
            format!("E({since}) [{} steps]", e.steps.len())
        };
        let _ = writeln!(
            o,
            "envelope  {:<12} {} ≤ {shape} · {}: {}",
            e.name.as_str(),
            e.norm_at("t"),
            e.norm_at(&short(t0)),
            if !c.checked {
                "NOT CHECKED: the trace has no norm for this envelope's tree".to_string()
            } else if c.held {
                format!(
                    "held at all {} output times (closest: {} of the bound, at t = {})",
                    trace.times.len(),
                    short(c.closest),
                    short(c.closest_at)
                )
            } else {
                format!(
                    "VIOLATED from t = {} (worst: {} × the bound at t = {}) — a soundness bug",
                    short(c.first_violation.unwrap_or(f64::NAN)),
                    short(c.closest),
                    short(c.closest_at)
                )
            }
        );
    }
    if checks.iter().all(|c| c.held) {
        if !checks.is_empty() {
            let _ = writeln!(o, "all envelopes held at every output time");
        }
    } else if checks.iter().any(|c| !c.checked) {
        let _ = writeln!(o, "NOT CHECKED: an envelope's tree was not simulated");
    } else {
        let _ = writeln!(
            o,
            "SOUNDNESS BUG: a certified envelope is below the exact simulation; please report it"
        );
    }
}

/// The JSON `pecert simulate --json` prints. Simulated values are rounded to 10 significant
/// digits; the certified rates and constants are the proved binary64 values.
pub fn summary_json(
    net: &Network,
    spec: &SimSpec,
    trace: &Trace,
    checks: &[EnvelopeCheck],
    written: &Written,
) -> serde_json::Value {
    use serde_json::json;
    let last = trace.times.len() - 1;
    let r = |v: &[f64]| -> Vec<f64> { v.iter().map(|&x| sig10(x)).collect() };
    let mut fin = json!({
        "x": r(&trace.x[last]),
        "disagreement": sig10(trace.disagreement[last]),
        "tree_edges": sig10(trace.tree_norm[last]),
    });
    if let Some(y) = &trace.y {
        fin["y"] = json!(r(&y[last]));
    }
    let names = |t: &[usize]| -> Vec<String> {
        t.iter().map(|&e| net.graph.edges[e].name.clone()).collect()
    };
    let witness: Vec<serde_json::Value> = trace
        .witness_norms
        .iter()
        .map(|(t, v)| {
            json!({
                "tree": names(t),
                "initial": sig10(v[0]),
                "final": sig10(v[last]),
            })
        })
        .collect();
    let envs: Vec<serde_json::Value> = checks
        .iter()
        .map(|c| {
            let mut e = json!({
                "name": c.envelope.name,
                "norm": c.envelope.norm.key(),
                "rate": (c.envelope.steps.is_empty()).then_some(c.envelope.rate),
                "constant": (c.envelope.steps.is_empty()).then_some(c.envelope.constant),

                "tree": c.envelope.tree.as_ref().map(|t| names(t)),
                "held": c.held,
                "closest_ratio": sig10(c.closest),
                "closest_at": sig10(c.closest_at),
                "first_violation": c.first_violation.map(sig10),
            });
            if !c.envelope.steps.is_empty() {
                e["steps"] = json!(c.envelope.steps);
            }
            e
        })
        .collect();
    let path = |p: &Option<std::path::PathBuf>| p.as_ref().map(|p| p.display().to_string());
    json!({
        "network": net.name,
        "agents": trace.n,
        "coordinates": if trace.y.is_some() { 2 } else { 1 },
        "gain": spec.gain,
        "periodic": net.signals.periodic,
        "start": trace.times[0],
        "until": spec.until,
        "segments": trace.segments,
        "output_times": trace.times.len(),
        "tree": trace.tree.iter().map(|&e| net.graph.edges[e].name.clone()).collect::<Vec<_>>(),
        "mean": r(&trace.mean),
        "initial": {
            "disagreement": sig10(trace.disagreement[0]),
            "tree_edges": sig10(trace.tree_norm[0]),
        },
        "final": fin,
        "witness_trees": witness,
        "envelopes": envs,
        "held": checks.iter().all(|c| c.held),
        "plot": path(&written.plot),
        "csv": path(&written.csv),
    })
}
