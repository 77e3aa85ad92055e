//! Time per forward pass and per training step (forward + MSE backward + Adam + zero_grad) at
//! batch size 1, for the paper's actor and critic shapes and the largest shape of the search
//! space, with both product kernels. FLOPs per call are printed so GFLOP/s can be read off
//! (multiply-add = 2 FLOPs); `docs/PERFORMANCE.md` records the figures.

use criterion::{Criterion, criterion_group, criterion_main};
use feedfreq_nn::{Activation, Adam, FlushSubnormals, Kernel, Mlp, MlpShape};
use rand_chacha::ChaCha8Rng;
use rand_core::SeedableRng;
use std::hint::black_box;

fn shapes() -> Vec<(&'static str, MlpShape)> {
    use Activation::*;
    vec![
        ("nao4-actor", MlpShape::new(7, &[60, 75], 4, Relu)),
        ("nao4-critic", MlpShape::new(7, &[30], 1, Softplus)),
        ("kuka7-actor", MlpShape::new(10, &[100, 95, 30], 7, Relu)),
        ("kuka7-critic", MlpShape::new(10, &[60], 1, Softplus)),
        (
            "largest-3x100",
            MlpShape::new(10, &[100, 100, 100], 7, Relu),
        ),
    ]
}

fn bench(c: &mut Criterion) {
    // As the learner runs (see `feedfreq_nn::subnormal`); FEEDFREQ_KEEP_SUBNORMALS=1 measures
    // without it.
    let _flush = std::env::var_os("FEEDFREQ_KEEP_SUBNORMALS")
        .is_none()
        .then(FlushSubnormals::new);
    for (name, shape) in shapes() {
        eprintln!(
            "{name}: {shape}, {} params, forward {} FLOPs, step {} FLOPs",
            shape.num_params(),
            shape.forward_flops(),
            shape.train_step_flops()
        );
        for kernel in [Kernel::Columns, Kernel::Faer] {
            let mut rng = ChaCha8Rng::seed_from_u64(1);
            let mut mlp = Mlp::new(shape.clone(), &mut rng).unwrap();
            mlp.set_kernel(kernel);
            let mut adam = Adam::for_mlp(1e-4, &mlp);
            // A rotating set of samples: training on one fixed sample drives the gradients, and
            // then Adam's moments, into subnormal floats, which is not what a learner sees.
            let samples: Vec<(Vec<f32>, Vec<f32>)> = (0..64)
                .map(|k| {
                    let x = (0..shape.inputs)
                        .map(|i| ((i * 7 + k * 13) as f32 * 0.37).sin())
                        .collect();
                    let t = (0..shape.outputs)
                        .map(|i| ((i * 5 + k * 3) as f32 * 0.11).cos())
                        .collect();
                    (x, t)
                })
                .collect();
            let mut k = 0;
            let x = samples[0].0.clone();
            c.bench_function(&format!("{name}/{kernel:?}/forward"), |b| {
                b.iter(|| black_box(mlp.forward(black_box(&x))[0]))
            });
            c.bench_function(&format!("{name}/{kernel:?}/train-step"), |b| {
                b.iter(|| {
                    let (x, t) = &samples[k % samples.len()];
                    k += 1;
                    mlp.zero_grad();
                    mlp.forward(black_box(x));
                    mlp.backward_mse(black_box(t));
                    adam.step(&mut mlp);
                })
            });
        }
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).warm_up_time(std::time::Duration::from_millis(300)).measurement_time(std::time::Duration::from_secs(1));
    targets = bench
}
criterion_main!(benches);
