//! The rapier world: a ground and any number of quadrotor bodies that never interact with one another.
//!
//! Each vehicle is one dynamic rigid body whose mass and principal inertia come only from
//! `additional_mass_properties` (its contact box has zero density), with sleeping off and fast rotation allowed.
//!
//! **Rotational dynamics.** rapier 0.36 treats gyroscopic forces with one explicit, norm-capped correction per
//! substep; measured here it lets a tumbling torque-free body's world angular momentum drift by 5.4e-4 (relative)
//! in 10 s at 1 kHz — too much for a testbench whose parameters a3, a5, a7 *are* the gyroscopic terms. So the
//! gyroscopic coupling is supplied here instead, in momentum form (see `docs/physics.md`): each vehicle carries
//! its world angular momentum `L`, advanced exactly by the applied torque (`L += τ_world dt`); before each step
//! rapier is handed the angular velocity at the step's midpoint attitude, `ω = R_mid J⁻¹ R_midᵀ L_mid`
//! (fixed-point iterated), with rapier's own gyroscopic term off, and rapier integrates the attitude and the
//! contacts with it. The reported body rate is `J⁻¹ Rᵀ L`. Torque-free momentum is then conserved to round-off and
//! the attitude is second-order accurate; contact impulses computed by rapier are folded back into `L`. Forces and torques are reset and re-applied every step (rapier keeps user forces
//! otherwise). Vehicles collide with the ground (collision group 1 against group 2) but never with each other, so
//! Monte Carlo can batch many runs into one world. Each vehicle may be given its own origin in the world
//! (`origin_world_m`): all positions a caller sees are relative to that origin, so batched vehicles can be spread
//! apart for the broad phase without the caller knowing.

use nalgebra::{UnitQuaternion, Vector3};
use rapier3d::prelude::{
    ColliderBuilder, Group, InteractionGroups, InteractionTestMode, MassProperties, PhysicsWorld, RigidBodyBuilder,
    RigidBodyHandle,
};

use crate::convert::{from_rapier_rot, from_rapier_vec, to_rapier_rot, to_rapier_vec};
use crate::state::RigidState;
use crate::vehicle::{VehicleError, VehicleParams};

/// Settings of the physics world. Defaults: 1 kHz, g = 9.81 m/s², ground at z = 0.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldConfig {
    /// Physics step [s]. Default 0.001 (1 kHz).
    pub dt_s: f64,
    /// Gravitational acceleration magnitude [m/s²], acting along −z of the world. Default 9.81.
    pub gravity_m_s2: f64,
    /// Whether a ground plane (z = 0) exists. Default true.
    pub ground: bool,
    /// Solver iterations (rapier substeps) per step. Default 4 (rapier's default).
    pub solver_iterations: usize,
    /// Ground friction coefficient [–]. Default 0.8.
    pub ground_friction: f64,
}

impl Default for WorldConfig {
    fn default() -> Self {
        Self { dt_s: 0.001, gravity_m_s2: 9.81, ground: true, solver_iterations: 4, ground_friction: 0.8 }
    }
}

/// Why a world or vehicle could not be created or changed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WorldError {
    /// The physics step is not a positive finite number.
    #[error("physics step dt_s must be a positive finite number, got {0}")]
    InvalidStep(f64),
    /// Gravity is negative or not finite.
    #[error("gravity_m_s2 must be a finite number ≥ 0, got {0}")]
    InvalidGravity(f64),
    /// The vehicle is physically impossible.
    #[error(transparent)]
    Vehicle(#[from] VehicleError),
    /// No vehicle has this id.
    #[error("no vehicle with id {0}")]
    UnknownVehicle(usize),
}

/// Index of a vehicle in its [`World`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct VehicleId(pub usize);

/// Initial condition of a vehicle, relative to its origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InitialState {
    /// Position of the centre of mass [m] (world axes, relative to the vehicle's origin).
    pub position_m: Vector3<f64>,
    /// Linear velocity [m/s], world frame.
    pub velocity_world_m_s: Vector3<f64>,
    /// Attitude, `world_from_body`.
    pub world_from_body: UnitQuaternion<f64>,
    /// Angular velocity [rad/s], body frame.
    pub angular_velocity_body_rad_s: Vector3<f64>,
}

impl InitialState {
    /// At rest, level, at `position_m`.
    pub fn at_rest(position_m: Vector3<f64>) -> Self {
        Self {
            position_m,
            velocity_world_m_s: Vector3::zeros(),
            world_from_body: UnitQuaternion::identity(),
            angular_velocity_body_rad_s: Vector3::zeros(),
        }
    }
}

