//! The result tables of `docs/results.md` against the committed reports: every number it prints
//! for the four runs, Table 1, Fig. 6's choices, the atlas, the disorder-survival studies and the
//! Taylor-Green study is read from `reports/` and agrees to the digits shown, so that the two
//! cannot drift apart. (The README gives only a summary of the findings and points to
//! `docs/results.md` for the tables; its line on the atlas is checked against the atlas's summary
//! too.) The helpers here read a table of any page; `docs_tables` checks the other pages' tables
//! with them.

use crate::cli::read_json;
use serde_json::Value;
use sph_experiments::records::{from_json_text, RunReport};
use std::path::{Path, PathBuf};

pub(crate) fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The page that holds the result tables.
const RESULTS: &str = "docs/results.md";

/// A page of the repository, by its path from the root.
pub(crate) fn page(path: &str) -> String {
    std::fs::read_to_string(root().join(path)).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn results() -> String {
    page(RESULTS)
}

/// The body rows of every table in `doc` whose header starts with `header`, in the page's
/// order, as trimmed cells.
pub(crate) fn tables(doc: &str, header: &str) -> Vec<Vec<Vec<String>>> {
    let lines: Vec<&str> = doc.lines().collect();
    lines
        .iter()
        .enumerate()
        .filter(|(_, l)| l.starts_with(header))
        .map(|(i, _)| {
            lines[i + 1..]
                .iter()
                .skip(1) // the |---| line
                .take_while(|l| l.starts_with('|'))
                .map(|l| {
                    l.trim()
                        .trim_matches('|')
                        .split('|')
                        .map(|c| c.trim().to_string())
                        .collect()
                })
                .collect()
        })
        .collect()
}

/// The body rows of the first table in `doc` whose header starts with `header`.
pub(crate) fn table(doc: &str, header: &str) -> Vec<Vec<String>> {
    tables(doc, header)
        .into_iter()
        .next()
        .unwrap_or_else(|| panic!("no table headed {header:?}"))
}

/// The first number in `cell` and half a unit of its last printed digit: "0.29 %" gives
/// (0.29, 0.005), "7.8e6" (7.8e6, 5e4), "1053 %" (1053, 0.5). None for a dash or "n/a".
pub(crate) fn number(cell: &str) -> Option<(f64, f64)> {
    let cell = cell.replace("**", "");
    if cell.starts_with("n/a") {
        return None;
    }
    let start = cell.find(|c: char| c.is_ascii_digit() || c == '-')?;
    let rest = &cell[start..];
    let end = rest
        .char_indices()
        .find(|&(i, c)| {
            !(c.is_ascii_digit() || c == '.' || (i == 0 && c == '-') || c == 'e' || {
                // a sign right after an exponent
                c == '-' && rest[..i].ends_with('e')
            })
        })
        .map_or(rest.len(), |(i, _)| i);
    let text = rest[..end].trim_end_matches(['.', 'e']);
    let v: f64 = text.parse().ok()?;
    let (mantissa, exp) = match text.split_once('e') {
        Some((m, e)) => (m, e.parse::<i32>().ok()?),
        None => (text, 0),
    };
    let decimals = mantissa.split_once('.').map_or(0, |(_, d)| d.len()) as i32;
    Some((v, 0.5 * 10f64.powi(exp - decimals) * (1.0 + 1e-9)))
}

/// The cell agrees with `value` (times `scale`) to its printed digits; a dash means no value.
pub(crate) fn agrees(cell: &str, value: Option<f64>, scale: f64, what: &str) {
    match (number(cell), value.filter(|v| v.is_finite())) {
        (Some((shown, half)), Some(v)) => assert!(
            (shown - v * scale).abs() <= half,
            "{what}: the page's {cell:?}, the record's {}",
            v * scale
        ),
        (None, None) => {}
        (shown, v) => panic!("{what}: the page's {cell:?} ({shown:?}), the record's {v:?}"),
    }
}

fn linf_at(report: &Value, t: f64) -> Option<f64> {
    let r: RunReport = from_json_text(&report.to_string()).expect("a run report");
    r.sample_near(t, 1e-6).map(|s| s.linf_rel)
}

/// A verdict's numbers against the report's: "drifting from 4.4 s" its onset, "lost at
/// 4.79 s" its loss, and its leading word ("steady", "wrong state", "frozen", ...) its status.
fn verdict_agrees(cell: &str, report: &Value, what: &str) {
    let drift = &report["drift"];
    let cell = cell.replace("**", "");
    if let Some((_, from)) = cell.split_once("drifting from") {
        agrees(
            from,
            drift["onset_s"].as_f64(),
            1.0,
            &format!("{what}: onset"),
        );
    }
    if let Some((_, at)) = cell.split_once("lost at") {
        let t = drift["divergence"]["t"].as_f64();
        agrees(at, t, 1.0, &format!("{what}: divergence"));
    }
    if let Some((_, m)) = cell.split_once("(median ") {
        let median = drift["accuracy"]["reference_median"].as_f64();
        agrees(m, median, 100.0, &format!("{what}: median over 1-2 s"));
    }
    if let Some((_, v)) = cell.split_once("(v_max ") {
        let r: RunReport = from_json_text(&report.to_string()).expect("a run report");
        let end = r.samples.last().expect("samples");
        let t = number(v.split_once(" at ").expect("v_max at a time").1);
        assert_eq!(t.map(|t| t.0), Some(end.t), "{what}: v_max at the end");
        agrees(v, Some(end.vmax), 1.0, &format!("{what}: v_max"));
    }
    let status = drift["status"].as_str().unwrap_or_default();
    for (words, name) in [
        ("lost", "lost"),
        ("frozen", "frozen"),
        ("wrong state", "wrong-state"),
        ("drifting", "drifting"),
        ("steady", "steady"),
        ("too short", "too-short"),
    ] {
        if cell.starts_with(words) {
            assert_eq!(status, name, "{what}: {cell}");
        }
    }
}

#[test]
fn the_four_runs_table_is_read_from_the_reports() {
    let doc = results();
    let rows = table(&doc, "| run | figure | t = 0.1 s | t = 1 s | t = 10 s |");
    let files = [
        ("SPH, lattice", "fig3"),
        ("SPH, mesh", "fig5"),
        ("FPM, lattice", "fig6"),
        ("FPM, mesh", "fig7"),
    ];
    assert_eq!(rows.len(), files.len());
    for (row, (label, fig)) in rows.iter().zip(files) {
        assert!(row[0].starts_with(label), "{row:?}");
        let r = read_json(&root().join(format!("reports/{fig}/{fig}.json")));
        for (k, t) in [0.1, 1.0, 10.0].into_iter().enumerate() {
            agrees(
                &row[2 + k],
                linf_at(&r, t),
                100.0,
                &format!("{label} at {t} s"),
            );
        }
        // A divergence is named in the verdict, and the verdict's numbers are the report's.
        if r["drift"]["divergence"]["t"].is_f64() {
            assert!(row[5].contains("lost at"), "{label}: {:?}", row[5]);
        }
        verdict_agrees(&row[5], &r, label);
    }
}

#[test]
fn table_1_is_read_from_the_reports() {
    let doc = results();
    let rows = table(&doc, "| t (s) | layout | v_max, this harness");
    let t1 = read_json(&root().join("reports/table1/table1.json"));
    let json_rows = t1["rows"].as_array().unwrap();
    assert_eq!(rows.len(), json_rows.len());
    for (row, j) in rows.iter().zip(json_rows) {
        let what = format!("Table 1, {} s, {}", row[0], row[1]);
        assert_eq!(
            number(&row[0]).unwrap().0,
            j["t"].as_f64().unwrap(),
            "{what}"
        );
        assert_eq!(row[1], j["layout"].as_str().unwrap(), "{what}");
        agrees(&row[2], j["vmax"].as_f64(), 1e5, &what);
        if j["vmax"].is_null() {
            assert!(row[3].is_empty(), "{what}: an error without a v_max");
        } else {
            agrees(&row[3], j["error_pct"].as_f64(), 1.0, &what);
        }
        agrees(&row[4], j["paper_vmax"].as_f64(), 1e5, &what);
        agrees(&row[5], j["paper_error_pct"].as_f64(), 1.0, &what);
    }
}

#[test]
fn the_fig6_choices_table_is_read_from_the_reports() {
    let doc = results();
    let rows = table(&doc, "| run | t = 1 s | t = 10 s | t = 30 s | verdict |");
    let dirs = [
        ("FPM, cubic spline (Fig. 6)", "fig6"),
        ("SPH", "fig6-scheme-sph"),
        ("CSPM", "fig6-scheme-cspm"),
        ("KGC", "fig6-scheme-kgc"),
        ("FPM, quintic spline", "fig6-kernel-quintic-spline"),
        ("FPM, Wendland C2", "fig6-kernel-wendland-c2"),
        ("FPM, Wendland C4 ", "fig6-kernel-wendland-c4"),
        ("FPM, Gaussian", "fig6-kernel-gaussian"),
        ("FPM, Morris walls", "fig6-wall-morris"),
        ("FPM, Adami walls (3 rows)", "fig6-wall-adami"),
        (
            "FPM, Adami walls, Morris",
            "fig6-wall-adami-viscosity-morris",
        ),
        ("FPM, Wendland C4 at h = 1.0 dx", "fig6-wendland-c4-h1"),
    ];
    assert_eq!(rows.len(), dirs.len(), "{rows:?}");
    for (row, (label, dir)) in rows.iter().zip(dirs) {
        assert!(
            format!("{} ", row[0]).starts_with(label),
            "{row:?} is not {label}"
        );
        let r = read_json(&root().join(format!("reports/{dir}/fig6.json")));
        for (k, t) in [1.0, 10.0, 30.0].into_iter().enumerate() {
            agrees(
                &row[1 + k],
                linf_at(&r, t),
                100.0,
                &format!("{label} at {t} s"),
            );
        }
        verdict_agrees(&row[4], &r, label);
        agrees(
            &row[5],
            r["perf"]["particle_steps_per_s"].as_f64(),
            1.0,
            label,
        );
        agrees(&row[6], r["perf"]["wall_s"].as_f64(), 1.0, label);
    }
}

/// The Taylor-Green study's table against the study's committed summary: one row per cell
/// that reaches the horizon, its fitted decay error, its L1 error at 2 s and at 5 s and its
/// verdict.
#[test]
fn the_taylor_green_study_table_is_read_from_its_summary() {
    let doc = results();
    let rows = table(&doc, "| scheme | shifting | N | layout | fitted decay");
    let sum = read_json(&root().join("reports/studies/taylor-green/summary.json"));
    let cells: Vec<&Value> = sum["cells"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["vortex"]["n"].as_u64() > Some(0))
        .collect();
    assert_eq!(rows.len(), cells.len(), "{rows:?}");
    for row in &rows {
        let c = cells
            .iter()
            .find(|c| {
                let v = &c["values"];
                v["scheme"].as_str().unwrap().to_uppercase() == row[0]
                    && v["shifting"].as_f64() == row[1].parse().ok()
                    && v["scene.nx"].as_u64() == row[2].parse().ok()
                    && v["layout"] == row[3].as_str()
            })
            .unwrap_or_else(|| panic!("{row:?}: no such cell in the summary"));
        let x = &c["vortex"];
        let what = row[..4].join(" ");
        agrees(&row[4], x["decay_error"]["median"].as_f64(), 100.0, &what);
        for (k, t) in [(5, 2.0), (6, 5.0)] {
            let at = x["l1"]
                .as_array()
                .unwrap()
                .iter()
                .find(|p| p[0].as_f64() == Some(t))
                .unwrap_or_else(|| panic!("{what}: no L1 at {t} s"));
            agrees(&row[k], at[2].as_f64(), 100.0, &format!("{what} at {t} s"));
        }
        // Today's verdict name, or the previous detector's in a summary kept from it.
        let old = match row[7].as_str() {
            "steady" => "stable",
            "wrong-state" => "stable-wrong-state",
            "lost" => "diverged",
            v => v,
        };
        let n = c["counts"].get(&row[7]).or(c["counts"].get(old));
        assert_eq!(n, Some(&c["members"]), "{what}: {}", row[7]);
    }
}

/// The numbers in `text` in order, each with its half unit ("meshes 5, 6 and 7 lost at 96.4,
/// 38.6 and 40.3 s": 5, 6, 7, 96.4, 38.6, 40.3).
pub(crate) fn numbers(text: &str) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(at) = rest.find(|c: char| c.is_ascii_digit()) {
        let tail = &rest[at..];
        let len = tail
            .find(|c: char| !(c.is_ascii_digit() || c == '.'))
            .unwrap_or(tail.len());
        if let Some(n) = number(&tail[..len]) {
            out.push(n);
        }
        rest = &tail[len..];
    }
    out
}

