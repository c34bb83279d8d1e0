//! MPU-6050 device model (datasheet PS-MPU-6000A-00 rev 3.4), driven by the true motion.
//!
//! The model is a device, not Gaussian noise on truth. Per physics step it forms the ideal sensor-frame inputs
//! from the true state, then runs the chip's internal clock:
//!
//! ```text
//! truth ─► specific force at the sensor  f_s = R_sb (R_bw (a − g_vec) + α × r + ω × (ω × r)),  ω_s = R_sb ω_b
//!       ─► per-unit errors      y = M x + k₃ ⊙ (M x)³          (M = I + diag(scale) + cross-axis)
//!       ─► gyro g-sensitivity   ω += G f_s
//!       ─► interpolate linearly between physics steps to every internal tick (gyro 8 kHz with DLPF_CFG 0,
//!          1 kHz otherwise; accel 1 kHz, its last value held between ticks when the gyro runs at 8 kHz)
//!       ─► + bias (turn-on + Gauss–Markov "bias instability" + random walk, advanced at 1 kHz)
//!       ─► + white noise drawn per internal tick, σ = N √(f_internal / 2)   (one-sided density N)
//!       ─► DLPF (see [`dlpf`]) ─► SMPLRT_DIV decimation ─► 16-bit quantisation + saturation ─► [`ImuSample`]
//! ```
//!
//! Every term can be switched off ([`Mpu6050Terms`]); [`Mpu6050Config::ideal`] switches them all off and the
//! samples equal the truth exactly (bit for bit, when the sample instants coincide with physics steps).
//! [`Mpu6050Config::datasheet`] (= `Default`) uses the datasheet's typical figures.
//!
//! **Per-unit errors** (scale factor, cross-axis, nonlinearity, turn-on bias) are drawn once per device from the
//! run seed, on their own streams (`{prefix}/gyro/unit`, `{prefix}/accel/unit`), always in the same order and
//! whatever the switches say, so switching one term off never changes another's numbers. The datasheet's
//! tolerances are read as **3σ bounds of a Gaussian** by default ([`ToleranceDistribution::Gaussian3Sigma`];
//! [`ToleranceDistribution::Uniform`] reads them as hard bounds instead). Noise and bias drift use
//! `{prefix}/gyro/noise`, `{prefix}/accel/noise`, `{prefix}/gyro/bias`, `{prefix}/accel/bias` (`prefix` is `imu`
//! unless [`Mpu6050::with_stream_prefix`] says otherwise).
//!
//! **Noise convention.** Densities are one-sided, as the datasheet uses them (0.005 °/s/√Hz gives the quoted
//! 0.05 °/s RMS in 100 Hz): the standard deviation after a filter of noise bandwidth `B` is `N √B`, and the
//! Allan deviation of the white part is `N / √(2τ)` (an IEEE angle/velocity random-walk coefficient of `N/√2`).
//!
//! **Bias drift.** Published Allan figures for the part are thin, so both are parameters with assumed defaults:
//! a first-order Gauss–Markov process scaled so that its Allan-deviation peak equals the flicker floor
//! `0.664 B` of a bias instability `B`, and a random walk whose standard deviation grows as `K √t`
//! (Allan deviation `K √(τ/3)`). Both are advanced at 1 kHz, far above their bandwidth.
//!
//! **Timing.** The device is built for a fixed physics rate and is stepped once after every physics step
//! ([`Mpu6050::step`]); the sample-rate divider must not produce more than one sample per physics step
//! (validation rejects it). Internal ticks between physics steps see the truth interpolated linearly between the
//! two states (noise is still drawn per internal tick, so its density does not depend on the physics rate);
//! the interpolation attenuates content near the physics Nyquist rate (e.g. −1.9 dB at 256 Hz with 1 kHz
//! physics), so run physics at 8 kHz to study DLPF_CFG 0 at full bandwidth. The first step initialises the
//! filters at steady state (no start-up transient).
//!
//! Cost: no allocation in `step`; one rotation and two 3×3 products per physics step, and per internal tick three
//! (gyro) plus, at 1 kHz, three (accel) normal draws and a biquad.

pub mod allan;
pub mod dlpf;
mod error;

pub use error::SensorConfigError;

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use rand::RngExt;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use self::dlpf::{Dlpf, DlpfDesign, DlpfSensor, INTERNAL_RATE_HZ};
pub(crate) use self::error::{in_range, non_negative, physics_rate as validate_physics_rate, positive};
use crate::rng::{self, StreamRng};
use crate::state::RigidState;

/// Standard gravity used by the datasheet's `g` and `mg` figures [m/s²] (not the simulated gravity).
pub const STANDARD_GRAVITY_M_S2: f64 = 9.80665;
/// Degrees to radians.
const DEG: f64 = std::f64::consts::PI / 180.0;
/// Gyro full-scale ranges the device offers (`FS_SEL` 0–3) [°/s].
pub const GYRO_FULL_SCALES_DPS: &[u32] = &[250, 500, 1000, 2000];
/// Accelerometer full-scale ranges the device offers (`AFS_SEL` 0–3) \[g\].
pub const ACCEL_FULL_SCALES_G: &[u32] = &[2, 4, 8, 16];

/// Gyro sensitivity of a full-scale range, from the datasheet [LSB/(°/s)] (`None` if the range is not offered).
pub fn gyro_sensitivity_lsb_per_dps(full_scale_dps: u32) -> Option<f64> {
    match full_scale_dps {
        250 => Some(131.0),
        500 => Some(65.5),
        1000 => Some(32.8),
        2000 => Some(16.4),
        _ => None,
    }
}

/// Accelerometer sensitivity of a full-scale range, from the datasheet [LSB/g] (`None` if not offered).
pub fn accel_sensitivity_lsb_per_g(full_scale_g: u32) -> Option<f64> {
    match full_scale_g {
        2 => Some(16384.0),
        4 => Some(8192.0),
        8 => Some(4096.0),
        16 => Some(2048.0),
        _ => None,
    }
}

/// How a datasheet tolerance `±t` is turned into a per-unit random draw.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ToleranceDistribution {
    /// Gaussian with `σ = t / 3` (the tolerance is a 3σ bound; 0.27 % of units exceed it). Default.
    #[default]
    #[serde(rename = "gaussian_3_sigma")]
    Gaussian3Sigma,
    /// Uniform on `[−t, t]` (the tolerance is a hard bound).
    Uniform,
}

