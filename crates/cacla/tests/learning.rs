//! The learner learns, with and without the teacher, and is deterministic.

use feedfreq_cacla::{Hyperparams, Run, RunConfig, train};
use feedfreq_kinematics::{Condition, Datasets, Split};
use feedfreq_teacher::Schedule;

fn nao4_set() -> Hyperparams {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../experiments/hyperparams/nao4.toml"
    );
    Hyperparams::load(std::path::Path::new(path)).unwrap()
}

fn config(l: f64, seed: u64, epochs: u32) -> RunConfig {
    RunConfig {
        condition: Condition::nao2(),
        hyperparams: nao4_set(),
        schedule: Schedule::constant(l).unwrap(),
        seed,
        epochs,
        validation: false,
        learn: true,
        steps_max_counts: feedfreq_teacher::StepCount::Executed,
        teacher: feedfreq_teacher::Imperfection::default(),
        actor_budget: feedfreq_cacla::ActorBudget::Unlimited,
        capacity: false,
    }
}

/// NAO 2 DoF with the default hyperparameters: after 5 epochs every seed's test failure rate is
/// well below its untrained one (measured: untrained 0.80-0.93, after 5 epochs 0.20-0.31, L = 0 and 0.99 alike).
#[test]
fn nao2_agents_improve_with_and_without_the_teacher() {
    let data = Datasets::generate(&Condition::nao2(), 0);
    for l in [0.0, 0.99] {
        for seed in 1..=3 {
            let mut run = Run::new(config(l, seed, 5), &data).unwrap();
            let untrained = run.evaluate(Split::Test).unwrap().failure_rate;
            let mut last = None;
            for _ in 0..5 {
                last = Some(run.train_epoch(&mut |_| {}).unwrap());
            }
            let last = last.unwrap();
            assert!(untrained > 0.7, "L={l} seed {seed}: untrained {untrained}");
            assert!(
                last.failure_rate < 0.6 * untrained,
                "L={l} seed {seed}: {untrained} -> {}",
                last.failure_rate
            );
            if l > 0.9 {
                assert!(last.undone_fraction > 0.0 && last.mistakes > 0);
            } else {
                assert_eq!((last.consultations, last.mistakes), (0, 0));
            }
        }
    }
}

#[test]
fn same_seed_same_curve() {
    let data = Datasets::generate(&Condition::nao2(), 0);
    let a = train(config(0.5, 4, 2), &data, &mut |_| {}).unwrap();
    let b = train(config(0.5, 4, 2), &data, &mut |_| {}).unwrap();
    assert_eq!(a, b);
    let c = train(config(0.5, 5, 2), &data, &mut |_| {}).unwrap();
    assert_ne!(a, c);
}

#[test]
fn different_l_same_initial_networks() {
    let data = Datasets::generate(&Condition::nao2(), 0);
    let runs: Vec<Run> = [0.0, 0.5, 0.99]
        .iter()
        .map(|&l| Run::new(config(l, 9, 1), &data).unwrap())
        .collect();
    for r in &runs[1..] {
        assert_eq!(r.agent().actor().params(), runs[0].agent().actor().params());
        assert_eq!(
            r.agent().critic().params(),
            runs[0].agent().critic().params()
        );
    }
}
