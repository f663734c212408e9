//! Reading and writing torch state dicts (`torch.save(model.state_dict(), path)`).
//!
//! The format (torch ≥ 1.6): a ZIP archive with one top folder `<archive>/` holding
//! `data.pkl` (the pickled `OrderedDict` of tensor views), `byteorder` (`little`),
//! `data/<key>` (one raw storage per tensor), and `version`. Tensors are materialised here
//! into contiguous row-major f32 arrays, honouring storage offsets and strides.
//!
//! Files we write use exactly that layout (pickle protocol 2, one storage per tensor,
//! 64-byte aligned records), so `torch.load` and upstream LENS read them unchanged.

use std::path::{Path, PathBuf};

use super::pickle::{self, PickleError, StorageDtype, TensorRef, Value};
use super::zip::{ZipArchive, ZipError, ZipWriter};

/// A dense tensor, row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct Tensor {
    /// Shape (empty for a scalar).
    pub shape: Vec<usize>,
    /// Elements, row-major; `data.len()` is the product of `shape`.
    pub data: Vec<f32>,
}

impl Tensor {
    /// A tensor of `shape` over `data` (lengths must agree).
    pub fn new(shape: Vec<usize>, data: Vec<f32>) -> Result<Self, String> {
        let n: usize = shape.iter().product();
        if n != data.len() {
            return Err(format!(
                "shape {shape:?} needs {n} elements, got {}",
                data.len()
            ));
        }
        Ok(Self { shape, data })
    }
}

/// An ordered state dict: tensor name → tensor, in file order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StateDict {
    /// The entries, in the order the file lists them.
    pub entries: Vec<(String, Tensor)>,
}

impl StateDict {
    /// The tensor called `name`.
    pub fn get(&self, name: &str) -> Option<&Tensor> {
        self.entries.iter().find(|(n, _)| n == name).map(|(_, t)| t)
    }
}

