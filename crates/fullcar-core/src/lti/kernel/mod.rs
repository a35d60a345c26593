//! Every SIMD kernel of the crate, with its portable reference
//! implementation, behind one dispatch mechanism.
//!
//! The dispatch: [`Path::detect`] decides once per process (a `OnceLock`)
//! which instruction set the kernels use (portable Rust, AVX, AVX-512F);
//! every kernel below is picked from that one cached choice. A kernel that
//! needs AVX or AVX-512F is reached only through a [`Path`] at most the
//! detected one, which is what makes calling it sound.
//!
//! The kernels (each with its portable reference and a test that the two
//! agree on awkward sizes):
//! - [`matvec`]: `y = M x`, `y += M x` on column-major padded matrices
//!   ([`ColMajor`]) for the step loops, the block product over samples and
//!   the fused closed-loop step with its divergence test;
//! - [`transpose`](transpose::transpose): a block of samples from
//!   sample-major to source-major;
//! - [`axpy`](axpy::axpy): `acc += a v` along a series (the output blocks);
//! - [`eliminate`](elimination::eliminate): the Gaussian elimination on the
//!   rows of the augmented systems of `super::augmented`.
//!
//! Every kernel does the same separate multiplies and adds as its portable
//! reference, in the same order, without FMA: the results are the same
//! bits on every path (tested).

pub(crate) mod axpy;
pub(crate) mod matvec;
pub(crate) mod elimination;
pub(crate) mod transpose;

use std::sync::OnceLock;

/// Which instruction set the kernels run (chosen from the CPU's features,
/// once: [`Path::detect`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
#[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
pub(crate) enum Path {
    /// Plain Rust, any target.
    Portable,
    /// 4-lane AVX.
    Avx,
    /// 8-lane AVX-512F (AVX where a kernel has no 8-lane form).
    Avx512,
}

impl Path {
    /// The widest path this CPU runs, detected on the first call and cached
    /// for the process.
    pub fn detect() -> Self {
        static DETECTED: OnceLock<Path> = OnceLock::new();
        *DETECTED.get_or_init(Self::probe)
    }

    /// The CPU feature query behind [`detect`](Self::detect), narrowed by
    /// the environment variable `FULLCAR_KERNEL` (`portable` or `avx`) when
    /// it is set: how BENCHMARKS.md measures what each kernel pays end to
    /// end (any case). A wider or unknown value leaves the detected path; the
    /// variable can only narrow, so it cannot make a kernel unsound. The
    /// crate's unit tests ignore it.
    fn probe() -> Self {
        let detected = Self::probe_cpu();
        // The crate's own tests compare every kernel the CPU runs with its
        // portable reference: a variable left set from a benchmark must not
        // turn them into portable-against-portable.
        if cfg!(test) {
            return detected;
        }
        match std::env::var("FULLCAR_KERNEL").map(|v| v.to_ascii_lowercase()).as_deref() {
            Ok("portable") => Path::Portable,
            Ok("avx") => Path::Avx.min(detected),
            _ => detected,
        }
    }

    /// The widest path the CPU's features allow.
    fn probe_cpu() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx512f") && std::is_x86_feature_detected!("avx") {
                return Path::Avx512;
            }
            if std::is_x86_feature_detected!("avx") {
                return Path::Avx;
            }
        }
        Path::Portable
    }

    /// `self`, or the detected path if `self` is wider than what the CPU
    /// runs (what makes any `Path` value safe to run).
    pub fn at_most_detected(self) -> Self {
        if self as u8 > Self::detect() as u8 {
            Self::detect()
        } else {
            self
        }
    }

    /// Every path this CPU runs, narrowest first (for the tests; from the
    /// CPU's features, not narrowed by `FULLCAR_KERNEL`, so a variable left
    /// set from a benchmark does not empty the kernel tests).
    #[cfg(test)]
    pub fn available() -> Vec<Self> {
        let widest = Self::probe_cpu();
        [Path::Portable, Path::Avx, Path::Avx512].into_iter().filter(|p| *p as u8 <= widest as u8).collect()
    }
}

pub(crate) use matvec::{mul2_to_within_padded, ColMajor};
pub(crate) use transpose::transpose;

/// The row counts the kernel tests run on: single rows, odd rows, one
/// below, at and above a register's 8 lanes, the car's 14 states, its 22
/// sources and its 49 outputs.
#[cfg(test)]
pub(crate) const AWKWARD_ROWS: [usize; 8] = [1, 3, 7, 8, 9, 14, 22, 49];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_choice_is_made_once_and_clamps_wider_paths() {
        assert_eq!(Path::detect(), Path::probe());
        assert_eq!(Path::Avx512.at_most_detected(), Path::detect());
        assert_eq!(Path::Portable.at_most_detected(), Path::Portable);
        assert_eq!(Path::available().last().copied(), Some(Path::detect()));
    }
}
