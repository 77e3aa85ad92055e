//! The critic's update against PyTorch: `tests/data/critic_pytorch.py` runs eight transitions
//! through a 4-6-5-1 softplus critic with `torch.optim.Adam` on `MSELoss(V(s), y)`, once with
//! V(s') detached (semi) and once not (residual, as the descendant code computes it). Our
//! [`CaclaVar::learn`] from the same initial weights must follow both trajectories. The bits
//! may differ (PyTorch sums its dot products in another order), so parameters are compared to
//! 2e-6 (measured: semi within 3e-8, δ within 8e-8);
//! the two rules part by far more than that (0.09 in a parameter, 0.025 in δ), which the test
//! also checks.

use feedfreq_cacla::{CaclaVar, CriticGradient, Hyperparams, NetworkSpec};
use feedfreq_nn::Activation;
use rand_chacha::ChaCha8Rng;
use rand_core::SeedableRng;
use serde::Deserialize;

#[derive(Deserialize)]
struct Step {
    state: Vec<f32>,
    next_state: Vec<f32>,
    reward: f32,
    terminal: bool,
}

#[derive(Deserialize)]
struct Trajectory {
    params_after_each_step: Vec<Vec<f32>>,
    td_errors: Vec<f64>,
}

#[derive(Deserialize)]
struct Reference {
    gamma: f64,
    learning_rate: f64,
    hidden: Vec<usize>,
    initial_params: Vec<f32>,
    steps: Vec<Step>,
    semi: Trajectory,
    residual: Trajectory,
}

fn reference() -> Reference {
    let text = include_str!("data/critic_pytorch.json");
    serde_json::from_str(text).unwrap()
}

fn agent(r: &Reference, critic_gradient: CriticGradient) -> CaclaVar {
    let hp = Hyperparams {
        provenance: String::new(),
        actor_learning_rate: 1e-3,
        critic_learning_rate: r.learning_rate,
        exploration_rate: 0.3,
        discount: r.gamma,
        zeta: 0.1,
        initial_variance: 1.0,
        critic_gradient,
        actor: NetworkSpec {
            hidden: vec![3],
            activation: Activation::Relu,
        },
        critic: NetworkSpec {
            hidden: r.hidden.clone(),
            activation: Activation::Softplus,
        },
    };
    let (mut a, mut c) = (ChaCha8Rng::seed_from_u64(1), ChaCha8Rng::seed_from_u64(2));
    let mut agent = CaclaVar::new(&hp, 4, 2, &mut a, &mut c).unwrap();
    let (_, critic) = agent.networks_mut();
    critic.params_mut().copy_from_slice(&r.initial_params);
    agent
}

/// Largest differences from PyTorch along the trajectory: (parameters, TD errors).
fn follow(r: &Reference, gradient: CriticGradient, want: &Trajectory) -> (f32, f64) {
    let mut agent = agent(r, gradient);
    let (mut worst, mut worst_delta) = (0.0f32, 0.0f64);
    for (k, step) in r.steps.iter().enumerate() {
        let u = agent
            .learn(
                &step.state,
                &[0.0, 0.0],
                step.reward,
                &step.next_state,
                step.terminal,
                u64::MAX,
            )
            .unwrap();
        worst_delta = worst_delta.max((f64::from(u.td_error) - want.td_errors[k]).abs());
        let ours = agent.critic().params();
        for (a, b) in ours.iter().zip(&want.params_after_each_step[k]) {
            worst = worst.max((a - b).abs());
        }
    }
    (worst, worst_delta)
}

#[test]
fn both_critic_gradients_follow_pytorch() {
    let r = reference();
    assert_eq!(r.steps.iter().filter(|s| s.terminal).count(), 1);
    for (gradient, want) in [
        (CriticGradient::Semi, &r.semi),
        (CriticGradient::Residual, &r.residual),
    ] {
        let (params, deltas) = follow(&r, gradient, want);
        assert!(
            params < 2e-6 && deltas < 1e-6,
            "{gradient:?}: {params}, {deltas}"
        );
    }
    // The comparison can tell the rules apart: each rule misses the other's trajectory.
    for (gradient, other) in [
        (CriticGradient::Semi, &r.residual),
        (CriticGradient::Residual, &r.semi),
    ] {
        let (params, deltas) = follow(&r, gradient, other);
        assert!(
            params > 1e-4 && deltas > 1e-4,
            "{gradient:?}: {params}, {deltas}"
        );
    }
}
