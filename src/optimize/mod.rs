//! The untrusted optimiser: Clarabel (interior-point, floating point) proposes the tightest
//! `μ₁` and the best Lyapunov metric; nothing it returns is claimed until the interval layer
//! has proved it. A solver outcome is a status, not an error: a failed solve is reported and
//! simply yields no claim.
//!
//! Layers: [`lmi`] turns linear matrix inequalities into Clarabel's conic form and back;
//! [`mu1`] and [`lyapunov`] state the two problems of pecert in that language.

pub mod lmi;
pub mod lyapunov;
pub mod mu1;

pub use lmi::{SolverRun, SolverSettings};

use lyapunov::LyapunovResult;
use mu1::Mu1Result;

/// What `--optimize` found (the solver proposes; only proved numbers become claims).
#[derive(Clone, Debug)]
pub struct Optimized {
    pub settings: SolverSettings,
    pub mu1: Mu1Result,
    pub lyapunov: LyapunovResult,
}
