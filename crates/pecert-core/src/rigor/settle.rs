//! Settling times of the disagreement `δ = x − mean(x)·1`: the time grid, ordered products of
//! held factors over a sliding window of it, and the two norm proofs on `1⊥`
//! (docs/design.md, "Settling times").
//!
//! **Monotonicity.** Each held factor `exp(−kθL)` (`L` a weighted Laplacian with weights
//! `≥ 0`, `θ ≥ 0`) is symmetric positive semi-definite with largest eigenvalue 1, fixes `1`
//! and maps `1⊥` into itself, so its 2-norm on `1⊥` is at most 1. Hence for
//! `s ≤ s′ ≤ t′ ≤ t`, `Φ(t, s) = Φ(t, t′) Φ(t′, s′) Φ(s′, s)` and
//! `‖Φ(t, s)‖ ≤ ‖Φ(t′, s′)‖` (norms on `1⊥` here and below). This holds for the true
//! transitions, partial holds included; no enclosure of a partial hold is needed.
//!
//! **Grid.** With `K = substeps`, `τ_q = t_i + r·h_i/K` for `q = iK + r`, `0 ≤ r < K`,
//! `h_i = t_{i+1} − t_i`, and `τ_{NK} = t_N` (real numbers; [`SettleGrid::time`] encloses
//! them). For periodic signals `τ_{q + NK} = τ_q + τ`. The factor `F_q = exp(−k(h_i/K)L_i)`
//! maps `δ(τ_q)` to `δ(τ_{q+1})` ([`SettleGrid::factor`], enclosed by
//! [`segment_part_factors`]).
//!
//! **Upper claim** ([`verify_upper`]). Suppose that for every start cell `[τ_{q−1}, τ_q]`,
//! `q = 1 … NK`, some grid point `τ_j` with `τ_j ≤ τ_{q−1} + U` has `‖Φ(τ_j, τ_q)‖ ≤ ε`, or
//! (finite horizon) `τ_{q−1} + U > t_N`. Then `‖δ(t)‖ ≤ ε‖δ(s)‖` whenever `t − s ≥ U`: for
//! `s` in cell `q`, `[τ_q, τ_j] ⊆ [s, t]`, and monotonicity applies (on a finite horizon, a
//! cell of the second kind has no `t ≤ t_N` with `t − s ≥ U`). The cells cover `[t_0, t_N]`,
//! and for periodic signals every real `s` (the signals, hence `Φ`, are `τ`-periodic).
//!
//! **Lower claim** ([`verify_lower`]). If `‖Φ(τ_j, τ_q)‖ > ε`, then for `s = τ_q` and every
//! `θ ≤ τ_j − τ_q`, `‖Φ(s + θ, s)‖ ≥ ‖Φ(τ_j, τ_q)‖ > ε`: the worst-case settling time exceeds
//! `τ_j − τ_q`.
//!
//! **Norms.** `Φ` acts on the coordinates `z` of `1⊥` (`δ = Qz`, `Q = [I; −1ᵀ]`) as
//! `A = [I 0]ΦQ` with `‖δ‖² = zᵀG₀z`, `G₀ = QᵀQ = I + 11ᵀ` (as `rigor::transition` does), so
//! `‖Φ‖ ≤ ε` on `1⊥` is `AᵀG₀A ⪯ ε²G₀`. [`proves_below`] proves it first for the float
//! midpoint alone, with the enclosure's radius added to the norm by the triangle inequality
//! ([`proves_below_direct`]: one float GEMM with a proved error bound, then Rump's verified
//! Cholesky), and where that fails for every member of the enclosure in midpoint–radius
//! arithmetic ([`proves_below_gram`], weaker for small `ε`: the radius enters the Gram matrix).
//! `‖Φ‖ > ε` is shown by one vector: `‖ΦQz‖² > ε²·zᵀG₀z` in interval arithmetic for every
//! member of the enclosure (the true `Φ` is one).

use inari::Interval;

use crate::model::Graph;

use super::chain::segment_part_factors;
use super::eigen::sym_eigen;
use nalgebra::DMatrix;

use super::cholesky::{float_cholesky, prove_pd_float, prove_pd_shifted};
use super::mr::{add_up, gamma, spacing, up, MrMatrix, NonNegMr, ETA, U};
use super::scalar::point;
use super::window::CumulativeIntegrals;

/// Finest grid a certificate may ask for: parts per hold interval.
pub const MAX_SUBSTEPS: usize = 256;

/// The time grid of a settling-time proof and its factors (module doc, "Grid").
pub struct SettleGrid<'c> {
    pub cum: &'c CumulativeIntegrals,
    /// `K`: equal parts per hold interval.
    pub substeps: usize,
    /// One factor per segment: `exp(−k(h_i/K)L_i)`, enclosed.
    factors: std::borrow::Cow<'c, [NonNegMr]>,
    n: usize,
}

