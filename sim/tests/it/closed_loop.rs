//! Closed-loop flight with the geometric controller, rotors and motor lag, the controller fed the true state:
//! it settles from a 1 m offset, tracks a figure-8 flown at over 1 m/s, and the same flight twice is identical
//! bit for bit.

#![allow(clippy::unwrap_used, reason = "integration test: a panic is the failure report")]

use nalgebra::{Vector3, Vector4};
use quadest_sim::controller::Setpoint;
use quadest_sim::rig::{Rig, RigConfig, nav_from_truth};
use quadest_sim::state::RigidState;
use quadest_sim::world::{InitialState, World, WorldConfig};

/// Figure-8 (1:2 Lissajous) of half-width `amplitude_m` at angular rate `omega_rad_s`, at 2 m altitude.
fn figure8(t: f64, amplitude_m: f64, omega_rad_s: f64) -> Setpoint {
    let (a, w) = (amplitude_m, omega_rad_s);
    Setpoint {
        position_world_m: Vector3::new(a * (w * t).sin(), 0.5 * a * (2.0 * w * t).sin(), 2.0),
        velocity_world_m_s: Vector3::new(a * w * (w * t).cos(), a * w * (2.0 * w * t).cos(), 0.0),
        acceleration_world_m_s2: Vector3::new(-a * w * w * (w * t).sin(), -2.0 * a * w * w * (2.0 * w * t).sin(), 0.0),
        jerk_world_m_s3: Vector3::new(-a * w.powi(3) * (w * t).cos(), -4.0 * a * w.powi(3) * (2.0 * w * t).cos(), 0.0),
        yaw_rad: 0.0,
        yaw_rate_rad_s: 0.0,
    }
}

fn fly(duration_s: f64, start: Vector3<f64>, reference: impl Fn(f64) -> Setpoint) -> Vec<(Setpoint, RigidState)> {
    let mut world = World::new(WorldConfig::default()).unwrap();
    let mut config = RigConfig::table1();
    config.initial = InitialState::at_rest(start);
    config.start_in_hover = true;
    let mut rig = Rig::new(&mut world, &config, Vector3::zeros()).unwrap();
    let steps = (duration_s / world.dt_s()).round() as usize;
    let mut history = Vec::with_capacity(steps);
    for _ in 0..steps {
        let t = world.time_s();
        let setpoint = reference(t);
        let nav = nav_from_truth(world.state(rig.id()).unwrap());
        rig.command(&mut world, &nav, &setpoint, &Vector4::zeros(), &Vector3::zeros()).unwrap();
        world.step();
        history.push((setpoint, *world.state(rig.id()).unwrap()));
    }
    history
}

#[test]
fn settles_from_a_one_metre_offset() {
    let target = Vector3::new(0.0, 0.0, 2.0);
    let history = fly(6.0, Vector3::new(1.0, 0.0, 2.0), |_| Setpoint::hold(target));
    for t in [1.0, 2.0, 3.0, 4.0, 5.0, 6.0] {
        let s = history.iter().find(|(_, s)| s.time_s >= t).unwrap().1;
        println!("t = {t} s: error {:.4} m", (s.position_world_m - target).norm());
    }
    // Within 1 cm after 4 s (a critically damped 2 rad/s position loop settles to 2 % in about 3 s) and held.
    let worst_after_4s = history
        .iter()
        .filter(|(_, s)| s.time_s >= 4.0)
        .map(|(_, s)| (s.position_world_m - target).norm())
        .fold(0.0_f64, f64::max);
    assert!(worst_after_4s < 0.01, "up to {worst_after_4s} m off after 4 s");
    // No large overshoot on the way: a well-damped loop stays on its side of the target.
    let overshoot = history.iter().map(|(_, s)| -s.position_world_m.x).fold(0.0_f64, f64::max);
    assert!(overshoot < 0.1, "overshoot {overshoot} m");
}

#[test]
fn tracks_a_figure8_above_one_metre_per_second() {
    let (amplitude, omega) = (2.0, 0.7);
    let period_s = std::f64::consts::TAU / omega;
    let history = fly(3.0 * period_s, Vector3::new(0.0, 0.0, 2.0), |t| figure8(t, amplitude, omega));
    // After one period of settling, over two periods:
    let tracked: Vec<_> = history.iter().filter(|(_, s)| s.time_s > period_s).collect();
    let mean_speed = tracked.iter().map(|(_, s)| s.velocity_world_m_s.norm()).sum::<f64>() / tracked.len() as f64;
    let rms = (tracked.iter().map(|(sp, s)| (s.position_world_m - sp.position_world_m).norm_squared()).sum::<f64>()
        / tracked.len() as f64)
        .sqrt();
    println!("figure-8: mean speed {mean_speed:.3} m/s, RMS position error {:.2} mm", rms * 1e3);
    assert!(mean_speed >= 1.0, "mean speed only {mean_speed} m/s");
    assert!(rms < 0.05, "RMS position error {rms} m");
}

#[test]
fn same_flight_twice_is_bit_identical() {
    let run = || fly(3.0, Vector3::new(0.5, -0.5, 1.5), |t| figure8(t, 1.0, 1.0));
    let (a, b) = (run(), run());
    assert_eq!(a.len(), b.len());
    for ((_, x), (_, y)) in a.iter().zip(&b) {
        assert_eq!(x, y, "histories differ at t = {} s", x.time_s);
    }
}

/// The reference module's circle (and its ramp-in), flown by the controller: RMS error under 5 cm at 1.5 m/s.
#[test]
fn tracks_a_circle_from_the_reference_module() {
    use quadest_sim::trajectory::{CircleConfig, Reference, ReferenceConfig, TrajectoryConfig};
    let circle = CircleConfig { ramp_s: 3.0, ..CircleConfig::new([0.0, 0.0, 2.0], 1.5, 6.0) };
    let reference = Reference::new(&ReferenceConfig::single(TrajectoryConfig::Circle(circle))).unwrap();
    let to_setpoint = |t: f64| Setpoint::from(reference.sample(t));
    let start = reference.sample(0.0).position_world_m;
    let history = fly(15.0, start, to_setpoint);
    let tracked: Vec<_> = history.iter().filter(|(_, s)| s.time_s > 6.0).collect();
    let rms = (tracked.iter().map(|(sp, s)| (s.position_world_m - sp.position_world_m).norm_squared()).sum::<f64>()
        / tracked.len() as f64)
        .sqrt();
    let speed = tracked.iter().map(|(_, s)| s.velocity_world_m_s.norm()).sum::<f64>() / tracked.len() as f64;
    println!("circle: mean speed {speed:.3} m/s, RMS error {:.2} mm", rms * 1e3);
    assert!(speed > 1.4, "mean speed {speed}");
    assert!(rms < 0.05, "RMS position error {rms} m");
}
