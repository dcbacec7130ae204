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
    let Some(first) = a.first() else {
        return LyapunovResult::of_runs(Vec::new());
    };
    let m = first.rows();
    if m > settings.max_lyapunov_dim {
        // Nothing is solved: no Lyapunov claim (the Euclidean contraction stands on its own).
        return LyapunovResult::skipped(format!(
            "Skipped: metric dimension {m} > {} (cost grows like p⁶; --limit \
             lyapunov_dim={m} raises it)",
            settings.max_lyapunov_dim
        ));
    }
    let g0i = euclidean_metric(m + 1);
    let g0 = g0i.mid();
    let af: Vec<DMatrix<f64>> = a.iter().map(|x| x.mid()).collect();
    let hi0 = euclidean.map_or(0.999_999, |e| e.rho);
    let spectral = spectral_floor(&af, hi0);
    if !(spectral < hi0) {
        return LyapunovResult::skipped(format!(
            "Skipped: the largest spectral radius of the window transitions ({spectral:.6e}) \
             is not below the contraction factor {hi0:.6e}: no common metric can do better"
        ));
    }
    let (best, runs, solve_seconds) = bisect(&af, &g0, spectral, hi0, settings);
    let Some((rho_f, x)) = best else {
        return LyapunovResult {
            solve_seconds,
            ..LyapunovResult::of_runs(runs)
        };
    };
    let clock = std::time::Instant::now();
    let proved = prove_metric(a, &af, &g0i, &x[..x.len() - 1], window, waits);
    // Never worse than the Euclidean metric, which is a feasible point of the same problem.
    let rate = match (proved, euclidean) {
        (Some(r), Some(e)) if r.rate.inf() < e.rate.inf() => Some(e.clone()),
        (None, e) => e.cloned(),
        (r, _) => r,
    };
    LyapunovResult {
        runs,
        rho_feasible: Some(rho_f),
        rate,
        solve_seconds,
        prove_seconds: clock.elapsed().as_secs_f64(),
    }
}

impl LyapunovResult {
    /// No metric: only the solver runs made (none proposed anything).
    fn of_runs(runs: Vec<SolverRun>) -> LyapunovResult {
        LyapunovResult {
            runs,
            rho_feasible: None,
            rate: None,
            solve_seconds: 0.0,
            prove_seconds: 0.0,
        }
    }

    /// The SDP not run, with the reason as its status.
    fn skipped(status: String) -> LyapunovResult {
        LyapunovResult::of_runs(vec![SolverRun {
            problem: "lyapunov".to_string(),
            status,
            kind: RunKind::Skipped,
            iterations: 0,
        }])
    }
}

/// The bisection's lower end: the largest spectral radius of the windows (no common metric
/// does better). A window whose spectral radius the float Schur iteration cannot compute (or
/// radii all zero) leaves it at `e⁻⁵⁰·ρ_hi` instead (the bisection still closes in to 10⁻³
/// relative).
fn spectral_floor(af: &[DMatrix<f64>], hi0: f64) -> f64 {
    let radii: Vec<Option<f64>> = af
        .iter()
        .map(crate::bounds::float::spectral_radius)
        .collect();
    let largest = radii.iter().flatten().copied().fold(0.0, f64::max);
    if radii.iter().all(Option::is_some) && largest > 0.0 {
        largest
    } else {
        hi0 * (-50f64).exp()
    }
}

/// A feasible point of the SDP: `ρ` and the solver's variables (the metric's entries, then
/// its condition bound).
type Feasible = (f64, Vec<f64>);

/// Bisection on `ln ρ` between `spectral` (infeasible, or the spectral bound) and `hi0`
/// (tried first) for the smallest `ρ` the solver finds a metric for (condition ≤ 10⁸), to
/// 10⁻³ relative in `ln ρ`, at most 30 solves after the first: the best `(ρ, x)`, the runs
/// and the solver's time.
fn bisect(
    af: &[DMatrix<f64>],
    g0: &DMatrix<f64>,
    spectral: f64,
    hi0: f64,
    settings: &SolverSettings,
) -> (Option<Feasible>, Vec<SolverRun>, f64) {
    let eps = 1e-7;
    let kappa_max = 1e8;
    let mut runs = Vec::new();
    let mut solve_seconds = 0.0;
    let mut feasible = |rho: f64, runs: &mut Vec<SolverRun>| -> Option<Vec<f64>> {
        let clock = std::time::Instant::now();
        let out = solve(
            &problem(af, g0, rho, eps),
            settings,
            &format!("lyapunov ρ = {rho:.6e}"),
        );
        solve_seconds += clock.elapsed().as_secs_f64();
        runs.push(out.run.clone());
        out.x.filter(|x| x[x.len() - 1] <= kappa_max)
    };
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
    (best, runs, solve_seconds)
}

/// Proves the solver's metric: `P` from its variables `x` (symmetrised), `c₁, c₂` from the
/// generalised eigenvalues of `(P, G₀)` backed off by 10⁻⁹ and proved by the sandwich
/// `c₁G₀ ≺ P ≺ c₂G₀`, then the smallest `ρ` (the float estimate raised by 10⁻¹², ×4 each
/// time, 20 tries) with `ρ²P − AᵀPA ≻ 0` proved for every window.
fn prove_metric(
    a: &[IMatrix],
    af: &[DMatrix<f64>],
    g0i: &IMatrix,
    x: &[f64],
    window: inari::Interval,
    waits: u32,
) -> Option<ContractionRate> {
    let m = af[0].nrows();
    let g0 = g0i.mid();
    let p = metric_from(x, m);
    let p = (&p + p.transpose()) * 0.5;
    let ge = generalized_eigs(&p, &g0)?;
    let (c1, c2) = (ge[0] * (1.0 - 1e-9), ge[ge.len() - 1] * (1.0 + 1e-9));
    let pi = IMatrix::from_f64(&p);
    if !(c1 > 0.0 && prove_sandwich(&pi, g0i, c1, c2)) {
        return None;
    }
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
            return Some(ContractionRate {
                rho,
                metric: Some(p.clone()),
                c1,
                c2,
                window,
                rate: r,
                constant: c,
            });
        }
        f *= 4.0;
    }
    None
}
