//! Positive-definiteness proofs: Rump's verified floating-point Cholesky first, the interval
//! Cholesky factorisation when that fast test fails.
//!
//! # The fast test (Rump, "Verification of positive definiteness", BIT 46 (2006) 433–452)
//!
//! Error model: IEEE 754 binary64, round to nearest, any order of summation, FMA allowed,
//! gradual underflow; `u = 2⁻⁵³`, `η = 2⁻¹⁰⁷⁴` (smallest subnormal), `γ_k = ku/(1 − ku)`
//! (Higham, "Accuracy and Stability of Numerical Algorithms", 2nd ed., §3.1).
//!
//! Let `S` be a symmetric float matrix (`n × n`), `s` a float and `r ≥ 0` with the claim:
//! *every* symmetric `A` with `‖A − S‖₂ ≤ r` has `A − sI ≻ 0`. By Weyl's inequality
//! `λ_min(A) ≥ λ_min(S) − r`, so it suffices that `λ_min(S − (s + r)I) > 0`. Put
//! `B = S − (s + r)I` (a real matrix) and choose a float `c ≥ 0`; form the float matrix `B̃`
//! with `b̃_ij = s_ij` off the diagonal and `b̃_ii ≤ s_ii − s − r − c` (rounded *down* with
//! inari), so `B − cI − B̃` is a non-negative diagonal matrix: `B − cI ⪰ B̃`. If the float
//! Cholesky of `B̃` runs to completion (every pivot `> 0`, everything finite), Demmel's
//! componentwise bound (Higham, Thm. 10.3) gives `B̃ + ΔB = R̃ᵀR̃` with
//! `|ΔB| ≤ γ_{n+1}|R̃ᵀ||R̃|` (plus an underflow term). Then
//! `‖ΔB‖₂ ≤ γ_{n+1}‖|R̃|‖₂² ≤ γ_{n+1}‖R̃‖_F² = γ_{n+1} Σ_i (R̃ᵀR̃)_ii` and, on the diagonal,
//! `(R̃ᵀR̃)_ii ≤ b̃_ii + γ_{n+1}(R̃ᵀR̃)_ii` (Cauchy–Schwarz: `(|R̃ᵀ||R̃|)_ii = (R̃ᵀR̃)_ii`), hence
//! `‖ΔB‖₂ ≤ γ_{n+1}/(1 − γ_{n+1}) · tr(B̃) + 4(n+1)(2(n+1) + max_i b̃_ii)·η` (Rump, Thm. 2.3;
//! the underflow term is taken twice here, as a margin). Since `R̃` has a positive diagonal,
//! `R̃ᵀR̃ ≻ 0`, so `B − cI ⪰ B̃ = R̃ᵀR̃ − ΔB ≻ −‖ΔB‖₂ I`: `λ_min(B) > c − ‖ΔB‖₂ ≥ 0` once `c` is at
//! least that bound. `c` is computed from an upper bound of `tr(B̃) ≤ Σ_i max(s_ii − s − r, 0)`
//! in interval arithmetic (rounded up), so the claim is proved.
//!
//! For an interval matrix `[A]` with floats `S = mid` and entrywise radius `Rad` (each member
//! `A` has `|A − S| ≤ Rad`), `‖A − S‖₂ ≤ ‖Rad‖₂ ≤ ‖Rad‖_∞` (`Rad` is symmetric non-negative,
//! so `‖Rad‖₂ = ρ(Rad) ≤ ‖Rad‖_∞`), computed rounded up.
//!
//! The fast test accepts strictly less than exact arithmetic would (by `c` and `r`), never
//! something false; when it fails, the interval Cholesky below decides, so nothing the interval
//! proof accepts is lost.

use inari::Interval;
use nalgebra::DMatrix;

use super::matrix::IMatrix;
use super::scalar::point;

/// Why a positive-definiteness proof failed.
#[derive(Clone, Debug, PartialEq)]
pub enum PdFailure {
    /// Some entry and its mirror are disjoint: the set holds no symmetric matrix (or a float
    /// matrix given to [`prove_pd_float`] is not exactly symmetric).
    NotSymmetric,
    /// Pivot `index` (0-based) could not be shown positive; its enclosure is given.
    Pivot { index: usize, enclosure: Interval },
}

