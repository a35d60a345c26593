//! `fullcar run`: run one scenario, summarise it and optionally log it.
//! Without a scenario: the demo (passive vs LQR on `single-bump-up`, and
//! the LQR run's MCAP in `fullcar-demo.mcap`).

use crate::cmd::compare::render;
use crate::error::CliError;
use crate::summary_json::{summary_json, write_json_file};
use clap::Args;
use fullcar_core::control::ControllerSpec;
use fullcar_core::log::{check_writable, write_mcap};
use fullcar_core::scenario::{compare, run_scenario, RunOutput, Scenario, DEFAULT_COMPARISON_METRICS};
use std::path::PathBuf;

/// The demo's scenario.
pub const DEMO_SCENARIO: &str = "single-bump-up";
/// The demo's MCAP file (without `-o`).
pub const DEMO_MCAP: &str = "fullcar-demo.mcap";

/// Run a scenario (a TOML file or a built-in name) and print its metrics.
#[derive(Args, Debug)]
#[command(after_help = "Examples:\n  \
fullcar run                                   # demo: passive vs LQR on single-bump-up, writes fullcar-demo.mcap\n  \
fullcar run single-bump-up -o bump.mcap       # MCAP log for Foxglove\n  \
fullcar run my-scenario.toml --summary-json summary.json\n\n\
The summary JSON is {\"scenario\": NAME, \"controller\": KIND, \"metrics\": {OUTPUT: {METRIC: VALUE}}}, \
with metrics peak_abs, rms, settling_time_s, rise_time_s for every reported output, wk_rms / we_rms \
and vdv for accelerations, load_ratio_peak for tyre forces, power_mean_abs_w for actuator forces, \
and an \"overall\" entry.\n\n\
The MCAP (JSON messages, jsonschema schemas, zstd chunks; log time = simulated time in ns) has \
/road, /body, /corners, /actuator, /controller, /outputs (fields named like the outputs, e.g. \
/corners.susp_defl_fl), /tf (foxglove.FrameTransforms) and /scene (foxglove.SceneUpdate: body box \
and wheels for the 3D panel), one message per topic every 1/log_rate_hz s of [sim] (default 100 Hz, \
t = 0 included), and metadata records scenario, vehicle, controller_gains, summary and log.")]
pub struct RunCmd {
    /// Scenario: a TOML file or a built-in name (see `fullcar scenarios`);
    /// omitted: the demo.
    scenario: Option<String>,
    /// Write the MCAP log of the run to this file (the demo: default fullcar-demo.mcap).
    #[arg(long, short, value_name = "FILE")]
    output: Option<PathBuf>,
    /// Write the metric summary as JSON to this file.
    #[arg(long, value_name = "FILE")]
    summary_json: Option<PathBuf>,
    /// Print nothing but errors.
    #[arg(long, short, conflicts_with = "verbose")]
    quiet: bool,
    /// Print every metric of the summary.
    #[arg(long, short)]
    verbose: bool,
}

impl RunCmd {
    /// Runs the command.
    pub fn run(&self) -> Result<(), CliError> {
        let name = self.scenario.as_deref().unwrap_or(DEMO_SCENARIO);
        let scenario = Scenario::load(name)?;
        let mcap = self.output.clone().or_else(|| self.scenario.is_none().then(|| PathBuf::from(DEMO_MCAP)));
        // Fail before the simulation, not after it, when an output cannot be written.
        for p in mcap.iter().chain(&self.summary_json) {
            check_writable(p)?;
        }
        if self.scenario.is_none() && !self.quiet {
            let specs = [ControllerSpec::of_kind("passive"), ControllerSpec::of_kind("lqr")];
            let metrics: Vec<String> = DEFAULT_COMPARISON_METRICS.iter().map(|s| s.to_string()).collect();
            print!("{}", render(&compare(&scenario, &specs, &metrics)?));
        }
        let out = run_scenario(&scenario, None)?;
        // A linear run beyond the limits the linear model ignores: one line.
        let warnings = fullcar_core::metrics::validity_warnings(&out.summary);
        if !warnings.is_empty() && !self.quiet {
            eprintln!("warning: {}", warnings.join("; "));
        }
        if let Some(p) = &self.summary_json {
            write_json_file(p, &summary_json(&scenario.name, &out.controller, &out.summary))?;
        }
        if let Some(p) = &mcap {
            write_mcap(p, &scenario, &out)?;
        }
        if !self.quiet {
            print_summary(&scenario, &out, self.verbose);
            if let Some(p) = &mcap {
                println!("MCAP log written to {} (open it in Foxglove)", p.display());
            }
        }
        Ok(())
    }
}

fn print_summary(scenario: &Scenario, out: &RunOutput, verbose: bool) {
    let s = &out.summary;
    // A figure of an output the scenario does not record (`sim.outputs`) shows as "-".
    let get = |o: &str, m: &str, digits: usize| s.get(o, m).map_or_else(|| "-".to_string(), |v| format!("{v:.digits$}"));
    println!("scenario '{}' with controller '{}': {} steps of {} s", scenario.name, out.controller, out.result.time_s.len() - 1, scenario.sim.dt_s);
    if verbose {
        for (name, v) in s.flatten() {
            println!("  {name} = {v:.6e}");
        }
        return;
    }
    println!("  heave peak {} m, heave accel Wk RMS {} m/s^2", get("heave", "peak_abs", 4), get("heave_accel", "wk_rms", 4));
    println!("  pitch peak {} rad, roll peak {} rad", get("pitch", "peak_abs", 5), get("roll", "peak_abs", 5));
    println!(
        "  suspension travel peak {} m (rattle space {} m), tyre load ratio peak {}",
        get("overall", "susp_travel_peak", 4),
        get("overall", "rattle_space_m", 3),
        get("overall", "tyre_load_ratio_peak", 3)
    );
    println!("  actuator force peak {} N", get("overall", "actuator_force_peak", 1));
    if let Some(stats) = &out.controller_stats {
        let items: Vec<String> = stats.iter().map(|(k, v)| format!("{k} {v:.4e}")).collect();
        println!("  controller: {}", items.join(", "));
    }
}
