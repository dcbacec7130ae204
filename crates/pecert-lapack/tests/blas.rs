//! BLAS routines (gemm, gemv, symv, syrk, syr2k) against nalgebra on seeded random inputs,
//! in both precisions: every transpose/triangle option, leading dimensions larger than the
//! row counts (padding must stay untouched), strided and negative increments, the α = 0 and
//! β = 0 special cases, and the illegal-argument reports.

#![allow(
    clippy::too_many_arguments,
    clippy::type_complexity,
    clippy::byte_char_slices
)]

mod common;

use common::*;
use nalgebra::{DMatrix, DVector};
use pecert_lapack::take_last_error;

/// Runs a generic check in both precisions as two tests.
macro_rules! both {
    ($f64name:ident, $f32name:ident, $check:ident) => {
        #[test]
        fn $f64name() {
            $check::<f64>();
        }
        #[test]
        fn $f32name() {
            $check::<f32>();
        }
    };
}

fn label<T: Prec>(routine: &str) -> String {
    let p = if T::NAME == "f64" { "D" } else { "S" };
    format!("{p}{routine}")
}

fn assert_reported<T: Prec>(routine: &str, arg: i32) {
    let got = take_last_error();
    assert_eq!(
        got.map(|(n, a)| (n.to_string(), a)),
        Some((label::<T>(routine), arg)),
        "expected an XERBLA report for argument {arg}"
    );
}

fn op(m: &DMatrix<f64>, t: u8) -> DMatrix<f64> {
    if t == b'N' || t == b'n' {
        m.clone()
    } else {
        m.transpose()
    }
}

// ---------------------------------------------------------------------------------- gemm

fn gemm_all_options<T: Prec>() {
    let mut r = rng(1);
    let shapes = [(1, 1, 1), (3, 4, 5), (7, 2, 9), (17, 13, 11), (5, 5, 0)];
    let ts = [b'N', b'T', b'C', b'n', b't'];
    for &(m, n, k) in &shapes {
        for &ta in &ts {
            for &tb in &ts {
                for &(alpha, beta) in &[(1.0, 0.0), (-0.75, 1.0), (2.0, -0.5), (0.0, 0.25)] {
                    let (ar, ac) = if ta == b'N' || ta == b'n' {
                        (m, k)
                    } else {
                        (k, m)
                    };
                    let (br, bc) = if tb == b'N' || tb == b'n' {
                        (k, n)
                    } else {
                        (n, k)
                    };
                    let (lda, ldb, ldc) = (ar.max(1) + 2, br.max(1) + 1, m + 3);
                    let a = rand_mat::<T>(&mut r, ar, ac, lda);
                    let b = rand_mat::<T>(&mut r, br, bc, ldb);
                    let mut c = rand_mat::<T>(&mut r, m, n, ldc);
                    let c0 = load(&c, m, n, ldc);
                    let want =
                        op(&load(&a, ar, ac, lda), ta) * op(&load(&b, br, bc, ldb), tb) * alpha
                            + &c0 * beta;
                    gemm(
                        ta,
                        tb,
                        m as i32,
                        n as i32,
                        k as i32,
                        T::of(alpha),
                        &a,
                        lda as i32,
                        &b,
                        ldb as i32,
                        T::of(beta),
                        &mut c,
                        ldc as i32,
                    );
                    let what =
                        format!("gemm {} {m}x{n}x{k} {} {}", T::NAME, ta as char, tb as char);
                    assert_close(
                        &load(&c, m, n, ldc),
                        &want,
                        T::TOL * (k as f64 + 1.0),
                        &what,
                    );
                    assert_padding(&c, m, n, ldc, &what);
                }
            }
        }
    }
}
both!(
    gemm_matches_nalgebra_all_transposes_f64,
    gemm_matches_nalgebra_all_transposes_f32,
    gemm_all_options
);

