//! Matrix exponential enclosures (issue B): scaled Taylor series with a proved tail bound,
//! then repeated squaring, all in interval arithmetic (inari has no `exp` without MPFR, and
//! none is needed: only `+ − × ÷`).
//!
//! Three entry points:
//!
//! - [`expm_enclosure`]: `exp(A)` for every `A` in a square interval matrix (general case);
//! - [`expm_neg_laplacian`]: `exp(−t L)` for Laplacian members `L` and `t ≥ 0`, written so that
//!   every intermediate is entrywise non-negative (no cancellation), with the result clipped to
//!   the doubly-stochastic box `[0, 1]`: widths of long products of such factors grow
//!   linearly in the number of factors, not exponentially (docs/design.md, "Tighter rates");
//! - [`product`]: the window product `F_N ⋯ F_1` of interval factors.
//!
//! # The common core (proof)
//!
//! Let `𝐀` be an interval matrix and `a ≥ ‖A‖_∞` for every `A ∈ 𝐀` (from
//! [`IMatrix::norm_inf_upper`], rounded up). Choose the least `s ≥ 0` with `a / 2^s ≤ 1/2`
//! and put `𝐁 = 𝐀 · 2^{−s}` (interval scaling, enclosed) and `b ≥ a / 2^s` (rounded up), so
//! every `B = A/2^s` lies in `𝐁` and has `‖B‖_∞ ≤ b ≤ 1/2`.
//!
//! *Taylor part.* `T_K(𝐁) = Σ_{j=0}^{K} 𝐁^j / j!`, evaluated by Horner
//! (`P_K = I`, `P_{j−1} = I + (𝐁 P_j)/j`, `T_K = P_0`) in interval arithmetic. By inclusion
//! isotonicity of interval operations, `T_K(B) ∈ T_K(𝐁)` for every `B ∈ 𝐁` (each occurrence of
//! `𝐁` ranging independently only enlarges the set).
//!
//! *Tail.* `‖·‖_∞` is submultiplicative, so `‖B^j‖ ≤ b^j` and, since
//! `(K+1)!/(K+1+i)! ≤ (K+2)^{−i}`,
//! `‖Σ_{j>K} B^j/j!‖_∞ ≤ Σ_{i≥0} b^{K+1+i}/(K+1+i)! ≤ b^{K+1}/(K+1)! · 1/(1 − b/(K+2)) =: r`
//! (computed in interval arithmetic, upper end taken). Every entry of a matrix is bounded in
//! modulus by its `∞`-norm, so `exp(B) ∈ T_K(𝐁) + [−r, r]` entrywise. When every member `B`
//! of interest is entrywise non-negative, so is the tail, and `[0, r]` suffices.
//! `K` is the least degree `≤ 16` with `r ≤ 10⁻¹⁹` (always attained: at `b = 1/2`, `K = 16`
//! gives `r < 2.3·10⁻²⁰`); a small `b` (short held segments) needs far fewer terms. The
//! choice of `K` only affects width, never validity: `r` is the bound for the `K` used.
//!
//! *Squaring.* `exp(A) = exp(B)^{2^s}`. If `𝐄 ∋ exp(B)` then the interval product `𝐄·𝐄`
//! contains `{X Y : X, Y ∈ 𝐄} ∋ exp(B)²`; `s` squarings give an enclosure of `exp(A)`.

use inari::Interval;

use super::matrix::IMatrix;
use super::mr::{add_up, gamma, mul_up, spacing, up, MrMatrix, NonNegMr, ETA};
use super::scalar::{iv, point, sub_dir};
use nalgebra::DMatrix;

/// Largest Taylor degree `K`. With `‖B‖_∞ ≤ 1/2` the tail is then below `2.3·10⁻²⁰`, far under
/// one ulp of the entries that matter (the identity part is `1`).
pub const TAYLOR_DEGREE: usize = 16;

/// Target for the tail bound `r`: the degree used is the least one reaching it.
const TAIL_TARGET: f64 = 1e-19;

/// The least degree `K ≤ TAYLOR_DEGREE` whose tail bound
/// `r = b^{K+1}/(K+1)! · 1/(1 − b/(K+2))` (rounded up) is `≤ TAIL_TARGET`, with that `r`
/// (`K = TAYLOR_DEGREE` and its `r` if none reaches it). Requires `0 ≤ b ≤ 1/2`.
fn taylor_degree_and_tail(b: f64) -> (usize, f64) {
    let bn = point(b);
    // term = b^{K+1}/(K+1)!, enclosed, updated for K = 0, 1, 2, …
    let mut term = bn;
    let mut k = 0;
    loop {
        let q = bn / point((k + 2) as f64);
        let r = (term / (point(1.0) - q)).sup();
        if r <= TAIL_TARGET || k == TAYLOR_DEGREE {
            return (k, r);
        }
        k += 1;
        term = term * bn / point((k + 1) as f64);
    }
}

/// Largest number of squarings accepted; beyond that (`‖A‖_∞ > 2^{999}`) the enclosure is
/// the whole real line in every entry (true, and useless, as any finite answer would be).
const MAX_SQUARINGS: u32 = 1000;

/// `A / d` entrywise (enclosed; one outward rounding per entry).
fn div_scalar(a: &IMatrix, d: Interval) -> IMatrix {
    IMatrix::from_fn(a.rows(), a.cols(), |i, j| a[(i, j)] / d)
}

/// `A + x` entrywise (enclosed).
fn add_entrywise(a: &IMatrix, x: Interval) -> IMatrix {
    IMatrix::from_fn(a.rows(), a.cols(), |i, j| a[(i, j)] + x)
}

/// Entries all `(−∞, ∞)`: the trivial enclosure.
fn entire(n: usize) -> IMatrix {
    IMatrix::from_fn(n, n, |_, _| Interval::ENTIRE)
}

