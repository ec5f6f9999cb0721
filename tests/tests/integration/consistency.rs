//! Particle consistency (paper eq. 6, 8 and 18-22) on the path the step runs: linear velocity
//! and stress fields are imposed on the particles and evaluated by the step's own passes
//! (`System::evaluate`, `System::evaluate_imposed`), on the lattice, on jittered lattices
//! (a = 0.3), on the mesh, and at the rows next to each wall treatment.
//!
//! - FPM and KGC gradients are exact (1e-10) for any linear field the particles and walls
//!   present; FPM values too (density summation).
//! - CSPM is exact for constants, and for gradients where the off-diagonal moment vanishes (the
//!   lattice interior); it is shown inexact on disordered layouts.
//! - Conventional SPH is shown at least 1e-3 off on the disordered layouts.
//!
//! What "linear as the wall presents it" means per treatment:
//! - repulsive walls sit on the wall plane at rest: a velocity field vanishing on the plane
//!   (v = c d(y), d the distance to the nearer wall) continues linearly through them; their
//!   stress is -p(rho0) I at rest, so sigma = -p(rho0) I + K d(y) does;
//! - Morris's boundary particles show the extrapolation that vanishes on the plane, exact for
//!   v = c d(y) where 1 + d_j / d_i stays below beta_max (raised to 10 here), and the fluid
//!   particle's own pressure: a constant pressure;
//! - Adami's walls extrapolate the pressure with the body-force term (Adami et al. 2012,
//!   eq. 27): exact for a pressure in equilibrium with the body force, p = p0 + rho0 F x. Their
//!   no-slip velocity is a Shepard average, exact for no linear field but the wall's own
//!   velocity, so the velocity check does not apply there (its formula is tested in
//!   `walls.rs`).
//!
//! The periodic seam: x is stored in [0, width), so a field linear in the stored x jumps by
//! b * width across x = 0 / width, and no first-order scheme can (or should) reproduce that.
//! Fields with an x part are checked only at rows none of whose entries is a periodic image.

use sph_core::physics::stress::Stress;
use sph_core::pipeline::Imposed;
use sph_core::scene::Layout;
use sph_core::wall::{WallKind, WallTreatment};
use sph_core::{DensityModel, RunConfig, Scheme, System};

/// Exactness tolerance relative to the field's scale. The correction matrices have condition
/// numbers below ~1e2 on these layouts and the sums run over ~20-40 terms of size <= the
/// field's maximum, so rounding leaves errors ~1e-14 (observed); 1e-10 allows for the worst
/// row while any genuine defect (a missing self term, a wrong sign in x_j - x_i, a wall
/// particle left out) shows at 1e-3 or more.
const EXACT: f64 = 1e-10;
/// An inexact scheme must be at least this far off somewhere in the group.
const INEXACT: f64 = 1e-3;

fn layouts() -> Vec<Layout> {
    vec![
        Layout::Lattice,
        Layout::Jittered {
            amplitude: 0.3,
            seed: 1,
        },
        Layout::Jittered {
            amplitude: 0.3,
            seed: 2,
        },
        Layout::mesh(0),
        Layout::mesh(1),
    ]
}

fn disordered(l: &Layout) -> bool {
    *l != Layout::Lattice
}

fn config(layout: Layout, scheme: Scheme, kind: WallKind) -> RunConfig {
    let mut cfg = RunConfig {
        layout,
        scheme,
        ..RunConfig::default()
    };
    cfg.wall = cfg.wall.with_kind(kind);
    if let WallTreatment::Morris(m) = &mut cfg.wall.treatment {
        m.beta_max = 10.0;
    }
    cfg
}

/// The worst relative error over a group of rows, NaN counted as infinite.
#[derive(Default, Debug, Clone, Copy)]
struct Worst {
    rows: usize,
    err: f64,
}

impl Worst {
    fn add(&mut self, e: f64) {
        self.rows += 1;
        self.err = if e.is_nan() {
            f64::INFINITY
        } else {
            self.err.max(e)
        };
    }
}

