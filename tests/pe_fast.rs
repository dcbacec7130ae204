//! The PE proofs by block covering (`rigor::pe::PeCover`: one fast test per block of window
//! starts, split down to single starts where it fails) against per-start references: the
//! interval-only one (interval gramian at every candidate, interval Cholesky alone) on the
//! fixtures with exact and with banded samples, and the per-start verified test (Rump's test,
//! then interval Cholesky, at every candidate) on random networks. The same verdict on the
//! certified bounds, on values just beyond them (tampered: both refuse), at levels around the
//! true extremes of an independent nalgebra eigenvalue scan at every candidate, the same
//! refused start, and the float branch and bound's μ₁, μ₂ against that full scan.

use crate::common;

use std::path::Path;

use nalgebra::DMatrix;

use pecert::bounds::paper_analysis;
use pecert::model::load_network;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use common::{temp, Draw, Net};
use pecert::bounds::pe::float_extreme;
use pecert::rigor::cholesky::{prove_positive_definite, prove_positive_definite_interval};
use pecert::rigor::matrix::IMatrix;
use pecert::rigor::pe::{prove_mu1_at_least, prove_mu2_at_most, PeCover, WindowProblem};
use pecert::rigor::scalar::point;
use pecert::rigor::window::CumulativeIntegrals;

/// `μ₁ ≥ a` by interval Cholesky alone at every candidate (the reference).
fn reference_mu1(pb: &WindowProblem<'_>, a: f64) -> bool {
    pb.candidates()
        .into_iter()
        .all(|s| prove_positive_definite_interval(&pb.gramian_ends(s).0.shift(point(a))).is_ok())
}

/// `μ₂ ≤ b` by interval Cholesky alone at every candidate.
fn reference_mu2(pb: &WindowProblem<'_>, b: f64) -> bool {
    let p = pb.coords.p();
    pb.candidates().into_iter().all(|s| {
        let m = IMatrix::identity(p)
            .scale(point(b))
            .sub(&pb.gramian_ends(s).1);
        prove_positive_definite_interval(&m).is_ok()
    })
}

fn check(dir: &str, window: Option<f64>) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures")
        .join(dir);
    let net = load_network(&root.join("network.toml")).unwrap();
    let cum = CumulativeIntegrals::new(&net.signals);
    let tree: Vec<usize> = (0..net.graph.n() - 1).collect();
    if net.graph.check_spanning_tree(&tree).is_err() {
        return;
    }
    let horizon = net.signals.end.nearest - net.signals.times[0].nearest;
    let w = point(window.unwrap_or(horizon / 2.0));
    let a = paper_analysis(&net, &cum, &tree, w);
    let pb = WindowProblem {
        cum: &cum,
        coords: &a.coords,
        window: w,
    };
    let (m1, m2) = (a.pe.mu1.enclosure, a.pe.mu2.enclosure);
    eprintln!("{dir}: μ₁ ∈ {m1:?}, μ₂ ∈ {m2:?}");
    // Certified bounds: the fast proofs accept them; a hair inside (10⁻⁹ relative, away
    // from the boundary where the interval Cholesky's own overestimation may refuse what the
    // fast test proves) the interval reference accepts too.
    assert!(prove_mu1_at_least(&pb, m1.inf()).is_ok(), "{dir}");
    assert!(
        reference_mu1(&pb, m1.inf() * (1.0 - 1e-9)) || m1.inf() <= 0.0,
        "{dir}"
    );
    assert!(prove_mu2_at_most(&pb, m2.sup()).is_ok(), "{dir}");
    assert!(reference_mu2(&pb, m2.sup() * (1.0 + 1e-9)), "{dir}");
    // Tampered beyond the Rayleigh side (a true eigenvalue): both refuse.
    for bad in [m1.sup() * (1.0 + 1e-9) + 1e-300, m1.sup() * 1.01 + 1e-12] {
        if bad > 0.0 {
            assert!(prove_mu1_at_least(&pb, bad).is_err(), "{dir}: μ₁ ≥ {bad}");
            assert!(!reference_mu1(&pb, bad), "{dir}: μ₁ ≥ {bad}");
        }
    }
    for bad in [m2.inf() * (1.0 - 1e-9), m2.inf() * 0.99] {
        assert!(prove_mu2_at_most(&pb, bad).is_err(), "{dir}: μ₂ ≤ {bad}");
        assert!(!reference_mu2(&pb, bad), "{dir}: μ₂ ≤ {bad}");
    }
    // The enclosures are tight (exact or nearly exact inputs here) and hold the float
    // extremes of an independent scan over the same gramians (midpoints, nalgebra).
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for s in pb.candidates().iter() {
        let g = pb.gramian(*s).mid();
        let e = nalgebra::SymmetricEigen::new((&g + g.transpose()) * 0.5).eigenvalues;
        lo = lo.min(e.min());
        hi = hi.max(e.max());
    }
    if a.pe.silent.is_none() {
        let rel = 1e-6 * hi;
        assert!(
            m1.inf() <= lo + rel && lo - rel <= m1.sup(),
            "{dir}: {lo} vs {m1:?}"
        );
    }
    assert!(m2.inf() <= hi * (1.0 + 1e-9) && hi * (1.0 - 1e-9) <= m2.sup());
    let _ = DMatrix::<f64>::zeros(1, 1);
}

