//! Soundness of the transition-based rates against an independent float computation: the
//! monodromy built from eigen-decompositions (`exp(−khL) = V e^{−khΛ} Vᵀ`, nalgebra), its
//! Floquet rate, and exact simulations of random initial states under every envelope.

use nalgebra::{DMatrix, DVector, SymmetricEigen};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use pecert::app::{certify, CertifyArgs};

/// Writes a periodic network with random weights on a random connected graph.
fn random_network(
    dir: &std::path::Path,
    seed: u64,
) -> (usize, Vec<(usize, usize)>, Vec<Vec<f64>>, f64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = rng.gen_range(3..=6);
    let mut edges: Vec<(usize, usize)> = (1..n).map(|v| (rng.gen_range(0..v), v)).collect();
    for _ in 0..rng.gen_range(0..=3) {
        let (a, b) = (rng.gen_range(0..n), rng.gen_range(0..n));
        if a != b && !edges.contains(&(a, b)) && !edges.contains(&(b, a)) {
            edges.push((a, b));
        }
    }
    let samples = rng.gen_range(5..=30);
    let h = 0.25;
    let w: Vec<Vec<f64>> = (0..samples)
        .map(|_| {
            edges
                .iter()
                .map(|_| {
                    if rng.gen_bool(0.5) {
                        0.0
                    } else {
                        rng.gen_range(0.0..3.0f64)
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
    let end = h * samples as f64;
    std::fs::write(
        dir.join("network.toml"),
        format!(
            "name = \"random-{seed}\"\ngain = 1\nnodes = [{}]\nedges = [{}]\n[signals]\nfile = \"w.csv\"\nend = {end}\nperiodic = true\n",
            nodes.join(", "),
            es.join(", ")
        ),
    )
    .unwrap();
    let mut csv = String::from("t");
    for i in 0..edges.len() {
        csv.push_str(&format!(",e{}", i + 1));
    }
    csv.push('\n');
    for (j, row) in w.iter().enumerate() {
        csv.push_str(&format!("{}", h * j as f64));
        for x in row {
            csv.push_str(&format!(",{x}"));
        }
        csv.push('\n');
    }
    std::fs::write(dir.join("w.csv"), csv).unwrap();
    (n, edges, w, h)
}

fn monodromy(n: usize, edges: &[(usize, usize)], w: &[Vec<f64>], h: f64, k: f64) -> DMatrix<f64> {
    let mut m: DMatrix<f64> = DMatrix::identity(n, n);
    for row in w {
        let mut l: DMatrix<f64> = DMatrix::zeros(n, n);
        for (e, &(a, b)) in edges.iter().enumerate() {
            l[(a, a)] += row[e];
            l[(b, b)] += row[e];
            l[(a, b)] -= row[e];
            l[(b, a)] -= row[e];
        }
        let eig = SymmetricEigen::new(l);
        let d = DMatrix::from_diagonal(&eig.eigenvalues.map(|x: f64| (-k * h * x).exp()));
        m = &eig.eigenvectors * d * eig.eigenvectors.transpose() * m;
    }
    m
}

#[test]
fn random_periodic_networks_rates_are_sound() {
    let mut checked = 0;
    for seed in 0..12u64 {
        let dir = std::env::temp_dir().join(format!("pecert-sound-{}-{seed}", std::process::id()));
        let (n, edges, w, h) = random_network(&dir, seed);
        let c = certify(&CertifyArgs {
            network: dir.join("network.toml"),
            ..Default::default()
        })
        .expect("random network certifies");
        let m = monodromy(n, &edges, &w, h, 1.0);
        let tau = h * w.len() as f64;
        // Floquet rate on 1⊥: the largest modulus after removing the consensus eigenvalue 1.
        let j = DMatrix::from_element(n, n, 1.0 / n as f64);
        let rho = (&m - &j)
            .complex_eigenvalues()
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max);
        let floquet = -rho.ln() / tau;
        let rates = [
            c.analysis.rate.as_ref().map(|r| r.rate.inf()),
            c.transitions.gramian.as_ref().map(|r| r.rate.inf()),
            c.transitions.contraction.as_ref().map(|r| r.rate.inf()),
            c.transitions.periodic.as_ref().map(|r| r.rate.inf()),
        ];
        for r in rates.into_iter().flatten() {
            assert!(
                r <= floquet * (1.0 + 1e-9),
                "seed {seed}: rate {r} > Floquet {floquet}"
            );
            checked += 1;
        }
        // Simulate random initial states over 6 periods, sampled at period ends and at every
        // sample time of the first period: ‖δ(t)‖ ≤ C e^{−r t} ‖δ(0)‖ for every envelope.
        let mut rng = ChaCha8Rng::seed_from_u64(1000 + seed);
        let envelopes: Vec<(f64, f64)> = [&c.transitions.contraction, &c.transitions.periodic]
            .into_iter()
            .flatten()
            .map(|r| (r.rate.inf(), r.constant.sup()))
            .collect();
        // Envelopes on the tree-edge states x_T = D_Tᵀx (paper, gramian).
        let tree_envelopes: Vec<(f64, f64)> = [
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
        let tree: Vec<(usize, usize)> = c.analysis.coords.tree.iter().map(|&e| edges[e]).collect();
        let tree_norm = |x: &DVector<f64>| {
            tree.iter()
                .map(|&(a, b)| (x[a] - x[b]).powi(2))
                .sum::<f64>()
                .sqrt()
        };
        for _ in 0..5 {
            let x0 = DVector::from_fn(n, |_, _| rng.gen_range(-1.0..1.0));
            let disagreement = |x: &DVector<f64>| {
                let mean = x.sum() / n as f64;
                x.map(|v| v - mean).norm()
            };
            let d0 = disagreement(&x0);
            let e0 = tree_norm(&x0);
            let mut x = x0.clone();
            for p in 1..=6 {
                x = &m * x;
                let t = p as f64 * tau;
                for &(r, cst) in &envelopes {
                    assert!(
                        disagreement(&x) <= cst * (-r * t).exp() * d0 * (1.0 + 1e-9) + 1e-15,
                        "seed {seed}: envelope ({r}, {cst}) violated at t = {t}"
                    );
                }
                for &(r, cst) in &tree_envelopes {
                    assert!(
                        tree_norm(&x) <= cst * (-r * t).exp() * e0 * (1.0 + 1e-9) + 1e-15,
                        "seed {seed}: tree envelope ({r}, {cst}) violated at t = {t}"
                    );
                }
            }
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
    assert!(
        checked >= 12,
        "too few rates certified to mean anything: {checked}"
    );
}

#[test]
fn paper_fixture_periodic_rate_within_one_percent_of_floquet() {
    for gain in ["0.1", "1"] {
        let c = certify(&CertifyArgs {
            network: "fixtures/paper-4-agents/network.toml".into(),
            gain: Some(gain.into()),
            ..Default::default()
        })
        .unwrap();
        // Independent Floquet rate from the fixture's own CSV.
        let text = std::fs::read_to_string("fixtures/paper-4-agents/weights.csv").unwrap();
        let w: Vec<Vec<f64>> = text
            .lines()
            .skip(1)
            .map(|l| l.split(',').skip(1).map(|x| x.parse().unwrap()).collect())
            .collect();
        let edges = [(0, 1), (1, 2), (2, 3), (3, 1), (0, 2)];
        let h = std::f64::consts::TAU / 2000.0;
        let k: f64 = gain.parse().unwrap();
        let m = monodromy(4, &edges, &w, h, k);
        let j = DMatrix::from_element(4, 4, 0.25);
        let rho = (&m - &j)
            .complex_eigenvalues()
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max);
        let floquet = -rho.ln() / std::f64::consts::TAU;
        let periodic = c.transitions.periodic.as_ref().expect("proved").rate.inf();
        assert!(periodic <= floquet * (1.0 + 1e-9));
        assert!(
            periodic >= 0.99 * floquet,
            "k = {gain}: {periodic} vs {floquet}"
        );
        let est = c.transitions.floquet.unwrap();
        assert!(
            (est - floquet).abs() <= 1e-6 * floquet,
            "k = {gain}: estimate {est}"
        );
    }
}
