//! Linear matrix inequalities in Clarabel's conic form.
//!
//! A problem is `min cᵀx` subject to `aᵀx ≤ b` rows and blocks `F(x) = F₀ + Σ_i x_i F_i ⪰ 0`.
//! Clarabel solves `min ½xᵀPx + qᵀx` s.t. `Ax + s = b`, `s ∈ K`; for an LMI block the slack
//! is `s = svec(F(x))`, so `b = svec(F₀)` and column `i` of `A` is `−svec(F_i)`, with
//! Clarabel's `svec`: the upper triangle column by column, off-diagonals × √2.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::DMatrix;

const SQRT2: f64 = std::f64::consts::SQRT_2;

/// One LMI block `F₀ + Σ_i x_i F_i ⪰ 0`; `f[i]` is `None` when `x_i` does not enter it.
#[derive(Clone, Debug)]
pub struct Block {
    pub f0: DMatrix<f64>,
    pub f: Vec<Option<DMatrix<f64>>>,
}

/// `min cᵀx` s.t. `rows` (`aᵀx ≤ b`) and `blocks`.
#[derive(Clone, Debug, Default)]
pub struct Problem {
    pub c: Vec<f64>,
    pub rows: Vec<(Vec<f64>, f64)>,
    pub blocks: Vec<Block>,
}

/// The solver settings pecert uses (recorded in certificates).
#[derive(Clone, Debug, PartialEq)]
pub struct SolverSettings {
    pub max_iter: u32,
    /// Largest metric dimension `n − 1` for which the Lyapunov SDP is attempted (the work
    /// limit `lyapunov_dim`, `--limit lyapunov_dim=N`): its interior-point cost grows like
    /// `p⁶` (see the README's table "cost of --optimize versus p"), so larger networks skip
    /// it with that status.
    pub max_lyapunov_dim: usize,
    /// Clarabel's sparse LDLᵀ factorisation of the KKT system: `faer` (supernodal, the
    /// `faer-sparse` feature, pure Rust from crates.io) or `qdldl`. The KKT matrix of the
    /// Lyapunov SDP has dense PSD blocks; faer's supernodal factorisation solved the README's
    /// p = 29 network in 40 s against qdldl's 116 s (same solves, same proved rate to 11
    /// digits). Untrusted like the whole solver.
    pub direct_solve_method: &'static str,
    pub tol_gap_abs: f64,
    pub tol_gap_rel: f64,
    pub tol_feas: f64,
}

impl Default for SolverSettings {
    fn default() -> Self {
        SolverSettings {
            max_iter: 200,
            max_lyapunov_dim: 30,
            direct_solve_method: "faer",
            tol_gap_abs: 1e-10,
            tol_gap_rel: 1e-10,
            tol_feas: 1e-10,
        }
    }
}

impl SolverSettings {
    fn clarabel(&self) -> DefaultSettings<f64> {
        DefaultSettingsBuilder::default()
            .verbose(false)
            .max_iter(self.max_iter)
            .tol_gap_abs(self.tol_gap_abs)
            .tol_gap_rel(self.tol_gap_rel)
            .tol_feas(self.tol_feas)
            .direct_solve_method(self.direct_solve_method.to_string())
            .build()
            .expect("valid settings")
    }
}

/// How a solve ended, as a value (the status text is for the record and the reader).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RunKind {
    /// Clarabel's `Solved` or `AlmostSolved`.
    Solved,
    /// Any other solver status, or a setup error.
    NotSolved,
    /// Not attempted (a work limit, or nothing to gain); the status says why.
    Skipped,
}

/// What one solve did: the status in Clarabel's words and the iteration count.
#[derive(Clone, Debug, PartialEq)]
pub struct SolverRun {
    /// What was solved, e.g. `mu1` or `lyapunov ρ = 0.02`.
    pub problem: String,
    pub status: String,
    pub kind: RunKind,
    pub iterations: u32,
}

/// A solve's outcome: the run record, and the primal point and dual block matrices when the
/// status is `Solved` or `AlmostSolved`.
#[derive(Clone, Debug)]
pub struct Outcome {
    pub run: SolverRun,
    pub x: Option<Vec<f64>>,
    pub duals: Vec<DMatrix<f64>>,
    pub row_duals: Vec<f64>,
}

impl Outcome {
    pub fn solved(&self) -> bool {
        self.x.is_some()
    }
}

fn tri(n: usize) -> usize {
    n * (n + 1) / 2
}

/// Clarabel's `svec` (see the module doc).
pub fn svec(m: &DMatrix<f64>) -> Vec<f64> {
    let n = m.nrows();
    let mut v = Vec::with_capacity(tri(n));
    for col in 0..n {
        for row in 0..=col {
            let x = 0.5 * (m[(row, col)] + m[(col, row)]);
            v.push(if row == col { x } else { SQRT2 * x });
        }
    }
    v
}

/// Inverse of [`svec`].
pub fn smat(v: &[f64], n: usize) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(n, n);
    let mut idx = 0;
    for col in 0..n {
        for row in 0..=col {
            let x = if row == col { v[idx] } else { v[idx] / SQRT2 };
            m[(row, col)] = x;
            m[(col, row)] = x;
            idx += 1;
        }
    }
    m
}

