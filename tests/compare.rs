//! `pecert compare`: the table (one row per gain), the JSON (keys named after the bounds), no
//! certified rate above the Floquet estimate, the paper's k-dependence corrected, the plot
//! (parses, axis labels, one labelled line per bound, gaps where a bound is not proved), and
//! bad `--gains` lists (exit 2 naming the field and the item).

use std::path::{Path, PathBuf};
use std::process::Command;

use pecert::app::{compare, parse_gains, CompareArgs, Compared};
use pecert::report::compare::{comparison_svg, Bound, Comparison, Row};

const FIXTURES: [&str; 3] = ["paper-4-agents", "switching", "finite-log"];

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures")
        .join(name)
        .join("network.toml")
}

fn tmp(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pecert-compare-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn run(name: &str, gains: &str, optimize: bool, plot: Option<PathBuf>) -> Compared {
    compare(&CompareArgs {
        network: fixture(name),
        gains: Some(gains.into()),
        plot,
        optimize,
        quiet: true,
        ..Default::default()
    })
    .unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The table's rows: the lines after the heading (`gain …`) up to the first blank line.
fn table_rows(text: &str) -> Vec<&str> {
    text.lines()
        .skip_while(|l| !l.starts_with("gain "))
        .skip(1)
        .take_while(|l| !l.trim().is_empty())
        .collect()
}

#[test]
fn table_has_one_row_per_gain_starting_with_the_gain() {
    let gains = ["0.1", "0.5", "1", "2", "5", "10", "20", "50"];
    for name in FIXTURES {
        let c = run(name, &gains.join(","), false, None);
        let rows = table_rows(&c.text);
        assert_eq!(rows.len(), gains.len(), "{name}:\n{}", c.text);
        for (row, g) in rows.iter().zip(gains) {
            assert_eq!(row.split_whitespace().next(), Some(g), "{name}: {row}");
        }
        // The heading names every computed bound.
        let head = c.text.lines().find(|l| l.starts_with("gain ")).unwrap();
        for b in &c.comparison.computed {
            assert!(head.contains(b.key()), "{name}: {head}");
        }
        let periodic = name != "finite-log";
        assert_eq!(head.contains("floquet (estimate)"), periodic, "{head}");
        assert_eq!(c.comparison.computed.contains(&Bound::Periodic), periodic);
    }
}

#[test]
fn rows_keep_the_order_given_and_the_gains_as_written() {
    let c = run("paper-4-agents", " 10, 1.0 ,0.5", false, None);
    let rows = table_rows(&c.text);
    let first: Vec<&str> = rows
        .iter()
        .map(|r| r.split_whitespace().next().unwrap())
        .collect();
    assert_eq!(first, ["10", "1.0", "0.5"]);
    let ks: Vec<f64> = c.comparison.rows.iter().map(|r| r.gain).collect();
    assert_eq!(ks, [10.0, 1.0, 0.5]);
}

#[test]
fn not_proved_shows_as_a_dash() {
    // On the paper fixture the Euclidean contraction of one period is below the precision
    // floor at k = 50 (e⁻¹²⁹): not proved there, proved at k = 1.
    let c = run("paper-4-agents", "1,50", false, None);
    let r = &c.comparison.rows;
    assert!(r[0].rate(Bound::Contraction).is_some());
    assert!(r[1].rate(Bound::Contraction).is_none());
    let rows = table_rows(&c.text);
    let col = 1 + c
        .comparison
        .computed
        .iter()
        .position(|&b| b == Bound::Contraction)
        .unwrap();
    // Cells are "rate (ratio)" or "-"; count tokens up to the contraction column.
    let cells = |row: &str| -> Vec<String> {
        let mut out = Vec::new();
        let mut toks = row.split_whitespace().peekable();
        while let Some(t) = toks.next() {
            if t == "≈" {
                out.push(format!("≈ {}", toks.next().unwrap()));
            } else if toks.peek().is_some_and(|n| n.starts_with('(')) {
                out.push(format!("{t} {}", toks.next().unwrap()));
            } else {
                out.push(t.to_string());
            }
        }
        out
    };
    assert_ne!(cells(rows[0])[col], "-", "{}", rows[0]);
    assert_eq!(cells(rows[1])[col], "-", "{}", rows[1]);
    assert!(c.json["rows"][1]["contraction"].is_null());
}

#[test]
fn json_keys_are_named_after_the_bounds() {
    for name in FIXTURES {
        let c = run(name, "0.5,1,10", true, None);
        let j = &c.json;
        assert_eq!(j["network"], c.comparison.network.as_str());
        assert!(j["window"].as_f64().is_some_and(|w| w > 0.0), "{name}: {j}");
        let rows = j["rows"].as_array().unwrap();
        assert_eq!(rows.len(), 3);
        for (row, k) in rows.iter().zip([0.5, 1.0, 10.0]) {
            let obj = row.as_object().unwrap();
            for key in [
                "gain",
                "paper",
                "paper_best",
                "gramian",
                "contraction",
                "periodic",
                "lyapunov",
                "floquet",
            ] {
                assert!(obj.contains_key(key), "{name}: no `{key}` in {row}");
            }
            assert_eq!(row["gain"].as_f64(), Some(k));
            for b in Bound::ALL {
                let v = &row[b.key()];
                if v.is_null() {
                    continue;
                }
                let lower = v["lower"].as_f64().expect("lower");
                assert!(lower > 0.0, "{name}: {v}");
                let keys: Vec<&String> = v.as_object().unwrap().keys().collect();
                assert_eq!(keys, ["lower", "ratio"], "{name}: {v}");
                assert!(
                    c.comparison.computed.contains(&b),
                    "{name}: {} has a value but was not computed",
                    b.key()
                );
            }
            match name {
                "finite-log" => {
                    assert!(row["floquet"].is_null());
                    assert!(row["paper"]["ratio"].is_null());
                }
                _ => {
                    let f = row["floquet"]["estimate"].as_f64().expect("estimate");
                    let r = row["paper"]["lower"].as_f64().unwrap();
                    let q = row["paper"]["ratio"].as_f64().unwrap();
                    assert!((q - r / f).abs() <= 1e-15 * q.abs().max(1e-300));
                }
            }
        }
        // The paper's (and its best), gramian and contraction rates are always computed;
        // Lyapunov with --optimize.
        for key in ["paper", "paper_best", "gramian", "contraction", "lyapunov"] {
            assert!(
                j["computed"].as_array().unwrap().iter().any(|v| v == key),
                "{name}: {key} not computed"
            );
        }
    }
}

#[test]
fn no_certified_rate_exceeds_the_floquet_estimate() {
    for name in ["paper-4-agents", "switching"] {
        let c = run(name, "0.1,0.5,1,2,5,10,20,50", true, None);
        let mut checked = 0;
        for row in c.json["rows"].as_array().unwrap() {
            for b in Bound::ALL {
                let v = &row[b.key()];
                if v.is_null() {
                    continue;
                }
                let q = v["ratio"].as_f64().expect("a ratio for a periodic network");
                assert!(
                    q <= 1.0 + 1e-9,
                    "{name}: k = {}: {} = {} exceeds the Floquet estimate (ratio {q})",
                    row["gain"],
                    b.key(),
                    v["lower"]
                );
                checked += 1;
            }
        }
        assert!(checked >= 30, "{name}: only {checked} rates");
        assert!(!c.text.contains("WARNING"), "{}", c.text);
    }
}

#[test]
fn the_papers_rate_falls_with_k_while_the_true_rate_grows() {
    let c = run("paper-4-agents", "1,2,5,10,20,50", false, None);
    let rows = &c.comparison.rows;
    let paper: Vec<f64> = rows.iter().map(|r| r.rate(Bound::Paper).unwrap()).collect();
    let floquet: Vec<f64> = rows.iter().map(|r| r.floquet.unwrap()).collect();
    let periodic: Vec<f64> = rows
        .iter()
        .map(|r| r.rate(Bound::Periodic).unwrap())
        .collect();
    let best: Vec<f64> = rows
        .iter()
        .map(|r| r.rate(Bound::PaperBest).unwrap())
        .collect();
    for w in paper.windows(2) {
        assert!(w[1] < w[0], "paper's rate does not fall: {paper:?}");
    }
    for w in best.windows(2) {
        assert!(w[1] < w[0], "paper_best's rate does not fall: {best:?}");
    }
    for (p, b) in paper.iter().zip(&best) {
        assert!(b >= p, "paper_best {b} below the paper's rate {p}");
    }
    for w in floquet.windows(2) {
        assert!(w[1] > w[0], "Floquet rate does not grow: {floquet:?}");
    }
    for w in periodic.windows(2) {
        assert!(
            w[1] > w[0],
            "certified periodic rate does not grow: {periodic:?}"
        );
    }
    // Reference values at k = 1 (docs/design.md, "Reference numbers"): paper ≈ 1.4248e-5, Floquet ≈ 0.6001; k = 50
    // makes the paper's bound ~49× smaller while the true rate is ~34× larger.
    assert!((paper[0] - 1.4248e-5).abs() < 1e-8, "{}", paper[0]);
    assert!((floquet[0] - 0.6001).abs() < 1e-3, "{}", floquet[0]);
    assert!(paper[0] / paper[5] > 40.0 && floquet[5] / floquet[0] > 30.0);
    assert!(
        c.text.contains("from k = 1 to k = 50: paper ×"),
        "{}",
        c.text
    );
}

/// Parses an SVG: (figure title, axis labels with whitespace collapsed, series as (id, label,
/// number of polylines, number of markers)).
type SeriesInfo = (String, String, usize, usize);
fn svg_parts(text: &str) -> (String, Vec<String>, Vec<SeriesInfo>) {
    let doc = roxmltree::Document::parse(text).expect("the SVG parses as XML");
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "svg");
    assert_eq!(
        root.tag_name().namespace(),
        Some("http://www.w3.org/2000/svg")
    );
    let collapse = |s: &str| s.split_whitespace().collect::<Vec<_>>().join(" ");
    let mut title = String::new();
    let mut labels = Vec::new();
    let mut series = Vec::new();
    for n in doc.descendants() {
        match n.attribute("class") {
            Some("figure-title") => title = n.text().unwrap_or("").to_string(),
            Some("axis-label") => labels.push(collapse(n.text().unwrap_or(""))),
            Some("series") => {
                let count = |tag: &str| {
                    n.descendants()
                        .filter(|d| d.tag_name().name() == tag)
                        .count()
                };
                series.push((
                    n.attribute("data-id").unwrap().to_string(),
                    n.attribute("data-label").unwrap_or("").to_string(),
                    count("polyline") + count("path"),
                    count("circle"),
                ));
            }
            _ => {}
        }
    }
    (title, labels, series)
}

#[test]
fn the_plot_parses_with_axis_labels_and_one_labelled_line_per_bound() {
    let dir = tmp("svg");
    for name in FIXTURES {
        let plot = dir.join(format!("{name}.svg"));
        let c = run(name, "0.1,0.5,1,2,5,10,20,50", true, Some(plot.clone()));
        assert!(c.text.contains("plot written to"), "{}", c.text);
        let svg = std::fs::read_to_string(&plot).unwrap();
        let (title, labels, series) = svg_parts(&svg);
        assert!(title.contains(&c.comparison.network), "{title}");
        assert!(
            labels.iter().any(|l| l == "gain k (log scale)"),
            "{labels:?}"
        );
        assert!(
            labels.iter().any(|l| l == "certified rate (log scale)"),
            "{labels:?}"
        );
        for b in &c.comparison.computed {
            let id = format!("bound:{}", b.key());
            let found: Vec<&SeriesInfo> = series.iter().filter(|s| s.0 == id).collect();
            assert_eq!(found.len(), 1, "{name}: {id} in {series:?}");
            let (_, label, lines, _) = found[0];
            assert!(!label.is_empty(), "{name}: {id} has no label");
            assert!(*lines >= 1, "{name}: {id} draws no line");
            let markers = series
                .iter()
                .find(|s| s.0 == format!("markers:{}", b.key()))
                .expect("markers");
            let proved = c
                .comparison
                .rows
                .iter()
                .filter(|r| r.rate(*b).is_some())
                .count();
            assert_eq!(
                markers.3, proved,
                "{name}: {id}: one marker per proved gain"
            );
        }
        let floquet = series.iter().find(|s| s.0 == "limit:floquet");
        match name {
            "finite-log" => assert!(floquet.is_none()),
            _ => {
                let (_, label, lines, _) = floquet.expect("the Floquet limit is drawn");
                assert!(label.contains("Floquet") && label.contains("estimate"));
                assert!(*lines >= 1);
            }
        }
        // Exactly the computed bounds (plus the limit) have labelled lines in the rate panel.
        let labelled: Vec<&str> = series
            .iter()
            .filter(|s| s.0.starts_with("bound:") && !s.1.is_empty())
            .map(|s| s.0.as_str())
            .collect();
        assert_eq!(labelled.len(), c.comparison.computed.len(), "{labelled:?}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_bound_not_proved_at_a_gain_breaks_its_line() {
    let row = |k: f64, paper: Option<f64>| Row {
        gain_text: format!("{k}"),
        gain: k,
        window: 1.0,
        rates: [paper, None, Some(0.1 * k), None, None, None],
        floquet: Some(k),
        settle: None,
    };
    let c = Comparison {
        network: "gaps".into(),
        agents: 3,
        edges: 3,
        periodic: true,
        window_source: "test".into(),
        computed: vec![Bound::Paper, Bound::Gramian],
        // Out of order on purpose: the plot sorts by k.
        rows: vec![
            row(4.0, Some(1e-3)),
            row(1.0, Some(1e-2)),
            row(2.0, None),
            row(8.0, Some(1e-4)),
        ],
        settle: false,
    };
    let (_, _, series) = svg_parts(&comparison_svg(&c));
    let get = |id: &str| series.iter().find(|s| s.0 == id).unwrap().clone();
    assert_eq!(get("bound:paper").2, 2, "k = 1 | gap at 2 | k = 4, 8");
    assert_eq!(get("markers:paper").3, 3);
    assert_eq!(get("bound:gramian").2, 1);
    assert_eq!(get("markers:gramian").3, 4);
}

#[test]
fn gains_lists_are_parsed_exactly_or_refused_by_item() {
    let ok = parse_gains("0.1, 2,50").unwrap();
    assert_eq!(
        ok,
        vec![("0.1".into(), 0.1), ("2".into(), 2.0), ("50".into(), 50.0)]
    );
    for (list, phrases) in [
        (
            "1,abc",
            &["--gains", "item 2", "`abc`", "not a decimal"][..],
        ),
        ("1,-2", &["--gains", "item 2", "`-2`", "> 0"][..]),
        ("0", &["--gains", "item 1", "`0`", "> 0"][..]),
        ("1,,2", &["--gains", "item 2", "empty"][..]),
        ("", &["--gains", "empty"][..]),
        ("1,inf", &["--gains", "item 2", "`inf`"][..]),
        // Too large is its own reason, not "must be > 0" (issue I.3).
        (
            "1,1e101",
            &["--gains", "item 2", "`1e101`", "too large", "1e100"][..],
        ),
    ] {
        let e = parse_gains(list).unwrap_err().to_string();
        for p in phrases {
            assert!(e.contains(p), "{list:?}: expected {p:?} in {e}");
        }
    }
}

fn pecert(args: &[&str]) -> (Option<i32>, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_pecert"))
        .args(args)
        .output()
        .expect("run pecert");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn bad_gains_exit_2_naming_the_field_and_the_item() {
    let net = fixture("paper-4-agents");
    let net = net.to_str().unwrap();
    for (gains, item) in [("1,abc,5", "abc"), ("0.5,-1", "-1"), ("1,0", "`0`")] {
        let (code, stdout, stderr) = pecert(&["compare", net, "--gains", gains]);
        assert_eq!(code, Some(2), "--gains {gains}: {stderr}");
        assert!(stderr.contains("--gains"), "{stderr}");
        assert!(stderr.contains(item), "{stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
        assert!(stdout.is_empty(), "{stdout}");
    }
    // Other bad input is exit 2 as for certify.
    let (code, _, stderr) = pecert(&["compare", "/nonexistent/network.toml", "--gains", "1"]);
    assert_eq!(code, Some(2), "{stderr}");
    let (code, _, stderr) = pecert(&["compare", net, "--gains", "1", "--window", "-3"]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("--window"), "{stderr}");
}

#[test]
fn the_binary_prints_the_table_or_json_and_exits_0() {
    let net = fixture("switching");
    let net = net.to_str().unwrap();
    let (code, stdout, stderr) = pecert(&["compare", net, "--gains", "1,2", "--quiet"]);
    assert_eq!(code, Some(0), "{stderr}");
    assert_eq!(table_rows(&stdout).len(), 2, "{stdout}");
    assert!(
        stderr.is_empty(),
        "no progress bar off a terminal: {stderr:?}"
    );
    let (code, stdout, stderr) = pecert(&["compare", net, "--gains", "1,2", "--json"]);
    assert_eq!(code, Some(0), "{stderr}");
    let j: serde_json::Value = serde_json::from_str(&stdout).expect("JSON on stdout");
    assert_eq!(j["rows"].as_array().unwrap().len(), 2);
    assert!(stderr.is_empty(), "{stderr:?}");
}