/// Switches for each modelled effect (all `true` by default; all `false` in [`Mpu6050Config::ideal`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct Mpu6050Terms {
    /// Per-unit scale-factor error. Default `true`.
    pub scale_factor: bool,
    /// Per-unit cross-axis sensitivity / misalignment matrix. Default `true`.
    pub cross_axis: bool,
    /// Per-unit cubic nonlinearity. Default `true`.
    pub nonlinearity: bool,
    /// Per-unit turn-on bias (initial zero-rate / zero-g offset). Default `true`.
    pub turn_on_bias: bool,
    /// Gauss–Markov bias-instability process. Default `true`.
    pub bias_instability: bool,
    /// Bias random walk. Default `true`.
    pub bias_random_walk: bool,
    /// Gyro sensitivity to specific force (g-sensitivity). Default `true`.
    pub g_sensitivity: bool,
    /// White noise at the internal rate. Default `true`.
    pub white_noise: bool,
    /// The DLPF and the accelerometer's 1 kHz sample-and-hold (off: no filter, no filter delay, and the
    /// accelerometer is sampled at every gyro tick; the gyro internal and output rates still follow the
    /// registers). Default `true`.
    pub dlpf: bool,
    /// 16-bit quantisation (off: SI outputs are not rounded to whole LSB; raw counts are still produced).
    /// Default `true`.
    pub quantisation: bool,
    /// Saturation at the full-scale limits (−32768…+32767 LSB). Default `true`.
    pub saturation: bool,
}

impl Default for Mpu6050Terms {
    fn default() -> Self {
        Self::all(true)
    }
}

impl Mpu6050Terms {
    /// Every switch set to `on`.
    pub fn all(on: bool) -> Self {
        Self {
            scale_factor: on,
            cross_axis: on,
            nonlinearity: on,
            turn_on_bias: on,
            bias_instability: on,
            bias_random_walk: on,
            g_sensitivity: on,
            white_noise: on,
            dlpf: on,
            quantisation: on,
            saturation: on,
        }
    }
}

/// Gyroscope parameters. Defaults are the datasheet's typical figures where it gives them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct GyroConfig {
    /// Full-scale range ±250/500/1000/2000 [°/s]. Default 2000 (what flight controllers select; the chip's
    /// power-on value is 250).
    pub full_scale_dps: u32,
    /// One-sided rate noise spectral density [rad/s/√Hz]. Default 0.005 °/s/√Hz = 8.73e-5.
    pub noise_density_rad_s_sqrt_hz: f64,
    /// Scale-factor tolerance (fraction). Default 0.03 (±3 %).
    pub scale_factor_tolerance_fraction: f64,
    /// Nonlinearity: deviation from the best-fit straight line, fraction of full scale. Default 0.002 (0.2 %).
    pub nonlinearity_fraction: f64,
    /// Cross-axis sensitivity tolerance (fraction, each off-diagonal term). Default 0.02 (±2 %).
    pub cross_axis_tolerance_fraction: f64,
    /// Turn-on (zero-rate output) bias tolerance per axis [rad/s]. Default ±20 °/s = 0.349 on each axis.
    pub turn_on_bias_tolerance_rad_s: [f64; 3],
    /// Bias instability `B` (Allan floor `0.664 B`) [rad/s]. Default 20 °/h = 9.70e-5 (assumed: not in the
    /// datasheet).
    pub bias_instability_rad_s: f64,
    /// Correlation time of the Gauss–Markov bias-instability process \[s\]. Default 100.
    pub bias_correlation_time_s: f64,
    /// Bias random walk `K`: the bias standard deviation grows as `K √t` [rad/s/√s = rad/s²/√Hz].
    /// Default 2e-5 (assumed: not in the datasheet).
    pub bias_random_walk_rad_s2_sqrt_hz: f64,
    /// Linear-acceleration (g) sensitivity, applied per axis to the same-axis specific force
    /// [(rad/s)/(m/s²)]. Default 0.1 °/s/g = 1.78e-4.
    pub g_sensitivity_rad_s_per_m_s2: f64,
}

impl Default for GyroConfig {
    fn default() -> Self {
        Self {
            full_scale_dps: 2000,
            noise_density_rad_s_sqrt_hz: 0.005 * DEG,
            scale_factor_tolerance_fraction: 0.03,
            nonlinearity_fraction: 0.002,
            cross_axis_tolerance_fraction: 0.02,
            turn_on_bias_tolerance_rad_s: [20.0 * DEG; 3],
            bias_instability_rad_s: 20.0 / 3600.0 * DEG,
            bias_correlation_time_s: 100.0,
            bias_random_walk_rad_s2_sqrt_hz: 2e-5,
            g_sensitivity_rad_s_per_m_s2: 0.1 * DEG / STANDARD_GRAVITY_M_S2,
        }
    }
}

/// Accelerometer parameters. Defaults are the datasheet's typical figures where it gives them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct AccelConfig {
    /// Full-scale range ±2/4/8/16 \[g\]. Default 8 (what flight controllers select; power-on value is 2).
    pub full_scale_g: u32,
    /// One-sided noise spectral density [m/s²/√Hz]. Default 400 µg/√Hz = 3.92e-3.
    pub noise_density_m_s2_sqrt_hz: f64,
    /// Scale-factor tolerance (fraction). Default 0.03 (±3 %).
    pub scale_factor_tolerance_fraction: f64,
    /// Nonlinearity: deviation from the best-fit straight line, fraction of full scale. Default 0.005 (0.5 %).
    pub nonlinearity_fraction: f64,
    /// Cross-axis sensitivity tolerance (fraction, each off-diagonal term). Default 0.02 (±2 %).
    pub cross_axis_tolerance_fraction: f64,
    /// Turn-on (zero-g) offset tolerance per axis [m/s²]. Default X, Y ±50 mg, Z ±80 mg
    /// (0.490, 0.490, 0.785).
    pub turn_on_bias_tolerance_m_s2: [f64; 3],
    /// Bias instability `B` (Allan floor `0.664 B`) [m/s²]. Default 1e-3 (≈ 0.1 mg; assumed).
    pub bias_instability_m_s2: f64,
    /// Correlation time of the Gauss–Markov bias-instability process \[s\]. Default 100.
    pub bias_correlation_time_s: f64,
    /// Bias random walk `K`: the bias standard deviation grows as `K √t` [m/s²/√s = m/s³/√Hz].
    /// Default 2e-4 (assumed).
    pub bias_random_walk_m_s3_sqrt_hz: f64,
}

