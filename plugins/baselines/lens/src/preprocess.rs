//! From count frames to LENS's input vectors (UPSTREAM.md MM1.3, MM1.4, MM1.5).
//!
//! Upstream reads 8-bit images, so counts are first clipped to `0..=255` (Event-LAB's
//! `np.clip(0, 255).astype(uint8)`). LENS's "pooling" is a convolution with a one-hot kernel
//! and stride equal to the kernel: it keeps **one pixel per block** of the region of
//! interest. Training inputs then get a gamma correction that maps the sampled image's mean
//! to mid-grey; query inputs are only scaled to `[0, 1]` and become spike probabilities.

use eventlab_core::SensorSize;

use crate::params::{LensParams, LensVersion, Roi};

/// Where the sampled pixels lie: one per `kernel` block of the ROI, at `offset` inside it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SamplingGrid {
    /// The region of interest.
    pub roi: Roi,
    /// Block size `[height, width]` (also the stride).
    pub kernel: [usize; 2],
    /// Sampled pixel inside each block, `[row, column]`.
    pub offset: [usize; 2],
    /// Number of blocks `[rows, columns]`; their product is the network's input size.
    pub out: [usize; 2],
    /// Sensor width, to index summed frames.
    pub sensor_width: usize,
}

/// The sampling grid does not fit the frames.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct GridError(pub String);

/// lens-vpr 0.1.5 `calculate_best_conv_params` for one axis: the kernel (= stride) whose
/// output `floor(input / k)` is closest to `target`, among `int(input/target) - 2 ..= + 2`;
/// ties go to the smaller kernel (Python's stable sort over ascending candidates).
pub fn best_kernel_0_1_5(input: usize, target: usize) -> (usize, usize) {
    let ideal = (input as f64 / target as f64) as usize;
    let mut best: Option<(usize, usize, f64, usize)> = None; // (diff, kernel, ratio_error, output)
    for k in ideal.saturating_sub(2).max(1)..=ideal + 2 {
        if k > input {
            continue;
        }
        let output = (input - k) / k + 1;
        let diff = output.abs_diff(target);
        let ratio = (output as f64 / target as f64 - 1.0).abs();
        let better = match best {
            None => true,
            Some((bd, _, br, _)) => (diff, ratio) < (bd, br),
        };
        if better {
            best = Some((diff, k, ratio, output));
        }
    }
    best.map_or((1, input), |(_, k, _, o)| (k, o))
}

impl SamplingGrid {
    /// The grid for frames of `sensor` under `params` (ROI defaults to the whole frame).
    pub fn new(sensor: SensorSize, params: &LensParams) -> Result<Self, GridError> {
        let roi = params.roi.unwrap_or(Roi {
            x: 0,
            y: 0,
            width: sensor.width,
            height: sensor.height,
        });
        let right = usize::from(roi.x) + usize::from(roi.width);
        let bottom = usize::from(roi.y) + usize::from(roi.height);
        if roi.width == 0
            || roi.height == 0
            || right > usize::from(sensor.width)
            || bottom > usize::from(sensor.height)
        {
            return Err(GridError(format!(
                "roi {}x{} at ({}, {}) does not lie inside the {sensor} frames",
                roi.width, roi.height, roi.x, roi.y
            )));
        }
        let input = [usize::from(roi.height), usize::from(roi.width)];
        let target = [usize::from(params.dims[0]), usize::from(params.dims[1])];
        let mut kernel = [0; 2];
        let mut offset = [0; 2];
        let mut out = [0; 2];
        for a in 0..2 {
            match params.version {
                LensVersion::V0_1_5 => {
                    let (k, o) = best_kernel_0_1_5(input[a], target[a]);
                    kernel[a] = k;
                    out[a] = o;
                    offset[a] = k / 2;
                }
                LensVersion::V0_1_1 => {
                    let k = input[a] / target[a];
                    if k == 0 {
                        return Err(GridError(format!(
                            "version 0.1.1 needs roi >= dims on each axis, got roi {input:?} and dims {target:?}"
                        )));
                    }
                    kernel[a] = k;
                    out[a] = (input[a] - k) / k + 1;
                    // `kernel[k//2 - 1]` with Python indexing: -1 is the last element.
                    offset[a] = (k / 2 + k - 1) % k;
                }
            }
        }
        Ok(Self {
            roi,
            kernel,
            offset,
            out,
            sensor_width: usize::from(sensor.width),
        })
    }

    /// Number of sampled pixels (the network's input size).
    pub fn n_inputs(&self) -> usize {
        self.out[0] * self.out[1]
    }

    /// Samples a polarity-summed frame (`height * width` counts) into `out`, row-major,
    /// each count clipped to `0..=255`.
    pub fn sample(&self, summed: &[u32], out: &mut Vec<u8>) {
        out.clear();
        for i in 0..self.out[0] {
            let y = usize::from(self.roi.y) + i * self.kernel[0] + self.offset[0];
            for j in 0..self.out[1] {
                let x = usize::from(self.roi.x) + j * self.kernel[1] + self.offset[1];
                out.push(summed[y * self.sensor_width + x].min(255) as u8);
            }
        }
    }
}

