//! pecert's certified numbers on the paper fixture against an independent computation.
//!
//! The reference here uses plain `f64` and nalgebra only — none of pecert's rigor or bounds
//! code: the CSV is split on commas by hand, `D`, `Tc = (D_TᵀD_T)⁻¹D_TᵀD_C` (nalgebra LU
//! solve) and `R = [I Tc]` are built here, and `M(t₀) = ∫_{t₀}^{t₀+T} R W Rᵀ` is summed
//! segment by segment (held samples, periodic wrap) at every breakpoint window start.
//! pecert's enclosures must lie within 1e-9 (relative) of these values and contain them up to
//! that slack.

use std::path::{Path, PathBuf};

use nalgebra::{DMatrix, DVector, SymmetricEigen};

use pecert::app::{certify, Certified, CertifyArgs};

const REL: f64 = 1e-9;

fn fixture_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/paper-4-agents")
}

/// The network as read independently of pecert's model.
struct Net {
    n: usize,
    /// `(head, tail)` node indices, edges in file order.
    edges: Vec<(usize, usize)>,
    edge_names: Vec<String>,
    gain: f64,
    /// Sample times `t_0 … t_{N-1}` and the end `t_N`.
    times: Vec<f64>,
    /// `w[i][e]` held on `[t_i, t_{i+1})`.
    w: Vec<Vec<f64>>,
    periodic: bool,
}

impl Net {
    fn read(dir: &Path) -> Net {
        let text = std::fs::read_to_string(dir.join("network.toml")).unwrap();
        let v: toml::Value = toml::from_str(&text).unwrap();
        let nodes: Vec<String> = v["nodes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_str().unwrap().to_string())
            .collect();
        let idx = |s: &toml::Value| nodes.iter().position(|n| n == s.as_str().unwrap()).unwrap();
        let edges: Vec<(usize, usize)> = v["edges"]
            .as_array()
            .unwrap()
            .iter()
            .map(|e| {
                let e = e.as_array().unwrap();
                (idx(&e[0]), idx(&e[1]))
            })
            .collect();
        let sig = &v["signals"];
        let end = sig["end"].as_float().unwrap();
        let periodic = sig["periodic"].as_bool().unwrap();
        let gain = v["gain"].as_float().unwrap();
        let csv = std::fs::read_to_string(dir.join(sig["file"].as_str().unwrap())).unwrap();
        let mut lines = csv.lines().filter(|l| !l.trim().is_empty());
        let header: Vec<String> = lines
            .next()
            .unwrap()
            .split(',')
            .map(|s| s.trim().to_string())
            .collect();
        assert_eq!(header[0], "t");
        let edge_names = header[1..].to_vec();
        assert_eq!(edge_names.len(), edges.len());
        let mut times = Vec::new();
        let mut w = Vec::new();
        for l in lines {
            let f: Vec<f64> = l.split(',').map(|s| s.trim().parse().unwrap()).collect();
            times.push(f[0]);
            w.push(f[1..].to_vec());
        }
        times.push(end);
        Net {
            n: nodes.len(),
            edges,
            edge_names,
            gain,
            times,
            w,
            periodic,
        }
    }

    fn incidence(&self) -> DMatrix<f64> {
        let mut d = DMatrix::zeros(self.n, self.edges.len());
        for (e, &(h, t)) in self.edges.iter().enumerate() {
            d[(h, e)] = 1.0;
            d[(t, e)] = -1.0;
        }
        d
    }

    fn period(&self) -> f64 {
        self.times[self.times.len() - 1] - self.times[0]
    }

    /// `∫_a^b w_e` for every edge: the overlap of `[a, b]` with each held segment (shifted by
    /// whole periods when periodic), times the held value.
    fn integrals(&self, a: f64, b: f64) -> Vec<f64> {
        let m = self.edges.len();
        let nseg = self.w.len();
        let t0 = self.times[0];
        let mut out = vec![0.0; m];
        let shifts: Vec<f64> = if self.periodic {
            let tau = self.period();
            let k0 = ((a - t0) / tau).floor() as i64 - 1;
            let k1 = ((b - t0) / tau).floor() as i64 + 1;
            (k0..=k1).map(|k| k as f64 * tau).collect()
        } else {
            vec![0.0]
        };
        for sh in shifts {
            for i in 0..nseg {
                let lo = a.max(self.times[i] + sh);
                let hi = b.min(self.times[i + 1] + sh);
                if hi > lo {
                    for (e, o) in out.iter_mut().enumerate() {
                        *o += self.w[i][e] * (hi - lo);
                    }
                }
            }
        }
        out
    }
}

/// Tree coordinates: `L_e = D_TᵀD_T` and the columns `r_e` of `R = [I Tc]`, in file order.
struct Tree {
    le: DMatrix<f64>,
    /// `r[e]`: the column of `R` belonging to edge `e`.
    r: Vec<DVector<f64>>,
    p: usize,
}

fn tree(net: &Net, names: &[&str]) -> Tree {
    let d = net.incidence();
    let tidx: Vec<usize> = names
        .iter()
        .map(|n| net.edge_names.iter().position(|x| x == n).unwrap())
        .collect();
    let cidx: Vec<usize> = (0..net.edges.len()).filter(|e| !tidx.contains(e)).collect();
    let p = tidx.len();
    let dt = DMatrix::from_fn(net.n, p, |i, j| d[(i, tidx[j])]);
    let dc = DMatrix::from_fn(net.n, cidx.len(), |i, j| d[(i, cidx[j])]);
    let le = dt.transpose() * &dt;
    let tc = le.clone().lu().solve(&(dt.transpose() * &dc)).unwrap();
    // Tc is exact here: D_T·Tc must reproduce D_C.
    assert!((&dt * &tc - &dc).amax() < 1e-12);
    let mut r = vec![DVector::zeros(p); net.edges.len()];
    for (k, &e) in tidx.iter().enumerate() {
        r[e][k] = 1.0;
    }
    for (j, &e) in cidx.iter().enumerate() {
        r[e] = tc.column(j).into_owned();
    }
    Tree { le, r, p }
}

fn gramian(tr: &Tree, w: &[f64]) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(tr.p, tr.p);
    for (e, &we) in w.iter().enumerate() {
        m += we * &tr.r[e] * tr.r[e].transpose();
    }
    m
}