impl Default for AccelConfig {
    fn default() -> Self {
        let mg = 1e-3 * STANDARD_GRAVITY_M_S2;
        Self {
            full_scale_g: 8,
            noise_density_m_s2_sqrt_hz: 400e-6 * STANDARD_GRAVITY_M_S2,
            scale_factor_tolerance_fraction: 0.03,
            nonlinearity_fraction: 0.005,
            cross_axis_tolerance_fraction: 0.02,
            turn_on_bias_tolerance_m_s2: [50.0 * mg, 50.0 * mg, 80.0 * mg],
            bias_instability_m_s2: 1e-3,
            bias_correlation_time_s: 100.0,
            bias_random_walk_m_s3_sqrt_hz: 2e-4,
        }
    }
}

/// Configuration of one MPU-6050. `Default` is [`Mpu6050Config::datasheet`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct Mpu6050Config {
    /// `DLPF_CFG` (register 26), 0–6: filter bandwidth and delay, and gyro internal rate (8 kHz for 0,
    /// 1 kHz otherwise). Default 3 (gyro 42 Hz / 4.8 ms, accel 44 Hz / 4.9 ms).
    pub dlpf_cfg: u8,
    /// `SMPLRT_DIV` (register 25): output rate = gyro internal rate / (1 + SMPLRT_DIV). Default 0 (1 kHz with
    /// `dlpf_cfg` 3).
    pub smplrt_div: u8,
    /// Mounting rotation `sensor_from_body` as ZYX Euler angles `[roll, pitch, yaw]` \[rad\]
    /// (`R = Rz(yaw) Ry(pitch) Rx(roll)` maps body vectors to sensor axes). Default `[0, 0, 0]`.
    pub sensor_from_body_rpy_rad: [f64; 3],
    /// Position of the sensor relative to the body origin (centre of mass), body frame \[m\]. Default `[0, 0, 0]`.
    pub lever_arm_body_m: [f64; 3],
    /// How tolerances become per-unit draws. Default `gaussian_3_sigma`.
    pub tolerance_distribution: ToleranceDistribution,
    /// Gyroscope parameters.
    pub gyro: GyroConfig,
    /// Accelerometer parameters.
    pub accel: AccelConfig,
    /// Effect switches (all on by default).
    pub terms: Mpu6050Terms,
}

impl Default for Mpu6050Config {
    fn default() -> Self {
        Self {
            dlpf_cfg: 3,
            smplrt_div: 0,
            sensor_from_body_rpy_rad: [0.0; 3],
            lever_arm_body_m: [0.0; 3],
            tolerance_distribution: ToleranceDistribution::default(),
            gyro: GyroConfig::default(),
            accel: AccelConfig::default(),
            terms: Mpu6050Terms::default(),
        }
    }
}

impl Mpu6050Config {
    /// Every effect on, with the datasheet's typical figures (same as `Default`).
    pub fn datasheet() -> Self {
        Self::default()
    }

    /// Every effect off: samples are the truth exactly (no errors, noise, filter delay, quantisation or
    /// saturation). Registers and parameters keep their defaults, so switching one term back on gives the
    /// datasheet figure for it.
    pub fn ideal() -> Self {
        Self { terms: Mpu6050Terms::all(false), ..Self::default() }
    }

    /// Sets `DLPF_CFG` (0–6; checked by [`Self::validate`]).
    pub fn with_dlpf_cfg(mut self, dlpf_cfg: u8) -> Self {
        self.dlpf_cfg = dlpf_cfg;
        self
    }

    /// Sets `SMPLRT_DIV`.
    pub fn with_smplrt_div(mut self, smplrt_div: u8) -> Self {
        self.smplrt_div = smplrt_div;
        self
    }

    /// Sets the gyro full-scale range [°/s] (250/500/1000/2000; checked by [`Self::validate`]).
    pub fn with_gyro_range_dps(mut self, full_scale_dps: u32) -> Self {
        self.gyro.full_scale_dps = full_scale_dps;
        self
    }

    /// Sets the accelerometer full-scale range \[g\] (2/4/8/16; checked by [`Self::validate`]).
    pub fn with_accel_range_g(mut self, full_scale_g: u32) -> Self {
        self.accel.full_scale_g = full_scale_g;
        self
    }

    /// Replaces the effect switches.
    pub fn with_terms(mut self, terms: Mpu6050Terms) -> Self {
        self.terms = terms;
        self
    }

    /// Gyro internal sample rate for this `DLPF_CFG` \[Hz\] (8000 for 0, 1000 otherwise).
    pub fn gyro_internal_rate_hz(&self) -> f64 {
        if self.dlpf_cfg == 0 { dlpf::GYRO_INTERNAL_RATE_FAST_HZ } else { INTERNAL_RATE_HZ }
    }

    /// Output sample rate, gyro internal rate / (1 + SMPLRT_DIV) \[Hz\].
    pub fn sample_rate_hz(&self) -> f64 {
        self.gyro_internal_rate_hz() / (1.0 + f64::from(self.smplrt_div))
    }

