//! The float-GEMM transitions (crates/pecert-core/src/rigor/mr.rs, expm_neg_laplacian_mr) against the interval
//! reference, the same results on 1 and 2 threads, and the periodic grid of the certify window.

use pecert::model::{load_network, Network};
use pecert::rigor::chain::segment_factors;
use pecert::rigor::expm::{expm_neg_laplacian, product};
use pecert::rigor::scalar::{iv, point};
use pecert::rigor::transition::{
    euclidean_metric, laplacian, on_disagreement, period_multiple, prove_step, window_transition,
};
use pecert::rigor::window::CumulativeIntegrals;
use pecert::rigor::IMatrix;

const FIXTURE: &str = "fixtures/paper-4-agents/network.toml";

fn fixture() -> (Network, CumulativeIntegrals) {
    let net = load_network(FIXTURE.as_ref()).unwrap();
    let cum = CumulativeIntegrals::new(&net.signals);
    (net, cum)
}

/// The all-interval window product of the first `s` segments (reference).
fn interval_product(net: &Network, cum: &CumulativeIntegrals, s: usize) -> IMatrix {
    let factors: Vec<IMatrix> = (0..s)
        .map(|i| {
            let h = cum.times[i + 1] - cum.times[i];
            expm_neg_laplacian(
                &laplacian(&net.graph, &cum.weights.row(i)),
                net.gain.enclosure * iv(h.inf().max(0.0), h.sup()),
            )
        })
        .collect();
    product(&factors)
}

#[test]
fn fast_window_transition_meets_the_interval_one_and_both_refuse_a_low_rho() {
    let (net, cum) = fixture();
    let s = 400;
    let g = cum.times[0];
    let window = cum.times[s] - cum.times[0];
    let window = point(window.sup());
    let fast = window_transition(&net.graph, &cum, net.gain.enclosure, g, window);
    let slow = interval_product(&net, &cum, s);
    let n = fast.rows();
    for i in 0..n {
        for j in 0..n {
            // Both enclose the true transition: they must meet.
            assert!(!fast[(i, j)].intersection(slow[(i, j)]).is_empty());
        }
    }
    assert!(fast.max_width() < 1e-11, "{}", fast.max_width());
    // The true Euclidean norm of A on 1⊥ (float estimate from the interval midpoint): a ρ
    // 1 % below it must be refused with either enclosure, a ρ 1 % above proved with both.
    let (af, as_) = (on_disagreement(&fast), on_disagreement(&slow));
    let g0 = euclidean_metric(n);
    let am = as_.mid();
    let g0f = g0.mid();
    let l = g0f.clone().cholesky().unwrap().l();
    let li = l.try_inverse().unwrap();
    let m = &li * (am.transpose() * &g0f * &am) * li.transpose();
    let est = nalgebra::SymmetricEigen::new((&m + m.transpose()) * 0.5)
        .eigenvalues
        .max()
        .sqrt();
    assert!(est > 0.0 && est < 1.0);
    for a in [&af, &as_] {
        assert!(!prove_step(a, &g0, est * 0.99));
        assert!(prove_step(a, &g0, est * 1.01));
    }
}

#[test]
fn factors_and_transitions_do_not_depend_on_the_thread_count() {
    let (net, cum) = fixture();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let f = segment_factors(&net.graph, &cum, net.gain.enclosure).unwrap();
            let tau = cum.period.unwrap();
            let w = window_transition(&net.graph, &cum, net.gain.enclosure, cum.times[0], tau);
            (f, w)
        })
    };
    let (f1, w1) = run(1);
    let (f2, w2) = run(2);
    assert_eq!(f1, f2);
    assert_eq!(w1, w2);
}

#[test]
fn period_multiple_needs_an_exact_integer_multiple() {
    assert_eq!(period_multiple(Some(point(100.0)), point(5.0)), Some(20));
    assert_eq!(period_multiple(Some(point(20.0)), point(5.0)), Some(4));
    assert_eq!(period_multiple(Some(point(20.0)), point(20.0)), None);
    assert_eq!(period_multiple(Some(point(20.0)), point(30.0)), None);
    assert_eq!(period_multiple(Some(point(1.0)), point(0.3)), None);
    assert_eq!(period_multiple(Some(point(20.0)), point(6.0)), None);
    assert_eq!(period_multiple(Some(iv(20.0, 20.000001)), point(5.0)), None);
    assert_eq!(period_multiple(Some(point(20.0)), iv(5.0, 5.000001)), None);
    assert_eq!(period_multiple(None, point(5.0)), None);
    let tau = std::f64::consts::TAU;
    assert_eq!(period_multiple(Some(point(tau)), point(tau / 4.0)), Some(4));
}