/// Rows none of whose entries reaches across the periodic seam.
fn seam_free(sys: &System, i: usize) -> bool {
    let (p, w) = (&sys.p, sys.domain.width);
    sys.nl
        .neighbours(i)
        .iter()
        .all(|&j| (p.x[i] - p.x[j as usize]).abs() <= 0.5 * w)
}

/// Does row i list a wall particle?
fn sees_wall(sys: &System, i: usize) -> bool {
    let (_, walls) = sys.nl.row_split(i);
    walls.len() > 0
}

/// Distance to the nearer wall.
fn d_wall(sys: &System, y: f64) -> f64 {
    y.min(sys.domain.gap - y)
}

/// Set the fluid velocity to `v(x, y)` and evaluate the step's rates.
fn with_velocity(mut sys: System, v: impl Fn(f64, f64) -> (f64, f64)) -> System {
    for i in 0..sys.p.n_fluid {
        (sys.p.vx[i], sys.p.vy[i]) = v(sys.p.x[i], sys.p.y[i]);
    }
    sys.evaluate();
    sys
}

/// Relative gradient error of row i against the exact gradient g = [[dvx/dx, dvx/dy],
/// [dvy/dx, dvy/dy]] of scale `scale`.
fn grad_err(sys: &System, i: usize, g: [[f64; 2]; 2], scale: f64) -> f64 {
    let s = sys.velocity_gradients()[i];
    let e = [
        s.dvx_dx - g[0][0],
        s.dvx_dy - g[0][1],
        s.dvy_dx - g[1][0],
        s.dvy_dy - g[1][1],
    ];
    e.iter().fold(0.0_f64, |m, x| m.max(x.abs())) / scale
}

/// A general linear velocity field (m/s) with its gradient [[dvx/dx, dvx/dy], [dvy/dx,
/// dvy/dy]] (1/s) and the gradient's scale.
/// A velocity field v(x, y).
type Field = Box<dyn Fn(f64, f64) -> (f64, f64)>;

fn linear_velocity() -> (Field, [[f64; 2]; 2], f64) {
    let g = [[7e-3, -1.3e-2], [4e-3, 9e-3]];
    (
        Box::new(move |x: f64, y: f64| {
            (
                1e-5 + g[0][0] * x + g[0][1] * y,
                -2e-6 + g[1][0] * x + g[1][1] * y,
            )
        }),
        g,
        1.3e-2,
    )
}

#[test]
fn interior_velocity_gradients_of_a_linear_field() {
    for layout in layouts() {
        for scheme in Scheme::ALL.iter().copied() {
            let sys = System::new(config(layout, scheme, WallKind::Repulsive)).unwrap();
            let (v, g, scale) = linear_velocity();
            let sys = with_velocity(sys, v);
            let mut w = Worst::default();
            for i in 0..sys.p.n_fluid {
                if seam_free(&sys, i) && !sees_wall(&sys, i) {
                    w.add(grad_err(&sys, i, g, scale));
                }
            }
            let name = format!("{scheme}, {layout:?}");
            assert!(w.rows > 200, "{name}: only {} interior rows", w.rows);
            match (scheme, disordered(&layout)) {
                (Scheme::Fpm | Scheme::Kgc, _) | (Scheme::Cspm, false) => {
                    assert!(w.err <= EXACT, "{name}: gradient error {:e}", w.err)
                }
                (Scheme::Cspm | Scheme::Sph, true) => {
                    assert!(w.err >= INEXACT, "{name}: exact? error {:e}", w.err)
                }
                // SPH on the lattice interior is exact too (its moments are symmetric), which
                // is the paper's point: the regular distribution hides the inconsistency.
                (Scheme::Sph, false) => {
                    assert!(w.err <= 1e-2, "{name}: gradient error {:e}", w.err)
                }
            }
        }
    }
}

