//! [`EventReader`]: the one reader for the standard file and every known foreign layout.
//!
//! Whatever the layout, the reader hands out [`EventChunk`]s in eventlab's conventions
//! (`t` i64 ticks of [`EventFileMeta::time_unit`], `x`/`y` u16 inside the sensor, `p` 0/1),
//! streams them through [`EventSource`], and gives random access by index and by time.
//!
//! Time order: the standard writer refuses out-of-order events, so standard files are only
//! checked as they stream (an error names the first backwards event). Foreign files are
//! scanned once at open: the backwards steps are counted, and the file is refused
//! ([`OnUnsorted::Reject`], the default) or sorted in memory ([`OnUnsorted::Sort`], a stable
//! sort by time: events with equal timestamps keep their file order). `seek_time` relies on
//! that order; it binary-searches per-chunk first timestamps (kept in memory once seen)
//! and then one decoded chunk in memory, so a seek costs a handful of chunk decodes, not
//! one HDF5 read per probe.

use crate::column::{Column, ColumnData};
use crate::convert::{self, Ctx, TimeScale};
use crate::detect::{self, Offset};
use crate::error::EventsError;
use crate::layout::{LayoutMapping, PolarityEncoding};
use crate::meta::EventFileMeta;
use crate::open::open_hdf5;
use crate::rawchunk::read_columns;
use eventlab_core::{EventChunk, EventSource, SensorSize, StreamInfo, TimeUnit};
use std::ops::Range;
use std::path::{Path, PathBuf};

/// What to do with a file whose timestamps go backwards.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OnUnsorted {
    /// Refuse the file, naming the first backwards event and the number of backwards steps.
    #[default]
    Reject,
    /// Sort all events by time in memory (stable), then serve them from memory.
    Sort,
}

/// Options for opening a file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub struct ReadOptions {
    /// What to do with out-of-order timestamps.
    #[serde(default)]
    pub on_unsorted: OnUnsorted,
}

/// The order policy used internally: the public options plus counting-only for `info`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Policy {
    Reject,
    Sort,
    /// Count backward steps but accept the file (for `info`).
    Count,
}

impl From<OnUnsorted> for Policy {
    fn from(o: OnUnsorted) -> Self {
        match o {
            OnUnsorted::Reject => Policy::Reject,
            OnUnsorted::Sort => Policy::Sort,
        }
    }
}

/// Events per seek block when the `t` dataset is not chunked.
const CONTIGUOUS_BLOCK: u64 = 1 << 16;
/// Events per read while scanning the time column at open.
const SCAN_EVENTS: u64 = 1 << 21;

struct FileColumns {
    t: Column,
    x: Column,
    y: Column,
    p: Column,
    scale: TimeScale,
    polarity: PolarityEncoding,
    // Kept last so the datasets close before the file.
    _file: hdf5::File,
}

enum Backing {
    File(Box<FileColumns>),
    Memory(EventChunk),
}

/// First timestamp of each seek block, filled in as blocks are seen.
struct SeekIndex {
    block: u64,
    firsts: Vec<Option<i64>>,
}

/// Reads events from an HDF5 event file (standard or foreign layout).
pub struct EventReader {
    path: PathBuf,
    layout: String,
    compression: String,
    chunk_events: Option<u64>,
    meta: EventFileMeta,
    sensor: Option<SensorSize>,
    info: StreamInfo,
    len: u64,
    pos: u64,
    /// Index and timestamp of the last event handed out by `next_chunk`.
    last: Option<(u64, i64)>,
    backwards_steps: Option<u64>,
    sorted_in_memory: bool,
    /// Whether streamed chunks are checked (sensor bounds, time order); see
    /// [`EventReader::set_stream_checks`].
    stream_checks: bool,
    seek: SeekIndex,
    backing: Backing,
}

impl EventReader {
    /// Opens `path`, detecting its layout (standard, Event-LAB v0, NSAVP, DSEC, e2vid).
    pub fn open(path: &Path) -> Result<Self, EventsError> {
        Self::open_impl(path, None, Policy::Reject, true)
    }

    /// Opens `path` with a declared layout.
    pub fn open_with(path: &Path, mapping: &LayoutMapping) -> Result<Self, EventsError> {
        Self::open_impl(path, Some(mapping), Policy::Reject, true)
    }

