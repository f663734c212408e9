//! Pixel selection from the reference traverse (UPSTREAM.md MM2.4 step 3).
//!
//! Why sampling by activity: pixels that see many events along the route carry most of the
//! place information; sampling them (with local suppression so they spread over the image)
//! lets 150 of the 90,000 pixels match places nearly as well as all of them.
//!
//! Steps, as upstream's `adjust_and_normalize_probabilities` and `get_random_pixels`:
//! 1. `μ(y, x)` = mean over reference frames of the burst-clipped count (accumulated
//!    exactly as integers, then divided once).
//! 2. Outlier correction: pixels with `μ > mean(μ) + 2·std(μ)` (population std, numpy's
//!    default) get weight 0.01. Weights are `μ` otherwise (normalisation to probabilities
//!    does not change the draw).
//! 3. Draw flat indices `y·W + x` from the weights (or uniformly), accept a draw if its
//!    Euclidean distance to every accepted pixel is > radius, fail after more than
//!    `max_consecutive_rejections` consecutive rejections.
//!
//! The draws come from ChaCha20 seeded with the run's seed. A draw is
//! `u = (next_u64 >> 11) · 2⁻⁵³ ∈ [0, 1)`; the index is the first whose cumulative weight
//! exceeds `u · total` (inverse-CDF), so zero-weight pixels are never drawn, as with
//! `np.random.choice(p=…)`. The RNG stream differs from numpy's; the distribution is the same.

use rand::RngCore;
use rand::SeedableRng;
use rand_chacha::ChaCha20Rng;

use crate::error::SparseEventError;

/// A selected pixel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
pub struct Pixel {
    /// Column.
    pub x: u16,
    /// Row.
    pub y: u16,
}

/// Per-pixel sums of burst-clipped counts over a traverse, accumulated frame by frame.
#[derive(Debug, Clone, PartialEq)]
pub struct ActivityMap {
    /// Sensor width.
    pub width: usize,
    /// Sensor height.
    pub height: usize,
    /// Sum of clipped counts per pixel, row-major.
    pub sums: Vec<u64>,
    /// Number of frames added.
    pub frames: u64,
}

impl ActivityMap {
    /// An empty map for a `width x height` sensor.
    pub fn new(width: usize, height: usize) -> Self {
        Self {
            width,
            height,
            sums: vec![0; width * height],
            frames: 0,
        }
    }

    /// Adds one frame of polarity-summed counts, clipped at `threshold`.
    pub fn add_frame(&mut self, counts: &[u32], threshold: u32) {
        for (s, &c) in self.sums.iter_mut().zip(counts) {
            *s += u64::from(c.min(threshold));
        }
        self.frames += 1;
    }

    /// The mean clipped count per pixel.
    pub fn mean(&self) -> Vec<f64> {
        let n = self.frames.max(1) as f64;
        self.sums.iter().map(|&s| s as f64 / n).collect()
    }
}

/// Sampling weights from the mean activity, with upstream's outlier correction.
pub fn sampling_weights(mean: &[f64], outlier_correction: bool) -> Vec<f64> {
    let mut w = mean.to_vec();
    if outlier_correction && !mean.is_empty() {
        let n = mean.len() as f64;
        let m = mean.iter().sum::<f64>() / n;
        let std = (mean.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / n).sqrt();
        let threshold = m + 2.0 * std;
        for v in &mut w {
            if *v > threshold {
                *v = 0.01;
            }
        }
    }
    w
}

/// How pixels are drawn.
#[derive(Debug, Clone, Copy)]
pub struct SelectionParams {
    /// Pixels wanted.
    pub count: usize,
    /// Accepted pixels are strictly farther apart than this.
    pub radius: f64,
    /// Consecutive rejections tolerated.
    pub max_consecutive_rejections: usize,
    /// RNG seed.
    pub seed: u64,
}

