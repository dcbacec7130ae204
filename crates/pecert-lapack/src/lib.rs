//! Pure-Rust providers of the Fortran-ABI BLAS/LAPACK symbols that Clarabel's SDP code calls.
//!
//! Clarabel 0.11 (feature `sdp`) calls dense BLAS/LAPACK through the `blas`/`lapack` crates, which
//! declare the Fortran symbols in `blas-sys`/`lapack-sys`.  With Clarabel's `blas-src`/`lapack-src`
//! features on and no backend feature chosen, nothing provides those symbols.  This crate does,
//! in plain Rust (Jacobi methods for the symmetric eigenproblem and the SVD, matrixmultiply
//! for the matrix products, nalgebra only as a matrix container), so no system BLAS/LAPACK
//! is needed.
//!
//! # Using it
//!
//! ```toml
//! [dependencies]
//! clarabel = { version = "0.11", features = ["sdp", "blas-src", "lapack-src"] }
//! pecert-lapack = { path = "pecert-lapack" }
//! ```
//!
//! and, in the crate root of the binary/library/test that ends up linking Clarabel:
//!
//! ```ignore
//! extern crate pecert_lapack;
//! ```
//!
//! The `extern crate` line matters: nothing in Rust code refers to this crate, so without it
//! rustc would not pass it to the linker and the `dgemm_` etc. references would be unresolved.
//!
//! # Symbols provided
//!
//! BLAS: `dgemm_`, `dgemv_`, `dsymv_`, `dsyrk_`, `dsyr2k_` and their single-precision twins
//! `sgemm_`, `sgemv_`, `ssymv_`, `ssyrk_`, `ssyr2k_`.
//!
//! LAPACK: `dpotrf_`, `dpotrs_`, `dgesv_`, `dsyevr_`, `dgesvd_`, `dgesdd_` and the twins
//! `spotrf_`, `spotrs_`, `sgesv_`, `ssyevr_`, `sgesvd_`, `sgesdd_`.
//!
//! Clarabel implements its dense-algebra traits for both `f32` and `f64`, so its object code
//! refers to the single-precision symbols too; they are provided so that linking never depends
//! on the linker discarding those unused references.
//!
//! # ABI
//!
//! Every argument is passed by pointer, character arguments as `*const c_char` (one byte, case
//! insensitive as LAPACK's `LSAME`), integers as 32-bit `c_int`.  No hidden Fortran string-length
//! arguments are expected (the `blas-sys`/`lapack-sys` bindings do not pass them).  Matrices are
//! column-major with a leading dimension, exactly as in the reference implementations.
//!
//! # Errors
//!
//! Illegal arguments are reported the way the reference implementation's `XERBLA` does, minus the
//! `STOP`: a message on stderr naming the routine and the argument number, and for LAPACK
//! routines `INFO = -(argument number)`.  BLAS routines have no `INFO`; they return without
//! touching their output.  The last such report on the current thread can be read with
//! [`take_last_error`].  Null pointers where data is needed are treated as illegal values of
//! that argument.  No panic ever crosses the FFI boundary: the bodies run under
//! `catch_unwind`; an internal panic (a bug) is reported like an illegal argument, with
//! argument number [`INTERNAL_ERROR`] (so LAPACK routines return `INFO = -1000`).
//! (This needs `panic = "unwind"`, the default; with `panic = "abort"` a bug aborts.)

#![allow(clippy::too_many_arguments)]
#![allow(clippy::missing_safety_doc)]
// Index loops mirror the reference Fortran and keep the column-major arithmetic visible.
#![allow(clippy::needless_range_loop)]

use std::cell::Cell;
use std::io::Write;
use std::os::raw::{c_char, c_int};
use std::panic::{catch_unwind, AssertUnwindSafe};

mod blas;
mod chol;
mod eig;
mod exports;
mod lu;
mod svd;

pub use exports::*;

/// Argument number reported when an internal panic was caught (a bug in this crate).
pub const INTERNAL_ERROR: i32 = 1000;

