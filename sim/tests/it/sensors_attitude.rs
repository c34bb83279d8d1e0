//! Onboard attitude filter law: fed only MPU-6050 samples (datasheet noise, drift and unit errors), the Mahony
//! filter keeps the attitude error below 1° RMS in hover (level with small motions), estimating the gyro bias;
//! with mocap heading it holds the full attitude (yaw included) below 1° too.
//!
//! The hover is synthesised: small roll/pitch oscillations (±2°), a slow yaw swing and centimetre position
//! oscillations; body rates and angular acceleration are the exact derivatives of the attitude (central
//! differences of the quaternion, h = 10 µs), world acceleration the analytic second derivative of the position.

use nalgebra::{UnitQuaternion, Vector3};
use quadest_sim::attitude_filter::{AttitudeFilter, AttitudeFilterConfig, level_calibration};
use quadest_sim::mocap::{Mocap, MocapConfig};
use quadest_sim::mpu6050::{Mpu6050, Mpu6050Config};
use quadest_sim::state::RigidState;

const G: f64 = 9.81;
const PHYSICS_HZ: f64 = 1000.0;

fn attitude(t: f64) -> UnitQuaternion<f64> {
    let tau = std::f64::consts::TAU;
    let deg = std::f64::consts::PI / 180.0;
    UnitQuaternion::from_euler_angles(
        2.0 * deg * (tau * 0.3 * t).sin(),
        2.0 * deg * (tau * 0.2 * t + 1.0).sin(),
        0.3 * (tau * 0.05 * t).sin(),
    )
}

fn rates(t: f64) -> Vector3<f64> {
    let h = 1e-5;
    (attitude(t - h).inverse() * attitude(t + h)).scaled_axis() / (2.0 * h)
}

/// Hover truth at `t` (`start_s` is when the hover starts; before it the vehicle is at rest, level).
fn hover(t: f64, start_s: f64) -> RigidState {
    if t < start_s {
        return RigidState::at_rest(t, Vector3::new(0.0, 0.0, 1.0));
    }
    let t = t - start_s;
    let tau = std::f64::consts::TAU;
    let (w1, w2, w3) = (tau * 0.25, tau * 0.2, tau * 0.5);
    let mut s =
        RigidState::at_rest(t, Vector3::new(0.02 * (w1 * t).sin(), 0.02 * (w2 * t).cos(), 1.0 + 0.01 * (w3 * t).sin()));
    s.velocity_world_m_s =
        Vector3::new(0.02 * w1 * (w1 * t).cos(), -0.02 * w2 * (w2 * t).sin(), 0.01 * w3 * (w3 * t).cos());
    s.acceleration_world_m_s2 = Vector3::new(
        -0.02 * w1 * w1 * (w1 * t).sin(),
        -0.02 * w2 * w2 * (w2 * t).cos(),
        -0.01 * w3 * w3 * (w3 * t).sin(),
    );
    s.world_from_body = attitude(t);
    s.angular_velocity_body_rad_s = rates(t);
    let h = 1e-5;
    s.angular_acceleration_body_rad_s2 = (rates(t + h) - rates(t - h)) / (2.0 * h);
    s
}

struct Errors {
    tilt_rms_deg: f64,
    full_rms_deg: f64,
}

