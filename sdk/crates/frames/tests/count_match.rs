//! Reference ↔ query event-count matching: hand-computed cases, the naive reference on
//! random streams, and the guarantee that both traverses end with equal events per frame.

mod common;

use common::{random_stream, reference_frames};
use eventlab_core::{EventChunk, MemorySource, SensorSize, TimeUnit};
use eventlab_frames::{
    generate_in_memory, match_event_counts, FrameMode, FrameParams, HotPixelSet,
};

const SENSOR: SensorSize = SensorSize::new(6, 4);

fn src(ev: &EventChunk) -> impl FnMut() -> Result<MemorySource, eventlab_frames::FramesError> + '_ {
    move || Ok(MemorySource::new(ev.clone(), TimeUnit::Ms, Some(SENSOR)))
}

#[test]
fn hand_computed_mean_rounds_to_the_frame_size() {
    // windows of 10 ms from t=0: [0,10) 3 events, [10,20) none, [20,30) 4 events, then an
    // event at 30 closes the third window: M_ref = 7/3 = 2.33 -> N = 2.
    let mut r = EventChunk::default();
    for t in [0, 1, 2, 21, 22, 23, 24, 30] {
        r.push(t, 1, 1, 1);
    }
    // query: 5 events in each of 2 windows: M_query = 5.
    let mut q = EventChunk::default();
    for t in [0, 1, 2, 3, 4, 10, 11, 12, 13, 14, 20] {
        q.push(t, 2, 2, 0);
    }
    let p = FrameParams::time_window(10.0);
    let m = match_event_counts(&mut src(&r), &p, &mut src(&q), &p).unwrap();
    assert_eq!(m.reference_windows, 3);
    assert!((m.reference_mean_events_per_window - 7.0 / 3.0).abs() < 1e-12);
    assert_eq!(m.query_windows, 2);
    assert_eq!(m.query_mean_events_per_window, 5.0);
    assert_eq!(m.events_per_frame, 2);
    assert_eq!(
        m.reference.mode,
        FrameMode::EventCount {
            events_per_frame: 2
        }
    );
    assert_eq!(
        m.query.mode,
        FrameMode::EventCount {
            events_per_frame: 2
        }
    );
}

#[test]
fn matches_the_naive_mean_and_equalises_events_per_frame() {
    let r = random_stream(1, 20_000, SENSOR, &[]);
    let mut q = random_stream(2, 40_000, SENSOR, &[]);
    // the query is "driven twice as fast": twice the events in about the same span
    q.t.iter_mut().for_each(|t| *t /= 2);
    let p = FrameParams::time_window(3000.0);
    let m = match_event_counts(&mut src(&r), &p, &mut src(&q), &p).unwrap();
    let start = p.start_tick(r.t[0], TimeUnit::Ms);
    let naive = reference_frames(&r, SENSOR, &p, start, Some(3000), &[]);
    let total: u64 = naive.places.iter().map(|pl| pl.n_events).sum();
    let mean = total as f64 / naive.places.len() as f64;
    assert_eq!(m.reference_windows as usize, naive.places.len());
    assert!((m.reference_mean_events_per_window - mean).abs() < 1e-9);
    assert!(
        mean > 20.0,
        "the test needs a mean well above one event: {mean}"
    );
    assert_eq!(m.events_per_frame, mean.round() as u64);
    assert!(m.query_mean_events_per_window > 1.5 * m.reference_mean_events_per_window);
    let (rf, _) = generate_in_memory(
        &mut src(&r)().unwrap(),
        &m.reference,
        HotPixelSet::empty(SENSOR),
    )
    .unwrap();
    let (qf, _) = generate_in_memory(
        &mut src(&q)().unwrap(),
        &m.query,
        HotPixelSet::empty(SENSOR),
    )
    .unwrap();
    assert!(rf
        .places
        .iter()
        .chain(&qf.places)
        .all(|pl| pl.n_events == m.events_per_frame));
    // the reference keeps about as many places as it had windows
    let ratio = rf.places.len() as f64 / m.reference_windows as f64;
    assert!((0.9..=1.1).contains(&ratio), "{ratio}");
}

#[test]
fn rejects_inputs_the_rule_does_not_cover() {
    let r = random_stream(3, 1000, SENSOR, &[]);
    let a = FrameParams::time_window(3.0);
    let b = FrameParams::time_window(4.0);
    assert!(match_event_counts(&mut src(&r), &a, &mut src(&r), &b).is_err());
    let c = FrameParams::event_count(10);
    assert!(match_event_counts(&mut src(&r), &c, &mut src(&r), &c).is_err());
    let long = FrameParams::time_window(1e9);
    let e = match_event_counts(&mut src(&r), &long, &mut src(&r), &long).unwrap_err();
    assert!(e.to_string().contains("shorter than one"), "{e}");
}