#[test]
fn cspm_is_inexact_where_the_off_diagonal_moment_does_not_vanish() {
    // CSPM's theory: exact where A_xy = 0. On a jittered lattice A_xy is O(jitter) and the
    // error follows it; a field with only a y-gradient makes the coupling show in dvx/dx.
    let sys = System::new(config(
        Layout::Jittered {
            amplitude: 0.3,
            seed: 1,
        },
        Scheme::Cspm,
        WallKind::Repulsive,
    ))
    .unwrap();
    let c = 1e-2;
    let sys = with_velocity(sys, |_, y| (c * y, 0.0));
    let mut worst: f64 = 0.0;
    for i in 0..sys.p.n_fluid {
        if !sees_wall(&sys, i) {
            worst = worst.max(sys.velocity_gradients()[i].dvx_dx.abs() / c);
        }
    }
    assert!(
        worst >= INEXACT,
        "CSPM dvx/dx from a y-gradient only {worst:e}"
    );
}

#[test]
fn gradients_of_a_constant_are_exact_for_every_scheme() {
    // The difference form of every scheme reproduces the gradient of a constant exactly, near
    // walls too; the walls show it as well where they move with it (here: at rest, v = 0)
    // or extrapolate it (Morris: v_j = (1 - beta) v_i, not constant) -- so the check runs with
    // v = 0 and a constant density, through pass 2 with a constant pressure.
    for layout in layouts() {
        for scheme in Scheme::ALL.iter().copied() {
            for kind in WallKind::ALL.iter().copied() {
                let mut cfg = config(layout, scheme, kind);
                // No body force, so that Adami's wall pressure is the fluid's constant; the
                // sound speed then has to be given (eq. 17 would give 0).
                cfg.scene.body_force = 0.0;
                cfg.sound_speed = Some(4.5e-3);
                let mut sys = System::new(cfg).unwrap();
                let p0 = 7.0;
                let p = |_: f64, _: f64| p0;
                let s = |_: f64, _: f64| Stress {
                    xx: -p0,
                    xy: 0.0,
                    yy: -p0,
                };
                if kind == WallKind::Repulsive {
                    // The repulsive wall's own stress is -p(rho0) I: impose that constant.
                    let pw = sys.cfg.eos.pressure(
                        sys.cfg.scene.rho0,
                        sys.cfg.sound_speed().powi(2),
                        sys.cfg.scene.rho0,
                    );
                    let sw = move |_: f64, _: f64| Stress {
                        xx: -pw,
                        xy: 0.0,
                        yy: -pw,
                    };
                    let pf = move |_: f64, _: f64| pw;
                    sys.evaluate_imposed(&Imposed {
                        pressure: Some(&pf),
                        stress: Some(&sw),
                    });
                } else {
                    sys.evaluate_imposed(&Imposed {
                        pressure: Some(&p),
                        stress: Some(&s),
                    });
                }
                let name = format!("{scheme}, {kind}, {layout:?}");
                let scale = p0.max(1e-2) / (sys.cfg.scene.rho0 * sys.cfg.h());
                let worst = sys
                    .stress_divergence()
                    .iter()
                    .map(|a| a[0].abs().max(a[1].abs()) / scale)
                    .fold(0.0, f64::max);
                if scheme == Scheme::Sph {
                    // Eq. 14's symmetric form does not vanish on a disordered support.
                    if disordered(&layout) {
                        assert!(worst >= INEXACT, "{name}: SPH exact? {worst:e}");
                    }
                } else {
                    assert!(worst <= EXACT, "{name}: div of a constant {worst:e}");
                }
            }
        }
    }
}

