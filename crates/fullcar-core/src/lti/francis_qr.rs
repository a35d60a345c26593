//! Schur vectors of a real matrix by the Francis double-shift QR algorithm
//! in real arithmetic (LAPACK `dlahqr`: Householder reduction to Hessenberg
//! form, double shifts from the trailing 2x2 block, exceptional shifts,
//! the Ahues-Tisseur deflation criterion).
//!
//! The real quasi-triangular form `A = Q R Q'` has 1x1 blocks and 2x2 blocks
//! (complex pairs, or real pairs split off together); a unitary 2x2
//! rotation per 2x2 block, built from an eigenvector of the block, turns `Q`
//! into the unitary `Z` of a complex Schur form `A = Z T Z^H`, and `R` into
//! `T` (`O(n)` work per block; the subdiagonal entries the rotations leave
//! are rounding level and reported). Real arithmetic makes this several times cheaper
//! than the complex single-shift QR of [`hessenberg_qr`](super::hessenberg_qr),
//! which remains the fallback.

use faer::{Mat, MatRef};
use num_complex::Complex64;

/// Householder reduction of `a` to upper Hessenberg form: returns
/// column-major `(H, Q)` with `a = Q H Q'`.
pub(crate) fn hessenberg_real(a: MatRef<'_, f64>) -> (Vec<f64>, Vec<f64>) {
    hessenberg_acc(a, true)
}

/// [`hessenberg_real`]; `Q` is left as the identity unless `accumulate`.
fn hessenberg_acc(a: MatRef<'_, f64>, accumulate: bool) -> (Vec<f64>, Vec<f64>) {
    let n = a.nrows();
    // column by column (no integer division per entry)
    let mut h: Vec<f64> = Vec::with_capacity(n * n);
    for j in 0..n {
        h.extend(a.col(j).iter().copied());
    }
    let mut z = vec![0.0f64; n * n];
    z.iter_mut().step_by(n + 1).for_each(|d| *d = 1.0);
    let mut v: Vec<f64> = Vec::with_capacity(n);
    let mut w = vec![0.0f64; n];
    for k in 0..n.saturating_sub(2) {
        let xnorm = (k + 1..n).map(|i| h[i + k * n] * h[i + k * n]).sum::<f64>().sqrt();
        if xnorm == 0.0 {
            continue;
        }
        let x0 = h[k + 1 + k * n];
        v.clear();
        v.extend((k + 1..n).map(|i| h[i + k * n]));
        v[0] += if x0 >= 0.0 { xnorm } else { -xnorm }; // v = x + sign(x0) ||x|| e1
        let vn = v.iter().map(|c| c * c).sum::<f64>().sqrt();
        v.iter_mut().for_each(|c| *c /= vn);
        // H <- P H P with P = I - 2 v v' on indices k+1..n; Z <- Z P.
        // (columns j < k are zero in rows k+1..n: P leaves them unchanged)
        for j in k..n {
            let col = &mut h[j * n + k + 1..(j + 1) * n];
            let dot = 2.0 * v.iter().zip(col.iter()).map(|(a, b)| a * b).sum::<f64>();
            col.iter_mut().zip(&v).for_each(|(ht, vt)| *ht -= vt * dot);
        }
        for m in [&mut h, &mut z].into_iter().take(if accumulate { 2 } else { 1 }) {
            w.iter_mut().for_each(|x| *x = 0.0);
            for (t, vt) in v.iter().enumerate() {
                let col = &m[(k + 1 + t) * n..(k + 2 + t) * n];
                w.iter_mut().zip(col).for_each(|(wi, mi)| *wi += mi * vt);
            }
            for (t, vt) in v.iter().enumerate() {
                let f = 2.0 * vt;
                let col = &mut m[(k + 1 + t) * n..(k + 2 + t) * n];
                col.iter_mut().zip(&w).for_each(|(mi, wi)| *mi -= wi * f);
            }
        }
        for i in k + 2..n {
            h[i + k * n] = 0.0;
        }
    }
    (h, z)
}

/// Column-major square matrix view for the iteration.
struct Sq<'a> {
    n: usize,
    v: &'a mut [f64],
}

