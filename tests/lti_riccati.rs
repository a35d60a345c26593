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
    for n in [1, 2, 3, 5, 8, 13, 21, 40, 120] {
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
        a *= faer::Scale(0.9 / rho);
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

// ---------------------------------------------------------------- Riccati helpers

/// Relative CARE residual computed here from the equation.
fn care_residual(a: &Mat<f64>, b: &Mat<f64>, q: &Mat<f64>, r: &Mat<f64>, n: &Mat<f64>, x: &Mat<f64>) -> f64 {
    let xbn = x * b + n;
    let quad = &xbn * r.partial_piv_lu().solve(xbn.transpose().to_owned());
    let res = a.transpose() * x + x * a - &quad + q;
    res.norm_l2() / (q.norm_l2() + 2.0 * a.norm_l2() * x.norm_l2() + quad.norm_l2())
}

/// Relative DARE residual computed here from the equation.
fn dare_residual(a: &Mat<f64>, b: &Mat<f64>, q: &Mat<f64>, r: &Mat<f64>, n: &Mat<f64>, x: &Mat<f64>) -> f64 {
    let axbn = a.transpose() * x * b + n;
    let s = r + b.transpose() * x * b;
    let quad = &axbn * s.partial_piv_lu().solve(axbn.transpose().to_owned());
    let res = a.transpose() * x * a - x - &quad + q;
    res.norm_l2() / (q.norm_l2() + (a.norm_l2().powi(2) + 1.0) * x.norm_l2() + quad.norm_l2())
}

fn zeros(r: usize, c: usize) -> Mat<f64> {
    Mat::zeros(r, c)
}

fn eye(n: usize) -> Mat<f64> {
    Mat::identity(n, n)
}

fn no_solution(e: Error) -> String {
    match e {
        Error::NoSolution(m) => m,
        other => panic!("expected NoSolution, got {other:?}"),
    }
}

// ---------------------------------------------------------------- CARE

#[test]
fn care_scalar_analytic() {
    for (a, b, q, r) in [(1.0, 1.0, 1.0, 1.0), (-2.0, 0.5, 3.0, 0.1), (5.0, 2.0, 0.0, 4.0), (0.0, 1.0, 1.0, 1.0)] {
        let s = care(mat![[a]].as_ref(), mat![[b]].as_ref(), mat![[q]].as_ref(), mat![[r]].as_ref(), None).unwrap();
        let x = (a + (a * a + b * b * q / r).sqrt()) * r / (b * b);
        assert!((s.x[(0, 0)] - x).abs() <= 1e-13 * x.abs().max(1.0), "{a} {b} {q} {r}: {} vs {x}", s.x[(0, 0)]);
        assert!((s.k[(0, 0)] - b * x / r).abs() <= 1e-12 * (b * x / r).abs().max(1.0));
        assert!(s.closed_loop_poles[0].re < 0.0);
        assert_eq!(s.status, RiccatiStatus::Solved);
    }
}

#[test]
fn care_double_integrator() {
    let a = mat![[0.0, 1.0], [0.0, 0.0]];
    let b = mat![[0.0], [1.0]];
    let s = care(a.as_ref(), b.as_ref(), eye(2).as_ref(), mat![[1.0]].as_ref(), None).unwrap();
    let r3 = 3f64.sqrt();
    assert!(rel(s.x.as_ref(), mat![[r3, 1.0], [1.0, r3]].as_ref()) < 1e-14, "{:?}", s.x);
    assert!(rel(s.k.as_ref(), mat![[1.0, r3]].as_ref()) < 1e-14);
    assert!(s.residual < 1e-14);
}

#[test]
fn care_singular_q_detectable() {
    // Only the position is weighted: X = [[sqrt2, 1], [1, sqrt2]], K = [1, sqrt2].
    let a = mat![[0.0, 1.0], [0.0, 0.0]];
    let b = mat![[0.0], [1.0]];
    let q = mat![[1.0, 0.0], [0.0, 0.0]];
    let s = care(a.as_ref(), b.as_ref(), q.as_ref(), mat![[1.0]].as_ref(), None).unwrap();
    let r2 = 2f64.sqrt();
    assert!(rel(s.x.as_ref(), mat![[r2, 1.0], [1.0, r2]].as_ref()) < 1e-14, "{:?}", s.x);
    assert!(rel(s.k.as_ref(), mat![[1.0, r2]].as_ref()) < 1e-14);
}

/// [[Q, N], [N', R]] = W W' + diag(0, I): PSD with R PD.
fn joint_weights(rng: &mut ChaCha8Rng, n: usize, m: usize) -> (Mat<f64>, Mat<f64>, Mat<f64>) {
    let w = rand_mat(rng, n + m, n + m);
    let j = &w * w.transpose();
    let q = j.as_ref().submatrix(0, 0, n, n).to_owned();
    let nn = j.as_ref().submatrix(0, n, n, m).to_owned();
    let r = j.as_ref().submatrix(n, n, m, m).to_owned() + eye(m);
    (q, nn, r)
}

#[test]
fn care_and_dare_cross_term_reduce_analytically() {
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    for (n, m) in [(2, 1), (4, 2), (7, 3)] {
        let a = rand_mat(&mut rng, n, n);
        let b = rand_mat(&mut rng, n, m);
        let (q, nn, r) = joint_weights(&mut rng, n, m);
        let rinv = r.partial_piv_lu().solve(eye(m));
        let a_n = &a - &b * &rinv * nn.transpose();
        let q_n = &q - &nn * &rinv * nn.transpose();
        let q_n = Mat::from_fn(n, n, |i, j| 0.5 * (q_n[(i, j)] + q_n[(j, i)]));
        for discrete in [false, true] {
            let solve = if discrete { dare } else { care };
            let with = solve(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), Some(nn.as_ref())).unwrap();
            let without = solve(a_n.as_ref(), b.as_ref(), q_n.as_ref(), r.as_ref(), None).unwrap();
            assert!(rel(with.x.as_ref(), without.x.as_ref()) < 1e-10, "n={n} discrete={discrete}");
            // K_N = K_0 + R^-1 N' (for DARE: S^-1 (B'XB R^-1 N' + N') with S = R + B'XB).
            let k = &without.k + &rinv * nn.transpose();
            assert!(rel(with.k.as_ref(), k.as_ref()) < 1e-10, "n={n} discrete={discrete}");
            let res = if discrete { dare_residual } else { care_residual };
            assert!(res(&a, &b, &q, &r, &nn, &with.x) < 1e-12);
        }
    }
}