/// The core described in the module docs: an enclosure of `exp(A)` for every `A ∈ a`, and,
/// with `nonneg`, for every `A ∈ a` that is entrywise non-negative (the tail is then put in
/// `[0, r]` instead of `[−r, r]`). `None` when the norm bound is not finite or too large.
fn scaled_taylor_squaring(a: &IMatrix, nonneg: bool) -> Option<IMatrix> {
    let n = a.rows();
    assert_eq!(n, a.cols(), "the matrix exponential needs a square matrix");
    // `norm_inf_upper` needs finite, non-empty entries; otherwise there is no finite bound.
    let bounded = (0..n).all(|i| {
        (0..n).all(|j| {
            let x = a[(i, j)];
            !x.is_empty() && x.inf().is_finite() && x.sup().is_finite()
        })
    });
    if !bounded {
        return None;
    }
    let norm = a.norm_inf_upper();
    if !norm.is_finite() {
        return None;
    }
    // Least s with norm / 2^s ≤ 1/2; `p = 2^s` is exact (doubling, no overflow for s ≤ 1000).
    let mut s = 0u32;
    let mut p = 1.0f64;
    while norm > 0.5 * p {
        if s == MAX_SQUARINGS {
            return None;
        }
        s += 1;
        p *= 2.0;
    }
    let pi = point(p);
    let b = div_scalar(a, pi);
    // b_norm ≥ ‖A‖/2^s ≥ ‖B‖ for every member; ≤ 1/2 up to rounding of an exact division.
    let b_norm = (point(norm) / pi).sup();

    // Tail bound r = b^{K+1}/(K+1)! / (1 − b/(K+2)), rounded up, for the degree K used.
    let (degree, r) = taylor_degree_and_tail(b_norm);

    // Horner: P_K = I, P_{j−1} = I + (B P_j)/j; then the tail [−r, r] (or [0, r]) is added.
    let tail = if nonneg { iv(0.0, r) } else { iv(-r, r) };
    let mut e = IMatrix::identity(n);
    for j in (1..=degree).rev() {
        let mut next = b.mul(&e);
        let jj = point(j as f64);
        for i in 0..n {
            for k in 0..n {
                next[(i, k)] /= jj;
            }
            next[(i, i)] += point(1.0);
        }
        e = next;
    }
    e = add_entrywise(&e, tail);

    for _ in 0..s {
        e = e.mul(&e);
    }
    Some(e)
}

/// An enclosure of `{exp(A) : A ∈ a}` for a square interval matrix `a` (enclosed).
///
/// Definition: `exp(A) = Σ_{j≥0} A^j/j!`. Method and proof: scaling by `2^{−s}` so that
/// `‖A‖_∞/2^s ≤ 1/2`, interval Taylor polynomial of degree `K ≤` [`TAYLOR_DEGREE`] by Horner, the
/// tail `‖Σ_{j>K} B^j/j!‖_∞ ≤ ‖B‖^{K+1}/(K+1)! · 1/(1 − ‖B‖/(K+2))` added as `[−r, r]` to every
/// entry, then `s` interval squarings; see the module documentation for the full argument.
///
/// Widths: for a general matrix, squaring doubles relative widths roughly `s` times (wrapping);
/// for Laplacian exponentials prefer [`expm_neg_laplacian`], which avoids cancellation.
/// If `‖A‖_∞` cannot be bounded by a finite number below `2^{999}`, every entry is `(−∞, ∞)`.
///
/// # Panics
/// If `a` is not square.
pub fn expm_enclosure(a: &IMatrix) -> IMatrix {
    scaled_taylor_squaring(a, false).unwrap_or_else(|| entire(a.rows()))
}

/// An enclosure of `e^{x}` for every `x ≥ 0` in `x` (the 1×1 non-negative case of the core:
/// all Taylor terms are non-negative, the tail lies in `[0, r]`). Requires `x.inf() ≥ 0`.
fn exp_nonneg_scalar(x: Interval) -> Interval {
    debug_assert!(x.inf() >= 0.0);
    // `scaled_taylor_squaring(&[x], true)` operation for operation, on the scalar (no 1×1
    // matrices: this runs once per held factor). `IMatrix::mul` skips a zero left factor and
    // accumulates `a.mul_add(b, 0)`; the norm of one entry is its magnitude (exact).
    let zero = point(0.0);
    let product = |a: Interval, b: Interval| if a == zero { zero } else { a.mul_add(b, zero) };
    if x.is_empty() || !x.inf().is_finite() || !x.sup().is_finite() {
        return iv(1.0, f64::INFINITY);
    }
    let norm = x.mag();
    let mut s = 0u32;
    let mut p = 1.0f64;
    while norm > 0.5 * p {
        if s == MAX_SQUARINGS {
            return iv(1.0, f64::INFINITY);
        }
        s += 1;
        p *= 2.0;
    }
    let pi = point(p);
    let b = x / pi;
    let b_norm = (point(norm) / pi).sup();
    let (degree, r) = taylor_degree_and_tail(b_norm);
    let mut e = point(1.0);
    for j in (1..=degree).rev() {
        let mut next = product(b, e);
        next /= point(j as f64);
        next += point(1.0);
        e = next;
    }
    e += iv(0.0, r);
    for _ in 0..s {
        e = product(e, e);
    }
    e
}

/// `x ∩ y`, or `x` itself when the intersection is empty.
///
/// Used to tighten an enclosure with a property every member of interest has: if the
/// intersection is empty there is no member of interest and any answer is (vacuously) an
/// enclosure, so keeping `x` avoids propagating empty intervals.
fn tighten(x: Interval, y: Interval) -> Interval {
    let z = x.intersection(y);
    if z.is_empty() {
        x
    } else {
        z
    }
}