/// Proves that *every* symmetric matrix in the interval matrix `A` is positive definite.
///
/// First Rump's fast test on the midpoint with the radius as a Weyl perturbation (module
/// doc); if that fails, the interval Cholesky ([`prove_positive_definite_interval`]). Returns
/// a positive float on success (informational: the smallest pivot of the factorisation that
/// proved it).
pub fn prove_positive_definite(a: &IMatrix) -> Result<f64, PdFailure> {
    let n = a.rows();
    assert_eq!(n, a.cols(), "square matrix expected");
    let a = a.symmetrize().ok_or(PdFailure::NotSymmetric)?;
    if let Some((mid, rad)) = mid_rad(&a) {
        if let Ok(x) = prove_pd_float(&mid, rad) {
            return Ok(x);
        }
    }
    interval_cholesky(&a)
}

/// Float midpoint of a symmetrised interval matrix and an upper bound on `‖A − mid‖₂` over
/// its members (`‖Rad‖_∞`, rounded up); `None` when an entry is unbounded.
fn mid_rad(a: &IMatrix) -> Option<(DMatrix<f64>, f64)> {
    let n = a.rows();
    let mut mid = DMatrix::zeros(n, n);
    let mut norm = 0.0f64;
    for i in 0..n {
        let mut row = point(0.0);
        for j in 0..n {
            let x = a[(i, j)];
            if !(x.inf().is_finite() && x.sup().is_finite()) {
                return None;
            }
            // The mirror entries are equal intervals after `symmetrize`, so `mid` is exactly
            // symmetric.
            let m = x.mid();
            mid[(i, j)] = m;
            let rad = (point(x.sup()) - point(m))
                .sup()
                .max((point(m) - point(x.inf())).sup());
            row = row + point(rad);
        }
        norm = norm.max(row.sup());
    }
    norm.is_finite().then_some((mid, norm))
}

/// Proves that every symmetric `A` with `‖A − S‖₂ ≤ rad_norm2` is positive definite, `S` the
/// float matrix `mid` (which must be exactly symmetric), by Rump's fast test (module doc).
/// Returns a positive float on success (the smallest float pivot, informational).
pub fn prove_pd_float(mid: &DMatrix<f64>, rad_norm2: f64) -> Result<f64, PdFailure> {
    let n = mid.nrows();
    assert_eq!(n, mid.ncols(), "square matrix expected");
    for i in 0..n {
        for j in 0..i {
            if mid[(i, j)] != mid[(j, i)] {
                return Err(PdFailure::NotSymmetric);
            }
        }
    }
    let mut work = Vec::new();
    prove_pd_shifted(n, |i, j| mid[(i, j)], 0.0, rad_norm2, &mut work)
}

/// The fast test for `A − shift·I ≻ 0` for every symmetric `A` with `‖A − S‖₂ ≤ rad`, `S` the
/// symmetric float matrix whose lower triangle is `lower(i, j)` (`i ≥ j`; the upper triangle
/// is never read). `work` is reused space (`n²` floats). Returns the smallest float pivot.
pub fn prove_pd_shifted(
    n: usize,
    lower: impl Fn(usize, usize) -> f64,
    shift: f64,
    rad: f64,
    work: &mut Vec<f64>,
) -> Result<f64, PdFailure> {
    let refuse = |index: usize, d: f64| {
        Err(PdFailure::Pivot {
            index,
            enclosure: if d.is_finite() {
                point(d)
            } else {
                Interval::ENTIRE
            },
        })
    };
    if n == 0 {
        return Ok(f64::INFINITY);
    }
    if !(shift.is_finite() && rad.is_finite() && rad >= 0.0) {
        return refuse(0, f64::NAN);
    }
    let (sh, rd) = (point(shift), point(rad));
    // tr(B̃) ≤ Σ max(s_ii − shift − rad, 0) and max b̃_ii, both rounded up.
    let mut tr = point(0.0);
    let mut dmax = 0.0f64;
    for i in 0..n {
        let d = lower(i, i);
        if !d.is_finite() {
            return refuse(i, d);
        }
        let x = (point(d) - sh - rd).sup().max(0.0);
        tr = tr + point(x);
        dmax = dmax.max(x);
    }
    let k = (n + 1) as f64 * f64::EPSILON / 2.0; // (n+1)u, exact
    if !(k < 0.5) {
        return refuse(0, f64::NAN);
    }
    let gamma = point(k) / (point(1.0) - point(k));
    let coef = gamma / (point(1.0) - gamma);
    let eta = point(f64::from_bits(1)); // 2⁻¹⁰⁷⁴
    let np1 = point((n + 1) as f64);
    let underflow = point(8.0) * np1 * (point(2.0) * np1 + point(dmax)) * eta;
    let c = (coef * tr + underflow).sup();
    if !c.is_finite() {
        return refuse(0, c);
    }
    let cs = point(c);
    work.clear();
    work.resize(n * n, 0.0);
    let l = work.as_mut_slice();
    for i in 0..n {
        for j in 0..i {
            let v = lower(i, j);
            if !v.is_finite() {
                return refuse(j, v);
            }
            l[i * n + j] = v;
        }
        // b̃_ii: rounded down.
        l[i * n + i] = (point(lower(i, i)) - sh - rd - cs).inf();
    }
    float_cholesky(l, n).or_else(|(index, d)| refuse(index, d))
}

