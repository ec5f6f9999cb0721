//! Periodic Poiseuille flow between plates at y = 0 and y = l, driven by a body force F along x
//! (paper section 3.3; Morris, Fox & Zhu 1997, section 4.1).

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Physical parameters of the scene (SI units). Defaults are the paper's, with F = 2e-4 m/s^2
/// (PAPER.md note 1: the printed 2e-2 contradicts the paper's own v0 and Re).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Poiseuille {
    /// Plate gap l (m).
    pub gap: f64,
    /// Period in x (m).
    pub width: f64,
    /// Rest density rho0 (kg/m^3).
    pub rho0: f64,
    /// Kinematic viscosity nu (m^2/s).
    pub nu: f64,
    /// Body force per unit mass F along +x (m/s^2).
    pub body_force: f64,
    /// Fluid particles across the period (lattice columns).
    pub nx: usize,
    /// Fluid particles across the gap (lattice rows).
    pub ny: usize,
}

impl Default for Poiseuille {
    fn default() -> Self {
        Poiseuille {
            gap: 1e-3,
            width: 5e-4,
            rho0: 1e3,
            nu: 1e-6,
            body_force: 2e-4,
            nx: 20,
            ny: 40,
        }
    }
}

impl Poiseuille {
    /// Lattice spacing dx = l / ny (m); equal to width / nx for a square lattice.
    pub fn dx(&self) -> f64 {
        self.gap / self.ny as f64
    }

    /// Steady centreline speed v0 = F l^2 / (8 nu) (m/s).
    pub fn v0(&self) -> f64 {
        self.body_force * self.gap * self.gap / (8.0 * self.nu)
    }

    /// Reynolds number v0 l / nu.
    pub fn reynolds(&self) -> f64 {
        self.v0() * self.gap / self.nu
    }

    /// Dynamic viscosity mu = rho0 nu (Pa s).
    pub fn mu(&self) -> f64 {
        self.rho0 * self.nu
    }

    /// Analytic v_x at height y and time t.
    pub fn vx(&self, y: f64, t: f64) -> f64 {
        analytic_vx(y, t, self.gap, self.nu, self.body_force)
    }
}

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

/// Initial particle layout of the fluid.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum Layout {
    /// The paper's nx x ny square lattice, particles at cell centres (Fig. 2a).
    #[default]
    Lattice,
    /// The lattice with every particle displaced uniformly by up to `amplitude` dx in each
    /// direction (seeded), clamped to stay at least dx/4 inside the walls. Volumes from the
    /// lattice.
    Jittered { amplitude: f64, seed: u64 },
}

/// Fluid particle positions and volumes for a layout: (x, y, volume) per particle.
pub fn fluid_layout(scene: &Poiseuille, layout: Layout) -> Vec<(f64, f64, f64)> {
    use rand::{Rng, SeedableRng};
    let dx = scene.dx();
    let dxx = scene.width / scene.nx as f64;
    let vol = dx * dxx;
    let mut out = Vec::with_capacity(scene.nx * scene.ny);
    let mut rng = match layout {
        Layout::Jittered { seed, .. } => Some(rand_chacha::ChaCha8Rng::seed_from_u64(seed)),
        Layout::Lattice => None,
    };
    for row in 0..scene.ny {
        for col in 0..scene.nx {
            let mut x = (col as f64 + 0.5) * dxx;
            let mut y = (row as f64 + 0.5) * dx;
            if let (Layout::Jittered { amplitude, .. }, Some(rng)) = (layout, rng.as_mut()) {
                x += amplitude * dx * rng.random_range(-1.0..=1.0);
                y += amplitude * dx * rng.random_range(-1.0..=1.0);
                x = x.rem_euclid(scene.width);
                y = y.clamp(0.25 * dx, scene.gap - 0.25 * dx);
            }
            out.push((x, y, vol));
        }
    }
    out
}
