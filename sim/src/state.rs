//! True kinematic state of one vehicle, as the simulator knows it (ground truth).
//!
//! Frames: world is ENU with z up and gravity `(0, 0, -g)`; body is FLU (x forward, y left, z up).
//! Every quantity names its frame: `_world` vectors are expressed in the world frame, `_body` in the body frame.

use nalgebra::{UnitQuaternion, Vector3};

/// Ground-truth motion of one rigid body at one instant.
///
/// Produced by the simulator after each physics step; consumed by sensor models (which turn it into measurements)
/// and by the recorder. Estimators never see it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidState {
    /// Simulation time [s].
    pub time_s: f64,
    /// Position of the body origin (centre of mass) in the world frame [m].
    pub position_world_m: Vector3<f64>,
    /// Linear velocity of the centre of mass in the world frame [m/s].
    pub velocity_world_m_s: Vector3<f64>,
    /// Linear acceleration of the centre of mass in the world frame over the last step [m/s²]
    /// (includes contact forces; zero for a body resting on the ground).
    pub acceleration_world_m_s2: Vector3<f64>,
    /// Attitude: rotation taking body-frame vectors to the world frame (`world_from_body * v_body = v_world`).
    pub world_from_body: UnitQuaternion<f64>,
    /// Angular velocity in the body frame (p, q, r) [rad/s].
    pub angular_velocity_body_rad_s: Vector3<f64>,
    /// Angular acceleration in the body frame over the last step [rad/s²].
    pub angular_acceleration_body_rad_s2: Vector3<f64>,
}

impl RigidState {
    /// A body at rest at `position_world_m`, level, at time `time_s`.
    pub fn at_rest(time_s: f64, position_world_m: Vector3<f64>) -> Self {
        Self {
            time_s,
            position_world_m,
            velocity_world_m_s: Vector3::zeros(),
            acceleration_world_m_s2: Vector3::zeros(),
            world_from_body: UnitQuaternion::identity(),
            angular_velocity_body_rad_s: Vector3::zeros(),
            angular_acceleration_body_rad_s2: Vector3::zeros(),
        }
    }

    /// Specific force at the centre of mass, in the body frame [m/s²]: `R_bw (a − g_vec)` with
    /// `g_vec = (0, 0, −gravity_m_s2)`. A body at rest reads `(0, 0, +g)`.
    pub fn specific_force_body_m_s2(&self, gravity_m_s2: f64) -> Vector3<f64> {
        let gravity_world = Vector3::new(0.0, 0.0, -gravity_m_s2);
        self.world_from_body.inverse_transform_vector(&(self.acceleration_world_m_s2 - gravity_world))
    }

    /// True when every component is finite (no NaN or infinity).
    pub fn is_finite(&self) -> bool {
        self.position_world_m.iter().all(|v| v.is_finite())
            && self.velocity_world_m_s.iter().all(|v| v.is_finite())
            && self.acceleration_world_m_s2.iter().all(|v| v.is_finite())
            && self.world_from_body.coords.iter().all(|v| v.is_finite())
            && self.angular_velocity_body_rad_s.iter().all(|v| v.is_finite())
            && self.angular_acceleration_body_rad_s2.iter().all(|v| v.is_finite())
    }
}