fn extreme_eigs(m: &DMatrix<f64>) -> (f64, f64) {
    let ev = SymmetricEigen::new(m.clone()).eigenvalues;
    (ev.min(), ev.max())
}

/// The independent PE constants: min `λ_min` and max `λ_max` of `M(t₀)` over every
/// breakpoint window start (`t₀` or `t₀ + T` a sample time; for finite horizons also the
/// ends of `[t_0, t_N − T]`).
struct Pe {
    mu1: f64,
    mu2: f64,
    starts: usize,
    /// Breakpoint starts whose window integrals are all exactly 0 (then `M(t₀) = 0`).
    silent_starts: usize,
    /// λ_min and λ_max of `M(t₀)` for arbitrary `t₀`.
    lmin_max_at: Box<dyn Fn(f64) -> (f64, f64)>,
}

fn pe(net: &Net, tr: Tree, window: f64) -> Pe {
    let n = net.w.len();
    let t = &net.times;
    let mut starts: Vec<f64> = Vec::new();
    if net.periodic {
        let tau = net.period();
        for &ti in &t[..n] {
            starts.push(ti);
            starts.push((ti - window - t[0]).rem_euclid(tau) + t[0]);
        }
    } else {
        let last = t[n] - window;
        for &ti in &t[..=n] {
            if ti <= last {
                starts.push(ti);
            }
            if ti - window >= t[0] {
                starts.push(ti - window);
            }
        }
        starts.push(t[0]);
        starts.push(last);
    }
    let (mut mu1, mut mu2) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut silent_starts = 0;
    for &s in &starts {
        let w = net.integrals(s, s + window);
        if w.iter().all(|&x| x == 0.0) {
            silent_starts += 1;
        }
        let (lo, hi) = extreme_eigs(&gramian(&tr, &w));
        mu1 = mu1.min(lo);
        mu2 = mu2.max(hi);
    }
    let net = Net {
        n: net.n,
        edges: net.edges.clone(),
        edge_names: net.edge_names.clone(),
        gain: net.gain,
        times: net.times.clone(),
        w: net.w.clone(),
        periodic: net.periodic,
    };
    Pe {
        mu1,
        mu2,
        starts: starts.len(),
        silent_starts,
        lmin_max_at: Box::new(move |s| extreme_eigs(&gramian(&tr, &net.integrals(s, s + window)))),
    }
}

