//! The exported Fortran-ABI symbols (`#[no_mangle] extern "C"`, trailing underscore).
//!
//! Every routine exists in double (`d…_`) and single (`s…_`) precision with the same
//! semantics.  Signatures are exactly those declared by `blas-sys` 0.7 / `lapack-sys` 0.14.
//!
//! # Safety (all routines)
//!
//! As for the Fortran routines: every pointer must be valid for the reads/writes the routine's
//! documentation implies for the given dimensions and leading dimensions, and output arrays
//! must not overlap inputs or each other.  Null pointers are detected where the routine needs
//! the data, and reported as illegal arguments.

use crate::*;

macro_rules! gemm_export {
    ($name:ident, $t:ty, $label:literal) => {
        #[doc = concat!("BLAS `", $label, "`: `C ← α op(A) op(B) + β C`.")]
        ///
        /// Options: `TRANSA`/`TRANSB` = `'N'` (op(X) = X), `'T'` or `'C'` (op(X) = Xᵀ), either
        /// case.  `op(A)` is m×k, `op(B)` is k×n, C is m×n; any leading dimensions ≥ the row
        /// counts.  β = 0 overwrites C without reading it (NaNs in C do not propagate), α = 0
        /// does not read A or B — both as the reference BLAS.  The product is computed with
        /// `matrixmultiply`'s strided kernel.
        ///
        /// Unsupported/illegal arguments (bad character, negative dimension, leading dimension
        /// too small; numbered as in the reference BLAS): XERBLA-style report on stderr and
        /// [`take_last_error`](crate::take_last_error), C untouched.
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            transa: *const c_char,
            transb: *const c_char,
            m: *const c_int,
            n: *const c_int,
            k: *const c_int,
            alpha: *const $t,
            a: *const $t,
            lda: *const c_int,
            b: *const $t,
            ldb: *const c_int,
            beta: *const $t,
            c: *mut $t,
            ldc: *const c_int,
        ) {
            guard_blas($label, || {
                blas::gemm::<$t>(transa, transb, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc)
            })
        }
    };
}
gemm_export!(dgemm_, f64, "DGEMM");
gemm_export!(sgemm_, f32, "SGEMM");

macro_rules! gemv_export {
    ($name:ident, $t:ty, $label:literal) => {
        #[doc = concat!("BLAS `", $label, "`: `y ← α op(A) x + β y`, A m×n.")]
        ///
        /// Options: `TRANS` = `'N'` (y has m entries, x has n) or `'T'`/`'C'` (y has n, x has
        /// m).  Any nonzero `INCX`/`INCY`, negative ones with the BLAS convention (the vector
        /// is read backwards from the far end).  β = 0 sets y without reading it.
        ///
        /// Illegal arguments (bad `TRANS`, negative m/n, `LDA < max(1, m)`, zero increment):
        /// XERBLA-style report, y untouched.
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            trans: *const c_char,
            m: *const c_int,
            n: *const c_int,
            alpha: *const $t,
            a: *const $t,
            lda: *const c_int,
            x: *const $t,
            incx: *const c_int,
            beta: *const $t,
            y: *mut $t,
            incy: *const c_int,
        ) {
            guard_blas($label, || {
                blas::gemv::<$t>(trans, m, n, alpha, a, lda, x, incx, beta, y, incy)
            })
        }
    };
}
gemv_export!(dgemv_, f64, "DGEMV");
gemv_export!(sgemv_, f32, "SGEMV");

macro_rules! symv_export {
    ($name:ident, $t:ty, $label:literal) => {
        #[doc = concat!("BLAS `", $label, "`: `y ← α A x + β y`, A symmetric n×n.")]
        ///
        /// Options: `UPLO` = `'U'` (only the upper triangle of A is read) or `'L'` (only the
        /// lower).  Any nonzero increments (negative: BLAS convention).  β = 0 sets y without
        /// reading it.
        ///
        /// Illegal arguments (bad `UPLO`, n < 0, `LDA < max(1, n)`, zero increment):
        /// XERBLA-style report, y untouched.
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            uplo: *const c_char,
            n: *const c_int,
            alpha: *const $t,
            a: *const $t,
            lda: *const c_int,
            x: *const $t,
            incx: *const c_int,
            beta: *const $t,
            y: *mut $t,
            incy: *const c_int,
        ) {
            guard_blas($label, || {
                blas::symv::<$t>(uplo, n, alpha, a, lda, x, incx, beta, y, incy)
            })
        }
    };
}
symv_export!(dsymv_, f64, "DSYMV");
symv_export!(ssymv_, f32, "SSYMV");