#[test]
fn care_rejects_uncontrollable_unstable_mode() {
    let mut a = zeros(3, 3);
    a[(0, 1)] = 3.2;
    a[(1, 0)] = -3.2;
    a[(2, 2)] = -1.0;
    let b = mat![[0.0], [0.0], [1.0]];
    let e = care(a.as_ref(), b.as_ref(), eye(3).as_ref(), mat![[1.0]].as_ref(), None).unwrap_err();
    let m = no_solution(e);
    assert!(m.contains("(A, B) is not stabilisable") && m.contains("mode 0 +- 3.2i"), "{m}");
    // An uncontrollable *stable* mode is fine.
    a[(0, 0)] = -0.5;
    a[(1, 1)] = -0.5;
    let s = care(a.as_ref(), b.as_ref(), eye(3).as_ref(), mat![[1.0]].as_ref(), None).unwrap();
    assert!(care_residual(&a, &b, &eye(3), &mat![[1.0]], &zeros(3, 1), &s.x) < 1e-13);
}

#[test]
fn care_rejects_undetectable_mode_on_axis() {
    let a = mat![[0.0, 1.0], [-1.0, 0.0]];
    let b = mat![[0.0], [1.0]];
    let e = care(a.as_ref(), b.as_ref(), zeros(2, 2).as_ref(), mat![[1.0]].as_ref(), None).unwrap_err();
    let m = no_solution(e);
    assert!(m.contains("undetectable") && m.contains("0 +- 1i") && m.contains("imaginary axis"), "{m}");
}