impl<'c> SettleGrid<'c> {
    /// The grid with `substeps` parts per hold; for `substeps = 1` the segment factors
    /// `cached` are used when given (they are the same enclosures).
    pub fn new(
        graph: &Graph,
        cum: &'c CumulativeIntegrals,
        gain: Interval,
        substeps: usize,
        cached: Option<&'c [NonNegMr]>,
    ) -> Result<SettleGrid<'c>, String> {
        if substeps == 0 {
            return Err("substeps must be at least 1".into());
        }
        let factors = match cached {
            Some(f) if substeps == 1 && f.len() == cum.segments() => std::borrow::Cow::Borrowed(f),
            _ => std::borrow::Cow::Owned(segment_part_factors(graph, cum, gain, substeps)?),
        };
        Ok(SettleGrid {
            cum,
            substeps,
            factors,
            n: graph.n(),
        })
    }

    /// `NK`: the start cells of one period (or of the horizon).
    pub fn cells(&self) -> usize {
        self.cum.segments() * self.substeps
    }

    pub fn periodic(&self) -> bool {
        self.cum.period.is_some()
    }

    /// Agents `n`.
    pub fn n(&self) -> usize {
        self.n
    }

    /// `τ_q`, enclosed. For finite horizons `q ≤ NK`.
    pub fn time(&self, q: usize) -> Interval {
        let m = self.cells();
        let (wraps, r) = if q == m && !self.periodic() {
            (0, m)
        } else {
            (q / m, q % m)
        };
        let (seg, sub) = (r / self.substeps, r % self.substeps);
        let times = &self.cum.times;
        let mut t = times[seg];
        if sub > 0 {
            let h = times[seg + 1] - times[seg];
            t = t + point(sub as f64) * (h / point(self.substeps as f64));
        }
        if wraps > 0 {
            let tau = self.cum.period.expect("wraps only for periodic signals");
            t = t + point(wraps as f64) * tau;
        }
        t
    }

    /// `F_q`, the factor from `τ_q` to `τ_{q+1}` (enclosed).
    pub fn factor(&self, q: usize) -> &NonNegMr {
        &self.factors[(q % self.cells()) / self.substeps]
    }

    /// A lower bound on every grid step `τ_{q+1} − τ_q` (0 when one may be empty).
    pub fn min_step(&self) -> f64 {
        let times = &self.cum.times;
        let k = point(self.substeps as f64);
        (0..self.cum.segments())
            .map(|i| ((times[i + 1] - times[i]) / k).inf().max(0.0))
            .fold(f64::INFINITY, f64::min)
    }

    /// An upper bound on every grid step.
    pub fn max_step(&self) -> f64 {
        let times = &self.cum.times;
        let k = point(self.substeps as f64);
        (0..self.cum.segments())
            .map(|i| ((times[i + 1] - times[i]) / k).sup())
            .fold(0.0, f64::max)
    }
}

/// Where a [`Sliding`] window takes its factors: `F_q` maps the state at grid point `q` to
/// the one at `q + 1`.
pub trait Factors {
    fn factor(&self, q: usize) -> &NonNegMr;
    /// The dimension `n` of the factors.
    fn dim(&self) -> usize;
}

impl Factors for SettleGrid<'_> {
    fn factor(&self, q: usize) -> &NonNegMr {
        SettleGrid::factor(self, q)
    }
    fn dim(&self) -> usize {
        self.n
    }
}

impl Factors for [NonNegMr] {
    fn factor(&self, q: usize) -> &NonNegMr {
        &self[q]
    }
    fn dim(&self) -> usize {
        self.first().map_or(0, |f| f.rows())
    }
}

/// The products `Φ(τ_hi, τ_lo)` of consecutive grid factors over a window `[lo, hi]` whose
/// ends only move forward, by the two-stack queue: `back = Φ(τ_hi, τ_pivot)` grows by one
/// GEMM per step of `hi`, `front[i − base] = Φ(τ_pivot, τ_i)` for `lo ≤ i < pivot` is rebuilt
/// (one GEMM per entry) when `lo` reaches the pivot, so each product costs amortised O(1)
/// GEMMs. Every product is an enclosure ([`NonNegMr::mul`]).
pub struct Sliding<'g, G: Factors + ?Sized> {
    grid: &'g G,
    lo: usize,
    hi: usize,
    pivot: usize,
    base: usize,
    front: Vec<NonNegMr>,
    back: NonNegMr,
    /// Most entries of `front` allowed (memory bound).
    cap: usize,
}

impl<'g, G: Factors + ?Sized> Sliding<'g, G> {
    /// The empty window `[start, start]` (its product is `I`); `front` holds at most `cap`
    /// matrices.
    pub fn new(grid: &'g G, start: usize, cap: usize) -> Self {
        Sliding {
            grid,
            lo: start,
            hi: start,
            pivot: start,
            base: start,
            front: Vec::new(),
            back: NonNegMr::identity(grid.dim()),
            cap,
        }
    }

    pub fn lo(&self) -> usize {
        self.lo
    }

    pub fn hi(&self) -> usize {
        self.hi
    }

    /// `hi ← hi + 1`.
    pub fn push(&mut self) {
        self.back = self.grid.factor(self.hi).mul(&self.back);
        self.hi += 1;
    }

