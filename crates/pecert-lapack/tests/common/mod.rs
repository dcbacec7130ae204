//! Shared test helpers: safe wrappers over the exported symbols for both precisions, random
//! column-major matrices with padded leading dimensions, and conversions to nalgebra (in f64,
//! so the reference computations are independent of the precision under test).

#![allow(dead_code, clippy::too_many_arguments)]

use nalgebra::DMatrix;
use pecert_lapack as pl;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::os::raw::{c_char, c_int};

/// Value written into the padding rows (between `rows` and `ld`) and into triangles that must
/// not be touched; checked to be unchanged afterwards.
pub const SENTINEL: f64 = 777.25;

pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// The precision under test: `f64` (the `d…_` symbols) or `f32` (the `s…_` symbols).
pub trait Prec: Copy + PartialEq + std::fmt::Debug + Into<f64> + 'static {
    /// Relative tolerance for comparisons with the f64 reference.
    const TOL: f64;
    const NAME: &'static str;
    fn of(x: f64) -> Self;

    unsafe fn gemm_(
        ta: *const c_char,
        tb: *const c_char,
        m: *const c_int,
        n: *const c_int,
        k: *const c_int,
        alpha: *const Self,
        a: *const Self,
        lda: *const c_int,
        b: *const Self,
        ldb: *const c_int,
        beta: *const Self,
        c: *mut Self,
        ldc: *const c_int,
    );
    unsafe fn gemv_(
        t: *const c_char,
        m: *const c_int,
        n: *const c_int,
        alpha: *const Self,
        a: *const Self,
        lda: *const c_int,
        x: *const Self,
        incx: *const c_int,
        beta: *const Self,
        y: *mut Self,
        incy: *const c_int,
    );
    unsafe fn symv_(
        uplo: *const c_char,
        n: *const c_int,
        alpha: *const Self,
        a: *const Self,
        lda: *const c_int,
        x: *const Self,
        incx: *const c_int,
        beta: *const Self,
        y: *mut Self,
        incy: *const c_int,
    );
    unsafe fn syrk_(
        uplo: *const c_char,
        t: *const c_char,
        n: *const c_int,
        k: *const c_int,
        alpha: *const Self,
        a: *const Self,
        lda: *const c_int,
        beta: *const Self,
        c: *mut Self,
        ldc: *const c_int,
    );
    unsafe fn syr2k_(
        uplo: *const c_char,
        t: *const c_char,
        n: *const c_int,
        k: *const c_int,
        alpha: *const Self,
        a: *const Self,
        lda: *const c_int,
        b: *const Self,
        ldb: *const c_int,
        beta: *const Self,
        c: *mut Self,
        ldc: *const c_int,
    );
    unsafe fn potrf_(
        uplo: *const c_char,
        n: *const c_int,
        a: *mut Self,
        lda: *const c_int,
        info: *mut c_int,
    );
    unsafe fn potrs_(
        uplo: *const c_char,
        n: *const c_int,
        nrhs: *const c_int,
        a: *const Self,
        lda: *const c_int,
        b: *mut Self,
        ldb: *const c_int,
        info: *mut c_int,
    );
    unsafe fn gesv_(
        n: *const c_int,
        nrhs: *const c_int,
        a: *mut Self,
        lda: *const c_int,
        ipiv: *mut c_int,
        b: *mut Self,
        ldb: *const c_int,
        info: *mut c_int,
    );
    unsafe fn syevr_(
        jobz: *const c_char,
        range: *const c_char,
        uplo: *const c_char,
        n: *const c_int,
        a: *mut Self,
        lda: *const c_int,
        vl: *const Self,
        vu: *const Self,
        il: *const c_int,
        iu: *const c_int,
        abstol: *const Self,
        m: *mut c_int,
        w: *mut Self,
        z: *mut Self,
        ldz: *const c_int,
        isuppz: *mut c_int,
        work: *mut Self,
        lwork: *const c_int,
        iwork: *mut c_int,
        liwork: *const c_int,
        info: *mut c_int,
    );
    unsafe fn gesvd_(
        jobu: *const c_char,
        jobvt: *const c_char,
        m: *const c_int,
        n: *const c_int,
        a: *mut Self,
        lda: *const c_int,
        s: *mut Self,
        u: *mut Self,
        ldu: *const c_int,
        vt: *mut Self,
        ldvt: *const c_int,
        work: *mut Self,
        lwork: *const c_int,
        info: *mut c_int,
    );
    unsafe fn gesdd_(
        jobz: *const c_char,
        m: *const c_int,
        n: *const c_int,
        a: *mut Self,
        lda: *const c_int,
        s: *mut Self,
        u: *mut Self,
        ldu: *const c_int,
        vt: *mut Self,
        ldvt: *const c_int,
        work: *mut Self,
        lwork: *const c_int,
        iwork: *mut c_int,
        info: *mut c_int,
    );
}

