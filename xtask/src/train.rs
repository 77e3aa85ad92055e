//! `cargo xtask train`: one agent, one condition, one L, with a progress bar and a CSV of the
//! learning curve (with the run's cumulative learned steps and actor updates, the figures the
//! fidelity comparison with the descendant code reads).

use crate::{paths, progress};
use anyhow::{Context, Result};
use feedfreq_cacla::{EpochMetrics, Event, RunConfig, WorkCounts, train};
use feedfreq_kinematics::{Condition, Datasets};
use feedfreq_teacher::Schedule;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct TrainArgs {
    /// Condition name (`cargo xtask conditions` lists them).
    #[arg(long)]
    condition: String,
    /// Ask likelihood L in [0, 1).
    #[arg(long, default_value_t = 0.0)]
    ask_likelihood: f64,
    /// Agent seed (networks, exploration noise, teacher draws).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Seed of the training/validation/test sets (shared by all agents of a study).
    #[arg(long, default_value_t = 0)]
    dataset_seed: u64,
    #[arg(long, default_value_t = 10)]
    epochs: u32,
    /// Also evaluate on the validation set each epoch.
    #[arg(long)]
    validation: bool,
    /// Hyperparameter file (default: `experiments/hyperparams/<condition>.toml`).
    #[arg(long)]
    hyperparams: Option<PathBuf>,
    /// CSV output (default: `results/train/<condition>-L<L>-seed<seed>.csv`).
    #[arg(long)]
    out: Option<PathBuf>,
}

/// A CSV row: the epoch's metrics, then its wall time and the work done so far.
struct CsvRow {
    metrics: EpochMetrics,
    wall_seconds: f64,
    work: WorkCounts,
}

/// The learning curve as CSV: the metrics' columns (serde order), then `wall_seconds`,
/// `learned_steps` and `actor_updates` (cumulative).
fn curve_csv(rows: &[CsvRow]) -> Result<String> {
    let mut writer = csv::Writer::from_writer(Vec::new());
    for row in rows {
        writer.serialize(&row.metrics)?;
    }
    let text = String::from_utf8(writer.into_inner()?)?;
    let mut out = String::new();
    for (i, line) in text.lines().enumerate() {
        let extra = match i {
            0 => "wall_seconds,learned_steps,actor_updates".to_owned(),
            _ => {
                let row = &rows[i - 1];
                format!(
                    "{},{},{}",
                    row.wall_seconds, row.work.learned, row.work.actor_updates
                )
            }
        };
        out.push_str(&format!("{line},{extra}\n"));
    }
    Ok(out)
}

/// `--out`, checked before anything is trained: not a folder, and a file can be created in its
/// folder (made if missing), so that a run is never trained only to fail when written.
fn check_out(out: &std::path::Path) -> Result<()> {
    if out.is_dir() {
        anyhow::bail!(
            "--out {}: is a folder; allowed is the path of the CSV file to write",
            out.display()
        );
    }
    let dir = match out.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => std::path::Path::new("."),
    };
    std::fs::create_dir_all(dir)
        .with_context(|| format!("--out {}: creating {}", out.display(), dir.display()))?;
    let probe = dir.join(format!(".feedfreq-train-probe.{}", std::process::id()));
    std::fs::File::create(&probe)
        .with_context(|| format!("--out {}: cannot write in {}", out.display(), dir.display()))?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

pub fn run(args: &TrainArgs) -> Result<()> {
    let condition = Condition::by_name(&args.condition)?;
    let max = feedfreq_bench_harness::spec::MAX_EPOCHS;
    if !(1..=max).contains(&args.epochs) {
        anyhow::bail!("--epochs {}: allowed are 1 to {max}", args.epochs);
    }
    let schedule = Schedule::constant(args.ask_likelihood).context("--ask-likelihood")?;
    let hyperparams = paths::load_hyperparams(condition.name(), args.hyperparams.as_deref())?;
    let out = paths::or_root(
        args.out.as_deref(),
        &format!(
            "results/train/{}-L{}-seed{}.csv",
            condition.name(),
            args.ask_likelihood,
            args.seed
        ),
    );
    check_out(&out)?;
    eprintln!(
        "training {} at L = {}, seed {}, {} epochs ({})",
        condition.name(),
        args.ask_likelihood,
        args.seed,
        args.epochs,
        hyperparams.provenance
    );
    let data = Datasets::generate(&condition, args.dataset_seed);
    let episodes = u64::from(args.epochs) * data.train.len() as u64;
    let bar = progress::bar(
        episodes,
        "{elapsed_precise} [{bar:40}] {pos}/{len} episodes, {msg} (eta {eta})",
    );
    let config = RunConfig {
        condition,
        hyperparams,
        schedule,
        seed: args.seed,
        epochs: args.epochs,
        validation: args.validation,
        learn: true,
        steps_max_counts: feedfreq_teacher::StepCount::Executed,
        teacher: feedfreq_teacher::Imperfection::default(),
        actor_budget: feedfreq_cacla::ActorBudget::Unlimited,
        capacity: false,
    };
    let mut steps = 0u64;
    let mut rows = Vec::new();
    let started = std::time::Instant::now();
    let curve = train(config, &data, &mut |event| match event {
        Event::Episode { steps: s } => {
            steps += u64::from(s);
            bar.inc(1);
            if bar.position().is_multiple_of(64) {
                let rate = steps as f64 / started.elapsed().as_secs_f64().max(1e-9);
                bar.set_message(format!("{rate:.0} steps/s"));
            }
        }
        Event::Epoch {
            metrics: m,
            wall_seconds,
            work,
        } => {
            progress::line(
                &bar,
                format!(
                    "epoch {:>3}  steps {:>9}  failure rate {:.4}  positioning error {:.3}  undone {:.3}",
                    m.epoch,
                    m.cumulative_steps,
                    m.failure_rate,
                    m.positioning_error,
                    m.undone_fraction
                ),
            );
            rows.push(CsvRow {
                metrics: m.clone(),
                wall_seconds,
                work,
            });
        }
    });
    bar.finish_and_clear();
    curve?;
    std::fs::write(&out, curve_csv(&rows)?)
        .with_context(|| format!("writing {}", out.display()))?;
    eprintln!("wrote {}", out.display());
    Ok(())
}
