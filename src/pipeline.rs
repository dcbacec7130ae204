//! The certification pipeline below the CLI: load the network, apply the command line's
//! choices, run the analyses asked for (PE, the paper's formula, transitions, settling times,
//! the optimiser) and build the certificate. The commands of [`crate::app`] call it; it calls
//! nothing above it.

use std::path::{Path, PathBuf};

use crate::bounds::choice::{default_tree, default_windows};
use crate::bounds::paper_best::{paper_best, PaperBest};
use crate::bounds::selection::{BoundName, BoundSet};
use crate::bounds::settle::{settle_times, SettleBudget, SettleTime};
use crate::bounds::transition::{grid_transitions, transition_rates, TransitionRates};
use crate::bounds::{paper_analysis, PaperAnalysis};
use crate::certificate::writer::build_certificate;
use crate::certificate::Certificate;
use crate::model::limits::num_text;
use crate::model::network::{
    check_gain, check_window, parse_override, parse_tree_names, COMMAND_LINE,
};
use crate::model::{
    load_network_limited, Decimal, InputError, Network, WorkLimits, DEFAULT_MAX_INPUT_BYTES,
};
use crate::optimize::lyapunov::{lyapunov_sdp, LyapunovResult};
use crate::optimize::mu1::mu1_program;
use crate::optimize::{Optimized, SolverSettings};
use crate::rigor::pe::WindowProblem;
use crate::rigor::transition::{factor_bound, on_disagreement, Grid, HeldFactors};
use crate::rigor::window::CumulativeIntegrals;
use crate::rigor::Interval;
use crate::timings::stage;

/// Options of `pecert certify`.
#[derive(Clone, Debug, Default)]
pub struct CertifyArgs {
    pub network: PathBuf,
    pub gain: Option<String>,
    pub window: Option<String>,
    pub tree: Option<Vec<String>>,
    pub out: Option<PathBuf>,
    /// Run the Clarabel programs (μ₁ program, Lyapunov SDP) and prove their answers.
    pub optimize: bool,
    /// The bounds to compute (`--bounds`; `None`: every one that applies). See
    /// [`crate::bounds::selection`].
    pub bounds: Option<Vec<BoundName>>,
    /// Size cap on each input file (`--max-input-bytes`; default
    /// [`DEFAULT_MAX_INPUT_BYTES`]).
    pub max_input_bytes: Option<u64>,
    /// Work beyond these limits is refused before it starts (`--limit NAME=VALUE`).
    pub limits: WorkLimits,
    /// The `ε` of the settle claims (`--eps`, each `0 < ε < 1`; the CLI's default is
    /// [`DEFAULT_EPS`], also taken when the list is empty). The claims are computed for
    /// [`settle_eps`]: these and the network
    /// file's required ones.
    pub eps: Vec<Decimal>,
}

/// Most settling-time `ε` of one certification (`--eps` and `[require] settle` together).
pub const MAX_EPS: usize = 16;

/// The levels added to the settle claims for the envelope (`envelope`, composed from all of
/// them), after the `ε` asked for and the required ones, where not already among them: they
/// give the envelope its first steps.
pub const ENVELOPE_EPS: &str = "1e-1,1e-2";

/// The `--eps` list of `pecert certify` when none is given.
pub const DEFAULT_EPS: &str = "1e-3,1e-6";

/// Parses one item of `--eps`: a decimal, entered exactly, with `0 < ε < 1` provably. The
/// error says what is wrong; clap names the flag and the item.
pub fn parse_eps(text: &str) -> Result<Decimal, String> {
    let t = text.trim();
    if t.is_empty() {
        return Err("an empty item (give decimals separated by commas, e.g. 1e-3,1e-6)".into());
    }
    let d = parse_override(t, "--eps").map_err(|e| e.message)?;
    if d.enclosure.inf() > 0.0 && d.enclosure.sup() < 1.0 {
        Ok(d)
    } else {
        Err(format!(
            "ε must be > 0 and < 1 (the factor by which the disagreement must shrink), found \
             {}",
            crate::model::excerpt(t)
        ))
    }
}

