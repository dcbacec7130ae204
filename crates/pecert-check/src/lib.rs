//! pecert-check, the trusted checker: re-proves every claim of a certificate from its inputs.
//!
//! It depends on crate `pecert-core` only — the model (to read the inputs), the format, its
//! words (`statements`), the requirement verdicts (`requirements`) and the interval layer —
//! never on the analysis or the optimiser, which live in crate `pecert`, above it: its
//! manifest shows that (`cargo tree -p pecert-check` has no solver), so whatever found the
//! certificate, the proof here is independent of it. Every
//! claim gets one line: it holds, or it is refused with the reason. Then each requirement of
//! the network file's `[require]` gets a verdict from the claims that hold alone.

use std::fmt;
use std::path::{Path, PathBuf};

use inari::Interval;
use sha2::{Digest, Sha256};

use pecert_core::model::limits::num_text;
use pecert_core::model::{self, InputError, InputPolicy, Network, TreeCoords, WorkLimits};
use pecert_core::rigor::band::{centred_window_transition, has_band, CentredTransition};
use pecert_core::rigor::chain::verify_chain_with;
use pecert_core::rigor::eigen::{
    extreme_vector, prove_lambda_max_below, prove_lambda_min_above, rayleigh, VectorSolver,
};
use pecert_core::rigor::envelope::{verify_point, verify_rate, MAX_FROM, MAX_POINTS};
use pecert_core::rigor::matrix::IMatrix;
use pecert_core::rigor::pe::{
    integer_matrix, mu1_upper_at_with, mu2_lower_at_with, prove_mu1_at_least, prove_mu2_at_most,
    silent_window, PeRefusal, WindowProblem,
};
use pecert_core::rigor::rates::{
    contraction_rate, gramian_rate, paper_constant, paper_q, paper_rate,
};
use pecert_core::rigor::scalar::{iv, point};
use pecert_core::rigor::settle::{verify_lower, verify_upper, SettleGrid, MAX_SUBSTEPS};
use pecert_core::rigor::transition::{
    euclidean_metric, factor_bound, grid_count_bound, on_disagreement, prove_gramian,
    prove_gramian_centred, prove_sandwich, prove_step, prove_step_centred, window_transition_with,
    Grid, HeldFactors,
};
use pecert_core::rigor::window::CumulativeIntegrals;

use pecert_core::certificate::format::{
    Bound, BoundsRecord, Certificate, EnvelopeClaim, LambdaClaims, PaperBestWitness, PeClaims,
    RateClaim, RequirementVerdict, SettleClaim, Witness, BOUND_NAMES, SCHEMA,
};
use pecert_core::certificate::{requirements, statements};

/// The verdict on one claim.
#[derive(Clone, Debug, PartialEq)]
pub struct ClaimResult {
    /// The claim, e.g. `pe.mu1 ≥ 2.03`.
    pub claim: String,
    /// `None` when it holds; the reason otherwise.
    pub refusal: Option<String>,
}

impl fmt::Display for ClaimResult {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.refusal {
            None => write!(f, "holds    {}", self.claim),
            Some(r) => write!(f, "REFUSED  {}: {}", self.claim, r),
        }
    }
}

/// The verdict on one requirement of the network file's `[require]`, derived from the claims
/// `check` accepted (whatever the certificate records).
#[derive(Clone, Debug, PartialEq)]
pub struct RequirementResult {
    /// The requirement in a few words, e.g. `rate ≥ 0.5` ([`requirements::label`]).
    pub requirement: String,
    /// The accepted claim that meets it (`rates.KEY`, `settle[i]`), when it is met.
    pub by: Option<String>,
    /// Why it is not met.
    pub reason: Option<String>,
}

impl RequirementResult {
    pub fn met(&self) -> bool {
        self.by.is_some()
    }

    fn of(v: &RequirementVerdict) -> Self {
        RequirementResult {
            requirement: requirements::label(&v.require),
            by: v.by.clone(),
            reason: v.reason.clone(),
        }
    }
}

impl fmt::Display for RequirementResult {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (&self.by, &self.reason) {
            (Some(by), _) => write!(f, "met      require {}: by {by}", self.requirement),
            (None, r) => write!(
                f,
                "UNMET    require {}: {}",
                self.requirement,
                r.as_deref().unwrap_or("not met")
            ),
        }
    }
}

/// The checker's report on one certificate.
#[derive(Clone, Debug)]
pub struct CheckReport {
    pub certificate: PathBuf,
    pub results: Vec<ClaimResult>,
    /// One verdict per requirement of the network file's `[require]` (empty when it has none,
    /// or when the network could not be read from certified bytes). When the check stopped at
    /// a refused input or assumption, no claim counts and every requirement is unmet.
    pub requirements: Vec<RequirementResult>,
}

impl CheckReport {
    /// True when every claim holds; see [`CheckReport::passed`] for the exit code.
    pub fn all_hold(&self) -> bool {
        self.results.iter().all(|r| r.refusal.is_none())
    }

    /// True when every requirement is met (and trivially when there are none).
    pub fn requirements_met(&self) -> bool {
        self.requirements.iter().all(RequirementResult::met)
    }

    /// Every claim holds and every requirement is met: exit code 0; otherwise 1.
    pub fn passed(&self) -> bool {
        self.all_hold() && self.requirements_met()
    }
}

/// A certificate that cannot be checked at all (exit code 2): unreadable or malformed file,
/// or an input that cannot be parsed.
#[derive(Debug)]
pub enum CheckError {
    Input(InputError),
}

impl fmt::Display for CheckError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CheckError::Input(e) => e.fmt(f),
        }
    }
}

impl From<InputError> for CheckError {
    fn from(e: InputError) -> Self {
        CheckError::Input(e)
    }
}

struct Claims {
    results: Vec<ClaimResult>,
    /// The rate claims that hold, by name (`rates.KEY`).
    rates: Vec<String>,
    /// The indices of the settle claims that hold.
    settle: Vec<usize>,
}

impl Claims {
    fn push(&mut self, claim: String, refusal: Option<String>) -> bool {
        let ok = refusal.is_none();
        self.results.push(ClaimResult { claim, refusal });
        ok
    }
}

const PARSED_CLAIM: &str = "inputs parsed are the certified ones";
const PARSED_REFUSAL: &str = "the network file names a signals file, or was read with bytes, \
                              other than the certificate's inputs";

/// Reads and re-proves the certificate at `path` under the default [`InputPolicy`] (the size
/// cap [`model::DEFAULT_MAX_INPUT_BYTES`] on every file, no folder rule for the inputs: the
/// `check` command confines them) and the default [`WorkLimits`]; see
/// [`check_certificate_with`].
pub fn check_certificate(path: &Path) -> Result<CheckReport, CheckError> {
    check_certificate_with(path, &InputPolicy::default(), &WorkLimits::default())
}

