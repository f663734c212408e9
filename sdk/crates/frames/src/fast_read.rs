//! A lean reader for the *standard* event file, for frame generation.
//!
//! Why it exists beside `eventlab_events::EventReader`: framing validates every event itself
//! (sensor bounds, polarity, time order — see [`crate::generate`]), so it needs none of the
//! reader's per-chunk conversions and checks, and it reuses its buffers. Measured on the
//! 50-million-event benchmark file, the general reader took ~2.5x the time of the raw
//! HDF5 reads for uncompressed columns; this reader reads:
//! - uncompressed columns with one HDF5 hyperslab read per column (a memory copy);
//! - `shuffle + deflate` or `deflate` columns by fetching the raw chunks under HDF5's lock
//!   (`H5Dread_chunk`, a copy) and inflating + unshuffling them on all cores, outside it.
//!
//! Anything else (other filters, a chunk whose filters were skipped, unallocated chunks,
//! foreign layouts) is served by `EventReader`, so this type reads every file the general
//! reader reads, with the same events.

use eventlab_core::{EventChunk, EventSource, StreamInfo};
use eventlab_events::EventReader;
use hdf5::filters::Filter;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

use crate::FramesError;

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Pipeline {
    Plain,
    Deflate { shuffle: bool },
}

struct Columns {
    t: hdf5::Dataset,
    x: hdf5::Dataset,
    y: hdf5::Dataset,
    p: hdf5::Dataset,
    pipeline: Pipeline,
    chunk: usize,
    _file: hdf5::File,
}

/// Reads a standard event file as fast as the storage allows (see the module doc).
///
/// On the fast path it does **not** check time order, sensor bounds or polarity values:
/// its consumer must ([`crate::FrameBuilder`] does, per chunk). Use
/// `eventlab_events::EventReader` where events go anywhere else.
pub struct FastEventReader {
    path: PathBuf,
    info: StreamInfo,
    len: usize,
    pos: usize,
    slow_reads: u64,
    backing: Backing,
}

enum Backing {
    Fast(Box<Columns>),
    General(Box<EventReader>),
}

fn pipeline_of(ds: &hdf5::Dataset) -> Option<Pipeline> {
    let f = ds.filters();
    match f.as_slice() {
        [] => Some(Pipeline::Plain),
        [Filter::Deflate(_)] => Some(Pipeline::Deflate { shuffle: false }),
        [Filter::Shuffle, Filter::Deflate(_)] => Some(Pipeline::Deflate { shuffle: true }),
        _ => None,
    }
}

fn open_columns(path: &Path, len: usize) -> Option<Columns> {
    let file = hdf5::File::open(path).ok()?;
    let g = file.group("events").ok()?;
    let (t, x, y, p) = (
        g.dataset("t").ok()?,
        g.dataset("x").ok()?,
        g.dataset("y").ok()?,
        g.dataset("p").ok()?,
    );
    let sizes = [(&t, 8), (&x, 2), (&y, 2), (&p, 1)];
    let chunk = t.chunk()?.first().copied()?;
    let pipeline = pipeline_of(&t)?;
    for (ds, size) in sizes {
        let dt = ds.dtype().ok()?;
        let int_ok = matches!(
            (dt.to_descriptor().ok()?, size),
            (
                hdf5::types::TypeDescriptor::Integer(hdf5::types::IntSize::U8),
                8
            ) | (
                hdf5::types::TypeDescriptor::Unsigned(hdf5::types::IntSize::U2),
                2
            ) | (
                hdf5::types::TypeDescriptor::Unsigned(hdf5::types::IntSize::U1),
                1
            )
        );
        if !int_ok || ds.shape() != [len] || ds.chunk()? != [chunk] || pipeline_of(ds)? != pipeline
        {
            return None;
        }
    }
    if chunk == 0 {
        return None;
    }
    Some(Columns {
        t,
        x,
        y,
        p,
        pipeline,
        chunk,
        _file: file,
    })
}

