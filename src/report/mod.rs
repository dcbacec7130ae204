//! What a person reads: text tables now; plots and simulation traces later.

pub mod check;
pub mod compare;
pub mod number;
pub mod plot;
pub mod progress;
pub mod simulate;
pub mod text;
