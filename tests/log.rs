//! MCAP logs read back with the mcap crate's reader: schemas, message
//! counts and times, values against the full-rate result and the summary,
//! the 3D scene's pose convention, metadata.

use fullcar::log::{log_indices, log_step, mcap_bytes, scene::body_rotation, write_mcap};
use fullcar::scenario::{run_scenario, RunOutput, Scenario, ScenarioSpec};
use std::collections::BTreeMap;
use std::path::Path;

fn scenario(extra_sim: &str) -> Scenario {
    let toml = format!(
        "name = \"log-test\"\n[road]\nkind = \"bump\"\nheight_m = 0.05\nstart_s = 0.2\nwidth_s = 0.1\nspeed_mps = 10.0\nsides = \"left\"\n\
         [sim]\nduration_s = 1.0\n{extra_sim}"
    );
    ScenarioSpec::from_toml_str(&toml, "log-test").unwrap().resolve(Path::new(".")).unwrap()
}

struct Log {
    schemas: BTreeMap<String, (String, serde_json::Value)>,
    messages: BTreeMap<String, Vec<(u64, serde_json::Value)>>,
    metadata: BTreeMap<String, BTreeMap<String, String>>,
}

fn read(bytes: &[u8]) -> Log {
    let mut schemas = BTreeMap::new();
    let mut messages: BTreeMap<String, Vec<(u64, serde_json::Value)>> = BTreeMap::new();
    for m in mcap::MessageStream::new(bytes).unwrap() {
        let m = m.unwrap();
        assert_eq!(m.channel.message_encoding, "json");
        let s = m.channel.schema.as_ref().expect("every channel has a schema");
        assert_eq!(s.encoding, "jsonschema");
        let schema: serde_json::Value = serde_json::from_slice(&s.data).expect("schema is JSON");
        schemas.insert(m.channel.topic.clone(), (s.name.clone(), schema));
        let v: serde_json::Value = serde_json::from_slice(&m.data).expect("message is JSON");
        messages.entry(m.channel.topic.clone()).or_default().push((m.log_time, v));
    }
    let summary = mcap::Summary::read(bytes).unwrap().expect("summary section");
    let metadata = summary
        .metadata_indexes
        .iter()
        .map(|i| {
            let r = mcap::read::metadata(bytes, i).unwrap();
            (r.name, r.metadata)
        })
        .collect();
    Log { schemas, messages, metadata }
}

fn run(s: &Scenario) -> (RunOutput, Log) {
    let out = run_scenario(s, None).unwrap();
    let log = read(&mcap_bytes(s, &out).unwrap());
    (out, log)
}

#[test]
fn topics_schemas_counts_and_times() {
    let s = scenario("");
    let (out, log) = run(&s);
    let topics: Vec<&str> = log.messages.keys().map(|s| s.as_str()).collect();
    assert_eq!(topics, ["/actuator", "/body", "/controller", "/corners", "/outputs", "/road", "/scene", "/tf"]);
    // 1 s at 1 ms, 100 Hz: every 10th of 1001 samples, t = 0 included: 101.
    assert_eq!(log_step(s.sim.dt_s, s.sim.log_rate_hz), 10);
    for (topic, msgs) in &log.messages {
        assert_eq!(msgs.len(), 101, "{topic}");
        assert!(msgs.windows(2).all(|w| w[1].0 > w[0].0), "{topic}: log times must strictly increase");
        assert_eq!(msgs[0].0, 0);
        assert_eq!(msgs[100].0, 1_000_000_000);
        let (_, schema) = &log.schemas[topic];
        assert_eq!(schema["type"], "object", "{topic}");
    }
    assert_eq!(log.schemas["/tf"].0, "foxglove.FrameTransforms");
    assert_eq!(log.schemas["/scene"].0, "foxglove.SceneUpdate");
    // Flat fields carry the output names and match the full-rate result at the logged samples.
    let idx = log_indices(out.result.time_s.len(), 10);
    for (topic, name) in [("/corners", "susp_defl_fl"), ("/body", "pitch"), ("/actuator", "actuator_force_fl"), ("/road", "road_fl")] {
        let series: &[f64] = if name == "road_fl" { &out.result.road[0] } else { out.result.output(name).unwrap() };
        for ((_, m), &k) in log.messages[topic].iter().zip(&idx) {
            assert_eq!(m[name].as_f64().unwrap(), series[k], "{topic}.{name} at sample {k}");
            assert!(log.schemas[topic].1["properties"][name].is_object());
        }
    }
    // Commands appear on /actuator and /controller.
    let cmd = &out.result.command_names[0];
    assert!(log.messages["/controller"][50].1[cmd].is_number());
}

