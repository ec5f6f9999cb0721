//! A study's page: `DIR/index.html` with its plots (`survival.svg`, `heatmap.svg`,
//! `bands.svg`) beside it, drawn from the summary [`crate::analysis::summary`] computed.

use super::plot;
use crate::analysis::stats::{Interval, KaplanMeier, MedianTime};
use crate::analysis::summary::{Cell, Summary, BAND_CELLS, PAPER_ONSET_S};
use crate::records::{esc, write_atomic};
use serde_json::Value;
use std::path::Path;

/// Draw the plots and write the page into `dir`.
pub fn write(dir: &Path, s: &Summary) -> anyhow::Result<()> {
    plots(dir, s)?;
    let head = serde_json::to_value(&s.page.head)?;
    write_atomic(&dir.join("index.html"), page(&head, s, dir).as_bytes())?;
    Ok(())
}

/// The page's plots: survival curves per value of one axis (pooled over the others), a heat
/// map over two axes, and each cell's error band.
fn plots(dir: &Path, s: &Summary) -> anyhow::Result<()> {
    let name = s.study.as_str();
    let horizon = s.horizon_s;
    if let Some((axis, kms)) = &s.page.survival {
        let curves: Vec<(String, &KaplanMeier)> = kms.iter().map(|(n, k)| (n.clone(), k)).collect();
        plot::survival_svg(
            &dir.join("survival.svg"),
            &format!("{name}: drift onset by {axis} (Kaplan-Meier, 95 % band)"),
            &curves,
            horizon,
        )?;
    }
    if let Some(h) = &s.page.heatmap {
        let (what, fmt, vmax): (&str, Box<dyn Fn(f64) -> String>, f64) = if h.onset {
            (
                "median drift onset (s)",
                Box::new(|v| format!("{v:.1} s")),
                horizon,
            )
        } else {
            (
                "fraction without drift or divergence",
                Box::new(|v| format!("{:.0} %", 100.0 * v)),
                1.0,
            )
        };
        plot::heatmap_svg(
            &dir.join("heatmap.svg"),
            &format!("{name}: {what}"),
            (&h.x_axis, &h.x_labels),
            (&h.y_axis, &h.y_labels),
            &h.values,
            &*fmt,
            vmax,
        )?;
    }
    let mut shown: Vec<&Cell> = s.cells.iter().collect();
    let title = if shown.len() > BAND_CELLS {
        let at_1s = |c: &Cell| {
            c.linf
                .iter()
                .find(|q| (q.t - 1.0).abs() < 1e-9)
                .and_then(|q| q.median)
                .unwrap_or(f64::INFINITY)
        };
        shown.sort_by(|a, b| at_1s(a).total_cmp(&at_1s(b)));
        shown.truncate(BAND_CELLS);
        format!("{name}: L-inf error, median and 10-90 %, the {BAND_CELLS} cells lowest at 1 s")
    } else {
        format!("{name}: L-inf error, median and 10-90 % per cell")
    };
    let bands: Vec<(String, plot::Band)> = shown
        .iter()
        .map(|c| (c.cell.clone(), c.band.clone()))
        .collect();
    plot::bands_svg(&dir.join("bands.svg"), &title, &bands)?;
    Ok(())
}

fn interval(i: &Interval) -> String {
    if i.estimate.is_nan() {
        "—".into()
    } else {
        format!(
            "{:.0} % [{:.0}, {:.0}]",
            100.0 * i.estimate,
            100.0 * i.low,
            100.0 * i.high
        )
    }
}

fn time(t: Option<f64>) -> String {
    t.map_or("—".into(), |t| format!("{t:.1}"))
}

