//! Records that prove where they came from: a replay hash in every record, which `sphx verify`
//! replays; records written before it checked against their own samples; a record of another
//! fingerprint kept by `--resume` only if it replays; packed lines equal to their records to
//! the bit; and a build's dirty flag that follows its sources.

use crate::cli::s;
use serde_json::Value;
use sph_experiments::records::{RunReport, REPLAY_STEPS};
use sph_experiments::study::verify::{check, collect, Missing, Verdict};
use std::path::{Path, PathBuf};

fn run(args: &[&str]) -> Result<(), (u8, String)> {
    let all = std::iter::once("sphx").chain(args.iter().copied());
    sph_experiments::cli::try_main_with(all.map(std::ffi::OsString::from))
        .map_err(|f| (f.code, f.message))
}

/// A copy of the quick study's directory (definition, sessions, member records).
fn quick_copy(to: &Path) {
    crate::study::copy_study(crate::study::quick_study(), to);
}

fn member_paths(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir.join("members"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    v.sort();
    v
}

fn edit(p: &Path, f: impl FnOnce(&mut Value)) {
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap();
    f(&mut v);
    std::fs::write(p, serde_json::to_string(&v).unwrap()).unwrap();
}

#[test]
fn every_member_of_a_new_study_carries_a_replay_hash_that_verify_replays() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("q");
    quick_copy(&dir);
    let found = collect(&dir).unwrap();
    assert_eq!(found.entries.len(), 8);
    for e in &found.entries {
        let r = e.replay.as_ref().expect("a replay hash");
        // The stable members hash after 100 steps; those at 8 times the step limit are lost
        // sooner, and hash the state they were lost in.
        assert!(
            r.steps <= REPLAY_STEPS && r.steps > 0,
            "{}: {r:?}",
            e.holder
        );
        assert_eq!(r.by, None, "{}: its own build's hash", e.holder);
        assert_eq!(check(e, Missing::Report), Verdict::Matches, "{}", e.holder);
    }
    assert!(found
        .entries
        .iter()
        .any(|e| e.replay.as_ref().unwrap().steps < REPLAY_STEPS));
    run(&["verify", s(&dir), "--quiet"]).unwrap();
    // A fixed sample: spread evenly over the records in their order, the first included.
    use sph_experiments::study::verify::spread;
    assert_eq!(spread(10, 4), vec![0, 2, 5, 7]);
    assert_eq!(spread(3, 5), vec![0, 1, 2]);
    run(&["verify", s(&dir), "--sample", "3", "--quiet"]).unwrap();
    let (code, msg) = run(&["verify", s(&dir), "--sample", "0"]).unwrap_err();
    assert_eq!(code, 2, "{msg}");
    assert!(msg.contains("sample"), "{msg}");
}

#[test]
fn verify_fails_naming_a_record_whose_hash_or_configuration_was_changed() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("q");
    quick_copy(&dir);
    let files = member_paths(&dir);
    // A hash changed by hand, and a configuration changed under its hash (a later time step).
    edit(&files[0], |v| {
        v["report"]["replay"]["state"] = Value::from("0123456789abcdef");
    });
    edit(&files[1], |v| {
        let dt = v["report"]["case"]["config"]["dt"].as_f64().unwrap();
        v["report"]["case"]["config"]["dt"] = Value::from(dt * (1.0 + 1e-12));
    });
    let found = collect(&dir).unwrap();
    let verdicts: Vec<(String, Verdict)> = found
        .entries
        .iter()
        .map(|e| (e.holder.to_string(), check(e, Missing::Report)))
        .collect();
    let bad: Vec<&(String, Verdict)> = verdicts
        .iter()
        .filter(|(_, v)| !matches!(v, Verdict::Matches))
        .collect();
    assert_eq!(bad.len(), 2, "{verdicts:?}");
    for (holder, v) in &bad {
        assert!(matches!(v, Verdict::Differs { .. }), "{holder}: {v}");
    }
    let (code, msg) = run(&["verify", s(&dir), "--quiet"]).unwrap_err();
    assert_eq!(code, 1, "{msg}");
    assert!(msg.contains("2 of 8 records"), "{msg}");
}

