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
                // The child leads its group (process_group(0)), so its pid is the group id.
                if let Some(pgid) = i32::try_from(child.id())
                    .ok()
                    .and_then(rustix::process::Pid::from_raw)
                {
                    let _ =
                        rustix::process::kill_process_group(pgid, rustix::process::Signal::KILL);
                }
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

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(dir: &Path, script: &str, timeout_s: Option<u64>) -> ExecSpec {
        ExecSpec {
            program: "sh".into(),
            args: vec!["-c".into(), script.into()],
            env: vec![("EVENTLAB_TEST".into(), "1".into())],
            cwd: dir.to_path_buf(),
            timeout_s,
        }
    }

    /// Whether `pid` still runs (gone, or a zombie waiting for its reaper, counts as not).
    fn alive(pid: u32) -> bool {
        std::fs::read_to_string(format!("/proc/{pid}/stat"))
            .map(|s| {
                let state = s.rsplit(')').next().unwrap_or("").trim_start();
                !state.starts_with('Z')
            })
            .unwrap_or(false)
    }

    #[test]
    fn output_goes_to_the_log_and_failures_name_it() {
        let dir = tempfile::tempdir().unwrap();
        let log = dir.path().join("method.log");
        run_process(
            &spec(dir.path(), "echo out $EVENTLAB_TEST; echo err >&2", None),
            &log,
            10,
        )
        .unwrap();
        let text = std::fs::read_to_string(&log).unwrap();
        assert!(text.contains("out 1") && text.contains("err"), "{text}");
        let e = run_process(&spec(dir.path(), "exit 3", None), &log, 10).unwrap_err();
        assert!(matches!(e, ExecError::Failed { .. }), "{e}");
        assert!(e.to_string().contains("method.log"), "{e}");
        let e = run_process(
            &ExecSpec {
                program: "/no/such/program".into(),
                ..spec(dir.path(), "", None)
            },
            &log,
            10,
        )
        .unwrap_err();
        assert!(e.to_string().contains("/no/such/program"), "{e}");
    }

    #[test]
    fn a_timeout_kills_the_whole_process_group() {
        let dir = tempfile::tempdir().unwrap();
        let log = dir.path().join("method.log");
        // The method starts a helper of its own and both outlive the limit.
        let script = "sleep 60 & echo $! > helper.pid; sleep 60";
        let e = run_process(&spec(dir.path(), script, Some(1)), &log, 600).unwrap_err();
        assert!(matches!(e, ExecError::Timeout { timeout_s: 1, .. }), "{e}");
        let helper: u32 = std::fs::read_to_string(dir.path().join("helper.pid"))
            .unwrap()
            .trim()
            .parse()
            .unwrap();
        let deadline = Instant::now() + Duration::from_secs(5);
        while alive(helper) && Instant::now() < deadline {
            std::thread::sleep(Duration::from_millis(20));
        }
        assert!(
            !alive(helper),
            "the helper process {helper} survived the timeout"
        );
    }
}