/// A random system with `m` inputs and weights Q = C'C (singular for odd n
/// > 2, otherwise + 0.1 I), R random PD.
fn random_lq(rng: &mut ChaCha8Rng, n: usize) -> (Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>) {
    let m = 1 + n % 3 + n / 4;
    let p = 1 + n % 4;
    let a = rand_mat(rng, n, n) * faer::Scale(2.0 / (n as f64).sqrt());
    let b = rand_mat(rng, n, m);
    let c = rand_mat(rng, p.max(n / 3), n);
    let w = rand_mat(rng, m, m);
    let q = c.transpose() * &c + eye(n) * faer::Scale([0.1, 0.0][n % 2]);
    (a, b, q, &w * w.transpose() + eye(m) * faer::Scale(0.5))
}

/// Random stabilisable systems of orders 2..=30: closed loop stable, X PSD,
/// residual (computed here) < 1e-12 when the condition estimate is < 1e6.
fn random_systems(discrete: bool, seed: u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut checked = 0;
    for n in 2..=30 {
        let (a, b, q, r) = random_lq(&mut rng, n);
        let solve = if discrete { dare } else { care };
        let s = solve(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), None).unwrap_or_else(|e| panic!("n={n}: {e}"));
        let residual = if discrete { dare_residual } else { care_residual };
        let res = residual(&a, &b, &q, &r, &zeros(n, b.ncols()), &s.x);
        let poles = (&a - &b * &s.k).eigenvalues().unwrap();
        let stable = |l: &Complex64| if discrete { l.norm() < 1.0 } else { l.re < 0.0 };
        assert!(poles.iter().all(stable), "n={n}: closed loop unstable");
        let xmin = s.x.self_adjoint_eigenvalues(faer::Side::Lower).unwrap()[0];
        assert!(xmin >= -1e-10 * s.x.norm_l2(), "n={n}: X not PSD ({xmin:e})");
        if s.condition < 1e6 {
            assert!(res < 1e-12, "n={n}: residual {res:e} (cond {:e})", s.condition);
            assert_eq!(s.status, RiccatiStatus::Solved);
            checked += 1;
        }
        assert!(res < 1e-10, "n={n}: residual {res:e}");
    }
    assert!(checked >= 20, "only {checked} well-conditioned cases");
}

#[test]
fn care_random_systems() {
    random_systems(false, 31);
}

/// The doubling fast path of `care` against the Schur method (`care_schur`,
/// a second, independent algorithm) on random systems: same solution to
/// the accuracy the condition estimate allows, both residuals (computed
/// here) at rounding level.
#[test]
fn care_doubling_matches_schur_method() {
    let mut rng = ChaCha8Rng::seed_from_u64(77);
    let mut doubled = 0;
    for n in 2..=24 {
        let (a, b, q, r) = random_lq(&mut rng, n);
        let fast = care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), None).unwrap();
        let schur = care_schur(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), None).unwrap();
        assert_eq!(schur.method, RiccatiMethod::Schur);
        doubled += usize::from(fast.method == RiccatiMethod::Doubling);
        let d = rel(fast.x.as_ref(), schur.x.as_ref());
        assert!(d <= 1e-13 * schur.condition.max(10.0), "n={n}: |X1 - X2| / |X2| = {d:e} (cond {:e})", schur.condition);
        if schur.condition < 1e6 {
            for s in [&fast, &schur] {
                let res = care_residual(&a, &b, &q, &r, &zeros(n, b.ncols()), &s.x);
                assert!(res < 1e-12, "n={n} {:?}: residual {res:e}", s.method);
            }
        }
    }
    assert!(doubled >= 18, "doubling used for only {doubled} of 23 systems");
}

