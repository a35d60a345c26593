//! Discrete road events defined in time: raised-cosine bumps, steps and sines.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Which wheel tracks an event affects.
///
/// ```
/// use fullcar_core::road::Sides;
/// assert!(Sides::Left.includes_left() && !Sides::Left.includes_right());
/// assert!(Sides::Both.includes_left() && Sides::Both.includes_right());
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Sides {
    /// Both tracks (FL, FR, RL, RR).
    #[default]
    Both,
    /// The left track only (FL, RL; y positive, ISO 8855).
    Left,
    /// The right track only (FR, RR).
    Right,
}

impl Sides {
    /// Whether the left wheels (FL, RL) see the event.
    pub fn includes_left(self) -> bool {
        matches!(self, Sides::Both | Sides::Left)
    }

    /// Whether the right wheels (FR, RR) see the event.
    pub fn includes_right(self) -> bool {
        matches!(self, Sides::Both | Sides::Right)
    }

    /// Whether a wheel (index 0..4 in the order FL, FR, RL, RR) sees the event.
    pub(crate) fn includes_wheel(self, wheel: usize) -> bool {
        if wheel % 2 == 0 { self.includes_left() } else { self.includes_right() }
    }

    /// The wheels (FL, FR, RL, RR) that see the event.
    pub(crate) fn mask(self) -> [bool; 4] {
        std::array::from_fn(|w| self.includes_wheel(w))
    }
}

/// The shape of one event, as a function of the time `t_s` at which the
/// front axle meets it (already validated).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Shape {
    /// `z = h/2 (1 - cos(2 pi (t - start) / width))` on `[start, start + width]`.
    Bump { height_m: f64, start_s: f64, width_s: f64 },
    /// `z = h` for `t >= start`; the rate is 0 everywhere (the Dirac at the
    /// edge is not represented).
    Step { height_m: f64, start_s: f64 },
    /// `z = A sin(2 pi f (t - start))` for `t >= start`, 0 before.
    Sine { amplitude_m: f64, frequency_hz: f64, start_s: f64 },
}

/// One event on some of the tracks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Event {
    pub shape: Shape,
    /// Which wheels (FL, FR, RL, RR) see it.
    pub wheels: [bool; 4],
}

impl Shape {
    /// Height (m) and rate (m/s) at time `t_s`.
    pub fn eval(&self, t_s: f64) -> (f64, f64) {
        match *self {
            Shape::Bump { height_m, start_s, width_s } => {
                let tau = t_s - start_s;
                if !(0.0..=width_s).contains(&tau) {
                    return (0.0, 0.0);
                }
                let w = 2.0 * PI / width_s;
                (0.5 * height_m * (1.0 - (w * tau).cos()), 0.5 * height_m * w * (w * tau).sin())
            }
            Shape::Step { height_m, start_s } => (if t_s >= start_s { height_m } else { 0.0 }, 0.0),
            Shape::Sine { amplitude_m, frequency_hz, start_s } => {
                if t_s < start_s {
                    return (0.0, 0.0);
                }
                let w = 2.0 * PI * frequency_hz;
                let ph = w * (t_s - start_s);
                (amplitude_m * ph.sin(), amplitude_m * w * ph.cos())
            }
        }
    }

    /// The time after which the event no longer changes (None for a sine).
    pub fn end_s(&self) -> Option<f64> {
        match *self {
            Shape::Bump { start_s, width_s, .. } => Some(start_s + width_s),
            Shape::Step { start_s, .. } => Some(start_s),
            Shape::Sine { .. } => None,
        }
    }
}

/// Sum of the events over the wheels whose times are in `t_wheel`.
pub(crate) fn eval_events(events: &[Event], t_wheel: &[f64; 4], heights: &mut [f64; 4], rates: &mut [f64; 4]) {
    *heights = [0.0; 4];
    *rates = [0.0; 4];
    for ev in events {
        for w in 0..4 {
            if ev.wheels[w] {
                let (z, v) = ev.shape.eval(t_wheel[w]);
                heights[w] += z;
                rates[w] += v;
            }
        }
    }
}
