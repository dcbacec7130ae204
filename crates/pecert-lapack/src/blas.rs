//! Level-2/3 BLAS: gemm, gemv, symv, syrk, syr2k (generic bodies; see `exports` for the symbols).
//!
//! Argument checks follow the reference BLAS exactly (same order, same argument numbers).
//! Each body returns `Err(k)` for an illegal argument `k`, before touching any output.

use crate::*;

/// `C ← β C` over the `m × n` matrix (β = 0 writes exact zeros without reading C).
fn scale_mat<T: Real>(c: &mut [T], m: usize, n: usize, ldc: usize, beta: T) {
    for j in 0..n {
        let col = &mut c[j * ldc..j * ldc + m];
        if beta == T::ZERO {
            col.fill(T::ZERO);
        } else if beta != T::ONE {
            col.iter_mut().for_each(|x| *x *= beta);
        }
    }
}

/// `C ← β C` over one triangle of the `n × n` matrix.
fn scale_tri<T: Real>(c: &mut [T], n: usize, ldc: usize, uplo: Uplo, beta: T) {
    for j in 0..n {
        let (lo, hi) = match uplo {
            Uplo::Upper => (0, j + 1),
            Uplo::Lower => (j, n),
        };
        let col = &mut c[j * ldc + lo..j * ldc + hi];
        if beta == T::ZERO {
            col.fill(T::ZERO);
        } else if beta != T::ONE {
            col.iter_mut().for_each(|x| *x *= beta);
        }
    }
}

/// (row stride, column stride) of `op(X)` for a column-major X with leading dimension `ld`.
fn strides(trans: bool, ld: usize) -> (isize, isize) {
    if trans {
        (ld as isize, 1)
    } else {
        (1, ld as isize)
    }
}

pub(crate) unsafe fn gemm<T: Real>(
    transa: *const c_char,
    transb: *const c_char,
    m: *const c_int,
    n: *const c_int,
    k: *const c_int,
    alpha: *const T,
    a: *const T,
    lda: *const c_int,
    b: *const T,
    ldb: *const c_int,
    beta: *const T,
    c: *mut T,
    ldc: *const c_int,
) -> Result<(), i32> {
    let ta = rd_trans(transa, 1)?;
    let tb = rd_trans(transb, 2)?;
    let m = rd_int(m, 3)?;
    let n = rd_int(n, 4)?;
    let k = rd_int(k, 5)?;
    let lda = rd_int(lda, 8)?;
    let ldb = rd_int(ldb, 10)?;
    let ldc = rd_int(ldc, 13)?;
    let (nrowa, ncola) = if ta { (k, m) } else { (m, k) };
    let (nrowb, ncolb) = if tb { (n, k) } else { (k, n) };
    if m < 0 {
        return Err(3);
    }
    if n < 0 {
        return Err(4);
    }
    if k < 0 {
        return Err(5);
    }
    if lda < max1(nrowa) {
        return Err(8);
    }
    if ldb < max1(nrowb) {
        return Err(10);
    }
    if ldc < max1(m) {
        return Err(13);
    }
    let alpha = rd(alpha, 6)?;
    let beta = rd(beta, 11)?;
    let (m, n, k) = (m as usize, n as usize, k as usize);
    let (lda, ldb, ldc) = (lda as usize, ldb as usize, ldc as usize);
    if m == 0 || n == 0 || ((alpha == T::ZERO || k == 0) && beta == T::ONE) {
        return Ok(());
    }
    let a = slice(a, mat_len(nrowa as usize, ncola as usize, lda), 7)?;
    let b = slice(b, mat_len(nrowb as usize, ncolb as usize, ldb), 9)?;
    let c = slice_mut(c, mat_len(m, n, ldc), 12)?;
    if alpha == T::ZERO || k == 0 {
        scale_mat(c, m, n, ldc, beta);
        return Ok(());
    }
    let (rsa, csa) = strides(ta, lda);
    let (rsb, csb) = strides(tb, ldb);
    T::mm(
        m,
        k,
        n,
        alpha,
        a.as_ptr(),
        rsa,
        csa,
        b.as_ptr(),
        rsb,
        csb,
        beta,
        c.as_mut_ptr(),
        1,
        ldc as isize,
    );
    Ok(())
}

