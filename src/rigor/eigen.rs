//! Enclosures of the extreme eigenvalues of symmetric interval matrices.
//!
//! Lower bounds on `λ_min` are proofs of `A − aI ≻ 0` by interval Cholesky (every member of
//! the set); upper bounds on `λ_min` are Rayleigh quotients `vᵀAv / vᵀv` for a float test
//! vector `v`, evaluated in interval arithmetic (valid for every member, since
//! `λ_min(A) ≤ vᵀAv/vᵀv` for any `v ≠ 0`). `λ_max` is the same for `−A`.

use inari::Interval;
use nalgebra::{DMatrix, SymmetricEigen};

use super::cholesky::prove_positive_definite;
use super::matrix::IMatrix;
use super::scalar::{iv, point};

/// An eigenvalue enclosure with the float test vector that gave its Rayleigh side.
#[derive(Clone, Debug)]
pub struct EigenBound {
    /// `lower ≤ λ ≤ upper` for every member.
    pub enclosure: Interval,
    /// Float eigenvector estimate (unit length in floats) used for the Rayleigh side.
    pub vector: Vec<f64>,
}

/// Proves `λ_min(A) > a` for every symmetric member of `A` (true on success).
pub fn prove_lambda_min_above(a_mat: &IMatrix, a: f64) -> bool {
    prove_positive_definite(&a_mat.shift(point(a))).is_ok()
}

/// Proves `λ_max(A) < b` for every symmetric member of `A` (true on success).
pub fn prove_lambda_max_below(a_mat: &IMatrix, b: f64) -> bool {
    let n = a_mat.rows();
    prove_positive_definite(&IMatrix::identity(n).scale(point(b)).sub(a_mat)).is_ok()
}

/// Upper bound on `λ_min(A)` over the set from the Rayleigh quotient of `v` (enclosed).
pub fn rayleigh(a_mat: &IMatrix, v: &[f64]) -> Interval {
    let vv = v
        .iter()
        .fold(point(0.0), |s, &x| point(x).mul_add(point(x), s));
    a_mat.quadratic_form(v) / vv
}

/// Float eigen-decomposition of the midpoint (a proposal): ascending eigenvalues and vectors.
pub fn float_eigen(a_mat: &IMatrix) -> (Vec<f64>, DMatrix<f64>) {
    let mid = a_mat.mid();
    let sym = (&mid + mid.transpose()) * 0.5;
    let eig = SymmetricEigen::new(sym);
    let mut idx: Vec<usize> = (0..eig.eigenvalues.len()).collect();
    idx.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let vals = idx.iter().map(|&i| eig.eigenvalues[i]).collect();
    let vecs = DMatrix::from_fn(mid.nrows(), idx.len(), |r, c| eig.eigenvectors[(r, idx[c])]);
    (vals, vecs)
}

/// The largest `a` among a few shifts below the float estimate `est` for which `λ_min > a` is
/// proved; the shifts back off geometrically from the matrix's own uncertainty and rounding
/// scale. `None` if even the most cautious shift fails (e.g. a singular member).
pub fn lambda_min_lower(a_mat: &IMatrix, est: f64) -> Option<f64> {
    let scale = a_mat.norm_inf_upper().max(f64::MIN_POSITIVE);
    let n = a_mat.rows() as f64;
    let base = a_mat.max_width() * n + scale * f64::EPSILON;
    let mut delta = base;
    for _ in 0..40 {
        let a = est - delta;
        if prove_lambda_min_above(a_mat, a) {
            return Some(a);
        }
        delta *= 4.0;
        if delta > 4.0 * scale {
            break;
        }
    }
    None
}

/// `λ_max` counterpart of [`lambda_min_lower`]: the smallest proved upper bound found.
pub fn lambda_max_upper(a_mat: &IMatrix, est: f64) -> Option<f64> {
    let scale = a_mat.norm_inf_upper().max(f64::MIN_POSITIVE);
    let n = a_mat.rows() as f64;
    let base = a_mat.max_width() * n + scale * f64::EPSILON;
    let mut delta = base;
    for _ in 0..40 {
        let b = est + delta;
        if prove_lambda_max_below(a_mat, b) {
            return Some(b);
        }
        delta *= 4.0;
        if delta > 4.0 * scale {
            break;
        }
    }
    None
}

/// Encloses `λ_min(A)` over the set (enclosed). The lower end is `−∞`-free only when proved;
/// if no shift can be proved the lower end is the Gershgorin bound.
pub fn lambda_min(a_mat: &IMatrix) -> EigenBound {
    let (vals, vecs) = float_eigen(a_mat);
    let v: Vec<f64> = vecs.column(0).iter().copied().collect();
    let upper = rayleigh(a_mat, &v).sup();
    let lower = lambda_min_lower(a_mat, vals[0]).unwrap_or(-a_mat.norm_inf_upper());
    EigenBound {
        enclosure: iv(lower.min(upper), upper),
        vector: v,
    }
}

/// Encloses `λ_max(A)` over the set (enclosed).
pub fn lambda_max(a_mat: &IMatrix) -> EigenBound {
    let (vals, vecs) = float_eigen(a_mat);
    let last = vals.len() - 1;
    let v: Vec<f64> = vecs.column(last).iter().copied().collect();
    let lower = rayleigh(a_mat, &v).inf();
    let upper = lambda_max_upper(a_mat, vals[last]).unwrap_or(a_mat.norm_inf_upper());
    EigenBound {
        enclosure: iv(lower, upper.max(lower)),
        vector: v,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn path_laplacian_eigenvalues() {
        // L_e of the path e1,e2,e3 on 4 nodes: tridiag(-1, 2, -1), eigenvalues 2 − √2, 2, 2 + √2.
        let a = IMatrix::from_fn(3, 3, |i, j| {
            point(if i == j {
                2.0
            } else if i.abs_diff(j) == 1 {
                -1.0
            } else {
                0.0
            })
        });
        let lo = lambda_min(&a).enclosure;
        let hi = lambda_max(&a).enclosure;
        let s2 = 2f64.sqrt();
        assert!(lo.inf() <= 2.0 - s2 && 2.0 - s2 <= lo.sup() && lo.wid() < 1e-14);
        assert!(hi.inf() <= 2.0 + s2 && 2.0 + s2 <= hi.sup() && hi.wid() < 1e-14);
        assert!(!prove_lambda_min_above(&a, 2.0 - s2 + 1e-12));
    }
}