/// The `ε` the settle claims are computed for: the `--eps` list in order, then each `ε` of
/// the network file's `[require] settle` that is not already in it, so that every settle
/// requirement has its own claim. Two decimals are the same `ε` when they write the same
/// binary64 into the claim (the largest binary64 `≤ ε`, the lower end of its enclosure).
pub fn settle_eps(eps: &[Decimal], net: &Network) -> Vec<Decimal> {
    let mut out: Vec<Decimal> = Vec::new();
    let required = net.require.settle.iter().map(|s| s.eps.value);
    for e in eps.iter().copied().chain(required) {
        if !out.iter().any(|o| o.enclosure.inf() == e.enclosure.inf()) {
            out.push(e);
        }
    }
    out
}

/// Where each choice came from, for the report.
#[derive(Clone, Debug)]
pub struct Certified {
    pub network: Network,
    /// The bounds asked for (`pe` always among them).
    pub bounds: BoundSet,
    /// `lambda`, `pe` and the paper's formula (the paper's rate is reported only when
    /// `paper` is asked for).
    pub analysis: PaperAnalysis,
    /// The transition-based rates asked for (the others `None`; all empty when none is
    /// asked for: then no transition is computed).
    pub transitions: TransitionRates,
    /// The paper's formula maximised over trees and windows (when asked for).
    pub paper_best: Option<PaperBest>,
    /// `settle` (when asked for): for each `ε` asked, its settling time or why none is claimed.
    pub settle: Vec<(f64, Result<SettleTime, String>)>,
    pub optimized: Option<Optimized>,
    pub certificate: Certificate,
    pub tree_source: &'static str,
    pub window_source: &'static str,
    /// The `ε` the settle claims are for ([`settle_eps`]: `--eps`, then the required ones).
    pub settle_eps: Vec<Decimal>,
}

impl Certified {
    /// True when every requirement of the network file's `[require]` is met (`certify`
    /// exits 1 otherwise, after writing the certificate).
    pub fn requirements_met(&self) -> bool {
        self.certificate.requirements.iter().all(|v| v.met)
    }
}

/// Loads the network, applies overrides, analyses, and builds the certificate.
pub fn certify(args: &CertifyArgs) -> Result<Certified, InputError> {
    let limits = &args.limits;
    let mut net = stage("load network and signals", || {
        load_network_limited(&args.network, max_bytes(args.max_input_bytes), Some(limits))
    })?;
    limits.check_network(&net)?;
    if let Some(out) = &args.out {
        refuse_input_overwrite(out, &net)?;
    }
    let bounds = BoundSet::resolve(args.bounds.as_deref(), net.signals.periodic, args.optimize)?;
    if bounds.contains(BoundName::PaperBest) {
        check_paper_best_work(limits, &net)?;
    }
    check_lyapunov_named(args, &net)?;
    let cl = Path::new(COMMAND_LINE);
    if let Some(g) = &args.gain {
        let g = parse_override(g, "--gain")?;
        check_gain(&g, cl, "--gain")?;
        net.gain = g;
    }
    let (tree, tree_source) = choose_tree(args, &net)?;
    let cum = stage("cumulative integrals", || {
        CumulativeIntegrals::new(&net.signals)
    });
    // The transition work limits bind only when a transition-based bound is asked for.
    let transition_limits = bounds.needs_transitions().then_some(limits);
    let window = choose_window(args, &net, &cum, transition_limits)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("certificate.json"));
    let settle_eps = all_settle_eps(args, &net, &bounds)?;
    // paper_best needs only the signals, so its search runs beside the PE analysis and the
    // transitions (each is deterministic on its own: the certificate does not depend on the
    // threads).
    let want_best = bounds.contains(BoundName::PaperBest);
    let (main, best) = rayon::join(
        || analyse(&net, &cum, &tree, window, &bounds, &settle_eps, limits),
        || {
            want_best
                .then(|| stage("paper_best", || paper_best(&net, &cum)))
                .flatten()
        },
    );
    let Analysed {
        analysis,
        window_source,
        mut transitions,
        settle,
    } = main?;
    let optimized = args.optimize.then(|| {
        stage("optimize", || {
            optimize(
                &net,
                &cum,
                &analysis,
                &transitions,
                bounds.contains(BoundName::Lyapunov),
                limits,
            )
        })
    });
    keep_asked_transitions(&mut transitions, &bounds);
    let proved_settle: Vec<SettleTime> = settle
        .iter()
        .filter_map(|(_, r)| r.as_ref().ok().cloned())
        .collect();
    let certificate = stage("certificate", || {
        build_certificate(
            &net,
            &bounds,
            &analysis,
            &transitions,
            best.as_ref(),
            &proved_settle,
            optimized.as_ref(),
            &out,
        )
    });
    Ok(Certified {
        network: net,
        bounds,
        analysis,
        transitions,
        paper_best: best,
        settle,
        optimized,
        certificate,
        tree_source,
        window_source,
        settle_eps,
    })
}