fn gemm_large<T: Prec>() {
    // large enough for matrixmultiply's blocking (kc/mc/nc) to split every dimension
    let mut r = rng(2);
    let (m, n, k) = (301, 157, 263);
    for &(ta, tb) in &[(b'N', b'N'), (b'T', b'N'), (b'N', b'T'), (b'T', b'T')] {
        let (ar, ac) = if ta == b'N' { (m, k) } else { (k, m) };
        let (br, bc) = if tb == b'N' { (k, n) } else { (n, k) };
        let a = rand_mat::<T>(&mut r, ar, ac, ar + 5);
        let b = rand_mat::<T>(&mut r, br, bc, br);
        let mut c = rand_mat::<T>(&mut r, m, n, m + 1);
        let c0 = load(&c, m, n, m + 1);
        let want = op(&load(&a, ar, ac, ar + 5), ta) * op(&load(&b, br, bc, br), tb) * 1.5 - c0;
        gemm(
            ta,
            tb,
            m as i32,
            n as i32,
            k as i32,
            T::of(1.5),
            &a,
            (ar + 5) as i32,
            &b,
            br as i32,
            T::of(-1.0),
            &mut c,
            (m + 1) as i32,
        );
        assert_close(
            &load(&c, m, n, m + 1),
            &want,
            T::TOL * k as f64,
            "large gemm",
        );
        assert_padding(&c, m, n, m + 1, "large gemm");
    }
}
both!(gemm_large_blocked_f64, gemm_large_blocked_f32, gemm_large);

fn gemm_special_scalars<T: Prec>() {
    let nan = T::of(f64::NAN);
    let mut r = rng(3);
    let (m, n, k) = (4, 3, 5);
    let a = rand_mat::<T>(&mut r, m, k, m);
    let b = rand_mat::<T>(&mut r, k, n, k);
    // β = 0: C is not read, NaNs in it do not propagate
    let mut c = vec![nan; m * n];
    gemm(
        b'N',
        b'N',
        m as i32,
        n as i32,
        k as i32,
        T::of(1.0),
        &a,
        m as i32,
        &b,
        k as i32,
        T::of(0.0),
        &mut c,
        m as i32,
    );
    let want = load(&a, m, k, m) * load(&b, k, n, k);
    assert_close(&load(&c, m, n, m), &want, T::TOL * 10.0, "beta = 0");
    // α = 0: A and B are not read (NaN there), C ← β C
    let an = vec![nan; m * k];
    let bn = vec![nan; k * n];
    let mut c = rand_mat::<T>(&mut r, m, n, m);
    let c0 = load(&c, m, n, m);
    gemm(
        b'N',
        b'N',
        m as i32,
        n as i32,
        k as i32,
        T::of(0.0),
        &an,
        m as i32,
        &bn,
        k as i32,
        T::of(-2.0),
        &mut c,
        m as i32,
    );
    assert_close(&load(&c, m, n, m), &(c0 * -2.0), T::TOL, "alpha = 0");
    // α = 0, β = 0: exact zeros even over NaN
    let mut c = vec![nan; m * n];
    gemm(
        b'N',
        b'N',
        m as i32,
        n as i32,
        k as i32,
        T::of(0.0),
        &an,
        m as i32,
        &bn,
        k as i32,
        T::of(0.0),
        &mut c,
        m as i32,
    );
    assert!(c.iter().all(|&x| x == T::of(0.0)));
    // k = 0: C ← β C
    let mut c = rand_mat::<T>(&mut r, m, n, m);
    let c0 = load(&c, m, n, m);
    gemm(
        b'N',
        b'N',
        m as i32,
        n as i32,
        0,
        T::of(1.0),
        &an,
        m as i32,
        &bn,
        1,
        T::of(3.0),
        &mut c,
        m as i32,
    );
    assert_close(&load(&c, m, n, m), &(c0 * 3.0), T::TOL, "k = 0");
    // m = 0 / n = 0: nothing happens
    let mut c = vec![nan; 1];
    gemm(
        b'N',
        b'N',
        0,
        3,
        2,
        T::of(1.0),
        &an,
        1,
        &bn,
        2,
        T::of(0.0),
        &mut c,
        1,
    );
    assert!(f(c[0]).is_nan());
    assert_eq!(take_last_error(), None);
}
both!(
    gemm_alpha_beta_k_zero_cases_f64,
    gemm_alpha_beta_k_zero_cases_f32,
    gemm_special_scalars
);