impl FastEventReader {
    /// Opens `path` (any file `EventReader` opens; the fast path for standard files).
    pub fn open(path: &Path) -> Result<Self, FramesError> {
        let general = EventReader::open(path).map_err(FramesError::source)?;
        let info = general.info().clone();
        let len = usize::try_from(general.len())
            .map_err(|_| FramesError::BadEvents("too many events".into()))?;
        let backing = match (general.layout_name() == "standard")
            .then(|| open_columns(path, len))
            .flatten()
        {
            Some(c) => Backing::Fast(Box::new(c)),
            None => Backing::General(Box::new(general)),
        };
        Ok(Self {
            path: path.to_path_buf(),
            info,
            len,
            pos: 0,
            slow_reads: 0,
            backing,
        })
    }

    /// Whether the fast path is used (false: served by `EventReader`).
    pub fn is_fast(&self) -> bool {
        matches!(self.backing, Backing::Fast(_))
    }

    /// Reads so far that HDF5 had to decode itself (misaligned requests, skipped filters).
    pub fn slow_reads(&self) -> u64 {
        self.slow_reads
    }
}

fn hdf5_err<'a>(path: &'a Path, what: &str) -> impl Fn(hdf5::Error) -> FramesError + 'a {
    let what = what.to_string();
    move |e| FramesError::hdf5(path, &what, e)
}

/// Raw bytes of chunk `index` of `ds`, or `None` when it must go through HDF5 (filters
/// skipped for this chunk, or never written).
fn raw_chunk(ds: &hdf5::Dataset, index: usize, chunk: usize) -> Option<Vec<u8>> {
    let offset: [hdf5_sys::h5::hsize_t; 1] = [(index * chunk) as u64];
    let id = ds.id();
    hdf5::sync::sync(|| {
        let (mut mask, mut addr, mut size) = (0u32, 0u64, 0u64);
        // SAFETY: live dataset id; `offset` has one entry for this 1-D dataset; the out
        // pointers are valid for the call.
        let s = unsafe {
            hdf5_sys::h5d::H5Dget_chunk_info_by_coord(
                id,
                offset.as_ptr(),
                &mut mask,
                &mut addr,
                &mut size,
            )
        };
        if s < 0 || mask != 0 || size == 0 {
            return None;
        }
        let mut buf = vec![0u8; size as usize];
        let mut filters = 0u32;
        // SAFETY: `buf` holds `size` bytes, the chunk's stored size just queried.
        let s = unsafe {
            hdf5_sys::h5d::H5Dread_chunk(
                id,
                hdf5_sys::h5p::H5P_DEFAULT,
                offset.as_ptr(),
                &mut filters,
                buf.as_mut_ptr().cast(),
            )
        };
        (s >= 0 && filters == 0).then_some(buf)
    })
}

/// A column element: how its little-endian bytes (plain or byte-shuffled) become values.
trait Elem: Copy + Default + Send + Sync + hdf5::H5Type {
    /// Bytes per value.
    const SIZE: usize;
    /// Values from shuffled bytes: plane `j` holds byte `j` of every value of the chunk.
    fn unshuffle(bytes: &[u8], chunk: usize, out: &mut [Self]);
    /// Values from plain little-endian bytes.
    fn from_plain(bytes: &[u8], out: &mut [Self]);
}

macro_rules! elem {
    ($t:ty, $n:expr) => {
        impl Elem for $t {
            const SIZE: usize = $n;
            fn unshuffle(bytes: &[u8], chunk: usize, out: &mut [Self]) {
                for (i, o) in out.iter_mut().enumerate() {
                    let mut v = [0u8; $n];
                    for (j, b) in v.iter_mut().enumerate() {
                        *b = bytes[j * chunk + i];
                    }
                    *o = <$t>::from_le_bytes(v);
                }
            }
            fn from_plain(bytes: &[u8], out: &mut [Self]) {
                for (o, b) in out.iter_mut().zip(bytes.chunks_exact($n)) {
                    let mut v = [0u8; $n];
                    v.copy_from_slice(b);
                    *o = <$t>::from_le_bytes(v);
                }
            }
        }
    };
}
elem!(i64, 8);
elem!(u16, 2);
elem!(u8, 1);

