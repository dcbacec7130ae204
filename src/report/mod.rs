//! What a person reads: text tables now; plots and simulation traces later.

pub mod text;
