//! Recursive least squares with exponential forgetting and a bounded covariance, per block.
//!
//! Minimises Σ_n λ^(N−n) ‖X_n − Y_n Z‖² (plus the prior) recursively. Per step: forget once,
//! C ← C/λ, then clamp the eigenvalues of C to at most `max_covariance` (without it, an unexcited direction's
//! covariance grows as λ^(−n): covariance wind-up, and the first excitation after a quiet period throws the
//! estimate about); then one rank-one update per regression row φ, x of the block:
//!
//! ```text
//! g = C φ / (1 + φᵀ C φ),    Ẑ ← Ẑ + g (x − φᵀ Ẑ),    C ← C − (Cφ)(Cφ)ᵀ/(1 + φᵀ C φ)
//! ```
//!
//! Start: either the prior C₀ = `initial_covariance`·I around the initial estimate, or the exact
//! initialisation: accumulate R = Σ λ^(N−n) YᵀY and r = Σ λ^(N−n) YᵀX until R is well conditioned
//! (λmin(R) ≥ `min_eigenvalue_ratio`·λmax(R)), then start from C = R⁻¹, Ẑ = R⁻¹ r — the exact least-squares
//! solution with no prior, after which the recursion stays exact. With λ = 1 the estimate then equals
//! [`batch_ls`](super::BatchLsLaw) to round-off.
//!
//! This law has no P; the excitation monitor runs on its own P.

use super::{EstimationLaw, LawKind, LawSetup, TimeStep, thrust_part};
use crate::bounds::Bounds;
use crate::error::ConfigError;
use crate::information::{BlockInformation, rotational_offset, rotational_part};
use crate::linalg::SmallSym;
use crate::regressor::{BlockStats, Regression};
use crate::{PARAMETER_COUNT, Parameters};
use nalgebra::{SMatrix, SVector};

/// Settings of recursive least squares.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RlsConfig {
    /// Forgetting factor λ per sample \[1\], in (0, 1]; 1 = no forgetting. Default 0.999 (a memory of ≈ 1000
    /// samples: 1 s at 1 kHz, the paper's ℓ = 1/s).
    pub forgetting_factor: f64,
    /// Prior covariance C₀ = c·I \[unit of parameter²\], > 0 (unused with `exact_initialisation`). Default 100.
    pub initial_covariance: f64,
    /// Upper bound of the covariance's eigenvalues against wind-up \[unit of parameter²\], > 0; `None` = no bound.
    /// Default `Some(1e6)`.
    pub max_covariance: Option<f64>,
    /// Start each block from its exact least-squares solution once its information is well conditioned, instead
    /// of from the prior. Default `false`.
    pub exact_initialisation: bool,
    /// Conditioning λmin/λmax a block's information must reach before the exact initialisation \[1\], in (0, 1].
    /// Default 1e-6.
    pub min_eigenvalue_ratio: f64,
}

impl Default for RlsConfig {
    fn default() -> Self {
        RlsConfig {
            forgetting_factor: 0.999,
            initial_covariance: 100.0,
            max_covariance: Some(1e6),
            exact_initialisation: false,
            min_eigenvalue_ratio: 1e-6,
        }
    }
}

#[derive(Clone, Copy, Debug)]
struct RlsBlock<const N: usize> {
    covariance: SMatrix<f64, N, N>,
    /// Accumulated information while waiting for the exact initialisation; `None` once started.
    pending: Option<BlockInformation<N>>,
}

