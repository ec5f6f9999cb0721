//! Bad input never panics and never writes: every study-file and command-line refusal names the
//! file (for a study), the field, the value and what is allowed, exits with code 2, and leaves
//! the output directory empty. A seeded fuzzer feeds random and mutated study documents to the
//! loader, which must return an error or a valid study, never panic.

use crate::cli::{assert_no_output, s};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sph_experiments::cli::try_main_with;
use sph_experiments::study::{Study, StudyError};
use std::ffi::OsString;
use std::path::Path;

fn quick_text() -> String {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../experiments/quick.toml");
    std::fs::read_to_string(file).unwrap()
}

/// A study document and what its refusal must say: a piece of the field's name and a piece of
/// the allowed range.
struct Bad {
    doc: String,
    field: &'static str,
    allowed: &'static str,
}

/// The quick study with `from` replaced by `to` (once; `from` must be there).
fn edit(from: &str, to: &str, field: &'static str, allowed: &'static str) -> Bad {
    let text = quick_text();
    assert!(text.contains(from), "the quick study has no {from:?}");
    Bad {
        doc: text.replacen(from, to, 1),
        field,
        allowed,
    }
}

fn whole(doc: &str, field: &'static str, allowed: &'static str) -> Bad {
    Bad {
        doc: doc.to_string(),
        field,
        allowed,
    }
}

