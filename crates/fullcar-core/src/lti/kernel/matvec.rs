//! Column-major matrix-vector kernels for step loops (simulation,
//! `forced_response`; no allocation).
//!
//! `y += M x` is written as a sum of column `axpy`s, so the inner loop runs
//! over the rows of one column: independent lanes the compiler vectorises.
//! Up to 32 rows, even and odd columns go to two register accumulators
//! (summed at the end), which halves the dependent chain of additions per
//! entry; larger matrices accumulate in `y` column by column. The order of
//! every sum is fixed, so a given input gives the same bits on every target.
//!
//! The kernel is chosen once per matrix, when it is built, from the
//! process's cached [`Path`] (see [`super`]): on
//! x86-64 CPUs with AVX-512F the strides that are whole 8-lane registers
//! (8, 16, 24, 32) run as explicit 8-lane intrinsics, with AVX the fixed
//! strides as 4-lane intrinsics, and the rest as the portable code (compiled
//! for AVX where the CPU has it); the block product over samples
//! (`mul_samples`) runs 8 lanes wide on AVX-512F for every stride up to 32. Every path does the same separate
//! multiplies and adds in the portable order, no FMA, hence the same bits
//! as the portable path (tested). A product is one indirect call into its
//! kernel, with no dispatch on the stride per call.

use super::Path;

/// A column-major copy of a faer matrix for the hot loop; each column is
/// padded with zeros to `stride` rows so that small products run with the
/// accumulators in registers (fixed-size kernels for strides 4 to 32).
#[derive(Debug, Clone)]
pub(crate) struct ColMajor {
    rows: usize,
    cols: usize,
    stride: usize,
    data: Vec<f64>,
    path: Path,
    /// `y = M x` and `y += M x` for this stride on `path`.
    kernels: Kernels,
}

/// A product kernel: `y = M x` or `y += M x`. `unsafe` because an AVX or
/// AVX-512 kernel may be called only on a CPU with those features
/// ([`Path::detect`] decides).
type Kernel = unsafe fn(&ColMajor, &[f64], &mut [f64]);

#[derive(Debug, Clone, Copy)]
struct Kernels {
    to: Kernel,
    add: Kernel,
}

/// Strides with a fixed-size kernel (larger matrices use the generic loop).
const STRIDES: [usize; 6] = [4, 8, 12, 16, 24, 32];

impl ColMajor {
    pub fn from_faer(m: faer::MatRef<'_, f64>) -> Self {
        Self::from_faer_on(m, Path::detect())
    }

    /// [`from_faer`](Self::from_faer) on a given path (at most
    /// [`Path::detect`]'s: a wider one falls back to it).
    pub fn from_faer_on(m: faer::MatRef<'_, f64>, path: Path) -> Self {
        let path = path.at_most_detected();
        let (rows, cols) = (m.nrows(), m.ncols());
        let stride = STRIDES.iter().copied().find(|&s| s >= rows).unwrap_or(rows.max(1));
        let data = (0..cols)
            .flat_map(|j| (0..stride).map(move |i| (i, j)))
            .map(|(i, j)| if i < rows { m[(i, j)] } else { 0.0 })
            .collect();
        Self { rows, cols, stride, data, path, kernels: kernels(stride, path) }
    }

    /// The rows of each column with their padding: what
    /// [`mul2_to_within_padded`] may write of `y`.
    pub fn stride(&self) -> usize {
        self.stride
    }

    /// `y = M x` (overwrites `y`).
    #[inline]
    pub fn mul_to(&self, x: &[f64], y: &mut [f64]) {
        // SAFETY: the kernel was chosen for this CPU (`kernels`).
        unsafe { (self.kernels.to)(self, x, y) }
    }

    /// `y += M x`.
    #[inline]
    pub fn mul_add(&self, x: &[f64], y: &mut [f64]) {
        // SAFETY: as in `mul_to`.
        unsafe { (self.kernels.add)(self, x, y) }
    }
}

