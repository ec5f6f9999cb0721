//! Periodic Poiseuille flow between plates at y = 0 and y = l, driven by a body force F along x
//! (paper section 3.3; Morris, Fox & Zhu 1997, section 4.1).

use super::mesh::{triangulate, MeshError, MeshParams};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Physical parameters of the scene (SI units). Defaults are the paper's, with F = 2e-4 m/s^2
/// (the paper, section 3.3, prints 2e-2, which contradicts its own v0 = F l^2 / (8 nu) =
/// 2.5e-5 m/s and Re = 2.5e-2; 2e-4 is Morris et al.'s 1997 value, consistent with both).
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
    /// One particle at the centroid of each triangle of a seeded quality mesh (Fig. 2b):
    /// volume = area, h = the diameter of the circle with the triangle's area.
    Mesh(MeshParams),
}

crate::choice! {
    /// The kind of an initial layout (the command line's `--layout`).
    #[derive(Default)]
    pub enum LayoutKind {
        /// The nx x ny lattice (Fig. 2a).
        #[default]
        Lattice = "lattice",
        /// The lattice, each particle displaced by up to an amplitude (seeded).
        Jittered = "jittered",
        /// Centroids of a seeded quality triangle mesh (Fig. 2b).
        Mesh = "mesh",
    }
}

impl Layout {
    pub fn kind(&self) -> LayoutKind {
        match self {
            Layout::Lattice => LayoutKind::Lattice,
            Layout::Jittered { .. } => LayoutKind::Jittered,
            Layout::Mesh(_) => LayoutKind::Mesh,
        }
    }

    /// Does the layout depend on a seed?
    pub fn seed(&self) -> Option<u64> {
        match self {
            Layout::Lattice => None,
            Layout::Jittered { seed, .. } => Some(*seed),
            Layout::Mesh(m) => Some(m.seed),
        }
    }

    /// The paper's irregular layout with the default mesh parameters and this seed.
    pub fn mesh(seed: u64) -> Layout {
        Layout::Mesh(MeshParams {
            seed,
            ..MeshParams::default()
        })
    }

    /// A short name for file names and reports: `lattice`, `jitter0.3`, `mesh`.
    pub fn name(&self) -> String {
        match self {
            Layout::Lattice => "lattice".to_string(),
            Layout::Jittered { amplitude, .. } => format!("jitter{amplitude}"),
            Layout::Mesh(_) => "mesh".to_string(),
        }
    }
}

/// One fluid particle of an initial layout.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Site {
    pub x: f64,
    pub y: f64,
    /// Volume per unit depth (m^2): mass = rho0 volume.
    pub volume: f64,
    /// Smoothing length (m).
    pub h: f64,
}

/// Fluid particle positions, volumes and smoothing lengths for a layout; `h_lattice` is the
/// smoothing length of the lattice layouts (h_ratio dx).
pub fn fluid_layout(
    scene: &Poiseuille,
    layout: Layout,
    h_lattice: f64,
) -> Result<Vec<Site>, MeshError> {
    use rand::{Rng, SeedableRng};
    let dx = scene.dx();
    let dxx = scene.width / scene.nx as f64;
    let vol = dx * dxx;
    let mut out = Vec::with_capacity(scene.nx * scene.ny);
    let mut rng = match layout {
        Layout::Jittered { seed, .. } => rand_chacha::ChaCha8Rng::seed_from_u64(seed),
        Layout::Lattice => rand_chacha::ChaCha8Rng::seed_from_u64(0),
        Layout::Mesh(params) => {
            let tris = triangulate(scene.width, scene.gap, dx, &params)?;
            let k = params.h_factor();
            return Ok(tris
                .iter()
                .map(|t| {
                    let (x, y) = t.centroid();
                    let a = t.area();
                    Site {
                        x,
                        y,
                        volume: a,
                        h: k * a.sqrt(),
                    }
                })
                .collect());
        }
    };
    for row in 0..scene.ny {
        for col in 0..scene.nx {
            let mut x = (col as f64 + 0.5) * dxx;
            let mut y = (row as f64 + 0.5) * dx;
            if let Layout::Jittered { amplitude, .. } = layout {
                x += amplitude * dx * rng.random_range(-1.0..=1.0);
                y += amplitude * dx * rng.random_range(-1.0..=1.0);
                x = x.rem_euclid(scene.width);
                y = y.clamp(0.25 * dx, scene.gap - 0.25 * dx);
            }
            out.push(Site {
                x,
                y,
                volume: vol,
                h: h_lattice,
            });
        }
    }
    Ok(out)
}

/// The smallest periodic distance between two sites (m), by brute force.
pub fn min_spacing(scene: &Poiseuille, sites: &[Site]) -> f64 {
    let mut d2 = f64::INFINITY;
    for (i, a) in sites.iter().enumerate() {
        for b in &sites[..i] {
            let mut dx = (a.x - b.x).abs();
            if dx > 0.5 * scene.width {
                dx = scene.width - dx;
            }
            d2 = d2.min(dx * dx + (a.y - b.y) * (a.y - b.y));
        }
    }
    d2.sqrt()
}

/// What a layout looks like before the run: the figures a reader checks first.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LayoutStats {
    pub n_fluid: usize,
    /// Smallest periodic particle spacing (m) and over dx.
    pub min_spacing: f64,
    pub min_spacing_rel: f64,
    /// Smallest distance from a fluid particle to a wall plane, over dx.
    pub min_wall_distance_rel: f64,
    /// Particle volumes (m^2), smallest and largest.
    pub volume_min: f64,
    pub volume_max: f64,
    /// Smoothing lengths (m), smallest and largest.
    pub h_min: f64,
    pub h_max: f64,
    /// Total fluid volume over the channel's (1 up to rounding for every layout here).
    pub volume_fraction: f64,
    /// Mesh layouts: the smallest triangle angle (degrees).
    pub mesh_min_angle_deg: Option<f64>,
}

/// Statistics of a layout's sites.
pub fn layout_stats(scene: &Poiseuille, layout: Layout, sites: &[Site]) -> LayoutStats {
    let dx = scene.dx();
    let fold = |f: &dyn Fn(&Site) -> f64| {
        sites
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), s| {
                (lo.min(f(s)), hi.max(f(s)))
            })
    };
    let (volume_min, volume_max) = fold(&|s| s.volume);
    let (h_min, h_max) = fold(&|s| s.h);
    let (wall, _) = fold(&|s| s.y.min(scene.gap - s.y));
    let min_spacing = min_spacing(scene, sites);
    let total: f64 = sites.iter().map(|s| s.volume).sum();
    let mesh_min_angle_deg = match layout {
        Layout::Mesh(params) => triangulate(scene.width, scene.gap, dx, &params)
            .ok()
            .map(|t| t.iter().map(|t| t.min_angle_deg()).fold(180.0, f64::min)),
        _ => None,
    };
    LayoutStats {
        n_fluid: sites.len(),
        min_spacing,
        min_spacing_rel: min_spacing / dx,
        min_wall_distance_rel: wall / dx,
        volume_min,
        volume_max,
        h_min,
        h_max,
        volume_fraction: total / (scene.width * scene.gap),
        mesh_min_angle_deg,
    }
}