    /// `lo ← lo + 1` (requires `lo < hi`); `Err` when the rebuilt front would exceed the cap.
    pub fn pop(&mut self) -> Result<(), String> {
        assert!(self.lo < self.hi, "pop of an empty window");
        if self.lo == self.pivot {
            let len = self.hi - self.lo;
            if len > self.cap {
                return Err(format!(
                    "a settling window of {len} grid steps exceeds the memory bound of {} \
                     n×n products",
                    self.cap
                ));
            }
            let mut front = Vec::with_capacity(len);
            let mut p = NonNegMr::identity(self.grid.dim());
            for i in (self.lo..self.hi).rev() {
                p = p.mul(self.grid.factor(i));
                front.push(p.clone());
            }
            front.reverse();
            self.front = front;
            self.base = self.lo;
            self.pivot = self.hi;
            self.back = NonNegMr::identity(self.grid.dim());
        }
        self.lo += 1;
        Ok(())
    }

    /// Moves the window to `[lo, hi]` (both at least the current ends, `lo ≤ hi`).
    pub fn move_to(&mut self, lo: usize, hi: usize) -> Result<(), String> {
        while self.hi < hi {
            self.push();
        }
        while self.lo < lo {
            self.pop()?;
        }
        Ok(())
    }

    /// `M v` and `Mᵀ v` for the float midpoint `M` of `Φ(τ_hi, τ_lo)`, by matrix–vector
    /// products with the two stacks (O(n²), no product formed; a proposal).
    pub fn apply_mid(&self, v: &nalgebra::DVector<f64>, transpose: bool) -> nalgebra::DVector<f64> {
        let front = (self.lo != self.pivot).then(|| &self.front[self.lo - self.base].mid);
        let back = &self.back.mid;
        if transpose {
            let u = back.tr_mul(v);
            match front {
                Some(f) => f.tr_mul(&u),
                None => u,
            }
        } else {
            let u = match front {
                Some(f) => f * v,
                None => v.clone(),
            };
            back * u
        }
    }

    /// `Φ(τ_hi, τ_lo)`, enclosed.
    pub fn product(&self) -> NonNegMr {
        if self.lo == self.pivot {
            self.back.clone()
        } else {
            self.back.mul(&self.front[self.lo - self.base])
        }
    }
}

/// Proves `‖Φ‖₂ ≤ eps` on `1⊥` for the true transition `Φ` enclosed by `phi` (module doc,
/// "Norms"): [`proves_below_direct`], and where that fails [`proves_below_gram`] (the test of
/// format 1.0's first checkers, kept so that every certificate they accepted is accepted).
pub fn proves_below(phi: &NonNegMr, eps: f64) -> bool {
    proves_below_direct(phi, eps) || proves_below_gram(phi, eps)
}

