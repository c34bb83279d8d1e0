//! Reference trajectories obey their kinematics and their configuration.
//!
//! Laws checked:
//! - the analytic derivatives are the derivatives: a central difference of position matches velocity, of velocity
//!   matches acceleration, of acceleration matches jerk (and yaw → yaw rate → yaw acceleration), within the
//!   truncation error `h²/6·max|f‴|` of the difference at step `h`, for every kind, with ramps and time offsets;
//! - a circle keeps its radius, closes after its period and flies at `2πr/T`; a figure-8 peaks at
//!   `(2π/T)·√(A_x² + 4A_y²)`; a smoothed step peaks at `2.1875·Δ/T`;
//! - waypoints are passed at their times, at rest, and the motion between them is continuous;
//! - ramps start and end at rest, so the reference is continuous across window edges.

use approx::assert_relative_eq;
use nalgebra::Vector3;
use quadest_sim::trajectory::{
    CircleConfig, Figure8Config, HoverConfig, LissajousConfig, Reference, ReferenceConfig, ReferencePoint, StepConfig,
    TrajectoryConfig, TransitionProfile, WaypointConfig, WaypointsConfig, YawConfig,
};

/// Step of the central differences [s].
const H: f64 = 1e-4;
/// Step used to estimate the derivative bounds that set the tolerance [s].
const H_BOUND: f64 = 1e-3;

fn build(segments: Vec<TrajectoryConfig>) -> Reference {
    Reference::new(&ReferenceConfig { segments }).expect("test reference is valid")
}

