//! LAPACK routines (potrf, potrs, gesv, syevr, gesvd, gesdd) against nalgebra on seeded random
//! inputs, in both precisions: every UPLO/JOBZ/RANGE/JOBU/JOBVT option, leading dimensions
//! larger than needed (padding must stay untouched), workspace queries and the call sequence
//! Clarabel uses, non-positive-definite and singular inputs (INFO > 0), non-finite inputs, and
//! the INFO < 0 codes for illegal arguments.

#![allow(
    clippy::too_many_arguments,
    clippy::type_complexity,
    clippy::byte_char_slices
)]

mod common;

use common::*;
use nalgebra::DMatrix;
use pecert_lapack::take_last_error;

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

fn is_upper(uplo: u8) -> bool {
    uplo == b'U' || uplo == b'u'
}

/// Storage for symmetric `s` holding only the `uplo` triangle; the other triangle holds NaN
/// (so reading it would show) and the padding SENTINEL.
fn store_triangle<T: Prec>(s: &DMatrix<f64>, uplo: u8, ld: usize) -> Vec<T> {
    let n = s.nrows();
    let mut v = vec![T::of(SENTINEL); (ld * n).max(1)];
    for j in 0..n {
        for i in 0..n {
            let keep = if is_upper(uplo) { i <= j } else { i >= j };
            v[i + j * ld] = T::of(if keep { s[(i, j)] } else { f64::NAN });
        }
    }
    v
}

// --------------------------------------------------------------------------- potrf/potrs

fn potrf_potrs_random<T: Prec>() {
    let mut r = rng(101);
    for &n in &[1usize, 2, 4, 7, 16, 33] {
        for &uplo in &[b'U', b'L', b'u', b'l'] {
            let a = rounded::<T>(&rand_spd(&mut r, n));
            let lda = n + 2;
            let mut st = store_triangle::<T>(&a, uplo, lda);
            let info = potrf::<T>(uplo, n as i32, &mut st, lda as i32);
            let what = format!("potrf {} n={n} {}", T::NAME, uplo as char);
            assert_eq!(info, 0, "{what}");
            assert_padding(&st, n, n, lda, &what);
            // the factor equals nalgebra's Cholesky factor (unique with a positive diagonal)
            let l_ref = nalgebra::Cholesky::new(a.clone()).expect("SPD").l();
            let factor = DMatrix::from_fn(n, n, |i, j| {
                let inside = if is_upper(uplo) { i <= j } else { i >= j };
                if inside {
                    f(st[i + j * lda])
                } else {
                    assert!(
                        f(st[i + j * lda]).is_nan(),
                        "{what}: other triangle touched"
                    );
                    0.0
                }
            });
            let want = if is_upper(uplo) {
                l_ref.transpose()
            } else {
                l_ref
            };
            assert_close(&factor, &want, T::TOL * 10.0 * n as f64, &what);

            // potrs with several right-hand sides, ldb > n
            for &nrhs in &[1usize, 3] {
                let ldb = n + 3;
                let mut b = rand_mat::<T>(&mut r, n, nrhs, ldb);
                let bm = load(&b, n, nrhs, ldb);
                let info = potrs::<T>(
                    uplo,
                    n as i32,
                    nrhs as i32,
                    &st,
                    lda as i32,
                    &mut b,
                    ldb as i32,
                );
                assert_eq!(info, 0);
                let x_ref = a.clone().lu().solve(&bm).unwrap();
                let what = format!("potrs {} n={n} nrhs={nrhs} {}", T::NAME, uplo as char);
                assert_close(
                    &load(&b, n, nrhs, ldb),
                    &x_ref,
                    T::TOL * 100.0 * n as f64,
                    &what,
                );
                assert_padding(&b, n, nrhs, ldb, &what);
            }
        }
    }
}
both!(
    potrf_potrs_match_nalgebra_f64,
    potrf_potrs_match_nalgebra_f32,
    potrf_potrs_random
);

fn potrf_not_positive_definite<T: Prec>() {
    let mut r = rng(102);
    for &uplo in &[b'U', b'L'] {
        // diagonal with the first non-positive entry at position 3 (1-based)
        let d =
            DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![4.0, 1.0, -2.0, 3.0, 5.0]));
        let mut st = store_triangle::<T>(&d, uplo, 5);
        assert_eq!(potrf::<T>(uplo, 5, &mut st, 5), 3, "diag {}", uplo as char);
        // the factored part is there, the failed pivot is left in A(3,3)
        assert_eq!(f(st[0]), 2.0);
        assert_eq!(f(st[2 + 2 * 5]), -2.0);
        // a zero pivot is not positive definite either
        let z = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, 0.0, 1.0]));
        let mut st = store_triangle::<T>(&z, uplo, 3);
        assert_eq!(potrf::<T>(uplo, 3, &mut st, 3), 2);
        // random indefinite matrices: INFO is the order of the first leading minor that is not
        // positive definite, found independently with nalgebra's Cholesky on leading blocks
        for trial in 0..20 {
            let n = 6;
            let mut a = rounded::<T>(&rand_spd(&mut r, n));
            let k = trial % n; // make the leading minor of order k+1 indefinite
            let shift = a[(k, k)] + 50.0;
            a[(k, k)] -= shift;
            let a = rounded::<T>(&a);
            let expected = (1..=n)
                .find(|&o| nalgebra::Cholesky::new(a.view((0, 0), (o, o)).into_owned()).is_none())
                .unwrap();
            let mut st = store_triangle::<T>(&a, uplo, n + 1);
            let info = potrf::<T>(uplo, n as i32, &mut st, (n + 1) as i32);
            assert_eq!(info as usize, expected, "trial {trial} {}", uplo as char);
        }
        // NaN on the diagonal
        let mut st = store_triangle::<T>(&DMatrix::from_element(1, 1, f64::NAN), uplo, 1);
        assert_eq!(potrf::<T>(uplo, 1, &mut st, 1), 1);
    }
}
both!(
    potrf_reports_non_positive_definite_f64,
    potrf_reports_non_positive_definite_f32,
    potrf_not_positive_definite
);

