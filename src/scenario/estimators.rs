//! The `estimators:` section: one entry per estimator, converted into a [`quadest_estimator::EstimatorConfig`].

use quadest_estimator::{
    AdaptiveConfig, BandConfig, BatchLsConfig, Damping, DremConfig, EstimatorConfig, ExcitationConfig,
    ExcitationCriterion, FilterConfig, FilterDiscretisation, FilterInitialisation, FiniteTimeConfig, Gain,
    GradientConfig, IvConfig, LawConfig, ModelTermsConfig, ParameterBounds, RegressorAlignment, RegressorConfig,
    RegressorForm, RlsConfig, RotorLayout, RotorModel, RotorModelConfig, TranslationalRows, TranslationalSource, Trim,
};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// The learning gain: the paper's absolute Γ (`gain: 10` or seven values) or the scale-free
/// `gain: {time_constant_s: 0.2}` (each block's gain follows online from its information, so the convergence time
/// is τ on any vehicle; see docs/paper-notes.md §9).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(untagged)]
pub enum GainSpec {
    /// Γ = γ I (absolute).
    Scalar(f64),
    /// Γ = diag(γ1 … γ7) (absolute).
    Diagonal([f64; 7]),
    /// Scale-free: the convergence time constant of a well-conditioned block.
    TimeConstant {
        /// τ [s], > 0.
        time_constant_s: f64,
    },
}

impl From<&GainSpec> for Gain {
    fn from(g: &GainSpec) -> Self {
        match g {
            GainSpec::Scalar(v) => Gain::Scalar(*v),
            GainSpec::Diagonal(v) => Gain::Diagonal(*v),
            GainSpec::TimeConstant { time_constant_s } => Gain::TimeConstant(*time_constant_s),
        }
    }
}

