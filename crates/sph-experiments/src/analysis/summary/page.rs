//! What a study's page draws from the summary: the values of each axis, the heat maps' sides
//! (an axis or several combined) and their cells' statistics.

use super::CONFIDENCE;
use super::{Heatmap, PageData};
use crate::analysis::stats::{kaplan_meier, Observation};
use crate::setup::resolve::label;
use crate::study::{MemberEntry, Study, StudyHeader};
use serde_json::Value;
use std::collections::BTreeMap;

/// The values an axis takes, in the study file's order: a product axis's or a one-at-a-time
/// axis's values, or for `variant` the base and each one-at-a-time change ("base",
/// "shifting=0.1", ...), as members name theirs.
pub fn axis_values<M>(study: &Study<M>, axis: &str) -> Vec<Value> {
    if axis == "variant" {
        let mut v = vec![Value::String("base".into())];
        for (k, values) in &study.one_at_a_time {
            v.extend(
                values
                    .iter()
                    .map(|x| Value::String(format!("{k}={}", label(x)))),
            );
        }
        return v;
    }
    study
        .axes
        .iter()
        .chain(&study.one_at_a_time)
        .find(|(k, _)| k == axis)
        .map_or_else(Vec::new, |(_, v)| v.clone())
}

/// The rows (or columns) of a heat map's side: for one axis, its values; for axes joined by
/// '+', the combinations of their values that some member of the study has, in the file's
/// order. Each as the (axis, value) pairs that select its members.
pub fn heat_side(study: &Study<MemberEntry>, side: &str) -> Vec<Vec<(String, Value)>> {
    let axes: Vec<&str> = side.split('+').collect();
    let mut combos: Vec<Vec<(String, Value)>> = vec![Vec::new()];
    for a in &axes {
        combos = combos
            .into_iter()
            .flat_map(|c| {
                axis_values(study, a).into_iter().map(move |v| {
                    let mut c = c.clone();
                    c.push((a.to_string(), v));
                    c
                })
            })
            .collect();
    }
    if axes.len() > 1 {
        combos.retain(|c| {
            study.members.iter().any(|m| {
                c.iter()
                    .all(|(a, v)| m.values.get(a).is_some_and(|x| x == v))
            })
        });
    }
    combos
}

/// A heat map side's entry in words: one axis's value as it is; joined axes' values by
/// commas, a number as "axis value" and left out where it is 0 (an optional term off), "none"
/// if nothing is left.
pub fn heat_label(combo: &[(String, Value)]) -> String {
    if let [(_, v)] = combo {
        return label(v);
    }
    let parts: Vec<String> = combo
        .iter()
        .filter_map(|(a, v)| match v {
            Value::Number(n) if n.as_f64() == Some(0.0) => None,
            Value::Number(_) => Some(format!("{} {}", short_axis(a), label(v))),
            _ => Some(label(v)),
        })
        .collect();
    if parts.is_empty() {
        "none".into()
    } else {
        parts.join(", ")
    }
}

/// An axis's name as a heat map's combined label has it: the transport velocity as the
/// field's own abbreviation, TVF (Adami, Hu & Adams 2013); others in words.
fn short_axis(a: &str) -> String {
    match a {
        "transport_velocity" => "TVF".into(),
        _ => a.replace('_', " "),
    }
}

/// The survival curves and the heat map the study file asks for.
/// Members steady to the end of their record, and those judged, of a selection.
type Counter<'a> = dyn Fn(&BTreeMap<String, Value>) -> (usize, usize) + 'a;

pub(super) fn page_data(
    head: &StudyHeader,
    pick: &dyn Fn(&BTreeMap<String, Value>) -> Vec<Observation>,
    steady: &Counter<'_>,
) -> PageData {
    let study = &head.study;
    let p = &study.plots;
    let sel = |pairs: &[(&str, &Value)]| -> BTreeMap<String, Value> {
        pairs
            .iter()
            .map(|(k, v)| (k.to_string(), (*v).clone()))
            .collect()
    };
    let survival = p.survival_by.as_deref().map(|axis| {
        let kms = axis_values(study, axis)
            .iter()
            .map(|v| {
                (
                    format!("{axis} = {}", label(v)),
                    kaplan_meier(&pick(&sel(&[(axis, v)])), CONFIDENCE),
                )
            })
            .collect();
        (axis.to_string(), kms)
    });
    let map = |xa: &str, ya: &str, onset: bool| {
        let (xs, ys) = (heat_side(study, xa), heat_side(study, ya));
        let values = ys
            .iter()
            .map(|y| {
                xs.iter()
                    .map(|x| {
                        let pairs: Vec<(&str, &Value)> =
                            x.iter().chain(y).map(|(a, v)| (a.as_str(), v)).collect();
                        let obs = pick(&sel(&pairs));
                        let (held, judged) = steady(&sel(&pairs));
                        if !onset {
                            // Steady of all the judged members: a frozen or wrong-state
                            // member is not steady, though it is not on the survival curve.
                            (judged > 0).then(|| held as f64 / judged as f64)
                        } else if obs.is_empty() {
                            None
                        } else {
                            // Not reached: beyond the horizon.
                            Some(
                                kaplan_meier(&obs, CONFIDENCE)
                                    .median()
                                    .estimate
                                    .unwrap_or(f64::INFINITY),
                            )
                        }
                    })
                    .collect()
            })
            .collect();
        Heatmap {
            x_axis: xa.to_string(),
            x_labels: xs.iter().map(|c| heat_label(c)).collect(),
            y_axis: ya.to_string(),
            y_labels: ys.iter().map(|c| heat_label(c)).collect(),
            values,
            onset,
        }
    };
    let heatmap = p
        .heatmap
        .as_ref()
        .map(|(xa, ya)| map(xa, ya, p.heatmap_value == "median_onset"));
    let onset_heatmap = p
        .heatmap
        .as_ref()
        .filter(|_| p.heatmap_value == "both")
        .map(|(xa, ya)| map(xa, ya, true));
    PageData {
        head: Some(head.clone()),
        survival,
        heatmap,
        onset_heatmap,
    }
}