/// What is wrong with a weight file.
#[derive(Debug, thiserror::Error)]
pub enum WeightFault {
    /// The file could not be read.
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// The ZIP container is malformed.
    #[error("ZIP archive, {0}")]
    Zip(#[from] ZipError),
    /// The pickle inside is malformed or unsupported.
    #[error("{entry}, {source}")]
    Pickle {
        /// The pickle entry.
        entry: String,
        /// The defect.
        source: PickleError,
    },
    /// Anything else about the content.
    #[error("{0}")]
    Format(String),
}

/// A weight file that could not be read or written, naming the file.
#[derive(Debug, thiserror::Error)]
#[error("weight file {path}: {fault}")]
pub struct WeightFileError {
    /// The file.
    pub path: PathBuf,
    /// What is wrong.
    pub fault: WeightFault,
}

/// Reads the state dict in `path`.
pub fn read_state_dict(path: &Path) -> Result<StateDict, WeightFileError> {
    let wrap = |fault| WeightFileError {
        path: path.to_path_buf(),
        fault,
    };
    let bytes = std::fs::read(path).map_err(|e| wrap(WeightFault::Io(e)))?;
    parse_state_dict(&bytes).map_err(wrap)
}

/// Parses a state dict from the bytes of a `.pth` file.
pub fn parse_state_dict(bytes: &[u8]) -> Result<StateDict, WeightFault> {
    if !bytes.starts_with(b"PK\x03\x04") {
        if bytes.first() == Some(&0x80) {
            return Err(WeightFault::Format(
                "legacy (pre-1.6) torch serialisation is not supported: re-save it with a current torch.save"
                    .into(),
            ));
        }
        return Err(WeightFault::Format(
            "not a torch weight file (no ZIP signature at byte 0)".into(),
        ));
    }
    let zip = ZipArchive::parse(bytes)?;
    let pkl: Vec<_> = zip
        .entries()
        .iter()
        .filter(|e| e.name == "data.pkl" || e.name.ends_with("/data.pkl"))
        .collect();
    let pkl = match pkl.as_slice() {
        [one] => *one,
        [] => {
            return Err(WeightFault::Format(
                "no data.pkl record in the archive".into(),
            ))
        }
        many => {
            return Err(WeightFault::Format(format!(
                "{} data.pkl records in the archive (expected one)",
                many.len()
            )))
        }
    };
    let prefix = &pkl.name[..pkl.name.len() - "data.pkl".len()];
    let big_endian = match zip.find(&format!("{prefix}byteorder")) {
        None => false,
        Some(e) => match zip.data(e)? {
            b"little" => false,
            b"big" => true,
            other => {
                return Err(WeightFault::Format(format!(
                    "byteorder record says {:?}, expected \"little\" or \"big\"",
                    String::from_utf8_lossy(other)
                )))
            }
        },
    };
    let unpickled = pickle::unpickle(zip.data(pkl)?).map_err(|source| WeightFault::Pickle {
        entry: pkl.name.clone(),
        source,
    })?;
    let Some(items) = unpickled.dict_items(&unpickled.root) else {
        return Err(WeightFault::Format(
            "data.pkl does not hold a dict (expected a state dict)".into(),
        ));
    };
    let mut entries = Vec::new();
    for (k, v) in items {
        let Value::Str(name) = k else {
            return Err(WeightFault::Format(format!(
                "state dict key {k:?} is not a string"
            )));
        };
        // Non-tensor entries (none in LENS files) carry no weights: skip them.
        let Value::Tensor(t) = v else { continue };
        let tensor = materialise(&zip, prefix, name, t, big_endian)?;
        entries.push((name.clone(), tensor));
    }
    Ok(StateDict { entries })
}

fn materialise(
    zip: &ZipArchive<'_>,
    prefix: &str,
    name: &str,
    t: &TensorRef,
    big_endian: bool,
) -> Result<Tensor, WeightFault> {
    let fmt = |msg: String| WeightFault::Format(format!("tensor {name:?}: {msg}"));
    let record = format!("{prefix}data/{}", t.storage.key);
    let entry = zip
        .find(&record)
        .ok_or_else(|| fmt(format!("storage record {record:?} is missing")))?;
    let raw = zip.data(entry)?;
    let elem = t.storage.dtype.size();
    let numel = usize::try_from(t.storage.numel).map_err(|_| fmt("storage too large".into()))?;
    if numel.checked_mul(elem) != Some(raw.len()) {
        return Err(fmt(format!(
            "storage {record:?} has {} bytes, but {numel} elements of {elem} bytes were declared",
            raw.len()
        )));
    }
    let shape: Vec<usize> = t
        .size
        .iter()
        .map(|&d| usize::try_from(d).map_err(|_| fmt("dimension too large".into())))
        .collect::<Result<_, _>>()?;
    let count = shape
        .iter()
        .try_fold(1usize, |a, &d| a.checked_mul(d))
        .ok_or_else(|| fmt(format!("shape {shape:?} overflows")))?;
    let read = |i: usize| -> f32 {
        let b = &raw[i * elem..(i + 1) * elem];
        match (t.storage.dtype, big_endian) {
            (StorageDtype::F32, false) => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
            (StorageDtype::F32, true) => f32::from_be_bytes([b[0], b[1], b[2], b[3]]),
            (StorageDtype::F64, be) => {
                let mut a = [0u8; 8];
                a.copy_from_slice(b);
                (if be {
                    f64::from_be_bytes(a)
                } else {
                    f64::from_le_bytes(a)
                }) as f32
            }
            (StorageDtype::F16, be) => f16_to_f32(if be {
                u16::from_be_bytes([b[0], b[1]])
            } else {
                u16::from_le_bytes([b[0], b[1]])
            }),
        }
    };
    let mut data = Vec::with_capacity(count);
    if count > 0 {
        // The largest element index the view touches must lie inside the storage.
        let max_index = shape
            .iter()
            .zip(&t.stride)
            .try_fold(t.offset, |acc, (&d, &s)| {
                (d as u64 - 1)
                    .checked_mul(s)
                    .and_then(|x| x.checked_add(acc))
            });
        if max_index.is_none_or(|m| m >= t.storage.numel) {
            return Err(fmt(format!(
                "view (offset {}, shape {shape:?}, stride {:?}) reaches past its storage of {numel} elements",
                t.offset, t.stride
            )));
        }
        let mut idx = vec![0usize; shape.len()];
        for _ in 0..count {
            let at = t.offset as usize
                + idx
                    .iter()
                    .zip(&t.stride)
                    .map(|(&i, &s)| i * s as usize)
                    .sum::<usize>();
            data.push(read(at));
            for d in (0..shape.len()).rev() {
                idx[d] += 1;
                if idx[d] < shape[d] {
                    break;
                }
                idx[d] = 0;
            }
        }
    }
    Ok(Tensor { shape, data })
}

/// IEEE binary16 → f32.
fn f16_to_f32(h: u16) -> f32 {
    let sign = if h & 0x8000 != 0 { -1.0f32 } else { 1.0 };
    let exp = (h >> 10) & 0x1F;
    let frac = f32::from(h & 0x3FF);
    match exp {
        0 => sign * frac * 2f32.powi(-24),
        31 if frac == 0.0 => sign * f32::INFINITY,
        31 => f32::NAN,
        e => sign * (1.0 + frac / 1024.0) * 2f32.powi(i32::from(e) - 15),
    }
}

/// Encodes a state dict in torch's format under the top folder `archive` (torch uses the
/// file stem): float32 storages, one per tensor, keys `"0"`, `"1"`, ….
pub fn encode_state_dict(archive: &str, entries: &[(&str, &Tensor)]) -> Result<Vec<u8>, String> {
    let mut zip = ZipWriter::new();
    let shapes: Vec<(&str, &[usize])> = entries
        .iter()
        .map(|(n, t)| (*n, t.shape.as_slice()))
        .collect();
    zip.add(&format!("{archive}/data.pkl"), &pickle_state_dict(&shapes))?;
    zip.add(&format!("{archive}/byteorder"), b"little")?;
    for (i, (_, t)) in entries.iter().enumerate() {
        let bytes: Vec<u8> = t.data.iter().flat_map(|v| v.to_le_bytes()).collect();
        zip.add(&format!("{archive}/data/{i}"), &bytes)?;
    }
    zip.add(&format!("{archive}/version"), b"3\n")?;
    zip.finish()
}

/// Writes a state dict to `path` atomically (see [`encode_state_dict`]).
pub fn write_state_dict(path: &Path, entries: &[(&str, &Tensor)]) -> Result<(), WeightFileError> {
    let wrap = |fault| WeightFileError {
        path: path.to_path_buf(),
        fault,
    };
    let archive = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .filter(|s| !s.is_empty() && !s.contains('/'))
        .unwrap_or_else(|| "archive".into());
    let bytes = encode_state_dict(&archive, entries).map_err(|e| wrap(WeightFault::Format(e)))?;
    eventlab_core::atomic::write_bytes(path, &bytes).map_err(|e| wrap(WeightFault::Io(e.source)))
}

/// Pickle protocol 2 for `OrderedDict(name → _rebuild_tensor_v2(storage i, 0, shape,
/// contiguous stride, False, OrderedDict()))`, the way `torch.save` lays out a state dict.
fn pickle_state_dict(entries: &[(&str, &[usize])]) -> Vec<u8> {
    let mut p = vec![0x80, 0x02];
    let global = |p: &mut Vec<u8>, module: &str, name: &str| {
        p.push(b'c');
        p.extend_from_slice(module.as_bytes());
        p.push(b'\n');
        p.extend_from_slice(name.as_bytes());
        p.push(b'\n');
    };
    let string = |p: &mut Vec<u8>, s: &str| {
        p.push(b'X');
        p.extend_from_slice(&(s.len() as u32).to_le_bytes());
        p.extend_from_slice(s.as_bytes());
    };
    let int = |p: &mut Vec<u8>, v: usize| {
        if v < 0x100 {
            p.extend_from_slice(&[b'K', v as u8]);
        } else if v < 0x1_0000 {
            p.push(b'M');
            p.extend_from_slice(&(v as u16).to_le_bytes());
        } else if v < 0x8000_0000 {
            p.push(b'J');
            p.extend_from_slice(&(v as u32).to_le_bytes());
        } else {
            p.extend_from_slice(&[0x8a, 8]);
            p.extend_from_slice(&(v as u64).to_le_bytes());
        }
    };
    let tuple = |p: &mut Vec<u8>, vals: &[usize]| {
        p.push(b'(');
        for &v in vals {
            int(p, v);
        }
        p.push(b't');
    };
    global(&mut p, "collections", "OrderedDict");
    p.extend_from_slice(b")R(");
    for (i, (name, shape)) in entries.iter().enumerate() {
        string(&mut p, name);
        global(&mut p, "torch._utils", "_rebuild_tensor_v2");
        p.extend_from_slice(b"((");
        string(&mut p, "storage");
        global(&mut p, "torch", "FloatStorage");
        string(&mut p, &i.to_string());
        string(&mut p, "cpu");
        int(&mut p, shape.iter().product());
        p.extend_from_slice(b"tQ");
        int(&mut p, 0);
        tuple(&mut p, shape);
        let mut stride = vec![1usize; shape.len()];
        for d in (0..shape.len().saturating_sub(1)).rev() {
            stride[d] = stride[d + 1] * shape[d + 1];
        }
        tuple(&mut p, &stride);
        p.push(0x89);
        global(&mut p, "collections", "OrderedDict");
        p.extend_from_slice(b")RtR");
    }
    p.extend_from_slice(b"u.");
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_preserves_names_order_and_values() {
        let a = Tensor::new(vec![1, 3], vec![0.0, -1.5, 2.25]).unwrap();
        let b = Tensor::new(vec![2, 2], vec![1.0, 2.0, 3.0, f32::MIN_POSITIVE]).unwrap();
        let bytes = encode_state_dict("m", &[("x.thr", &a), ("x.w.weight", &b)]).unwrap();
        let sd = parse_state_dict(&bytes).unwrap();
        assert_eq!(
            sd.entries,
            vec![("x.thr".to_string(), a), ("x.w.weight".to_string(), b)]
        );
    }

    #[test]
    fn half_precision_decodes() {
        assert_eq!(f16_to_f32(0x3C00), 1.0);
        assert_eq!(f16_to_f32(0xC000), -2.0);
        assert_eq!(f16_to_f32(0x0001), 2f32.powi(-24));
    }

    #[test]
    fn legacy_and_foreign_files_are_named() {
        let e = parse_state_dict(b"\x80\x02}q\x00.").unwrap_err();
        assert!(e.to_string().contains("legacy"), "{e}");
        let e = parse_state_dict(b"hello").unwrap_err();
        assert!(e.to_string().contains("no ZIP signature"), "{e}");
    }
}
