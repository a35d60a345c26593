//! Property tests of the numerics over random systems (proptest): Riccati
//! residual bounds and clear errors on ill-posed problems, the balanced
//! truncation error bound, idempotent `minreal`, and `c2d` against its
//! continuous limit and its semigroup property. Every check is computed
//! here from the defining equations, not by the code under test.

mod common;

use common::transfer_at;
use faer::linalg::solvers::DenseSolveCore;
use faer::{Mat, MatRef, Scale};
use fullcar::lti::{balred, c2d, care, dare, minreal, BalredMethod, ReductionOrder, StateSpace};
use fullcar::Error;
use num_complex::Complex64;
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A fixed RNG seed: the same cases on every run, so a tolerance that a
/// rare random case defeats cannot turn CI red at random (set
/// another seed or more cases locally to search further).
fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x00f0_11ca_2026),
        ..ProptestConfig::default()
    }
}

fn rand_mat(rng: &mut ChaCha8Rng, r: usize, c: usize) -> Mat<f64> {
    Mat::from_fn(r, c, |_, _| rng.random_range(-1.0..1.0))
}

/// A random orthogonal matrix (Q of a QR factorisation).
fn orthogonal(rng: &mut ChaCha8Rng, n: usize) -> Mat<f64> {
    rand_mat(rng, n, n).qr().compute_Q()
}

/// A random matrix whose eigenvalues have real part in `[-hi, -lo]`.
fn stable(rng: &mut ChaCha8Rng, n: usize, lo: f64, hi: f64) -> Mat<f64> {
    // Block upper-triangular with 1x1 / 2x2 diagonal blocks, then rotated.
    let mut t = Mat::zeros(n, n);
    let mut i = 0;
    while i < n {
        let re = -rng.random_range(lo..hi);
        if i + 1 < n && rng.random_bool(0.5) {
            let w = rng.random_range(0.1..3.0);
            t[(i, i)] = re;
            t[(i + 1, i + 1)] = re;
            t[(i, i + 1)] = w;
            t[(i + 1, i)] = -w;
            i += 2;
        } else {
            t[(i, i)] = re;
            i += 1;
        }
    }
    for r in 0..n {
        for c in r + 1..n {
            if t[(r, c)] == 0.0 && !(c == r + 1 && t[(c, r)] != 0.0) {
                t[(r, c)] = rng.random_range(-0.5..0.5);
            }
        }
    }
    let u = orthogonal(rng, n);
    &u * &t * u.transpose()
}

fn rel_residual_care(a: MatRef<f64>, b: MatRef<f64>, q: MatRef<f64>, r: MatRef<f64>, x: MatRef<f64>) -> f64 {
    let rinv = r.partial_piv_lu().inverse();
    let xbrbx = x * b * &rinv * b.transpose() * x;
    let (t1, t2) = (a.transpose() * x, x * a);
    let res = &t1 + &t2 - &xbrbx + q;
    res.norm_l2() / (t1.norm_l2() + t2.norm_l2() + xbrbx.norm_l2() + q.norm_l2())
}

fn rel_residual_dare(a: MatRef<f64>, b: MatRef<f64>, q: MatRef<f64>, r: MatRef<f64>, x: MatRef<f64>) -> f64 {
    let axa = a.transpose() * x * a;
    let m = (r + b.transpose() * x * b).partial_piv_lu().inverse();
    let corr = a.transpose() * x * b * &m * b.transpose() * x * a;
    let res = &axa - x - &corr + q;
    res.norm_l2() / (axa.norm_l2() + x.norm_l2() + corr.norm_l2() + q.norm_l2())
}

fn spd(rng: &mut ChaCha8Rng, n: usize, floor: f64) -> Mat<f64> {
    let c = rand_mat(rng, n, n);
    &c * c.transpose() + Mat::<f64>::identity(n, n) * Scale(floor)
}

/// A Riccati problem: a general `A` (unstable modes allowed), a full `B`,
/// `Q = C'C + floor I`, `R` SPD.
fn problem(seed: u64, n: usize, m: usize) -> (Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let a = rand_mat(&mut rng, n, n) * Scale(2.0);
    let b = rand_mat(&mut rng, n, m);
    let q = spd(&mut rng, n, 1e-3);
    let r = spd(&mut rng, m, 0.1);
    (a, b, q, r)
}

