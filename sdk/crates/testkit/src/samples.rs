//! The real sample recordings, for plugin tests that build stand-ins from them.
//!
//! Why here: every dataset plugin's tests build a stand-in of its dataset's published files
//! from a real recording in `shared/data/samples` (real pixels, real timing), and each had its
//! own copy of "find the samples folder, read a whole recording, move it onto the dataset's
//! clock". One copy keeps the rules the same for all of them: the folder is `EVENTLAB_SAMPLES`
//! where set, else `shared/data/samples` beside the workspace, and a missing folder fails the
//! test with a message that says so (a test must not pass silently without its data).
//!
//! The kit does not decode recordings itself (that would pull every decoder of
//! eventlab-formats into each plugin's tests): the caller hands [`read`] the opener it already
//! depends on, or opens the file and hands the [`EventSource`] to [`collect`]. What the kit
//! does keep is each recording's event count from SOURCES.md ([`Recording`]), so a stand-in
//! built from a truncated or wrongly decoded sample fails where it is read.

use std::ffi::OsString;
use std::fmt::Debug;
use std::path::{Path, PathBuf};

use eventlab_core::{EventChunk, EventSource};

/// How many events [`collect`] asks its source for at a time.
const CHUNK: usize = 1 << 16;

/// Multiply microsecond ticks by this in [`retime`] to get nanoseconds.
pub const US_TO_NS: i64 = 1_000;

/// One recording of the samples folder and its event count as SOURCES.md gives it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Recording {
    /// Path inside the samples folder.
    pub path: &'static str,
    /// DVS events in it (SOURCES.md).
    pub events: usize,
}

/// The DAVIS346 recording (346x260, µs stamps, 2.36 s).
pub const DAVIS346_AEDAT4: Recording = Recording {
    path: "aedat4/davis346.aedat4",
    events: 78_830,
};

/// The DVXplorer recording (320x240, µs stamps, 0.59 s).
pub const DVXPLORER_AEDAT4: Recording = Recording {
    path: "aedat4/dvxplorer_320x240.aedat4",
    events: 111_954,
};

/// Every event of `recording`, opened by `open` (for example `eventlab_formats::open` with
/// default options), in the recording's own unit.
///
/// # Panics
/// When the samples folder is missing ([`samples_dir`]), the file does not open or decode
/// (naming it), or it holds another number of events than SOURCES.md says.
pub fn read<S, E>(recording: &Recording, open: impl FnOnce(&Path) -> Result<S, E>) -> EventChunk
where
    S: EventSource,
    E: Debug,
{
    let path = samples_dir().join(recording.path);
    let mut source =
        open(&path).unwrap_or_else(|e| panic!("cannot open {}: {e:?}", path.display()));
    let all =
        collect(&mut source).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    assert_eq!(
        all.len(),
        recording.events,
        "{} holds another number of events than SOURCES.md gives",
        path.display()
    );
    all
}

/// The sample recordings folder: `EVENTLAB_SAMPLES` where set, else `shared/data/samples`
/// beside the workspace root.
///
/// # Panics
/// When the folder does not exist, with a message naming the path and the variable.
pub fn samples_dir() -> PathBuf {
    let dir = resolve(std::env::var_os("EVENTLAB_SAMPLES"));
    assert!(
        dir.is_dir(),
        "sample recordings not found at {} (set EVENTLAB_SAMPLES to the samples folder)",
        dir.display()
    );
    dir
}

/// The folder named by `env_value` (the variable's value), else the default beside the
/// workspace: this crate sits at `<root>/sdk/crates/testkit`, the samples at
/// `<root>/../shared/data/samples`.
fn resolve(env_value: Option<OsString>) -> PathBuf {
    match env_value {
        Some(d) => PathBuf::from(d),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../../shared/data/samples"),
    }
}

/// Reads every remaining event of `source` into one chunk, in the source's own unit.
pub fn collect<S: EventSource>(source: &mut S) -> Result<EventChunk, S::Error> {
    let expected = source.info().n_events.unwrap_or(0);
    let mut all = EventChunk::with_capacity(usize::try_from(expected).unwrap_or(0));
    let mut chunk = EventChunk::default();
    while source.next_chunk(&mut chunk, CHUNK)? {
        all.extend_from(&chunk);
    }
    Ok(all)
}