impl<const N: usize> RlsBlock<N>
where
    SMatrix<f64, N, N>: SmallSym<N>,
{
    fn new(config: &RlsConfig) -> Self {
        RlsBlock {
            covariance: SMatrix::<f64, N, N>::identity() * config.initial_covariance,
            pending: config.exact_initialisation.then(BlockInformation::default),
        }
    }

    fn update(
        &mut self,
        z: &mut SVector<f64, N>,
        stats: &BlockStats<N>,
        rows: &[(SVector<f64, N>, f64)],
        config: &RlsConfig,
    ) {
        let lambda = config.forgetting_factor;
        if let Some(acc) = &mut self.pending {
            acc.accumulate(stats, lambda, 1.0);
            let (lo, hi) = (acc.p.lambda_min(), acc.p.lambda_max());
            if hi > 0.0 && lo >= config.min_eigenvalue_ratio * hi {
                let det = acc.p.det();
                let covariance = acc.p.adjugate() / det;
                let start = covariance * acc.q;
                if det > 0.0 && start.iter().all(|v| v.is_finite()) {
                    self.covariance = covariance;
                    *z = start;
                    self.pending = None;
                }
            }
            return;
        }
        self.covariance /= lambda;
        if let Some(max) = config.max_covariance {
            self.covariance = self.covariance.clamp_eigenvalues(max);
        }
        for (phi, x) in rows {
            let c_phi = self.covariance * phi;
            let s = 1.0 + phi.dot(&c_phi);
            if !(s.is_finite() && s > 0.0) {
                continue;
            }
            let innovation = x - phi.dot(z);
            *z += c_phi * (innovation / s);
            self.covariance -= c_phi * c_phi.transpose() / s;
        }
    }
}

/// Recursive least squares; see the [module documentation](self).
#[derive(Clone, Debug)]
pub struct RlsLaw {
    config: RlsConfig,
    thrust: RlsBlock<1>,
    rotational: [RlsBlock<2>; 3],
    z: Parameters,
    bounds: Bounds,
}

impl RlsLaw {
    /// Validates `config` (errors name `law.rls.*`) and starts from `setup`.
    pub fn new(config: &RlsConfig, setup: &LawSetup) -> Result<Self, ConfigError> {
        let l = config.forgetting_factor;
        if !(l.is_finite() && l > 0.0 && l <= 1.0) {
            return Err(ConfigError::out_of_range("law.rls.forgetting_factor", "in (0, 1]", l));
        }
        let c = config.initial_covariance;
        if !(c.is_finite() && c > 0.0) {
            return Err(ConfigError::out_of_range("law.rls.initial_covariance", "finite and > 0", c));
        }
        if let Some(m) = config.max_covariance
            && !(m.is_finite() && m > 0.0)
        {
            return Err(ConfigError::out_of_range("law.rls.max_covariance", "finite and > 0", m));
        }
        let r = config.min_eigenvalue_ratio;
        if !(r.is_finite() && r > 0.0 && r <= 1.0) {
            return Err(ConfigError::out_of_range("law.rls.min_eigenvalue_ratio", "in (0, 1]", r));
        }
        Ok(RlsLaw {
            config: *config,
            thrust: RlsBlock::new(config),
            rotational: [RlsBlock::new(config); 3],
            z: setup.initial_estimate,
            bounds: setup.bounds,
        })
    }
}

impl EstimationLaw for RlsLaw {
    fn kind(&self) -> LawKind {
        LawKind::Rls
    }

    fn update(&mut self, regression: &Regression, _dt: TimeStep) {
        let mut z0 = thrust_part(&self.z);
        self.thrust.update(&mut z0, &regression.thrust_stats(), &regression.thrust_rows(), &self.config);
        self.z[0] = z0[0];
        for (j, block) in self.rotational.iter_mut().enumerate() {
            let mut zj = rotational_part(&self.z, j);
            let row = [(regression.rotational_regressor[j], regression.rotational_target[j])];
            block.update(&mut zj, &regression.rotational_stats(j), &row, &self.config);
            self.z.fixed_rows_mut::<2>(rotational_offset(j)).copy_from(&zj);
        }
        self.bounds.project(&mut self.z);
    }

    fn estimate(&self) -> Parameters {
        self.z
    }

    fn covariance(&self) -> Option<SMatrix<f64, PARAMETER_COUNT, PARAMETER_COUNT>> {
        let mut c = SMatrix::<f64, PARAMETER_COUNT, PARAMETER_COUNT>::zeros();
        c[(0, 0)] = self.thrust.covariance[(0, 0)];
        for (j, b) in self.rotational.iter().enumerate() {
            let o = rotational_offset(j);
            c.fixed_view_mut::<2, 2>(o, o).copy_from(&b.covariance);
        }
        Some(c)
    }
}
