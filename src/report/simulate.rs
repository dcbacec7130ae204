//! Exact propagation of the held dynamics `ẋ = −k L(t) x` in floating point, for `pecert
//! simulate`: on held segment `i` the transition is `exp(−k h_i L_i)`, computed from the
//! symmetric eigen-decomposition `L_i = V Λ Vᵀ` as `V e^{−k h_i Λ} Vᵀ` (no ODE tolerance).
//!
//! A simulation is not a claim: everything here is `f64` and uses the nominal weights (the
//! midpoint of an uncertainty band), which lie inside every band the certificates cover. It
//! is the independent witness the envelopes are drawn against: every certified envelope must
//! lie above the simulated norm at every output time (up to the simulation's own rounding,
//! [`REL_TOL`]); one that does not is a soundness bug.
//!
//! Accuracy: the state is kept as its mean (conserved exactly by the dynamics) plus the
//! disagreement `δ`, which is propagated and re-centred after every segment. Rounding then
//! stays relative to `‖δ‖` however small it becomes, so the norms on the log axis are right to
//! many digits even after `δ` has decayed by 10⁻³⁰.

use std::fmt::Write as _;
use std::path::Path;

use nalgebra::{DMatrix, DVector};

use crate::model::network::COMMAND_LINE;
use crate::model::{InputError, Network};
use crate::pipeline::Certified;
use crate::rigor::eigen::sym_eigen;

/// Relative tolerance of the envelope check: the float simulation's own rounding (≈ n·10⁻¹⁶
/// per segment, relative to `‖δ‖`) stays far below this for any horizon a plot can show.
pub const REL_TOL: f64 = 1e-8;

/// What to simulate.
#[derive(Clone, Debug)]
pub struct SimSpec {
    /// Gain `k`.
    pub gain: f64,
    /// Initial state (first coordinate), one value per agent.
    pub x0: Vec<f64>,
    /// Initial second coordinate (2-D positions), if any.
    pub y0: Option<Vec<f64>>,
    /// Last output time.
    pub until: f64,
}

/// The simulated trajectory at the output times: `t_0`, every sample time after it (repeated
/// period after period for periodic signals) before `until`, and `until`.
#[derive(Clone, Debug)]
pub struct Trace {
    /// Number of agents.
    pub n: usize,
    /// Output times, increasing; the first is `t_0`, the last is `until`.
    pub times: Vec<f64>,
    /// `x[j]`: the first coordinate of every agent at `times[j]`.
    pub x: Vec<Vec<f64>>,
    /// `y[j]`: the second coordinate, when `y0` was given.
    pub y: Option<Vec<Vec<f64>>>,
    /// Mean of each coordinate (conserved): `[x̄]` or `[x̄, ȳ]`.
    pub mean: Vec<f64>,
    /// `‖δ(t)‖₂` over all coordinates, `δ = x − mean(x)·1`.
    pub disagreement: Vec<f64>,
    /// `‖x_T(t)‖₂` over all coordinates, `x_T = D_Tᵀx` the tree-edge states.
    pub tree_norm: Vec<f64>,
    /// The tree (edge indices) of `x_T`.
    pub tree: Vec<usize>,
    /// `‖x_T'(t)‖₂` for further trees `T'` (edge indices), computed from the same propagated
    /// disagreement as `tree_norm`: the trees of claims in another tree's coordinates
    /// (`paper_best`), see [`propagate_with_trees`].
    pub witness_norms: Vec<(Vec<usize>, Vec<f64>)>,
    /// Number of held segments propagated (including a partial last one).
    pub segments: usize,
}

/// Parses a comma-separated list of `n` finite numbers given to `flag` on the command line.
pub fn parse_state(text: &str, n: usize, flag: &str) -> Result<Vec<f64>, InputError> {
    let cells: Vec<&str> = text.split(',').map(str::trim).collect();
    if cells.len() != n {
        return Err(InputError::field(
            COMMAND_LINE,
            flag,
            None,
            format!(
                "expected {n} comma-separated values (one per agent), found {}",
                cells.len()
            ),
        ));
    }
    state_values(text).map_err(|m| InputError::field(COMMAND_LINE, flag, None, m))
}

/// The values of a comma-separated list of finite numbers (`--x0`, `--y0`), or which one is
/// not a finite number: the check of [`parse_state`] that needs no network (the command line
/// makes it before any file is read).
pub fn state_values(text: &str) -> Result<Vec<f64>, String> {
    text.split(',')
        .map(str::trim)
        .enumerate()
        .map(|(i, c)| match c.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(format!("value {} `{c}` is not a finite number", i + 1)),
        })
        .collect()
}