/// Every kind, most of them with ramps, offsets and yaw motion. All knots (starts, stops, ramp ends, waypoint
/// times) are multiples of 10 ms, so the test grid below never differences across one.
fn every_kind() -> Vec<(&'static str, Reference)> {
    let yaw_oscillation =
        YawConfig::Oscillation { centre_yaw_rad: 0.2, amplitude_rad: 0.6, period_s: 1.7, phase_rad: 0.4 };
    let yaw_rate = YawConfig::ConstantRate { initial_yaw_rad: -1.0, yaw_rate_rad_s: 1.3 };
    let waypoint = |time_s, position_world_m, yaw_rad| WaypointConfig { time_s, position_world_m, yaw_rad };
    let waypoints = |profile| WaypointsConfig {
        waypoints: vec![
            waypoint(0.5, [0.0, 0.0, 1.0], 0.0),
            waypoint(1.7, [1.0, -0.5, 1.4], 1.2),
            waypoint(2.4, [1.2, 0.8, 1.1], -0.4),
            waypoint(4.0, [0.0, 0.0, 1.0], 3.5),
        ],
        profile,
        start_s: 0.3,
        stop_s: None,
    };
    vec![
        (
            "hover with ramped yaw oscillation",
            build(vec![TrajectoryConfig::Hover(HoverConfig {
                yaw: yaw_oscillation.clone(),
                start_s: 0.5,
                stop_s: Some(4.5),
                ramp_s: 1.2,
                ramp_out_s: 0.8,
                ..HoverConfig::new([0.1, 0.2, 1.0])
            })]),
        ),
        (
            "hover with ramped constant yaw rate",
            build(vec![TrajectoryConfig::Hover(HoverConfig {
                yaw: yaw_rate.clone(),
                stop_s: Some(4.0),
                ramp_s: 1.0,
                ramp_out_s: 1.5,
                ..HoverConfig::new([0.0, 0.0, 1.0])
            })]),
        ),
        (
            "minimum-snap step with yaw step",
            build(vec![TrajectoryConfig::Step(StepConfig {
                to_yaw_rad: Some(1.0),
                rise_time_s: 1.3,
                ..StepConfig::new([0.0, 0.0, 1.0], [1.0, -2.0, 1.5], 0.7)
            })]),
        ),
        (
            "minimum-jerk step",
            build(vec![TrajectoryConfig::Step(StepConfig {
                rise_time_s: 0.9,
                profile: TransitionProfile::MinimumJerk,
                ..StepConfig::new([0.0, 0.0, 1.0], [0.5, 0.5, 0.5], 0.2)
            })]),
        ),
        (
            "ramped clockwise circle with yaw rate",
            build(vec![TrajectoryConfig::Circle(CircleConfig {
                clockwise: true,
                phase_rad: 0.3,
                yaw: yaw_rate,
                start_s: 0.4,
                stop_s: Some(6.4),
                ramp_s: 1.5,
                ramp_out_s: 2.0,
                ..CircleConfig::new([0.5, -0.5, 1.5], 1.2, 2.5)
            })]),
        ),
        ("circle without ramp", build(vec![TrajectoryConfig::Circle(CircleConfig::new([0.0, 0.0, 1.0], 0.8, 1.9))])),
        (
            "ramped lissajous with yaw oscillation",
            build(vec![TrajectoryConfig::Lissajous(LissajousConfig {
                centre_world_m: [0.0, 0.0, 1.5],
                amplitudes_m: [1.0, 0.7, 0.3],
                frequencies_hz: [0.4, 0.6, 0.9],
                phases_rad: [0.0, 1.0, -0.5],
                yaw: yaw_oscillation,
                start_s: 0.2,
                stop_s: Some(5.2),
                ramp_s: 1.0,
                ramp_out_s: 0.0,
            })]),
        ),
        (
            "ramped figure-8",
            build(vec![TrajectoryConfig::Figure8(Figure8Config {
                ramp_s: 2.0,
                ramp_out_s: 1.0,
                stop_s: Some(5.0),
                ..Figure8Config::new([0.0, 0.0, 1.0], 1.0, 0.5, 3.0)
            })]),
        ),
        ("minimum-snap waypoints", build(vec![TrajectoryConfig::Waypoints(waypoints(TransitionProfile::MinimumSnap))])),
        ("minimum-jerk waypoints", build(vec![TrajectoryConfig::Waypoints(waypoints(TransitionProfile::MinimumJerk))])),
        (
            "sequence hover → figure-8 → circle",
            build(vec![
                TrajectoryConfig::Hover(HoverConfig::new([0.0, 0.0, 1.0])),
                TrajectoryConfig::Figure8(Figure8Config {
                    start_s: 0.5,
                    stop_s: Some(3.5),
                    ramp_s: 1.0,
                    ramp_out_s: 1.0,
                    ..Figure8Config::new([0.0, 0.0, 1.0], 0.8, 0.4, 2.0)
                }),
                TrajectoryConfig::Circle(CircleConfig {
                    start_s: 3.5,
                    ramp_s: 1.0,
                    ..CircleConfig::new([0.0, 0.0, 1.0], 0.5, 1.5)
                }),
            ]),
        ),
    ]
}

/// Test times: 10 ms apart, offset by 3.71 ms so every knot (a multiple of 10 ms) is at least 2.9 ms away.
fn grid() -> impl Iterator<Item = f64> {
    (0..800).map(|k| -0.5 + 0.003_71 + 0.01 * f64::from(k))
}

fn central<T>(f: impl Fn(f64) -> T, t: f64, h: f64) -> T
where
    T: std::ops::Sub<Output = T> + std::ops::Div<f64, Output = T>,
{
    (f(t + h) - f(t - h)) / (2.0 * h)
}

fn second<T>(f: impl Fn(f64) -> T, t: f64, h: f64) -> T
where
    T: std::ops::Sub<Output = T>
        + std::ops::Add<Output = T>
        + std::ops::Div<f64, Output = T>
        + std::ops::Mul<f64, Output = T>,
{
    (f(t + h) + f(t - h) - f(t) * 2.0) / (h * h)
}