fn sym_err(x: MatRef<f64>) -> f64 {
    (x - x.transpose()).norm_l2() / x.norm_l2().max(1e-300)
}

proptest! {
    #![proptest_config(config(48))]

    /// With a moderate condition estimate the CARE residual, recomputed
    /// here, is near machine precision; X is symmetric and A - B K stable.
    #[test]
    fn care_residual_is_small_when_moderately_conditioned(seed in any::<u64>(), n in 1usize..7, m in 1usize..4) {
        let (a, b, q, r) = problem(seed, n, m);
        let s = care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), None).expect("generic problem is well posed");
        prop_assert!(s.closed_loop_poles.iter().all(|p| p.re < 0.0));
        prop_assert!(sym_err(s.x.as_ref()) < 1e-12);
        if s.condition < 1e8 {
            let res = rel_residual_care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), s.x.as_ref());
            prop_assert!(res < 1e-12, "residual {res:e} at condition {:e}", s.condition);
            // The gain is R^-1 B' X.
            let k = r.partial_piv_lu().inverse() * b.transpose() * &s.x;
            prop_assert!((&k - &s.k).norm_l2() <= 1e-9 * k.norm_l2().max(1.0));
        }
    }

    /// Same for the DARE; `|poles| < 1`.
    #[test]
    fn dare_residual_is_small_when_moderately_conditioned(seed in any::<u64>(), n in 1usize..7, m in 1usize..4) {
        let (a, b, q, r) = problem(seed, n, m);
        let a = a * Scale(0.6);
        let s = dare(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), None).expect("generic problem is well posed");
        prop_assert!(s.closed_loop_poles.iter().all(|p| p.norm() < 1.0));
        prop_assert!(sym_err(s.x.as_ref()) < 1e-12);
        if s.condition < 1e8 {
            let res = rel_residual_dare(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), s.x.as_ref());
            prop_assert!(res < 1e-12, "residual {res:e} at condition {:e}", s.condition);
        }
    }

    /// An unstable mode that B cannot reach, hidden by a random orthogonal
    /// change of coordinates: CARE and DARE refuse with NoSolution.
    #[test]
    fn unstabilisable_problems_are_refused(seed in any::<u64>(), n in 2usize..7, m in 1usize..3, growth in 0.05f64..3.0) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut a0 = rand_mat(&mut rng, n, n);
        for j in 0..n - 1 { a0[(n - 1, j)] = 0.0; }
        a0[(n - 1, n - 1)] = growth;
        let mut b0 = rand_mat(&mut rng, n, m);
        for j in 0..m { b0[(n - 1, j)] = 0.0; }
        let t = orthogonal(&mut rng, n);
        let (a, b) = (&t * &a0 * t.transpose(), &t * &b0);
        let q = spd(&mut rng, n, 1e-2);
        let r = Mat::<f64>::identity(m, m);
        match care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), None) {
            Err(Error::NoSolution(msg)) => prop_assert!(msg.contains("not stabilisable"), "{msg}"),
            other => prop_assert!(false, "CARE: expected NoSolution, got {:?}", other.map(|s| s.status)),
        }
        // Discrete time: the hidden mode is outside the unit circle.
        let mut ad0 = a0.clone() * Scale(0.5);
        ad0[(n - 1, n - 1)] = 1.0 + growth;
        let ad = &t * &ad0 * t.transpose();
        match dare(ad.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), None) {
            Err(Error::NoSolution(msg)) => prop_assert!(msg.contains("not stabilisable"), "{msg}"),
            other => prop_assert!(false, "DARE: expected NoSolution, got {:?}", other.map(|s| s.status)),
        }
    }

    /// An undamped oscillator that Q does not see puts Hamiltonian
    /// eigenvalues on the imaginary axis: NoSolution. With Q seeing it only
    /// by `eps`, the eigenvalues are near the axis: either a clear error or
    /// an answer whose residual (recomputed here) is small and whose
    /// closed loop is stable; never a wrong answer.
    #[test]
    fn hamiltonian_eigenvalues_on_or_near_the_axis(seed in any::<u64>(), n in 3usize..7, w in 0.1f64..5.0, log_eps in -14.0f64..-2.0) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut a0 = Mat::zeros(n, n);
        a0[(0, 1)] = w;
        a0[(1, 0)] = -w;
        let rest = stable(&mut rng, n - 2, 0.2, 2.0);
        for i in 0..n - 2 { for j in 0..n - 2 { a0[(i + 2, j + 2)] = rest[(i, j)]; } }
        let b0 = rand_mat(&mut rng, n, 1) + Mat::from_fn(n, 1, |i, _| if i < 2 { 1.0 } else { 0.0 });
        let mut q0 = Mat::zeros(n, n);
        let c = rand_mat(&mut rng, n - 2, n - 2);
        let q2 = &c * c.transpose() + Mat::<f64>::identity(n - 2, n - 2) * Scale(0.1);
        for i in 0..n - 2 { for j in 0..n - 2 { q0[(i + 2, j + 2)] = q2[(i, j)]; } }
        let t = orthogonal(&mut rng, n);
        let rot = |m: &Mat<f64>| &t * m * t.transpose();
        let (a, b, r) = (rot(&a0), &t * &b0, Mat::<f64>::identity(1, 1));
        match care(a.as_ref(), b.as_ref(), rot(&q0).as_ref(), r.as_ref(), None) {
            Err(Error::NoSolution(msg)) => prop_assert!(msg.contains("undetectable") || msg.contains("stabilising"), "{msg}"),
            other => prop_assert!(false, "expected NoSolution, got {:?}", other.map(|s| (s.status, s.residual))),
        }
        let eps = 10f64.powf(log_eps);
        let mut qe = q0.clone();
        qe[(0, 0)] = eps;
        qe[(1, 1)] = eps;
        let qe = rot(&qe);
        match care(a.as_ref(), b.as_ref(), qe.as_ref(), r.as_ref(), None) {
            Ok(s) => {
                let res = rel_residual_care(a.as_ref(), b.as_ref(), qe.as_ref(), r.as_ref(), s.x.as_ref());
                prop_assert!(res < 1e-6, "eps {eps:e}: residual {res:e}, status {:?}", s.status);
                prop_assert!(s.closed_loop_poles.iter().all(|p| p.re < 0.0));
            }
            Err(Error::NoSolution(_)) | Err(Error::Numerical(_)) => {}
            Err(e) => prop_assert!(false, "unexpected error kind: {e}"),
        }
    }

    /// `||G - G_r||_inf <= 2 sum(discarded HSV)`, sampled on a frequency
    /// grid with transfer functions evaluated by dense solves.
    #[test]
    fn balred_error_bound_holds(seed in any::<u64>(), n in 2usize..9, m in 1usize..3, p in 1usize..3, match_dc in any::<bool>()) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let a = stable(&mut rng, n, 0.05, 5.0);
        let sys = StateSpace::new(a, rand_mat(&mut rng, n, m), rand_mat(&mut rng, p, n), rand_mat(&mut rng, p, m)).unwrap();
        let order = rng.random_range(1..n);
        let method = if match_dc { BalredMethod::MatchDc } else { BalredMethod::Truncate };
        let red = balred(&sys, ReductionOrder::Order(order), method).unwrap();
        prop_assert!(red.sys.nx() <= order);
        let mut worst = 0.0f64;
        for k in 0..=120 {
            let w = 10f64.powf(-3.0 + 6.0 * k as f64 / 120.0);
            let s = Complex64::new(0.0, w);
            let e = transfer_at(&sys, s) - transfer_at(&red.sys, s);
            let sv = e.singular_values().unwrap();
            worst = worst.max(sv.iter().copied().fold(0.0, f64::max));
        }
        let scale = transfer_at(&sys, Complex64::new(0.0, 0.0)).norm_l2().max(1.0);
        prop_assert!(worst <= red.error_bound * (1.0 + 1e-6) + 1e-9 * scale, "sampled error {worst:e} > bound {:e}", red.error_bound);
    }

    /// `minreal(minreal(G)) == minreal(G)`: same order, nothing more removed,
    /// same transfer function as G.
    #[test]
    fn minreal_is_idempotent(seed in any::<u64>(), nmin in 1usize..5, nunc in 0usize..3, nuno in 0usize..3) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        // [minimal | uncontrollable | unobservable], rotated.
        let n = nmin + nunc + nuno;
        let a0 = stable(&mut rng, n, 0.1, 3.0);
        let mut a = Mat::zeros(n, n);
        for i in 0..n { for j in 0..n {
            // Block-diagonal: no coupling between the three parts.
            let blk = |k: usize| if k < nmin { 0 } else if k < nmin + nunc { 1 } else { 2 };
            if blk(i) == blk(j) { a[(i, j)] = a0[(i, j)]; }
        } }
        let mut b = rand_mat(&mut rng, n, 2);
        let mut c = rand_mat(&mut rng, 2, n);
        for i in nmin..nmin + nunc { b[(i, 0)] = 0.0; b[(i, 1)] = 0.0; }
        for j in nmin + nunc..n { c[(0, j)] = 0.0; c[(1, j)] = 0.0; }
        let t = orthogonal(&mut rng, n);
        let sys = StateSpace::new(&t * &a * t.transpose(), &t * &b, &c * t.transpose(), Mat::zeros(2, 2)).unwrap();
        // An explicit tolerance: the staircase's rank decisions amplify
        // rounding by about ||A|| / sigma of its weakest step, and a random
        // "minimal" part can have a step with sigma ~ 1e-4 (seen: the
        // uncontrollable rows then showed 5e-12 against the default tol
        // 7e-13, and nothing was removed; see `minreal`'s docs).
        let tol = Some(1e-9);
        let m1 = minreal(&sys, tol).unwrap();
        prop_assert_eq!(m1.sys.nx(), nmin);
        let m2 = minreal(&m1.sys, tol).unwrap();
        prop_assert_eq!(m2.sys.nx(), m1.sys.nx());
        prop_assert!(m2.removed_uncontrollable.is_empty() && m2.removed_unobservable.is_empty());
        for w in [0.0, 0.3, 1.0, 4.0] {
            let s = Complex64::new(0.0, w);
            let (g, g1, g2) = (transfer_at(&sys, s), transfer_at(&m1.sys, s), transfer_at(&m2.sys, s));
            prop_assert!((&g - &g1).norm_l2() <= 1e-8 * g.norm_l2().max(1.0));
            prop_assert!((&g1 - &g2).norm_l2() <= 1e-12 * g1.norm_l2().max(1.0));
        }
    }

    /// `c2d`: `(Ad - I)/dt -> A` and `Bd/dt -> B` with error O(dt ||A||),
    /// and the semigroup property `Ad(2dt) = Ad(dt)^2`,
    /// `Bd(2dt) = Ad(dt) Bd(dt) + Bd(dt)`.
    #[test]
    fn c2d_matches_its_continuous_limit_and_composes(seed in any::<u64>(), n in 1usize..8, m in 1usize..3, log_dt in -4.0f64..0.0) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let a = rand_mat(&mut rng, n, n) * Scale(3.0);
        let sys = StateSpace::new(a.clone(), rand_mat(&mut rng, n, m), Mat::identity(n, n), Mat::zeros(n, m)).unwrap();
        let na = a.norm_l2().max(1e-3);
        let h = 1e-6 / na;
        let d = c2d(&sys, h).unwrap();
        let lim_a = (&d.a - Mat::<f64>::identity(n, n)) * Scale(1.0 / h);
        prop_assert!((&lim_a - &a).norm_l2() <= 2.0 * h * na * na + 1e-8 * na, "A limit off by {:e}", (&lim_a - &a).norm_l2());
        let lim_b = &d.b * Scale(1.0 / h);
        prop_assert!((&lim_b - &sys.b).norm_l2() <= (2.0 * h * na + 1e-8) * sys.b.norm_l2());
        let dt = 10f64.powf(log_dt);
        let (d1, d2) = (c2d(&sys, dt).unwrap(), c2d(&sys, 2.0 * dt).unwrap());
        let sq = &d1.a * &d1.a;
        let scale = d2.a.norm_l2().max(1.0);
        prop_assert!((&sq - &d2.a).norm_l2() <= 1e-10 * scale * (1.0 + d1.a.norm_l2().powi(2)), "semigroup A off by {:e}", (&sq - &d2.a).norm_l2());
        let bb = &d1.a * &d1.b + &d1.b;
        prop_assert!((&bb - &d2.b).norm_l2() <= 1e-10 * (1.0 + d1.a.norm_l2()) * d2.b.norm_l2().max(1.0));
    }
}
