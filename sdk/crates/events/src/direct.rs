//! Reading event columns straight from the file with positioned reads, from any number of
//! threads at once.
//!
//! Why: every libhdf5 call runs under hdf5-metno's global lock, so two threads reading the
//! same recording through libhdf5 take turns. For datasets stored without filters the bytes
//! in the file *are* the values, so once their places are known (one contiguous extent, or
//! one address per chunk, looked up through libhdf5 when the handle is made) any thread can
//! `pread` a range of events without the lock. The frame builder uses this to let two
//! workers each read and count their own share of a plain recording.
//!
//! Compressed columns (the filter pipelines the `rawchunk` module decodes exactly like
//! libhdf5) are read the same way: each chunk's stored bytes by one positioned read, then
//! decoded on the calling thread, so several threads each decoding their own chunks use
//! every core without the lock and without handing decoded events between cores.
//!
//! The values go through the same conversions (the `convert` module's) and, when the reader's
//! streaming checks are on, the same checks as [`EventReader`](crate::EventReader)'s
//! streamed reads, so a chunk read here equals the chunk `next_chunk` hands out for the same
//! range and a bad event gets the same error. Anything this module cannot place exactly
//! (filters the `rawchunk` decoder does not handle, big-endian or compound types,
//! unallocated chunks, a user block, a sample that reads differently from libhdf5) makes
//! the reader decline, and callers use the ordinary path.

use crate::column::{Column, ColumnData};
use crate::convert::{self, Ctx, TimeScale};
use crate::error::EventsError;
use crate::layout::PolarityEncoding;
use crate::rawchunk::{self, ChunkPlan};
use eventlab_core::{EventChunk, SensorSize};
use std::ops::Range;
use std::os::unix::fs::FileExt;
use std::path::{Path, PathBuf};

/// Where a column's values lie in the file.
#[derive(Debug, Clone)]
enum Placement {
    /// One extent starting at this byte address.
    Contiguous { addr: u64 },
    /// Chunks of `chunk_len` values; `addrs[c]` is the byte address of chunk `c`.
    Chunked { chunk_len: u64, addrs: Vec<u64> },
    /// Compressed chunks of `plan.chunk_len` values, decoded on the reading thread.
    Filtered {
        plan: ChunkPlan,
        chunks: Vec<StoredChunk>,
    },
}

/// Where one compressed chunk's bytes lie and which filters it skipped.
#[derive(Debug, Clone, Copy)]
struct StoredChunk {
    addr: u64,
    size: u64,
    /// Bit i set: filter i of the pipeline was skipped for this chunk.
    mask: u32,
}

thread_local! {
    /// Per thread: one chunk's stored bytes, and one decoded chunk for partial reads.
    static STORED: std::cell::RefCell<(Vec<u8>, Vec<u8>)> =
        const { std::cell::RefCell::new((Vec::new(), Vec::new())) };
}

/// One column's name (for messages), stored type and placement.
#[derive(Debug, Clone)]
struct DirectColumn {
    name: String,
    storage: crate::column::StorageType,
    placement: Placement,
}

impl DirectColumn {
    /// The placement of `col`, or `None` when it cannot be read directly (compressed
    /// columns only when `compressed` allows them).
    fn locate(col: &Column, compressed: bool) -> Option<Self> {
        let filtered = !col.ds.filters().is_empty();
        if cfg!(target_endian = "big") || (filtered && !compressed) {
            return None;
        }
        let dtype = col.ds.dtype().ok()?;
        if dtype.size() != col.storage.size() {
            return None;
        }
        if col.storage.size() > 1 && dtype.byte_order() != hdf5::datatype::ByteOrder::LittleEndian {
            return None;
        }
        let placement = if filtered {
            Self::locate_filtered(col)?
        } else if col.ds.is_chunked() {
            let chunk = col.ds.chunk()?;
            if chunk.len() != 1 || chunk[0] == 0 {
                return None;
            }
            let chunk_len = chunk[0] as u64;
            let n_chunks = col.len.div_ceil(chunk_len) as usize;
            if col.ds.num_chunks()? != n_chunks {
                return None; // some chunk was never written (fill values)
            }
            let whole = chunk_len * col.storage.size() as u64;
            let addrs = (0..n_chunks as u64)
                .map(|c| match rawchunk::stored_chunk(&col.ds, c * chunk_len) {
                    Ok(Some((addr, size, _))) if size == whole => Some(addr),
                    _ => None,
                })
                .collect::<Option<Vec<u64>>>()?;
            Placement::Chunked { chunk_len, addrs }
        } else {
            if col.len == 0 {
                return None;
            }
            Placement::Contiguous {
                addr: col.ds.offset()?,
            }
        };
        Some(Self {
            name: col.name.clone(),
            storage: col.storage,
            placement,
        })
    }

