//! `fullcar`: the command line of the fullcar suspension engine.
//!
//! A thin layer: parse arguments, call `fullcar-core`, format the result.
//! Exit codes: 0 success, 1 a run failed, 2 bad input (arguments, files,
//! parameters).

mod cmd;
mod error;
mod model_args;
mod table;

use clap::{Parser, Subcommand};
use error::CliError;

/// Design and test active vehicle suspensions.
#[derive(Parser)]
#[command(
    name = "fullcar",
    version,
    about = "Design and test active vehicle suspensions",
    long_about = "fullcar builds linear full-car suspension models from vehicle parameters \
(7-DOF body + wheels, with optional actuator dynamics), and prints them for inspection.\n\n\
Units are SI throughout; axes follow ISO 8855 (x forward, y left, z up; pitch positive \
nose-down, roll positive left-side-up); corners are ordered FL, FR, RL, RR.",
    after_help = "Examples:\n  \
fullcar model                                  # the thesis car, full 7-DOF model\n  \
fullcar model --kind quarter                   # 2-DOF quarter car\n  \
fullcar model --actuator electro_hydraulic     # 22 states: + valve and force per corner\n  \
fullcar model --vehicle my_car.toml --json     # matrices and poles as JSON\n\n\
Exit codes: 0 ok, 1 a run failed, 2 bad input."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print a model: states, inputs, outputs, natural frequencies and damping.
    Model(cmd::model::ModelCmd),
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Model(c) => c.run(),
    };
    if let Err(e) = result {
        eprintln!("error: {e}");
        std::process::exit(e.exit_code());
    }
}

#[allow(dead_code)]
fn _assert_error_is_send(e: CliError) -> impl Send {
    e
}
