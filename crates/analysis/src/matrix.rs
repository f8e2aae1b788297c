//! A dense row-major f64 matrix and the products the analysis needs (Gram matrices, squared
//! distances), computed with faer's safe `matmul`.

use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};
use serde::{Deserialize, Serialize};

use crate::error::AnalysisError;

/// A dense matrix of f64, (rows, cols) row-major.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Matrix {
    rows: usize,
    cols: usize,
    data: Vec<f64>,
}

impl Matrix {
    /// A matrix from row-major `data` of length `rows * cols`.
    pub fn new(rows: usize, cols: usize, data: Vec<f64>) -> Result<Matrix, AnalysisError> {
        if data.len() != rows * cols {
            return Err(AnalysisError::Shape(format!(
                "expected {rows} x {cols} = {} values, found {}",
                rows * cols,
                data.len()
            )));
        }
        Ok(Matrix { rows, cols, data })
    }

    /// A matrix of zeros.
    pub fn zeros(rows: usize, cols: usize) -> Matrix {
        Matrix { rows, cols, data: vec![0.0; rows * cols] }
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Number of columns.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// All values, row-major.
    pub fn data(&self) -> &[f64] {
        &self.data
    }

    /// Row `r`; (cols,).
    pub fn row(&self, r: usize) -> &[f64] {
        &self.data[r * self.cols..(r + 1) * self.cols]
    }

    /// Row `r`, mutable; (cols,).
    pub fn row_mut(&mut self, r: usize) -> &mut [f64] {
        &mut self.data[r * self.cols..(r + 1) * self.cols]
    }

    /// Checks that the stored length matches the shape (after deserializing).
    pub(crate) fn check(&self, what: &str) -> Result<(), AnalysisError> {
        if self.data.len() != self.rows * self.cols || self.data.iter().any(|x| !x.is_finite()) {
            return Err(AnalysisError::Codebook(format!(
                "{what}: {} values do not form a finite {} x {} matrix",
                self.data.len(),
                self.rows,
                self.cols
            )));
        }
        Ok(())
    }

    /// Squared L2 norm of every row; (rows,).
    pub fn row_norms_squared(&self) -> Vec<f64> {
        (0..self.rows).map(|r| self.row(r).iter().map(|x| x * x).sum()).collect()
    }

    /// The product `self * other^T`: (self.rows, other.rows), entry (i, j) = `<self_i, other_j>`.
    /// Panics if the column counts differ.
    pub fn mul_transpose(&self, other: &Matrix) -> Matrix {
        assert_eq!(self.cols, other.cols, "inner dimensions differ");
        let mut out = Matrix::zeros(self.rows, other.rows);
        if self.cols > 0 && self.rows > 0 && other.rows > 0 {
            matmul(
                MatMut::from_row_major_slice_mut(&mut out.data, self.rows, other.rows),
                Accum::Replace,
                MatRef::from_row_major_slice(&self.data, self.rows, self.cols),
                MatRef::from_row_major_slice(&other.data, other.rows, other.cols).transpose(),
                1.0f64,
                Par::Seq,
            );
        }
        out
    }

    /// The product `self^T * self`: (cols, cols).
    pub fn transpose_mul_self(&self) -> Matrix {
        let mut out = Matrix::zeros(self.cols, self.cols);
        if self.cols > 0 && self.rows > 0 {
            let a = MatRef::from_row_major_slice(&self.data, self.rows, self.cols);
            matmul(
                MatMut::from_row_major_slice_mut(&mut out.data, self.cols, self.cols),
                Accum::Replace,
                a.transpose(),
                a,
                1.0f64,
                Par::Seq,
            );
        }
        out
    }

    /// Squared Euclidean distances between the rows of `self` and of `other`:
    /// (self.rows, other.rows), `||a_i||^2 + ||b_j||^2 - 2 <a_i, b_j>`, clamped at 0.
    pub fn squared_distances(&self, other: &Matrix) -> Matrix {
        let mut out = self.mul_transpose(other);
        let (a, b) = (self.row_norms_squared(), other.row_norms_squared());
        for (i, row) in out.data.chunks_exact_mut(other.rows.max(1)).enumerate().take(self.rows) {
            for (value, &norm_b) in row.iter_mut().zip(&b) {
                *value = (a[i] + norm_b - 2.0 * *value).max(0.0);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn products_match_the_definitions() {
        let a = Matrix::new(2, 3, vec![1.0, 2.0, 3.0, -1.0, 0.0, 2.0]).unwrap();
        let b = Matrix::new(1, 3, vec![0.0, 1.0, 1.0]).unwrap();
        assert_eq!(a.mul_transpose(&b).data(), &[5.0, 2.0]);
        let d = a.squared_distances(&b);
        assert_eq!(d.data(), &[1.0 + 1.0 + 4.0, 1.0 + 1.0 + 1.0]);
        let g = a.transpose_mul_self();
        assert_eq!(g.row(0), &[2.0, 2.0, 1.0]);
        assert!(Matrix::new(2, 2, vec![0.0; 3]).is_err());
    }
}
