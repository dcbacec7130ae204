//! Certificates: the file format, its words and the requirement verdicts (crate
//! `pecert-core`), the writer (from an analysis; untrusted, here), and the trusted checker
//! (crate `pecert-check`, which cannot reach the analysis or the optimiser).

pub mod writer;

pub use pecert_check as checker;
pub use pecert_core::certificate::{format, requirements, statements};

pub use checker::{check_certificate, check_certificate_with, CheckReport, ClaimResult};
pub use format::{Certificate, SCHEMA};
