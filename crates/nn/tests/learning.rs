//! The network can learn: online Adam fits sin(πx) on [-1, 1].

use feedfreq_nn::{Activation, Adam, Mlp, MlpShape};
use rand_chacha::ChaCha8Rng;
use rand_core::{Rng, SeedableRng};

fn fit(activation: Activation, steps: usize) -> f32 {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let mut mlp = Mlp::new(MlpShape::new(1, &[32, 32], 1, activation), &mut rng).unwrap();
    let mut adam = Adam::for_mlp(3e-3, &mlp);
    for _ in 0..steps {
        let x = (rng.next_u32() >> 8) as f32 / (1u32 << 23) as f32 - 1.0;
        mlp.zero_grad();
        mlp.forward(&[x]);
        mlp.backward_mse(&[(std::f32::consts::PI * x).sin()]);
        adam.step(&mut mlp);
    }
    let grid: Vec<f32> = (0..=200).map(|i| i as f32 / 100.0 - 1.0).collect();
    grid.iter()
        .map(|&x| (mlp.forward(&[x])[0] - (std::f32::consts::PI * x).sin()).powi(2))
        .sum::<f32>()
        / grid.len() as f32
}

/// sin(πx) has mean square 0.5 on the grid; an untrained net is far off. After 40,000 online
/// steps every activation brings the mean squared error below 0.002 (0.4 % of the signal;
/// measured: 2e-4 ReLU, 1.7e-4 SELU, 4e-4 Softplus).
#[test]
fn online_adam_fits_a_sine() {
    for act in Activation::ALL {
        let untrained = fit(act, 0);
        let trained = fit(act, 40_000);
        assert!(untrained > 0.1, "{act:?} untrained {untrained}");
        assert!(trained < 0.002, "{act:?}: mse {trained} after 40,000 steps");
    }
}
