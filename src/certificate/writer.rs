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
/// not proved in `bounds.unproved`).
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
    let base = out.parent().unwrap_or(Path::new("."));
    let net_dir = net.path.parent().unwrap_or(Path::new("."));
    let roles = ["network", "signals"];
    let inputs = net
        .inputs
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
        .collect();
    let b = |x: inari::Interval| Bound {
        lower: x.inf() + 0.0,
        upper: x.sup(),
    };
    let tree: Vec<String> = analysis
        .coords
        .tree
        .iter()
        .map(|&e| net.graph.edges[e].name.clone())
        .collect();
    let periodic = net.signals.periodic;
    let window_starts = statements::window_starts(periodic);
    let pe = &analysis.pe;
    let mut notes = Vec::new();
    if let Some(silent) = &pe.silent {
        let names: Vec<&str> = silent
            .iter()
            .map(|&a| net.graph.edges[analysis.coords.tree[a]].name.as_str())
            .collect();
        notes.push(statements::silent_note(pe.mu1.start, &names));
    }
    let paper = analysis.rate.as_ref().map(|r| RateClaim {
        lower: r.rate.inf(),
        upper: r.rate.sup(),
        constant: b(r.constant),
        statement: statements::paper(periodic),
        witness: None,
    });
    let paper_best = best.and_then(|pb| {
        let r = pb.analysis.rate.as_ref()?;
        let names: Vec<String> = pb
            .tree
            .iter()
            .map(|&e| net.graph.edges[e].name.clone())
            .collect();
        Some(RateClaim {
            lower: r.rate.inf(),
            upper: r.rate.sup(),
            constant: b(r.constant),
            statement: statements::paper_best(periodic, &names),
            witness: Some(Witness::PaperBest(PaperBestWitness {
                tree: names,
                window: b(pb.window),
                lambda: LambdaClaims {
                    min: b(pb.analysis.lambda_min),
                    max: b(pb.analysis.lambda_max),
                },
                pe: pe_claims(&pb.analysis.pe),
                exhaustive: pb.exhaustive,
                trees_searched: pb.trees_searched,
                windows_searched: pb.windows_searched,
            })),
        })
    });
    // A window claim on the monodromy alternative covers one grid window.
    let windows_of = |w: inari::Interval| {
        if extra.monodromy_window == Some(w) {
            1
        } else {
            extra.windows
        }
    };
    let contraction_claim = |name: &str, c: &ContractionRate, windows: usize| RateClaim {
        lower: c.rate.inf(),
        upper: c.rate.sup(),
        constant: b(c.constant),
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
    };
    let gramian = extra.gramian.as_ref().map(|g| RateClaim {
        lower: g.rate.inf(),
        upper: g.rate.sup(),
        constant: b(g.constant),
        statement: statements::gramian(periodic),
        witness: Some(Witness::Gramian(GramianWitness {
            gamma: g.gamma,
            windows: windows_of(g.window),
        })),
    });
    let windows = extra.windows;
    let contraction = extra
        .contraction
        .as_ref()
        .map(|c| contraction_claim("contraction", c, windows_of(c.window)));
    let periodic = extra.best_periodic().map(|best| match best {
        PeriodicClaim::Product(c) => contraction_claim("periodic", c, 1),
        PeriodicClaim::Chain(c) => RateClaim {
            lower: c.rate.inf(),
            upper: c.rate.sup(),
            constant: b(c.constant),
            statement: statements::chain("periodic", periodic, c.witness.rhos.len()),
            witness: Some(Witness::Chain(c.witness.clone())),
        },
    });
    let lyapunov = optimized
        .and_then(|o| o.lyapunov.rate.as_ref())
        .map(|c| contraction_claim("lyapunov", c, windows));
    let optimizer = optimized.map(|o| {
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
    });
    let floquet = extra.floquet.filter(|f| f.is_finite()).map(|f| Estimate {
        estimate: f,
        note: statements::FLOQUET_NOTE.to_string(),
    });
    let asked =
        |b: BoundName, claim: Option<RateClaim>| useful(claim).filter(|_| bounds.contains(b));
    let rates = RateClaims {
        paper: asked(BoundName::Paper, paper),
        paper_best: asked(BoundName::PaperBest, paper_best),
        gramian: asked(BoundName::Gramian, gramian),
        contraction: asked(BoundName::Contraction, contraction),
        periodic: asked(BoundName::Periodic, periodic),
        lyapunov: asked(BoundName::Lyapunov, lyapunov),
    };
    let floquet = floquet.filter(|_| bounds.contains(BoundName::Periodic));
    let settle: Vec<SettleClaim> = if bounds.contains(BoundName::Settle) {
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
    } else {
        Vec::new()
    };
    let envelope = envelope_claim(&settle, net);
    let unproved = bounds
        .iter()
        .filter(|&b| match b {
            BoundName::Pe => false,
            BoundName::Settle => settle.is_empty(),
            _ => !rates.has(b.key()),
        })
        .map(|b| b.key().to_string())
        .collect();
    let mut cert = Certificate {
        schema: SCHEMA.to_string(),
        tool: format!("pecert {}", env!("CARGO_PKG_VERSION")),
        name: net.name.clone(),
        inputs,
        assumptions: Assumptions {
            gain: b(net.gain.enclosure),
            tree,
            window: b(analysis.window),
            hold: "zoh".to_string(),
            periodic: net.signals.periodic,
            uncertainty: net.signals.uncertainty.map(|d| d.nearest),
            window_starts,
        },
        bounds: Some(BoundsRecord {
            asked: bounds.keys(),
            unproved,
        }),
        lambda: LambdaClaims {
            min: b(analysis.lambda_min),
            max: b(analysis.lambda_max),
        },
        pe: pe_claims(pe),
        rates,
        limit: Limits { floquet },
        settle,
        envelope,
        requirements: Vec::new(),
        optimizer,
        notes,
    };
    record_requirements(&mut cert, net);
    cert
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
