//! DLPF law: for every `DLPF_CFG` 0–6 the device, driven through the true state, has its −3 dB frequency within
//! 10 % of the datasheet bandwidth and its group delay within 0.5 ms of the datasheet delay (PS-MPU-6000A-00
//! rev 3.4, register 26). Measured on the device's output samples, not read from the design constants.
//!
//! Gain: a sinusoid of the true angular rate (gyro) or of the true acceleration (accel), fitted by least squares
//! (sin, cos, offset) after the transient; the −3 dB point is found by bisection on the frequency.
//! Delay: a unit step of the true input; for a unit-DC-gain filter the area between the input step and the
//! output, `Σ (1 − y_n) T`, is the centroid of the impulse response, i.e. the group delay at low frequency.
//! No noise, bias or quantisation (only the DLPF term on), so both are deterministic.

use nalgebra::Vector3;
use quadest_sim::mpu6050::dlpf::DLPF_TABLE;
use quadest_sim::mpu6050::{ImuSample, Mpu6050, Mpu6050Config, Mpu6050Terms};
use quadest_sim::state::RigidState;

const G: f64 = 9.81;

#[derive(Clone, Copy, PartialEq)]
enum Sensor {
    Gyro,
    Accel,
}

/// Physics rate, SMPLRT_DIV and configuration to observe `sensor` at its internal rate with `dlpf_cfg`.
fn setup(sensor: Sensor, dlpf_cfg: u8) -> (f64, Mpu6050Config) {
    let mut terms = Mpu6050Terms::all(false);
    terms.dlpf = true;
    let (physics_hz, div) = match (sensor, dlpf_cfg) {
        // Gyro at 8 kHz: run physics at 8 kHz so the truth needs no interpolation.
        (Sensor::Gyro, 0) => (8000.0, 0),
        // Accel at 1 kHz while the gyro runs at 8 kHz: read at 1 kHz, on the accel ticks.
        (Sensor::Accel, 0) => (1000.0, 7),
        _ => (1000.0, 0),
    };
    (physics_hz, Mpu6050Config::ideal().with_dlpf_cfg(dlpf_cfg).with_smplrt_div(div).with_terms(terms))
}

fn reading(sensor: Sensor, s: &ImuSample) -> f64 {
    match sensor {
        Sensor::Gyro => s.gyro_sensor_rad_s.x,
        Sensor::Accel => s.accel_sensor_m_s2.x,
    }
}

fn truth(sensor: Sensor, t: f64, u: f64) -> RigidState {
    let mut s = RigidState::at_rest(t, Vector3::zeros());
    match sensor {
        Sensor::Gyro => s.angular_velocity_body_rad_s.x = u,
        Sensor::Accel => s.acceleration_world_m_s2.x = u,
    }
    s
}

/// Runs the device with input `u(t)` for `duration_s`, returning `(time, reading)` of every sample.
fn run(sensor: Sensor, dlpf_cfg: u8, duration_s: f64, u: impl Fn(f64) -> f64) -> Vec<(f64, f64)> {
    let (physics_hz, cfg) = setup(sensor, dlpf_cfg);
    let mut imu = Mpu6050::new(&cfg, physics_hz, 0).expect("valid IMU config");
    let steps = (duration_s * physics_hz).round() as u64;
    (1..=steps)
        .filter_map(|k| {
            let t = k as f64 / physics_hz;
            imu.step(&truth(sensor, t, u(t)), G).map(|s| (s.time_s, reading(sensor, &s)))
        })
        .collect()
}

/// Gain at `frequency_hz`: least-squares fit of `a sin + b cos + c` over whole periods after settling.
fn gain(sensor: Sensor, dlpf_cfg: u8, frequency_hz: f64) -> f64 {
    let w = std::f64::consts::TAU * frequency_hz;
    let settle_s = 0.5;
    let periods = (20.0 * frequency_hz).ceil().max(20.0);
    let out = run(sensor, dlpf_cfg, settle_s + periods / frequency_hz, |t| (w * t).sin());
    let (mut ata, mut atb) = (nalgebra::Matrix3::<f64>::zeros(), Vector3::<f64>::zeros());
    for &(t, y) in out.iter().filter(|(t, _)| *t > settle_s) {
        let row = Vector3::new((w * t).sin(), (w * t).cos(), 1.0);
        ata += row * row.transpose();
        atb += row * y;
    }
    let x = ata.lu().solve(&atb).expect("well-posed sine fit");
    x.x.hypot(x.y)
}