    /// The chunks of a compressed column, when the rawchunk decoder handles its filter
    /// pipeline exactly and every chunk was written.
    fn locate_filtered(col: &Column) -> Option<Placement> {
        let plan = ChunkPlan::for_dataset(&col.ds, col.storage)?;
        let chunk_len = plan.chunk_len;
        let n_chunks = col.len.div_ceil(chunk_len) as usize;
        if col.ds.num_chunks()? != n_chunks {
            return None; // some chunk was never written (fill values)
        }
        // A stored chunk larger than its decoded size plus deflate's worst-case overhead is
        // not one libhdf5 wrote; declining it bounds every read buffer.
        let most = plan.chunk_bytes() as u64 * 2 + 1024;
        let chunks = (0..n_chunks as u64)
            .map(|c| match rawchunk::stored_chunk(&col.ds, c * chunk_len) {
                Ok(Some((addr, size, mask))) if size <= most => {
                    Some(StoredChunk { addr, size, mask })
                }
                _ => None,
            })
            .collect::<Option<Vec<StoredChunk>>>()?;
        Some(Placement::Filtered { plan, chunks })
    }

    /// Elements per chunk, for chunked columns.
    fn chunk_len(&self) -> Option<u64> {
        match &self.placement {
            Placement::Contiguous { .. } => None,
            Placement::Chunked { chunk_len, .. } => Some(*chunk_len),
            Placement::Filtered { plan, .. } => Some(plan.chunk_len),
        }
    }

    /// Reads values `range` into `out` (its stored type, reused allocation).
    fn read(
        &self,
        file: &std::fs::File,
        path: &Path,
        range: Range<u64>,
        out: Option<ColumnData>,
    ) -> Result<ColumnData, EventsError> {
        let n = (range.end - range.start) as usize;
        let es = self.storage.size() as u64;
        let mut data = ColumnData::reuse(self.storage, n, out);
        let bytes = data.as_bytes_mut();
        let io = |addr: u64, buf: &mut [u8]| {
            file.read_exact_at(buf, addr).map_err(|e| EventsError::Io {
                path: path.to_path_buf(),
                source: std::io::Error::new(
                    e.kind(),
                    format!(
                        "reading {} bytes of {} at file byte offset {addr}: {e}",
                        buf.len(),
                        self.name
                    ),
                ),
            })
        };
        match &self.placement {
            Placement::Contiguous { addr } => io(addr + range.start * es, bytes)?,
            Placement::Chunked { chunk_len, addrs } => {
                let l = *chunk_len;
                by_chunk(range, l, es, bytes, |c, at, dest| {
                    let addr = addrs.get(c as usize).copied().ok_or_else(|| {
                        EventsError::invalid(path, format!("{}: no chunk {c}", self.name))
                    })?;
                    io(addr + (at - c * l) * es, dest)
                })?;
            }
            Placement::Filtered { plan, chunks } => STORED.with(|cell| {
                let (stored, whole) = &mut *cell.borrow_mut();
                let l = plan.chunk_len;
                by_chunk(range, l, es, bytes, |c, at, dest| {
                    let hi = at + dest.len() as u64 / es;
                    let chunk = chunks.get(c as usize).copied().ok_or_else(|| {
                        EventsError::invalid(path, format!("{}: no chunk {c}", self.name))
                    })?;
                    stored.resize(chunk.size as usize, 0);
                    io(chunk.addr, stored)?;
                    let corrupt = |problem: String| EventsError::CorruptChunk {
                        path: path.to_path_buf(),
                        dataset: self.name.clone(),
                        chunk: c,
                        offset: chunk.addr,
                        problem,
                    };
                    if at == c * l && hi == (c + 1) * l {
                        rawchunk::decode_stored(plan, stored, chunk.mask, dest).map_err(corrupt)?;
                    } else {
                        // Part of a chunk (a range's ends, the dataset's last chunk): decode
                        // it whole, keep the part. Not zeroed: decoding writes every byte.
                        if whole.len() < plan.chunk_bytes() {
                            whole.resize(plan.chunk_bytes(), 0);
                        }
                        let whole = &mut whole[..plan.chunk_bytes()];
                        rawchunk::decode_stored(plan, stored, chunk.mask, whole)
                            .map_err(corrupt)?;
                        let skip = ((at - c * l) * es) as usize;
                        dest.copy_from_slice(&whole[skip..skip + dest.len()]);
                    }
                    Ok(())
                })
            })?,
        }
        Ok(data)
    }
}

