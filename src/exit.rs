//! Exit codes of the `pecert` binary (part of the contract; every `--help` states them).

/// Everything asked for was done; every checked claim holds.
pub const OK: i32 = 0;
/// A claim was refused, a requirement of the network file's `[require]` is not met, or
/// an input changed since the certificate was written.
pub const REFUSED: i32 = 1;
/// Bad input: a file cannot be read or parsed, or an argument is invalid.
pub const BAD_INPUT: i32 = 2;
