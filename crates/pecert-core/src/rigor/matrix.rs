//! Dense interval matrices.
//!
//! An `IMatrix` stands for the set of real matrices whose entries lie in the given intervals.
//! Every operation returns an enclosure of the set of results (inari rounds outward).

use inari::Interval;
use nalgebra::DMatrix;

use super::scalar::{point, sub_dir};

/// A dense `rows × cols` interval matrix, row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct IMatrix {
    rows: usize,
    cols: usize,
    data: Vec<Interval>,
}

impl IMatrix {
    /// The zero matrix (exact).
    pub fn zeros(rows: usize, cols: usize) -> Self {
        IMatrix {
            rows,
            cols,
            data: vec![point(0.0); rows * cols],
        }
    }

    /// The identity (exact).
    pub fn identity(n: usize) -> Self {
        let mut m = Self::zeros(n, n);
        for i in 0..n {
            m[(i, i)] = point(1.0);
        }
        m
    }

    /// Point matrix of a float matrix (exact: the floats are the values).
    pub fn from_f64(a: &DMatrix<f64>) -> Self {
        Self::from_fn(a.nrows(), a.ncols(), |i, j| point(a[(i, j)]))
    }

    pub fn from_fn(rows: usize, cols: usize, mut f: impl FnMut(usize, usize) -> Interval) -> Self {
        let mut data = Vec::with_capacity(rows * cols);
        for i in 0..rows {
            for j in 0..cols {
                data.push(f(i, j));
            }
        }
        IMatrix { rows, cols, data }
    }

    pub fn rows(&self) -> usize {
        self.rows
    }
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Midpoint matrix (a float proposal, not a bound).
    pub fn mid(&self) -> DMatrix<f64> {
        DMatrix::from_fn(self.rows, self.cols, |i, j| self[(i, j)].mid())
    }

    /// Largest entry width.
    pub fn max_width(&self) -> f64 {
        self.data.iter().map(|x| x.wid()).fold(0.0, f64::max)
    }

    /// Transpose (exact).
    pub fn transpose(&self) -> Self {
        Self::from_fn(self.cols, self.rows, |i, j| self[(j, i)])
    }

    /// Enclosure of `{A·B : A ∈ self, B ∈ rhs}` (enclosed; no cancellation analysis).
    pub fn mul(&self, rhs: &IMatrix) -> IMatrix {
        assert_eq!(self.cols, rhs.rows, "dimension mismatch");
        let mut out = IMatrix::zeros(self.rows, rhs.cols);
        for i in 0..self.rows {
            for k in 0..self.cols {
                let a = self[(i, k)];
                if a == point(0.0) {
                    continue;
                }
                for j in 0..rhs.cols {
                    let idx = i * out.cols + j;
                    out.data[idx] = a.mul_add(rhs[(k, j)], out.data[idx]);
                }
            }
        }
        out
    }

    /// Enclosure of `A + B` (enclosed).
    pub fn add(&self, rhs: &IMatrix) -> IMatrix {
        self.zip(rhs, |a, b| a + b)
    }

    /// Enclosure of `A − B` (enclosed).
    pub fn sub(&self, rhs: &IMatrix) -> IMatrix {
        self.zip(rhs, |a, b| a - b)
    }

    /// Enclosure of `s·A` (enclosed).
    pub fn scale(&self, s: Interval) -> IMatrix {
        IMatrix {
            rows: self.rows,
            cols: self.cols,
            data: self.data.iter().map(|&x| x * s).collect(),
        }
    }

    /// Entry-wise hull of two enclosures of the same shape (exact).
    pub fn hull(&self, rhs: &IMatrix) -> IMatrix {
        self.zip(rhs, |a, b| a.convex_hull(b))
    }

    /// `A − s·I` (enclosed). Square matrices only.
    pub fn shift(&self, s: Interval) -> IMatrix {
        let mut out = self.clone();
        for i in 0..self.rows {
            out[(i, i)] = out[(i, i)] - s;
        }
        out
    }

    /// Intersects each entry with its mirror: valid when every member of the set the matrix
    /// stands for is symmetric (both entries then enclose the same real). `None` if some
    /// entry pair is disjoint, i.e. no symmetric member exists.
    pub fn symmetrize(&self) -> Option<IMatrix> {
        assert_eq!(self.rows, self.cols);
        let mut out = self.clone();
        for i in 0..self.rows {
            for j in 0..i {
                let x = self[(i, j)].intersection(self[(j, i)]);
                if x.is_empty() {
                    return None;
                }
                out[(i, j)] = x;
                out[(j, i)] = x;
            }
        }
        Some(out)
    }

    /// Upper bound on `‖A‖_∞ = max_i Σ_j |a_ij|` over the set (enclosed, rounded up).
    /// `+∞` when an entry is unbounded. Each partial sum is rounded up exactly as an interval
    /// sum's upper end is ([`sub_dir`]: the float sum moved up one float when its TwoSum
    /// error is positive), without switching the rounding mode per entry.
    pub fn norm_inf_upper(&self) -> f64 {
        (0..self.rows)
            .map(|i| {
                (0..self.cols).try_fold(0.0f64, |s, j| {
                    let m = self[(i, j)].mag();
                    m.is_finite()
                        .then(|| if m == 0.0 { s } else { sub_dir(s, -m, true) })
                })
            })
            .map(|row| row.unwrap_or(f64::INFINITY))
            .fold(0.0, f64::max)
    }

    /// Enclosure of the quadratic form `vᵀ A v` for a float vector `v` (enclosed).
    pub fn quadratic_form(&self, v: &[f64]) -> Interval {
        assert_eq!(self.rows, v.len());
        assert_eq!(self.cols, v.len());
        let mut s = point(0.0);
        for i in 0..self.rows {
            let mut row = point(0.0);
            for j in 0..self.cols {
                row = self[(i, j)].mul_add(point(v[j]), row);
            }
            s = row.mul_add(point(v[i]), s);
        }
        s
    }

    fn zip(&self, rhs: &IMatrix, f: impl Fn(Interval, Interval) -> Interval) -> IMatrix {
        assert_eq!(
            (self.rows, self.cols),
            (rhs.rows, rhs.cols),
            "shape mismatch"
        );
        IMatrix {
            rows: self.rows,
            cols: self.cols,
            data: self
                .data
                .iter()
                .zip(&rhs.data)
                .map(|(&a, &b)| f(a, b))
                .collect(),
        }
    }
}

impl std::ops::Index<(usize, usize)> for IMatrix {
    type Output = Interval;
    fn index(&self, (i, j): (usize, usize)) -> &Interval {
        &self.data[i * self.cols + j]
    }
}

impl std::ops::IndexMut<(usize, usize)> for IMatrix {
    fn index_mut(&mut self, (i, j): (usize, usize)) -> &mut Interval {
        &mut self.data[i * self.cols + j]
    }
}