macro_rules! syrk_export {
    ($name:ident, $t:ty, $label:literal) => {
        #[doc = concat!("BLAS `", $label, "`: symmetric rank-k update of one triangle of C (n×n).")]
        ///
        /// Options: `TRANS` = `'N'`: `C ← α A Aᵀ + β C` with A n×k; `'T'` or `'C'`:
        /// `C ← α Aᵀ A + β C` with A k×n.  `UPLO` = `'U'`/`'L'`: only that triangle of C
        /// (diagonal included) is read and written; the other is never touched.  β = 0 does
        /// not read C.  Computed as a full `matrixmultiply` product into a scratch n×n matrix.
        ///
        /// Illegal arguments (bad characters, negative n/k, leading dimensions too small):
        /// XERBLA-style report, C untouched.
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            uplo: *const c_char,
            trans: *const c_char,
            n: *const c_int,
            k: *const c_int,
            alpha: *const $t,
            a: *const $t,
            lda: *const c_int,
            beta: *const $t,
            c: *mut $t,
            ldc: *const c_int,
        ) {
            guard_blas($label, || {
                blas::syrk::<$t>(uplo, trans, n, k, alpha, a, lda, beta, c, ldc)
            })
        }
    };
}
syrk_export!(dsyrk_, f64, "DSYRK");
syrk_export!(ssyrk_, f32, "SSYRK");

macro_rules! syr2k_export {
    ($name:ident, $t:ty, $label:literal) => {
        #[doc = concat!("BLAS `", $label, "`: symmetric rank-2k update of one triangle of C (n×n).")]
        ///
        /// Options: `TRANS` = `'N'`: `C ← α (A Bᵀ + B Aᵀ) + β C` with A, B n×k; `'T'`/`'C'`:
        /// `C ← α (Aᵀ B + Bᵀ A) + β C` with A, B k×n.  `UPLO` = `'U'`/`'L'`: only that triangle
        /// of C is read and written.  β = 0 does not read C.
        ///
        /// Illegal arguments (bad characters, negative n/k, leading dimensions too small):
        /// XERBLA-style report, C untouched.
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            uplo: *const c_char,
            trans: *const c_char,
            n: *const c_int,
            k: *const c_int,
            alpha: *const $t,
            a: *const $t,
            lda: *const c_int,
            b: *const $t,
            ldb: *const c_int,
            beta: *const $t,
            c: *mut $t,
            ldc: *const c_int,
        ) {
            guard_blas($label, || {
                blas::syr2k::<$t>(uplo, trans, n, k, alpha, a, lda, b, ldb, beta, c, ldc)
            })
        }
    };
}
syr2k_export!(dsyr2k_, f64, "DSYR2K");
syr2k_export!(ssyr2k_, f32, "SSYR2K");

macro_rules! potrf_export {
    ($name:ident, $t:ty, $label:literal) => {
        #[doc = concat!("LAPACK `", $label, "`: Cholesky factorization of a symmetric positive definite A (n×n).")]
        ///
        /// Options: `UPLO` = `'U'`: A = UᵀU, U overwrites the upper triangle; `'L'`: A = L Lᵀ,
        /// L overwrites the lower triangle.  The other triangle is neither read nor written.
        /// Unblocked left-looking algorithm (dpotf2 semantics).
        ///
        /// `INFO`: 0 on success; `i > 0` if the leading minor of order i is not positive
        /// definite (pivot ≤ 0 or NaN): as LAPACK, the factorization stops there, columns
        /// before i hold the partial factor and A(i,i) holds the failed pivot.  `-1`: bad `UPLO`,
        /// `-2`: n < 0, `-4`: `LDA < max(1, n)`, `-3`: null A (each with an XERBLA report).
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            uplo: *const c_char,
            n: *const c_int,
            a: *mut $t,
            lda: *const c_int,
            info: *mut c_int,
        ) {
            guard_lapack($label, info, || chol::potrf::<$t>(uplo, n, a, lda))
        }
    };
}
potrf_export!(dpotrf_, f64, "DPOTRF");
potrf_export!(spotrf_, f32, "SPOTRF");

macro_rules! potrs_export {
    ($name:ident, $t:ty, $label:literal) => {
        #[doc = concat!("LAPACK `", $label, "`: solves A X = B with the Cholesky factor from `potrf`.")]
        ///
        /// Options: `UPLO` = `'U'`/`'L'` as given to `potrf` (only that triangle of A is read).
        /// B (n×nrhs, leading dimension `LDB`) is overwritten by X.  As LAPACK, the factor's
        /// diagonal is not checked for zeros.
        ///
        /// `INFO`: 0 on success; `-1` bad `UPLO`, `-2` n < 0, `-3` nrhs < 0, `-5`
        /// `LDA < max(1, n)`, `-8` `LDB < max(1, n)` (each with an XERBLA report, B untouched).
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            uplo: *const c_char,
            n: *const c_int,
            nrhs: *const c_int,
            a: *const $t,
            lda: *const c_int,
            b: *mut $t,
            ldb: *const c_int,
            info: *mut c_int,
        ) {
            guard_lapack($label, info, || {
                chol::potrs::<$t>(uplo, n, nrhs, a, lda, b, ldb)
            })
        }
    };
}
potrs_export!(dpotrs_, f64, "DPOTRS");
potrs_export!(spotrs_, f32, "SPOTRS");

