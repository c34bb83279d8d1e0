//! Crash and divergence checks on the true state.

use nalgebra::Vector3;
use quadest_sim::state::RigidState;

use crate::outcome::Outcome;
use crate::scenario::SafetySpec;

/// How the flight ends at `t_s` given the true state after the step (`truth`) and before it (`truth_before`),
/// or `None` while it may go on: non-finite or out of the arena is diverged; flipped, or touching the ground
/// (gear height `landing_gear_height_m`) faster than the crash speed, is crashed.
pub(super) fn check(
    safety: &SafetySpec,
    truth: &RigidState,
    truth_before: &RigidState,
    landing_gear_height_m: f64,
    t_s: f64,
) -> Option<Outcome> {
    if !truth.is_finite() {
        return Some(Outcome::Diverged { time_s: t_s, reason: "the vehicle state became non-finite".into() });
    }
    if truth.position_world_m.norm() > safety.max_distance_m {
        return Some(Outcome::Diverged { time_s: t_s, reason: format!("left the {} m arena", safety.max_distance_m) });
    }
    // cos(tilt) is the world z component of the body z axis; compare cosines (no acos per step).
    let cos_tilt = (truth.world_from_body * Vector3::z()).z;
    if cos_tilt < safety.max_tilt_deg.to_radians().cos() {
        let tilt_deg = cos_tilt.clamp(-1.0, 1.0).acos().to_degrees();
        return Some(Outcome::Crashed { time_s: t_s, reason: format!("tilted {tilt_deg:.0}° (flipped)") });
    }
    let gear_clearance_m = truth.position_world_m.z - landing_gear_height_m;
    let impact = -truth_before.velocity_world_m_s.z;
    if gear_clearance_m < 0.01 && impact > safety.crash_speed_m_s {
        return Some(Outcome::Crashed { time_s: t_s, reason: format!("hit the ground at {impact:.2} m/s") });
    }
    None
}
