//! The tables of `docs/` beyond those `readme` checks, against the committed records they are
//! read from: the search, the Taylor-Green and Couette reference runs and the Pareto study in
//! `docs/results.md`, the scaling rows of `docs/performance.md`, and the reproductions and
//! study files of `docs/studies.md`. Every number agrees with its record to the digits shown, so
//! that a page cannot quote a figure its record does not hold.

use crate::cli::read_json;
use crate::readme::{agrees, number, numbers, page, root, table};
use serde_json::Value;
use sph_experiments::analysis::scene::vortex;
use sph_experiments::records::{from_json_text, RunReport};
use sph_experiments::study::Study;

/// A cell's range, "51-93 %" or "10.7-11.3 s", as its two ends with their half units; a single
/// value ("6.2 %") is both ends. None without a number.
fn range(cell: &str) -> Option<((f64, f64), (f64, f64))> {
    let cell = cell.replace("**", "");
    let lo = number(&cell)?;
    let at = cell.find(|c: char| c.is_ascii_digit())?;
    let tail = &cell[at..];
    let end = tail
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(tail.len());
    let hi = match tail[end..].strip_prefix('-') {
        Some(rest) if rest.starts_with(|c: char| c.is_ascii_digit()) => number(rest)?,
        _ => lo,
    };
    Some((lo, hi))
}

/// The cell's range holds the smallest and the largest of `values` (times `scale`) at its
/// printed digits.
fn agrees_range(cell: &str, values: &[f64], scale: f64, what: &str) {
    let ((lo, lo_half), (hi, hi_half)) =
        range(cell).unwrap_or_else(|| panic!("{what}: no number in {cell:?}"));
    assert!(
        !values.is_empty(),
        "{what}: no value in the record for {cell:?}"
    );
    let min = values.iter().cloned().fold(f64::INFINITY, f64::min) * scale;
    let max = values.iter().cloned().fold(f64::NEG_INFINITY, f64::max) * scale;
    assert!(
        (lo - min).abs() <= lo_half && (hi - max).abs() <= hi_half,
        "{what}: the page's {cell:?}, the record's {min}-{max}"
    );
}

/// The header line of the table whose header starts with `header`, as trimmed cells.
fn header_cells(doc: &str, header: &str) -> Vec<String> {
    let line = doc
        .lines()
        .find(|l| l.starts_with(header))
        .unwrap_or_else(|| panic!("no table headed {header:?}"));
    line.trim()
        .trim_matches('|')
        .split('|')
        .map(|c| c.trim().to_string())
        .collect()
}

fn run_report(path: &str) -> RunReport {
    from_json_text(&page(path)).unwrap_or_else(|e| panic!("{path}: {e}"))
}

// The search's runs by the choice they share.
fn choice<'a>(r: &'a Value, k: &str) -> &'a Value {
    &r["choice"][k]
}
fn linear_eos(r: &Value) -> bool {
    choice(r, "eos") == "linear"
}
fn eq14(r: &Value) -> bool {
    choice(r, "viscosity") == "stress"
}
fn repulsive(r: &Value) -> bool {
    choice(r, "wall") == "repulsive"
}
fn continuity(r: &Value) -> bool {
    choice(r, "density") == "continuity"
}

/// A search outcome ("diverged 10.7-11.3 s", "32 % at 30 s", "freezes (99.9 % at 30 s)",
/// "freezes; with ... lost at 0.11-0.12 s") against the runs it sums up.
fn search_outcome(cell: &str, runs: &[&Value], what: &str) {
    let diverged: Vec<f64> = runs
        .iter()
        .filter_map(|r| r["diverged_at_s"].as_f64())
        .collect();
    let end: Vec<f64> = runs
        .iter()
        .filter_map(|r| r["error_end"].as_f64())
        .collect();
    if let Some((before, after)) = cell.split_once("lost at") {
        agrees_range(after, &diverged, 1.0, &format!("{what}, lost"));
        if before.starts_with("freezes") {
            // The others come to rest: the whole profile's error, v0, at 30 s.
            assert!(end.iter().all(|e| *e > 0.99), "{what}: {end:?}");
            assert_eq!(diverged.len() + end.len(), runs.len(), "{what}");
        } else {
            assert_eq!(diverged.len(), runs.len(), "{what}: every run diverged");
        }
    } else {
        let at = cell.find("% at 30 s").expect("an error at 30 s");
        assert!(diverged.is_empty(), "{what}: {diverged:?}");
        agrees_range(&cell[..at], &end, 100.0, &format!("{what}, at 30 s"));
    }
}

