//! Cholesky factorization and solve: potrf, potrs (generic bodies; see `exports`).

use crate::*;

pub(crate) unsafe fn potrf<T: Real>(
    uplo: *const c_char,
    n: *const c_int,
    a: *mut T,
    lda: *const c_int,
) -> Result<i32, i32> {
    let uplo = rd_uplo(uplo, 1)?;
    let n = rd_int(n, 2)?;
    if n < 0 {
        return Err(2);
    }
    let lda = rd_int(lda, 4)?;
    if lda < max1(n) {
        return Err(4);
    }
    let (n, lda) = (n as usize, lda as usize);
    if n == 0 {
        return Ok(0);
    }
    let a = slice_mut(a, mat_len(n, n, lda), 3)?;
    match uplo {
        Uplo::Lower => {
            // Left-looking: column j of L from the columns to its left (contiguous accesses).
            for j in 0..n {
                for k in 0..j {
                    let ljk = a[j + k * lda];
                    if ljk != T::ZERO {
                        for i in j..n {
                            let lik = a[i + k * lda];
                            a[i + j * lda] -= lik * ljk;
                        }
                    }
                }
                let ajj = a[j + j * lda];
                if ajj <= T::ZERO || ajj.is_nan_() {
                    // As LAPACK: leave the non-positive pivot in A(j,j), INFO = j (1-based).
                    return Ok(j as i32 + 1);
                }
                let ljj = ajj.fsqrt();
                a[j + j * lda] = ljj;
                let r = T::ONE / ljj;
                for i in j + 1..n {
                    a[i + j * lda] *= r;
                }
            }
        }
        Uplo::Upper => {
            // A = UᵀU; row j of U from dot products of columns of U (contiguous accesses).
            for j in 0..n {
                let mut ajj = a[j + j * lda];
                for k in 0..j {
                    let ukj = a[k + j * lda];
                    ajj -= ukj * ukj;
                }
                if ajj <= T::ZERO || ajj.is_nan_() {
                    a[j + j * lda] = ajj;
                    return Ok(j as i32 + 1);
                }
                let ujj = ajj.fsqrt();
                a[j + j * lda] = ujj;
                let r = T::ONE / ujj;
                for i in j + 1..n {
                    let mut s = a[j + i * lda];
                    for k in 0..j {
                        s -= a[k + j * lda] * a[k + i * lda];
                    }
                    a[j + i * lda] = s * r;
                }
            }
        }
    }
    Ok(0)
}

pub(crate) unsafe fn potrs<T: Real>(
    uplo: *const c_char,
    n: *const c_int,
    nrhs: *const c_int,
    a: *const T,
    lda: *const c_int,
    b: *mut T,
    ldb: *const c_int,
) -> Result<i32, i32> {
    let uplo = rd_uplo(uplo, 1)?;
    let n = rd_int(n, 2)?;
    if n < 0 {
        return Err(2);
    }
    let nrhs = rd_int(nrhs, 3)?;
    if nrhs < 0 {
        return Err(3);
    }
    let lda = rd_int(lda, 5)?;
    if lda < max1(n) {
        return Err(5);
    }
    let ldb = rd_int(ldb, 8)?;
    if ldb < max1(n) {
        return Err(8);
    }
    let (n, nrhs, lda, ldb) = (n as usize, nrhs as usize, lda as usize, ldb as usize);
    if n == 0 || nrhs == 0 {
        return Ok(0);
    }
    let a = slice(a, mat_len(n, n, lda), 4)?;
    let b = slice_mut(b, mat_len(n, nrhs, ldb), 6)?;
    for col in 0..nrhs {
        let x = &mut b[col * ldb..col * ldb + n];
        match uplo {
            Uplo::Lower => {
                // L y = b (column-oriented forward substitution)
                for j in 0..n {
                    x[j] /= a[j + j * lda];
                    let xj = x[j];
                    for i in j + 1..n {
                        x[i] -= a[i + j * lda] * xj;
                    }
                }
                // Lᵀ x = y (dot products with columns of L)
                for i in (0..n).rev() {
                    let mut s = x[i];
                    for k in i + 1..n {
                        s -= a[k + i * lda] * x[k];
                    }
                    x[i] = s / a[i + i * lda];
                }
            }
            Uplo::Upper => {
                // Uᵀ y = b (dot products with columns of U)
                for i in 0..n {
                    let mut s = x[i];
                    for k in 0..i {
                        s -= a[k + i * lda] * x[k];
                    }
                    x[i] = s / a[i + i * lda];
                }
                // U x = y (column-oriented back substitution)
                for j in (0..n).rev() {
                    x[j] /= a[j + j * lda];
                    let xj = x[j];
                    for k in 0..j {
                        x[k] -= a[k + j * lda] * xj;
                    }
                }
            }
        }
    }
    Ok(0)
}
