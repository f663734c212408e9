//! One run as a child process: its own process group, its output in a log, a timeout.
//!
//! Why a process per run: a method that segfaults, aborts, hangs or is killed by the
//! out-of-memory killer takes down only its own process; the batch records it as failed with
//! the log and goes on. The child leads its own process group so that a timeout or a
//! cancelled batch kills the method's own helpers too, and it gets SIGKILL when the batch
//! process dies (PR_SET_PDEATHSIG), so even a kill -9 of the batch leaves no orphan writing
//! into the results.

use std::io::Write;
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use crate::error::BatchError;

/// How long a child may take to exit after SIGTERM before it gets SIGKILL.
const GRACE: Duration = Duration::from_secs(5);
/// How often a running child is polled.
const POLL: Duration = Duration::from_millis(25);

/// How a child ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ChildOutcome {
    /// It exited with this code.
    Exited(i32),
    /// A signal killed it (SIGKILL without a timeout is usually the out-of-memory killer).
    Signalled(i32),
    /// It ran past the timeout and was killed.
    TimedOut(Duration),
    /// The batch was interrupted and killed it.
    Cancelled,
    /// It could not be started.
    SpawnFailed(String),
}

impl ChildOutcome {
    /// Exit code 0.
    pub fn is_ok(&self) -> bool {
        *self == ChildOutcome::Exited(0)
    }

    /// One sentence for summaries and logs.
    pub fn describe(&self) -> String {
        match self {
            ChildOutcome::Exited(c) => format!("exited with code {c}"),
            ChildOutcome::Signalled(s) => {
                let hint = match *s {
                    libc::SIGKILL => " (SIGKILL: out of memory, or killed from outside)",
                    libc::SIGSEGV => " (SIGSEGV: the method crashed)",
                    libc::SIGABRT => " (SIGABRT: the method aborted)",
                    _ => "",
                };
                format!("killed by signal {s}{hint}")
            }
            ChildOutcome::TimedOut(d) => {
                format!("timed out after {} s and was killed", d.as_secs())
            }
            ChildOutcome::Cancelled => "interrupted (the batch was stopped)".into(),
            ChildOutcome::SpawnFailed(e) => format!("could not start: {e}"),
        }
    }
}

/// Runs `program args...` with stdout and stderr appended to `log` (created afresh with a
/// header), killing its process group after `timeout` or when `cancel()` turns true.
pub fn run_child(
    program: &Path,
    args: &[String],
    log: &Path,
    timeout: Option<Duration>,
    cancel: &dyn Fn() -> bool,
) -> Result<ChildOutcome, BatchError> {
    if let Some(dir) = log.parent() {
        std::fs::create_dir_all(dir).map_err(|e| BatchError::io("cannot create", dir, e))?;
    }
    let mut file =
        std::fs::File::create(log).map_err(|e| BatchError::io("cannot create", log, e))?;
    let started = eventlab_results::utc_rfc3339(std::time::SystemTime::now());
    let line = std::iter::once(program.display().to_string())
        .chain(args.iter().cloned())
        .map(|a| crate::slurm::shell_quote(&a))
        .collect::<Vec<_>>()
        .join(" ");
    let _ = writeln!(file, "# eventlab batch: {line}\n# started {started}");
    let out = file
        .try_clone()
        .map_err(|e| BatchError::io("cannot open", log, e))?;
    let err = file
        .try_clone()
        .map_err(|e| BatchError::io("cannot open", log, e))?;
    let mut cmd = Command::new(program);
    cmd.args(args)
        .stdin(Stdio::null())
        .stdout(out)
        .stderr(err)
        .process_group(0);
    let parent = std::process::id() as libc::pid_t;
    // SAFETY: only async-signal-safe calls (prctl, getppid, _exit) between fork and exec.
    unsafe {
        cmd.pre_exec(move || {
            if libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            // The batch died between fork and prctl: do not run unsupervised.
            if libc::getppid() != parent {
                libc::_exit(1);
            }
            Ok(())
        });
    }
    let start = Instant::now();
    let mut child = match cmd.spawn() {
        Ok(c) => c,
        Err(e) => {
            let outcome = ChildOutcome::SpawnFailed(format!("{}: {e}", program.display()));
            let _ = writeln!(file, "# outcome: {}", outcome.describe());
            return Ok(outcome);
        }
    };
    let pgid = child.id() as libc::pid_t;
    let mut stop: Option<(ChildOutcome, Instant)> = None;
    let status = loop {
        match child.try_wait() {
            Ok(Some(s)) => break Some(s),
            Ok(None) => {}
            Err(_) => break None,
        }
        if stop.is_none() {
            let why = if cancel() {
                Some(ChildOutcome::Cancelled)
            } else {
                timeout
                    .filter(|t| start.elapsed() >= *t)
                    .map(ChildOutcome::TimedOut)
            };
            if let Some(why) = why {
                kill_group(pgid, libc::SIGTERM);
                stop = Some((why, Instant::now()));
            }
        } else if let Some((_, at)) = &stop {
            if at.elapsed() >= GRACE {
                kill_group(pgid, libc::SIGKILL);
            }
        }
        std::thread::sleep(POLL);
    };
    // Helpers the method left behind in its group go too.
    kill_group(pgid, libc::SIGKILL);
    let outcome = match (stop, status) {
        (Some((why, _)), _) => why,
        (None, Some(s)) => match (s.code(), s.signal()) {
            (Some(c), _) => ChildOutcome::Exited(c),
            (None, Some(sig)) => ChildOutcome::Signalled(sig),
            (None, None) => ChildOutcome::Exited(-1),
        },
        (None, None) => ChildOutcome::SpawnFailed("lost track of the child process".into()),
    };
    let _ = writeln!(
        file,
        "# outcome after {:.1} s: {}",
        start.elapsed().as_secs_f64(),
        outcome.describe()
    );
    Ok(outcome)
}

fn kill_group(pgid: libc::pid_t, sig: libc::c_int) {
    // SAFETY: plain syscall; an absent group gives ESRCH, which is fine.
    unsafe {
        libc::killpg(pgid, sig);
    }
}
