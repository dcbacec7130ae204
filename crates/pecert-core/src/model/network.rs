//! The network file (`network.toml`; docs/design.md, "Inputs and bounded work") and its loading.

use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::Deserialize;
use toml::Spanned;

use super::decimal::SmallDecimal;
use super::decimal::{parse_toml_number, DecimalError};
use super::error::{excerpt, list_excerpt};
use super::graph::TreeError;
use super::limits::{num_text, WorkLimits};
use super::read::{open_input, InputRole, ReadInput, DEFAULT_MAX_INPUT_BYTES};
use super::signals::{is_negative, parse_samples_from, relative_band, segment_lengths};
use super::{parse_decimal, Decimal, Edge, Graph, Hold, InputError, Signals};

/// The optional `[certify]` section.
#[derive(Clone, Debug, Default)]
pub struct CertifySection {
    /// Tree edges by name, as written.
    pub tree: Option<Vec<String>>,
    /// Window length `T`.
    pub window: Option<Decimal>,
}

/// A number of the `[require]` section: the decimal as written in the file, and its exact
/// value (enclosed, a point when the decimal is a binary64 value).
#[derive(Clone, Debug, PartialEq)]
pub struct RequiredNumber {
    /// The numeral exactly as it is spelled in the network file (e.g. `1e-3`).
    pub written: String,
    pub value: Decimal,
}

/// `[require] settle = [{ eps = ε, within = W }]`: the disagreement must provably shrink by the
/// factor `ε` within the time `W` (`0 < ε < 1`, `W > 0`).
#[derive(Clone, Debug, PartialEq)]
pub struct SettleRequirement {
    pub eps: RequiredNumber,
    pub within: RequiredNumber,
}

/// The optional `[require]` section: what a certificate of this network must prove. Each
/// requirement gets a verdict in the certificate (`requirements`); `certify` and `check`
/// exit 1 when one is not met.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RequireSection {
    /// `rate = R`: some proved exponential rate of the disagreement is at least `R > 0`.
    pub rate: Option<RequiredNumber>,
    /// `settle = [...]`, in the order written.
    pub settle: Vec<SettleRequirement>,
}

