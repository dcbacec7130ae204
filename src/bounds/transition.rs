//! Rates from window transitions: Euclidean contraction on a grid (`P = I`), the periodic
//! rate with a Stein-equation metric, and the Floquet limit (an estimate).
//!
//! Floats propose `ρ`, `P`, `c₁`, `c₂`; [`crate::rigor::transition`] proves them.

use inari::Interval;
use nalgebra::DMatrix;

use crate::model::Network;
use crate::rigor::band::{centred_window_transition, has_band, CentredTransition};
use crate::rigor::matrix::IMatrix;
use crate::rigor::rates::contraction_rate;
use crate::rigor::rates::gramian_rate as gramian_rate_formula;
use crate::rigor::transition::{
    euclidean_metric, on_disagreement, prove_gramian, prove_gramian_centred, prove_sandwich,
    prove_step_centred, tree_incidence, window_transition_with, Congruence, Grid, HeldFactors,
};

use super::chain::chain_outcome;
use super::float::{generalized_eigs, stein};
use super::PaperAnalysis;
use crate::certificate::format::ChainWitness;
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
    /// The period `τ` when the window claims' grid is the certify window `T` with `τ = qT`
    /// (`q ≥ 2`): a gramian or contraction claim whose window is `τ` is then the monodromy
    /// alternative (one grid window), proposed too and kept when its rate is larger.
    pub monodromy_window: Option<Interval>,
    pub gramian: Option<GramianRate>,
    pub contraction: Option<ContractionRate>,
    /// Periodic rate from one product (the monodromy) and a Stein metric.
    pub periodic: Option<ContractionRate>,
    /// Periodic rate from a chain of pieces with their own metrics (past the precision floor).
    pub chain: Option<ChainRate>,
    /// Floquet rate estimate (periodic signals).
    pub floquet: Option<f64>,
    /// Why each transition rate that applies was not proved, in words with the numbers that
    /// decided it (floating-point estimates, labelled so): `(claim, reason)`.
    pub unproved: Vec<(&'static str, String)>,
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

/// The fractions `η` of the Floquet rate tried for the Stein metric of a band's monodromy.
const BAND_ETAS: [f64; 4] = [PERIODIC_ETA, 0.05, 0.2, 0.5];

/// Computes and proves the transition-based rates. The window claims use the certify window
/// `T` on the grid `t_0 + jT` — for periodic signals when the period is an exact multiple
/// `τ = qT` (the `q` windows of one period), else the period itself (the monodromy)
/// ([`Grid::for_claims`]); the periodic claims use the monodromy.
///
/// `cache`: the held factors of every segment ([`HeldFactors::new`], or none), shared by the
/// grid windows, the monodromy, the chain and the settling times.
pub fn transition_rates(
    net: &Network,
    cum: &CumulativeIntegrals,
    paper: &PaperAnalysis,
    cache: &HeldFactors,
) -> TransitionRates {
    let (grid, phi) = grid_transitions(net, cum, paper.window, cache);
    if phi.is_empty() {
        return TransitionRates::default();
    }
    let w = grid.window;
    let mut gramian = gramian_rate(net, paper, &phi, w, grid.waits);
    let a: Vec<IMatrix> = phi.iter().map(on_disagreement).collect();
    let mut contraction = euclidean_contraction(&a, w, grid.waits);
    // The monodromy: the claims' grid window itself, or one period from t_0 — then also an
    // alternative for the window claims (the better rate is claimed; the witness's window
    // count tells the checker which grid).
    let monodromy_window = cum
        .period
        .filter(|&tau| !(tau == w && grid.starts.len() == 1));
    let phi_mono = monodromy_window.map(|tau| {
        window_transition_with(
            &net.graph,
            cum,
            net.gain.enclosure,
            cum.times[0],
            tau,
            cache,
        )
    });
    let monodromy = match (&phi_mono, cum.period) {
        (Some(p), _) => Some(on_disagreement(p)),
        (None, Some(_)) => Some(a[0].clone()),
        (None, None) => None,
    };
    if let (Some(tau), Some(pm), Some(am)) = (monodromy_window, &phi_mono, &monodromy) {
        let g = gramian_rate(net, paper, std::slice::from_ref(pm), tau, 2);
        gramian = better(gramian, g, |r| r.rate.inf());
        let c = euclidean_contraction(std::slice::from_ref(am), tau, 2);
        contraction = better(contraction, c, |r| r.rate.inf());
    }
    let (mut periodic, mut floquet) = match (cum.period, &monodromy) {
        (Some(tau), Some(m)) => (
            periodic_rate(m, tau, PERIODIC_ETA),
            Some(floquet_estimate(m, tau)),
        ),
        _ => (None, None),
    };
    // A band: the centred form keeps the contraction that entrywise enclosures lose; the
    // better of the two proofs is claimed (the checker tries both).
    if has_band(cum) {
        let alt = Proposed {
            gramian,
            contraction,
            periodic,
            floquet,
        };
        Proposed {
            gramian,
            contraction,
            periodic,
            floquet,
        } = centred_alternatives(net, cum, paper, &grid, alt);
    }
    let outcome = chain_outcome(net, cum, cache);
    // The chain's renormalised product estimates the Floquet rate where the float monodromy
    // cannot (its smallest directions drown in rounding at high gain).
    let floquet = outcome.floquet_estimate.or(floquet);
    let chain = outcome.proved.map(|(witness, rate, constant)| ChainRate {
        witness,
        rate,
        constant,
    });
    // No uniform rate exceeds the true Floquet rate, so an estimate below a proved rate (or
    // not positive) is float noise, not an estimate: it is left out rather than printed.
    let proved = [&contraction, &periodic]
        .into_iter()
        .flatten()
        .map(|c| c.rate.inf())
        .chain(chain.as_ref().map(|c| c.rate.inf()))
        .fold(0.0, f64::max);
    let floquet = floquet.filter(|&f| f.is_finite() && f > 0.0 && f >= proved * (1.0 - 1e-6));
    let mut rates = TransitionRates {
        windows: grid.starts.len(),
        monodromy_window,
        gramian,
        contraction,
        periodic,
        chain,
        floquet,
        unproved: Vec::new(),
    };
    rates.unproved = unproved_reasons(net, paper, &phi, &a, monodromy.as_ref(), &rates);
    rates
}

/// The rates proposed (and proved) so far, improved in turn by each alternative proof.
struct Proposed {
    gramian: Option<GramianRate>,
    contraction: Option<ContractionRate>,
    periodic: Option<ContractionRate>,
    floquet: Option<f64>,
}

/// With a band: the centred form of every grid window and of the monodromy (rigor::band),
/// each claim keeping the better of its entrywise and centred proofs.
fn centred_alternatives(
    net: &Network,
    cum: &CumulativeIntegrals,
    paper: &PaperAnalysis,
    grid: &Grid,
    p: Proposed,
) -> Proposed {
    let Proposed {
        mut gramian,
        mut contraction,
        mut periodic,
        mut floquet,
    } = p;
    let w = grid.window;
    let ct: Vec<CentredTransition> = grid
        .starts
        .iter()
        .map(|&g| centred_window_transition(&net.graph, cum, net.gain.enclosure, g, w))
        .collect();
    let g = gramian_rate_centred(net, paper, &ct, w, grid.waits);
    gramian = better(gramian, g, |r| r.rate.inf());
    let c = euclidean_contraction_centred(&ct, w, grid.waits);
    contraction = better(contraction, c, |r| r.rate.inf());
    if let Some(tau) = cum.period {
        let mono = if grid.window == tau && grid.starts.len() == 1 {
            ct[0].clone()
        } else {
            centred_window_transition(&net.graph, cum, net.gain.enclosure, cum.times[0], tau)
        };
        // The band's perturbation costs √(c₂/c₁)·ε in a metric: better-conditioned
        // metrics (larger η, down to G₀ itself) can win.
        for eta in BAND_ETAS {
            let p = periodic_rate_centred(&mono, tau, eta);
            periodic = better(periodic, p, |r| r.rate.inf());
        }
        let euclid = euclidean_contraction_centred(std::slice::from_ref(&mono), tau, 2);
        periodic = better(periodic, euclid, |r| r.rate.inf());
        // The centre's monodromy estimates the Floquet rate of the centre signal.
        floquet = Some(floquet_estimate(&on_disagreement(&mono.centre), tau));
    }
    Proposed {
        gramian,
        contraction,
        periodic,
        floquet,
    }
}

/// Why each transition rate that applies was not proved (float estimates, labelled so).
fn unproved_reasons(
    net: &Network,
    paper: &PaperAnalysis,
    phi: &[IMatrix],
    a: &[IMatrix],
    monodromy: Option<&IMatrix>,
    r: &TransitionRates,
) -> Vec<(&'static str, String)> {
    let mut unproved = Vec::new();
    if r.gramian.is_none() {
        unproved.push(("gramian", gramian_unproved(net, paper, phi)));
    }
    if r.contraction.is_none() {
        unproved.push(("contraction", contraction_unproved(a)));
    }
    if let (Some(m), None, None) = (monodromy, &r.periodic, &r.chain) {
        unproved.push(("periodic", periodic_unproved(m)));
    }
    unproved
}

/// The float Euclidean norm on `1⊥` of a window map `a` (coordinates of [`on_disagreement`]).
fn euclidean_norm_estimate(a: &IMatrix) -> f64 {
    let am = a.mid();
    let g0 = euclidean_metric(am.nrows() + 1).mid();
    generalized_max(&(am.transpose() * &g0 * &am), &g0).sqrt()
}

/// Why `rates.contraction` was not proved: the worst grid window's float factor, and whether
/// it fails to contract at all or its enclosure is too wide for the margin.
fn contraction_unproved(a: &[IMatrix]) -> String {
    let Some((j, est)) = a
        .iter()
        .map(euclidean_norm_estimate)
        .enumerate()
        .max_by(|x, y| x.1.total_cmp(&y.1))
    else {
        return "no grid window".to_string();
    };
    if !(est < 1.0 - 1e-12) {
        format!(
            "grid window {j} does not contract δ in the Euclidean norm (‖A_{j}‖₂ ≈ {est:.6} in \
             floating point): nothing to prove"
        )
    } else {
        let w = a[j].max_width();
        let why = if !w.is_finite() {
            "its enclosure is not finite (the held factors overflow at this gain)".to_string()
        } else if w >= est {
            format!(
                "its enclosure is {w:.1e} wide (largest entry), wider than the contraction it \
                 should resolve: the precision floor (the periodic chain goes past it)"
            )
        } else {
            format!(
                "its enclosure is {w:.1e} wide (largest entry) against a margin 1 − ρ² ≈ {:.1e}",
                1.0 - est * est
            )
        };
        format!(
            "ρ²G₀ − AᵀG₀A ≻ 0 was not proved for any ρ < 1 in grid window {j}, which contracts \
             δ by ≈ {est:.3e} (floating point): {why}"
        )
    }
}

/// `w` as a width in words: its value, or "not finite".
fn width_words(w: f64) -> String {
    if w.is_finite() {
        format!("{w:.1e} wide")
    } else {
        "not finite (the held factors overflow at this gain)".to_string()
    }
}

/// Why `rates.periodic` was not proved (neither the single-metric nor the chain proof).
fn periodic_unproved(a: &IMatrix) -> String {
    match super::float::spectral_radius(&a.mid()) {
        None => "the monodromy's spectral radius could not be computed in floating point \
                 (enclosure not finite, or the Schur iteration did not converge)"
            .to_string(),
        Some(s) if !(s < 1.0) => {
            format!("the monodromy does not contract (spectral radius ≈ {s:.6} in floating point)")
        }
        Some(s) => format!(
            "the monodromy contracts (spectral radius ≈ {s:.3e} in floating point), but \
             AᵀPA ≺ ρ²P was not proved for its Stein metric (enclosure {}), nor any periodic \
             chain of pieces",
            width_words(a.max_width())
        ),
    }
}

/// Why `rates.gramian` was not proved: the float `γ` of the worst grid window.
fn gramian_unproved(net: &Network, paper: &PaperAnalysis, phi: &[IMatrix]) -> String {
    let (dt, le, le2) = gramian_floats(net, paper);
    let worst = phi
        .iter()
        .map(|f| {
            let b = f.mid() * &dt;
            generalized_min(&(&le - b.transpose() * &b), &le2)
        })
        .enumerate()
        .min_by(|x, y| x.1.total_cmp(&y.1));
    match worst {
        Some((j, g)) if !(g > 0.0) => format!(
            "grid window {j} does not decrease ‖δ‖² in every direction (largest γ ≈ {g:.3e} in \
             floating point, not positive)"
        ),
        Some((j, g)) => format!(
            "L_e − (ΦD_T)ᵀ(ΦD_T) − γL_e² ≻ 0 was not proved in grid window {j} for any γ > 0 \
             (float γ ≈ {g:.3e}, enclosure {})",
            width_words(phi[j].max_width())
        ),
        None => "no grid window".to_string(),
    }
}

/// The window transitions on the grid of the window claims for the certify window `window`
/// ([`Grid::for_claims`]; node coordinates). The grid's own window is `grid.window`.
/// Whole-segment factors come from `cache` where it has them ([`HeldFactors`]).
pub fn grid_transitions(
    net: &Network,
    cum: &CumulativeIntegrals,
    window: Interval,
    cache: &HeldFactors,
) -> (Grid, Vec<IMatrix>) {
    let grid = Grid::for_claims(cum, window);
    let phi = grid
        .starts
        .iter()
        .map(|&g| {
            window_transition_with(&net.graph, cum, net.gain.enclosure, g, grid.window, cache)
        })
        .collect();
    (grid, phi)
}

/// The float matrices of the gramian proposals: `D_T`, `L_e` and `L_e²` of the tree.
fn gramian_floats(
    net: &Network,
    paper: &PaperAnalysis,
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let coords = &paper.coords;
    let dt = tree_incidence(&net.graph, coords).mid();
    let p = coords.p();
    let le = DMatrix::from_fn(p, p, |a, b| coords.le[a][b] as f64);
    let le2 = &le * &le;
    (dt, le, le2)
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
    let (dt, le, le2) = gramian_floats(net, paper);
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
    let gamma = back_off_gamma(est, |g| {
        phi.iter().all(|f| prove_gramian(&net.graph, coords, f, g))
    })?;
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
    let c: Vec<Congruence> = a.iter().map(|aj| Congruence::new(aj, &g0)).collect();
    let rho = prove_rho(est, |rho| {
        c.iter().all(|cj| cj.prove_below(&g0, rho).is_ok())
    })?;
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
    match super::float::spectral_radius(&a.mid()) {
        Some(rho) => -rho.ln() / period.mid(),
        None => f64::NAN,
    }
}

/// Periodic rate: a metric `P` from the Stein equation `AᵀPA − ρ′²P = −G₀` for the monodromy
/// on `1⊥`, with `ρ′ = ρ(A)^{1−η}` so the rate is within a fraction `η` of the Floquet rate;
/// `AᵀPA ⪯ ρ²P` and `c₁G₀ ⪯ P ⪯ c₂G₀` are then proved.
pub fn periodic_rate(a: &IMatrix, period: Interval, eta: f64) -> Option<ContractionRate> {
    let (p, pi, c1, c2) = stein_metric(&a.mid(), eta)?;
    let am = a.mid();
    let est = generalized_max(&(am.transpose() * &p * &am), &p).sqrt();
    let c = Congruence::new(a, &pi);
    let rho = prove_rho(est, |rho| c.prove_below(&pi, rho).is_ok())?;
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

/// The Stein metric of [`periodic_rate`] for the float monodromy `am` on `1⊥`, normalised to
/// `c₁ ≈ 1`, with its sandwich `c₁G₀ ≺ P ≺ c₂G₀` proved.
fn stein_metric(am: &DMatrix<f64>, eta: f64) -> Option<(DMatrix<f64>, IMatrix, f64, f64)> {
    let n1 = am.nrows();
    let spectral = super::float::spectral_radius(am)?;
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
    Some((p, pi, c1, c2))
}

/// [`periodic_rate`] for a band, from the centred form of the monodromy
/// ([`crate::rigor::band`]): the metric of the centre, `ρ` proved for every signal of the band
/// by [`prove_step_centred`].
pub fn periodic_rate_centred(
    ct: &CentredTransition,
    period: Interval,
    eta: f64,
) -> Option<ContractionRate> {
    let a = on_disagreement(&ct.centre);
    let am = a.mid();
    let (p, pi, c1, c2) = stein_metric(&am, eta)?;
    let est = generalized_max(&(am.transpose() * &p * &am), &p).sqrt() + (c2 / c1).sqrt() * ct.eps;
    let rho = prove_rho(est, |rho| prove_step_centred(&a, ct.eps, &pi, rho, c1, c2))?;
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

/// [`euclidean_contraction`] for a band, from the centred forms of the grid transitions.
pub fn euclidean_contraction_centred(
    ct: &[CentredTransition],
    window: Interval,
    waits: u32,
) -> Option<ContractionRate> {
    let n = ct.first()?.centre.rows();
    let g0 = euclidean_metric(n);
    let g0f = g0.mid();
    let a: Vec<IMatrix> = ct.iter().map(|c| on_disagreement(&c.centre)).collect();
    let est = a
        .iter()
        .zip(ct)
        .map(|(aj, c)| {
            generalized_max(&(aj.mid().transpose() * &g0f * aj.mid()), &g0f).sqrt() + c.eps
        })
        .fold(0.0, f64::max);
    let rho = prove_rho(est, |rho| {
        a.iter()
            .zip(ct)
            .all(|(aj, c)| prove_step_centred(aj, c.eps, &g0, rho, 1.0, 1.0))
    })?;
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

/// [`gramian_rate`] for a band, from the centred forms of the grid transitions
/// ([`prove_gramian_centred`]).
pub fn gramian_rate_centred(
    net: &Network,
    paper: &PaperAnalysis,
    ct: &[CentredTransition],
    window: Interval,
    waits: u32,
) -> Option<GramianRate> {
    let coords = &paper.coords;
    let (dt, le, le2) = gramian_floats(net, paper);
    let est = ct
        .iter()
        .map(|c| {
            let b = c.centre.mid() * &dt;
            let e = c.eps;
            generalized_min(
                &(&le * (1.0 - e - e * e) - b.transpose() * &b * (1.0 + e)),
                &le2,
            )
        })
        .fold(f64::INFINITY, f64::min);
    if !(est > 0.0) {
        return None;
    }
    let gamma = back_off_gamma(est, |g| {
        ct.iter()
            .all(|c| prove_gramian_centred(&net.graph, coords, &c.centre, c.eps, g))
    })?;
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

/// The largest `γ = est·(1 − δ)` that `proves` accepts, `δ` growing from 1e-12 by factors of
/// 4 (at most 20 proofs); `None` when none below `est` is proved.
fn back_off_gamma(est: f64, proves: impl Fn(f64) -> bool) -> Option<f64> {
    let mut delta = 1e-12;
    while delta < 1.0 {
        let g = est * (1.0 - delta);
        if g > 0.0 && proves(g) {
            return Some(g);
        }
        delta *= 4.0;
    }
    None
}

/// The better (larger proved lower end of the rate) of two proved results.
fn better<T>(a: Option<T>, b: Option<T>, rate: impl Fn(&T) -> f64) -> Option<T> {
    match (a, b) {
        (Some(a), Some(b)) => Some(if rate(&b) > rate(&a) { b } else { a }),
        (a, b) => a.or(b),
    }
}

/// Smallest proved `ρ` among `est·(1 + 4^j·10⁻¹²)`; `None` when even `ρ ≥ 1` fails.
fn prove_rho(est: f64, proves: impl Fn(f64) -> bool) -> Option<f64> {
    prove_factor_below(est, 1.0, proves)
}

/// Rungs of the ladders of [`prove_factor_below`]: `i < LADDER_RUNGS`.
pub(crate) const LADDER_RUNGS: i32 = 20;

/// Rung `i` of the `ρ` ladder over a float proposal `est`: `est·(1 + 4^i·10⁻¹²)` (`4^i` and
/// its product with `10⁻¹²` are exact).
pub(crate) fn ladder_rung(est: f64, i: i32) -> f64 {
    est * (1.0 + 1e-12 * 4f64.powi(i))
}

/// Smallest proved `ρ` among the rungs [`ladder_rung`]`(est, j)`, `j < 20`, each positive
/// and below `limit` (a float proposal, then the caller's proof); `None` when none is proved.
pub(crate) fn prove_factor_below(
    est: f64,
    limit: f64,
    proves: impl Fn(f64) -> bool,
) -> Option<f64> {
    for i in 0..LADDER_RUNGS {
        let rho = ladder_rung(est, i);
        if rho >= limit {
            return None;
        }
        if rho > 0.0 && proves(rho) {
            return Some(rho);
        }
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