fn potrf_potrs_illegal<T: Prec>() {
    let mut a = vec![T::of(1.0); 16];
    let mut b = vec![T::of(1.0); 16];
    take_last_error();
    assert_eq!(potrf::<T>(b'X', 2, &mut a, 2), -1);
    assert!(take_last_error().is_some());
    assert_eq!(potrf::<T>(b'U', -1, &mut a, 2), -2);
    assert_eq!(potrf::<T>(b'U', 3, &mut a, 2), -4);
    assert_eq!(potrf::<T>(b'U', 0, &mut a, 1), 0);
    assert_eq!(potrs::<T>(b'X', 2, 1, &a, 2, &mut b, 2), -1);
    assert_eq!(potrs::<T>(b'L', -2, 1, &a, 2, &mut b, 2), -2);
    assert_eq!(potrs::<T>(b'L', 2, -1, &a, 2, &mut b, 2), -3);
    assert_eq!(potrs::<T>(b'L', 3, 1, &a, 2, &mut b, 3), -5);
    assert_eq!(potrs::<T>(b'L', 3, 1, &a, 3, &mut b, 2), -8);
    assert_eq!(potrs::<T>(b'L', 0, 1, &a, 1, &mut b, 1), 0);
    assert!(a.iter().chain(b.iter()).all(|&x| x == T::of(1.0)));
}
both!(
    potrf_potrs_illegal_arguments_f64,
    potrf_potrs_illegal_arguments_f32,
    potrf_potrs_illegal
);

// ---------------------------------------------------------------------------------- gesv

fn gesv_random<T: Prec>() {
    let mut r = rng(103);
    for &n in &[1usize, 2, 5, 12, 40] {
        for &nrhs in &[1usize, 4] {
            let lda = n + 1;
            let ldb = n + 2;
            let mut a = rand_mat::<T>(&mut r, n, n, lda);
            let am = load(&a, n, n, lda);
            let mut b = rand_mat::<T>(&mut r, n, nrhs, ldb);
            let bm = load(&b, n, nrhs, ldb);
            let mut ipiv = vec![0i32; n];
            let info = gesv::<T>(
                n as i32,
                nrhs as i32,
                &mut a,
                lda as i32,
                &mut ipiv,
                &mut b,
                ldb as i32,
            );
            let what = format!("gesv {} n={n} nrhs={nrhs}", T::NAME);
            assert_eq!(info, 0, "{what}");
            let x_ref = am.clone().lu().solve(&bm).unwrap();
            let cond = am.clone().svd(false, false).singular_values;
            let cond = cond.max() / cond.min();
            assert_close(&load(&b, n, nrhs, ldb), &x_ref, T::TOL * 10.0 * cond, &what);
            assert_padding(&a, n, n, lda, &what);
            assert_padding(&b, n, nrhs, ldb, &what);
            // P A = L U with the returned pivots and factors, |L| ≤ 1 (partial pivoting)
            let lu = load(&a, n, n, lda);
            let l = DMatrix::from_fn(n, n, |i, j| {
                if i > j {
                    lu[(i, j)]
                } else if i == j {
                    1.0
                } else {
                    0.0
                }
            });
            let u = DMatrix::from_fn(n, n, |i, j| if i <= j { lu[(i, j)] } else { 0.0 });
            assert!(l.amax() <= 1.0 + T::TOL);
            let mut pa = am.clone();
            for (j, &p) in ipiv.iter().enumerate() {
                assert!(p as usize > j && p as usize <= n, "ipiv[{j}] = {p}");
                pa.swap_rows(j, p as usize - 1);
            }
            assert_close(&(l * u), &pa, T::TOL * 10.0 * n as f64, &what);
        }
    }
    // Clarabel's own LU example: exact
    let mut a = [3.0, 2.0, 4.0, 2.0, 0.0, 2.0, 4.0, 2.0, 3.0].map(T::of);
    let mut b = [-5.0, -2.0, -2.0, 13.0, 4.0, 9.0].map(T::of);
    let mut ipiv = [0i32; 3];
    assert_eq!(gesv::<T>(3, 2, &mut a, 3, &mut ipiv, &mut b, 3), 0);
    let want = [1.0, 0.0, -2.0, -1.0, 2.0, 3.0];
    for i in 0..6 {
        assert!((f(b[i]) - want[i]).abs() < T::TOL * 10.0);
    }
}
both!(
    gesv_matches_nalgebra_f64,
    gesv_matches_nalgebra_f32,
    gesv_random
);

fn gesv_singular_and_illegal<T: Prec>() {
    let mut r = rng(104);
    // column 3 (1-based) is zero: U(3,3) = 0 exactly, B untouched
    let n = 4;
    let mut a = rand_mat::<T>(&mut r, n, n, n);
    for i in 0..n {
        a[i + 2 * n] = T::of(0.0);
    }
    let mut b = rand_mat::<T>(&mut r, n, 1, n);
    let b0 = b.clone();
    let mut ipiv = vec![0; n];
    assert_eq!(
        gesv::<T>(n as i32, 1, &mut a, n as i32, &mut ipiv, &mut b, n as i32),
        3
    );
    assert_eq!(b, b0);
    // illegal
    let mut a = vec![T::of(1.0); 16];
    let mut b = vec![T::of(1.0); 16];
    let mut ipiv = vec![0; 4];
    assert_eq!(gesv::<T>(-1, 1, &mut a, 1, &mut ipiv, &mut b, 1), -1);
    assert_eq!(gesv::<T>(2, -1, &mut a, 2, &mut ipiv, &mut b, 2), -2);
    assert_eq!(gesv::<T>(3, 1, &mut a, 2, &mut ipiv, &mut b, 3), -4);
    assert_eq!(gesv::<T>(3, 1, &mut a, 3, &mut ipiv, &mut b, 2), -7);
    assert_eq!(gesv::<T>(0, 1, &mut a, 1, &mut ipiv, &mut b, 1), 0);
    assert!(a.iter().all(|&x| x == T::of(1.0)));
}
both!(
    gesv_singular_matrix_and_illegal_arguments_f64,
    gesv_singular_matrix_and_illegal_arguments_f32,
    gesv_singular_and_illegal
);

// --------------------------------------------------------------------------------- syevr

