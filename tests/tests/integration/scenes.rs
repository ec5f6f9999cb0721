//! The wall-free scene (Kolmogorov flow): its analytic solution against its PDE, the doubly
//! periodic domain (images, wrapping, the y seam of the neighbour search), the refusals of what
//! it cannot have, a state at rest that stays at rest only if the y seam is closed, and short
//! runs of SPH and FPM against the analytic transient.

use sph_core::diagnostics::sample;
use sph_core::domain::Domain;
use sph_core::neighbours::brute_force;
use sph_core::scene::{fluid_layout, kolmogorov, Layout, Scene, SceneKind};
use sph_core::wall::WallKind;
use sph_core::{RunConfig, Scheme, System};
use std::f64::consts::PI;

fn kolmogorov_cfg() -> RunConfig {
    RunConfig {
        scene: Scene::of(SceneKind::Kolmogorov),
        ..RunConfig::default()
    }
}

#[test]
fn kolmogorov_defaults_keep_the_papers_box_and_peak_speed() {
    let (k, paper) = (Scene::of(SceneKind::Kolmogorov), Scene::default());
    assert_eq!(
        (k.gap, k.width, k.nx, k.ny, k.rho0, k.nu),
        (
            paper.gap,
            paper.width,
            paper.nx,
            paper.ny,
            paper.rho0,
            paper.nu
        )
    );
    assert!(!k.has_walls() && paper.has_walls());
    // v0 = F L^2 / (4 pi^2 nu) = 2.5e-5 m/s, the paper's centreline speed; F = 9.8696e-4.
    assert!((k.v0() - 2.5e-5).abs() < 1e-15, "v0 = {}", k.v0());
    let f = 4.0 * PI * PI * 1e-6 * 2.5e-5 / 1e-6;
    assert!((k.body_force - f).abs() < 1e-15, "F = {}", k.body_force);
    assert!((k.body_force - 9.8696e-4).abs() < 1e-8);
}

#[test]
fn the_kolmogorov_transient_solves_its_momentum_equation() {
    // du/dt = nu d2u/dy2 + F sin(k y), u(y, 0) = 0: central differences (steps 1e-3 L and
    // 1e-4 t) leave truncation and rounding near 1e-6 F; a wrong rate, amplitude, sign or
    // wavenumber leaves a residual of order F.
    for s in [
        Scene::of(SceneKind::Kolmogorov),
        Scene {
            gap: 2.0,
            nu: 0.5,
            body_force: 3.0,
            ..Scene::of(SceneKind::Kolmogorov)
        },
    ] {
        let (l, nu, f) = (s.gap, s.nu, s.body_force);
        let tau = 1.0 / (nu * (2.0 * PI / l).powi(2));
        let mut worst: f64 = 0.0;
        for t in [0.05 * tau, 0.3 * tau, tau, 3.0 * tau] {
            let (dy, dt) = (1e-3 * l, 1e-4 * t);
            for j in 0..40 {
                let y = l * (j as f64 + 0.25) / 40.0;
                let d2 = (s.vx(y + dy, t) - 2.0 * s.vx(y, t) + s.vx(y - dy, t)) / (dy * dy);
                let dvdt = (s.vx(y, t + dt) - s.vx(y, t - dt)) / (2.0 * dt);
                worst = worst.max((dvdt - nu * d2 - s.force_at(y)).abs() / f);
            }
        }
        assert!(worst < 1e-4, "L = {l}: momentum residual {worst:e} F");
        // From rest, periodic in y, and the steady peak v0 at y = L / 4.
        for j in 0..=20 {
            let y = l * j as f64 / 20.0;
            assert!(s.vx(y, 0.0).abs() < 1e-15 * s.v0(), "u({y}, 0)");
            assert!((s.vx(y, 0.7 * tau) - s.vx(y + l, 0.7 * tau)).abs() < 1e-12 * s.v0());
        }
        let steady = s.vx(0.25 * l, 60.0 * tau);
        assert!(
            (steady - s.v0()).abs() < 1e-12 * s.v0(),
            "{steady} vs {}",
            s.v0()
        );
        assert_eq!(
            kolmogorov::analytic_vx(0.1 * l, tau, l, nu, f),
            s.vx(0.1 * l, tau)
        );
    }
}