impl ColMajor {
    /// `Y = M X` for `n` samples at once, source-major: `x[j * x_stride +
    /// k]` is entry `j` of sample `k`, and row `i` of the result goes to
    /// `y[i * y_stride + k]`, `k < n`. The loops run along the samples; each
    /// entry is the same sum as [`mul_to`](Self::mul_to)'s for that sample
    /// (up to stride 32 even and odd columns accumulated from zero in
    /// column order, then added; beyond, one sum in column order), so the
    /// same bits.
    ///
    /// Panics (a caller's bug) if a row of `x` or `y` is shorter than `n`
    /// or the buffers are too short for their rows.
    pub fn mul_samples(&self, x: &[f64], x_stride: usize, n: usize, y: &mut [f64], y_stride: usize) {
        // (Each kernel checks the bounds first: `check_samples`.)
        #[cfg(target_arch = "x86_64")]
        if self.path == Path::Avx512 && self.stride <= 32 {
            // SAFETY: `Path::Avx512` is chosen only on a CPU with AVX-512F.
            unsafe { mul_samples_avx512(self, x, x_stride, n, y, y_stride) };
            return;
        }
        #[cfg(target_arch = "x86_64")]
        if self.path != Path::Portable && self.stride <= 32 {
            // SAFETY: a path other than the portable one is chosen only
            // on a CPU with AVX.
            unsafe { mul_samples_avx(self, x, x_stride, n, y, y_stride) };
            return;
        }
        mul_samples_kernel(self, x, x_stride, n, y, y_stride);
    }
}

/// Panics unless every row of `x` (one per column of `m`) and of `y` (one
/// per row) holds `n` samples within its buffer, without overlapping the
/// next row: the precondition of the unchecked loads and stores of
/// `mul_samples_avx` and `mul_samples_avx512` (and what the portable kernel needs for its rows not
/// to overlap silently).
fn check_samples(m: &ColMajor, x: &[f64], x_stride: usize, n: usize, y: &[f64], y_stride: usize) {
    assert!(n <= x_stride && n <= y_stride, "mul_samples: {n} samples in rows of {x_stride} and {y_stride}");
    let need = |rows: usize, stride: usize| rows.checked_sub(1).map_or(Some(0), |r| r.checked_mul(stride).and_then(|v| v.checked_add(n)));
    assert!(
        need(m.cols, x_stride).is_some_and(|v| v <= x.len()) && need(m.rows, y_stride).is_some_and(|v| v <= y.len()),
        "mul_samples: buffers too short"
    );
}

/// `y[..rows] = M1 x1 + M2 x2` with the bits of `m1.mul_to(x1, y)`
/// followed by `m2.mul_add(x2, y)`, and whether every one of those entries
/// then has `|y_i| <= bound` (false for NaN; `bound` non-negative): one
/// step of a closed loop with its divergence test. `y` holds at least
/// `m1`'s stride entries (the rows padded to whole registers, see
/// [`ColMajor`]); `y[rows..stride]` may be overwritten with the padding
/// rows' values (zero for finite `x1`, `x2`; not part of the verdict), so
/// that on AVX-512 the results are stored as whole registers (the next
/// step's loads of `y` are then served from those stores directly, which
/// masked stores do not allow). On AVX-512 with equal rows and a stride of
/// whole 8-lane registers it is one kernel (both products and the test in
/// registers); otherwise the two products and
/// [`slice_all_within`](crate::lti::check::slice_all_within).
pub(crate) fn mul2_to_within_padded(m1: &ColMajor, x1: &[f64], m2: &ColMajor, x2: &[f64], y: &mut [f64], bound: f64) -> bool {
    assert!(y.len() >= m1.stride, "mul2_to_within_padded: y has {} entries, the stride is {}", y.len(), m1.stride);
    #[cfg(target_arch = "x86_64")]
    if m1.path == Path::Avx512 && m2.path == Path::Avx512 && m1.rows == m2.rows && m1.stride == m2.stride {
        // SAFETY: `Path::Avx512` is chosen only on a CPU with AVX-512F.
        let fused = unsafe {
            match m1.stride {
                8 => Some(avx512_mul2_within::<1>(m1, x1, m2, x2, y, bound)),
                16 => Some(avx512_mul2_within::<2>(m1, x1, m2, x2, y, bound)),
                24 => Some(avx512_mul2_within::<3>(m1, x1, m2, x2, y, bound)),
                32 => Some(avx512_mul2_within::<4>(m1, x1, m2, x2, y, bound)),
                _ => None,
            }
        };
        if let Some(within) = fused {
            return within;
        }
    }
    let y = &mut y[..m1.rows];
    m1.mul_to(x1, y);
    m2.mul_add(x2, y);
    crate::lti::check::slice_all_within(y, bound)
}

