//! Bad input for every reader: truncated, garbage, wrong header, backwards time. Each must
//! end in a clear error naming the file and the byte offset, never a panic, and backwards
//! time must be counted under `TimeOrder::Count`.

mod support;

use eventlab_core::{EventChunk, EventSource, SensorSize, TimeUnit};
use eventlab_formats::{
    open, BagWriter, BagWriterOptions, Format, FormatError, FormatReader, OpenOptions,
    RosMessageKind, TimeOrder,
};
use std::path::{Path, PathBuf};
use support::{read_all, samples};

fn drain(
    path: &Path,
    opts: &OpenOptions,
) -> Result<(EventChunk, eventlab_formats::DecodeStats), FormatError> {
    let mut r = open(path, opts)?;
    let all = read_all(&mut r)?;
    Ok((all, r.stats().clone()))
}

fn expect_err(path: &Path, opts: &OpenOptions) -> (FormatError, String) {
    match drain(path, opts) {
        Ok((c, _)) => panic!(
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

fn offset_of(e: &FormatError) -> Option<u64> {
    match e {
        FormatError::Corrupt { offset, .. }
        | FormatError::Truncated { offset, .. }
        | FormatError::BackwardsTime { offset, .. }
        | FormatError::OutsideSensor { offset, .. } => Some(*offset),
        _ => None,
    }
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

fn sample_bytes(rel: &str) -> Vec<u8> {
    std::fs::read(samples().join(rel)).unwrap()
}

// ---------------------------------------------------------------- ECD text

#[test]
fn ecd_text_truncated_line() {
    let dir = tempfile::tempdir().unwrap();
    let mut b = sample_bytes("ecd_slider_depth/events.txt");
    let cut = b.len() - 8; // "...0.174156000 70 1" loses its tail
    b.truncate(cut);
    let start = b.iter().rposition(|&c| c == b'\n').unwrap() as u64 + 1;
    let p = write(dir.path(), "events.txt", &b);
    let (e, msg) = expect_err(&p, &OpenOptions::new());
    assert!(matches!(e, FormatError::Corrupt { .. }), "{msg}");
    assert_eq!(offset_of(&e), Some(start), "{msg}");
    assert!(
        msg.contains("truncated?") && msg.contains(&format!("byte offset {start}")),
        "{msg}"
    );
}

#[test]
fn ecd_text_garbage_and_bad_fields() {
    let dir = tempfile::tempdir().unwrap();
    for (name, body, why) in [
        (
            "g1.txt",
            &b"0.1 1 2 0\n\xff\xfe\x00garbage\n"[..],
            "expected 4 fields",
        ),
        ("g2.txt", b"0.1 1 2 0\n0.2 1 2 7\n", "p must be"),
        ("g3.txt", b"0.1 1 2 0\n0.2 70000 2 1\n", "x and y"),
        ("g4.txt", b"0.1 1 2 0\nabc 1 2 1\n", "t is not"),
    ] {
        let p = write(dir.path(), name, body);
        let (e, msg) = expect_err(&p, &OpenOptions::new().format(Format::EcdText));
        assert_eq!(offset_of(&e), Some(10), "{msg}");
        assert!(msg.contains(why), "{msg}");
    }
}

#[test]
fn ecd_text_size_header_and_wrong_header() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "e2vid.txt", b"240 180\n0.5 239 179 1\n");
    let (c, _) = drain(&p, &OpenOptions::new()).unwrap();
    assert_eq!(
        (c.t, c.x, c.y, c.p),
        (vec![500_000_000], vec![239], vec![179], vec![1])
    );
    assert_eq!(
        open(&p, &OpenOptions::new()).unwrap().info().sensor,
        Some(SensorSize::new(240, 180))
    );
    let p = write(dir.path(), "outside.txt", b"240 180\n0.5 240 0 1\n");
    let (e, msg) = expect_err(&p, &OpenOptions::new());
    assert!(
        matches!(e, FormatError::OutsideSensor { x: 240, .. }),
        "{msg}"
    );
    assert_eq!(offset_of(&e), Some(8));
    let p = write(dir.path(), "wrong.txt", b"width height\n0.5 1 1 1\n");
    let (e, msg) = expect_err(&p, &OpenOptions::new());
    assert_eq!(offset_of(&e), Some(0), "{msg}");
    assert!(msg.contains("size line"), "{msg}");
}

#[test]
fn ecd_text_backwards_time_rejected_or_counted() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(
        dir.path(),
        "back.txt",
        b"0.1 1 1 1\n0.3 1 1 1\n0.2 1 1 0\n0.4 1 1 0\n0.35 1 1 0\n",
    );
    let (e, msg) = expect_err(&p, &OpenOptions::new());
    match e {
        FormatError::BackwardsTime {
            offset,
            index,
            previous,
            t,
            unit,
            ..
        } => {
            assert_eq!(
                (offset, index, previous, t, unit),
                (20, 2, 300_000_000, 200_000_000, TimeUnit::Ns)
            );
        }
        other => panic!("{other}"),
    }
    assert!(msg.contains("TimeOrder::Count"), "{msg}");
    let (c, stats) = drain(&p, &OpenOptions::new().time_order(TimeOrder::Count)).unwrap();
    assert_eq!(c.len(), 5);
    assert_eq!(stats.backwards, 2);
    assert_eq!(stats.first_backwards.unwrap().offset, 20);
}

// ---------------------------------------------------------------- Prophesee EVT 2.0

fn evt2_word(kind: u32, payload: u32) -> [u8; 4] {
    ((kind << 28) | payload).to_le_bytes()
}
fn evt2_cd(on: bool, lsb: u32, x: u32, y: u32) -> [u8; 4] {
    evt2_word(u32::from(on), (lsb << 22) | (x << 11) | y)
}

fn evt2_file(dir: &Path, name: &str, words: &[[u8; 4]]) -> PathBuf {
    let mut b = b"% evt 2.0\n% geometry 640x480\n% end\n".to_vec();
    for w in words {
        b.extend_from_slice(w);
    }
    write(dir, name, &b)
}

#[test]
fn evt2_hand_made_stream_decodes_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let p = evt2_file(
        dir.path(),
        "a.raw",
        &[
            evt2_word(0x8, 100),
            evt2_cd(true, 5, 639, 479),
            evt2_word(0xA, 0),
            evt2_cd(false, 63, 0, 1),
            evt2_word(0x8, 101),
            evt2_cd(true, 0, 3, 4),
        ],
    );
    let (c, stats) = drain(&p, &OpenOptions::new()).unwrap();
    assert_eq!(c.t, vec![100 * 64 + 5, 100 * 64 + 63, 101 * 64]);
    assert_eq!(
        (c.x, c.y, c.p),
        (vec![639, 0, 3], vec![479, 1, 4], vec![1, 0, 1])
    );
    assert_eq!(stats.skipped_records, 1);
}

