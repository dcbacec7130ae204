//! Midpoint–radius matrices: enclosures whose products cost a few floating-point GEMMs.
//!
//! Two representations, both standing for a *set* of real matrices:
//!
//! - [`MrMatrix`] `⟨M, R⟩`, `R ≥ 0`: every member `X` has `|X − M| ≤ R` entrywise;
//! - [`NonNegMr`] `⟨M, r, a⟩` with `M ≥ 0` entrywise and scalars `r, a ≥ 0`: every member `X`
//!   has `|X − M| ≤ r·M + a·J` entrywise (`J` the all-ones matrix). A relative radius: the
//!   held factors `exp(−k h L)` of Laplacians are entrywise non-negative, and so are their
//!   products; there the radii of long products grow *additively* in the number of factors and
//!   a product costs one GEMM.
//!
//! # Error model (used by every bound below)
//!
//! IEEE 754 binary64, round to nearest, gradual underflow, no overflow to a finite value (an
//! infinite or NaN result is detected and turned into an unbounded radius). For every real `x`
//! in range the rounded `fl(x)` satisfies `|fl(x) − x| ≤ u|x| + η/2` with `u = 2⁻⁵³`,
//! `η = 2⁻¹⁰⁷⁴` (the absolute part only when `fl(x)` is subnormal, and never for a sum of two
//! floats, which is then exact): Higham, *Accuracy and Stability of Numerical Algorithms*,
//! 2nd ed. (SIAM 2002), §2.1, Thm 2.2 with underflow (§2.1, eq. (2.8)).
//!
//! *Dot products (Lemma D).* For float vectors `x, y` of length `k`, the computed `ŝ = fl(xᵀy)`
//! — **any** summation order, with or without fused multiply–adds, as a blocked GEMM kernel
//! (matrixmultiply, behind nalgebra's `*`) may use — satisfies
//! `|ŝ − xᵀy| ≤ γ_k |x|ᵀ|y| + k·η`, `γ_k = k u / (1 − k u)` (Higham §3.1, eq. (3.5) and the
//! remark after it that the bound holds for every order, and §3.5 for the FMA case; each
//! product term passes through at most `k` roundings, and at most `k` of them — the products
//! or FMAs — carry an absolute underflow term `η/2`, each magnified by at most `1 + γ_k ≤ 2`).
//! For non-negative `x, y` this gives `xᵀy ≤ (ŝ + kη)/(1 − γ_k)`.
//!
//! *Upward rounding.* Bounds on radii are computed elementwise with [`up`]: `up(fl(x∘y)) ≥ x∘y`
//! for one operation, since a round-to-nearest result is at most half a spacing from the exact
//! value and `up` moves it one full spacing up (the spacing at a subnormal is `η`).
//!
//! The approach is Rump's, "Fast and parallel interval arithmetic", BIT 39 (1999) 534–554
//! (midpoint–radius products by floating-point matrix products), with the rounding handled by
//! a priori bounds instead of switching rounding modes.

use inari::Interval;
use nalgebra::DMatrix;

use super::matrix::IMatrix;
use super::scalar::{point, sub_dir};

/// The unit roundoff `u = 2⁻⁵³` of binary64.
pub const U: f64 = f64::EPSILON / 2.0;

/// The smallest positive subnormal `η = 2⁻¹⁰⁷⁴`.
pub const ETA: f64 = f64::from_bits(1);

/// The next float above `x` (`+∞` for `+∞` and NaN: a radius that is not a number is
/// unbounded). `up(fl(x ∘ y)) ≥ x ∘ y` for one round-to-nearest operation.
pub fn up(x: f64) -> f64 {
    if x.is_nan() {
        f64::INFINITY
    } else {
        x.next_up()
    }
}

/// `x + y` rounded up for `x, y ≥ 0`; exact (no bump) when one of them is zero.
pub fn add_up(x: f64, y: f64) -> f64 {
    if x == 0.0 {
        y
    } else if y == 0.0 {
        x
    } else {
        up(x + y)
    }
}

/// `x·y` rounded up for `x, y ≥ 0`; exactly `0` when one of them is zero.
pub fn mul_up(x: f64, y: f64) -> f64 {
    if x == 0.0 || y == 0.0 {
        0.0
    } else {
        up(x * y)
    }
}

/// A float `≥ γ_k = k u / (1 − k u)` (rounded up; `+∞` when `k u ≥ 1`): [`gamma_of`],
/// looked up for `k <` [`GAMMA_TABLE`] (the same floats, computed once).
pub fn gamma(k: usize) -> f64 {
    match gamma_table().get(k) {
        Some(&(g, _)) => g,
        None => gamma_of(k),
    }
}

/// `γ_k` and `1/(1 − γ_k)` are tabulated below this `k` (matrix dimensions and inner lengths
/// of products: every product pays for them otherwise, which for `n ≤ 10` costs more than
/// the GEMM).
const GAMMA_TABLE: usize = 1024;

fn gamma_table() -> &'static [(f64, f64)] {
    static TABLE: std::sync::OnceLock<Vec<(f64, f64)>> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        (0..GAMMA_TABLE)
            .map(|k| (gamma_of(k), inv_one_minus_gamma_of(k)))
            .collect()
    })
}