#[test]
fn fast_pe_proofs_match_the_interval_reference_on_the_fixtures() {
    check("paper-4-agents", Some(std::f64::consts::TAU));
    // Whole numbers of periods and windows just off them: the bounds that hold for every
    // start (`PeriodEnds`) are taken or beaten by the block bounds, never wrong.
    check("paper-4-agents", Some(2.0 * std::f64::consts::TAU));
    check("paper-4-agents", Some(std::f64::consts::TAU * (1.0 + 1e-3)));
    check("paper-4-agents", Some(std::f64::consts::TAU * (1.0 - 1e-3)));
    check("paper-4-agents", Some(0.5));
    check("switching", None);
    check("finite-log", None);
}

/// The PE constants, their witnesses and a refusal do not depend on the thread count (the
/// table is collected in candidate order, the scans reduce fixed chunks in order, the proofs
/// report the first refusing candidate).
#[test]
fn pe_bounds_are_the_same_on_one_and_on_two_threads() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/switching");
    let net = load_network(&root.join("network.toml")).unwrap();
    let cum = CumulativeIntegrals::new(&net.signals);
    let tree: Vec<usize> = (0..net.graph.n() - 1).collect();
    let horizon = net.signals.end.nearest - net.signals.times[0].nearest;
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let a = paper_analysis(&net, &cum, &tree, point(horizon / 3.0));
            let pb = WindowProblem {
                cum: &cum,
                coords: &a.coords,
                window: point(horizon / 3.0),
            };
            let refusal = prove_mu1_at_least(&pb, a.pe.mu1.enclosure.sup() * 1.5 + 1.0);
            (
                a.pe.mu1.enclosure,
                a.pe.mu1.start,
                a.pe.mu2.enclosure,
                a.pe.mu2.start,
                refusal.err().map(|r| r.start),
            )
        })
    };
    let one = run(1);
    assert!(one.4.is_some());
    assert_eq!(format!("{one:?}"), format!("{:?}", run(2)));
}

/// A seeded random network (periodic or not), loaded; with its first spanning tree.
fn random_network(seed: u64, periodic: bool) -> pecert::model::Network {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let d = Draw {
        nodes: 3..=6,
        extra: 0..=6,
        // Up to 2·350 candidates: several top-level blocks of the covering.
        samples: 150..=350,
        step: (0.05, 0.15),
        p_zero: 0.3,
        weight: (0.2, 2.0),
    };
    let net = Net::random(&mut rng, &d, periodic, 1.0);
    let dir = temp(&format!("pe-cover-{seed}-{periodic}"));
    load_network(&net.write(&dir, "cover")).unwrap()
}

