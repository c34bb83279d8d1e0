//! The `estimators:` section: one entry per estimator, converted into a [`quadest_estimator::EstimatorConfig`].

use quadest_estimator::{
    AdaptiveConfig, BatchLsConfig, DremConfig, EstimatorConfig, FilterConfig, FilterDiscretisation,
    FilterInitialisation, FiniteTimeConfig, Gain, GradientConfig, LawConfig, ParameterBounds, RegressorConfig,
    RegressorForm, RlsConfig, TranslationalRows, TranslationalSource,
};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Γ: one gain for all parameters or seven.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(untagged)]
pub enum GainSpec {
    /// Γ = γ I.
    Scalar(f64),
    /// Γ = diag(γ1 … γ7).
    Diagonal([f64; 7]),
}

impl From<&GainSpec> for Gain {
    fn from(g: &GainSpec) -> Self {
        match g {
            GainSpec::Scalar(v) => Gain::Scalar(*v),
            GainSpec::Diagonal(v) => Gain::Diagonal(*v),
        }
    }
}

impl From<Gain> for GainSpec {
    fn from(g: Gain) -> Self {
        match g {
            Gain::Scalar(v) => GainSpec::Scalar(v),
            Gain::Diagonal(v) => GainSpec::Diagonal(v),
        }
    }
}

// Defaults come from the estimator crate's `Default`s (the single source of the numbers).
fn default_gain() -> GainSpec {
    AdaptiveConfig::default().gain.into()
}
fn default_forgetting() -> f64 {
    AdaptiveConfig::default().forgetting_per_s
}
fn default_gradient_gain() -> GainSpec {
    GradientConfig::default().gain.into()
}
fn default_gradient_normalisation() -> f64 {
    GradientConfig::default().normalisation
}
fn default_drem_gain() -> GainSpec {
    DremConfig::default().gain.into()
}

/// The estimation law and its gains (`kind:` selects it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum LawSpec {
    /// The paper's adaptive law (eq. 7, 9, 12): P' = −ℓP + YᵀY, Q' = −ℓQ + YᵀX, Ẑ' = −Γ(PẐ − Q).
    Adaptive {
        /// Γ (default 10, the paper's).
        #[serde(default = "default_gain")]
        gain: GainSpec,
        /// ℓ [1/s] (default 1, the paper's).
        #[serde(default = "default_forgetting")]
        forgetting_per_s: f64,
    },
    /// Finite-time law Ẑ' = −Γ W/(‖W‖ + ε) (Na et al.).
    FiniteTime {
        /// Γ (default 10).
        #[serde(default = "default_gain")]
        gain: GainSpec,
        /// ℓ [1/s] (default 1).
        #[serde(default = "default_forgetting")]
        forgetting_per_s: f64,
        /// Boundary layer ε (default 1e-3).
        #[serde(default = "FiniteTimeSpecDefaults::boundary_layer")]
        boundary_layer: f64,
    },
    /// Recursive least squares with exponential forgetting and bounded covariance.
    Rls {
        /// Forgetting factor per sample in (0, 1] (default 0.999).
        #[serde(default = "RlsSpecDefaults::forgetting_factor")]
        forgetting_factor: f64,
        /// Prior covariance c (C₀ = c I) (default 100).
        #[serde(default = "RlsSpecDefaults::initial_covariance")]
        initial_covariance: f64,
        /// Bound on the covariance's largest eigenvalue against wind-up (default 1e6).
        #[serde(default = "RlsSpecDefaults::max_covariance")]
        max_covariance: f64,
    },
    /// Normalised gradient Ẑ' = Γ Yᵀ(X − YẐ)/(1 + ν‖Y‖²).
    Gradient {
        /// Γ (default 100).
        #[serde(default = "default_gradient_gain")]
        gain: GainSpec,
        /// ν (default 1).
        #[serde(default = "default_gradient_normalisation")]
        normalisation: f64,
    },
    /// Dynamic regressor extension and mixing, per block.
    Drem {
        /// Γ (default 100).
        #[serde(default = "default_drem_gain")]
        gain: GainSpec,
        /// ℓ [1/s] (default 1).
        #[serde(default = "default_forgetting")]
        forgetting_per_s: f64,
    },
    /// Least squares over the whole record so far (the accuracy oracle).
    BatchLs,
}

