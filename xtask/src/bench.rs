//! `cargo xtask bench`: single-threaded training throughput in environment steps per second,
//! at L = 0 and then L = 0.5 (the figure performance work is judged by).

use crate::paths;
use anyhow::Result;
use feedfreq_cacla::{Run, RunConfig};
use feedfreq_kinematics::{Condition, Datasets};
use feedfreq_teacher::Schedule;
use std::time::Instant;

#[derive(clap::Args, Debug)]
pub struct BenchArgs {
    #[arg(long, default_value = "kuka7")]
    condition: String,
    /// Training steps timed per L.
    #[arg(long, default_value_t = 200_000)]
    steps: u64,
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

pub fn run(args: &BenchArgs) -> Result<()> {
    let condition = Condition::by_name(&args.condition)?;
    let hyperparams = paths::load_hyperparams(condition.name(), None)?;
    let data = Datasets::generate(&condition, 0);
    for l in [0.0, 0.5] {
        let config = RunConfig {
            condition: condition.clone(),
            hyperparams: hyperparams.clone(),
            schedule: Schedule::constant(l)?,
            seed: args.seed,
            epochs: 1,
            validation: false,
            learn: true,
        };
        let mut run = Run::new(config, &data)?;
        let start = Instant::now();
        let steps = run.train_steps(args.steps)?;
        let secs = start.elapsed().as_secs_f64();
        eprintln!("{} L = {l}: {steps} steps in {secs:.3} s", condition.name());
        println!("steps_per_s: {:.0}", steps as f64 / secs);
    }
    Ok(())
}
