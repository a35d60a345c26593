//! `fullcar run -o`: the MCAP reads back with the mcap crate; the demo;
//! bad input.

use std::collections::BTreeMap;
use std::process::Command;

fn fullcar(dir: &std::path::Path, args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_fullcar")).current_dir(dir).args(args).output().expect("run fullcar")
}

fn tmpdir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("fullcar-cli-mcap-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

const SCENARIO: &str = "name = \"short-bump\"\n[road]\nkind = \"bump\"\nheight_m = 0.05\nstart_s = 0.3\nwidth_s = 0.2\nspeed_mps = 10.0\n[sim]\nduration_s = 1.5\n";

/// Messages per topic `(log_time, message)` and the metadata records.
fn read(bytes: &[u8]) -> (BTreeMap<String, Vec<(u64, serde_json::Value)>>, Vec<String>) {
    let mut topics: BTreeMap<String, Vec<(u64, serde_json::Value)>> = BTreeMap::new();
    for m in mcap::MessageStream::new(bytes).unwrap() {
        let m = m.unwrap();
        let schema = m.channel.schema.as_ref().unwrap();
        let s: serde_json::Value = serde_json::from_slice(&schema.data).expect("schema is valid JSON");
        assert_eq!(s["type"], "object", "{}", schema.name);
        topics.entry(m.channel.topic.clone()).or_default().push((m.log_time, serde_json::from_slice(&m.data).unwrap()));
    }
    let summary = mcap::Summary::read(bytes).unwrap().unwrap();
    (topics, summary.metadata_indexes.iter().map(|i| i.name.clone()).collect())
}

fn heave_log_peak(topics: &BTreeMap<String, Vec<(u64, serde_json::Value)>>) -> f64 {
    topics["/body"].iter().map(|(_, m)| m["heave"].as_f64().unwrap().abs()).fold(0.0, f64::max)
}

#[test]
fn run_writes_an_mcap_that_reads_back() {
    let d = tmpdir("run");
    std::fs::write(d.join("s.toml"), SCENARIO).unwrap();
    let out = fullcar(&d, &["run", "s.toml", "-o", "run.mcap", "--summary-json", "s.json", "-q"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (topics, meta) = read(&std::fs::read(d.join("run.mcap")).unwrap());
    assert_eq!(topics.len(), 8); // 6 flat topics (incl. /outputs), /tf, /scene
    for (t, msgs) in &topics {
        // 1.5 s x 100 Hz + the sample at t = 0.
        assert_eq!(msgs.len(), 151, "{t}");
        assert!(msgs.windows(2).all(|w| w[1].0 > w[0].0), "{t}");
        assert_eq!(msgs.last().unwrap().0, 1_500_000_000);
    }
    for m in ["scenario", "vehicle", "controller_gains", "summary", "log"] {
        assert!(meta.iter().any(|n| n == m), "{m} missing from {meta:?}");
    }
    let s: serde_json::Value = serde_json::from_slice(&std::fs::read(d.join("s.json")).unwrap()).unwrap();
    let full = s["metrics"]["heave"]["peak_abs"].as_f64().unwrap();
    let logged = heave_log_peak(&topics);
    // The log holds every 10th sample: its peak cannot exceed the full-rate one.
    assert!(logged <= full && logged > 0.95 * full, "{logged} vs {full}");
    // Logging every step, the peaks are the same number.
    std::fs::write(d.join("every.toml"), format!("{SCENARIO}log_rate_hz = 1000.0\n")).unwrap();
    let out = fullcar(&d, &["run", "every.toml", "-o", "every.mcap", "--summary-json", "every.json", "-q"]);
    assert!(out.status.success());
    let (topics, _) = read(&std::fs::read(d.join("every.mcap")).unwrap());
    assert_eq!(topics["/body"].len(), 1501);
    let s: serde_json::Value = serde_json::from_slice(&std::fs::read(d.join("every.json")).unwrap()).unwrap();
    assert_eq!(heave_log_peak(&topics), s["metrics"]["heave"]["peak_abs"].as_f64().unwrap());
    let leftovers: Vec<_> = std::fs::read_dir(&d).unwrap().flatten().filter(|e| e.file_name().to_string_lossy().contains(".tmp")).collect();
    assert!(leftovers.is_empty());
}

#[test]
fn run_without_a_scenario_is_the_demo() {
    let d = tmpdir("demo");
    let out = fullcar(&d, &["run"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("passive") && text.contains("lqr vs passive"), "{text}");
    assert!(text.contains("heave_accel.wk_rms"));
    assert!(text.contains("fullcar-demo.mcap"));
    let (topics, _) = read(&std::fs::read(d.join("fullcar-demo.mcap")).unwrap());
    assert_eq!(topics["/scene"].len(), 801);
}

#[test]
fn bad_input_is_one_line_and_exit_2() {
    let d = tmpdir("bad");
    for args in [
        vec!["run", "no-such-scenario", "-o", "x.mcap"],
        vec!["run", "single-bump-up", "-o", "no/such/dir/x.mcap"],
        vec!["run", "single-bump-up", "--quiet", "--verbose"],
    ] {
        let out = fullcar(&d, &args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.starts_with("error"), "{args:?}: {err}");
        if args[1] != "single-bump-up" || args[2] == "-o" {
            assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        }
    }
    assert!(!d.join("x.mcap").exists());
}
