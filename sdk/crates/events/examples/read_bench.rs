//! Read throughput of the standard event file against its peers, in one process.
//!
//! Generates a synthetic recording (seeded; default 20M events), times writing it with
//! `StandardWriter` against libhdf5 compressing the same datasets itself, then times, on
//! the written file:
//! - `EventReader` streaming it (what the frame builders do);
//! - a plain libhdf5 read of the same four datasets (`read_raw`, libhdf5's own serial
//!   decompression under hdf5-metno's global lock), as h5py would;
//! - the floor: the compressed chunk bytes read from the file plus inflating them on all
//!   cores (no unshuffle, no conversion, no checks), i.e. the I/O + decompression cost.
//!
//! Run: `cargo run --release -p eventlab-events --example read_bench -- [N_EVENTS] [none|deflate]`
//! Each measurement is the best of 3 runs (warm page cache).

use eventlab_core::{EventChunk, EventSource, SensorSize, TimeUnit};
use eventlab_events::{Compression, EventFileMeta, EventReader, StandardWriter, WriteOptions};
use rand::{Rng, SeedableRng};
use rayon::prelude::*;
use std::io::{Read, Seek, SeekFrom};
use std::time::Instant;

const SEED: u64 = 20261214;

fn best_of<T>(runs: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..runs {
        let start = Instant::now();
        let v = f();
        best = best.min(start.elapsed().as_secs_f64());
        out = Some(v);
    }
    (best, out.expect("at least one run"))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args
        .get(1)
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(20_000_000);
    let compression = match args.get(2).map(String::as_str) {
        Some("none") => Compression::None,
        _ => Compression::Deflate { level: 4 },
    };
    let sensor = SensorSize::new(640, 480);
    let dir = tempfile::tempdir()?;
    let path = dir.path().join("bench.h5");
    println!(
        "read_bench: {n} events, {compression:?}, seed {SEED}, {} rayon threads",
        rayon::current_num_threads()
    );

    // A DVXplorer-like stream: ~1 Mev/s, timestamps in ns with ties, random pixels.
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(SEED);
    let meta = EventFileMeta {
        time_unit: TimeUnit::Ns,
        sensor,
        camera: "synthetic".into(),
        source_file: String::new(),
        source_sha256: String::new(),
    };
    let options = WriteOptions {
        compression,
        ..WriteOptions::default()
    };
    let gen_start = Instant::now();
    let mut events = EventChunk::with_capacity(n);
    let mut t: i64 = 1_600_000_000_000_000_000;
    for _ in 0..n {
        t += rng.gen_range(0..2000);
        events.push(
            t,
            rng.gen_range(0..640),
            rng.gen_range(0..480),
            rng.gen_range(0..2),
        );
    }
    println!("generate: {:.2} s", gen_start.elapsed().as_secs_f64());

    // Writing: StandardWriter (parallel shuffle+deflate, raw chunk writes) in 1M-event
    // appends, against libhdf5 compressing the same datasets itself.
    let write_start = Instant::now();
    let mut writer = StandardWriter::create_with(&path, &meta, &options)?;
    let mut i = 0;
    while i < n {
        let j = (i + (1 << 20)).min(n);
        writer.append(&events.slice(i..j))?;
        i = j;
    }
    writer.finish()?;
    let write_s = write_start.elapsed().as_secs_f64();
    let plain_path = dir.path().join("plain.h5");
    let plain_write_start = Instant::now();
    {
        let f = hdf5::File::create(&plain_path)?;
        let builder = || {
            let b = f.new_dataset_builder().chunk(options.chunk_events);
            match compression {
                Compression::None => b,
                Compression::Deflate { level } => b.shuffle().deflate(level),
            }
        };
        builder().with_data(&events.t).create("t")?;
        builder().with_data(&events.x).create("x")?;
        builder().with_data(&events.y).create("y")?;
        builder().with_data(&events.p).create("p")?;
    }
    let plain_write_s = plain_write_start.elapsed().as_secs_f64();
    drop(events);
    let bytes = std::fs::metadata(&path)?.len();
    println!(
        "StandardWriter     : {write_s:.3} s  {:>7.1} Mev/s, file {:.1} MB ({:.2} bytes/event)",
        n as f64 / write_s / 1e6,
        bytes as f64 / 1e6,
        bytes as f64 / n as f64
    );
    println!(
        "plain libhdf5 write: {plain_write_s:.3} s  {:>7.1} Mev/s  (StandardWriter {:.2}x faster)",
        n as f64 / plain_write_s / 1e6,
        plain_write_s / write_s
    );

    // 1. EventReader streaming.
    let (reader_s, checksum) = best_of(3, || -> Result<i64, eventlab_events::EventsError> {
        let mut r = EventReader::open(&path)?;
        let mut buf = EventChunk::default();
        let mut sum = 0i64;
        while r.next_chunk(&mut buf, 1 << 20)? {
            sum = sum
                .wrapping_add(buf.t[buf.len() - 1])
                .wrapping_add(buf.x.len() as i64);
        }
        Ok(sum)
    });
    checksum?;

    // 2. Plain libhdf5 read of the four datasets.
    let (plain_s, plain_n) = best_of(3, || -> hdf5::Result<usize> {
        let f = hdf5::File::open(&path)?;
        let t: Vec<i64> = f.dataset("events/t")?.read_raw()?;
        let x: Vec<u16> = f.dataset("events/x")?.read_raw()?;
        let y: Vec<u16> = f.dataset("events/y")?.read_raw()?;
        let p: Vec<u8> = f.dataset("events/p")?.read_raw()?;
        Ok(t.len() + x.len() + y.len() + p.len())
    });
    plain_n?;

    // 3. Floor: raw chunk bytes from the file + parallel inflate.
    let (floor_s, floor_bytes) = best_of(3, || -> Result<usize, Box<dyn std::error::Error>> {
        let f = hdf5::File::open(&path)?;
        let mut spans = Vec::new();
        for name in ["events/t", "events/x", "events/y", "events/p"] {
            let ds = f.dataset(name)?;
            let elem = ds.dtype()?.size();
            let chunk_len = ds.chunk().and_then(|c| c.first().copied()).unwrap_or(0);
            for i in 0..ds.num_chunks().unwrap_or(0) {
                let info = ds.chunk_info(i).ok_or("no chunk info")?;
                spans.push((info.addr, info.size as usize, chunk_len * elem));
            }
        }
        let mut file = std::fs::File::open(&path)?;
        let mut raw = Vec::with_capacity(spans.len());
        for &(addr, size, out) in &spans {
            let mut buf = vec![0u8; size];
            file.seek(SeekFrom::Start(addr))?;
            file.read_exact(&mut buf)?;
            raw.push((buf, out));
        }
        let total: usize = raw
            .par_iter()
            .map(|(buf, out)| {
                if matches!(compression, Compression::None) {
                    return buf.len();
                }
                let mut dst = vec![0u8; *out];
                let mut d = flate2::Decompress::new(true);
                let _ = d.decompress(buf, &mut dst, flate2::FlushDecompress::Finish);
                d.total_out() as usize
            })
            .sum();
        Ok(total)
    });
    floor_bytes.map_err(|e| e.to_string())?;

    let rate = |s: f64| n as f64 / s / 1e6;
    println!(
        "EventReader stream : {reader_s:.3} s  {:>7.1} Mev/s",
        rate(reader_s)
    );
    println!(
        "plain libhdf5 read : {plain_s:.3} s  {:>7.1} Mev/s",
        rate(plain_s)
    );
    println!(
        "I/O+inflate floor  : {floor_s:.3} s  {:>7.1} Mev/s",
        rate(floor_s)
    );
    println!(
        "EventReader vs plain: {:.2}x faster; EventReader / floor time: {:.2}",
        plain_s / reader_s,
        reader_s / floor_s
    );
    Ok(())
}
