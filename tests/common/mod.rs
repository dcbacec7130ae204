//! Shared test scaffolding: seeded random networks written as pecert input files, and their
//! exact float transitions (`exp(−k s L)` from symmetric eigen-decompositions) — the
//! independent reference the soundness tests compare certified claims against.

#![allow(dead_code)]

use std::ops::RangeInclusive;
use std::path::{Path, PathBuf};

use nalgebra::{DMatrix, SymmetricEigen};
use rand::Rng;

/// A held-sample network as the tests write it.
#[derive(Clone, Debug)]
pub struct Net {
    pub n: usize,
    pub edges: Vec<(usize, usize)>,
    /// Sample times `t_0 < … < t_{N−1}`.
    pub times: Vec<f64>,
    pub end: f64,
    /// `w[j][e]`, held on `[t_j, t_{j+1})`.
    pub w: Vec<Vec<f64>>,
    pub periodic: bool,
    pub gain: f64,
    /// `[certify] window`, if any.
    pub window: Option<f64>,
}

/// How to draw a random network.
pub struct Draw {
    pub nodes: RangeInclusive<usize>,
    /// Extra edges tried beyond a random spanning tree.
    pub extra: RangeInclusive<usize>,
    pub samples: RangeInclusive<usize>,
    /// Sample step: `(lo, hi)` drawn uniformly, or a fixed step when `lo == hi`.
    pub step: (f64, f64),
    /// Probability that a weight is exactly zero (a dropped link).
    pub p_zero: f64,
    pub weight: (f64, f64),
}

impl Net {
    /// A random connected graph (random tree plus extra edges) with random held weights.
    pub fn random(rng: &mut impl Rng, d: &Draw, periodic: bool, gain: f64) -> Net {
        let n = rng.gen_range(d.nodes.clone());
        let mut edges: Vec<(usize, usize)> = (1..n).map(|v| (rng.gen_range(0..v), v)).collect();
        for _ in 0..rng.gen_range(d.extra.clone()) {
            let (a, b) = (rng.gen_range(0..n), rng.gen_range(0..n));
            if a != b && !edges.contains(&(a, b)) && !edges.contains(&(b, a)) {
                edges.push((a, b));
            }
        }
        let samples = rng.gen_range(d.samples.clone());
        let mut times = Vec::with_capacity(samples);
        let mut t = 0.0;
        for _ in 0..samples {
            times.push(t);
            t += if d.step.0 == d.step.1 {
                d.step.0
            } else {
                rng.gen_range(d.step.0..d.step.1)
            };
        }
        let w = (0..samples)
            .map(|_| {
                edges
                    .iter()
                    .map(|_| {
                        if rng.gen_bool(d.p_zero) {
                            0.0
                        } else {
                            rng.gen_range(d.weight.0..d.weight.1)
                        }
                    })
                    .collect()
            })
            .collect();
        Net {
            n,
            edges,
            times,
            end: t,
            w,
            periodic,
            gain,
            window: None,
        }
    }

    /// Writes `network.toml` and `w.csv` into `dir`; returns the network file's path.
    /// Numbers are written with Rust's shortest round-trip form.
    pub fn write(&self, dir: &Path, name: &str) -> PathBuf {
        std::fs::create_dir_all(dir).unwrap();
        let nodes: Vec<String> = (0..self.n).map(|i| format!("\"a{i}\"")).collect();
        let es: Vec<String> = self
            .edges
            .iter()
            .map(|(a, b)| format!("[\"a{a}\", \"a{b}\"]"))
            .collect();
        let certify = self
            .window
            .map_or(String::new(), |w| format!("[certify]\nwindow = {w}\n"));
        std::fs::write(
            dir.join("network.toml"),
            format!(
                "name = \"{name}\"\ngain = {}\nnodes = [{}]\nedges = [{}]\n[signals]\n\
                 file = \"w.csv\"\nend = {}\nperiodic = {}\n{certify}",
                self.gain,
                nodes.join(", "),
                es.join(", "),
                self.end,
                self.periodic
            ),
        )
        .unwrap();
        let mut csv = String::from("t");
        for i in 0..self.edges.len() {
            csv.push_str(&format!(",e{}", i + 1));
        }
        csv.push('\n');
        for (j, row) in self.w.iter().enumerate() {
            csv.push_str(&format!("{}", self.times[j]));
            for x in row {
                csv.push_str(&format!(",{x}"));
            }
            csv.push('\n');
        }
        std::fs::write(dir.join("w.csv"), csv).unwrap();
        dir.join("network.toml")
    }

    /// `exp(−k s L_j)` for the Laplacian held on sample `j`.
    pub fn step(&self, j: usize, s: f64, k: f64) -> DMatrix<f64> {
        let mut l: DMatrix<f64> = DMatrix::zeros(self.n, self.n);
        for (e, &(a, b)) in self.edges.iter().enumerate() {
            let x = self.w[j][e];
            l[(a, a)] += x;
            l[(b, b)] += x;
            l[(a, b)] -= x;
            l[(b, a)] -= x;
        }
        let eig = SymmetricEigen::new(l);
        let d = DMatrix::from_diagonal(&eig.eigenvalues.map(|x: f64| (-k * s * x).exp()));
        &eig.eigenvectors * d * eig.eigenvectors.transpose()
    }

    /// The transition from time `a` to `b` (`t_0 ≤ a ≤ b ≤ t_N`).
    pub fn transition(&self, a: f64, b: f64, k: f64) -> DMatrix<f64> {
        let mut m: DMatrix<f64> = DMatrix::identity(self.n, self.n);
        for j in 0..self.times.len() {
            let t1 = self.times.get(j + 1).copied().unwrap_or(self.end);
            let s = b.min(t1) - a.max(self.times[j]);
            if s > 0.0 {
                m = self.step(j, s, k) * m;
            }
        }
        m
    }

    /// The Floquet rate `−ln ρ(M|₁⊥)/τ` of the period's monodromy (floats).
    pub fn floquet(&self, k: f64) -> f64 {
        let m = self.transition(self.times[0], self.end, k);
        let j = DMatrix::from_element(self.n, self.n, 1.0 / self.n as f64);
        let rho = (&m - &j)
            .complex_eigenvalues()
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max);
        -rho.ln() / (self.end - self.times[0])
    }
}

/// A fresh folder under the system temp dir, unique per process and tag.
pub fn temp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pecert-test-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}
