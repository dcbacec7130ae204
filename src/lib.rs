//! pecert: certified convergence rates for consensus over networks whose links come and go.
//!
//! Layers, each with one job: [`model`] (what the user wrote, enclosed exactly), [`rigor`]
//! (interval proofs), `bounds` (analysis that proposes and proves rates), `certificate`
//! (format, writer, and the trusted checker), `report` (tables and plots).

pub mod model;
pub mod rigor;
pub mod bounds;
pub mod certificate;
pub mod app;
pub mod report;