fn gemm_illegal<T: Prec>() {
    let a = vec![T::of(1.0); 64];
    let b = vec![T::of(1.0); 64];
    let mut c = vec![T::of(5.0); 64];
    let one = T::of(1.0);
    take_last_error();
    gemm(b'X', b'N', 2, 2, 2, one, &a, 2, &b, 2, one, &mut c, 2);
    assert_reported::<T>("GEMM", 1);
    gemm(b'N', b'Q', 2, 2, 2, one, &a, 2, &b, 2, one, &mut c, 2);
    assert_reported::<T>("GEMM", 2);
    gemm(b'N', b'N', -1, 2, 2, one, &a, 2, &b, 2, one, &mut c, 2);
    assert_reported::<T>("GEMM", 3);
    gemm(b'N', b'N', 2, -1, 2, one, &a, 2, &b, 2, one, &mut c, 2);
    assert_reported::<T>("GEMM", 4);
    gemm(b'N', b'N', 2, 2, -3, one, &a, 2, &b, 2, one, &mut c, 2);
    assert_reported::<T>("GEMM", 5);
    gemm(b'N', b'N', 3, 2, 2, one, &a, 2, &b, 2, one, &mut c, 3);
    assert_reported::<T>("GEMM", 8);
    // op(A) = Aᵀ is m×k, so A is k×m: lda ≥ k
    gemm(b'T', b'N', 2, 2, 4, one, &a, 3, &b, 4, one, &mut c, 2);
    assert_reported::<T>("GEMM", 8);
    gemm(b'N', b'N', 2, 2, 3, one, &a, 2, &b, 2, one, &mut c, 2);
    assert_reported::<T>("GEMM", 10);
    gemm(b'N', b'N', 3, 2, 2, one, &a, 3, &b, 2, one, &mut c, 2);
    assert_reported::<T>("GEMM", 13);
    assert!(
        c.iter().all(|&x| x == T::of(5.0)),
        "C was written despite the error"
    );
}
both!(
    gemm_illegal_arguments_f64,
    gemm_illegal_arguments_f32,
    gemm_illegal
);

// ---------------------------------------------------------------------------------- gemv

/// Packs `v` into strided storage with increment `inc` (BLAS convention for inc < 0), the
/// gaps filled with SENTINEL.
fn strided<T: Prec>(v: &DVector<f64>, inc: i32) -> Vec<T> {
    let n = v.len();
    let step = inc.unsigned_abs() as usize;
    let mut s = vec![T::of(SENTINEL); ((n.max(1) - 1) * step + 1).max(1)];
    for i in 0..n {
        let idx = if inc > 0 {
            i * step
        } else {
            (n - 1 - i) * step
        };
        s[idx] = T::of(v[i]);
    }
    s
}

fn unstrided<T: Prec>(s: &[T], n: usize, inc: i32) -> DVector<f64> {
    let step = inc.unsigned_abs() as usize;
    DVector::from_fn(n, |i, _| {
        let idx = if inc > 0 {
            i * step
        } else {
            (n - 1 - i) * step
        };
        s[idx].into()
    })
}

fn gaps_untouched<T: Prec>(s: &[T], n: usize, inc: i32) {
    let step = inc.unsigned_abs() as usize;
    for (idx, &x) in s.iter().enumerate() {
        if idx % step != 0 || idx / step >= n {
            assert_eq!(f(x), SENTINEL, "vector gap {idx} written");
        }
    }
}