/// `docs/results.md`'s table of the search against `reports/search/search.json`: each row's L-inf
/// error at 1 s, drift onset and outcome over the runs at dt = 1e-4 s it sums up, and the last
/// column over their twins at dt = 5e-5 s.
#[test]
fn the_search_table_is_read_from_the_search_record() {
    let doc = page("docs/results.md");
    let rows = table(&doc, "| setup (wall, EOS, density) | L-inf at 1 s |");
    let rec = read_json(&root().join("reports/search/search.json"));
    let runs = rec["rows"].as_array().unwrap();
    type Pick = fn(&Value) -> bool;
    let groups: [(&str, Pick); 10] = [
        ("any wall, p = c^2 rho, either density model", |r| {
            linear_eos(r) && eq14(r)
        }),
        (
            "repulsive row (in line or offset dx/2), p = c^2 (rho - rho0), continuity",
            |r| repulsive(r) && !linear_eos(r) && continuity(r) && eq14(r),
        ),
        ("repulsive row, offset EOS, summation", |r| {
            repulsive(r) && !linear_eos(r) && !continuity(r) && eq14(r)
        }),
        ("Morris rows, offset EOS, continuity", |r| {
            !repulsive(r) && !linear_eos(r) && continuity(r) && eq14(r)
        }),
        ("**Morris rows, offset EOS, summation**", |r| {
            !repulsive(r) && !linear_eos(r) && !continuity(r) && eq14(r)
        }),
        (
            "probe, outside the paper: Morris viscosity, offset EOS, Morris rows, continuity",
            |r| !repulsive(r) && !linear_eos(r) && continuity(r) && !eq14(r),
        ),
        ("probe: the same with summation", |r| {
            !repulsive(r) && !linear_eos(r) && !continuity(r) && !eq14(r)
        }),
        (
            "probe: Morris viscosity, offset EOS, one repulsive row",
            |r| repulsive(r) && !linear_eos(r) && continuity(r) && !eq14(r),
        ),
        ("probe: the same with summation", |r| {
            repulsive(r) && !linear_eos(r) && !continuity(r) && !eq14(r)
        }),
        ("probe: Morris viscosity, p = c^2 rho", |r| {
            linear_eos(r) && !eq14(r)
        }),
    ];
    assert_eq!(rows.len(), groups.len(), "{rows:?}");
    let mut counted = 0;
    for (row, (label, pick)) in rows.iter().zip(groups) {
        assert!(row[0].starts_with(label), "{row:?} is not {label}");
        let all: Vec<&Value> = runs.iter().filter(|r| pick(r)).collect();
        counted += all.len();
        let at = |dt: f64| -> Vec<&Value> {
            all.iter()
                .copied()
                .filter(|r| choice(r, "dt").as_f64() == Some(dt))
                .collect()
        };
        let (main, fine) = (at(1e-4), at(5e-5));
        assert_eq!(main.len() + fine.len(), all.len(), "{label}");
        // "(6 x 2 runs)": the row's count of runs.
        if let Some((_, n)) = row[0].split_once('(').filter(|_| row[0].ends_with("runs)")) {
            let n = numbers(n);
            assert_eq!((n[0].0 * n[1].0) as usize, all.len(), "{label}");
        }
        let what = label.to_string();
        let l1: Vec<f64> = main.iter().filter_map(|r| r["error_1"].as_f64()).collect();
        agrees_range(&row[1], &l1, 100.0, &format!("{what}, at 1 s"));
        let onsets: Vec<f64> = main
            .iter()
            .filter_map(|r| r["drift_onset_s"].as_f64())
            .collect();
        if row[2].starts_with("none") {
            assert!(onsets.is_empty(), "{what}: onsets {onsets:?}");
        } else {
            agrees_range(&row[2], &onsets, 1.0, &format!("{what}, onset"));
        }
        search_outcome(&row[3], &main, &what);
        // dt = 5e-5 s: the same onset run by run, and its own outcome.
        if row[4].is_empty() {
            assert!(fine.is_empty(), "{what}: runs at dt = 5e-5 s");
            continue;
        }
        assert_eq!(fine.len(), main.len(), "{what}");
        let rest = row[4].strip_prefix("same").expect("the same onset");
        for m in &main {
            let twin = fine
                .iter()
                .find(|f| {
                    ["wall", "wall_offset", "eos", "density", "viscosity"]
                        .iter()
                        .all(|k| choice(f, k) == choice(m, k))
                })
                .unwrap_or_else(|| panic!("{what}: no twin of {}", m["name"]));
            assert_eq!(
                twin["drift_onset_s"], m["drift_onset_s"],
                "{what}: {}",
                m["name"]
            );
        }
        match rest.strip_prefix(" onset, ") {
            Some(outcome) => search_outcome(outcome, &fine, &format!("{what}, dt 5e-5 s")),
            None => {
                assert!(rest.is_empty(), "{what}: {:?}", row[4]);
                search_outcome(&row[3], &fine, &format!("{what}, dt 5e-5 s"));
            }
        }
    }
    assert_eq!(counted, runs.len(), "every run of the search in one row");
}

