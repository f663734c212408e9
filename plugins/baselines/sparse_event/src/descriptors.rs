//! Reading frames into activity maps and sparse descriptors, one frame at a time.
//!
//! Why streaming: upstream stacks every full-resolution frame of both traverses in RAM
//! (1,600 frames of 346x260 int64 are 1.1 GiB for one QCR traverse). Here a traverse is read
//! frame by frame through [`FrameAccess`]; only the activity sums (one u64 per pixel) and the
//! sparse vectors (one f32 per selected pixel per frame) are kept. The reference is read
//! twice (activity, then descriptors), which costs one more pass of I/O and no memory.

use eventlab_core::FrameAccess;
use eventlab_matching::Descriptors;

use crate::error::SparseEventError;
use crate::saliency::{ActivityMap, Pixel};

/// Sums the burst-clipped, polarity-summed counts of every frame of `frames`.
pub fn accumulate_activity(
    frames: &mut dyn FrameAccess,
    traverse: &'static str,
    burst_threshold: u32,
) -> Result<ActivityMap, SparseEventError> {
    let sensor = frames.sensor();
    let mut map = ActivityMap::new(sensor.width as usize, sensor.height as usize);
    let mut buf = Vec::new();
    for i in 0..frames.len() {
        read(frames, traverse, i, &mut buf)?;
        map.add_frame(&buf, burst_threshold);
    }
    Ok(map)
}

/// The sparse descriptor of every frame: the clipped count at each of `pixels`, in order.
/// Descriptors carry the frames' place ids.
pub fn sparse_descriptors(
    frames: &mut dyn FrameAccess,
    traverse: &'static str,
    pixels: &[Pixel],
    burst_threshold: u32,
) -> Result<Descriptors, SparseEventError> {
    let width = frames.sensor().width as usize;
    let flat: Vec<usize> = pixels
        .iter()
        .map(|p| p.y as usize * width + p.x as usize)
        .collect();
    let mut out = Descriptors::new(pixels.len());
    out.data.reserve(frames.len() * pixels.len());
    let mut buf = Vec::new();
    let mut row = vec![0f32; pixels.len()];
    for i in 0..frames.len() {
        read(frames, traverse, i, &mut buf)?;
        for (v, &k) in row.iter_mut().zip(&flat) {
            *v = buf[k].min(burst_threshold) as f32;
        }
        out.push(frames.place(i).id, &row)?;
    }
    Ok(out)
}

/// Reads frame `i` summed over polarity and checks its size against the sensor.
fn read(
    frames: &mut dyn FrameAccess,
    traverse: &'static str,
    i: usize,
    buf: &mut Vec<u32>,
) -> Result<(), SparseEventError> {
    frames
        .read_summed(i, buf)
        .map_err(|e| SparseEventError::Frame {
            traverse,
            index: i,
            reason: e.to_string(),
        })?;
    let expected = frames.sensor().pixels();
    if buf.len() != expected {
        return Err(SparseEventError::Frame {
            traverse,
            index: i,
            reason: format!(
                "{} counts, expected {expected} for a {} sensor",
                buf.len(),
                frames.sensor()
            ),
        });
    }
    Ok(())
}