thread_local! {
    static LAST_ERROR: Cell<Option<(&'static str, i32)>> = const { Cell::new(None) };
}

/// Returns (and clears) the last illegal-argument report made on this thread, as
/// `(routine name, argument number)`, e.g. `("DGEMM", 8)`.
pub fn take_last_error() -> Option<(&'static str, i32)> {
    LAST_ERROR.try_with(|c| c.take()).ok().flatten()
}

/// Every routine this crate exports, as named in messages and [`call_count`].
pub const ROUTINES: [&str; 22] = [
    "DGEMM", "DGEMV", "DSYMV", "DSYRK", "DSYR2K", "DPOTRF", "DPOTRS", "DGESV", "DSYEVR", "DGESVD",
    "DGESDD", "SGEMM", "SGEMV", "SSYMV", "SSYRK", "SSYR2K", "SPOTRF", "SPOTRS", "SGESV", "SSYEVR",
    "SGESVD", "SGESDD",
];

thread_local! {
    static CALLS: [Cell<u64>; 22] = const { [const { Cell::new(0) }; 22] };
}

/// How many times the routine `name` (e.g. `"dsyevr"`, `"DGEMM"` or `"dgemm_"`; case
/// insensitive) has been called on the current thread.  Lets a test confirm that a solver
/// running on its thread really went through these symbols, undisturbed by tests running in
/// parallel.  Unknown names give 0.
pub fn call_count(name: &str) -> u64 {
    let name = name.trim_end_matches('_');
    ROUTINES
        .iter()
        .position(|r| r.eq_ignore_ascii_case(name))
        .map_or(0, |i| CALLS.try_with(|c| c[i].get()).unwrap_or(0))
}

fn count_call(name: &'static str) {
    if let Some(i) = ROUTINES.iter().position(|r| *r == name) {
        // try_with: a call from a thread-local destructor must not panic outside catch_unwind
        let _ = CALLS.try_with(|c| c[i].set(c[i].get() + 1));
    }
}

/// The reference `XERBLA`, except that it returns instead of stopping the program.
pub(crate) fn xerbla(name: &'static str, arg: i32) {
    let _ = LAST_ERROR.try_with(|c| c.set(Some((name, arg))));
    let mut err = std::io::stderr();
    let _ = if arg == INTERNAL_ERROR {
        writeln!(
            err,
            " ** Internal error in {name} (pecert-lapack bug); call ignored"
        )
    } else {
        writeln!(
            err,
            " ** On entry to {name} parameter number {arg:2} had an illegal value"
        )
    };
}

/// Runs a BLAS body; `Err(k)` means argument `k` was illegal.
pub(crate) fn guard_blas<F: FnOnce() -> Result<(), i32>>(name: &'static str, f: F) {
    count_call(name);
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(())) => {}
        Ok(Err(arg)) => xerbla(name, arg),
        Err(_) => xerbla(name, INTERNAL_ERROR),
    }
}

/// Runs a LAPACK body.  `Ok(i)` is written to `INFO` as is (0 or a positive, computational
/// failure code, or a negative code that LAPACK does not report through XERBLA);
/// `Err(k)` means argument `k` was illegal: `INFO = -k` and an XERBLA report.
pub(crate) unsafe fn guard_lapack<F: FnOnce() -> Result<i32, i32>>(
    name: &'static str,
    info: *mut c_int,
    f: F,
) {
    count_call(name);
    let result = match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(_) => Err(INTERNAL_ERROR),
    };
    let code = match result {
        Ok(code) => code,
        Err(arg) => {
            xerbla(name, arg);
            -arg
        }
    };
    if !info.is_null() {
        *info = code;
    }
}

/// The floating-point types the routines are generic over (`f32`, `f64`).
pub(crate) trait Real:
    nalgebra::RealField + Copy + PartialOrd + std::fmt::Debug + 'static
{
    const ZERO: Self;
    const ONE: Self;
    /// Machine epsilon (LAPACK's `EPS`, unit roundoff times two).
    const EPSILON: Self;
    /// Smallest positive normal number.
    const MIN_POSITIVE: Self;
    const NAN: Self;
    fn from_usize(n: usize) -> Self;
    /// A workspace size as a float, rounded up so that reading it back never gives less.
    fn from_lwork(n: usize) -> Self;
    fn fabs(self) -> Self;
    fn fsqrt(self) -> Self;
    /// A power of two `s` with `amax · s` in [1/2, 1) (clamped to the normal range), for
    /// scaling a matrix with largest magnitude `amax > 0` without rounding error.
    fn pow2_scale(amax: Self) -> Self;
    fn finite(self) -> bool;
    fn is_nan_(self) -> bool;
    /// `C ← α A B + β C` with general strides (matrixmultiply).
    unsafe fn mm(
        m: usize,
        k: usize,
        n: usize,
        alpha: Self,
        a: *const Self,
        rsa: isize,
        csa: isize,
        b: *const Self,
        rsb: isize,
        csb: isize,
        beta: Self,
        c: *mut Self,
        rsc: isize,
        csc: isize,
    );
}

