//! `cargo bench --bench f64_ratio [-- NETWORK.toml ...]`: the cost of proof. Each stage of
//! the rigorous pipeline is timed against the *same algorithm in plain binary64* (no error
//! bounds, no enclosures, no verification), on the networks given (default: the paper
//! fixture), with the network's own `[certify]` window (else the period, or the horizon):
//!
//! * **PE** — plain: the float branch and bound for `μ₁` and `μ₂` over every breakpoint start
//!   (`float_extreme`, blocks of candidates, the search of `pe_bounds` without its proofs);
//!   rigorous: `pe_bounds` (that search, then the covering proofs of both bounds).
//! * **held factors** — plain: `exp(−k h_i L_i)` of every segment by the same scaled Taylor
//!   polynomial (`N = kh(cI − L) ≥ 0`, `c = max L_jj`, the degree whose tail term is below
//!   10⁻¹⁹, Horner with one f64 GEMM per step, squarings, times `e^{−khc}`); rigorous:
//!   `HeldFactors::new` (the enclosed `L`, the same polynomial in midpoint–radius GEMMs with
//!   a-priori rounding bounds, the tail and the shift enclosed).
//! * **window product** — plain: the product of every segment's float factor, one GEMM per
//!   factor; rigorous: `product_doubly_stochastic` over the proved factors (one GEMM per
//!   factor on midpoints, the relative radii accumulated).
//!
//! Plain and rigorous runs interleaved, 5 pairs after a warm-up of each: medians in
//! milliseconds and the median of the per-pair ratios rigorous / plain (the goal: at
//! most 3). Threads: rayon's default (both sides use it where the pipeline
//! does). No benchmark framework.

use nalgebra::DMatrix;
use pecert::bounds::pe::float_extreme;
use pecert::bounds::pe_bounds;
use pecert::model::{load_network, Network, TreeCoords};
use pecert::rigor::expm::product_doubly_stochastic;
use pecert::rigor::pe::WindowProblem;
use pecert::rigor::transition::{laplacian, HeldFactors};
use pecert::rigor::window::CumulativeIntegrals;
use rayon::prelude::*;

/// `exp(−t L)` for a float Laplacian by the scaled Taylor series of the rigorous path, in
/// plain f64.
mod support;
use support::paired_ms;

fn plain_held_factor(l: &DMatrix<f64>, t: f64) -> DMatrix<f64> {
    let n = l.nrows();
    let c = (0..n).map(|i| l[(i, i)]).fold(0.0, f64::max);
    let nmat = (DMatrix::identity(n, n) * c - l) * t;
    let norm = (0..n)
        .map(|i| nmat.row(i).iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let mut s = 0;
    let mut p = 1.0;
    while norm > 0.5 * p {
        s += 1;
        p *= 2.0;
    }
    let b = nmat / p;
    let bn = norm / p;
    // Least degree d with ‖B‖^(d+1)/(d+1)! ≤ 1e-19.
    let (mut d, mut term) = (0usize, 1.0f64);
    while term * bn / (d + 1) as f64 > 1e-19 && d < 40 {
        d += 1;
        term *= bn / d as f64;
    }
    let id = DMatrix::<f64>::identity(n, n);
    let mut e = id.clone();
    for k in (1..=d).rev() {
        e = &id + (&b * &e) / k as f64;
    }
    for _ in 0..s {
        e = &e * &e;
    }
    e * (-t * c).exp()
}

fn main() {
    let paths = support::network_args();
    println!("| network | stage | plain f64 (ms) | rigorous (ms) | ratio |");
    println!("|---|---|---|---|---|");
    for path in paths {
        let net = load_network(&path).unwrap();
        let name = path
            .parent()
            .and_then(|p| p.file_name())
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let cum = CumulativeIntegrals::new(&net.signals);
        let row = |stage: &str, (plain, rig, ratio): (f64, f64, f64)| {
            println!("| {name} | {stage} | {plain:.1} | {rig:.1} | {ratio:.2} |")
        };
        row("PE (μ₁, μ₂ over all starts)", pe_stage(&net, &cum));
        let (held, product) = transition_stage(&net, &cum);
        row("held factors (every segment)", held);
        if let Some(product) = product {
            row("window product (every segment)", product);
        }
    }
}

/// Interleaved pairs per stage.
const PAIRS: usize = 5;

type Timed = (f64, f64, f64);

fn pe_stage(net: &Network, cum: &CumulativeIntegrals) -> Timed {
    let (tree, window) = support::tree_and_window(net);
    let coords = TreeCoords::new(&net.graph, &tree);
    let pb = WindowProblem {
        cum,
        coords: &coords,
        window,
    };
    paired_ms(
        PAIRS,
        || {
            std::hint::black_box(float_extreme(&pb, false, false));
            std::hint::black_box(float_extreme(&pb, true, true));
        },
        || {
            std::hint::black_box(pe_bounds(&pb));
        },
    )
}

/// The held factors, and the window product when the factors fit the cache.
fn transition_stage(net: &Network, cum: &CumulativeIntegrals) -> (Timed, Option<Timed>) {
    let graph = &net.graph;
    let k = net.gain.nearest;
    let segs = cum.segments();
    let plain_factors = || -> Vec<DMatrix<f64>> {
        (0..segs)
            .into_par_iter()
            .map(|i| {
                let h = cum.times[i + 1].mid() - cum.times[i].mid();
                let l = laplacian(graph, &cum.weights.row(i)).mid();
                plain_held_factor(&l, k * h)
            })
            .collect()
    };
    let held = paired_ms(
        PAIRS,
        || {
            std::hint::black_box(plain_factors());
        },
        || {
            std::hint::black_box(HeldFactors::new(graph, cum, net.gain.enclosure));
        },
    );
    let pf = plain_factors();
    let factors = HeldFactors::new(graph, cum, net.gain.enclosure);
    let product = factors.get().map(|f| {
        paired_ms(
            PAIRS,
            || {
                let n = graph.n();
                let mut acc = DMatrix::<f64>::identity(n, n);
                for f in &pf {
                    acc = f * &acc;
                }
                std::hint::black_box(acc);
            },
            || {
                std::hint::black_box(product_doubly_stochastic(graph.n(), f.iter()));
            },
        )
    });
    (held, product)
}
