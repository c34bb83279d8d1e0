//! Motion-capture system: position and attitude of the body at a fixed rate, with noise, latency and dropouts,
//! and a velocity from a documented differentiator (or reported directly).
//!
//! Timing. The system is built for a fixed physics rate and stepped once after every physics step. Frame `m`
//! is captured at the first physics step at or after `m / rate_hz` (counted from the first step; rates that
//! divide the physics rate give exact instants, others a jitter below one physics step), from the true state of
//! that step. It arrives `ceil(latency_s · physics_rate_hz)` physics steps later (exact when the latency is a
//! whole number of steps). A dropped frame never arrives and does not enter the differentiator.
//!
//! Noise. Position: independent Gaussian per world axis, σ = `position_noise_m`. Attitude: a small rotation
//! `δθ ~ N(0, σ² I)` in the body frame, `world_from_body_measured = world_from_body · exp(δθ)`,
//! σ = `attitude_noise_rad` per axis. Random streams (per run seed): `{prefix}/position/noise`,
//! `{prefix}/attitude/noise`, `{prefix}/velocity/noise`, `{prefix}/dropout` with `prefix` = `mocap`.
//!
//! Velocity (see [`MocapVelocityConfig`]; Δt is the frame period, σ_p the position noise):
//! * `filtered_difference` (default, cutoff 10 Hz): backward difference `(p_k − p_{k−1}) / Δt_k` over received
//!   frames, then `y += α (v − y)` with `α = 1 − exp(−2π f_c Δt)`. DC delay `Δt/2 + Δt (1 − α)/α`
//!   (16.4 ms at 100 Hz, 10 Hz cutoff); white-noise gain `σ_v = σ_p (α/Δt) √(2/(2 − α))` (26.6 mm/s for 0.5 mm).
//! * `linear_fit`: least-squares slope over the last `N` received frames. Delay `(N − 1) Δt / 2`; noise
//!   `σ_v = (σ_p/Δt) √(12 / (N (N² − 1)))`.
//! * `direct`: the system reports velocity itself (truth at capture plus Gaussian noise `noise_m_s`); no delay
//!   beyond the latency.
//! * `none`: no velocity.

use std::collections::VecDeque;

use nalgebra::{UnitQuaternion, Vector3};
use rand::RngExt;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::mpu6050::SensorConfigError;
use crate::rng::{self, StreamRng};
use crate::state::RigidState;

/// Default cutoff of the `filtered_difference` velocity \[Hz\].
fn default_cutoff_hz() -> f64 {
    10.0
}

/// Default window of the `linear_fit` velocity \[frames\].
fn default_window_samples() -> u32 {
    5
}

/// Largest `linear_fit` window \[frames\].
pub const MAX_FIT_WINDOW_SAMPLES: u32 = 256;

/// How the motion-capture velocity is obtained (tagged by `kind`). Default `filtered_difference` at 10 Hz.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum MocapVelocityConfig {
    /// Backward difference of received positions smoothed by a first-order low-pass.
    FilteredDifference {
        /// −3 dB cutoff of the smoothing filter \[Hz\]. Default 10.
        #[serde(default = "default_cutoff_hz")]
        cutoff_hz: f64,
    },
    /// Least-squares slope over the last `window_samples` received positions.
    LinearFit {
        /// Window length \[frames\], 2–256. Default 5.
        #[serde(default = "default_window_samples")]
        window_samples: u32,
    },
    /// Velocity reported by the system: truth at capture plus white Gaussian noise.
    Direct {
        /// Noise standard deviation per axis [m/s]. Default 0.
        #[serde(default)]
        noise_m_s: f64,
    },
    /// No velocity.
    None,
}

impl Default for MocapVelocityConfig {
    fn default() -> Self {
        Self::FilteredDifference { cutoff_hz: default_cutoff_hz() }
    }
}

