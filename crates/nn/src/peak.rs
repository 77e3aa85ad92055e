//! The core's measured peak f32 throughput: independent chains of fused multiply-adds on the
//! widest vector unit the CPU reports at run time. The throughput targets of
//! `docs/PERFORMANCE.md` are stated against this figure.

use crate::simd::{Isa, widest};
use std::time::Instant;

/// Independent accumulators: enough to cover FMA latency × issue ports on current cores.
const CHAINS: usize = 16;

/// Peak FLOP/s of one core (an FMA counts 2), best of `repeats` timings of `iterations`
/// iterations of `CHAINS` (16) independent vector FMAs, and the vector unit used.
pub fn peak_fma_flops(iterations: u64, repeats: u32) -> (Isa, f64) {
    let isa = widest();
    let mut best = 0.0f64;
    for _ in 0..repeats {
        let start = Instant::now();
        let (flops, sink) = run(isa, iterations);
        let secs = start.elapsed().as_secs_f64();
        std::hint::black_box(sink);
        best = best.max(flops as f64 / secs);
    }
    (isa, best)
}

fn run(isa: Isa, iterations: u64) -> (u64, f32) {
    #[cfg(target_arch = "x86_64")]
    match isa {
        // SAFETY: `widest()` reports these units only when the CPU has them.
        Isa::Avx512 => return unsafe { avx512(iterations) },
        // SAFETY: as above.
        Isa::Avx2 => return unsafe { avx2(iterations) },
        Isa::Scalar => {}
    }
    scalar(iterations)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn avx512(iterations: u64) -> (u64, f32) {
    use std::arch::x86_64::*;
    let a = _mm512_set1_ps(0.999_999);
    let b = _mm512_set1_ps(1e-7);
    let mut acc = [_mm512_set1_ps(1.0); CHAINS];
    for _ in 0..iterations {
        for x in &mut acc {
            *x = _mm512_fmadd_ps(*x, a, b);
        }
    }
    let mut sum = _mm512_setzero_ps();
    for x in acc {
        sum = _mm512_add_ps(sum, x);
    }
    (
        iterations * (CHAINS * 16 * 2) as u64,
        _mm512_reduce_add_ps(sum),
    )
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn avx2(iterations: u64) -> (u64, f32) {
    use std::arch::x86_64::*;
    let a = _mm256_set1_ps(0.999_999);
    let b = _mm256_set1_ps(1e-7);
    let mut acc = [_mm256_set1_ps(1.0); CHAINS];
    for _ in 0..iterations {
        for x in &mut acc {
            *x = _mm256_fmadd_ps(*x, a, b);
        }
    }
    let mut out = [0.0f32; 8];
    let mut sum = _mm256_setzero_ps();
    for x in acc {
        sum = _mm256_add_ps(sum, x);
    }
    // SAFETY: `out` holds 8 floats.
    unsafe { _mm256_storeu_ps(out.as_mut_ptr(), sum) };
    (iterations * (CHAINS * 8 * 2) as u64, out.iter().sum())
}

/// Without FMA units: independent multiply-then-add chains (2 FLOPs each).
fn scalar(iterations: u64) -> (u64, f32) {
    let mut acc = [1.0f32; CHAINS];
    for _ in 0..iterations {
        for x in &mut acc {
            *x = std::hint::black_box(*x) * 0.999_999 + 1e-7;
        }
    }
    (iterations * (CHAINS * 2) as u64, acc.iter().sum())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simd::available;

    /// `n` copies of `v` added one after another from 0, as the kernels' reductions add them.
    fn sequential_sum(v: f32, n: usize) -> f32 {
        (0..n).fold(0.0f32, |s, _| s + v)
    }

    #[test]
    fn every_version_does_the_work_it_counts() {
        let iterations = 1_000;
        for isa in available() {
            let (flops, sink) = run(isa, iterations);
            let lanes = match isa {
                Isa::Scalar => 1,
                Isa::Avx2 => 8,
                Isa::Avx512 => 16,
            };
            assert_eq!(flops, iterations * (CHAINS * lanes * 2) as u64, "{isa:?}");
            // Each lane of each chain runs x <- x*a + b from 1: fused on the vector units,
            // a multiply then an add in the scalar loop.
            let mut x = 1.0f32;
            for _ in 0..iterations {
                x = if isa == Isa::Scalar {
                    x * 0.999_999 + 1e-7
                } else {
                    x.mul_add(0.999_999, 1e-7)
                };
            }
            let per_lane = sequential_sum(x, CHAINS);
            let want: Vec<f32> = match isa {
                Isa::Scalar => vec![per_lane],
                Isa::Avx2 => vec![sequential_sum(per_lane, 8)],
                // The horizontal add's order is the intrinsic's: pairwise or in sequence.
                Isa::Avx512 => vec![per_lane * 16.0, sequential_sum(per_lane, 16)],
            };
            assert!(want.contains(&sink), "{isa:?}: {sink} not in {want:?}");
        }
    }
}
