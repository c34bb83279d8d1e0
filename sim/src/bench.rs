//! Reference workloads for benchmarks (`cargo bench`, `quadest bench`): a bare rapier world to compare against.

use rapier3d::prelude::{MassProperties, PhysicsWorld, RigidBodyBuilder};

/// `n` free dynamic bodies (mass and inertia of the Table 1 vehicle, no colliders) in one bare rapier world at
/// 1 kHz, each pushed by a constant force every step: the physics floor a vehicle step is compared with.
pub struct BareRapier {
    world: PhysicsWorld,
    bodies: Vec<rapier3d::prelude::RigidBodyHandle>,
}

impl BareRapier {
    /// A world with `n` bodies.
    pub fn new(n: usize) -> Self {
        let mut world = PhysicsWorld::new();
        world.gravity = rapier3d::math::Vector::new(0.0, 0.0, -9.81);
        world.integration_parameters.dt = 0.001;
        let bodies = (0..n)
            .map(|i| {
                let body = RigidBodyBuilder::dynamic()
                    .translation(rapier3d::math::Vector::new(i as f64 * 100.0, 0.0, 1.0))
                    .additional_mass_properties(MassProperties::new(
                        rapier3d::math::Vector::ZERO,
                        0.25,
                        rapier3d::math::Vector::new(0.033, 0.033, 0.061),
                    ))
                    .can_sleep(false)
                    .build();
                world.bodies.insert(body)
            })
            .collect();
        Self { world, bodies }
    }

    /// One physics step of every body (forces reset and re-applied, as a vehicle step does).
    pub fn step(&mut self) {
        for h in &self.bodies {
            if let Some(b) = self.world.bodies.get_mut(*h) {
                b.reset_forces(false);
                b.add_force(rapier3d::math::Vector::new(0.0, 0.0, 0.25 * 9.81), false);
            }
        }
        self.world.step();
    }
}
