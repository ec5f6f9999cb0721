//! The findings every page leads with: words that match the run's own numbers (the verdict,
//! the ending, the errors quoted), and numbers written as a reader compares them.

use sph_core::RunConfig;
use sph_experiments::analysis::finding::{cell_words, p_words, pct, run_answer, secs};
use sph_experiments::run::{run_case, CaseSpec, Progress};

#[test]
fn numbers_are_written_as_a_reader_compares_them() {
    assert_eq!(pct(0.748), "74.8 %");
    assert_eq!(pct(0.00279), "0.279 %");
    assert_eq!(pct(10.53), "1053 %");
    assert_eq!(pct(0.000_123_4), "0.0123 %");
    assert_eq!(pct(-0.002_64), "-0.264 %");
    assert_eq!(pct(f64::NAN), "n/a");
    assert_eq!(secs(17.94), "17.94 s");
    assert_eq!(secs(30.0), "30 s");
    assert_eq!(secs(0.03), "0.03 s");
    assert_eq!(secs(0.025), "0.025 s");
    assert_eq!(secs(0.1), "0.1 s");
    assert_eq!(secs(4.5), "4.5 s");
    assert_eq!(
        cell_words("sound_speed_factor=1.0 shifting=0.1"),
        "sound speed factor 1.0, shifting 0.1"
    );
    assert_eq!(cell_words("base"), "the base setup");
    // Both particle counts as one grid, where a study sets both; one alone stays a key.
    assert_eq!(
        cell_words("scheme=fpm scene.nx=100 scene.ny=100 layout=lattice"),
        "scheme fpm, 100 x 100, layout lattice"
    );
    assert_eq!(cell_words("scene.nx=40"), "scene.nx 40");
    assert_eq!(p_words(0.400_113_6), "0.40");
    assert_eq!(p_words(1.484_422e-8), "1.5e-8");
}

/// The number right after `after` in `text` ("74.8 %" -> 74.8).
fn number_after(text: &str, after: &str) -> f64 {
    let at = text
        .find(after)
        .unwrap_or_else(|| panic!("no {after:?} in {text:?}"));
    let rest = &text[at + after.len()..];
    let end = rest
        .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-' || c == 'e'))
        .unwrap_or(rest.len());
    rest[..end]
        .parse()
        .unwrap_or_else(|_| panic!("no number after {after:?} in {text:?}"))
}

#[test]
fn the_literal_lattice_run_reads_completed_and_in_a_wrong_state_with_its_numbers() {
    // SPH from the lattice, the paper's setup taken literally, past the reference window.
    let spec = CaseSpec::new("sph-lattice", RunConfig::default(), 2.5);
    let r = run_case(&spec, &Progress::hidden()).unwrap();
    let a = run_answer(&r);
    let acc = r.drift.accuracy.as_ref().expect("judged by 2.5 s");
    assert!(!acc.accurate, "the literal lattice is wrong once developed");
    // By 2.5 s its flow still moves (it stops later): a wrong state, said to its horizon.
    assert!(
        a.starts_with("completed to 2.5 s; wrong state to 2.5 s: L-inf "),
        "{a}"
    );
    // The quoted median and the error at 1 s are the record's, to the digits shown.
    let median = number_after(&a, "wrong state to 2.5 s: L-inf ");
    assert!(
        (median - 100.0 * acc.reference_median).abs() <= 0.051,
        "{median} against {}: {a}",
        acc.reference_median
    );
    let at_1 = r.samples.iter().find(|s| (s.t - 1.0).abs() < 1e-9).unwrap();
    let quoted = number_after(&a, "L-inf error of v_x over v0: ");
    assert!(
        (quoted - 100.0 * at_1.linf_rel).abs() <= 0.051,
        "{quoted} against {}: {a}",
        at_1.linf_rel
    );
    assert!(a.contains(" at 1 s") && !a.contains("at 10 s"), "{a}");
    // "frozen" exactly when that is the verdict.
    assert_eq!(
        a.contains("frozen"),
        r.drift.status == sph_core::diagnostics::DriftStatus::Frozen,
        "{a}"
    );
}

