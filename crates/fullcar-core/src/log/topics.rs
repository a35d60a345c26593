//! The flat topics of a run log and which signals each carries.
//!
//! | topic | schema | fields (besides `time_s`) |
//! |---|---|---|
//! | `/road` | `fullcar.Road` | `road_fl`, `road_fr`, `road_rl`, `road_rr` (m) |
//! | `/body` | `fullcar.Body` | `heave`, `pitch`, `roll`, their `_rate` and `_accel` (those the model has) |
//! | `/corners` | `fullcar.Corners` | `body_z_*`, `wheel_z_*`, `susp_defl_*`, `tyre_defl_*`, `tyre_force_*`, `bump_stop_force_*` (nonlinear plant) |
//! | `/actuator` | `fullcar.Actuator` | the applied commands (`cmd_*` or `force_*`, N) and `actuator_force_*` (N) |
//! | `/controller` | `fullcar.Controller` | the commands, then the controller's extra series (`RunOutput::extra_series`) |
//! | `/outputs` | `fullcar.Outputs` | every other model output (`body_vel_*`, `susp_vel_*`, ...), so that the log holds all of them |
//!
//! Every field is a number named exactly like the output (flat objects plot
//! directly in Foxglove as `/corners.susp_defl_fl`, with no array indices).

use crate::scenario::RunOutput;

/// Road heights are named `road_<corner>`, like the model's road inputs.
pub const ROAD_FIELDS: [&str; 4] = ["road_fl", "road_fr", "road_rl", "road_rr"];

const BODY: [&str; 9] =
    ["heave", "pitch", "roll", "heave_rate", "pitch_rate", "roll_rate", "heave_accel", "pitch_accel", "roll_accel"];
const CORNER_PREFIXES: [&str; 6] = ["body_z_", "wheel_z_", "susp_defl_", "tyre_defl_", "tyre_force_", "bump_stop_force_"];

/// One flat topic: name, schema title, description and its series.
pub struct FlatTopic<'a> {
    /// Topic, e.g. `/body`.
    pub topic: &'static str,
    /// Schema name, e.g. `fullcar.Body`.
    pub schema: &'static str,
    /// What the topic carries.
    pub description: &'static str,
    /// `(field name, full-rate series)`.
    pub series: Vec<(String, &'a [f64])>,
}

fn outputs_where<'a>(run: &'a RunOutput, keep: impl Fn(&str) -> bool) -> Vec<(String, &'a [f64])> {
    let r = &run.result;
    r.output_names.iter().zip(&r.outputs).filter(|(n, _)| keep(n)).map(|(n, s)| (n.clone(), s.as_slice())).collect()
}

fn commands(run: &RunOutput) -> Vec<(String, &[f64])> {
    run.result.command_names.iter().zip(&run.result.commands).map(|(n, s)| (n.clone(), s.as_slice())).collect()
}

/// The flat topics of `run`, in log order.
pub fn flat_topics(run: &RunOutput) -> Vec<FlatTopic<'_>> {
    let road = ROAD_FIELDS.iter().zip(&run.result.road).map(|(n, s)| (n.to_string(), s.as_slice())).collect();
    let mut body = Vec::new();
    for name in BODY {
        body.extend(outputs_where(run, |n| n == name));
    }
    let mut corners = Vec::new();
    for p in CORNER_PREFIXES {
        corners.extend(outputs_where(run, |n| n.starts_with(p)));
    }
    let mut actuator = commands(run);
    actuator.extend(outputs_where(run, |n| n.starts_with("actuator_force_")));
    let mut controller = commands(run);
    controller.extend(run.extra_series.iter().map(|(n, s)| (n.clone(), s.as_slice())));
    let logged: std::collections::BTreeSet<String> =
        body.iter().chain(&corners).chain(&actuator).map(|(n, _)| n.clone()).collect();
    let others = outputs_where(run, |n| !logged.contains(n));
    vec![
        FlatTopic { topic: "/road", schema: "fullcar.Road", description: "road height under each wheel, m", series: road },
        FlatTopic { topic: "/body", schema: "fullcar.Body", description: "body heave (m), pitch and roll (rad), rates and accelerations", series: body },
        FlatTopic { topic: "/corners", schema: "fullcar.Corners", description: "per corner: body and wheel heights, suspension and tyre deflections (m), tyre forces (N)", series: corners },
        FlatTopic { topic: "/actuator", schema: "fullcar.Actuator", description: "applied commands and actuator forces, N", series: actuator },
        FlatTopic { topic: "/controller", schema: "fullcar.Controller", description: "controller signals: commands and controller-specific series", series: controller },
        FlatTopic { topic: "/outputs", schema: "fullcar.Outputs", description: "every other model output (velocities, ...), SI units", series: others },
    ]
}