/// The paper's `q`, rate and envelope constant, in plain f64.
fn paper(k: f64, lmin: f64, lmax: f64, mu1: f64, mu2: f64, p: usize, window: f64) -> [f64; 3] {
    let d = 1.0 + k * (p as f64).sqrt() * lmax * mu2;
    let q = 2.0 * k * lmin * mu1 / (d * d);
    let rate = -(-q).ln_1p() / (2.0 * window);
    let c = (lmax / (lmin * (1.0 - q))).sqrt();
    [q, rate, c]
}

/// `lo ≤ v ≤ hi` up to `rel·|v|`, and both ends within `rel·|v|` of `v`.
fn assert_encloses(what: &str, lo: f64, hi: f64, v: f64, rel: f64) {
    let tol = rel * v.abs();
    assert!(
        lo <= v + tol && v - tol <= hi,
        "{what}: [{lo}, {hi}] does not contain the independent value {v} (slack {tol})"
    );
    assert!(
        (lo - v).abs() <= tol && (hi - v).abs() <= tol,
        "{what}: [{lo}, {hi}] is not within {rel} (relative) of the independent value {v}"
    );
}

fn run(network: &Path, window: Option<&str>, tree: Option<&[&str]>) -> Certified {
    certify(&CertifyArgs {
        network: network.to_path_buf(),
        window: window.map(str::to_string),
        tree: tree.map(|t| t.iter().map(|s| s.to_string()).collect()),
        ..CertifyArgs::default()
    })
    .unwrap_or_else(|e| panic!("certify: {e}"))
}

const TREE: [&str; 3] = ["e1", "e2", "e3"];

/// Compares μ₁, μ₂, the witnesses and (when μ₁ > 0) the paper rate with the independent values.
fn compare(c: &Certified, net: &Net, window: f64) -> Pe {
    let ind = pe(net, tree(net, &TREE), window);
    let cert = &c.certificate;
    assert_eq!(cert.assumptions.tree, TREE);
    assert!(cert.assumptions.window.lower <= window && window <= cert.assumptions.window.upper);
    let (mu1, mu2) = (&cert.pe.mu1, &cert.pe.mu2);
    if ind.mu1 > 0.0 {
        assert_encloses("μ₁", mu1.lower, mu1.upper, ind.mu1, REL);
        // The witness start attains μ₁ (its λ_min is the infimum).
        let at = (ind.lmin_max_at)(mu1.start).0;
        assert!(
            (at - ind.mu1).abs() <= REL * ind.mu1,
            "λ_min(M({})) = {at}, μ₁ = {}",
            mu1.start,
            ind.mu1
        );
    }
    assert_encloses("μ₂", mu2.lower, mu2.upper, ind.mu2, REL);
    let at = (ind.lmin_max_at)(mu2.start).1;
    assert!(
        (at - ind.mu2).abs() <= REL * ind.mu2,
        "λ_max(M({})) = {at}, μ₂ = {}",
        mu2.start,
        ind.mu2
    );
    // The analysis the certificate was built from says the same.
    let a = &c.analysis;
    assert_eq!(a.pe.mu1.enclosure.inf(), mu1.lower);
    assert_eq!(a.pe.mu2.enclosure.sup(), mu2.upper);
    ind
}

fn lambda_reference(net: &Net) -> (f64, f64) {
    let (lmin, lmax) = extreme_eigs(&tree(net, &TREE).le);
    // L_e of the path v1–v2–v3–v4 is tridiag(−1, 2, −1): λ = 2 − √2, 2, 2 + √2.
    let s2 = 2f64.sqrt();
    assert!((lmin - (2.0 - s2)).abs() < 1e-14 && (lmax - (2.0 + s2)).abs() < 1e-14);
    (lmin, lmax)
}

#[test]
fn lambda_of_the_path_tree() {
    let c = run(&fixture_dir().join("network.toml"), None, None);
    let l = &c.certificate.lambda;
    let s2 = 2f64.sqrt();
    let (lo, hi) = (2.0 - s2, 2.0 + s2);
    assert!(
        l.min.lower <= lo + 1e-12 && lo - 1e-12 <= l.min.upper,
        "{:?}",
        l.min
    );
    assert!(
        l.max.lower <= hi + 1e-12 && hi - 1e-12 <= l.max.upper,
        "{:?}",
        l.max
    );
    assert!(l.min.upper - l.min.lower < 1e-12 && l.max.upper - l.max.lower < 1e-12);
    let net = Net::read(&fixture_dir());
    let (rmin, rmax) = lambda_reference(&net);
    assert_encloses("λ_min(Λ)", l.min.lower, l.min.upper, rmin, 1e-12);
    assert_encloses("λ_max(Λ)", l.max.lower, l.max.upper, rmax, 1e-12);
}

