//! Enclosures of the extreme eigenvalues of symmetric interval matrices.
//!
//! Lower bounds on `λ_min` are proofs of `A − aI ≻ 0` by interval Cholesky (every member of
//! the set); upper bounds on `λ_min` are Rayleigh quotients `vᵀAv / vᵀv` for a float test
//! vector `v`, evaluated in interval arithmetic (valid for every member, since
//! `λ_min(A) ≤ vᵀAv/vᵀv` for any `v ≠ 0`). `λ_max` is the same for `−A`.
//!
//! The crate's float eigen-solver lives here too — the only one pecert uses (the tests keep
//! nalgebra's as an independent reference). One Householder tridiagonalisation serves the
//! values ([`sym_eigenvalues_rows`]: implicit QL; [`float_extremes`]: Sturm bisection for
//! the two extremes only; [`extreme_eigenpair`]: the same with inverse iteration for the
//! extreme vector, the Rayleigh test vectors of the PE and `λ(L_e)` claims). Where all vectors
//! are needed (the μ₁ program's directions, the simulation) cyclic Jacobi gives them
//! ([`sym_eigen`]); the checker also tries the Jacobi extreme vector, with which certificates
//! written before December 2026 made their Rayleigh sides ([`VectorSolver`]). All of it only
//! proposes.

use inari::Interval;
use nalgebra::DMatrix;

use super::cholesky::prove_positive_definite;
use super::matrix::IMatrix;
use super::scalar::{iv, point};

/// An eigenvalue enclosure with the float test vector that gave its Rayleigh side.
#[derive(Clone, Debug)]
pub struct EigenBound {
    /// `lower ≤ λ ≤ upper` for every member.
    pub enclosure: Interval,
    /// Float eigenvector estimate (unit length in floats) used for the Rayleigh side.
    pub vector: Vec<f64>,
}

/// Proves `λ_min(A) > a` for every symmetric member of `A` (true on success).
pub fn prove_lambda_min_above(a_mat: &IMatrix, a: f64) -> bool {
    prove_positive_definite(&a_mat.shift(point(a))).is_ok()
}

/// Proves `λ_max(A) < b` for every symmetric member of `A` (true on success).
pub fn prove_lambda_max_below(a_mat: &IMatrix, b: f64) -> bool {
    let n = a_mat.rows();
    prove_positive_definite(&IMatrix::identity(n).scale(point(b)).sub(a_mat)).is_ok()
}

/// Upper bound on `λ_min(A)` over the set from the Rayleigh quotient of `v` (enclosed).
pub fn rayleigh(a_mat: &IMatrix, v: &[f64]) -> Interval {
    let vv = v
        .iter()
        .fold(point(0.0), |s, &x| point(x).mul_add(point(x), s));
    a_mat.quadratic_form(v) / vv
}

/// Float eigen-decomposition of the midpoint (a proposal): ascending eigenvalues and vectors.
/// See [`sym_eigen`]; nothing here is a bound.
pub fn float_eigen(a_mat: &IMatrix) -> (Vec<f64>, DMatrix<f64>) {
    let mid = a_mat.mid();
    sym_eigen((&mid + mid.transpose()) * 0.5)
}

/// Most implicit QL iterations per eigenvalue in [`sym_eigenvalues_rows`] (two or three are
/// typical: the Wilkinson shift converges cubically).
const EIGEN_MAX_ITER_PER_ROW: usize = 1_000;

/// The crate's float eigen-decomposition *with vectors* (a proposal): cyclic Jacobi
/// rotations, sorted ascending with each value kept with its own vector. Slower than QR but
/// reliable on repeated and clustered eigenvalues, where nalgebra 0.33's `SymmetricEigen` was
/// seen to pair an eigenvalue with the wrong vector (a loose, though still valid, Rayleigh
/// bound), and accurate to a few ulps of `‖S‖`. The checker re-derives the Rayleigh sides of
/// older certificates from these vectors, so they must not change from one version to the
/// next (a different solver moves a Rayleigh quotient by an ulp, which would refuse them).
/// Values alone: [`sym_eigenvalues`]; one extreme pair: [`extreme_eigenpair`].
pub fn sym_eigen(sym: DMatrix<f64>) -> (Vec<f64>, DMatrix<f64>) {
    let (vals, vecs) = jacobi_eigen(sym);
    let mut idx: Vec<usize> = (0..vals.len()).collect();
    idx.sort_by(|&i, &j| vals[i].total_cmp(&vals[j]));
    let sorted = idx.iter().map(|&i| vals[i]).collect();
    let vecs = DMatrix::from_fn(vecs.nrows(), idx.len(), |r, c| vecs[(r, idx[c])]);
    (sorted, vecs)
}

/// Cyclic Jacobi for a symmetric float matrix: `(eigenvalues, eigenvectors as columns)`.
/// Non-finite input gives NaN eigenvalues and the unit vectors (the callers check the values
/// for finiteness, and a Rayleigh side from any vector is still valid).
pub fn jacobi_eigen(mut a: DMatrix<f64>) -> (Vec<f64>, DMatrix<f64>) {
    let n = a.nrows();
    if a.iter().any(|x| !x.is_finite()) {
        return (vec![f64::NAN; n], DMatrix::identity(n, n));
    }
    let mut v = DMatrix::<f64>::identity(n, n);
    for _sweep in 0..100 {
        let off: f64 = (0..n)
            .flat_map(|i| (0..n).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| a[(i, j)] * a[(i, j)])
            .sum();
        let diag: f64 = (0..n).map(|i| a[(i, i)] * a[(i, i)]).sum();
        if off <= 1e-32 * diag || off == 0.0 {
            break;
        }
        for p in 0..n {
            for q in (p + 1)..n {
                let apq = a[(p, q)];
                if apq == 0.0 {
                    continue;
                }
                let theta = (a[(q, q)] - a[(p, p)]) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let (akp, akq) = (a[(k, p)], a[(k, q)]);
                    a[(k, p)] = c * akp - s * akq;
                    a[(k, q)] = s * akp + c * akq;
                }
                for k in 0..n {
                    let (apk, aqk) = (a[(p, k)], a[(q, k)]);
                    a[(p, k)] = c * apk - s * aqk;
                    a[(q, k)] = s * apk + c * aqk;
                }
                for k in 0..n {
                    let (vkp, vkq) = (v[(k, p)], v[(k, q)]);
                    v[(k, p)] = c * vkp - s * vkq;
                    v[(k, q)] = s * vkp + c * vkq;
                }
            }
        }
    }
    ((0..n).map(|i| a[(i, i)]).collect(), v)
}

