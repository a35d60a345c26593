//! What a road needs to know about the vehicle and the scenario.

use crate::error::Result;
use crate::params::{Rule, VehicleParams};
use std::path::PathBuf;

/// Vehicle geometry and scenario facts a road is resolved against.
///
/// ```
/// use fullcar_core::{params::VehicleParams, road::RoadContext};
/// let ctx = RoadContext::for_vehicle(&VehicleParams::thesis()).with_duration_s(10.0);
/// assert!((ctx.wheelbase_m - 2.8).abs() < 1e-12);
/// assert!((ctx.track_m - 1.01).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct RoadContext {
    /// Distance from the front to the rear axle, m: the rear wheels see the
    /// front track `wheelbase_m / speed_mps` seconds later.
    pub wheelbase_m: f64,
    /// Lateral distance between the left and right wheel tracks, m (used by
    /// the left/right coherence of random roads).
    pub track_m: f64,
    /// Duration of the scenario, s, if known: sets the length of a random
    /// road that gives none.
    pub duration_s: Option<f64>,
    /// Directory that relative CSV paths are read from (default `.`).
    pub base_dir: PathBuf,
}

impl RoadContext {
    /// A context with the given wheelbase and track, no duration, base directory `.`.
    pub fn new(wheelbase_m: f64, track_m: f64) -> Self {
        Self { wheelbase_m, track_m, duration_s: None, base_dir: PathBuf::from(".") }
    }

    /// The wheelbase `a + b` and the front track `2 * half_track_front_m` of a vehicle.
    pub fn for_vehicle(v: &VehicleParams) -> Self {
        Self::new(v.wheelbase_m(), 2.0 * v.half_track_front_m)
    }

    /// Sets the scenario duration, s.
    pub fn with_duration_s(mut self, duration_s: f64) -> Self {
        self.duration_s = Some(duration_s);
        self
    }

    /// Sets the directory relative CSV paths are read from.
    pub fn with_base_dir(mut self, dir: impl Into<PathBuf>) -> Self {
        self.base_dir = dir.into();
        self
    }

    /// Checks wheelbase, track and duration (finite, > 0).
    pub fn validate(&self) -> Result<()> {
        Rule::Positive.check("wheelbase_m", self.wheelbase_m)?;
        Rule::Positive.check("track_m", self.track_m)?;
        if let Some(d) = self.duration_s {
            Rule::Positive.check("duration_s", d)?;
        }
        Ok(())
    }
}