/// Inflates one raw chunk of `chunk` values (optionally byte-shuffled) into `out`, which
/// may be shorter than `chunk` (the dataset's last chunk).
fn decode_into<T: Elem>(
    raw: &[u8],
    shuffle: bool,
    chunk: usize,
    out: &mut [T],
) -> Result<(), String> {
    let mut bytes = vec![0u8; chunk * T::SIZE];
    let mut d = flate2::Decompress::new(true);
    match d.decompress(raw, &mut bytes, flate2::FlushDecompress::Finish) {
        Ok(flate2::Status::StreamEnd) if d.total_out() as usize == bytes.len() => {}
        Ok(_) => {
            return Err(format!(
                "chunk inflates to {} bytes, expected {}",
                d.total_out(),
                bytes.len()
            ))
        }
        Err(e) => return Err(format!("corrupt deflate stream: {e}")),
    }
    if shuffle {
        T::unshuffle(&bytes, chunk, out);
    } else {
        T::from_plain(&bytes, out);
    }
    Ok(())
}

fn read_column_fast<T: Elem>(
    path: &Path,
    ds: &hdf5::Dataset,
    cols: &Columns,
    range: std::ops::Range<usize>,
    out: &mut Vec<T>,
) -> Result<bool, FramesError> {
    let n = range.len();
    out.clear();
    if cols.pipeline == Pipeline::Plain {
        let a = ds
            .read_slice_1d::<T, _>(range)
            .map_err(hdf5_err(path, "read events"))?;
        *out = a.into_raw_vec_and_offset().0;
        return Ok(true);
    }
    let Pipeline::Deflate { shuffle } = cols.pipeline else {
        return Ok(false);
    };
    let first = range.start / cols.chunk;
    let n_chunks = n.div_ceil(cols.chunk);
    let mut raws = Vec::with_capacity(n_chunks);
    for c in first..first + n_chunks {
        match raw_chunk(ds, c, cols.chunk) {
            Some(r) => raws.push(r),
            None => return Ok(false),
        }
    }
    out.resize(n_chunks * cols.chunk, T::default());
    out.par_chunks_mut(cols.chunk)
        .zip(raws.par_iter())
        .try_for_each(|(o, raw)| decode_into(raw, shuffle, cols.chunk, o))
        .map_err(|reason| {
            FramesError::BadEvents(format!(
                "{}: dataset {}: {reason}",
                path.display(),
                ds.name()
            ))
        })?;
    out.truncate(n);
    Ok(true)
}

impl EventSource for FastEventReader {
    type Error = FramesError;

    fn info(&self) -> &StreamInfo {
        &self.info
    }

    fn next_chunk(&mut self, out: &mut EventChunk, max: usize) -> Result<bool, FramesError> {
        let cols = match &mut self.backing {
            Backing::General(r) => return r.next_chunk(out, max).map_err(FramesError::source),
            Backing::Fast(c) => c,
        };
        out.clear();
        if self.pos >= self.len {
            return Ok(false);
        }
        // Whole chunks when the caller allows it, so every raw chunk is decoded once.
        let want = if max >= cols.chunk {
            max / cols.chunk * cols.chunk
        } else {
            max.max(1)
        };
        let range = self.pos..(self.pos + want).min(self.len);
        let aligned = range.start % cols.chunk == 0
            && (range.len() % cols.chunk == 0 || range.end == self.len);
        let path = self.path.as_path();
        let mut fast = aligned || cols.pipeline == Pipeline::Plain;
        if fast {
            fast = read_column_fast(path, &cols.t, cols, range.clone(), &mut out.t)?
                && read_column_fast(path, &cols.x, cols, range.clone(), &mut out.x)?
                && read_column_fast(path, &cols.y, cols, range.clone(), &mut out.y)?
                && read_column_fast(path, &cols.p, cols, range.clone(), &mut out.p)?;
        }
        if !fast {
            self.slow_reads += 1;
            out.clear();
            let e = hdf5_err(path, "read events");
            out.t = cols
                .t
                .read_slice_1d::<i64, _>(range.clone())
                .map_err(&e)?
                .to_vec();
            out.x = cols
                .x
                .read_slice_1d::<u16, _>(range.clone())
                .map_err(&e)?
                .to_vec();
            out.y = cols
                .y
                .read_slice_1d::<u16, _>(range.clone())
                .map_err(&e)?
                .to_vec();
            out.p = cols
                .p
                .read_slice_1d::<u8, _>(range.clone())
                .map_err(&e)?
                .to_vec();
        }
        self.pos = range.end;
        Ok(true)
    }
}
