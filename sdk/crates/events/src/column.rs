//! One event column in a file: its dataset, stored type, and how a range of it is read.
//!
//! Foreign files store the same logical column in many types (u64 or i64 or f64 seconds
//! timestamps, i16 or u16 coordinates, bool or u8 or ±1 polarity). A column is read in its
//! stored type ([`ColumnData`]) and converted afterwards (see [`crate::convert`]), so every
//! check (overflow, negative coordinate, bad polarity) sees the value as the file holds it.
//!
//! Reading goes through [`crate::rawchunk`] (raw chunks decoded in parallel outside
//! libhdf5's global lock) when the dataset's filters allow it, and through an ordinary
//! HDF5 hyperslab read otherwise.

use crate::error::EventsError;
use crate::open::classify_message;
use crate::rawchunk::{ChunkCache, ChunkPlan};
use hdf5::types::{FloatSize, IntSize, TypeDescriptor};
use std::ops::Range;
use std::path::Path;

/// The stored element type of a column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum StorageType {
    U8,
    U16,
    U32,
    U64,
    I8,
    I16,
    I32,
    I64,
    F32,
    F64,
    /// HDF5 boolean enum (h5py bool), one byte 0/1.
    Bool,
}

impl StorageType {
    /// Maps an HDF5 type to a storage type, if it is a plain number or boolean.
    pub(crate) fn from_descriptor(d: &TypeDescriptor) -> Option<Self> {
        Some(match d {
            TypeDescriptor::Unsigned(IntSize::U1) => Self::U8,
            TypeDescriptor::Unsigned(IntSize::U2) => Self::U16,
            TypeDescriptor::Unsigned(IntSize::U4) => Self::U32,
            TypeDescriptor::Unsigned(IntSize::U8) => Self::U64,
            TypeDescriptor::Integer(IntSize::U1) => Self::I8,
            TypeDescriptor::Integer(IntSize::U2) => Self::I16,
            TypeDescriptor::Integer(IntSize::U4) => Self::I32,
            TypeDescriptor::Integer(IntSize::U8) => Self::I64,
            TypeDescriptor::Float(FloatSize::U4) => Self::F32,
            TypeDescriptor::Float(FloatSize::U8) => Self::F64,
            TypeDescriptor::Boolean => Self::Bool,
            _ => return None,
        })
    }

    /// Bytes per element.
    pub(crate) fn size(self) -> usize {
        match self {
            Self::U8 | Self::I8 | Self::Bool => 1,
            Self::U16 | Self::I16 => 2,
            Self::U32 | Self::I32 | Self::F32 => 4,
            Self::U64 | Self::I64 | Self::F64 => 8,
        }
    }

    /// Whether the values are floating point.
    pub(crate) fn is_float(self) -> bool {
        matches!(self, Self::F32 | Self::F64)
    }
}

/// Values of a column in their stored type.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum ColumnData {
    U8(Vec<u8>),
    U16(Vec<u16>),
    U32(Vec<u32>),
    U64(Vec<u64>),
    I8(Vec<i8>),
    I16(Vec<i16>),
    I32(Vec<i32>),
    I64(Vec<i64>),
    F32(Vec<f32>),
    F64(Vec<f64>),
    /// Booleans as bytes 0/1.
    Bool(Vec<u8>),
}

impl ColumnData {
    /// `n` zeroed values of type `ty`.
    pub(crate) fn zeroed(ty: StorageType, n: usize) -> Self {
        match ty {
            StorageType::U8 => Self::U8(vec![0; n]),
            StorageType::U16 => Self::U16(vec![0; n]),
            StorageType::U32 => Self::U32(vec![0; n]),
            StorageType::U64 => Self::U64(vec![0; n]),
            StorageType::I8 => Self::I8(vec![0; n]),
            StorageType::I16 => Self::I16(vec![0; n]),
            StorageType::I32 => Self::I32(vec![0; n]),
            StorageType::I64 => Self::I64(vec![0; n]),
            StorageType::F32 => Self::F32(vec![0.0; n]),
            StorageType::F64 => Self::F64(vec![0.0; n]),
            StorageType::Bool => Self::Bool(vec![0; n]),
        }
    }

