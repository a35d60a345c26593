//! `fullcar design`: an LQR for a model, with its diagnostics.

use crate::error::CliError;
use crate::model_args::ModelArgs;
use clap::Args;
use fullcar_core::control::{design_lqr, DesignModel, LqrDesign, LqrSpec, WeightsSpec};
use fullcar_core::lti::StateSpace;
use serde_json::json;

/// Design an LQR (state feedback u = -K x) for a model.
#[derive(Args, Debug)]
#[command(after_help = "Weights:\n  \
ride    output-weighted ride cost (default): heave/pitch/roll accelerations (0.5 m/s^2, 0.5 rad/s^2),\n          \
suspension deflections (the vehicle's rattle space), tyre deflections (0.01 m), commands (2000 N),\n          \
each weighted 1/scale^2; the cross term N comes from the accelerations' force feed-through.\n  \
bryson  Bryson's rule on the states: heave, wheel heights 0.05 m; pitch, roll 0.05 rad; heave rate\n          \
0.5 m/s; pitch/roll rates 0.5 rad/s; wheel velocities 2 m/s; actuator states 2000 N; commands 2000 N.\n\n\
Examples:\n  \
fullcar design\n  \
fullcar design --weights bryson --json\n  \
fullcar design --reduce 10 --json   # LQR on a 10-state balanced truncation\n\n\
--json prints q, r, n, k, p (the Riccati solution), closed_loop_poles ([re, im]), residual, condition, \
state_names, and with --reduce also hsv, order, error_bound.")]
pub struct DesignCmd {
    #[command(flatten)]
    model: ModelArgs,
    /// Weights: `ride` or `bryson`.
    #[arg(long, default_value = "ride", value_parser = ["ride", "bryson"])]
    weights: String,
    /// Design on a balanced truncation of this order.
    #[arg(long, value_name = "ORDER")]
    reduce: Option<usize>,
    /// Print the design as JSON.
    #[arg(long)]
    json: bool,
}

fn rows(m: &fullcar_core::faer::Mat<f64>) -> Vec<Vec<f64>> {
    StateSpace::to_rows(m.as_ref())
}

impl DesignCmd {
    /// Runs the command.
    pub fn run(&self) -> Result<(), CliError> {
        let spec = LqrSpec {
            design_model: self.reduce.map(DesignModel::Reduced).unwrap_or(DesignModel::Full),
            include_actuator_dynamics: true,
            weights: WeightsSpec::Named(self.weights.clone()),
        };
        let d = design_lqr(&self.model.vehicle()?, self.model.kind()?, &self.model.actuator()?, &spec)?;
        if self.json {
            outln!("{}", serde_json::to_string(&design_json(&d))?);
        } else {
            out!("{}", self.summary(&d));
        }
        Ok(())
    }

    fn summary(&self, d: &LqrDesign) -> String {
        let s = &d.solution;
        let mut out = format!(
            "LQR on a {}-state {} model ({} weights): relative residual {:.2e}, condition estimate {:.2e}, status {:?}\n",
            d.lqr_sys.nx(),
            if d.reduction.is_some() { "reduced" } else { "full" },
            self.weights,
            s.residual,
            s.condition,
            s.status
        );
        if let Some(r) = &d.reduction {
            out.push_str(&format!(
                "balanced truncation {} -> {} states, error bound 2 sum(discarded HSV) = {:.3e}\nHSV: {}\n",
                d.design_sys.nx(),
                r.order,
                r.error_bound,
                r.hsv.iter().map(|h| format!("{h:.3e}")).collect::<Vec<_>>().join(" ")
            ));
        }
        let mut poles = s.closed_loop_poles.clone();
        poles.sort_by(|a, b| a.norm().total_cmp(&b.norm()));
        out.push_str("closed-loop poles (design model):\n");
        for p in poles.iter().filter(|p| p.im >= 0.0) {
            let f = p.norm() / (2.0 * std::f64::consts::PI);
            out.push_str(&format!("  {:>12.4} {:+11.4}i   f_n {:8.3} Hz  zeta {:.3}\n", p.re, p.im, f, -p.re / p.norm()));
        }
        out.push_str(&format!("gain K: {} x {} on states {}\n", d.k_named.nrows(), d.k_named.ncols(), d.design_sys.state_names.join(", ")));
        out
    }
}

/// The JSON form of a design.
pub fn design_json(d: &LqrDesign) -> serde_json::Value {
    let s = &d.solution;
    let poles: Vec<[f64; 2]> = s.closed_loop_poles.iter().map(|p| [p.re, p.im]).collect();
    let mut v = json!({
        "state_names": d.lqr_sys.state_names,
        "q": rows(&d.weights.q),
        "r": rows(&d.weights.r),
        "n": rows(&d.weights.n),
        "k": rows(&s.k),
        "p": rows(&s.x),
        "closed_loop_poles": poles,
        "residual": s.residual,
        "condition": s.condition,
        "status": format!("{:?}", s.status),
    });
    if let Some(r) = &d.reduction {
        v["hsv"] = json!(r.hsv);
        v["order"] = json!(r.order);
        v["error_bound"] = json!(r.error_bound);
        v["k_full"] = json!(rows(&d.k_named));
        v["full_state_names"] = json!(d.design_sys.state_names);
    }
    v
}
