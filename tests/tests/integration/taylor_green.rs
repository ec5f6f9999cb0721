//! The Taylor-Green vortex: its exact solution against the Navier-Stokes equations, a run's
//! start from that solution, the corrected operators' accelerations against the exact ones,
//! what becomes of FPM on the lattice with and without shifting, the decaying flow's drift
//! criterion, and the refusals of what the scene cannot have.

use sph_core::diagnostics::{assess, banded_error, sample, DriftCriterion, DriftStatus, Watch};
use sph_core::kernel::KernelKind;
use sph_core::physics::eos::Eos;
use sph_core::scene::{taylor_green, Layout, Scene, SceneKind};
use sph_core::terms::Shifting;
use sph_core::{RunConfig, Scheme, System};
use std::f64::consts::PI;

/// The vortex as PySPH's example and the papers it follows run it: the quintic spline at
/// h = dx (support 3 dx), p = c^2 (rho - rho0), the scene's own time step.
fn vortex(scheme: Scheme) -> RunConfig {
    RunConfig {
        scheme,
        kernel: KernelKind::QuinticSpline,
        h_ratio: 1.0,
        eos: Eos::Offset,
        ..RunConfig::default().with_scene(SceneKind::TaylorGreen)
    }
}

#[test]
fn the_vortex_defaults_are_the_fields_standard_ones() {
    let s = Scene::of(SceneKind::TaylorGreen);
    assert_eq!(
        (s.gap, s.width, s.rho0, s.u0, s.nx, s.ny),
        (1.0, 1.0, 1.0, 1.0, 50, 50)
    );
    assert!((s.reynolds() - 100.0).abs() < 1e-12);
    assert!(!s.has_walls() && s.decays() && !s.parallel() && !s.forced());
    // b = -8 pi^2 / Re for L = U = 1.
    let b = taylor_green::decay_rate(s.gap, s.nu);
    assert!((b + 8.0 * PI * PI / 100.0).abs() < 1e-12, "b = {b}");
    assert!((s.amplitude(1.0) - b.exp()).abs() < 1e-15);
    // eq. 17 with V0 = U, L = 1, F = 0 gives the field's c = 10 U.
    let c = vortex(Scheme::Sph).sound_speed();
    assert!((c - 10.0).abs() < 1e-12, "c = {c}");
}

#[test]
fn the_taylor_green_solution_solves_the_navier_stokes_equations() {
    // u_t + u u_x + v u_y = -p_x / rho + nu lap u (and for v), u_x + v_y = 0, by central
    // differences (steps 1e-4 in space and time: truncation near 1e-7 of the terms, which are
    // of order k U^2 = 6); a wrong sign, rate or pressure leaves a residual of order 1.
    let s = Scene {
        nu: 0.02,
        u0: 1.7,
        ..Scene::of(SceneKind::TaylorGreen)
    };
    let (h, dt) = (1e-4, 1e-4);
    let vel = |x: f64, y: f64, t: f64| s.velocity(x, y, t);
    let p = |x: f64, y: f64, t: f64| s.pressure(x, y, t);
    let mut worst: f64 = 0.0;
    for &(x, y, t) in &[
        (0.1, 0.2, 0.0),
        (0.37, 0.81, 0.3),
        (0.9, 0.05, 1.1),
        (0.5, 0.5, 2.0),
    ] {
        let (u, v) = vel(x, y, t);
        let d = |f: &dyn Fn(f64, f64, f64) -> (f64, f64), i: usize| {
            let pick = |w: (f64, f64)| if i == 0 { w.0 } else { w.1 };
            let fx = (pick(f(x + h, y, t)) - pick(f(x - h, y, t))) / (2.0 * h);
            let fy = (pick(f(x, y + h, t)) - pick(f(x, y - h, t))) / (2.0 * h);
            let ft = (pick(f(x, y, t + dt)) - pick(f(x, y, t - dt))) / (2.0 * dt);
            let lap = (pick(f(x + h, y, t))
                + pick(f(x - h, y, t))
                + pick(f(x, y + h, t))
                + pick(f(x, y - h, t))
                - 4.0 * pick(f(x, y, t)))
                / (h * h);
            (fx, fy, ft, lap)
        };
        let px = (p(x + h, y, t) - p(x - h, y, t)) / (2.0 * h);
        let py = (p(x, y + h, t) - p(x, y - h, t)) / (2.0 * h);
        let (ux, uy, ut, lu) = d(&vel, 0);
        let (vx, vy, vt, lv) = d(&vel, 1);
        let rx = ut + u * ux + v * uy + px / s.rho0 - s.nu * lu;
        let ry = vt + u * vx + v * vy + py / s.rho0 - s.nu * lv;
        worst = worst.max(rx.abs()).max(ry.abs()).max((ux + vy).abs());
    }
    assert!(worst < 1e-5, "largest residual {worst:e}");
    // Periodic with the box, and of zero mean pressure.
    let (a, b) = (s.velocity(0.3, 0.7, 0.4), s.velocity(1.3, -0.3, 0.4));
    assert!((a.0 - b.0).abs() < 1e-12 && (a.1 - b.1).abs() < 1e-12);
}

