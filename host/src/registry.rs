//! `registry.toml`: the one list of plugins.
//!
//! Each `[[plugin]]` entry names a plugin, its kind and where its source is: an in-tree
//! folder (`path`) or a community repository (`git` + an exact `rev`). A bad entry is
//! reported with its position and does not hide the good ones (`eventlab plugins list` still
//! shows them).

use serde::Deserialize;
use std::path::{Path, PathBuf};

/// Plugin kind as written in the registry.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    /// A method.
    Baseline,
    /// A dataset.
    Dataset,
}

impl Kind {
    /// `baseline` or `dataset`.
    pub fn as_str(self) -> &'static str {
        match self {
            Kind::Baseline => "baseline",
            Kind::Dataset => "dataset",
        }
    }
    /// The folder under `plugins/` holding this kind.
    pub fn folder(self) -> &'static str {
        match self {
            Kind::Baseline => "baselines",
            Kind::Dataset => "datasets",
        }
    }
}

impl std::fmt::Display for Kind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::str::FromStr for Kind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "baseline" => Ok(Kind::Baseline),
            "dataset" => Ok(Kind::Dataset),
            _ => Err(format!(
                "unknown plugin kind {s:?}: expected baseline or dataset"
            )),
        }
    }
}

/// Where a plugin's source lives.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Source {
    /// A folder in this workspace (absolute).
    Path(PathBuf),
    /// A community plugin: cloned into the cache at an exact commit and built there.
    Git {
        /// Repository URL (`https://`, `file://`, ...).
        url: String,
        /// Exact commit.
        rev: String,
    },
}

impl std::fmt::Display for Source {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Source::Path(p) => write!(f, "path {}", p.display()),
            Source::Git { url, rev } => write!(f, "git {url} @ {}", &rev[..rev.len().min(12)]),
        }
    }
}

/// One registry entry.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Entry {
    /// The name users type.
    pub name: String,
    /// Baseline or dataset.
    pub kind: Kind,
    /// Where the source is.
    pub source: Source,
    /// Package name in the source's Cargo.toml.
    pub crate_name: String,
}

impl Entry {
    /// The library file stem cargo produces for this crate (`eventlab_baseline_sad`).
    pub fn lib_stem(&self) -> String {
        self.crate_name.replace('-', "_")
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEntry {
    name: String,
    kind: Kind,
    #[serde(default)]
    path: Option<String>,
    #[serde(default)]
    git: Option<String>,
    #[serde(default)]
    rev: Option<String>,
    #[serde(rename = "crate")]
    crate_name: String,
}

/// A registry entry that could not be read.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BadEntry {
    /// Position of the entry (1-based) in the file.
    pub index: usize,
    /// Its name, if readable.
    pub name: Option<String>,
    /// What is wrong.
    pub reason: String,
}

/// The parsed registry.
#[derive(Debug, Clone)]
pub struct Registry {
    /// The file it came from.
    pub path: PathBuf,
    /// The folder holding it (the workspace root for in-tree plugins).
    pub root: PathBuf,
    /// Good entries, in file order.
    pub entries: Vec<Entry>,
    /// Entries that could not be read.
    pub bad: Vec<BadEntry>,
}

/// Errors reading the registry as a whole.
#[derive(Debug, thiserror::Error)]
pub enum RegistryError {
    /// No registry.toml found.
    #[error("no registry.toml found in {searched} or any parent folder")]
    NotFound {
        /// Where the search started.
        searched: PathBuf,
    },
    /// The file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The file is not valid TOML.
    #[error("{path} is not valid TOML: {message}")]
    Syntax {
        /// The file.
        path: PathBuf,
        /// The parser's message (with line and column).
        message: String,
    },
    /// No plugin of that name.
    #[error("no {kind} named {name:?} in {path}{}", suggestion(.known, .name))]
    Unknown {
        /// Kind asked for, or "plugin".
        kind: String,
        /// The name asked for.
        name: String,
        /// The registry file.
        path: PathBuf,
        /// Known names of that kind.
        known: Vec<String>,
    },
    /// A name is registered with another kind.
    #[error("{name:?} is registered in {path} as a {actual}, not a {expected}")]
    WrongKind {
        /// The name.
        name: String,
        /// Kind expected by the command.
        expected: Kind,
        /// Kind in the registry.
        actual: Kind,
        /// The registry file.
        path: PathBuf,
    },
}

fn suggestion(known: &[String], name: &str) -> String {
    if known.is_empty() {
        return String::new();
    }
    let nearest = known.iter().min_by_key(|k| edit_distance(k, name));
    match nearest {
        Some(n) if edit_distance(n, name) <= 3 => {
            format!(" (did you mean {n:?}? known: {})", known.join(", "))
        }
        _ => format!(" (known: {})", known.join(", ")),
    }
}

/// Levenshtein distance, for "did you mean" suggestions.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            let cost = usize::from(ca != *cb);
            cur[j + 1] = (prev[j] + cost).min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

/// The file name.
pub const FILE_NAME: &str = "registry.toml";

impl Registry {
    /// Finds `registry.toml` in `start` or a parent folder (or at `$EVENTLAB_ROOT`).
    pub fn discover(start: &Path) -> Result<Self, RegistryError> {
        if let Some(root) = std::env::var_os("EVENTLAB_ROOT") {
            return Self::load(&PathBuf::from(root).join(FILE_NAME));
        }
        let mut dir = Some(start);
        while let Some(d) = dir {
            let candidate = d.join(FILE_NAME);
            if candidate.is_file() {
                return Self::load(&candidate);
            }
            dir = d.parent();
        }
        Err(RegistryError::NotFound {
            searched: start.to_path_buf(),
        })
    }

