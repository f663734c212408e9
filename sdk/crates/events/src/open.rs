//! Opening an HDF5 file with errors a user can act on.
//!
//! libhdf5's own message for a non-HDF5 file, a truncated download or a file in a newer
//! format version is a multi-frame error stack; this module checks the signature itself and
//! sorts HDF5's failures into "not HDF5", "truncated", "newer format" and the rest.

use crate::error::{flatten, EventsError};
use std::io::{Read, Seek, SeekFrom};
use std::path::Path;

/// The 8-byte HDF5 superblock signature.
const SIGNATURE: [u8; 8] = [0x89, b'H', b'D', b'F', b'\r', b'\n', 0x1a, b'\n'];

/// Opens `path` read-only after checking that it exists and carries an HDF5 signature.
pub(crate) fn open_hdf5(path: &Path) -> Result<hdf5::File, EventsError> {
    check_signature(path)?;
    hdf5::File::open(path).map_err(|e| classify_open_error(path, &e))
}

/// Whether the file has the HDF5 signature at offset 0 or at a power-of-two user-block
/// boundary (512, 1024, ...), as libhdf5 searches.
fn check_signature(path: &Path) -> Result<(), EventsError> {
    let mut f = std::fs::File::open(path).map_err(|e| EventsError::io(path, e))?;
    let len = f.metadata().map_err(|e| EventsError::io(path, e))?.len();
    let mut offset = 0u64;
    while offset + 8 <= len {
        f.seek(SeekFrom::Start(offset))
            .map_err(|e| EventsError::io(path, e))?;
        let mut buf = [0u8; 8];
        f.read_exact(&mut buf)
            .map_err(|e| EventsError::io(path, e))?;
        if buf == SIGNATURE {
            return Ok(());
        }
        offset = if offset == 0 { 512 } else { offset * 2 };
    }
    Err(EventsError::NotHdf5 {
        path: path.to_path_buf(),
    })
}

/// The linked libhdf5 version as `major.minor.release`.
pub(crate) fn lib_version() -> String {
    let (a, b, c) = hdf5::library_version();
    format!("{a}.{b}.{c}")
}

/// Sorts an HDF5 failure while opening or reading metadata into the clearest variant.
pub(crate) fn classify_open_error(path: &Path, err: &hdf5::Error) -> EventsError {
    classify_message(path, &flatten(err), "cannot open HDF5 file")
}

/// The classification behind [`classify_open_error`], on HDF5's flattened message.
pub(crate) fn classify_message(path: &Path, detail: &str, context: &str) -> EventsError {
    let lower = detail.to_ascii_lowercase();
    if lower.contains("bad version number")
        || lower.contains("version number for layout")
        || lower.contains("unknown superblock version")
        || lower.contains("bad superblock version")
        || lower.contains("wrong b-tree signature") && lower.contains("version")
    {
        return EventsError::NewerFormat {
            path: path.to_path_buf(),
            lib_version: lib_version(),
            detail: detail.to_string(),
        };
    }
    if lower.contains("truncated file")
        || lower.contains("addr overflow")
        || lower.contains("address of object past end of allocation")
        || lower.contains("eoa")
    {
        return EventsError::Truncated {
            path: path.to_path_buf(),
            detail: detail.to_string(),
        };
    }
    EventsError::Hdf5 {
        path: path.to_path_buf(),
        context: context.to_string(),
        detail: detail.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_version_message_is_reported_as_newer_format() {
        let e = classify_message(
            Path::new("x.h5"),
            "unable to open dataset; bad version number for layout message",
            "ctx",
        );
        assert!(matches!(e, EventsError::NewerFormat { .. }), "{e}");
        assert!(e.to_string().contains("libver='latest'"));
    }

    #[test]
    fn truncation_message_is_reported_as_truncated() {
        let e = classify_message(
            Path::new("x.h5"),
            "unable to open file; truncated file: eof = 100, sblock->base_addr = 0, stored_eof = 2000",
            "ctx",
        );
        assert!(matches!(e, EventsError::Truncated { .. }), "{e}");
    }

    #[test]
    fn garbage_file_has_no_signature() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("garbage.h5");
        std::fs::write(&p, vec![7u8; 5000]).unwrap();
        let e = open_hdf5(&p).unwrap_err();
        assert!(matches!(e, EventsError::NotHdf5 { .. }), "{e}");
        assert!(e.to_string().contains("garbage.h5"));
    }
}