#[test]
fn evt2_truncated_garbage_wrong_header_backwards() {
    let dir = tempfile::tempdir().unwrap();
    // Truncated: the real sample loses 2 bytes.
    let mut b = sample_bytes("prophesee/evt2_gen3_640x480.raw");
    let len = b.len();
    b.truncate(len - 2);
    let p = write(dir.path(), "cut.raw", &b);
    let (e, msg) = expect_err(&p, &OpenOptions::new());
    assert!(matches!(e, FormatError::Truncated { .. }), "{msg}");
    assert_eq!(offset_of(&e), Some(len as u64 - 4), "{msg}");
    // Garbage: an undefined event type in the middle of the real sample.
    let mut b = sample_bytes("prophesee/evt2_gen3_640x480.raw");
    let header_end = b.windows(8).position(|w| w == b"evt 2.0\n").unwrap() + 8;
    let at = header_end + 4 * 1000;
    b[at..at + 4].copy_from_slice(&evt2_word(0x3, 0));
    let p = write(dir.path(), "garbage.raw", &b);
    let (e, msg) = expect_err(&p, &OpenOptions::new());
    assert_eq!(offset_of(&e), Some(at as u64), "{msg}");
    assert!(msg.contains("event type 0x3"), "{msg}");
    // Wrong header: no encoding named.
    let p = write(dir.path(), "nohdr.raw", b"% date today\n\x00\x00\x00\x80");
    let err = eventlab_formats::RawReader::open(&p, &OpenOptions::new())
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("names no encoding") && err.contains("nohdr.raw"),
        "{err}"
    );
    // Backwards: TIME_HIGH goes from 10 to 9.
    let p = evt2_file(
        dir.path(),
        "back.raw",
        &[
            evt2_word(0x8, 10),
            evt2_cd(true, 0, 1, 1),
            evt2_word(0x8, 9),
            evt2_cd(true, 0, 1, 1),
        ],
    );
    let (e, msg) = expect_err(&p, &OpenOptions::new());
    assert!(
        matches!(
            e,
            FormatError::BackwardsTime {
                previous: 640,
                t: 576,
                ..
            }
        ),
        "{msg}"
    );
    assert_eq!(offset_of(&e), Some(35 + 12), "{msg}");
    let (_, stats) = drain(&p, &OpenOptions::new().time_order(TimeOrder::Count)).unwrap();
    assert_eq!(stats.backwards, 1);
    // Outside the declared geometry.
    let p = evt2_file(
        dir.path(),
        "outside.raw",
        &[evt2_word(0x8, 1), evt2_cd(true, 0, 640, 0)],
    );
    let (e, _) = expect_err(&p, &OpenOptions::new());
    assert!(matches!(
        e,
        FormatError::OutsideSensor {
            x: 640,
            width: 640,
            ..
        }
    ));
}

