//! Every real sample recording decodes to exactly the counts and time spans in
//! `shared/data/samples/SOURCES.md` (checked there with independent decoders).

mod support;

use eventlab_core::{EventSource, SensorSize, TimeUnit};
use eventlab_formats::{open, Format, FormatReader, OpenOptions};
use support::{samples, summarize};

#[test]
fn ecd_text_slider_depth() {
    let path = samples().join("ecd_slider_depth/events.txt");
    let mut r = open(&path, &OpenOptions::new()).unwrap();
    assert_eq!(r.format(), Format::EcdText);
    assert_eq!(r.info().time_unit, TimeUnit::Ns);
    let s = summarize(&mut r, 7777).unwrap();
    assert_eq!(s.n, 50_000);
    assert_eq!(s.first, Some(3_811_000));
    assert_eq!(s.last, Some(174_156_000));
    assert_eq!(s.on, 21_147);
    assert_eq!(s.n - s.on, 28_853);
    assert!(s.max_x < 240 && s.max_y < 180, "DAVIS240C bounds: {s:?}");
    assert_eq!(r.stats().events, 50_000);
    assert_eq!(r.stats().backwards, 0);
}

#[test]
fn ecd_text_exact_nanoseconds_of_first_lines() {
    let path = samples().join("ecd_slider_depth/events.txt");
    let mut r = open(&path, &OpenOptions::new().sensor(SensorSize::new(240, 180))).unwrap();
    let mut c = eventlab_core::EventChunk::default();
    r.next_chunk(&mut c, 2).unwrap();
    // 0.003811000 96 133 0 / 0.003820001 127 171 0
    assert_eq!(c.t, vec![3_811_000, 3_820_001]);
    assert_eq!((c.x[0], c.y[0], c.p[0]), (96, 133, 0));
    assert_eq!((c.x[1], c.y[1], c.p[1]), (127, 171, 0));
}

#[test]
fn evt2_raw_gen3() {
    let path = samples().join("prophesee/evt2_gen3_640x480.raw");
    let mut r = open(&path, &OpenOptions::new()).unwrap();
    assert_eq!(r.format(), Format::Evt2);
    assert_eq!(r.info().time_unit, TimeUnit::Us);
    assert_eq!(
        r.info().sensor,
        Some(SensorSize::new(640, 480)),
        "gen3 plugin ⇒ 640x480"
    );
    let s = summarize(&mut r, 100_000).unwrap();
    assert_eq!(s.n, 521_252);
    let span = s.last.unwrap() - s.first.unwrap();
    assert!(
        (95_000..97_000).contains(&span),
        "span {span} µs, SOURCES.md says 0.096 s"
    );
    assert_eq!(r.stats().backwards, 0);
    assert_eq!(r.stats().events_without_time, 0);
    eprintln!("evt2: {s:?} stats {:?}", r.stats());
}

#[test]
fn event_packet_evt3_bag() {
    let path = samples().join("rosbag/event_camera_msgs_evt3_640x480.bag");
    let mut r = open(&path, &OpenOptions::new()).unwrap();
    assert_eq!(r.format(), Format::RosBag);
    assert_eq!(r.info().time_unit, TimeUnit::Ns);
    assert_eq!(r.info().sensor, Some(SensorSize::new(640, 480)));
    let s = summarize(&mut r, 65_536).unwrap();
    eprintln!("bag: {s:?} stats {:?}", r.stats());
    assert_eq!(s.n, 343_474);
    let span = s.last.unwrap() - s.first.unwrap();
    assert!(
        (2_075_000_000..2_085_000_000).contains(&span),
        "span {span} ns, SOURCES.md says 2.08 s"
    );
    assert_eq!(r.stats().backwards, 0);
}

fn check_aedat4(file: &str, sensor: SensorSize, n: u64, span_us: std::ops::Range<i64>) {
    let path = samples().join(file);
    let mut r = open(&path, &OpenOptions::new()).unwrap();
    assert_eq!(r.format(), Format::Aedat4);
    assert_eq!(r.info().time_unit, TimeUnit::Us);
    assert_eq!(r.info().sensor, Some(sensor));
    let s = summarize(&mut r, 10_000).unwrap();
    eprintln!("{file}: {s:?} stats {:?}", r.stats());
    assert_eq!(s.n, n);
    let span = s.last.unwrap() - s.first.unwrap();
    assert!(span_us.contains(&span), "span {span} µs");
    assert_eq!(r.stats().backwards, 0);
}

#[test]
fn aedat4_davis346() {
    check_aedat4(
        "aedat4/davis346.aedat4",
        SensorSize::new(346, 260),
        78_830,
        2_355_000..2_365_000,
    );
}

#[test]
fn aedat4_dvxplorer() {
    check_aedat4(
        "aedat4/dvxplorer_320x240.aedat4",
        SensorSize::new(320, 240),
        111_954,
        585_000..595_000,
    );
}
