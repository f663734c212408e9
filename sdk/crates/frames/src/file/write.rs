//! Writing a frames file: a [`FrameSink`] that compresses frames in parallel batches and
//! stores each as one HDF5 chunk.
//!
//! Why direct chunk writes: HDF5 runs its filters under one global lock, so letting it
//! deflate would serialise frame compression with event decompression in the reader. We
//! apply the dataset's declared filters ourselves (byte shuffle, then zlib deflate, exactly
//! what HDF5's `shuffle` + `deflate` filters do, so every HDF5 reader decodes the chunks)
//! on all cores, and hand HDF5 only finished bytes.
//!
//! Counts start as `uint16`. If a frame has a count above 65535, the frames written so far
//! are copied once into a fresh `uint32` file and writing goes on there, so the stored
//! dtype is the smallest lossless one without a second pass over the events.

use eventlab_core::atomic::TempPath;
use eventlab_core::Place;
use rayon::prelude::*;
use std::io::Write;
use std::path::{Path, PathBuf};

use super::{write_str_attr, CHANNEL_ORDER_SPLIT, CHANNEL_ORDER_SUMMED, FORMAT_VERSION};
use crate::generate::{FrameLayout, FrameSink, GenerationStats};
use crate::{FrameParams, FramesError};

/// Deflate level of the frame chunks: frames are sparse, so level 1 already shrinks them
/// ~10x and keeps writing far faster than reading the events.
const DEFLATE_LEVEL: u32 = 1;
/// Frames compressed together (bounded memory: 32 frames of 346x260x2 u16 = 11 MB).
const BATCH_FRAMES: usize = 32;

/// What the frames file records about how its frames were made.
#[derive(Debug, Clone)]
pub struct FramesMeta {
    /// The parameters.
    pub params: FrameParams,
    /// Checksum (hex SHA-256) of the source events file, or a description for in-memory
    /// sources.
    pub source_checksum: String,
    /// The cache key this file was built under (empty outside the cache).
    pub cache_key: String,
    /// The hot pixels that were removed.
    pub hot_pixels: Vec<(u16, u16)>,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Dtype {
    U16,
    U32,
}

struct Open {
    tmp: TempPath,
    file: hdf5::File,
    counts: hdf5::Dataset,
    capacity: usize,
}

/// Writes frames to `dest` atomically; call [`FramesWriter::finish`] to publish the file.
pub struct FramesWriter {
    dest: PathBuf,
    layout: FrameLayout,
    meta: FramesMeta,
    dtype: Dtype,
    open: Option<Open>,
    places: Vec<Place>,
    window_index: Vec<u64>,
    written: usize,
    /// Shuffled, not yet compressed frames of the current batch.
    pending: Vec<Vec<u8>>,
    /// Buffers to reuse.
    spare: Vec<Vec<u8>>,
}

/// Writes `counts` as `elem`-byte little-endian values, byte-shuffled (HDF5's shuffle
/// filter: all first bytes, then all second bytes, ...), in one pass per byte plane.
fn shuffled_bytes<C: Copy + Into<u32>>(counts: &[C], elem: usize, out: &mut Vec<u8>) {
    let n = counts.len();
    out.clear();
    out.resize(n * elem, 0);
    for (j, plane) in out.chunks_exact_mut(n.max(1)).enumerate().take(elem) {
        for (o, &c) in plane.iter_mut().zip(counts) {
            *o = (c.into() >> (8 * j)) as u8;
        }
    }
}

/// zlib-deflates one shuffled chunk (HDF5's deflate filter format).
fn deflate(shuffled: &[u8]) -> std::io::Result<Vec<u8>> {
    let mut enc = flate2::write::ZlibEncoder::new(
        Vec::with_capacity(shuffled.len() / 8 + 64),
        flate2::Compression::new(DEFLATE_LEVEL),
    );
    enc.write_all(shuffled)?;
    enc.finish()
}

impl FramesWriter {
    /// Starts a frames file at `dest` (written under a temporary name beside it).
    pub fn create(dest: &Path, layout: FrameLayout, meta: FramesMeta) -> Result<Self, FramesError> {
        let mut w = Self {
            dest: dest.to_path_buf(),
            layout,
            meta,
            dtype: Dtype::U16,
            open: None,
            places: Vec::new(),
            window_index: Vec::new(),
            written: 0,
            pending: Vec::new(),
            spare: Vec::new(),
        };
        w.open = Some(w.open_file(Dtype::U16)?);
        Ok(w)
    }