/// Clarabel's call sequence: 1-element work vectors, a query with lwork = liwork = -1, resize
/// to the answers, then the real call.  Returns (info, m, w, z).
fn syevr_like_clarabel<T: Prec>(
    jobz: u8,
    range: u8,
    uplo: u8,
    a: &mut [T],
    n: usize,
    lda: usize,
    ldz: usize,
    (vl, vu, il, iu): (f64, f64, i32, i32),
) -> (i32, i32, Vec<T>, Vec<T>) {
    let mut w = vec![T::of(SENTINEL); n.max(1)];
    let mut z = vec![T::of(SENTINEL); if jobz == b'V' { (ldz * n).max(1) } else { 1 }];
    let mut isuppz = vec![0i32; 2 * n.max(1)];
    let mut work = vec![T::of(1.0)];
    let mut iwork = vec![1i32];
    let (vl, vu) = (T::of(vl), T::of(vu));
    let (info, _) = syevr::<T>(
        jobz,
        range,
        uplo,
        n as i32,
        a,
        lda as i32,
        vl,
        vu,
        il,
        iu,
        &mut w,
        &mut z,
        ldz as i32,
        &mut isuppz,
        &mut work,
        -1,
        &mut iwork,
        -1,
    );
    assert_eq!(info, 0, "workspace query");
    let lwork = f(work[0]) as i32;
    let liwork = iwork[0];
    assert_eq!(lwork as usize, (26 * n).max(1), "optimal lwork");
    assert_eq!(liwork as usize, (10 * n).max(1), "optimal liwork");
    work.resize(lwork as usize, T::of(0.0));
    iwork.resize(liwork as usize, 0);
    let (info, m) = syevr::<T>(
        jobz,
        range,
        uplo,
        n as i32,
        a,
        lda as i32,
        vl,
        vu,
        il,
        iu,
        &mut w,
        &mut z,
        ldz as i32,
        &mut isuppz,
        &mut work,
        lwork,
        &mut iwork,
        liwork,
    );
    if info == 0 && jobz == b'V' {
        for c in 0..m as usize {
            let col: Vec<f64> = (0..n).map(|i| f(z[i + c * ldz])).collect();
            let first = col.iter().position(|&x| x != 0.0).unwrap() + 1;
            let last = col.iter().rposition(|&x| x != 0.0).unwrap() + 1;
            assert_eq!(
                (isuppz[2 * c] as usize, isuppz[2 * c + 1] as usize),
                (first, last),
                "isuppz"
            );
        }
    }
    (info, m, w, z)
}

fn syevr_all_options<T: Prec>() {
    let mut r = rng(105);
    for &n in &[1usize, 2, 4, 5, 9, 24] {
        let s = rounded::<T>(&rand_symmetric(&mut r, n));
        let want = ref_eigenvalues(&s);
        let spread = want[n - 1] - want[0];
        for &uplo in &[b'U', b'L', b'l'] {
            for &jobz in &[b'N', b'V'] {
                // selections: all; indices 2..n-1 (or 1..1); a value interval holding some
                let (il, iu) = if n >= 3 { (2, n as i32 - 1) } else { (1, 1) };
                let (vl, vu) = (
                    want[0] + 0.3 * spread - 1e-3,
                    want[n - 1] - 0.2 * spread + 1e-3,
                );
                let (vl, vu) = if n == 1 {
                    (want[0] - 1.0, want[0] + 1.0)
                } else {
                    (vl, vu)
                };
                for &range in &[b'A', b'I', b'V'] {
                    let lda = n + 2;
                    let ldz = n + 1;
                    let mut a = store_triangle::<T>(&s, uplo, lda);
                    let a0 = a.clone();
                    let (info, m, w, z) = syevr_like_clarabel::<T>(
                        jobz,
                        range,
                        uplo,
                        &mut a,
                        n,
                        lda,
                        ldz,
                        (vl, vu, il, iu),
                    );
                    let what = format!(
                        "syevr {} n={n} {} {} {}",
                        T::NAME,
                        jobz as char,
                        range as char,
                        uplo as char
                    );
                    assert_eq!(info, 0, "{what}");
                    let sel: Vec<usize> = match range {
                        b'A' => (0..n).collect(),
                        b'I' => (il as usize - 1..iu as usize).collect(),
                        _ => (0..n).filter(|&i| want[i] > vl && want[i] <= vu).collect(),
                    };
                    assert_eq!(m as usize, sel.len(), "{what}: M");
                    let tol = T::TOL * 10.0 * n as f64;
                    for (o, &i) in sel.iter().enumerate() {
                        assert!(
                            (f(w[o]) - want[i]).abs() <= tol,
                            "{what}: w[{o}] {} vs {}",
                            f(w[o]),
                            want[i]
                        );
                    }
                    for o in 1..m as usize {
                        assert!(f(w[o - 1]) <= f(w[o]), "{what}: not ascending");
                    }
                    // A is read only in its triangle (NaN elsewhere did not leak) and not changed
                    assert_eq!(
                        a.iter().map(|&x| f(x).to_bits()).collect::<Vec<_>>(),
                        a0.iter().map(|&x| f(x).to_bits()).collect::<Vec<_>>()
                    );
                    if jobz == b'V' {
                        let zm = load(&z, n, m as usize, ldz);
                        assert_padding(&z, n, m as usize, ldz, &what);
                        assert_orthonormal_columns(&zm, tol, &what);
                        // S z = λ z, checked with the independent reference S
                        let lam = DMatrix::from_fn(m as usize, 1, |o, _| f(w[o]));
                        let resid =
                            &s * &zm - DMatrix::from_fn(n, m as usize, |i, c| zm[(i, c)] * lam[c]);
                        assert!(resid.amax() <= tol, "{what}: residual {}", resid.amax());
                    }
                }
            }
        }
    }
}
both!(
    syevr_matches_nalgebra_all_options_f64,
    syevr_matches_nalgebra_all_options_f32,
    syevr_all_options
);

#[test]
fn syevr_clarabel_4x4_example_and_degenerate_spectra() {
    // Clarabel's own eigen test: spectrum {−1, −1, 8, 9}
    let s = DMatrix::from_row_slice(
        4,
        4,
        &[
            3., 2., 4., 0., 2., 0., 2., 0., 4., 2., 3., 0., 0., 0., 0., 9.,
        ],
    );
    let mut a = store_triangle::<f64>(&s, b'U', 4);
    let (info, m, w, z) =
        syevr_like_clarabel::<f64>(b'V', b'A', b'U', &mut a, 4, 4, 4, (0.0, 0.0, 0, 0));
    assert_eq!((info, m), (0, 4));
    for (got, want) in w.iter().zip([-1.0, -1.0, 8.0, 9.0]) {
        assert!((got - want).abs() < 1e-12);
    }
    let zm = load(&z, 4, 4, 4);
    let lam = DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(&w));
    assert_close(&(&zm * lam * zm.transpose()), &s, 1e-12, "reconstruction");
    // identity (all eigenvalues equal), zero matrix, diagonal with huge range
    for s in [
        DMatrix::<f64>::identity(6, 6),
        DMatrix::<f64>::zeros(5, 5),
        DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![
            1e8, -3.0, 1e-8, 0.0, 2.0,
        ])),
    ] {
        let n = s.nrows();
        let mut a = store_triangle::<f64>(&s, b'L', n);
        let (info, m, w, z) =
            syevr_like_clarabel::<f64>(b'V', b'A', b'L', &mut a, n, n, n, (0.0, 0.0, 0, 0));
        assert_eq!((info, m as usize), (0, n));
        let want = ref_eigenvalues(&s);
        for i in 0..n {
            assert!((w[i] - want[i]).abs() <= 1e-12 * s.amax().max(1.0));
        }
        assert_orthonormal_columns(&load(&z, n, n, n), 1e-12, "degenerate");
    }
}