/// Reads and re-proves the certificate at `path`. Every file is read with
/// [`model::read_input`] (regular files of at most `policy.max_bytes`); each input the
/// certificate names must be admitted by `policy.confinement` before it is read, and is hashed
/// before anything parses it: a file whose SHA-256 is not the certificate's is never parsed
/// (so none of its text reaches a message). Work beyond `limits` is refused before it starts
/// (exit 2, naming the field of the certificate or the input and the limit).
pub fn check_certificate_with(
    path: &Path,
    policy: &InputPolicy,
    limits: &WorkLimits,
) -> Result<CheckReport, CheckError> {
    let cert = read_certificate(path, policy, limits)?;
    let mut c = Claims {
        results: Vec::new(),
        rates: Vec::new(),
        settle: Vec::new(),
    };
    let report = |c: Claims, requirements: Vec<RequirementResult>| CheckReport {
        certificate: path.to_path_buf(),
        results: c.results,
        requirements,
    };
    let net = match load_certified(&mut c, path, &cert, policy, limits)? {
        Loaded::Stopped => return Ok(report(c, Vec::new())),
        Loaded::Refused(net) => return Ok(report(c, unevaluated(&net))),
        Loaded::Model(net) => net,
    };
    let Some((tree, gain, window)) = check_assumptions(&mut c, &cert, &net) else {
        return Ok(report(c, unevaluated(&net)));
    };
    let coords = TreeCoords::new(&net.graph, &tree);
    let cum = CumulativeIntegrals::new(&net.signals);
    let x = Setting {
        cert: &cert,
        net: &net,
        cum: &cum,
        coords: &coords,
        gain,
        window,
    };
    check_bounds_record(&mut c, &cert);
    let lambda_ok = check_pe_claims(&mut c, &x);
    // Every segment's held factor once (when they fit), for the windows, the monodromy, the
    // chain and the settling times: the same enclosures as computing them per product.
    let factors = if x.any_transition_claim() || !cert.settle.is_empty() {
        HeldFactors::new(&net.graph, &cum, gain)
    } else {
        HeldFactors::none()
    };
    check_transition_claims(&mut c, &x, lambda_ok, &factors);
    check_settle_claims(&mut c, &x, &factors, limits);
    let envelope_held = check_envelope(&mut c, &x);
    let derived = check_requirements(&mut c, &x, envelope_held);
    Ok(report(c, derived))
}

/// Where the check stops early, no claim counts for a requirement: every one is unmet.
fn unevaluated(net: &Network) -> Vec<RequirementResult> {
    requirements::verdicts(&net.require, net.signals.periodic, &[], &[])
        .iter()
        .map(RequirementResult::of)
        .collect()
}

/// What the checks of every claim family share: the certificate, the model read from its
/// certified inputs, and the assumptions once proved (tree coordinates, gain, window).
struct Setting<'a> {
    cert: &'a Certificate,
    net: &'a Network,
    cum: &'a CumulativeIntegrals,
    coords: &'a TreeCoords,
    gain: Interval,
    window: Interval,
}

impl Setting<'_> {
    fn periodic(&self) -> bool {
        self.net.signals.periodic
    }

    /// `t_N − t_0`, enclosed.
    fn horizon(&self) -> Interval {
        let s = &self.net.signals;
        s.end.enclosure - s.times.first().expect("validated").enclosure
    }

    fn window_problem(&self) -> WindowProblem<'_> {
        WindowProblem {
            cum: self.cum,
            coords: self.coords,
            window: self.window,
        }
    }

    /// The claims re-proved from window transitions (`contraction`, `periodic`, `lyapunov`).
    fn contraction_claims(&self) -> [(&'static str, &Option<RateClaim>); 3] {
        let r = &self.cert.rates;
        [
            ("rates.contraction", &r.contraction),
            ("rates.periodic", &r.periodic),
            ("rates.lyapunov", &r.lyapunov),
        ]
    }

    fn any_transition_claim(&self) -> bool {
        self.cert.rates.gramian.is_some()
            || self.contraction_claims().iter().any(|(_, x)| x.is_some())
    }
}

/// Reads the certificate file within its size limit and parses it (exit 2 when it is not
/// UTF-8 JSON of this format, naming the line and column, or not of this schema).
fn read_certificate(
    path: &Path,
    policy: &InputPolicy,
    limits: &WorkLimits,
) -> Result<Certificate, CheckError> {
    if let Ok(md) = std::fs::metadata(path) {
        if md.is_file() && md.len() > limits.certificate_bytes {
            return Err(
                InputError::file(path, limits_exceeded_bytes(limits.certificate_bytes)).into(),
            );
        }
    }
    let cap = policy.max_bytes.min(limits.certificate_bytes);
    let bytes = model::read_input(path, "certificate", cap)?;
    let text = String::from_utf8(bytes)
        .map_err(|_| InputError::file(path, "cannot read certificate: it is not valid UTF-8"))?;
    let cert: Certificate = serde_json::from_str(&text).map_err(|e| {
        InputError::line(
            path,
            e.line(),
            Some(e.column()),
            format!(
                "not a pecert certificate: {}",
                model::error::excerpt_to(&e.to_string(), 240)
            ),
        )
    })?;
    if cert.schema != SCHEMA {
        return Err(InputError::field(
            path,
            "schema",
            None,
            format!(
                "schema `{}` is not `{SCHEMA}`",
                model::excerpt(&cert.schema)
            ),
        )
        .into());
    }
    Ok(cert)
}

/// The model of a certificate, or where its reading stopped.
enum Loaded {
    /// An input changed, or the model was not read from certified bytes: nothing more is
    /// checked (and no requirement gets a verdict).
    Stopped,
    /// Read from the certified bytes but not the certificate's (its `name`, or a re-pointed
    /// signals file): every requirement is unmet.
    Refused(Network),
    Model(Network),
}

/// The inputs: each named file unchanged (SHA-256), then the model parsed from exactly those
/// bytes, within the work limits ([`guard`]).
fn load_certified(
    c: &mut Claims,
    path: &Path,
    cert: &Certificate,
    policy: &InputPolicy,
    limits: &WorkLimits,
) -> Result<Loaded, CheckError> {
    let Some(network_path) = check_digests(c, path, cert, policy)? else {
        return Ok(Loaded::Stopped);
    };
    // The model is parsed only from certified bytes: each file load_network reads (the
    // network file, then the signals file it names) is admitted, read and hashed here first.
    let mut uncertified = false;
    let loaded = model::load_network_from(
        &network_path,
        &mut |p, role| {
            if let Some(confinement) = &policy.confinement {
                confinement.admit(p, &p.to_string_lossy())?;
            }
            // First pass: the digest alone (streamed, nothing kept). The parse then reads the
            // file again and hashes it again; the digests of what was parsed are compared
            // with the certificate's below, so a file changed between the passes is refused.
            let mut pass = model::open_input(p, role.noun(), policy.max_bytes)?;
            std::io::copy(&mut pass, &mut std::io::sink()).map_err(|e| pass.fail(e))?;
            let digest = pass.finish()?;
            if cert
                .inputs
                .iter()
                .any(|i| i.role == role.as_str() && i.sha256 == digest)
            {
                model::open_input(p, role.noun(), policy.max_bytes)
            } else {
                uncertified = true;
                Err(InputError::file(p, "not a certified input"))
            }
        },
        Some(limits),
    );
    let net = match loaded {
        Ok(net) => net,
        Err(_) if uncertified => {
            c.push(PARSED_CLAIM.to_string(), Some(PARSED_REFUSAL.to_string()));
            return Ok(Loaded::Stopped);
        }
        Err(e) => return Err(e.into()),
    };
    guard(path, cert, &net, limits)?;
    // The bytes the model was parsed from must be the certified ones (network and the signals
    // file it names): this closes both a re-pointed `signals.file` and a change between reads.
    let parsed_ok = net
        .inputs
        .iter()
        .zip(["network", "signals"])
        .all(|(f, role)| {
            cert.inputs
                .iter()
                .any(|i| i.role == role && i.sha256 == f.sha256)
        });
    // The certificate's `name` is a word about which network it is: the network file's.
    let refusal = if !parsed_ok {
        Some(PARSED_REFUSAL.to_string())
    } else {
        (cert.name != net.name).then(|| {
            format!(
                "the certificate's name `{}` is not the network file's name `{}`",
                model::excerpt(&cert.name),
                model::excerpt(&net.name)
            )
        })
    };
    if !c.push(PARSED_CLAIM.to_string(), refusal) {
        return Ok(Loaded::Refused(net));
    }
    Ok(Loaded::Model(net))
}