/// Checks that `until` is a valid end of a simulation of `net`: not before `t_0`, and not
/// after `t_N` for a finite horizon (the signals say nothing beyond it).
pub fn check_until(net: &Network, until: f64) -> Result<(), InputError> {
    let s = &net.signals;
    let t0 = s.times[0].nearest;
    if !until.is_finite() || until < t0 {
        return Err(InputError::field(
            COMMAND_LINE,
            "--until",
            None,
            format!(
                "the simulation starts at t_0 = {t0}; --until must not be earlier, found {until}"
            ),
        ));
    }
    if !s.periodic && until > s.end.nearest {
        return Err(InputError::field(
            COMMAND_LINE,
            "--until",
            None,
            format!(
                "{until} is beyond the finite horizon t_N = {} of the signals (periodic = \
                 false): nothing is known about the weights after t_N",
                s.end.nearest
            ),
        ));
    }
    Ok(())
}

/// One held segment: its Laplacian's eigen-decomposition (`None`: no active edge, `L = 0`).
struct Segment {
    eig: Option<(DMatrix<f64>, DVector<f64>)>,
    /// Cached `exp(−k h L)` for the full segment length `h`.
    full: Option<DMatrix<f64>>,
    h: f64,
}

impl Segment {
    fn new(net: &Network, i: usize, h: f64) -> Segment {
        let n = net.graph.n();
        let w = net.signals.weights.nominal_row(i);
        let eig = w.iter().any(|&x| x != 0.0).then(|| {
            let mut l = DMatrix::<f64>::zeros(n, n);
            for (e, ed) in net.graph.edges.iter().enumerate() {
                let (a, b) = (ed.head, ed.tail);
                l[(a, a)] += w[e];
                l[(b, b)] += w[e];
                l[(a, b)] -= w[e];
                l[(b, a)] -= w[e];
            }
            let (vals, vecs) = sym_eigen(l);
            (vecs, DVector::from_vec(vals))
        });
        Segment { eig, full: None, h }
    }

    /// `exp(−k s L)` (`None`: the identity).
    fn transition(&self, k: f64, s: f64) -> Option<DMatrix<f64>> {
        let (v, lam) = self.eig.as_ref()?;
        let d = lam.map(|l| (-k * s * l).exp());
        let mut vd = v.clone();
        for (c, &dc) in d.iter().enumerate() {
            vd.column_mut(c).scale_mut(dc);
        }
        Some(vd * v.transpose())
    }
}

/// Propagates the held dynamics exactly (see the module docs). `on_progress` is called with
/// the current time after every segment.
pub fn propagate(
    net: &Network,
    tree: &[usize],
    spec: &SimSpec,
    on_progress: &mut dyn FnMut(f64),
) -> Result<Trace, InputError> {
    propagate_with_trees(net, tree, &[], spec, on_progress)
}

/// `‖D_Tᵀδ‖₂` over all coordinates for the tree `tree` (edge indices): `√Σ_c Σ_{e∈T}
/// (δ_c[head e] − δ_c[tail e])²`.
fn tree_edge_norm(net: &Network, tree: &[usize], delta: &[DVector<f64>]) -> f64 {
    delta
        .iter()
        .map(|d| {
            tree.iter()
                .map(|&e| {
                    let ed = &net.graph.edges[e];
                    let v = d[ed.head] - d[ed.tail];
                    v * v
                })
                .sum::<f64>()
        })
        .sum::<f64>()
        .sqrt()
}

