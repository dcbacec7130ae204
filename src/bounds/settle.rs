//! `settle`: the worst-case settling time `T*(ε) = sup_s min{θ : ‖Φ(s + θ, s)‖ ≤ ε on 1⊥}` of
//! the disagreement, searched in floating point on the grid of [`crate::rigor::settle`] and
//! proved there (only its `proves_below` and `verify_lower`'s parts make the claim).
//!
//! **Search.** For each start cell `q` the first grid point `D(q)` whose product `Φ(τ_D, τ_q)`
//! has a float norm estimate (plus the enclosure's radius) below `ε`; `D` is non-decreasing in
//! `q` (a later start has fewer factors), so one pass of two pointers over a sliding window
//! finds all of them with amortised O(1) GEMMs per cell. The proposal is
//! `upper = max_q (τ_{D(q)} − τ_{q−1})` (on a finite horizon, the cells from which `ε` is not
//! reached before `t_N` add `t_N − τ_{q−1}`).
//!
//! **Cover.** `upper` is then proved for every cell, but not by one proof per cell: a proof
//! of `‖Φ(τ_j, τ_q′)‖ ≤ ε` covers every earlier cell `q ≤ q′` with `τ_j ≤ τ_{q−1} + upper`
//! (monotonicity: `Φ(t, s) = Φ(t, τ_j) Φ(τ_j, τ_q′) Φ(τ_q′, s)`, the outer factors
//! contractions on `1⊥`), so the first uncovered cell is proved at `D(q′)` for the latest `q′`
//! that still covers it. The cover runs along the search, on the products the search has just
//! formed, with the running maximum in place of `upper` (smaller, so covering under it covers
//! under the claim). Only the cells whose own settling time is near the worst need a proof
//! each (on tier2, a few hundred proofs for 4 × 10⁴ cells). A proof that fails there is
//! replaced by one per cell from its own `D(q)` on, which may raise `upper`. The checker's
//! `verify_upper` tests each cell at the last grid point within `upper`, at or after these,
//! where the true norm is smaller still.
//!
//! **Lower end.** `lower = τ_j − τ_q` for the last `j < D(q)` whose norm is proved above `ε`
//! (one vector), at the cell where that is largest. Both ends are within about two grid steps
//! of `T*`, so a second pass on a finer grid (each hold cut into `K` parts) is run when the
//! first leaves `upper > 1.015·lower`.

use inari::Interval;
use rayon::prelude::*;

use crate::model::decimal::next_up;
use crate::model::Graph;
use crate::rigor::mr::NonNegMr;
use crate::rigor::scalar::point;
use crate::rigor::settle::{
    lower_by_product, lower_window, norm_below, norm_estimate_frobenius, proves_below, SettleGrid,
    Sliding, MAX_SUBSTEPS,
};
use crate::rigor::transition::HeldFactors;
use crate::rigor::window::CumulativeIntegrals;

/// A proved settling time: `T*(eps) ∈ [lower, upper]` on the grid with `substeps` parts per
/// hold; `below` the grid points of the lower end's proof.
#[derive(Clone, Debug, PartialEq)]
pub struct SettleTime {
    pub eps: f64,
    pub lower: f64,
    pub upper: f64,
    pub substeps: usize,
    pub below: Option<(usize, usize)>,
}

/// The work a settling-time search may do.
#[derive(Clone, Copy, Debug)]
pub struct SettleBudget {
    /// Most `(n³ + 2000) ×` grid steps of one search and its proofs.
    pub work: f64,
    /// Most `n × n` products kept by the sliding window.
    pub cap: usize,
}

/// The target ratio `upper / lower` below which no finer grid is tried.
const TIGHT: f64 = 1.015;

/// Relative margin of the float estimate below `ε` before a cell counts as settled.
const MARGIN: f64 = 1e-6;

/// The settling times for each `ε` (in parallel, each deterministic): `Err` says why no
/// claim is made for that `ε`.
pub fn settle_times(
    graph: &Graph,
    cum: &CumulativeIntegrals,
    gain: Interval,
    factors: &HeldFactors,
    eps: &[f64],
    budget: SettleBudget,
) -> Vec<Result<SettleTime, String>> {
    eps.par_iter()
        .map(|&e| settle_time(graph, cum, gain, factors, e, budget))
        .collect()
}

