//! Density summation, rho_i = sum_j m_j W_ij: right in the interior of the lattice, wrong near
//! the single repulsive wall row (it sits on the wall plane, half a spacing from the first fluid
//! row, and over-counts), right with Morris's rows, which continue the lattice into the wall.

use sph_core::wall::WallKind;
use sph_core::{DensityModel, RunConfig, System};

fn densities(kind: WallKind) -> (System, Vec<f64>) {
    let mut cfg = RunConfig {
        density: DensityModel::Summation,
        ..RunConfig::default()
    };
    cfg.wall = cfg.wall.with_kind(kind);
    let mut sys = System::new(cfg).unwrap();
    sys.advance();
    let rho = sys.p.rho[..sys.p.n_fluid].to_vec();
    (sys, rho)
}

#[test]
fn summation_gives_rho0_in_the_interior_and_is_off_at_a_single_wall_row() {
    let (sys, rho) = densities(WallKind::Repulsive);
    let (dx, gap, rho0) = (sys.cfg.scene.dx(), sys.cfg.scene.gap, sys.cfg.scene.rho0);
    let reach = 2.0 * sys.cfg.h();
    let (mut interior, mut first_row) = (0.0_f64, f64::INFINITY);
    for (i, &r) in rho.iter().enumerate() {
        let d = sys.p.y[i].min(gap - sys.p.y[i]);
        if d > reach + dx {
            interior = interior.max((r / rho0 - 1.0).abs());
        } else if d < dx {
            first_row = first_row.min(r / rho0);
        }
    }
    // The cubic spline's lattice sum at h = 1.1 dx is within 0.5 % of 1.
    assert!(interior < 5e-3, "interior density error {interior:e}");
    // One wall row half a spacing away: every first-row particle 28 % too dense.
    assert!(
        first_row > 1.05 && first_row.is_finite(),
        "first row {first_row}: a single wall row at the wall plane summed like the lattice?"
    );
}

#[test]
fn morris_rows_fill_the_support_and_remove_the_deficit() {
    let (sys, rho) = densities(WallKind::Morris);
    let rho0 = sys.cfg.scene.rho0;
    let worst = rho
        .iter()
        .map(|r| (r / rho0 - 1.0).abs())
        .fold(0.0, f64::max);
    assert!(
        worst < 5e-3,
        "worst density error with Morris rows {worst:e}"
    );
}

#[test]
fn density_diffusion_smooths_a_bump_and_conserves_the_volume_weighted_density() {
    // delta-SPH (Molteni & Colagrossi 2009): at rest, only the diffusion moves rho.
    let rates = |delta: f64| {
        let cfg = RunConfig {
            density_diffusion: sph_core::terms::DensityDiffusion { delta },
            scheme: sph_core::Scheme::Fpm,
            ..RunConfig::default()
        };
        let mut sys = System::new(cfg).unwrap();
        // A 1 % bump at a particle in the middle of the channel.
        let i = (sys.cfg.scene.ny / 2) * sys.cfg.scene.nx + 3;
        sys.p.rho[i] *= 1.01;
        let (_, _, drho) = sys.evaluate_rates();
        (sys, i, drho)
    };
    let (_, i, off) = rates(0.0);
    let (sys, _, on) = rates(0.1);
    assert_eq!(off[i], 0.0, "no flow, no diffusion: nothing moves rho");
    assert!(on[i] < 0.0, "the bump does not decay: {}", on[i]);
    let vol: Vec<f64> = (0..sys.p.n_fluid)
        .map(|k| sys.p.mass[k] / sys.p.rho[k])
        .collect();
    let net: f64 = on.iter().zip(&vol).map(|(d, v)| d * v).sum();
    let gross: f64 = on.iter().zip(&vol).map(|(d, v)| (d * v).abs()).sum();
    assert!(net.abs() < 1e-12 * gross, "net {net:e} of {gross:e}");
}

#[test]
fn delta_plus_sph_conserves_the_volume_weighted_density_on_shifted_disordered_particles() {
    // Delta-SPH with shifting (the delta-plus-SPH of Sun et al. 2017), FPM in Kolmogorov
    // flow (no walls) from a 0.3 dx jitter, 200 steps on: the particles have moved and their
    // volumes differ (by up to 1e-5 here), yet the diffusion's pair terms
    // V_i V_j (rho_j - rho_i) f_ij are antisymmetric, so sum_i V_i drho_i of the term vanishes
    // to rounding.
    use sph_core::scene::{Layout, SceneKind};
    use sph_core::terms::{
        DensityDiffusion, DensityDiffusionTerm, RateTerm, Shifting, TermCtx, TermRates,
    };
    let cfg = RunConfig {
        scheme: sph_core::Scheme::Fpm,
        layout: Layout::Jittered {
            amplitude: 0.3,
            seed: 5,
        },
        density_diffusion: DensityDiffusion { delta: 0.1 },
        shifting: Shifting {
            c: 0.1,
            wall_band: 0.0,
        },
        ..RunConfig::default().with_scene(SceneKind::Kolmogorov)
    };
    let mut sys = System::new(cfg).unwrap();
    for _ in 0..200 {
        sys.advance();
    }
    sys.evaluate();
    let nf = sys.p.n_fluid;
    let vol: Vec<f64> = (0..sys.p.len())
        .map(|k| sys.p.mass[k] / sys.p.rho[k])
        .collect();
    let spread = vol[..nf]
        .iter()
        .fold(0.0f64, |m, v| m.max((v / vol[0] - 1.0).abs()));
    assert!(spread > 1e-6, "the volumes should differ: {spread:e}");
    let (mut drho, mut ax, mut ay) = (vec![0.0; nf], vec![0.0; nf], vec![0.0; nf]);
    let term = DensityDiffusionTerm {
        delta: 0.1,
        c: cfg.sound_speed(),
    };
    term.add(
        &TermCtx {
            p: &sys.p,
            nl: &sys.nl,
            pairs: &sys.pairs,
            vol: &vol,
            wall: &sph_core::wall::NoWalls,
        },
        &mut TermRates {
            drho: &mut drho,
            ax: &mut ax,
            ay: &mut ay,
        },
    );
    let net: f64 = drho.iter().zip(&vol).map(|(d, v)| d * v).sum();
    let gross: f64 = drho.iter().zip(&vol).map(|(d, v)| (d * v).abs()).sum();
    assert!(gross > 0.0);
    assert!(net.abs() < 1e-12 * gross, "net {net:e} of {gross:e}");
}
