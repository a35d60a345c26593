//! The continuous Lyapunov equation `R Y + Y R' = -C` for an upper
//! quasi-triangular `R` (a real Schur form: 1x1 blocks and 2x2 blocks on
//! the diagonal) and symmetric `C`, in real arithmetic (Bartels-Stewart,
//! as LAPACK `dtrsyl` / SLICOT `SB03MY`).
//!
//! Column blocks of `Y` are solved from the last one; `Y` is symmetric, so
//! for column block `J` only the row blocks `I <= J` are solved, the rows
//! below taken from the column blocks already solved. Each block
//! `R_II Z + Z R_JJ' = F` is a linear system of size 1, 2 or 4
//! (`(I (x) R_II + R_JJ (x) I) vec Z = vec F`), solved by Gaussian
//! elimination with complete pivoting; a pivot `<= tol` means the equation
//! is singular and returns the pair of eigenvalues `lambda_i` of `R_II`,
//! `lambda_j` of `R_JJ` with the smallest `|lambda_i + lambda_j|`.

use crate::lti::francis_qr::block_eigenvalues;
use num_complex::Complex64;

/// The diagonal blocks `(start, size)` of the column-major quasi-triangular
/// `n x n` `r`: a nonzero `r[k+1, k]` starts a 2x2 block. `None` if two
/// consecutive subdiagonal entries are nonzero (not a real Schur form).
pub(crate) fn diagonal_blocks(n: usize, r: &[f64]) -> Option<Vec<(usize, usize)>> {
    let mut out = Vec::with_capacity(n);
    let mut k = 0;
    while k < n {
        if k + 1 < n && r[k + 1 + k * n] != 0.0 {
            if k + 2 < n && r[k + 2 + (k + 1) * n] != 0.0 {
                return None;
            }
            out.push((k, 2));
            k += 2;
        } else {
            out.push((k, 1));
            k += 1;
        }
    }
    Some(out)
}

/// Solves `R Y + Y R' = -C` (see the module docs) for `R` with the diagonal
/// `blocks` of [`diagonal_blocks`]; only the upper triangle of `C` is read.
/// Returns `Y` column-major, or the eigenvalue pair of a zero pivot.
pub(crate) fn solve(
    n: usize,
    r: &[f64],
    blocks: &[(usize, usize)],
    c: &[f64],
    tol: f64,
) -> std::result::Result<Vec<f64>, (Complex64, Complex64)> {
    let mut y = vec![0.0f64; n * n];
    // right-hand sides of the current column block, n x 2 column-major
    let mut f = vec![0.0f64; 2 * n];
    for (bj, &(j0, q)) in blocks.iter().enumerate().rev() {
        let jend = j0 + q;
        for jj in j0..jend {
            // rows below the block from symmetry: y[k, jj] = y[jj, k]
            for k in jend..n {
                y[k + jj * n] = y[jj + k * n];
            }
            let fc = &mut f[(jj - j0) * n..(jj - j0) * n + jend];
            for (i, fi) in fc.iter_mut().enumerate() {
                // upper triangle of the symmetric C
                *fi = -if i <= jj { c[i + jj * n] } else { c[jj + i * n] };
            }
            // - sum_{k >= jend} (y[i, k] r[jj, k] + r[i, k] y[k, jj])
            for k in jend..n {
                let (w, ykj) = (r[jj + k * n], y[k + jj * n]);
                let (yk, rk) = (&y[k * n..k * n + jend], &r[k * n..k * n + jend]);
                for ((fi, yik), rik) in fc.iter_mut().zip(yk).zip(rk) {
                    *fi -= w * yik + rik * ykj;
                }
            }
        }
        let s = block(r, n, j0, q);
        for &(i0, p) in blocks[..=bj].iter().rev() {
            let rii = block(r, n, i0, p);
            let mut rhs = [0.0f64; 4];
            for cc in 0..q {
                for a in 0..p {
                    rhs[a + cc * p] = f[i0 + a + cc * n];
                }
            }
            let z = small_sylvester(&rii, p, &s, q, rhs, tol).ok_or_else(|| closest_pair(&rii, p, &s, q))?;
            for cc in 0..q {
                for a in 0..p {
                    y[i0 + a + (j0 + cc) * n] = z[a + cc * p];
                }
                // f[0..i0, cc] -= R[0..i0, I] z[:, cc]
                let fc = &mut f[cc * n..cc * n + i0];
                for a in 0..p {
                    let za = z[a + cc * p];
                    let rc = &r[(i0 + a) * n..(i0 + a) * n + i0];
                    fc.iter_mut().zip(rc).for_each(|(fi, ri)| *fi -= ri * za);
                }
            }
        }
    }
    Ok(y)
}

