//! Studies: the shipped quick study gives the same member records on one thread and on two,
//! sharded and merged, and after a kill and `--resume`; records carry the physics of their
//! build, which `--resume` and `merge` hold them to. (Bad study files: `bad_input.rs`.)

use crate::cli::{assert_no_output, read_json, s, sphx};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

fn quick() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../experiments/quick.toml")
}

/// The quick study run once for the whole test binary, on one thread: a shared fixture that
/// tests read and never change (a test that edits a record copies the directory first).
pub(crate) fn quick_study() -> &'static Path {
    static DIR: std::sync::OnceLock<tempfile::TempDir> = std::sync::OnceLock::new();
    DIR.get_or_init(|| {
        let tmp = tempfile::tempdir().unwrap();
        run(&[
            "study",
            s(&quick()),
            "--out",
            s(tmp.path()),
            "--jobs",
            "1",
            "--quiet",
        ]);
        tmp
    })
    .path()
}

/// A copy of a study directory's definition, sessions and member records (not its pages).
pub(crate) fn copy_study(from: &Path, to: &Path) {
    std::fs::create_dir_all(to.join("members")).unwrap();
    for f in ["study.json", "sessions.json"] {
        std::fs::copy(from.join(f), to.join(f)).unwrap();
    }
    for e in std::fs::read_dir(from.join("members")).unwrap() {
        let p = e.unwrap().path();
        std::fs::copy(&p, to.join("members").join(p.file_name().unwrap())).unwrap();
    }
}