#[test]
fn a_run_starts_from_the_exact_velocity_and_pressure() {
    let cfg = vortex(Scheme::Fpm);
    let sys = System::new(cfg).unwrap();
    let (s, p) = (cfg.scene, &sys.p);
    let c2 = cfg.sound_speed().powi(2);
    assert_eq!(p.n_fluid, 2500);
    assert_eq!(p.len(), 2500, "no wall particles");
    for i in 0..p.n_fluid {
        let (u, v) = s.velocity(p.x[i], p.y[i], 0.0);
        assert_eq!((p.vx[i], p.vy[i]), (u, v), "particle {i}");
        let rho = 1.0 + s.pressure(p.x[i], p.y[i], 0.0) / c2;
        assert_eq!(p.rho[i], rho, "particle {i}");
        assert_eq!(p.mass[i], rho * 4e-4, "particle {i}: the volume stays dx^2");
    }
    let s0 = sample(&sys);
    assert_eq!((s0.linf_rel, s0.rms_rel), (0.0, 0.0));
    assert_eq!(s0.l1_speed, Some(0.0));
    // The largest speed on the lattice: the sites nearest the peaks |v| = U at (0, 1/4), ...
    // sit dx / 2 off them in x, where |v| = cos(k dx / 2).
    assert!((s0.vmax - (PI * 0.02).cos()).abs() < 1e-12, "{}", s0.vmax);
}

/// The exact material acceleration at t = 0: -grad p / rho + nu lap v, with
/// p_x = rho U^2 k sin(2 k x) / 2 and lap v = -2 k^2 v.
fn exact_acceleration(s: &Scene, x: f64, y: f64) -> (f64, f64) {
    let k = 2.0 * PI / s.gap;
    let (u, v) = s.velocity(x, y, 0.0);
    let u2 = s.u0 * s.u0;
    let (px, py) = (
        0.5 * s.rho0 * u2 * k * (2.0 * k * x).sin(),
        0.5 * s.rho0 * u2 * k * (2.0 * k * y).sin(),
    );
    (
        -px / s.rho0 - 2.0 * s.nu * k * k * u,
        -py / s.rho0 - 2.0 * s.nu * k * k * v,
    )
}

fn acceleration_error(scheme: Scheme, n: usize) -> f64 {
    let mut cfg = vortex(scheme);
    (cfg.scene.nx, cfg.scene.ny) = (n, n);
    let mut sys = System::new(cfg).unwrap();
    let s = sys.cfg.scene;
    sys.evaluate();
    let (ax, ay) = sys.acceleration();
    let (mut e2, mut a2) = (0.0, 0.0);
    for i in 0..sys.p.n_fluid {
        let (ex, ey) = exact_acceleration(&s, sys.p.x[i], sys.p.y[i]);
        e2 += (ax[i] - ex).powi(2) + (ay[i] - ey).powi(2);
        a2 += ex * ex + ey * ey;
    }
    (e2 / a2).sqrt()
}

