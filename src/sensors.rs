//! The sensor suite of one vehicle as the runner sees it: the latest measurement of each sensor.
//!
//! An MPU-6050 device model, motion capture and the onboard attitude filter (all from `quadest_sim`), each with its
//! own named random streams from the run seed. Like a flight controller at boot, the suite first runs a level
//! calibration with the vehicle at rest (`calibration_s`, on a copy of the same IMU unit, so the flight sees the
//! same per-unit errors): the mean gyro rate is taken as its bias and subtracted from every gyro sample the
//! controller and the estimators are fed, and the accelerometer offset (mean minus +g on z) is subtracted from every
//! accelerometer sample, for the estimators and the attitude filter alike.

use nalgebra::{UnitQuaternion, Vector3};
use quadest_sim::attitude_filter::{AttitudeFilter, AttitudeFilterConfig, level_calibration};
use quadest_sim::mocap::{Mocap, MocapConfig};
use quadest_sim::mpu6050::{Mpu6050, Mpu6050Config, SensorConfigError};
use quadest_sim::state::RigidState;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Starting point of the sensor settings.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum SensorPreset {
    /// MPU-6050 with the datasheet's typical figures and every effect on; mocap with 0.5 mm / 0.1° noise,
    /// 5 ms latency at 100 Hz, velocity by a filtered difference. Default.
    #[default]
    Datasheet,
    /// Every sensor returns truth (no noise, delay, quantisation or per-unit error).
    Ideal,
}

/// The `sensors:` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct SensorsSpec {
    /// Preset for whatever is not given below. Default `datasheet`.
    pub preset: SensorPreset,
    /// MPU-6050 settings (replace the preset's).
    pub imu: Option<Mpu6050Config>,
    /// Motion-capture settings (replace the preset's).
    pub mocap: Option<MocapConfig>,
    /// Attitude-filter settings. Default: the filter's defaults.
    pub attitude_filter: AttitudeFilterConfig,
    /// Duration of the level calibration at rest before the flight [s]; 0 disables it. Default 1.
    #[serde(default = "default_calibration_s")]
    pub calibration_s: f64,
    /// Factor on every white-noise level: gyro and accelerometer noise densities, mocap position, attitude and
    /// direct-velocity noise (for noise studies). Default 1.
    #[serde(default = "default_noise_scale")]
    pub noise_scale: f64,
}

fn default_noise_scale() -> f64 {
    1.0
}

fn default_calibration_s() -> f64 {
    1.0
}

impl Default for SensorsSpec {
    fn default() -> Self {
        Self {
            preset: SensorPreset::Datasheet,
            imu: None,
            mocap: None,
            attitude_filter: AttitudeFilterConfig::default(),
            calibration_s: default_calibration_s(),
            noise_scale: default_noise_scale(),
        }
    }
}

impl SensorsSpec {
    /// The IMU configuration given (or the preset's), before `noise_scale`.
    pub fn imu_base(&self) -> Mpu6050Config {
        self.imu.clone().unwrap_or_else(|| match self.preset {
            SensorPreset::Datasheet => Mpu6050Config::datasheet(),
            SensorPreset::Ideal => Mpu6050Config::ideal(),
        })
    }

    /// The mocap configuration given (or the preset's), before `noise_scale`.
    pub fn mocap_base(&self) -> MocapConfig {
        self.mocap.clone().unwrap_or_else(|| match self.preset {
            SensorPreset::Datasheet => MocapConfig::default(),
            SensorPreset::Ideal => MocapConfig::ideal(),
        })
    }

    /// The IMU configuration in force (noise densities scaled by `noise_scale`).
    pub fn imu_config(&self) -> Mpu6050Config {
        let mut c = self.imu_base();
        c.gyro.noise_density_rad_s_sqrt_hz *= self.noise_scale;
        c.accel.noise_density_m_s2_sqrt_hz *= self.noise_scale;
        c
    }

    /// The mocap configuration in force (noise scaled by `noise_scale`).
    pub fn mocap_config(&self) -> MocapConfig {
        let mut c = self.mocap_base();
        c.position_noise_m *= self.noise_scale;
        c.attitude_noise_rad *= self.noise_scale;
        if let quadest_sim::mocap::MocapVelocityConfig::Direct { noise_m_s } = &mut c.velocity {
            *noise_m_s *= self.noise_scale;
        }
        c
    }

    /// Checks every sensor against the physics rate; errors are `(field, reason)`.
    pub fn validate(&self, physics_rate_hz: f64, gravity_m_s2: f64) -> Result<(), (String, String)> {
        self.imu_config().validate(physics_rate_hz).map_err(|e| ("imu".to_owned(), e.to_string()))?;
        self.mocap_config().validate(physics_rate_hz).map_err(|e| ("mocap".to_owned(), e.to_string()))?;
        self.attitude_filter.validate().map_err(|e| ("attitude_filter".to_owned(), e.to_string()))?;
        if !(self.noise_scale.is_finite() && self.noise_scale >= 0.0) {
            return Err(("noise_scale".into(), format!("must be ≥ 0, got {}", self.noise_scale)));
        }
        if !(self.calibration_s.is_finite() && self.calibration_s >= 0.0) {
            return Err(("calibration_s".into(), format!("must be ≥ 0, got {}", self.calibration_s)));
        }
        if gravity_m_s2 <= 0.0 {
            return Err(("attitude_filter".into(), "needs gravity_m_s2 > 0".into()));
        }
        Ok(())
    }
}

