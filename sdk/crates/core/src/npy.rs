//! `.npy` reading and writing (NumPy format versions 1.0 to 3.0, C order, little endian).
//!
//! Matrices, ground truth and exported frame stacks are `.npy` so that Python tools read
//! them directly. Reading refuses what it cannot represent (Fortran order, big endian,
//! object arrays) with a message naming the file, instead of silently reinterpreting.

use std::io::Read;
use std::path::{Path, PathBuf};

use crate::atomic::{self, AtomicWriteError};

/// Errors while reading or writing `.npy` files.
#[derive(Debug, thiserror::Error)]
pub enum NpyError {
    /// The file could not be opened or read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The file is not a valid `.npy` file.
    #[error("{path} is not a valid .npy file: {reason}")]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// The array's element type is not the one asked for.
    #[error("{path} holds dtype {found}, expected {expected}")]
    Dtype {
        /// The file.
        path: PathBuf,
        /// The dtype descriptor in the file.
        found: String,
        /// The dtype asked for.
        expected: &'static str,
    },
    /// Writing failed.
    #[error(transparent)]
    Write(#[from] AtomicWriteError),
}

/// An element type that can be stored in `.npy`.
pub trait NpyElement: Copy + Default + Send + Sync + 'static {
    /// The little-endian dtype descriptor, e.g. `<f4`.
    const DESCR: &'static str;
    /// Size in bytes.
    const SIZE: usize;
    /// Decodes one element from `SIZE` little-endian bytes.
    fn from_le(bytes: &[u8]) -> Self;
    /// Appends the little-endian bytes of `self`.
    fn write_le(self, out: &mut Vec<u8>);
}

macro_rules! npy_num {
    ($t:ty, $descr:expr) => {
        impl NpyElement for $t {
            const DESCR: &'static str = $descr;
            const SIZE: usize = std::mem::size_of::<$t>();
            fn from_le(bytes: &[u8]) -> Self {
                let mut a = [0u8; std::mem::size_of::<$t>()];
                a.copy_from_slice(&bytes[..Self::SIZE]);
                <$t>::from_le_bytes(a)
            }
            fn write_le(self, out: &mut Vec<u8>) {
                out.extend_from_slice(&self.to_le_bytes());
            }
        }
    };
}
npy_num!(f32, "<f4");
npy_num!(f64, "<f8");
npy_num!(i64, "<i8");
npy_num!(i32, "<i4");
npy_num!(u32, "<u4");
npy_num!(u16, "<u2");
npy_num!(u8, "|u1");
npy_num!(u64, "<u8");

impl NpyElement for bool {
    const DESCR: &'static str = "|b1";
    const SIZE: usize = 1;
    fn from_le(bytes: &[u8]) -> Self {
        bytes[0] != 0
    }
    fn write_le(self, out: &mut Vec<u8>) {
        out.push(self as u8);
    }
}

/// An n-dimensional array in C order.
#[derive(Debug, Clone, PartialEq)]
pub struct NpyArray<T> {
    /// Dimensions, outermost first.
    pub shape: Vec<usize>,
    /// Elements in C (row-major) order.
    pub data: Vec<T>,
}

/// Parsed header of a `.npy` file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NpyHeader {
    /// dtype descriptor as written, e.g. `<f4`.
    pub descr: String,
    /// Whether the data is in Fortran order.
    pub fortran_order: bool,
    /// Dimensions.
    pub shape: Vec<usize>,
}

fn format_err(path: &Path, reason: impl Into<String>) -> NpyError {
    NpyError::Format {
        path: path.to_path_buf(),
        reason: reason.into(),
    }
}