/// Ascending float eigenvalues of a symmetric matrix (a proposal; see
/// [`sym_eigenvalues_rows`]).
pub fn sym_eigenvalues(s: DMatrix<f64>) -> Vec<f64> {
    let n = s.nrows();
    let rows: Vec<f64> = (0..n * n).map(|k| s[(k / n, k % n)]).collect();
    sym_eigenvalues_rows(&rows, n)
}

/// Ascending float eigenvalues of the symmetric row-major `n × n` matrix `m` (a proposal, not
/// a bound): Householder reduction to tridiagonal form without accumulating the
/// transformations, then the implicit QL iteration with Wilkinson shifts on the tridiagonal
/// matrix (Golub & Van Loan, *Matrix Computations*, 4th ed., Alg. 8.3.1 and §8.3.5; the QL
/// form of `tqli` in Press et al., *Numerical Recipes*, §11.4). Backward stable: the values
/// are those of `m + E` with `‖E‖₂` a modest multiple of `ε‖m‖₂`. An off-diagonal is taken
/// as zero when it is at most `ε·(|d_i| + |d_{i+1}|)`; at most [`EIGEN_MAX_ITER_PER_ROW`]
/// iterations per eigenvalue (NaN for all when that is not enough, or when the input is not
/// finite). The crate's one values-only solver (PE scans, `paper_best`, the proposers);
/// eigenvectors come from [`sym_eigen`].
pub fn sym_eigenvalues_rows(m: &[f64], n: usize) -> Vec<f64> {
    let m = &m[..n * n];
    if m.iter().any(|x| !x.is_finite()) {
        return vec![f64::NAN; n];
    }
    let mut a = m.to_vec();
    let mut d = vec![0.0; n];
    let mut e = vec![0.0; n];
    tridiagonalize(&mut a, n, &mut d, &mut e);
    if !tridiagonal_ql(&mut d, &mut e) {
        return vec![f64::NAN; n];
    }
    d.sort_by(f64::total_cmp);
    d
}

/// Householder tridiagonalisation of the symmetric row-major `a` (both triangles read and
/// updated, `a` overwritten): diagonal into `d`, the off-diagonal coupling `d[k]`, `d[k + 1]` into
/// `e[k]` (`e[n − 1] = 0`). Step `k` reflects `x = a[k+1.., k]` onto `−sign(x₀)‖x‖e₁` with
/// `H = I − βvvᵀ` and updates the trailing block by `A ← A − vwᵀ − wvᵀ`,
/// `w = βAv − (β²vᵀAv/2)v`.
fn tridiagonalize(a: &mut [f64], n: usize, d: &mut [f64], e: &mut [f64]) {
    tridiagonalize_keeping(a, n, d, e, None);
}

/// [`tridiagonalize`], optionally keeping the reflectors: with `Some((vs, betas))` (`n²` and
/// `n` floats), step `k`'s `H_k = I − β_k v vᵀ` has `β_k = betas[k]` (0 for `H_k = I`) and
/// `v = vs[k·n + k + 1 .. (k + 1)·n]` (zero above), so that `T = Qᵀ a Q` with
/// `Q = H_0 H_1 ⋯ H_{n−2}` ([`back_transform`]).
fn tridiagonalize_keeping(
    a: &mut [f64],
    n: usize,
    d: &mut [f64],
    e: &mut [f64],
    mut keep: Option<(&mut [f64], &mut [f64])>,
) {
    if let Some((_, betas)) = keep.as_mut() {
        betas.iter_mut().for_each(|b| *b = 0.0);
    }
    let mut v = vec![0.0; n];
    let mut w = vec![0.0; n];
    for k in 0..n.saturating_sub(1) {
        let x = |i: usize| a[i * n + k];
        let scale: f64 = (k + 1..n).map(|i| x(i).abs()).fold(0.0, f64::max);
        if scale == 0.0 {
            e[k] = 0.0;
            continue;
        }
        let mut norm2 = 0.0;
        for i in k + 1..n {
            v[i] = x(i) / scale;
            norm2 += v[i] * v[i];
        }
        let norm = norm2.sqrt();
        let alpha = if v[k + 1] > 0.0 { -norm } else { norm };
        e[k] = alpha * scale;
        v[k + 1] -= alpha;
        // vᵀv = ‖x‖² − 2αx₀ + α² = 2(‖x‖² − αx₀) (scaled).
        let vv = 2.0 * (norm2 - alpha * (v[k + 1] + alpha));
        if vv == 0.0 {
            continue;
        }
        let beta = 2.0 / vv;
        if let Some((vs, betas)) = keep.as_mut() {
            betas[k] = beta;
            vs[k * n + k + 1..(k + 1) * n].copy_from_slice(&v[k + 1..n]);
        }
        // w = βAv over the trailing block (kept symmetric in full: contiguous rows).
        let vt = &v[k + 1..n];
        trailing_matvec(a, n, k + 1, vt, beta, &mut w);
        let vw: f64 = (k + 1..n).map(|i| v[i] * w[i]).sum();
        let half = 0.5 * beta * vw;
        for i in k + 1..n {
            w[i] -= half * v[i];
        }
        let wt = &w[k + 1..n];
        for i in k + 1..n {
            let (vi, wi) = (v[i], w[i]);
            let row = &mut a[i * n + k + 1..(i + 1) * n];
            for ((x, &vj), &wj) in row.iter_mut().zip(vt).zip(wt) {
                *x -= vi * wj + wi * vj;
            }
        }
    }
    for i in 0..n {
        d[i] = a[i * n + i];
    }
    if n > 0 {
        e[n - 1] = 0.0;
    }
}