/// An enclosure of `exp(−t L)` for every Laplacian member `L ∈ l` and every `t ∈ t` with
/// `t ≥ 0` (enclosed): the factor of a held Laplacian segment, `L = D W Dᵀ`, `t = k h`.
///
/// # What is assumed about `L`
///
/// The claim is about the members `L ∈ l` that are *symmetric, have zero row sums and
/// non-positive off-diagonal entries* (a weighted graph Laplacian with non-negative edge
/// weights; such an `L` is automatically positive semidefinite by diagonal dominance, though
/// the proof does not use it). The caller guarantees that the true matrix is such a member;
/// members of `l` that are not Laplacians are not covered. Only the part `t ≥ 0` of `t` is
/// covered. If `l` holds no Laplacian at all the result is finite but says nothing.
///
/// # Proof
///
/// 1. *Tightening the input* (valid for every member of interest): off-diagonals are
///    intersected with `(−∞, 0]`, mirrored entries with each other (symmetry), each diagonal
///    entry with `−Σ_{j≠i} l_ij` (zero row sums) and with `[0, ∞)`, and `t` with `[0, ∞)`.
/// 2. *Shift.* Let `c` be a float `≥ sup l_ii` for all `i`. Since `cI` commutes with `L`,
///    `exp(−tL) = e^{−tc} · exp(N)` with `N = t(cI − L)`, and `N` is entrywise non-negative
///    (diagonal `t(c − l_ii) ≥ 0`, off-diagonal `−t l_ij ≥ 0`); its interval enclosure
///    `t·(cI − 𝐥)` has non-negative lower ends too (outward rounding of products and
///    differences of non-negative numbers stays `≥ 0`).
/// 3. *`exp(N)` without cancellation.* The core (module docs) with `N ≥ 0`: every Horner
///    term, the tail (`[0, r]`), and every squaring involve only non-negative quantities, so
///    relative widths stay at a few ulps per operation. It is evaluated by float GEMMs with
///    the proved relative error bounds of [`super::mr`] in [`expm_neg_laplacian_mr`] (what
///    the window and piece products use); this function is the same computation in interval
///    arithmetic (the reference the float version is tested against).
/// 4. *`e^{−tc}`* is enclosed as `1 / 𝐞` where `𝐞 ∋ e^{tc}` comes from the same core on the
///    1×1 matrix `[t c]` (non-negative: all Taylor terms `≥ 0`, tail in `[0, r]`); `𝐞 ≥ 1`, so
///    the division is safe.
/// 5. *Clipping.* `exp(−tL)` is entrywise non-negative (it is `e^{−tc}·exp(N)`, a positive
///    multiple of a non-negative matrix), its rows sum to `1` (`L1 = 0` gives
///    `exp(−tL)1 = 1`), and it is symmetric. A non-negative row summing to `1` has entries in
///    `[0, 1]`; symmetry makes the matrix doubly stochastic. So each entry is intersected
///    with `[0, 1]` and with its mirror: both hold for every member of interest.
///
/// The product of two enclosures in step 4–5 treats the two occurrences of `t` independently,
/// which only enlarges the set; for narrow `t` (e.g. `k·h` with exact floats) this is harmless.
///
/// # Panics
/// If `l` is not square, or if `t` has no non-negative part.
pub fn expm_neg_laplacian(l: &IMatrix, t: Interval) -> IMatrix {
    let n = l.rows();
    let out = match shifted_generator(l, t) {
        None => IMatrix::from_fn(n, n, |_, _| iv(0.0, 1.0)),
        Some((nmat, shift)) => match scaled_taylor_squaring(&nmat, true) {
            Some(e) => e.scale(shift),
            None => IMatrix::from_fn(n, n, |_, _| iv(0.0, 1.0)),
        },
    };
    clip_doubly_stochastic(out)
}

/// The held factor `exp(−t L)` of [`expm_neg_laplacian`] as a midpoint–radius enclosure
/// (an [`MrMatrix`] with non-negative midpoints; [`NonNegMr::from_mr`] makes it relative for
/// long products), before the clipping of step 5 (enclosed): steps 1–4 with the Taylor
/// polynomial, the tail and the squarings of `N = t(cI − L) ≥ 0` evaluated by float GEMMs with
/// the proved relative error bounds of [`super::mr`] (all terms non-negative: no cancellation,
/// the relative radius grows by about `(n + 3)u` per Horner step and doubles per squaring).
/// The degree is the least one whose tail bound reaches `10⁻¹⁹` (tier-2 segments:
/// `‖N‖_∞ ≈ 0.1–0.2`, degree 12–13, no squaring).
///
/// # Panics
/// As [`expm_neg_laplacian`].
pub fn expm_neg_laplacian_mr(l: &IMatrix, t: Interval) -> MrMatrix {
    let n = l.rows();
    // Every member of interest lies in [0, 1]: |X − ½| ≤ ½.
    let unit = || MrMatrix {
        mid: DMatrix::from_element(n, n, 0.5),
        rad: DMatrix::from_element(n, n, 0.5),
    };
    let Some((nmat, shift)) = shifted_generator(l, t) else {
        return unit();
    };
    match taylor_squaring_nonneg(&nmat) {
        Some(e) => {
            let x = scale_nonneg(e, shift);
            if x.rad.iter().all(|r| r.is_finite()) {
                x
            } else {
                unit()
            }
        }
        None => unit(),
    }
}

/// `s·X` for every `s` in the non-negative interval `s` and every member `X` of `e` (a
/// midpoint–radius matrix with non-negative midpoints), enclosed: `M' = fl(s̃M)` with `s̃` the
/// float midpoint of `s` and `|s − s̃| ≤ d`; `|sX − M'| ≤ s̄R + dM + |s̃M − M'|`, the last term
/// exact by the error-free product `fma(s̃, M, −M')` (Ogita–Rump–Oishi, TwoProduct) when
/// `M'` is at least `2⁻⁹⁶⁹` (no underflow in the error term), else bounded by one spacing of
/// `M'` plus `η`.
fn scale_nonneg(mut e: MrMatrix, s: Interval) -> MrMatrix {
    let (r, c) = (e.rows(), e.cols());
    if s.is_empty() || !(s.inf() >= 0.0) || !s.sup().is_finite() {
        return MrMatrix {
            mid: DMatrix::zeros(r, c),
            rad: DMatrix::from_element(r, c, f64::INFINITY),
        };
    }
    let st = s.mid();
    let d = sub_dir(s.sup(), st, true).max(sub_dir(st, s.inf(), true));
    let hi = s.sup();
    // In place, entry by entry: the new midpoint `p` and radius from the old `m`, `rad`.
    let tiny = 2f64.powi(-969);
    let entries = e.mid.as_mut_slice().iter_mut().zip(e.rad.as_mut_slice());
    if hi <= 1.0 && d <= 1.0 {
        // `s ⊆ [0, 1]` (a shift `e^{−tc}`): `hi·R + d·M + err` is three roundings of
        // non-negative floats with multipliers at most 1, bounded by `inflate`; below `tiny`
        // the error of `p` is at most half a spacing plus `η/2`, under `spacing_floor(p)`.
        // Branch free, so that the loop vectorises.
        for (m, rad) in entries {
            let old = *m;
            let p = st * old;
            let exact = st.mul_add(old, -p).abs();
            let err = if p.abs() >= tiny {
                exact
            } else {
                spacing_floor(p)
            };
            // An exact entry stays exact (zero radius, zero error): no floor is added.
            let exact_entry = (*rad == 0.0) & ((d == 0.0) | (old == 0.0)) & (err == 0.0);
            let bound = inflate(hi.mul_add(*rad, d * old) + err);
            *rad = if exact_entry { 0.0 } else { bound };
            *m = p;
        }
    } else {
        for (m, rad) in entries {
            let old = *m;
            let p = st * old;
            let err = if p.abs() >= tiny {
                st.mul_add(old, -p).abs()
            } else {
                up(spacing(p) + ETA)
            };
            *rad = add_up(add_up(mul_up(hi, *rad), mul_up(d, old)), err);
            *m = p;
        }
    }
    e
}