/// `γ_k` in interval arithmetic, upper end.
fn gamma_of(k: usize) -> f64 {
    let ku = point(k as f64) * point(U);
    let d = point(1.0) - ku;
    if !(d.inf() > 0.0) {
        return f64::INFINITY;
    }
    (ku / d).sup()
}

/// A float `≥ 1/(1 − γ_k)` (rounded up; `+∞` when `γ_k ≥ 1`), tabulated as [`gamma`].
fn inv_one_minus_gamma(k: usize) -> f64 {
    match gamma_table().get(k) {
        Some(&(_, phi)) => phi,
        None => inv_one_minus_gamma_of(k),
    }
}

fn inv_one_minus_gamma_of(k: usize) -> f64 {
    let g = gamma_of(k);
    let d = point(1.0) - point(g.min(1.0));
    if !(d.inf() > 0.0) {
        return f64::INFINITY;
    }
    (point(1.0) / d).sup()
}

/// `kη` as a float (exact for `k < 2⁵²`: a multiple of the smallest subnormal).
fn k_eta(k: usize) -> f64 {
    (k as f64) * ETA
}

/// A midpoint–radius matrix `⟨mid, rad⟩`: every member `X` has `|X − mid| ≤ rad` entrywise.
#[derive(Clone, Debug, PartialEq)]
pub struct MrMatrix {
    pub mid: DMatrix<f64>,
    /// `≥ 0` entrywise; `+∞` for an unbounded entry.
    pub rad: DMatrix<f64>,
}

impl MrMatrix {
    /// The point matrix `⟨a, 0⟩` (exact).
    pub fn from_f64(a: &DMatrix<f64>) -> Self {
        MrMatrix {
            mid: a.clone(),
            rad: DMatrix::zeros(a.nrows(), a.ncols()),
        }
    }

    /// An enclosure of an interval matrix (every member of `a` is a member of the result):
    /// `mid` the float midpoint of each entry, `rad` the distance to the farther end, rounded
    /// up. An unbounded entry gets `mid = 0`, `rad = +∞`.
    pub fn from_imatrix(a: &IMatrix) -> Self {
        let (r, c) = (a.rows(), a.cols());
        let mut mid = DMatrix::zeros(r, c);
        let mut rad = DMatrix::zeros(r, c);
        for i in 0..r {
            for j in 0..c {
                let x = a[(i, j)];
                if x.is_empty() || !x.inf().is_finite() || !x.sup().is_finite() {
                    rad[(i, j)] = f64::INFINITY;
                    continue;
                }
                if x.inf() == x.sup() {
                    mid[(i, j)] = x.mid(); // a point: radius 0, exactly
                    continue;
                }
                let m = x.mid();
                // The differences rounded up, as interval subtraction would ([`sub_dir`]).
                let below = sub_dir(m, x.inf(), true);
                let above = sub_dir(x.sup(), m, true);
                mid[(i, j)] = m;
                rad[(i, j)] = below.max(above).max(0.0);
            }
        }
        MrMatrix { mid, rad }
    }

    /// The interval matrix `[mid − rad, mid + rad]` (outward rounded: encloses every member).
    pub fn to_imatrix(&self) -> IMatrix {
        IMatrix::from_fn(self.mid.nrows(), self.mid.ncols(), |i, j| {
            ball(self.mid[(i, j)], self.rad[(i, j)])
        })
    }

    pub fn rows(&self) -> usize {
        self.mid.nrows()
    }
    pub fn cols(&self) -> usize {
        self.mid.ncols()
    }

    /// Transpose (exact).
    pub fn transpose(&self) -> Self {
        MrMatrix {
            mid: self.mid.transpose(),
            rad: self.rad.transpose(),
        }
    }

    /// An enclosure of `{X Y : X ∈ self, Y ∈ rhs}` from three float GEMMs (enclosed).
    ///
    /// With `A = ⟨A_m, A_r⟩`, `B = ⟨B_m, B_r⟩`: `C_m = fl(A_m B_m)` and
    /// `C_r = up(up(up(P̂₁ + P̂₂) + 2kη)·φ) + kη` (each step rounded up), where
    /// `P̂₁ = fl(|A_m| S)`, `S = up(B_r + up(g|B_m|))`, `g ≥ γ_k`; `P̂₂ = fl(A_r V)`,
    /// `V = up(|B_m| + B_r)`; `φ ≥ 1/(1 − γ_k)`.
    ///
    /// Proof. For members `X = A_m + E`, `Y = B_m + F` (`|E| ≤ A_r`, `|F| ≤ B_r`),
    /// `|XY − A_m B_m| ≤ |A_m|B_r + A_r(|B_m| + B_r)`, and by Lemma D
    /// `|C_m − A_m B_m| ≤ γ_k|A_m||B_m| + kη`. So `|XY − C_m| ≤ |A_m|S + A_r V + kη`, and
    /// Lemma D for the non-negative products gives `|A_m|S ≤ (P̂₁ + kη)/(1 − γ_k)`,
    /// `A_r V ≤ (P̂₂ + kη)/(1 − γ_k)`.
    ///
    /// # Panics
    /// If the inner dimensions differ.
    pub fn mul(&self, rhs: &MrMatrix) -> MrMatrix {
        assert_eq!(self.cols(), rhs.rows(), "dimension mismatch");
        let k = self.cols();
        let g = gamma(k);
        let phi = inv_one_minus_gamma(k);
        let am_abs = self.mid.abs();
        let bm_abs = rhs.mid.abs();
        let s = bm_abs.zip_map(&rhs.rad, |b, r| up(r + up(g * b)));
        let v = bm_abs.zip_map(&rhs.rad, |b, r| up(b + r));
        let mid = gemm(&self.mid, &rhs.mid);
        let p1 = gemm(&am_abs, &s);
        let p2 = gemm(&self.rad, &v);
        let (ke, ke2) = (k_eta(k), k_eta(2 * k));
        let mut rad = p1.zip_map(&p2, |a, b| up(up(up(up(a + b) + ke2) * phi) + ke));
        sanitize(&mid, &mut rad);
        MrMatrix { mid, rad }
    }