/// One `ε` (module doc).
pub fn settle_time(
    graph: &Graph,
    cum: &CumulativeIntegrals,
    gain: Interval,
    factors: &HeldFactors,
    eps: f64,
    budget: SettleBudget,
) -> Result<SettleTime, String> {
    if !(eps > 0.0 && eps < 1.0) {
        return Err(format!("ε = {eps} is not in (0, 1)"));
    }
    let n3 = (graph.n() as f64).powi(3) + 2000.0;
    let steps = budget.work / n3;
    let coarse = SettleGrid::new(graph, cum, gain, 1, factors.get())?;
    let (d, proved) = search(&coarse, eps, steps, budget.cap)?;
    let mut best = prove(&coarse, eps, (&d, proved), budget)?;
    if best.lower > 0.0 && best.upper > TIGHT * best.lower {
        // About two grid steps separate the ends: cut each hold so that they are ≤ 1 % apart.
        let k = (200.0 * coarse.max_step() / best.lower).ceil();
        let k = if k.is_finite() {
            (k as usize).clamp(2, MAX_SUBSTEPS)
        } else {
            MAX_SUBSTEPS
        };
        let cells = (cum.segments() * k) as f64;
        if 3.0 * cells + best.upper / coarse.min_step() * k as f64 <= steps {
            let fine = SettleGrid::new(graph, cum, gain, k, None)?;
            if let Ok((d, proved)) = search(&fine, eps, steps, budget.cap) {
                if let Ok(t) = prove(&fine, eps, (&d, proved), budget) {
                    if t.upper < best.upper {
                        best = t;
                    }
                }
            }
        }
    }
    Ok(best)
}

/// `D(q)` for `q = 1 … NK` (index `q − 1`; `None`: not reached before `t_N`) by the float
/// estimate (module doc, "Search"), and the upper end proved for every reached cell by the
/// cover that runs along ([`Cover`]); `Err` beyond `steps` grid steps.
fn search(
    grid: &SettleGrid<'_>,
    eps: f64,
    steps: f64,
    cap: usize,
) -> Result<(Vec<Option<usize>>, f64), String> {
    let m = grid.cells();
    let periodic = grid.periodic();
    let target = eps * (1.0 - MARGIN);
    let mut sl = Sliding::new(grid, 1, cap);
    let mut d = Vec::with_capacity(m);
    let mut cover = Cover::new(grid, eps, steps);
    let mut taken = 0.0;
    // The power iteration's vector, carried from one test to the next (a warm start).
    let n = grid.n();
    let mut v = nalgebra::DVector::from_fn(n, |i, _| ((i * 7919 % 13) as f64) - 6.0);
    for q in 1..=m {
        if sl.hi() <= q {
            sl.move_to(sl.lo(), q + 1)?;
            taken += 1.0;
        }
        sl.move_to(q, sl.hi())?;
        loop {
            // The power iteration spares an n³ product where n is large; for a few agents the
            // product is formed first and the power iteration runs on it.
            let small = n <= DIRECT_TEST_N;
            let settled = if small || maybe_below(&sl, &mut v, target) {
                let phi = sl.product();
                let slack = slack(&phi);
                // The Frobenius norm (an upper estimate, O(n²)) spares the O(n³) spectral
                // estimate where one singular value dominates.
                (norm_estimate_frobenius(&phi) + slack <= target
                    || ((!small || maybe_below_product(&phi.mid, &mut v, target))
                        && norm_below(&phi, target - slack)))
                .then_some(phi)
            } else {
                None
            };
            if let Some(phi) = settled {
                d.push(Some(sl.hi()));
                cover.settled(q, sl.hi(), phi, &d)?;
                break;
            }
            if !periodic && sl.hi() >= m {
                d.push(None);
                break;
            }
            sl.push();
            taken += 2.0; // the push, and its share of the front's rebuild
            if (sl.hi() - sl.lo()) % 64 == 0 {
                // Every 64 steps: is the radius alone already above ε? It only grows with
                // the window, so no longer window could be proved to settle.
                let phi = sl.product();
                if phi.rel + phi.abs * grid.n() as f64 > eps || !phi.is_bounded() {
                    return Err(format!(
                        "the enclosure of the products is wider than ε after {} grid steps \
                         (relative radius {:e}, absolute {:e}): the settling time cannot be \
                         proved at this precision",
                        sl.hi() - sl.lo(),
                        phi.rel,
                        phi.abs
                    ));
                }
            }
            if taken > steps {
                return Err(format!(
                    "the settling time needs more than {steps:.0} grid steps (limit \
                     settle_work; raise it with --limit settle_work=N)"
                ));
            }
        }
    }
    let proved = cover.finish(&d)?;
    Ok((d, proved))
}