/// Every member record of a study directory, by file name, with the timing (`perf`) and the
/// provenance left out.
fn records(dir: &Path) -> Vec<(String, Value)> {
    let mut v: Vec<(String, Value)> = std::fs::read_dir(dir.join("members"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .map(|p| {
            let mut r = read_json(&p);
            let rep = r["report"].as_object_mut().expect("a finished member");
            rep.remove("perf");
            (p.file_name().unwrap().to_string_lossy().into_owned(), r)
        })
        .collect();
    v.sort_by(|a, b| a.0.cmp(&b.0));
    v
}

fn run(args: &[&str]) {
    let all = std::iter::once("sphx").chain(args.iter().copied());
    if let Err(f) = sph_experiments::cli::try_main_with(all.map(std::ffi::OsString::from)) {
        panic!("sphx {args:?}: exit {}: {}", f.code, f.message);
    }
}

#[test]
fn quick_study_records_are_the_same_on_one_and_two_threads_and_merged_from_shards() {
    let tmp = tempfile::tempdir().unwrap();
    let (one, two) = (quick_study().to_path_buf(), tmp.path().join("two"));
    run(&[
        "study",
        s(&quick()),
        "--out",
        s(&two),
        "--jobs",
        "2",
        "--quiet",
    ]);
    let a = records(&one);
    assert!(a.len() >= 8, "{} members", a.len());
    assert_eq!(a, records(&two), "--jobs 1 and --jobs 2");
    // A record keeps a sample a second (the default record_interval_s) and the last one: the
    // members that reach the 5 s horizon keep t = 0, 1, ..., 5.
    let full = a
        .iter()
        .filter(|(_, r)| r["report"]["drift"]["status"] == "steady")
        .map(|(_, r)| r["report"]["samples"]["t"].as_array().unwrap().clone())
        .next()
        .expect("a steady member");
    let ts: Vec<f64> = full.iter().map(|t| t.as_f64().unwrap()).collect();
    assert_eq!(ts.len(), 6, "{ts:?}");
    for (k, t) in ts.iter().enumerate() {
        assert!((t - k as f64).abs() < 0.01, "{ts:?}");
    }
    // Each session is recorded with its wall time and the members' own run time.
    // Both name the build that wrote them at the top, as every report does.
    let sessions = read_json(&one.join("sessions.json"));
    let commit = &a[0].1["report"]["git_commit"];
    assert!(commit.is_string());
    assert_eq!(&sessions["git_commit"], commit);
    assert!(a.iter().all(|(_, r)| &r["git_commit"] == commit));
    let s0 = &sessions["sessions"][0];
    assert_eq!(&s0["git_commit"], commit);
    assert_eq!(s0["jobs"], 1);
    assert_eq!(s0["members_run"].as_u64().unwrap() as usize, a.len());
    assert!(s0["solver_s"].as_f64().unwrap() <= s0["wall_s"].as_f64().unwrap() * 1.0001);
    // What the shipped study must contain: more than one axis, a member that diverges.
    let study = read_json(&one.join("study.json"));
    assert!(study["study"]["axes"].as_array().unwrap().len() > 1);
    // study.json names each member by its entry; the configuration is in the member's record.
    let entries = study["study"]["members"].as_array().unwrap();
    assert_eq!(entries.len(), a.len());
    for m in entries {
        assert!(m["id"].is_string() && m["cell"].is_string(), "{m}");
        assert!(m.get("config").is_none(), "{m}");
    }
    assert!(a
        .iter()
        .all(|(_, r)| r["member"]["config"]["scheme"].is_string()));
    let statuses: Vec<&str> = a
        .iter()
        .map(|(_, r)| r["report"]["drift"]["status"].as_str().unwrap())
        .collect();
    assert!(statuses.contains(&"lost"), "{statuses:?}");
    assert!(statuses.contains(&"steady"), "{statuses:?}");
    // Two shards, merged, equal the unsharded study, summary included.
    let (s1, s2, merged) = (
        tmp.path().join("s1"),
        tmp.path().join("s2"),
        tmp.path().join("merged"),
    );
    run(&[
        "study",
        s(&quick()),
        "--out",
        s(&s1),
        "--shard",
        "1/2",
        "--quiet",
    ]);
    run(&[
        "study",
        s(&quick()),
        "--out",
        s(&s2),
        "--shard",
        "2/2",
        "--quiet",
    ]);
    let (n1, n2) = (records(&s1).len(), records(&s2).len());
    assert!(n1 > 0 && n2 > 0 && n1 + n2 == a.len(), "{n1} + {n2}");
    run(&["merge", s(&s1), s(&s2), "--out", s(&merged)]);
    assert_eq!(records(&merged), a, "merged shards");
    let strip = |dir: &Path| {
        let mut v = read_json(&dir.join("summary.json"));
        v.as_object_mut().unwrap().remove("members_per_thread_hour");
        v.as_object_mut().unwrap().remove("throughput");
        for c in v["cells"].as_array_mut().unwrap() {
            let c = c.as_object_mut().unwrap();
            c.remove("wall_s");
            c.remove("mean_wall_s");
            for m in c["member_rows"].as_array_mut().unwrap() {
                m.as_object_mut().unwrap().remove("wall_s");
            }
        }
        v
    };
    assert_eq!(strip(&merged), strip(&one), "summaries");
    // Every record names the physics of its build, and the summary lists the builds.
    let provenance = sph_experiments::records::Provenance::current();
    let physics: &str = &provenance.physics;
    assert_eq!(physics.len(), 16, "a fingerprint: {physics}");
    assert!(a.iter().all(|(_, r)| r["physics"] == physics));
    let sum1 = read_json(&one.join("summary.json"));
    assert_eq!(sum1["record_builds"].as_array().unwrap().len(), 1);
    assert_eq!(sum1["record_builds"][0]["physics"], physics);
    assert_eq!(
        sum1["record_builds"][0]["members"].as_u64().unwrap() as usize,
        a.len()
    );
    // A shard whose records come from a build of other physics is refused by merge, before
    // anything is written.
    let other_physics = |dir: &Path| {
        let p = std::fs::read_dir(dir.join("members"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .find(|p| p.extension().is_some_and(|e| e == "json"))
            .unwrap();
        // Another build's fingerprint, and the state its replay hash names one this build
        // does not reach.
        let text = std::fs::read_to_string(&p).unwrap();
        let mut v: serde_json::Value =
            serde_json::from_str(&text.replace(physics, "0123456789abcdef")).unwrap();
        v["report"]["replay"]["state"] = serde_json::Value::from("fedcba9876543210");
        std::fs::write(&p, v.to_string()).unwrap();
        p
    };
    let edited = other_physics(&s2);
    let refused = tmp.path().join("refused");
    let f = sph_experiments::cli::try_main_with(
        ["sphx", "merge", s(&s1), s(&s2), "--out", s(&refused)].map(std::ffi::OsString::from),
    )
    .expect_err("shards of two physics");
    assert!(f.message.contains("0123456789abcdef"), "{}", f.message);
    assert_no_output(&refused, "merge of two physics");
    // --resume reruns the record of the other physics, and only it.
    let name = edited.file_name().unwrap();
    let resumed = tmp.path().join("resumed");
    copy_study(&one, &resumed);
    let in_one = resumed.join("members").join(name);
    std::fs::copy(&edited, &in_one).unwrap();
    let before: Vec<_> = records(&resumed);
    run(&[
        "study",
        s(&quick()),
        "--out",
        s(&resumed),
        "--resume",
        "--quiet",
    ]);
    assert_eq!(
        records(&resumed),
        a,
        "the rerun member is the same run again"
    );
    assert_ne!(before, a);
    let sessions = read_json(&resumed.join("sessions.json"));
    let last = sessions["sessions"].as_array().unwrap().last().unwrap();
    assert_eq!(
        last["members_run"], 1,
        "only the record of the other physics"
    );
    assert_eq!(last["physics"], physics);
    // The summary counts every member once, in its cell.
    let sum = read_json(&one.join("summary.json"));
    let cells = sum["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 4);
    let total: u64 = cells.iter().map(|c| c["recorded"].as_u64().unwrap()).sum();
    assert_eq!(total as usize, a.len());
    // Each cell's accurate and paper-like fractions are its verdicts' (the search's rule).
    for c in cells {
        let n = |k: &str| c["verdicts"][k].as_u64().unwrap_or(0) as f64;
        let finished: f64 = c["verdicts"]
            .as_object()
            .unwrap()
            .values()
            .map(|x| x.as_f64().unwrap())
            .sum();
        assert_eq!(
            finished as u64,
            c["recorded"].as_u64().unwrap() - c["errors"].as_u64().unwrap(),
            "{c}"
        );
        let judged = finished - n("lost") - n("too-short");
        let accurate = n("leaves-early") + n("paper-like") + n("leaves-late") + n("steady");
        if judged > 0.0 {
            let close = |x: f64, y: f64| (x - y).abs() < 1e-6;
            assert!(
                close(
                    c["accurate"]["estimate"].as_f64().unwrap(),
                    accurate / judged
                ),
                "{c}"
            );
            assert!(
                close(
                    c["paper_like"]["estimate"].as_f64().unwrap(),
                    n("paper-like") / judged
                ),
                "{c}"
            );
        }
    }
    // ...and keeps each member in brief: its row's last checkpoint is its record's last sample.
    let by_id: std::collections::BTreeMap<String, &Value> = a
        .iter()
        .map(|(_, r)| (r["member"]["id"].as_str().unwrap().to_string(), r))
        .collect();
    for c in cells {
        let rows = c["member_rows"].as_array().unwrap();
        assert_eq!(rows.len() as u64, c["recorded"].as_u64().unwrap());
        for m in rows {
            let rec = by_id[m["id"].as_str().unwrap()];
            let samples = &rec["report"]["samples"];
            // The record's own columns, as written.
            let col = |k: &str| -> Vec<Option<f64>> {
                samples[k]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_f64())
                    .collect()
            };
            let (t, vmax) = (col("t"), col("vmax"));
            let at = m["at"].as_array().unwrap();
            assert_eq!(at.len(), 2, "1 s and the 5 s horizon: {m}");
            for cp in at {
                let want = t
                    .iter()
                    .zip(&vmax)
                    .find(|(u, _)| u.is_some_and(|u| (u - cp["t"].as_f64().unwrap()).abs() < 0.051))
                    .and_then(|(_, v)| *v);
                assert_eq!(cp["vmax"].as_f64(), want, "{m}");
            }
            if m["status"] != "lost" {
                assert!(
                    at[0]["vmax"].as_f64().is_some(),
                    "a healthy member reaches 1 s: {m}"
                );
            }
            assert_eq!(m["status"], rec["report"]["drift"]["status"]);
        }
    }
    for f in ["index.html", "survival.svg", "heatmap.svg", "bands.svg"] {
        assert!(one.join(f).exists(), "{f}");
    }
    // The heat map has a cell for every pair of the two axes' values, each with a record.
    let copy = tmp.path().join("heatmap");
    copy_study(&one, &copy);
    let summary = sph_experiments::analysis::summary::summarize(&copy).unwrap();
    let h = summary.page.heatmap.as_ref().expect("a heat map");
    assert_eq!((h.x_labels.len(), h.y_labels.len()), (2, 2));
    assert_eq!(h.values.len(), h.y_labels.len());
    assert!(h
        .values
        .iter()
        .all(|row| row.len() == h.x_labels.len() && row.iter().all(Option::is_some)));
    // The shipped comparison: FPM at 8 times its step limit is lost at once, at its stable
    // step it holds.
    let cmp = &sum["comparisons"][0];
    assert_eq!(cmp["n"], serde_json::json!([2, 2]));
    assert_eq!(cmp["test"]["observed"], serde_json::json!([2, 0]));
    assert!(cmp["test"]["p_value"].as_f64().unwrap() < 0.1);
    // The page leads with the finding, which quotes the comparison's log-rank p as the summary
    // has it (two digits, or two significant ones below 0.01).
    let page = std::fs::read_to_string(one.join("index.html")).unwrap();
    let finding = page
        .split("<section class=\"finding\">")
        .nth(1)
        .and_then(|f| f.split("</section>").next())
        .expect("a finding section");
    let p = cmp["test"]["p_value"].as_f64().unwrap();
    let quoted = if p >= 0.01 {
        format!("{p:.2}")
    } else {
        format!("{p:.1e}")
    };
    assert!(
        finding.contains(&format!("log-rank p = {quoted}")),
        "{quoted}: {finding}"
    );
    let recorded = sum["recorded"].as_u64().unwrap();
    assert!(
        finding.contains(&format!(
            "{recorded} of {} members recorded",
            sum["members"]
        )),
        "{finding}"
    );
    // The captions are this study's: its survival axis with its curves and the members on them
    // (the two SPH members at the stable step, frozen and in a wrong state, are not), its heat
    // map's two axes and cell count, its band cells; the tables of cells and members sort.
    for said in [
        "One curve per scheme (2 curves, 6 members, each pooled over the seeds and dt factor)",
        "for each scheme and dt factor, pooled over the seeds: 4 of 4 cells hold records",
        "for each of the 4 cells",
    ] {
        assert!(page.contains(said), "{said:?} is not on the page");
    }
    assert_eq!(page.matches("<table class=\"sortable\">").count(), 2);
    assert!(page.contains("table.sortable"), "the page sorts its tables");
    // Shards of another study definition are refused.
    let other = tmp.path().join("other.toml");
    std::fs::write(
        &other,
        std::fs::read_to_string(quick())
            .unwrap()
            .replace("horizon_s = 5.0", "horizon_s = 4.5"),
    )
    .unwrap();
    let s3 = tmp.path().join("s3");
    run(&[
        "study",
        s(&other),
        "--out",
        s(&s3),
        "--shard",
        "1/4",
        "--quiet",
    ]);
    assert_ne!(
        sphx(&["merge", s(&s1), s(&s3), "--out", s(&tmp.path().join("bad"))]),
        ExitCode::SUCCESS
    );
}

/// Runs the study named by SPHX_STUDY_ARGS (space-separated), as a child process of this test
/// binary, so that the next test can kill it (or any sphx command, for a test that reads what
/// it prints: [`printed`]).
#[test]
#[ignore = "run as a child process by a_killed_study_resumes_to_the_same_records and printed"]
fn child_runs_a_study() {
    let args = std::env::var("SPHX_STUDY_ARGS").expect("SPHX_STUDY_ARGS");
    let args: Vec<&str> = args.split(' ').collect();
    run(&args);
}

#[test]
fn a_killed_study_resumes_to_the_same_records() {
    let tmp = tempfile::tempdir().unwrap();
    // The quick study, run longer so that a kill lands part way.
    let file = tmp.path().join("slow.toml");
    std::fs::write(
        &file,
        std::fs::read_to_string(quick())
            .unwrap()
            .replace("horizon_s = 5.0", "horizon_s = 9.0"),
    )
    .unwrap();
    let (whole, killed) = (tmp.path().join("whole"), tmp.path().join("killed"));
    run(&[
        "study",
        s(&file),
        "--out",
        s(&whole),
        "--jobs",
        "1",
        "--quiet",
    ]);
    let expect = records(&whole);
    let members = killed.join("members");
    let done = |d: &Path| {
        std::fs::read_dir(d).map_or(0, |e| {
            e.filter(|e| {
                e.as_ref()
                    .is_ok_and(|e| e.path().extension().is_some_and(|x| x == "json"))
            })
            .count()
        })
    };
    // Three kills, each at a seeded random moment: after one or two more records, then up to
    // 300 ms into the next member's run (so in the middle of a run or of a write).
    let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(9);
    // The sessions recorded so far: a killed session keeps the time of the members it finished.
    let sessions = || -> Vec<serde_json::Value> {
        std::fs::read_to_string(killed.join("sessions.json")).map_or(Vec::new(), |t| {
            let v: serde_json::Value = serde_json::from_str(&t).unwrap();
            v["sessions"].as_array().unwrap().clone()
        })
    };
    let mut checked = 0;
    for round in 0..3 {
        let recorded = sessions().len();
        let mut args = format!("study {} --out {} --jobs 1 --quiet", s(&file), s(&killed));
        if round > 0 {
            args += " --resume";
        }
        let before = done(&members);
        let target = (before + rand::Rng::random_range(&mut rng, 1..=2)).min(expect.len());
        let delay = rand::Rng::random_range(&mut rng, 0..300u64);
        let mut child = std::process::Command::new(std::env::current_exe().unwrap())
            .args([
                "--ignored",
                "--exact",
                "study::child_runs_a_study",
                "--nocapture",
            ])
            .env("SPHX_STUDY_ARGS", args)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        let t0 = std::time::Instant::now();
        while done(&members) < target && t0.elapsed().as_secs() < 120 {
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        let seen = done(&members);
        std::thread::sleep(std::time::Duration::from_millis(delay));
        child.kill().unwrap();
        child.wait().unwrap();
        let at_kill = done(&members);
        // The records seen at least 100 ms before the kill are in the session's count (a
        // record is counted right after it is written; a shorter delay may fall between).
        if delay >= 100 {
            let after = sessions();
            assert_eq!(
                after.len(),
                recorded + 1,
                "round {round}: the killed session"
            );
            let run = after.last().unwrap()["members_run"].as_u64().unwrap() as usize;
            assert!(
                run >= seen - before && run <= at_kill - before,
                "round {round}: {run} members in the session, {} records seen, {} at the kill",
                seen - before,
                at_kill - before
            );
            checked += 1;
        }
        assert!(
            at_kill >= target && (round > 0 || at_kill < expect.len()),
            "round {round}: killed with {at_kill} of {} records",
            expect.len()
        );
        if at_kill == expect.len() {
            break;
        }
    }
    assert!(checked > 0, "no kill came late enough to check its session");
    // A record broken in the meantime is run again, not trusted.
    let first = std::fs::read_dir(&members)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|x| x == "json"))
        .unwrap();
    std::fs::write(&first, "{\"schema_version\": 1, \"trunc").unwrap();
    run(&[
        "study",
        s(&file),
        "--out",
        s(&killed),
        "--jobs",
        "2",
        "--resume",
        "--quiet",
    ]);
    assert_eq!(records(&killed), expect, "resumed after a kill");
}

#[test]
fn stop_on_drift_ends_a_drifting_member_and_only_that() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("stop");
    // The quick study judged without its noise's share and with a tolerance of 0.05 % of v0:
    // its members' own fluctuation is then a drift, which is what this test needs of them.
    let file = tmp.path().join("quick.toml");
    let text = std::fs::read_to_string(quick()).unwrap();
    assert!(text.contains("departure_tol = 0.01\n"));
    std::fs::write(
        &file,
        text.replace(
            "departure_tol = 0.01\n",
            "departure_tol = 0.0005\nnoise_z = 0.0\n",
        ),
    )
    .unwrap();
    run(&[
        "study",
        s(&file),
        "--out",
        s(&out),
        "--stop-on-drift",
        "--quiet",
    ]);
    let recs = records(&out);
    let mut stopped = 0;
    for (name, r) in &recs {
        let rep = &r["report"];
        let last = rep["samples"]["t"]
            .as_array()
            .unwrap()
            .last()
            .unwrap()
            .as_f64()
            .unwrap();
        match rep["outcome"].as_str().unwrap() {
            "stopped on a confirmed drift" => {
                // Stopped as soon as the drift is confirmed: persist_s (2 s) after its onset,
                // and not before the 1-2 s reference window is complete; the record keeps
                // every sample, so its verdict is the one that stopped it.
                let onset = rep["drift"]["onset_s"].as_f64().unwrap();
                let confirmed = (onset + 2.0).max(2.0);
                assert!(
                    last >= confirmed - 1e-9 && last < confirmed + 0.15,
                    "{name}: onset {onset}, stopped at {last}"
                );
                assert_eq!(rep["drift"]["onset_confirmed"], true, "{name}");
                stopped += 1;
            }
            "ok" => {
                assert!((last - 5.0).abs() < 0.1, "{name}: ended at {last}");
                assert_ne!(rep["drift"]["onset_confirmed"], true, "{name}");
            }
            _ => {}
        }
    }
    assert!(stopped > 0, "no member drifted");
}

#[test]
fn the_shipped_studies_parse_to_the_designs_they_state() {
    use sph_experiments::study::Study;
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../experiments");
    let load = |name: &str| Study::load(&dir.join(format!("{name}.toml"))).unwrap();
    // paper-claims: scheme x (the literal setup + 8 single changes) x 5 seeds.
    let pc = load("paper-claims");
    assert_eq!(pc.members.len(), 2 * 9 * 5);
    let variants: std::collections::BTreeSet<&str> =
        pc.members.iter().map(|m| m.variant.as_str()).collect();
    assert_eq!(variants.len(), 9, "{variants:?}");
    assert!(variants.contains("base") && variants.contains("wall=adami"));
    // One change at a time: an Adami member differs from its base member in the walls only.
    let pick = |v: &str| {
        pc.members
            .iter()
            .find(|m| m.variant == v && m.seed == 0 && m.cell.starts_with("scheme=sph"))
            .unwrap()
    };
    let (base, adami) = (pick("base"), pick("wall=adami"));
    assert_ne!(base.config.wall, adami.config.wall);
    assert_eq!(
        sph_core::RunConfig {
            wall: base.config.wall,
            ..adami.config
        },
        base.config
    );
    // fig3-calibration: 96 product cells x 4 variants, less D on Morris walls (2 x 48).
    let fc = load("fig3-calibration");
    assert_eq!(fc.members.len(), 96 * 4 - 2 * 48);
    assert!(fc.stop_on_drift);
    assert!(fc
        .members
        .iter()
        .all(|m| m.config.scheme == sph_core::Scheme::Sph));
    // Its ensemble stage: 2 x 2 x 2 cells of conventional SPH with Morris walls, the offset EOS
    // and density summation, 5 seeds each, run to the horizon.
    let fe = load("fig3-calibration-ensemble");
    assert_eq!(fe.members.len(), 8 * 5);
    assert!(!fe.stop_on_drift);
    assert!(fe
        .members
        .iter()
        .all(|m| m.config.scheme == sph_core::Scheme::Sph
            && m.config.eos == sph_core::physics::eos::Eos::Offset
            && m.config.density == sph_core::DensityModel::Summation
            && m.config.wall.treatment.kind() == sph_core::wall::WallKind::Morris));
    // taylor-green: 4 schemes x 2 shiftings x 2 square resolutions x 2 layouts, one member
    // each, every one the vortex with its own step.
    let tg = load("taylor-green");
    assert_eq!(tg.members.len(), 4 * 2 * 2 * 2);
    assert!(tg.members.iter().all(|m| {
        let c = &m.config;
        c.scene.kind == sph_core::scene::SceneKind::TaylorGreen
            && c.scene.nx == c.scene.ny
            && c.dt == 2e-4
            && c.kernel == sph_core::kernel::KernelKind::QuinticSpline
    }));
    assert!(tg.drift.decaying);
    // disorder-survival: walls x wall band x delta-SPH x 5 meshes, FPM with shifting 0.1 from
    // the mesh; the wall band reaches the members' shifting.
    let ds = load("disorder-survival");
    assert_eq!(ds.members.len(), 2 * 2 * 2 * 5);
    assert!(ds.members.iter().all(|m| {
        let c = &m.config;
        c.scheme == sph_core::Scheme::Fpm
            && c.shifting.c == 0.1
            && c.shifting.wall_band == m.values["shifting_wall_band"].as_f64().unwrap()
            && matches!(c.layout, sph_core::scene::Layout::Mesh(_))
    }));
    assert_eq!(
        ds.members
            .iter()
            .filter(|m| m.config.shifting.wall_band == 1.0)
            .count(),
        20
    );
    // overnight: scheme x wall x stabiliser x jitter x kernel x h/dx, one seed; the shift
    // comes with its wall band, one stabiliser at a time, no transport velocity at the single
    // repulsive row.
    let ov = load("overnight");
    assert_eq!(ov.members.len(), 4 * (3 + 3 + 2) * 3 * 2 * 2);
    assert!(ov.members.iter().all(|m| {
        let c = &m.config;
        let tvf = c.transport_velocity.pb > 0.0;
        (c.shifting.c > 0.0) == (c.shifting.wall_band == 1.0)
            && !(tvf && c.shifting.c > 0.0)
            && !(tvf && c.wall.treatment.kind() == sph_core::wall::WallKind::Repulsive)
            && c.scene.kind == sph_core::scene::SceneKind::Poiseuille
    }));
    // Every member id is distinct, and the same file gives the same ids.
    for name in [
        "quick",
        "taylor-green",
        "paper-claims",
        "fig3-calibration",
        "fig3-calibration-ensemble",
        "fpm-mesh-survival",
        "disorder-survival",
        "overnight",
    ] {
        let a = load(name);
        let ids: std::collections::BTreeSet<&str> =
            a.members.iter().map(|m| m.id.as_str()).collect();
        assert_eq!(ids.len(), a.members.len(), "{name}");
        let b = load(name);
        assert!(
            a.members.iter().zip(&b.members).all(|(x, y)| x.id == y.id),
            "{name}"
        );
        assert_eq!(a.definition_hash, b.definition_hash);
    }
}

/// Every way a member can go wrong, forced one at a time in one study: a blow-up (dt 20 times
/// its limit, caught as a non-finite state or a particle through a wall), a correction that
/// falls back everywhere (a condition limit of 1), a state whose stable step is below the
/// floor (50 dt), and a density out of a band of 1e-6. Each ends its member as diverged with
/// the kind, the time, the step, the reason and the first particle; the base member runs on to
/// its horizon, and the summary counts four diverged members.
#[test]
fn every_kind_of_divergence_ends_its_member_and_the_study_goes_on() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("forced.toml");
    std::fs::write(
        &file,
        r#"
[study]
name = "forced"
horizon_s = 0.5
sample_interval_s = 0.01
seeds = 1
[base]
"scene.nx" = 10
"scene.ny" = 20
scheme = "fpm"
layout = "jittered"
jitter = 0.1
"limits.step_floor" = 0.0
[one_at_a_time]
dt_factor = [20.0]
cond_limit = [1.0]
"limits.step_floor" = [50.0]
"limits.density_band" = [[0.999999, 1.000001]]
"#,
    )
    .unwrap();
    let out = tmp.path().join("out");
    run(&["study", s(&file), "--out", s(&out), "--quiet"]);
    let recs = records(&out);
    assert_eq!(recs.len(), 5);
    let mut kinds = std::collections::BTreeMap::new();
    for (name, r) in &recs {
        let rep = &r["report"];
        let variant = r["member"]["variant"].as_str().unwrap().to_string();
        if variant == "base" {
            assert_eq!(rep["outcome"], "ok", "{name}");
            assert!(rep["drift"]["divergence"].is_null(), "{name}");
            continue;
        }
        assert_eq!(rep["drift"]["status"], "lost", "{variant}");
        let d = &rep["drift"]["divergence"];
        let (t, step) = (d["t"].as_f64().unwrap(), d["step"].as_u64().unwrap());
        assert!(t > 0.0 && t < 0.5 && step >= 1, "{variant}: {d}");
        assert!((t - step as f64 * rep["case"]["config"]["dt"].as_f64().unwrap()).abs() < 1e-12);
        assert!(d["particle"].as_u64().unwrap() < 200, "{variant}: {d}");
        assert_eq!(d["reason"], rep["outcome"], "{variant}");
        kinds.insert(variant, d["kind"].as_str().unwrap().to_string());
    }
    let blow_up = kinds
        .remove("dt_factor=20.0")
        .unwrap_or_else(|| panic!("{kinds:?}"));
    assert!(
        blow_up == "non-finite" || blow_up == "escaped",
        "dt 40 times the limit: {blow_up}"
    );
    assert_eq!(
        kinds,
        [
            ("cond_limit=1.0".to_string(), "fallbacks".to_string()),
            (
                "limits.density_band=[0.999999,1.000001]".to_string(),
                "density".to_string()
            ),
            (
                "limits.step_floor=50.0".to_string(),
                "step-collapse".to_string()
            ),
        ]
        .into_iter()
        .collect()
    );
    // The summary counts them.
    let sum = read_json(&out.join("summary.json"));
    assert_eq!(
        (sum["members"].as_u64(), sum["recorded"].as_u64()),
        (Some(5), Some(5))
    );
    let diverged: u64 = sum["cells"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["counts"]["lost"].as_u64().unwrap())
        .sum();
    assert_eq!(diverged, 4);
}

/// A record that cannot be written stops the study with a message naming it, keeps the records
/// already written, and leaves the rest to `--resume`. (The tests may run as root, which writes
/// into read-only directories; a directory standing where the record goes fails for anyone.)
#[test]
fn a_write_error_stops_the_study_and_keeps_what_was_written() {
    use sph_experiments::cli::try_main_with;
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let study = sph_experiments::study::Study::load(&quick()).unwrap();
    let blocked = &study.members[2].id;
    let members = out.join("members");
    std::fs::create_dir_all(members.join(format!("{blocked}.json"))).unwrap();
    let file = quick();
    let args = [
        "sphx",
        "study",
        s(&file),
        "--out",
        s(&out),
        "--jobs",
        "1",
        "--quiet",
    ];
    let f = try_main_with(args.iter().map(std::ffi::OsString::from))
        .expect_err("a record that cannot be written stops the study");
    assert_eq!(f.code, 1, "{}", f.message);
    assert!(
        f.message.contains(&format!("{blocked}.json")) && f.message.contains("--resume"),
        "{}",
        f.message
    );
    // The members before it are kept, complete; it and the ones after it were not written.
    let written: Vec<String> = std::fs::read_dir(&members)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert!(
        !written.is_empty() && written.len() < study.members.len() - 1,
        "{written:?}"
    );
    for name in &written {
        assert!(name.ends_with(".json"), "a temporary file is left: {name}");
        let r = read_json(&members.join(name));
        assert_eq!(r["status"], "finished", "{name}");
    }
    assert!(!out.join("summary.json").exists());
    // Once the path is free, --resume runs the rest to the full set.
    std::fs::remove_dir(members.join(format!("{blocked}.json"))).unwrap();
    run(&[
        "study",
        s(&quick()),
        "--out",
        s(&out),
        "--resume",
        "--quiet",
    ]);
    assert_eq!(records(&out).len(), study.members.len());
}

/// `summarize --study FILE` gives a finished study the page of a restyled file (other plots,
/// comparisons, description) without a rerun; a file that defines other members is refused,
/// naming what differs, and leaves the directory as it was.
#[test]
fn a_study_page_is_restyled_from_its_file_without_a_rerun() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("restyled");
    copy_study(quick_study(), &dir);
    let text = std::fs::read_to_string(quick()).unwrap();
    let restyled = tmp.path().join("restyled.toml");
    std::fs::write(
        &restyled,
        text.replace("survival_by = \"scheme\"", "survival_by = \"dt_factor\"")
            .replace("Smoke study:", "Restyled smoke study:"),
    )
    .unwrap();
    // A study.json written with each member's configuration (as older builds wrote it) reads
    // as well, and is rewritten by its entries alone.
    let mut full = read_json(&dir.join("study.json"));
    let configs: std::collections::BTreeMap<String, Value> = records(&dir)
        .into_iter()
        .map(|(_, r)| {
            let id = r["member"]["id"].as_str().unwrap().to_string();
            (id, r["member"]["config"].clone())
        })
        .collect();
    for m in full["study"]["members"].as_array_mut().unwrap() {
        let c = configs[m["id"].as_str().unwrap()].clone();
        m.as_object_mut().unwrap().insert("config".into(), c);
    }
    std::fs::write(dir.join("study.json"), full.to_string()).unwrap();
    let before = std::fs::read_to_string(dir.join("study.json")).unwrap();
    run(&["summarize", s(&dir), "--study", s(&restyled)]);
    let head: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("study.json")).unwrap()).unwrap();
    let old: serde_json::Value = serde_json::from_str(&before).unwrap();
    assert_eq!(head["study"]["plots"]["survival_by"], "dt_factor");
    assert!(head["study"]["description"]
        .as_str()
        .unwrap()
        .starts_with("Restyled"));
    // What the records were run under stays: members, hash, provenance.
    let ids = |h: &Value| -> Vec<Value> {
        let ms = h["study"]["members"].as_array().unwrap();
        ms.iter().map(|m| m["id"].clone()).collect()
    };
    assert_eq!(ids(&head), ids(&old));
    assert!(head["study"]["members"]
        .as_array()
        .unwrap()
        .iter()
        .all(|m| m.get("config").is_none()));
    assert_eq!(
        head["study"]["definition_hash"],
        old["study"]["definition_hash"]
    );
    assert_eq!(head["git_commit"], old["git_commit"]);
    let sum = read_json(&dir.join("summary.json"));
    assert_eq!(sum["recorded"], 8, "every record still counts");
    let page = std::fs::read_to_string(dir.join("index.html")).unwrap();
    assert!(
        page.contains("Restyled smoke study"),
        "the page takes the file's words"
    );
    // Another horizon is another study: refused with exit 2, naming the field.
    let other = tmp.path().join("other.toml");
    std::fs::write(&other, text.replace("horizon_s = 5.0", "horizon_s = 4.5")).unwrap();
    let now = std::fs::read_to_string(dir.join("study.json")).unwrap();
    let args = ["sphx", "summarize", s(&dir), "--study", s(&other)];
    let f = sph_experiments::cli::try_main_with(args.iter().map(std::ffi::OsString::from))
        .expect_err("another horizon is refused");
    assert_eq!(f.code, 2, "{}", f.message);
    assert!(f.message.contains("horizon_s differs"), "{}", f.message);
    assert_eq!(
        std::fs::read_to_string(dir.join("study.json")).unwrap(),
        now
    );
}

