//! `DirectColumns` on compressed files (`EventReader::direct_compressed_columns`): reads of
//! any range, inside a chunk, across chunks, through the short last chunk, equal the
//! reader's own reads; which files get which handle; a corrupt chunk is named.

mod common;

use common::{meta, random_stream};
use eventlab_core::{EventChunk, EventSource, SensorSize, TimeUnit};
use eventlab_events::{Compression, EventReader, StandardWriter, WriteOptions};
use std::path::{Path, PathBuf};

const SENSOR: SensorSize = SensorSize::new(64, 48);

fn write(
    dir: &Path,
    name: &str,
    ev: &EventChunk,
    compression: Compression,
    chunk: usize,
) -> PathBuf {
    let path = dir.join(name);
    let options = WriteOptions {
        compression,
        chunk_events: chunk,
    };
    let mut w = StandardWriter::create_with(&path, &meta(SENSOR, TimeUnit::Us), &options).unwrap();
    w.append(ev).unwrap();
    w.finish().unwrap();
    path
}

#[test]
fn compressed_reads_of_any_range_equal_the_readers() {
    let dir = tempfile::tempdir().unwrap();
    let n = 25_000u64;
    let ev = random_stream(3, n as usize, SENSOR);
    let file = write(
        dir.path(),
        "gz.h5",
        &ev,
        Compression::Deflate { level: 2 },
        1_000,
    );
    let mut reader = EventReader::open(&file).unwrap();
    reader.set_stream_checks(false);
    assert!(
        reader.direct_columns().is_none(),
        "compressed files have no plain handle"
    );
    let direct = reader
        .direct_compressed_columns()
        .expect("a compressed handle");
    assert!(direct.is_compressed());
    assert_eq!(direct.chunk_len(), Some(1_000));
    assert_eq!(direct.events(), 0..n);
    let ranges = [
        0..1_000,      // one whole chunk
        1_000..3_000,  // two whole chunks
        10..20,        // inside a chunk
        999..1_001,    // across a boundary
        4_321..17_777, // partial, whole, partial
        24_000..n,     // the last chunk
        n - 1..n,      // the last event
        7_000..7_000,  // empty
    ];
    for r in ranges {
        let want = reader.read_range(r.clone()).unwrap();
        let mut got = EventChunk::default();
        direct.read(r.clone(), &mut got).unwrap();
        assert_eq!(got, want, "{r:?}");
        let mut t = Vec::new();
        direct.read_times(r.clone(), &mut t).unwrap();
        assert_eq!(t, want.t, "{r:?}");
    }
    assert_eq!(direct.timestamp(12_345).unwrap(), ev.t[12_345]);
    // From a reader that has handed out some events: the handle covers the rest.
    let mut chunk = EventChunk::default();
    reader.next_chunk(&mut chunk, 2_500).unwrap();
    let rest = reader.direct_compressed_columns().unwrap();
    assert_eq!(rest.events(), 2_500..n);
    let mut got = EventChunk::default();
    rest.read(2_500..n, &mut got).unwrap();
    assert_eq!(got.t[..], ev.t[2_500..]);
}

#[test]
fn plain_files_and_unevenly_chunked_files_get_no_compressed_handle() {
    let dir = tempfile::tempdir().unwrap();
    let ev = random_stream(5, 5_000, SENSOR);
    let plain = write(dir.path(), "plain.h5", &ev, Compression::None, 1_000);
    let mut reader = EventReader::open(&plain).unwrap();
    assert!(reader.direct_compressed_columns().is_none());
    assert!(reader.direct_columns().is_some());
    // Columns chunked differently (an Event-LAB layout written by hand): no common chunk,
    // so no compressed handle (each read would decode chunks several times).
    let uneven = dir.path().join("uneven.h5");
    {
        let f = hdf5::File::create(&uneven).unwrap();
        f.create_group("events").unwrap();
        let t0 = ev.t[0];
        let t_ns: Vec<u64> = ev.t.iter().map(|&t| (t - t0) as u64 * 1000).collect();
        let p: Vec<bool> = ev.p.iter().map(|&p| p == 1).collect();
        let gz = |c: usize| f.new_dataset_builder().chunk(c).deflate(1);
        gz(1_000).with_data(&ev.x).create("events/x").unwrap();
        gz(1_000).with_data(&ev.y).create("events/y").unwrap();
        gz(2_000).with_data(&t_ns).create("events/t").unwrap();
        gz(1_000).with_data(&p).create("events/p").unwrap();
    }
    let mut mapping = eventlab_events::LayoutMapping::eventlab_v0();
    mapping.sensor = Some(SENSOR);
    let mut reader = EventReader::open_with(&uneven, &mapping).unwrap();
    assert!(reader.direct_compressed_columns().is_none());
}

