//! A borrowed, row-major frames x channels matrix of f32 (the layout of a feature matrix), with
//! linear interpolation between rows.

/// Borrowed view of a (rows, cols) row-major f32 matrix: row `r` is `data[r * cols..(r + 1) * cols]`.
#[derive(Clone, Copy, Debug)]
pub struct MatrixRef<'a> {
    data: &'a [f32],
    rows: usize,
    cols: usize,
}

impl<'a> MatrixRef<'a> {
    /// A view of `data` as `cols` columns; `None` when the length is not a multiple of `cols`
    /// (or `cols` is 0 while `data` is not empty).
    pub fn new(data: &'a [f32], cols: usize) -> Option<MatrixRef<'a>> {
        if cols == 0 {
            return data.is_empty().then_some(MatrixRef { data, rows: 0, cols });
        }
        (data.len() % cols == 0).then_some(MatrixRef { data, rows: data.len() / cols, cols })
    }

    /// Number of rows (frames).
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Number of columns (channels).
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Row `r`; panics when out of range.
    pub fn row(&self, r: usize) -> &'a [f32] {
        &self.data[r * self.cols..(r + 1) * self.cols]
    }

    /// The whole matrix, row-major.
    pub fn data(&self) -> &'a [f32] {
        self.data
    }

    /// Writes into `out` (length `cols`) the row at fractional index `time`, interpolated
    /// linearly between the neighbouring rows and clamped to [0, rows - 1]. Does nothing on an
    /// empty matrix.
    pub fn interpolate_into(&self, time: f64, out: &mut [f32]) {
        if self.rows == 0 {
            return;
        }
        let last = self.rows - 1;
        let time = time.clamp(0.0, last as f64);
        let lower = (time.floor() as usize).min(last);
        let upper = (lower + 1).min(last);
        let weight = (time - lower as f64) as f32;
        let (a, b) = (self.row(lower), self.row(upper));
        for ((o, &x), &y) in out.iter_mut().zip(a).zip(b) {
            *o = x + (y - x) * weight;
        }
    }

    /// Squared L2 distance between rows `a` and `b`.
    pub fn row_distance_squared(&self, a: usize, b: usize) -> f64 {
        squared_distance(self.row(a), self.row(b))
    }
}

/// Squared L2 distance between two equally long slices, accumulated in f64.
pub fn squared_distance(a: &[f32], b: &[f32]) -> f64 {
    a.iter().zip(b).map(|(&x, &y)| f64::from(x - y) * f64::from(x - y)).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn views_and_interpolates() {
        let data = [0.0, 10.0, 2.0, 20.0, 4.0, 40.0];
        let m = MatrixRef::new(&data, 2).unwrap();
        assert_eq!(m.rows(), 3);
        assert_eq!(m.row(1), &[2.0, 20.0]);
        let mut out = [0.0; 2];
        m.interpolate_into(0.5, &mut out);
        assert_eq!(out, [1.0, 15.0]);
        m.interpolate_into(7.0, &mut out);
        assert_eq!(out, [4.0, 40.0]);
        assert_eq!(m.row_distance_squared(0, 2), 16.0 + 900.0);
        assert!(MatrixRef::new(&data, 4).is_none());
    }
}
