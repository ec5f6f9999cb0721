//! Consistency and disorder diagnostics in the samples (paper section 2.2): zero on the
//! regular lattice where they should be, growing with the jitter amplitude, blind to the rows
//! sliding past each other in laminar flow, and FPM's conditioning reported.

use sph_core::diagnostics::{consistency, sample};
use sph_core::{RunConfig, Scheme, System};
use sph_tests::jittered;

#[test]
fn lattice_has_no_disorder_but_truncated_wall_sums() {
    let sys = System::new(RunConfig::default()).unwrap();
    let s = sample(&sys);
    // Lattice positions (k + 1/2) dx carry rounding only.
    assert!(s.disorder < 1e-12 && s.row_deviation < 1e-12, "{s:?}");
    // Near the walls the sums are truncated: the zeroth moment is off by O(0.1) there, while
    // its mean over the channel is smaller.
    assert!(s.m0_max > 0.05, "{s:?}");
    assert!(s.m0_mean < s.m0_max);
    // The first moment vanishes by symmetry in the interior; its maximum is at the walls.
    assert!(s.m1_max > 1e-3 && s.m1_max < 1.0, "{s:?}");
}

#[test]
fn residuals_and_disorder_grow_with_the_jitter_amplitude() {
    let mut last: Option<[f64; 4]> = None;
    for a in [0.0, 0.1, 0.2, 0.3] {
        let cfg = if a == 0.0 {
            RunConfig::default()
        } else {
            jittered(a, 7)
        };
        let s = sample(&System::new(cfg).unwrap());
        let now = [s.m0_mean, s.m1_mean, s.disorder, s.row_deviation];
        if let Some(prev) = last {
            assert!(
                now.iter().zip(&prev).all(|(n, p)| n > p),
                "a = {a}: {now:?} after {prev:?}"
            );
        }
        last = Some(now);
    }
    // A uniform displacement of up to a dx has an RMS of a / sqrt(3) in y.
    let rms = last.unwrap()[3];
    assert!(
        (rms - 0.3 / 3f64.sqrt()).abs() < 0.02,
        "a = 0.3: row deviation {rms}"
    );
}

#[test]
fn sliding_rows_are_not_disorder() {
    // Shear the lattice by hand: every row moves along x by a different amount, as in laminar
    // Poiseuille flow. The rows stay rows.
    let mut sys = System::new(RunConfig::default()).unwrap();
    let (w, dx) = (sys.domain.width, sys.cfg.scene.dx());
    for i in 0..sys.p.n_fluid {
        let row = (sys.p.y[i] / dx).floor();
        sys.p.x[i] = sys.domain.wrap_x(sys.p.x[i] + 0.37 * row * dx % w);
    }
    assert!(consistency::row_deviation(&sys) < 1e-12);
    // It still sees a particle leave its row: one particle 0.2 dx up gives 0.2 / sqrt(n).
    let n = sys.p.n_fluid as f64;
    sys.p.y[7] += 0.2 * dx;
    let d = consistency::row_deviation(&sys);
    assert!((d - 0.2 / n.sqrt()).abs() < 1e-9, "row deviation {d}");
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
    assert!(s.cond_max >= s.cond_p99 && s.cond_p99 >= 1.0, "{s:?}");
    assert!(s.cond_max < 1e3, "{s:?}");
    assert_eq!((s.fell_back_now, s.fallbacks), (0, 0));
}
