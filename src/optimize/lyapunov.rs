//! The Lyapunov-decrease SDP: the best quadratic metric `P` for the grid-window transitions.
//!
//! In the coordinates `z` of `1⊥` (`δ = [I; −1ᵀ]z`, `‖δ‖² = zᵀG₀z`), for a fixed `ρ`:
//!
//! `min κ` s.t. `P ⪰ G₀`, `κG₀ − P ⪰ 0`, `ρ²P − A_jᵀPA_j ⪰ ερ²G₀` for every window `j`.
//!
//! The smallest feasible `ρ` is found by bisection on `ln ρ` between the largest spectral
//! radius of the `A_j` (no common metric does better) and the Euclidean contraction factor
//! (`P = G₀` is feasible there). The solver's `P` is then re-proved by the interval layer
//! (`ρ²P − AᵀPA ≻ 0`, `c₁G₀ ≺ P ≺ c₂G₀`); only a proved metric becomes a claim.
//!
//! Cost: each solve has `d = m(m+1)/2 + 1` variables (`m = n − 1`) and `J + 2` PSD blocks of
//! size `m`; interior-point work grows like `J·m⁶` for dense blocks, times ~30 bisection steps.

use nalgebra::DMatrix;

use crate::bounds::float::generalized_eigs;
use crate::bounds::transition::ContractionRate;
use crate::rigor::matrix::IMatrix;
use crate::rigor::rates::contraction_rate;
use crate::rigor::transition::{euclidean_metric, prove_sandwich, prove_step};

use super::lmi::{solve, Block, Problem, RunKind, SolverRun, SolverSettings};

/// Result of the Lyapunov SDP: the solver runs, and the proved rate if any.
#[derive(Clone, Debug)]
pub struct LyapunovResult {
    pub runs: Vec<SolverRun>,
    /// Smallest `ρ` the solver found feasible (unproved).
    pub rho_feasible: Option<f64>,
    pub rate: Option<ContractionRate>,
    /// Wall-clock seconds in Clarabel (every solve) and in the proofs of its answer
    /// (informational, for the cost table).
    pub solve_seconds: f64,
    pub prove_seconds: f64,
}

impl LyapunovResult {
    /// Not solved (the `lyapunov` bound was not asked for): no runs, no claim.
    pub fn not_run() -> LyapunovResult {
        LyapunovResult {
            runs: Vec::new(),
            rho_feasible: None,
            rate: None,
            solve_seconds: 0.0,
            prove_seconds: 0.0,
        }
    }
}

/// Basis matrix `E_k` of symmetric `m × m` matrices, `k` over the upper triangle.
fn basis(m: usize) -> Vec<DMatrix<f64>> {
    let mut out = Vec::with_capacity(m * (m + 1) / 2);
    for c in 0..m {
        for r in 0..=c {
            let mut e = DMatrix::zeros(m, m);
            e[(r, c)] = 1.0;
            e[(c, r)] = 1.0;
            out.push(e);
        }
    }
    out
}

fn problem(a: &[DMatrix<f64>], g0: &DMatrix<f64>, rho: f64, eps: f64) -> Problem {
    let m = g0.nrows();
    let es = basis(m);
    let d = es.len();
    let zero = || DMatrix::<f64>::zeros(m, m);
    let mut blocks = Vec::with_capacity(a.len() + 2);
    // P − G₀ ⪰ 0
    blocks.push(Block {
        f0: -g0.clone(),
        f: es.iter().map(|e| Some(e.clone())).chain([None]).collect(),
    });
    // κG₀ − P ⪰ 0
    blocks.push(Block {
        f0: zero(),
        f: es
            .iter()
            .map(|e| Some(-e.clone()))
            .chain([Some(g0.clone())])
            .collect(),
    });
    for aj in a {
        blocks.push(Block {
            f0: -g0 * (eps * rho * rho),
            f: es
                .iter()
                .map(|e| Some(e * (rho * rho) - aj.transpose() * e * aj))
                .chain([None])
                .collect(),
        });
    }
    let mut c = vec![0.0; d + 1];
    c[d] = 1.0;
    Problem {
        c,
        rows: vec![],
        blocks,
    }
}

fn metric_from(x: &[f64], m: usize) -> DMatrix<f64> {
    let es = basis(m);
    let mut p = DMatrix::zeros(m, m);
    for (xi, e) in x.iter().zip(&es) {
        p += e * *xi;
    }
    p
}