/// Moves `chunk` onto another clock: the first event lands at `first_tick` and every gap is
/// multiplied by `scale` (for example [`US_TO_NS`] for a µs recording on a ns clock).
/// An empty chunk is left as it is.
///
/// # Panics
/// When a retimed stamp does not fit in an `i64` (a wrong clock in the test itself).
pub fn retime(chunk: &mut EventChunk, first_tick: i64, scale: i64) {
    let Some(&t0) = chunk.t.first() else {
        return;
    };
    for t in &mut chunk.t {
        let moved = (*t - t0)
            .checked_mul(scale)
            .and_then(|d| d.checked_add(first_tick));
        *t = moved.unwrap_or_else(|| {
            panic!("retiming {t} (first {t0}) to start at {first_tick} with scale {scale} overflows i64")
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use eventlab_core::{MemorySource, TimeUnit};

    fn chunk(ts: &[i64]) -> EventChunk {
        let mut c = EventChunk::default();
        for (i, &t) in ts.iter().enumerate() {
            c.push(t, (i % 346) as u16, (i % 260) as u16, (i % 2) as u8);
        }
        c
    }

    #[test]
    fn the_default_folder_is_beside_the_workspace_and_the_variable_wins() {
        let default = resolve(None);
        let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../..");
        assert_eq!(
            default.canonicalize().unwrap(),
            root.join("../shared/data/samples").canonicalize().unwrap()
        );
        assert!(
            default.join("SOURCES.md").is_file(),
            "{}",
            default.display()
        );
        assert_eq!(
            resolve(Some("/elsewhere/samples".into())),
            PathBuf::from("/elsewhere/samples")
        );
    }

    #[test]
    fn read_checks_the_count_from_sources_md() {
        let opened = std::cell::Cell::new(None);
        let events = chunk(&(0..78_830).collect::<Vec<_>>());
        let all = read(&DAVIS346_AEDAT4, |p| {
            opened.set(Some(p.to_path_buf()));
            Ok::<_, String>(MemorySource::new(events.clone(), TimeUnit::Us, None))
        });
        assert_eq!(all, events);
        assert_eq!(
            opened.take().unwrap(),
            samples_dir().join("aedat4/davis346.aedat4")
        );
        assert!(samples_dir().join(DVXPLORER_AEDAT4.path).is_file());
    }

    #[test]
    #[should_panic(expected = "another number of events than SOURCES.md")]
    fn read_refuses_a_short_recording() {
        read(&DAVIS346_AEDAT4, |_| {
            Ok::<_, String>(MemorySource::new(chunk(&[1, 2]), TimeUnit::Us, None))
        });
    }

    #[test]
    #[should_panic(expected = "cannot open")]
    fn read_names_a_file_that_does_not_open() {
        read(&DAVIS346_AEDAT4, |_| Err::<MemorySource, _>("bad magic"));
    }

    #[test]
    fn collect_reads_every_chunk_in_order() {
        let events = chunk(&(0..(2 * CHUNK as i64 + 7)).collect::<Vec<_>>());
        let mut src = MemorySource::new(events.clone(), TimeUnit::Us, None);
        let all = collect(&mut src).unwrap();
        assert_eq!(all, events);
        assert!(collect(&mut src).unwrap().is_empty(), "nothing is left");
    }

    #[test]
    fn retime_shifts_the_first_event_and_scales_the_gaps() {
        let mut c = chunk(&[1_000_005, 1_000_006, 1_000_010]);
        retime(&mut c, 7_000_000_000, US_TO_NS);
        assert_eq!(c.t, [7_000_000_000, 7_000_001_000, 7_000_005_000]);
        assert_eq!(
            (c.x, c.y),
            (vec![0, 1, 2], vec![0, 1, 2]),
            "pixels are untouched"
        );
        let mut back = chunk(&[50, 60]);
        retime(&mut back, -5, 1);
        assert_eq!(back.t, [-5, 5]);
        let mut empty = EventChunk::default();
        retime(&mut empty, 9, 1000);
        assert!(empty.is_empty());
    }

    #[test]
    #[should_panic(expected = "overflows i64")]
    fn retime_refuses_to_wrap() {
        retime(&mut chunk(&[0, i64::MAX / 2]), 0, 1000);
    }
}