    /// `self − rhs` (enclosed: `mid = fl(M₁ − M₂)`, `rad = up(up(R₁ + R₂) + up(|fl(M₁ − M₂) −
    /// …|))`, the rounding of the difference being at most `u|fl(·)| + η/2 ≤` one spacing).
    pub fn sub(&self, rhs: &MrMatrix) -> MrMatrix {
        let mid = &self.mid - &rhs.mid;
        let mut rad = DMatrix::from_fn(mid.nrows(), mid.ncols(), |i, j| {
            let d = mid[(i, j)];
            // |fl(a − b) − (a − b)| ≤ up(|d|) − |d| (half a spacing, rounded up to one).
            let err = up(d.abs()) - d.abs();
            up(up(self.rad[(i, j)] + rhs.rad[(i, j)]) + err)
        });
        sanitize(&mid, &mut rad);
        MrMatrix { mid, rad }
    }

    /// `s·self` for a float `s` (enclosed: `mid = fl(sM)`, `rad = up(|s|R) + (rounding of fl(sM))`).
    pub fn scale(&self, s: f64) -> MrMatrix {
        let mid = &self.mid * s;
        let mut rad = DMatrix::from_fn(mid.nrows(), mid.ncols(), |i, j| {
            let d = mid[(i, j)];
            // |fl(s m) − s m| ≤ u|fl(s m)|·(1+…) + η/2 ≤ one spacing above |d|.
            let err = up(d.abs()) - d.abs();
            up(up(s.abs() * self.rad[(i, j)]) + err)
        });
        sanitize(&mid, &mut rad);
        MrMatrix { mid, rad }
    }

    /// Largest radius.
    pub fn max_rad(&self) -> f64 {
        self.rad.iter().copied().fold(0.0, f64::max)
    }
}

/// An upper bound on the rounding error of an operation whose round-to-nearest result is `x`:
/// the spacing of the floats just above `|x|` (at least half a spacing either side of `x`,
/// and `η` in the subnormal range).
pub fn spacing(x: f64) -> f64 {
    let a = x.abs();
    up(a) - a
}

/// `[m − r, m + r]` outward (the whole line for a non-finite `m` or `r`).
fn ball(m: f64, r: f64) -> Interval {
    if !(m.is_finite() && r.is_finite()) {
        return Interval::ENTIRE;
    }
    let r = r.max(0.0);
    let x = point(m) + Interval::try_from((-r, r)).expect("finite radius");
    if x.is_empty() {
        Interval::ENTIRE
    } else {
        x
    }
}

/// An entry whose midpoint is not finite gets an unbounded radius.
fn sanitize(mid: &DMatrix<f64>, rad: &mut DMatrix<f64>) {
    for (m, r) in mid.iter().zip(rad.iter_mut()) {
        if !m.is_finite() || r.is_nan() {
            *r = f64::INFINITY;
        }
    }
}

/// A non-negative relative enclosure `⟨M, r, a⟩`: `M ≥ 0` entrywise, and every member `X` has
/// `|X − M| ≤ r·M + a·J` entrywise (module documentation). Members need not be non-negative
/// unless `r ≤ 1` and `a = 0`.
#[derive(Clone, Debug, PartialEq)]
pub struct NonNegMr {
    pub mid: DMatrix<f64>,
    /// Relative radius `r ≥ 0` (`+∞`: unbounded).
    pub rel: f64,
    /// Absolute radius `a ≥ 0`, the same for every entry.
    pub abs: f64,
}

impl NonNegMr {
    /// The identity (exact).
    pub fn identity(n: usize) -> Self {
        NonNegMr {
            mid: DMatrix::identity(n, n),
            rel: 0.0,
            abs: 0.0,
        }
    }

    /// An enclosure of an interval matrix all of whose *members of interest* are entrywise
    /// `≥ 0` (the caller's claim; the result encloses every member of `a` whatever the sign):
    /// `M = max(0, mid)`, and `r`, `a` chosen so that `r M_ij + a ≥` the distance from `M_ij`
    /// to both ends of entry `(i, j)` (rounded up): `r` from the entries with `M_ij ≥ 2⁻⁵⁰⁰`,
    /// the others go to `a`.
    pub fn from_imatrix(x: &IMatrix) -> Self {
        let (rows, cols) = (x.rows(), x.cols());
        let mut mid = DMatrix::zeros(rows, cols);
        let (mut rel, mut abs) = (0.0f64, 0.0f64);
        let tiny = 2f64.powi(-500);
        for i in 0..rows {
            for j in 0..cols {
                let e = x[(i, j)];
                if e.is_empty() || !e.inf().is_finite() || !e.sup().is_finite() {
                    return NonNegMr {
                        mid: DMatrix::zeros(rows, cols),
                        rel: f64::INFINITY,
                        abs: f64::INFINITY,
                    };
                }
                let m = e.mid().max(0.0);
                let dev = (point(m) - point(e.inf()))
                    .sup()
                    .max((point(e.sup()) - point(m)).sup())
                    .max(0.0);
                mid[(i, j)] = m;
                if m >= tiny {
                    rel = rel.max((point(dev) / point(m)).sup());
                } else {
                    abs = abs.max(dev);
                }
            }
        }
        NonNegMr { mid, rel, abs }
    }

