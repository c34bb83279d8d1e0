//! Certainty-equivalence adaptive control: an estimator's a1…a7 handed to the controller's model terms, gated per
//! block by the estimator's excitation verdict, bounded, rate-limited, with a fallback to the nominal model.
//!
//! The blocks are those of the information matrix: {a1}, {a2, a3}, {a4, a5}, {a6, a7}. Per control step, a block
//! *trusts* its estimate when the estimate is finite and the estimator's verdict has said "excited" for at least
//! `min_excited_s` without interruption; the block's target is then the estimate clamped to the bounds, otherwise
//! the nominal value (or, with `when_not_excited: hold`, the last trusted target). The parameters the controller
//! uses move toward their targets no faster than the rate limits: a1, a2, a4, a6 in log space
//! (`|d ln a / dt| ≤ max_relative_rate_per_s`), the inertia ratios a3, a5, a7 linearly
//! (`|da/dt| ≤ max_ratio_rate_per_s`).
//!
//! Bounds: a1, a2, a4, a6 stay within `[nominal / max_gain_ratio, nominal · max_gain_ratio]` (so the inversion gain
//! never changes sign or explodes); a3, a5, a7 stay within [−1, 1], which the triangle inequality of a rigid body
//! guarantees for the truth (|Jy − Jz| ≤ Jx and cyclic).
//!
//! **No stability guarantee.** Certainty equivalence with a separately designed estimator has no closed-loop proof
//! here: the estimator sees closed-loop data (the commanded inputs depend on the noise the estimate is built
//! from), and a biased but "excited" estimate is used as if it were true. The bounds keep the controller's loop
//! gains within a factor `max_gain_ratio` of the nominal design, which the feedback gains must tolerate on their
//! own; the rate limit keeps the model slowly varying against the loops (time-scale separation). See
//! `docs/adaptive-control.md`.

use serde::{Deserialize, Serialize};

use quadest_estimator::{BLOCK_COUNT, BlockId, Parameters};

/// What a block uses while its estimate is not trusted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum Fallback {
    /// Return (rate-limited) to the nominal model. Default.
    #[default]
    Nominal,
    /// Keep the last trusted value (the nominal model until a block has been trusted once).
    Hold,
}

/// Settings of certainty-equivalence adaptation (`controller.adaptation`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct AdaptationConfig {
    /// What an untrusted block uses. Default `nominal`.
    pub when_not_excited: Fallback,
    /// A block's estimate is trusted only after its excitation verdict has held this long without interruption
    /// [s]. Default 0.5.
    pub min_excited_s: f64,
    /// Largest rate of change of a1, a2, a4, a6 in the controller, relative [1/s] (`|d ln a / dt|`). Default 1.
    pub max_relative_rate_per_s: f64,
    /// Largest rate of change of a3, a5, a7 in the controller [1/s]. Default 1.
    pub max_ratio_rate_per_s: f64,
    /// a1, a2, a4, a6 stay within a factor of this of their nominal values [–], > 1. Default 2.
    pub max_gain_ratio: f64,
}

impl Default for AdaptationConfig {
    fn default() -> Self {
        Self {
            when_not_excited: Fallback::Nominal,
            min_excited_s: 0.5,
            max_relative_rate_per_s: 1.0,
            max_ratio_rate_per_s: 1.0,
            max_gain_ratio: 2.0,
        }
    }
}

/// Why an adaptation setting is unusable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AdaptationError {
    /// A value is out of range.
    #[error("adaptation.{field} {reason}, got {value}")]
    Invalid {
        /// Field name.
        field: &'static str,
        /// What is wrong.
        reason: &'static str,
        /// The offending value.
        value: f64,
    },
}

impl AdaptationConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), AdaptationError> {
        let check = |field, ok: bool, reason, value| {
            if ok { Ok(()) } else { Err(AdaptationError::Invalid { field, reason, value }) }
        };
        let s = self.min_excited_s;
        check("min_excited_s", s.is_finite() && s >= 0.0, "must be ≥ 0", s)?;
        let r = self.max_relative_rate_per_s;
        check("max_relative_rate_per_s", r.is_finite() && r > 0.0, "must be > 0", r)?;
        let r = self.max_ratio_rate_per_s;
        check("max_ratio_rate_per_s", r.is_finite() && r > 0.0, "must be > 0", r)?;
        let b = self.max_gain_ratio;
        check("max_gain_ratio", b.is_finite() && b > 1.0, "must be > 1", b)
    }
}

/// The adaptation state of one controller.
#[derive(Debug, Clone)]
pub struct CertaintyEquivalence {
    config: AdaptationConfig,
    nominal: Parameters,
    current: Parameters,
    held: Parameters,
    excited_since_s: [Option<f64>; BLOCK_COUNT],
    trusted: [bool; BLOCK_COUNT],
}

/// Indices of the gains (a1, a2, a4, a6), adapted in log space.
fn is_gain(i: usize) -> bool {
    matches!(i, 0 | 1 | 3 | 5)
}

