//! One writer per study directory: a second `sphx study` on a directory in use stops at once
//! naming the first (or waits with `--wait`); a lock left by a killed process is stale and
//! does not block `--resume`; a lock is a lease its holder refreshes, and one of any host whose
//! lease ran out is taken over, while one of another host refreshed in time, or written before
//! leases existed, holds.

use crate::cli::s;
use crate::study::quick_study;
use sph_experiments::cli::try_main_with;
use sph_experiments::study::lock::{acquire_with_lease, LEASE_ENV};
use sph_experiments::study::{acquire, Holder, InUse, LOCK_FILE};
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn quick() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../experiments/quick.toml")
}

fn study(args: &[&str]) -> Result<(), sph_experiments::cli::Failure> {
    try_main_with(
        ["sphx", "study", s(&quick())]
            .iter()
            .chain(args)
            .map(OsString::from),
    )
}

/// A finished copy of the quick study (its definition and records): `--resume` runs nothing.
fn finished_copy(to: &Path) {
    let from = quick_study();
    std::fs::create_dir_all(to.join("members")).unwrap();
    for f in ["study.json", "sessions.json"] {
        std::fs::copy(from.join(f), to.join(f)).unwrap();
    }
    for e in std::fs::read_dir(from.join("members")).unwrap() {
        let p = e.unwrap().path();
        std::fs::copy(&p, to.join("members").join(p.file_name().unwrap())).unwrap();
    }
}

/// A lock without a lease, as written before leases existed.
fn write_lock(dir: &Path, pid: u32, host: &str) {
    let h = Holder {
        pid,
        host: host.to_string(),
        since_unix_s: 0,
        command: "sphx study (killed)".to_string(),
        refreshed_unix_s: None,
        lease_s: None,
    };
    std::fs::write(dir.join(LOCK_FILE), serde_json::to_string(&h).unwrap()).unwrap();
}

fn now_s() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap()
        .as_secs()
}

/// A lock of pid 1 on another host with a lease of `lease_s`, last refreshed `age_s` ago.
fn lease_of_another_host(lease_s: u64, age_s: u64) -> Holder {
    Holder {
        pid: 1,
        host: "another-host.example".to_string(),
        // Taken long ago: the lease is counted from the last refresh, not from the start.
        since_unix_s: now_s() - 100_000,
        command: "sphx study (on a node)".to_string(),
        refreshed_unix_s: Some(now_s() - age_s),
        lease_s: Some(lease_s),
    }
}

fn read_lock(dir: &Path) -> Holder {
    serde_json::from_str(&std::fs::read_to_string(dir.join(LOCK_FILE)).unwrap()).unwrap()
}

#[test]
fn a_second_writer_stops_at_once_naming_the_first() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("study");
    let held = acquire(&dir, false, &|_| {}).unwrap();
    let started = Instant::now();
    let f = study(&["--out", s(&dir), "--quiet"]).expect_err("the directory is in use");
    assert!(
        started.elapsed() < Duration::from_secs(5),
        "it did not stop at once"
    );
    assert_eq!(f.code, 1, "{}", f.message);
    let pid = format!("pid {}", std::process::id());
    assert!(
        f.message.contains("in use") && f.message.contains(&pid) && f.message.contains("--wait"),
        "{}",
        f.message
    );
    // Nothing ran and nothing was written beside the lock.
    assert!(!dir.join("members").exists() && !dir.join("study.json").exists());
    // The library says the same to a second taker, and the first one's lock is untouched.
    let err = acquire(&dir, false, &|_| {}).unwrap_err();
    let in_use = err.downcast_ref::<InUse>().expect("an InUse refusal");
    assert_eq!(in_use.holder.pid, std::process::id());
    drop(held);
    assert!(
        !dir.join(LOCK_FILE).exists(),
        "the lock outlived its holder"
    );
    acquire(&dir, false, &|_| {}).expect("free once the first is done");
}

#[test]
fn a_lock_left_by_a_killed_process_does_not_block_resume() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("study");
    finished_copy(&dir);
    // The pid of a process that is gone: a child killed and reaped.
    let mut child = std::process::Command::new("sleep")
        .arg("30")
        .spawn()
        .unwrap();
    let pid = child.id();
    child.kill().unwrap();
    child.wait().unwrap();
    write_lock(&dir, pid, &sph_experiments::study::lock::host_name());
    study(&["--out", s(&dir), "--resume", "--quiet"]).expect("a stale lock is taken over");
    assert!(!dir.join(LOCK_FILE).exists(), "the lock was left behind");
    let took = acquire(&dir, false, &|_| {}).unwrap();
    assert!(took.took_over.is_none());
    drop(took);
    write_lock(&dir, pid, &sph_experiments::study::lock::host_name());
    let took = acquire(&dir, false, &|_| {}).unwrap();
    assert_eq!(took.took_over.as_ref().map(|h| h.pid), Some(pid));
}

