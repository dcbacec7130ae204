//! The μ₁ program: `max μ` s.t. `M_j ⪰ μI` over the breakpoint windows (an LP when every
//! `M_j` is diagonal). Its dual weights name the binding windows — the bottlenecks of
//! persistence. The value is then proved over *all* breakpoints by the interval layer.

use nalgebra::DMatrix;

use crate::model::Network;
use crate::rigor::eigen::{sym_eigen, sym_eigenvalues};
use crate::rigor::pe::{prove_mu1_at_least, WindowProblem};

use super::lmi::{solve, Block, Problem, SolverRun, SolverSettings};

/// A binding window of the μ₁ program.
#[derive(Clone, Debug, PartialEq)]
pub struct Bottleneck {
    /// Window `[start, start + T]` (nominal floats).
    pub start: f64,
    pub end: f64,
    /// Dual weight `tr Z_j` (the weights sum to 1).
    pub weight: f64,
    /// Tree edges carrying the least-excited direction (eigenvector of `λ_min(M_j)`), with
    /// their share `v_a²` of it, largest first.
    pub weakest: Vec<(String, f64)>,
}

/// Result of the μ₁ program.
#[derive(Clone, Debug)]
pub struct Mu1Result {
    pub run: SolverRun,
    /// Windows in the program (those within 5 % of the smallest float `λ_min`).
    pub windows: usize,
    /// The solver's value (floating point, unproved).
    pub value: Option<f64>,
    /// `μ₁ ≥ proved`, shown by interval Cholesky at every breakpoint (not only those in the
    /// program).
    pub proved: Option<f64>,
    pub bottlenecks: Vec<Bottleneck>,
}

/// Solves the μ₁ program for the window problem and proves its value.
pub fn mu1_program(net: &Network, pb: &WindowProblem<'_>, settings: &SolverSettings) -> Mu1Result {
    let cands = pb.candidates();
    let mats: Vec<DMatrix<f64>> = cands.iter().map(|&s| pb.gramian(s).mid()).collect();
    let lmin: Vec<f64> = mats.iter().map(|m| sym_eigenvalues(m.clone())[0]).collect();
    let best = lmin.iter().copied().fold(f64::INFINITY, f64::min);
    // Keep the problem small: only windows near binding (and distinct matrices).
    let mut keep: Vec<usize> = Vec::new();
    for j in (0..cands.len()).filter(|&j| lmin[j] <= best + 0.05 * best.abs() + 1e-12) {
        let scale = mats[j].norm().max(1e-300);
        if keep.len() < 400
            && keep
                .iter()
                .all(|&k| (&mats[k] - &mats[j]).norm() > 1e-9 * scale)
        {
            keep.push(j);
        }
    }
    let p = pb.coords.p();
    let diagonal = keep
        .iter()
        .all(|&j| (0..p).all(|a| (0..p).all(|b| a == b || mats[j][(a, b)] == 0.0)));
    let mut problem = Problem {
        c: vec![-1.0],
        ..Default::default()
    };
    if diagonal {
        // LP: μ ≤ (M_j)_aa for every window and tree row.
        for &j in &keep {
            for a in 0..p {
                problem.rows.push((vec![1.0], mats[j][(a, a)]));
            }
        }
    } else {
        for &j in &keep {
            problem.blocks.push(Block {
                f0: mats[j].clone(),
                f: vec![Some(-DMatrix::identity(p, p))],
            });
        }
    }
    let out = solve(&problem, settings, "mu1");
    let Some(x) = &out.x else {
        return Mu1Result {
            run: out.run,
            windows: keep.len(),
            value: None,
            proved: None,
            bottlenecks: Vec::new(),
        };
    };
    let value = x[0];
    // Prove the value (backing off from the solver's number) over every breakpoint.
    let mut proved = None;
    let mut delta = 1e-10;
    while delta < 1.0 {
        let a = value - delta * value.abs().max(1e-300);
        if prove_mu1_at_least(pb, a).is_ok() {
            proved = Some(a.max(0.0));
            break;
        }
        delta *= 10.0;
    }
    // Dual weights per window.
    let weights: Vec<f64> = if diagonal {
        keep.iter()
            .enumerate()
            .map(|(k, _)| out.row_duals[k * p..(k + 1) * p].iter().sum())
            .collect()
    } else {
        out.duals.iter().map(|z| z.trace()).collect()
    };
    let total: f64 = weights.iter().filter(|w| **w > 0.0).sum();
    let mut bottlenecks: Vec<Bottleneck> = keep
        .iter()
        .zip(&weights)
        .filter(|(_, &w)| total > 0.0 && w / total > 1e-4)
        .map(|(&j, &w)| {
            // Ascending: column 0 belongs to λ_min.
            let (_, vecs) = sym_eigen(mats[j].clone());
            let v = vecs.column(0);
            let mut weakest: Vec<(String, f64)> = (0..p)
                .map(|a| (net.graph.edges[pb.coords.tree[a]].name.clone(), v[a] * v[a]))
                .filter(|(_, s)| *s > 0.05)
                .collect();
            weakest.sort_by(|x, y| y.1.total_cmp(&x.1));
            let start = cands[j].mid();
            Bottleneck {
                start,
                end: start + pb.window.mid(),
                weight: w / total,
                weakest,
            }
        })
        .collect();
    bottlenecks.sort_by(|a, b| b.weight.total_cmp(&a.weight));
    bottlenecks.truncate(10);
    Mu1Result {
        run: out.run,
        windows: keep.len(),
        value: Some(value),
        proved,
        bottlenecks,
    }
}
