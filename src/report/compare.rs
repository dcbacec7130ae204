//! `pecert compare`: every certified rate at several gains `k`, next to the Floquet limit.
//!
//! Pure functions from data to output: [`row`] extracts one gain's rates from a
//! [`Certified`], and [`Comparison`] renders as a text table ([`comparison_text`]), JSON
//! ([`comparison_json`]) and an SVG plot of rate versus `k` on log–log axes
//! ([`comparison_svg`]). Running the certifications is `crate::app::compare`'s job.
//!
//! Every rate shown is the lower end of a proved enclosure, printed rounded *down*, so the
//! printed number is itself a valid bound; the Floquet rate is a floating-point *estimate*
//! (the yardstick, never a bound) and is printed as `≈`.

use std::fmt::Write as _;

use serde_json::{json, Map, Value};

use super::number::{compact_down, compact_near, compact_up};
use super::plot::{Figure, Panel, Scale, Series};
use crate::bounds::selection::BoundName;
use crate::pipeline::Certified;

/// The certified bounds compared, in table order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Bound {
    /// The paper's boxed formula for the certify tree and window.
    Paper,
    /// The paper's formula maximised over trees and windows.
    PaperBest,
    /// The paper's argument with the exact window gramian.
    Gramian,
    /// Euclidean contraction of every grid window.
    Contraction,
    /// Periodic rate (monodromy with a Stein metric, or the periodic chain).
    Periodic,
    /// The Lyapunov-decrease SDP's metric (`--optimize`), re-proved.
    Lyapunov,
}

impl Bound {
    /// Every bound, in table (and JSON) order.
    pub const ALL: [Bound; 6] = [
        Bound::Paper,
        Bound::PaperBest,
        Bound::Gramian,
        Bound::Contraction,
        Bound::Periodic,
        Bound::Lyapunov,
    ];

    /// The JSON key and table heading.
    pub fn key(self) -> &'static str {
        self.name().key()
    }

    /// The legend text of the plot.
    pub fn legend(self) -> &'static str {
        match self {
            Bound::Paper => "paper (boxed formula)",
            Bound::PaperBest => "paper_best (best tree and window)",
            Bound::Gramian => "gramian (exact window gramian)",
            Bound::Contraction => "contraction (Euclidean, per window)",
            Bound::Periodic => "periodic (monodromy or chain)",
            Bound::Lyapunov => "lyapunov (SDP metric)",
        }
    }

    fn color(self) -> &'static str {
        match self {
            Bound::Paper => "#d62728",
            Bound::PaperBest => "#ff7f0e",
            Bound::Gramian => "#9467bd",
            Bound::Contraction => "#2ca02c",
            Bound::Periodic => "#1f77b4",
            Bound::Lyapunov => "#8c564b",
        }
    }

    /// Bounds that usually lie on top of another (an optimised version of it) are dashed,
    /// so the one underneath shows through.
    fn dash(self) -> Option<&'static str> {
        match self {
            Bound::PaperBest | Bound::Lyapunov => Some("7,4"),
            _ => None,
        }
    }

    /// The `--bounds` name of the bound.
    pub fn name(self) -> BoundName {
        match self {
            Bound::Paper => BoundName::Paper,
            Bound::PaperBest => BoundName::PaperBest,
            Bound::Gramian => BoundName::Gramian,
            Bound::Contraction => BoundName::Contraction,
            Bound::Periodic => BoundName::Periodic,
            Bound::Lyapunov => BoundName::Lyapunov,
        }
    }

    fn index(self) -> usize {
        Bound::ALL
            .iter()
            .position(|&b| b == self)
            .expect("every bound is in ALL")
    }
}

/// One gain's results.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// The gain as the user wrote it (the first column of the table).
    pub gain_text: String,
    /// The gain (nearest binary64).
    pub gain: f64,
    /// The window `T` of the paper's bound (midpoint of its enclosure).
    pub window: f64,
    /// Proved lower bound of each rate, indexed like [`Bound::ALL`]; `None`: not proved (or
    /// not computed, see [`Comparison::computed`]).
    pub rates: [Option<f64>; 6],
    /// Floquet rate estimate (periodic signals only).
    pub floquet: Option<f64>,
    /// The settling time of the first `ε` computed: `(ε, lower, upper)`, `T*(ε) ∈ [lower,
    /// upper]` proved (`None`: not proved, or `settle` not computed).
    pub settle: Option<(f64, f64, f64)>,
}