macro_rules! gesv_export {
    ($name:ident, $t:ty, $label:literal) => {
        #[doc = concat!("LAPACK `", $label, "`: solves A X = B by LU factorization with partial pivoting.")]
        ///
        /// On exit A holds L (unit lower, below the diagonal) and U, `IPIV` the 1-based pivot
        /// rows (row i was interchanged with row `IPIV(i)`), and B (n×nrhs) holds X.
        ///
        /// `INFO`: 0 on success; `i > 0` if U(i,i) is exactly zero (the factorization is
        /// completed, B is left unchanged, as LAPACK); `-1` n < 0, `-2` nrhs < 0, `-4`
        /// `LDA < max(1, n)`, `-7` `LDB < max(1, n)` (each with an XERBLA report).
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            n: *const c_int,
            nrhs: *const c_int,
            a: *mut $t,
            lda: *const c_int,
            ipiv: *mut c_int,
            b: *mut $t,
            ldb: *const c_int,
            info: *mut c_int,
        ) {
            guard_lapack($label, info, || lu::gesv::<$t>(n, nrhs, a, lda, ipiv, b, ldb))
        }
    };
}
gesv_export!(dgesv_, f64, "DGESV");
gesv_export!(sgesv_, f32, "SGESV");

macro_rules! syevr_export {
    ($name:ident, $t:ty, $label:literal) => {
        #[doc = concat!("LAPACK `", $label, "`: selected eigenvalues and optionally eigenvectors of a symmetric A (n×n).")]
        ///
        /// Options: `JOBZ` = `'N'` (values only; Z is not referenced, `LDZ ≥ 1`) or `'V'`
        /// (orthonormal eigenvectors in the first M columns of Z, `LDZ ≥ n`).  `RANGE` =
        /// `'A'` (all n), `'V'` (those in the half-open interval (VL, VU], needs VL < VU) or
        /// `'I'` (the IL-th through IU-th smallest, 1-based).  `UPLO` = `'U'`/`'L'`: the
        /// triangle of A that is read.  Eigenvalues are returned in ascending order in
        /// W(1..M), M in `M`; with `JOBZ = 'V'`, `ISUPPZ(2i-1..2i)` are the first and last
        /// nonzero rows of eigenvector i (filled for every `RANGE`).  A is not modified (LAPACK
        /// only promises to destroy it).  The algorithm is the cyclic Jacobi method (not
        /// MRRR); `ABSTOL` is ignored, Jacobi always converges to full working accuracy.
        ///
        /// Workspace: `LWORK ≥ max(1, 26n)`, `LIWORK ≥ max(1, 10n)` as LAPACK; `LWORK = -1` or
        /// `LIWORK = -1` is a workspace query that writes these sizes to `WORK(1)` and
        /// `IWORK(1)` and returns.  The sizes are also written on a normal exit.
        ///
        /// `INFO`: 0 on success; `1` if A has a non-finite entry (W is filled with NaN) or the
        /// Jacobi iteration did not converge (not seen in practice); `-i` for an illegal i-th argument in dsyevr's order
        /// (`-1` JOBZ, `-2` RANGE, `-3` UPLO, `-4` n, `-6` LDA, `-8` VU ≤ VL, `-9` IL, `-10` IU,
        /// `-15` LDZ, `-18` LWORK, `-20` LIWORK), with an XERBLA report.
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            jobz: *const c_char,
            range: *const c_char,
            uplo: *const c_char,
            n: *const c_int,
            a: *mut $t,
            lda: *const c_int,
            vl: *const $t,
            vu: *const $t,
            il: *const c_int,
            iu: *const c_int,
            abstol: *const $t,
            m: *mut c_int,
            w: *mut $t,
            z: *mut $t,
            ldz: *const c_int,
            isuppz: *mut c_int,
            work: *mut $t,
            lwork: *const c_int,
            iwork: *mut c_int,
            liwork: *const c_int,
            info: *mut c_int,
        ) {
            guard_lapack($label, info, || {
                eig::syevr::<$t>(
                    jobz, range, uplo, n, a, lda, vl, vu, il, iu, abstol, m, w, z, ldz, isuppz,
                    work, lwork, iwork, liwork,
                )
            })
        }
    };
}
syevr_export!(dsyevr_, f64, "DSYEVR");
syevr_export!(ssyevr_, f32, "SSYEVR");