/// Worst ratio, over the grid, of the error of `d/dt value ≈ derivative` (central difference at step `H`) to its
/// tolerance `2·(h²/6)·max|value‴| + 8ε·max|value|/h` (truncation with a factor 2 margin, plus round-off), where
/// `third(t)` estimates `value‴` at `t`. At most 1 when the derivative is right.
fn worst_error_ratio(
    value: impl Fn(f64) -> Vector3<f64> + Copy,
    derivative: impl Fn(f64) -> Vector3<f64>,
    third: impl Fn(f64) -> Vector3<f64>,
) -> (f64, f64) {
    let bound_third = grid().map(|t| third(t).amax()).fold(0.0, f64::max);
    let bound_value = grid().map(|t| value(t).amax()).fold(0.0, f64::max);
    let tolerance = 2.0 * H * H / 6.0 * bound_third + 8.0 * f64::EPSILON * bound_value / H;
    grid()
        .map(|t| ((central(value, t, H) - derivative(t)).amax() / tolerance, t))
        .fold((0.0, f64::NAN), |worst, this| if this.0 > worst.0 { this } else { worst })
}

fn check_pair(
    name: &str,
    what: &str,
    value: impl Fn(f64) -> Vector3<f64> + Copy,
    derivative: impl Fn(f64) -> Vector3<f64>,
    third: impl Fn(f64) -> Vector3<f64>,
) {
    let (ratio, t) = worst_error_ratio(value, derivative, third);
    assert!(ratio <= 1.0, "{name}: {what} at t = {t}: error is {ratio:.3e} × the tolerance");
}

fn yaw3(point: ReferencePoint) -> Vector3<f64> {
    Vector3::new(point.yaw_rad, point.yaw_rate_rad_s, point.yaw_acceleration_rad_s2)
}

#[test]
fn derivatives_are_consistent_for_every_kind() {
    for (name, reference) in every_kind() {
        let r = &reference;
        let p = |t| r.sample(t).position_world_m;
        let v = |t| r.sample(t).velocity_world_m_s;
        let a = |t| r.sample(t).acceleration_world_m_s2;
        let j = |t| r.sample(t).jerk_world_m_s3;
        check_pair(name, "position → velocity", p, v, j);
        check_pair(name, "velocity → acceleration", v, a, |t| central(j, t, H_BOUND));
        check_pair(name, "acceleration → jerk", a, j, |t| second(j, t, H_BOUND));
        // Yaw as a vector (ψ, ψ̇, ψ̈) so one check covers both levels: d/dt (ψ, ψ̇) = (ψ̇, ψ̈).
        let yaw = |t| {
            let y = yaw3(r.sample(t));
            Vector3::new(y[0], y[1], 0.0)
        };
        let yaw_derivative = |t| {
            let y = yaw3(r.sample(t));
            Vector3::new(y[1], y[2], 0.0)
        };
        let yaw_acceleration = |t| Vector3::new(r.sample(t).yaw_acceleration_rad_s2, 0.0, 0.0);
        check_pair(name, "yaw → yaw rate → yaw acceleration", yaw, yaw_derivative, |t| {
            let first = central(yaw_acceleration, t, H_BOUND);
            let second_ = second(yaw_acceleration, t, H_BOUND);
            Vector3::new(first[0], second_[0], 0.0)
        });
    }
}

#[test]
fn a_wrong_derivative_is_caught() {
    // Guard against a vacuous check: velocity off by 0.1 % fails the position → velocity check by far.
    let reference = build(vec![TrajectoryConfig::Circle(CircleConfig::new([0.0, 0.0, 1.0], 1.0, 2.0))]);
    let (ratio, _) = worst_error_ratio(
        |t| reference.sample(t).position_world_m,
        |t| reference.sample(t).velocity_world_m_s * 1.001,
        |t| reference.sample(t).jerk_world_m_s3,
    );
    assert!(ratio > 1e3, "ratio {ratio}");
}

