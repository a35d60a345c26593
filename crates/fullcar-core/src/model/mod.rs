//! Linear full-car models derived from Newton's laws, with actuator dynamics.
//!
//! # Derivation
//!
//! Generalised coordinates `q = [body DOFs, wheel heights]`: the body DOFs are
//! heave `z` (m, up), pitch `theta` (rad, positive nose-down) and roll `phi`
//! (rad, positive left-side-up), as many as the [`ModelKind`] has; one
//! vertical wheel height per corner (m, up, absolute). A corner at
//! longitudinal position `x_c` (forward of the CG) and lateral `y_c` (left of
//! the CG) moves the body point above it by `z_c = z - x_c theta + y_c phi`
//! (small angles), which defines the corner Jacobian `G`.
//!
//! With the suspension deflection `d = G q_body - z_wheel` (body minus wheel)
//! and the tyre deflection `e = z_wheel - r` (wheel minus road), the potential
//! energy is `(d' K_s d + e' K_t e) / 2`, the dissipation `(d' C_s d + e' C_t e)/2`
//! (dotted quantities), so
//!
//! ```text
//! M q'' + C q' + K q = S' u + W' K_t r + W' C_t r'
//! S = [G, -I],  W = [0, I],  K = S' K_s S + W' K_t W,  C = S' C_s S + W' C_t W
//! ```
//!
//! where `u` are the actuator forces (positive pushing the body up and the
//! wheel down) and `M = diag(m_s, I_pitch, I_roll, m_u...)`.
//!
//! # State vector
//!
//! `x = [q, q']`: for the full car, the 14 states are
//! `heave, pitch, roll, wheel_z_fl, wheel_z_fr, wheel_z_rl, wheel_z_rr`,
//! then `heave_rate, pitch_rate, roll_rate, wheel_vel_fl, ..., wheel_vel_rr`.
//! Actuator states follow: `actuator_force_*` (first-order), or
//! `valve_*, actuator_force_*` per corner (electro-hydraulic).
//!
//! # Model kinds
//!
//! * quarter car: heave only, corner `fl`, body mass = the front-left static
//!   share `m_s b / (2 (a + b))`;
//! * half car (pitch plane): heave and pitch, corners `fl` and `rl`, body mass
//!   `m_s / 2` and pitch inertia `I_pitch / 2` (the left half of a symmetric
//!   car, so its heave and pitch equal the full car's on a left/right
//!   identical road);
//! * full car: heave, pitch, roll and four wheels.
//!
//! The same car with bump stops, tyre lift-off, measured curves and
//! anti-roll bars is the [`NonlinearModel`]; this linear model is its
//! linearisation about static equilibrium (anti-roll bars, being linear,
//! are in both: `K` gains `S' K_bar S`).

mod actuator;
mod kind;
mod mechanical;
mod modes;
mod nonlinear;
mod outputs;

pub use actuator::with_actuator;
pub use kind::{static_wheel_load_n, AntiRollBar, BodyDof, Corner, Layout, ModelKind, STANDARD_GRAVITY_MPS2};
pub use mechanical::{mechanical_model, MechanicalMatrices};
pub use modes::{modes, Mode};
pub use nonlinear::{stiff_elements, CornerForces, NonlinearModel, PiecewiseLinear, StiffElement};

use crate::error::Result;
use crate::lti::StateSpace;
use crate::params::{Actuator, VehicleParams};

/// Builds the state-space model of `kind` for `vehicle`, with `actuator`
/// dynamics appended (inputs `cmd_*` instead of `force_*` unless ideal).
///
/// ```
/// use fullcar_core::{params::{VehicleParams, Actuator}, model::{ModelKind, build_model}};
/// let v = VehicleParams::thesis();
/// let sys = build_model(&v, ModelKind::Full, &Actuator::FirstOrder { bandwidth_hz: 8.0 }).unwrap();
/// assert_eq!(sys.nx(), 18);
/// assert_eq!(&sys.input_names[..4], &["cmd_fl", "cmd_fr", "cmd_rl", "cmd_rr"]);
/// ```
pub fn build_model(vehicle: &VehicleParams, kind: ModelKind, actuator: &Actuator) -> Result<StateSpace> {
    vehicle.validate()?;
    actuator.validate()?;
    let layout = Layout::new(vehicle, kind);
    let mech = mechanical_model(&layout)?;
    with_actuator(&mech, &layout, actuator)
}
