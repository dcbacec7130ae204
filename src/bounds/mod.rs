//! Analysis: choose trees and windows, compute the constants and rates, and prove each one
//! with the interval layer. This layer proposes in floating point and keeps only what
//! [`crate::rigor`] proves.

pub mod chain;
pub mod choice;
pub mod envelope;
pub mod float;
pub mod paper;
pub mod paper_best;
pub mod pe;
pub mod selection;
pub mod settle;
pub mod transition;
pub mod trees;

pub use paper::{paper_analysis, PaperAnalysis, PaperRate};
pub use pe::{pe_bounds, MuBound, PeBounds};
