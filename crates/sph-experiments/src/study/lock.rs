//! One writer per study directory. A process that runs or merges into a directory first
//! creates `DIR/.lock` (atomically: create-new), which names it: pid, host, start time and
//! command, and holds it as a lease: a background thread rewrites the file every
//! [`refresh_period`] with the time of the refresh (`refreshed_unix_s`) and the lease's length
//! (`lease_s`). A second process finds the file and stops at once with a message naming the
//! first, or with `--wait` polls until the directory is free.
//!
//! A lock is stale, and the next process takes it over and says so, when its holder is gone:
//! on this host, its pid is no longer running (a study killed before it could remove its
//! lock), or on any host, its lease has run out (not refreshed for longer than `lease_s`: a
//! task killed on a cluster node that died). So neither `--resume` after a kill nor a task
//! resubmitted on another node waits for a person to remove the file. A lock written before
//! leases existed (no `refreshed_unix_s`) of another host cannot be checked and counts as held.
//!
//! The lease compares the holder's clock, written in the file, with the taker's: hosts that
//! share a study directory are taken to keep their clocks within a fraction of the lease of
//! each other (NTP does, to milliseconds).

use crate::records::json_text;
use serde::{Deserialize, Serialize};
use sph_core::ConfigError;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::{Duration, SystemTime, UNIX_EPOCH};

/// The lock file's name in a study directory.
pub const LOCK_FILE: &str = ".lock";

/// The environment variable that sets the lease's length in whole seconds.
pub const LEASE_ENV: &str = "SPHX_LOCK_LEASE_S";

/// The lease unless [`LEASE_ENV`] names another: 120 s, refreshed every 20 s
/// ([`REFRESHES_PER_LEASE`]). A lock whose holder died is free 2 minutes later, short beside a
/// shard's hours and beside the time a scheduler takes to notice a dead node (Slurm's
/// `SlurmdTimeout` is 300 s by default), so a resubmitted task seldom finds it still held;
/// and a live holder must go six periods without a refresh (a shared file system stalled, the
/// process stopped) before its lock looks stale, while one small file rewritten every 20 s
/// costs nothing.
pub const DEFAULT_LEASE_S: u64 = 120;

/// The longest lease [`LEASE_ENV`] may set: a day.
pub const MAX_LEASE_S: u64 = 86_400;

/// Refreshes in one lease: the holder rewrites the file every `lease / 6`.
pub const REFRESHES_PER_LEASE: u32 = 6;

/// How often a holder of `lease_s` refreshes its lock.
pub fn refresh_period(lease_s: u64) -> Duration {
    Duration::from_secs(lease_s) / REFRESHES_PER_LEASE
}

/// `text` as a lease length: whole seconds from 1 to [`MAX_LEASE_S`].
pub fn parse_lease(text: &str) -> Result<u64, ConfigError> {
    text.trim()
        .parse::<u64>()
        .ok()
        .filter(|s| (1..=MAX_LEASE_S).contains(s))
        .ok_or_else(|| ConfigError {
            field: LEASE_ENV,
            value: text.to_string(),
            allowed: "whole seconds from 1 to 86400 (the study lock's lease; unset: 120)",
        })
}

/// The lease this process holds its locks for: [`LEASE_ENV`] if it is set (and not empty),
/// else [`DEFAULT_LEASE_S`].
pub fn lease_from_env() -> Result<u64, ConfigError> {
    match std::env::var_os(LEASE_ENV).filter(|v| !v.is_empty()) {
        None => Ok(DEFAULT_LEASE_S),
        Some(v) => parse_lease(&v.to_string_lossy()),
    }
}

fn now_s() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_secs())
}

/// Who holds a directory.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Holder {
    pub pid: u32,
    pub host: String,
    /// Seconds since the Unix epoch when it took the lock.
    pub since_unix_s: u64,
    /// Its command line.
    pub command: String,
    /// Seconds since the Unix epoch when it last refreshed the lock; absent in a lock written
    /// before leases existed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub refreshed_unix_s: Option<u64>,
    /// The lease in seconds: the lock is stale once it has gone unrefreshed for longer.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lease_s: Option<u64>,
}

impl Holder {
    /// This process, holding for `lease_s`, refreshed now.
    pub fn current(lease_s: u64) -> Holder {
        let now = now_s();
        Holder {
            pid: std::process::id(),
            host: host_name(),
            since_unix_s: now,
            command: std::env::args().collect::<Vec<_>>().join(" "),
            refreshed_unix_s: Some(now),
            lease_s: Some(lease_s),
        }
    }

