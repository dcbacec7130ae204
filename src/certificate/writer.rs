//! Builds a certificate from an analysis. Untrusted: whatever it writes, the checker re-proves.

use std::path::{Component, Path, PathBuf};

use crate::model::read::normalize;

use crate::bounds::envelope::{envelope_points, envelope_rate};
use crate::bounds::paper_best::PaperBest;
use crate::bounds::selection::{BoundName, BoundSet};
use crate::bounds::settle::SettleTime;
use crate::bounds::transition::{ContractionRate, PeriodicClaim, TransitionRates};
use crate::bounds::{PaperAnalysis, PeBounds};
use crate::model::Network;
use crate::optimize::Optimized;

use super::format::{
    Assumptions, BottleneckReport, Bound, BoundsRecord, Certificate, ContractionWitness,
    EnvelopeClaim, EnvelopePoint, EnvelopeRate, Estimate, GramianWitness, InputRef, LambdaClaims,
    Limits, Mu1Report, OptimizerReport, PaperBestWitness, PeClaims, RateClaim, RateClaims,
    SettleClaim, SettleWitness, SolverRunRecord, SolverSettingsRecord, Witness, WitnessedBound,
    SCHEMA,
};
use super::{requirements, statements};

/// What a certificate states for the analysis of `net`, to be written at `out`: the claims
/// of the bounds asked for (`bounds`), and the list of them (`bounds.asked`, with those
/// not proved in `bounds.unproved`). Each claim family is built by its own function below;
/// this one assembles them.
pub fn build_certificate(
    net: &Network,
    bounds: &BoundSet,
    analysis: &PaperAnalysis,
    extra: &TransitionRates,
    best: Option<&PaperBest>,
    settle: &[SettleTime],
    optimized: Option<&Optimized>,
    out: &Path,
) -> Certificate {
    let rates = rate_claims(net, bounds, analysis, extra, best, optimized);
    let settle = settle_claims(net, bounds, settle);
    let envelope = envelope_claim(&settle, net);
    let unproved = unproved_bounds(bounds, &rates, &settle);
    let floquet = floquet_estimate(extra).filter(|_| bounds.contains(BoundName::Periodic));
    let mut cert = Certificate {
        schema: SCHEMA.to_string(),
        tool: format!("pecert {}", env!("CARGO_PKG_VERSION")),
        name: net.name.clone(),
        inputs: input_refs(net, out),
        assumptions: assumptions(net, analysis),
        bounds: Some(BoundsRecord {
            asked: bounds.keys(),
            unproved,
        }),
        lambda: LambdaClaims {
            min: bound(analysis.lambda_min),
            max: bound(analysis.lambda_max),
        },
        pe: pe_claims(&analysis.pe),
        rates,
        limit: Limits { floquet },
        settle,
        envelope,
        requirements: Vec::new(),
        optimizer: optimized.map(optimizer_report),
        notes: silent_notes(net, analysis),
    };
    record_requirements(&mut cert, net);
    cert
}

/// A proved enclosure as a certificate bound (`−0` written as `0`).
fn bound(x: inari::Interval) -> Bound {
    Bound {
        lower: x.inf() + 0.0,
        upper: x.sup(),
    }
}

/// The input files of `net` (network, then signals), with paths relative to the folder of
/// the certificate at `out`.
fn input_refs(net: &Network, out: &Path) -> Vec<InputRef> {
    let base = out.parent().unwrap_or(Path::new("."));
    let net_dir = net.path.parent().unwrap_or(Path::new("."));
    let roles = ["network", "signals"];
    net.inputs
        .iter()
        .zip(roles)
        .map(|(f, role)| {
            let on_disk = if role == "network" {
                net.path.clone()
            } else {
                net_dir.join(&f.path)
            };
            InputRef {
                role: role.to_string(),
                path: relative_path(&on_disk, base).to_string_lossy().into_owned(),
                sha256: f.sha256.clone(),
            }
        })
        .collect()
}

/// The assumptions every claim rests on: gain, tree, window, hold, horizon, uncertainty.
fn assumptions(net: &Network, analysis: &PaperAnalysis) -> Assumptions {
    Assumptions {
        gain: bound(net.gain.enclosure),
        tree: edge_names(net, &analysis.coords.tree),
        window: bound(analysis.window),
        hold: "zoh".to_string(),
        periodic: net.signals.periodic,
        uncertainty: net.signals.uncertainty.map(|d| d.nearest),
        window_starts: statements::window_starts(net.signals.periodic),
    }
}

