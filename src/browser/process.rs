//! A browser's processes (and Firefox's X server): started in a process group of their own, so
//! stopping one stops every process it started (Chromium's GPU and renderer processes, Firefox's
//! content processes), with its stderr collected line by line; and the fresh profile folder each
//! browser starts with.

use anyhow::{Context, Result};
use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::{Child, ChildStdout, Command, ExitStatus, Stdio};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

const SIGKILL: i32 = 9;
const SIGTERM: i32 = 15;
const PR_SET_PDEATHSIG: i32 = 1;

// std links the C library already, and has no call for a process group or a parent's death.
extern "C" {
    /// kill(2).
    fn kill(pid: i32, sig: i32) -> i32;
    /// prctl(2), Linux.
    fn prctl(option: i32, ...) -> i32;
}

/// A started process group: its leader, and what the group writes to the leader's stderr.
pub struct Process {
    child: Child,
    /// How long it may take to end on SIGTERM before SIGKILL; zero: SIGKILL at once.
    grace: Duration,
    stderr: Arc<Mutex<Vec<String>>>,
    reader: Option<JoinHandle<()>>,
    /// Whether the group has been signalled and the leader waited for.
    stopped: bool,
}

impl Process {
    /// Spawn `cmd` as the leader of a new process group, stdin closed and stderr collected;
    /// `name` says what failed to start (its stdout is whatever `cmd` set). Stopping it gives it
    /// `grace` to end on SIGTERM (zero: SIGKILL at once). Outside portloss's group a Ctrl-C no
    /// longer reaches it, so the leader also gets that signal when portloss dies without
    /// stopping it (a browser's own processes end with it: they lose their parent).
    pub fn spawn(cmd: &mut Command, name: &str, grace: Duration) -> Result<Process> {
        use std::os::unix::process::CommandExt;
        let on_death = if grace.is_zero() { SIGKILL } else { SIGTERM };
        // SAFETY: between fork and exec the closure makes one system call (async-signal-safe),
        // touching no memory of the parent.
        let cmd = unsafe {
            cmd.pre_exec(move || {
                prctl(PR_SET_PDEATHSIG, on_death as std::ffi::c_ulong);
                Ok(())
            })
        };
        let mut child = cmd
            .stdin(Stdio::null())
            .stderr(Stdio::piped())
            .process_group(0)
            .spawn()
            .with_context(|| format!("cannot start {name}"))?;
        let stderr = Arc::new(Mutex::new(Vec::new()));
        let pipe = child.stderr.take().expect("stderr is piped");
        let lines = stderr.clone();
        let reader = std::thread::spawn(move || {
            for line in BufReader::new(pipe).lines().map_while(|l| l.ok()) {
                lines.lock().expect("stderr lines").push(line);
            }
        });
        Ok(Process {
            child,
            grace,
            stderr,
            reader: Some(reader),
            stopped: false,
        })
    }

    /// The leader's stdout, where `cmd` piped it (once).
    pub fn take_stdout(&mut self) -> Option<ChildStdout> {
        self.child.stdout.take()
    }

    /// Whether the leader has exited.
    pub fn exited(&mut self) -> Option<ExitStatus> {
        self.child.try_wait().ok().flatten()
    }

    /// Stop the group (SIGTERM, then SIGKILL for what is left after its grace; straight
    /// SIGKILL for none) and return everything written to stderr.
    pub fn stop(&mut self) -> Vec<String> {
        self.signal_and_wait();
        if let Some(r) = self.reader.take() {
            // The pipe closes when the last process of the group holding it has died.
            r.join().ok();
        }
        std::mem::take(&mut *self.stderr.lock().expect("stderr lines"))
    }

    fn signal_and_wait(&mut self) {
        let grace = self.grace;
        if self.stopped {
            return;
        }
        self.stopped = true;
        let group = -(self.child.id() as i32);
        if !grace.is_zero() {
            // SAFETY: kill(2) with a process group id and a signal number; no memory involved.
            unsafe { kill(group, SIGTERM) };
            let start = Instant::now();
            while start.elapsed() < grace {
                if self.exited().is_some() {
                    break;
                }
                std::thread::sleep(Duration::from_millis(20));
            }
        }
        // What is left of the group, the leader included when it did not end on SIGTERM.
        // SAFETY: as above.
        unsafe { kill(group, SIGKILL) };
        self.child.wait().ok();
    }
}