fn syevr_edge_and_illegal<T: Prec>() {
    let one = T::of(1.0);
    let mut w = vec![one; 8];
    let mut z = vec![one; 64];
    let mut isuppz = vec![0; 16];
    let mut work = vec![one; 26 * 4];
    let mut iwork = vec![0; 40];
    let mut a = vec![one; 16];
    // n = 0: M = 0, INFO = 0; the query answers 1 and 1
    let (info, m) = syevr::<T>(
        b'V',
        b'A',
        b'U',
        0,
        &mut a,
        1,
        one,
        one,
        1,
        0,
        &mut w,
        &mut z,
        1,
        &mut isuppz,
        &mut work,
        -1,
        &mut iwork,
        -1,
    );
    assert_eq!(info, 0);
    assert_eq!((f(work[0]), iwork[0]), (1.0, 1));
    let (info, m2) = syevr::<T>(
        b'V',
        b'A',
        b'U',
        0,
        &mut a,
        1,
        one,
        one,
        1,
        0,
        &mut w,
        &mut z,
        1,
        &mut isuppz,
        &mut work,
        1,
        &mut iwork,
        1,
    );
    assert_eq!((info, m2), (0, 0));
    let _ = m;
    // n = 1, RANGE = 'V' excluding / including the value (half-open interval (VL, VU])
    let mut a1 = vec![T::of(2.0)];
    let (info, m) = syevr::<T>(
        b'V',
        b'V',
        b'L',
        1,
        &mut a1,
        1,
        T::of(2.0),
        T::of(3.0),
        0,
        0,
        &mut w,
        &mut z,
        1,
        &mut isuppz,
        &mut work,
        26,
        &mut iwork,
        10,
    );
    assert_eq!((info, m), (0, 0));
    let (info, m) = syevr::<T>(
        b'V',
        b'V',
        b'L',
        1,
        &mut a1,
        1,
        T::of(1.0),
        T::of(2.0),
        0,
        0,
        &mut w,
        &mut z,
        1,
        &mut isuppz,
        &mut work,
        26,
        &mut iwork,
        10,
    );
    assert_eq!((info, m), (0, 1));
    assert_eq!((f(w[0]), f(z[0]), isuppz[0], isuppz[1]), (2.0, 1.0, 1, 1));
    // illegal arguments, in dsyevr's numbering
    let n = 4;
    take_last_error();
    let call = |jobz: u8,
                range: u8,
                uplo: u8,
                n: i32,
                lda: i32,
                vl: f64,
                vu: f64,
                il: i32,
                iu: i32,
                ldz: i32,
                lwork: i32,
                liwork: i32| {
        let mut a = vec![one; 16];
        let mut w = vec![one; 8];
        let mut z = vec![one; 64];
        let mut isuppz = vec![0; 16];
        let mut work = vec![one; 26 * 4];
        let mut iwork = vec![0; 40];
        syevr::<T>(
            jobz,
            range,
            uplo,
            n,
            &mut a,
            lda,
            T::of(vl),
            T::of(vu),
            il,
            iu,
            &mut w,
            &mut z,
            ldz,
            &mut isuppz,
            &mut work,
            lwork,
            &mut iwork,
            liwork,
        )
        .0
    };
    assert_eq!(call(b'X', b'A', b'U', n, 4, 0.0, 0.0, 0, 0, 4, 104, 40), -1);
    assert_eq!(call(b'V', b'X', b'U', n, 4, 0.0, 0.0, 0, 0, 4, 104, 40), -2);
    assert_eq!(call(b'V', b'A', b'X', n, 4, 0.0, 0.0, 0, 0, 4, 104, 40), -3);
    assert_eq!(
        call(b'V', b'A', b'U', -1, 4, 0.0, 0.0, 0, 0, 4, 104, 40),
        -4
    );
    assert_eq!(call(b'V', b'A', b'U', n, 3, 0.0, 0.0, 0, 0, 4, 104, 40), -6);
    assert_eq!(call(b'V', b'V', b'U', n, 4, 1.0, 1.0, 0, 0, 4, 104, 40), -8);
    assert_eq!(call(b'V', b'I', b'U', n, 4, 0.0, 0.0, 0, 2, 4, 104, 40), -9);
    assert_eq!(call(b'V', b'I', b'U', n, 4, 0.0, 0.0, 5, 5, 4, 104, 40), -9);
    assert_eq!(
        call(b'V', b'I', b'U', n, 4, 0.0, 0.0, 3, 2, 4, 104, 40),
        -10
    );
    assert_eq!(
        call(b'V', b'I', b'U', n, 4, 0.0, 0.0, 1, 5, 4, 104, 40),
        -10
    );
    assert_eq!(
        call(b'V', b'A', b'U', n, 4, 0.0, 0.0, 0, 0, 3, 104, 40),
        -15
    );
    assert_eq!(
        call(b'N', b'A', b'U', n, 4, 0.0, 0.0, 0, 0, 0, 104, 40),
        -15
    );
    assert_eq!(
        call(b'N', b'A', b'U', n, 4, 0.0, 0.0, 0, 0, 1, 104, 40),
        0,
        "JOBZ = N needs only LDZ ≥ 1"
    );
    assert_eq!(
        call(b'V', b'A', b'U', n, 4, 0.0, 0.0, 0, 0, 4, 103, 40),
        -18
    );
    assert_eq!(
        call(b'V', b'A', b'U', n, 4, 0.0, 0.0, 0, 0, 4, 104, 39),
        -20
    );
    assert!(take_last_error().is_some());
    // non-finite input: INFO > 0, no panic
    let s = DMatrix::from_fn(
        4,
        4,
        |i, j| if i == 1 && j == 2 { f64::INFINITY } else { 1.0 },
    );
    let mut a = store_triangle::<T>(&s, b'U', 4);
    let (info, _, _, _) =
        syevr_like_clarabel::<T>(b'N', b'A', b'U', &mut a, 4, 4, 4, (0.0, 0.0, 0, 0));
    assert!(info > 0);
}
both!(
    syevr_edge_cases_and_illegal_arguments_f64,
    syevr_edge_cases_and_illegal_arguments_f32,
    syevr_edge_and_illegal
);

// ---------------------------------------------------------------------------- gesvd/gesdd

