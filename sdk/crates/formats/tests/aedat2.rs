//! AEDAT 2.0 (jAER): files built here by a hand-written encoder (from the format
//! description, sharing no code with the reader) must decode to exactly the events put in;
//! damaged ones must fail clearly, naming the file and the byte offset.
//!
//! No real AEDAT 2.0 recording is among the samples (/work/shared/data/samples has none),
//! so these synthetic files are the only check of this reader.

mod support;

use eventlab_core::{EventChunk, EventSource, SensorSize};
use eventlab_formats::{
    detect_format, open, Aedat2Layout, Aedat2Reader, Format, FormatError, FormatReader,
    OpenOptions, TimeOrder,
};
use std::path::{Path, PathBuf};
use support::read_all;

const DAVIS346: &str = "eu.seebetter.ini.chips.davis.Davis346red";
const DVS128: &str = "ch.unizh.ini.jaer.chip.retina.DVS128";

/// SplitMix64, so every generated file is reproducible from its seed.
struct SplitMix(u64);
impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
}

/// The encoder: a jAER-style header and big-endian (address, timestamp) records.
struct Jaer {
    bytes: Vec<u8>,
    records: usize,
}

impl Jaer {
    fn new(chip: Option<&str>) -> Self {
        let mut h = String::from("#!AER-DAT2.0\r\n# This is a raw AE data file - do not edit\r\n");
        h.push_str("# Data format is int32 address, int32 timestamp (8 bytes total), repeated for each event\r\n");
        h.push_str("# Timestamps tick is 1 us\r\n# created Mon Dec 14 19:00:00 UTC 2026\r\n");
        if let Some(c) = chip {
            h.push_str(&format!("# AEChip: {c}\r\n"));
        }
        Self {
            bytes: h.into_bytes(),
            records: 0,
        }
    }
    fn header_len(chip: Option<&str>) -> u64 {
        Jaer::new(chip).bytes.len() as u64
    }
    /// One record; `t` is the true time, stored as jAER does: its low 32 bits, signed.
    fn record(&mut self, address: u32, t: i64) {
        self.bytes.extend_from_slice(&address.to_be_bytes());
        self.bytes
            .extend_from_slice(&((t as u64 & 0xFFFF_FFFF) as u32 as i32).to_be_bytes());
        self.records += 1;
    }
    /// A DAVIS346 DVS event at image pixel (x, y) (top-left origin): jAER's raw pixel is
    /// mirrored on both axes.
    fn davis(&mut self, x: u32, y: u32, p: u32, t: i64) {
        let (rx, ry) = (345 - x, 259 - y);
        self.record((ry << 22) | (rx << 12) | (p << 11), t);
    }
    /// A DVS128 event at image pixel (x, y); the raw polarity bit is 1 for OFF.
    fn dvs128(&mut self, x: u32, y: u32, p: u32, t: i64) {
        let (rx, ry) = (127 - x, 127 - y);
        self.record((ry << 8) | (rx << 1) | (1 - p), t);
    }
    fn write(&self, dir: &Path, name: &str) -> PathBuf {
        let p = dir.join(name);
        std::fs::write(&p, &self.bytes).unwrap();
        p
    }
}

/// Known events plus interleaved APS samples, IMU words and external-input events.
struct Recording {
    file: Jaer,
    events: EventChunk,
    aps_imu: u64,
    special: u64,
}

fn davis_recording(seed: u64, n: usize, t0: i64) -> Recording {
    let mut rng = SplitMix(seed);
    let mut file = Jaer::new(Some(DAVIS346));
    let mut events = EventChunk::default();
    let (mut aps_imu, mut special) = (0, 0);
    let mut t = t0;
    // The first record starts with the byte '#' (raw y 141 → image y 118), which a
    // "every # line is header" reader would swallow.
    file.davis(10, 259 - 141, 1, t);
    events.push(t, 10, 118, 1);
    while events.len() < n {
        t += rng.below(120) as i64;
        match rng.below(10) {
            0 => {
                // APS ADC sample: bit 31, readout type and ADC value in the low bits.
                file.record(0x8000_0000 | (rng.next() as u32 & 0x7FFF_FFFF), t);
                aps_imu += 1;
            }
            1 if rng.below(4) == 0 => {
                // IMU sample word (bit 31, type bits 11–10 = 3).
                file.record(0x8000_0C00 | (rng.next() as u32 & 0x7FFF_F000), t);
                aps_imu += 1;
            }
            2 if rng.below(8) == 0 => {
                file.record(1 << 10, t); // external input event
                special += 1;
            }
            _ => {
                let (x, y, p) = (
                    rng.below(346) as u32,
                    rng.below(260) as u32,
                    rng.below(2) as u32,
                );
                file.davis(x, y, p, t);
                events.push(t, x as u16, y as u16, p as u8);
            }
        }
    }
    Recording {
        file,
        events,
        aps_imu,
        special,
    }
}

