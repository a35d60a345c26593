//! Schur, Lyapunov and Riccati solvers checked against independent references:
//! analytic solutions, Kronecker-product dense solves and residuals computed
//! here from the equations.

use faer::linalg::solvers::Solve;
use faer::{mat, Mat, MatRef};
use fullcar::lti::*;
use fullcar::Error;
use num_complex::Complex64;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn rand_mat(rng: &mut ChaCha8Rng, r: usize, c: usize) -> Mat<f64> {
    Mat::from_fn(r, c, |_, _| rng.random_range(-1.0..1.0))
}

/// A random matrix shifted so that its eigenvalues have real part <= -margin.
fn stable_mat(rng: &mut ChaCha8Rng, n: usize, margin: f64) -> Mat<f64> {
    let mut a = rand_mat(rng, n, n);
    let ev = a.eigenvalues().unwrap();
    let shift = ev.iter().map(|l| l.re).fold(f64::MIN, f64::max) + margin;
    for i in 0..n {
        a[(i, i)] -= shift;
    }
    a
}

fn cplx(a: MatRef<'_, f64>) -> Mat<Complex64> {
    Mat::from_fn(a.nrows(), a.ncols(), |i, j| Complex64::new(a[(i, j)], 0.0))
}

fn rel(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> f64 {
    (a - b).norm_l2() / b.norm_l2().max(1e-300)
}

// ---------------------------------------------------------------- Schur

#[test]
fn schur_is_unitary_similarity_and_reorders() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for n in [1, 2, 3, 5, 8, 13, 21, 40] {
        let a = rand_mat(&mut rng, n, n);
        let ac = cplx(a.as_ref());
        let mut s = complex_schur(a.as_ref()).unwrap();
        for round in 0..2 {
            let z = &s.z;
            let unit = (z.adjoint() * z - Mat::<Complex64>::identity(n, n)).norm_l2();
            assert!(unit < 1e-13 * n as f64, "n={n}: ||Z^H Z - I|| = {unit:e}");
            let back = (z * &s.t * z.adjoint() - &ac).norm_l2() / ac.norm_l2();
            assert!(back < 1e-12, "n={n} round {round}: ||Z T Z^H - A|| / ||A|| = {back:e}");
            for j in 0..n {
                for i in j + 1..n {
                    assert_eq!(s.t[(i, j)], Complex64::new(0.0, 0.0));
                }
            }
            if round == 0 {
                let before = s.eigenvalues();
                let want = before.iter().filter(|l| l.re > 0.0).count();
                let k = s.reorder(|l| l.re > 0.0);
                assert_eq!(k, want);
                let after = s.eigenvalues();
                assert!(after[..k].iter().all(|l| l.re > 0.0));
                assert!(after[k..].iter().all(|l| l.re <= 0.0));
                // The eigenvalues are the same multiset (compare sorted).
                let key = |l: &Complex64| (l.re * 1e9).round() as i64 * 1_000_000 + (l.im * 1e3).round() as i64;
                let mut b: Vec<i64> = before.iter().map(key).collect();
                let mut c: Vec<i64> = after.iter().map(key).collect();
                b.sort();
                c.sort();
                assert_eq!(b, c);
            }
        }
    }
}

#[test]
fn schur_eigenvalues_match_faer() {
    let a = mat![[0.0, 1.0, 0.0], [-4.0, -0.4, 0.0], [0.0, 0.0, 3.0]];
    let s = complex_schur(a.as_ref()).unwrap();
    let mut ev = s.eigenvalues();
    ev.sort_by(|x, y| x.im.partial_cmp(&y.im).unwrap());
    // analytic: -0.2 +- i sqrt(4 - 0.04), 3
    let w = (4.0f64 - 0.04).sqrt();
    assert!((ev[0] - Complex64::new(-0.2, -w)).norm() < 1e-13);
    assert!((ev[1] - Complex64::new(3.0, 0.0)).norm() < 1e-13);
    assert!((ev[2] - Complex64::new(-0.2, w)).norm() < 1e-13);
}

// ---------------------------------------------------------------- Lyapunov

/// Kronecker reference: (I (x) A + A (x) I) vec X = -vec Q (resp. (A (x) A - I)).
fn kron_lyap(a: MatRef<'_, f64>, q: MatRef<'_, f64>, discrete: bool) -> Mat<f64> {
    let n = a.nrows();
    let m = Mat::from_fn(n * n, n * n, |r, c| {
        let (i, j, k, l) = (r % n, r / n, c % n, c / n); // X[i,j] row, X[k,l] column
        if discrete {
            a[(i, k)] * a[(j, l)] - if r == c { 1.0 } else { 0.0 }
        } else {
            (if j == l { a[(i, k)] } else { 0.0 }) + (if i == k { a[(j, l)] } else { 0.0 })
        }
    });
    let rhs = Mat::from_fn(n * n, 1, |r, _| -q[(r % n, r / n)]);
    let v = m.partial_piv_lu().solve(&rhs);
    Mat::from_fn(n, n, |i, j| v[(i + j * n, 0)])
}