/// Asked for by name, a Lyapunov SDP above the limit `lyapunov_dim` is refused; implied by
/// `--optimize` alone, it is skipped with that status (the other bounds still stand).
fn check_lyapunov_named(args: &CertifyArgs, net: &Network) -> Result<(), InputError> {
    let limits = &args.limits;
    let named = |b| args.bounds.as_ref().is_some_and(|l| l.contains(&b));
    if named(BoundName::Lyapunov) {
        let p = net.graph.n().saturating_sub(1);
        limits.require(
            "lyapunov_dim",
            p as f64,
            Path::new(COMMAND_LINE),
            "--bounds",
            &format!("the Lyapunov SDP over {p}×{p} metrics"),
        )?;
    }
    Ok(())
}

/// The tree: `--tree`, else the network file's `certify.tree`, else the default (maximum
/// integrated weight); with where it came from.
fn choose_tree(
    args: &CertifyArgs,
    net: &Network,
) -> Result<(Vec<usize>, &'static str), InputError> {
    let cl = Path::new(COMMAND_LINE);
    Ok(match (&args.tree, &net.certify.tree) {
        (Some(names), _) => (parse_tree_names(&net.graph, names, cl, "--tree")?, "--tree"),
        (None, Some(names)) => (
            parse_tree_names(&net.graph, names, &net.path, "certify.tree")?,
            "network file",
        ),
        (None, None) => (default_tree(net), "default: maximum integrated weight"),
    })
}

/// The window: `--window`, else the network file's `certify.window`, else `None` (the
/// default windows, tried in turn); each within the transition work limits when those bind.
fn choose_window(
    args: &CertifyArgs,
    net: &Network,
    cum: &CumulativeIntegrals,
    transition_limits: Option<&WorkLimits>,
) -> Result<Option<(Interval, &'static str)>, InputError> {
    let cl = Path::new(COMMAND_LINE);
    Ok(match &args.window {
        Some(w) => {
            let w = parse_override(w, "--window")?;
            check_window(net, &w, cl, "--window")?;
            if let Some(limits) = transition_limits {
                check_transition_work(limits, net, cum, w.enclosure, cl, "--window")?;
            }
            Some((w.enclosure, "--window"))
        }
        None => match net.certify.window {
            Some(w) => {
                let field = "certify.window";
                if let Some(limits) = transition_limits {
                    check_transition_work(limits, net, cum, w.enclosure, &net.path, field)?;
                }
                Some((w.enclosure, "network file"))
            }
            None => {
                // The default windows: the period, or j/8 of the horizon (the shortest first).
                if let (Some(&w), Some(limits)) = (default_windows(net).first(), transition_limits)
                {
                    let file = net.signals.file.clone();
                    check_transition_work(limits, net, cum, w, &file, "signals")?;
                }
                None
            }
        },
    })
}

