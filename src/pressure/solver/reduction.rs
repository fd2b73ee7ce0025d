//! Reductions whose result does not depend on the number of threads: the vector is cut
//! into fixed blocks, each block is summed in order, and the block sums are added in
//! block order.

use rayon::prelude::*;

/// Entries per block of a reduction; fixed, so that the rounding is the same for any
/// number of threads.
pub(crate) const BLOCK: usize = 4096;

/// Vectors shorter than this are reduced and updated on one thread (two blocks: below
/// that, spawning tasks costs more than the work).
pub(crate) const PARALLEL: usize = 2 * BLOCK;

/// Σ f(k) over k in 0..n, in fixed blocks; bit-identical for any thread count.
pub(crate) fn block_sum(n: usize, f: impl Fn(usize) -> f64 + Sync) -> f64 {
    let block = |b: usize| {
        let mut s = 0.0;
        for k in b * BLOCK..((b + 1) * BLOCK).min(n) {
            s += f(k);
        }
        s
    };
    let blocks = n.div_ceil(BLOCK);
    if n < PARALLEL {
        (0..blocks).map(block).fold(0.0, |a, s| a + s)
    } else {
        let sums: Vec<f64> = (0..blocks).into_par_iter().map(block).collect();
        sums.into_iter().fold(0.0, |a, s| a + s)
    }
}

/// ⟨x, y⟩ in fixed blocks.
pub(crate) fn dot(x: &[f64], y: &[f64]) -> f64 {
    block_sum(x.len(), |k| x[k] * y[k])
}

/// Runs `f(first, chunk)` over fixed-size chunks of `out`, in parallel above
/// [`PARALLEL`] entries, and returns the sum of the chunk results in chunk order.
pub(crate) fn update_sum<T: Send>(out: &mut [T], f: impl Fn(usize, &mut [T]) -> f64 + Sync) -> f64 {
    if out.len() < PARALLEL {
        out.chunks_mut(BLOCK)
            .enumerate()
            .map(|(b, c)| f(b * BLOCK, c))
            .fold(0.0, |a, s| a + s)
    } else {
        let sums: Vec<f64> = out
            .par_chunks_mut(BLOCK)
            .enumerate()
            .map(|(b, c)| f(b * BLOCK, c))
            .collect();
        sums.into_iter().fold(0.0, |a, s| a + s)
    }
}

/// Runs `f(first, chunk)` over fixed-size chunks of `out` (no result).
pub(crate) fn update(out: &mut [f64], f: impl Fn(usize, &mut [f64]) + Sync) {
    if out.len() < PARALLEL {
        out.chunks_mut(BLOCK)
            .enumerate()
            .for_each(|(b, c)| f(b * BLOCK, c));
    } else {
        out.par_chunks_mut(BLOCK)
            .enumerate()
            .for_each(|(b, c)| f(b * BLOCK, c));
    }
}
