//! The constant-event-count variant (upstream `-mf`, UPSTREAM.md MM2.4 step 4b).
//!
//! Why: a fixed time window gives few events when the vehicle is slow and many when it is
//! fast; counting a fixed number of events *on the selected pixels only* makes each sparse
//! frame carry the same amount of information regardless of speed ("how many events do you
//! need?").
//!
//! As upstream (`create_event_frames_sparse_pixels`): keep only events on the selected
//! pixels; cut them into consecutive slices of `K = multiplier_factor · num_target_pixels`
//! events (no overlap; an incomplete last slice is dropped, as `slice_by_event_count`);
//! per slice count the events on each selected pixel (both polarities summed) and clip at
//! the burst threshold. A slice's place spans its first to its last event (`t_end` is
//! exclusive: last + 1); place ids are the slice indices 0, 1, …; these places are not the
//! host's frames.

use eventlab_core::{EventChunk, EventSource, Place};
use eventlab_matching::Descriptors;

use crate::error::SparseEventError;
use crate::saliency::Pixel;

/// Sparse descriptors and their places from an event stream.
#[derive(Debug, Clone, PartialEq)]
pub struct EventCountFrames {
    /// One descriptor per slice (ids = slice indices).
    pub descriptors: Descriptors,
    /// One place per slice.
    pub places: Vec<Place>,
}

/// How to slice one traverse's events.
#[derive(Debug, Clone, Copy)]
pub struct SliceSpec<'a> {
    /// Sensor width in pixels.
    pub width: usize,
    /// Sensor height in pixels.
    pub height: usize,
    /// The selected pixels, in descriptor order.
    pub pixels: &'a [Pixel],
    /// `K`: selected-pixel events per slice.
    pub events_per_frame: usize,
    /// Per-pixel count clip.
    pub burst_threshold: u32,
    /// Only events with `start <= t < end` are sliced (the span of the host's frames, so
    /// both variants see the same part of the recording: start offsets included); `None`
    /// uses the whole stream.
    pub span: Option<(i64, i64)>,
}

