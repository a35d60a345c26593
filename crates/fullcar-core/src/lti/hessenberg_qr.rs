//! Complex Schur form by Householder reduction to Hessenberg form and the
//! single-shift complex QR algorithm (Wilkinson shifts, exceptional shifts
//! every 10 iterations without deflation, as LAPACK `zlahqr`).
//!
//! Used by [`complex_schur`](crate::lti::complex_schur); on `n <= 120`
//! matrices its `O(n^3)` cost is negligible.

use faer::Mat;
use num_complex::Complex64;

type C = Complex64;

/// Overwrites `h` with `T` and returns `Z` such that `h_in = Z T Z^H`,
/// or `None` if the iteration did not converge.
pub(crate) fn schur_in_place(h: &mut Mat<C>) -> Option<Mat<C>> {
    let n = h.nrows();
    let mut z = Mat::<C>::identity(n, n);
    hessenberg(h, &mut z);
    let norm = h.norm_l2();
    let eps = f64::EPSILON;
    let zero = C::new(0.0, 0.0);
    let mut hi = n.saturating_sub(1);
    let (mut its, mut total) = (0usize, 0usize);
    while hi > 0 {
        // Look for a negligible subdiagonal entry in the active block.
        let mut l = hi;
        while l > 0 {
            let s = h[(l - 1, l - 1)].l1_norm() + h[(l, l)].l1_norm();
            let s = if s == 0.0 { norm } else { s };
            if h[(l, l - 1)].l1_norm() <= eps * s {
                h[(l, l - 1)] = zero;
                break;
            }
            l -= 1;
        }
        if l == hi {
            hi -= 1;
            its = 0;
            continue;
        }
        its += 1;
        total += 1;
        if total > 100 * n.max(10) {
            return None;
        }
        let shift = if its % 10 == 0 {
            h[(hi, hi)] + C::new(0.75 * h[(hi, hi - 1)].re.abs(), 0.0)
        } else {
            wilkinson(h[(hi - 1, hi - 1)], h[(hi - 1, hi)], h[(hi, hi - 1)], h[(hi, hi)])
        };
        sweep(h, &mut z, l, hi, shift);
    }
    for j in 0..n {
        for i in j + 1..n {
            h[(i, j)] = zero;
        }
    }
    Some(z)
}

/// The eigenvalue of `[[a, b], [c, d]]` closer to `d`.
fn wilkinson(a: C, b: C, c: C, d: C) -> C {
    let half = (a - d) * 0.5;
    let disc = (half * half + b * c).sqrt();
    let (m1, m2) = ((a + d) * 0.5 + disc, (a + d) * 0.5 - disc);
    if (m1 - d).norm() <= (m2 - d).norm() { m1 } else { m2 }
}

/// Givens rotation `G = [[c, s], [-conj(s), c]]` with `G [x; y] = [r; 0]`.
fn givens(x: C, y: C) -> (f64, C) {
    let (ax, ay) = (x.norm(), y.norm());
    if ay == 0.0 {
        return (1.0, C::new(0.0, 0.0));
    }
    if ax == 0.0 {
        return (0.0, y.conj() / ay);
    }
    let r = ax.hypot(ay);
    (ax / r, (x / ax) * y.conj() / r)
}

/// `H <- G H G^H` on rows/columns `k, k + 1`, `Z <- Z G^H`.
fn rotate(h: &mut Mat<C>, z: &mut Mat<C>, k: usize, c: f64, s: C, col0: usize, row1: usize) {
    let n = h.nrows();
    for j in col0..n {
        let (x, y) = (h[(k, j)], h[(k + 1, j)]);
        h[(k, j)] = x * c + s * y;
        h[(k + 1, j)] = -s.conj() * x + y * c;
    }
    for (m, rows) in [(h, row1), (z, n)] {
        for i in 0..rows {
            let (x, y) = (m[(i, k)], m[(i, k + 1)]);
            m[(i, k)] = x * c + s.conj() * y;
            m[(i, k + 1)] = -s * x + y * c;
        }
    }
}

/// One implicit single-shift QR sweep on the active block `l..=hi`.
fn sweep(h: &mut Mat<C>, z: &mut Mat<C>, l: usize, hi: usize, shift: C) {
    for k in l..hi {
        let (x, y) = if k == l { (h[(l, l)] - shift, h[(l + 1, l)]) } else { (h[(k, k - 1)], h[(k + 1, k - 1)]) };
        let (c, s) = givens(x, y);
        let col0 = if k == l { k } else { k - 1 };
        rotate(h, z, k, c, s, col0, (k + 3).min(hi + 1).max(k + 2));
        if k > l {
            h[(k + 1, k - 1)] = C::new(0.0, 0.0);
        }
    }
}

/// Householder reduction to upper Hessenberg form, accumulated into `z`.
fn hessenberg(h: &mut Mat<C>, z: &mut Mat<C>) {
    let n = h.nrows();
    for k in 0..n.saturating_sub(2) {
        let xnorm = (k + 1..n).map(|i| h[(i, k)].norm_sqr()).sum::<f64>().sqrt();
        if xnorm == 0.0 {
            continue;
        }
        let x0 = h[(k + 1, k)];
        let phase = if x0.norm() > 0.0 { x0 / x0.norm() } else { C::new(1.0, 0.0) };
        let mut v: Vec<C> = (k + 1..n).map(|i| h[(i, k)]).collect();
        v[0] += phase * xnorm; // v = x + e^{i arg x0} ||x|| e1
        let vn = v.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt();
        v.iter_mut().for_each(|c| *c /= vn);
        // H <- P H P with P = I - 2 v v^H on indices k+1..n; Z <- Z P.
        for j in 0..n {
            let dot: C = (0..v.len()).map(|t| v[t].conj() * h[(k + 1 + t, j)]).sum();
            for t in 0..v.len() {
                h[(k + 1 + t, j)] -= v[t] * dot * 2.0;
            }
        }
        for m in [&mut *h, &mut *z] {
            for i in 0..n {
                let dot: C = (0..v.len()).map(|t| m[(i, k + 1 + t)] * v[t]).sum();
                for t in 0..v.len() {
                    m[(i, k + 1 + t)] -= dot * v[t].conj() * 2.0;
                }
            }
        }
        for i in k + 2..n {
            h[(i, k)] = C::new(0.0, 0.0);
        }
    }
}