#[test]
fn every_scheme_gives_the_navier_stokes_acceleration_at_the_start_to_second_order() {
    // On the lattice the pressure gradient dominates (k U^2 = 6.3 m/s^2 against the viscous
    // 2 nu k^2 U = 0.79). What is left is the smoothing error of sines of wavelength 25 dx
    // at 50 x 50, second order in dx: measured 1.45 % for SPH and 1.53 % for the corrected
    // schemes, 0.37 % and 0.44 % at 100 x 100 (orders 1.98 and 1.81: the next, fourth-order
    // term of a sine's smoothing still counts at 50 x 50). A wrong sign or factor of the pressure
    // term leaves an error of order 1; a missing viscous term, about 17 %.
    for scheme in Scheme::ALL {
        let (coarse, fine) = (
            acceleration_error(*scheme, 50),
            acceleration_error(*scheme, 100),
        );
        assert!(coarse < 0.02, "{scheme:?} at 50 x 50: {coarse}");
        let order = (coarse / fine).log2();
        assert!(
            (1.75..2.1).contains(&order),
            "{scheme:?}: order {order} ({coarse}, {fine})"
        );
    }
}

/// The run's samples every 0.05 s to `t_end`, stopping at an unhealthy state: (t, vmax,
/// L1 of the speed), and the time it stopped unhealthy, if it did.
fn run(cfg: RunConfig, t_end: f64) -> (Vec<(f64, f64, f64)>, Option<f64>) {
    let mut sys = System::new(cfg).unwrap();
    let every = (0.05 / cfg.dt).round() as u64;
    let steps = (t_end / cfg.dt).round() as u64;
    let mut out = Vec::new();
    for k in 0..=steps {
        if k % every == 0 {
            let s = sample(&sys);
            out.push((s.t, s.vmax, s.l1_speed.unwrap()));
        }
        if k < steps {
            sys.advance();
            if sys.health != sph_core::health::Health::Ok {
                return (out, Some(sys.time()));
            }
        }
    }
    (out, None)
}

/// Least-squares slope of ln vmax against t.
fn fitted_decay(samples: &[(f64, f64, f64)]) -> f64 {
    let n = samples.len() as f64;
    let tm = samples.iter().map(|s| s.0).sum::<f64>() / n;
    let lm = samples.iter().map(|s| s.1.ln()).sum::<f64>() / n;
    let num: f64 = samples.iter().map(|s| (s.0 - tm) * (s.1.ln() - lm)).sum();
    let den: f64 = samples.iter().map(|s| (s.0 - tm).powi(2)).sum();
    num / den
}

#[test]
fn fpm_on_the_lattice_is_accurate_until_the_stretching_at_the_stagnation_points_ends_it() {
    // Lagrangian particles near the hyperbolic points (0.25, 0.25), ... are stretched by
    // e^{k U t} along the outflow: by t = 0.17 s the spacing there is 2.9 dx, close to the
    // support 3 dx, and FPM's moment matrix loses the rank it needs. Until then FPM follows the
    // exact vortex within 1 %.
    let (samples, lost) = run(vortex(Scheme::Fpm), 0.3);
    let lost = lost.expect("FPM without shifting is lost before 0.3 s");
    assert!((0.12..0.25).contains(&lost), "lost at {lost} s");
    let early: Vec<_> = samples.iter().filter(|s| s.0 <= 0.1 + 1e-9).collect();
    assert!(
        early.len() == 3 && early.iter().all(|s| s.2 < 0.01),
        "{early:?}"
    );
}

