//! The corrected schemes' pressure gradient in the conservative form of SPH (Monaghan 1992,
//! eq. 3.3; `pressure_gradient = "conservative"`): its pair forces are antisymmetric in i and j,
//! so on any distribution a doubly periodic box feels no net force from any pressure field,
//! which the scheme's own corrected gradient does not give; and it is that very sum, checked
//! against a brute-force one over all pairs.

use sph_core::pipeline::Imposed;
use sph_core::scene::{Layout, SceneKind};
use sph_core::terms::PressureGradient;
use sph_core::{RunConfig, Scheme, System};

/// A smooth but irregular pressure field (Pa).
fn pressure(x: f64, y: f64) -> f64 {
    1.0 + 0.3 * (7.1 * x + 2.3).sin() * (5.3 * y - 0.7).cos() + 0.2 * (13.0 * x * y).sin()
}

/// FPM in the Taylor-Green box from a 0.3 dx jitter, at rest, with the pressure imposed.
fn at_rest(form: PressureGradient) -> System {
    let mut sys = System::new(RunConfig {
        scheme: Scheme::Fpm,
        layout: Layout::Jittered {
            amplitude: 0.3,
            seed: 7,
        },
        pressure_gradient: form,
        ..RunConfig::default().with_scene(SceneKind::TaylorGreen)
    })
    .unwrap();
    let nf = sys.p.n_fluid;
    sys.p.vx[..nf].fill(0.0);
    sys.p.vy[..nf].fill(0.0);
    sys.evaluate_imposed(&Imposed {
        pressure: Some(&pressure),
        stress: None,
    });
    sys
}

/// sum_i m_i a_i over the fluid, and the scale sum_i m_i |a_i| it is measured against.
fn net_force(sys: &System) -> ([f64; 2], f64) {
    let (mut net, mut scale) = ([0.0; 2], 0.0);
    for (i, a) in sys.stress_divergence().iter().enumerate() {
        let m = sys.p.mass[i];
        net[0] += m * a[0];
        net[1] += m * a[1];
        scale += m * a[0].hypot(a[1]);
    }
    (net, scale)
}

#[test]
fn the_conservative_pressure_gradient_exerts_no_net_force_in_a_periodic_box() {
    let (net, scale) = net_force(&at_rest(PressureGradient::Conservative));
    let rel = net[0].hypot(net[1]) / scale;
    // Pairwise antisymmetric: what is left is rounding (measured: 1.1e-17).
    assert!(
        rel < 1e-12,
        "conservative: net force {net:?}, {rel:e} of the scale"
    );
    // FPM's own corrected gradient is consistent, not antisymmetric: on the jittered particles
    // its forces do not cancel (measured: 1.3e-3 of the scale).
    let (net, scale) = net_force(&at_rest(PressureGradient::Scheme));
    let rel = net[0].hypot(net[1]) / scale;
    assert!(
        rel > 1e-4,
        "FPM's own gradient: net force {net:?}, {rel:e} of the scale"
    );
}

#[test]
fn the_conservative_pressure_gradient_is_monaghans_pair_sum() {
    let sys = at_rest(PressureGradient::Conservative);
    let (nf, n) = (sys.p.n_fluid, sys.p.len());
    let p = &sys.p;
    let reach = sys.kappa();
    let mut worst: f64 = 0.0;
    for i in 0..nf {
        let (pi, ri) = (pressure(p.x[i], p.y[i]), p.rho[i]);
        let mut a = [0.0; 2];
        for j in 0..n {
            let (dx, dy) = (
                sys.domain.wrap_dx(p.x[i] - p.x[j]),
                sys.domain.wrap_dy(p.y[i] - p.y[j]),
            );
            let (r, h) = (dx.hypot(dy), 0.5 * (p.h[i] + p.h[j]));
            if j == i || r >= reach * h {
                continue;
            }
            let (_, f) = sys.kernel_pair(r, h);
            let (pj, rj) = (pressure(p.x[j], p.y[j]), p.rho[j]);
            let t = p.mass[j] * (pi / (ri * ri) + pj / (rj * rj)) * f;
            a[0] -= t * dx;
            a[1] -= t * dy;
        }
        let got = sys.stress_divergence()[i];
        let scale = a[0].hypot(a[1]).max(1e-30);
        worst = worst.max((got[0] - a[0]).hypot(got[1] - a[1]) / scale);
    }
    assert!(worst < 1e-9, "against the brute-force sum: {worst:e}");
}

#[test]
fn conventional_sph_refuses_the_option_it_already_is() {
    let e = RunConfig {
        pressure_gradient: PressureGradient::Conservative,
        ..RunConfig::default()
    }
    .validate()
    .unwrap_err();
    assert_eq!(e.field, "pressure_gradient");
    // The paper's default writes nothing, so every record reads as before.
    let v = serde_json::to_value(RunConfig::default()).unwrap();
    assert!(v.get("pressure_gradient").is_none());
    let fpm = RunConfig {
        scheme: Scheme::Fpm,
        pressure_gradient: PressureGradient::Conservative,
        ..RunConfig::default()
    };
    let v = serde_json::to_value(fpm).unwrap();
    assert_eq!(v["pressure_gradient"], "conservative");
    assert_eq!(serde_json::from_value::<RunConfig>(v).unwrap(), fpm);
}

#[test]
fn the_option_is_reached_by_its_path_though_its_default_is_not_written() {
    use sph_experiments::setup::resolve::{resolve, Override};
    let r = resolve(
        RunConfig::default(),
        &[
            Override::new("scheme", "fpm"),
            Override::new("pressure_gradient", "conservative"),
        ],
    )
    .unwrap();
    assert_eq!(r.config.pressure_gradient, PressureGradient::Conservative);
    let e = resolve(
        RunConfig::default(),
        &[Override::new("pressure_gradient", "conservative")],
    )
    .unwrap_err();
    assert_eq!(e.field, "pressure_gradient");
}
