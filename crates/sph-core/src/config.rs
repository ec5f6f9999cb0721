//! A run's configuration, its validation into working values, and the derived quantities
//! (sound speed, time-step limits) a report states.

use crate::correction::Scheme;
use crate::health::Limits;
use crate::integrate::StepLimits;
use crate::kernel::KernelKind;
use crate::physics::eos::{morris_sound_speed, Eos};
use crate::scene::{Drive, Layout, Scene, SceneKind};
pub use crate::terms::Viscosity;
use crate::terms::{
    self, DensityDiffusion, Optional, PressureGradient, Shifting, TransportVelocity, Xsph,
};
use crate::wall::WallConfig;
use serde::{Deserialize, Serialize};

crate::choice! {
    /// How densities are found.
    #[derive(Default)]
    pub enum DensityModel {
        /// The continuity equation of eq. 11, discretised by the scheme.
        #[default]
        Continuity = "continuity",
        /// rho_i from sum_j m_j W_ij (Monaghan 1992) every step, through the scheme's value
        /// operator (normalised for CSPM, eq. 22 for FPM).
        Summation = "summation",
    }
}

/// Everything a run needs; the defaults are the paper's setup as literally stated.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RunConfig {
    /// The flow, its box, fluid and forcing (`scene.kind`: the paper's channel by default).
    pub scene: Scene,
    pub layout: Layout,
    pub scheme: Scheme,
    pub kernel: KernelKind,
    /// h / dx (the paper: 1.1).
    pub h_ratio: f64,
    pub eos: Eos,
    /// Continuity equation (the paper's eq. 11) or density summation.
    pub density: DensityModel,
    /// The viscous term: eq. 14's stress form or Morris's Laplacian.
    pub viscosity: Viscosity,
    /// The corrected schemes' pressure gradient: their own operator (the paper's) or the
    /// conservative form of SPH (Monaghan 1992). Left out of a written configuration at the
    /// paper's.
    #[serde(skip_serializing_if = "PressureGradient::is_scheme")]
    pub pressure_gradient: PressureGradient,
    /// delta of delta-SPH density diffusion (Molteni & Colagrossi 2009; they use 0.1); 0, the
    /// paper's, is off. With the continuity equation only.
    pub density_diffusion: DensityDiffusion,
    /// C of Xu et al. (2009) particle shifting (they use 0.01-0.1); 0, the paper's, is off.
    pub shifting: Shifting,
    /// eps of XSPH velocity averaging in the position update (Monaghan 1989; Liu & Liu's code
    /// uses 0.3); 0, the paper's, is off.
    pub xsph: Xsph,
    /// Background pressure of the transport-velocity formulation (Adami, Hu & Adams 2013), in
    /// units of rho0 c^2; 0, the paper's, is off. Left out of a written configuration when off.
    #[serde(skip_serializing_if = "TransportVelocity::is_off")]
    pub transport_velocity: TransportVelocity,
    /// Sound speed c (m/s). `None`: Morris's estimate, paper eq. 17, with `delta`.
    pub sound_speed: Option<f64>,
    /// Relative density variation delta for eq. 17 (Morris: 0.01).
    pub delta: f64,
    pub wall: WallConfig,
    /// Time step (s) of the leap-frog integrator; the paper: 1e-4.
    pub dt: f64,
    /// Neighbour-list skin, in units of h. Small by default: on the lattice with h = 1.1 dx the
    /// sqrt(5) dx ring of neighbours lies just beyond the support (2.2 dx), and a skin that
    /// reaches it carries 8 dead entries per particle through every pass; particles move about
    /// 1e-4 dx per step, so a 0.02 h skin is rebuilt only every ~100 steps.
    pub skin_ratio: f64,
    /// CSPM, KGC and FPM: a row whose correction has a condition number above this falls back
    /// to conventional SPH for that step. The number is the scheme's own: CSPM max/min of the
    /// diagonal moments A_xx, A_yy; KGC the 1-norm condition number of A; FPM that of eq. 22's
    /// matrix in scaled form.
    pub cond_limit: f64,
    /// The bounds of a sane state the step checks (density band, fallback rate, the state's
    /// stable step against dt); a run that leaves them ends as diverged.
    pub limits: Limits,
}