/// The cover of the upper end (module doc, "Cover"), run along the search: the cells
/// `first …` are not yet covered; `held` is the product `Φ(τ_j, τ_q′)` of the latest cell
/// `q′` whose float point `j = D(q′)` covers `first` under the running proposal `upper`
/// (`τ_j ≤ τ_{first−1} + upper`). When the next cell's point no longer covers `first`, the
/// held product is proved (`proves_below`), covering `first … q′` at once. The running
/// `upper` never exceeds the final proposal, so every cell covered under it is covered under
/// the claim. A proof that fails is replaced by one per cell from its own float point on
/// ([`prove_alone`]), which may raise `proved`.
struct Cover<'g, 'c> {
    grid: &'g SettleGrid<'c>,
    eps: f64,
    upper: f64,
    proved: f64,
    first: usize,
    held: Option<(usize, NonNegMr)>,
    steps: f64,
    taken: f64,
}

impl<'g, 'c> Cover<'g, 'c> {
    fn new(grid: &'g SettleGrid<'c>, eps: f64, steps: f64) -> Self {
        Cover {
            grid,
            eps,
            upper: 0.0,
            proved: 0.0,
            first: 1,
            held: None,
            steps,
            taken: 0.0,
        }
    }

    /// Cell `q` settles (in floats) at `j` with product `phi`; `d` holds `D(1 … q)`.
    fn settled(
        &mut self,
        q: usize,
        j: usize,
        phi: NonNegMr,
        d: &[Option<usize>],
    ) -> Result<(), String> {
        self.upper = self.upper.max(reach(self.grid, q - 1, j, false));
        if reach(self.grid, self.first - 1, j, false) > self.upper {
            self.flush(d)?;
        }
        // `q` covers itself (`upper` includes its own reach), hence `first ≤ q` here.
        self.held = Some((q, phi));
        Ok(())
    }

    /// Proves the held product, covering `first …` its cell.
    fn flush(&mut self, d: &[Option<usize>]) -> Result<(), String> {
        let Some((last, phi)) = self.held.take() else {
            return Ok(());
        };
        if !proves_below(&phi, self.eps) {
            for q in self.first..=last {
                // A cell the float search did not see settle lies at or after the first such
                // cell, whose strict reach to t_N the claim includes ([`prove`]).
                let Some(from) = d[q - 1] else { continue };
                let (j, work) = prove_alone(self.grid, self.eps, q, from, self.steps - self.taken)?;
                self.taken += work;
                self.proved = self.proved.max(reach(self.grid, q - 1, j, false));
            }
        }
        self.first = last + 1;
        Ok(())
    }

    /// Proves what is held; returns the largest time a fallback proof needed (0 if none).
    fn finish(mut self, d: &[Option<usize>]) -> Result<f64, String> {
        self.flush(d)?;
        Ok(self.proved)
    }
}

/// Steps back from a cell's last unsettled point searched for one whose norm is proved above
/// `ε` (the search's margin and slack may leave the last few below it in truth).
const LOWER_BACK: usize = 32;

/// Up to this many agents the search forms each window's product first and runs the power
/// iteration on it ([`maybe_below_product`]), rather than [`maybe_below`]'s six
/// matrix–vector products through the sliding window, which cost more than one `n × n`
/// product there.
const DIRECT_TEST_N: usize = 8;

