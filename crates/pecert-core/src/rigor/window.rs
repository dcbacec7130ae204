//! Integrals of held (zero-order-hold) edge-weight signals over windows, enclosed.
//!
//! `Cum_e(x) = ∫_{t_0}^{x} w_e(s) ds` is piecewise affine, non-decreasing and Lipschitz with
//! constant `W = max_{i,e} sup w_e(t_i)`. At the samples `C_i = Σ_{j<i} w_j (t_{j+1} − t_j)` is
//! enclosed by interval sums. Between samples, for a true `x` near segment `j` we use the
//! affine piece `f_j(x) = C_j + w_j (x − t_j)`: if `x` is in the segment, `Cum(x) = f_j(x)`;
//! if `x` lies outside it by at most `d`, then `|Cum(x) − f_j(x)| ≤ 2 W d`. Sample times are
//! themselves enclosures (inexact decimals), so `d` is computed from the enclosures and the
//! widening `[−2Wd, 2Wd]` is added. Periodic signals extend by `Cum(x + τ) = Cum(x) + C_N`.
//!
//! Uncertain weights (a band `[w_lo, w_hi]` per sample) are handled without the dependency
//! problem of `Cum(b) − Cum(a)` on wide intervals: since `w_lo ≤ w ≤ w_hi` pointwise,
//! `∫_a^b w_lo ≤ ∫_a^b w ≤ ∫_a^b w_hi`, and each side is the difference of the cumulative
//! integral of a *point-valued* signal (`w_lo` or `w_hi`), which stays tight.

use inari::Interval;

use rayon::prelude::*;
use std::sync::Arc;

use crate::model::decimal::next_up;
use crate::model::{Signals, WeightTable};

use super::scalar::{iv, point};

/// Enclosures of the cumulative integrals of a held signal, ready for window queries.
#[derive(Clone, Debug)]
pub struct CumulativeIntegrals {
    /// Sample times `t_0 … t_N` (including the end), enclosed.
    pub times: Vec<Interval>,
    /// Nearest floats of the times, for locating segments.
    pub nominal_times: Vec<f64>,
    /// Segment lengths `h_i = t_{i+1} − t_i`, enclosed (exact decimal differences where the
    /// input allows, see [`crate::model::signals::segment_lengths`]).
    pub lengths: Vec<Interval>,
    /// `∫_{t_0}^{t_i} w_lo,e` and `∫_{t_0}^{t_i} w_hi,e`, `i = 0 … N`, enclosed.
    prefix: Prefix,
    /// Weight enclosures per segment (shared with the signals).
    pub weights: Arc<WeightTable>,
    /// `W`: upper bound on every weight.
    pub w_max: f64,
    /// Period `τ = t_N − t_0` (enclosed), when periodic.
    pub period: Option<Interval>,
    pub edges: usize,
}

/// Above this many cells `(N + 1)·m` (interval tables of 128 MiB) the cumulative integrals of
/// a signal without a band are kept in [`Prefix::Float`] form.
pub const FLOAT_PREFIX_CELLS: usize = 1 << 22;

/// Samples per block of [`Prefix::Float`]'s error bounds.
const BLOCK: usize = 64;

/// The cumulative integrals at the samples, in one of two forms.
#[derive(Clone, Debug)]
enum Prefix {
    /// A band: interval sums for the band's lower and upper signals, `(N+1)·m` each.
    Sides {
        lo: Vec<Interval>,
        hi: Vec<Interval>,
    },
    /// Weights within one ulp of their nominal floats (no band): one float table `S` for
    /// both sides, and per block of [`BLOCK`] samples and edge a bound `E` with
    /// `|Cum_side,e(t_i) − S_i,e| ≤ E` for both sides and every `i` of the block (see
    /// [`float_prefix`]). 8 bytes a cell instead of 32.
    Float { s: Vec<f64>, err: Vec<f64> },
}