impl Row {
    /// The proved lower bound of `b`, if any.
    pub fn rate(&self, b: Bound) -> Option<f64> {
        self.rates[b.index()]
    }

    /// `rate / floquet`, when both exist.
    pub fn ratio(&self, b: Bound) -> Option<f64> {
        Some(self.rate(b)? / self.floquet?)
    }
}

/// All gains' results for one network.
#[derive(Clone, Debug, PartialEq)]
pub struct Comparison {
    pub network: String,
    pub agents: usize,
    pub edges: usize,
    pub periodic: bool,
    /// Where the window came from (`--window`, the network file, a default).
    pub window_source: String,
    /// The bounds that were computed (columns of the table, lines of the plot).
    pub computed: Vec<Bound>,
    /// One per gain, in the order given.
    pub rows: Vec<Row>,
    /// Whether `settle` was computed (the settling-time column).
    pub settle: bool,
}

impl Comparison {
    /// The window shared by every row, if they share one.
    pub fn common_window(&self) -> Option<f64> {
        let w = self.rows.first()?.window;
        self.rows.iter().all(|r| r.window == w).then_some(w)
    }
}

/// The bounds a certification computed: those asked for (`--bounds`; by default the paper's
/// for its tree and window and the best ones, the gramian and contraction, the periodic rate
/// for periodic signals, the Lyapunov SDP with `--optimize`). A computed bound without a
/// proved rate shows as not proved.
pub fn computed_bounds(c: &Certified) -> Vec<Bound> {
    Bound::ALL
        .into_iter()
        .filter(|b| c.bounds.contains(b.name()))
        .collect()
}

/// Extracts one gain's proved rates (lower ends of their enclosures; a rate whose lower end
/// is not positive counts as not proved) and the Floquet estimate.
pub fn row(gain_text: &str, c: &Certified) -> Row {
    let positive = |x: f64| (x > 0.0 && x.is_finite()).then_some(x);
    let t = &c.transitions;
    let mut rates = [None; 6];
    rates[Bound::Paper.index()] = c
        .analysis
        .rate
        .as_ref()
        .and_then(|r| positive(r.rate.inf()));
    rates[Bound::PaperBest.index()] = c
        .paper_best
        .as_ref()
        .and_then(|b| b.analysis.rate.as_ref())
        .and_then(|r| positive(r.rate.inf()));
    rates[Bound::Gramian.index()] = t.gramian.as_ref().and_then(|r| positive(r.rate.inf()));
    rates[Bound::Contraction.index()] = t.contraction.as_ref().and_then(|r| positive(r.rate.inf()));
    if c.network.signals.periodic {
        rates[Bound::Periodic.index()] = t.best_periodic().and_then(|r| positive(r.rate().inf()));
    }
    if let Some(o) = &c.optimized {
        rates[Bound::Lyapunov.index()] = o
            .lyapunov
            .rate
            .as_ref()
            .and_then(|r| positive(r.rate.inf()));
    }
    for b in Bound::ALL {
        if !c.bounds.contains(b.name()) {
            rates[b.index()] = None;
        }
    }
    Row {
        gain_text: gain_text.trim().to_string(),
        gain: c.network.gain.nearest,
        window: c.analysis.window.mid(),
        rates,
        floquet: t.floquet.filter(|f| f.is_finite() && *f > 0.0),
        settle: c
            .settle
            .first()
            .filter(|_| c.bounds.contains(BoundName::Settle))
            .and_then(|(e, r)| r.as_ref().ok().map(|t| (*e, t.lower, t.upper))),
    }
}

/// Assembles the comparison from the certifications, one per gain (in the order given).
pub fn comparison(runs: &[(String, Certified)]) -> Comparison {
    let first = &runs.first().expect("at least one gain").1;
    let net = &first.network;
    let mut computed = computed_bounds(first);
    for (_, c) in &runs[1..] {
        for b in computed_bounds(c) {
            if !computed.contains(&b) {
                computed.push(b);
            }
        }
    }
    computed.sort_by_key(|b| b.index());
    Comparison {
        network: net.name.clone(),
        agents: net.graph.n(),
        edges: net.graph.m(),
        periodic: net.signals.periodic,
        window_source: first.window_source.to_string(),
        computed,
        rows: runs.iter().map(|(g, c)| row(g, c)).collect(),
        settle: runs
            .iter()
            .any(|(_, c)| c.bounds.contains(BoundName::Settle) && !c.settle.is_empty()),
    }
}

