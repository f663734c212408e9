//! Finding and building plugin libraries.
//!
//! In-tree plugins are built with cargo into the same target folder and profile as the
//! running `eventlab` binary, so `cargo build` of the workspace leaves every library where
//! the host looks. A library older than its sources is *stale* and rebuilt on demand (with a
//! message saying so); a missing one is built on demand. Community plugins (`git` + `rev`)
//! are cloned into the cache at that exact commit and built there.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::SystemTime;

use crate::registry::{Entry, Source};

/// Errors locating or building a library.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    /// cargo failed.
    #[error("building plugin {name} failed (`{command}` exited with {status}); fix the errors above, then run `eventlab plugins build {name}`")]
    CargoFailed {
        /// Plugin.
        name: String,
        /// The command line.
        command: String,
        /// Exit status.
        status: String,
    },
    /// cargo could not be started.
    #[error("cannot run cargo to build plugin {name}: {source}; install Rust (https://rustup.rs) or build the plugin elsewhere and set EVENTLAB_PLUGIN_DIR")]
    NoCargo {
        /// Plugin.
        name: String,
        /// The cause.
        source: std::io::Error,
    },
    /// cargo succeeded but the library is not where expected.
    #[error("cargo built plugin {name} but {path} does not exist; is {crate_name} a cdylib (crate-type = [\"cdylib\", \"rlib\"])?")]
    NotProduced {
        /// Plugin.
        name: String,
        /// Expected path.
        path: PathBuf,
        /// Package.
        crate_name: String,
    },
    /// Cloning a community plugin failed.
    #[error("cannot fetch plugin {name} from {url} at {rev}: {reason}")]
    Git {
        /// Plugin.
        name: String,
        /// Repository.
        url: String,
        /// Commit.
        rev: String,
        /// Why.
        reason: String,
    },
    /// The plugin's source folder is missing.
    #[error(
        "plugin {name}'s source folder {path} does not exist; fix its `path` in registry.toml"
    )]
    NoSource {
        /// Plugin.
        name: String,
        /// Folder.
        path: PathBuf,
    },
}

/// Where libraries are built and looked for.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BuildLayout {
    /// The cargo target folder (`target/`).
    pub target_dir: PathBuf,
    /// The profile folder name (`debug`, `release`, ...).
    pub profile_dir: String,
    /// Where community plugins are cloned.
    pub git_cache: PathBuf,
}

impl BuildLayout {
    /// The layout of the running binary: `$EVENTLAB_PLUGIN_DIR` if set, else the folder of
    /// the current executable (`target/<profile>/`, or its parent for test binaries in
    /// `target/<profile>/deps/`).
    pub fn from_env(workspace_root: &Path) -> Self {
        let lib_dir = std::env::var_os("EVENTLAB_PLUGIN_DIR")
            .map(PathBuf::from)
            .or_else(|| {
                let exe = std::env::current_exe().ok()?;
                let mut dir = exe.parent()?.to_path_buf();
                if dir
                    .file_name()
                    .is_some_and(|n| n == "deps" || n == "examples")
                {
                    dir = dir.parent()?.to_path_buf();
                }
                Some(dir)
            });
        let lib_dir = lib_dir.unwrap_or_else(|| workspace_root.join("target").join("debug"));
        let profile_dir = lib_dir
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "debug".into());
        let target_dir = lib_dir
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_else(|| workspace_root.join("target"));
        let git_cache = cache_root().join("plugins");
        Self {
            target_dir,
            profile_dir,
            git_cache,
        }
    }

    /// The folder holding built libraries.
    pub fn lib_dir(&self) -> PathBuf {
        self.target_dir.join(&self.profile_dir)
    }

    /// The library path for an entry.
    pub fn library_path(&self, entry: &Entry) -> PathBuf {
        match &entry.source {
            Source::Path(_) => self.lib_dir().join(lib_file_name(&entry.lib_stem())),
            Source::Git { .. } => self
                .git_checkout(entry)
                .join("target")
                .join("release")
                .join(lib_file_name(&entry.lib_stem())),
        }
    }

    /// Where a community plugin is cloned.
    pub fn git_checkout(&self, entry: &Entry) -> PathBuf {
        match &entry.source {
            Source::Git { rev, .. } => {
                self.git_cache
                    .join(format!("{}-{}", entry.name, &rev[..rev.len().min(12)]))
            }
            Source::Path(p) => p.clone(),
        }
    }

    fn cargo_profile_args(&self) -> Vec<String> {
        match self.profile_dir.as_str() {
            "debug" => vec![],
            "release" => vec!["--release".into()],
            other => vec!["--profile".into(), other.into()],
        }
    }

    /// The exact command that builds an in-tree plugin (shown in error messages).
    pub fn build_command(&self, entry: &Entry, workspace_root: &Path) -> Vec<String> {
        let mut args = vec![
            "cargo".to_string(),
            "build".into(),
            "--manifest-path".into(),
            workspace_root.join("Cargo.toml").display().to_string(),
            "-p".into(),
            entry.crate_name.clone(),
            "--target-dir".into(),
            self.target_dir.display().to_string(),
        ];
        args.extend(self.cargo_profile_args());
        args
    }
}

