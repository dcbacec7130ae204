//! Sampled edge-weight signals, held between samples.

use std::path::PathBuf;

use inari::Interval;

use super::Decimal;

/// How a sample is extended to the next sample time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Hold {
    /// Zero-order hold: `w(t) = w(t_i)` on `[t_i, t_{i+1})`.
    Zoh,
}

/// Edge weights `w_e(t)` sampled at `t_0 < … < t_{N−1}`, held until `t_N = end`.
#[derive(Clone, Debug)]
pub struct Signals {
    /// The CSV file, as resolved against the network file's folder.
    pub file: PathBuf,
    pub hold: Hold,
    /// Repeats with period `τ = t_N − t_0`.
    pub periodic: bool,
    /// Sample times `t_0 < … < t_{N−1}`, each enclosed exactly.
    pub times: Vec<Decimal>,
    /// `t_N`: when the last sample stops holding.
    pub end: Decimal,
    /// `weights[i][e]` encloses every admissible value of `w_e` on `[t_i, t_{i+1})`: the decimal's
    /// exact value, widened by the uncertainty band (`lo`/`hi` columns or a relative band).
    /// Every lower end is ≥ 0.
    pub weights: Vec<Vec<Interval>>,
    /// Nominal weights (nearest binary64 of the file's value, or the band's midpoint), used
    /// only to *propose* (trees, windows, metrics), never to prove.
    pub nominal: Vec<Vec<f64>>,
    /// Relative band from `[signals] uncertainty`, if any (already applied to `weights`).
    pub uncertainty: Option<Decimal>,
}

impl Signals {
    /// Number of samples `N`.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }
}
