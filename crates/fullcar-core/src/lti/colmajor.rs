//! Column-major matrix-vector kernels for step loops (simulation,
//! `forced_response`; no allocation).
//!
//! `y += M x` is written as a sum of column `axpy`s, so the inner loop runs
//! over the rows of one column: independent lanes the compiler vectorises.
//! Up to 32 rows, even and odd columns go to two register accumulators
//! (summed at the end), which halves the dependent chain of additions per
//! entry; larger matrices accumulate in `y` column by column. The order of
//! every sum is fixed, so a given input gives the same bits on every target. On
//! x86-64 CPUs with AVX (chosen once per matrix at run time) the fixed
//! strides run as explicit 4-lane intrinsics and the rest as the portable
//! code compiled for AVX; separate multiplies and adds in the portable
//! order, no FMA, hence the same bits as the portable path.

/// A column-major copy of a faer matrix for the hot loop; each column is
/// padded with zeros to `stride` rows so that small products run with the
/// accumulators in registers (fixed-size kernels for strides 4 to 32).
#[derive(Debug, Clone, Default)]
pub(crate) struct ColMajor {
    rows: usize,
    cols: usize,
    stride: usize,
    data: Vec<f64>,
    wide: bool,
}

/// Strides with a fixed-size kernel (larger matrices use the generic loop).
const STRIDES: [usize; 6] = [4, 8, 12, 16, 24, 32];

impl ColMajor {
    pub fn from_faer(m: faer::MatRef<'_, f64>) -> Self {
        let (rows, cols) = (m.nrows(), m.ncols());
        let stride = STRIDES.iter().copied().find(|&s| s >= rows).unwrap_or(rows.max(1));
        let data = (0..cols)
            .flat_map(|j| (0..stride).map(move |i| (i, j)))
            .map(|(i, j)| if i < rows { m[(i, j)] } else { 0.0 })
            .collect();
        Self { rows, cols, stride, data, wide: has_avx() }
    }

    /// `y = M x` (overwrites `y`).
    #[inline]
    pub fn mul_to(&self, x: &[f64], y: &mut [f64]) {
        self.mul::<false>(x, y);
    }

    /// `y += M x`.
    #[inline]
    pub fn mul_add(&self, x: &[f64], y: &mut [f64]) {
        self.mul::<true>(x, y);
    }

    /// `y += M x` (`ADD`) or `y = M x`, on AVX when the CPU has it.
    #[inline]
    fn mul<const ADD: bool>(&self, x: &[f64], y: &mut [f64]) {
        #[cfg(target_arch = "x86_64")]
        if self.wide {
            // SAFETY: `wide` is set only when the CPU reports AVX.
            unsafe { mul_avx::<ADD>(self, x, y) };
            return;
        }
        dispatch::<ADD>(self, x, y);
    }
}

fn has_avx() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// The AVX path: the fixed strides by explicit 4-lane intrinsics (the
/// same multiplies and adds in the same order as [`fixed`], so the same
/// bits; written out because the compiler shuffles and spills `fixed`'s
/// array accumulators instead of keeping them in registers), the rest as
/// the portable code compiled for AVX.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn mul_avx<const ADD: bool>(m: &ColMajor, x: &[f64], y: &mut [f64]) {
    match m.stride {
        4 => avx::fixed::<1, ADD>(m, x, y),
        8 => avx::fixed::<2, ADD>(m, x, y),
        12 => avx::fixed::<3, ADD>(m, x, y),
        16 => avx::fixed::<4, ADD>(m, x, y),
        24 => avx::fixed::<6, ADD>(m, x, y),
        32 => avx::fixed::<8, ADD>(m, x, y),
        _ => dispatch::<ADD>(m, x, y),
    }
}

#[cfg(target_arch = "x86_64")]
mod avx {
    use super::ColMajor;
    use std::arch::x86_64::*;

    /// [`super::fixed`] for stride `4 V` with `V` AVX registers per
    /// accumulator (a function per stride: each with the small frame it
    /// needs).
    #[inline(never)]
    #[target_feature(enable = "avx")]
    pub(super) fn fixed<const V: usize, const ADD: bool>(m: &ColMajor, x: &[f64], y: &mut [f64]) {
        let s = 4 * V;
        let x = &x[..m.cols];
        let data = &m.data[..m.cols * s];
        let (mut even, mut odd) = ([_mm256_setzero_pd(); V], [_mm256_setzero_pd(); V]);
        let mut pairs = data.chunks_exact(2 * s).zip(x.chunks_exact(2));
        for (c, xj) in &mut pairs {
            let (x0, x1) = (_mm256_set1_pd(xj[0]), _mm256_set1_pd(xj[1]));
            for v in 0..V {
                // SAFETY: `c` holds 2 s = 8 V entries, so 4 v + 3 and s + 4 v + 3 are in bounds.
                let (a0, a1) = unsafe { (_mm256_loadu_pd(c.as_ptr().add(4 * v)), _mm256_loadu_pd(c.as_ptr().add(s + 4 * v))) };
                even[v] = _mm256_add_pd(even[v], _mm256_mul_pd(a0, x0));
                odd[v] = _mm256_add_pd(odd[v], _mm256_mul_pd(a1, x1));
            }
        }
        if m.cols % 2 == 1 {
            let (c, x0) = (&data[(m.cols - 1) * s..], _mm256_set1_pd(x[m.cols - 1]));
            for v in 0..V {
                // SAFETY: the last column holds s = 4 V entries.
                let a0 = unsafe { _mm256_loadu_pd(c.as_ptr().add(4 * v)) };
                even[v] = _mm256_add_pd(even[v], _mm256_mul_pd(a0, x0));
            }
        }
        // `y` by whole registers where 4 rows fit, the last rows through a
        // scratch register's worth.
        let y = &mut y[..m.rows];
        for v in 0..V {
            let sum = _mm256_add_pd(even[v], odd[v]);
            let at = 4 * v;
            if at + 4 <= y.len() {
                let p = y[at..at + 4].as_mut_ptr();
                // SAFETY: `p` points at 4 entries of `y`.
                unsafe {
                    let out = if ADD { _mm256_add_pd(_mm256_loadu_pd(p), sum) } else { sum };
                    _mm256_storeu_pd(p, out);
                }
            } else if at < y.len() {
                let mut tail = [0.0; 4];
                // SAFETY: `tail` holds 4 entries.
                unsafe { _mm256_storeu_pd(tail.as_mut_ptr(), sum) };
                for (yi, si) in y[at..].iter_mut().zip(&tail) {
                    if ADD {
                        *yi += si;
                    } else {
                        *yi = *si;
                    }
                }
            }
        }
    }
}