impl Default for RunConfig {
    fn default() -> Self {
        RunConfig {
            scene: Scene::default(),
            layout: Layout::Lattice,
            scheme: Scheme::Sph,
            kernel: KernelKind::CubicSpline,
            h_ratio: 1.1,
            eos: Eos::Linear,
            density: DensityModel::Continuity,
            viscosity: Viscosity::Stress,
            pressure_gradient: PressureGradient::Scheme,
            density_diffusion: DensityDiffusion::default(),
            shifting: Shifting::default(),
            xsph: Xsph::default(),
            transport_velocity: TransportVelocity::default(),
            sound_speed: None,
            delta: 0.01,
            wall: WallConfig::default(),
            dt: 1e-4,
            skin_ratio: 0.02,
            cond_limit: 1e8,
            limits: Limits::default(),
        }
    }
}

pub use crate::error::ConfigError;

use ConfigError as E;

fn check(
    ok: bool,
    field: &'static str,
    value: impl ToString,
    allowed: &'static str,
) -> Result<(), ConfigError> {
    E::check(ok, field, value, allowed)
}

fn positive(x: f64) -> bool {
    x.is_finite() && x > 0.0
}

impl RunConfig {
    /// Check every field against its allowed range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.validate_box()?;
        self.validate_scene_needs()?;
        self.validate_layout()?;
        let cx = self.context();
        for t in self.optional() {
            t.validate(&cx)?;
        }
        self.validate_numerics()?;
        self.validate_walls()?;
        // Both set the velocity of the position update; one run takes one of them.
        check(
            self.transport_velocity.is_off() || self.xsph.eps == 0.0,
            "transport_velocity",
            self.transport_velocity.pb,
            "0 with xsph > 0 (both set the position update's velocity)",
        )?;
        self.limits.validate()?;
        Ok(())
    }

    /// The box, the fluid and the forcing: finite and positive, a square lattice.
    fn validate_box(&self) -> Result<(), ConfigError> {
        let s = &self.scene;
        check(positive(s.gap), "scene.gap", s.gap, "a finite length > 0 m")?;
        check(
            positive(s.width),
            "scene.width",
            s.width,
            "a finite length > 0 m",
        )?;
        check(
            positive(s.rho0),
            "scene.rho0",
            s.rho0,
            "a finite density > 0 kg/m^3",
        )?;
        check(
            positive(s.nu),
            "scene.nu",
            s.nu,
            "a finite viscosity > 0 m^2/s",
        )?;
        check(
            s.body_force.is_finite() && s.body_force >= 0.0,
            "scene.body_force",
            s.body_force,
            "a finite value >= 0 m/s^2",
        )?;
        check(
            (2..=4096).contains(&s.nx),
            "scene.nx",
            s.nx,
            "2..=4096 columns",
        )?;
        check(
            (2..=4096).contains(&s.ny),
            "scene.ny",
            s.ny,
            "2..=4096 rows",
        )?;
        let aspect = (s.width / s.nx as f64) / s.dx();
        check(
            (aspect - 1.0).abs() < 1e-9,
            "scene.nx",
            s.nx,
            "width / nx equal to gap / ny (a square lattice)",
        )?;
        Ok(())
    }

    /// What the scene refuses of its own parameters, of the walls and of the layout.
    fn validate_scene_needs(&self) -> Result<(), ConfigError> {
        let s = &self.scene;
        // What the scene refuses of its own parameters, then what its drive needs of the walls.
        let flow = s.flow();
        flow.check(s)?;
        if flow.drive() == Drive::Plate {
            check(
                self.wall.treatment.kind() != crate::wall::WallKind::Repulsive,
                "wall",
                self.wall.treatment.name(),
                "morris or adami: the repulsive row shows the fluid no tangential velocity, so it cannot move the plate (no-slip)",
            )?;
        }
        if !s.has_walls() {
            // A doubly periodic scene: the mesh is cut to a bounded rectangle, and walls
            // have nowhere to stand.
            check(
                !matches!(self.layout, Layout::Mesh(_)),
                "layout",
                self.layout.name(),
                "lattice or jittered: a scene periodic in y (kolmogorov, taylor-green) has no boundary for the mesh",
            )?;
            check(
                self.wall == WallConfig::default(),
                "wall",
                self.wall.treatment.name(),
                "the default (unset): a scene periodic in y (kolmogorov, taylor-green) has no walls",
            )?;
        }
        Ok(())
    }

    /// The layout's parameters: the jitter's amplitude, the mesh's refinement (meshed here).
    fn validate_layout(&self) -> Result<(), ConfigError> {
        let s = &self.scene;
        if let Layout::Jittered { amplitude, .. } = self.layout {
            check(
                amplitude.is_finite() && (0.0..=0.5).contains(&amplitude),
                "layout.amplitude",
                amplitude,
                "0..=0.5 (in units of dx)",
            )?;
        }
        if let Layout::Mesh(m) = self.layout {
            check(
                m.max_area.is_finite() && (0.2..=4.0).contains(&m.max_area),
                "layout.max_area",
                m.max_area,
                "0.2..=4 (in units of dx^2)",
            )?;
            check(
                m.min_angle_deg.is_finite() && (10.0..=30.0).contains(&m.min_angle_deg),
                "layout.min_angle_deg",
                m.min_angle_deg,
                "10..=30 degrees",
            )?;
            check(
                m.seed_points <= 20,
                "layout.seed_points",
                m.seed_points,
                "0..=20",
            )?;
            if let Some(k) = m.h_factor {
                check(
                    k.is_finite() && (0.5..=3.0).contains(&k),
                    "layout.h_factor",
                    k,
                    "0.5..=3 (h / sqrt(area))",
                )?;
            }
            // Meshing is cheap (milliseconds): refuse parameters it cannot meet here, before
            // any run of an ensemble starts.
            if let Err(e) = crate::scene::mesh::triangulate(s.width, s.gap, s.dx(), &m) {
                return Err(ConfigError {
                    field: "layout",
                    value: e.to_string(),
                    allowed: "mesh parameters the refinement can meet",
                });
            }
        }
        Ok(())
    }

    /// The smoothing length, sound speed, step, skin and the corrected schemes' limits.
    fn validate_numerics(&self) -> Result<(), ConfigError> {
        check(
            self.h_ratio.is_finite() && (0.5..=3.0).contains(&self.h_ratio),
            "h_ratio",
            self.h_ratio,
            "0.5..=3.0 (h / dx)",
        )?;
        if let Some(c) = self.sound_speed {
            check(positive(c), "sound_speed", c, "a finite speed > 0 m/s")?;
        }
        check(
            self.delta.is_finite() && self.delta > 0.0 && self.delta < 1.0,
            "delta",
            self.delta,
            "0 < delta < 1",
        )?;
        check(positive(self.dt), "dt", self.dt, "a finite time step > 0 s")?;
        check(
            self.skin_ratio.is_finite() && (0.0..=2.0).contains(&self.skin_ratio),
            "skin_ratio",
            self.skin_ratio,
            "0..=2 (in units of h)",
        )?;
        check(
            self.cond_limit.is_finite() && self.cond_limit >= 1.0,
            "cond_limit",
            self.cond_limit,
            ">= 1",
        )?;
        Ok(())
    }

    /// The wall rows' placement and the treatment's own parameters.
    fn validate_walls(&self) -> Result<(), ConfigError> {
        let w = &self.wall;
        check(
            w.x_offset.is_finite() && (-1.0..=1.0).contains(&w.x_offset),
            "wall.x_offset",
            w.x_offset,
            "-1..=1 (in units of dx)",
        )?;
        check(
            w.spacing.is_finite() && (0.1..=4.0).contains(&w.spacing),
            "wall.spacing",
            w.spacing,
            "0.1..=4 (in units of dx)",
        )?;
        w.treatment.validate()?;
        Ok(())
    }

    /// The optional physics, one entry per field that holds a piece of it ([`crate::terms`]),
    /// in the order the step applies them: validation, the step, the command line's options
    /// and the descriptions all read this list.
    pub fn optional(&self) -> [&dyn Optional; 6] {
        [
            &self.viscosity,
            &self.pressure_gradient,
            &self.density_diffusion,
            &self.shifting,
            &self.xsph,
            &self.transport_velocity,
        ]
    }

    /// What the optional physics reads of the rest of the configuration.
    pub fn context(&self) -> terms::Context {
        terms::Context {
            continuity: self.density == DensityModel::Continuity,
            mu: self.scene.mu(),
            c: self.sound_speed(),
            dx: self.scene.dx(),
            walls: self.scene.has_walls(),
            corrected: self.scheme != Scheme::Sph,
            rho0: self.scene.rho0,
            dt: self.dt,
            walls_fill_support: !self.scene.has_walls() || {
                let (dx, reach) = (self.scene.dx(), self.kappa() * self.h());
                let depths = self.wall.treatment.depths(dx, reach);
                depths.len() > 1
                    && depths.iter().fold(0.0, |m: f64, &d| m.max(d)) + 0.5 * dx >= reach
            },
        }
    }

    /// This configuration with the scene of `kind` at its defaults ([`Scene::of`]), and the
    /// run settings a scene needs where the paper's do not fit its scales
    /// ([`SceneKind::own_dt`], [`SceneKind::own_skin_ratio`]; a plate-driven flow's walls
    /// become Morris's rows if they were the repulsive row, which cannot move).
    pub fn with_scene(self, kind: SceneKind) -> RunConfig {
        // A moving plate needs walls that can move: Morris's rows unless such a wall is set.
        let wall = if kind.flow().drive() == Drive::Plate
            && self.wall.treatment.kind() == crate::wall::WallKind::Repulsive
        {
            self.wall.with_kind(crate::wall::WallKind::Morris)
        } else {
            self.wall
        };
        RunConfig {
            scene: Scene::of(kind),
            wall,
            dt: kind.own_dt().unwrap_or(self.dt),
            skin_ratio: kind.own_skin_ratio().unwrap_or(self.skin_ratio),
            ..self
        }
    }

    /// This configuration with the run of the scene's reference case ([`crate::scene::Flow::reference_case`]):
    /// its scheme, kernel, h / dx, equation of state and shifting; the rest is kept.
    pub fn with_reference_case(self) -> RunConfig {
        let r = self.scene.flow().reference_case();
        RunConfig {
            scheme: r.scheme,
            kernel: r.kernel,
            h_ratio: r.h_ratio,
            eos: r.eos,
            shifting: Shifting {
                c: r.shifting,
                ..self.shifting
            },
            ..self
        }
    }

    /// Smoothing length of the lattice (m).
    pub fn h(&self) -> f64 {
        self.h_ratio * self.scene.dx()
    }

    /// The smallest fluid smoothing length (m): h for the lattices, the smallest triangle's
    /// for the mesh (which sets the step limits).
    pub fn h_min(&self) -> f64 {
        match self.layout {
            Layout::Mesh(_) => crate::scene::fluid_layout(&self.scene, self.layout, self.h())
                .ok()
                .and_then(|s| s.iter().map(|s| s.h).min_by(f64::total_cmp))
                .unwrap_or(self.h()),
            _ => self.h(),
        }
    }

    /// The sound speed in force: given, or paper eq. 17 with L = l and V0 = v0.
    pub fn sound_speed(&self) -> f64 {
        self.sound_speed.unwrap_or_else(|| {
            let s = &self.scene;
            morris_sound_speed(s.v0(), s.nu, s.gap, s.body_force, self.delta)
        })
    }

    /// Kernel support in units of h.
    pub fn kappa(&self) -> f64 {
        self.kernel.support()
    }

    /// The explicit time-step limits for this configuration, at the smallest h.
    pub fn step_limits(&self) -> StepLimits {
        StepLimits::new(
            self.h_min(),
            self.sound_speed(),
            self.scene.nu,
            self.scene.body_force,
        )
    }
}
