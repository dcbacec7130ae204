//! Small SDPs with known optima, solved by Clarabel through this crate's BLAS/LAPACK symbols.
//!
//! Clarabel's PSD cone `PSDTriangleConeT(n)` holds `svec(S)`: the upper triangle of S column by
//! column (S11, S12, S22, S13, S23, S33, ...) with the off-diagonal entries multiplied by √2, so
//! that `svec(A)·svec(B) = tr(AB)` (see `mat_to_svec`/`svec_to_mat` in clarabel's
//! `algebra/dense/matrix_math.rs`).  Problems are in Clarabel's form
//! `min ½xᵀPx + qᵀx  s.t.  Ax + s = b,  s ∈ K`.
//!
//! Clarabel handles PSD blocks of size ≤ 3 with closed-form 2×2/3×3 code and only calls
//! `dsyevr`/`dpotrf`/`dpotrs`/`dgesdd` for blocks of size ≥ 4, so the tests use both.

#![allow(
    clippy::too_many_arguments,
    clippy::type_complexity,
    clippy::byte_char_slices
)]
#![allow(non_snake_case)]

extern crate pecert_lapack;

use clarabel::algebra::*;
use clarabel::solver::*;
use nalgebra::DMatrix;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const SQRT2: f64 = std::f64::consts::SQRT_2;

/// Number of svec entries of an n×n symmetric matrix.
fn tri(n: usize) -> usize {
    n * (n + 1) / 2
}

/// svec of a symmetric matrix (Clarabel's convention, see the module doc).
fn svec(m: &DMatrix<f64>) -> Vec<f64> {
    let n = m.nrows();
    let mut v = Vec::with_capacity(tri(n));
    for col in 0..n {
        for row in 0..=col {
            v.push(if row == col {
                m[(row, col)]
            } else {
                SQRT2 * m[(row, col)]
            });
        }
    }
    v
}

/// Inverse of [`svec`].
fn smat(v: &[f64], n: usize) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(n, n);
    let mut idx = 0;
    for col in 0..n {
        for row in 0..=col {
            if row == col {
                m[(row, col)] = v[idx];
            } else {
                m[(row, col)] = v[idx] / SQRT2;
                m[(col, row)] = v[idx] / SQRT2;
            }
            idx += 1;
        }
    }
    m
}

/// A dense `CscMatrix` from a row-major `Vec<Vec<f64>>` (rows × cols), dropping zeros.
fn csc(rows: &[Vec<f64>], ncols: usize) -> CscMatrix<f64> {
    let m = rows.len();
    let mut colptr = vec![0usize];
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    for j in 0..ncols {
        for (i, row) in rows.iter().enumerate() {
            if row[j] != 0.0 {
                rowval.push(i);
                nzval.push(row[j]);
            }
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(m, ncols, colptr, rowval, nzval)
}

fn random_symmetric(n: usize, seed: u64) -> DMatrix<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let b = DMatrix::from_fn(n, n, |_, _| rng.gen_range(-1.0..1.0));
    (&b + b.transpose()) * 0.5
}

fn sorted_eigenvalues(m: &DMatrix<f64>) -> Vec<f64> {
    let mut e: Vec<f64> = m
        .clone()
        .symmetric_eigen()
        .eigenvalues
        .iter()
        .copied()
        .collect();
    e.sort_by(|a, b| a.partial_cmp(b).unwrap());
    e
}

fn settings() -> DefaultSettings<f64> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .build()
        .unwrap()
}

/// Solves and returns (status, primal cost, x).
fn solve(
    P: &CscMatrix<f64>,
    q: &[f64],
    A: &CscMatrix<f64>,
    b: &[f64],
    cones: &[SupportedConeT<f64>],
) -> (SolverStatus, f64, Vec<f64>) {
    let mut solver = DefaultSolver::new(P, q, A, b, cones, settings()).unwrap();
    solver.solve();
    (
        solver.solution.status,
        solver.info.cost_primal,
        solver.solution.x.clone(),
    )
}