/// Encodes a header dictionary with padding to a multiple of 64 bytes.
fn encode_header(descr: &str, shape: &[usize]) -> Vec<u8> {
    let shape_str = match shape.len() {
        0 => "()".to_string(),
        1 => format!("({},)", shape[0]),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    let dict = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape_str}, }}");
    // Version 1.0 if the header fits in u16, else 2.0.
    let (version, len_bytes) = if dict.len() + 1 + 10 < 65_000 {
        (1u8, 2usize)
    } else {
        (2u8, 4usize)
    };
    let preamble = 6 + 2 + len_bytes;
    let total = (preamble + dict.len() + 1).div_ceil(64) * 64;
    let pad = total - preamble - dict.len() - 1;
    let hlen = dict.len() + pad + 1;
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"\x93NUMPY");
    out.push(version);
    out.push(0);
    if len_bytes == 2 {
        out.extend_from_slice(&(hlen as u16).to_le_bytes());
    } else {
        out.extend_from_slice(&(hlen as u32).to_le_bytes());
    }
    out.extend_from_slice(dict.as_bytes());
    out.extend(std::iter::repeat_n(b' ', pad));
    out.push(b'\n');
    out
}

/// Parses the header dictionary of a `.npy` file.
fn parse_header_dict(path: &Path, dict: &str) -> Result<NpyHeader, NpyError> {
    let value_of = |key: &str| -> Result<&str, NpyError> {
        let pat = format!("'{key}':");
        let start = dict
            .find(&pat)
            .ok_or_else(|| format_err(path, format!("header has no '{key}' entry")))?
            + pat.len();
        Ok(dict[start..].trim_start())
    };
    let descr_rest = value_of("descr")?;
    let descr = descr_rest
        .strip_prefix('\'')
        .and_then(|r| r.split('\'').next())
        .ok_or_else(|| {
            format_err(
                path,
                "descr is not a simple dtype string (structured arrays are not supported)",
            )
        })?
        .to_string();
    let fortran_order = value_of("fortran_order")?.starts_with("True");
    let shape_rest = value_of("shape")?;
    let inner = shape_rest
        .strip_prefix('(')
        .and_then(|r| r.split(')').next())
        .ok_or_else(|| format_err(path, "shape is not a tuple"))?;
    let mut shape = Vec::new();
    for part in inner.split(',') {
        let part = part.trim();
        if part.is_empty() {
            continue;
        }
        let d = part
            .trim_end_matches('L')
            .parse::<usize>()
            .map_err(|_| format_err(path, format!("shape entry {part:?} is not a number")))?;
        shape.push(d);
    }
    Ok(NpyHeader {
        descr,
        fortran_order,
        shape,
    })
}

/// Reads the header of `reader`, leaving it positioned at the first data byte.
pub fn read_header(path: &Path, reader: &mut impl Read) -> Result<NpyHeader, NpyError> {
    let io = |e| NpyError::Io {
        path: path.to_path_buf(),
        source: e,
    };
    let mut magic = [0u8; 8];
    reader
        .read_exact(&mut magic)
        .map_err(|_| format_err(path, "file is shorter than the .npy magic"))?;
    if &magic[..6] != b"\x93NUMPY" {
        return Err(format_err(path, "missing \\x93NUMPY magic"));
    }
    let hlen = match magic[6] {
        1 => {
            let mut b = [0u8; 2];
            reader.read_exact(&mut b).map_err(io)?;
            u16::from_le_bytes(b) as usize
        }
        2 | 3 => {
            let mut b = [0u8; 4];
            reader.read_exact(&mut b).map_err(io)?;
            u32::from_le_bytes(b) as usize
        }
        v => return Err(format_err(path, format!("unsupported format version {v}"))),
    };
    if hlen > 1 << 24 {
        return Err(format_err(
            path,
            format!("header length {hlen} is implausible"),
        ));
    }
    let mut dict = vec![0u8; hlen];
    reader
        .read_exact(&mut dict)
        .map_err(|_| format_err(path, "header is truncated"))?;
    let dict = String::from_utf8(dict).map_err(|_| format_err(path, "header is not text"))?;
    parse_header_dict(path, &dict)
}