/// The even and odd column sums of `M x` for stride `8 V` (as
/// [`avx512_fixed`] forms them).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[inline]
fn avx512_sums<const V: usize>(m: &ColMajor, x: &[f64]) -> [std::arch::x86_64::__m512d; V] {
    use std::arch::x86_64::*;
    let s = 8 * V;
    let x = &x[..m.cols];
    let data = &m.data[..m.cols * s];
    let (mut even, mut odd) = ([_mm512_setzero_pd(); V], [_mm512_setzero_pd(); V]);
    for (c, xj) in data.chunks_exact(2 * s).zip(x.chunks_exact(2)) {
        let (x0, x1) = (_mm512_set1_pd(xj[0]), _mm512_set1_pd(xj[1]));
        for v in 0..V {
            // SAFETY: `c` holds 2 s = 16 V entries.
            let (a0, a1) = unsafe { (_mm512_loadu_pd(c.as_ptr().add(8 * v)), _mm512_loadu_pd(c.as_ptr().add(s + 8 * v))) };
            even[v] = _mm512_add_pd(even[v], _mm512_mul_pd(a0, x0));
            odd[v] = _mm512_add_pd(odd[v], _mm512_mul_pd(a1, x1));
        }
    }
    if m.cols % 2 == 1 {
        let (c, x0) = (&data[(m.cols - 1) * s..], _mm512_set1_pd(x[m.cols - 1]));
        for v in 0..V {
            // SAFETY: the last column holds s = 8 V entries.
            let a0 = unsafe { _mm512_loadu_pd(c.as_ptr().add(8 * v)) };
            even[v] = _mm512_add_pd(even[v], _mm512_mul_pd(a0, x0));
        }
    }
    std::array::from_fn(|v| _mm512_add_pd(even[v], odd[v]))
}

/// The mask of the 8-lane register holding entries `at..` of a vector of
/// `len > at` entries (all lanes, or those up to `len`).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn lanes_from(at: usize, len: usize) -> std::arch::x86_64::__mmask8 {
    let n = (len - at).min(8);
    if n == 8 {
        0xff
    } else {
        (1u8 << n) - 1
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn avx512_mul2_within<const V: usize>(m1: &ColMajor, x1: &[f64], m2: &ColMajor, x2: &[f64], y: &mut [f64], bound: f64) -> bool {
    use std::arch::x86_64::*;
    let (first, second) = (avx512_sums::<V>(m1, x1), avx512_sums::<V>(m2, x2));
    let rows = m1.rows;
    // (Checked here too, so that the stores below hold for any caller.)
    assert!(y.len() >= 8 * V);
    let limit = _mm512_set1_pd(bound);
    let mut within = true;
    for v in 0..V {
        let at = 8 * v;
        if at >= rows {
            break;
        }
        let mask = lanes_from(at, rows);
        let out = _mm512_add_pd(first[v], second[v]);
        within &= _mm512_mask_cmp_pd_mask::<_CMP_LE_OQ>(mask, _mm512_abs_pd(out), limit) == mask;
        // SAFETY: `y` holds the whole stride (8 V entries).
        unsafe { _mm512_storeu_pd(y.as_mut_ptr().add(at), out) };
    }
    within
}

/// [`mul_samples_kernel`] for strides up to 32 by explicit 4-lane intrinsics, 8 samples at a
/// time (two registers per accumulator); the same multiplies and adds in
/// the same order, so the same bits.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn mul_samples_avx(m: &ColMajor, x: &[f64], x_stride: usize, n: usize, y: &mut [f64], y_stride: usize) {
    use std::arch::x86_64::*;
    // Every column's samples and every row's results in bounds (checked
    // here, so that the unchecked accesses below hold for any caller).
    check_samples(m, x, x_stride, n, y, y_stride);
    if m.rows == 0 || n == 0 {
        return;
    }
    let whole = n - n % 8;
    for i in 0..m.rows {
        let mut k = 0;
        while k < whole {
            let (mut e0, mut e1, mut o0, mut o1) = (_mm256_setzero_pd(), _mm256_setzero_pd(), _mm256_setzero_pd(), _mm256_setzero_pd());
            let mut j = 0;
            while j + 1 < m.cols {
                let (a0, a1) = (_mm256_set1_pd(m.data[j * m.stride + i]), _mm256_set1_pd(m.data[(j + 1) * m.stride + i]));
                // SAFETY: columns j and j + 1 hold samples k..k + 8 <= n (`check_samples`).
                unsafe {
                    let (p0, p1) = (x.as_ptr().add(j * x_stride + k), x.as_ptr().add((j + 1) * x_stride + k));
                    e0 = _mm256_add_pd(e0, _mm256_mul_pd(a0, _mm256_loadu_pd(p0)));
                    e1 = _mm256_add_pd(e1, _mm256_mul_pd(a0, _mm256_loadu_pd(p0.add(4))));
                    o0 = _mm256_add_pd(o0, _mm256_mul_pd(a1, _mm256_loadu_pd(p1)));
                    o1 = _mm256_add_pd(o1, _mm256_mul_pd(a1, _mm256_loadu_pd(p1.add(4))));
                }
                j += 2;
            }
            if j < m.cols {
                let a0 = _mm256_set1_pd(m.data[j * m.stride + i]);
                // SAFETY: as above.
                unsafe {
                    let p0 = x.as_ptr().add(j * x_stride + k);
                    e0 = _mm256_add_pd(e0, _mm256_mul_pd(a0, _mm256_loadu_pd(p0)));
                    e1 = _mm256_add_pd(e1, _mm256_mul_pd(a0, _mm256_loadu_pd(p0.add(4))));
                }
            }
            // SAFETY: row i holds results k..k + 8 <= n (`check_samples`).
            unsafe {
                let p = y.as_mut_ptr().add(i * y_stride + k);
                _mm256_storeu_pd(p, _mm256_add_pd(e0, o0));
                _mm256_storeu_pd(p.add(4), _mm256_add_pd(e1, o1));
            }
            k += 8;
        }
        for kk in whole..n {
            y[i * y_stride + kk] = sample_row(m, i, x, x_stride, kk);
        }
    }
}

