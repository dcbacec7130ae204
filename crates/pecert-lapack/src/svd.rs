//! Singular value decompositions: gesvd, gesdd (generic bodies; see `exports`).
//!
//! Both use one-sided (Hestenes) Jacobi, so `gesdd` is not a divide-and-conquer algorithm
//! here, only its interface.  Singular values come out non-negative and in descending
//! order, as LAPACK returns them.  (nalgebra 0.33's own SVD and symmetric eigensolver were
//! tried first and rejected: with vectors requested they return wrong singular values /
//! eigenpairs for some rank-deficient or repeated-eigenvalue inputs.)

use crate::eig::{jacobi_t, two_columns, MAX_SWEEPS};
use crate::*;
use nalgebra::DMatrix;

/// Thin SVD `A = U diag(s) Vᵀ`, `s` descending, `U` m×k, `Vᵀ` k×n (k = min(m, n)).
struct ThinSvd<T: Real> {
    s: Vec<T>,
    u: Option<DMatrix<T>>,
    vt: Option<DMatrix<T>>,
}

/// One-sided (Hestenes) Jacobi on the columns of the column-major `rows × cols` matrix `g`
/// (rows ≥ cols): rotates pairs of columns until every pair is orthogonal to within
/// `rows · ε` (relative to the two column norms, LAPACK dgesvj's tolerance).  If `v`
/// (cols × cols, column-major) is given, the same rotations are applied to its columns, so
/// starting from the identity it ends as the orthogonal V with `G_in V = G_out`.
/// Returns false if [`MAX_SWEEPS`] sweeps did not suffice.
fn hestenes<T: Real>(g: &mut [T], rows: usize, cols: usize, mut v: Option<&mut [T]>) -> bool {
    let tol = T::EPSILON * <T as Real>::from_usize(rows.max(1));
    for _sweep in 0..MAX_SWEEPS {
        let mut rotated = false;
        for p in 0..cols.saturating_sub(1) {
            for q in p + 1..cols {
                let (gp, gq) = two_columns(g, rows, p, q);
                let (mut alpha, mut beta, mut gamma) = (T::ZERO, T::ZERO, T::ZERO);
                for k in 0..rows {
                    alpha += gp[k] * gp[k];
                    beta += gq[k] * gq[k];
                    gamma += gp[k] * gq[k];
                }
                if gamma == T::ZERO || alpha == T::ZERO || beta == T::ZERO {
                    continue;
                }
                if gamma.fabs() <= tol * alpha.fsqrt() * beta.fsqrt() {
                    continue;
                }
                rotated = true;
                let t = jacobi_t((beta - alpha) / (gamma + gamma));
                let c = T::ONE / (t * t + T::ONE).fsqrt();
                let s = t * c;
                for k in 0..rows {
                    let x = gp[k];
                    let y = gq[k];
                    gp[k] = c * x - s * y;
                    gq[k] = s * x + c * y;
                }
                if let Some(v) = v.as_deref_mut() {
                    let (vp, vq) = two_columns(v, cols, p, q);
                    for k in 0..cols {
                        let x = vp[k];
                        let y = vq[k];
                        vp[k] = c * x - s * y;
                        vq[k] = s * x + c * y;
                    }
                }
            }
        }
        if !rotated {
            return true;
        }
    }
    false
}