/// The unit roundoff of binary64, `u = 2⁻⁵³`.
const U: f64 = f64::EPSILON / 2.0;

/// [`Prefix::Float`] for weights within one ulp of their nominal values `ν` and enclosed
/// lengths `h` (floats `η = mid h`).
///
/// *Sums.* `S_i = Σ_{k<i} p_k`, `p_k = fl(ν_k η_k)`, accumulated as a double-float pair with
/// Knuth's TwoSum (`a + b = s + t` exactly) and the low parts added in floating point; `S_i`
/// is the rounded pair. *Error.* For either side `w_k ∈ {lo_k, hi_k}` and the true `h_k`:
/// `|w_k h_k − p_k| ≤ δw_k · sup h_k + ν_k · δh_k + u·p_k` (`δw_k = max(hi_k − ν_k, ν_k − lo_k)`,
/// exact by Sterbenz's lemma for neighbouring floats; `δh_k ≥ |h_k − η_k|`, rounded up;
/// `u·p_k ≥ |fl(ν_k η_k) − ν_k η_k|` in the normal range), the low-part additions err by at
/// most `u·|l_{k+1}|` each, and rounding the pair to `S_i` by at most `u·S_i`. So `|Cum(t_i)
/// − S_i| ≤ Σ_{k<i} (δw_k sup h_k + ν_k δh_k + u p_k + u|l_{k+1}|) + u S_i`. *Computing the
/// bound.* The `M = 4N` terms are non-negative float products (or exact power-of-two
/// scalings), each within `(1 + u)` of its float, summed in floating point: by Higham (2002),
/// Lemma 3.1 and §4.2, the exact sum is at most `F (1 + u)/(1 − γ_{M−1}) ≤ F (1 + 2Mu)` for
/// `Mu ≤ 0.1`, plus `M` times the underflow unit `2⁻¹⁰⁷⁴` for products below the normal
/// range; the stored bound is `next_up(F (1 + 4(M + 2)u)) + (M + 2)·2⁻¹⁰²²`, with the `u S`
/// term (monotone in `i`) taken at the block's end. Error model: binary64, round to nearest,
/// no fused operations assumed. Returns `None` when `Mu > 0.1` (then [`Prefix::Sides`]).
fn float_prefix(w: &WeightTable, lengths: &[Interval]) -> Option<(Vec<f64>, Vec<f64>)> {
    let (n, m) = (w.rows(), w.cols());
    let terms = 4 * n + 8;
    if !(terms as f64 * U <= 0.1) {
        return None;
    }
    // The rows of `S` (samples 0 … N) and of `E` (one per block of samples; one for N = 0).
    let err_rows = if n == 0 { 1 } else { n.div_ceil(BLOCK) };
    let mut s = vec![0.0f64; (n + 1) * m];
    let mut err = vec![0.0f64; err_rows * m];
    // Each edge's sums are its own: the edges are cut into groups summed in parallel, every
    // group writing its columns of every row (the same values whatever the grouping).
    let group = m.div_ceil(PREFIX_GROUPS).max(1);
    let mut s_parts: Vec<Vec<&mut [f64]>> = (0..m.div_ceil(group)).map(|_| Vec::new()).collect();
    let mut err_parts: Vec<Vec<&mut [f64]>> = (0..s_parts.len()).map(|_| Vec::new()).collect();
    for (rows, parts) in [(&mut s, &mut s_parts), (&mut err, &mut err_parts)] {
        for row in rows.chunks_mut(m.max(1)) {
            for (g, cells) in row.chunks_mut(group).enumerate() {
                parts[g].push(cells);
            }
        }
    }
    s_parts
        .into_par_iter()
        .zip(err_parts)
        .enumerate()
        .for_each(|(g, (s_rows, err_rows))| {
            let edges = g * group..((g + 1) * group).min(m);
            prefix_columns(w, lengths, edges, s_rows, err_rows);
        });
    Some((s, err))
}