#[test]
fn near_wall_velocity_gradients_of_a_field_vanishing_on_the_walls() {
    // v = c d(y): linear within the support of every row farther than the support from the
    // mid-plane, continued through the wall by repulsive particles at rest on the plane and by
    // Morris's extrapolation.
    for layout in layouts() {
        for kind in [WallKind::Repulsive, WallKind::Morris] {
            for scheme in [Scheme::Fpm, Scheme::Kgc, Scheme::Sph] {
                let sys = System::new(config(layout, scheme, kind)).unwrap();
                let (c1, c2) = (3e-2, -1e-2);
                let sys = with_velocity(sys, |_, y| {
                    let d = y.min(1e-3 - y);
                    (c1 * d, c2 * d)
                });
                let mut w = Worst::default();
                // Every row that sees a wall (the walls that are rows included); Morris rows
                // where the cap on beta bends the extrapolation are left out.
                for i in 0..sys.n_rows() {
                    let y = sys.p.y[i];
                    if !sees_wall(&sys, i) || (kind == WallKind::Morris && capped(&sys, i)) {
                        continue;
                    }
                    let s = if y < 0.5e-3 { 1.0 } else { -1.0 };
                    let g = [[0.0, s * c1], [0.0, s * c2]];
                    w.add(grad_err(&sys, i, g, c1.abs()));
                }
                let name = format!("{scheme}, {kind}, {layout:?}");
                assert!(w.rows >= 30, "{name}: only {} near-wall rows", w.rows);
                if scheme == Scheme::Sph {
                    if disordered(&layout) {
                        assert!(
                            w.err >= INEXACT,
                            "{name}: SPH exact near the wall? {:e}",
                            w.err
                        );
                    }
                } else {
                    assert!(
                        w.err <= EXACT,
                        "{name}: near-wall gradient error {:e}",
                        w.err
                    );
                }
            }
        }
    }
}

/// Does any Morris boundary particle that row i sees have its beta capped?
fn capped(sys: &System, i: usize) -> bool {
    let WallTreatment::Morris(m) = sys.cfg.wall.treatment else {
        return false;
    };
    let (_, walls) = sys.nl.row_split(i);
    walls.into_iter().any(|e| {
        let j = sys.nl.j()[e] as usize;
        let di = d_wall(sys, sys.p.y[i]);
        di <= 0.0 || 1.0 + sys.p.wall_depth[j] / di >= m.beta_max
    })
}

#[test]
fn interior_stress_divergence_of_a_linear_field() {
    for layout in layouts() {
        for scheme in Scheme::ALL.iter().copied() {
            let mut sys = System::new(config(layout, scheme, WallKind::Repulsive)).unwrap();
            let dx = sys.cfg.scene.dx();
            // sigma_xx, sigma_xy, sigma_yy linear: div sigma = (a1 + b2, a2 + b3) with
            // sigma_xx = 3 + a1 x + c1 y, sigma_xy = 1 + a2 x + b2 y, sigma_yy = -2 + a3 x + b3 y.
            let (a1, c1, a2, b2, a3, b3) =
                (0.5 / dx, -0.3 / dx, 0.2 / dx, 0.8 / dx, -0.6 / dx, 0.1 / dx);
            let s = move |x: f64, y: f64| Stress {
                xx: 3.0 + a1 * x + c1 * y,
                xy: 1.0 + a2 * x + b2 * y,
                yy: -2.0 + a3 * x + b3 * y,
            };
            sys.evaluate_imposed(&Imposed {
                pressure: None,
                stress: Some(&s),
            });
            let rho0 = sys.cfg.scene.rho0;
            let want = [(a1 + b2) / rho0, (a2 + b3) / rho0];
            let scale = (a1.abs() + b2.abs() + a2.abs() + b3.abs()) / rho0;
            let mut w = Worst::default();
            for i in 0..sys.p.n_fluid {
                if seam_free(&sys, i) && !sees_wall(&sys, i) {
                    let a = sys.stress_divergence()[i];
                    w.add((a[0] - want[0]).abs().max((a[1] - want[1]).abs()) / scale);
                }
            }
            let name = format!("{scheme}, {layout:?}");
            assert!(w.rows > 200, "{name}: only {} interior rows", w.rows);
            match (scheme, disordered(&layout)) {
                (Scheme::Fpm | Scheme::Kgc, _) | (Scheme::Cspm, false) => {
                    assert!(w.err <= EXACT, "{name}: div sigma error {:e}", w.err)
                }
                (_, true) => assert!(w.err >= INEXACT, "{name}: exact? {:e}", w.err),
                (Scheme::Sph, false) => {}
            }
        }
    }
}

