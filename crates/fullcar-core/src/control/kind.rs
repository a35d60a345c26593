//! The controller kinds a `[controller]` table selects with `kind`.

use crate::error::{Error, Result};
use std::str::FromStr;

/// Which control law: the `kind` of a `[controller]` table.
///
/// ```
/// use fullcar_core::control::ControllerKind;
/// assert_eq!("hybrid".parse::<ControllerKind>().unwrap(), ControllerKind::Hybrid);
/// assert!(ControllerKind::ALL.iter().all(|(k, n)| k.name() == *n));
/// let e = "warp".parse::<ControllerKind>().unwrap_err().to_string();
/// assert_eq!(e, "unknown controller kind 'warp' (expected one of: passive, lqr, lqg, pid, fuzzy, skyhook, groundhook, hybrid, mpc)");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum ControllerKind {
    /// No active force.
    Passive,
    /// Full-state LQR (the default).
    #[default]
    Lqr,
    /// LQR gain on a Kalman filter's estimate.
    Lqg,
    /// One PID per corner on the suspension deflection.
    Pid,
    /// One fuzzy law per corner.
    Fuzzy,
    /// Skyhook damping per corner.
    Skyhook,
    /// Groundhook damping per corner.
    Groundhook,
    /// A blend of skyhook and groundhook per corner.
    Hybrid,
    /// Model predictive control with force and travel limits.
    Mpc,
}

impl ControllerKind {
    /// Every kind with its name, in the order of [`CONTROLLER_KINDS`](super::CONTROLLER_KINDS).
    pub const ALL: [(ControllerKind, &'static str); 9] = [
        (Self::Passive, "passive"),
        (Self::Lqr, "lqr"),
        (Self::Lqg, "lqg"),
        (Self::Pid, "pid"),
        (Self::Fuzzy, "fuzzy"),
        (Self::Skyhook, "skyhook"),
        (Self::Groundhook, "groundhook"),
        (Self::Hybrid, "hybrid"),
        (Self::Mpc, "mpc"),
    ];

    /// The name used in TOML, on the command line and in Python.
    pub fn name(self) -> &'static str {
        // `ALL` lists the variants in declaration order.
        Self::ALL[self as usize].1
    }
}

impl FromStr for ControllerKind {
    type Err = Error;

    fn from_str(name: &str) -> Result<Self> {
        Self::ALL.iter().find(|(_, n)| *n == name).map(|(k, _)| *k).ok_or_else(|| Error::UnknownName {
            what: "controller kind".into(),
            name: name.into(),
            expected: Self::ALL.map(|(_, n)| n).join(", "),
        })
    }
}

impl std::fmt::Display for ControllerKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