#[test]
fn the_doubly_periodic_domain_images_and_wraps_in_y() {
    let d = Domain::of(&Scene::of(SceneKind::Kolmogorov));
    let c = Domain::of(&Scene::default());
    assert!(d.periodic_y && !c.periodic_y);
    let l = d.gap;
    assert_eq!(d.wrap_dy(0.9 * l), 0.9 * l - l);
    assert_eq!(d.wrap_dy(-0.9 * l), -0.9 * l + l);
    assert_eq!(d.wrap_dy(0.3 * l), 0.3 * l);
    assert_eq!(d.wrap_y(l + 0.1 * l), (l + 0.1 * l) - l);
    assert_eq!(d.wrap_y(-0.1 * l), -0.1 * l + l);
    // Between walls y is left alone: the channel's bits are those it always had.
    assert_eq!(c.wrap_dy(0.9 * l), 0.9 * l);
    assert_eq!(c.wrap_y(-0.1 * l), -0.1 * l);
}

#[test]
fn a_wall_free_scene_has_no_wall_particles_and_its_jitter_wraps() {
    for layout in [
        Layout::Lattice,
        Layout::Jittered {
            amplitude: 0.5,
            seed: 3,
        },
    ] {
        let cfg = RunConfig {
            layout,
            ..kolmogorov_cfg()
        };
        let sys = System::new(cfg).unwrap();
        assert_eq!(sys.p.len(), sys.p.n_fluid, "{layout:?}: wall particles");
        assert_eq!(sys.p.n_fluid, 800);
        assert_eq!(sys.n_rows(), 800);
        assert_eq!(sys.repulsion_r0(), None);
        assert!(sys.term_names().is_empty(), "{:?}", sys.term_names());
        assert!(sys.p.y.iter().all(|&y| (0.0..cfg.scene.gap).contains(&y)));
    }
    // The half-dx jitter wraps across y = 0 instead of being clamped a quarter dx inside.
    let scene = Scene::of(SceneKind::Kolmogorov);
    let sites = fluid_layout(
        &scene,
        Layout::Jittered {
            amplitude: 0.5,
            seed: 3,
        },
        1.1 * scene.dx(),
    )
    .unwrap();
    let q = 0.25 * scene.dx();
    let outside = sites
        .iter()
        .filter(|s| s.y < q || s.y > scene.gap - q)
        .count();
    assert!(outside > 5, "{outside} sites within dx/4 of the y seam");
}

#[test]
fn what_a_wall_free_scene_cannot_have_is_refused() {
    let mesh = RunConfig {
        layout: Layout::mesh(0),
        ..kolmogorov_cfg()
    };
    let e = System::new(mesh).err().expect("a mesh without a boundary");
    assert_eq!(e.field, "layout");
    assert!(e.allowed.contains("lattice or jittered"), "{e}");
    for kind in [WallKind::Morris, WallKind::Adami] {
        let mut cfg = kolmogorov_cfg();
        cfg.wall = cfg.wall.with_kind(kind);
        let e = System::new(cfg)
            .err()
            .expect("walls in a doubly periodic box");
        assert_eq!(e.field, "wall");
        assert!(e.allowed.contains("no walls"), "{e}");
    }
    let mut cfg = kolmogorov_cfg();
    cfg.wall.x_offset = 0.5;
    assert_eq!(System::new(cfg).err().map(|e| e.field), Some("wall"));
}

#[test]
fn the_y_seam_of_the_neighbour_search_matches_the_oracle() {
    for (amp, seed, h_ratio, ny) in [
        (0.3, 1, 1.1, 40),
        (0.5, 2, 1.1, 40),
        (0.3, 3, 3.0, 40),
        (0.3, 4, 1.1, 5),
        (0.3, 5, 1.1, 4),
    ] {
        let mut cfg = RunConfig {
            layout: Layout::Jittered {
                amplitude: amp,
                seed,
            },
            h_ratio,
            ..kolmogorov_cfg()
        };
        if ny != 40 {
            // A period of few cells in y (and a square lattice: width follows).
            cfg.scene.ny = ny;
            cfg.scene.gap = ny as f64 * 2.5e-5;
            cfg.scene.nx = 4;
            cfg.scene.width = 4.0 * 2.5e-5;
        }
        let what = format!("jitter {amp} seed {seed}, h = {h_ratio} dx, ny = {ny}");
        let sys = System::new(cfg).unwrap();
        let oracle = brute_force(
            &sys.p,
            &sys.domain,
            sys.n_rows(),
            sys.kappa(),
            sys.nl.skin(),
        );
        for i in 0..sys.n_rows() {
            assert_eq!(
                sys.nl.neighbours(i),
                oracle.neighbours(i),
                "{what}: row {i}"
            );
        }
        let seam = (0..sys.n_rows())
            .flat_map(|i| sys.nl.neighbours(i).iter().map(move |&j| (i, j as usize)))
            .filter(|&(i, j)| (sys.p.y[i] - sys.p.y[j]).abs() > 0.5 * sys.domain.gap)
            .count();
        assert!(seam > 0, "{what}: no pair straddles the y seam");
        // Every particle of the lattice-like box sees a full ring: none is an edge particle.
        let fewest = (0..sys.n_rows())
            .map(|i| sys.nl.neighbours(i).len())
            .min()
            .unwrap();
        assert!(fewest >= 8, "{what}: a row has only {fewest} neighbours");
    }
}

