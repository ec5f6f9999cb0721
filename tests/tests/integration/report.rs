//! The JSON reports as written: samples as columns, measured series to 7 significant digits,
//! the run's definition and drift assessment exact, and the sample lookups the pages use.

use serde_json::{json, Value};
use sph_core::diagnostics::Sample;
use sph_core::{RunConfig, Scheme};
use sph_experiments::records::{from_json_text, json_text, round_sig, RunReport, SERIES_DIGITS};
use sph_experiments::run::Progress;
use sph_experiments::run::{run_case, CaseSpec};
use sph_tests::jittered;

#[test]
fn round_sig_keeps_the_stated_digits() {
    assert_eq!(round_sig(0.002_812_345_678_9, 7), 0.002_812_346);
    assert_eq!(round_sig(-123_456_789.0, 3), -123_000_000.0);
    assert_eq!(round_sig(2.5e-5, 7), 2.5e-5);
    assert_eq!(round_sig(0.0, 7), 0.0);
    assert!(round_sig(f64::NAN, 7).is_nan());
    assert_eq!(round_sig(f64::INFINITY, 7), f64::INFINITY);
}

#[test]
fn samples_become_columns_and_only_measured_numbers_are_rounded() {
    let v = json!({
        "case": {"dt": 0.000_123_456_789_012_3, "samples": [{"t": 0.1}]},
        "drift": {"onset_s": 10.123_456_789_012},
        "samples": [
            {"t": 0.0, "linf_rel": 0.123_456_789_012, "departure": null},
            {"t": 0.1, "linf_rel": 1.0e-3, "departure": 0.5},
        ],
        "profiles": [{"t": 1.0, "y": [1.234_567_890_123e-4]}],
        "n": 800,
    });
    let out: Value = serde_json::from_str(&json_text(&v).unwrap()).unwrap();
    // Columns, one per key, in sample order; nulls kept.
    assert_eq!(out["samples"]["t"], json!([0.0, 0.1]));
    assert_eq!(out["samples"]["linf_rel"], json!([0.123_456_8, 1.0e-3]));
    assert_eq!(out["samples"]["departure"], json!([null, 0.5]));
    // Rounded outside the exact objects, integers untouched.
    assert_eq!(out["profiles"][0]["y"][0], json!(1.234_568e-4));
    assert_eq!(out["n"], json!(800));
    // Exact inside `case` and `drift` (a `samples` key inside them still becomes columns).
    assert_eq!(out["case"]["dt"], json!(0.000_123_456_789_012_3));
    assert_eq!(out["drift"]["onset_s"], json!(10.123_456_789_012));
    assert_eq!(out["case"]["samples"]["t"], json!([0.1]));
    // Compact: no newline or indentation.
    assert!(!json_text(&v).unwrap().contains('\n'));
}