// ---------------------------------------------------------------- Prophesee EVT 3.0

fn w3(kind: u16, payload: u16) -> u16 {
    (kind << 12) | payload
}

fn evt3_file(dir: &Path, name: &str, words: &[u16]) -> PathBuf {
    let mut b = b"% format EVT3;height=720;width=1280\n% end\n".to_vec();
    for w in words {
        b.extend_from_slice(&w.to_le_bytes());
    }
    write(dir, name, &b)
}

#[test]
fn evt3_hand_made_stream_decodes_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let words = [
        w3(0x2, 7),                // event before any TIME_HIGH: dropped
        w3(0x8, 2),                // time high 2 → 8192 µs
        w3(0x6, 5),                // time low 5 → 8197
        w3(0x0, 100),              // y = 100
        w3(0x2, (1 << 11) | 10),   // ON at x=10
        w3(0x3, 20),               // base x = 20, OFF
        w3(0x4, 0b1000_0000_0101), // x = 20, 22, 31; base → 32
        w3(0x5, 0b1000_0001),      // x = 32, 39; base → 40
        w3(0xA, 0),                // trigger: skipped
        w3(0x8, 4095),             // 4095 << 12, low bits (5) kept
        w3(0x2, 1),
        w3(0x8, 0), // wrap: +2^24
        w3(0x6, 1),
        w3(0x2, (1 << 11) | 2),
    ];
    let p = evt3_file(dir.path(), "a.raw", &words);
    let mut r = open(&p, &OpenOptions::new()).unwrap();
    assert_eq!(r.format(), Format::Evt3);
    assert_eq!(r.info().sensor, Some(SensorSize::new(1280, 720)));
    let c = read_all(&mut r).unwrap();
    let t0 = 8197;
    assert_eq!(c.x, vec![10, 20, 22, 31, 32, 39, 1, 2]);
    assert_eq!(c.p, vec![1, 0, 0, 0, 0, 0, 0, 1]);
    assert_eq!(c.y, vec![100; 8]);
    assert_eq!(
        c.t,
        vec![t0, t0, t0, t0, t0, t0, (4095 << 12) + 5, (1 << 24) + 1]
    );
    assert_eq!(r.stats().events_without_time, 1);
    assert_eq!(r.stats().skipped_records, 1);
}