macro_rules! impl_real {
    ($t:ty, $mm:path) => {
        impl Real for $t {
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            const EPSILON: Self = <$t>::EPSILON;
            const MIN_POSITIVE: Self = <$t>::MIN_POSITIVE;
            const NAN: Self = <$t>::NAN;
            fn from_usize(n: usize) -> Self {
                n as $t
            }
            fn from_lwork(n: usize) -> Self {
                let mut x = n as $t;
                while (x as f64) < n as f64 {
                    x = <$t>::from_bits(x.to_bits() + 1);
                }
                x
            }
            fn fabs(self) -> Self {
                self.abs()
            }
            fn fsqrt(self) -> Self {
                self.sqrt()
            }
            fn pow2_scale(amax: Self) -> Self {
                let e = (amax as f64).log2().floor() as i32 + 1;
                let e = e.clamp(<$t>::MIN_EXP + 2, <$t>::MAX_EXP - 2);
                2f64.powi(-e) as $t
            }
            fn finite(self) -> bool {
                self.is_finite()
            }
            fn is_nan_(self) -> bool {
                self.is_nan()
            }
            unsafe fn mm(
                m: usize,
                k: usize,
                n: usize,
                alpha: Self,
                a: *const Self,
                rsa: isize,
                csa: isize,
                b: *const Self,
                rsb: isize,
                csb: isize,
                beta: Self,
                c: *mut Self,
                rsc: isize,
                csc: isize,
            ) {
                $mm(m, k, n, alpha, a, rsa, csa, b, rsb, csb, beta, c, rsc, csc)
            }
        }
    };
}
impl_real!(f64, matrixmultiply::dgemm);
impl_real!(f32, matrixmultiply::sgemm);

// ---------------------------------------------------------------------------------------------
// Reading FFI arguments.
// ---------------------------------------------------------------------------------------------

/// Reads a scalar argument; `Err(arg)` if the pointer is null.
pub(crate) unsafe fn rd<T: Copy>(p: *const T, arg: i32) -> Result<T, i32> {
    if p.is_null() {
        Err(arg)
    } else {
        Ok(*p)
    }
}

/// Reads an integer argument as i64 (so later products cannot overflow).
pub(crate) unsafe fn rd_int(p: *const c_int, arg: i32) -> Result<i64, i32> {
    rd(p, arg).map(|v| v as i64)
}

/// Reads a character argument, upper-cased (LAPACK's `LSAME` is case-insensitive).
/// A null pointer reads as NUL, which no option accepts.
pub(crate) unsafe fn rd_char(p: *const c_char) -> u8 {
    if p.is_null() {
        0
    } else {
        (*p as u8).to_ascii_uppercase()
    }
}

/// Number of elements spanned by a column-major `rows × cols` matrix with leading dimension `ld`.
pub(crate) fn mat_len(rows: usize, cols: usize, ld: usize) -> usize {
    if rows == 0 || cols == 0 {
        0
    } else {
        ld * (cols - 1) + rows
    }
}

/// Number of elements spanned by a strided vector.
pub(crate) fn vec_len(n: usize, inc: i64) -> usize {
    if n == 0 {
        0
    } else {
        (n - 1) * inc.unsigned_abs() as usize + 1
    }
}

/// A shared slice over `len` elements at `p`; empty if `len == 0`; `Err(arg)` if null.
pub(crate) unsafe fn slice<'a, T>(p: *const T, len: usize, arg: i32) -> Result<&'a [T], i32> {
    if len == 0 {
        Ok(&[])
    } else if p.is_null() {
        Err(arg)
    } else {
        Ok(std::slice::from_raw_parts(p, len))
    }
}

/// A mutable slice over `len` elements at `p`; empty if `len == 0`; `Err(arg)` if null.
pub(crate) unsafe fn slice_mut<'a, T>(p: *mut T, len: usize, arg: i32) -> Result<&'a mut [T], i32> {
    if len == 0 {
        Ok(&mut [])
    } else if p.is_null() {
        Err(arg)
    } else {
        Ok(std::slice::from_raw_parts_mut(p, len))
    }
}

/// Index of element `i` of a strided vector of length `n` (BLAS convention for negative `inc`:
/// the vector is traversed backwards, starting at the far end of the storage).
#[inline]
pub(crate) fn vidx(i: usize, n: usize, inc: i64) -> usize {
    if inc > 0 {
        i * inc as usize
    } else {
        (n - 1 - i) * inc.unsigned_abs() as usize
    }
}

/// Triangle selector (`UPLO`).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum Uplo {
    Upper,
    Lower,
}

pub(crate) unsafe fn rd_uplo(p: *const c_char, arg: i32) -> Result<Uplo, i32> {
    match rd_char(p) {
        b'U' => Ok(Uplo::Upper),
        b'L' => Ok(Uplo::Lower),
        _ => Err(arg),
    }
}

/// Reads `TRANS`: `'N'` → false; `'T'` or `'C'` (the same thing for real matrices) → true.
pub(crate) unsafe fn rd_trans(p: *const c_char, arg: i32) -> Result<bool, i32> {
    match rd_char(p) {
        b'N' => Ok(false),
        b'T' | b'C' => Ok(true),
        _ => Err(arg),
    }
}

/// `max(1, n)` for the leading-dimension checks.
pub(crate) fn max1(n: i64) -> i64 {
    n.max(1)
}