/// [`propagate`], also recording `‖x_T'(t)‖₂` for every tree `T'` of `others` (edge indices)
/// in [`Trace::witness_norms`], from the same propagated disagreement as `‖x_T‖₂`.
pub fn propagate_with_trees(
    net: &Network,
    tree: &[usize],
    others: &[Vec<usize>],
    spec: &SimSpec,
    on_progress: &mut dyn FnMut(f64),
) -> Result<Trace, InputError> {
    let n = net.graph.n();
    check_until(net, spec.until)?;
    if spec.x0.len() != n || spec.y0.as_ref().is_some_and(|y| y.len() != n) {
        return Err(InputError::field(
            COMMAND_LINE,
            "--x0",
            None,
            format!("expected one initial value per agent ({n})"),
        ));
    }
    let s = &net.signals;
    let big_n = s.len();
    let t0 = s.times[0].nearest;
    let tau = s.end.nearest - t0;
    let k = spec.gain;
    // Sample times and segment lengths (from the nominal times, the same in every period).
    let times: Vec<f64> = s.times.iter().map(|d| d.nearest).collect();
    let lengths: Vec<f64> = (0..big_n)
        .map(|i| {
            let next = if i + 1 < big_n {
                times[i + 1]
            } else {
                s.end.nearest
            };
            next - times[i]
        })
        .collect();
    // Cache full-segment transitions unless that would take a lot of memory.
    let cache = big_n.saturating_mul(n * n) <= 20_000_000;
    let mut segs: Vec<Option<Segment>> = (0..big_n).map(|_| None).collect();

    let mut copies: Vec<Vec<f64>> = vec![spec.x0.clone()];
    if let Some(y) = &spec.y0 {
        copies.push(y.clone());
    }
    let mean: Vec<f64> = copies
        .iter()
        .map(|c| c.iter().sum::<f64>() / n as f64)
        .collect();
    let mut delta: Vec<DVector<f64>> = copies
        .iter()
        .zip(&mean)
        .map(|(c, m)| DVector::from_iterator(n, c.iter().map(|v| v - m)))
        .collect();

    let mut trace = Trace {
        n,
        times: Vec::new(),
        x: Vec::new(),
        y: spec.y0.as_ref().map(|_| Vec::new()),
        mean: mean.clone(),
        disagreement: Vec::new(),
        tree_norm: Vec::new(),
        tree: tree.to_vec(),
        witness_norms: others.iter().map(|t| (t.clone(), Vec::new())).collect(),
        segments: 0,
    };
    let record = |trace: &mut Trace, t: f64, delta: &[DVector<f64>]| {
        trace.times.push(t);
        let pos = |c: usize| -> Vec<f64> { delta[c].iter().map(|d| d + mean[c]).collect() };
        trace.x.push(pos(0));
        if let Some(y) = trace.y.as_mut() {
            y.push(pos(1));
        }
        let dis: f64 = delta.iter().map(|d| d.norm_squared()).sum();
        trace.disagreement.push(dis.sqrt());
        trace.tree_norm.push(tree_edge_norm(net, tree, delta));
        for (t, norms) in trace.witness_norms.iter_mut() {
            norms.push(tree_edge_norm(net, t, delta));
        }
    };
    record(&mut trace, t0, &delta);
    // The first row is the initial state as given (mean + δ may differ in the last bit).
    trace.x[0] = spec.x0.clone();
    if let (Some(y), Some(y0)) = (trace.y.as_mut(), &spec.y0) {
        y[0] = y0.clone();
    }
    if spec.until == t0 {
        return Ok(trace);
    }
    // An output time within this distance of `until` is taken as `until` itself, so the last
    // row is at `until` without a sliver of a segment before it.
    let snap = 1e-12 * spec.until.abs().max(tau.abs()).max(1.0);
    let mut period = 0u64;
    'outer: loop {
        let base = period as f64 * tau;
        for i in 0..big_n {
            let start = times[i] + base;
            let end = if i + 1 < big_n {
                times[i + 1] + base
            } else {
                t0 + (period + 1) as f64 * tau
            };
            let seg = segs[i].get_or_insert_with(|| Segment::new(net, i, lengths[i]));
            let last = end >= spec.until - snap;
            let phi = if last && end > spec.until + snap {
                seg.transition(k, spec.until - start)
            } else if cache {
                if seg.full.is_none() {
                    seg.full = seg.transition(k, seg.h);
                }
                seg.full.clone()
            } else {
                seg.transition(k, seg.h)
            };
            if let Some(phi) = phi {
                for d in delta.iter_mut() {
                    let mut nd = &phi * &*d;
                    let m = nd.sum() / n as f64;
                    nd.add_scalar_mut(-m);
                    *d = nd;
                }
            }
            trace.segments += 1;
            if !cache {
                segs[i] = None;
            }
            if last {
                record(&mut trace, spec.until, &delta);
                on_progress(spec.until);
                break 'outer;
            }
            record(&mut trace, end, &delta);
            on_progress(end);
        }
        if !s.periodic {
            // A finite horizon ends at t_N; `check_until` guarantees until ≤ t_N.
            break;
        }
        period += 1;
    }
    Ok(trace)
}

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

/// `x` rounded to 10 significant digits (for summaries that must not flicker in the last bit).
pub fn sig10(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x + 0.0;
    }
    format!("{x:.9e}").parse().unwrap_or(x)
}