impl Sq<'_> {
    #[inline(always)]
    fn get(&self, i: usize, j: usize) -> f64 {
        self.v[i + j * self.n]
    }
    #[inline(always)]
    fn set(&mut self, i: usize, j: usize, x: f64) {
        self.v[i + j * self.n] = x;
    }
    /// `M <- M (I - tau u u')` on columns `k..k + u.len()` (u[0] = 1), rows `rows`.
    #[inline(always)]
    fn reflect_cols(&mut self, k: usize, v2: f64, v3: Option<f64>, t1: f64, rows: std::ops::Range<usize>) {
        let n = self.n;
        match v3 {
            Some(v3) => {
                let (a, rest) = self.v[k * n..].split_at_mut(n);
                let (b, c) = rest.split_at_mut(n);
                // zipped slices: no bounds check per row (vectorisable)
                let (a, b, c) = (&mut a[rows.clone()], &mut b[rows.clone()], &mut c[rows]);
                for ((a, b), c) in a.iter_mut().zip(b.iter_mut()).zip(c.iter_mut()) {
                    let sum = *a + v2 * *b + v3 * *c;
                    *a -= sum * t1;
                    *b -= sum * t1 * v2;
                    *c -= sum * t1 * v3;
                }
            }
            None => {
                let (a, b) = self.v[k * n..].split_at_mut(n);
                let (a, b) = (&mut a[rows.clone()], &mut b[rows]);
                for (a, b) in a.iter_mut().zip(b.iter_mut()) {
                    let sum = *a + v2 * *b;
                    *a -= sum * t1;
                    *b -= sum * t1 * v2;
                }
            }
        }
    }
}

/// LAPACK `dlarfg` for `[alpha; x]`: returns `(beta, tau)` and overwrites
/// `x` with `v` such that `(I - tau [1; v][1; v]') [alpha; x] = [beta; 0]`.
fn householder(alpha: f64, x: &mut [f64]) -> (f64, f64) {
    // one square root on the iteration's critical path (|x|^2 enters r^2
    // directly); the scaled hypot only where r^2 leaves the safe range
    let xx = x.iter().map(|t| t * t).sum::<f64>();
    if xx == 0.0 {
        return (alpha, 0.0);
    }
    let r2 = alpha * alpha + xx;
    let r = if (1e-280..=1e280).contains(&r2) { r2.sqrt() } else { alpha.hypot(xx.sqrt()) };
    let beta = -r.copysign(alpha);
    let tau = (beta - alpha) / beta;
    let f = 1.0 / (alpha - beta);
    x.iter_mut().for_each(|t| *t *= f);
    (beta, tau)
}

/// A complex Schur form `a = Z T Z^H` of the real square `a`: returns
/// `(T, Z, lower)` where `lower` is the largest subdiagonal entry the 2x2
/// rotations left in `T` (rounding level, discarded), or `None` if the
/// iteration did not converge.
pub(crate) fn schur(a: MatRef<'_, f64>) -> Option<(Mat<Complex64>, Mat<Complex64>, f64)> {
    let (hv, zv) = real_schur(a)?;
    Some(complexify(a.nrows(), &hv, &zv))
}

/// The real Schur form `a = Q R Q'` of the real square `a`: column-major
/// `(R, Q)`, `R` upper quasi-triangular (entries below the first
/// subdiagonal exactly zero; a nonzero subdiagonal entry `R[k+1, k]` marks
/// the 2x2 block at `k`, whose neighbours' subdiagonal entries are zero),
/// `Q` orthogonal; `None` if the iteration did not converge.
pub(crate) fn real_schur(a: MatRef<'_, f64>) -> Option<(Vec<f64>, Vec<f64>)> {
    let n = a.nrows();
    let (mut hv, mut zv) = hessenberg_real(a);
    if !francis(&mut Sq { n, v: &mut hv }, Some(&mut Sq { n, v: &mut zv })) {
        return None;
    }
    for j in 0..n {
        for i in j + 2..n {
            hv[i + j * n] = 0.0;
        }
    }
    Some((hv, zv))
}