/// Proves `‖Φ‖₂ ≤ eps` on `1⊥` for every member `Φ` of `phi = ⟨M, r, a⟩` by the triangle
/// inequality around the float midpoint: `‖Φδ‖ ≤ ‖Mδ‖ + ‖(Φ − M)δ‖`, with
/// `‖Φ − M‖₂ ≤ ‖rM + aJ‖₂ ≤ ρ_R = r·√(‖M‖₁‖M‖_∞) + n·a` (the spectral norm is monotone on
/// non-negative matrices and `|Φ − M| ≤ rM + aJ`), and `‖Mδ‖ ≤ ε′‖δ‖` on `1⊥` for
/// `ε′ = ε − ρ_R` proved for the point matrix `M`:
/// 1. `B̂ = fl(MQ)` (`b̂_ib = fl(m_ib − m_i,n−1)`; a difference's rounding error is at most
///    `u|fl(·)|`, and it is exact when subnormal: `|B − B̂| ≤ u|B̂|` entrywise, so
///    `‖BᵀB − B̂ᵀB̂‖₂ ≤ (2u + u²)‖B̂‖_F²`);
/// 2. `Ĉ = fl(B̂ᵀB̂)` by a float GEMM in any order, its lower triangle taken for both halves
///    (each entry is a computed dot product): Lemma D of [`super::mr`] gives
///    `|Ĉ − B̂ᵀB̂| ≤ γ_n|B̂|ᵀ|B̂| + nηJ`, and `‖|B̂|ᵀ|B̂|‖₂ ≤ ‖B̂‖_F²`;
/// 3. `Ŝ = fl(eG₀ − Ĉ)` for a float `e ≤ ε′²` (`eG₀` exact: entries `e` and `2e`), each
///    entry within `u|ŝ_ij|` of the exact difference, so within `u‖Ŝ‖_F` in norm;
/// 4. Rump's test ([`prove_pd_shifted`]) of `Ŝ` with the radius
///    `ρ = (γ_n + 2u + u²)‖B̂‖_F² + m·nη + u‖Ŝ‖_F` (every term rounded up; the Frobenius
///    norms bounded by Lemma D for the non-negative sums of squares).
///
/// Then `eG₀ − BᵀB ≻ 0`: for `δ = Qz ≠ 0` (every `δ ∈ 1⊥` is one, `z` its first `n − 1`
/// entries), `‖Mδ‖² = zᵀBᵀBz < e·zᵀG₀z ≤ ε′²‖δ‖²`, hence `‖Φδ‖ ≤ (ε′ + ρ_R)‖δ‖ = ε‖δ‖`.
/// The radius enters the norm once, additively, instead of through the Gram matrix as in
/// [`proves_below_gram`], so small `ε` need a relative margin of about `ρ_R/ε`, not
/// `n·ρ_R/ε`. Cost: one `n × n` GEMM and `O(n²)` work besides Rump's Cholesky.
pub fn proves_below_direct(phi: &NonNegMr, eps: f64) -> bool {
    let n = phi.rows();
    if n < 2 {
        return phi.is_bounded() && eps > 0.0; // 1⊥ = {0}
    }
    if !phi.is_bounded() || !(eps > 0.0 && eps.is_finite()) {
        return false;
    }
    let mid = &phi.mid;
    if mid.iter().any(|x| !x.is_finite()) {
        return false;
    }
    let m = n - 1;
    // ρ_R and ε′ = ε − ρ_R, then e ≤ ε′².
    let norm_m = (point(phi.norm_one_up()) * point(phi.norm_inf_up())).sqrt();
    let rho_r = point(phi.rel) * norm_m + point(phi.abs) * point(n as f64);
    let eps_r = point(eps) - rho_r;
    if !(eps_r.inf() > 0.0) {
        return false;
    }
    let e = point(eps_r.inf()).sqr().inf();
    if !(e > 0.0) {
        return false;
    }
    // 1. B̂ = fl(MQ).
    let b = DMatrix::from_fn(n, m, |i, j| mid[(i, j)] - mid[(i, m)]);
    // 2. Ĉ = fl(B̂ᵀB̂).
    let c = b.tr_mul(&b);
    // 3. Ŝ = fl(eG₀ − Ĉ), lower triangle.
    let s = DMatrix::from_fn(m, m, |i, j| {
        let (i, j) = if i >= j { (i, j) } else { (j, i) };
        let g = if i == j { 2.0 * e } else { e };
        g - c[(i, j)]
    });
    if s.iter().any(|x| !x.is_finite()) {
        return false;
    }
    // Sums of k non-negative squares, bounded above (Lemma D: (ŝ + kη)/(1 − γ_k)).
    let sum_sq_up = |v: &mut dyn Iterator<Item = f64>, k: usize| -> Interval {
        let s_hat: f64 = v.map(|x| x * x).sum();
        (point(s_hat) + point(k as f64) * point(ETA)) / (point(1.0) - point(gamma(k)))
    };
    let fb2 = sum_sq_up(&mut b.iter().copied(), n * m);
    let fs = sum_sq_up(&mut s.iter().copied(), m * m).sqrt();
    let u = point(U);
    let rho = (point(gamma(n)) + point(2.0) * u + u * u) * fb2
        + point((m * n) as f64) * point(ETA)
        + u * fs;
    let rho = rho.sup();
    if !(rho.is_finite() && fb2.sup().is_finite()) {
        return false;
    }
    let mut work = Vec::new();
    prove_pd_shifted(m, |i, j| s[(i, j)], 0.0, rho, &mut work).is_ok()
}

/// Proves `‖Φ‖₂ ≤ eps` on `1⊥` for the true `Φ` in the enclosure `phi` (node coordinates;
/// module doc, "Norms"), in midpoint–radius arithmetic throughout (every step proved in
/// [`super::mr`]):
/// 1. `Φ` entrywise (`NonNegMr::to_mr`), then `A = [I 0]ΦQ`, `A_ab = Φ_ab − Φ_a,n−1`
///    (`MrMatrix::sub` of two sub-matrices: exact slicing);
/// 2. `C = Aᵀ(G₀A)` (`MrMatrix::mul`, float GEMMs with the a-priori error bound);
/// 3. `S = e G₀ − C` with the float `e ≤ ε²` (`eG₀` exact: entries `e`, `2e`): if
///    `eG₀ − C ≻ 0` then `ε²G₀ − C = (eG₀ − C) + (ε² − e)G₀ ≻ 0`;
/// 4. `S` symmetrised — `s_ij = fl((m_ij + m_ji)/2)`, the same float for `(j, i)`; a symmetric
///    member `X` has `|X_ij − s_ij| ≤ max(r_ij, r_ji) + max(|m_ij − s_ij|, |m_ji − s_ij|)`
///    (bounded with upward-rounded float operations, see the comment in the code) — and
///    `‖X − S_sym‖₂ ≤ ‖R‖_∞` for the non-negative symmetric radius `R` (largest row sum,
///    each addition rounded up);
/// 5. Rump's test ([`prove_pd_float`]) of `S_sym` with that radius.
pub fn proves_below_gram(phi: &NonNegMr, eps: f64) -> bool {
    if !phi.is_bounded() || !(eps > 0.0) {
        return false;
    }
    let n = phi.rows();
    if n < 2 {
        return true; // 1⊥ = {0}
    }
    let m = n - 1;
    let f = phi.to_mr();
    let left = MrMatrix {
        mid: f.mid.view((0, 0), (m, m)).into_owned(),
        rad: f.rad.view((0, 0), (m, m)).into_owned(),
    };
    let last = MrMatrix {
        mid: DMatrix::from_fn(m, m, |a, _| f.mid[(a, m)]),
        rad: DMatrix::from_fn(m, m, |a, _| f.rad[(a, m)]),
    };
    let a = left.sub(&last);
    let g0 = MrMatrix::from_f64(&DMatrix::from_fn(
        m,
        m,
        |i, j| if i == j { 2.0 } else { 1.0 },
    ));
    let c = a.transpose().mul(&g0.mul(&a));
    let e = point(eps).sqr().inf();
    if !(e > 0.0) {
        return false;
    }
    let eg = MrMatrix::from_f64(&DMatrix::from_fn(
        m,
        m,
        |i, j| if i == j { 2.0 * e } else { e },
    ));
    let s = eg.sub(&c);
    let mut sym = DMatrix::zeros(m, m);
    let mut norm = 0.0f64;
    for i in 0..m {
        let mut row = 0.0f64;
        for j in 0..m {
            let (mij, mji) = (s.mid[(i, j)], s.mid[(j, i)]);
            let c = 0.5 * (mij + mji);
            sym[(i, j)] = c;
            // |m_ij − c| and |m_ji − c| are at most |m_ij − m_ji|/2 + |c − (m_ij + m_ji)/2|:
            // d = fl(m_ij − m_ji) is within spacing(d) of the difference, and c within
            // 2·spacing(c) of the mean (half an ulp of the sum is one ulp of c; `·0.5` may
            // round only below the normal range, by η/2).
            let d = mij - mji;
            let half = up(0.5 * add_up(d.abs(), spacing(d)));
            let off = add_up(half, 2.0 * spacing(c));
            let r = s.rad[(i, j)].max(s.rad[(j, i)]);
            row = add_up(row, add_up(r, off));
        }
        norm = norm.max(row);
    }
    if !(norm.is_finite() && sym.iter().all(|x| x.is_finite())) {
        return false;
    }
    prove_pd_float(&sym, norm).is_ok()
}

