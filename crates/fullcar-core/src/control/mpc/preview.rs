//! The road the MPC expects over its horizon.
//!
//! Current heights under each wheel are estimated from the plant's outputs
//! (`wheel_z_* - tyre_defl_*`, a tyre-deflection measurement); the road is
//! not read. Over the horizon each wheel's road is held at that estimate,
//! except:
//!
//! * rear preview (`rear_preview`): a rear wheel meets what its front wheel
//!   met `rear_delay_s` earlier; the front estimates are kept in a ring
//!   buffer (one entry per simulation step) and interpolated;
//! * a look-ahead sensor (`preview_s > 0`) measures the front wheels' road
//!   up to `preview_s` ahead (read from the scenario road); beyond that the
//!   last measured value is held. With rear preview too, the rear wheels
//!   then see the sensed front road `rear_delay_s` later.
//!
//! Road rates (for tyre damping) are finite differences of the forecast.

use super::model::RoadInput;
use crate::error::{Error, Result};
use crate::road::Road;
use crate::sim::{Plant, CORNERS};

pub(crate) struct RoadForecast {
    dt_s: f64,
    ts_s: f64,
    h: usize,
    rear_delay_s: f64,
    rear_preview: bool,
    sensor: Option<(Road, f64)>,
    /// `(corner, y index of wheel_z, y index of tyre_defl)`.
    est: Vec<(usize, usize, usize)>,
    now: [f64; 4],
    ring: Vec<[f64; 2]>,
    head: usize,
    len: usize,
    /// Forecast heights at `0, Ts, .., (H + 1) Ts`.
    heights: Vec<[f64; 4]>,
    scratch: [f64; 4],
}

impl RoadForecast {
    pub fn new(
        plant: &Plant,
        dt_s: f64,
        ts_s: f64,
        h: usize,
        rear_preview: bool,
        preview_s: f64,
        road: Option<&Road>,
    ) -> Result<Self> {
        let mut est = Vec::new();
        for (c, name) in CORNERS.iter().enumerate() {
            if let (Ok(w), Ok(t)) =
                (plant.sys.output_index(&format!("wheel_z_{name}")), plant.sys.output_index(&format!("tyre_defl_{name}")))
            {
                est.push((c, w, t));
            }
        }
        let need_road = |key: &str, v: f64| {
            road.ok_or_else(|| Error::invalid(key, "needs the scenario's road (vehicle speed or look-ahead sensor)", v))
        };
        let rear_delay_s = if rear_preview { need_road("controller.rear_preview", 1.0)?.rear_delay_s() } else { 0.0 };
        let sensor = if preview_s > 0.0 { Some((need_road("controller.preview_s", preview_s)?.clone(), preview_s)) } else { None };
        // The ring holds the rear delay in steps: at most a longest run's.
        let delay_steps = (rear_delay_s / dt_s).ceil();
        if !(delay_steps <= crate::limits::MAX_SIM_STEPS as f64) {
            return Err(Error::invalid(
                "controller.rear_preview",
                format!("needs a rear delay (wheelbase / speed) of at most {} steps of sim.dt_s, the delay is {} s", crate::limits::MAX_SIM_STEPS, crate::error::format_value(rear_delay_s)),
                1.0,
            ));
        }
        let cap = delay_steps as usize + 2;
        Ok(Self {
            dt_s,
            ts_s,
            h,
            rear_delay_s,
            rear_preview,
            sensor,
            est,
            now: [0.0; 4],
            ring: vec![[0.0; 2]; cap],
            head: 0,
            len: 0,
            heights: vec![[0.0; 4]; h + 2],
            scratch: [0.0; 4],
        })
    }

    pub fn reset(&mut self) {
        self.now = [0.0; 4];
        self.head = 0;
        self.len = 0;
    }

    /// Takes this step's measurement (call every simulation step).
    pub fn observe(&mut self, y: &[f64]) {
        for &(c, w, t) in &self.est {
            self.now[c] = y[w] - y[t];
        }
        self.ring[self.head] = [self.now[0], self.now[1]];
        self.head = (self.head + 1) % self.ring.len();
        self.len = (self.len + 1).min(self.ring.len());
    }

    /// Front height of `side` (0 left, 1 right) `age_s >= 0` ago.
    fn past_front(&self, side: usize, age_s: f64) -> f64 {
        if self.len == 0 {
            return self.now[side];
        }
        let back = (age_s / self.dt_s).max(0.0);
        let i0 = (back.floor() as usize).min(self.len - 1);
        let i1 = (i0 + 1).min(self.len - 1);
        let frac = (back - i0 as f64).clamp(0.0, 1.0);
        let cap = self.ring.len();
        let at = |i: usize| self.ring[(self.head + cap - 1 - i) % cap][side];
        at(i0) + frac * (at(i1) - at(i0))
    }