fn rand_sym(rng: &mut ChaCha8Rng, n: usize) -> Mat<f64> {
    let g = rand_mat(rng, n, n);
    &g * g.transpose()
}

#[test]
fn lyap_random_matches_kronecker_and_residual() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for n in 1..=30 {
        let a = stable_mat(&mut rng, n, 0.1);
        let q = rand_sym(&mut rng, n);
        let s = lyap(a.as_ref(), q.as_ref()).unwrap();
        let r = (&a * &s.x + &s.x * a.transpose() + &q).norm_l2()
            / (2.0 * a.norm_l2() * s.x.norm_l2() + q.norm_l2());
        assert!(r < 1e-12, "n={n}: residual {r:e}");
        assert!((r - s.residual).abs() < 1e-13);
        if n <= 10 {
            let xr = kron_lyap(a.as_ref(), q.as_ref(), false);
            assert!(rel(s.x.as_ref(), xr.as_ref()) < 1e-9, "n={n}: vs Kronecker {:e}", rel(s.x.as_ref(), xr.as_ref()));
        }
    }
}

#[test]
fn dlyap_random_matches_kronecker_and_residual() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    for n in 1..=30 {
        let mut a = rand_mat(&mut rng, n, n);
        let rho = a.eigenvalues().unwrap().iter().map(|l| l.norm()).fold(0.0, f64::max);
        a = a * faer::Scale(0.9 / rho);
        let q = rand_sym(&mut rng, n);
        let s = dlyap(a.as_ref(), q.as_ref()).unwrap();
        let r = (&a * &s.x * a.transpose() - &s.x + &q).norm_l2()
            / ((a.norm_l2().powi(2) + 1.0) * s.x.norm_l2() + q.norm_l2());
        assert!(r < 1e-12, "n={n}: residual {r:e}");
        if n <= 10 {
            let xr = kron_lyap(a.as_ref(), q.as_ref(), true);
            assert!(rel(s.x.as_ref(), xr.as_ref()) < 1e-9, "n={n}");
        }
    }
}

#[test]
fn lyap_unstable_but_nonsingular_and_singular_cases() {
    // Unstable A is fine as long as lambda_i + lambda_j != 0: a = 1, q = 2 -> x = -1.
    let s = lyap(mat![[1.0]].as_ref(), mat![[2.0]].as_ref()).unwrap();
    assert!((s.x[(0, 0)] + 1.0).abs() < 1e-15);
    // Eigenvalues +-2i: lambda + conj(lambda) = 0 -> singular.
    let a = mat![[0.0, 2.0], [-2.0, 0.0]];
    let e = lyap(a.as_ref(), Mat::<f64>::identity(2, 2).as_ref()).unwrap_err();
    match &e {
        Error::NoSolution(m) => assert!(m.contains("singular") && m.contains("+- 2i"), "{m}"),
        other => panic!("{other:?}"),
    }
    // Discrete: eigenvalues 2 and 0.5 multiply to 1.
    let e = dlyap(mat![[2.0, 0.0], [0.0, 0.5]].as_ref(), Mat::<f64>::identity(2, 2).as_ref()).unwrap_err();
    assert!(matches!(&e, Error::NoSolution(m) if m.contains('2') && m.contains("0.5")), "{e}");
}

#[test]
fn lyap_bad_input() {
    let i2 = Mat::<f64>::identity(2, 2);
    let e = lyap(Mat::<f64>::zeros(2, 3).as_ref(), i2.as_ref()).unwrap_err();
    assert!(matches!(&e, Error::Dimension(m) if m.contains("A must be square")), "{e}");
    let e = lyap(i2.as_ref(), Mat::<f64>::identity(3, 3).as_ref()).unwrap_err();
    assert!(matches!(&e, Error::Dimension(m) if m.contains("Q must be 2x2")), "{e}");
    let e = lyap(mat![[f64::NAN, 0.0], [0.0, -1.0]].as_ref(), i2.as_ref()).unwrap_err();
    assert_eq!(e, Error::NonFinite("A[0, 0]".into()));
    let e = dlyap((&i2 * faer::Scale(0.5)).as_ref(), mat![[1.0, 2.0], [0.0, 1.0]].as_ref()).unwrap_err();
    assert!(matches!(&e, Error::NotDefinite(m) if m.contains("Q must be symmetric")), "{e}");
}