pub(crate) unsafe fn gemv<T: Real>(
    trans: *const c_char,
    m: *const c_int,
    n: *const c_int,
    alpha: *const T,
    a: *const T,
    lda: *const c_int,
    x: *const T,
    incx: *const c_int,
    beta: *const T,
    y: *mut T,
    incy: *const c_int,
) -> Result<(), i32> {
    let t = rd_trans(trans, 1)?;
    let m = rd_int(m, 2)?;
    let n = rd_int(n, 3)?;
    let lda = rd_int(lda, 6)?;
    let incx = rd_int(incx, 8)?;
    let incy = rd_int(incy, 11)?;
    if m < 0 {
        return Err(2);
    }
    if n < 0 {
        return Err(3);
    }
    if lda < max1(m) {
        return Err(6);
    }
    if incx == 0 {
        return Err(8);
    }
    if incy == 0 {
        return Err(11);
    }
    let alpha = rd(alpha, 4)?;
    let beta = rd(beta, 9)?;
    let (m, n, lda) = (m as usize, n as usize, lda as usize);
    if m == 0 || n == 0 || (alpha == T::ZERO && beta == T::ONE) {
        return Ok(());
    }
    let (lenx, leny) = if t { (m, n) } else { (n, m) };
    let y = slice_mut(y, vec_len(leny, incy), 10)?;
    // y ← β y
    for i in 0..leny {
        let yi = &mut y[vidx(i, leny, incy)];
        *yi = if beta == T::ZERO { T::ZERO } else { beta * *yi };
    }
    if alpha == T::ZERO {
        return Ok(());
    }
    let a = slice(a, mat_len(m, n, lda), 5)?;
    let x = slice(x, vec_len(lenx, incx), 7)?;
    if !t {
        // y ← y + α A x, column by column
        for j in 0..n {
            let temp = alpha * x[vidx(j, n, incx)];
            let col = &a[j * lda..j * lda + m];
            for (i, &aij) in col.iter().enumerate() {
                y[vidx(i, m, incy)] += temp * aij;
            }
        }
    } else {
        // y ← y + α Aᵀ x, one dot product per column
        for j in 0..n {
            let col = &a[j * lda..j * lda + m];
            let mut temp = T::ZERO;
            for (i, &aij) in col.iter().enumerate() {
                temp += aij * x[vidx(i, m, incx)];
            }
            y[vidx(j, n, incy)] += alpha * temp;
        }
    }
    Ok(())
}

pub(crate) unsafe fn symv<T: Real>(
    uplo: *const c_char,
    n: *const c_int,
    alpha: *const T,
    a: *const T,
    lda: *const c_int,
    x: *const T,
    incx: *const c_int,
    beta: *const T,
    y: *mut T,
    incy: *const c_int,
) -> Result<(), i32> {
    let uplo = rd_uplo(uplo, 1)?;
    let n = rd_int(n, 2)?;
    let lda = rd_int(lda, 5)?;
    let incx = rd_int(incx, 7)?;
    let incy = rd_int(incy, 10)?;
    if n < 0 {
        return Err(2);
    }
    if lda < max1(n) {
        return Err(5);
    }
    if incx == 0 {
        return Err(7);
    }
    if incy == 0 {
        return Err(10);
    }
    let alpha = rd(alpha, 3)?;
    let beta = rd(beta, 8)?;
    let (n, lda) = (n as usize, lda as usize);
    if n == 0 || (alpha == T::ZERO && beta == T::ONE) {
        return Ok(());
    }
    let y = slice_mut(y, vec_len(n, incy), 9)?;
    for i in 0..n {
        let yi = &mut y[vidx(i, n, incy)];
        *yi = if beta == T::ZERO { T::ZERO } else { beta * *yi };
    }
    if alpha == T::ZERO {
        return Ok(());
    }
    let a = slice(a, mat_len(n, n, lda), 4)?;
    let x = slice(x, vec_len(n, incx), 6)?;
    let xv = |i: usize| x[vidx(i, n, incx)];
    let yi = |i: usize| vidx(i, n, incy);
    match uplo {
        Uplo::Upper => {
            for j in 0..n {
                let temp1 = alpha * xv(j);
                let mut temp2 = T::ZERO;
                for i in 0..j {
                    let aij = a[i + j * lda];
                    y[yi(i)] += temp1 * aij;
                    temp2 += aij * xv(i);
                }
                y[yi(j)] += temp1 * a[j + j * lda] + alpha * temp2;
            }
        }
        Uplo::Lower => {
            for j in 0..n {
                let temp1 = alpha * xv(j);
                let mut temp2 = T::ZERO;
                y[yi(j)] += temp1 * a[j + j * lda];
                for i in j + 1..n {
                    let aij = a[i + j * lda];
                    y[yi(i)] += temp1 * aij;
                    temp2 += aij * xv(i);
                }
                y[yi(j)] += alpha * temp2;
            }
        }
    }
    Ok(())
}

