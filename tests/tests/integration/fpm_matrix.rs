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

/// Four rows' operators at once (the lane-wise path pass 1 takes) against one row at a time:
/// the same verdict, and to the bit the same inverse and condition number, on random moments
/// with a usable, an ill-conditioned, a singular and a non-finite row mixed in one group.
#[test]
fn four_rows_at_once_give_the_bits_of_one_at_a_time() {
    use rand::{Rng, SeedableRng};
    use sph_core::correction::{Correction, Fpm, Moments, Moments4};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let random = |rng: &mut rand_chacha::ChaCha8Rng, h: f64| Moments {
        m00: rng.random_range(0.5..1.5),
        m01: [
            rng.random_range(-0.3..0.3) * h,
            rng.random_range(-0.3..0.3) * h,
        ],
        m10: [
            rng.random_range(-0.3..0.3) / h,
            rng.random_range(-0.3..0.3) / h,
        ],
        a: [
            rng.random_range(-1.5..-0.5),
            rng.random_range(-0.2..0.2),
            rng.random_range(-1.5..-0.5),
        ],
    };
    let (mut some, mut none) = (0, 0);
    for trial in 0..2000 {
        let h = [0; 4].map(|_| rng.random_range(1e-4..3e-4));
        let mut rows = [0; 4].map(|l| random(&mut rng, h[l]));
        // One row of each group made hard: rank-deficient A with the value row dependent,
        // nearly so, non-finite, or all zero.
        let hard = &mut rows[trial % 4];
        match trial % 5 {
            0 => {
                hard.a = [-1.0, -1.0, -1.0];
                hard.m10 = [0.0, 0.0];
                hard.m01 = [0.0, 0.0];
            }
            1 => hard.a = [-1.0, -1.0, -1.0 - 1e-9],
            2 => hard.a[1] = f64::NAN,
            3 => hard.m00 = f64::INFINITY,
            _ => *hard = Moments::default(),
        }
        let m = Moments4 {
            m00: rows.map(|r| r.m00),
            m01: [rows.map(|r| r.m01[0]), rows.map(|r| r.m01[1])],
            m10: [rows.map(|r| r.m10[0]), rows.map(|r| r.m10[1])],
            a: [
                rows.map(|r| r.a[0]),
                rows.map(|r| r.a[1]),
                rows.map(|r| r.a[2]),
            ],
        };
        for limit in [1e3, 1e8] {
            let four = Fpm::operators4(&m, h, limit);
            for l in 0..4 {
                let one = Fpm::operator(&m.row(l), h[l], limit);
                // Debug prints each f64 exactly (shortest round trip, -0 apart from 0).
                assert_eq!(
                    format!("{:?}", four[l]),
                    format!("{one:?}"),
                    "trial {trial}, lane {l}, limit {limit}"
                );
                if one.is_some() {
                    some += 1;
                } else {
                    none += 1;
                }
            }
        }
    }
    // Both verdicts occur (the hard rows are refused, most random ones are not).
    assert!(
        some > 10_000 && none > 2_000,
        "{some} usable, {none} refused"
    );
}