#[test]
fn evt3_truncated_garbage_backwards() {
    let dir = tempfile::tempdir().unwrap();
    let mut b = b"% evt 3.0\n".to_vec();
    b.extend_from_slice(&w3(0x8, 1).to_le_bytes());
    b.push(0x20);
    let p = write(dir.path(), "odd.raw", &b);
    let (e, msg) = expect_err(&p, &OpenOptions::new());
    assert!(
        matches!(e, FormatError::Truncated { offset: 12, .. }),
        "{msg}"
    );
    let p = evt3_file(dir.path(), "garbage.raw", &[w3(0x8, 1), 0x1234]);
    let (e, msg) = expect_err(&p, &OpenOptions::new());
    assert_eq!(offset_of(&e), Some(42 + 2), "{msg}");
    assert!(msg.contains("event type 0x1"), "{msg}");
    let p = evt3_file(
        dir.path(),
        "back.raw",
        &[w3(0x8, 9), w3(0x2, 1), w3(0x8, 8), w3(0x2, 1)],
    );
    let (e, msg) = expect_err(&p, &OpenOptions::new());
    assert!(
        matches!(e, FormatError::BackwardsTime { offset: 48, .. }),
        "{msg}"
    );
}

// ---------------------------------------------------------------- Prophesee DAT

fn dat_file(
    dir: &Path,
    name: &str,
    kind_size: [u8; 2],
    records: &[(u32, u32, u32, u32)],
) -> PathBuf {
    let mut b = b"% Data file containing N9Chronocam7Event2dE events.\n% Version 2\n% Height 480\n% Width 640\n".to_vec();
    b.extend_from_slice(&kind_size);
    for &(t, x, y, p) in records {
        b.extend_from_slice(&t.to_le_bytes());
        b.extend_from_slice(&(x | (y << 14) | (p << 28)).to_le_bytes());
    }
    write(dir, name, &b)
}

#[test]
fn dat_decodes_and_rejects_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let p = dat_file(
        dir.path(),
        "a.dat",
        [0, 8],
        &[(5, 639, 479, 1), (9, 0, 0, 0), (u32::MAX, 1, 2, 1)],
    );
    let mut r = open(&p, &OpenOptions::new()).unwrap();
    assert_eq!(r.format(), Format::Dat);
    assert_eq!(r.info().sensor, Some(SensorSize::new(640, 480)));
    let c = read_all(&mut r).unwrap();
    assert_eq!(c.t, vec![5, 9, i64::from(u32::MAX)]);
    assert_eq!(
        (c.x, c.y, c.p),
        (vec![639, 0, 1], vec![479, 0, 2], vec![1, 0, 1])
    );
    // 32-bit wrap: MAX then 3 continues at 2^32 + 3.
    let p = dat_file(
        dir.path(),
        "wrap.dat",
        [0, 8],
        &[(u32::MAX - 1, 1, 1, 1), (3, 1, 1, 1)],
    );
    assert_eq!(
        drain(&p, &OpenOptions::new()).unwrap().0.t,
        vec![i64::from(u32::MAX) - 1, (1 << 32) + 3]
    );
    // Header length: 89 bytes + 2.
    let header = 89 + 2;
    let p = dat_file(
        dir.path(),
        "back.dat",
        [0, 8],
        &[(10, 1, 1, 1), (9, 1, 1, 1)],
    );
    let (e, msg) = expect_err(&p, &OpenOptions::new());
    assert!(matches!(e, FormatError::BackwardsTime { .. }), "{msg}");
    assert_eq!(offset_of(&e), Some(header + 8), "{msg}");
    let p = dat_file(dir.path(), "size.dat", [0, 12], &[]);
    let (_, msg) = expect_err(&p, &OpenOptions::new());
    assert!(msg.contains("event size 12"), "{msg}");
    let p = dat_file(dir.path(), "pol.dat", [0, 8], &[(1, 1, 1, 1), (2, 1, 1, 3)]);
    let (e, msg) = expect_err(&p, &OpenOptions::new());
    assert_eq!(offset_of(&e), Some(header + 8), "{msg}");
    let mut b = std::fs::read(dir.path().join("a.dat")).unwrap();
    b.truncate(b.len() - 3);
    let p = write(dir.path(), "cut.dat", &b);
    let (e, msg) = expect_err(&p, &OpenOptions::new());
    assert!(matches!(e, FormatError::Truncated { .. }), "{msg}");
    assert_eq!(offset_of(&e), Some(header + 16), "{msg}");
    let p = write(dir.path(), "nohdr.dat", b"\x00\x08garbage!");
    let err = eventlab_formats::DatReader::open(&p, &OpenOptions::new())
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("`%` text header") && err.contains("byte offset 0"),
        "{err}"
    );
}

