//! Exact propagation of the held dynamics `ẋ = −k L(t) x` in floating point, for `pecert
//! simulate`: on held segment `i` the transition is `exp(−k h_i L_i)`, computed from the
//! symmetric eigen-decomposition `L_i = V Λ Vᵀ` as `V e^{−k h_i Λ} Vᵀ` (no ODE tolerance).
//!
//! A simulation is not a claim: everything here is `f64` and uses the nominal weights (the
//! midpoint of an uncertainty band), which lie inside every band the certificates cover. It
//! is the independent witness the envelopes are drawn against: every certified envelope must
//! lie above the simulated norm at every output time (up to the simulation's own rounding,
//! [`REL_TOL`]); one that does not is a soundness bug.
//!
//! Accuracy: the state is kept as its mean (conserved exactly by the dynamics) plus the
//! disagreement `δ`, which is propagated and re-centred after every segment. Rounding then
//! stays relative to `‖δ‖` however small it becomes, so the norms on the log axis are right to
//! many digits even after `δ` has decayed by 10⁻³⁰.
//!
//! The simulation ([`dynamics`]), the envelopes it is checked against ([`envelope`]), and what
//! `pecert simulate` writes: the figure ([`svg`]), and the text, JSON and CSV ([`summary`]).

pub mod dynamics;
pub mod envelope;
pub mod summary;
pub mod svg;

pub use crate::report::number::{short, sig10};
pub use dynamics::{
    check_until, parse_state, propagate, propagate_with_trees, state_values, SimSpec, Trace,
};
pub use envelope::{
    check_envelopes, envelopes, witness_trees, Envelope, EnvelopeCheck, Norm, REL_TOL,
};
pub use summary::{summary_json, summary_text, trace_csv, write_output, Written};
pub use svg::{envelope_color, simulation_svg};
