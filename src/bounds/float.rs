//! Floating-point helpers shared by the proposers (never by the proofs): Stein equations,
//! generalised symmetric eigenvalues, spectral radii and shifted positive-definiteness tests. Their answers are only ever *proposals* that the interval
//! layer then proves or refuses.

use nalgebra::DMatrix;

use crate::rigor::cholesky::float_cholesky;
use crate::rigor::eigen::sym_eigenvalues;

/// Solves `P = Q + MᵀPM` by Smith's doubling (`ρ(M) < 1`): `P = Σ_k (Mᵀ)^k Q M^k`.
pub fn stein(m: &DMatrix<f64>, q: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let mut p = q.clone();
    let mut mk = m.clone();
    for _ in 0..64 {
        let next = &p + mk.transpose() * &p * &mk;
        mk = &mk * &mk;
        let done = (&next - &p).norm() <= 1e-17 * next.norm();
        p = next;
        if !p.iter().all(|x| x.is_finite()) {
            return None;
        }
        if done {
            return Some(symmetric(&p));
        }
    }
    None
}

/// `(X + Xᵀ)/2` with the lower triangle copied from the upper one (exactly symmetric floats).
pub fn symmetric(x: &DMatrix<f64>) -> DMatrix<f64> {
    let mut s = (x + x.transpose()) * 0.5;
    for a in 0..s.nrows() {
        for b in 0..a {
            s[(a, b)] = s[(b, a)];
        }
    }
    s
}

/// Generalised eigenvalues of the pair `(X, P)`, `P ≻ 0` (floats), ascending.
pub fn generalized_eigs(x: &DMatrix<f64>, p: &DMatrix<f64>) -> Option<Vec<f64>> {
    let l = p.clone().cholesky()?.l();
    let li = l.try_inverse()?;
    let s = &li * x * li.transpose();
    let e = sym_eigenvalues(symmetric(&s));
    e.iter().all(|x| x.is_finite()).then_some(e)
}

/// Most QR sweeps of the real Schur decomposition in [`spectral_radius`]; nalgebra's
/// `complex_eigenvalues` iterates without limit, and on matrices near the precision floor
/// (entries ~1e-17 around a rank-one projection) it did not converge at all.
const SCHUR_MAX_ITER: usize = 10_000;

/// Spectral radius `max |λ|` of a square float matrix (an estimate, never a bound), from a
/// real Schur decomposition with a bounded number of iterations on the matrix scaled to unit
/// largest entry. `None` when it does not converge or the matrix is not finite.
pub fn spectral_radius(m: &DMatrix<f64>) -> Option<f64> {
    if !m.iter().all(|x| x.is_finite()) {
        return None;
    }
    let s = m.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    if s == 0.0 {
        return Some(0.0);
    }
    let schur = nalgebra::linalg::Schur::try_new(m / s, f64::EPSILON, SCHUR_MAX_ITER)?;
    let rho = schur
        .complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max);
    rho.is_finite().then_some(rho * s)
}

/// `M − aI ≻ 0` (or `aI − M ≻ 0` when `neg`) by a float Cholesky: `m` is the row-major
/// `p × p` symmetric matrix (its lower triangle is read), `l` a `p × p` workspace. A float
/// test, so a proposal only (`paper_best`'s search uses it to skip eigenvalue computations).
pub fn shifted_pd(m: &[f64], p: usize, a: f64, neg: bool, l: &mut [f64]) -> bool {
    if !a.is_finite() {
        return neg && a > 0.0;
    }
    // Row by row (contiguous copies; the same values as entry by entry).
    for i in 0..p {
        let row = i * p..i * p + i + 1;
        let (src, dst) = (&m[row.clone()], &mut l[row]);
        if neg {
            for (d, &s) in dst.iter_mut().zip(src) {
                *d = -s;
            }
            dst[i] += a;
        } else {
            dst.copy_from_slice(src);
            dst[i] -= a;
        }
    }
    float_cholesky(l, p).is_ok()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rigor::eigen::float_extremes;

    #[test]
    fn eigen_extremes_small() {
        let m = [2.0, 1.0, 1.0, 2.0];
        let (lo, hi) = float_extremes(&m, 2);
        assert!((lo - 1.0).abs() < 1e-15 && (hi - 3.0).abs() < 1e-15);
        let mut l = [0.0; 4];
        assert!(shifted_pd(&m, 2, 0.99, false, &mut l));
        assert!(!shifted_pd(&m, 2, 1.01, false, &mut l));
        assert!(shifted_pd(&m, 2, 3.01, true, &mut l));
        assert!(!shifted_pd(&m, 2, 2.99, true, &mut l));
    }
}
