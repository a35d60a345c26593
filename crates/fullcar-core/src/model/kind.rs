//! Model kinds and the geometry (layout) each one takes from the vehicle.

use crate::error::{Error, Result};
use crate::params::VehicleParams;

/// Which model: quarter (2-DOF), half (pitch plane, 4-DOF) or full (7-DOF).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelKind {
    /// Quarter car: body heave and one wheel.
    Quarter,
    /// Half car in the pitch plane: heave, pitch, front and rear wheel.
    Half,
    /// Full car: heave, pitch, roll and four wheels.
    Full,
}

impl ModelKind {
    /// Parses `quarter`, `half` or `full`.
    pub fn parse(name: &str) -> Result<Self> {
        match name {
            "quarter" => Ok(Self::Quarter),
            "half" => Ok(Self::Half),
            "full" => Ok(Self::Full),
            _ => Err(Error::UnknownName {
                what: "model kind".into(),
                name: name.into(),
                expected: "quarter, half, full".into(),
            }),
        }
    }

    /// The name used in TOML and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Quarter => "quarter",
            Self::Half => "half",
            Self::Full => "full",
        }
    }

    /// The body DOFs of this kind, in state order (as [`Layout::new`] builds them).
    pub fn body_dofs(self) -> &'static [BodyDof] {
        match self {
            Self::Quarter => &[BodyDof::Heave],
            Self::Half => &[BodyDof::Heave, BodyDof::Pitch],
            Self::Full => &[BodyDof::Heave, BodyDof::Pitch, BodyDof::Roll],
        }
    }

    /// The corner names of this kind, in state order (as [`Layout::new`] builds them).
    pub fn corner_names(self) -> &'static [&'static str] {
        match self {
            Self::Quarter => &["fl"],
            Self::Half => &["fl", "rl"],
            Self::Full => &["fl", "fr", "rl", "rr"],
        }
    }
}

/// A rigid-body degree of freedom of the body.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyDof {
    /// Vertical translation, m, positive up.
    Heave,
    /// Rotation about y, rad, positive nose-down.
    Pitch,
    /// Rotation about x, rad, positive left-side-up.
    Roll,
}

impl BodyDof {
    /// Signal name: `heave`, `pitch` or `roll`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Heave => "heave",
            Self::Pitch => "pitch",
            Self::Roll => "roll",
        }
    }

    /// How much the body point at `(x_m, y_m)` moves per unit of this DOF.
    pub fn corner_gain(self, x_m: f64, y_m: f64) -> f64 {
        match self {
            Self::Heave => 1.0,
            Self::Pitch => -x_m,
            Self::Roll => y_m,
        }
    }
}

/// One suspension corner: position and the parameters acting there.
#[derive(Debug, Clone, PartialEq)]
pub struct Corner {
    /// `fl`, `fr`, `rl` or `rr`.
    pub name: &'static str,
    /// Longitudinal position from the CG, m, positive forward.
    pub x_m: f64,
    /// Lateral position from the CG, m, positive left.
    pub y_m: f64,
    /// Unsprung mass, kg.
    pub unsprung_mass_kg: f64,
    /// Suspension spring, N/m.
    pub spring_n_per_m: f64,
    /// Suspension damper, N s/m.
    pub damper_ns_per_m: f64,
    /// Tyre stiffness, N/m.
    pub tyre_stiffness_n_per_m: f64,
    /// Tyre damping, N s/m.
    pub tyre_damping_ns_per_m: f64,
    /// Whether the corner is on the front axle (its elements are the front ones).
    pub front: bool,
    /// Static tyre load, N ([`static_wheel_load_n`]).
    pub static_tyre_load_n: f64,
}

/// Standard gravity, m/s^2.
pub const STANDARD_GRAVITY_MPS2: f64 = 9.80665;

/// Static load of a front or rear wheel on the road, N: the corner's share
/// of the sprung weight (front `m_s g b / (2 (a + b))`, rear
/// `m_s g a / (2 (a + b))`) plus its unsprung weight. The one definition
/// behind the layout's [`Corner::static_tyre_load_n`] and the metrics'
/// tyre load ratios.
pub fn static_wheel_load_n(v: &VehicleParams, front: bool) -> f64 {
    let (a, b) = (v.cg_to_front_axle_m, v.cg_to_rear_axle_m);
    let body_share = if front { b / (a + b) } else { a / (a + b) } / 2.0;
    let mu = if front { v.unsprung_mass_front_kg } else { v.unsprung_mass_rear_kg };
    (v.sprung_mass_kg * body_share + mu) * STANDARD_GRAVITY_MPS2
}

/// An anti-roll bar between a left and a right corner of one axle: the
/// force `k (d_l - d_r)` pulls the left body corner down and pushes the
/// right one up (and the reverse on the wheels), `d` the suspension
/// deflections (body minus wheel).
#[derive(Debug, Clone, PartialEq)]
pub struct AntiRollBar {
    /// Index of the left corner in [`Layout::corners`].
    pub left: usize,
    /// Index of the right corner.
    pub right: usize,
    /// `k`, N/m on the deflection difference: roll stiffness / (2 half track)^2.
    pub rate_n_per_m: f64,
}