macro_rules! impl_prec {
    ($t:ty, $tol:expr, $name:literal, $gemm:path, $gemv:path, $symv:path, $syrk:path,
     $syr2k:path, $potrf:path, $potrs:path, $gesv:path, $syevr:path, $gesvd:path,
     $gesdd:path) => {
        impl Prec for $t {
            const TOL: f64 = $tol;
            const NAME: &'static str = $name;
            fn of(x: f64) -> Self {
                x as $t
            }
            unsafe fn gemm_(
                ta: *const c_char,
                tb: *const c_char,
                m: *const c_int,
                n: *const c_int,
                k: *const c_int,
                alpha: *const Self,
                a: *const Self,
                lda: *const c_int,
                b: *const Self,
                ldb: *const c_int,
                beta: *const Self,
                c: *mut Self,
                ldc: *const c_int,
            ) {
                $gemm(ta, tb, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc)
            }
            unsafe fn gemv_(
                t: *const c_char,
                m: *const c_int,
                n: *const c_int,
                alpha: *const Self,
                a: *const Self,
                lda: *const c_int,
                x: *const Self,
                incx: *const c_int,
                beta: *const Self,
                y: *mut Self,
                incy: *const c_int,
            ) {
                $gemv(t, m, n, alpha, a, lda, x, incx, beta, y, incy)
            }
            unsafe fn symv_(
                uplo: *const c_char,
                n: *const c_int,
                alpha: *const Self,
                a: *const Self,
                lda: *const c_int,
                x: *const Self,
                incx: *const c_int,
                beta: *const Self,
                y: *mut Self,
                incy: *const c_int,
            ) {
                $symv(uplo, n, alpha, a, lda, x, incx, beta, y, incy)
            }
            unsafe fn syrk_(
                uplo: *const c_char,
                t: *const c_char,
                n: *const c_int,
                k: *const c_int,
                alpha: *const Self,
                a: *const Self,
                lda: *const c_int,
                beta: *const Self,
                c: *mut Self,
                ldc: *const c_int,
            ) {
                $syrk(uplo, t, n, k, alpha, a, lda, beta, c, ldc)
            }
            unsafe fn syr2k_(
                uplo: *const c_char,
                t: *const c_char,
                n: *const c_int,
                k: *const c_int,
                alpha: *const Self,
                a: *const Self,
                lda: *const c_int,
                b: *const Self,
                ldb: *const c_int,
                beta: *const Self,
                c: *mut Self,
                ldc: *const c_int,
            ) {
                $syr2k(uplo, t, n, k, alpha, a, lda, b, ldb, beta, c, ldc)
            }
            unsafe fn potrf_(
                uplo: *const c_char,
                n: *const c_int,
                a: *mut Self,
                lda: *const c_int,
                info: *mut c_int,
            ) {
                $potrf(uplo, n, a, lda, info)
            }
            unsafe fn potrs_(
                uplo: *const c_char,
                n: *const c_int,
                nrhs: *const c_int,
                a: *const Self,
                lda: *const c_int,
                b: *mut Self,
                ldb: *const c_int,
                info: *mut c_int,
            ) {
                $potrs(uplo, n, nrhs, a, lda, b, ldb, info)
            }
            unsafe fn gesv_(
                n: *const c_int,
                nrhs: *const c_int,
                a: *mut Self,
                lda: *const c_int,
                ipiv: *mut c_int,
                b: *mut Self,
                ldb: *const c_int,
                info: *mut c_int,
            ) {
                $gesv(n, nrhs, a, lda, ipiv, b, ldb, info)
            }
            unsafe fn syevr_(
                jobz: *const c_char,
                range: *const c_char,
                uplo: *const c_char,
                n: *const c_int,
                a: *mut Self,
                lda: *const c_int,
                vl: *const Self,
                vu: *const Self,
                il: *const c_int,
                iu: *const c_int,
                abstol: *const Self,
                m: *mut c_int,
                w: *mut Self,
                z: *mut Self,
                ldz: *const c_int,
                isuppz: *mut c_int,
                work: *mut Self,
                lwork: *const c_int,
                iwork: *mut c_int,
                liwork: *const c_int,
                info: *mut c_int,
            ) {
                $syevr(
                    jobz, range, uplo, n, a, lda, vl, vu, il, iu, abstol, m, w, z, ldz, isuppz,
                    work, lwork, iwork, liwork, info,
                )
            }
            unsafe fn gesvd_(
                jobu: *const c_char,
                jobvt: *const c_char,
                m: *const c_int,
                n: *const c_int,
                a: *mut Self,
                lda: *const c_int,
                s: *mut Self,
                u: *mut Self,
                ldu: *const c_int,
                vt: *mut Self,
                ldvt: *const c_int,
                work: *mut Self,
                lwork: *const c_int,
                info: *mut c_int,
            ) {
                $gesvd(
                    jobu, jobvt, m, n, a, lda, s, u, ldu, vt, ldvt, work, lwork, info,
                )
            }
            unsafe fn gesdd_(
                jobz: *const c_char,
                m: *const c_int,
                n: *const c_int,
                a: *mut Self,
                lda: *const c_int,
                s: *mut Self,
                u: *mut Self,
                ldu: *const c_int,
                vt: *mut Self,
                ldvt: *const c_int,
                work: *mut Self,
                lwork: *const c_int,
                iwork: *mut c_int,
                info: *mut c_int,
            ) {
                $gesdd(
                    jobz, m, n, a, lda, s, u, ldu, vt, ldvt, work, lwork, iwork, info,
                )
            }
        }
    };
}

