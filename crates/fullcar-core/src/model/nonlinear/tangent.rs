//! The stiffest tangents of the nonlinear elements, for the RK4 step check.
//!
//! The linear model holds the elements' slopes at static equilibrium; away
//! from it the plant can be much stiffer (a progressive bump stop, the
//! steep end of a measured curve), and an RK4 step that is stable on the
//! linear model can diverge there. The check (in the simulation loop)
//! therefore also takes each element at the stiffest tangent it presents in
//! practice, as a vehicle whose linear rates are those tangents:
//!
//! - a bump stop: its tangent stiffness ([`BumpStop::tangent_n_per_m`]) at a
//!   penetration equal to its larger clearance (a stop is not pressed in
//!   further than the travel before it; for a table, its steepest segment,
//!   whatever the penetration), added to the spring's rate, and its contact
//!   damping added to the damper's;
//! - a spring or damper curve: its steepest segment (both branches of a
//!   damper; the end segments continue beyond the table).
//!
//! The tyre is linear up to lift-off, which only takes its stiffness away,
//! and the anti-roll bars are linear: the linear model already holds both.

use crate::params::{BumpStop, VehicleParams};

use super::curve::PiecewiseLinear;

/// One element at its stiffest (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct StiffElement {
    /// The element's field, `vehicle.bump_stop_front` and so on.
    pub field: String,
    /// Its stiffest tangent in words, for an error message.
    pub detail: String,
    /// The vehicle with this element's tangent rates as the axle's linear
    /// spring and damper rates (curves removed).
    pub vehicle: VehicleParams,
    /// Whether this is every element at once (not one alone).
    pub combined: bool,
}

/// The tangent rates `(spring N/m, damper N s/m)` one axle's element adds
/// or sets, with its field name and description.
struct AxleTangent {
    field: String,
    detail: String,
    spring_n_per_m: Option<f64>,
    damper_ns_per_m: Option<f64>,
    /// Whether the rates add to the axle's (a stop) or replace them (a curve).
    adds: bool,
}

fn axle_tangents(v: &VehicleParams, front: bool) -> Vec<AxleTangent> {
    let axle = if front { "front" } else { "rear" };
    let (stop, spring, damper) = if front {
        (&v.bump_stop_front, &v.spring_curve_front, &v.damper_curve_front)
    } else {
        (&v.bump_stop_rear, &v.spring_curve_rear, &v.damper_curve_rear)
    };
    let mut out = Vec::new();
    if let Some(s) = stop {
        let (k, detail) = stop_tangent(s, v.rattle_space_m);
        out.push(AxleTangent { field: format!("vehicle.bump_stop_{axle}"), detail, spring_n_per_m: Some(k), damper_ns_per_m: Some(s.damping_ns_per_m), adds: true });
    }
    if let Some(c) = spring {
        let k = PiecewiseLinear::max_slope_of(&c.points);
        out.push(AxleTangent {
            field: format!("vehicle.spring_curve_{axle}"),
            detail: format!("steepest segment {k:.3e} N/m"),
            spring_n_per_m: Some(k),
            damper_ns_per_m: None,
            adds: false,
        });
    }
    if let Some(c) = damper {
        let k = PiecewiseLinear::max_slope_of(&c.signed_points());
        out.push(AxleTangent {
            field: format!("vehicle.damper_curve_{axle}"),
            detail: format!("steepest segment {k:.3e} N s/m"),
            spring_n_per_m: None,
            damper_ns_per_m: Some(k),
            adds: false,
        });
    }
    out
}

/// A stop's tangent stiffness, N/m, and where it was taken.
fn stop_tangent(s: &BumpStop, rattle_space_m: f64) -> (f64, String) {
    let (c, r) = s.clearances_m(rattle_space_m);
    let delta = c.max(r);
    let k = s.tangent_n_per_m(delta);
    let detail = match s.force_table {
        Some(_) => format!("tangent stiffness {k:.3e} N/m, the table's steepest segment"),
        None => format!("tangent stiffness {k:.3e} N/m at {delta} m penetration, its larger clearance"),
    };
    (k, detail)
}

