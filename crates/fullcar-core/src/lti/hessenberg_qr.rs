//! Complex Schur form by Householder reduction to Hessenberg form and the
//! single-shift complex QR algorithm (Wilkinson shifts, exceptional shifts
//! every 10 iterations without deflation, as LAPACK `zlahqr`).
//!
//! Used by [`complex_schur_cplx`](crate::lti::complex_schur_cplx), and by
//! [`complex_schur`](crate::lti::complex_schur) as the fallback of the real
//! Francis QR; on `n <= 120`
//! matrices its `O(n^3)` cost is negligible. The work is done on flat
//! column-major buffers (no per-entry bounds-checked 2-D indexing); a real
//! input is reduced to Hessenberg form in real arithmetic; rotations avoid
//! `hypot` unless the entries are near the overflow/underflow range.

use faer::Mat;
use num_complex::Complex64;

type C = Complex64;

/// A square column-major buffer.
struct Sq {
    n: usize,
    v: Vec<C>,
}

impl std::ops::Index<(usize, usize)> for Sq {
    type Output = C;
    #[inline(always)]
    fn index(&self, (i, j): (usize, usize)) -> &C {
        &self.v[i + j * self.n]
    }
}

impl std::ops::IndexMut<(usize, usize)> for Sq {
    #[inline(always)]
    fn index_mut(&mut self, (i, j): (usize, usize)) -> &mut C {
        &mut self.v[i + j * self.n]
    }
}

impl Sq {
    fn from_mat(m: &Mat<C>) -> Self {
        let n = m.nrows();
        Sq { n, v: crate::lti::dense::col_major_vec(m.as_ref()) }
    }

    fn to_mat(&self) -> Mat<C> {
        Mat::from_fn(self.n, self.n, |i, j| self[(i, j)])
    }

    /// Columns `k` and `k + 1`, rows `0..rows`.
    #[inline(always)]
    fn two_cols(&mut self, k: usize, rows: usize) -> (&mut [C], &mut [C]) {
        let n = self.n;
        let (a, b) = self.v.split_at_mut((k + 1) * n);
        (&mut a[k * n..k * n + rows], &mut b[..rows])
    }
}

/// Overwrites `h` with `T` and returns `Z` such that `h_in = Z T Z^H`,
/// or `None` if the iteration did not converge.
pub(crate) fn schur_in_place(h_mat: &mut Mat<C>) -> Option<Mat<C>> {
    let n = h_mat.nrows();
    let real = (0..n).all(|j| (0..n).all(|i| h_mat[(i, j)].im == 0.0));
    let (mut h, mut z) = if real { hessenberg_real(h_mat) } else { hessenberg(h_mat) };
    let norm = h.v.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt();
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
        sweep(&mut h, &mut z, l, hi, shift);
    }
    for j in 0..n {
        for i in j + 1..n {
            h[(i, j)] = zero;
        }
    }
    *h_mat = h.to_mat();
    Some(z.to_mat())
}

/// Principal square root (`Re >= 0`) without the polar form.
fn csqrt(z: C) -> C {
    let r = z.norm();
    if r == 0.0 {
        return C::new(0.0, 0.0);
    }
    let t = (0.5 * (r + z.re.abs())).sqrt();
    if z.re >= 0.0 {
        C::new(t, z.im / (2.0 * t))
    } else {
        C::new(z.im.abs() / (2.0 * t), t.copysign(z.im))
    }
}

/// The eigenvalue of `[[a, b], [c, d]]` closer to `d`.
fn wilkinson(a: C, b: C, c: C, d: C) -> C {
    let half = (a - d) * 0.5;
    let disc = csqrt(half * half + b * c);
    let (m1, m2) = ((a + d) * 0.5 + disc, (a + d) * 0.5 - disc);
    if (m1 - d).norm_sqr() <= (m2 - d).norm_sqr() { m1 } else { m2 }
}

/// Squared magnitudes in this range are computed without overflow or
/// harmful underflow.
const SAFE_SQ: std::ops::RangeInclusive<f64> = 1e-280..=1e280;