/// `min t  s.t.  tI − M ⪰ 0`: the optimum is λ_max(M).
fn lambda_max_sdp(m: &DMatrix<f64>) -> (SolverStatus, f64, Vec<f64>) {
    let n = m.nrows();
    let eye = svec(&DMatrix::identity(n, n));
    // s = svec(tI − M) = b − A x with x = [t]:  A = −svec(I), b = −svec(M)
    let rows: Vec<Vec<f64>> = eye.iter().map(|&e| vec![-e]).collect();
    let A = csc(&rows, 1);
    let b: Vec<f64> = svec(m).iter().map(|v| -v).collect();
    let P = CscMatrix::zeros((1, 1));
    solve(&P, &[1.0], &A, &b, &[PSDTriangleConeT(n)])
}

/// `max t  s.t.  M − tI ⪰ 0`: the optimum is λ_min(M) (solved as `min −t`).
fn lambda_min_sdp(m: &DMatrix<f64>) -> (SolverStatus, f64, Vec<f64>) {
    let n = m.nrows();
    let eye = svec(&DMatrix::identity(n, n));
    // s = svec(M − tI) = b − A x:  A = svec(I), b = svec(M)
    let rows: Vec<Vec<f64>> = eye.iter().map(|&e| vec![e]).collect();
    let A = csc(&rows, 1);
    let b = svec(m);
    let P = CscMatrix::zeros((1, 1));
    solve(&P, &[-1.0], &A, &b, &[PSDTriangleConeT(n)])
}

#[test]
fn lambda_max_of_random_symmetric_matrices() {
    for (n, seed) in [(4, 1), (5, 2), (8, 3), (12, 4)] {
        let m = random_symmetric(n, seed);
        let want = *sorted_eigenvalues(&m).last().unwrap();
        let (status, cost, x) = lambda_max_sdp(&m);
        assert_eq!(status, SolverStatus::Solved, "n = {n}");
        assert!((cost - want).abs() < 1e-6, "n = {n}: {cost} vs {want}");
        assert!((x[0] - want).abs() < 1e-6, "n = {n}: {} vs {want}", x[0]);
    }
}

#[test]
fn lambda_max_with_repeated_top_eigenvalue() {
    // diag(3, 3, 1, −2, 0.5) rotated by a random orthogonal matrix: λ_max = 3 (twice)
    let n = 5;
    let q = random_symmetric(n, 11).symmetric_eigen().eigenvectors;
    let d = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![3.0, 3.0, 1.0, -2.0, 0.5]));
    let m = &q * d * q.transpose();
    let (status, cost, _) = lambda_max_sdp(&m);
    assert_eq!(status, SolverStatus::Solved);
    assert!((cost - 3.0).abs() < 1e-6, "{cost}");
}

#[test]
fn lambda_min_of_a_3x3_and_a_6x6_matrix() {
    // 3×3 with known spectrum {−1, −1, 8} (clarabel's own eigen test matrix without the 9)
    let m3 = DMatrix::from_row_slice(3, 3, &[3., 2., 4., 2., 0., 2., 4., 2., 3.]);
    let (status, cost, x) = lambda_min_sdp(&m3);
    assert_eq!(status, SolverStatus::Solved);
    assert!((x[0] + 1.0).abs() < 1e-6, "{}", x[0]);
    assert!((cost - 1.0).abs() < 1e-6, "{cost}");

    let m6 = random_symmetric(6, 7);
    let want = sorted_eigenvalues(&m6)[0];
    let (status, _, x) = lambda_min_sdp(&m6);
    assert_eq!(status, SolverStatus::Solved);
    assert!((x[0] - want).abs() < 1e-6, "{} vs {want}", x[0]);
}

