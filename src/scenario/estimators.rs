//! The `estimators:` section: one entry per estimator, converted into a [`quadest_estimator::EstimatorConfig`].

use quadest_estimator::{
    BandConfig, Damping, Estimator, EstimatorConfig, ExcitationConfig, ExcitationCriterion, FilterConfig,
    FilterDiscretisation, FilterInitialisation, LawConfig, ModelTermsConfig, ParameterBounds, RegressorAlignment,
    RegressorConfig, RegressorForm, RotorLayout, RotorModel, RotorModelConfig, TranslationalRows, TranslationalSource,
    Trim,
};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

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

/// Where in each sample interval the regressor is taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum AlignmentSpec {
    /// The trapezoidal mean over the interval, matching the backward-difference target to O(dt²). Default.
    #[default]
    Interval,
    /// At the sample instant (the paper's; biased by ≈ dt/2 · Ẏ, visible at 5 ms on the weak columns).
    Instant,
}

/// One value for every block, or one per block in the order a1, a2_a3, a4_a5, a6_a7.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(untagged)]
pub enum PerBlock {
    /// The same value for every block.
    All(f64),
    /// One value per block: a1, a2_a3, a4_a5, a6_a7.
    Each([f64; 4]),
}

impl PerBlock {
    fn values(self) -> [f64; 4] {
        match self {
            PerBlock::All(v) => [v; 4],
            PerBlock::Each(v) => v,
        }
    }
}

/// Which verdict makes a block "excited".
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum CriterionSpec {
    /// Scale-free: the block's parameters are pinned down by the data to `max_relative_standard_error`. Default.
    #[default]
    RelativeStandardError,
    /// The paper's check: λmin of the block's P above the absolute `lambda_min_threshold`.
    LambdaMin,
}

/// The excitation monitor (the paper's online PE check), per estimator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct ExcitationSpec {
    /// Verdict (default `relative_standard_error`).
    pub criterion: CriterionSpec,
    /// Largest relative standard error for `relative_standard_error` [1], one value or four (default 0.05).
    pub max_relative_standard_error: PerBlock,
    /// λmin thresholds for `lambda_min` [unit of Y²·s], one value or four (default 1e-3).
    pub lambda_min_threshold: PerBlock,
    /// Forgetting rate of the monitor's P [1/s] (default 1, the paper's ℓ).
    pub forgetting_per_s: f64,
}

impl Default for ExcitationSpec {
    fn default() -> Self {
        let d = ExcitationConfig::default();
        ExcitationSpec {
            criterion: CriterionSpec::default(),
            max_relative_standard_error: PerBlock::All(d.max_relative_standard_error[0]),
            lambda_min_threshold: PerBlock::All(d.block_thresholds[0]),
            forgetting_per_s: d.forgetting_per_s,
        }
    }
}

impl ExcitationSpec {
    /// The verdict this section selects.
    pub fn criterion(&self) -> ExcitationCriterion {
        match self.criterion {
            CriterionSpec::RelativeStandardError => ExcitationCriterion::RelativeStandardError,
            CriterionSpec::LambdaMin => ExcitationCriterion::LambdaMin,
        }
    }

    fn to_config(&self) -> ExcitationConfig {
        let thresholds = self.lambda_min_threshold.values();
        ExcitationConfig {
            forgetting_per_s: self.forgetting_per_s,
            criterion: self.criterion(),
            max_relative_standard_error: self.max_relative_standard_error.values(),
            block_thresholds: thresholds,
            whole_threshold: thresholds.iter().copied().fold(f64::INFINITY, f64::min),
            ..ExcitationConfig::default()
        }
    }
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
    /// What the rotors actually made: the simulator's truth, an **oracle** for comparison, not something a flight
    /// controller has.
    Applied,
    /// The mixer's per-rotor thrust commands through the estimator's own first-order motor model (`rotor_model`,
    /// its τ_m possibly wrong) and nominal rotor constants.
    MotorModel,
    /// The ESCs' rotor-speed telemetry (`sensors.rpm`) through the estimator's own nominal rotor constants
    /// (`rotor_model`).
    Rpm,
}

impl InputSource {
    /// Stable name: `commanded`, `applied`, `motor_model`, `rpm`.
    pub fn name(self) -> &'static str {
        match self {
            InputSource::Commanded => "commanded",
            InputSource::Applied => "applied",
            InputSource::MotorModel => "motor_model",
            InputSource::Rpm => "rpm",
        }
    }
}

/// Rotor arrangement of the estimator's nominal rotor model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum RotorLayoutSpec {
    /// Rotors at 45°, 135°, 225°, 315°. Default.
    #[default]
    X,
    /// Rotors at 0°, 90°, 180°, 270°.
    Plus,
}

