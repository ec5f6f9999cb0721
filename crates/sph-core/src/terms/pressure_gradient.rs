//! The pressure gradient of the corrected schemes in the conservative form of SPH:
//!
//! -(grad p / rho)_i = -sum_j m_j (p_i / rho_i^2 + p_j / rho_j^2) grad_i W_ij
//!
//! (Monaghan 1992, eq. 3.3; the pressure part of the paper's eq. 14), with the viscous stress's
//! divergence still from the scheme's corrected gradients (FPM: eq. 22). The pair force
//! m_i m_j (p_i / rho_i^2 + p_j / rho_j^2) grad_i W_ij is antisymmetric in i and j, so the
//! pressure conserves linear momentum on any distribution, as eq. 14 does and the corrected
//! gradient does not; the price is the first-order consistency of the pressure term, which is
//! exactly what FPM restores. Splitting the two isolates whether the growing mode of FPM on
//! disordered particles lives in the asymmetry of its corrected pressure gradient. Not in the
//! paper.

use super::{Context, Optional, Plan};
use crate::error::ConfigError;

crate::choice! {
    /// The `pressure_gradient` field: how the corrected schemes form -grad p / rho.
    #[derive(Default)]
    pub enum PressureGradient {
        /// The scheme's own operator on the total stress (FPM: eq. 22), the paper's.
        #[default]
        Scheme = "scheme",
        /// Monaghan's (1992) symmetric form, antisymmetric pair forces; the viscous stress
        /// through the scheme's corrected gradients. Not the paper's method.
        Conservative = "conservative",
    }
}

impl PressureGradient {
    /// Is it the paper's (the default, left out of a written configuration)?
    pub fn is_scheme(&self) -> bool {
        *self == PressureGradient::Scheme
    }
}

impl Optional for PressureGradient {
    fn field(&self) -> &'static str {
        "pressure_gradient"
    }
    fn flag(&self) -> (&'static str, &'static str, &'static str) {
        (
            "pressure-gradient",
            "FORM",
            "How CSPM, KGC and FPM form the pressure gradient: the scheme's own operator (the \
             paper's) or Monaghan's (1992) conservative symmetric sum",
        )
    }
    fn choices(&self) -> Vec<&'static str> {
        PressureGradient::ALL.iter().map(|v| v.name()).collect()
    }
    fn validate(&self, cx: &Context) -> Result<(), ConfigError> {
        ConfigError::check(
            self.is_scheme() || cx.corrected,
            "pressure_gradient",
            self.name(),
            "scheme with scheme = sph (eq. 14's pressure is the conservative form already)",
        )
    }
    fn describe(&self) -> Option<String> {
        (!self.is_scheme()).then(|| "conservative pressure gradient".to_string())
    }
    fn install(&self, _: &Context, plan: &mut Plan) {
        plan.conservative_pressure = !self.is_scheme();
    }
}
