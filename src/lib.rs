//! pecert: certified convergence rates for consensus over networks whose links come and go.
//!
//! Layers, each with one job: [`model`] (what the user wrote, enclosed exactly) and [`rigor`]
//! (interval proofs), both from the trusted core crate `pecert-core`; `bounds` (analysis that
//! proposes and proves rates), `optimize` (the untrusted solver), `certificate` (format and
//! writer here, the trusted checker in crate `pecert-check`), `pipeline` (one certification),
//! `report` (tables and plots), `app` (the commands).

// Links the pure-Rust BLAS/LAPACK symbols Clarabel calls (see pecert-lapack).
extern crate pecert_lapack;

pub mod app;
pub mod bounds;
pub mod certificate;
pub mod exit;
pub mod fixture;
pub mod optimize;
pub mod pipeline;
pub mod report;
pub mod timings;

/// The model (crate `pecert-core`): what the user wrote, enclosed exactly.
pub use pecert_core::model;
/// The interval layer (crate `pecert-core`): every result an enclosure or a proved inequality.
pub use pecert_core::rigor;
