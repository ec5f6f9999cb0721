//! The FPM 3x3 solve (paper eq. 22) against a dense-linear-algebra oracle (faer): the
//! cofactor inverse and its 1-norm condition number, on the moment matrices of real layouts
//! and on matrices built to be badly conditioned.

use faer::linalg::solvers::DenseSolveCore;
use faer::Mat;
use sph_core::approx::fpm::invert3;
use sph_core::boundary::WallTreatment;
use sph_tests::jittered;

fn to_mat(m: &[f64; 9]) -> Mat<f64> {
    Mat::from_fn(3, 3, |i, j| m[3 * i + j])
}

/// Spectral condition number from faer's singular values.
fn cond2(m: &[f64; 9]) -> f64 {
    let s = to_mat(m).singular_values().expect("svd converges on 3x3");
    s[0] / s[2]
}

/// Compare with faer: inverse entries to 1e-12 relative to the inverse's scale, and the
/// 1-norm condition within the norm-equivalence bounds cond_2 / 3 <= cond_1 <= 3 cond_2
/// (||A||_1 and ||A||_2 differ by at most sqrt(3) for 3 x 3).
fn check(m: &[f64; 9]) {
    let (inv, cond1) = invert3(m).expect("invertible");
    let oracle = to_mat(m).partial_piv_lu().inverse();
    let scale = (0..9).map(|k| inv[k].abs()).fold(0.0, f64::max);
    for r in 0..3 {
        for c in 0..3 {
            let d = (inv[3 * r + c] - oracle[(r, c)]).abs();
            assert!(
                d <= 1e-12 * scale * cond1.max(1.0),
                "inverse ({r},{c}): {} vs {}",
                inv[3 * r + c],
                oracle[(r, c)]
            );
        }
    }
    let c2 = cond2(m);
    assert!(
        cond1 >= c2 / 3.0 * (1.0 - 1e-9) && cond1 <= 3.0 * c2 * (1.0 + 1e-9),
        "cond_1 {cond1} against cond_2 {c2}"
    );
}

#[test]
fn moment_matrices_of_jittered_layouts_match_the_oracle() {
    for treatment in [WallTreatment::Repulsive, WallTreatment::Morris] {
        for (a, seed) in [(0.0, 1), (0.2, 2), (0.3, 3)] {
            let mut cfg = jittered(a, seed);
            cfg.wall.treatment = treatment;
            let mut sys = sph_core::System::new(cfg).unwrap();
            sys.refresh_pairs();
            let mut worst: f64 = 0.0;
            for i in 0..sys.n_rows() {
                let m = sys.moment_matrix(i);
                check(&m);
                worst = worst.max(cond2(&m));
            }
            // The scaled matrices are O(1) and well conditioned on these layouts: the
            // solver's default fallback limit (1e8) is far away.
            assert!(worst < 1e3, "{treatment:?} a = {a}: worst cond_2 {worst}");
        }
    }
}

#[test]
fn badly_conditioned_and_singular_matrices() {
    // Nearly dependent rows: cond grows like 1/eps, and the 1-norm estimate must follow it.
    for eps in [1e-3, 1e-6, 1e-9] {
        // Rows 0 and 1 differ by eps in one entry.
        let near = [1.0, 0.5, 0.25, 1.0, 0.5 + eps, 0.25, 0.25, 0.5, 1.0];
        check(&near);
        let (_, c) = invert3(&near).unwrap();
        assert!(c > 0.1 / eps, "eps {eps}: cond {c}");
    }
    // Exactly singular and non-finite matrices are refused, never NaN.
    assert!(invert3(&[1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 0.0, 1.0, 1.0]).is_none());
    assert!(invert3(&[f64::NAN, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]).is_none());
    assert!(invert3(&[0.0; 9]).is_none());
}