/// The inputs the certificate names, each admitted by the policy, read and hashed: one claim
/// per input (unchanged bytes). The network file's path when every input is unchanged.
fn check_digests(
    c: &mut Claims,
    path: &Path,
    cert: &Certificate,
    policy: &InputPolicy,
) -> Result<Option<PathBuf>, CheckError> {
    let base = path.parent().unwrap_or(Path::new("."));
    let mut network_path = None;
    let mut inputs_ok = true;
    // Every path is admitted before any file is read.
    if let Some(confinement) = &policy.confinement {
        for input in &cert.inputs {
            confinement.admit(&base.join(&input.path), &input.path)?;
        }
    }
    for input in &cert.inputs {
        let p = base.join(&input.path);
        let bytes = model::read_input(&p, "input", policy.max_bytes)?;
        let digest = pecert_core::model::signals::hex(&Sha256::digest(&bytes));
        inputs_ok &= c.push(
            format!("input {} ({}) unchanged", input.path, input.role),
            (digest != input.sha256).then(|| {
                format!(
                    "SHA-256 is {digest}, certificate says {}",
                    model::excerpt(&input.sha256)
                )
            }),
        );
        if input.role == "network" {
            network_path = Some(p);
        }
    }
    let Some(network_path) = network_path else {
        return Err(InputError::field(path, "inputs", None, "no input with role `network`").into());
    };
    Ok(inputs_ok.then_some(network_path))
}

/// The assumptions that must match the inputs: hold and periodicity, the band, the tree, the
/// gain and the window. `None` (every requirement unmet) when one is refused.
fn check_assumptions(
    c: &mut Claims,
    cert: &Certificate,
    net: &Network,
) -> Option<(Vec<usize>, Interval, Interval)> {
    let a = &cert.assumptions;
    let periodic = net.signals.periodic;
    let mut assumptions_ok = c.push(
        format!("assumption: hold = {}, periodic = {}", a.hold, a.periodic),
        if a.hold != "zoh" || a.periodic != periodic {
            Some(format!("the signals are hold = zoh, periodic = {periodic}"))
        } else {
            words_refusal(&a.window_starts, &statements::window_starts(periodic))
                .map(|r| format!("assumptions.window_starts: {r}"))
        },
    );
    let file_band = net.signals.uncertainty.map(|d| d.nearest);
    assumptions_ok &= c.push(
        format!("assumption: {}", band_words(a.uncertainty)),
        (a.uncertainty != file_band)
            .then(|| format!("the network file says: {}", band_words(file_band))),
    );
    let tree = tree_indices(net, &a.tree);
    assumptions_ok &= c.push(
        format!("assumption: tree {} is a spanning tree", a.tree.join(",")),
        tree.as_ref().err().cloned(),
    );
    let gain = positive_interval(&a.gain);
    let window = positive_interval(&a.window);
    assumptions_ok &= c.push(
        format!("assumption: gain k ∈ [{}, {}]", a.gain.lower, a.gain.upper),
        gain.is_none()
            .then(|| "not an interval of positive numbers".to_string()),
    );
    let horizon =
        net.signals.end.enclosure - net.signals.times.first().expect("validated").enclosure;
    // Not provably longer than the horizon (a window equal to it leaves one start, t₀ = t_0).
    let window_fits = window.is_some_and(|w| net.signals.periodic || w.inf() <= horizon.sup());
    assumptions_ok &= c.push(
        format!(
            "assumption: window T ∈ [{}, {}]",
            a.window.lower, a.window.upper
        ),
        (!window_fits).then(|| {
            "not a positive interval (no longer than the horizon when not periodic)".to_string()
        }),
    );
    if !assumptions_ok {
        return None;
    }
    Some((tree.ok()?, gain?, window?))
}

/// The list of bounds asked for (absent in older certificates) against the claims present.
fn check_bounds_record(c: &mut Claims, cert: &Certificate) {
    if let Some(record) = &cert.bounds {
        c.push(
            format!(
                "bounds: the claims are the ones asked for ({})",
                model::excerpt(&record.asked.join(","))
            ),
            bounds_refusal(record, cert),
        );
    }
}

/// `λ(Λ)`, then the PE constants over all window starts, the notes, and the paper's rate
/// from them (`paper`, and `paper_best` with its own tree, window and constants). Returns
/// whether the `lambda` claims hold (the gramian rate depends on them).
fn check_pe_claims(c: &mut Claims, x: &Setting<'_>) -> bool {
    let (cert, net, periodic) = (x.cert, x.net, x.periodic());
    let (gain, window, p) = (x.gain, x.window, x.coords.p());
    let pb = x.window_problem();
    let l = &cert.lambda;
    let lambda_ok = prove_lambda(c, "", x.coords, l);
    let pe = &cert.pe;
    let pe_ok = prove_pe(c, "", &pb, pe);
    words_of_notes(c, cert, net, &pb);
    if let Some(claim) = &cert.rates.paper {
        let refusal = paper_refusal(claim, lambda_ok && pe_ok, gain, l, pe, p, window);
        let words = statements::paper(periodic);
        push_rate(c, "rates.paper", claim, &words, refusal);
    }
    if let Some(claim) = &cert.rates.paper_best {
        let (refusal, words) = match &claim.witness {
            Some(Witness::PaperBest(w)) => (
                paper_best_refusal(c, claim, w, net, x.cum, gain, x.horizon()),
                statements::paper_best(periodic, &w.tree),
            ),
            _ => (
                Some("no paper_best witness (tree, window, constants) given".into()),
                claim.statement.clone(),
            ),
        };
        push_rate(c, "rates.paper_best", claim, &words, refusal);
    }
    lambda_ok
}