/// The complex Schur form `(T, Z, lower)` of [`schur`] from the real one
/// `(R, Q)` of [`real_schur`] (column-major, `n x n`).
pub(crate) fn complexify(n: usize, hv: &[f64], zv: &[f64]) -> (Mat<Complex64>, Mat<Complex64>, f64) {
    let mut t = Mat::from_fn(n, n, |i, j| Complex64::new(if i <= j + 1 { hv[i + j * n] } else { 0.0 }, 0.0));
    let mut z = Mat::from_fn(n, n, |i, j| Complex64::new(zv[i + j * n], 0.0));
    // triangularise each remaining 2x2 block by a unitary rotation
    // W = [[u1, -conj(u2)], [u2, conj(u1)]] whose first column is an
    // eigenvector of the block: T <- W^H T W, Z <- Z W
    let mut lower = 0.0f64;
    let mut k = 0;
    while k + 1 < n {
        let c = hv[k + 1 + k * n];
        if c == 0.0 {
            k += 1;
            continue;
        }
        let (a11, b, d) = (hv[k + k * n], hv[k + (k + 1) * n], hv[k + 1 + (k + 1) * n]);
        let half = 0.5 * (a11 - d);
        let disc = half * half + b * c;
        let root = if disc >= 0.0 { Complex64::new(disc.sqrt(), 0.0) } else { Complex64::new(0.0, (-disc).sqrt()) };
        // for a real pair, the root of larger magnitude relative to the mean
        let sign = if disc >= 0.0 && half < 0.0 { -1.0 } else { 1.0 };
        let lambda = Complex64::new(0.5 * (a11 + d), 0.0) + root * sign;
        // (b, lambda - a11) and (lambda - d, c) are both eigenvectors: take the longer
        let (x1, x2) = (Complex64::new(b, 0.0), lambda - a11);
        let (y1, y2) = (lambda - d, Complex64::new(c, 0.0));
        let (nx, ny) = (x1.norm_sqr() + x2.norm_sqr(), y1.norm_sqr() + y2.norm_sqr());
        let (u1, u2, nu) = if nx >= ny { (x1, x2, nx.sqrt()) } else { (y1, y2, ny.sqrt()) };
        if nu > 0.0 {
            let (u1, u2) = (u1 / nu, u2 / nu);
            let (row1, row2) = t.as_mut().two_rows_mut(k, k + 1);
            for (p, q) in row1.iter_mut().zip(row2.iter_mut()).skip(k) {
                let (pv, qv) = (*p, *q);
                *p = u1.conj() * pv + u2.conj() * qv;
                *q = u1 * qv - u2 * pv;
            }
            for (m, rows) in [(&mut t, k + 2), (&mut z, n)] {
                let (c1, c2) = m.as_mut().two_cols_mut(k, k + 1);
                for (p, q) in c1.iter_mut().zip(c2.iter_mut()).take(rows) {
                    let (pv, qv) = (*p, *q);
                    *p = pv * u1 + qv * u2;
                    *q = qv * u1.conj() - pv * u2.conj();
                }
            }
        }
        lower = lower.max(t[(k + 1, k)].norm());
        t[(k + 1, k)] = Complex64::new(0.0, 0.0);
        k += 2;
    }
    (t, z, lower)
}

/// The eigenvalues of the real square `a` from its quasi-triangular form
/// (conjugate pairs exactly conjugate, positive imaginary part first), or
/// `None` if the iteration did not converge.
pub(crate) fn eigenvalues(a: MatRef<'_, f64>) -> Option<Vec<Complex64>> {
    let n = a.nrows();
    let (mut hv, _) = hessenberg_acc(a, false);
    if !francis(&mut Sq { n, v: &mut hv }, None) {
        return None;
    }
    Some(quasi_eigenvalues(n, &hv))
}

/// The eigenvalues of a column-major quasi-triangular `n x n` `h` (as
/// [`eigenvalues`] orders them: block by block, conjugate pairs with the
/// positive imaginary part first).
pub(crate) fn quasi_eigenvalues(n: usize, hv: &[f64]) -> Vec<Complex64> {
    let h = |i: usize, j: usize| hv[i + j * n];
    let mut out = Vec::with_capacity(n);
    let mut k = 0;
    while k < n {
        if k + 1 == n || h(k + 1, k) == 0.0 {
            out.push(Complex64::new(h(k, k), 0.0));
            k += 1;
            continue;
        }
        out.extend(block_eigenvalues([h(k, k), h(k, k + 1), h(k + 1, k), h(k + 1, k + 1)]));
        k += 2;
    }
    out
}

