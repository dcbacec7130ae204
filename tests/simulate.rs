//! `pecert simulate`: the exact propagation against independent computations (a fine RK4 on
//! the weights read straight from the CSV, the conserved mean, the closed form of two agents,
//! the periodic repetition), the certified envelopes on every fixture, the CSV and SVG
//! outputs, bad arguments (exit 2), and the two extra fixtures against their generators.

use std::path::{Path, PathBuf};
use std::process::Command;

use pecert::app::{simulate, SimulateArgs};
use pecert::fixture::{write_finite_log_fixture, write_switching_fixture};
use pecert::model::load_network;
use pecert::report::simulate::{
    check_envelopes, propagate, propagate_with_trees, Envelope, Norm, SimSpec, Trace,
};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn fixture(name: &str) -> PathBuf {
    root().join("fixtures").join(name).join("network.toml")
}

fn tmp(test: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pecert-sim-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The fixtures with an initial state and a horizon for each.
const CASES: [(&str, &str, Option<&str>, &str); 3] = [
    (
        "paper-4-agents",
        "0.1,0.1,0.77,0.8",
        Some("0.8,0.1,0.78,0"),
        "20",
    ),
    ("switching", "0,1,2,3,4", Some("4,0,3,1,2"), "15"),
    ("finite-log", "1,-1,0.5,2,-2,0", None, "29.048"),
];

/// Reads a weights CSV independently of the library: times and rows of weights.
fn read_csv(path: &Path) -> (Vec<f64>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut times = Vec::new();
    let mut rows = Vec::new();
    for line in text.lines().skip(1) {
        let mut cells = line.split(',').map(|c| c.trim().parse::<f64>().unwrap());
        times.push(cells.next().unwrap());
        rows.push(cells.collect());
    }
    (times, rows)
}

/// `ẋ = −k L x` with `L = Σ_e w_e (u_h − u_t)(u_h − u_t)ᵀ`, one RK4 step of length `h`.
fn rk4_step(x: &mut [f64], edges: &[(usize, usize)], w: &[f64], k: f64, h: f64) {
    let f = |x: &[f64]| -> Vec<f64> {
        let mut d = vec![0.0; x.len()];
        for (e, &(a, b)) in edges.iter().enumerate() {
            let flow = k * w[e] * (x[a] - x[b]);
            d[a] -= flow;
            d[b] += flow;
        }
        d
    };
    let add = |x: &[f64], d: &[f64], s: f64| -> Vec<f64> {
        x.iter().zip(d).map(|(a, b)| a + s * b).collect()
    };
    let k1 = f(x);
    let k2 = f(&add(x, &k1, h / 2.0));
    let k3 = f(&add(x, &k2, h / 2.0));
    let k4 = f(&add(x, &k3, h));
    for i in 0..x.len() {
        x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
}

/// RK4 with steps of at most `hmax` over the held segments, read from the CSV, returning the
/// state at every sample time after `t_0` up to (and at) `until` — the simulator's output
/// times for a single period.
#[allow(clippy::too_many_arguments)]
fn rk4_trace(
    edges: &[(usize, usize)],
    times: &[f64],
    rows: &[Vec<f64>],
    end: f64,
    k: f64,
    x0: &[f64],
    until: f64,
    hmax: f64,
) -> Vec<(f64, Vec<f64>)> {
    let mut x = x0.to_vec();
    let mut out = vec![(times[0], x.clone())];
    for i in 0..times.len() {
        let a = times[i];
        let b = if i + 1 < times.len() {
            times[i + 1]
        } else {
            end
        };
        let b = b.min(until);
        let steps = ((b - a) / hmax).ceil().max(1.0) as usize;
        let h = (b - a) / steps as f64;
        for _ in 0..steps {
            rk4_step(&mut x, edges, &rows[i], k, h);
        }
        out.push((b, x.clone()));
        if b >= until {
            break;
        }
    }
    out
}

fn edges_of(net: &pecert::model::Network) -> Vec<(usize, usize)> {
    net.graph.edges.iter().map(|e| (e.head, e.tail)).collect()
}

fn run(net: &pecert::model::Network, x0: &[f64], y0: Option<&[f64]>, until: f64) -> Trace {
    let spec = SimSpec {
        gain: net.gain.nearest,
        x0: x0.to_vec(),
        y0: y0.map(<[f64]>::to_vec),
        until,
    };
    let tree: Vec<usize> = (0..net.graph.n() - 1).collect();
    propagate(net, &tree, &spec, &mut |_| {}).unwrap()
}

#[test]
fn exact_propagation_agrees_with_fine_rk4() {
    // Non-uniform finite log (300 segments) and one period of the paper example.
    let cases: [(&str, &[f64], f64); 3] = [
        ("finite-log", &[1.0, -1.0, 0.5, 2.0, -2.0, 0.0], 29.048),
        ("finite-log", &[0.3, 0.0, 0.0, 0.0, 0.0, -0.7], 7.77),
        (
            "paper-4-agents",
            &[0.1, 0.1, 0.77, 0.8],
            std::f64::consts::TAU,
        ),
    ];
    for (name, x0, until) in cases {
        let net = load_network(&fixture(name)).unwrap();
        let (times, rows) = read_csv(&root().join("fixtures").join(name).join("weights.csv"));
        let trace = run(&net, x0, None, until);
        let reference = rk4_trace(
            &edges_of(&net),
            &times,
            &rows,
            net.signals.end.nearest,
            1.0,
            x0,
            until,
            5e-4,
        );
        assert_eq!(trace.times.len(), reference.len(), "{name}: output times");
        let mut worst = 0.0f64;
        for (j, (t, x)) in reference.iter().enumerate() {
            assert!(
                (trace.times[j] - t).abs() <= 1e-12 * t.abs().max(1.0),
                "{name}: time {j}: {} vs {t}",
                trace.times[j]
            );
            for (a, b) in trace.x[j].iter().zip(x) {
                worst = worst.max((a - b).abs());
            }
        }
        eprintln!("{name} until {until}: RK4 max difference {worst:e}");
        assert!(
            worst <= 1e-10,
            "{name} until {until}: RK4 differs by {worst:e}"
        );
        assert_eq!(*trace.times.last().unwrap(), until);
    }
}

#[test]
fn mean_is_conserved_and_norms_match_the_states() {
    let net = load_network(&fixture("switching")).unwrap();
    let x0 = [0.0, 1.0, 2.0, 3.0, 4.0];
    let y0 = [4.0, 0.0, 3.0, 1.0, 2.5];
    let tr = run(&net, &x0, Some(&y0), 13.3);
    let (mx, my) = (2.0, 2.1);
    let y = tr.y.as_ref().unwrap();
    #[allow(clippy::needless_range_loop)]
    for j in 0..tr.times.len() {
        let sx: f64 = tr.x[j].iter().sum::<f64>() / 5.0;
        let sy: f64 = y[j].iter().sum::<f64>() / 5.0;
        assert!(
            (sx - mx).abs() < 1e-12 && (sy - my).abs() < 1e-12,
            "row {j}"
        );
        // ‖δ‖ from the positions.
        let d: f64 = tr.x[j]
            .iter()
            .map(|v| (v - mx).powi(2))
            .chain(y[j].iter().map(|v| (v - my).powi(2)))
            .sum::<f64>()
            .sqrt();
        assert!(
            (d - tr.disagreement[j]).abs() <= 1e-12 + 1e-9 * d,
            "row {j}"
        );
        // ‖x_T‖ for the tree e1..e4 from the positions.
        let t: f64 = (0..4)
            .map(|e| {
                let ed = &net.graph.edges[e];
                (tr.x[j][ed.head] - tr.x[j][ed.tail]).powi(2)
                    + (y[j][ed.head] - y[j][ed.tail]).powi(2)
            })
            .sum::<f64>()
            .sqrt();
        assert!((t - tr.tree_norm[j]).abs() <= 1e-12 + 1e-9 * t, "row {j}");
    }
    assert_eq!(tr.x[0], x0.to_vec());
    assert_eq!(y[0], y0.to_vec());
}

/// Writes a network file and CSV into `dir`.
fn write_net(dir: &Path, toml: &str, csv: &str) -> PathBuf {
    std::fs::write(dir.join("network.toml"), toml).unwrap();
    std::fs::write(dir.join("w.csv"), csv).unwrap();
    dir.join("network.toml")
}

#[test]
fn two_agents_follow_the_closed_form() {
    // x1 − x2 decays as exp(−2k ∫w): weights 0.5 on [0, 0.3), 0 on [0.3, 1.1), 2 on
    // [1.1, 1.25), 1.5 on [1.25, 2); k = 0.7; finite horizon.
    let dir = tmp("two");
    let path = write_net(
        &dir,
        "name = \"two\"\ngain = 0.7\nnodes = 2\nedges = [[\"1\", \"2\"]]\n[signals]\n\
         file = \"w.csv\"\nend = 2.0\nperiodic = false\n",
        "t,e1\n0,0.5\n0.3,0\n1.1,2\n1.25,1.5\n",
    );
    let net = load_network(&path).unwrap();
    let integral = |t: f64| -> f64 {
        let seg = [
            (0.0, 0.3, 0.5),
            (0.3, 1.1, 0.0),
            (1.1, 1.25, 2.0),
            (1.25, 2.0, 1.5),
        ];
        seg.iter()
            .map(|&(a, b, w)| w * (t.min(b) - a).max(0.0))
            .sum()
    };
    for until in [2.0, 1.7, 1.1, 0.0] {
        let tr = run(&net, &[3.0, -1.0], None, until);
        for (j, &t) in tr.times.iter().enumerate() {
            let diff = 4.0 * (-2.0 * 0.7 * integral(t)).exp();
            let got = tr.x[j][0] - tr.x[j][1];
            assert!(
                (got - diff).abs() <= 1e-13 * diff.abs().max(1e-300) + 1e-15,
                "until {until}, t = {t}: {got} vs {diff}"
            );
            assert!((tr.x[j][0] + tr.x[j][1] - 2.0).abs() < 1e-14);
        }
        assert_eq!(*tr.times.last().unwrap(), until);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn periodic_extension_repeats_the_signal() {
    let net = load_network(&fixture("switching")).unwrap();
    let tau = 3.0;
    let x0 = [0.0, 1.0, 2.0, 3.0, 4.0];
    let tr = run(&net, &x0, None, 2.0 * tau);
    let per = net.signals.len();
    assert_eq!(tr.times.len(), 2 * per + 1);
    for j in 0..=per {
        assert!((tr.times[j + per] - tr.times[j] - tau).abs() < 1e-12);
    }
    // From x(τ), one more period gives x(2τ): the same transitions again.
    let again = run(&net, &tr.x[per], None, tau);
    for (a, b) in again.x.last().unwrap().iter().zip(tr.x.last().unwrap()) {
        assert!((a - b).abs() < 1e-12, "{a} vs {b}");
    }
    // Disagreement never grows.
    for w in tr.disagreement.windows(2) {
        assert!(w[1] <= w[0] * (1.0 + 1e-12));
    }
}

#[test]
fn every_certified_envelope_holds_on_every_fixture() {
    for (name, x0, y0, until) in CASES {
        let s = simulate(&SimulateArgs {
            network: fixture(name),
            x0: x0.into(),
            y0: y0.map(Into::into),
            until: until.into(),
            quiet: true,
            ..Default::default()
        })
        .unwrap();
        let names: Vec<&str> = s.checks.iter().map(|c| c.envelope.name.as_str()).collect();
        assert!(names.contains(&"paper"), "{name}: {names:?}");
        assert!(names.contains(&"contraction"), "{name}: {names:?}");
        if name != "finite-log" {
            assert!(names.contains(&"periodic"), "{name}: {names:?}");
        }
        for c in &s.checks {
            assert!(
                c.held,
                "{name}: SOUNDNESS: envelope {} violated at t = {:?} (ratio {})",
                c.envelope.name, c.first_violation, c.closest
            );
            assert!(c.closest > 0.0 && c.closest <= 1.0);
        }
        assert_eq!(s.code, 0);
        assert_eq!(s.json["held"], true);
    }
}

#[test]
fn a_too_fast_envelope_is_reported_violated() {
    let net = load_network(&fixture("switching")).unwrap();
    let tr = run(&net, &[0.0, 1.0, 2.0, 3.0, 4.0], None, 6.0);
    let fake = Envelope {
        name: "fake".into(),
        norm: Norm::Disagreement,
        rate: 5.0,
        constant: 1.0,
        tree: None,
        steps: Vec::new(),
    };
    let c = &check_envelopes(&tr, &[fake])[0];
    assert!(!c.held);
    assert!(c.closest > 1.0);
    assert!(c.first_violation.is_some_and(|t| t > 0.0));
}

fn pecert(dir: &Path, args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_pecert"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

#[test]
fn csv_has_the_header_and_one_row_per_output_time_ending_at_until() {
    let dir = tmp("csv");
    let net = fixture("switching");
    let net = net.to_str().unwrap();
    let (code, out, err) = pecert(
        &dir,
        &[
            "simulate",
            net,
            "--x0",
            "0,1,2,3,4",
            "--y0",
            "-1,0,1,0,-1",
            "--until",
            "4.53",
            "--csv",
            "out/trace.csv",
            "--quiet",
        ],
    );
    assert_eq!(code, 0, "{out}{err}");
    assert!(err.is_empty(), "stderr not silent: {err}");
    let text = std::fs::read_to_string(dir.join("out/trace.csv")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "t,x1,x2,x3,x4,x5,y1,y2,y3,y4,y5");
    // Samples every 1/16: t = 0, 1/16, …, 72/16 = 4.5, then 4.53.
    assert_eq!(lines.len(), 1 + 73 + 1);
    let last: Vec<f64> = lines[lines.len() - 1]
        .split(',')
        .map(|c| c.parse().unwrap())
        .collect();
    assert_eq!(last[0], 4.53);
    assert_eq!(last.len(), 11);
    let first: Vec<&str> = lines[1].split(',').collect();
    assert_eq!(
        first,
        ["0", "0", "1", "2", "3", "4", "-1", "0", "1", "0", "-1"]
    );
    for (j, l) in lines[1..lines.len() - 1].iter().enumerate() {
        let t: f64 = l.split(',').next().unwrap().parse().unwrap();
        assert_eq!(t, j as f64 / 16.0);
    }
    assert!(
        out.contains("wrote     out/trace.csv (trace, 74 rows)"),
        "{out}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn finite_horizon_refuses_until_beyond_t_n() {
    let dir = tmp("horizon");
    let net = fixture("finite-log");
    let net = net.to_str().unwrap();
    let x0 = "1,0,0,0,0,0";
    let (code, out, err) = pecert(&dir, &["simulate", net, "--x0", x0, "--until", "29.049"]);
    assert_eq!(code, 2, "{out}{err}");
    assert!(
        err.contains("beyond the finite horizon t_N = 29.048"),
        "{err}"
    );
    let (code, out, err) = pecert(
        &dir,
        &[
            "simulate", net, "--x0", x0, "--until", "29.048", "--csv", "t.csv",
        ],
    );
    assert_eq!(code, 0, "{out}{err}");
    let text = std::fs::read_to_string(dir.join("t.csv")).unwrap();
    assert!(text.lines().last().unwrap().starts_with("29.048,"));
    assert_eq!(text.lines().count(), 1 + 301);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_arguments_are_exit_2_with_a_message() {
    let dir = tmp("bad");
    let net = fixture("paper-4-agents");
    let net = net.to_str().unwrap();
    let cases: [(&[&str], &str); 7] = [
        (
            &["--x0", "1,2,3", "--until", "1"],
            "expected 4 comma-separated values",
        ),
        (
            &["--x0", "1,2,x,4", "--until", "1"],
            "value 3 `x` is not a finite number",
        ),
        (
            &["--x0", "1,2,3,4", "--y0", "1,2", "--until", "1"],
            "pecert: --y0: expected 4 comma-separated values",
        ),
        (&["--x0", "1,2,3,4", "--until", "-1"], "must not be earlier"),
        (
            &["--x0", "1,2,3,4", "--until", "soon"],
            "`soon` is not a decimal number",
        ),
        (
            &["--x0", "1,2,3,4", "--until", "1", "--gain", "0"],
            "the gain must be > 0",
        ),
        (
            &[
                "--x0",
                "1,2,3,4",
                "--until",
                "1",
                "--plot",
                "/proc/nope/p.svg",
            ],
            "cannot write the plot",
        ),
    ];
    for (args, msg) in cases {
        let mut all = vec!["simulate", net];
        all.extend_from_slice(args);
        let (code, out, err) = pecert(&dir, &all);
        assert_eq!(code, 2, "{args:?}: {out}{err}");
        assert!(err.contains(msg), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    let (code, _, err) = pecert(
        &dir,
        &["simulate", "missing.toml", "--x0", "1", "--until", "1"],
    );
    assert_eq!(code, 2);
    assert!(err.contains("missing.toml"), "{err}");
    // Negative values are values.
    let (code, out, err) = pecert(
        &dir,
        &[
            "simulate",
            net,
            "--x0",
            "-1,-2,3,4",
            "--until",
            "0.5",
            "--json",
        ],
    );
    assert_eq!(code, 0, "{out}{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["mean"][0], 1.0);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Parses an SVG and returns (axis labels, series ids).
fn svg_parts(text: &str) -> (Vec<String>, Vec<String>) {
    let doc = roxmltree::Document::parse(text).expect("the SVG parses as XML");
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "svg");
    assert_eq!(
        root.tag_name().namespace(),
        Some("http://www.w3.org/2000/svg")
    );
    let mut labels = Vec::new();
    let mut series = Vec::new();
    for n in doc.descendants() {
        match n.attribute("class") {
            Some("axis-label") => labels.push(n.text().unwrap_or("").to_string()),
            Some("series") => series.push(n.attribute("data-id").unwrap().to_string()),
            _ => {}
        }
    }
    (labels, series)
}

#[test]
fn each_plot_parses_with_axis_labels_and_one_series_per_bound() {
    let dir = tmp("svg");
    for (name, x0, y0, until) in CASES {
        let plot = dir.join(format!("{name}.svg"));
        let s = simulate(&SimulateArgs {
            network: fixture(name),
            x0: x0.into(),
            y0: y0.map(Into::into),
            until: until.into(),
            plot: Some(plot.clone()),
            quiet: true,
            ..Default::default()
        })
        .unwrap();
        let text = std::fs::read_to_string(&plot).unwrap();
        let (labels, series) = svg_parts(&text);
        let two_d = y0.is_some();
        let (tree, dis) = if two_d {
            ("‖(x_T, y_T)‖₂  (log scale)", "‖(δ_x, δ_y)‖₂  (log scale)")
        } else {
            ("‖x_T‖₂  (log scale)", "‖δ‖₂  (log scale)")
        };
        let mut expected: Vec<&str> = if two_d {
            vec!["x", "y", "t", tree, "t", dis]
        } else {
            vec!["t", "x_i(t)", "t", tree, "t", dis]
        };
        // Claims in another tree's coordinates (paper_best) get a panel of that tree's norm.
        let others = s
            .checks
            .iter()
            .filter(|c| c.envelope.tree.is_some())
            .count();
        if others > 0 {
            expected.push("t");
            expected.push(if two_d {
                "‖(x_T', y_T')‖₂  (log scale)"
            } else {
                "‖x_T'‖₂  (log scale)"
            });
            assert_eq!(
                series.iter().filter(|s| *s == "norm:tree_edges:1").count(),
                1,
                "{name}"
            );
        }
        assert_eq!(labels, expected, "{name}");
        // One series per certified bound, each once, and the two norms.
        for c in &s.checks {
            let id = format!("envelope:{}", c.envelope.name);
            assert_eq!(
                series.iter().filter(|s| **s == id).count(),
                1,
                "{name}: {id} in {series:?}"
            );
        }
        let envs = series.iter().filter(|s| s.starts_with("envelope:")).count();
        assert_eq!(envs, s.checks.len(), "{name}");
        assert!(envs >= 2, "{name}");
        for id in ["norm:tree_edges", "norm:disagreement", "consensus"] {
            assert_eq!(
                series.iter().filter(|s| *s == id).count(),
                1,
                "{name}: {id}"
            );
        }
        let agents = series.iter().filter(|s| s.starts_with("agent:")).count();
        assert_eq!(agents, s.trace.n, "{name}");
        // Log axes have power-of-ten tick labels.
        assert!(text.contains(">10</text>"), "{name}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn extra_fixtures_match_their_generators() {
    let dir = tmp("fixtures");
    type Generator = fn(&Path) -> std::io::Result<()>;
    let gens: [(&str, Generator); 2] = [
        ("switching", write_switching_fixture),
        ("finite-log", write_finite_log_fixture),
    ];
    for (name, write) in gens {
        let d = dir.join(name);
        write(&d).unwrap();
        for file in ["network.toml", "weights.csv"] {
            let fresh = std::fs::read(d.join(file)).unwrap();
            let kept = std::fs::read(root().join("fixtures").join(name).join(file)).unwrap();
            assert!(
                fresh == kept,
                "fixtures/{name}/{file} differs from its generator; regenerate with \
                 `cargo run --release -- fixture {name} fixtures/{name}`"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn extra_fixtures_have_the_promised_shape() {
    // Switching: G1, G2, G3 each disconnected, their union connected, period 3.
    let net = load_network(&fixture("switching")).unwrap();
    assert!(net.signals.periodic);
    assert_eq!(net.signals.end.nearest, 3.0);
    let mut union = vec![false; net.graph.m()];
    for g in 0..3 {
        let row = net.signals.weights.nominal_row(g * 16);
        let on: Vec<usize> = (0..net.graph.m()).filter(|&e| row[e] > 0.0).collect();
        assert!(
            net.graph.components_with(Some(&on)).len() > 1,
            "G{} alone",
            g + 1
        );
        for j in g * 16..(g + 1) * 16 {
            assert_eq!(
                net.signals.weights.nominal_row(j),
                row,
                "held for one time unit"
            );
        }
        for e in on {
            union[e] = true;
        }
    }
    let all: Vec<usize> = (0..net.graph.m()).filter(|&e| union[e]).collect();
    assert_eq!(net.graph.components_with(Some(&all)).len(), 1);
    // Finite log: 6 agents, 300 irregular samples, not periodic.
    let net = load_network(&fixture("finite-log")).unwrap();
    assert!(!net.signals.periodic);
    assert_eq!(net.graph.n(), 6);
    assert_eq!(net.signals.len(), 300);
    let t: Vec<f64> = net.signals.times.iter().map(|d| d.nearest).collect();
    let gaps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let (lo, hi) = gaps
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &g| (a.min(g), b.max(g)));
    assert!(
        lo >= 0.039 && hi <= 0.161 && hi - lo > 0.1,
        "gaps {lo}..{hi}"
    );
}

/// Rewrites the two extra fixtures:
/// `cargo test --release --test simulate -- --ignored regenerate`.
#[test]
#[ignore = "writes fixtures/switching and fixtures/finite-log; run by hand to regenerate"]
fn regenerate() {
    write_switching_fixture(&root().join("fixtures/switching")).unwrap();
    write_finite_log_fixture(&root().join("fixtures/finite-log")).unwrap();
}

/// `‖D_Tᵀx‖₂` over both coordinates for the tree named `tree`, from the trace's positions
/// (independent of the simulator's own norms, which it computes from the disagreement).
fn tree_norm_from_positions(net: &pecert::model::Network, tr: &Trace, tree: &[&str]) -> Vec<f64> {
    let idx: Vec<usize> = tree
        .iter()
        .map(|n| net.graph.edges.iter().position(|e| e.name == *n).unwrap())
        .collect();
    (0..tr.times.len())
        .map(|j| {
            let mut s = 0.0;
            for &e in &idx {
                let ed = &net.graph.edges[e];
                s += (tr.x[j][ed.head] - tr.x[j][ed.tail]).powi(2);
                if let Some(y) = &tr.y {
                    s += (y[j][ed.head] - y[j][ed.tail]).powi(2);
                }
            }
            f64::sqrt(s)
        })
        .collect()
}

/// The certificate's `paper_best` witness tree, read from the certificate JSON.
fn paper_best_tree(s: &pecert::app::Simulated) -> Vec<String> {
    let v = serde_json::to_value(&s.certified.certificate.rates).unwrap();
    v.pointer("/paper_best/witness/paper_best/tree")
        .expect("the paper fixture certifies paper_best with a witness tree")
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t.as_str().unwrap().to_string())
        .collect()
}

#[test]
fn paper_best_is_checked_in_its_own_trees_coordinates() {
    let (_, x0, y0, until) = CASES[0];
    let s = simulate(&SimulateArgs {
        network: fixture("paper-4-agents"),
        x0: x0.into(),
        y0: y0.map(Into::into),
        until: until.into(),
        quiet: true,
        ..Default::default()
    })
    .unwrap();
    let net = &s.certified.network;
    let witness = paper_best_tree(&s);
    let own: Vec<&str> = s
        .trace
        .tree
        .iter()
        .map(|&e| net.graph.edges[e].name.as_str())
        .collect();
    assert_ne!(witness, own, "the fixture's paper_best is in another tree");
    let c = s
        .checks
        .iter()
        .find(|c| c.envelope.name == "paper_best")
        .expect("paper_best is checked");
    assert!(c.checked && c.held, "{c:?}");
    let names: Vec<&str> = c
        .envelope
        .tree
        .as_ref()
        .unwrap()
        .iter()
        .map(|&e| net.graph.edges[e].name.as_str())
        .collect();
    assert_eq!(names, witness);
    // The rate and constant are the certificate's proved ends.
    let v = serde_json::to_value(&s.certified.certificate.rates).unwrap();
    assert_eq!(c.envelope.rate, v["paper_best"]["lower"].as_f64().unwrap());
    assert_eq!(
        c.envelope.constant,
        v["paper_best"]["constant"]["upper"].as_f64().unwrap()
    );
    // The margin, recomputed from the positions on the witness tree: max_t ‖x_T'(t)‖ / bound.
    let w: Vec<&str> = witness.iter().map(String::as_str).collect();
    let norms = tree_norm_from_positions(net, &s.trace, &w);
    let t0 = s.trace.times[0];
    let ratio = s
        .trace
        .times
        .iter()
        .zip(&norms)
        .map(|(&t, &v)| v / (c.envelope.constant * (-c.envelope.rate * (t - t0)).exp() * norms[0]))
        .fold(0.0, f64::max);
    assert!(ratio > 0.0 && ratio <= 1.0);
    assert!(
        (ratio - c.closest).abs() <= 1e-9,
        "{ratio} vs {}",
        c.closest
    );
    // ‖x_T'‖ differs from the main tree's ‖x_T‖ (so the right norm was checked).
    assert!((norms[0] - s.trace.tree_norm[0]).abs() > 0.1);
    // The text and JSON report it with its margin.
    let line = s
        .text
        .lines()
        .find(|l| l.starts_with("envelope  paper_best"))
        .expect("a paper_best line");
    assert!(
        line.contains("‖x_T'(t)‖₂ ≤") && line.contains("held at all"),
        "{line}"
    );
    assert!(s.text.contains(&format!("tree T' = {}", witness.join(","))));
    let j = s.json["envelopes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["name"] == "paper_best")
        .unwrap();
    assert_eq!(j["held"], true);
    assert_eq!(j["tree"], serde_json::json!(witness));
    let r = j["closest_ratio"].as_f64().unwrap();
    assert!((r - ratio).abs() <= 1e-9 * ratio);
}

#[test]
fn a_raised_paper_best_rate_is_reported_violated_on_its_tree() {
    let (_, x0, y0, until) = CASES[0];
    let s = simulate(&SimulateArgs {
        network: fixture("paper-4-agents"),
        x0: x0.into(),
        y0: y0.map(Into::into),
        until: until.into(),
        quiet: true,
        ..Default::default()
    })
    .unwrap();
    let net = &s.certified.network;
    let honest = s
        .checks
        .iter()
        .find(|c| c.envelope.name == "paper_best")
        .unwrap()
        .envelope
        .clone();
    // The true decay of ‖x_T'‖ over [0, 20], from the positions: ln(‖x_T'(0)‖/‖x_T'(20)‖)/20.
    let witness = paper_best_tree(&s);
    let w: Vec<&str> = witness.iter().map(String::as_str).collect();
    let norms = tree_norm_from_positions(net, &s.trace, &w);
    let last = norms.len() - 1;
    let decay = (norms[0] / norms[last]).ln() / (s.trace.times[last] - s.trace.times[0]);
    assert!(decay > 0.1, "{decay}");
    // A tampered claim: rate raised 20 % above the true decay, constant kept.
    let tampered = Envelope {
        rate: 1.2 * decay + (honest.constant.ln() / 20.0),
        ..honest.clone()
    };
    let tr = propagate_with_trees(
        net,
        &s.trace.tree,
        &[honest.tree.clone().unwrap()],
        &s.spec,
        &mut |_| {},
    )
    .unwrap();
    let checks = check_envelopes(&tr, &[honest.clone(), tampered]);
    assert!(checks[0].held && checks[0].checked);
    assert!(checks[1].checked && !checks[1].held, "{:?}", checks[1]);
    assert!(checks[1].closest > 1.0);
    assert!(checks[1]
        .first_violation
        .is_some_and(|t| t > 0.0 && t <= 20.0));
    // Without the witness tree in the trace the envelope is not checked, and not held.
    let bare = propagate(net, &s.trace.tree, &s.spec, &mut |_| {}).unwrap();
    let c = &check_envelopes(&bare, &[honest])[0];
    assert!(!c.checked && !c.held);
}