/// Edge groups of [`float_prefix`] (enough for the threads of a small machine; each group
/// is a few hundred edges on large inputs).
const PREFIX_GROUPS: usize = 4;

/// [`float_prefix`] for the edges `edges`: `s_rows[i]` receives `S_i` and `err_rows[b]` the
/// bound of block `b`, of these edges.
fn prefix_columns(
    w: &WeightTable,
    lengths: &[Interval],
    edges: std::ops::Range<usize>,
    mut s_rows: Vec<&mut [f64]>,
    mut err_rows: Vec<&mut [f64]>,
) {
    let n = w.rows();
    let terms = 4 * n + 8;
    let factor = 1.0 + 4.0 * (terms + 2) as f64 * U;
    let floor = (terms + 2) as f64 * f64::MIN_POSITIVE;
    let (e0, k) = (edges.start, edges.len());
    let (mut hi, mut lo, mut bound) = (vec![0.0f64; k], vec![0.0f64; k], vec![0.0f64; k]);
    for i in 0..n {
        let h = lengths[i];
        let eta = h.mid();
        let (h_sup, dh) = (h.sup(), next_up((h.sup() - eta).max(eta - h.inf())));
        let row = &mut *s_rows[i + 1];
        w.for_cells(i, edges.clone(), |e, nu, w_lo, w_hi| {
            let e = e - e0;
            let dw = (w_hi - nu).max(nu - w_lo);
            let p = nu * eta;
            // TwoSum: a + b = sum + t exactly.
            let sum = hi[e] + p;
            let bb = sum - hi[e];
            let t = (hi[e] - (sum - bb)) + (p - bb);
            hi[e] = sum;
            lo[e] += t;
            bound[e] += dw * h_sup + nu * dh + U * p + U * lo[e].abs();
            row[e] = hi[e] + lo[e];
        });
        if (i + 1) % BLOCK == 0 || i + 1 == n {
            // The block of samples i+1−BLOCK+1 … i+1 (and sample 0 with the first block).
            let out = &mut *err_rows[i / BLOCK];
            for e in 0..k {
                let total = bound[e] + U * row[e].abs();
                out[e] = next_up(total * factor) + floor;
            }
        }
    }
}

impl CumulativeIntegrals {
    /// The cumulative integrals of `s`, in float form above [`FLOAT_PREFIX_CELLS`] cells.
    pub fn new(s: &Signals) -> Self {
        Self::with_float_above(s, FLOAT_PREFIX_CELLS)
    }

    /// [`CumulativeIntegrals::new`] with the float form above `cells` cells (for tests: 0
    /// forces it whenever the weights allow).
    pub fn with_float_above(s: &Signals, cells: usize) -> Self {
        let mut times: Vec<Interval> = s.times.iter().map(|d| d.enclosure).collect();
        times.push(s.end.enclosure);
        let mut nominal_times: Vec<f64> = s.times.iter().map(|d| d.nearest).collect();
        nominal_times.push(s.end.nearest);
        let w = &s.weights;
        let (n, m) = (w.rows(), w.cols());
        // Segment lengths are positive by validation; clamp the enclosure to ≥ 0.
        let lengths: Vec<Interval> = (0..n)
            .map(|i| {
                let h = s.lengths.get(i).copied().unwrap_or(times[i + 1] - times[i]);
                iv(h.inf().max(0.0), h.sup().max(h.inf().max(0.0)))
            })
            .collect();
        let mut w_max = 0.0f64;
        for i in 0..n {
            w.for_row(i, |_, _, _, hi| w_max = w_max.max(hi));
        }
        // The float form only where the interval tables would be large: it is a few ulps
        // looser than interval sums, which small inputs can afford and keep.
        let large = (n + 1).saturating_mul(m) > cells;
        let float = (large && w.within_one_ulp())
            .then(|| float_prefix(w, &lengths))
            .flatten();
        let prefix = match float {
            Some((s, err)) => Prefix::Float { s, err },
            None => {
                let mut tables = [
                    Vec::with_capacity((n + 1) * m),
                    Vec::with_capacity((n + 1) * m),
                ];
                for (side, table) in tables.iter_mut().enumerate() {
                    let mut acc = vec![point(0.0); m];
                    table.extend_from_slice(&acc);
                    for (i, &h) in lengths.iter().enumerate() {
                        for (e, a) in acc.iter_mut().enumerate() {
                            let x = point(if side == 0 { w.lo(i, e) } else { w.hi(i, e) });
                            *a = x.mul_add(h, *a);
                        }
                        table.extend_from_slice(&acc);
                    }
                }
                let [lo, hi] = tables;
                Prefix::Sides { lo, hi }
            }
        };
        let period = s.periodic.then(|| times[times.len() - 1] - times[0]);
        CumulativeIntegrals {
            times,
            nominal_times,
            lengths,
            prefix,
            weights: s.weights.clone(),
            w_max,
            period,
            edges: m,
        }
    }