/// The names of the edges `edges` of `net`'s graph.
fn edge_names(net: &Network, edges: &[usize]) -> Vec<String> {
    edges
        .iter()
        .map(|&e| net.graph.edges[e].name.clone())
        .collect()
}

/// The note on tree edges silent over the window that attains `μ₁` (none if there are none).
fn silent_notes(net: &Network, analysis: &PaperAnalysis) -> Vec<String> {
    let pe = &analysis.pe;
    let mut notes = Vec::new();
    if let Some(silent) = &pe.silent {
        let names: Vec<&str> = silent
            .iter()
            .map(|&a| net.graph.edges[analysis.coords.tree[a]].name.as_str())
            .collect();
        notes.push(statements::silent_note(pe.mu1.start, &names));
    }
    notes
}

/// The rate claims of the bounds asked for, each kept only if [`useful`].
fn rate_claims(
    net: &Network,
    bounds: &BoundSet,
    analysis: &PaperAnalysis,
    extra: &TransitionRates,
    best: Option<&PaperBest>,
    optimized: Option<&Optimized>,
) -> RateClaims {
    let periodic = net.signals.periodic;
    let asked =
        |b: BoundName, claim: Option<RateClaim>| useful(claim).filter(|_| bounds.contains(b));
    RateClaims {
        paper: asked(BoundName::Paper, paper_claim(analysis, periodic)),
        paper_best: asked(
            BoundName::PaperBest,
            best.and_then(|pb| paper_best_claim(net, pb)),
        ),
        gramian: asked(BoundName::Gramian, gramian_claim(extra, periodic)),
        contraction: asked(BoundName::Contraction, contraction_claim(extra, periodic)),
        periodic: asked(BoundName::Periodic, periodic_claim(extra, periodic)),
        lyapunov: asked(
            BoundName::Lyapunov,
            lyapunov_claim(extra, optimized, periodic),
        ),
    }
}

/// `rates.paper`: the paper's rate on the chosen tree and window.
fn paper_claim(analysis: &PaperAnalysis, periodic: bool) -> Option<RateClaim> {
    analysis.rate.as_ref().map(|r| RateClaim {
        lower: r.rate.inf(),
        upper: r.rate.sup(),
        constant: bound(r.constant),
        statement: statements::paper(periodic),
        witness: None,
    })
}

/// `rates.paper_best`: the paper's rate on the tree and window the search found, with them
/// (and their `λ` and PE constants) as its witness.
fn paper_best_claim(net: &Network, pb: &PaperBest) -> Option<RateClaim> {
    let r = pb.analysis.rate.as_ref()?;
    let names = edge_names(net, &pb.tree);
    Some(RateClaim {
        lower: r.rate.inf(),
        upper: r.rate.sup(),
        constant: bound(r.constant),
        statement: statements::paper_best(net.signals.periodic, &names),
        witness: Some(Witness::PaperBest(PaperBestWitness {
            tree: names,
            window: bound(pb.window),
            lambda: LambdaClaims {
                min: bound(pb.analysis.lambda_min),
                max: bound(pb.analysis.lambda_max),
            },
            pe: pe_claims(&pb.analysis.pe),
            exhaustive: pb.exhaustive,
            trees_searched: pb.trees_searched,
            windows_searched: pb.windows_searched,
        })),
    })
}

/// The number of grid windows a window claim on `w` covers: one on the monodromy
/// alternative, every grid window otherwise.
fn windows_of(extra: &TransitionRates, w: inari::Interval) -> usize {
    if extra.monodromy_window == Some(w) {
        1
    } else {
        extra.windows
    }
}

/// A contraction-family claim (`name`: contraction, periodic or lyapunov) of `c`, over
/// `windows` windows.
fn contraction_rate_claim(
    name: &str,
    c: &ContractionRate,
    windows: usize,
    periodic: bool,
) -> RateClaim {
    RateClaim {
        lower: c.rate.inf(),
        upper: c.rate.sup(),
        constant: bound(c.constant),
        statement: statements::contraction(name, periodic),
        witness: Some(Witness::Contraction(ContractionWitness {
            rho: c.rho,
            metric: c.metric.as_ref().map(|p| {
                (0..p.nrows())
                    .map(|i| p.row(i).iter().copied().collect())
                    .collect()
            }),
            c1: c.c1,
            c2: c.c2,
            windows,
        })),
    }
}