/// The SVD by one-sided Jacobi on A (if m ≥ n) or Aᵀ (if m < n), after scaling by a power
/// of two to largest magnitude in [1/2, 1).  The singular values are the final column norms;
/// the left vectors of the Jacobi matrix are its normalized columns (a column whose squared
/// norm could have underflowed is treated as zero and replaced by an orthonormal completion),
/// the right vectors the accumulated rotations.  `None` if Jacobi did not converge.
fn thin_svd<T: Real>(a: DMatrix<T>, want_u: bool, want_vt: bool) -> Option<ThinSvd<T>> {
    let (m, n) = a.shape();
    let k = m.min(n);
    let tall = m >= n;
    let rows = m.max(n);
    let mut g: Vec<T> = if tall {
        a.as_slice().to_vec()
    } else {
        a.transpose().as_slice().to_vec()
    };
    let amax = g
        .iter()
        .fold(T::ZERO, |mx, &x| if x.fabs() > mx { x.fabs() } else { mx });
    let scale = if amax > T::ZERO {
        T::pow2_scale(amax)
    } else {
        T::ONE
    };
    g.iter_mut().for_each(|x| *x *= scale);
    // G's left vectors are A's U if tall, A's V otherwise; G's right vectors the other way.
    let need_left = if tall { want_u } else { want_vt };
    let need_right = if tall { want_vt } else { want_u };
    let mut w = if need_right {
        DMatrix::<T>::identity(k, k)
    } else {
        DMatrix::<T>::zeros(0, 0)
    };
    let wslice = if need_right {
        Some(w.as_mut_slice())
    } else {
        None
    };
    if !hestenes(&mut g, rows, k, wslice) {
        return None;
    }
    let norms: Vec<T> = (0..k)
        .map(|c| {
            let col = &g[c * rows..(c + 1) * rows];
            col.iter().fold(T::ZERO, |acc, &x| acc + x * x).fsqrt()
        })
        .collect();
    let mut order: Vec<usize> = (0..k).collect();
    order.sort_by(|&i, &j| {
        norms[j]
            .partial_cmp(&norms[i])
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let s: Vec<T> = order.iter().map(|&i| norms[i] / scale).collect();
    let left = if need_left {
        // normalized columns for the reliable ones (a prefix, the norms being sorted)
        let floor = (T::MIN_POSITIVE / T::EPSILON).fsqrt();
        let kk = order.iter().take_while(|&&i| norms[i] > floor).count();
        let mut q = DMatrix::<T>::zeros(rows, kk);
        for (c, &i) in order.iter().take(kk).enumerate() {
            let r = T::ONE / norms[i];
            for row in 0..rows {
                q[(row, c)] = g[row + i * rows] * r;
            }
        }
        Some(if kk < k {
            complete_basis(&q).columns(0, k).into_owned()
        } else {
            q
        })
    } else {
        None
    };
    let right = if need_right {
        Some(DMatrix::from_fn(k, k, |r, c| w[(r, order[c])]))
    } else {
        None
    };
    let (u, vt) = if tall {
        (left, right.map(|v| v.transpose()))
    } else {
        (right, left.map(|v| v.transpose()))
    };
    Some(ThinSvd { s, u, vt })
}

/// Extends the orthonormal columns of `q` (m×k) to an m×m orthogonal matrix whose first k
/// columns are `q`: pivoted Gram–Schmidt on the columns of the projector `I − Q Qᵀ`, each new
/// vector re-orthogonalized once against all previous ones.
fn complete_basis<T: Real>(q: &DMatrix<T>) -> DMatrix<T> {
    let (m, k) = q.shape();
    let mut out = DMatrix::<T>::zeros(m, m);
    out.columns_mut(0, k).copy_from(q);
    if k == m {
        return out;
    }
    // residual candidates r_j = (I − Q Qᵀ) e_j
    let mut r = DMatrix::<T>::identity(m, m) - q * q.transpose();
    let mut used = vec![false; m];
    for c in k..m {
        // the candidate of largest norm (Σ_j |r_j|² = m − c, so the largest is ≥ 1/√m)
        let mut best = usize::MAX;
        let mut best_norm = -T::ONE;
        for j in 0..m {
            if !used[j] {
                let nrm = r.column(j).norm_squared();
                if nrm > best_norm {
                    best_norm = nrm;
                    best = j;
                }
            }
        }
        used[best] = true;
        let mut v = r.column(best).into_owned();
        for p in 0..c {
            let b = out.column(p);
            let d = b.dot(&v);
            v.axpy(-d, &b, T::ONE);
        }
        let nrm = v.norm();
        v /= nrm;
        out.column_mut(c).copy_from(&v);
        // remove the new direction from the remaining candidates
        for j in 0..m {
            if !used[j] {
                let d = v.dot(&r.column(j));
                let mut col = r.column_mut(j);
                col.axpy(-d, &v, T::ONE);
            }
        }
    }
    out
}

/// Writes `src` (rows × cols) into the column-major `dst` with leading dimension `ld`.
fn write_mat<T: Real>(dst: &mut [T], ld: usize, src: &DMatrix<T>) {
    for c in 0..src.ncols() {
        for r in 0..src.nrows() {
            dst[r + c * ld] = src[(r, c)];
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Job {
    /// all columns/rows (full U or Vᵀ)
    All,
    /// the min(m, n) leading columns/rows
    Some,
    /// overwrite A with the min(m, n) leading columns/rows
    Over,
    /// none
    No,
}

unsafe fn rd_job(p: *const c_char) -> Option<Job> {
    match rd_char(p) {
        b'A' => Some(Job::All),
        b'S' => Some(Job::Some),
        b'O' => Some(Job::Over),
        b'N' => Some(Job::No),
        _ => None,
    }
}

/// Copies the m×n input out of LAPACK storage.
fn read_a<T: Real>(a: &[T], m: usize, n: usize, lda: usize) -> DMatrix<T> {
    DMatrix::from_fn(m, n, |r, c| a[r + c * lda])
}

fn clamp_i32(x: i64) -> usize {
    x.clamp(1, i32::MAX as i64) as usize
}

pub(crate) unsafe fn gesvd<T: Real>(
    jobu: *const c_char,
    jobvt: *const c_char,
    m: *const c_int,
    n: *const c_int,
    a: *mut T,
    lda: *const c_int,
    s: *mut T,
    u: *mut T,
    ldu: *const c_int,
    vt: *mut T,
    ldvt: *const c_int,
    work: *mut T,
    lwork: *const c_int,
) -> Result<i32, i32> {
    let ju = rd_job(jobu).ok_or(1)?;
    let jv = rd_job(jobvt).ok_or(2)?;
    if ju == Job::Over && jv == Job::Over {
        return Err(2);
    }
    let m = rd_int(m, 3)?;
    if m < 0 {
        return Err(3);
    }
    let n = rd_int(n, 4)?;
    if n < 0 {
        return Err(4);
    }
    let mn = m.min(n);
    let lda = rd_int(lda, 6)?;
    if lda < max1(m) {
        return Err(6);
    }
    let ldu = rd_int(ldu, 9)?;
    if ldu < 1 || (matches!(ju, Job::All | Job::Some) && ldu < m) {
        return Err(9);
    }
    let ldvt = rd_int(ldvt, 11)?;
    if ldvt < 1 || (jv == Job::All && ldvt < n) || (jv == Job::Some && ldvt < mn) {
        return Err(11);
    }
    // documented minimum: LWORK ≥ max(1, 3 min(m,n) + max(m,n), 5 min(m,n))
    let minwrk = if mn == 0 {
        1
    } else {
        clamp_i32((3 * mn + m.max(n)).max(5 * mn))
    };
    let lwork = rd_int(lwork, 13)?;
    let lquery = lwork == -1;
    if lwork < minwrk as i64 && !lquery {
        return Err(13);
    }
    let work = slice_mut(work, 1, 12)?;
    work[0] = T::from_lwork(minwrk);
    if lquery || mn == 0 {
        return Ok(0);
    }
    let (m, n, k) = (m as usize, n as usize, mn as usize);
    let (lda, ldu, ldvt) = (lda as usize, ldu as usize, ldvt as usize);
    let a = slice_mut(a, mat_len(m, n, lda), 5)?;
    let s = slice_mut(s, k, 7)?;
    let amat = read_a(a, m, n, lda);
    if !amat.iter().all(|x| x.finite()) {
        // no meaningful SVD: report non-convergence of all k − 1 superdiagonals
        s.fill(T::NAN);
        return Ok((k as i32 - 1).max(1));
    }
    let Some(svd) = thin_svd(amat, ju != Job::No, jv != Job::No) else {
        return Ok((k as i32 - 1).max(1));
    };
    s.copy_from_slice(&svd.s);
    if let Some(ut) = &svd.u {
        match ju {
            Job::All => {
                let uf = complete_basis(ut);
                write_mat(slice_mut(u, mat_len(m, m, ldu), 8)?, ldu, &uf);
            }
            Job::Some => write_mat(slice_mut(u, mat_len(m, k, ldu), 8)?, ldu, ut),
            Job::Over => write_mat(a, lda, ut),
            Job::No => {}
        }
    }
    if let Some(vtt) = &svd.vt {
        match jv {
            Job::All => {
                let vf = complete_basis(&vtt.transpose()).transpose();
                write_mat(slice_mut(vt, mat_len(n, n, ldvt), 10)?, ldvt, &vf);
            }
            Job::Some => write_mat(slice_mut(vt, mat_len(k, n, ldvt), 10)?, ldvt, vtt),
            Job::Over => write_mat(a, lda, vtt),
            Job::No => {}
        }
    }
    Ok(0)
}

pub(crate) unsafe fn gesdd<T: Real>(
    jobz: *const c_char,
    m: *const c_int,
    n: *const c_int,
    a: *mut T,
    lda: *const c_int,
    s: *mut T,
    u: *mut T,
    ldu: *const c_int,
    vt: *mut T,
    ldvt: *const c_int,
    work: *mut T,
    lwork: *const c_int,
    _iwork: *mut c_int,
) -> Result<i32, i32> {
    let jz = rd_job(jobz).ok_or(1)?;
    let m = rd_int(m, 2)?;
    if m < 0 {
        return Err(2);
    }
    let n = rd_int(n, 3)?;
    if n < 0 {
        return Err(3);
    }
    let (mn, mx) = (m.min(n), m.max(n));
    let lda = rd_int(lda, 5)?;
    if lda < max1(m) {
        return Err(5);
    }
    let ldu = rd_int(ldu, 8)?;
    let need_u_rows = matches!(jz, Job::All | Job::Some) || (jz == Job::Over && m < n);
    if ldu < 1 || (need_u_rows && ldu < m) {
        return Err(8);
    }
    let ldvt = rd_int(ldvt, 10)?;
    if ldvt < 1
        || (jz == Job::All && ldvt < n)
        || (jz == Job::Some && ldvt < mn)
        || (jz == Job::Over && m >= n && ldvt < n)
    {
        return Err(10);
    }
    // documented minimum LWORK for each JOBZ (LAPACK ≥ 3.7)
    let minwrk = if mn == 0 {
        1
    } else {
        clamp_i32(match jz {
            Job::No => 3 * mn + mx.max(7 * mn),
            Job::Over => 3 * mn + mx.max(5 * mn * mn + 4 * mn),
            Job::Some => 4 * mn * mn + 7 * mn,
            Job::All => 4 * mn * mn + 6 * mn + mx,
        })
    };
    let lwork = rd_int(lwork, 12)?;
    let lquery = lwork == -1;
    if lwork < minwrk as i64 && !lquery {
        return Err(12);
    }
    let work = slice_mut(work, 1, 11)?;
    work[0] = T::from_lwork(minwrk);
    if lquery || mn == 0 {
        return Ok(0);
    }
    let (m, n, k) = (m as usize, n as usize, mn as usize);
    let (lda, ldu, ldvt) = (lda as usize, ldu as usize, ldvt as usize);
    let a = slice_mut(a, mat_len(m, n, lda), 4)?;
    let s = slice_mut(s, k, 6)?;
    let amat = read_a(a, m, n, lda);
    if amat.iter().any(|x| x.is_nan_()) {
        // LAPACK ≥ 3.7: INFO = -4 for a NaN entry, without an XERBLA report.
        return Ok(-4);
    }
    if !amat.iter().all(|x| x.finite()) {
        s.fill(T::NAN);
        return Ok(1);
    }
    let want = jz != Job::No;
    let Some(svd) = thin_svd(amat, want, want) else {
        return Ok(1);
    };
    s.copy_from_slice(&svd.s);
    if let (Some(ut), Some(vtt)) = (&svd.u, &svd.vt) {
        match jz {
            Job::All => {
                let uf = complete_basis(ut);
                let vf = complete_basis(&vtt.transpose()).transpose();
                write_mat(slice_mut(u, mat_len(m, m, ldu), 7)?, ldu, &uf);
                write_mat(slice_mut(vt, mat_len(n, n, ldvt), 9)?, ldvt, &vf);
            }
            Job::Some => {
                write_mat(slice_mut(u, mat_len(m, k, ldu), 7)?, ldu, ut);
                write_mat(slice_mut(vt, mat_len(k, n, ldvt), 9)?, ldvt, vtt);
            }
            Job::Over if m >= n => {
                // U (m×n) overwrites A; Vᵀ (n×n, already square) goes to VT
                write_mat(a, lda, ut);
                write_mat(slice_mut(vt, mat_len(n, n, ldvt), 9)?, ldvt, vtt);
            }
            Job::Over => {
                // U (m×m, already square) goes to U; Vᵀ (m×n) overwrites A
                write_mat(slice_mut(u, mat_len(m, m, ldu), 7)?, ldu, ut);
                write_mat(a, lda, vtt);
            }
            Job::No => {}
        }
    }
    Ok(0)
}
