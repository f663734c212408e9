//! Support for the workspace tests: where the workspace, the built `eventlab` binary and the
//! plugin libraries are.
//!
//! The tests rely on `cargo build --workspace` having run first (scripts/test.sh does it):
//! `cargo test` alone does not produce the cdylib plugins (BUILD_NOTES gotcha 4). When
//! something is missing, they fail with a message saying which command to run.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The workspace root.
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_default()
}

/// `target/<profile>` of the running test binary.
pub fn profile_dir() -> PathBuf {
    let exe = std::env::current_exe().unwrap_or_default();
    let mut dir = exe.parent().map(Path::to_path_buf).unwrap_or_default();
    if dir.file_name().is_some_and(|n| n == "deps") {
        dir = dir.parent().map(Path::to_path_buf).unwrap_or_default();
    }
    dir
}

/// The built `eventlab` binary (panics with the fix when missing).
pub fn eventlab_bin() -> PathBuf {
    let p = profile_dir().join("eventlab");
    assert!(
        p.is_file(),
        "{} is missing: run `cargo build --workspace` before the tests (scripts/test.sh does)",
        p.display()
    );
    p
}

/// A built library by crate stem (panics with the fix when missing).
pub fn library(stem: &str) -> PathBuf {
    let p = profile_dir().join(eventlab_host::build::lib_file_name(stem));
    assert!(
        p.is_file(),
        "{} is missing: run `cargo build --workspace` before the tests (scripts/test.sh does)",
        p.display()
    );
    p
}

/// Runs `eventlab` with `args` in `cwd`, with plugin building disabled unless asked.
pub fn run_eventlab(cwd: &Path, args: &[&str], envs: &[(&str, &str)]) -> Output {
    let mut cmd = Command::new(eventlab_bin());
    cmd.args(args)
        .current_dir(cwd)
        .env("EVENTLAB_NO_BUILD", "1")
        .env_remove("RUST_BACKTRACE");
    for (k, v) in envs {
        cmd.env(k, v);
    }
    cmd.output()
        .unwrap_or_else(|e| panic!("cannot run eventlab: {e}"))
}

/// stdout + stderr as text.
pub fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}