#[test]
fn a_lock_of_another_host_holds_and_wait_waits_for_a_live_one() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("study");
    std::fs::create_dir_all(&dir).unwrap();
    write_lock(&dir, 1, "another-host.example");
    let err = acquire(&dir, false, &|_| {}).unwrap_err();
    assert!(err.to_string().contains("another-host.example"), "{err}");
    std::fs::remove_file(dir.join(LOCK_FILE)).unwrap();
    // A live holder that lets go after 1 s: a waiting taker gets the directory then.
    let held = acquire(&dir, false, &|_| {}).unwrap();
    let releaser = std::thread::spawn(move || {
        std::thread::sleep(Duration::from_secs(1));
        drop(held);
    });
    let told = std::sync::Mutex::new(Vec::new());
    let started = Instant::now();
    let lock = acquire(&dir, true, &|m| told.lock().unwrap().push(m.to_string())).unwrap();
    assert!(started.elapsed() >= Duration::from_millis(900));
    releaser.join().unwrap();
    let told = told.into_inner().unwrap();
    assert_eq!(told.len(), 1, "{told:?}");
    assert!(told[0].contains("waiting for pid"), "{told:?}");
    drop(lock);
}

/// Run as a child process by [`a_stale_lock_goes_to_one_of_several_takers`]: take the lock of
/// `$SPHX_LOCK_DIR` without waiting and leave a file saying whether it was got or refused,
/// holding a lock got for 1.5 s.
#[test]
#[ignore = "run as a child process by a_stale_lock_goes_to_one_of_several_takers"]
fn child_takes_the_lock() {
    let Some(dir) = std::env::var_os("SPHX_LOCK_DIR").map(PathBuf::from) else {
        return;
    };
    let pid = std::process::id();
    match acquire(&dir, false, &|_| {}) {
        Ok(lock) => {
            std::fs::write(dir.join(format!("got-{pid}")), "").unwrap();
            std::thread::sleep(Duration::from_millis(1500));
            drop(lock);
        }
        Err(e) if e.downcast_ref::<InUse>().is_some() => {
            std::fs::write(dir.join(format!("refused-{pid}")), "").unwrap()
        }
        Err(e) => panic!("{e:#}"),
    }
}

/// Several processes that find the same stale lock at once: one takes the directory, the
/// others are refused (none removes the lock another has just taken over).
#[test]
fn a_stale_lock_goes_to_one_of_several_takers() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("study");
    std::fs::create_dir_all(&dir).unwrap();
    let mut gone = std::process::Command::new("sleep")
        .arg("30")
        .spawn()
        .unwrap();
    let pid = gone.id();
    gone.kill().unwrap();
    gone.wait().unwrap();
    write_lock(&dir, pid, &sph_experiments::study::lock::host_name());
    let takers: Vec<std::process::Child> = (0..6)
        .map(|_| {
            std::process::Command::new(std::env::current_exe().unwrap())
                .args(["--ignored", "--exact", "lock::child_takes_the_lock"])
                .env("SPHX_LOCK_DIR", &dir)
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::null())
                .spawn()
                .unwrap()
        })
        .collect();
    for mut t in takers {
        assert!(t.wait().unwrap().success());
    }
    let count = |prefix: &str| {
        std::fs::read_dir(&dir)
            .unwrap()
            .filter(|e| {
                e.as_ref()
                    .unwrap()
                    .file_name()
                    .to_string_lossy()
                    .starts_with(prefix)
            })
            .count()
    };
    assert_eq!((count("got-"), count("refused-")), (1, 5));
    assert_eq!(count(".lock"), 0, "the lock and any set aside are gone");
}

