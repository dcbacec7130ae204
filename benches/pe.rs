//! `cargo bench --bench pe [-- NETWORK.toml ...]`: wall-clock time of the PE stage alone
//! (`pe_bounds`: integrals at every candidate start, float scans, proofs of μ₁ and μ₂) and of
//! the two checker proofs, on the networks given (default: the paper fixture), with the
//! network's own `[certify]` tree and window (else the default tree and the period).
//! Median of 3 runs after a warm-up, in milliseconds. No benchmark framework.

use pecert::bounds::pe_bounds;
use pecert::model::{load_network, TreeCoords};
use pecert::rigor::pe::{prove_mu1_at_least, prove_mu2_at_most, WindowProblem};
use pecert::rigor::window::CumulativeIntegrals;

mod support;
use support::median_ms;

fn main() {
    let paths = support::network_args();
    for path in paths {
        let net = load_network(&path).unwrap();
        let cum = CumulativeIntegrals::new(&net.signals);
        let (tree, window) = support::tree_and_window(&net);
        let coords = TreeCoords::new(&net.graph, &tree);
        let pb = WindowProblem {
            cum: &cum,
            coords: &coords,
            window,
        };
        let mut pe = None;
        let t_pe = median_ms(|| pe = Some(pe_bounds(&pb)));
        let pe = pe.unwrap();
        let (m1, m2) = (pe.mu1.enclosure, pe.mu2.enclosure);
        let t1 = median_ms(|| assert!(prove_mu1_at_least(&pb, m1.inf()).is_ok()));
        let t2 = median_ms(|| assert!(prove_mu2_at_most(&pb, m2.sup()).is_ok()));
        println!(
            "{}: candidates {}  μ₁ ∈ [{:.17}, {:.17}]  μ₂ ∈ [{:.17}, {:.17}]",
            path.display(),
            pb.candidates().len(),
            m1.inf(),
            m1.sup(),
            m2.inf(),
            m2.sup()
        );
        println!(
            "  pe_bounds {t_pe:9.1} ms   prove_mu1_at_least {t1:9.1} ms   prove_mu2_at_most {t2:9.1} ms"
        );
    }
}