    /// Encloses `∫_{t_0}^{t_i} w_e` of the band's lower (`upper = false`) or upper signal
    /// (enclosed).
    pub fn cum_sample(&self, upper: bool, i: usize, e: usize) -> Interval {
        let k = i * self.edges + e;
        match &self.prefix {
            Prefix::Sides { lo, hi } => {
                if upper {
                    hi[k]
                } else {
                    lo[k]
                }
            }
            Prefix::Float { s, err } => {
                // Sample i ≥ 1 ends segment i − 1, in block (i − 1)/BLOCK; sample 0 is exact.
                if i == 0 {
                    return point(0.0);
                }
                let r = err[((i - 1) / BLOCK) * self.edges + e];
                point(s[k]) + iv(-r, r)
            }
        }
    }

    /// Is the float form ([`Prefix::Float`]) in use?
    pub fn float_form(&self) -> bool {
        matches!(self.prefix, Prefix::Float { .. })
    }

    /// Heap bytes of the prefix tables (for the benchmarks).
    pub fn heap_bytes(&self) -> usize {
        match &self.prefix {
            Prefix::Sides { lo, hi } => 16 * (lo.capacity() + hi.capacity()),
            Prefix::Float { s, err } => 8 * (s.capacity() + err.capacity()),
        }
    }

    /// Number of segments `N`.
    pub fn segments(&self) -> usize {
        self.weights.rows()
    }

    /// Where the finite `X` falls (the shared part of [`CumulativeIntegrals::cum_at`] and
    /// [`CumulativeIntegrals::cum_bound`]): for periodic signals `X` is shifted into
    /// `[t_0, t_N]` (nominally) in one step, `X − k·τ` (enclosed), then by at most four single
    /// periods, counting the wraps; `None` when `k` is not an exact small integer (starts so
    /// far away are answered with `(−∞, ∞)`). Then the segment `j` with `t_j ≤ mid(X) <
    /// t_{j+1}` (nominally, clamped into range), `X − t_j` (enclosed) and the widening `2Wd`
    /// (rounded up) for `d`, how far a true `x ∈ X` can be outside the true segment.
    fn locate(&self, x: Interval) -> Option<Located> {
        let n = self.segments();
        let (t0, tn) = (self.nominal_times[0], self.nominal_times[n]);
        let mut x = x;
        let mut wraps = 0i64;
        if let Some(tau) = self.period {
            let k = ((x.mid() - t0) / (tn - t0)).floor();
            if !(k.abs() <= (1u64 << 40) as f64) {
                return None;
            }
            x = x - point(k) * tau;
            wraps = k as i64;
            for _ in 0..4 {
                if x.mid() >= tn {
                    x = x - tau;
                    wraps += 1;
                } else if x.mid() < t0 {
                    x = x + tau;
                    wraps -= 1;
                }
            }
        }
        let xm = x.mid();
        let j = match self.nominal_times.partition_point(|&t| t <= xm) {
            0 => 0,
            k => (k - 1).min(n - 1),
        };
        let (tj, tj1) = (self.times[j], self.times[j + 1]);
        let d = (tj.sup() - x.inf()).max(x.sup() - tj1.inf()).max(0.0);
        let widen = if d > 0.0 {
            (point(2.0 * self.w_max) * point(d)).sup()
        } else {
            0.0
        };
        Some(Located {
            off: x - tj,
            j,
            widen,
            wraps,
        })
    }

