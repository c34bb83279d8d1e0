//! What a run records: every signal sampled at the recording rate, as columns (struct of arrays).
//!
//! The runner fills a [`Trace`] while it flies; the recorder sends it to rerun as columns after the run (or after a
//! crash, up to the crash), so recording never costs a per-step `log` call.

use serde::Serialize;

/// Per-estimator columns.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct EstimatorTrace {
    /// Estimator name as given in the scenario (entity path component).
    pub name: String,
    /// Law name (`adaptive`, `rls`, …).
    pub law: String,
    /// Estimates a1…a7 at each sample (NaN before the estimator first runs).
    pub estimates: Vec<[f64; 7]>,
    /// λmin of each block of P — {a1}, {a2,a3}, {a4,a5}, {a6,a7} — at each sample.
    pub lambda_min_blocks: Vec<[f64; 4]>,
    /// Relative standard error of each parameter a1…a7 from the excitation monitor at each sample (NaN before the
    /// estimator first runs, infinite while the monitor has too little data; may be empty: not traced).
    pub relative_standard_error: Vec<[f64; 7]>,
    /// True at samples where the estimator was being fed (vehicle airborne).
    pub active: Vec<bool>,
}

/// All recorded signals of one run, one entry per recording sample.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Trace {
    /// Sample times on the `sim_time` timeline [s].
    pub time_s: Vec<f64>,
    /// True position of the centre of mass [m], world frame.
    pub position_world_m: Vec<[f64; 3]>,
    /// True attitude `world_from_body` as a quaternion `[x, y, z, w]`.
    pub world_from_body_xyzw: Vec<[f64; 4]>,
    /// True velocity [m/s], world frame.
    pub velocity_world_m_s: Vec<[f64; 3]>,
    /// Reference position the controller tracks [m], world frame.
    pub reference_position_world_m: Vec<[f64; 3]>,
    /// True body rates [rad/s].
    pub rates_true_body_rad_s: Vec<[f64; 3]>,
    /// Latest gyro measurement [rad/s], sensor axes (NaN until the first sample).
    pub gyro_body_rad_s: Vec<[f64; 3]>,
    /// True specific force at the centre of mass [m/s²], body frame.
    pub specific_force_true_body_m_s2: Vec<[f64; 3]>,
    /// Latest accelerometer measurement [m/s²], sensor axes (NaN until the first sample).
    pub accel_body_m_s2: Vec<[f64; 3]>,
    /// Inputs commanded by the flight controller plus injected excitation `(U1, U2, U3 [N], U4 [N·m])`.
    pub inputs_commanded: Vec<[f64; 4]>,
    /// Inputs actually applied by the rotors.
    pub inputs_applied: Vec<[f64; 4]>,
    /// Rotor speeds [rad/s].
    pub rotor_speeds_rad_s: Vec<[f64; 4]>,
    /// Rotor speeds as the ESC telemetry reports them (`sensors.rpm`) [rad/s]; NaN without telemetry.
    pub rotor_speeds_telemetry_rad_s: Vec<[f64; 4]>,
    /// True model parameters a1…a7 (follow mid-flight vehicle events).
    pub truth_params: Vec<[f64; 7]>,
    /// One entry per estimator.
    pub estimators: Vec<EstimatorTrace>,
}

impl Trace {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.time_s.len()
    }

    /// True when nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }
}

/// Scenario metadata stored with a recording.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct RecordingMeta {
    /// Scenario name (also the rerun application id suffix).
    pub scenario_name: String,
    /// Full scenario YAML text as run.
    pub scenario_yaml: String,
    /// Scenario seed.
    pub seed: u64,
    /// Run outcome (`completed`, `crashed: …`, …).
    pub outcome: String,
    /// Rotor positions in the body frame [m] (to draw the vehicle).
    pub rotor_positions_body_m: [[f64; 3]; 4],
    /// Arm length [m] (to size the drawn body).
    pub arm_length_m: f64,
}
