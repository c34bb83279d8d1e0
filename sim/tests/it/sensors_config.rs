//! Sensor configuration schema: strict parsing (unknown fields rejected), every field defaulted, tagged velocity
//! source, snake_case choices, and a JSON Schema for the scenario file. (JSON values are built with schemars'
//! `json_schema!` macro, which yields a `serde_json::Value`, so no extra dependency is needed.)

use quadest_sim::attitude_filter::AttitudeFilterConfig;
use quadest_sim::mocap::{MocapConfig, MocapVelocityConfig};
use quadest_sim::mpu6050::{Mpu6050Config, ToleranceDistribution};
use serde::Deserialize;

#[test]
fn imu_config_parses_strictly_with_defaults() {
    let v = schemars::json_schema!({
        "dlpf_cfg": 2,
        "smplrt_div": 4,
        "gyro": { "full_scale_dps": 500 },
        "terms": { "white_noise": false },
        "tolerance_distribution": "uniform"
    })
    .to_value();
    let c = Mpu6050Config::deserialize(v).unwrap();
    assert_eq!(c.dlpf_cfg, 2);
    assert_eq!(c.smplrt_div, 4);
    assert_eq!(c.gyro.full_scale_dps, 500);
    assert_eq!(c.gyro.noise_density_rad_s_sqrt_hz, Mpu6050Config::default().gyro.noise_density_rad_s_sqrt_hz);
    assert!(!c.terms.white_noise && c.terms.dlpf);
    assert_eq!(c.tolerance_distribution, ToleranceDistribution::Uniform);
    assert!(c.validate(1000.0).is_ok());

    let bad = schemars::json_schema!({ "gyro": { "noise_density": 1.0 } }).to_value();
    assert!(Mpu6050Config::deserialize(bad).is_err());
    let gauss = schemars::json_schema!({ "tolerance_distribution": "gaussian_3_sigma" }).to_value();
    assert_eq!(Mpu6050Config::deserialize(gauss).unwrap(), Mpu6050Config::default());
}

#[test]
fn mocap_config_uses_a_tagged_velocity_source() {
    let v = schemars::json_schema!({ "rate_hz": 50.0, "velocity": { "kind": "linear_fit", "window_samples": 7 } })
        .to_value();
    let c = MocapConfig::deserialize(v).unwrap();
    assert_eq!(c.rate_hz, 50.0);
    assert_eq!(c.latency_s, MocapConfig::default().latency_s);
    assert_eq!(c.velocity, MocapVelocityConfig::LinearFit { window_samples: 7 });

    let v = schemars::json_schema!({ "velocity": { "kind": "filtered_difference" } }).to_value();
    assert_eq!(MocapConfig::deserialize(v).unwrap().velocity, MocapVelocityConfig::default());
    let v = schemars::json_schema!({ "velocity": { "kind": "none" } }).to_value();
    assert_eq!(MocapConfig::deserialize(v).unwrap().velocity, MocapVelocityConfig::None);

    let bad = schemars::json_schema!({ "velocity": { "kind": "linear_fit", "window": 7 } }).to_value();
    assert!(MocapConfig::deserialize(bad).is_err());
    let bad = schemars::json_schema!({ "latency": 0.01 }).to_value();
    assert!(MocapConfig::deserialize(bad).is_err());
}

#[test]
fn schemas_are_generated() {
    for schema in [
        schemars::schema_for!(Mpu6050Config),
        schemars::schema_for!(MocapConfig),
        schemars::schema_for!(AttitudeFilterConfig),
    ] {
        let v = schema.to_value();
        assert!(v.get("properties").is_some(), "{v}");
    }
    let bad = schemars::json_schema!({ "proportional_gain": 1.0 }).to_value();
    assert!(AttitudeFilterConfig::deserialize(bad).is_err());
}
