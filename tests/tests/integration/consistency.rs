//! Particle consistency (paper eq. 6, 8 and 18-22): FPM reproduces a linear field and its
//! gradient on any particle distribution, at interior and near-wall particles, for both wall
//! treatments; the plain SPH sums do not.
//!
//! The periodic seam: x is stored in [0, width), so a field linear in the stored x jumps by
//! b * width across x = 0 / width. A particle whose kernel reaches across the seam sees that
//! jump, and no first-order scheme can (or should) reproduce a discontinuous field there.
//! So the tests use two fields, both evaluated at ALL particles (fluid and wall):
//! - f = a + c y, continuous across the seam: checked at every row, seam rows included;
//! - f = a + b x + c y: checked only at rows none of whose listed neighbours is a periodic
//!   image (raw |x_i - x_j| <= width / 2 for every entry of the row, the skin included), so that
//!   every contribution to the sums sees the field as linear. That leaves about 3/4 of the
//!   columns, near-wall rows among them; the test asserts that such rows exist in each group.

use sph_core::boundary::WallTreatment;
use sph_core::kernel::KernelKind;
use sph_core::scene::Layout;
use sph_core::{RunConfig, Scheme, System};
use sph_tests::near_wall;

/// FPM tolerance relative to the field's scale. The scaled moment matrices have condition
/// numbers below ~1e2 on these layouts and the sums run over ~30 terms of size <= the field's
/// maximum, so rounding leaves errors ~1e-14 (observed); 1e-10 allows for the worst row while
/// any genuine consistency defect (a missing self term, a wrong sign in x_j - x_i, a wall
/// particle left out) shows at 1e-3 or more.
const FPM_TOL: f64 = 1e-10;
/// SPH must be at least this wrong near a wall on a jittered lattice: its zeroth moment
/// sum W V misses the truncated part of the kernel (~0.3 with one wall row) and its gradient
/// sum carries a * sum grad W V, O(jitter / h); observed >= 7e-2 (value) and >= 5 (gradient).
const SPH_MIN_ERR: f64 = 1e-3;

#[derive(Default, Debug)]
struct Errors {
    rows: usize,
    value: f64,
    grad: f64,
}

impl Errors {
    fn add(&mut self, value: f64, grad: f64) {
        self.rows += 1;
        // NaN (a singular FPM matrix) must fail: max() would drop it.
        self.value = if value.is_nan() {
            f64::INFINITY
        } else {
            self.value.max(value)
        };
        self.grad = if grad.is_nan() {
            f64::INFINITY
        } else {
            self.grad.max(grad)
        };
    }
}

/// Interior fluid rows, near-wall fluid rows (within 2h of a wall), wall rows.
#[derive(Default, Debug)]
struct Groups {
    interior: Errors,
    near_wall: Errors,
    wall: Errors,
}

struct Field {
    a: f64,
    b: f64,
    c: f64,
}

impl Field {
    fn at(&self, x: f64, y: f64) -> f64 {
        self.a + self.b * x + self.c * y
    }
}

/// Approximate `field` at every row with `scheme` and collect the relative errors by group;
/// `only_seam_free` restricts to rows that see no periodic image.
fn errors(sys: &System, field: &Field, scheme: Scheme, only_seam_free: bool) -> Groups {
    let p = &sys.p;
    let f: Vec<f64> = (0..p.len()).map(|i| field.at(p.x[i], p.y[i])).collect();
    let scale = f.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let gscale = field.b.hypot(field.c);
    let approx = sys.approximate(&f, scheme);
    assert_eq!(approx.len(), sys.n_rows());
    let reach = 2.0 * sys.cfg.h();
    let w = sys.domain.width;
    let mut g = Groups::default();
    for (i, &(v, fx, fy)) in approx.iter().enumerate() {
        let seam_free = sys
            .nl
            .neighbours(i)
            .iter()
            .all(|&j| (p.x[i] - p.x[j as usize]).abs() <= 0.5 * w);
        if only_seam_free && !seam_free {
            continue;
        }
        let ev = (v - f[i]).abs() / scale;
        let eg = (fx - field.b).hypot(fy - field.c) / gscale;
        let group = if i >= p.n_fluid {
            &mut g.wall
        } else if near_wall(p.y[i], reach, sys.domain.gap) {
            &mut g.near_wall
        } else {
            &mut g.interior
        };
        group.add(ev, eg);
    }
    g
}