/// The two tables of the disorder-survival studies (`irregular-stable` and the transport
/// velocity) against their summaries: per row, the members on which Table 1's claim held with
/// its Wilson interval, the worst v_max and L-inf errors, the detector's verdicts with the
/// median onset and its interval, the members lost and when, and the mean wall time.
#[test]
fn the_disorder_survival_tables_are_read_from_their_summaries() {
    let doc = results();
    let all = tables(&doc, "| study | cell | Table 1's claim held");
    assert_eq!(
        all.len(),
        2,
        "irregular-stable's table and the transport velocity's"
    );
    for rows in &all {
        assert!(!rows.is_empty());
        for row in rows {
            check_survival_row(row);
        }
    }
}

fn check_survival_row(row: &[String]) {
    let sum = read_json(&root().join(format!("reports/studies/{}/summary.json", row[0])));
    let cells = sum["cells"].as_array().unwrap();
    // A one-cell study's cell is its base; the others are named by their axis value.
    let c = if cells.len() == 1 {
        &cells[0]
    } else {
        let want = row[1].replace(' ', "=");
        cells
            .iter()
            .find(|c| c["cell"] == want.as_str())
            .unwrap_or_else(|| panic!("{row:?}: no cell {want}"))
    };
    let what = format!("{} {}", row[0], row[1]);
    // "meshes 0-9 (5 recorded)": a study stopped before its last member.
    if let Some((_, n)) = row[1].split_once('(') {
        assert_eq!(
            c["recorded"].as_f64(),
            number(n).map(|n| n.0),
            "{what}: recorded"
        );
    }
    let cl = &c["claim"];
    let held = format!("{} of {}", cl["held"], cl["n"]);
    assert!(
        row[2].starts_with(&held),
        "{what}: {:?} against {held}",
        row[2]
    );
    let interval = row[2].split_once('[').expect("the claim's interval").1;
    let (lo, hi) = interval.split_once('-').unwrap();
    agrees(lo, cl["interval"]["low"].as_f64(), 100.0, &what);
    agrees(hi, cl["interval"]["high"].as_f64(), 100.0, &what);
    agrees(&row[3], cl["worst_vmax"].as_f64(), 100.0, &what);
    agrees(&row[4], cl["worst_linf"].as_f64(), 100.0, &what);
    agrees(&row[6], c["mean_wall_s"].as_f64(), 1.0, &what);
    // A summary of either vocabulary: today's names, else the previous detector's.
    let count = |k: &str| {
        let old = match k {
            "steady" => "stable",
            "wrong-state" => "stable-wrong-state",
            "lost" => "diverged",
            _ => k,
        };
        // A verdict no member has may be left out of an older summary.
        c["counts"][k]
            .as_u64()
            .or(c["counts"][old].as_u64())
            .unwrap_or(0)
    };
    // Every verdict the cell's members have, by its count, but the lost, which the row names
    // by mesh and time below.
    for (k, word) in [
        ("steady", "steady"),
        ("drifting", "drifting"),
        ("wrong-state", "wrong state"),
        ("frozen", "frozen"),
    ] {
        let n = count(k);
        if n > 0 {
            assert!(
                row[5].contains(&format!("{n} {word}")),
                "{what}: {:?} lacks {n} {word}",
                row[5]
            );
        }
    }
    if let Some((_, onset)) = row[5].split_once("median onset") {
        let m = &c["median_onset"];
        let shown = numbers(onset);
        for (n, key) in shown.iter().zip(["estimate", "low", "high"]) {
            let v = m[key].as_f64().unwrap();
            assert!((n.0 - v).abs() <= n.1, "{what}: onset {key} {n:?}, {v}");
        }
        assert!(shown.len() >= 3, "{what}: the onset and its interval");
    }
    // The members lost, by mesh (seed) and time; a row that names none has none.
    let lost: Vec<(u64, f64)> = c["member_rows"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|m| Some((m["seed"].as_u64()?, m["lost_s"].as_f64()?)))
        .collect();
    match row[5].split_once("lost at") {
        Some((who, when)) => {
            let seeds = numbers(who.rsplit(';').next().unwrap());
            let times = numbers(when);
            assert_eq!(seeds.len(), lost.len(), "{what}: {lost:?}");
            for (s, t) in seeds.iter().zip(&times) {
                let (_, at) = lost
                    .iter()
                    .find(|l| l.0 as f64 == s.0)
                    .unwrap_or_else(|| panic!("{what}: mesh {} is not lost", s.0));
                assert!((t.0 - at).abs() <= t.1, "{what}: mesh {} lost at {at}", s.0);
            }
        }
        None => assert!(lost.is_empty(), "{what}: lost {lost:?}"),
    }
    assert_eq!(lost.len() as u64, count("lost"), "{what}");
}

