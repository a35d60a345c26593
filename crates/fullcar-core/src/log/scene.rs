//! The 3D view: a `world -> body` transform and a scene of a box (the
//! body, in the `body` frame) and four cylinders (the wheels) standing on
//! four road patches (in `world`).
//!
//! The car does not travel: the road passes under it, so each wheel and
//! its road patch move vertically with the simulated wheel height and road
//! height. The body frame sits at the CG, `BODY_CG_HEIGHT_M + heave` above
//! the world origin, rotated by pitch about +y (ISO 8855: positive
//! nose-down) and roll about +x (positive left side up), composed as
//! `R = Ry(pitch) Rx(roll)`. Heights and sizes that the model does not
//! have (CG height, wheel radius, body size) are display constants.

use crate::params::VehicleParams;
use serde_json::{json, Value};

/// Display height of the CG above the road datum, m.
pub const BODY_CG_HEIGHT_M: f64 = 0.75;
/// Display wheel radius, m (wheel centres sit this high above `wheel_z`).
pub const WHEEL_RADIUS_M: f64 = 0.3;
/// Display wheel width, m.
pub const WHEEL_WIDTH_M: f64 = 0.2;
/// The fixed frame.
pub const WORLD_FRAME: &str = "world";
/// The body frame (CG, ISO 8855 axes).
pub const BODY_FRAME: &str = "body";

/// Time as Foxglove's `{sec, nsec}`, from nanoseconds.
pub fn stamp(ns: u64) -> Value {
    json!({"sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000})
}

/// Quaternion `{x, y, z, w}` of `Ry(pitch) Rx(roll)`.
pub fn body_rotation(pitch_rad: f64, roll_rad: f64) -> [f64; 4] {
    let (sp, cp) = (0.5 * pitch_rad).sin_cos();
    let (sr, cr) = (0.5 * roll_rad).sin_cos();
    // q_y(p) * q_x(r), Hamilton product, as (x, y, z, w).
    [cp * sr, sp * cr, -sp * sr, cp * cr]
}

fn quat(q: [f64; 4]) -> Value {
    json!({"x": q[0], "y": q[1], "z": q[2], "w": q[3]})
}

fn vec3(x: f64, y: f64, z: f64) -> Value {
    json!({"x": x, "y": y, "z": z})
}

fn color(r: f64, g: f64, b: f64, a: f64) -> Value {
    json!({"r": r, "g": g, "b": b, "a": a})
}

/// A `foxglove.FrameTransforms` message placing the body at time `ns`.
pub fn frame_transforms(ns: u64, heave_m: f64, pitch_rad: f64, roll_rad: f64) -> Value {
    json!({"transforms": [{
        "timestamp": stamp(ns),
        "parent_frame_id": WORLD_FRAME,
        "child_frame_id": BODY_FRAME,
        "translation": vec3(0.0, 0.0, BODY_CG_HEIGHT_M + heave_m),
        "rotation": quat(body_rotation(pitch_rad, roll_rad)),
    }]})
}

/// Longitudinal and lateral position of corner `fl`/`fr`/`rl`/`rr`, m.
pub fn corner_xy(v: &VehicleParams, corner: &str) -> (f64, f64) {
    let front = corner.starts_with('f');
    let x = if front { v.cg_to_front_axle_m } else { -v.cg_to_rear_axle_m };
    let half = if front { v.half_track_front_m } else { v.half_track_rear_m };
    let y = if corner.ends_with('l') { half } else { -half };
    (x, y)
}

fn entity(ns: u64, frame: &str, id: &str, cubes: Vec<Value>, cylinders: Vec<Value>) -> Value {
    json!({
        "timestamp": stamp(ns), "frame_id": frame, "id": id,
        "lifetime": {"sec": 0, "nsec": 0}, "frame_locked": true, "metadata": [],
        "arrows": [], "cubes": cubes, "spheres": [], "cylinders": cylinders,
        "lines": [], "triangles": [], "texts": [], "models": [],
    })
}

/// One wheel of the scene: its corner name, wheel height and road height, m.
pub struct WheelState<'a> {
    /// `fl`, `fr`, `rl` or `rr`.
    pub corner: &'a str,
    /// Wheel vertical displacement, m.
    pub wheel_z_m: f64,
    /// Road height under the wheel, m.
    pub road_m: f64,
}

/// A `foxglove.SceneUpdate` with the body box and the wheels at time `ns`.
pub fn scene_update(ns: u64, v: &VehicleParams, wheels: &[WheelState<'_>]) -> Value {
    let identity = quat([0.0, 0.0, 0.0, 1.0]);
    let length = v.cg_to_front_axle_m + v.cg_to_rear_axle_m + 1.0;
    let width = 2.0 * v.half_track_front_m.max(v.half_track_rear_m);
    let body_cube = json!({
        "pose": {"position": vec3(0.0, 0.0, 0.0), "orientation": identity},
        "size": vec3(length, width, 0.35),
        "color": color(0.2, 0.45, 0.8, 0.8),
    });
    // A cylinder's axis is its z axis: turn it onto y (the axle) by 90 deg about x.
    let axle = quat([std::f64::consts::FRAC_1_SQRT_2, 0.0, 0.0, std::f64::consts::FRAC_1_SQRT_2]);
    let mut cylinders = Vec::new();
    let mut patches = Vec::new();
    for w in wheels {
        let (x, y) = corner_xy(v, w.corner);
        cylinders.push(json!({
            "pose": {"position": vec3(x, y, WHEEL_RADIUS_M + w.wheel_z_m), "orientation": axle},
            "size": vec3(2.0 * WHEEL_RADIUS_M, 2.0 * WHEEL_RADIUS_M, WHEEL_WIDTH_M),
            "bottom_scale": 1.0, "top_scale": 1.0,
            "color": color(0.1, 0.1, 0.1, 1.0),
        }));
        patches.push(json!({
            "pose": {"position": vec3(x, y, w.road_m - 0.025), "orientation": identity},
            "size": vec3(0.8, 0.35, 0.05),
            "color": color(0.5, 0.5, 0.45, 1.0),
        }));
    }
    json!({"deletions": [], "entities": [
        entity(ns, BODY_FRAME, "body", vec![body_cube], vec![]),
        entity(ns, WORLD_FRAME, "wheels", vec![], cylinders),
        entity(ns, WORLD_FRAME, "road", patches, vec![]),
    ]})
}