    pub fn rows(&self) -> usize {
        self.mid.nrows()
    }

    /// An enclosure of a midpoint–radius matrix with non-negative midpoints (a re-statement,
    /// rounded up): for a relative radius `r` chosen among `0, 2⁻⁵², 2⁻⁵¹, …, 2⁻³⁸` to make
    /// `r + k·a` least for `k` columns (products add both up; in a row summing to about 1,
    /// `r` costs `r` and `a` costs `k·a` — long products of held factors tend to `11ᵀ/k`,
    /// whose entries `1/k` then carry `r/k + a`), the
    /// absolute `a = max_ij (rad_ij − r·mid_ij)` (each difference one fused multiply–add,
    /// the maximum then rounded up to the next float, and `≥ 0`), so
    /// `rad ≤ r·mid + a` entrywise. Unbounded when some midpoint is negative or not finite.
    pub fn from_mr(x: &MrMatrix) -> Self {
        let (rows, cols) = (x.rows(), x.cols());
        // Every midpoint in [0, ∞) and every radius finite (NaN fails both), without branches.
        let valid = x
            .mid
            .as_slice()
            .iter()
            .zip(x.rad.as_slice())
            .fold(true, |ok, (&m, &r)| {
                ok & (m >= 0.0) & (m < f64::INFINITY) & (r.abs() < f64::INFINITY)
            });
        if !valid {
            return NonNegMr::unbounded(rows, cols);
        }
        // The float excess max(rad − r·mid) for r = 0 and r = 2^k ε (k = 0 … 14), in one
        // pass (a proposal: the chosen split's absolute part is then bounded rigorously).
        let trials: [f64; 16] = std::array::from_fn(|k| {
            if k == 0 {
                0.0
            } else {
                f64::EPSILON * 2f64.powi(k as i32 - 1)
            }
        });
        let mut excess = [0.0f64; 16];
        for (&m, &d) in x.mid.as_slice().iter().zip(x.rad.as_slice()) {
            for (ex, &r) in excess.iter_mut().zip(&trials) {
                *ex = ex.max(d - r * m);
            }
        }
        let width = cols as f64;
        let mut best = (excess[0], 0.0);
        for k in 1..16 {
            let (r, a) = (trials[k], excess[k]);
            if r + width * a < width * best.0 + best.1 {
                best = (a, r);
            }
        }
        let rel = best.1;
        // `d − r·m` in one fused multiply–add: the exact value rounded once, so the next
        // float above bounds it (`up`; finite operands, so no NaN).
        let abs = x
            .mid
            .as_slice()
            .iter()
            .zip(x.rad.as_slice())
            .map(|(&m, &d)| (-rel).mul_add(m, d))
            .fold(f64::NEG_INFINITY, f64::max);
        let abs = up(abs).max(0.0);
        NonNegMr {
            mid: x.mid.clone(),
            rel,
            abs,
        }
    }

    /// The entrywise radius bound `up(up(r M) + a)` as a [`MrMatrix`] (enclosed).
    pub fn to_mr(&self) -> MrMatrix {
        let (r, a) = (self.rel, self.abs);
        let mut rad = self.mid.map(|m| up(up(r * m) + a));
        sanitize(&self.mid, &mut rad);
        MrMatrix {
            mid: self.mid.clone(),
            rad,
        }
    }

    /// The interval matrix `[M − (rM + a), M + (rM + a)]` (outward).
    pub fn to_imatrix(&self) -> IMatrix {
        self.to_mr().to_imatrix()
    }

    /// Upper bound on `‖M‖_∞`, the largest row sum: a float sum `ŝ` of `k` non-negative floats,
    /// in any order, has `|ŝ − s| ≤ γ_{k−1} s` (Higham §4.2; additions carry no underflow
    /// term), so `s ≤ ŝ/(1 − γ_k)`; rounding is monotone, so the largest float sum times that
    /// factor, rounded up, bounds every row.
    pub fn norm_inf_up(&self) -> f64 {
        let s = row_sums(&self.mid, |rows| rows.iter().copied().fold(0.0, f64::max));
        up(s * inv_one_minus_gamma(self.mid.ncols()))
    }

    /// Upper bound on `‖M‖₁`, the largest column sum (as [`Self::norm_inf_up`]).
    pub fn norm_one_up(&self) -> f64 {
        let s = self
            .mid
            .as_slice()
            .chunks_exact(self.mid.nrows().max(1))
            .map(|c| c.iter().sum::<f64>())
            .fold(0.0, f64::max);
        up(s * inv_one_minus_gamma(self.mid.nrows()))
    }