/// Splits `bytes`, the values of `range` (`es` bytes each), at the boundaries of chunks of
/// `l` values, and calls `f(chunk, first value, its bytes)` for each piece in order.
fn by_chunk(
    range: Range<u64>,
    l: u64,
    es: u64,
    bytes: &mut [u8],
    mut f: impl FnMut(u64, u64, &mut [u8]) -> Result<(), EventsError>,
) -> Result<(), EventsError> {
    let mut rest = bytes;
    let mut at = range.start;
    while at < range.end {
        let c = at / l;
        let hi = range.end.min((c + 1) * l);
        let (dest, tail) = rest.split_at_mut(((hi - at) * es) as usize);
        rest = tail;
        f(c, at, dest)?;
        at = hi;
    }
    Ok(())
}

/// A handle that reads events of one file by positioned reads, shareable across threads.
///
/// Made by [`EventReader::direct_columns`](crate::EventReader::direct_columns) (files
/// without filters) or
/// [`EventReader::direct_compressed_columns`](crate::EventReader::direct_compressed_columns);
/// covers the events the reader had not handed out yet ([`Self::events`]).
#[derive(Debug)]
pub struct DirectColumns {
    path: PathBuf,
    file: std::fs::File,
    cols: [DirectColumn; 4],
    scale: TimeScale,
    polarity: PolarityEncoding,
    /// Sensor to check coordinates against (`None`: the reader's checks are off).
    check_sensor: Option<SensorSize>,
    /// Whether time order is checked (the reader's streaming checks).
    check_order: bool,
    /// Timestamp of the event before [`Self::events`]`.start`, when the reader handed it
    /// out (the first read joins it, as `next_chunk` would).
    before_first: Option<i64>,
    /// The reader's note on backward steps, for the same messages.
    backwards_note: String,
    events: Range<u64>,
}

/// What [`DirectColumns::new`] needs from the reader.
pub(crate) struct DirectSpec<'a> {
    pub(crate) path: &'a Path,
    pub(crate) cols: [&'a Column; 4],
    pub(crate) scale: TimeScale,
    pub(crate) polarity: PolarityEncoding,
    pub(crate) check_sensor: Option<SensorSize>,
    pub(crate) check_order: bool,
    pub(crate) before_first: Option<i64>,
    pub(crate) backwards_note: String,
    pub(crate) events: Range<u64>,
}

