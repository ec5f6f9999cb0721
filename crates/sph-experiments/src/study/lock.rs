//! One writer per study directory. A process that runs or merges into a directory first
//! creates `DIR/.lock` (atomically: create-new), which names it: pid, host, start time and
//! command. A second process finds the file and stops at once with a message naming the first,
//! or with `--wait` polls until the directory is free. A lock whose process is gone (same host,
//! no such pid: a study killed before it could remove its lock) is stale: the next process
//! takes it over and says so, so that `--resume` after a kill is never blocked. A lock of
//! another host cannot be checked and counts as held.

use crate::records::json_text;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

/// The lock file's name in a study directory.
pub const LOCK_FILE: &str = ".lock";

/// Who holds a directory.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Holder {
    pub pid: u32,
    pub host: String,
    /// Seconds since the Unix epoch when it took the lock.
    pub since_unix_s: u64,
    /// Its command line.
    pub command: String,
}

impl Holder {
    /// This process.
    pub fn current() -> Holder {
        Holder {
            pid: std::process::id(),
            host: host_name(),
            since_unix_s: SystemTime::now()
                .duration_since(UNIX_EPOCH)
                .map_or(0, |d| d.as_secs()),
            command: std::env::args().collect::<Vec<_>>().join(" "),
        }
    }

    /// Is its process gone? Only a holder on this host can be checked (by its pid in
    /// `/proc`); elsewhere, or without `/proc`, it is taken to be running.
    pub fn is_stale(&self) -> bool {
        self.host == host_name()
            && Path::new("/proc/self").exists()
            && !Path::new(&format!("/proc/{}", self.pid)).exists()
    }

    fn describe(&self) -> String {
        let age = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0, |d| d.as_secs())
            .saturating_sub(self.since_unix_s);
        format!(
            "pid {} on host {} (for {age} s: {})",
            self.pid, self.host, self.command
        )
    }
}

/// This machine's name: the kernel's, else `$HOSTNAME`, else "unknown".
pub fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_else(|| "unknown".to_string())
}

/// The directory is another process's.
#[derive(Debug, thiserror::Error)]
#[error(
    "study directory {} is in use by {}; wait for it with --wait, or stop that process (if it is \
     gone, remove {})",
    dir.display(),
    holder.describe(),
    dir.join(LOCK_FILE).display()
)]
pub struct InUse {
    pub dir: PathBuf,
    pub holder: Holder,
}

/// A held directory; dropping it removes the lock (if it is still this process's).
#[derive(Debug)]
pub struct DirLock {
    path: PathBuf,
    holder: Holder,
    /// A stale lock this one replaced.
    pub took_over: Option<Holder>,
}

impl Drop for DirLock {
    fn drop(&mut self) {
        if read_holder(&self.path).is_some_and(|h| h == self.holder) {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

fn read_holder(path: &Path) -> Option<Holder> {
    let text = std::fs::read_to_string(path).ok()?;
    serde_json::from_str(&text).ok()
}

/// How long a waiting process sleeps between looks.
const POLL: Duration = Duration::from_millis(500);

/// Take `dir` (created if missing) for this process. Held by a running process: an [`InUse`]
/// error, or with `wait` a poll until it is free (`waiting` is told once whom it waits for).
/// A stale lock is taken over. A lock file that cannot be read as one (cut short as it was
/// written) counts as held for a few seconds, then as stale.
pub fn acquire(dir: &Path, wait: bool, waiting: &dyn Fn(&str)) -> anyhow::Result<DirLock> {
    std::fs::create_dir_all(dir)?;
    let path = dir.join(LOCK_FILE);
    let me = Holder::current();
    let text = json_text(&me)?;
    let mut told = false;
    let mut unreadable_since: Option<std::time::Instant> = None;
    let mut took_over = None;
    loop {
        match std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&path)
        {
            Ok(mut f) => {
                f.write_all(text.as_bytes())?;
                f.sync_all()?;
                return Ok(DirLock {
                    path,
                    holder: me,
                    took_over,
                });
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
            Err(e) => {
                return Err(anyhow::Error::new(e).context(format!("locking {}", dir.display())))
            }
        }
        match read_holder(&path) {
            Some(h) if h.is_stale() => {
                // Gone: its lock is set aside under a name of this process's own and removed
                // only if it is still the stale one, since another taker may have replaced it
                // since it was read; the loop then creates the lock anew.
                let aside = dir.join(format!("{LOCK_FILE}.stale-{}", me.pid));
                if std::fs::rename(&path, &aside).is_ok() {
                    if read_holder(&aside).is_some_and(|a| a == h) {
                        took_over = Some(h);
                    } else {
                        // Another taker's live lock: put back (a link does not overwrite).
                        let _ = std::fs::hard_link(&aside, &path);
                    }
                    let _ = std::fs::remove_file(&aside);
                }
                continue;
            }
            Some(h) => {
                unreadable_since = None;
                if !wait {
                    return Err(InUse {
                        dir: dir.to_path_buf(),
                        holder: h,
                    }
                    .into());
                }
                if !told {
                    waiting(&format!(
                        "{}: waiting for {} to finish",
                        dir.display(),
                        h.describe()
                    ));
                    told = true;
                }
            }
            None => {
                // Being written, or left half-written by a crash.
                let since = *unreadable_since.get_or_insert_with(std::time::Instant::now);
                if since.elapsed() > Duration::from_secs(5) {
                    let _ = std::fs::remove_file(&path);
                    continue;
                }
            }
        }
        std::thread::sleep(POLL);
    }
}
