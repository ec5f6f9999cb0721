use sph_core::boundary::WallTreatment;
use sph_core::diagnostics::sample;
use sph_core::physics::eos::Eos;
use sph_core::{RunConfig, Scheme, System};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let scheme = if args.get(1).map(|s| s.as_str()) == Some("fpm") {
        Scheme::Fpm
    } else {
        Scheme::Sph
    };
    let wall = if args.get(2).map(|s| s.as_str()) == Some("morris") {
        WallTreatment::Morris
    } else {
        WallTreatment::Repulsive
    };
    let eos = if args.get(3).map(|s| s.as_str()) == Some("offset") {
        Eos::Offset
    } else {
        Eos::Linear
    };
    let t_end: f64 = args.get(4).map(|s| s.parse().unwrap()).unwrap_or(1.0);
    let mut cfg = RunConfig {
        scheme,
        eos,
        ..Default::default()
    };
    if let Ok(dt) = std::env::var("DT") {
        cfg.dt = dt.parse().unwrap();
    }
    if let Ok(c) = std::env::var("C") {
        cfg.sound_speed = Some(c.parse().unwrap());
    }
    cfg.wall.treatment = wall;
    if std::env::var("OWN").is_ok() {
        cfg.wall.stress = Some(sph_core::boundary::WallStress::Own);
    }
    if std::env::var("MIRROR").is_ok() {
        cfg.wall.stress = Some(sph_core::boundary::WallStress::Mirror);
    }
    let mut sys = System::new(cfg).unwrap();
    let n = (t_end / cfg.dt).round() as u64;
    let every = (0.1 / cfg.dt).round() as u64;
    let t0 = std::time::Instant::now();
    for s in 0..=n {
        if s % (every * 5) == 0 || s == 100 || s == 1000 {
            let smp = sample(&sys);
            println!("t={:.3} linf={:.4} rms={:.4} vmax={:.6e} vy={:.3e} rho=[{:.4},{:.4}] dis={:.4} nnmin={:.3} cond={:.2} fb={} {:?}", smp.t, smp.linf_rel, smp.rms_rel, smp.vmax, smp.vy_rms_rel, smp.rho_min, smp.rho_max, smp.disorder, smp.nn_min_rel, smp.fpm_cond_max, smp.fpm_fallbacks, sys.health);
        }
        if s < n {
            sys.advance();
        }
        if sys.health != sph_core::system::Health::Ok {
            println!("unhealthy {:?} at {}", sys.health, sys.time());
            break;
        }
    }
    let el = t0.elapsed().as_secs_f64();
    println!(
        "wall {:.2}s  {:.2} M particle-steps/s, builds {}, entries {}",
        el,
        sys.step as f64 * sys.p.n_fluid as f64 / el / 1e6,
        sys.counters.neighbour_builds,
        sys.nl.n_entries()
    );
}