fn gemv_all_options<T: Prec>() {
    let mut r = rng(4);
    for &(m, n) in &[(1, 1), (5, 3), (3, 7), (16, 16)] {
        for &t in &[b'N', b'T', b'C', b'n'] {
            for &(incx, incy) in &[(1, 1), (2, 3), (-1, 1), (1, -2), (-3, -1)] {
                for &(alpha, beta) in &[(1.0, 0.0), (0.5, -1.5), (0.0, 2.0)] {
                    let lda = m + 2;
                    let a = rand_mat::<T>(&mut r, m, n, lda);
                    let am = load(&a, m, n, lda);
                    let trans = t != b'N' && t != b'n';
                    let (lx, ly) = if trans { (m, n) } else { (n, m) };
                    let xv = rounded::<T>(&DMatrix::from_fn(lx, 1, |_, _| {
                        rand::Rng::gen_range(&mut r, -1.0..1.0)
                    }));
                    let yv = rounded::<T>(&DMatrix::from_fn(ly, 1, |_, _| {
                        rand::Rng::gen_range(&mut r, -1.0..1.0)
                    }));
                    let xv = DVector::from_column_slice(xv.as_slice());
                    let yv = DVector::from_column_slice(yv.as_slice());
                    let x = strided::<T>(&xv, incx);
                    let mut y = strided::<T>(&yv, incy);
                    let opa = if trans { am.transpose() } else { am };
                    let want = &opa * &xv * alpha + &yv * beta;
                    gemv(
                        t,
                        m as i32,
                        n as i32,
                        T::of(alpha),
                        &a,
                        lda as i32,
                        &x,
                        incx,
                        T::of(beta),
                        &mut y,
                        incy,
                    );
                    let got = unstrided(&y, ly, incy);
                    let what = format!("gemv {} {m}x{n} {} inc {incx},{incy}", T::NAME, t as char);
                    assert_close(
                        &DMatrix::from_column_slice(ly, 1, got.as_slice()),
                        &DMatrix::from_column_slice(ly, 1, want.as_slice()),
                        T::TOL * 20.0,
                        &what,
                    );
                    gaps_untouched(&y, ly, incy);
                }
            }
        }
    }
}
both!(
    gemv_matches_nalgebra_all_options_f64,
    gemv_matches_nalgebra_all_options_f32,
    gemv_all_options
);

fn gemv_special<T: Prec>() {
    let nan = T::of(f64::NAN);
    let mut r = rng(5);
    let a = rand_mat::<T>(&mut r, 3, 2, 3);
    let x = vec![T::of(1.0), T::of(-1.0), T::of(0.5)];
    // β = 0 ignores NaN in y
    let mut y = vec![nan; 3];
    gemv(b'N', 3, 2, T::of(1.0), &a, 3, &x, 1, T::of(0.0), &mut y, 1);
    let am = load(&a, 3, 2, 3);
    let want = &am * DVector::from_vec(vec![1.0, -1.0]);
    for i in 0..3 {
        assert!((f(y[i]) - want[i]).abs() < 10.0 * T::TOL);
    }
    // α = 0 does not read A or x
    let an = vec![nan; 6];
    let xn = vec![nan; 3];
    let mut y = vec![T::of(2.0); 2];
    gemv(
        b'T',
        3,
        2,
        T::of(0.0),
        &an,
        3,
        &xn,
        1,
        T::of(0.5),
        &mut y,
        1,
    );
    assert_eq!(y, vec![T::of(1.0); 2]);
    // illegal
    take_last_error();
    let mut y = vec![T::of(9.0); 4];
    gemv(b'Z', 3, 2, T::of(1.0), &a, 3, &x, 1, T::of(0.0), &mut y, 1);
    assert_reported::<T>("GEMV", 1);
    gemv(b'N', -3, 2, T::of(1.0), &a, 3, &x, 1, T::of(0.0), &mut y, 1);
    assert_reported::<T>("GEMV", 2);
    gemv(b'N', 3, -2, T::of(1.0), &a, 3, &x, 1, T::of(0.0), &mut y, 1);
    assert_reported::<T>("GEMV", 3);
    gemv(b'N', 3, 2, T::of(1.0), &a, 2, &x, 1, T::of(0.0), &mut y, 1);
    assert_reported::<T>("GEMV", 6);
    gemv(b'N', 3, 2, T::of(1.0), &a, 3, &x, 0, T::of(0.0), &mut y, 1);
    assert_reported::<T>("GEMV", 8);
    gemv(b'N', 3, 2, T::of(1.0), &a, 3, &x, 1, T::of(0.0), &mut y, 0);
    assert_reported::<T>("GEMV", 11);
    assert!(y.iter().all(|&v| v == T::of(9.0)));
}
both!(
    gemv_special_cases_and_illegal_arguments_f64,
    gemv_special_cases_and_illegal_arguments_f32,
    gemv_special
);

