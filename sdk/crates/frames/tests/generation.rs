//! Frame generation against the naive reference in `common`, on seeded random streams, for
//! every mode and option, with random chunk boundaries.

mod common;

use common::{random_stream, reference_frames};
use eventlab_core::units::Quantity;
use eventlab_core::{EventChunk, MemoryFrames, MemorySource, SensorSize, TimeUnit};
use eventlab_frames::hot_pixels::resolve_hot_pixels;
use eventlab_frames::{
    generate_frames_prefetched, generate_in_memory, FrameBuilder, FrameLayout, FrameMode,
    FrameParams, FramesError, HotPixelDetection, HotPixelParams, HotPixelSet, PolarityMode,
    StartOffset,
};
use rand::{Rng, SeedableRng};

const SENSOR: SensorSize = SensorSize::new(7, 5);
const HOT: [(u16, u16); 2] = [(3, 1), (6, 4)];

/// The detection rule, written out independently: lower median of firing pixels' counts.
fn naive_detect(ev: &EventChunk, factor: f64) -> Vec<(u16, u16)> {
    let mut counts = std::collections::BTreeMap::new();
    for i in 0..ev.len() {
        *counts.entry((ev.x[i], ev.y[i])).or_insert(0u64) += 1;
    }
    let mut v: Vec<u64> = counts.values().copied().collect();
    v.sort();
    let m = v[(v.len() - 1) / 2] as f64;
    counts
        .into_iter()
        .filter(|&(_, c)| c as f64 > factor * m)
        .map(|(p, _)| p)
        .collect()
}

fn offsets() -> Vec<StartOffset> {
    vec![
        StartOffset::default(),
        StartOffset::AfterFirstEvent(Quantity {
            value: 0.3,
            unit: TimeUnit::Ms,
        }),
        StartOffset::Absolute(Quantity {
            value: -5.0,
            unit: TimeUnit::S,
        }),
        StartOffset::Absolute(Quantity {
            value: 20_000.0,
            unit: TimeUnit::Us,
        }),
    ]
}

/// Runs the builder with random chunk sizes (1..=max) so every boundary case is crossed.
fn run_chunked(
    ev: &EventChunk,
    params: &FrameParams,
    hot: HotPixelSet,
    seed: u64,
) -> Result<MemoryFrames, FramesError> {
    let layout = FrameLayout {
        sensor: SENSOR,
        channels: params.polarity.channels(),
        time_unit: TimeUnit::Us,
    };
    let mut b = FrameBuilder::new(params, layout, hot)?;
    let mut out = MemoryFrames {
        sensor: SENSOR,
        channels: layout.channels,
        places: vec![],
        counts: vec![],
    };
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut i = 0;
    while i < ev.len() {
        let n = rng.gen_range(1..=200).min(ev.len() - i);
        b.push(&ev.slice(i..i + n), &mut out)?;
        i += n;
    }
    b.finish()?;
    Ok(out)
}

#[test]
fn every_mode_matches_the_reference() {
    let dir = tempfile::tempdir().unwrap();
    let list = dir.path().join("hot.txt");
    std::fs::write(&list, "3, 1\n6, 4\n").unwrap();
    let modes = [
        FrameMode::TimeWindow { window_ms: 0.05 },
        FrameMode::TimeWindow { window_ms: 0.333 },
        FrameMode::EventCount {
            events_per_frame: 7,
        },
        FrameMode::EventCount {
            events_per_frame: 100,
        },
    ];
    let hot_options = [
        HotPixelParams::default(),
        HotPixelParams {
            list_file: Some(list.clone()),
            detect: None,
        },
        HotPixelParams {
            list_file: None,
            detect: Some(HotPixelDetection {
                max_count_over_median: 3.0,
            }),
        },
    ];
    let mut cases = 0;
    let mut empty_frames_seen = 0;
    for seed in 0..3u64 {
        let ev = random_stream(seed, 3000, SENSOR, &HOT);
        for mode in modes {
            for offset in offsets() {
                for polarity in [PolarityMode::Split, PolarityMode::Summed] {
                    for hot_params in &hot_options {
                        for filter in [0.0, 0.0004] {
                            let params = FrameParams {
                                mode,
                                start_offset: offset,
                                polarity,
                                hot_pixels: hot_params.clone(),
                                filter_places_sec: filter,
                            };
                            let hot_list: Vec<(u16, u16)> =
                                match (&hot_params.list_file, hot_params.detect) {
                                    (Some(_), _) => HOT.to_vec(),
                                    (None, Some(d)) => naive_detect(&ev, d.max_count_over_median),
                                    _ => vec![],
                                };
                            let hot = resolve_hot_pixels(hot_params, SENSOR, &mut || {
                                Ok(MemorySource::new(ev.clone(), TimeUnit::Us, Some(SENSOR)))
                            })
                            .unwrap();
                            assert_eq!(
                                hot.pixels().len(),
                                hot_list.len(),
                                "hot pixels for {hot_params:?}"
                            );
                            let start = params.start_tick(ev.t[0], TimeUnit::Us);
                            let wt = params.window_ticks(TimeUnit::Us).unwrap();
                            let want = reference_frames(&ev, SENSOR, &params, start, wt, &hot_list);
                            let got =
                                run_chunked(&ev, &params, hot.clone(), seed * 7 + cases).unwrap();
                            assert_eq!(
                                got.places, want.places,
                                "places differ for {params:?} seed {seed}"
                            );
                            assert!(
                                got.counts == want.counts,
                                "counts differ for {params:?} seed {seed}"
                            );
                            let mut src = MemorySource::new(ev.clone(), TimeUnit::Us, Some(SENSOR));
                            let (whole, stats) =
                                generate_in_memory(&mut src, &params, hot).unwrap();
                            assert_eq!(whole, got);
                            assert_eq!(stats.frames_kept as usize, got.places.len());
                            empty_frames_seen +=
                                got.places.iter().filter(|p| p.n_events == 0).count();
                            cases += 1;
                        }
                    }
                }
            }
        }
    }
    assert_eq!(cases, 3 * 4 * 4 * 2 * 3 * 2);
    assert!(
        empty_frames_seen > 0,
        "the streams must exercise empty windows"
    );
}

