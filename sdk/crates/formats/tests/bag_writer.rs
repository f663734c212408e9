//! The ROS1 bag writer: ECD sample events → bag → our reader gives identical events;
//! IMU and image topics alongside; the independent `rosbags` Python library reads it too.

mod support;

use eventlab_core::{EventChunk, EventSource, SensorSize, TimeUnit};
use eventlab_formats::{
    bag_connections, open, write_events_bag, BagCompression, BagWriter, BagWriterOptions,
    EventBagOptions, EventBatching, FormatError, FormatReader, ImuSample, OpenOptions,
    RosMessageKind,
};
use std::path::Path;
use support::{read_all, samples};

const DAVIS240: SensorSize = SensorSize::new(240, 180);

fn ecd_events() -> EventChunk {
    let path = samples().join("ecd_slider_depth/events.txt");
    let mut r = open(&path, &OpenOptions::new().sensor(DAVIS240)).unwrap();
    read_all(&mut r).unwrap()
}

fn roundtrip(batching: EventBatching, compression: BagCompression, chunk_threshold: usize) {
    let dir = tempfile::tempdir().unwrap();
    let bag = dir.path().join("slider.bag");
    let txt = samples().join("ecd_slider_depth/events.txt");
    let mut src = open(&txt, &OpenOptions::new().sensor(DAVIS240)).unwrap();
    let opts = EventBagOptions {
        batching,
        writer: BagWriterOptions {
            chunk_threshold,
            compression,
        },
        ..EventBagOptions::default()
    };
    let summary = write_events_bag(&mut src, &bag, &opts).unwrap();
    assert_eq!(summary.events, 50_000);
    let mut back = open(&bag, &OpenOptions::new()).unwrap();
    assert_eq!(back.info().time_unit, TimeUnit::Ns);
    assert_eq!(back.info().sensor, Some(DAVIS240));
    let got = read_all(&mut back).unwrap();
    assert_eq!(got, ecd_events(), "events differ after the bag round trip");
    assert_eq!(back.stats().events, 50_000);
    let conns = bag_connections(&bag).unwrap();
    assert_eq!(conns.len(), 1);
    assert_eq!(conns[0].topic, "/dvs/events");
    assert_eq!(conns[0].msg_type, "dvs_msgs/EventArray");
    assert_eq!(conns[0].message_count, Some(summary.messages));
}

#[test]
fn ecd_events_roundtrip_per_time_slice_uncompressed() {
    roundtrip(
        EventBatching::SliceNs(1_000_000),
        BagCompression::None,
        768 * 1024,
    );
}

#[test]
fn ecd_events_roundtrip_per_count_lz4_many_chunks() {
    roundtrip(EventBatching::Count(1000), BagCompression::Lz4, 64 * 1024);
}

#[test]
fn ecd_events_roundtrip_bz2() {
    roundtrip(
        EventBatching::Count(20_000),
        BagCompression::Bz2,
        256 * 1024,
    );
}

#[test]
fn time_slices_hold_only_their_events() {
    let mut c = EventChunk::default();
    for (t, x) in [(0, 1), (999, 2), (1000, 3), (5000, 4), (5999, 5), (6000, 6)] {
        c.push(t, x, 0, 1);
    }
    let dir = tempfile::tempdir().unwrap();
    let bag = dir.path().join("s.bag");
    let mut src = eventlab_core::MemorySource::new(c.clone(), TimeUnit::Us, Some(DAVIS240));
    let opts = EventBagOptions {
        batching: EventBatching::SliceNs(1_000_000),
        ..Default::default()
    };
    let s = write_events_bag(&mut src, &bag, &opts).unwrap();
    // slices [0,1ms) [1,2ms) [5,6ms) [6,7ms): four messages, empty slices skipped.
    assert_eq!(s.messages, 4);
    let got = read_all(&mut open(&bag, &OpenOptions::new()).unwrap()).unwrap();
    let want: Vec<i64> = c.t.iter().map(|t| t * 1000).collect();
    assert_eq!(got.t, want);
}

