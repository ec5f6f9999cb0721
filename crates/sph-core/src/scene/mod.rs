//! Scenes: small periodic flows with analytic solutions, each modelling only what it needs.
//!
//! - [`SceneKind::Poiseuille`], the paper's (section 3.3): periodic in x, plates at y = 0 and
//!   y = l, a uniform body force; the analytic transient of Morris et al. (1997).
//! - [`SceneKind::Kolmogorov`]: the same box periodic in y too, with no walls, driven by
//!   F sin(2 pi y / L) ([`kolmogorov`]); its steady peak speed is the paper's v0 by default, so
//!   that what a study learns about drift in the channel can be asked again with the walls
//!   removed.
//!
//! The layouts ([`layout`]) are the same for every scene; the mesh needs a boundary and is
//! refused without walls.

pub mod kolmogorov;
pub mod layout;
pub mod mesh;
pub mod poiseuille;

pub use layout::{fluid_layout, layout_stats, min_spacing, Layout, LayoutKind, LayoutStats, Site};
pub use mesh::{MeshError, MeshParams, Triangle};
pub use poiseuille::analytic_vx;
use serde::{Deserialize, Serialize};

crate::choice! {
    /// Which flow a run solves (in files `scene.kind`; on the command line `--scene`).
    #[derive(Default)]
    pub enum SceneKind {
        /// The paper's periodic Poiseuille channel between plates (section 3.3).
        #[default]
        Poiseuille = "poiseuille",
        /// Forced periodic shear in a doubly periodic box, no walls: Poiseuille's twin.
        Kolmogorov = "kolmogorov",
    }
}

impl SceneKind {
    /// Does the scene have walls (plates at y = 0 and y = gap)? Otherwise it is periodic in y.
    pub fn has_walls(self) -> bool {
        match self {
            SceneKind::Poiseuille => true,
            SceneKind::Kolmogorov => false,
        }
    }

    fn is_default(&self) -> bool {
        *self == SceneKind::default()
    }
}

/// The box, the fluid and the forcing of a scene (SI units). Defaults are the paper's, with
/// F = 2e-4 m/s^2 (the paper, section 3.3, prints 2e-2, which contradicts its own
/// v0 = F l^2 / (8 nu) = 2.5e-5 m/s and Re = 2.5e-2; 2e-4 is Morris et al.'s 1997 value,
/// consistent with both).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// The flow. Left out of files for the paper's Poiseuille flow, so that its records and
    /// study ids read as they always have.
    #[serde(default, skip_serializing_if = "SceneKind::is_default")]
    pub kind: SceneKind,
    /// Height of the box (m): the plate gap l with walls, the period L in y without.
    pub gap: f64,
    /// Period in x (m).
    pub width: f64,
    /// Rest density rho0 (kg/m^3).
    pub rho0: f64,
    /// Kinematic viscosity nu (m^2/s).
    pub nu: f64,
    /// Body force per unit mass along +x (m/s^2): uniform F for the channel, the amplitude F
    /// of F sin(2 pi y / L) for Kolmogorov flow.
    pub body_force: f64,
    /// Fluid particles across the period (lattice columns).
    pub nx: usize,
    /// Fluid particles across the gap (lattice rows).
    pub ny: usize,
}

impl Default for Scene {
    fn default() -> Self {
        Scene {
            kind: SceneKind::Poiseuille,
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

impl Scene {
    /// The scene of this kind with its default parameters. Kolmogorov flow keeps the paper's
    /// box (L = 1e-3 m high, 5e-4 m wide: the flow does not depend on x, and the same 20 x 40
    /// particles at the same dx make a step of each comparable), fluid and v0 = 2.5e-5 m/s, so
    /// F = 4 pi^2 nu v0 / L^2 = 9.87e-4 m/s^2.
    pub fn of(kind: SceneKind) -> Scene {
        let paper = Scene::default();
        match kind {
            SceneKind::Poiseuille => paper,
            SceneKind::Kolmogorov => Scene {
                kind,
                body_force: kolmogorov::force_for_peak(paper.gap, paper.nu, paper.v0()),
                ..paper
            },
        }
    }

    /// Does the scene have walls? Otherwise it is periodic in y.
    pub fn has_walls(&self) -> bool {
        self.kind.has_walls()
    }

    /// Lattice spacing dx = l / ny (m); equal to width / nx for a square lattice.
    pub fn dx(&self) -> f64 {
        self.gap / self.ny as f64
    }

    /// The velocity scale v0 errors are measured against (m/s): the steady centreline speed
    /// F l^2 / (8 nu) of the channel, the steady peak F L^2 / (4 pi^2 nu) of Kolmogorov flow.
    pub fn v0(&self) -> f64 {
        match self.kind {
            SceneKind::Poiseuille => self.body_force * self.gap * self.gap / (8.0 * self.nu),
            SceneKind::Kolmogorov => kolmogorov::peak(self.gap, self.nu, self.body_force),
        }
    }

    /// Reynolds number v0 l / nu.
    pub fn reynolds(&self) -> f64 {
        self.v0() * self.gap / self.nu
    }

    /// Dynamic viscosity mu = rho0 nu (Pa s).
    pub fn mu(&self) -> f64 {
        self.rho0 * self.nu
    }

    /// Analytic v_x at height y and time t, the flow starting from rest.
    pub fn vx(&self, y: f64, t: f64) -> f64 {
        match self.kind {
            SceneKind::Poiseuille => analytic_vx(y, t, self.gap, self.nu, self.body_force),
            SceneKind::Kolmogorov => {
                kolmogorov::analytic_vx(y, t, self.gap, self.nu, self.body_force)
            }
        }
    }

    /// Is the body force uniform (the channel's F), or does it vary with y?
    pub fn uniform_force(&self) -> bool {
        self.kind == SceneKind::Poiseuille
    }

    /// The body force per unit mass along x at height y (m/s^2): F, or F sin(2 pi y / L).
    pub fn force_at(&self, y: f64) -> f64 {
        match self.kind {
            SceneKind::Poiseuille => self.body_force,
            SceneKind::Kolmogorov => {
                self.body_force * (2.0 * std::f64::consts::PI * y / self.gap).sin()
            }
        }
    }
}