/// The largest `j' ≤ j` (at most [`LOWER_BACK`] below it) with `‖Φ(τ_j', τ_q)‖ > ε` proved
/// by the checker's own test ([`verify_lower`](crate::rigor::settle::verify_lower)), or
/// `None`: the product up to `j − LOWER_BACK` once, then one factor at a time.
fn last_above(
    grid: &SettleGrid<'_>,
    eps: f64,
    q: usize,
    j: usize,
    cap: usize,
) -> Option<(usize, usize)> {
    let from = j.saturating_sub(LOWER_BACK).max(q + 1);
    let mut phi = NonNegMr::identity(grid.n());
    for k in q..from {
        phi = grid.factor(k).mul(&phi);
    }
    let mut found = None;
    for end in from..=j {
        if end > from {
            phi = grid.factor(end - 1).mul(&phi);
        }
        // The checker's own test on the product it forms: from the identity, one factor at a
        // time from `q`, as here (`verify_lower`), so the same floats.
        if lower_by_product(&phi, eps, (q, end)).is_ok() {
            found = Some(end);
        } else if found.is_some() {
            break;
        }
    }
    let end = found?;
    // And the checker's checks of the window and the span (`verify_lower` before its product).
    let span = (grid.time(end) - grid.time(q)).inf().max(0.0);
    lower_window(grid, eps, span, (q, end), cap)
        .ok()
        .map(|_| (q, end))
}

/// What the enclosure's radius may add to the norm the proof can show (a float proposal):
/// `|Φ − M| ≤ rM + aJ`, `‖M‖₂ ≈ 1` for a doubly stochastic product, `‖aJ‖₂ = na`, with a
/// factor 4 for the change to the coordinates of `1⊥` and the proof's own roundings.
fn slack(phi: &crate::rigor::mr::NonNegMr) -> f64 {
    4.0 * (phi.rel + phi.abs * phi.rows() as f64)
}

/// False when a few steps of power iteration on `(PMP)ᵀ(PMP)` (`M` the float product of the
/// window, `P = I − 11ᵀ/n`; matrix–vector products only) already show a Rayleigh quotient
/// above `target²`: the window surely (in floats) does not settle, and no `n³` work is spent
/// on it. True otherwise (the caller then estimates the norm in full). `v` is the warm start.
fn maybe_below(
    sl: &Sliding<'_, SettleGrid<'_>>,
    v: &mut nalgebra::DVector<f64>,
    target: f64,
) -> bool {
    power_below(|x, transpose| sl.apply_mid(x, transpose), v, target)
}

/// [`maybe_below`] on a product already formed (its float midpoint `m`).
fn maybe_below_product(
    m: &nalgebra::DMatrix<f64>,
    v: &mut nalgebra::DVector<f64>,
    target: f64,
) -> bool {
    power_below(
        |x, transpose| if transpose { m.tr_mul(x) } else { m * x },
        v,
        target,
    )
}

/// The power iteration of [`maybe_below`], with `apply(x, false) = Mx` and
/// `apply(x, true) = Mᵀx`.
fn power_below(
    apply: impl Fn(&nalgebra::DVector<f64>, bool) -> nalgebra::DVector<f64>,
    v: &mut nalgebra::DVector<f64>,
    target: f64,
) -> bool {
    let centre = |x: &mut nalgebra::DVector<f64>| {
        let mean = x.mean();
        x.add_scalar_mut(-mean);
    };
    for _ in 0..3 {
        // Scale by the largest entry before centring: on a strongly contracting window `v`
        // is tiny, and centring subnormal numbers loses the cancellation (the vector left
        // is not ⊥ 1, and its norm is then not the window's).
        let amax = v.amax();
        if !(amax > 0.0 && amax.is_finite()) {
            return true;
        }
        *v /= amax;
        centre(v);
        let norm = v.norm();
        if !(norm > 0.0 && norm.is_finite()) {
            return true;
        }
        *v /= norm;
        // Centred too: the float product's column sums are 1 only to rounding, and the
        // part of `Mv` along 1 that this leaks would dominate below ‖M‖ ≈ 1e-16.
        let mut w = apply(v, false);
        centre(&mut w);
        let r = w.norm_squared();
        if r > target * target {
            return false;
        }
        if !(r > 0.0) {
            return true;
        }
        *v = apply(&(w / r.sqrt()), true);
    }
    true
}

