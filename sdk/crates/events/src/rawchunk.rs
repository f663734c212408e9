//! Reading columns by decoding raw HDF5 chunks in parallel.
//!
//! Why: every libhdf5 call runs under hdf5-metno's global lock, so an ordinary hyperslab
//! read decompresses one chunk at a time on one core, however many cores the machine has.
//! Here only the cheap part happens under the lock (looking up a chunk and copying its
//! compressed bytes with `H5Dread_chunk`); undoing deflate/LZF and shuffle runs on the rayon
//! pool, all columns and chunks of a read at once.
//!
//! Only pipelines this module decodes exactly like libhdf5 are taken: no filter, shuffle,
//! deflate, LZF, shuffle + deflate, shuffle + LZF, on 1-D chunked little-endian datasets.
//! Anything else (and any chunk that was never written) goes through the hyperslab path.
//! Per-chunk filter masks (filters skipped for a chunk, as optional LZF does when a chunk
//! does not compress) are honoured.

use crate::codec;
use crate::column::{Column, ColumnData, StorageType};
use crate::error::EventsError;
use hdf5::filters::Filter;
use std::ops::Range;
use std::path::Path;
use std::sync::{Arc, Mutex, MutexGuard};

/// Locks `m`, ignoring poisoning (a panicking decoder cannot leave these values invalid).
fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

/// One decoding step, in the order libhdf5 applied it when writing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Codec {
    Shuffle,
    Deflate,
    Lzf,
}

/// How to decode the raw chunks of one dataset.
#[derive(Debug, Clone)]
pub(crate) struct ChunkPlan {
    /// Elements per chunk.
    pub(crate) chunk_len: u64,
    /// Bytes per element.
    pub(crate) elem_size: usize,
    /// The filter pipeline, write order.
    pub(crate) codecs: Vec<Codec>,
}

impl ChunkPlan {
    /// A plan for `ds`, or `None` if its storage needs libhdf5 to decode.
    pub(crate) fn for_dataset(ds: &hdf5::Dataset, storage: StorageType) -> Option<Self> {
        if cfg!(target_endian = "big") || !ds.is_chunked() {
            return None;
        }
        let chunk = ds.chunk()?;
        if chunk.len() != 1 || chunk[0] == 0 {
            return None;
        }
        let dtype = ds.dtype().ok()?;
        if dtype.size() != storage.size() {
            return None;
        }
        if storage.size() > 1 && dtype.byte_order() != hdf5::datatype::ByteOrder::LittleEndian {
            return None;
        }
        let codecs: Vec<Codec> = ds
            .filters()
            .iter()
            .map(|f| match f {
                Filter::Shuffle => Some(Codec::Shuffle),
                Filter::Deflate(_) => Some(Codec::Deflate),
                Filter::LZF => Some(Codec::Lzf),
                _ => None,
            })
            .collect::<Option<Vec<_>>>()?;
        let supported = matches!(
            codecs.as_slice(),
            [] | [Codec::Shuffle]
                | [Codec::Deflate]
                | [Codec::Lzf]
                | [Codec::Shuffle, Codec::Deflate]
                | [Codec::Shuffle, Codec::Lzf]
        );
        // Without a compressor there is nothing to parallelize: libhdf5 copying straight
        // into the output is faster than copying chunks out and back.
        let compressed = codecs
            .iter()
            .any(|c| matches!(c, Codec::Deflate | Codec::Lzf));
        (supported && compressed).then(|| Self {
            chunk_len: chunk[0] as u64,
            elem_size: storage.size(),
            codecs,
        })
    }

    pub(crate) fn chunk_bytes(&self) -> usize {
        self.chunk_len as usize * self.elem_size
    }
}

/// The last decoded chunk of a column that a read used only in part (the next sequential
/// read starts inside it).
#[derive(Debug, Default)]
pub(crate) struct ChunkCache {
    entry: Option<(u64, Arc<Vec<u8>>)>,
}