/// Step 1 of [`expm_neg_laplacian`] for the off-diagonal entries: symmetry (every mirrored
/// pair intersected, or none when one intersection is empty, as [`IMatrix::symmetrize`]), then
/// every off-diagonal entry intersected with `(−∞, 0]` ([`tighten`]). Pairs of exact zeros
/// (absent or silent edges) are skipped: both steps leave `[0, 0]` as it is, and most pairs of
/// a sparse graph are such.
fn tighten_off_diagonal(l: &IMatrix) -> IMatrix {
    let n = l.rows();
    let zero = |x: Interval| x.inf() == 0.0 && x.sup() == 0.0;
    let pairs: Vec<(usize, usize)> = (0..n)
        .flat_map(|i| (0..i).map(move |j| (i, j)))
        .filter(|&(i, j)| !(zero(l[(i, j)]) && zero(l[(j, i)])))
        .collect();
    let mut lt = l.clone();
    let meets: Vec<Interval> = pairs
        .iter()
        .map(|&(i, j)| l[(i, j)].intersection(l[(j, i)]))
        .collect();
    if meets.iter().all(|x| !x.is_empty()) {
        for (&(i, j), &x) in pairs.iter().zip(&meets) {
            lt[(i, j)] = x;
            lt[(j, i)] = x;
        }
    }
    let nonpositive = iv(f64::NEG_INFINITY, 0.0);
    for &(i, j) in &pairs {
        lt[(i, j)] = tighten(lt[(i, j)], nonpositive);
        lt[(j, i)] = tighten(lt[(j, i)], nonpositive);
    }
    lt
}

/// Steps 1–2 and 4 of [`expm_neg_laplacian`]: the non-negative `N = t(cI − L)` (enclosed) and
/// `e^{−tc}` (enclosed), or `None` when `c` or `t` is not finite.
fn shifted_generator(l: &IMatrix, t: Interval) -> Option<(IMatrix, Interval)> {
    let n = l.rows();
    assert_eq!(n, l.cols(), "a Laplacian is square");
    let t = t.intersection(iv(0.0, f64::INFINITY));
    assert!(!t.is_empty(), "expm_neg_laplacian needs t ≥ 0");

    // 1. Tighten the input with the Laplacian structure.
    let zero = |x: Interval| x.inf() == 0.0 && x.sup() == 0.0;
    let mut lt = tighten_off_diagonal(l);
    // Exact zeros are skipped below too: subtracting `[0, 0]` changes nothing.
    for i in 0..n {
        let off = (0..n)
            .filter(|&j| j != i && !zero(lt[(i, j)]))
            .fold(point(0.0), |acc, j| acc - lt[(i, j)]);
        let d = tighten(lt[(i, i)], off);
        lt[(i, i)] = tighten(d, iv(0.0, f64::INFINITY));
    }

    // 2. Shift: c ≥ every diagonal entry, N = t (cI − L) ≥ 0.
    let c = (0..n).map(|i| lt[(i, i)].sup()).fold(0.0, f64::max);
    if !c.is_finite() || !t.sup().is_finite() {
        return None;
    }
    let ci = point(c);
    let nmat = IMatrix::from_fn(n, n, |i, j| {
        if i != j && zero(lt[(i, j)]) {
            return point(0.0); // t·0, exactly
        }
        let x = if i == j { ci - lt[(i, i)] } else { -lt[(i, j)] };
        // Both factors are ≥ 0 (c ≥ sup l_ii; off-diagonals ≤ 0), so is the product.
        t * x
    });
    // 4. e^{−tc} from a non-negative series.
    let shift = point(1.0) / exp_nonneg_scalar(t * ci);
    Some((nmat, shift))
}

/// `inflate(x̃) ≥ X` for the exact value `X` of an expression of non-negative floats
/// evaluated in round-to-nearest with computed value `x̃`: at most eight operations (`+`, `×`,
/// `÷`, fused multiply–add), at most six on any path from an operand to the result, every
/// multiplier at most `1 + 10⁻⁶` and every divisor at least 1.
///
/// Proof. For one operation with exact result `z ≥ 0` on the computed operands,
/// `z ≤ fl(z)(1 + u) + η/2` (Higham, *Accuracy and Stability of Numerical Algorithms*, 2nd
/// ed., (2.5) in the normal range, and the absolute error `η/2` of a subnormal result). Every
/// operation is non-decreasing in its operands, so by induction over the expression tree a
/// node of depth `d` satisfies `X ≤ x̃(1 + u)^d + e` with `e` at most the sum over the
/// operations below it of `η/2` times the multipliers above them, `(1 + u)^6(1 + 10⁻⁶)^6`:
/// `X ≤ x̃(1 + u)⁶ + 4.01η ≤ x̃(1 + 16u) + FLOOR =: y` ([`FLOOR`] `= 2⁻⁹⁰⁰ ≫ 4.01η`). Then `fl(y)` (one fused multiply–add) is
/// within half a spacing of `y`, and the next float above it is `≥ y`. A non-finite `y` gives
/// `+∞`.
#[inline(always)]
fn inflate(x: f64) -> f64 {
    let y = x.mul_add(1.0 + 16.0 * super::mr::U, FLOOR);
    // y ≥ FLOOR > 0 when finite: the next float above is one bit pattern up. (A select, not
    // a branch: NaN and +∞ fail the comparison.)
    let next = f64::from_bits(y.to_bits().wrapping_add(1));
    if y < f64::INFINITY {
        next
    } else {
        f64::INFINITY
    }
}

