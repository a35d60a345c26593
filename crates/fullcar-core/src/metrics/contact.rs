//! Where a run meets the suspension's limits: bump-stop contact, wheels in
//! the air, the lowest tyre load; and, for a run of the linear plant,
//! whether it left the region where the linear model means anything.
//!
//! Per corner `c` (those recorded):
//!
//! * `bump_stop_force_c` (nonlinear plant): `contact_s` (time with the stop
//!   touched, s) and `peak_abs` (N);
//! * `tyre_force_c`: `min_load_ratio` (lowest total tyre load over the
//!   static one; below 0 only where the tyre pulls: on the linear plant,
//!   and on the nonlinear one with `tyre_lift_off = false`) and, on the
//!   nonlinear plant with lift-off, `airborne_s` (time with no tyre load, s).
//!
//! `overall` gains `min_tyre_load_ratio`, and on the nonlinear plant
//! `bump_stop_contact_s` and `airborne_s` (time with any corner on a stop,
//! any wheel in the air).
//!
//! A linear run that leaves the region where the linear model holds (and a
//! nonlinear run whose two-way tyres pull, `tyre_lift_off = false`) gets a
//! `validity` entry: `travel_beyond_clearance_s` and/or
//! `negative_tyre_load_s` (time with any corner's travel beyond its bump
//! stop clearance, `rattle_space_m` without stops; time with any total
//! tyre load below zero), each with the first time it happened,
//! `..._first_s`. Its results there are not what the car would do: run
//! `plant = "nonlinear"`. A run that stayed valid has no such entry.

use crate::params::VehicleParams;
use crate::sim::{PlantModel, SimResult, CORNERS};
use std::collections::BTreeMap;

/// Time a sample stands for, s: the sum of such counts is a duration.
fn duration_s(samples: usize, dt_s: f64) -> f64 {
    samples as f64 * dt_s
}

/// Any corner's flag at each sample, with the count and first time.
struct Union {
    any: Vec<bool>,
    seen: bool,
}

impl Union {
    fn new(n: usize) -> Self {
        Self { any: vec![false; n], seen: false }
    }

    fn add(&mut self, flags: impl Iterator<Item = bool>) {
        self.seen = true;
        for (a, f) in self.any.iter_mut().zip(flags) {
            *a |= f;
        }
    }

    fn count(&self) -> usize {
        self.any.iter().filter(|a| **a).count()
    }

    fn first_s(&self, time_s: &[f64]) -> Option<f64> {
        self.any.iter().position(|a| *a).map(|i| time_s[i])
    }
}

