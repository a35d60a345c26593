//! The nonlinear corner elements of a vehicle: bump stops, measured damper
//! and spring curves (and tyre lift-off, a flag of
//! [`VehicleParams`](super::VehicleParams)).
//!
//! Each is optional; without any of them the nonlinear plant equals the
//! linear model. Every value is validated with an error naming the field
//! and the value (`vehicle.damper_curve_front.rebound[2] force_n must not
//! decrease (...), got 800`).
//!
//! # Sign conventions
//!
//! Deflections and speeds in these tables are *magnitudes* in the named
//! direction: compression (wheel moving towards the body) or rebound
//! (extension). Forces are magnitudes that resist the motion. The linear
//! model's suspension deflection `d` (body minus wheel, positive in
//! extension) is the negative of compression.

use super::rules::Rule;
use crate::error::{Error, Result};
use crate::model::PiecewiseLinear;
use serde::{Deserialize, Serialize};

/// End stops of the suspension travel of one axle (each corner of it).
///
/// Contact starts when the travel from static ride height exceeds a
/// clearance: compression beyond `compression_clearance_m`, or extension
/// beyond `rebound_clearance_m` (both default to the vehicle's
/// `rattle_space_m`). With the penetration `delta >= 0` beyond the clearance
/// and its rate `delta'`, the stop pushes back with one of two elastic laws
/// plus optional damping, never pulling (a stop that separates faster than
/// it relaxes lets go):
///
/// - the progressive polynomial (the default law):
///
///   ```text
///   F = max(0, k delta + k3 delta^3 + c delta')
///   ```
///
///   (`stiffness_n_per_m` `k`, `cubic_n_per_m3` `k3`, `damping_ns_per_m` `c`);
/// - a measured force-deflection table, `force_table = [[penetration_m,
///   force_n], ...]`:
///
///   ```text
///   F = max(0, T(delta) + c delta')
///   ```
///
///   with `T` piecewise linear through the points and continued with the
///   last segment's slope beyond them (the curve type of the damper and
///   spring tables). The table starts at `(0, 0)` (no force at first
///   contact), penetrations strictly increase, forces do not decrease and
///   are not all 0; `k` and `k3` must then be 0 (left out).
///
/// The same law acts at both ends. In a vehicle's overrides
/// ([`VehicleOverrides`](super::VehicleOverrides)) `bump_stop_front = false`
/// switches a preset's stops off ([`BumpStopSetting`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BumpStop {
    /// Compression travel from static before contact, m (default: `rattle_space_m`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub compression_clearance_m: Option<f64>,
    /// Rebound (extension) travel from static before contact, m (default: `rattle_space_m`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rebound_clearance_m: Option<f64>,
    /// Linear term `k`, N/m (>= 0).
    #[serde(default)]
    pub stiffness_n_per_m: f64,
    /// Progressive (cubic) term `k3`, N/m^3 (>= 0).
    #[serde(default)]
    pub cubic_n_per_m3: f64,
    /// Damping while in contact `c`, N s/m (>= 0; default 0: elastic).
    #[serde(default)]
    pub damping_ns_per_m: f64,
    /// The force-deflection table `[[penetration_m, force_n], ...]` that
    /// replaces the polynomial (see the type's docs); default none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub force_table: Option<Vec<[f64; 2]>>,
}