/// Checks singular values against nalgebra (descending, non-negative).
fn check_s<T: Prec>(s: &[T], a: &DMatrix<f64>, what: &str) {
    let want = ref_singular_values(a);
    let tol = T::TOL * 10.0 * (a.nrows().max(a.ncols()) as f64) * want[0].max(1.0);
    for (i, &wv) in want.iter().enumerate() {
        assert!(
            (f(s[i]) - wv).abs() <= tol,
            "{what}: s[{i}] {} vs {wv}",
            f(s[i])
        );
        assert!(f(s[i]) >= 0.0);
        if i > 0 {
            assert!(f(s[i - 1]) >= f(s[i]), "{what}: not descending");
        }
    }
}

/// Checks A = U[:, :k] Σ Vᵀ[:k, :] and orthonormality of whatever was returned.
fn check_factors(
    a: &DMatrix<f64>,
    s: &[f64],
    u: &DMatrix<f64>,
    vt: &DMatrix<f64>,
    tol: f64,
    what: &str,
) {
    let k = s.len();
    assert_orthonormal_columns(u, tol, &format!("{what}: U"));
    assert_orthonormal_columns(&vt.transpose(), tol, &format!("{what}: V"));
    let us = DMatrix::from_fn(a.nrows(), k, |i, c| u[(i, c)] * s[c]);
    let rec = us * vt.rows(0, k);
    assert_close(&rec, a, tol, &format!("{what}: reconstruction"));
}

fn rank_deficient(
    r: &mut rand_chacha::ChaCha8Rng,
    m: usize,
    n: usize,
    rank: usize,
) -> DMatrix<f64> {
    let x = DMatrix::from_fn(m, rank, |_, _| rand::Rng::gen_range(r, -1.0..1.0));
    let y = DMatrix::from_fn(rank, n, |_, _| rand::Rng::gen_range(r, -1.0..1.0));
    x * y
}

/// The test matrices: tall, wide, square, rank-deficient, a single row/column.
fn svd_inputs<T: Prec>(r: &mut rand_chacha::ChaCha8Rng) -> Vec<DMatrix<f64>> {
    let mut v = Vec::new();
    for &(m, n) in &[
        (1, 1),
        (4, 4),
        (7, 3),
        (3, 7),
        (1, 5),
        (6, 1),
        (12, 12),
        (20, 9),
    ] {
        v.push(rounded::<T>(&DMatrix::from_fn(m, n, |_, _| {
            rand::Rng::gen_range(r, -1.0..1.0)
        })));
    }
    v.push(rounded::<T>(&rank_deficient(r, 6, 5, 2)));
    v.push(rounded::<T>(&rank_deficient(r, 4, 8, 1)));
    v.push(DMatrix::zeros(3, 5));
    v
}

/// Runs gesvd with a workspace query first (as Clarabel does); returns (info, a, s, u, vt)
/// storage with ld = rows + 2 for A, U, VT.
fn gesvd_like_clarabel<T: Prec>(
    jobu: u8,
    jobvt: u8,
    am: &DMatrix<f64>,
) -> (i32, Vec<T>, Vec<T>, Vec<T>, Vec<T>, usize, usize, usize) {
    let (m, n) = am.shape();
    let k = m.min(n);
    let lda = m + 2;
    let ucols = if jobu == b'A' { m } else { k };
    let vtrows = if jobvt == b'A' { n } else { k };
    let ldu = m + 2;
    let ldvt = vtrows + 2;
    let mut a = store::<T>(am, lda);
    let mut s = vec![T::of(SENTINEL); k.max(1)];
    let mut u = vec![T::of(SENTINEL); (ldu * ucols).max(1)];
    let mut vt = vec![T::of(SENTINEL); (ldvt * n).max(1)];
    let mut work = vec![T::of(1.0)];
    let info = gesvd::<T>(
        jobu,
        jobvt,
        m as i32,
        n as i32,
        &mut a,
        lda as i32,
        &mut s,
        &mut u,
        ldu as i32,
        &mut vt,
        ldvt as i32,
        &mut work,
        -1,
    );
    assert_eq!(info, 0, "query");
    let lwork = f(work[0]) as usize;
    let minwrk = (3 * k + m.max(n)).max(5 * k).max(1);
    assert_eq!(lwork, minwrk, "gesvd optimal lwork");
    work.resize(lwork, T::of(0.0));
    let info = gesvd::<T>(
        jobu,
        jobvt,
        m as i32,
        n as i32,
        &mut a,
        lda as i32,
        &mut s,
        &mut u,
        ldu as i32,
        &mut vt,
        ldvt as i32,
        &mut work,
        lwork as i32,
    );
    (info, a, s, u, vt, lda, ldu, ldvt)
}

fn gesvd_all_options<T: Prec>() {
    let mut r = rng(106);
    let jobs = [b'A', b'S', b'O', b'N'];
    for am in svd_inputs::<T>(&mut r) {
        let (m, n) = am.shape();
        let k = m.min(n);
        for &ju in &jobs {
            for &jv in &jobs {
                if ju == b'O' && jv == b'O' {
                    continue;
                }
                let (info, a, s, u, vt, lda, ldu, ldvt) = gesvd_like_clarabel::<T>(ju, jv, &am);
                let what = format!("gesvd {} {m}x{n} {} {}", T::NAME, ju as char, jv as char);
                assert_eq!(info, 0, "{what}");
                check_s(&s, &am, &what);
                let sv: Vec<f64> = s[..k].iter().map(|&x| f(x)).collect();
                let tol = T::TOL * 20.0 * (m.max(n) as f64);
                let ucols = if ju == b'A' { m } else { k };
                let umat = match ju {
                    b'A' | b'S' => Some(load(&u, m, ucols, ldu)),
                    b'O' => Some(load(&a, m, k, lda)),
                    _ => None,
                };
                let vtrows = if jv == b'A' { n } else { k };
                let vmat = match jv {
                    b'A' | b'S' => Some(load(&vt, vtrows, n, ldvt)),
                    b'O' => Some(load(&a, k, n, lda)),
                    _ => None,
                };
                if let Some(um) = &umat {
                    assert_orthonormal_columns(um, tol, &format!("{what}: U"));
                }
                if let Some(vm) = &vmat {
                    assert_orthonormal_columns(&vm.transpose(), tol, &format!("{what}: V"));
                }
                match (&umat, &vmat) {
                    (Some(um), Some(vm)) => check_factors(&am, &sv, um, vm, tol, &what),
                    (Some(um), None) => {
                        // Uᵀ A = Σ Vᵀ has rows of norm σ_i
                        let uta = um.columns(0, k).transpose() * &am;
                        for i in 0..k {
                            assert!(
                                (uta.row(i).norm() - sv[i]).abs() <= tol * sv[0].max(1.0),
                                "{what}"
                            );
                        }
                    }
                    (None, Some(vm)) => {
                        let av = &am * vm.rows(0, k).transpose();
                        for i in 0..k {
                            assert!(
                                (av.column(i).norm() - sv[i]).abs() <= tol * sv[0].max(1.0),
                                "{what}"
                            );
                        }
                    }
                    (None, None) => {}
                }
                if ju != b'N' && ju != b'O' {
                    assert_padding(&u, m, ucols, ldu, &what);
                }
                if jv != b'N' && jv != b'O' {
                    assert_padding(&vt, vtrows, n, ldvt, &what);
                }
                assert_padding(&a, m, n, lda, &what);
            }
        }
    }
}
both!(
    gesvd_matches_nalgebra_all_job_options_f64,
    gesvd_matches_nalgebra_all_job_options_f32,
    gesvd_all_options
);

