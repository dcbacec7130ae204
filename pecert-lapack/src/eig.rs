//! Symmetric eigendecomposition: syevr (generic body; see `exports`).

use crate::*;
use nalgebra::DMatrix;

/// Iteration cap handed to nalgebra (it counts implicit QR sweeps over the whole matrix;
/// a few per eigenvalue are typical).  Zero would mean "no cap", which we never want.
pub(crate) fn max_iter(n: usize) -> usize {
    1000 + 100 * n
}

/// All eigenvalues (ascending) and, if `vectors`, the matching orthonormal eigenvectors
/// (columns) of the full symmetric matrix `s`.  `None` if nalgebra did not converge.
pub(crate) fn sym_eigen<T: Real>(s: DMatrix<T>) -> Option<(Vec<T>, DMatrix<T>)> {
    let n = s.nrows();
    let e = nalgebra::SymmetricEigen::try_new(s, T::EPSILON, max_iter(n))?;
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| {
        e.eigenvalues[i]
            .partial_cmp(&e.eigenvalues[j])
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let w = order.iter().map(|&i| e.eigenvalues[i]).collect();
    let z = DMatrix::from_fn(n, n, |r, c| e.eigenvectors[(r, order[c])]);
    Some((w, z))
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
            if n > 0 && !(vuv > vlv) {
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
    let s = DMatrix::from_fn(n, n, |i, j| {
        let (r, c) = match uplo {
            Uplo::Upper if i <= j => (i, j),
            Uplo::Upper => (j, i),
            Uplo::Lower if i >= j => (i, j),
            Uplo::Lower => (j, i),
        };
        a[r + c * lda]
    });
    let w_out = slice_mut(w, n, 13)?;
    if !s.iter().all(|x| x.finite()) {
        // LAPACK has no defined answer for non-finite input; report failure (INFO > 0).
        w_out.fill(T::ZERO / T::ZERO);
        return Ok(1);
    }
    let Some((vals, vecs)) = sym_eigen(s) else {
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
            let col = vecs.column(i);
            for r in 0..n {
                zs[r + o * ldz] = col[r];
            }
            let first = (0..n).find(|&r| col[r] != T::ZERO).unwrap_or(0);
            let last = (0..n).rev().find(|&r| col[r] != T::ZERO).unwrap_or(0);
            sup[2 * o] = first as c_int + 1;
            sup[2 * o + 1] = last as c_int + 1;
        }
    }
    *m = mcount as c_int;
    Ok(0)
}