struct RawChunk {
    bytes: Vec<u8>,
    /// Bit i set: filter i of the pipeline was skipped for this chunk.
    mask: u32,
    /// Byte address in the file, for messages.
    addr: u64,
}

/// A decoded chunk to keep in a column's cache: (column, chunk index, bytes).
type Kept = (usize, u64, Arc<Vec<u8>>);

enum Source {
    Raw(RawChunk),
    Cached(Arc<Vec<u8>>),
}

struct Task<'a> {
    column: usize,
    name: &'a str,
    plan: &'a ChunkPlan,
    chunk: u64,
    source: Source,
    dest: &'a mut [u8],
    /// Byte offset inside the decoded chunk where `dest` starts.
    skip: usize,
    /// Keep the decoded chunk for the next read.
    keep: bool,
}

/// Where the chunk starting at element `offset` is stored: (byte address, stored size,
/// filter mask), or `None` if it was never written. A lookup by coordinate walks the chunk
/// index's tree, not every chunk before it as a lookup by chunk number does, so placing
/// all of a dataset's chunks stays linear in their number.
pub(crate) fn stored_chunk(
    ds: &hdf5::Dataset,
    offset: u64,
) -> hdf5::Result<Option<(u64, u64, u32)>> {
    use hdf5_sys::h5::{haddr_t, hsize_t, HADDR_UNDEF};
    hdf5::sync::sync(|| unsafe {
        let off: [hsize_t; 1] = [offset as hsize_t];
        let mut mask: u32 = 0;
        let mut addr: haddr_t = 0;
        let mut size: hsize_t = 0;
        hdf5::h5check(hdf5_sys::h5d::H5Dget_chunk_info_by_coord(
            ds.id(),
            off.as_ptr(),
            &mut mask,
            &mut addr,
            &mut size,
        ))?;
        Ok((addr != HADDR_UNDEF && size != 0).then_some((addr as u64, size as u64, mask)))
    })
}

/// Copies the compressed bytes of the chunk starting at element `offset`, or `None` if the
/// chunk was never written (HDF5 would return the fill value).
fn read_raw(ds: &hdf5::Dataset, offset: u64) -> hdf5::Result<Option<RawChunk>> {
    use hdf5_sys::h5::hsize_t;
    let Some((addr, size, _)) = stored_chunk(ds, offset)? else {
        return Ok(None);
    };
    hdf5::sync::sync(|| unsafe {
        let off: [hsize_t; 1] = [offset as hsize_t];
        let mut bytes = vec![0u8; size as usize];
        let mut filters: u32 = 0;
        hdf5::h5check(hdf5_sys::h5d::H5Dread_chunk(
            ds.id(),
            hdf5_sys::h5p::H5P_DEFAULT,
            off.as_ptr(),
            &mut filters,
            bytes.as_mut_ptr().cast(),
        ))?;
        Ok(Some(RawChunk {
            bytes,
            mask: filters,
            addr,
        }))
    })
}

/// Undoes the pipeline of `plan` on one raw chunk, writing exactly `out.len()` bytes.
fn decode_chunk(plan: &ChunkPlan, raw: &RawChunk, out: &mut [u8]) -> Result<(), String> {
    decode_stored(plan, &raw.bytes, raw.mask, out)
}