impl DirectColumns {
    /// A handle for `spec`, or `None` when a column cannot be read directly (compressed
    /// columns only when `compressed`).
    pub(crate) fn new(spec: DirectSpec<'_>, userblock: u64, compressed: bool) -> Option<Self> {
        if userblock != 0 {
            return None; // chunk addresses would be relative to the user block's end
        }
        let [t, x, y, p] = spec.cols;
        let cols = [
            DirectColumn::locate(t, compressed)?,
            DirectColumn::locate(x, compressed)?,
            DirectColumn::locate(y, compressed)?,
            DirectColumn::locate(p, compressed)?,
        ];
        let file = std::fs::File::open(spec.path).ok()?;
        Some(Self {
            path: spec.path.to_path_buf(),
            file,
            cols,
            scale: spec.scale,
            polarity: spec.polarity,
            check_sensor: spec.check_sensor,
            check_order: spec.check_order,
            before_first: spec.before_first,
            backwards_note: spec.backwards_note,
            events: spec.events,
        })
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The events this handle serves (file indices).
    pub fn events(&self) -> Range<u64> {
        self.events.clone()
    }

    /// Whether some column is compressed: each read then decodes every chunk it touches,
    /// whole, on the calling thread, so readers should read whole chunks
    /// ([`Self::chunk_len`]) and each chunk once.
    pub fn is_compressed(&self) -> bool {
        self.cols
            .iter()
            .any(|c| matches!(c.placement, Placement::Filtered { .. }))
    }

    /// Events per chunk when all four columns are chunked alike (`None` otherwise).
    pub fn chunk_len(&self) -> Option<u64> {
        let l = self.cols[0].chunk_len()?;
        self.cols[1..]
            .iter()
            .all(|c| c.chunk_len() == Some(l))
            .then_some(l)
    }

    fn check_inside(&self, range: &Range<u64>) -> Result<(), EventsError> {
        if range.start > range.end || range.start < self.events.start || range.end > self.events.end
        {
            return Err(EventsError::OutOfRange {
                path: self.path.clone(),
                start: range.start,
                end: range.end,
                len: self.events.end,
            });
        }
        Ok(())
    }

    fn ctx<'a>(&'a self, col: usize, base: u64) -> Ctx<'a> {
        Ctx {
            path: &self.path,
            dataset: &self.cols[col].name,
            base,
        }
    }

    /// The timestamps of events `range` (inside [`Self::events`]), converted to the
    /// stream's ticks but not checked, into `out` (its allocation reused).
    pub fn read_times(&self, range: Range<u64>, out: &mut Vec<i64>) -> Result<(), EventsError> {
        self.check_inside(&range)?;
        let old = ColumnData::I64(std::mem::take(out));
        let d = self.cols[0].read(&self.file, &self.path, range.clone(), Some(old))?;
        *out = convert::to_time(d, self.scale, &self.ctx(0, range.start))?;
        Ok(())
    }

    /// The coordinates and polarities of events `range` (inside [`Self::events`]),
    /// converted but not checked, into `x`, `y` and `p` (their allocations reused).
    pub fn read_values(
        &self,
        range: Range<u64>,
        x: &mut Vec<u16>,
        y: &mut Vec<u16>,
        p: &mut Vec<u8>,
    ) -> Result<(), EventsError> {
        self.check_inside(&range)?;
        let (path, file, base) = (&self.path, &self.file, range.start);
        let dx = self.cols[1].read(
            file,
            path,
            range.clone(),
            Some(ColumnData::U16(std::mem::take(x))),
        )?;
        *x = convert::to_coord(dx, &self.ctx(1, base))?;
        let dy = self.cols[2].read(
            file,
            path,
            range.clone(),
            Some(ColumnData::U16(std::mem::take(y))),
        )?;
        *y = convert::to_coord(dy, &self.ctx(2, base))?;
        let dp = self.cols[3].read(file, path, range, Some(ColumnData::U8(std::mem::take(p))))?;
        *p = convert::to_polarity(dp, self.polarity, &self.ctx(3, base))?;
        Ok(())
    }

    /// Reads events `range` (inside [`Self::events`]) into `out`, reusing its allocations:
    /// the chunk that [`EventReader`](crate::EventReader)'s `next_chunk` would hand out for
    /// the same range, with the same conversions, the same checks (when the reader's
    /// streaming checks are on, including time order after the event before `range`) and
    /// the same errors.
    pub fn read(&self, range: Range<u64>, out: &mut EventChunk) -> Result<(), EventsError> {
        let base = range.start;
        let mut chunk = std::mem::take(out);
        self.read_times(range.clone(), &mut chunk.t)?;
        self.read_values(range, &mut chunk.x, &mut chunk.y, &mut chunk.p)?;
        let path = &self.path;
        if let Some(sensor) = self.check_sensor {
            crate::reader::check_sensor(path, &chunk, sensor, base)?;
        }
        if self.check_order && !chunk.is_empty() {
            let prev = if base == self.events.start {
                self.before_first
            } else {
                Some(self.timestamp(base - 1)?)
            };
            if let Some(prev) = prev {
                if chunk.t[0] < prev {
                    return Err(self.backwards(base, chunk.t[0], prev));
                }
            }
            if !crate::checks::is_sorted(&chunk.t) {
                if let Some(i) = chunk.t.windows(2).position(|w| w[1] < w[0]) {
                    return Err(self.backwards(base + i as u64 + 1, chunk.t[i + 1], chunk.t[i]));
                }
            }
        }
        *out = chunk;
        Ok(())
    }

    /// The (converted) timestamp of event `index` (inside [`Self::events`], or the one
    /// just before it).
    pub fn timestamp(&self, index: u64) -> Result<i64, EventsError> {
        let d = self.cols[0].read(&self.file, &self.path, index..index + 1, None)?;
        let ctx = Ctx {
            path: &self.path,
            dataset: &self.cols[0].name,
            base: index,
        };
        convert::to_time(d, self.scale, &ctx)?
            .first()
            .copied()
            .ok_or_else(|| EventsError::invalid(&self.path, format!("no event {index}")))
    }

    fn backwards(&self, index: u64, t: i64, previous: i64) -> EventsError {
        EventsError::TimeBackwards {
            path: self.path.clone(),
            index,
            t,
            previous,
            count_note: self.backwards_note.clone(),
        }
    }
}
