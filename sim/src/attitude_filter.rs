//! Onboard attitude filter: Mahony's nonlinear complementary filter on SO(3) with gyro-bias estimation, fed
//! only MPU-6050 samples (and, optionally, an external heading such as the mocap yaw).
//!
//! Per IMU sample (body frame via the nominal mounting; accelerometer offset from a level calibration removed):
//!
//! ```text
//! v̂  = R̂ᵀ e₃                        predicted "up" in the body frame (an accelerometer at rest reads +g e₃)
//! e  = (a/|a|) × v̂                   tilt error, used only when | |a| − g | < gate · g
//! b̂ ← b̂ − k_I e Δt                  gyro-bias estimate (clamped to ± max_bias_rad_s)
//! ω  = ω_gyro − b̂ + k_P e
//! R̂ ← R̂ exp(ω Δt)                   exact quaternion exponential
//! ```
//!
//! The tilt loop per axis is `ë + k_P ė + k_I e = 0`: with the defaults (k_P = 1 /s, k_I = 0.25 /s²) it is
//! critically damped at 0.5 rad/s and settles a turn-on bias in ≈ 10 s. Gravity does not observe yaw: without a
//! heading input the yaw and the bias about the vertical drift (tilt, which is what `R e₃` in the estimators needs,
//! is unaffected). [`AttitudeFilter::correct_heading`] fuses an external yaw (e.g. from mocap) the same way about
//! the world vertical. An accelerometer offset `δ` tilts the estimate by ≈ `|δ|/g` (50 mg → 2.9°): run a level
//! calibration ([`level_calibration`]) first, as flight controllers do.

use nalgebra::{UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::mpu6050::{ImuSample, SensorConfigError};

/// Attitude-filter configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct AttitudeFilterConfig {
    /// Proportional gain `k_P` on the accelerometer tilt error [(rad/s)/rad]. Default 1.0.
    pub proportional_gain_rad_s: f64,
    /// Integral gain `k_I` driving the gyro-bias estimate [(rad/s²)/rad]. Default 0.25.
    pub integral_gain_rad_s2: f64,
    /// Use the accelerometer only when its norm is within `gate · g` of `g` (fraction). Default 0.2.
    pub accel_gate_fraction: f64,
    /// Proportional gain on an external heading error [(rad/s)/rad]. Default 0.5.
    pub heading_gain_rad_s: f64,
    /// Integral gain on an external heading error (bias about the vertical) [(rad/s²)/rad]. Default 0.05.
    pub heading_integral_gain_rad_s2: f64,
    /// Clamp of each gyro-bias component [rad/s]. Default 0.5 (≈ 29 °/s, beyond the ±20 °/s tolerance).
    pub max_bias_rad_s: f64,
    /// Initial gyro-bias estimate, body frame [rad/s]. Default `[0, 0, 0]`.
    pub initial_gyro_bias_body_rad_s: [f64; 3],
    /// Accelerometer offset subtracted before use, sensor frame [m/s²] (from a level calibration).
    /// Default `[0, 0, 0]`.
    pub accel_offset_sensor_m_s2: [f64; 3],
    /// Longest interval integrated in one update \[s\] (gaps are clamped). Default 0.05.
    pub max_dt_s: f64,
}

impl Default for AttitudeFilterConfig {
    fn default() -> Self {
        Self {
            proportional_gain_rad_s: 1.0,
            integral_gain_rad_s2: 0.25,
            accel_gate_fraction: 0.2,
            heading_gain_rad_s: 0.5,
            heading_integral_gain_rad_s2: 0.05,
            max_bias_rad_s: 0.5,
            initial_gyro_bias_body_rad_s: [0.0; 3],
            accel_offset_sensor_m_s2: [0.0; 3],
            max_dt_s: 0.05,
        }
    }
}

