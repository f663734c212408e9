//! Shared test helpers: seeded random event streams and an independent, deliberately naive
//! reference implementation of the frame rules in `eventlab_frames::params`.
#![allow(dead_code)]

pub mod parallel;

use eventlab_core::{EventChunk, MemoryFrames, Place, SensorSize};
use eventlab_frames::{FrameMode, FrameParams, PolarityMode};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A random time-ordered stream: gaps drawn so that ties, dense bursts and long silences
/// (several empty windows) all occur; a few "hot" pixels fire far more often.
pub fn random_stream(seed: u64, n: usize, sensor: SensorSize, hot: &[(u16, u16)]) -> EventChunk {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut c = EventChunk::with_capacity(n);
    let mut t: i64 = rng.gen_range(-50..1000);
    for _ in 0..n {
        let r: f64 = rng.gen();
        t += if r < 0.2 {
            0
        } else if r < 0.97 {
            rng.gen_range(1..20)
        } else {
            rng.gen_range(100..2000)
        };
        let (x, y) = if !hot.is_empty() && rng.gen_bool(0.15) {
            hot[rng.gen_range(0..hot.len())]
        } else {
            (
                rng.gen_range(0..sensor.width),
                rng.gen_range(0..sensor.height),
            )
        };
        c.push(t, x, y, rng.gen_range(0..2));
    }
    c
}

/// Frames by the rules, computed the slow and obvious way over the whole recording.
pub fn reference_frames(
    ev: &EventChunk,
    sensor: SensorSize,
    params: &FrameParams,
    start: i64,
    window_ticks: Option<i64>,
    hot: &[(u16, u16)],
) -> MemoryFrames {
    let channels = if params.polarity == PolarityMode::Split {
        2
    } else {
        1
    };
    let (w, h) = (sensor.width as usize, sensor.height as usize);
    let is_hot = |x: u16, y: u16| hot.contains(&(x, y));
    let index = |x: u16, y: u16, p: u8| {
        let c = if channels == 2 { p as usize } else { 0 };
        c * w * h + y as usize * w + x as usize
    };
    let mut frames: Vec<(Place, Vec<u32>)> = Vec::new();
    match params.mode {
        FrameMode::TimeWindow { .. } => {
            let wt = window_ticks.unwrap();
            let t_last = *ev.t.last().unwrap();
            let n = if t_last >= start {
                (t_last - start) / wt
            } else {
                0
            };
            for k in 0..n {
                let (a, b) = (start + k * wt, start + (k + 1) * wt);
                let mut counts = vec![0u32; channels * w * h];
                let mut ne = 0;
                for i in 0..ev.len() {
                    if ev.t[i] >= a && ev.t[i] < b && !is_hot(ev.x[i], ev.y[i]) {
                        counts[index(ev.x[i], ev.y[i], ev.p[i])] += 1;
                        ne += 1;
                    }
                }
                frames.push((
                    Place {
                        id: 0,
                        t_start: a,
                        t_end: b,
                        n_events: ne,
                    },
                    counts,
                ));
            }
        }
        FrameMode::EventCount { events_per_frame } => {
            let kept: Vec<usize> = (0..ev.len())
                .filter(|&i| ev.t[i] >= start && !is_hot(ev.x[i], ev.y[i]))
                .collect();
            for group in kept.chunks(events_per_frame as usize) {
                if group.len() < events_per_frame as usize {
                    break;
                }
                let mut counts = vec![0u32; channels * w * h];
                for &i in group {
                    counts[index(ev.x[i], ev.y[i], ev.p[i])] += 1;
                }
                let place = Place {
                    id: 0,
                    t_start: ev.t[group[0]],
                    t_end: ev.t[*group.last().unwrap()] + 1,
                    n_events: group.len() as u64,
                };
                frames.push((place, counts));
            }
        }
    }
    // Place subsampling: keep the first, then each frame starting >= gap after the last kept.
    let gap = (params.filter_places_sec * 1e6).round() as i64; // tests use microseconds
    let mut out = MemoryFrames {
        sensor,
        channels,
        places: vec![],
        counts: vec![],
    };
    let mut last: Option<i64> = None;
    for (mut place, counts) in frames {
        let keep = match last {
            None => true,
            Some(l) => gap <= 0 || place.t_start - l >= gap,
        };
        if keep {
            last = Some(place.t_start);
            place.id = out.places.len() as u32;
            out.places.push(place);
            out.counts.extend(counts);
        }
    }
    out
}