/// `docs/results.md`'s Taylor-Green run against its committed reference run
/// (`reports/scenes/taylor-green/run.json`): the case it names, the fitted decay rate, its
/// departure from -8 pi^2 / Re, the L1 error at 2 s and the detector's verdict.
#[test]
fn the_taylor_green_run_table_is_read_from_the_committed_run() {
    let doc = page("docs/results.md");
    let rows = table(
        &doc,
        "| scheme | shifting | layout | N | fitted decay (1/s) |",
    );
    assert_eq!(rows.len(), 1, "the one committed run: {rows:?}");
    let row = &rows[0];
    let path = "reports/scenes/taylor-green/run.json";
    let cfg = &read_json(&root().join(path))["case"]["config"];
    assert_eq!(row[0].to_lowercase(), cfg["scheme"].as_str().unwrap());
    assert_eq!(row[1].parse::<f64>().ok(), cfg["shifting"].as_f64());
    assert_eq!(row[2], cfg["layout"]["kind"].as_str().unwrap());
    assert_eq!(row[3].parse::<u64>().ok(), cfg["scene"]["nx"].as_u64());
    let r = run_report(path);
    let v = vortex(&r).expect("the vortex's figures");
    agrees(&row[4], Some(v.fitted_decay), 1.0, "fitted decay");
    agrees(
        &row[5],
        Some(v.decay_error()),
        100.0,
        "against -8 pi^2 / Re",
    );
    assert_eq!(v.end_s, 2.0, "the L1 error is at 2 s");
    agrees(&row[6], Some(v.l1_speed_end), 100.0, "L1 at 2 s");
    assert_eq!(row[7], r.drift.status.name(), "the verdict");
}

