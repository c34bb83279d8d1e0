//! Bad input gets a clear error naming the file, the field and (where YAML gives it) the line and column, and
//! exit code 2 — one test per case, so a regression names the case.

#![allow(clippy::unwrap_used, reason = "integration test: a panic is the failure report")]

use std::path::PathBuf;
use std::process::Command;

const QUADEST: &str = env!("CARGO_BIN_EXE_quadest");

fn scenario_file(name: &str, text: &[u8]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("quadest-cli-errors-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}.yaml"));
    std::fs::write(&path, text).unwrap();
    path
}

/// Runs `quadest validate FILE` and `quadest run FILE --no-record`; both must exit 2 with a message that
/// contains every one of `needles` and the file name.
fn assert_rejected(name: &str, text: &[u8], needles: &[&str]) {
    let path = scenario_file(name, text);
    for args in [vec!["validate"], vec!["run", "--no-record"]] {
        let out = Command::new(QUADEST).args(&args).arg(&path).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?} {name}: exit {:?}, stderr:\n{stderr}", out.status.code());
        assert!(stderr.contains(&format!("{name}.yaml")), "{args:?} {name}: file not named in:\n{stderr}");
        for needle in needles {
            assert!(stderr.contains(needle), "{args:?} {name}: {needle:?} missing from:\n{stderr}");
        }
    }
}

#[test]
fn unknown_field() {
    assert_rejected(
        "unknown-field",
        b"name: x\nduration_s: 5\nvehicle:\n  mass_kgg: 1\n",
        &["unknown field `mass_kgg`", "vehicle", ":4:3:"],
    );
}

#[test]
fn wrong_type() {
    assert_rejected("wrong-type", b"name: x\nduration_s: ten\n", &["duration_s", "invalid type", ":2:13:"]);
}

#[test]
fn missing_required_field() {
    assert_rejected("missing-field", b"name: x\n", &["missing field `duration_s`"]);
}

#[test]
fn zero_mass() {
    assert_rejected("zero-mass", b"name: x\nduration_s: 5\nvehicle:\n  mass_kg: 0\n", &["vehicle.mass_kg", "got 0"]);
}

#[test]
fn negative_mass() {
    assert_rejected("negative-mass", b"name: x\nduration_s: 5\nvehicle:\n  mass_kg: -1\n", &["vehicle.mass_kg", "-1"]);
}

#[test]
fn inertia_violating_the_triangle_inequality() {
    assert_rejected(
        "triangle",
        b"name: x\nduration_s: 5\nvehicle:\n  inertia_kg_m2: [0.01, 0.01, 0.05]\n",
        &["vehicle.inertia_kg_m2", "triangle inequality", "Jx + Jy"],
    );
}

#[test]
fn physics_step_not_positive() {
    assert_rejected("physics-step", b"name: x\nduration_s: 5\nphysics:\n  rate_hz: 0\n", &["physics.rate_hz", "> 0"]);
    assert_rejected(
        "physics-step-negative",
        b"name: x\nduration_s: 5\nphysics:\n  rate_hz: -1000\n",
        &["physics.rate_hz"],
    );
}

#[test]
fn estimator_rate_above_the_physics_rate() {
    assert_rejected(
        "estimator-rate",
        b"name: x\nduration_s: 5\nestimators:\n  - name: e\n    law: {kind: adaptive}\n    rate_hz: 2000\n",
        &["estimators[0].rate_hz", "must not exceed the physics rate"],
    );
}

#[test]
fn unknown_estimator_law() {
    assert_rejected(
        "unknown-law",
        b"name: x\nduration_s: 5\nestimators:\n  - name: e\n    law: {kind: kalman}\n",
        &["estimators[0].law", "unknown variant `kalman`", ":5:"],
    );
}

#[test]
fn expect_naming_a_parameter_that_does_not_exist() {
    assert_rejected(
        "unknown-param",
        b"name: x\nduration_s: 5\nestimators:\n  - name: e\n    law: {kind: adaptive}\nexpect:\n  - {kind: converges, estimator: e, param: a8, tolerance_percent: 5, by_s: 1}\n",
        &["expect", "unknown variant `a8`", ":7:"],
    );
}

#[test]
fn expect_naming_an_estimator_that_does_not_exist() {
    assert_rejected(
        "unknown-estimator",
        b"name: x\nduration_s: 5\nexpect:\n  - {kind: converges, estimator: nope, param: a1, tolerance_percent: 5, by_s: 1}\n",
        &["expect[0].estimator", "no estimator named \"nope\""],
    );
}

#[test]
fn file_that_is_not_yaml() {
    assert_rejected("not-yaml", b"\x00\x01 {{{ ]]] : :\n", &[":1:1:"]);
    assert_rejected("yaml-but-not-a-mapping", b"- just\n- a list\n", &["invalid type"]);
}

#[test]
fn missing_file() {
    let path = std::env::temp_dir().join("quadest-no-such-scenario.yaml");
    let out = Command::new(QUADEST).arg("validate").arg(&path).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("quadest-no-such-scenario.yaml") && stderr.contains("cannot read"), "{stderr}");
}

#[test]
fn unknown_subcommand_is_a_usage_error() {
    let out = Command::new(QUADEST).arg("fly").output().unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn sensor_rate_above_the_physics_rate() {
    assert_rejected(
        "sensor-rate",
        b"name: x\nduration_s: 5\nsensors:\n  mocap: {rate_hz: 2000}\n",
        &["sensors.mocap", "rate_hz", "2000"],
    );
}
