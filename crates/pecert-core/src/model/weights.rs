//! The held edge weights of a signal, one row per sample, stored flat.
//!
//! Every consumer reads the weights through this type's methods, never through its storage,
//! so that the storage can be made compact (issue F: per-edge arrays, one ulp side per cell)
//! without touching the analysis.

use std::sync::Arc;

use inari::Interval;

use super::decimal::{next_down, next_up};

/// `w_e` on `[t_i, t_{i+1})` for every sample `i` and edge `e`: an enclosure of every admissible
/// value (lower end ≥ 0) and a nominal float (used only to propose).
///
/// Storage (row-major, `rows × cols`): the nominal floats, and the enclosures either as a
/// one-byte code relative to the nominal float — the point `[ν, ν]`, or `[ν, ν⁺]`, or `[ν⁻, ν]`
/// with `ν⁺`/`ν⁻` the neighbouring binary64 values, which is what every decimal of the file
/// gives (see [`super::decimal`]) — or, once some enclosure is of another shape (a band), as
/// two floats per cell. So a table of decimals costs 9 bytes a cell; a band 24. Both forms
/// store exactly the enclosures pushed: the code is chosen only when it reproduces them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct WeightTable {
    rows: usize,
    cols: usize,
    nominal: Vec<f64>,
    ends: Ends,
}

#[derive(Clone, Debug, PartialEq)]
enum Ends {
    /// Per cell: [`POINT`], [`ABOVE`] or [`BELOW`].
    Ulp(Vec<u8>),
    /// Per cell: the lower and upper ends.
    Full { lo: Vec<f64>, hi: Vec<f64> },
}

impl Default for Ends {
    fn default() -> Self {
        Ends::Ulp(Vec::new())
    }
}

/// `[ν, ν]`.
const POINT: u8 = 0;
/// `[ν, next_up(ν)]`.
const ABOVE: u8 = 1;
/// `[next_down(ν), ν]`.
const BELOW: u8 = 2;

/// The code of the enclosure `[lo, hi]` relative to the nominal `nu`, if it has one.
fn ulp_code(lo: f64, hi: f64, nu: f64) -> Option<u8> {
    if lo == nu && hi == nu {
        Some(POINT)
    } else if lo == nu && hi == next_up(nu) {
        Some(ABOVE)
    } else if hi == nu && lo == next_down(nu) {
        Some(BELOW)
    } else {
        None
    }
}

impl WeightTable {
    /// An empty table for `cols` edges.
    pub fn new(cols: usize) -> Self {
        WeightTable {
            cols,
            ..Default::default()
        }
    }

    /// Reserves room for `rows` more samples (avoids regrowth of large tables while parsing).
    pub fn reserve_rows(&mut self, rows: usize) {
        let cells = rows.saturating_mul(self.cols);
        self.nominal.reserve(cells);
        match &mut self.ends {
            Ends::Ulp(code) => code.reserve(cells),
            Ends::Full { lo, hi } => {
                lo.reserve(cells);
                hi.reserve(cells);
            }
        }
    }

    /// Appends one sample's enclosures and nominal values (`cols` of each).
    pub fn push_row(&mut self, w: &[Interval], nominal: &[f64]) {
        assert_eq!(w.len(), self.cols, "one enclosure per edge");
        assert_eq!(nominal.len(), self.cols, "one nominal value per edge");
        if let Ends::Ulp(code) = &mut self.ends {
            let codes: Option<Vec<u8>> = w
                .iter()
                .zip(nominal)
                .map(|(x, &nu)| ulp_code(x.inf(), x.sup(), nu))
                .collect();
            match codes {
                Some(c) => code.extend(c),
                None => self.ends = self.full_ends(),
            }
        }
        if let Ends::Full { lo, hi } = &mut self.ends {
            lo.extend(w.iter().map(|x| x.inf()));
            hi.extend(w.iter().map(|x| x.sup()));
        }
        self.nominal.extend_from_slice(nominal);
        self.rows += 1;
    }