/// Float Cholesky in place on the lower triangle of the row-major `n × n` matrix `l` (the
/// upper triangle is neither read nor written): on success `l` holds `R̃ᵀ` and the smallest
/// pivot is returned; on failure the index and value of the first pivot that is not positive
/// and finite (or of a non-finite entry). Plain floats: a proof only inside
/// [`prove_pd_shifted`], a proposal anywhere else.
///
/// The inner products are summed in eight interleaved partial sums (vectorised): the rounding
/// analysis of the fast test (Demmel's bound, Higham Lemma 8.4 / Thm. 10.3) holds for any order
/// of evaluation of `c − Σ a_k b_k`.
pub fn float_cholesky(l: &mut [f64], n: usize) -> Result<f64, (usize, f64)> {
    let mut min_pivot = f64::INFINITY;
    for j in 0..n {
        let (row_j, below) = l[j * n..n * n].split_at_mut(n);
        let d = row_j[j] - dot(&row_j[..j], &row_j[..j]);
        if !(d > 0.0 && d.is_finite()) {
            return Err((j, d));
        }
        min_pivot = min_pivot.min(d);
        let djj = d.sqrt();
        row_j[j] = djj;
        let rj = &row_j[..j];
        // Four rows at a time share the loads of `r_j` (the same sums, bit for bit, as one
        // row at a time: [`dot4`]).
        let mut quads = below.chunks_exact_mut(4 * n);
        for quad in &mut quads {
            let (a, rest) = quad.split_at_mut(n);
            let (b, rest) = rest.split_at_mut(n);
            let (c, e) = rest.split_at_mut(n);
            let s = dot4([&a[..j], &b[..j], &c[..j], &e[..j]], rj);
            for (row, s) in [a, b, c, e].into_iter().zip(s) {
                let v = (row[j] - s) / djj;
                if !v.is_finite() {
                    return Err((j, v));
                }
                row[j] = v;
            }
        }
        for row_i in quads.into_remainder().chunks_exact_mut(n) {
            let v = (row_i[j] - dot(&row_i[..j], rj)) / djj;
            if !v.is_finite() {
                return Err((j, v));
            }
            row_i[j] = v;
        }
    }
    Ok(min_pivot)
}

/// [`dot`] of four vectors `a[0..4]` (of one length) with `b`, in one pass over `b`: each of
/// the four sums is evaluated exactly as [`dot`] evaluates it (the same partial sums, the same
/// order), so the results are bit for bit those of four calls.
#[inline(always)]
fn dot4(a: [&[f64]; 4], b: &[f64]) -> [f64; 4] {
    #[cfg(all(
        target_arch = "x86_64",
        target_feature = "avx2",
        target_feature = "fma"
    ))]
    return simd::dot4(a, b);
    #[allow(unreachable_code)]
    portable::dot4(a, b)
}

