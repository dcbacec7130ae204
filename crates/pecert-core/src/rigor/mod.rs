//! The interval layer: everything a certificate claims is proved here.
//!
//! Floating point (nalgebra) may appear in this module only to *propose* a number (a shift, a
//! test vector); every returned bound is the result of interval arithmetic (inari) and holds
//! for every real matrix or signal inside the given enclosures.

pub mod band;
pub mod chain;
pub mod cholesky;
pub mod eigen;
pub mod envelope;
pub mod expm;
pub mod log;
pub mod matrix;
pub mod mr;
pub mod pe;
pub mod rates;
pub mod scalar;
pub mod settle;
pub mod transition;
pub mod window;

pub use inari::Interval;
pub use matrix::IMatrix;