    fn open_file(&self, dtype: Dtype) -> Result<Open, FramesError> {
        let tmp = TempPath::beside(&self.dest)?;
        let path = tmp.path().to_path_buf();
        let h = |what: &str| {
            let path = path.clone();
            let what = what.to_string();
            move |e: hdf5::Error| FramesError::hdf5(&path, &what, e)
        };
        let file = hdf5::File::create(&path).map_err(h("create"))?;
        let group = file.create_group("frames").map_err(h("create /frames"))?;
        let (c, hh, ww) = (
            self.layout.channels,
            self.layout.sensor.height as usize,
            self.layout.sensor.width as usize,
        );
        let builder = match dtype {
            Dtype::U16 => group.new_dataset::<u16>(),
            Dtype::U32 => group.new_dataset::<u32>(),
        };
        let capacity = 0;
        let counts = builder
            .shape((hdf5::Extent::resizable(capacity), c, hh, ww))
            .chunk((1, c, hh, ww))
            .shuffle()
            .deflate(DEFLATE_LEVEL as u8)
            .obj_track_times(false)
            .create("counts")
            .map_err(h("create /frames/counts"))?;
        Ok(Open {
            tmp,
            file,
            counts,
            capacity,
        })
    }

    fn flush_pending(&mut self) -> Result<(), FramesError> {
        let compressed: Vec<std::io::Result<Vec<u8>>> =
            self.pending.par_iter().map(|f| deflate(f)).collect();
        let Some(open) = self.open.as_mut() else {
            return Ok(());
        };
        let path = open.tmp.path().to_path_buf();
        for chunk in compressed {
            let chunk = chunk.map_err(|e| FramesError::io(&path, e))?;
            write_chunk(open, self.written, &chunk, self.layout)
                .map_err(|e| FramesError::hdf5(&path, "write frame", e))?;
            self.written += 1;
        }
        self.spare.append(&mut self.pending);
        Ok(())
    }

    /// Copies the frames written so far into a fresh `uint32` file.
    fn upgrade_to_u32(&mut self) -> Result<(), FramesError> {
        self.flush_pending()?;
        let old = self.open.take();
        self.dtype = Dtype::U32;
        let mut new = self.open_file(Dtype::U32)?;
        if let Some(old) = old {
            let path = old.tmp.path().to_path_buf();
            for i in 0..self.written {
                let frame: Vec<u32> = read_frame_u32(&old.counts, i)
                    .map_err(|e| FramesError::hdf5(&path, "re-read frame", e))?;
                let mut shuffled = Vec::new();
                shuffled_bytes(&frame, 4, &mut shuffled);
                let chunk = deflate(&shuffled).map_err(|e| FramesError::io(&path, e))?;
                write_chunk(&mut new, i, &chunk, self.layout)
                    .map_err(|e| FramesError::hdf5(new.tmp.path(), "write frame", e))?;
            }
            drop(old); // closes and removes the uint16 temporary file
        }
        self.open = Some(new);
        Ok(())
    }

    /// Writes the per-frame arrays and the attributes, then renames the file into place.
    pub fn finish(mut self, stats: &GenerationStats) -> Result<PathBuf, FramesError> {
        self.flush_pending()?;
        let open = self
            .open
            .take()
            .ok_or_else(|| FramesError::hdf5(&self.dest, "finish", "no open file"))?;
        let path = open.tmp.path().to_path_buf();
        let h = |what: &'static str| {
            let path = path.clone();
            move |e: hdf5::Error| FramesError::hdf5(&path, what, e)
        };
        let n = self.written;
        if open.capacity != n {
            open.counts
                .resize((
                    n,
                    self.layout.channels,
                    self.layout.sensor.height as usize,
                    self.layout.sensor.width as usize,
                ))
                .map_err(h("resize counts"))?;
        }
        let group = open.file.group("frames").map_err(h("open /frames"))?;
        let t_start: Vec<i64> = self.places.iter().map(|p| p.t_start).collect();
        let t_end: Vec<i64> = self.places.iter().map(|p| p.t_end).collect();
        let n_events: Vec<u64> = self.places.iter().map(|p| p.n_events).collect();
        let write_1d = |name: &str,
                        f: &dyn Fn(hdf5::DatasetBuilder) -> hdf5::Result<hdf5::Dataset>|
         -> Result<(), FramesError> {
            f(group.new_dataset_builder())
                .map(|_| ())
                .map_err(|e| FramesError::hdf5(&path, &format!("write /frames/{name}"), e))
        };
        write_1d("t_start", &|b| {
            b.with_data(&t_start)
                .obj_track_times(false)
                .create("t_start")
        })?;
        write_1d("t_end", &|b| {
            b.with_data(&t_end).obj_track_times(false).create("t_end")
        })?;
        write_1d("n_events", &|b| {
            b.with_data(&n_events)
                .obj_track_times(false)
                .create("n_events")
        })?;
        write_1d("window_index", &|b| {
            b.with_data(&self.window_index)
                .obj_track_times(false)
                .create("window_index")
        })?;
        let attrs: Vec<(&str, String)> = vec![
            ("params_json", json(&self.meta.params)),
            ("source_checksum", self.meta.source_checksum.clone()),
            ("time_unit", self.layout.time_unit.as_str().to_string()),
            (
                "channel_order",
                if self.layout.channels == 2 {
                    CHANNEL_ORDER_SPLIT
                } else {
                    CHANNEL_ORDER_SUMMED
                }
                .to_string(),
            ),
            (
                "dtype",
                if self.dtype == Dtype::U16 {
                    "uint16"
                } else {
                    "uint32"
                }
                .to_string(),
            ),
            ("hot_pixels_json", json(&self.meta.hot_pixels)),
            ("stats_json", json(stats)),
            ("cache_key", self.meta.cache_key.clone()),
            ("compression", format!("shuffle+deflate({DEFLATE_LEVEL})")),
            (
                "eventlab_frames_version",
                env!("CARGO_PKG_VERSION").to_string(),
            ),
        ];
        for (name, value) in attrs {
            write_str_attr(&group, name, &value)
                .map_err(|e| FramesError::hdf5(&path, &format!("write attribute {name}"), e))?;
        }
        let scalars: [(&str, u32); 3] = [
            ("format_version", FORMAT_VERSION),
            ("sensor_width", self.layout.sensor.width as u32),
            ("sensor_height", self.layout.sensor.height as u32),
        ];
        for (name, value) in scalars {
            group
                .new_attr::<u32>()
                .shape(())
                .create(name)
                .and_then(|a| a.write_scalar(&value))
                .map_err(|e| FramesError::hdf5(&path, &format!("write attribute {name}"), e))?;
        }
        drop(group);
        let Open {
            tmp, file, counts, ..
        } = open;
        drop(counts);
        file.close().map_err(h("close"))?;
        tmp.persist()?;
        Ok(self.dest)
    }
}

