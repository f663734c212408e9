//! Streaming frame generation: events in, frames out, one open frame at a time.
//!
//! Why streaming: recordings are tens of millions of events and traverses have thousands
//! of frames; the original loaded or stacked them whole. Here memory is one `u32`
//! accumulator (`channels * height * width`) plus the chunk buffers, whatever the length of
//! the recording. Why it is fast: events arrive sorted, so the events of one time window
//! are a contiguous run found by binary search, and the inner loop is a bare scatter-add
//! without per-event division or branching; hot pixels are zeroed once per frame instead of
//! being tested per event (time windows). Reading can run on its own thread
//! ([`generate_frames_prefetched`]) so decompression overlaps counting; plain files read
//! by eventlab's reader are framed on every core instead ([`crate::parallel`], which gives
//! the same frames).
//!
//! The exact semantics (start tick, windows, partial frames, empty windows, hot pixels,
//! subsampling) are documented in [`crate::params`] and [`crate::subsample`].

use eventlab_core::{EventChunk, EventSource, MemoryFrames, Place, SensorSize, TimeUnit};

use crate::accumulator::Accumulator;
use crate::check::{self, ChunkChecker, Fault};
use crate::hot_pixels::HotPixelSet;
use crate::kernels;
use crate::params::{FrameMode, FrameParams, PolarityMode};
use crate::subsample::PlaceSubsampler;
use crate::FramesError;

/// Events requested from a source per chunk (3.25 MiB of columns).
///
/// Small enough that the chunks in flight between the reader thread and the counting
/// thread stay in the last-level cache: on the 50-million-event benchmark (plain file,
/// AMD EPYC, 16 MiB L3) reading alone took 0.10-0.11 s CPU with 2^18-event chunks and
/// 0.15-0.16 s with 2^20, and framing 0.23-0.28 s against 0.35-0.36 s. It is also the
/// standard writer's HDF5 chunk, so compressed reads decode whole chunks.
pub const DEFAULT_CHUNK_EVENTS: usize = 1 << 18;

/// Events per block of the counting loop (their `u32` cell indices, 16 KiB, stay in L1).
const COUNT_BLOCK: usize = 4096;

/// The shape and clock of the frames being generated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameLayout {
    /// Sensor geometry.
    pub sensor: SensorSize,
    /// 1 (summed) or 2 (OFF, ON).
    pub channels: usize,
    /// Unit of all timestamps.
    pub time_unit: TimeUnit,
}

impl FrameLayout {
    /// Values per frame (`channels * height * width`).
    pub fn frame_len(&self) -> usize {
        self.channels * self.sensor.pixels()
    }
}

/// Receives finished frames in order.
pub trait FrameSink {
    /// One kept frame. `window_index` is the frame's index before place subsampling (time
    /// window `k`, or the `k`-th full event-count frame); `counts` is
    /// `channels * height * width` values, row-major, channel-major.
    fn frame(&mut self, place: Place, window_index: u64, counts: &[u32])
        -> Result<(), FramesError>;

    /// The same call for a frame counted in 16 bits: every generator counts frames of at
    /// most 65,535 events in `u16` (`accumulator`), which halves the memory each frame
    /// passes through, and hands them over like this. The default widens the counts (one
    /// allocation per frame) and calls [`Self::frame`]; sinks that can take `u16` counts as
    /// they are (the frames file stores them so) override it.
    fn frame_u16(
        &mut self,
        place: Place,
        window_index: u64,
        counts: &[u16],
    ) -> Result<(), FramesError> {
        let wide: Vec<u32> = counts.iter().map(|&c| u32::from(c)).collect();
        self.frame(place, window_index, &wide)
    }
}

impl FrameSink for MemoryFrames {
    fn frame(
        &mut self,
        place: Place,
        _window_index: u64,
        counts: &[u32],
    ) -> Result<(), FramesError> {
        self.places.push(place);
        self.counts.extend_from_slice(counts);
        Ok(())
    }

    fn frame_u16(
        &mut self,
        place: Place,
        _window_index: u64,
        counts: &[u16],
    ) -> Result<(), FramesError> {
        self.places.push(place);
        self.counts.extend(counts.iter().map(|&c| u32::from(c)));
        Ok(())
    }
}

