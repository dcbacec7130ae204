//! The commands behind the CLI, as library functions that return text and exit codes, so the
//! binary stays thin and the tests can call them.

use std::path::{Path, PathBuf};

use crate::bounds::selection::BoundName;
use crate::certificate::checker::check_certificate_with;
use crate::certificate::Certificate;
pub use crate::exit;
use crate::model::limits::num_text;
use crate::model::network::{check_gain, parse_override, COMMAND_LINE};
use crate::model::{load_network_limited, InputError, InputPolicy, Network, WorkLimits};
pub use crate::optimize::Optimized;
pub use crate::pipeline::{
    certify, check_paper_best_work, check_transition_work, max_bytes, parse_eps,
    refuse_input_overwrite, settle_eps, Certified, CertifyArgs, DEFAULT_EPS, ENVELOPE_EPS, MAX_EPS,
};
pub use crate::report::check::CheckFormat;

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

/// Human-readable report of a certification: what was proved, then the verdict on each
/// requirement (when the network file has any).
pub fn certify_report(c: &Certified) -> String {
    let mut text = crate::report::text::certify_text(c);
    text.push_str(&crate::report::text::requirements_text(
        &c.certificate.requirements,
    ));
    text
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
