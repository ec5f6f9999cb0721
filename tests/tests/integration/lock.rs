//! One writer per study directory: a second `sphx study` on a directory in use stops at once
//! naming the first (or waits with `--wait`); a lock left by a killed process is stale and
//! does not block `--resume`; a lock of another host holds.

use crate::cli::s;
use crate::study::quick_study;
use sph_experiments::cli::try_main_with;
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

fn write_lock(dir: &Path, pid: u32, host: &str) {
    let h = Holder {
        pid,
        host: host.to_string(),
        since_unix_s: 0,
        command: "sphx study (killed)".to_string(),
    };
    std::fs::write(dir.join(LOCK_FILE), serde_json::to_string(&h).unwrap()).unwrap();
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
