//! The transport-velocity formulation (Adami, Hu & Adams 2013): on a uniform lattice the
//! transport velocity is the velocity (with the wall rows or without walls), from disorder it
//! pushes the particles towards a uniform distribution, its extra stress keeps the momentum of
//! a periodic box, and it is refused where the walls leave the kernel's support one-sided.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sph_core::diagnostics::sample;
use sph_core::run::{run, Schedule};
use sph_core::scene::{Layout, SceneKind};
use sph_core::system::Health;
use sph_core::terms::{TransportVelocity, Xsph};
use sph_core::wall::{WallKind, WallTreatment};
use sph_core::{RunConfig, Scheme, System};

const PB: TransportVelocity = TransportVelocity { pb: 1.0 };

fn channel(layout: Layout) -> RunConfig {
    let mut cfg = RunConfig {
        layout,
        scheme: Scheme::Fpm,
        transport_velocity: PB,
        ..RunConfig::default()
    };
    cfg.wall = cfg.wall.with_kind(WallKind::Morris);
    if let WallTreatment::Morris(m) = &mut cfg.wall.treatment {
        m.beta_max = 10.0;
    }
    cfg
}

fn periodic(kind: SceneKind, layout: Layout) -> RunConfig {
    RunConfig {
        layout,
        scheme: Scheme::Fpm,
        transport_velocity: PB,
        ..RunConfig::default().with_scene(kind)
    }
}

/// max_i |dt b_i| / s_i, where s_i = dt (p_b / m_i) sum_j (V_i^2 + V_j^2) |grad_i W_ij| is the
/// push the same neighbours would give if none of them cancelled another.
fn imbalance(sys: &mut System) -> f64 {
    let (dvx, dvy) = sys.position_velocity().expect("a transport velocity");
    let (p, nl, pairs) = (&sys.p, &sys.nl, &sys.pairs);
    let c = sys.cfg.sound_speed();
    let pb = sys.cfg.transport_velocity.pb * sys.cfg.scene.rho0 * c * c;
    let vol = |j: usize| p.mass[j] / p.rho[j];
    let mut worst = 0.0_f64;
    for i in 0..p.n_fluid {
        let mut s = 0.0;
        for e in nl.row(i) {
            let j = nl.j()[e] as usize;
            let r = pairs.dx[e].hypot(pairs.dy[e]);
            s += (vol(i) * vol(i) + vol(j) * vol(j)) * pairs.f[e].abs() * r;
        }
        let s = sys.cfg.dt * pb / p.mass[i] * s;
        assert!(s > 0.0, "particle {i} has no neighbours");
        worst = worst.max(dvx[i].hypot(dvy[i]) / s);
    }
    worst
}

#[test]
fn the_transport_velocity_is_the_velocity_on_a_uniform_lattice() {
    let jitter = Layout::Jittered {
        amplitude: 0.1,
        seed: 1,
    };
    for (name, lattice, jittered) in [
        (
            "channel, Morris rows",
            channel(Layout::Lattice),
            channel(jitter),
        ),
        (
            "Kolmogorov flow",
            periodic(SceneKind::Kolmogorov, Layout::Lattice),
            periodic(SceneKind::Kolmogorov, jitter),
        ),
        (
            "Taylor-Green vortex",
            periodic(SceneKind::TaylorGreen, Layout::Lattice),
            periodic(SceneKind::TaylorGreen, jitter),
        ),
    ] {
        // Measured: 2.2e-15 to 3.4e-15 on the lattices (rounding), 0.13-0.14 from the jitter.
        let on_lattice = imbalance(&mut System::new(lattice).unwrap());
        let off_lattice = imbalance(&mut System::new(jittered).unwrap());
        assert!(on_lattice < 1e-12, "{name}, lattice: {on_lattice:.3e}");
        assert!(
            off_lattice > 0.05,
            "{name}, jitter 0.1 dx: {off_lattice:.3e}"
        );
    }
}