/// Solves the Lyapunov SDP for the window maps `a` (enclosures on `1⊥`) of length `window`.
/// `euclidean` is the proved `P = G₀` contraction, the fallback and the bisection's top.
pub fn lyapunov_sdp(
    a: &[IMatrix],
    window: inari::Interval,
    waits: u32,
    euclidean: Option<&ContractionRate>,
    settings: &SolverSettings,
) -> LyapunovResult {
    let mut runs = Vec::new();
    let Some(first) = a.first() else {
        return LyapunovResult {
            runs,
            rho_feasible: None,
            rate: None,
            solve_seconds: 0.0,
            prove_seconds: 0.0,
        };
    };
    let m = first.rows();
    if m > settings.max_lyapunov_dim {
        runs.push(SolverRun {
            problem: "lyapunov".to_string(),
            status: format!(
                "Skipped: metric dimension {m} > {} (cost grows like p⁶; --limit \
                 lyapunov_dim={m} raises it)",
                settings.max_lyapunov_dim
            ),
            kind: RunKind::Skipped,
            iterations: 0,
        });
        // Nothing was solved: no Lyapunov claim (the Euclidean contraction stands on its own).
        return LyapunovResult {
            runs,
            rho_feasible: None,
            rate: None,
            solve_seconds: 0.0,
            prove_seconds: 0.0,
        };
    }
    let g0i = euclidean_metric(m + 1);
    let g0 = g0i.mid();
    let af: Vec<DMatrix<f64>> = a.iter().map(|x| x.mid()).collect();
    // The bisection's lower end: the largest spectral radius (no common metric does better).
    // A window whose spectral radius the float Schur iteration cannot compute (or radii all
    // zero) leaves the lower end at `e⁻⁵⁰·ρ_hi` instead (the bisection still closes in to
    // 10⁻³ relative).
    let radii: Vec<Option<f64>> = af
        .iter()
        .map(crate::bounds::float::spectral_radius)
        .collect();
    let hi0 = euclidean.map_or(0.999_999, |e| e.rho);
    let largest = radii.iter().flatten().copied().fold(0.0, f64::max);
    let spectral = if radii.iter().all(Option::is_some) && largest > 0.0 {
        largest
    } else {
        hi0 * (-50f64).exp()
    };
    if !(spectral < hi0) {
        runs.push(SolverRun {
            problem: "lyapunov".to_string(),
            status: format!(
                "Skipped: the largest spectral radius of the window transitions ({spectral:.6e}) \
                 is not below the contraction factor {hi0:.6e}: no common metric can do better"
            ),
            kind: RunKind::Skipped,
            iterations: 0,
        });
        return LyapunovResult {
            runs,
            rho_feasible: None,
            rate: None,
            solve_seconds: 0.0,
            prove_seconds: 0.0,
        };
    }
    let eps = 1e-7;
    let kappa_max = 1e8;
    let mut solve_seconds = 0.0;
    let mut feasible = |rho: f64, runs: &mut Vec<SolverRun>| -> Option<Vec<f64>> {
        let clock = std::time::Instant::now();
        let out = solve(
            &problem(&af, &g0, rho, eps),
            settings,
            &format!("lyapunov ρ = {rho:.6e}"),
        );
        solve_seconds += clock.elapsed().as_secs_f64();
        runs.push(out.run.clone());
        out.x.filter(|x| x[x.len() - 1] <= kappa_max)
    };
    // Bisection on ln ρ: lo infeasible (or the spectral bound), hi feasible.
    let (mut lo, mut hi) = (spectral.ln(), hi0.ln());
    let mut best = feasible(hi0, &mut runs).map(|x| (hi0, x));
    for _ in 0..30 {
        if hi - lo < 1e-3 * hi.abs() {
            break;
        }
        let mid = 0.5 * (lo + hi);
        match feasible(mid.exp(), &mut runs) {
            Some(x) => {
                hi = mid;
                best = Some((mid.exp(), x));
            }
            None => lo = mid,
        }
    }
    let Some((rho_f, x)) = best else {
        return LyapunovResult {
            runs,
            rho_feasible: None,
            rate: None,
            solve_seconds,
            prove_seconds: 0.0,
        };
    };
    let clock = std::time::Instant::now();
    // Prove: P from the solver, c₁/c₂ from its generalised eigenvalues, ρ backing off.
    let p = metric_from(&x[..x.len() - 1], m);
    let p = (&p + p.transpose()) * 0.5;
    let Some(ge) = generalized_eigs(&p, &g0) else {
        return LyapunovResult {
            runs,
            rho_feasible: Some(rho_f),
            rate: euclidean.cloned(),
            solve_seconds,
            prove_seconds: clock.elapsed().as_secs_f64(),
        };
    };
    let (c1, c2) = (ge[0] * (1.0 - 1e-9), ge[ge.len() - 1] * (1.0 + 1e-9));
    let pi = IMatrix::from_f64(&p);
    let mut rate = None;
    if c1 > 0.0 && prove_sandwich(&pi, &g0i, c1, c2) {
        let est = af
            .iter()
            .map(|aj| {
                generalized_eigs(&(aj.transpose() * &p * aj), &p)
                    .and_then(|e| e.last().copied())
                    .unwrap_or(1.0)
            })
            .fold(0.0, f64::max)
            .sqrt();
        let mut f = 1e-12;
        for _ in 0..20 {
            let rho = est * (1.0 + f);
            if rho >= 1.0 {
                break;
            }
            if a.iter().all(|aj| prove_step(aj, &pi, rho)) {
                let (r, c) = contraction_rate(rho, c1, c2, window, waits);
                rate = Some(ContractionRate {
                    rho,
                    metric: Some(p.clone()),
                    c1,
                    c2,
                    window,
                    rate: r,
                    constant: c,
                });
                break;
            }
            f *= 4.0;
        }
    }
    // Never worse than the Euclidean metric, which is a feasible point of the same problem.
    if let Some(e) = euclidean {
        if rate.as_ref().is_none_or(|r| r.rate.inf() < e.rate.inf()) {
            rate = Some(e.clone());
        }
    }
    LyapunovResult {
        runs,
        rho_feasible: Some(rho_f),
        rate,
        solve_seconds,
        prove_seconds: clock.elapsed().as_secs_f64(),
    }
}