/// `rates.gramian`: the Gramian rate, with its `γ` and window count.
fn gramian_claim(extra: &TransitionRates, periodic: bool) -> Option<RateClaim> {
    extra.gramian.as_ref().map(|g| RateClaim {
        lower: g.rate.inf(),
        upper: g.rate.sup(),
        constant: bound(g.constant),
        statement: statements::gramian(periodic),
        witness: Some(Witness::Gramian(GramianWitness {
            gamma: g.gamma,
            windows: windows_of(extra, g.window),
        })),
    })
}

/// `rates.contraction`: the one-window contraction rate.
fn contraction_claim(extra: &TransitionRates, periodic: bool) -> Option<RateClaim> {
    extra
        .contraction
        .as_ref()
        .map(|c| contraction_rate_claim("contraction", c, windows_of(extra, c.window), periodic))
}

/// `rates.periodic`: the better of the period-product and the chain claims.
fn periodic_claim(extra: &TransitionRates, periodic: bool) -> Option<RateClaim> {
    extra.best_periodic().map(|best| match best {
        PeriodicClaim::Product(c) => contraction_rate_claim("periodic", c, 1, periodic),
        PeriodicClaim::Chain(c) => RateClaim {
            lower: c.rate.inf(),
            upper: c.rate.sup(),
            constant: bound(c.constant),
            statement: statements::chain("periodic", periodic, c.witness.rhos.len()),
            witness: Some(Witness::Chain(c.witness.clone())),
        },
    })
}

/// `rates.lyapunov`: the rate of the optimiser's Lyapunov metric, over every grid window.
fn lyapunov_claim(
    extra: &TransitionRates,
    optimized: Option<&Optimized>,
    periodic: bool,
) -> Option<RateClaim> {
    optimized
        .and_then(|o| o.lyapunov.rate.as_ref())
        .map(|c| contraction_rate_claim("lyapunov", c, extra.windows, periodic))
}

/// The Floquet estimate (not a claim), if finite.
fn floquet_estimate(extra: &TransitionRates) -> Option<Estimate> {
    extra.floquet.filter(|f| f.is_finite()).map(|f| Estimate {
        estimate: f,
        note: statements::FLOQUET_NOTE.to_string(),
    })
}

/// The settle claims, one per proved `ε`, if settle was asked for.
fn settle_claims(net: &Network, bounds: &BoundSet, settle: &[SettleTime]) -> Vec<SettleClaim> {
    if !bounds.contains(BoundName::Settle) {
        return Vec::new();
    }
    settle
        .iter()
        .enumerate()
        .map(|(i, t)| SettleClaim {
            eps: t.eps,
            time: Bound {
                lower: t.lower,
                upper: t.upper,
            },
            statement: statements::settle(i, net.signals.periodic, t.lower > 0.0),
            witness: SettleWitness {
                substeps: t.substeps,
                below: t.below,
            },
        })
        .collect()
}

/// The keys of the bounds asked for that have no claim (`pe` always has its claims).
fn unproved_bounds(bounds: &BoundSet, rates: &RateClaims, settle: &[SettleClaim]) -> Vec<String> {
    bounds
        .iter()
        .filter(|&b| match b {
            BoundName::Pe => false,
            BoundName::Settle => settle.is_empty(),
            _ => !rates.has(b.key()),
        })
        .map(|b| b.key().to_string())
        .collect()
}

/// What the optimiser ran: solver settings, each run's status, and the `μ₁` program's
/// estimate with its bottleneck windows (untrusted: estimates, not claims).
fn optimizer_report(o: &Optimized) -> OptimizerReport {
    let mut runs = vec![&o.mu1.run];
    runs.extend(&o.lyapunov.runs);
    OptimizerReport {
        solver: "clarabel 0.11".to_string(),
        settings: SolverSettingsRecord {
            max_iter: o.settings.max_iter,
            max_lyapunov_dim: o.settings.max_lyapunov_dim,
            tol_gap_abs: o.settings.tol_gap_abs,
            tol_gap_rel: o.settings.tol_gap_rel,
            tol_feas: o.settings.tol_feas,
            direct_solve_method: Some(o.settings.direct_solve_method.to_string()),
        },
        runs: runs
            .into_iter()
            .map(|r| SolverRunRecord {
                problem: r.problem.clone(),
                status: r.status.clone(),
                iterations: r.iterations,
            })
            .collect(),
        mu1: o.mu1.value.map(|estimate| Mu1Report {
            estimate,
            windows: o.mu1.windows,
            bottlenecks: o
                .mu1
                .bottlenecks
                .iter()
                .map(|b| BottleneckReport {
                    start: b.start,
                    end: b.end,
                    weight: b.weight,
                    weakest_edges: b.weakest.clone(),
                })
                .collect(),
        }),
    }
}