    /// Checks the configuration for a simulator stepping physics at `physics_rate_hz`.
    ///
    /// # Errors
    /// The first offending field: physics rate not positive, `dlpf_cfg` > 6, output rate above the physics rate,
    /// unsupported full-scale range, or a parameter that is negative, non-finite or out of range.
    pub fn validate(&self, physics_rate_hz: f64) -> Result<(), SensorConfigError> {
        validate_physics_rate(physics_rate_hz)?;
        if usize::from(self.dlpf_cfg) >= dlpf::DLPF_TABLE.len() {
            return Err(SensorConfigError::DlpfCfg { value: self.dlpf_cfg });
        }
        let rate_hz = self.sample_rate_hz();
        if rate_hz > physics_rate_hz * (1.0 + 1e-12) {
            return Err(SensorConfigError::RateAbovePhysics { field: "smplrt_div", rate_hz, physics_rate_hz });
        }
        if gyro_sensitivity_lsb_per_dps(self.gyro.full_scale_dps).is_none() {
            return Err(SensorConfigError::UnsupportedFullScale {
                field: "gyro.full_scale_dps",
                value: self.gyro.full_scale_dps,
                supported: GYRO_FULL_SCALES_DPS,
            });
        }
        if accel_sensitivity_lsb_per_g(self.accel.full_scale_g).is_none() {
            return Err(SensorConfigError::UnsupportedFullScale {
                field: "accel.full_scale_g",
                value: self.accel.full_scale_g,
                supported: ACCEL_FULL_SCALES_G,
            });
        }
        for v in self.sensor_from_body_rpy_rad {
            in_range("sensor_from_body_rpy_rad", v, -10.0, 10.0)?;
        }
        for v in self.lever_arm_body_m {
            in_range("lever_arm_body_m", v, -10.0, 10.0)?;
        }
        let g = &self.gyro;
        non_negative("gyro.noise_density_rad_s_sqrt_hz", g.noise_density_rad_s_sqrt_hz)?;
        in_range("gyro.scale_factor_tolerance_fraction", g.scale_factor_tolerance_fraction, 0.0, 0.5)?;
        in_range("gyro.nonlinearity_fraction", g.nonlinearity_fraction, 0.0, 0.1)?;
        in_range("gyro.cross_axis_tolerance_fraction", g.cross_axis_tolerance_fraction, 0.0, 0.5)?;
        for v in g.turn_on_bias_tolerance_rad_s {
            non_negative("gyro.turn_on_bias_tolerance_rad_s", v)?;
        }
        non_negative("gyro.bias_instability_rad_s", g.bias_instability_rad_s)?;
        positive("gyro.bias_correlation_time_s", g.bias_correlation_time_s)?;
        non_negative("gyro.bias_random_walk_rad_s2_sqrt_hz", g.bias_random_walk_rad_s2_sqrt_hz)?;
        non_negative("gyro.g_sensitivity_rad_s_per_m_s2", g.g_sensitivity_rad_s_per_m_s2)?;
        let a = &self.accel;
        non_negative("accel.noise_density_m_s2_sqrt_hz", a.noise_density_m_s2_sqrt_hz)?;
        in_range("accel.scale_factor_tolerance_fraction", a.scale_factor_tolerance_fraction, 0.0, 0.5)?;
        in_range("accel.nonlinearity_fraction", a.nonlinearity_fraction, 0.0, 0.1)?;
        in_range("accel.cross_axis_tolerance_fraction", a.cross_axis_tolerance_fraction, 0.0, 0.5)?;
        for v in a.turn_on_bias_tolerance_m_s2 {
            non_negative("accel.turn_on_bias_tolerance_m_s2", v)?;
        }
        non_negative("accel.bias_instability_m_s2", a.bias_instability_m_s2)?;
        positive("accel.bias_correlation_time_s", a.bias_correlation_time_s)?;
        non_negative("accel.bias_random_walk_m_s3_sqrt_hz", a.bias_random_walk_m_s3_sqrt_hz)?;
        Ok(())
    }

    /// The mounting rotation `sensor_from_body` described by [`Self::sensor_from_body_rpy_rad`].
    pub fn sensor_from_body(&self) -> UnitQuaternion<f64> {
        let [r, p, y] = self.sensor_from_body_rpy_rad;
        UnitQuaternion::from_euler_angles(r, p, y)
    }
}

/// Per-unit errors of one sensor (gyro or accel), drawn once per device.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorUnitErrors {
    /// Scale-factor error per axis (fraction): an axis reads `(1 + s)` times its input.
    pub scale_factor: Vector3<f64>,
    /// Cross-axis sensitivity (fractions, zero diagonal): axis `i` also reads `C_ij` times input `j`.
    pub cross_axis: Matrix3<f64>,
    /// Nonlinearity per axis as a signed fraction of full scale; modelled as the cubic `y + k₃ y³` with
    /// `k₃ = 4 n / FS²`, whose largest deviation from its best-fit (Chebyshev) straight line over ±FS is `|n| FS`.
    pub nonlinearity_fraction: Vector3<f64>,
    /// Turn-on bias per axis, in the sensor's SI unit (rad/s or m/s²).
    pub turn_on_bias: Vector3<f64>,
}

impl SensorUnitErrors {
    /// No errors.
    pub fn zero() -> Self {
        Self {
            scale_factor: Vector3::zeros(),
            cross_axis: Matrix3::zeros(),
            nonlinearity_fraction: Vector3::zeros(),
            turn_on_bias: Vector3::zeros(),
        }
    }

    /// The linear error matrix `M = I + diag(scale) + cross-axis`.
    pub fn matrix(&self) -> Matrix3<f64> {
        Matrix3::identity() + Matrix3::from_diagonal(&self.scale_factor) + self.cross_axis
    }
}

/// The per-unit errors of one MPU-6050 (after the switches in [`Mpu6050Terms`] have zeroed disabled terms).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mpu6050UnitErrors {
    /// Gyroscope errors (bias in rad/s).
    pub gyro: SensorUnitErrors,
    /// Accelerometer errors (bias in m/s²).
    pub accel: SensorUnitErrors,
}

/// One output sample of the MPU-6050, as the flight controller reads it from the data registers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImuSample {
    /// Instant the sample was taken (its internal tick) \[s\].
    pub time_s: f64,
    /// Angular rate in the sensor frame [rad/s] (counts / sensitivity unless quantisation is off).
    pub gyro_sensor_rad_s: Vector3<f64>,
    /// Specific force in the sensor frame [m/s²] (+g on z at rest, level).
    pub accel_sensor_m_s2: Vector3<f64>,
    /// Raw `GYRO_\[XYZ\]OUT` registers \[LSB\] (always rounded and clamped to 16 bits).
    pub gyro_counts: [i16; 3],
    /// Raw `ACCEL_\[XYZ\]OUT` registers \[LSB\] (always rounded and clamped to 16 bits).
    pub accel_counts: [i16; 3],
}