/// Frames of many thousand events (longer than the builder's internal counting blocks)
/// on a sensor that is not square, read in large and odd chunks, equal the reference.
#[test]
fn large_frames_on_a_wide_sensor_match_the_reference() {
    let sensor = SensorSize::new(346, 3);
    let ev = random_stream(9, 60_000, sensor, &[]);
    let modes = [
        FrameMode::TimeWindow { window_ms: 600.0 },
        FrameMode::EventCount {
            events_per_frame: 13_001,
        },
    ];
    for mode in modes {
        for polarity in [PolarityMode::Split, PolarityMode::Summed] {
            let params = FrameParams {
                polarity,
                ..FrameParams::time_window(1.0)
            };
            let params = FrameParams { mode, ..params };
            let start = params.start_tick(ev.t[0], TimeUnit::Us);
            let wt = params.window_ticks(TimeUnit::Us).unwrap();
            let want = reference_frames(&ev, sensor, &params, start, wt, &[]);
            assert!(want.places.len() >= 3, "{params:?}");
            assert!(
                want.places.iter().any(|p| p.n_events > 3 * 4096),
                "{params:?} must have frames longer than a counting block"
            );
            let layout = FrameLayout {
                sensor,
                channels: polarity.channels(),
                time_unit: TimeUnit::Us,
            };
            let mut b = FrameBuilder::new(&params, layout, HotPixelSet::empty(sensor)).unwrap();
            let mut got = MemoryFrames {
                sensor,
                channels: layout.channels,
                places: vec![],
                counts: vec![],
            };
            for piece in ev.t.chunks(17_001).scan(0, |i, c| {
                let r = *i..*i + c.len();
                *i += c.len();
                Some(r)
            }) {
                b.push(&ev.slice(piece), &mut got).unwrap();
            }
            b.finish().unwrap();
            assert_eq!(got.places, want.places, "{params:?}");
            assert!(got.counts == want.counts, "counts differ for {params:?}");
        }
    }
}

#[test]
fn prefetched_generation_equals_single_threaded() {
    let ev = random_stream(42, 50_000, SENSOR, &HOT);
    let params = FrameParams::time_window(0.2);
    let mut a = MemorySource::new(ev.clone(), TimeUnit::Us, Some(SENSOR));
    let (want, _) = generate_in_memory(&mut a, &params, HotPixelSet::empty(SENSOR)).unwrap();
    let mut b = MemorySource::new(ev, TimeUnit::Us, Some(SENSOR));
    let mut got = MemoryFrames {
        sensor: SENSOR,
        channels: 2,
        places: vec![],
        counts: vec![],
    };
    generate_frames_prefetched(&mut b, &params, HotPixelSet::empty(SENSOR), &mut got).unwrap();
    assert_eq!(got, want);
    assert!(want.places.len() > 100);
}

