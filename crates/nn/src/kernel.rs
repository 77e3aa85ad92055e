//! The three products of a dense layer at batch size 1, on column-major weights `W` (n_out × n_in):
//!
//! * forward  `y = W x + b`
//! * backward `dx = Wᵀ dy`
//! * gradient `dW += dy xᵀ`, `db += dy`
//!
//! Two implementations with identical contracts: `Kernel::Faer` (cargo feature `faer`) calls
//! `faer::linalg::matmul::matmul` (sequential), [`Kernel::Columns`] is a plain loop over
//! contiguous columns, compiled for SSE2, AVX2 and AVX-512 and chosen at run time
//! ([`crate::simd`]); its versions give bit-identical results, so a run is reproducible on any
//! x86-64 machine. Networks default to `Columns`, the faster at these sizes
//! (`docs/PERFORMANCE.md`); the two kernels agree to rounding (tested). All buffers are
//! preallocated by the caller; nothing here allocates.

use crate::simd::multiversion;
#[cfg(feature = "faer")]
use faer::linalg::matmul::matmul;
#[cfg(feature = "faer")]
use faer::{Accum, ColMut, ColRef, MatMut, MatRef, Par};
use serde::{Deserialize, Serialize};

/// Which implementation of the layer products a network uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Kernel {
    /// faer's matmul, `Par::Seq` (cargo feature `faer`).
    #[cfg(feature = "faer")]
    Faer,
    /// Runtime-dispatched column loops (the default).
    #[default]
    Columns,
}

/// Number of independent accumulators of [`dot`]: enough for the compiler to keep a vector
/// register of partial sums.
const LANES: usize = 8;

/// `y = W x + b`. `w.len() == y.len() * x.len()`, column-major.
#[inline]
pub fn forward(kernel: Kernel, w: &[f32], b: &[f32], x: &[f32], y: &mut [f32]) {
    let (n_out, n_in) = (y.len(), x.len());
    debug_assert_eq!(w.len(), n_out * n_in);
    y.copy_from_slice(b);
    match kernel {
        #[cfg(feature = "faer")]
        Kernel::Faer => matmul(
            ColMut::from_slice_mut(y),
            Accum::Add,
            MatRef::from_column_major_slice(w, n_out, n_in),
            ColRef::from_slice(x),
            1.0,
            Par::Seq,
        ),
        Kernel::Columns => forward_columns(w, x, y),
    }
}

multiversion! {
    /// `y += W x`, adding the columns of `W` in order. Four columns are added per pass over
    /// `y` so that `y` stays in registers; each `y_i` still receives its terms one by one in
    /// column order, so the result is the same bits as a column-at-a-time loop.
    fn forward_columns(w: &[f32], x: &[f32], y: &mut [f32]) {
        let n_out = y.len();
        let mut cols = w.chunks_exact(4 * n_out);
        let mut xs = x.chunks_exact(4);
        for (block, xb) in (&mut cols).zip(&mut xs) {
            let (c0, rest) = block.split_at(n_out);
            let (c1, rest) = rest.split_at(n_out);
            let (c2, c3) = rest.split_at(n_out);
            let x4 = [xb[0], xb[1], xb[2], xb[3]];
            // Rows in blocks of 16, 8, 4 and 1: whole vectors down to the last few rows (layer
            // widths such as 95, 30 and 7 would otherwise leave long scalar tails).
            let mut i = 0;
            while i + 16 <= n_out {
                add_four_columns::<16>(y, [c0, c1, c2, c3], x4, i);
                i += 16;
            }
            if i + 8 <= n_out {
                add_four_columns::<8>(y, [c0, c1, c2, c3], x4, i);
                i += 8;
            }
            if i + 4 <= n_out {
                add_four_columns::<4>(y, [c0, c1, c2, c3], x4, i);
                i += 4;
            }
            while i < n_out {
                add_four_columns::<1>(y, [c0, c1, c2, c3], x4, i);
                i += 1;
            }
        }
        for (col, &xj) in cols.remainder().chunks_exact(n_out).zip(xs.remainder()) {
            for (yi, &wij) in y.iter_mut().zip(col) {
                *yi += wij * xj;
            }
        }
    }
}

