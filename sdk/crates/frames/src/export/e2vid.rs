//! The rpg_e2vid event text: what E2VID and FireNet read.
//!
//! Format (rpg_e2vid `event_readers.py`): the first line is `W H`; then one event per line,
//! `t x y p`, with `t` in seconds relative to the start as a decimal with nine digits
//! (`%.9f`), and `p` in {0, 1}. The start is the first exported event unless given. The
//! same text can be wrapped in a `.zip` holding one `.txt` entry, which rpg_e2vid also
//! accepts and which is ~4x smaller.
//!
//! Why not the original's exporter: it wrote one event per Python `f.write` call and picked
//! the unit from the median Δt; here the unit is the source's declared one, the seconds are
//! formatted exactly from integer ticks, and writing streams chunk by chunk.

use eventlab_core::{EventChunk, EventSource, SensorSize};
use std::io::Write;
use std::path::Path;

use super::format_seconds;
use super::timestamps::push_u64;
use crate::generate::DEFAULT_CHUNK_EVENTS;
use crate::FramesError;

/// Which events to export.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct E2vidRange {
    /// First tick exported (inclusive) and the zero of the exported times; `None`: the
    /// first event.
    pub start_tick: Option<i64>,
    /// First tick not exported; `None`: to the end.
    pub end_tick: Option<i64>,
}

/// How many events were written, and the tick that time zero stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct E2vidSummary {
    /// Events written.
    pub events: u64,
    /// The tick written as `0.000000000`.
    pub zero_tick: Option<i64>,
}

fn write_text<S: EventSource>(
    source: &mut S,
    range: E2vidRange,
    w: &mut dyn Write,
) -> Result<E2vidSummary, FramesError> {
    let info = source.info().clone();
    let sensor: SensorSize = info.sensor.ok_or(FramesError::UnknownSensor)?;
    let unit = info.time_unit;
    let io = |e: std::io::Error| FramesError::Export {
        path: "<e2vid text>".into(),
        reason: e.to_string(),
    };
    writeln!(w, "{} {}", sensor.width, sensor.height).map_err(io)?;
    let mut chunk = EventChunk::with_capacity(DEFAULT_CHUNK_EVENTS);
    let mut zero = range.start_tick;
    let mut events = 0u64;
    let mut line = Vec::with_capacity(1 << 22);
    while source
        .next_chunk(&mut chunk, DEFAULT_CHUNK_EVENTS)
        .map_err(FramesError::source)?
    {
        line.clear();
        for i in 0..chunk.len() {
            let t = chunk.t[i];
            let z = *zero.get_or_insert(t);
            if t < z {
                continue;
            }
            if range.end_tick.is_some_and(|end| t >= end) {
                break;
            }
            format_seconds(&mut line, t - z, unit);
            line.push(b' ');
            push_u64(&mut line, chunk.x[i] as u64);
            line.push(b' ');
            push_u64(&mut line, chunk.y[i] as u64);
            line.push(b' ');
            line.push(if chunk.p[i] != 0 { b'1' } else { b'0' });
            line.push(b'\n');
            events += 1;
        }
        w.write_all(&line).map_err(io)?;
        if range
            .end_tick
            .is_some_and(|end| chunk.t.last().is_some_and(|&t| t >= end))
        {
            break;
        }
    }
    Ok(E2vidSummary {
        events,
        zero_tick: zero,
    })
}

/// Writes the events of `source` in `range` as E2VID text to `dest` (atomically).
pub fn export_e2vid_text<S: EventSource>(
    source: &mut S,
    range: E2vidRange,
    dest: &Path,
) -> Result<E2vidSummary, FramesError> {
    let mut result = None;
    let mut failure = None;
    eventlab_core::atomic::write_with(dest, |w| match write_text(source, range, w) {
        Ok(s) => {
            result = Some(s);
            Ok(())
        }
        Err(e) => {
            failure = Some(e);
            Err(std::io::Error::other("export failed"))
        }
    })
    .map_err(|e| failure.take().unwrap_or(FramesError::Atomic(e)))?;
    result.ok_or_else(|| FramesError::Export {
        path: dest.to_path_buf(),
        reason: "nothing written".into(),
    })
}

/// Writes the same text inside `dest` (a `.zip` with one deflated entry named after
/// `dest` with the extension `.txt`), atomically.
pub fn export_e2vid_zip<S: EventSource>(
    source: &mut S,
    range: E2vidRange,
    dest: &Path,
) -> Result<E2vidSummary, FramesError> {
    let entry = dest
        .with_extension("txt")
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "events.txt".into());
    let tmp = eventlab_core::atomic::TempPath::beside(dest)?;
    let zerr = |e: zip::result::ZipError| FramesError::Export {
        path: dest.to_path_buf(),
        reason: e.to_string(),
    };
    let file = std::fs::File::create(tmp.path()).map_err(|e| FramesError::io(tmp.path(), e))?;
    let mut zip = zip::ZipWriter::new(std::io::BufWriter::new(file));
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .compression_level(Some(1))
        .large_file(true);
    zip.start_file(entry, options).map_err(zerr)?;
    let summary = write_text(source, range, &mut zip)?;
    let mut inner = zip.finish().map_err(zerr)?;
    inner.flush().map_err(|e| FramesError::io(dest, e))?;
    drop(inner);
    tmp.persist()?;
    Ok(summary)
}
