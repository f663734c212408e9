//! Reading a frames file: [`FramesFile`], the [`FrameAccess`] methods use.
//!
//! Opening checks everything a later read relies on (format version, dataset shapes, dtype,
//! channel order, sensor) and fails with the file name and the first inconsistency, so a
//! method never gets a frame that silently means something else.

use eventlab_core::{FrameAccess, FrameAccessError, Place, SensorSize, TimeUnit};
use std::path::{Path, PathBuf};

use super::{
    read_str_attr, write::read_frame_u32, CHANNEL_ORDER_SPLIT, CHANNEL_ORDER_SUMMED, FORMAT_VERSION,
};
use crate::{FrameParams, FramesError, GenerationStats};

/// An open frames file.
pub struct FramesFile {
    path: PathBuf,
    _file: hdf5::File,
    counts: hdf5::Dataset,
    params: FrameParams,
    places: Vec<Place>,
    window_index: Vec<u64>,
    sensor: SensorSize,
    channels: usize,
    time_unit: TimeUnit,
    source_checksum: String,
    cache_key: String,
    dtype: String,
    hot_pixels: Vec<(u16, u16)>,
    stats: GenerationStats,
}

impl std::fmt::Debug for FramesFile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FramesFile")
            .field("path", &self.path)
            .field("frames", &self.places.len())
            .field("sensor", &self.sensor)
            .field("channels", &self.channels)
            .finish_non_exhaustive()
    }
}

impl FramesFile {
    /// Opens and checks a frames file.
    pub fn open(path: &Path) -> Result<FramesFile, FramesError> {
        let bad = |reason: String| FramesError::BadFramesFile {
            path: path.to_path_buf(),
            reason,
        };
        if !path.is_file() {
            return Err(FramesError::io(
                path,
                std::io::Error::new(std::io::ErrorKind::NotFound, "no such frames file"),
            ));
        }
        let file = hdf5::File::open(path).map_err(|e| bad(format!("cannot open as HDF5 ({e})")))?;
        let group = file
            .group("frames")
            .map_err(|_| bad("no /frames group".into()))?;
        let attr_str = |name: &str| {
            read_str_attr(&group, name).map_err(|e| bad(format!("attribute {name}: {e}")))
        };
        let attr_u32 = |name: &str| -> Result<u32, FramesError> {
            group
                .attr(name)
                .and_then(|a| a.read_scalar::<u32>())
                .map_err(|e| bad(format!("attribute {name}: {e}")))
        };
        let version = attr_u32("format_version")?;
        if version != FORMAT_VERSION {
            return Err(bad(format!(
                "format version {version}, this eventlab reads version {FORMAT_VERSION} (rebuild the frames)"
            )));
        }
        let params: FrameParams = serde_json::from_str(&attr_str("params_json")?)
            .map_err(|e| bad(format!("params_json: {e}")))?;
        let time_unit: TimeUnit = attr_str("time_unit")?
            .parse()
            .map_err(|e| bad(format!("time_unit: {e}")))?;
        let width = u16::try_from(attr_u32("sensor_width")?)
            .map_err(|_| bad("sensor_width too large".into()))?;
        let height = u16::try_from(attr_u32("sensor_height")?)
            .map_err(|_| bad("sensor_height too large".into()))?;
        let sensor = SensorSize::new(width, height);
        let order = attr_str("channel_order")?;
        let channels = match order.as_str() {
            CHANNEL_ORDER_SPLIT => 2,
            CHANNEL_ORDER_SUMMED => 1,
            other => return Err(bad(format!("unknown channel_order {other:?}"))),
        };
        let dtype = attr_str("dtype")?;
        let counts = group
            .dataset("counts")
            .map_err(|_| bad("no /frames/counts dataset".into()))?;
        let shape = counts.shape();
        let n = shape.first().copied().unwrap_or(0);
        if shape != [n, channels, height as usize, width as usize] {
            return Err(bad(format!(
                "/frames/counts has shape {shape:?}, expected [N, {channels}, {height}, {width}]"
            )));
        }
        let stored = counts
            .dtype()
            .map_err(|e| bad(format!("counts dtype: {e}")))?;
        let want_size = match dtype.as_str() {
            "uint16" => 2,
            "uint32" => 4,
            other => return Err(bad(format!("unknown dtype attribute {other:?}"))),
        };
        if stored.size() != want_size {
            return Err(bad(format!(
                "dtype attribute says {dtype} but counts has {}-byte elements",
                stored.size()
            )));
        }
        let read_1d = |name: &str| -> Result<hdf5::Dataset, FramesError> {
            let ds = group
                .dataset(name)
                .map_err(|_| bad(format!("no /frames/{name} dataset")))?;
            if ds.shape() != [n] {
                return Err(bad(format!(
                    "/frames/{name} has shape {:?}, expected [{n}]",
                    ds.shape()
                )));
            }
            Ok(ds)
        };
        let read_err = |name: &str, e: hdf5::Error| bad(format!("reading /frames/{name}: {e}"));
        let t_start: Vec<i64> = read_1d("t_start")?
            .read_raw()
            .map_err(|e| read_err("t_start", e))?;
        let t_end: Vec<i64> = read_1d("t_end")?
            .read_raw()
            .map_err(|e| read_err("t_end", e))?;
        let n_events: Vec<u64> = read_1d("n_events")?
            .read_raw()
            .map_err(|e| read_err("n_events", e))?;
        let window_index: Vec<u64> = read_1d("window_index")?
            .read_raw()
            .map_err(|e| read_err("window_index", e))?;
        let places = (0..n)
            .map(|i| {
                let id = u32::try_from(i).map_err(|_| bad("more than 2^32 frames".into()))?;
                Ok(Place {
                    id,
                    t_start: t_start[i],
                    t_end: t_end[i],
                    n_events: n_events[i],
                })
            })
            .collect::<Result<Vec<_>, FramesError>>()?;
        let hot_pixels: Vec<(u16, u16)> = serde_json::from_str(&attr_str("hot_pixels_json")?)
            .map_err(|e| bad(format!("hot_pixels_json: {e}")))?;
        let stats: GenerationStats = serde_json::from_str(&attr_str("stats_json")?)
            .map_err(|e| bad(format!("stats_json: {e}")))?;
        let source_checksum = attr_str("source_checksum")?;
        let cache_key = attr_str("cache_key")?;
        drop(group);
        Ok(FramesFile {
            path: path.to_path_buf(),
            _file: file,
            counts,
            params,
            places,
            window_index,
            sensor,
            channels,
            time_unit,
            source_checksum,
            cache_key,
            dtype,
            hot_pixels,
            stats,
        })
    }