impl BumpStop {
    /// Checks every value; `field` is the table's dotted path
    /// (`vehicle.bump_stop_front`). A stop must have some stiffness.
    pub fn validate(&self, field: &str) -> Result<()> {
        for (name, v) in [("compression_clearance_m", self.compression_clearance_m), ("rebound_clearance_m", self.rebound_clearance_m)] {
            if let Some(v) = v {
                Rule::Positive.check(&format!("{field}.{name}"), v)?;
            }
        }
        Rule::NonNegative.check(&format!("{field}.stiffness_n_per_m"), self.stiffness_n_per_m)?;
        Rule::NonNegative.check(&format!("{field}.cubic_n_per_m3"), self.cubic_n_per_m3)?;
        Rule::NonNegative.check(&format!("{field}.damping_ns_per_m"), self.damping_ns_per_m)?;
        if let Some(table) = &self.force_table {
            for (name, v) in [("stiffness_n_per_m", self.stiffness_n_per_m), ("cubic_n_per_m3", self.cubic_n_per_m3)] {
                if v != 0.0 {
                    return Err(Error::invalid(format!("{field}.{name}"), "must be 0 (left out) with force_table (the table replaces the polynomial)", v));
                }
            }
            return check_branch(&format!("{field}.force_table"), table, "penetration_m");
        }
        if self.stiffness_n_per_m == 0.0 && self.cubic_n_per_m3 == 0.0 {
            return Err(Error::invalid(
                format!("{field}.stiffness_n_per_m"),
                "must be > 0 when cubic_n_per_m3 is 0 (a bump stop needs a stiffness)",
                self.stiffness_n_per_m,
            ));
        }
        Ok(())
    }

    /// The clearances `(compression, rebound)`, m, with `rattle_space_m` for those not given.
    pub fn clearances_m(&self, rattle_space_m: f64) -> (f64, f64) {
        (self.compression_clearance_m.unwrap_or(rattle_space_m), self.rebound_clearance_m.unwrap_or(rattle_space_m))
    }

    /// The force law at penetration `delta_m >= 0` with rate `rate_mps`, N
    /// (>= 0): the polynomial or the table. Does not allocate.
    #[inline]
    pub fn force_n(&self, delta_m: f64, rate_mps: f64) -> f64 {
        let elastic = match &self.force_table {
            None => delta_m * (self.stiffness_n_per_m + self.cubic_n_per_m3 * delta_m * delta_m),
            Some(t) => PiecewiseLinear::interpolate(t, delta_m),
        };
        (elastic + self.damping_ns_per_m * rate_mps).max(0.0)
    }

    /// The elastic law's tangent stiffness `dF/d delta`, N/m, at penetration
    /// `delta_m` for the polynomial (`k + 3 k3 delta^2`); for a table its
    /// steepest segment, whatever `delta_m` (a bound on every tangent of the
    /// table, the last segment continuing beyond it).
    pub fn tangent_n_per_m(&self, delta_m: f64) -> f64 {
        match &self.force_table {
            None => self.stiffness_n_per_m + 3.0 * self.cubic_n_per_m3 * delta_m * delta_m,
            Some(t) => PiecewiseLinear::max_slope_of(t),
        }
    }
}

/// A vehicle override's bump stop of one axle: a stop, or `false` to switch
/// off the stop the preset (or a vehicle file) gives.
///
/// In TOML and JSON it is either the stop's table (`[vehicle.bump_stop_front]`,
/// `bump_stop_front = { stiffness_n_per_m = 2e5 }`, a Python dict) or the
/// boolean `false` (`bump_stop_front = false`, Python `False`); `true` is
/// refused (it names no stop). Leaving the field out keeps the preset's.
#[derive(Debug, Clone, PartialEq)]
pub enum BumpStopSetting {
    /// No stop on this axle.
    Off,
    /// This stop.
    Stop(BumpStop),
}

impl BumpStopSetting {
    /// The stop, if any.
    pub fn stop(&self) -> Option<&BumpStop> {
        match self {
            Self::Off => None,
            Self::Stop(b) => Some(b),
        }
    }
}

impl From<BumpStop> for BumpStopSetting {
    fn from(b: BumpStop) -> Self {
        Self::Stop(b)
    }
}

