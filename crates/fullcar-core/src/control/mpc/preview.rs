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
        let cap = (rear_delay_s / dt_s).ceil() as usize + 2;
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
