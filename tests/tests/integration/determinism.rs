//! Determinism: a run is a pure function of its configuration, bit for bit, whatever the
//! thread count of the ensemble around it; and the jitter seed does matter.

use sph_core::run::{run, Control, Observer, Schedule};
use sph_core::{RunConfig, Scheme, System};
use sph_experiments::records::{Outcome, RunReport};
use sph_experiments::run::Progress;
use sph_experiments::run::{run_case, run_ensemble, CaseSpec};
use sph_tests::{bits, jittered, sample_bits};

const T_END: f64 = 0.05;

fn spec(name: &str, cfg: RunConfig) -> CaseSpec {
    let mut s = CaseSpec::new(name, cfg, T_END);
    s.sample_interval = 0.01;
    s.snapshot_times = vec![T_END];
    s.profile_times = vec![0.02];
    s
}

fn specs() -> Vec<CaseSpec> {
    vec![
        spec("sph-seed1", jittered(0.2, 1)),
        spec(
            "fpm-seed1",
            RunConfig {
                scheme: Scheme::Fpm,
                ..jittered(0.2, 1)
            },
        ),
        spec("sph-seed2", jittered(0.2, 2)),
        spec(
            "fpm-seed2",
            RunConfig {
                scheme: Scheme::Fpm,
                ..jittered(0.2, 2)
            },
        ),
    ]
}

/// Everything a report holds that the numerics determine, as bits (wall times excluded).
fn fingerprint(r: &RunReport) -> Vec<u64> {
    let mut v: Vec<u64> = r.samples.iter().flat_map(sample_bits).collect();
    for p in &r.profiles {
        v.push(p.t.to_bits());
        v.extend(bits(&p.y));
        v.extend(bits(&p.vx));
    }
    for s in &r.snapshots {
        v.push(s.t.to_bits());
        for a in [&s.x, &s.y, &s.vx, &s.vy, &s.wall_x, &s.wall_y] {
            v.extend(bits(a));
        }
    }
    v.push(r.perf.steps);
    v.push(r.perf.neighbour_builds);
    v
}

fn check_report(r: &RunReport) {
    assert_eq!(r.outcome, Outcome::Completed, "{}", r.name);
    assert_eq!(
        r.samples.len(),
        6,
        "{}: samples at 0, 0.01, ..., 0.05",
        r.name
    );
    assert_eq!(r.snapshots.len(), 1, "{}", r.name);
    assert_eq!(r.profiles.len(), 1, "{}", r.name);
    assert!(
        r.samples.last().unwrap().vmax > 0.0,
        "{}: the flow must have started",
        r.name
    );
}

#[test]
fn same_config_gives_bit_identical_runs() {
    let progress = Progress::hidden();
    for s in &specs()[..2] {
        let a = run_case(s, &progress).unwrap();
        let b = run_case(s, &progress).unwrap();
        check_report(&a);
        assert_eq!(
            fingerprint(&a),
            fingerprint(&b),
            "{}: two runs differ",
            s.name
        );
    }
}

#[test]
fn ensemble_is_independent_of_the_thread_count() {
    let progress = Progress::hidden();
    let specs = specs();
    let with = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| run_ensemble(&specs, &progress)).unwrap()
    };
    let one = with(1);
    let two = with(2);
    assert_eq!(one.len(), specs.len());
    assert_eq!(two.len(), specs.len());
    for ((a, b), s) in one.iter().zip(&two).zip(&specs) {
        // Results come back in the order of the specs.
        assert_eq!(a.name, s.name);
        assert_eq!(b.name, s.name);
        check_report(a);
        assert_eq!(
            fingerprint(a),
            fingerprint(b),
            "{}: 1 thread vs 2 threads",
            s.name
        );
    }
    // The seed matters: same scheme, different jitter seed, different everything.
    for (k1, k2) in [(0, 2), (1, 3)] {
        let (a, b) = (&one[k1], &one[k2]);
        let (sa, sb) = (&a.snapshots[0], &b.snapshots[0]);
        assert_ne!(
            bits(&sa.x),
            bits(&sb.x),
            "{} vs {}: same positions",
            a.name,
            b.name
        );
        let la: Vec<u64> = a.samples.iter().map(|s| s.linf_rel.to_bits()).collect();
        let lb: Vec<u64> = b.samples.iter().map(|s| s.linf_rel.to_bits()).collect();
        assert_ne!(
            la[1..],
            lb[1..],
            "{} vs {}: same error series",
            a.name,
            b.name
        );
    }
}

