//! Tests of the LTI reduction toolbox: matrix exponential and ZOH
//! discretisation, frequency response, H-infinity norm, controllability /
//! observability, minimal realisation, gramians and balanced reduction.
//!
//! Every reference is computed independently of the code under test:
//! closed forms, truncated series, RK4 integration, hand-written transfer
//! functions, textbook bounds.

use faer::{mat, Mat, MatRef};
use fullcar::lti::*;
use fullcar::Error;
use num_complex::Complex64;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

// ---------------------------------------------------------------- helpers

fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

fn random_mat(r: &mut ChaCha8Rng, rows: usize, cols: usize, scale: f64) -> Mat<f64> {
    Mat::from_fn(rows, cols, |_, _| scale * r.random_range(-1.0..1.0))
}

fn max_diff(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> f64 {
    assert_eq!((a.nrows(), a.ncols()), (b.nrows(), b.ncols()));
    let mut d = 0.0f64;
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            d = d.max((a[(i, j)] - b[(i, j)]).abs());
        }
    }
    d
}

/// `sum_{k=0}^{terms} M^k / k!` by plain accumulation (valid for small ||M||).
fn taylor_exp(m: MatRef<'_, f64>, terms: usize) -> Mat<f64> {
    let n = m.nrows();
    let mut sum = Mat::<f64>::identity(n, n);
    let mut term = Mat::<f64>::identity(n, n);
    for k in 1..=terms {
        term = (&term * m) * faer::Scale(1.0 / k as f64);
        sum += &term;
    }
    sum
}

fn inv(m: MatRef<'_, f64>) -> Mat<f64> {
    use faer::linalg::solvers::Solve;
    m.full_piv_lu().solve(Mat::<f64>::identity(m.nrows(), m.nrows()))
}

/// A random well-conditioned similarity transform (I + small random part).
fn random_similarity(r: &mut ChaCha8Rng, n: usize) -> Mat<f64> {
    Mat::<f64>::identity(n, n) + random_mat(r, n, n, 0.4)
}

fn transformed(sys: &StateSpace, t: MatRef<'_, f64>) -> StateSpace {
    let ti = inv(t);
    StateSpace::new(&ti * &sys.a * t, &ti * &sys.b, &sys.c * t, sys.d.clone()).unwrap()
}

fn block_diag(blocks: &[Mat<f64>]) -> Mat<f64> {
    let n: usize = blocks.iter().map(|b| b.nrows()).sum();
    let mut out = Mat::<f64>::zeros(n, n);
    let mut off = 0;
    for b in blocks {
        out.as_mut().submatrix_mut(off, off, b.nrows(), b.nrows()).copy_from(b);
        off += b.nrows();
    }
    out
}

fn col(v: &[f64]) -> Mat<f64> {
    Mat::from_fn(v.len(), 1, |i, _| v[i])
}

fn row(v: &[f64]) -> Mat<f64> {
    Mat::from_fn(1, v.len(), |_, j| v[j])
}

fn has_close(list: &[Complex64], target: Complex64, tol: f64) -> bool {
    list.iter().any(|z| (z - target).norm() < tol)
}

/// Largest relative difference of two systems' frequency responses.
fn freq_rel_diff(a: &StateSpace, b: &StateSpace, omegas: &[f64]) -> f64 {
    let ga = freqresp(a, omegas).unwrap();
    let gb = freqresp(b, omegas).unwrap();
    let mut worst = 0.0f64;
    for (x, y) in ga.iter().zip(&gb) {
        for j in 0..x.ncols() {
            for i in 0..x.nrows() {
                worst = worst.max((x[(i, j)] - y[(i, j)]).norm() / (1.0 + x[(i, j)].norm()));
            }
        }
    }
    worst
}

// ------------------------------------------------------------- expm / c2d

#[test]
fn expm_rotation_generator_is_cos_sin() {
    for t in [1e-3, 0.3, 1.0, 2.5, 10.0, 40.0] {
        let e = expm(mat![[0.0, t], [-t, 0.0]].as_ref()).unwrap();
        let want = mat![[t.cos(), t.sin()], [-t.sin(), t.cos()]];
        assert!(max_diff(e.as_ref(), want.as_ref()) < 1e-13 * t.max(1.0), "t = {t}");
    }
}

#[test]
fn expm_nilpotent_is_finite_series() {
    // strictly upper triangular: N^4 = 0, e^N = I + N + N^2/2 + N^3/6 exactly
    let n = mat![[0.0, 2.0, -1.0, 3.0], [0.0, 0.0, 4.0, 0.5], [0.0, 0.0, 0.0, -6.0], [0.0, 0.0, 0.0, 0.0]];
    let n2 = &n * &n;
    let n3 = &n2 * &n;
    let want = Mat::<f64>::identity(4, 4) + &n + faer::Scale(0.5) * &n2 + faer::Scale(1.0 / 6.0) * &n3;
    let e = expm(n.as_ref()).unwrap();
    let scale = want.norm_max();
    assert!(max_diff(e.as_ref(), want.as_ref()) < 1e-14 * scale);
}