impl_prec!(
    f64,
    1e-12,
    "f64",
    pl::dgemm_,
    pl::dgemv_,
    pl::dsymv_,
    pl::dsyrk_,
    pl::dsyr2k_,
    pl::dpotrf_,
    pl::dpotrs_,
    pl::dgesv_,
    pl::dsyevr_,
    pl::dgesvd_,
    pl::dgesdd_
);
impl_prec!(
    f32,
    2e-4,
    "f32",
    pl::sgemm_,
    pl::sgemv_,
    pl::ssymv_,
    pl::ssyrk_,
    pl::ssyr2k_,
    pl::spotrf_,
    pl::spotrs_,
    pl::sgesv_,
    pl::ssyevr_,
    pl::sgesvd_,
    pl::sgesdd_
);

// ------------------------------------------------------------------------------------------
// Safe wrappers, in the style of the `blas`/`lapack` crates (chars as u8, ints by value).
// ------------------------------------------------------------------------------------------

fn ch(c: u8) -> c_char {
    c as c_char
}

pub fn gemm<T: Prec>(
    ta: u8,
    tb: u8,
    m: i32,
    n: i32,
    k: i32,
    alpha: T,
    a: &[T],
    lda: i32,
    b: &[T],
    ldb: i32,
    beta: T,
    c: &mut [T],
    ldc: i32,
) {
    unsafe {
        T::gemm_(
            &ch(ta),
            &ch(tb),
            &m,
            &n,
            &k,
            &alpha,
            a.as_ptr(),
            &lda,
            b.as_ptr(),
            &ldb,
            &beta,
            c.as_mut_ptr(),
            &ldc,
        )
    }
}

pub fn gemv<T: Prec>(
    t: u8,
    m: i32,
    n: i32,
    alpha: T,
    a: &[T],
    lda: i32,
    x: &[T],
    incx: i32,
    beta: T,
    y: &mut [T],
    incy: i32,
) {
    unsafe {
        T::gemv_(
            &ch(t),
            &m,
            &n,
            &alpha,
            a.as_ptr(),
            &lda,
            x.as_ptr(),
            &incx,
            &beta,
            y.as_mut_ptr(),
            &incy,
        )
    }
}

pub fn symv<T: Prec>(
    uplo: u8,
    n: i32,
    alpha: T,
    a: &[T],
    lda: i32,
    x: &[T],
    incx: i32,
    beta: T,
    y: &mut [T],
    incy: i32,
) {
    unsafe {
        T::symv_(
            &ch(uplo),
            &n,
            &alpha,
            a.as_ptr(),
            &lda,
            x.as_ptr(),
            &incx,
            &beta,
            y.as_mut_ptr(),
            &incy,
        )
    }
}

pub fn syrk<T: Prec>(
    uplo: u8,
    t: u8,
    n: i32,
    k: i32,
    alpha: T,
    a: &[T],
    lda: i32,
    beta: T,
    c: &mut [T],
    ldc: i32,
) {
    unsafe {
        T::syrk_(
            &ch(uplo),
            &ch(t),
            &n,
            &k,
            &alpha,
            a.as_ptr(),
            &lda,
            &beta,
            c.as_mut_ptr(),
            &ldc,
        )
    }
}

