//! Streaming any event source into a new standard file: the loop every converter needs
//! (`eventlab data convert`, the dataset plugins' `prepare`), written once.

use std::path::Path;

use eventlab_core::{EventChunk, EventSource};

use crate::{EventFileMeta, EventsError, StandardWriter, WriteSummary};

/// Events handed from the source to the writer per chunk.
const CHUNK: usize = 1 << 18;

/// A failed stream: the source could not be read, or the file could not be written.
/// Either way nothing is left under the destination name.
#[derive(Debug, thiserror::Error)]
pub enum StreamError<E: std::error::Error + 'static> {
    /// Reading the source failed.
    #[error(transparent)]
    Source(E),
    /// Writing the standard file failed.
    #[error(transparent)]
    Write(#[from] EventsError),
}

/// Streams every event of `source` into a new standard file at `dest` (atomic; bounded
/// memory whatever the recording's length).
pub fn write_standard<S: EventSource>(
    source: &mut S,
    dest: &Path,
    meta: &EventFileMeta,
) -> Result<WriteSummary, StreamError<S::Error>> {
    let mut writer = StandardWriter::create(dest, meta)?;
    let mut chunk = EventChunk::default();
    while source
        .next_chunk(&mut chunk, CHUNK)
        .map_err(StreamError::Source)?
    {
        writer.append(&chunk)?;
    }
    Ok(writer.finish()?)
}
