//! Regression: a scenario without a `sensors:` section got a derived `Default` with `calibration_s = 0`, so no
//! level calibration ran and the datasheet gyro bias (up to ±20 °/s) went straight into the controller and the
//! estimators (hover: 0.21/0.12/0.23 rad/s of bias, a 96 mm position offset). The default must be the documented
//! 1 s calibration, whether the section is absent, empty, or only names a preset.

#![allow(clippy::unwrap_used, reason = "integration test: a panic is the failure report")]

use quadest::scenario::Scenario;

#[test]
fn absent_empty_or_preset_only_sensors_sections_calibrate_for_one_second() {
    for sensors in ["", "sensors: {}\n", "sensors: {preset: datasheet}\n"] {
        let text = format!("name: x\nduration_s: 1\n{sensors}");
        let s = Scenario::from_yaml(&text, "x.yaml").unwrap();
        assert_eq!(s.sensors.calibration_s, 1.0, "with {sensors:?}");
        assert_eq!(s.sensors.noise_scale, 1.0, "with {sensors:?}");
    }
}

/// With the calibration, the gyro the controller is fed is centred: hovering on datasheet sensors holds position.
#[test]
fn hover_on_datasheet_sensors_without_a_sensors_section_holds_position() {
    let text = "name: x\nduration_s: 6\nseed: 3\ninitial: {position_m: [0, 0, 1], in_air: true}\n";
    let s = Scenario::from_yaml(text, "x.yaml").unwrap();
    let r = quadest::runner::run(&s, quadest::runner::RunOptions { run_seed: 3, ..Default::default() }).unwrap();
    // 96 mm with the bug; the mocap noise and the 0.1 % scale errors leave a few millimetres.
    assert!(r.stats.rms_tracking_error_m < 0.02, "RMS {} m", r.stats.rms_tracking_error_m);
}
