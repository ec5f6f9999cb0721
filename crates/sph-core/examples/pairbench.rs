//! Time of the pair pass alone on the fig3 case at rest: `pairbench [steps]`.
use sph_core::{RunConfig, System};
use std::time::Instant;
fn main() {
    let n: u32 = std::env::args()
        .nth(1)
        .map_or(20000, |s| s.parse().unwrap());
    let mut sys = System::new(RunConfig::default()).unwrap();
    sys.refresh_pairs();
    let t = Instant::now();
    for _ in 0..n {
        sys.refresh_pairs();
    }
    println!(
        "{:.2} us per pair pass",
        t.elapsed().as_secs_f64() / n as f64 * 1e6
    );
}