#[test]
fn near_wall_stress_divergence_of_the_field_each_wall_presents() {
    for layout in layouts() {
        for scheme in [Scheme::Fpm, Scheme::Kgc] {
            // Repulsive walls at rest show -p(rho0) I: sigma = -p(rho0) I + K d(y).
            let mut sys = System::new(config(layout, scheme, WallKind::Repulsive)).unwrap();
            let c2 = sys.cfg.sound_speed().powi(2);
            let rho0 = sys.cfg.scene.rho0;
            let pw = sys.cfg.eos.pressure(rho0, c2, rho0);
            let k = [2e3, -1e3, 5e2];
            let s = move |_: f64, y: f64| {
                let d = y.min(1e-3 - y);
                Stress {
                    xx: -pw + k[0] * d,
                    xy: k[1] * d,
                    yy: -pw + k[2] * d,
                }
            };
            sys.evaluate_imposed(&Imposed {
                pressure: None,
                stress: Some(&s),
            });
            let scale = (k[1].abs() + k[2].abs()) / rho0;
            let mut w = Worst::default();
            let reach = 2.0 * sys.kappa() * sys.cfg.h();
            for i in 0..sys.p.n_fluid {
                let y = sys.p.y[i];
                if sees_wall(&sys, i) && d_wall(&sys, y) < reach {
                    let sgn = if y < 0.5e-3 { 1.0 } else { -1.0 };
                    let want = [sgn * k[1] / rho0, sgn * k[2] / rho0];
                    let a = sys.stress_divergence()[i];
                    w.add((a[0] - want[0]).abs().max((a[1] - want[1]).abs()) / scale);
                }
            }
            let name = format!("{scheme}, repulsive, {layout:?}");
            assert!(w.rows >= 40, "{name}: only {} rows", w.rows);
            assert!(
                w.err <= EXACT,
                "{name}: near-wall div sigma error {:e}",
                w.err
            );

            // Adami walls extrapolate p with the body-force term: p = p0 + rho0 F x is in
            // equilibrium with F, and div sigma / rho = -grad p / rho0 = (-F, 0) exactly.
            let mut sys = System::new(config(layout, scheme, WallKind::Adami)).unwrap();
            let f = sys.cfg.scene.body_force;
            let (p0, rho0) = (50.0, sys.cfg.scene.rho0);
            let pr = move |x: f64, _: f64| p0 + rho0 * f * x;
            let st = move |x: f64, y: f64| {
                let p = pr(x, y);
                Stress {
                    xx: -p,
                    xy: 0.0,
                    yy: -p,
                }
            };
            sys.evaluate_imposed(&Imposed {
                pressure: Some(&pr),
                stress: Some(&st),
            });
            let mut w = Worst::default();
            for i in 0..sys.p.n_fluid {
                // The wall particles' own sums must not cross the seam either: their pressure
                // extrapolates p with the minimum-image x_w - x_f.
                let (_, walls) = sys.nl.row_split(i);
                let walls_seam_free = walls
                    .into_iter()
                    .all(|e| seam_free(&sys, sys.nl.j()[e] as usize));
                if sees_wall(&sys, i) && seam_free(&sys, i) && walls_seam_free {
                    let a = sys.stress_divergence()[i];
                    w.add((a[0] + f).abs().max(a[1].abs()) / f);
                }
            }
            let name = format!("{scheme}, adami, {layout:?}");
            assert!(w.rows >= 30, "{name}: only {} rows", w.rows);
            assert!(w.err <= 1e-8, "{name}: near-wall -grad p error {:e}", w.err);
        }
    }
}

