//! `sphx pack`: a study directory's member records in compact form, one line each in
//! `members.jsonl`. A directory that holds only that file summarizes to the same
//! `summary.json`, resumes without rerunning its members and merges as the full records do; a
//! damaged line is an error naming the file and the line.

use crate::cli::{assert_no_output, read_json, s};
use std::path::{Path, PathBuf};

fn quick() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../experiments/quick.toml")
}

fn run(args: &[&str]) {
    let all = std::iter::once("sphx").chain(args.iter().copied());
    if let Err(f) = sph_experiments::cli::try_main_with(all.map(std::ffi::OsString::from)) {
        panic!("sphx {args:?}: exit {}: {}", f.code, f.message);
    }
}

/// The refusal of a command that must fail: its exit code and message.
fn refused(args: &[&str]) -> (u8, String) {
    let all = std::iter::once("sphx").chain(args.iter().copied());
    match sph_experiments::cli::try_main_with(all.map(std::ffi::OsString::from)) {
        Ok(()) => panic!("sphx {args:?} succeeded"),
        Err(f) => (f.code, f.message),
    }
}

/// A copy of a study directory's definition, sessions and those of its member records that
/// `keep` picks by file name.
fn copy_study(from: &Path, to: &Path, keep: impl Fn(usize) -> bool) {
    std::fs::create_dir_all(to.join("members")).unwrap();
    for f in ["study.json", "sessions.json"] {
        std::fs::copy(from.join(f), to.join(f)).unwrap();
    }
    let mut files: Vec<PathBuf> = std::fs::read_dir(from.join("members"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    for (k, p) in files.iter().enumerate() {
        if keep(k) {
            std::fs::copy(p, to.join("members").join(p.file_name().unwrap())).unwrap();
        }
    }
}

/// Pack `dir` and remove its full records, leaving `members.jsonl` alone.
fn pack_only(dir: &Path) {
    run(&["pack", s(dir)]);
    std::fs::remove_dir_all(dir.join("members")).unwrap();
}

fn bytes(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The ids of the member records of `dir/members/`.
fn member_files(dir: &Path) -> Vec<String> {
    let Ok(entries) = std::fs::read_dir(dir.join("members")) else {
        return Vec::new();
    };
    let mut ids: Vec<String> = entries
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    ids.sort();
    ids
}

#[test]
fn a_packed_study_summarizes_and_resumes_as_its_full_records() {
    let tmp = tempfile::tempdir().unwrap();
    let (full, packed) = (tmp.path().join("full"), tmp.path().join("packed"));
    copy_study(crate::study::quick_study(), &full, |_| true);
    run(&["summarize", s(&full)]);
    copy_study(&full, &packed, |_| true);
    run(&["pack", s(&packed)]);
    // One line per member, in id order, each far smaller than its record.
    let ids = member_files(&full);
    assert_eq!(ids.len(), 8);
    let text = std::fs::read_to_string(packed.join("members.jsonl")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let line_ids: Vec<String> = lines
        .iter()
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).unwrap();
            v["member"]["id"].as_str().unwrap().to_string()
        })
        .collect();
    assert_eq!(line_ids, ids, "one line per member, in id order");
    let full_bytes: u64 = ids
        .iter()
        .map(|id| {
            std::fs::metadata(full.join("members").join(format!("{id}.json")))
                .unwrap()
                .len()
        })
        .sum();
    assert!(
        (text.len() as u64) * 2 < full_bytes,
        "{} bytes packed against {full_bytes}",
        text.len()
    );
    // Without its full records the directory summarizes to the same summary, byte for byte.
    std::fs::remove_dir_all(packed.join("members")).unwrap();
    run(&["summarize", s(&packed)]);
    assert_eq!(
        bytes(&packed.join("summary.json")),
        bytes(&full.join("summary.json")),
        "summary.json from members.jsonl"
    );
    let page = std::fs::read_to_string(packed.join("index.html")).unwrap();
    assert!(
        page.contains(r#"<a href="members.jsonl">"#),
        "the page links it"
    );
    // Packing the packed records again gives the same file.
    run(&["pack", s(&packed)]);
    assert_eq!(bytes(&packed.join("members.jsonl")), text.as_bytes());
    // --resume takes the packed members as finished: it runs none of them.
    run(&[
        "study",
        s(&quick()),
        "--out",
        s(&packed),
        "--resume",
        "--quiet",
    ]);
    let sessions = read_json(&packed.join("sessions.json"));
    let last = sessions["sessions"].as_array().unwrap().last().unwrap();
    assert_eq!(last["members_run"], 0, "{last}");
    assert!(member_files(&packed).is_empty(), "no member rerun");
    // A full record takes precedence over the line of the same member.
    let id = &ids[0];
    let mut rec = read_json(&full.join("members").join(format!("{id}.json")));
    rec["report"]["perf"]["wall_s"] = serde_json::json!(1234.5);
    std::fs::create_dir_all(packed.join("members")).unwrap();
    std::fs::write(
        packed.join("members").join(format!("{id}.json")),
        rec.to_string(),
    )
    .unwrap();
    run(&["summarize", s(&packed)]);
    let sum = read_json(&packed.join("summary.json"));
    let row = sum["cells"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|c| c["member_rows"].as_array().unwrap())
        .find(|m| m["id"] == id.as_str())
        .unwrap()
        .clone();
    assert_eq!(row["wall_s"], 1234.5, "{row}");
}

#[test]
fn merged_packed_shards_equal_merged_full_shards() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = |n: &str| tmp.path().join(n);
    let fixture = crate::study::quick_study();
    // Two shards of the quick study, each with half its records, full and packed.
    copy_study(fixture, &dir("s1"), |k| k % 2 == 0);
    copy_study(fixture, &dir("s2"), |k| k % 2 == 1);
    copy_study(fixture, &dir("p1"), |k| k % 2 == 0);
    copy_study(fixture, &dir("p2"), |k| k % 2 == 1);
    pack_only(&dir("p1"));
    pack_only(&dir("p2"));
    run(&[
        "merge",
        s(&dir("s1")),
        s(&dir("s2")),
        "--out",
        s(&dir("mf")),
    ]);
    run(&[
        "merge",
        s(&dir("p1")),
        s(&dir("p2")),
        "--out",
        s(&dir("mp")),
    ]);
    run(&[
        "merge",
        s(&dir("s1")),
        s(&dir("p2")),
        "--out",
        s(&dir("mx")),
    ]);
    assert_eq!(member_files(&dir("mf")).len(), 8, "the full records copied");
    assert!(
        member_files(&dir("mp")).is_empty(),
        "no full record to copy"
    );
    for m in ["mp", "mx"] {
        for f in ["summary.json", "members.jsonl"] {
            assert_eq!(
                bytes(&dir(m).join(f)),
                bytes(&dir("mf").join(f)),
                "{m}/{f} against the merge of the full shards"
            );
        }
    }
    // The merged members.jsonl is the pack of the whole study.
    let whole = dir("whole");
    copy_study(fixture, &whole, |_| true);
    run(&["pack", s(&whole)]);
    assert_eq!(
        bytes(&dir("mp").join("members.jsonl")),
        bytes(&whole.join("members.jsonl"))
    );
    // A packed record of other physics (its fingerprint another build's, and the state its
    // replay hash names one this build does not reach) is refused, named by its file and line,
    // before anything is written.
    let physics: &str = &sph_experiments::records::Provenance::current().physics;
    let lines = dir("p2").join("members.jsonl");
    let text = std::fs::read_to_string(&lines).unwrap();
    let (first, rest) = text.split_once('\n').unwrap();
    let mut line: serde_json::Value =
        serde_json::from_str(&first.replace(physics, "0123456789abcdef")).unwrap();
    line["report"]["replay"]["state"] = serde_json::Value::from("fedcba9876543210");
    std::fs::write(&lines, format!("{line}\n{rest}")).unwrap();
    let out = dir("refused");
    let (code, msg) = refused(&["merge", s(&dir("p1")), s(&dir("p2")), "--out", s(&out)]);
    assert_eq!(code, 1, "{msg}");
    assert!(
        msg.contains("members.jsonl:1") && msg.contains("0123456789abcdef"),
        "{msg}"
    );
    assert_no_output(&out, "merge of two physics");
    // So is a shard of another study definition, whatever form its records take.
    std::fs::write(&lines, &text).unwrap();
    let study = dir("p2").join("study.json");
    let head = std::fs::read_to_string(&study).unwrap();
    let hash = read_json(&study)["study"]["definition_hash"]
        .as_str()
        .unwrap()
        .to_string();
    std::fs::write(&study, head.replace(&hash, "0000000000000000")).unwrap();
    let (_, msg) = refused(&["merge", s(&dir("p1")), s(&dir("p2")), "--out", s(&out)]);
    assert!(msg.contains("another study definition"), "{msg}");
    assert_no_output(&out, "merge of two definitions");
}

#[test]
fn a_damaged_line_of_members_jsonl_is_an_error_naming_it() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("packed");
    copy_study(crate::study::quick_study(), &dir, |_| true);
    pack_only(&dir);
    let lines = dir.join("members.jsonl");
    let text = std::fs::read_to_string(&lines).unwrap();
    let mut rows: Vec<String> = text.lines().map(str::to_string).collect();
    // A line cut short, as a bad edit or an unresolved merge conflict leaves it.
    rows[2] = rows[2][..rows[2].len() / 2].to_string();
    std::fs::write(&lines, rows.join("\n") + "\n").unwrap();
    let name = lines.display().to_string();
    for args in [
        vec!["summarize", s(&dir)],
        vec![
            "study",
            s(&quick()),
            "--out",
            s(&dir),
            "--resume",
            "--quiet",
        ],
        vec!["merge", s(&dir), "--out", s(&tmp.path().join("merged"))],
        vec!["pack", s(&dir)],
    ] {
        let (code, msg) = refused(&args);
        assert_eq!(code, 1, "{args:?}: {msg}");
        assert!(
            msg.contains(&format!("{name}:3: not a packed member record")),
            "{args:?}: {msg}"
        );
    }
    assert!(member_files(&dir).is_empty(), "--resume ran nothing");
    // A line that is JSON but not a record, and a member's second line, are named too.
    rows[2] = r#"{"member": 1}"#.to_string();
    std::fs::write(&lines, rows.join("\n") + "\n").unwrap();
    let (_, msg) = refused(&["summarize", s(&dir)]);
    assert!(
        msg.contains(&format!("{name}:3: not a packed member record")),
        "{msg}"
    );
    rows[2] = rows[1].clone();
    std::fs::write(&lines, rows.join("\n") + "\n").unwrap();
    let (_, msg) = refused(&["summarize", s(&dir)]);
    assert!(msg.contains(&format!("{name}:3: a second record")), "{msg}");
}

