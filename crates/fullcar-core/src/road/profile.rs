//! Two road tracks (left, right) sampled in distance, evaluated by linear
//! interpolation without allocating.

/// How distance maps to samples, and what lies outside the samples.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Grid {
    /// `n` samples spaced `dx_m` from distance 0, repeating with period
    /// `n dx_m` (a sum of harmonics on lines `k / (n dx_m)` is periodic).
    Periodic { dx_m: f64 },
    /// Strictly increasing sample distances; the end values are held outside.
    Points(Vec<f64>),
}

/// One track: heights and slopes (dz/dx) at the grid's samples.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Track {
    pub z_m: Vec<f64>,
    pub slope: Vec<f64>,
}

/// Left and right tracks on a common grid. The road starts at the first
/// sample, distance `start_m` (0 for a generated road, the first row of a
/// measured one): it is flat at zero height before it, and an optional
/// raised-cosine fade-in over `[start_m, start_m + fade_in_m]` blends it in.
/// [`starting_at_zero`](Self::starting_at_zero) shifts each track so that it
/// starts at zero height.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct TrackPair {
    pub grid: Grid,
    pub left: Track,
    pub right: Track,
    pub start_m: f64,
    pub fade_in_m: f64,
}

/// Index of the sample at or before `x` and the fraction towards the next
/// (periodic wrap or end hold; in hold mode outside the samples the fraction is 0
/// and `inside` is false).
struct Locus {
    i: usize,
    j: usize,
    frac: f64,
    inside: bool,
}

impl Grid {
    fn locate(&self, x_m: f64, n: usize) -> Locus {
        match self {
            Grid::Periodic { dx_m } => {
                let u = x_m / dx_m;
                let fl = u.floor();
                let i = (fl as i64).rem_euclid(n as i64) as usize;
                Locus { i, j: (i + 1) % n, frac: u - fl, inside: true }
            }
            Grid::Points(d) => {
                let last = d.len() - 1;
                if x_m <= d[0] {
                    return Locus { i: 0, j: 0, frac: 0.0, inside: false };
                }
                if x_m >= d[last] {
                    return Locus { i: last, j: last, frac: 0.0, inside: false };
                }
                // d[i] < x < d[i+1]
                let i = d.partition_point(|&v| v <= x_m) - 1;
                Locus { i, j: i + 1, frac: (x_m - d[i]) / (d[i + 1] - d[i]), inside: true }
            }
        }
    }
}

impl Track {
    fn lerp(v: &[f64], l: &Locus) -> f64 {
        v[l.i] + l.frac * (v[l.j] - v[l.i])
    }
}

impl TrackPair {
    /// The tracks shifted by a constant each so that both start at zero
    /// height at `start_m` (their first sample). A constant offset of the
    /// road is no roughness (ISO 8608 classifies by the PSD, which a
    /// constant changes at n = 0 only), but a car that starts in
    /// equilibrium on a flat road at height 0 meets it as a step at t = 0.
    pub fn starting_at_zero(mut self) -> Self {
        for t in [&mut self.left, &mut self.right] {
            let z0 = t.z_m[0];
            t.z_m.iter_mut().for_each(|z| *z -= z0);
        }
        self
    }

    /// Height (m) and slope dz/dx of the left (`left = true`) or right track at distance `x_m`.
    pub fn eval(&self, x_m: f64, left: bool) -> (f64, f64) {
        let u = x_m - self.start_m;
        if u <= 0.0 {
            return (0.0, 0.0);
        }
        let track = if left { &self.left } else { &self.right };
        let l = self.grid.locate(x_m, track.z_m.len());
        let z = Track::lerp(&track.z_m, &l);
        let s = match (&self.grid, l.inside) {
            (_, false) => 0.0,
            // Measured profiles: the slope of the linear interpolation itself.
            (Grid::Points(_), true) => track.slope[l.i],
            (Grid::Periodic { .. }, true) => Track::lerp(&track.slope, &l),
        };
        if self.fade_in_m <= 0.0 || u >= self.fade_in_m {
            return (z, s);
        }
        let k = std::f64::consts::PI / self.fade_in_m;
        let w = 0.5 * (1.0 - (k * u).cos());
        let dw = 0.5 * k * (k * u).sin();
        (w * z, w * s + dw * z)
    }
}