    /// Opens `path` with options, and optionally a declared layout (`None`: detect).
    pub fn open_with_options(
        path: &Path,
        mapping: Option<&LayoutMapping>,
        options: ReadOptions,
    ) -> Result<Self, EventsError> {
        Self::open_impl(path, mapping, options.on_unsorted.into(), true)
    }

    /// Opens for `info`: a missing sensor size is allowed (reported as unknown).
    pub(crate) fn open_for_info(
        path: &Path,
        mapping: Option<&LayoutMapping>,
    ) -> Result<Self, EventsError> {
        Self::open_impl(path, mapping, Policy::Count, false)
    }

    fn open_impl(
        path: &Path,
        mapping: Option<&LayoutMapping>,
        policy: Policy,
        require_sensor: bool,
    ) -> Result<Self, EventsError> {
        let file = open_hdf5(path)?;
        let mapping = match mapping {
            Some(m) => m.clone(),
            None => detect::detect(&file, path)?,
        };
        let resolved = detect::resolve(&file, &mapping, path)?;
        if require_sensor && resolved.sensor.is_none() {
            return Err(EventsError::SensorUnknown {
                path: path.to_path_buf(),
            });
        }
        let t = Column::open(&file, path, &mapping.resolve(&mapping.t), "t")?;
        let x = Column::open(&file, path, &mapping.resolve(&mapping.x), "x")?;
        let y = Column::open(&file, path, &mapping.resolve(&mapping.y), "y")?;
        let p = Column::open(&file, path, &mapping.resolve(&mapping.p), "p")?;
        if t.len != x.len || t.len != y.len || t.len != p.len {
            return Err(EventsError::ColumnLengths {
                path: path.to_path_buf(),
                lengths: format!(
                    "{}={}, {}={}, {}={}, {}={}",
                    t.name, t.len, x.name, x.len, y.name, y.len, p.name, p.len
                ),
            });
        }
        let offset = match &mapping.time_offset {
            Some(name) => Some(detect::read_offset(&file, &mapping.resolve(name), path)?),
            None => None,
        };
        let (scale, output_unit) = time_scale(path, &t, resolved.stored_unit, &mapping, offset)?;
        let compression = crate::filters::describe(&t.ds.filters());
        let chunk_events = t.ds.chunk().and_then(|c| c.first().map(|&n| n as u64));
        let len = t.len;
        let block = chunk_events.unwrap_or(CONTIGUOUS_BLOCK).max(1);
        let n_blocks = len.div_ceil(block) as usize;
        let meta = EventFileMeta {
            time_unit: output_unit,
            sensor: resolved.sensor.unwrap_or(SensorSize::new(0, 0)),
            camera: resolved.camera,
            source_file: resolved.source_file,
            source_sha256: resolved.source_sha256,
        };
        let info = StreamInfo {
            time_unit: output_unit,
            sensor: resolved.sensor,
            n_events: Some(len),
            t_range: None,
        };
        let mut reader = Self {
            path: path.to_path_buf(),
            layout: mapping.name.clone(),
            compression,
            chunk_events,
            meta,
            sensor: resolved.sensor,
            info,
            len,
            pos: 0,
            last: None,
            backwards_steps: None,
            sorted_in_memory: false,
            stream_checks: true,
            seek: SeekIndex {
                block,
                firsts: vec![None; n_blocks],
            },
            backing: Backing::File(Box::new(FileColumns {
                t,
                x,
                y,
                p,
                scale,
                polarity: mapping.polarity,
                _file: file,
            })),
        };
        let written_sorted = mapping.name == "standard";
        if !written_sorted || policy != Policy::Reject {
            reader.scan_order(policy)?;
        }
        if reader.info.t_range.is_none() && len > 0 {
            let first = reader.read_t(0..1)?[0];
            let last = reader.read_t(len - 1..len)?[0];
            reader.info.t_range = Some((first, last));
        }
        Ok(reader)
    }