impl CertaintyEquivalence {
    /// Starts from the nominal model `nominal` (a1, a2, a4, a6 must be positive).
    pub fn new(config: &AdaptationConfig, nominal: Parameters) -> Result<Self, AdaptationError> {
        config.validate()?;
        for i in [0, 1, 3, 5] {
            if !(nominal[i].is_finite() && nominal[i] > 0.0) {
                return Err(AdaptationError::Invalid {
                    field: "nominal model",
                    reason: "a1, a2, a4, a6 must be positive",
                    value: nominal[i],
                });
            }
        }
        Ok(Self {
            config: config.clone(),
            nominal,
            current: nominal,
            held: nominal,
            excited_since_s: [None; BLOCK_COUNT],
            trusted: [false; BLOCK_COUNT],
        })
    }

    /// Parameters the controller uses now.
    pub fn params(&self) -> &Parameters {
        &self.current
    }

    /// Which blocks currently follow their estimate.
    pub fn trusted(&self) -> [bool; BLOCK_COUNT] {
        self.trusted
    }

    fn bounded(&self, i: usize, value: f64) -> f64 {
        if is_gain(i) {
            let b = self.config.max_gain_ratio;
            value.clamp(self.nominal[i] / b, self.nominal[i] * b)
        } else {
            value.clamp(-1.0, 1.0)
        }
    }

    /// Advances by `dt_s` at time `time_s` with the estimator's latest `estimate` (None: none yet, or the
    /// estimator stopped) and its per-block verdict `excited`; returns the parameters for the controller.
    pub fn step(
        &mut self,
        time_s: f64,
        dt_s: f64,
        estimate: Option<&Parameters>,
        excited: [bool; BLOCK_COUNT],
    ) -> Parameters {
        for (b, block) in BlockId::ALL.iter().map(|id| id.parameters()).enumerate() {
            let finite = estimate.is_some_and(|e| block.iter().all(|&i| e[i].is_finite()));
            if excited[b] && finite {
                self.excited_since_s[b].get_or_insert(time_s);
            } else {
                self.excited_since_s[b] = None;
            }
            self.trusted[b] = self.excited_since_s[b].is_some_and(|t0| time_s - t0 >= self.config.min_excited_s);
            for &i in block.iter() {
                let target = match (self.trusted[b], estimate) {
                    (true, Some(e)) => {
                        let t = self.bounded(i, e[i]);
                        self.held[i] = t;
                        t
                    }
                    _ => match self.config.when_not_excited {
                        Fallback::Nominal => self.nominal[i],
                        Fallback::Hold => self.held[i],
                    },
                };
                let now = self.current[i];
                self.current[i] = if is_gain(i) {
                    let step = self.config.max_relative_rate_per_s * dt_s;
                    now * (target / now).ln().clamp(-step, step).exp()
                } else {
                    let step = self.config.max_ratio_rate_per_s * dt_s;
                    now + (target - now).clamp(-step, step)
                };
            }
        }
        self.current
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nominal() -> Parameters {
        Parameters::from([4.0, 7.5, -0.8, 7.5, 0.8, 16.0, 0.0])
    }

    #[test]
    fn untrusted_blocks_stay_nominal_and_trusted_ones_move_at_the_rate_limit() {
        let config = AdaptationConfig { min_excited_s: 0.1, ..Default::default() };
        let mut ce = CertaintyEquivalence::new(&config, nominal()).unwrap();
        let estimate = Parameters::from([3.0, 7.5, -0.8, 7.5, 0.8, 100.0, 0.0]);
        let dt = 0.001;
        let mut p = nominal();
        for k in 0..=2000 {
            p = ce.step(k as f64 * dt, dt, Some(&estimate), [true, false, false, true]);
        }
        // a1: trusted from 0.1 s, reaches 3.0 after ln(4/3) = 0.29 s at 1 /s.
        assert!((p[0] - 3.0).abs() < 1e-12, "{}", p[0]);
        // a6: bounded at 2 × nominal.
        assert!((p[5] - 32.0).abs() < 1e-9, "{}", p[5]);
        assert_eq!(p[1], 7.5);
        // Rate limit: after 0.15 s of trust (0.25 s) a1 has moved by exactly 0.15 in log space.
        let mut ce = CertaintyEquivalence::new(&config, nominal()).unwrap();
        for k in 0..=250 {
            p = ce.step(k as f64 * dt, dt, Some(&estimate), [true; 4]);
        }
        let moved = (4.0_f64 / p[0]).ln();
        assert!((moved - 0.151).abs() < 1.5e-3, "{moved}");
        // Losing the verdict falls back toward nominal.
        for k in 251..5000 {
            p = ce.step(k as f64 * dt, dt, Some(&estimate), [false; 4]);
        }
        assert_eq!(p, nominal());
    }

    #[test]
    fn hold_keeps_the_last_trusted_value() {
        let config = AdaptationConfig { min_excited_s: 0.0, when_not_excited: Fallback::Hold, ..Default::default() };
        let mut ce = CertaintyEquivalence::new(&config, nominal()).unwrap();
        let estimate = Parameters::from([3.5, 7.5, -0.8, 7.5, 0.8, 16.0, 0.0]);
        for k in 0..1000 {
            ce.step(k as f64 * 1e-3, 1e-3, Some(&estimate), [true; 4]);
        }
        let p = ce.step(1.0, 1e-3, None, [false; 4]);
        assert!((p[0] - 3.5).abs() < 1e-12);
    }
}
