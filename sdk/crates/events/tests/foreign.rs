//! Foreign HDF5 layouts, each written here with the hdf5 crate in that layout, then read.

mod common;

use common::{drain, random_stream, write_ds};
use eventlab_core::{EventChunk, EventSource, SensorSize, TimeUnit};
use eventlab_events::{EventReader, EventsError, LayoutMapping, PolarityEncoding};
use hdf5::types::VarLenUnicode;

fn string_attr(loc: &hdf5::Location, name: &str, value: &str) {
    let v: VarLenUnicode = value.parse().unwrap();
    loc.new_attr::<VarLenUnicode>()
        .shape(())
        .create(name)
        .unwrap()
        .write_scalar(&v)
        .unwrap();
}

fn int_attr(loc: &hdf5::Location, name: &str, value: i64) {
    loc.new_attr::<i64>()
        .shape(())
        .create(name)
        .unwrap()
        .write_scalar(&value)
        .unwrap();
}

#[test]
fn eventlab_v0_bag_formatter_layout_with_lzf() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("brisbane.hdf5");
    let sensor = SensorSize::new(346, 260);
    let ev = random_stream(11, 30_000, sensor);
    let t_ns: Vec<u64> =
        ev.t.iter()
            .map(|&t| (t + 1_587_540_271_000_000_000) as u64)
            .collect();
    {
        let f = hdf5::File::create(&path).unwrap();
        string_attr(&f, "formatter", "BagEventFormatter");
        let g = f.create_group("events").unwrap();
        string_attr(&g, "topic", "/dvs/events");
        string_attr(&g, "message_type", "dvs_msgs/EventArray");
        let p: Vec<bool> = ev.p.iter().map(|&p| p == 1).collect();
        let lzf = || f.new_dataset_builder().chunk(10_000).lzf();
        lzf().with_data(&ev.x).create("events/x").unwrap();
        lzf().with_data(&ev.y).create("events/y").unwrap();
        lzf().with_data(&t_ns).create("events/t").unwrap();
        lzf().with_data(&p).create("events/p").unwrap();
    }
    // The upstream files carry no sensor size: the dataset declares it.
    let e = EventReader::open(&path).unwrap_err();
    assert!(matches!(e, EventsError::SensorUnknown { .. }), "{e}");
    let mut mapping = LayoutMapping::eventlab_v0();
    mapping.sensor = Some(sensor);
    let mut r = EventReader::open_with(&path, &mapping).unwrap();
    assert_eq!(r.meta().time_unit, TimeUnit::Ns);
    assert_eq!(r.compression(), "lzf");
    let got = drain(&mut r, 7000);
    assert_eq!(got.x, ev.x);
    assert_eq!(got.p, ev.p);
    assert_eq!(got.t, t_ns.iter().map(|&t| t as i64).collect::<Vec<_>>());
    let info = eventlab_events::info(&path).unwrap();
    assert_eq!(info.layout, "eventlab_v0");
    assert_eq!(info.sensor, None);
    assert_eq!(info.n_events, 30_000);
}

#[test]
fn nsavp_layout_gzip_with_units_attribute() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("R0_FA0_dvxplorer_left.h5");
    let sensor = SensorSize::new(640, 480);
    let ev = random_stream(12, 70_000, sensor);
    let tai: Vec<u64> =
        ev.t.iter()
            .map(|&t| (t + 1_650_000_037_000_000_000) as u64)
            .collect();
    {
        let f = hdf5::File::create(&path).unwrap();
        let g = f.create_group("events").unwrap();
        string_attr(&g, "ros_message_type", "dvs_msgs/EventArray");
        int_attr(&g, "width", 640);
        int_attr(&g, "height", 480);
        write_ds(&f, "events/x_coordinates", &ev.x, Some(32768), true);
        write_ds(&f, "events/y_coordinates", &ev.y, Some(32768), true);
        write_ds(&f, "events/timestamps", &tai, Some(32768), true);
        write_ds(&f, "events/polarities", &ev.p, Some(32768), true);
        string_attr(
            &f.dataset("events/timestamps").unwrap(),
            "units",
            "nanoseconds",
        );
    }
    let mut r = EventReader::open(&path).unwrap();
    assert_eq!(r.layout_name(), "nsavp");
    assert_eq!(r.meta().sensor, sensor);
    assert_eq!(r.meta().time_unit, TimeUnit::Ns);
    assert_eq!(r.compression(), "shuffle+deflate(6)");
    assert_eq!(r.backwards_steps(), Some(0));
    let got = drain(&mut r, 50_000);
    assert_eq!(got.t, tai.iter().map(|&t| t as i64).collect::<Vec<_>>());
    assert_eq!(
        (got.x, got.y, got.p),
        (ev.x.clone(), ev.y.clone(), ev.p.clone())
    );
    let t = tai[40_000] as i64;
    assert_eq!(
        r.seek_time(t).unwrap(),
        tai.iter().position(|&v| v as i64 >= t).unwrap() as u64
    );
}

