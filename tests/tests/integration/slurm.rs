//! The Slurm script of `docs/studies.md`, run by the shell with `srun` standing in for the
//! scheduler's launcher (it prints its arguments): a task resubmitted alone still runs its own
//! shard of the whole study with `--resume`, in arguments `sphx` accepts; a task without the
//! shard count, or outside it, stops before `sphx` runs.

use sph_experiments::cli::try_main_with;
use sph_experiments::study::lock::{refresh_period, DEFAULT_LEASE_S};
use std::ffi::OsString;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn studies_md() -> String {
    std::fs::read_to_string(root().join("docs/studies.md")).unwrap()
}

/// The documented job script: the `sh` block that holds `#SBATCH` lines.
fn script() -> String {
    let doc = studies_md();
    doc.split("```sh\n")
        .skip(1)
        .filter_map(|b| b.split_once("```").map(|(code, _)| code.to_string()))
        .find(|code| code.contains("#SBATCH"))
        .expect("docs/studies.md has a Slurm script")
}

/// The script run by bash in the repository's root with only `env` (and `PATH`) set, `srun`
/// printing its arguments NUL-separated: the exit status, those arguments and standard error.
fn run_task(env: &[(&str, &str)]) -> (bool, Vec<String>, String) {
    let text = format!("srun() {{ printf '%s\\0' \"$@\"; }}\n{}", script());
    let out = std::process::Command::new("bash")
        .arg("-c")
        .arg(text)
        .current_dir(root())
        .env_clear()
        .env("PATH", std::env::var_os("PATH").unwrap_or_default())
        .envs(env.iter().copied())
        .output()
        .expect("bash runs");
    let args = String::from_utf8(out.stdout).unwrap();
    let args = args
        .split_terminator('\0')
        .map(str::to_string)
        .collect::<Vec<_>>();
    (
        out.status.success(),
        args,
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn value_of<'a>(args: &'a [String], flag: &str) -> Option<&'a str> {
    let i = args.iter().position(|a| a == flag)?;
    args.get(i + 1).map(String::as_str)
}

/// Task 2 of the quick study's 4 shards submitted again alone (`sbatch --array=2`): Slurm tells
/// it the array has one task, yet it runs shard 2 of 4, resuming, into the same directory as
/// the first submission, and `sphx` accepts what it is given.
#[test]
fn a_task_resubmitted_alone_runs_its_own_shard_with_resume() {
    let (ok, args, err) = run_task(&[
        ("STUDY", "quick"),
        ("SHARDS", "4"),
        ("SLURM_ARRAY_TASK_ID", "2"),
        ("SLURM_ARRAY_TASK_COUNT", "1"),
        ("SLURM_ARRAY_TASK_MIN", "2"),
        ("SLURM_ARRAY_TASK_MAX", "2"),
    ]);
    assert!(ok, "{err}");
    assert_eq!(
        args.get(..3).map(|a| a.join(" ")).as_deref(),
        Some("target/release/sphx study experiments/quick.toml"),
        "{args:?}"
    );
    assert_eq!(value_of(&args, "--shard"), Some("2/4"), "{args:?}");
    assert_eq!(
        value_of(&args, "--out"),
        Some("out/studies/quick-shard-2"),
        "{args:?}"
    );
    assert!(args.iter().any(|a| a == "--resume"), "{args:?}");
    // The merge line of the script's comment reads the directories the tasks write.
    let merge = script()
        .lines()
        .find(|l| l.contains("sphx merge"))
        .expect("the script says how to merge")
        .to_string();
    assert!(
        merge.contains("out/studies/$STUDY-shard-*") && merge.contains("--out out/studies/$STUDY"),
        "{merge}"
    );
    // What sphx makes of them: the study file from the repository's root, a temporary
    // directory for the shard's, and a dry run (the members of the shard, nothing run).
    let tmp = tempfile::tempdir().unwrap();
    let mut argv: Vec<OsString> = vec!["sphx".into()];
    let mut i = 1;
    while i < args.len() {
        match args[i].as_str() {
            "--out" => {
                argv.extend(["--out".into(), tmp.path().join("shard").into()]);
                i += 1;
            }
            a if a.ends_with(".toml") => argv.push(root().join(a).into()),
            a => argv.push(a.into()),
        }
        i += 1;
    }
    argv.push("--dry-run".into());
    try_main_with(argv.clone()).unwrap_or_else(|f| panic!("{argv:?}: {}", f.message));
    assert!(!tmp.path().join("shard").exists(), "a dry run wrote");
}

/// Without SHARDS (or STUDY, or outside a job array) the script stops naming what is missing,
/// and a task outside 1-SHARDS stops naming the range, before `srun`.
#[test]
fn a_task_without_the_shard_count_or_outside_it_stops_before_sphx() {
    let task = [("STUDY", "quick"), ("SLURM_ARRAY_TASK_ID", "2")];
    let (ok, args, err) = run_task(&task);
    assert!(
        !ok && args.is_empty() && err.contains("SHARDS"),
        "{args:?} {err}"
    );
    let (ok, args, err) = run_task(&[("SHARDS", "4"), ("SLURM_ARRAY_TASK_ID", "2")]);
    assert!(
        !ok && args.is_empty() && err.contains("STUDY"),
        "{args:?} {err}"
    );
    let (ok, args, err) = run_task(&[("STUDY", "quick"), ("SHARDS", "4")]);
    assert!(
        !ok && args.is_empty() && err.contains("SLURM_ARRAY_TASK_ID"),
        "{args:?} {err}"
    );
    for outside in ["0", "5"] {
        let (ok, args, err) = run_task(&[
            ("STUDY", "quick"),
            ("SHARDS", "4"),
            ("SLURM_ARRAY_TASK_ID", outside),
        ]);
        assert!(
            !ok && args.is_empty() && err.contains("--array=1-4"),
            "task {outside}: {args:?} {err}"
        );
    }
    let (ok, args, err) = run_task(&[
        ("STUDY", "quick"),
        ("SHARDS", "4"),
        ("SLURM_ARRAY_TASK_ID", "4"),
    ]);
    assert!(
        ok && value_of(&args, "--shard") == Some("4/4"),
        "{args:?} {err}"
    );
}

/// The script's logs go under out/ (a directory Slurm does not create, which the page says to
/// make), and the page gives the lease the lock really has.
#[test]
fn the_script_logs_under_out_and_the_page_gives_the_lease() {
    let script = script();
    let doc = studies_md();
    assert!(
        script.contains("#SBATCH --output=out/slurm/") && script.contains("mkdir -p out/slurm"),
        "{script}"
    );
    let period = refresh_period(DEFAULT_LEASE_S).as_secs();
    for said in [
        format!("refreshes every {period} s"),
        format!("{DEFAULT_LEASE_S} s without a refresh"),
    ] {
        assert!(doc.contains(&said), "docs/studies.md should say {said:?}");
    }
}
