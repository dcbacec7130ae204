//! Positive-definiteness proofs by interval Cholesky factorisation.

use inari::Interval;

use super::matrix::IMatrix;

/// Why a positive-definiteness proof failed.
#[derive(Clone, Debug, PartialEq)]
pub enum PdFailure {
    /// Some entry and its mirror are disjoint: the set holds no symmetric matrix.
    NotSymmetric,
    /// Pivot `index` (0-based) could not be shown positive; its enclosure is given.
    Pivot { index: usize, enclosure: Interval },
}

/// Proves that *every* symmetric matrix in the interval matrix `A` is positive definite.
///
/// Runs Cholesky `A = L Lᵀ` in interval arithmetic on the symmetrised lower triangle:
/// `d_j = a_jj − Σ_{k<j} l_jk²`, `l_jj = √d_j`, `l_ij = (a_ij − Σ_{k<j} l_ik l_jk)/l_jj`.
/// For each member the exact Cholesky quantities lie in these enclosures (inclusion
/// monotonicity), so if every `d_j` has a positive lower end, every member has a Cholesky
/// factorisation with positive pivots and is positive definite. Returns the smallest pivot's
/// lower end (a positive float) on success.
pub fn prove_positive_definite(a: &IMatrix) -> Result<f64, PdFailure> {
    let n = a.rows();
    assert_eq!(n, a.cols(), "square matrix expected");
    let a = a.symmetrize().ok_or(PdFailure::NotSymmetric)?;
    let mut l = IMatrix::zeros(n, n);
    let mut min_pivot = f64::INFINITY;
    for j in 0..n {
        let mut d = a[(j, j)];
        for k in 0..j {
            d = d - l[(j, k)].sqr();
        }
        if !(d.inf() > 0.0) {
            return Err(PdFailure::Pivot {
                index: j,
                enclosure: d,
            });
        }
        min_pivot = min_pivot.min(d.inf());
        let ljj = d.sqrt();
        l[(j, j)] = ljj;
        for i in (j + 1)..n {
            let mut s = a[(i, j)];
            for k in 0..j {
                s = s - l[(i, k)] * l[(j, k)];
            }
            l[(i, j)] = s / ljj;
        }
    }
    Ok(min_pivot)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rigor::scalar::{iv, point};

    #[test]
    fn proves_and_refuses() {
        let a = IMatrix::from_fn(2, 2, |i, j| if i == j { point(2.0) } else { point(1.0) });
        assert!(prove_positive_definite(&a).is_ok());
        // [[1, 1], [1, 1]] is singular: refused at the second pivot.
        let b = IMatrix::from_fn(2, 2, |_, _| point(1.0));
        assert!(matches!(
            prove_positive_definite(&b),
            Err(PdFailure::Pivot { index: 1, .. })
        ));
        // An interval containing an indefinite member is refused.
        let c = IMatrix::from_fn(2, 2, |i, j| if i == j { point(1.0) } else { iv(0.5, 1.5) });
        assert!(prove_positive_definite(&c).is_err());
    }
}