struct FiniteTimeSpecDefaults;
impl FiniteTimeSpecDefaults {
    fn boundary_layer() -> f64 {
        FiniteTimeConfig::default().boundary_layer
    }
}
struct RlsSpecDefaults;
impl RlsSpecDefaults {
    fn forgetting_factor() -> f64 {
        RlsConfig::default().forgetting_factor
    }
    fn initial_covariance() -> f64 {
        RlsConfig::default().initial_covariance
    }
    fn max_covariance() -> f64 {
        RlsConfig::default().max_covariance.unwrap_or(1e6)
    }
}

impl LawSpec {
    /// Law name as used in entity paths and summaries.
    pub fn name(&self) -> &'static str {
        match self {
            LawSpec::Adaptive { .. } => "adaptive",
            LawSpec::FiniteTime { .. } => "finite_time",
            LawSpec::Rls { .. } => "rls",
            LawSpec::Gradient { .. } => "gradient",
            LawSpec::Drem { .. } => "drem",
            LawSpec::BatchLs => "batch_ls",
        }
    }

    fn to_config(&self) -> LawConfig {
        match self {
            LawSpec::Adaptive { gain, forgetting_per_s } => {
                LawConfig::Adaptive(AdaptiveConfig { forgetting_per_s: *forgetting_per_s, gain: gain.into() })
            }
            LawSpec::FiniteTime { gain, forgetting_per_s, boundary_layer } => LawConfig::FiniteTime(FiniteTimeConfig {
                forgetting_per_s: *forgetting_per_s,
                gain: gain.into(),
                boundary_layer: *boundary_layer,
                ..FiniteTimeConfig::default()
            }),
            LawSpec::Rls { forgetting_factor, initial_covariance, max_covariance } => LawConfig::Rls(RlsConfig {
                forgetting_factor: *forgetting_factor,
                initial_covariance: *initial_covariance,
                max_covariance: Some(*max_covariance),
                ..RlsConfig::default()
            }),
            LawSpec::Gradient { gain, normalisation } => {
                LawConfig::Gradient(GradientConfig { gain: gain.into(), normalisation: *normalisation })
            }
            LawSpec::Drem { gain, forgetting_per_s } => LawConfig::Drem(DremConfig {
                forgetting_per_s: *forgetting_per_s,
                gain: gain.into(),
                ..DremConfig::default()
            }),
            LawSpec::BatchLs => LawConfig::BatchLs(BatchLsConfig::default()),
        }
    }
}

/// Rotational regressor form.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum RegressorSpec {
    /// Euler's equations in body rates (exact). Default.
    #[default]
    BodyRates,
    /// The paper's Euler-angle-rate form (biased away from hover).
    EulerRates,
}

/// Source of the a1 rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum TranslationalSpec {
    /// Filtered derivative of the mocap velocity, x, y and z rows. Default.
    #[default]
    VelocityAllAxes,
    /// Filtered derivative of the mocap velocity, x row only (the paper).
    VelocityXOnly,
    /// Accelerometer body-z specific force f_z = a1·U1.
    Accelerometer,
}

/// Which inputs U the estimator is fed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum InputSource {
    /// What the flight controller commanded (what a real flight controller knows). Default.
    #[default]
    Commanded,
    /// What the rotors actually made (idealised).
    Applied,
}

/// Which attitude the estimator is fed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum AttitudeSource {
    /// Motion capture. Default.
    #[default]
    Mocap,
    /// The onboard attitude filter (from the MPU-6050).
    AttitudeFilter,
}