#[test]
fn a_box_at_rest_stays_at_rest_only_through_the_y_seam() {
    // The lattice at rest with no force: every pressure is the same, so every scheme's
    // acceleration vanishes where each particle sees a full neighbourhood. A particle next to
    // a y seam that was not closed would see a one-sided kernel: eq. 14's terms are
    // m 2 p / rho^2 |grad W| ~ 3 m/s^2 here (p = c^2 rho = 0.1 Pa, eq. 15), and a row missing
    // its neighbours on one side keeps a sum of that order; the corrected schemes' one-sided
    // gradient of a constant is as large.
    for scheme in Scheme::ALL.iter().copied() {
        let mut cfg = RunConfig {
            scheme,
            ..kolmogorov_cfg()
        };
        cfg.scene.body_force = 0.0;
        cfg.sound_speed = Some(1e-2);
        let mut sys = System::new(cfg).unwrap();
        for rho in sys.p.rho.iter_mut() {
            *rho = 1.001e3; // the same pressure everywhere
        }
        let (ax, ay, drho) = sys.evaluate_rates();
        let worst = ax.iter().chain(&ay).fold(0.0_f64, |m, a| m.max(a.abs()));
        // Rounding of ~12 terms of ~3 m/s^2 that cancel: ~1e-14 m/s^2 (measured up to
        // 2.5e-14), twelve orders below an open seam.
        assert!(worst < 1e-12, "{scheme}: |a| up to {worst:e} m/s^2");
        assert!(drho.iter().all(|&d| d == 0.0), "{scheme}: density rate");
    }
}

#[test]
fn the_viscous_operators_take_the_forced_modes_laplacian_across_the_y_seam() {
    // u = U sin(k y) on the lattice, at rest otherwise and unforced: eq. 14's nested SPH
    // gradients and FPM's corrected ones give a_x = nu u'' = -nu k^2 u up to their smoothing
    // error, (k h)^2 / 10 or so with k h = 0.17 (measured: SPH 0.984, FPM 0.991 of it, and
    // du/dy 0.992 and 0.996 of U k cos(k y)). A row that lost its neighbours across the seam
    // would be off by O(1) there.
    for scheme in [Scheme::Sph, Scheme::Fpm] {
        let mut cfg = RunConfig {
            scheme,
            ..kolmogorov_cfg()
        };
        cfg.scene.body_force = 0.0;
        let mut sys = System::new(cfg).unwrap();
        let (k, u, nu) = (2.0 * PI / cfg.scene.gap, 1e-5, cfg.scene.nu);
        for i in 0..sys.p.n_fluid {
            sys.p.vx[i] = u * (k * sys.p.y[i]).sin();
        }
        let (ax, _, _) = sys.evaluate_rates();
        let g = sys.velocity_gradients();
        for i in 0..sys.p.n_fluid {
            let y = sys.p.y[i];
            let lap = -nu * k * k * u * (k * y).sin();
            let grad = u * k * (k * y).cos();
            // The residual against the smoothed operator, over the mode's peak.
            let (ra, rg) = (
                (ax[i] - 0.98 * lap).abs() / (nu * k * k * u),
                (g[i].dvx_dy - 0.99 * grad).abs() / (u * k),
            );
            assert!(
                ra < 0.02,
                "{scheme}: a_x at y = {y:e}: {} of nu k^2 U",
                ax[i] / (nu * k * k * u)
            );
            assert!(
                rg < 0.01,
                "{scheme}: du/dy at y = {y:e}: {} of U k",
                g[i].dvx_dy / (u * k)
            );
        }
    }
}

