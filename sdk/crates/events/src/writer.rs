//! [`StandardWriter`]: writes the standard event file, validated and atomic.
//!
//! Validation happens before anything is buffered, per appended chunk: columns of equal
//! length, every event inside the sensor, polarity 0/1, timestamps non-decreasing across
//! all appends. A rejected chunk leaves the writer as it was, and the error names the
//! event's index in the output file.
//!
//! Atomicity: the file is built under a temporary name beside the destination
//! ([`eventlab_core::atomic::TempPath`]) and renamed only by [`StandardWriter::finish`]; a
//! writer that is dropped, or a process that dies, leaves nothing under the final name.
//!
//! Speed: libhdf5 compresses chunks one at a time under its global lock. The writer
//! instead shuffles and deflates whole chunks itself on the rayon pool and hands the
//! finished bytes to `H5Dwrite_chunk`. The result is an ordinary shuffle+deflate dataset,
//! decoded by any HDF5 reader (the tests read it back through libhdf5's own filters).
//! Uncompressed files are written with ordinary hyperslab writes (a copy is all there is).

use crate::attrs;
use crate::codec;
use crate::error::EventsError;
use crate::meta::{attr, EventFileMeta, EVENTS_GROUP, FORMAT_VERSION};
use eventlab_core::atomic::TempPath;
use eventlab_core::EventChunk;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// Compression of the standard file's columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Compression {
    /// No filter (fastest to read and write, largest).
    None,
    /// HDF5 shuffle followed by deflate at `level` (1-9).
    Deflate {
        /// zlib level, 1 (fast) to 9 (small).
        level: u8,
    },
}

/// How the standard file is laid out on disk.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct WriteOptions {
    /// Compression of every column.
    pub compression: Compression,
    /// Events per HDF5 chunk.
    pub chunk_events: usize,
}

impl Default for WriteOptions {
    /// Shuffle + deflate level 4, 2^18 events per chunk (2 MiB of `t` per chunk).
    fn default() -> Self {
        Self {
            compression: Compression::Deflate { level: 4 },
            chunk_events: 1 << 18,
        }
    }
}

/// What [`StandardWriter::finish`] wrote.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct WriteSummary {
    /// The final path.
    pub path: PathBuf,
    /// Number of events.
    pub n_events: u64,
    /// First and last timestamp, `None` if no events.
    pub t_range: Option<(i64, i64)>,
    /// Number of ON events (p = 1).
    pub n_on: u64,
}

/// Chunks compressed per batch: enough tasks to keep every core busy.
const CHUNKS_PER_BATCH: usize = 4;

/// Writes a standard event file.
pub struct StandardWriter {
    // Field order matters: HDF5 handles close (in this order) before the temporary file
    // is removed by `temp`'s drop.
    t_ds: hdf5::Dataset,
    x_ds: hdf5::Dataset,
    y_ds: hdf5::Dataset,
    p_ds: hdf5::Dataset,
    group: hdf5::Group,
    file: hdf5::File,
    temp: TempPath,
    dest: PathBuf,
    meta: EventFileMeta,
    options: WriteOptions,
    buffer: EventChunk,
    written: u64,
    first_t: Option<i64>,
    last_t: Option<i64>,
    n_on: u64,
}

impl StandardWriter {
    /// Starts a standard file at `dest` with default options.
    pub fn create(dest: &Path, meta: &EventFileMeta) -> Result<Self, EventsError> {
        Self::create_with(dest, meta, &WriteOptions::default())
    }

    /// Starts a standard file at `dest` with `options`.
    pub fn create_with(
        dest: &Path,
        meta: &EventFileMeta,
        options: &WriteOptions,
    ) -> Result<Self, EventsError> {
        if meta.sensor.width == 0 || meta.sensor.height == 0 {
            return Err(EventsError::invalid(
                dest,
                format!("sensor size {} has no pixels", meta.sensor),
            ));
        }
        if options.chunk_events == 0 {
            return Err(EventsError::invalid(
                dest,
                "chunk_events must be at least 1",
            ));
        }
        if let Compression::Deflate { level } = options.compression {
            if !(1..=9).contains(&level) {
                return Err(EventsError::invalid(
                    dest,
                    format!("deflate level {level} is not in 1..=9"),
                ));
            }
        }
        let temp = TempPath::beside(dest)?;
        let h5 = |e: hdf5::Error| EventsError::hdf5(dest, "cannot create the event file", &e);
        let file = hdf5::File::create(temp.path()).map_err(h5)?;
        let group = file.create_group(EVENTS_GROUP).map_err(h5)?;
        attrs::write_int(&group, attr::FORMAT, FORMAT_VERSION).map_err(h5)?;
        attrs::write_string(&group, attr::TIME_UNIT, meta.time_unit.as_str()).map_err(h5)?;
        attrs::write_int(&group, attr::WIDTH, i64::from(meta.sensor.width)).map_err(h5)?;
        attrs::write_int(&group, attr::HEIGHT, i64::from(meta.sensor.height)).map_err(h5)?;
        attrs::write_string(&group, attr::CAMERA, &meta.camera).map_err(h5)?;
        attrs::write_string(&group, attr::SOURCE_FILE, &meta.source_file).map_err(h5)?;
        attrs::write_string(&group, attr::SOURCE_SHA256, &meta.source_sha256).map_err(h5)?;
        let t_ds = new_column::<i64>(&group, "t", options).map_err(h5)?;
        let x_ds = new_column::<u16>(&group, "x", options).map_err(h5)?;
        let y_ds = new_column::<u16>(&group, "y", options).map_err(h5)?;
        let p_ds = new_column::<u8>(&group, "p", options).map_err(h5)?;
        Ok(Self {
            t_ds,
            x_ds,
            y_ds,
            p_ds,
            group,
            file,
            temp,
            dest: dest.to_path_buf(),
            meta: meta.clone(),
            options: *options,
            buffer: EventChunk::with_capacity(options.chunk_events * CHUNKS_PER_BATCH),
            written: 0,
            first_t: None,
            last_t: None,
            n_on: 0,
        })
    }