/// Entries of `B` whose radius is at most this fraction of their midpoint join the relative
/// part `βB_m` of [`taylor_squaring_nonneg`]'s input bound; the others go to `Z`. Any value is
/// sound (`β` is the largest ratio taken), the choice only trades width for work: a `Z` that
/// is not diagonal costs a third GEMM per Horner step. `10⁻⁹`, not less: decimal sample
/// times make a step `h = t_{i+1} − t_i` uncertain by up to `ulp(t)/h` relative, a factor
/// common to every entry of one segment's generator (`1.4·10⁻¹²` at `t = 100`, `h = 0.01`:
/// with `10⁻¹²` a third of tier2's segments took the three-GEMM path for no gain in width).
const REL_KNOWN: f64 = 1e-9;

/// The absolute floor of the Horner radii in [`taylor_squaring_nonneg`]: `2⁻⁹⁰⁰` (biased
/// exponent `123`), a normal
/// float far above every `kη` it replaces and far below any quantity a claim depends on.
const FLOOR: f64 = f64::from_bits(123 << 52);

/// `max(spacing(x), FLOOR)` by bit operations (no subnormal arithmetic, no branch): for
/// finite `x` with biased exponent `e`, the spacing of the floats just above `|x|` is
/// `2^(e − 1075)`, the float with biased exponent `e − 52` (for `e > 52`); `FLOOR` has biased
/// exponent `123`, so the larger of the two is the float with biased exponent
/// `max(e − 52, 123)`. `+∞` for non-finite `x`.
#[inline(always)]
fn spacing_floor(x: f64) -> f64 {
    let e = (x.to_bits() >> 52) & 0x7ff;
    let s = f64::from_bits(e.saturating_sub(52).max(123) << 52);
    if e < 0x7ff {
        s
    } else {
        f64::INFINITY
    }
}

/// Step 5 of [`expm_neg_laplacian`]: every member of interest is doubly stochastic, so each
/// entry is intersected with `[0, 1]` and with its mirror.
fn clip_doubly_stochastic(out: IMatrix) -> IMatrix {
    let n = out.rows();
    let mut out = out.symmetrize().unwrap_or(out);
    let unit = iv(0.0, 1.0);
    for i in 0..n {
        for j in 0..n {
            out[(i, j)] = tighten(out[(i, j)], unit);
        }
    }
    out
}