/// Run `cfg` to `t_end`; the L-inf error of v_x over v0 at the end.
fn linf_at(cfg: RunConfig, t_end: f64) -> f64 {
    let mut sys = System::new(cfg).unwrap();
    let steps = (t_end / cfg.dt).round() as u64;
    for _ in 0..steps {
        sys.advance();
    }
    assert_eq!(sys.health, sph_core::system::Health::Ok, "{:?}", cfg.scheme);
    sample(&sys).linf_rel
}

/// The Kolmogorov case at `nx` x `ny`, dt at 0.9 of its limits.
fn refined(scheme: Scheme, nx: usize, ny: usize) -> RunConfig {
    let mut cfg = RunConfig {
        scheme,
        ..kolmogorov_cfg()
    };
    cfg.scene.nx = nx;
    cfg.scene.ny = ny;
    cfg.scene.width = cfg.scene.gap * nx as f64 / ny as f64;
    cfg.dt = 0.9 * cfg.step_limits().min();
    cfg
}

#[test]
fn fpm_follows_the_kolmogorov_transient_at_second_order() {
    // FPM from the lattice to 0.5 s (20 time constants 1 / (nu k^2): steady): its error is the
    // kernel's smoothing of the sine, second order in dx. Measured: L-inf 3.65 % at 10 x 20,
    // 0.907 % at 20 x 40 (0.227 % at 40 x 80), a ratio of 4.0 per halving.
    let coarse = linf_at(refined(Scheme::Fpm, 10, 20), 0.5);
    let paper = linf_at(refined(Scheme::Fpm, 20, 40), 0.5);
    assert!(paper < 0.0095, "FPM 20 x 40: L-inf {:.3} %", 100.0 * paper);
    let order = (coarse / paper).log2();
    assert!(
        (1.85..2.15).contains(&order),
        "FPM order {order:.3} ({coarse:e}, {paper:e})"
    );
    // The transient too: at t = 1 / (nu k^2) the analytic amplitude is (1 - 1/e) v0
    // (measured: L-inf 0.238 % of v0 there).
    let tau = 1.0 / (1e-6 * (2.0 * PI / 1e-3_f64).powi(2));
    let early = linf_at(
        RunConfig {
            scheme: Scheme::Fpm,
            ..kolmogorov_cfg()
        },
        (tau / 1e-4).round() * 1e-4,
    );
    assert!(
        early < 0.003,
        "FPM at t = tau: L-inf {:.3} %",
        100.0 * early
    );
}

#[test]
fn sph_follows_the_transient_only_without_the_background_pressure() {
    // Conventional SPH (eq. 14) with the paper's equation of state p = c^2 rho (eq. 15) leaves
    // the transient within a tenth of a second in this flow: the constant part c^2 rho0 of the
    // pressure, acting through eq. 14's pressure term on a lattice whose rows shear by
    // different amounts (u'' != 0), pushes each row along its own velocity (measured: twice
    // the analytic amplitude at 0.1 s, 10 v0 by 0.2 s, 154 % error at 1 s). The same run
    // with that constant taken out (p = c^2 (rho - rho0)) follows the transient (measured:
    // 1.07 % at 1 s); FPM, which differentiates a constant exactly, does not see it.
    let cfg = kolmogorov_cfg();
    let wild = linf_at(cfg, 0.2);
    assert!(
        wild > 1.0,
        "SPH, p = c^2 rho: L-inf {:.3} % at 0.2 s",
        100.0 * wild
    );
    let offset = RunConfig {
        eos: sph_core::physics::eos::Eos::Offset,
        ..cfg
    };
    let tame = linf_at(offset, 1.0);
    assert!(
        tame < 0.012,
        "SPH, p = c^2 (rho - rho0): L-inf {:.3} % at 1 s",
        100.0 * tame
    );
}

/// The state of each scheme in Kolmogorov flow from a 0.3 dx jitter after 60 steps, hashed
/// as the channel's golden states are (FNV-1a over positions, velocities and densities).
fn wall_free_hashes() -> Vec<String> {
    Scheme::ALL
        .iter()
        .map(|&scheme| {
            let cfg = RunConfig {
                scheme,
                layout: Layout::Jittered {
                    amplitude: 0.3,
                    seed: 4,
                },
                ..kolmogorov_cfg()
            };
            let mut sys = System::new(cfg).unwrap();
            for _ in 0..60 {
                sys.advance();
            }
            let h = sph_tests::state_hash(&sys.p);
            format!("wall-free {scheme} kolmogorov jitter0.3: {h:016x}")
        })
        .collect()
}