impl RequireSection {
    /// The number of requirements (the rate first, then each settle item).
    pub fn len(&self) -> usize {
        usize::from(self.rate.is_some()) + self.settle.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// An input file named by a certificate: path (as the user would write it, relative to the
/// network file for the signals) and SHA-256 of its bytes (lower-case hex).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InputFile {
    pub path: PathBuf,
    pub sha256: String,
}

/// A loaded, validated network.
#[derive(Clone, Debug)]
pub struct Network {
    pub name: String,
    /// The network file as given on the command line.
    pub path: PathBuf,
    /// Gain `k > 0`.
    pub gain: Decimal,
    pub graph: Graph,
    pub signals: Signals,
    pub certify: CertifySection,
    /// What a certificate must prove (`[require]`; empty when the file has none).
    pub require: RequireSection,
    /// The network file, then the signals file.
    pub inputs: Vec<InputFile>,
}

/// The file of errors about command-line values (`--gain`, `--window`, `--tree`, …): such an
/// error names the flag as its field and is displayed `--flag: message` (see
/// [`InputError`]'s `Display`).
pub const COMMAND_LINE: &str = "command line";

/// The largest relative band `signals.uncertainty`: `r = 1` already allows every weight from 0
/// to twice its value; beyond it the band says nothing more about the lower end.
pub const MAX_UNCERTAINTY: f64 = 1.0;

/// Windows must be at least this fraction of the shortest hold interval (and at least
/// [`MIN_WINDOW`]); the grid-window limit bounds the rest.
pub const MIN_WINDOW_FRACTION: f64 = 1e-6;

/// The smallest window accepted at all.
pub const MIN_WINDOW: f64 = 1e-100;

/// For periodic signals a window is at most this many periods (longer windows only repeat
/// the period's gramian, and their integrals would lose every digit).
pub const MAX_WINDOW_PERIODS: f64 = 1e6;

/// Most nodes accepted from a count (`nodes = n`); guards against absurd allocations.
pub const MAX_NODES: i64 = 1_000_000;

/// Reads and validates `network.toml` and the signals file it names (docs/design.md, "Inputs and bounded work").
///
/// Every number is entered exactly from its source text (see [`super::decimal`]). Each file
/// is read once; `inputs` holds the network file (path as given) and the signals file (path
/// as written in `signals.file`), each with the SHA-256 of the bytes that were parsed.
///
/// `signals.hold` may be omitted: it then means `"zoh"`, the only hold model there is, so
/// this is not a guess. Every other refusal is an [`InputError`] naming the file and the line
/// or field; this function never panics on bad input.
///
/// Files are read with [`read_input`] (regular files only) under the default size cap
/// [`DEFAULT_MAX_INPUT_BYTES`].
pub fn load_network(path: &Path) -> Result<Network, InputError> {
    load_network_limited(path, DEFAULT_MAX_INPUT_BYTES, None)
}

/// [`load_network`] with a size cap of `max_bytes` on each file (`--max-input-bytes`) and,
/// if given, within `limits`: a network with more nodes or edges than the limits is refused
/// once its graph is read (naming the field `nodes` or `edges` and its line), and the signals
/// file is refused at its first row beyond the `samples` limit, before it is stored.
pub fn load_network_limited(
    path: &Path,
    max_bytes: u64,
    limits: Option<&WorkLimits>,
) -> Result<Network, InputError> {
    load_network_from(
        path,
        &mut |p, role| open_input(p, role.noun(), max_bytes),
        limits,
    )
}

/// [`load_network_limited`] with the files' bytes from `read` (called with the network file's
/// path, then with the signals file's path resolved against the network file's folder). A
/// refusal by `read` is returned as it is, and nothing read is parsed after it.
pub fn load_network_from(
    path: &Path,
    read: &mut ReadInput<'_>,
    limits: Option<&WorkLimits>,
) -> Result<Network, InputError> {
    let (bytes, net_sha) = read(path, InputRole::Network)?.read_all()?;
    let text = std::str::from_utf8(&bytes).map_err(|e| {
        let line = bytes[..e.valid_up_to()]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
            + 1;
        InputError::line(path, line, None, "the network file is not valid UTF-8")
    })?;
    let src = Source::new(path, text);
    let raw: RawNetwork = toml::from_str(text).map_err(|e| src.toml_error(&e))?;

    let name = src.required(raw.name.as_ref(), "name", None)?;
    if name.get_ref().trim().is_empty() {
        return Err(src.field_at("name", name.span(), "must not be empty"));
    }
    let gain_raw = src.required(raw.gain.as_ref(), "gain", None)?;
    let gain = src.number(gain_raw, "gain")?;
    check_gain_at(&gain, path, "gain", Some(src.line_of(gain_raw.span())))?;

    let graph = src.graph(raw.nodes.as_ref(), raw.edges.as_ref())?;
    if let Some(l) = limits {
        src.check_size(l, &graph, &raw)?;
    }
    let sig_raw = src.required(raw.signals.as_ref(), "signals", None)?;
    let header = src.signals_header(sig_raw)?;
    let written = PathBuf::from(header.file.get_ref());
    let (signals, sig_sha) = src.read_signals(&header, &graph, read, limits)?;
    let mut net = Network {
        name: name.get_ref().clone(),
        path: path.to_path_buf(),
        gain,
        graph,
        signals,
        certify: CertifySection::default(),
        require: RequireSection::default(),
        inputs: vec![
            InputFile {
                path: path.to_path_buf(),
                sha256: net_sha,
            },
            InputFile {
                path: written,
                sha256: sig_sha,
            },
        ],
    };

    if let Some(c) = &raw.certify {
        src.certify_section(&mut net, c.get_ref())?;
    }
    if let Some(r) = &raw.require {
        net.require = src.require(r)?;
    }
    Ok(net)
}

/// The `[signals]` table as written, checked before its file is read.
struct SignalsHeader<'r> {
    file: &'r Spanned<String>,
    hold: Hold,
    end: Decimal,
    end_span: Range<usize>,
    periodic: bool,
    uncertainty: Option<(Decimal, Range<usize>)>,
}

impl<'a> Source<'a> {
    /// The graph's size within the limits `nodes` and `edges`.
    fn check_size(
        &self,
        l: &WorkLimits,
        graph: &Graph,
        raw: &RawNetwork,
    ) -> Result<(), InputError> {
        let (src, path) = (self, self.path);
        for (name, count, span) in [
            ("nodes", graph.n(), raw.nodes.as_ref().map(|x| x.span())),
            ("edges", graph.m(), raw.edges.as_ref().map(|x| x.span())),
        ] {
            l.allow(name, count as f64).map_err(|e| {
                InputError::field(
                    path,
                    name,
                    span.map(|s| src.line_of(s)),
                    format!("the network has {count} {name}: {e}"),
                )
            })?;
        }
        Ok(())
    }