/// Per start: `λ_min` of `M_lo` and `λ_max` of `M_hi` at every candidate (nalgebra on the
/// float midpoints of the per-candidate gramian ends), in the covering's candidate order.
fn per_start_extremes(pb: &WindowProblem<'_>, starts: &[inari::Interval]) -> Vec<(f64, f64)> {
    starts
        .iter()
        .map(|&s| {
            let (lo, hi) = pb.gramian_ends(s);
            let eig = |m: &IMatrix| {
                let g = m.mid();
                nalgebra::SymmetricEigen::new((&g + g.transpose()) * 0.5).eigenvalues
            };
            (eig(&lo).min(), eig(&hi).max())
        })
        .collect()
}

/// The per-start verified proof (the one before block covering): Rump's fast test on the
/// interval gramian, then interval Cholesky, at every candidate; the first refusing start.
fn per_start_mu1(pb: &WindowProblem<'_>, starts: &[inari::Interval], a: f64) -> Option<usize> {
    starts
        .iter()
        .position(|&s| prove_positive_definite(&pb.gramian_ends(s).0.shift(point(a))).is_err())
}

fn per_start_mu2(pb: &WindowProblem<'_>, starts: &[inari::Interval], b: f64) -> Option<usize> {
    let p = pb.coords.p();
    starts.iter().position(|&s| {
        let m = IMatrix::identity(p)
            .scale(point(b))
            .sub(&pb.gramian_ends(s).1);
        prove_positive_definite(&m).is_err()
    })
}

/// On random networks the covering proof accepts exactly what the per-start proof accepts:
/// both accept the true extremes backed off, both refuse the true extremes pushed 10⁻⁶ beyond
/// (and at the same first start), at several levels in between; and the float branch and
/// bound finds the full scan's extremes.
#[test]
fn covering_matches_the_per_start_proof_on_random_networks() {
    let mut blocks_seen = 0;
    for seed in 0..6u64 {
        let periodic = seed % 2 == 0;
        let net = random_network(seed, periodic);
        let cum = CumulativeIntegrals::new(&net.signals);
        let tree: Vec<usize> = (0..net.graph.n() - 1).collect();
        if net.graph.check_spanning_tree(&tree).is_err() {
            continue;
        }
        let coords = pecert::model::TreeCoords::new(&net.graph, &tree);
        let horizon = net.signals.end.nearest - net.signals.times[0].nearest;
        let pb = WindowProblem {
            cum: &cum,
            coords: &coords,
            // A window of a few tens of samples: much shorter than the horizon.
            window: point((horizon / 8.0 * 100.0).round() / 100.0),
        };
        let starts = PeCover::new(&pb).starts;
        assert_eq!(starts.len(), pb.candidates().len());
        assert!(starts.windows(2).all(|w| w[0].inf() <= w[1].inf()));
        blocks_seen += starts.len().div_ceil(pecert::rigor::pe::COVER_BLOCK);
        let ext = per_start_extremes(&pb, &starts);
        let mu1 = ext.iter().map(|e| e.0).fold(f64::INFINITY, f64::min);
        let mu2 = ext.iter().map(|e| e.1).fold(f64::NEG_INFINITY, f64::max);
        eprintln!(
            "seed {seed}: {} starts, μ₁ = {mu1}, μ₂ = {mu2}",
            starts.len()
        );
        // The float search against the full scan.
        let (f1, k1) = float_extreme(&pb, false, false);
        let (f2, k2) = float_extreme(&pb, true, true);
        assert!(
            (f1 - mu1).abs() <= 1e-12 * mu2,
            "seed {seed}: {f1} vs {mu1}"
        );
        assert!(
            (f2 - mu2).abs() <= 1e-12 * mu2,
            "seed {seed}: {f2} vs {mu2}"
        );
        assert!(
            (ext[k1].0 - mu1).abs() <= 1e-12 * mu2,
            "seed {seed}: at {k1}"
        );
        assert!(
            (ext[k2].1 - mu2).abs() <= 1e-12 * mu2,
            "seed {seed}: at {k2}"
        );
        if mu1 > 1e-9 * mu2 {
            for a in [
                mu1 * (1.0 - 1e-9),
                mu1 * (1.0 - 1e-3),
                mu1 * 0.5,
                mu1 + 1e-6,
                mu1 * 1.01,
                mu1 * 2.0,
            ] {
                let cover = prove_mu1_at_least(&pb, a).err().map(|r| r.start);
                let reference = per_start_mu1(&pb, &starts, a).map(|k| starts[k]);
                assert_eq!(cover, reference, "seed {seed}: μ₁ ≥ {a}");
                assert_eq!(cover.is_some(), a > mu1, "seed {seed}: μ₁ ≥ {a}");
            }
        }
        for b in [
            mu2 * (1.0 + 1e-9),
            mu2 * (1.0 + 1e-3),
            mu2 * 2.0,
            mu2 - 1e-6,
            mu2 * 0.99,
            mu2 * 0.5,
        ] {
            let cover = prove_mu2_at_most(&pb, b).err().map(|r| r.start);
            let reference = per_start_mu2(&pb, &starts, b).map(|k| starts[k]);
            assert_eq!(cover, reference, "seed {seed}: μ₂ ≤ {b}");
            assert_eq!(cover.is_some(), b < mu2, "seed {seed}: μ₂ ≤ {b}");
        }
    }
    // The random draws did exercise blocks beyond the first.
    assert!(blocks_seen >= 12, "{blocks_seen}");
}