    /// The file's path.
    pub fn path(&self) -> &Path {
        &self.path
    }
    /// The parameters the frames were made with.
    pub fn params(&self) -> &FrameParams {
        &self.params
    }
    /// All places (one per frame), ids `0..len`.
    pub fn places(&self) -> Vec<Place> {
        self.places.clone()
    }
    /// Index of each frame before place subsampling.
    pub fn window_indices(&self) -> &[u64] {
        &self.window_index
    }
    /// Unit of every timestamp.
    pub fn time_unit(&self) -> TimeUnit {
        self.time_unit
    }
    /// Checksum of the source events file.
    pub fn source_checksum(&self) -> &str {
        &self.source_checksum
    }
    /// Cache key the file was built under (empty outside the cache).
    pub fn cache_key(&self) -> &str {
        &self.cache_key
    }
    /// Stored dtype of the counts: `uint16` or `uint32`.
    pub fn dtype(&self) -> &str {
        &self.dtype
    }
    /// The hot pixels that were removed.
    pub fn hot_pixels(&self) -> &[(u16, u16)] {
        &self.hot_pixels
    }
    /// What generation saw.
    pub fn stats(&self) -> &GenerationStats {
        &self.stats
    }
}

impl FrameAccess for FramesFile {
    fn len(&self) -> usize {
        self.places.len()
    }
    fn sensor(&self) -> SensorSize {
        self.sensor
    }
    fn channels(&self) -> usize {
        self.channels
    }
    fn place(&self, i: usize) -> Place {
        self.places[i]
    }
    fn read_frame(&mut self, i: usize, out: &mut Vec<u32>) -> Result<(), FrameAccessError> {
        if i >= self.places.len() {
            return Err(FrameAccessError(format!(
                "{}: frame {i} out of range ({} frames)",
                self.path.display(),
                self.places.len()
            )));
        }
        let v = read_frame_u32(&self.counts, i).map_err(|e| {
            FrameAccessError(format!("{}: reading frame {i}: {e}", self.path.display()))
        })?;
        *out = v;
        Ok(())
    }
}