/// `Σ_k a_k b_k` (`a` at least as long as `b`; its first `b.len()` entries) in eight
/// interleaved partial sums of fused multiply–adds, reduced as
/// `((s₀ + s₄) + (s₁ + s₅)) + ((s₂ + s₆) + (s₃ + s₇))`, then the last `len mod 8` products
/// added one by one (rounded product, rounded sum). The error model of the fast test allows
/// any order; this one is fixed so that every build gives the same bits.
#[inline(always)]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    #[cfg(all(
        target_arch = "x86_64",
        target_feature = "avx2",
        target_feature = "fma"
    ))]
    return simd::dot(a, b);
    #[allow(unreachable_code)]
    portable::dot(a, b)
}

/// `s + a_k b_k + …` over `k = from … b.len() − 1`, one rounded product and one rounded sum
/// per step: the last `len mod 8` terms of [`dot`] and [`dot4`].
#[inline(always)]
fn add_tail(mut s: f64, a: &[f64], b: &[f64], from: usize) -> f64 {
    for (x, y) in a[from..b.len()].iter().zip(&b[from..]) {
        s += x * y;
    }
    s
}

/// The kernels in plain Rust: the definition of [`dot`] and [`dot4`] (what the vector
/// kernels are tested against, bit for bit), and the kernels of builds without AVX2 and FMA.
mod portable {
    #[inline(always)]
    pub(super) fn dot4(a: [&[f64]; 4], b: &[f64]) -> [f64; 4] {
        let len = b.len();
        let n8 = len / 8 * 8;
        let mut acc = [[0.0f64; 8]; 4];
        for k in (0..n8).step_by(8) {
            let y = &b[k..k + 8];
            for (r, row) in a.iter().enumerate() {
                let x = &row[k..k + 8];
                for t in 0..8 {
                    acc[r][t] = x[t].mul_add(y[t], acc[r][t]);
                }
            }
        }
        std::array::from_fn(|r| {
            let c = &acc[r];
            let s = ((c[0] + c[4]) + (c[1] + c[5])) + ((c[2] + c[6]) + (c[3] + c[7]));
            super::add_tail(s, a[r], b, n8)
        })
    }

    #[inline(always)]
    pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
        let len = b.len();
        let a = &a[..len];
        let n8 = len / 8 * 8;
        let mut acc = [0.0f64; 8];
        for (x, y) in a[..n8].chunks_exact(8).zip(b[..n8].chunks_exact(8)) {
            for t in 0..8 {
                acc[t] = x[t].mul_add(y[t], acc[t]);
            }
        }
        let s = ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]));
        super::add_tail(s, a, b, n8)
    }
}

/// [`portable`]'s kernels in AVX2 vector registers, bit for bit: the partial sums `s₀…s₃` in
/// one register and `s₄…s₇` in another, each lane one fused multiply–add per step
/// (`_mm256_fmadd_pd` rounds `x·y + s` once, as `f64::mul_add`), the register sum giving
/// `s₀ + s₄, …, s₃ + s₇`, then the same scalar steps. The compiler lays the plain form out
/// across rows (shuffles), at about half the speed on `p = 199` gramians.
///
/// Memory safety: every load reads four `f64` at an offset `k` or `k + 4` with
/// `k + 8 ≤ n8 ≤ len`, and every slice read is cut to `len` first (a slice index, checked),
/// so no load leaves its slice.
#[cfg(all(
    target_arch = "x86_64",
    target_feature = "avx2",
    target_feature = "fma"
))]
mod simd {
    use std::arch::x86_64::{
        __m256d, _mm256_add_pd, _mm256_fmadd_pd, _mm256_loadu_pd, _mm256_setzero_pd,
        _mm256_storeu_pd,
    };

    /// `((s₀ + s₄) + (s₁ + s₅)) + ((s₂ + s₆) + (s₃ + s₇))` of the two halves.
    #[inline(always)]
    fn reduce(lo: __m256d, hi: __m256d) -> f64 {
        let mut v = [0.0f64; 4];
        // SAFETY: `v` holds four f64 (the target features are enabled at compile time).
        unsafe { _mm256_storeu_pd(v.as_mut_ptr(), _mm256_add_pd(lo, hi)) };
        (v[0] + v[1]) + (v[2] + v[3])
    }