/// The transition-based rates (`gramian`, `contraction`, `periodic`, `lyapunov`): one set of
/// grid transitions, re-enclosed from the inputs, and the monodromy where needed.
fn check_transition_claims(
    c: &mut Claims,
    x: &Setting<'_>,
    lambda_ok: bool,
    factors: &HeldFactors,
) {
    if !x.any_transition_claim() {
        return;
    }
    let (cert, net, cum, gain, periodic) = (x.cert, x.net, x.cum, x.gain, x.periodic());
    let (coords, l, window) = (x.coords, &cert.lambda, x.window);
    let contraction_claims = x.contraction_claims();
    // The window claims: the certify window on the grid t_0 + jT (periodic signals: the
    // q windows of one period when τ = qT exactly, else the monodromy); rates.periodic:
    // the monodromy over one period.
    let grid = Grid::for_claims(cum, window);
    let w = grid.window;
    let phi: Vec<_> = grid
        .starts
        .iter()
        .map(|&g| window_transition_with(&net.graph, cum, gain, g, w, factors))
        .collect();
    // A band: also the centred form (rigor::band), tried where the entrywise proof fails.
    let centred: Option<Vec<CentredTransition>> = has_band(cum).then(|| {
        grid.starts
            .iter()
            .map(|&g| centred_window_transition(&net.graph, cum, gain, g, w))
            .collect()
    });
    let centred = centred.as_deref();
    // The monodromy (when the grid is not already one period): rates.periodic, and the
    // alternative of a window claim whose witness covers one grid window.
    let monodromy = cum
        .period
        .filter(|&tau| !(tau == w && grid.starts.len() == 1))
        .map(|tau| {
            let t0 = cum.times[0];
            let phi = vec![window_transition_with(
                &net.graph, cum, gain, t0, tau, factors,
            )];
            let a = vec![on_disagreement(&phi[0])];
            let ct = has_band(cum)
                .then(|| vec![centred_window_transition(&net.graph, cum, gain, t0, tau)]);
            (tau, phi, a, ct)
        });
    let one_window = |claim: &RateClaim| match &claim.witness {
        Some(Witness::Contraction(w)) => w.windows == 1,
        Some(Witness::Gramian(w)) => w.windows == 1,
        _ => false,
    };
    if let Some(claim) = &cert.rates.gramian {
        let refusal = if !lambda_ok {
            Some("depends on a refused lambda claim".to_string())
        } else {
            match &monodromy {
                Some((tau, pm, _, cm)) if one_window(claim) => {
                    gramian_refusal(claim, net, coords, pm, cm.as_deref(), l, *tau, 2)
                }
                _ => gramian_refusal(claim, net, coords, &phi, centred, l, w, grid.waits),
            }
        };
        let words = statements::gramian(periodic);
        push_rate(c, "rates.gramian", claim, &words, refusal);
    }
    let a: Vec<_> = phi.iter().map(on_disagreement).collect();
    let g0 = euclidean_metric(net.graph.n());
    for (name, claim) in contraction_claims {
        let Some(claim) = claim else { continue };
        let key = name.trim_start_matches("rates.");
        if let Some(Witness::Chain(w)) = &claim.witness {
            let refusal = match verify_chain_with(&net.graph, cum, gain, w, factors) {
                Ok((rate, constant)) => rate_refusal(claim, rate, constant),
                Err(reason) => Some(reason),
            };
            let words = statements::chain(key, periodic, w.rhos.len());
            push_rate(c, name, claim, &words, refusal);
            continue;
        }
        let refusal = match &monodromy {
            Some((tau, _, am, cm)) if name == "rates.periodic" || one_window(claim) => {
                contraction_refusal(name, claim, am, cm.as_deref(), &g0, *tau, 2, periodic)
            }
            _ => contraction_refusal(name, claim, &a, centred, &g0, w, grid.waits, periodic),
        };
        let words = statements::contraction(key, periodic);
        push_rate(c, name, claim, &words, refusal);
    }
}

/// The settling-time claims, each re-proved on its own grid; the ones that hold are kept
/// for the envelope and the requirements.
fn check_settle_claims(
    c: &mut Claims,
    x: &Setting<'_>,
    factors: &HeldFactors,
    limits: &WorkLimits,
) {
    let periodic = x.periodic();
    for (i, claim) in x.cert.settle.iter().enumerate() {
        let refusal = settle_refusal(claim, x.net, x.cum, x.gain, factors, limits);
        let words = statements::settle(i, periodic, claim.time.lower > 0.0);
        let refusal = refusal
            .or_else(|| words_refusal(&claim.statement, &words).map(|r| format!("statement: {r}")));
        // Keep `c.settle` the indices of the settle claims that hold: requirements count them.
        if c.push(
            format!(
                "settle[{i}]: T*(ε = {}) ∈ [{}, {}]",
                claim.eps, claim.time.lower, claim.time.upper
            ),
            refusal,
        ) {
            c.settle.push(i);
        }
    }
}

/// The envelope, composed from the settle claims that hold. Returns whether it holds.
fn check_envelope(c: &mut Claims, x: &Setting<'_>) -> bool {
    let (cert, periodic) = (x.cert, x.periodic());
    let Some(env) = &cert.envelope else {
        return false;
    };
    let refusal = envelope_refusal(env, &cert.settle, &c.settle).or_else(|| {
        words_refusal(
            &env.statement,
            &statements::envelope(periodic, env.rate.is_some()),
        )
        .map(|r| format!("statement: {r}"))
    });
    let rate = env.rate.map_or(String::new(), |r| {
        format!(", rate ≥ {} with constant ≤ {}", r.rate, r.constant)
    });
    c.push(
        format!(
            "envelope: E(τ) at {} points, composed from the settle claims{rate}",
            env.points.len()
        ),
        refusal,
    )
}

/// The network file's requirements, with the verdicts the accepted claims give; the
/// certificate's recorded verdicts must agree with them.
fn check_requirements(
    c: &mut Claims,
    x: &Setting<'_>,
    envelope_held: bool,
) -> Vec<RequirementResult> {
    let (cert, net, periodic) = (x.cert, x.net, x.periodic());
    let envelope_rate = cert
        .envelope
        .as_ref()
        .filter(|_| envelope_held)
        .and_then(requirements::envelope_rate_claim);
    let mut rates: Vec<(String, &RateClaim)> = requirements::rate_claims(&cert.rates)
        .into_iter()
        .filter(|(name, _)| c.rates.contains(name))
        .collect();
    if let Some(e) = &envelope_rate {
        rates.push(("envelope.rate".to_string(), e));
    }
    let settle: Vec<(usize, &SettleClaim)> =
        c.settle.iter().map(|&i| (i, &cert.settle[i])).collect();
    let derived = requirements::verdicts(&net.require, periodic, &rates, &settle);
    if !derived.is_empty() || !cert.requirements.is_empty() {
        c.push(
            format!(
                "requirements: the network file's [require] ({}), with the verdicts the \
                 accepted claims give",
                derived.len()
            ),
            verdicts_refusal(&cert.requirements, &derived, &rates, &settle),
        );
    }
    derived.iter().map(RequirementResult::of).collect()
}

/// Refuses recorded requirement verdicts that are not the network file's requirements with
/// the verdicts the accepted claims give: the same requirements in the same order, each with
/// its statement; `met` as derived; a met one names in `by` an accepted claim that meets it
/// (not necessarily the one `derived` names: weakening another claim must not refuse it) and
/// has no `reason`; an unmet one has no `by` and the derived `reason`.
fn verdicts_refusal(
    recorded: &[RequirementVerdict],
    derived: &[RequirementVerdict],
    rates: &[(String, &RateClaim)],
    settle: &[(usize, &SettleClaim)],
) -> Option<String> {
    if recorded.len() != derived.len() {
        return Some(format!(
            "the certificate records {} requirements, the network file's [require] has {}",
            recorded.len(),
            derived.len()
        ));
    }
    for (i, (r, d)) in recorded.iter().zip(derived).enumerate() {
        let at = format!("requirements[{i}]");
        if r.require != d.require {
            return Some(format!(
                "{at}.require is not the network file's requirement {}",
                requirements::label(&d.require)
            ));
        }
        if let Some(w) = words_refusal(&r.statement, &d.statement) {
            return Some(format!("{at}.statement: {w}"));
        }
        if r.met != d.met {
            return Some(format!(
                "{at}.met is {}, but the accepted claims give {}",
                r.met, d.met
            ));
        }
        if r.met {
            match (&r.by, &r.reason) {
                (_, Some(_)) => return Some(format!("{at} is met but gives a reason")),
                (None, _) => return Some(format!("{at} is met but names no claim in `by`")),
                (Some(by), None) if !requirements::met_by(&r.require, by, rates, settle) => {
                    return Some(format!(
                        "{at}.by: `{}` is not an accepted claim that meets it",
                        model::excerpt(by)
                    ))
                }
                _ => {}
            }
        } else {
            if r.by.is_some() {
                return Some(format!("{at} is not met but names a claim in `by`"));
            }
            let (given, proved) = (r.reason.as_deref(), d.reason.as_deref().unwrap_or(""));
            if let Some(w) = words_refusal(given.unwrap_or(""), proved) {
                return Some(format!("{at}.reason: {w}"));
            }
        }
    }
    None
}