#[test]
fn expm_diagonal_is_elementwise_exp() {
    let d = [-30.0, -3.0, 0.0, 0.5, 2.0, 7.0];
    let a = Mat::from_fn(6, 6, |i, j| if i == j { d[i] } else { 0.0 });
    let e = expm(a.as_ref()).unwrap();
    // scaling and squaring is normwise accurate (error / ||e^A|| ~ eps); the
    // tiny e^-30 beside e^7 is only accurate relative to the norm (the Pade
    // numerator of a negative argument cancels), the others entrywise
    let norm = 7f64.exp();
    for (i, &di) in d.iter().enumerate() {
        let tol = if di < -10.0 { 1e-15 * norm } else { 1e-14 * di.exp() };
        assert!((e[(i, i)] - di.exp()).abs() <= tol, "{i}: {} vs {}", e[(i, i)], di.exp());
        for j in 0..6 {
            if j != i {
                assert!(e[(i, j)].abs() < 1e-300);
            }
        }
    }
}

#[test]
fn c2d_matches_truncated_series() {
    let mut r = rng(1);
    for (n, m) in [(1, 1), (3, 2), (5, 1), (6, 3)] {
        let a = random_mat(&mut r, n, n, 1.0);
        let b = random_mat(&mut r, n, m, 1.0);
        let c = random_mat(&mut r, 2, n, 1.0);
        let d = random_mat(&mut r, 2, m, 1.0);
        let sys = StateSpace::new(a.clone(), b.clone(), c.clone(), d.clone()).unwrap();
        let dt = 0.2;
        let big = Mat::from_fn(n + m, n + m, |i, j| {
            if i >= n {
                0.0
            } else if j < n {
                a[(i, j)] * dt
            } else {
                b[(i, j - n)] * dt
            }
        });
        let e = taylor_exp(big.as_ref(), 40);
        let ds = c2d(&sys, dt).unwrap();
        assert!(max_diff(ds.a.as_ref(), e.as_ref().submatrix(0, 0, n, n)) < 1e-13);
        assert!(max_diff(ds.b.as_ref(), e.as_ref().submatrix(0, n, n, m)) < 1e-13);
        assert_eq!(ds.c, c);
        assert_eq!(ds.d, d);
        assert_eq!(ds.dt_s, Some(dt));
        assert_eq!(ds.state_names, sys.state_names);
    }
}

#[test]
fn c2d_matches_rk4_of_forced_zoh_steps() {
    // lightly damped oscillator + lag, two inputs held piecewise constant
    let a = mat![[0.0, 1.0, 0.0], [-25.0, -0.6, 1.0], [0.0, 0.0, -3.0]];
    let b = mat![[0.0, 0.0], [1.0, -0.5], [0.0, 2.0]];
    let sys = StateSpace::new(a.clone(), b.clone(), Mat::identity(3, 3), Mat::zeros(3, 2)).unwrap();
    let dt = 0.05;
    let ds = c2d(&sys, dt).unwrap();
    let inputs = [[1.0, 0.0], [0.0, 1.0], [-2.0, 0.5], [0.3, -1.0], [0.0, 0.0], [1.5, 1.5]];
    let mut x_zoh = col(&[0.1, -0.2, 0.3]);
    let mut x_rk = x_zoh.clone();
    let f = |x: &Mat<f64>, u: &Mat<f64>| &a * x + &b * u;
    let steps = 4000;
    let h = dt / steps as f64;
    for u in inputs {
        let u = col(&u);
        x_zoh = &ds.a * &x_zoh + &ds.b * &u;
        for _ in 0..steps {
            let k1 = f(&x_rk, &u);
            let k2 = f(&(&x_rk + faer::Scale(h / 2.0) * &k1), &u);
            let k3 = f(&(&x_rk + faer::Scale(h / 2.0) * &k2), &u);
            let k4 = f(&(&x_rk + faer::Scale(h) * &k3), &u);
            x_rk = &x_rk + faer::Scale(h / 6.0) * (&k1 + faer::Scale(2.0) * &k2 + faer::Scale(2.0) * &k3 + &k4);
        }
        let diff = max_diff(x_zoh.as_ref(), x_rk.as_ref());
        assert!(diff < 1e-9, "ZOH vs RK4 differ by {diff:e}");
    }
}

/// `c2d_ab` gives c2d's `(Ad, Bd)` bit for bit, and names the bad input.
#[test]
fn c2d_ab_is_c2ds_state_equation_and_checks_its_inputs() {
    let a = mat![[0.0, 1.0, 0.0], [-25.0, -0.6, 1.0], [0.0, 0.0, -3.0]];
    let b = mat![[0.0, 0.0], [1.0, -0.5], [0.0, 2.0]];
    let sys = StateSpace::new(a.clone(), b.clone(), Mat::identity(3, 3), Mat::zeros(3, 2)).unwrap();
    let ds = c2d(&sys, 0.05).unwrap();
    let (ad, bd) = c2d_ab(a.as_ref(), b.as_ref(), 0.05).unwrap();
    assert_eq!((ad, bd), (ds.a.clone(), ds.b.clone()));
    let err = |r: fullcar::Result<(Mat<f64>, Mat<f64>)>| r.unwrap_err().to_string();
    assert!(err(c2d_ab(a.as_ref(), b.as_ref(), 0.0)).contains("dt_s"));
    assert!(err(c2d_ab(a.as_ref(), b.as_ref(), f64::NAN)).contains("dt_s"));
    assert!(err(c2d_ab(a.as_ref(), Mat::<f64>::zeros(2, 2).as_ref(), 0.05)).contains("B must be 3x2"));
    assert!(err(c2d_ab(Mat::<f64>::zeros(3, 2).as_ref(), b.as_ref(), 0.05)).contains("A"));
    let mut bad = b.clone();
    bad[(1, 1)] = f64::INFINITY;
    assert!(err(c2d_ab(a.as_ref(), bad.as_ref(), 0.05)).contains("B"));
}