fn bad_studies() -> Vec<Bad> {
    let text = quick_text();
    let cut_before_horizon = text[..text.find("horizon_s").unwrap()].to_string();
    let cut_in_a_string = text[..text.find("Smoke study").unwrap() + 5].to_string();
    vec![
        // The file as a whole.
        whole("", "study.name", "non-empty"),
        whole(&cut_before_horizon, "study.horizon_s", "required"),
        whole(&cut_in_a_string, "line 6", "valid TOML"),
        whole("<html><body>not a study</body></html>", "line 1", "valid TOML"),
        whole("\u{0}\u{1}\u{2}\u{ff}", "line 1", "valid TOML"),
        whole("{\"study\": {\"name\": \"json\"}}", "line 1", "valid TOML"),
        edit("seeds = 2", "seeds = 2\nseeds = 3", "line 12", "duplicate key"),
        whole(&format!("{text}\n[study]\nname = \"again\"\n"), "line", "valid TOML"),
        edit("[axes]", "[axes]\n[axes]", "line", "valid TOML"),
        // [study]
        edit("horizon_s = 5.0", "horizon_s = -3.0", "study.horizon_s", "0 < horizon_s"),
        edit("horizon_s = 5.0", "horizon_s = nan", "study.horizon_s", "0 < horizon_s"),
        edit("horizon_s = 5.0", "horizon_s = inf", "study.horizon_s", "<= 10000"),
        edit("horizon_s = 5.0", "horizon_s = -inf", "study.horizon_s", "0 < horizon_s"),
        edit("horizon_s = 5.0", "horizon_s = 1e5", "study.horizon_s", "<= 10000"),
        edit("horizon_s = 5.0", "horizon_s = \"5\"", "study.horizon_s", "a number"),
        edit("sample_interval_s = 0.1", "sample_interval_s = 0.0", "study.sample_interval_s", "0 < sample_interval_s"),
        edit("sample_interval_s = 0.1", "sample_interval_s = 6.0", "study.sample_interval_s", "<= horizon_s"),
        edit("sample_interval_s = 0.1", "sample_interval_s = 0.1\nrecord_interval_s = 0.15", "study.record_interval_s", "whole multiple"),
        edit("seeds = 2", "seeds = 2.5", "study.seeds", "an integer"),
        edit("seeds = 2", "seeds = 0", "study.seeds", "1 <= seeds"),
        edit("seeds = 2", "seeds = -1", "study.seeds", "1 <= seeds"),
        edit("seeds = 2", "seeds = 100000", "study.seeds", "<= 10000"),
        edit("seeds = 2", "seeds = 2\nstop_on_drift = \"yes\"", "study.stop_on_drift", "true or false"),
        edit("seeds = 2", "seeds = 2\ncolour = \"red\"", "study.colour", "a known key"),
        edit("name = \"quick\"", "name = \"../escape\"", "study.name", "letters, digits"),
        edit("name = \"quick\"", "name = \"/tmp/abs\"", "study.name", "letters, digits"),
        edit("name = \"quick\"", "name = \"\"", "study.name", "non-empty"),
        edit("name = \"quick\"", "name = 7", "study.name", "a string"),
        edit("reproduction = \"fig3\"", "reproduction = \"fig99\"", "study.reproduction", "fig3, fig5, fig6 or fig7"),
        edit("[study]", "[colour]\nx = 1\n[study]", "colour", "one of [study]"),
        // [base]
        edit("\"scene.nx\" = 10", "\"scene.nx\" = 0", "scene.nx", ""),
        edit("\"scene.nx\" = 10", "\"scene.nx\" = -10", "scene.nx", ""),
        edit("\"scene.nx\" = 10", "\"scene.nx\" = \"ten\"", "scene.nx", ""),
        edit("\"scene.nx\" = 10", "\"scene.nx\" = 100000000", "scene", ""),
        edit("jitter = 0.05", "jitter = 2.0", "jitter", ""),
        edit("jitter = 0.05", "jitter = nan", "jitter", ""),
        edit("jitter = 0.05", "jitter = 0.05\nno_such_key = 1", "no_such_key", "a field of the run configuration"),
        // [axes]
        edit("scheme = [\"sph\", \"fpm\"]", "scheme = [\"sph\", \"octic\"]", "scheme", ""),
        edit("scheme = [\"sph\", \"fpm\"]", "scheme = []", "axes.scheme", "a non-empty list"),
        edit("scheme = [\"sph\", \"fpm\"]", "scheme = \"sph\"", "axes.scheme", "a non-empty list"),
        edit("scheme = [\"sph\", \"fpm\"]", "scheme = [\"sph\", \"sph\"]", "axes", "no repeated values"),
        edit("dt_factor = [0.9, 8.0]", "dt_factor = [0.9, 0.0]", "dt_factor", ""),
        edit("dt_factor = [0.9, 8.0]", "dt_factor = [0.9, nan]", "dt_factor", ""),
        edit("dt_factor = [0.9, 8.0]", "dt_factor = [0.9, -inf]", "dt_factor", ""),
        edit("[axes]", "[axes]\nh_ratio = [1.2, -1.0]", "h_ratio", ""),
        edit("[axes]", "[axes]\nwall_d = [0.01, 0.02]\nwall = [\"morris\"]", "wall_d", ""),
        edit(
            "[axes]",
            "[axes]\nh_ratio = [1.0, 1.01, 1.02, 1.03, 1.04, 1.05, 1.06, 1.07, 1.08, 1.09]\njitter = [0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.07, 0.08, 0.09, 0.1]\nsound_speed_factor = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]\n\"scene.body_force\" = [1e-4, 2e-4, 3e-4, 4e-4, 5e-4, 6e-4, 7e-4, 8e-4, 9e-4, 1e-3]\n\"wall_d\" = [1e-3, 2e-3, 3e-3, 4e-3, 5e-3, 6e-3, 7e-3, 8e-3, 9e-3, 1e-2]\nxsph = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9]",
            "axes",
            "at most 1000000 members",
        ),
        // [drift], [[exclude]], [[compare]], [plots], [one_at_a_time]
        edit("departure_tol = 0.01", "departure_tol = -0.01", "departure_tol", ""),
        edit("departure_tol = 0.01", "departure_tol = inf", "departure_tol", ""),
        edit("[drift]", "[drift]\npersist_seconds = 1.0", "drift.persist_seconds", "a field of the drift criterion"),
        edit("layout = \"jittered\"\njitter = 0.05", "layout = \"lattice\"", "study.seeds", "1 on the lattice"),
        edit("[axes]", "[axes]\nseed = [3, 4]", "axes.seed", "study.seeds"),
        edit("layout = \"jittered\"", "layout = \"jittered\"\nseed = 3", "base.seed", "study.seeds"),
        edit("[drift]", "[[exclude]]\nkernel = \"gaussian\"\n[drift]", "exclude[0].kernel", "the name of an axis"),
        edit("a = { scheme = \"fpm\", dt_factor = 8.0 }", "a = { kernel = \"gaussian\" }", "compare", ""),
        edit("survival_by = \"scheme\"", "survival_by = \"kernel\"", "survival_by", ""),
        edit("heatmap_value = \"stable_fraction\"", "heatmap_value = \"colour\"", "heatmap_value", ""),
        edit("[drift]", "[[exclude]]\nscheme = \"sph\"\n[[exclude]]\nscheme = \"fpm\"\n[drift]", "exclude", "at least one member"),
        edit("[drift]", "[one_at_a_time]\nscheme = [\"kgc\"]\n[drift]", "one_at_a_time.scheme", "not both"),
    ]
}

