//! Validation of road specs and their resolution into a [`Road`].

use super::context::RoadContext;
use super::csv::MeasuredProfile;
use super::events::{Event, Shape};
use super::iso8608::{band_lines, RandomRoad};
use super::resolved::{Road, Source};
use super::spec::{BumpSpec, Iso8608RoadSpec, RoadSpec, WHEEL_BUMPS_DEFAULT_SPEED_MPS};

const WHEELS: [&str; 4] = ["fl", "fr", "rl", "rr"];
use crate::error::{format_value, Error, Result};
use crate::limits::{check_time, MAX_ROAD_SAMPLES, MIN_SPEED_MPS, MIN_TIME_S};
use crate::params::Rule;

impl BumpSpec {
    /// Checks the bump; `prefix` names it in errors (`road`, `road.bumps[1]`).
    pub fn validate(&self, prefix: &str) -> Result<()> {
        Rule::Finite.check(&format!("{prefix}.height_m"), self.height_m)?;
        Rule::NonNegative.check(&format!("{prefix}.start_s"), self.start_s)?;
        check_time(&format!("{prefix}.width_s"), self.width_s)
    }

    fn event(&self) -> Event {
        Event {
            shape: Shape::Bump { height_m: self.height_m, start_s: self.start_s, width_s: self.width_s },
            wheels: self.sides.mask(),
        }
    }
}

fn check_speed(speed_mps: f64) -> Result<()> {
    Rule::Positive.check("road.speed_mps", speed_mps)?;
    if speed_mps < MIN_SPEED_MPS {
        return Err(Error::invalid("road.speed_mps", format!("must be >= {MIN_SPEED_MPS} m/s"), speed_mps));
    }
    Ok(())
}

impl RoadSpec {
    /// The forward speed, m/s.
    pub fn speed_mps(&self) -> f64 {
        match self {
            RoadSpec::Bump(s) => s.speed_mps,
            RoadSpec::DoubleBump(s) => s.speed_mps,
            RoadSpec::Iso8608(s) => s.speed_mps,
            RoadSpec::Csv(s) => s.speed_mps,
            RoadSpec::Step(s) => s.speed_mps,
            RoadSpec::WheelBumps(s) => s.speed_mps.unwrap_or(WHEEL_BUMPS_DEFAULT_SPEED_MPS),
            RoadSpec::Sine(s) => s.speed_mps,
        }
    }

    /// Validates every value and builds the road: generates a random
    /// profile, reads a CSV file. Errors name the field
    /// (`road.bumps[1].width_s must be > 0, got 0`) or the CSV line.
    ///
    /// ```
    /// use fullcar_core::road::{RoadContext, RoadSpec};
    /// let spec = RoadSpec::from_toml_str("kind = \"step\"\nheight_m = 0.02\nspeed_mps = -3", "<road>").unwrap();
    /// let err = spec.resolve(&RoadContext::new(2.8, 1.5)).unwrap_err();
    /// assert_eq!(err.to_string(), "road.speed_mps must be > 0, got -3");
    /// ```
    pub fn resolve(&self, ctx: &RoadContext) -> Result<Road> {
        ctx.validate()?;
        let speed = self.speed_mps();
        check_speed(speed)?;
        let delay = ctx.wheelbase_m / speed;
        let events = |events: Vec<Event>, in_phase: bool| {
            let end = events.iter().map(|e| e.shape.end_s()).try_fold(0.0f64, |m, e| e.map(|e| m.max(e)));
            let rear_delay_s = if in_phase { 0.0 } else { delay };
            Road { speed_mps: speed, rear_delay_s, source: Source::Events(events), duration_hint_s: end.map(|e| e + rear_delay_s) }
        };
        match self {
            RoadSpec::Bump(s) => {
                s.bump().validate("road")?;
                Ok(events(vec![s.bump().event()], false))
            }
            RoadSpec::DoubleBump(s) => {
                if s.bumps.is_empty() {
                    return Err(Error::InapplicableParameter {
                        field: "road.bumps".into(),
                        reason: "must list at least one bump".into(),
                    });
                }
                for (i, b) in s.bumps.iter().enumerate() {
                    b.validate(&format!("road.bumps[{i}]"))?;
                }
                Ok(events(s.bumps.iter().map(BumpSpec::event).collect(), false))
            }
            RoadSpec::WheelBumps(s) => {
                if s.bumps.is_empty() {
                    return Err(Error::InapplicableParameter {
                        field: "road.bumps".into(),
                        reason: "must list at least one bump".into(),
                    });
                }
                let mut evs = Vec::with_capacity(s.bumps.len());
                for (i, b) in s.bumps.iter().enumerate() {
                    let prefix = format!("road.bumps[{i}]");
                    let wheel = WHEELS.iter().position(|w| *w == b.wheel).ok_or_else(|| Error::UnknownName {
                        what: format!("{prefix}.wheel"),
                        name: b.wheel.clone(),
                        expected: WHEELS.join(", "),
                    })?;
                    Rule::Finite.check(&format!("{prefix}.height_m"), b.height_m)?;
                    Rule::NonNegative.check(&format!("{prefix}.start_s"), b.start_s)?;
                    check_time(&format!("{prefix}.width_s"), b.width_s)?;
                    let shape = Shape::Bump { height_m: b.height_m, start_s: b.start_s, width_s: b.width_s };
                    evs.push(Event { shape, wheels: std::array::from_fn(|w| w == wheel) });
                }
                // Each bump is timed at its own wheel: no front-to-rear delay.
                Ok(events(evs, true))
            }
            RoadSpec::Step(s) => {
                Rule::Finite.check("road.height_m", s.height_m)?;
                Rule::NonNegative.check("road.start_s", s.start_s)?;
                let shape = Shape::Step { height_m: s.height_m, start_s: s.start_s };
                Ok(events(vec![Event { shape, wheels: s.sides.mask() }], false))
            }
            RoadSpec::Sine(s) => {
                Rule::Finite.check("road.amplitude_m", s.amplitude_m)?;
                Rule::Positive.check("road.frequency_hz", s.frequency_hz)?;
                if s.frequency_hz > 1.0 / MIN_TIME_S {
                    return Err(Error::invalid("road.frequency_hz", format!("must be <= {:e} Hz (a period of at least {MIN_TIME_S:e} s)", 1.0 / MIN_TIME_S), s.frequency_hz));
                }
                Rule::NonNegative.check("road.start_s", s.start_s)?;
                let shape = Shape::Sine { amplitude_m: s.amplitude_m, frequency_hz: s.frequency_hz, start_s: s.start_s };
                Ok(events(vec![Event { shape, wheels: s.sides.mask() }], s.in_phase_rear))
            }
            RoadSpec::Csv(s) => {
                let path = if s.path.is_absolute() { s.path.clone() } else { ctx.base_dir.join(&s.path) };
                Rule::NonNegative.check("road.fade_in_m", s.fade_in_m)?;
                let p = MeasuredProfile::read_csv(&path)?;
                let (first, last) = (p.distance_m[0], p.distance_m[p.distance_m.len() - 1]);
                Ok(Road {
                    speed_mps: speed,
                    rear_delay_s: delay,
                    source: Source::Tracks { tracks: p.to_tracks(s.fade_in_m).starting_at_zero(), origin_m: first },
                    duration_hint_s: Some((last - first) / speed),
                })
            }
            RoadSpec::Iso8608(s) => {
                let gen = s.random_road(ctx)?;
                Ok(Road {
                    speed_mps: speed,
                    rear_delay_s: delay,
                    source: Source::Tracks { tracks: gen.generate(), origin_m: 0.0 },
                    duration_hint_s: Some(gen.length_m / speed),
                })
            }
        }
    }
}

