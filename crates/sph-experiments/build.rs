//! Records the git commit the binary was built from, whether its sources differ from that
//! commit, and the physics fingerprint of the build, for the reports.
//!
//! The fingerprint is FNV-1a (64 bits) of the golden state files in `tests/golden/` (the state
//! hashes after a fixed number of steps of every scheme, layout and wall, of the wall-free
//! scenes, and of the matrix of physics paths: every scene, kernel, equation of state, density
//! form and optional term), read in a fixed order. The golden tests hold every build to those
//! files, and a change meant to move the physics rewrites them (`just golden`), so two builds
//! with the same fingerprint run the same trajectories bit for bit on every path the matrix
//! reaches.
//!
//! The dirty flag cannot go stale: the script reruns whenever a source of the binary changes
//! (the two crates' sources and manifests, the lock file), and whenever git's own state does
//! (HEAD, the branch it points to, the index), so that a build from unstaged edits is labelled
//! dirty and a build of exactly a commit's sources is labelled clean.
use std::hash::Hasher;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The golden files, in the order the fingerprint reads them.
const GOLDEN: [&str; 3] = [
    "../../tests/golden/state-hashes.txt",
    "../../tests/golden/wall-free-hashes.txt",
    "../../tests/golden/path-hashes.txt",
];

/// What the binary is built from, besides git's state.
const SOURCES: [&str; 6] = [
    "src",
    "Cargo.toml",
    "../sph-core/src",
    "../sph-core/Cargo.toml",
    "../../Cargo.toml",
    "../../Cargo.lock",
];

fn git(args: &[&str]) -> Option<String> {
    Command::new("git")
        .args(args)
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
}

fn main() {
    let commit = git(&["rev-parse", "--short=12", "HEAD"]).unwrap_or_else(|| "unknown".into());
    let dirty = Command::new("git")
        .args(["status", "--porcelain", "--untracked-files=no"])
        .output()
        .ok()
        .map(|o| !o.stdout.is_empty())
        .unwrap_or(false);
    println!(
        "cargo:rustc-env=SPHX_GIT_COMMIT={}{}",
        commit,
        if dirty { "-dirty" } else { "" }
    );
    // The files in turn through one hasher: FNV-1a of their concatenation, as
    // `records::fnv1a_hex` hashes bytes (the same crate's hasher).
    let mut h = fnv::FnvHasher::default();
    let mut all = true;
    for golden in GOLDEN {
        match std::fs::read(golden) {
            Ok(bytes) => h.write(&bytes),
            Err(_) => all = false,
        }
    }
    let physics = if all {
        format!("{:016x}", h.finish())
    } else {
        "unknown".to_string()
    };
    println!("cargo:rustc-env=SPHX_PHYSICS={physics}");
    for p in GOLDEN.iter().chain(&SOURCES) {
        println!("cargo:rerun-if-changed={p}");
    }
    // Git's state, wherever the git directory is (a worktree's `.git` is a file naming it).
    let mut watched: Vec<PathBuf> = Vec::new();
    if let Some(dir) = git(&["rev-parse", "--absolute-git-dir"]) {
        let dir = PathBuf::from(dir);
        watched.push(dir.join("HEAD"));
        watched.push(dir.join("index"));
    }
    if let Some(common) = git(&["rev-parse", "--path-format=absolute", "--git-common-dir"]) {
        let common = Path::new(&common);
        watched.push(common.join("packed-refs"));
        if let Some(branch) = git(&["symbolic-ref", "-q", "HEAD"]) {
            watched.push(common.join(branch));
        }
    }
    for p in watched.iter().filter(|p| p.exists()) {
        println!("cargo:rerun-if-changed={}", p.display());
    }
}
