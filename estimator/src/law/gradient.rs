//! Normalised gradient law, the textbook baseline:
//!
//! ```text
//! Ẑ' = Γ Yᵀ(X − Y Ẑ) / (1 + ν ‖Y‖²)        per block (‖Y‖² of the block's rows)
//! ```
//!
//! It uses the instantaneous regression only (no P, Q memory), so it converges slowly when the regressor is
//! small, and not at all along unexcited directions. Discretised implicitly, like the adaptive law:
//! (I + c Γ YᵀY) Ẑ_n = Ẑ_n−1 + c Γ YᵀX with c = dt/(1 + ν‖Y‖²), stable for any Γ, ν and dt.
//! The excitation monitor still reports λmin of its own P for this law.

use super::{EstimationLaw, Gain, LawKind, LawSetup, TimeStep, implicit_step, thrust_part};
use crate::Parameters;
use crate::bounds::Bounds;
use crate::error::ConfigError;
use crate::information::{rotational_offset, rotational_part};
use crate::regressor::Regression;

/// Gains of the normalised gradient law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GradientConfig {
    /// Gain Γ \[1/(unit of Y² · s)\], > 0. Default `Scalar(100.0)`.
    pub gain: Gain,
    /// Normalisation ν \[1/unit of Y²\], ≥ 0 (0: unnormalised gradient). Default 1.0.
    pub normalisation: f64,
}

impl Default for GradientConfig {
    fn default() -> Self {
        GradientConfig { gain: Gain::Scalar(100.0), normalisation: 1.0 }
    }
}

/// The normalised gradient law; see the [module documentation](self).
#[derive(Clone, Debug)]
pub struct GradientLaw {
    gamma_inv: Parameters,
    nu: f64,
    z: Parameters,
    bounds: Bounds,
}

impl GradientLaw {
    /// Validates `config` (errors name `law.gradient.*`) and starts from `setup`.
    pub fn new(config: &GradientConfig, setup: &LawSetup) -> Result<Self, ConfigError> {
        let gamma = config.gain.diagonal("law.gradient.gain")?;
        let nu = config.normalisation;
        if !(nu.is_finite() && nu >= 0.0) {
            return Err(ConfigError::out_of_range("law.gradient.normalisation", "finite and >= 0", nu));
        }
        Ok(GradientLaw { gamma_inv: gamma.map(|g| 1.0 / g), nu, z: setup.initial_estimate, bounds: setup.bounds })
    }
}

impl EstimationLaw for GradientLaw {
    fn kind(&self) -> LawKind {
        LawKind::Gradient
    }

    fn update(&mut self, regression: &Regression, dt: TimeStep) {
        let s = dt.seconds();
        let t = regression.thrust_stats();
        let c = s / (1.0 + self.nu * t.yty.trace());
        self.z[0] = implicit_step(&thrust_part(&self.z), &thrust_part(&self.gamma_inv), &t.yty, &t.ytx, c)[0];
        for j in 0..3 {
            let r = regression.rotational_stats(j);
            let c = s / (1.0 + self.nu * r.yty.trace());
            let zj =
                implicit_step(&rotational_part(&self.z, j), &rotational_part(&self.gamma_inv, j), &r.yty, &r.ytx, c);
            self.z.fixed_rows_mut::<2>(rotational_offset(j)).copy_from(&zj);
        }
        self.bounds.project(&mut self.z);
    }

    fn estimate(&self) -> Parameters {
        self.z
    }
}