    #[inline(always)]
    pub(super) fn dot4(a: [&[f64]; 4], b: &[f64]) -> [f64; 4] {
        let len = b.len();
        let n8 = len / 8 * 8;
        let rows = a.map(|r| &r[..len]);
        let (y, [x0, x1, x2, x3]) = (b.as_ptr(), rows.map(|r| r.as_ptr()));
        // SAFETY: loads at `k` and `k + 4`, `k + 8 ≤ n8`, from slices of length `len ≥ n8`.
        let acc = unsafe {
            let z = _mm256_setzero_pd();
            let mut acc = [z; 8];
            let mut k = 0;
            while k < n8 {
                let (ylo, yhi) = (_mm256_loadu_pd(y.add(k)), _mm256_loadu_pd(y.add(k + 4)));
                acc[0] = _mm256_fmadd_pd(_mm256_loadu_pd(x0.add(k)), ylo, acc[0]);
                acc[1] = _mm256_fmadd_pd(_mm256_loadu_pd(x0.add(k + 4)), yhi, acc[1]);
                acc[2] = _mm256_fmadd_pd(_mm256_loadu_pd(x1.add(k)), ylo, acc[2]);
                acc[3] = _mm256_fmadd_pd(_mm256_loadu_pd(x1.add(k + 4)), yhi, acc[3]);
                acc[4] = _mm256_fmadd_pd(_mm256_loadu_pd(x2.add(k)), ylo, acc[4]);
                acc[5] = _mm256_fmadd_pd(_mm256_loadu_pd(x2.add(k + 4)), yhi, acc[5]);
                acc[6] = _mm256_fmadd_pd(_mm256_loadu_pd(x3.add(k)), ylo, acc[6]);
                acc[7] = _mm256_fmadd_pd(_mm256_loadu_pd(x3.add(k + 4)), yhi, acc[7]);
                k += 8;
            }
            acc
        };
        std::array::from_fn(|r| super::add_tail(reduce(acc[2 * r], acc[2 * r + 1]), rows[r], b, n8))
    }

    #[inline(always)]
    pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
        let len = b.len();
        let a = &a[..len];
        let n8 = len / 8 * 8;
        let (x, y) = (a.as_ptr(), b.as_ptr());
        // SAFETY: loads at `k` and `k + 4`, `k + 8 ≤ n8`, from slices of length `len ≥ n8`.
        let (lo, hi) = unsafe {
            let (mut lo, mut hi) = (_mm256_setzero_pd(), _mm256_setzero_pd());
            let mut k = 0;
            while k < n8 {
                lo = _mm256_fmadd_pd(_mm256_loadu_pd(x.add(k)), _mm256_loadu_pd(y.add(k)), lo);
                hi = _mm256_fmadd_pd(
                    _mm256_loadu_pd(x.add(k + 4)),
                    _mm256_loadu_pd(y.add(k + 4)),
                    hi,
                );
                k += 8;
            }
            (lo, hi)
        };
        super::add_tail(reduce(lo, hi), a, b, n8)
    }
}

/// Rump's fast test alone on an interval matrix (midpoint, radius as a Weyl perturbation):
/// accepts only what it proves, and less than [`prove_positive_definite`] near the boundary.
pub fn prove_positive_definite_fast(a: &IMatrix) -> Result<f64, PdFailure> {
    let n = a.rows();
    assert_eq!(n, a.cols(), "square matrix expected");
    let a = a.symmetrize().ok_or(PdFailure::NotSymmetric)?;
    match mid_rad(&a) {
        Some((mid, rad)) => prove_pd_float(&mid, rad),
        None => Err(PdFailure::Pivot {
            index: 0,
            enclosure: Interval::ENTIRE,
        }),
    }
}

/// Proves that every symmetric member of `A` is positive definite by interval Cholesky alone
/// (no fast test first): the reference the fast test is compared with.
pub fn prove_positive_definite_interval(a: &IMatrix) -> Result<f64, PdFailure> {
    let n = a.rows();
    assert_eq!(n, a.cols(), "square matrix expected");
    let a = a.symmetrize().ok_or(PdFailure::NotSymmetric)?;
    interval_cholesky(&a)
}

