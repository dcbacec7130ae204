//! `cargo bench --bench scale -- [INSTANCE ...] [--bounds LIST] [--runs K] [--baseline PY]`:
//! process wall time and peak memory of `pecert certify` on seeded benchmark instances, and
//! (with `--baseline`, a path to an unverified numpy/scipy pipeline such as the project's
//! shared `baseline.py`) of that pipeline on the same files, as ratios.
//!
//! Instances (generated on first use under `target/bench-instances/`, seeded, deterministic):
//!
//! | name | n | m | N | h | window | |
//! |---|---|---|---|---|---|---|
//! | `paper` | 4 | 5 | 2000 | – | 2π | the project's fixture |
//! | `tier2` | 30 | 100 | 10 000 | 0.01 | 5 | periodic |
//! | `tier3` | 200 | 1000 | 50 000 | 0.01 | 5 | periodic, ≈ 450 MB CSV |
//! | `nN=30,100,K` | 30 | 100 | K | 0.01 | 5 | time versus N |
//! | `n=K` | K | 10·K/3 | 2000 | 0.01 | 5 | time versus n |
//!
//! The random instances follow the recipe of the shared generator: a uniformly random graph
//! with exactly `m` edges, redrawn until connected; random orientations; a breadth-first
//! spanning tree from node 1 listed first (the `[certify] tree`); per edge a two-state Markov
//! on/off chain with mean runs of 16 (on) and 24 (off) samples, started in its stationary law;
//! weight `U[0.5, 2]` while on, 0 while off, printed in shortest round-trip form (so almost no
//! weight is a binary64: every cell takes the one-ulp path); redrawn unless every edge is on at
//! least once in every window of 500 samples (then μ₁ > 0).
//!
//! Each measurement is the median of `--runs` (default 3) process runs of the release binary
//! (`target/release/pecert`, built by `cargo bench`), with the peak resident set of each run
//! from `wait4`; below each instance, the median wall time and the peak memory of each of
//! pecert's stages (its `--timings` lines). No timing is asserted anywhere: this prints
//! numbers for the README.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Seed of every generated instance (with the instance's parameters mixed in).
const SEED: u64 = 1;

struct Spec {
    name: String,
    n: usize,
    m: usize,
    samples: usize,
}

fn spec(name: &str) -> Option<Spec> {
    let s = |n, m, samples| {
        Some(Spec {
            name: name.to_string(),
            n,
            m,
            samples,
        })
    };
    match name {
        "tier2" => s(30, 100, 10_000),
        "tier3" => s(200, 1000, 50_000),
        _ => {
            if let Some(k) = name.strip_prefix("nN=30,100,") {
                s(30, 100, k.parse().ok()?)
            } else if let Some(k) = name.strip_prefix("n=") {
                let n: usize = k.parse().ok()?;
                s(n, (10 * n / 3).min(n * (n - 1) / 2).max(n - 1), 2000)
            } else {
                None
            }
        }
    }
}