#[test]
fn bad_study_files_name_the_file_the_field_and_the_range() {
    let cases = bad_studies();
    assert!(cases.len() >= 50, "{} cases", cases.len());
    let mut fields = std::collections::BTreeSet::new();
    for (k, b) in cases.iter().enumerate() {
        let e = match Study::parse(&b.doc, "bad.toml") {
            Ok(st) => panic!(
                "case {k} ({}): accepted, {} members",
                b.field,
                st.members.len()
            ),
            Err(e) => e,
        };
        let e = e
            .downcast_ref::<StudyError>()
            .unwrap_or_else(|| panic!("case {k} ({}): not a StudyError: {e:#}", b.field));
        let text = e.to_string();
        assert_eq!(e.file, "bad.toml", "case {k}: {text}");
        assert!(
            e.field.contains(b.field),
            "case {k}: field {:?}, expected {:?}: {text}",
            e.field,
            b.field
        );
        assert!(
            !e.allowed.is_empty() && e.allowed.contains(b.allowed),
            "case {k}: allowed {:?}, expected {:?}: {text}",
            e.allowed,
            b.allowed
        );
        assert!(!e.value.is_empty(), "case {k}: no value: {text}");
        fields.insert(e.field.clone());
    }
    // The table covers many fields, not one field many times.
    assert!(fields.len() >= 30, "{} distinct fields", fields.len());
}

#[test]
fn a_bad_study_file_exits_2_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    for (k, b) in bad_studies().iter().enumerate().step_by(5) {
        let file = tmp.path().join(format!("bad-{k}.toml"));
        std::fs::write(&file, &b.doc).unwrap();
        let out = tmp.path().join("out");
        let f = run(&["study", s(&file), "--out", s(&out), "--quiet"])
            .expect_err("a bad study file is refused");
        assert_eq!(f.code, 2, "case {k}: {}", f.message);
        assert!(
            f.message.contains(&format!("bad-{k}.toml")) && f.message.contains(b.field),
            "case {k}: {}",
            f.message
        );
        assert_no_output(&out, &f.message);
    }
    // A file that is not there, or a directory: exit 1 with the path, nothing written.
    let out = tmp.path().join("out");
    let missing = tmp.path().join("missing.toml");
    let f = run(&["study", s(&missing), "--out", s(&out)]).unwrap_err();
    assert!(
        f.code != 0 && f.message.contains("missing.toml"),
        "{}",
        f.message
    );
    let f = run(&["study", s(tmp.path()), "--out", s(&out)]).unwrap_err();
    assert!(f.code != 0, "{}", f.message);
    assert_no_output(&out, "a missing study file");
}

fn run(args: &[&str]) -> Result<(), sph_experiments::cli::Failure> {
    try_main_with(
        std::iter::once("sphx")
            .chain(args.iter().copied())
            .map(OsString::from),
    )
}