#[test]
fn dsec_layout_applies_t_offset() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("events.h5");
    let sensor = SensorSize::new(640, 480);
    let mut ev = random_stream(13, 5000, sensor);
    let t0 = ev.t[0];
    for t in &mut ev.t {
        *t = (*t - t0) / 1000; // microseconds from 0
    }
    let t_us: Vec<u32> = ev.t.iter().map(|&t| t as u32).collect();
    let offset: i64 = 1_000_000_123;
    {
        let f = hdf5::File::create(&path).unwrap();
        f.create_group("events").unwrap();
        write_ds(&f, "events/p", &ev.p, Some(1024), true);
        write_ds(&f, "events/t", &t_us, Some(1024), true);
        write_ds(&f, "events/x", &ev.x, Some(1024), true);
        write_ds(&f, "events/y", &ev.y, Some(1024), true);
        f.new_dataset::<i64>()
            .create("t_offset")
            .unwrap()
            .write_scalar(&offset)
            .unwrap();
        let ms_to_idx: Vec<u64> = vec![0, 10, 20];
        write_ds(&f, "ms_to_idx", &ms_to_idx, None, false);
    }
    let mut r = EventReader::open(&path).unwrap();
    assert_eq!(r.layout_name(), "dsec");
    assert_eq!(r.meta().time_unit, TimeUnit::Us);
    assert_eq!(r.meta().sensor, sensor);
    let got = drain(&mut r, 999);
    assert_eq!(got.t, ev.t.iter().map(|&t| t + offset).collect::<Vec<_>>());
    assert_eq!(r.t_range(), Some((offset + ev.t[0], offset + ev.t[4999])));
    assert_eq!(
        r.seek_time(offset + ev.t[2500]).unwrap(),
        ev.t.iter().position(|&v| v >= ev.t[2500]).unwrap() as u64
    );
}

#[test]
fn e2vid_layout_float_seconds_and_bool_polarity() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("e2vid.h5");
    let sensor = SensorSize::new(240, 180);
    let n = 9000;
    let ts: Vec<f64> = (0..n).map(|i| 0.003811 + i as f64 * 1.9e-5).collect();
    let base = random_stream(14, n, sensor);
    let xs: Vec<i16> = base.x.iter().map(|&x| x as i16).collect();
    let ys: Vec<i16> = base.y.iter().map(|&y| y as i16).collect();
    let ps: Vec<bool> = base.p.iter().map(|&p| p == 1).collect();
    {
        let f = hdf5::File::create(&path).unwrap();
        f.create_group("events").unwrap();
        write_ds(&f, "events/xs", &xs, Some(4096), true);
        write_ds(&f, "events/ys", &ys, Some(4096), true);
        write_ds(&f, "events/ts", &ts, Some(4096), true);
        write_ds(&f, "events/ps", &ps, Some(4096), true);
        f.new_attr::<i64>()
            .shape(2)
            .create("sensor_resolution")
            .unwrap()
            .write_raw(&[180i64, 240])
            .unwrap();
    }
    let mut r = EventReader::open(&path).unwrap();
    assert_eq!(r.layout_name(), "e2vid");
    assert_eq!(
        r.meta().sensor,
        sensor,
        "sensor_resolution is [height, width]"
    );
    assert_eq!(r.meta().time_unit, TimeUnit::Us);
    let got = drain(&mut r, 4000);
    let expect_t: Vec<i64> = ts.iter().map(|&s| (s * 1e6).round() as i64).collect();
    assert_eq!(got.t, expect_t);
    assert_eq!(
        (got.x, got.y, got.p),
        (base.x.clone(), base.y.clone(), base.p.clone())
    );
    // Nanosecond output on request.
    let mut m = LayoutMapping::e2vid();
    m.float_time_output = Some(TimeUnit::Ns);
    let mut r = EventReader::open_with(&path, &m).unwrap();
    assert_eq!(r.meta().time_unit, TimeUnit::Ns);
    assert_eq!(drain(&mut r, 9000).t[1], (ts[1] * 1e9).round() as i64);
}

#[test]
fn declared_mapping_with_minus_one_plus_one_polarity() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("custom.h5");
    let sensor = SensorSize::new(128, 128);
    let ev = random_stream(15, 3000, sensor);
    let pol: Vec<i8> = ev.p.iter().map(|&p| if p == 1 { 1 } else { -1 }).collect();
    {
        let f = hdf5::File::create(&path).unwrap();
        f.create_group("cd").unwrap();
        write_ds(&f, "cd/time", &ev.t, None, false);
        write_ds(&f, "cd/col", &ev.x, None, false);
        write_ds(&f, "cd/row", &ev.y, Some(500), true);
        write_ds(&f, "cd/pol", &pol, None, false);
    }
    let yaml_like = r#"{"name": "lab", "group": "/cd", "t": "time", "x": "col", "y": "row", "p": "pol",
        "time_unit": "ns", "polarity": "minus_one_plus_one", "sensor": {"width": 128, "height": 128}}"#;
    let m: LayoutMapping = serde_json::from_str(yaml_like).unwrap();
    assert_eq!(m.polarity, PolarityEncoding::MinusOnePlusOne);
    let mut r = EventReader::open_with(&path, &m).unwrap();
    assert_eq!(r.layout_name(), "lab");
    let got: EventChunk = drain(&mut r, 1000);
    assert_eq!(got, ev);
    assert_eq!(r.info().sensor, Some(sensor));
    // Declaring 0/1 for a ±1 file fails with a hint.
    let mut wrong = m.clone();
    wrong.polarity = PolarityEncoding::ZeroOne;
    let mut r = EventReader::open_with(&path, &wrong).unwrap();
    let mut buf = EventChunk::default();
    let e = r.next_chunk(&mut buf, 3000).unwrap_err();
    assert!(e.to_string().contains("minus_one_plus_one"), "{e}");
}