// --------------------------------------------------------------- freqresp

#[test]
fn freqresp_matches_hand_computed_second_order() {
    // G(s) = (b1 s + b0) / (s^2 + a1 s + a0) in controllable canonical form
    let (a0, a1, b0, b1, d) = (16.0, 0.8, 3.0, -2.0, 0.25);
    let sys = StateSpace::new(mat![[0.0, 1.0], [-a0, -a1]], mat![[0.0], [1.0]], mat![[b0, b1]], mat![[d]]).unwrap();
    let omegas = [0.0, 0.1, 1.0, 3.9, 4.0, 4.1, 10.0, 1e3];
    let g = freqresp(&sys, &omegas).unwrap();
    for (k, &w) in omegas.iter().enumerate() {
        let s = Complex64::new(0.0, w);
        let want = (b1 * s + b0) / (s * s + a1 * s + a0) + d;
        assert!((g[k][(0, 0)] - want).norm() < 1e-13 * (1.0 + want.norm()), "w = {w}");
    }
}

#[test]
fn freqresp_at_a_pole_is_an_error() {
    let sys = StateSpace::new(mat![[0.0, 1.0], [-4.0, 0.0]], mat![[0.0], [1.0]], mat![[1.0, 0.0]], mat![[0.0]]).unwrap();
    assert!(matches!(freqresp(&sys, &[2.0]), Err(Error::NoSolution(_))));
    assert!(matches!(freqresp(&sys, &[f64::NAN]), Err(Error::NonFinite(_))));
}

#[test]
fn hinf_norm_of_second_order_and_mimo_diagonal() {
    // |G(jw)| for G = wn^2 / (s^2 + 2 z wn s + wn^2) peaks at 1 / (2 z sqrt(1 - z^2))
    for (wn, z) in [(2.0, 0.05), (50.0, 0.3), (0.1, 0.01)] {
        let sys =
            StateSpace::new(mat![[0.0, 1.0], [-wn * wn, -2.0 * z * wn]], mat![[0.0], [wn * wn]], mat![[1.0, 0.0]], mat![[0.0]])
                .unwrap();
        let h = hinf_norm(&sys).unwrap();
        let want = 1.0 / (2.0 * z * (1.0f64 - z * z).sqrt());
        assert!((h.value - want).abs() < 1e-8 * want, "wn {wn} z {z}: {} vs {want}", h.value);
        let wpk = wn * (1.0f64 - 2.0 * z * z).sqrt();
        assert!((h.peak_frequency_rad_s - wpk).abs() < 1e-3 * wpk);
    }
    // diag(1/(s+1), 3/(s+10)) has norm max(1, 0.3) = 1 at DC
    let sys = StateSpace::new(mat![[-1.0, 0.0], [0.0, -10.0]], mat![[1.0, 0.0], [0.0, 3.0]], Mat::identity(2, 2), Mat::zeros(2, 2))
        .unwrap();
    let h = hinf_norm(&sys).unwrap();
    assert!((h.value - 1.0).abs() < 1e-12 && h.peak_frequency_rad_s < 1e-6);
    let unstable = StateSpace::new(mat![[0.5]], mat![[1.0]], mat![[1.0]], mat![[0.0]]).unwrap();
    assert!(matches!(hinf_norm(&unstable), Err(Error::NoSolution(_))));
}

// ---------------------------------------------------- ctrb / PBH / minreal

/// Modal model: a damped pair at -1 +- 2j, a real mode at `p3` and one at -0.5.
fn modal_blocks(p3: f64) -> Mat<f64> {
    block_diag(&[mat![[-1.0, 2.0], [-2.0, -1.0]], mat![[p3]], mat![[-0.5]]])
}

#[test]
fn pbh_finds_known_uncontrollable_and_unobservable_modes() {
    let mut r = rng(7);
    let t = random_similarity(&mut r, 4);
    let ti = inv(t.as_ref());
    for p3 in [-3.0, 3.0] {
        // the input does not reach mode p3; the output does not see mode -0.5
        let a = &t * modal_blocks(p3) * &ti;
        let b = &t * col(&[1.0, 1.0, 0.0, 1.0]);
        let c = row(&[1.0, 0.0, 1.0, 0.0]) * &ti;
        let unc = uncontrollable_modes(a.as_ref(), b.as_ref(), None).unwrap();
        assert_eq!(unc.len(), 1, "{unc:?}");
        assert!(has_close(&unc, Complex64::new(p3, 0.0), 1e-9));
        let uno = unobservable_modes(a.as_ref(), c.as_ref(), None).unwrap();
        assert_eq!(uno.len(), 1, "{uno:?}");
        assert!(has_close(&uno, Complex64::new(-0.5, 0.0), 1e-9));
        assert_eq!(is_stabilizable(a.as_ref(), b.as_ref(), None).unwrap(), p3 < 0.0);
        assert!(is_detectable(a.as_ref(), c.as_ref(), None).unwrap());
        let (rank_c, _) = numerical_rank(ctrb(a.as_ref(), b.as_ref()).unwrap().as_ref(), Some(1e-9)).unwrap();
        assert_eq!(rank_c, 3);
        let (rank_o, _) = numerical_rank(obsv(a.as_ref(), c.as_ref()).unwrap().as_ref(), Some(1e-9)).unwrap();
        assert_eq!(rank_o, 3);
    }
}

