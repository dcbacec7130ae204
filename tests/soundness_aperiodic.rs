//! Finite horizons with non-uniform sample times: every certified envelope holds for exact
//! (independent, eigen-decomposition) simulations between any two sample times, and the
//! contraction factor is at least the true worst grid-window norm.

use nalgebra::{DMatrix, DVector, SymmetricEigen};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use pecert::app::{certify, CertifyArgs};

struct Case {
    n: usize,
    edges: Vec<(usize, usize)>,
    times: Vec<f64>,
    end: f64,
    w: Vec<Vec<f64>>,
}

fn write_case(dir: &std::path::Path, seed: u64) -> Case {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = rng.gen_range(3..=6);
    let mut edges: Vec<(usize, usize)> = (1..n).map(|v| (rng.gen_range(0..v), v)).collect();
    for _ in 0..rng.gen_range(0..=3) {
        let (a, b) = (rng.gen_range(0..n), rng.gen_range(0..n));
        if a != b && !edges.contains(&(a, b)) && !edges.contains(&(b, a)) {
            edges.push((a, b));
        }
    }
    let samples = rng.gen_range(20..=60);
    let mut times = vec![0.0];
    for _ in 1..samples {
        let last = *times.last().unwrap();
        times.push(last + rng.gen_range(0.02..0.4f64));
    }
    let end = times.last().unwrap() + 0.1;
    let w: Vec<Vec<f64>> = (0..samples)
        .map(|_| {
            edges
                .iter()
                .map(|_| {
                    if rng.gen_bool(0.4) {
                        0.0
                    } else {
                        rng.gen_range(0.0..2.0f64)
                    }
                })
                .collect()
        })
        .collect();
    std::fs::create_dir_all(dir).unwrap();
    let nodes: Vec<String> = (0..n).map(|i| format!("\"a{i}\"")).collect();
    let es: Vec<String> = edges
        .iter()
        .map(|(a, b)| format!("[\"a{a}\", \"a{b}\"]"))
        .collect();
    std::fs::write(
        dir.join("network.toml"),
        format!(
            "name = \"aperiodic-{seed}\"\ngain = 1.5\nnodes = [{}]\nedges = [{}]\n[signals]\nfile = \"w.csv\"\nend = {end}\nperiodic = false\n[certify]\nwindow = {}\n",
            nodes.join(", "),
            es.join(", "),
            (end - times[0]) / 3.0
        ),
    )
    .unwrap();
    let mut csv = String::from("t");
    for i in 0..edges.len() {
        csv.push_str(&format!(",e{}", i + 1));
    }
    csv.push('\n');
    for (j, row) in w.iter().enumerate() {
        csv.push_str(&format!("{}", times[j]));
        for x in row {
            csv.push_str(&format!(",{x}"));
        }
        csv.push('\n');
    }
    std::fs::write(dir.join("w.csv"), csv).unwrap();
    Case {
        n,
        edges,
        times,
        end,
        w,
    }
}

/// exp(−k s L) for the held Laplacian of sample `j`.
fn step(c: &Case, j: usize, s: f64, k: f64) -> DMatrix<f64> {
    let mut l: DMatrix<f64> = DMatrix::zeros(c.n, c.n);
    for (e, &(a, b)) in c.edges.iter().enumerate() {
        let x = c.w[j][e];
        l[(a, a)] += x;
        l[(b, b)] += x;
        l[(a, b)] -= x;
        l[(b, a)] -= x;
    }
    let eig = SymmetricEigen::new(l);
    let d = DMatrix::from_diagonal(&eig.eigenvalues.map(|x: f64| (-k * s * x).exp()));
    &eig.eigenvectors * d * eig.eigenvectors.transpose()
}

/// Transition from time a to b (a ≤ b inside the horizon).
fn transition(c: &Case, a: f64, b: f64, k: f64) -> DMatrix<f64> {
    let mut m: DMatrix<f64> = DMatrix::identity(c.n, c.n);
    for j in 0..c.times.len() {
        let t1 = if j + 1 < c.times.len() {
            c.times[j + 1]
        } else {
            c.end
        };
        let s = b.min(t1) - a.max(c.times[j]);
        if s > 0.0 {
            m = step(c, j, s, k) * m;
        }
    }
    m
}

#[test]
fn finite_horizon_envelopes_hold_between_any_two_samples() {
    let mut checked = 0;
    for seed in 0..10u64 {
        let dir = std::env::temp_dir().join(format!("pecert-aper-{}-{seed}", std::process::id()));
        let case = write_case(&dir, seed);
        let c = certify(&CertifyArgs {
            network: dir.join("network.toml"),
            ..Default::default()
        })
        .expect("certifies");
        assert!(c.transitions.periodic.is_none() && c.transitions.floquet.is_none());
        let k = 1.5;
        let n = case.n;
        let j = DMatrix::from_element(n, n, 1.0 / n as f64);
        // Contraction factor vs the true grid-window norms on 1⊥.
        if let Some(ct) = &c.transitions.contraction {
            let t = c.analysis.window.mid();
            for g in 0..c.transitions.windows {
                let a = case.times[0] + g as f64 * t;
                let phi = transition(&case, a, a + t, k);
                let norm = (&phi - &j).svd(false, false).singular_values.max();
                assert!(
                    norm <= ct.rho * (1.0 + 1e-9),
                    "seed {seed}: window {g} norm {norm} > ρ {}",
                    ct.rho
                );
            }
            checked += 1;
        }
        let delta_envs: Vec<(f64, f64)> = c
            .transitions
            .contraction
            .iter()
            .map(|r| (r.rate.inf(), r.constant.sup()))
            .collect();
        let tree: Vec<(usize, usize)> = c
            .analysis
            .coords
            .tree
            .iter()
            .map(|&e| case.edges[e])
            .collect();
        let tree_envs: Vec<(f64, f64)> = [
            c.analysis
                .rate
                .as_ref()
                .map(|r| (r.rate.inf(), r.constant.sup())),
            c.transitions
                .gramian
                .as_ref()
                .map(|r| (r.rate.inf(), r.constant.sup())),
        ]
        .into_iter()
        .flatten()
        .collect();
        let mut rng = ChaCha8Rng::seed_from_u64(500 + seed);
        let mut pts = case.times.clone();
        pts.push(case.end);
        for _ in 0..3 {
            let x0 = DVector::from_fn(n, |_, _| rng.gen_range(-1.0..1.0));
            for (ia, &ta) in pts.iter().enumerate().step_by(3) {
                let xa = transition(&case, pts[0], ta, k) * &x0;
                let da = (&xa - &j * &xa).norm();
                let ea: f64 = tree
                    .iter()
                    .map(|&(p, q)| (xa[p] - xa[q]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                for &tb in &pts[ia..] {
                    let xb = transition(&case, ta, tb, k) * &xa;
                    let db = (&xb - &j * &xb).norm();
                    let eb: f64 = tree
                        .iter()
                        .map(|&(p, q)| (xb[p] - xb[q]).powi(2))
                        .sum::<f64>()
                        .sqrt();
                    for &(r, cst) in &delta_envs {
                        assert!(
                            db <= cst * (-r * (tb - ta)).exp() * da * (1.0 + 1e-9) + 1e-14,
                            "seed {seed}"
                        );
                    }
                    for &(r, cst) in &tree_envs {
                        assert!(
                            eb <= cst * (-r * (tb - ta)).exp() * ea * (1.0 + 1e-9) + 1e-14,
                            "seed {seed}"
                        );
                    }
                }
            }
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
    assert!(
        checked >= 5,
        "too few contraction rates to mean anything: {checked}"
    );
}