// ---------------------------------------------------------------------------------- symv

/// Storage for a symmetric matrix holding only the `uplo` triangle; the other triangle and
/// the padding are garbage (NaN in the triangle, so reading it would show).
fn store_triangle<T: Prec>(s: &DMatrix<f64>, uplo: u8, ld: usize) -> Vec<T> {
    let n = s.nrows();
    let mut v = vec![T::of(SENTINEL); (ld * n).max(1)];
    for j in 0..n {
        for i in 0..n {
            let keep = if uplo == b'U' || uplo == b'u' {
                i <= j
            } else {
                i >= j
            };
            v[i + j * ld] = if keep {
                T::of(s[(i, j)])
            } else {
                T::of(f64::NAN)
            };
        }
    }
    v
}

fn symv_all_options<T: Prec>() {
    let mut r = rng(6);
    for &n in &[1, 4, 9, 20] {
        for &uplo in &[b'U', b'L', b'u', b'l'] {
            for &(incx, incy) in &[(1, 1), (2, -1), (-2, 3)] {
                for &(alpha, beta) in &[(1.0, 0.0), (-2.0, 0.5)] {
                    let s = rounded::<T>(&rand_symmetric(&mut r, n));
                    let lda = n + 1;
                    let a = store_triangle::<T>(&s, uplo, lda);
                    let xv = DVector::from_fn(n, |_, _| {
                        f(T::of(rand::Rng::gen_range(&mut r, -1.0..1.0)))
                    });
                    let yv = DVector::from_fn(n, |_, _| {
                        f(T::of(rand::Rng::gen_range(&mut r, -1.0..1.0)))
                    });
                    let x = strided::<T>(&xv, incx);
                    let mut y = strided::<T>(&yv, incy);
                    let want = &s * &xv * alpha + &yv * beta;
                    symv(
                        uplo,
                        n as i32,
                        T::of(alpha),
                        &a,
                        lda as i32,
                        &x,
                        incx,
                        T::of(beta),
                        &mut y,
                        incy,
                    );
                    let got = unstrided(&y, n, incy);
                    let what = format!("symv {} n={n} {} inc {incx},{incy}", T::NAME, uplo as char);
                    assert_close(
                        &DMatrix::from_column_slice(n, 1, got.as_slice()),
                        &DMatrix::from_column_slice(n, 1, want.as_slice()),
                        T::TOL * 20.0,
                        &what,
                    );
                    gaps_untouched(&y, n, incy);
                }
            }
        }
    }
    // illegal
    let a = vec![T::of(1.0); 16];
    let x = vec![T::of(1.0); 4];
    let mut y = vec![T::of(3.0); 4];
    take_last_error();
    symv(b'X', 2, T::of(1.0), &a, 2, &x, 1, T::of(1.0), &mut y, 1);
    assert_reported::<T>("SYMV", 1);
    symv(b'U', -1, T::of(1.0), &a, 2, &x, 1, T::of(1.0), &mut y, 1);
    assert_reported::<T>("SYMV", 2);
    symv(b'U', 3, T::of(1.0), &a, 2, &x, 1, T::of(1.0), &mut y, 1);
    assert_reported::<T>("SYMV", 5);
    symv(b'U', 2, T::of(1.0), &a, 2, &x, 0, T::of(1.0), &mut y, 1);
    assert_reported::<T>("SYMV", 7);
    symv(b'U', 2, T::of(1.0), &a, 2, &x, 1, T::of(1.0), &mut y, 0);
    assert_reported::<T>("SYMV", 10);
    assert!(y.iter().all(|&v| v == T::of(3.0)));
}
both!(
    symv_matches_nalgebra_reads_only_its_triangle_f64,
    symv_matches_nalgebra_reads_only_its_triangle_f32,
    symv_all_options
);