/// The geometry and inertia of one model kind for one vehicle.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// The model kind.
    pub kind: ModelKind,
    /// Body DOFs with their inertia (kg or kg m^2).
    pub body: Vec<(BodyDof, f64)>,
    /// The corners, in FL, FR, RL, RR order (those present).
    pub corners: Vec<Corner>,
    /// The anti-roll bars with a nonzero stiffness (full car only: the
    /// quarter and half cars move left and right alike).
    pub anti_roll_bars: Vec<AntiRollBar>,
}

impl Layout {
    /// The layout of `kind` for vehicle `v` (see the module docs for the
    /// quarter- and half-car reductions).
    pub fn new(v: &VehicleParams, kind: ModelKind) -> Self {
        let (a, b) = (v.cg_to_front_axle_m, v.cg_to_rear_axle_m);
        let front = |name, y_m| Corner {
            name,
            x_m: a,
            y_m,
            unsprung_mass_kg: v.unsprung_mass_front_kg,
            spring_n_per_m: v.spring_rate_n_per_m(true),
            damper_ns_per_m: v.damper_rate_ns_per_m(true),
            tyre_stiffness_n_per_m: v.tyre_stiffness_front_n_per_m,
            tyre_damping_ns_per_m: v.tyre_damping_front_ns_per_m,
            front: true,
            static_tyre_load_n: static_wheel_load_n(v, true),
        };
        let rear = |name, y_m| Corner {
            name,
            x_m: -b,
            y_m,
            unsprung_mass_kg: v.unsprung_mass_rear_kg,
            spring_n_per_m: v.spring_rate_n_per_m(false),
            damper_ns_per_m: v.damper_rate_ns_per_m(false),
            tyre_stiffness_n_per_m: v.tyre_stiffness_rear_n_per_m,
            tyre_damping_ns_per_m: v.tyre_damping_rear_ns_per_m,
            front: false,
            static_tyre_load_n: static_wheel_load_n(v, false),
        };
        let bar = |left, right, roll_nm_per_rad: f64, half_track_m: f64| AntiRollBar { left, right, rate_n_per_m: roll_nm_per_rad / (4.0 * half_track_m * half_track_m) };
        let (tf, tr) = (v.half_track_front_m, v.half_track_rear_m);
        match kind {
            ModelKind::Quarter => Self {
                kind,
                body: vec![(BodyDof::Heave, v.sprung_mass_kg * b / (2.0 * (a + b)))],
                corners: vec![front("fl", tf)],
                anti_roll_bars: vec![],
            },
            ModelKind::Half => Self {
                kind,
                body: vec![
                    (BodyDof::Heave, v.sprung_mass_kg / 2.0),
                    (BodyDof::Pitch, v.pitch_inertia_kgm2 / 2.0),
                ],
                corners: vec![front("fl", tf), rear("rl", tr)],
                anti_roll_bars: vec![],
            },
            ModelKind::Full => Self {
                kind,
                body: vec![
                    (BodyDof::Heave, v.sprung_mass_kg),
                    (BodyDof::Pitch, v.pitch_inertia_kgm2),
                    (BodyDof::Roll, v.roll_inertia_kgm2),
                ],
                corners: vec![front("fl", tf), front("fr", -tf), rear("rl", tr), rear("rr", -tr)],
                anti_roll_bars: [bar(0, 1, v.anti_roll_front_nm_per_rad, tf), bar(2, 3, v.anti_roll_rear_nm_per_rad, tr)]
                    .into_iter()
                    .filter(|b| b.rate_n_per_m != 0.0)
                    .collect(),
            },
        }
    }

    /// Number of generalised coordinates (body DOFs + wheels).
    pub fn nq(&self) -> usize {
        self.body.len() + self.corners.len()
    }

    /// Inertia of each generalised coordinate (kg or kg m^2), body DOFs first.
    pub fn masses(&self) -> Vec<f64> {
        let mut m: Vec<f64> = self.body.iter().map(|(_, m)| *m).collect();
        m.extend(self.corners.iter().map(|c| c.unsprung_mass_kg));
        m
    }

    /// Whether any tyre has damping (then road rates are inputs).
    pub fn has_tyre_damping(&self) -> bool {
        self.corners.iter().any(|c| c.tyre_damping_ns_per_m > 0.0)
    }

    /// Names of the generalised coordinates.
    pub fn coordinate_names(&self) -> Vec<String> {
        let mut n: Vec<String> = self.body.iter().map(|(d, _)| d.name().to_string()).collect();
        n.extend(self.corners.iter().map(|c| format!("wheel_z_{}", c.name)));
        n
    }

    /// Names of the generalised velocities.
    pub fn velocity_names(&self) -> Vec<String> {
        let mut n: Vec<String> = self.body.iter().map(|(d, _)| format!("{}_rate", d.name())).collect();
        n.extend(self.corners.iter().map(|c| format!("wheel_vel_{}", c.name)));
        n
    }
}