/// `w_i = β · Σ_j a_ij v_j` for the rows `i ≥ from` of the row-major `n × n` matrix `a`, over
/// its columns `j ≥ from` (`v` holds those `n − from` entries): each row's sum in column
/// order from `−0` (what `Iterator::sum` of `f64` computes), four rows per pass so that their
/// four chains of additions overlap — the same sums, bit for bit, as one row at a time.
fn trailing_matvec(a: &[f64], n: usize, from: usize, v: &[f64], beta: f64, w: &mut [f64]) {
    let cols = from..n;
    let row = |i: usize| &a[i * n + cols.start..i * n + cols.end];
    let mut i = from;
    while i + 4 <= n {
        let (r0, r1, r2, r3) = (row(i), row(i + 1), row(i + 2), row(i + 3));
        let mut s = [-0.0f64; 4];
        for (j, &vj) in v.iter().enumerate() {
            s[0] += r0[j] * vj;
            s[1] += r1[j] * vj;
            s[2] += r2[j] * vj;
            s[3] += r3[j] * vj;
        }
        for (t, &st) in s.iter().enumerate() {
            w[i + t] = beta * st;
        }
        i += 4;
    }
    for i in i..n {
        w[i] = beta * row(i).iter().zip(v).map(|(x, y)| x * y).sum::<f64>();
    }
}

/// `√(a² + b²)`: directly when the sum of squares is a normal float, else by `hypot`
/// (libm's `hypot`, which avoids overflow and underflow, costs several times more).
#[inline]
fn hyp(a: f64, b: f64) -> f64 {
    let s = a * a + b * b;
    if s.is_finite() && s >= f64::MIN_POSITIVE {
        s.sqrt()
    } else {
        a.hypot(b)
    }
}

/// Implicit QL with Wilkinson shifts on the symmetric tridiagonal matrix (`d`, `e` as from
/// [`tridiagonalize`]): `d` becomes the eigenvalues (unsorted). False when some eigenvalue
/// needs more than [`EIGEN_MAX_ITER_PER_ROW`] iterations.
fn tridiagonal_ql(d: &mut [f64], e: &mut [f64]) -> bool {
    let n = d.len();
    for l in 0..n {
        let mut iter = 0;
        loop {
            let mut m = l;
            while m + 1 < n {
                let dd = d[m].abs() + d[m + 1].abs();
                if e[m].abs() <= f64::EPSILON * dd {
                    break;
                }
                m += 1;
            }
            if m == l {
                break;
            }
            iter += 1;
            if iter > EIGEN_MAX_ITER_PER_ROW {
                return false;
            }
            let mut g = (d[l + 1] - d[l]) / (2.0 * e[l]);
            let mut r = hyp(g, 1.0);
            g = d[m] - d[l] + e[l] / (g + r.copysign(g));
            let (mut s, mut c, mut p) = (1.0, 1.0, 0.0);
            let mut underflow = false;
            let mut i = m;
            while i > l {
                i -= 1;
                let f = s * e[i];
                let b = c * e[i];
                r = hyp(f, g);
                e[i + 1] = r;
                if r == 0.0 {
                    d[i + 1] -= p;
                    e[m] = 0.0;
                    underflow = true;
                    break;
                }
                s = f / r;
                c = g / r;
                g = d[i + 1] - p;
                r = (d[i] - g) * s + 2.0 * c * b;
                p = s * r;
                d[i + 1] = g + p;
                g = c * r - b;
            }
            if underflow {
                continue;
            }
            d[l] -= p;
            e[l] = g;
            e[m] = 0.0;
        }
    }
    d.iter().all(|x| x.is_finite())
}

/// `(λ_min, λ_max)` of the symmetric row-major `p × p` float matrix `m` (a proposal): closed
/// forms for `p ≤ 2`, else the Householder tridiagonal form of [`sym_eigenvalues_rows`] and
/// bisection on its Sturm counts for the two extremes only ([`sturm_extreme`]; cheaper than
/// all `p` values by QL). NaN when the input is not finite.
pub fn float_extremes(m: &[f64], p: usize) -> (f64, f64) {
    match p {
        0 => (f64::NAN, f64::NAN),
        1 => (m[0], m[0]),
        2 => {
            let (a, b, d) = (m[0], m[1], m[3]);
            let mean = 0.5 * (a + d);
            let r = (0.5 * (a - d)).hypot(b);
            let hi = mean + r;
            let det = a * d - b * b;
            let lo = if hi > 0.0 { det / hi } else { mean - r };
            (lo.min(hi), hi)
        }
        _ => {
            let m = &m[..p * p];
            if m.iter().any(|x| !x.is_finite()) {
                return (f64::NAN, f64::NAN);
            }
            let mut a = m.to_vec();
            let mut d = vec![0.0; p];
            let mut e = vec![0.0; p];
            tridiagonalize(&mut a, p, &mut d, &mut e);
            (sturm_extreme(&d, &e, false), sturm_extreme(&d, &e, true))
        }
    }
}