/// The core (module docs) for a non-negative `N` in float GEMMs: `exp(N)` for every
/// entrywise non-negative member `N ∈ a`, as a [`MrMatrix`] with non-negative midpoints (enclosed). `None` when the norm
/// bound is not finite or too large.
///
/// Scaling by `2^{−s}` (exact), `𝐁 ⊆ ⟨B_m, B_r⟩` ([`MrMatrix::from_imatrix`]) with
/// `B_r ≤ βB_m + Z` (`β` from the entries known to [`REL_KNOWN`] relative, `Z` the radii of
/// the others, e.g. a diagonal entry `c − l_ii` of `[0, ulp]`); then Horner
/// `P_{j−1} = I + (B P_j)/j` on a per-entry midpoint–radius `⟨P_m, P_r⟩` (both `≥ 0`):
///
/// - `Q_m = fl(B_m P_m)`; for members `B`, `P`:
///   `|BP − Q_m| ≤ B_m(P_r(1 + β) + (β + γ_n)P_m) + Z(P_m + P_r) + nη` (Lemma D of
///   [`super::mr`] for `Q_m`; `Z(P_m + P_r)` a row scaling when `Z` is diagonal, else a GEMM
///   bounded by Lemma D); with `S̃ = fl(fma(1+β, P_r, fl((β+γ_n)P_m)))` (two roundings of
///   non-negative terms, each `x ≤ fl(x)(1 + u) + η/2`: the exact `S ≤ S̃(1 + u)² + 2η`) and
///   `G = fl(B_m S̃)`, `B_m S ≤ (1 + u)²(G + nη)/(1 − γ_n) + η` (`‖B_m‖_∞ ≤ ½`), i.e.
///   `(G + ν)φ_S + η` with `φ_S ≥ φ(1 + 2u)²` (`1 + 2u` is the float above 1) and `ν ≥ nη`;
///   the `η` goes into the absolute term `ν ≥ (n + 1)η` below (`ν ≥ 2⁻⁹⁰⁰` anyway);
/// - division by the integer `j` (one rounding, at most one [`spacing`] of the result) and the
///   radius divided by `j` rounded up;
/// - `+ I` on the diagonal (one rounding of a sum of non-negative floats, at most one spacing).
///
/// The roundings of the radius formulas themselves are bounded in one go, those of `S̃` by
/// `φ_S`, those of the radius after each step by [`inflate`] (a relative `16u` and `8η` per
/// entry), instead of rounding every operation upward: the loops then vectorise.
///
/// The tail `[0, r]` is added to every radius; the `s` squarings are [`MrMatrix::mul`]
/// products. Each step encloses the exact results over all members of its operands (the
/// occurrences of `B` vary independently, which only enlarges the set), so the result encloses
/// `T_K(B) + tail ∋ exp(B)` and after squaring `exp(N)`.
fn taylor_squaring_nonneg(a: &IMatrix) -> Option<MrMatrix> {
    let n = a.rows();
    let bounded = (0..n).all(|i| {
        (0..n).all(|j| {
            let x = a[(i, j)];
            !x.is_empty() && x.inf().is_finite() && x.sup().is_finite()
        })
    });
    if !bounded {
        return None;
    }
    let norm = a.norm_inf_upper();
    if !norm.is_finite() {
        return None;
    }
    let mut s = 0u32;
    let mut p = 1.0f64;
    while norm > 0.5 * p {
        if s == MAX_SQUARINGS {
            return None;
        }
        s += 1;
        p *= 2.0;
    }
    let pi = point(p);
    // (No squaring: dividing by 1 is exact, and skipped.)
    let bmr = if s == 0 {
        MrMatrix::from_imatrix(a)
    } else {
        MrMatrix::from_imatrix(&div_scalar(a, pi))
    };
    if !bmr.mid.iter().all(|&x| x >= 0.0) || !bmr.rad.iter().all(|r| r.is_finite()) {
        return None;
    }
    // |B − B_m| ≤ βB_m + Z: β from the entries known to REL_KNOWN relative, Z the others' radii.
    let mut beta = 0.0f64;
    let mut z = DMatrix::zeros(n, n);
    for i in 0..n {
        for j in 0..n {
            let (m, r) = (bmr.mid[(i, j)], bmr.rad[(i, j)]);
            if m > 0.0 && r <= REL_KNOWN * m {
                // r/m rounded once, the next float above bounds it (0 for exact entries).
                if r > 0.0 {
                    beta = beta.max(up(r / m));
                }
            } else {
                z[(i, j)] = r;
            }
        }
    }
    let z_diagonal = (0..n).all(|i| (0..n).all(|j| i == j || z[(i, j)] == 0.0));
    let z_zero = z.iter().all(|&x| x == 0.0);
    let zdiag: Vec<f64> = (0..n).map(|i| z[(i, i)]).collect();
    let b_norm = (point(norm) / pi).sup();
    let (degree, r) = taylor_degree_and_tail(b_norm);
    let g = gamma(n);
    let phi = (point(1.0) / (point(1.0) - point(g))).sup();
    let one_beta = up(1.0 + beta);
    let beta_g = up(beta + g);
    let ne = (n as f64) * ETA;
    // The absolute terms (nη of Lemma D, the spacing of a zero) raised to the normal float
    // FLOOR: sound (larger), and no radius is ever subnormal (subnormal operands cost a
    // microcode assist per operation; zero entries of a disconnected Laplacian's factor
    // made the Horner loop twenty times slower).
    // ν ≥ (n + 1)η, and φ_S ≥ φ(1 + 2u)² for the two roundings of S̃ (rounded up twice).
    let nu = ((n + 1) as f64 * ETA).max(FLOOR);
    let one_up = 1.0f64.next_up();
    let phi_s = up(up(phi * one_up) * one_up);
    // `x = [P_m | S]` (column-major, so `P_m` is the first `n²` entries and `S` the next) and
    // `y = B_m x = [Q_m | G]`: one GEMM per step for both products (one packing of `B_m`,
    // fewer edge kernels than two `n × n` products). `P_r` apart. No allocation in the loop.
    let nn = n * n;
    let mut x = DMatrix::zeros(n, 2 * n);
    let mut y = DMatrix::zeros(n, 2 * n);
    let mut pr = DMatrix::zeros(n, n);
    for i in 0..n {
        x[(i, i)] = 1.0; // P = I exactly
    }
    let mut zt = DMatrix::zeros(n, n);
    let mut sum = DMatrix::zeros(n, n);
    let general_z = !z_zero && !z_diagonal;
    for j in (1..=degree).rev() {
        // S̃ = fl((1 + β)P_r + (β + γ_n)P_m), two roundings accounted for by `phi_s`.
        {
            let (pm, sm) = x.as_mut_slice().split_at_mut(nn);
            for ((s, &m), &r) in sm.iter_mut().zip(pm.iter()).zip(pr.as_slice()) {
                *s = one_beta.mul_add(r, beta_g * m);
            }
        }
        bmr.mid.mul_to(&x, &mut y);
        // Z(P_m + P_r): a GEMM with Lemma D unless Z is diagonal (a row scaling, below).
        if general_z {
            let pm = &x.as_slice()[..nn];
            for ((s, &m), &r) in sum.as_mut_slice().iter_mut().zip(pm).zip(pr.as_slice()) {
                *s = up(m + r);
            }
            z.mul_to(&sum, &mut zt);
            for v in zt.as_mut_slice() {
                *v = up(up(up(*v + ne) * phi));
            }
        }
        let jf = j as f64;
        // Per entry (the same expression tree as one pass per operation): mid = fl(Q_m / j)
        // and ((G + ν)φ_S + Z(P_m + P_r) + ν)/j + spacing(mid), enclosed by `inflate`: a tree
        // of at most eight roundings, at most six on a path (ν ≥ (n + 1)η, φ_S ≥ φ).
        {
            let finish = |m: &mut f64, rr: &mut f64, q: f64, rad: f64| {
                let mid = q / jf;
                *m = mid;
                *rr = inflate((rad + nu) / jf + spacing_floor(mid));
            };
            let (qm, gm) = y.as_slice().split_at(nn);
            let zt = zt.as_slice();
            let pm = &mut x.as_mut_slice()[..nn];
            let pr = pr.as_mut_slice();
            // One loop per form of Z (chosen outside, so that each vectorises).
            if general_z {
                let entries = pm.iter_mut().zip(pr.iter_mut()).zip(qm).zip(gm);
                for ((((m, rr), &q), &g), &z) in entries.zip(zt) {
                    finish(m, rr, q, (g + nu) * phi_s + z);
                }
            } else if !z_zero {
                // Diagonal Z: row x scaled by z_xx (≤ ½: |B| ≤ ½ entrywise), column by column.
                let columns = pm
                    .chunks_exact_mut(n)
                    .zip(pr.chunks_exact_mut(n))
                    .zip(qm.chunks_exact(n))
                    .zip(gm.chunks_exact(n));
                for (((mc, rc), qc), gc) in columns {
                    let col = mc.iter_mut().zip(rc.iter_mut()).zip(qc).zip(gc);
                    for ((((m, rr), &q), &g), &z) in col.zip(&zdiag) {
                        let rad = (g + nu) * phi_s + z * (*m + *rr);
                        finish(m, rr, q, rad);
                    }
                }
            } else {
                let entries = pm.iter_mut().zip(pr.iter_mut()).zip(qm).zip(gm);
                for (((m, rr), &q), &g) in entries {
                    finish(m, rr, q, (g + nu) * phi_s);
                }
            }
        }
        for i in 0..n {
            x[(i, i)] += 1.0;
            pr[(i, i)] = up(pr[(i, i)] + spacing(x[(i, i)]));
        }
    }
    let mut e = MrMatrix {
        mid: x.columns(0, n).into_owned(),
        rad: pr,
    };
    if r > 0.0 {
        e.rad = e.rad.map(|x| up(x + r));
    }

    for _ in 0..s {
        e = e.mul(&e);
    }
    if !e.mid.iter().all(|x| *x >= 0.0) {
        // Round-to-nearest of non-negative quantities stays ≥ 0; this never happens.
        return None;
    }
    Some(e)
}

