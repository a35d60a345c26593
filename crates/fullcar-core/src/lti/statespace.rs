//! The named continuous- or discrete-time state-space system.

use super::check;
use crate::error::{Error, Result};
use faer::{Mat, MatRef};
use num_complex::Complex64;

/// A linear time-invariant system `dx/dt = A x + B u, y = C x + D u`
/// (or `x[k+1] = A x[k] + B u[k]` when `dt_s` is `Some`), with a name for
/// every state, input and output.
///
/// ```
/// use faer::mat;
/// use fullcar_core::lti::StateSpace;
/// let sys = StateSpace::new(
///     mat![[0.0, 1.0], [-4.0, -0.4]],
///     mat![[0.0], [1.0]],
///     mat![[1.0, 0.0]],
///     mat![[0.0]],
/// ).unwrap();
/// assert_eq!(sys.nx(), 2);
/// let p = sys.poles().unwrap();
/// assert!((p[0].norm() - 2.0).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    /// State matrix, `nx x nx`.
    pub a: Mat<f64>,
    /// Input matrix, `nx x nu`.
    pub b: Mat<f64>,
    /// Output matrix, `ny x nx`.
    pub c: Mat<f64>,
    /// Feed-through matrix, `ny x nu`.
    pub d: Mat<f64>,
    /// One name per state.
    pub state_names: Vec<String>,
    /// One name per input.
    pub input_names: Vec<String>,
    /// One name per output.
    pub output_names: Vec<String>,
    /// Sample time of a discrete-time system; `None` for continuous time.
    pub dt_s: Option<f64>,
}

fn default_names(prefix: &str, n: usize) -> Vec<String> {
    (0..n).map(|i| format!("{prefix}{i}")).collect()
}

impl StateSpace {
    /// A continuous-time system with default names `x0.., u0.., y0..`.
    /// Shapes must conform and every entry must be finite.
    pub fn new(a: Mat<f64>, b: Mat<f64>, c: Mat<f64>, d: Mat<f64>) -> Result<Self> {
        let (nx, nu, ny) = (a.nrows(), b.ncols(), c.nrows());
        Self::with_names(
            a,
            b,
            c,
            d,
            default_names("x", nx),
            default_names("u", nu),
            default_names("y", ny),
        )
    }

    /// A continuous-time system with the given names.
    pub fn with_names(
        a: Mat<f64>,
        b: Mat<f64>,
        c: Mat<f64>,
        d: Mat<f64>,
        state_names: Vec<String>,
        input_names: Vec<String>,
        output_names: Vec<String>,
    ) -> Result<Self> {
        let nx = check::square("A", a.as_ref())?;
        let nu = b.ncols();
        let ny = c.nrows();
        check::shape("B", b.as_ref(), nx, nu)?;
        check::shape("C", c.as_ref(), ny, nx)?;
        check::shape("D", d.as_ref(), ny, nu)?;
        for (name, m) in [("A", &a), ("B", &b), ("C", &c), ("D", &d)] {
            check::finite(name, m.as_ref())?;
        }
        for (what, names, n) in [
            ("state_names", &state_names, nx),
            ("input_names", &input_names, nu),
            ("output_names", &output_names, ny),
        ] {
            if names.len() != n {
                return Err(Error::Dimension(format!("{what} has {} names for {n} signals", names.len())));
            }
        }
        Ok(Self { a, b, c, d, state_names, input_names, output_names, dt_s: None })
    }

    /// The same system with sample time `dt_s`: `Some(dt)` (finite, > 0)
    /// makes it discrete-time, `None` continuous-time.
    ///
    /// Errors: `dt_s` not finite or not > 0 ([`Error::InvalidParameter`]).
    ///
    /// ```
    /// use faer::mat;
    /// use fullcar_core::lti::StateSpace;
    /// let sys = StateSpace::new(mat![[0.5]], mat![[1.0]], mat![[1.0]], mat![[0.0]]).unwrap();
    /// assert_eq!(sys.with_sample_time(Some(0.1)).unwrap().dt_s, Some(0.1));
    /// ```
    pub fn with_sample_time(mut self, dt_s: Option<f64>) -> Result<Self> {
        check_sample_time(dt_s)?;
        self.dt_s = dt_s;
        Ok(self)
    }