    /// An enclosure of `{X Y : X ∈ self, Y ∈ rhs}` from one float GEMM (enclosed).
    ///
    /// `C = fl(A_m B_m) ≥ 0`, `r_C = (r_A + r_B + r_A r_B + γ_k)/(1 − γ_k)`,
    /// `a_C = r_C kη + kη + a_B(1 + r_A)‖A_m‖_∞ + a_A(1 + r_B)‖B_m‖₁ + a_A a_B k` (every
    /// operand non-negative, every operation rounded up: `φ ≥ 1/(1 − γ_k)` replaces the
    /// division).
    ///
    /// Proof. With `X = A_m + E`, `|E| ≤ r_A A_m + a_A J`, and `Y = B_m + F` likewise,
    /// `XY − A_mB_m = A_mF + EB_m + EF`, and entrywise
    /// `|A_mF| ≤ r_B A_mB_m + a_B A_mJ`, `|EB_m| ≤ r_A A_mB_m + a_A JB_m`,
    /// `|EF| ≤ r_Ar_B A_mB_m + r_A a_B A_mJ + a_A r_B JB_m + a_Aa_B kJ`; the entries of `A_mJ`
    /// are row sums of `A_m` (`≤ ‖A_m‖_∞`), those of `JB_m` column sums of `B_m` (`≤ ‖B_m‖₁`).
    /// Lemma D for the non-negative product: `|C − A_mB_m| ≤ γ_k A_mB_m + kη` and
    /// `A_mB_m ≤ (C + kη)/(1 − γ_k)`. Adding up, `|XY − C| ≤ r_C(C + kηJ) + kηJ + …` as stated.
    pub fn mul(&self, rhs: &NonNegMr) -> NonNegMr {
        assert_eq!(self.mid.ncols(), rhs.mid.nrows(), "dimension mismatch");
        let k = self.mid.ncols();
        // Small squares: the product and the two float sums the norms need in one pass.
        let (mid, sums) = match (self.mid.nrows() == k && rhs.mid.ncols() == k, k) {
            (true, 2) => mul_small::<2>(&self.mid, &rhs.mid),
            (true, 3) => mul_small::<3>(&self.mid, &rhs.mid),
            (true, 4) => mul_small::<4>(&self.mid, &rhs.mid),
            (true, 5) => mul_small::<5>(&self.mid, &rhs.mid),
            (true, 6) => mul_small::<6>(&self.mid, &rhs.mid),
            (true, 7) => mul_small::<7>(&self.mid, &rhs.mid),
            (true, 8) => mul_small::<8>(&self.mid, &rhs.mid),
            _ => (gemm(&self.mid, &rhs.mid), None),
        };
        if !(self.is_bounded() && rhs.is_bounded()) || !mid.as_slice().iter().all(|x| x.is_finite())
        {
            return NonNegMr::unbounded(self.mid.nrows(), rhs.mid.ncols());
        }
        // The scalar bounds in floats, each operation rounded up (`add_up`, `mul_up`: for
        // non-negative operands `up(fl(x ∘ y)) ≥ x ∘ y`), with `φ ≥ 1/(1 − γ_k)` from the same
        // table as `γ_k`: the formula of the doc comment, over-estimated.
        let (ra, rb, aa, ab) = (self.rel, rhs.rel, self.abs, rhs.abs);
        let num = add_up(add_up(add_up(ra, rb), mul_up(ra, rb)), gamma(k));
        let rel = mul_up(num, inv_one_minus_gamma(k));
        let ke = k_eta(k);
        let mut abs = add_up(mul_up(rel, ke), ke);
        if aa > 0.0 || ab > 0.0 {
            let (a_inf, b_one) = match sums {
                // The floats `norm_inf_up` and `norm_one_up` compute (the same sums).
                Some((sa, sb)) => (
                    up(sa * inv_one_minus_gamma(k)),
                    up(sb * inv_one_minus_gamma(k)),
                ),
                None => (self.norm_inf_up(), rhs.norm_one_up()),
            };
            let t1 = mul_up(mul_up(ab, add_up(1.0, ra)), a_inf);
            let t2 = mul_up(mul_up(aa, add_up(1.0, rb)), b_one);
            let t3 = mul_up(mul_up(aa, ab), k as f64);
            abs = add_up(add_up(add_up(abs, t1), t2), t3);
        }
        if !(rel.is_finite() && abs.is_finite()) {
            return NonNegMr::unbounded(self.mid.nrows(), rhs.mid.ncols());
        }
        NonNegMr { mid, rel, abs }
    }