/// The first `j ≥ from` with `‖Φ(τ_j, τ_q)‖ ≤ ε` proved (the product formed afresh, then
/// one factor at a time), and the grid steps spent; `Err` past the horizon or `steps`.
fn prove_alone(
    grid: &SettleGrid<'_>,
    eps: f64,
    q: usize,
    from: usize,
    steps: f64,
) -> Result<(usize, f64), String> {
    let mut phi = NonNegMr::identity(grid.n());
    let mut taken = 0.0;
    for k in q..from {
        phi = grid.factor(k).mul(&phi);
        taken += 1.0;
    }
    let mut j = from;
    loop {
        if proves_below(&phi, eps) {
            return Ok((j, taken));
        }
        if !grid.periodic() && j >= grid.cells() {
            return Err(format!(
                "‖Φ(τ_j, τ_{q})‖ ≤ ε on 1⊥ is not proved for any j from {from} (where the \
                 float estimate has it settled) to the horizon"
            ));
        }
        if taken > steps {
            return Err(format!(
                "‖Φ(τ_j, τ_{q})‖ ≤ ε on 1⊥ is not proved for any j from {from} (where the \
                 float estimate has it settled) to {j}: more grid steps are needed than the \
                 limit settle_work allows (raise it with --limit settle_work=N)"
            ));
        }
        phi = grid.factor(j).mul(&phi);
        j += 1;
        taken += 1.0;
    }
}

/// The smallest float `u` with `sup τ_to ≤ inf(τ_from + u)` (or, `strict`,
/// `inf(τ_from + u) > sup τ_to`): the time a claim must allow from the start of cell
/// `from + 1` to the grid point `to`.
fn reach(grid: &SettleGrid<'_>, from: usize, to: usize, strict: bool) -> f64 {
    let (a, b) = (grid.time(from), grid.time(to));
    let mut u = (b - a).sup().max(0.0);
    let ok = |u: f64| {
        let r = (a + point(u)).inf();
        if strict {
            r > b.sup()
        } else {
            r >= b.sup()
        }
    };
    while !ok(u) {
        u = next_up(u);
    }
    u
}

