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
        Self::interpolate(&self.points, x)
    }

    /// The steepest slope of any segment (the end segments continue beyond
    /// the table, so no slope of the curve exceeds it).
    pub fn max_slope(&self) -> f64 {
        Self::max_slope_of(&self.points)
    }

    /// The piecewise-linear interpolation of [`PiecewiseLinear::eval`] on a
    /// table held elsewhere (a bump stop's `force_table`): `points` with `x`
    /// strictly ascending, validated by their owner. Does not allocate; a
    /// table of fewer than two points (not validated) gives its one value or NaN,
    /// never a panic.
    #[inline]
    pub fn interpolate(points: &[[f64; 2]], x: f64) -> f64 {
        let p = points;
        if p.len() < 2 {
            return p.first().map_or(f64::NAN, |q| q[1]);
        }
        // The segment [i, i + 1] holding x (the first or last one outside).
        let i = p.partition_point(|q| q[0] <= x).clamp(1, p.len() - 1) - 1;
        let ([x0, y0], [x1, y1]) = (p[i], p[i + 1]);
        y0 + (y1 - y0) * ((x - x0) / (x1 - x0))
    }

    /// The steepest segment slope of `points` (0 for fewer than two points
    /// or none rising).
    pub fn max_slope_of(points: &[[f64; 2]]) -> f64 {
        points.windows(2).map(|w| (w[1][1] - w[0][1]) / (w[1][0] - w[0][0])).fold(0.0, f64::max)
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
        assert_eq!(c.max_slope(), 3.0);
        assert!(PiecewiseLinear::interpolate(&[], 1.0).is_nan());
        assert_eq!(PiecewiseLinear::interpolate(&[[0.0, 2.0]], 1.0), 2.0);
    }
}
