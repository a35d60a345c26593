//! `fullcar scenarios`: list the built-in scenarios, or print one's TOML.

use crate::error::CliError;
use crate::table;
use clap::Args;
use fullcar_core::control::DEFAULT_CONTROLLER_KIND;
use fullcar_core::scenario::BUILTIN_SCENARIOS;

/// List the built-in scenarios (or print one as TOML to start your own).
#[derive(Args, Debug)]
#[command(after_help = "Examples:\n  \
fullcar scenarios\n  \
fullcar scenarios --show double-bump-up > my-bump.toml   # then edit and `fullcar run my-bump.toml`")]
pub struct ScenariosCmd {
    /// Print the TOML of this built-in scenario.
    #[arg(long, value_name = "NAME")]
    show: Option<String>,
    /// Print the list as JSON.
    #[arg(long)]
    json: bool,
}

impl ScenariosCmd {
    /// Runs the command.
    pub fn run(&self) -> Result<(), CliError> {
        if let Some(name) = &self.show {
            let (_, _, text) = BUILTIN_SCENARIOS.iter().find(|(n, _, _)| n == name).ok_or_else(|| {
                CliError::Input(format!(
                    "unknown built-in scenario '{name}' (expected one of: {})",
                    BUILTIN_SCENARIOS.iter().map(|(n, _, _)| *n).collect::<Vec<_>>().join(", ")
                ))
            })?;
            // A scenario without [controller] runs the default law: say so where the user starts from.
            if !text.contains("[controller]") {
                outln!(
                    "# No [controller] table: this scenario runs the default controller, kind = \"{DEFAULT_CONTROLLER_KIND}\"\n\
                     # (ride weights, full design model). Add one to choose, e.g.:\n\
                     # [controller]\n\
                     # kind = \"passive\"   # passive | lqr | lqg | pid | fuzzy | skyhook | groundhook | hybrid | mpc"
                );
            }
            out!("{text}");
            return Ok(());
        }
        if self.json {
            let v: Vec<_> = BUILTIN_SCENARIOS
                .iter()
                .map(|(n, d, _)| serde_json::json!({"name": n, "description": d}))
                .collect();
            outln!("{}", serde_json::to_string_pretty(&v)?);
            return Ok(());
        }
        let rows: Vec<Vec<String>> = BUILTIN_SCENARIOS.iter().map(|(n, d, _)| vec![n.to_string(), d.to_string()]).collect();
        out!("{}", table::render(&["name", "description"], &rows));
        Ok(())
    }
}
