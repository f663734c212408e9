//! The frames cache: reuse, invalidation on every parameter, hot-pixel list content, and
//! concurrent builders of one key.

mod common;

use common::random_stream;
use eventlab_core::units::Quantity;
use eventlab_core::{FrameAccess, MemorySource, SensorSize, TimeUnit};
use eventlab_frames::{
    FrameCache, FrameMode, FrameParams, FramesFile, HotPixelDetection, PolarityMode, StartOffset,
};
use std::cell::Cell;

const SENSOR: SensorSize = SensorSize::new(8, 4);

#[test]
fn reuses_entries_and_rebuilds_on_any_change() {
    let dir = tempfile::tempdir().unwrap();
    let cache = FrameCache::new(dir.path().join("cache"));
    let ev = random_stream(11, 5000, SENSOR, &[(1, 1)]);
    let opened = Cell::new(0);
    let mut open = || {
        opened.set(opened.get() + 1);
        Ok(MemorySource::new(ev.clone(), TimeUnit::Us, Some(SENSOR)))
    };
    let list = dir.path().join("hot.txt");
    std::fs::write(&list, "1, 1\n").unwrap();
    let base = FrameParams::time_window(0.5);

    let first = cache.get_or_build_with("src-a", &base, &mut open).unwrap();
    assert!(first.built);
    let again = cache.get_or_build_with("src-a", &base, &mut open).unwrap();
    assert!(!again.built, "an unchanged key must be reused");
    assert_eq!(again.path, first.path);
    assert_eq!(opened.get(), 1);
    assert_eq!(
        FramesFile::open(&first.path).unwrap().cache_key(),
        first.key
    );

    let variants: Vec<(&str, String, FrameParams)> = vec![
        ("source", "src-b".into(), base.clone()),
        (
            "window",
            "src-a".into(),
            FrameParams {
                mode: FrameMode::TimeWindow { window_ms: 0.6 },
                ..base.clone()
            },
        ),
        (
            "mode",
            "src-a".into(),
            FrameParams {
                mode: FrameMode::EventCount {
                    events_per_frame: 50,
                },
                ..base.clone()
            },
        ),
        (
            "offset",
            "src-a".into(),
            FrameParams {
                start_offset: StartOffset::AfterFirstEvent(Quantity {
                    value: 1.0,
                    unit: TimeUnit::Ms,
                }),
                ..base.clone()
            },
        ),
        (
            "offset kind",
            "src-a".into(),
            FrameParams {
                start_offset: StartOffset::Absolute(Quantity {
                    value: 0.0,
                    unit: TimeUnit::S,
                }),
                ..base.clone()
            },
        ),
        (
            "polarity",
            "src-a".into(),
            FrameParams {
                polarity: PolarityMode::Summed,
                ..base.clone()
            },
        ),
        (
            "filter",
            "src-a".into(),
            FrameParams {
                filter_places_sec: 0.002,
                ..base.clone()
            },
        ),
        ("hot list", "src-a".into(), {
            let mut p = base.clone();
            p.hot_pixels.list_file = Some(list.clone());
            p
        }),
        ("hot detect", "src-a".into(), {
            let mut p = base.clone();
            p.hot_pixels.detect = Some(HotPixelDetection {
                max_count_over_median: 5.0,
            });
            p
        }),
    ];
    let mut keys = vec![first.key.clone()];
    for (what, src, params) in &variants {
        let e = cache.get_or_build_with(src, params, &mut open).unwrap();
        assert!(e.built, "changing {what} must not reuse a cache entry");
        assert!(
            !keys.contains(&e.key),
            "changing {what} must change the key"
        );
        keys.push(e.key.clone());
        let f = FramesFile::open(&e.path).unwrap();
        assert_eq!(f.params(), params);
    }
    // The hot-pixel list is keyed by content: same path, new content, new key.
    let mut with_list = base.clone();
    with_list.hot_pixels.list_file = Some(list.clone());
    let before = cache
        .get_or_build_with("src-a", &with_list, &mut open)
        .unwrap();
    assert!(!before.built);
    std::fs::write(&list, "2, 2\n").unwrap();
    let after = cache
        .get_or_build_with("src-a", &with_list, &mut open)
        .unwrap();
    assert!(after.built && after.key != before.key);
    assert_eq!(
        FramesFile::open(&after.path).unwrap().hot_pixels(),
        &[(2, 2)]
    );
}

