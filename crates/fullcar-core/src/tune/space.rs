//! What each controller kind exposes to the tuner: parameter names, search
//! bounds, the starting point, and the spec a point stands for.
//!
//! * `lqr`, `lqg`: `log10` of the ride-cost multipliers `accel`,
//!   `susp_defl`, `tyre_defl`, `force` (see
//!   [`RideMultipliers`](crate::control::RideMultipliers)), each in
//!   `[-2, 2]`; start: the spec's multipliers (1 for `weights = "ride"`).
//!   Other weights (`bryson`, explicit) cannot be tuned.
//! * `pid`: `kp` in `[0, 40000]` N/m, `ki` in `[0, 20000]` N/(m s), `kd` in
//!   `[0, 10000]` N s/m; start: the spec's gains (or the defaults).
//! * `skyhook`: `c_sky_ns_per_m` in `[0, 20000]`; start: the spec's (or the
//!   default).

use crate::control::{ControllerSpec, LqgControllerSpec, LqrControllerSpec, RideMultipliers, WeightsSpec, DEFAULT_C_SKY_NS_PER_M};
use crate::error::{Error, Result};

/// Kinds the tuner accepts.
pub const TUNABLE_KINDS: &[&str] = &["lqr", "lqg", "pid", "skyhook"];

/// A search space of one controller kind around a base spec.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchSpace {
    /// The spec the tuned parameters are written into.
    pub base: ControllerSpec,
    /// Parameter names (`kp`, `log10_accel`, ...).
    pub names: Vec<String>,
    /// Bounds per parameter.
    pub bounds: Vec<(f64, f64)>,
    /// The starting point.
    pub start: Vec<f64>,
}

impl SearchSpace {
    /// The space of `base`'s kind.
    ///
    /// ```
    /// use fullcar_core::control::ControllerSpec;
    /// use fullcar_core::tune::SearchSpace;
    /// let s = SearchSpace::new(ControllerSpec::of_kind("skyhook")).unwrap();
    /// assert_eq!(s.names, ["c_sky_ns_per_m"]);
    /// assert_eq!(s.spec_at(&[1234.0]), toml::from_str("kind = \"skyhook\"\nc_sky_ns_per_m = 1234.0").unwrap());
    /// ```
    pub fn new(base: ControllerSpec) -> Result<Self> {
        let (names, bounds, start): (Vec<&str>, Vec<(f64, f64)>, Vec<f64>) = match &base {
            ControllerSpec::Lqr(LqrControllerSpec { weights, .. }) | ControllerSpec::Lqg(LqgControllerSpec { weights, .. }) => {
                let m = match weights.clone().unwrap_or_default() {
                    WeightsSpec::Named(n) if n == "ride" => RideMultipliers::default(),
                    WeightsSpec::Ride { ride } => {
                        ride.validate()?;
                        ride
                    }
                    _ => {
                        return Err(Error::InapplicableParameter {
                            field: "controller.weights".into(),
                            reason: "cannot be tuned unless it is \"ride\" or { ride = { .. } }".into(),
                        })
                    }
                };
                (
                    vec!["log10_accel", "log10_susp_defl", "log10_tyre_defl", "log10_force"],
                    vec![(-2.0, 2.0); 4],
                    [m.accel, m.susp_defl, m.tyre_defl, m.force].iter().map(|v| v.log10()).collect(),
                )
            }
            ControllerSpec::Pid(p) => {
                let g = p.gains();
                (vec!["kp", "ki", "kd"], vec![(0.0, 40000.0), (0.0, 20000.0), (0.0, 10000.0)], vec![g.kp, g.ki, g.kd])
            }
            ControllerSpec::Skyhook(s) => (
                vec!["c_sky_ns_per_m"],
                vec![(0.0, 20000.0)],
                vec![s.c_sky_ns_per_m.unwrap_or(DEFAULT_C_SKY_NS_PER_M)],
            ),
            other => {
                return Err(Error::UnknownName {
                    what: "tunable controller kind".into(),
                    name: other.kind().name().into(),
                    expected: TUNABLE_KINDS.join(", "),
                })
            }
        };
        Ok(Self { base, names: names.into_iter().map(String::from).collect(), bounds, start })
    }

    /// The spec at point `x`.
    pub fn spec_at(&self, x: &[f64]) -> ControllerSpec {
        let mut s = self.base.clone();
        let ride = |x: &[f64]| {
            let m = |i: usize| 10f64.powf(x[i]);
            Some(WeightsSpec::Ride { ride: RideMultipliers { accel: m(0), susp_defl: m(1), tyre_defl: m(2), force: m(3) } })
        };
        match &mut s {
            ControllerSpec::Pid(p) => (p.kp, p.ki, p.kd) = (Some(x[0]), Some(x[1]), Some(x[2])),
            ControllerSpec::Skyhook(k) => k.c_sky_ns_per_m = Some(x[0]),
            ControllerSpec::Lqr(LqrControllerSpec { weights, .. }) | ControllerSpec::Lqg(LqgControllerSpec { weights, .. }) => {
                *weights = ride(x)
            }
            // `new` admits no other kind.
            _ => {}
        }
        s
    }
}
