//! Per-corner control laws: the signals a corner law reads and the
//! controller that runs one law at every corner of a plant.

use super::Controller;
use crate::error::{Error, Result};
use crate::sim::Plant;

/// What a corner law measures at its corner (plant outputs of that corner).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CornerSignals {
    /// Body point height above the corner, `body_z_*`, m.
    pub body_z_m: f64,
    /// Body point velocity, `body_vel_*`, m/s (positive up).
    pub body_vel_mps: f64,
    /// Wheel velocity, `wheel_vel_*`, m/s (positive up).
    pub wheel_vel_mps: f64,
    /// Suspension deflection rate, `susp_vel_*` = body minus wheel velocity, m/s.
    pub susp_vel_mps: f64,
}

/// A control law evaluated independently at each corner.
///
/// ```
/// use fullcar_core::control::{CornerLaw, CornerSignals, SkyhookLaw};
/// let mut law = SkyhookLaw::skyhook(1000.0);
/// let s = CornerSignals { body_vel_mps: 0.1, ..Default::default() };
/// assert_eq!(law.force(0, &s), -100.0);
/// ```
pub trait CornerLaw: Send {
    /// Short name (`pid`, `skyhook`, ...).
    fn name(&self) -> &str;
    /// Prepares the law for `n` corners (allocate per-corner state here).
    fn set_corners(&mut self, n: usize) {
        let _ = n;
    }
    /// Resets internal state before a run.
    fn reset(&mut self) {}
    /// The force command of `corner`, N (positive pushes the body up and
    /// the wheel down). Must not allocate.
    fn force(&mut self, corner: usize, s: &CornerSignals) -> f64;
    /// Told the force actually applied at `corner` after the limits.
    fn applied(&mut self, corner: usize, u: f64) {
        let _ = (corner, u);
    }
}

/// Output rows of one corner: body_z, body_vel, wheel_vel, susp_vel.
type Rows = [usize; 4];

/// Runs a [`CornerLaw`] at every actuated corner of a plant, in the plant's
/// command order, reading that corner's outputs.
///
/// ```
/// use fullcar_core::control::{Controller, CornerController, SkyhookLaw};
/// use fullcar_core::model::{build_model, ModelKind};
/// use fullcar_core::params::{Actuator, VehicleParams};
/// use fullcar_core::sim::Plant;
/// let p = Plant::new(build_model(&VehicleParams::thesis(), ModelKind::Quarter, &Actuator::Ideal).unwrap()).unwrap();
/// let mut c = CornerController::new(SkyhookLaw::skyhook(1000.0), &p).unwrap();
/// let mut y = vec![0.0; p.sys.ny()];
/// y[p.sys.output_index("body_vel_fl").unwrap()] = 0.2;
/// let mut u = [0.0];
/// c.update(0.0, &[], &y, &mut u);
/// assert_eq!(u[0], -200.0);
/// ```
pub struct CornerController<L: CornerLaw> {
    law: L,
    rows: Vec<Rows>,
    /// `rows` flattened, sorted, each once (what the law reads of `y`).
    read: Vec<usize>,
}

impl<L: CornerLaw> CornerController<L> {
    /// Binds `law` to the corners of `plant` (commands `force_<c>` or `cmd_<c>`).
    pub fn new(mut law: L, plant: &Plant) -> Result<Self> {
        let mut rows = Vec::new();
        for name in plant.command_names() {
            let corner = name.strip_prefix("force_").or_else(|| name.strip_prefix("cmd_")).ok_or_else(|| {
                Error::UnknownName { what: "plant command".into(), name: name.clone(), expected: "force_*, cmd_*".into() }
            })?;
            let row = |p: &str| plant.sys.output_index(&format!("{p}_{corner}"));
            rows.push([row("body_z")?, row("body_vel")?, row("wheel_vel")?, row("susp_vel")?]);
        }
        law.set_corners(rows.len());
        let mut read: Vec<usize> = rows.iter().flatten().copied().collect();
        read.sort_unstable();
        read.dedup();
        Ok(Self { law, rows, read })
    }

    /// The law.
    pub fn law(&self) -> &L {
        &self.law
    }
}

impl<L: CornerLaw> Controller for CornerController<L> {
    fn name(&self) -> &str {
        self.law.name()
    }
    fn reset(&mut self) {
        self.law.reset();
    }
    fn update(&mut self, _t_s: f64, _x: &[f64], y: &[f64], u: &mut [f64]) {
        for (k, r) in self.rows.iter().enumerate() {
            let s = CornerSignals { body_z_m: y[r[0]], body_vel_mps: y[r[1]], wheel_vel_mps: y[r[2]], susp_vel_mps: y[r[3]] };
            u[k] = self.law.force(k, &s);
        }
    }
    fn measured_outputs(&self) -> Option<&[usize]> {
        Some(&self.read)
    }
    fn applied(&mut self, u: &[f64]) {
        for (k, &uk) in u.iter().enumerate() {
            self.law.applied(k, uk);
        }
    }
}