fn gesvd_illegal<T: Prec>() {
    let call = |ju: u8, jv: u8, m: i32, n: i32, lda: i32, ldu: i32, ldvt: i32, lwork: i32| {
        let mut a = vec![T::of(1.0); 64];
        let mut s = vec![T::of(1.0); 8];
        let mut u = vec![T::of(1.0); 64];
        let mut vt = vec![T::of(1.0); 64];
        let mut work = vec![T::of(1.0); 64];
        gesvd::<T>(
            ju, jv, m, n, &mut a, lda, &mut s, &mut u, ldu, &mut vt, ldvt, &mut work, lwork,
        )
    };
    // 4×3: minwrk = max(3·3 + 4, 5·3) = 15
    assert_eq!(call(b'X', b'S', 4, 3, 4, 4, 3, 15), -1);
    assert_eq!(call(b'S', b'X', 4, 3, 4, 4, 3, 15), -2);
    assert_eq!(call(b'O', b'O', 4, 3, 4, 4, 3, 15), -2);
    assert_eq!(call(b'S', b'S', -4, 3, 4, 4, 3, 15), -3);
    assert_eq!(call(b'S', b'S', 4, -3, 4, 4, 3, 15), -4);
    assert_eq!(call(b'S', b'S', 4, 3, 3, 4, 3, 15), -6);
    assert_eq!(call(b'S', b'S', 4, 3, 4, 3, 3, 15), -9);
    assert_eq!(call(b'A', b'S', 4, 3, 4, 3, 3, 15), -9);
    assert_eq!(
        call(b'N', b'S', 4, 3, 4, 1, 3, 15),
        0,
        "JOBU = N needs only LDU ≥ 1"
    );
    assert_eq!(call(b'S', b'S', 4, 3, 4, 4, 2, 15), -11);
    assert_eq!(call(b'S', b'A', 3, 4, 3, 3, 3, 15), -11);
    assert_eq!(call(b'S', b'S', 4, 3, 4, 4, 3, 14), -13);
    assert_eq!(call(b'S', b'S', 4, 0, 4, 4, 1, 1), 0, "empty matrix");
    // non-finite input: INFO > 0, no panic
    let mut a = vec![T::of(1.0); 16];
    a[5] = T::of(f64::NAN);
    let mut s = vec![T::of(0.0); 4];
    let mut u = vec![T::of(0.0); 16];
    let mut vt = vec![T::of(0.0); 16];
    let mut work = vec![T::of(0.0); 64];
    assert!(
        gesvd::<T>(b'S', b'S', 4, 4, &mut a, 4, &mut s, &mut u, 4, &mut vt, 4, &mut work, 64) > 0
    );
}
both!(
    gesvd_illegal_arguments_and_nan_f64,
    gesvd_illegal_arguments_and_nan_f32,
    gesvd_illegal
);

fn gesdd_minwrk(jobz: u8, m: usize, n: usize) -> usize {
    let (mn, mx) = (m.min(n), m.max(n));
    if mn == 0 {
        return 1;
    }
    match jobz {
        b'N' => 3 * mn + mx.max(7 * mn),
        b'O' => 3 * mn + mx.max(5 * mn * mn + 4 * mn),
        b'S' => 4 * mn * mn + 7 * mn,
        _ => 4 * mn * mn + 6 * mn + mx,
    }
}

fn gesdd_all_options<T: Prec>() {
    let mut r = rng(107);
    for am in svd_inputs::<T>(&mut r) {
        let (m, n) = am.shape();
        let k = m.min(n);
        for &jobz in &[b'A', b'S', b'O', b'N'] {
            let what = format!("gesdd {} {m}x{n} {}", T::NAME, jobz as char);
            let lda = m + 1;
            let (ucols, vtrows) = match jobz {
                b'A' => (m, n),
                b'S' => (k, k),
                b'O' if m >= n => (0, n),
                b'O' => (m, 0),
                _ => (0, 0),
            };
            let ldu = m + 3;
            let ldvt = vtrows.max(1) + 1;
            let mut a = store::<T>(&am, lda);
            let mut s = vec![T::of(SENTINEL); k.max(1)];
            let mut u = vec![T::of(SENTINEL); (ldu * ucols).max(1)];
            let mut vt = vec![T::of(SENTINEL); (ldvt * n).max(1)];
            let mut iwork = vec![0i32; 8 * k.max(1)];
            // Clarabel's sequence: query, resize, call
            let mut work = vec![T::of(1.0)];
            let info = gesdd::<T>(
                jobz,
                m as i32,
                n as i32,
                &mut a,
                lda as i32,
                &mut s,
                &mut u,
                ldu as i32,
                &mut vt,
                ldvt as i32,
                &mut work,
                -1,
                &mut iwork,
            );
            assert_eq!(info, 0, "{what}: query");
            let lwork = f(work[0]) as usize;
            assert_eq!(lwork, gesdd_minwrk(jobz, m, n), "{what}: lwork");
            work.resize(lwork, T::of(0.0));
            let info = gesdd::<T>(
                jobz,
                m as i32,
                n as i32,
                &mut a,
                lda as i32,
                &mut s,
                &mut u,
                ldu as i32,
                &mut vt,
                ldvt as i32,
                &mut work,
                lwork as i32,
                &mut iwork,
            );
            assert_eq!(info, 0, "{what}");
            check_s(&s, &am, &what);
            let sv: Vec<f64> = s[..k].iter().map(|&x| f(x)).collect();
            let tol = T::TOL * 20.0 * (m.max(n) as f64);
            let (um, vm) = match jobz {
                b'A' | b'S' => (load(&u, m, ucols, ldu), load(&vt, vtrows, n, ldvt)),
                b'O' if m >= n => (load(&a, m, n, lda), load(&vt, n, n, ldvt)),
                b'O' => (load(&u, m, m, ldu), load(&a, m, n, lda)),
                _ => continue,
            };
            check_factors(&am, &sv, &um, &vm, tol, &what);
            if ucols > 0 {
                assert_padding(&u, m, ucols, ldu, &what);
            }
            if vtrows > 0 {
                assert_padding(&vt, vtrows, n, ldvt, &what);
            }
            assert_padding(&a, m, n, lda, &what);
        }
    }
}
both!(
    gesdd_matches_nalgebra_all_jobz_options_f64,
    gesdd_matches_nalgebra_all_jobz_options_f32,
    gesdd_all_options
);