/// Writes the instance (if not there yet) and returns its network file.
fn instance(root: &Path, sp: &Spec) -> PathBuf {
    let dir = root.join(&sp.name);
    let net = dir.join("network.toml");
    if net.exists() {
        return net;
    }
    std::fs::create_dir_all(&dir).expect("instance folder");
    let mut rng = ChaCha8Rng::seed_from_u64(SEED ^ ((sp.n as u64) << 40) ^ sp.samples as u64);
    let (n, m, big_n) = (sp.n, sp.m, sp.samples);
    let window = 500.min(big_n);
    let (pairs, on) = loop {
        let pairs = random_connected_graph(&mut rng, n, m);
        let on: Vec<Vec<bool>> = (0..m).map(|_| on_off(&mut rng, big_n)).collect();
        if on.iter().all(|row| cyclic_max_off(row) < window) {
            break (pairs, on);
        }
    };
    let (order, flips) = tree_first(&mut rng, n, &pairs);
    let mut toml = format!(
        "name = \"bench-{}\"\ngain = 1.0\nnodes = {n}\nedges = [\n",
        sp.name
    );
    for &k in &order {
        let (a, b) = pairs[k];
        let (h, t) = if flips[k] { (b, a) } else { (a, b) };
        writeln!(toml, "  [\"{}\", \"{}\"],", h + 1, t + 1).unwrap();
    }
    let h = 0.01;
    let end = big_n as f64 * h;
    writeln!(
        toml,
        "]\n[signals]\nfile = \"weights.csv\"\nhold = \"zoh\"\nend = {end:?}\nperiodic = true\n\
         [certify]\ntree = [{}]\nwindow = {:?}",
        (1..n)
            .map(|e| format!("\"e{e}\""))
            .collect::<Vec<_>>()
            .join(", "),
        window as f64 * h
    )
    .unwrap();
    std::fs::write(&net, toml).expect("network file");
    let mut csv = String::from("t");
    for e in 1..=m {
        write!(csv, ",e{e}").unwrap();
    }
    csv.push('\n');
    let mut file = std::io::BufWriter::new(
        std::fs::File::create(dir.join("weights.csv")).expect("weights file"),
    );
    use std::io::Write as _;
    file.write_all(csv.as_bytes()).unwrap();
    let mut line = String::new();
    for i in 0..big_n {
        line.clear();
        // Times as short decimals: i/100 with two digits.
        write!(line, "{}.{:02}", i / 100, i % 100).unwrap();
        for &k in &order {
            let w = if on[k][i] {
                rng.gen_range(0.5..2.0f64)
            } else {
                0.0
            };
            write!(line, ",{w:?}").unwrap();
        }
        line.push('\n');
        file.write_all(line.as_bytes()).unwrap();
    }
    file.flush().unwrap();
    net
}

/// `m` distinct pairs `i < j` of `0..n`, uniformly, redrawn until they connect the graph.
fn random_connected_graph(rng: &mut ChaCha8Rng, n: usize, m: usize) -> Vec<(usize, usize)> {
    let all: Vec<(usize, usize)> = (0..n)
        .flat_map(|i| ((i + 1)..n).map(move |j| (i, j)))
        .collect();
    assert!(
        m <= all.len() && m + 1 >= n,
        "no connected graph with {m} edges"
    );
    loop {
        let mut pick = rand::seq::index::sample(rng, all.len(), m).into_vec();
        pick.sort_unstable();
        let pairs: Vec<_> = pick.iter().map(|&k| all[k]).collect();
        let mut root: Vec<usize> = (0..n).collect();
        fn find(r: &mut [usize], x: usize) -> usize {
            if r[x] != x {
                let y = find(r, r[x]);
                r[x] = y;
            }
            r[x]
        }
        let mut parts = n;
        for &(a, b) in &pairs {
            let (ra, rb) = (find(&mut root, a), find(&mut root, b));
            if ra != rb {
                root[ra] = rb;
                parts -= 1;
            }
        }
        if parts == 1 {
            return pairs;
        }
    }
}

/// The edge order (BFS tree from node 0, ascending neighbours, first; the rest after, in pair
/// order) and random orientations.
fn tree_first(rng: &mut ChaCha8Rng, n: usize, pairs: &[(usize, usize)]) -> (Vec<usize>, Vec<bool>) {
    let mut adj: Vec<Vec<(usize, usize)>> = vec![Vec::new(); n];
    for (k, &(a, b)) in pairs.iter().enumerate() {
        adj[a].push((b, k));
        adj[b].push((a, k));
    }
    adj.iter_mut().for_each(|a| a.sort_unstable());
    let mut seen = vec![false; n];
    seen[0] = true;
    let mut queue = std::collections::VecDeque::from([0]);
    let mut tree = Vec::new();
    while let Some(u) = queue.pop_front() {
        for &(v, k) in &adj[u] {
            if !seen[v] {
                seen[v] = true;
                tree.push(k);
                queue.push_back(v);
            }
        }
    }
    let in_tree: std::collections::HashSet<usize> = tree.iter().copied().collect();
    let order = tree
        .iter()
        .copied()
        .chain((0..pairs.len()).filter(|k| !in_tree.contains(k)))
        .collect();
    let flips = (0..pairs.len()).map(|_| rng.gen_bool(0.5)).collect();
    (order, flips)
}

