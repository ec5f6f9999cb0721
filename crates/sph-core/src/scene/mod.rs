//! Scenes: small periodic flows with analytic solutions, each modelling only what it needs.
//!
//! - [`SceneKind::Poiseuille`], the paper's (section 3.3): periodic in x, plates at y = 0 and
//!   y = l, a uniform body force; the analytic transient of Morris et al. (1997).
//! - [`SceneKind::Kolmogorov`]: the same box periodic in y too, with no walls, driven by
//!   F sin(2 pi y / L) ([`kolmogorov`]); its steady peak speed is the paper's v0 by default, so
//!   that what a study learns about drift in the channel can be asked again with the walls
//!   removed.
//! - [`SceneKind::Couette`]: the channel unforced, its upper plate moving at V0 ([`couette`];
//!   Morris et al. 1997's transient), for the wall treatments that can move a wall.
//! - [`SceneKind::TaylorGreen`]: the decaying vortex array of a doubly periodic unit box at
//!   U = 1, Re = 100 ([`taylor_green`]), started from its exact velocity and pressure; the
//!   field's standard test of particle disorder.
//!
//! The layouts ([`layout`]) are the same for every scene; the mesh needs a boundary and is
//! refused without walls.

pub mod couette;
pub mod kolmogorov;
pub mod layout;
pub mod mesh;
pub mod poiseuille;
pub mod taylor_green;

use crate::error::ConfigError;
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
        /// The Taylor-Green vortex in a doubly periodic unit box, no walls, no forcing.
        TaylorGreen = "taylor-green",
        /// The channel unforced, its upper plate moving along x (plane Couette flow from rest).
        Couette = "couette",
    }
}

/// How a scene's flow is driven, which decides what its parameters may be.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Drive {
    /// A body force along x, uniform (the channel's F) or varying with y (F sin(2 pi y / L)).
    BodyForce { uniform: bool },
    /// The upper plate moving along x at `u0` (plane Couette flow): no body force.
    Plate,
    /// Nothing: the flow decays from its initial state at amplitude `u0` (the vortex).
    Decay,
}

/// The check every scene without a set velocity makes: it starts from rest.
fn at_rest(s: &Scene) -> Result<(), ConfigError> {
    ConfigError::check(
        s.u0 == 0.0,
        "scene.u0",
        s.u0,
        "0: a forced scene starts from rest (only a decaying or plate-driven scene sets a velocity)",
    )
}

/// The check of a set velocity (the vortex's U, the plate's V0): a speed in (0, 1e3] m/s.
fn set_speed(s: &Scene, allowed: &'static str) -> Result<(), ConfigError> {
    ConfigError::check(
        s.u0.is_finite() && s.u0 > 0.0 && s.u0 <= 1e3,
        "scene.u0",
        s.u0,
        allowed,
    )
}

/// The check of an unforced scene: no body force.
fn unforced(s: &Scene, allowed: &'static str) -> Result<(), ConfigError> {
    ConfigError::check(
        s.body_force == 0.0,
        "scene.body_force",
        s.body_force,
        allowed,
    )
}

/// The run a scene is shown with when nothing else is asked (`sphx run --scene NAME` alone):
/// the setup of its committed reference run, with its horizon and sampling.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceCase {
    pub scheme: crate::correction::Scheme,
    pub kernel: crate::kernel::KernelKind,
    /// h / dx.
    pub h_ratio: f64,
    pub eos: crate::physics::eos::Eos,
    /// C of Xu et al.'s (2009) particle shifting; 0 is off.
    pub shifting: f64,
    /// The horizon (s).
    pub horizon_s: f64,
    /// The sampling interval (s).
    pub sample_interval_s: f64,
}

/// What a flow answers, implemented once per scene in the scene's own file; every method is
/// required, so that a new scene must answer each question. [`SceneKind::flow`] is the one
/// place a kind becomes its implementation.
pub trait Flow: Sync {
    /// The flow in words, for messages ("the Taylor-Green vortex").
    fn words(&self) -> &'static str;
    /// Its parameters at their defaults ([`Scene::of`]).
    fn defaults(&self) -> Scene;
    /// Plates at y = 0 and y = gap; otherwise the box is periodic in y.
    fn has_walls(&self) -> bool;
    /// What drives it.
    fn drive(&self) -> Drive;
    /// Is the flow parallel (v_x depending on y alone, v_y = 0)?
    fn parallel(&self) -> bool;
    /// The time step (s) where the paper's 1e-4 s does not fit its scales.
    fn own_dt(&self) -> Option<f64>;
    /// The neighbour-list skin (in h) where the paper's 0.02 h does not fit its speeds.
    fn own_skin_ratio(&self) -> Option<f64>;
    /// The velocity scale v0 (m/s).
    fn v0(&self, s: &Scene) -> f64;
    /// The velocity scale at time t (m/s) errors are measured against.
    fn amplitude(&self, s: &Scene, t: f64) -> f64;
    /// The exact velocity (v_x, v_y) at (x, y) and time t (m/s), from the state at t = 0.
    fn velocity(&self, s: &Scene, x: f64, y: f64, t: f64) -> (f64, f64);
    /// The exact pressure about its mean at (x, y) and time t (Pa).
    fn pressure(&self, s: &Scene, x: f64, y: f64, t: f64) -> f64;
    /// The body force per unit mass along x at height y (m/s^2).
    fn force_at(&self, s: &Scene, y: f64) -> f64;
    /// The run it is shown with by default.
    fn reference_case(&self) -> ReferenceCase;
    /// Refuse the parameters it cannot take (its velocity, force, box); the error names the
    /// field and what is allowed.
    fn check(&self, s: &Scene) -> Result<(), ConfigError>;
}

