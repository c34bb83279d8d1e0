//! Physics invariants of the rapier vehicle body, checked against the laws they must obey:
//! conservation of angular momentum of a torque-free body, hover balance (thrust m·g holds altitude, forces do not
//! accumulate across steps), and Euler's rotational equations with the a2…a7 of DESIGN.md §2.

#![allow(clippy::unwrap_used, reason = "integration test: a panic is the failure report")]

use approx::assert_relative_eq;
use nalgebra::{UnitQuaternion, Vector3};
use quadest_sim::vehicle::VehicleParams;
use quadest_sim::world::{InitialState, VehicleId, World, WorldConfig, Wrench};

fn asymmetric() -> VehicleParams {
    VehicleParams { inertia_kg_m2: [0.021, 0.033, 0.047], ..Default::default() }
}

fn world_without_ground(dt_s: f64) -> World {
    World::new(WorldConfig { dt_s, ground: false, ..Default::default() }).unwrap()
}

/// A torque-free asymmetric body tumbling about all three axes keeps its world-frame angular momentum.
#[test]
fn torque_free_body_conserves_angular_momentum() {
    for (name, params) in [("table1", VehicleParams::default()), ("asymmetric", asymmetric())] {
        let mut world =
            World::new(WorldConfig { dt_s: 0.001, gravity_m_s2: 0.0, ground: false, ..Default::default() }).unwrap();
        let initial = InitialState {
            angular_velocity_body_rad_s: Vector3::new(3.0, -2.0, 5.0),
            world_from_body: UnitQuaternion::from_euler_angles(0.2, -0.4, 1.0),
            ..InitialState::at_rest(Vector3::new(0.0, 0.0, 10.0))
        };
        let id = world.add_vehicle(&params, &initial, Vector3::zeros()).unwrap();
        let h0 = world.angular_momentum_world(id).unwrap();
        let j = params.inertia_vector_kg_m2();
        let energy = |w: &Vector3<f64>| 0.5 * w.dot(&j.component_mul(w));
        let e0 = energy(&initial.angular_velocity_body_rad_s);
        let mut worst = 0.0_f64;
        let mut worst_energy = 0.0_f64;
        for _ in 0..10_000 {
            world.step();
            let h = world.angular_momentum_world(id).unwrap();
            worst = worst.max((h - h0).norm() / h0.norm());
            let e = energy(&world.state(id).unwrap().angular_velocity_body_rad_s);
            worst_energy = worst_energy.max((e - e0).abs() / e0);
        }
        let reference = reference_attitude(&params, &initial, 10.0, 1e-4);
        let attitude_error_rad = world.state(id).unwrap().world_from_body.angle_to(&reference);
        println!(
            "{name}: over 10 s, worst relative drift of angular momentum {worst:.3e}, of kinetic energy \
             {worst_energy:.3e}; attitude error against RK4 at 0.1 ms {attitude_error_rad:.3e} rad"
        );
        assert!(worst < 1e-6, "{name}: angular momentum drifted by {worst:.3e} (relative)");
        // Measured 2.3e-7 (asymmetric body, |ω| = 6.2 rad/s); a secular drift or a first-order scheme would
        // exceed ten times that.
        assert!(worst_energy < 2e-6, "{name}: kinetic energy drifted by {worst_energy:.3e} (relative)");
        // Measured 9.4e-5 rad; rapier's own explicit gyroscopic treatment is off by more than 1e-3 here.
        assert!(attitude_error_rad < 1e-3, "{name}: attitude {attitude_error_rad} rad off the reference");
    }
}

