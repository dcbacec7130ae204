//! pecert-core: the trusted core of pecert, below both the checker and the analysis.
//!
//! Three layers, each with one job: [`model`] (what the user wrote, enclosed exactly, read
//! within stated limits), [`rigor`] (interval proofs: every result is an enclosure or a proved
//! inequality, with its error model in the doc comment), and [`certificate`] (the file format,
//! the words of every claim, the verdicts on the network file's requirements). Nothing here
//! solves, searches or optimises: the analysis proposes (crate `pecert`), this crate and the
//! checker (crate `pecert-check`) prove.

pub mod certificate;
pub mod model;
pub mod rigor;
