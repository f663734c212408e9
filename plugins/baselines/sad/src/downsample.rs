//! Area-average downsampling (the semantics of OpenCV's `INTER_AREA` when shrinking).
//!
//! Why area averaging: an event count frame is a histogram; each output pixel should be the
//! mean count over exactly the sensor area it covers, with pixels on a boundary shared in
//! proportion to their overlap. 346x260 → 32x24 is not an integer factor, so plain block
//! sums would either drop columns or weight them unevenly. (SeqSLAM resized grey images with
//! Lanczos; for counts, a non-negative area kernel is the faithful choice.)
//!
//! Output pixel `o` along an axis of `n` input and `m` output pixels covers
//! `[o·n/m, (o+1)·n/m)`; input pixel `x` covers `[x, x+1)`; its weight is the overlap length
//! divided by `n/m`, so the weights of an output pixel sum to 1. The 2-D resampler is
//! separable (rows first, then columns) and sums in f64.

use crate::error::SadError;

/// The (input index, weight) pairs of each output pixel along one axis.
#[derive(Debug, Clone, PartialEq)]
struct AxisWeights(Vec<Vec<(usize, f64)>>);

impl AxisWeights {
    fn new(n_in: usize, n_out: usize) -> Self {
        let scale = n_in as f64 / n_out as f64;
        let bins = (0..n_out)
            .map(|o| {
                let (lo, hi) = (o as f64 * scale, (o + 1) as f64 * scale);
                let first = lo.floor() as usize;
                let last = (hi.ceil() as usize).min(n_in);
                (first..last)
                    .filter_map(|x| {
                        let overlap = (hi.min((x + 1) as f64) - lo.max(x as f64)).max(0.0);
                        (overlap > 1e-12).then_some((x, overlap / scale))
                    })
                    .collect()
            })
            .collect();
        Self(bins)
    }
}

/// A reusable area resampler from a fixed input size to a fixed output size.
#[derive(Debug, Clone, PartialEq)]
pub struct AreaResampler {
    in_w: usize,
    in_h: usize,
    out_w: usize,
    out_h: usize,
    x: AxisWeights,
    y: AxisWeights,
}

impl AreaResampler {
    /// A resampler from `in_w x in_h` to `out_w x out_h` (no upsampling).
    pub fn new(in_w: usize, in_h: usize, out_w: usize, out_h: usize) -> Result<Self, SadError> {
        if out_w == 0 || out_h == 0 || out_w > in_w || out_h > in_h {
            return Err(SadError::Params(format!(
                "resolution: {out_w}x{out_h} must be at least 1x1 and at most the sensor's {in_w}x{in_h}"
            )));
        }
        Ok(Self {
            in_w,
            in_h,
            out_w,
            out_h,
            x: AxisWeights::new(in_w, out_w),
            y: AxisWeights::new(in_h, out_h),
        })
    }

    /// Output width and height.
    pub fn output_size(&self) -> (usize, usize) {
        (self.out_w, self.out_h)
    }

    /// Area-averages a row-major `in_w x in_h` frame into `out` (`out_w x out_h`).
    pub fn apply(&self, frame: &[u32], out: &mut Vec<f64>) {
        debug_assert_eq!(frame.len(), self.in_w * self.in_h);
        let mut rows = vec![0.0f64; self.in_h * self.out_w];
        for y in 0..self.in_h {
            let src = &frame[y * self.in_w..(y + 1) * self.in_w];
            for (ox, bin) in self.x.0.iter().enumerate() {
                rows[y * self.out_w + ox] = bin.iter().map(|&(x, w)| f64::from(src[x]) * w).sum();
            }
        }
        out.clear();
        out.resize(self.out_w * self.out_h, 0.0);
        for (oy, bin) in self.y.0.iter().enumerate() {
            for ox in 0..self.out_w {
                out[oy * self.out_w + ox] = bin
                    .iter()
                    .map(|&(y, w)| rows[y * self.out_w + ox] * w)
                    .sum();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integer_factor_is_a_block_mean() {
        let r = AreaResampler::new(4, 2, 2, 1).unwrap();
        let mut out = Vec::new();
        r.apply(&[1, 2, 3, 4, 5, 6, 7, 8], &mut out);
        assert_eq!(out, vec![3.5, 5.5]); // (1+2+5+6)/4, (3+4+7+8)/4
    }

    #[test]
    fn fractional_factor_shares_boundary_pixels() {
        // 3 → 2: bin 0 covers [0, 1.5): x0 full + half of x1; weights 2/3 and 1/3.
        let r = AreaResampler::new(3, 1, 2, 1).unwrap();
        let mut out = Vec::new();
        r.apply(&[3, 6, 9], &mut out);
        assert!(
            (out[0] - 4.0).abs() < 1e-12 && (out[1] - 8.0).abs() < 1e-12,
            "{out:?}"
        );
        // The mean is preserved for any size.
        let r = AreaResampler::new(346, 260, 32, 24).unwrap();
        let frame: Vec<u32> = (0..346 * 260).map(|k| (k * 7 % 13) as u32).collect();
        r.apply(&frame, &mut out);
        let mean_in = frame.iter().map(|&v| f64::from(v)).sum::<f64>() / frame.len() as f64;
        let mean_out = out.iter().sum::<f64>() / out.len() as f64;
        assert!((mean_in - mean_out).abs() < 1e-9);
    }

    #[test]
    fn upsampling_is_refused() {
        assert!(AreaResampler::new(16, 16, 32, 8).is_err());
    }
}