/// Run the study `toml` into `dir/full`, copy it to `dir/packed`, pack that and remove its
/// full records; returns both summaries' text after summarizing each.
fn full_and_packed(dir: &Path, toml: &str) -> (String, String) {
    let file = dir.join("study.toml");
    std::fs::write(&file, toml).unwrap();
    let (full, packed) = (dir.join("full"), dir.join("packed"));
    run(&["study", s(&file), "--out", s(&full), "--quiet"]);
    copy_study(&full, &packed, |_| true);
    pack_only(&packed);
    run(&["summarize", s(&packed)]);
    let text = |d: &Path| std::fs::read_to_string(d.join("summary.json")).unwrap();
    (text(&full), text(&packed))
}

#[test]
fn packed_records_keep_table_1s_claim_and_the_vortex_fit() {
    // The coarse channel to 30 s: Table 1's claim member by member (held by FPM, not by SPH).
    let tmp = tempfile::tempdir().unwrap();
    let (full, packed) = full_and_packed(
        tmp.path(),
        r#"
[study]
name = "claim-small"
reproduction = "fig3"
horizon_s = 30.0
sample_interval_s = 0.1

[base]
"scene.nx" = 10
"scene.ny" = 20
layout = "jittered"
jitter = 0.05
dt_factor = 0.9

[axes]
scheme = ["sph", "fpm"]
"#,
    );
    assert_eq!(packed, full, "the channel's summary");
    let sum: serde_json::Value = serde_json::from_str(&full).unwrap();
    let held: Vec<u64> = sum["cells"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["claim"]["held"].as_u64().expect("a claim"))
        .collect();
    assert_eq!(held, [0, 1], "{sum}");
    // The vortex: each sample's L1 error and the decay fitted over all of them (FPM alone is
    // lost, its last L1 errors not finite).
    let tmp = tempfile::tempdir().unwrap();
    let (full, packed) = full_and_packed(
        tmp.path(),
        r#"
[study]
name = "tg-small"
horizon_s = 0.6
sample_interval_s = 0.02
record_interval_s = 0.04

[base]
scene = "taylor-green"
scheme = "fpm"
kernel = "quintic-spline"
h_ratio = 1.0
eos = "offset"
"scene.nx" = 24
"scene.ny" = 24

[axes]
shifting = [0.0, 0.1]
"#,
    );
    assert_eq!(packed, full, "the vortex's summary");
    let sum: serde_json::Value = serde_json::from_str(&full).unwrap();
    assert!(sum["cells"][1]["vortex"]["decay_error"]["median"].is_number());
}

