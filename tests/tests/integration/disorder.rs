//! Consistency and disorder diagnostics in the samples (paper section 2.2): zero on the
//! regular lattice where they should be, growing with the jitter amplitude, and FPM's
//! conditioning reported.

use sph_core::diagnostics::{consistency, sample};
use sph_core::scene::Layout;
use sph_core::{RunConfig, Scheme, System};
use sph_tests::jittered;

#[test]
fn lattice_keeps_its_neighbour_counts_and_interior_moments() {
    let sys = System::new(RunConfig::default()).unwrap();
    let s = sample(&sys);
    assert_eq!(
        s.coordination_changed, 0.0,
        "the lattice is its own reference"
    );
    // Lattice positions (k + 1/2) dx carry rounding only.
    assert!(s.disorder < 1e-12, "{s:?}");
    // Interior coordination of the square lattice: 4. The first fluid row (dx/2 above the
    // paper's single wall row, in line with the columns) has 3 fluid neighbours and 3 wall
    // particles: dx/2 below and sqrt(1 + 1/4) dx = 1.118 dx on either side.
    assert_eq!(sys.lattice_counts[20], 4, "{:?}", sys.lattice_counts);
    assert_eq!(
        (sys.lattice_counts[0], sys.lattice_counts[39]),
        (6, 6),
        "{:?}",
        sys.lattice_counts
    );
    assert_eq!(sys.lattice_counts.len(), 40);
    // Near the walls the sums are truncated: the zeroth moment is off by O(0.1) there, while
    // its mean over the channel is smaller.
    assert!(s.m0_max > 0.05, "{s:?}");
    assert!(s.m0_mean < s.m0_max);
    // The first moment vanishes by symmetry in the interior; its maximum is at the walls.
    assert!(s.m1_max > 1e-3 && s.m1_max < 1.0, "{s:?}");
}

#[test]
fn residuals_and_disorder_grow_with_the_jitter_amplitude() {
    let mut last: Option<(f64, f64, f64, f64)> = None;
    for a in [0.0, 0.1, 0.2, 0.3] {
        let cfg = if a == 0.0 {
            RunConfig {
                layout: Layout::Lattice,
                ..RunConfig::default()
            }
        } else {
            jittered(a, 7)
        };
        let s = sample(&System::new(cfg).unwrap());
        let now = (s.m0_mean, s.m1_mean, s.disorder, s.coordination_changed);
        if let Some(prev) = last {
            assert!(
                now.0 > prev.0 && now.1 > prev.1 && now.2 > prev.2,
                "a = {a}: {now:?} after {prev:?}"
            );
            assert!(now.3 >= prev.3, "a = {a}: {now:?} after {prev:?}");
        }
        last = Some(now);
    }
    let (_, _, _, changed) = last.unwrap();
    assert!(
        changed > 0.2,
        "a = 0.3 must move many particles' neighbour counts: {changed}"
    );
}

#[test]
fn counts_match_a_direct_count() {
    let sys = System::new(jittered(0.25, 3)).unwrap();
    let counts = consistency::coordination(&sys);
    let p = &sys.p;
    let rc = consistency::SHELL * sys.cfg.scene.dx();
    for i in (0..p.n_fluid).step_by(37) {
        let direct = (0..p.len())
            .filter(|&j| {
                let dx = sys.domain.wrap_dx(p.x[i] - p.x[j]);
                let dy = p.y[i] - p.y[j];
                j != i && dx * dx + dy * dy < rc * rc
            })
            .count() as u32;
        assert_eq!(counts[i], direct, "particle {i}");
    }
}

#[test]
fn fpm_conditioning_is_sampled() {
    let mut sys = System::new(RunConfig {
        scheme: Scheme::Fpm,
        ..jittered(0.3, 5)
    })
    .unwrap();
    for _ in 0..10 {
        sys.advance();
    }
    let s = sample(&sys);
    // Scaled moment matrices are O(1): condition numbers of a few, far below the fallback
    // limit, so nothing fell back.
    assert!(
        s.fpm_cond_max >= s.fpm_cond_p99 && s.fpm_cond_p99 >= 1.0,
        "{s:?}"
    );
    assert!(s.fpm_cond_max < 1e3, "{s:?}");
    assert_eq!((s.fpm_fell_back_now, s.fpm_fallbacks), (0, 0));
}