/// What a generation run saw.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct GenerationStats {
    /// Events read from the source.
    pub events_read: u64,
    /// Events before the start tick (ignored).
    pub events_before_start: u64,
    /// Events on hot pixels (removed).
    pub events_hot: u64,
    /// Events counted into kept frames.
    pub events_in_kept_frames: u64,
    /// Frames before place subsampling.
    pub frames_before_subsampling: u64,
    /// Frames kept.
    pub frames_kept: u64,
    /// The start tick (None when the stream was empty).
    pub start_tick: Option<i64>,
    /// The window length in ticks (time-window mode).
    pub window_ticks: Option<i64>,
}

enum ModeState {
    Window {
        w: i64,
        k: u64,
        end: i64,
    },
    Count {
        target: u64,
        k: u64,
        first_t: i64,
        last_t: i64,
    },
}

/// Turns a time-ordered event stream into frames, chunk by chunk.
pub struct FrameBuilder {
    layout: FrameLayout,
    params: FrameParams,
    hot: HotPixelSet,
    hot_linear: Vec<usize>,
    /// Checks each chunk pushed through [`Self::push`].
    checker: ChunkChecker,
    acc: Accumulator,
    /// Scratch: the cell index of each event of one counting block.
    cells: Vec<u32>,
    /// Counted (non-hot, for event counts) events in the open frame; for time windows this
    /// includes hot events until the frame is closed.
    acc_events: u64,
    mode: ModeState,
    start: Option<i64>,
    last_t: Option<i64>,
    subsampler: PlaceSubsampler,
    stats: GenerationStats,
}

impl FrameBuilder {
    /// A builder for `params` on a stream with `layout`, removing `hot` pixels.
    pub fn new(
        params: &FrameParams,
        layout: FrameLayout,
        hot: HotPixelSet,
    ) -> Result<Self, FramesError> {
        validate(params, layout, &hot)?;
        let mode = match params.mode {
            FrameMode::TimeWindow { .. } => {
                let w = params.window_ticks(layout.time_unit)?.unwrap_or(1);
                ModeState::Window { w, k: 0, end: 0 }
            }
            FrameMode::EventCount { events_per_frame } => ModeState::Count {
                target: events_per_frame,
                k: 0,
                first_t: 0,
                last_t: 0,
            },
        };
        let stats = GenerationStats {
            window_ticks: params.window_ticks(layout.time_unit)?,
            ..Default::default()
        };
        Ok(Self {
            layout,
            params: params.clone(),
            hot_linear: hot.linear_indices(),
            checker: ChunkChecker::new(layout.sensor),
            hot,
            acc: Accumulator::new(layout.frame_len()),
            cells: vec![0; COUNT_BLOCK],
            acc_events: 0,
            mode,
            start: None,
            last_t: None,
            subsampler: PlaceSubsampler::new(params.min_place_gap_ticks(layout.time_unit)),
            stats,
        })
    }

    /// The layout frames are produced in.
    pub fn layout(&self) -> FrameLayout {
        self.layout
    }

    /// Feeds the next chunk of events (in time order).
    pub fn push(
        &mut self,
        chunk: &EventChunk,
        sink: &mut dyn FrameSink,
    ) -> Result<(), FramesError> {
        self.checker.check(chunk)?;
        self.push_checked(chunk, sink)
    }

    /// [`Self::push`] for a chunk that a [`ChunkChecker`] of this stream has accepted (the
    /// prefetching reader thread checks chunks while this thread counts the previous one).
    fn push_checked(
        &mut self,
        chunk: &EventChunk,
        sink: &mut dyn FrameSink,
    ) -> Result<(), FramesError> {
        if chunk.is_empty() {
            return Ok(());
        }
        self.stats.events_read += chunk.len() as u64;
        self.last_t = chunk.t.last().copied();
        let start = match self.start {
            Some(s) => s,
            None => {
                let s = self.params.start_tick(chunk.t[0], self.layout.time_unit);
                self.start = Some(s);
                self.stats.start_tick = Some(s);
                if let ModeState::Window { w, end, .. } = &mut self.mode {
                    *end = s.saturating_add(*w);
                }
                s
            }
        };
        let skip = chunk.t.partition_point(|&t| t < start);
        self.stats.events_before_start += skip as u64;
        match self.mode {
            ModeState::Window { .. } => self.push_windows(chunk, skip, sink),
            ModeState::Count { .. } => self.push_counts(chunk, skip, sink),
        }
    }