    /// Number of states.
    pub fn nx(&self) -> usize {
        self.a.nrows()
    }
    /// Number of inputs.
    pub fn nu(&self) -> usize {
        self.b.ncols()
    }
    /// Number of outputs.
    pub fn ny(&self) -> usize {
        self.c.nrows()
    }

    /// Index of the input called `name`.
    pub fn input_index(&self, name: &str) -> Result<usize> {
        find(&self.input_names, name, "input")
    }
    /// Index of the output called `name`.
    pub fn output_index(&self, name: &str) -> Result<usize> {
        find(&self.output_names, name, "output")
    }
    /// Index of the state called `name`.
    pub fn state_index(&self, name: &str) -> Result<usize> {
        find(&self.state_names, name, "state")
    }

    /// The same system keeping only the named inputs, in the given order.
    pub fn select_inputs(&self, names: &[&str]) -> Result<Self> {
        let idx = names.iter().map(|n| self.input_index(n)).collect::<Result<Vec<_>>>()?;
        let mut s = self.clone();
        s.b = select_cols(self.b.as_ref(), &idx);
        s.d = select_cols(self.d.as_ref(), &idx);
        s.input_names = idx.iter().map(|&i| self.input_names[i].clone()).collect();
        Ok(s)
    }

    /// The same system keeping only the named outputs, in the given order.
    pub fn select_outputs(&self, names: &[&str]) -> Result<Self> {
        let idx = names.iter().map(|n| self.output_index(n)).collect::<Result<Vec<_>>>()?;
        let mut s = self.clone();
        s.c = select_rows(self.c.as_ref(), &idx);
        s.d = select_rows(self.d.as_ref(), &idx);
        s.output_names = idx.iter().map(|&i| self.output_names[i].clone()).collect();
        Ok(s)
    }

    /// Inputs whose name starts with `prefix` (e.g. `"road_"`), in order.
    pub fn inputs_with_prefix(&self, prefix: &str) -> Vec<&str> {
        self.input_names.iter().filter(|n| n.starts_with(prefix)).map(|s| s.as_str()).collect()
    }

    /// Eigenvalues of `A` (the poles), in faer's order. `A` is balanced
    /// first (diagonal similarity by powers of 2, LAPACK `dgebal`-style):
    /// models mixing metres and newtons have entries spread over many
    /// orders of magnitude, and an unbalanced QR iteration can return
    /// visibly wrong eigenvalues for them.
    pub fn poles(&self) -> Result<Vec<Complex64>> {
        if self.nx() == 0 {
            return Ok(Vec::new());
        }
        balanced(self.a.as_ref())
            .eigenvalues()
            .map_err(|e| Error::Numerical(format!("eigenvalues of A did not converge: {e:?}")))
    }

    /// `A`, `B`, `C`, `D` as row-major nested vectors (for JSON and Python).
    pub fn to_rows(m: MatRef<'_, f64>) -> Vec<Vec<f64>> {
        (0..m.nrows()).map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect()).collect()
    }
}

/// Refuses a sample time that is not finite and > 0.
pub(crate) fn check_sample_time(dt_s: Option<f64>) -> Result<()> {
    match dt_s {
        Some(dt) if !(dt.is_finite() && dt > 0.0) => Err(Error::invalid("dt_s", "must be finite and > 0", dt)),
        _ => Ok(()),
    }
}

/// `E^-1 A E` with the balancing scaling `E` of `a`.
pub fn balanced(a: MatRef<'_, f64>) -> Mat<f64> {
    let e = super::balance::balance(a);
    Mat::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)] * e[j] / e[i])
}

fn find(names: &[String], name: &str, what: &str) -> Result<usize> {
    names.iter().position(|n| n == name).ok_or_else(|| Error::UnknownName {
        what: what.to_string(),
        name: name.to_string(),
        expected: names.join(", "),
    })
}

/// Columns `idx` of `m`.
pub(crate) fn select_cols(m: MatRef<'_, f64>, idx: &[usize]) -> Mat<f64> {
    Mat::from_fn(m.nrows(), idx.len(), |i, j| m[(i, idx[j])])
}

/// Rows `idx` of `m`.
pub(crate) fn select_rows(m: MatRef<'_, f64>, idx: &[usize]) -> Mat<f64> {
    Mat::from_fn(idx.len(), m.ncols(), |i, j| m[(idx[i], j)])
}