    /// Encloses `Cum_e(x)` of the band's lower (`upper = false`) or upper signal for every
    /// true `x ∈ X` (enclosed). On a finite horizon `Cum` is
    /// extended by constants outside `[t_0, t_N]` (still monotone and `W`-Lipschitz, so the
    /// widening argument holds); periodic signals wrap. Writes one enclosure per edge into `out`.
    pub fn cum_at(&self, upper: bool, x: Interval, out: &mut [Interval]) {
        if x.is_empty() || !x.inf().is_finite() || !x.sup().is_finite() {
            // No finite time: nothing finite is known (true, and useless).
            out.iter_mut()
                .take(self.edges)
                .for_each(|o| *o = Interval::ENTIRE);
            return;
        }
        let n = self.segments();
        let Some(Located {
            off,
            j,
            widen,
            wraps,
        }) = self.locate(x)
        else {
            out.iter_mut()
                .take(self.edges)
                .for_each(|o| *o = Interval::ENTIRE);
            return;
        };
        let widen = iv(-widen, widen);
        for (e, o) in out.iter_mut().enumerate().take(self.edges) {
            let w = self.weights.get(j, e);
            let w = point(if upper { w.sup() } else { w.inf() });
            let mut v = w.mul_add(off, self.cum_sample(upper, j, e)) + widen;
            if wraps != 0 {
                v = v + point(wraps as f64) * self.cum_sample(upper, n, e);
            }
            *o = v;
        }
    }

    /// One end of [`CumulativeIntegrals::cum_at`] at a float `x`: for every edge a float
    /// `≤ Cum_e(x)` (`above = false`) or `≥ Cum_e(x)` (`above`) of the band's lower
    /// (`upper = false`) or upper signal; `∓∞` for a non-finite `x` or a far wrap (as
    /// `cum_at`). The same enclosure argument (segment located at the nominal times, widening
    /// `2Wd`, `k` wraps of `C_N`), evaluated per edge in floats instead of intervals: each
    /// operation is rounded to nearest (binary64; `f64::mul_add` a single rounding) and then
    /// moved one float outward (`next_down`/`next_up`), which bounds the exact result of that
    /// operation, subnormal and overflowing results included. So this end is at most a few
    /// ulps looser than `cum_at`'s (never tighter than the truth), at a fraction of the cost;
    /// it serves the window integrals of the PE proofs and searches ([`crate::rigor::pe`]).
    pub fn cum_bound(&self, upper: bool, x: f64, above: bool, out: &mut [f64]) {
        let far = if above {
            f64::INFINITY
        } else {
            f64::NEG_INFINITY
        };
        let out = &mut out[..self.edges];
        if !x.is_finite() {
            out.fill(far);
            return;
        }
        let Some(Located {
            off,
            j,
            widen,
            wraps,
        }) = self.locate(point(x))
        else {
            out.fill(far);
            return;
        };
        let (off_lo, off_hi) = (off.inf(), off.sup());
        // Outward after one rounding to nearest (NaN stays NaN: the callers treat a bound that
        // is not finite as unknown).
        let out_by = |v: f64| if above { v.next_up() } else { v.next_down() };
        let wrap_end = |c: Interval| {
            // An end of `wraps · C_N` (exact integer times an enclosure).
            let k = wraps as f64;
            let c = if (k >= 0.0) == above {
                c.sup()
            } else {
                c.inf()
            };
            out_by(k * c)
        };
        let (table, n) = (self.weights.as_ref(), self.segments());
        table.for_row(j, |e, _, w_lo, w_hi| {
            let o = &mut out[e];
            let w = if upper { w_hi } else { w_lo };
            // w ≥ 0 (validated weights): w·off is least at off's lower end, largest at its upper.
            let o_end = if (w >= 0.0) == above { off_hi } else { off_lo };
            let c = self.sample_end(upper, j, e, above);
            let mut v = out_by(w.mul_add(o_end, c));
            if widen > 0.0 {
                v = out_by(if above { v + widen } else { v - widen });
            }
            if wraps != 0 {
                v = out_by(v + wrap_end(self.cum_sample(upper, n, e)));
            }
            *o = v;
        });
    }