/// The PE bounds of a random periodic network with several top-level blocks, and a refusal,
/// are the same on one, two and three threads.
#[test]
fn covering_pe_bounds_do_not_depend_on_the_thread_count() {
    let net = random_network(7, true);
    let cum = CumulativeIntegrals::new(&net.signals);
    let tree: Vec<usize> = (0..net.graph.n() - 1).collect();
    assert!(net.graph.check_spanning_tree(&tree).is_ok());
    let horizon = net.signals.end.nearest - net.signals.times[0].nearest;
    let w = point((horizon / 8.0 * 100.0).round() / 100.0);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let a = paper_analysis(&net, &cum, &tree, w);
            let pb = WindowProblem {
                cum: &cum,
                coords: &a.coords,
                window: w,
            };
            let r1 = prove_mu1_at_least(&pb, a.pe.mu1.enclosure.sup() * 1.001);
            let r2 = prove_mu2_at_most(&pb, a.pe.mu2.enclosure.inf() * 0.999);
            (
                a.pe.mu1.enclosure,
                a.pe.mu1.start,
                a.pe.mu2.enclosure,
                a.pe.mu2.start,
                r1.err().map(|r| r.start),
                r2.err().map(|r| r.start),
            )
        })
    };
    let one = run(1);
    assert!(one.4.is_some() && one.5.is_some());
    assert!(one.0.inf() > 0.0);
    assert_eq!(format!("{one:?}"), format!("{:?}", run(2)));
    assert_eq!(format!("{one:?}"), format!("{:?}", run(3)));
}