/// Undoes the pipeline of `plan` on one chunk's stored bytes, whose filter mask (bit i
/// set: filter i was skipped) is `mask`, writing exactly `out.len()` bytes.
pub(crate) fn decode_stored(
    plan: &ChunkPlan,
    stored: &[u8],
    mask: u32,
    out: &mut [u8],
) -> Result<(), String> {
    let active: Vec<Codec> = plan
        .codecs
        .iter()
        .enumerate()
        .filter(|(i, _)| mask & (1u32 << i) == 0)
        .map(|(_, c)| *c)
        .rev()
        .collect();
    if active.is_empty() {
        if stored.len() != out.len() {
            return Err(format!(
                "stored {} bytes, expected {}",
                stored.len(),
                out.len()
            ));
        }
        out.copy_from_slice(stored);
        return Ok(());
    }
    let apply = |codec: Codec, src: &[u8], dst: &mut [u8]| -> Result<(), String> {
        match codec {
            Codec::Deflate => codec::inflate(src, dst),
            Codec::Lzf => codec::lzf_decompress(src, dst),
            Codec::Shuffle => {
                if src.len() != dst.len() {
                    return Err(format!(
                        "shuffled data has {} bytes, expected {}",
                        src.len(),
                        dst.len()
                    ));
                }
                codec::unshuffle(src, dst, plan.elem_size);
                Ok(())
            }
        }
    };
    match active.as_slice() {
        [only] => apply(*only, stored, out),
        [first, second] => SCRATCH.with(|cell| {
            let mut scratch = cell.borrow_mut();
            // Not zeroed: both decoders fail unless they write every byte of their output,
            // so nothing left from an earlier chunk can reach `out`.
            if scratch.len() < out.len() {
                scratch.resize(out.len(), 0);
            }
            let scratch = &mut scratch[..out.len()];
            apply(*first, stored, scratch)?;
            apply(*second, scratch, out)
        }),
        _ => Err("unsupported filter pipeline".to_string()),
    }
}

thread_local! {
    static SCRATCH: std::cell::RefCell<Vec<u8>> = const { std::cell::RefCell::new(Vec::new()) };
}

fn run_task(path: &Path, task: Task<'_>) -> Result<Option<Kept>, EventsError> {
    let chunk_bytes = task.plan.chunk_bytes();
    match task.source {
        Source::Cached(buf) => {
            task.dest
                .copy_from_slice(&buf[task.skip..task.skip + task.dest.len()]);
            Ok(None)
        }
        Source::Raw(raw) => {
            let corrupt = |problem: String| EventsError::CorruptChunk {
                path: path.to_path_buf(),
                dataset: task.name.to_string(),
                chunk: task.chunk,
                offset: raw.addr,
                problem,
            };
            if task.skip == 0 && task.dest.len() == chunk_bytes && !task.keep {
                decode_chunk(task.plan, &raw, task.dest).map_err(corrupt)?;
                return Ok(None);
            }
            let mut whole = vec![0u8; chunk_bytes];
            decode_chunk(task.plan, &raw, &mut whole).map_err(corrupt)?;
            task.dest
                .copy_from_slice(&whole[task.skip..task.skip + task.dest.len()]);
            Ok(task
                .keep
                .then(|| (task.column, task.chunk, Arc::new(whole))))
        }
    }
}