    /// Reads the whole time column once: counts backward steps, fills the seek index and
    /// refuses or sorts according to `policy`.
    fn scan_order(&mut self, policy: Policy) -> Result<(), EventsError> {
        let block = self.seek.block;
        let step = (SCAN_EVENTS / block).max(1) * block;
        let mut steps = 0u64;
        let mut first_bad: Option<(u64, i64, i64)> = None;
        let mut prev: Option<i64> = None;
        let (mut t_min, mut t_max) = (i64::MAX, i64::MIN);
        let mut start = 0u64;
        while start < self.len {
            let end = (start + step).min(self.len);
            let t = self.read_t(start..end)?;
            for b in (start..end).step_by(block as usize) {
                self.seek.firsts[(b / block) as usize] = Some(t[(b - start) as usize]);
            }
            for (i, &v) in t.iter().enumerate() {
                if let Some(pv) = prev {
                    if v < pv {
                        steps += 1;
                        if first_bad.is_none() {
                            first_bad = Some((start + i as u64, v, pv));
                        }
                    }
                }
                prev = Some(v);
                t_min = t_min.min(v);
                t_max = t_max.max(v);
            }
            start = end;
        }
        self.backwards_steps = Some(steps);
        let Some((index, t, previous)) = first_bad else {
            return Ok(());
        };
        match policy {
            Policy::Count => Ok(()),
            Policy::Reject => Err(EventsError::TimeBackwards {
                path: self.path.clone(),
                index,
                t,
                previous,
                count_note: format!(", {steps} backward steps in total"),
            }),
            Policy::Sort => {
                let all = self.read_range_unchecked(0..self.len, None)?;
                let sorted = sort_by_time(all);
                self.info.t_range = Some((t_min, t_max));
                for (b, first) in self.seek.firsts.iter_mut().enumerate() {
                    *first = sorted.t.get(b * block as usize).copied();
                }
                self.backing = Backing::Memory(sorted);
                self.sorted_in_memory = true;
                Ok(())
            }
        }
    }

    /// The file's metadata (time unit of the handed-out timestamps, sensor, provenance).
    pub fn meta(&self) -> &EventFileMeta {
        &self.meta
    }

    /// Number of events.
    pub fn len(&self) -> u64 {
        self.len
    }

    /// Whether the file holds no events.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// First and last timestamp (after sorting, when sorted), or `None` for an empty file.
    pub fn t_range(&self) -> Option<(i64, i64)> {
        self.info.t_range
    }

    /// The layout the file was read with (`standard`, `nsavp`, `custom`, ...).
    pub fn layout_name(&self) -> &str {
        &self.layout
    }

    /// The `t` dataset's filter pipeline (`shuffle+deflate(4)`, `lzf`, `none`).
    pub fn compression(&self) -> &str {
        &self.compression
    }

    /// Events per chunk of the `t` dataset, if chunked.
    pub fn chunk_events(&self) -> Option<u64> {
        self.chunk_events
    }

    /// Backward steps counted at open (foreign layouts and sort requests), else `None`.
    pub fn backwards_steps(&self) -> Option<u64> {
        self.backwards_steps
    }

    /// Whether the events were sorted at open and are served from memory.
    pub fn is_sorted_in_memory(&self) -> bool {
        self.sorted_in_memory
    }

    /// The sensor size, if known (always known for readers opened publicly).
    pub(crate) fn sensor(&self) -> Option<SensorSize> {
        self.sensor
    }

    /// Turns the per-chunk checks of streaming ([`EventSource::next_chunk`]) on or off: events
    /// inside the sensor and time order within and across chunks. On by default.
    ///
    /// Only for consumers that check every chunk themselves: eventlab-frames' frame
    /// builder does, so the frames cache streams with these checks off and each event is
    /// checked once instead of twice (measured: ~0.03 s per 50 million events on the
    /// reading thread). Conversions of foreign column types, and the 0/1 check of byte
    /// polarity columns, still run; random access ([`Self::read_range`]) is always checked.
    pub fn set_stream_checks(&mut self, on: bool) {
        self.stream_checks = on;
    }

    /// Whether streamed chunks are checked (see [`Self::set_stream_checks`]; on by default).
    pub fn stream_checks(&self) -> bool {
        self.stream_checks
    }

    /// Index of the next event `next_chunk` hands out.
    pub fn position(&self) -> u64 {
        self.pos
    }

    /// Moves the stream to event `index` (`len()` means the end).
    pub fn seek_index(&mut self, index: u64) -> Result<(), EventsError> {
        if index > self.len {
            return Err(EventsError::OutOfRange {
                path: self.path.clone(),
                start: index,
                end: index,
                len: self.len,
            });
        }
        self.pos = index;
        self.last = None;
        Ok(())
    }

    /// Moves the stream to the first event with timestamp `>= t` and returns its index
    /// (`len()` if every event is earlier).
    pub fn seek_time(&mut self, t: i64) -> Result<u64, EventsError> {
        let index = self.lower_bound(t)?;
        self.seek_index(index)?;
        Ok(index)
    }