    /// The same process's lock, whenever refreshed.
    pub fn same_holder(&self, other: &Holder) -> bool {
        (self.pid, &self.host, self.since_unix_s, &self.command)
            == (other.pid, &other.host, other.since_unix_s, &other.command)
    }

    /// Is its process gone from this host? Only a holder on this host can be checked (by its
    /// pid in `/proc`); elsewhere, or without `/proc`, it is taken to be running.
    fn is_gone_here(&self) -> bool {
        self.host == host_name()
            && Path::new("/proc/self").exists()
            && !Path::new(&format!("/proc/{}", self.pid)).exists()
    }

    /// Seconds since the last refresh at `now_s` and the lease, for a lock that has one.
    fn lease_at(&self, now_s: u64) -> Option<(u64, u64)> {
        Some((now_s.saturating_sub(self.refreshed_unix_s?), self.lease_s?))
    }

    /// Has its lease run out at `now_s` (not refreshed for longer than the lease)? A lock
    /// without a lease never runs out.
    pub fn is_expired_at(&self, now_s: u64) -> bool {
        self.lease_at(now_s).is_some_and(|(age, lease)| age > lease)
    }

    /// Is its holder gone: its process gone from this host, or its lease run out?
    pub fn is_stale(&self) -> bool {
        self.is_gone_here() || self.is_expired_at(now_s())
    }

    /// Why a stale lock was taken over.
    pub fn why_stale(&self) -> String {
        match self.lease_at(now_s()) {
            Some((age, lease)) if age > lease => {
                format!("whose lease of {lease} s ran out (last refreshed {age} s ago)")
            }
            _ => "which is no longer running".to_string(),
        }
    }

    fn describe(&self) -> String {
        let now = now_s();
        let held = format!(
            "pid {} on host {} (for {} s: {}",
            self.pid,
            self.host,
            now.saturating_sub(self.since_unix_s),
            self.command
        );
        match self.lease_at(now) {
            Some((age, lease)) if age > lease => format!(
                "{held}; last refreshed {age} s ago, its lease of {lease} s ran out {} s ago)",
                age - lease
            ),
            Some((age, lease)) => format!(
                "{held}; last refreshed {age} s ago, its lease of {lease} s runs out in {} s \
                 unless refreshed)",
                lease - age
            ),
            None => format!("{held}; a lock without a lease)"),
        }
    }

    /// What to do about a lock that holds.
    fn advice(&self, dir: &Path) -> String {
        match self.lease_at(now_s()) {
            Some(_) => "if it is gone, the lock is free once its lease runs out".to_string(),
            None => format!("if it is gone, remove {}", dir.join(LOCK_FILE).display()),
        }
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
    "study directory {} is in use by {}; wait for it with --wait, or stop that process ({})",
    dir.display(),
    holder.describe(),
    holder.advice(dir)
)]
pub struct InUse {
    pub dir: PathBuf,
    pub holder: Holder,
}

/// A held directory, refreshed by a background thread while it lives; dropping it stops and
/// joins the thread, then removes the lock (if it is still this process's).
#[derive(Debug)]
pub struct DirLock {
    path: PathBuf,
    holder: Holder,
    /// A stale lock this one replaced.
    pub took_over: Option<Holder>,
    /// Dropped to tell the refresher to stop.
    stop: Option<mpsc::Sender<()>>,
    refresher: Option<std::thread::JoinHandle<()>>,
}

impl DirLock {
    /// The lock file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// "DIR: took over the lock of pid P on H, which ...", if a stale lock was replaced.
    pub fn took_over_message(&self) -> Option<String> {
        let h = self.took_over.as_ref()?;
        Some(format!(
            "{}: took over the lock of pid {} on {}, {}",
            self.path.parent().unwrap_or(&self.path).display(),
            h.pid,
            h.host,
            h.why_stale()
        ))
    }
}