    /// The `[signals]` table: file, hold, end, periodicity and relative band.
    fn signals_header<'r>(
        &self,
        sig_raw: &'r Spanned<RawSignals>,
    ) -> Result<SignalsHeader<'r>, InputError> {
        let src = self;
        let sig_line = src.line_of(sig_raw.span());
        let sig = sig_raw.get_ref();
        let file_raw = src.required(sig.file.as_ref(), "signals.file", Some(sig_line))?;
        if file_raw.get_ref().trim().is_empty() {
            return Err(src.field_at("signals.file", file_raw.span(), "must name a file"));
        }
        let hold = match &sig.hold {
            None => Hold::Zoh,
            Some(h) if h.get_ref() == "zoh" => Hold::Zoh,
            Some(h) => {
                return Err(src.field_at(
                    "signals.hold",
                    h.span(),
                    format!(
                        "unknown hold `{}`; the only hold model is \"zoh\"",
                        excerpt(h.get_ref())
                    ),
                ))
            }
        };
        let end_raw = src.required(sig.end.as_ref(), "signals.end", Some(sig_line))?;
        let end = src.number(end_raw, "signals.end")?;
        if end.nearest.abs() > super::signals::MAX_MAGNITUDE {
            return Err(src.field_at(
                "signals.end",
                end_raw.span(),
                format!(
                    "end = {} is too large: times must be at most 1e100 in magnitude (rescale \
                 the time axis), so that integrals and window counts stay finite",
                    excerpt(src.slice(end_raw.span()))
                ),
            ));
        }
        let periodic = *src
            .required(sig.periodic.as_ref(), "signals.periodic", Some(sig_line))?
            .get_ref();
        let uncertainty = match &sig.uncertainty {
            None => None,
            Some(u) => {
                let r = src.number(u, "signals.uncertainty")?;
                if is_negative(&r) || r.nearest > MAX_UNCERTAINTY {
                    return Err(src.field_at(
                        "signals.uncertainty",
                        u.span(),
                        format!(
                            "the relative band must be ≥ 0 and ≤ 1, i.e. in [0, 1] (a weight w \
                         is then known to lie in [w(1 − r), w(1 + r)]), found {}",
                            excerpt(src.slice(u.span()))
                        ),
                    ));
                }
                Some(r)
            }
        };

        Ok(SignalsHeader {
            file: file_raw,
            hold,
            end,
            end_span: end_raw.span(),
            periodic,
            uncertainty: uncertainty.map(|r| (r, sig.uncertainty.as_ref().expect("given").span())),
        })
    }

    /// Reads the signals file the header names (streamed, within the limit `samples`) and
    /// builds the held signals, with the header's band and end; also the file's SHA-256.
    fn read_signals(
        &self,
        header: &SignalsHeader<'_>,
        graph: &Graph,
        read: &mut ReadInput<'_>,
        limits: Option<&WorkLimits>,
    ) -> Result<(Signals, String), InputError> {
        let (src, path) = (self, self.path);
        let (end, end_span) = (header.end, header.end_span.clone());
        let uncertainty = header.uncertainty.as_ref().map(|(r, _)| *r);
        let written = PathBuf::from(header.file.get_ref());
        let folder = path.parent().unwrap_or(Path::new(""));
        let resolved = folder.join(&written);
        let edge_names: Vec<String> = graph.edges.iter().map(|e| e.name.clone()).collect();
        let mut stream = read(&resolved, InputRole::Signals)?;
        let max_samples = limits.map_or(u64::MAX, |l| l.samples);
        let hint = stream.len_hint();
        let samples = parse_samples_from(&resolved, &mut stream, &edge_names, max_samples, hint);
        if stream.over_cap() {
            // The parser's error would only say that reading stopped; say why.
            return Err(stream.fail(std::io::Error::other("too large")));
        }
        let samples = samples?;
        let sig_sha = stream.finish()?;
        let file_name = resolved.display().to_string();

        if let (Some((_, u)), true) = (&header.uncertainty, samples.banded) {
            return Err(src.field_at(
                "signals.uncertainty",
                u.clone(),
                format!(
                "a relative band cannot be combined with the `_lo`/`_hi` columns of {file_name}; \
                 give the uncertainty one way only"
            ),
            ));
        }
        let last = *samples.times.last().expect("at least one sample");
        let last_line = *samples.lines.last().expect("at least one sample");
        if end.enclosure.inf() <= last.enclosure.sup() {
            return Err(src.field_at(
                "signals.end",
                end_span.clone(),
                format!(
                    "end = {} must be after the last sample t = {} ({file_name} line {last_line})",
                    excerpt(src.slice(end_span.clone())),
                    last.nearest
                ),
            ));
        }
        let weights = match &uncertainty {
            None => samples.weights,
            Some(r) => samples.weights.map(|w| relative_band(w, r.enclosure)),
        };
        let end_exact = SmallDecimal::parse(src.slice(end_span.clone()));
        let lengths = segment_lengths(&samples.times, &samples.exact_times, end, end_exact);
        let signals = Signals {
            file: resolved,
            hold: header.hold,
            periodic: header.periodic,
            times: samples.times,
            end,
            lengths,
            weights: weights.shared(),
            uncertainty,
        };

        Ok((signals, sig_sha))
    }

    /// The `[certify]` table: the tree and window to certify (each checked against the net).
    fn certify_section(&self, net: &mut Network, c: &RawCertify) -> Result<(), InputError> {
        let (src, path) = (self, self.path);
        if let Some(tree) = &c.tree {
            let names: Vec<String> = tree.get_ref().iter().map(|s| s.get_ref().clone()).collect();
            let lines: Vec<usize> = tree
                .get_ref()
                .iter()
                .map(|s| src.line_of(s.span()))
                .collect();
            tree_indices(
                &net.graph,
                &names,
                path,
                "certify.tree",
                Some(src.line_of(tree.span())),
                &lines,
            )?;
            net.certify.tree = Some(names);
        }
        if let Some(w) = &c.window {
            let window = src.number(w, "certify.window")?;
            check_window_at(
                net,
                &window,
                path,
                "certify.window",
                Some(src.line_of(w.span())),
            )?;
            net.certify.window = Some(window);
        }
        Ok(())
    }
}

