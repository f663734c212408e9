//! Integer hashing and smooth 1-D noise: the procedural world and the traverse profiles
//! are functions of a seed, not stored tables.
//!
//! Why hashes instead of a random stream: a texture is evaluated at arbitrary points in
//! arbitrary order (every pixel of every frame), and must give the same value each time the
//! same wall point is seen — from any traverse. A stateless hash of (seed, cell) does that.

/// The splitmix64 finaliser: a fast, well-mixed 64-bit hash.
pub fn mix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Derives an independent seed for the sub-generator named `purpose`.
pub fn derive_seed(seed: u64, purpose: &str) -> u64 {
    purpose
        .bytes()
        .fold(mix64(seed), |h, b| mix64(h ^ u64::from(b)))
}

/// A hash of a 2-D integer cell under `seed`, as a value in [0, 1).
#[inline]
pub fn cell01(seed: u64, i: i64, j: i64) -> f32 {
    let h = mix64(
        seed ^ (i as u64).wrapping_mul(0x1656_67B1_9E37_79F9)
            ^ (j as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F),
    );
    (h >> 40) as f32 * (1.0 / (1u64 << 24) as f32)
}

/// A smooth, zero-mean signal of one variable: a sum of sines with seeded phases.
///
/// Used for speed profiles, lane offsets, camera shake and the route's heading, so that two
/// traverses differ smoothly (as real drives do) instead of by white noise.
#[derive(Debug, Clone)]
pub struct SmoothNoise {
    terms: Vec<(f64, f64, f64)>,
}

impl SmoothNoise {
    /// `wavelengths` (in the unit of the argument) with relative `amplitudes`; the sum of
    /// amplitudes is normalised to 1, so the signal stays within [-1, 1].
    pub fn new(seed: u64, wavelengths: &[f64], amplitudes: &[f64]) -> Self {
        let total: f64 = amplitudes.iter().map(|a| a.abs()).sum::<f64>().max(1e-12);
        let terms = wavelengths
            .iter()
            .zip(amplitudes)
            .enumerate()
            .map(|(k, (&w, &a))| {
                let phase = f64::from(cell01(seed, k as i64, 7)) * std::f64::consts::TAU;
                (std::f64::consts::TAU / w.max(1e-9), phase, a / total)
            })
            .collect();
        Self { terms }
    }

    /// The signal at `x`, within [-1, 1].
    pub fn at(&self, x: f64) -> f64 {
        self.terms
            .iter()
            .map(|(k, ph, a)| a * (k * x + ph).sin())
            .sum()
    }

    /// The derivative of the signal at `x`.
    pub fn slope(&self, x: f64) -> f64 {
        self.terms
            .iter()
            .map(|(k, ph, a)| a * k * (k * x + ph).cos())
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cell_hash_is_uniform_enough_and_seeded() {
        let n = 20_000;
        let mean: f32 = (0..n).map(|i| cell01(3, i, -i)).sum::<f32>() / n as f32;
        assert!((mean - 0.5).abs() < 0.02, "mean {mean}");
        assert_ne!(cell01(3, 5, 6), cell01(4, 5, 6));
        assert_eq!(cell01(3, 5, 6), cell01(3, 5, 6));
        assert!((0..n).all(|i| (0.0..1.0).contains(&cell01(9, i, 1))));
    }

    #[test]
    fn smooth_noise_is_bounded_and_its_slope_matches_differences() {
        let s = SmoothNoise::new(11, &[100.0, 37.0, 13.0], &[1.0, 0.5, 0.25]);
        for i in 0..1000 {
            let x = i as f64 * 0.7;
            assert!(s.at(x).abs() <= 1.0 + 1e-12);
            let num = (s.at(x + 1e-5) - s.at(x - 1e-5)) / 2e-5;
            assert!((num - s.slope(x)).abs() < 1e-6);
        }
        assert_ne!(derive_seed(1, "a"), derive_seed(1, "b"));
    }
}