/// A lease not refreshed for longer than its length (a task on a node that died) is taken
/// over, though its host cannot be asked, and the taker names whom it took over from.
#[test]
fn a_lease_that_ran_out_is_taken_over_whatever_the_host() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("study");
    finished_copy(&dir);
    // 2 s past its lease (whole seconds on both sides, so at least 1 s past).
    let gone = lease_of_another_host(60, 62);
    std::fs::write(dir.join(LOCK_FILE), serde_json::to_string(&gone).unwrap()).unwrap();
    study(&["--out", s(&dir), "--resume", "--quiet"]).expect("a lease run out is taken over");
    assert!(!dir.join(LOCK_FILE).exists(), "the lock was left behind");
    std::fs::write(dir.join(LOCK_FILE), serde_json::to_string(&gone).unwrap()).unwrap();
    let took = acquire(&dir, false, &|_| {}).expect("a lease run out is taken over");
    assert_eq!(took.took_over.as_ref(), Some(&gone));
    let said = took.took_over_message().unwrap();
    assert!(
        said.contains("took over the lock of pid 1 on another-host.example")
            && said.contains("lease of 60 s ran out"),
        "{said}"
    );
    // The new lock is this process's, with a lease.
    let mine = read_lock(&dir);
    assert_eq!(
        (mine.pid, mine.lease_s.is_some()),
        (std::process::id(), true)
    );
}

/// A lease of another host refreshed within its length holds: the taker is refused and told
/// how old the refresh is and when the lease runs out.
#[test]
fn a_lease_of_another_host_refreshed_in_time_holds() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("study");
    std::fs::create_dir_all(&dir).unwrap();
    // 3 s short of its lease, and taken long ago.
    let live = lease_of_another_host(60, 57);
    std::fs::write(dir.join(LOCK_FILE), serde_json::to_string(&live).unwrap()).unwrap();
    let err = acquire(&dir, false, &|_| {}).unwrap_err();
    let in_use = err.downcast_ref::<InUse>().expect("an InUse refusal");
    assert_eq!(in_use.holder, live);
    let said = err.to_string();
    assert!(
        said.contains("another-host.example")
            && said.contains("last refreshed 57 s ago")
            && said.contains("runs out in 3 s"),
        "{said}"
    );
    assert_eq!(read_lock(&dir), live, "the holder's lock was touched");
    // Through the command line too: refused, nothing run.
    let f = study(&["--out", s(&dir), "--quiet"]).expect_err("the directory is in use");
    assert!(f.message.contains("in use"), "{}", f.message);
    assert!(!dir.join("members").exists());
}

/// A lock file of another host written before leases existed (no refresh time) keeps the old
/// rule: it cannot be checked and holds, however old.
#[test]
fn a_lock_of_another_host_without_a_lease_still_holds() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("study");
    std::fs::create_dir_all(&dir).unwrap();
    let old = r#"{"pid":1,"host":"another-host.example","since_unix_s":0,"command":"sphx study"}"#;
    std::fs::write(dir.join(LOCK_FILE), old).unwrap();
    let err = acquire(&dir, false, &|_| {}).unwrap_err();
    let in_use = err.downcast_ref::<InUse>().expect("an InUse refusal");
    assert_eq!(
        (in_use.holder.refreshed_unix_s, in_use.holder.lease_s),
        (None, None)
    );
    let said = err.to_string();
    assert!(
        said.contains("without a lease") && said.contains("remove"),
        "{said}"
    );
    assert_eq!(std::fs::read_to_string(dir.join(LOCK_FILE)).unwrap(), old);
}

/// A live holder's refresh time advances while it holds the lock, so that a lease of 1 s is
/// still held 2 s on; the lock keeps naming the same process and goes with it.
#[test]
fn a_live_holder_refreshes_its_lease() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("study");
    let started = Instant::now();
    let held = acquire_with_lease(&dir, false, &|_| {}, 1).unwrap();
    let first = read_lock(&dir);
    assert_eq!((first.pid, first.lease_s), (std::process::id(), Some(1)));
    let r0 = first.refreshed_unix_s.expect("a refresh time");
    let mut later = first.clone();
    while later.refreshed_unix_s == Some(r0) && started.elapsed() < Duration::from_secs(3) {
        std::thread::sleep(Duration::from_millis(50));
        later = read_lock(&dir);
    }
    assert!(
        later.refreshed_unix_s > Some(r0),
        "not refreshed in 3 s: {later:?}"
    );
    assert_eq!(
        (later.pid, later.since_unix_s, &later.command),
        (first.pid, first.since_unix_s, &first.command),
        "a refresh changes only its time"
    );
    // Past twice the lease, a second taker still finds it held.
    std::thread::sleep(Duration::from_millis(2200).saturating_sub(started.elapsed()));
    let err = acquire_with_lease(&dir, false, &|_| {}, 1).unwrap_err();
    assert!(err.downcast_ref::<InUse>().is_some(), "{err:#}");
    drop(held);
    assert!(
        !dir.join(LOCK_FILE).exists(),
        "the refreshed lock outlived its holder"
    );
}

