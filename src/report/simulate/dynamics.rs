//! The held dynamics `ẋ = −k L(t) x` propagated exactly in floating point (see the module
//! docs of [`super`]): the mean is kept apart and the disagreement `δ` propagated segment by
//! segment and re-centred.

use nalgebra::{DMatrix, DVector};

use crate::model::network::COMMAND_LINE;
use crate::model::{InputError, Network};
use crate::rigor::eigen::sym_eigen;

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
    check_spec(net, spec)?;
    let (mean, mut delta) = split_mean(spec);
    let mut trace = Trace::start(net, tree, others, spec, mean, &delta);
    let s = &net.signals;
    let t0 = s.times[0].nearest;
    if spec.until == t0 {
        return Ok(trace);
    }
    let big_n = s.len();
    let tau = s.end.nearest - t0;
    let mut held = HeldSegments::new(net);
    // An output time within this distance of `until` is taken as `until` itself, so the last
    // row is at `until` without a sliver of a segment before it.
    let snap = 1e-12 * spec.until.abs().max(tau.abs()).max(1.0);
    let mut period = 0u64;
    'outer: loop {
        let base = period as f64 * tau;
        for i in 0..big_n {
            let start = held.times[i] + base;
            let end = if i + 1 < big_n {
                held.times[i + 1] + base
            } else {
                t0 + (period + 1) as f64 * tau
            };
            let last = end >= spec.until - snap;
            // The last segment is cut at `until` unless it ends there (up to `snap`).
            let cut = (last && end > spec.until + snap).then_some(spec.until - start);
            if let Some(phi) = held.transition(net, i, spec.gain, cut) {
                advance(&mut delta, &phi);
            }
            trace.segments += 1;
            if last {
                trace.record(net, spec.until, &delta);
                on_progress(spec.until);
                break 'outer;
            }
            trace.record(net, end, &delta);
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

/// Checks `spec` against `net`: a valid `until` ([`check_until`]) and one initial value per
/// agent in each coordinate.
fn check_spec(net: &Network, spec: &SimSpec) -> Result<(), InputError> {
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
    Ok(())
}

/// The initial state split into the mean of each coordinate and the disagreement `δ` from it.
fn split_mean(spec: &SimSpec) -> (Vec<f64>, Vec<DVector<f64>>) {
    let n = spec.x0.len();
    let mut copies: Vec<Vec<f64>> = vec![spec.x0.clone()];
    if let Some(y) = &spec.y0 {
        copies.push(y.clone());
    }
    let mean: Vec<f64> = copies
        .iter()
        .map(|c| c.iter().sum::<f64>() / n as f64)
        .collect();
    let delta: Vec<DVector<f64>> = copies
        .iter()
        .zip(&mean)
        .map(|(c, m)| DVector::from_iterator(n, c.iter().map(|v| v - m)))
        .collect();
    (mean, delta)
}

/// `δ ← Φ δ` for each coordinate, re-centred to mean 0 (the dynamics conserve the mean; the
/// re-centring removes what rounding adds to it).
fn advance(delta: &mut [DVector<f64>], phi: &DMatrix<f64>) {
    for d in delta.iter_mut() {
        let mut nd = phi * &*d;
        let m = nd.sum() / nd.len() as f64;
        nd.add_scalar_mut(-m);
        *d = nd;
    }
}

impl Trace {
    /// A trace holding only its first row, at `t_0`: the initial state as given (mean + `δ`
    /// may differ from it in the last bit), with the norms of `δ`.
    fn start(
        net: &Network,
        tree: &[usize],
        others: &[Vec<usize>],
        spec: &SimSpec,
        mean: Vec<f64>,
        delta: &[DVector<f64>],
    ) -> Trace {
        let mut trace = Trace {
            n: net.graph.n(),
            times: Vec::new(),
            x: Vec::new(),
            y: spec.y0.as_ref().map(|_| Vec::new()),
            mean,
            disagreement: Vec::new(),
            tree_norm: Vec::new(),
            tree: tree.to_vec(),
            witness_norms: others.iter().map(|t| (t.clone(), Vec::new())).collect(),
            segments: 0,
        };
        trace.record(net, net.signals.times[0].nearest, delta);
        trace.x[0] = spec.x0.clone();
        if let (Some(y), Some(y0)) = (trace.y.as_mut(), &spec.y0) {
            y[0] = y0.clone();
        }
        trace
    }

    /// Appends the row at time `t` of the state `mean + δ`, with its norms.
    fn record(&mut self, net: &Network, t: f64, delta: &[DVector<f64>]) {
        self.times.push(t);
        let mean = &self.mean;
        let pos = |c: usize| -> Vec<f64> { delta[c].iter().map(|d| d + mean[c]).collect() };
        self.x.push(pos(0));
        if let Some(y) = self.y.as_mut() {
            y.push(pos(1));
        }
        let dis: f64 = delta.iter().map(|d| d.norm_squared()).sum();
        self.disagreement.push(dis.sqrt());
        self.tree_norm.push(tree_edge_norm(net, &self.tree, delta));
        for (t, norms) in self.witness_norms.iter_mut() {
            norms.push(tree_edge_norm(net, t, delta));
        }
    }
}

/// The held segments of one period, built on first use: their sample times, lengths (from
/// the nominal times, the same in every period) and eigen-decompositions.
struct HeldSegments {
    times: Vec<f64>,
    lengths: Vec<f64>,
    /// Whether full-segment transitions are kept (unless that would take a lot of memory).
    cache: bool,
    segs: Vec<Option<Segment>>,
}

impl HeldSegments {
    fn new(net: &Network) -> HeldSegments {
        let s = &net.signals;
        let big_n = s.len();
        let n = net.graph.n();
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
        HeldSegments {
            times,
            lengths,
            cache: big_n.saturating_mul(n * n) <= 20_000_000,
            segs: (0..big_n).map(|_| None).collect(),
        }
    }

    /// `exp(−k h L_i)` over segment `i`, or over its first `cut` time units (`None`: the
    /// identity, no active edge).
    fn transition(
        &mut self,
        net: &Network,
        i: usize,
        k: f64,
        cut: Option<f64>,
    ) -> Option<DMatrix<f64>> {
        let h = self.lengths[i];
        let seg = self.segs[i].get_or_insert_with(|| Segment::new(net, i, h));
        let phi = match cut {
            Some(s) => seg.transition(k, s),
            None if self.cache => {
                if seg.full.is_none() {
                    seg.full = seg.transition(k, seg.h);
                }
                seg.full.clone()
            }
            None => seg.transition(k, seg.h),
        };
        if !self.cache {
            self.segs[i] = None;
        }
        phi
    }
}