/// Diagonal CARE: decoupled scalar equations, `x_i = (a + sqrt(a^2 + b^2 q / r)) r / b^2`.
#[test]
fn care_doubling_diagonal_analytic() {
    let (av, bv, qv, rv) = ([-3.0, -0.5, 0.0, 0.7, 2.5, 40.0], [1.0, 0.3, 2.0, 1.5, 0.8, 3.0], [1.0, 4.0, 0.5, 2.0, 1e-3, 9.0], [1.0, 0.2, 3.0, 1.0, 0.5, 2.0]);
    let n = av.len();
    let diag = |v: &[f64]| Mat::from_fn(n, n, |i, j| if i == j { v[i] } else { 0.0 });
    let s = care(diag(&av).as_ref(), diag(&bv).as_ref(), diag(&qv).as_ref(), diag(&rv).as_ref(), None).unwrap();
    assert_eq!(s.method, RiccatiMethod::Doubling);
    for i in 0..n {
        let (a, b, q, r) = (av[i], bv[i], qv[i], rv[i]);
        let x = (a + (a * a + b * b * q / r).sqrt()) * r / (b * b);
        assert!((s.x[(i, i)] - x).abs() <= 1e-13 * x, "x_{i}: {} vs {x}", s.x[(i, i)]);
    }
    assert!(rel(s.x.as_ref(), Mat::from_fn(n, n, |i, j| if i == j { s.x[(i, i)] } else { 0.0 }).as_ref()) < 1e-14);
}

/// Doubling refused (singular Cayley matrix): `a = 5`, `q = 0` has the
/// closed-loop pole `-5`, so the shift `|det H|^(1/2) = 5` makes `A - gamma I`
/// zero; the Schur method then solves it (x = 2 a r / b^2 = 10). A closed
/// loop on the imaginary axis to working precision is not accepted from
/// doubling either: the Schur path gives its error, the same as `care_schur`.
#[test]
fn care_falls_back_to_schur_method() {
    let s = care(mat![[5.0]].as_ref(), mat![[2.0]].as_ref(), mat![[0.0]].as_ref(), mat![[4.0]].as_ref(), None).unwrap();
    assert_eq!(s.method, RiccatiMethod::Schur);
    assert!((s.x[(0, 0)] - 10.0).abs() < 1e-12, "{}", s.x[(0, 0)]);
    // lightly damped oscillator, Q = 0: X = 0 is a solution, but its closed
    // loop has poles -1e-10 +- 1i (on the axis to the tolerance)
    let a = mat![[0.0, 1.0], [-1.0, -2e-10]];
    let b = mat![[0.0], [1.0]];
    let e1 = care(a.as_ref(), b.as_ref(), zeros(2, 2).as_ref(), mat![[1.0]].as_ref(), None).unwrap_err();
    let e2 = care_schur(a.as_ref(), b.as_ref(), zeros(2, 2).as_ref(), mat![[1.0]].as_ref(), None).unwrap_err();
    assert_eq!(e1.to_string(), e2.to_string());
    let m = no_solution(e1);
    assert!(m.contains("undetectable") && m.contains("imaginary axis"), "{m}");
}

// ---------------------------------------------------------------- DARE

#[test]
fn dare_scalar_analytic() {
    for (a, b, q, r) in [(2.0, 1.0, 1.0, 1.0), (0.5, 2.0, 3.0, 0.1), (-1.5, 0.3, 0.0, 2.0), (0.0, 1.0, 1.0, 1.0)] {
        let s = dare(mat![[a]].as_ref(), mat![[b]].as_ref(), mat![[q]].as_ref(), mat![[r]].as_ref(), None).unwrap();
        let c = (a * a - 1.0) * r + q * b * b;
        let x = (c + (c * c + 4.0 * b * b * q * r).sqrt()) / (2.0 * b * b);
        assert!((s.x[(0, 0)] - x).abs() <= 1e-13 * x.abs().max(1.0), "{a} {b} {q} {r}: {} vs {x}", s.x[(0, 0)]);
        let k = b * x * a / (r + b * b * x);
        assert!((s.k[(0, 0)] - k).abs() <= 1e-13 * k.abs().max(1.0));
        assert!(s.closed_loop_poles[0].norm() < 1.0);
    }
}

/// Value iteration of the Riccati difference equation from X = 0 (independent reference).
fn riccati_iteration(a: &Mat<f64>, b: &Mat<f64>, q: &Mat<f64>, r: &Mat<f64>) -> Mat<f64> {
    let mut x = zeros(a.nrows(), a.nrows());
    for _ in 0..5000 {
        let s = r + b.transpose() * &x * b;
        let bxa = b.transpose() * &x * a;
        x = a.transpose() * &x * a - bxa.transpose() * s.partial_piv_lu().solve(&bxa) + q;
    }
    x
}

