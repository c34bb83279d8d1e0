//! The estimator: filter + regressor + one law + excitation monitor, fed one [`Sample`] at a time.
//!
//! ```
//! use quadest_estimator::{Estimator, EstimatorConfig, Inputs, Sample};
//! use nalgebra::{UnitQuaternion, Vector3};
//!
//! let mut estimator = Estimator::new(&EstimatorConfig::default())?;
//! let sample = Sample {
//!     time_s: 0.0,
//!     body_rates_rad_s: Vector3::zeros(),
//!     world_from_body: UnitQuaternion::identity(),
//!     velocity_world_m_s: Vector3::zeros(),
//!     specific_force_body_m_s2: None,
//!     inputs: Inputs { u1_n: 2.45, ..Inputs::default() },
//!     gravity_m_s2: 9.81,
//! };
//! let diagnostics = estimator.update(&sample)?;
//! assert!(!diagnostics.updated); // the first sample primes the filters
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::error::{ConfigError, SampleError};
use crate::excitation::{ExcitationConfig, ExcitationMonitor, ExcitationReport};
use crate::filter::FilterConfig;
use crate::information::Information;
use crate::law::{EstimationLaw, Law, LawConfig, LawSetup};
use crate::regressor::{Regression, RegressorBuilder, RegressorConfig, Sample};
use crate::{PARAMETER_COUNT, ParameterBounds, Parameters};
use nalgebra::SMatrix;

/// Everything an [`Estimator`] is built from. `Default` is the single source of the default numbers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EstimatorConfig {
    /// Nominal sample period \[s\], > 0: used to validate the filter (explicit Euler dt/k, the bias factor of the
    /// refused ZOH pairing) and as dt of the first sample under the paper's zero start. The actual step of each
    /// sample comes from the sample times. Default 0.001 (1 kHz).
    pub sample_period_s: f64,
    /// The filter 1/(k s + 1). Default: k = 0.001 s (the paper's), backward Euler, primed with the first sample.
    pub filter: FilterConfig,
    /// Regressor form and translational source. Default: body rates, velocity, all three axes.
    pub regressor: RegressorConfig,
    /// The law and its gains. Default: the paper's adaptive law, ℓ = 1/s, Γ = 10.
    pub law: LawConfig,
    /// Initial estimate Ẑ(0) = (a1 … a7) \[units of the parameters\]. Default all zero.
    pub initial_estimate: [f64; PARAMETER_COUNT],
    /// Per-parameter bounds the estimate is projected onto. Default unbounded.
    pub bounds: [ParameterBounds; PARAMETER_COUNT],
    /// The excitation monitor. Default: ℓ = 1/s, thresholds 1e-3.
    pub excitation: ExcitationConfig,
}

impl Default for EstimatorConfig {
    fn default() -> Self {
        EstimatorConfig {
            sample_period_s: 0.001,
            filter: FilterConfig::default(),
            regressor: RegressorConfig::default(),
            law: LawConfig::default(),
            initial_estimate: [0.0; PARAMETER_COUNT],
            bounds: [ParameterBounds::default(); PARAMETER_COUNT],
            excitation: ExcitationConfig::default(),
        }
    }
}

/// What the estimator reports after every sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Diagnostics {
    /// Time of the sample \[s\].
    pub time_s: f64,
    /// Whether this sample updated the law (`false` for the sample that primes the filters).
    pub updated: bool,
    /// Samples that updated the law so far.
    pub updates: u64,
    /// The estimate Ẑ = (a1 … a7).
    pub estimate: Parameters,
    /// W = P Ẑ − Q (eq. 9) with the monitor's P and Q (forgetting `excitation.forgetting_per_s`), for every law;
    /// it is −P Z̃ on exact data.
    pub w: Parameters,
    /// λmin per block and of the whole P, and when each first exceeded its threshold.
    pub excitation: ExcitationReport,
    /// The law's parameter covariance, for the laws that keep one (`rls`).
    pub covariance: Option<SMatrix<f64, PARAMETER_COUNT, PARAMETER_COUNT>>,
}

/// Filter + regressor + law + excitation monitor; see the [module documentation](self).
#[derive(Clone, Debug)]
pub struct Estimator {
    regressor: RegressorBuilder,
    law: Law,
    monitor: ExcitationMonitor,
    last_regression: Option<Regression>,
    diagnostics: Diagnostics,
}

impl Estimator {
    /// Validates `config` and builds the estimator. Errors name the offending field.
    pub fn new(config: &EstimatorConfig) -> Result<Self, ConfigError> {
        let regressor = RegressorBuilder::new(&config.regressor, &config.filter, config.sample_period_s)?;
        let setup = LawSetup::new(&config.initial_estimate, &config.bounds)?;
        let law = Law::new(&config.law, &setup)?;
        let monitor = ExcitationMonitor::new(&config.excitation)?;
        let diagnostics = Diagnostics {
            time_s: f64::NEG_INFINITY,
            updated: false,
            updates: 0,
            estimate: law.estimate(),
            w: Parameters::zeros(),
            excitation: *monitor.report(),
            covariance: law.covariance(),
        };
        Ok(Estimator { regressor, law, monitor, last_regression: None, diagnostics })
    }

    /// Feeds one sample. On error the estimator is unchanged and the sample is dropped.
    pub fn update(&mut self, sample: &Sample) -> Result<&Diagnostics, SampleError> {
        let pushed = self.regressor.push(sample)?;
        let d = &mut self.diagnostics;
        d.time_s = sample.time_s;
        d.updated = false;
        if let Some((regression, dt)) = pushed {
            self.law.update(&regression, dt);
            let report = self.monitor.update(&regression, dt, sample.time_s);
            d.updated = true;
            d.updates += 1;
            d.excitation = *report;
            d.estimate = self.law.estimate();
            d.w = self.monitor.information().w(&d.estimate);
            d.covariance = self.law.covariance();
            self.last_regression = Some(regression);
        }
        Ok(&self.diagnostics)
    }

    /// Restarts the filters: the next sample primes them afresh, as the first did. The law and the monitor keep
    /// their state. Use after a gap in the data (e.g. while the vehicle was on the ground).
    pub fn restart_filters(&mut self) {
        self.regressor.restart();
    }

    /// The latest diagnostics.
    pub fn diagnostics(&self) -> &Diagnostics {
        &self.diagnostics
    }

    /// The current estimate Ẑ.
    pub fn estimate(&self) -> Parameters {
        self.law.estimate()
    }

    /// The law.
    pub fn law(&self) -> &Law {
        &self.law
    }

    /// The excitation monitor.
    pub fn monitor(&self) -> &ExcitationMonitor {
        &self.monitor
    }

    /// The monitor's P and Q (eq. 7).
    pub fn information(&self) -> &Information {
        self.monitor.information()
    }

    /// The regression of the latest sample that updated the law.
    pub fn last_regression(&self) -> Option<&Regression> {
        self.last_regression.as_ref()
    }
}