/// The step envelope composed from the settle claims (`bounds::envelope`), up to four times
/// the longest settling time (on a finite horizon, not beyond `t_N − t_0`: no pair of times
/// is further apart); `None` without settle claims.
fn envelope_claim(settle: &[SettleClaim], net: &Network) -> Option<EnvelopeClaim> {
    let levels: Vec<(f64, f64)> = settle.iter().map(|c| (c.eps, c.time.upper)).collect();
    let longest = levels.iter().map(|l| l.1).fold(0.0, f64::max);
    let mut tau_max = 4.0 * longest;
    if !net.signals.periodic {
        tau_max = tau_max.min(net.signals.end.nearest - net.signals.times[0].nearest);
    }
    let points: Vec<EnvelopePoint> = envelope_points(&levels, tau_max)
        .into_iter()
        .map(|(tau, factor, from)| EnvelopePoint { tau, factor, from })
        .collect();
    let steps: Vec<(f64, f64)> = points.iter().map(|p| (p.tau, p.factor)).collect();
    let rate = envelope_rate(&steps).map(|(rate, constant)| EnvelopeRate { rate, constant });
    (!points.is_empty()).then(|| EnvelopeClaim {
        statement: statements::envelope(net.signals.periodic, rate.is_some()),
        points,
        rate,
    })
}

/// Records the verdict on each requirement of `net`'s `[require]` in `cert`, from every
/// claim of `cert` (each is proved): call it again whenever claims are added.
pub fn record_requirements(cert: &mut Certificate, net: &Network) {
    let envelope_rate = cert
        .envelope
        .as_ref()
        .and_then(requirements::envelope_rate_claim);
    let mut rates = requirements::rate_claims(&cert.rates);
    if let Some(e) = &envelope_rate {
        rates.push(("envelope.rate".to_string(), e));
    }
    let settle: Vec<_> = cert.settle.iter().enumerate().collect();
    cert.requirements = requirements::verdicts(&net.require, net.signals.periodic, &rates, &settle);
}

/// A rate claim worth making: a positive proved rate and a finite constant (a rate that
/// underflowed to 0, or an unbounded constant, says nothing and is left out).
fn useful(claim: Option<RateClaim>) -> Option<RateClaim> {
    claim.filter(|c| {
        c.lower > 0.0
            && c.upper.is_finite()
            && c.constant.upper.is_finite()
            && c.constant.lower.is_finite()
    })
}

/// The PE claims of an analysis.
fn pe_claims(pe: &PeBounds) -> PeClaims {
    PeClaims {
        mu1: WitnessedBound {
            lower: pe.mu1.enclosure.inf() + 0.0,
            upper: pe.mu1.enclosure.sup(),
            start: pe.mu1.start,
        },
        mu2: WitnessedBound {
            lower: pe.mu2.enclosure.inf() + 0.0,
            upper: pe.mu2.enclosure.sup(),
            start: pe.mu2.start,
        },
    }
}

/// `target` relative to the folder `base` (both made absolute against the current folder;
/// no symlink resolution, so paths stay as the user sees them).
pub fn relative_path(target: &Path, base: &Path) -> PathBuf {
    let cwd = std::env::current_dir().unwrap_or_default();
    let abs = |p: &Path| {
        normalize(&if p.is_absolute() {
            p.to_path_buf()
        } else {
            cwd.join(p)
        })
    };
    let (t, b) = (abs(target), abs(base));
    let tc: Vec<Component> = t.components().collect();
    let bc: Vec<Component> = b.components().collect();
    let common = tc.iter().zip(&bc).take_while(|(x, y)| x == y).count();
    let mut out = PathBuf::new();
    for _ in common..bc.len() {
        out.push("..");
    }
    for c in &tc[common..] {
        out.push(c.as_os_str());
    }
    out
}