/// Draws `params.count` pixels of a `width x height` sensor from `weights` (None = uniform).
pub fn select_pixels(
    width: usize,
    height: usize,
    weights: Option<&[f64]>,
    params: &SelectionParams,
) -> Result<Vec<Pixel>, SparseEventError> {
    let n = width * height;
    if n == 0 {
        return Err(SparseEventError::Input("the sensor has no pixels".into()));
    }
    let cdf: Option<Vec<f64>> = match weights {
        Some(w) => {
            if w.len() != n {
                return Err(SparseEventError::Input(format!(
                    "{} weights for {n} pixels",
                    w.len()
                )));
            }
            if let Some(bad) = w.iter().position(|v| !v.is_finite() || *v < 0.0) {
                return Err(SparseEventError::Input(format!(
                    "pixel weight {bad} is {}",
                    w[bad]
                )));
            }
            let mut acc = 0.0;
            let cdf: Vec<f64> = w
                .iter()
                .map(|v| {
                    acc += v;
                    acc
                })
                .collect();
            if acc <= 0.0 {
                return Err(SparseEventError::Input(
                    "the reference traverse has no events in its frames: nothing to sample pixels from".into(),
                ));
            }
            Some(cdf)
        }
        None => None,
    };
    let mut rng = ChaCha20Rng::seed_from_u64(params.seed);
    let radius_sq = params.radius * params.radius;
    let mut accepted: Vec<Pixel> = Vec::with_capacity(params.count);
    let mut rejections = 0usize;
    while accepted.len() < params.count {
        let u = (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
        let flat = match &cdf {
            Some(cdf) => draw_from_cdf(cdf, u),
            None => ((u * n as f64) as usize).min(n - 1),
        };
        let candidate = Pixel {
            x: (flat % width) as u16,
            y: (flat / width) as u16,
        };
        let far_enough = accepted.iter().all(|p| {
            let dx = f64::from(p.x) - f64::from(candidate.x);
            let dy = f64::from(p.y) - f64::from(candidate.y);
            dx * dx + dy * dy > radius_sq
        });
        if far_enough {
            accepted.push(candidate);
            rejections = 0;
        } else {
            rejections += 1;
            if rejections > params.max_consecutive_rejections {
                return Err(SparseEventError::PixelSelection {
                    found: accepted.len(),
                    wanted: params.count,
                    radius: params.radius,
                    rejections: params.max_consecutive_rejections,
                });
            }
        }
    }
    Ok(accepted)
}

/// The first index whose cumulative weight exceeds `u · total`, skipping zero weights.
fn draw_from_cdf(cdf: &[f64], u: f64) -> usize {
    let total = cdf[cdf.len() - 1];
    let target = u * total;
    let mut i = cdf.partition_point(|&c| c <= target).min(cdf.len() - 1);
    // Rounding can land on a zero-weight tail entry: step back to the last positive weight.
    while i > 0 && cdf[i] == cdf[i - 1] {
        i -= 1;
    }
    i
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outlier_correction_by_hand() {
        // Nine 1s and a 21: mean 3, population variance (9·4 + 18²)/10 = 36, std 6.
        let mu = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 21.0];
        let m = 3.0;
        let std = ((9.0 * 4.0 + 18.0f64 * 18.0) / 10.0).sqrt(); // = 6
        assert_eq!(m + 2.0 * std, 15.0);
        let w = sampling_weights(&mu, true);
        assert_eq!(w[9], 0.01);
        assert_eq!(&w[..9], &[1.0; 9]);
        assert_eq!(sampling_weights(&mu, false), mu.to_vec());
    }

    #[test]
    fn activity_clips_bursts() {
        let mut a = ActivityMap::new(2, 1);
        a.add_frame(&[3, 50], 10);
        a.add_frame(&[1, 2], 10);
        assert_eq!(a.sums, vec![4, 12]);
        assert_eq!(a.mean(), vec![2.0, 6.0]);
    }

    #[test]
    fn zero_weights_are_never_drawn_and_suppression_holds() {
        let (w, h) = (40, 30);
        let mut weights = vec![0.0; w * h];
        for y in 10..20 {
            for x in 5..35 {
                weights[y * w + x] = 1.0 + (x % 3) as f64;
            }
        }
        let p = SelectionParams {
            count: 12,
            radius: 3.0,
            max_consecutive_rejections: 100,
            seed: 1,
        };
        let px = select_pixels(w, h, Some(&weights), &p).unwrap();
        assert_eq!(px.len(), 12);
        for (i, a) in px.iter().enumerate() {
            assert!(weights[a.y as usize * w + a.x as usize] > 0.0);
            for b in &px[i + 1..] {
                let d2 = (f64::from(a.x) - f64::from(b.x)).powi(2)
                    + (f64::from(a.y) - f64::from(b.y)).powi(2);
                assert!(d2 > 9.0);
            }
        }
        assert_eq!(px, select_pixels(w, h, Some(&weights), &p).unwrap());
        let other = SelectionParams { seed: 2, ..p };
        assert_ne!(px, select_pixels(w, h, Some(&weights), &other).unwrap());
    }

    #[test]
    fn impossible_requests_fail_clearly() {
        let weights = vec![1.0; 9];
        let p = SelectionParams {
            count: 5,
            radius: 7.0,
            max_consecutive_rejections: 100,
            seed: 0,
        };
        let e = select_pixels(3, 3, Some(&weights), &p)
            .unwrap_err()
            .to_string();
        assert!(e.contains("only place 1 of 5"), "{e}");
        let none = vec![0.0; 9];
        assert!(select_pixels(3, 3, Some(&none), &p)
            .unwrap_err()
            .to_string()
            .contains("no events"));
    }

    #[test]
    fn inverse_cdf_by_hand() {
        let cdf = [0.0, 1.0, 1.0, 3.0, 3.0];
        assert_eq!(draw_from_cdf(&cdf, 0.0), 1);
        assert_eq!(draw_from_cdf(&cdf, 0.34), 3);
        assert_eq!(draw_from_cdf(&cdf, 0.999_999), 3);
    }
}
