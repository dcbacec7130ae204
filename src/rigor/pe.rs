//! Persistence-of-excitation constants over *all* real window starts, proved.
//!
//! `M(t₀) = ∫_{t₀}^{t₀+T} R W(s) Rᵀ ds = Σ_e (∫ w_e) r_e r_eᵀ`. With held samples `M` is affine
//! in `t₀` between breakpoints (`t₀` or `t₀ + T` a sample time, modulo the period), `λ_min` is
//! concave and `λ_max` convex on each piece, so `inf λ_min` and `sup λ_max` are attained at
//! breakpoints. Sample times are enclosures, so each breakpoint is an interval `S` and the
//! gramian is enclosed for every `t₀ ∈ S` ([`CumulativeIntegrals::window_integral`]). A
//! lower bound proved at every candidate interval is therefore a lower bound on `μ₁`; every
//! true breakpoint lies in some candidate.

use inari::Interval;

use crate::model::TreeCoords;

use super::cholesky::prove_positive_definite;
use super::eigen::{float_eigen, rayleigh};
use super::matrix::IMatrix;
use super::scalar::point;
use super::window::CumulativeIntegrals;

/// The window-start domain: all reals for periodic signals, `[t_0, t_N − T]` otherwise.
#[derive(Clone, Debug)]
pub struct WindowProblem<'a> {
    pub cum: &'a CumulativeIntegrals,
    pub coords: &'a TreeCoords,
    /// Window length `T`, enclosed.
    pub window: Interval,
}

impl WindowProblem<'_> {
    fn periodic(&self) -> bool {
        self.cum.period.is_some()
    }

    /// Candidate window-start intervals covering every breakpoint in the domain (and, for
    /// finite horizons, both ends of the domain).
    pub fn candidates(&self) -> Vec<Interval> {
        let times = &self.cum.times;
        let n = self.cum.segments();
        let mut out = Vec::with_capacity(2 * n + 2);
        if self.periodic() {
            for t in &times[..n] {
                out.push(*t);
                out.push(*t - self.window);
            }
        } else {
            let last = times[n] - self.window; // t_N − T, the domain's right end
            for t in &times[..=n] {
                if t.inf() <= last.sup() {
                    out.push(*t);
                }
                let s = *t - self.window;
                if s.sup() >= times[0].inf() && s.inf() <= last.sup() {
                    out.push(s);
                }
            }
            out.push(times[0]);
            out.push(last);
        }
        out
    }

    /// Integrals `∫ w_e` over the window, for every start in `s` (enclosed).
    pub fn integrals(&self, s: Interval) -> Vec<Interval> {
        let mut w = vec![point(0.0); self.cum.edges];
        self.cum.window_integral(s, self.window, &mut w);
        w
    }

    /// The gramian `Σ_e (∫ w_e) r_e r_eᵀ` enclosed for every start in `s`.
    pub fn gramian(&self, s: Interval) -> IMatrix {
        gramian_of(self.coords, &self.integrals(s))
    }

    /// Is the float `s` provably a window start in the domain?
    pub fn start_in_domain(&self, s: f64) -> bool {
        if self.periodic() {
            return s.is_finite();
        }
        let times = &self.cum.times;
        let last = times[times.len() - 1] - self.window;
        s >= times[0].sup() && s <= last.inf()
    }
}

/// `Σ_e w_e r_e r_eᵀ` for tree coordinates and enclosed integrals (enclosed).
pub fn gramian_of(coords: &TreeCoords, w: &[Interval]) -> IMatrix {
    let p = coords.p();
    let mut m = IMatrix::zeros(p, p);
    for (e, &we) in w.iter().enumerate() {
        for a in 0..p {
            let ra = coords.r[a][e];
            if ra == 0 {
                continue;
            }
            for b in 0..p {
                let rb = coords.r[b][e];
                if rb != 0 {
                    m[(a, b)] = m[(a, b)] + point((ra * rb) as f64) * we;
                }
            }
        }
    }
    m
}

/// Why a PE claim was refused: the window start where the proof failed.
#[derive(Clone, Debug, PartialEq)]
pub struct PeRefusal {
    pub start: Interval,
    pub reason: String,
}

/// Proves `μ₁ ≥ a`: `M(t₀) − aI ≻ 0` at every candidate (for `a ≤ 0`: `M ⪰ 0` always holds,
/// since `M = R diag(∫w) Rᵀ` with `∫w ≥ 0`).
pub fn prove_mu1_at_least(pb: &WindowProblem<'_>, a: f64) -> Result<(), PeRefusal> {
    if a <= 0.0 {
        return Ok(());
    }
    for s in pb.candidates() {
        let m = pb.gramian(s).shift(point(a));
        if let Err(e) = prove_positive_definite(&m) {
            return Err(PeRefusal {
                start: s,
                reason: format!("M(t₀) − {a}·I is not provably positive definite ({e:?})"),
            });
        }
    }
    Ok(())
}