/// The window product `Φ = F_N ⋯ F_1` of interval factors, the first factor applied first:
/// `product(&[F_1, …, F_N]) = F_N · … · F_1` (enclosed: interval matrix products, built up as
/// `Φ_k = F_k Φ_{k−1}`). For non-negative doubly-stochastic factors every step multiplies the
/// accumulated radius by a matrix of `∞`-norm 1, so widths grow additively.
///
/// # Panics
/// If `factors` is empty (the dimension of the identity would be unknown) or shapes mismatch.
pub fn product(factors: &[IMatrix]) -> IMatrix {
    let (first, rest) = factors
        .split_first()
        .expect("product of no factors: dimension unknown");
    rest.iter().fold(first.clone(), |acc, f| f.mul(&acc))
}

/// The window product `F_N ⋯ F_1` of held factors given as midpoint–radius enclosures with
/// non-negative midpoints ([`expm_neg_laplacian_mr`]), the first applied first, by
/// [`super::mr::nonneg_product`] (one GEMM per factor, relative radii adding up), returned as
/// an interval matrix with every entry intersected with `[0, 1]` (enclosed: the caller
/// vouches that every member of interest of each factor is doubly stochastic — a held factor
/// is — and so is their product, whose entries therefore lie in `[0, 1]`). The identity for
/// no factors; every entry `(−∞, ∞)` when the radii are not finite (overflow), so that the
/// reasons for unproved claims can say so.
pub fn product_doubly_stochastic<'a>(
    n: usize,
    factors: impl IntoIterator<Item = &'a NonNegMr>,
) -> IMatrix {
    let mut factors = factors.into_iter().peekable();
    if factors.peek().is_none() {
        return IMatrix::identity(n);
    }
    let p = super::mr::nonneg_product(factors);
    if !p.is_bounded() {
        // The factors overflowed (e.g. an enormous gain): say so rather than clip to [0, 1].
        return entire(n);
    }
    let p = p.to_imatrix();
    let unit = iv(0.0, 1.0);
    IMatrix::from_fn(n, n, |i, j| tighten(p[(i, j)], unit))
}

