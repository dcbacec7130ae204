//! pecert: certified convergence rates for consensus over networks whose links come and go.
//!
//! Layers, each with one job: [`model`] (what the user wrote, enclosed exactly), [`rigor`]
//! (interval proofs), `bounds` (analysis that proposes and proves rates), `certificate`
//! (format, writer, and the trusted checker), `report` (tables and plots).

// Links the pure-Rust BLAS/LAPACK symbols Clarabel calls (see pecert-lapack).
extern crate pecert_lapack;

pub mod app;
pub mod bounds;
pub mod certificate;
pub mod exit;
pub mod model;
pub mod optimize;
pub mod pipeline;
pub mod report;
pub mod rigor;