/// `docs/results.md`'s Couette table against the committed run (`reports/scenes/couette/`):
/// the L-inf error over V0 at each time of the header.
#[test]
fn the_couette_table_is_read_from_the_committed_run() {
    let doc = page("docs/results.md");
    let header = "| wall | 0.1 s |";
    let times: Vec<f64> = header_cells(&doc, header)[1..]
        .iter()
        .map(|c| number(c).expect("a time").0)
        .collect();
    let rows = table(&doc, header);
    let path = "reports/scenes/couette/run.json";
    let wall = read_json(&root().join(path))["case"]["config"]["wall"]["treatment"]["kind"].clone();
    assert_eq!(rows.len(), 1, "the committed run's wall only: {rows:?}");
    assert!(rows[0][0]
        .to_lowercase()
        .starts_with(wall.as_str().unwrap()));
    let r = run_report(path);
    for (cell, t) in rows[0][1..].iter().zip(&times) {
        let s = r.sample_near(*t, 1e-6);
        agrees(
            cell,
            s.map(|s| s.linf_rel),
            100.0,
            &format!("Couette at {t} s"),
        );
    }
}

/// `docs/results.md`'s Pareto table against `reports/pareto/pareto.json`: per layout, scheme
/// and resolution, the L-inf error at 30 s or the time the run was lost, the wall time per
/// simulated second and whether it is on the front.
#[test]
fn the_pareto_table_is_read_from_its_record() {
    let doc = page("docs/results.md");
    let header = "| layout | scheme | 10 x 20 |";
    let nx: Vec<u64> = header_cells(&doc, header)[2..]
        .iter()
        .map(|c| number(c).expect("a resolution").0 as u64)
        .collect();
    let rows = table(&doc, header);
    let rec = read_json(&root().join("reports/pareto/pareto.json"));
    let runs = rec["rows"].as_array().unwrap();
    assert_eq!(rows.len() * nx.len(), runs.len(), "every run in the table");
    for row in &rows {
        for (cell, n) in row[2..].iter().zip(&nx) {
            let what = format!("{} {} {n}", row[0], row[1]);
            let r = runs
                .iter()
                .find(|r| {
                    r["layout"] == row[0].as_str()
                        && r["scheme"] == row[1].to_lowercase().as_str()
                        && r["nx"].as_u64() == Some(*n)
                })
                .unwrap_or_else(|| panic!("{what}: not in the record"));
            let front = cell.contains("**front**");
            assert_eq!(Some(front), r["non_dominated"].as_bool(), "{what}: front");
            let cell = cell.replace("**front**", "");
            let (error, time) = cell.split_once(", ").expect("an error and a time");
            match error.strip_prefix("lost at") {
                Some(t) => {
                    assert_ne!(r["outcome"], "ok", "{what}");
                    agrees(t, r["t_reached"].as_f64(), 1.0, &what);
                }
                None => {
                    assert_eq!(r["outcome"], "ok", "{what}");
                    agrees(error, r["linf_rel_end"].as_f64(), 100.0, &what);
                }
            }
            agrees(time, r["wall_s_per_sim_s"].as_f64(), 1.0, &what);
        }
    }
}

/// `docs/performance.md`'s scaling table against the `scale` rows of `reports/bench.json`: per
/// particle count, each scheme's time per step on one thread, particle-steps per second, the
/// speed-up on two threads, and the heap per particle.
#[test]
fn the_scaling_table_is_read_from_the_committed_bench() {
    let doc = page("docs/performance.md");
    let rows = table(&doc, "| fluid particles | SPH s/step, 1 thread |");
    let bench = read_json(&root().join("reports/bench.json"));
    let scale = bench["scale"].as_array().unwrap();
    assert_eq!(rows.len() * 2, scale.len(), "every scale row: {rows:?}");
    for row in &rows {
        let n: u64 = row[0].replace(' ', "").parse().expect("a particle count");
        let heap: Vec<&str> = row[7].split('/').collect();
        for (k, scheme) in ["sph", "fpm"].into_iter().enumerate() {
            let what = format!("{scheme} at {n}");
            let b = scale
                .iter()
                .find(|b| b["scheme"] == scheme && b["n_fluid"].as_u64() == Some(n))
                .unwrap_or_else(|| panic!("{what}: not in reports/bench.json"));
            let col = 1 + 3 * k;
            agrees(&row[col], b["s_per_step"].as_f64(), 1.0, &what);
            agrees(
                &row[col + 1],
                b["particle_steps_per_s"].as_f64(),
                1.0,
                &what,
            );
            agrees(&row[col + 2], b["speedup"].as_f64(), 1.0, &what);
            agrees(heap[k], b["heap_bytes_per_particle"].as_f64(), 1.0, &what);
        }
    }
}

