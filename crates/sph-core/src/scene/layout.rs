//! Initial particle layouts of the fluid: the paper's lattice (Fig. 2a), the jittered lattice and the
//! mesh centroids (Fig. 2b), with the statistics a reader checks before a run.

use super::mesh::{triangulate, MeshError, MeshParams};
use super::Scene;
use serde::{Deserialize, Serialize};

/// Initial particle layout of the fluid.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum Layout {
    /// The paper's nx x ny square lattice, particles at cell centres (Fig. 2a).
    #[default]
    Lattice,
    /// The lattice with every particle displaced uniformly by up to `amplitude` dx in each
    /// direction (seeded), clamped to stay at least dx/4 inside the walls (wrapped where the
    /// scene is periodic in y). Volumes from the lattice.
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
pub fn fluid_layout(scene: &Scene, layout: Layout, h_lattice: f64) -> Result<Vec<Site>, MeshError> {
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
                y = if scene.has_walls() {
                    y.clamp(0.25 * dx, scene.gap - 0.25 * dx)
                } else {
                    y.rem_euclid(scene.gap)
                };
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
pub fn min_spacing(scene: &Scene, sites: &[Site]) -> f64 {
    let image = |d: f64, period: f64| if d > 0.5 * period { period - d } else { d };
    let periodic_y = !scene.has_walls();
    let mut d2 = f64::INFINITY;
    for (i, a) in sites.iter().enumerate() {
        for b in &sites[..i] {
            let dx = image((a.x - b.x).abs(), scene.width);
            let mut dy = (a.y - b.y).abs();
            if periodic_y {
                dy = image(dy, scene.gap);
            }
            d2 = d2.min(dx * dx + dy * dy);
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
    /// Smallest distance from a fluid particle to a wall plane, over dx (`None` without walls).
    pub min_wall_distance_rel: Option<f64>,
    /// Particle volumes (m^2), smallest and largest.
    pub volume_min: f64,
    pub volume_max: f64,
    /// Smoothing lengths (m), smallest and largest.
    pub h_min: f64,
    pub h_max: f64,
    /// Total fluid volume over the box's (1 up to rounding for every layout here).
    pub volume_fraction: f64,
    /// Mesh layouts: the smallest triangle angle (degrees).
    pub mesh_min_angle_deg: Option<f64>,
}

/// Statistics of a layout's sites.
pub fn layout_stats(scene: &Scene, layout: Layout, sites: &[Site]) -> LayoutStats {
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
        min_wall_distance_rel: scene.has_walls().then_some(wall / dx),
        volume_min,
        volume_max,
        h_min,
        h_max,
        volume_fraction: total / (scene.width * scene.gap),
        mesh_min_angle_deg,
    }
}