    /// The stored cells in the two-float form.
    fn full_ends(&self) -> Ends {
        let cells = self.nominal.len();
        let (lo, hi) = (0..cells).map(|k| self.ends_at(k)).unzip();
        Ends::Full { lo, hi }
    }

    /// `(lo, hi)` of cell `k` (row-major).
    fn ends_at(&self, k: usize) -> (f64, f64) {
        match &self.ends {
            Ends::Ulp(code) => {
                let nu = self.nominal[k];
                match code[k] {
                    POINT => (nu, nu),
                    ABOVE => (nu, next_up(nu)),
                    _ => (next_down(nu), nu),
                }
            }
            Ends::Full { lo, hi } => (lo[k], hi[k]),
        }
    }

    /// `f(e, ν, lo, hi)` for every edge `e` of segment `i`, in order: the nominal value and
    /// the ends of the enclosure, exactly as [`WeightTable::lo`] and [`WeightTable::hi`] give
    /// them, with the storage form decided once per row rather than once per cell (for the
    /// loops over every cell of a large table).
    #[inline]
    pub fn for_row(&self, i: usize, f: impl FnMut(usize, f64, f64, f64)) {
        self.for_cells(i, 0..self.cols, f);
    }

    /// [`WeightTable::for_row`] over the edges `edges` of segment `i` only (`e` runs over
    /// `edges`).
    #[inline]
    pub fn for_cells(
        &self,
        i: usize,
        edges: std::ops::Range<usize>,
        mut f: impl FnMut(usize, f64, f64, f64),
    ) {
        assert!(edges.end <= self.cols, "edge range within the table");
        let cells = i * self.cols + edges.start..i * self.cols + edges.end;
        let nominal = &self.nominal[cells.clone()];
        match &self.ends {
            Ends::Ulp(code) => {
                for (e, (&nu, &c)) in edges.zip(nominal.iter().zip(&code[cells])) {
                    let lo = if c == BELOW { next_down(nu) } else { nu };
                    let hi = if c == ABOVE { next_up(nu) } else { nu };
                    f(e, nu, lo, hi);
                }
            }
            Ends::Full { lo, hi } => {
                let (lo, hi) = (&lo[cells.clone()], &hi[cells]);
                for (e, ((&nu, &l), &h)) in edges.zip(nominal.iter().zip(lo).zip(hi)) {
                    f(e, nu, l, h);
                }
            }
        }
    }

    /// Number of samples.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Number of edges.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// The enclosure of `w_e` on segment `i` (exact: as stored).
    pub fn get(&self, i: usize, e: usize) -> Interval {
        let (lo, hi) = self.ends_at(i * self.cols + e);
        crate::rigor::scalar::iv(lo, hi)
    }

    /// Lower end of `w_e` on segment `i`.
    pub fn lo(&self, i: usize, e: usize) -> f64 {
        self.ends_at(i * self.cols + e).0
    }

    /// Upper end of `w_e` on segment `i`.
    pub fn hi(&self, i: usize, e: usize) -> f64 {
        self.ends_at(i * self.cols + e).1
    }

    /// The enclosures of segment `i`, one per edge.
    pub fn row(&self, i: usize) -> Vec<Interval> {
        (0..self.cols).map(|e| self.get(i, e)).collect()
    }

    /// The nominal weights of segment `i` (a proposal, never a bound).
    pub fn nominal_row(&self, i: usize) -> &[f64] {
        &self.nominal[i * self.cols..(i + 1) * self.cols]
    }

    /// The nominal weight of `w_e` on segment `i`.
    pub fn nominal(&self, i: usize, e: usize) -> f64 {
        self.nominal[i * self.cols + e]
    }

    /// True when every enclosure is the nominal float or spans it and one neighbouring
    /// binary64 value (what decimals give; no band).
    pub fn within_one_ulp(&self) -> bool {
        matches!(self.ends, Ends::Ulp(_))
    }

