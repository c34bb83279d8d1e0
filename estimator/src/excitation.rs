//! The online persistent-excitation check (the paper's contribution (3)), made per block.
//!
//! Lemma 1 / Theorem 1: the adaptive law converges exponentially when λmin(P) ≥ σ > 0, at a rate
//! μ = 2σ/λmax(Γ⁻¹). The monitor keeps its own P (eq. 7, forgetting ℓ, exact per-step discretisation) for every
//! law — including those that have no P (`rls`, `gradient`) — and reports λmin of each block
//! ({a1}, {a2, a3}, {a4, a5}, {a6, a7}) and of the whole P (the minimum over the blocks, P being
//! block-diagonal), with the time each first exceeds its threshold. So "yaw not excited" is visible as a yaw
//! λmin that never crosses.
//!
//! The monitor also keeps Q, so that W = P Ẑ − Q (eq. 9) can be reported for any law's estimate.
//!
//! Noise in the regressor inflates λmin (E\[(y + n)²\] = y² + σ²) while it biases the estimate toward zero
//! (errors-in-variables): a high λmin is necessary, not sufficient, for a good estimate.

use crate::BLOCK_COUNT;
use crate::error::ConfigError;
use crate::information::{Forgetting, Information};
use crate::law::TimeStep;
use crate::regressor::Regression;

/// Settings of the excitation monitor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExcitationConfig {
    /// Forgetting rate ℓ of the monitor's P \[1/s\], ≥ 0. Default 1.0 (the paper's ℓ; with it the monitor's P
    /// equals the default adaptive law's).
    pub forgetting_per_s: f64,
    /// Threshold of λmin per block, in [`BlockId::ALL`](crate::BlockId::ALL) order [unit of Y² · s: N²·s for
    /// thrust, roll, pitch; N²·m²·s for yaw, with the rate products in rad²/s²], ≥ 0. Default 1e-3 each: at the
    /// paper's Γ = 10, Theorem 1's error time constant 1/(Γσ) is 100 s at this σ, i.e. below it the block is
    /// practically not converging. Set per vehicle and gain.
    pub block_thresholds: [f64; BLOCK_COUNT],
    /// Threshold of λmin of the whole P \[same units\], ≥ 0. Default 1e-3.
    pub whole_threshold: f64,
}

impl Default for ExcitationConfig {
    fn default() -> Self {
        ExcitationConfig { forgetting_per_s: 1.0, block_thresholds: [1e-3; BLOCK_COUNT], whole_threshold: 1e-3 }
    }
}

/// What the monitor reports after each update.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ExcitationReport {
    /// λmin of each block's P, in [`BlockId::ALL`](crate::BlockId::ALL) order.
    pub lambda_min: [f64; BLOCK_COUNT],
    /// λmin of the whole P (the minimum over the blocks).
    pub lambda_min_whole: f64,
    /// Whether each block's λmin exceeds its threshold now.
    pub excited: [bool; BLOCK_COUNT],
    /// Whether the whole P's λmin exceeds its threshold now.
    pub whole_excited: bool,
    /// Sample time \[s\] at which each block's λmin first exceeded its threshold; `None` until it has.
    pub first_excited_s: [Option<f64>; BLOCK_COUNT],
    /// Sample time \[s\] at which the whole P's λmin first exceeded its threshold; `None` until it has.
    pub whole_first_excited_s: Option<f64>,
}

/// The excitation monitor; see the [module documentation](self).
#[derive(Clone, Debug)]
pub struct ExcitationMonitor {
    info: Information,
    forgetting: Forgetting,
    thresholds: [f64; BLOCK_COUNT],
    whole_threshold: f64,
    report: ExcitationReport,
}

impl ExcitationMonitor {
    /// Validates `config` (errors name `excitation.*`).
    pub fn new(config: &ExcitationConfig) -> Result<Self, ConfigError> {
        let forgetting = Forgetting::new(config.forgetting_per_s, "excitation.forgetting_per_s")?;
        for (i, t) in config.block_thresholds.iter().enumerate() {
            if !(t.is_finite() && *t >= 0.0) {
                return Err(ConfigError::out_of_range(
                    format!("excitation.block_thresholds[{i}]"),
                    "finite and >= 0",
                    *t,
                ));
            }
        }
        let w = config.whole_threshold;
        if !(w.is_finite() && w >= 0.0) {
            return Err(ConfigError::out_of_range("excitation.whole_threshold", "finite and >= 0", w));
        }
        Ok(ExcitationMonitor {
            info: Information::default(),
            forgetting,
            thresholds: config.block_thresholds,
            whole_threshold: w,
            report: ExcitationReport::default(),
        })
    }

    /// Adds one regression a step `dt` after the previous one; `time_s` \[s\] is the sample time recorded when a
    /// threshold is first exceeded.
    pub fn update(&mut self, regression: &Regression, dt: TimeStep, time_s: f64) -> &ExcitationReport {
        let (decay, weight) = self.forgetting.coefficients(dt);
        self.info.accumulate(regression, decay, weight);
        let lambda = self.info.lambda_min();
        let r = &mut self.report;
        r.lambda_min = lambda;
        r.lambda_min_whole = lambda.iter().copied().fold(f64::INFINITY, f64::min);
        for (i, (l, t)) in lambda.iter().zip(&self.thresholds).enumerate() {
            r.excited[i] = l > t;
            if r.excited[i] && r.first_excited_s[i].is_none() {
                r.first_excited_s[i] = Some(time_s);
            }
        }
        r.whole_excited = r.lambda_min_whole > self.whole_threshold;
        if r.whole_excited && r.whole_first_excited_s.is_none() {
            r.whole_first_excited_s = Some(time_s);
        }
        &self.report
    }

    /// The latest report.
    pub fn report(&self) -> &ExcitationReport {
        &self.report
    }

    /// The monitor's P and Q.
    pub fn information(&self) -> &Information {
        &self.info
    }
}