impl Serialize for BumpStopSetting {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        match self {
            Self::Off => s.serialize_bool(false),
            Self::Stop(b) => b.serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for BumpStopSetting {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct Visitor;
        impl<'de> serde::de::Visitor<'de> for Visitor {
            type Value = BumpStopSetting;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a bump-stop table, or false to switch the preset's stops off")
            }
            fn visit_bool<E: serde::de::Error>(self, v: bool) -> std::result::Result<Self::Value, E> {
                if v {
                    Err(E::custom("a bump stop is a table, or false to switch the preset's stops off; true names no stop"))
                } else {
                    Ok(BumpStopSetting::Off)
                }
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> std::result::Result<Self::Value, A::Error> {
                BumpStop::deserialize(serde::de::value::MapAccessDeserializer::new(map)).map(BumpStopSetting::Stop)
            }
        }
        d.deserialize_any(Visitor)
    }
}

/// A damper's force-velocity curve for one axle: compression and rebound
/// branches, each `[[speed_mps, force_n], ...]` with speeds increasing from
/// 0 and forces not decreasing from 0 (both magnitudes). Between points the
/// curve is linear; beyond the last point it continues with the last
/// segment's slope. The linear model takes the mean of the two branches'
/// first slopes as its damping coefficient (the exact linearisation when
/// they are equal).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DamperCurve {
    /// Compression branch `[[speed_mps, force_n], ...]`.
    pub compression: Vec<[f64; 2]>,
    /// Rebound branch `[[speed_mps, force_n], ...]`.
    pub rebound: Vec<[f64; 2]>,
}

impl DamperCurve {
    /// Checks both branches; `field` is `vehicle.damper_curve_front` or `_rear`.
    pub fn validate(&self, field: &str) -> Result<()> {
        check_branch(&format!("{field}.compression"), &self.compression, "speed_mps")?;
        check_branch(&format!("{field}.rebound"), &self.rebound, "speed_mps")
    }

    /// The damping coefficient of the linear model, N s/m.
    pub fn linear_ns_per_m(&self) -> f64 {
        0.5 * (first_slope(&self.compression) + first_slope(&self.rebound))
    }

    /// The curve as one signed table of deflection rate (positive in
    /// rebound) against the force resisting it, ascending through `(0, 0)`.
    pub fn signed_points(&self) -> Vec<[f64; 2]> {
        signed(&self.compression, &self.rebound)
    }
}

/// A spring's force-deflection curve for one axle, measured from static
/// ride height: `[[compression_m, force_n], ...]` where `force_n` is the
/// change of the spring force from its static value (positive pushing the
/// body up), negative compressions being extension. Deflections strictly
/// increasing, forces strictly increasing, the point `(0, 0)` included;
/// linear between points and beyond the ends (the end segments' slopes).
/// The linear model takes the mean of the two slopes at 0 as its rate.
///
/// Springs act both ways, a curve as a linear rate: a coil spring whose
/// extension goes beyond its free length (a deflection change from static
/// past `F_s0 / k`, `F_s0` the corner's static spring force, its share of
/// the sprung weight) keeps pulling the body down and the wheel up along
/// its law, as if it were fixed to both seats; the plant does not let a
/// spring unseat. Where that matters (a wheel hanging free), the rebound
/// stop (`rebound_clearance_m`) is what limits the travel.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpringCurve {
    /// `[[compression_m, force_n], ...]`.
    pub points: Vec<[f64; 2]>,
}

impl SpringCurve {
    /// Checks the table; `field` is `vehicle.spring_curve_front` or `_rear`.
    pub fn validate(&self, field: &str) -> Result<()> {
        let f = format!("{field}.points");
        let p = &self.points;
        if p.len() < 2 {
            return Err(Error::invalid(f, "must have at least 2 points, count", p.len() as f64));
        }
        for (i, [x, y]) in p.iter().enumerate() {
            Rule::Finite.check(&format!("{f}[{i}] compression_m"), *x)?;
            Rule::Finite.check(&format!("{f}[{i}] force_n"), *y)?;
            if i > 0 {
                let [px, py] = p[i - 1];
                if *x <= px {
                    return Err(Error::invalid(format!("{f}[{i}] compression_m"), format!("must increase (previous {px})"), *x));
                }
                if *y <= py {
                    return Err(Error::invalid(format!("{f}[{i}] force_n"), format!("must increase (previous {py})"), *y));
                }
            }
        }
        match p.iter().position(|[x, _]| *x == 0.0) {
            Some(i) if p[i][1] == 0.0 && i > 0 && i + 1 < p.len() => Ok(()),
            Some(i) if p[i][1] != 0.0 => Err(Error::invalid(format!("{f}[{i}] force_n"), "must be 0 at compression_m = 0 (the curve passes through zero)", p[i][1])),
            Some(i) => Err(Error::invalid(
                format!("{f}[{i}] compression_m"),
                "must have points on both sides of 0 (compression and extension)",
                p[i][0],
            )),
            None => Err(Error::invalid(format!("{f}[0] compression_m"), "(0, 0) must be a point of the curve (it passes through zero), first point", p[0][0])),
        }
    }