#[test]
fn fpm_with_shifting_decays_at_the_viscous_rate() {
    // Shifting (Xu et al. 2009) keeps the particles spread against the stretching; FPM then
    // keeps the vortex: measured, its fitted decay rate over 0-1 s is within 1.5 % of
    // -8 pi^2 / Re and the speed's L1 error at 1 s is 1.2 %.
    let cfg = RunConfig {
        shifting: Shifting {
            c: 0.1,
            ..Default::default()
        },
        ..vortex(Scheme::Fpm)
    };
    let (samples, lost) = run(cfg, 1.0);
    assert!(lost.is_none(), "lost at {lost:?}");
    let b = taylor_green::decay_rate(1.0, 0.01);
    let fit = fitted_decay(&samples);
    assert!((fit / b - 1.0).abs() < 0.03, "fitted {fit} against {b}");
    let l1 = samples.last().unwrap().2;
    assert!(l1 < 0.02, "L1 at 1 s: {l1}");
}

#[test]
fn the_vortex_watches_its_relative_rms_error() {
    let mut sys = System::new(vortex(Scheme::Fpm)).unwrap();
    for _ in 0..200 {
        sys.advance();
    }
    let s = sample(&sys);
    // The vortex is not a parallel flow: it has no banded error, and its errors are over the
    // current amplitude.
    assert!(banded_error(&sys).is_none());
    assert!(s.rms_rel > 0.0 && s.rms_rel < 0.01, "{}", s.rms_rel);
}

/// A decaying history: samples every 0.05 s of the relative error e(t), watched as itself.
fn decaying(t_end: f64, e: impl Fn(f64) -> f64) -> Vec<Watch> {
    (0..=(t_end * 20.0).round() as usize)
        .map(|k| k as f64 / 20.0)
        .map(|t| Watch {
            rms_rel: Some(e(t)),
            vy_rms_rel: Some(0.5 * e(t)),
            vmax_rel: Some(1.0),
            ..Watch::linf(t, 2.0 * e(t))
        })
        .collect()
}

#[test]
fn the_decaying_criterion_tells_a_steady_relative_error_from_a_growing_one() {
    let c = DriftCriterion::for_scene(SceneKind::TaylorGreen);
    assert!(c.decaying && c.validate().is_ok());
    assert_eq!(
        (
            c.developed_s,
            c.reference_from_s,
            c.reference_to_s,
            c.departure_tol,
            c.persist_s
        ),
        (0.2, 0.2, 0.5, 0.02, 0.3)
    );
    assert_eq!(
        DriftCriterion::for_scene(SceneKind::Poiseuille),
        DriftCriterion::default()
    );
    assert_eq!(
        DriftCriterion::for_scene(SceneKind::Kolmogorov),
        DriftCriterion::default()
    );
    assert!(c.describe().contains("current amplitude"));
    // A relative error that stays at 1.5 % (with a wobble of 0.3 %) however far the amplitude
    // decays: steady and accurate.
    let steady = assess(
        &decaying(5.0, |t| 0.015 + 0.003 * (7.0 * t).sin()),
        &c,
        None,
    );
    assert_eq!(
        steady.verdict.status,
        DriftStatus::Steady,
        "{}",
        steady.verdict.summary
    );
    // The same, then growing as 0.015 e^{2 (t - 1)} from t = 1 s: its L-inf error (twice it)
    // passes its settled 3 % by the tolerance, 2 %, at t = 1 + ln(5/3) / 2 = 1.26 s.
    let grow = |t: f64| {
        0.015
            * if t > 1.0 {
                (2.0 * (t - 1.0)).exp()
            } else {
                1.0
            }
    };
    let v = assess(&decaying(3.0, grow), &c, None).verdict;
    assert_eq!(v.status, DriftStatus::Drifting, "{}", v.summary);
    let onset = v.onset_s.unwrap();
    assert!((onset - 1.26).abs() < 0.051, "onset {onset}");
    // Above 5 % of the current amplitude in the reference window: a wrong state.
    let wrong = assess(&decaying(2.0, |_| 0.04), &c, None).verdict;
    assert_eq!(wrong.status, DriftStatus::WrongState, "{}", wrong.summary);
}

