//! `fullcar model`: build a model and print it.

use crate::error::CliError;
use crate::model_args::ModelArgs;
use crate::table;
use clap::Args;
use fullcar_core::lti::StateSpace;
use fullcar_core::model::modes;
use serde_json::json;

/// Print a model: states, inputs, outputs, natural frequencies and damping.
#[derive(Args, Debug)]
#[command(after_help = "Examples:\n  \
fullcar model\n  \
fullcar model --kind half --actuator first_order\n  \
fullcar model --json | python3 -c 'import json,sys; print(json.load(sys.stdin)[\"poles\"])'\n\n\
--json prints an object with state_names, input_names, output_names, a, b, c, d \
(row-major nested lists, every named output in c/d) and poles (list of [re, im]).")]
pub struct ModelCmd {
    #[command(flatten)]
    model: ModelArgs,
    /// Print the model as JSON instead of a summary.
    #[arg(long)]
    json: bool,
}

impl ModelCmd {
    /// Runs the command.
    pub fn run(&self) -> Result<(), CliError> {
        let sys = self.model.build()?;
        if self.json {
            outln!("{}", serde_json::to_string(&model_json(&sys)?)?);
        } else {
            out!("{}", self.summary(&sys)?);
        }
        Ok(())
    }

    fn summary(&self, sys: &StateSpace) -> Result<String, CliError> {
        let mut out = format!(
            "{} car, vehicle '{}', actuator '{}': {} states, {} inputs, {} outputs\n\n",
            self.model.kind.name(),
            self.model.vehicle,
            self.model.actuator()?.kind().name(),
            sys.nx(),
            sys.nu(),
            sys.ny()
        );
        out.push_str(&format!("states:  {}\n", sys.state_names.join(", ")));
        out.push_str(&format!("inputs:  {}\n", sys.input_names.join(", ")));
        out.push_str(&format!("outputs: {}\n\n", sys.output_names.join(", ")));
        let ms = modes(sys, Some(&self.model.masses()?))?;
        let rows: Vec<Vec<String>> = ms
            .iter()
            .map(|m| {
                vec![
                    m.dominant_state.clone(),
                    format!("{:.3}", m.natural_frequency_hz),
                    format!("{:.3}", m.damping_ratio),
                    format!("{:.4}", m.pole.re),
                    format!("{:.4}", m.pole.im),
                ]
            })
            .collect();
        out.push_str("modes (complex pairs listed once):\n");
        out.push_str(&table::render(&["dominant state", "f_n [Hz]", "zeta", "Re(pole)", "Im(pole)"], &rows));
        let stable = ms.iter().all(|m| m.pole.re < 0.0);
        out.push_str(&format!(
            "\n{}\n",
            if stable { "asymptotically stable: every pole has a negative real part" } else { "NOT asymptotically stable" }
        ));
        Ok(out)
    }
}

/// The JSON form of a model (shared with other commands).
pub fn model_json(sys: &StateSpace) -> Result<serde_json::Value, CliError> {
    let poles: Vec<[f64; 2]> = sys.poles()?.iter().map(|p| [p.re, p.im]).collect();
    Ok(json!({
        "state_names": sys.state_names,
        "input_names": sys.input_names,
        "output_names": sys.output_names,
        "a": StateSpace::to_rows(sys.a.as_ref()),
        "b": StateSpace::to_rows(sys.b.as_ref()),
        "c": StateSpace::to_rows(sys.c.as_ref()),
        "d": StateSpace::to_rows(sys.d.as_ref()),
        "poles": poles,
    }))
}
