//! Resource limits as a contract: the work a network or a certificate asks for is counted
//! *before* it starts, from numbers that are cheap to compute (sizes, sample counts, the
//! number of grid windows `⌈horizon/T⌉`, the pieces of a witness), and refused — exit 2, the
//! message naming the field and the limit — when a count exceeds its limit. Every limit can be
//! raised on the command line with `--limit NAME=VALUE` (repeatable).
//!
//! The defaults are generous for the supported instances (up to 200 agents, 1000 edges and
//! 5·10⁴ samples) and small enough that no accepted input runs out of memory.

use std::fmt;
use std::path::Path;

use super::network::COMMAND_LINE;
use super::{InputError, Network};

/// One limit: its name (as in `--limit NAME=VALUE`), its default, and what it bounds.
#[derive(Clone, Copy, Debug)]
pub struct LimitInfo {
    pub name: &'static str,
    pub default: u64,
    pub bounds: &'static str,
}

/// Every limit, in the order of the README table.
pub const LIMITS: [LimitInfo; 12] = [
    LimitInfo {
        name: "nodes",
        default: 200,
        bounds: "agents n of a network (the transition matrices are n×n, the tree \
                 matrices p×p with p = n − 1)",
    },
    LimitInfo {
        name: "edges",
        default: 1_000,
        bounds: "edges m of a network",
    },
    LimitInfo {
        name: "samples",
        default: 50_000,
        bounds: "rows (samples) of the signals CSV",
    },
    LimitInfo {
        name: "window_starts",
        default: 100_004,
        bounds: "breakpoint window starts of one PE proof (2N + 4 for N samples), each a \
                 p×p interval Cholesky",
    },
    LimitInfo {
        name: "grid_windows",
        default: 10_000,
        bounds: "grid windows [t_0 + jT, t_0 + (j+1)T] of the transition rates (⌊horizon/T⌋ \
                 on a finite horizon, 1 for periodic signals)",
    },
    LimitInfo {
        name: "transition_entries",
        default: 25_000_000,
        bounds: "held segment factors of the transition proofs times n² (N + grid windows \
                 factors of n×n interval entries; 400 MB at most)",
    },
    LimitInfo {
        name: "chain_pieces",
        default: 10_000,
        bounds: "pieces of a periodic-chain witness (its constant costs pieces²)",
    },
    LimitInfo {
        name: "paper_best_pairs",
        default: 250_000_000,
        bounds: "(tree, window) pairs the paper_best search may scan: spanning trees \
                 searched (at most 10 000, or 4 000 in the local search) × candidate windows \
                 (N + 1)",
    },
    LimitInfo {
        name: "certificate_bytes",
        default: 100_000_000,
        bounds: "size of a certificate file read by check (its witnesses: metrics of \
                 (n−1)² numbers, one per chain piece)",
    },
    LimitInfo {
        name: "trace_entries",
        default: 20_000_000,
        bounds: "values a simulation records: held segments up to --until times n (320 MB \
                 at most, with --y0)",
    },
    LimitInfo {
        name: "lyapunov_dim",
        default: 30,
        bounds: "metric dimension p = n − 1 of the Lyapunov SDP (--optimize; its \
                 interior-point cost grows like p⁶: p = 29 takes about a minute)",
    },
    LimitInfo {
        name: "settle_work",
        default: 20_000_000_000,
        bounds: "(n³ + 2000) × grid steps of one settling-time search or proof (each step \
                 one n×n product and one norm test, 2000 for the fixed cost of a step; the \
                 steps are the grid's cells plus the settling time's worth of steps)",
    },
];

/// The limits in force (defaults: [`LIMITS`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct WorkLimits {
    pub nodes: u64,
    pub edges: u64,
    pub samples: u64,
    pub window_starts: u64,
    pub grid_windows: u64,
    pub transition_entries: u64,
    pub chain_pieces: u64,
    pub paper_best_pairs: u64,
    pub certificate_bytes: u64,
    pub trace_entries: u64,
    pub lyapunov_dim: u64,
    pub settle_work: u64,
}

impl Default for WorkLimits {
    fn default() -> Self {
        let d = |name: &str| {
            LIMITS
                .iter()
                .find(|l| l.name == name)
                .map_or(0, |l| l.default)
        };
        WorkLimits {
            nodes: d("nodes"),
            edges: d("edges"),
            samples: d("samples"),
            window_starts: d("window_starts"),
            grid_windows: d("grid_windows"),
            transition_entries: d("transition_entries"),
            chain_pieces: d("chain_pieces"),
            paper_best_pairs: d("paper_best_pairs"),
            certificate_bytes: d("certificate_bytes"),
            trace_entries: d("trace_entries"),
            lyapunov_dim: d("lyapunov_dim"),
            settle_work: d("settle_work"),
        }
    }
}

/// What a refused count was: which limit, how much was asked.
#[derive(Clone, Debug, PartialEq)]
pub struct Exceeded {
    pub limit: &'static str,
    pub value: u64,
    /// The count asked for (a float: it may be astronomically large).
    pub asked: f64,
}

impl fmt::Display for Exceeded {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "this asks for {} {}, above the limit {}; raise it with --limit {}=N if this work \
             is really wanted",
            count_text(self.asked),
            self.limit.replace('_', " "),
            self.value,
            self.limit
        )
    }
}

