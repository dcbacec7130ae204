//! The cumulative integrals at the samples (`CumulativeIntegrals::cum_sample`) against an
//! independent exact computation: signals whose times and weights are decimals with two
//! digits after the point, so every `Σ w_k h_k` is an exact integer count of 10⁻⁴, summed in
//! `i128`. Long horizons check that exact segment lengths keep the enclosures tight (a
//! difference of time enclosures per segment would let the widths grow with `t · N`).

use pecert::model::{load_network, parse_decimal};
use pecert::rigor::window::CumulativeIntegrals;
use rand::{Rng, SeedableRng};

use crate::common;

/// Writes `toml` as `dir/network.toml` (its signals already in `dir`), loads it and returns
/// its cumulative integrals, in the float prefix form whenever the weights allow (`float`)
/// or the default one.
fn integrals(dir: &std::path::Path, toml: &str, float: bool) -> CumulativeIntegrals {
    std::fs::write(dir.join("network.toml"), toml).unwrap();
    let net = load_network(&dir.join("network.toml")).expect("loads");
    if float {
        CumulativeIntegrals::with_float_above(&net.signals, 0)
    } else {
        CumulativeIntegrals::new(&net.signals)
    }
}

/// Checks every sample's enclosure of both sides: it must meet the exact value's one-ulp
/// enclosure, and be at most `rel` times the edge's whole integral wide.
fn check(tag: &str, times: &[i64], end: i64, w: &[Vec<i64>], rel: f64) {
    // Interval sums round outward at every one of the N additions (width about N·u of the
    // sum); the float form's compensated sums do not grow with N.
    let interval_rel = rel.max(4.0 * times.len() as f64 * f64::EPSILON);
    check_form(tag, times, end, w, interval_rel, false);
    check_form(tag, times, end, w, rel, true);
}

/// [`check`] for the interval form (`float = false`) or the float form.
fn check_form(tag: &str, times: &[i64], end: i64, w: &[Vec<i64>], rel: f64, float: bool) {
    let dir = common::temp(tag);
    std::fs::create_dir_all(&dir).unwrap();
    let m = w[0].len();
    let mut csv = String::from("t");
    for e in 0..m {
        csv += &format!(",e{}", e + 1);
    }
    csv.push('\n');
    let dec = |x: i64| format!("{}.{:02}", x / 100, x % 100);
    for (t, row) in times.iter().zip(w) {
        csv += &dec(*t);
        for x in row {
            csv += &format!(",{}", dec(*x));
        }
        csv.push('\n');
    }
    std::fs::write(dir.join("weights.csv"), csv).unwrap();
    let edges: Vec<String> = (0..m)
        .map(|e| format!("[\"{}\", \"{}\"]", e + 1, e + 2))
        .collect();
    let toml = format!(
        "name = \"prefix\"\ngain = 1.0\nnodes = {}\nedges = [{}]\n[signals]\nfile = \
         \"weights.csv\"\nperiodic = false\nend = {}\n",
        m + 1,
        edges.join(", "),
        dec(end)
    );
    let cum = integrals(&dir, &toml, float);
    assert_eq!(cum.float_form(), float);
    // exact[i][e] = Σ_{k<i} w_k h_k in units of 10⁻⁴.
    let mut exact = vec![vec![0i128; m]];
    for i in 0..times.len() {
        let h = if i + 1 < times.len() {
            times[i + 1]
        } else {
            end
        } - times[i];
        let next = (0..m)
            .map(|e| exact[i][e] + i128::from(w[i][e]) * i128::from(h))
            .collect();
        exact.push(next);
    }
    for (i, row) in exact.iter().enumerate() {
        for e in 0..m {
            let x = parse_decimal(&format!("{}e-4", row[e])).unwrap().enclosure;
            let total = exact[times.len()][e] as f64 * 1e-4;
            for upper in [false, true] {
                let c = cum.cum_sample(upper, i, e);
                assert!(
                    c.inf() <= x.sup() && x.inf() <= c.sup(),
                    "sample {i}, edge {e}: [{}, {}] misses the exact [{}, {}]",
                    c.inf(),
                    c.sup(),
                    x.inf(),
                    x.sup()
                );
                assert!(
                    c.wid() <= rel * total + 1e-300,
                    "sample {i}, edge {e}: [{}, {}] is wider than {rel} of the total {total} \
                     (float form: {float})",
                    c.inf(),
                    c.sup()
                );
            }
        }
    }
}