pub(crate) unsafe fn syrk<T: Real>(
    uplo: *const c_char,
    trans: *const c_char,
    n: *const c_int,
    k: *const c_int,
    alpha: *const T,
    a: *const T,
    lda: *const c_int,
    beta: *const T,
    c: *mut T,
    ldc: *const c_int,
) -> Result<(), i32> {
    let uplo = rd_uplo(uplo, 1)?;
    let t = rd_trans(trans, 2)?;
    let n = rd_int(n, 3)?;
    let k = rd_int(k, 4)?;
    let lda = rd_int(lda, 7)?;
    let ldc = rd_int(ldc, 10)?;
    let (nrowa, ncola) = if t { (k, n) } else { (n, k) };
    if n < 0 {
        return Err(3);
    }
    if k < 0 {
        return Err(4);
    }
    if lda < max1(nrowa) {
        return Err(7);
    }
    if ldc < max1(n) {
        return Err(10);
    }
    let alpha = rd(alpha, 5)?;
    let beta = rd(beta, 8)?;
    let (n, k, lda, ldc) = (n as usize, k as usize, lda as usize, ldc as usize);
    if n == 0 || ((alpha == T::ZERO || k == 0) && beta == T::ONE) {
        return Ok(());
    }
    let c = slice_mut(c, mat_len(n, n, ldc), 9)?;
    if alpha == T::ZERO || k == 0 {
        scale_tri(c, n, ldc, uplo, beta);
        return Ok(());
    }
    let a = slice(a, mat_len(nrowa as usize, ncola as usize, lda), 6)?;
    // W = α op(A) op(A)ᵀ in full (n × n, column-major, ld = n), then merge one triangle.
    let mut w = vec![T::ZERO; n * n];
    let (rs, cs) = strides(t, lda);
    T::mm(
        n,
        k,
        n,
        alpha,
        a.as_ptr(),
        rs,
        cs,
        a.as_ptr(),
        cs,
        rs,
        T::ZERO,
        w.as_mut_ptr(),
        1,
        n as isize,
    );
    merge_tri(c, n, ldc, uplo, beta, |i, j| w[i + j * n]);
    Ok(())
}

/// `C(i,j) ← v(i,j) + β C(i,j)` on one triangle (β = 0: C is not read).
fn merge_tri<T: Real>(
    c: &mut [T],
    n: usize,
    ldc: usize,
    uplo: Uplo,
    beta: T,
    v: impl Fn(usize, usize) -> T,
) {
    for j in 0..n {
        let (lo, hi) = match uplo {
            Uplo::Upper => (0, j + 1),
            Uplo::Lower => (j, n),
        };
        for i in lo..hi {
            let cij = &mut c[i + j * ldc];
            *cij = if beta == T::ZERO {
                v(i, j)
            } else {
                v(i, j) + beta * *cij
            };
        }
    }
}

pub(crate) unsafe fn syr2k<T: Real>(
    uplo: *const c_char,
    trans: *const c_char,
    n: *const c_int,
    k: *const c_int,
    alpha: *const T,
    a: *const T,
    lda: *const c_int,
    b: *const T,
    ldb: *const c_int,
    beta: *const T,
    c: *mut T,
    ldc: *const c_int,
) -> Result<(), i32> {
    let uplo = rd_uplo(uplo, 1)?;
    let t = rd_trans(trans, 2)?;
    let n = rd_int(n, 3)?;
    let k = rd_int(k, 4)?;
    let lda = rd_int(lda, 7)?;
    let ldb = rd_int(ldb, 9)?;
    let ldc = rd_int(ldc, 12)?;
    let (nrowa, ncola) = if t { (k, n) } else { (n, k) };
    if n < 0 {
        return Err(3);
    }
    if k < 0 {
        return Err(4);
    }
    if lda < max1(nrowa) {
        return Err(7);
    }
    if ldb < max1(nrowa) {
        return Err(9);
    }
    if ldc < max1(n) {
        return Err(12);
    }
    let alpha = rd(alpha, 5)?;
    let beta = rd(beta, 10)?;
    let (n, k) = (n as usize, k as usize);
    let (lda, ldb, ldc) = (lda as usize, ldb as usize, ldc as usize);
    if n == 0 || ((alpha == T::ZERO || k == 0) && beta == T::ONE) {
        return Ok(());
    }
    let c = slice_mut(c, mat_len(n, n, ldc), 11)?;
    if alpha == T::ZERO || k == 0 {
        scale_tri(c, n, ldc, uplo, beta);
        return Ok(());
    }
    let a = slice(a, mat_len(nrowa as usize, ncola as usize, lda), 6)?;
    let b = slice(b, mat_len(nrowa as usize, ncola as usize, ldb), 8)?;
    // W = α op(A) op(B)ᵀ; then C ← W + Wᵀ + β C on the triangle.
    let mut w = vec![T::ZERO; n * n];
    let (rsa, csa) = strides(t, lda);
    let (rsb, csb) = strides(t, ldb);
    T::mm(
        n,
        k,
        n,
        alpha,
        a.as_ptr(),
        rsa,
        csa,
        b.as_ptr(),
        csb,
        rsb,
        T::ZERO,
        w.as_mut_ptr(),
        1,
        n as isize,
    );
    merge_tri(c, n, ldc, uplo, beta, |i, j| w[i + j * n] + w[j + i * n]);
    Ok(())
}
