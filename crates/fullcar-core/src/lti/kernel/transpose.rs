//! A block of samples from sample-major to source-major: the lean
//! simulation loop keeps each step's state as one row (where the step
//! kernel stores it as whole registers), and the log's block products
//! (`ColMajor::mul_samples`, `OutputBlocks::write_samples`) read each state
//! along the samples. Pure data movement: every path gives the same values.

use super::Path;

/// `dst[j * dst_stride + k] = src[k * src_stride + j]` for the `m` entries
/// `j < m` of the `n` samples `k < n`; nothing else of `dst` is written.
/// On AVX-512F (`path`, clamped to the detected one) in 8 x 8 register
/// blocks, else entry by entry (the portable reference).
///
/// Panics (a caller's bug) if `m > src_stride`, `n > dst_stride`, or a
/// buffer is too short for its rows.
pub(crate) fn transpose(src: &[f64], src_stride: usize, n: usize, m: usize, dst: &mut [f64], dst_stride: usize, path: Path) {
    assert!(m <= src_stride && n <= dst_stride, "transpose: {m} entries in rows of {src_stride}, {n} samples in rows of {dst_stride}");
    if n == 0 || m == 0 {
        return;
    }
    // The last sample's row and the last entry's row end inside the buffers.
    let need = |rows: usize, stride: usize, len: usize| (rows - 1).checked_mul(stride).and_then(|v| v.checked_add(len));
    assert!(
        need(n, src_stride, m).is_some_and(|v| v <= src.len()) && need(m, dst_stride, n).is_some_and(|v| v <= dst.len()),
        "transpose: buffers too short"
    );
    #[cfg(target_arch = "x86_64")]
    if path.at_most_detected() == Path::Avx512 {
        // SAFETY: the detected path is AVX-512F only on a CPU with AVX-512F.
        unsafe { transpose_avx512(src, src_stride, n, m, dst, dst_stride) };
        return;
    }
    let _ = path;
    transpose_portable(src, src_stride, 0, n, m, dst, dst_stride);
}

/// Samples `from..n`, entry by entry.
fn transpose_portable(src: &[f64], src_stride: usize, from: usize, n: usize, m: usize, dst: &mut [f64], dst_stride: usize) {
    for k in from..n {
        for (j, v) in src[k * src_stride..k * src_stride + m].iter().enumerate() {
            dst[j * dst_stride + k] = *v;
        }
    }
}

/// Whole blocks of 8 samples by 8 entries in registers (entries past `m`
/// of the last block are loaded when the rows hold them, never stored);
/// the samples past the last multiple of 8 entry by entry.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn transpose_avx512(src: &[f64], src_stride: usize, n: usize, m: usize, dst: &mut [f64], dst_stride: usize) {
    use std::arch::x86_64::*;
    let whole = n - n % 8;
    for j0 in (0..m).step_by(8) {
        let width = (m - j0).min(8);
        for k0 in (0..whole).step_by(8) {
            let mut r = [_mm512_setzero_pd(); 8];
            for (i, ri) in r.iter_mut().enumerate() {
                let k = k0 + i;
                // SAFETY: a whole register from entry j0 stays within row
                // k's stride, and within the buffer unless k is the last
                // row, which ends at its m-th entry (checked in
                // `transpose`); otherwise only the lanes of entries below m
                // are loaded (masked lanes are not read).
                *ri = unsafe {
                    let p = src.as_ptr().add(k * src_stride + j0);
                    if j0 + 8 <= src_stride && (k + 1 < n || j0 + 8 <= m) {
                        _mm512_loadu_pd(p)
                    } else {
                        _mm512_maskz_loadu_pd(lanes(width), p)
                    }
                };
            }
            // t[2 p], t[2 p + 1]: rows 2 p and 2 p + 1 interleaved (even
            // entries, odd entries).
            let mut t = [_mm512_setzero_pd(); 8];
            for p in 0..4 {
                t[2 * p] = _mm512_unpacklo_pd(r[2 * p], r[2 * p + 1]);
                t[2 * p + 1] = _mm512_unpackhi_pd(r[2 * p], r[2 * p + 1]);
            }
            // u[q] (u[4 + q]): entries q and q + 4 of rows 0..4 (4..8).
            let mut u = [_mm512_setzero_pd(); 8];
            for half in [0, 4] {
                u[half] = _mm512_shuffle_f64x2::<0x88>(t[half], t[half + 2]);
                u[half + 1] = _mm512_shuffle_f64x2::<0x88>(t[half + 1], t[half + 3]);
                u[half + 2] = _mm512_shuffle_f64x2::<0xdd>(t[half], t[half + 2]);
                u[half + 3] = _mm512_shuffle_f64x2::<0xdd>(t[half + 1], t[half + 3]);
            }
            for c in 0..width {
                // Entry c = q or q + 4: the low or high 128-bit lanes of
                // u[q] and u[4 + q].
                let (q, a) = (c % 4, c < 4);
                let col = if a { _mm512_shuffle_f64x2::<0x88>(u[q], u[4 + q]) } else { _mm512_shuffle_f64x2::<0xdd>(u[q], u[4 + q]) };
                // SAFETY: row j0 + c < m of `dst` holds samples k0..k0 + 8 <= n.
                unsafe { _mm512_storeu_pd(dst.as_mut_ptr().add((j0 + c) * dst_stride + k0), col) };
            }
        }
    }
    transpose_portable(src, src_stride, whole, n, m, dst, dst_stride);
}