#[test]
fn the_speed_table_is_read_from_the_committed_bench() {
    // docs/performance.md's table of the fig3 case against reports/bench.json (the channel's
    // rows), and the members per hour it quotes from it.
    let doc = page("docs/performance.md");
    let bench = read_json(&root().join("reports/bench.json"));
    let rows = table(&doc, "| scheme | particle-steps/s |");
    assert_eq!(rows.len(), 4);
    for row in &rows {
        let scheme = row[0].to_lowercase();
        let b = bench["schemes"]
            .as_array()
            .unwrap()
            .iter()
            .find(|s| s["scheme"] == scheme.as_str() && s["scene"] == "poiseuille")
            .unwrap_or_else(|| panic!("{scheme} in reports/bench.json"));
        agrees(&row[1], b["particle_steps_per_s"].as_f64(), 1.0, &scheme);
        agrees(&row[2], b["pair_evals_per_s"].as_f64(), 1.0, &scheme);
        agrees(&row[3], b["cost_vs_sph"].as_f64(), 1.0, &scheme);
    }
    let members = bench["members"].as_array().expect("members per hour");
    let mph = |s: &str| {
        members.iter().find(|m| m["scheme"] == s).unwrap()["members_per_hour"]
            .as_f64()
            .unwrap()
            .round()
    };
    let quoted = format!(
        "`reports/bench.json`](../reports/bench.json):\n{} and {}",
        mph("sph"),
        mph("fpm")
    );
    assert!(
        doc.replace('\n', " ").contains(&quoted.replace('\n', " ")),
        "{quoted}"
    );
}

