//! Certificates: the file format, the writer (from an analysis), and the trusted checker.
//!
//! `checker` imports only `model`, `format`, `statements`, `requirements` and `rigor` — see
//! its header.

pub mod checker;
pub mod format;
pub mod requirements;
pub mod statements;
pub mod writer;

pub use checker::{check_certificate, check_certificate_with, CheckReport, ClaimResult};
pub use format::{Certificate, SCHEMA};