/// The mask of the first `len.min(8)` lanes.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn lanes(len: usize) -> std::arch::x86_64::__mmask8 {
    if len >= 8 {
        0xff
    } else {
        (1u8 << len) - 1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_path_moves_each_entry_and_nothing_else() {
        for path in Path::available() {
            for (n, m, src_stride) in [(64, 14, 16), (64, 14, 14), (37, 22, 24), (8, 8, 8), (7, 3, 3), (17, 9, 9), (16, 1, 8), (1, 40, 40), (64, 64, 64), (9, 15, 15)] {
                let dst_stride = 64;
                // Distinct values; the source ends at the last row's m-th
                // entry, as the bounds check allows (a read past it would
                // not show in the values: the loads' bounds are argued in
                // the kernel).
                let src: Vec<f64> = (0..(n - 1) * src_stride + m).map(|i| i as f64 + 0.5).collect();
                let sentinel = -7.25;
                let mut dst = vec![sentinel; (m - 1) * dst_stride + n + 3];
                transpose(&src, src_stride, n, m, &mut dst, dst_stride, path);
                for (i, got) in dst.iter().enumerate() {
                    let (j, k) = (i / dst_stride, i % dst_stride);
                    let want = if j < m && k < n { src[k * src_stride + j] } else { sentinel };
                    assert_eq!(got.to_bits(), want.to_bits(), "{path:?} n {n} m {m} stride {src_stride}: dst[{j}][{k}]");
                }
            }
        }
    }

    /// The kernel module's awkward sizes as entries and as samples, with
    /// padded rows on both sides: every path against the portable
    /// reference, bit for bit.
    #[test]
    fn awkward_sizes_agree_with_the_portable_path() {
        let sizes = crate::lti::kernel::AWKWARD_ROWS;
        for m in sizes {
            for n in sizes.into_iter().chain([16, 64]) {
                let (src_stride, dst_stride) = (m + 3, n + 5);
                let src: Vec<f64> = (0..(n - 1) * src_stride + m).map(|i| (i as f64 * 0.77).sin()).collect();
                let run = |path: Path| {
                    let mut dst = vec![-1.5; (m - 1) * dst_stride + n + 2];
                    transpose(&src, src_stride, n, m, &mut dst, dst_stride, path);
                    dst.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
                };
                let want = run(Path::Portable);
                for path in Path::available() {
                    assert!(run(path) == want, "{path:?}: n {n} m {m}");
                }
            }
        }
    }

    #[test]
    #[should_panic(expected = "buffers too short")]
    fn a_short_source_panics() {
        transpose(&[0.0; 10], 4, 3, 4, &mut [0.0; 64 * 4], 64, Path::detect());
    }
}
