//! Normalisation of a downsampled image before SAD.
//!
//! Why: raw counts scale with speed and scene texture; SeqSLAM's patch normalisation makes
//! each local patch zero-mean and unit-variance so only the pattern of activity is
//! compared, not its level. Definition used here (OpenSeqSLAM `patchNormalize`, mode 1,
//! without its integer rounding and +127 offset, which would quantise z-scores to whole
//! units): patches are `s x s` tiles from the top-left corner; a partial tile at the right
//! or bottom edge is normalised over the pixels it has (OpenSeqSLAM leaves the remainder
//! untouched); std is the population std; a constant patch becomes all zeros.

use crate::params::Normalisation;

/// Normalises a `w x h` image in place.
pub fn normalise(image: &mut [f64], w: usize, h: usize, mode: Normalisation, patch: usize) {
    match mode {
        Normalisation::None => {}
        Normalisation::Frame => zscore_region(image, w, 0..w, 0..h),
        Normalisation::Patch => {
            for y0 in (0..h).step_by(patch) {
                for x0 in (0..w).step_by(patch) {
                    zscore_region(image, w, x0..(x0 + patch).min(w), y0..(y0 + patch).min(h));
                }
            }
        }
    }
}

fn zscore_region(
    image: &mut [f64],
    w: usize,
    xs: std::ops::Range<usize>,
    ys: std::ops::Range<usize>,
) {
    let n = (xs.len() * ys.len()) as f64;
    let mut sum = 0.0;
    for y in ys.clone() {
        sum += image[y * w + xs.start..y * w + xs.end].iter().sum::<f64>();
    }
    let mean = sum / n;
    let mut ss = 0.0;
    for y in ys.clone() {
        ss += image[y * w + xs.start..y * w + xs.end]
            .iter()
            .map(|v| (v - mean) * (v - mean))
            .sum::<f64>();
    }
    let std = (ss / n).sqrt();
    for y in ys {
        for v in &mut image[y * w + xs.start..y * w + xs.end] {
            *v = if std > 0.0 { (*v - mean) / std } else { 0.0 };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn patches_by_hand() {
        // 4x2 image, 2x2 patches: left [1 2; 3 4] (mean 2.5, std √1.25), right constant.
        let mut img = vec![1.0, 2.0, 7.0, 7.0, 3.0, 4.0, 7.0, 7.0];
        normalise(&mut img, 4, 2, Normalisation::Patch, 2);
        let s = 1.25f64.sqrt();
        let want = [-1.5 / s, -0.5 / s, 0.0, 0.0, 0.5 / s, 1.5 / s, 0.0, 0.0];
        for (a, b) in img.iter().zip(want) {
            assert!((a - b).abs() < 1e-12);
        }
    }

    #[test]
    fn partial_edge_patches_and_frame_mode() {
        // 3x1 with patch 2: [a b] and the partial [c] (constant → 0).
        let mut img = vec![1.0, 3.0, 5.0];
        normalise(&mut img, 3, 1, Normalisation::Patch, 2);
        assert_eq!(img, vec![-1.0, 1.0, 0.0]);
        let mut img = vec![1.0, 3.0, 5.0, 7.0];
        normalise(&mut img, 2, 2, Normalisation::Frame, 8);
        let m: f64 = img.iter().sum();
        let v: f64 = img.iter().map(|x| x * x).sum::<f64>() / 4.0;
        assert!(m.abs() < 1e-12 && (v - 1.0).abs() < 1e-12);
        let mut raw = vec![2.0, 4.0];
        normalise(&mut raw, 2, 1, Normalisation::None, 8);
        assert_eq!(raw, vec![2.0, 4.0]);
    }
}