/// [`float_extremes`] of the symmetric matrix whose lower triangle is that of the row-major
/// `p × p` float matrix `m` (the upper triangle is not read), computing only the extremes
/// asked for: `(λ_min, λ_max)` with `+∞` (resp. `−∞`) for one not asked for. The same
/// tridiagonal form and bisection as [`float_extremes`], so the values are the same floats
/// (a proposal).
pub fn float_extremes_lower(m: &[f64], p: usize, lo: bool, hi: bool) -> (f64, f64) {
    let mut a = vec![0.0; p * p];
    for i in 0..p {
        for j in 0..=i {
            a[i * p + j] = m[i * p + j];
            a[j * p + i] = m[i * p + j];
        }
    }
    if p <= 2 {
        let (x, y) = float_extremes(&a, p);
        return (
            if lo { x } else { f64::INFINITY },
            if hi { y } else { f64::NEG_INFINITY },
        );
    }
    if a.iter().any(|x| !x.is_finite()) {
        return (f64::NAN, f64::NAN);
    }
    let mut d = vec![0.0; p];
    let mut e = vec![0.0; p];
    tridiagonalize(&mut a, p, &mut d, &mut e);
    (
        if lo {
            sturm_extreme(&d, &e, false)
        } else {
            f64::INFINITY
        },
        if hi {
            sturm_extreme(&d, &e, true)
        } else {
            f64::NEG_INFINITY
        },
    )
}

/// The smallest (or, with `largest`, the largest) eigenvalue of the symmetric tridiagonal
/// matrix with diagonal `d` and off-diagonal `e` (`e[i]` couples `i`, `i + 1`), by bisection
/// on Sturm counts (Golub & Van Loan §8.4.1; the count of eigenvalues below `x` is the number
/// of negative pivots of the LDLᵀ factorisation of `T − xI`, a zero pivot replaced by a tiny
/// one as in LAPACK's `dstebz`), from Gershgorin's interval down to a few ulps of `‖T‖`.
/// The matrix is scaled by a power of two first (exact), so the squares of `e` neither
/// overflow nor underflow on scale.
pub fn sturm_extreme(d: &[f64], e: &[f64], largest: bool) -> f64 {
    let n = d.len();
    let (d, e2, scale, mut lo, mut hi) = match sturm_setup(d, e) {
        Ok(s) => s,
        Err(v) => return v,
    };
    let tiny = f64::MIN_POSITIVE / f64::EPSILON;
    // Eigenvalues strictly below each of the three points (three independent chains of
    // divisions in one loop, so they overlap; each count exactly as on its own).
    let below3 = |x: [f64; 3]| -> [usize; 3] {
        let mut count = [0; 3];
        let mut q = [1.0; 3];
        for i in 0..n {
            for k in 0..3 {
                let off = if i > 0 { e2[i - 1] / q[k] } else { 0.0 };
                q[k] = d[i] - x[k] - off;
                if q[k].abs() < tiny {
                    q[k] = -tiny;
                }
                if q[k] < 0.0 {
                    count[k] += 1;
                }
            }
        }
        count
    };
    let tol = 2.0 * f64::EPSILON;
    // Bisection, two levels per pass: the midpoint and both midpoints of the next level are
    // counted together, then the two steps are taken as one at a time would take them (the
    // same points, the same tests, the same end), in the time of about one count.
    let stop = |lo: f64, hi: f64, mid: f64| {
        !(mid > lo && mid < hi) || hi - lo <= tol * lo.abs().max(hi.abs())
    };
    let upper_half = |c: usize| (!largest && c >= 1) || (largest && c >= n);
    let mut levels = 0;
    while levels < 200 {
        let mid = 0.5 * (lo + hi);
        if stop(lo, hi, mid) {
            break;
        }
        let (left, right) = (0.5 * (lo + mid), 0.5 * (mid + hi));
        let [c, c_left, c_right] = below3([mid, left, right]);
        let next = if upper_half(c) {
            hi = mid;
            c_left
        } else {
            lo = mid;
            c_right
        };
        levels += 1;
        let mid = 0.5 * (lo + hi);
        if levels >= 200 || stop(lo, hi, mid) {
            break;
        }
        if upper_half(next) {
            hi = mid;
        } else {
            lo = mid;
        }
        levels += 1;
    }
    0.5 * (lo + hi) * scale
}

/// The scaled problem of [`sturm_extreme`]: the diagonal over the power of two `scale`, the
/// squared couplings over `scale²`, and Gershgorin's interval `[lo, hi]` of the scaled
/// matrix, as `(d, e², scale, lo, hi)`; `Err` with the answer itself for `n = 0` (NaN) and for
/// the zero matrix (0).
#[allow(clippy::type_complexity)]
fn sturm_setup(d: &[f64], e: &[f64]) -> Result<(Vec<f64>, Vec<f64>, f64, f64, f64), f64> {
    let n = d.len();
    let big = d.iter().chain(e).fold(0.0f64, |a, x| a.max(x.abs()));
    if big == 0.0 || n == 0 {
        return Err(if n == 0 { f64::NAN } else { 0.0 });
    }
    let scale = 2f64.powi(big.log2().floor() as i32);
    let d: Vec<f64> = d.iter().map(|x| x / scale).collect();
    let e2: Vec<f64> = e.iter().map(|x| (x / scale) * (x / scale)).collect();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for i in 0..n {
        let r = if i > 0 { (e2[i - 1]).sqrt() } else { 0.0 }
            + if i + 1 < n { e2[i].sqrt() } else { 0.0 };
        lo = lo.min(d[i] - r);
        hi = hi.max(d[i] + r);
    }
    Ok((d, e2, scale, lo, hi))
}

/// `y ← Q y` for the reflectors kept by [`tridiagonalize_keeping`]: `H_0(H_1(⋯ H_{n−2} y))`,
/// which maps an eigenvector of `T` to one of `a`.
fn back_transform(vs: &[f64], betas: &[f64], n: usize, y: &mut [f64]) {
    for k in (0..n.saturating_sub(1)).rev() {
        let beta = betas[k];
        if beta == 0.0 {
            continue;
        }
        let v = &vs[k * n + k + 1..(k + 1) * n];
        let t = &mut y[k + 1..n];
        let vy: f64 = v.iter().zip(t.iter()).map(|(a, b)| a * b).sum();
        let f = beta * vy;
        for (yi, vi) in t.iter_mut().zip(v) {
            *yi -= f * vi;
        }
    }
}