impl ImuSample {
    /// Gyro reading rotated into the body frame with the (nominal) mounting `sensor_from_body` [rad/s].
    pub fn gyro_body_rad_s(&self, sensor_from_body: &UnitQuaternion<f64>) -> Vector3<f64> {
        sensor_from_body.inverse_transform_vector(&self.gyro_sensor_rad_s)
    }

    /// Accelerometer reading rotated into the body frame with the (nominal) mounting `sensor_from_body` [m/s²].
    pub fn accel_body_m_s2(&self, sensor_from_body: &UnitQuaternion<f64>) -> Vector3<f64> {
        sensor_from_body.inverse_transform_vector(&self.accel_sensor_m_s2)
    }
}

/// Linear error path of one sensor: `y = M x`, then `y + k₃ ⊙ y³`.
#[derive(Debug, Clone)]
struct ErrorPath {
    matrix: Matrix3<f64>,
    use_matrix: bool,
    cubic: Vector3<f64>,
    use_cubic: bool,
}

impl ErrorPath {
    fn new(unit: &SensorUnitErrors, full_scale_si: f64) -> Self {
        let use_matrix = unit.scale_factor != Vector3::zeros() || unit.cross_axis != Matrix3::zeros();
        let use_cubic = unit.nonlinearity_fraction != Vector3::zeros();
        Self {
            matrix: unit.matrix(),
            use_matrix,
            cubic: unit.nonlinearity_fraction * (4.0 / (full_scale_si * full_scale_si)),
            use_cubic,
        }
    }

    #[inline]
    fn apply(&self, x: Vector3<f64>) -> Vector3<f64> {
        let y = if self.use_matrix { self.matrix * x } else { x };
        if self.use_cubic { y + self.cubic.component_mul(&y.map(|v| v * v * v)) } else { y }
    }
}

/// Turn-on bias plus Gauss–Markov and random-walk drift of one sensor, advanced at 1 kHz.
#[derive(Debug, Clone)]
struct BiasProcess {
    turn_on: Vector3<f64>,
    markov: Vector3<f64>,
    walk: Vector3<f64>,
    total: Vector3<f64>,
    markov_phi: f64,
    markov_drive_sigma: f64,
    walk_step_sigma: f64,
    rng: StreamRng,
}

impl BiasProcess {
    /// `instability` is `B`; the Gauss–Markov σ is `0.664 B / 0.6175`; `walk` is `K` [unit/√s].
    fn new(turn_on: Vector3<f64>, instability: f64, correlation_time_s: f64, walk: f64, mut rng: StreamRng) -> Self {
        let dt = 1.0 / INTERNAL_RATE_HZ;
        let sigma = instability * allan::FLICKER_FLOOR_RATIO / allan::gauss_markov_allan_peak_ratio();
        let phi = (-dt / correlation_time_s).exp();
        // Start in the stationary distribution, so the process has no turn-on transient of its own.
        let markov = if sigma > 0.0 { normal3(&mut rng) * sigma } else { Vector3::zeros() };
        Self {
            turn_on,
            markov,
            walk: Vector3::zeros(),
            total: turn_on + markov,
            markov_phi: phi,
            markov_drive_sigma: sigma * (1.0 - phi * phi).sqrt(),
            walk_step_sigma: walk * dt.sqrt(),
            rng,
        }
    }

    #[inline]
    fn advance(&mut self) {
        if self.markov_drive_sigma > 0.0 {
            self.markov = self.markov * self.markov_phi + normal3(&mut self.rng) * self.markov_drive_sigma;
        }
        if self.walk_step_sigma > 0.0 {
            self.walk += normal3(&mut self.rng) * self.walk_step_sigma;
        }
        self.total = self.turn_on + self.markov + self.walk;
    }
}

/// Three independent standard normal draws.
#[inline]
fn normal3(rng: &mut StreamRng) -> Vector3<f64> {
    let x: f64 = StandardNormal.sample(rng);
    let y: f64 = StandardNormal.sample(rng);
    let z: f64 = StandardNormal.sample(rng);
    Vector3::new(x, y, z)
}

/// One draw within tolerance `bound` (always consumes the same draws whatever the bound).
fn draw(rng: &mut StreamRng, distribution: ToleranceDistribution, bound: f64) -> f64 {
    match distribution {
        ToleranceDistribution::Gaussian3Sigma => {
            let z: f64 = StandardNormal.sample(rng);
            z * bound / 3.0
        }
        ToleranceDistribution::Uniform => (2.0 * rng.random::<f64>() - 1.0) * bound,
    }
}

/// Draws one sensor's unit errors in a fixed order (scale ×3, cross-axis ×6, nonlinearity ×3, bias ×3), then
/// zeroes the terms that are switched off.
fn draw_unit_errors(
    rng: &mut StreamRng,
    distribution: ToleranceDistribution,
    tolerances: (f64, f64, f64, [f64; 3]),
    terms: &Mpu6050Terms,
) -> SensorUnitErrors {
    let (scale, cross, nonlinearity, bias) = tolerances;
    let mut u = SensorUnitErrors::zero();
    for i in 0..3 {
        u.scale_factor[i] = draw(rng, distribution, scale);
    }
    for (i, j) in [(0, 1), (0, 2), (1, 0), (1, 2), (2, 0), (2, 1)] {
        u.cross_axis[(i, j)] = draw(rng, distribution, cross);
    }
    for i in 0..3 {
        u.nonlinearity_fraction[i] = draw(rng, distribution, nonlinearity);
    }
    for (i, b) in bias.iter().enumerate() {
        u.turn_on_bias[i] = draw(rng, distribution, *b);
    }
    if !terms.scale_factor {
        u.scale_factor = Vector3::zeros();
    }
    if !terms.cross_axis {
        u.cross_axis = Matrix3::zeros();
    }
    if !terms.nonlinearity {
        u.nonlinearity_fraction = Vector3::zeros();
    }
    if !terms.turn_on_bias {
        u.turn_on_bias = Vector3::zeros();
    }
    u
}