#[test]
fn from_disorder_the_transport_velocity_restores_a_uniform_distribution() {
    let jitter = Layout::Jittered {
        amplitude: 0.3,
        seed: 2,
    };
    let after = |pb: f64| {
        let mut cfg = periodic(SceneKind::Kolmogorov, jitter);
        cfg.transport_velocity.pb = pb;
        let mut sys = System::new(cfg).unwrap();
        let s0 = sample(&sys);
        let end = run(&mut sys, &Schedule::new(cfg.dt, 0.2, 0.2, &[]), &mut []);
        assert_eq!(end.health, Health::Ok, "p_b {pb}: {end:?}");
        assert!(s0.m1_mean > 0.09 && s0.disorder > 0.13, "{s0:?}");
        sample(&sys)
    };
    // 2000 steps of 1e-4 s. Measured: without it the first-order residual stays at 0.096 and
    // the nearest-neighbour spread at 0.137 dx; with p_b = rho0 c^2 they fall to 0.0037 and
    // 0.047 dx.
    let (plain, tvf) = (after(0.0), after(1.0));
    assert!(plain.m1_mean > 0.09 && plain.disorder > 0.13, "{plain:?}");
    assert!(
        tvf.m1_mean < 0.01,
        "first-order residual {:.3e}",
        tvf.m1_mean
    );
    assert!(
        tvf.disorder < 0.07,
        "nearest-neighbour spread {:.3}",
        tvf.disorder
    );
}

#[test]
fn the_extra_stress_keeps_the_momentum_of_a_periodic_box() {
    let cfg = periodic(
        SceneKind::Kolmogorov,
        Layout::Jittered {
            amplitude: 0.3,
            seed: 3,
        },
    );
    let accel = |pb: f64| {
        let mut c = cfg;
        c.transport_velocity.pb = pb;
        let mut sys = System::new(c).unwrap();
        let nf = sys.p.n_fluid;
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let v0 = sys.cfg.scene.v0();
        for i in 0..nf {
            sys.p.vx[i] = v0 * rng.random_range(-1.0..1.0);
            sys.p.vy[i] = v0 * rng.random_range(-1.0..1.0);
        }
        let (ax, ay, _) = sys.evaluate_rates();
        (ax, ay, sys.p.mass[..nf].to_vec())
    };
    let ((ax0, ay0, m), (ax1, ay1, _)) = (accel(0.0), accel(1.0));
    let (mut px, mut py, mut size) = (0.0, 0.0, 0.0);
    for i in 0..m.len() {
        let (dx, dy) = (ax1[i] - ax0[i], ay1[i] - ay0[i]);
        px += m[i] * dx;
        py += m[i] * dy;
        size += m[i] * dx.hypot(dy);
    }
    // Pair terms antisymmetric in i and j: measured 1.2e-16 of the term's size.
    assert!(size > 0.0);
    assert!(
        px.hypot(py) < 1e-12 * size,
        "net {:.3e} of {size:.3e}",
        px.hypot(py)
    );
}

#[test]
fn it_is_refused_where_the_walls_leave_the_support_one_sided() {
    let mut cfg = channel(Layout::Lattice);
    cfg.wall = cfg.wall.with_kind(WallKind::Repulsive);
    let err = System::new(cfg)
        .err()
        .expect("refused with the repulsive row");
    assert_eq!(err.field, "transport_velocity");
    assert!(err.allowed.contains("morris"), "{}", err.allowed);
    let mut cfg = channel(Layout::Lattice);
    cfg.xsph = Xsph { eps: 0.3 };
    let err = System::new(cfg).err().expect("refused with XSPH");
    assert_eq!(err.field, "transport_velocity");
    let mut cfg = channel(Layout::Lattice);
    cfg.transport_velocity.pb = -1.0;
    assert_eq!(System::new(cfg).err().unwrap().field, "transport_velocity");
    cfg.wall = cfg.wall.with_kind(WallKind::Adami);
    cfg.transport_velocity.pb = 1.0;
    assert!(System::new(cfg).is_ok());
}