impl Iso8608RoadSpec {
    /// Validates and fills in the generator's inputs.
    fn random_road(&self, ctx: &RoadContext) -> Result<RandomRoad> {
        let (n_min, n_max) = (self.n_min_cycles_per_m, self.n_max_cycles_per_m);
        Rule::Positive.check("road.n_min_cycles_per_m", n_min)?;
        Rule::Positive.check("road.n_max_cycles_per_m", n_max)?;
        if n_max <= n_min {
            return Err(Error::invalid("road.n_max_cycles_per_m", format!("must be > road.n_min_cycles_per_m = {}", format_value(n_min)), n_max));
        }
        Rule::NonNegative.check("road.coherence_decay", self.coherence_decay)?;
        Rule::NonNegative.check("road.fade_in_m", self.fade_in_m)?;
        let track_m = match self.track_m {
            Some(t) => {
                Rule::Positive.check("road.track_m", t)?;
                t
            }
            None => ctx.track_m,
        };
        let length_m = match (self.length_m, ctx.duration_s) {
            (Some(l), _) => {
                Rule::Positive.check("road.length_m", l)?;
                l
            }
            (None, Some(d)) => (self.speed_mps * d + ctx.wheelbase_m).max(2.0 / n_min),
            (None, None) => {
                return Err(Error::InapplicableParameter {
                    field: "road.length_m".into(),
                    reason: "is needed when the scenario duration is not known".into(),
                })
            }
        };
        let (k_lo, k_hi) = band_lines(length_m, n_min, n_max);
        if k_hi < k_lo {
            return Err(Error::invalid("road.length_m", format!("must hold one wavelength of the band, >= {}", format_value(1.0 / n_max)), length_m));
        }
        // 10 samples per shortest wavelength, at most MAX_ROAD_SAMPLES.
        let cap = MAX_ROAD_SAMPLES as f64;
        if length_m * 10.0 * n_max > cap {
            return Err(Error::invalid(
                "road.length_m",
                format!("is too long for road.n_max_cycles_per_m = {} (at most {} m: {MAX_ROAD_SAMPLES} samples)", format_value(n_max), format_value(cap / (10.0 * n_max))),
                length_m,
            ));
        }
        Ok(RandomRoad {
            class: self.class,
            seed: self.seed,
            length_m,
            n_min,
            n_max,
            track_m,
            coherence_decay: self.coherence_decay,
            fade_in_m: self.fade_in_m,
        })
    }
}