/// Maps tree edge names to edge indices (in the order given) and checks that they form a
/// spanning tree. Errors name `file` and `field` (e.g. `"command line"`, `"--tree"`).
pub fn parse_tree_names(
    graph: &Graph,
    names: &[String],
    file: &Path,
    field: &str,
) -> Result<Vec<usize>, InputError> {
    tree_indices(graph, names, file, field, None, &[])
}

fn tree_indices(
    graph: &Graph,
    names: &[String],
    file: &Path,
    field: &str,
    line: Option<usize>,
    lines: &[usize],
) -> Result<Vec<usize>, InputError> {
    graph.tree_edges(names).map_err(|e| match e {
        TreeError::Unknown(k) => InputError::field(
            file,
            field,
            lines.get(k).copied().or(line),
            format!(
                "unknown edge `{}` in the tree; the edges are {}",
                excerpt(&names[k]),
                list_excerpt(graph.edges.iter().map(|e| e.name.as_str()))
            ),
        ),
        TreeError::NotSpanning(msg) => {
            InputError::field(file, field, line, format!("not a spanning tree: {msg}"))
        }
    })
}

/// Checks a window length `T` for `net`: `T > 0` (provably), and for non-periodic signals
/// `T ≤ t_N − t_0`.
///
/// The horizon check refuses a window that is provably longer than the horizon, and accepts
/// one that is provably not. When the enclosures cannot decide (the window equals the horizon
/// to within a couple of ulps, e.g. `window` and `end` written alike with `t_0 = 0`), it judges
/// by the nearest binary64 values: refused iff `nearest(T) > nearest(t_N) − nearest(t_0)`.
pub fn check_window(
    net: &Network,
    window: &Decimal,
    file: &Path,
    field: &str,
) -> Result<(), InputError> {
    check_window_at(net, window, file, field, None)
}

/// The first check of [`check_window`], the one that needs no network: `T > 0` provably (the
/// command line checks `--window` with it before any file is read).
pub fn check_window_positive(window: &Decimal, file: &Path, field: &str) -> Result<(), InputError> {
    check_window_positive_at(window, file, field, None)
}

fn check_window_positive_at(
    window: &Decimal,
    file: &Path,
    field: &str,
    line: Option<usize>,
) -> Result<(), InputError> {
    if window.enclosure.inf() <= 0.0 {
        return Err(InputError::field(
            file,
            field,
            line,
            format!("the window must be > 0, found {}", window.nearest),
        ));
    }
    Ok(())
}

fn check_window_at(
    net: &Network,
    window: &Decimal,
    file: &Path,
    field: &str,
    line: Option<usize>,
) -> Result<(), InputError> {
    check_window_positive_at(window, file, field, line)?;
    let sig = &net.signals;
    let Some(t0) = sig.times.first() else {
        return Ok(());
    };
    if window.nearest > super::signals::MAX_MAGNITUDE {
        return Err(InputError::field(
            file,
            field,
            line,
            format!(
                "the window {} is too large: at most 1e100, like every time",
                num_text(window.nearest)
            ),
        ));
    }
    // The shortest hold interval t_{i+1} − t_i (nominal), the end included.
    let shortest = sig
        .times
        .iter()
        .map(|d| d.nearest)
        .chain(std::iter::once(sig.end.nearest))
        .collect::<Vec<_>>()
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(f64::INFINITY, f64::min);
    let floor = (MIN_WINDOW_FRACTION * shortest).max(MIN_WINDOW);
    if !(window.nearest >= floor) {
        return Err(InputError::field(
            file,
            field,
            line,
            format!(
                "the window {} is too short: at least {} ({MIN_WINDOW_FRACTION:e} of the \
                 shortest hold interval {}, and at least {MIN_WINDOW:e})",
                num_text(window.nearest),
                num_text(floor),
                num_text(shortest)
            ),
        ));
    }
    if sig.periodic {
        let period = sig.end.nearest - t0.nearest;
        if window.nearest > MAX_WINDOW_PERIODS * period {
            return Err(InputError::field(
                file,
                field,
                line,
                format!(
                    "the window {} is too long: at most {MAX_WINDOW_PERIODS:e} periods \
                     (period {}) for periodic signals",
                    num_text(window.nearest),
                    num_text(period)
                ),
            ));
        }
        return Ok(());
    }
    let horizon = sig.end.enclosure - t0.enclosure;
    let longer = if window.enclosure.inf() > horizon.sup() {
        true
    } else if window.enclosure.sup() <= horizon.inf() {
        false
    } else {
        window.nearest > sig.end.nearest - t0.nearest
    };
    if longer {
        return Err(InputError::field(
            file,
            field,
            line,
            format!(
                "the window {} is longer than the horizon t_N − t_0 = {} of the non-periodic \
                 signals; shorten it or set `periodic = true`",
                window.nearest,
                sig.end.nearest - t0.nearest
            ),
        ));
    }
    Ok(())
}

/// Checks a gain `k`: it must be provably `> 0`.
pub fn check_gain(gain: &Decimal, file: &Path, field: &str) -> Result<(), InputError> {
    check_gain_at(gain, file, field, None)
}

