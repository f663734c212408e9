//! Reading and writing HDF5 attributes whatever their stored flavour.
//!
//! Files from h5py, C++ writers and MATLAB store the same logical string as variable-length
//! UTF-8, variable-length ASCII or fixed-length bytes, and numbers in any integer width; the
//! helpers here accept all of them so layout detection does not depend on the writer.

use hdf5::types::{TypeDescriptor, VarLenAscii, VarLenUnicode};
use hdf5::Location;

/// Reads attribute `name` of `loc` as a string, if it exists and is a string (or a 1-element
/// string array).
pub(crate) fn read_string(loc: &Location, name: &str) -> Option<String> {
    let attr = loc.attr(name).ok()?;
    let desc = attr.dtype().ok()?.to_descriptor().ok()?;
    let scalar = attr.is_scalar();
    let s = match desc {
        TypeDescriptor::VarLenUnicode => {
            if scalar {
                attr.read_scalar::<VarLenUnicode>()
                    .ok()?
                    .as_str()
                    .to_string()
            } else {
                attr.read_raw::<VarLenUnicode>()
                    .ok()?
                    .first()?
                    .as_str()
                    .to_string()
            }
        }
        TypeDescriptor::VarLenAscii => {
            if scalar {
                attr.read_scalar::<VarLenAscii>().ok()?.as_str().to_string()
            } else {
                attr.read_raw::<VarLenAscii>()
                    .ok()?
                    .first()?
                    .as_str()
                    .to_string()
            }
        }
        TypeDescriptor::FixedAscii(_) | TypeDescriptor::FixedUnicode(_) => {
            // Read the raw bytes and trim the NUL / space padding that fixed strings carry.
            let bytes = fixed_bytes(&attr)?;
            let end = bytes.iter().position(|&b| b == 0).unwrap_or(bytes.len());
            String::from_utf8_lossy(&bytes[..end])
                .trim_end()
                .to_string()
        }
        _ => return None,
    };
    Some(s)
}

fn fixed_bytes(attr: &hdf5::Attribute) -> Option<Vec<u8>> {
    let size = attr.dtype().ok()?.size();
    let mut buf = vec![0u8; size * attr.size().max(1)];
    // Reading a fixed-length string into a byte buffer of the same size: ask HDF5 for the
    // file's own type so no conversion happens.
    let dtype = attr.dtype().ok()?;
    let ok = hdf5::sync::sync(|| unsafe {
        hdf5_sys::h5a::H5Aread(attr.id(), dtype.id(), buf.as_mut_ptr().cast())
    });
    if ok < 0 {
        return None;
    }
    buf.truncate(size);
    Some(buf)
}

/// Reads attribute `name` as an integer (any integer width; a 1-element array is accepted).
pub(crate) fn read_int(loc: &Location, name: &str) -> Option<i64> {
    let attr = loc.attr(name).ok()?;
    match attr.dtype().ok()?.to_descriptor().ok()? {
        TypeDescriptor::Integer(_) | TypeDescriptor::Unsigned(_) => {
            attr.read_raw::<i64>().ok()?.first().copied()
        }
        TypeDescriptor::Float(_) => {
            let v = *attr.read_raw::<f64>().ok()?.first()?;
            (v.fract() == 0.0 && v.abs() < 9.0e15).then_some(v as i64)
        }
        _ => None,
    }
}

/// Reads attribute `name` as a float (any numeric type; a 1-element array is accepted).
pub(crate) fn read_float(loc: &Location, name: &str) -> Option<f64> {
    let attr = loc.attr(name).ok()?;
    match attr.dtype().ok()?.to_descriptor().ok()? {
        TypeDescriptor::Integer(_) | TypeDescriptor::Unsigned(_) | TypeDescriptor::Float(_) => {
            attr.read_raw::<f64>().ok()?.first().copied()
        }
        _ => None,
    }
}

/// Reads attribute `name` as a list of integers.
pub(crate) fn read_int_list(loc: &Location, name: &str) -> Option<Vec<i64>> {
    let attr = loc.attr(name).ok()?;
    match attr.dtype().ok()?.to_descriptor().ok()? {
        TypeDescriptor::Integer(_) | TypeDescriptor::Unsigned(_) => attr.read_raw::<i64>().ok(),
        TypeDescriptor::Float(_) => {
            let v = attr.read_raw::<f64>().ok()?;
            v.iter()
                .all(|x| x.fract() == 0.0)
                .then(|| v.iter().map(|&x| x as i64).collect())
        }
        _ => None,
    }
}

/// Writes a scalar UTF-8 string attribute.
pub(crate) fn write_string(loc: &Location, name: &str, value: &str) -> hdf5::Result<()> {
    let v: VarLenUnicode = value
        .parse()
        .map_err(|e| hdf5::Error::Internal(format!("attribute {name}: {e}")))?;
    loc.new_attr::<VarLenUnicode>()
        .shape(())
        .create(name)?
        .write_scalar(&v)
}

/// Writes a scalar integer attribute.
pub(crate) fn write_int(loc: &Location, name: &str, value: i64) -> hdf5::Result<()> {
    loc.new_attr::<i64>()
        .shape(())
        .create(name)?
        .write_scalar(&value)
}