    /// Events accepted so far.
    pub fn len(&self) -> u64 {
        self.written + self.buffer.len() as u64
    }

    /// Whether no events were accepted yet.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Validates and appends `chunk`. On error nothing of `chunk` is kept.
    pub fn append(&mut self, chunk: &EventChunk) -> Result<(), EventsError> {
        if !chunk.is_consistent() {
            return Err(EventsError::invalid(
                &self.dest,
                format!(
                    "appended chunk has columns of different lengths (t={}, x={}, y={}, p={})",
                    chunk.t.len(),
                    chunk.x.len(),
                    chunk.y.len(),
                    chunk.p.len()
                ),
            ));
        }
        let base = self.len();
        crate::reader::check_sensor(&self.dest, chunk, self.meta.sensor, base)?;
        if let Some(i) = chunk.p.iter().position(|&p| p > 1) {
            return Err(EventsError::BadValue {
                path: self.dest.clone(),
                dataset: "p".to_string(),
                index: base + i as u64,
                value: chunk.p[i].to_string(),
                problem: "polarity must be 0 (OFF) or 1 (ON)".to_string(),
            });
        }
        let mut prev = self.last_t;
        for (i, &t) in chunk.t.iter().enumerate() {
            if let Some(pv) = prev {
                if t < pv {
                    return Err(EventsError::TimeBackwards {
                        path: self.dest.clone(),
                        index: base + i as u64,
                        t,
                        previous: pv,
                        count_note: String::new(),
                    });
                }
            }
            prev = Some(t);
        }
        if let (None, Some(&t0)) = (self.first_t, chunk.t.first()) {
            self.first_t = Some(t0);
        }
        if let Some(&tn) = chunk.t.last() {
            self.last_t = Some(tn);
        }
        self.n_on += chunk.p.iter().map(|&p| u64::from(p)).sum::<u64>();
        self.buffer.extend_from(chunk);
        let batch = self.options.chunk_events * CHUNKS_PER_BATCH;
        if self.buffer.len() >= batch {
            let full = self.buffer.len() / self.options.chunk_events * self.options.chunk_events;
            self.flush(full)?;
        }
        Ok(())
    }

    /// Writes the first `n` buffered events (a whole number of chunks, or everything at the
    /// end) and removes them from the buffer.
    fn flush(&mut self, n: usize) -> Result<(), EventsError> {
        if n == 0 {
            return Ok(());
        }
        if self.options.compression == Compression::None {
            // Nothing to compress: libhdf5 copies the buffers straight into the file.
            let start = self.written as usize;
            let new_len = start + n;
            let h5 = |e: hdf5::Error| EventsError::hdf5(&self.dest, "cannot write events", &e);
            let b = &self.buffer;
            self.t_ds.resize(new_len).map_err(h5)?;
            self.t_ds
                .write_slice(&b.t[..n], start..new_len)
                .map_err(h5)?;
            self.x_ds.resize(new_len).map_err(h5)?;
            self.x_ds
                .write_slice(&b.x[..n], start..new_len)
                .map_err(h5)?;
            self.y_ds.resize(new_len).map_err(h5)?;
            self.y_ds
                .write_slice(&b.y[..n], start..new_len)
                .map_err(h5)?;
            self.p_ds.resize(new_len).map_err(h5)?;
            self.p_ds
                .write_slice(&b.p[..n], start..new_len)
                .map_err(h5)?;
            self.written = new_len as u64;
            drain_front(&mut self.buffer, n);
            return Ok(());
        }
        let l = self.options.chunk_events;
        let compression = self.options.compression;
        let b = &self.buffer;
        let n_chunks = n.div_ceil(l);
        // One task per (column, chunk): (column index, chunk index, bytes).
        let mut tasks: Vec<(usize, usize, &[u8], usize)> = Vec::with_capacity(4 * n_chunks);
        for c in 0..n_chunks {
            let (lo, hi) = (c * l, ((c + 1) * l).min(n));
            tasks.push((0, c, bytemuck::cast_slice(&b.t[lo..hi]), 8));
            tasks.push((1, c, bytemuck::cast_slice(&b.x[lo..hi]), 2));
            tasks.push((2, c, bytemuck::cast_slice(&b.y[lo..hi]), 2));
            tasks.push((3, c, &b.p[lo..hi], 1));
        }
        let encoded: Vec<(usize, usize, Vec<u8>)> = tasks
            .into_par_iter()
            .map(|(col, c, bytes, es)| encode_chunk(bytes, es, l, compression).map(|v| (col, c, v)))
            .collect::<Result<_, String>>()
            .map_err(|e| EventsError::invalid(&self.dest, e))?;
        let new_len = self.written as usize + n;
        let h5 = |e: hdf5::Error| EventsError::hdf5(&self.dest, "cannot write events", &e);
        for ds in [&self.t_ds, &self.x_ds, &self.y_ds, &self.p_ds] {
            ds.resize(new_len).map_err(h5)?;
        }
        for (col, c, bytes) in &encoded {
            let ds = [&self.t_ds, &self.x_ds, &self.y_ds, &self.p_ds][*col];
            let offset = self.written + (c * l) as u64;
            write_raw_chunk(ds, offset, bytes).map_err(h5)?;
        }
        self.written = new_len as u64;
        drain_front(&mut self.buffer, n);
        Ok(())
    }