    /// The spring rate of the linear model, N/m.
    pub fn linear_n_per_m(&self) -> f64 {
        let p = &self.points;
        let i = p.iter().position(|[x, _]| *x == 0.0).unwrap_or(1).clamp(1, p.len().saturating_sub(2).max(1));
        let left = (p[i][1] - p[i - 1][1]) / (p[i][0] - p[i - 1][0]);
        let right = match p.get(i + 1) {
            Some(q) => (q[1] - p[i][1]) / (q[0] - p[i][0]),
            None => left,
        };
        0.5 * (left + right)
    }

    /// The curve as a signed table of deflection `d` (positive in
    /// extension) against the restoring force change (positive pulling the
    /// body down), ascending.
    pub fn signed_points(&self) -> Vec<[f64; 2]> {
        self.points.iter().rev().map(|[x, y]| [-x, -y]).collect()
    }
}

/// One damper branch: at least two points, starting at `(0, 0)`, speeds
/// strictly increasing, forces finite and not decreasing, not all zero.
fn check_branch(field: &str, p: &[[f64; 2]], x_name: &str) -> Result<()> {
    if p.len() < 2 {
        return Err(Error::invalid(field, "must have at least 2 points, count", p.len() as f64));
    }
    for (i, [x, y]) in p.iter().enumerate() {
        Rule::Finite.check(&format!("{field}[{i}] {x_name}"), *x)?;
        Rule::Finite.check(&format!("{field}[{i}] force_n"), *y)?;
    }
    if p[0] != [0.0, 0.0] {
        let (name, v) = if p[0][0] != 0.0 { (x_name, p[0][0]) } else { ("force_n", p[0][1]) };
        return Err(Error::invalid(format!("{field}[0] {name}"), "must be 0 (the curve starts at (0, 0))", v));
    }
    for i in 1..p.len() {
        let ([px, py], [x, y]) = (p[i - 1], p[i]);
        if x <= px {
            return Err(Error::invalid(format!("{field}[{i}] {x_name}"), format!("must increase (previous {px})"), x));
        }
        if y < py {
            return Err(Error::invalid(format!("{field}[{i}] force_n"), format!("must not decrease (previous {py})"), y));
        }
        // A near-vertical segment (its slope overflows) would be an
        // infinite stiffness: no step could integrate it.
        if !((y - py) / (x - px)).is_finite() {
            return Err(Error::invalid(format!("{field}[{i}] {x_name}"), format!("is too close to the previous point {px} for the force step {} (the slope overflows)", y - py), x));
        }
    }
    if p[p.len() - 1][1] == 0.0 {
        return Err(Error::invalid(format!("{field}[{}] force_n", p.len() - 1), "must be > 0 somewhere (the branch is all zero)", 0.0));
    }
    Ok(())
}

fn first_slope(p: &[[f64; 2]]) -> f64 {
    (p[1][1] - p[0][1]) / (p[1][0] - p[0][0])
}

