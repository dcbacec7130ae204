//! Rates from window transitions: Euclidean contraction on a grid (`P = I`), the periodic
//! rate with a Stein-equation metric, and the Floquet limit (an estimate).
//!
//! Floats propose `ρ`, `P`, `c₁`, `c₂`; [`crate::rigor::transition`] proves them.

use inari::Interval;
use nalgebra::DMatrix;

use crate::model::Network;
use crate::rigor::matrix::IMatrix;
use crate::rigor::rates::contraction_rate;
use crate::rigor::rates::gramian_rate as gramian_rate_formula;
use crate::rigor::transition::{
    euclidean_metric, on_disagreement, prove_gramian, prove_sandwich, prove_step, tree_incidence,
    window_transition, Grid,
};

use super::chain::chain_outcome;
use super::float::{generalized_eigs, stein};
use super::PaperAnalysis;
use crate::rigor::chain::ChainWitness;
use crate::rigor::window::CumulativeIntegrals;

/// A proved contraction `‖A_j z‖_P ≤ ρ ‖z‖_P` for every grid window, with `c₁G₀ ⪯ P ⪯ c₂G₀`.
#[derive(Clone, Debug)]
pub struct ContractionRate {
    pub rho: f64,
    /// `P` in the coordinates `z` of `1⊥` (`None`: `P = G₀`, the Euclidean norm).
    pub metric: Option<DMatrix<f64>>,
    pub c1: f64,
    pub c2: f64,
    pub window: Interval,
    /// `r = −ln ρ / T` (enclosed).
    pub rate: Interval,
    /// `C = √(c₂/c₁) / ρ²` (enclosed).
    pub constant: Interval,
}

/// The paper's Lyapunov argument with the exact window gramian: `γ` proved for every grid
/// window (see [`crate::rigor::transition::prove_gramian`]), `q = λ_min(Λ)·γ`.
#[derive(Clone, Debug)]
pub struct GramianRate {
    pub gamma: f64,
    pub q: Interval,
    pub window: Interval,
    pub rate: Interval,
    pub constant: Interval,
}

/// All transition-based results for one network and window.
#[derive(Clone, Debug, Default)]
pub struct TransitionRates {
    /// Grid windows covered.
    pub windows: usize,
    pub gramian: Option<GramianRate>,
    pub contraction: Option<ContractionRate>,
    /// Periodic rate from one product (the monodromy) and a Stein metric.
    pub periodic: Option<ContractionRate>,
    /// Periodic rate from a chain of pieces with their own metrics (past the precision floor).
    pub chain: Option<ChainRate>,
    /// Floquet rate estimate (periodic signals).
    pub floquet: Option<f64>,
}

/// A proved periodic chain (see [`crate::rigor::chain`]).
#[derive(Clone, Debug)]
pub struct ChainRate {
    pub witness: ChainWitness,
    pub rate: Interval,
    pub constant: Interval,
}

/// The periodic claim pecert makes: whichever of the single-product and chain proofs gives
/// the larger rate.
pub enum PeriodicClaim<'a> {
    Product(&'a ContractionRate),
    Chain(&'a ChainRate),
}

impl PeriodicClaim<'_> {
    pub fn rate(&self) -> Interval {
        match self {
            PeriodicClaim::Product(c) => c.rate,
            PeriodicClaim::Chain(c) => c.rate,
        }
    }
    pub fn constant(&self) -> Interval {
        match self {
            PeriodicClaim::Product(c) => c.constant,
            PeriodicClaim::Chain(c) => c.constant,
        }
    }
}

impl TransitionRates {
    /// The better proved periodic rate, if any.
    pub fn best_periodic(&self) -> Option<PeriodicClaim<'_>> {
        match (&self.periodic, &self.chain) {
            (Some(p), Some(c)) if c.rate.inf() > p.rate.inf() => Some(PeriodicClaim::Chain(c)),
            (Some(p), _) => Some(PeriodicClaim::Product(p)),
            (None, Some(c)) => Some(PeriodicClaim::Chain(c)),
            (None, None) => None,
        }
    }
}

