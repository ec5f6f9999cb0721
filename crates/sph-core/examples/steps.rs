//! Raw steps of the fig3 case, for profiling (`perf record`): `steps [sph|fpm] [N]`; SKIN=<h units> overrides the skin.
use sph_core::{RunConfig, Scheme, System};
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let scheme = if a.get(1).map(|s| s.as_str()) == Some("fpm") {
        Scheme::Fpm
    } else {
        Scheme::Sph
    };
    let n: u64 = a.get(2).map(|s| s.parse().unwrap()).unwrap_or(20000);
    let skin: f64 = std::env::var("SKIN")
        .ok()
        .map(|s| s.parse().unwrap())
        .unwrap_or(RunConfig::default().skin_ratio);
    let mut sys = System::new(RunConfig {
        scheme,
        skin_ratio: skin,
        ..Default::default()
    })
    .unwrap();
    let t0 = std::time::Instant::now();
    for _ in 0..n {
        sys.advance();
    }
    let el = t0.elapsed().as_secs_f64();
    println!(
        "{:?}: {:.3} M particle-steps/s, {:.1} pairs/step, builds {}",
        scheme,
        n as f64 * sys.p.n_fluid as f64 / el / 1e6,
        sys.counters.pair_evals as f64 / n as f64,
        sys.counters.neighbour_builds
    );
}
