//! What each wall treatment presents to the fluid, read through the step's own code
//! (`System::evaluate`, then the velocities, pressures and accelerations it leaves):
//!
//! - Adami, Hu & Adams (2012): ghost velocity (eq. 22-23), pressure (eq. 27) and density
//!   (eq. 28) of every wall particle against a brute-force sum over the fluid;
//! - which walls are rows, and that the layers of Morris and Adami fill the kernel support;
//! - Morris, Fox & Zhu (1997): the extrapolated velocity (1 - beta) v_i (eq. 27-28);
//! - the repulsive wall: the Monaghan (1994) force (Liu & Liu 2003, eq. 4.93) on a particle
//!   pushed inside r0, and nothing outside it;
//! - FPM with Adami walls through the start-up of the flow (paper Fig. 6).

use sph_core::diagnostics::sample;
use sph_core::kernel::{CubicSpline, Kernel, KernelKind};
use sph_core::physics::eos::Eos;
use sph_core::run::{run, Schedule};
use sph_core::scene::Layout;
use sph_core::system::Health;
use sph_core::wall::{RepulsiveStress, WallKind, WallTreatment};
use sph_core::{RunConfig, Scheme, System};

fn config(layout: Layout, kind: WallKind) -> RunConfig {
    let mut cfg = RunConfig {
        layout,
        ..RunConfig::default()
    };
    cfg.wall = cfg.wall.with_kind(kind);
    cfg
}