#[test]
fn ctrb_obsv_structure_and_default_rank_tolerance() {
    let a = mat![[1.0, 2.0], [3.0, 4.0]];
    let b = mat![[1.0], [0.0]];
    let c = ctrb(a.as_ref(), b.as_ref()).unwrap();
    assert_eq!(c, mat![[1.0, 1.0], [0.0, 3.0]]);
    let o = obsv(a.as_ref(), row(&[0.0, 1.0]).as_ref()).unwrap();
    assert_eq!(o, mat![[0.0, 1.0], [3.0, 4.0]]);
    let (rank, tol) = numerical_rank(mat![[1.0, 2.0, 3.0], [2.0, 4.0, 6.0]].as_ref(), None).unwrap();
    assert_eq!(rank, 1);
    // default: max(m, n) eps sigma_max, sigma_max = sqrt(70)
    assert!((tol - 3.0 * f64::EPSILON * 70f64.sqrt()).abs() < 1e-25);
}

/// A 3-state plant (oscillator + lag) with a 4th state that duplicates the lag.
fn plant_with_duplicate() -> (StateSpace, StateSpace) {
    let a3 = mat![[0.0, 1.0, 0.0], [-9.0, -0.6, 2.0], [0.0, 0.0, -5.0]];
    let b3 = mat![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
    let c3 = mat![[1.0, 0.0, 0.0], [0.0, 1.0, 1.0]];
    let d = mat![[0.0, 0.0], [0.1, 0.0]];
    let base = StateSpace::new(a3.clone(), b3.clone(), c3.clone(), d.clone()).unwrap();
    // x4 = copy of x3 (same dynamics, same input); the output splits x3's weight
    let a4 = mat![[0.0, 1.0, 0.0, 0.0], [-9.0, -0.6, 1.0, 1.0], [0.0, 0.0, -5.0, 0.0], [0.0, 0.0, 0.0, -5.0]];
    let b4 = mat![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.0, 1.0]];
    let c4 = mat![[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.25, 0.75]];
    let mut dup = StateSpace::new(a4, b4, c4, d).unwrap();
    dup.input_names = vec!["force".into(), "road".into()];
    dup.output_names = vec!["pos".into(), "vel".into()];
    (base, dup)
}

#[test]
fn minreal_removes_duplicated_state_and_names_the_mode() {
    let (base, dup) = plant_with_duplicate();
    let omegas = [0.0, 0.3, 2.9, 3.0, 10.0, 100.0];
    for seed in [0u64, 1, 2] {
        let sys = if seed == 0 { dup.clone() } else {
            let mut s = transformed(&dup, random_similarity(&mut rng(seed), 4).as_ref());
            s.input_names = dup.input_names.clone();
            s.output_names = dup.output_names.clone();
            s
        };
        let m = minreal(&sys, None).unwrap();
        assert_eq!(m.sys.nx(), 3, "seed {seed}");
        let removed: Vec<Complex64> = m.removed_uncontrollable.iter().chain(&m.removed_unobservable).copied().collect();
        assert_eq!(removed.len(), 1);
        assert!(has_close(&removed, Complex64::new(-5.0, 0.0), 1e-9), "{removed:?}");
        // the duplicate is driven like x3, so x3 - x4 is uncontrollable
        assert_eq!(m.removed_uncontrollable.len(), 1);
        assert!(freq_rel_diff(&base, &m.sys, &omegas) < 1e-12);
        assert_eq!(m.sys.state_names, vec!["x0", "x1", "x2"]);
        assert_eq!(m.sys.input_names, dup.input_names);
        assert_eq!(m.sys.output_names, dup.output_names);
        // idempotent: nothing more to remove, returned unchanged
        let again = minreal(&m.sys, None).unwrap();
        assert_eq!(again.sys, m.sys);
        assert!(again.removed_uncontrollable.is_empty() && again.removed_unobservable.is_empty());
    }
}

#[test]
fn minreal_reports_uncontrollable_and_unobservable_modes() {
    let mut r = rng(11);
    let t = random_similarity(&mut r, 4);
    let ti = inv(t.as_ref());
    let a = &t * modal_blocks(-3.0) * &ti;
    let b = &t * col(&[1.0, 1.0, 0.0, 1.0]);
    let c = row(&[1.0, 0.0, 1.0, 0.0]) * &ti;
    let sys = StateSpace::new(a, b, c, mat![[0.0]]).unwrap();
    let m = minreal(&sys, None).unwrap();
    assert_eq!(m.sys.nx(), 2);
    assert_eq!(m.removed_uncontrollable.len(), 1);
    assert!(has_close(&m.removed_uncontrollable, Complex64::new(-3.0, 0.0), 1e-9));
    assert_eq!(m.removed_unobservable.len(), 1);
    assert!(has_close(&m.removed_unobservable, Complex64::new(-0.5, 0.0), 1e-9));
    let poles = m.sys.poles().unwrap();
    assert!(has_close(&poles, Complex64::new(-1.0, 2.0), 1e-9) && has_close(&poles, Complex64::new(-1.0, -2.0), 1e-9));
    // the kept part has the transfer function of the pair alone: y = x1 of the
    // modal pair driven by [1; 1]
    let pair = StateSpace::new(mat![[-1.0, 2.0], [-2.0, -1.0]], col(&[1.0, 1.0]), row(&[1.0, 0.0]), mat![[0.0]]).unwrap();
    assert!(freq_rel_diff(&pair, &m.sys, &[0.0, 0.5, 2.0, 7.0]) < 1e-12);
    // a minimal system is returned unchanged, names included
    let mut named = pair.clone();
    named.state_names = vec!["p".into(), "q".into()];
    assert_eq!(minreal(&named, None).unwrap().sys, named);
}

