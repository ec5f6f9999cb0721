//! A run's result in words a reader can check against its numbers: how it ended, its verdict
//! against the analytic solution (the one rule of [`super::classify`]) and, where it applies,
//! that the flow froze. The pages lead with these sentences; they format no HTML.

use super::classify::error_at;
use super::pareto::{ParetoReport, Row as ParetoRow};
use super::stats::wilson;
use super::stats::{Interval, MedianTime};
use super::summary::{
    Cell, Claim, Summary, VortexCell, CLAIM_FROM_S, CLAIM_LINF, CLAIM_VMAX, CONFIDENCE,
};
use crate::records::{Outcome, RunReport};
use sph_core::diagnostics::DriftStatus;
use sph_core::scene::LayoutKind;

pub use sph_core::diagnostics::{loss_words, pct, secs, sig3};

/// The drift detector's verdict in words, for a table cell: the verdict's own summary, the
/// one sentence every page gives for the run.
pub fn drift_words(r: &RunReport) -> String {
    r.drift.summary.clone()
}

/// "lost at 17.94 s (a particle through the wall)", if the run was lost.
pub fn lost(r: &RunReport) -> Option<String> {
    let d = r.drift.divergence.as_ref()?;
    Some(format!("lost at {} ({})", secs(d.t), loss_words(&d.kind)))
}

/// How the run ended: "completed to 30 s", "stopped on a confirmed drift at 12 s", or its loss.
pub fn ending(r: &RunReport) -> String {
    let last = r.samples.last().map_or(0.0, |s| s.t);
    match &r.outcome {
        Outcome::Completed => format!("completed to {}", secs(r.case.t_end)),
        Outcome::StoppedOnDrift => format!("stopped on a confirmed drift at {}", secs(last)),
        Outcome::Diverged(_) | Outcome::Panicked(_) => {
            lost(r).unwrap_or_else(|| format!("lost at {}", secs(last)))
        }
    }
}

/// How the run ended, as the predicate of a sentence about it ("the run {}"): "completed to
/// 30 s", "was lost at 17.94 s (a particle through the wall)".
pub fn ended(r: &RunReport) -> String {
    let e = ending(r);
    if e.starts_with("lost") {
        format!("was {e}")
    } else {
        e
    }
}

/// The verdict against the analytic solution in words, with the numbers it rests on: the
/// detector's summary, and for a settled accurate run the settled error.
pub fn verdict_words(r: &RunReport) -> String {
    let d = &r.drift;
    match (d.status, &d.accuracy) {
        (DriftStatus::Drifting | DriftStatus::Steady, Some(a)) => format!(
            "{} (median L-inf error {} of v0 once settled)",
            d.summary,
            pct(a.reference_median)
        ),
        _ => d.summary.clone(),
    }
}