fn check_gain_at(
    gain: &Decimal,
    file: &Path,
    field: &str,
    line: Option<usize>,
) -> Result<(), InputError> {
    if gain.enclosure.inf() > 0.0 && gain.nearest <= super::signals::MAX_MAGNITUDE {
        Ok(())
    } else if gain.enclosure.inf() > 0.0 {
        Err(InputError::field(
            file,
            field,
            line,
            format!(
                "the gain {} is too large: at most 1e100, so that transitions stay finite",
                gain.nearest
            ),
        ))
    } else {
        Err(InputError::field(
            file,
            field,
            line,
            format!("the gain must be > 0, found {}", gain.nearest),
        ))
    }
}

/// Parses a number given on the command line for `flag` (e.g. `"--window"`), enclosed exactly
/// like a number in a file. Errors name the file [`COMMAND_LINE`] and the field `flag`.
pub fn parse_override(text: &str, flag: &str) -> Result<Decimal, InputError> {
    parse_decimal(text).map_err(|e| {
        let msg = match e {
            DecimalError::NotANumber => format!("`{}` is not a decimal number", excerpt(text)),
            DecimalError::NotFinite => format!("`{}` is not a finite number", excerpt(text)),
        };
        InputError::field(COMMAND_LINE, flag, None, msg)
    })
}

// ---------------------------------------------------------------------------------------------
// Raw TOML shapes. Every field is optional here so that a missing one is reported by name.

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawNetwork {
    name: Option<Spanned<String>>,
    gain: Option<Spanned<toml::Value>>,
    nodes: Option<Spanned<RawNodes>>,
    edges: Option<Spanned<Vec<Spanned<RawEdge>>>>,
    signals: Option<Spanned<RawSignals>>,
    certify: Option<Spanned<RawCertify>>,
    // Not `Spanned`: the toml crate cannot span a table made implicitly by
    // `[[require.settle]]` headers.
    require: Option<RawRequire>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSignals {
    file: Option<Spanned<String>>,
    hold: Option<Spanned<String>>,
    end: Option<Spanned<toml::Value>>,
    periodic: Option<Spanned<bool>>,
    uncertainty: Option<Spanned<toml::Value>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCertify {
    tree: Option<Spanned<Vec<Spanned<String>>>>,
    window: Option<Spanned<toml::Value>>,
}

#[derive(Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a table [require] with the optional keys `rate` and `settle`"
)]
struct RawRequire {
    rate: Option<Spanned<toml::Value>>,
    settle: Option<Spanned<RawSettleList>>,
}

#[derive(Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a table { eps = …, within = … } of `require.settle`"
)]
struct RawSettle {
    eps: Option<Spanned<toml::Value>>,
    within: Option<Spanned<toml::Value>>,
}

/// `require.settle`: an array of tables (inline, or `[[require.settle]]` headers).
struct RawSettleList(Vec<Spanned<RawSettle>>);

impl<'de> Deserialize<'de> for RawSettleList {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RawSettleList;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("an array of tables `require.settle = [{ eps = …, within = … }, …]`")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<RawSettleList, A::Error> {
                let mut items = Vec::new();
                while let Some(s) = seq.next_element::<Spanned<RawSettle>>()? {
                    items.push(s);
                }
                Ok(RawSettleList(items))
            }
        }
        d.deserialize_seq(V)
    }
}

/// `nodes = ["a", "b"]` or `nodes = 4`.
enum RawNodes {
    Count(i64),
    Names(Vec<Spanned<String>>),
}

impl<'de> Deserialize<'de> for RawNodes {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RawNodes;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("an array of node names or a node count")
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<RawNodes, E> {
                Ok(RawNodes::Count(v))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<RawNodes, E> {
                Ok(RawNodes::Count(i64::try_from(v).unwrap_or(i64::MAX)))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<RawNodes, A::Error> {
                let mut names = Vec::new();
                while let Some(s) = seq.next_element::<Spanned<String>>()? {
                    names.push(s);
                }
                Ok(RawNodes::Names(names))
            }
        }
        d.deserialize_any(V)
    }
}

/// `["head", "tail"]` or `{ name = "e1", head = "a", tail = "b" }` (name optional).
struct RawEdge {
    name: Option<Spanned<String>>,
    head: Spanned<String>,
    tail: Spanned<String>,
}

impl<'de> Deserialize<'de> for RawEdge {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RawEdge;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("an edge: a pair [head, tail] or a table {name, head, tail}")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<RawEdge, A::Error> {
                let pair_err =
                    || de::Error::custom("an edge [head, tail] has exactly two node names");
                let head = seq
                    .next_element::<Spanned<String>>()?
                    .ok_or_else(pair_err)?;
                let tail = seq
                    .next_element::<Spanned<String>>()?
                    .ok_or_else(pair_err)?;
                if seq.next_element::<de::IgnoredAny>()?.is_some() {
                    return Err(pair_err());
                }
                Ok(RawEdge {
                    name: None,
                    head,
                    tail,
                })
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<RawEdge, A::Error> {
                let (mut name, mut head, mut tail) = (None, None, None);
                while let Some(key) = map.next_key::<String>()? {
                    let slot = match key.as_str() {
                        "name" => &mut name,
                        "head" => &mut head,
                        "tail" => &mut tail,
                        _ => return Err(de::Error::unknown_field(&key, &["name", "head", "tail"])),
                    };
                    if slot.is_some() {
                        return Err(de::Error::duplicate_field("edge key"));
                    }
                    *slot = Some(map.next_value::<Spanned<String>>()?);
                }
                Ok(RawEdge {
                    name,
                    head: head.ok_or_else(|| de::Error::missing_field("head"))?,
                    tail: tail.ok_or_else(|| de::Error::missing_field("tail"))?,
                })
            }
        }
        d.deserialize_any(V)
    }
}