/// [`mul_samples_avx`] 8 lanes wide: 16 samples at a time (two registers
/// per accumulator); the same multiplies and adds in the same order, so
/// the same bits.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn mul_samples_avx512(m: &ColMajor, x: &[f64], x_stride: usize, n: usize, y: &mut [f64], y_stride: usize) {
    use std::arch::x86_64::*;
    // Every column's samples and every row's results in bounds (checked
    // here, so that the unchecked accesses below hold for any caller).
    check_samples(m, x, x_stride, n, y, y_stride);
    if m.rows == 0 || n == 0 {
        return;
    }
    let whole = n - n % 16;
    for i in 0..m.rows {
        let mut k = 0;
        while k < whole {
            let (mut e0, mut e1, mut o0, mut o1) = (_mm512_setzero_pd(), _mm512_setzero_pd(), _mm512_setzero_pd(), _mm512_setzero_pd());
            let mut j = 0;
            while j + 1 < m.cols {
                let (a0, a1) = (_mm512_set1_pd(m.data[j * m.stride + i]), _mm512_set1_pd(m.data[(j + 1) * m.stride + i]));
                // SAFETY: columns j and j + 1 hold samples k..k + 16 <= n (`check_samples`).
                unsafe {
                    let (p0, p1) = (x.as_ptr().add(j * x_stride + k), x.as_ptr().add((j + 1) * x_stride + k));
                    e0 = _mm512_add_pd(e0, _mm512_mul_pd(a0, _mm512_loadu_pd(p0)));
                    e1 = _mm512_add_pd(e1, _mm512_mul_pd(a0, _mm512_loadu_pd(p0.add(8))));
                    o0 = _mm512_add_pd(o0, _mm512_mul_pd(a1, _mm512_loadu_pd(p1)));
                    o1 = _mm512_add_pd(o1, _mm512_mul_pd(a1, _mm512_loadu_pd(p1.add(8))));
                }
                j += 2;
            }
            if j < m.cols {
                let a0 = _mm512_set1_pd(m.data[j * m.stride + i]);
                // SAFETY: as above.
                unsafe {
                    let p0 = x.as_ptr().add(j * x_stride + k);
                    e0 = _mm512_add_pd(e0, _mm512_mul_pd(a0, _mm512_loadu_pd(p0)));
                    e1 = _mm512_add_pd(e1, _mm512_mul_pd(a0, _mm512_loadu_pd(p0.add(8))));
                }
            }
            // SAFETY: row i holds results k..k + 16 <= n (`check_samples`).
            unsafe {
                let p = y.as_mut_ptr().add(i * y_stride + k);
                _mm512_storeu_pd(p, _mm512_add_pd(e0, o0));
                _mm512_storeu_pd(p.add(8), _mm512_add_pd(e1, o1));
            }
            k += 16;
        }
        for kk in whole..n {
            y[i * y_stride + kk] = sample_row(m, i, x, x_stride, kk);
        }
    }
}