#[test]
fn a_lost_run_reads_lost_at_its_divergence_time_with_the_reason() {
    // dt far above its limits: the run blows up within a few tenths of a second.
    let cfg = RunConfig {
        dt: 5e-3,
        ..RunConfig::default()
    };
    let mut spec = CaseSpec::new("lost", cfg, 1.0);
    spec.sample_interval = cfg.dt;
    let r = run_case(&spec, &Progress::hidden()).unwrap();
    let d = r.drift.divergence.as_ref().expect("diverged");
    let a = run_answer(&r);
    assert!(a.starts_with("lost at "), "{a}");
    let t = number_after(&a, "lost at ");
    assert!((t - d.t).abs() <= 0.005 + 1e-12, "{t} against {}: {a}", d.t);
    let reason = match d.kind.as_ref() {
        "escaped" => "(a particle through the wall)",
        "non-finite" => "(a non-finite state)",
        "density" => "(the density out of its band)",
        "step-collapse" => "(the stable time step collapsing)",
        other => panic!("unexpected divergence kind {other}: {a}"),
    };
    assert!(a.contains(reason), "{a}");
    // Its ending and its verdict are one sentence, not said twice.
    assert_eq!(a.matches("lost at").count(), 1, "{a}");
}

/// The heat maps' colour scale: onsets on a log axis from 0.1 s to the horizon (1 s sits a
/// third of the way to 30 s, not at 3 %), an onset never reached at the top, fractions linear.
#[test]
fn the_heat_scale_spreads_onsets_on_a_log_axis() {
    use sph_experiments::output::plot::HeatScale;
    let onset = HeatScale {
        lo: 0.1,
        hi: 30.0,
        log: true,
    };
    let at_1 = onset.fraction(1.0);
    assert!((at_1 - (10f64.ln() / 300f64.ln())).abs() < 1e-12, "{at_1}");
    assert!((0.39..0.41).contains(&at_1), "{at_1}");
    assert_eq!(onset.fraction(f64::INFINITY), 1.0);
    assert_eq!(onset.fraction(0.01), 0.0);
    for f in [0.0, 0.25, 0.5, 1.0] {
        assert!((onset.fraction(onset.value_at(f)) - f).abs() < 1e-12);
    }
    let fraction = HeatScale {
        lo: 0.0,
        hi: 1.0,
        log: false,
    };
    assert_eq!(fraction.fraction(0.25), 0.25);
    assert_eq!(fraction.value_at(0.5), 0.5);
}

/// The Pareto page's finding, on the committed study: its counts are the rows' own, each
/// layout has its item, and every run on a front is named in its layout's item.
#[test]
fn the_pareto_finding_counts_what_its_rows_hold() {
    use sph_experiments::analysis::finding::pareto_answer;
    use sph_experiments::analysis::pareto::ParetoReport;
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let r: ParetoReport =
        sph_experiments::records::read_json(&root.join("reports/pareto/pareto.json")).unwrap();
    let (head, items) = pareto_answer(&r);
    let reached = r.rows.iter().filter(|x| x.linf_rel_end.is_some()).count();
    assert!(
        head.starts_with(&format!("{reached} of {} runs reach", r.rows.len())),
        "{head}"
    );
    let mut layouts = Vec::new();
    for x in &r.rows {
        if !layouts.contains(&x.layout) {
            layouts.push(x.layout);
        }
    }
    for layout in layouts {
        let intro = match layout.name() {
            "jittered" => "from the jittered lattice: ".to_string(),
            name => format!("from the {name}: "),
        };
        let item = items
            .iter()
            .find(|i| i.starts_with(&intro))
            .unwrap_or_else(|| panic!("no item for the {}: {items:?}", layout.name()));
        let rows: Vec<_> = r.rows.iter().filter(|x| x.layout == layout).collect();
        let lost = rows.iter().filter(|x| x.linf_rel_end.is_none()).count();
        if lost == 0 {
            assert!(item.contains("no run lost"), "{item}");
        } else {
            assert!(
                item.contains(&format!("{lost} of {} lost before", rows.len())),
                "{item}"
            );
        }
        for x in rows.iter().filter(|x| x.non_dominated) {
            let name = format!("{} {} x {} (", x.scheme.name().to_uppercase(), x.nx, x.ny);
            assert!(item.contains(&name), "{name} missing from {item}");
        }
    }
}

