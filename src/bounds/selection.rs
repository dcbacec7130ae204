//! Which bounds a certification computes (`--bounds LIST`).
//!
//! The names are the certificate's: `pe` (the key `pe`), the keys of `rates`, and `settle`
//! (the key `settle`) ([`crate::certificate::format::BOUND_NAMES`]). `periodic` covers both periodic proofs (the
//! monodromy with a Stein metric, the chain) and the Floquet estimate `limit.floquet`.
//!
//! Dependencies: every rate is stated for the certificate's tree and window, and the window is
//! chosen (when not given) by the paper's rate, so `pe` (and `lambda`) are always computed and
//! recorded — `--bounds paper` is `--bounds pe,paper`. No other bound depends on another.
//! Without `--bounds` every bound that applies is computed: `periodic` only for periodic
//! signals, `lyapunov` only with `--optimize`; asking for one that does not apply is bad input.

use std::path::Path;

use crate::certificate::format::BOUND_NAMES;
use crate::model::network::COMMAND_LINE;
use crate::model::InputError;

/// One bound of `--bounds` (its name is the certificate's key, [`BoundName::key`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, clap::ValueEnum)]
pub enum BoundName {
    /// `pe`: the PE constants μ₁, μ₂ (always computed: every rate's window rests on them).
    #[value(name = "pe")]
    Pe,
    /// `rates.paper`: the paper's boxed formula.
    #[value(name = "paper")]
    Paper,
    /// `rates.paper_best`: the paper's formula maximised over trees and windows.
    #[value(name = "paper_best")]
    PaperBest,
    /// `rates.gramian`: the paper's argument with the exact window gramian.
    #[value(name = "gramian")]
    Gramian,
    /// `rates.contraction`: Euclidean contraction over the grid windows.
    #[value(name = "contraction")]
    Contraction,
    /// `rates.periodic` (monodromy or chain) and the Floquet estimate; periodic signals only.
    #[value(name = "periodic")]
    Periodic,
    /// `rates.lyapunov`: the Lyapunov SDP's metric (needs `--optimize`).
    #[value(name = "lyapunov")]
    Lyapunov,
    /// `settle`: worst-case settling times of the disagreement for each `--eps`.
    #[value(name = "settle")]
    Settle,
}

impl BoundName {
    /// Every bound, in certificate order (the order of [`BOUND_NAMES`]).
    pub const ALL: [BoundName; 8] = [
        BoundName::Pe,
        BoundName::Paper,
        BoundName::PaperBest,
        BoundName::Gramian,
        BoundName::Contraction,
        BoundName::Periodic,
        BoundName::Lyapunov,
        BoundName::Settle,
    ];

    /// The certificate's name for the bound (`pe`, `settle`, or the key under `rates`).
    pub fn key(self) -> &'static str {
        BOUND_NAMES[self as usize]
    }

    /// Bounds proved from the grid-window transitions (`settle` uses the segment factors
    /// alone).
    pub fn needs_transitions(self) -> bool {
        matches!(
            self,
            BoundName::Gramian | BoundName::Contraction | BoundName::Periodic | BoundName::Lyapunov
        )
    }
}

/// The bounds a certification computes: a set, kept in certificate order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BoundSet(Vec<BoundName>);

impl BoundSet {
    /// Every bound that applies: all but `periodic` (periodic signals only) and `lyapunov`
    /// (`--optimize` only).
    pub fn every_applicable(periodic: bool, optimize: bool) -> BoundSet {
        BoundSet(
            BoundName::ALL
                .into_iter()
                .filter(|b| match b {
                    BoundName::Periodic => periodic,
                    BoundName::Lyapunov => optimize,
                    _ => true,
                })
                .collect(),
        )
    }

    /// The bounds of `--bounds` (`None`: every one that applies), with `pe` added (every rate
    /// depends on it, see the module doc). Asking for `periodic` on a finite horizon or for
    /// `lyapunov` without `--optimize` is bad input naming `--bounds`.
    pub fn resolve(
        asked: Option<&[BoundName]>,
        periodic: bool,
        optimize: bool,
    ) -> Result<BoundSet, InputError> {
        let Some(asked) = asked else {
            return Ok(BoundSet::every_applicable(periodic, optimize));
        };
        let bad = |msg: &str| InputError::field(Path::new(COMMAND_LINE), "--bounds", None, msg);
        if asked.contains(&BoundName::Periodic) && !periodic {
            return Err(bad(
                "`periodic` applies only to periodic signals (signals.periodic = true)",
            ));
        }
        if asked.contains(&BoundName::Lyapunov) && !optimize {
            return Err(bad("`lyapunov` needs --optimize (the Lyapunov SDP)"));
        }
        let mut set: Vec<BoundName> = asked.to_vec();
        set.push(BoundName::Pe);
        set.sort();
        set.dedup();
        Ok(BoundSet(set))
    }

    pub fn contains(&self, b: BoundName) -> bool {
        self.0.contains(&b)
    }

    /// Whether any bound needs the grid-window transitions.
    pub fn needs_transitions(&self) -> bool {
        self.0.iter().any(|b| b.needs_transitions())
    }

    pub fn iter(&self) -> impl Iterator<Item = BoundName> + '_ {
        self.0.iter().copied()
    }

    /// The names, in certificate order (what `bounds.asked` records).
    pub fn keys(&self) -> Vec<String> {
        self.0.iter().map(|b| b.key().to_string()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_the_certificates() {
        use clap::ValueEnum as _;
        for b in BoundName::ALL {
            let v = b.to_possible_value().expect("not skipped");
            assert_eq!(v.get_name(), b.key());
        }
        assert_eq!(BOUND_NAMES.len(), BoundName::ALL.len());
    }

    #[test]
    fn pe_is_always_added_and_order_is_the_certificates() {
        let s = BoundSet::resolve(Some(&[BoundName::Gramian, BoundName::Paper]), false, false)
            .expect("applies");
        assert_eq!(s.keys(), ["pe", "paper", "gramian"]);
        assert!(s.needs_transitions());
        let s = BoundSet::resolve(Some(&[BoundName::Paper]), false, false).expect("applies");
        assert_eq!(s.keys(), ["pe", "paper"]);
        assert!(!s.needs_transitions());
    }

    #[test]
    fn defaults_and_refusals() {
        assert_eq!(
            BoundSet::resolve(None, false, false).unwrap().keys(),
            [
                "pe",
                "paper",
                "paper_best",
                "gramian",
                "contraction",
                "settle"
            ]
        );
        assert_eq!(
            BoundSet::resolve(None, true, true).unwrap().keys(),
            BOUND_NAMES
        );
        assert!(BoundSet::resolve(Some(&[BoundName::Periodic]), false, false).is_err());
        assert!(BoundSet::resolve(Some(&[BoundName::Lyapunov]), true, false).is_err());
    }
}