#[test]
fn a_record_without_a_hash_is_checked_against_its_samples_and_given_one_only_if_they_agree() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("q");
    quick_copy(&dir);
    // Two members that ran to their horizon.
    let files: Vec<PathBuf> = member_paths(&dir)
        .into_iter()
        .filter(|p| {
            let v: Value = serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap();
            v["report"]["outcome"] == "ok"
        })
        .collect();
    assert!(files.len() >= 2);
    let hash_of = |p: &Path| {
        let v: Value = serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap();
        v["report"]["replay"].clone()
    };
    let want = hash_of(&files[0]);
    for p in &files[..2] {
        edit(p, |v| {
            v["report"].as_object_mut().unwrap().remove("replay");
        });
    }
    // One stored sample that the configuration does not give: the L-inf error of the first
    // sample after t = 0, off in its last kept digit.
    edit(&files[1], |v| {
        let col = &mut v["report"]["samples"]["linf_rel"];
        let x = col[1].as_f64().unwrap();
        col[1] = Value::from(x * (1.0 + 3e-6));
    });
    let (code, msg) = run(&["verify", s(&dir), "--quiet"]).unwrap_err();
    assert_eq!(code, 1);
    assert!(msg.contains("2 of 8"), "{msg}");
    let before = std::fs::read(&files[1]).unwrap();
    let (code, msg) = run(&["verify", s(&dir), "--backfill", "--quiet"]).unwrap_err();
    assert_eq!(code, 1);
    assert!(msg.contains("1 of 8"), "{msg}");
    // The agreeing record has the hash its own run took, now with the build that found it.
    let got = hash_of(&files[0]);
    assert_eq!(got["state"], want["state"]);
    assert_eq!(got["steps"], want["steps"]);
    assert!(got["by"]["physics"].is_string(), "{got}");
    // The other is left as it was, and says what differs.
    assert_eq!(std::fs::read(&files[1]).unwrap(), before);
    let e = collect(&dir)
        .unwrap()
        .entries
        .into_iter()
        .find(|e| e.replay.is_none())
        .unwrap();
    match check(&e, Missing::Check) {
        Verdict::SamplesDiffer(d) => assert_eq!(d.field, "linf_rel", "{d}"),
        v => panic!("{v}"),
    }
    // Backfilled, the record is held to its hash as any other.
    let e = collect(&dir)
        .unwrap()
        .entries
        .into_iter()
        .find(|e| e.replay.as_ref().is_some_and(|r| r.by.is_some()))
        .unwrap();
    assert_eq!(check(&e, Missing::Report), Verdict::Matches);
}

#[test]
fn resume_keeps_a_record_of_another_fingerprint_only_if_it_replays() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("q");
    quick_copy(&dir);
    let files = member_paths(&dir);
    let study = sph_experiments::study::Study::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../experiments/quick.toml"),
    )
    .unwrap();
    let member = |p: &Path| {
        let id = p.file_stem().unwrap().to_string_lossy().to_string();
        study.members.iter().find(|m| m.id == id).unwrap().clone()
    };
    let other = |v: &mut Value| {
        v["physics"] = Value::from("0000000000000000");
        v["report"]["physics"] = Value::from("0000000000000000");
    };
    edit(&files[0], other);
    edit(&files[1], |v| {
        other(v);
        v["report"]["replay"]["state"] = Value::from("0123456789abcdef");
    });
    edit(&files[2], |v| {
        other(v);
        v["report"].as_object_mut().unwrap().remove("replay");
    });
    let verdict = |p: &Path| sph_experiments::study::verify_record(p, &study, &member(p), false);
    assert_eq!(verdict(&files[0]), Ok(()));
    let e = verdict(&files[1]).unwrap_err();
    assert!(e.contains("does not replay"), "{e}");
    let e = verdict(&files[2]).unwrap_err();
    assert!(e.contains("no replay hash"), "{e}");
}

/// Every float of `a` and `b` at the same paths, as bits: (path, a, b) where they differ.
fn float_diffs(a: &Value, b: &Value, at: &str, out: &mut Vec<(String, f64, f64)>) {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            for (k, v) in x {
                if let Some(w) = y.get(k) {
                    float_diffs(v, w, &format!("{at}.{k}"), out);
                }
            }
        }
        (Value::Array(x), Value::Array(y)) => {
            for (i, (v, w)) in x.iter().zip(y).enumerate() {
                float_diffs(v, w, &format!("{at}[{i}]"), out);
            }
        }
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            if x.to_bits() != y.to_bits() {
                out.push((at.to_string(), x, y));
            }
        }
        _ => {}
    }
}

#[test]
fn packed_lines_hold_the_floats_of_their_records_to_the_bit() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("q");
    quick_copy(&dir);
    run(&["pack", s(&dir)]).unwrap();
    let lines = std::fs::read_to_string(dir.join("members.jsonl")).unwrap();
    let mut compared = 0;
    for line in lines.lines() {
        let packed: Value = serde_json::from_str(line).unwrap();
        let id = packed["member"]["id"].as_str().unwrap();
        let full: Value = serde_json::from_str(
            &std::fs::read_to_string(dir.join("members").join(format!("{id}.json"))).unwrap(),
        )
        .unwrap();
        let mut diffs = Vec::new();
        float_diffs(&packed, &full, "", &mut diffs);
        assert!(diffs.is_empty(), "{id}: {diffs:?}");
        let samples = &packed["report"]["samples"]["t"];
        compared += samples.as_array().unwrap().len();
    }
    assert!(compared > 20, "{compared} samples");
    // The definition's floats read back as written: the member's configuration in a packed
    // line is the one its run had, so a replay from it is the run.
    let m: sph_experiments::study::MemberRecord =
        sph_experiments::records::read_json(&member_paths(&dir)[0]).unwrap();
    let r = m.report.unwrap();
    let text = sph_experiments::records::json_text(&r).unwrap();
    let back: RunReport = sph_experiments::records::from_json_text(&text).unwrap();
    assert_eq!(
        serde_json::to_string(&back.case.config).unwrap(),
        serde_json::to_string(&r.case.config).unwrap()
    );
    // Numbers as records hold them, full and rounded to the series' digits, over the
    // magnitudes of the records: serde_json's default parser reads about one in two hundred of
    // them one ulp off.
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let mut off = Vec::new();
    for _ in 0..20_000 {
        let x: f64 = rng.random::<f64>() * 10f64.powi(rng.random_range(-9..4));
        for v in [x, sph_experiments::records::round_sig(x, 7)] {
            let y: f64 = serde_json::from_str(&serde_json::to_string(&v).unwrap()).unwrap();
            if y.to_bits() != v.to_bits() {
                off.push(v);
            }
        }
    }
    assert!(
        off.is_empty(),
        "{} numbers read back otherwise: {:?}",
        off.len(),
        &off[..off.len().min(5)]
    );
}

