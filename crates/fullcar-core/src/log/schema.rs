//! JSON schemas (`jsonschema` encoding) of the flat fullcar topics: an
//! object of numbers, one per signal, named like the outputs.

use serde_json::{json, Map, Value};

/// The unit of a signal, from its name (outputs, commands, road heights).
pub fn unit_of(name: &str) -> &'static str {
    let angular = name.starts_with("pitch") || name.starts_with("roll");
    if name == "time_s" || name.ends_with("_time_s") {
        "s"
    } else if name.ends_with("_accel") || name.starts_with("body_accel_") {
        if angular { "rad/s^2" } else { "m/s^2" }
    } else if name.ends_with("_rate") || name.starts_with("road_rate_") || name.contains("_vel_") {
        if angular { "rad/s" } else { "m/s" }
    } else if angular {
        "rad"
    } else if name.starts_with("tyre_force_") || name.starts_with("bump_stop_force_") || name.starts_with("actuator_force_") || name.starts_with("cmd_") || name.starts_with("force_") {
        "N"
    } else if name == "heave" || name.starts_with("road_") || name.contains("_z_") || name.contains("_defl_") {
        "m"
    } else {
        ""
    }
}

/// The schema of a flat message titled `title` with a `time_s` field and one
/// number per name of `fields`.
pub fn flat_schema(title: &str, description: &str, fields: &[String]) -> Value {
    let mut props = Map::new();
    props.insert("time_s".into(), json!({"type": "number", "description": "simulated time, s"}));
    for f in fields {
        let unit = unit_of(f);
        let d = if unit.is_empty() { f.clone() } else { format!("{f}, {unit}") };
        props.insert(f.clone(), json!({"type": "number", "description": d}));
    }
    let mut required = vec!["time_s".to_string()];
    required.extend(fields.iter().cloned());
    json!({
        "title": title,
        "description": description,
        "type": "object",
        "properties": props,
        "required": required,
    })
}