fn read_with(path: &Path, opts: &OpenOptions, chunk: usize) -> Result<EventChunk, FormatError> {
    let mut r = open(path, opts)?;
    let mut all = EventChunk::default();
    let mut buf = EventChunk::default();
    while r.next_chunk(&mut buf, chunk)? {
        assert!(buf.len() <= chunk.max(1), "chunk larger than asked for");
        all.extend_from(&buf);
    }
    Ok(all)
}

fn expect_err(path: &Path, opts: &OpenOptions) -> (FormatError, String) {
    match read_with(path, opts, 4096) {
        Ok(c) => panic!(
            "{} decoded {} events without error",
            path.display(),
            c.len()
        ),
        Err(e) => {
            let msg = e.to_string();
            let name = path.file_name().unwrap().to_string_lossy().into_owned();
            assert!(msg.contains(&name), "error does not name the file: {msg}");
            (e, msg)
        }
    }
}

#[test]
fn davis346_round_trip_skips_aps_imu_and_special() {
    let dir = tempfile::tempdir().unwrap();
    let rec = davis_recording(7, 30_000, 1_000);
    let path = rec.file.write(dir.path(), "c_h_qry.aedat");
    assert_eq!(detect_format(&path).unwrap(), Format::Aedat2);
    assert!(
        rec.aps_imu > 1000 && rec.special > 10,
        "the file mixes in non-DVS words"
    );
    for chunk in [1, 777, 8192, 1 << 20] {
        let got = read_with(&path, &OpenOptions::new(), chunk).unwrap();
        assert_eq!(got.len(), rec.events.len(), "chunk {chunk}");
        assert_eq!(got, rec.events, "chunk {chunk}");
    }
    let mut r = Aedat2Reader::open(&path, &OpenOptions::new()).unwrap();
    assert_eq!(r.info().sensor, Some(SensorSize::new(346, 260)));
    assert_eq!(r.layout(), Aedat2Layout::Davis);
    assert_eq!(r.header().chip_class.as_deref(), Some(DAVIS346));
    assert_eq!(r.header().len, Jaer::header_len(Some(DAVIS346)));
    let all = read_all(&mut r).unwrap();
    assert_eq!(all.t.first(), Some(&1_000));
    assert_eq!(all.t.last(), rec.events.t.last());
    assert_eq!(r.skipped_aps_imu(), rec.aps_imu);
    assert_eq!(r.skipped_special(), rec.special);
    assert_eq!(r.stats().skipped_records, rec.aps_imu + rec.special);
    assert_eq!(r.stats().events, rec.events.len() as u64);
    assert_eq!(r.wraps(), 0);
    assert_eq!(r.format(), Format::Aedat2);
    // Orientation: the raw corner (345, 259) is the image's top-left pixel.
    let mut f = Jaer::new(Some(DAVIS346));
    f.record((259 << 22) | (345 << 12) | (1 << 11), 5);
    f.record(0, 6);
    let p = f.write(dir.path(), "corners.aedat");
    let got = read_with(&p, &OpenOptions::new(), 16).unwrap();
    assert_eq!(
        (got.x, got.y, got.p),
        (vec![0, 345], vec![0, 259], vec![1, 0])
    );
}

#[test]
fn dvs128_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let mut rng = SplitMix(128);
    let mut file = Jaer::new(Some(DVS128));
    let mut events = EventChunk::default();
    let mut special = 0;
    let mut t = 0i64;
    for i in 0..20_000 {
        t += rng.below(50) as i64;
        if i % 97 == 0 {
            file.record(0x8000, t); // sync event
            special += 1;
            continue;
        }
        let (x, y, p) = (
            rng.below(128) as u32,
            rng.below(128) as u32,
            rng.below(2) as u32,
        );
        file.dvs128(x, y, p, t);
        events.push(t, x as u16, y as u16, p as u8);
    }
    let path = file.write(dir.path(), "dvs128.aedat");
    let mut r = Aedat2Reader::open(&path, &OpenOptions::new()).unwrap();
    assert_eq!(r.info().sensor, Some(SensorSize::new(128, 128)));
    assert_eq!(r.layout(), Aedat2Layout::Dvs128);
    let got = read_all(&mut r).unwrap();
    assert_eq!(got, events);
    assert_eq!(r.skipped_special(), special);
    assert_eq!(r.skipped_aps_imu(), 0);
    let ons = got.p.iter().filter(|&&p| p == 1).count();
    assert!(
        ons > 9_000 && ons < 11_000,
        "both polarities present: {ons}"
    );
}