/// The `size x size` diagonal block at `k0` as a column-major 2x2 array.
fn block(r: &[f64], n: usize, k0: usize, size: usize) -> [f64; 4] {
    if size == 1 {
        [r[k0 + k0 * n], 0.0, 0.0, 0.0]
    } else {
        [r[k0 + k0 * n], r[k0 + 1 + k0 * n], r[k0 + (k0 + 1) * n], r[k0 + 1 + (k0 + 1) * n]]
    }
}

/// Eigenvalues of a column-major block of [`block`].
fn eig(b: &[f64; 4], size: usize) -> Vec<Complex64> {
    if size == 1 {
        vec![Complex64::new(b[0], 0.0)]
    } else {
        block_eigenvalues([b[0], b[2], b[1], b[3]]).to_vec()
    }
}

/// The eigenvalue pair of the blocks with the smallest `|lambda_i + lambda_j|`.
fn closest_pair(rii: &[f64; 4], p: usize, s: &[f64; 4], q: usize) -> (Complex64, Complex64) {
    let (li, lj) = (eig(rii, p), eig(s, q));
    let mut best = (li[0], lj[0]);
    for &a in &li {
        for &b in &lj {
            if (a + b).norm() < (best.0 + best.1).norm() {
                best = (a, b);
            }
        }
    }
    best
}

/// Solves `A Z + Z S' = F` for `A` `p x p`, `S` `q x q` (`p, q <= 2`,
/// column-major 2x2 arrays), `F` `p x q` column-major in `f`: the
/// `pq x pq` system `(I (x) A + S (x) I) vec Z = vec F` by Gaussian
/// elimination with complete pivoting. `None` if a pivot is `<= tol`.
fn small_sylvester(a: &[f64; 4], p: usize, s: &[f64; 4], q: usize, f: [f64; 4], tol: f64) -> Option<[f64; 4]> {
    match (p, q) {
        (1, 1) => {
            let pivot = a[0] + s[0];
            (pivot.abs() > tol).then(|| [f[0] / pivot, 0.0, 0.0, 0.0])
        }
        // A + s I
        (2, 1) => solve2([a[0] + s[0], a[1], a[2], a[3] + s[0]], [f[0], f[1]], tol).map(|z| [z[0], z[1], 0.0, 0.0]),
        // a I + S: (Z S')_c = sum_c2 s[c, c2] z_c2
        (1, 2) => solve2([a[0] + s[0], s[1], s[2], a[0] + s[3]], [f[0], f[1]], tol).map(|z| [z[0], z[1], 0.0, 0.0]),
        _ => {
            // With B = S' (trace t, determinant d, B^2 = t B - d I by
            // Cayley-Hamilton): A F + F (t I - B) = (A^2 + t A + d I) Z,
            // a 2x2 solve. M = A^2 + t A + d I is singular exactly when the
            // 4x4 system is (lambda(A) = -lambda(S)); when M is not well
            // conditioned, the 4x4 elimination decides (and reports a zero pivot).
            let (t, d) = (s[0] + s[3], s[0] * s[3] - s[1] * s[2]);
            let b = [s[0], s[2], s[1], s[3]]; // S', column-major
            let m = add(mul(a, a), [a[0] * t + d, a[1] * t, a[2] * t, a[3] * t + d]);
            let tb = [t - b[0], -b[1], -b[2], t - b[3]];
            let rhs = add(mul(a, &f), mul(&f, &tb));
            let det = m[0] * m[3] - m[1] * m[2];
            let big = m.iter().fold(0.0f64, |x, v| x.max(v.abs()));
            // det M is the product of the four sums lambda(A) + lambda(S),
            // each at most kb in modulus: the smallest is > tol when
            // |det M| > tol kb^3 (the 4x4 elimination's pivot threshold).
            let max_abs = |x: &[f64; 4]| x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let kb = 2.0 * (max_abs(a) + max_abs(s));
            if det.abs() > 1e-3 * big * big && det.abs() > tol * kb * kb * kb {
                let inv = 1.0 / det;
                let z0 = [(m[3] * rhs[0] - m[2] * rhs[1]) * inv, (m[0] * rhs[1] - m[1] * rhs[0]) * inv];
                let z1 = [(m[3] * rhs[2] - m[2] * rhs[3]) * inv, (m[0] * rhs[3] - m[1] * rhs[2]) * inv];
                return Some([z0[0], z0[1], z1[0], z1[1]]);
            }
            // row a1 + 2 c1, column a2 + 2 c2: delta(c1, c2) A[a1, a2] + delta(a1, a2) S[c1, c2]
            let mut k = [[0.0f64; 4]; 4];
            for (row, kr) in k.iter_mut().enumerate() {
                let (a1, c1) = (row % 2, row / 2);
                for (col, v) in kr.iter_mut().enumerate() {
                    let (a2, c2) = (col % 2, col / 2);
                    *v = if c1 == c2 { a[a1 + 2 * a2] } else { 0.0 } + if a1 == a2 { s[c1 + 2 * c2] } else { 0.0 };
                }
            }
            gauss(k, f, tol)
        }
    }
}

