//! `fullcar run`: run one scenario, summarise it and optionally log it.
//! Without a scenario: the demo (passive vs LQR on `single-bump-up`, and
//! the LQR run's MCAP in `fullcar-demo.mcap`).

use crate::cmd::compare::render;
use crate::error::CliError;
use crate::summary_json::{summary_json, write_json_file};
use clap::Args;
use fullcar_core::control::ControllerSpec;
use fullcar_core::io::{check_distinct, check_output, remove_temp_files, Output};
use fullcar_core::log::mcap_bytes;
use fullcar_core::scenario::{compare, run_scenario, default_comparison_metrics, RunOutput, Scenario};
use std::io::Write;
use std::path::{Path, PathBuf};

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
t = 0 included), and metadata records scenario, vehicle, controller_gains, summary and log.\n\n\
Output files (-o, --summary-json): a new or regular file is written atomically (temporary \
.NAME.fullcar-tmp-PID-N beside it, then a rename; a replaced file keeps its permissions); a symlink is \
followed and its target written so; `-` (standard output), a FIFO or a character device is \
written as a stream (the printed summary then goes to stderr). Refused before the run (exit 2): \
a directory, a block device or socket, a file this user may not write in place (no owner write \
bit, or another user's file not writable by us, also as root), an output that is the scenario \
file, two outputs on one file. Ctrl-C removes the temporary file; those of killed runs are \
removed by the next write into their directory.")]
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
        // Ctrl-C removes the temporary file of a write under way (the
        // default action would leave it, full size, beside the output), also
        // the probe that checks an output's directory before the run.
        ctrlc::set_handler(|| {
            remove_temp_files();
            crate::out::eprint_line("error: interrupted");
            std::process::exit(130);
        })
        .map_err(|e| CliError::Run(format!("installing the Ctrl-C handler: {e}")))?;
        let name = self.scenario.as_deref().unwrap_or(DEMO_SCENARIO);
        let scenario = Scenario::load(name)?;
        let mcap = self.output.clone().or_else(|| self.scenario.is_none().then(|| PathBuf::from(DEMO_MCAP)));
        // Fail before the simulation, not after it, when an output cannot be written.
        let mcap_out = mcap.as_deref().map(check_output).transpose()?;
        let json_out = self.summary_json.as_deref().map(check_output).transpose()?;
        let outputs: Vec<(&str, &Output)> = [("-o", &mcap_out), ("--summary-json", &json_out)]
            .into_iter()
            .filter_map(|(flag, o)| o.as_ref().map(|o| (flag, o)))
            .collect();
        check_distinct(&outputs, &[("the scenario file", Path::new(name))])?;
        // The MCAP log is assembled in memory: it counts in the run's budget.
        if mcap_out.is_some() {
            scenario.run_estimate()?.with_log().check()?;
        }
        // With an output on standard output, the printed summary goes to stderr.
        let mut text: Box<dyn Write> =
            if outputs.iter().any(|(_, o)| o.is_stdout()) { Box::new(crate::out::Stderr) } else { Box::new(crate::out::Stdout) };
        if self.scenario.is_none() && !self.quiet {
            let specs = [ControllerSpec::of_kind("passive"), ControllerSpec::of_kind("lqr")];
            let metrics = default_comparison_metrics(scenario.kind);
            write!(text, "{}", render(&compare(&scenario, &specs, &metrics)?)).map_err(printing)?;
        }
        let out = run_scenario(&scenario, None)?;
        // A linear run beyond the limits the linear model ignores: one line.
        let warnings = fullcar_core::metrics::validity_warnings(&out.summary);
        if !warnings.is_empty() && !self.quiet {
            crate::out::eprint_line(&format!("warning: {}", warnings.join("; ")));
        }
        if let Some(o) = &json_out {
            write_json_file(o, &summary_json(&scenario.name, &out.controller, &out.summary))?;
        }
        if let Some(o) = &mcap_out {
            o.write(&mcap_bytes(&scenario, &out)?)?;
        }
        if !self.quiet {
            print_summary(&mut text, &scenario, &out, self.verbose).map_err(printing)?;
            if let Some(p) = &mcap {
                writeln!(text, "MCAP log written to {} (open it in Foxglove)", p.display()).map_err(printing)?;
            }
        }
        Ok(())
    }
}

fn printing(e: std::io::Error) -> CliError {
    CliError::Run(format!("printing the summary: {e}"))
}

fn print_summary(w: &mut dyn Write, scenario: &Scenario, out: &RunOutput, verbose: bool) -> std::io::Result<()> {
    let s = &out.summary;
    // A figure of an output the scenario does not record (`sim.outputs`) shows as "-".
    let get = |o: &str, m: &str, digits: usize| s.get(o, m).map_or_else(|| "-".to_string(), |v| format!("{v:.digits$}"));
    writeln!(w, "scenario '{}' with controller '{}': {} steps of {} s", scenario.name, out.controller, out.result.time_s.len() - 1, scenario.sim.dt_s)?;
    if verbose {
        for (name, v) in s.flatten() {
            writeln!(w, "  {name} = {v:.6e}")?;
        }
        return Ok(());
    }
    writeln!(w, "  heave peak {} m, heave accel Wk RMS {} m/s^2", get("heave", "peak_abs", 4), get("heave_accel", "wk_rms", 4))?;
    writeln!(w, "  pitch peak {} rad, roll peak {} rad", get("pitch", "peak_abs", 5), get("roll", "peak_abs", 5))?;
    writeln!(
        w,
        "  suspension travel peak {} m (rattle space {} m), tyre load ratio peak {}",
        get("overall", "susp_travel_peak", 4),
        get("overall", "rattle_space_m", 3),
        get("overall", "tyre_load_ratio_peak", 3)
    )?;
    writeln!(w, "  actuator force peak {} N", get("overall", "actuator_force_peak", 1))?;
    if let Some(stats) = &out.controller_stats {
        let items: Vec<String> = stats.iter().map(|(k, v)| format!("{k} {v:.4e}")).collect();
        writeln!(w, "  controller: {}", items.join(", "))?;
    }
    Ok(())
}