// ------------------------------------------------------------- bad inputs

#[test]
fn bad_inputs_give_typed_errors() {
    let good = StateSpace::new(mat![[-1.0, 0.0], [1.0, -2.0]], mat![[1.0], [0.0]], mat![[0.0, 1.0]], mat![[0.0]]).unwrap();
    let mut nan = good.clone();
    nan.a[(1, 0)] = f64::NAN;
    assert!(matches!(c2d(&nan, 0.1), Err(Error::NonFinite(_))));
    assert!(matches!(minreal(&nan, None), Err(Error::NonFinite(_))));
    assert!(matches!(hinf_norm(&nan), Err(Error::NonFinite(_))));
    assert!(matches!(expm(mat![[1.0, f64::INFINITY], [0.0, 1.0]].as_ref()), Err(Error::NonFinite(_))));
    for dt in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(c2d(&good, dt), Err(Error::InvalidParameter { .. })), "dt = {dt}");
    }
    let discrete = c2d(&good, 0.1).unwrap();
    assert!(matches!(c2d(&discrete, 0.1), Err(Error::InvalidParameter { .. })));
    // a discrete system's response is on the unit circle (lti::freqresp's
    // tests); the H-infinity estimate stays continuous-only, and an edited
    // sample time that is not > 0 is refused
    assert!(freqresp(&discrete, &[1.0]).is_ok());
    assert!(matches!(hinf_norm(&discrete), Err(Error::InvalidParameter { .. })));
    let mut bad_dt = discrete.clone();
    bad_dt.dt_s = Some(-1.0);
    assert!(matches!(freqresp(&bad_dt, &[1.0]), Err(Error::InvalidParameter { .. })));
    let mut shape = good.clone();
    shape.b = Mat::zeros(3, 1);
    assert!(matches!(minreal(&shape, None), Err(Error::Dimension(_))));
    assert!(matches!(freqresp(&shape, &[1.0]), Err(Error::Dimension(_))));
    assert!(matches!(expm(Mat::<f64>::zeros(2, 3).as_ref()), Err(Error::Dimension(_))));
    assert!(matches!(ctrb(good.a.as_ref(), Mat::<f64>::zeros(3, 1).as_ref()), Err(Error::Dimension(_))));
    assert!(matches!(obsv(good.a.as_ref(), Mat::<f64>::zeros(1, 3).as_ref()), Err(Error::Dimension(_))));
    assert!(matches!(uncontrollable_modes(good.a.as_ref(), Mat::<f64>::zeros(1, 1).as_ref(), None), Err(Error::Dimension(_))));
    assert!(matches!(numerical_rank(mat![[f64::NAN]].as_ref(), None), Err(Error::NonFinite(_))));
    assert!(matches!(minreal(&good, Some(-1.0)), Err(Error::InvalidParameter { .. })));
}

// ------------------------------------------------ gramians and reduction

/// Solves `A X + X A' + Q = 0` by the Kronecker form
/// `(I (x) A + A (x) I) vec X = -vec Q` (dense LU; independent of `lyap`).
fn lyap_kron(a: MatRef<'_, f64>, q: MatRef<'_, f64>) -> Mat<f64> {
    use faer::linalg::solvers::Solve;
    let n = a.nrows();
    let k = Mat::from_fn(n * n, n * n, |r, c| {
        let (i, j) = (r % n, r / n); // vec index of X[i, j]
        let (p, l) = (c % n, c / n);
        let mut v = 0.0;
        if l == j {
            v += a[(i, p)];
        }
        if p == i {
            v += a[(j, l)];
        }
        v
    });
    let rhs = Mat::from_fn(n * n, 1, |r, _| -q[(r % n, r / n)]);
    let x = k.full_piv_lu().solve(&rhs);
    Mat::from_fn(n, n, |i, j| x[(i + j * n, 0)])
}

/// HSVs as `sqrt(eig(P Q))` with Kronecker-solved gramians, descending.
fn hsv_reference(sys: &StateSpace) -> Vec<f64> {
    let p = lyap_kron(sys.a.as_ref(), (&sys.b * sys.b.transpose()).as_ref());
    let q = lyap_kron(sys.a.transpose(), (sys.c.transpose() * &sys.c).as_ref());
    let mut h: Vec<f64> = (&p * &q).eigenvalues().unwrap().iter().map(|l| l.re.max(0.0).sqrt()).collect();
    h.sort_by(|x, y| y.total_cmp(x));
    h
}