impl AttitudeFilterConfig {
    /// Checks every field.
    ///
    /// # Errors
    /// The first field that is negative, non-finite or (for `max_dt_s`, `max_bias_rad_s`) not positive.
    pub fn validate(&self) -> Result<(), SensorConfigError> {
        let non_negative = |field: &'static str, value: f64| {
            if value.is_finite() && value >= 0.0 { Ok(()) } else { Err(SensorConfigError::Negative { field, value }) }
        };
        let positive = |field: &'static str, value: f64| {
            if value.is_finite() && value > 0.0 { Ok(()) } else { Err(SensorConfigError::NotPositive { field, value }) }
        };
        non_negative("proportional_gain_rad_s", self.proportional_gain_rad_s)?;
        non_negative("integral_gain_rad_s2", self.integral_gain_rad_s2)?;
        non_negative("accel_gate_fraction", self.accel_gate_fraction)?;
        non_negative("heading_gain_rad_s", self.heading_gain_rad_s)?;
        non_negative("heading_integral_gain_rad_s2", self.heading_integral_gain_rad_s2)?;
        positive("max_bias_rad_s", self.max_bias_rad_s)?;
        positive("max_dt_s", self.max_dt_s)?;
        for v in self.initial_gyro_bias_body_rad_s {
            if !v.is_finite() {
                return Err(SensorConfigError::NotPositive { field: "initial_gyro_bias_body_rad_s", value: v });
            }
        }
        for v in self.accel_offset_sensor_m_s2 {
            if !v.is_finite() {
                return Err(SensorConfigError::NotPositive { field: "accel_offset_sensor_m_s2", value: v });
            }
        }
        Ok(())
    }

    /// This configuration with the initial bias and accelerometer offset of a level calibration.
    pub fn with_calibration(mut self, calibration: &LevelCalibration) -> Self {
        self.initial_gyro_bias_body_rad_s = calibration.gyro_bias_body_rad_s.into();
        self.accel_offset_sensor_m_s2 = calibration.accel_offset_sensor_m_s2.into();
        self
    }
}

/// Result of a level calibration at rest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LevelCalibration {
    /// Mean gyro reading at rest, body frame [rad/s].
    pub gyro_bias_body_rad_s: Vector3<f64>,
    /// Mean accelerometer reading minus the level reading `R_sb (0, 0, g)`, sensor frame [m/s²].
    pub accel_offset_sensor_m_s2: Vector3<f64>,
}

/// Level calibration from samples of a vehicle at rest and level (what a flight controller does before flight):
/// gyro bias = mean rate; accelerometer offset = mean reading − `sensor_from_body · (0, 0, g)`.
/// `None` when `samples` is empty.
pub fn level_calibration(
    samples: &[ImuSample],
    sensor_from_body: &UnitQuaternion<f64>,
    gravity_m_s2: f64,
) -> Option<LevelCalibration> {
    if samples.is_empty() {
        return None;
    }
    let n = samples.len() as f64;
    let gyro = samples.iter().fold(Vector3::zeros(), |acc, s| acc + s.gyro_body_rad_s(sensor_from_body)) / n;
    let accel = samples.iter().fold(Vector3::zeros(), |acc, s| acc + s.accel_sensor_m_s2) / n;
    Some(LevelCalibration {
        gyro_bias_body_rad_s: gyro,
        accel_offset_sensor_m_s2: accel - sensor_from_body * Vector3::new(0.0, 0.0, gravity_m_s2),
    })
}

/// The filter's output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeEstimate {
    /// Time of the last sample used \[s\].
    pub time_s: f64,
    /// Estimated attitude `world_from_body`.
    pub world_from_body: UnitQuaternion<f64>,
    /// Estimated gyro bias, body frame [rad/s].
    pub gyro_bias_body_rad_s: Vector3<f64>,
    /// Bias-corrected body rates of the last sample [rad/s].
    pub angular_velocity_body_rad_s: Vector3<f64>,
}

impl AttitudeEstimate {
    /// Angle between the estimated and the true body z axes \[rad\] (tilt error, insensitive to yaw).
    pub fn tilt_error_rad(&self, true_world_from_body: &UnitQuaternion<f64>) -> f64 {
        let z_est = self.world_from_body * Vector3::z();
        let z_true = true_world_from_body * Vector3::z();
        z_est.cross(&z_true).norm().atan2(z_est.dot(&z_true))
    }
}

