//! Entity paths of a recording, in one place so the data and the blueprint cannot drift apart.
//!
//! Paths are built from unescaped parts, so an estimator name with spaces or slashes stays one path component.

use rerun::{EntityPath, EntityPathPart};

/// Names of the λmin blocks of P, in the order of [`crate::trace::EstimatorTrace::lambda_min_blocks`].
pub(super) const LAMBDA_BLOCKS: [&str; 4] = ["a1", "a2_a3", "a4_a5", "a6_a7"];

/// Axis names of a 3-vector, in array order.
pub(super) const AXES: [&str; 3] = ["x", "y", "z"];

/// Number of model parameters a1…a7.
pub(super) const NUM_PARAMS: usize = 7;

/// Entity path component reserved for the true parameter series.
pub(super) const TRUTH: &str = "truth";

/// An entity path from unescaped parts.
fn path<S: AsRef<str>>(parts: impl IntoIterator<Item = S>) -> EntityPath {
    EntityPath::new(parts.into_iter().map(|part| EntityPathPart::new(part.as_ref())).collect())
}

/// Parameter name `a{index + 1}` for a zero-based index.
pub(super) fn param_name(index: usize) -> String {
    format!("a{}", index + 1)
}

/// `world`: the ENU world frame, z up.
pub(super) fn world() -> EntityPath {
    path(["world"])
}

/// `world/vehicle`: the vehicle pose (transform per sample).
pub(super) fn vehicle() -> EntityPath {
    path(["world", "vehicle"])
}

/// `world/vehicle/{part}`: static body geometry, drawn in the body frame.
pub(super) fn vehicle_part(part: &str) -> EntityPath {
    path(["world", "vehicle", part])
}

/// `world/trajectory`: the flown path.
pub(super) fn trajectory() -> EntityPath {
    path(["world", "trajectory"])
}

/// `world/reference`: the reference path.
pub(super) fn reference() -> EntityPath {
    path(["world", "reference"])
}

/// `world/reference/setpoint`: the reference position at the current time.
pub(super) fn reference_setpoint() -> EntityPath {
    path(["world", "reference", "setpoint"])
}

/// `params/a{i}`: parent of everything about one parameter.
pub(super) fn param(index: usize) -> EntityPath {
    path(["params".to_owned(), param_name(index)])
}

/// `params/a{i}/truth`.
pub(super) fn param_truth(index: usize) -> EntityPath {
    path(["params", &param_name(index), TRUTH])
}

/// `params/a{i}/{estimator}`.
pub(super) fn param_estimate(index: usize, estimator: &str) -> EntityPath {
    path(["params", &param_name(index), estimator])
}

/// `params/a{i}/{estimator}/error`: estimate − truth.
pub(super) fn param_error(index: usize, estimator: &str) -> EntityPath {
    path(["params", &param_name(index), estimator, "error"])
}

/// `excitation/{estimator}`: parent of the λmin series of one estimator.
pub(super) fn excitation(estimator: &str) -> EntityPath {
    path(["excitation", estimator])
}

/// `excitation/{estimator}/{block}/lambda_min`.
pub(super) fn lambda_min(estimator: &str, block: &str) -> EntityPath {
    path(["excitation", estimator, block, "lambda_min"])
}

/// `estimators/{estimator}/active`: 1 while the estimator is fed, 0 otherwise.
pub(super) fn estimator_active(estimator: &str) -> EntityPath {
    path(["estimators", estimator, "active"])
}

/// `sensors/gyro/{axis}`.
pub(super) fn gyro(axis: &str) -> EntityPath {
    path(["sensors", "gyro", axis])
}

/// `truth/rates/{axis}`.
pub(super) fn rates_truth(axis: &str) -> EntityPath {
    path(["truth", "rates", axis])
}

/// `sensors/accel/{axis}`.
pub(super) fn accel(axis: &str) -> EntityPath {
    path(["sensors", "accel", axis])
}

/// `truth/specific_force/{axis}`.
pub(super) fn specific_force_truth(axis: &str) -> EntityPath {
    path(["truth", "specific_force", axis])
}

/// `truth/velocity/{axis}`.
pub(super) fn velocity_truth(axis: &str) -> EntityPath {
    path(["truth", "velocity", axis])
}

/// `inputs/commanded/U{k + 1}`.
pub(super) fn input_commanded(k: usize) -> EntityPath {
    path(["inputs".to_owned(), "commanded".to_owned(), format!("U{}", k + 1)])
}

/// `inputs/applied/U{k + 1}`.
pub(super) fn input_applied(k: usize) -> EntityPath {
    path(["inputs".to_owned(), "applied".to_owned(), format!("U{}", k + 1)])
}

/// `motors/{k + 1}/speed`.
pub(super) fn motor_speed(k: usize) -> EntityPath {
    path(["motors".to_owned(), format!("{}", k + 1), "speed".to_owned()])
}

/// `motors`: parent of all motor speeds.
pub(super) fn motors() -> EntityPath {
    path(["motors"])
}

/// A blueprint query expression including exactly `entity`.
pub(super) fn include(entity: &EntityPath) -> String {
    format!("+ {entity}")
}

/// A blueprint query expression including `entity` and everything below it.
pub(super) fn include_subtree(entity: &EntityPath) -> String {
    if entity.is_root() { "+ /**".to_owned() } else { format!("+ {entity}/**") }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_render_as_documented() {
        assert_eq!(param_truth(0).to_string(), "/params/a1/truth");
        assert_eq!(param_error(6, "rls").to_string(), "/params/a7/rls/error");
        assert_eq!(lambda_min("adaptive", LAMBDA_BLOCKS[3]).to_string(), "/excitation/adaptive/a6_a7/lambda_min");
        assert_eq!(input_applied(3).to_string(), "/inputs/applied/U4");
        assert_eq!(motor_speed(0).to_string(), "/motors/1/speed");
        assert_eq!(include_subtree(&world()), "+ /world/**");
    }

    #[test]
    fn estimator_name_stays_one_component() {
        let p = param_estimate(0, "rls fast/slow");
        assert_eq!(p.len(), 3);
        assert_eq!(EntityPath::parse_forgiving(&p.to_string()), p);
    }
}
