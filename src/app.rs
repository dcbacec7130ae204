//! The commands behind the CLI, as library functions that return text and exit codes, so the
//! binary stays thin and the tests can call them.

use std::path::{Path, PathBuf};

use crate::bounds::choice::{default_tree, default_windows};
use crate::bounds::paper_best::{paper_best, PaperBest};
use crate::bounds::selection::{BoundName, BoundSet};
use crate::bounds::settle::{settle_times, SettleBudget, SettleTime};
use crate::bounds::transition::{grid_transitions, transition_rates, TransitionRates};
use crate::bounds::{paper_analysis, PaperAnalysis};
use crate::certificate::checker::check_certificate_with;
use crate::certificate::writer::build_certificate;
use crate::certificate::Certificate;
use crate::model::limits::num_text;
use crate::model::network::{
    check_gain, check_window, parse_override, parse_tree_names, COMMAND_LINE,
};
use crate::model::{
    load_network_limited, Decimal, InputError, InputPolicy, Network, WorkLimits,
    DEFAULT_MAX_INPUT_BYTES,
};
use crate::optimize::lyapunov::{lyapunov_sdp, LyapunovResult};
use crate::optimize::mu1::{mu1_program, Mu1Result};
use crate::optimize::SolverSettings;
pub use crate::report::check::CheckFormat;
use crate::rigor::pe::WindowProblem;
use crate::rigor::transition::{factor_bound, on_disagreement, Grid, HeldFactors};
use crate::rigor::window::CumulativeIntegrals;

/// Exit codes (part of the contract).
pub mod exit {
    /// Everything asked for was done; every checked claim holds.
    pub const OK: i32 = 0;
    /// A claim was refused, a requirement of the network file's `[require]` is not met, or
    /// an input changed since the certificate was written.
    pub const REFUSED: i32 = 1;
    /// Bad input: a file cannot be read or parsed, or an argument is invalid.
    pub const BAD_INPUT: i32 = 2;
}

/// The value parsers of the command line (clap `value_parser`s, so a bad value is clap's
/// `error: invalid value 'V' for '--flag <FLAG>': REASON`, exit 2, before any file is read).
/// Each makes the checks of its value that need no input file, with the messages of the
/// library's own checks, and returns the text as given: the commands parse it again, with the
/// same result, and make the checks that need the network (a window within the horizon, one
/// `--x0` value per agent, `--until` not before `t_0`, the `--tree` edges).
pub mod args {
    use std::path::Path;

    use crate::model::network::{check_gain, check_window_positive, parse_override, COMMAND_LINE};
    use crate::model::WorkLimits;

    /// `--gain K`: a decimal, `0 < K ≤ 1e100` provably.
    pub fn gain(text: &str) -> Result<String, String> {
        parse_override(text, "--gain")
            .and_then(|g| check_gain(&g, Path::new(COMMAND_LINE), "--gain"))
            .map(|()| text.to_string())
            .map_err(|e| e.message)
    }

    /// `--window T`: a decimal, `T > 0` provably (the horizon's bounds need the network).
    pub fn window(text: &str) -> Result<String, String> {
        parse_override(text, "--window")
            .and_then(|w| check_window_positive(&w, Path::new(COMMAND_LINE), "--window"))
            .map(|()| text.to_string())
            .map_err(|e| e.message)
    }

    /// `--until T`: a finite decimal (not before `t_0` and, for a finite horizon, not after
    /// `t_N`: that needs the network).
    pub fn until(text: &str) -> Result<String, String> {
        parse_override(text, "--until")
            .map(|_| text.to_string())
            .map_err(|e| e.message)
    }

    /// `--gains LIST`: see [`super::parse_gains`].
    pub fn gains(text: &str) -> Result<String, String> {
        super::parse_gains(text)
            .map(|_| text.to_string())
            .map_err(|e| e.message)
    }

    /// `--x0`, `--y0`: comma-separated finite numbers (one per agent: that needs the network).
    pub fn state(text: &str) -> Result<String, String> {
        crate::report::simulate::state_values(text).map(|_| text.to_string())
    }