#[test]
fn bad_command_lines_name_the_option_and_the_range() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let o = s(&out);
    // (arguments, a piece of the option's name, a piece of what is allowed)
    let cases: Vec<(Vec<&str>, &str, &str)> = vec![
        (
            vec!["reproduce", "fig3", "--t-end=-1", "--out", o],
            "t_end",
            "0 < t_end",
        ),
        (
            vec!["reproduce", "fig3", "--t-end", "nan", "--out", o],
            "t_end",
            "",
        ),
        (
            vec!["reproduce", "fig3", "--t-end", "inf", "--out", o],
            "t_end",
            "",
        ),
        (vec!["reproduce", "fig3", "--dt", "0", "--out", o], "dt", ""),
        (
            vec!["reproduce", "fig3", "--dt", "abc", "--out", o],
            "--dt",
            "invalid",
        ),
        (
            vec!["reproduce", "fig3", "--dt", "1e-30", "--out", o],
            "dt",
            "",
        ),
        (
            vec!["reproduce", "fig6", "--h-ratio", "10", "--out", o],
            "h_ratio",
            "",
        ),
        (
            vec!["reproduce", "fig6", "--h-ratio=-1", "--out", o],
            "h_ratio",
            "",
        ),
        (
            vec!["reproduce", "fig6", "--sound-speed", "0", "--out", o],
            "sound_speed",
            "",
        ),
        (
            vec!["reproduce", "fig7", "--jitter", "0.2", "--out", o],
            "jitter",
            "",
        ),
        (
            vec![
                "reproduce",
                "fig6",
                "--layout",
                "jittered",
                "--jitter",
                "3",
                "--out",
                o,
            ],
            "jitter",
            "",
        ),
        (
            vec!["reproduce", "fig6", "--seed", "3", "--out", o],
            "seed",
            "",
        ),
        (
            vec![
                "reproduce",
                "fig6",
                "--wall",
                "morris",
                "--wall-d",
                "0.1",
                "--out",
                o,
            ],
            "wall-d",
            "",
        ),
        (
            vec!["reproduce", "fig6", "--shifting=-0.1", "--out", o],
            "shifting",
            "",
        ),
        (
            vec![
                "reproduce",
                "fig6",
                "--density-diffusion",
                "nan",
                "--out",
                o,
            ],
            "density_diffusion",
            "",
        ),
        (
            vec!["reproduce", "fig6", "--xsph", "2", "--out", o],
            "xsph",
            "",
        ),
        (
            vec!["reproduce", "fig6", "--vtk", "0", "--out", o],
            "--vtk",
            "",
        ),
        (
            vec!["reproduce", "fig6", "--kernel", "octic", "--out", o],
            "--kernel",
            "possible values",
        ),
        (vec!["reproduce", "fig99", "--out", o], "fig99", ""),
        (
            vec![
                "study",
                "experiments/quick.toml",
                "--shard",
                "0/3",
                "--out",
                o,
            ],
            "shard",
            "",
        ),
        (
            vec![
                "study",
                "experiments/quick.toml",
                "--shard",
                "4/3",
                "--out",
                o,
            ],
            "shard",
            "",
        ),
        (
            vec![
                "study",
                "experiments/quick.toml",
                "--shard",
                "x",
                "--out",
                o,
            ],
            "shard",
            "",
        ),
        (
            vec!["study", "experiments/quick.toml", "--jobs", "0", "--out", o],
            "jobs",
            "",
        ),
        (vec!["pareto", "--t-end", "0", "--out", o], "t-end", ""),
        (
            vec!["pareto", "--fine-t-end", "5", "--out", o],
            "fine-t-end",
            "",
        ),
        (vec!["pareto", "--jobs", "0", "--out", o], "jobs", ""),
        (vec!["bench", "--steps", "0", "--json", o], "steps", ""),
        (vec!["bench", "--repeats", "0", "--json", o], "repeats", ""),
        (
            vec!["bench", "--member-horizon=-1", "--json", o],
            "member-horizon",
            "",
        ),
        (
            vec!["spectrum", "--times", "1,nan", "--out", o],
            "times",
            "",
        ),
        (vec!["spectrum", "--times=-1", "--out", o], "times", ""),
        // A scene without walls takes no wall and no mesh.
        (
            vec![
                "reproduce",
                "fig6",
                "--scene",
                "kolmogorov",
                "--wall",
                "morris",
                "--out",
                o,
            ],
            "wall",
            "no walls",
        ),
        (
            vec!["reproduce", "fig7", "--scene", "kolmogorov", "--out", o],
            "layout",
            "lattice or jittered",
        ),
        (
            vec!["reproduce", "fig6", "--set", "scene=cavity", "--out", o],
            "scene",
            "taylor-green or couette",
        ),
        // The paper's figures are of parallel flows; the vortex runs with `sphx run`.
        (
            vec!["reproduce", "fig6", "--scene", "taylor-green", "--out", o],
            "scene",
            "sphx run",
        ),
        // Couette flow's plate needs a wall that can move.
        (
            vec![
                "run",
                "--scene",
                "couette",
                "--wall",
                "repulsive",
                "--out",
                o,
            ],
            "wall",
            "morris or adami",
        ),
        (vec!["frobnicate"], "frobnicate", ""),
    ];
    assert!(cases.len() >= 30);
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    for (args, field, allowed) in &cases {
        // Study files are named relative to the workspace.
        let args: Vec<String> = args
            .iter()
            .map(|a| {
                if a.starts_with("experiments/") {
                    root.join(a).display().to_string()
                } else {
                    a.to_string()
                }
            })
            .collect();
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let f = run(&args).expect_err(&format!("{args:?} is refused"));
        assert_eq!(f.code, 2, "{args:?}: {}", f.message);
        assert!(
            f.message.contains(field) && f.message.contains(allowed),
            "{args:?}: expected {field:?} and {allowed:?} in {:?}",
            f.message
        );
        assert_no_output(&out, &f.message);
    }
}

