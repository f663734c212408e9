//! What every native plugin does at its boundary, written once: open the host's frames
//! file, hand back the matrices the run wrote, look a sequence up by name. Each returns the
//! plugin-api error the host expects (`missing-input`, `unknown-name`) with the path or the
//! known names in the message, so every plugin reports these cases the same way.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use eventlab_frames::FramesFile;
use eventlab_plugin_api::types::{MatrixKind, MatrixOutput};
use eventlab_plugin_api::{ErrorCode, PluginError};

/// Opens a frames file the host built; a missing or unreadable file is `missing-input`.
pub fn open_frames(path: &Path) -> Result<FramesFile, PluginError> {
    FramesFile::open(path).map_err(|e| {
        PluginError::missing_input(format!("cannot open frames file {}: {e}", path.display()))
    })
}

/// The matrix a run wrote at `path`, for `parse_results`; `missing-input` when the run did
/// not write it.
pub fn written_matrix(
    path: &Path,
    name: &str,
    kind: MatrixKind,
) -> Result<MatrixOutput, PluginError> {
    if !path.is_file() {
        return Err(PluginError::missing_input(format!(
            "{} was not written (did the run fail?)",
            path.display()
        )));
    }
    Ok(MatrixOutput::new(path, name, kind))
}

/// Where a run writes its matrix `name`: `<dir>/<name>.npy`, where [`written_matrices`]
/// looks for it.
pub fn matrix_path(dir: &Path, name: &str) -> PathBuf {
    dir.join(format!("{name}.npy"))
}

/// Every matrix [`matrix_path`]`(dir, name)` of `names` as [`written_matrix`], the last
/// one primary (the headline).
pub fn written_matrices(
    dir: &Path,
    names: &[String],
    kind: MatrixKind,
) -> Result<Vec<MatrixOutput>, PluginError> {
    let last = names.len().saturating_sub(1);
    names
        .iter()
        .enumerate()
        .map(|(i, name)| {
            Ok(written_matrix(&matrix_path(dir, name), name, kind)?.with_primary(i == last))
        })
        .collect()
}

/// The entry `name` of a dataset's sequences; `unknown-name` naming what `what` calls them
/// (for example `Brisbane-Event-VPR traverse`) and listing the known names otherwise.
pub fn lookup_sequence<'a, T>(
    sequences: &'a BTreeMap<String, T>,
    what: &str,
    name: &str,
) -> Result<&'a T, PluginError> {
    sequences
        .get(name)
        .ok_or_else(|| unknown_sequence(what, name, sequences.keys().map(String::as_str)))
}

/// The `unknown-name` error for a sequence name that is not among `known`.
pub fn unknown_sequence<'a>(
    what: &str,
    name: &str,
    known: impl IntoIterator<Item = &'a str>,
) -> PluginError {
    let known: Vec<&str> = known.into_iter().collect();
    PluginError::new(ErrorCode::UNKNOWN_NAME, format!("unknown {what} {name:?}"))
        .with_hint(format!("known: {}", known.join(", ")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lookups_name_the_sequence_and_the_known_ones() {
        let map: BTreeMap<String, u8> = [("a".to_string(), 1), ("b".to_string(), 2)].into();
        assert_eq!(lookup_sequence(&map, "test traverse", "b"), Ok(&2));
        let e = lookup_sequence(&map, "test traverse", "c").unwrap_err();
        assert_eq!(e.code, ErrorCode::UNKNOWN_NAME);
        assert!(e.message().contains("unknown test traverse \"c\""), "{e}");
        assert!(e.to_string().contains("known: a, b"), "{e}");
    }

    #[test]
    fn matrices_must_have_been_written_and_the_last_is_primary() {
        let dir = tempfile::tempdir().unwrap();
        let names = vec!["raw".to_string(), "seq".to_string()];
        let e = written_matrices(dir.path(), &names, MatrixKind::Distance).unwrap_err();
        assert_eq!(e.code, ErrorCode::MISSING_INPUT);
        assert!(e.message().contains("raw.npy"), "{e}");
        for n in &names {
            std::fs::write(dir.path().join(format!("{n}.npy")), b"").unwrap();
        }
        let m = written_matrices(dir.path(), &names, MatrixKind::Distance).unwrap();
        assert_eq!(
            m.iter()
                .map(|m| (m.name.as_str(), m.primary))
                .collect::<Vec<_>>(),
            [("raw", false), ("seq", true)]
        );
        let e = open_frames(&dir.path().join("none.h5")).err().unwrap();
        assert_eq!(e.code, ErrorCode::MISSING_INPUT);
        assert!(e.message().contains("none.h5"), "{e}");
    }
}