// ---------------------------------------------------------------- ROS bag

const BAG: &str = "rosbag/event_camera_msgs_evt3_640x480.bag";

#[test]
fn bag_truncated_garbage_wrong_header() {
    let dir = tempfile::tempdir().unwrap();
    let full = sample_bytes(BAG);
    let p = write(dir.path(), "cut.bag", &full[..full.len() / 2]);
    let (e, msg) = expect_err(&p, &OpenOptions::new());
    assert!(
        msg.contains("index_pos") && msg.contains("truncated"),
        "{msg}"
    );
    assert_eq!(offset_of(&e), Some(13));
    let mut b = full.clone();
    b[..13].copy_from_slice(b"#ROSBAG V2.1\n");
    let p = write(dir.path(), "magic.bag", &b);
    let (e, msg) = expect_err(&p, &OpenOptions::new().format(Format::RosBag));
    assert_eq!(offset_of(&e), Some(0), "{msg}");
    let mut b = full.clone();
    b[4166 + 3000..4166 + 3100].fill(0x11);
    let p = write(dir.path(), "garbage.bag", &b);
    let (e, msg) = expect_err(&p, &OpenOptions::new());
    assert!(
        matches!(e, FormatError::Corrupt { offset: 4117, .. }),
        "{msg}"
    );
    // A chunk record cut off: index points at a chunk whose data is missing.
    let mut b = full.clone();
    b[4117..4117 + 4].copy_from_slice(&u32::MAX.to_le_bytes());
    let p = write(dir.path(), "hdr.bag", &b);
    let (e, msg) = expect_err(&p, &OpenOptions::new());
    assert_eq!(offset_of(&e), Some(4117), "{msg}");
}

#[test]
fn bag_backwards_time() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("back.bag");
    let mut w = BagWriter::create(&p, BagWriterOptions::default()).unwrap();
    let t = w
        .add_topic("/dvs/events", RosMessageKind::EventArray, "")
        .unwrap();
    let mut c = EventChunk::default();
    c.push(2_000, 1, 1, 1);
    c.push(1_000, 2, 2, 0);
    c.push(3_000, 3, 3, 0);
    w.write_event_array(t, SensorSize::new(10, 10), &c, TimeUnit::Ns)
        .unwrap();
    w.finish().unwrap();
    let (e, msg) = expect_err(&p, &OpenOptions::new());
    assert!(
        matches!(
            e,
            FormatError::BackwardsTime {
                index: 1,
                previous: 2000,
                t: 1000,
                ..
            }
        ),
        "{msg}"
    );
    let (got, stats) = drain(&p, &OpenOptions::new().time_order(TimeOrder::Count)).unwrap();
    assert_eq!(got, c);
    assert_eq!(stats.backwards, 1);
}

// ---------------------------------------------------------------- AEDAT 4.0

const DAVIS: &str = "aedat4/davis346.aedat4";