/// eventlab's cache root: `$EVENTLAB_CACHE_DIR`, else `$XDG_CACHE_HOME/eventlab`, else
/// `~/.cache/eventlab`.
pub fn cache_root() -> PathBuf {
    if let Some(p) = std::env::var_os("EVENTLAB_CACHE_DIR") {
        return PathBuf::from(p);
    }
    if let Some(p) = std::env::var_os("XDG_CACHE_HOME") {
        return PathBuf::from(p).join("eventlab");
    }
    std::env::var_os("HOME")
        .map(|h| PathBuf::from(h).join(".cache").join("eventlab"))
        .unwrap_or_else(|| PathBuf::from(".eventlab-cache"))
}

/// `lib<stem>.so` on Linux, `lib<stem>.dylib` on macOS, `<stem>.dll` on Windows.
pub fn lib_file_name(stem: &str) -> String {
    if cfg!(target_os = "windows") {
        format!("{stem}.dll")
    } else if cfg!(target_os = "macos") {
        format!("lib{stem}.dylib")
    } else {
        format!("lib{stem}.so")
    }
}

/// Whether a library exists and is newer than its sources.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum LibraryState {
    /// Present and up to date.
    Fresh,
    /// Present but older than `newer_source`.
    Stale {
        /// A source file changed after the library was built.
        newer_source: PathBuf,
    },
    /// Not built.
    Missing,
}

fn newest_mtime(dir: &Path, best: &mut Option<(SystemTime, PathBuf)>) {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in rd.flatten() {
        let path = entry.path();
        let name = entry.file_name();
        let name = name.to_string_lossy();
        if name == "target" || name.starts_with('.') {
            continue;
        }
        let Ok(meta) = entry.metadata() else { continue };
        if meta.is_dir() {
            newest_mtime(&path, best);
        } else if let Ok(m) = meta.modified() {
            if best.as_ref().is_none_or(|(t, _)| m > *t) {
                *best = Some((m, path));
            }
        }
    }
}

/// The state of an in-tree plugin's library, comparing it with the plugin folder and the
/// shared crates it links (`plugin-api/`, `sdk/`).
pub fn library_state(library: &Path, plugin_dir: &Path, workspace_root: &Path) -> LibraryState {
    let Ok(lib_mtime) = std::fs::metadata(library).and_then(|m| m.modified()) else {
        return LibraryState::Missing;
    };
    let mut newest = None;
    for dir in [
        plugin_dir.to_path_buf(),
        workspace_root.join("plugin-api").join("src"),
        workspace_root.join("sdk"),
    ] {
        newest_mtime(&dir, &mut newest);
    }
    match newest {
        Some((t, path)) if t > lib_mtime => LibraryState::Stale { newer_source: path },
        _ => LibraryState::Fresh,
    }
}