/// The held factor of [`expm_neg_laplacian_mr`] in the relative form the products use
/// ([`NonNegMr::from_mr`]; enclosed).
///
/// (A Horner evaluation directly on relative enclosures — one GEMM per step instead of two —
/// was tried: its a-priori radius grows by `γ_n` per step where the entrywise radii follow
/// the diagonal dominance of short holds, up to 40× wider, and the checked-in paper-fixture
/// certificate's contraction and chain claims were no longer provable with it.)
pub fn held_factor(l: &IMatrix, t: Interval) -> NonNegMr {
    NonNegMr::from_mr(&expm_neg_laplacian_mr(l, t))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `inflate` bounds the exact value of the radius expressions from above, also with
    /// subnormal and zero operands, and `spacing_floor` is `max(spacing, FLOOR)`; the exact
    /// values are enclosed independently in interval arithmetic.
    #[test]
    fn inflate_and_spacing_floor_bound_what_they_claim() {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut bits = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let value = |b: u64| -> f64 {
            match b % 5 {
                0 => 0.0,
                1 => f64::from_bits(b >> 12), // subnormal or tiny
                2 => f64::from_bits((b >> 2) & 0x3fff_ffff_ffff_ffff), // any magnitude below 2
                _ => (b >> 11) as f64 / (1u64 << 53) as f64, // [0, 1)
            }
        };
        let phi = 1.0 + 1e-14;
        for _ in 0..20_000 {
            let mut value = || value(bits());
            let (g, nu, z, m, r) = (value(), value(), value().min(0.5), value(), value());
            let j = (value().to_bits() % 20 + 1) as f64;
            let sp = spacing_floor(m);
            // The tree of `taylor_squaring_nonneg`: ((g + ν)φ + z(m + r) + ν)/j + sp.
            let x = ((g + nu) * phi + z * (m + r) + nu) / j + sp;
            let exact = ((point(g) + point(nu)) * point(phi)
                + point(z) * (point(m) + point(r))
                + point(nu))
                / point(j)
                + point(sp);
            if exact.sup().is_finite() {
                assert!(inflate(x) >= exact.sup(), "{x} against {}", exact.sup());
            }
            let (ob, bg, pr, pm) = (1.0f64 + 1e-13, value().min(1e-6), value(), value());
            // S̃ of the Horner step: the exact value is at most S̃(1 + 2u)² + 2η.
            let s = ob.mul_add(pr, bg * pm);
            let exact = point(ob) * point(pr) + point(bg) * point(pm);
            let one_up = point(1.0f64.next_up());
            let bound = point(s) * one_up * one_up + point(2.0 * ETA);
            if exact.sup().is_finite() {
                assert!(bound.sup() >= exact.sup(), "{s:e}");
            }
            let want = spacing(m).max(FLOOR);
            assert_eq!(spacing_floor(m), want, "spacing of {m:e}");
        }
        assert_eq!(FLOOR, 2f64.powi(-900));
        assert_eq!(spacing_floor(f64::INFINITY), f64::INFINITY);
        assert_eq!(spacing_floor(f64::NAN), f64::INFINITY);
        assert_eq!(inflate(f64::NAN), f64::INFINITY);
        assert_eq!(inflate(f64::MAX), f64::INFINITY);
        assert_eq!(spacing_floor(1.0), f64::EPSILON);
        assert_eq!(spacing_floor(-3.0), 2.0 * f64::EPSILON);
    }

    #[test]
    fn zero_matrix_gives_identity_up_to_tail() {
        let e = expm_enclosure(&IMatrix::zeros(3, 3));
        for i in 0..3 {
            for j in 0..3 {
                let want = if i == j { 1.0 } else { 0.0 };
                assert!(e[(i, j)].contains(want));
                assert!(e[(i, j)].wid() < 1e-18);
            }
        }
    }

    #[test]
    fn scalar_exp_one_encloses_e() {
        let x = exp_nonneg_scalar(point(1.0));
        assert!(x.contains(std::f64::consts::E));
        assert!(x.wid() < 1e-14, "width {}", x.wid());
    }

    #[test]
    fn tail_is_tiny_for_half_norm() {
        // ‖B‖ = 1/2 exactly: r = 2^{-17}/17! / (1 − 1/36) ≈ 2.206e-20.
        let m = IMatrix::from_fn(1, 1, |_, _| point(0.5));
        let e = scaled_taylor_squaring(&m, false).unwrap();
        assert!(e[(0, 0)].contains(0.5f64.exp()));
        assert!(e[(0, 0)].wid() < 1e-15);
    }

    #[test]
    fn degree_is_least_reaching_the_target_and_tail_bounds_the_series() {
        let (k, r) = taylor_degree_and_tail(0.5);
        assert_eq!(k, 16);
        assert!(r < 2.3e-20, "{r}");
        for b in [0.5, 0.25, 0.1, 0.04, 1e-3, 1e-9, 0.0] {
            let (k, r) = taylor_degree_and_tail(b);
            assert!(r <= TAIL_TARGET);
            if k > 0 {
                assert!(taylor_degree_and_tail_at(b, k - 1) > TAIL_TARGET);
            }
            // The tail Σ_{j>K} b^j/j!, summed in floats (a sanity check, not a proof).
            let mut term = 1.0;
            let mut tail = 0.0;
            for j in 1..60 {
                term *= b / j as f64;
                if j > k {
                    tail += term;
                }
            }
            assert!(tail <= r, "b = {b}, K = {k}: tail {tail} > r = {r}");
        }
    }

    /// The bound r for a given degree (test helper mirroring the loop).
    fn taylor_degree_and_tail_at(b: f64, k: usize) -> f64 {
        let bn = point(b);
        let mut term = bn;
        for j in 1..=k {
            term = term * bn / point((j + 1) as f64);
        }
        (term / (point(1.0) - bn / point((k + 2) as f64))).sup()
    }

    #[test]
    fn unbounded_input_gives_entire() {
        let m = IMatrix::from_fn(2, 2, |_, _| Interval::ENTIRE);
        let e = expm_enclosure(&m);
        assert!(e[(0, 1)].is_entire());
    }

    /// The scalar `exp_nonneg_scalar` is the 1×1 case of the matrix core, bit for bit
    /// (small, large, wide, point and zero arguments, with and without squarings).
    #[test]
    fn scalar_exponential_is_the_one_by_one_core() {
        let mut xs = vec![
            point(0.0),
            point(1e-300),
            point(0.1),
            iv(0.2, 0.2 + 1e-12),
            point(3.7),
        ];
        for k in 0..200 {
            let a = (k as f64 * 0.618_033_988_749_895).fract() * 2f64.powi(k % 40 - 20);
            xs.push(iv(a, a * (1.0 + 1e-9)));
        }
        for x in xs {
            let m = IMatrix::from_fn(1, 1, |_, _| x);
            let want = scaled_taylor_squaring(&m, true).unwrap()[(0, 0)];
            let got = exp_nonneg_scalar(x);
            assert_eq!(got.inf().to_bits(), want.inf().to_bits(), "{x:?}");
            assert_eq!(got.sup().to_bits(), want.sup().to_bits(), "{x:?}");
        }
    }

    /// The sparse off-diagonal tightening is the dense one (`IMatrix::symmetrize`, then every
    /// off-diagonal intersected with `(−∞, 0]`), bit for bit, on random matrices with absent
    /// pairs, one-sided entries, positive off-diagonals, empty intersections and empty entries.
    #[test]
    fn sparse_tightening_is_the_dense_one() {
        use rand::{Rng, SeedableRng};
        let dense = |l: &IMatrix| {
            let n = l.rows();
            let mut lt = l.symmetrize().unwrap_or_else(|| l.clone());
            for i in 0..n {
                for j in (0..n).filter(|&j| j != i) {
                    lt[(i, j)] = tighten(lt[(i, j)], iv(f64::NEG_INFINITY, 0.0));
                }
            }
            lt
        };
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for case in 0..400 {
            let n = 2 + case % 7;
            let mut l = IMatrix::zeros(n, n);
            for i in 0..n {
                for j in 0..i {
                    let (u, w): (f64, f64) = (rng.gen(), rng.gen());
                    let x = if u < 0.4 {
                        continue;
                    } else if u < 0.8 {
                        iv(-w - 1e-9, -w)
                    } else if u < 0.9 {
                        iv(-w, w) // straddles zero: the sign tightening cuts it
                    } else {
                        iv(w, w + 1.0) // positive: cut to nothing, kept as it is
                    };
                    l[(i, j)] = x;
                    // Mirror: the same, a narrower or disjoint one, or absent.
                    let v: f64 = rng.gen();
                    l[(j, i)] = if v < 0.7 {
                        x
                    } else if v < 0.85 {
                        iv(x.inf(), x.mid())
                    } else if v < 0.95 {
                        iv(x.sup() + 1.0, x.sup() + 2.0)
                    } else {
                        point(0.0)
                    };
                }
            }
            if case % 50 == 0 {
                l[(0, 1)] = Interval::EMPTY;
            }
            let (a, b) = (tighten_off_diagonal(&l), dense(&l));
            for i in 0..n {
                for j in 0..n {
                    let (x, y) = (a[(i, j)], b[(i, j)]);
                    assert!(
                        x == y || (x.is_empty() && y.is_empty()),
                        "case {case} ({i}, {j}): {x:?} vs {y:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn laplacian_of_one_edge_matches_closed_form() {
        // L = w [[1, −1], [−1, 1]]: exp(−tL) = ½[[1+e, 1−e], [1−e, 1+e]], e = exp(−2tw).
        let w = 0.75;
        let l = IMatrix::from_fn(2, 2, |i, j| point(if i == j { w } else { -w }));
        let t = 0.3;
        let m = expm_neg_laplacian(&l, point(t));
        let e = (-2.0 * t * w).exp();
        assert!((m[(0, 0)].mid() - 0.5 * (1.0 + e)).abs() < 1e-15);
        assert!((m[(0, 1)].mid() - 0.5 * (1.0 - e)).abs() < 1e-15);
        assert!(m.max_width() < 1e-15, "width {}", m.max_width());
    }

    #[test]
    fn product_order_is_last_times_first() {
        let a = IMatrix::from_fn(2, 2, |i, j| point([[1.0, 2.0], [0.0, 1.0]][i][j]));
        let b = IMatrix::from_fn(2, 2, |i, j| point([[1.0, 0.0], [3.0, 1.0]][i][j]));
        assert_eq!(product(&[a.clone(), b.clone()]), b.mul(&a));
    }
}