#[test]
fn aedat4_truncated_garbage_wrong_header() {
    let dir = tempfile::tempdir().unwrap();
    let full = sample_bytes(DAVIS);
    // Cut in the middle of the packets: the data table is gone and a packet is cut.
    let p = write(dir.path(), "cut.aedat4", &full[..full.len() / 2]);
    let (e, msg) = expect_err(&p, &OpenOptions::new());
    assert!(matches!(e, FormatError::Truncated { .. }), "{msg}");
    assert!(offset_of(&e).unwrap() < full.len() as u64 / 2);
    // Garbage in the first event packet (3126: header at 3126, LZ4 body at 3134).
    let mut b = full.clone();
    b[3134 + 20..3134 + 200].fill(0xAB);
    let p = write(dir.path(), "garbage.aedat4", &b);
    let (e, msg) = expect_err(&p, &OpenOptions::new());
    assert!(
        matches!(e, FormatError::Corrupt { offset: 3126, .. }),
        "{msg}"
    );
    // Wrong magic.
    let mut b = full.clone();
    b[9] = b'3';
    let p = write(dir.path(), "magic.aedat4", &b);
    let err = eventlab_formats::Aedat4Reader::open(&p, &OpenOptions::new())
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("byte offset 0") && err.contains("magic.aedat4"),
        "{err}"
    );
    let (_, msg) = expect_err(&p, &OpenOptions::new());
    assert!(msg.contains("AER-DAT3"), "{msg}");
    // A packet claiming a stream the header does not describe.
    let mut b = full.clone();
    b[3126..3130].copy_from_slice(&77i32.to_le_bytes());
    let p = write(dir.path(), "stream.aedat4", &b);
    let (e, msg) = expect_err(&p, &OpenOptions::new());
    assert!(
        matches!(e, FormatError::Corrupt { offset: 3126, .. }) && msg.contains("stream 77"),
        "{msg}"
    );
}

/// Builds a tiny AEDAT 4.0 file by hand (independent of the reader's flatbuffer code):
/// compression 0 (none) or 3 (zstd), one EVTS stream of 8x4 pixels.
fn aedat4_file(
    dir: &Path,
    name: &str,
    compression: i32,
    packets: &[Vec<(i64, i16, i16, bool)>],
) -> PathBuf {
    let xml = r#"<dv version="2.0"><node name="outInfo" path="/outInfo/"><node name="0" path="/outInfo/0/"><attr key="compression" type="string">NONE</attr><attr key="typeIdentifier" type="string">EVTS</attr><node name="info" path="/outInfo/0/info/"><attr key="sizeX" type="int">8</attr><attr key="sizeY" type="int">4</attr></node></node></node></dv>"#;
    let mut h = Vec::new();
    h.extend_from_slice(&20u32.to_le_bytes()); // root table at 20
    h.extend_from_slice(b"IOHE");
    for v in [10u16, 20, 4, 8, 16] {
        h.extend_from_slice(&v.to_le_bytes()); // vtable at 8
    }
    h.extend_from_slice(&[0, 0]);
    h.extend_from_slice(&12i32.to_le_bytes()); // table at 20 → vtable at 8
    h.extend_from_slice(&compression.to_le_bytes());
    h.extend_from_slice(&(-1i64).to_le_bytes()); // no data table
    h.extend_from_slice(&4u32.to_le_bytes()); // string at 36 + 4 = 40
    h.extend_from_slice(&(xml.len() as u32).to_le_bytes());
    h.extend_from_slice(xml.as_bytes());
    h.push(0);
    let mut file = b"#!AER-DAT4.0\r\n".to_vec();
    file.extend_from_slice(&(h.len() as i32).to_le_bytes());
    file.extend_from_slice(&h);
    for events in packets {
        let mut fb = Vec::new();
        fb.extend_from_slice(&16u32.to_le_bytes()); // root table at 16
        fb.extend_from_slice(b"EVTS");
        for v in [6u16, 8, 4] {
            fb.extend_from_slice(&v.to_le_bytes()); // vtable at 8
        }
        fb.extend_from_slice(&[0, 0]);
        fb.extend_from_slice(&8i32.to_le_bytes()); // table at 16 → vtable at 8
        fb.extend_from_slice(&4u32.to_le_bytes()); // vector at 20 + 4 = 24
        fb.extend_from_slice(&(events.len() as u32).to_le_bytes());
        for &(t, x, y, on) in events {
            fb.extend_from_slice(&t.to_le_bytes());
            fb.extend_from_slice(&x.to_le_bytes());
            fb.extend_from_slice(&y.to_le_bytes());
            fb.extend_from_slice(&[u8::from(on), 0, 0, 0]);
        }
        let mut body = (fb.len() as u32).to_le_bytes().to_vec();
        body.extend_from_slice(&fb);
        if compression == 3 {
            body = ruzstd::encoding::compress_to_vec(
                &body[..],
                ruzstd::encoding::CompressionLevel::Fastest,
            );
        }
        file.extend_from_slice(&0i32.to_le_bytes());
        file.extend_from_slice(&(body.len() as i32).to_le_bytes());
        file.extend_from_slice(&body);
    }
    write(dir, name, &file)
}