#[test]
fn a_run_report_reads_back_within_its_rounding_and_exact_where_it_must() {
    let cfg = RunConfig {
        scheme: Scheme::Fpm,
        ..jittered(0.1, 3)
    };
    let mut spec = CaseSpec::new("report-fpm", cfg, 0.05);
    spec.sample_interval = 0.01;
    spec.profile_times = vec![0.02];
    spec.snapshot_times = vec![0.05];
    let r = run_case(&spec, &Progress::new(true)).unwrap();
    let text = json_text(&r).unwrap();
    let v: Value = serde_json::from_str(&text).unwrap();
    let read: RunReport = from_json_text(&text).unwrap();
    assert_eq!(read.samples.len(), r.samples.len());
    let tol = 10f64.powi(1 - SERIES_DIGITS as i32);
    for (s, b) in r.samples.iter().zip(&read.samples) {
        let (t, e) = (b.t, b.linf_rel);
        assert!((t - s.t).abs() <= tol * s.t.abs(), "t {t} against {}", s.t);
        assert!(
            (e - s.linf_rel).abs() <= tol * s.linf_rel.abs(),
            "L-inf {e} against {}",
            s.linf_rel
        );
    }
    // The definition is exact: the configuration reads back bit for bit.
    let back: RunConfig = serde_json::from_value(v["case"]["config"].clone()).unwrap();
    assert_eq!(back, r.case.config);
    assert_eq!(v["case"]["v0"].as_f64().unwrap(), r.case.v0);
    // Profiles keep y and v_x, not the analytic column.
    let p = &v["profiles"][0];
    assert_eq!(p["vx"].as_array().unwrap().len(), r.case.n_fluid);
    assert!(p.get("vx_exact").is_none());
    // The lookup the pages use: the sample nearest 0.03 s.
    let k = r
        .samples
        .iter()
        .position(|s| (s.t - 0.03).abs() < 1e-9)
        .unwrap();
    let near = read.sample_near(0.03, 1e-9).unwrap().linf_rel;
    assert!((near - r.samples[k].linf_rel).abs() <= tol * r.samples[k].linf_rel);
    assert!(read.sample_near(7.0, 0.5).is_none());
    // A run lost at 0.035 s has no sample at 0.04 s, though its last one (the state it was
    // lost in) lies within 0.01 s of it; before the loss, the nearest sample is its own.
    let mut lost = read.clone();
    lost.samples.retain(|s| s.t < 0.035);
    lost.samples.push(Sample {
        t: 0.035,
        ..read.samples[k]
    });
    lost.drift.divergence = Some(sph_core::diagnostics::drift::Divergence {
        t: 0.035,
        step: None,
        kind: "escaped".into(),
        reason: "a test".into(),
        particle: None,
    });
    assert!(lost.sample_near(0.04, 0.0051).is_some());
    assert!(lost.sample_reached(0.04, 0.0051).is_none());
    assert_eq!(
        lost.sample_reached(0.03, 1e-9).map(|s| s.t),
        Some(read.samples[k].t)
    );
}

