//! Seeded random streams with explicitly defined draws.
//!
//! Why hand-written draws over `rand`'s distributions: the numbers a trained model depends
//! on must not change when a dependency changes its sampling algorithm. ChaCha20 is
//! value-stable by specification; every draw below is a fixed function of its output words.
//! Each use (training, Bernoulli coding) gets its own ChaCha stream of the same seed, so
//! changing one never shifts the other.

use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha20Rng;

/// ChaCha stream used for weight initialisation and shuffling.
pub const STREAM_TRAINING: u64 = 1;
/// ChaCha stream used for the Bernoulli rate-coding field.
pub const STREAM_ENCODING: u64 = 2;

/// A seeded random source.
#[derive(Debug, Clone)]
pub struct Rng(ChaCha20Rng);

impl Rng {
    /// The stream `stream` of `seed`.
    pub fn new(seed: u64, stream: u64) -> Self {
        let mut r = ChaCha20Rng::seed_from_u64(seed);
        r.set_stream(stream);
        Self(r)
    }

    /// Uniform in [0, 1) with 24 random bits (every f32 multiple of 2^-24).
    pub fn uniform_f32(&mut self) -> f32 {
        (self.0.next_u32() >> 8) as f32 * (1.0 / 16_777_216.0)
    }

    /// Uniform in [0, 1) with 53 random bits.
    pub fn uniform_f64(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)
    }

    /// A standard normal draw (Box–Muller, one value per pair of uniforms).
    pub fn standard_normal(&mut self) -> f64 {
        // 1 - u lies in (0, 1], so the logarithm is finite.
        let u1 = 1.0 - self.uniform_f64();
        let u2 = self.uniform_f64();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }

    /// Uniform integer in [0, n) without modulo bias (n > 0).
    pub fn below(&mut self, n: u64) -> u64 {
        let zone = u64::MAX - u64::MAX % n;
        loop {
            let v = self.0.next_u64();
            if v < zone {
                return v % n;
            }
        }
    }

    /// Fisher–Yates shuffle.
    pub fn shuffle<T>(&mut self, v: &mut [T]) {
        for i in (1..v.len()).rev() {
            let j = self.below(i as u64 + 1) as usize;
            v.swap(i, j);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_are_reproducible_and_distinct() {
        let a: Vec<u32> = (0..4).map(|_| Rng::new(7, 1).0.next_u32()).collect();
        assert!(a.windows(2).all(|w| w[0] == w[1]));
        let mut x = Rng::new(7, STREAM_TRAINING);
        let mut y = Rng::new(7, STREAM_ENCODING);
        assert_ne!(x.0.next_u64(), y.0.next_u64());
    }

    #[test]
    fn draws_have_the_right_moments() {
        let mut r = Rng::new(1, 1);
        let n = 20_000;
        let z: Vec<f64> = (0..n).map(|_| r.standard_normal()).collect();
        let mean = z.iter().sum::<f64>() / n as f64;
        let var = z.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(
            mean.abs() < 0.03 && (var - 1.0).abs() < 0.05,
            "{mean} {var}"
        );
        let u: Vec<f32> = (0..n).map(|_| r.uniform_f32()).collect();
        assert!(u.iter().all(|&v| (0.0..1.0).contains(&v)));
        let mut p: Vec<usize> = (0..10).collect();
        r.shuffle(&mut p);
        let mut s = p.clone();
        s.sort();
        assert_eq!(s, (0..10).collect::<Vec<_>>());
    }
}