/// Runs the IMU from t = 0: `calibration_s` at rest (level calibration from those samples when > 0), then the
/// hover; the filter starts with the hover. RMS errors over the hover after `settle_s`.
fn fly(imu_cfg: &Mpu6050Config, seed: u64, calibration_s: f64, hover_s: f64, settle_s: f64, heading: bool) -> Errors {
    let mut imu = Mpu6050::new(imu_cfg, PHYSICS_HZ, seed).expect("valid IMU config");
    let mut mocap = Mocap::new(&MocapConfig::default(), PHYSICS_HZ, seed).expect("valid mocap config");
    let mut at_rest = Vec::new();
    let mut filter: Option<AttitudeFilter> = None;
    let (mut tilt2, mut full2, mut n) = (0.0, 0.0, 0.0);
    let steps = ((calibration_s + hover_s) * PHYSICS_HZ) as u64;
    for k in 1..=steps {
        let t = k as f64 / PHYSICS_HZ;
        let truth = hover(t, calibration_s);
        let frame = mocap.step(&truth);
        let Some(sample) = imu.step(&truth, G) else { continue };
        if t < calibration_s {
            at_rest.push(sample);
            continue;
        }
        let f = filter.get_or_insert_with(|| {
            let mut cfg = AttitudeFilterConfig::default();
            if let Some(cal) = level_calibration(&at_rest, &imu.sensor_from_body(), G) {
                cfg = cfg.with_calibration(&cal);
            }
            AttitudeFilter::new(&cfg, imu.sensor_from_body(), G).expect("valid filter config")
        });
        if heading && let Some(m) = frame {
            f.correct_heading(m.world_from_body.euler_angles().2, m.arrival_time_s);
        }
        let est = f.update(&sample);
        if t - calibration_s > settle_s {
            tilt2 += est.tilt_error_rad(&truth.world_from_body).powi(2);
            full2 += (truth.world_from_body.inverse() * est.world_from_body).angle().powi(2);
            n += 1.0;
        }
    }
    Errors { tilt_rms_deg: (tilt2 / n).sqrt().to_degrees(), full_rms_deg: (full2 / n).sqrt().to_degrees() }
}

#[test]
fn hover_attitude_error_is_below_one_degree_with_the_datasheet_imu() {
    // Every datasheet term on (turn-on biases up to ±20 °/s and ±50/80 mg drawn per seed), a 2 s level
    // calibration at rest as a flight controller does, then 60 s of hover; errors after 10 s of settling.
    // Without heading input the yaw is free (gravity does not observe it), so only the tilt is checked there.
    for seed in [1, 2, 3] {
        let alone = fly(&Mpu6050Config::datasheet(), seed, 2.0, 60.0, 10.0, false);
        let with_heading = fly(&Mpu6050Config::datasheet(), seed, 2.0, 60.0, 10.0, true);
        println!(
            "seed {seed}: calibrated, IMU only: tilt RMS {:.3}°; with mocap heading: tilt {:.3}°, full attitude {:.3}°",
            alone.tilt_rms_deg, with_heading.tilt_rms_deg, with_heading.full_rms_deg
        );
        assert!(alone.tilt_rms_deg < 1.0);
        assert!(with_heading.tilt_rms_deg < 1.0);
        assert!(with_heading.full_rms_deg < 1.0);
    }
}

#[test]
fn gyro_bias_is_learnt_without_calibration_given_a_heading() {
    // No calibration: the filter must find the turn-on gyro bias itself — x and y from gravity, the vertical one
    // from the mocap heading (without it that bias is unobservable in hover: the yaw spins at up to 20 °/s and the
    // tilt error grows to ≈ 3°, printed for reference). Accelerometer offsets are switched off here, since they
    // tilt the estimate by |δ|/g, which no attitude filter can tell from a real tilt.
    let mut cfg = Mpu6050Config::datasheet();
    cfg.accel.turn_on_bias_tolerance_m_s2 = [0.0; 3];
    cfg.accel.cross_axis_tolerance_fraction = 0.0;
    for seed in [4, 5, 6] {
        let e = fly(&cfg, seed, 0.0, 120.0, 40.0, true);
        let free = fly(&cfg, seed, 0.0, 120.0, 40.0, false);
        println!(
            "seed {seed}: uncalibrated with mocap heading: tilt RMS {:.3}°, full {:.3}° (no heading: tilt {:.3}°)",
            e.tilt_rms_deg, e.full_rms_deg, free.tilt_rms_deg
        );
        assert!(e.tilt_rms_deg < 1.0);
        assert!(e.full_rms_deg < 1.0);
    }
}
