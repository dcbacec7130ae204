//! Symmetric eigendecomposition: syevr (generic body; see `exports`).

use crate::*;

/// Sweep cap for the Jacobi iterations (quadratic convergence: ~5–12 sweeps are typical).
pub(crate) const MAX_SWEEPS: usize = 100;

/// The Jacobi rotation `t = tan φ` that annihilates the off-diagonal entry of a 2×2 problem
/// with `θ = cot 2φ`, as in Rutishauser's formulation: `t = sgn θ / (|θ| + √(θ² + 1))`,
/// computed as `1/(2θ)` when θ² would lose all digits (or overflow).
#[inline]
pub(crate) fn jacobi_t<T: Real>(theta: T) -> T {
    let at = theta.fabs();
    let t = if at * T::EPSILON > T::ONE {
        T::ONE / (at + at)
    } else {
        T::ONE / (at + (at * at + T::ONE).fsqrt())
    };
    if theta < T::ZERO {
        -t
    } else {
        t
    }
}

/// All eigenvalues (ascending) and, if `vectors`, orthonormal eigenvectors (columns of the
/// n×n column-major result) of the full symmetric n×n column-major matrix `a`, by the cyclic
/// two-sided Jacobi method.  `None` if it did not converge in [`MAX_SWEEPS`] sweeps.
///
/// The matrix is first scaled by a power of two to largest magnitude in [1/2, 1).  A pair
/// (p, q) is rotated unless `|a_pq| ≤ ε √|a_pp| √|a_qq|` (the relative criterion of Demmel and
/// Veselić) or `|a_pq| ≤ ε²` (far below the normwise backward error, so that noise at the
/// underflow end cannot keep the sweeps going); the iteration stops after a sweep with no
/// rotation.  Every rotation is orthogonal, so the eigenvectors are orthonormal to working
/// precision and the eigenvalues carry a normwise backward error of a small multiple of ε‖A‖.
pub(crate) fn sym_eigen<T: Real>(
    mut a: Vec<T>,
    n: usize,
    vectors: bool,
) -> Option<(Vec<T>, Vec<T>)> {
    debug_assert_eq!(a.len(), n * n);
    let amax = a
        .iter()
        .fold(T::ZERO, |m, &x| if x.fabs() > m { x.fabs() } else { m });
    let mut v = if vectors {
        let mut v = vec![T::ZERO; n * n];
        for i in 0..n {
            v[i + i * n] = T::ONE;
        }
        v
    } else {
        Vec::new()
    };
    let scale = if amax > T::ZERO {
        T::pow2_scale(amax)
    } else {
        T::ONE
    };
    if scale != T::ONE {
        a.iter_mut().for_each(|x| *x *= scale);
    }
    let tiny = T::EPSILON * T::EPSILON;
    let mut converged = n < 2;
    for _sweep in 0..MAX_SWEEPS {
        if converged {
            break;
        }
        let mut rotated = false;
        for p in 0..n - 1 {
            for q in p + 1..n {
                let apq = a[p + q * n];
                if apq == T::ZERO {
                    continue;
                }
                let app = a[p + p * n];
                let aqq = a[q + q * n];
                let mag = apq.fabs();
                if mag <= T::EPSILON * app.fabs().fsqrt() * aqq.fabs().fsqrt() || mag <= tiny {
                    continue;
                }
                rotated = true;
                let theta = (aqq - app) / (apq + apq);
                let t = jacobi_t(theta);
                let c = T::ONE / (t * t + T::ONE).fsqrt();
                let s = t * c;
                for k in 0..n {
                    if k != p && k != q {
                        let akp = a[k + p * n];
                        let akq = a[k + q * n];
                        let np = c * akp - s * akq;
                        let nq = s * akp + c * akq;
                        a[k + p * n] = np;
                        a[k + q * n] = nq;
                        a[p + k * n] = np;
                        a[q + k * n] = nq;
                    }
                }
                a[p + p * n] = app - t * apq;
                a[q + q * n] = aqq + t * apq;
                a[p + q * n] = T::ZERO;
                a[q + p * n] = T::ZERO;
                if vectors {
                    let (vp, vq) = two_columns(&mut v, n, p, q);
                    for k in 0..n {
                        let x = vp[k];
                        let y = vq[k];
                        vp[k] = c * x - s * y;
                        vq[k] = s * x + c * y;
                    }
                }
            }
        }
        converged = !rotated;
    }
    if !converged {
        return None;
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| {
        a[i + i * n]
            .partial_cmp(&a[j + j * n])
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let w = order.iter().map(|&i| a[i + i * n] / scale).collect();
    let z = if vectors {
        let mut z = vec![T::ZERO; n * n];
        for (c, &i) in order.iter().enumerate() {
            z[c * n..(c + 1) * n].copy_from_slice(&v[i * n..(i + 1) * n]);
        }
        z
    } else {
        Vec::new()
    };
    Some((w, z))
}

/// Mutable views of columns p < q of a column-major matrix with `rows` rows (ld = rows).
#[inline]
pub(crate) fn two_columns<T>(m: &mut [T], rows: usize, p: usize, q: usize) -> (&mut [T], &mut [T]) {
    debug_assert!(p < q);
    let (left, right) = m.split_at_mut(q * rows);
    (&mut left[p * rows..(p + 1) * rows], &mut right[..rows])
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Range {
    All,
    Values,
    Indices,
}

pub(crate) unsafe fn syevr<T: Real>(
    jobz: *const c_char,
    range: *const c_char,
    uplo: *const c_char,
    n: *const c_int,
    a: *mut T,
    lda: *const c_int,
    vl: *const T,
    vu: *const T,
    il: *const c_int,
    iu: *const c_int,
    _abstol: *const T,
    m: *mut c_int,
    w: *mut T,
    z: *mut T,
    ldz: *const c_int,
    isuppz: *mut c_int,
    work: *mut T,
    lwork: *const c_int,
    iwork: *mut c_int,
    liwork: *const c_int,
) -> Result<i32, i32> {
    // Argument checks in dsyevr's order.
    let wantz = match rd_char(jobz) {
        b'V' => true,
        b'N' => false,
        _ => return Err(1),
    };
    let range = match rd_char(range) {
        b'A' => Range::All,
        b'V' => Range::Values,
        b'I' => Range::Indices,
        _ => return Err(2),
    };
    let uplo = rd_uplo(uplo, 3)?;
    let n = rd_int(n, 4)?;
    if n < 0 {
        return Err(4);
    }
    let lda = rd_int(lda, 6)?;
    if lda < max1(n) {
        return Err(6);
    }
    let (mut vlv, mut vuv) = (T::ZERO, T::ZERO);
    let (mut ilv, mut iuv) = (0i64, 0i64);
    match range {
        Range::Values => {
            vlv = rd(vl, 7)?;
            vuv = rd(vu, 8)?;
            if n > 0 && vuv.partial_cmp(&vlv) != Some(std::cmp::Ordering::Greater) {
                return Err(8);
            }
        }
        Range::Indices => {
            ilv = rd_int(il, 9)?;
            iuv = rd_int(iu, 10)?;
            if ilv < 1 || ilv > max1(n) {
                return Err(9);
            }
            if iuv < n.min(ilv) || iuv > n {
                return Err(10);
            }
        }
        Range::All => {}
    }
    let ldz = rd_int(ldz, 15)?;
    if ldz < 1 || (wantz && ldz < n) {
        return Err(15);
    }
    let lwork = rd_int(lwork, 18)?;
    let liwork = rd_int(liwork, 20)?;
    let lquery = lwork == -1 || liwork == -1;
    let lwmin = (26 * n).max(1) as usize;
    let liwmin = (10 * n).max(1) as usize;
    if lwork < lwmin as i64 && !lquery {
        return Err(18);
    }
    if liwork < liwmin as i64 && !lquery {
        return Err(20);
    }
    let work = slice_mut(work, 1, 17)?;
    let iwork = slice_mut(iwork, 1, 19)?;
    work[0] = T::from_lwork(lwmin);
    iwork[0] = liwmin as c_int;
    if lquery {
        return Ok(0);
    }

    let n = n as usize;
    let lda = lda as usize;
    let ldz = ldz as usize;
    if m.is_null() {
        return Err(12);
    }
    *m = 0;
    if n == 0 {
        return Ok(0);
    }
    let a = slice_mut(a, mat_len(n, n, lda), 5)?;
    // Full symmetric matrix from the referenced triangle.
    let mut s = vec![T::ZERO; n * n];
    for j in 0..n {
        for i in 0..n {
            let (r, c) = match uplo {
                Uplo::Upper if i <= j => (i, j),
                Uplo::Upper => (j, i),
                Uplo::Lower if i >= j => (i, j),
                Uplo::Lower => (j, i),
            };
            s[i + j * n] = a[r + c * lda];
        }
    }
    let w_out = slice_mut(w, n, 13)?;
    if !s.iter().all(|x| x.finite()) {
        // LAPACK has no defined answer for non-finite input; report failure (INFO > 0).
        w_out.fill(T::NAN);
        return Ok(1);
    }
    let Some((vals, vecs)) = sym_eigen(s, n, wantz) else {
        return Ok(1);
    };

    // Selected eigenvalue indices (0-based, ascending).
    let sel: Vec<usize> = match range {
        Range::All => (0..n).collect(),
        Range::Indices => (ilv as usize - 1..iuv as usize).collect(),
        Range::Values => (0..n)
            .filter(|&i| vals[i] > vlv && vals[i] <= vuv)
            .collect(),
    };
    let mcount = sel.len();
    for (o, &i) in sel.iter().enumerate() {
        w_out[o] = vals[i];
    }
    if wantz && mcount > 0 {
        let zs = slice_mut(z, mat_len(n, mcount, ldz), 14)?;
        let sup = slice_mut(isuppz, 2 * mcount, 16)?;
        for (o, &i) in sel.iter().enumerate() {
            let col = &vecs[i * n..(i + 1) * n];
            zs[o * ldz..o * ldz + n].copy_from_slice(col);
            let first = (0..n).find(|&r| col[r] != T::ZERO).unwrap_or(0);
            let last = (0..n).rev().find(|&r| col[r] != T::ZERO).unwrap_or(0);
            sup[2 * o] = first as c_int + 1;
            sup[2 * o + 1] = last as c_int + 1;
        }
    }
    *m = mcount as c_int;
    Ok(0)
}