fn layouts() -> Vec<Layout> {
    let mut v = vec![Layout::Lattice];
    for amplitude in [0.1, 0.2, 0.3] {
        for seed in [1, 2, 3] {
            v.push(Layout::Jittered { amplitude, seed });
        }
    }
    // The paper's irregular layout, two meshes.
    v.extend([Layout::mesh(0), Layout::mesh(1)]);
    v
}

fn systems() -> Vec<(String, System)> {
    let mut out = Vec::new();
    for treatment in [WallTreatment::Repulsive, WallTreatment::Morris] {
        for layout in layouts() {
            let mut cfg = RunConfig {
                layout,
                ..RunConfig::default()
            };
            cfg.wall.treatment = treatment;
            out.push((format!("{treatment:?}, {layout:?}"), cfg));
        }
        // Another kernel and another smoothing length: consistency must not depend on them.
        let mut cfg = RunConfig {
            layout: Layout::Jittered {
                amplitude: 0.3,
                seed: 4,
            },
            kernel: KernelKind::WendlandC2,
            h_ratio: 1.5,
            ..RunConfig::default()
        };
        cfg.wall.treatment = treatment;
        out.push((
            format!("{treatment:?}, Wendland C2, h = 1.5 dx, jitter 0.3"),
            cfg,
        ));
    }
    out.into_iter()
        .map(|(name, cfg)| {
            let mut sys = System::new(cfg).unwrap();
            sys.refresh_pairs();
            (name, sys)
        })
        .collect()
}

fn y_field(dx: f64) -> Field {
    Field {
        a: 1.5,
        b: 0.0,
        c: -1.3 / dx,
    }
}

fn xy_field(dx: f64) -> Field {
    Field {
        a: 1.5,
        b: 0.7 / dx,
        c: -1.3 / dx,
    }
}

fn assert_exact(name: &str, what: &str, e: &Errors) {
    assert!(
        e.value <= FPM_TOL,
        "{name}: FPM {what}: value error {:e} (relative) over {} rows",
        e.value,
        e.rows
    );
    assert!(
        e.grad <= FPM_TOL,
        "{name}: FPM {what}: gradient error {:e} (relative) over {} rows",
        e.grad,
        e.rows
    );
}

#[test]
fn fpm_reproduces_a_field_linear_in_y_everywhere() {
    for (name, sys) in systems() {
        let g = errors(&sys, &y_field(sys.cfg.scene.dx()), Scheme::Fpm, false);
        assert!(
            g.interior.rows > 0 && g.near_wall.rows > 0,
            "{name}: empty groups {g:?}"
        );
        assert_exact(&name, "interior rows", &g.interior);
        assert_exact(&name, "near-wall rows", &g.near_wall);
        // Repulsive wall particles are rows too (their own stress needs their sums).
        if sys.cfg.wall.treatment == WallTreatment::Repulsive {
            assert_eq!(g.wall.rows, sys.p.n_wall(), "{name}: wall rows");
            assert_exact(&name, "wall rows", &g.wall);
        } else {
            assert_eq!(g.wall.rows, 0, "{name}: Morris walls are not rows");
        }
    }
}

#[test]
fn fpm_reproduces_a_field_linear_in_x_and_y_away_from_the_seam() {
    for (name, sys) in systems() {
        let g = errors(&sys, &xy_field(sys.cfg.scene.dx()), Scheme::Fpm, true);
        // Enough rows survive the seam filter for the test to mean something.
        assert!(
            g.interior.rows > sys.p.n_fluid / 3,
            "{name}: only {} seam-free interior rows",
            g.interior.rows
        );
        assert!(
            g.near_wall.rows > 20,
            "{name}: only {} seam-free near-wall rows",
            g.near_wall.rows
        );
        assert_exact(&name, "interior rows", &g.interior);
        assert_exact(&name, "near-wall rows", &g.near_wall);
        if sys.cfg.wall.treatment == WallTreatment::Repulsive {
            assert!(g.wall.rows > 0, "{name}: no seam-free wall rows");
            assert_exact(&name, "wall rows", &g.wall);
        }
    }
}

