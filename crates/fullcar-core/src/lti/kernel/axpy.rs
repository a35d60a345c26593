//! `acc += a v` along a series: the inner loop of the output blocks
//! (`lti::output_blocks`), which extend each output a block of samples at
//! a time by its nonzero terms.

use super::Path;

/// `acc += a * v` over the common length, 4 lanes wide where the detected
/// path has AVX (the same multiply, then add, per entry: the same bits as
/// the portable reference [`axpy_portable`]).
#[inline]
pub(crate) fn axpy(a: f64, v: &[f64], acc: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if Path::detect() != Path::Portable {
        // SAFETY: every path other than the portable one is detected only
        // on a CPU with AVX.
        unsafe { axpy_avx(a, v, acc) };
        return;
    }
    axpy_portable(a, v, acc);
}

/// The portable reference loop compiled for AVX (the compiler vectorises it
/// 4 lanes wide; no FMA is enabled, so it rounds as the reference does).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn axpy_avx(a: f64, v: &[f64], acc: &mut [f64]) {
    axpy_portable(a, v, acc);
}

/// The portable reference: entry by entry.
#[inline(always)]
pub(crate) fn axpy_portable(a: f64, v: &[f64], acc: &mut [f64]) {
    for (y, x) in acc.iter_mut().zip(v) {
        *y += a * x;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The dispatched kernel against the portable reference, bit for bit,
    /// on the kernel module's awkward lengths (and a block's 256), from
    /// offset views as the output blocks pass them; nothing past the
    /// common length is written.
    #[test]
    fn awkward_lengths_agree_with_the_portable_reference() {
        for len in crate::lti::kernel::AWKWARD_ROWS.into_iter().chain([256]) {
            let v: Vec<f64> = (0..len + 3).map(|i| (i as f64 * 0.61).sin() * 1e3).collect();
            for (offset, a) in [(0, 0.37), (1, -2.5e-3), (3, 1e10)] {
                let start: Vec<f64> = (0..len + 2).map(|i| (i as f64 * 0.11).cos()).collect();
                let (mut got, mut want) = (start.clone(), start.clone());
                axpy(a, &v[offset..offset + len], &mut got[..len]);
                axpy_portable(a, &v[offset..offset + len], &mut want[..len]);
                assert!(got.iter().zip(&want).all(|(g, w)| g.to_bits() == w.to_bits()), "len {len} offset {offset}");
                assert_eq!(got[len..], start[len..], "len {len}: written past the end");
                for i in 0..len {
                    assert_eq!(want[i], start[i] + a * v[offset + i]);
                }
            }
        }
    }
}