fn gunzip(gz: &[u8]) -> Vec<u8> {
    let mut text = Vec::new();
    std::io::Read::read_to_end(&mut flate2::read::GzDecoder::new(gz), &mut text).unwrap();
    text
}

#[test]
fn packed_records_compressed_read_as_the_plain_lines() {
    // `pack --gzip`: the same lines in members.jsonl.gz, and summary.json and study.json as
    // .json.gz, each plain file removed; without the full records the directory summarizes to
    // the same bytes, --resume runs nothing and keeps the compressed form, the same records
    // give the same compressed bytes, and `pack` without --gzip brings the plain files back.
    let tmp = tempfile::tempdir().unwrap();
    let (full, packed) = (tmp.path().join("full"), tmp.path().join("packed"));
    copy_study(crate::study::quick_study(), &full, |_| true);
    run(&["summarize", s(&full)]);
    copy_study(&full, &packed, |_| true);
    run(&["pack", s(&packed)]);
    let plain = bytes(&packed.join("members.jsonl"));
    let study = bytes(&packed.join("study.json"));
    run(&["pack", s(&packed), "--gzip"]);
    for f in ["members.jsonl", "summary.json", "study.json"] {
        assert!(!packed.join(f).exists(), "{f}: one form at a time");
    }
    let gz = bytes(&packed.join("members.jsonl.gz"));
    assert!(
        gz.len() * 3 < plain.len(),
        "{} compressed against {}",
        gz.len(),
        plain.len()
    );
    assert_eq!(gunzip(&gz), plain, "the same lines");
    assert_eq!(gunzip(&bytes(&packed.join("study.json.gz"))), study);
    std::fs::remove_dir_all(packed.join("members")).unwrap();
    run(&["summarize", s(&packed)]);
    assert!(!packed.join("summary.json").exists(), "kept compressed");
    assert_eq!(
        gunzip(&bytes(&packed.join("summary.json.gz"))),
        bytes(&full.join("summary.json"))
    );
    let page = std::fs::read_to_string(packed.join("index.html")).unwrap();
    assert!(
        page.contains(r#"<a href="summary.json.gz">"#)
            && page.contains(r#"<a href="study.json.gz">"#),
        "the page links the files that are there"
    );
    run(&["pack", s(&packed), "--gzip"]);
    assert_eq!(bytes(&packed.join("members.jsonl.gz")), gz, "deterministic");
    run(&[
        "study",
        s(&quick()),
        "--out",
        s(&packed),
        "--resume",
        "--quiet",
    ]);
    let sessions = read_json(&packed.join("sessions.json"));
    let last = sessions["sessions"].as_array().unwrap().last().unwrap();
    assert_eq!(last["members_run"], 0, "{last}");
    assert!(
        !packed.join("study.json").exists() && packed.join("study.json.gz").is_file(),
        "a resumed study keeps its definition compressed"
    );
    // The resumed session is in the summary now: the plain form is the compressed one's text.
    let kept = gunzip(&bytes(&packed.join("summary.json.gz")));
    run(&["pack", s(&packed)]);
    for f in ["members.jsonl.gz", "summary.json.gz", "study.json.gz"] {
        assert!(!packed.join(f).exists(), "{f}: back to the plain form");
    }
    let text = |b: Vec<u8>| String::from_utf8(b).unwrap();
    assert_eq!(text(bytes(&packed.join("summary.json"))), text(kept));
    assert!(
        bytes(&packed.join("members.jsonl")) == plain,
        "the same lines"
    );
}
