//! `cargo xtask`: the project's commands, wiring the library crates together.
//!
//! Every command reports a bad argument as one line naming what was wrong and what is allowed,
//! with a non-zero exit code, never a panic.

mod bench;
mod fk;
mod paths;
mod progress;
mod table1;
mod train;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser, Debug)]
#[command(
    name = "cargo xtask",
    about = "feedfreq: reproduce Harnack et al. (2022) and poke at its parts"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Regenerate a paper table or figure.
    Reproduce {
        /// `table1`.
        target: String,
        /// Where outputs go.
        #[arg(long, default_value = "results")]
        out_dir: PathBuf,
    },
    /// Print the end-effector position (metres, base frame) of a condition's chain.
    Fk(fk::FkArgs),
    /// Train one agent and write its learning curve as CSV.
    Train(train::TrainArgs),
    /// Single-threaded training throughput (environment steps per second) at L = 0 and 0.5.
    Bench(bench::BenchArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Reproduce { target, out_dir } => match target.as_str() {
            "table1" => table1::run(&paths::resolve(&out_dir)),
            other => Err(anyhow::anyhow!(
                "unknown target `{other}`: allowed are table1"
            )),
        },
        Command::Fk(args) => fk::run(&args),
        Command::Train(args) => train::run(&args),
        Command::Bench(args) => bench::run(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