fn max_abs_heave(log: &Log) -> f64 {
    log.messages["/body"].iter().map(|(_, m)| m["heave"].as_f64().unwrap().abs()).fold(0.0, f64::max)
}

#[test]
fn logged_heave_peak_is_the_summary_peak_at_the_logging_rate() {
    // At 100 Hz the log holds every 10th sample: its peak is the peak of
    // those samples, at most the full-rate summary's.
    let s = scenario("");
    let (out, log) = run(&s);
    let heave = out.result.output("heave").unwrap();
    let sampled = log_indices(heave.len(), 10).iter().map(|&k| heave[k].abs()).fold(0.0, f64::max);
    let full = out.summary.get("heave", "peak_abs").unwrap();
    assert_eq!(max_abs_heave(&log), sampled);
    assert!(sampled <= full);
    assert!(full - sampled < 0.05 * full, "coarse sampling lost too much: {sampled} vs {full}");
    // Logging every step (log_rate_hz = 1 / dt_s) gives the summary's value exactly.
    let s = scenario("log_rate_hz = 1000.0\n");
    let (out, log) = run(&s);
    assert_eq!(log.messages["/body"].len(), 1001);
    assert_eq!(max_abs_heave(&log), out.summary.get("heave", "peak_abs").unwrap());
}

#[test]
fn metadata_makes_the_log_self_describing() {
    let s = scenario("");
    let (out, log) = run(&s);
    for name in ["scenario", "vehicle", "controller_gains", "summary", "log"] {
        assert!(log.metadata.contains_key(name), "metadata '{name}' missing: {:?}", log.metadata.keys());
    }
    let spec: ScenarioSpec = ScenarioSpec::from_toml_str(&log.metadata["scenario"]["toml"], "meta").unwrap();
    assert_eq!(spec, s.spec);
    assert_eq!(log.metadata["vehicle"]["sprung_mass_kg"].parse::<f64>().unwrap(), s.vehicle.sprung_mass_kg);
    let peak: f64 = log.metadata["summary"]["heave.peak_abs"].parse().unwrap();
    assert_eq!(peak, out.summary.get("heave", "peak_abs").unwrap());
    let d = out.design.as_ref().unwrap();
    let g = &log.metadata["controller_gains"];
    let key = format!("K.{}.{}", out.result.command_names[0], d.design_sys.state_names[0]);
    assert_eq!(g[&key].parse::<f64>().unwrap(), d.k_named[(0, 0)]);
    assert_eq!(log.metadata["log"]["samples"], "101");
    // Passive runs have no gains.
    let mut passive = scenario("");
    passive.controller = fullcar::control::ControllerSpec::of_kind("passive");
    let (_, log) = run(&passive);
    assert!(!log.metadata.contains_key("controller_gains"));
}