impl Drop for DirLock {
    fn drop(&mut self) {
        drop(self.stop.take());
        if let Some(t) = self.refresher.take() {
            let _ = t.join();
        }
        if read_holder(&self.path).is_some_and(|h| h.same_holder(&self.holder)) {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

fn read_holder(path: &Path) -> Option<Holder> {
    let text = std::fs::read_to_string(path).ok()?;
    serde_json::from_str(&text).ok()
}

/// Rewrite the lock at `path` with `me` refreshed now, through a file of this process's own
/// and a rename (a reader sees the old lock or the new one), if the lock is still `me`'s.
/// Between the look and the rename a taker could replace the lock only if it had found `me`'s
/// lease run out, which a holder that refreshes every sixth of its lease does not let happen.
/// Returns the lock found there when it is another's.
fn refresh(path: &Path, me: &mut Holder) -> Option<Holder> {
    match read_holder(path) {
        Some(h) if h.same_holder(me) => {}
        // Gone (set aside by a taker, which puts it back if it was not the one it judged) or
        // being written: left alone, looked at again next time.
        None => return None,
        Some(other) => return Some(other),
    }
    me.refreshed_unix_s = Some(now_s());
    let Ok(text) = json_text(me) else {
        return None;
    };
    let tmp = path.with_file_name(format!("{LOCK_FILE}.refresh-{}", me.pid));
    let written = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(text.as_bytes())?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if written.is_err() {
        // A refresh that failed (a full disk, a file system gone for a moment) is tried again
        // at the next period; the lease allows for several.
        let _ = std::fs::remove_file(&tmp);
    }
    None
}

/// Refresh `me`'s lock at `path` every [`refresh_period`] until `stop` is dropped. If another
/// process has replaced it (this one's lease ran out, seen from there: the process was stopped
/// or the file system unreachable for longer than the lease), it says so once and leaves that
/// lock alone.
fn refresh_until_stopped(path: PathBuf, mut me: Holder, lease_s: u64, stop: mpsc::Receiver<()>) {
    let period = refresh_period(lease_s);
    let mut told = false;
    while let Err(mpsc::RecvTimeoutError::Timeout) = stop.recv_timeout(period) {
        if let Some(other) = refresh(&path, &mut me) {
            if !told {
                eprintln!(
                    "sphx: {}: this process's lock was taken over by {} (its lease of {lease_s} s \
                     ran out, seen from there); two processes may now write to the directory",
                    path.parent().unwrap_or(&path).display(),
                    other.describe()
                );
                told = true;
            }
        }
    }
}

/// How long a waiting process sleeps between looks.
const POLL: Duration = Duration::from_millis(500);

/// Take `dir` (created if missing) for this process, with the lease of [`lease_from_env`]
/// (an invalid [`LEASE_ENV`] is a [`ConfigError`], before anything is created). Held by a
/// running process: an [`InUse`] error, or with `wait` a poll until it is free (`waiting` is
/// told once whom it waits for). A stale lock is taken over. A lock file that cannot be read as
/// one (cut short as it was written) counts as held for a few seconds, then as stale.
pub fn acquire(dir: &Path, wait: bool, waiting: &dyn Fn(&str)) -> anyhow::Result<DirLock> {
    let lease_s = lease_from_env()?;
    acquire_with_lease(dir, wait, waiting, lease_s)
}

/// [`acquire`] with a lease of `lease_s` seconds (from 1 to [`MAX_LEASE_S`]).
pub fn acquire_with_lease(
    dir: &Path,
    wait: bool,
    waiting: &dyn Fn(&str),
    lease_s: u64,
) -> anyhow::Result<DirLock> {
    let lease_s = parse_lease(&lease_s.to_string())?;
    std::fs::create_dir_all(dir)?;
    let path = dir.join(LOCK_FILE);
    let me = Holder::current(lease_s);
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
                let (stop, stopped) = mpsc::channel();
                let refresher = {
                    let (path, me) = (path.clone(), me.clone());
                    std::thread::Builder::new()
                        .name("sphx-lock-lease".to_string())
                        .spawn(move || refresh_until_stopped(path, me, lease_s, stopped))
                };
                let refresher = match refresher {
                    Ok(t) => t,
                    Err(e) => {
                        let _ = std::fs::remove_file(&path);
                        return Err(anyhow::Error::new(e)
                            .context(format!("refreshing the lock of {}", dir.display())));
                    }
                };
                return Ok(DirLock {
                    path,
                    holder: me,
                    took_over,
                    stop: Some(stop),
                    refresher: Some(refresher),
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
                // only if it is still the stale one (the same refresh too), since another taker
                // may have replaced it, or its holder refreshed it, since it was read; the loop
                // then creates the lock anew.
                let aside = dir.join(format!("{LOCK_FILE}.stale-{}", me.pid));
                if std::fs::rename(&path, &aside).is_ok() {
                    if read_holder(&aside).is_some_and(|a| a == h) {
                        took_over = Some(h);
                    } else {
                        // A live lock: put back (a link does not overwrite).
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
