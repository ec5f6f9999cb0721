//! Named setups (`--variant`): each a list of overrides on the reproduction's case, resolved by
//! the one resolver. The other options and `--set` apply on top.

use super::resolve::{resolve_strict, Override, SetupError};
use sph_core::RunConfig;

/// A named setup.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Variant {
    /// The paper as literally stated: one repulsive wall row, p = c^2 rho, continuity.
    Literal,
    /// The search's closest to the paper's Fig. 3 within its open choices: Morris walls,
    /// p = c^2 (rho - rho0), density summation (reports/search/search.md).
    MorrisOffsetSummation,
    /// The most accurate setup of FPM's error budget on the lattice that costs no more: the
    /// Wendland C4 kernel at h = 1.0 dx (support 2h as the cubic spline's, fewer neighbours than
    /// at the paper's 1.1 dx).
    #[value(name = "wendland-c4-h1")]
    WendlandC4H1,
    /// What holds FPM on disordered particles: Morris's multi-row walls extrapolating without
    /// their cap (beta_max 10: Morris et al.'s 1.5 bends the extrapolation on the lattice's own
    /// first rows) and particle shifting C = 0.1 (Xu et al. 2009) along the plates only within
    /// 1 dx of them (Lind et al. 2012); for FPM (reports/studies/disorder-survival-meshes).
    IrregularStable,
}

impl Variant {
    /// Its overrides.
    pub fn overrides(self) -> Vec<Override> {
        match self {
            Variant::Literal => Vec::new(),
            Variant::MorrisOffsetSummation => vec![
                Override::new("wall", "morris"),
                Override::new("wall.x_offset", 0.0),
                Override::new("eos", "offset"),
                Override::new("density", "summation"),
            ],
            Variant::WendlandC4H1 => vec![
                Override::new("kernel", "wendland-c4"),
                Override::new("h_ratio", 1.0),
            ],
            Variant::IrregularStable => vec![
                Override::new("wall", "morris"),
                Override::new("wall.treatment.beta_max", 10.0),
                Override::new("shifting", 0.1),
                Override::new("shifting_wall_band", 1.0),
            ],
        }
    }

    /// The named setup on `base`.
    pub fn config(self, base: RunConfig) -> Result<RunConfig, SetupError> {
        resolve_strict(base, &self.overrides())
    }

    pub fn name(self) -> String {
        use clap::ValueEnum;
        self.to_possible_value()
            .map_or(String::new(), |p| p.get_name().to_string())
    }
}