/// The `ε` of the settle claims: `--eps` (or the default), the required ones, then the
/// envelope's levels; at most [`MAX_EPS`] when `settle` is asked for.
fn all_settle_eps(
    args: &CertifyArgs,
    net: &Network,
    bounds: &BoundSet,
) -> Result<Vec<Decimal>, InputError> {
    // No --eps list (a library caller's default arguments): the CLI's default.
    let default_eps: Vec<Decimal>;
    let eps_asked = if args.eps.is_empty() {
        default_eps = DEFAULT_EPS
            .split(',')
            .map(|e| parse_eps(e).expect("the default ε parse"))
            .collect();
        &default_eps
    } else {
        &args.eps
    };
    let mut settle_eps = settle_eps(eps_asked, net);
    for e in ENVELOPE_EPS.split(',') {
        let e = parse_eps(e).expect("the envelope's levels parse");
        if !settle_eps
            .iter()
            .any(|o| o.enclosure.inf() == e.enclosure.inf())
        {
            settle_eps.push(e);
        }
    }
    // Each ε is a search of its own (bounded by settle_work): bound their number too.
    if bounds.contains(BoundName::Settle) && settle_eps.len() > MAX_EPS {
        return Err(InputError::field(
            Path::new(COMMAND_LINE),
            "--eps",
            None,
            format!(
                "{} settling-time ε (--eps, [require] settle and the envelope's levels \
                 {ENVELOPE_EPS} together), more than the {MAX_EPS} one certification computes",
                settle_eps.len()
            ),
        ));
    }
    Ok(settle_eps)
}

/// What the analyses of one certification found.
struct Analysed {
    analysis: PaperAnalysis,
    window_source: &'static str,
    transitions: TransitionRates,
    settle: Vec<(f64, Result<SettleTime, String>)>,
}

