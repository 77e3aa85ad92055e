//! The files the Python package's tests compare against (`crates/py/tests/data/`): a Rust-trained
//! actor checkpoint with the test evaluation the Rust protocol gives it, and a trajectory of the
//! taught reaching task (observations, actions, corrections, episode ends) under a fixed seed.
//! Python replays both through the Gymnasium environment and `feedfreq.evaluate` and must get
//! every bit. This test regenerates them and fails if the committed files differ (a change of
//! the task or teacher numerics); `FEEDFREQ_BLESS=1 cargo test -p feedfreq-cacla --test
//! python_goldens` rewrites them.

use feedfreq_cacla::{Hyperparams, Interaction, Run, RunConfig};
use feedfreq_kinematics::{Condition, Datasets, Split};
use feedfreq_nn::Checkpoint;
use feedfreq_rng::{stream, unit};
use feedfreq_teacher::{Imperfection, Schedule, StepCount};
use serde::Serialize;
use std::path::{Path, PathBuf};

fn data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../py/tests/data")
}

/// A small actor (the shipped NAO 2 DoF set with one hidden layer of 16) so that the checkpoint
/// stays a small file.
fn hyperparams() -> Hyperparams {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../experiments/hyperparams/nao2.toml");
    let mut hp = Hyperparams::load(&path).unwrap();
    hp.actor.hidden = vec![16];
    hp.critic.hidden = vec![16];
    hp
}

#[derive(Serialize)]
struct EvaluationGolden {
    condition: &'static str,
    dataset_seed: u64,
    split: &'static str,
    checkpoint: &'static str,
    failure_rate: f64,
    positioning_error: f64,
    mean_episode_length: f64,
}

#[derive(Serialize)]
struct StepGolden {
    action: Vec<f32>,
    observation: Vec<f32>,
    reward: f32,
    terminated: bool,
    truncated: bool,
    corrected: bool,
    consulted: bool,
}

#[derive(Serialize)]
struct TrajectoryGolden {
    condition: &'static str,
    ask_likelihood: f64,
    dataset_seed: u64,
    seed: u64,
    /// Observation after `reset(seed)`, then after each episode's `reset()`, in order.
    resets: Vec<Vec<f32>>,
    steps: Vec<StepGolden>,
}

const CONDITION: &str = "nao2";
const DATASET_SEED: u64 = 0;

fn trained_actor(data: &Datasets) -> (Checkpoint, feedfreq_cacla::Evaluation) {
    let config = RunConfig {
        condition: Condition::by_name(CONDITION).unwrap(),
        hyperparams: hyperparams(),
        schedule: Schedule::constant(0.5).unwrap(),
        seed: 3,
        epochs: 3,
        validation: false,
        learn: true,
        steps_max_counts: StepCount::Executed,
        teacher: Imperfection::default(),
        actor_budget: feedfreq_cacla::ActorBudget::Unlimited,
        capacity: false,
    };
    let mut run = Run::new(config, data).unwrap();
    for _ in 0..3 {
        run.train_epoch(&mut |_| {}).unwrap();
    }
    let evaluation = run.evaluate(Split::Test).unwrap();
    (Checkpoint::new(run.agent().actor(), None), evaluation)
}

/// Greedy actions of the trained actor plus uniform jitter from a seeded stream, so the
/// trajectory mixes reached goals, corrections and (rarely) truncations.
fn trajectory(checkpoint: &Checkpoint, data: &Datasets) -> TrajectoryGolden {
    let (ask_likelihood, seed) = (0.5, 11);
    let cond = Condition::by_name(CONDITION).unwrap();
    let (mut actor, _) = checkpoint.restore().unwrap();
    let mut it = Interaction::new(
        cond,
        Schedule::constant(ask_likelihood).unwrap(),
        Imperfection::default(),
        StepCount::Executed,
        seed,
    );
    let mut jitter = stream(99, 0);
    let mut obs = vec![0.0f32; it.env().state_dim()];
    let (mut resets, mut steps) = (Vec::new(), Vec::new());
    let mut pair = 0;
    let begin = |it: &mut Interaction, pair: usize, obs: &mut Vec<f32>| {
        it.reset(data.train.start(pair), data.train.goal(pair));
        it.state(obs);
        obs.clone()
    };
    resets.push(begin(&mut it, pair, &mut obs));
    while steps.len() < 400 {
        let action: Vec<f32> = actor
            .forward(&obs)
            .iter()
            .map(|&m| (m + 0.6 * (unit(&mut jitter) as f32 - 0.5)).clamp(-1.0, 1.0))
            .collect();
        let s = it.step(&action);
        it.state(&mut obs);
        steps.push(StepGolden {
            action,
            observation: obs.clone(),
            reward: s.reward(),
            terminated: s.reached,
            truncated: s.truncated,
            corrected: s.corrected,
            consulted: s.verdict.is_some(),
        });
        if s.reached || s.truncated {
            pair = (pair + 1) % data.train.len();
            resets.push(begin(&mut it, pair, &mut obs));
        }
    }
    TrajectoryGolden {
        condition: CONDITION,
        ask_likelihood,
        dataset_seed: DATASET_SEED,
        seed,
        resets,
        steps,
    }
}

fn check_or_bless(name: &str, text: String) {
    let path = data_dir().join(name);
    if std::env::var_os("FEEDFREQ_BLESS").is_some() {
        std::fs::create_dir_all(data_dir()).unwrap();
        std::fs::write(&path, &text).unwrap();
        return;
    }
    let committed = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{}: {e} (FEEDFREQ_BLESS=1 writes it)", path.display()));
    assert!(
        committed == text,
        "{} differs from what the Rust side gives now; if the change is intended, rerun with \
         FEEDFREQ_BLESS=1 and say so (it changes what a Python agent faces)",
        path.display()
    );
}

#[test]
fn the_python_goldens_are_what_the_rust_side_gives() {
    let cond = Condition::by_name(CONDITION).unwrap();
    let data = Datasets::generate(&cond, DATASET_SEED);
    let (checkpoint, evaluation) = trained_actor(&data);
    assert!(
        evaluation.failure_rate > 0.0 && evaluation.failure_rate < 1.0,
        "a checkpoint between untrained and perfect tests the protocol: {evaluation:?}"
    );
    let traj = trajectory(&checkpoint, &data);
    let (corrected, reached) = traj.steps.iter().fold((0, 0), |(c, r), s| {
        (c + usize::from(s.corrected), r + usize::from(s.terminated))
    });
    assert!(
        corrected > 10 && reached > 3,
        "{corrected} corrections, {reached} goals"
    );
    let golden = EvaluationGolden {
        condition: CONDITION,
        dataset_seed: DATASET_SEED,
        split: "test",
        checkpoint: "actor-nao2.json",
        failure_rate: evaluation.failure_rate,
        positioning_error: evaluation.positioning_error,
        mean_episode_length: evaluation.mean_episode_length,
    };
    check_or_bless(
        "actor-nao2.json",
        serde_json::to_string(&checkpoint).unwrap() + "\n",
    );
    check_or_bless(
        "evaluation-nao2.json",
        serde_json::to_string_pretty(&golden).unwrap() + "\n",
    );
    check_or_bless(
        "trajectory-nao2.json",
        serde_json::to_string(&traj).unwrap() + "\n",
    );
}
