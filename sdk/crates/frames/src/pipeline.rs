//! One call from an event source to a finished frames file.
//!
//! Sources are opened through a closure because hot-pixel detection needs its own pass over
//! the recording before the framing pass, and an [`EventSource`] is read once. An
//! [`EventReader`] source is framed on every core where its file allows it
//! ([`crate::parallel`]); any other source through the prefetching pipeline.

use eventlab_core::EventSource;
use eventlab_events::EventReader;
use std::path::{Path, PathBuf};

use crate::file::{FramesMeta, FramesWriter};
use crate::generate::{generate_frames_prefetched, layout_for};
use crate::hot_pixels::resolve_hot_pixels;
use crate::parallel::generate_frames_parallel;
use crate::{FrameParams, FramesError, GenerationStats};

/// Generates the frames of the source that `open_source` opens and writes them to `dest`
/// (atomically). `source_checksum` and `cache_key` are recorded in the file.
pub fn build_frames_file<S: EventSource + Send + 'static>(
    open_source: &mut dyn FnMut() -> Result<S, FramesError>,
    params: &FrameParams,
    source_checksum: &str,
    cache_key: &str,
    dest: &Path,
) -> Result<(PathBuf, GenerationStats), FramesError> {
    params.validate()?;
    // Both passes check every event they use (the frame builder every chunk it counts,
    // hot-pixel counting the coordinates), so an EventReader's own streaming checks would
    // only repeat them; without them it is framed on every core.
    let mut open = || {
        open_source().map(|mut source| {
            let any: &mut dyn std::any::Any = &mut source;
            if let Some(reader) = any.downcast_mut::<EventReader>() {
                reader.set_stream_checks(false);
            }
            source
        })
    };
    let mut source = open()?;
    let layout = layout_for(source.info(), params)?;
    let hot = resolve_hot_pixels(&params.hot_pixels, layout.sensor, &mut open)?;
    let meta = FramesMeta {
        params: params.clone(),
        source_checksum: source_checksum.to_string(),
        cache_key: cache_key.to_string(),
        hot_pixels: hot.pixels(),
    };
    let mut writer = FramesWriter::create(dest, layout, meta)?;
    let any: &mut dyn std::any::Any = &mut source;
    let stats = match any.downcast_mut::<EventReader>() {
        Some(reader) => generate_frames_parallel(reader, params, hot, &mut writer)?,
        None => generate_frames_prefetched(&mut source, params, hot, &mut writer)?,
    };
    let path = writer.finish(&stats)?;
    Ok((path, stats))
}