// ------------------------------------------------------------------------- syrk / syr2k

/// C storage with the `uplo` triangle random and the other triangle SENTINEL.
fn c_storage<T: Prec>(r: &mut rand_chacha::ChaCha8Rng, n: usize, ldc: usize, uplo: u8) -> Vec<T> {
    let mut c = rand_mat::<T>(r, n, n, ldc);
    for j in 0..n {
        for i in 0..n {
            let inside = if uplo == b'U' || uplo == b'u' {
                i <= j
            } else {
                i >= j
            };
            if !inside {
                c[i + j * ldc] = T::of(SENTINEL);
            }
        }
    }
    c
}

/// Checks the `uplo` triangle of C against `want` and that the rest is still SENTINEL.
fn check_triangle<T: Prec>(
    c: &[T],
    n: usize,
    ldc: usize,
    uplo: u8,
    want: &DMatrix<f64>,
    tol: f64,
    what: &str,
) {
    let scale = want.amax().max(1.0);
    for j in 0..n {
        for i in 0..ldc {
            let got: f64 = c[i + j * ldc].into();
            let inside = i < n
                && if uplo == b'U' || uplo == b'u' {
                    i <= j
                } else {
                    i >= j
                };
            if inside {
                assert!(
                    (got - want[(i, j)]).abs() <= tol * scale,
                    "{what}: ({i},{j}) {got} vs {}",
                    want[(i, j)]
                );
            } else {
                assert_eq!(
                    got, SENTINEL,
                    "{what}: ({i},{j}) outside the triangle was written"
                );
            }
        }
    }
}

fn syrk_all_options<T: Prec>() {
    let mut r = rng(7);
    for &(n, k) in &[(1, 1), (4, 3), (3, 8), (25, 14), (6, 0)] {
        for &uplo in &[b'U', b'L', b'l'] {
            for &t in &[b'N', b'T', b'C', b't'] {
                for &(alpha, beta) in &[(1.0, 0.0), (-0.5, 2.0), (0.0, 0.5), (1.25, 1.0)] {
                    let trans = t != b'N';
                    let (ar, ac) = if trans { (k, n) } else { (n, k) };
                    let lda = ar.max(1) + 3;
                    let ldc = n + 2;
                    let a = rand_mat::<T>(&mut r, ar, ac, lda);
                    let mut c = c_storage::<T>(&mut r, n, ldc, uplo);
                    let am = load(&a, ar, ac, lda);
                    // full reference C0 (only the triangle matters)
                    let c0 = DMatrix::from_fn(n, n, |i, j| {
                        let x: f64 = c[i + j * ldc].into();
                        if x == SENTINEL {
                            0.0
                        } else {
                            x
                        }
                    });
                    let prod = if trans {
                        am.transpose() * &am
                    } else {
                        &am * am.transpose()
                    };
                    let want = prod * alpha + c0 * beta;
                    syrk(
                        uplo,
                        t,
                        n as i32,
                        k as i32,
                        T::of(alpha),
                        &a,
                        lda as i32,
                        T::of(beta),
                        &mut c,
                        ldc as i32,
                    );
                    let what = format!(
                        "syrk {} n={n} k={k} {} {}",
                        T::NAME,
                        uplo as char,
                        t as char
                    );
                    check_triangle(&c, n, ldc, uplo, &want, T::TOL * (k as f64 + 2.0), &what);
                }
            }
        }
    }
    // β = 0 with NaN in C
    let a = rand_mat::<T>(&mut r, 3, 2, 3);
    let mut c = vec![T::of(f64::NAN); 9];
    syrk(b'U', b'N', 3, 2, T::of(1.0), &a, 3, T::of(0.0), &mut c, 3);
    let am = load(&a, 3, 2, 3);
    let want = &am * am.transpose();
    for j in 0..3 {
        for i in 0..=j {
            assert!((f(c[i + j * 3]) - want[(i, j)]).abs() < 10.0 * T::TOL);
        }
        for i in j + 1..3 {
            assert!(f(c[i + j * 3]).is_nan(), "lower triangle touched");
        }
    }
    // illegal
    let a = vec![T::of(1.0); 16];
    let mut c = vec![T::of(4.0); 16];
    take_last_error();
    syrk(b'X', b'N', 2, 2, T::of(1.0), &a, 2, T::of(1.0), &mut c, 2);
    assert_reported::<T>("SYRK", 1);
    syrk(b'U', b'X', 2, 2, T::of(1.0), &a, 2, T::of(1.0), &mut c, 2);
    assert_reported::<T>("SYRK", 2);
    syrk(b'U', b'N', -2, 2, T::of(1.0), &a, 2, T::of(1.0), &mut c, 2);
    assert_reported::<T>("SYRK", 3);
    syrk(b'U', b'N', 2, -2, T::of(1.0), &a, 2, T::of(1.0), &mut c, 2);
    assert_reported::<T>("SYRK", 4);
    syrk(b'U', b'N', 3, 2, T::of(1.0), &a, 2, T::of(1.0), &mut c, 3);
    assert_reported::<T>("SYRK", 7);
    syrk(b'U', b'T', 2, 3, T::of(1.0), &a, 2, T::of(1.0), &mut c, 2);
    assert_reported::<T>("SYRK", 7);
    syrk(b'U', b'N', 3, 2, T::of(1.0), &a, 3, T::of(1.0), &mut c, 2);
    assert_reported::<T>("SYRK", 10);
    assert!(c.iter().all(|&v| v == T::of(4.0)));
}
both!(
    syrk_matches_nalgebra_touches_only_its_triangle_f64,
    syrk_matches_nalgebra_touches_only_its_triangle_f32,
    syrk_all_options
);