/// Motion-capture configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct MocapConfig {
    /// Frame rate \[Hz\] (at most the physics rate). Default 100.
    pub rate_hz: f64,
    /// Delay from capture to arrival \[s\]. Default 0.005.
    pub latency_s: f64,
    /// Position noise, standard deviation per world axis \[m\]. Default 0.0005 (0.5 mm).
    pub position_noise_m: f64,
    /// Attitude noise, standard deviation per body axis of a small rotation \[rad\]. Default 0.001745 (0.1°).
    pub attitude_noise_rad: f64,
    /// Probability that a frame is lost [0, 1). Default 0.
    pub dropout_probability: f64,
    /// Velocity source. Default `filtered_difference` with a 10 Hz cutoff.
    pub velocity: MocapVelocityConfig,
}

impl Default for MocapConfig {
    fn default() -> Self {
        Self {
            rate_hz: 100.0,
            latency_s: 0.005,
            position_noise_m: 0.0005,
            attitude_noise_rad: 0.1 * std::f64::consts::PI / 180.0,
            dropout_probability: 0.0,
            velocity: MocapVelocityConfig::default(),
        }
    }
}

impl MocapConfig {
    /// Truth at the frame rate: no noise, no latency, no dropouts, velocity reported directly without noise.
    pub fn ideal() -> Self {
        Self {
            latency_s: 0.0,
            position_noise_m: 0.0,
            attitude_noise_rad: 0.0,
            dropout_probability: 0.0,
            velocity: MocapVelocityConfig::Direct { noise_m_s: 0.0 },
            ..Self::default()
        }
    }

    /// Checks the configuration for a simulator stepping physics at `physics_rate_hz`.
    ///
    /// # Errors
    /// The first offending field (rate not positive or above the physics rate, negative noise or latency,
    /// dropout probability outside [0, 1), cutoff outside (0, rate/2], window outside 2–256).
    pub fn validate(&self, physics_rate_hz: f64) -> Result<(), SensorConfigError> {
        crate::mpu6050::validate_physics_rate(physics_rate_hz)?;
        if !(self.rate_hz.is_finite() && self.rate_hz > 0.0) {
            return Err(SensorConfigError::NotPositive { field: "rate_hz", value: self.rate_hz });
        }
        if self.rate_hz > physics_rate_hz * (1.0 + 1e-12) {
            return Err(SensorConfigError::RateAbovePhysics {
                field: "rate_hz",
                rate_hz: self.rate_hz,
                physics_rate_hz,
            });
        }
        let check_non_negative = |field: &'static str, value: f64| {
            if value.is_finite() && value >= 0.0 { Ok(()) } else { Err(SensorConfigError::Negative { field, value }) }
        };
        check_non_negative("latency_s", self.latency_s)?;
        check_non_negative("position_noise_m", self.position_noise_m)?;
        check_non_negative("attitude_noise_rad", self.attitude_noise_rad)?;
        if !(self.dropout_probability.is_finite() && (0.0..1.0).contains(&self.dropout_probability)) {
            return Err(SensorConfigError::OutOfRange {
                field: "dropout_probability",
                value: self.dropout_probability,
                min: 0.0,
                max: 1.0,
            });
        }
        match self.velocity {
            MocapVelocityConfig::FilteredDifference { cutoff_hz } => {
                if !(cutoff_hz.is_finite() && cutoff_hz > 0.0 && cutoff_hz <= 0.5 * self.rate_hz) {
                    return Err(SensorConfigError::OutOfRange {
                        field: "velocity.cutoff_hz",
                        value: cutoff_hz,
                        min: 0.0,
                        max: 0.5 * self.rate_hz,
                    });
                }
            }
            MocapVelocityConfig::LinearFit { window_samples } => {
                if !(2..=MAX_FIT_WINDOW_SAMPLES).contains(&window_samples) {
                    return Err(SensorConfigError::OutOfRange {
                        field: "velocity.window_samples",
                        value: f64::from(window_samples),
                        min: 2.0,
                        max: f64::from(MAX_FIT_WINDOW_SAMPLES),
                    });
                }
            }
            MocapVelocityConfig::Direct { noise_m_s } => check_non_negative("velocity.noise_m_s", noise_m_s)?,
            MocapVelocityConfig::None => {}
        }
        Ok(())
    }

    /// Nominal low-frequency delay of the velocity estimate behind the capture instant \[s\] (excluding latency).
    pub fn velocity_delay_s(&self) -> f64 {
        let dt = 1.0 / self.rate_hz;
        match self.velocity {
            MocapVelocityConfig::FilteredDifference { cutoff_hz } => {
                let alpha = 1.0 - (-std::f64::consts::TAU * cutoff_hz * dt).exp();
                0.5 * dt + dt * (1.0 - alpha) / alpha
            }
            MocapVelocityConfig::LinearFit { window_samples } => 0.5 * f64::from(window_samples - 1) * dt,
            MocapVelocityConfig::Direct { .. } | MocapVelocityConfig::None => 0.0,
        }
    }

    /// Standard deviation per axis of the velocity estimate due to position noise (or the direct noise) [m/s],
    /// without dropouts.
    pub fn velocity_noise_m_s(&self) -> f64 {
        let dt = 1.0 / self.rate_hz;
        let sp = self.position_noise_m;
        match self.velocity {
            MocapVelocityConfig::FilteredDifference { cutoff_hz } => {
                let alpha = 1.0 - (-std::f64::consts::TAU * cutoff_hz * dt).exp();
                sp * alpha / dt * (2.0 / (2.0 - alpha)).sqrt()
            }
            MocapVelocityConfig::LinearFit { window_samples } => {
                let n = f64::from(window_samples);
                sp / dt * (12.0 / (n * (n * n - 1.0))).sqrt()
            }
            MocapVelocityConfig::Direct { noise_m_s } => noise_m_s,
            MocapVelocityConfig::None => 0.0,
        }
    }
}