/// `docs/studies.md`'s table of the reproductions against their committed records: the times
/// of the velocity profiles each keeps (all of the page's that the run reached) and the mesh's
/// particle count.
#[test]
fn the_reproductions_table_is_read_from_their_records() {
    let doc = page("docs/studies.md");
    let rows = table(&doc, "| name | run | scheme, layout | figure times (s) |");
    let mut checked = 0;
    for row in &rows {
        let name = row[0].split('`').nth(1).expect("a name");
        let Some(times) = row[3].strip_prefix("profiles ") else {
            continue;
        };
        let times: Vec<f64> = numbers(times.split(';').next().unwrap())
            .iter()
            .map(|n| n.0)
            .collect();
        let r = run_report(&format!("reports/{name}/{name}.json"));
        let end = r.samples.last().map_or(0.0, |s| s.t);
        let kept: Vec<f64> = r.profiles.iter().map(|p| p.t).collect();
        let reached: Vec<f64> = times.iter().copied().filter(|t| *t <= end).collect();
        assert_eq!(kept, reached, "{name}: the profiles to {end} s");
        if let Some((_, n)) = row[2].split_once(": ") {
            let n = number(n).expect("a particle count").0;
            assert_eq!(r.case.n_fluid as f64, n, "{name}: particles");
        }
        checked += 1;
    }
    assert_eq!(checked, 4, "fig3, fig5, fig6 and fig7");
}

/// The text of `cell` outside its `code` spans.
fn prose(cell: &str) -> String {
    cell.split('`').step_by(2).collect::<Vec<_>>().join(" ")
}

/// The number written just before each `unit` in `text` ("28 min (1674 s" with " min": 28), a
/// unit that is a whole word ("5 seeds" has no " s").
fn before_unit(text: &str, unit: &str) -> Vec<(f64, f64)> {
    text.match_indices(unit)
        .filter(|(at, _)| !text[at + unit.len()..].starts_with(|c: char| c.is_ascii_alphanumeric()))
        .filter_map(|(at, _)| {
            let head = &text[..at];
            let start = head
                .rfind(|c: char| !(c.is_ascii_digit() || c == '.'))
                .map_or(0, |i| i + 1);
            number(&head[start..])
        })
        .collect()
}