/// Builds an in-tree plugin with cargo (output goes to the terminal).
pub fn build_in_tree(
    entry: &Entry,
    layout: &BuildLayout,
    workspace_root: &Path,
) -> Result<PathBuf, BuildError> {
    if let Source::Path(dir) = &entry.source {
        if !dir.is_dir() {
            return Err(BuildError::NoSource {
                name: entry.name.clone(),
                path: dir.clone(),
            });
        }
    }
    let argv = layout.build_command(entry, workspace_root);
    run_cargo(&entry.name, &argv)?;
    let lib = layout.library_path(entry);
    if !lib.exists() {
        return Err(BuildError::NotProduced {
            name: entry.name.clone(),
            path: lib,
            crate_name: entry.crate_name.clone(),
        });
    }
    Ok(lib)
}

fn run_cargo(name: &str, argv: &[String]) -> Result<(), BuildError> {
    tracing::info!("building plugin {name}: {}", argv.join(" "));
    let status = Command::new(&argv[0])
        .args(&argv[1..])
        .status()
        .map_err(|e| BuildError::NoCargo {
            name: name.into(),
            source: e,
        })?;
    if !status.success() {
        return Err(BuildError::CargoFailed {
            name: name.into(),
            command: argv.join(" "),
            status: status.to_string(),
        });
    }
    Ok(())
}

/// Clones a community plugin at its exact commit (once) and builds it in release mode.
pub fn build_git(entry: &Entry, layout: &BuildLayout) -> Result<PathBuf, BuildError> {
    let Source::Git { url, rev } = &entry.source else {
        return Err(BuildError::NoSource {
            name: entry.name.clone(),
            path: PathBuf::new(),
        });
    };
    let checkout = layout.git_checkout(entry);
    let git_err = |reason: String| BuildError::Git {
        name: entry.name.clone(),
        url: url.clone(),
        rev: rev.clone(),
        reason,
    };
    if !checkout.join("Cargo.toml").exists() {
        #[cfg(feature = "git")]
        crate::build::git::clone_at(url, rev, &checkout).map_err(git_err)?;
        #[cfg(not(feature = "git"))]
        return Err(git_err(format!(
            "this eventlab was built without git support, so it cannot clone {url}; rebuild it with `cargo build --release -p eventlab-host` (default features)"
        )));
    }
    let argv = vec![
        "cargo".to_string(),
        "build".into(),
        "--release".into(),
        "--manifest-path".into(),
        checkout.join("Cargo.toml").display().to_string(),
        "-p".into(),
        entry.crate_name.clone(),
    ];
    run_cargo(&entry.name, &argv)?;
    let lib = layout.library_path(entry);
    if !lib.exists() {
        return Err(BuildError::NotProduced {
            name: entry.name.clone(),
            path: lib,
            crate_name: entry.crate_name.clone(),
        });
    }
    Ok(lib)
}

/// Cloning with git2.
#[cfg(feature = "git")]
pub mod git {
    use std::path::Path;

    /// Clones `url` into `dest` (via a temporary folder beside it) and checks out `rev`
    /// exactly; `dest` appears only once complete.
    pub fn clone_at(url: &str, rev: &str, dest: &Path) -> Result<(), String> {
        let parent = dest.parent().ok_or("the cache folder has no parent")?;
        std::fs::create_dir_all(parent)
            .map_err(|e| format!("cannot create {}: {e}", parent.display()))?;
        let tmp = tempfile::Builder::new()
            .prefix(".clone-")
            .tempdir_in(parent)
            .map_err(|e| {
                format!(
                    "cannot create a temporary folder in {}: {e}",
                    parent.display()
                )
            })?;
        let repo = git2::Repository::clone(url, tmp.path()).map_err(|e| e.message().to_string())?;
        let oid =
            git2::Oid::from_str(rev).map_err(|e| format!("bad commit {rev}: {}", e.message()))?;
        let commit = repo
            .find_commit(oid)
            .or_else(|_| repo.revparse_single(rev).and_then(|o| o.peel_to_commit()))
            .map_err(|_| format!("commit {rev} is not in the repository"))?;
        repo.checkout_tree(
            commit.as_object(),
            Some(git2::build::CheckoutBuilder::new().force()),
        )
        .map_err(|e| e.message().to_string())?;
        repo.set_head_detached(commit.id())
            .map_err(|e| e.message().to_string())?;
        let kept = tmp.keep();
        std::fs::rename(&kept, dest)
            .map_err(|e| format!("cannot move the clone to {}: {e}", dest.display()))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(feature = "git")]
    use std::process::Command;

