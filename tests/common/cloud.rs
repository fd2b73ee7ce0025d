//! A deterministic cloud of points in a box (shared by the test files through
//! `#[path]`), for comparing signed distances against closed forms.

use mps::space::Vector;

/// `n` points in [lo, hi], from a linear congruential sequence with a fixed seed.
pub fn points<V: Vector>(lo: V, hi: V, n: usize) -> Vec<V> {
    let mut s: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next = || {
        s = s
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| V::from_fn(|k| lo.get(k) + (hi.get(k) - lo.get(k)) * next()))
        .collect()
}
