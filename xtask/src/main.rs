//! `cargo xtask`: the project's commands, wiring the library crates together.
//!
//! Every command reports a bad argument as one line naming what was wrong and what is allowed,
//! with a non-zero exit code, never a panic.

mod archive;
mod bench;
mod bless;
mod check;
mod conditions;
mod docs;
mod figures;
mod fk;
mod moves;
mod paths;
mod predict;
mod progress;
mod reproduce;
mod table1;
mod table2;
mod tasks;
mod train;
mod tune;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser, Debug)]
#[command(
    name = "cargo xtask",
    about = "feedfreq: reproduce Harnack et al. (2022) and poke at its parts"
)]
struct Cli {
    /// The project's working tree (default: the nearest folder holding experiments/ from the
    /// current directory upwards).
    #[arg(long, global = true, value_name = "DIR")]
    root: Option<std::path::PathBuf>,
    #[command(subcommand)]
    command: Command,
    /// Another folder of robot files to register (besides experiments/robots; repeatable).
    #[arg(long, global = true)]
    robots: Vec<std::path::PathBuf>,
    /// The largest robot file or URDF read, in bytes (default 16 MiB).
    #[arg(long, global = true, value_name = "BYTES")]
    max_robot_file_bytes: Option<u64>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Regenerate a paper table or figure from its spec in experiments/.
    Reproduce(reproduce::ReproduceArgs),
    /// Add a spec's finished runs to the committed run archive, or list the archive.
    Archive(archive::ArchiveArgs),
    /// Print the end-effector position (metres, base frame) of a condition's chain or a URDF's.
    Fk(fk::FkArgs),
    /// List every condition: the paper's and the tasks of the robot files (experiments/robots).
    Conditions(conditions::ConditionsArgs),
    /// Train one agent and write its learning curve as CSV.
    Train(train::TrainArgs),
    /// Single-threaded training throughput (environment steps per second) at L = 0 and 0.5.
    Bench(bench::BenchArgs),
    /// Hyperparameter search of the paper (Table 2) for one condition.
    Tune(tune::TuneArgs),
    /// Regenerate docs/figures from the run archive (docs/figures/figures.toml), or check them.
    Figures(figures::FiguresArgs),
    /// Write docs/RESULTS.md, the study's verdict, from the run archive, or check it.
    Docs(docs::DocsArgs),
    /// What changing one thing moves against Table 3: two grids' comparisons, cell by cell.
    Moves(moves::MovesArgs),
    /// Write the task family's pre-registered prediction (experiments/tasks/predictions.toml)
    /// from the archived complexity runs, or check it and its place in git history.
    Predict(predict::PredictArgs),
    /// The archive tier of the tests: every check that regenerates documents, figures and
    /// tables from the paper-scale run archive (`cargo test --workspace` is the other tier).
    Check(check::CheckArgs),
    /// Rerun the CI regression spec (tests/regression.toml) and rewrite tests/golden/regression.csv.
    Bless,
}

/// A reader that stops reading (`cargo xtask reproduce table3 --status | head`) ends the command
/// quietly, as it ends any Unix tool, instead of with a "failed printing to stdout" panic: Rust
/// programs ignore SIGPIPE unless told otherwise.
#[cfg(unix)]
fn end_quietly_on_closed_pipe() {
    // SAFETY: runs first in `main`, before any other thread exists, and only restores the
    // default disposition of one signal.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// Registers the tasks of the project's robot files (`experiments/robots/`) and of every
/// `--robots` folder, so that every command finds them by name.
fn register_robots(extra: &[std::path::PathBuf]) -> anyhow::Result<()> {
    feedfreq_kinematics::robot::register_dir(&paths::root().join("experiments/robots"))?;
    for dir in extra {
        let dir = &paths::resolve(dir);
        if !dir.is_dir() {
            anyhow::bail!("--robots {}: not a folder", dir.display());
        }
        feedfreq_kinematics::robot::register_dir(dir)?;
    }
    Ok(())
}

fn main() -> ExitCode {
    #[cfg(unix)]
    end_quietly_on_closed_pipe();
    let cli = Cli::parse();
    if let Err(e) = paths::init(cli.root.as_deref()) {
        eprintln!("error: {e:#}");
        return ExitCode::FAILURE;
    }
    if let Some(bytes) = cli.max_robot_file_bytes {
        feedfreq_kinematics::urdf::screen::set_max_file_bytes(bytes);
    }
    if let Err(e) = register_robots(&cli.robots) {
        eprintln!("error: {e:#}");
        return ExitCode::FAILURE;
    }
    let result = match cli.command {
        Command::Conditions(args) => conditions::run(&args),
        Command::Reproduce(args) => reproduce::run(&args),
        Command::Archive(args) => archive::run(&args),
        Command::Fk(args) => fk::run(&args),
        Command::Train(args) => train::run(&args),
        Command::Bench(args) => bench::run(&args),
        Command::Bless => bless::run(),
        Command::Check(args) => check::run(&args),
        Command::Figures(args) => figures::run(&args),
        Command::Docs(args) => docs::run(&args),
        Command::Tune(args) => tune::run(&args),
        Command::Moves(args) => moves::run(&args),
        Command::Predict(args) => predict::run(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