/// Inverse iteration for the extreme eigenvector of the symmetric tridiagonal `(d, e)` whose
/// eigenvalue estimate is `lam`: with `S = T − σI`, `σ = lam − δ` (or `S = σI − T`,
/// `σ = lam + δ`, for the largest), `S` is positive definite once `δ` exceeds the estimate's
/// error, so its `LDLᵀ` factorisation needs no pivoting and is stable; `δ` starts at a few
/// ulps of `‖T‖` and grows sixteenfold while a pivot is not positive. Three solves from a
/// fixed start, each normalised. `None` if no shift up to `‖T‖` factors.
fn inverse_iteration(d: &[f64], e: &[f64], lam: f64, largest: bool) -> Option<Vec<f64>> {
    let n = d.len();
    let norm = (0..n)
        .map(|i| d[i].abs() + e[i].abs() + if i > 0 { e[i - 1].abs() } else { 0.0 })
        .fold(0.0f64, f64::max);
    if n == 0 || !(norm.is_finite() && lam.is_finite()) {
        return None;
    }
    // A fixed start with no special direction (components 1 … 2, none zero).
    let mut y: Vec<f64> = (0..n)
        .map(|i| 1.0 + ((i * 7919) % 61) as f64 / 61.0)
        .collect();
    if norm == 0.0 {
        return Some(y); // T = 0: every vector is an eigenvector
    }
    // Scaled by a power of two (exact) to ‖T‖ ≈ 1: the solves neither overflow nor underflow.
    let scale = 2f64.powi(norm.log2().floor() as i32);
    let (d, e, lam): (Vec<f64>, Vec<f64>, f64) = (
        d.iter().map(|x| x / scale).collect(),
        e.iter().map(|x| x / scale).collect(),
        lam / scale,
    );
    let norm = norm / scale;
    let sign = if largest { -1.0 } else { 1.0 };
    let mut delta = 4.0 * f64::EPSILON * norm;
    let mut piv = vec![0.0; n];
    let mut mult = vec![0.0; n];
    let factored = loop {
        if delta > 2.0 * norm {
            break false;
        }
        let sigma = lam - sign * delta;
        let mut ok = true;
        for i in 0..n {
            let s = sign * (d[i] - sigma);
            let q = if i == 0 {
                s
            } else {
                mult[i] = sign * e[i - 1] / piv[i - 1];
                s - mult[i] * sign * e[i - 1]
            };
            if !(q > 0.0 && q.is_finite()) {
                ok = false;
                break;
            }
            piv[i] = q;
        }
        if ok {
            break true;
        }
        delta *= 16.0;
    };
    if !factored {
        return None;
    }
    for _ in 0..3 {
        for i in 1..n {
            y[i] -= mult[i] * y[i - 1];
        }
        for i in 0..n {
            y[i] /= piv[i];
        }
        for i in (0..n.saturating_sub(1)).rev() {
            y[i] -= mult[i + 1] * y[i + 1];
        }
        let big = y.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        if !(big > 0.0 && big.is_finite()) {
            return None;
        }
        y.iter_mut().for_each(|x| *x /= big);
    }
    Some(y)
}

/// The smallest (or, with `largest`, the largest) eigenvalue of the symmetric row-major
/// `p × p` float matrix `m` *with* a unit eigenvector estimate (a proposal, not a bound):
/// Householder tridiagonal form, Sturm bisection for the value ([`sturm_extreme`]), inverse
/// iteration on the tridiagonal matrix ([`inverse_iteration`]) and the reflectors applied
/// back — `O(p³)` once, against cyclic Jacobi's several sweeps of rotations. The vector
/// serves Rayleigh quotients, whose error is quadratic in the vector's: any unit vector
/// gives a valid bound, a good one a tight bound. `None` when the input is not finite.
pub fn extreme_eigenpair(m: &[f64], p: usize, largest: bool) -> Option<(f64, Vec<f64>)> {
    let m = &m[..p * p];
    if p == 0 || m.iter().any(|x| !x.is_finite()) {
        return None;
    }
    let mut a = m.to_vec();
    let (mut d, mut e) = (vec![0.0; p], vec![0.0; p]);
    let (mut vs, mut betas) = (vec![0.0; p * p], vec![0.0; p]);
    tridiagonalize_keeping(&mut a, p, &mut d, &mut e, Some((&mut vs, &mut betas)));
    let lam = sturm_extreme(&d, &e, largest);
    let mut y = inverse_iteration(&d, &e, lam, largest)?;
    back_transform(&vs, &betas, p, &mut y);
    let norm = y.iter().map(|x| x * x).sum::<f64>().sqrt();
    if !(norm > 0.0 && norm.is_finite()) {
        return None;
    }
    y.iter_mut().for_each(|x| *x /= norm);
    Some((lam, y))
}

/// The symmetrised midpoint `(M + Mᵀ)/2` of a square interval matrix, row-major (floats).
fn sym_mid_rows(a_mat: &IMatrix) -> Vec<f64> {
    let mid = a_mat.mid();
    let p = mid.nrows();
    (0..p * p)
        .map(|k| 0.5 * (mid[(k / p, k % p)] + mid[(k % p, k / p)]))
        .collect()
}

/// Which float eigenvector a Rayleigh bound is made from. [`VectorSolver::Tridiagonal`]
/// ([`extreme_eigenpair`]) is what `certify` uses; [`VectorSolver::Jacobi`] ([`sym_eigen`])
/// is what certificates written before December 2026 were made with; the checker tries it
/// second, so that their Rayleigh sides still re-prove (any vector gives a valid bound).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VectorSolver {
    Tridiagonal,
    Jacobi,
}