    /// `s·X` for every real `s` in the non-negative interval `s` (enclosed): `M' = fl(s̃M)`
    /// with `s̃` the float midpoint of `s`, `|s − s̃| ≤ d`, `r' = ((r + d/s̃)(1 + …))` — in
    /// detail `sX − M' = s(X − M) + (s − s̃)M + (s̃M − M')`, bounded by `s̄(rM + a) + dM +
    /// (uM' + η/2)`, and `M ≤ (M' + η/2)/(s̃(1 − u))`. `None`-like (unbounded) for `s` not
    /// finite, negative, or with `s̃ = 0` while `s ≠ 0`.
    pub fn scale(&self, s: Interval) -> NonNegMr {
        let n = (self.mid.nrows(), self.mid.ncols());
        if s.is_empty() || !(s.inf() >= 0.0) || !s.sup().is_finite() {
            return NonNegMr::unbounded(n.0, n.1);
        }
        let st = s.mid();
        if !(st > 0.0) {
            return if s.sup() == 0.0 {
                NonNegMr {
                    mid: DMatrix::zeros(n.0, n.1),
                    rel: 0.0,
                    abs: 0.0,
                }
            } else {
                NonNegMr::unbounded(n.0, n.1)
            };
        }
        if !self.is_bounded() {
            return NonNegMr::unbounded(n.0, n.1);
        }
        let mid = &self.mid * st;
        let sp = point(st);
        let d = (point(s.sup()) - sp).sup().max((sp - point(s.inf())).sup());
        // M ≤ q·(M' + η/2) with q = 1/(s̃(1 − u)).
        let q = point(1.0) / (sp * (point(1.0) - point(U)));
        // η/2 is not a float: η bounds it.
        let half_eta = point(ETA);
        // sX − M' ≤ s̄ r M + s̄ a + d M + u M' + η/2
        //        ≤ (s̄ r + d) q (M' + η/2) + s̄ a + u M' + η/2.
        let coef = (point(s.sup()) * point(self.rel) + point(d)) * q;
        let rel = (coef + point(U)).sup();
        let abs = (coef * half_eta + point(s.sup()) * point(self.abs) + half_eta).sup();
        if !(rel.is_finite() && abs.is_finite()) || !mid.iter().all(|x| x.is_finite()) {
            return NonNegMr::unbounded(n.0, n.1);
        }
        NonNegMr { mid, rel, abs }
    }

    /// `X + I` (enclosed): `M' = fl(M + I)`; the diagonal sums are non-negative and round with
    /// relative error `≤ u` and no underflow term, so `|X + I − M'| ≤ rM + a + u(M_ii + 1)
    /// ≤ r M' /(1−u) + a + u M'/(1 − u)` on the diagonal, `r' = (r + u)/(1 − u)`.
    pub fn add_identity(&self) -> NonNegMr {
        let mut mid = self.mid.clone();
        for i in 0..mid.nrows().min(mid.ncols()) {
            mid[(i, i)] += 1.0;
        }
        let rel = ((point(self.rel) + point(U)) / (point(1.0) - point(U))).sup();
        NonNegMr {
            mid,
            rel,
            abs: self.abs,
        }
    }

    /// `X + c·J` for every real `c ∈ [0, t]` (enclosed): the mid is kept and `a' = up(a + t)`.
    pub fn add_abs(&self, t: f64) -> NonNegMr {
        NonNegMr {
            mid: self.mid.clone(),
            rel: self.rel,
            abs: up(self.abs + t),
        }
    }

    fn unbounded(rows: usize, cols: usize) -> NonNegMr {
        NonNegMr {
            mid: DMatrix::zeros(rows, cols),
            rel: f64::INFINITY,
            abs: f64::INFINITY,
        }
    }

    /// Whether the radii are finite.
    pub fn is_bounded(&self) -> bool {
        self.rel.is_finite() && self.abs.is_finite()
    }
}

/// `fl(AB)`: for square `n ≤ 8` each entry the float sum `Σ_k a_ik b_kj` in ascending `k`,
/// the loops unrolled at compile time (faster there than the general `DMatrix` product,
/// whose set-up costs more than a `4 × 4` product: the settle sweeps of the paper fixture form
/// about 70 000 of them); otherwise nalgebra's product (faster from `n ≈ 10` on). The rounding
/// lemmas of this module hold for any order of the sums, fused or not.
///
/// # Panics
/// If the inner dimensions differ.
pub fn gemm(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    let (r, k, c) = (a.nrows(), a.ncols(), b.ncols());
    assert_eq!(k, b.nrows(), "dimension mismatch");
    if r == k && k == c {
        let (a, b) = (a.as_slice(), b.as_slice());
        match r {
            2 => return gemm_square::<2>(a, b),
            3 => return gemm_square::<3>(a, b),
            4 => return gemm_square::<4>(a, b),
            5 => return gemm_square::<5>(a, b),
            6 => return gemm_square::<6>(a, b),
            7 => return gemm_square::<7>(a, b),
            8 => return gemm_square::<8>(a, b),
            _ => {}
        }
    }
    a * b
}

/// [`gemm`] of two `N × N` matrices, with the largest float row sum of `a` and column sum of
/// `b` as [`NonNegMr::norm_inf_up`] and [`NonNegMr::norm_one_up`] sum them (in the same
/// order, so the same floats).
fn mul_small<const N: usize>(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
) -> (DMatrix<f64>, Option<(f64, f64)>) {
    let mid = gemm_square::<N>(a.as_slice(), b.as_slice());
    let col_max = b
        .as_slice()
        .chunks_exact(N)
        .map(|c| c.iter().sum::<f64>())
        .fold(0.0, f64::max);
    let row_max = row_sums(a, |rows| rows.iter().copied().fold(0.0, f64::max));
    (mid, Some((row_max, col_max)))
}

/// `f` of the float row sums of `m` (each summed over the columns in order, as the norms of
/// this module and the settle estimates take them), in a buffer on the stack up to 64 rows.
pub fn row_sums<R>(m: &DMatrix<f64>, f: impl FnOnce(&mut [f64]) -> R) -> R {
    let n = m.nrows();
    let mut stack = [0.0f64; 64];
    let mut heap = Vec::new();
    let rows: &mut [f64] = if n <= stack.len() {
        &mut stack[..n]
    } else {
        heap.resize(n, 0.0);
        &mut heap
    };
    for col in m.as_slice().chunks_exact(n.max(1)) {
        for (r, &x) in rows.iter_mut().zip(col) {
            *r += x;
        }
    }
    f(rows)
}

