//! `info`: counts, span, rate, polarity balance, layout and compression.

mod common;

use common::{meta, random_stream};
use eventlab_core::{SensorSize, TimeUnit};
use eventlab_events::{info, Compression, StandardWriter, WriteOptions};

#[test]
fn info_matches_hand_computed_summary() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("traverse.h5");
    let sensor = SensorSize::new(346, 260);
    let ev = random_stream(21, 12_345, sensor);
    let options = WriteOptions {
        compression: Compression::Deflate { level: 4 },
        chunk_events: 4096,
    };
    let mut w = StandardWriter::create_with(&path, &meta(sensor, TimeUnit::Us), &options).unwrap();
    w.append(&ev).unwrap();
    w.finish().unwrap();

    let i = info(&path).unwrap();
    let n_on = ev.p.iter().filter(|&&p| p == 1).count() as u64;
    let span = (ev.t[12_344] - ev.t[0]) as f64 / 1e6;
    assert_eq!(i.n_events, 12_345);
    assert_eq!((i.n_on, i.n_off), (n_on, 12_345 - n_on));
    assert_eq!((i.t_min, i.t_max), (Some(ev.t[0]), Some(ev.t[12_344])));
    assert!((i.span_s - span).abs() < 1e-12);
    assert!((i.rate_ev_per_s - 12_345.0 / span).abs() < 1e-6);
    assert_eq!(i.layout, "standard");
    assert_eq!(i.compression, "shuffle+deflate(4)");
    assert_eq!(i.chunk_events, Some(4096));
    assert_eq!(i.sensor, Some(sensor));
    assert_eq!(i.time_unit, TimeUnit::Us);
    assert_eq!(i.backwards_steps, 0);
    assert_eq!(i.camera, "DAVIS346");
    let x_max = *ev.x.iter().max().unwrap() + 1;
    assert_eq!(i.observed_extent.map(|s| s.width), Some(x_max));

    let text = i.to_string();
    assert!(text.contains("events:      12345"), "{text}");
    assert!(text.contains(&format!("{n_on} ON")), "{text}");
    assert!(text.contains("sensor:      346x260"), "{text}");
    let json = serde_json::to_value(&i).unwrap();
    assert_eq!(json["n_events"], 12_345);
    assert_eq!(json["time_unit"], "us");
}