    #[cfg(feature = "git")]
    fn git(dir: &Path, args: &[&str]) -> String {
        let out = Command::new("git")
            .args(args)
            .current_dir(dir)
            .env("GIT_AUTHOR_NAME", "t")
            .env("GIT_AUTHOR_EMAIL", "t@example.invalid")
            .env("GIT_COMMITTER_NAME", "t")
            .env("GIT_COMMITTER_EMAIL", "t@example.invalid")
            .output()
            .expect("git runs");
        assert!(
            out.status.success(),
            "git {args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8_lossy(&out.stdout).trim().to_string()
    }

    /// A community plugin is cloned from a real (file://) repository at the exact commit
    /// pinned in the registry, not at the branch head; a missing commit is a clear error
    /// and leaves no checkout behind.
    #[test]
    #[cfg(feature = "git")]
    fn clones_a_file_repository_at_the_pinned_commit() {
        let dir = tempfile::tempdir().unwrap();
        let repo = dir.path().join("repo");
        std::fs::create_dir_all(&repo).unwrap();
        git(&repo, &["init", "-q"]);
        std::fs::write(repo.join("Cargo.toml"), "# first\n").unwrap();
        git(&repo, &["add", "."]);
        git(&repo, &["commit", "-q", "-m", "first"]);
        let first = git(&repo, &["rev-parse", "HEAD"]);
        std::fs::write(repo.join("Cargo.toml"), "# second\n").unwrap();
        git(&repo, &["commit", "-q", "-am", "second"]);
        let url = format!("file://{}", repo.display());

        let dest = dir.path().join("cache").join("plugin-first");
        git::clone_at(&url, &first, &dest).unwrap();
        assert_eq!(
            std::fs::read_to_string(dest.join("Cargo.toml")).unwrap(),
            "# first\n"
        );

        let missing = dir.path().join("cache").join("plugin-missing");
        let err =
            git::clone_at(&url, "0123456789abcdef0123456789abcdef01234567", &missing).unwrap_err();
        assert!(err.contains("is not in the repository"), "{err}");
        assert!(!missing.exists());
        let leftovers: Vec<_> = std::fs::read_dir(dir.path().join("cache"))
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(
            leftovers,
            vec!["plugin-first".to_string()],
            "no partial clone is left behind"
        );
    }

    #[test]
    fn library_state_tracks_sources() {
        let dir = tempfile::tempdir().unwrap();
        let plugin = dir.path().join("plugin");
        std::fs::create_dir_all(plugin.join("src")).unwrap();
        std::fs::write(plugin.join("src/lib.rs"), "").unwrap();
        let lib = dir.path().join("libx.so");
        assert_eq!(
            library_state(&lib, &plugin, dir.path()),
            LibraryState::Missing
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
        std::fs::write(&lib, "").unwrap();
        assert_eq!(
            library_state(&lib, &plugin, dir.path()),
            LibraryState::Fresh
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
        std::fs::write(plugin.join("src/lib.rs"), "// changed").unwrap();
        assert!(matches!(
            library_state(&lib, &plugin, dir.path()),
            LibraryState::Stale { .. }
        ));
    }
}