/// The L-inf errors at the times a reader compares with the paper (1, 10 and 30 s, those the
/// run reached): "74.8 % at 1 s, 99.9 % at 10 s, 99.9 % at 30 s".
pub fn errors(r: &RunReport) -> String {
    [1.0, 10.0, 30.0]
        .iter()
        .filter(|&&t| t <= r.case.t_end + 1e-9)
        .filter_map(|&t| error_at(r, t).map(|e| format!("{} at {}", pct(e), secs(t))))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The whole answer for one run: "completed to 30 s; steady to 30 s (median L-inf error
/// 0.35 % of v0 once settled). L-inf error of v_x over v0: 0.4 % at 1 s, ...".
pub fn run_answer(r: &RunReport) -> String {
    let head = run_head(r, &verdict_words(r));
    let errs = errors(r);
    if errs.is_empty() {
        format!("{head}.")
    } else {
        format!("{head}. L-inf error of v_x over v0: {errs}.")
    }
}

/// How the run ended and its verdict, once each: a lost run's verdict says its loss.
fn run_head(r: &RunReport, verdict: &str) -> String {
    if r.drift.status == DriftStatus::Lost {
        verdict.to_string()
    } else {
        format!("{}; {verdict}", ending(r))
    }
}

/// One run in a clause, for a page over several: "completed to 30 s; frozen to 30 s: ...
/// (L-inf error 74.8 % at 1 s, 99.9 % at 30 s)".
pub fn run_brief(r: &RunReport) -> String {
    let errs = errors(r);
    if errs.is_empty() {
        run_state(r)
    } else {
        format!("{} (L-inf error {errs})", run_state(r))
    }
}

/// A run in a few words, for a panel's title: "frozen", "drifting from 3.4 s", "steady",
/// "lost at 17.94 s".
pub fn run_outline(r: &RunReport) -> String {
    let d = &r.drift;
    match d.status {
        DriftStatus::Lost => format!("lost at {}", secs(d.diverged_at_s().unwrap_or(f64::NAN))),
        DriftStatus::Drifting => format!("drifting from {}", secs(d.onset_s.unwrap_or(f64::NAN))),
        s => s.words().to_string(),
    }
}

/// [`run_brief`] without the errors: "completed to 30 s; the verdict".
pub fn run_state(r: &RunReport) -> String {
    run_head(r, &r.drift.summary)
}

/// A cell's name in words: "sound_speed_factor=1.0 shifting=0.1" -> "sound speed factor 1.0,
/// shifting 0.1"; the base of a one-at-a-time study is "the base setup".
pub fn cell_words(cell: &str) -> String {
    // A particle count set on both axes reads as one: "scene.nx=50 scene.ny=50" -> "50 x 50".
    let value = |key: &str| {
        cell.split_whitespace()
            .find_map(|p| p.strip_prefix(key)?.strip_prefix('='))
    };
    let grid = value("scene.nx").zip(value("scene.ny"));
    let parts: Vec<String> = cell
        .split_whitespace()
        .filter_map(|p| match (p, grid) {
            ("base", _) => Some("the base setup".to_string()),
            (p, Some((nx, ny))) if p.starts_with("scene.nx=") => Some(format!("{nx} x {ny}")),
            (p, Some(_)) if p.starts_with("scene.ny=") => None,
            (p, _) => Some(p.replace('_', " ").replacen('=', " ", 1)),
        })
        .collect();
    parts.join(", ")
}

/// A median survival time with its 95 % interval: "19.2 s [17.8, 20.9]" (an open end as —),
/// or "not reached" where more than half the members never drifted.
pub fn median_words(m: &MedianTime) -> String {
    let b = |t: Option<f64>| t.map_or("—".to_string(), sig3);
    match (m.estimate, m.low) {
        (Some(t), _) => format!("{} s [{}, {}]", sig3(t), b(m.low), b(m.high)),
        (None, Some(lo)) => format!(
            "not reached (more than half never drifted; at least {} s)",
            sig3(lo)
        ),
        (None, None) => "not reached (more than half never drifted)".to_string(),
    }
}

/// A percentage for an interval's ends: one decimal below 10 %, none above ("1.8", "40").
fn end_pct(x: f64) -> String {
    let p = 100.0 * x;
    if p < 10.0 && p > 0.0 {
        format!("{p:.1}")
    } else {
        format!("{p:.0}")
    }
}

/// A proportion with its interval: "1 of 10 (10 %; 95 % Wilson interval 1.8-40 %)".
pub fn fraction_words(k: usize, n: usize, i: &Interval) -> String {
    format!(
        "{k} of {n} ({} %; {:.0} % Wilson interval {}-{} %)",
        end_pct(i.estimate),
        100.0 * CONFIDENCE,
        end_pct(i.low),
        end_pct(i.high)
    )
}

/// A study's selection of members in words: {"variant": "shifting=0.1"} -> "shifting 0.1",
/// {"variant": "base"} -> "the base setup", {"scheme": "sph", "dt_factor": 0.9} -> "dt factor
/// 0.9, scheme sph".
pub fn selector_words(v: &serde_json::Value) -> String {
    let Some(map) = v.as_object() else {
        return v.to_string();
    };
    let parts: Vec<String> = map
        .iter()
        .map(|(k, v)| {
            let value = match v {
                serde_json::Value::String(s) => s.clone(),
                other => other.to_string(),
            };
            if k == "variant" {
                cell_words(&value)
            } else {
                format!("{} {value}", k.replace('_', " "))
            }
        })
        .collect();
    parts.join(", ")
}

/// Up to this many cells, a study's answer gives Table 1's claim cell by cell; beyond it, one
/// item counts the cells where it held on every member and says what they have in common
/// ([`cells_in_common`]).
pub const CLAIM_CELLS_ITEMIZED: usize = 8;

/// Each cell name's `key=value` parts ("base" and other bare words left out).
fn key_values<'a>(cells: &[&'a str]) -> Vec<Vec<(&'a str, &'a str)>> {
    cells
        .iter()
        .map(|c| {
            c.split_whitespace()
                .filter_map(|p| p.split_once('='))
                .collect()
        })
        .collect()
}