/// Fraction of the Floquet rate given up for a well-conditioned metric (0.5 %).
pub const PERIODIC_ETA: f64 = 5e-3;

/// Computes and proves the transition-based rates. For periodic signals the grid window is
/// the period (the monodromy); otherwise the certify window on the grid `t_0 + jT`.
pub fn transition_rates(
    net: &Network,
    cum: &CumulativeIntegrals,
    paper: &PaperAnalysis,
) -> TransitionRates {
    let w = cum.period.unwrap_or(paper.window);
    let (grid, phi) = grid_transitions(net, cum, w);
    if phi.is_empty() {
        return TransitionRates::default();
    }
    let gramian = gramian_rate(net, paper, &phi, w, grid.waits);
    let a: Vec<IMatrix> = phi.iter().map(on_disagreement).collect();
    let contraction = euclidean_contraction(&a, w, grid.waits);
    let (periodic, floquet) = match cum.period {
        Some(tau) => (
            periodic_rate(&a[0], tau, PERIODIC_ETA),
            Some(floquet_estimate(&a[0], tau)),
        ),
        None => (None, None),
    };
    let outcome = chain_outcome(net, cum);
    // The chain's renormalised product estimates the Floquet rate where the float monodromy
    // cannot (its smallest directions drown in rounding at high gain).
    let floquet = outcome.floquet_estimate.or(floquet);
    let chain = outcome.proved.map(|(witness, rate, constant)| ChainRate {
        witness,
        rate,
        constant,
    });
    TransitionRates {
        windows: grid.starts.len(),
        gramian,
        contraction,
        periodic,
        chain,
        floquet,
    }
}

/// The window transitions on the grid (node coordinates).
pub fn grid_transitions(
    net: &Network,
    cum: &CumulativeIntegrals,
    window: Interval,
) -> (Grid, Vec<IMatrix>) {
    let grid = Grid::new(cum, window);
    let phi = grid
        .starts
        .iter()
        .map(|&g| window_transition(&net.graph, cum, net.gain.enclosure, g, window))
        .collect();
    (grid, phi)
}

/// The exact-gramian rate: the largest `γ` with `‖δ₀‖² − ‖Φ_jδ₀‖² ≥ γ‖x_T₀‖²` for every
/// grid window (float generalised eigenvalue of `(L_e − BᵀB, L_e²)`, `B = Φ_j D_T`), proved.
pub fn gramian_rate(
    net: &Network,
    paper: &PaperAnalysis,
    phi: &[IMatrix],
    window: Interval,
    waits: u32,
) -> Option<GramianRate> {
    let coords = &paper.coords;
    let dt = tree_incidence(&net.graph, coords).mid();
    let p = coords.p();
    let le = DMatrix::from_fn(p, p, |a, b| coords.le[a][b] as f64);
    let le2 = &le * &le;
    let est = phi
        .iter()
        .map(|f| {
            let b = f.mid() * &dt;
            generalized_min(&(&le - b.transpose() * &b), &le2)
        })
        .fold(f64::INFINITY, f64::min);
    if !(est > 0.0) {
        return None;
    }
    let mut delta = 1e-12;
    let gamma = loop {
        let g = est * (1.0 - delta);
        if g > 0.0 && phi.iter().all(|f| prove_gramian(&net.graph, coords, f, g)) {
            break g;
        }
        delta *= 4.0;
        if delta >= 1.0 {
            return None;
        }
    };
    let (q, rate, constant) =
        gramian_rate_formula(gamma, paper.lambda_min, paper.lambda_max, window, waits);
    (!rate.is_empty()).then_some(GramianRate {
        gamma,
        q,
        window,
        rate,
        constant,
    })
}