#[test]
fn the_32_bit_clock_is_unwrapped() {
    let dir = tempfile::tempdir().unwrap();
    let mut file = Jaer::new(Some(DAVIS346));
    // Across 2^31 (the stored int32 turns negative), then across 2^32 (it passes -1 to
    // 0), then across 2^33: true times up to 9.3e9 µs (2.6 h).
    let mut times = vec![(1i64 << 31) - 10, (1 << 31) - 1, 1 << 31, (1 << 31) + 5];
    while *times.last().unwrap() < 9_300_000_000 {
        let next = times.last().unwrap() + 300_000_000;
        times.push(next);
    }
    times.extend([(1 << 33) + 1_000_000_000, (1 << 33) + 1_000_000_001]);
    times.sort();
    for (i, &t) in times.iter().enumerate() {
        file.davis((i % 346) as u32, 0, 1, t);
        if i % 3 == 0 {
            file.record(0x8000_0000, 0); // an APS word with a bogus stamp fakes no wrap
        }
    }
    let path = file.write(dir.path(), "wrap.aedat");
    let mut r = Aedat2Reader::open(&path, &OpenOptions::new()).unwrap();
    let got = read_all(&mut r).unwrap();
    assert_eq!(got.t, times);
    assert_eq!(r.wraps(), 2);
    assert_eq!(r.stats().backwards, 0);
}

#[test]
fn a_31_bit_clock_is_unwrapped_too() {
    // libcaer-style writers keep 31 bits: 2^31-1 is followed by 0.
    let dir = tempfile::tempdir().unwrap();
    let mut file = Jaer::new(Some(DAVIS346));
    let mut times = Vec::new();
    for centre in [1i64 << 31, 1 << 32, 3 << 31] {
        times.extend((0..20).map(|k| centre - 1000 + 100 * k));
    }
    times.push((3 << 31) + 60_000_000);
    for &t in &times {
        // Stored as the low 31 bits.
        file.davis(7, 7, 0, t & 0x7FFF_FFFF);
    }
    let path = file.write(dir.path(), "wrap31.aedat");
    let mut r = Aedat2Reader::open(&path, &OpenOptions::new()).unwrap();
    let got = read_all(&mut r).unwrap();
    assert_eq!(got.t, times);
    assert_eq!(r.wraps(), 3);
    // Far from the wrap point, a drop to near zero is a reset, not a wrap.
    let mut file = Jaer::new(Some(DAVIS346));
    file.davis(7, 7, 0, 1_500_000_000);
    file.davis(7, 7, 0, 10);
    let path = file.write(dir.path(), "reset.aedat");
    let (e, msg) = expect_err(&path, &OpenOptions::new());
    assert!(
        matches!(e, FormatError::BackwardsTime { t: 10, .. }),
        "{msg}"
    );
}

#[test]
fn backwards_time_is_refused_or_counted() {
    let dir = tempfile::tempdir().unwrap();
    let mut file = Jaer::new(Some(DAVIS346));
    for t in [100, 200, 300] {
        file.davis(1, 1, 0, t);
    }
    file.davis(1, 1, 0, 250); // a genuine step back (jAER timestamp reset / glitch)
    file.davis(1, 1, 0, 400);
    let path = file.write(dir.path(), "back.aedat");
    let (e, msg) = expect_err(&path, &OpenOptions::new());
    let at = Jaer::header_len(Some(DAVIS346)) + 3 * 8;
    match e {
        FormatError::BackwardsTime {
            offset,
            index,
            previous,
            t,
            ..
        } => assert_eq!((offset, index, previous, t), (at, 3, 300, 250), "{msg}"),
        other => panic!("expected BackwardsTime, got {other}"),
    }
    assert!(msg.contains(&format!("byte offset {at}")), "{msg}");
    let mut r = open(&path, &OpenOptions::new().time_order(TimeOrder::Count)).unwrap();
    let got = read_all(&mut r).unwrap();
    assert_eq!(got.t, vec![100, 200, 300, 250, 400]);
    assert_eq!(r.stats().backwards, 1);
    assert_eq!(r.stats().first_backwards.unwrap().offset, at);
}

