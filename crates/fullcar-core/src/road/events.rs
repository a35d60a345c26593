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

/// Sum of the events over the wheels, at each of `times_s`: the front
/// wheels at `t`, the rear ones at `t - rear_delay_s`; sample `i` into
/// `heights[i]` and `rates[i]` (the shortest of the three lengths).
///
/// The hot path of a simulation's road: per event, the loop over the
/// samples first tests, for all four wheels at once, whether any wheel is
/// inside it (outside, an event adds nothing), and only then evaluates
/// [`Shape::eval`] on those wheels (once per axle: both wheels of an axle
/// are at the same time); an event no wheel meets anywhere in the
/// block's time span is skipped for the whole block. Every sample is the
/// sum over the events in their order, whatever the number of samples.
pub(crate) fn eval_events(events: &[Event], times_s: &[f64], rear_delay_s: f64, heights: &mut [[f64; 4]], rates: &mut [[f64; 4]]) {
    let n = times_s.len().min(heights.len()).min(rates.len());
    let (heights, rates) = (&mut heights[..n], &mut rates[..n]);
    heights.fill([0.0; 4]);
    rates.fill([0.0; 4]);
    // The block's time span (a NaN time: no span, every event evaluated).
    let (first, last, nan) = span(&times_s[..n]);
    for ev in events {
        // An event no wheel meets anywhere in the block adds nothing.
        if !nan && !ev.shape.active_between(first, last, rear_delay_s, ev.wheels) {
            continue;
        }
        for ((&t, h), r) in times_s.iter().zip(heights.iter_mut()).zip(rates.iter_mut()) {
            let t_wheel = [t, t, t - rear_delay_s, t - rear_delay_s];
            let active = ev.shape.active(&t_wheel, ev.wheels);
            if active == [false; 4] {
                continue;
            }
            // The two wheels of an axle meet the road at the same time:
            // the shape is evaluated once per axle (the same value each
            // wheel's own evaluation gives).
            for axle in [0, 2] {
                if active[axle] || active[axle + 1] {
                    let (z, v) = ev.shape.eval(t_wheel[axle]);
                    for w in axle..axle + 2 {
                        if active[w] {
                            h[w] += z;
                            r[w] += v;
                        }
                    }
                }
            }
        }
    }
}

/// The smallest and largest of `times` and whether one is NaN, in four
/// independent running extremes (a single running min and max is a chain
/// of dependent operations as long as the block; min and max give the
/// same values in any order, up to the sign of a zero, which the span
/// tests cannot tell apart).
fn span(times: &[f64]) -> (f64, f64, bool) {
    let (mut lo, mut hi, mut nan) = ([f64::INFINITY; 4], [f64::NEG_INFINITY; 4], false);
    let mut chunks = times.chunks_exact(4);
    for c in &mut chunks {
        for l in 0..4 {
            lo[l] = lo[l].min(c[l]);
            hi[l] = hi[l].max(c[l]);
            nan |= c[l].is_nan();
        }
    }
    for &t in chunks.remainder() {
        lo[0] = lo[0].min(t);
        hi[0] = hi[0].max(t);
        nan |= t.is_nan();
    }
    (lo[0].min(lo[1]).min(lo[2].min(lo[3])), hi[0].max(hi[1]).max(hi[2].max(hi[3])), nan)
}

impl Shape {
    /// The wheels of `wheels` whose time in `t_wheel` is where the shape is
    /// nonzero or has a nonzero rate (outside, [`eval`](Self::eval) gives
    /// `(0, 0)`).
    #[inline]
    fn active(&self, t_wheel: &[f64; 4], wheels: [bool; 4]) -> [bool; 4] {
        match *self {
            Shape::Bump { start_s, width_s, .. } => mask(wheels, t_wheel, |t| (0.0..=width_s).contains(&(t - start_s))),
            Shape::Step { start_s, .. } => mask(wheels, t_wheel, |t| t >= start_s),
            Shape::Sine { start_s, .. } => mask(wheels, t_wheel, |t| !(t < start_s)),
        }
    }
}

