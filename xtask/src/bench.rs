//! `cargo xtask bench`: single-threaded training throughput in environment steps per second,
//! at L = 0 and then L = 0.5 (the figure performance work is judged by), with the step's counted
//! floating-point work against the core's measured peak.

use crate::paths;
use anyhow::Result;
use feedfreq_cacla::{Run, RunConfig};
use feedfreq_kinematics::{Condition, Datasets};
use feedfreq_nn::peak::peak_fma_flops;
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
    let (isa, peak) = peak_fma_flops(2_000_000, 5);
    eprintln!(
        "peak f32 FMA throughput of one core ({isa:?}): {:.1} GFLOP/s",
        peak / 1e9
    );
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
        let work = run.work();
        let (actor, critic) = (run.agent().actor().shape(), run.agent().critic().shape());
        let flops = work.steps as f64 * actor.forward_flops() as f64
            + work.learned as f64 * critic.train_step_flops() as f64
            + work.bootstrapped as f64 * critic.forward_flops() as f64
            + work.actor_updates as f64 * actor.train_step_flops() as f64;
        let per_step = flops / work.steps as f64;
        let limit = peak / per_step;
        let rate = steps as f64 / secs;
        eprintln!(
            "{} L = {l}: {steps} steps in {secs:.3} s; {:.2} actor updates and {:.0} FLOPs per step; \
             {:.2} GFLOP/s; FLOP-bound limit {:.0} steps/s; {:.1} % of it",
            condition.name(),
            work.actor_updates as f64 / work.steps as f64,
            per_step,
            rate * per_step / 1e9,
            limit,
            100.0 * rate / limit
        );
        println!("steps_per_s: {rate:.0}");
    }
    Ok(())
}