#[test]
fn circle_keeps_its_radius_closes_after_its_period_and_flies_at_two_pi_r_over_t() {
    let config =
        CircleConfig { start_s: 1.0, ramp_s: 2.0, phase_rad: 0.7, ..CircleConfig::new([1.0, 2.0, 1.5], 1.3, 4.0) };
    let reference = build(vec![TrajectoryConfig::Circle(config.clone())]);
    let centre = Vector3::new(1.0, 2.0, 1.5);
    let omega = std::f64::consts::TAU / 4.0;
    for k in 0..400 {
        let t = 3.0 + 0.0237 * f64::from(k); // after the ramp
        let point = reference.sample(t);
        let offset = point.position_world_m - centre;
        assert_relative_eq!(offset.z, 0.0);
        assert_relative_eq!(offset.norm(), 1.3, epsilon = 1e-12);
        assert_relative_eq!(point.velocity_world_m_s.norm(), config.speed_m_s(), epsilon = 1e-12);
        assert_relative_eq!(point.acceleration_world_m_s2.norm(), 1.3 * omega * omega, epsilon = 1e-12);
        assert_relative_eq!(point.jerk_world_m_s3.norm(), 1.3 * omega * omega * omega, epsilon = 1e-12);
        // Velocity is tangent, counter-clockwise: (offset × velocity) along +z.
        assert!(offset.cross(&point.velocity_world_m_s).z > 0.0);
        assert_relative_eq!(reference.sample(t + 4.0).position_world_m, point.position_world_m, epsilon = 1e-12);
    }
    // The ramp starts at the centre, at rest.
    assert_eq!(reference.sample(1.0), ReferencePoint::at_rest(centre, 0.0));
    // Peak speed over the flight is the circle speed (the ramp does not overshoot it here).
    assert_relative_eq!(reference.peak_speed_m_s(20.0), config.speed_m_s(), epsilon = 1e-9);
}

#[test]
fn figure8_peaks_at_its_configured_speed() {
    let config = Figure8Config::new([0.0, 0.0, 1.0], 1.5, 0.6, 6.0);
    let omega = std::f64::consts::TAU / 6.0;
    let expected = omega * (1.5_f64 * 1.5 + 4.0 * 0.6 * 0.6).sqrt();
    assert_relative_eq!(config.peak_speed_m_s(), expected, epsilon = 1e-12);
    assert_relative_eq!(config.to_lissajous().speed_bound_m_s(), expected, epsilon = 1e-12);
    let reference = build(vec![TrajectoryConfig::Figure8(config)]);
    assert_relative_eq!(reference.peak_speed_m_s(12.0), expected, epsilon = 1e-12);
    // It is a figure-8: back at the centre every half period, x reaches ±A_x at T/4, y reaches A_y at T/8.
    let centre = Vector3::new(0.0, 0.0, 1.0);
    for t in [3.0, 6.0, 9.0] {
        assert_relative_eq!(reference.sample(t).position_world_m, centre, epsilon = 1e-12);
    }
    assert_relative_eq!(reference.sample(1.5).position_world_m.x, 1.5, epsilon = 1e-12);
    assert_relative_eq!(reference.sample(4.5).position_world_m.x, -1.5, epsilon = 1e-12);
    assert_relative_eq!(reference.sample(0.75).position_world_m.y, 0.6, epsilon = 1e-12);
    assert_relative_eq!(reference.sample(2.25).position_world_m.y, -0.6, epsilon = 1e-12);
}

#[test]
fn smoothed_step_reaches_its_target_after_its_rise_time_with_the_profile_peak_speed() {
    let step = StepConfig { rise_time_s: 2.0, ..StepConfig::new([0.0, 0.0, 1.0], [3.0, 0.0, 1.0], 1.0) };
    let reference = build(vec![TrajectoryConfig::Step(step)]);
    assert_eq!(reference.sample(0.5), ReferencePoint::at_rest(Vector3::new(0.0, 0.0, 1.0), 0.0));
    assert_eq!(reference.sample(3.0), ReferencePoint::at_rest(Vector3::new(3.0, 0.0, 1.0), 0.0));
    assert_relative_eq!(reference.sample(2.0).position_world_m, Vector3::new(1.5, 0.0, 1.0), epsilon = 1e-12);
    assert_relative_eq!(reference.peak_speed_m_s(5.0), 2.1875 * 3.0 / 2.0, epsilon = 1e-12);
}