// ---------------------------------------------------------------------------------------------
// Numbers.

/// [`compact_near`] without trailing zeros in plain notation (`3`, `6.283185307`).
fn trimmed(x: f64, digits: usize) -> String {
    let s = compact_near(x, digits);
    if s.contains('.') && !s.contains('e') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

const DIGITS: usize = 4;

// ---------------------------------------------------------------------------------------------
// Text.

/// The table `pecert compare` prints: one row per gain, starting with the gain.
pub fn comparison_text(c: &Comparison) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "compare   {}: {} agents, {} edges, {}",
        c.network,
        c.agents,
        c.edges,
        if c.periodic {
            "periodic"
        } else {
            "finite horizon"
        }
    );
    let window = match c.common_window() {
        Some(w) => format!("T = {} ({})", trimmed(w, 10), c.window_source),
        None => format!("chosen per gain ({})", c.window_source),
    };
    let _ = writeln!(o, "window    {window}");
    let any_floquet = c.rows.iter().any(|r| r.floquet.is_some());
    let _ = writeln!(
        o,
        "rates     proved ≥ (rounded down){}; - : not proved",
        if any_floquet {
            ", each with its ratio to the Floquet limit in parentheses"
        } else if !c.periodic {
            "; no Floquet limit (not periodic), so no ratios"
        } else if !c.computed.contains(&Bound::Periodic) {
            "; no Floquet limit (`periodic` not in --bounds), so no ratios"
        } else {
            "; no Floquet estimate, so no ratios"
        }
    );
    let _ = writeln!(o);
    let cells: Vec<Vec<String>> = c
        .rows
        .iter()
        .map(|r| {
            let mut cells = vec![r.gain_text.clone()];
            for &b in &c.computed {
                cells.push(match (r.rate(b), r.ratio(b)) {
                    (Some(x), Some(q)) => {
                        format!("{} ({})", compact_down(x, DIGITS), compact_down(q, 4))
                    }
                    (Some(x), None) => compact_down(x, DIGITS),
                    (None, _) => "-".to_string(),
                });
            }
            if any_floquet {
                cells.push(match r.floquet {
                    Some(f) => format!("≈ {}", compact_near(f, DIGITS)),
                    None => "-".to_string(),
                });
            }
            if c.settle {
                cells.push(match r.settle {
                    Some((_, lo, up)) if lo > 0.0 => {
                        format!("{} (×{})", compact_up(up, DIGITS), compact_up(up / lo, 4))
                    }
                    Some((_, _, up)) => compact_up(up, DIGITS),
                    None => "-".to_string(),
                });
            }
            cells
        })
        .collect();
    let mut head: Vec<String> = vec!["gain".into()];
    head.extend(c.computed.iter().map(|b| b.key().to_string()));
    if any_floquet {
        head.push("floquet (estimate)".into());
    }
    let settle_eps = c.rows.iter().find_map(|r| r.settle.map(|s| s.0));
    if c.settle {
        head.push(match settle_eps {
            Some(e) => format!("settle T(ε = {})", compact_near(e, 3)),
            None => "settle T".to_string(),
        });
    }
    let widths: Vec<usize> = (0..head.len())
        .map(|j| {
            cells
                .iter()
                .map(|r| r[j].chars().count())
                .chain([head[j].chars().count()])
                .max()
                .unwrap_or(0)
        })
        .collect();
    let line = |cells: &[String]| {
        let mut s = format!("{:<w$}", cells[0], w = widths[0]);
        for (j, cell) in cells.iter().enumerate().skip(1) {
            let pad = widths[j] - cell.chars().count();
            s.push_str("  ");
            s.push_str(&" ".repeat(pad));
            s.push_str(cell);
        }
        s
    };
    let _ = writeln!(o, "{}", line(&head));
    for r in &cells {
        let _ = writeln!(o, "{}", line(r));
    }
    let _ = writeln!(o);
    if any_floquet {
        let _ = writeln!(
            o,
            "floquet: floating-point estimate of the best possible uniform rate, not a bound"
        );
    }
    if c.settle {
        let _ = writeln!(
            o,
            "settle: proved time after which ‖δ‖ is at most ε times what it was, from any start \
             (rounded up); in parentheses its ratio to the proved lower bound on the worst-case \
             settling time T*"
        );
    }
    if let Some(t) = trend(c) {
        let _ = writeln!(o, "{t}");
    }
    let over: Vec<String> = c
        .rows
        .iter()
        .flat_map(|r| {
            c.computed.iter().filter_map(move |&b| {
                r.ratio(b)
                    .filter(|&q| q > 1.0 + 1e-9)
                    .map(|q| format!("{} at k = {} (ratio {q})", b.key(), r.gain_text))
            })
        })
        .collect();
    if !over.is_empty() {
        let _ = writeln!(
            o,
            "WARNING: certified rate above the Floquet estimate: {} — the estimate is off or a \
             bound is unsound; please report it",
            over.join(", ")
        );
    }
    o
}