    /// True when some enclosure is wider than `rel` times its magnitude (a band, not just the
    /// one-ulp enclosure of an inexact decimal, for `rel` well above the unit roundoff).
    pub fn wider_than(&self, rel: f64) -> bool {
        match &self.ends {
            // One ulp is at most 2⁻⁵² of the magnitude (or the least subnormal at 0).
            Ends::Ulp(_) => !(rel >= f64::EPSILON),
            Ends::Full { lo, hi } => lo
                .iter()
                .zip(hi)
                .any(|(&l, &h)| h - l > rel * h.abs().max(l.abs()).max(f64::MIN_POSITIVE)),
        }
    }

    /// The same table with each enclosure replaced by `f(enclosure)` (nominal values kept).
    pub fn map(&self, f: impl Fn(Interval) -> Interval) -> WeightTable {
        let mut out = WeightTable::new(self.cols);
        out.reserve_rows(self.rows);
        for i in 0..self.rows {
            let row: Vec<Interval> = self.row(i).into_iter().map(&f).collect();
            out.push_row(&row, self.nominal_row(i));
        }
        out
    }

    /// Heap bytes held (for the memory budget and the benchmarks).
    pub fn heap_bytes(&self) -> usize {
        let ends = match &self.ends {
            Ends::Ulp(code) => code.capacity(),
            Ends::Full { lo, hi } => 8 * (lo.capacity() + hi.capacity()),
        };
        8 * self.nominal.capacity() + ends
    }

    /// Shared, for the analysis layers (no copy).
    pub fn shared(self) -> Arc<WeightTable> {
        Arc::new(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rigor::scalar::iv;

    #[test]
    fn both_storage_forms_give_back_what_was_pushed() {
        let x = 0.1f64;
        let rows = [
            vec![iv(1.0, 1.0), iv(x, next_up(x)), iv(next_down(x), x)],
            vec![iv(0.0, 0.0), iv(0.0, f64::from_bits(1)), iv(2.0, 2.0)],
        ];
        let noms = [vec![1.0, x, x], vec![0.0, 0.0, 2.0]];
        let mut t = WeightTable::new(3);
        for (r, n) in rows.iter().zip(&noms) {
            t.push_row(r, n);
        }
        assert!(matches!(t.ends, Ends::Ulp(_)));
        assert!(!t.wider_than(1e-12));
        let by_row = |t: &WeightTable, want: &[&Vec<Interval>], noms: &[Vec<f64>]| {
            for (i, r) in want.iter().enumerate() {
                let mut seen = Vec::new();
                t.for_row(i, |e, nu, lo, hi| seen.push((e, nu, lo, hi)));
                let expect: Vec<_> = (0..r.len())
                    .map(|e| (e, noms[i][e], r[e].inf(), r[e].sup()))
                    .collect();
                assert_eq!(seen, expect, "row {i}");
            }
        };
        by_row(&t, &rows.iter().collect::<Vec<_>>(), &noms);
        let mut part = Vec::new();
        t.for_cells(1, 1..3, |e, nu, lo, hi| part.push((e, nu, lo, hi)));
        let want: Vec<_> = (1..3)
            .map(|e| (e, noms[1][e], rows[1][e].inf(), rows[1][e].sup()))
            .collect();
        assert_eq!(part, want);
        // A band turns the table into the two-float form; every earlier cell survives.
        let band = vec![iv(0.5, 1.5), iv(x, next_up(x)), iv(3.0, 3.0)];
        t.push_row(&band, &[1.0, x, 3.0]);
        assert!(matches!(t.ends, Ends::Full { .. }));
        assert!(t.wider_than(1e-12));
        let all: Vec<&Vec<Interval>> = rows.iter().chain(std::iter::once(&band)).collect();
        for (i, r) in all.iter().enumerate() {
            for (e, w) in r.iter().enumerate() {
                assert_eq!(
                    (t.lo(i, e), t.hi(i, e)),
                    (w.inf(), w.sup()),
                    "cell ({i}, {e})"
                );
            }
        }
        assert_eq!(t.nominal_row(2), [1.0, x, 3.0]);
        let noms_all = [noms[0].clone(), noms[1].clone(), vec![1.0, x, 3.0]];
        by_row(&t, &all, &noms_all);
    }
}
