//! `fullcar reduce`: balanced truncation of a model.

use crate::error::CliError;
use crate::model_args::ModelArgs;
use crate::table;
use clap::Args;
use fullcar_core::lti::{balred, BalredMethod, ReductionOrder, StateSpace};
use serde_json::json;

/// Reduce a model by balanced truncation and report the Hankel singular values.
#[derive(Args, Debug)]
#[command(after_help = "Examples:\n  \
fullcar reduce --order 10\n  \
fullcar reduce --order 6 --outputs heave,pitch,roll,susp_defl_fl --json\n  \
fullcar reduce --order 10 --method matchdc   # singular perturbation: exact DC gain\n\n\
The reduction keeps the map from every input to the chosen outputs. Mixed units matter: \
the Hankel singular values of outputs in metres and in newtons are not comparable, so choose \
outputs of one kind or scale them yourself. --json prints hsv, order, error_bound (2 x the sum \
of the discarded HSVs, a bound on the H-infinity error), and the reduced a, b, c, d.")]
pub struct ReduceCmd {
    #[command(flatten)]
    model: ModelArgs,
    /// Number of states to keep.
    #[arg(long)]
    order: usize,
    /// Outputs kept (comma separated).
    #[arg(long, value_delimiter = ',', default_value = "heave,pitch,roll")]
    outputs: Vec<String>,
    /// `truncate` (default) or `matchdc`.
    #[arg(long, default_value = "truncate", value_parser = crate::choice::core_name::<BalredMethod>)]
    method: BalredMethod,
    /// Print the result as JSON.
    #[arg(long)]
    json: bool,
}

impl ReduceCmd {
    /// Runs the command.
    pub fn run(&self) -> Result<(), CliError> {
        let sys = self.model.build()?;
        let names: Vec<&str> = self.outputs.iter().map(|s| s.trim()).collect();
        let sys = sys.select_outputs(&names)?;
        if self.order == 0 || self.order > sys.nx() {
            return Err(CliError::Input(format!("--order must be between 1 and {}, got {}", sys.nx(), self.order)));
        }
        let r = balred(&sys, ReductionOrder::Order(self.order), self.method)?;
        if self.json {
            outln!(
                "{}",
                serde_json::to_string(&json!({
                    "hsv": r.hsv,
                    "order": r.order,
                    "error_bound": r.error_bound,
                    "n_unstable": r.n_unstable,
                    "input_names": r.sys.input_names,
                    "output_names": r.sys.output_names,
                    "a": StateSpace::to_rows(r.sys.a.as_ref()),
                    "b": StateSpace::to_rows(r.sys.b.as_ref()),
                    "c": StateSpace::to_rows(r.sys.c.as_ref()),
                    "d": StateSpace::to_rows(r.sys.d.as_ref()),
                }))?
            );
            return Ok(());
        }
        let rows: Vec<Vec<String>> = r
            .hsv
            .iter()
            .enumerate()
            .map(|(i, h)| vec![format!("{}", i + 1), format!("{h:.4e}"), if i < r.order { "kept".into() } else { "discarded".into() }])
            .collect();
        outln!("balanced truncation of {} states to {} ({} unstable kept exactly)", sys.nx(), r.order, r.n_unstable);
        out!("{}", table::render(&["#", "HSV", ""], &rows));
        outln!("error bound (2 x sum of discarded HSV): {:.4e}", r.error_bound);
        Ok(())
    }
}