#[test]
fn shapes_are_grouped_by_tag_and_style_and_nothing_else_changes() {
    use sph_experiments::output::plot::group_shapes;
    let svg = "<svg>\n<rect x=\"0\" y=\"0\" fill=\"#FFFFFF\"/>\n\
        <circle cx=\"1\" cy=\"2\" r=\"4\" opacity=\"1\" fill=\"#1F77B4\" stroke=\"none\"/>\n\
        <circle cx=\"3\" cy=\"4\" r=\"4\" opacity=\"1\" fill=\"#1F77B4\" stroke=\"none\"/>\n\
        <circle cx=\"5\" cy=\"6\" r=\"5\" opacity=\"1\" fill=\"none\" stroke=\"#FF7F0E\"/>\n\
        <text x=\"1\">t = 1 s</text>\n\
        <polyline fill=\"none\" stroke=\"#000000\" points=\"1,2 3,4 \"/>\n\
        <polyline fill=\"none\" stroke=\"#000000\" points=\"5,6 7,8 \"/>\n\
        <rect x=\"1\" y=\"2\" width=\"3\" height=\"4\" fill=\"none\" stroke=\"#000000\"/>\n\
        <line opacity=\"0.04\" stroke=\"#000000\" stroke-width=\"1\" x1=\"85\" y1=\"499\" x2=\"85\" y2=\"42\"/>\n\
        <line opacity=\"0.04\" stroke=\"#000000\" stroke-width=\"1\" x1=\"98\" y1=\"499\" x2=\"98\" y2=\"42\"/>\n\
        <line opacity=\"0.1\" stroke=\"#000000\" stroke-width=\"1\" x1=\"1\" y1=\"2\" x2=\"3\" y2=\"4\"/>\n\
        <circle cx=\"7\" cy=\"8\" r=\"4\" opacity=\"1\" fill=\"#1F77B4\" stroke=\"none\"/>\n</svg>\n";
    let out = group_shapes(svg);
    assert_eq!(
        out,
        "<svg>\n<rect x=\"0\" y=\"0\" fill=\"#FFFFFF\"/>\n\
        <path opacity=\"1\" fill=\"none\" stroke=\"#1F77B4\" stroke-width=\"8\" stroke-linecap=\"round\" d=\"M1 2h0M3 4h0\"/>\n\
        <circle cx=\"5\" cy=\"6\" r=\"5\" opacity=\"1\" fill=\"none\" stroke=\"#FF7F0E\"/>\n\
        <text x=\"1\">t = 1 s</text>\n\
        <path fill=\"none\" stroke=\"#000000\" d=\"M1 2L3 4M5 6L7 8\"/>\n\
        <rect x=\"1\" y=\"2\" width=\"3\" height=\"4\" fill=\"none\" stroke=\"#000000\"/>\n\
        <path opacity=\"0.04\" stroke=\"#000000\" stroke-width=\"1\" fill=\"none\" d=\"M85 499L85 42M98 499L98 42\"/>\n\
        <line opacity=\"0.1\" stroke=\"#000000\" stroke-width=\"1\" x1=\"1\" y1=\"2\" x2=\"3\" y2=\"4\"/>\n\
        <circle cx=\"7\" cy=\"8\" r=\"4\" opacity=\"1\" fill=\"#1F77B4\" stroke=\"none\"/>\n</svg>\n"
    );
    // Open circles, or filled ones of different radii, are grouped under their style.
    let open = "<circle cx=\"1\" cy=\"2\" r=\"4\" fill=\"none\" stroke=\"red\"/>\n\
        <circle cx=\"3\" cy=\"4\" r=\"4\" fill=\"none\" stroke=\"red\"/>\n";
    assert_eq!(
        group_shapes(open),
        "<g fill=\"none\" stroke=\"red\">\n<circle cx=\"1\" cy=\"2\" r=\"4\"/>\n<circle cx=\"3\" cy=\"4\" r=\"4\"/>\n</g>\n"
    );
    let radii = "<circle cx=\"1\" cy=\"2\" r=\"4\" fill=\"red\"/>\n<circle cx=\"3\" cy=\"4\" r=\"5\" fill=\"red\"/>\n";
    assert_eq!(
        group_shapes(radii),
        "<g fill=\"red\">\n<circle cx=\"1\" cy=\"2\" r=\"4\"/>\n<circle cx=\"3\" cy=\"4\" r=\"5\"/>\n</g>\n"
    );
    // A shape it cannot read whole is left as it was.
    let odd =
        "<circle cx=\"1\" cy=\"2\" fill=\"red\"/>\n<circle cx=\"1\" cy=\"2\" fill=\"red\"/>\n";
    assert_eq!(group_shapes(odd), odd);
}

/// The committed reference results stay small enough to live in git: everything under
/// `reports/` but what is never committed (study member records, VTK snapshots, scratch runs)
/// is under 5 MB.
#[test]
fn committed_reports_fit_in_five_megabytes() {
    // The files git tracks under reports/ (a local reproduction into reports/ is not
    // committed until it is added), at their size in the working tree.
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let listed = std::process::Command::new("git")
        .args(["ls-files", "-z", "--", "reports"])
        .current_dir(&root)
        .output();
    let Ok(out) = listed.map(|o| o.stdout) else {
        panic!("git ls-files: git is needed to list the committed reports");
    };
    let files: Vec<&[u8]> = out.split(|&b| b == 0).filter(|f| !f.is_empty()).collect();
    assert!(
        files.len() > 50,
        "{} tracked files under reports/",
        files.len()
    );
    let bytes: u64 = files
        .iter()
        .map(|f| {
            let path = root.join(String::from_utf8_lossy(f).as_ref());
            std::fs::metadata(&path).map_or(0, |m| m.len())
        })
        .sum();
    assert!(bytes < 5_000_000, "reports/ holds {bytes} committed bytes");
}

