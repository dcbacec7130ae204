//! The step envelope `E(τ)` proposed from the settle claims: the compositions
//! `τ = Σ m_i U_i`, `f = Π ε_i^{m_i}` (see [`crate::rigor::envelope`], which proves each point)
//! that no other composition beats, up to a largest `τ`.
//!
//! **Search.** Depth-first over the multiplicities `m_i ≥ 0` with `Σ m_i U_i ≤ τ_max` (at
//! most [`MAX_NODES`] compositions), then the Pareto front: sorted by `τ`, each point kept
//! only when its factor is below every earlier one. The numbers written are the enclosures'
//! upper ends from [`composed`], so every point passes the checker's test.

use crate::rigor::envelope::{composed, verify_rate, MAX_POINTS};

/// Most compositions enumerated.
const MAX_NODES: usize = 200_000;

/// Most points written (fewer than the checker's [`MAX_POINTS`]).
pub const POINTS: usize = 64;

/// A proposed point: `(tau, factor, from)`.
pub type Point = (f64, f64, Vec<(usize, u32)>);

/// The front of the compositions of `levels[i] = (ε_i, U_i)` with `τ ≤ tau_max` (module
/// doc), at most [`POINTS`] of them (evenly thinned, the last kept). Levels that are not a
/// settling time (`U ≤ 0` or not finite) are not used.
pub fn envelope_points(levels: &[(f64, f64)], tau_max: f64) -> Vec<Point> {
    let usable: Vec<usize> = (0..levels.len())
        .filter(|&i| {
            let (e, u) = levels[i];
            e > 0.0 && e < 1.0 && u > 0.0 && u.is_finite()
        })
        .collect();
    if usable.is_empty() || !(tau_max > 0.0) {
        return Vec::new();
    }
    // (τ, ln f, multiplicities) by depth-first enumeration.
    let mut found: Vec<(f64, f64, Vec<u32>)> = Vec::new();
    let mut m = vec![0u32; usable.len()];
    enumerate(levels, &usable, 0, 0.0, 0.0, tau_max, &mut m, &mut found);
    found.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut front: Vec<Point> = Vec::new();
    let mut best = 0.0f64; // ln of the best factor so far
    for (_, ln_f, ms) in found {
        if ln_f >= best - 1e-12 {
            continue;
        }
        let from: Vec<(usize, u32)> = usable
            .iter()
            .zip(&ms)
            .filter(|(_, &k)| k > 0)
            .map(|(&i, &k)| (i, k))
            .collect();
        let Ok((tau, factor)) = composed(levels, &from) else {
            continue;
        };
        let (tau, factor) = (tau.sup(), factor.sup());
        if !(factor > 0.0 && factor < 1.0) {
            continue;
        }
        if let Some(last) = front.last() {
            if !(tau > last.0 && factor < last.1) {
                continue;
            }
        }
        best = ln_f;
        front.push((tau, factor, from));
    }
    thin(front, POINTS.min(MAX_POINTS))
}

/// The rate the points imply ([`verify_rate`]): the last point's own, `r = −ln f_L/τ_L` (a
/// hair below, so that it repeats provably), with the smallest `C` the steps before it allow
/// (rounded up); confirmed by the checker's test, else `None`.
pub fn envelope_rate(points: &[(f64, f64)]) -> Option<(f64, f64)> {
    let &(tau_last, f_last) = points.last()?;
    let mut r = -f_last.ln() / tau_last * (1.0 - 1e-9);
    if !(r > 0.0 && r.is_finite()) {
        return None;
    }
    for _ in 0..4 {
        let mut prev = 0.0f64;
        let mut k = 0.0f64;
        for &(tau, f) in points {
            k = k.max(prev + r * tau);
            prev = f.ln();
        }
        let c = (k.exp() * (1.0 + 1e-9)).max(1.0);
        if verify_rate(points, r, c).is_ok() {
            return Some((r, c));
        }
        r *= 1.0 - 1e-6;
    }
    None
}

#[allow(clippy::too_many_arguments)]
fn enumerate(
    levels: &[(f64, f64)],
    usable: &[usize],
    k: usize,
    tau: f64,
    ln_f: f64,
    tau_max: f64,
    m: &mut Vec<u32>,
    out: &mut Vec<(f64, f64, Vec<u32>)>,
) {
    if out.len() >= MAX_NODES {
        return;
    }
    if k == usable.len() {
        if tau > 0.0 {
            out.push((tau, ln_f, m.clone()));
        }
        return;
    }
    let (eps, upper) = levels[usable[k]];
    let mut j = 0u32;
    loop {
        let t = tau + j as f64 * upper;
        if t > tau_max || out.len() >= MAX_NODES {
            break;
        }
        m[k] = j;
        enumerate(
            levels,
            usable,
            k + 1,
            t,
            ln_f + j as f64 * eps.ln(),
            tau_max,
            m,
            out,
        );
        j += 1;
    }
    m[k] = 0;
}

/// At most `n` of `points`, evenly spaced in the list, the first and last kept.
fn thin(points: Vec<Point>, n: usize) -> Vec<Point> {
    if points.len() <= n || n < 2 {
        return points;
    }
    let last = points.len() - 1;
    let keep: Vec<usize> = (0..n).map(|j| j * last / (n - 1)).collect();
    points
        .into_iter()
        .enumerate()
        .filter(|(i, _)| keep.contains(i))
        .map(|(_, p)| p)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rigor::envelope::verify_point;

    #[test]
    fn the_front_is_the_best_composition_at_each_step() {
        let levels = [(0.1, 5.0), (1e-2, 11.0), (1e-3, 12.5)];
        let pts = envelope_points(&levels, 30.0);
        for w in pts.windows(2) {
            assert!(w[0].0 < w[1].0 && w[0].1 > w[1].1);
        }
        for (tau, factor, from) in &pts {
            assert!(verify_point(&levels, *tau, *factor, from).is_ok());
        }
        // By brute force over all multiplicities: no composition within τ beats the front.
        for a in 0..=6u32 {
            for b in 0..=2u32 {
                for c in 0..=2u32 {
                    let t = a as f64 * 5.0 + b as f64 * 11.0 + c as f64 * 12.5;
                    if t == 0.0 || t > 30.0 {
                        continue;
                    }
                    let f = 0.1f64.powi(a as i32) * 1e-2f64.powi(b as i32) * 1e-3f64.powi(c as i32);
                    let e = pts
                        .iter()
                        .filter(|p| p.0 <= t * (1.0 + 1e-12))
                        .map(|p| p.1)
                        .fold(1.0, f64::min);
                    assert!(e <= f * (1.0 + 1e-9), "τ = {t}: front {e} vs {f}");
                }
            }
        }
        // The first points: 0.1 at 5, 1e-2 at 10 (0.1², not 1e-2 at 11), 1e-3 at 12.5.
        assert_eq!(pts[0].2, vec![(0, 1)]);
        assert_eq!(pts[1].2, vec![(0, 2)]);
        assert_eq!(pts[2].2, vec![(2, 1)]);
    }
}
