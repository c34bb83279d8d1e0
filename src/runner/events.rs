//! The scenario's events, applied when due: payload and inertia changes, motor degradation, wind gusts.

use nalgebra::Vector3;
use quadest_sim::rig::Rig;
use quadest_sim::vehicle::VehicleParams;
use quadest_sim::world::World;

use super::{RunError, build_error};
use crate::scenario::EventSpec;

/// When an event happens [s] (a gust: when it starts).
fn event_time(e: &EventSpec) -> f64 {
    match e {
        EventSpec::Payload { time_s, .. }
        | EventSpec::InertiaChange { time_s, .. }
        | EventSpec::MotorDegradation { time_s, .. } => *time_s,
        EventSpec::WindGust { start_s, .. } => *start_s,
    }
}

/// A flight's events in time order, and the gusts that have started.
pub(super) struct Events<'s> {
    queue: Vec<(f64, &'s EventSpec)>,
    next: usize,
    /// (start [s], end [s], force [N] world frame) of every gust that has started.
    gusts: Vec<(f64, f64, Vector3<f64>)>,
}

impl<'s> Events<'s> {
    /// The events of a scenario, sorted by time (stable: simultaneous events keep their order).
    pub(super) fn new(events: &'s [EventSpec]) -> Self {
        let mut queue: Vec<(f64, &EventSpec)> = events.iter().map(|e| (event_time(e), e)).collect();
        queue.sort_by(|a, b| a.0.total_cmp(&b.0));
        Self { queue, next: 0, gusts: Vec::new() }
    }

    /// Applies every event due by the physics step starting at `t_s` (of length `dt_s`) to the `vehicle` (and
    /// its body in `world`) and the rig's rotors.
    pub(super) fn apply_due(
        &mut self,
        t_s: f64,
        dt_s: f64,
        vehicle: &mut VehicleParams,
        rig: &mut Rig,
        world: &mut World,
    ) -> Result<(), RunError> {
        let id = rig.id();
        while self.next < self.queue.len() && self.queue[self.next].0 <= t_s + 0.5 * dt_s {
            match self.queue[self.next].1 {
                EventSpec::Payload { mass_change_kg, inertia_change_kg_m2, .. } => {
                    vehicle.mass_kg += mass_change_kg;
                    for (j, d) in vehicle.inertia_kg_m2.iter_mut().zip(inertia_change_kg_m2) {
                        *j += d;
                    }
                    world.set_params(id, vehicle).map_err(build_error)?;
                }
                EventSpec::InertiaChange { inertia_kg_m2, .. } => {
                    vehicle.inertia_kg_m2 = *inertia_kg_m2;
                    world.set_params(id, vehicle).map_err(build_error)?;
                }
                EventSpec::MotorDegradation { rotor, efficiency, .. } => {
                    rig.rotors_mut().set_efficiency(*rotor, *efficiency)
                }
                EventSpec::WindGust { start_s, duration_s, force_world_n, .. } => {
                    self.gusts.push((*start_s, start_s + duration_s, Vector3::from(*force_world_n)))
                }
            }
            self.next += 1;
        }
        Ok(())
    }

    /// Sum of the forces of the gusts blowing at `t_s` [N], world frame.
    pub(super) fn gust_force_world_n(&self, t_s: f64) -> Vector3<f64> {
        self.gusts.iter().filter(|(a, b, _)| t_s >= *a && t_s < *b).map(|(_, _, f)| f).sum()
    }
}