#[test]
fn prefix_sums_enclose_exact_sums_tightly() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    for case in 0..6 {
        let n = [5, 64, 65, 130, 2000, 20_000][case];
        // Uniform steps of 0.01 from a large offset (the case that needs exact lengths), or
        // random steps.
        let start = if case % 2 == 0 { 1_000_000 } else { 0 };
        let mut t = start;
        let times: Vec<i64> = (0..n)
            .map(|_| {
                let now = t;
                t += if case % 2 == 0 {
                    1
                } else {
                    rng.gen_range(1..50)
                };
                now
            })
            .collect();
        // Three edges, or seven (the float sums run in edge groups: uneven ones here).
        let m = if case % 3 == 2 { 7 } else { 3 };
        let w: Vec<Vec<i64>> = (0..n)
            .map(|_| (0..m).map(|_| rng.gen_range(0..300)).collect())
            .collect();
        check(&format!("prefix-{case}"), &times, t, &w, 1e-12);
    }
}

#[test]
fn integer_weights_and_times_are_enclosed_to_rounding() {
    // Every weight and time an integer: each sum is exact, only the float sums' rounding and
    // the bound's own slack remain.
    let times: Vec<i64> = (0..100).map(|i| i * 100).collect();
    let w: Vec<Vec<i64>> = (0..100).map(|i| vec![100 * (i % 3), 200]).collect();
    check("prefix-int", &times, 100 * 100, &w, 1e-14);
}

/// `cum_bound` (the one-sided float evaluation the PE proofs use) against `cum_at` (interval
/// arithmetic) and the exact value: on signals with inexact decimal times and weights, a band
/// or none, periodic or not, both prefix forms, at random floats inside the horizon, on
/// sample times, before and after it and several periods away. Each end must lie on the
/// outside of `cum_at`'s (so on the outside of the exact value) and within a few ulps of it.
#[test]
fn cum_bound_is_an_end_of_cum_at() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    for case in 0..8 {
        let (periodic, band, float) = (case % 2 == 1, (case / 2) % 2 == 1, case >= 4);
        let dir = common::temp(&format!("cum-bound-{case}"));
        std::fs::create_dir_all(&dir).unwrap();
        let n = 300;
        let mut csv = String::from("t,e1,e2,e3\n");
        let mut t = 0.0f64;
        for _ in 0..n {
            // Three digits after the point: inexact binary64 times and weights.
            let w: Vec<String> = (0..3)
                .map(|_| format!("{:.3}", rng.gen_range(0.0..5.0)))
                .collect();
            csv += &format!("{t:.3},{}\n", w.join(","));
            t += rng.gen_range(1..40) as f64 * 0.001;
        }
        std::fs::write(dir.join("weights.csv"), csv).unwrap();
        let extra = if band { "uncertainty = 0.01\n" } else { "" };
        let toml = format!(
            "name = \"cb\"\ngain = 1.0\nnodes = 4\nedges = [[\"1\", \"2\"], [\"2\", \"3\"], \
             [\"3\", \"4\"]]\n[signals]\nfile = \"weights.csv\"\nperiodic = {periodic}\nend = \
             {t:.3}\n{extra}"
        );
        let cum = integrals(&dir, &toml, float);
        let (t0, tn) = (cum.nominal_times[0], cum.nominal_times[n]);
        let mut xs: Vec<f64> = cum.nominal_times.clone();
        xs.extend((0..400).map(|_| rng.gen_range(t0 - 3.0 * tn..t0 + 4.0 * tn)));
        xs.extend([f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e300]);
        let (mut enc, mut lo, mut hi) = (vec![inari::Interval::ENTIRE; 3], [0.0; 3], [0.0; 3]);
        for &x in &xs {
            for upper in [false, true] {
                let xi = if x.is_finite() {
                    inari::Interval::try_from((x, x)).unwrap()
                } else {
                    inari::Interval::ENTIRE
                };
                cum.cum_at(upper, xi, &mut enc);
                cum.cum_bound(upper, x, false, &mut lo);
                cum.cum_bound(upper, x, true, &mut hi);
                for e in 0..3 {
                    let c = enc[e];
                    let msg = format!("case {case}, x = {x}, upper {upper}, edge {e}: {c:?}");
                    if !c.inf().is_finite() {
                        assert!(lo[e] == f64::NEG_INFINITY, "{msg}: lower {}", lo[e]);
                        assert!(hi[e] == f64::INFINITY, "{msg}: upper {}", hi[e]);
                        continue;
                    }
                    // A few ulps of the largest term: `Cum` at the sample, the widening and
                    // `k·C_N` for the `k` periods wrapped (outward roundings of their sums).
                    let k = if periodic {
                        ((x - t0) / (tn - t0)).floor().abs() + 1.0
                    } else {
                        1.0
                    };
                    let total = cum.cum_sample(upper, n, e).sup();
                    let slack = 8.0 * f64::EPSILON * (c.mag() + k * total).max(1e-300);
                    assert!(
                        lo[e] <= c.inf() && lo[e] >= c.inf() - slack,
                        "{msg}: {}",
                        lo[e]
                    );
                    assert!(
                        hi[e] >= c.sup() && hi[e] <= c.sup() + slack,
                        "{msg}: {}",
                        hi[e]
                    );
                }
            }
        }
    }
}