    /// Ends the stream: the open (partial) frame is dropped; returns the statistics.
    pub fn finish(mut self) -> Result<GenerationStats, FramesError> {
        let mut stats = self.stats;
        if let (Some(start), Some(last)) = (self.start, self.last_t) {
            if last < start {
                return Err(FramesError::InvalidParams(format!(
                    "the start offset puts the first frame at tick {start}, after the last event (tick {last})"
                )));
            }
        }
        // Hot events of the dropped partial window were never attributed; count them now
        // so events_hot is the same for every mode.
        if matches!(self.mode, ModeState::Window { .. }) {
            let (channels, hw) = (self.layout.channels, self.layout.sensor.pixels());
            stats.events_hot += self.acc.remove_hot(&self.hot_linear, channels, hw);
        }
        Ok(stats)
    }

    /// Counts events `range` of `chunk` (validated: inside the sensor, polarity 0/1).
    ///
    /// Two passes per block of [`COUNT_BLOCK`] events: first every event's cell index
    /// (`(p * height + y) * width + x`, or `y * width + x` summed) in `u32` lanes, a loop
    /// without branches that is vectorised ([`kernels::cell_indices`]); then the scatter-add
    /// over those indices, whose only branch is the (never taken) bounds check. Measured
    /// about twice as fast as computing the index inside the scatter loop in `usize`.
    fn accumulate(&mut self, chunk: &EventChunk, range: std::ops::Range<usize>) {
        let w = u32::from(self.layout.sensor.width);
        let h = u32::from(self.layout.sensor.height);
        let (xs, ys, ps) = (
            &chunk.x[range.clone()],
            &chunk.y[range.clone()],
            &chunk.p[range],
        );
        let split = self.params.polarity == PolarityMode::Split;
        let blocks = xs
            .chunks(COUNT_BLOCK)
            .zip(ys.chunks(COUNT_BLOCK))
            .zip(ps.chunks(COUNT_BLOCK));
        for ((xb, yb), pb) in blocks {
            let cells = &mut self.cells[..xb.len()];
            // The chunk was checked (check::check_values) before it was pushed, so every
            // index is in range; the kernel's own verdict only repeats that.
            let valid = kernels::cell_indices(xb, yb, pb, w, h, split, cells);
            debug_assert!(valid);
            self.acc.add_cells(cells);
        }
        self.acc_events += xs.len() as u64;
    }

    fn push_windows(
        &mut self,
        chunk: &EventChunk,
        mut i: usize,
        sink: &mut dyn FrameSink,
    ) -> Result<(), FramesError> {
        let n = chunk.len();
        while i < n {
            let ModeState::Window { w, end, .. } = self.mode else {
                unreachable!()
            };
            let j = i + chunk.t[i..].partition_point(|&t| t < end);
            self.accumulate(chunk, i..j);
            i = j;
            if i < n {
                // An event at or after the window's end: the window is complete.
                self.close_window(sink)?;
                // Skip whole windows without events (each one an all-zero frame).
                let ModeState::Window { w: _, k, end } = self.mode else {
                    unreachable!()
                };
                let t = chunk.t[i];
                if t >= end {
                    let start = self.start.unwrap_or(0);
                    let target = (t.saturating_sub(start) / w) as u64;
                    let mut k = k;
                    while k < target {
                        self.close_window(sink)?;
                        k += 1;
                    }
                }
            }
        }
        Ok(())
    }

    fn close_window(&mut self, sink: &mut dyn FrameSink) -> Result<(), FramesError> {
        let ModeState::Window { w, k, end } = self.mode else {
            unreachable!()
        };
        let (channels, hw) = (self.layout.channels, self.layout.sensor.pixels());
        let hot = self.acc.remove_hot(&self.hot_linear, channels, hw);
        self.acc_events -= hot;
        self.stats.events_hot += hot;
        let place = Place {
            id: 0,
            t_start: end - w,
            t_end: end,
            n_events: self.acc_events,
        };
        self.emit(place, k, sink)?;
        self.mode = ModeState::Window {
            w,
            k: k + 1,
            end: end.saturating_add(w),
        };
        Ok(())
    }