/// Float eigenvector of the (symmetrised) midpoint of `a_mat` for `λ_min` (or `λ_max`), by
/// `solver`: a proposal for [`rayleigh`]. `None` when the enclosure is unbounded or the
/// solver gives non-finite numbers.
pub fn extreme_vector(a_mat: &IMatrix, largest: bool, solver: VectorSolver) -> Option<Vec<f64>> {
    if !a_mat.max_width().is_finite() {
        return None;
    }
    let v = match solver {
        VectorSolver::Tridiagonal => {
            extreme_eigenpair(&sym_mid_rows(a_mat), a_mat.rows(), largest)?.1
        }
        VectorSolver::Jacobi => {
            let (_, vecs) = float_eigen(a_mat);
            let col = if largest { vecs.ncols() - 1 } else { 0 };
            vecs.column(col).iter().copied().collect()
        }
    };
    v.iter().all(|x| x.is_finite()).then_some(v)
}

/// The largest `a` among a few shifts below the float estimate `est` for which `λ_min > a` is
/// proved; the shifts back off geometrically from the matrix's own uncertainty and rounding
/// scale. `None` if even the most cautious shift fails (e.g. a singular member).
pub fn lambda_min_lower(a_mat: &IMatrix, est: f64) -> Option<f64> {
    let scale = a_mat.norm_inf_upper().max(f64::MIN_POSITIVE);
    let n = a_mat.rows() as f64;
    let base = a_mat.max_width() * n + scale * f64::EPSILON;
    let mut delta = base;
    for _ in 0..40 {
        let a = est - delta;
        if prove_lambda_min_above(a_mat, a) {
            return Some(a);
        }
        delta *= 4.0;
        if delta > 4.0 * scale {
            break;
        }
    }
    None
}

/// `λ_max` counterpart of [`lambda_min_lower`]: the smallest proved upper bound found.
pub fn lambda_max_upper(a_mat: &IMatrix, est: f64) -> Option<f64> {
    let scale = a_mat.norm_inf_upper().max(f64::MIN_POSITIVE);
    let n = a_mat.rows() as f64;
    let base = a_mat.max_width() * n + scale * f64::EPSILON;
    let mut delta = base;
    for _ in 0..40 {
        let b = est + delta;
        if prove_lambda_max_below(a_mat, b) {
            return Some(b);
        }
        delta *= 4.0;
        if delta > 4.0 * scale {
            break;
        }
    }
    None
}

/// [`extreme_eigenpair`] of the symmetrised midpoint, or (NaN, the first unit vector) when
/// it gives none: any nonzero vector still gives a valid Rayleigh side.
fn extreme_pair_or_unit(a_mat: &IMatrix, largest: bool) -> (f64, Vec<f64>) {
    let p = a_mat.rows();
    extreme_eigenpair(&sym_mid_rows(a_mat), p, largest).unwrap_or_else(|| {
        let mut v = vec![0.0; p];
        if p > 0 {
            v[0] = 1.0;
        }
        (f64::NAN, v)
    })
}

/// Encloses `λ_min(A)` over the set (enclosed). The lower end is `−∞`-free only when proved;
/// if no shift can be proved the lower end is the Gershgorin bound.
pub fn lambda_min(a_mat: &IMatrix) -> EigenBound {
    let (est, v) = extreme_pair_or_unit(a_mat, false);
    let r = rayleigh(a_mat, &v);
    let upper = r.sup();
    // The Rayleigh quotient of a good vector is a sharper estimate than the bisection's.
    let est = if est.is_finite() { r.mid() } else { est };
    let lower = lambda_min_lower(a_mat, est).unwrap_or(-a_mat.norm_inf_upper());
    EigenBound {
        enclosure: iv(lower.min(upper), upper),
        vector: v,
    }
}