/// The `key=value` parts every one of `cells` shares, in words ("scheme fpm"); empty for none.
pub fn shared_parts(cells: &[&str]) -> Vec<String> {
    let parts = key_values(cells);
    let Some(first) = parts.first() else {
        return Vec::new();
    };
    first
        .iter()
        .filter(|(k, v)| {
            parts
                .iter()
                .all(|c| c.iter().any(|(k2, v2)| k2 == k && v2 == v))
        })
        .map(|(k, v)| cell_words(&format!("{k}={v}")))
        .collect()
}

/// What a set of cells (their names, `key=value` parts) has in common, in words: the parts
/// every one shares, then, axis by axis, how many take each value ("by jitter 0.01 / 0.1:
/// 8 / 7"), in the order the values first appear. An axis that splits the cells as an earlier
/// one does (a setting tied to another) is left out. Empty for no cells.
pub fn cells_in_common(cells: &[&str]) -> String {
    let parts = key_values(cells);
    let Some(first) = parts.first() else {
        return String::new();
    };
    let value = |cell: &[(&str, &str)], key: &str| {
        cell.iter()
            .find(|(k, _)| *k == key)
            .map_or("—", |(_, v)| *v)
            .to_string()
    };
    let words = |k: &str, v: &str| cell_words(&format!("{k}={v}"));
    let (mut shared, mut splits) = (Vec::new(), Vec::new());
    let mut seen: Vec<Vec<usize>> = Vec::new();
    for (key, v0) in first {
        let values: Vec<String> = parts.iter().map(|c| value(c, key)).collect();
        if values.iter().all(|v| v == v0) {
            shared.push(words(key, v0));
            continue;
        }
        let mut order: Vec<&String> = Vec::new();
        let pattern: Vec<usize> = values
            .iter()
            .map(|v| {
                order.iter().position(|o| *o == v).unwrap_or_else(|| {
                    order.push(v);
                    order.len() - 1
                })
            })
            .collect();
        if seen.contains(&pattern) {
            continue;
        }
        seen.push(pattern.clone());
        let counts: Vec<String> = (0..order.len())
            .map(|k| pattern.iter().filter(|&&p| p == k).count().to_string())
            .collect();
        let names: Vec<&str> = order.iter().map(|v| v.as_str()).collect();
        splits.push(format!(
            "by {} {}: {}",
            words(key, "").trim_end(),
            names.join(" / "),
            counts.join(" / ")
        ));
    }
    let mut out = String::new();
    if !shared.is_empty() {
        out.push_str(&format!(", all of them {}", shared.join(", ")));
    }
    if !splits.is_empty() {
        out.push_str(&format!("; {}", splits.join("; ")));
    }
    out
}

/// The members of a cell that the detector judged (all but too-short ones and errors).
fn judged(c: &Cell) -> usize {
    c.counts
        .iter()
        .filter(|(k, _)| !matches!(k.as_str(), "too-short" | "undetermined"))
        .map(|(_, v)| v)
        .sum()
}

/// How many of a study's members have a record: "N of M members recorded", led by "partial: "
/// where some have none.
pub fn recorded_words(s: &Summary) -> String {
    format!(
        "{}{} of {} members recorded",
        if s.partial { "partial: " } else { "" },
        s.recorded,
        s.members
    )
}

