//! `fullcar run`: run one scenario and summarise it.

use crate::error::CliError;
use crate::summary_json::{summary_json, write_json_file};
use clap::Args;
use fullcar_core::scenario::{run_scenario, Scenario};

/// Run a scenario (a TOML file or a built-in name) and print its metrics.
#[derive(Args, Debug)]
#[command(after_help = "Examples:\n  \
fullcar run single-bump-up\n  \
fullcar run my-scenario.toml --summary-json summary.json\n\n\
The summary JSON is {\"scenario\": NAME, \"controller\": KIND, \"metrics\": {OUTPUT: {METRIC: VALUE}}}, \
with metrics peak_abs, rms, settling_time_s, rise_time_s for every reported output, wk_rms / we_rms \
and vdv for accelerations, load_ratio_peak for tyre forces, power_mean_abs_w for actuator forces, \
and an \"overall\" entry.")]
pub struct RunCmd {
    /// Scenario: a TOML file or a built-in name (see `fullcar scenarios`).
    scenario: String,
    /// Write the metric summary as JSON to this file.
    #[arg(long, value_name = "FILE")]
    summary_json: Option<std::path::PathBuf>,
    /// Print nothing but errors.
    #[arg(long, short)]
    quiet: bool,
}

impl RunCmd {
    /// Runs the command.
    pub fn run(&self) -> Result<(), CliError> {
        let scenario = Scenario::load(&self.scenario)?;
        let out = run_scenario(&scenario, None)?;
        let json = summary_json(&scenario.name, &out.controller, &out.summary);
        if let Some(p) = &self.summary_json {
            write_json_file(p, &json)?;
        }
        if !self.quiet {
            let s = &out.summary;
            let get = |o: &str, m: &str| s.get(o, m).unwrap_or(f64::NAN);
            println!("scenario '{}' with controller '{}': {} steps of {} s", scenario.name, out.controller, out.result.time_s.len() - 1, scenario.sim.dt_s);
            println!("  heave peak {:.4} m, heave accel Wk RMS {:.4} m/s^2", get("heave", "peak_abs"), get("heave_accel", "wk_rms"));
            println!("  pitch peak {:.5} rad, roll peak {:.5} rad", get("pitch", "peak_abs"), get("roll", "peak_abs"));
            println!(
                "  suspension travel peak {:.4} m (rattle space {:.3} m), tyre load ratio peak {:.3}",
                get("overall", "susp_travel_peak"),
                get("overall", "rattle_space_m"),
                get("overall", "tyre_load_ratio_peak")
            );
            println!("  actuator force peak {:.1} N", get("overall", "actuator_force_peak"));
            if let Some(stats) = &out.controller_stats {
                let items: Vec<String> = stats.iter().map(|(k, v)| format!("{k} {v:.4e}")).collect();
                println!("  controller: {}", items.join(", "));
            }
        }
        Ok(())
    }
}