/// Torque-free Euler equations and quaternion kinematics integrated by classical RK4 with step `h_s`.
fn reference_attitude(params: &VehicleParams, initial: &InitialState, t_s: f64, h_s: f64) -> UnitQuaternion<f64> {
    let j = params.inertia_vector_kg_m2();
    let wdot = |w: &Vector3<f64>| -w.cross(&j.component_mul(w)).component_div(&j);
    let qdot = |q: &nalgebra::Quaternion<f64>, w: &Vector3<f64>| q * nalgebra::Quaternion::from_imag(*w) * 0.5;
    let mut q = *initial.world_from_body.quaternion();
    let mut w = initial.angular_velocity_body_rad_s;
    for _ in 0..(t_s / h_s).round() as usize {
        let (k1w, k1q) = (wdot(&w), qdot(&q, &w));
        let (w2, q2) = (w + k1w * (h_s / 2.0), q + k1q * (h_s / 2.0));
        let (k2w, k2q) = (wdot(&w2), qdot(&q2, &w2));
        let (w3, q3) = (w + k2w * (h_s / 2.0), q + k2q * (h_s / 2.0));
        let (k3w, k3q) = (wdot(&w3), qdot(&q3, &w3));
        let (w4, q4) = (w + k3w * h_s, q + k3q * h_s);
        let (k4w, k4q) = (wdot(&w4), qdot(&q4, &w4));
        w += (k1w + k2w * 2.0 + k3w * 2.0 + k4w) * (h_s / 6.0);
        q += (k1q + k2q * 2.0 + k3q * 2.0 + k4q) * (h_s / 6.0);
        q = q.normalize();
    }
    UnitQuaternion::from_quaternion(q)
}

/// Thrust m·g along body z holds a level vehicle's altitude; the same wrench applied for 5 s does not build up.
#[test]
fn open_loop_hover_holds_altitude() {
    let params = VehicleParams::default();
    let mut world =
        World::new(WorldConfig { dt_s: 0.001, gravity_m_s2: 9.8, ground: true, ..Default::default() }).unwrap();
    let id = world.add_vehicle(&params, &InitialState::at_rest(Vector3::new(0.0, 0.0, 2.0)), Vector3::zeros()).unwrap();
    let hover = Wrench { force_body_n: Vector3::new(0.0, 0.0, params.mass_kg * 9.8), ..Default::default() };
    for _ in 0..5_000 {
        world.set_wrench(id, hover).unwrap();
        world.step();
    }
    let z = world.state(id).unwrap().position_world_m.z;
    assert!((z - 2.0).abs() < 1e-3, "altitude drifted to {z} m");
    // If rapier accumulated user forces, setting the wrench once per step would double it after one step.
    let a = world.state(id).unwrap().acceleration_world_m_s2;
    assert!(a.norm() < 1e-9, "residual acceleration {a:?}");
}

/// Applied torques produce the body angular accelerations of Euler's equations, ṗ = a2 U2 + a3 q r etc.
#[test]
fn torques_follow_eulers_equations_with_a2_to_a7() {
    for params in [VehicleParams::default(), asymmetric()] {
        let a = params.model_params();
        let l = params.arm_length_m;
        let mut world = world_without_ground(0.001);
        let initial = InitialState {
            angular_velocity_body_rad_s: Vector3::new(1.2, -0.8, 2.0),
            world_from_body: UnitQuaternion::from_euler_angles(0.1, 0.2, 0.3),
            ..InitialState::at_rest(Vector3::zeros())
        };
        let id: VehicleId = world.add_vehicle(&params, &initial, Vector3::zeros()).unwrap();
        let (u2, u3, u4) = (0.05, -0.03, 0.004);
        for _ in 0..200 {
            world
                .set_wrench(id, Wrench { torque_body_nm: Vector3::new(l * u2, l * u3, u4), ..Default::default() })
                .unwrap();
            let before = *world.state(id).unwrap();
            world.step();
            let after = world.state(id).unwrap();
            // Evaluate the right-hand side at the midpoint of the step (the step's angular acceleration is a
            // difference quotient, second-order accurate at the midpoint).
            let w = 0.5 * (before.angular_velocity_body_rad_s + after.angular_velocity_body_rad_s);
            let (p, q, r) = (w.x, w.y, w.z);
            let expected = Vector3::new(a[1] * u2 + a[2] * q * r, a[3] * u3 + a[4] * p * r, a[5] * u4 + a[6] * p * q);
            assert_relative_eq!(after.angular_acceleration_body_rad_s2, expected, max_relative = 1e-3);
        }
    }
}