/// A bag with events, IMU and images, as the SLAM methods take it.
fn write_slam_bag(
    path: &Path,
    compression: BagCompression,
    n_events: usize,
) -> (EventChunk, usize, usize) {
    let events = ecd_events().slice(0..n_events);
    let mut w = BagWriter::create(
        path,
        BagWriterOptions {
            chunk_threshold: 100_000,
            compression,
        },
    )
    .unwrap();
    let imu = w.add_topic("/dvs/imu", RosMessageKind::Imu, "imu").unwrap();
    let ev = w
        .add_topic("/dvs/events", RosMessageKind::EventArray, "cam")
        .unwrap();
    let img = w
        .add_topic("/dvs/image_raw", RosMessageKind::ImageMono8, "cam")
        .unwrap();
    let mut n_imu = 0;
    let mut n_img = 0;
    for (k, start) in (0..events.len()).step_by(5000).enumerate() {
        let batch = events.slice(start..(start + 5000).min(events.len()));
        let t = batch.t[0];
        w.write_imu(
            imu,
            &ImuSample {
                stamp_ns: t,
                orientation: None,
                angular_velocity: [0.1, 0.2, k as f64],
                linear_acceleration: [0.0, 0.0, 9.81],
            },
        )
        .unwrap();
        n_imu += 1;
        w.write_event_array(ev, DAVIS240, &batch, TimeUnit::Ns)
            .unwrap();
        if k % 3 == 0 {
            let pixels: Vec<u8> = (0..240 * 180).map(|i| (i % 251) as u8).collect();
            w.write_image_mono8(img, t, 240, 180, &pixels).unwrap();
            n_img += 1;
        }
    }
    w.finish().unwrap();
    (events, n_imu, n_img)
}

#[test]
fn slam_bag_event_topic_found_among_imu_and_images() {
    let dir = tempfile::tempdir().unwrap();
    let bag = dir.path().join("slam.bag");
    let (events, _, _) = write_slam_bag(&bag, BagCompression::Lz4, 50_000);
    let mut r = eventlab_formats::BagEventReader::open(&bag, &OpenOptions::new()).unwrap();
    assert_eq!(r.topic(), "/dvs/events");
    assert_eq!(read_all(&mut r).unwrap(), events);
    let mut by_name = open(&bag, &OpenOptions::new().topic("/dvs/events")).unwrap();
    assert_eq!(read_all(&mut by_name).unwrap().len(), 50_000);

    let err = open(&bag, &OpenOptions::new().topic("/nope"))
        .err()
        .unwrap();
    let msg = err.to_string();
    assert!(matches!(err, FormatError::TopicNotFound { .. }), "{msg}");
    assert!(
        msg.contains("slam.bag") && msg.contains("/dvs/imu (sensor_msgs/Imu)"),
        "{msg}"
    );
    assert!(msg.contains("/dvs/events (dvs_msgs/EventArray)"), "{msg}");
    let err = open(&bag, &OpenOptions::new().topic("/dvs/imu"))
        .err()
        .unwrap();
    assert!(err.to_string().contains("not an event message"), "{err}");
}

#[test]
fn bag_without_event_topic_lists_what_it_has() {
    let dir = tempfile::tempdir().unwrap();
    let bag = dir.path().join("imu_only.bag");
    let mut w = BagWriter::create(&bag, BagWriterOptions::default()).unwrap();
    let imu = w.add_topic("/imu", RosMessageKind::Imu, "").unwrap();
    w.write_imu(
        imu,
        &ImuSample {
            stamp_ns: 5,
            ..Default::default()
        },
    )
    .unwrap();
    w.finish().unwrap();
    let err = open(&bag, &OpenOptions::new()).err().unwrap().to_string();
    assert!(
        err.contains("no topic of type dvs_msgs/EventArray")
            && err.contains("/imu (sensor_msgs/Imu)"),
        "{err}"
    );
}

#[test]
fn writer_misuse_is_an_error_and_nothing_is_published() {
    let dir = tempfile::tempdir().unwrap();
    let bag = dir.path().join("bad.bag");
    {
        let mut w = BagWriter::create(&bag, BagWriterOptions::default()).unwrap();
        let imu = w.add_topic("/imu", RosMessageKind::Imu, "").unwrap();
        assert!(
            w.add_topic("/imu", RosMessageKind::Imu, "").is_err(),
            "duplicate topic"
        );
        let err = w
            .write_event_array(imu, DAVIS240, &ecd_events(), TimeUnit::Ns)
            .unwrap_err();
        assert!(err.to_string().contains("topic handle"), "{err}");
        let img = w.add_topic("/img", RosMessageKind::ImageMono8, "").unwrap();
        assert!(w.write_image_mono8(img, 0, 4, 4, &[0; 15]).is_err());
        assert!(w
            .write_imu(
                imu,
                &ImuSample {
                    stamp_ns: -1,
                    ..Default::default()
                }
            )
            .is_err());
        // dropped without finish()
    }
    assert!(!bag.exists());
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        0,
        "temporary file left behind"
    );
}

fn python_with_rosbags() -> Option<String> {
    let python = std::env::var("PYTHON").unwrap_or_else(|_| "python3".into());
    let ok = std::process::Command::new(&python)
        .args(["-c", "import rosbags"])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    ok.then_some(python)
}

fn json_u64(json: &str, key: &str) -> Option<u64> {
    let at = json.find(&format!("\"{key}\": "))? + key.len() + 4;
    let digits: String = json[at..]
        .chars()
        .take_while(|c| c.is_ascii_digit())
        .collect();
    digits.parse().ok()
}

