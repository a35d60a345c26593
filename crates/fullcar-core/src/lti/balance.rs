//! Diagonal scaling of the state for the Riccati solvers.
//!
//! [`balance`] is the Parlett-Reinsch iteration (LAPACK `dgebal` without
//! permutations): powers of 2 `e` such that `E^-1 M E` has row and column
//! norms of similar size. For a Riccati problem the state scaling `x = D x~`
//! transforms `A~ = D^-1 A D`, `B~ = D^-1 B`, `G~ = D^-1 G D^-1`,
//! `Q~ = D Q D`, i.e. the Hamiltonian by the symplectic similarity
//! `diag(D, D^-1)`; [`state_scaling`] balances the Hamiltonian
//! `[[A, -G], [-Q, -A']]` in general and takes the symplectic part
//! `d_i = sqrt(e_i / e_{n+i})` rounded to a power of 2. The solution maps
//! back as `X = D^-1 X~ D^-1`.
//!
//! ```
//! use faer::mat;
//! use fullcar_core::lti::balance::balance;
//!
//! let d = balance(mat![[1.0, 1e6], [1e-6, 1.0]].as_ref());
//! assert!((d[1] / d[0] - 2f64.powi(-20)).abs() < 1e-3 * d[1] / d[0]);
//! ```

use faer::{Mat, MatRef};

/// Parlett-Reinsch balancing of a square `m`: returns `e` (powers of 2)
/// such that `E^-1 M E` (`E = diag(e)`) has balanced off-diagonal row and
/// column norms. Rows/columns with no off-diagonal entries keep `e_i = 1`.
pub fn balance(m: MatRef<'_, f64>) -> Vec<f64> {
    let n = m.nrows().min(m.ncols());
    // |m| column-major (w[i + j n] = |m_ij|) and row-major (wt[j + i n]), so
    // that both the column and the row sums run over contiguous slices
    let mut w = vec![0.0f64; n * n];
    let mut wt = vec![0.0f64; n * n];
    for j in 0..n {
        for (i, v) in m.col(j).iter().take(n).enumerate() {
            w[i + j * n] = v.abs();
            wt[j + i * n] = v.abs();
        }
    }
    // off-diagonal sum of a row or column (four partial sums: a single
    // chain of dependent adds made this loop latency-bound)
    let off_sum = |v: &[f64], i: usize| sum4(&v[..i]) + sum4(&v[i + 1..]);
    let mut e = vec![1.0f64; n];
    for _sweep in 0..100 {
        let mut done = true;
        for i in 0..n {
            let c = off_sum(&w[i * n..(i + 1) * n], i);
            let r = off_sum(&wt[i * n..(i + 1) * n], i);
            if c == 0.0 || r == 0.0 || !(c + r).is_finite() {
                continue;
            }
            let (s, mut cc, mut f) = (c + r, c, 1.0f64);
            while cc < r / 2.0 && f < 1e150 {
                f *= 2.0;
                cc *= 4.0;
            }
            while cc >= 2.0 * r && f > 1e-150 {
                f /= 2.0;
                cc /= 4.0;
            }
            if (cc + r) / f < 0.95 * s {
                done = false;
                e[i] *= f;
                // row i / f, column i * f (the diagonal entry keeps its value)
                for j in 0..n {
                    w[i + j * n] /= f;
                    wt[j + i * n] /= f;
                }
                for j in 0..n {
                    w[j + i * n] *= f;
                    wt[i + j * n] *= f;
                }
            }
        }
        if done {
            break;
        }
    }
    e
}

/// `sum v` by four interleaved partial sums (a fixed order).
fn sum4(v: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let mut chunks = v.chunks_exact(4);
    for c in &mut chunks {
        for (a, x) in acc.iter_mut().zip(c) {
            *a += x;
        }
    }
    for (a, x) in acc.iter_mut().zip(chunks.remainder()) {
        *a += x;
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3])
}

/// The symplectic state scaling `d` (powers of 2) for the problem
/// `(A, G, Q)`, see the module docs.
pub fn state_scaling(a: MatRef<'_, f64>, g: MatRef<'_, f64>, q: MatRef<'_, f64>) -> Vec<f64> {
    let n = a.nrows();
    let e = balance(hamiltonian(a, g, q).as_ref());
    (0..n).map(|i| (0.5 * (e[i] / e[n + i]).log2()).round().exp2()).collect()
}

/// The Hamiltonian `[[A, -G], [-Q, -A']]`.
pub(crate) fn hamiltonian(a: MatRef<'_, f64>, g: MatRef<'_, f64>, q: MatRef<'_, f64>) -> Mat<f64> {
    let n = a.nrows();
    Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
        (true, true) => a[(i, j)],
        (true, false) => -g[(i, j - n)],
        (false, true) => -q[(i - n, j)],
        (false, false) => -a[(j - n, i - n)],
    })
}