    fn lower_bound(&mut self, t: i64) -> Result<u64, EventsError> {
        if let Backing::Memory(all) = &self.backing {
            return Ok(all.t.partition_point(|&v| v < t) as u64);
        }
        let n_blocks = self.seek.firsts.len();
        let (mut lo, mut hi) = (0usize, n_blocks);
        while lo < hi {
            let mid = (lo + hi) / 2;
            if self.block_first(mid)? < t {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        // Every block before `lo` starts before t; the answer is in block lo-1 or at its end.
        if lo == 0 {
            return Ok(0);
        }
        let b = (lo - 1) as u64;
        let start = b * self.seek.block;
        let end = (start + self.seek.block).min(self.len);
        let ts = self.read_t(start..end)?;
        Ok(start + ts.partition_point(|&v| v < t) as u64)
    }

    fn block_first(&mut self, b: usize) -> Result<i64, EventsError> {
        if let Some(v) = self.seek.firsts[b] {
            return Ok(v);
        }
        let i = b as u64 * self.seek.block;
        let v = self.read_t(i..i + 1)?[0];
        self.seek.firsts[b] = Some(v);
        Ok(v)
    }

    /// Reads converted timestamps only.
    fn read_t(&mut self, range: Range<u64>) -> Result<Vec<i64>, EventsError> {
        self.check_range(&range)?;
        match &mut self.backing {
            Backing::Memory(all) => Ok(all.t[range.start as usize..range.end as usize].to_vec()),
            Backing::File(cols) => {
                let mut data =
                    read_columns(&self.path, &mut [&mut cols.t], range.clone(), Vec::new())?;
                let d = data.pop().unwrap_or(ColumnData::I64(Vec::new()));
                let ctx = Ctx {
                    path: &self.path,
                    dataset: &cols.t.name,
                    base: range.start,
                };
                convert::to_time(d, cols.scale, &ctx)
            }
        }
    }

    fn check_range(&self, range: &Range<u64>) -> Result<(), EventsError> {
        if range.start > range.end || range.end > self.len {
            return Err(EventsError::OutOfRange {
                path: self.path.clone(),
                start: range.start,
                end: range.end,
                len: self.len,
            });
        }
        Ok(())
    }

    /// A handle that reads the events not handed out yet (from [`Self::position`] to the
    /// end) by positioned reads from any thread, bypassing libhdf5's global lock (see
    /// [`crate::direct`]); `None` when the columns are filtered (compressed), not placed
    /// exactly, or served from memory. Reads through it equal the chunks `next_chunk` would
    /// hand out, with this reader's streaming checks (on or off) and the same errors.
    ///
    /// The reader does not move: a caller that consumes the events through the handle
    /// seeks the reader to its end ([`Self::seek_index`]) if it goes on using it.
    pub fn direct_columns(&mut self) -> Option<crate::direct::DirectColumns> {
        self.direct_columns_if(false)
    }

    /// [`Self::direct_columns`] for a file whose columns are compressed (all four chunked
    /// alike, at least one compressed with a pipeline eventlab decodes itself): each read
    /// decodes the chunks it touches on the calling thread. `None` for files without
    /// compression (use [`Self::direct_columns`]), for columns chunked differently, and
    /// for whatever [`crate::direct`] cannot place exactly.
    pub fn direct_compressed_columns(&mut self) -> Option<crate::direct::DirectColumns> {
        let Backing::File(cols) = &self.backing else {
            return None;
        };
        let columns = [&cols.t, &cols.x, &cols.y, &cols.p];
        if columns.iter().all(|c| c.ds.filters().is_empty()) {
            return None; // cheap: no handle is built for a plain file
        }
        self.direct_columns_if(true)
            .filter(|d| d.is_compressed() && d.chunk_len().is_some())
    }

    fn direct_columns_if(&mut self, compressed: bool) -> Option<crate::direct::DirectColumns> {
        let Backing::File(cols) = &self.backing else {
            return None;
        };
        let before_first = match self.last {
            Some((i, t)) if i + 1 == self.pos => Some(t),
            _ => None,
        };
        let spec = crate::direct::DirectSpec {
            path: &self.path,
            cols: [&cols.t, &cols.x, &cols.y, &cols.p],
            scale: cols.scale,
            polarity: cols.polarity,
            check_sensor: self.sensor.filter(|_| self.stream_checks),
            check_order: self.stream_checks,
            before_first,
            backwards_note: self
                .backwards_steps
                .map(|n| format!(", {n} backward steps in total"))
                .unwrap_or_default(),
            events: self.pos..self.len,
        };
        let direct = crate::direct::DirectColumns::new(spec, cols._file.userblock(), compressed)?;
        // Guard against any misplacement: the first and last events must read the same
        // through libhdf5 and directly.
        if self.pos < self.len {
            for i in [self.pos, self.len - 1] {
                let mut got = EventChunk::default();
                direct.read(i..i + 1, &mut got).ok()?;
                let want = self.read_range_checked_if(i..i + 1, None, false).ok()?;
                if got != want {
                    return None;
                }
            }
        }
        Some(direct)
    }

    /// Reads events `range` (checked: coordinates inside the sensor, time order within the
    /// range).
    pub fn read_range(&mut self, range: Range<u64>) -> Result<EventChunk, EventsError> {
        let chunk = self.read_range_unchecked(range.clone(), None)?;
        self.check_order_within(&chunk, range.start)?;
        Ok(chunk)
    }

    /// Reads and converts events `range`, checking values and the sensor but not time order.
    ///
    /// `recycle`: a previous chunk whose allocations are reused (its contents are discarded).
    pub(crate) fn read_range_unchecked(
        &mut self,
        range: Range<u64>,
        recycle: Option<EventChunk>,
    ) -> Result<EventChunk, EventsError> {
        self.read_range_checked_if(range, recycle, true)
    }

    /// [`Self::read_range_unchecked`], with the sensor check only when `checked`.
    fn read_range_checked_if(
        &mut self,
        range: Range<u64>,
        recycle: Option<EventChunk>,
        checked: bool,
    ) -> Result<EventChunk, EventsError> {
        self.check_range(&range)?;
        let chunk = match &mut self.backing {
            Backing::Memory(all) => return Ok(all.slice(range.start as usize..range.end as usize)),
            Backing::File(cols) => {
                let FileColumns {
                    t,
                    x,
                    y,
                    p,
                    scale,
                    polarity,
                    ..
                } = cols.as_mut();
                let mut data = read_columns(
                    &self.path,
                    &mut [&mut *t, &mut *x, &mut *y, &mut *p],
                    range.clone(),
                    recycle
                        .map(|c| {
                            vec![
                                ColumnData::I64(c.t),
                                ColumnData::U16(c.x),
                                ColumnData::U16(c.y),
                                ColumnData::U8(c.p),
                            ]
                        })
                        .unwrap_or_default(),
                )?
                .into_iter();
                let mut next = || data.next().unwrap_or(ColumnData::U8(Vec::new()));
                let (dt, dx, dy, dp) = (next(), next(), next(), next());
                let path = &self.path;
                let base = range.start;
                EventChunk {
                    t: convert::to_time(
                        dt,
                        *scale,
                        &Ctx {
                            path,
                            dataset: &t.name,
                            base,
                        },
                    )?,
                    x: convert::to_coord(
                        dx,
                        &Ctx {
                            path,
                            dataset: &x.name,
                            base,
                        },
                    )?,
                    y: convert::to_coord(
                        dy,
                        &Ctx {
                            path,
                            dataset: &y.name,
                            base,
                        },
                    )?,
                    p: convert::to_polarity(
                        dp,
                        *polarity,
                        &Ctx {
                            path,
                            dataset: &p.name,
                            base,
                        },
                    )?,
                }
            }
        };
        if let Some(sensor) = self.sensor {
            if checked {
                check_sensor(&self.path, &chunk, sensor, range.start)?;
            }
        }
        Ok(chunk)
    }

    fn check_order_within(&self, chunk: &EventChunk, base: u64) -> Result<(), EventsError> {
        // A vectorised check first (this runs on every streamed chunk); the search for the
        // offending event only on failure.
        if crate::checks::is_sorted(&chunk.t) {
            return Ok(());
        }
        if let Some(i) = chunk.t.windows(2).position(|w| w[1] < w[0]) {
            return Err(self.backwards(base + i as u64 + 1, chunk.t[i + 1], chunk.t[i]));
        }
        Ok(())
    }

    fn backwards(&self, index: u64, t: i64, previous: i64) -> EventsError {
        EventsError::TimeBackwards {
            path: self.path.clone(),
            index,
            t,
            previous,
            count_note: self
                .backwards_steps
                .map(|n| format!(", {n} backward steps in total"))
                .unwrap_or_default(),
        }
    }
}

/// Fails if any event of `chunk` lies outside `sensor`.
pub(crate) fn check_sensor(
    path: &Path,
    chunk: &EventChunk,
    sensor: SensorSize,
    base: u64,
) -> Result<(), EventsError> {
    // Vectorised maxima first (this runs on every streamed chunk); the search for the
    // offending event only on failure.
    let max_x = crate::checks::max_u16(&chunk.x);
    let max_y = crate::checks::max_u16(&chunk.y);
    if chunk.is_empty() || (max_x < sensor.width && max_y < sensor.height) {
        return Ok(());
    }
    let bad = chunk
        .x
        .iter()
        .zip(&chunk.y)
        .position(|(&x, &y)| x >= sensor.width || y >= sensor.height);
    match bad {
        Some(i) => Err(EventsError::OutOfSensor {
            path: path.to_path_buf(),
            index: base + i as u64,
            x: chunk.x[i],
            y: chunk.y[i],
            sensor,
        }),
        None => Ok(()),
    }
}

/// Chooses how stored timestamps become output ticks, and the output unit.
fn time_scale(
    path: &Path,
    t: &Column,
    stored: TimeUnit,
    mapping: &LayoutMapping,
    offset: Option<Offset>,
) -> Result<(TimeScale, TimeUnit), EventsError> {
    if t.storage.is_float() {
        let out = mapping.float_output_unit();
        let factor = out.ticks_per_second() as f64 / stored.ticks_per_second() as f64;
        let offset = match offset {
            None => 0,
            Some(Offset::Int(v)) => (v as f64 * factor).round() as i64,
            Some(Offset::Float(v)) => (v * factor).round() as i64,
        };
        return Ok((TimeScale::Float { factor, offset }, out));
    }
    if t.storage == crate::column::StorageType::Bool {
        return Err(EventsError::UnsupportedColumn {
            path: path.to_path_buf(),
            dataset: t.name.clone(),
            role: "t".to_string(),
            found: "type bool".to_string(),
        });
    }
    let offset = match offset {
        None => 0,
        Some(Offset::Int(v)) => v,
        Some(Offset::Float(v)) if v.fract() == 0.0 && v.abs() < 9.0e15 => v as i64,
        Some(Offset::Float(v)) => {
            return Err(EventsError::invalid(
                path,
                format!(
                "time offset {v} is not a whole number of {stored} but the timestamps are integers"
            ),
            ))
        }
    };
    Ok((TimeScale::Integer { offset }, stored))
}

/// Stable sort of all columns by time.
fn sort_by_time(all: EventChunk) -> EventChunk {
    use rayon::prelude::*;
    let mut order: Vec<usize> = (0..all.len()).collect();
    order.par_sort_by_key(|&i| all.t[i]);
    EventChunk {
        t: order.iter().map(|&i| all.t[i]).collect(),
        x: order.iter().map(|&i| all.x[i]).collect(),
        y: order.iter().map(|&i| all.y[i]).collect(),
        p: order.iter().map(|&i| all.p[i]).collect(),
    }
}

impl std::fmt::Debug for EventReader {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("EventReader")
            .field("path", &self.path)
            .field("layout", &self.layout)
            .field("len", &self.len)
            .field("position", &self.pos)
            .field("meta", &self.meta)
            .finish_non_exhaustive()
    }
}

impl EventSource for EventReader {
    type Error = EventsError;

    fn info(&self) -> &StreamInfo {
        &self.info
    }

    fn next_chunk(&mut self, out: &mut EventChunk, max: usize) -> Result<bool, EventsError> {
        if self.pos >= self.len {
            out.clear();
            return Ok(false);
        }
        let end = self.pos.saturating_add(max.max(1) as u64).min(self.len);
        // `out` is recycled as it is (not cleared): its columns are overwritten in place, so
        // a streamed read writes each buffer once instead of zeroing it first.
        let checked = self.stream_checks;
        let chunk =
            self.read_range_checked_if(self.pos..end, Some(std::mem::take(out)), checked)?;
        if checked {
            if let (Some((i, prev)), Some(&first)) = (self.last, chunk.t.first()) {
                if i + 1 == self.pos && first < prev {
                    return Err(self.backwards(self.pos, first, prev));
                }
            }
            self.check_order_within(&chunk, self.pos)?;
        }
        self.last = chunk.t.last().map(|&t| (end - 1, t));
        self.pos = end;
        *out = chunk;
        Ok(true)
    }
}
