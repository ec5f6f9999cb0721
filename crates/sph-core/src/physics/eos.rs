//! Equation of state for the weakly compressible fluid (paper section 3.2).

crate::choice! {
    /// Which equation of state closes the system.
    #[derive(Default)]
    pub enum Eos {
        /// p = c^2 rho: the paper's eq. 15 (Morris et al. 1997). Carries a background pressure
        /// c^2 rho0 that a truncated or disordered kernel sum turns into a spurious force.
        #[default]
        Linear = "linear",
        /// p = c^2 (rho - rho0): the same sound speed without the background pressure.
        Offset = "offset",
    }
}

impl Eos {
    /// Pressure (Pa) at density `rho` for sound speed `c` and rest density `rho0`.
    #[inline(always)]
    pub fn pressure(self, rho: f64, c2: f64, rho0: f64) -> f64 {
        match self {
            Eos::Linear => c2 * rho,          // eq. 15
            Eos::Offset => c2 * (rho - rho0), // eq. 15 less its constant part
        }
    }

    /// The density at which the pressure is `p` (the inverse of [`Eos::pressure`]).
    #[inline(always)]
    pub fn density(self, p: f64, c2: f64, rho0: f64) -> f64 {
        match self {
            Eos::Linear => p / c2,
            Eos::Offset => rho0 + p / c2,
        }
    }
}

/// Morris et al. (1997) sound-speed estimate, paper eq. 17:
/// c^2 = max(V0^2 / delta, nu V0 / (delta L), F L / delta).
pub fn morris_sound_speed(v0: f64, nu: f64, length: f64, body_force: f64, delta: f64) -> f64 {
    let c2 = (v0 * v0 / delta)
        .max(nu * v0 / (delta * length))
        .max(body_force * length / delta);
    c2.sqrt()
}