#[test]
fn the_seam_filter_is_needed() {
    // Guard on the test design above: at a row that sees a periodic image the stored-x field
    // is discontinuous and FPM cannot reproduce it. If this ever passed with a tiny error the
    // filter above would be hiding nothing and the x-field check could cover all rows.
    let (name, sys) = systems().swap_remove(1);
    let all = errors(&sys, &xy_field(sys.cfg.scene.dx()), Scheme::Fpm, false);
    assert!(
        all.interior.value > 1e-2,
        "{name}: seam rows reproduced a discontinuous field? {all:?}"
    );
}

#[test]
fn plain_sph_sums_are_inconsistent_near_walls() {
    for (name, sys) in systems() {
        if sys.cfg.layout == Layout::Lattice {
            // A lattice with Morris's filled wall rows is nearly consistent (errors ~1e-3), so
            // the contrast is asserted on disordered layouts, where the paper's claim lives.
            continue;
        }
        let dx = sys.cfg.scene.dx();
        let fpm = errors(&sys, &y_field(dx), Scheme::Fpm, false);
        let sph = errors(&sys, &y_field(dx), Scheme::Sph, false);
        assert!(
            sph.near_wall.value > SPH_MIN_ERR,
            "{name}: SPH near-wall value error only {:e}",
            sph.near_wall.value
        );
        assert!(
            sph.near_wall.grad > SPH_MIN_ERR,
            "{name}: SPH near-wall gradient error only {:e}",
            sph.near_wall.grad
        );
        // Many orders of magnitude apart.
        assert!(
            sph.near_wall.value > 1e6 * fpm.near_wall.value,
            "{name}: SPH {:e} vs FPM {:e}",
            sph.near_wall.value,
            fpm.near_wall.value
        );
        assert!(
            sph.near_wall.grad > 1e6 * fpm.near_wall.grad,
            "{name}: SPH {:e} vs FPM {:e}",
            sph.near_wall.grad,
            fpm.near_wall.grad
        );
        // Disorder alone breaks SPH in the interior too (the paper's point), jitter >= 0.1 dx.
        assert!(
            sph.interior.grad > SPH_MIN_ERR,
            "{name}: SPH interior gradient error only {:e}",
            sph.interior.grad
        );
    }
}

#[test]
fn sph_sums_match_the_definition() {
    // approximate(Sph) is documented as the plain sums of eq. 6 and 8 with the self term:
    // recompute them for one row from the kernel itself.
    use sph_core::kernel::{CubicSpline, Kernel};
    let mut sys = System::new(sph_tests::jittered(0.3, 8)).unwrap();
    sys.refresh_pairs();
    let p = &sys.p;
    let f: Vec<f64> = (0..p.len())
        .map(|i| (p.y[i] / sys.cfg.scene.dx()).sin() + 2.0)
        .collect();
    let got = sys.approximate(&f, Scheme::Sph);
    for i in [0, 345, p.n_fluid - 1, p.n_fluid + 3] {
        let (mut v, mut gx, mut gy) = (0.0, 0.0, 0.0);
        for (j, fj) in f.iter().enumerate() {
            let dx = sys.domain.wrap_dx(p.x[i] - p.x[j]);
            let dy = p.y[i] - p.y[j];
            let r = dx.hypot(dy);
            let h = 0.5 * (p.h[i] + p.h[j]);
            let (w, fac) = CubicSpline.w_and_grad_factor(r, h);
            let vol = p.mass[j] / p.rho[j];
            v += fj * w * vol;
            gx += fj * dx * fac * vol;
            gy += fj * dy * fac * vol;
        }
        let (a, b, c) = got[i];
        // Same terms summed in a different order: agreement to ~1e-15 of the sums' size.
        assert!((a - v).abs() < 1e-12 * v.abs(), "row {i}: value {a} vs {v}");
        let gs = gx.hypot(gy).max(1.0 / sys.cfg.h());
        assert!(
            (b - gx).abs() < 1e-11 * gs && (c - gy).abs() < 1e-11 * gs,
            "row {i}: gradient ({b}, {c}) vs ({gx}, {gy})"
        );
    }
}