    /// Writes what is buffered, closes the file and renames it to its destination.
    pub fn finish(mut self) -> Result<WriteSummary, EventsError> {
        let n = self.buffer.len();
        self.flush(n)?;
        self.file
            .flush()
            .map_err(|e| EventsError::hdf5(&self.dest, "cannot flush the event file", &e))?;
        let summary = WriteSummary {
            path: self.dest.clone(),
            n_events: self.written,
            t_range: self.first_t.zip(self.last_t),
            n_on: self.n_on,
        };
        let Self {
            t_ds,
            x_ds,
            y_ds,
            p_ds,
            group,
            file,
            temp,
            ..
        } = self;
        drop((t_ds, x_ds, y_ds, p_ds, group));
        file.close()
            .map_err(|e| EventsError::hdf5(&summary.path, "cannot close the event file", &e))?;
        temp.persist()?;
        Ok(summary)
    }
}

impl std::fmt::Debug for StandardWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StandardWriter")
            .field("dest", &self.dest)
            .field("events", &self.len())
            .field("options", &self.options)
            .finish_non_exhaustive()
    }
}

fn new_column<T: hdf5::H5Type>(
    group: &hdf5::Group,
    name: &str,
    options: &WriteOptions,
) -> hdf5::Result<hdf5::Dataset> {
    let builder = group
        .new_dataset::<T>()
        .chunk(options.chunk_events)
        .shape(0..);
    let builder = match options.compression {
        Compression::None => builder,
        Compression::Deflate { level } => builder.shuffle().deflate(level),
    };
    let ds = builder.create(name)?;
    let expected = match options.compression {
        Compression::None => vec![],
        Compression::Deflate { level } => {
            vec![
                hdf5::filters::Filter::Shuffle,
                hdf5::filters::Filter::Deflate(level),
            ]
        }
    };
    if ds.filters() != expected {
        return Err(hdf5::Error::Internal(format!(
            "dataset {name} got filters {:?}, expected {expected:?}",
            ds.filters()
        )));
    }
    Ok(ds)
}

/// Removes the first `n` events of `c`, keeping its allocations.
fn drain_front(c: &mut EventChunk, n: usize) {
    c.t.drain(..n);
    c.x.drain(..n);
    c.y.drain(..n);
    c.p.drain(..n);
}

/// Shuffles and deflates one chunk's bytes, padded with zeros to a full chunk (libhdf5
/// stores edge chunks full size too).
fn encode_chunk(
    bytes: &[u8],
    elem_size: usize,
    chunk_events: usize,
    compression: Compression,
) -> Result<Vec<u8>, String> {
    let full = chunk_events * elem_size;
    let mut padded;
    let data: &[u8] = if bytes.len() == full {
        bytes
    } else {
        padded = vec![0u8; full];
        padded[..bytes.len()].copy_from_slice(bytes);
        &padded
    };
    match compression {
        Compression::None => Ok(data.to_vec()),
        Compression::Deflate { level } => {
            let mut shuffled = vec![0u8; full];
            codec::shuffle(data, &mut shuffled, elem_size);
            padded = shuffled;
            codec::deflate(&padded, u32::from(level))
        }
    }
}

fn write_raw_chunk(ds: &hdf5::Dataset, offset: u64, bytes: &[u8]) -> hdf5::Result<()> {
    hdf5::sync::sync(|| unsafe {
        let off: [hdf5_sys::h5::hsize_t; 1] = [offset as _];
        hdf5::h5check(hdf5_sys::h5d::H5Dwrite_chunk(
            ds.id(),
            hdf5_sys::h5p::H5P_DEFAULT,
            0,
            off.as_ptr(),
            bytes.len(),
            bytes.as_ptr().cast(),
        ))
        .map(|_| ())
    })
}