fn rotate(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
    // v' = v + 2 w (u x v) + 2 u x (u x v), u = (x, y, z).
    let (u, w) = ([q[0], q[1], q[2]], q[3]);
    let cross = |a: [f64; 3], b: [f64; 3]| [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    let t = cross(u, v);
    let t2 = cross(u, t);
    [0, 1, 2].map(|i| v[i] + 2.0 * w * t[i] + 2.0 * t2[i])
}

#[test]
fn body_pose_follows_iso_8855() {
    // Positive pitch is nose-down: the nose (+x) goes down.
    let nose = rotate(body_rotation(0.1, 0.0), [1.0, 0.0, 0.0]);
    assert!((nose[2] + 0.1f64.sin()).abs() < 1e-12, "{nose:?}");
    // Positive roll is left side up: +y goes up.
    let left = rotate(body_rotation(0.0, 0.1), [0.0, 1.0, 0.0]);
    assert!((left[2] - 0.1f64.sin()).abs() < 1e-12, "{left:?}");
    // The /tf message of a run carries heave and that rotation.
    let s = scenario("");
    let (out, log) = run(&s);
    let k = 30; // message 30 = sample 300
    let tf = &log.messages["/tf"][k].1["transforms"][0];
    assert_eq!(tf["parent_frame_id"], "world");
    assert_eq!(tf["child_frame_id"], "body");
    let heave = out.result.output("heave").unwrap()[300];
    assert!((tf["translation"]["z"].as_f64().unwrap() - (fullcar::log::scene::BODY_CG_HEIGHT_M + heave)).abs() < 1e-15);
    let q = body_rotation(out.result.output("pitch").unwrap()[300], out.result.output("roll").unwrap()[300]);
    assert_eq!(tf["rotation"]["y"].as_f64().unwrap(), q[1]);
    assert_eq!(tf["timestamp"]["nsec"], 300_000_000);
    // The scene: a body box and one cylinder per wheel.
    let scene = &log.messages["/scene"][k].1;
    let ents = scene["entities"].as_array().unwrap();
    assert_eq!(ents[0]["cubes"].as_array().unwrap().len(), 1);
    assert_eq!(ents[1]["cylinders"].as_array().unwrap().len(), 4);
}

#[test]
fn write_mcap_is_atomic_and_leaves_no_temporary_file() {
    let dir = std::env::temp_dir().join(format!("fullcar-log-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let s = scenario("");
    let out = run_scenario(&s, None).unwrap();
    let p = dir.join("run.mcap");
    write_mcap(&p, &s, &out).unwrap();
    assert_eq!(std::fs::read(&p).unwrap(), mcap_bytes(&s, &out).unwrap());
    let names: Vec<String> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert_eq!(names, ["run.mcap"]);
    // A directory that does not exist: an error naming the path.
    let e = write_mcap(&dir.join("no/such/dir/run.mcap"), &s, &out).unwrap_err().to_string();
    assert!(e.contains("no/such/dir/run.mcap"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A run's own outputs, commands and road, given back as named series, are
/// rebuilt into the same result and summarised to the same summary; a
/// missing series is named and uneven time is refused.
#[test]
fn a_run_rebuilt_from_its_series_has_its_summary() {
    use fullcar::log::{run_from_series, ROAD_SERIES};
    let s = scenario("");
    let out = run_scenario(&s, None).unwrap();
    let r = &out.result;
    let mut names: Vec<String> = r.output_names.clone();
    let mut series: Vec<Vec<f64>> = r.outputs.clone();
    names.extend(r.command_names.iter().cloned());
    series.extend(r.commands.iter().cloned());
    names.extend(ROAD_SERIES.iter().map(|n| n.to_string()));
    series.extend(r.road.iter().cloned());
    let (_, again) = run_from_series(s.clone(), &out.controller, r.time_s.clone(), &names, series.clone(), None).unwrap();
    assert_eq!(again.result.outputs, r.outputs);
    assert_eq!(again.summary, out.summary);
    let e = run_from_series(s.clone(), "x", r.time_s.clone(), &names[1..], series[1..].to_vec(), None).unwrap_err().to_string();
    assert!(e.contains(&format!("unknown signal (needed by the log) '{}'", names[0])), "{e}");
    // Shapes: names and series paired, every series as long as the time, no name twice.
    let e = run_from_series(s.clone(), "x", r.time_s.clone(), &names, series[1..].to_vec(), None).unwrap_err().to_string();
    assert!(e.contains(&format!("{} signal names for {} series", names.len(), series.len() - 1)), "{e}");
    let mut short = series.clone();
    short[0].pop();
    let e = run_from_series(s.clone(), "x", r.time_s.clone(), &names, short, None).unwrap_err().to_string();
    assert!(e.contains(&format!("signals['{}'] has {} samples, time has {}", names[0], r.time_s.len() - 1, r.time_s.len())), "{e}");
    let mut twice = names.clone();
    twice[1] = twice[0].clone();
    let e = run_from_series(s.clone(), "x", r.time_s.clone(), &twice, series.clone(), None).unwrap_err().to_string();
    assert!(e.contains(&format!("signals['{}'] is given twice", names[0])), "{e}");
    let mut t = r.time_s.clone();
    t[3] += 0.5 * r.dt_s;
    assert!(run_from_series(s, "x", t, &names, series, None).unwrap_err().to_string().contains("not uniformly sampled"));
}