/// Printed by a child process of this test binary (see the SIMD test below).
#[test]
#[ignore = "run as a child process by the wall-free SIMD test, and by `just golden`"]
fn print_wall_free_hashes() {
    for line in wall_free_hashes() {
        println!("{line}");
    }
}

/// This build's wall-free states against `tests/golden/wall-free-hashes.txt`, written by an
/// earlier build (`just golden`): any change of a bit of a Kolmogorov trajectory fails here.
#[test]
fn the_wall_free_states_are_those_of_the_committed_build() {
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("golden/wall-free-hashes.txt");
    let text = std::fs::read_to_string(&file).unwrap();
    let want: Vec<&str> = text
        .lines()
        .filter(|l| l.starts_with("wall-free "))
        .collect();
    assert_eq!(want.len(), Scheme::ALL.len(), "{}", file.display());
    assert_eq!(
        wall_free_hashes(),
        want,
        "the wall-free trajectories changed"
    );
}

#[test]
fn every_simd_backend_gives_the_same_wall_free_bits() {
    let hashes = |simd: &str| {
        let lines = sph_tests::child_lines("scenes::print_wall_free_hashes", simd, "wall-free ");
        assert_eq!(lines.len(), Scheme::ALL.len(), "{simd}: {lines:?}");
        lines
    };
    let best = hashes("best");
    for simd in ["avx2", "portable"] {
        assert_eq!(hashes(simd), best, "{simd} against the widest backend");
    }
}

#[test]
fn a_wall_free_run_split_across_threads_gives_the_same_bits() {
    // 40 x 80 particles, above the size from which a run splits its rows across threads.
    for scheme in [Scheme::Sph, Scheme::Fpm] {
        let mut cfg = RunConfig {
            scheme,
            layout: Layout::Jittered {
                amplitude: 0.3,
                seed: 2,
            },
            ..kolmogorov_cfg()
        };
        cfg.scene.nx = 40;
        cfg.scene.ny = 80;
        cfg.dt = 0.9 * cfg.step_limits().min();
        let state = |threads: usize| sph_tests::state_on_threads(cfg, threads, 5);
        let one = state(1);
        assert_eq!(one, state(2), "{scheme}: 1 thread vs 2");
    }
}

#[test]
fn the_scene_shorthand_comes_first_and_its_paths_refine_it() {
    use sph_experiments::setup::resolve::{resolve, Override};
    // Given after a path, `scene` still applies first: the path refines the scene's defaults
    // instead of being reset by them.
    let r = resolve(
        RunConfig::default(),
        &[
            Override::new("scene.nx", 10),
            Override::new("scene.ny", 20),
            Override::new("scene.width", 5e-4),
            Override::new("scene", "kolmogorov"),
        ],
    )
    .unwrap();
    let k = Scene::of(SceneKind::Kolmogorov);
    assert_eq!(r.config.scene.kind, SceneKind::Kolmogorov);
    assert_eq!((r.config.scene.nx, r.config.scene.ny), (10, 20));
    assert_eq!(r.config.scene.body_force, k.body_force);
    // The channel's configuration writes no scene kind, so its records and study ids read as
    // they always have; Kolmogorov flow's names itself.
    let paper = serde_json::to_value(RunConfig::default()).unwrap();
    assert!(paper["scene"].get("kind").is_none(), "{}", paper["scene"]);
    let wall_free = serde_json::to_value(r.config).unwrap();
    assert_eq!(wall_free["scene"]["kind"], "kolmogorov");
    let back: RunConfig = serde_json::from_value(wall_free).unwrap();
    assert_eq!(back, r.config);
    let e = resolve(RunConfig::default(), &[Override::new("scene", "cavity")]).unwrap_err();
    assert_eq!(e.field, "scene");
}