/// Every committed record, replayed (a few seconds a hundred): each one's replay hash (its
/// own, or the one `verify --backfill` gave it once its samples replayed) is what this build
/// computes.
#[test]
fn every_committed_record_replays() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../reports");
    let found = collect(&root).unwrap();
    assert!(found.entries.len() > 600, "{} records", found.entries.len());
    let bad: Vec<String> = {
        use rayon::prelude::*;
        found
            .entries
            .par_iter()
            .filter_map(|e| {
                let v = check(e, Missing::Report);
                (v != Verdict::Matches).then(|| format!("{}: {v}", e.holder))
            })
            .collect()
    };
    assert!(bad.is_empty(), "{}", bad.join("\n"));
    // And every one of them has a hash.
    let without: Vec<String> = found
        .entries
        .iter()
        .filter(|e| e.replay.is_none())
        .map(|e| e.holder.to_string())
        .collect();
    assert!(
        without.is_empty(),
        "records without a replay hash: {without:?}"
    );
}

/// The build script reruns when a source of the binary or git's state changes, so that the
/// commit a record names (and its `-dirty`) is the build's: the watch list it gave cargo.
#[test]
fn the_build_script_watches_the_sources_and_gits_state() {
    let exe = std::env::current_exe().unwrap();
    let build = exe.parent().unwrap().parent().unwrap().join("build");
    let outputs: Vec<String> = std::fs::read_dir(&build)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .is_some_and(|n| n.to_string_lossy().starts_with("sph-experiments-"))
        })
        .filter_map(|p| std::fs::read_to_string(p.join("output")).ok())
        .filter(|t| t.contains("SPHX_PHYSICS"))
        .collect();
    assert!(
        !outputs.is_empty(),
        "no build script output in {}",
        build.display()
    );
    for out in outputs {
        let watched: Vec<&str> = out
            .lines()
            .filter_map(|l| l.strip_prefix("cargo:rerun-if-changed="))
            .collect();
        for want in [
            "src",
            "../sph-core/src",
            "../../Cargo.lock",
            "../../tests/golden/path-hashes.txt",
        ] {
            assert!(watched.contains(&want), "{want} not watched: {watched:?}");
        }
        assert!(
            watched.iter().any(|w| w.ends_with("/index")),
            "git's index not watched: {watched:?}"
        );
        assert!(
            watched.iter().any(|w| w.ends_with("/HEAD")),
            "git's HEAD not watched: {watched:?}"
        );
    }
}

#[test]
fn merge_takes_shards_of_another_fingerprint_only_where_their_records_replay() {
    let tmp = tempfile::tempdir().unwrap();
    let all = tmp.path().join("all");
    quick_copy(&all);
    let files = member_paths(&all);
    // Two shards of the same study, the second's records written (so they say) by a build of
    // another fingerprint.
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    for (dir, part) in [(&a, &files[..4]), (&b, &files[4..])] {
        std::fs::create_dir_all(dir.join("members")).unwrap();
        for f in ["study.json", "sessions.json"] {
            std::fs::copy(all.join(f), dir.join(f)).unwrap();
        }
        for p in part {
            std::fs::copy(p, dir.join("members").join(p.file_name().unwrap())).unwrap();
        }
    }
    let foreign = |v: &mut Value| {
        v["physics"] = Value::from("0000000000000000");
        v["report"]["physics"] = Value::from("0000000000000000");
    };
    for p in member_paths(&b) {
        edit(&p, foreign);
    }
    let out = tmp.path().join("merged");
    run(&["merge", s(&a), s(&b), "--out", s(&out)]).unwrap();
    // One of them no longer replays: the shards are of two physics.
    let first = &member_paths(&b)[0];
    edit(first, |v| {
        v["report"]["replay"]["state"] = Value::from("0123456789abcdef");
    });
    let out2 = tmp.path().join("merged2");
    let (code, msg) = run(&["merge", s(&a), s(&b), "--out", s(&out2)]).unwrap_err();
    assert_eq!(code, 1, "{msg}");
    assert!(msg.contains("other physics"), "{msg}");
    assert!(!out2.exists());
}