/// `y[i..i + W] += c0 x0 + c1 x1 + c2 x2 + c3 x3`, each row's terms added in that order.
#[inline(always)]
fn add_four_columns<const W: usize>(y: &mut [f32], c: [&[f32]; 4], x: [f32; 4], i: usize) {
    let y: &mut [f32; W] = (&mut y[i..i + W]).try_into().expect("W rows");
    let col = |k: usize| -> &[f32; W] { c[k][i..i + W].try_into().expect("W rows") };
    let (a, b, cc, d) = (col(0), col(1), col(2), col(3));
    for r in 0..W {
        y[r] = y[r] + a[r] * x[0] + b[r] * x[1] + cc[r] * x[2] + d[r] * x[3];
    }
}

/// `dx = Wᵀ dy`.
#[inline]
pub fn backward(kernel: Kernel, w: &[f32], dy: &[f32], dx: &mut [f32]) {
    let (n_out, n_in) = (dy.len(), dx.len());
    debug_assert_eq!(w.len(), n_out * n_in);
    match kernel {
        #[cfg(feature = "faer")]
        Kernel::Faer => matmul(
            ColMut::from_slice_mut(dx),
            Accum::Replace,
            MatRef::from_column_major_slice(w, n_out, n_in).transpose(),
            ColRef::from_slice(dy),
            1.0,
            Par::Seq,
        ),
        Kernel::Columns => backward_columns(w, dy, dx),
    }
}

multiversion! {
    /// `dx_j = W[:, j] · dy`.
    fn backward_columns(w: &[f32], dy: &[f32], dx: &mut [f32]) {
        for (dxj, col) in dx.iter_mut().zip(w.chunks_exact(dy.len())) {
            *dxj = dot(col, dy);
        }
    }
}

/// `dW += dy xᵀ` and `db += dy`.
#[inline]
pub fn accumulate_gradient(kernel: Kernel, dw: &mut [f32], db: &mut [f32], dy: &[f32], x: &[f32]) {
    let (n_out, n_in) = (dy.len(), x.len());
    debug_assert_eq!(dw.len(), n_out * n_in);
    for (g, &d) in db.iter_mut().zip(dy) {
        *g += d;
    }
    match kernel {
        #[cfg(feature = "faer")]
        Kernel::Faer => matmul(
            MatMut::from_column_major_slice_mut(dw, n_out, n_in),
            Accum::Add,
            ColRef::from_slice(dy),
            ColRef::from_slice(x).transpose(),
            1.0,
            Par::Seq,
        ),
        Kernel::Columns => gradient_columns(dw, dy, x),
    }
}

/// `dW = 0 + dy xᵀ` and `db = 0 + dy`: what [`accumulate_gradient`] leaves in a zeroed buffer,
/// bit for bit (`0 +` turns a −0 product into +0 as the accumulation does), without reading it.
#[inline]
pub fn store_gradient(dw: &mut [f32], db: &mut [f32], dy: &[f32], x: &[f32]) {
    debug_assert_eq!(dw.len(), dy.len() * x.len());
    for (g, &d) in db.iter_mut().zip(dy) {
        *g = 0.0 + d;
    }
    store_gradient_columns(dw, dy, x);
}

multiversion! {
    /// `dW[:, j] = 0 + x_j dy`.
    fn store_gradient_columns(dw: &mut [f32], dy: &[f32], x: &[f32]) {
        for (col, &xj) in dw.chunks_exact_mut(dy.len()).zip(x) {
            for (g, &d) in col.iter_mut().zip(dy) {
                *g = 0.0 + d * xj;
            }
        }
    }
}

multiversion! {
    /// `dW[:, j] += x_j dy`.
    fn gradient_columns(dw: &mut [f32], dy: &[f32], x: &[f32]) {
        for (col, &xj) in dw.chunks_exact_mut(dy.len()).zip(x) {
            for (g, &d) in col.iter_mut().zip(dy) {
                *g += d * xj;
            }
        }
    }
}