/// Euclidean contraction (`P = I`) over the grid windows, proved.
pub fn euclidean_contraction(
    a: &[IMatrix],
    window: Interval,
    waits: u32,
) -> Option<ContractionRate> {
    let n1 = a.first()?.rows();
    let g0 = euclidean_metric(n1 + 1);
    let g0f = g0.mid();
    let est = a
        .iter()
        .map(|aj| generalized_max(&(aj.mid().transpose() * &g0f * aj.mid()), &g0f).sqrt())
        .fold(0.0, f64::max);
    let rho = prove_rho(est, |rho| a.iter().all(|aj| prove_step(aj, &g0, rho)))?;
    let (rate, constant) = contraction_rate(rho, 1.0, 1.0, window, waits);
    Some(ContractionRate {
        rho,
        metric: None,
        c1: 1.0,
        c2: 1.0,
        window,
        rate,
        constant,
    })
}

/// The Floquet rate `−ln ρ(M_τ|₁⊥)/τ` in floating point (an estimate, not a bound), from the
/// monodromy on `1⊥` (see [`on_disagreement`]).
pub fn floquet_estimate(a: &IMatrix, period: Interval) -> f64 {
    let rho = super::float::spectral_radius(&a.mid());
    -rho.ln() / period.mid()
}

/// Periodic rate: a metric `P` from the Stein equation `AᵀPA − ρ′²P = −G₀` for the monodromy
/// on `1⊥`, with `ρ′ = ρ(A)^{1−η}` so the rate is within a fraction `η` of the Floquet rate;
/// `AᵀPA ⪯ ρ²P` and `c₁G₀ ⪯ P ⪯ c₂G₀` are then proved.
pub fn periodic_rate(a: &IMatrix, period: Interval, eta: f64) -> Option<ContractionRate> {
    let am = a.mid();
    let n1 = am.nrows();
    let spectral = super::float::spectral_radius(&am);
    if !(spectral > 0.0 && spectral < 1.0) {
        return None;
    }
    let g0 = euclidean_metric(n1 + 1);
    let g0f = g0.mid();
    let rho_target = spectral.powf(1.0 - eta);
    let p = stein(&(am.clone() / rho_target), &g0f)?;
    // Normalise so that c₁ ≈ 1.
    let lo = generalized_min(&p, &g0f);
    if !(lo > 0.0) {
        return None;
    }
    let p = p / lo;
    let c2 = generalized_max(&p, &g0f);
    let pi = IMatrix::from_f64(&p);
    let (c1, c2) = (1.0 - 1e-6, c2 * (1.0 + 1e-6));
    if !prove_sandwich(&pi, &g0, c1, c2) {
        return None;
    }
    let est = generalized_max(&(am.transpose() * &p * &am), &p).sqrt();
    let rho = prove_rho(est, |rho| prove_step(a, &pi, rho))?;
    let (rate, constant) = contraction_rate(rho, c1, c2, period, 2);
    Some(ContractionRate {
        rho,
        metric: Some(p),
        c1,
        c2,
        window: period,
        rate,
        constant,
    })
}

/// Smallest proved `ρ` among `est·(1 + 4^j·10⁻¹²)`; `None` when even `ρ ≥ 1` fails.
fn prove_rho(est: f64, proves: impl Fn(f64) -> bool) -> Option<f64> {
    let mut f = 1e-12;
    for _ in 0..20 {
        let rho = est * (1.0 + f);
        if rho >= 1.0 {
            return None;
        }
        if rho > 0.0 && proves(rho) {
            return Some(rho);
        }
        f *= 4.0;
    }
    None
}

fn generalized_max(x: &DMatrix<f64>, g: &DMatrix<f64>) -> f64 {
    generalized_eigs(x, g)
        .and_then(|e| e.last().copied())
        .unwrap_or(f64::NAN)
}

fn generalized_min(x: &DMatrix<f64>, g: &DMatrix<f64>) -> f64 {
    generalized_eigs(x, g)
        .and_then(|e| e.first().copied())
        .unwrap_or(f64::NAN)
}