#[test]
fn hand_computed_windows() {
    // Window 10 ticks from t=0: events at 0,3 | 12 | (empty) | 35 ; the window [30,40) is
    // partial (no event at >= 40) and is dropped.
    let mut ev = EventChunk::default();
    ev.push(0, 1, 0, 0);
    ev.push(3, 1, 0, 1);
    ev.push(12, 0, 0, 1);
    ev.push(35, 0, 0, 0);
    let sensor = SensorSize::new(2, 1);
    let mut src = MemorySource::new(ev, TimeUnit::Ms, Some(sensor));
    let (f, stats) = generate_in_memory(
        &mut src,
        &FrameParams::time_window(10.0),
        HotPixelSet::empty(sensor),
    )
    .unwrap();
    assert_eq!(f.places.len(), 3);
    assert_eq!(
        f.places
            .iter()
            .map(|p| (p.t_start, p.t_end, p.n_events))
            .collect::<Vec<_>>(),
        vec![(0, 10, 2), (10, 20, 1), (20, 30, 0)]
    );
    // [OFF x0, OFF x1, ON x0, ON x1] per frame
    assert_eq!(f.counts, vec![0, 1, 0, 1, 0, 0, 1, 0, 0, 0, 0, 0]);
    assert_eq!(stats.events_read, 4);
    assert_eq!(stats.window_ticks, Some(10));
}

#[test]
fn bad_streams_are_rejected_with_the_event_index() {
    let sensor = SensorSize::new(4, 4);
    let mut ev = EventChunk::default();
    ev.push(5, 1, 1, 0);
    ev.push(4, 1, 1, 0);
    let mut src = MemorySource::new(ev, TimeUnit::Us, Some(sensor));
    let e = generate_in_memory(
        &mut src,
        &FrameParams::time_window(1.0),
        HotPixelSet::empty(sensor),
    )
    .unwrap_err();
    assert!(e.to_string().contains("backwards at event 1"), "{e}");
    let mut ev = EventChunk::default();
    ev.push(5, 1, 9, 0);
    let mut src = MemorySource::new(ev, TimeUnit::Us, Some(sensor));
    let e = generate_in_memory(
        &mut src,
        &FrameParams::time_window(1.0),
        HotPixelSet::empty(sensor),
    )
    .unwrap_err();
    assert!(e.to_string().contains("outside the 4x4 sensor"), "{e}");
    let mut ev = EventChunk::default();
    ev.push(5, 1, 1, 0);
    let mut src = MemorySource::new(ev.clone(), TimeUnit::Us, None);
    assert!(matches!(
        generate_in_memory(
            &mut src,
            &FrameParams::time_window(1.0),
            HotPixelSet::empty(sensor)
        ),
        Err(FramesError::UnknownSensor)
    ));
    let mut p = FrameParams::time_window(1.0);
    p.start_offset = StartOffset::Absolute(Quantity {
        value: 1.0,
        unit: TimeUnit::S,
    });
    let mut src = MemorySource::new(ev, TimeUnit::Us, Some(sensor));
    let e = generate_in_memory(&mut src, &p, HotPixelSet::empty(sensor)).unwrap_err();
    assert!(e.to_string().contains("after the last event"), "{e}");
}

/// The prefetching path checks chunks on its reader thread: bad events anywhere in a long
/// stream (first event of a later chunk, deep inside one) give the same error, naming the
/// same stream index, as the single-threaded path.
#[test]
fn prefetched_generation_rejects_bad_events_like_the_single_threaded_path() {
    let sensor = SensorSize::new(16, 8);
    let n = 2 * eventlab_frames::generate::DEFAULT_CHUNK_EVENTS + 1000;
    let good = random_stream(5, n, sensor, &[]);
    let at_chunk_start = eventlab_frames::generate::DEFAULT_CHUNK_EVENTS;
    type Spoil = fn(&mut EventChunk, usize);
    let cases: [(usize, Spoil, &str); 3] = [
        (
            at_chunk_start,
            |e, i| e.t[i] = e.t[i - 1] - 1,
            "backwards at event",
        ),
        (n - 7, |e, i| e.p[i] = 2, "has polarity 2"),
        (12_345, |e, i| e.y[i] = 8, "outside the 16x8 sensor"),
    ];
    for (index, spoil, what) in cases {
        let mut ev = good.clone();
        spoil(&mut ev, index);
        let params = FrameParams::event_count(5000);
        let mut a = MemorySource::new(ev.clone(), TimeUnit::Us, Some(sensor));
        let single = generate_in_memory(&mut a, &params, HotPixelSet::empty(sensor)).unwrap_err();
        let mut b = MemorySource::new(ev, TimeUnit::Us, Some(sensor));
        let mut sink = MemoryFrames {
            sensor,
            channels: 2,
            places: vec![],
            counts: vec![],
        };
        let prefetched =
            generate_frames_prefetched(&mut b, &params, HotPixelSet::empty(sensor), &mut sink)
                .unwrap_err();
        let msg = prefetched.to_string();
        assert_eq!(msg, single.to_string());
        assert!(msg.contains(what), "{msg}");
        assert!(msg.contains(&format!("event {index}")), "{msg}");
    }
}
