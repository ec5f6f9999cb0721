use sph_core::scene::Layout;
use sph_core::{RunConfig, Scheme, System};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let wall = args.get(1).map(|s| s.as_str()).unwrap_or("repulsive");
    let mut cfg = RunConfig {
        scheme: Scheme::Fpm,
        layout: Layout::mesh(0),
        ..RunConfig::default()
    };
    if wall == "morris" {
        cfg.wall.treatment = sph_core::boundary::WallTreatment::Morris;
    }
    let mut sys = System::new(cfg).unwrap();
    let dx = cfg.scene.dx();
    let v0 = cfg.scene.v0();
    let t_end: f64 = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(17.0);
    let steps = (t_end / cfg.dt).round() as u64;
    for k in 0..steps {
        sys.advance();
        if (k + 1) % 5000 == 0 || ((k + 1) as f64 * cfg.dt > t_end - 2.0 && (k + 1) % 1000 == 0) {
            let p = &sys.p;
            let t = sys.time();
            // worst particle
            let (mut wi, mut we) = (0, 0.0);
            for i in 0..p.n_fluid {
                let e = (p.vx[i] - cfg.scene.vx(p.y[i], t)).abs() / v0;
                if e > we {
                    we = e;
                    wi = i;
                }
            }
            // nearest neighbour pair
            let (mut a, mut b, mut dmin) = (0, 0, f64::INFINITY);
            for i in 0..p.n_fluid {
                for j in 0..i {
                    let mut ddx = (p.x[i] - p.x[j]).abs();
                    if ddx > 0.5 * cfg.scene.width {
                        ddx = cfg.scene.width - ddx;
                    }
                    let d = ddx.hypot(p.y[i] - p.y[j]);
                    if d < dmin {
                        dmin = d;
                        a = i;
                        b = j;
                    }
                }
            }
            println!("t {t:.1} worst {wi} err {:.2}% y {:.3}dx vy {:.4}v0 rho {:.3} | nn pair {a},{b} d {:.3}dx ya {:.3} yb {:.3} | cond {:.2}",
                100.0*we, p.y[wi]/dx, p.vy[wi]/v0, p.rho[wi], dmin/dx, p.y[a]/dx, p.y[b]/dx, sys.fpm_cond[wi]);
        }
    }
}
