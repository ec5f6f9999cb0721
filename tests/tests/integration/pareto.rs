//! Speed against error: the least-squares order fit, the non-dominated front, and FPM's
//! convergence order on the lattice from short runs.

use sph_core::scene::LayoutKind;
use sph_core::Scheme;
use sph_experiments::analysis::pareto::{
    case_config, fit_order, mark_front, row, ParetoOptions, RESOLUTIONS,
};
use sph_experiments::run::Progress;
use sph_experiments::run::{run_case, CaseSpec};

#[test]
fn the_order_fit_recovers_a_power_law_and_its_scatter() {
    // e = 3 dx^2 exactly: order 2, r^2 = 1.
    let pts: Vec<(f64, f64)> = [1e-5, 2e-5, 4e-5, 8e-5]
        .iter()
        .map(|&x| (x, 3.0 * x * x))
        .collect();
    let (p, b, r2) = fit_order(&pts).unwrap();
    assert!((p - 2.0).abs() < 1e-12, "order {p}");
    assert!((b - 3f64.ln()).abs() < 1e-9, "intercept {b}");
    assert!((r2 - 1.0).abs() < 1e-12);
    // Scatter of a factor 1.5 either way about slope 1: the order stays near 1, r^2 drops.
    let noisy: Vec<(f64, f64)> = [(1.0, 1.5), (2.0, 2.0 / 1.5), (4.0, 6.0), (8.0, 8.0 / 1.5)]
        .into_iter()
        .collect();
    let (p, _, r2) = fit_order(&noisy).unwrap();
    assert!((p - 1.0).abs() < 0.3 && r2 < 0.99, "order {p}, r2 {r2}");
    // Non-positive or non-finite points are left out; one point is not a fit.
    assert!(fit_order(&[(1.0, 1.0), (2.0, 0.0), (f64::NAN, 3.0)]).is_none());
}

#[test]
fn the_front_keeps_the_runs_nothing_beats_in_both_cost_and_error() {
    let base = {
        let cfg = case_config(Scheme::Sph, LayoutKind::Lattice, (10, 20));
        let mut spec = CaseSpec::new("tiny", cfg, 5.0 * cfg.dt);
        spec.sample_interval = cfg.dt;
        run_case(&spec, &Progress::new(true)).unwrap()
    };
    let template = row(LayoutKind::Lattice, &base, 0.0);
    let mk = |layout, cost: f64, err: Option<f64>| {
        let mut r = template.clone();
        r.layout = layout;
        r.wall_s_per_sim_s = cost;
        r.linf_rel_end = err;
        r
    };
    let mut rows = vec![
        mk(LayoutKind::Lattice, 1.0, Some(0.10)), // front: cheapest
        mk(LayoutKind::Lattice, 2.0, Some(0.01)), // front: more accurate
        mk(LayoutKind::Lattice, 3.0, Some(0.05)), // dominated by the second
        mk(LayoutKind::Lattice, 2.0, Some(0.01)), // a tie is not dominated
        mk(LayoutKind::Lattice, 0.5, None),       // no error: never on the front
        mk(LayoutKind::Mesh, 3.0, Some(0.05)),    // another layout: judged alone
    ];
    mark_front(&mut rows);
    let front: Vec<bool> = rows.iter().map(|r| r.non_dominated).collect();
    assert_eq!(front, [true, true, false, true, false, true]);

    // A run that ended before its horizon (here: the same samples, a horizon twice as far) has
    // no error at the horizon, so it can neither be on the front nor look cheap and accurate.
    assert!(template.linf_rel_end.is_some() && template.vmax_rel_end.is_some());
    let mut short = base.clone();
    short.case.t_end *= 2.0;
    let lost = row(LayoutKind::Lattice, &short, 0.0);
    assert_eq!(lost.linf_rel_end, None);
    assert_eq!(lost.rms_rel_end, None);
    assert_eq!(lost.vmax_rel_end, None);
    assert_eq!(lost.t_reached, base.samples.last().unwrap().t);
    let mut rows = vec![lost, mk(LayoutKind::Lattice, 1e9, Some(1e9))];
    rows[0].wall_s_per_sim_s = 1e-9;
    mark_front(&mut rows);
    assert!(!rows[0].non_dominated && rows[1].non_dominated);
}

/// At 10 x 20 dt (3.4e-4 s) does not divide the 0.1 s sampling: the samples fall every 294
/// steps, so the one for 1 s is at step 2940 (1.0005 s), not at 1 s's own step 2938. The row
/// finds it, and the horizon's sample.
#[test]
fn a_row_has_its_error_at_1_s_when_dt_does_not_divide_it() {
    let cfg = case_config(Scheme::Fpm, LayoutKind::Lattice, (10, 20));
    let mut spec = CaseSpec::new("fpm-10x20", cfg, 1.2);
    spec.sample_interval = 0.1;
    let r = run_case(&spec, &Progress::new(true)).unwrap();
    assert!((1.0 / cfg.dt).fract() > 1e-3, "dt {} divides 1 s", cfg.dt);
    let at = r.sample_at(1.0).expect("a sample for 1 s");
    assert!((at.t - 1.0).abs() < 0.5 * 0.1, "sample at {}", at.t);
    let x = row(LayoutKind::Lattice, &r, 0.0);
    assert_eq!(x.linf_rel_1s, Some(at.linf_rel));
    assert_eq!(x.linf_rel_end, Some(r.samples.last().unwrap().linf_rel));
    assert!(x.linf_rel_1s.unwrap() < 0.02, "{x:?}");
}

