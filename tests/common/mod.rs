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

// ---------------------------------------------------------------------------------------------
// Property-based and mutation suites (tests/prop_*.rs): case counts, the binary with a time and
// memory limit, and certify with `--out` semantics.

/// Number of cases for a property test: `default` in CI, or `PECERT_PROPTEST_CASES / divisor`
/// (at least 1) when that variable is set — the long run (README, "Long tests"):
/// the three input-fuzz tests use divisor 3, each fixed certificate base 100 (the further
/// random bases 200), the random networks 1000, so `PECERT_PROPTEST_CASES=1000000` means
/// 10⁶ fuzzed inputs, at least 10⁴ certificate mutants and 10³ random networks.
pub fn cases(default: u32, divisor: u32) -> u32 {
    match std::env::var("PECERT_PROPTEST_CASES") {
        Ok(v) => {
            let n: u64 = v.trim().parse().unwrap_or_else(|_| {
                panic!("PECERT_PROPTEST_CASES must be a whole number, not `{v}`")
            });
            ((n / divisor as u64).max(1)).min(u32::MAX as u64) as u32
        }
        Err(_) => default,
    }
}

/// A proptest config with a fixed seed (deterministic CI run), `cases` cases, no failure
/// persistence files and a bounded shrink.
pub fn prop_config(cases: u32) -> proptest::test_runner::Config {
    proptest::test_runner::Config {
        cases,
        failure_persistence: None,
        max_shrink_iters: 200,
        rng_algorithm: proptest::test_runner::RngAlgorithm::ChaCha,
        ..proptest::test_runner::Config::default()
    }
}

/// A deterministic proptest runner (fixed seed) for `cases` cases.
pub fn prop_runner(cases: u32) -> proptest::test_runner::TestRunner {
    let seed = [0x5eu8; 32];
    proptest::test_runner::TestRunner::new_with_rng(
        prop_config(cases),
        proptest::test_runner::TestRng::from_seed(
            proptest::test_runner::RngAlgorithm::ChaCha,
            &seed,
        ),
    )
}

/// What the `pecert` binary did.
#[derive(Debug)]
pub struct Run {
    /// Exit code; `None` when killed (time limit, memory limit, signal).
    pub code: Option<i32>,
    pub stdout: String,
    pub stderr: String,
    pub timed_out: bool,
}

/// Runs the `pecert` binary with `args`, killed after `limit`; on Unix under a 2 GiB address
/// space limit (`ulimit -v`), so a runaway allocation fails fast instead of exhausting the
/// machine (Rust's allocation failure then aborts: no exit code, reported as a failure).
/// It runs in the temporary folder, where the tests' networks and certificates are, so
/// `check` admits the inputs they name (the working directory's tree).
pub fn run_bin(args: &[&std::ffi::OsStr], limit: std::time::Duration) -> Run {
    use std::io::Read;
    use std::process::{Command, Stdio};
    let bin = env!("CARGO_BIN_EXE_pecert");
    let mut cmd = if cfg!(unix) {
        let mut c = Command::new("sh");
        c.arg("-c")
            .arg("ulimit -v 2097152 2>/dev/null; exec \"$0\" \"$@\"")
            .arg(bin);
        c
    } else {
        Command::new(bin)
    };
    let mut child = cmd
        .args(args)
        .current_dir(std::env::temp_dir())
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run the pecert binary");
    let mut out = child.stdout.take().unwrap();
    let mut err = child.stderr.take().unwrap();
    let t_out = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = out.read_to_string(&mut s);
        s
    });
    let t_err = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = err.read_to_string(&mut s);
        s
    });
    let start = std::time::Instant::now();
    let (code, timed_out) = loop {
        if let Some(status) = child.try_wait().expect("wait for pecert") {
            break (status.code(), false);
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            break (None, true);
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    };
    Run {
        code,
        stdout: t_out.join().unwrap(),
        stderr: t_err.join().unwrap(),
        timed_out,
    }
}

/// `pecert certify NET --out OUT` done in-process (the library's `certify` with `out`, then
/// the certificate written as the binary writes it: pretty JSON and a newline). Panics on an
/// input error (the callers give valid inputs).
pub fn certify_out(network: &Path, out: &Path, optimize: bool) -> pecert::certificate::Certificate {
    let c = pecert::app::certify(&pecert::app::CertifyArgs {
        network: network.to_path_buf(),
        out: Some(out.to_path_buf()),
        optimize,
        ..Default::default()
    })
    .unwrap_or_else(|e| panic!("certify {}: {e}", network.display()));
    let mut text = serde_json::to_string_pretty(&c.certificate).unwrap();
    text.push('\n');
    std::fs::write(out, text).unwrap();
    c.certificate
}

/// A temp folder `temp(tag)` holding a copy of the paper fixture and, when `certificate`, of
/// its checked-in certificate, in the repository's relative layout (`fixtures/paper-4-agents/`,
/// `certificates/paper-4-agents.json`), so the certificate's input paths resolve.
pub fn paper_layout(tag: &str, certificate: bool) -> PathBuf {
    let root = temp(tag);
    std::fs::create_dir_all(root.join("fixtures/paper-4-agents")).unwrap();
    for f in ["network.toml", "weights.csv"] {
        std::fs::copy(
            Path::new("fixtures/paper-4-agents").join(f),
            root.join("fixtures/paper-4-agents").join(f),
        )
        .unwrap();
    }
    if certificate {
        std::fs::create_dir_all(root.join("certificates")).unwrap();
        std::fs::copy(
            "certificates/paper-4-agents.json",
            root.join("certificates/paper-4-agents.json"),
        )
        .unwrap();
    }
    root
}

/// The checker's verdict on the first claim whose line starts with `claim`, after `edit` of a
/// copy of the paper fixture's checked-in certificate ([`paper_layout`] under `tag`):
/// `Ok(refusal)`, or `Err` with the message when the check stops as bad input.
pub fn paper_verdict(
    tag: &str,
    claim: &str,
    edit: impl Fn(&mut serde_json::Value),
) -> Result<Option<String>, String> {
    let root = paper_layout(tag, true);
    let path = root.join("certificates/paper-4-agents.json");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    edit(&mut v);
    std::fs::write(&path, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    let out = match pecert::certificate::check_certificate(&path) {
        Ok(report) => Ok(report
            .results
            .iter()
            .find(|r| r.claim.starts_with(claim))
            .unwrap_or_else(|| panic!("no line for {claim}"))
            .refusal
            .clone()),
        Err(e) => Err(e.to_string()),
    };
    let _ = std::fs::remove_dir_all(&root);
    out
}

/// Small random networks for the settle and envelope comparisons: `nodes` agents, `extra`
/// edges beyond a spanning tree, `samples` samples 0.05 … 0.2 apart, 30 % dropped links.
pub fn small_draw(
    nodes: RangeInclusive<usize>,
    extra: RangeInclusive<usize>,
    samples: usize,
) -> Draw {
    Draw {
        nodes,
        extra,
        samples: samples..=samples,
        step: (0.05, 0.2),
        p_zero: 0.3,
        weight: (0.2, 2.0),
    }
}