/// `study FILE --only ID` reruns one member: the same record as the whole study wrote for it
/// (bit for bit but the timing), and its figures and page beside it; an unknown id is bad
/// input.
#[test]
fn one_member_reruns_alone_with_its_record_and_figures() {
    let all = records(quick_study());
    let (name, whole) = all
        .iter()
        .find(|(_, r)| r["status"] == "finished" && r["report"]["outcome"] == "ok")
        .expect("a finished member");
    let id = name.trim_end_matches(".json");
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("one");
    run(&[
        "study",
        s(&quick()),
        "--only",
        id,
        "--out",
        s(&out),
        "--quiet",
    ]);
    let alone = records(&out);
    assert_eq!(alone.len(), 1, "one record");
    assert_eq!(&alone[0].0, name);
    assert_eq!(alone[0].1["report"], whole["report"], "the same record");
    let page = std::fs::read_to_string(out.join("members").join(id).join("index.html")).unwrap();
    assert!(page.contains("<section class=\"finding\">"), "its page");
    for f in ["fig3.svg", "error.svg"] {
        assert!(out.join("members").join(id).join(f).is_file(), "{f}");
    }
    let file = quick();
    let args = [
        "sphx",
        "study",
        s(&file),
        "--only",
        "0000",
        "--out",
        s(&out),
    ];
    let f = sph_experiments::cli::try_main_with(args.iter().map(std::ffi::OsString::from))
        .expect_err("an unknown id");
    assert_eq!(f.code, 2, "{}", f.message);
    assert!(f.message.contains("only"), "{}", f.message);
}

