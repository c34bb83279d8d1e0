//! Cost of one vehicle step, side by side with a bare rapier step in the same run:
//! - `rapier_bare`: one dynamic body, no collider, one `PhysicsWorld::step` (the floor);
//! - `rapier_with_ground`: the same body with its contact box over a ground box, in flight (what a vehicle costs
//!   rapier);
//! - `world_step`: quadest's `World::step` (momentum-form rotation, state extraction);
//! - `closed_loop_step`: controller + rotors + `World::step` (the target: ≤ 1.3× the bare step);
//! - `flight_10s`: a 10 s closed-loop figure-8 at 1 kHz (10,000 steps), for the real-time factor.

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Vector3, Vector4};
use quadest_sim::controller::Setpoint;
use quadest_sim::rig::{Rig, RigConfig, nav_from_truth};
use quadest_sim::world::{InitialState, World, WorldConfig};
use rapier3d::prelude::*;
use std::hint::black_box;

fn bare_rapier(with_ground: bool) -> (PhysicsWorld, RigidBodyHandle) {
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::new(0.0, 0.0, -9.81);
    world.integration_parameters.dt = 0.001;
    if with_ground {
        world.colliders.insert(ColliderBuilder::cuboid(1.0e6, 1.0e6, 1.0).translation(Vector::new(0.0, 0.0, -1.0)));
    }
    let body = RigidBodyBuilder::dynamic()
        .translation(Vector::new(0.0, 0.0, 1.0))
        .additional_mass_properties(MassProperties::new(Vector::ZERO, 0.25, Vector::new(0.033, 0.033, 0.061)))
        .can_sleep(false)
        .build();
    let handle = world.bodies.insert(body);
    if with_ground {
        let collider = ColliderBuilder::cuboid(0.25, 0.25, 0.025).density(0.0);
        world.colliders.insert_with_parent(collider, handle, &mut world.bodies);
    }
    (world, handle)
}

fn figure8(t: f64) -> Setpoint {
    let (a, w) = (1.0_f64, 1.0_f64);
    Setpoint {
        position_world_m: Vector3::new(a * (w * t).sin(), 0.5 * a * (2.0 * w * t).sin(), 1.0),
        velocity_world_m_s: Vector3::new(a * w * (w * t).cos(), a * w * (2.0 * w * t).cos(), 0.0),
        acceleration_world_m_s2: Vector3::new(-a * w * w * (w * t).sin(), -2.0 * a * w * w * (2.0 * w * t).sin(), 0.0),
        jerk_world_m_s3: Vector3::new(-a * w.powi(3) * (w * t).cos(), -4.0 * a * w.powi(3) * (2.0 * w * t).cos(), 0.0),
        yaw_rad: 0.0,
        yaw_rate_rad_s: 0.0,
    }
}

fn new_rig() -> (World, Rig) {
    let mut world = World::new(WorldConfig::default()).expect("world");
    let mut config = RigConfig::table1();
    config.initial = InitialState::at_rest(Vector3::new(0.0, 0.0, 1.0));
    config.start_in_hover = true;
    let rig = Rig::new(&mut world, &config, Vector3::zeros()).expect("rig");
    (world, rig)
}

fn closed_loop_step(world: &mut World, rig: &mut Rig) {
    let t = world.time_s();
    let nav = nav_from_truth(world.state(rig.id()).expect("state"));
    rig.command(world, &nav, &figure8(t), &Vector4::zeros(), &Vector3::zeros()).expect("command");
    world.step();
}

fn benches(c: &mut Criterion) {
    let mut group = c.benchmark_group("vehicle_step");
    for (name, ground) in [("rapier_bare", false), ("rapier_with_ground", true)] {
        let (mut world, handle) = bare_rapier(ground);
        group.bench_function(name, |b| {
            b.iter(|| {
                if let Some(body) = world.bodies.get_mut(handle) {
                    body.reset_forces(false);
                    body.add_force(Vector::new(0.0, 0.0, 0.25 * 9.81), false);
                }
                world.step();
                black_box(world.bodies.get(handle).map(|b| b.translation()));
            })
        });
    }
    let (mut world, rig_for_world) = new_rig();
    group.bench_function("world_step", |b| {
        b.iter(|| {
            world.step();
            black_box(world.state(rig_for_world.id()).ok());
        })
    });
    let (mut world, mut rig) = new_rig();
    group.bench_function("closed_loop_step", |b| b.iter(|| closed_loop_step(&mut world, &mut rig)));
    group.finish();

    let mut group = c.benchmark_group("flight");
    group.sample_size(10);
    group.bench_function("flight_10s", |b| {
        b.iter(|| {
            let (mut world, mut rig) = new_rig();
            for _ in 0..10_000 {
                closed_loop_step(&mut world, &mut rig);
            }
            black_box(world.state(rig.id()).ok().map(|s| s.position_world_m));
        })
    });
    group.finish();
}

criterion_group!(flight, benches);
criterion_main!(flight);