/// Variables `x = [svec(X1); svec(X2); y]`, X1 n1×n1, X2 n2×n2:
///   min ⟨C1,X1⟩ + ⟨C2,X2⟩ + c·y
///   s.t. tr X1 = 1, tr X2 = 2, y ≥ 1/2, y ≤ 3, X1 ⪰ 0, X2 ⪰ 0.
/// The optimum is λ_min(C1) + 2 λ_min(C2) + c/2 (for c > 0).
fn two_block_sdp(c1: &DMatrix<f64>, c2: &DMatrix<f64>, c: f64) -> (SolverStatus, f64, Vec<f64>) {
    let (n1, n2) = (c1.nrows(), c2.nrows());
    let (t1, t2) = (tri(n1), tri(n2));
    let nx = t1 + t2 + 1;
    let mut q = svec(c1);
    q.extend(svec(c2));
    q.push(c);
    let tr1 = svec(&DMatrix::identity(n1, n1));
    let tr2 = svec(&DMatrix::identity(n2, n2));
    let mut rows = Vec::new();
    let mut b = Vec::new();
    // zero cone: trace constraints (svec(I)·svec(X) = tr X)
    let mut r = vec![0.0; nx];
    r[..t1].copy_from_slice(&tr1);
    rows.push(r);
    b.push(1.0);
    let mut r = vec![0.0; nx];
    r[t1..t1 + t2].copy_from_slice(&tr2);
    rows.push(r);
    b.push(2.0);
    // nonnegative cone: −y + s = −1/2 (y ≥ 1/2), y + s = 3 (y ≤ 3)
    let mut r = vec![0.0; nx];
    r[nx - 1] = -1.0;
    rows.push(r);
    b.push(-0.5);
    let mut r = vec![0.0; nx];
    r[nx - 1] = 1.0;
    rows.push(r);
    b.push(3.0);
    // PSD cones: −x_i + s = 0
    for i in 0..t1 + t2 {
        let mut r = vec![0.0; nx];
        r[i] = -1.0;
        rows.push(r);
        b.push(0.0);
    }
    let A = csc(&rows, nx);
    let P = CscMatrix::zeros((nx, nx));
    let cones = [
        ZeroConeT(2),
        NonnegativeConeT(2),
        PSDTriangleConeT(n1),
        PSDTriangleConeT(n2),
    ];
    solve(&P, &q, &A, &b, &cones)
}

fn check_two_block(n1: usize, n2: usize, seed: u64) {
    let c1 = random_symmetric(n1, seed);
    let c2 = random_symmetric(n2, seed + 100);
    let c = 0.7;
    let want = sorted_eigenvalues(&c1)[0] + 2.0 * sorted_eigenvalues(&c2)[0] + c / 2.0;
    let (status, cost, x) = two_block_sdp(&c1, &c2, c);
    assert_eq!(status, SolverStatus::Solved, "{n1}+{n2}");
    assert!((cost - want).abs() < 1e-6, "{n1}+{n2}: {cost} vs {want}");
    // the solution blocks are PSD with the prescribed traces, y at its bound
    let (t1, t2) = (tri(n1), tri(n2));
    let x1 = smat(&x[..t1], n1);
    let x2 = smat(&x[t1..t1 + t2], n2);
    assert!((x1.trace() - 1.0).abs() < 1e-6);
    assert!((x2.trace() - 2.0).abs() < 1e-6);
    assert!(sorted_eigenvalues(&x1)[0] > -1e-7);
    assert!(sorted_eigenvalues(&x2)[0] > -1e-7);
    assert!((x[t1 + t2] - 0.5).abs() < 1e-6);
}

#[test]
fn two_psd_blocks_2x2_and_3x3_with_linear_constraints() {
    check_two_block(2, 3, 21);
}

#[test]
fn two_psd_blocks_4x4_and_5x5_with_linear_constraints() {
    check_two_block(4, 5, 31);
}

/// Lovász theta of a graph on n vertices: max ⟨J, X⟩ s.t. tr X = 1, X_ij = 0 on edges, X ⪰ 0.
fn lovasz_theta(n: usize, edges: &[(usize, usize)]) -> (SolverStatus, f64) {
    let t = tri(n);
    let pos = |i: usize, j: usize| {
        let (r, c) = if i <= j { (i, j) } else { (j, i) };
        c * (c + 1) / 2 + r
    };
    // ⟨J, X⟩ = Σ X_ii + 2 Σ_{i<j} X_ij = svec(J)·svec(X)
    let q: Vec<f64> = svec(&DMatrix::from_element(n, n, 1.0))
        .iter()
        .map(|v| -v)
        .collect();
    let mut rows = Vec::new();
    let mut b = Vec::new();
    let mut r = svec(&DMatrix::identity(n, n));
    r.resize(t, 0.0);
    rows.push(r);
    b.push(1.0);
    for &(i, j) in edges {
        let mut r = vec![0.0; t];
        r[pos(i, j)] = 1.0;
        rows.push(r);
        b.push(0.0);
    }
    let nz = rows.len();
    for i in 0..t {
        let mut r = vec![0.0; t];
        r[i] = -1.0;
        rows.push(r);
        b.push(0.0);
    }
    let A = csc(&rows, t);
    let P = CscMatrix::zeros((t, t));
    let (status, cost, _) = solve(&P, &q, &A, &b, &[ZeroConeT(nz), PSDTriangleConeT(n)]);
    (status, -cost)
}