/// Alternating geometric on/off runs (means 16 and 24 samples), stationary start.
fn on_off(rng: &mut ChaCha8Rng, len: usize) -> Vec<bool> {
    let mut out = Vec::with_capacity(len);
    let mut state = rng.gen_bool(0.4);
    while out.len() < len {
        let mean: f64 = if state { 16.0 } else { 24.0 };
        // Geometric on {1, 2, …} with success probability 1/mean.
        let u: f64 = rng.gen_range(f64::MIN_POSITIVE..1.0);
        let run = (u.ln() / (1.0 - 1.0 / mean).ln()).floor() as usize + 1;
        out.extend(std::iter::repeat_n(state, run.min(len - out.len())));
        state = !state;
    }
    out
}

/// The longest cyclic run of `false`.
fn cyclic_max_off(row: &[bool]) -> usize {
    let Some(first) = row.iter().position(|&x| x) else {
        return row.len();
    };
    let (mut best, mut run) = (0, 0);
    for k in 0..row.len() {
        if row[(first + 1 + k) % row.len()] {
            run = 0;
        } else {
            run += 1;
            best = best.max(run);
        }
    }
    best
}

/// Runs `cmd` once: wall seconds and peak resident set (MiB) of the child, its status, and
/// its stderr (where `pecert --timings` prints its stages).
fn run_once(cmd: &mut Command) -> (f64, f64, bool, String) {
    use std::io::Read as _;
    let start = Instant::now();
    let mut child = cmd
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("spawn");
    let mut stderr = String::new();
    if let Some(mut e) = child.stderr.take() {
        let _ = e.read_to_string(&mut stderr);
    }
    let pid = child.id() as libc::pid_t;
    let mut status = 0;
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: wait4 on our own child, with valid pointers.
    let r = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
    let wall = start.elapsed().as_secs_f64();
    assert_eq!(r, pid, "wait4");
    let ok = libc::WIFEXITED(status) && libc::WEXITSTATUS(status) == 0;
    (wall, usage.ru_maxrss as f64 / 1024.0, ok, stderr)
}

/// The stages of one `pecert --timings` run, in the order they ended: name (a repeated name
/// numbered `#2`, `#3`, …), wall seconds, peak RSS so far (MiB).
fn stages(stderr: &str) -> Vec<(String, f64, f64)> {
    let mut out: Vec<(String, f64, f64)> = Vec::new();
    for line in stderr.lines() {
        let Some(rest) = line.strip_prefix("timing: ") else {
            continue;
        };
        let Some((name, nums)) = rest.split_once("  ") else {
            continue;
        };
        let nums: Vec<f64> = nums
            .split_whitespace()
            .filter_map(|w| w.parse().ok())
            .collect();
        let (Some(&t), Some(&mem)) = (nums.first(), nums.get(1)) else {
            continue;
        };
        let name = name.trim();
        let seen = out
            .iter()
            .filter(|(n, _, _)| n.split(" #").next() == Some(name))
            .count();
        let name = if seen == 0 {
            name.to_string()
        } else {
            format!("{name} #{}", seen + 1)
        };
        out.push((name, t, mem));
    }
    out
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let k = v.len();
    if k % 2 == 1 {
        v[k / 2]
    } else {
        0.5 * (v[k / 2 - 1] + v[k / 2])
    }
}