/// The estimator's own nominal rotor model (what the flight controller is configured with; never read from the
/// simulated vehicle). Every constant is required: a wrong value is the user's to choose.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RotorModelSpec {
    /// Rotor arrangement. Default `x`.
    #[serde(default)]
    pub layout: RotorLayoutSpec,
    /// Nominal thrust coefficient k_f [N/(rad/s)²], > 0.
    pub thrust_coefficient_n_per_rad2_s2: f64,
    /// Nominal drag-torque coefficient k_m [N·m/(rad/s)²], ≥ 0.
    pub drag_coefficient_nm_per_rad2_s2: f64,
    /// Nominal motor time constant τ_m [s], ≥ 0 (used by `inputs: motor_model`).
    pub motor_time_constant_s: f64,
}

impl RotorModelSpec {
    /// The estimator crate's configuration.
    pub fn to_config(self) -> RotorModelConfig {
        RotorModelConfig {
            layout: match self.layout {
                RotorLayoutSpec::X => RotorLayout::X,
                RotorLayoutSpec::Plus => RotorLayout::Plus,
            },
            thrust_coefficient_n_per_rad2_s2: self.thrust_coefficient_n_per_rad2_s2,
            drag_coefficient_nm_per_rad2_s2: self.drag_coefficient_nm_per_rad2_s2,
            motor_time_constant_s: self.motor_time_constant_s,
        }
    }
}

/// Measurement-dynamics alignment of the inputs: the regressor's input columns pass the same filter as the
/// gyro, so target and regressor see the same dynamics (flight-test system identification practice).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct InputAlignmentSpec {
    /// The gyro's `DLPF_CFG` (register 26, 1–6) whose filter model the inputs pass — the value the flight
    /// controller configured (possibly not the IMU's). The inputs are filtered at the gyro's 1 kHz internal rate,
    /// which must be the physics rate.
    pub gyro_dlpf_cfg: u8,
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

/// One value for roll, pitch and yaw, or three (`[roll, pitch, yaw]`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(untagged)]
pub enum PerAxis<T> {
    /// The same for every axis.
    All(T),
    /// Roll, pitch, yaw.
    Each([T; 3]),
}

impl<T: Copy + Default> Default for PerAxis<T> {
    fn default() -> Self {
        PerAxis::All(T::default())
    }
}

impl<T: Copy> PerAxis<T> {
    /// The three values (roll, pitch, yaw).
    pub fn values(&self) -> [T; 3] {
        match self {
            PerAxis::All(v) => [*v; 3],
            PerAxis::Each(v) => *v,
        }
    }
}

/// Model terms outside the paper's model (estimator crate `terms`; docs/real-flights.md): each optional, all off
/// by default. The laws keep estimating a1…a7; the terms' columns are projected out of every row exactly.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct TermsSpec {
    /// Trim column per rotational axis: `none`, `constant` or `thrust`, one value or three. Default `none`.
    pub trim: PerAxis<Trim>,
    /// Damping column per rotational axis: `none`, `rate` or `velocity` (roll and pitch only), one value or three.
    /// Default `none`.
    pub damping: PerAxis<Damping>,
    /// Linear translational drag column −v on the a1 rows (needs `translational: velocity_all_axes` or
    /// `velocity_x_only`). Default false.
    pub drag: bool,
    /// Forgetting rate of the terms' statistics [1/s], ≥ 0. Default 0.1.
    pub forgetting_per_s: f64,
    /// Band-limited regression: the same band-pass on target and regressor. Default none.
    pub band: Option<BandConfig>,
}

impl Default for TermsSpec {
    fn default() -> Self {
        let d = ModelTermsConfig::default();
        TermsSpec {
            trim: PerAxis::default(),
            damping: PerAxis::default(),
            drag: d.drag,
            forgetting_per_s: d.forgetting_per_s,
            band: None,
        }
    }
}

impl TermsSpec {
    /// The estimator crate's configuration (validated by the estimator).
    pub fn to_config(&self) -> ModelTermsConfig {
        ModelTermsConfig {
            trim: self.trim.values(),
            damping: self.damping.values(),
            drag: self.drag,
            forgetting_per_s: self.forgetting_per_s,
            band: self.band,
        }
    }
}

/// One online estimator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct EstimatorSpec {
    /// Unique name (used in entity paths, summaries and expectations).
    pub name: String,
    /// Law and gains (`kind:` selects it; the estimator crate's `LawConfig`, defaults from its `Default`s).
    pub law: LawConfig,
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
    /// Where in each sample interval the regressor is taken. Default `interval`.
    #[serde(default)]
    pub alignment: AlignmentSpec,
    /// Source of the a1 rows. Default `velocity_all_axes`.
    #[serde(default)]
    pub translational: TranslationalSpec,
    /// Inputs fed. Default `commanded`.
    #[serde(default)]
    pub inputs: InputSource,
    /// The estimator's nominal rotor model; required by `inputs: motor_model` and `inputs: rpm`.
    #[serde(default)]
    pub rotor_model: Option<RotorModelSpec>,
    /// Pass the input columns through the gyro's DLPF model before the regression. Default none.
    #[serde(default)]
    pub input_alignment: Option<InputAlignmentSpec>,
    /// Attitude fed. Default `mocap`.
    #[serde(default)]
    pub attitude: AttitudeSource,
    /// Initial estimate a1…a7. Default all zero.
    #[serde(default)]
    pub initial_estimate: [f64; 7],
    /// Keep a1, a2, a4, a6 (which are positive for any real vehicle) ≥ 0 by projection. Default true.
    #[serde(default = "EstimatorSpec::default_true")]
    pub positive_gains: bool,
    /// Keep the inertia ratios a3, a5, a7 in [−1, 1] by projection: the principal moments of any rigid body obey
    /// the triangle inequality (Jz ≤ Jx + Jy, …), so |Jy − Jz| ≤ Jx and |a3| ≤ 1, and likewise a5, a7. A bound
    /// that needs no knowledge of the vehicle: it stops a column with round-off-level power (q·r at hover) from
    /// throwing a scale-free law's estimate far off. Default true.
    #[serde(default = "EstimatorSpec::default_true")]
    pub ratio_bounds: bool,
    /// The excitation monitor's verdict. Default: scale-free, relative standard error ≤ 0.05 in every block.
    #[serde(default)]
    pub excitation: ExcitationSpec,
    /// Model terms outside the paper's model: trim, damping, drag, band-limited regression. Default none.
    #[serde(default)]
    pub terms: TermsSpec,
}