    fn push_counts(
        &mut self,
        chunk: &EventChunk,
        mut i: usize,
        sink: &mut dyn FrameSink,
    ) -> Result<(), FramesError> {
        let n = chunk.len();
        let ModeState::Count { target, .. } = self.mode else {
            unreachable!()
        };
        if self.hot.is_empty() {
            while i < n {
                let take = ((target - self.acc_events) as usize).min(n - i);
                if self.acc_events == 0 {
                    self.set_count_first(chunk.t[i]);
                }
                self.accumulate(chunk, i..i + take);
                i += take;
                self.set_count_last(chunk.t[i - 1]);
                if self.acc_events == target {
                    self.close_count(sink)?;
                }
            }
            return Ok(());
        }
        let w = self.layout.sensor.width as usize;
        let hw = self.layout.sensor.pixels();
        let split = self.params.polarity == PolarityMode::Split;
        while i < n {
            let pix = chunk.y[i] as usize * w + chunk.x[i] as usize;
            if self.hot.mask()[pix] {
                self.stats.events_hot += 1;
            } else {
                if self.acc_events == 0 {
                    self.set_count_first(chunk.t[i]);
                }
                let c = if split { chunk.p[i] as usize } else { 0 };
                self.acc.add_one(c * hw + pix);
                self.acc_events += 1;
                self.set_count_last(chunk.t[i]);
                if self.acc_events == target {
                    self.close_count(sink)?;
                }
            }
            i += 1;
        }
        Ok(())
    }

    fn set_count_first(&mut self, t: i64) {
        if let ModeState::Count { first_t, .. } = &mut self.mode {
            *first_t = t;
        }
    }

    fn set_count_last(&mut self, t: i64) {
        if let ModeState::Count { last_t, .. } = &mut self.mode {
            *last_t = t;
        }
    }

    fn close_count(&mut self, sink: &mut dyn FrameSink) -> Result<(), FramesError> {
        let ModeState::Count {
            target,
            k,
            first_t,
            last_t,
        } = self.mode
        else {
            unreachable!()
        };
        let place = Place {
            id: 0,
            t_start: first_t,
            t_end: last_t.saturating_add(1),
            n_events: self.acc_events,
        };
        self.emit(place, k, sink)?;
        self.mode = ModeState::Count {
            target,
            k: k + 1,
            first_t: 0,
            last_t: 0,
        };
        Ok(())
    }

    fn emit(
        &mut self,
        mut place: Place,
        window_index: u64,
        sink: &mut dyn FrameSink,
    ) -> Result<(), FramesError> {
        self.stats.frames_before_subsampling += 1;
        if self.subsampler.keep(place.t_start) {
            place.id = u32::try_from(self.stats.frames_kept).map_err(|_| {
                FramesError::InvalidParams("more than 4 billion frames: use longer windows".into())
            })?;
            self.acc.give(place, window_index, sink)?;
            self.stats.frames_kept += 1;
            self.stats.events_in_kept_frames += place.n_events;
        }
        self.acc.clear();
        self.acc_events = 0;
        Ok(())
    }
}

/// The checks every generator makes before reading an event: the parameters, the layout
/// they are used with, and the hot pixels' sensor.
pub(crate) fn validate(
    params: &FrameParams,
    layout: FrameLayout,
    hot: &HotPixelSet,
) -> Result<(), FramesError> {
    params.validate()?;
    if layout.channels != params.polarity.channels() {
        return Err(FramesError::InvalidParams(format!(
            "layout has {} channels but polarity {:?} needs {}",
            layout.channels,
            params.polarity,
            params.polarity.channels()
        )));
    }
    if u32::try_from(layout.frame_len()).is_err() {
        return Err(FramesError::InvalidParams(format!(
            "a {} sensor with {} channels has {} cells per frame, more than frames \
             support (2^32 - 1)",
            layout.sensor,
            layout.channels,
            layout.frame_len()
        )));
    }
    if hot.sensor() != layout.sensor {
        return Err(FramesError::InvalidParams(format!(
            "hot pixels are for a {} sensor, the stream is {}",
            hot.sensor(),
            layout.sensor
        )));
    }
    Ok(())
}