fn gesdd_illegal<T: Prec>() {
    let call = |jobz: u8, m: i32, n: i32, lda: i32, ldu: i32, ldvt: i32, lwork: i32, nan: bool| {
        let mut a = vec![T::of(1.0); 64];
        if nan {
            a[3] = T::of(f64::NAN);
        }
        let mut s = vec![T::of(1.0); 8];
        let mut u = vec![T::of(1.0); 64];
        let mut vt = vec![T::of(1.0); 64];
        let mut work = vec![T::of(1.0); 256];
        let mut iwork = vec![0; 64];
        gesdd::<T>(
            jobz, m, n, &mut a, lda, &mut s, &mut u, ldu, &mut vt, ldvt, &mut work, lwork,
            &mut iwork,
        )
    };
    // 4×3 'S': minwrk = 4·9 + 21 = 57
    assert_eq!(call(b'X', 4, 3, 4, 4, 3, 57, false), -1);
    assert_eq!(call(b'S', -4, 3, 4, 4, 3, 57, false), -2);
    assert_eq!(call(b'S', 4, -3, 4, 4, 3, 57, false), -3);
    assert_eq!(call(b'S', 4, 3, 3, 4, 3, 57, false), -5);
    assert_eq!(call(b'S', 4, 3, 4, 3, 3, 57, false), -8);
    assert_eq!(
        call(b'O', 3, 4, 3, 2, 3, 200, false),
        -8,
        "'O' with m < n needs LDU ≥ m"
    );
    assert_eq!(
        call(b'O', 4, 3, 4, 1, 3, 200, false),
        0,
        "'O' with m ≥ n needs no U"
    );
    assert_eq!(call(b'S', 4, 3, 4, 4, 2, 57, false), -10);
    assert_eq!(call(b'A', 3, 4, 3, 3, 3, 200, false), -10);
    assert_eq!(call(b'O', 4, 3, 4, 4, 2, 200, false), -10);
    assert_eq!(call(b'S', 4, 3, 4, 4, 3, 56, false), -12);
    assert_eq!(call(b'N', 4, 3, 4, 1, 1, 3 * 3 + 21, false), 0);
    assert_eq!(call(b'N', 4, 3, 4, 1, 1, 3 * 3 + 20, false), -12);
    // NaN entry: INFO = -4 (LAPACK ≥ 3.7), without an XERBLA report
    take_last_error();
    assert_eq!(call(b'S', 4, 3, 4, 4, 3, 57, true), -4);
    assert_eq!(take_last_error(), None);
    assert_eq!(call(b'S', 0, 3, 1, 1, 1, 1, false), 0, "empty matrix");
}
both!(
    gesdd_illegal_arguments_and_nan_f64,
    gesdd_illegal_arguments_and_nan_f32,
    gesdd_illegal
);

#[test]
fn f32_workspace_sizes_round_up() {
    // 2^24 + 1 is not representable in f32; the reported size must not be smaller.
    // gesvd minwrk for m = n = k: max(3k + k, 5k) = 5k; pick k so that 5k > 2^24 is odd.
    // (No real computation: a query only.)
    let k: i32 = 3_355_445; // 5k = 16_777_225 = 2^24 + 9
    let mut work = [0.0f32];
    let mut info = 0;
    let job = b'N' as std::os::raw::c_char;
    let mut dummy = [0.0f32];
    unsafe {
        pecert_lapack::sgesvd_(
            &job,
            &job,
            &k,
            &k,
            dummy.as_mut_ptr(),
            &k,
            dummy.as_mut_ptr(),
            dummy.as_mut_ptr(),
            &1,
            dummy.as_mut_ptr(),
            &1,
            work.as_mut_ptr(),
            &-1,
            &mut info,
        )
    };
    assert_eq!(info, 0);
    assert!(work[0] as f64 >= 16_777_225.0, "{}", work[0]);
}

// ------------------------------------------------------------------------- stress tests

/// Hard cases for symmetric eigensolvers and SVDs (nalgebra 0.33's own solvers get some of
/// these wrong): random, low-rank PSD, three-valued spectra with high multiplicity (exactly
/// known), and small-integer matrices.  Returns (matrix, known ascending spectrum if any).
fn hard_symmetric(
    r: &mut rand_chacha::ChaCha8Rng,
    n: usize,
    kind: usize,
) -> (DMatrix<f64>, Option<Vec<f64>>) {
    use rand::Rng;
    match kind {
        0 => (rand_symmetric(r, n), None),
        1 => {
            let rank = r.gen_range(1..=n);
            let x = DMatrix::from_fn(n, rank, |_, _| r.gen_range(-1.0..1.0));
            (&x * x.transpose(), None)
        }
        2 => {
            let q = DMatrix::from_fn(n, n, |_, _| r.gen_range(-1.0..1.0))
                .qr()
                .q();
            let d: Vec<f64> = (0..n).map(|i| (i % 3) as f64 - 1.0).collect();
            let m = &q
                * DMatrix::from_diagonal(&nalgebra::DVector::from_vec(d.clone()))
                * q.transpose();
            (m, Some(sorted(d)))
        }
        _ => {
            let b = DMatrix::from_fn(n, n, |_, _| r.gen_range(-2i32..3) as f64);
            (&b + b.transpose(), None)
        }
    }
}