/// Givens rotation `G = [[c, s], [-conj(s), c]]` with `G [x; y] = [r; 0]`.
fn givens(x: C, y: C) -> (f64, C) {
    let (ax2, ay2) = (x.norm_sqr(), y.norm_sqr());
    if SAFE_SQ.contains(&ax2) && SAFE_SQ.contains(&ay2) {
        let (ax, r) = (ax2.sqrt(), (ax2 + ay2).sqrt());
        return (ax / r, x * y.conj() / (ax * r));
    }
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
fn rotate(h: &mut Sq, z: &mut Sq, k: usize, c: f64, s: C, col0: usize, row1: usize) {
    let n = h.n;
    let sc = s.conj();
    for j in col0..n {
        let (x, y) = (h[(k, j)], h[(k + 1, j)]);
        h[(k, j)] = x * c + s * y;
        h[(k + 1, j)] = y * c - sc * x;
    }
    for (m, rows) in [(h, row1), (z, n)] {
        let (ck, ck1) = m.two_cols(k, rows);
        for (x, y) in ck.iter_mut().zip(ck1.iter_mut()) {
            let (xv, yv) = (*x, *y);
            *x = xv * c + sc * yv;
            *y = yv * c - s * xv;
        }
    }
}

/// One implicit single-shift QR sweep on the active block `l..=hi`.
fn sweep(h: &mut Sq, z: &mut Sq, l: usize, hi: usize, shift: C) {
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

/// Householder reduction of a complex `a` to upper Hessenberg form `H`,
/// with `Z` accumulated: `a = Z H Z^H`.
fn hessenberg(a: &Mat<C>) -> (Sq, Sq) {
    let mut h = Sq::from_mat(a);
    let n = h.n;
    let mut z = Sq::from_mat(&Mat::<C>::identity(n, n));
    let mut v: Vec<C> = Vec::with_capacity(n);
    for k in 0..n.saturating_sub(2) {
        let xnorm = (k + 1..n).map(|i| h[(i, k)].norm_sqr()).sum::<f64>().sqrt();
        if xnorm == 0.0 {
            continue;
        }
        let x0 = h[(k + 1, k)];
        let phase = if x0.norm() > 0.0 { x0 / x0.norm() } else { C::new(1.0, 0.0) };
        v.clear();
        v.extend((k + 1..n).map(|i| h[(i, k)]));
        v[0] += phase * xnorm; // v = x + e^{i arg x0} ||x|| e1
        let vn = v.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt();
        v.iter_mut().for_each(|c| *c /= vn);
        // H <- P H P with P = I - 2 v v^H on indices k+1..n; Z <- Z P.
        for j in 0..n {
            let col = &mut h.v[j * n + k + 1..(j + 1) * n];
            let dot: C = v.iter().zip(col.iter()).map(|(vt, ht)| vt.conj() * ht).sum::<C>() * 2.0;
            col.iter_mut().zip(&v).for_each(|(ht, vt)| *ht -= vt * dot);
        }
        for m in [&mut h, &mut z] {
            let mut w = vec![C::new(0.0, 0.0); n];
            for (t, vt) in v.iter().enumerate() {
                let col = &m.v[(k + 1 + t) * n..(k + 2 + t) * n];
                w.iter_mut().zip(col).for_each(|(wi, mi)| *wi += mi * vt);
            }
            for (t, vt) in v.iter().enumerate() {
                let f = vt.conj() * 2.0;
                let col = &mut m.v[(k + 1 + t) * n..(k + 2 + t) * n];
                col.iter_mut().zip(&w).for_each(|(mi, wi)| *mi -= wi * f);
            }
        }
        for i in k + 2..n {
            h[(i, k)] = C::new(0.0, 0.0);
        }
    }
    (h, z)
}

/// [`hessenberg`] in real arithmetic for a matrix with zero imaginary part.
fn hessenberg_real(a: &Mat<C>) -> (Sq, Sq) {
    let n = a.nrows();
    let (h, z) = super::francis_qr::hessenberg_real(Mat::from_fn(n, n, |i, j| a[(i, j)].re).as_ref());
    let cx = |v: Vec<f64>| Sq { n, v: v.into_iter().map(|x| C::new(x, 0.0)).collect() };
    (cx(h), cx(z))
}