    /// `n` values of type `ty`, reusing `recycled`'s allocation when it has that type (its
    /// pages are already mapped, which saves the page faults of a fresh allocation).
    ///
    /// The values are unspecified (old contents or zeros): callers overwrite all of them.
    /// Keeping the old contents spares a memset of the whole buffer on every streamed read.
    pub(crate) fn reuse(ty: StorageType, n: usize, recycled: Option<ColumnData>) -> Self {
        macro_rules! again {
            ($v:expr, $zero:expr) => {{
                let mut v = $v;
                v.truncate(n);
                v.resize(n, $zero);
                v
            }};
        }
        match (ty, recycled) {
            (StorageType::I64, Some(Self::I64(v))) => Self::I64(again!(v, 0)),
            (StorageType::U16, Some(Self::U16(v))) => Self::U16(again!(v, 0)),
            (StorageType::U8, Some(Self::U8(v))) => Self::U8(again!(v, 0)),
            (StorageType::U64, Some(Self::U64(v))) => Self::U64(again!(v, 0)),
            _ => Self::zeroed(ty, n),
        }
    }

    /// The values as little-endian bytes to decode into (the in-memory layout on the
    /// little-endian machines eventlab supports; see [`crate::rawchunk`]).
    pub(crate) fn as_bytes_mut(&mut self) -> &mut [u8] {
        match self {
            Self::U8(v) | Self::Bool(v) => v.as_mut_slice(),
            Self::U16(v) => bytemuck::cast_slice_mut(v),
            Self::U32(v) => bytemuck::cast_slice_mut(v),
            Self::U64(v) => bytemuck::cast_slice_mut(v),
            Self::I8(v) => bytemuck::cast_slice_mut(v),
            Self::I16(v) => bytemuck::cast_slice_mut(v),
            Self::I32(v) => bytemuck::cast_slice_mut(v),
            Self::I64(v) => bytemuck::cast_slice_mut(v),
            Self::F32(v) => bytemuck::cast_slice_mut(v),
            Self::F64(v) => bytemuck::cast_slice_mut(v),
        }
    }
}

/// One opened column.
pub(crate) struct Column {
    /// Full dataset path, for messages.
    pub(crate) name: String,
    pub(crate) ds: hdf5::Dataset,
    pub(crate) storage: StorageType,
    pub(crate) len: u64,
    /// Parallel raw-chunk decoding plan, when the filters allow it.
    pub(crate) plan: Option<ChunkPlan>,
    /// The last decoded chunk that a read used only in part.
    pub(crate) cache: ChunkCache,
}

impl Column {
    /// Opens dataset `name` of `file` as the `role` column.
    pub(crate) fn open(
        file: &hdf5::File,
        path: &Path,
        name: &str,
        role: &'static str,
    ) -> Result<Self, EventsError> {
        if !link_exists(file, name) {
            return Err(EventsError::MissingDataset {
                path: path.to_path_buf(),
                dataset: name.to_string(),
                role: role.to_string(),
            });
        }
        let ds = file.dataset(name).map_err(|e| {
            classify_message(
                path,
                &crate::error::flatten(&e),
                &format!("cannot open dataset {name}"),
            )
        })?;
        let unsupported = |found: String| EventsError::UnsupportedColumn {
            path: path.to_path_buf(),
            dataset: name.to_string(),
            role: role.to_string(),
            found,
        };
        let shape = ds.shape();
        if shape.len() != 1 {
            return Err(unsupported(format!(
                "shape {shape:?} (a 1-D dataset is needed)"
            )));
        }
        let desc = ds
            .dtype()
            .and_then(|t| t.to_descriptor())
            .map_err(|e| EventsError::hdf5(path, format!("cannot read the type of {name}"), &e))?;
        let storage = StorageType::from_descriptor(&desc)
            .ok_or_else(|| unsupported(format!("type {desc}")))?;
        crate::filters::check_available(&ds, path, name)?;
        let ds = if ds.is_chunked() && ds.filters().is_empty() {
            // Closed first: libhdf5 shares one chunk cache between opens of a dataset.
            drop(ds);
            match reopen_without_chunk_cache(file, name) {
                Some(ds) => ds,
                None => file.dataset(name).map_err(|e| {
                    classify_message(
                        path,
                        &crate::error::flatten(&e),
                        &format!("cannot open dataset {name}"),
                    )
                })?,
            }
        } else {
            ds
        };
        let plan = ChunkPlan::for_dataset(&ds, storage);
        Ok(Self {
            name: name.to_string(),
            ds,
            storage,
            len: shape[0] as u64,
            plan,
            cache: ChunkCache::default(),
        })
    }

