//! Mean, sample standard deviation and count of a metric over repeated runs.
//!
//! Two passes in a fixed order (runs sorted by path) instead of the original's incremental
//! Welford update across spreadsheet rebuilds: the same runs always give the same bits.

/// Mean, sample standard deviation (n-1 denominator) and count of the finite values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeanStd {
    /// Mean (NaN when `n == 0`).
    pub mean: f64,
    /// Sample standard deviation (NaN when `n < 2`).
    pub std: f64,
    /// Number of finite values.
    pub n: usize,
}

impl MeanStd {
    /// Summarises the finite values of `values` (NaN marks a run where the metric is
    /// undefined, for example Recall@K with no true match; it is not counted).
    pub fn of(values: &[f64]) -> Self {
        let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
        let n = finite.len();
        if n == 0 {
            return Self {
                mean: f64::NAN,
                std: f64::NAN,
                n,
            };
        }
        let mean = finite.iter().sum::<f64>() / n as f64;
        let std = if n < 2 {
            f64::NAN
        } else {
            (finite.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1) as f64).sqrt()
        };
        Self { mean, std, n }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_hand_computed_values() {
        // 0.5, 0.7, 0.9: mean 0.7, deviations -0.2, 0, 0.2, sum of squares 0.08, /2 = 0.04.
        let s = MeanStd::of(&[0.5, 0.7, 0.9]);
        assert!((s.mean - 0.7).abs() < 1e-15);
        assert!((s.std - 0.2).abs() < 1e-15);
        assert_eq!(s.n, 3);
        let one = MeanStd::of(&[0.25, f64::NAN]);
        assert_eq!((one.mean, one.n), (0.25, 1));
        assert!(one.std.is_nan());
        assert!(MeanStd::of(&[]).mean.is_nan());
    }
}