/// Proves `‖Φ Q z‖₂² > eps²·zᵀG₀z` for every member `Φ` of the enclosure `phi`, i.e.
/// `‖Φ‖₂ > eps` on `1⊥` (module doc, "Norms"). `z` has `n − 1` entries.
pub fn proves_above(phi: &NonNegMr, eps: f64, z: &[f64]) -> bool {
    let n = phi.rows();
    if !phi.is_bounded() || z.len() + 1 != n || z.iter().any(|x| !x.is_finite()) {
        return false;
    }
    // δ = Qz: the first n − 1 entries are z, the last −Σz (enclosed).
    let last = z.iter().fold(point(0.0), |s, &x| s - point(x));
    let delta: Vec<Interval> = z.iter().map(|&x| point(x)).chain([last]).collect();
    let norm2 = |v: &[Interval]| v.iter().fold(point(0.0), |s, x| s + x.sqr());
    let phi = phi.to_imatrix();
    let image: Vec<Interval> = (0..n)
        .map(|i| (0..n).fold(point(0.0), |s, j| s + phi[(i, j)] * delta[j]))
        .collect();
    let lhs = norm2(&image);
    let rhs = point(eps).sqr() * norm2(&delta);
    lhs.inf() > rhs.sup()
}

/// Float test `‖M P‖₂ < t` on the midpoint `M` of `phi`, `P = I − 11ᵀ/n` (a proposal):
/// `t²I − (MP)ᵀ(MP) ≻ 0` by a float Cholesky ([`float_cholesky`]). The settling-time search
/// used to compare a spectral estimate (a tridiagonalisation of `(MP)ᵀ(MP)`) with `t`; the
/// Cholesky decides the same comparison for a third of the work. False for `t ≤ 0` or
/// non-finite `t`.
pub fn norm_below(phi: &NonNegMr, t: f64) -> bool {
    if !(t > 0.0 && t.is_finite()) {
        return false;
    }
    let c = centred_mid(phi);
    let g = c.transpose() * &c;
    let n = g.nrows();
    let t2 = t * t;
    // Row-major t²I − G, of which the lower triangle is read.
    let mut l: Vec<f64> = (0..n * n).map(|k| -g[(k / n, k % n)]).collect();
    for i in 0..n {
        l[i * n + i] += t2;
    }
    float_cholesky(&mut l, n).is_ok()
}

/// Float `‖M P‖_F` from the midpoint `M` (a proposal): an upper estimate of `‖M P‖₂`
/// ([`norm_below`]) at `O(n²)` instead of `O(n³)`, and nearly equal to it when one
/// singular value dominates (long products).
pub fn norm_estimate_frobenius(phi: &NonNegMr) -> f64 {
    // The entries of `centred_mid` in its order (column-major), without forming it: the row
    // means as it sums them (columns in order), then the squares column by column.
    let n = phi.mid.nrows();
    crate::rigor::mr::row_sums(&phi.mid, |means| {
        means.iter_mut().for_each(|r| *r /= n as f64);
        let mut sum = 0.0;
        for col in phi.mid.as_slice().chunks_exact(n.max(1)) {
            for (&r, &x) in means.iter().zip(col) {
                let d = x - r;
                sum += d * d;
            }
        }
        sum.sqrt()
    })
}