/// Rounds to whole LSB and clamps to 16 bits; returns the counts and the SI value the switches ask for.
#[inline]
fn quantise(v: Vector3<f64>, lsb_per_unit: f64, quantisation: bool, saturation: bool) -> ([i16; 3], Vector3<f64>) {
    let mut counts = [0_i16; 3];
    let mut out = v;
    for i in 0..3 {
        let scaled = v[i] * lsb_per_unit;
        let rounded = scaled.round();
        let clamped = rounded.clamp(-32768.0, 32767.0);
        // In range by the clamp (NaN maps to 0).
        counts[i] = clamped as i16;
        out[i] = match (quantisation, saturation) {
            (true, true) => clamped / lsb_per_unit,
            (true, false) => rounded / lsb_per_unit,
            (false, true) => v[i].clamp(-32768.0 / lsb_per_unit, 32767.0 / lsb_per_unit),
            (false, false) => v[i],
        };
    }
    (counts, out)
}

/// A simulated MPU-6050, stepped after every physics step with the true state.
#[derive(Debug, Clone)]
pub struct Mpu6050 {
    config: Mpu6050Config,
    physics_rate_hz: f64,
    gyro_rate_hz: f64,
    accel_every: u64,
    bias_every: u64,
    output_every: u64,
    sensor_from_body: UnitQuaternion<f64>,
    rotate: bool,
    lever_arm_body_m: Vector3<f64>,
    use_lever_arm: bool,
    unit: Mpu6050UnitErrors,
    gyro_path: ErrorPath,
    accel_path: ErrorPath,
    g_sensitivity: f64,
    gyro_noise_sigma: f64,
    accel_noise_sigma: f64,
    gyro_bias: BiasProcess,
    accel_bias: BiasProcess,
    gyro_dlpf: Option<Dlpf>,
    accel_dlpf: Option<Dlpf>,
    gyro_design: Option<DlpfDesign>,
    accel_design: Option<DlpfDesign>,
    gyro_noise_rng: StreamRng,
    accel_noise_rng: StreamRng,
    gyro_lsb_per_rad_s: f64,
    accel_lsb_per_m_s2: f64,
    steps: u64,
    next_tick: u64,
    started: bool,
    settled: bool,
    prev_time_s: f64,
    prev_gyro: Vector3<f64>,
    prev_accel: Vector3<f64>,
    gyro_out: Vector3<f64>,
    accel_out: Vector3<f64>,
}

impl Mpu6050 {
    /// A device for a simulator stepping physics at `physics_rate_hz`, with unit errors and noise drawn from
    /// the streams `imu/...` of `run_seed`.
    ///
    /// # Errors
    /// [`Mpu6050Config::validate`]'s.
    pub fn new(config: &Mpu6050Config, physics_rate_hz: f64, run_seed: u64) -> Result<Self, SensorConfigError> {
        Self::with_stream_prefix(config, physics_rate_hz, run_seed, "imu")
    }

    /// As [`Self::new`], with random streams named `{prefix}/gyro/unit`, … (for several IMUs in one run).
    ///
    /// # Errors
    /// [`Mpu6050Config::validate`]'s.
    pub fn with_stream_prefix(
        config: &Mpu6050Config,
        physics_rate_hz: f64,
        run_seed: u64,
        prefix: &str,
    ) -> Result<Self, SensorConfigError> {
        config.validate(physics_rate_hz)?;
        let terms = config.terms;
        let stream = |name: &str| rng::stream(run_seed, &format!("{prefix}/{name}"));
        let gyro_lsb_per_dps = gyro_sensitivity_lsb_per_dps(config.gyro.full_scale_dps).unwrap_or(16.4);
        let accel_lsb_per_g = accel_sensitivity_lsb_per_g(config.accel.full_scale_g).unwrap_or(4096.0);
        let g = &config.gyro;
        let a = &config.accel;
        let gyro_unit = draw_unit_errors(
            &mut stream("gyro/unit"),
            config.tolerance_distribution,
            (
                g.scale_factor_tolerance_fraction,
                g.cross_axis_tolerance_fraction,
                g.nonlinearity_fraction,
                g.turn_on_bias_tolerance_rad_s,
            ),
            &terms,
        );
        let accel_unit = draw_unit_errors(
            &mut stream("accel/unit"),
            config.tolerance_distribution,
            (
                a.scale_factor_tolerance_fraction,
                a.cross_axis_tolerance_fraction,
                a.nonlinearity_fraction,
                a.turn_on_bias_tolerance_m_s2,
            ),
            &terms,
        );
        let gyro_fs_si = f64::from(config.gyro.full_scale_dps) * DEG;
        let accel_fs_si = f64::from(config.accel.full_scale_g) * STANDARD_GRAVITY_M_S2;
        let gyro_rate_hz = config.gyro_internal_rate_hz();
        let bias_every = (gyro_rate_hz / INTERNAL_RATE_HZ).round().max(1.0) as u64;
        let accel_rate_hz = if terms.dlpf { INTERNAL_RATE_HZ } else { gyro_rate_hz };
        let on = |flag: bool, v: f64| if flag { v } else { 0.0 };
        let gyro_design = DlpfDesign::cached(DlpfSensor::Gyro, config.dlpf_cfg);
        let accel_design = DlpfDesign::cached(DlpfSensor::Accel, config.dlpf_cfg);
        let sensor_from_body = config.sensor_from_body();
        let lever_arm_body_m = Vector3::from(config.lever_arm_body_m);
        Ok(Self {
            physics_rate_hz,
            gyro_rate_hz,
            // Both rates are whole kHz multiples: 8 or 1 gyro ticks per accel (and bias) tick.
            accel_every: if terms.dlpf { bias_every } else { 1 },
            bias_every,
            output_every: 1 + u64::from(config.smplrt_div),
            rotate: sensor_from_body != UnitQuaternion::identity(),
            sensor_from_body,
            use_lever_arm: lever_arm_body_m != Vector3::zeros(),
            lever_arm_body_m,
            unit: Mpu6050UnitErrors { gyro: gyro_unit, accel: accel_unit },
            gyro_path: ErrorPath::new(&gyro_unit, gyro_fs_si),
            accel_path: ErrorPath::new(&accel_unit, accel_fs_si),
            g_sensitivity: on(terms.g_sensitivity, g.g_sensitivity_rad_s_per_m_s2),
            gyro_noise_sigma: on(terms.white_noise, g.noise_density_rad_s_sqrt_hz * (0.5 * gyro_rate_hz).sqrt()),
            accel_noise_sigma: on(terms.white_noise, a.noise_density_m_s2_sqrt_hz * (0.5 * accel_rate_hz).sqrt()),
            gyro_bias: BiasProcess::new(
                gyro_unit.turn_on_bias,
                on(terms.bias_instability, g.bias_instability_rad_s),
                g.bias_correlation_time_s,
                on(terms.bias_random_walk, g.bias_random_walk_rad_s2_sqrt_hz),
                stream("gyro/bias"),
            ),
            accel_bias: BiasProcess::new(
                accel_unit.turn_on_bias,
                on(terms.bias_instability, a.bias_instability_m_s2),
                a.bias_correlation_time_s,
                on(terms.bias_random_walk, a.bias_random_walk_m_s3_sqrt_hz),
                stream("accel/bias"),
            ),
            gyro_dlpf: gyro_design.filter(|_| terms.dlpf).map(Dlpf::new),
            accel_dlpf: accel_design.filter(|_| terms.dlpf).map(Dlpf::new),
            gyro_design,
            accel_design,
            gyro_noise_rng: stream("gyro/noise"),
            accel_noise_rng: stream("accel/noise"),
            gyro_lsb_per_rad_s: gyro_lsb_per_dps / DEG,
            accel_lsb_per_m_s2: accel_lsb_per_g / STANDARD_GRAVITY_M_S2,
            steps: 0,
            next_tick: 1,
            started: false,
            settled: false,
            prev_time_s: 0.0,
            prev_gyro: Vector3::zeros(),
            prev_accel: Vector3::zeros(),
            gyro_out: Vector3::zeros(),
            accel_out: Vector3::zeros(),
            config: config.clone(),
        })
    }