/// A mutation of a valid document: a slice cut out, a byte or line replaced, a value swapped for
/// a hostile one, or lines shuffled; sometimes several.
fn mutate(rng: &mut ChaCha8Rng, text: &str) -> String {
    const HOSTILE: [&str; 16] = [
        "nan",
        "inf",
        "-inf",
        "-1",
        "0",
        "1e308",
        "-0.0",
        "\"\"",
        "[]",
        "{}",
        "true",
        "18446744073709551616",
        "9223372036854775807",
        "\"../../x\"",
        "[[1, 2], 3]",
        "1979-05-27",
    ];
    let mut t: Vec<char> = text.chars().collect();
    for _ in 0..rng.random_range(1..4) {
        if t.is_empty() {
            break;
        }
        let i = rng.random_range(0..t.len());
        match rng.random_range(0..6) {
            0 => {
                let j = (i + rng.random_range(1..40)).min(t.len());
                t.drain(i..j);
            }
            1 => t[i] = char::from(rng.random_range(0u8..128)),
            2 => t.truncate(i),
            3 => {
                // Replace the value after the next '=' by a hostile one.
                let s: String = t.iter().collect();
                if let Some(eq) = s[s.char_indices().nth(i).map_or(0, |c| c.0)..].find('=') {
                    let start = s.char_indices().nth(i).map_or(0, |c| c.0) + eq + 1;
                    let end = s[start..].find('\n').map_or(s.len(), |e| start + e);
                    let h = HOSTILE[rng.random_range(0..HOSTILE.len())];
                    t = format!("{} {h}{}", &s[..start], &s[end..])
                        .chars()
                        .collect();
                }
            }
            4 => {
                let s: String = t.iter().collect();
                let mut lines: Vec<&str> = s.lines().collect();
                let (a, b) = (
                    rng.random_range(0..lines.len()),
                    rng.random_range(0..lines.len()),
                );
                lines.swap(a, b);
                t = lines.join("\n").chars().collect();
            }
            _ => {
                let s: String = t.iter().collect();
                let lines: Vec<&str> = s.lines().collect();
                let k = rng.random_range(0..lines.len());
                let dup = format!("{}\n{}", s, lines[k]);
                t = dup.chars().collect();
            }
        }
    }
    t.into_iter().collect()
}