/// Wrench applied to one vehicle during the next step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Wrench {
    /// Force at the centre of mass in the body frame [N] (rotor thrust is `(0, 0, U1)`).
    pub force_body_n: Vector3<f64>,
    /// Torque about the centre of mass in the body frame [N·m].
    pub torque_body_n_m: Vector3<f64>,
    /// Additional force at the centre of mass in the world frame [N] (wind, disturbances).
    pub force_world_n: Vector3<f64>,
}

#[derive(Debug, Clone)]
struct Slot {
    body: RigidBodyHandle,
    origin_world_m: Vector3<f64>,
    params: VehicleParams,
    wrench: Wrench,
    state: RigidState,
    /// World angular momentum about the centre of mass [kg·m²/s].
    angular_momentum_world: Vector3<f64>,
    /// Angular velocity handed to rapier for the step in progress [rad/s], world frame.
    angvel_set_world: Vector3<f64>,
    /// Out of the simulation (see [`World::retire`]).
    retired: bool,
}

/// Angular velocity (world frame) of a body with principal inertia `inertia` (body axes), attitude
/// `world_from_body` and world angular momentum `h_world`: `R J⁻¹ Rᵀ L`.
fn angvel_from_momentum(
    world_from_body: &UnitQuaternion<f64>,
    inertia: &Vector3<f64>,
    h_world: &Vector3<f64>,
) -> Vector3<f64> {
    world_from_body * world_from_body.inverse_transform_vector(h_world).component_div(inertia)
}

/// Midpoint angular velocity for one step: the fixed point of `ω = R_mid J⁻¹ R_midᵀ L_mid` with
/// `R_mid = exp(ω dt/2) R`. Three iterations contract the error by (|ω| dt)³ — far below round-off at any
/// flyable rate and step.
fn midpoint_angvel(
    world_from_body: &UnitQuaternion<f64>,
    inertia: &Vector3<f64>,
    h_mid_world: &Vector3<f64>,
    dt: f64,
) -> Vector3<f64> {
    let mut omega = angvel_from_momentum(world_from_body, inertia, h_mid_world);
    for _ in 0..3 {
        let mid = UnitQuaternion::from_scaled_axis(omega * (0.5 * dt)) * world_from_body;
        omega = angvel_from_momentum(&mid, inertia, h_mid_world);
    }
    omega
}

/// A rapier world holding a ground plane and any number of independent vehicles.
pub struct World {
    physics: PhysicsWorld,
    config: WorldConfig,
    slots: Vec<Slot>,
    time_s: f64,
    steps: u64,
}

const VEHICLE_GROUP: Group = Group::GROUP_1;
const GROUND_GROUP: Group = Group::GROUP_2;

fn mass_properties(params: &VehicleParams) -> MassProperties {
    MassProperties::new(rapier3d::math::Vector::ZERO, params.mass_kg, to_rapier_vec(&params.inertia_vector_kg_m2()))
}

impl World {
    /// Creates an empty world (with a ground plane at z = 0 unless `config.ground` is false).
    pub fn new(config: WorldConfig) -> Result<Self, WorldError> {
        if !(config.dt_s.is_finite() && config.dt_s > 0.0) {
            return Err(WorldError::InvalidStep(config.dt_s));
        }
        if !(config.gravity_m_s2.is_finite() && config.gravity_m_s2 >= 0.0) {
            return Err(WorldError::InvalidGravity(config.gravity_m_s2));
        }
        let mut physics = PhysicsWorld::new();
        physics.gravity = to_rapier_vec(&Vector3::new(0.0, 0.0, -config.gravity_m_s2));
        physics.integration_parameters.dt = config.dt_s;
        physics.integration_parameters.num_solver_iterations = config.solver_iterations.max(1);
        if config.ground {
            // A thick box rather than a half-space: its top face is z = 0 and its AABB is finite.
            let half_thickness_m = 1.0;
            let ground = ColliderBuilder::cuboid(1.0e6, 1.0e6, half_thickness_m)
                .translation(rapier3d::math::Vector::new(0.0, 0.0, -half_thickness_m))
                .friction(config.ground_friction)
                .collision_groups(InteractionGroups::new(GROUND_GROUP, VEHICLE_GROUP, InteractionTestMode::And));
            physics.colliders.insert(ground);
        }
        Ok(Self { physics, config, slots: Vec::new(), time_s: 0.0, steps: 0 })
    }

