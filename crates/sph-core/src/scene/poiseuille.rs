//! Periodic Poiseuille flow between plates at y = 0 and y = l, driven by a body force F along x
//! (paper section 3.3; Morris, Fox & Zhu 1997, section 4.1).

use std::f64::consts::PI;

/// Transient Poiseuille profile, Morris et al. (1997) eq. 21:
/// v_x(y, t) = F/(2 nu) y (l - y)
///           - sum_{n>=0} 4 F l^2 / (nu pi^3 (2n+1)^3) sin(pi y (2n+1) / l) exp(-(2n+1)^2 pi^2 nu t / l^2).
/// The series is summed until its terms fall below 1e-17 of the steady centreline speed
/// (at most 20 000 terms, which at t = 0 leaves a tail below 1e-9 of it).
pub fn analytic_vx(y: f64, t: f64, l: f64, nu: f64, f: f64) -> f64 {
    let steady = f / (2.0 * nu) * y * (l - y);
    let v0 = f * l * l / (8.0 * nu);
    let amp = 4.0 * f * l * l / (nu * PI * PI * PI);
    let decay = PI * PI * nu * t / (l * l);
    let mut sum = 0.0;
    for n in 0..20_000u32 {
        let k = (2 * n + 1) as f64;
        let env = amp / (k * k * k) * (-k * k * decay).exp();
        if env < 1e-17 * v0 {
            break;
        }
        sum += env * (PI * y * k / l).sin();
    }
    steady - sum
}