/// How the paper's bound and the Floquet rate change from the smallest to the largest gain
/// (both must be known there), e.g. `from k = 0.1 to k = 50: paper ×0.0024, Floquet ×247`.
pub fn trend(c: &Comparison) -> Option<String> {
    let mut rows: Vec<&Row> = c.rows.iter().collect();
    rows.sort_by(|a, b| a.gain.total_cmp(&b.gain));
    let (lo, hi) = (rows.first()?, rows.last()?);
    if lo.gain >= hi.gain {
        return None;
    }
    let mut parts = Vec::new();
    for b in [Bound::Paper, Bound::PaperBest] {
        if let (Some(a), Some(z)) = (lo.rate(b), hi.rate(b)) {
            parts.push(format!("{} ×{}", b.key(), compact_near(z / a, 3)));
        }
    }
    if let (Some(a), Some(z)) = (lo.floquet, hi.floquet) {
        parts.push(format!("Floquet ×{}", compact_near(z / a, 3)));
    }
    (!parts.is_empty()).then(|| {
        format!(
            "from k = {} to k = {}: {}",
            lo.gain_text,
            hi.gain_text,
            parts.join(", ")
        )
    })
}

// ---------------------------------------------------------------------------------------------
// JSON.

/// `{network, window, window_source, periodic, computed, rows: [{gain, window, paper,
/// paper_best, gramian, contraction, periodic, lyapunov, floquet}]}`; each rate is
/// `{"lower": r, "ratio": r/floquet}` (ratio `null` without a Floquet estimate) or `null`
/// (not proved, or not computed: see `computed`); `floquet` is `{"estimate": f}` or `null`.
pub fn comparison_json(c: &Comparison) -> Value {
    let rows: Vec<Value> = c
        .rows
        .iter()
        .map(|r| {
            let mut m = Map::new();
            m.insert("gain".into(), json!(r.gain));
            m.insert("window".into(), json!(r.window));
            for b in Bound::ALL {
                let v = match r.rate(b) {
                    Some(x) => json!({ "lower": x, "ratio": r.ratio(b) }),
                    None => Value::Null,
                };
                m.insert(b.key().into(), v);
            }
            m.insert(
                "floquet".into(),
                r.floquet.map_or(Value::Null, |f| json!({ "estimate": f })),
            );
            if c.settle {
                m.insert(
                    "settle".into(),
                    r.settle.map_or(
                        Value::Null,
                        |(e, lo, up)| json!({ "eps": e, "lower": lo, "upper": up }),
                    ),
                );
            }
            Value::Object(m)
        })
        .collect();
    json!({
        "network": c.network,
        "window": c.common_window(),
        "window_source": c.window_source,
        "periodic": c.periodic,
        "computed": c.computed.iter().map(|b| b.key()).collect::<Vec<_>>(),
        "rows": rows,
    })
}

// ---------------------------------------------------------------------------------------------
// Plot.

/// The line of bound `b` (its colour, dashed if [`Bound::dash`] says so).
fn bound_line(b: Bound, id: String, label: String, pts: Vec<(f64, f64)>) -> Series {
    let s = Series::line(id, pts)
        .label(label)
        .color(b.color())
        .width(1.8);
    match b.dash() {
        Some(d) => s.dashed(d),
        None => s,
    }
}