/// The judged members of a study by verdict, in the detector's order: "2 lost, 1 frozen, 3
/// drifting, 4 steady" (the verdicts no member has left out).
pub fn verdict_counts(s: &Summary) -> String {
    crate::analysis::summary::CLASSES[..5]
        .iter()
        .filter_map(|k| {
            let n: usize = s.cells.iter().map(|c| c.count(k)).sum();
            (n > 0).then(|| format!("{n} {}", k.replace('-', " ")))
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// An atlas's answer in plain sentences, before its statistics: for each axis (the scheme,
/// the wall, each stabiliser, the disorder), how its values' members ended, verdict by
/// verdict, with the median time of the losses: "scheme fpm steady in 47 of 96 (lost 30,
/// median at 7.65 s; wrong state 16; drifting 3); scheme kgc ...". Axes of one value, and an
/// axis that splits the members as another did, are left out.
pub fn atlas_sentences(s: &Summary) -> Vec<String> {
    use std::collections::BTreeMap;
    let words = |k: &str, v: &str| cell_words(&format!("{k}={v}"));
    // The axes in the study's order (a cell's name lists them so).
    let mut axes: Vec<String> = Vec::new();
    for c in &s.cells {
        for part in c.cell.split_whitespace() {
            if let Some((k, _)) = part.split_once('=') {
                if !axes.iter().any(|a| a == k) {
                    axes.push(k.to_string());
                }
            }
        }
    }
    let mut seen: Vec<Vec<(usize, usize)>> = Vec::new();
    let mut out = Vec::new();
    for axis in &axes {
        // value -> (members by verdict, loss times)
        let mut by: BTreeMap<String, (BTreeMap<String, usize>, Vec<f64>)> = BTreeMap::new();
        for c in &s.cells {
            let v = c
                .values
                .get(axis)
                .map_or("—".to_string(), crate::setup::resolve::label);
            let e = by.entry(v).or_default();
            for m in &c.member_rows {
                let k = crate::analysis::summary::current_name(&m.status).to_string();
                *e.0.entry(k).or_insert(0) += 1;
                if let Some(t) = m.lost_s {
                    e.1.push(t);
                }
            }
        }
        // An axis that splits the members as another did (a stabiliser's own band) says
        // nothing new.
        let split: Vec<(usize, usize)> = by
            .values()
            .map(|(n, _)| (n.values().sum(), n.get("steady").copied().unwrap_or(0)))
            .collect();
        if by.len() < 2 || seen.contains(&split) {
            continue;
        }
        seen.push(split);
        let parts: Vec<String> = by
            .iter()
            .map(|(v, (n, lost))| {
                let total: usize = n.values().sum();
                let steady = n.get("steady").copied().unwrap_or(0);
                let rest: Vec<String> = crate::analysis::summary::CLASSES
                    .iter()
                    .filter(|k| **k != "steady")
                    .filter_map(|k| {
                        let x = n.get(*k).copied().unwrap_or(0);
                        (x > 0).then(|| {
                            if *k == "lost" {
                                let med = crate::analysis::stats::quantile(lost, 0.5);
                                format!(
                                    "lost {x}{}",
                                    med.map_or(String::new(), |m| format!(
                                        ", median at {}",
                                        secs(m)
                                    ))
                                )
                            } else {
                                format!("{} {x}", k.replace('-', " "))
                            }
                        })
                    })
                    .collect();
                let rest = if rest.is_empty() {
                    String::new()
                } else {
                    format!(" ({})", rest.join("; "))
                };
                format!("{} steady in {steady} of {total}{rest}", words(axis, v))
            })
            .collect();
        out.push(parts.join("; "));
    }
    out
}

/// A study's answer: how many members held an accurate steady state (the headline, with the
/// other verdicts), then the longest- and shortest-lived cells by their median onset and
/// steady fraction, the cell nearest the paper's Fig. 3 and each comparison's log-rank test
/// (the items).
pub fn study_answer(s: &Summary) -> (String, Vec<String>) {
    let mut out = Vec::new();
    let stable: usize = s.cells.iter().map(|c| c.count("steady")).sum();
    let n: usize = s.cells.iter().map(judged).sum();
    out.extend(claim_items(s, stable, n));
    // The vortex's own measures first, where the study is of it.
    out.extend(vortex_items(s));
    out.extend(cell_ends(s));
    out.extend(nearest_item(s));
    out.extend(s.comparisons.iter().map(comparison_item));
    let head = out.remove(0);
    (format!("{head}."), out)
}

/// The answer's headline and Table 1's items: the claim member by member where the study
/// judges it (the paper's own measure first), then the detector's steady count.
fn claim_items(s: &Summary, stable: usize, n: usize) -> Vec<String> {
    let mut out = Vec::new();
    let claims: Vec<(&Cell, &Claim)> = s
        .cells
        .iter()
        .filter_map(|c| Some((c, c.claim.as_ref()?)))
        .collect();
    if claims.is_empty() {
        out.push(format!(
            "{}; {stable} of the {n} judged were steady (settled accurate, no drift) to {} s ({})",
            recorded_words(s),
            fmt_s(s.horizon_s),
            verdict_counts(s)
        ));
    } else {
        // The paper's own measure first: Table 1's claim, member by member; then the
        // detector's, which also counts an error that grows within the claim's bounds.
        let (held, of) = claims
            .iter()
            .fold((0, 0), |(h, n), (_, c)| (h + c.held, n + c.n));
        out.push(format!(
            "{}; Table 1's claim (v_max within {:.0} % of v0 at 10, 20 \
             and 30 s, the L-inf error within {:.0} % at every sample from {} s to {} s) held \
             on {}; by the drift detector, which also counts an error that rises more than {} % \
             of v0 past its noise from its settled level and stays, {stable} of the {n} judged \
             were steady ({})",
            recorded_words(s),
            100.0 * CLAIM_VMAX,
            100.0 * CLAIM_LINF,
            fmt_s(CLAIM_FROM_S),
            fmt_s(s.horizon_s),
            fraction_words(held, of, &wilson(held, of, CONFIDENCE)),
            end_pct(claims[0].1.departure_tol),
            verdict_counts(s)
        ));
        if claims.len() > CLAIM_CELLS_ITEMIZED && claims.iter().any(|(_, cl)| cl.held > 0) {
            let whole: Vec<&str> = claims
                .iter()
                .filter(|(_, cl)| cl.held_by_all())
                .map(|(c, _)| c.cell.as_str())
                .collect();
            let partly = claims
                .iter()
                .filter(|(_, cl)| cl.held > 0 && cl.held < cl.n)
                .count();
            let mut item = format!(
                "the claim held on every member of {} of the {} cells",
                whole.len(),
                claims.len()
            );
            if partly > 0 {
                item.push_str(&format!(" (on some members of {partly} more)"));
            }
            item.push_str(&cells_in_common(&whole));
            out.push(item);
        }
        let itemized = if claims.len() > CLAIM_CELLS_ITEMIZED {
            &claims[..0]
        } else {
            &claims[..]
        };
        for (c, cl) in itemized {
            // The bounds over the members that reached the times they are read at; where none
            // did, say so rather than print an empty bound.
            let reached = match (cl.worst_vmax, cl.worst_linf) {
                (None, _) => "no member reached 10 s".to_string(),
                (Some(v), None) => format!(
                    "v_max at most {} off v0 at 10-30 s over the members that reached those times; \
                     none was kept to {} s",
                    pct(v),
                    fmt_s(s.horizon_s)
                ),
                (Some(v), Some(l)) => format!(
                    "v_max at most {} off v0 at 10-30 s, L-inf at most {} from {} s (over the \
                     members kept to the end)",
                    pct(v),
                    pct(l),
                    fmt_s(CLAIM_FROM_S)
                ),
            };
            let bounds = format!(
                "{reached}; a member's mean wall time {:.0} s",
                c.mean_wall_s
            );
            out.push(if claims.len() == 1 {
                bounds
            } else {
                format!(
                    "{}: the claim held on {}; {bounds}",
                    cell_words(&c.cell),
                    fraction_words(cl.held, cl.n, &cl.interval),
                )
            });
        }
    }
    out
}

/// The longest- and shortest-lived cells by their median onset and steady fraction, or the
/// cells all alike.
fn cell_ends(s: &Summary) -> Vec<String> {
    let mut out = Vec::new();
    // Longest-lived first: the median onset (not reached is longest), then the stable
    // fraction; a cell with one stable member among early drifts is not the longest-lived.
    let key = |c: &Cell| {
        (
            c.median_onset.estimate.unwrap_or(f64::INFINITY),
            c.fraction("steady").map_or(0.0, |i| i.estimate),
        )
    };
    let mut cells: Vec<&Cell> = s.cells.iter().filter(|c| judged(c) > 0).collect();
    cells.sort_by(|a, b| {
        let (ka, kb) = (key(a), key(b));
        kb.0.total_cmp(&ka.0).then(kb.1.total_cmp(&ka.1))
    });
    let stats = |c: &Cell| {
        let i = c.fraction("steady").cloned().unwrap_or(Interval {
            estimate: f64::NAN,
            low: 0.0,
            high: 1.0,
        });
        // An onset is a time an accurate state was left: a cell none of whose members held one
        // has none, rather than one "not reached".
        let held = ["steady", "drifting", "lost"]
            .iter()
            .map(|k| c.count(k))
            .sum::<usize>();
        let onset = if held == 0 {
            "no member held an accurate state (frozen or a wrong state)".to_string()
        } else {
            format!("median onset {}", median_words(&c.median_onset))
        };
        format!(
            "steady {}, {onset}",
            fraction_words(c.count("steady"), judged(c), &i),
        )
    };
    let describe = |c: &Cell| format!("{}: {}", cell_words(&c.cell), stats(c));
    let same = |a: &Cell, b: &Cell| {
        let (ka, kb) = (key(a), key(b));
        ka.0.total_cmp(&kb.0).is_eq() && ka.1.total_cmp(&kb.1).is_eq()
    };
    // The longest- or shortest-lived end: its one cell by name, or, where several tie (an
    // atlas's many cells that all hold to the horizon), how many and what they share, so that
    // no one of them reads as the best.
    let end = |label: &str, at: &Cell| {
        let tied: Vec<&str> = cells
            .iter()
            .filter(|c| same(c, at))
            .map(|c| c.cell.as_str())
            .collect();
        if tied.len() > 1 {
            format!(
                "{label}: {} cells alike, each {}{}",
                tied.len(),
                stats(at),
                cells_in_common(&tied)
            )
        } else {
            format!("{label} cell, {}", describe(at))
        }
    };
    if let (Some(first), Some(last)) = (cells.first(), cells.last()) {
        let alike = cells.iter().all(|c| same(c, first));
        if cells.len() > 1 && alike {
            // No cell outlives another: name none as the longest-lived.
            out.push(format!(
                "all {} cells alike: each {}",
                cells.len(),
                stats(first)
            ));
        } else if cells.len() > 1 {
            out.push(end("longest-lived", first));
            out.push(end("shortest-lived", last));
        } else {
            out.push(describe(first));
        }
    }
    out
}

/// The cell nearest the paper's Fig. 3, where the study has one.
fn nearest_item(s: &Summary) -> Option<String> {
    let near = s.nearest_fig3.first()?;
    let at_1s = near
        .linf_1s
        .map_or("its members were lost before 1 s".to_string(), |e| {
            format!("median L-inf error at 1 s {}", pct(e))
        });
    Some(format!(
        "nearest the paper's Fig. 3: {} ({at_1s}, median onset {})",
        cell_words(&near.cell),
        near.median_onset.map_or("not reached".to_string(), secs)
    ))
}

/// A comparison's item: its log-rank test on the onsets, each side's losses.
fn comparison_item(c: &crate::analysis::summary::Comparison) -> String {
    let p = c.test.p_value;
    let verdict = if p < 1.0 - CONFIDENCE {
        "the onsets differ"
    } else {
        "no difference shown"
    };
    // Where a side lost members, when: the answer a stability question asks first.
    let lost = match &c.lost {
        Some(l) if l.iter().any(|x| x.lost > 0) => {
            let side = |x: &crate::analysis::summary::Losses| match (x.median_s, x.range_s) {
                (Some(m), Some((lo, hi))) => format!(
                    "{} of {} (median {}, {}-{})",
                    x.lost,
                    x.finished,
                    secs(m),
                    sig3(lo),
                    secs(hi)
                ),
                _ => format!("{} of {}", x.lost, x.finished),
            };
            format!("; lost {} against {}", side(&l[0]), side(&l[1]))
        }
        _ => String::new(),
    };
    // A side none of whose members held an accurate state (all frozen or wrong) has no
    // time on one to compare.
    if let Some(side) = c.n.iter().position(|&n| n == 0) {
        return format!(
                "{}: no member of {} held an accurate state (frozen or a wrong state), so there is no time on one to compare{lost}",
                c.name,
                if side == 0 { "the first side" } else { "the second side" }
            );
    }
    format!(
        "{}: median onset {} against {}, log-rank p = {}, {verdict}{lost}",
        c.name,
        median_words(&c.median_onset[0]),
        median_words(&c.median_onset[1]),
        p_words(p)
    )
}

/// A Taylor-Green study's items: the cells with the lowest and the highest L1 error of the speed
/// at the horizon, each with its fitted decay's error, and the cells lost before the horizon.
fn vortex_items(s: &Summary) -> Vec<String> {
    let horizon = s.horizon_s;
    let at_end = |v: &VortexCell| v.l1.last().and_then(|x| x.2);
    let mut kept: Vec<(&Cell, &VortexCell, f64, f64)> = s
        .cells
        .iter()
        .filter_map(|c| {
            let v = c.vortex.as_ref()?;
            (v.lost == 0).then_some(())?;
            Some((c, v, at_end(v)?, v.decay_error?.median))
        })
        .collect();
    kept.sort_by(|a, b| a.2.total_cmp(&b.2));
    let describe = |(c, _, l1, decay): &(&Cell, &VortexCell, f64, f64)| {
        format!(
            "{}: L1 error of the speed {} at {}, decay rate {} off -8 pi^2 / Re",
            cell_words(&c.cell),
            pct(*l1),
            secs(horizon),
            signed(*decay)
        )
    };
    let mut out = Vec::new();
    if let Some(best) = kept.first() {
        out.push(format!("most accurate cell, {}", describe(best)));
    }
    if kept.len() > 1 {
        out.push(format!(
            "least accurate cell kept to the end, {}",
            describe(&kept[kept.len() - 1])
        ));
    }
    // The cells that lost a member, by when: the earliest and the latest first loss.
    let mut lost: Vec<(f64, &Cell)> = s
        .cells
        .iter()
        .filter_map(|c| Some((c.vortex.as_ref()?.first_lost_s?, c)))
        .collect();
    lost.sort_by(|a, b| a.0.total_cmp(&b.0));
    if let (Some(first), Some(last)) = (lost.first(), lost.last()) {
        out.push(format!(
            "lost before {}: {} of {} cells, from {} ({}) to {}",
            secs(horizon),
            lost.len(),
            s.cells.len(),
            secs(first.0),
            cell_words(&first.1.cell),
            secs(last.0)
        ));
    }
    out
}

/// A relative difference with its sign: "+1.8 %", "-0.41 %" ("—" where not finite).
pub fn signed(x: f64) -> String {
    if !x.is_finite() {
        return "—".into();
    }
    let p = 100.0 * x;
    if p.abs() < 10.0 {
        format!("{p:+.2} %")
    } else {
        format!("{p:+.1} %")
    }
}

/// A p-value as a reader compares it with 0.05: "0.40", "1.5e-8".
pub fn p_words(p: f64) -> String {
    if p >= 0.01 {
        format!("{p:.2}")
    } else {
        format!("{p:.1e}")
    }
}

fn fmt_s(t: f64) -> String {
    secs(t).trim_end_matches(" s").to_string()
}

/// The Pareto study's answer: a headline (how many runs reach the horizon, the most accurate
/// one), then one item per layout (its front, and its lost runs by scheme with when they were
/// lost) and one for the convergence orders.
pub fn pareto_answer(r: &ParetoReport) -> (String, Vec<String>) {
    let run = |x: &ParetoRow| format!("{} {} x {}", x.scheme.name().to_uppercase(), x.nx, x.ny);
    let cost = |x: &ParetoRow| format!("{} wall s per simulated s", sig3(x.wall_s_per_sim_s));
    // The layouts in a reader's words.
    let layout_words = |l: LayoutKind| match l {
        LayoutKind::Jittered => "the jittered lattice",
        LayoutKind::Mesh => "the mesh",
        _ => "the lattice",
    };
    let reached: Vec<&ParetoRow> = r.rows.iter().filter(|x| x.linf_rel_end.is_some()).collect();
    let best = reached.iter().min_by(|a, b| {
        a.linf_rel_end
            .unwrap_or(f64::INFINITY)
            .total_cmp(&b.linf_rel_end.unwrap_or(f64::INFINITY))
    });
    let head = match best {
        Some(b) => format!(
            "{} of {} runs reach {}; the most accurate there is {} from {} ({} L-inf error, {}).",
            reached.len(),
            r.rows.len(),
            secs(r.t_end),
            run(b),
            layout_words(b.layout),
            b.linf_rel_end.map_or("—".to_string(), pct),
            cost(b)
        ),
        None => format!(
            "None of the {} runs reaches {}.",
            r.rows.len(),
            secs(r.t_end)
        ),
    };
    let mut items = Vec::new();
    let mut layouts: Vec<LayoutKind> = Vec::new();
    for row in &r.rows {
        if !layouts.contains(&row.layout) {
            layouts.push(row.layout);
        }
    }
    for layout in layouts {
        let rows: Vec<&ParetoRow> = r.rows.iter().filter(|x| x.layout == layout).collect();
        let front: Vec<String> = rows
            .iter()
            .filter(|x| x.non_dominated)
            .map(|x| {
                format!(
                    "{} ({}, {})",
                    run(x),
                    x.linf_rel_end.map_or("—".to_string(), pct),
                    cost(x)
                )
            })
            .collect();
        let front = if front.is_empty() {
            format!("no run reaches {}", secs(r.t_end))
        } else {
            format!("the front is {}", front.join(", "))
        };
        // The lost runs by scheme, with the range of times they were lost at.
        let mut lost: Vec<String> = Vec::new();
        let mut schemes: Vec<sph_core::Scheme> = Vec::new();
        for x in rows.iter().filter(|x| x.linf_rel_end.is_none()) {
            if !schemes.contains(&x.scheme) {
                schemes.push(x.scheme);
            }
        }
        let n_lost = rows.iter().filter(|x| x.linf_rel_end.is_none()).count();
        for scheme in schemes {
            let times: Vec<f64> = rows
                .iter()
                .filter(|x| x.scheme == scheme && x.linf_rel_end.is_none())
                .map(|x| x.t_reached)
                .collect();
            let lo = times.iter().cloned().fold(f64::INFINITY, f64::min);
            let hi = times.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            let when = if times.len() == 1 || lo == hi {
                format!("{} s", sig3(lo))
            } else {
                format!("{}-{} s", sig3(lo), sig3(hi))
            };
            lost.push(format!(
                "{} {} of {} at {when}",
                scheme.name().to_uppercase(),
                times.len(),
                rows.iter().filter(|x| x.scheme == scheme).count()
            ));
        }
        let lost = if lost.is_empty() {
            format!("no run lost before {}", secs(r.t_end))
        } else {
            format!(
                "{n_lost} of {} lost before {}: {}",
                rows.len(),
                secs(r.t_end),
                lost.join(", ")
            )
        };
        items.push(format!("from {}: {front}; {lost}", layout_words(layout)));
    }
    let fits: Vec<String> = r
        .fits
        .iter()
        .filter(|f| f.measure != "rms_rel")
        .map(|f| {
            format!(
                "{} dx^{:.2} (R² {:.3})",
                f.scheme.name().to_uppercase(),
                f.order,
                f.r2
            )
        })
        .collect();
    if !fits.is_empty() {
        items.push(format!(
            "convergence on the lattice, to {}: the L-inf error falls as {}; an R² far below 1 is no convergence",
            secs(r.fine_t_end),
            fits.join(", ")
        ));
    }
    (head, items)
}