#[test]
fn syevr_stress_degenerate_spectra() {
    let mut r = rng(201);
    for trial in 0..800 {
        let n = 1 + trial % 12;
        let kind = (trial / 12) % 4;
        let (s, known) = hard_symmetric(&mut r, n, kind);
        let mut a = store_triangle::<f64>(&s, b'U', n);
        let (info, m, w, z) =
            syevr_like_clarabel::<f64>(b'V', b'A', b'U', &mut a, n, n, n, (0.0, 0.0, 0, 0));
        let what = format!("trial {trial} kind {kind} n {n}");
        assert_eq!((info, m as usize), (0, n), "{what}");
        let zm = load(&z, n, n, n);
        let scale = s.amax().max(1e-300);
        assert_orthonormal_columns(&zm, 1e-13, &what);
        let resid =
            &s * &zm - &zm * DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(&w));
        assert!(
            resid.amax() <= 1e-13 * scale,
            "{what}: residual {:e}",
            resid.amax()
        );
        if let Some(d) = known {
            for i in 0..n {
                assert!(
                    (w[i] - d[i]).abs() < 1e-13,
                    "{what}: w[{i}] = {} vs {}",
                    w[i],
                    d[i]
                );
            }
        }
        // values only agree with values + vectors
        let mut a = store_triangle::<f64>(&s, b'L', n);
        let (info, _, w2, _) =
            syevr_like_clarabel::<f64>(b'N', b'A', b'L', &mut a, n, n, n, (0.0, 0.0, 0, 0));
        assert_eq!(info, 0);
        for i in 0..n {
            assert!((w[i] - w2[i]).abs() <= 1e-13 * scale, "{what}");
        }
    }
}

#[test]
fn svd_stress_rank_deficient_and_degenerate() {
    use rand::Rng;
    let mut r = rng(202);
    for trial in 0..600 {
        let (m, n) = (r.gen_range(1..10), r.gen_range(1..10));
        let k = m.min(n);
        let am = match trial % 4 {
            0 => DMatrix::from_fn(m, n, |_, _| r.gen_range(-1.0..1.0)),
            1 => {
                let rank = r.gen_range(1..=k);
                rank_deficient(&mut r, m, n, rank)
            }
            2 => DMatrix::from_fn(m, n, |_, _| r.gen_range(-1i32..2) as f64),
            _ => {
                // orthogonal factors around a spectrum with repeated and zero values
                let qu = DMatrix::from_fn(m, m, |_, _| r.gen_range(-1.0..1.0))
                    .qr()
                    .q();
                let qv = DMatrix::from_fn(n, n, |_, _| r.gen_range(-1.0..1.0))
                    .qr()
                    .q();
                let sig = DMatrix::from_fn(
                    m,
                    n,
                    |i, j| if i == j { [2.0, 2.0, 0.0][i % 3] } else { 0.0 },
                );
                qu * sig * qv.transpose()
            }
        };
        let want_fro = am.norm();
        for &jobz in &[b'A', b'S'] {
            let what = format!("trial {trial} {m}x{n} {}", jobz as char);
            let (ucols, vtrows) = if jobz == b'A' { (m, n) } else { (k, k) };
            let mut a = store::<f64>(&am, m);
            let mut s = vec![0.0; k];
            let mut u = vec![0.0; m * ucols];
            let mut vt = vec![0.0; vtrows * n];
            let mut work = vec![0.0; gesdd_minwrk(jobz, m, n)];
            let mut iwork = vec![0; 8 * k];
            let lwork = work.len() as i32;
            let info = gesdd::<f64>(
                jobz,
                m as i32,
                n as i32,
                &mut a,
                m as i32,
                &mut s,
                &mut u,
                m as i32,
                &mut vt,
                vtrows as i32,
                &mut work,
                lwork,
                &mut iwork,
            );
            assert_eq!(info, 0, "{what}");
            let (um, vm) = (load(&u, m, ucols, m), load(&vt, vtrows, n, vtrows));
            check_factors(&am, &s, &um, &vm, 1e-13, &what);
            let fro = s.iter().map(|x| x * x).sum::<f64>().sqrt();
            assert!(
                (fro - want_fro).abs() <= 1e-13 * want_fro.max(1.0),
                "{what}: Σσ² ≠ ‖A‖²"
            );
            for i in 1..k {
                assert!(s[i - 1] >= s[i] && s[i] >= 0.0, "{what}: order");
            }
            // gesvd agrees
            let mut a = store::<f64>(&am, m);
            let mut s2 = vec![0.0; k];
            let mut work = vec![0.0; (3 * k + m.max(n)).max(5 * k)];
            let lwork = work.len() as i32;
            let info = gesvd::<f64>(
                b'N', b'N', m as i32, n as i32, &mut a, m as i32, &mut s2, &mut u, 1, &mut vt, 1,
                &mut work, lwork,
            );
            assert_eq!(info, 0);
            for i in 0..k {
                assert!((s[i] - s2[i]).abs() <= 1e-13 * s[0].max(1.0), "{what}");
            }
        }
    }
}

#[test]
fn larger_problems_and_extreme_scaling() {
    let mut r = rng(203);
    // a 60×60 eigenproblem and a 70×45 SVD
    let s = rand_symmetric(&mut r, 60);
    let mut a = store_triangle::<f64>(&s, b'L', 60);
    let (info, m, w, z) =
        syevr_like_clarabel::<f64>(b'V', b'A', b'L', &mut a, 60, 60, 60, (0.0, 0.0, 0, 0));
    assert_eq!((info, m), (0, 60));
    let zm = load(&z, 60, 60, 60);
    assert_orthonormal_columns(&zm, 1e-12, "60x60");
    let want = ref_eigenvalues(&s);
    for i in 0..60 {
        assert!((w[i] - want[i]).abs() < 1e-12);
    }
    let am = DMatrix::from_fn(70, 45, |_, _| rand::Rng::gen_range(&mut r, -1.0..1.0));
    for scale in [1.0, 1e150, 1e-150] {
        let am = &am * scale;
        let mut a = store::<f64>(&am, 70);
        let mut s = vec![0.0; 45];
        let mut u = vec![0.0; 70 * 45];
        let mut vt = vec![0.0; 45 * 45];
        let mut work = vec![0.0; gesdd_minwrk(b'S', 70, 45)];
        let mut iwork = vec![0; 8 * 45];
        let lwork = work.len() as i32;
        let info = gesdd::<f64>(
            b'S', 70, 45, &mut a, 70, &mut s, &mut u, 70, &mut vt, 45, &mut work, lwork, &mut iwork,
        );
        assert_eq!(info, 0);
        check_s(
            &s.iter().map(|x| x / scale).collect::<Vec<_>>(),
            &(&am / scale),
            "scaled",
        );
        assert_orthonormal_columns(&load(&u, 70, 45, 70), 1e-12, "scaled U");
    }
    // eigenvalues of the symmetric matrix scaled towards overflow and underflow
    for scale in [1e150, 1e-150] {
        let ss = &s * scale;
        let mut a = store_triangle::<f64>(&ss, b'U', 60);
        let (info, _, w, _) =
            syevr_like_clarabel::<f64>(b'N', b'A', b'U', &mut a, 60, 60, 60, (0.0, 0.0, 0, 0));
        assert_eq!(info, 0);
        for i in 0..60 {
            assert!((w[i] / scale - want[i]).abs() < 1e-12, "scale {scale:e}");
        }
    }
}