#[test]
fn bad_pareto_options_name_the_field() {
    let ok = ParetoOptions {
        out: "unused".into(),
        t_end: 1.0,
        fine_t_end: 0.1,
        no_budget: true,
        jobs: 2,
    };
    assert!(ok.validate().is_ok());
    for (opts, field) in [
        (
            ParetoOptions {
                t_end: f64::NAN,
                ..ok.clone()
            },
            "t-end",
        ),
        (
            ParetoOptions {
                fine_t_end: 2.0,
                ..ok.clone()
            },
            "fine-t-end",
        ),
        (
            ParetoOptions {
                jobs: 0,
                ..ok.clone()
            },
            "jobs",
        ),
    ] {
        assert_eq!(opts.validate().unwrap_err().field, field);
    }
}

/// FPM on the lattice converges at second order in dx with dt / dx^2 fixed: the RMS error of
/// v_x at 0.01 s (the start of the transient, against the analytic series) at 10 x 20, 20 x 40
/// and 40 x 80 fits an order in [1.8, 2.8] (2.3 measured). A first-order scheme (order near 1,
/// as conventional SPH shows here) or an error floor (order near 0) falls outside.
#[test]
fn fpm_converges_at_second_order_on_the_lattice() {
    let t_end = 0.01;
    let pts: Vec<(f64, f64)> = RESOLUTIONS
        .iter()
        .map(|&res| {
            let cfg = case_config(Scheme::Fpm, LayoutKind::Lattice, res);
            let mut spec = CaseSpec::new("fpm-convergence", cfg, t_end);
            spec.sample_interval = t_end;
            let r = run_case(&spec, &Progress::new(true)).unwrap();
            let last = r.samples.last().unwrap();
            assert!((last.t - t_end).abs() <= cfg.dt, "ended at {}", last.t);
            (cfg.scene.dx(), last.rms_rel)
        })
        .collect();
    let (order, _, r2) = fit_order(&pts).unwrap();
    assert!(
        (1.8..=2.8).contains(&order) && r2 > 0.98,
        "FPM order {order:.3} (r2 {r2:.4}) from {pts:?}"
    );
}

/// The error budget's named setup: FPM on the lattice with the Wendland C4 kernel at h = 1.0 dx
/// keeps v_max within 0.02 % of v0 at 1 s and its L-inf error below 0.1 %, where the paper's
/// setup (cubic spline, 1.1 dx) has +0.073 % and 0.28 %.
#[test]
fn the_budget_variant_beats_the_paper_setup_of_fpm_on_the_lattice() {
    use sph_experiments::setup::Run;
    use sph_experiments::setup::Variant;
    let run = |cfg| {
        let mut spec = CaseSpec::new("fpm-budget", cfg, 1.0);
        spec.sample_interval = 0.5;
        let r = run_case(&spec, &Progress::new(true)).unwrap();
        let s = *r.samples.last().unwrap();
        ((s.vmax - r.case.v0) / r.case.v0, s.linf_rel)
    };
    let paper = run(Run::FpmLattice.config());
    let variant = run(Variant::WendlandC4H1
        .config(Run::FpmLattice.config())
        .unwrap());
    assert!(paper.0 > 5e-4 && paper.1 > 2.5e-3, "paper setup {paper:?}");
    assert!(
        variant.0.abs() < 2e-4 && variant.1 < 1e-3,
        "variant {variant:?} against {paper:?}"
    );
}

/// `pareto --from` draws the page and figures again from a finished study's record, running
/// nothing: the committed 30 s study, with its own provenance kept and its finding first.
#[test]
fn pareto_from_a_record_redraws_the_page_and_keeps_its_provenance() {
    use crate::cli::{s, sphx};
    use std::process::ExitCode;
    let committed =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../reports/pareto/pareto.json");
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("drawn");
    let start = std::time::Instant::now();
    assert_eq!(
        sphx(&["pareto", "--from", s(&committed), "--out", s(&out)]),
        ExitCode::SUCCESS
    );
    // Nothing ran: the 30 s study takes most of an hour.
    assert!(
        start.elapsed().as_secs_f64() < 30.0,
        "{:?}",
        start.elapsed()
    );
    let read = |p: &std::path::Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
    };
    let (a, b) = (read(&committed), read(&out.join("pareto.json")));
    assert_eq!(a["git_commit"], b["git_commit"]);
    assert_eq!(a["rows"], b["rows"]);
    for f in ["pareto.svg", "convergence.svg"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let page = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(page.contains("<section class=\"finding\">"), "no finding");
    // A run option beside --from is refused.
    assert_eq!(
        sphx(&[
            "pareto",
            "--from",
            s(&committed),
            "--t-end",
            "2",
            "--out",
            s(&out)
        ]),
        ExitCode::from(2)
    );
}