/// One online estimator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct EstimatorSpec {
    /// Unique name (used in entity paths, summaries and expectations).
    pub name: String,
    /// Law and gains.
    pub law: LawSpec,
    /// Rate at which the estimator samples the measurements [Hz]; must divide the physics rate. Default 200 (the
    /// paper's 5 ms).
    #[serde(default = "EstimatorSpec::default_rate_hz")]
    pub rate_hz: f64,
    /// Filter time constant k [s]. Default 0.001 (the paper's).
    #[serde(default = "EstimatorSpec::default_filter_time_constant_s")]
    pub filter_time_constant_s: f64,
    /// Rotational regressor form. Default `body_rates`.
    #[serde(default)]
    pub regressor: RegressorSpec,
    /// Source of the a1 rows. Default `velocity_all_axes`.
    #[serde(default)]
    pub translational: TranslationalSpec,
    /// Inputs fed. Default `commanded`.
    #[serde(default)]
    pub inputs: InputSource,
    /// Attitude fed. Default `mocap`.
    #[serde(default)]
    pub attitude: AttitudeSource,
    /// Initial estimate a1…a7. Default all zero.
    #[serde(default)]
    pub initial_estimate: [f64; 7],
    /// Keep a1, a2, a4, a6 (which are positive for any real vehicle) ≥ 0 by projection. Default true.
    #[serde(default = "EstimatorSpec::default_true")]
    pub positive_gains: bool,
    /// λmin threshold above which a block counts as excited. Default 1e-3.
    #[serde(default = "EstimatorSpec::default_threshold")]
    pub excitation_threshold: f64,
}

impl EstimatorSpec {
    fn default_rate_hz() -> f64 {
        200.0
    }
    fn default_filter_time_constant_s() -> f64 {
        0.001
    }
    fn default_true() -> bool {
        true
    }
    fn default_threshold() -> f64 {
        1e-3
    }

    /// The estimator crate's configuration, validated; errors are `(field, reason)`.
    pub fn to_config(&self, physics_rate_hz: f64) -> Result<EstimatorConfig, (String, String)> {
        if self.name.trim().is_empty() || self.name.contains(['/', ' ']) {
            return Err(("name".into(), format!("must be non-empty without '/' or spaces, got {:?}", self.name)));
        }
        quadest_sim::controller::steps_per_tick("rate_hz", self.rate_hz, physics_rate_hz)
            .map_err(|e| ("rate_hz".to_owned(), e.to_string()))?;
        let (translational_source, translational_rows) = match self.translational {
            TranslationalSpec::VelocityAllAxes => (TranslationalSource::Velocity, TranslationalRows::AllAxes),
            TranslationalSpec::VelocityXOnly => (TranslationalSource::Velocity, TranslationalRows::XOnly),
            TranslationalSpec::Accelerometer => (TranslationalSource::Accelerometer, TranslationalRows::AllAxes),
        };
        let mut bounds = [ParameterBounds::default(); 7];
        if self.positive_gains {
            for i in [0, 1, 3, 5] {
                bounds[i] = ParameterBounds { lower: Some(0.0), upper: None };
            }
        }
        let excitation = quadest_estimator::ExcitationConfig {
            block_thresholds: [self.excitation_threshold; 4],
            whole_threshold: self.excitation_threshold,
            ..quadest_estimator::ExcitationConfig::default()
        };
        let config = EstimatorConfig {
            sample_period_s: 1.0 / self.rate_hz,
            filter: FilterConfig {
                time_constant_s: self.filter_time_constant_s,
                discretisation: FilterDiscretisation::BackwardEuler,
                initialisation: FilterInitialisation::FirstSample,
            },
            regressor: RegressorConfig {
                form: match self.regressor {
                    RegressorSpec::BodyRates => RegressorForm::BodyRates,
                    RegressorSpec::EulerRates => RegressorForm::EulerRates,
                },
                translational_source,
                translational_rows,
            },
            law: self.law.to_config(),
            initial_estimate: self.initial_estimate,
            bounds,
            excitation,
        };
        quadest_estimator::Estimator::new(&config)
            .map_err(|e| (format!("law ({})", self.law.name()), e.to_string()))?;
        Ok(config)
    }
}