pub fn syr2k<T: Prec>(
    uplo: u8,
    t: u8,
    n: i32,
    k: i32,
    alpha: T,
    a: &[T],
    lda: i32,
    b: &[T],
    ldb: i32,
    beta: T,
    c: &mut [T],
    ldc: i32,
) {
    unsafe {
        T::syr2k_(
            &ch(uplo),
            &ch(t),
            &n,
            &k,
            &alpha,
            a.as_ptr(),
            &lda,
            b.as_ptr(),
            &ldb,
            &beta,
            c.as_mut_ptr(),
            &ldc,
        )
    }
}

pub fn potrf<T: Prec>(uplo: u8, n: i32, a: &mut [T], lda: i32) -> i32 {
    let mut info = 12345;
    unsafe { T::potrf_(&ch(uplo), &n, a.as_mut_ptr(), &lda, &mut info) };
    info
}

pub fn potrs<T: Prec>(
    uplo: u8,
    n: i32,
    nrhs: i32,
    a: &[T],
    lda: i32,
    b: &mut [T],
    ldb: i32,
) -> i32 {
    let mut info = 12345;
    unsafe {
        T::potrs_(
            &ch(uplo),
            &n,
            &nrhs,
            a.as_ptr(),
            &lda,
            b.as_mut_ptr(),
            &ldb,
            &mut info,
        )
    };
    info
}

pub fn gesv<T: Prec>(
    n: i32,
    nrhs: i32,
    a: &mut [T],
    lda: i32,
    ipiv: &mut [i32],
    b: &mut [T],
    ldb: i32,
) -> i32 {
    let mut info = 12345;
    unsafe {
        T::gesv_(
            &n,
            &nrhs,
            a.as_mut_ptr(),
            &lda,
            ipiv.as_mut_ptr(),
            b.as_mut_ptr(),
            &ldb,
            &mut info,
        )
    };
    info
}

/// `syevr`, returning (info, m).
pub fn syevr<T: Prec>(
    jobz: u8,
    range: u8,
    uplo: u8,
    n: i32,
    a: &mut [T],
    lda: i32,
    vl: T,
    vu: T,
    il: i32,
    iu: i32,
    w: &mut [T],
    z: &mut [T],
    ldz: i32,
    isuppz: &mut [i32],
    work: &mut [T],
    lwork: i32,
    iwork: &mut [i32],
    liwork: i32,
) -> (i32, i32) {
    let mut info = 12345;
    let mut m = -7;
    let abstol = T::of(-1.0);
    unsafe {
        T::syevr_(
            &ch(jobz),
            &ch(range),
            &ch(uplo),
            &n,
            a.as_mut_ptr(),
            &lda,
            &vl,
            &vu,
            &il,
            &iu,
            &abstol,
            &mut m,
            w.as_mut_ptr(),
            z.as_mut_ptr(),
            &ldz,
            isuppz.as_mut_ptr(),
            work.as_mut_ptr(),
            &lwork,
            iwork.as_mut_ptr(),
            &liwork,
            &mut info,
        )
    };
    (info, m)
}

pub fn gesvd<T: Prec>(
    jobu: u8,
    jobvt: u8,
    m: i32,
    n: i32,
    a: &mut [T],
    lda: i32,
    s: &mut [T],
    u: &mut [T],
    ldu: i32,
    vt: &mut [T],
    ldvt: i32,
    work: &mut [T],
    lwork: i32,
) -> i32 {
    let mut info = 12345;
    unsafe {
        T::gesvd_(
            &ch(jobu),
            &ch(jobvt),
            &m,
            &n,
            a.as_mut_ptr(),
            &lda,
            s.as_mut_ptr(),
            u.as_mut_ptr(),
            &ldu,
            vt.as_mut_ptr(),
            &ldvt,
            work.as_mut_ptr(),
            &lwork,
            &mut info,
        )
    };
    info
}

pub fn gesdd<T: Prec>(
    jobz: u8,
    m: i32,
    n: i32,
    a: &mut [T],
    lda: i32,
    s: &mut [T],
    u: &mut [T],
    ldu: i32,
    vt: &mut [T],
    ldvt: i32,
    work: &mut [T],
    lwork: i32,
    iwork: &mut [i32],
) -> i32 {
    let mut info = 12345;
    unsafe {
        T::gesdd_(
            &ch(jobz),
            &m,
            &n,
            a.as_mut_ptr(),
            &lda,
            s.as_mut_ptr(),
            u.as_mut_ptr(),
            &ldu,
            vt.as_mut_ptr(),
            &ldvt,
            work.as_mut_ptr(),
            &lwork,
            iwork.as_mut_ptr(),
            &mut info,
        )
    };
    info
}