/// The type each committed JSON file under `reports/` is read into.
fn load_committed(path: &std::path::Path) -> anyhow::Result<()> {
    use sph_experiments::analysis::{
        bench::BenchReport, pareto::ParetoReport, search::SearchReport, spectrum::SpectrumReport,
        summary::Summary,
    };
    use sph_experiments::output::reproduce::{table1_record, Kind, REPRODUCTIONS};
    use sph_experiments::records::{read_json, Fig2, Fig8, RunReport, Table1};
    use sph_experiments::setup::Run;
    use sph_experiments::study::{SessionsFile, StudyHeader};
    // A compressed file (`NAME.json.gz`) is read through its plain name.
    let name = path.file_name().unwrap().to_string_lossy().into_owned();
    let (name, path) = match name.strip_suffix(".gz") {
        Some(plain) => (plain.to_string(), path.with_file_name(plain)),
        None => (name, path.to_path_buf()),
    };
    let path = path.as_path();
    // A reproduction's record, by the registry's kind; Table 1's runs' records beside it.
    if let Some(e) = REPRODUCTIONS.iter().find(|e| e.record == name) {
        return match e.kind {
            Kind::Layouts => read_json::<Fig2>(path).map(drop),
            Kind::Profiles(_) => read_json::<RunReport>(path).map(drop),
            Kind::Vectors(_) => read_json::<Fig8>(path).map(drop),
            Kind::Table => read_json::<Table1>(path).map(drop),
        };
    }
    if Run::ALL.iter().any(|&r| table1_record(r) == name) {
        return read_json::<RunReport>(path).map(drop);
    }
    match name.as_str() {
        "bench.json" => read_json::<BenchReport>(path).map(drop),
        "detector-bench.json" => {
            read_json::<sph_experiments::analysis::drift_bench::Bench>(path).map(drop)
        }
        "pareto.json" => read_json::<ParetoReport>(path).map(drop),
        "search.json" => read_json::<SearchReport>(path).map(drop),
        "spectrum.json" => read_json::<SpectrumReport>(path).map(drop),
        "summary.json" => read_json::<Summary>(path).map(drop),
        "study.json" => read_json::<StudyHeader>(path).map(drop),
        "sessions.json" => read_json::<SessionsFile>(path).map(drop),
        "run.json" => read_json::<RunReport>(path).map(drop),
        n => anyhow::bail!("{n}: no type is known for this committed file"),
    }
}

/// The repository's root, and the JSON files committed under `reports/` (`git ls-files`, so a
/// local run into `reports/` does not count).
fn committed_json() -> (std::path::PathBuf, Vec<String>) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let out = std::process::Command::new("git")
        .args([
            "ls-files",
            "-z",
            "--",
            "reports/*.json",
            "reports/*.json.gz",
        ])
        .current_dir(&root)
        .output()
        .expect("git ls-files");
    let files = out
        .stdout
        .split(|&b| b == 0)
        .filter(|f| !f.is_empty())
        .map(|f| String::from_utf8_lossy(f).into_owned())
        .collect();
    (root, files)
}

#[test]
fn every_committed_json_loads_into_its_type() {
    let (root, files) = committed_json();
    assert!(files.len() > 30, "{} committed JSON files", files.len());
    let failed: Vec<String> = files
        .iter()
        .filter_map(|f| {
            load_committed(&root.join(f))
                .err()
                .map(|e| format!("{e:#}"))
        })
        .collect();
    assert!(
        failed.is_empty(),
        "{} of {}:\n{}",
        failed.len(),
        files.len(),
        failed.join("\n")
    );
}

