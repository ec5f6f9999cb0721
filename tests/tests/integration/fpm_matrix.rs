//! The FPM 3x3 solve (paper eq. 22) against a dense-linear-algebra oracle (faer): the
//! cofactor inverse and its 1-norm condition number, on moment matrices of real layouts
//! assembled here from the definition, and on matrices built to be badly conditioned; and the
//! condition numbers the step itself reports against the same oracle, which checks the matrix
//! the step assembles.

use faer::linalg::solvers::DenseSolveCore;
use faer::Mat;
use sph_core::correction::fpm::invert3;
use sph_core::kernel::Kernel;
use sph_core::wall::WallKind;
use sph_core::{Scheme, System};
use sph_tests::jittered;

fn to_mat(m: &[f64; 9]) -> Mat<f64> {
    Mat::from_fn(3, 3, |i, j| m[3 * i + j])
}

/// Spectral condition number from faer's singular values.
fn cond2(m: &[f64; 9]) -> f64 {
    let s = to_mat(m).singular_values().expect("svd converges on 3x3");
    s[0] / s[2]
}

/// 1-norm condition number from faer's inverse.
fn cond1(m: &[f64; 9]) -> f64 {
    let a = to_mat(m);
    let inv = a.partial_piv_lu().inverse();
    let norm = |x: &Mat<f64>| {
        (0..3)
            .map(|c| (0..3).map(|r| x[(r, c)].abs()).sum::<f64>())
            .fold(0.0, f64::max)
    };
    norm(&a) * norm(&inv)
}

/// Compare with faer: inverse entries to 1e-12 relative to the inverse's scale, and the
/// 1-norm condition within the norm-equivalence bounds cond_2 / 3 <= cond_1 <= 3 cond_2
/// (||A||_1 and ||A||_2 differ by at most sqrt(3) for 3 x 3).
fn check(m: &[f64; 9]) {
    let (inv, c1) = invert3(m).expect("invertible");
    let oracle = to_mat(m).partial_piv_lu().inverse();
    let scale = (0..9).map(|k| inv[k].abs()).fold(0.0, f64::max);
    for r in 0..3 {
        for c in 0..3 {
            let d = (inv[3 * r + c] - oracle[(r, c)]).abs();
            assert!(
                d <= 1e-12 * scale * c1.max(1.0),
                "inverse ({r},{c}): {} vs {}",
                inv[3 * r + c],
                oracle[(r, c)]
            );
        }
    }
    let c2 = cond2(m);
    assert!(
        c1 >= c2 / 3.0 * (1.0 - 1e-9) && c1 <= 3.0 * c2 * (1.0 + 1e-9),
        "cond_1 {c1} against cond_2 {c2}"
    );
}

/// Row i's scaled moment matrix of eq. 22 from the definition, by brute force over every
/// particle within the support: rows (W V, h W_x V, h W_y V), columns (1, x_ji / h, y_ji / h).
fn oracle_matrix(sys: &System, i: usize) -> [f64; 9] {
    let p = &sys.p;
    let k = sph_core::kernel::CubicSpline;
    let h = p.h[i];
    let vol = |j: usize| p.mass[j] / p.rho[j];
    let mut m = [0.0; 9];
    m[0] = k.w(0.0, h) * vol(i);
    for j in 0..p.len() {
        if j == i {
            continue;
        }
        let dx = sys.domain.wrap_dx(p.x[i] - p.x[j]);
        let dy = p.y[i] - p.y[j];
        let (w, f) = k.w_and_grad_factor(dx.hypot(dy), 0.5 * (h + p.h[j]));
        let v = vol(j);
        let basis = [w * v, h * dx * f * v, h * dy * f * v];
        for (r, b) in basis.iter().enumerate() {
            m[3 * r] += b;
            m[3 * r + 1] += -dx / h * b;
            m[3 * r + 2] += -dy / h * b;
        }
    }
    m
}

fn systems() -> Vec<(String, System)> {
    let mut out = Vec::new();
    for kind in WallKind::ALL.iter().copied() {
        for (a, seed) in [(0.0, 1), (0.2, 2), (0.3, 3)] {
            let mut cfg = jittered(a, seed);
            cfg.scheme = Scheme::Fpm;
            cfg.wall = cfg.wall.with_kind(kind);
            let mut sys = System::new(cfg).unwrap();
            sys.evaluate();
            out.push((format!("{kind}, a = {a}"), sys));
        }
    }
    out
}

#[test]
fn moment_matrices_of_jittered_layouts_match_the_oracle() {
    for (name, sys) in systems() {
        let mut worst: f64 = 0.0;
        for i in 0..sys.n_rows() {
            let m = oracle_matrix(&sys, i);
            check(&m);
            worst = worst.max(cond2(&m));
        }
        // The scaled matrices are O(1) and well conditioned on these layouts: the solver's
        // default fallback limit (1e8) is far away.
        assert!(worst < 1e3, "{name}: worst cond_2 {worst}");
    }
}

#[test]
fn the_step_reports_the_condition_number_of_the_matrix_it_assembles() {
    // A wrong entry in the step's assembly (a missing wall particle, a wrong sign or scale)
    // would change the condition number by far more than 1e-9.
    for (name, sys) in systems() {
        assert!(sys.fell_back().iter().all(|&b| !b), "{name}: fell back");
        for i in 0..sys.n_rows() {
            let want = cond1(&oracle_matrix(&sys, i));
            let got = sys.conditioning()[i];
            assert!(
                (got - want).abs() <= 1e-9 * want,
                "{name}: row {i}: step's condition number {got} against {want}"
            );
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