#[test]
fn a_corrupt_compressed_chunk_is_named_with_its_dataset_and_offset() {
    use std::os::unix::fs::FileExt;
    let dir = tempfile::tempdir().unwrap();
    let ev = random_stream(7, 10_000, SENSOR);
    let file = write(
        dir.path(),
        "bad.h5",
        &ev,
        Compression::Deflate { level: 2 },
        1_000,
    );
    let mut reader = EventReader::open(&file).unwrap();
    let direct = reader.direct_compressed_columns().unwrap();
    let info = {
        let f = hdf5::File::open(&file).unwrap();
        let ds = f.dataset("events/y").unwrap();
        (0..ds.num_chunks().unwrap())
            .map(|i| ds.chunk_info(i).unwrap())
            .find(|c| c.offset[0] == 3_000)
            .unwrap()
    };
    let garbage = vec![0xA5u8; info.size as usize];
    std::fs::OpenOptions::new()
        .write(true)
        .open(&file)
        .unwrap()
        .write_all_at(&garbage, info.addr)
        .unwrap();
    let mut got = EventChunk::default();
    direct.read(0..2_999, &mut got).unwrap();
    let e = direct.read(2_500..3_500, &mut got).unwrap_err().to_string();
    assert!(e.contains("bad.h5"), "{e}");
    assert!(e.contains("/events/y") || e.contains("events/y"), "{e}");
    assert!(e.contains(&info.addr.to_string()), "{e}");
}

/// LZF gives up on data it cannot shrink, and libhdf5 then stores the chunk raw with the
/// filter marked skipped in the chunk's mask: direct reads honour the mask.
#[test]
fn chunks_stored_with_a_skipped_filter_read_the_same() {
    let dir = tempfile::tempdir().unwrap();
    let ev = random_stream(11, 2_000, SENSOR);
    let path = dir.path().join("lzf.h5");
    {
        let f = hdf5::File::create(&path).unwrap();
        f.create_group("events").unwrap();
        // Rising timestamps whose five low bytes are noise, in chunks of 8 (64 bytes): LZF
        // finds no three equal bytes to refer back to, so it cannot shrink such a chunk.
        let mut s = 0x9E37_79B9_7F4A_7C15u64;
        let t_ns: Vec<u64> = (0..ev.len() as u64)
            .map(|i| {
                s ^= s << 13;
                s ^= s >> 7;
                s ^= s << 17;
                (i << 40) | (s & 0xFF_FFFF_FFFF)
            })
            .collect();
        let p: Vec<bool> = ev.p.iter().map(|&p| p == 1).collect();
        let lzf = || f.new_dataset_builder().chunk(8).lzf();
        lzf().with_data(&ev.x).create("events/x").unwrap();
        lzf().with_data(&ev.y).create("events/y").unwrap();
        lzf().with_data(&t_ns).create("events/t").unwrap();
        lzf().with_data(&p).create("events/p").unwrap();
    }
    let skipped = {
        let f = hdf5::File::open(&path).unwrap();
        let ds = f.dataset("events/t").unwrap();
        (0..ds.num_chunks().unwrap())
            .filter(|&i| ds.chunk_info(i).unwrap().filter_mask != 0)
            .count()
    };
    assert!(skipped > 0, "no chunk was stored with its filter skipped");
    let mut mapping = eventlab_events::LayoutMapping::eventlab_v0();
    mapping.sensor = Some(SENSOR);
    let mut reader = EventReader::open_with(&path, &mapping).unwrap();
    reader.set_stream_checks(false);
    let direct = reader
        .direct_compressed_columns()
        .expect("a compressed handle");
    let want = reader.read_range(0..ev.len() as u64).unwrap();
    let mut got = EventChunk::default();
    direct.read(0..ev.len() as u64, &mut got).unwrap();
    assert_eq!(got, want);
}
