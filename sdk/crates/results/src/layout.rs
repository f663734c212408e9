//! Where a run's directory lives under the results root.
//!
//! Layout: `<results_root>/<dataset>/<reference>_<query>/<baseline>[-<variant>]/<frame label>/<run key>/`.
//!
//! Why this shape: a person browsing the results finds a dataset pair, then compares
//! methods side by side, then frame settings; the run key at the bottom keeps repeats and
//! any parameter not in the label (tolerance, method parameters) apart, so no two runs ever
//! share a folder. Names are checked, not rewritten: rewriting could make two different
//! names land in one folder.

use std::path::{Path, PathBuf};

use crate::error::ResultsError;
use crate::record::RunIdentity;

/// Checks that `value` can be used as one path component.
///
/// Refused: empty names, names starting with `.` (hidden names are reserved for partial
/// directories), path separators, NUL and control characters, and names over 200 bytes.
pub fn check_component(what: &'static str, value: &str) -> Result<(), ResultsError> {
    let bad = |reason| {
        Err(ResultsError::InvalidName {
            what,
            value: value.to_string(),
            reason,
        })
    };
    if value.is_empty() {
        return bad("it is empty");
    }
    if value.starts_with('.') {
        return bad("it starts with '.', which is reserved for partial and hidden folders");
    }
    if value
        .chars()
        .any(|c| c == '/' || c == '\\' || c.is_control())
    {
        return bad("it contains a path separator or a control character");
    }
    if value.len() > 200 {
        return bad("it is longer than 200 bytes");
    }
    Ok(())
}

/// The run's directory relative to the results root.
pub fn relative_run_dir(id: &RunIdentity) -> Result<PathBuf, ResultsError> {
    check_component("dataset", &id.dataset)?;
    check_component("reference traverse", &id.reference)?;
    check_component("query traverse", &id.query)?;
    check_component("baseline", &id.baseline)?;
    if let Some(v) = &id.variant {
        check_component("variant", v)?;
    }
    let frame_label = if id.frames.label.is_empty() {
        "default"
    } else {
        id.frames.label.as_str()
    };
    check_component("frame label", frame_label)?;
    check_component("run key", &id.run_key)?;
    Ok(PathBuf::from(&id.dataset)
        .join(format!("{}_{}", id.reference, id.query))
        .join(id.method_label())
        .join(frame_label)
        .join(&id.run_key))
}

/// The run's directory under `root`.
pub fn run_dir_path(root: &Path, id: &RunIdentity) -> Result<PathBuf, ResultsError> {
    Ok(root.join(relative_run_dir(id)?))
}

/// Checks a file name given to a run directory: a relative path of normal components
/// (sub-folders such as `plots/pr.png` are allowed), none hidden.
pub fn check_file_name(name: &str) -> Result<(), ResultsError> {
    let bad = |reason| {
        Err(ResultsError::InvalidName {
            what: "file name",
            value: name.to_string(),
            reason,
        })
    };
    if name.is_empty() {
        return bad("it is empty");
    }
    if name.starts_with('/') || name.contains('\\') {
        return bad("it must be a relative path with '/' separators");
    }
    for part in name.split('/') {
        if part.is_empty() || part == "." || part == ".." || part.starts_with('.') {
            return bad("each part must be a plain, non-hidden name");
        }
        if part.chars().any(char::is_control) {
            return bad("it contains a control character");
        }
    }
    if name == crate::record::RECORD_FILE {
        return bad("record.json is written by commit()");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn components_are_checked() {
        assert!(check_component("dataset", "brisbane_event").is_ok());
        assert!(check_component("variant", "method=cosplace").is_ok());
        for bad in ["", ".hidden", "a/b", "a\\b", "x\ny"] {
            let e = check_component("dataset", bad).unwrap_err().to_string();
            assert!(e.contains("invalid dataset"), "{e}");
        }
        assert!(check_file_name("plots/pr.png").is_ok());
        for bad in ["", "/abs", "../up", "a/../b", "a//b", ".x", "record.json"] {
            assert!(check_file_name(bad).is_err(), "{bad}");
        }
    }
}
