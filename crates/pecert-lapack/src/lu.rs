//! LU factorization with partial pivoting and solve: gesv (generic body; see `exports`).

use crate::*;

pub(crate) unsafe fn gesv<T: Real>(
    n: *const c_int,
    nrhs: *const c_int,
    a: *mut T,
    lda: *const c_int,
    ipiv: *mut c_int,
    b: *mut T,
    ldb: *const c_int,
) -> Result<i32, i32> {
    let n = rd_int(n, 1)?;
    if n < 0 {
        return Err(1);
    }
    let nrhs = rd_int(nrhs, 2)?;
    if nrhs < 0 {
        return Err(2);
    }
    let lda = rd_int(lda, 4)?;
    if lda < max1(n) {
        return Err(4);
    }
    let ldb = rd_int(ldb, 7)?;
    if ldb < max1(n) {
        return Err(7);
    }
    let (n, nrhs, lda, ldb) = (n as usize, nrhs as usize, lda as usize, ldb as usize);
    if n == 0 {
        return Ok(0);
    }
    let a = slice_mut(a, mat_len(n, n, lda), 3)?;
    let ipiv = slice_mut(ipiv, n, 5)?;
    let b = slice_mut(b, mat_len(n, nrhs, ldb), 6)?;

    // getrf: right-looking elimination with partial pivoting (as dgetf2).
    let mut info = 0i32;
    for j in 0..n {
        // pivot: first index of the largest |a(i,j)|, i ≥ j (as idamax)
        let mut p = j;
        let mut amax = a[j + j * lda].fabs();
        for i in j + 1..n {
            let v = a[i + j * lda].fabs();
            if v > amax {
                amax = v;
                p = i;
            }
        }
        ipiv[j] = p as c_int + 1;
        let pivot = a[p + j * lda];
        if pivot != T::ZERO {
            if p != j {
                for col in 0..n {
                    a.swap(j + col * lda, p + col * lda);
                }
            }
            let r = T::ONE / pivot;
            for i in j + 1..n {
                a[i + j * lda] *= r;
            }
        } else if info == 0 {
            info = j as i32 + 1;
        }
        // trailing update A22 ← A22 − l uᵀ
        for col in j + 1..n {
            let ujc = a[j + col * lda];
            if ujc != T::ZERO {
                for i in j + 1..n {
                    let lij = a[i + j * lda];
                    a[i + col * lda] -= lij * ujc;
                }
            }
        }
    }
    if info != 0 {
        // U is exactly singular: as LAPACK, the factors are returned and B is left untouched.
        return Ok(info);
    }

    // getrs: apply the interchanges to B, then L (unit lower) and U solves.
    for col in 0..nrhs {
        let x = &mut b[col * ldb..col * ldb + n];
        for j in 0..n {
            let p = ipiv[j] as usize - 1;
            if p != j {
                x.swap(j, p);
            }
        }
        for j in 0..n {
            let xj = x[j];
            if xj != T::ZERO {
                for i in j + 1..n {
                    x[i] -= a[i + j * lda] * xj;
                }
            }
        }
        for j in (0..n).rev() {
            x[j] /= a[j + j * lda];
            let xj = x[j];
            if xj != T::ZERO {
                for i in 0..j {
                    x[i] -= a[i + j * lda] * xj;
                }
            }
        }
    }
    Ok(0)
}