#[test]
fn a_corrupt_entry_is_rebuilt() {
    let dir = tempfile::tempdir().unwrap();
    let cache = FrameCache::new(dir.path());
    let ev = random_stream(5, 2000, SENSOR, &[]);
    let mut open = || Ok(MemorySource::new(ev.clone(), TimeUnit::Us, Some(SENSOR)));
    let p = FrameParams::event_count(40);
    let e = cache.get_or_build_with("s", &p, &mut open).unwrap();
    std::fs::write(&e.path, b"garbage").unwrap();
    let again = cache.get_or_build_with("s", &p, &mut open).unwrap();
    assert!(again.built);
    assert!(FramesFile::open(&again.path).unwrap().len() > 10);
}

#[test]
fn concurrent_builders_of_one_key_both_succeed() {
    let dir = tempfile::tempdir().unwrap();
    let cache = FrameCache::new(dir.path());
    let ev = random_stream(8, 30_000, SENSOR, &[]);
    let p = FrameParams::time_window(0.2);
    let results: Vec<_> = std::thread::scope(|s| {
        let hs: Vec<_> = (0..3)
            .map(|_| {
                let (cache, ev, p) = (cache.clone(), ev.clone(), p.clone());
                s.spawn(move || {
                    cache.get_or_build_with("s", &p, &mut || {
                        Ok(MemorySource::new(ev.clone(), TimeUnit::Us, Some(SENSOR)))
                    })
                })
            })
            .collect();
        hs.into_iter().map(|h| h.join().unwrap().unwrap()).collect()
    });
    assert!(results.windows(2).all(|w| w[0].path == w[1].path));
    let mut f = FramesFile::open(&results[0].path).unwrap();
    let mut buf = Vec::new();
    f.read_frame(f.len() - 1, &mut buf).unwrap();
    // only the entry and its key sidecar remain (no temporary files)
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
}

#[test]
fn builds_from_a_standard_event_file() {
    use eventlab_events::{EventFileMeta, StandardWriter};
    let dir = tempfile::tempdir().unwrap();
    let ev = random_stream(21, 40_000, SENSOR, &[]);
    let src = dir.path().join("events.h5");
    let meta = EventFileMeta {
        time_unit: TimeUnit::Us,
        sensor: SENSOR,
        camera: String::new(),
        source_file: String::new(),
        source_sha256: String::new(),
    };
    let mut w = StandardWriter::create(&src, &meta).unwrap();
    w.append(&ev).unwrap();
    w.finish().unwrap();
    let sha = eventlab_core::cache_key::sha256_file(&src).unwrap();
    let cache = FrameCache::new(dir.path().join("cache"));
    let params = FrameParams::time_window(1.0);
    let path = cache.get_or_build(&src, &sha, &params).unwrap();
    let mut f = FramesFile::open(&path).unwrap();
    assert_eq!(f.source_checksum(), sha);
    let (want, _) = eventlab_frames::generate_in_memory(
        &mut MemorySource::new(ev, TimeUnit::Us, Some(SENSOR)),
        &params,
        eventlab_frames::HotPixelSet::empty(SENSOR),
    )
    .unwrap();
    assert_eq!(f.places(), want.places);
    let mut buf = Vec::new();
    let n = 2 * SENSOR.pixels();
    for i in 0..f.len() {
        f.read_frame(i, &mut buf).unwrap();
        assert_eq!(buf, want.counts[i * n..(i + 1) * n]);
    }
    let missing = cache
        .get_or_build(&dir.path().join("nope.h5"), "x", &params)
        .unwrap_err()
        .to_string();
    assert!(missing.contains("nope.h5"), "{missing}");
}