/// `v` with the given axle tangents in place of its linear rates.
fn stiffened(v: &VehicleParams, tangents: &[(bool, &AxleTangent)]) -> VehicleParams {
    let mut out = v.clone();
    for front in [true, false] {
        let (mut k, mut c) = (v.spring_rate_n_per_m(front), v.damper_rate_ns_per_m(front));
        // Curves first (they replace the rate), then the stops (they add to it).
        for (_, t) in tangents.iter().filter(|(f, t)| *f == front && !t.adds) {
            k = t.spring_n_per_m.map_or(k, |x| k.max(x));
            c = t.damper_ns_per_m.map_or(c, |x| c.max(x));
        }
        for (_, t) in tangents.iter().filter(|(f, t)| *f == front && t.adds) {
            k += t.spring_n_per_m.unwrap_or(0.0);
            c += t.damper_ns_per_m.unwrap_or(0.0);
        }
        if front {
            (out.spring_front_n_per_m, out.damper_front_ns_per_m, out.spring_curve_front, out.damper_curve_front) = (k, c, None, None);
        } else {
            (out.spring_rear_n_per_m, out.damper_rear_ns_per_m, out.spring_curve_rear, out.damper_curve_rear) = (k, c, None, None);
        }
    }
    out
}

/// Each nonlinear element of `v` alone at its stiffest, then (if there is
/// more than one) all of them at once as the last entry, its `field`
/// naming them all. Empty without nonlinear elements.
pub fn stiff_elements(v: &VehicleParams) -> Vec<StiffElement> {
    let front = axle_tangents(v, true);
    let rear = axle_tangents(v, false);
    let all: Vec<(bool, &AxleTangent)> = front.iter().map(|t| (true, t)).chain(rear.iter().map(|t| (false, t))).collect();
    let mut out: Vec<StiffElement> =
        all.iter().map(|&(f, t)| StiffElement { field: t.field.clone(), detail: t.detail.clone(), vehicle: stiffened(v, &[(f, t)]), combined: false }).collect();
    if all.len() > 1 {
        out.push(StiffElement {
            field: all.iter().map(|(_, t)| t.field.as_str()).collect::<Vec<_>>().join(", "),
            detail: "every element at its stiffest at once".into(),
            vehicle: stiffened(v, &all),
            combined: true,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::DamperCurve;

    #[test]
    fn stops_add_their_tangent_and_curves_their_steepest_slope() {
        let mut v = VehicleParams::thesis();
        v.bump_stop_rear = None;
        v.damper_curve_front = Some(DamperCurve { compression: vec![[0.0, 0.0], [0.1, 500.0], [1.0, 1400.0]], rebound: vec![[0.0, 0.0], [0.1, 900.0], [1.0, 2700.0]] });
        let s = stiff_elements(&v);
        assert_eq!(s.iter().map(|e| e.field.as_str()).collect::<Vec<_>>(), ["vehicle.bump_stop_front", "vehicle.damper_curve_front", "vehicle.bump_stop_front, vehicle.damper_curve_front"]);
        // Default stop: k + 3 k3 delta^2 at delta = rattle_space_m = 0.08.
        let k_stop = 5e4 + 3.0 * 1e9 * 0.08 * 0.08;
        assert!((s[0].vehicle.spring_front_n_per_m - (v.spring_front_n_per_m + k_stop)).abs() < 1e-6);
        assert_eq!(s[0].vehicle.damper_front_ns_per_m, v.damper_rate_ns_per_m(true) + 500.0);
        assert_eq!(s[0].vehicle.spring_rear_n_per_m, v.spring_rear_n_per_m);
        // The damper curve's steepest segment: 9000 N s/m (rebound, first).
        assert_eq!(s[1].vehicle.damper_front_ns_per_m, 9000.0);
        assert_eq!(s[1].vehicle.damper_curve_front, None);
        assert_eq!(s[2].vehicle.damper_front_ns_per_m, 9500.0);
        assert_eq!(s.iter().map(|e| e.combined).collect::<Vec<_>>(), [false, false, true]);
        assert!(stiff_elements(&VehicleParams { bump_stop_front: None, bump_stop_rear: None, ..VehicleParams::thesis() }).is_empty());
    }
}