/// A refresh rewrites the lock only while it is the holder's own: a lock another process put
/// in its place is left as it is, and dropping the first holder does not remove it.
#[test]
fn a_refresh_leaves_another_holders_lock_alone() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("study");
    let held = acquire_with_lease(&dir, false, &|_| {}, 1).unwrap();
    let other = lease_of_another_host(120, 0);
    let text = serde_json::to_string(&other).unwrap();
    std::fs::write(dir.join("replacing"), &text).unwrap();
    std::fs::rename(dir.join("replacing"), dir.join(LOCK_FILE)).unwrap();
    // Several refresh periods (1 s / 6).
    std::thread::sleep(Duration::from_millis(700));
    assert_eq!(std::fs::read_to_string(dir.join(LOCK_FILE)).unwrap(), text);
    drop(held);
    assert_eq!(std::fs::read_to_string(dir.join(LOCK_FILE)).unwrap(), text);
}

/// Run as a child process by [`the_lease_comes_from_the_environment`], with `SPHX_LOCK_LEASE_S`
/// set: take a lock under `$SPHX_LOCK_DIR` and write the lease it holds (file `lease`) or the
/// refusal (file `refused`); when refused, run `sphx study` too (into `cli-out`) and write its
/// exit code and message (file `cli`).
#[test]
#[ignore = "run as a child process by the_lease_comes_from_the_environment"]
fn child_locks_with_the_lease_of_the_environment() {
    let Some(dir) = std::env::var_os("SPHX_LOCK_DIR").map(PathBuf::from) else {
        return;
    };
    match acquire(&dir.join("lib"), false, &|_| {}) {
        Ok(lock) => {
            let h = read_lock(&dir.join("lib"));
            std::fs::write(dir.join("lease"), format!("{:?}", h.lease_s)).unwrap();
            drop(lock);
        }
        Err(e) => {
            std::fs::write(dir.join("refused"), format!("{e:#}")).unwrap();
            let f = study(&["--out", s(&dir.join("cli-out")), "--quiet"]).unwrap_err();
            std::fs::write(dir.join("cli"), format!("{} {}", f.code, f.message)).unwrap();
        }
    }
}

/// `SPHX_LOCK_LEASE_S` sets the lease; unset or empty, it is 120 s; a value that is not whole
/// seconds from 1 to 86400 is refused naming the variable and the range, with exit code 2 and
/// nothing created.
#[test]
fn the_lease_comes_from_the_environment() {
    let run = |value: Option<&str>| {
        let tmp = tempfile::tempdir().unwrap();
        let mut child = std::process::Command::new(std::env::current_exe().unwrap());
        child
            .args([
                "--ignored",
                "--exact",
                "lock::child_locks_with_the_lease_of_the_environment",
            ])
            .env("SPHX_LOCK_DIR", tmp.path())
            .env_remove(LEASE_ENV)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null());
        if let Some(v) = value {
            child.env(LEASE_ENV, v);
        }
        assert!(child.status().unwrap().success());
        let read = |f: &str| std::fs::read_to_string(tmp.path().join(f)).ok();
        (read("lease"), read("refused"), read("cli"), tmp)
    };
    for (value, lease) in [
        (None, "Some(120)"),
        (Some(""), "Some(120)"),
        (Some("2"), "Some(2)"),
    ] {
        let (got, refused, _, _tmp) = run(value);
        assert_eq!(got.as_deref(), Some(lease), "{value:?}: {refused:?}");
    }
    for bad in ["0", "86401", "1.5", "-3", "two"] {
        let (got, refused, cli, tmp) = run(Some(bad));
        assert_eq!(got, None, "{bad}");
        let refused = refused.unwrap();
        assert!(
            refused.contains(&format!("{LEASE_ENV} = {bad}")) && refused.contains("1 to 86400"),
            "{refused}"
        );
        let cli = cli.unwrap();
        assert!(
            cli.starts_with("2 ") && cli.contains(LEASE_ENV),
            "{bad}: {cli}"
        );
        assert!(
            !tmp.path().join("lib").exists() && !tmp.path().join("cli-out").exists(),
            "{bad}: a refused lease created a directory"
        );
    }
}