impl EstimatorSpec {
    /// The scenario's own default: the paper's 5 ms (the estimator crate's nominal 1 kHz is for a bare
    /// `EstimatorConfig`).
    fn default_rate_hz() -> f64 {
        200.0
    }
    /// The estimator crate's default filter time constant (the paper's k = 1 ms).
    fn default_filter_time_constant_s() -> f64 {
        FilterConfig::default().time_constant_s
    }
    fn default_true() -> bool {
        true
    }

    /// The estimator crate's configuration with the scenario-level checks (name, rate, inputs, alignment); the
    /// estimator crate's own checks run in [`EstimatorSpec::build`]. Errors are `(field, reason)`.
    fn checked_config(&self, physics_rate_hz: f64) -> Result<EstimatorConfig, (String, String)> {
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
        if self.ratio_bounds {
            for i in [2, 4, 6] {
                bounds[i] = ParameterBounds { lower: Some(-1.0), upper: Some(1.0) };
            }
        }
        let excitation = self.excitation.to_config();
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
                alignment: match self.alignment {
                    AlignmentSpec::Interval => RegressorAlignment::Interval,
                    AlignmentSpec::Instant => RegressorAlignment::Instant,
                },
            },
            law: self.law,
            initial_estimate: self.initial_estimate,
            bounds,
            excitation,
            terms: self.terms.to_config(),
        };
        if config.terms.drag && self.translational == TranslationalSpec::Accelerometer {
            return Err((
                "terms.drag".into(),
                "the drag column needs the velocity source (translational: velocity_all_axes or velocity_x_only)"
                    .into(),
            ));
        }
        if matches!(self.inputs, InputSource::MotorModel | InputSource::Rpm) {
            let Some(model) = &self.rotor_model else {
                return Err((
                    "rotor_model".into(),
                    format!(
                        "inputs: {} needs the estimator's own nominal rotor model (layout, \
                         thrust_coefficient_n_per_rad2_s2, drag_coefficient_nm_per_rad2_s2, motor_time_constant_s)",
                        self.inputs.name()
                    ),
                ));
            };
            RotorModel::new(&model.to_config()).map_err(|e| ("rotor_model".to_owned(), e.to_string()))?;
        }
        if let Some(a) = &self.input_alignment {
            if !(1..=6).contains(&a.gyro_dlpf_cfg) {
                return Err((
                    "input_alignment.gyro_dlpf_cfg".into(),
                    format!("must be 1–6 (the 1 kHz settings), got {}", a.gyro_dlpf_cfg),
                ));
            }
            if (physics_rate_hz - 1000.0).abs() > 1e-9 {
                return Err((
                    "input_alignment".into(),
                    format!(
                        "filters the inputs at the gyro's 1 kHz internal rate: needs physics.rate_hz 1000, got {physics_rate_hz}"
                    ),
                ));
            }
        }
        Ok(config)
    }

    /// The validated configuration and the estimator built from it — the one place an estimator of a scenario is
    /// built (the estimator crate validates each setting once, in `Estimator::new`). Errors are `(field, reason)`:
    /// `excitation` and `terms` settings are named by their section, the rest by the law.
    pub fn build(&self, physics_rate_hz: f64) -> Result<(EstimatorConfig, Estimator), (String, String)> {
        let config = self.checked_config(physics_rate_hz)?;
        let estimator = Estimator::new(&config).map_err(|e| {
            let section = match e.field() {
                Some(f) if f.starts_with("excitation") => "excitation".to_owned(),
                Some(f) if f.starts_with("terms") => "terms".to_owned(),
                _ => format!("law ({})", self.law.name()),
            };
            (section, e.to_string())
        })?;
        Ok((config, estimator))
    }

    /// [`EstimatorSpec::build`] for validation: the configuration, checked by building it once.
    pub fn to_config(&self, physics_rate_hz: f64) -> Result<EstimatorConfig, (String, String)> {
        self.build(physics_rate_hz).map(|(config, _)| config)
    }
}