impl Drop for Process {
    fn drop(&mut self) {
        self.signal_and_wait();
    }
}

/// A new, empty folder in the temporary folder for `browser`'s profile
/// (`portloss-<browser>-<pid>-<nanos>`).
pub fn fresh_profile_dir(browser: &str) -> Result<PathBuf> {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos())
        .unwrap_or(0);
    let dir =
        std::env::temp_dir().join(format!("portloss-{browser}-{}-{nanos}", std::process::id()));
    std::fs::create_dir_all(&dir)
        .with_context(|| format!("cannot create {browser}'s profile folder {}", dir.display()))?;
    Ok(dir)
}

/// Remove a profile folder; a browser's last processes may still be writing to it for a moment
/// after they were killed.
pub fn remove_profile_dir(dir: &std::path::Path) {
    for _ in 0..20 {
        if std::fs::remove_dir_all(dir).is_ok() || !dir.exists() {
            break;
        }
        std::thread::sleep(Duration::from_millis(100));
    }
}

/// The first of `names` found in PATH, trying every folder for a name before the next name.
pub fn find_in_path(names: &[&str]) -> Option<PathBuf> {
    let path = std::env::var_os("PATH").unwrap_or_default();
    names.iter().find_map(|name| {
        std::env::split_paths(&path)
            .map(|dir| dir.join(name))
            .find(|candidate| candidate.is_file())
    })
}

/// The first line `exe --version` prints (e.g. `Mozilla Firefox 153.9.0esr`).
pub fn version(exe: &std::path::Path) -> Result<String> {
    let out = Command::new(exe)
        .arg("--version")
        .stdin(Stdio::null())
        .stderr(Stdio::null())
        .output()
        .with_context(|| format!("cannot run {} --version", exe.display()))?;
    let text = String::from_utf8_lossy(&out.stdout);
    match text.lines().map(str::trim).find(|l| !l.is_empty()) {
        Some(line) if out.status.success() => Ok(line.to_string()),
        _ => anyhow::bail!(
            "{} --version printed no version ({})",
            exe.display(),
            out.status
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stopping_a_group_stops_the_processes_it_started() {
        // A shell that starts a grandchild which would outlive it, then waits.
        let dir = tempfile::tempdir().unwrap();
        let pidfile = dir.path().join("pid");
        let script = format!(
            "sleep 300 & echo $! > {}; echo started >&2; wait",
            pidfile.display()
        );
        let mut p = Process::spawn(
            Command::new("sh").args(["-c", &script]),
            "sh",
            Duration::from_millis(500),
        )
        .unwrap();
        let start = Instant::now();
        while !pidfile.is_file() || std::fs::read_to_string(&pidfile).unwrap().trim().is_empty() {
            assert!(start.elapsed() < Duration::from_secs(10), "no grandchild");
            std::thread::sleep(Duration::from_millis(20));
        }
        let grandchild: u32 = std::fs::read_to_string(&pidfile)
            .unwrap()
            .trim()
            .parse()
            .unwrap();
        let lines = p.stop();
        assert_eq!(lines, ["started"]);
        // The grandchild is gone (or a zombie awaiting init) soon after its group was killed:
        // a killed process may still be exiting when kill(2) returns.
        let running = || {
            let state =
                std::fs::read_to_string(format!("/proc/{grandchild}/stat")).unwrap_or_default();
            state
                .rsplit(") ")
                .next()
                .is_some_and(|rest| !rest.is_empty() && !rest.starts_with('Z'))
        };
        let start = Instant::now();
        while running() && start.elapsed() < Duration::from_secs(10) {
            std::thread::sleep(Duration::from_millis(20));
        }
        assert!(!running(), "the grandchild {grandchild} still runs");
    }

    #[test]
    fn version_names_what_printed_none() {
        let e = version(std::path::Path::new("/bin/false"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("/bin/false") && e.contains("no version"), "{e}");
    }
}