    /// The configuration the device was built from.
    pub fn config(&self) -> &Mpu6050Config {
        &self.config
    }

    /// The per-unit errors drawn for this device (disabled terms are zero).
    pub fn unit_errors(&self) -> &Mpu6050UnitErrors {
        &self.unit
    }

    /// Mounting rotation `sensor_from_body`.
    pub fn sensor_from_body(&self) -> UnitQuaternion<f64> {
        self.sensor_from_body
    }

    /// Output sample rate \[Hz\].
    pub fn sample_rate_hz(&self) -> f64 {
        self.config.sample_rate_hz()
    }

    /// Physics rate the device was built for \[Hz\].
    pub fn physics_rate_hz(&self) -> f64 {
        self.physics_rate_hz
    }

    /// Current total gyro bias (turn-on + drift) in the sensor frame [rad/s] — ground truth, for recording.
    pub fn gyro_bias_sensor_rad_s(&self) -> Vector3<f64> {
        self.gyro_bias.total
    }

    /// Current total accelerometer bias (turn-on + drift) in the sensor frame [m/s²] — ground truth.
    pub fn accel_bias_sensor_m_s2(&self) -> Vector3<f64> {
        self.accel_bias.total
    }

    /// The gyro DLPF design for this `DLPF_CFG` (also when the `dlpf` term is off).
    pub fn gyro_dlpf_design(&self) -> Option<DlpfDesign> {
        self.gyro_design
    }

    /// The accelerometer DLPF design for this `DLPF_CFG` (also when the `dlpf` term is off).
    pub fn accel_dlpf_design(&self) -> Option<DlpfDesign> {
        self.accel_design
    }

    /// Gyro sensitivity at the selected range [LSB/(rad/s)]: one LSB is `1 / this` rad/s.
    pub fn gyro_lsb_per_rad_s(&self) -> f64 {
        self.gyro_lsb_per_rad_s
    }

    /// Accelerometer sensitivity at the selected range [LSB/(m/s²)]: one LSB is `1 / this` m/s².
    pub fn accel_lsb_per_m_s2(&self) -> f64 {
        self.accel_lsb_per_m_s2
    }

    /// Noise-free inputs of one physics step after the deterministic error path: `(gyro [rad/s], accel [m/s²])`
    /// in the sensor frame, bias excluded.
    #[inline]
    fn deterministic(&self, truth: &RigidState, gravity_m_s2: f64) -> (Vector3<f64>, Vector3<f64>) {
        let omega_body = truth.angular_velocity_body_rad_s;
        let mut force_body = truth.specific_force_body_m_s2(gravity_m_s2);
        if self.use_lever_arm {
            let r = self.lever_arm_body_m;
            force_body += truth.angular_acceleration_body_rad_s2.cross(&r) + omega_body.cross(&omega_body.cross(&r));
        }
        let (omega_sensor, force_sensor) = if self.rotate {
            (self.sensor_from_body * omega_body, self.sensor_from_body * force_body)
        } else {
            (omega_body, force_body)
        };
        let mut gyro = self.gyro_path.apply(omega_sensor);
        if self.g_sensitivity != 0.0 {
            gyro += force_sensor * self.g_sensitivity;
        }
        (gyro, self.accel_path.apply(force_sensor))
    }