/// Proves the ends from `d` (module doc): the upper end for every cell, the lower end at the
/// cell where it is largest (first of the best four that proves), else 0.
fn prove(
    grid: &SettleGrid<'_>,
    eps: f64,
    (d, proved): (&[Option<usize>], f64),
    budget: SettleBudget,
) -> Result<SettleTime, String> {
    let m = grid.cells();
    let reach = |from: usize, to: usize, strict: bool| reach(grid, from, to, strict);
    let mut upper = 0.0f64;
    for (i, dq) in d.iter().enumerate() {
        let q = i + 1;
        match dq {
            Some(j) => upper = upper.max(reach(q - 1, *j, false)),
            None => {
                if q == 1 {
                    return Err(
                        "ε is not reached from the first sample before the horizon ends".into(),
                    );
                }
                upper = upper.max(reach(q - 1, m, true));
                break; // later cells start later: the same bound covers them
            }
        }
    }
    // The float proposal, and what the cover proved (at least as large where a proof needed
    // a later grid point than the float estimate).
    let upper = upper.max(proved);
    // The lower end: the cells whose last unsettled point lies farthest from their start.
    let mut cands: Vec<(f64, usize, usize)> = d
        .iter()
        .enumerate()
        .filter_map(|(i, dq)| {
            let q = i + 1;
            let j = (*dq)?.checked_sub(1)?;
            (j > q).then(|| ((grid.time(j) - grid.time(q)).inf(), q, j))
        })
        .collect();
    cands.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    let below = cands
        .iter()
        .take(4)
        .find_map(|&(_, q, j)| last_above(grid, eps, q, j, budget.cap));
    let (lower, below) = match below {
        Some((q, j)) => ((grid.time(j) - grid.time(q)).inf().max(0.0), Some((q, j))),
        None => (0.0, None),
    };
    Ok(SettleTime {
        eps,
        lower,
        upper,
        substeps: grid.substeps,
        below,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::load_network;

    /// The paper fixture's held factors, gain and integrals.
    fn paper() -> (crate::model::Network, CumulativeIntegrals) {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let net = load_network(&root.join("fixtures/paper-4-agents/network.toml")).unwrap();
        let cum = CumulativeIntegrals::new(&net.signals);
        (net, cum)
    }

    /// The float norm of `Φ` on `1⊥` (an independent check: nalgebra's SVD of the midpoint
    /// between centring projections).
    fn float_norm(phi: &NonNegMr) -> f64 {
        let n = phi.rows();
        let p =
            nalgebra::DMatrix::from_fn(n, n, |i, j| f64::from(u8::from(i == j)) - 1.0 / n as f64);
        (&p * &phi.mid * &p).singular_values().max()
    }

    /// `prove_alone` returns the first grid point from `from` on whose product is proved
    /// below `ε`, and counts one step per factor; its product is below `ε` in floats too, and
    /// the point before it is not proved.
    #[test]
    fn prove_alone_is_the_first_proved_point() {
        let (net, cum) = paper();
        let grid = SettleGrid::new(&net.graph, &cum, net.gain.enclosure, 1, None).unwrap();
        let eps = 0.1;
        for q in [1, 7, 500] {
            let (j, taken) = prove_alone(&grid, eps, q, q + 1, 1e9).unwrap();
            assert_eq!(taken, (j - q) as f64, "q = {q}");
            let mut phi = NonNegMr::identity(grid.n());
            let mut prev = None;
            for k in q..j {
                prev = Some(phi.clone());
                phi = grid.factor(k).mul(&phi);
            }
            assert!(proves_below(&phi, eps), "q = {q}, j = {j}");
            assert!(float_norm(&phi) <= eps, "q = {q}");
            if j > q + 1 {
                assert!(
                    !proves_below(&prev.unwrap(), eps),
                    "q = {q}: {j} is not the first"
                );
            }
            // Past the work limit: refused, naming it.
            let e = prove_alone(&grid, eps, q, q + 1, 3.0).unwrap_err();
            assert!(e.contains("settle_work"), "{e}");
        }
    }

    /// A cover proof that fails (here: the product handed over is the identity, whose norm on
    /// `1⊥` is 1) falls back to one proof per cell from the cell's own float point, and the
    /// time it reports is the largest reach of those proofs.
    #[test]
    fn a_failed_cover_proof_falls_back_to_each_cell() {
        let (net, cum) = paper();
        let grid = SettleGrid::new(&net.graph, &cum, net.gain.enclosure, 1, None).unwrap();
        let eps = 0.1;
        let (d, _) = search(&grid, eps, 1e9, 1 << 20).unwrap();
        let cells = 40;
        let mut cover = Cover::new(&grid, eps, 1e9);
        let identity = NonNegMr::identity(grid.n());
        for q in 1..=cells {
            cover
                .settled(q, d[q - 1].unwrap(), identity.clone(), &d[..q])
                .unwrap();
        }
        let proved = cover.finish(&d[..cells]).unwrap();
        let expected = (1..=cells)
            .map(|q| {
                let (j, _) = prove_alone(&grid, eps, q, d[q - 1].unwrap(), 1e9).unwrap();
                reach(&grid, q - 1, j, false)
            })
            .fold(0.0f64, f64::max);
        assert!(proved > 0.0, "the fallback ran");
        assert_eq!(proved, expected);
        // And it is no less than what the float points themselves reach.
        let float = (1..=cells)
            .map(|q| reach(&grid, q - 1, d[q - 1].unwrap(), false))
            .fold(0.0f64, f64::max);
        assert!(proved >= float);
    }
}