/// Encloses `λ_max(A)` over the set (enclosed).
pub fn lambda_max(a_mat: &IMatrix) -> EigenBound {
    let (est, v) = extreme_pair_or_unit(a_mat, true);
    let r = rayleigh(a_mat, &v);
    let lower = r.inf();
    let est = if est.is_finite() { r.mid() } else { est };
    let upper = lambda_max_upper(a_mat, est).unwrap_or(a_mat.norm_inf_upper());
    EigenBound {
        enclosure: iv(lower, upper.max(lower)),
        vector: v,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// [`sturm_extreme`] one level at a time (its form before two levels shared a pass).
    /// (The scaling and Gershgorin's interval are shared, [`sturm_setup`]: the bisection is
    /// what is compared.)
    fn sturm_one_level(d: &[f64], e: &[f64], largest: bool) -> f64 {
        let n = d.len();
        let (d, e2, scale, mut lo, mut hi) = match sturm_setup(d, e) {
            Ok(s) => s,
            Err(v) => return v,
        };
        let tiny = f64::MIN_POSITIVE / f64::EPSILON;
        let below = |x: f64| -> usize {
            let (mut count, mut q) = (0, 1.0);
            for i in 0..n {
                let off = if i > 0 { e2[i - 1] / q } else { 0.0 };
                q = d[i] - x - off;
                if q.abs() < tiny {
                    q = -tiny;
                }
                if q < 0.0 {
                    count += 1;
                }
            }
            count
        };
        let tol = 2.0 * f64::EPSILON;
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if !(mid > lo && mid < hi) || hi - lo <= tol * lo.abs().max(hi.abs()) {
                break;
            }
            let c = below(mid);
            if (!largest && c >= 1) || (largest && c >= n) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        0.5 * (lo + hi) * scale
    }

    /// The trailing matrix–vector product four rows at a time is `Iterator::sum` row by row,
    /// bit for bit (signed zeros included), on random, sparse and all-zero rows.
    #[test]
    fn four_row_matvec_is_the_row_sums() {
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        for n in 1..=33 {
            for case in 0..6 {
                let value = |rng: &mut ChaCha8Rng| match case {
                    0 => 0.0,
                    1 => -0.0,
                    2 if rng.gen_range(0..3) > 0 => 0.0,
                    _ => rng.gen_range(-1.0..1.0) * 10f64.powi(rng.gen_range(-5..5)),
                };
                let a: Vec<f64> = (0..n * n).map(|_| value(&mut rng)).collect();
                for from in 0..n {
                    let v: Vec<f64> = (from..n).map(|_| value(&mut rng)).collect();
                    let beta = rng.gen_range(0.5..2.0);
                    let mut w = vec![f64::NAN; n];
                    trailing_matvec(&a, n, from, &v, beta, &mut w);
                    for i in from..n {
                        let row = &a[i * n + from..(i + 1) * n];
                        let want = beta * row.iter().zip(&v).map(|(x, y)| x * y).sum::<f64>();
                        assert_eq!(w[i].to_bits(), want.to_bits(), "n {n} case {case} row {i}");
                    }
                }
            }
        }
    }

    /// Two bisection levels per pass end where one level at a time ends, bit for bit: on
    /// random tridiagonals of sizes 1 … 40, with zero couplings, clustered and widely scaled
    /// diagonals, both extremes.
    #[test]
    fn two_levels_per_pass_are_bit_identical() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for n in 1..=40 {
            for case in 0..12 {
                let d: Vec<f64> = (0..n)
                    .map(|_| match case % 4 {
                        0 => rng.gen_range(-1.0..1.0),
                        1 => 1.0 + 1e-13 * rng.gen_range(-1.0..1.0),
                        2 => rng.gen_range(0.0..1.0) * 10f64.powi(rng.gen_range(-20..20)),
                        _ => 0.0,
                    })
                    .collect();
                let e: Vec<f64> = (0..n)
                    .map(|i| {
                        if i + 1 == n || rng.gen_range(0..5) == 0 {
                            0.0
                        } else {
                            rng.gen_range(-1.0..1.0) * 10f64.powi(rng.gen_range(-8..3))
                        }
                    })
                    .collect();
                for largest in [false, true] {
                    let (x, y) = (
                        sturm_extreme(&d, &e, largest),
                        sturm_one_level(&d, &e, largest),
                    );
                    assert!(
                        x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()),
                        "n {n} case {case} largest {largest}: {x} vs {y}"
                    );
                }
            }
        }
    }

    #[test]
    fn jacobi_pairs_values_with_vectors_on_repeated_eigenvalues() {
        // Block-diagonal with a repeated eigenvalue (the kind of input nalgebra mispaired).
        let m = DMatrix::from_row_slice(
            4,
            4,
            &[
                2.0, 1.0, 0.0, 0.0, 1.0, 2.0, 0.0, 0.0, 0.0, 0.0, 3.0, 0.0, 0.0, 0.0, 0.0, 1.0,
            ],
        );
        let (vals, vecs) = float_eigen(&IMatrix::from_f64(&m));
        for (k, &lam) in vals.iter().enumerate() {
            let v = vecs.column(k);
            let r = (&m * v - v * lam).norm();
            assert!(r < 1e-12, "residual {r} for λ = {lam}");
        }
        assert!((vals[0] - 1.0).abs() < 1e-12 && (vals[3] - 3.0).abs() < 1e-12);
        // Repeated eigenvalue 1 (three times) and 4: every value with its own vector.
        let j = DMatrix::from_element(4, 4, 1.0);
        let (vals, vecs) = sym_eigen(DMatrix::identity(4, 4) + &j);
        for (k, &lam) in vals.iter().enumerate() {
            let v = vecs.column(k);
            let r = ((DMatrix::identity(4, 4) + &j) * v - v * lam).norm();
            assert!(r < 1e-12, "residual {r} for λ = {lam}");
        }
        assert!((vals[3] - 5.0).abs() < 1e-12 && (vals[0] - 1.0).abs() < 1e-12);
        let (lo, hi) = float_extremes(&[2.0, 1.0, 1.0, 2.0], 2);
        assert!((lo - 1.0).abs() < 1e-15 && (hi - 3.0).abs() < 1e-15);
        assert_eq!(
            sym_eigenvalues(DMatrix::from_element(2, 2, f64::NAN))[0].is_nan(),
            true
        );
    }

    /// A seeded xorshift generator of floats in `[−0.5, 0.5)`.
    fn xorshift(mut state: u64) -> impl FnMut() -> f64 {
        move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        }
    }

    /// A symmetric row-major `n × n` test matrix of kind 0 … 6: random, clustered, diagonal
    /// with repeated values, all ones (rank one), graded, identity plus all ones, a cycle's
    /// Laplacian (repeated pairs of eigenvalues).
    fn test_matrix(n: usize, kind: usize, rnd: &mut impl FnMut() -> f64) -> Vec<f64> {
        let mut m = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..=i {
                let x = match kind {
                    0 => rnd(),
                    1 => f64::from(i == j) * (1.0 + 1e-9 * rnd()) + 1e-12 * rnd(),
                    2 => f64::from(i == j) * (i % 3) as f64,
                    3 => 1.0,
                    4 => rnd() * 10f64.powi(-(i.min(j) as i32)),
                    5 => 1.0 + f64::from(i == j),
                    _ if i == j => 2.0,
                    _ if i - j == 1 || (i == n - 1 && j == 0 && n > 2) => -1.0,
                    _ => 0.0,
                };
                m[i * n + j] = x;
                m[j * n + i] = x;
            }
        }
        m
    }

    /// The lower-triangle form gives the same floats as [`float_extremes`] of the full
    /// matrix, whatever the upper triangle holds, and only the extremes asked for.
    #[test]
    fn lower_triangle_extremes_are_the_full_ones() {
        let mut rnd = xorshift(0x5eed);
        for n in 0..=12 {
            for kind in 0..7 {
                let m = test_matrix(n, kind, &mut rnd);
                let mut garbage = m.clone();
                for i in 0..n {
                    for j in i + 1..n {
                        garbage[i * n + j] = 1e6 * rnd();
                    }
                }
                let full = float_extremes(&m, n);
                let both = float_extremes_lower(&garbage, n, true, true);
                assert_eq!(both.0.to_bits(), full.0.to_bits(), "n = {n}, kind {kind}");
                assert_eq!(both.1.to_bits(), full.1.to_bits(), "n = {n}, kind {kind}");
                let lo = float_extremes_lower(&garbage, n, true, false);
                let hi = float_extremes_lower(&garbage, n, false, true);
                assert_eq!(
                    (lo.0.to_bits(), lo.1),
                    (full.0.to_bits(), f64::NEG_INFINITY)
                );
                assert_eq!((hi.0, hi.1.to_bits()), (f64::INFINITY, full.1.to_bits()));
            }
        }
    }

    /// The values-only QL solver against Jacobi (an independent algorithm) on random,
    /// clustered, diagonal, rank-one and graded matrices of sizes 0 … 40.
    #[test]
    fn tridiagonal_ql_matches_jacobi() {
        let mut rnd = xorshift(0x9e37_79b9_7f4a_7c15);
        for n in (0..=12).chain([20, 29, 40]) {
            for kind in 0..5 {
                let m = test_matrix(n, kind, &mut rnd);
                let ql = sym_eigenvalues_rows(&m, n);
                let (jac, _) = sym_eigen(DMatrix::from_row_slice(n, n, &m));
                let norm = m.iter().map(|x| x.abs()).sum::<f64>().max(1e-300);
                assert_eq!(ql.len(), n);
                for (a, b) in ql.iter().zip(&jac) {
                    assert!(
                        (a - b).abs() <= 1e-13 * norm,
                        "n = {n}, kind {kind}: {a} against Jacobi's {b}"
                    );
                }
            }
        }
        assert!(sym_eigenvalues_rows(&[f64::INFINITY], 1)[0].is_nan());
        // The extremes by Sturm bisection agree with both.
        for n in [3, 7, 29] {
            for kind in 0..4 {
                let mut m = vec![0.0; n * n];
                for i in 0..n {
                    for j in 0..=i {
                        let x = match kind {
                            0 => rnd(),
                            1 => 1e150 * rnd(),
                            2 => 1e-150 * f64::from(i == j) * (1 + i % 2) as f64,
                            _ => 1.0,
                        };
                        m[i * n + j] = x;
                        m[j * n + i] = x;
                    }
                }
                let ql = sym_eigenvalues_rows(&m, n);
                let (lo, hi) = float_extremes(&m, n);
                let norm = m.iter().map(|x| x.abs()).sum::<f64>();
                assert!(
                    (lo - ql[0]).abs() <= 1e-13 * norm,
                    "n {n} kind {kind}: {lo} vs {}",
                    ql[0]
                );
                assert!(
                    (hi - ql[n - 1]).abs() <= 1e-13 * norm,
                    "n {n} kind {kind}: {hi} vs {}",
                    ql[n - 1]
                );
            }
        }
        assert_eq!(sym_eigenvalues_rows(&[0.0; 9], 3), vec![0.0; 3]);
    }

    /// The extreme pairs by tridiagonal inverse iteration against Jacobi (an independent
    /// algorithm) on random, clustered, repeated, rank-one, graded and Laplacian matrices:
    /// the value agrees to a few ulps of the norm, the vector has a small residual, and its
    /// Rayleigh quotient is as tight as the Jacobi vector's.
    #[test]
    fn extreme_pairs_match_jacobi() {
        let mut rnd = xorshift(0x2545_f491_4f6c_dd1d);
        for n in (1..=12).chain([20, 29, 60]) {
            for kind in 0..7 {
                let m = test_matrix(n, kind, &mut rnd);
                let dm = DMatrix::from_row_slice(n, n, &m);
                let (jac, jvecs) = sym_eigen(dm.clone());
                let norm = m.iter().map(|x| x.abs()).sum::<f64>().max(1e-300);
                let a = IMatrix::from_f64(&dm);
                for largest in [false, true] {
                    let (lam, v) = extreme_eigenpair(&m, n, largest).expect("finite input");
                    let want = if largest { jac[n - 1] } else { jac[0] };
                    assert!(
                        (lam - want).abs() <= 1e-13 * norm,
                        "n {n} kind {kind} largest {largest}: {lam} against {want}"
                    );
                    let dv = nalgebra::DVector::from_column_slice(&v);
                    assert!((dv.norm() - 1.0).abs() < 1e-12);
                    let r = (&dm * &dv - &dv * lam).norm();
                    assert!(r <= 1e-10 * norm, "n {n} kind {kind}: residual {r}");
                    let jv: Vec<f64> = jvecs
                        .column(if largest { n - 1 } else { 0 })
                        .iter()
                        .copied()
                        .collect();
                    let (ours, theirs) = (rayleigh(&a, &v), rayleigh(&a, &jv));
                    if largest {
                        assert!(ours.inf() >= theirs.inf() - 1e-13 * norm);
                    } else {
                        assert!(ours.sup() <= theirs.sup() + 1e-13 * norm);
                    }
                }
            }
        }
        assert!(extreme_eigenpair(&[f64::NAN], 1, false).is_none());
        assert!(extreme_eigenpair(&[], 0, true).is_none());
        assert_eq!(
            extreme_eigenpair(&[0.0; 4], 2, false).map(|x| x.0),
            Some(0.0)
        );
    }

    #[test]
    fn path_laplacian_eigenvalues() {
        // L_e of the path e1,e2,e3 on 4 nodes: tridiag(-1, 2, -1), eigenvalues 2 − √2, 2, 2 + √2.
        let a = IMatrix::from_fn(3, 3, |i, j| {
            point(if i == j {
                2.0
            } else if i.abs_diff(j) == 1 {
                -1.0
            } else {
                0.0
            })
        });
        let lo = lambda_min(&a).enclosure;
        let hi = lambda_max(&a).enclosure;
        let s2 = 2f64.sqrt();
        assert!(lo.inf() <= 2.0 - s2 && 2.0 - s2 <= lo.sup() && lo.wid() < 1e-14);
        assert!(hi.inf() <= 2.0 + s2 && 2.0 + s2 <= hi.sup() && hi.wid() < 1e-14);
        assert!(!prove_lambda_min_above(&a, 2.0 - s2 + 1e-12));
    }
}