/// Mahony attitude filter with gyro-bias estimation.
#[derive(Debug, Clone)]
pub struct AttitudeFilter {
    config: AttitudeFilterConfig,
    sensor_from_body: UnitQuaternion<f64>,
    gravity_m_s2: f64,
    accel_offset_sensor: Vector3<f64>,
    world_from_body: UnitQuaternion<f64>,
    bias: Vector3<f64>,
    rates: Vector3<f64>,
    last_time_s: Option<f64>,
    last_heading_time_s: Option<f64>,
}

impl AttitudeFilter {
    /// A filter for an IMU mounted as `sensor_from_body` under gravity `gravity_m_s2`. It initialises its tilt from
    /// the first sample's accelerometer (yaw 0) unless [`Self::reset`] sets an attitude first.
    ///
    /// # Errors
    /// [`AttitudeFilterConfig::validate`]'s, or `gravity_m_s2` not positive.
    pub fn new(
        config: &AttitudeFilterConfig,
        sensor_from_body: UnitQuaternion<f64>,
        gravity_m_s2: f64,
    ) -> Result<Self, SensorConfigError> {
        config.validate()?;
        if !(gravity_m_s2.is_finite() && gravity_m_s2 > 0.0) {
            return Err(SensorConfigError::NotPositive { field: "gravity_m_s2", value: gravity_m_s2 });
        }
        Ok(Self {
            sensor_from_body,
            gravity_m_s2,
            accel_offset_sensor: config.accel_offset_sensor_m_s2.into(),
            world_from_body: UnitQuaternion::identity(),
            bias: config.initial_gyro_bias_body_rad_s.into(),
            rates: Vector3::zeros(),
            last_time_s: None,
            last_heading_time_s: None,
            config: config.clone(),
        })
    }

    /// Sets the attitude (e.g. from mocap at start) and the time it refers to; the next sample is integrated from
    /// there instead of initialising from the accelerometer.
    pub fn reset(&mut self, world_from_body: UnitQuaternion<f64>, time_s: f64) {
        self.world_from_body = world_from_body;
        self.last_time_s = Some(time_s);
    }

    /// The current estimate.
    pub fn estimate(&self) -> AttitudeEstimate {
        AttitudeEstimate {
            time_s: self.last_time_s.unwrap_or(0.0),
            world_from_body: self.world_from_body,
            gyro_bias_body_rad_s: self.bias,
            angular_velocity_body_rad_s: self.rates,
        }
    }

    /// Feeds one IMU sample and returns the updated estimate. No allocation.
    pub fn update(&mut self, sample: &ImuSample) -> AttitudeEstimate {
        let omega = sample.gyro_body_rad_s(&self.sensor_from_body);
        let accel =
            self.sensor_from_body.inverse_transform_vector(&(sample.accel_sensor_m_s2 - self.accel_offset_sensor));
        let Some(last) = self.last_time_s else {
            // Tilt from gravity: roll = atan2(a_y, a_z), pitch = atan2(−a_x, √(a_y² + a_z²)), yaw 0.
            let roll = accel.y.atan2(accel.z);
            let pitch = (-accel.x).atan2(accel.y.hypot(accel.z));
            self.world_from_body = UnitQuaternion::from_euler_angles(roll, pitch, 0.0);
            self.rates = omega - self.bias;
            self.last_time_s = Some(sample.time_s);
            return self.estimate();
        };
        let dt = (sample.time_s - last).clamp(0.0, self.config.max_dt_s);
        let norm = accel.norm();
        let mut error = Vector3::zeros();
        if norm > 0.0 && (norm - self.gravity_m_s2).abs() < self.config.accel_gate_fraction * self.gravity_m_s2 {
            let up_body = self.world_from_body.inverse_transform_vector(&Vector3::z());
            error = (accel / norm).cross(&up_body);
        }
        self.bias -= error * (self.config.integral_gain_rad_s2 * dt);
        self.clamp_bias();
        self.rates = omega - self.bias;
        let corrected = self.rates + error * self.config.proportional_gain_rad_s;
        self.world_from_body *= UnitQuaternion::from_scaled_axis(corrected * dt);
        self.world_from_body.renormalize_fast();
        self.last_time_s = Some(sample.time_s);
        self.estimate()
    }

