//! The paper's bound (Theorem "main", boxed formula) for one tree and window.

use inari::Interval;

use crate::model::{Network, TreeCoords};
use crate::rigor::eigen::{lambda_max, lambda_min};
use crate::rigor::pe::{integer_matrix, WindowProblem};
use crate::rigor::rates::{paper_constant, paper_q, paper_rate};
use crate::rigor::window::CumulativeIntegrals;
use crate::timings::stage;

use super::pe::{pe_bounds, PeBounds};

/// The paper's rate and envelope constant, proved.
#[derive(Clone, Debug)]
pub struct PaperRate {
    /// `q` per window.
    pub q: Interval,
    /// `ln(1/(1−q)) / (2T)`.
    pub rate: Interval,
    /// `√(λ_max/(λ_min(1−q)))`.
    pub constant: Interval,
}

/// Everything the paper's theorem needs, for one tree and window.
#[derive(Clone, Debug)]
pub struct PaperAnalysis {
    pub coords: TreeCoords,
    pub window: Interval,
    pub lambda_min: Interval,
    pub lambda_max: Interval,
    pub pe: PeBounds,
    /// `None` when `μ₁` is not proved positive: then the paper's theorem gives no rate.
    pub rate: Option<PaperRate>,
}

/// Analyses the network for the given tree (edge indices) and window enclosure.
pub fn paper_analysis(
    net: &Network,
    cum: &CumulativeIntegrals,
    tree: &[usize],
    window: Interval,
) -> PaperAnalysis {
    let coords = TreeCoords::new(&net.graph, tree);
    let le = integer_matrix(&coords.le);
    let (lmin, lmax) = stage("lambda(L_e)", || {
        (lambda_min(&le).enclosure, lambda_max(&le).enclosure)
    });
    let pb = WindowProblem {
        cum,
        coords: &coords,
        window,
    };
    let pe = stage("pe", || pe_bounds(&pb));
    let rate = (pe.mu1.enclosure.inf() > 0.0).then(|| {
        let q = paper_q(
            net.gain.enclosure,
            lmin,
            lmax,
            pe.mu1.enclosure,
            pe.mu2.enclosure,
            coords.p(),
        );
        PaperRate {
            q,
            rate: paper_rate(q, window),
            constant: paper_constant(lmin, lmax, q),
        }
    });
    PaperAnalysis {
        coords,
        window,
        lambda_min: lmin,
        lambda_max: lmax,
        pe,
        rate,
    }
}