#[test]
fn density_summation_values() {
    // FPM's value operator reproduces a linear density field at every row whose support holds
    // fluid only (the walls keep rho0); CSPM's normalised sum reproduces a constant at every
    // row, next to the walls too; plain summation (SPH, KGC) misses the truncated support.
    for layout in layouts() {
        for scheme in Scheme::ALL.iter().copied() {
            let mut cfg = config(layout, scheme, WallKind::Repulsive);
            cfg.density = DensityModel::Summation;
            let mut sys = System::new(cfg).unwrap();
            let rho0 = sys.cfg.scene.rho0;
            let dx = sys.cfg.scene.dx();
            let field = |_: f64, y: f64| rho0 * (1.0 + 0.02 * y / dx);
            let nf = sys.p.n_fluid;
            let mut want = vec![rho0; nf];
            if scheme == Scheme::Fpm {
                for (i, w) in want.iter_mut().enumerate() {
                    let vol = sys.p.mass[i] / sys.p.rho[i];
                    *w = field(sys.p.x[i], sys.p.y[i]);
                    sys.p.rho[i] = *w;
                    sys.p.mass[i] = *w * vol;
                }
            }
            sys.evaluate();
            let (mut interior, mut near) = (Worst::default(), Worst::default());
            for (i, &w) in want.iter().enumerate() {
                let e = (sys.p.rho[i] - w).abs() / w;
                if sees_wall(&sys, i) {
                    near.add(e);
                } else {
                    interior.add(e);
                }
            }
            let name = format!("{scheme}, {layout:?}");
            match scheme {
                Scheme::Fpm => assert!(interior.err <= EXACT, "{name}: {:e}", interior.err),
                Scheme::Cspm => {
                    assert!(
                        interior.err.max(near.err) <= EXACT,
                        "{name}: {near:?} {interior:?}"
                    )
                }
                Scheme::Sph | Scheme::Kgc => {
                    assert!(
                        near.err >= INEXACT,
                        "{name}: plain sum exact near walls? {near:?}"
                    )
                }
            }
        }
    }
}

/// A deterministic noise value in [-1, 1] from a position.
fn noise(x: f64, y: f64) -> f64 {
    let h = (x.to_bits() ^ y.to_bits().rotate_left(17)).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    (h >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

/// The fluid's total momentum rate from pass 2, sum_i m_i (div sigma / rho)_i, and the sum of
/// its terms' magnitudes, for a noisy stress field that vanishes within `margin` of the walls
/// (so that no wall contributes: the offset EOS makes the walls' own stress 0 at rest).
fn momentum_balance(layout: Layout, scheme: Scheme, margin: f64) -> (f64, f64) {
    let mut cfg = config(layout, scheme, WallKind::Repulsive);
    cfg.eos = sph_core::physics::eos::Eos::Offset;
    let mut sys = System::new(cfg).unwrap();
    let s = move |x: f64, y: f64| {
        if y.min(1e-3 - y) < margin {
            Stress::default()
        } else {
            Stress {
                xx: noise(x, y),
                xy: noise(y, x),
                yy: noise(x + y, x - y),
            }
        }
    };
    let p0 = |_: f64, _: f64| 0.0;
    sys.evaluate_imposed(&Imposed {
        pressure: Some(&p0),
        stress: Some(&s),
    });
    let (mut total, mut size) = ([0.0; 2], 0.0);
    for i in 0..sys.p.n_fluid {
        let a = sys.stress_divergence()[i];
        let m = sys.p.mass[i];
        total[0] += m * a[0];
        total[1] += m * a[1];
        size += m * a[0].hypot(a[1]);
    }
    (total[0].hypot(total[1]), size)
}

#[test]
fn conservation_of_momentum_by_scheme() {
    // SPH's eq. 14 is antisymmetric in i and j: the internal forces cancel to rounding on any
    // layout. The corrected schemes apply row i's own operator: they cancel only where the
    // operator is the same on both sides of every pair (the lattice interior), and not on a
    // disordered layout.
    let h = RunConfig::default().h();
    for layout in layouts() {
        for scheme in Scheme::ALL.iter().copied() {
            let (net, size) = momentum_balance(layout, scheme, 6.0 * h);
            let rel = net / size;
            let name = format!("{scheme}, {layout:?}");
            if scheme == Scheme::Sph || !disordered(&layout) {
                assert!(rel <= 1e-12, "{name}: net force {rel:e} of the total");
            } else {
                assert!(rel >= 1e-4, "{name}: momentum conserved? {rel:e}");
            }
        }
    }
}