fn syr2k_all_options<T: Prec>() {
    let mut r = rng(8);
    for &(n, k) in &[(1, 1), (4, 3), (3, 8), (22, 17), (5, 0)] {
        for &uplo in &[b'U', b'L', b'u'] {
            for &t in &[b'N', b'T', b'C', b'n'] {
                for &(alpha, beta) in &[(0.5, 0.0), (-1.0, 1.5), (0.0, -1.0)] {
                    let trans = t != b'N' && t != b'n';
                    let (ar, ac) = if trans { (k, n) } else { (n, k) };
                    let (lda, ldb, ldc) = (ar.max(1) + 1, ar.max(1) + 4, n + 1);
                    let a = rand_mat::<T>(&mut r, ar, ac, lda);
                    let b = rand_mat::<T>(&mut r, ar, ac, ldb);
                    let mut c = c_storage::<T>(&mut r, n, ldc, uplo);
                    let (am, bm) = (load(&a, ar, ac, lda), load(&b, ar, ac, ldb));
                    let c0 = DMatrix::from_fn(n, n, |i, j| {
                        let x: f64 = c[i + j * ldc].into();
                        if x == SENTINEL {
                            0.0
                        } else {
                            x
                        }
                    });
                    let prod = if trans {
                        am.transpose() * &bm + bm.transpose() * &am
                    } else {
                        &am * bm.transpose() + &bm * am.transpose()
                    };
                    let want = prod * alpha + c0 * beta;
                    syr2k(
                        uplo,
                        t,
                        n as i32,
                        k as i32,
                        T::of(alpha),
                        &a,
                        lda as i32,
                        &b,
                        ldb as i32,
                        T::of(beta),
                        &mut c,
                        ldc as i32,
                    );
                    let what = format!(
                        "syr2k {} n={n} k={k} {} {}",
                        T::NAME,
                        uplo as char,
                        t as char
                    );
                    check_triangle(
                        &c,
                        n,
                        ldc,
                        uplo,
                        &want,
                        T::TOL * (2.0 * k as f64 + 2.0),
                        &what,
                    );
                }
            }
        }
    }
    // Clarabel's own syr2k example (upper, 'N', α = 2, β = 1, C = I): exact integers
    let a = [1.0, -4.0, 2.0, -5.0, 3.0, 6.0].map(T::of);
    let b = [4.0, 2.0, -3.0, 5.0, -2.0, -2.0].map(T::of);
    let mut c = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0].map(T::of);
    syr2k(
        b'U',
        b'N',
        3,
        2,
        T::of(2.0),
        &a,
        3,
        &b,
        3,
        T::of(1.0),
        &mut c,
        3,
    );
    let want = [-83.0, 0.0, 0.0, 22.0, -55.0, 0.0, 90.0, -4.0, -71.0].map(T::of);
    assert_eq!(c, want);
    // illegal
    let a = vec![T::of(1.0); 16];
    let mut c = vec![T::of(4.0); 16];
    take_last_error();
    syr2k(
        b'Q',
        b'N',
        2,
        2,
        T::of(1.0),
        &a,
        2,
        &a,
        2,
        T::of(1.0),
        &mut c,
        2,
    );
    assert_reported::<T>("SYR2K", 1);
    syr2k(
        b'L',
        b'Q',
        2,
        2,
        T::of(1.0),
        &a,
        2,
        &a,
        2,
        T::of(1.0),
        &mut c,
        2,
    );
    assert_reported::<T>("SYR2K", 2);
    syr2k(
        b'L',
        b'N',
        -1,
        2,
        T::of(1.0),
        &a,
        2,
        &a,
        2,
        T::of(1.0),
        &mut c,
        2,
    );
    assert_reported::<T>("SYR2K", 3);
    syr2k(
        b'L',
        b'N',
        2,
        -1,
        T::of(1.0),
        &a,
        2,
        &a,
        2,
        T::of(1.0),
        &mut c,
        2,
    );
    assert_reported::<T>("SYR2K", 4);
    syr2k(
        b'L',
        b'N',
        3,
        2,
        T::of(1.0),
        &a,
        2,
        &a,
        3,
        T::of(1.0),
        &mut c,
        3,
    );
    assert_reported::<T>("SYR2K", 7);
    syr2k(
        b'L',
        b'N',
        3,
        2,
        T::of(1.0),
        &a,
        3,
        &a,
        2,
        T::of(1.0),
        &mut c,
        3,
    );
    assert_reported::<T>("SYR2K", 9);
    syr2k(
        b'L',
        b'N',
        3,
        2,
        T::of(1.0),
        &a,
        3,
        &a,
        3,
        T::of(1.0),
        &mut c,
        2,
    );
    assert_reported::<T>("SYR2K", 12);
    assert!(c.iter().all(|&v| v == T::of(4.0)));
}
both!(
    syr2k_matches_nalgebra_touches_only_its_triangle_f64,
    syr2k_matches_nalgebra_touches_only_its_triangle_f32,
    syr2k_all_options
);

#[test]
fn null_pointers_are_reported_not_dereferenced() {
    use std::ptr::null;
    let (m, n, k, ld) = (2, 2, 2, 2);
    let one = 1.0f64;
    let mut c = [0.0f64; 4];
    take_last_error();
    unsafe {
        pecert_lapack::dgemm_(
            &(b'N' as _),
            &(b'N' as _),
            &m,
            &n,
            &k,
            &one,
            null(),
            &ld,
            null(),
            &ld,
            &one,
            c.as_mut_ptr(),
            &ld,
        );
    }
    assert_eq!(take_last_error(), Some(("DGEMM", 7)));
    unsafe {
        pecert_lapack::dgemm_(
            null(),
            &(b'N' as _),
            &m,
            &n,
            &k,
            &one,
            null(),
            &ld,
            null(),
            &ld,
            &one,
            c.as_mut_ptr(),
            &ld,
        );
    }
    assert_eq!(take_last_error(), Some(("DGEMM", 1)));
    let mut info = 0;
    unsafe { pecert_lapack::dpotrf_(&(b'L' as _), &n, std::ptr::null_mut(), &ld, &mut info) };
    assert_eq!(info, -3);
}