#[test]
fn truncated_record_names_file_and_offset() {
    let dir = tempfile::tempdir().unwrap();
    let rec = davis_recording(11, 12_000, 0);
    let mut bytes = rec.file.bytes.clone();
    bytes.truncate(bytes.len() - 3);
    let path = dir.path().join("cut.aedat");
    std::fs::write(&path, &bytes).unwrap();
    let last = Jaer::header_len(Some(DAVIS346)) + 8 * (rec.file.records as u64 - 1);
    let (e, msg) = expect_err(&path, &OpenOptions::new());
    assert!(
        matches!(e, FormatError::Truncated { offset, .. } if offset == last),
        "{msg}"
    );
    assert!(
        msg.contains(&format!("byte offset {last}")) && msg.contains("5 bytes present"),
        "{msg}"
    );
    // A header cut before its first line end.
    let path = dir.path().join("cut_header.aedat");
    std::fs::write(&path, b"#!AER-DAT2.0").unwrap();
    let (e, msg) = expect_err(&path, &OpenOptions::new());
    assert!(
        matches!(e, FormatError::Truncated { offset: 0, .. }),
        "{msg}"
    );
    let path = dir.path().join("cut_line.aedat");
    std::fs::write(
        &path,
        b"#!AER-DAT2.0\r\n# AEChip: Davis346red\r\n# created Mon",
    )
    .unwrap();
    let (e, msg) = expect_err(&path, &OpenOptions::new());
    assert!(
        matches!(e, FormatError::Truncated { offset: 37, .. }),
        "{msg}"
    );
}

#[test]
fn events_stream_before_a_bad_tail_is_reached() {
    // Streaming, not slurping: the first chunks of a file whose end is damaged arrive
    // before the damage is seen, and each read takes at most one 64 KiB block.
    let dir = tempfile::tempdir().unwrap();
    let rec = davis_recording(12, 200_000, 0);
    let mut bytes = rec.file.bytes.clone();
    bytes.truncate(bytes.len() - 1);
    let path = dir.path().join("long.aedat");
    std::fs::write(&path, &bytes).unwrap();
    let mut r = open(&path, &OpenOptions::new()).unwrap();
    let mut buf = EventChunk::default();
    assert!(r.next_chunk(&mut buf, 1000).unwrap());
    assert_eq!(buf.t, rec.events.t[..1000]);
    let mut n = buf.len();
    let err = loop {
        match r.next_chunk(&mut buf, 1000) {
            Ok(true) => n += buf.len(),
            Ok(false) => panic!("the cut record was not reported"),
            Err(e) => break e,
        }
    };
    assert!(matches!(err, FormatError::Truncated { .. }), "{err}");
    assert!(
        n >= rec.events.len() - 1000,
        "{n} events came before the error"
    );
}

