//! Running an external method: an argv vector (never a shell), its own process group, a
//! timeout, and its output captured into the run's log.

use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use eventlab_plugin_api::types::ExecSpec;

/// Why a method process failed.
#[derive(Debug, thiserror::Error)]
pub enum ExecError {
    /// It could not start.
    #[error("cannot start {program}: {source}")]
    Spawn {
        /// Program.
        program: String,
        /// Cause.
        source: std::io::Error,
    },
    /// It exited unsuccessfully.
    #[error("{program} exited with {status}; its output is in {log}")]
    Failed {
        /// Program.
        program: String,
        /// Exit status.
        status: String,
        /// Log file.
        log: String,
    },
    /// It ran too long.
    #[error("{program} ran longer than {timeout_s} s and was killed; its output is in {log}")]
    Timeout {
        /// Program.
        program: String,
        /// Limit.
        timeout_s: u64,
        /// Log file.
        log: String,
    },
}

/// Runs `spec` to completion (or kills its process group at the timeout).
pub fn run_process(spec: &ExecSpec, log: &Path, default_timeout_s: u64) -> Result<(), ExecError> {
    let log_s = log.display().to_string();
    let spawn_err = |e| ExecError::Spawn {
        program: spec.program.clone(),
        source: e,
    };
    let out = std::fs::File::create(log).map_err(spawn_err)?;
    let err_out = out.try_clone().map_err(spawn_err)?;
    let mut cmd = Command::new(&spec.program);
    cmd.args(&spec.args)
        .current_dir(&spec.cwd)
        .stdin(Stdio::null())
        .stdout(out)
        .stderr(err_out)
        .process_group(0);
    for (k, v) in &spec.env {
        cmd.env(k, v);
    }
    let mut child = cmd.spawn().map_err(spawn_err)?;
    let timeout = Duration::from_secs(spec.timeout_s.unwrap_or(default_timeout_s));
    let start = Instant::now();
    loop {
        match child.try_wait() {
            Ok(Some(status)) if status.success() => return Ok(()),
            Ok(Some(status)) => {
                return Err(ExecError::Failed {
                    program: spec.program.clone(),
                    status: status.to_string(),
                    log: log_s,
                })
            }
            Ok(None) if start.elapsed() > timeout => {
                // Kill the whole group: methods often start helpers of their own.
                let pgid = child.id() as i32;
                let _ = Command::new("kill")
                    .args(["-KILL", &format!("-{pgid}")])
                    .status();
                let _ = child.kill();
                let _ = child.wait();
                return Err(ExecError::Timeout {
                    program: spec.program.clone(),
                    timeout_s: timeout.as_secs(),
                    log: log_s,
                });
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(50)),
            Err(e) => {
                return Err(ExecError::Spawn {
                    program: spec.program.clone(),
                    source: e,
                })
            }
        }
    }
}
