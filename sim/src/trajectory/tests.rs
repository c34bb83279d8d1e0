//! Unit tests of reference trajectories: windows and holds, validation messages. Derivative consistency of every
//! kind is checked in `sim/tests/it/excitation_trajectory.rs`.

use super::*;
use approx::assert_relative_eq;

fn circle_segment(start_s: f64, stop_s: Option<f64>) -> TrajectoryConfig {
    TrajectoryConfig::Circle(CircleConfig { start_s, stop_s, ..CircleConfig::new([0.0, 0.0, 1.0], 1.0, 4.0) })
}

fn error_of(config: &ReferenceConfig) -> String {
    match Reference::new(config) {
        Ok(_) => panic!("expected a validation error for {config:?}"),
        Err(error) => error.to_string(),
    }
}

#[test]
fn holds_initial_point_before_start_and_final_point_after_stop() {
    let reference = Reference::new(&ReferenceConfig::single(circle_segment(2.0, Some(3.0)))).unwrap();
    let before = reference.sample(1.0);
    assert_eq!(before, ReferencePoint::at_rest(Vector3::new(1.0, 0.0, 1.0), 0.0));
    // Quarter turn after 1 s: at (0, 1, 1), then held.
    let after = reference.sample(10.0);
    assert_relative_eq!(after.position_world_m, Vector3::new(0.0, 1.0, 1.0), epsilon = 1e-12);
    assert_eq!(after.velocity_world_m_s, Vector3::zeros());
    assert_eq!(after.jerk_world_m_s3, Vector3::zeros());
    // Moving inside the window.
    assert_relative_eq!(reference.sample(2.5).velocity_world_m_s.norm(), std::f64::consts::TAU / 4.0, epsilon = 1e-12);
    assert_eq!(reference.end_s(), Some(3.0));
}

#[test]
fn segments_follow_each_other_and_gaps_hold_the_previous_point() {
    let config = ReferenceConfig {
        segments: vec![
            TrajectoryConfig::Hover(HoverConfig { stop_s: Some(1.0), ..HoverConfig::new([0.0, 0.0, 1.0]) }),
            circle_segment(2.0, None),
            TrajectoryConfig::Hover(HoverConfig { start_s: 5.0, ..HoverConfig::new([3.0, 0.0, 2.0]) }),
        ],
    };
    let reference = Reference::new(&config).unwrap();
    assert_eq!(reference.sample(1.5).position_world_m, Vector3::new(0.0, 0.0, 1.0));
    assert_relative_eq!(reference.sample(4.999).velocity_world_m_s.norm(), std::f64::consts::TAU / 4.0, epsilon = 1e-9);
    assert_eq!(reference.sample(5.0).position_world_m, Vector3::new(3.0, 0.0, 2.0));
    assert_eq!(reference.end_s(), None);
    assert_eq!(reference.last_start_s(), 5.0);
}

#[test]
fn raw_step_jumps_at_start_with_zero_derivatives() {
    let reference = Reference::new(&ReferenceConfig::single(TrajectoryConfig::Step(StepConfig::new(
        [0.0; 3],
        [1.0, 2.0, 3.0],
        2.0,
    ))))
    .unwrap();
    assert_eq!(reference.sample(2.0).position_world_m, Vector3::zeros());
    let after = reference.sample(2.0 + 1e-9);
    assert_eq!(after, ReferencePoint::at_rest(Vector3::new(1.0, 2.0, 3.0), 0.0));
}

#[test]
fn ramped_constant_yaw_rate_reaches_its_rate_and_gains_half_a_ramp_of_angle() {
    let hover = HoverConfig {
        yaw: YawConfig::ConstantRate { initial_yaw_rad: 0.5, yaw_rate_rad_s: 2.0 },
        ramp_s: 1.0,
        ..HoverConfig::new([0.0, 0.0, 1.0])
    };
    let reference = Reference::new(&ReferenceConfig::single(TrajectoryConfig::Hover(hover))).unwrap();
    assert_eq!(reference.sample(0.0).yaw_rate_rad_s, 0.0);
    let later = reference.sample(3.0);
    assert_relative_eq!(later.yaw_rate_rad_s, 2.0);
    // ∫e over the ramp is half the ramp: 0.5 + 2·(0.5 + 2).
    assert_relative_eq!(later.yaw_rad, 0.5 + 2.0 * 2.5, epsilon = 1e-12);
    assert_relative_eq!(reference.peak_yaw_rate_rad_s(4.0), 2.0);
}