/// Reads a whole `.npy` file whose dtype is `T`.
pub fn read<T: NpyElement>(path: impl AsRef<Path>) -> Result<NpyArray<T>, NpyError> {
    let path = path.as_ref();
    let file = std::fs::File::open(path).map_err(|e| NpyError::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    let mut reader = std::io::BufReader::new(file);
    let header = read_header(path, &mut reader)?;
    if header.fortran_order {
        return Err(format_err(
            path,
            "Fortran-order arrays are not supported; save with np.ascontiguousarray",
        ));
    }
    let descr_ok = header.descr == T::DESCR
        || (T::SIZE == 1 && header.descr.trim_start_matches(['|', '<']) == &T::DESCR[1..]);
    if !descr_ok {
        return Err(NpyError::Dtype {
            path: path.to_path_buf(),
            found: header.descr,
            expected: T::DESCR,
        });
    }
    let n: usize = header
        .shape
        .iter()
        .try_fold(1usize, |acc, d| acc.checked_mul(*d))
        .ok_or_else(|| format_err(path, "shape overflows"))?;
    let nbytes = n
        .checked_mul(T::SIZE)
        .ok_or_else(|| format_err(path, "size overflows"))?;
    let mut bytes = Vec::new();
    reader.read_to_end(&mut bytes).map_err(|e| NpyError::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    if bytes.len() < nbytes {
        return Err(format_err(
            path,
            format!(
                "data is truncated: shape {:?} needs {nbytes} bytes, found {}",
                header.shape,
                bytes.len()
            ),
        ));
    }
    let data = bytes[..nbytes]
        .chunks_exact(T::SIZE)
        .map(T::from_le)
        .collect();
    Ok(NpyArray {
        shape: header.shape,
        data,
    })
}

/// Encodes an array as `.npy` bytes.
pub fn encode<T: NpyElement>(shape: &[usize], data: &[T]) -> Vec<u8> {
    let mut out = encode_header(T::DESCR, shape);
    out.reserve(data.len() * T::SIZE);
    for v in data {
        v.write_le(&mut out);
    }
    out
}

/// Writes `data` with `shape` to `path` atomically (temporary file and rename).
///
/// # Panics
/// Panics if the product of `shape` is not `data.len()` (a programming error).
pub fn write<T: NpyElement>(
    path: impl AsRef<Path>,
    shape: &[usize],
    data: &[T],
) -> Result<(), NpyError> {
    assert_eq!(
        shape.iter().product::<usize>(),
        data.len(),
        "npy shape does not match data length"
    );
    let path = path.as_ref();
    atomic::write_with(path, |w| {
        w.write_all(&encode_header(T::DESCR, shape))?;
        let mut buf = Vec::with_capacity(1 << 16);
        for chunk in data.chunks(1 << 14) {
            buf.clear();
            for v in chunk {
                v.write_le(&mut buf);
            }
            w.write_all(&buf)?;
        }
        Ok(())
    })?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_and_pads_to_64() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.npy");
        let data: Vec<f32> = (0..12).map(|i| i as f32 * 0.5).collect();
        write(&p, &[3, 4], &data).unwrap();
        let bytes = std::fs::read(&p).unwrap();
        assert_eq!((bytes.len() - 48) % 64, 0);
        let back = read::<f32>(&p).unwrap();
        assert_eq!(back.shape, vec![3, 4]);
        assert_eq!(back.data, data);
        assert!(matches!(read::<f64>(&p), Err(NpyError::Dtype { .. })));
        let b = dir.path().join("b.npy");
        write(&b, &[2], &[true, false]).unwrap();
        assert_eq!(read::<bool>(&b).unwrap().data, vec![true, false]);
    }

    #[test]
    fn rejects_truncated_and_garbage() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("t.npy");
        let mut bytes = encode::<f64>(&[10], &[1.0; 10]);
        bytes.truncate(bytes.len() - 8);
        std::fs::write(&p, &bytes).unwrap();
        let err = read::<f64>(&p).unwrap_err().to_string();
        assert!(err.contains("truncated"), "{err}");
        std::fs::write(&p, b"hello world").unwrap();
        assert!(read::<f64>(&p).unwrap_err().to_string().contains("magic"));
    }
}