impl Shape {
    /// Whether [`active`](Self::active) can hold for a wheel of `wheels`
    /// at some time of `[first_s, last_s]` (front wheels at `t`, rear ones
    /// at `t - rear_delay_s`). It never says no for a block with a sample
    /// an event meets: `t - start` (and `(t - delay) - start`) rounds
    /// monotonically in `t`, so its extremes over the block are its values
    /// at the ends. (It may say yes for a block whose samples all straddle
    /// a bump narrower than their spacing: those samples are then
    /// evaluated and add nothing.)
    fn active_between(&self, first_s: f64, last_s: f64, rear_delay_s: f64, wheels: [bool; 4]) -> bool {
        let front = [first_s, last_s];
        let rear = [first_s - rear_delay_s, last_s - rear_delay_s];
        let meets = |[lo, hi]: [f64; 2]| match *self {
            Shape::Bump { start_s, width_s, .. } => hi - start_s >= 0.0 && lo - start_s <= width_s,
            Shape::Step { start_s, .. } => hi >= start_s,
            Shape::Sine { start_s, .. } => !(hi < start_s),
        };
        ((wheels[0] || wheels[1]) && meets(front)) || ((wheels[2] || wheels[3]) && meets(rear))
    }
}

#[inline(always)]
fn mask(wheels: [bool; 4], t_wheel: &[f64; 4], inside: impl Fn(f64) -> bool) -> [bool; 4] {
    std::array::from_fn(|w| wheels[w] & inside(t_wheel[w]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The definition: every event's shape evaluated on every wheel it
    /// covers, summed in event order.
    fn by_definition(events: &[Event], t: &[f64; 4]) -> ([f64; 4], [f64; 4]) {
        let (mut h, mut r) = ([0.0; 4], [0.0; 4]);
        for ev in events {
            for w in 0..4 {
                if ev.wheels[w] {
                    let (z, v) = ev.shape.eval(t[w]);
                    h[w] += z;
                    r[w] += v;
                }
            }
        }
        (h, r)
    }

    /// Equal, or both NaN.
    fn same(a: f64, b: f64) -> bool {
        a == b || (a.is_nan() && b.is_nan())
    }

    #[test]
    fn skipping_inactive_events_changes_nothing() {
        let events = [
            Event { shape: Shape::Bump { height_m: 0.05, start_s: 0.5, width_s: 0.25 }, wheels: Sides::Both.mask() },
            Event { shape: Shape::Bump { height_m: -0.02, start_s: 0.6, width_s: 0.1 }, wheels: Sides::Left.mask() },
            Event { shape: Shape::Step { height_m: 0.01, start_s: 0.7 }, wheels: Sides::Right.mask() },
            Event { shape: Shape::Sine { amplitude_m: 0.003, frequency_hz: 7.0, start_s: 0.8 }, wheels: Sides::Both.mask() },
        ];
        // Times on a grid and exactly on every edge (start, start + width).
        let mut times: Vec<f64> = (0..1200).map(|i| i as f64 * 1e-3 - 0.05).collect();
        times.extend([0.5, 0.75, 0.6, 0.7, 0.8, f64::NAN]);
        let mut active_seen = 0;
        for &t in &times {
            for rear_delay in [0.0, 0.1, 0.137] {
                let tw = [t, t, t - rear_delay, t - rear_delay];
                let (mut h, mut r) = ([[9.0; 4]], [[9.0; 4]]);
                eval_events(&events, &[t], rear_delay, &mut h, &mut r);
                let ([h], [r]) = (h, r);
                let (hd, rd) = by_definition(&events, &tw);
                for w in 0..4 {
                    assert!(same(h[w], hd[w]), "t = {t}, wheel {w}: {} vs {}", h[w], hd[w]);
                    assert!(same(r[w], rd[w]), "t = {t}, wheel {w}: {} vs {}", r[w], rd[w]);
                }
                active_seen += usize::from(h.iter().any(|v| *v != 0.0));
            }
        }
        assert!(active_seen > 1000, "the grid must cross the events ({active_seen} active samples)");
        // Ascending blocks of a run (the simulation's use) across every
        // edge, in blocks of several lengths: each sample as if alone, and
        // blocks far from every event skipped without changing a value.
        let grid: Vec<f64> = (0..1300).map(|i| i as f64 * 1e-3 - 0.05).collect();
        for len in [1, 7, 64, 128, 1300] {
            for rear_delay in [0.0, 0.137] {
                for (block, ts) in grid.chunks(len).enumerate() {
                    let (mut h, mut r) = (vec![[9.0; 4]; ts.len()], vec![[9.0; 4]; ts.len()]);
                    eval_events(&events, ts, rear_delay, &mut h, &mut r);
                    for (i, &t) in ts.iter().enumerate() {
                        let (hd, rd) = by_definition(&events, &[t, t, t - rear_delay, t - rear_delay]);
                        for w in 0..4 {
                            assert!(h[i][w].to_bits() == hd[w].to_bits() && r[i][w].to_bits() == rd[w].to_bits(), "len {len}, block {block}, t = {t}, wheel {w}");
                        }
                    }
                }
            }
        }
        // The span test itself: a bump meets a block exactly when a wheel's
        // time is inside it at some sample.
        let bump = Shape::Bump { height_m: 0.05, start_s: 0.5, width_s: 0.25 };
        for (lo, hi, front, rear) in [(0.0, 0.49, false, false), (0.0, 0.5, true, false), (0.0, 0.64, true, true), (0.75, 0.9, true, true), (0.7500001, 0.9, false, true), (0.76, 0.8, false, true), (0.9, 1.0, false, false)] {
            assert_eq!(bump.active_between(lo, hi, 0.137, [true, true, false, false]), front, "front {lo}..{hi}");
            assert_eq!(bump.active_between(lo, hi, 0.137, [false, false, true, true]), rear, "rear {lo}..{hi}");
        }
        // Blocks that end or start exactly on an edge (front and rear,
        // rear delay 0.137 s), and an unsorted block without NaN.
        let edges: [&[f64]; 6] = [&[0.3, 0.4, 0.5], &[0.75, 0.8], &[0.6, 0.637], &[0.887, 0.9], &[0.69, 0.7], &[0.9, 0.3, 0.55, 0.1, 0.8]];
        for ts in edges {
            let (mut h, mut r) = (vec![[9.0; 4]; ts.len()], vec![[9.0; 4]; ts.len()]);
            eval_events(&events, ts, 0.137, &mut h, &mut r);
            for (i, &t) in ts.iter().enumerate() {
                let (hd, rd) = by_definition(&events, &[t, t, t - 0.137, t - 0.137]);
                for w in 0..4 {
                    assert!(h[i][w].to_bits() == hd[w].to_bits() && r[i][w].to_bits() == rd[w].to_bits(), "{ts:?}: t = {t}, wheel {w}");
                }
            }
        }
        // Many samples at once, in any order: each as if alone.
        let (mut h, mut r) = (vec![[9.0; 4]; times.len()], vec![[9.0; 4]; times.len()]);
        eval_events(&events, &times, 0.137, &mut h, &mut r);
        for (i, &t) in times.iter().enumerate() {
            let (hd, rd) = by_definition(&events, &[t, t, t - 0.137, t - 0.137]);
            for w in 0..4 {
                assert!(same(h[i][w], hd[w]) && same(r[i][w], rd[w]), "t = {t}, wheel {w}");
            }
        }
    }

    /// The block span: the sequential fold's extremes and NaN flag for
    /// every length up to 13 (whole chunks and remainders), any order.
    #[test]
    fn span_is_the_plain_fold() {
        for len in 0..14 {
            for shift in 0..len.max(1) {
                let mut ts: Vec<f64> = (0..len).map(|i| (((i + shift) * 7) % 13) as f64 * 0.1 - 0.4).collect();
                let fold = |ts: &[f64]| ts.iter().fold((f64::INFINITY, f64::NEG_INFINITY, false), |(lo, hi, nan), &t| (lo.min(t), hi.max(t), nan | t.is_nan()));
                assert_eq!(span(&ts), fold(&ts), "{ts:?}");
                if len > 0 {
                    ts[shift % len] = f64::NAN;
                    let (lo, hi, nan) = span(&ts);
                    let (flo, fhi, fnan) = fold(&ts);
                    assert!(nan && fnan, "{ts:?}");
                    assert!(lo.to_bits() == flo.to_bits() && hi.to_bits() == fhi.to_bits(), "{ts:?}");
                }
            }
        }
    }
}
