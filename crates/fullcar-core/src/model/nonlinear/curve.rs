//! A piecewise-linear curve, extrapolated linearly past its ends.

/// `y(x)` through ascending points, linear between them and continued with
/// the end segments' slopes beyond them. Evaluation does not allocate.
#[derive(Debug, Clone, PartialEq)]
pub struct PiecewiseLinear {
    points: Vec<[f64; 2]>,
}

impl PiecewiseLinear {
    /// A curve through `points` (at least two, `x` strictly ascending: the
    /// callers' tables are validated to be so).
    pub fn new(points: Vec<[f64; 2]>) -> Self {
        debug_assert!(points.len() >= 2 && points.windows(2).all(|w| w[0][0] < w[1][0]));
        Self { points }
    }

    /// The curve's value at `x`.
    #[inline]
    pub fn eval(&self, x: f64) -> f64 {
        let p = &self.points;
        // The segment [i, i + 1] holding x (the first or last one outside).
        let i = p.partition_point(|q| q[0] <= x).clamp(1, p.len() - 1) - 1;
        let ([x0, y0], [x1, y1]) = (p[i], p[i + 1]);
        y0 + (y1 - y0) * ((x - x0) / (x1 - x0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_and_extrapolates_linearly() {
        let c = PiecewiseLinear::new(vec![[-1.0, -3.0], [0.0, 0.0], [2.0, 2.0]]);
        for (x, y) in [(-2.0, -6.0), (-1.0, -3.0), (-0.5, -1.5), (0.0, 0.0), (1.0, 1.0), (2.0, 2.0), (5.0, 5.0)] {
            assert!((c.eval(x) - y).abs() < 1e-15, "{x}: {} vs {y}", c.eval(x));
        }
    }
}
