//! A resolved road: heights and rates under the four wheels at any time.

use super::events::{eval_events, Event};
use super::profile::TrackPair;

/// What the road is made of.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Source {
    /// Events in time (bumps, steps, sines), summed.
    Events(Vec<Event>),
    /// Two tracks sampled in distance; the front axle is at
    /// `origin_m + speed t`.
    Tracks { tracks: TrackPair, origin_m: f64 },
}

/// A validated road, ready to be evaluated (cheaply, without allocating) at
/// any time. Build it from a [`RoadSpec`](super::RoadSpec).
///
/// Wheels are ordered FL, FR, RL, RR; the rear wheels see what the front
/// wheels saw [`rear_delay_s`](Road::rear_delay_s) earlier
/// (`wheelbase / speed`). Heights are in m (z up), rates in m/s.
///
/// ```
/// use fullcar_core::road::{RoadContext, RoadSpec};
/// let spec = RoadSpec::from_toml_str(
///     "kind = \"bump\"\nheight_m = 0.05\nstart_s = 0.5\nwidth_s = 0.2\nspeed_mps = 10.0",
///     "<road>",
/// ).unwrap();
/// let road = spec.resolve(&RoadContext::new(2.8, 1.5)).unwrap();
/// let mut z = [0.0; 4];
/// road.heights(0.6, &mut z); // the middle of the bump under the front axle
/// assert!((z[0] - 0.05).abs() < 1e-12 && (z[1] - 0.05).abs() < 1e-12);
/// road.heights(0.6 + 0.28, &mut z); // 0.28 s later under the rear axle
/// assert!((z[2] - 0.05).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Road {
    pub(crate) speed_mps: f64,
    pub(crate) rear_delay_s: f64,
    pub(crate) source: Source,
    pub(crate) duration_hint_s: Option<f64>,
}

impl Road {
    /// Road heights under `[fl, fr, rl, rr]` at time `t_s`, m.
    pub fn heights(&self, t_s: f64, out: &mut [f64; 4]) {
        let mut rates = [0.0; 4];
        self.heights_and_rates(t_s, out, &mut rates);
    }

    /// Rates of the road heights under `[fl, fr, rl, rr]` at time `t_s`, m/s.
    pub fn rates(&self, t_s: f64, out: &mut [f64; 4]) {
        let mut heights = [0.0; 4];
        self.heights_and_rates(t_s, &mut heights, out);
    }

    /// Heights (m) and rates (m/s) together.
    pub fn heights_and_rates(&self, t_s: f64, heights: &mut [f64; 4], rates: &mut [f64; 4]) {
        self.heights_and_rates_many(&[t_s], std::slice::from_mut(heights), std::slice::from_mut(rates));
    }

    /// [`heights_and_rates`](Self::heights_and_rates) at each of `times_s`
    /// (sample `i` into `heights[i]`, `rates[i]`; the shortest of the three
    /// lengths): the same values, faster per sample (a simulation samples
    /// its road a block at a time).
    pub fn heights_and_rates_many(&self, times_s: &[f64], heights: &mut [[f64; 4]], rates: &mut [[f64; 4]]) {
        match &self.source {
            Source::Events(events) => eval_events(events, times_s, self.rear_delay_s, heights, rates),
            Source::Tracks { tracks, origin_m } => {
                for ((&t_s, h), r) in times_s.iter().zip(heights.iter_mut()).zip(rates.iter_mut()) {
                    let t_rear = t_s - self.rear_delay_s;
                    for (w, t) in [t_s, t_s, t_rear, t_rear].into_iter().enumerate() {
                        let (z, slope) = tracks.eval(origin_m + self.speed_mps * t, w % 2 == 0);
                        h[w] = z;
                        r[w] = slope * self.speed_mps;
                    }
                }
            }
        }
    }

    /// Forward speed, m/s.
    pub fn speed_mps(&self) -> f64 {
        self.speed_mps
    }

    /// Delay between the front and the rear wheels, s (`wheelbase / speed`;
    /// 0 for a sine with `in_phase_rear`).
    pub fn rear_delay_s(&self) -> f64 {
        self.rear_delay_s
    }

    /// A natural simulation length, s, where the road has one: the time the
    /// rear wheels leave the last bump or step, the time to drive a random
    /// or measured road once; `None` for a sine.
    pub fn duration_hint_s(&self) -> Option<f64> {
        self.duration_hint_s
    }
}