#[test]
fn waypoints_are_passed_at_their_times_at_rest_and_the_motion_is_continuous() {
    let waypoints = [
        (0.0, [0.0, 0.0, 1.0], 0.0),
        (2.0, [1.0, 0.0, 1.5], 1.0),
        (3.5, [1.0, 1.0, 1.0], 4.0),
        (6.0, [0.0, 0.0, 1.0], 0.0),
    ];
    for profile in [TransitionProfile::MinimumJerk, TransitionProfile::MinimumSnap] {
        let config = WaypointsConfig {
            waypoints: waypoints
                .iter()
                .map(|&(time_s, position_world_m, yaw_rad)| WaypointConfig { time_s, position_world_m, yaw_rad })
                .collect(),
            profile,
            start_s: 1.0,
            stop_s: None,
        };
        let reference = build(vec![TrajectoryConfig::Waypoints(config)]);
        for &(time_s, position, yaw) in &waypoints {
            let t = 1.0 + time_s;
            let point = reference.sample(t);
            assert_eq!(point, ReferencePoint::at_rest(Vector3::from(position), yaw), "{profile:?} at {t}");
            // Continuity through the waypoint: the neighbouring points are close and slow.
            for side in [-1e-6, 1e-6] {
                let near = reference.sample(t + side);
                assert!((near.position_world_m - point.position_world_m).amax() < 1e-9);
                assert!(near.velocity_world_m_s.amax() < 1e-6);
                assert!(near.acceleration_world_m_s2.amax() < 1e-3);
                if profile == TransitionProfile::MinimumSnap {
                    assert!(near.jerk_world_m_s3.amax() < 1e-3);
                }
            }
        }
        // Held after the last.
        assert_eq!(reference.sample(100.0), ReferencePoint::at_rest(Vector3::new(0.0, 0.0, 1.0), 0.0));
    }
}

#[test]
fn ramps_start_and_end_at_rest_so_window_edges_are_continuous() {
    let figure8 = Figure8Config {
        yaw: YawConfig::Oscillation { centre_yaw_rad: 0.0, amplitude_rad: 0.5, period_s: 2.0, phase_rad: 1.0 },
        start_s: 2.0,
        stop_s: Some(12.0),
        ramp_s: 3.0,
        ramp_out_s: 3.0,
        ..Figure8Config::new([0.0, 0.0, 1.0], 1.0, 0.5, 4.0)
    };
    let reference = build(vec![
        TrajectoryConfig::Hover(HoverConfig { stop_s: Some(2.0), ..HoverConfig::new([0.0, 0.0, 1.0]) }),
        TrajectoryConfig::Figure8(figure8),
        TrajectoryConfig::Hover(HoverConfig { start_s: 12.0, ..HoverConfig::new([0.0, 0.0, 1.0]) }),
    ]);
    for edge in [2.0, 12.0] {
        for side in [-1e-6, 0.0, 1e-6] {
            let point = reference.sample(edge + side);
            assert!((point.position_world_m - Vector3::new(0.0, 0.0, 1.0)).amax() < 1e-9, "at {edge}{side:+}");
            assert!(point.velocity_world_m_s.amax() < 1e-9);
            assert!(point.acceleration_world_m_s2.amax() < 1e-6);
            assert!(point.jerk_world_m_s3.amax() < 1e-3);
            assert!(point.yaw_rad.abs() < 1e-9 && point.yaw_rate_rad_s.abs() < 1e-9);
        }
    }
}
