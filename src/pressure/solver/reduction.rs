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

/// Σₖ vals[k] x[cols[k]], in four interleaved partial sums (entries k ≡ 0, 1, 2, 3 mod 4)
/// added as (s₀ + s₁) + (s₂ + s₃): four independent chains of additions instead of one,
/// so that a row's product is not held up by the latency of each addition. A fixed
/// order: the same result on every machine and for any number of threads. The values
/// may be stored in f32 (a multigrid level's) and are summed in f64.
#[inline]
pub(crate) fn sparse_dot<T: Copy + Into<f64>>(vals: &[T], cols: &[u32], x: &[f64]) -> f64 {
    let mut s = [0.0f64; 4];
    let mut vc = vals.chunks_exact(4);
    let mut cc = cols.chunks_exact(4);
    for (v, c) in (&mut vc).zip(&mut cc) {
        for k in 0..4 {
            s[k] += v[k].into() * x[c[k] as usize];
        }
    }
    for (k, (&v, &c)) in vc.remainder().iter().zip(cc.remainder()).enumerate() {
        s[k] += v.into() * x[c as usize];
    }
    (s[0] + s[1]) + (s[2] + s[3])
}

#[cfg(test)]
mod tests {
    use super::sparse_dot;

    /// The four partial sums give the row's sum to round-off, for every length of the
    /// remainder, and read each entry once.
    #[test]
    fn sparse_dot_sums_every_entry() {
        let x: Vec<f64> = (0..64).map(|k| 1.0 + 0.5 * f64::from(k)).collect();
        for len in 0..13u32 {
            let cols: Vec<u32> = (0..len).map(|k| (7 * k + 3) % 64).collect();
            let vals: Vec<f64> = (0..len).map(|k| 0.25 - 0.125 * f64::from(k)).collect();
            let naive: f64 = vals
                .iter()
                .zip(&cols)
                .map(|(v, &c)| v * x[c as usize])
                .sum();
            let got = sparse_dot(&vals, &cols, &x);
            approx::assert_relative_eq!(got, naive, epsilon = 1e-12, max_relative = 1e-14);
        }
    }
}