// ---------------------------------------------------------------------------------------------

/// The network file's text, for line numbers and raw number slices.
struct Source<'a> {
    path: &'a Path,
    text: &'a str,
    line_starts: Vec<usize>,
}

impl<'a> Source<'a> {
    fn new(path: &'a Path, text: &'a str) -> Self {
        let mut line_starts = vec![0];
        line_starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        Source {
            path,
            text,
            line_starts,
        }
    }

    /// 1-based line and (character) column of byte `offset`.
    fn line_col(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.text.len());
        let line = self.line_starts.partition_point(|&s| s <= offset);
        let start = self.line_starts[line - 1];
        let column = self
            .text
            .get(start..offset)
            .map_or(1, |s| s.chars().count() + 1);
        (line, column)
    }

    fn line_of(&self, span: Range<usize>) -> usize {
        self.line_col(span.start).0
    }

    fn slice(&self, span: Range<usize>) -> &'a str {
        self.text.get(span).unwrap_or("")
    }

    fn toml_error(&self, e: &toml::de::Error) -> InputError {
        let mut msg = e.message().trim().replace('\n', "; ");
        if msg.is_empty() {
            // The toml crate gives some syntax errors no words (e.g. a file ending in `k =`).
            msg = "invalid TOML here: expected a value, a key or a table header".to_string();
        }
        match e.span() {
            Some(span) => {
                let (line, column) = self.line_col(span.start);
                InputError::line(self.path, line, Some(column), msg)
            }
            None => InputError::file(self.path, msg),
        }
    }

    fn field_at(&self, field: &str, span: Range<usize>, message: impl Into<String>) -> InputError {
        InputError::field(self.path, field, Some(self.line_of(span)), message)
    }

    /// `value`, or an error saying `field` is missing (in the section at `line`).
    fn required<'v, T>(
        &self,
        value: Option<&'v T>,
        field: &str,
        line: Option<usize>,
    ) -> Result<&'v T, InputError> {
        value.ok_or_else(|| {
            let what = if field == "signals" {
                "missing section [signals]".to_string()
            } else {
                format!("missing field `{field}`")
            };
            InputError::field(self.path, field, line, what)
        })
    }

    /// Encloses a TOML number from its source text: floats from the slice of the file that
    /// spells them (never from the parsed f64 alone), integers exactly.
    fn number(&self, v: &Spanned<toml::Value>, field: &str) -> Result<Decimal, InputError> {
        let raw = self.slice(v.span());
        let parsed = match v.get_ref() {
            toml::Value::Integer(i) => parse_decimal(&i.to_string()),
            toml::Value::Float(x) if !x.is_finite() => Err(DecimalError::NotFinite),
            toml::Value::Float(_) => parse_toml_number(raw),
            other => {
                return Err(self.field_at(
                    field,
                    v.span(),
                    format!(
                        "expected a number, found {} `{}`",
                        other.type_str(),
                        excerpt(raw)
                    ),
                ))
            }
        };
        parsed.map_err(|e| {
            let msg = match e {
                DecimalError::NotFinite => {
                    format!("expected a finite number, found `{}`", excerpt(raw))
                }
                DecimalError::NotANumber => {
                    format!("expected a decimal number, found `{}`", excerpt(raw))
                }
            };
            self.field_at(field, v.span(), msg)
        })
    }

    /// The `[require]` section: `rate > 0`; each settle item has `0 < eps < 1` and
    /// `within > 0`. Every number is entered exactly and kept as written. Errors name the
    /// field (`require.rate`, `require.settle[i].eps`, …) and its line.
    fn require(&self, raw: &RawRequire) -> Result<RequireSection, InputError> {
        let written = |v: &Spanned<toml::Value>, field: &str| -> Result<_, InputError> {
            Ok(RequiredNumber {
                written: self.slice(v.span()).to_string(),
                value: self.number(v, field)?,
            })
        };
        let refuse = |field: &str, v: &Spanned<toml::Value>, what: &str| {
            self.field_at(
                field,
                v.span(),
                format!("{what}, found {}", excerpt(self.slice(v.span()))),
            )
        };
        let mut out = RequireSection::default();
        if let Some(r) = &raw.rate {
            let field = "require.rate";
            let rate = written(r, field)?;
            if !(rate.value.enclosure.inf() > 0.0) {
                return Err(refuse(
                    field,
                    r,
                    "the required rate must be > 0 (a proved exponential rate of the \
                     disagreement at least this)",
                ));
            }
            out.rate = Some(rate);
        }
        for (i, item) in raw.settle.iter().flat_map(|l| &l.get_ref().0).enumerate() {
            let line = Some(self.line_of(item.span()));
            let s = item.get_ref();
            let eps_field = format!("require.settle[{i}].eps");
            let within_field = format!("require.settle[{i}].within");
            let eps_raw = self.required(s.eps.as_ref(), &eps_field, line)?;
            let within_raw = self.required(s.within.as_ref(), &within_field, line)?;
            let eps = written(eps_raw, &eps_field)?;
            let e = eps.value.enclosure;
            if !(e.inf() > 0.0 && e.sup() < 1.0) {
                return Err(refuse(
                    &eps_field,
                    eps_raw,
                    "ε must be > 0 and < 1 (the factor by which the disagreement must shrink)",
                ));
            }
            let within = written(within_raw, &within_field)?;
            if !(within.value.enclosure.inf() > 0.0) {
                return Err(refuse(
                    &within_field,
                    within_raw,
                    "the time must be > 0 (within it the disagreement must shrink by ε)",
                ));
            }
            out.settle.push(SettleRequirement { eps, within });
        }
        Ok(out)
    }

    fn graph(
        &self,
        nodes: Option<&Spanned<RawNodes>>,
        edges: Option<&Spanned<Vec<Spanned<RawEdge>>>>,
    ) -> Result<Graph, InputError> {
        let nodes_raw = self.required(nodes, "nodes", None)?;
        let names = self.node_names(nodes_raw)?;
        let edges_raw = self.required(edges, "edges", None)?;
        if edges_raw.get_ref().is_empty() {
            return Err(self.field_at("edges", edges_raw.span(), "expected at least one edge"));
        }
        let out = self.edges(edges_raw.get_ref(), &names)?;
        let graph = Graph {
            nodes: names,
            edges: out,
        };
        self.check_connected(&graph, edges_raw.span())?;
        Ok(graph)
    }

    /// The node names: `1 … n` for a count, else the names given (non-empty, distinct, at
    /// least two).
    fn node_names(&self, nodes_raw: &Spanned<RawNodes>) -> Result<Vec<String>, InputError> {
        Ok(match nodes_raw.get_ref() {
            RawNodes::Count(n) => {
                if *n < 2 || *n > MAX_NODES {
                    return Err(self.field_at(
                        "nodes",
                        nodes_raw.span(),
                        format!(
                            "a network needs at least two nodes; expected a node count \
                             from 2 to {MAX_NODES}, found {n}"
                        ),
                    ));
                }
                (1..=*n).map(|i| i.to_string()).collect()
            }
            RawNodes::Names(list) => {
                for (k, s) in list.iter().enumerate() {
                    if s.get_ref().trim().is_empty() {
                        return Err(self.field_at(
                            "nodes",
                            s.span(),
                            "a node name must not be empty",
                        ));
                    }
                    if let Some(first) = list[..k].iter().find(|o| o.get_ref() == s.get_ref()) {
                        return Err(self.field_at(
                            "nodes",
                            s.span(),
                            format!(
                                "duplicate node name `{}` (first at line {})",
                                excerpt(s.get_ref()),
                                self.line_of(first.span())
                            ),
                        ));
                    }
                }
                if list.len() < 2 {
                    return Err(self.field_at(
                        "nodes",
                        nodes_raw.span(),
                        format!("a network needs at least two nodes, found {}", list.len()),
                    ));
                }
                list.iter().map(|s| s.get_ref().clone()).collect()
            }
        })
    }

    /// The edges: each named (or `e1, e2, …`), not `t`, distinct, between two different
    /// known nodes.
    fn edges(&self, edges: &[Spanned<RawEdge>], names: &[String]) -> Result<Vec<Edge>, InputError> {
        let node_index = |s: &Spanned<String>| -> Result<usize, InputError> {
            names.iter().position(|n| n == s.get_ref()).ok_or_else(|| {
                self.field_at(
                    "edges",
                    s.span(),
                    format!(
                        "unknown node `{}`; the nodes are {}",
                        excerpt(s.get_ref()),
                        list_excerpt(names.iter().map(String::as_str))
                    ),
                )
            })
        };
        let mut out: Vec<Edge> = Vec::with_capacity(edges.len());
        let mut name_lines: Vec<usize> = Vec::new();
        for (k, e) in edges.iter().enumerate() {
            let raw = e.get_ref();
            let (name, span) = match &raw.name {
                Some(n) => (n.get_ref().clone(), n.span()),
                None => (format!("e{}", k + 1), e.span()),
            };
            if name.trim().is_empty() {
                return Err(self.field_at("edges", span, "an edge name must not be empty"));
            }
            if name == "t" {
                return Err(self.field_at(
                    "edges",
                    span,
                    "the edge name `t` is reserved for the time column of the signals file",
                ));
            }
            if let Some(j) = out.iter().position(|o| o.name == name) {
                return Err(self.field_at(
                    "edges",
                    span,
                    format!(
                        "duplicate edge name `{}` (first at line {})",
                        excerpt(&name),
                        name_lines[j]
                    ),
                ));
            }
            let head = node_index(&raw.head)?;
            let tail = node_index(&raw.tail)?;
            if head == tail {
                return Err(self.field_at(
                    "edges",
                    e.span(),
                    format!(
                        "edge `{}` is a self-loop on node `{}`; head and tail must differ",
                        excerpt(&name),
                        excerpt(&names[head])
                    ),
                ));
            }
            name_lines.push(self.line_of(span));
            out.push(Edge { name, head, tail });
        }
        Ok(out)
    }

    /// Refuses a graph that is not connected, naming a few components by their first nodes.
    fn check_connected(&self, graph: &Graph, span: Range<usize>) -> Result<(), InputError> {
        let comps = graph.components();
        if comps.len() > 1 {
            // A few components, each by its first few nodes: the message stays short.
            const SHOWN: usize = 4;
            let set = |c: &Vec<usize>| {
                format!(
                    "{{{}}}",
                    list_excerpt(c.iter().map(|&v| graph.nodes[v].as_str()))
                )
            };
            let what = if comps.len() <= SHOWN {
                let sets: Vec<String> = comps.iter().map(set).collect();
                let (last, init) = sets.split_last().expect("two or more");
                format!("components {} and {last}", init.join(", "))
            } else {
                let sets: Vec<String> = comps[..SHOWN].iter().map(set).collect();
                format!("{} components: {}, …", comps.len(), sets.join(", "))
            };
            return Err(self.field_at("edges", span, format!("graph is not connected: {what}")));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::decimal::next_down;

    #[derive(Deserialize)]
    struct One {
        x: Spanned<toml::Value>,
    }

    fn num(text: &str) -> Result<Decimal, InputError> {
        let src = Source::new(Path::new("n.toml"), text);
        let one: One = toml::from_str(text).unwrap();
        src.number(&one.x, "x")
    }

    #[test]
    fn inexact_float_is_enclosed_by_one_neighbour() {
        let tau = std::f64::consts::TAU;
        let d = num("x = 6.283185307179586 # TAU\n").unwrap();
        assert!(!d.enclosure.is_singleton());
        assert_eq!(d.nearest, tau);
        // The decimal 6.283185307179586 is below the binary64 TAU = 6.28318530717958623…
        assert_eq!(d.enclosure.inf(), next_down(tau));
        assert_eq!(d.enclosure.sup(), tau);
        // 1/10 is below 0.1f64 = 0.1000000000000000055…
        let d = num("x = 0.1").unwrap();
        assert_eq!(
            (d.enclosure.inf(), d.enclosure.sup()),
            (next_down(0.1), 0.1)
        );
    }

    #[test]
    fn exact_numbers_are_points() {
        for (text, v) in [
            ("x = 0.5", 0.5),
            ("x = 1", 1.0),
            ("x = +2", 2.0),
            ("x = 1_000.5", 1000.5),
            ("x = 1e3", 1000.0),
            ("x = 0x10", 16.0),
            ("x = -0.25", -0.25),
        ] {
            let d = num(text).unwrap();
            assert!(d.enclosure.is_singleton(), "{text}");
            assert_eq!(d.nearest, v, "{text}");
        }
    }

    #[test]
    fn the_source_slice_is_only_the_number() {
        let text = "x =   1_0.25   # comment\n";
        let one: One = toml::from_str(text).unwrap();
        assert_eq!(&text[one.x.span()], "1_0.25");
    }

    #[test]
    fn non_numbers_and_non_finite_are_refused() {
        for (text, phrase) in [
            ("x = inf", "finite"),
            ("x = -inf", "finite"),
            ("x = nan", "finite"),
            ("x = \"1\"", "expected a number"),
            ("x = true", "expected a number"),
        ] {
            let e = num(text).unwrap_err();
            assert!(e.message.contains(phrase), "{text}: {}", e.message);
            assert_eq!(
                e.location,
                crate::model::Location::Field {
                    field: "x".into(),
                    line: Some(1)
                }
            );
        }
    }

    #[test]
    fn line_and_column_count_characters() {
        let src = Source::new(Path::new("n.toml"), "ab\nµx = 1\n\nz");
        assert_eq!(src.line_col(0), (1, 1));
        assert_eq!(src.line_col(2), (1, 3));
        assert_eq!(src.line_col(3), (2, 1));
        assert_eq!(src.line_col(5), (2, 2)); // after the two-byte µ
        assert_eq!(src.line_col(12), (4, 1));
        assert_eq!(src.line_col(100), (4, 2));
    }

    #[test]
    fn overrides_name_the_command_line() {
        let d = parse_override("0.5", "--gain").unwrap();
        assert!(d.enclosure.is_singleton());
        let e = parse_override("fast", "--window").unwrap_err();
        assert_eq!(e.file, Path::new(COMMAND_LINE));
        assert_eq!(
            e.location,
            crate::model::Location::Field {
                field: "--window".into(),
                line: None
            }
        );
        let e = check_gain(
            &parse_override("-1", "--gain").unwrap(),
            Path::new(COMMAND_LINE),
            "--gain",
        )
        .unwrap_err();
        assert!(e.message.contains("> 0"));
    }
}