#[test]
fn a_report_reads_back_as_it_was_written() {
    use sph_experiments::records::{from_json_text, Outcome, RunReport};
    // A run that diverges (dt far above its limits) and one that completes.
    for (dt, t_end) in [(5e-3, 1.0), (1e-4, 0.02)] {
        let cfg = RunConfig {
            dt,
            ..RunConfig::default()
        };
        let mut spec = CaseSpec::new("back", cfg, t_end);
        spec.sample_interval = cfg.dt.max(0.01);
        spec.profile_times = vec![0.01];
        let r = run_case(&spec, &Progress::hidden()).unwrap();
        let back: RunReport = from_json_text(&json_text(&r).unwrap()).unwrap();
        // The definition and the verdict exactly; the series to the digits kept.
        assert_eq!(back.case.config, r.case.config);
        assert_eq!(back.drift, r.drift);
        assert_eq!(back.provenance, r.provenance);
        assert_eq!(back.samples.len(), r.samples.len());
        for (a, b) in back.samples.iter().zip(&r.samples) {
            for (x, y) in [(a.t, b.t), (a.linf_rel, b.linf_rel), (a.vmax, b.vmax)] {
                assert!(
                    x == y || (x.is_nan() && y.is_nan()) || ((x - y) / y).abs() < 1e-6,
                    "{x} against {y}"
                );
            }
        }
        assert_eq!(back.profiles.len(), r.profiles.len());
        match (&back.outcome, &r.outcome) {
            (Outcome::Diverged(a), Outcome::Diverged(b)) => {
                assert_eq!(a.kind(), b.kind());
                assert_eq!(a.particle(), b.particle());
                assert_eq!(a.to_string(), b.to_string());
            }
            (a, b) => assert_eq!(a, b),
        }
    }
}

/// Every provenance block (an object with `git_commit`) anywhere in `value`, with its JSON path.
fn provenances<'a>(value: &'a Value, path: String, out: &mut Vec<(String, &'a Value)>) {
    match value {
        Value::Object(map) => {
            if map.contains_key("git_commit") {
                out.push((path.clone(), value));
            }
            for (k, v) in map {
                provenances(v, format!("{path}.{k}"), out);
            }
        }
        Value::Array(items) => {
            for (i, v) in items.iter().enumerate() {
                provenances(v, format!("{path}[{i}]"), out);
            }
        }
        _ => {}
    }
}

/// The committed records written before records carried a physics fingerprint, which a
/// regeneration (`just regenerate`, run step by step over sessions) has not reached yet: none
/// now. The list only shrinks: a file regenerated must leave it, and no other file may lack
/// the fingerprint.
const AWAITING_REGENERATION: &[&str] = &[];

/// The fingerprint of the builds before the golden matrix of physics paths: FNV-1a of the
/// channel's 24 golden states alone, which this build's `state-hashes.txt` still gives.
fn fingerprint_of_the_24_states() -> String {
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("golden/state-hashes.txt");
    sph_tests::fnv_of_files(&[file])
}

/// Results gathered from runs (a search, a spectrum, a table, a study kept as its summary)
/// written by a build of the 24-state fingerprint: no run record of theirs can be replayed, so
/// they carry that fingerprint until the next regeneration. The bound only falls.
const CARRIED_OVER_AT_MOST: usize = 62;

/// Does the record holding provenance block `p` carry a replay hash that a build of
/// `physics` computed (its own, or the build that replayed it)?
fn replayed_by(p: &Value, physics: &str) -> bool {
    [
        p.get("replay"),
        p.get("report").and_then(|r| r.get("replay")),
    ]
    .into_iter()
    .flatten()
    .any(|r| {
        r.get("by")
            .and_then(|b| b.get("physics"))
            .and_then(Value::as_str)
            == Some(physics)
    })
}