#[test]
fn hover_helper_matches_hover_config() {
    let built = Reference::new(&ReferenceConfig::hover([1.0, 2.0, 3.0], 0.25)).unwrap();
    let direct = Reference::hover(Vector3::new(1.0, 2.0, 3.0), 0.25);
    for t in [-1.0, 0.0, 5.0] {
        assert_eq!(built.sample(t), direct.sample(t));
    }
}

#[test]
fn validation_errors_name_the_field_and_the_reason() {
    assert_eq!(error_of(&ReferenceConfig { segments: vec![] }), "reference must not be empty");

    let mut circle = CircleConfig::new([0.0, 0.0, 1.0], -1.0, 4.0);
    let single = |c: &CircleConfig| ReferenceConfig::single(TrajectoryConfig::Circle(c.clone()));
    assert_eq!(error_of(&single(&circle)), "reference[0].radius_m (-1.0) must be positive");
    circle.radius_m = 1.0;
    circle.period_s = 0.0;
    assert_eq!(error_of(&single(&circle)), "reference[0].period_s (0.0) must be positive");
    circle.period_s = 4.0;
    circle.start_s = 3.0;
    circle.stop_s = Some(1.0);
    assert_eq!(error_of(&single(&circle)), "reference[0].stop_s (1.0) must be after start_s (3.0)");
    circle.stop_s = None;
    circle.ramp_out_s = 1.0;
    assert_eq!(error_of(&single(&circle)), "reference[0].ramp_out_s (1.0) needs stop_s to be set");
    circle.stop_s = Some(4.0);
    circle.ramp_s = 0.5;
    assert_eq!(
        error_of(&single(&circle)),
        "reference[0].ramp_s (0.5) plus ramp_out_s (1.0) must fit in the window from start_s to stop_s (1.0 s)"
    );
    circle.ramp_s = 0.0;
    circle.centre_world_m[2] = f64::NAN;
    assert_eq!(error_of(&single(&circle)), "reference[0].centre_world_m[2] (NaN) must be finite");
    circle.centre_world_m[2] = 1.0;
    circle.yaw = YawConfig::Oscillation { centre_yaw_rad: 0.0, amplitude_rad: 0.3, period_s: -2.0, phase_rad: 0.0 };
    assert_eq!(error_of(&single(&circle)), "reference[0].yaw.period_s (-2.0) must be positive");

    let waypoint = |time_s| WaypointConfig { time_s, position_world_m: [0.0; 3], yaw_rad: 0.0 };
    let waypoints = |list: Vec<WaypointConfig>| {
        ReferenceConfig::single(TrajectoryConfig::Waypoints(WaypointsConfig {
            waypoints: list,
            profile: TransitionProfile::MinimumJerk,
            start_s: 0.0,
            stop_s: None,
        }))
    };
    assert_eq!(error_of(&waypoints(vec![])), "reference[0].waypoints must not be empty");
    assert_eq!(
        error_of(&waypoints(vec![waypoint(0.0), waypoint(2.0), waypoint(2.0)])),
        "reference[0].waypoints[2].time_s (2.0) must be after waypoints[1].time_s (2.0)"
    );
    assert_eq!(
        error_of(&waypoints(vec![waypoint(-1.0)])),
        "reference[0].waypoints[0].time_s (-1.0) must not be negative"
    );

    let order = ReferenceConfig { segments: vec![circle_segment(2.0, None), circle_segment(1.0, None)] };
    assert_eq!(error_of(&order), "reference[1].start_s (1.0) must be after reference[0].start_s (2.0)");
    let overlap = ReferenceConfig { segments: vec![circle_segment(0.0, Some(3.0)), circle_segment(2.0, None)] };
    assert_eq!(error_of(&overlap), "reference[0].stop_s (3.0) must not be after reference[1].start_s (2.0)");

    let step = StepConfig { rise_time_s: 2.0, stop_s: Some(2.5), ..StepConfig::new([0.0; 3], [1.0; 3], 1.0) };
    let error = Reference::new(&ReferenceConfig::single(TrajectoryConfig::Step(step))).unwrap_err();
    assert_eq!(error.field, "reference[0].rise_time_s");
    assert_eq!(error.prefixed("excitation").field, "excitation.reference[0].rise_time_s");
}