impl SceneKind {
    /// The scene's implementation: the one match from a kind to its flow.
    pub fn flow(self) -> &'static dyn Flow {
        match self {
            SceneKind::Poiseuille => &poiseuille::Poiseuille,
            SceneKind::Kolmogorov => &kolmogorov::Kolmogorov,
            SceneKind::TaylorGreen => &taylor_green::TaylorGreen,
            SceneKind::Couette => &couette::Couette,
        }
    }

    /// Does the scene have walls (plates at y = 0 and y = gap)? Otherwise it is periodic in y.
    pub fn has_walls(self) -> bool {
        self.flow().has_walls()
    }

    /// Does the flow decay from an initial state (rather than being driven to a steady one)?
    pub fn decays(self) -> bool {
        self.flow().drive() == Drive::Decay
    }

    /// The time step (s) a scene takes where the paper's 1e-4 s does not fit its scales.
    pub fn own_dt(self) -> Option<f64> {
        self.flow().own_dt()
    }

    /// The neighbour-list skin (in h) a scene takes where the paper's 0.02 h does not fit.
    pub fn own_skin_ratio(self) -> Option<f64> {
        self.flow().own_skin_ratio()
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
    /// The velocity a scene sets rather than drives (m/s): the initial amplitude U of the
    /// Taylor-Green vortex, the upper plate's speed V0 of Couette flow; 0 for the forced flows,
    /// and left out of their files.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub u0: f64,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl Default for Scene {
    /// The paper's channel ([`poiseuille::Poiseuille`]).
    fn default() -> Self {
        poiseuille::Poiseuille.defaults()
    }
}

impl Scene {
    /// The scene of this kind with its default parameters ([`Flow::defaults`]).
    pub fn of(kind: SceneKind) -> Scene {
        kind.flow().defaults()
    }

    /// The scene's flow ([`SceneKind::flow`]).
    pub fn flow(&self) -> &'static dyn Flow {
        self.kind.flow()
    }

    /// Does the scene have walls? Otherwise it is periodic in y.
    pub fn has_walls(&self) -> bool {
        self.kind.has_walls()
    }

    /// Lattice spacing dx = l / ny (m); equal to width / nx for a square lattice.
    pub fn dx(&self) -> f64 {
        self.gap / self.ny as f64
    }

    /// The velocity scale v0 (m/s): the steady centreline speed F l^2 / (8 nu) of the
    /// channel, the steady peak F L^2 / (4 pi^2 nu) of Kolmogorov flow, the initial amplitude
    /// U of the Taylor-Green vortex, the upper plate's speed V0 of Couette flow.
    pub fn v0(&self) -> f64 {
        self.flow().v0(self)
    }

    /// The speed of the upper plate along x (m/s): V0 for a plate-driven flow, 0 otherwise.
    pub fn top_velocity(&self) -> f64 {
        match self.flow().drive() {
            Drive::Plate => self.u0,
            Drive::BodyForce { .. } | Drive::Decay => 0.0,
        }
    }

    /// Does the flow decay from its initial state (Taylor-Green)? Its errors are then measured
    /// against the current amplitude [`Scene::amplitude`], not v0.
    pub fn decays(&self) -> bool {
        self.kind.decays()
    }

    /// The velocity scale at time t (m/s) errors are measured against: v0 for the driven
    /// flows, U e^{bt} for the Taylor-Green vortex.
    pub fn amplitude(&self, t: f64) -> f64 {
        self.flow().amplitude(self, t)
    }

    /// Reynolds number v0 l / nu.
    pub fn reynolds(&self) -> f64 {
        self.v0() * self.gap / self.nu
    }

    /// Dynamic viscosity mu = rho0 nu (Pa s).
    pub fn mu(&self) -> f64 {
        self.rho0 * self.nu
    }

    /// Analytic v_x at height y and time t of a parallel flow (the channels, Kolmogorov flow),
    /// starting from rest; NaN for a flow that is not parallel (the Taylor-Green vortex, whose
    /// velocity depends on x too: [`Scene::velocity`]).
    pub fn vx(&self, y: f64, t: f64) -> f64 {
        if self.parallel() {
            self.flow().velocity(self, 0.0, y, t).0
        } else {
            f64::NAN
        }
    }

    /// Is the flow parallel (v_x depending on y alone, v_y = 0)?
    pub fn parallel(&self) -> bool {
        self.flow().parallel()
    }

    /// The analytic velocity (v_x, v_y) at (x, y) and time t (m/s).
    pub fn velocity(&self, x: f64, y: f64, t: f64) -> (f64, f64) {
        self.flow().velocity(self, x, y, t)
    }

    /// The analytic pressure at (x, y) and time t about its mean (Pa): the Taylor-Green
    /// vortex's; 0 for the parallel flows, whose pressure is uniform.
    pub fn pressure(&self, x: f64, y: f64, t: f64) -> f64 {
        self.flow().pressure(self, x, y, t)
    }

    /// Is there a body force? (The Taylor-Green vortex decays unforced; Couette flow is
    /// driven by its plate.)
    pub fn forced(&self) -> bool {
        matches!(self.flow().drive(), Drive::BodyForce { .. })
    }

    /// Is the body force uniform (the channel's F), or does it vary with y?
    pub fn uniform_force(&self) -> bool {
        self.flow().drive() == Drive::BodyForce { uniform: true }
    }

    /// The body force per unit mass along x at height y (m/s^2): F, or F sin(2 pi y / L).
    pub fn force_at(&self, y: f64) -> f64 {
        self.flow().force_at(self, y)
    }
}