/// A number for messages: as Rust writes it when of moderate size, else in scientific
/// notation (`1e100`, not a hundred digits).
pub fn num_text(x: f64) -> String {
    if x != 0.0 && x.is_finite() && (x.abs() >= 1e15 || x.abs() < 1e-4) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// A count as text: an integer when it is one of moderate size, else in scientific notation.
fn count_text(x: f64) -> String {
    if x.is_finite() && x.abs() < 1e15 && x == x.trunc() {
        format!("{}", x as i64)
    } else if x.is_finite() {
        num_text(x)
    } else {
        "unboundedly many".into()
    }
}

impl WorkLimits {
    /// The value of the limit `name` (a name of [`LIMITS`]).
    pub fn get(&self, name: &str) -> Option<u64> {
        Some(match name {
            "nodes" => self.nodes,
            "edges" => self.edges,
            "samples" => self.samples,
            "window_starts" => self.window_starts,
            "grid_windows" => self.grid_windows,
            "transition_entries" => self.transition_entries,
            "chain_pieces" => self.chain_pieces,
            "paper_best_pairs" => self.paper_best_pairs,
            "certificate_bytes" => self.certificate_bytes,
            "trace_entries" => self.trace_entries,
            "lyapunov_dim" => self.lyapunov_dim,
            "settle_work" => self.settle_work,
            _ => return None,
        })
    }

    fn slot(&mut self, name: &str) -> Option<&mut u64> {
        Some(match name {
            "nodes" => &mut self.nodes,
            "edges" => &mut self.edges,
            "samples" => &mut self.samples,
            "window_starts" => &mut self.window_starts,
            "grid_windows" => &mut self.grid_windows,
            "transition_entries" => &mut self.transition_entries,
            "chain_pieces" => &mut self.chain_pieces,
            "paper_best_pairs" => &mut self.paper_best_pairs,
            "certificate_bytes" => &mut self.certificate_bytes,
            "trace_entries" => &mut self.trace_entries,
            "lyapunov_dim" => &mut self.lyapunov_dim,
            "settle_work" => &mut self.settle_work,
            _ => return None,
        })
    }

    /// Applies one `--limit NAME=VALUE` (VALUE a positive integer, `_` separators allowed).
    /// Errors name the flag `--limit` and list the known names (exit 2).
    pub fn set(&mut self, spec: &str) -> Result<(), InputError> {
        let bad = |msg: String| InputError::field(COMMAND_LINE, "--limit", None, msg);
        let names = LIMITS.map(|l| l.name).join(", ");
        let Some((name, value)) = spec.split_once('=') else {
            return Err(bad(format!(
                "`{spec}` is not NAME=VALUE; the limits are {names}"
            )));
        };
        let name = name.trim();
        let slot = self
            .slot(name)
            .ok_or_else(|| bad(format!("unknown limit `{name}`; the limits are {names}")))?;
        let v: u64 = value
            .trim()
            .replace('_', "")
            .parse()
            .ok()
            .filter(|&v| v > 0)
            .ok_or_else(|| {
                bad(format!(
                    "`{}` is not a positive integer (in `{spec}`)",
                    value.trim()
                ))
            })?;
        *slot = v;
        Ok(())
    }

    /// The defaults with every `NAME=VALUE` of `specs` applied in order.
    pub fn from_specs<S: AsRef<str>>(specs: &[S]) -> Result<WorkLimits, InputError> {
        let mut l = WorkLimits::default();
        for s in specs {
            l.set(s.as_ref())?;
        }
        Ok(l)
    }

    /// `Ok` when `asked ≤` the limit `name`, else what was exceeded.
    pub fn allow(&self, name: &'static str, asked: f64) -> Result<(), Exceeded> {
        let value = self.get(name).unwrap_or(0);
        if asked <= value as f64 {
            Ok(())
        } else {
            Err(Exceeded {
                limit: name,
                value,
                asked,
            })
        }
    }

    /// Like [`Self::allow`], as an [`InputError`] naming `file` and `field`.
    pub fn require(
        &self,
        name: &'static str,
        asked: f64,
        file: &Path,
        field: &str,
        what: &str,
    ) -> Result<(), InputError> {
        self.allow(name, asked)
            .map_err(|e| InputError::field(file, field, None, format!("{what}: {e}")))
    }

    /// The size limits of a loaded network: nodes, edges (field of the network file) and
    /// samples (the signals CSV), and the PE proof's window starts (`2N + 4`).
    pub fn check_network(&self, net: &Network) -> Result<(), InputError> {
        let n = net.graph.n() as f64;
        let m = net.graph.m() as f64;
        let samples = net.signals.len() as f64;
        self.require("nodes", n, &net.path, "nodes", &format!("{n} nodes"))?;
        self.require("edges", m, &net.path, "edges", &format!("{m} edges"))?;
        self.allow("samples", samples)
            .map_err(|e| InputError::file(&net.signals.file, format!("{samples} samples: {e}")))?;
        self.allow("window_starts", window_starts(net.signals.len()))
            .map_err(|e| {
                InputError::file(
                    &net.signals.file,
                    format!(
                        "{samples} samples give the PE proofs {} window starts: {e}",
                        window_starts(net.signals.len())
                    ),
                )
            })
    }
}

/// An upper bound on the breakpoint window starts of one PE proof over `samples` samples
/// (`2` per sample time and end, plus both ends of the domain).
pub fn window_starts(samples: usize) -> f64 {
    2.0 * samples as f64 + 4.0
}