/// An atlas's answer: past [`CLAIM_CELLS_ITEMIZED`] cells, Table 1's claim is one item that
/// counts the cells where it held on every member and on some, and says what the whole ones
/// share and how they split axis by axis (an axis tied to another left out); up to that many,
/// one item per cell. Cells that tie as the longest-lived are counted and described the same
/// way, none named as the best. The cells are a committed study's, renamed and given claims by hand so
/// that the counts are known.
#[test]
fn an_atlas_answer_counts_the_cells_where_the_claim_held_in_one_item() {
    use sph_experiments::analysis::finding::{study_answer, CLAIM_CELLS_ITEMIZED};
    use sph_experiments::analysis::summary::Summary;
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../reports/studies/disorder-survival/summary.json");
    let mut v: serde_json::Value =
        serde_json::from_str(&sph_experiments::records::read_text(&path).unwrap()).unwrap();
    let cell = v["cells"][0].clone();
    let with = |name: String, held: u64| {
        let mut c = cell.clone();
        c["cell"] = name.into();
        c["claim"]["held"] = held.into();
        c["claim"]["n"] = 5.into();
        c
    };
    // 8 cells whole (FPM, jitter 0.01 in 5 and 0.1 in 3, the band tied to the jitter, the
    // kernel alternating), 2 partly, 2 not at all.
    let cells: Vec<serde_json::Value> = (0..12)
        .map(|k| {
            let (j, band) = if k < 5 {
                ("0.01", "0.0")
            } else {
                ("0.1", "1.0")
            };
            let kernel = ["cubic", "wendland"][k % 2];
            let rest = format!("wall=repulsive jitter={j} band={band} kernel={kernel}");
            match k {
                0..8 => with(format!("scheme=fpm {rest}"), 5),
                8 | 9 => with(format!("scheme=sph {rest}"), 2),
                _ => with(format!("scheme=kgc {rest}"), 0),
            }
        })
        .collect();
    // Three cells tie as the longest-lived (every member stable, no onset); one is the
    // shortest-lived alone.
    let mut cells = cells;
    for c in &mut cells[..3] {
        c["median_onset"]["estimate"] = serde_json::Value::Null;
        c["fractions"]["steady"]["estimate"] = 1.0.into();
        c["counts"]["steady"] = 5.into();
        c["counts"]["lost"] = 0.into();
    }
    cells[11]["median_onset"]["estimate"] = 0.5.into();
    v["cells"] = cells.clone().into();
    let s: Summary = sph_experiments::records::from_json_text(&v.to_string()).unwrap();
    let (_, items) = study_answer(&s);
    let longest = items
        .iter()
        .find(|i| i.starts_with("longest-lived"))
        .unwrap();
    assert!(
        longest.starts_with("longest-lived: 3 cells alike, each steady 5 of 5 (100 %")
            && longest.ends_with(
                ", all of them scheme fpm, wall repulsive, jitter 0.01, band 0.0; by kernel \
                 cubic / wendland: 2 / 1"
            ),
        "{longest}"
    );
    let shortest = items
        .iter()
        .find(|i| i.starts_with("shortest-lived"))
        .unwrap();
    assert!(
        shortest.starts_with("shortest-lived cell, scheme kgc, wall repulsive, jitter 0.1"),
        "{shortest}"
    );
    let claim: Vec<&String> = items
        .iter()
        .filter(|i| i.contains("the claim held"))
        .collect();
    assert_eq!(claim.len(), 1, "{items:#?}");
    assert_eq!(
        claim[0],
        "the claim held on every member of 8 of the 12 cells (on some members of 2 more), all \
         of them scheme fpm, wall repulsive; by jitter 0.01 / 0.1: 5 / 3; by kernel cubic / \
         wendland: 4 / 4"
    );
    // Up to the limit, each cell its own item, led by its name.
    v["cells"] = cells[..CLAIM_CELLS_ITEMIZED].to_vec().into();
    let s: Summary = sph_experiments::records::from_json_text(&v.to_string()).unwrap();
    let (_, items) = study_answer(&s);
    let named = items
        .iter()
        .filter(|i| {
            i.starts_with("scheme fpm, wall repulsive") && i.contains("the claim held on 5 of 5")
        })
        .count();
    assert_eq!(named, CLAIM_CELLS_ITEMIZED, "{items:#?}");
}