/// Column-major 2x2 product.
#[inline(always)]
fn mul(x: &[f64; 4], y: &[f64; 4]) -> [f64; 4] {
    [x[0] * y[0] + x[2] * y[1], x[1] * y[0] + x[3] * y[1], x[0] * y[2] + x[2] * y[3], x[1] * y[2] + x[3] * y[3]]
}

#[inline(always)]
fn add(x: [f64; 4], y: [f64; 4]) -> [f64; 4] {
    [x[0] + y[0], x[1] + y[1], x[2] + y[2], x[3] + y[3]]
}

/// The column-major 2x2 system `K z = f`: Cramer's rule when `K` is well
/// conditioned, else [`gauss`] (which decides singularity).
#[inline(always)]
fn solve2(k: [f64; 4], f: [f64; 2], tol: f64) -> Option<[f64; 2]> {
    let det = k[0] * k[3] - k[1] * k[2];
    let big = k.iter().fold(0.0f64, |x, v| x.max(v.abs()));
    // sigma_min(K) >= |det| / sigma_max >= |det| / (2 big): above tol, as
    // `gauss` would require of its pivots.
    if det.abs() > 1e-3 * big * big && det.abs() > 2.0 * tol * big {
        let inv = 1.0 / det;
        return Some([(k[3] * f[0] - k[2] * f[1]) * inv, (k[0] * f[1] - k[1] * f[0]) * inv]);
    }
    gauss([[k[0], k[2]], [k[1], k[3]]], f, tol)
}