/// JSON of an attribute value (all are plain serde types, which always serialise).
fn json<T: serde::Serialize>(v: &T) -> String {
    serde_json::to_string(v).unwrap_or_default()
}

fn write_chunk(
    open: &mut Open,
    index: usize,
    bytes: &[u8],
    layout: FrameLayout,
) -> hdf5::Result<()> {
    if index >= open.capacity {
        let cap = (open.capacity * 2).max(64).max(index + 1);
        open.counts.resize((
            cap,
            layout.channels,
            layout.sensor.height as usize,
            layout.sensor.width as usize,
        ))?;
        open.capacity = cap;
    }
    let offset: [hdf5_sys::h5::hsize_t; 4] = [index as u64, 0, 0, 0];
    let id = open.counts.id();
    let status = hdf5::sync::sync(|| unsafe {
        // SAFETY: `id` is a live dataset handle; `offset` has one entry per dimension;
        // `bytes` is a complete chunk filtered with the dataset's own filter pipeline.
        hdf5_sys::h5d::H5Dwrite_chunk(
            id,
            hdf5_sys::h5p::H5P_DEFAULT,
            0,
            offset.as_ptr(),
            bytes.len(),
            bytes.as_ptr().cast(),
        )
    });
    if status < 0 {
        return Err(hdf5::Error::from("H5Dwrite_chunk failed"));
    }
    Ok(())
}

pub(crate) fn read_frame_u32(ds: &hdf5::Dataset, i: usize) -> hdf5::Result<Vec<u32>> {
    let a: ndarray::Array4<u32> = ds.read_slice(ndarray::s![i..i + 1, .., .., ..])?;
    let (v, _) = a.into_raw_vec_and_offset();
    Ok(v)
}

impl FrameSink for FramesWriter {
    fn frame(
        &mut self,
        place: Place,
        window_index: u64,
        counts: &[u32],
    ) -> Result<(), FramesError> {
        if self.dtype == Dtype::U16 && counts.iter().copied().max().unwrap_or(0) > u16::MAX as u32 {
            self.upgrade_to_u32()?;
        }
        self.push_frame(place, window_index, counts)
    }

    fn frame_u16(
        &mut self,
        place: Place,
        window_index: u64,
        counts: &[u16],
    ) -> Result<(), FramesError> {
        self.push_frame(place, window_index, counts)
    }
}

impl FramesWriter {
    /// Shuffles one frame into the pending batch (in the file's current dtype).
    fn push_frame<C: Copy + Into<u32>>(
        &mut self,
        place: Place,
        window_index: u64,
        counts: &[C],
    ) -> Result<(), FramesError> {
        let elem = if self.dtype == Dtype::U16 { 2 } else { 4 };
        let mut buf = self.spare.pop().unwrap_or_default();
        shuffled_bytes(counts, elem, &mut buf);
        self.pending.push(buf);
        self.places.push(place);
        self.window_index.push(window_index);
        if self.pending.len() >= BATCH_FRAMES {
            self.flush_pending()?;
        }
        Ok(())
    }
}
