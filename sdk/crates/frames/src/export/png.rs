//! PNG folders of frames.
//!
//! [`PngStyle::CountsClipped`]: one 8-bit grayscale image per frame, the count of each pixel
//! summed over polarity and clipped to 255 — the representation LENS and sparse-event
//! consume. [`PngStyle::RedBlue`]: EventCV's `redblue` look, 8-bit RGB on white: a pixel
//! with more ON than OFF events is red (255, 0, 0), more OFF than ON is blue (0, 0, 255),
//! a tie with events is red, no events is white. Renderers that draw events one by one let
//! the last event win; counts do not keep event order, so the majority decides here, which
//! is also independent of chunking. Red/blue needs split-polarity frames.

use eventlab_core::atomic::TempPath;
use eventlab_core::{FrameAccess, TimeUnit};
use std::path::{Path, PathBuf};

use super::write_timestamps;
use crate::FramesError;

/// How frames are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PngStyle {
    /// Grayscale, counts summed over polarity, clipped to 255.
    CountsClipped,
    /// RGB, ON red / OFF blue on white (majority per pixel).
    RedBlue,
}

/// The file name of frame `i`: `frame_%06d.png`.
pub fn png_name(i: usize) -> String {
    format!("frame_{i:06}.png")
}

/// Writes every frame of `frames` as `dest/frame_%06d.png` plus `dest/timestamps.txt`
/// (see [`write_timestamps`]); `dest` is replaced atomically. Returns the number of frames.
pub fn export_png_folder(
    frames: &mut dyn FrameAccess,
    unit: TimeUnit,
    dest: &Path,
    style: PngStyle,
) -> Result<usize, FramesError> {
    if style == PngStyle::RedBlue && frames.channels() != 2 {
        return Err(FramesError::InvalidParams(
            "red/blue PNGs need split-polarity frames (polarity: split)".into(),
        ));
    }
    let tmp = TempPath::beside(dest)?;
    std::fs::create_dir_all(tmp.path()).map_err(|e| FramesError::io(tmp.path(), e))?;
    let sensor = frames.sensor();
    let hw = sensor.pixels();
    let mut buf = Vec::new();
    let mut pixels = Vec::new();
    for i in 0..frames.len() {
        frames
            .read_frame(i, &mut buf)
            .map_err(|e| FramesError::Export {
                path: dest.to_path_buf(),
                reason: e.0,
            })?;
        pixels.clear();
        let color = match style {
            PngStyle::CountsClipped => {
                if frames.channels() == 2 {
                    pixels.extend(
                        buf[..hw]
                            .iter()
                            .zip(&buf[hw..2 * hw])
                            .map(|(a, b)| (a + b).min(255) as u8),
                    );
                } else {
                    pixels.extend(buf[..hw].iter().map(|&a| a.min(255) as u8));
                }
                png::ColorType::Grayscale
            }
            PngStyle::RedBlue => {
                for (&off, &on) in buf[..hw].iter().zip(&buf[hw..2 * hw]) {
                    let rgb = if off == 0 && on == 0 {
                        [255, 255, 255]
                    } else if on >= off {
                        [255, 0, 0]
                    } else {
                        [0, 0, 255]
                    };
                    pixels.extend_from_slice(&rgb);
                }
                png::ColorType::Rgb
            }
        };
        let path = tmp.path().join(png_name(i));
        write_png(
            &path,
            sensor.width as u32,
            sensor.height as u32,
            color,
            &pixels,
        )?;
    }
    let places: Vec<_> = (0..frames.len()).map(|i| frames.place(i)).collect();
    let ts = tmp.path().join("timestamps.txt");
    eventlab_core::atomic::write_with(&ts, |w| write_timestamps(w, &places, unit, &png_name))?;
    tmp.persist()?;
    Ok(frames.len())
}

/// Encodes one 8-bit PNG.
pub fn write_png(
    path: &Path,
    width: u32,
    height: u32,
    color: png::ColorType,
    data: &[u8],
) -> Result<(), FramesError> {
    let err = |e: String| FramesError::Export {
        path: PathBuf::from(path),
        reason: e,
    };
    let file = std::fs::File::create(path).map_err(|e| FramesError::io(path, e))?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), width, height);
    enc.set_color(color);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_compression(png::Compression::Fast);
    let mut w = enc.write_header().map_err(|e| err(e.to_string()))?;
    w.write_image_data(data).map_err(|e| err(e.to_string()))?;
    w.finish().map_err(|e| err(e.to_string()))?;
    Ok(())
}