/// `K x = b` (`M x M`) by Gaussian elimination with complete pivoting;
/// `None` if a pivot is `<= tol`.
#[inline(always)]
fn gauss<const M: usize>(mut k: [[f64; M]; M], mut rhs: [f64; M], tol: f64) -> Option<[f64; M]> {
    let mut perm = [0usize; M]; // unknown perm[j] sits in column j
    for (j, p) in perm.iter_mut().enumerate() {
        *p = j;
    }
    for step in 0..M {
        let (mut pr, mut pc, mut best) = (step, step, -1.0f64);
        for (i, row) in k.iter().enumerate().skip(step) {
            for (j, v) in row.iter().enumerate().skip(step) {
                if v.abs() > best {
                    (pr, pc, best) = (i, j, v.abs());
                }
            }
        }
        if !(best > tol) {
            return None;
        }
        k.swap(step, pr);
        rhs.swap(step, pr);
        if pc != step {
            for row in k.iter_mut() {
                row.swap(step, pc);
            }
            perm.swap(step, pc);
        }
        let inv = 1.0 / k[step][step];
        let pivot_row = k[step];
        for i in step + 1..M {
            let l = k[i][step] * inv;
            for j in step..M {
                k[i][j] -= l * pivot_row[j];
            }
            rhs[i] -= l * rhs[step];
        }
    }
    let mut x = [0.0f64; M];
    for i in (0..M).rev() {
        let mut v = rhs[i];
        for j in i + 1..M {
            v -= k[i][j] * x[j];
        }
        x[i] = v / k[i][i];
    }
    let mut z = [0.0f64; M];
    for j in 0..M {
        z[perm[j]] = x[j];
    }
    Some(z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::linalg::solvers::Solve;
    use faer::Mat;
    use rand::{Rng, SeedableRng};

    /// A random upper quasi-triangular `R` with the given block sizes:
    /// 2x2 blocks `[[a, b], [-c, a]]` (`b c > 0`, a complex pair `a +- i
    /// sqrt(bc)`) or with real eigenvalues, shifted to `Re < 0`.
    fn quasi(rng: &mut impl Rng, sizes: &[usize]) -> (usize, Vec<f64>) {
        let n: usize = sizes.iter().sum();
        let mut r = vec![0.0f64; n * n];
        for j in 0..n {
            for i in 0..j {
                r[i + j * n] = rng.random_range(-1.0..1.0);
            }
        }
        let mut k = 0;
        for &s in sizes {
            if s == 1 {
                r[k + k * n] = rng.random_range(-3.0..-0.1);
            } else {
                let a = rng.random_range(-3.0..-0.1);
                let (b, c) = (rng.random_range(0.2..2.0), rng.random_range(0.2..2.0));
                r[k + k * n] = a;
                r[k + 1 + (k + 1) * n] = a + rng.random_range(-0.1..0.1);
                r[k + (k + 1) * n] = b;
                r[k + 1 + k * n] = -c;
            }
            k += s;
        }
        (n, r)
    }

    /// Independent reference: the dense Kronecker system
    /// `(I (x) R + R (x) I) vec Y = -vec C` solved by faer's LU.
    fn kronecker(n: usize, r: &[f64], c: &[f64]) -> Vec<f64> {
        let m = n * n;
        let k = Mat::from_fn(m, m, |row, col| {
            let (i, j) = (row % n, row / n);
            let (a, b) = (col % n, col / n);
            let mut v = 0.0;
            if j == b {
                v += r[i + a * n];
            }
            if i == a {
                v += r[j + b * n];
            }
            v
        });
        let rhs = Mat::from_fn(m, 1, |row, _| -c[row]);
        let x = k.partial_piv_lu().solve(&rhs);
        (0..m).map(|i| x[(i, 0)]).collect()
    }

    #[test]
    fn matches_the_kronecker_solve_with_complex_pairs() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for sizes in [vec![1], vec![2], vec![2, 1], vec![1, 2, 2, 1], vec![2, 2, 1, 2, 1, 1, 2]] {
            let (n, r) = quasi(&mut rng, &sizes);
            let g = Mat::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0));
            let cm = &g * g.transpose();
            let c: Vec<f64> = (0..n * n).map(|k| cm[(k % n, k / n)]).collect();
            let blocks = diagonal_blocks(n, &r).unwrap();
            assert_eq!(blocks.iter().map(|b| b.1).collect::<Vec<_>>(), sizes);
            let y = solve(n, &r, &blocks, &c, 1e-13).unwrap();
            let want = kronecker(n, &r, &c);
            let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let err = y.iter().zip(&want).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            assert!(err < 1e-12 * scale, "sizes {sizes:?}: {err:e} vs {scale:e}");
        }
    }

    /// Analytic case: `R = [[a, w], [-w, a]]` (`a +- i w`), `C = I`:
    /// `Y = I / (-2a)` (R + R' = 2a I).
    #[test]
    fn rotation_block_analytic() {
        let (a, w) = (-0.5, 3.0);
        let r = [a, -w, w, a];
        let c = [1.0, 0.0, 0.0, 1.0];
        let y = solve(2, &r, &[(0, 2)], &c, 1e-13).unwrap();
        for (got, want) in y.iter().zip([1.0, 0.0, 0.0, 1.0]) {
            assert!((got - want).abs() < 1e-14, "{y:?}");
        }
    }

    /// `+- i w` (a pair on the imaginary axis) makes the equation singular:
    /// the error names a pair with `lambda_i + lambda_j = 0`.
    #[test]
    fn imaginary_pair_is_singular() {
        let r = [0.0, -2.0, 2.0, 0.0];
        let (li, lj) = solve(2, &r, &[(0, 2)], &[1.0, 0.0, 0.0, 1.0], 1e-13).unwrap_err();
        assert!((li + lj).norm() < 1e-14 && (li.im.abs() - 2.0).abs() < 1e-14, "{li} {lj}");
        let (li, lj) = solve(1, &[0.0], &[(0, 1)], &[1.0], 1e-13).unwrap_err();
        assert_eq!((li, lj), (Complex64::new(0.0, 0.0), Complex64::new(0.0, 0.0)));
    }

    #[test]
    fn a_tiny_block_whose_eigenvalue_sums_are_below_tol_is_singular() {
        // eigenvalues -1e-14 +- 1e-13 i: every sum lambda_i + lambda_j is
        // below tol = 1e-12, yet the 2x2 blocks are well conditioned
        // relative to their own size (the closed forms must not decide).
        let r = [-1e-14, -1e-13, 1e-13, -1e-14];
        assert!(solve(2, &r, &[(0, 2)], &[1.0, 0.0, 0.0, 1.0], 1e-12).is_err());
        // the same block scaled up is solved
        let r: Vec<f64> = r.iter().map(|v| v * 1e14).collect();
        assert!(solve(2, &r, &[(0, 2)], &[1.0, 0.0, 0.0, 1.0], 1e-12).is_ok());
    }

    #[test]
    fn consecutive_subdiagonals_are_not_a_schur_form() {
        let r = [1.0, 1.0, 0.0, 1.0, 1.0, 1.0, 0.0, 1.0, 1.0];
        assert!(diagonal_blocks(3, &r).is_none());
    }
}