/// The two eigenvalues of the 2x2 block `[[a11, b], [c, d]]`.
pub(crate) fn block_eigenvalues([a11, b, c, d]: [f64; 4]) -> [Complex64; 2] {
    let (mean, half) = (0.5 * (a11 + d), 0.5 * (a11 - d));
    let disc = half * half + b * c;
    if disc >= 0.0 {
        // larger-magnitude root first, the other from the determinant
        let l1 = mean + disc.sqrt().copysign(mean);
        let l2 = if l1 != 0.0 { (a11 * d - b * c) / l1 } else { mean - disc.sqrt() };
        [Complex64::new(l1, 0.0), Complex64::new(l2, 0.0)]
    } else {
        let im = (-disc).sqrt();
        [Complex64::new(mean, im), Complex64::new(mean, -im)]
    }
}

/// `dlahqr` on the Hessenberg `h`, leaving it quasi-triangular: with `z`
/// (`wantt = wantz = true`) the whole of `h` is updated and the
/// transformations are accumulated into `z`; without, only the active block
/// (eigenvalues only). `false` if not converged.
fn francis(h: &mut Sq<'_>, mut z: Option<&mut Sq<'_>>) -> bool {
    let n = h.n;
    if n == 0 {
        return true;
    }
    let ulp = f64::EPSILON;
    let smlnum = f64::MIN_POSITIVE * (n as f64 / ulp);
    let itmax = 30 * n.max(10);
    let (dat1, dat2, kexsh) = (0.75, -0.4375, 10);
    let mut kdefl = 0usize;
    let mut i = n - 1;
    loop {
        let mut l = 0usize;
        let mut converged = false;
        for _its in 0..=itmax {
            // look for a single small subdiagonal element
            let mut k = i;
            while k > l {
                let hk = h.get(k, k - 1).abs();
                if hk <= smlnum {
                    break;
                }
                let mut tst = h.get(k - 1, k - 1).abs() + h.get(k, k).abs();
                if tst == 0.0 {
                    if k >= 2 {
                        tst += h.get(k - 1, k - 2).abs();
                    }
                    if k + 1 < n {
                        tst += h.get(k + 1, k).abs();
                    }
                }
                if hk <= ulp * tst {
                    let ab = hk.max(h.get(k - 1, k).abs());
                    let ba = hk.min(h.get(k - 1, k).abs());
                    let dkk = h.get(k, k).abs();
                    let diff = (h.get(k - 1, k - 1) - h.get(k, k)).abs();
                    let (aa, bb) = (dkk.max(diff), dkk.min(diff));
                    let s = aa + ab;
                    if ba * (ab / s) <= smlnum.max(ulp * (bb * (aa / s))) {
                        break;
                    }
                }
                k -= 1;
            }
            l = k;
            if l > 0 {
                h.set(l, l - 1, 0.0);
            }
            if l + 1 >= i {
                converged = true;
                break;
            }
            kdefl += 1;
            let (h11, h12, h21, h22);
            if kdefl % (2 * kexsh) == 0 {
                let s = h.get(i, i - 1).abs() + h.get(i - 1, i - 2).abs();
                h11 = dat1 * s + h.get(i, i);
                (h12, h21, h22) = (dat2 * s, s, h11);
            } else if kdefl % kexsh == 0 {
                let s = h.get(l + 1, l).abs() + h.get(l + 2, l + 1).abs();
                h11 = dat1 * s + h.get(l, l);
                (h12, h21, h22) = (dat2 * s, s, h11);
            } else {
                (h11, h21, h12, h22) = (h.get(i - 1, i - 1), h.get(i, i - 1), h.get(i - 1, i), h.get(i, i));
            }
            let s = h11.abs() + h12.abs() + h21.abs() + h22.abs();
            let (rt1r, rt1i, rt2r, rt2i) = if s == 0.0 {
                (0.0, 0.0, 0.0, 0.0)
            } else {
                let (h11, h12, h21, h22) = (h11 / s, h12 / s, h21 / s, h22 / s);
                let tr = (h11 + h22) / 2.0;
                let det = (h11 - tr) * (h22 - tr) - h12 * h21;
                let rtdisc = det.abs().sqrt();
                if det >= 0.0 {
                    (tr * s, rtdisc * s, tr * s, -rtdisc * s)
                } else {
                    let (r1, r2) = (tr + rtdisc, tr - rtdisc);
                    let r = if (r1 - h22).abs() <= (r2 - h22).abs() { r1 * s } else { r2 * s };
                    (r, 0.0, r, 0.0)
                }
            };
            // look for two consecutive small subdiagonal elements
            let mut m = i - 2;
            let mut v = [0.0f64; 3];
            loop {
                let h21s = h.get(m + 1, m);
                let s = (h.get(m, m) - rt2r).abs() + rt2i.abs() + h21s.abs();
                let h21s = h21s / s;
                v[0] = h21s * h.get(m, m + 1) + (h.get(m, m) - rt1r) * ((h.get(m, m) - rt2r) / s) - rt1i * (rt2i / s);
                v[1] = h21s * (h.get(m, m) + h.get(m + 1, m + 1) - rt1r - rt2r);
                v[2] = h21s * h.get(m + 2, m + 1);
                let s = v[0].abs() + v[1].abs() + v[2].abs();
                v.iter_mut().for_each(|t| *t /= s);
                if m == l {
                    break;
                }
                let h00 = h.get(m, m - 1).abs() * (v[1].abs() + v[2].abs());
                let h01 = v[0].abs() * (h.get(m - 1, m - 1).abs() + h.get(m, m).abs() + h.get(m + 1, m + 1).abs());
                if h00 <= ulp * h01 {
                    break;
                }
                m -= 1;
            }
            // double-shift QR step
            for k in m..i {
                let nr = 3.min(i - k + 1);
                if k > m {
                    for (t, vt) in v.iter_mut().enumerate().take(nr) {
                        *vt = h.get(k + t, k - 1);
                    }
                }
                let (beta, t1) = householder(v[0], &mut v[1..nr]);
                v[0] = beta;
                if k > m {
                    h.set(k, k - 1, beta);
                    h.set(k + 1, k - 1, 0.0);
                    if k + 1 < i {
                        h.set(k + 2, k - 1, 0.0);
                    }
                } else if m > l {
                    let x = h.get(k, k - 1);
                    h.set(k, k - 1, x * (1.0 - t1));
                }
                let v2 = v[1];
                let v3 = if nr == 3 { Some(v[2]) } else { None };
                // rows k..k+nr, columns k..=i2
                let (i1, i2) = if z.is_some() { (0, n - 1) } else { (l, i) };
                let cols = h.v[k * n..(i2 + 1) * n].chunks_exact_mut(n);
                match v3 {
                    Some(v3) => {
                        for col in cols {
                            let x = &mut col[k..k + 3];
                            let sum = x[0] + v2 * x[1] + v3 * x[2];
                            x[0] -= sum * t1;
                            x[1] -= sum * t1 * v2;
                            x[2] -= sum * t1 * v3;
                        }
                    }
                    None => {
                        for col in cols {
                            let x = &mut col[k..k + 2];
                            let sum = x[0] + v2 * x[1];
                            x[0] -= sum * t1;
                            x[1] -= sum * t1 * v2;
                        }
                    }
                }
                // columns k..k+nr, rows 0..min(k+3, i)+1
                let last = if nr == 3 { (k + 3).min(i) } else { i };
                h.reflect_cols(k, v2, v3, t1, i1..last + 1);
                if let Some(z) = z.as_deref_mut() {
                    z.reflect_cols(k, v2, v3, t1, 0..n);
                }
            }
        }
        if !converged {
            return false;
        }
        // a 1x1 (l == i) or 2x2 (l == i - 1) block has split off; 2x2
        // blocks are triangularised later in complex arithmetic
        kdefl = 0;
        if l < 2 {
            break;
        }
        i = l - 1;
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `Z` unitary, `Z^H A Z` upper triangular to rounding, and its diagonal
    /// equal to faer's eigenvalues (an independent implementation).
    fn check(a: &Mat<f64>) {
        check_tol(a, 1e-10);
    }

    /// [`check`] with the eigenvalue tolerance relative to `||A||` given (a
    /// defective eigenvalue of multiplicity `m` is only accurate to `eps^(1/m)`).
    fn check_tol(a: &Mat<f64>, eig_tol: f64) {
        let n = a.nrows();
        let (t_own, z, own_lower) = schur(a.as_ref()).expect("converges");
        let ac = Mat::from_fn(n, n, |i, j| Complex64::new(a[(i, j)], 0.0));
        let unit = (z.adjoint() * &z - Mat::<Complex64>::identity(n, n)).norm_l2();
        assert!(unit < 1e-14 * (n.max(1) as f64), "n={n}: unitarity {unit:e}");
        let t = z.adjoint() * &ac * &z;
        let scale = a.norm_l2().max(1e-300);
        let lower = (0..n).flat_map(|j| (j + 1..n).map(move |i| (i, j))).map(|(i, j)| t[(i, j)].norm()).fold(0.0, f64::max);
        assert!(lower < 1e-14 * scale, "n={n}: lower part {lower:e} of {a:?}");
        // the returned T is that form: upper triangular, close to Z^H A Z
        assert!(own_lower < 1e-14 * scale, "n={n}: {own_lower:e}");
        let lower_own = (0..n).flat_map(|j| (j + 1..n).map(move |i| (i, j))).map(|(i, j)| t_own[(i, j)].norm()).fold(0.0, f64::max);
        assert!(lower_own == 0.0);
        let diff = (&t_own - &t).norm_l2();
        assert!(diff < 1e-13 * scale.max(1e-300) * (n.max(1) as f64), "n={n}: |T - Z^H A Z| = {diff:e}");
        if n > 0 {
            let want = a.eigenvalues().unwrap();
            let diag: Vec<Complex64> = (0..n).map(|i| t[(i, i)]).collect();
            let only = eigenvalues(a.as_ref()).expect("converges");
            for (i, l) in only.iter().enumerate() {
                assert!(l.im == 0.0 || (l.im > 0.0 && only[i + 1] == l.conj()) || (i > 0 && only[i - 1] == l.conj()), "{only:?}");
            }
            for got in [diag, only] {
                // greedy nearest matching (sorting is unstable for close eigenvalues)
                let mut free = want.clone();
                for g in &got {
                    let (idx, dist) = free.iter().enumerate().map(|(k, w)| (k, (g - w).norm())).fold((0, f64::INFINITY), |b, c| if c.1 < b.1 { c } else { b });
                    assert!(dist < eig_tol * scale, "n={n}: eigenvalue {g} vs {want:?}");
                    free.swap_remove(idx);
                }
            }
        }
    }

    #[test]
    fn small_and_structured_matrices() {
        use faer::mat;
        check(&Mat::zeros(0, 0));
        check(&mat![[3.0]]);
        check(&Mat::zeros(3, 3));
        check(&Mat::identity(4, 4));
        check(&mat![[1.0, 2.0], [3.0, 4.0]]); // real pair in one 2x2 block
        check(&mat![[0.0, 1.0], [-1.0, 0.0]]); // +-i
        check(&mat![[1.0, 1e6], [-1e-6, 1.0]]); // badly scaled complex pair
        check(&mat![[0.0, 1.0], [0.0, 0.0]]); // Jordan block
        // companion matrix of (s + 1)^4 (fourfold eigenvalue) and a rotation-like block
        check_tol(&mat![[-4.0, -6.0, -4.0, -1.0], [1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]], 1e-3);
        check(&Mat::from_fn(6, 6, |i, j| if j == (i + 1) % 6 { 1.0 } else { 0.0 })); // cyclic shift: roots of unity
    }

    #[test]
    fn hamiltonian_like_and_random() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for n in [3, 5, 8, 14, 28, 50] {
            let a = Mat::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0));
            check(&a);
            // [[A, -G], [-Q, -A']] with G, Q symmetric: eigenvalues in +-pairs
            let g = &a * a.transpose();
            let h = Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
                (true, true) => a[(i, j)],
                (true, false) => -g[(i, j - n)],
                (false, true) => -g[(i - n, j)] * 0.1,
                (false, false) => -a[(j - n, i - n)],
            });
            check(&h);
        }
    }
}