macro_rules! gesvd_export {
    ($name:ident, $t:ty, $label:literal) => {
        #[doc = concat!("LAPACK `", $label, "`: singular value decomposition A = U Σ Vᵀ of an m×n A.")]
        ///
        /// Options: `JOBU` = `'A'` (all m columns of U), `'S'` (the first min(m,n) columns),
        /// `'O'` (the first min(m,n) columns overwrite A), `'N'` (no U); `JOBVT` likewise for
        /// the rows of Vᵀ (`'A'`: n×n, `'S'`/`'O'`: min(m,n)×n); `JOBU` and `JOBVT` cannot
        /// both be `'O'`.  S holds the singular values, non-negative and descending.  Computed
        /// by one-sided Jacobi (not QR iteration); the extra columns for `'A'` complete an
        /// orthonormal basis.  A
        /// is only modified for an `'O'` option (LAPACK only promises to destroy it).
        ///
        /// Workspace: `LWORK ≥ max(1, 3 min(m,n) + max(m,n), 5 min(m,n))` (the documented
        /// minimum); `LWORK = -1` is a query that writes that size to `WORK(1)` and returns.
        ///
        /// `INFO`: 0 on success; `> 0` (min(m,n) − 1, at least 1) if A has a non-finite entry
        /// (S is filled with NaN) or the iteration did not converge; `-i` for an illegal i-th
        /// argument (`-1` JOBU, `-2` JOBVT, `-3` m, `-4` n, `-6` LDA, `-9` LDU, `-11` LDVT,
        /// `-13` LWORK), with an XERBLA report.
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            jobu: *const c_char,
            jobvt: *const c_char,
            m: *const c_int,
            n: *const c_int,
            a: *mut $t,
            lda: *const c_int,
            s: *mut $t,
            u: *mut $t,
            ldu: *const c_int,
            vt: *mut $t,
            ldvt: *const c_int,
            work: *mut $t,
            lwork: *const c_int,
            info: *mut c_int,
        ) {
            guard_lapack($label, info, || {
                svd::gesvd::<$t>(jobu, jobvt, m, n, a, lda, s, u, ldu, vt, ldvt, work, lwork)
            })
        }
    };
}
gesvd_export!(dgesvd_, f64, "DGESVD");
gesvd_export!(sgesvd_, f32, "SGESVD");

macro_rules! gesdd_export {
    ($name:ident, $t:ty, $label:literal) => {
        #[doc = concat!("LAPACK `", $label, "`: singular value decomposition A = U Σ Vᵀ of an m×n A (divide-and-conquer interface).")]
        ///
        /// Options: `JOBZ` = `'A'` (U m×m and Vᵀ n×n), `'S'` (U m×min(m,n), Vᵀ min(m,n)×n),
        /// `'O'` (if m ≥ n, U's n columns overwrite A and Vᵀ goes to VT; otherwise U goes to
        /// U and Vᵀ's m rows overwrite A), `'N'` (singular values only).  S is non-negative
        /// and descending.  The algorithm is one-sided Jacobi, not divide and conquer;
        /// results agree to rounding.  `IWORK` is not referenced.
        ///
        /// Workspace: `LWORK` at least the documented minimum (`'N'`: 3mn + max(mx, 7mn);
        /// `'O'`: 3mn + max(mx, 5mn² + 4mn); `'S'`: 4mn² + 7mn; `'A'`: 4mn² + 6mn + mx; with
        /// mn = min(m,n), mx = max(m,n)); `LWORK = -1` is a query that writes it to
        /// `WORK(1)` and returns.
        ///
        /// `INFO`: 0 on success; `-4` if A has a NaN entry (as LAPACK ≥ 3.7, no XERBLA report);
        /// `1` if A has an infinite entry (S filled with NaN) or the iteration did not
        /// converge; `-i` for an illegal i-th argument (`-1` JOBZ, `-2` m, `-3` n, `-5` LDA,
        /// `-8` LDU, `-10` LDVT, `-12` LWORK), with an XERBLA report.
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            jobz: *const c_char,
            m: *const c_int,
            n: *const c_int,
            a: *mut $t,
            lda: *const c_int,
            s: *mut $t,
            u: *mut $t,
            ldu: *const c_int,
            vt: *mut $t,
            ldvt: *const c_int,
            work: *mut $t,
            lwork: *const c_int,
            iwork: *mut c_int,
            info: *mut c_int,
        ) {
            guard_lapack($label, info, || {
                svd::gesdd::<$t>(jobz, m, n, a, lda, s, u, ldu, vt, ldvt, work, lwork, iwork)
            })
        }
    };
}
gesdd_export!(dgesdd_, f64, "DGESDD");
gesdd_export!(sgesdd_, f32, "SGESDD");