/// [`gemm`] for `N × N` column-major slices, with `N` known at compile time.
fn gemm_square<const N: usize>(a: &[f64], b: &[f64]) -> DMatrix<f64> {
    let mut out = Vec::with_capacity(N * N);
    for j in 0..N {
        let mut col = [0.0f64; N];
        for k in 0..N {
            let s = b[j * N + k];
            for (i, o) in col.iter_mut().enumerate() {
                *o += a[k * N + i] * s;
            }
        }
        out.extend_from_slice(&col);
    }
    DMatrix::from_vec(N, N, out)
}

/// The ordered product `F_N ⋯ F_1` of non-negative relative enclosures (the first applied
/// first), one GEMM per factor (enclosed; [`NonNegMr::mul`]).
///
/// # Panics
/// If `factors` is empty.
pub fn nonneg_product<'a>(factors: impl IntoIterator<Item = &'a NonNegMr>) -> NonNegMr {
    let mut it = factors.into_iter();
    let first = it.next().expect("product of no factors").clone();
    it.fold(first, |acc, f| f.mul(&acc))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rigor::scalar::iv;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// `gemm` is the float product: against an exact rational product of small-integer
    /// matrices scaled by powers of two (so every entry and partial sum is exact and the
    /// float result must equal it), and against nalgebra's product within the rounding lemma
    /// `|fl(AB) − AB| ≤ γ_k|A||B|` on random reals: empty shapes, the unrolled squares
    /// `2 … 8` and nalgebra's product for the other shapes up to 31 × 31.
    #[test]
    fn gemm_is_the_float_product() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for (r, k, c) in [
            (0, 3, 2),
            (3, 0, 2),
            (2, 3, 0),
            (1, 1, 1),
            (4, 4, 4),
            (3, 7, 5),
        ]
        .into_iter()
        .chain((2..=9).map(|n| (n, n, n)))
        .chain((0..20).map(|i| (1 + i % 31, 1 + (7 * i) % 31, 1 + (13 * i) % 31)))
        {
            let ints = |rows, cols, rng: &mut ChaCha8Rng| {
                DMatrix::from_fn(rows, cols, |_, _| rng.gen_range(-50i64..50))
            };
            let (ai, bi) = (ints(r, k, &mut rng), ints(k, c, &mut rng));
            let exact = &ai * &bi;
            let scale = |m: &DMatrix<i64>, f: f64| m.map(|x| x as f64 * f);
            let g = gemm(&scale(&ai, 0.25), &scale(&bi, 0.5));
            assert_eq!(g.shape(), (r, c));
            for (x, e) in g.iter().zip(exact.iter()) {
                assert_eq!(*x, *e as f64 * 0.125, "{r}x{k}x{c}");
            }
            let a = DMatrix::from_fn(r, k, |_, _| rng.gen_range(-1.0..1.0));
            let b = DMatrix::from_fn(k, c, |_, _| rng.gen_range(-1.0..1.0));
            let (g, n) = (gemm(&a, &b), &a * &b);
            let bound = (a.abs() * b.abs()) * (2.0 * gamma(k));
            for i in 0..r {
                for j in 0..c {
                    assert!(
                        (g[(i, j)] - n[(i, j)]).abs() <= bound[(i, j)],
                        "{r}x{k}x{c}"
                    );
                }
            }
        }
    }

    /// The fused small kernel of `NonNegMr::mul` gives the floats of the general path: the
    /// product of `gemm` and the sums of `norm_inf_up`, `norm_one_up`, bit for bit.
    #[test]
    fn small_products_are_the_general_ones() {
        fn check<const N: usize>(rng: &mut ChaCha8Rng) {
            let m = |rng: &mut ChaCha8Rng| DMatrix::from_fn(N, N, |_, _| rng.gen_range(0.0..1.0));
            let (a, b) = (m(rng), m(rng));
            let (mid, sums) = mul_small::<N>(&a, &b);
            let (sa, sb) = sums.unwrap();
            assert_eq!(mid, gemm(&a, &b), "N = {N}");
            let point = |mid| NonNegMr {
                mid,
                rel: 0.0,
                abs: 0.0,
            };
            let (x, y) = (point(a), point(b));
            let phi = inv_one_minus_gamma(N);
            assert_eq!(up(sa * phi).to_bits(), x.norm_inf_up().to_bits(), "N = {N}");
            assert_eq!(up(sb * phi).to_bits(), y.norm_one_up().to_bits(), "N = {N}");
        }
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        for _ in 0..20 {
            check::<2>(&mut rng);
            check::<3>(&mut rng);
            check::<4>(&mut rng);
            check::<5>(&mut rng);
            check::<6>(&mut rng);
            check::<7>(&mut rng);
            check::<8>(&mut rng);
        }
    }

    /// The table holds the floats the interval formulas give, and `γ_k` is what it says:
    /// `k u/(1 − k u) ≤ γ_k` checked in exact rational arithmetic for small `k` (`u = 2⁻⁵³`:
    /// `γ_k (2⁵³ − k) ≥ k` with `γ_k` scaled to an integer).
    #[test]
    fn gamma_table_is_the_formula() {
        for k in (0..GAMMA_TABLE + 10).chain([5000, 1 << 40]) {
            assert_eq!(gamma(k).to_bits(), gamma_of(k).to_bits(), "k = {k}");
            assert_eq!(
                inv_one_minus_gamma(k).to_bits(),
                inv_one_minus_gamma_of(k).to_bits(),
                "k = {k}"
            );
        }
        for k in 1..200u64 {
            // γ_k = m·2^e exactly; compare γ_k(2⁵³ − k) with k as 128-bit integers.
            let g = gamma(k as usize);
            let e = g.log2().floor() as i32 - 52;
            let m = (g / 2f64.powi(e)) as u128;
            assert_eq!(m as f64 * 2f64.powi(e), g);
            let lhs = m * ((1u128 << 53) - k as u128);
            let rhs_shift = -e; // γ_k ≥ k/(2⁵³ − k) ⇔ m(2⁵³ − k) ≥ k·2^(−e)
            assert!(lhs >= (k as u128) << rhs_shift, "k = {k}");
        }
    }

    fn random_imatrix(rng: &mut ChaCha8Rng, r: usize, c: usize, nonneg: bool) -> IMatrix {
        IMatrix::from_fn(r, c, |_, _| {
            let m: f64 = if nonneg {
                rng.gen_range(0.0..1.0)
            } else {
                rng.gen_range(-1.0..1.0)
            };
            let w: f64 = rng.gen_range(0.0..1e-10) * m.abs();
            iv(m - w, m + w)
        })
    }

    #[test]
    fn general_product_encloses_interval_product_members() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for _ in 0..20 {
            let a = random_imatrix(&mut rng, 7, 9, false);
            let b = random_imatrix(&mut rng, 9, 5, false);
            let c = MrMatrix::from_imatrix(&a)
                .mul(&MrMatrix::from_imatrix(&b))
                .to_imatrix();
            let ci = a.mul(&b);
            // Vertices (corners) products: every member of the interval product of ends.
            let lo = IMatrix::from_fn(7, 9, |i, j| point(a[(i, j)].inf()));
            let hi = IMatrix::from_fn(9, 5, |i, j| point(b[(i, j)].sup()));
            let v = lo.mul(&hi);
            for i in 0..7 {
                for j in 0..5 {
                    assert!(
                        v[(i, j)].subset(c[(i, j)]),
                        "{:?} ⊄ {:?}",
                        v[(i, j)],
                        c[(i, j)]
                    );
                    // Not much wider than the interval product.
                    assert!(c[(i, j)].wid() <= 4.0 * ci[(i, j)].wid() + 1e-14);
                }
            }
        }
    }

    #[test]
    fn nonneg_product_encloses_corner_products() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let fs: Vec<IMatrix> = (0..30)
            .map(|_| random_imatrix(&mut rng, 6, 6, true).scale(point(1.0 / 3.0)))
            .collect();
        let nm: Vec<NonNegMr> = fs.iter().map(NonNegMr::from_imatrix).collect();
        let p = nonneg_product(&nm).to_imatrix();
        for pick in [0usize, 1] {
            let corners: Vec<IMatrix> = fs
                .iter()
                .map(|f| {
                    IMatrix::from_fn(6, 6, |i, j| {
                        point(if pick == 0 {
                            f[(i, j)].inf()
                        } else {
                            f[(i, j)].sup()
                        })
                    })
                })
                .collect();
            let exact = corners
                .iter()
                .skip(1)
                .fold(corners[0].clone(), |acc, f| f.mul(&acc));
            for i in 0..6 {
                for j in 0..6 {
                    assert!(exact[(i, j)].subset(p[(i, j)]));
                }
            }
        }
        // A tampered midpoint (one entry moved by far more than the radius) leaves the truth.
        let mut bad = nonneg_product(&nm);
        bad.mid[(0, 0)] *= 1.0 + 1e-6;
        let exact = fs[1..]
            .iter()
            .map(|f| IMatrix::from_fn(6, 6, |i, j| point(f[(i, j)].mid())))
            .fold(
                IMatrix::from_fn(6, 6, |i, j| point(fs[0][(i, j)].mid())),
                |acc, f| f.mul(&acc),
            );
        assert!(!exact[(0, 0)].subset(bad.to_imatrix()[(0, 0)]));
    }

    #[test]
    fn underflow_is_covered() {
        let tiny = 1e-310;
        let a = NonNegMr {
            mid: DMatrix::from_element(3, 3, tiny),
            rel: 0.0,
            abs: 0.0,
        };
        let b = NonNegMr {
            mid: DMatrix::from_element(3, 3, 1e-10),
            rel: 0.0,
            abs: 0.0,
        };
        let c = a.mul(&b);
        assert!(c.abs >= 3.0 * ETA);
        let s = a.scale(iv(1e-10, 1e-10));
        assert!(s.abs > 0.0);
    }

    #[test]
    fn scale_and_identity_enclose() {
        let x = NonNegMr {
            mid: DMatrix::from_fn(2, 2, |i, j| (i + 2 * j) as f64 / 3.0),
            rel: 1e-15,
            abs: 0.0,
        };
        let s = iv(0.1, 0.1 + 1e-12);
        let y = x.scale(s).add_identity().to_imatrix();
        let xi = x.to_imatrix();
        for i in 0..2 {
            for j in 0..2 {
                let want = xi[(i, j)] * s + point((i == j) as u8 as f64);
                assert!(want.subset(y[(i, j)]), "{want:?} ⊄ {:?}", y[(i, j)]);
            }
        }
    }
}