    /// An end (`above`: upper, else lower) of [`CumulativeIntegrals::cum_sample`] at sample
    /// `i`: the stored end for interval sums; for the float form `S ∓ E` rounded to nearest
    /// and moved one float outward (no interval operation).
    fn sample_end(&self, upper: bool, i: usize, e: usize, above: bool) -> f64 {
        let k = i * self.edges + e;
        match &self.prefix {
            Prefix::Sides { lo, hi } => {
                let c = if upper { hi[k] } else { lo[k] };
                if above {
                    c.sup()
                } else {
                    c.inf()
                }
            }
            Prefix::Float { s, err } => {
                if i == 0 {
                    return 0.0;
                }
                let r = err[((i - 1) / BLOCK) * self.edges + e];
                if above {
                    (s[k] + r).next_up()
                } else {
                    (s[k] - r).next_down()
                }
            }
        }
    }

    /// Encloses `∫_{t0}^{t0+T} w_e` for every true `t0 ∈ S` and true window `T ∈ T_iv`
    /// and every signal in the band (enclosed): lower end `Cum_lo(S.inf + T.inf) − Cum_lo(S.sup)`,
    /// upper end `Cum_hi(S.sup + T.sup) − Cum_hi(S.inf)`, by monotonicity of `Cum`; clamped
    /// at ≥ 0.
    pub fn window_integral(&self, s: Interval, t: Interval, out: &mut [Interval]) {
        let m = self.edges;
        let mut a = vec![point(0.0); m];
        let mut b = vec![point(0.0); m];
        let mut c = vec![point(0.0); m];
        let mut d = vec![point(0.0); m];
        // A bound that is not finite (or overflows when T is added) gives the enclosure
        // (−∞, ∞) in `cum_at`, never a panic.
        let lo_end = finite_point(s.inf()) + finite_point(t.inf());
        let hi_end = finite_point(s.sup()) + finite_point(t.sup());
        self.cum_at(false, finite_point(lo_end.inf()), &mut a);
        self.cum_at(false, finite_point(s.sup()), &mut b);
        self.cum_at(true, finite_point(hi_end.sup()), &mut c);
        self.cum_at(true, finite_point(s.inf()), &mut d);
        for e in 0..m {
            let lo = (a[e] - b[e]).inf().max(0.0);
            let hi = (c[e] - d[e]).sup().max(lo);
            out[e] = iv(lo, hi);
        }
    }
}

/// A time located on the sample grid ([`CumulativeIntegrals::locate`]).
struct Located {
    /// `X − t_j` (after the wraps), enclosed.
    off: Interval,
    /// The segment.
    j: usize,
    /// `2Wd ≥ 0`, rounded up: what the true `Cum` may differ from segment `j`'s affine piece.
    widen: f64,
    /// Whole periods taken off (`Cum` gains `wraps · C_N`).
    wraps: i64,
}

/// `[x, x]` for a finite `x`, the whole line otherwise.
fn finite_point(x: f64) -> Interval {
    if x.is_finite() {
        point(x)
    } else {
        Interval::ENTIRE
    }
}