/// One motion-capture frame as it arrives at the estimator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MocapSample {
    /// Capture instant (true-state time the frame shows) \[s\].
    pub measured_time_s: f64,
    /// Instant the frame became available (physics time of the step that delivered it) \[s\].
    pub arrival_time_s: f64,
    /// Measured position of the body origin, world frame \[m\].
    pub position_world_m: Vector3<f64>,
    /// Measured attitude `world_from_body`.
    pub world_from_body: UnitQuaternion<f64>,
    /// Velocity estimate, world frame [m/s] (`None` until the differentiator has enough frames, or with
    /// velocity `none`). Refers to `measured_time_s` minus [`MocapConfig::velocity_delay_s`].
    pub velocity_world_m_s: Option<Vector3<f64>>,
}

/// Differentiator state.
#[derive(Debug, Clone)]
enum Differentiator {
    Filtered { cutoff_hz: f64, last: Option<(f64, Vector3<f64>)>, output: Option<Vector3<f64>> },
    Fit { window: usize, frames: VecDeque<(f64, Vector3<f64>)> },
    Direct { noise_m_s: f64 },
    None,
}

/// A simulated motion-capture system, stepped after every physics step with the true state.
#[derive(Debug, Clone)]
pub struct Mocap {
    config: MocapConfig,
    physics_rate_hz: f64,
    steps_per_frame: f64,
    latency_steps: u64,
    step: u64,
    frame: u64,
    in_flight: VecDeque<(u64, MocapSample)>,
    differentiator: Differentiator,
    position_rng: StreamRng,
    attitude_rng: StreamRng,
    velocity_rng: StreamRng,
    dropout_rng: StreamRng,
    frames_captured: u64,
    frames_dropped: u64,
}

impl Mocap {
    /// A system for physics at `physics_rate_hz`, with random streams `mocap/...` of `run_seed`.
    ///
    /// # Errors
    /// [`MocapConfig::validate`]'s.
    pub fn new(config: &MocapConfig, physics_rate_hz: f64, run_seed: u64) -> Result<Self, SensorConfigError> {
        Self::with_stream_prefix(config, physics_rate_hz, run_seed, "mocap")
    }