    /// Fuses an external heading (yaw about the world vertical, ZYX convention) measured at `time_s`
    /// (e.g. mocap): rotates the estimate about world z by `k_h e Δt` and drives the bias about the vertical by
    /// `k_hI e Δt`, with `e` the wrapped yaw error and `Δt` the time since the previous heading (clamped to
    /// `max_dt_s`; the first heading is applied in full).
    pub fn correct_heading(&mut self, yaw_rad: f64, time_s: f64) {
        let (_, _, yaw_est) = self.world_from_body.euler_angles();
        let d = yaw_rad - yaw_est;
        let error = d.sin().atan2(d.cos());
        let Some(last) = self.last_heading_time_s else {
            self.world_from_body = UnitQuaternion::from_scaled_axis(Vector3::z() * error) * self.world_from_body;
            self.last_heading_time_s = Some(time_s);
            return;
        };
        let dt = (time_s - last).clamp(0.0, self.config.max_dt_s);
        let angle = (self.config.heading_gain_rad_s * dt).min(1.0) * error;
        self.world_from_body = UnitQuaternion::from_scaled_axis(Vector3::z() * angle) * self.world_from_body;
        let vertical_body = self.world_from_body.inverse_transform_vector(&Vector3::z());
        self.bias -= vertical_body * (self.config.heading_integral_gain_rad_s2 * error * dt);
        self.clamp_bias();
        self.last_heading_time_s = Some(time_s);
    }

    fn clamp_bias(&mut self) {
        let m = self.config.max_bias_rad_s;
        self.bias = self.bias.map(|b| b.clamp(-m, m));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(t: f64, gyro: Vector3<f64>, accel: Vector3<f64>) -> ImuSample {
        ImuSample {
            time_s: t,
            gyro_sensor_rad_s: gyro,
            accel_sensor_m_s2: accel,
            gyro_counts: [0; 3],
            accel_counts: [0; 3],
        }
    }

    #[test]
    fn initialises_tilt_from_gravity_and_learns_a_bias() {
        let cfg = AttitudeFilterConfig::default();
        let mut f = AttitudeFilter::new(&cfg, UnitQuaternion::identity(), 9.81).unwrap();
        let truth = UnitQuaternion::from_euler_angles(0.1, -0.05, 0.0);
        let accel = truth.inverse_transform_vector(&Vector3::new(0.0, 0.0, 9.81));
        let bias = Vector3::new(0.02, -0.01, 0.0);
        let mut est = f.update(&sample(0.0, bias, accel));
        assert!(est.tilt_error_rad(&truth) < 1e-9);
        for k in 1..60_000 {
            est = f.update(&sample(k as f64 * 1e-3, bias, accel));
        }
        assert!(est.tilt_error_rad(&truth) < 1e-4, "{}", est.tilt_error_rad(&truth));
        assert!((est.gyro_bias_body_rad_s.xy() - bias.xy()).norm() < 1e-4, "{:?}", est.gyro_bias_body_rad_s);
    }

    #[test]
    fn heading_corrections_remove_yaw_drift() {
        let mut f = AttitudeFilter::new(&AttitudeFilterConfig::default(), UnitQuaternion::identity(), 9.81).unwrap();
        let accel = Vector3::new(0.0, 0.0, 9.81);
        let bias = Vector3::new(0.0, 0.0, 0.01);
        for k in 0..120_000 {
            let t = k as f64 * 1e-3;
            f.update(&sample(t, bias, accel));
            if k % 10 == 0 {
                f.correct_heading(0.3, t);
            }
        }
        let (_, _, yaw) = f.estimate().world_from_body.euler_angles();
        assert!((yaw - 0.3).abs() < 1e-3, "{yaw}");
        assert!((f.estimate().gyro_bias_body_rad_s.z - 0.01).abs() < 1e-3);
    }
}