/// A float vector `z` (coordinates of `1⊥`) nearly attaining `‖Φ‖₂` on `1⊥`, for
/// [`proves_above`] (a proposal: the top right singular vector of `MP`, centred).
pub fn norm_witness(phi: &NonNegMr) -> Vec<f64> {
    let c = centred_mid(phi);
    let g = c.transpose() * &c;
    let (_, vecs) = sym_eigen((&g + g.transpose()) * 0.5);
    let n = g.nrows();
    let v: Vec<f64> = (0..n).map(|i| vecs[(i, n - 1)]).collect();
    let mean = v.iter().sum::<f64>() / n as f64;
    v[..n - 1].iter().map(|x| x - mean).collect()
}

/// `M P` for the midpoint `M` of `phi`, `P = I − 11ᵀ/n` (float).
fn centred_mid(phi: &NonNegMr) -> nalgebra::DMatrix<f64> {
    let m = &phi.mid;
    let n = m.nrows();
    let rows: Vec<f64> = (0..n).map(|i| m.row(i).sum() / n as f64).collect();
    nalgebra::DMatrix::from_fn(n, n, |i, j| m[(i, j)] - rows[i])
}

/// Proves the upper claim for `eps` and `upper` (module doc, "Upper claim"): for every cell
/// `q`, the last grid point `τ_j` with `sup τ_j ≤ inf(τ_{q−1} + upper)` has `‖Φ(τ_j, τ_q)‖ ≤
/// eps` ([`proves_below`]), unless on a finite horizon `inf(τ_{q−1} + upper) > sup t_N`.
/// `cap` bounds the sliding window's memory ([`Sliding`]). `Err` names the first cell that
/// is not proved.
pub fn verify_upper(grid: &SettleGrid<'_>, eps: f64, upper: f64, cap: usize) -> Result<(), String> {
    if !(eps > 0.0 && eps < 1.0) || !(upper > 0.0 && upper.is_finite()) {
        return Err("needs 0 < eps < 1 and a finite positive time".into());
    }
    let m = grid.cells();
    let periodic = grid.periodic();
    let u = point(upper);
    let end = (!periodic).then(|| grid.time(m).sup());
    let mut sl = Sliding::new(grid, 1, cap);
    let mut j = 1;
    for q in 1..=m {
        let reach = (grid.time(q - 1) + u).inf();
        if end.is_some_and(|e| reach > e) {
            break; // this cell and every later one: no t ≤ t_N with t − s ≥ upper
        }
        while (periodic || j < m) && grid.time(j + 1).sup() <= reach {
            j += 1;
        }
        if j <= q || grid.time(j).sup() > reach {
            return Err(format!(
                "start cell {q} (τ from {:e}): no grid point after τ_{q} within the time",
                grid.time(q - 1).inf()
            ));
        }
        sl.move_to(q, j)?;
        if !proves_below(&sl.product(), eps) {
            return Err(format!(
                "‖Φ(τ_{j}, τ_{q})‖ ≤ ε on 1⊥ is not proved (start cell {q}, τ from {:e} to {:e})",
                grid.time(q - 1).inf(),
                grid.time(q).sup()
            ));
        }
    }
    Ok(())
}

/// Proves the lower claim `T*(eps) ≥ lower` by the grid points `(start, end)` (module doc,
/// "Lower claim"): `inf(τ_end − τ_start) ≥ lower` and `‖Φ(τ_end, τ_start)‖ > eps`
/// ([`proves_above`] with the vector of [`norm_witness`]). `max_steps` bounds `end − start`.
pub fn verify_lower(
    grid: &SettleGrid<'_>,
    eps: f64,
    lower: f64,
    (start, end): (usize, usize),
    max_steps: usize,
) -> Result<(), String> {
    lower_window(grid, eps, lower, (start, end), max_steps)?;
    let mut phi = NonNegMr::identity(grid.n());
    for q in start..end {
        phi = grid.factor(q).mul(&phi);
    }
    lower_by_product(&phi, eps, (start, end))
}

/// The checks of [`verify_lower`] before its product: `0 < eps < 1`, `lower ≥ 0`, `(start,
/// end)` a window of the grid of at most `max_steps` steps, and `inf(τ_end − τ_start) ≥
/// lower`.
pub fn lower_window(
    grid: &SettleGrid<'_>,
    eps: f64,
    lower: f64,
    (start, end): (usize, usize),
    max_steps: usize,
) -> Result<(), String> {
    if !(eps > 0.0 && eps < 1.0) || !(lower >= 0.0) {
        return Err("needs 0 < eps < 1 and a time ≥ 0".into());
    }
    if start >= end || (!grid.periodic() && end > grid.cells()) {
        return Err(format!(
            "the grid points ({start}, {end}) are not a window of the grid (start < end ≤ {})",
            grid.cells()
        ));
    }
    if end - start > max_steps {
        return Err(format!(
            "the witness spans {} grid steps, more than the limit {max_steps}",
            end - start
        ));
    }
    let span = (grid.time(end) - grid.time(start)).inf();
    if !(span >= lower) {
        return Err(format!(
            "τ_{end} − τ_{start} ≥ {span:e} does not reach the lower time {lower:e}"
        ));
    }
    Ok(())
}

