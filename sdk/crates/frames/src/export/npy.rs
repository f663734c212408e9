//! One `.npy` stack `[N, C, H, W]` of a traverse's frames, streamed frame by frame.
//!
//! The dtype is the smallest lossless one for *these* frames (`uint16` when every count
//! fits, else `uint32`), decided by a first pass over the frames' maxima, so Python tools
//! get the same numbers the frames file holds without a 2x larger file.

use eventlab_core::npy::{encode, NpyElement};
use eventlab_core::FrameAccess;
use std::path::Path;

use crate::FramesError;

/// Writes all frames of `frames` to `dest` as one C-order `.npy` array `[N, C, H, W]`
/// (atomically). Returns the dtype descriptor written (`<u2` or `<u4`).
pub fn export_npy_stack(
    frames: &mut dyn FrameAccess,
    dest: &Path,
) -> Result<&'static str, FramesError> {
    let n = frames.len();
    let sensor = frames.sensor();
    let shape = [
        n,
        frames.channels(),
        sensor.height as usize,
        sensor.width as usize,
    ];
    let read_err = |e: eventlab_core::FrameAccessError| FramesError::Export {
        path: dest.to_path_buf(),
        reason: e.0,
    };
    let mut buf = Vec::new();
    let mut max = 0u32;
    for i in 0..n {
        frames.read_frame(i, &mut buf).map_err(read_err)?;
        max = max.max(buf.iter().copied().max().unwrap_or(0));
    }
    let wide = max > u16::MAX as u32;
    let mut failure = None;
    eventlab_core::atomic::write_with(dest, |w| {
        let header = if wide {
            encode::<u32>(&shape, &[])
        } else {
            encode::<u16>(&shape, &[])
        };
        w.write_all(&header)?;
        let mut bytes = Vec::new();
        for i in 0..n {
            if let Err(e) = frames.read_frame(i, &mut buf) {
                failure = Some(e);
                return Err(std::io::Error::other("frame read failed"));
            }
            bytes.clear();
            if wide {
                buf.iter().for_each(|&v| v.write_le(&mut bytes));
            } else {
                buf.iter().for_each(|&v| (v as u16).write_le(&mut bytes));
            }
            w.write_all(&bytes)?;
        }
        Ok(())
    })
    .map_err(|e| match failure.take() {
        Some(f) => read_err(f),
        None => FramesError::Atomic(e),
    })?;
    Ok(if wide { u32::DESCR } else { u16::DESCR })
}