impl From<Gain> for GainSpec {
    fn from(g: Gain) -> Self {
        match g {
            Gain::Scalar(v) => GainSpec::Scalar(v),
            Gain::Diagonal(v) => GainSpec::Diagonal(v),
            Gain::TimeConstant(t) => GainSpec::TimeConstant { time_constant_s: t },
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
fn default_gradient_power_forgetting() -> f64 {
    GradientConfig::default().power_forgetting_per_s
}
fn default_finite_time_gain() -> GainSpec {
    FiniteTimeConfig::default().gain.into()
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
        /// Γ (default `{time_constant_s: 0.2}`, scale-free; the paper's absolute Γ is `10`).
        #[serde(default = "default_gain")]
        gain: GainSpec,
        /// ℓ [1/s] (default 1, the paper's).
        #[serde(default = "default_forgetting")]
        forgetting_per_s: f64,
    },
    /// Finite-time law Ẑ' = −Γ W/(‖W‖ + ε) (Na et al.).
    FiniteTime {
        /// Γ (default `{time_constant_s: 0.2}`, scale-free; or an absolute Γ, the speed far from the solution).
        #[serde(default = "default_finite_time_gain")]
        gain: GainSpec,
        /// ℓ [1/s] (default 1).
        #[serde(default = "default_forgetting")]
        forgetting_per_s: f64,
        /// Boundary layer ε of an absolute Γ [unit of W] (default 1e-3).
        #[serde(default = "FiniteTimeSpecDefaults::boundary_layer")]
        boundary_layer: f64,
        /// Boundary layer of the scale-free gain, relative to the block's normalised Q [1] (default 0.1).
        #[serde(default = "FiniteTimeSpecDefaults::relative_boundary_layer")]
        relative_boundary_layer: f64,
    },
    /// Recursive least squares with exponential forgetting and bounded covariance.
    Rls {
        /// Forgetting rate ℓ [1/s], ≥ 0: each sample forgets by e^(−ℓ dt) (default 0.2, a 5 s memory).
        #[serde(default = "RlsSpecDefaults::forgetting_per_s")]
        forgetting_per_s: f64,
        /// Start from the exact least-squares solution once a block is well conditioned (default true); false
        /// starts from the prior `initial_covariance`.
        #[serde(default = "RlsSpecDefaults::exact_initialisation")]
        exact_initialisation: bool,
        /// Conditioning det R/Π R_ii needed for the exact initialisation [1] (default 1e-3).
        #[serde(default = "RlsSpecDefaults::min_conditioning")]
        min_conditioning: f64,
        /// Prior covariance c (C₀ = c I) [parameter²], used without exact initialisation (default 100).
        #[serde(default = "RlsSpecDefaults::initial_covariance")]
        initial_covariance: f64,
        /// Scale-free wind-up bound G [1] (covariance relative to the flight's mean excitation; default 1e4;
        /// null = none).
        #[serde(default = "RlsSpecDefaults::max_relative_covariance")]
        max_relative_covariance: Option<f64>,
        /// Absolute bound on the covariance's eigenvalues [parameter²] (default null = none).
        #[serde(default)]
        max_covariance: Option<f64>,
    },
    /// Normalised gradient Ẑ' = Γ Yᵀ(X − YẐ)/(1 + ν‖Y‖²), or scale-free Γ = (mean column power)⁻¹/τ.
    Gradient {
        /// Γ (default `{time_constant_s: 0.2}`, scale-free; an absolute Γ uses ν).
        #[serde(default = "default_gradient_gain")]
        gain: GainSpec,
        /// ν of an absolute Γ (default 1).
        #[serde(default = "default_gradient_normalisation")]
        normalisation: f64,
        /// Forgetting rate of the mean column power of the scale-free gain [1/s] (default 1).
        #[serde(default = "default_gradient_power_forgetting")]
        power_forgetting_per_s: f64,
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
    /// Recursive instrumental variables: least squares with the regressor `instrument_delay_s` earlier as the
    /// instrument, consistent when the regressor carries white measurement noise (errors in variables).
    Iv {
        /// ℓ [1/s] (default 0.2, a 5 s memory).
        #[serde(default = "IvSpecDefaults::forgetting_per_s")]
        forgetting_per_s: f64,
        /// Age of the instrument [s] (default 0.02).
        #[serde(default = "IvSpecDefaults::instrument_delay_s")]
        instrument_delay_s: f64,
    },
}

struct IvSpecDefaults;
impl IvSpecDefaults {
    fn forgetting_per_s() -> f64 {
        IvConfig::default().forgetting_per_s
    }
    fn instrument_delay_s() -> f64 {
        IvConfig::default().instrument_delay_s
    }
}

struct FiniteTimeSpecDefaults;
impl FiniteTimeSpecDefaults {
    fn boundary_layer() -> f64 {
        FiniteTimeConfig::default().boundary_layer
    }
    fn relative_boundary_layer() -> f64 {
        FiniteTimeConfig::default().relative_boundary_layer
    }
}
struct RlsSpecDefaults;
impl RlsSpecDefaults {
    fn forgetting_per_s() -> f64 {
        RlsConfig::default().forgetting_per_s
    }
    fn exact_initialisation() -> bool {
        RlsConfig::default().exact_initialisation
    }
    fn min_conditioning() -> f64 {
        RlsConfig::default().min_conditioning
    }
    fn initial_covariance() -> f64 {
        RlsConfig::default().initial_covariance
    }
    fn max_relative_covariance() -> Option<f64> {
        RlsConfig::default().max_relative_covariance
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
            LawSpec::Iv { .. } => "iv",
        }
    }

    fn to_config(&self) -> LawConfig {
        match self {
            LawSpec::Adaptive { gain, forgetting_per_s } => {
                LawConfig::Adaptive(AdaptiveConfig { forgetting_per_s: *forgetting_per_s, gain: gain.into() })
            }
            LawSpec::FiniteTime { gain, forgetting_per_s, boundary_layer, relative_boundary_layer } => {
                LawConfig::FiniteTime(FiniteTimeConfig {
                    forgetting_per_s: *forgetting_per_s,
                    gain: gain.into(),
                    boundary_layer: *boundary_layer,
                    relative_boundary_layer: *relative_boundary_layer,
                    ..FiniteTimeConfig::default()
                })
            }
            LawSpec::Rls {
                forgetting_per_s,
                exact_initialisation,
                min_conditioning,
                initial_covariance,
                max_relative_covariance,
                max_covariance,
            } => LawConfig::Rls(RlsConfig {
                forgetting_per_s: *forgetting_per_s,
                exact_initialisation: *exact_initialisation,
                min_conditioning: *min_conditioning,
                initial_covariance: *initial_covariance,
                max_relative_covariance: *max_relative_covariance,
                max_covariance: *max_covariance,
            }),
            LawSpec::Gradient { gain, normalisation, power_forgetting_per_s } => LawConfig::Gradient(GradientConfig {
                gain: gain.into(),
                normalisation: *normalisation,
                power_forgetting_per_s: *power_forgetting_per_s,
            }),
            LawSpec::Drem { gain, forgetting_per_s } => {
                LawConfig::Drem(DremConfig { forgetting_per_s: *forgetting_per_s, gain: gain.into() })
            }
            LawSpec::BatchLs => LawConfig::BatchLs(BatchLsConfig::default()),
            LawSpec::Iv { forgetting_per_s, instrument_delay_s } => LawConfig::Iv(IvConfig {
                forgetting_per_s: *forgetting_per_s,
                instrument_delay_s: *instrument_delay_s,
                ..IvConfig::default()
            }),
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

/// The trim column of a rotational axis (estimator crate `terms::Trim`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum TrimSpec {
    /// No trim. Default.
    #[default]
    None,
    /// A constant angular-acceleration offset [rad/s²] (rotor mismatch, a bent arm).
    Constant,
    /// An offset proportional to the collective thrust [rad/(s²·N)] (a centre-of-mass offset).
    Thrust,
}

/// The damping column of a rotational axis (estimator crate `terms::Damping`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum DampingSpec {
    /// No damping. Default.
    #[default]
    None,
    /// Rate damping [1/s] (inflow damping of roll and pitch, rotor drag in yaw).
    Rate,
    /// A moment proportional to the body velocity [rad/(s²·m/s)]: roll from lateral, pitch from forward velocity
    /// (not for yaw). Needs attitude and velocity.
    Velocity,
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

/// The band of band-limited regression.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BandSpec {
    /// First-order high-pass corner [Hz], > 0.
    pub high_pass_hz: f64,
    /// Optional first-order low-pass corner [Hz], > `high_pass_hz`. Default none.
    #[serde(default)]
    pub low_pass_hz: Option<f64>,
}

/// Model terms outside the paper's model (estimator crate `terms`; docs/real-flights.md): each optional, all off
/// by default. The laws keep estimating a1…a7; the terms' columns are projected out of every row exactly.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct TermsSpec {
    /// Trim column per rotational axis: `none`, `constant` or `thrust`, one value or three. Default `none`.
    pub trim: PerAxis<TrimSpec>,
    /// Damping column per rotational axis: `none`, `rate` or `velocity` (roll and pitch only), one value or three.
    /// Default `none`.
    pub damping: PerAxis<DampingSpec>,
    /// Linear translational drag column −v on the a1 rows (needs `translational: velocity_all_axes` or
    /// `velocity_x_only`). Default false.
    pub drag: bool,
    /// Forgetting rate of the terms' statistics [1/s], ≥ 0. Default 0.1.
    pub forgetting_per_s: f64,
    /// Band-limited regression: the same band-pass on target and regressor. Default none.
    pub band: Option<BandSpec>,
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
            trim: self.trim.values().map(|t| match t {
                TrimSpec::None => Trim::None,
                TrimSpec::Constant => Trim::Constant,
                TrimSpec::Thrust => Trim::Thrust,
            }),
            damping: self.damping.values().map(|d| match d {
                DampingSpec::None => Damping::None,
                DampingSpec::Rate => Damping::Rate,
                DampingSpec::Velocity => Damping::Velocity,
            }),
            drag: self.drag,
            forgetting_per_s: self.forgetting_per_s,
            band: self.band.map(|b| BandConfig { high_pass_hz: b.high_pass_hz, low_pass_hz: b.low_pass_hz }),
        }
    }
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
    fn default_rate_hz() -> f64 {
        200.0
    }
    fn default_filter_time_constant_s() -> f64 {
        0.001
    }
    fn default_true() -> bool {
        true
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
            law: self.law.to_config(),
            initial_estimate: self.initial_estimate,
            bounds,
            excitation,
            terms: self.terms.to_config(),
        };
        quadest_estimator::ModelTerms::new(&config.terms).map_err(|e| ("terms".to_owned(), e.to_string()))?;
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
        quadest_estimator::ExcitationMonitor::new(&config.excitation)
            .map_err(|e| ("excitation".to_owned(), e.to_string()))?;
        quadest_estimator::Estimator::new(&config)
            .map_err(|e| (format!("law ({})", self.law.name()), e.to_string()))?;
        Ok(config)
    }
}