/// A short human-readable number: 4 significant digits.
pub fn short(x: f64) -> String {
    let x = x + 0.0;
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if (1e-3..1e5).contains(&a) {
        let digits = (3 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{x:.digits$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{x:.3e}")
    }
}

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
    use super::plot::{Figure, Panel, Scale, Series};
    let n = trace.n;
    let t0 = trace.times[0];
    let mut fig = Figure::new(format!(
        "{} — {} agents, gain k = {}, simulated on [{}, {}]",
        net.name,
        n,
        short(spec.gain),
        t0,
        spec.until
    ));
    // Agents.
    let mut agents = match &trace.y {
        Some(_) => Panel::new("Agent positions (x, y)", "x", "y").equal_aspect(),
        None => Panel::new("Agent states", "t", "x_i(t)"),
    };
    for a in 0..n {
        let color = super::plot::palette(a);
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
    fig.panels.push(agents);
    let two_d = trace.y.is_some();
    let names = |t: &[usize]| -> String {
        t.iter()
            .map(|&e| net.graph.edges[e].name.as_str())
            .collect::<Vec<_>>()
            .join(",")
    };
    // (title, norm symbol, simulated values, series id, envelopes, note when there are none):
    // the trace's ‖x_T‖₂ and ‖δ‖₂, then ‖x_T'‖₂ for each other tree an envelope bounds.
    let mut panels: Vec<(String, String, &[f64], String, Vec<&Envelope>, &str)> = Vec::new();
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
        let on: Vec<&Envelope> = envs
            .iter()
            .filter(|e| e.norm == norm && e.tree.is_none())
            .collect();
        let key = format!("norm:{}", norm.key());
        panels.push((title, sym, trace.norm(norm), key, on, note));
    }
    for (i, (t, values)) in trace.witness_norms.iter().enumerate() {
        let on: Vec<&Envelope> = envs.iter().filter(|e| e.tree.as_ref() == Some(t)).collect();
        if on.is_empty() {
            continue;
        }
        let sym = witness_label(two_d);
        let by: Vec<&str> = on.iter().map(|e| e.name.as_str()).collect();
        let title = format!(
            "Tree-edge states {sym} of the tree T' = {} of {} under its envelope",
            names(t),
            by.join(", ")
        );
        let key = format!("norm:tree_edges:{}", i + 1);
        panels.push((title, sym, values, key, on, ""));
    }
    for (title, sym, values, key, on, note) in panels {
        let color = "#111111";
        let mut p = Panel::new(&title, "t", &sym).y_scale(Scale::Log10);
        let n0 = values[0];
        p.series.push(
            Series::line(
                key,
                trace
                    .times
                    .iter()
                    .copied()
                    .zip(values.iter().copied())
                    .collect(),
            )
            .label(format!("{sym} simulated"))
            .color(color)
            .width(1.6),
        );
        for env in on.iter().filter(|e| !e.steps.is_empty()) {
            // E(t − t₀)·n₀ as a staircase, cut at `until`.
            let mut pts = vec![(t0, n0)];
            let mut level = n0;
            for &(tau, f) in &env.steps {
                let t = t0 + tau;
                if t > spec.until {
                    break;
                }
                pts.push((t, level));
                level = f * n0;
                pts.push((t, level));
            }
            pts.push((spec.until, level));
            p.series.push(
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
                    .width(1.6),
            );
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
        for env in on.iter().filter(|e| e.steps.is_empty()) {
            let k = 128;
            let pts: Vec<(f64, f64)> = (0..=k)
                .map(|j| {
                    let t = t0 + (spec.until - t0) * j as f64 / k as f64;
                    (t, env.bound(t0, n0, t))
                })
                .collect();
            p.series.push(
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
                    .width(1.6),
            );
        }
        if on.is_empty() {
            p.notes.push(note.to_string());
        }
        fig.panels.push(p);
    }
    fig.render()
}

/// The symbol of `‖x_T'‖₂`, the tree-edge states of another tree.
fn witness_label(two_d: bool) -> String {
    if two_d {
        "‖(x_T', y_T')‖₂".into()
    } else {
        "‖x_T'‖₂".into()
    }
}

fn norm_label(norm: Norm, two_d: bool) -> String {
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

/// `x` rounded outward to 4 significant digits (`up`: towards +∞), shown with [`short`].
fn short_dir(x: f64, up: bool) -> String {
    if x == 0.0 || !x.is_finite() {
        return short(x);
    }
    let e = x.abs().log10().floor();
    let scale = 10f64.powf(3.0 - e);
    let v = if up {
        (x * scale).ceil()
    } else {
        (x * scale).floor()
    } / scale;
    short(v)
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