/// Reads `range` of every column, decoding raw chunks in parallel where a column has a
/// plan and reading a hyperslab otherwise.
///
/// `recycled` may hold one buffer per column whose allocation is reused when its type
/// matches (streaming readers pass the previous chunk's columns).
pub(crate) fn read_columns(
    path: &Path,
    cols: &mut [&mut Column],
    range: Range<u64>,
    recycled: Vec<ColumnData>,
) -> Result<Vec<ColumnData>, EventsError> {
    let mut recycled = recycled.into_iter();
    let n = (range.end - range.start) as usize;
    if n == 0 {
        return Ok(cols
            .iter()
            .map(|c| ColumnData::zeroed(c.storage, 0))
            .collect());
    }
    let mut datas: Vec<ColumnData> = Vec::with_capacity(cols.len());
    let mut fast: Vec<bool> = Vec::with_capacity(cols.len());
    for col in cols.iter() {
        let old = recycled.next();
        if col.plan.is_some() {
            datas.push(ColumnData::reuse(col.storage, n, old));
            fast.push(true);
        } else {
            datas.push(col.read_hyperslab_into(path, range.clone(), old)?);
            fast.push(false);
        }
    }
    // Plan every (column, chunk) piece and its destination slice.
    struct Piece<'a> {
        column: usize,
        chunk: u64,
        dest: &'a mut [u8],
        skip: usize,
        keep: bool,
        cached: Option<Arc<Vec<u8>>>,
    }
    let mut pieces: Vec<Piece<'_>> = Vec::new();
    for (ci, data) in datas.iter_mut().enumerate() {
        if !fast[ci] {
            continue;
        }
        let col: &Column = cols[ci];
        let Some(plan) = col.plan.as_ref() else {
            continue;
        };
        let es = plan.elem_size;
        let l = plan.chunk_len;
        let first = range.start / l;
        let last = (range.end - 1) / l;
        let mut rest: &mut [u8] = data.as_bytes_mut();
        for c in first..=last {
            let c_start = c * l;
            let lo = range.start.max(c_start);
            let hi = range.end.min(c_start + l);
            let (dest, tail) = rest.split_at_mut((hi - lo) as usize * es);
            rest = tail;
            let full = lo == c_start && hi == c_start + l;
            let cached = match &col.cache.entry {
                Some((cached, buf)) if *cached == c => Some(Arc::clone(buf)),
                _ => None,
            };
            pieces.push(Piece {
                column: ci,
                chunk: c,
                dest,
                skip: (lo - c_start) as usize * es,
                keep: !full && c == last,
                cached,
            });
        }
    }
    // Copy compressed chunks out of libhdf5 (under its lock, sequential, cheap) while the
    // rest of the pool decodes the chunks already copied (no lock).
    let failure: Mutex<Option<EventsError>> = Mutex::new(None);
    let kept: Mutex<Vec<Kept>> = Mutex::new(Vec::new());
    let mut fallback: Vec<usize> = Vec::new();
    // Without compressed pieces (plain files) the pool is not entered at all: waking its
    // threads for nothing cost as much CPU as the read itself on small requests.
    if !pieces.is_empty() {
        let cols_ro: &[&mut Column] = cols;
        let (failure, kept) = (&failure, &kept);
        rayon::scope(|s| {
            for piece in pieces {
                let ci = piece.column;
                if fallback.contains(&ci) {
                    continue;
                }
                let col: &Column = cols_ro[ci];
                let Some(plan) = col.plan.as_ref() else {
                    continue;
                };
                let source = match piece.cached {
                    Some(buf) => Source::Cached(buf),
                    None => match read_raw(&col.ds, piece.chunk * plan.chunk_len) {
                        Ok(Some(raw)) => Source::Raw(raw),
                        Ok(None) => {
                            // Never-written chunk: libhdf5 supplies the fill value.
                            fallback.push(ci);
                            continue;
                        }
                        Err(e) => {
                            let err = crate::open::classify_message(
                                path,
                                &crate::error::flatten(&e),
                                &format!("cannot read chunk {} of {}", piece.chunk, col.name),
                            );
                            lock(failure).get_or_insert(err);
                            break;
                        }
                    },
                };
                let task = Task {
                    column: ci,
                    name: &col.name,
                    plan,
                    chunk: piece.chunk,
                    source,
                    dest: piece.dest,
                    skip: piece.skip,
                    keep: piece.keep,
                };
                s.spawn(move |_| match run_task(path, task) {
                    Ok(Some(k)) => lock(kept).push(k),
                    Ok(None) => {}
                    Err(e) => {
                        lock(failure).get_or_insert(e);
                    }
                });
            }
        });
    }
    if let Some(e) = failure.into_inner().unwrap_or_else(|p| p.into_inner()) {
        return Err(e);
    }
    for (ci, chunk, buf) in kept.into_inner().unwrap_or_else(|p| p.into_inner()) {
        cols[ci].cache.entry = Some((chunk, buf));
    }
    for ci in fallback {
        datas[ci] = cols[ci].read_hyperslab(path, range.clone())?;
    }
    Ok(datas)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Writes `data` as dataset `name` with the given filters through libhdf5.
    fn dataset_with(file: &hdf5::File, name: &str, data: &[u64], chunk: usize, filters: &str) {
        let b = file.new_dataset_builder().chunk(chunk);
        let b = match filters {
            "lzf" => b.lzf(),
            "shuffle+lzf" => b.shuffle().lzf(),
            "deflate" => b.deflate(6),
            "shuffle+deflate" => b.shuffle().deflate(6),
            "shuffle" => b.shuffle(),
            "fletcher32" => b.fletcher32(),
            _ => b,
        };
        b.with_data(data).create(name).unwrap();
    }

    #[test]
    fn raw_chunk_decoding_equals_libhdf5_for_every_supported_pipeline() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("pipes.h5");
        let file = hdf5::File::create(&path).unwrap();
        // Compressible but not trivial: slowly growing timestamps with noise.
        let data: Vec<u64> = (0..10_007u64)
            .map(|i| 1_600_000_000_000 + i * 37 + (i * i) % 11)
            .collect();
        let pipelines = [
            "none",
            "lzf",
            "shuffle+lzf",
            "deflate",
            "shuffle+deflate",
            "shuffle",
            "fletcher32",
        ];
        for name in pipelines {
            dataset_with(&file, name, &data, 1000, name);
        }
        drop(file);
        let file = hdf5::File::open(&path).unwrap();
        for name in pipelines {
            let mut col = Column::open(&file, &path, &format!("/{name}"), "t").unwrap();
            let compressed = name.contains("lzf") || name.contains("deflate");
            assert_eq!(col.plan.is_some(), compressed, "plan for {name}");
            for range in [
                0..10_007u64,
                0..1,
                999..1001,
                10_000..10_007,
                2500..7300,
                5..5,
            ] {
                let fast = read_columns(&path, &mut [&mut col], range.clone(), Vec::new())
                    .unwrap()
                    .pop()
                    .unwrap();
                let slow = col.read_hyperslab(&path, range.clone()).unwrap();
                assert_eq!(fast, slow, "{name} {range:?}");
                let expect = &data[range.start as usize..range.end as usize];
                assert_eq!(fast, ColumnData::U64(expect.to_vec()), "{name} {range:?}");
            }
        }
    }

    #[test]
    fn corrupt_chunk_is_reported_with_its_offset() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("corrupt.h5");
        let file = hdf5::File::create(&path).unwrap();
        let data: Vec<u64> = (0..4000u64).map(|i| i * 3).collect();
        dataset_with(&file, "t", &data, 1000, "shuffle+deflate");
        drop(file);
        let file = hdf5::File::open(&path).unwrap();
        let ds = file.dataset("t").unwrap();
        let info = ds.chunk_info(2).unwrap();
        drop(ds);
        drop(file);
        let mut bytes = std::fs::read(&path).unwrap();
        for b in &mut bytes[info.addr as usize + 2..(info.addr + info.size) as usize] {
            *b ^= 0x5a;
        }
        std::fs::write(&path, &bytes).unwrap();
        let file = hdf5::File::open(&path).unwrap();
        let mut col = Column::open(&file, &path, "/t", "t").unwrap();
        let e = read_columns(&path, &mut [&mut col], 0..4000, Vec::new()).unwrap_err();
        let msg = e.to_string();
        assert!(
            matches!(e, EventsError::CorruptChunk { chunk: 2, .. }),
            "{msg}"
        );
        assert!(
            msg.contains(&format!("file byte offset {}", info.addr)),
            "{msg}"
        );
        // The intact chunks still read.
        let ok = read_columns(&path, &mut [&mut col], 0..2000, Vec::new())
            .unwrap()
            .pop()
            .unwrap();
        assert_eq!(ok, ColumnData::U64(data[..2000].to_vec()));
    }
}