    /// Front height of `side` `ahead_s` from now (`ahead_s` may be < 0).
    fn front(&mut self, t_s: f64, side: usize, ahead_s: f64) -> f64 {
        if ahead_s <= 0.0 {
            return self.past_front(side, -ahead_s);
        }
        match &self.sensor {
            Some((road, p)) => {
                road.heights(t_s + ahead_s.min(*p), &mut self.scratch);
                self.scratch[side]
            }
            None => self.now[side],
        }
    }

    /// Writes the forecast road inputs `w_0 .. w_H` (flat, `road.len()` each).
    pub fn fill(&mut self, t_s: f64, road: &[RoadInput], w: &mut [f64]) {
        for j in 0..self.h + 2 {
            let tau = j as f64 * self.ts_s;
            let mut hj = self.now;
            if j > 0 {
                for side in 0..2 {
                    if self.sensor.is_some() {
                        hj[side] = self.front(t_s, side, tau);
                    }
                    if self.rear_preview {
                        hj[side + 2] = self.front(t_s, side, tau - self.rear_delay_s);
                    }
                }
            }
            self.heights[j] = hj;
        }
        let nw = road.len();
        for k in 0..=self.h {
            for (i, r) in road.iter().enumerate() {
                let (a, b) = (self.heights[k][r.corner], self.heights[k + 1][r.corner]);
                w[k * nw + i] = if r.is_rate { (b - a) / self.ts_s } else { a };
            }
        }
    }
}

#[cfg(test)]
mod tests {
    //! The forecast against the road the wheels actually meet: the scenario
    //! road evaluated at the forecast times (its rear wheels at `t - delay`
    //! by the road's own definition), independently of the ring buffer.

    use super::*;
    use crate::model::{build_model, ModelKind};
    use crate::params::{Actuator, VehicleParams};
    use crate::road::{RoadContext, RoadSpec};

    const DT: f64 = 1e-3;

    fn plant() -> Plant {
        Plant::new(build_model(&VehicleParams::thesis(), ModelKind::Full, &Actuator::Ideal).unwrap()).unwrap()
    }

    /// A 5 cm cosine bump under the front axle at `start_s`, 0.25 s wide, at
    /// 6.5 m/s: the rear delay (wheelbase / speed) is not a whole number of
    /// simulation steps.
    fn bump_road(start_s: f64) -> Road {
        let toml = format!(
            "kind = \"bump\"\nheight_m = 0.05\nstart_s = {start_s}\nwidth_s = 0.25\nspeed_mps = 6.5\nsides = \"both\""
        );
        RoadSpec::from_toml_str(&toml, "<road>").unwrap().resolve(&RoadContext::for_vehicle(&VehicleParams::thesis())).unwrap()
    }

    /// Heights then rates of all four corners.
    fn road_inputs() -> Vec<RoadInput> {
        (0..8).map(|i| RoadInput { corner: i % 4, is_rate: i >= 4 }).collect()
    }

    /// Outputs whose `wheel_z - tyre_defl` is `z` (with an arbitrary split).
    fn outputs_for(plant: &Plant, z: &[f64; 4], step: usize) -> Vec<f64> {
        let mut y = vec![0.0; plant.sys.ny()];
        for (c, name) in CORNERS.iter().enumerate() {
            let split = 0.01 * ((step + c) as f64).sin();
            y[plant.sys.output_index(&format!("wheel_z_{name}")).unwrap()] = z[c] + split;
            y[plant.sys.output_index(&format!("tyre_defl_{name}")).unwrap()] = split;
        }
        y
    }

    #[test]
    fn rear_forecast_is_the_road_the_rear_wheels_meet() {
        let plant = plant();
        let road = bump_road(0.6);
        let delay = road.rear_delay_s();
        assert!((delay / DT - (delay / DT).round()).abs() > 0.2, "delay {delay} s should not be whole steps");
        let (ts, h) = (2.0 * DT, 20);
        let mut f = RoadForecast::new(&plant, DT, ts, h, true, 0.0, Some(&road)).unwrap();
        let inputs = road_inputs();
        let mut w = vec![0.0; (h + 1) * inputs.len()];
        let (mut z, mut z1) = ([0.0; 4], [0.0; 4]);
        let mut worst = 0.0f64;
        let mut checked = 0;
        for step in 0..1400 {
            let t = step as f64 * DT;
            road.heights(t, &mut z);
            f.observe(&outputs_for(&plant, &z, step));
            f.fill(t, &inputs, &mut w);
            for k in 0..=h {
                let tau = k as f64 * ts;
                road.heights(t + tau, &mut z);
                road.heights(t + tau + ts, &mut z1);
                for c in 0..4 {
                    let got = w[k * 8 + c];
                    // Front wheels: held at the measurement (no sensor).
                    let want = if c < 2 { road_now(&road, t, c) } else { z[c] };
                    if c >= 2 && t + tau < delay {
                        continue; // before the start: checked in `start_up_*`
                    }
                    worst = worst.max((got - want).abs());
                    checked += 1;
                    if c >= 2 && k < h {
                        let rate = (z1[c] - z[c]) / ts;
                        assert!((w[k * 8 + 4 + c] - rate).abs() < 2e-5 / ts, "t {t} k {k} rate {c}");
                    }
                }
            }
        }
        // Linear interpolation between 1 ms samples of a 0.25 s cosine bump:
        // error <= z'' dt^2 / 8 = 2e-6 m; one step off would be ~6e-4 m.
        assert!(checked > 50_000 && worst < 1e-5, "worst {worst} m over {checked} values");
    }

