//! Records the git commit the binary was built from, and the physics fingerprint of the build,
//! for the reports.
//!
//! The fingerprint is FNV-1a (64 bits) of `tests/golden/state-hashes.txt`: the hashes of the
//! state after a fixed number of steps of every scheme, layout and wall. The determinism test
//! holds every build to that file, and a change meant to move the physics rewrites it (`just
//! golden`), so two builds with the same fingerprint run the same trajectories bit for bit.
use std::process::Command;

fn main() {
    let commit = Command::new("git")
        .args(["rev-parse", "--short=12", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_else(|| "unknown".into());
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
    let golden = "../../tests/golden/state-hashes.txt";
    let physics = std::fs::read(golden).map_or_else(
        |_| "unknown".to_string(),
        |bytes| {
            let mut h: u64 = 0xcbf29ce484222325;
            for b in bytes {
                h ^= b as u64;
                h = h.wrapping_mul(0x100000001b3);
            }
            format!("{h:016x}")
        },
    );
    println!("cargo:rustc-env=SPHX_PHYSICS={physics}");
    for p in ["../../.git/HEAD", "../../.git/index", golden] {
        println!("cargo:rerun-if-changed={p}");
    }
}