    /// Advances the device over one physics step ending at `truth.time_s`; returns the sample taken in this
    /// step, if the output rate puts one there. `gravity_m_s2` is the simulated gravity (world `(0, 0, −g)`).
    ///
    /// Call once after every physics step, at the rate the device was built for. No allocation.
    pub fn step(&mut self, truth: &RigidState, gravity_m_s2: f64) -> Option<ImuSample> {
        let (gyro_now, accel_now) = self.deterministic(truth, gravity_m_s2);
        if !self.started {
            self.prev_gyro = gyro_now;
            self.prev_accel = accel_now;
            self.prev_time_s = truth.time_s - 1.0 / self.physics_rate_hz;
        }
        self.steps += 1;
        let k = self.steps as f64;
        let mut sample = None;
        loop {
            let n = self.next_tick;
            // Tick n's position in physics steps; exact for whole-number rates, so aligned ticks get w = 1.
            let position = n as f64 * self.physics_rate_hz / self.gyro_rate_hz;
            if position > k {
                break;
            }
            let w = position - (k - 1.0);
            let lerp = |prev: Vector3<f64>, now: Vector3<f64>| if w >= 1.0 { now } else { prev * (1.0 - w) + now * w };
            let accel_tick = n.is_multiple_of(self.accel_every);
            if n.is_multiple_of(self.bias_every) {
                self.gyro_bias.advance();
                self.accel_bias.advance();
            }
            let gyro_clean = lerp(self.prev_gyro, gyro_now) + self.gyro_bias.total;
            if !self.settled {
                // First tick ever: both filters start at the steady state of the current input.
                let accel_clean = lerp(self.prev_accel, accel_now) + self.accel_bias.total;
                if let Some(f) = self.gyro_dlpf.as_mut() {
                    f.settle_at(gyro_clean);
                }
                if let Some(f) = self.accel_dlpf.as_mut() {
                    f.settle_at(accel_clean);
                }
                self.accel_out = accel_clean;
                self.settled = true;
            }
            let gyro_in = if self.gyro_noise_sigma > 0.0 {
                gyro_clean + normal3(&mut self.gyro_noise_rng) * self.gyro_noise_sigma
            } else {
                gyro_clean
            };
            self.gyro_out = match self.gyro_dlpf.as_mut() {
                Some(f) => f.push(gyro_in),
                None => gyro_in,
            };
            if accel_tick {
                let mut accel_in = lerp(self.prev_accel, accel_now) + self.accel_bias.total;
                if self.accel_noise_sigma > 0.0 {
                    accel_in += normal3(&mut self.accel_noise_rng) * self.accel_noise_sigma;
                }
                self.accel_out = match self.accel_dlpf.as_mut() {
                    Some(f) => f.push(accel_in),
                    None => accel_in,
                };
            }
            if n.is_multiple_of(self.output_every) {
                let time_s = if w >= 1.0 { truth.time_s } else { self.prev_time_s * (1.0 - w) + truth.time_s * w };
                sample = Some(self.emit(time_s));
            }
            self.next_tick += 1;
        }
        self.started = true;
        self.prev_gyro = gyro_now;
        self.prev_accel = accel_now;
        self.prev_time_s = truth.time_s;
        sample
    }

    /// Quantises and saturates the current filter outputs into a sample.
    #[inline]
    fn emit(&self, time_s: f64) -> ImuSample {
        let t = &self.config.terms;
        let (gyro_counts, gyro) = quantise(self.gyro_out, self.gyro_lsb_per_rad_s, t.quantisation, t.saturation);
        let (accel_counts, accel) = quantise(self.accel_out, self.accel_lsb_per_m_s2, t.quantisation, t.saturation);
        ImuSample { time_s, gyro_sensor_rad_s: gyro, accel_sensor_m_s2: accel, gyro_counts, accel_counts }
    }
}

/// Records `duration_s` of an MPU-6050 on a vehicle sitting still and level on the ground
/// ([`RigidState::at_rest`] at the origin, acceleration zero), with physics at `physics_rate_hz` starting at
/// t = 0 (first state at `1 / physics_rate_hz`). For the `quadest imu` CLI (CSV of the samples).
///
/// # Errors
/// [`Mpu6050Config::validate`]'s, or `duration_s` / `gravity_m_s2` not finite and non-negative.
pub fn record_at_rest(
    config: &Mpu6050Config,
    duration_s: f64,
    physics_rate_hz: f64,
    run_seed: u64,
    gravity_m_s2: f64,
) -> Result<Vec<ImuSample>, SensorConfigError> {
    non_negative("duration_s", duration_s)?;
    non_negative("gravity_m_s2", gravity_m_s2)?;
    let mut imu = Mpu6050::new(config, physics_rate_hz, run_seed)?;
    // Finite, non-negative and validated above; a count of steps.
    let steps = (duration_s * physics_rate_hz).round() as u64;
    let mut samples = Vec::with_capacity((duration_s * imu.sample_rate_hz()).ceil() as usize + 1);
    for k in 1..=steps {
        let truth = RigidState::at_rest(k as f64 / physics_rate_hz, Vector3::zeros());
        if let Some(s) = imu.step(&truth, gravity_m_s2) {
            samples.push(s);
        }
    }
    Ok(samples)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validation_names_the_field() {
        let c = Mpu6050Config::default();
        assert!(c.validate(1000.0).is_ok());
        assert_eq!(c.clone().with_dlpf_cfg(7).validate(1000.0), Err(SensorConfigError::DlpfCfg { value: 7 }));
        assert!(matches!(
            c.clone().with_dlpf_cfg(0).validate(1000.0),
            Err(SensorConfigError::RateAbovePhysics { field: "smplrt_div", .. })
        ));
        assert!(c.clone().with_dlpf_cfg(0).with_smplrt_div(7).validate(1000.0).is_ok());
        assert!(matches!(
            c.clone().with_gyro_range_dps(300).validate(1000.0),
            Err(SensorConfigError::UnsupportedFullScale { field: "gyro.full_scale_dps", .. })
        ));
        assert!(matches!(
            c.clone().with_accel_range_g(3).validate(1000.0),
            Err(SensorConfigError::UnsupportedFullScale { field: "accel.full_scale_g", .. })
        ));
        let mut bad = c.clone();
        bad.gyro.noise_density_rad_s_sqrt_hz = -1.0;
        assert!(matches!(
            bad.validate(1000.0),
            Err(SensorConfigError::Negative { field: "gyro.noise_density_rad_s_sqrt_hz", .. })
        ));
        assert!(matches!(c.validate(0.0), Err(SensorConfigError::PhysicsRate { .. })));
        let msg = c.with_dlpf_cfg(9).validate(1000.0).unwrap_err().to_string();
        assert!(msg.contains("dlpf_cfg"), "{msg}");
    }

    #[test]
    fn quantiser_rounds_and_clamps() {
        let (c, v) = quantise(Vector3::new(1.26, -1e9, 1e9), 10.0, true, true);
        assert_eq!(c, [13, -32768, 32767]);
        assert!((v.x - 1.3).abs() < 1e-12 && (v.z - 3276.7).abs() < 1e-9);
        let (_, v) = quantise(Vector3::new(1.26, 0.0, 0.0), 10.0, false, false);
        assert_eq!(v.x, 1.26);
    }
}