    fn road_now(road: &Road, t: f64, c: usize) -> f64 {
        let mut z = [0.0; 4];
        road.heights(t, &mut z);
        z[c]
    }

    #[test]
    fn ring_buffer_interpolates_non_integer_delays_exactly_on_a_ramp() {
        // Linear front measurements: linear interpolation is exact, so any
        // indexing error (one step, the wrap-around) shows at 1e-12.
        let plant = plant();
        let road = bump_road(0.6);
        let delay = road.rear_delay_s();
        let (ts, h) = (3.0 * DT, 30);
        let mut f = RoadForecast::new(&plant, DT, ts, h, true, 0.0, Some(&road)).unwrap();
        let inputs = road_inputs();
        let mut w = vec![0.0; (h + 1) * inputs.len()];
        let front = |t: f64| [0.01 + 0.2 * t, -0.02 + 0.1 * t];
        for step in 0..3000 {
            let t = step as f64 * DT;
            let [l, r] = front(t);
            f.observe(&outputs_for(&plant, &[l, r, 0.0, 0.0], step));
            f.fill(t, &inputs, &mut w);
            for k in 1..=h {
                let tau = k as f64 * ts;
                // The oldest sample held before the buffer has it.
                let want = front((t + tau - delay).max(0.0));
                for side in 0..2 {
                    let got = w[k * 8 + 2 + side];
                    assert!((got - want[side]).abs() < 1e-12, "step {step} k {k} side {side}: {got} vs {}", want[side]);
                }
            }
        }
    }

    #[test]
    fn start_up_and_reset_hold_the_oldest_measurement() {
        let plant = plant();
        let road = bump_road(0.6);
        let h = 10;
        let mut f = RoadForecast::new(&plant, DT, DT, h, true, 0.0, Some(&road)).unwrap();
        let inputs = road_inputs();
        let mut w = vec![0.0; (h + 1) * inputs.len()];
        for round in 0..2 {
            f.reset();
            // First measurement 0.03 m, then 0.04 m: the rear forecast over
            // the whole horizon (all ages > the two samples) is the first.
            for (step, zf) in [0.03, 0.04].into_iter().enumerate() {
                f.observe(&outputs_for(&plant, &[zf, zf, 0.0, 0.0], step));
            }
            f.fill(DT, &inputs, &mut w);
            for k in 1..=h {
                assert!(close(w[k * 8 + 2], 0.03), "round {round} k {k}: {}", w[k * 8 + 2]);
                assert!(close(w[k * 8 + 4 + 2], 0.0), "round {round} k {k}: rate {}", w[k * 8 + 6]);
            }
            // Now: the measured rear road; front held at the last measurement.
            assert!(close(w[0], 0.04) && close(w[2], 0.0) && close(w[h * 8], 0.04), "round {round}: {w:?}");
        }
    }

    #[test]
    fn look_ahead_sensor_reads_the_road_ahead_up_to_its_range_then_holds() {
        let plant = plant();
        let road = bump_road(0.3);
        let delay = road.rear_delay_s();
        let (ts, h, range) = (10.0 * DT, 60, 0.1);
        assert!(h as f64 * ts > delay + range);
        let mut f = RoadForecast::new(&plant, DT, ts, h, true, range, Some(&road)).unwrap();
        let inputs = road_inputs();
        let mut w = vec![0.0; (h + 1) * inputs.len()];
        let mut worst = 0.0f64;
        for step in 0..1200 {
            let t = step as f64 * DT;
            f.observe(&outputs_for(&plant, &road_at(&road, t), step));
            f.fill(t, &inputs, &mut w);
            for k in 1..=h {
                let tau = k as f64 * ts;
                let front = road_at(&road, t + tau.min(range));
                let rear = road_at(&road, (t + tau).min(t + range + delay));
                for c in 0..4 {
                    let want = if c < 2 { front[c] } else { rear[c] };
                    if c >= 2 && t + tau < delay {
                        continue;
                    }
                    worst = worst.max((w[k * 8 + c] - want).abs());
                }
            }
        }
        assert!(worst < 1e-5, "worst {worst} m");
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-15
    }

    fn road_at(road: &Road, t: f64) -> [f64; 4] {
        let mut z = [0.0; 4];
        road.heights(t, &mut z);
        z
    }
}