/// The study's page: the definition, the cells, the comparisons, the throughput and the plots
/// (the SVG files beside it), with nothing fetched from elsewhere.
fn page(head: &Value, s: &Summary, dir: &Path) -> String {
    let study = &head["study"];
    let mut h = format!(
        "<h1>Study {0}</h1>\n<p>{1}</p>\n",
        esc(&s.study),
        esc(study["description"].as_str().unwrap_or(""))
    );
    h += &format!(
        "<p>Stage: {}. {} of {} members recorded; horizon {} s; sphx {} at commit <code>{}</code>; definition hash <code>{}</code>. {:.0} members per thread-hour of their own run time.</p>\n",
        esc(study["stage"].as_str().unwrap_or("—")),
        s.recorded,
        s.members,
        s.horizon_s,
        esc(head["crate_version"].as_str().unwrap_or("")),
        esc(head["git_commit"].as_str().unwrap_or("")),
        esc(&s.definition_hash),
        s.members_per_thread_hour
    );
    let builds: Vec<String> = s
        .record_builds
        .iter()
        .map(|b| {
            format!(
                "commit <code>{}</code> (physics <code>{}</code>): {} members",
                esc(&b.git_commit),
                esc(&b.physics),
                b.members
            )
        })
        .collect();
    if !builds.is_empty() {
        h += &format!(
            "<p>The member records come from {}: {}.</p>\n",
            if builds.len() == 1 {
                "one build"
            } else {
                "several builds"
            },
            builds.join("; ")
        );
    }
    let def = serde_json::json!({
        "reproduction": study["reproduction"],
        "base": study["base"],
        "axes": study["axes"],
        "exclude": study["exclude"],
        "seeds": study["seeds"],
        "sample_interval_s": study["sample_interval_s"],
        "record_interval_s": study["record_interval_s"],
        "stop_on_drift": study["stop_on_drift"],
        "drift": study["drift"],
        "compare": study["compare"],
        "plots": study["plots"],
    });
    h += &format!(
        "<h2>Definition</h2>\n<pre>{}</pre>\n",
        esc(&serde_json::to_string_pretty(&def).unwrap_or_default())
    );
    if s.cells_without_records > 0 {
        h += &format!(
            "<p>{} cells have no record yet (a shard, or an interrupted study: <code>--resume</code> completes it) and are left out below.</p>\n",
            s.cells_without_records
        );
    }
    h += "<h2>Cells</h2>\n<p>Member records are <code>members/&lt;id&gt;.json</code> beside this page where the study was run (the committed reference results keep this page, <a href=\"summary.json\">summary.json</a> with every member at 1, 10, 20 and 30 s, <a href=\"study.json\">study.json</a> and <a href=\"sessions.json\">sessions.json</a>). Fractions of the judged members with 95 % Wilson intervals; the onset is the drift's, or the divergence's when no drift came first, with members still stable right-censored (Kaplan-Meier median and its 95 % interval; — where not reached).</p>\n<table><tr><th>cell</th><th>members</th><th>stable</th><th>stable, wrong state</th><th>drifting</th><th>diverged</th><th>undetermined / error</th><th>accurate</th><th>median onset (s)</th><th>L-inf median at 1 s</th><th>at the end</th><th>mean wall time</th><th>records</th></tr>\n";
    for c in &s.cells {
        let pct = |v: Option<f64>| v.map_or("—".into(), |v| format!("{:.2} %", 100.0 * v));
        let links: Vec<String> = c.member_ids.iter().map(|id| esc(id)).collect();
        h += &format!(
            "<tr><td style=\"text-align:left\">{}</td><td>{} / {}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{} / {}</td><td>{}</td><td>{} [{}, {}]</td><td>{}</td><td>{}</td><td>{:.1} s</td><td style=\"text-align:left\">{}</td></tr>\n",
            esc(&c.cell),
            c.recorded,
            c.members,
            interval(&c.fractions["stable"]),
            interval(&c.fractions["stable-wrong-state"]),
            interval(&c.fractions["drifting"]),
            interval(&c.fractions["diverged"]),
            c.counts["undetermined"],
            c.errors,
            interval(&c.accurate),
            time(c.median_onset.estimate),
            time(c.median_onset.low),
            time(c.median_onset.high),
            pct(c.linf.first().and_then(|q| q.median)),
            pct(c.linf.last().and_then(|q| q.median)),
            c.mean_wall_s,
            links.join(" ")
        );
    }
    h += "</table>\n";
    if !s.nearest_fig3.is_empty() {
        h += &format!("<h2>Nearest the paper's Fig. 3</h2>\n<p>The cells of conventional SPH with eq. 14 (the method of the paper's Fig. 3), nearest first. The paper's Fig. 3: conventional SPH agrees with the analytic profile to about 1 s and has visibly left it by 10 s. Here: paper-like = accurate once developed (median L-inf over the reference window at most 5 % of v0) and a drift onset in {}-{} s; distance = ln(L-inf median at 1 s / 5 %) where above 5 %, plus the log distance of the median onset from that window (0 inside).</p>\n<table><tr><th>cell</th><th>paper-like</th><th>L-inf median at 1 s</th><th>median onset (s)</th><th>distance</th></tr>\n", PAPER_ONSET_S.0, PAPER_ONSET_S.1);
        for n in &s.nearest_fig3 {
            h += &format!(
                "<tr><td style=\"text-align:left\">{}</td><td>{:.0} %</td><td>{}</td><td>{}</td><td>{:.2}</td></tr>\n",
                esc(&n.cell),
                100.0 * n.paper_like,
                n.linf_1s.map_or("—".into(), |v| format!("{:.2} %", 100.0 * v)),
                time(n.median_onset),
                n.distance
            );
        }
        h += "</table>\n";
    }
    let tp = &s.throughput;
    if !tp.sessions.is_empty() {
        h += &format!(
            "<h2>Throughput</h2>\n<p>{} session(s), {} members run in {:.0} s of wall time: {:.0} members per hour on {} thread(s); the members' runs took {:.1} % of the thread time (the rest: the estimate before the start, record writing, threads idle at the end).</p>\n",
            tp.sessions.len(),
            tp.members_run,
            tp.wall_s,
            tp.members_per_hour,
            tp.sessions.iter().map(|x| x.jobs).max().unwrap_or(1),
            100.0 * tp.solver_share
        );
    }
    if !s.comparisons.is_empty() {
        h += "<h2>Comparisons</h2>\n<p>Log-rank test of the onset (drift, or divergence when no drift came first; stable members right-censored) between two selections of members.</p>\n<table><tr><th>comparison</th><th>a</th><th>b</th><th>members</th><th>drifted: observed / expected</th><th>median onset a (s)</th><th>median onset b (s)</th><th>chi-square</th><th>p</th></tr>\n";
        for c in &s.comparisons {
            let m = |x: &MedianTime| {
                format!("{} [{}, {}]", time(x.estimate), time(x.low), time(x.high))
            };
            h += &format!(
                "<tr><td style=\"text-align:left\">{}</td><td>{}</td><td>{}</td><td>{} / {}</td><td>{} / {:.1}, {} / {:.1}</td><td>{}</td><td>{}</td><td>{:.2}</td><td>{:.2e}</td></tr>\n",
                esc(&c.name),
                esc(&c.a.to_string()),
                esc(&c.b.to_string()),
                c.n[0],
                c.n[1],
                c.test.observed[0],
                c.test.expected[0],
                c.test.observed[1],
                c.test.expected[1],
                m(&c.median_onset[0]),
                m(&c.median_onset[1]),
                c.test.chi2,
                c.test.p_value
            );
        }
        h += "</table>\n";
    }
    h += "<h2>Plots</h2>\n";
    for (f, what) in [
        ("survival.svg", "Kaplan-Meier survival of the onset (the drift's, or the divergence's when no drift came first) per value of one axis, pooled over the others, with 95 % bands: the fraction of members not yet drifting against time. The paper's Fig. 3 corresponds to one member of conventional SPH from the lattice, leaving the analytic profile between 1 and 10 s."),
        ("heatmap.svg", "The chosen statistic over two axes, pooled over the rest."),
        ("bands.svg", "Per cell, the L-inf error of v_x over v0 against time: the median (line) and the 10-90 % quantiles (band) of its members."),
    ] {
        if dir.join(f).is_file() {
            h += &format!(
                "<figure><a href=\"{f}\"><img src=\"{f}\" alt=\"{f}\" style=\"max-width:100%\"></a><figcaption>{}</figcaption></figure>\n",
                esc(what)
            );
        }
    }
    super::page::shell_html(&format!("study {}", s.study), &h)
}
