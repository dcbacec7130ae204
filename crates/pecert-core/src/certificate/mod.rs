//! The certificate file: its format (`pecert-certificate/1`, specified in
//! `docs/certificate-v1.md`), the words of every claim, and the verdicts on the network file's
//! `[require]` section. The writer lives in crate `pecert`, the checker in `pecert-check`.

pub mod format;
pub mod requirements;
pub mod statements;

pub use format::{Certificate, SCHEMA};