/// A stable 9-state, 2-input, 2-output system with poles spread over three
/// decades, in random (non-modal) coordinates.
fn stable_test_system(seed: u64) -> StateSpace {
    let mut r = rng(seed);
    let modal = block_diag(&[
        mat![[-0.5]],
        mat![[-1.0, 3.0], [-3.0, -1.0]],
        mat![[-2.0]],
        mat![[-8.0, 20.0], [-20.0, -8.0]],
        mat![[-30.0]],
        mat![[-100.0, 5.0], [-5.0, -100.0]],
    ]);
    let t = random_similarity(&mut r, 9);
    let b = random_mat(&mut r, 9, 2, 1.0);
    let c = random_mat(&mut r, 2, 9, 1.0);
    let d = random_mat(&mut r, 2, 2, 0.1);
    transformed(&StateSpace::new(modal, b, c, d).unwrap(), t.as_ref())
}

/// `G1 - G2` as one state-space system.
fn difference(g1: &StateSpace, g2: &StateSpace) -> StateSpace {
    let (n1, n2) = (g1.nx(), g2.nx());
    let a = block_diag(&[g1.a.clone(), g2.a.clone()]);
    let b = Mat::from_fn(n1 + n2, g1.nu(), |i, j| if i < n1 { g1.b[(i, j)] } else { g2.b[(i - n1, j)] });
    let c = Mat::from_fn(g1.ny(), n1 + n2, |i, j| if j < n1 { g1.c[(i, j)] } else { -g2.c[(i, j - n1)] });
    StateSpace::new(a, b, c, &g1.d - &g2.d).unwrap()
}

fn dc_gain(sys: &StateSpace) -> Mat<f64> {
    use faer::linalg::solvers::Solve;
    &sys.d - &sys.c * sys.a.full_piv_lu().solve(&sys.b)
}

#[test]
fn gram_of_diagonal_system_matches_closed_form() {
    // A = diag(a), P_ij = -b_i b_j / (a_i + a_j)
    let a = [-1.0, -2.5, -7.0];
    let b = [1.0, -2.0, 0.5];
    let sys = StateSpace::new(
        Mat::from_fn(3, 3, |i, j| if i == j { a[i] } else { 0.0 }),
        col(&b),
        row(&[0.3, 1.0, -1.0]),
        mat![[0.0]],
    )
    .unwrap();
    let p = gram(&sys, GramKind::Controllability).unwrap();
    let want = Mat::from_fn(3, 3, |i, j| -b[i] * b[j] / (a[i] + a[j]));
    assert!(max_diff(p.as_ref(), want.as_ref()) < 1e-14);
    let l = gram_factor(&sys, GramKind::Observability).unwrap();
    let q = gram(&sys, GramKind::Observability).unwrap();
    assert!(max_diff((&l * l.transpose()).as_ref(), q.as_ref()) < 1e-14);
    let unstable = StateSpace::new(mat![[-1.0, 0.0], [0.0, 0.2]], mat![[1.0], [1.0]], mat![[1.0, 1.0]], mat![[0.0]]).unwrap();
    match gram(&unstable, GramKind::Controllability) {
        Err(Error::NoSolution(msg)) => assert!(msg.contains("0.2"), "{msg}"),
        other => panic!("expected NoSolution, got {other:?}"),
    }
}

#[test]
fn hsv_match_sqrt_eig_pq_and_are_similarity_invariant() {
    let sys = stable_test_system(21);
    let h = hsvd(&sys).unwrap();
    let want = hsv_reference(&sys);
    assert_eq!(h.len(), 9);
    for (x, y) in h.iter().zip(&want) {
        assert!((x - y).abs() < 1e-10 * want[0], "{h:?} vs {want:?}");
    }
    assert!(h.windows(2).all(|w| w[0] >= w[1]));
    for seed in [3u64, 4] {
        let t = random_similarity(&mut rng(seed), 9);
        let ht = hsvd(&transformed(&sys, t.as_ref())).unwrap();
        for (x, y) in h.iter().zip(&ht) {
            assert!((x - y).abs() < 1e-10 * h[0], "seed {seed}: {h:?} vs {ht:?}");
        }
    }
}

#[test]
fn balanced_truncation_error_is_between_the_hankel_bounds() {
    let sys = stable_test_system(21);
    for method in [BalredMethod::Truncate, BalredMethod::MatchDc] {
        for r in [1usize, 3, 5, 7] {
            let red = balred(&sys, ReductionOrder::Order(r), method).unwrap();
            assert_eq!((red.order, red.sys.nx(), red.n_unstable), (r, r, 0));
            let bound: f64 = 2.0 * red.hsv[r..].iter().sum::<f64>();
            assert!((red.error_bound - bound).abs() <= 1e-14 * bound);
            let err = hinf_norm(&difference(&sys, &red.sys)).unwrap().value;
            // Glover: sigma_{r+1} <= ||G - G_r||_inf <= 2 sum_{i > r} sigma_i
            assert!(err <= red.error_bound * (1.0 + 1e-8), "{method:?} r {r}: {err:e} > {:e}", red.error_bound);
            assert!(err >= red.hsv[r] * (1.0 - 1e-8), "{method:?} r {r}: {err:e} < {:e}", red.hsv[r]);
            // projections: T_left T_right = I
            let tt = &red.t_left * &red.t_right;
            assert!(max_diff(tt.as_ref(), Mat::<f64>::identity(r, r).as_ref()) < 1e-9);
            assert_eq!(red.sys.state_names[0], "xr0");
            assert_eq!(red.sys.input_names, sys.input_names);
            assert_eq!(red.sys.output_names, sys.output_names);
            if method == BalredMethod::Truncate {
                let ar = &red.t_left * &sys.a * &red.t_right;
                assert!(max_diff(ar.as_ref(), red.sys.a.as_ref()) < 1e-9 * sys.a.norm_max());
            }
        }
    }
}