/// Proves `μ₂ ≤ b`: `bI − M(t₀) ≻ 0` at every candidate.
pub fn prove_mu2_at_most(pb: &WindowProblem<'_>, b: f64) -> Result<(), PeRefusal> {
    let p = pb.coords.p();
    for s in pb.candidates() {
        let m = IMatrix::identity(p).scale(point(b)).sub(&pb.gramian(s));
        if let Err(e) = prove_positive_definite(&m) {
            return Err(PeRefusal {
                start: s,
                reason: format!("{b}·I − M(t₀) is not provably positive definite ({e:?})"),
            });
        }
    }
    Ok(())
}

/// Upper bound on `μ₁ ≤ λ_min(M(s))` at the window start `s` (a float in the domain): the
/// Rayleigh quotient of the midpoint's float eigenvector (enclosed). When the edges with a
/// nonzero integral over this window do not connect the tree, `M(s)` is singular and `0` is
/// returned exactly, with the silent tree edges.
pub fn mu1_upper_at(pb: &WindowProblem<'_>, s: f64) -> (f64, Vec<usize>) {
    let w = pb.integrals(point(s));
    if let Some(silent) = singular_window(pb.coords, &w) {
        return (0.0, silent);
    }
    let m = gramian_of(pb.coords, &w);
    let (_, vecs) = float_eigen(&m);
    let v: Vec<f64> = vecs.column(0).iter().copied().collect();
    (rayleigh(&m, &v).sup(), Vec::new())
}

/// Lower bound on `μ₂ ≥ λ_max(M(s))` at the window start `s` (enclosed, Rayleigh).
pub fn mu2_lower_at(pb: &WindowProblem<'_>, s: f64) -> f64 {
    let m = pb.gramian(point(s));
    let (_, vecs) = float_eigen(&m);
    let v: Vec<f64> = vecs.column(vecs.ncols() - 1).iter().copied().collect();
    rayleigh(&m, &v).inf().max(0.0)
}

/// Decides exactly whether `M = Σ_e w_e r_e r_eᵀ` is singular because of silent edges.
///
/// An edge is *active* when its integral may be positive (`sup > 0`). `M` has rank < p iff the
/// active columns `r_e` do not span `ℝ^p` (equivalently: the active edges do not connect the
/// graph), decided by exact integer elimination. Then `λ_min(M) = 0` exactly. Returns the tree
/// rows (indices into `coords.tree`) whose edges are silent, when singular.
pub fn singular_window(coords: &TreeCoords, w: &[Interval]) -> Option<Vec<usize>> {
    let p = coords.p();
    // Rank of the active columns over the rationals, by exact integer elimination
    // (entries stay small: columns are −1/0/1 path vectors; use i64 fraction-free steps).
    let active: Vec<usize> = (0..w.len()).filter(|&e| w[e].sup() > 0.0).collect();
    let mut rows: Vec<Vec<i64>> = active
        .iter()
        .map(|&e| (0..p).map(|a| coords.r[a][e] as i64).collect())
        .collect();
    let mut rank = 0;
    for col in 0..p {
        let Some(piv) = (rank..rows.len()).find(|&i| rows[i][col] != 0) else {
            continue;
        };
        rows.swap(rank, piv);
        let pr = rows[rank].clone();
        for row in rows.iter_mut().skip(rank + 1) {
            if row[col] != 0 {
                let f = row[col];
                for c in 0..p {
                    row[c] = row[c] * pr[col] - pr[c] * f;
                }
                let g = row.iter().fold(0i64, |g, &x| gcd(g, x.abs()));
                if g > 1 {
                    row.iter_mut().for_each(|x| *x /= g);
                }
            }
        }
        rank += 1;
    }
    (rank < p).then(|| {
        (0..p)
            .filter(|&a| w[coords.tree[a]].sup() <= 0.0)
            .collect()
    })
}

fn gcd(a: i64, b: i64) -> i64 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// Encloses `λ` for an exact integer symmetric matrix (as an interval matrix).
pub fn integer_matrix(a: &[Vec<i32>]) -> IMatrix {
    IMatrix::from_fn(a.len(), a.len(), |i, j| point(a[i][j] as f64))
}