/// The atlas's tables (by scheme, by wall) against the overnight study's committed summary:
/// each row's members, the members on which Table 1's claim held and the detector's verdicts,
/// summed over the cells with that value of the table's axis.
#[test]
fn the_atlas_tables_are_read_from_the_overnight_summary() {
    let doc = results();
    let sum = read_json(&root().join("reports/studies/overnight/summary.json"));
    let cells = sum["cells"].as_array().unwrap();
    for axis in ["scheme", "wall"] {
        let header = format!("| {axis} | members | Table 1's claim held | steady |");
        let rows = table(&doc, &header);
        let mut values: Vec<String> = Vec::new();
        for c in cells {
            let v = c["values"][axis].as_str().unwrap().to_string();
            if !values.contains(&v) {
                values.push(v);
            }
        }
        assert_eq!(rows.len(), values.len(), "{axis}: {rows:?}");
        for (row, v) in rows.iter().zip(&values) {
            assert_eq!(
                row[0].to_lowercase(),
                *v,
                "{axis}: the rows in the study's order"
            );
            let of: Vec<&Value> = cells
                .iter()
                .filter(|c| c["values"][axis] == v.as_str())
                .collect();
            let total =
                |f: &dyn Fn(&Value) -> u64| of.iter().map(|c| f(c)).sum::<u64>().to_string();
            let want = [
                total(&|c| c["members"].as_u64().unwrap()),
                total(&|c| c["claim"]["held"].as_u64().unwrap()),
                total(&|c| c["counts"]["steady"].as_u64().unwrap()),
                total(&|c| c["counts"]["wrong-state"].as_u64().unwrap()),
                total(&|c| c["counts"]["drifting"].as_u64().unwrap()),
                total(&|c| c["counts"]["lost"].as_u64().unwrap()),
                total(&|c| c["counts"]["frozen"].as_u64().unwrap()),
            ];
            assert_eq!(row[1..], want, "{axis} {v}");
        }
    }
}