#[test]
fn a_heat_map_side_joins_axes_into_the_combinations_the_members_have() {
    // Rows over scheme + wall with one combination excluded: three rows, not four; both maps
    // drawn, and the page names the cells every member held.
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("joined.toml");
    std::fs::write(
        &file,
        r#"[study]
name = "joined"
description = "t"
stage = "t"
reproduction = "fig3"
horizon_s = 5.0
sample_interval_s = 0.1
seeds = 1

[drift]
departure_tol = 0.01

[base]
"scene.nx" = 10
"scene.ny" = 20
layout = "jittered"

[axes]
scheme = ["sph", "fpm"]
wall = ["repulsive", "adami"]
jitter = [0.05, 0.1]

[[exclude]]
scheme = "sph"
wall = "adami"

[plots]
heatmap = ["jitter", "scheme+wall"]
heatmap_value = "both"
"#,
    )
    .unwrap();
    let out = tmp.path().join("out");
    run(&[
        "study",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    let summary = sph_experiments::analysis::summary::summarize(&out).unwrap();
    let h = summary.page.heatmap.as_ref().expect("the stable fractions");
    let o = summary
        .page
        .onset_heatmap
        .as_ref()
        .expect("the median onsets");
    assert_eq!(h.x_labels, ["0.05", "0.1"]);
    assert_eq!(
        h.y_labels,
        ["sph, repulsive", "fpm, repulsive", "fpm, adami"]
    );
    assert_eq!(
        (o.x_labels.clone(), o.y_labels.clone()),
        (h.x_labels.clone(), h.y_labels.clone())
    );
    assert!(!h.onset && o.onset);
    assert!(h
        .values
        .iter()
        .flatten()
        .all(|v| v.is_some_and(|v| (0.0..=1.0).contains(&v))));
    for f in ["heatmap.svg", "heatmap-onset.svg"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let page = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(page.contains("Atlas") && page.contains("Steady to 5 s in every member"));
    // A side naming an axis the study does not have is refused with the field.
    let bad = tmp.path().join("bad.toml");
    let text = std::fs::read_to_string(&file).unwrap();
    std::fs::write(&bad, text.replace("scheme+wall", "scheme+kernel")).unwrap();
    let err = sph_experiments::cli::try_main_with(
        ["sphx", "study", bad.to_str().unwrap(), "--dry-run"].map(std::ffi::OsString::from),
    )
    .expect_err("refused");
    assert!(err.message.contains("plots.heatmap"), "{}", err.message);
}

/// What `sphx ARGS` prints on standard output, run in a child process of this test binary
/// (arguments without spaces).
fn printed(args: &[&str]) -> String {
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "--ignored",
            "--exact",
            "study::child_runs_a_study",
            "--nocapture",
            "--test-threads",
            "1",
        ])
        .env("SPHX_STUDY_ARGS", args.join(" "))
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "sphx {args:?}: {text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    text
}

/// The quick study run as three shards (`--shard K/3`), once for the test binary: shard K in
/// `thirds()[K - 1]`. Tests copy a shard before changing it.
fn thirds() -> [PathBuf; 3] {
    static DIR: std::sync::OnceLock<tempfile::TempDir> = std::sync::OnceLock::new();
    let root = DIR.get_or_init(|| {
        let tmp = tempfile::tempdir().unwrap();
        for k in 1..=3 {
            run(&[
                "study",
                s(&quick()),
                "--out",
                s(&tmp.path().join(format!("s{k}"))),
                "--shard",
                &format!("{k}/3"),
                "--quiet",
            ]);
        }
        tmp
    });
    [1, 2, 3].map(|k| root.path().join(format!("s{k}")))
}

/// A refused `sphx ARGS`: its exit code and message.
fn refusal(args: &[&str]) -> (u8, String) {
    let all = std::iter::once("sphx").chain(args.iter().copied());
    match sph_experiments::cli::try_main_with(all.map(std::ffi::OsString::from)) {
        Ok(()) => panic!("sphx {args:?} succeeded"),
        Err(f) => (f.code, f.message),
    }
}

/// The `<section class="finding">` a study's page leads with.
fn finding(dir: &Path) -> String {
    let page = std::fs::read_to_string(dir.join("index.html")).unwrap();
    page.split("<section class=\"finding\">")
        .nth(1)
        .and_then(|f| f.split("</section>").next())
        .expect("a finding section")
        .to_string()
}

/// The ids of a study directory's member record files.
fn ids(dir: &Path) -> Vec<String> {
    records(dir)
        .into_iter()
        .map(|(name, _)| name.trim_end_matches(".json").to_string())
        .collect()
}

#[test]
fn a_merge_missing_a_shard_is_refused_unless_partial_and_then_says_partial() {
    let tmp = tempfile::tempdir().unwrap();
    let [s1, s2, s3] = thirds();
    let members = read_json(&s1.join("study.json"))["study"]["members"]
        .as_array()
        .unwrap()
        .len();
    assert_eq!(members, 8);
    let missing = ids(&s3);
    assert_eq!(missing.len(), 2, "shard 3/3 of 8 members: indices 2 and 5");
    // Two shards of three: refused as invalid input, naming the missing members and the shard
    // no directory ran, and --partial as the way to merge anyway; nothing is written.
    let out = tmp.path().join("merged");
    let (code, msg) = refusal(&["merge", s(&s1), s(&s2), "--out", s(&out)]);
    assert_eq!(code, 2, "{msg}");
    assert!(
        msg.contains("2 of the study's 8 members have no record"),
        "{msg}"
    );
    for id in &missing {
        assert!(msg.contains(id.as_str()), "{id}: {msg}");
    }
    assert!(msg.contains("shard 3/3 looks missing"), "{msg}");
    assert!(msg.contains("--partial"), "{msg}");
    assert_no_output(&out, "a refused partial merge");
    // With --partial it merges, says so, and the summary and the page's finding say partial.
    let said = printed(&["merge", s(&s1), s(&s2), "--out", s(&out), "--partial"]);
    assert!(
        said.contains(&format!("merged 6 of 8 members into {} (partial)", s(&out))),
        "{said}"
    );
    let sum = read_json(&out.join("summary.json"));
    assert_eq!(
        (sum["recorded"].as_u64(), sum["members"].as_u64()),
        (Some(6), Some(8))
    );
    assert_eq!(sum["partial"], true, "{}", sum["partial"]);
    let found = finding(&out);
    assert!(
        found.contains("partial: 6 of 8 members recorded"),
        "{found}"
    );
    assert_eq!(found.matches("members recorded").count(), 1, "{found}");
    // The missing shard merged in afterwards completes it: every member recorded, two new.
    let said = printed(&["merge", s(&s3), "--out", s(&out)]);
    assert!(
        said.contains(&format!(
            "merged 8 of 8 members into {}, 2 of them new to it",
            s(&out)
        )) && !said.contains("partial"),
        "{said}"
    );
    let sum = read_json(&out.join("summary.json"));
    assert_eq!(sum["partial"], false);
    assert!(!finding(&out).contains("partial"));
}

#[test]
fn a_complete_merge_says_every_member_and_is_not_partial() {
    let tmp = tempfile::tempdir().unwrap();
    let [s1, s2, s3] = thirds();
    let out = tmp.path().join("merged");
    let said = printed(&["merge", s(&s1), s(&s2), s(&s3), "--out", s(&out)]);
    assert!(
        said.contains(&format!("merged 8 of 8 members into {}\n", s(&out))),
        "{said}"
    );
    let sum = read_json(&out.join("summary.json"));
    assert_eq!(
        (sum["recorded"].as_u64(), sum["members"].as_u64()),
        (Some(8), Some(8))
    );
    assert_eq!(sum["partial"], false);
    let found = finding(&out);
    assert!(
        found.contains("8 of 8 members recorded") && !found.contains("partial"),
        "{found}"
    );
}

#[test]
fn a_shard_given_twice_or_shards_of_two_counts_are_refused_as_overlapping() {
    let tmp = tempfile::tempdir().unwrap();
    let [s1, s2, s3] = thirds();
    let out = tmp.path().join("merged");
    // One shard twice: its three members are recorded in both.
    let (code, msg) = refusal(&["merge", s(&s1), s(&s2), s(&s1), s(&s3), "--out", s(&out)]);
    assert_eq!(code, 2, "{msg}");
    assert!(
        msg.contains(&format!(
            "3 members are recorded in both {} and {} (one directory given twice)",
            s(&s1),
            s(&s1)
        )),
        "{msg}"
    );
    assert!(msg.contains("--partial"), "{msg}");
    assert_no_output(&out, "a refused overlapping merge");
    // Shards of two counts: shard 1/2 (indices 0, 2, 4, 6) shares 0 and 6 with 1/3, 4 with
    // 2/3 and 2 with 3/3; the first pair is named.
    let half = tmp.path().join("half");
    run(&[
        "study",
        s(&quick()),
        "--out",
        s(&half),
        "--shard",
        "1/2",
        "--quiet",
    ]);
    let (code, msg) = refusal(&["merge", s(&s1), s(&s2), s(&s3), s(&half), "--out", s(&out)]);
    assert_eq!(code, 2, "{msg}");
    assert!(
        msg.contains(&format!(
            "2 members are recorded in both {} and {}",
            s(&s1),
            s(&half)
        )) && msg.contains("4 members in all"),
        "{msg}"
    );
    assert_no_output(&out, "a refused merge of two shard counts");
    // With --partial the first directory's record is kept: the merge is complete.
    let said = printed(&[
        "merge",
        s(&s1),
        s(&s1),
        s(&s2),
        s(&s3),
        "--out",
        s(&out),
        "--partial",
    ]);
    assert!(said.contains("merged 8 of 8 members into"), "{said}");
    assert_eq!(read_json(&out.join("summary.json"))["partial"], false);
}

/// Every committed study's member ids are those its study file gives today: the ids are the
/// hash of a canonical form that a field added with its default leaves alone.
#[test]
fn every_committed_studys_member_ids_are_those_of_its_study_file() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut checked = 0;
    for e in std::fs::read_dir(root.join("experiments")).unwrap() {
        let path = e.unwrap().path();
        let Some(name) = path
            .file_name()
            .and_then(|n| n.to_str())
            .and_then(|n| n.strip_suffix(".toml"))
        else {
            continue;
        };
        let summary = root.join(format!("reports/studies/{name}/summary.json"));
        let gz = summary.with_extension("json.gz");
        if !summary.exists() && !gz.exists() {
            continue;
        }
        let study = sph_experiments::study::Study::load(&path).unwrap();
        let expanded: std::collections::BTreeSet<String> =
            study.members.iter().map(|m| m.id.clone()).collect();
        let s = read_json(&summary);
        let committed: std::collections::BTreeSet<String> = s["cells"]
            .as_array()
            .unwrap()
            .iter()
            .flat_map(|c| c["member_ids"].as_array().unwrap().iter())
            .map(|v| v.as_str().unwrap().to_string())
            .collect();
        let stray: Vec<_> = committed.difference(&expanded).collect();
        assert!(
            stray.is_empty(),
            "{name}: committed ids the file no longer gives: {stray:?}"
        );
        if s["partial"] == Value::Bool(false) {
            assert_eq!(committed.len(), expanded.len(), "{name}");
        }
        checked += 1;
    }
    assert!(checked >= 15, "only {checked} committed studies found");
}
