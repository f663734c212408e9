//! Frames of a real recording: the first 50,000 events of the Event Camera Dataset's
//! `slider_depth` (DAVIS240C), whose counts are known independently (SOURCES.md: 21,147 ON,
//! 28,853 OFF, t = 0.003811 .. 0.174156 s).

use eventlab_core::{EventChunk, FrameAccess, MemorySource, SensorSize, TimeUnit};
use eventlab_frames::{
    build_frames_file, generate_in_memory, FrameParams, FramesFile, HotPixelSet,
};
use std::path::PathBuf;

fn samples_dir() -> PathBuf {
    let dir = match std::env::var_os("EVENTLAB_SAMPLES") {
        Some(d) => PathBuf::from(d),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../../shared/data/samples"),
    };
    assert!(
        dir.is_dir(),
        "sample recordings not found at {} (set EVENTLAB_SAMPLES to the samples folder)",
        dir.display()
    );
    dir
}

/// Parses ECD text (`t x y p`, t in seconds with 9 decimals) into integer nanoseconds
/// without going through a float.
fn read_ecd(path: &std::path::Path) -> EventChunk {
    let text = std::fs::read_to_string(path).unwrap();
    let mut ev = EventChunk::default();
    for line in text.lines() {
        let f: Vec<&str> = line.split_whitespace().collect();
        let (s, frac) = f[0].split_once('.').unwrap();
        let ns = s.parse::<i64>().unwrap() * 1_000_000_000
            + format!("{frac:0<9}")[..9].parse::<i64>().unwrap();
        ev.push(
            ns,
            f[1].parse().unwrap(),
            f[2].parse().unwrap(),
            f[3].parse().unwrap(),
        );
    }
    ev
}

const SENSOR: SensorSize = SensorSize::new(240, 180);

#[test]
fn slider_depth_frames_keep_the_known_polarity_counts() {
    let ev = read_ecd(&samples_dir().join("ecd_slider_depth/events.txt"));
    assert_eq!(ev.len(), 50_000);
    let dir = tempfile::tempdir().unwrap();
    let dest = dir.path().join("slider.h5");
    let params = FrameParams::event_count(1000);
    build_frames_file(
        &mut || Ok(MemorySource::new(ev.clone(), TimeUnit::Ns, Some(SENSOR))),
        &params,
        "ecd",
        "",
        &dest,
    )
    .unwrap();
    let mut f = FramesFile::open(&dest).unwrap();
    assert_eq!(f.len(), 50);
    let hw = SENSOR.pixels();
    let (mut off, mut on) = (0u64, 0u64);
    let mut buf = Vec::new();
    for i in 0..f.len() {
        f.read_frame(i, &mut buf).unwrap();
        off += buf[..hw].iter().map(|&v| v as u64).sum::<u64>();
        on += buf[hw..].iter().map(|&v| v as u64).sum::<u64>();
        assert_eq!(f.place(i).n_events, 1000);
    }
    assert_eq!((on, off), (21_147, 28_853));
    assert_eq!(f.place(0).t_start, 3_811_000);
    assert_eq!(f.place(49).t_end, 174_156_000 + 1);

    // 10 ms windows from the first event: floor((0.174156 - 0.003811) / 0.010) = 17 frames.
    let (w, _) = generate_in_memory(
        &mut MemorySource::new(ev, TimeUnit::Ns, Some(SENSOR)),
        &FrameParams::time_window(10.0),
        HotPixelSet::empty(SENSOR),
    )
    .unwrap();
    assert_eq!(w.places.len(), 17);
    assert_eq!(w.places[16].t_end, 3_811_000 + 170_000_000);
}