/// Adds the contact metrics of `r` to `out` (per output) and `overall` (see the module docs).
pub(super) fn contact_metrics(
    r: &SimResult,
    vehicle: &VehicleParams,
    out: &mut BTreeMap<String, BTreeMap<String, f64>>,
    overall: &mut BTreeMap<String, f64>,
) {
    let n = r.time_s.len();
    let nonlinear = r.plant == PlantModel::Nonlinear;
    // Only the nonlinear plant with lift-off keeps every tyre load >= 0; the
    // linear tyre, and the nonlinear one with `tyre_lift_off = false`, pull.
    let lift_off = nonlinear && vehicle.tyre_lift_off;
    let (mut contact, mut airborne, mut beyond, mut pulling) = (Union::new(n), Union::new(n), Union::new(n), Union::new(n));
    let mut min_ratio: Option<f64> = None;
    for c in CORNERS {
        let front = c.starts_with('f');
        if let Ok(f) = r.output(&format!("bump_stop_force_{c}")) {
            let m = out.entry(format!("bump_stop_force_{c}")).or_default();
            m.insert("contact_s".into(), duration_s(f.iter().filter(|v| **v != 0.0).count(), r.dt_s));
            m.insert("peak_abs".into(), super::peak_abs(f));
            contact.add(f.iter().map(|v| *v != 0.0));
        }
        if let Ok(tf) = r.output(&format!("tyre_force_{c}")) {
            let f0 = super::summary::static_wheel_load_n(vehicle, c);
            let ratio = tf.iter().map(|t| (f0 + t) / f0).fold(f64::INFINITY, f64::min);
            // (The nonlinear tyre's load is clamped at 0; the recorded force
            // is the linear one plus its residual, equal to -F_t0 up to rounding.)
            let ratio = if lift_off { ratio.max(0.0) } else { ratio };
            let m = out.entry(format!("tyre_force_{c}")).or_default();
            if ratio.is_finite() {
                m.insert("min_load_ratio".into(), ratio);
                min_ratio = Some(min_ratio.map_or(ratio, |m: f64| m.min(ratio)));
            }
            if lift_off {
                // No load left (the tyre's total force is clamped at 0; the
                // recorded dynamic force then equals -F_t0 up to rounding).
                let air = |t: &f64| f0 + t <= 1e-9 * f0;
                m.insert("airborne_s".into(), duration_s(tf.iter().filter(|t| air(t)).count(), r.dt_s));
                airborne.add(tf.iter().map(air));
            } else {
                pulling.add(tf.iter().map(|t| f0 + t < 0.0));
            }
        }
        if !nonlinear {
            if let Ok(d) = r.output(&format!("susp_defl_{c}")) {
                let stop = if front { &vehicle.bump_stop_front } else { &vehicle.bump_stop_rear };
                let (cc, rc) = stop.as_ref().map_or((vehicle.rattle_space_m, vehicle.rattle_space_m), |s| s.clearances_m(vehicle.rattle_space_m));
                beyond.add(d.iter().map(|d| -d > cc || *d > rc));
            }
        }
    }
    if let Some(v) = min_ratio {
        overall.insert("min_tyre_load_ratio".into(), v);
    }
    if nonlinear {
        if contact.seen {
            overall.insert("bump_stop_contact_s".into(), duration_s(contact.count(), r.dt_s));
        }
        if airborne.seen {
            overall.insert("airborne_s".into(), duration_s(airborne.count(), r.dt_s));
        }
    }
    let mut validity = BTreeMap::new();
    for (key, u) in [("travel_beyond_clearance", &beyond), ("negative_tyre_load", &pulling)] {
        // (Only what happened: a valid run has no `validity` entry.)
        if let Some(t) = u.first_s(&r.time_s) {
            validity.insert(format!("{key}_s"), duration_s(u.count(), r.dt_s));
            validity.insert(format!("{key}_first_s"), t);
        }
    }
    if !validity.is_empty() {
        out.insert("validity".into(), validity);
    }
}

/// The limits of the `validity` entry and what leaving each means.
const VALIDITY_LIMITS: [(&str, &str); 2] = [
    ("travel_beyond_clearance", "the linear plant travelled beyond its bump-stop clearance, where it has no stops (plant = \"nonlinear\" models them)"),
    ("negative_tyre_load", "a tyre pulled its wheel down, total load below zero (plant = \"nonlinear\" with tyre_lift_off = true lets the wheel leave the road)"),
];

/// The warnings of a summary's `validity` entry, one line per violated
/// limit naming the metric and when it first happened (empty when the
/// run stayed valid).
///
/// ```
/// use fullcar_core::metrics::{validity_warnings, Summary};
/// let mut s = Summary::default();
/// s.metrics.entry("validity".into()).or_default().extend([
///     ("travel_beyond_clearance_s".to_string(), 0.25),
///     ("travel_beyond_clearance_first_s".to_string(), 1.5),
///     ("negative_tyre_load_s".to_string(), 0.0),
/// ]);
/// assert_eq!(
///     validity_warnings(&s),
///     ["validity.travel_beyond_clearance_s = 0.250 s from t = 1.500 s: the linear plant travelled beyond its bump-stop clearance, where it has no stops (plant = \"nonlinear\" models them)"]
/// );
/// ```
pub fn validity_warnings(summary: &super::Summary) -> Vec<String> {
    let Some(v) = summary.metrics.get("validity") else { return Vec::new() };
    VALIDITY_LIMITS
        .iter()
        .filter_map(|(k, why)| {
            let total = *v.get(&format!("{k}_s"))?;
            let first = *v.get(&format!("{k}_first_s"))?;
            (total > 0.0).then(|| format!("validity.{k}_s = {total:.3} s from t = {first:.3} s: {why}"))
        })
        .collect()
}
