//! Helpers shared by the integration tests. They are written independently
//! of the library's own numerics so that they can serve as references.
#![allow(dead_code)]

use faer::linalg::solvers::Solve;
use faer::Mat;
use fullcar::lti::StateSpace;
use num_complex::Complex64;

/// `C (s I - A)^-1 B + D` at one complex frequency, by a direct dense solve.
pub fn transfer_at(sys: &StateSpace, s: Complex64) -> Mat<Complex64> {
    let n = sys.nx();
    let m = Mat::from_fn(n, n, |i, j| {
        let a = Complex64::new(sys.a[(i, j)], 0.0);
        if i == j { s - a } else { -a }
    });
    let b = Mat::from_fn(n, sys.nu(), |i, j| Complex64::new(sys.b[(i, j)], 0.0));
    let x = m.partial_piv_lu().solve(&b);
    Mat::from_fn(sys.ny(), sys.nu(), |i, j| {
        let mut v = Complex64::new(sys.d[(i, j)], 0.0);
        for k in 0..n {
            v += sys.c[(i, k)] * x[(k, j)];
        }
        v
    })
}

/// The DC gain `-C A^-1 B + D`.
pub fn dc_gain(sys: &StateSpace) -> Mat<f64> {
    let g = transfer_at(sys, Complex64::new(0.0, 0.0));
    Mat::from_fn(g.nrows(), g.ncols(), |i, j| g[(i, j)].re)
}

/// Response of output `out` to a combination of inputs `(name, weight)`.
pub fn combo(sys: &StateSpace, g: &Mat<Complex64>, out: &str, inputs: &[(&str, f64)]) -> Complex64 {
    let i = sys.output_index(out).expect("output");
    inputs
        .iter()
        .map(|(n, w)| g[(i, sys.input_index(n).expect("input"))] * *w)
        .sum()
}

/// Classic fixed-step RK4 of `x' = A x` (free response), written out here
/// as an independent reference.
pub fn rk4_free(a: &Mat<f64>, x0: &[f64], dt: f64, steps: usize, mut each: impl FnMut(usize, &[f64])) {
    let n = x0.len();
    let f = |x: &[f64]| -> Vec<f64> { (0..n).map(|i| (0..n).map(|j| a[(i, j)] * x[j]).sum()).collect() };
    let mut x = x0.to_vec();
    for k in 0..steps {
        let k1 = f(&x);
        let x2: Vec<f64> = (0..n).map(|i| x[i] + 0.5 * dt * k1[i]).collect();
        let k2 = f(&x2);
        let x3: Vec<f64> = (0..n).map(|i| x[i] + 0.5 * dt * k2[i]).collect();
        let k3 = f(&x3);
        let x4: Vec<f64> = (0..n).map(|i| x[i] + dt * k3[i]).collect();
        let k4 = f(&x4);
        for i in 0..n {
            x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        each(k + 1, &x);
    }
}
