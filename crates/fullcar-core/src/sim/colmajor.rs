//! Column-major matrix-vector kernels for the step loop (no allocation).
//!
//! `y += M x` is written as a sum of column `axpy`s, so the inner loop runs
//! over the rows of one column: independent lanes the compiler vectorises
//! without reassociating any sum (the result is bit-for-bit that of the
//! column-ordered sum on every target).

/// A column-major copy of a faer matrix for the hot loop.
#[derive(Debug, Clone, Default)]
pub(crate) struct ColMajor {
    pub rows: usize,
    pub cols: usize,
    pub data: Vec<f64>,
}

impl ColMajor {
    pub fn from_faer(m: faer::MatRef<'_, f64>) -> Self {
        let (rows, cols) = (m.nrows(), m.ncols());
        let data = (0..cols).flat_map(|j| (0..rows).map(move |i| (i, j))).map(|(i, j)| m[(i, j)]).collect();
        Self { rows, cols, data }
    }

    /// `y = M x` (overwrites `y`).
    #[inline]
    pub fn mul_to(&self, x: &[f64], y: &mut [f64]) {
        y[..self.rows].fill(0.0);
        self.mul_add(x, y);
    }

    /// `y += M x`.
    #[inline]
    pub fn mul_add(&self, x: &[f64], y: &mut [f64]) {
        let y = &mut y[..self.rows];
        for (col, &xj) in self.data.chunks_exact(self.rows.max(1)).zip(&x[..self.cols]) {
            for (yi, a) in y.iter_mut().zip(col) {
                *yi += a * xj;
            }
        }
    }
}

/// Time samples per block when the logged outputs are formed from the
/// logged states and inputs after the loop (the block stays in L1).
const OUTPUT_BLOCK: usize = 256;

/// `out[i][k] = sum_j c[i][j] xs[j][k] + sum_j d[i][j] ws[j][k]`, in time
/// blocks; `out` must hold `ny` empty series with capacity for every sample.
pub(crate) fn outputs_from_series(c: &ColMajor, d: &ColMajor, xs: &[Vec<f64>], ws: &[Vec<f64>], out: &mut [Vec<f64>]) {
    let n = xs.first().or(ws.first()).map_or(0, |v| v.len());
    for series in out.iter_mut() {
        series.resize(n, 0.0);
    }
    let mut start = 0;
    while start < n {
        let end = (start + OUTPUT_BLOCK).min(n);
        for (m, src) in [(c, xs), (d, ws)] {
            for (j, sj) in src.iter().enumerate() {
                let col = &m.data[j * m.rows..(j + 1) * m.rows];
                for (yi, &a) in out.iter_mut().zip(col) {
                    if a != 0.0 {
                        for (y, v) in yi[start..end].iter_mut().zip(&sj[start..end]) {
                            *y += a * v;
                        }
                    }
                }
            }
        }
        start = end;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_definition() {
        let m = faer::Mat::from_fn(3, 4, |i, j| (i * 4 + j) as f64 - 5.0);
        let k = ColMajor::from_faer(m.as_ref());
        let x = [1.0, -2.0, 0.5, 3.0];
        let mut y = [10.0; 3];
        k.mul_to(&x, &mut y);
        for i in 0..3 {
            let want: f64 = (0..4).map(|j| m[(i, j)] * x[j]).sum();
            assert_eq!(y[i], want);
        }
        k.mul_add(&x, &mut y);
        assert_eq!(y[2], 2.0 * (0..4).map(|j| m[(2, j)] * x[j]).sum::<f64>());
    }
}