    /// Reads a registry file.
    pub fn load(path: &Path) -> Result<Self, RegistryError> {
        let text = std::fs::read_to_string(path).map_err(|e| RegistryError::Io {
            path: path.to_path_buf(),
            source: e,
        })?;
        let root = path
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_else(|| PathBuf::from("."));
        let root = root.canonicalize().unwrap_or(root);
        Self::parse(&text, path, &root)
    }

    /// Parses registry text (`path` and `root` for messages and relative paths).
    pub fn parse(text: &str, path: &Path, root: &Path) -> Result<Self, RegistryError> {
        let value: toml::Table = toml::from_str(text).map_err(|e| RegistryError::Syntax {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let mut entries = Vec::new();
        let mut bad = Vec::new();
        for key in value.keys() {
            if key != "plugin" {
                bad.push(BadEntry {
                    index: 0,
                    name: None,
                    reason: format!("unknown top-level key {key:?} (expected [[plugin]] tables)"),
                });
            }
        }
        let list = match value.get("plugin") {
            None => Vec::new(),
            Some(toml::Value::Array(a)) => a.clone(),
            Some(_) => {
                return Err(RegistryError::Syntax {
                    path: path.to_path_buf(),
                    message: "`plugin` must be an array of tables ([[plugin]])".into(),
                })
            }
        };
        for (i, item) in list.into_iter().enumerate() {
            let index = i + 1;
            let name = item
                .get("name")
                .and_then(|v| v.as_str())
                .map(str::to_string);
            match item.try_into::<RawEntry>() {
                Err(e) => bad.push(BadEntry {
                    index,
                    name,
                    reason: e.message().to_string(),
                }),
                Ok(raw) => match Self::resolve(raw, root) {
                    Ok(entry) => {
                        if entries
                            .iter()
                            .any(|e: &Entry| e.name == entry.name && e.kind == entry.kind)
                        {
                            bad.push(BadEntry {
                                index,
                                name: Some(entry.name.clone()),
                                reason: format!("duplicate {} name", entry.kind),
                            });
                        } else {
                            entries.push(entry);
                        }
                    }
                    Err(reason) => bad.push(BadEntry {
                        index,
                        name,
                        reason,
                    }),
                },
            }
        }
        Ok(Self {
            path: path.to_path_buf(),
            root: root.to_path_buf(),
            entries,
            bad,
        })
    }

    fn resolve(raw: RawEntry, root: &Path) -> Result<Entry, String> {
        if raw.name.is_empty()
            || !raw
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_')
        {
            return Err(format!(
                "name {:?} must be non-empty and use only letters, digits and _",
                raw.name
            ));
        }
        let source = match (raw.path, raw.git, raw.rev) {
            (Some(p), None, None) => Source::Path(root.join(p)),
            (None, Some(url), Some(rev)) => {
                if rev.len() < 7 || !rev.chars().all(|c| c.is_ascii_hexdigit()) {
                    return Err(format!("rev {rev:?} must be a commit hash (at least 7 hex digits), not a branch or tag"));
                }
                Source::Git { url, rev }
            }
            (None, Some(_), None) => return Err("a git plugin needs `rev = \"<commit>\"`".into()),
            (Some(_), Some(_), _) => return Err("give either `path` or `git`, not both".into()),
            _ => {
                return Err(
                    "missing source: give `path = \"plugins/...\"` or `git = URL` with `rev`"
                        .into(),
                )
            }
        };
        Ok(Entry {
            name: raw.name,
            kind: raw.kind,
            source,
            crate_name: raw.crate_name,
        })
    }

    /// The entry `name` of `kind`.
    pub fn find(&self, kind: Kind, name: &str) -> Result<&Entry, RegistryError> {
        if let Some(e) = self
            .entries
            .iter()
            .find(|e| e.kind == kind && e.name == name)
        {
            return Ok(e);
        }
        if let Some(e) = self.entries.iter().find(|e| e.name == name) {
            return Err(RegistryError::WrongKind {
                name: name.into(),
                expected: kind,
                actual: e.kind,
                path: self.path.clone(),
            });
        }
        Err(RegistryError::Unknown {
            kind: kind.as_str().into(),
            name: name.into(),
            path: self.path.clone(),
            known: self
                .entries
                .iter()
                .filter(|e| e.kind == kind)
                .map(|e| e.name.clone())
                .collect(),
        })
    }

    /// The entry called `name`, whatever its kind.
    pub fn find_any(&self, name: &str) -> Result<&Entry, RegistryError> {
        self.entries
            .iter()
            .find(|e| e.name == name)
            .ok_or_else(|| RegistryError::Unknown {
                kind: "plugin".into(),
                name: name.into(),
                path: self.path.clone(),
                known: self.entries.iter().map(|e| e.name.clone()).collect(),
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_good_and_reports_bad_entries() {
        let text = r#"
[[plugin]]
name = "sad"
kind = "baseline"
path = "plugins/baselines/sad"
crate = "eventlab-baseline-sad"

[[plugin]]
name = "broken"
kind = "baseline"
crate = "x"

[[plugin]]
name = "community"
kind = "dataset"
git = "file:///tmp/repo"
rev = "0123456789abcdef"
crate = "eventlab-dataset-community"
"#;
        let r = Registry::parse(text, Path::new("registry.toml"), Path::new("/w")).unwrap();
        assert_eq!(r.entries.len(), 2);
        assert_eq!(r.bad.len(), 1);
        assert!(r.bad[0].reason.contains("missing source"));
        assert_eq!(
            r.entries[0].source,
            Source::Path(PathBuf::from("/w/plugins/baselines/sad"))
        );
        assert_eq!(r.entries[0].lib_stem(), "eventlab_baseline_sad");
        let err = r.find(Kind::Baseline, "sda").unwrap_err().to_string();
        assert!(err.contains("did you mean \"sad\""), "{err}");
        let err = r.find(Kind::Baseline, "community").unwrap_err().to_string();
        assert!(
            err.contains("registered in registry.toml as a dataset"),
            "{err}"
        );
    }

    #[test]
    fn git_needs_exact_commit() {
        let text =
            "[[plugin]]\nname='x'\nkind='baseline'\ngit='file:///r'\nrev='main'\ncrate='c'\n";
        let r = Registry::parse(text, Path::new("r.toml"), Path::new("/")).unwrap();
        assert!(r.bad[0].reason.contains("commit hash"));
    }
}