/// The PE analysis and the paper's formula for the window asked for, or the best of the
/// default windows; with where the window came from.
fn choose_analysis(
    net: &Network,
    cum: &CumulativeIntegrals,
    tree: &[usize],
    window: Option<(Interval, &'static str)>,
) -> Result<(PaperAnalysis, &'static str), InputError> {
    Ok(match window {
        Some((w, src)) => (paper_analysis(net, cum, tree, w), src),
        None => {
            let best = default_windows(net)
                .into_iter()
                .map(|w| paper_analysis(net, cum, tree, w))
                .max_by(|a, b| rate_key(a).total_cmp(&rate_key(b)))
                .ok_or_else(|| {
                    InputError::file(&net.path, "no window fits the horizon of the signals")
                })?;
            let src = if net.signals.periodic {
                "default: the period"
            } else {
                "default: best of j/8 of the horizon"
            };
            (best, src)
        }
    })
}

/// `lambda`, PE and the paper's rate for the window (or the best default window), then only
/// the work of the bounds asked for: no transition without a transition-based bound, no
/// settling time without `settle`.
fn analyse(
    net: &Network,
    cum: &CumulativeIntegrals,
    tree: &[usize],
    window: Option<(Interval, &'static str)>,
    bounds: &BoundSet,
    settle_eps: &[Decimal],
    limits: &WorkLimits,
) -> Result<Analysed, InputError> {
    // Only the work of the bounds asked for: no transition without a transition-based bound,
    // no paper_best search without paper_best, no Lyapunov SDP without lyapunov.
    // The held factors of every segment once (when they fit), for the transitions
    // and the settling times: they need neither the PE analysis nor the window, so they are
    // formed beside the PE analysis, and the settling times (which need only them) run beside
    // the analysis and the transitions (each part deterministic on its own).
    let want_settle = bounds.contains(BoundName::Settle);
    let (pe, factors) = rayon::join(
        || choose_analysis(net, cum, tree, window),
        || {
            if bounds.needs_transitions() || want_settle {
                stage("held factors", || {
                    HeldFactors::new(&net.graph, cum, net.gain.enclosure)
                })
            } else {
                HeldFactors::none()
            }
        },
    );
    let (pe, settle) = rayon::join(
        || {
            let (analysis, window_source) = pe?;
            let transitions = if bounds.needs_transitions() {
                stage("transitions", || {
                    transition_rates(net, cum, &analysis, &factors)
                })
            } else {
                TransitionRates::default()
            };
            Ok::<_, InputError>((analysis, window_source, transitions))
        },
        || {
            if want_settle {
                // Each ε as the largest binary64 not above its decimal: a claim for it
                // holds for the decimal.
                let eps: Vec<f64> = settle_eps.iter().map(|d| d.enclosure.inf()).collect();
                stage("settle", || settle_claims(net, cum, &factors, &eps, limits))
            } else {
                Vec::new()
            }
        },
    );
    let (analysis, window_source, transitions) = pe?;
    Ok(Analysed {
        analysis,
        window_source,
        transitions,
        settle,
    })
}

/// The settling times for each `ε` (`settle`), within the work limit `settle_work`: a search
/// that would need more, or segment factors that do not fit in memory, leaves that `ε`
/// out with the reason.
fn settle_claims(
    net: &Network,
    cum: &CumulativeIntegrals,
    factors: &HeldFactors,
    eps: &[f64],
    limits: &WorkLimits,
) -> Vec<(f64, Result<SettleTime, String>)> {
    let n = net.graph.n() as f64;
    let work = limits.settle_work as f64;
    // Each search needs at least three steps per grid cell (n³ + 2000 work each).
    let least = 3.0 * cum.segments() as f64 * (n.powi(3) + 2000.0);
    let reason = if factors.get().is_none() {
        Some("the held factors of the segments do not fit in memory".to_string())
    } else if least > work {
        Some(format!(
            "a settling-time search needs at least {} units of work here, above the limit \
             settle_work = {} (raise it with --limit settle_work=N)",
            num_text(least),
            limits.settle_work
        ))
    } else {
        None
    };
    if let Some(r) = reason {
        return eps.iter().map(|&e| (e, Err(r.clone()))).collect();
    }
    let entries = (limits.transition_entries as f64 / (n * n)).max(1.0);
    let budget = SettleBudget {
        work,
        cap: entries.min(1e9) as usize,
    };
    let results = settle_times(&net.graph, cum, net.gain.enclosure, factors, eps, budget);
    eps.iter().copied().zip(results).collect()
}

/// Drops the transition-based results of the bounds not asked for (`transition_rates`
/// computes them together; `periodic` takes the Floquet estimate with it).
fn keep_asked_transitions(t: &mut TransitionRates, bounds: &BoundSet) {
    if !bounds.contains(BoundName::Gramian) {
        t.gramian = None;
    }
    if !bounds.contains(BoundName::Contraction) {
        t.contraction = None;
    }
    if !bounds.contains(BoundName::Periodic) {
        t.periodic = None;
        t.chain = None;
        t.floquet = None;
    }
    t.unproved.retain(|(name, _)| {
        BoundName::ALL
            .into_iter()
            .any(|b| b.key() == *name && bounds.contains(b))
    });
}

/// Runs the μ₁ program and, when `lyapunov` is asked for, the Lyapunov SDP (Clarabel), and
/// proves what they propose.
fn optimize(
    net: &Network,
    cum: &CumulativeIntegrals,
    analysis: &PaperAnalysis,
    transitions: &TransitionRates,
    lyapunov: bool,
    limits: &WorkLimits,
) -> Optimized {
    let settings = SolverSettings {
        max_lyapunov_dim: usize::try_from(limits.lyapunov_dim).unwrap_or(usize::MAX),
        ..SolverSettings::default()
    };
    let pb = WindowProblem {
        cum,
        coords: &analysis.coords,
        window: analysis.window,
    };
    let mu1 = mu1_program(net, &pb, &settings);
    if !lyapunov {
        return Optimized {
            settings,
            mu1,
            lyapunov: LyapunovResult::not_run(),
        };
    }
    let cache = HeldFactors::new(&net.graph, cum, net.gain.enclosure);
    let (grid, phi) = grid_transitions(net, cum, analysis.window, &cache);
    let w = grid.window;
    let a: Vec<_> = phi.iter().map(on_disagreement).collect();
    let lyapunov = lyapunov_sdp(
        &a,
        w,
        grid.waits,
        transitions.contraction.as_ref(),
        &settings,
    );
    Optimized {
        settings,
        mu1,
        lyapunov,
    }
}

/// Refuses (before any work) a window whose grid of transition windows, or whose held segment
/// factors (`n × n` interval matrices each), exceed the limits; `file` and `field` name where
/// the window came from.
pub fn check_transition_work(
    limits: &WorkLimits,
    net: &Network,
    cum: &CumulativeIntegrals,
    window: inari::Interval,
    file: &Path,
    field: &str,
) -> Result<(), InputError> {
    let windows = Grid::count_bound(cum, window);
    let horizon = net.signals.end.nearest - net.signals.times[0].nearest;
    limits.require(
        "grid_windows",
        windows,
        file,
        field,
        &format!(
            "the window {} on the horizon {}",
            num_text(window.mid()),
            num_text(horizon)
        ),
    )?;
    let n = net.graph.n() as f64;
    let factors = factor_bound(cum.period.is_some(), cum.segments(), windows);
    limits.require(
        "transition_entries",
        factors * n * n,
        file,
        field,
        &format!(
            "the transition proofs multiply up to {factors} held segment factors of {n}×{n} \
             entries"
        ),
    )
}

/// Refuses (before any work) a `paper_best` search over more (tree, window) pairs than the
/// limit: the spanning trees it enumerates (or the local search's cap) × the N + 1 windows.
pub fn check_paper_best_work(limits: &WorkLimits, net: &Network) -> Result<(), InputError> {
    use crate::bounds::paper_best::{spanning_tree_count, EXHAUSTIVE_TREE_LIMIT, MAX_LOCAL_TREES};
    let count = spanning_tree_count(&net.graph);
    let trees = if count <= EXHAUSTIVE_TREE_LIMIT as f64 + 0.5 {
        count.round().max(1.0)
    } else {
        MAX_LOCAL_TREES as f64
    };
    let windows = net.signals.len() as f64 + 1.0;
    limits.require(
        "paper_best_pairs",
        trees * windows,
        &net.path,
        "edges",
        &format!("the paper_best search over {trees} spanning trees × {windows} windows"),
    )
}

/// Refuses an output path that is one of the certificate's own inputs (the network file or
/// its signals file), comparing canonical paths.
pub fn refuse_input_overwrite(out: &Path, net: &Network) -> Result<(), InputError> {
    let target = canonical_target(out);
    for input in [&net.path, &net.signals.file] {
        if let (Some(t), Ok(i)) = (&target, std::fs::canonicalize(input)) {
            if *t == i {
                return Err(InputError::field(
                    COMMAND_LINE,
                    "--out",
                    None,
                    format!(
                        "{} is an input of this certificate ({}); refusing to overwrite it",
                        out.display(),
                        input.display()
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// The canonical path `out` would have: itself if it exists, else its canonical folder
/// joined with its file name (`None` when the folder does not exist yet: then it is no input).
fn canonical_target(out: &Path) -> Option<PathBuf> {
    if let Ok(p) = std::fs::canonicalize(out) {
        return Some(p);
    }
    let dir = match out.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    Some(std::fs::canonicalize(dir).ok()?.join(out.file_name()?))
}

fn rate_key(a: &PaperAnalysis) -> f64 {
    a.rate.as_ref().map_or(f64::NEG_INFINITY, |r| r.rate.inf())
}

/// The size cap on each input file: `flag` (`--max-input-bytes`), else the default.
pub fn max_bytes(flag: Option<u64>) -> u64 {
    flag.unwrap_or(DEFAULT_MAX_INPUT_BYTES)
}