#[test]
fn dare_singular_a() {
    // A = 0: X = Q, K = 0.
    let q = mat![[2.0, 0.5], [0.5, 1.0]];
    let s = dare(zeros(2, 2).as_ref(), mat![[1.0], [0.0]].as_ref(), q.as_ref(), mat![[1.0]].as_ref(), None).unwrap();
    assert!(rel(s.x.as_ref(), q.as_ref()) < 1e-15 && s.k.norm_l2() < 1e-15);
    // Nilpotent and rank-deficient A against value iteration.
    let a = mat![[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0]];
    let a2 = mat![[1.2, 0.6, 0.0], [0.4, 0.2, 0.0], [1.0, 0.5, 0.0]]; // rank 1
    for (a, b) in [(a, mat![[0.0], [0.0], [1.0]]), (a2, mat![[1.0], [0.0], [0.0]])] {
        let (q, r) = (eye(3), mat![[0.5]]);
        let s = dare(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), None).unwrap();
        let xr = riccati_iteration(&a, &b, &q, &r);
        assert!(rel(s.x.as_ref(), xr.as_ref()) < 1e-12, "{:?} vs {:?}", s.x, xr);
        assert!(dare_residual(&a, &b, &q, &r, &zeros(3, 1), &s.x) < 1e-14);
    }
}

#[test]
fn dare_random_systems() {
    random_systems(true, 41);
}

#[test]
fn dare_rejects_uncontrollable_unstable_and_unit_circle_modes() {
    let a = mat![[1.5, 0.0], [0.0, 0.5]];
    let b = mat![[0.0], [1.0]];
    let m = no_solution(dare(a.as_ref(), b.as_ref(), eye(2).as_ref(), mat![[1.0]].as_ref(), None).unwrap_err());
    assert!(m.contains("not stabilisable") && m.contains("mode 1.5 "), "{m}");
    let a = mat![[0.0, 1.0], [-1.0, 0.0]]; // eigenvalues +-i on the unit circle, Q = 0
    let m = no_solution(dare(a.as_ref(), b.as_ref(), zeros(2, 2).as_ref(), mat![[1.0]].as_ref(), None).unwrap_err());
    assert!(m.contains("undetectable") && m.contains("unit circle"), "{m}");
}

// ---------------------------------------------------------------- bad input

#[test]
fn riccati_bad_input_is_typed() {
    let a = mat![[0.0, 1.0], [0.0, 0.0]];
    let b = mat![[0.0], [1.0]];
    let (q, r) = (eye(2), mat![[1.0]]);
    for solve in [care, dare] {
        let mut an = a.clone();
        an[(1, 0)] = f64::NAN;
        assert_eq!(solve(an.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), None).unwrap_err(), Error::NonFinite("A[1, 0]".into()));
        let e = solve(a.as_ref(), zeros(3, 1).as_ref(), q.as_ref(), r.as_ref(), None).unwrap_err();
        assert!(matches!(&e, Error::Dimension(m) if m.contains("B must have 2 rows")), "{e}");
        let e = solve(a.as_ref(), b.as_ref(), q.as_ref(), eye(2).as_ref(), None).unwrap_err();
        assert!(matches!(&e, Error::Dimension(m) if m.contains("R must be 1x1")), "{e}");
        let e = solve(a.as_ref(), b.as_ref(), q.as_ref(), mat![[0.0]].as_ref(), None).unwrap_err();
        assert!(matches!(&e, Error::NotDefinite(m) if m.contains("R must be positive definite")), "{e}");
        let e = solve(a.as_ref(), b.as_ref(), mat![[1.0, 0.3], [0.0, 1.0]].as_ref(), r.as_ref(), None).unwrap_err();
        assert!(matches!(&e, Error::NotDefinite(m) if m.contains("Q must be symmetric")), "{e}");
        let e = solve(a.as_ref(), b.as_ref(), mat![[1.0, 0.0], [0.0, -1.0]].as_ref(), r.as_ref(), None).unwrap_err();
        assert!(matches!(&e, Error::NotDefinite(m) if m.contains("Q must be positive semidefinite")), "{e}");
        let e = solve(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), Some(mat![[3.0], [0.0]].as_ref())).unwrap_err();
        assert!(matches!(&e, Error::NotDefinite(m) if m.contains("[[Q, N], [N', R]]")), "{e}");
        let e = solve(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), Some(zeros(1, 1).as_ref())).unwrap_err();
        assert!(matches!(&e, Error::Dimension(m) if m.contains("N must be 2x1")), "{e}");
    }
}