/// Row `i` of `M x` for sample `k` of a source-major block, summed as the
/// product kernels sum it (even and odd columns up to stride 32, else one
/// sum).
#[inline(always)]
fn sample_row(m: &ColMajor, i: usize, x: &[f64], x_stride: usize, k: usize) -> f64 {
    if m.stride > 32 {
        // `generic_kernel`'s order: one sum in column order.
        let mut y = 0.0;
        for j in 0..m.cols {
            y += m.data[j * m.stride + i] * x[j * x_stride + k];
        }
        return y;
    }
    let (mut e, mut o) = (0.0, 0.0);
    for j in 0..m.cols {
        let v = m.data[j * m.stride + i] * x[j * x_stride + k];
        if j % 2 == 0 {
            e += v;
        } else {
            o += v;
        }
    }
    e + o
}

/// The portable `mul_samples`: sample by sample.
fn mul_samples_kernel(m: &ColMajor, x: &[f64], x_stride: usize, n: usize, y: &mut [f64], y_stride: usize) {
    check_samples(m, x, x_stride, n, y, y_stride);
    for i in 0..m.rows {
        for k in 0..n {
            y[i * y_stride + k] = sample_row(m, i, x, x_stride, k);
        }
    }
}

/// The kernels for `stride` on `path` (which the CPU must run).
fn kernels(stride: usize, path: Path) -> Kernels {
    macro_rules! pick {
        ($f:ident $(, $g:literal)?) => {
            Kernels { to: $f::<$($g,)? false>, add: $f::<$($g,)? true> }
        };
    }
    #[cfg(target_arch = "x86_64")]
    {
        if path == Path::Avx512 {
            match stride {
                8 => return pick!(avx512_fixed, 1),
                16 => return pick!(avx512_fixed, 2),
                24 => return pick!(avx512_fixed, 3),
                32 => return pick!(avx512_fixed, 4),
                _ => {}
            }
        }
        if path != Path::Portable {
            return match stride {
                4 => pick!(avx_fixed, 1),
                8 => pick!(avx_fixed, 2),
                12 => pick!(avx_fixed, 3),
                16 => pick!(avx_fixed, 4),
                24 => pick!(avx_fixed, 6),
                32 => pick!(avx_fixed, 8),
                _ => pick!(avx_generic),
            };
        }
    }
    let _ = path;
    match stride {
        4 => pick!(fixed, 4),
        8 => pick!(fixed, 8),
        12 => pick!(fixed, 12),
        16 => pick!(fixed, 16),
        24 => pick!(fixed, 24),
        32 => pick!(fixed, 32),
        _ => pick!(generic_kernel),
    }
}

/// [`fixed`] for stride `4 V` by `V` 4-lane AVX registers per accumulator
/// (the same multiplies and adds in the same order, so the same bits;
/// written out because the compiler shuffles and spills `fixed`'s array
/// accumulators instead of keeping them in registers).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn avx_fixed<const V: usize, const ADD: bool>(m: &ColMajor, x: &[f64], y: &mut [f64]) {
    use std::arch::x86_64::*;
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