    /// As [`Self::new`], with streams named `{prefix}/position/noise`, ….
    ///
    /// # Errors
    /// [`MocapConfig::validate`]'s.
    pub fn with_stream_prefix(
        config: &MocapConfig,
        physics_rate_hz: f64,
        run_seed: u64,
        prefix: &str,
    ) -> Result<Self, SensorConfigError> {
        config.validate(physics_rate_hz)?;
        let stream = |name: &str| rng::stream(run_seed, &format!("{prefix}/{name}"));
        // Validated finite and non-negative: a whole number of physics steps.
        let latency_steps = (config.latency_s * physics_rate_hz - 1e-9).ceil().max(0.0) as u64;
        let capacity = (latency_steps as f64 * config.rate_hz / physics_rate_hz).ceil() as usize + 2;
        let differentiator = match config.velocity {
            MocapVelocityConfig::FilteredDifference { cutoff_hz } => {
                Differentiator::Filtered { cutoff_hz, last: None, output: None }
            }
            MocapVelocityConfig::LinearFit { window_samples } => {
                let window = window_samples as usize;
                Differentiator::Fit { window, frames: VecDeque::with_capacity(window + 1) }
            }
            MocapVelocityConfig::Direct { noise_m_s } => Differentiator::Direct { noise_m_s },
            MocapVelocityConfig::None => Differentiator::None,
        };
        Ok(Self {
            physics_rate_hz,
            steps_per_frame: physics_rate_hz / config.rate_hz,
            latency_steps,
            step: 0,
            frame: 0,
            in_flight: VecDeque::with_capacity(capacity),
            differentiator,
            position_rng: stream("position/noise"),
            attitude_rng: stream("attitude/noise"),
            velocity_rng: stream("velocity/noise"),
            dropout_rng: stream("dropout"),
            frames_captured: 0,
            frames_dropped: 0,
            config: config.clone(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &MocapConfig {
        &self.config
    }

    /// Latency rounded up to whole physics steps \[s\] (the latency the samples actually have).
    pub fn effective_latency_s(&self) -> f64 {
        self.latency_steps as f64 / self.physics_rate_hz
    }

    /// Frames captured so far (including dropped ones).
    pub fn frames_captured(&self) -> u64 {
        self.frames_captured
    }

    /// Frames dropped so far.
    pub fn frames_dropped(&self) -> u64 {
        self.frames_dropped
    }

    /// Advances over one physics step ending at `truth.time_s`; returns the frame that arrives in this step, if
    /// any. No allocation after construction.
    pub fn step(&mut self, truth: &RigidState) -> Option<MocapSample> {
        let k = self.step;
        self.step += 1;
        // Frame m is captured at the first step index ≥ m · steps_per_frame (tolerance for round-off).
        if k as f64 + 1e-9 >= self.frame as f64 * self.steps_per_frame {
            self.frame += 1;
            self.capture(truth, k);
        }
        match self.in_flight.front() {
            Some((due, _)) if *due <= k => self.in_flight.pop_front().map(|(_, mut s)| {
                s.arrival_time_s = truth.time_s;
                s
            }),
            _ => None,
        }
    }

    /// Captures one frame of `truth` at step `k` and queues it (unless dropped).
    fn capture(&mut self, truth: &RigidState, k: u64) {
        self.frames_captured += 1;
        // Always consume the same draws, whatever the settings, so streams stay aligned.
        let dropped = self.dropout_rng.random::<f64>() < self.config.dropout_probability;
        let position_world_m = truth.position_world_m + normal3(&mut self.position_rng) * self.config.position_noise_m;
        let rotation = normal3(&mut self.attitude_rng) * self.config.attitude_noise_rad;
        let velocity_noise = normal3(&mut self.velocity_rng);
        if dropped {
            self.frames_dropped += 1;
            return;
        }
        let world_from_body = if self.config.attitude_noise_rad > 0.0 {
            truth.world_from_body * UnitQuaternion::from_scaled_axis(rotation)
        } else {
            truth.world_from_body
        };
        let t = truth.time_s;
        let velocity_world_m_s = match &mut self.differentiator {
            Differentiator::Filtered { cutoff_hz, last, output } => {
                let v = match *last {
                    Some((t0, p0)) if t > t0 => {
                        let dt = t - t0;
                        let raw = (position_world_m - p0) / dt;
                        let alpha = 1.0 - (-std::f64::consts::TAU * *cutoff_hz * dt).exp();
                        let y = match *output {
                            Some(y) => y + (raw - y) * alpha,
                            None => raw,
                        };
                        *output = Some(y);
                        Some(y)
                    }
                    _ => *output,
                };
                *last = Some((t, position_world_m));
                v
            }
            Differentiator::Fit { window, frames } => {
                if frames.len() == *window {
                    frames.pop_front();
                }
                frames.push_back((t, position_world_m));
                if frames.len() < *window {
                    None
                } else {
                    let n = frames.len() as f64;
                    let t_mean = frames.iter().map(|f| f.0).sum::<f64>() / n;
                    let p_mean = frames.iter().fold(Vector3::zeros(), |acc, f| acc + f.1) / n;
                    let (mut stt, mut stp) = (0.0, Vector3::zeros());
                    for (ti, pi) in frames.iter() {
                        stt += (ti - t_mean) * (ti - t_mean);
                        stp += (pi - p_mean) * (ti - t_mean);
                    }
                    if stt > 0.0 { Some(stp / stt) } else { None }
                }
            }
            Differentiator::Direct { noise_m_s } => Some(truth.velocity_world_m_s + velocity_noise * *noise_m_s),
            Differentiator::None => None,
        };
        let sample = MocapSample {
            measured_time_s: t,
            arrival_time_s: t,
            position_world_m,
            world_from_body,
            velocity_world_m_s,
        };
        self.in_flight.push_back((k + self.latency_steps, sample));
    }
}

/// Three independent standard normal draws.
fn normal3(rng: &mut StreamRng) -> Vector3<f64> {
    let x: f64 = StandardNormal.sample(rng);
    let y: f64 = StandardNormal.sample(rng);
    let z: f64 = StandardNormal.sample(rng);
    Vector3::new(x, y, z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validation_names_the_field() {
        let c = MocapConfig::default();
        assert!(c.validate(1000.0).is_ok());
        assert!(matches!(
            MocapConfig { rate_hz: 2000.0, ..c.clone() }.validate(1000.0),
            Err(SensorConfigError::RateAbovePhysics { field: "rate_hz", .. })
        ));
        assert!(matches!(
            MocapConfig { dropout_probability: 1.0, ..c.clone() }.validate(1000.0),
            Err(SensorConfigError::OutOfRange { field: "dropout_probability", .. })
        ));
        assert!(matches!(
            MocapConfig { velocity: MocapVelocityConfig::LinearFit { window_samples: 1 }, ..c }.validate(1000.0),
            Err(SensorConfigError::OutOfRange { field: "velocity.window_samples", .. })
        ));
    }

    #[test]
    fn ideal_is_truth_at_the_frame_rate() {
        let mut m = Mocap::new(&MocapConfig::ideal(), 1000.0, 1).unwrap();
        let mut n = 0;
        for k in 1..=1000 {
            let mut s = RigidState::at_rest(k as f64 * 1e-3, Vector3::new(1.0, 2.0, 3.0));
            s.velocity_world_m_s = Vector3::new(0.5, 0.0, 0.0);
            if let Some(f) = m.step(&s) {
                n += 1;
                assert_eq!(f.position_world_m, s.position_world_m);
                assert_eq!(f.velocity_world_m_s, Some(s.velocity_world_m_s));
                assert_eq!(f.arrival_time_s, f.measured_time_s);
            }
        }
        assert_eq!(n, 100);
    }
}
