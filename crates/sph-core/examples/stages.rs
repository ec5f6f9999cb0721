//! Time per step of the stages of the fig3 case: `stages [sph|cspm|kgc|fpm] [steps]`.
//! Interleaves the measurements, best of five rounds, so that a machine whose speed drifts
//! still gives comparable figures.
use sph_core::{RunConfig, Scheme, System};
use std::time::Instant;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let scheme: Scheme = a.get(1).map_or(Scheme::Sph, |s| s.parse().unwrap());
    let n: u32 = a.get(2).map_or(5000, |s| s.parse().unwrap());
    let mut sys = System::new(RunConfig {
        scheme,
        ..Default::default()
    })
    .unwrap();
    for _ in 0..2000 {
        sys.advance();
    }
    let mut best = [f64::INFINITY; 3];
    for _ in 0..5 {
        let t = Instant::now();
        for _ in 0..n {
            sys.refresh_pairs();
        }
        best[0] = best[0].min(t.elapsed().as_secs_f64() / n as f64);
        let t = Instant::now();
        for _ in 0..n {
            sys.evaluate();
        }
        best[1] = best[1].min(t.elapsed().as_secs_f64() / n as f64);
        let mut s2 = System::new(sys.cfg).unwrap();
        let t = Instant::now();
        for _ in 0..n {
            s2.advance();
        }
        best[2] = best[2].min(t.elapsed().as_secs_f64() / n as f64);
    }
    let us = |s: f64| s * 1e6;
    println!(
        "{scheme}: pair pass {:.1} us, rates {:.1} us, rest of the step {:.1} us, step {:.1} us ({:.2} M particle-steps/s)",
        us(best[0]),
        us(best[1] - best[0]),
        us(best[2] - best[1]),
        us(best[2]),
        sys.p.n_fluid as f64 / best[2] / 1e6
    );
    println!(
        "  {} entries, {} slots; pair pass {:.2} ns/slot",
        sys.nl.n_entries(),
        sys.nl.n_slots(),
        best[0] * 1e9 / sys.nl.n_slots() as f64
    );
}