#[test]
fn the_vortex_refuses_what_it_cannot_have() {
    let tg = vortex(Scheme::Sph);
    let bad = |cfg: RunConfig, field: &str, allowed: &str| {
        let e = cfg.validate().unwrap_err();
        assert_eq!(e.field, field, "{e}");
        assert!(e.allowed.contains(allowed), "{e}");
    };
    let mut c = tg;
    c.scene.u0 = 0.0;
    bad(c, "scene.u0", "(0, 1e3]");
    let mut c = tg;
    c.scene.width = 2.0;
    c.scene.nx = 100;
    bad(c, "scene.width", "square box");
    let mut c = tg;
    c.scene.body_force = 1.0;
    bad(c, "scene.body_force", "unforced");
    let mut c = RunConfig::default();
    c.scene.u0 = 1.0;
    bad(c, "scene.u0", "from rest");
    bad(
        RunConfig {
            layout: Layout::mesh(1),
            ..tg
        },
        "layout",
        "lattice or jittered",
    );
    // The channel's files name none of the vortex's fields.
    let paper = serde_json::to_value(RunConfig::default()).unwrap();
    assert!(paper["scene"].get("u0").is_none(), "{}", paper["scene"]);
    let s = serde_json::to_value(sample(&System::new(RunConfig::default()).unwrap())).unwrap();
    assert!(s.get("l1_speed").is_none());
    let d = serde_json::to_value(DriftCriterion::default()).unwrap();
    assert!(d.get("decaying").is_none());
    let back: RunConfig = serde_json::from_value(serde_json::to_value(tg).unwrap()).unwrap();
    assert_eq!(back, tg);
}

#[test]
fn sphx_run_writes_the_vortexs_record_figures_and_page() {
    use crate::cli::{assert_no_output, read_json, s, sphx};
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tg");
    // The scene shorthand brings its own step and skin; FPM with shifting to 0.1 s.
    let code = sphx(&[
        "run",
        "--scene",
        "taylor-green",
        "--scheme",
        "fpm",
        "--kernel",
        "quintic-spline",
        "--h-ratio",
        "1",
        "--eos",
        "offset",
        "--shifting",
        "0.1",
        "--t-end",
        "0.1",
        "--quiet",
        "--out",
        s(&out),
    ]);
    assert_eq!(code, std::process::ExitCode::SUCCESS);
    let r = read_json(&out.join("run.json"));
    assert_eq!(r["case"]["config"]["scene"]["kind"], "taylor-green");
    assert_eq!(r["case"]["config"]["dt"], 2e-4);
    assert_eq!(r["case"]["config"]["skin_ratio"], 0.2);
    assert_eq!(r["drift"]["criterion"]["decaying"], true);
    let l1 = r["samples"]["l1_speed"].as_array().unwrap();
    assert_eq!(l1.len(), 6, "samples every 0.02 s to 0.1 s");
    let last = l1.last().unwrap().as_f64().unwrap();
    assert!(last > 0.0 && last < 0.01, "L1 at 0.1 s: {last}");
    let page = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(page.contains("Found:") && page.contains("against the exact 0.7896 1/s"));
    for f in ["decay.svg", "error.svg"] {
        assert!(out.join(f).exists(), "{f}");
    }
    // A wall on the doubly periodic box is refused before anything is written.
    let bad = dir.path().join("bad");
    let code = sphx(&[
        "run",
        "--scene",
        "taylor-green",
        "--wall",
        "morris",
        "--out",
        s(&bad),
    ]);
    assert_eq!(code, std::process::ExitCode::from(2));
    assert_no_output(&bad, "a wall on the vortex");
}