#[test]
fn reduced_step_response_stays_within_the_bound() {
    // peak-to-peak: |y - y_r|_inf <= ||g - g_r||_L1 |u|_inf, and for balanced
    // truncation ||g - g_r||_L1 <= 4 sum_{i > r} sigma_i = 2 error_bound
    // (Glover, Curtain & Partington 1988; Lam & Anderson 1992)
    let sys = stable_test_system(22);
    let red = balred(&sys, ReductionOrder::Order(4), BalredMethod::Truncate).unwrap();
    let dt = 0.01;
    let (full_d, red_d) = (c2d(&sys, dt).unwrap(), c2d(&red.sys, dt).unwrap());
    let u = col(&[1.0, 0.0]);
    let mut x = Mat::<f64>::zeros(9, 1);
    let mut xr = Mat::<f64>::zeros(4, 1);
    let mut worst = 0.0f64;
    for _ in 0..1000 {
        let y = &full_d.c * &x + &full_d.d * &u;
        let yr = &red_d.c * &xr + &red_d.d * &u;
        worst = worst.max(max_diff(y.as_ref(), yr.as_ref()));
        x = &full_d.a * &x + &full_d.b * &u;
        xr = &red_d.a * &xr + &red_d.b * &u;
    }
    assert!(worst > 0.0 && worst <= 2.0 * red.error_bound, "{worst:e} vs {:e}", red.error_bound);
}

#[test]
fn match_dc_preserves_the_dc_gain() {
    let sys = stable_test_system(23);
    let want = dc_gain(&sys);
    for r in [0usize, 1, 2, 4, 8] {
        let red = balred(&sys, ReductionOrder::Order(r), BalredMethod::MatchDc).unwrap();
        let got = if r == 0 { red.sys.d.clone() } else { dc_gain(&red.sys) };
        assert!(max_diff(got.as_ref(), want.as_ref()) < 1e-10 * want.norm_max(), "r = {r}");
    }
    // truncation does not (the test can tell the two apart)
    let tr = balred(&sys, ReductionOrder::Order(2), BalredMethod::Truncate).unwrap();
    assert!(max_diff(dc_gain(&tr.sys).as_ref(), want.as_ref()) > 1e-6);
}

#[test]
fn unstable_poles_are_kept_exactly() {
    let stable = stable_test_system(24);
    let mut r = rng(25);
    // append unstable modes +0.5 and 0.2 +- 1j, then mix everything
    let a = block_diag(&[stable.a.clone(), mat![[0.5]], mat![[0.2, 1.0], [-1.0, 0.2]]]);
    let bu = random_mat(&mut r, 3, 2, 1.0);
    let cu = random_mat(&mut r, 2, 3, 1.0);
    let b = Mat::from_fn(12, 2, |i, j| if i < 9 { stable.b[(i, j)] } else { bu[(i - 9, j)] });
    let c = Mat::from_fn(2, 12, |i, j| if j < 9 { stable.c[(i, j)] } else { cu[(i, j - 9)] });
    let t = random_similarity(&mut r, 12);
    let sys = transformed(&StateSpace::new(a, b, c, stable.d.clone()).unwrap(), t.as_ref());

    // HSVs are those of the stable part alone
    let h = hsvd(&sys).unwrap();
    let want = hsv_reference(&stable);
    assert_eq!(h.len(), 9);
    for (x, y) in h.iter().zip(&want) {
        assert!((x - y).abs() < 1e-9 * want[0], "{h:?} vs {want:?}");
    }

    for method in [BalredMethod::Truncate, BalredMethod::MatchDc] {
        let red = balred(&sys, ReductionOrder::Order(7), method).unwrap();
        assert_eq!((red.order, red.n_unstable, red.sys.nx()), (7, 3, 7));
        let poles = red.sys.poles().unwrap();
        for p in [Complex64::new(0.5, 0.0), Complex64::new(0.2, 1.0), Complex64::new(0.2, -1.0)] {
            assert!(has_close(&poles, p, 1e-9), "{p} not among {poles:?}");
        }
        assert_eq!(poles.iter().filter(|p| p.re >= 0.0).count(), 3);
        // G - G_r = G_s - G_s,r: compare with the same reduction of the stable part alone
        let red_s = balred(&stable, ReductionOrder::Order(4), method).unwrap();
        let omegas: Vec<f64> = (0..60).map(|k| 10f64.powf(-2.0 + 5.0 * k as f64 / 59.0)).collect();
        let g = freqresp(&sys, &omegas).unwrap();
        let gr = freqresp(&red.sys, &omegas).unwrap();
        let gs = freqresp(&stable, &omegas).unwrap();
        let gsr = freqresp(&red_s.sys, &omegas).unwrap();
        for k in 0..omegas.len() {
            let e = &g[k] - &gr[k];
            let es = &gs[k] - &gsr[k];
            let sigma = e.singular_values().unwrap()[0];
            assert!(sigma <= red.error_bound * (1.0 + 1e-8));
            for j in 0..2 {
                for i in 0..2 {
                    assert!((e[(i, j)] - es[(i, j)]).norm() < 1e-8 * (1.0 + gs[k].norm_max()));
                }
            }
        }
        let tt = &red.t_left * &red.t_right;
        assert!(max_diff(tt.as_ref(), Mat::<f64>::identity(7, 7).as_ref()) < 1e-8);
    }
    // an order below the number of unstable poles is rejected
    assert!(matches!(
        balred(&sys, ReductionOrder::Order(2), BalredMethod::Truncate),
        Err(Error::InvalidParameter { .. })
    ));
}