#[test]
fn each_scheme_has_its_convergence_order_without_walls() {
    // The same steady state at 0.5 s, at 10 x 20, 20 x 40 and 40 x 80 from the lattice (h/dx
    // fixed), SPH with p = c^2 (rho - rho0) (with p = c^2 rho it does not follow the flow at
    // all, above). CSPM and KGC, like FPM, converge at second order (measured: 3.62, 0.877,
    // 0.196 %, orders 2.05 and 2.16; 3.65, 0.908, 0.227 %, orders 2.01 and 2.00). SPH's error
    // falls more slowly, and slower still as dx shrinks (4.39, 1.64, 0.959 %: orders 1.42 and
    // 0.78): eq. 14's sums are not consistent even on the lattice, and with h/dx fixed their
    // error does not vanish with dx.
    let errors = |scheme: Scheme| -> Vec<f64> {
        [(10, 20), (20, 40), (40, 80)]
            .iter()
            .map(|&(nx, ny)| {
                let mut c = refined(scheme, nx, ny);
                c.eos = sph_core::physics::eos::Eos::Offset;
                linf_at(c, 0.5)
            })
            .collect()
    };
    let orders = |e: &[f64]| [(e[0] / e[1]).log2(), (e[1] / e[2]).log2()];
    for scheme in [Scheme::Cspm, Scheme::Kgc] {
        let e = errors(scheme);
        for o in orders(&e) {
            assert!(
                (1.85..2.3).contains(&o),
                "{scheme:?}: orders {:?} ({e:?})",
                orders(&e)
            );
        }
    }
    let e = errors(Scheme::Sph);
    let [first, second] = orders(&e);
    assert!(e[2] < e[1] && e[1] < e[0], "SPH: {e:?}");
    assert!(
        first < 1.7 && second < 1.1,
        "SPH: orders {first}, {second} ({e:?})"
    );
}

/// `sphx run --scene NAME` alone runs the scene's reference case: the configuration of its
/// committed reference run in `reports/scenes/NAME/` (the channel's is the paper's literal
/// SPH). A few steps of each, through the command line.
#[test]
fn a_scene_alone_runs_the_setup_of_its_committed_reference_run() {
    use crate::cli::{read_json, s, sphx};
    use std::process::ExitCode;
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let dir = tempfile::tempdir().unwrap();
    for (name, committed) in [
        ("couette", Some("couette")),
        ("kolmogorov", Some("kolmogorov")),
        ("taylor-green", Some("taylor-green")),
        ("poiseuille", None),
    ] {
        let out = dir.path().join(name);
        let code = sphx(&[
            "run",
            "--scene",
            name,
            "--t-end",
            "0.002",
            "--quiet",
            "--slim",
            "--out",
            s(&out),
        ]);
        assert_eq!(code, ExitCode::SUCCESS, "sphx run --scene {name}");
        let ran = read_json(&out.join("run.json"))["case"]["config"].clone();
        let want = match committed {
            Some(c) => read_json(&root.join(format!("reports/scenes/{c}/run.json")))["case"]
                ["config"]
                .clone(),
            None => serde_json::to_value(RunConfig::default()).unwrap(),
        };
        assert_eq!(
            ran, want,
            "sphx run --scene {name}: not its reference run's setup"
        );
    }
    // The horizon is the reference case's: 2 s for the vortex, 30 s for the steady scenes.
    let h = |k: SceneKind| k.flow().reference_case().horizon_s;
    assert_eq!(
        (
            h(SceneKind::TaylorGreen),
            h(SceneKind::Couette),
            h(SceneKind::Poiseuille)
        ),
        (2.0, 30.0, 30.0)
    );
}

/// Every scene takes its own defaults, and each `Scene::of` is of its kind.
#[test]
fn every_scene_validates_at_its_defaults_and_refuses_a_velocity_it_does_not_set() {
    for &k in SceneKind::ALL {
        let cfg = RunConfig::default().with_scene(k).with_reference_case();
        assert_eq!(cfg.scene.kind, k);
        cfg.validate()
            .unwrap_or_else(|e| panic!("{}: {e}", k.name()));
        // A scene that sets a velocity (the vortex's U, the plate's V0) refuses none; the
        // others refuse any.
        let sets_velocity = cfg.scene.u0 != 0.0;
        let moved = RunConfig {
            scene: Scene {
                u0: if sets_velocity { 0.0 } else { 1e-5 },
                ..cfg.scene
            },
            ..cfg
        };
        let e = moved.validate().expect_err(k.name());
        assert_eq!(e.field, "scene.u0", "{}", k.name());
    }
}
