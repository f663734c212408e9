//! The SAD run: downsample and normalise every frame (one at a time), SAD between all
//! reference/query pairs, then the optional sequence filter.
//!
//! Matrices returned (distances, `[n_ref, n_query]`, place ids carried):
//! - `raw`: single-frame SAD;
//! - `seq`: the diagonal sequence filter of `sequence_length` (only when > 1).

use eventlab_core::{FrameAccess, ScoreMatrix};
use eventlab_matching::{pairwise_distances, sequence_filter, Descriptors};

use crate::downsample::AreaResampler;
use crate::error::SadError;
use crate::normalise::normalise;
use crate::params::SadParams;

/// The descriptor (downsampled, normalised image) of every frame of a traverse.
pub fn descriptors(
    frames: &mut dyn FrameAccess,
    traverse: &'static str,
    params: &SadParams,
) -> Result<Descriptors, SadError> {
    let sensor = frames.sensor();
    let (w, h) = (sensor.width as usize, sensor.height as usize);
    let resampler = AreaResampler::new(
        w,
        h,
        params.resolution[0] as usize,
        params.resolution[1] as usize,
    )?;
    let (ow, oh) = resampler.output_size();
    let mut out = Descriptors::new(ow * oh);
    let (mut buf, mut small) = (Vec::new(), Vec::new());
    let mut row = vec![0f32; ow * oh];
    for i in 0..frames.len() {
        frames
            .read_summed(i, &mut buf)
            .map_err(|e| SadError::Frame {
                traverse,
                index: i,
                reason: e.to_string(),
            })?;
        if buf.len() != w * h {
            return Err(SadError::Frame {
                traverse,
                index: i,
                reason: format!(
                    "{} counts, expected {} for a {sensor} sensor",
                    buf.len(),
                    w * h
                ),
            });
        }
        resampler.apply(&buf, &mut small);
        normalise(
            &mut small,
            ow,
            oh,
            params.normalisation,
            params.patch_size as usize,
        );
        for (d, &s) in row.iter_mut().zip(&small) {
            *d = s as f32;
        }
        out.push(frames.place(i).id, &row)?;
    }
    Ok(out)
}

/// Runs the SAD baseline; returns `raw` and, when `sequence_length > 1`, `seq`.
pub fn run(
    reference: &mut dyn FrameAccess,
    query: &mut dyn FrameAccess,
    params: &SadParams,
) -> Result<Vec<ScoreMatrix>, SadError> {
    params.validate()?;
    for (name, f) in [("reference", &*reference), ("query", &*query)] {
        if f.is_empty() {
            return Err(SadError::Input(format!(
                "the {name} traverse has no frames"
            )));
        }
    }
    let r = descriptors(reference, "reference", params)?;
    let q = descriptors(query, "query", params)?;
    let raw = pairwise_distances(&r, &q, params.distance_metric()?, "raw")?;
    let mut out = vec![];
    if params.sequence_length > 1 {
        let mut seq = sequence_filter(&raw, params.sequence_length, params.variant()?)?;
        seq.name = "seq".into();
        out.push(seq);
    }
    out.insert(0, raw);
    Ok(out)
}