/// Re-proves the envelope (`rigor::envelope`): points in order (`tau` increasing, `factor`
/// decreasing), each composed only of settle claims that hold (`held`), each following from
/// them. `None` when every point holds.
fn envelope_refusal(env: &EnvelopeClaim, settle: &[SettleClaim], held: &[usize]) -> Option<String> {
    if env.points.is_empty() {
        return Some("points: none".to_string());
    }
    let levels: Vec<(f64, f64)> = settle.iter().map(|c| (c.eps, c.time.upper)).collect();
    for (j, p) in env.points.iter().enumerate() {
        let at = format!("points[{j}]");
        if j > 0 {
            let q = &env.points[j - 1];
            if !(p.tau > q.tau && p.factor < q.factor) {
                return Some(format!(
                    "{at}: tau must increase and factor decrease from point to point"
                ));
            }
        }
        if let Some(&(i, _)) = p.from.iter().find(|(i, _)| !held.contains(i)) {
            return Some(format!("{at}: composes settle[{i}], which does not hold"));
        }
        if let Err(e) = verify_point(&levels, p.tau, p.factor, &p.from) {
            return Some(format!("{at}: {e}"));
        }
    }
    if let Some(r) = env.rate {
        let steps: Vec<(f64, f64)> = env.points.iter().map(|p| (p.tau, p.factor)).collect();
        if let Err(e) = verify_rate(&steps, r.rate, r.constant) {
            return Some(format!("rate: {e}"));
        }
    }
    None
}

/// Re-proves `settle[i]` (`rigor::settle`): the upper end for every start cell of the
/// witness's grid, the lower end by its grid points. `None` when both hold.
fn settle_refusal(
    claim: &SettleClaim,
    net: &Network,
    cum: &CumulativeIntegrals,
    gain: Interval,
    factors: &HeldFactors,
    limits: &WorkLimits,
) -> Option<String> {
    let (eps, t, w) = (claim.eps, claim.time, claim.witness);
    if !(eps > 0.0 && eps < 1.0) {
        return Some(format!("eps = {eps} is not in (0, 1)"));
    }
    if !(t.lower >= 0.0 && t.lower <= t.upper && t.upper.is_finite()) {
        return Some("time: needs 0 ≤ lower ≤ upper < ∞".to_string());
    }
    if (t.lower > 0.0) != w.below.is_some() {
        return Some("witness.below: given exactly when time.lower > 0".to_string());
    }
    if w.substeps == 0 || w.substeps > MAX_SUBSTEPS {
        return Some(format!("witness.substeps: not in 1 … {MAX_SUBSTEPS}"));
    }
    // The work was bounded before any proof (`guard`).
    let grid = match SettleGrid::new(&net.graph, cum, gain, w.substeps, factors.get()) {
        Ok(g) => g,
        Err(e) => return Some(e),
    };
    let n = net.graph.n() as f64;
    let cap = (limits.transition_entries as f64 / (n * n)).clamp(1.0, 1e9) as usize;
    if let Err(e) = verify_upper(&grid, eps, t.upper, cap) {
        return Some(format!("time.upper: {e}"));
    }
    if let Some(pair) = w.below {
        if let Err(e) = verify_lower(&grid, eps, t.lower, pair, cap) {
            return Some(format!("time.lower: {e}"));
        }
    }
    None
}

/// The largest magnitude of a time, window or gain in a certificate: ten times that of the
/// inputs (1e100), since numbers derived from the inputs — enclosure ends one ulp above a
/// decimal, window starts `t − T`, the `paper_best` window `2τ` — may exceed it by a few
/// times; sums of two such numbers stay far from overflow.
pub const CERT_MAGNITUDE: f64 = 1e101;

/// Refuses, before any proof starts, a certificate whose numbers lie beyond
/// [`CERT_MAGNITUDE`] or whose claims ask for more
/// work than `limits` allow (the network's size, grid windows, transition factors, chain
/// pieces). Each refusal names the certificate field (or the input) and the limit.
fn guard(
    path: &Path,
    cert: &Certificate,
    net: &Network,
    limits: &WorkLimits,
) -> Result<(), InputError> {
    limits.check_network(net)?;
    guard_magnitudes(path, cert)?;
    guard_transitions(path, cert, net, limits)?;
    guard_settle(path, cert, net, limits)?;
    guard_envelope(path, cert)
}

/// Refuses (exit 2) a time, window or gain of the certificate beyond [`CERT_MAGNITUDE`].
fn magnitude(path: &Path, field: &str, x: f64) -> Result<(), InputError> {
    if x.is_finite() && x.abs() <= CERT_MAGNITUDE {
        Ok(())
    } else {
        Err(InputError::field(
            path,
            field,
            None,
            format!(
                "{} is beyond the magnitude limit 1e101 of a certificate's times, windows \
                 and gains (ten times that of the inputs; such a claim cannot be checked \
                 without overflow)",
                num_text(x)
            ),
        ))
    }
}

/// The magnitudes of the assumptions and of the PE witnesses' window starts.
fn guard_magnitudes(path: &Path, cert: &Certificate) -> Result<(), InputError> {
    let a = &cert.assumptions;
    for (field, b) in [
        ("assumptions.gain", &a.gain),
        ("assumptions.window", &a.window),
    ] {
        magnitude(path, &format!("{field}.lower"), b.lower)?;
        magnitude(path, &format!("{field}.upper"), b.upper)?;
    }
    let starts = |prefix: &str, pe: &PeClaims| -> Result<(), InputError> {
        magnitude(path, &format!("{prefix}pe.mu1.start"), pe.mu1.start)?;
        magnitude(path, &format!("{prefix}pe.mu2.start"), pe.mu2.start)
    };
    starts("", &cert.pe)?;
    if let Some(Witness::PaperBest(w)) = cert
        .rates
        .paper_best
        .as_ref()
        .and_then(|c| c.witness.as_ref())
    {
        let prefix = "rates.paper_best.witness.paper_best.";
        magnitude(path, &format!("{prefix}window.lower"), w.window.lower)?;
        magnitude(path, &format!("{prefix}window.upper"), w.window.upper)?;
        starts(prefix, &w.pe)?;
    }
    Ok(())
}

/// The grid windows and held-factor entries the transition claims need, and the pieces of a
/// chain witness.
fn guard_transitions(
    path: &Path,
    cert: &Certificate,
    net: &Network,
    limits: &WorkLimits,
) -> Result<(), InputError> {
    let a = &cert.assumptions;
    let claims = [
        ("rates.gramian", &cert.rates.gramian),
        ("rates.contraction", &cert.rates.contraction),
        ("rates.periodic", &cert.rates.periodic),
        ("rates.lyapunov", &cert.rates.lyapunov),
    ];
    if claims.iter().any(|(_, c)| c.is_some()) {
        let sig = &net.signals;
        let horizon = sig.end.enclosure - sig.times[0].enclosure;
        // A window that is not a positive interval is refused as an assumption (exit 1)
        // before any transition is built: it counts nothing here.
        let windows = if a.window.lower > 0.0 && a.window.lower <= a.window.upper {
            grid_count_bound(sig.periodic, horizon, iv(a.window.lower, a.window.upper))
        } else {
            1.0
        };
        limits.require(
            "grid_windows",
            windows,
            path,
            "assumptions.window",
            &format!(
                "the window [{}, {}] on the horizon {}",
                num_text(a.window.lower),
                num_text(a.window.upper),
                num_text(horizon.sup())
            ),
        )?;
        let n = net.graph.n() as f64;
        let entries = factor_bound(sig.periodic, sig.len(), windows) * n * n;
        limits.require(
            "transition_entries",
            entries,
            path,
            "assumptions.window",
            &format!(
                "the transition proofs of {} held segments, {n} nodes",
                sig.len()
            ),
        )?;
    }
    for (name, claim) in claims {
        if let Some(Witness::Chain(w)) = claim.as_ref().and_then(|c| c.witness.as_ref()) {
            limits.require(
                "chain_pieces",
                w.pieces() as f64,
                path,
                &format!("{name}.witness.chain.breaks"),
                &format!("a chain of {} pieces", w.pieces()),
            )?;
        }
    }
    Ok(())
}

