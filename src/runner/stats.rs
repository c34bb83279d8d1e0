//! Tracking and actuation statistics, accumulated per physics step.

use nalgebra::Vector3;
use quadest_sim::rotor::Saturation;

use crate::outcome::FlightStats;

/// Running sums of a flight's [`FlightStats`].
#[derive(Debug, Default)]
pub(super) struct StatsAccumulator {
    stats: FlightStats,
    sq_error_sum: f64,
}

impl StatsAccumulator {
    /// Adds one physics step of length `dt_s`: position error against the reference [m], the velocity [m/s] and
    /// the mixer's saturation.
    pub(super) fn add_step(
        &mut self,
        position_error_world_m: &Vector3<f64>,
        velocity_world_m_s: &Vector3<f64>,
        saturation: Saturation,
        dt_s: f64,
    ) {
        let stats = &mut self.stats;
        let err = position_error_world_m.norm();
        self.sq_error_sum += err * err;
        stats.max_tracking_error_m = stats.max_tracking_error_m.max(err);
        stats.peak_speed_m_s = stats.peak_speed_m_s.max(velocity_world_m_s.norm());
        if saturation.any() {
            stats.saturation_s += dt_s;
        }
        if saturation.yaw {
            stats.saturation_yaw_s += dt_s;
        }
        if saturation.roll_pitch {
            stats.saturation_roll_pitch_s += dt_s;
        }
        if saturation.collective {
            stats.saturation_collective_s += dt_s;
        }
    }

    /// The figures of a flight of `steps` physics steps of `dt_s`.
    pub(super) fn finish(self, steps: u64, dt_s: f64) -> FlightStats {
        let mut stats = self.stats;
        stats.duration_s = steps as f64 * dt_s;
        stats.rms_tracking_error_m = if steps > 0 { (self.sq_error_sum / steps as f64).sqrt() } else { 0.0 };
        stats
    }
}