#[test]
fn a_different_seed_gives_a_different_layout_and_the_same_seed_the_same() {
    let a = System::new(jittered(0.2, 1)).unwrap();
    let b = System::new(jittered(0.2, 1)).unwrap();
    let c = System::new(jittered(0.2, 2)).unwrap();
    assert_eq!(bits(&a.p.x), bits(&b.p.x));
    assert_eq!(bits(&a.p.y), bits(&b.p.y));
    assert_ne!(bits(&a.p.x), bits(&c.p.x));
    assert_ne!(bits(&a.p.y), bits(&c.p.y));
    // The jitter stays within its amplitude of the lattice site (x modulo the period).
    let dx = a.cfg.scene.dx();
    let w = a.domain.width;
    for i in 0..a.p.n_fluid {
        let (col, row) = (i % a.cfg.scene.nx, i / a.cfg.scene.nx);
        let ddx = a.domain.wrap_dx(a.p.x[i] - (col as f64 + 0.5) * dx);
        let ddy = a.p.y[i] - (row as f64 + 0.5) * dx;
        assert!(
            ddx.abs() <= 0.2 * dx * (1.0 + 1e-12) && ddy.abs() <= 0.2 * dx * (1.0 + 1e-12),
            "particle {i}: offset ({ddx}, {ddy})"
        );
        assert!(
            (0.0..w).contains(&a.p.x[i]),
            "particle {i}: x = {} outside [0, width)",
            a.p.x[i]
        );
    }
}

/// Records the full state at every observed step.
struct Trace(Vec<Vec<u64>>);

impl Observer for Trace {
    fn observe(&mut self, sys: &System) -> Control {
        let mut v = vec![sys.step];
        for a in [&sys.p.x, &sys.p.y, &sys.p.vx, &sys.p.vy, &sys.p.rho] {
            v.extend(bits(a));
        }
        self.0.push(v);
        Control::Continue
    }
}

#[test]
fn run_loop_equals_stepping_by_hand() {
    // `run` with a schedule is exactly repeated `advance`, observers included (they must not
    // perturb the state), at every observed step.
    let cfg = RunConfig {
        scheme: Scheme::Fpm,
        ..jittered(0.3, 6)
    };
    let schedule = Schedule::new(cfg.dt, 0.03, 0.01, &[0.005]);
    assert_eq!(
        schedule.steps.iter().copied().collect::<Vec<_>>(),
        vec![0, 50, 100, 200, 300]
    );
    let mut sys = System::new(cfg).unwrap();
    let mut trace = Trace(Vec::new());
    let end = run(&mut sys, &schedule, &mut [&mut trace]);
    assert_eq!(end.steps, 300);
    assert!(!end.stopped_early);
    let mut by_hand = System::new(cfg).unwrap();
    let mut hand = Trace(Vec::new());
    for step in 0..=300u64 {
        if schedule.steps.contains(&step) {
            hand.observe(&by_hand);
        }
        if step < 300 {
            by_hand.advance();
        }
    }
    assert_eq!(trace.0.len(), 5);
    assert_eq!(trace.0, hand.0);
}

/// The state after some steps of every scheme and wall treatment, on a jittered lattice and on
/// the mesh, hashed (FNV-1a over the bits of positions, velocities and densities).
fn state_hashes() -> Vec<(String, u64)> {
    use sph_core::scene::Layout;
    use sph_core::wall::WallKind;
    let mut out = Vec::new();
    for scheme in Scheme::ALL.iter().copied() {
        for layout in [jittered(0.3, 4).layout, Layout::mesh(0)] {
            for kind in WallKind::ALL.iter().copied() {
                let mut cfg = RunConfig {
                    scheme,
                    layout,
                    ..RunConfig::default()
                };
                cfg.wall = cfg.wall.with_kind(kind);
                let mut sys = System::new(cfg).unwrap();
                for _ in 0..60 {
                    sys.advance();
                }
                let h = sph_tests::state_hash(&sys.p);
                out.push((format!("{scheme} {} {kind}", layout.name()), h));
            }
        }
    }
    out
}

/// Printed by a child process of this test binary (see the next test).
#[test]
#[ignore = "run as a child process by every_simd_backend_gives_the_same_bits"]
fn print_state_hashes() {
    for (name, h) in state_hashes() {
        println!("state {name}: {h:016x}");
    }
}