/// The number in `text` just before `before` ("held on 17 members": `17`).
fn count_before(text: &str, before: &str) -> u64 {
    let at = text
        .find(before)
        .unwrap_or_else(|| panic!("no {before:?} in {text:?}"));
    let head = text[..at].trim_end();
    let digits: String = head
        .chars()
        .rev()
        .take_while(|c| c.is_ascii_digit())
        .collect::<Vec<_>>()
        .into_iter()
        .rev()
        .collect();
    digits
        .parse()
        .unwrap_or_else(|_| panic!("no count before {before:?}"))
}

/// The README's line on the atlas against the overnight study's summary: the members on which
/// Table 1's claim held, that they are all FPM with repulsive walls, and the stable members of
/// SPH, CSPM and KGC.
#[test]
fn the_readme_atlas_line_is_read_from_the_overnight_summary() {
    let readme = page("README.md");
    let start = readme
        .find("- The atlas (`overnight`")
        .expect("the atlas line");
    let line: String = readme[start..]
        .split("\n- ")
        .next()
        .unwrap()
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    let sum = read_json(&root().join("reports/studies/overnight/summary.json"));
    let cells = sum["cells"].as_array().unwrap();
    let sum_of = |pick: &dyn Fn(&Value) -> bool, f: &dyn Fn(&Value) -> u64| -> u64 {
        cells.iter().filter(|c| pick(c)).map(f).sum()
    };
    let held = |c: &Value| c["claim"]["held"].as_u64().unwrap();
    let stable = |c: &Value| c["counts"]["steady"].as_u64().unwrap();
    let scheme = |s: &'static str| move |c: &Value| c["values"]["scheme"] == s;
    assert_eq!(
        sum["members"].as_u64(),
        Some(count_before(&line, "members of 30 s"))
    );
    let claim = count_before(
        &line,
        "members, every one FPM with the paper's repulsive walls",
    );
    assert_eq!(sum_of(&|_| true, &held), claim);
    let fpm_repulsive =
        |c: &Value| c["values"]["scheme"] == "fpm" && c["values"]["wall"] == "repulsive";
    assert_eq!(
        sum_of(&fpm_repulsive, &held),
        claim,
        "every one FPM, repulsive"
    );
    assert!(line.contains("steady state in none of its 96"));
    assert_eq!(sum_of(&scheme("sph"), &stable), 0);
    assert_eq!(
        sum_of(&scheme("sph"), &|c| c["members"].as_u64().unwrap()),
        96
    );
    assert_eq!(
        sum_of(&scheme("cspm"), &stable),
        count_before(&line, "and KGC in")
    );
    assert_eq!(
        sum_of(&scheme("kgc"), &stable),
        count_before(&line, ", never within the claim")
    );
    assert_eq!(
        sum_of(&scheme("cspm"), &held) + sum_of(&scheme("kgc"), &held),
        0
    );
}

