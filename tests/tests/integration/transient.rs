//! FPM on the paper's lattice tracks the analytic start-up of the flow (paper Fig. 6).

use sph_core::diagnostics::{profile, sample};
use sph_core::run::{run, Schedule};
use sph_core::system::Health;
use sph_core::{RunConfig, Scheme, System};

#[test]
fn fpm_tracks_the_analytic_transient_to_one_percent_at_0_1_s() {
    let cfg = RunConfig {
        scheme: Scheme::Fpm,
        ..RunConfig::default()
    };
    let mut sys = System::new(cfg).unwrap();
    let schedule = Schedule::new(cfg.dt, 0.1, 0.1, &[]);
    assert_eq!(schedule.end_step, 1000);
    let end = run(&mut sys, &schedule, &mut []);
    assert_eq!(end.health, Health::Ok, "{end:?}");
    assert_eq!(sys.step, 1000);
    let t = sys.time();
    assert!((t - 0.1).abs() < 1e-12, "t = {t}");

    let scene = cfg.scene;
    let v0 = scene.v0();
    let centre = scene.vx(0.5 * scene.gap, t);
    // The analytic centreline speed at 0.1 s is ~0.62 v0: the flow is mid-transient, so
    // tracking it tests the viscous time scale, not just the steady state.
    assert!(
        centre > 0.5 * v0 && centre < 0.75 * v0,
        "analytic centreline at 0.1 s: {centre}"
    );

    let s = sample(&sys);
    // The requirement: within 1 % at t = 0.1 s. linf_rel is max |v_x - exact| / v0 ...
    assert!(
        s.linf_rel < 0.01,
        "L-inf error {:.3} % of v0",
        100.0 * s.linf_rel
    );
    // ... and measured against the (smaller) analytic maximum at this time it is also < 1 %.
    assert!(
        s.linf_rel * v0 < 0.01 * centre,
        "L-inf error {:.3} % of the analytic maximum",
        100.0 * s.linf_rel * v0 / centre
    );
    // The maximum velocity against the analytic centreline value.
    assert!(
        (s.vmax - centre).abs() < 0.01 * centre,
        "vmax {:.6e} vs analytic {:.6e}",
        s.vmax,
        centre
    );
    // The lattice holds (no vertical motion to speak of) and the density stays at rho0.
    assert!(s.vy_rms_rel < 1e-3, "v_y rms {:e} v0", s.vy_rms_rel);
    assert!(
        s.rho_min > 0.999 * scene.rho0 && s.rho_max < 1.001 * scene.rho0,
        "rho in [{}, {}]",
        s.rho_min,
        s.rho_max
    );

    // Cross-check the sample against the particles, with the analytic transient written out
    // here from Morris et al. (1997) eq. 21: at 0.1 s the modes k = 1, 3, 5 leave a remainder
    // below 1e-13 v0 (k = 7 decays by exp(-49 pi^2 nu t / l^2) ~ 1e-21).
    let (l, nu, f) = (scene.gap, scene.nu, scene.body_force);
    let exact = |y: f64| {
        let modes: f64 = [1.0f64, 3.0, 5.0]
            .iter()
            .map(|&k| {
                4.0 * f * l * l / (nu * std::f64::consts::PI.powi(3) * k.powi(3))
                    * (k * std::f64::consts::PI * y / l).sin()
                    * (-k * k * std::f64::consts::PI.powi(2) * nu * t / (l * l)).exp()
            })
            .sum();
        f / (2.0 * nu) * y * (l - y) - modes
    };
    let nf = sys.p.n_fluid;
    let linf = (0..nf)
        .map(|i| (sys.p.vx[i] - exact(sys.p.y[i])).abs())
        .fold(0.0, f64::max)
        / v0;
    assert!(
        (linf - s.linf_rel).abs() <= 1e-9 * s.linf_rel,
        "sample().linf_rel {} against {linf} from the particles",
        s.linf_rel
    );
    let prof = profile(&sys);
    assert_eq!(prof.y.len(), nf);
    for (i, &y) in prof.y.iter().enumerate() {
        assert!(
            (prof.vx_exact[i] - exact(y)).abs() < 1e-12 * v0,
            "profile's exact v_x at y = {y}"
        );
    }
}

#[test]
fn fpm_tracks_the_analytic_transient_early() {
    // At 0.01 s the viscous layers are ~sqrt(nu t) = 0.1 l thick and the core still moves
    // almost uniformly (v_x ~ F t). The error is then dominated by the first rows, where the
    // wall treatment acts: 1 % of v0 (~12 % of the analytic maximum at that time) bounds it,
    // while the core (0.3 l < y < 0.7 l) must follow the analytic values to 0.5 % of F t: the
    // diffusion fronts there are only ~4 dx thick at 0.01 s, so the discrete viscous term is
    // coarse (observed 0.11 %); a wrong viscosity or time step would err by tens of percent.
    let cfg = RunConfig {
        scheme: Scheme::Fpm,
        ..RunConfig::default()
    };
    let mut sys = System::new(cfg).unwrap();
    for _ in 0..100 {
        sys.advance();
    }
    let s = sample(&sys);
    assert_eq!(sys.health, Health::Ok);
    assert!(
        s.linf_rel < 0.01,
        "L-inf error {:.3} % of v0 at 0.01 s",
        100.0 * s.linf_rel
    );
    let t = sys.time();
    let core = cfg.scene.body_force * t;
    for i in 0..sys.p.n_fluid {
        let y = sys.p.y[i];
        if y > 0.3 * cfg.scene.gap && y < 0.7 * cfg.scene.gap {
            let exact = cfg.scene.vx(y, t);
            assert!(
                (exact - core).abs() < 0.02 * core,
                "analytic core speed {exact} vs F t {core}"
            );
            assert!(
                (sys.p.vx[i] - exact).abs() < 5e-3 * core,
                "core particle {i} at y = {y}: v_x {} vs analytic {exact}",
                sys.p.vx[i]
            );
        }
    }
}

#[test]
fn sph_with_morris_viscosity_tracks_the_transient_on_both_walls() {
    // The probe the search adds beside the paper's choices: Morris's Laplacian instead of eq.
    // 14's nested sums, with the offset EOS. At 0.1 s it must agree with the analytic
    // transient as well as eq. 14 does; the difference between the two is the long-run drift
    // (reports/search), too long for a test.
    use sph_core::physics::eos::Eos;
    use sph_core::wall::WallKind;
    use sph_core::Viscosity;
    let error_at_0_1 = |viscosity, kind| {
        let mut cfg = RunConfig {
            eos: Eos::Offset,
            viscosity,
            ..RunConfig::default()
        };
        cfg.wall = cfg.wall.with_kind(kind);
        let mut sys = System::new(cfg).unwrap();
        let end = run(&mut sys, &Schedule::new(cfg.dt, 0.1, 0.1, &[]), &mut []);
        assert_eq!(end.health, Health::Ok);
        sample(&sys).linf_rel
    };
    for treatment in [WallKind::Morris, WallKind::Repulsive] {
        let morris = error_at_0_1(Viscosity::Morris, treatment);
        let stress = error_at_0_1(Viscosity::Stress, treatment);
        // Measured: Morris walls 1.24 % vs 1.38 %; one repulsive row 2.16 % vs 6.44 %.
        assert!(
            morris < 0.025 && morris < stress,
            "{treatment:?}: Morris viscosity {:.3} % vs eq. 14 {:.3} % at 0.1 s",
            100.0 * morris,
            100.0 * stress
        );
    }
}