/// A committed result is rerun only when the physics changes: every record under `reports/`
/// carries the physics fingerprint of the build that wrote it (the golden state hashes), which
/// must be the current build's, and comes from a clean commit. A record of the builds before
/// the golden matrix (the 24 channel states' fingerprint) stands if a build of the current
/// physics replayed it (its replay hash, written by `sphx verify --backfill`); results gathered
/// from runs, which have none, are counted and bounded.
#[test]
fn every_committed_record_has_the_current_physics_from_a_clean_commit() {
    use sph_experiments::records::Provenance;
    let current = Provenance::current();
    let before = fingerprint_of_the_24_states();
    let (root, files) = committed_json();
    let mut checked = 0;
    let mut wrong = Vec::new();
    let mut awaiting = Vec::new();
    let mut carried = Vec::new();
    for f in &files {
        let plain = root.join(f.strip_suffix(".gz").unwrap_or(f));
        let text = sph_experiments::records::read_text(&plain).expect("a committed file reads");
        let value: Value = serde_json::from_str(&text).expect("committed JSON parses");
        let mut found = Vec::new();
        provenances(&value, String::new(), &mut found);
        let listed = AWAITING_REGENERATION.contains(&f.as_str());
        let unstamped = found.iter().any(|(_, p)| {
            p.get("physics")
                .and_then(Value::as_str)
                .unwrap_or("")
                .is_empty()
        });
        if listed {
            awaiting.push(f.clone());
            if !unstamped {
                wrong.push(format!(
                    "{f}: regenerated, so it leaves AWAITING_REGENERATION"
                ));
            }
            continue;
        }
        let runs = value.get("case").is_some();
        for (path, p) in found {
            checked += 1;
            let physics = p.get("physics").and_then(Value::as_str).unwrap_or("");
            let commit = p.get("git_commit").and_then(Value::as_str).unwrap_or("");
            if physics != current.physics {
                if physics == before && replayed_by(p, &current.physics) {
                    // Replayed by this physics.
                } else if physics == before && !runs {
                    if !carried.contains(f) {
                        carried.push(f.clone());
                    }
                } else {
                    wrong.push(format!(
                        "{f}{path}: physics {physics:?}, the build's is {:?}{}",
                        current.physics,
                        if physics == before {
                            " (a run record of the 24-state fingerprint without a replay hash by this physics: `sphx verify --backfill`)"
                        } else {
                            ""
                        }
                    ));
                }
            }
            if commit.is_empty() || commit.ends_with("-dirty") || commit == "unknown" {
                wrong.push(format!(
                    "{f}{path}: written by {commit:?}, not a clean commit"
                ));
            }
        }
    }
    if carried.len() > CARRIED_OVER_AT_MOST {
        wrong.push(format!(
            "{} files carried over on the 24-state fingerprint, at most {CARRIED_OVER_AT_MOST}: {carried:?}",
            carried.len()
        ));
    }
    for f in AWAITING_REGENERATION {
        if !awaiting.iter().any(|a| a == f) {
            wrong.push(format!(
                "{f}: listed as awaiting regeneration, not committed"
            ));
        }
    }
    let files = files.len();
    assert!(files > 30, "{files} committed JSON files");
    assert!(
        checked >= 1 && checked + awaiting.len() >= files,
        "{checked} provenance blocks checked and {} files awaiting, of {files}",
        awaiting.len()
    );
    assert!(
        wrong.is_empty(),
        "{} problems ({checked} provenance blocks checked):\n{}",
        wrong.len(),
        wrong.join("\n")
    );
}

/// A field that only later samples carry (the banded error, from its reference window's end)
/// keeps its column: the record keeps every channel the verdict was judged on, so that its
/// verdict can be judged again from it.
#[test]
fn a_field_the_first_samples_leave_out_keeps_its_column() {
    let cfg = RunConfig {
        scheme: Scheme::Fpm,
        ..jittered(0.1, 3)
    };
    let mut spec = CaseSpec::new("report-band", cfg, 0.05);
    spec.sample_interval = 0.01;
    let mut r = run_case(&spec, &Progress::new(true)).unwrap();
    for (k, s) in r.samples.iter_mut().enumerate() {
        s.band_rel = (k >= 2).then_some(1e-3 * k as f64);
    }
    assert!(r.samples.len() > 3);
    let read: RunReport = from_json_text(&json_text(&r).unwrap()).unwrap();
    for (k, (s, b)) in r.samples.iter().zip(&read.samples).enumerate() {
        assert_eq!(b.band_rel.is_some(), s.band_rel.is_some(), "sample {k}");
        if let (Some(x), Some(y)) = (s.band_rel, b.band_rel) {
            assert!((x - y).abs() <= 1e-9 * x, "sample {k}: {y} against {x}");
        }
    }
}