/// The training input of one sampled image (MM1.4): `x = (v/255)·255` (the upstream
/// convolution of `img/255`, rescaled), gamma `γ = ln(127.5)/ln(mean x)` applied and clipped
/// to `[0, 255]` (skipped when the mean is 0 or 1, where upstream's `math.log` or division
/// raises), then `x/255`.
pub fn training_input(sampled: &[u8]) -> Vec<f32> {
    let x: Vec<f32> = sampled
        .iter()
        .map(|&v| (f32::from(v) / 255.0) * 255.0)
        .collect();
    let mean = (x.iter().map(|&v| f64::from(v)).sum::<f64>() / x.len().max(1) as f64) as f32;
    let corrected: Vec<f32> = if mean == 0.0 || mean == 1.0 || x.is_empty() {
        x
    } else {
        let gamma = ((0.5f64 * 255.0).ln() / f64::from(mean).ln()) as f32;
        x.iter().map(|&v| v.powf(gamma).clamp(0.0, 255.0)).collect()
    };
    corrected.into_iter().map(|v| v / 255.0).collect()
}

/// Spike probabilities of one sampled query image (MM1.5): `v/255`, no gamma.
pub fn spike_probabilities(sampled: &[u8]) -> Vec<f32> {
    sampled.iter().map(|&v| f32::from(v) / 255.0).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(version: LensVersion, dims: [u16; 2]) -> LensParams {
        LensParams {
            version,
            dims,
            ..LensParams::default()
        }
    }

    #[test]
    fn kernels_match_upstream_rules() {
        // 0.1.5: 80x80 -> 10x10 uses k = 8 and pixel (4, 4); 0.1.1 pixel (3, 3).
        let g = SamplingGrid::new(
            SensorSize::new(80, 80),
            &params(LensVersion::V0_1_5, [10, 10]),
        )
        .unwrap();
        assert_eq!((g.kernel, g.offset, g.out), ([8, 8], [4, 4], [10, 10]));
        let g = SamplingGrid::new(
            SensorSize::new(80, 80),
            &params(LensVersion::V0_1_1, [10, 10]),
        )
        .unwrap();
        assert_eq!((g.kernel, g.offset, g.out), ([8, 8], [3, 3], [10, 10]));
        // DAVIS346 (346x260) -> 28x28: k = (9, 12) by both rules.
        let g = SamplingGrid::new(
            SensorSize::new(346, 260),
            &params(LensVersion::V0_1_5, [28, 28]),
        )
        .unwrap();
        assert_eq!((g.kernel, g.out), ([9, 12], [28, 28]));
        // 0.1.5 picks the closest output: 100 -> 30 gives k = 3 (33), not 4 (25).
        assert_eq!(best_kernel_0_1_5(100, 30), (3, 33));
        // Python's kernel[-1] for k = 1.
        let g = SamplingGrid::new(
            SensorSize::new(10, 10),
            &params(LensVersion::V0_1_1, [10, 10]),
        )
        .unwrap();
        assert_eq!(g.offset, [0, 0]);
    }

    #[test]
    fn sampling_takes_one_clipped_pixel_per_block() {
        let sensor = SensorSize::new(4, 4);
        let frame: Vec<u32> = (0..16).map(|i| i * 30).collect();
        let g = SamplingGrid::new(sensor, &params(LensVersion::V0_1_5, [2, 2])).unwrap();
        let mut out = Vec::new();
        g.sample(&frame, &mut out);
        // k = 2, pixel (1, 1) of each block: indices 5, 7, 13, 15.
        assert_eq!(out, vec![150, 210, 255, 255]);
        let roi = Roi {
            x: 2,
            y: 0,
            width: 2,
            height: 2,
        };
        let p = LensParams {
            roi: Some(roi),
            ..params(LensVersion::V0_1_5, [1, 1])
        };
        let g = SamplingGrid::new(sensor, &p).unwrap();
        g.sample(&frame, &mut out);
        assert_eq!(out, vec![210]);
        let bad = LensParams {
            roi: Some(Roi {
                x: 3,
                y: 0,
                width: 2,
                height: 2,
            }),
            ..p
        };
        assert!(SamplingGrid::new(sensor, &bad).is_err());
    }

    #[test]
    fn gamma_maps_the_mean_towards_mid_grey() {
        let x = training_input(&[10, 20, 30, 40]);
        let gamma = (127.5f64.ln() / 25f64.ln()) as f32;
        for (v, raw) in x.iter().zip([10f32, 20., 30., 40.]) {
            assert!((v - raw.powf(gamma).min(255.0) / 255.0).abs() < 1e-6);
        }
        // Mean below 1: gamma < 0, zero pixels become inf and clip to 1.
        assert_eq!(
            training_input(&[0, 0, 0, 3]),
            vec![
                1.0,
                1.0,
                1.0,
                3f32.powf((127.5f64.ln() / 0.75f64.ln()) as f32) / 255.0
            ]
        );
        // Mean 0 and mean 1 skip the correction.
        assert_eq!(training_input(&[0, 0]), vec![0.0, 0.0]);
        assert_eq!(training_input(&[1, 1]), vec![1.0 / 255.0, 1.0 / 255.0]);
    }
}