/// Lowest frequency where the measured gain crosses 1/√2 (bisection between a passing and a stopping frequency).
fn minus_3db_hz(sensor: Sensor, dlpf_cfg: u8, table_hz: f64, nyquist_hz: f64) -> f64 {
    let (mut lo, mut hi) = (0.5 * table_hz, (1.5 * table_hz).min(0.95 * nyquist_hz));
    assert!(gain(sensor, dlpf_cfg, lo) > std::f64::consts::FRAC_1_SQRT_2);
    assert!(gain(sensor, dlpf_cfg, hi) < std::f64::consts::FRAC_1_SQRT_2);
    for _ in 0..14 {
        let mid = 0.5 * (lo + hi);
        if gain(sensor, dlpf_cfg, mid) > std::f64::consts::FRAC_1_SQRT_2 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Group delay from the step response: `Σ (1 − y_n) T` over the samples from the step on.
fn step_delay_s(sensor: Sensor, dlpf_cfg: u8) -> f64 {
    let t_step = 0.2;
    let out = run(sensor, dlpf_cfg, t_step + 1.0, |t| if t >= t_step - 1e-9 { 1.0 } else { 0.0 });
    let period = out[1].0 - out[0].0;
    out.iter().filter(|(t, _)| *t >= t_step - 1e-9).map(|(_, y)| (1.0 - y) * period).sum()
}

#[test]
fn every_dlpf_cfg_matches_the_datasheet_bandwidth_and_delay() {
    println!("sensor cfg | -3 dB measured / table [Hz] | delay measured / table [ms]");
    for (cfg, row) in DLPF_TABLE.iter().enumerate() {
        let cfg = cfg as u8;
        for sensor in [Sensor::Gyro, Sensor::Accel] {
            let (table_hz, table_s, nyquist_hz) = match sensor {
                Sensor::Gyro => (row.gyro_bandwidth_hz, row.gyro_delay_s, 0.5 * row.gyro_rate_hz),
                Sensor::Accel => (row.accel_bandwidth_hz, row.accel_delay_s, 500.0),
            };
            let bw = minus_3db_hz(sensor, cfg, table_hz, nyquist_hz);
            let delay = step_delay_s(sensor, cfg);
            println!(
                "{:5} {cfg} | {bw:7.2} / {table_hz:5.0} ({:+.2} %) | {:6.3} / {:5.2} ({:+.3} ms)",
                if sensor == Sensor::Gyro { "gyro" } else { "accel" },
                (bw / table_hz - 1.0) * 100.0,
                delay * 1e3,
                table_s * 1e3,
                (delay - table_s) * 1e3
            );
            assert!((bw / table_hz - 1.0).abs() < 0.10, "cfg {cfg}: −3 dB at {bw} Hz, table {table_hz}");
            assert!((delay - table_s).abs() < 0.5e-3, "cfg {cfg}: delay {delay} s, table {table_s}");
        }
    }
}

#[test]
fn sample_rate_divider_sets_the_output_rate() {
    // Output rate = gyro internal rate / (1 + SMPLRT_DIV); the accelerometer is read at 1 kHz whatever the rate.
    for (dlpf_cfg, div, physics_hz, expected_hz) in [
        (3_u8, 0_u8, 1000.0, 1000.0),
        (3, 4, 1000.0, 200.0),
        (0, 7, 1000.0, 1000.0),
        (0, 0, 8000.0, 8000.0),
        (1, 9, 2000.0, 100.0),
    ] {
        let cfg = Mpu6050Config::datasheet().with_dlpf_cfg(dlpf_cfg).with_smplrt_div(div);
        let mut imu = Mpu6050::new(&cfg, physics_hz, 1).unwrap();
        let steps = physics_hz as u64; // one second
        let samples: Vec<ImuSample> = (1..=steps)
            .filter_map(|k| imu.step(&RigidState::at_rest(k as f64 / physics_hz, Vector3::zeros()), G))
            .collect();
        assert_eq!(samples.len() as f64, expected_hz, "cfg {dlpf_cfg} div {div}");
        let dt = samples[1].time_s - samples[0].time_s;
        assert!((dt - 1.0 / expected_hz).abs() < 1e-9);
    }
}