/// Rate versus `k` on log–log axes: one line with markers per computed bound (a gap where it
/// is not proved) and the Floquet limit, the legend below the axes, the network in the title.
/// Series ids are `bound:<key>` (line, labelled), `markers:<key>` and `limit:floquet`.
pub fn comparison_svg(c: &Comparison) -> String {
    let mut rows: Vec<&Row> = c.rows.iter().collect();
    rows.sort_by(|a, b| a.gain.total_cmp(&b.gain));
    let mut fig = Figure::new(format!("{} — certified rate versus gain k", c.network));
    let window = match c.common_window() {
        Some(w) => format!("window T = {}", trimmed(w, 6)),
        None => "window chosen per gain".to_string(),
    };
    let mut panel = Panel::new(
        &format!(
            "{} agents, {} edges, {}, {window}",
            c.agents,
            c.edges,
            if c.periodic {
                "periodic"
            } else {
                "finite horizon"
            }
        ),
        "gain k",
        "certified rate",
    )
    .x_scale(Scale::Log10)
    .y_scale(Scale::Log10);
    panel.height = 420.0;
    // A missing value is NaN: the plot breaks the line there.
    let nan = f64::NAN;
    for &b in &c.computed {
        let pts: Vec<(f64, f64)> = rows
            .iter()
            .map(|r| (r.gain, r.rate(b).unwrap_or(nan)))
            .collect();
        let proved = pts.iter().filter(|p| p.1.is_finite()).count();
        let label = if proved == 0 {
            format!("{} — not proved at any gain", b.legend())
        } else {
            b.legend().to_string()
        };
        panel.series.push(bound_line(
            b,
            format!("bound:{}", b.key()),
            label,
            pts.clone(),
        ));
        panel
            .series
            .push(Series::markers(format!("markers:{}", b.key()), pts).color(b.color()));
    }
    // The limit last, dashed, so the bounds just under it show through the gaps.
    if c.rows.iter().any(|r| r.floquet.is_some()) {
        let pts: Vec<(f64, f64)> = rows
            .iter()
            .map(|r| (r.gain, r.floquet.unwrap_or(nan)))
            .collect();
        panel.series.push(
            Series::line("limit:floquet".into(), pts.clone())
                .label("Floquet limit (estimate; no rate can exceed it)".into())
                .color("#000000")
                .dashed("5,4")
                .width(2.0),
        );
        panel.series.push(
            Series::markers("markers:floquet".into(), pts)
                .color("#000000")
                .cross(),
        );
    }
    panel.notes.push(
        "Each point is a proved lower bound on the rate at that gain; a gap in a line: not proved \
         at that gain."
            .into(),
    );
    if c.periodic {
        panel.notes.push(
            "The Floquet limit is a floating-point estimate of the best possible uniform rate, \
             the yardstick for every bound."
                .into(),
        );
    }
    if let Some(t) = trend(c) {
        panel.notes.push(t);
    }
    fig.panels.push(panel);
    // Near the limit the lines above merge on a log scale; the shortfall separates them.
    if c.rows.iter().any(|r| r.floquet.is_some()) {
        let mut gap = Panel::new(
            "How far below the Floquet limit: 1 − rate / Floquet (lower is tighter)",
            "gain k",
            "shortfall 1 − rate / Floquet",
        )
        .x_scale(Scale::Log10)
        .y_scale(Scale::Log10);
        gap.height = 300.0;
        for &b in &c.computed {
            let pts: Vec<(f64, f64)> = rows
                .iter()
                .map(|r| (r.gain, r.ratio(b).map_or(nan, |q| 1.0 - q)))
                .collect();
            gap.series.push(bound_line(
                b,
                format!("shortfall:{}", b.key()),
                b.key().into(),
                pts.clone(),
            ));
            gap.series.push(
                Series::markers(format!("shortfall-markers:{}", b.key()), pts).color(b.color()),
            );
        }
        gap.notes.push(
            "From the estimate, so approximate; a shortfall of 10⁻ⁿ means the bound is within \
             10⁻ⁿ of the limit (the limit itself would be 0, off the scale)."
                .into(),
        );
        fig.panels.push(gap);
    }
    fig.render()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounds_down() {
        assert_eq!(compact_down(1.4247713e-5, 4), "1.424e-5");
        assert_eq!(compact_down(0.60012, 4), "0.6001");
        assert_eq!(compact_down(0.99999, 4), "0.9999");
        assert_eq!(compact_down(1.0, 4), "1.000");
        assert_eq!(compact_down(20.4977, 4), "20.49");
        assert_eq!(compact_down(9.99999e-6, 4), "9.999e-6");
        assert_eq!(compact_down(1e-5, 4), "1.000e-5");
        assert_eq!(compact_near(0.99999, 4), "1.000");
        assert_eq!(compact_near(std::f64::consts::TAU, 10), "6.283185307");
        for x in [1.23456789e-7, 0.3, 0.1, 7.0, 123456.7, 2.0e-3, 9.9996e3] {
            let s = compact_down(x, 4);
            assert!(s.parse::<f64>().unwrap() <= x, "{s} > {x}");
        }
    }
}