/// `y += M x` (`ADD`) or `y = M x`.
#[inline(always)]
fn dispatch<const ADD: bool>(m: &ColMajor, x: &[f64], y: &mut [f64]) {
    match m.stride {
        4 => fixed::<4, ADD>(m, x, y),
        8 => fixed::<8, ADD>(m, x, y),
        12 => fixed::<12, ADD>(m, x, y),
        16 => fixed::<16, ADD>(m, x, y),
        24 => fixed::<24, ADD>(m, x, y),
        32 => fixed::<32, ADD>(m, x, y),
        _ => {
            if !ADD {
                y[..m.rows].fill(0.0);
            }
            generic(m, x, y)
        }
    }
}

/// Stride `S` known at compile time: two accumulators (even and odd
/// columns) of `S` entries that stay in registers, added to `y` (`ADD`) or
/// stored in it.
#[inline(always)]
fn fixed<const S: usize, const ADD: bool>(m: &ColMajor, x: &[f64], y: &mut [f64]) {
    let (mut even, mut odd) = ([0.0; S], [0.0; S]);
    let mut cols = m.data.chunks_exact(S).zip(&x[..m.cols]);
    while let Some((c0, &x0)) = cols.next() {
        for i in 0..S {
            even[i] += c0[i] * x0;
        }
        let Some((c1, &x1)) = cols.next() else { break };
        for i in 0..S {
            odd[i] += c1[i] * x1;
        }
    }
    for (i, yi) in y[..m.rows].iter_mut().enumerate() {
        if ADD {
            *yi += even[i] + odd[i];
        } else {
            *yi = even[i] + odd[i];
        }
    }
}

/// Any size: one accumulator, `y` itself (no scratch, so no allocation).
#[inline(always)]
fn generic(m: &ColMajor, x: &[f64], y: &mut [f64]) {
    let y = &mut y[..m.rows];
    for (col, &xj) in m.data.chunks_exact(m.stride).zip(&x[..m.cols]) {
        for (yi, a) in y.iter_mut().zip(col) {
            *yi += a * xj;
        }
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

    #[test]
    fn wide_and_portable_paths_agree_bit_for_bit() {
        // (Without AVX both runs take the portable path; the check against
        // the definition below still applies.)
        // Every fixed stride (4, 8, 12, 16, 24, 32) with odd and even column counts, and the generic loop.
        let shapes = [(14, 14), (14, 8), (4, 14), (5, 3), (11, 9), (12, 4), (27, 5), (32, 33), (40, 7), (1, 1), (22, 30), (0, 3), (3, 0)];
        for (rows, cols) in shapes {
            let m = faer::Mat::from_fn(rows, cols, |i, j| ((i * 7 + j * 13) % 11) as f64 / 3.0 - 1.7);
            let x: Vec<f64> = (0..cols).map(|j| (j as f64 * 0.37).sin()).collect();
            let mut k = ColMajor::from_faer(m.as_ref());
            let mut y_wide = vec![0.25; rows];
            k.mul_add(&x, &mut y_wide);
            k.wide = false;
            let mut y_port = vec![0.25; rows];
            k.mul_add(&x, &mut y_port);
            assert_eq!(y_wide, y_port, "{rows}x{cols}");
            let (mut z_wide, mut z_port) = (vec![7.0; rows], vec![-3.0; rows]);
            k.wide = has_avx();
            k.mul_to(&x, &mut z_wide);
            k.wide = false;
            k.mul_to(&x, &mut z_port);
            assert_eq!(z_wide, z_port, "mul_to {rows}x{cols}");
            for i in 0..rows {
                let want = (0..cols).map(|j| m[(i, j)] * x[j]).sum::<f64>();
                assert!((z_port[i] - want).abs() < 1e-13, "mul_to {rows}x{cols} row {i}");
            }
            for i in 0..rows {
                let want = 0.25 + (0..cols).map(|j| m[(i, j)] * x[j]).sum::<f64>();
                assert!((y_port[i] - want).abs() < 1e-13, "{rows}x{cols} row {i}");
            }
        }
    }
}