#[test]
fn lovasz_theta_of_the_5_cycle_is_sqrt5() {
    let edges: Vec<(usize, usize)> = (0..5).map(|i| (i, (i + 1) % 5)).collect();
    let (status, theta) = lovasz_theta(5, &edges);
    assert_eq!(status, SolverStatus::Solved);
    assert!((theta - 5f64.sqrt()).abs() < 1e-6, "{theta}");
}

#[test]
fn lovasz_theta_of_the_petersen_graph_is_4() {
    // outer 5-cycle 0..4, inner pentagram 5..9, spokes i — i+5
    let mut edges = Vec::new();
    for i in 0..5 {
        edges.push((i, (i + 1) % 5));
        edges.push((5 + i, 5 + (i + 2) % 5));
        edges.push((i, i + 5));
    }
    let (status, theta) = lovasz_theta(10, &edges);
    assert_eq!(status, SolverStatus::Solved);
    assert!((theta - 4.0).abs() < 1e-6, "{theta}");
}

#[test]
fn solver_really_calls_this_crates_lapack() {
    // Solving one 6×6 SDP (on this thread) must go through these symbols.
    let before: Vec<u64> = ["dsyevr", "dpotrf", "dgesdd", "dgemm", "dsyrk"]
        .iter()
        .map(|r| pecert_lapack::call_count(r))
        .collect();
    let m = random_symmetric(6, 5);
    let (status, cost, _) = lambda_max_sdp(&m);
    assert_eq!(status, SolverStatus::Solved);
    assert!((cost - sorted_eigenvalues(&m)[5]).abs() < 1e-6);
    for (i, r) in ["dsyevr", "dpotrf", "dgesdd", "dgemm", "dsyrk"]
        .iter()
        .enumerate()
    {
        assert!(
            pecert_lapack::call_count(r) > before[i],
            "{r} was not called by Clarabel"
        );
    }
}

#[test]
fn chordal_decomposition_on_banded_sdps() {
    // min t s.t. tI − A ⪰ 0 with A banded: the aggregate sparsity pattern is banded, so
    // Clarabel's chordal decomposition splits the cone into overlapping cliques (of size
    // bandwidth + 1) and completes the PSD solution afterwards.
    // (a) A = tridiag(1, 2, 1): λ_max = 2 + 2 cos(π/(n+1)) exactly.
    // (b) a random symmetric matrix of bandwidth 4 (cliques of 5: dsyevr & co. are used).
    let n = 12;
    let tri_a = DMatrix::from_fn(n, n, |i, j| match i.abs_diff(j) {
        0 => 2.0,
        1 => 1.0,
        _ => 0.0,
    });
    let tri_want = 2.0 + 2.0 * (std::f64::consts::PI / (n as f64 + 1.0)).cos();
    let mut rng = ChaCha8Rng::seed_from_u64(41);
    let n2 = 16;
    let mut band = DMatrix::zeros(n2, n2);
    for i in 0..n2 {
        for j in i..(i + 5).min(n2) {
            let v = rng.gen_range(-1.0..1.0);
            band[(i, j)] = v;
            band[(j, i)] = v;
        }
    }
    let band_want = *sorted_eigenvalues(&band).last().unwrap();
    for (a, want, uses_lapack) in [(tri_a, tri_want, false), (band, band_want, true)] {
        let n = a.nrows();
        let before = pecert_lapack::call_count("dsyevr");
        let (status, cost, _) = lambda_max_sdp(&a);
        assert_eq!(status, SolverStatus::Solved, "n = {n}");
        assert!((cost - want).abs() < 1e-6, "n = {n}: {cost} vs {want}");
        if uses_lapack {
            assert!(pecert_lapack::call_count("dsyevr") > before);
        }
    }
}