/// Dot product with [`LANES`] partial sums (a fixed order, so results are reproducible).
#[inline(always)]
fn dot(a: &[f32], b: &[f32]) -> f32 {
    let mut acc = [0.0f32; LANES];
    let (ca, cb) = (a.chunks_exact(LANES), b.chunks_exact(LANES));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (xa, xb) in ca.zip(cb) {
        for k in 0..LANES {
            acc[k] += xa[k] * xb[k];
        }
    }
    let mut tail = 0.0;
    for (x, y) in ra.iter().zip(rb) {
        tail += x * y;
    }
    acc.iter().sum::<f32>() + tail
}

// The one test here compares the two kernels; the column kernels' SIMD versions are compared in
// `crate::simd`, and the whole network against finite differences in `crate::mlp`.
#[cfg(all(test, feature = "faer"))]
mod tests {
    use super::*;

    fn data(n: usize, seed: u32) -> Vec<f32> {
        (0..n)
            .map(|i| {
                ((i as u32).wrapping_mul(2_654_435_761).wrapping_add(seed) % 1000) as f32 / 500.0
                    - 1.0
            })
            .collect()
    }

    #[test]
    fn faer_and_column_kernels_agree() {
        for (n_out, n_in) in [
            (1, 1),
            (7, 10),
            (60, 7),
            (95, 100),
            (1, 60),
            (13, 9),
            (30, 95),
            (7, 30),
        ] {
            let w = data(n_out * n_in, 1);
            let b = data(n_out, 2);
            let x = data(n_in, 3);
            let dy = data(n_out, 4);
            let mut outs = Vec::new();
            for k in [Kernel::Faer, Kernel::Columns] {
                let mut y = vec![0.0; n_out];
                let mut dx = vec![0.0; n_in];
                let mut dw = data(n_out * n_in, 5);
                let mut db = data(n_out, 6);
                forward(k, &w, &b, &x, &mut y);
                backward(k, &w, &dy, &mut dx);
                accumulate_gradient(k, &mut dw, &mut db, &dy, &x);
                outs.push([y, dx, dw, db]);
            }
            for (a, b) in outs[0].iter().zip(&outs[1]) {
                for (p, q) in a.iter().zip(b) {
                    assert!(
                        (p - q).abs() <= 1e-5 * (1.0 + p.abs()),
                        "{n_out}x{n_in}: {p} vs {q}"
                    );
                }
            }
            // Every vector width of the column kernels gives the same bits.
            for isa in crate::simd::available() {
                let mut y = b.clone();
                forward_columns::on(isa, &w, &x, &mut y);
                let mut dx = vec![0.0; n_in];
                backward_columns::on(isa, &w, &dy, &mut dx);
                let mut dw = data(n_out * n_in, 5);
                gradient_columns::on(isa, &mut dw, &dy, &x);
                let bits = |v: &[f32]| v.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&y), bits(&outs[1][0]), "{isa:?} forward");
                assert_eq!(bits(&dx), bits(&outs[1][1]), "{isa:?} backward");
                let mut dw_ref = data(n_out * n_in, 5);
                gradient_columns::on(crate::simd::Isa::Scalar, &mut dw_ref, &dy, &x);
                assert_eq!(bits(&dw), bits(&dw_ref), "{isa:?} gradient");
                // Storing a gradient = accumulating it into zeros, −0 products included.
                let mut x0 = x.clone();
                x0[0] = -0.0;
                let mut stored = data(n_out * n_in, 7);
                store_gradient_columns::on(isa, &mut stored, &dy, &x0);
                let mut accumulated = vec![0.0; n_out * n_in];
                gradient_columns::on(crate::simd::Isa::Scalar, &mut accumulated, &dy, &x0);
                assert_eq!(bits(&stored), bits(&accumulated), "{isa:?} stored gradient");
            }
            // And both against a naive definition of the forward product.
            for i in 0..n_out {
                let want = b[i] + (0..n_in).map(|j| w[j * n_out + i] * x[j]).sum::<f32>();
                assert!((outs[1][0][i] - want).abs() < 1e-4);
            }
        }
    }
}