/// Settling times: the grid's cells and the steps to the claimed time, n³ + 2000 work each
/// (the limit's unit).
fn guard_settle(
    path: &Path,
    cert: &Certificate,
    net: &Network,
    limits: &WorkLimits,
) -> Result<(), InputError> {
    let n3 = (net.graph.n() as f64).powi(3) + 2000.0;
    for (i, claim) in cert.settle.iter().enumerate() {
        let field = format!("settle[{i}]");
        magnitude(path, &format!("{field}.time.upper"), claim.time.upper)?;
        magnitude(path, &format!("{field}.time.lower"), claim.time.lower)?;
        let k = claim.witness.substeps.max(1) as f64;
        let sig = &net.signals;
        let cells = sig.len() as f64 * k;
        let min_step = sig
            .lengths
            .iter()
            .map(|h| h.inf() / k)
            .fold(f64::INFINITY, f64::min);
        let steps = if min_step > 0.0 {
            cells + claim.time.upper.max(0.0) / min_step + 2.0
        } else {
            f64::INFINITY
        };
        limits.require(
            "settle_work",
            2.0 * steps * n3,
            path,
            &format!("{field}.time.upper"),
            &format!(
                "a settling time of {} on a grid of {} cells ({} parts per hold)",
                num_text(claim.time.upper),
                num_text(cells),
                claim.witness.substeps
            ),
        )?;
        if let Some((a, b)) = claim.witness.below {
            limits.require(
                "settle_work",
                b.saturating_sub(a) as f64 * n3,
                path,
                &format!("{field}.witness.below"),
                &format!("a lower witness of {} grid steps", b.saturating_sub(a)),
            )?;
        }
    }
    Ok(())
}