/// Builds constant-event-count sparse frames from `source`.
pub fn event_count_frames<S: EventSource>(
    source: &mut S,
    traverse: &'static str,
    spec: &SliceSpec<'_>,
) -> Result<EventCountFrames, SparseEventError> {
    let SliceSpec {
        width,
        height,
        pixels,
        events_per_frame,
        burst_threshold,
        span,
    } = *spec;
    let (span_start, span_end) = span.unwrap_or((i64::MIN, i64::MAX));
    if events_per_frame == 0 {
        return Err(SparseEventError::Params(
            "events per frame must be at least 1".into(),
        ));
    }
    let mut slot = vec![u32::MAX; width * height];
    for (k, p) in pixels.iter().enumerate() {
        slot[p.y as usize * width + p.x as usize] = k as u32;
    }
    let mut out = EventCountFrames {
        descriptors: Descriptors::new(pixels.len()),
        places: Vec::new(),
    };
    let mut counts = vec![0u32; pixels.len()];
    let mut row = vec![0f32; pixels.len()];
    let (mut in_slice, mut t_first) = (0usize, 0i64);
    let mut chunk = EventChunk::default();
    let mut seen = 0u64;
    'chunks: loop {
        let more =
            source
                .next_chunk(&mut chunk, 1 << 16)
                .map_err(|e| SparseEventError::Events {
                    traverse,
                    reason: e.to_string(),
                })?;
        if !more {
            break;
        }
        for i in 0..chunk.len() {
            let t = chunk.t[i];
            if t < span_start {
                continue;
            }
            if t >= span_end {
                break 'chunks;
            }
            let (x, y) = (chunk.x[i] as usize, chunk.y[i] as usize);
            if x >= width || y >= height {
                return Err(SparseEventError::Events {
                    traverse,
                    reason: format!(
                        "event {} at ({x}, {y}) lies outside the {width}x{height} sensor",
                        seen + i as u64
                    ),
                });
            }
            let k = slot[y * width + x];
            if k == u32::MAX {
                continue;
            }
            if in_slice == 0 {
                t_first = t;
            }
            counts[k as usize] += 1;
            in_slice += 1;
            if in_slice == events_per_frame {
                for (v, c) in row.iter_mut().zip(&counts) {
                    *v = (*c).min(burst_threshold) as f32;
                }
                let id = out.places.len() as u32;
                out.descriptors.push(id, &row)?;
                out.places.push(Place {
                    id,
                    t_start: t_first,
                    t_end: t + 1,
                    n_events: events_per_frame as u64,
                });
                counts.iter_mut().for_each(|c| *c = 0);
                in_slice = 0;
            }
        }
        seen += chunk.len() as u64;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use eventlab_core::{MemorySource, SensorSize, TimeUnit};

    #[test]
    fn slices_by_hand() {
        // 4x1 sensor, selected pixels x=1 and x=3; pixel 0 and 2 events are ignored.
        let mut ev = EventChunk::default();
        for (t, x, p) in [
            (1, 0, 1),
            (2, 1, 1),
            (3, 1, 0),
            (4, 2, 1),
            (5, 3, 1),
            (6, 1, 1),
            (7, 3, 0),
            (8, 1, 1),
        ] {
            ev.push(t, x, 0, p);
        }
        let mut src = MemorySource::new(ev, TimeUnit::Us, Some(SensorSize::new(4, 1)));
        let px = [Pixel { x: 1, y: 0 }, Pixel { x: 3, y: 0 }];
        let f = event_count_frames(&mut src, "reference", &spec(&px, 3, 2, None)).unwrap();
        // Selected events: t=2(x1) 3(x1) 5(x3) | 6(x1) 7(x3) 8(x1) → two full slices.
        assert_eq!(f.descriptors.data, vec![2.0, 1.0, 2.0, 1.0]);
        assert_eq!(
            f.places[0],
            Place {
                id: 0,
                t_start: 2,
                t_end: 6,
                n_events: 3
            }
        );
        assert_eq!(
            f.places[1],
            Place {
                id: 1,
                t_start: 6,
                t_end: 9,
                n_events: 3
            }
        );
        // Clipping at 1 and an incomplete tail (K = 4: 6 selected events → 1 slice).
        let mut src = MemorySource::new(src_events(), TimeUnit::Us, Some(SensorSize::new(4, 1)));
        let f = event_count_frames(&mut src, "reference", &spec(&px, 4, 1, None)).unwrap();
        assert_eq!(f.places.len(), 1);
        assert_eq!(f.descriptors.data, vec![1.0, 1.0]);
    }

    #[test]
    fn span_limits_the_events_sliced() {
        // Selected events at t = 2 3 5 6 7 8; the span [3, 8) keeps 3 5 6 7.
        let px = [Pixel { x: 1, y: 0 }, Pixel { x: 3, y: 0 }];
        let mut src = MemorySource::new(src_events(), TimeUnit::Us, Some(SensorSize::new(4, 1)));
        let f = event_count_frames(&mut src, "query", &spec(&px, 2, 9, Some((3, 8)))).unwrap();
        assert_eq!(f.places.len(), 2);
        assert_eq!((f.places[0].t_start, f.places[0].t_end), (3, 6));
        assert_eq!((f.places[1].t_start, f.places[1].t_end), (6, 8));
        // t=3 (x1), t=5 (x3) | t=6 (x1), t=7 (x3).
        assert_eq!(f.descriptors.data, vec![1.0, 1.0, 1.0, 1.0]);
    }

    fn spec(px: &[Pixel], k: usize, burst: u32, span: Option<(i64, i64)>) -> SliceSpec<'_> {
        SliceSpec {
            width: 4,
            height: 1,
            pixels: px,
            events_per_frame: k,
            burst_threshold: burst,
            span,
        }
    }

    fn src_events() -> EventChunk {
        let mut ev = EventChunk::default();
        for (t, x) in [(2, 1), (3, 1), (5, 3), (6, 1), (7, 3), (8, 1)] {
            ev.push(t, x, 0, 1);
        }
        ev
    }
}