/// A negative branch (mirrored) and a positive one as one ascending table.
fn signed(negative: &[[f64; 2]], positive: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut t: Vec<[f64; 2]> = negative.iter().rev().map(|[x, y]| [-x, -y]).collect();
    // Both branches start at (0, 0): keep it once.
    t.pop();
    t.extend_from_slice(positive);
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    fn damper() -> DamperCurve {
        DamperCurve { compression: vec![[0.0, 0.0], [0.1, 200.0], [1.0, 1100.0]], rebound: vec![[0.0, 0.0], [0.1, 400.0], [1.0, 2200.0]] }
    }

    #[test]
    fn damper_tables_are_checked_point_by_point() {
        assert!(damper().validate("d").is_ok());
        let mut d = damper();
        d.rebound[2][1] = 300.0;
        assert_eq!(d.validate("d").unwrap_err().to_string(), "d.rebound[2] force_n must not decrease (previous 400), got 300");
        let mut d = damper();
        d.compression[1][0] = f64::NAN;
        assert_eq!(d.validate("d").unwrap_err().to_string(), "d.compression[1] speed_mps must be finite, got NaN");
        let mut d = damper();
        d.compression[0] = [0.0, 5.0];
        assert_eq!(d.validate("d").unwrap_err().to_string(), "d.compression[0] force_n must be 0 (the curve starts at (0, 0)), got 5");
        let mut d = damper();
        d.rebound[2][0] = 0.05;
        assert!(d.validate("d").unwrap_err().to_string().starts_with("d.rebound[2] speed_mps must increase"));
        assert_eq!(damper().linear_ns_per_m(), 3000.0);
        assert_eq!(damper().signed_points(), vec![[-1.0, -1100.0], [-0.1, -200.0], [0.0, 0.0], [0.1, 400.0], [1.0, 2200.0]]);
    }

    #[test]
    fn spring_tables_must_pass_through_zero_and_increase() {
        let s = SpringCurve { points: vec![[-0.05, -1000.0], [0.0, 0.0], [0.05, 1000.0], [0.1, 3000.0]] };
        assert!(s.validate("s").is_ok());
        assert_eq!(s.linear_n_per_m(), 20000.0);
        assert_eq!(s.signed_points()[0], [-0.1, -3000.0]);
        let mut bad = s.clone();
        bad.points[1] = [0.0, 10.0];
        assert_eq!(bad.validate("s").unwrap_err().to_string(), "s.points[1] force_n must be 0 at compression_m = 0 (the curve passes through zero), got 10");
        let mut bad = s.clone();
        bad.points[2][1] = -2000.0;
        assert!(bad.validate("s").unwrap_err().to_string().starts_with("s.points[2] force_n must increase"));
        let off = SpringCurve { points: vec![[-0.05, -1000.0], [0.05, 1000.0]] };
        assert!(off.validate("s").unwrap_err().to_string().contains("(0, 0) must be a point"));
    }

    #[test]
    fn bump_stops_need_stiffness_and_finite_values() {
        let b = BumpStop { compression_clearance_m: None, rebound_clearance_m: Some(0.05), stiffness_n_per_m: 1e5, cubic_n_per_m3: 0.0, damping_ns_per_m: 0.0, force_table: None };
        assert!(b.validate("b").is_ok());
        assert_eq!(b.clearances_m(0.08), (0.08, 0.05));
        let mut bad = b.clone();
        bad.rebound_clearance_m = Some(-0.01);
        assert_eq!(bad.validate("b").unwrap_err().to_string(), "b.rebound_clearance_m must be > 0, got -0.01");
        let mut bad = b.clone();
        bad.stiffness_n_per_m = 0.0;
        assert!(bad.validate("b").unwrap_err().to_string().starts_with("b.stiffness_n_per_m must be > 0 when cubic_n_per_m3 is 0"));
        let mut bad = b.clone();
        bad.damping_ns_per_m = f64::NAN;
        assert_eq!(bad.validate("b").unwrap_err().to_string(), "b.damping_ns_per_m must be finite, got NaN");
        // The law: progressive, never pulling.
        let p = BumpStop { cubic_n_per_m3: 1e7, damping_ns_per_m: 1e3, ..b };
        assert!((p.force_n(0.01, 0.0) - (1e3 + 10.0)).abs() < 1e-9);
        assert_eq!(p.force_n(0.001, -10.0), 0.0);
    }
}