/// [`fixed`] for stride `8 V` by `V` 8-lane AVX-512 registers per
/// accumulator (the same multiplies and adds in the same order, so the
/// same bits); the last register's rows are stored under a mask.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn avx512_fixed<const V: usize, const ADD: bool>(m: &ColMajor, x: &[f64], y: &mut [f64]) {
    use std::arch::x86_64::*;
    let sums = avx512_sums::<V>(m, x);
    let y = &mut y[..m.rows];
    for (v, sum) in sums.into_iter().enumerate() {
        let at = 8 * v;
        if at >= y.len() {
            break;
        }
        let mask = lanes_from(at, y.len());
        // SAFETY: the mask covers the entries of `y` from `at` (masked
        // lanes are neither read nor written).
        unsafe {
            let p = y.as_mut_ptr().add(at);
            let out = if ADD { _mm512_add_pd(_mm512_maskz_loadu_pd(mask, p), sum) } else { sum };
            _mm512_mask_storeu_pd(p, mask, out);
        }
    }
}

/// The portable loop for any stride, compiled for AVX.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn avx_generic<const ADD: bool>(m: &ColMajor, x: &[f64], y: &mut [f64]) {
    generic_kernel::<ADD>(m, x, y);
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
fn generic_kernel<const ADD: bool>(m: &ColMajor, x: &[f64], y: &mut [f64]) {
    let y = &mut y[..m.rows];
    if !ADD {
        y.fill(0.0);
    }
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
    fn every_path_agrees_with_the_portable_one_bit_for_bit() {
        // (On a CPU without AVX only the portable path runs; the check
        // against the definition below still applies.)
        // Every fixed stride (4, 8, 12, 16, 24, 32) with odd and even column
        // counts, rows that fill the last register and rows that do not, and
        // the generic loop.
        let shapes = [
            (14, 14), (14, 8), (4, 14), (5, 3), (11, 9), (12, 4), (27, 5), (32, 33), (40, 7), (1, 1), (22, 30), (0, 3), (3, 0),
            (8, 5), (16, 16), (15, 2), (24, 7), (17, 6), (9, 1),
        ];
        let paths = Path::available();
        println!("paths on this CPU: {paths:?}");
        for (rows, cols) in shapes {
            let m = faer::Mat::from_fn(rows, cols, |i, j| ((i * 7 + j * 13) % 11) as f64 / 3.0 - 1.7);
            let x: Vec<f64> = (0..cols).map(|j| (j as f64 * 0.37).sin()).collect();
            let portable = ColMajor::from_faer_on(m.as_ref(), Path::Portable);
            // Guards around `y` catch a store past its end.
            let run = |k: &ColMajor, add: bool| {
                let mut y = vec![0.25; rows + 9];
                if add {
                    k.mul_add(&x, &mut y[..rows]);
                } else {
                    y[..rows].fill(7.0);
                    k.mul_to(&x, &mut y[..rows]);
                }
                assert!(y[rows..].iter().all(|v| *v == 0.25), "{rows}x{cols}: written past the end");
                y.truncate(rows);
                y
            };
            let (want_add, want_to) = (run(&portable, true), run(&portable, false));
            for &path in &paths {
                let k = ColMajor::from_faer_on(m.as_ref(), path);
                assert_eq!(k.path, path);
                assert_eq!(run(&k, true), want_add, "mul_add {rows}x{cols} on {path:?}");
                assert_eq!(run(&k, false), want_to, "mul_to {rows}x{cols} on {path:?}");
            }
            for i in 0..rows {
                let want = (0..cols).map(|j| m[(i, j)] * x[j]).sum::<f64>();
                assert!((want_to[i] - want).abs() < 1e-13, "mul_to {rows}x{cols} row {i}");
                assert!((want_add[i] - 0.25 - want).abs() < 1e-13, "mul_add {rows}x{cols} row {i}");
            }
        }
    }

    /// `mul_samples` over a block gives `mul_to`'s bits sample by sample,
    /// on every path, for odd and even column counts.
    #[test]
    fn a_block_of_samples_gives_the_per_sample_bits() {
        for (rows, cols) in [(4, 14), (4, 22), (3, 5), (1, 1), (14, 14), (2, 0), (33, 6), (40, 5)] {
            let m = faer::Mat::from_fn(rows, cols, |i, j| ((i * 5 + j * 3) % 7) as f64 / 3.0 - 0.9);
            let (xs, ys) = (70, 71);
            let x: Vec<f64> = (0..cols * xs).map(|v| (v as f64 * 0.731).sin() * 1e3).collect();
            for (path, n) in Path::available().into_iter().flat_map(|p| [(p, 37), (p, 64), (p, 15), (p, 16)]) {
                let k = ColMajor::from_faer_on(m.as_ref(), path);
                let mut y = vec![f64::NAN; rows * ys];
                k.mul_samples(&x, xs, n, &mut y, ys);
                for s in 0..n {
                    let xk: Vec<f64> = (0..cols).map(|j| x[j * xs + s]).collect();
                    let mut want = vec![0.0; rows];
                    k.mul_to(&xk, &mut want);
                    for i in 0..rows {
                        assert_eq!(y[i * ys + s].to_bits(), want[i].to_bits(), "{rows}x{cols} on {path:?}: row {i}, sample {s}");
                    }
                }
                // Nothing past the block in each row.
                assert!((0..rows).all(|i| y[i * ys + n..(i + 1) * ys].iter().all(|v| v.is_nan())));
            }
        }
    }

    /// The fused step gives the bits of its two products and the verdict
    /// of `slice_all_within`, on every path, for values inside, at and
    /// beyond the bound, NaN and infinities, in every row.
    #[test]
    fn the_fused_step_gives_its_two_products_bits_and_verdict() {
        for (rows, c1, c2) in [(14, 4, 14), (22, 4, 22), (8, 3, 8), (16, 5, 9), (5, 2, 5), (1, 1, 1), (33, 4, 33)] {
            let m1 = faer::Mat::from_fn(rows, c1, |i, j| ((i * 3 + j * 5) % 7) as f64 - 2.5);
            let m2 = faer::Mat::from_fn(rows, c2, |i, j| ((i * 11 + j * 2) % 9) as f64 / 4.0 - 1.0);
            let x1: Vec<f64> = (0..c1).map(|j| (j as f64 * 0.91).cos()).collect();
            for path in Path::available() {
                let (k1, k2) = (ColMajor::from_faer_on(m1.as_ref(), path), ColMajor::from_faer_on(m2.as_ref(), path));
                for (case, x2v) in [(0, 0.3), (1, 1e12), (2, f64::NAN), (3, f64::INFINITY)] {
                    for bad in 0..c2.min(3) {
                        let x2: Vec<f64> = (0..c2).map(|j| if j == bad { x2v } else { (j as f64 * 0.37).sin() }).collect();
                        let mut want = vec![0.5; rows + 4];
                        k1.mul_to(&x1, &mut want[..rows]);
                        k2.mul_add(&x2, &mut want[..rows]);
                        for bound in [1e9, 0.0, want[..rows].iter().fold(0.0f64, |a, v| a.max(v.abs()))] {
                            // The rows' bits and verdict; past the stride
                            // nothing is written, below it only padding.
                            let stride = k1.stride;
                            let mut got = vec![0.5; stride + 4];
                            let within = mul2_to_within_padded(&k1, &x1, &k2, &x2, &mut got[..stride], bound);
                            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                            assert_eq!(bits(&got[..rows]), bits(&want[..rows]), "{rows}x({c1}+{c2}) case {case} on {path:?}");
                            assert_eq!(within, crate::lti::check::slice_all_within(&want[..rows], bound), "{rows}x({c1}+{c2}) case {case} bound {bound} on {path:?}");
                            assert!(got[stride..].iter().all(|&v| v == 0.5), "{rows}x({c1}+{c2}): written past the stride on {path:?}");
                            if case == 0 {
                                assert!(got[rows..stride].iter().all(|&v| v == 0.0 || v == 0.5), "{rows}x({c1}+{c2}) on {path:?}: {:?}", &got[rows..stride]);
                            }
                        }
                    }
                }
            }
        }
    }

    /// A block that does not fit its buffers is refused before any
    /// unchecked access, on every path (and so is a fused step's `y`
    /// shorter than the stride).
    #[test]
    fn a_block_too_long_for_its_buffers_panics() {
        let m = faer::Mat::from_fn(4, 14, |i, j| (i + j) as f64);
        let sq = faer::Mat::from_fn(14, 14, |i, j| (i * j) as f64 * 1e-3);
        for path in Path::available() {
            let s = ColMajor::from_faer_on(sq.as_ref(), path);
            let step = |len: usize| {
                std::panic::catch_unwind(|| {
                    let mut y = vec![0.0; len];
                    mul2_to_within_padded(&s, &[1.0; 14], &s, &[1.0; 14], &mut y, 1e9)
                })
                .is_err()
            };
            assert!(!step(s.stride) && step(s.stride - 1), "{path:?}: stride {}", s.stride);
            let k = ColMajor::from_faer_on(m.as_ref(), path);
            let short = |n: usize, xs: usize, x_len: usize, ys: usize, y_len: usize| {
                std::panic::catch_unwind(|| {
                    let (x, mut y) = (vec![1.0; x_len], vec![0.0; y_len]);
                    k.mul_samples(&x, xs, n, &mut y, ys);
                })
                .is_err()
            };
            assert!(!short(16, 16, 14 * 16, 16, 4 * 16), "{path:?}: fits");
            assert!(short(16, 16, 14 * 16 - 1, 16, 4 * 16), "{path:?}: x one short");
            assert!(short(16, 16, 14 * 16, 16, 3 * 16 + 15), "{path:?}: y one short");
            assert!(short(17, 16, 14 * 17, 16, 4 * 17), "{path:?}: n beyond the stride");
            assert!(short(2, usize::MAX / 4, 64, 2, 8), "{path:?}: overflowing stride");
        }
    }

    /// Every path against the portable reference on the kernel module's
    /// awkward row counts (with odd and even column counts): `mul_to`,
    /// `mul_add`, `mul_samples` on padded sample rows, and the fused step,
    /// bit for bit.
    #[test]
    fn awkward_row_counts_agree_with_the_portable_path() {
        for rows in crate::lti::kernel::AWKWARD_ROWS {
            for cols in [1, 3, 4, 14, 22] {
                let m = faer::Mat::from_fn(rows, cols, |i, j| ((i * 7 + j * 3) % 13) as f64 / 7.0 - 0.8);
                let m2 = faer::Mat::from_fn(rows, rows, |i, j| ((i * 5 + j * 11) % 9) as f64 / 5.0 - 0.75);
                let x: Vec<f64> = (0..cols).map(|j| (j as f64 * 0.53).cos() * 3.0).collect();
                let x2: Vec<f64> = (0..rows).map(|j| (j as f64 * 0.29).sin()).collect();
                let (xs, ys, n) = (40, 41, 37); // padded sample rows
                let xb: Vec<f64> = (0..cols * xs).map(|v| (v as f64 * 0.173).sin()).collect();
                let run = |k: &ColMajor, k2: &ColMajor| {
                    let (mut to, mut add) = (vec![9.0; rows], vec![0.5; rows]);
                    k.mul_to(&x, &mut to);
                    k.mul_add(&x, &mut add);
                    let mut block = vec![f64::NAN; rows * ys];
                    k.mul_samples(&xb, xs, n, &mut block, ys);
                    let mut fused = vec![0.0; k.stride().max(k2.stride())];
                    let within = mul2_to_within_padded(k, &x, k2, &x2, &mut fused, 1e3);
                    fused.truncate(rows);
                    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                    (bits(&to), bits(&add), bits(&block), bits(&fused), within)
                };
                let want = run(&ColMajor::from_faer_on(m.as_ref(), Path::Portable), &ColMajor::from_faer_on(m2.as_ref(), Path::Portable));
                for path in Path::available() {
                    let got = run(&ColMajor::from_faer_on(m.as_ref(), path), &ColMajor::from_faer_on(m2.as_ref(), path));
                    assert!(got == want, "{rows}x{cols} on {path:?}");
                }
                // The reference itself against the definition.
                let mut y = vec![0.0; rows];
                ColMajor::from_faer_on(m.as_ref(), Path::Portable).mul_to(&x, &mut y);
                for (i, yi) in y.iter().enumerate() {
                    let def: f64 = (0..cols).map(|j| m[(i, j)] * x[j]).sum();
                    assert!((yi - def).abs() <= 1e-13 * (1.0 + def.abs()), "{rows}x{cols} row {i}");
                }
            }
        }
    }

    #[test]
    fn the_widest_path_is_the_default() {
        let m = faer::Mat::from_fn(14, 14, |i, j| (i + j) as f64);
        assert_eq!(ColMajor::from_faer(m.as_ref()).path, Path::detect());
        // A path wider than the CPU's falls back to the CPU's.
        assert_eq!(ColMajor::from_faer_on(m.as_ref(), Path::Avx512).path, Path::detect());
    }
}