/// A deterministic value in [-1, 1] from a position.
fn noise(x: f64, y: f64) -> f64 {
    let h = (x.to_bits() ^ y.to_bits().rotate_left(23)).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    (h >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

/// What an Adami wall particle should show: ghost velocity, pressure, density.
struct AdamiState {
    ghost: (f64, f64),
    pres: f64,
    rho: f64,
    /// The body-force part of the pressure alone (Pa).
    body: f64,
    /// Does the particle have fluid within the kernel support?
    sees_fluid: bool,
}

/// Adami et al. (2012) eq. 22-23, 27 and 28 for wall particle w, summed over every fluid
/// particle by brute force (cubic spline, h_ij = (h_i + h_j) / 2, minimum image in x).
fn adami_expected(sys: &System, w: usize) -> AdamiState {
    let (p, cfg) = (&sys.p, &sys.cfg);
    let (c2, rho0, g) = (
        cfg.sound_speed().powi(2),
        cfg.scene.rho0,
        cfg.scene.body_force,
    );
    let (mut sw, mut su, mut sv, mut sp, mut sb) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for f in 0..p.n_fluid {
        let dx = sys.domain.wrap_dx(p.x[w] - p.x[f]);
        let dy = p.y[w] - p.y[f];
        let wk = CubicSpline.w(dx.hypot(dy), 0.5 * (p.h[w] + p.h[f]));
        let pf = cfg.eos.pressure(p.rho[f], c2, rho0);
        sw += wk;
        su += p.vx[f] * wk;
        sv += p.vy[f] * wk;
        sp += (pf + p.rho[f] * g * dx) * wk;
        sb += p.rho[f] * g * dx * wk;
    }
    if sw > 0.0 {
        let pres = sp / sw;
        AdamiState {
            ghost: (-su / sw, -sv / sw),
            pres,
            rho: cfg.eos.density(pres, c2, rho0),
            body: sb / sw,
            sees_fluid: true,
        }
    } else {
        // No fluid in reach: at rest with the rest state.
        AdamiState {
            ghost: (0.0, 0.0),
            pres: cfg.eos.pressure(rho0, c2, rho0),
            rho: rho0,
            body: 0.0,
            sees_fluid: false,
        }
    }
}

#[test]
fn adami_walls_show_the_shepard_ghost_velocity_and_the_extrapolated_pressure() {
    // The same sums as the code's over the same pairs, but a different kernel path (W(r, h)
    // from r / h, against the pair pass's r (1 / h_ij)) and a different order: a few ulp
    // per term over ~10-20 positive weights, so ~1e-15 relative; 1e-12 leaves room while a
    // wrong term (a missing or sign-flipped body-force part, a wall neighbour counted as
    // fluid, h_w in place of h_ij) shows at 1e-6 or more (the body-force part alone is
    // required to be that large below).
    const TOL: f64 = 1e-12;
    let layouts = [
        Layout::Jittered {
            amplitude: 0.3,
            seed: 3,
        },
        Layout::mesh(0),
    ];
    for layout in layouts {
        for eos in [Eos::Linear, Eos::Offset] {
            let mut cfg = config(layout, WallKind::Adami);
            cfg.eos = eos;
            let mut sys = System::new(cfg).unwrap();
            let (nf, n) = (sys.p.n_fluid, sys.p.len());
            let (v0, width, rho0) = (cfg.scene.v0(), cfg.scene.width, cfg.scene.rho0);
            // A velocity field of one sign (no cancellation in the Shepard sums) and a
            // density varying by 1 % (a pressure that varies).
            for i in 0..nf {
                let (x, y) = (sys.p.x[i], sys.p.y[i]);
                let s = (2.0 * std::f64::consts::PI * x / width).sin();
                sys.p.vx[i] = v0 * (1.0 + 0.3 * s + y / cfg.scene.gap);
                sys.p.vy[i] = v0 * (0.5 + 0.2 * noise(x, y));
                sys.p.rho[i] = rho0 * (1.0 + 0.01 * noise(y, x));
            }
            sys.evaluate();
            let name = format!("{layout:?}, {eos}");
            let c2 = cfg.sound_speed().powi(2);
            let want: Vec<AdamiState> = (nf..n).map(|w| adami_expected(&sys, w)).collect();
            let v_scale = (0..nf)
                .map(|i| sys.p.vx[i].abs().max(sys.p.vy[i].abs()))
                .fold(0.0, f64::max);
            let p_scale = (0..nf)
                .map(|i| cfg.eos.pressure(sys.p.rho[i], c2, rho0).abs())
                .fold(0.0, f64::max)
                + want.iter().map(|s| s.body.abs()).fold(0.0, f64::max);

            // Pressure and density of every wall particle (eq. 27, 28).
            let (mut with, mut without, mut body_max) = (0, 0, 0.0_f64);
            for (k, s) in want.iter().enumerate() {
                let w = nf + k;
                let got = sys.pressures()[w];
                assert!(
                    (got - s.pres).abs() <= TOL * p_scale,
                    "{name}: wall {w} pressure {got:e}, eq. 27 gives {:e}",
                    s.pres
                );
                let rho = sys.p.rho[w];
                assert!(
                    (rho - s.rho).abs() <= TOL * s.rho,
                    "{name}: wall {w} density {rho}, eq. 28 gives {}",
                    s.rho
                );
                body_max = body_max.max(s.body.abs() / p_scale);
                if s.sees_fluid {
                    with += 1;
                } else {
                    without += 1;
                }
            }
            // Both branches met: walls next to the fluid and the deepest, out of its reach
            // (the jittered lattice comes no closer than dx / 4; the mesh's h varies).
            assert!(with >= 40, "{name}: {with} wall particles see fluid");
            if matches!(layout, Layout::Jittered { .. }) {
                assert!(without >= 20, "{name}: {without} walls out of reach");
            }
            assert!(
                body_max > 1e6 * TOL,
                "{name}: body-force part {body_max:e} of the pressure too small to test"
            );

            // The ghost velocity every fluid row sees (eq. 22-23, u_wall = 0).
            let mut seen = 0;
            for i in 0..nf {
                let (_, walls) = sys.nl.row_split(i);
                for e in walls {
                    let w = sys.nl.j()[e] as usize;
                    let (gx, gy) = want[w - nf].ghost;
                    let (ux, uy) = sys.wall_velocity_seen(i, w);
                    let err = (ux - gx).abs().max((uy - gy).abs());
                    assert!(
                        err <= TOL * v_scale,
                        "{name}: row {i} sees wall {w} at ({ux:e}, {uy:e}), eq. 23 gives \
                         ({gx:e}, {gy:e})"
                    );
                    seen += 1;
                }
            }
            assert!(seen >= 200, "{name}: only {seen} fluid-wall entries");
        }
    }
}

/// Depths of the distinct wall layers beyond one plate (m), shallowest first, and the
/// particles in each.
fn layers(sys: &System, bottom: bool) -> Vec<(f64, usize)> {
    let (p, gap, dx) = (&sys.p, sys.domain.gap, sys.cfg.scene.dx());
    let mut out: Vec<(f64, usize)> = Vec::new();
    let mut depths: Vec<f64> = (p.n_fluid..p.len())
        .filter(|&w| (p.y[w] < 0.5 * gap) == bottom)
        .map(|w| if bottom { -p.y[w] } else { p.y[w] - gap })
        .collect();
    depths.sort_by(f64::total_cmp);
    for d in depths {
        match out.last_mut() {
            Some((last, k)) if (d - *last).abs() < 1e-9 * dx => *k += 1,
            _ => out.push((d, 1)),
        }
    }
    out
}

#[test]
fn which_walls_are_rows_and_how_deep_the_layers_reach() {
    let cfg = config(Layout::Lattice, WallKind::Repulsive);
    let sys = System::new(cfg).unwrap();
    let (nf, n) = (sys.p.n_fluid, sys.p.len());
    // Repulsive walls with their own stress gather their own sums; mirrored ones do not.
    assert_eq!(sys.n_rows(), n, "repulsive (own stress)");
    let mut mirror = cfg;
    if let WallTreatment::Repulsive(r) = &mut mirror.wall.treatment {
        r.stress = RepulsiveStress::Mirror;
    }
    assert_eq!(
        System::new(mirror).unwrap().n_rows(),
        nf,
        "repulsive (mirror)"
    );
    // One layer on each plane.
    for bottom in [true, false] {
        let l = layers(&sys, bottom);
        assert!(
            l.len() == 1 && l[0].0.abs() < 1e-12 * cfg.scene.gap,
            "repulsive layers {l:?}"
        );
    }

    for kernel in [KernelKind::CubicSpline, KernelKind::QuinticSpline] {
        for layout in [Layout::Lattice, Layout::mesh(0)] {
            for kind in [WallKind::Morris, WallKind::Adami] {
                let mut cfg = config(layout, kind);
                cfg.kernel = kernel;
                let sys = System::new(cfg).unwrap();
                let (nf, n) = (sys.p.n_fluid, sys.p.len());
                let name = format!("{kind}, {kernel}, {layout:?}");
                let rows = if kind == WallKind::Adami { n } else { nf };
                assert_eq!(sys.n_rows(), rows, "{name}: rows");
                assert_eq!(sys.nl.n_rows(), rows, "{name}: rows of the list");
                // A fluid particle comes no closer to a wall than its plane, so the layers,
                // each standing for a band dx thick, must reach support * h_max beyond it.
                let dx = cfg.scene.dx();
                let h_max = sys.p.h[..nf].iter().cloned().fold(0.0, f64::max);
                let reach = sys.kappa() * h_max;
                for bottom in [true, false] {
                    let l = layers(&sys, bottom);
                    for (k, &(d, count)) in l.iter().enumerate() {
                        let want = (k as f64 + 0.5) * dx;
                        assert!(
                            (d - want).abs() < 1e-9 * dx && count == cfg.scene.nx,
                            "{name}: layer {k} at {:.4} dx with {count} particles",
                            d / dx
                        );
                    }
                    let deepest = l.last().unwrap().0;
                    assert!(
                        deepest >= reach - 0.5 * dx,
                        "{name}: deepest layer {:.3} dx, support reaches {:.3} dx",
                        deepest / dx,
                        reach / dx
                    );
                }
            }
        }
    }
}

#[test]
fn morris_walls_show_the_velocity_extrapolated_to_vanish_on_the_wall() {
    // Morris et al. (1997) eq. 27-28: v_i - v_j = beta v_i, beta = min(beta_max, 1 + d_j / d_i),
    // d_i and d_j from the positions here. The same arithmetic as the code's, up to
    // d_j = y_j - l recovering the depth to an ulp of l: 1e-12 relative.
    for layout in [
        Layout::Lattice,
        Layout::Jittered {
            amplitude: 0.3,
            seed: 1,
        },
    ] {
        for beta_max in [1.5, 3.0] {
            let mut cfg = config(layout, WallKind::Morris);
            if let WallTreatment::Morris(m) = &mut cfg.wall.treatment {
                m.beta_max = beta_max;
            }
            let mut sys = System::new(cfg).unwrap();
            let (nf, gap, v0) = (sys.p.n_fluid, cfg.scene.gap, cfg.scene.v0());
            for i in 0..nf {
                let (x, y) = (sys.p.x[i], sys.p.y[i]);
                sys.p.vx[i] = v0 * noise(x, y);
                sys.p.vy[i] = v0 * noise(y, x);
            }
            sys.evaluate();
            let name = format!("{layout:?}, beta_max {beta_max}");
            let (mut capped, mut free) = (0, 0);
            for i in 0..nf {
                let (_, walls) = sys.nl.row_split(i);
                let (vx, vy) = (sys.p.vx[i], sys.p.vy[i]);
                for e in walls {
                    let j = sys.nl.j()[e] as usize;
                    let yj = sys.p.y[j];
                    let (di, dj) = if yj < 0.5 * gap {
                        (sys.p.y[i], -yj)
                    } else {
                        (gap - sys.p.y[i], yj - gap)
                    };
                    assert!(di > 0.0 && dj > 0.0, "{name}: row {i}, wall {j}");
                    let beta = (1.0 + dj / di).min(beta_max);
                    if 1.0 + dj / di > beta_max {
                        capped += 1;
                    } else {
                        free += 1;
                    }
                    let (ux, uy) = sys.wall_velocity_seen(i, j);
                    let (wx, wy) = ((1.0 - beta) * vx, (1.0 - beta) * vy);
                    let scale = vx.abs().max(vy.abs());
                    assert!(
                        (ux - wx).abs().max((uy - wy).abs()) <= 1e-12 * scale,
                        "{name}: row {i} sees wall {j} at ({ux:e}, {uy:e}), want ({wx:e}, {wy:e})"
                    );
                }
            }
            // Both sides of the cap are exercised.
            assert!(
                capped >= 40 && free >= 40,
                "{name}: {capped} capped, {free} not"
            );
        }
    }
}

/// Monaghan (1994) on fluid particle i from every wall particle within r0 (Liu & Liu 2003,
/// eq. 4.93, n1 = 12, n2 = 4), by brute force.
fn monaghan(sys: &System, i: usize, d: f64, r0: f64) -> (f64, f64) {
    let p = &sys.p;
    let (mut ax, mut ay) = (0.0, 0.0);
    for j in p.n_fluid..p.len() {
        let dx = sys.domain.wrap_dx(p.x[i] - p.x[j]);
        let dy = p.y[i] - p.y[j];
        let r = dx.hypot(dy);
        if r < r0 {
            let k = d * ((r0 / r).powi(12) - (r0 / r).powi(4)) / (r * r);
            ax += k * dx;
            ay += k * dy;
        }
    }
    (ax, ay)
}

#[test]
fn the_repulsive_force_acts_inside_r0_only_and_only_for_repulsive_walls() {
    let name = "repulsive wall force (Monaghan 1994)";
    for kind in WallKind::ALL.iter().copied() {
        let sys = System::new(config(Layout::Lattice, kind)).unwrap();
        let has = sys.term_names().contains(&name);
        assert_eq!(
            has,
            kind == WallKind::Repulsive,
            "{kind}: {:?}",
            sys.term_names()
        );
    }

    let cfg = RunConfig::default();
    let mut off = cfg;
    if let WallTreatment::Repulsive(r) = &mut off.wall.treatment {
        r.repulsion.d = 0.0;
    }
    let d = match cfg.wall.treatment {
        WallTreatment::Repulsive(r) => r.repulsion.d,
        _ => unreachable!(),
    };
    let dx = cfg.scene.dx();
    // r0 defaults to the initial fluid-wall distance (dx / 2 on the lattice, to rounding).
    let sys = System::new(cfg).unwrap();
    let r0 = sys.repulsion_r0().unwrap();
    let (nf, gap) = (sys.p.n_fluid, cfg.scene.gap);
    let nearest = sys.p.y[..nf]
        .iter()
        .fold(f64::INFINITY, |m, &y| m.min(y).min(gap - y));
    assert_eq!(r0, nearest, "r0");
    assert!((r0 - 0.5 * dx).abs() < 1e-12 * dx, "r0 = {r0:e}");

    // Particle 5 (first row) moved to (x + ox, y); the repulsion is the difference of the
    // accelerations with and without it, and nobody else feels it.
    let k = 5;
    for (ox, y) in [(0.0, 0.3), (0.25, 0.3), (0.0, 0.6), (0.0, 0.5)] {
        let [mut a, mut b] = [cfg, off].map(|c| System::new(c).unwrap());
        for s in [&mut a, &mut b] {
            s.p.x[k] += ox * dx;
            s.p.y[k] = y * dx;
            s.evaluate();
        }
        let (ax, ay) = a.acceleration();
        let (bx, by) = b.acceleration();
        let (want_x, want_y) = monaghan(&a, k, d, r0);
        let (rx, ry) = (ax[k] - bx[k], ay[k] - by[k]);
        let case = format!("particle at ({:.2} dx, {y} dx) off its column", ox);
        if y * dx < r0 {
            assert!(
                ry > 0.0,
                "{case}: repulsion {ry:e} does not push off the wall"
            );
            let scale = want_x.hypot(want_y);
            assert!(
                (rx - want_x).abs().max((ry - want_y).abs()) <= 1e-10 * scale,
                "{case}: ({rx:e}, {ry:e}), eq. 4.93 gives ({want_x:e}, {want_y:e})"
            );
            if ox > 0.0 {
                assert!(rx > 0.0, "{case}: x push {rx:e}");
            }
        } else {
            assert!(rx == 0.0 && ry == 0.0, "{case}: repulsion ({rx:e}, {ry:e})");
        }
        for i in (0..cfg.scene.nx * cfg.scene.ny).filter(|&i| i != k) {
            assert!(
                ax[i] == bx[i] && ay[i] == by[i],
                "{case}: particle {i} feels ({:e}, {:e})",
                ax[i] - bx[i],
                ay[i] - by[i]
            );
        }
    }
}

/// v_x error of each lattice row against the analytic profile, row-averaged, over v0.
fn row_errors(sys: &System) -> Vec<f64> {
    let s = &sys.cfg.scene;
    let (t, nx) = (sys.time(), s.nx);
    let mut rows = vec![0.0; s.ny];
    for i in 0..sys.p.n_fluid {
        rows[i / nx] += (sys.p.vx[i] - s.vx(sys.p.y[i], t)) / (s.v0() * nx as f64);
    }
    rows
}

#[test]
fn fpm_with_adami_walls_tracks_the_start_up_of_the_flow() {
    // Measured at t = 0.1 s (1000 steps of 1e-4 s; the analytic centreline is then 0.62 v0),
    // errors over v0:
    //
    //                              L-inf    row pairs   centreline
    //   Adami                      3.9e-2   3.3e-3      -1.1e-3
    //   repulsive                  2.9e-3   2.2e-3      -6.6e-4
    //   Adami ghost set to v = 0   1.0e-1   6.6e-2      +3.4e-2
    //
    // Adami's L-inf error is an odd-even mode across the lattice rows (+3.9 %, -3.3 %,
    // +3.3 %, ... from the wall inwards, decaying into the channel), which eq. 14's gradient
    // of a gradient does not damp; it is excited by the Shepard ghost velocity (eq. 22-23),
    // exact only for the wall's own velocity, not for the near-wall shear. Averaging adjacent
    // rows cancels the mode. The bounds sit above Adami's figures and at least 2x below the
    // broken wall's in each column.
    let mut cfg = config(Layout::Lattice, WallKind::Adami);
    cfg.scheme = Scheme::Fpm;
    let mut sys = System::new(cfg).unwrap();
    let end = run(&mut sys, &Schedule::new(cfg.dt, 0.1, 0.1, &[]), &mut []);
    assert_eq!(end.health, Health::Ok, "{end:?}");
    assert_eq!(sys.step, 1000);
    let linf = sample(&sys).linf_rel;
    let pairs = row_errors(&sys)
        .chunks(2)
        .map(|c| (0.5 * (c[0] + c[1])).abs())
        .fold(0.0, f64::max);
    let centre = sample(&sys).vmax / cfg.scene.vx(0.5 * cfg.scene.gap, sys.time()) - 1.0;
    assert!(linf < 5e-2, "L-inf error {linf:.3e} v0");
    assert!(pairs < 1e-2, "row-pair error {pairs:.3e} v0");
    assert!(centre.abs() < 5e-3, "centreline off by {centre:+.3e}");
}

#[test]
fn a_path_into_a_treatments_parameters_refines_the_treatment_named() {
    use sph_experiments::setup::resolve::{resolve, Override};
    // `wall` names the treatment before the paths apply, in whichever order they are given, so
    // that `--wall morris --set wall.treatment.beta_max=3` reaches Morris's cap.
    for order in [[0, 1], [1, 0]] {
        let o = [
            Override::new("wall", "morris"),
            Override::new("wall.treatment.beta_max", 3.0),
        ];
        let r = resolve(
            RunConfig::default(),
            &[o[order[0]].clone(), o[order[1]].clone()],
        )
        .unwrap();
        match r.config.wall.treatment {
            WallTreatment::Morris(m) => assert_eq!(m.beta_max, 3.0),
            other => panic!("{order:?}: {other:?}"),
        }
    }
    // A parameter the named treatment does not have is refused by its path.
    let e = resolve(
        RunConfig::default(),
        &[
            Override::new("wall.treatment.beta_max", 3.0),
            Override::new("wall", "adami"),
        ],
    )
    .unwrap_err();
    assert_eq!(e.field, "wall.treatment.beta_max");
}

#[test]
fn morris_rows_without_the_cap_on_beta_lose_their_bias_with_fpm() {
    // FPM on the lattice to 1 s. Morris et al.'s cap beta <= 1.5 bends the extrapolation for
    // the first row (at dx/2: 1 + d_j / d_i is 2 and 4 for the rows within reach), which
    // slows the near-wall shear: L-inf 1.96 % of v0 at 1 s (v_max +1.8 % once steady). With the
    // cap at 10 the extrapolation is the straight line through v_i for every row the lattice
    // has: 0.19 %. The variant irregular-stable takes the uncapped rows.
    let linf = |beta_max: f64| {
        let mut cfg = config(Layout::Lattice, WallKind::Morris);
        cfg.scheme = Scheme::Fpm;
        if let WallTreatment::Morris(m) = &mut cfg.wall.treatment {
            m.beta_max = beta_max;
        }
        let mut sys = System::new(cfg).unwrap();
        let end = run(&mut sys, &Schedule::new(cfg.dt, 1.0, 1.0, &[]), &mut []);
        assert_eq!(end.health, Health::Ok, "beta_max {beta_max}: {end:?}");
        sample(&sys).linf_rel
    };
    let (capped, straight) = (linf(1.5), linf(10.0));
    assert!(capped > 1.5e-2, "capped: {capped:.3e}");
    assert!(straight < 3e-3, "uncapped: {straight:.3e}");
    let v = sph_experiments::setup::variant::Variant::IrregularStable
        .config(RunConfig {
            scheme: Scheme::Fpm,
            ..RunConfig::default()
        })
        .unwrap();
    match v.wall.treatment {
        WallTreatment::Morris(m) => assert_eq!(m.beta_max, 10.0),
        other => panic!("irregular-stable: {other:?}"),
    }
    assert_eq!((v.shifting.c, v.shifting.wall_band), (0.1, 1.0));
}