    /// The world's configuration.
    pub fn config(&self) -> &WorldConfig {
        &self.config
    }

    /// Physics step [s].
    pub fn dt_s(&self) -> f64 {
        self.config.dt_s
    }

    /// Gravitational acceleration [m/s²].
    pub fn gravity_m_s2(&self) -> f64 {
        self.config.gravity_m_s2
    }

    /// Simulated time [s] (steps taken × dt, computed from the step count so it does not drift).
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Number of vehicles.
    pub fn len(&self) -> usize {
        self.slots.len()
    }

    /// True when the world holds no vehicle.
    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }

    /// Adds a vehicle whose positions are reported relative to `origin_world_m`.
    pub fn add_vehicle(
        &mut self,
        params: &VehicleParams,
        initial: &InitialState,
        origin_world_m: Vector3<f64>,
    ) -> Result<VehicleId, WorldError> {
        params.validate()?;
        let rotation = to_rapier_rot(&initial.world_from_body);
        let position_world = origin_world_m + initial.position_m;
        let angvel_world = initial.world_from_body * initial.angular_velocity_body_rad_s;
        let body = RigidBodyBuilder::dynamic()
            .pose(rapier3d::math::Pose::from_parts(to_rapier_vec(&position_world), rotation))
            .linvel(to_rapier_vec(&initial.velocity_world_m_s))
            .angvel(to_rapier_vec(&angvel_world))
            .additional_mass_properties(mass_properties(params))
            .can_sleep(false)
            .gyroscopic_forces_enabled(false)
            .allow_fast_rotation(true)
            .ccd_enabled(false)
            .build();
        let handle = self.physics.bodies.insert(body);
        // Contact box: spans the rotors horizontally, bottom face at the landing gear. Zero density: the body's
        // mass properties come from `additional_mass_properties` alone.
        let half_height_m = 0.5 * params.landing_gear_height_m;
        let half_span_m = params.arm_length_m;
        let collider = ColliderBuilder::cuboid(half_span_m, half_span_m, half_height_m)
            .translation(rapier3d::math::Vector::new(0.0, 0.0, -half_height_m))
            .density(0.0)
            .friction(self.config.ground_friction)
            .collision_groups(InteractionGroups::new(VEHICLE_GROUP, GROUND_GROUP, InteractionTestMode::And));
        self.physics.colliders.insert_with_parent(collider, handle, &mut self.physics.bodies);
        let state = RigidState {
            time_s: self.time_s,
            position_world_m: initial.position_m,
            velocity_world_m_s: initial.velocity_world_m_s,
            acceleration_world_m_s2: Vector3::zeros(),
            world_from_body: initial.world_from_body,
            angular_velocity_body_rad_s: initial.angular_velocity_body_rad_s,
            angular_acceleration_body_rad_s2: Vector3::zeros(),
        };
        let angular_momentum_world =
            initial.world_from_body * params.inertia_vector_kg_m2().component_mul(&initial.angular_velocity_body_rad_s);
        self.slots.push(Slot {
            body: handle,
            origin_world_m,
            params: params.clone(),
            wrench: Wrench::default(),
            state,
            angular_momentum_world,
            angvel_set_world: angvel_world,
            retired: false,
        });
        Ok(VehicleId(self.slots.len() - 1))
    }

    fn slot(&self, id: VehicleId) -> Result<&Slot, WorldError> {
        self.slots.get(id.0).ok_or(WorldError::UnknownVehicle(id.0))
    }

    /// True state of a vehicle after the last step.
    pub fn state(&self, id: VehicleId) -> Result<&RigidState, WorldError> {
        Ok(&self.slot(id)?.state)
    }

    /// Current physical parameters of a vehicle.
    pub fn params(&self, id: VehicleId) -> Result<&VehicleParams, WorldError> {
        Ok(&self.slot(id)?.params)
    }

    /// Takes a vehicle out of the simulation (a finished or crashed Monte Carlo run): its body no longer moves or
    /// costs a step, and its state stays as it was. Other vehicles are unaffected.
    pub fn retire(&mut self, id: VehicleId) -> Result<(), WorldError> {
        let slot = self.slots.get_mut(id.0).ok_or(WorldError::UnknownVehicle(id.0))?;
        if let Some(body) = self.physics.bodies.get_mut(slot.body) {
            body.set_enabled(false);
        }
        slot.retired = true;
        Ok(())
    }

    /// Sets the wrench applied during the next step (replaces the previous one).
    pub fn set_wrench(&mut self, id: VehicleId, wrench: Wrench) -> Result<(), WorldError> {
        let slot = self.slots.get_mut(id.0).ok_or(WorldError::UnknownVehicle(id.0))?;
        slot.wrench = wrench;
        Ok(())
    }

    /// Changes a vehicle's mass, inertia or arm length mid-flight (payload pick-up or drop, inertia change).
    /// The body keeps its velocity; truth a1…a7 follows from the new parameters.
    pub fn set_params(&mut self, id: VehicleId, params: &VehicleParams) -> Result<(), WorldError> {
        params.validate()?;
        let slot = self.slots.get_mut(id.0).ok_or(WorldError::UnknownVehicle(id.0))?;
        if let Some(body) = self.physics.bodies.get_mut(slot.body) {
            body.set_additional_mass_properties(mass_properties(params), true);
        }
        // An instantaneous inertia change keeps the body rates (the payload moves with the body).
        slot.angular_momentum_world = slot.state.world_from_body
            * params.inertia_vector_kg_m2().component_mul(&slot.state.angular_velocity_body_rad_s);
        slot.params = params.clone();
        Ok(())
    }

    /// Advances every vehicle by one physics step with the wrenches last set, then updates the true states
    /// (accelerations are the finite differences of rapier's velocities over the step, so they include contacts).
    pub fn step(&mut self) {
        let dt = self.config.dt_s;
        for slot in self.slots.iter_mut().filter(|s| !s.retired) {
            if let Some(body) = self.physics.bodies.get_mut(slot.body) {
                let world_from_body = slot.state.world_from_body;
                let w = &slot.wrench;
                let force_world = world_from_body * w.force_body_n + w.force_world_n;
                let torque_world = world_from_body * w.torque_body_n_m;
                let h_mid = slot.angular_momentum_world + torque_world * (0.5 * dt);
                let omega = midpoint_angvel(&world_from_body, &slot.params.inertia_vector_kg_m2(), &h_mid, dt);
                slot.angular_momentum_world += torque_world * dt;
                slot.angvel_set_world = omega;
                body.reset_forces(false);
                body.reset_torques(false);
                body.add_force(to_rapier_vec(&force_world), false);
                body.set_angvel(to_rapier_vec(&omega), false);
            }
        }
        self.physics.step();
        self.steps += 1;
        self.time_s = self.steps as f64 * dt;
        for slot in self.slots.iter_mut().filter(|s| !s.retired) {
            if let Some(body) = self.physics.bodies.get(slot.body) {
                let world_from_body = from_rapier_rot(*body.rotation());
                let inertia = slot.params.inertia_vector_kg_m2();
                // Whatever rapier changed in the angular velocity came from contact impulses: fold it into L
                // (through the world inertia at the new attitude).
                let contact_dw = from_rapier_vec(body.angvel()) - slot.angvel_set_world;
                if contact_dw != Vector3::zeros() {
                    let dw_body = world_from_body.inverse_transform_vector(&contact_dw);
                    slot.angular_momentum_world += world_from_body * inertia.component_mul(&dw_body);
                }
                let angvel_body =
                    world_from_body.inverse_transform_vector(&slot.angular_momentum_world).component_div(&inertia);
                let velocity = from_rapier_vec(body.linvel());
                let previous = slot.state;
                slot.state = RigidState {
                    time_s: self.time_s,
                    position_world_m: from_rapier_vec(body.translation()) - slot.origin_world_m,
                    velocity_world_m_s: velocity,
                    acceleration_world_m_s2: (velocity - previous.velocity_world_m_s) / dt,
                    world_from_body,
                    angular_velocity_body_rad_s: angvel_body,
                    angular_acceleration_body_rad_s2: (angvel_body - previous.angular_velocity_body_rad_s) / dt,
                };
            }
        }
    }

    /// Angular momentum of a vehicle about its centre of mass, world frame [kg·m²/s].
    pub fn angular_momentum_world(&self, id: VehicleId) -> Result<Vector3<f64>, WorldError> {
        let slot = self.slot(id)?;
        let j = slot.params.inertia_vector_kg_m2();
        let h_body = j.component_mul(&slot.state.angular_velocity_body_rad_s);
        Ok(slot.state.world_from_body * h_body)
    }
}