#[test]
fn a_vortex_study_tabulates_each_cells_decay_rate_and_l1_error() {
    use crate::cli::{read_json, s, sphx};
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("tg.toml");
    // FPM at 24 x 24 to 0.6 s, alone and with shifting: two cells, one member each.
    std::fs::write(
        &file,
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
    )
    .unwrap();
    let out = dir.path().join("out");
    let code = sphx(&["study", s(&file), "--out", s(&out), "--quiet"]);
    assert_eq!(code, std::process::ExitCode::SUCCESS);
    let sum = read_json(&out.join("summary.json"));
    let cells = sum["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 2);
    let exact = -8.0 * PI * PI / 100.0;
    let shifted = &cells[1];
    assert_eq!(shifted["cell"], "shifting=0.1");
    let v = &shifted["vortex"];
    assert_eq!(
        (v["n"].as_u64(), v["finished"].as_u64()),
        (Some(1), Some(1))
    );
    assert!(
        (v["exact_decay"].as_f64().unwrap() / exact - 1.0).abs() < 1e-6,
        "{v}"
    );
    // The fit spans the whole run, and at 24 x 24 the rate is within 10 % of the exact one
    // (-7.0 % here; 50 x 50 gives -1.8 %): a wrong sign or a fit of vmax instead of its log
    // would miss it.
    assert_eq!(v["fit_span_s"], serde_json::json!([0.0, 0.6]));
    let err = v["decay_error"]["median"].as_f64().unwrap();
    assert!(err.abs() < 0.1, "decay error {err}");
    assert_eq!(v["decay_error"]["min"], v["decay_error"]["median"]);
    // The L1 error at the horizon is the member's last sample's, and the member row keeps it.
    let l1 = v["l1"].as_array().unwrap();
    assert_eq!(l1.len(), 1, "no 2 s point within a 0.6 s horizon: {l1:?}");
    assert_eq!(l1[0][0], 0.6);
    let end = l1[0][2].as_f64().unwrap();
    assert!(end > 0.0 && end < 0.05, "L1 at 0.6 s: {end}");
    let row = &shifted["member_rows"][0];
    let at = row["at"].as_array().unwrap();
    assert_eq!(at.last().unwrap()["t"], 0.6);
    assert_eq!(at.last().unwrap()["l1_speed"].as_f64(), Some(end));
    let fitted = row["vortex"]["fitted_decay"].as_f64().unwrap();
    assert!(
        (fitted / (exact * (1.0 + err)) - 1.0).abs() < 1e-5,
        "{fitted}"
    );
    // FPM alone is lost at the stagnation points within 0.6 s: it counts as lost, with no
    // decay rate fitted through its last, blown-up samples.
    let alone = &cells[0]["vortex"];
    assert_eq!(alone["lost"], 1, "{alone}");
    assert!(alone["decay_error"].is_null() && alone["n"] == 0, "{alone}");
    let lost_at = alone["first_lost_s"].as_f64().unwrap();
    assert!(lost_at > 0.1 && lost_at < 0.3, "lost at {lost_at}");
    // The page says it: the table and the most accurate cell in the finding.
    let page = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(
        page.contains("The vortex: decay rate and L1 error"),
        "no vortex table"
    );
    assert!(page.contains("most accurate cell, shifting 0.1"), "finding");
    assert!(page.contains("lost before 0.6 s: 1 of 2 cells"), "finding");
    assert!(
        !page.contains("Nearest the paper"),
        "the vortex is not the paper's Fig. 3"
    );
    // A channel study's summary has none of it.
    let quick = read_json(&crate::study::quick_study().join("summary.json"));
    let c = &quick["cells"][0];
    assert!(c.get("vortex").is_none());
    assert!(c["member_rows"][0].get("vortex").is_none());
    assert!(c["member_rows"][0]["at"][0].get("l1_speed").is_none());
}