// ---------------------------------------------------------------- more Schur / Sylvester / edge cases

#[test]
fn schur_complex_input_and_repeated_eigenvalues() {
    // Jordan block at 2 plus a simple eigenvalue 2 and -1: swaps with equal eigenvalues.
    let a = mat![[2.0, 1.0, 0.0, 0.5], [0.0, 2.0, 0.0, 0.0], [0.0, 0.0, 2.0, 1.0], [0.0, 0.0, 0.0, -1.0]];
    let mut s = complex_schur(a.as_ref()).unwrap();
    assert_eq!(s.reorder(|l| l.re < 0.0), 1);
    assert!((s.t[(0, 0)] - Complex64::new(-1.0, 0.0)).norm() < 1e-7);
    let back = (&s.z * &s.t * s.z.adjoint() - cplx(a.as_ref())).norm_l2() / a.norm_l2();
    assert!(back < 1e-13, "{back:e}");
    // A genuinely complex matrix.
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let n = 9;
    let ac = Mat::from_fn(n, n, |_, _| Complex64::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)));
    let mut s = complex_schur_cplx(ac.as_ref()).unwrap();
    let k = s.reorder(|l| l.im > 0.0);
    assert!(s.eigenvalues()[..k].iter().all(|l| l.im > 0.0));
    let back = (&s.z * &s.t * s.z.adjoint() - &ac).norm_l2() / ac.norm_l2();
    assert!(back < 1e-13, "{back:e}");
    let e = complex_schur(Mat::<f64>::zeros(2, 3).as_ref()).unwrap_err();
    assert!(matches!(e, Error::Dimension(_)));
}

#[test]
fn sylvester_matches_kronecker() {
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    for (m, n) in [(1, 1), (2, 5), (6, 3), (8, 8)] {
        let a = stable_mat(&mut rng, m, 0.2);
        let b = stable_mat(&mut rng, n, 0.2);
        let c = rand_mat(&mut rng, m, n);
        let s = sylvester(a.as_ref(), b.as_ref(), c.as_ref()).unwrap();
        // (I_n (x) A + B' (x) I_m) vec X = vec C, column-major vec.
        let k = Mat::from_fn(m * n, m * n, |r, col| {
            let (i, j, p, q) = (r % m, r / m, col % m, col / m);
            (if j == q { a[(i, p)] } else { 0.0 }) + (if i == p { b[(q, j)] } else { 0.0 })
        });
        let v = k.partial_piv_lu().solve(Mat::from_fn(m * n, 1, |r, _| c[(r % m, r / m)]));
        let xr = Mat::from_fn(m, n, |i, j| v[(i + j * m, 0)]);
        assert!(rel(s.x.as_ref(), xr.as_ref()) < 1e-10, "{m}x{n}");
        assert!(s.residual < 1e-13, "{m}x{n}: {:e}", s.residual);
    }
    let e = sylvester(mat![[1.0]].as_ref(), mat![[-1.0]].as_ref(), mat![[1.0]].as_ref()).unwrap_err();
    assert!(matches!(&e, Error::NoSolution(m) if m.contains("eigenvalue 1 of A and -1 of B")), "{e}");
}