/// The committed index's clause on the atlas against the overnight study's summary: Table 1's
/// claim over all its members and scheme by scheme, in the study's order.
#[test]
fn the_index_atlas_clause_is_read_from_the_overnight_summary() {
    let page = std::fs::read_to_string(root().join("reports/index.html")).unwrap();
    let mut text = String::new();
    let mut in_tag = false;
    for ch in page.chars() {
        match ch {
            '<' => in_tag = true,
            '>' => in_tag = false,
            c if !in_tag => text.push(c),
            _ => {}
        }
    }
    let start = text
        .find("across schemes, walls, stabilisers and disorder")
        .expect("the index's atlas clause");
    let clause = &text[start..start + text[start..].find(". ").unwrap()];
    let sum = read_json(&root().join("reports/studies/overnight/summary.json"));
    let cells = sum["cells"].as_array().unwrap();
    let mut by: Vec<(String, u64, u64)> = Vec::new();
    for c in cells {
        let s = c["values"]["scheme"].as_str().unwrap().to_uppercase();
        let (h, n) = (
            c["claim"]["held"].as_u64().unwrap(),
            c["claim"]["n"].as_u64().unwrap(),
        );
        match by.iter_mut().find(|e| e.0 == s) {
            Some(e) => (e.1, e.2) = (e.1 + h, e.2 + n),
            None => by.push((s, h, n)),
        }
    }
    let (h, n) = by.iter().fold((0, 0), |(a, b), e| (a + e.1, b + e.2));
    assert!(
        clause.contains(&format!("Table 1's claim held on {h} of {n} (")),
        "{clause}"
    );
    let schemes: Vec<String> = by
        .iter()
        .map(|(s, h, n)| format!("{s} {h} of {n}"))
        .collect();
    assert!(
        clause.contains(&format!("by scheme {}", schemes.join(", "))),
        "{clause}"
    );
    assert!(
        clause.contains("all have scheme fpm, wall repulsive"),
        "{clause}"
    );
}