#[test]
fn hsv_threshold_and_order_errors() {
    let sys = stable_test_system(26);
    let h = hsvd(&sys).unwrap();
    let t = 0.5 * (h[2] + h[3]);
    let red = balred(&sys, ReductionOrder::HsvThreshold(t), BalredMethod::Truncate).unwrap();
    assert_eq!(red.order, 3);
    for bad in [ReductionOrder::Order(10), ReductionOrder::HsvThreshold(f64::NAN), ReductionOrder::HsvThreshold(-1.0)] {
        assert!(matches!(balred(&sys, bad, BalredMethod::Truncate), Err(Error::InvalidParameter { .. })), "{bad:?}");
    }
    let mut nan = sys.clone();
    nan.c[(0, 0)] = f64::NAN;
    assert!(matches!(balred(&nan, ReductionOrder::Order(2), BalredMethod::Truncate), Err(Error::NonFinite(_))));
    assert!(matches!(hsvd(&nan), Err(Error::NonFinite(_))));
    assert!(matches!(gram(&nan, GramKind::Observability), Err(Error::NonFinite(_))));
    let mut shape = sys.clone();
    shape.d = Mat::zeros(1, 1);
    assert!(matches!(balred(&shape, ReductionOrder::Order(2), BalredMethod::MatchDc), Err(Error::Dimension(_))));
}

#[test]
fn degenerate_sizes_and_all_unstable() {
    // all poles unstable: nothing to reduce, no HSVs, the system is kept
    let sys = StateSpace::new(mat![[0.5, 1.0], [0.0, 2.0]], mat![[1.0], [1.0]], mat![[1.0, 0.0]], mat![[0.0]]).unwrap();
    assert!(hsvd(&sys).unwrap().is_empty());
    let red = balred(&sys, ReductionOrder::Order(2), BalredMethod::Truncate).unwrap();
    assert_eq!((red.order, red.n_unstable, red.error_bound), (2, 2, 0.0));
    assert!(max_diff(red.sys.a.as_ref(), sys.a.as_ref()) == 0.0);
    // a static gain (no states)
    let gain = StateSpace::new(Mat::zeros(0, 0), Mat::zeros(0, 1), Mat::zeros(1, 0), mat![[2.0]]).unwrap();
    assert!(hsvd(&gain).unwrap().is_empty());
    let g = freqresp(&gain, &[1.0]).unwrap();
    assert_eq!(g[0][(0, 0)], Complex64::new(2.0, 0.0));
    assert_eq!(minreal(&gain, None).unwrap().sys, gain);
    assert_eq!(c2d(&gain, 0.1).unwrap().d, gain.d);
    assert_eq!(balred(&gain, ReductionOrder::Order(0), BalredMethod::MatchDc).unwrap().sys.d, gain.d);
    // no inputs: everything is uncontrollable
    let free = StateSpace::new(mat![[-1.0]], Mat::zeros(1, 0), mat![[1.0]], Mat::zeros(1, 0)).unwrap();
    let m = minreal(&free, None).unwrap();
    assert_eq!(m.sys.nx(), 0);
    assert_eq!(m.removed_uncontrollable, vec![Complex64::new(-1.0, 0.0)]);
}

#[test]
fn full_car_model_reduces_within_the_bound() {
    use fullcar::model::{build_model, ModelKind};
    use fullcar::params::{Actuator, VehicleParams};
    let sys = build_model(&VehicleParams::thesis(), ModelKind::Full, &Actuator::Ideal).unwrap();
    let n = sys.nx();
    let h = hsvd(&sys).unwrap();
    assert_eq!(h.len(), n);
    // HSVs vs the independent sqrt(eig(P Q)) on this badly scaled physical model
    let want = hsv_reference(&sys);
    for (x, y) in h.iter().zip(&want) {
        assert!((x - y).abs() < 1e-8 * want[0], "{h:?} vs {want:?}");
    }
    for method in [BalredMethod::Truncate, BalredMethod::MatchDc] {
        let red = balred(&sys, ReductionOrder::Order(8), method).unwrap();
        let err = hinf_norm(&difference(&sys, &red.sys)).unwrap().value;
        assert!(err <= red.error_bound * (1.0 + 1e-6) && err >= red.hsv[8] * (1.0 - 1e-6), "{method:?}: {err:e} bound {:e}", red.error_bound);
        assert_eq!(red.sys.input_names, sys.input_names);
    }
}