#[test]
fn window_two_pi_matches_independent_breakpoint_computation() {
    let net = Net::read(&fixture_dir());
    // The fixture's own [certify] section: tree e1,e2,e3, T = 2π.
    let c = run(&fixture_dir().join("network.toml"), None, None);
    let window = 2.0 * std::f64::consts::PI;
    let ind = compare(&c, &net, window);
    assert_eq!(ind.starts, 4000);
    // docs/design.md's reference numbers, as a sanity check of the reference itself.
    assert!((ind.mu1 - 2.03396).abs() < 1e-5, "μ₁ = {}", ind.mu1);
    assert!((ind.mu2 - 19.3404).abs() < 1e-4, "μ₂ = {}", ind.mu2);

    let (lmin, lmax) = lambda_reference(&net);
    let [q, rate, constant] = paper(net.gain, lmin, lmax, ind.mu1, ind.mu2, 3, window);
    assert!((rate - 1.4248e-5).abs() < 1e-9, "rate = {rate}");
    assert!((constant - 2.41).abs() < 0.01, "C = {constant}");
    let r = c.analysis.rate.as_ref().expect("μ₁ > 0: a paper rate");
    assert_encloses("q", r.q.inf(), r.q.sup(), q, REL);
    let claim = c.certificate.rates.paper.as_ref().expect("rate claimed");
    assert_encloses("rate", claim.lower, claim.upper, rate, REL);
    assert_encloses(
        "constant",
        claim.constant.lower,
        claim.constant.upper,
        constant,
        REL,
    );
    assert!(c.certificate.notes.is_empty(), "{:?}", c.certificate.notes);
}

/// T = π: the window starting at t₀ = π sees no edge at all (every edge is off from d_i·2π ≤ π
/// to the end of the period, and the first sample is 0), so μ₁ = 0 exactly and the paper's
/// theorem gives no rate.
#[test]
fn window_pi_is_not_persistently_exciting() {
    let net = Net::read(&fixture_dir());
    let window = std::f64::consts::PI;
    let c = run(
        &fixture_dir().join("network.toml"),
        Some("3.141592653589793"),
        Some(&TREE[..]),
    );
    let ind = compare(&c, &net, window);
    // An all-silent window exists (M = 0), so μ₁ = 0; float eigenvalues of nearly silent
    // windows may come out at −1e-16.
    assert!(ind.silent_starts > 0, "no silent window at T = π");
    assert!(
        ind.mu1.abs() < 1e-14,
        "independent μ₁ at T = π: {}",
        ind.mu1
    );
    // μ₂ = λ_max of the whole period's gramian (all activity lies in [0, π)).
    assert!((ind.mu2 - 19.3404).abs() < 1e-4);
    // Certified exactly: μ₁ ∈ [0, 0], with the silent tree edges named in the notes.
    let mu1 = &c.certificate.pe.mu1;
    assert_eq!((mu1.lower, mu1.upper), (0.0, 0.0), "{mu1:?}");
    let (lmin_at, _) = (ind.lmin_max_at)(mu1.start);
    assert!(
        lmin_at.abs() < 1e-12,
        "the μ₁ witness {} is not a singular window: λ_min {lmin_at}",
        mu1.start
    );
    assert!(c.analysis.rate.is_none());
    assert!(c.certificate.rates.paper.is_none());
    let notes = &c.certificate.notes;
    assert!(
        notes
            .iter()
            .any(|n| n.contains("silent tree edges: e1, e2, e3") && n.contains("no rate")),
        "{notes:?}"
    );
}

