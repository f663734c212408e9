//! Shared test helpers: the sample folder and whole-stream summaries.
#![allow(dead_code)]

use eventlab_core::{EventChunk, EventSource};
use std::path::PathBuf;

/// The real sample recordings (`EVENTLAB_SAMPLES`, else `../shared/data/samples` beside the
/// project). Panics with a clear message when absent: these tests must not pass silently.
pub fn samples() -> PathBuf {
    let dir = match std::env::var_os("EVENTLAB_SAMPLES") {
        Some(d) => PathBuf::from(d),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../../shared/data/samples"),
    };
    assert!(
        dir.join("SOURCES.md").is_file(),
        "sample recordings not found at {} (set EVENTLAB_SAMPLES to the folder holding SOURCES.md)",
        dir.display()
    );
    dir
}

/// Count, first/last timestamp, ON count and the number of backwards steps of a stream,
/// computed independently of the readers' own stats.
#[derive(Debug, Default, Clone, PartialEq, Eq)]
pub struct Summary {
    pub n: u64,
    pub first: Option<i64>,
    pub last: Option<i64>,
    pub on: u64,
    pub min_x: u16,
    pub max_x: u16,
    pub min_y: u16,
    pub max_y: u16,
}

pub fn summarize<S: EventSource>(src: &mut S, chunk: usize) -> Result<Summary, S::Error> {
    let mut s = Summary {
        min_x: u16::MAX,
        min_y: u16::MAX,
        ..Default::default()
    };
    let mut buf = EventChunk::default();
    while src.next_chunk(&mut buf, chunk)? {
        assert!(buf.is_consistent());
        assert!(buf.len() <= chunk.max(1), "chunk larger than requested");
        if s.first.is_none() {
            s.first = buf.t.first().copied();
        }
        s.last = buf.t.last().copied();
        s.n += buf.len() as u64;
        s.on += buf.p.iter().filter(|&&p| p == 1).count() as u64;
        for i in 0..buf.len() {
            assert!(buf.p[i] <= 1);
            s.min_x = s.min_x.min(buf.x[i]);
            s.max_x = s.max_x.max(buf.x[i]);
            s.min_y = s.min_y.min(buf.y[i]);
            s.max_y = s.max_y.max(buf.y[i]);
        }
    }
    Ok(s)
}

/// Every event of a stream in one chunk.
pub fn read_all<S: EventSource>(src: &mut S) -> Result<EventChunk, S::Error> {
    let mut all = EventChunk::default();
    let mut buf = EventChunk::default();
    while src.next_chunk(&mut buf, 4096)? {
        all.extend_from(&buf);
    }
    Ok(all)
}