/// The last step of [`verify_lower`]: `‖Φ(τ_end, τ_start)‖ > eps` on `1⊥` for `phi`, the
/// product `F_{end−1} ⋯ F_start` formed from the identity one factor at a time, as
/// `verify_lower` forms it ([`proves_above`] with the vector of [`norm_witness`]). For a
/// caller that has just formed that product in the same way (the same floats, hence the same
/// answer) and passed [`lower_window`].
pub fn lower_by_product(
    phi: &NonNegMr,
    eps: f64,
    (start, end): (usize, usize),
) -> Result<(), String> {
    let z = norm_witness(phi);
    if proves_above(phi, eps, &z) {
        Ok(())
    } else {
        Err(format!("‖Φ(τ_{end}, τ_{start})‖ > ε on 1⊥ is not proved"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rigor::expm::held_factor;
    use crate::rigor::matrix::IMatrix;
    use crate::rigor::scalar::iv;
    use nalgebra::SymmetricEigen;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// A random weighted Laplacian (float and enclosed) on `n` nodes.
    fn laplacian(rng: &mut ChaCha8Rng, n: usize) -> (DMatrix<f64>, IMatrix) {
        let mut l = DMatrix::zeros(n, n);
        for a in 0..n {
            for b in 0..a {
                if rng.gen_bool(0.5) || b + 1 == a {
                    let w: f64 = rng.gen_range(0.1..2.0);
                    l[(a, a)] += w;
                    l[(b, b)] += w;
                    l[(a, b)] -= w;
                    l[(b, a)] -= w;
                }
            }
        }
        let li = IMatrix::from_fn(n, n, |i, j| point(l[(i, j)]));
        (l, li)
    }

    /// `exp(−tL)` in floats from a symmetric eigen-decomposition (independent of the
    /// Taylor enclosure).
    fn expm(l: &DMatrix<f64>, t: f64) -> DMatrix<f64> {
        let e = SymmetricEigen::new(l.clone());
        let d = DMatrix::from_diagonal(&e.eigenvalues.map(|x| (-t * x).exp()));
        &e.eigenvectors * d * e.eigenvectors.transpose()
    }

    fn norm_perp(phi: &DMatrix<f64>) -> f64 {
        let n = phi.nrows();
        (phi - DMatrix::from_element(n, n, 1.0 / n as f64))
            .singular_values()
            .max()
    }

    /// Random products of held factors, enclosed and in floats: the norm tests never claim
    /// what the float norm contradicts, and decide correctly 2 % away from it.
    #[test]
    fn norm_tests_agree_with_singular_values() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for case in 0..24 {
            let n = rng.gen_range(2..8);
            let steps = rng.gen_range(1..40);
            let mut enc = NonNegMr::identity(n);
            let mut flt = DMatrix::identity(n, n);
            for _ in 0..steps {
                let (l, li) = laplacian(&mut rng, n);
                let t: f64 = rng.gen_range(0.01..0.2);
                enc = held_factor(&li, iv(t, t)).mul(&enc);
                flt = expm(&l, t) * flt;
            }
            let norm = norm_perp(&flt);
            // Above the precision of the enclosures (their width is about 1e-13 here): the
            // range the settling times work in (ε ≥ 1e-8 or so).
            if !(norm > 1e-7) {
                continue;
            }
            assert!(proves_below(&enc, 1.02 * norm), "case {case}: ‖Φ‖ = {norm}");
            assert!(
                !proves_below(&enc, 0.98 * norm),
                "case {case}: ‖Φ‖ = {norm}"
            );
            let z = norm_witness(&enc);
            assert!(
                proves_above(&enc, 0.98 * norm, &z),
                "case {case}: ‖Φ‖ = {norm}"
            );
            assert!(
                !proves_above(&enc, 1.02 * norm, &z),
                "case {case}: ‖Φ‖ = {norm}"
            );
        }
    }

    /// The direct test (midpoint plus radius) against singular values of an independent
    /// float product, on products long enough to reach `‖Φ‖ ≈ 1e-7`: it never proves below
    /// the norm (0.1 % under it), and proves 0.1 % above it where the Gram test, whose
    /// radius enters squared through `AᵀG₀A`, needs more room at small norms; both agree
    /// with the combined [`proves_below`].
    #[test]
    fn direct_norm_test_is_sound_and_sharp() {
        let mut rng = ChaCha8Rng::seed_from_u64(17);
        let mut small = 0;
        for case in 0..40 {
            let n = rng.gen_range(2..13);
            let steps = rng.gen_range(1..400);
            let t: f64 = rng.gen_range(0.02..0.1);
            let mut enc = NonNegMr::identity(n);
            let mut flt = DMatrix::identity(n, n);
            for _ in 0..steps {
                let (l, li) = laplacian(&mut rng, n);
                enc = held_factor(&li, iv(t, t)).mul(&enc);
                flt = expm(&l, t) * flt;
            }
            let norm = norm_perp(&flt);
            if !(norm > 1e-8) {
                continue;
            }
            small += usize::from(norm < 1e-4);
            let msg = format!("case {case}: n = {n}, {steps} factors, ‖Φ‖ = {norm:e}");
            assert!(!proves_below_direct(&enc, 0.999 * norm), "{msg}");
            assert!(!proves_below(&enc, 0.999 * norm), "{msg}");
            assert!(proves_below_direct(&enc, 1.001 * norm), "{msg}");
            assert!(proves_below(&enc, 1.001 * norm), "{msg}");
            if proves_below_gram(&enc, 1.001 * norm) {
                assert!(proves_below_direct(&enc, 1.001 * norm), "{msg}");
            }
        }
        assert!(small >= 5, "too few small norms tested ({small})");
    }

    /// An enclosure whose radius alone exceeds `ε` proves nothing, whatever its midpoint.
    #[test]
    fn direct_norm_test_counts_the_radius() {
        let n = 4;
        let mid = DMatrix::from_element(n, n, 1.0 / n as f64); // ‖M‖ = 0 on 1⊥
        for (rel, abs, eps, expect) in [
            (0.0, 0.0, 1e-12, true),
            (1e-3, 0.0, 0.9e-3, false),
            (1e-3, 0.0, 1.1e-3, true),
            (0.0, 1e-4, 3.9e-4, false),
            (0.0, 1e-4, 4.1e-4, true),
        ] {
            let phi = NonNegMr {
                mid: mid.clone(),
                rel,
                abs,
            };
            assert_eq!(
                proves_below_direct(&phi, eps),
                expect,
                "r = {rel}, a = {abs}, ε = {eps}"
            );
        }
    }

    /// The allocation-free Frobenius estimate is the norm of `centred_mid`, bit for bit.
    #[test]
    fn frobenius_estimate_is_the_centred_norm() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for n in [1, 2, 4, 7, 30, 40] {
            let phi = NonNegMr {
                mid: DMatrix::from_fn(n, n, |_, _| rng.gen_range(0.0..1.0)),
                rel: 0.0,
                abs: 0.0,
            };
            let direct = centred_mid(&phi).iter().map(|x| x * x).sum::<f64>().sqrt();
            assert_eq!(
                norm_estimate_frobenius(&phi).to_bits(),
                direct.to_bits(),
                "n = {n}"
            );
        }
    }

    /// The sliding window's products are the direct products (same enclosures up to the
    /// order of the float operations): the float midpoints agree, and each direct product's
    /// midpoint lies in the sliding one's enclosure.
    #[test]
    fn sliding_products_are_the_direct_products() {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let n = 5;
        let factors: Vec<NonNegMr> = (0..40)
            .map(|_| {
                let (_, li) = laplacian(&mut rng, n);
                held_factor(&li, iv(0.1, 0.1))
            })
            .collect();
        let mut sl = Sliding::new(&factors[..], 0, usize::MAX);
        let (mut lo, mut hi) = (0usize, 0usize);
        for _ in 0..60 {
            hi = (hi + rng.gen_range(0..3)).min(39);
            lo = (lo + rng.gen_range(0..2)).min(hi);
            sl.move_to(lo, hi).unwrap();
            let mut direct = NonNegMr::identity(n);
            for f in &factors[lo..hi] {
                direct = f.mul(&direct);
            }
            let p = sl.product().to_imatrix();
            for i in 0..n {
                for j in 0..n {
                    assert!(
                        p[(i, j)].contains(direct.mid[(i, j)]),
                        "[{lo}, {hi}] ({i}, {j})"
                    );
                }
            }
        }
    }

    /// `norm_below(Φ, t)` is `‖M P‖₂ < t` for the midpoint `M`: against nalgebra's singular
    /// values of `M P` (an SVD, independent of the Cholesky test), `t` one part in 10⁹ either
    /// side of the norm, for products of held factors and for random non-negative matrices.
    #[test]
    fn norm_below_is_the_singular_value_test() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for case in 0..40 {
            let n = rng.gen_range(2..31);
            let mid = if case % 2 == 0 {
                let mut enc = NonNegMr::identity(n);
                for _ in 0..rng.gen_range(1..30) {
                    let (_, li) = laplacian(&mut rng, n);
                    let t: f64 = rng.gen_range(0.01..0.3);
                    enc = held_factor(&li, iv(t, t)).mul(&enc);
                }
                enc.mid
            } else {
                DMatrix::from_fn(n, n, |_, _| rng.gen_range(0.0..1.0))
            };
            let mean = DMatrix::from_fn(n, n, |i, _| mid.row(i).sum() / n as f64);
            let sigma = (&mid - mean).singular_values().max();
            let phi = NonNegMr {
                mid,
                rel: 0.0,
                abs: 0.0,
            };
            assert!(
                norm_below(&phi, sigma * (1.0 + 1e-9)),
                "case {case}: n = {n}"
            );
            assert!(
                !norm_below(&phi, sigma * (1.0 - 1e-9)),
                "case {case}: n = {n}"
            );
            assert!(!norm_below(&phi, 0.0) && !norm_below(&phi, f64::NAN));
        }
    }
}
