//! Leap-frog time integration as in Liu & Liu (2003), section 4.4.3 and their code: densities
//! and velocities live at half steps, positions at whole steps, and the rates are evaluated once
//! per step at whole steps from a predicted state:
//!
//! - first step:   rho^{1/2} = rho^0 + dt/2 drho^0,  v^{1/2} = v^0 + dt/2 a^0
//! - later steps:  rho^{n+1/2} = rho^{n-1/2} + dt drho^n,  v^{n+1/2} = v^{n-1/2} + dt a^n
//! - positions:    x^{n+1} = x^n + dt v^{n+1/2}
//! - prediction of the whole-step state for the next rates (and for every diagnostic):
//!   rho^{n+1} = rho^{n+1/2} + dt/2 drho^n,  v^{n+1} = v^{n+1/2} + dt/2 a^n.

use serde::{Deserialize, Serialize};

/// The time integrator.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum TimeIntegrator {
    /// Liu & Liu (2003) leap-frog, second order, one rate evaluation per step.
    #[default]
    LeapFrog,
}

/// Half-step state and the update of one array.
#[derive(Clone, Debug, Default)]
pub(crate) struct HalfStep {
    pub vx: Vec<f64>,
    pub vy: Vec<f64>,
    pub rho: Vec<f64>,
}

/// x^{n+1/2}-style kick of one quantity: `half` is q^{n-1/2} (or q^0 on the first step),
/// `whole` becomes the predicted q^{n+1}. Returns nothing; the arrays are updated in place.
#[inline(always)]
pub(crate) fn kick(half: &mut f64, whole: &mut f64, rate: f64, dt: f64, first: bool) {
    if first {
        *half = *whole + 0.5 * dt * rate;
    } else {
        *half += dt * rate;
    }
    *whole = *half + 0.5 * dt * rate;
}