#[test]
fn care_badly_scaled_double_integrator() {
    // x = D x0 with D = diag(1e4, 1e-4): A = D A0 D^-1, B = D B0, Q = D^-1 Q0 D^-1,
    // so X = D^-1 X0 D^-1 = [[sqrt3 1e-8, 1], [1, sqrt3 1e8]], K = K0 D^-1 = [1e-4, sqrt3 1e4].
    let r3 = 3f64.sqrt();
    let a = mat![[0.0, 1e8], [0.0, 0.0]];
    let b = mat![[0.0], [1e-4]];
    let q = mat![[1e-8, 0.0], [0.0, 1e8]];
    let s = care(a.as_ref(), b.as_ref(), q.as_ref(), mat![[1.0]].as_ref(), None).unwrap();
    let want = [[r3 * 1e-8, 1.0], [1.0, r3 * 1e8]];
    for (i, row) in want.iter().enumerate() {
        for (j, w) in row.iter().enumerate() {
            assert!((s.x[(i, j)] - w).abs() <= 1e-10 * w.abs(), "X[{i},{j}] = {:e}", s.x[(i, j)]);
        }
    }
    assert!((s.k[(0, 0)] - 1e-4).abs() < 1e-14 && (s.k[(0, 1)] - r3 * 1e4).abs() < 1e-8);
}

#[test]
fn empty_and_inputless_cases() {
    let s = lyap(Mat::<f64>::zeros(0, 0).as_ref(), Mat::<f64>::zeros(0, 0).as_ref()).unwrap();
    assert_eq!((s.x.nrows(), s.residual), (0, 0.0));
    let e = care(eye(2).as_ref(), zeros(2, 0).as_ref(), eye(2).as_ref(), zeros(0, 0).as_ref(), None).unwrap_err();
    assert!(matches!(&e, Error::Dimension(m) if m.contains("at least one")), "{e}");
}

// ---------------------------------------------------------------- the project's own models

/// Eigenvalues after Osborne balancing (the vehicle models mix N, m and m/s,
/// and unbalanced eigenvalues of such matrices are wrong in the leading digits).
fn osborne_eigenvalues(mut m: Mat<f64>) -> Vec<Complex64> {
    let n = m.nrows();
    for _ in 0..200 {
        for i in 0..n {
            let c: f64 = (0..n).filter(|&j| j != i).map(|j| m[(j, i)].abs()).sum();
            let r: f64 = (0..n).filter(|&j| j != i).map(|j| m[(i, j)].abs()).sum();
            if c > 0.0 && r > 0.0 {
                let f = (r / c).sqrt();
                for j in 0..n {
                    m[(j, i)] *= f;
                    m[(i, j)] /= f;
                }
            }
        }
    }
    m.eigenvalues().unwrap()
}

#[test]
fn care_on_vehicle_models() {
    use fullcar::model::{build_model, ModelKind};
    use fullcar::params::{Actuator, ActuatorKind, VehicleParams};
    let v = VehicleParams::thesis();
    for kind in [ModelKind::Quarter, ModelKind::Half, ModelKind::Full] {
        for act in [ActuatorKind::Ideal, ActuatorKind::FirstOrder, ActuatorKind::ElectroHydraulic] {
            let sys = build_model(&v, kind, &Actuator::default_of(act)).unwrap();
            let names: Vec<String> = sys.input_names.iter().filter(|n| !n.starts_with("road")).cloned().collect();
            let names: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
            let ctl = sys.select_inputs(&names).unwrap();
            let (n, m) = (ctl.nx(), ctl.nu());
            let q = ctl.c.transpose() * &ctl.c + eye(n) * faer::Scale(1e-3);
            let r = eye(m) * faer::Scale(1e-8);
            let s = care(ctl.a.as_ref(), ctl.b.as_ref(), q.as_ref(), r.as_ref(), None)
                .unwrap_or_else(|e| panic!("{kind:?}/{act:?}: {e}"));
            let res = care_residual(&ctl.a, &ctl.b, &q, &r, &zeros(n, m), &s.x);
            let poles = osborne_eigenvalues(&ctl.a - &ctl.b * &s.k);
            assert!(poles.iter().all(|l| l.re < 0.0), "{kind:?}/{act:?}: {poles:?}");
            assert!(res < 1e-12, "{kind:?}/{act:?} n={n}: residual {res:e}, cond {:e}, {:?}", s.condition, s.status);
        }
    }
}
