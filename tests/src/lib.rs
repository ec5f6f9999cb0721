//! Shared helpers for the integration tests.

use sph_core::diagnostics::Sample;
use sph_core::scene::Layout;
use sph_core::RunConfig;

/// The paper's configuration on a jittered lattice.
pub fn jittered(amplitude: f64, seed: u64) -> RunConfig {
    RunConfig {
        layout: Layout::Jittered { amplitude, seed },
        ..RunConfig::default()
    }
}

/// Composite Simpson rule of `f` over `[a, b]` with `n` (even) intervals.
pub fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    assert!(
        n >= 2 && n.is_multiple_of(2),
        "Simpson needs an even number of intervals"
    );
    let step = (b - a) / n as f64;
    let mut s = f(a) + f(b);
    for k in 1..n {
        let x = a + k as f64 * step;
        s += if k % 2 == 1 { 4.0 * f(x) } else { 2.0 * f(x) };
    }
    s * step / 3.0
}

/// Every field of a diagnostic sample as raw bits, for bit-for-bit comparisons.
pub fn sample_bits(s: &Sample) -> Vec<u64> {
    vec![
        s.t.to_bits(),
        s.linf_rel.to_bits(),
        s.rms_rel.to_bits(),
        s.vmax.to_bits(),
        s.vy_rms_rel.to_bits(),
        s.rho_min.to_bits(),
        s.rho_max.to_bits(),
        s.disorder.to_bits(),
        s.nn_min_rel.to_bits(),
        s.cond_max.to_bits(),
        s.fallbacks,
    ]
}

/// A slice of floats as raw bits.
pub fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Is `y` within `reach` of either wall of a channel of height `gap`?
pub fn near_wall(y: f64, reach: f64, gap: f64) -> bool {
    y < reach || y > gap - reach
}

/// The state hash of the golden files ([`sph_core::particles::Particles::state_hash`]).
pub fn state_hash(p: &sph_core::particles::Particles) -> u64 {
    p.state_hash()
}

/// FNV-1a (64 bits) of the bytes of `files` read in turn, as the build script makes the
/// physics fingerprint of the golden files: 16 hex digits.
pub fn fnv_of_files(files: &[std::path::PathBuf]) -> String {
    let mut bytes = Vec::new();
    for f in files {
        bytes.extend(std::fs::read(f).unwrap_or_else(|e| panic!("{}: {e}", f.display())));
    }
    sph_experiments::records::fnv1a_hex(&bytes)
}

/// Run the ignored test `exact` of this test binary in a child process with `SPH_SIMD=simd`
/// and return the lines it printed from `prefix` on (the harness may print its own text before
/// a line).
pub fn child_lines(exact: &str, simd: &str, prefix: &str) -> Vec<String> {
    let exe = std::env::current_exe().unwrap();
    let out = std::process::Command::new(&exe)
        .args([
            "--ignored",
            "--exact",
            exact,
            "--nocapture",
            "--test-threads=1",
        ])
        .env("SPH_SIMD", simd)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{exact} with SPH_SIMD={simd}: child failed"
    );
    let text = String::from_utf8(out.stdout).unwrap();
    text.lines()
        .filter_map(|l| l.find(prefix).map(|k| l[k..].to_string()))
        .collect()
}

/// The state (positions, velocities, densities as raw bits) of `cfg` after `steps` steps on a
/// pool of `threads` threads; the run must be large enough to split its rows across them.
pub fn state_on_threads(cfg: RunConfig, threads: usize, steps: u64) -> Vec<u64> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut sys = sph_core::System::new(cfg).unwrap();
        assert!(sys.n_rows() >= sph_core::system::parallel_min_rows());
        for _ in 0..steps {
            sys.advance();
        }
        let p = &sys.p;
        [
            bits(&p.x),
            bits(&p.y),
            bits(&p.vx),
            bits(&p.vy),
            bits(&p.rho),
        ]
        .concat()
    })
}