/// Latest measurements available to the flight controller and the estimators.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurements {
    /// Gyro body rates, calibrated bias removed [rad/s].
    pub gyro_body_rad_s: Vector3<f64>,
    /// Accelerometer specific force [m/s²], body frame.
    pub accel_body_m_s2: Vector3<f64>,
    /// Mocap position [m], world frame.
    pub position_world_m: Vector3<f64>,
    /// Mocap velocity [m/s], world frame.
    pub velocity_world_m_s: Vector3<f64>,
    /// Mocap attitude.
    pub mocap_world_from_body: UnitQuaternion<f64>,
    /// Onboard attitude-filter attitude.
    pub filter_world_from_body: UnitQuaternion<f64>,
    /// True once the gyro, the mocap pose and the mocap velocity have each delivered a sample.
    pub complete: bool,
}

/// One vehicle's sensors.
#[derive(Debug, Clone)]
pub struct SensorSuite {
    gravity_m_s2: f64,
    imu: Mpu6050,
    mocap: Mocap,
    filter: AttitudeFilter,
    sensor_from_body: UnitQuaternion<f64>,
    gyro_bias_body_rad_s: Vector3<f64>,
    accel_offset_sensor_m_s2: Vector3<f64>,
    latest: Measurements,
    have: [bool; 3],
    /// True when an IMU sample arrived in the last step.
    pub imu_sampled: bool,
}

impl SensorSuite {
    /// Builds the suite for a run with seed `run_seed`, primed with the initial true state.
    pub fn new(
        spec: &SensorsSpec,
        physics_rate_hz: f64,
        gravity_m_s2: f64,
        run_seed: u64,
        initial: &RigidState,
    ) -> Result<Self, SensorConfigError> {
        let imu_config = spec.imu_config();
        let imu = Mpu6050::new(&imu_config, physics_rate_hz, run_seed)?;
        let sensor_from_body = imu.sensor_from_body();
        let mut filter_config = spec.attitude_filter.clone();
        let mut gyro_bias_body_rad_s = Vector3::zeros();
        let mut accel_offset_sensor_m_s2 = Vector3::zeros();
        let steps = (spec.calibration_s * physics_rate_hz).round() as u64;
        if steps > 0 {
            // The same unit (a clone), sitting level at rest before the flight.
            let mut bench = imu.clone();
            let mut samples = Vec::with_capacity(steps as usize);
            for k in 1..=steps {
                let at_rest = RigidState::at_rest(k as f64 / physics_rate_hz - spec.calibration_s, Vector3::zeros());
                if let Some(s) = bench.step(&at_rest, gravity_m_s2) {
                    samples.push(s);
                }
            }
            if let Some(calibration) = level_calibration(&samples, &sensor_from_body, gravity_m_s2) {
                gyro_bias_body_rad_s = calibration.gyro_bias_body_rad_s;
                accel_offset_sensor_m_s2 = calibration.accel_offset_sensor_m_s2;
                filter_config = filter_config.with_calibration(&calibration);
            }
        }
        let mut filter = AttitudeFilter::new(&filter_config, sensor_from_body, gravity_m_s2)?;
        filter.reset(initial.world_from_body, initial.time_s);
        let mocap = Mocap::new(&spec.mocap_config(), physics_rate_hz, run_seed)?;
        Ok(Self {
            gravity_m_s2,
            imu,
            mocap,
            filter,
            sensor_from_body,
            gyro_bias_body_rad_s,
            accel_offset_sensor_m_s2,
            latest: Measurements {
                gyro_body_rad_s: Vector3::zeros(),
                accel_body_m_s2: Vector3::new(0.0, 0.0, gravity_m_s2),
                position_world_m: initial.position_world_m,
                velocity_world_m_s: initial.velocity_world_m_s,
                mocap_world_from_body: initial.world_from_body,
                filter_world_from_body: initial.world_from_body,
                complete: false,
            },
            have: [false; 3],
            imu_sampled: false,
        })
    }

    /// Gravity the suite was built for [m/s²].
    pub fn gravity_m_s2(&self) -> f64 {
        self.gravity_m_s2
    }

    /// Gyro bias found by the level calibration [rad/s], body frame.
    pub fn calibrated_gyro_bias_body_rad_s(&self) -> Vector3<f64> {
        self.gyro_bias_body_rad_s
    }

    /// Advances every sensor with the true state after a physics step.
    pub fn step(&mut self, truth: &RigidState) {
        self.imu_sampled = false;
        if let Some(sample) = self.imu.step(truth, self.gravity_m_s2) {
            self.latest.gyro_body_rad_s = sample.gyro_body_rad_s(&self.sensor_from_body) - self.gyro_bias_body_rad_s;
            self.latest.accel_body_m_s2 = self
                .sensor_from_body
                .inverse_transform_vector(&(sample.accel_sensor_m_s2 - self.accel_offset_sensor_m_s2));
            self.latest.filter_world_from_body = self.filter.update(&sample).world_from_body;
            self.have[0] = true;
            self.imu_sampled = true;
        }
        if let Some(frame) = self.mocap.step(truth) {
            self.latest.position_world_m = frame.position_world_m;
            self.latest.mocap_world_from_body = frame.world_from_body;
            let (_, _, yaw) = frame.world_from_body.euler_angles();
            self.filter.correct_heading(yaw, frame.arrival_time_s);
            self.have[1] = true;
            if let Some(v) = frame.velocity_world_m_s {
                self.latest.velocity_world_m_s = v;
                self.have[2] = true;
            }
        }
        self.latest.complete = self.have.iter().all(|&h| h);
    }

    /// Latest measurements.
    pub fn latest(&self) -> &Measurements {
        &self.latest
    }
}