/// `docs/studies.md`'s table of the shipped study files against the files and the committed
/// studies: each file's member count, as it loads and as its summary counts them, the members
/// recorded of a study stopped early and those it lost, and every wall time, build and
/// throughput the row quotes, against the study's `sessions.json`. A study with no committed
/// sessions quotes no time.
#[test]
fn the_study_files_table_is_read_from_the_files_and_their_records() {
    let doc = page("docs/studies.md");
    let rows = table(&doc, "| file | what | members | wall time here |");
    let files: Vec<String> = std::fs::read_dir(root().join("experiments"))
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|f| f.ends_with(".toml"))
        .collect();
    assert_eq!(rows.len(), files.len(), "every shipped study file");
    for row in &rows {
        let file = row[0].trim_matches('`');
        let what = file.to_string();
        let study = Study::load(&root().join("experiments").join(file))
            .unwrap_or_else(|e| panic!("{file}: {e:#}"));
        let members: u64 = row[2].parse().expect("a member count");
        assert_eq!(study.members.len() as u64, members, "{what}");
        let dir = root().join("reports/studies").join(&study.name);
        let text = prose(&row[3]);
        let minutes = before_unit(&text, " min");
        let seconds = before_unit(&text, " s");
        let has = |f: &str| dir.join(f).exists() || dir.join(format!("{f}.gz")).exists();
        if !has("sessions.json") {
            assert!(
                minutes.is_empty() && seconds.is_empty(),
                "{what}: a time without a committed record: {:?}",
                row[3]
            );
        }
        if !has("summary.json") {
            continue;
        }
        let sum = read_json(&dir.join("summary.json"));
        assert_eq!(sum["members"].as_u64(), Some(members), "{what}: summary");
        let recorded = sum["recorded"].as_u64().unwrap();
        if recorded < members {
            assert!(text.contains(&format!("{recorded} members")), "{what}");
        }
        if let Some((head, _)) = text.split_once(" lost)") {
            let lost: u64 = sum["cells"]
                .as_array()
                .unwrap()
                .iter()
                .map(|c| {
                    // Today's name, else the previous detector's.
                    c["counts"]["lost"]
                        .as_u64()
                        .or(c["counts"]["diverged"].as_u64())
                        .unwrap()
                })
                .sum();
            assert_eq!(
                numbers(head).last().map(|n| n.0),
                Some(lost as f64),
                "{what}"
            );
        }
        if !has("sessions.json") {
            continue;
        }
        let sessions = read_json(&dir.join("sessions.json"));
        let sessions = sessions["sessions"].as_array().unwrap();
        let wall = |pick: &dyn Fn(&Value) -> bool| -> f64 {
            sessions
                .iter()
                .filter(|s| pick(s))
                .map(|s| s["wall_s"].as_f64().unwrap())
                .sum()
        };
        let total = wall(&|_| true);
        let near = |n: &(f64, f64), v: f64| (n.0 - v).abs() <= n.1;
        for s in &seconds {
            assert!(near(s, total), "{what}: {} s, the record's {total}", s.0);
        }
        // A sharded study gives each shard's minutes too: "shards 1-3 15.4, 14.7 and 17.5 min
        // ..., shard 4 22.4 min".
        let shard = |k: usize| {
            let of = format!("{k}/");
            wall(&|s| s["shard"].as_str().is_some_and(|x| x.starts_with(&of))) / 60.0
        };
        let mut shard_minutes: Vec<f64> = Vec::new();
        if let Some((_, list)) = text.split_once("shards 1-3 ") {
            let list = &list[..list.find(" min").unwrap()];
            shard_minutes = numbers(list).iter().map(|n| n.0).collect();
            assert_eq!(shard_minutes.len(), 3, "{what}");
            for (k, m) in shard_minutes.iter().enumerate() {
                assert!((m - shard(k + 1)).abs() <= 0.05, "{what}: shard {}", k + 1);
            }
        }
        if let Some((_, rest)) = text.split_once("shard 4 ") {
            let m = number(rest).unwrap();
            assert!(near(&m, shard(4)), "{what}: shard 4");
            shard_minutes.push(m.0);
        }
        for m in &minutes {
            assert!(
                near(m, total / 60.0) || shard_minutes.contains(&m.0),
                "{what}: {} min, the record's {}",
                m.0,
                total / 60.0
            );
        }
        for m in before_unit(&text, " members per hour") {
            let v = sum["throughput"]["members_per_hour"].as_f64().unwrap();
            assert!(
                near(&m, v),
                "{what}: {} members per hour, the record's {v}",
                m.0
            );
        }
        // Every build the row names ran one of the study's sessions.
        for word in text.split(|c: char| !c.is_ascii_alphanumeric()) {
            let hex = word.len() == 7 && word.chars().all(|c| c.is_ascii_hexdigit());
            if hex && word.chars().any(|c| c.is_ascii_alphabetic()) {
                assert!(
                    sessions
                        .iter()
                        .any(|s| s["git_commit"].as_str().unwrap().starts_with(word)),
                    "{what}: build {word} ran none of its sessions"
                );
            }
        }
    }
}