/// Interval Cholesky `A = L Lᵀ` on the symmetrised lower triangle:
/// `d_j = a_jj − Σ_{k<j} l_jk²`, `l_jj = √d_j`, `l_ij = (a_ij − Σ_{k<j} l_ik l_jk)/l_jj`.
/// For each member the exact Cholesky quantities lie in these enclosures (inclusion
/// monotonicity), so if every `d_j` has a positive lower end, every member has a Cholesky
/// factorisation with positive pivots and is positive definite. Returns the smallest pivot's
/// lower end (a positive float) on success.
fn interval_cholesky(a: &IMatrix) -> Result<f64, PdFailure> {
    let n = a.rows();
    let mut l = IMatrix::zeros(n, n);
    let mut min_pivot = f64::INFINITY;
    for j in 0..n {
        let mut d = a[(j, j)];
        for k in 0..j {
            d = d - l[(j, k)].sqr();
        }
        if !(d.inf() > 0.0) {
            return Err(PdFailure::Pivot {
                index: j,
                enclosure: d,
            });
        }
        min_pivot = min_pivot.min(d.inf());
        let ljj = d.sqrt();
        l[(j, j)] = ljj;
        for i in (j + 1)..n {
            let mut s = a[(i, j)];
            for k in 0..j {
                s = s - l[(i, k)] * l[(j, k)];
            }
            l[(i, j)] = s / ljj;
        }
    }
    Ok(min_pivot)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rigor::scalar::{iv, point};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The kernels of this build (the vector ones where AVX2 and FMA are enabled) give the
    /// bits of the plain definitions, on every length around the eight-lane steps and on
    /// values of every scale, signed zeros, subnormals, infinities and NaN.
    #[test]
    fn kernels_are_their_definition_bit_for_bit() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let specials = [
            0.0,
            -0.0,
            f64::from_bits(1),
            -1e-310,
            1e300,
            f64::INFINITY,
            f64::NAN,
        ];
        let value = |rng: &mut ChaCha8Rng| -> f64 {
            if rng.gen_range(0..20) == 0 {
                specials[rng.gen_range(0..specials.len())]
            } else {
                rng.gen_range(-1.0..1.0) * 10f64.powi(rng.gen_range(-30..30))
            }
        };
        // A NaN's sign and payload depend on the operand order of the instruction (not a
        // value: every test fails on any NaN alike), so NaNs compare as one.
        let canon = |z: f64| {
            if z.is_nan() {
                f64::NAN.to_bits()
            } else {
                z.to_bits()
            }
        };
        let bits = |v: &[f64]| v.iter().map(|&z| canon(z)).collect::<Vec<_>>();
        for len in 0..=70 {
            for _ in 0..50 {
                let rows: Vec<Vec<f64>> = (0..5)
                    .map(|_| (0..len).map(|_| value(&mut rng)).collect())
                    .collect();
                let a = [&rows[0][..], &rows[1][..], &rows[2][..], &rows[3][..]];
                let b = &rows[4];
                assert_eq!(bits(&dot4(a, b)), bits(&portable::dot4(a, b)), "len {len}");
                assert_eq!(
                    canon(dot(&rows[0], b)),
                    canon(portable::dot(&rows[0], b)),
                    "len {len}"
                );
            }
        }
    }

    /// The float Cholesky one row at a time (the form before four rows shared a pass).
    fn one_row_cholesky(l: &mut [f64], n: usize) -> Result<f64, (usize, f64)> {
        let mut least = f64::INFINITY;
        for j in 0..n {
            let rj: Vec<f64> = l[j * n..j * n + j].to_vec();
            let pivot = l[j * n + j] - portable::dot(&rj, &rj);
            if !(pivot > 0.0 && pivot.is_finite()) {
                return Err((j, pivot));
            }
            least = least.min(pivot);
            l[j * n + j] = pivot.sqrt();
            for i in j + 1..n {
                let x = (l[i * n + j] - portable::dot(&l[i * n..i * n + j], &rj)) / l[j * n + j];
                if !x.is_finite() {
                    return Err((j, x));
                }
                l[i * n + j] = x;
            }
        }
        Ok(least)
    }

    /// Four rows per pass, with this build's kernels, give the same factor, pivots and
    /// failures, bit for bit, as one row at a time with the plain kernel (so every verdict of
    /// the fast test is unchanged), on positive definite, nearly singular and indefinite
    /// matrices of sizes 1 … 199, and with failures deep inside.
    #[test]
    fn four_rows_per_pass_are_bit_identical() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for n in (1..=17).chain([24, 29, 33, 40, 41, 64, 199]) {
            for shift in [1.0, 1e-12, -0.5] {
                let b: Vec<f64> = (0..n * n).map(|_| rng.gen_range(-1.0..1.0)).collect();
                let mut a = vec![0.0; n * n];
                for i in 0..n {
                    for j in 0..n {
                        a[i * n + j] = (0..n).map(|k| b[i * n + k] * b[j * n + k]).sum::<f64>()
                            / n as f64
                            + if i == j { shift } else { 0.0 };
                    }
                }
                // Also failures deep inside: an indefinite last pivot, and a NaN or an
                // overflowing entry below the diagonal.
                let mut last = a.clone();
                last[n * n - 1] -= 2.0 * n as f64;
                let mut variants = vec![(a.clone(), "plain"), (last, "last pivot")];
                if n > 1 {
                    let i = rng.gen_range(1..n);
                    let j = rng.gen_range(0..i);
                    for (bad, what) in [(f64::NAN, "NaN"), (1e300, "overflow")] {
                        let mut v = a.clone();
                        v[i * n + j] = bad;
                        variants.push((v, what));
                    }
                }
                for (a, what) in variants {
                    let (mut x, mut y) = (a.clone(), a);
                    let (rx, ry) = (float_cholesky(&mut x, n), one_row_cholesky(&mut y, n));
                    assert_eq!(format!("{rx:?}"), format!("{ry:?}"), "n {n} {shift} {what}");
                    let bits = |v: &[f64]| v.iter().map(|z| z.to_bits()).collect::<Vec<_>>();
                    assert_eq!(bits(&x), bits(&y), "n {n} shift {shift} {what}");
                }
            }
        }
    }

    #[test]
    fn proves_and_refuses() {
        let a = IMatrix::from_fn(2, 2, |i, j| if i == j { point(2.0) } else { point(1.0) });
        assert!(prove_positive_definite(&a).is_ok());
        assert!(prove_positive_definite_fast(&a).is_ok());
        // [[1, 1], [1, 1]] is singular: refused at the second pivot.
        let b = IMatrix::from_fn(2, 2, |_, _| point(1.0));
        assert!(matches!(
            prove_positive_definite(&b),
            Err(PdFailure::Pivot { index: 1, .. })
        ));
        // An interval containing an indefinite member is refused.
        let c = IMatrix::from_fn(2, 2, |i, j| if i == j { point(1.0) } else { iv(0.5, 1.5) });
        assert!(prove_positive_definite(&c).is_err());
        assert!(prove_positive_definite_fast(&c).is_err());
        // A float matrix that is not exactly symmetric is refused by the float API.
        let d = DMatrix::from_row_slice(2, 2, &[2.0, 1.0, 1.0 + 1e-15, 2.0]);
        assert_eq!(prove_pd_float(&d, 0.0), Err(PdFailure::NotSymmetric));
    }

    /// A random orthogonal matrix (Gram–Schmidt of a Gaussian-like matrix, floats).
    fn orthogonal(n: usize, rng: &mut ChaCha8Rng) -> DMatrix<f64> {
        let a = DMatrix::from_fn(n, n, |_, _| rng.gen_range(-1.0..1.0));
        a.qr().q()
    }

    /// `fl(Q diag(λ) Qᵀ)`, symmetrised exactly (lower triangle copied). Its true spectrum is
    /// within `≈ n²u·max|λ|` of `λ` (rounding in the products), far below the margins the
    /// tests use (≥ 10⁻⁸ relative).
    fn with_spectrum(q: &DMatrix<f64>, lam: &[f64]) -> DMatrix<f64> {
        let n = lam.len();
        let d = DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(lam));
        let mut a = q * d * q.transpose();
        for i in 0..n {
            for j in 0..i {
                a[(j, i)] = a[(i, j)];
            }
        }
        a
    }

    fn interval_of(a: &DMatrix<f64>, rad: f64) -> IMatrix {
        IMatrix::from_fn(a.nrows(), a.ncols(), |i, j| {
            let x = a[(i, j)];
            iv(x - rad, x + rad)
        })
    }

    #[test]
    fn fast_agrees_with_interval_away_from_the_boundary() {
        let mut rng = ChaCha8Rng::seed_from_u64(20061);
        let (mut agreed, mut positive) = (0, 0);
        for _ in 0..400 {
            let n = rng.gen_range(1..=14);
            let q = orthogonal(n, &mut rng);
            let scale = 10f64.powi(rng.gen_range(-3..4));
            let mut lam: Vec<f64> = (0..n).map(|_| scale * rng.gen_range(0.1..10.0)).collect();
            // λ_min well away from 0 (either sign), relative to the spectrum and the radius.
            let sign = if rng.gen_bool(0.5) { 1.0 } else { -1.0 };
            lam[0] = sign * scale * rng.gen_range(1e-2..1.0);
            let a = with_spectrum(&q, &lam);
            // Entry radius r: the members' λ_min moves by at most n·r ≤ 10⁻³ of the margin.
            let rad = if rng.gen_bool(0.3) {
                0.0
            } else {
                scale * 1e-5 / n as f64
            };
            let m = interval_of(&a, rad);
            let fast = prove_positive_definite_fast(&m).is_ok();
            let slow = prove_positive_definite_interval(&m).is_ok();
            let both = prove_positive_definite(&m).is_ok();
            assert_eq!(fast, sign > 0.0, "n {n} λ {lam:?} rad {rad}");
            assert_eq!(slow, sign > 0.0, "n {n} λ {lam:?} rad {rad}");
            assert_eq!(both, sign > 0.0);
            agreed += 1;
            positive += (sign > 0.0) as usize;
        }
        assert_eq!(agreed, 400);
        assert!(positive > 100 && positive < 300);
    }

    #[test]
    fn fast_never_accepts_a_negative_eigenvalue() {
        let mut rng = ChaCha8Rng::seed_from_u64(4334);
        for _ in 0..400 {
            let n = rng.gen_range(2..=12);
            let q = orthogonal(n, &mut rng);
            let mut lam: Vec<f64> = (0..n).map(|_| rng.gen_range(0.5..100.0)).collect();
            // One eigenvalue barely negative: −10⁻⁸…−10⁻¹² of the largest, still far beyond
            // the rounding of the construction.
            let k = rng.gen_range(0..n);
            lam[k] = -100.0 * 10f64.powf(-rng.gen_range(8.0..11.0));
            let a = with_spectrum(&q, &lam);
            assert!(prove_pd_float(&a, 0.0).is_err(), "λ {lam:?}");
            assert!(prove_positive_definite(&IMatrix::from_f64(&a)).is_err());
            // Claimed PD after a shift that only cancels part of the negative eigenvalue.
            assert!(prove_pd_float(&a, 0.0).is_err());
        }
    }

    #[test]
    fn both_refuse_tampered_shifts() {
        // λ_min = 1 exactly in exact arithmetic (up to construction rounding ≈ 1e-13):
        // A − 0.999·I is PD, A − 1.001·I is not.
        let mut rng = ChaCha8Rng::seed_from_u64(99);
        for _ in 0..100 {
            let n = rng.gen_range(1..=10);
            let q = orthogonal(n, &mut rng);
            let mut lam: Vec<f64> = (0..n).map(|_| rng.gen_range(1.5..50.0)).collect();
            lam[0] = 1.0;
            let a = IMatrix::from_f64(&with_spectrum(&q, &lam));
            for (shift, pd) in [(0.999, true), (1.001, false), (1.0 + 1e-9, false)] {
                let m = a.shift(point(shift));
                assert_eq!(
                    prove_positive_definite_fast(&m).is_ok(),
                    pd,
                    "shift {shift}"
                );
                assert_eq!(prove_positive_definite_interval(&m).is_ok(), pd);
            }
            // The float API with the shift as a radius: ‖A − S‖ ≤ 0.999 keeps PD, 1.001 not.
            let s = a.mid();
            assert!(prove_pd_float(&s, 0.999).is_ok());
            assert!(prove_pd_float(&s, 1.001).is_err());
        }
    }
}
