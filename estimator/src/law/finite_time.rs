//! Finite-time law (Na et al.), on the P, Q of eq. (7) and W of eq. (9):
//!
//! ```text
//! Ẑ' = −Γ W/(‖W‖ + ε)        per block, W = P Ẑ − Q
//! ```
//!
//! Far from the solution (‖W‖ ≫ ε) the estimate moves at the constant speed Γ in the direction −W/‖W‖ and
//! reaches the boundary layer in finite time; inside it (‖W‖ ≪ ε) the law is the linear law Ẑ' = −(Γ/ε) W.
//!
//! Discretisation. With ε > 0, each step solves (I + s Γ P) Ẑ_n = Ẑ_n−1 + s Γ Q with s = dt/(‖W_n−1‖ + ε), the
//! normaliser frozen at the start of the step: the constant-speed phase is unchanged, and the linear phase is
//! integrated implicitly, so no choice of Γ, ε or dt makes it unstable, and on exact data the steady error is at
//! round-off. With ε = 0 (allowed only with [`FiniteTimeConfig::allow_chattering`], to demonstrate it) the law is
//! the sign-like Ẑ' = −Γ W/‖W‖, stepped explicitly as any implementation of it would be: every step has length
//! dt·Γ, so the estimate never settles but chatters about the solution with amplitude ≈ Γ·dt.
//!
//! The normalisation is per block, so the four blocks stay independent (a large W of the thrust block does not
//! slow the rotational ones).

use super::{EstimationLaw, Gain, LawKind, LawSetup, TimeStep, implicit_step, thrust_part};
use crate::Parameters;
use crate::bounds::Bounds;
use crate::error::ConfigError;
use crate::information::{BlockInformation, Forgetting, Information, rotational_offset, rotational_part};
use crate::linalg::SmallSym;
use crate::regressor::Regression;
use nalgebra::{SMatrix, SVector};

/// Gains of the finite-time law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FiniteTimeConfig {
    /// Forgetting rate ℓ of P and Q \[1/s\], ≥ 0. Default 1.0.
    pub forgetting_per_s: f64,
    /// Gain Γ: the speed of the estimate far from the solution \[unit of the parameter / s\], > 0.
    /// Default `Scalar(10.0)`.
    pub gain: Gain,
    /// Boundary layer ε \[unit of W\], > 0 (= 0 only with `allow_chattering`). Default 1e-3.
    pub boundary_layer: f64,
    /// Accept ε = 0, to demonstrate the chattering of the pure sign-like law. Default `false`.
    pub allow_chattering: bool,
}

impl Default for FiniteTimeConfig {
    fn default() -> Self {
        FiniteTimeConfig {
            forgetting_per_s: 1.0,
            gain: Gain::Scalar(10.0),
            boundary_layer: 1e-3,
            allow_chattering: false,
        }
    }
}

/// The finite-time law; see the [module documentation](self).
#[derive(Clone, Debug)]
pub struct FiniteTimeLaw {
    info: Information,
    forgetting: Forgetting,
    gamma: Parameters,
    gamma_inv: Parameters,
    epsilon: f64,
    z: Parameters,
    bounds: Bounds,
}

fn block_step<const N: usize>(
    z: &SVector<f64, N>,
    gamma: &SVector<f64, N>,
    gamma_inv: &SVector<f64, N>,
    b: &BlockInformation<N>,
    epsilon: f64,
    dt_s: f64,
) -> SVector<f64, N>
where
    SMatrix<f64, N, N>: SmallSym<N>,
{
    let w = b.w(z);
    let norm = w.norm();
    if epsilon > 0.0 {
        implicit_step(z, gamma_inv, &b.p, &b.q, dt_s / (norm + epsilon))
    } else if norm > 0.0 && norm.is_finite() {
        z - gamma.component_mul(&w) * (dt_s / norm)
    } else {
        *z
    }
}

impl FiniteTimeLaw {
    /// Validates `config` (errors name `law.finite_time.*`) and starts from `setup`.
    pub fn new(config: &FiniteTimeConfig, setup: &LawSetup) -> Result<Self, ConfigError> {
        let forgetting = Forgetting::new(config.forgetting_per_s, "law.finite_time.forgetting_per_s")?;
        let gamma = config.gain.diagonal("law.finite_time.gain")?;
        let e = config.boundary_layer;
        let valid = e.is_finite() && (e > 0.0 || (e == 0.0 && config.allow_chattering));
        if !valid {
            let requirement = if config.allow_chattering {
                "finite and >= 0"
            } else {
                "finite and > 0 (0 only with allow_chattering)"
            };
            return Err(ConfigError::out_of_range("law.finite_time.boundary_layer", requirement, e));
        }
        Ok(FiniteTimeLaw {
            info: Information::default(),
            forgetting,
            gamma,
            gamma_inv: gamma.map(|g| 1.0 / g),
            epsilon: e,
            z: setup.initial_estimate,
            bounds: setup.bounds,
        })
    }
}

impl EstimationLaw for FiniteTimeLaw {
    fn kind(&self) -> LawKind {
        LawKind::FiniteTime
    }

    fn update(&mut self, regression: &Regression, dt: TimeStep) {
        let (decay, weight) = self.forgetting.coefficients(dt);
        self.info.accumulate(regression, decay, weight);
        let s = dt.seconds();
        let z0 = block_step(
            &thrust_part(&self.z),
            &thrust_part(&self.gamma),
            &thrust_part(&self.gamma_inv),
            &self.info.thrust,
            self.epsilon,
            s,
        );
        self.z[0] = z0[0];
        for (j, b) in self.info.rotational.iter().enumerate() {
            let zj = block_step(
                &rotational_part(&self.z, j),
                &rotational_part(&self.gamma, j),
                &rotational_part(&self.gamma_inv, j),
                b,
                self.epsilon,
                s,
            );
            self.z.fixed_rows_mut::<2>(rotational_offset(j)).copy_from(&zj);
        }
        self.bounds.project(&mut self.z);
    }

    fn estimate(&self) -> Parameters {
        self.z
    }

    fn information(&self) -> Option<&Information> {
        Some(&self.info)
    }
}