/// T = 5: every window excites every direction but `M(t₀)` depends on `t₀`, so the infimum and
/// supremum are attained at particular breakpoints.
#[test]
fn window_five_varies_with_the_start() {
    let net = Net::read(&fixture_dir());
    let c = run(
        &fixture_dir().join("network.toml"),
        Some("5.0"),
        Some(&TREE[..]),
    );
    let ind = compare(&c, &net, 5.0);
    assert!(ind.mu1 > 0.0 && ind.silent_starts == 0);
    // M varies: λ_min at the μ₂ witness differs from μ₁ noticeably.
    let (lmin_at_mu2, _) = (ind.lmin_max_at)(c.certificate.pe.mu2.start);
    let (_, lmax_at_mu1) = (ind.lmin_max_at)(c.certificate.pe.mu1.start);
    assert!(
        lmin_at_mu2 > ind.mu1 * 1.01 || lmax_at_mu1 < ind.mu2 * 0.99,
        "M(t₀) does not vary: λ_min at μ₂'s start {lmin_at_mu2}, μ₁ {}",
        ind.mu1
    );
    let (lmin, lmax) = lambda_reference(&net);
    let [_, rate, constant] = paper(net.gain, lmin, lmax, ind.mu1, ind.mu2, 3, 5.0);
    let claim = c.certificate.rates.paper.as_ref().expect("rate claimed");
    assert_encloses("rate (T = 5)", claim.lower, claim.upper, rate, REL);
    assert_encloses(
        "constant (T = 5)",
        claim.constant.lower,
        claim.constant.upper,
        constant,
        REL,
    );
}

/// The fixture copied with `periodic = false`.
fn aperiodic_copy(test: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("pecert-paper-values-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let toml = std::fs::read_to_string(fixture_dir().join("network.toml")).unwrap();
    assert!(toml.contains("periodic = true"));
    std::fs::write(
        dir.join("network.toml"),
        toml.replace("periodic = true", "periodic = false"),
    )
    .unwrap();
    std::fs::copy(fixture_dir().join("weights.csv"), dir.join("weights.csv")).unwrap();
    dir
}

/// Finite horizon, T = 3: starts t₀ ∈ [0, 2π − 3]. Windows starting after π see no edge, so
/// μ₁ = 0; μ₂ is attained early.
#[test]
fn aperiodic_window_three() {
    let dir = aperiodic_copy("three");
    let net = Net::read(&dir);
    assert!(!net.periodic);
    let c = run(&dir.join("network.toml"), Some("3.0"), Some(&TREE[..]));
    assert!(!c.certificate.assumptions.periodic);
    let ind = compare(&c, &net, 3.0);
    assert!(ind.silent_starts > 0, "no silent window at T = 3");
    assert!(ind.mu1.abs() < 1e-14, "independent μ₁: {}", ind.mu1);
    let mu1 = &c.certificate.pe.mu1;
    assert_eq!((mu1.lower, mu1.upper), (0.0, 0.0), "{mu1:?}");
    // The witness window is singular (its active edges e4, e5 do not connect the graph).
    let lmin_at = (ind.lmin_max_at)(mu1.start).0;
    assert!(
        lmin_at.abs() < 1e-12,
        "witness {}: λ_min {lmin_at}",
        mu1.start
    );
    assert!(
        c.certificate.notes.iter().any(|n| n.contains("silent")),
        "{:?}",
        c.certificate.notes
    );
    assert!(c.certificate.rates.paper.is_none());
    // Witnesses lie in the finite domain [t_0, t_N − T].
    let last = net.times[net.times.len() - 1] - 3.0;
    for s in [mu1.start, c.certificate.pe.mu2.start] {
        assert!(
            (0.0..=last).contains(&s),
            "witness start {s} outside [0, {last}]"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Finite horizon, T = 5: the last window [2π − 5, 2π] still sees e3, e4, e5 (a connected set
/// of edges), so μ₁ > 0; the periodic starts include these, so the periodic μ₁ is no larger.
#[test]
fn aperiodic_window_five() {
    let dir = aperiodic_copy("five");
    let net = Net::read(&dir);
    let c = run(&dir.join("network.toml"), Some("5.0"), Some(&TREE[..]));
    let ind = compare(&c, &net, 5.0);
    assert!(ind.mu1 > 0.0 && ind.silent_starts == 0);
    let periodic = pe(&Net::read(&fixture_dir()), tree(&net, &TREE), 5.0);
    assert!(
        ind.mu1 >= periodic.mu1 * (1.0 - 1e-12),
        "{} vs {}",
        ind.mu1,
        periodic.mu1
    );
    let (lmin, lmax) = lambda_reference(&net);
    let [_, rate, _] = paper(net.gain, lmin, lmax, ind.mu1, ind.mu2, 3, 5.0);
    let claim = c.certificate.rates.paper.as_ref().expect("rate claimed");
    assert_encloses(
        "rate (finite horizon, T = 5)",
        claim.lower,
        claim.upper,
        rate,
        REL,
    );
    let _ = std::fs::remove_dir_all(&dir);
}