    /// Reads `range` through an HDF5 hyperslab into `recycled`'s allocation when it has the
    /// stored type (streaming reads then touch no fresh pages), else into a new buffer.
    pub(crate) fn read_hyperslab_into(
        &self,
        path: &Path,
        range: Range<u64>,
        recycled: Option<ColumnData>,
    ) -> Result<ColumnData, EventsError> {
        if self.storage == StorageType::Bool {
            return self.read_hyperslab(path, range);
        }
        let n = (range.end - range.start) as usize;
        let mut data = ColumnData::reuse(self.storage, n, recycled);
        if n == 0 {
            return Ok(data);
        }
        let fail = |e: hdf5::Error| {
            classify_message(
                path,
                &crate::error::flatten(&e),
                &format!("cannot read {}[{}..{}]", self.name, range.start, range.end),
            )
        };
        let mem_type = match self.storage {
            StorageType::U8 => hdf5::Datatype::from_type::<u8>(),
            StorageType::U16 => hdf5::Datatype::from_type::<u16>(),
            StorageType::U32 => hdf5::Datatype::from_type::<u32>(),
            StorageType::U64 => hdf5::Datatype::from_type::<u64>(),
            StorageType::I8 => hdf5::Datatype::from_type::<i8>(),
            StorageType::I16 => hdf5::Datatype::from_type::<i16>(),
            StorageType::I32 => hdf5::Datatype::from_type::<i32>(),
            StorageType::I64 => hdf5::Datatype::from_type::<i64>(),
            StorageType::F32 => hdf5::Datatype::from_type::<f32>(),
            StorageType::F64 => hdf5::Datatype::from_type::<f64>(),
            StorageType::Bool => unreachable!("handled above"),
        }
        .map_err(fail)?;
        let file_space = self
            .ds
            .space()
            .and_then(|s| s.select(range.start as usize..range.end as usize))
            .map_err(fail)?;
        let mem_space = hdf5::Dataspace::try_new(n).map_err(fail)?;
        let buf = data.as_bytes_mut();
        debug_assert_eq!(buf.len(), n * self.storage.size());
        hdf5::sync::sync(|| {
            // SAFETY: `buf` holds exactly `n` elements of the memory type (checked above:
            // the buffer was sized for `n` values of the stored type, whose size equals the
            // memory type's), and both dataspaces select `n` elements.
            hdf5::h5check(unsafe {
                hdf5_sys::h5d::H5Dread(
                    self.ds.id(),
                    mem_type.id(),
                    mem_space.id(),
                    file_space.id(),
                    hdf5_sys::h5p::H5P_DEFAULT,
                    buf.as_mut_ptr().cast(),
                )
            })
        })
        .map_err(fail)?;
        Ok(data)
    }