/// The envelope's points and the settle claims each composes, within their limits.
fn guard_envelope(path: &Path, cert: &Certificate) -> Result<(), InputError> {
    if let Some(env) = &cert.envelope {
        if env.points.len() > MAX_POINTS {
            return Err(InputError::field(
                path,
                "envelope.points",
                None,
                format!(
                    "{} points, more than the {MAX_POINTS} an envelope may have",
                    env.points.len()
                ),
            ));
        }
        for (j, p) in env.points.iter().enumerate() {
            if p.from.len() > MAX_FROM {
                return Err(InputError::field(
                    path,
                    &format!("envelope.points[{j}].from"),
                    None,
                    format!(
                        "composes {} settle claims, more than the {MAX_FROM} a point may name",
                        p.from.len()
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// The certificate's text, refusing a file larger than `max` bytes (the limit
/// `certificate_bytes`) before more than `max + 1` bytes are read.
fn limits_exceeded_bytes(max: u64) -> String {
    format!(
        "the certificate is larger than {max} bytes, the limit certificate_bytes; raise it \
         with --limit certificate_bytes=N if this work is really wanted"
    )
}

/// Re-proves the exact-gramian claim: `γ` for every grid window, then `q = λ_min(Λ)γ`,
/// `r = ln(1/(1−q))/(2T)`, `C = √(λ_max/λ_min)/(1 − q)` from the proved `λ` enclosures.
#[allow(clippy::too_many_arguments)]
fn gramian_refusal(
    claim: &RateClaim,
    net: &Network,
    coords: &TreeCoords,
    phi: &[IMatrix],
    centred: Option<&[CentredTransition]>,
    l: &pecert_core::certificate::format::LambdaClaims,
    window: Interval,
    waits: u32,
) -> Option<String> {
    let Some(Witness::Gramian(w)) = &claim.witness else {
        return Some("no gramian witness (γ) given".into());
    };
    if phi.is_empty() || w.windows != phi.len() {
        return Some(format!(
            "the witness covers {} grid windows, the signals have {}",
            w.windows,
            phi.len()
        ));
    }
    if !(w.gamma > 0.0 && w.gamma.is_finite()) {
        return Some("witness needs γ > 0".into());
    }
    let holds = |j: usize| {
        prove_gramian(&net.graph, coords, &phi[j], w.gamma)
            || centred.is_some_and(|ct| {
                prove_gramian_centred(&net.graph, coords, &ct[j].centre, ct[j].eps, w.gamma)
            })
    };
    if let Some(j) = (0..phi.len()).find(|&j| !holds(j)) {
        return Some(format!(
            "L_e − (ΦD_T)ᵀ(ΦD_T) − γL_e² is not provably positive definite for grid window {j}"
        ));
    }
    let (_, rate, constant) = gramian_rate(
        w.gamma,
        iv(l.min.lower, l.min.upper),
        iv(l.max.lower, l.max.upper),
        window,
        waits,
    );
    rate_refusal(claim, rate, constant)
}

/// Re-proves a contraction claim from its witness: `AᵀPA ≺ ρ²P` for every grid window,
/// `c₁G₀ ≺ P ≺ c₂G₀`, then `r = −ln ρ/T`, `C = √(c₂/c₁)/ρ²`.
#[allow(clippy::too_many_arguments)]
fn contraction_refusal(
    name: &str,
    claim: &RateClaim,
    a: &[IMatrix],
    centred: Option<&[CentredTransition]>,
    g0: &IMatrix,
    window: Interval,
    waits: u32,
    periodic: bool,
) -> Option<String> {
    let Some(Witness::Contraction(w)) = &claim.witness else {
        return Some("no contraction witness (ρ, P) given".into());
    };
    if name == "rates.periodic" && !periodic {
        return Some("a periodic rate needs periodic signals".into());
    }
    if a.is_empty() || w.windows != a.len() {
        return Some(format!(
            "the witness covers {} grid windows, the signals have {}",
            w.windows,
            a.len()
        ));
    }
    if !(w.rho > 0.0 && w.rho < 1.0 && w.c1 > 0.0 && w.c2 >= w.c1) {
        return Some("witness needs 0 < ρ < 1 and 0 < c₁ ≤ c₂".into());
    }
    // (c₁, c₂) for the centred proof: the proved sandwich, or exactly 1 for P = G₀.
    let (mut k1, mut k2) = (1.0, 1.0);
    let p = match &w.metric {
        None => {
            if w.c1 > 1.0 || w.c2 < 1.0 {
                return Some("P = G₀ needs c₁ ≤ 1 ≤ c₂".into());
            }
            g0.clone()
        }
        Some(rows) => {
            let n = g0.rows();
            if rows.len() != n || rows.iter().any(|r| r.len() != n) {
                return Some(format!("metric P must be {n}×{n}"));
            }
            if let Some(reason) = asymmetric_metric(rows) {
                return Some(reason);
            }
            let p = IMatrix::from_fn(n, n, |i, j| point(rows[i][j]));
            if !prove_sandwich(&p, g0, w.c1, w.c2) {
                return Some("c₁G₀ ≺ P ≺ c₂G₀ is not proved".into());
            }
            (k1, k2) = (w.c1, w.c2);
            p
        }
    };
    let holds = |j: usize| {
        prove_step(&a[j], &p, w.rho)
            || centred.is_some_and(|ct| {
                let ac = on_disagreement(&ct[j].centre);
                prove_step_centred(&ac, ct[j].eps, &p, w.rho, k1, k2)
            })
    };
    if let Some(j) = (0..a.len()).find(|&j| !holds(j)) {
        return Some(format!(
            "ρ²P − AᵀPA is not provably positive definite for grid window {j}"
        ));
    }
    let (rate, constant) = contraction_rate(w.rho, w.c1, w.c2, window, waits);
    rate_refusal(claim, rate, constant)
}

/// Why a float metric `P` of a contraction witness cannot be used, if it cannot: every entry
/// must be finite and `P` exactly symmetric (`p_ab = p_ba` as floats). The proofs take `P` as a
/// point matrix and interval Cholesky intersects each entry with its mirror, which is only
/// valid for symmetric members; a proposer writes exactly symmetric floats (as the chain
/// witness must), so a non-symmetric `P` is refused rather than silently symmetrised.
fn asymmetric_metric(rows: &[Vec<f64>]) -> Option<String> {
    if rows.iter().flatten().any(|x| !x.is_finite()) {
        return Some("metric P has a non-finite entry".into());
    }
    for a in 0..rows.len() {
        for b in 0..a {
            if rows[a][b] != rows[b][a] {
                return Some(format!(
                    "metric P is not symmetric (entries ({a}, {b}) and ({b}, {a}))"
                ));
            }
        }
    }
    None
}

/// Proves the four `λ(Λ)` claims for the tree; claim names start with `prefix`.
fn prove_lambda(c: &mut Claims, prefix: &str, coords: &TreeCoords, l: &LambdaClaims) -> bool {
    let le = integer_matrix(&coords.le);
    let side = |largest: bool, v: VectorSolver| {
        let x = extreme_vector(&le, largest, v).map(|v| rayleigh(&le, &v));
        if largest {
            lower_refusal(x.map_or(0.0, |x| x.inf()), l.max.lower)
        } else {
            upper_refusal(x.map_or(f64::INFINITY, |x| x.sup()), l.min.upper)
        }
    };
    let mut ok = c.push(
        format!("{prefix}lambda.min ≥ {}", l.min.lower),
        (!prove_lambda_min_above(&le, l.min.lower))
            .then(|| "L_e − lower·I is not provably positive definite".into()),
    );
    ok &= c.push(
        format!("{prefix}lambda.min ≤ {}", l.min.upper),
        rayleigh_refusal(|v| side(false, v)),
    );
    ok &= c.push(
        format!("{prefix}lambda.max ≤ {}", l.max.upper),
        (!prove_lambda_max_below(&le, l.max.upper))
            .then(|| "upper·I − L_e is not provably positive definite".into()),
    );
    ok &= c.push(
        format!("{prefix}lambda.max ≥ {}", l.max.lower),
        rayleigh_refusal(|v| side(true, v)),
    );
    ok
}

/// Proves the four PE claims (`μ₁`, `μ₂` both sides) over all window starts.
fn prove_pe(c: &mut Claims, prefix: &str, pb: &WindowProblem<'_>, pe: &PeClaims) -> bool {
    let starts = pb.candidates().len();
    let at = |r: PeRefusal| {
        format!(
            "{} at t₀ ∈ [{}, {}]",
            r.reason,
            r.start.inf(),
            r.start.sup()
        )
    };
    let not_a_start = || Some("the witness start is not a window start of the signals".into());
    let mut ok = c.push(
        format!(
            "{prefix}pe.mu1 ≥ {} (all {starts} breakpoint window starts)",
            pe.mu1.lower
        ),
        prove_mu1_at_least(pb, pe.mu1.lower).err().map(at),
    );
    ok &= c.push(
        format!(
            "{prefix}pe.mu1 ≤ {} (window start {})",
            pe.mu1.upper, pe.mu1.start
        ),
        {
            let rayleigh = if pb.start_in_domain(pe.mu1.start) {
                rayleigh_refusal(|v| {
                    upper_refusal(mu1_upper_at_with(pb, pe.mu1.start, v), pe.mu1.upper)
                })
            } else {
                not_a_start()
            };
            // Failing that, a breakpoint window that is exactly singular proves μ₁ = 0.
            rayleigh.filter(|_| !(pe.mu1.upper >= 0.0 && silent_window(pb).is_some()))
        },
    );
    ok &= c.push(
        format!(
            "{prefix}pe.mu2 ≤ {} (all {starts} breakpoint window starts)",
            pe.mu2.upper
        ),
        prove_mu2_at_most(pb, pe.mu2.upper).err().map(at),
    );
    ok &= c.push(
        format!(
            "{prefix}pe.mu2 ≥ {} (window start {})",
            pe.mu2.lower, pe.mu2.start
        ),
        if pb.start_in_domain(pe.mu2.start) {
            rayleigh_refusal(|v| {
                lower_refusal(mu2_lower_at_with(pb, pe.mu2.start, v), pe.mu2.lower)
            })
        } else {
            not_a_start()
        },
    );
    ok
}

/// A Rayleigh side proved with the vector of `certify`'s solver or, failing that, with the
/// Jacobi vector that older certificates were made with (any vector gives a valid bound); the
/// first refusal when neither proves it.
fn rayleigh_refusal(side: impl Fn(VectorSolver) -> Option<String>) -> Option<String> {
    side(VectorSolver::Tridiagonal).and_then(|first| side(VectorSolver::Jacobi).map(|_| first))
}

/// The paper's rate and constant from proved `λ` and `μ` enclosures.
fn paper_refusal(
    claim: &RateClaim,
    constants_ok: bool,
    gain: Interval,
    l: &LambdaClaims,
    pe: &PeClaims,
    p: usize,
    window: Interval,
) -> Option<String> {
    if !constants_ok {
        return Some("depends on a refused lambda or pe claim".to_string());
    }
    if pe.mu1.lower <= 0.0 {
        return Some("the paper's theorem needs μ₁ > 0".to_string());
    }
    let (lmin, lmax) = (iv(l.min.lower, l.min.upper), iv(l.max.lower, l.max.upper));
    let q = paper_q(
        gain,
        lmin,
        lmax,
        iv(pe.mu1.lower, pe.mu1.upper),
        iv(pe.mu2.lower, pe.mu2.upper),
        p,
    );
    rate_refusal(claim, paper_rate(q, window), paper_constant(lmin, lmax, q))
}

/// `rates.paper_best`: the witness's tree must be a spanning tree and its window a window of
/// the signals; its `λ` and `μ` claims are proved like the main ones (their lines are prefixed
/// `rates.paper_best: `), then the formula.
fn paper_best_refusal(
    c: &mut Claims,
    claim: &RateClaim,
    w: &PaperBestWitness,
    net: &Network,
    cum: &CumulativeIntegrals,
    gain: Interval,
    horizon: Interval,
) -> Option<String> {
    let tree = match tree_indices(net, &w.tree) {
        Ok(t) => t,
        Err(e) => return Some(format!("witness tree: {e}")),
    };
    let Some(window) = positive_interval(&w.window) else {
        return Some("witness window is not a positive interval".into());
    };
    if !net.signals.periodic && window.inf() > horizon.sup() {
        return Some("witness window is longer than the horizon".into());
    }
    let coords = TreeCoords::new(&net.graph, &tree);
    let prefix = "rates.paper_best: ";
    let lambda_ok = prove_lambda(c, prefix, &coords, &w.lambda);
    let pb = WindowProblem {
        cum,
        coords: &coords,
        window,
    };
    let pe_ok = prove_pe(c, prefix, &pb, &w.pe);
    paper_refusal(
        claim,
        lambda_ok && pe_ok,
        gain,
        &w.lambda,
        &w.pe,
        coords.p(),
        window,
    )
}

/// One line per rate claim. The claim is its numbers and its words: a statement other than
/// the one `statements` builds for the proved data is refused, whatever the numbers (a failed
/// proof is the reason reported when both fail).
///
/// Returns whether the claim holds; the names of those that hold are kept in `c.rates`.
fn push_rate(c: &mut Claims, name: &str, claim: &RateClaim, words: &str, refusal: Option<String>) {
    let refusal = refusal.or_else(|| {
        words_refusal(&claim.statement, words).map(|r| format!("{name}.statement: {r}"))
    });
    let holds = c.push(
        format!(
            "{name} ∈ [{}, {}], constant ≤ {}",
            claim.lower, claim.upper, claim.constant.upper
        ),
        refusal,
    );
    if holds {
        c.rates.push(name.to_string());
    }
}

/// A text the checker vouches for must be exactly the one it rebuilds.
fn words_refusal(given: &str, proved: &str) -> Option<String> {
    (given != proved).then(|| format!("the text is not the one proved, which reads \"{proved}\""))
}

/// `bounds`: both lists name bounds of [`BOUND_NAMES`], in that order, without repeats;
/// `unproved ⊆ asked`; and the claims present are exactly `asked` less `unproved` — `pe` is
/// always claimed (so always asked for and never unproved), each key of `rates` is present
/// iff it is asked for and not unproved, and `limit.floquet` only under `periodic`. A claim
/// outside the list, or a listed bound neither claimed nor declared unproved, is refused.
fn bounds_refusal(record: &BoundsRecord, cert: &Certificate) -> Option<String> {
    let ordered = |list: &[String], key: &str| -> Result<(), String> {
        let mut last = None;
        for name in list {
            let Some(i) = BOUND_NAMES.iter().position(|b| b == name) else {
                return Err(format!(
                    "bounds.{key}: `{}` is not a bound (the bounds are {})",
                    model::excerpt(name),
                    BOUND_NAMES.join(", ")
                ));
            };
            if last.is_some_and(|l| l >= i) {
                return Err(format!(
                    "bounds.{key}: the names must be in the order {} without repeats",
                    BOUND_NAMES.join(", ")
                ));
            }
            last = Some(i);
        }
        Ok(())
    };
    if let Err(e) = ordered(&record.asked, "asked").and(ordered(&record.unproved, "unproved")) {
        return Some(e);
    }
    let asked = |b: &str| record.asked.iter().any(|x| x == b);
    let unproved = |b: &str| record.unproved.iter().any(|x| x == b);
    if let Some(u) = record.unproved.iter().find(|u| !asked(u)) {
        return Some(format!("bounds.unproved: `{u}` is not asked for"));
    }
    if !asked("pe") || unproved("pe") {
        return Some("`pe` is claimed, so it must be asked for and not unproved".to_string());
    }
    for key in &BOUND_NAMES[1..] {
        let (claimed, label) = if *key == "settle" {
            (!cert.settle.is_empty(), key.to_string())
        } else {
            (cert.rates.has(key), format!("rates.{key}"))
        };
        if claimed && !asked(key) {
            return Some(format!("{label} is claimed but not asked for"));
        }
        if claimed && unproved(key) {
            return Some(format!("{label} is claimed but listed as unproved"));
        }
        if !claimed && asked(key) && !unproved(key) {
            return Some(format!(
                "{label} is asked for but neither claimed nor listed as unproved"
            ));
        }
    }
    if cert.limit.floquet.is_some() && !asked("periodic") {
        return Some("limit.floquet is given but `periodic` is not asked for".to_string());
    }
    None
}

/// The certificate's notes and labels are words too: the notes must be exactly those the
/// proved data gives (the `μ₁ = 0` note names the exactly singular window the checker finds),
/// and `limit.floquet` must be labelled an estimate. One line, when there is anything to say.
fn words_of_notes(c: &mut Claims, cert: &Certificate, net: &Network, pb: &WindowProblem<'_>) {
    let silent = silent_window(pb);
    let expected: Vec<String> = silent
        .iter()
        .map(|w| {
            let names: Vec<&str> = w
                .silent_rows
                .iter()
                .map(|&r| net.graph.edges[pb.coords.tree[r]].name.as_str())
                .collect();
            statements::silent_note(w.start, &names)
        })
        .collect();
    let floquet = cert.limit.floquet.as_ref();
    if cert.notes.is_empty() && expected.is_empty() && floquet.is_none() {
        return;
    }
    let refusal = if cert.notes != expected {
        Some(match expected.first() {
            Some(e) => format!("the notes must be exactly [\"{e}\"]"),
            None => "no note follows from the proved data; the certificate has notes".to_string(),
        })
    } else {
        floquet
            .and_then(|f| words_refusal(&f.note, statements::FLOQUET_NOTE))
            .map(|r| format!("limit.floquet.note: {r}"))
    };
    c.push(
        "words: notes and labels are the ones the proved data gives".to_string(),
        refusal,
    );
}

/// A rate claim holds when its enclosure contains the proved enclosure of the rate and of the
/// constant (so `rate ≥ lower` and `C ≤ constant.upper` are proved).
fn rate_refusal(claim: &RateClaim, rate: Interval, constant: Interval) -> Option<String> {
    if rate.is_empty() || constant.is_empty() {
        return Some("the rate formula has no value for these constants".into());
    }
    if claim.lower > rate.inf() {
        return Some(format!("rate proved only ≥ {}", rate.inf()));
    }
    if claim.upper < rate.sup() {
        return Some(format!("rate proved only ≤ {}", rate.sup()));
    }
    if claim.constant.upper < constant.sup() || claim.constant.lower > constant.inf() {
        return Some(format!(
            "constant proved only in [{}, {}]",
            constant.inf(),
            constant.sup()
        ));
    }
    None
}

fn upper_refusal(proved_upper: f64, claimed: f64) -> Option<String> {
    (proved_upper > claimed).then(|| format!("proved only ≤ {proved_upper}"))
}

fn lower_refusal(proved_lower: f64, claimed: f64) -> Option<String> {
    (proved_lower < claimed).then(|| format!("proved only ≥ {proved_lower}"))
}

/// The relative band `[signals] uncertainty`, in words.
fn band_words(band: Option<f64>) -> String {
    match band {
        Some(r) => format!(
            "relative band uncertainty = {r}: every weight anywhere in [w·(1 − {r}), w·(1 + {r})]"
        ),
        None => "no relative band (uncertainty not set; `_lo,_hi` columns, if any, give the \
                 band of each sample)"
            .to_string(),
    }
}

fn positive_interval(b: &Bound) -> Option<Interval> {
    (b.lower > 0.0 && b.lower <= b.upper && b.upper.is_finite()).then(|| iv(b.lower, b.upper))
}

fn tree_indices(net: &Network, names: &[String]) -> Result<Vec<usize>, String> {
    net.graph.tree_edges(names).map_err(|e| match e {
        pecert_core::model::graph::TreeError::Unknown(k) => format!("no edge named {}", names[k]),
        pecert_core::model::graph::TreeError::NotSpanning(why) => why,
    })
}