/// This build's state hashes against those in `tests/golden/state-hashes.txt`, written by an
/// earlier build: a change of any bit of any scheme's trajectory (a compiler, a dependency, a
/// refactoring that reorders a sum) fails here until the file is written again on purpose
/// (`just golden`), so two consecutive builds give the same records or say why not.
#[test]
fn the_state_hashes_are_those_of_the_committed_build() {
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("golden/state-hashes.txt");
    let text = std::fs::read_to_string(&file).unwrap();
    let want: Vec<&str> = text.lines().filter(|l| l.starts_with("state ")).collect();
    let got: Vec<String> = state_hashes()
        .into_iter()
        .map(|(name, h)| format!("state {name}: {h:016x}"))
        .collect();
    assert_eq!(want.len(), 24, "{}", file.display());
    assert_eq!(
        got, want,
        "the trajectories changed since the committed hashes"
    );
}

#[test]
fn every_simd_backend_gives_the_same_bits() {
    // The passes run on AVX-512, AVX2 or plain arrays, chosen once per process from the CPU
    // (or the SPH_SIMD variable); the lanes are the same and nothing is fused, so a run must
    // not depend on the choice. Each backend runs in a child process of this test binary.
    let hashes = |simd: &str| {
        let lines = sph_tests::child_lines("determinism::print_state_hashes", simd, "state ");
        assert_eq!(lines.len(), 24, "{simd}: {lines:?}");
        lines
    };
    let best = hashes("best");
    for simd in ["avx2", "portable"] {
        assert_eq!(hashes(simd), best, "{simd} against the widest backend");
    }
    // The hashes do tell runs apart.
    let mut distinct = best
        .iter()
        .map(|l| l.split(": ").nth(1))
        .collect::<Vec<_>>();
    distinct.sort();
    distinct.dedup();
    assert_eq!(
        distinct.len(),
        best.len(),
        "two configurations hashed alike"
    );
}

#[test]
fn a_run_split_across_threads_gives_the_same_bits_as_on_one() {
    // 40 x 80 fluid particles: above the size from which a run splits its rows across the
    // threads it has (in several tasks); every pass is a gather in a fixed order, so the split
    // changes nothing.
    use sph_core::scene::Scene;
    use sph_core::wall::WallKind;
    // Walls that are rows (repulsive, Adami: groups mixing fluid and wall rows) and walls that
    // are not (Morris).
    for (scheme, kind) in [
        (Scheme::Sph, WallKind::Repulsive),
        (Scheme::Fpm, WallKind::Repulsive),
        (Scheme::Fpm, WallKind::Adami),
        (Scheme::Kgc, WallKind::Morris),
    ] {
        let mut cfg = RunConfig {
            scene: Scene {
                nx: 40,
                ny: 80,
                ..Scene::default()
            },
            scheme,
            ..jittered(0.2, 3)
        };
        cfg.wall = cfg.wall.with_kind(kind);
        cfg.dt = 0.9 * cfg.step_limits().min();
        let state = |threads: usize| sph_tests::state_on_threads(cfg, threads, 5);
        let one = state(1);
        assert_eq!(one, state(2), "{scheme}, {kind}: 1 thread vs 2");
        assert_eq!(one, state(3), "{scheme}, {kind}: 1 thread vs 3");
    }
}

#[test]
fn a_run_large_enough_to_split_its_particle_loops_gives_the_same_bits_on_two_threads() {
    // 200 x 400 fluid particles: above the count from which the per-particle loops (leap-frog,
    // the equation of state, the body force, the health scans, the rebuild check) split across
    // threads as well as the passes.
    use sph_core::scene::Scene;
    let mut cfg = RunConfig {
        scene: Scene {
            nx: 200,
            ny: 400,
            ..Scene::default()
        },
        ..jittered(0.2, 5)
    };
    cfg.dt = 0.9 * cfg.step_limits().min();
    let nf = cfg.scene.nx * cfg.scene.ny;
    assert!(nf >= sph_core::simd::PARALLEL_MIN_ELEMENTS);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    assert!(pool.install(|| sph_core::simd::split_elements(nf)));
    let one = sph_tests::state_on_threads(cfg, 1, 3);
    assert_eq!(one, sph_tests::state_on_threads(cfg, 2, 3));
}