/// Random documents from TOML-ish pieces: tables, keys and values of every kind.
fn random_doc(rng: &mut ChaCha8Rng) -> String {
    const TABLES: [&str; 9] = [
        "study",
        "base",
        "axes",
        "one_at_a_time",
        "drift",
        "plots",
        "[compare]",
        "[exclude]",
        "x",
    ];
    const KEYS: [&str; 16] = [
        "name",
        "horizon_s",
        "seeds",
        "sample_interval_s",
        "record_interval_s",
        "scheme",
        "kernel",
        "dt_factor",
        "\"scene.nx\"",
        "jitter",
        "layout",
        "departure_tol",
        "a",
        "survival_by",
        "heatmap",
        "wall_d",
    ];
    const VALUES: [&str; 16] = [
        "\"quick\"",
        "5.0",
        "2",
        "0.1",
        "[\"sph\", \"fpm\"]",
        "[0.9, 8.0]",
        "\"jittered\"",
        "nan",
        "-3",
        "[]",
        "{ scheme = \"sph\" }",
        "\"fpm\"",
        "1e400",
        "[\"scheme\", \"seed\"]",
        "true",
        "\"cubic-spline\"",
    ];
    let mut d = String::new();
    for _ in 0..rng.random_range(0..6) {
        d += &format!("[{}]\n", TABLES[rng.random_range(0..TABLES.len())]);
        for _ in 0..rng.random_range(0..5) {
            d += &format!(
                "{} = {}\n",
                KEYS[rng.random_range(0..KEYS.len())],
                VALUES[rng.random_range(0..VALUES.len())]
            );
        }
    }
    d
}

/// Never a panic: 3000 mutated copies of every shipped study and 1000 random documents, each
/// an error (a StudyError naming the file) or a study whose members are all valid.
#[test]
fn the_study_loader_never_panics_on_mutated_or_random_documents() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../experiments");
    let mut texts: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| std::fs::read_to_string(p).unwrap())
        .collect();
    texts.sort();
    assert!(texts.len() >= 4);
    let mut rng = ChaCha8Rng::seed_from_u64(20101);
    let (mut refused, mut accepted) = (0, 0);
    let mut docs: Vec<String> = (0..3000)
        .map(|k| mutate(&mut rng, &texts[k % texts.len()]))
        .collect();
    docs.extend((0..1000).map(|_| random_doc(&mut rng)));
    for doc in &docs {
        let r = std::panic::catch_unwind(|| Study::parse(doc, "fuzz.toml"));
        match r {
            Err(_) => panic!("the loader panicked on:\n{doc}"),
            Ok(Err(e)) => {
                let e = e
                    .downcast_ref::<StudyError>()
                    .unwrap_or_else(|| panic!("not a StudyError ({e:#}) on:\n{doc}"));
                assert!(e.file == "fuzz.toml" && !e.field.is_empty() && !e.allowed.is_empty());
                refused += 1;
            }
            Ok(Ok(st)) => {
                assert!(!st.members.is_empty(), "a study without members:\n{doc}");
                for m in &st.members {
                    m.config
                        .validate()
                        .unwrap_or_else(|e| panic!("member {} invalid ({e}):\n{doc}", m.cell));
                }
                assert!(st.horizon_s.is_finite() && st.horizon_s > 0.0);
                accepted += 1;
            }
        }
    }
    // Both outcomes occur: the mutations are neither all harmless nor all fatal.
    assert!(
        refused > 500 && accepted > 100,
        "{refused} refused, {accepted} accepted"
    );
}