    /// Reads `range` through an HDF5 hyperslab (libhdf5 decompresses, under its lock).
    pub(crate) fn read_hyperslab(
        &self,
        path: &Path,
        range: Range<u64>,
    ) -> Result<ColumnData, EventsError> {
        let r = range.start as usize..range.end as usize;
        let fail = |e: hdf5::Error| {
            classify_message(
                path,
                &crate::error::flatten(&e),
                &format!("cannot read {}[{}..{}]", self.name, range.start, range.end),
            )
        };
        let ds = &self.ds;
        Ok(match self.storage {
            StorageType::U8 => ColumnData::U8(
                ds.read_slice_1d(r)
                    .map_err(fail)?
                    .into_raw_vec_and_offset()
                    .0,
            ),
            StorageType::U16 => ColumnData::U16(
                ds.read_slice_1d(r)
                    .map_err(fail)?
                    .into_raw_vec_and_offset()
                    .0,
            ),
            StorageType::U32 => ColumnData::U32(
                ds.read_slice_1d(r)
                    .map_err(fail)?
                    .into_raw_vec_and_offset()
                    .0,
            ),
            StorageType::U64 => ColumnData::U64(
                ds.read_slice_1d(r)
                    .map_err(fail)?
                    .into_raw_vec_and_offset()
                    .0,
            ),
            StorageType::I8 => ColumnData::I8(
                ds.read_slice_1d(r)
                    .map_err(fail)?
                    .into_raw_vec_and_offset()
                    .0,
            ),
            StorageType::I16 => ColumnData::I16(
                ds.read_slice_1d(r)
                    .map_err(fail)?
                    .into_raw_vec_and_offset()
                    .0,
            ),
            StorageType::I32 => ColumnData::I32(
                ds.read_slice_1d(r)
                    .map_err(fail)?
                    .into_raw_vec_and_offset()
                    .0,
            ),
            StorageType::I64 => ColumnData::I64(
                ds.read_slice_1d(r)
                    .map_err(fail)?
                    .into_raw_vec_and_offset()
                    .0,
            ),
            StorageType::F32 => ColumnData::F32(
                ds.read_slice_1d(r)
                    .map_err(fail)?
                    .into_raw_vec_and_offset()
                    .0,
            ),
            StorageType::F64 => ColumnData::F64(
                ds.read_slice_1d(r)
                    .map_err(fail)?
                    .into_raw_vec_and_offset()
                    .0,
            ),
            StorageType::Bool => {
                let v: Vec<bool> = ds
                    .read_slice_1d(r)
                    .map_err(fail)?
                    .into_raw_vec_and_offset()
                    .0;
                ColumnData::Bool(v.into_iter().map(u8::from).collect())
            }
        })
    }
}

/// Opens dataset `name` again with libhdf5's chunk cache off (`None` if that fails).
///
/// Why, for unfiltered chunked datasets: with the default 1 MiB cache, every chunk smaller
/// than the cache (the standard file's x, y and p chunks) is read into the cache and then
/// copied out; without it libhdf5 reads straight into the caller's buffer. Measured on the
/// 50-million-event benchmark file: 0.018 s of copying saved per pass. There is nothing to
/// decompress, so nothing the cache would save.
fn reopen_without_chunk_cache(file: &hdf5::File, name: &str) -> Option<hdf5::Dataset> {
    let dapl = hdf5::plist::DatasetAccessBuilder::new()
        .chunk_cache(521, 0, 1.0)
        .finish()
        .ok()?;
    let c_name = std::ffi::CString::new(name).ok()?;
    hdf5::sync::sync(|| {
        // SAFETY: valid file and property-list ids, a NUL-terminated name; the returned id
        // (checked) is a new dataset id whose ownership `from_id` takes.
        let id = unsafe { hdf5_sys::h5d::H5Dopen2(file.id(), c_name.as_ptr(), dapl.id()) };
        if id < 0 {
            return None;
        }
        unsafe { hdf5::from_id::<hdf5::Dataset>(id) }.ok()
    })
}

/// Whether `name` (an absolute path such as `/events/t`) exists, checking each component so
/// a missing group does not raise an HDF5 error.
pub(crate) fn link_exists(file: &hdf5::File, name: &str) -> bool {
    let mut prefix = String::new();
    for part in name.split('/').filter(|s| !s.is_empty()) {
        prefix.push('/');
        prefix.push_str(part);
        if !file.link_exists(&prefix) {
            return false;
        }
    }
    !prefix.is_empty()
}