#[test]
fn aedat4_hand_made_files_uncompressed_and_zstd() {
    let dir = tempfile::tempdir().unwrap();
    let packets = vec![
        vec![(100, 0, 0, true), (101, 7, 3, false)],
        vec![],
        vec![(150, 3, 2, true)],
    ];
    for (compression, name) in [(0, "none.aedat4"), (3, "zstd.aedat4")] {
        let p = aedat4_file(dir.path(), name, compression, &packets);
        let mut r = open(&p, &OpenOptions::new()).unwrap();
        assert_eq!(r.info().sensor, Some(SensorSize::new(8, 4)));
        let c = read_all(&mut r).unwrap();
        assert_eq!(c.t, vec![100, 101, 150], "{name}");
        assert_eq!(
            (c.x, c.y, c.p),
            (vec![0, 7, 3], vec![0, 3, 2], vec![1, 0, 1]),
            "{name}"
        );
    }
    let p = aedat4_file(
        dir.path(),
        "back.aedat4",
        3,
        &[vec![(100, 0, 0, true)], vec![(99, 1, 1, true)]],
    );
    let (e, msg) = expect_err(&p, &OpenOptions::new());
    assert!(
        matches!(
            e,
            FormatError::BackwardsTime {
                previous: 100,
                t: 99,
                ..
            }
        ),
        "{msg}"
    );
    let (_, stats) = drain(&p, &OpenOptions::new().time_order(TimeOrder::Count)).unwrap();
    assert_eq!(stats.backwards, 1);
    let p = aedat4_file(dir.path(), "outside.aedat4", 0, &[vec![(1, 8, 0, true)]]);
    let (e, _) = expect_err(&p, &OpenOptions::new());
    assert!(matches!(e, FormatError::OutsideSensor { x: 8, .. }));
    let p = aedat4_file(dir.path(), "neg.aedat4", 0, &[vec![(1, -1, 0, true)]]);
    let (_, msg) = expect_err(&p, &OpenOptions::new());
    assert!(msg.contains("is invalid"), "{msg}");
}

// ---------------------------------------------------------------- detection

#[test]
fn detection_of_every_sample_and_of_unknown_files() {
    for (rel, format) in [
        ("ecd_slider_depth/events.txt", Format::EcdText),
        ("prophesee/evt2_gen3_640x480.raw", Format::Evt2),
        (BAG, Format::RosBag),
        (DAVIS, Format::Aedat4),
        ("aedat4/dvxplorer_320x240.aedat4", Format::Aedat4),
    ] {
        assert_eq!(
            eventlab_formats::detect_format(&samples().join(rel)).unwrap(),
            format,
            "{rel}"
        );
    }
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "mystery.bin", b"\x89PNG\r\n\x1a\n0000");
    let (e, msg) = expect_err(&p, &OpenOptions::new());
    assert!(
        matches!(e, FormatError::UnknownFormat { .. }) && msg.contains("89504e47"),
        "{msg}"
    );
    let p = write(dir.path(), "old.bag", b"#ROSBAG V1.2\n");
    let (e, _) = expect_err(&p, &OpenOptions::new());
    assert!(matches!(e, FormatError::Unsupported { .. }));
    let p = dir.path().join("missing.txt");
    let (e, _) = expect_err(&p, &OpenOptions::new());
    assert!(matches!(e, FormatError::Io { .. }));
}