#[test]
fn magic_and_chip_problems() {
    let dir = tempfile::tempdir().unwrap();
    let forced = OpenOptions::new().format(Format::Aedat2);
    // Garbage: detection gives up naming the file; forcing the format names the magic.
    let path = dir.path().join("garbage.aedat");
    std::fs::write(&path, [0x13u8, 0x37, 0, 1, 2, 3, 4, 5, 6, 7]).unwrap();
    let e = detect_format(&path).unwrap_err();
    assert!(e.to_string().contains("garbage.aedat"), "{e}");
    let (e, msg) = expect_err(&path, &forced);
    assert!(matches!(e, FormatError::Corrupt { offset: 0, .. }), "{msg}");
    assert!(msg.contains("#!AER-DAT2.0"), "{msg}");
    // A comment header without the magic line.
    let path = dir.path().join("nomagic.aedat");
    std::fs::write(&path, b"# AEChip: Davis346red\r\n\0\0\0\0\0\0\0\0").unwrap();
    let (e, msg) = expect_err(&path, &forced);
    assert!(matches!(e, FormatError::Corrupt { offset: 0, .. }), "{msg}");
    // Another AEDAT version.
    let path = dir.path().join("v31.aedat");
    std::fs::write(&path, b"#!AER-DAT3.1\r\n#!END-HEADER\r\n").unwrap();
    let (e, msg) = expect_err(&path, &OpenOptions::new());
    assert!(matches!(e, FormatError::Unsupported { .. }), "{msg}");
    let (e, msg) = expect_err(&path, &forced);
    assert!(
        matches!(e, FormatError::Unsupported { .. }) && msg.contains("AER-DAT3.1"),
        "{msg}"
    );

    // A header without an AEChip line, then one naming an unknown chip: refused.
    let mut f = Jaer::new(None);
    f.davis(3, 4, 1, 10);
    let path = f.write(dir.path(), "nochip.aedat");
    let (e, msg) = expect_err(&path, &OpenOptions::new());
    assert!(
        matches!(e, FormatError::Unsupported { .. }) && msg.contains("AEChip"),
        "{msg}"
    );
    let cochlea = "ch.unizh.ini.jaer.chip.cochlea.CochleaAMS1c";
    let mut f = Jaer::new(Some(cochlea));
    f.davis(3, 4, 1, 10);
    let unknown = f.write(dir.path(), "cochlea.aedat");
    let (_, msg) = expect_err(&unknown, &OpenOptions::new());
    assert!(
        msg.contains(cochlea) && msg.contains("aedat2_layout"),
        "{msg}"
    );
    // ...unless the caller says how: DAVIS needs a size too, DVS128 implies one.
    let davis = OpenOptions::new().aedat2_layout(Aedat2Layout::Davis);
    let (_, msg) = expect_err(&path, &davis);
    assert!(msg.contains("OpenOptions::sensor"), "{msg}");
    for p in [&path, &unknown] {
        let got = read_with(p, &davis.clone().sensor(SensorSize::new(346, 260)), 10).unwrap();
        assert_eq!(
            (got.t, got.x, got.y, got.p),
            (vec![10], vec![3], vec![4], vec![1])
        );
    }
    let mut f = Jaer::new(None);
    f.dvs128(5, 6, 0, 1);
    let p = f.write(dir.path(), "nochip128.aedat");
    let got = read_with(
        &p,
        &OpenOptions::new().aedat2_layout(Aedat2Layout::Dvs128),
        10,
    )
    .unwrap();
    assert_eq!((got.x, got.y, got.p), (vec![5], vec![6], vec![0]));
    // A layout contradicting the chip the header names.
    let rec = davis_recording(1, 10, 0);
    let p = rec.file.write(dir.path(), "contradiction.aedat");
    let (e, msg) = expect_err(&p, &OpenOptions::new().aedat2_layout(Aedat2Layout::Dvs128));
    assert!(
        matches!(e, FormatError::InvalidArgument { .. }) && msg.contains(DAVIS346),
        "{msg}"
    );
}

#[test]
fn pixels_outside_the_sensor_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let mut f = Jaer::new(Some(DAVIS346));
    f.davis(0, 0, 1, 1);
    f.record((10 << 22) | (400 << 12), 2); // raw x 400 on a 346-wide array
    let path = f.write(dir.path(), "outside.aedat");
    let at = Jaer::header_len(Some(DAVIS346)) + 8;
    let (e, msg) = expect_err(&path, &OpenOptions::new());
    match e {
        FormatError::OutsideSensor {
            offset,
            index,
            x,
            y,
            width,
            height,
            ..
        } => assert_eq!(
            (offset, index, x, y, width, height),
            (at, 1, 400, 10, 346, 260),
            "{msg}"
        ),
        other => panic!("expected OutsideSensor, got {other}"),
    }
    let mut f = Jaer::new(Some(DAVIS346));
    f.record(300 << 22, 2); // raw y 300 on a 260-high array
    let path = f.write(dir.path(), "outside_y.aedat");
    let (e, _) = expect_err(&path, &OpenOptions::new());
    assert!(matches!(e, FormatError::OutsideSensor { y: 300, .. }));
}

#[test]
fn damaged_files_never_panic() {
    const SEED: u64 = 20_261_214;
    let mut rng = SplitMix(SEED);
    let dir = tempfile::tempdir().unwrap();
    let bytes = davis_recording(3, 3_000, 0).file.bytes;
    let target = dir.path().join("damaged.aedat");
    let mut cases: Vec<Vec<u8>> = (0..300).map(|k| bytes[..k].to_vec()).collect();
    for _ in 0..200 {
        let mut b = bytes.clone();
        for _ in 0..4 {
            let i = rng.below(b.len() as u64) as usize;
            b[i] = rng.next() as u8;
        }
        cases.push(b);
    }
    for b in cases {
        std::fs::write(&target, &b).unwrap();
        for order in [TimeOrder::Reject, TimeOrder::Count] {
            if let Ok(mut r) = open(&target, &OpenOptions::new().time_order(order)) {
                let mut c = EventChunk::default();
                while let Ok(true) = r.next_chunk(&mut c, 1000) {}
            }
        }
    }
}