/// The silent-window search (`rigor::pe::silent_window`, one sliding pass of per-edge counts
/// per kind of anchored window) against its definition, evaluated directly at every sample
/// on the test's own numbers: the window `[t_i, t_i + T]` (or `[t_i − T, t_i]`) is silent when
/// the edges with a nonzero weight on a segment meeting it do not connect the graph
/// (union–find). Sparse random signals (70 % dropped links), periodic and not, windows of a
/// few steps: the first silent window in sample order is the one reported, and none is
/// reported when there is none.
#[test]
fn silent_window_is_the_first_by_definition() {
    use pecert::rigor::pe::silent_window;
    let mut found = 0;
    for seed in 0..40u64 {
        let periodic = seed % 2 == 1;
        let mut rng = ChaCha8Rng::seed_from_u64(1000 + seed);
        let d = Draw {
            nodes: 3..=6,
            extra: 0..=4,
            samples: 40..=90,
            step: (0.05, 0.15),
            p_zero: 0.35 + 0.05 * (seed % 6) as f64,
            weight: (0.2, 2.0),
        };
        let raw = Net::random(&mut rng, &d, periodic, 1.0);
        let dir = temp(&format!("silent-{seed}"));
        let net = load_network(&raw.write(&dir, "silent")).unwrap();
        let cum = CumulativeIntegrals::new(&net.signals);
        let tree: Vec<usize> = (0..raw.n - 1).collect();
        if net.graph.check_spanning_tree(&tree).is_err() {
            continue;
        }
        let coords = pecert::model::TreeCoords::new(&net.graph, &tree);
        let window = 0.3 + 0.15 * (seed % 5) as f64;
        let pb = WindowProblem {
            cum: &cum,
            coords: &coords,
            window: point(window),
        };
        // The definition, on the test's numbers (times are far from coincidences here).
        let n = raw.times.len();
        let (t0, period) = (raw.times[0], raw.end - raw.times[0]);
        let seg = |k: i64| -> (f64, f64, usize) {
            let (q, r) = (k.div_euclid(n as i64), k.rem_euclid(n as i64) as usize);
            let next = if r + 1 < n { raw.times[r + 1] } else { raw.end };
            let shift = q as f64 * period;
            (raw.times[r] + shift, next + shift, r)
        };
        let silent_at = |lo: f64, hi: f64| -> Option<Vec<bool>> {
            if !periodic && (lo < t0 || hi > raw.end) {
                return None;
            }
            let mut active = vec![false; raw.edges.len()];
            let k0 = if periodic { -(n as i64) * 3 } else { 0 };
            for k in k0..(n as i64) * 4 {
                let (a, b, r) = seg(k);
                if !periodic && k >= n as i64 {
                    break;
                }
                if a < hi && b > lo {
                    for e in 0..raw.edges.len() {
                        active[e] |= raw.w[r][e] > 0.0;
                    }
                }
            }
            let mut parent: Vec<usize> = (0..raw.n).collect();
            fn root(p: &mut Vec<usize>, x: usize) -> usize {
                let mut x = x;
                while p[x] != x {
                    x = p[x];
                }
                x
            }
            for (e, &(u, v)) in raw.edges.iter().enumerate() {
                if active[e] {
                    let (ru, rv) = (root(&mut parent, u), root(&mut parent, v));
                    parent[ru] = rv;
                }
            }
            let r0 = root(&mut parent, 0);
            let connected = (0..raw.n).all(|x| root(&mut parent, x) == r0);
            (!connected).then_some(active)
        };
        let mut want = None;
        'scan: for i in 0..n {
            for at_start in [true, false] {
                let t = raw.times[i];
                let (lo, hi) = if at_start {
                    (t, t + window)
                } else {
                    (t - window, t)
                };
                if !at_start && !periodic && i == 0 {
                    continue;
                }
                if let Some(active) = silent_at(lo, hi) {
                    want = Some((i, at_start, active));
                    break 'scan;
                }
            }
        }
        let got = silent_window(&pb);
        match (&want, &got) {
            (None, None) => {}
            (Some((i, at_start, active)), Some(w)) => {
                found += 1;
                assert_eq!((w.sample, w.at_start), (*i, *at_start), "seed {seed}");
                let rows: Vec<usize> = (0..tree.len()).filter(|&r| !active[tree[r]]).collect();
                assert_eq!(w.silent_rows, rows, "seed {seed}");
            }
            _ => panic!("seed {seed}: definition {want:?}, search {got:?}"),
        }
    }
    // Both outcomes occur (at sample indices from 0 to about 50 with these seeds).
    assert!(
        (8..=32).contains(&found),
        "{found} of 40 networks had a silent window"
    );
}