/// Solves the problem with Clarabel. Never panics on a solver failure: the status says it.
pub fn solve(problem: &Problem, settings: &SolverSettings, name: &str) -> Outcome {
    let nx = problem.c.len();
    // Rows of A and b, cones in order: nonnegative rows first, then the PSD blocks.
    let mut cols: Vec<Vec<(usize, f64)>> = vec![Vec::new(); nx];
    let mut b = Vec::new();
    let mut cones = Vec::new();
    let mut row = 0usize;
    if !problem.rows.is_empty() {
        for (a, rhs) in &problem.rows {
            for (i, &ai) in a.iter().enumerate() {
                if ai != 0.0 {
                    cols[i].push((row, ai));
                }
            }
            b.push(*rhs);
            row += 1;
        }
        cones.push(SupportedConeT::NonnegativeConeT(problem.rows.len()));
    }
    for blk in &problem.blocks {
        let k = blk.f0.nrows();
        b.extend(svec(&blk.f0));
        for (i, fi) in blk.f.iter().enumerate() {
            if let Some(fi) = fi {
                for (r, v) in svec(fi).into_iter().enumerate() {
                    if v != 0.0 {
                        cols[i].push((row + r, -v));
                    }
                }
            }
        }
        row += tri(k);
        cones.push(SupportedConeT::PSDTriangleConeT(k));
    }
    let mut colptr = vec![0usize];
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    for c in &cols {
        for &(r, v) in c {
            rowval.push(r);
            nzval.push(v);
        }
        colptr.push(rowval.len());
    }
    let a = CscMatrix::new(row, nx, colptr, rowval, nzval);
    let p = CscMatrix::zeros((nx, nx));
    let record = |status: String, kind: RunKind, iterations: u32| SolverRun {
        problem: name.to_string(),
        status,
        kind,
        iterations,
    };
    let mut solver = match DefaultSolver::new(&p, &problem.c, &a, &b, &cones, settings.clarabel()) {
        Ok(s) => s,
        Err(e) => {
            return Outcome {
                run: record(format!("SetupError: {e}"), RunKind::NotSolved, 0),
                x: None,
                duals: Vec::new(),
                row_duals: Vec::new(),
            }
        }
    };
    solver.solve();
    let sol = &solver.solution;
    let status = sol.status;
    let ok = matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved)
        && sol.x.iter().all(|v| v.is_finite());
    let mut duals = Vec::new();
    let mut row_duals = Vec::new();
    if ok {
        let mut off = 0;
        if !problem.rows.is_empty() {
            row_duals = sol.z[..problem.rows.len()].to_vec();
            off = problem.rows.len();
        }
        for blk in &problem.blocks {
            let k = blk.f0.nrows();
            duals.push(smat(&sol.z[off..off + tri(k)], k));
            off += tri(k);
        }
    }
    Outcome {
        run: record(
            format!("{status:?}"),
            if matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved) {
                RunKind::Solved
            } else {
                RunKind::NotSolved
            },
            sol.iterations,
        ),
        x: ok.then(|| sol.x.clone()),
        duals,
        row_duals,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn svec_round_trips_and_preserves_inner_products() {
        let a = DMatrix::from_row_slice(3, 3, &[2.0, 1.0, 0.5, 1.0, 3.0, -1.0, 0.5, -1.0, 4.0]);
        let b = DMatrix::from_row_slice(3, 3, &[1.0, 0.0, 2.0, 0.0, 1.0, 1.0, 2.0, 1.0, 5.0]);
        assert_eq!(smat(&svec(&a), 3), a);
        let ip: f64 = svec(&a).iter().zip(svec(&b)).map(|(x, y)| x * y).sum();
        assert!((ip - (&a * &b).trace()).abs() < 1e-12);
    }

    #[test]
    fn lambda_min_by_sdp() {
        // max μ s.t. A − μI ⪰ 0 is λ_min(A); the path Laplacian tridiag(−1, 2, −1) on 4
        // nodes (as tree coordinates) has λ_min = 2 − √2.
        let a = DMatrix::from_row_slice(3, 3, &[2.0, -1.0, 0.0, -1.0, 2.0, -1.0, 0.0, -1.0, 2.0]);
        let pb = Problem {
            c: vec![-1.0],
            rows: vec![],
            blocks: vec![Block {
                f0: a,
                f: vec![Some(-DMatrix::identity(3, 3))],
            }],
        };
        let out = solve(&pb, &SolverSettings::default(), "test");
        assert_eq!(out.run.status, "Solved");
        assert_eq!(out.run.kind, RunKind::Solved);
        let mu = out.x.unwrap()[0];
        assert!((mu - (2.0 - 2f64.sqrt())).abs() < 1e-8, "{mu}");
        // The dual is the projector on the λ_min eigenvector: trace 1.
        assert!((out.duals[0].trace() - 1.0).abs() < 1e-6);
    }

    #[test]
    fn infeasible_is_a_status_not_a_panic() {
        // x ≤ −1 and x ≥ 0 (as −x ≤ 0).
        let pb = Problem {
            c: vec![1.0],
            rows: vec![(vec![1.0], -1.0), (vec![-1.0], 0.0)],
            blocks: vec![],
        };
        let out = solve(&pb, &SolverSettings::default(), "infeasible");
        assert!(!out.solved());
        assert!(out.run.status.contains("Infeasible"), "{}", out.run.status);
    }
}