#[test]
fn rosbags_reads_our_bag() {
    let Some(python) = python_with_rosbags() else {
        eprintln!("NOTE: skipping the rosbags cross-check: `python3 -c 'import rosbags'` fails (pip install rosbags)");
        return;
    };
    for compression in [
        BagCompression::None,
        BagCompression::Lz4,
        BagCompression::Bz2,
    ] {
        let dir = tempfile::tempdir().unwrap();
        let bag = dir.path().join("slam.bag");
        // 12,345 events keep the Python side (one object per event) quick.
        let (events, n_imu, n_img) = write_slam_bag(&bag, compression, 12_345);
        let script =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/read_bag_with_rosbags.py");
        let out = std::process::Command::new(&python)
            .arg(&script)
            .arg(&bag)
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "{compression:?}: rosbags failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let sum_x: u64 = events.x.iter().map(|&x| u64::from(x)).sum();
        let sum_y: u64 = events.y.iter().map(|&y| u64::from(y)).sum();
        let on = events.p.iter().filter(|&&p| p == 1).count() as u64;
        assert_eq!(json_u64(&stdout, "events"), Some(12_345), "{stdout}");
        assert_eq!(json_u64(&stdout, "on"), Some(on), "{stdout}");
        assert_eq!(
            json_u64(&stdout, "first"),
            Some(events.t[0] as u64),
            "{stdout}"
        );
        assert_eq!(
            json_u64(&stdout, "last"),
            Some(*events.t.last().unwrap() as u64),
            "{stdout}"
        );
        assert_eq!(json_u64(&stdout, "sum_x"), Some(sum_x), "{stdout}");
        assert_eq!(json_u64(&stdout, "sum_y"), Some(sum_y), "{stdout}");
        assert_eq!(json_u64(&stdout, "imu"), Some(n_imu as u64), "{stdout}");
        assert_eq!(json_u64(&stdout, "images"), Some(n_img as u64), "{stdout}");
        assert_eq!(
            json_u64(&stdout, "image_bytes"),
            Some((n_img * 240 * 180) as u64),
            "{stdout}"
        );
        // The md5 sums we store equal the ones rosbags computes from our definitions.
        for part in stdout.split("\"topic\"").skip(1) {
            let md5 = part
                .split("\"md5\": \"")
                .nth(1)
                .unwrap()
                .split('"')
                .next()
                .unwrap();
            let computed = part
                .split("\"md5_computed\": \"")
                .nth(1)
                .unwrap()
                .split('"')
                .next()
                .unwrap();
            assert_eq!(md5, computed, "{part}");
        }
    }
}

#[test]
fn unindexed_bag_is_scanned() {
    let dir = tempfile::tempdir().unwrap();
    let bag = dir.path().join("unindexed.bag");
    let txt = samples().join("ecd_slider_depth/events.txt");
    let mut src = open(&txt, &OpenOptions::new().sensor(DAVIS240)).unwrap();
    let opts = EventBagOptions {
        batching: EventBatching::Count(2_000),
        writer: BagWriterOptions {
            chunk_threshold: 50_000,
            compression: BagCompression::Lz4,
        },
        ..EventBagOptions::default()
    };
    write_events_bag(&mut src, &bag, &opts).unwrap();
    // Zero index_pos, as a recording that was killed before closing leaves it.
    let mut b = std::fs::read(&bag).unwrap();
    let at = b.windows(10).position(|w| w == b"index_pos=").unwrap() + 10;
    b[at..at + 8].fill(0);
    std::fs::write(&bag, &b).unwrap();
    let conns = bag_connections(&bag).unwrap();
    assert_eq!((conns.len(), conns[0].message_count), (1, None));
    let got = read_all(&mut open(&bag, &OpenOptions::new()).unwrap()).unwrap();
    assert_eq!(got, ecd_events());
}

#[test]
fn bags_written_by_rosbags_read_back_exactly() {
    let Some(python) = python_with_rosbags() else {
        eprintln!("NOTE: skipping the rosbags-written bags: `python3 -c 'import rosbags'` fails (pip install rosbags)");
        return;
    };
    let script =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/write_bag_with_rosbags.py");
    let txt = samples().join("ecd_slider_depth/events.txt");
    let want = ecd_events().slice(0..12_345);
    for compression in ["none", "bz2", "lz4"] {
        let dir = tempfile::tempdir().unwrap();
        let bag = dir.path().join(format!("rosbags_{compression}.bag"));
        let out = std::process::Command::new(&python)
            .arg(&script)
            .arg(&txt)
            .arg(&bag)
            .arg(compression)
            .arg("3000")
            .arg("12345")
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{compression}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let mut r = open(&bag, &OpenOptions::new()).unwrap();
        assert_eq!(r.info().sensor, Some(DAVIS240));
        assert_eq!(read_all(&mut r).unwrap(), want, "{compression}");
    }
}