/// The median wall time over `runs`, the largest peak RSS, whether every run succeeded, and
/// per stage (from `--timings`, when the command prints it) the median wall time and the
/// largest peak RSS so far.
#[allow(clippy::type_complexity)]
fn measure(
    runs: usize,
    mut make: impl FnMut() -> Command,
) -> (f64, f64, bool, Vec<(String, f64, f64)>) {
    let mut walls = Vec::new();
    let mut rss: f64 = 0.0;
    let mut ok = true;
    let mut per_stage: Vec<(String, Vec<f64>, f64)> = Vec::new();
    for _ in 0..runs {
        let (w, r, o, err) = run_once(&mut make());
        walls.push(w);
        rss = rss.max(r);
        ok &= o;
        for (name, t, mem) in stages(&err) {
            match per_stage.iter_mut().find(|(n, _, _)| *n == name) {
                Some((_, ts, m)) => {
                    ts.push(t);
                    *m = m.max(mem);
                }
                None => per_stage.push((name, vec![t], mem)),
            }
        }
    }
    let per_stage = per_stage
        .into_iter()
        .map(|(n, ts, m)| (n, median(ts), m))
        .collect();
    (median(walls), rss, ok, per_stage)
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let bin = root.join("target/release/pecert");
    let mut args = std::env::args().skip(1).filter(|a| a != "--bench");
    let (mut names, mut bounds, mut runs, mut baseline) = (Vec::new(), None, 3, None);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--bounds" => bounds = args.next(),
            "--runs" => runs = args.next().and_then(|k| k.parse().ok()).unwrap_or(3),
            "--baseline" => baseline = args.next().map(PathBuf::from),
            _ => names.push(a),
        }
    }
    if names.is_empty() {
        names = vec!["paper".into(), "tier2".into()];
    }
    let store = root.join("target/bench-instances");
    println!(
        "{:<16} {:>10} {:>10} {:>12} {:>12} {:>8}   bounds",
        "instance", "pecert s", "peak MiB", "baseline s", "peak MiB", "ratio"
    );
    for name in names {
        let (net, window) = if name == "paper" {
            (root.join("fixtures/paper-4-agents/network.toml"), None)
        } else {
            let Some(sp) = spec(&name) else {
                eprintln!("unknown instance `{name}` (paper, tier2, tier3, nN=30,100,K, n=K)");
                std::process::exit(2);
            };
            (instance(&store, &sp), Some(5.0))
        };
        let (t, rss, ok, per_stage) = measure(runs, || {
            let mut c = Command::new(&bin);
            c.arg("--timings").arg("certify").arg(&net);
            if let Some(b) = &bounds {
                c.args(["--bounds", b]);
            }
            c
        });
        let base = baseline.as_ref().map(|py| {
            measure(runs, || {
                let mut c = Command::new("python3");
                c.arg(py)
                    .arg(&net)
                    .args(["--gain", "1", "--products", "blocked"]);
                if let Some(w) = window {
                    c.args(["--window", &w.to_string()]);
                }
                if bounds.as_deref() == Some("pe,paper") {
                    c.args(["--stages", "pe,paper"]);
                }
                c
            })
        });
        let (bt, brss, ratio) = match base {
            Some((bt, brss, true, _)) => (
                format!("{bt:.3}"),
                format!("{brss:.0}"),
                format!("{:.2}", bt / t),
            ),
            Some(_) => ("failed".into(), "–".into(), "–".into()),
            None => ("–".into(), "–".into(), "–".into()),
        };
        println!(
            "{name:<16} {:>10} {rss:>10.0} {bt:>12} {brss:>12} {ratio:>8}   {}",
            if ok {
                format!("{t:.3}")
            } else {
                "failed".into()
            },
            bounds.as_deref().unwrap_or("default")
        );
        // Per stage (`pecert --timings`; stages that run in parallel overlap).
        for (stage, st, mem) in &per_stage {
            println!("    {stage:<30} {st:>10.3} s {mem:>9.0} MiB");
        }
    }
}
