//! Cost of the sensor models per physics step, side by side with one bare rapier step in the same run:
//! - `rapier_bare_step`: one dynamic body in a `RigidBodySet`, no collider, default `IntegrationParameters` at
//!   dt = 1 ms, one `PhysicsPipeline::step` (the floor of one vehicle-step);
//! - `imu_step/*`: one `Mpu6050::step` at 1 kHz physics — datasheet (DLPF_CFG 3, 1 internal tick per step),
//!   datasheet at DLPF_CFG 0 (8 internal gyro ticks per step, read at 1 kHz), ideal;
//! - `mocap_step`: one `Mocap::step` at 1 kHz physics with 100 Hz frames (the per-step average);
//! - `mocap_frame`: one `Mocap::step` that captures a frame (frame rate = physics rate);
//! - `attitude_filter_update`: one Mahony update.
//!
//! Truth states are precomputed (a seeded, smoothly moving body) so the benchmarks time the models only.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{UnitQuaternion, Vector3};
use quadest_sim::attitude_filter::{AttitudeFilter, AttitudeFilterConfig};
use quadest_sim::mocap::{Mocap, MocapConfig};
use quadest_sim::mpu6050::{ImuSample, Mpu6050, Mpu6050Config};
use quadest_sim::state::RigidState;
use rapier3d::prelude::*;

const PHYSICS_HZ: f64 = 1000.0;
const G: f64 = 9.81;

fn states() -> Vec<RigidState> {
    (0..4096)
        .map(|k| {
            let t = f64::from(k) / PHYSICS_HZ;
            let mut s = RigidState::at_rest(t, Vector3::new(t.sin(), t.cos(), 1.0));
            s.acceleration_world_m_s2 = Vector3::new(-t.sin(), -t.cos(), 0.1 * (3.0 * t).sin());
            s.world_from_body = UnitQuaternion::from_euler_angles(0.05 * t.sin(), 0.04 * t.cos(), 0.3 * t);
            s.angular_velocity_body_rad_s = Vector3::new(0.05 * t.cos(), -0.04 * t.sin(), 0.3);
            s
        })
        .collect()
}

fn bench_rapier(c: &mut Criterion) {
    let mut bodies = RigidBodySet::new();
    let mut colliders = ColliderSet::new();
    let body = RigidBodyBuilder::dynamic()
        .translation(Vector::new(0.0, 0.0, 1.0))
        .additional_mass_properties(MassProperties::new(Vector::ZERO, 0.25, Vector::new(0.033, 0.033, 0.061)))
        .can_sleep(false)
        .build();
    bodies.insert(body);
    let integration_parameters = IntegrationParameters { dt: 0.001, ..IntegrationParameters::default() };
    let mut pipeline = PhysicsPipeline::new();
    let mut islands = IslandManager::new();
    let mut broad_phase = BroadPhaseBvh::new();
    let mut narrow_phase = NarrowPhase::new();
    let mut impulse_joints = ImpulseJointSet::new();
    let mut multibody_joints = MultibodyJointSet::new();
    let mut soft_bodies = SoftBodySet::new();
    let mut ccd = CCDSolver::new();
    let gravity = Vector::new(0.0, 0.0, -G);
    c.bench_function("rapier_bare_step", |b| {
        b.iter(|| {
            pipeline.step(
                gravity,
                &integration_parameters,
                &mut islands,
                &mut broad_phase,
                &mut narrow_phase,
                &mut bodies,
                &mut colliders,
                &mut impulse_joints,
                &mut multibody_joints,
                &mut soft_bodies,
                &mut ccd,
                &(),
                &(),
            );
        });
    });
    black_box(&bodies);
}

fn bench_imu(c: &mut Criterion) {
    let states = states();
    let mut group = c.benchmark_group("imu_step");
    for (name, cfg) in [
        ("datasheet_dlpf3", Mpu6050Config::datasheet()),
        ("datasheet_dlpf0_8khz", Mpu6050Config::datasheet().with_dlpf_cfg(0).with_smplrt_div(7)),
        ("ideal", Mpu6050Config::ideal()),
    ] {
        let Ok(mut imu) = Mpu6050::new(&cfg, PHYSICS_HZ, 1) else { continue };
        let mut k = 0_usize;
        let mut time_s = 0.0;
        group.bench_function(name, |b| {
            b.iter(|| {
                let mut s = states[k % states.len()];
                time_s += 1.0 / PHYSICS_HZ;
                s.time_s = time_s;
                k += 1;
                black_box(imu.step(black_box(&s), G))
            });
        });
    }
    group.finish();
}

fn bench_mocap(c: &mut Criterion) {
    let states = states();
    for (name, rate_hz) in [("mocap_step", 100.0), ("mocap_frame", PHYSICS_HZ)] {
        let cfg = MocapConfig { rate_hz, ..MocapConfig::default() };
        let Ok(mut mocap) = Mocap::new(&cfg, PHYSICS_HZ, 1) else { continue };
        let mut k = 0_usize;
        let mut time_s = 0.0;
        c.bench_function(name, |b| {
            b.iter(|| {
                let mut s = states[k % states.len()];
                time_s += 1.0 / PHYSICS_HZ;
                s.time_s = time_s;
                k += 1;
                black_box(mocap.step(black_box(&s)))
            });
        });
    }
}

fn bench_attitude(c: &mut Criterion) {
    let Ok(mut imu) = Mpu6050::new(&Mpu6050Config::datasheet(), PHYSICS_HZ, 2) else { return };
    let samples: Vec<ImuSample> = states().iter().filter_map(|s| imu.step(s, G)).collect();
    let Ok(mut filter) = AttitudeFilter::new(&AttitudeFilterConfig::default(), UnitQuaternion::identity(), G) else {
        return;
    };
    let mut k = 0_usize;
    let mut time_s = 0.0;
    c.bench_function("attitude_filter_update", |b| {
        b.iter(|| {
            let mut s = samples[k % samples.len()];
            time_s += 1.0 / PHYSICS_HZ;
            s.time_s = time_s;
            k += 1;
            black_box(filter.update(black_box(&s)))
        });
    });
}

criterion_group!(benches, bench_rapier, bench_imu, bench_mocap, bench_attitude);
criterion_main!(benches);