/// The layout for `params` on a stream that declares `info`.
pub fn layout_for(
    info: &eventlab_core::StreamInfo,
    params: &FrameParams,
) -> Result<FrameLayout, FramesError> {
    let sensor = info.sensor.ok_or(FramesError::UnknownSensor)?;
    if sensor.pixels() == 0 {
        return Err(FramesError::InvalidParams(format!(
            "the source declares an empty sensor ({sensor})"
        )));
    }
    Ok(FrameLayout {
        sensor,
        channels: params.polarity.channels(),
        time_unit: info.time_unit,
    })
}

/// Generates frames from `source` on the calling thread.
pub fn generate_frames<S: EventSource>(
    source: &mut S,
    params: &FrameParams,
    hot: HotPixelSet,
    sink: &mut dyn FrameSink,
) -> Result<GenerationStats, FramesError> {
    let layout = layout_for(source.info(), params)?;
    let mut builder = FrameBuilder::new(params, layout, hot)?;
    let mut chunk = EventChunk::with_capacity(DEFAULT_CHUNK_EVENTS);
    while source
        .next_chunk(&mut chunk, DEFAULT_CHUNK_EVENTS)
        .map_err(FramesError::source)?
    {
        builder.push(&chunk, sink)?;
    }
    builder.finish()
}

/// Generates frames with reading (and decompression) on a second thread, so that I/O and
/// counting overlap. Memory: three chunk buffers of [`DEFAULT_CHUNK_EVENTS`] events.
pub fn generate_frames_prefetched<S: EventSource + Send>(
    source: &mut S,
    params: &FrameParams,
    hot: HotPixelSet,
    sink: &mut dyn FrameSink,
) -> Result<GenerationStats, FramesError> {
    let layout = layout_for(source.info(), params)?;
    let mut builder = FrameBuilder::new(params, layout, hot)?;
    // Each full chunk travels with the reader thread's verdict on its time order.
    let (full_tx, full_rx) = std::sync::mpsc::sync_channel::<(EventChunk, Option<Fault>)>(2);
    let (empty_tx, empty_rx) = std::sync::mpsc::channel::<EventChunk>();
    for _ in 0..3 {
        let _ = empty_tx.send(EventChunk::with_capacity(DEFAULT_CHUNK_EVENTS));
    }
    std::thread::scope(|scope| {
        // Time order is checked on the reader thread, on the `t` it just read; values on
        // this thread, on the x, y, p it reads to count (see `crate::check`); the earlier
        // fault of the two is reported.
        let mut checker = ChunkChecker::new(layout.sensor);
        let reader = scope.spawn(move || -> Result<(), FramesError> {
            while let Ok(mut chunk) = empty_rx.recv() {
                if !source
                    .next_chunk(&mut chunk, DEFAULT_CHUNK_EVENTS)
                    .map_err(FramesError::source)?
                {
                    return Ok(());
                }
                let order = checker.check_order(&chunk).err();
                let stop = order.is_some();
                if full_tx.send((chunk, order)).is_err() || stop {
                    return Ok(()); // the consumer stopped (it failed), or will: its error wins
                }
            }
            Ok(())
        });
        let mut result = Ok(());
        for (chunk, order) in full_rx.iter() {
            let values =
                check::check_values(&chunk, layout.sensor, builder.stats.events_read).err();
            let checked = match Fault::first(values, order) {
                Some(fault) => Err(fault.error),
                None => Ok(()),
            };
            if let Err(e) = checked.and_then(|()| builder.push_checked(&chunk, sink)) {
                result = Err(e);
                break;
            }
            let _ = empty_tx.send(chunk);
        }
        drop(full_rx);
        drop(empty_tx);
        let read = match reader.join() {
            Ok(read) => read,
            Err(panic) => std::panic::resume_unwind(panic),
        };
        result?;
        read
    })?;
    builder.finish()
}

/// Generates all frames of `source` into memory (tests and small traverses).
pub fn generate_in_memory<S: EventSource>(
    source: &mut S,
    params: &FrameParams,
    hot: HotPixelSet,
) -> Result<(MemoryFrames, GenerationStats), FramesError> {
    let layout = layout_for(source.info(), params)?;
    let mut frames = MemoryFrames {
        sensor: layout.sensor,
        channels: layout.channels,
        places: Vec::new(),
        counts: Vec::new(),
    };
    let stats = generate_frames(source, params, hot, &mut frames)?;
    Ok((frames, stats))
}