    /// `--limit NAME=VALUE`: a known limit, a positive integer (see [`WorkLimits::set`]).
    pub fn limit(text: &str) -> Result<String, String> {
        WorkLimits::default()
            .set(text)
            .map(|()| text.to_string())
            .map_err(|e| e.message)
    }
}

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

/// What `--optimize` found (the solver proposes; only proved numbers become claims).
#[derive(Clone, Debug)]
pub struct Optimized {
    pub settings: SolverSettings,
    pub mu1: Mu1Result,
    pub lyapunov: LyapunovResult,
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
    let mut net =
        load_network_limited(&args.network, max_bytes(args.max_input_bytes), Some(limits))?;
    limits.check_network(&net)?;
    if let Some(out) = &args.out {
        refuse_input_overwrite(out, &net)?;
    }
    let bounds = BoundSet::resolve(args.bounds.as_deref(), net.signals.periodic, args.optimize)?;
    if bounds.contains(BoundName::PaperBest) {
        check_paper_best_work(limits, &net)?;
    }
    // Asked for by name, a Lyapunov SDP above the limit is refused; implied by --optimize
    // alone, it is skipped with that status (the other bounds still stand).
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
    // The transition work limits bind only when a transition-based bound is asked for.
    let transition_limits = bounds.needs_transitions().then_some(limits);
    let cl = Path::new(COMMAND_LINE);
    if let Some(g) = &args.gain {
        let g = parse_override(g, "--gain")?;
        check_gain(&g, cl, "--gain")?;
        net.gain = g;
    }
    let (tree, tree_source) = match (&args.tree, &net.certify.tree) {
        (Some(names), _) => (parse_tree_names(&net.graph, names, cl, "--tree")?, "--tree"),
        (None, Some(names)) => (
            parse_tree_names(&net.graph, names, &net.path, "certify.tree")?,
            "network file",
        ),
        (None, None) => (default_tree(&net), "default: maximum integrated weight"),
    };
    let cum = CumulativeIntegrals::new(&net.signals);
    let window = match &args.window {
        Some(w) => {
            let w = parse_override(w, "--window")?;
            check_window(&net, &w, cl, "--window")?;
            if let Some(limits) = transition_limits {
                check_transition_work(limits, &net, &cum, w.enclosure, cl, "--window")?;
            }
            Some((w.enclosure, "--window"))
        }
        None => match net.certify.window {
            Some(w) => {
                let field = "certify.window";
                if let Some(limits) = transition_limits {
                    check_transition_work(limits, &net, &cum, w.enclosure, &net.path, field)?;
                }
                Some((w.enclosure, "network file"))
            }
            None => {
                // The default windows: the period, or j/8 of the horizon (the shortest first).
                if let (Some(&w), Some(limits)) = (default_windows(&net).first(), transition_limits)
                {
                    let file = net.signals.file.clone();
                    check_transition_work(limits, &net, &cum, w, &file, "signals")?;
                }
                None
            }
        },
    };
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("certificate.json"));
    // paper_best needs only the signals, so its search runs beside the PE analysis and the
    // transitions (each is deterministic on its own: the certificate does not depend on the
    // threads).
    let want_best = bounds.contains(BoundName::PaperBest);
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
    let mut settle_eps = settle_eps(eps_asked, &net);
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
    let (main, best) = rayon::join(
        || -> Result<_, InputError> {
            let (analysis, window_source) = match window {
                Some((w, src)) => (paper_analysis(&net, &cum, &tree, w), src),
                None => {
                    let best = default_windows(&net)
                        .into_iter()
                        .map(|w| paper_analysis(&net, &cum, &tree, w))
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
            };
            // Only the work of the bounds asked for: no transition without a transition-based bound,
            // no paper_best search without paper_best, no Lyapunov SDP without lyapunov.
            // The held factors of every segment once (when they fit), for the transitions
            // and the settling times.
            let want_settle = bounds.contains(BoundName::Settle);
            let factors = if bounds.needs_transitions() || want_settle {
                HeldFactors::new(&net.graph, &cum, net.gain.enclosure)
            } else {
                HeldFactors::none()
            };
            let transitions = if bounds.needs_transitions() {
                transition_rates(&net, &cum, &analysis, &factors)
            } else {
                TransitionRates::default()
            };
            let settle = if want_settle {
                // Each ε as the largest binary64 not above its decimal: a claim for it
                // holds for the decimal.
                let eps: Vec<f64> = settle_eps.iter().map(|d| d.enclosure.inf()).collect();
                settle_claims(&net, &cum, &factors, &eps, limits)
            } else {
                Vec::new()
            };
            Ok((analysis, window_source, transitions, settle))
        },
        || want_best.then(|| paper_best(&net, &cum)).flatten(),
    );
    let (analysis, window_source, mut transitions, settle) = main?;
    let optimized = args.optimize.then(|| {
        optimize(
            &net,
            &cum,
            &analysis,
            &transitions,
            bounds.contains(BoundName::Lyapunov),
            limits,
        )
    });
    keep_asked_transitions(&mut transitions, &bounds);
    let proved_settle: Vec<SettleTime> = settle
        .iter()
        .filter_map(|(_, r)| r.as_ref().ok().cloned())
        .collect();
    let certificate = build_certificate(
        &net,
        &bounds,
        &analysis,
        &transitions,
        best.as_ref(),
        &proved_settle,
        optimized.as_ref(),
        &out,
    );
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

/// The certificate as JSON text (pretty, with a final newline). Refuses a certificate that
/// holds a non-finite number (serde would write it as `null`, which no checker reads),
/// naming its JSON path.
pub fn certificate_json(cert: &Certificate) -> Result<String, String> {
    let value = serde_json::to_value(cert).map_err(|e| e.to_string())?;
    if let Some(at) = first_null(&value, String::new()) {
        return Err(format!(
            "the certificate holds a non-finite number at `{at}`; it is not written"
        ));
    }
    // Written from the struct, not the map, so the keys keep the format's order.
    let mut text = serde_json::to_string_pretty(cert).map_err(|e| e.to_string())?;
    text.push('\n');
    Ok(text)
}

fn first_null(v: &serde_json::Value, at: String) -> Option<String> {
    use serde_json::Value;
    let join = |k: &str| {
        if at.is_empty() {
            k.to_string()
        } else {
            format!("{at}.{k}")
        }
    };
    match v {
        Value::Null => Some(at),
        Value::Array(items) => items
            .iter()
            .enumerate()
            .find_map(|(i, x)| first_null(x, format!("{at}[{i}]"))),
        Value::Object(map) => map.iter().find_map(|(k, x)| first_null(x, join(k))),
        _ => None,
    }
}

/// Writes the certificate of `c` to `path` atomically: the JSON goes to a temporary file in
/// the same folder, is flushed to disk, then renamed over `path`, so `path` is either left
/// as it was or holds the whole certificate; the temporary file is removed on any error.
/// Refuses (exit 2) to overwrite an input of the certificate and to write a non-finite
/// number.
pub fn write_certificate(path: &Path, c: &Certified) -> Result<(), InputError> {
    use std::io::Write as _;
    refuse_input_overwrite(path, &c.network)?;
    let text = certificate_json(&c.certificate).map_err(|m| InputError::file(path, m))?;
    let fail = |what: &str, e: std::io::Error| {
        InputError::file(path, format!("cannot write certificate: {what}: {e}"))
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::create_dir_all(&dir).map_err(|e| fail("cannot create the folder", e))?;
    let name = path
        .file_name()
        .ok_or_else(|| InputError::file(path, "cannot write certificate: not a file name"))?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".{}.tmp", std::process::id()));
    let tmp = dir.join(tmp_name);
    let result = (|| {
        let mut f = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)
            .map_err(|e| fail("cannot create a temporary file", e))?;
        f.write_all(text.as_bytes())
            .and_then(|()| f.sync_all())
            .map_err(|e| fail("cannot write the temporary file", e))?;
        drop(f);
        std::fs::rename(&tmp, path).map_err(|e| fail("cannot rename the temporary file", e))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

fn rate_key(a: &PaperAnalysis) -> f64 {
    a.rate.as_ref().map_or(f64::NEG_INFINITY, |r| r.rate.inf())
}

/// Human-readable report of a certification: what was proved, then the verdict on each
/// requirement (when the network file has any).
pub fn certify_report(c: &Certified) -> String {
    let mut text = crate::report::text::certify_text(c);
    text.push_str(&crate::report::text::requirements_text(
        &c.certificate.requirements,
    ));
    text
}

/// The size cap on each input file: `flag` (`--max-input-bytes`), else the default.
fn max_bytes(flag: Option<u64>) -> u64 {
    flag.unwrap_or(DEFAULT_MAX_INPUT_BYTES)
}

/// What `pecert check` found: the report (stdout), why each certificate that could not be
/// checked could not (stderr), and the exit code.
#[derive(Clone, Debug)]
pub struct Checked {
    /// The report in the format asked for. The text report leaves out the certificates that
    /// could not be checked; the JSON and JUnit reports hold them too (status `error`).
    pub report: String,
    /// One `FILE[:LINE[:COL]]: message` per certificate that could not be checked.
    pub errors: Vec<String>,
    /// The worst over the certificates (see [`check_as`]).
    pub code: i32,
}

/// Runs `check` on each certificate under `policy` (the CLI confines the inputs a certificate
/// names to the working directory's tree and `--allow-inputs`) and within `limits` (work
/// beyond them is refused before it starts, exit 2), with the text report (see
/// [`check_as`]).
pub fn check(paths: &[PathBuf], policy: &InputPolicy, limits: &WorkLimits) -> Checked {
    check_as(paths, policy, limits, CheckFormat::Text)
}

/// [`check`] with the report in `format` (`--format text|json|junit`). The exit code is the
/// worst over the certificates: 2 if one cannot be checked, else 1 if a claim is refused or a
/// requirement of its network file is not met, else 0.
pub fn check_as(
    paths: &[PathBuf],
    policy: &InputPolicy,
    limits: &WorkLimits,
    format: CheckFormat,
) -> Checked {
    let outcomes: Vec<_> = paths
        .iter()
        .map(|p| (p.clone(), check_certificate_with(p, policy, limits)))
        .collect();
    Checked {
        report: crate::report::check::render(&outcomes, format),
        errors: crate::report::check::errors(&outcomes),
        code: crate::report::check::exit_code(&outcomes),
    }
}

/// Options of `pecert simulate`.
#[derive(Clone, Debug, Default)]
pub struct SimulateArgs {
    pub network: PathBuf,
    /// Initial first coordinates, comma-separated, one per agent.
    pub x0: String,
    /// Initial second coordinates (2-D positions), comma-separated.
    pub y0: Option<String>,
    /// Last output time.
    pub until: String,
    /// Gain k (overrides the network file), as for `certify`.
    pub gain: Option<String>,
    /// Where to write the SVG plot.
    pub plot: Option<PathBuf>,
    /// Where to write the CSV trace.
    pub csv: Option<PathBuf>,
    /// No progress bar.
    pub quiet: bool,
    /// Size cap on each input file (`--max-input-bytes`).
    pub max_input_bytes: Option<u64>,
    /// Work beyond these limits is refused before it starts (`--limit NAME=VALUE`).
    pub limits: WorkLimits,
}

/// What `pecert simulate` did.
#[derive(Clone, Debug)]
pub struct Simulated {
    pub certified: Certified,
    pub spec: crate::report::simulate::SimSpec,
    pub trace: crate::report::simulate::Trace,
    pub checks: Vec<crate::report::simulate::EnvelopeCheck>,
    /// The summary `pecert simulate` prints, and its `--json` form.
    pub text: String,
    pub json: serde_json::Value,
    /// [`exit::OK`] when every envelope held at every output time, else [`exit::REFUSED`]
    /// (a certified envelope below an exact simulation is a soundness bug).
    pub code: i32,
}

/// Certifies the network, propagates the held dynamics exactly from `x0` (and `y0`) to
/// `until`, checks every certified envelope at every output time, and writes the plot and the
/// CSV trace if asked. Bad arguments or unwritable files are [`InputError`]s (exit 2).
pub fn simulate(args: &SimulateArgs) -> Result<Simulated, InputError> {
    use crate::report::progress::{enabled, Bar, Spinner};
    use crate::report::simulate as sim;
    let show = enabled(args.quiet);
    // Validate the arguments against the network before the (possibly long) certification.
    let until = parse_override(&args.until, "--until")?.nearest;
    let net = load_network_limited(
        &args.network,
        max_bytes(args.max_input_bytes),
        Some(&args.limits),
    )?;
    let n = net.graph.n();
    let x0 = sim::parse_state(&args.x0, n, "--x0")?;
    let y0 = match &args.y0 {
        Some(y) => Some(sim::parse_state(y, n, "--y0")?),
        None => None,
    };
    sim::check_until(&net, until)?;
    check_trace_work(&args.limits, &net, until)?;
    let certified = {
        let _spinner = Spinner::new("certifying the envelopes", show);
        certify(&CertifyArgs {
            network: args.network.clone(),
            gain: args.gain.clone(),
            max_input_bytes: args.max_input_bytes,
            limits: args.limits.clone(),
            ..Default::default()
        })?
    };
    let net = &certified.network;
    let spec = sim::SimSpec {
        gain: net.gain.nearest,
        x0,
        y0,
        until,
    };
    let t0 = net.signals.times[0].nearest;
    let span = (until - t0).max(f64::MIN_POSITIVE);
    let mut bar = Bar::new("simulating", 1000, show);
    // Claims in another tree's coordinates (paper_best) are checked on that tree's x_T'.
    let envs = sim::envelopes(&certified);
    let others = sim::witness_trees(&envs);
    let tree = &certified.analysis.coords.tree;
    let trace = sim::propagate_with_trees(net, tree, &others, &spec, &mut |t| {
        bar.set(((t - t0) / span * 1000.0) as u64)
    })?;
    bar.finish();
    let checks = sim::check_envelopes(&trace, &envs);
    let written = sim::Written {
        plot: args.plot.clone(),
        csv: args.csv.clone(),
    };
    if let Some(p) = &args.csv {
        sim::write_output(p, &sim::trace_csv(&trace), "CSV trace")?;
    }
    if let Some(p) = &args.plot {
        let lower_ends: Vec<(f64, f64)> = certified
            .certificate
            .settle
            .iter()
            .filter(|c| c.time.lower > 0.0)
            .map(|c| (c.time.lower, c.eps))
            .collect();
        let svg = sim::simulation_svg(net, &spec, &trace, &envs, &lower_ends);
        sim::write_output(p, &svg, "plot")?;
    }
    let text = sim::summary_text(net, &spec, &trace, &checks, &written);
    let json = sim::summary_json(net, &spec, &trace, &checks, &written);
    let code = if checks.iter().all(|c| c.held) {
        exit::OK
    } else {
        exit::REFUSED
    };
    Ok(Simulated {
        certified,
        spec,
        trace,
        checks,
        text,
        json,
        code,
    })
}

/// Refuses (before any work) a simulation that would record more than the limit of values:
/// one row of `n` values per held segment up to `until` (for periodic signals, the segments of
/// every period begun before `until`).
pub fn check_trace_work(limits: &WorkLimits, net: &Network, until: f64) -> Result<(), InputError> {
    let s = &net.signals;
    let t0 = s.times[0].nearest;
    let periods = if s.periodic {
        ((until - t0) / (s.end.nearest - t0)).ceil().max(1.0)
    } else {
        1.0
    };
    let rows = periods * s.len() as f64 + 1.0;
    limits.require(
        "trace_entries",
        rows * net.graph.n() as f64,
        Path::new(COMMAND_LINE),
        "--until",
        &format!(
            "simulating to {} records {} rows of {} values",
            num_text(until),
            num_text(rows),
            net.graph.n()
        ),
    )
}

/// The gains `pecert compare` uses without `--gains`.
pub const DEFAULT_GAINS: &str = "0.1,0.5,1,2,5,10,20,50";

/// Options of `pecert compare`.
#[derive(Clone, Debug, Default)]
pub struct CompareArgs {
    pub network: PathBuf,
    /// Comma-separated gains (default [`DEFAULT_GAINS`]).
    pub gains: Option<String>,
    /// Window length T (overrides [certify] window), as for `certify`.
    pub window: Option<String>,
    /// Where to write the SVG plot (rate versus k, log–log).
    pub plot: Option<PathBuf>,
    /// Also run the Lyapunov SDP (and the μ₁ program) at every gain.
    pub optimize: bool,
    /// The bounds to compute at every gain (`--bounds`, as for `certify`).
    pub bounds: Option<Vec<BoundName>>,
    /// No progress bar.
    pub quiet: bool,
    /// Size cap on each input file (`--max-input-bytes`).
    pub max_input_bytes: Option<u64>,
    /// Work beyond these limits is refused before it starts (`--limit NAME=VALUE`).
    pub limits: WorkLimits,
}

/// What `pecert compare` found.
#[derive(Clone, Debug)]
pub struct Compared {
    pub comparison: crate::report::compare::Comparison,
    /// The table `pecert compare` prints, and its `--json` form.
    pub text: String,
    pub json: serde_json::Value,
}

/// Parses a `--gains` list: comma-separated decimals, each > 0. Errors name the field
/// `--gains` and the bad item (exit 2). Returns each item's text with its value.
pub fn parse_gains(list: &str) -> Result<Vec<(String, f64)>, InputError> {
    let bad = |msg: String| InputError::field(COMMAND_LINE, "--gains", None, msg);
    if list.trim().is_empty() {
        return Err(bad("the list of gains is empty".into()));
    }
    let mut out = Vec::new();
    for (i, item) in list.split(',').enumerate() {
        let item = item.trim();
        let at = format!("item {}", i + 1);
        if item.is_empty() {
            return Err(bad(format!("{at} is empty (in `{list}`)")));
        }
        let g = parse_override(item, "--gains").map_err(|e| bad(format!("{at}: {}", e.message)))?;
        check_gain(&g, Path::new(COMMAND_LINE), "--gains")
            .map_err(|e| bad(format!("{at}: `{item}`: {}", e.message)))?;
        out.push((item.to_string(), g.nearest));
    }
    Ok(out)
}

/// Certifies the network at every gain of `--gains` (progress bar over the gains) and
/// assembles the comparison table, its JSON, and the plot if asked. Bad arguments, bad
/// inputs and an unwritable plot are [`InputError`]s (exit 2).
pub fn compare(args: &CompareArgs) -> Result<Compared, InputError> {
    use crate::report::compare as cmp;
    use crate::report::progress::{enabled, Bar};
    let gains = parse_gains(args.gains.as_deref().unwrap_or(DEFAULT_GAINS))?;
    if let Some(b) = &args.bounds {
        if b.iter().all(|&x| x == BoundName::Pe) {
            return Err(InputError::field(
                COMMAND_LINE,
                "--bounds",
                None,
                "compare compares rates: name at least one bound besides pe",
            ));
        }
    }
    let mut bar = Bar::new(
        "certifying at each gain",
        gains.len() as u64,
        enabled(args.quiet),
    );
    let mut runs = Vec::with_capacity(gains.len());
    for (i, (text, _)) in gains.iter().enumerate() {
        bar.set(i as u64);
        let c = certify(&CertifyArgs {
            network: args.network.clone(),
            gain: Some(text.clone()),
            window: args.window.clone(),
            optimize: args.optimize,
            bounds: args.bounds.clone(),
            max_input_bytes: args.max_input_bytes,
            limits: args.limits.clone(),
            // The settling-time column: the first default ε only (one search per gain).
            eps: vec![
                parse_eps(DEFAULT_EPS.split(',').next().expect("a default ε"))
                    .expect("the default ε parses"),
            ],
            ..Default::default()
        })?;
        runs.push((text.clone(), c));
        bar.set(i as u64 + 1);
    }
    bar.finish();
    let comparison = cmp::comparison(&runs);
    let mut text = cmp::comparison_text(&comparison);
    if let Some(p) = &args.plot {
        crate::report::simulate::write_output(p, &cmp::comparison_svg(&comparison), "plot")?;
        text.push_str(&format!("plot written to {}\n", p.display()));
    }
    let json = cmp::comparison_json(&comparison);
    Ok(Compared {
        comparison,
        text,
        json,
    })
}