// ------------------------------------------------------------------------------------------
// Matrices.
// ------------------------------------------------------------------------------------------

/// Storage for a rows×cols column-major matrix with leading dimension `ld`, padding rows set
/// to [`SENTINEL`]; entries uniform in (−1, 1).  Always at least one element.
pub fn rand_mat<T: Prec>(rng: &mut ChaCha8Rng, rows: usize, cols: usize, ld: usize) -> Vec<T> {
    assert!(ld >= rows.max(1));
    let mut v = vec![T::of(SENTINEL); (ld * cols).max(1)];
    for j in 0..cols {
        for i in 0..rows {
            v[i + j * ld] = T::of(rng.gen_range(-1.0..1.0));
        }
    }
    v
}

/// Storage for the given f64 matrix in precision T with leading dimension `ld` (padding
/// [`SENTINEL`]).
pub fn store<T: Prec>(m: &DMatrix<f64>, ld: usize) -> Vec<T> {
    let (rows, cols) = m.shape();
    assert!(ld >= rows.max(1));
    let mut v = vec![T::of(SENTINEL); (ld * cols).max(1)];
    for j in 0..cols {
        for i in 0..rows {
            v[i + j * ld] = T::of(m[(i, j)]);
        }
    }
    v
}

/// The rows×cols matrix held in `v` with leading dimension `ld`, as f64.
pub fn load<T: Prec>(v: &[T], rows: usize, cols: usize, ld: usize) -> DMatrix<f64> {
    DMatrix::from_fn(rows, cols, |i, j| v[i + j * ld].into())
}

/// Asserts that the padding rows (rows..ld of each of the `cols` columns) still hold SENTINEL.
pub fn assert_padding<T: Prec>(v: &[T], rows: usize, cols: usize, ld: usize, what: &str) {
    for j in 0..cols {
        for i in rows..ld {
            let x: f64 = v[i + j * ld].into();
            assert_eq!(x, SENTINEL, "{what}: padding ({i},{j}) was written");
        }
    }
}

pub fn rand_symmetric(rng: &mut ChaCha8Rng, n: usize) -> DMatrix<f64> {
    let b = DMatrix::from_fn(n, n, |_, _| rng.gen_range(-1.0..1.0));
    (&b + b.transpose()) * 0.5
}

/// A well-conditioned symmetric positive definite matrix.
pub fn rand_spd(rng: &mut ChaCha8Rng, n: usize) -> DMatrix<f64> {
    let b = DMatrix::from_fn(n, n, |_, _| rng.gen_range(-1.0..1.0));
    &b * b.transpose() + DMatrix::identity(n, n) * (n as f64)
}

/// Max-norm of the difference, relative to max(1, max-norm of `want`).
pub fn rel_err(got: &DMatrix<f64>, want: &DMatrix<f64>) -> f64 {
    assert_eq!(got.shape(), want.shape());
    let scale = want.amax().max(1.0);
    (got - want).amax() / scale
}

pub fn assert_close(got: &DMatrix<f64>, want: &DMatrix<f64>, tol: f64, what: &str) {
    let e = rel_err(got, want);
    assert!(
        e <= tol,
        "{what}: relative error {e:e} > {tol:e}\ngot {got}\nwant {want}"
    );
}

/// The f64 matrix rounded to precision T and back (so references use the same inputs).
pub fn rounded<T: Prec>(m: &DMatrix<f64>) -> DMatrix<f64> {
    m.map(|x| T::of(x).into())
}

pub fn sorted(mut v: Vec<f64>) -> Vec<f64> {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v
}

/// Eigenvalues of a symmetric matrix, ascending (nalgebra reference).
pub fn ref_eigenvalues(m: &DMatrix<f64>) -> Vec<f64> {
    sorted(m.clone().symmetric_eigenvalues().iter().copied().collect())
}

/// Singular values, descending (nalgebra reference).
pub fn ref_singular_values(m: &DMatrix<f64>) -> Vec<f64> {
    let mut s = sorted(m.clone().singular_values().iter().copied().collect());
    s.reverse();
    s
}

/// Asserts QᵀQ = I for a matrix with orthonormal columns.
pub fn assert_orthonormal_columns(q: &DMatrix<f64>, tol: f64, what: &str) {
    let k = q.ncols();
    assert_close(&(q.transpose() * q), &DMatrix::identity(k, k), tol, what);
}

/// A value of the precision under test as f64.
pub fn f<T: Prec>(x: T) -> f64 {
    x.into()
}
