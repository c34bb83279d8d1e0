//! Reference trajectories for the flight controller.
//!
//! A [`Reference`] is built (and validated) from a [`ReferenceConfig`]: a sequence of trajectories — hover, step,
//! circle, Lissajous, figure-8, waypoints — each active in its own window. [`Reference::sample`] gives, at any
//! time, the [`ReferencePoint`] the geometric controller tracks: position, velocity, acceleration and jerk in the
//! world frame, all analytic (no numerical differentiation), plus yaw, yaw rate and yaw acceleration.
//!
//! Sampling is a pure function of time: no state, no allocation, a handful of `sin`/`cos` calls; it is meant to be
//! called at every controller tick of every vehicle.
//!
//! Smoothness: every kind except the raw step (`rise_time_s: 0`) is C³ inside its window, so jerk is continuous.
//! Ramps (`ramp_s`, `ramp_out_s`) multiply the periodic motion about its centre, and the yaw motion, by a septic
//! (C³) envelope whose derivatives are included in velocity, acceleration and jerk. At a window's edges the
//! reference is continuous in position; velocity and higher derivatives are continuous there when the motion is at
//! rest at the edge (ramps, waypoints, smoothed steps, hover) and jump to zero otherwise (e.g. a circle stopped
//! without `ramp_out_s`).

#![allow(
    rustdoc::broken_intra_doc_links,
    reason = "unit brackets such as [s], [m], [N], [Hz] are units, not links (escaping them would leak into the JSON schema)"
)]

mod config;
mod smooth;

use nalgebra::Vector3;

pub use config::{
    CircleConfig, Figure8Config, HoverConfig, LissajousConfig, ReferenceConfig, StepConfig, TrajectoryConfig,
    TrajectoryError, TrajectoryProblem, WaypointConfig, WaypointsConfig, YawConfig,
};
pub use smooth::TransitionProfile;

use smooth::{Envelope, Jet, Jet3, scale_jet3};

/// Time step [s] used by [`Reference::peak_speed_m_s`] and [`Reference::peak_acceleration_m_s2`] to sample the
/// reference (1 ms; the relative error of a sampled peak is below `(ω·dt)²/8` for motion at ω rad/s).
pub const PEAK_SAMPLE_STEP_S: f64 = 1e-3;

/// What the controller tracks at one instant: position, its first three derivatives and yaw, all in the world
/// frame (ENU, z up).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferencePoint {
    /// Position, world ENU [m].
    pub position_world_m: Vector3<f64>,
    /// Velocity, world [m/s].
    pub velocity_world_m_s: Vector3<f64>,
    /// Acceleration, world [m/s²] (kinematic: gravity not included).
    pub acceleration_world_m_s2: Vector3<f64>,
    /// Jerk, world [m/s³].
    pub jerk_world_m_s3: Vector3<f64>,
    /// Yaw (heading of body x about world z, from world +x) [rad]; unwrapped, may leave (−π, π].
    pub yaw_rad: f64,
    /// Yaw rate [rad/s].
    pub yaw_rate_rad_s: f64,
    /// Yaw acceleration [rad/s²].
    pub yaw_acceleration_rad_s2: f64,
}

impl ReferencePoint {
    /// At rest at `position_world_m` [m] with yaw `yaw_rad` [rad]: every derivative zero.
    pub fn at_rest(position_world_m: Vector3<f64>, yaw_rad: f64) -> Self {
        Self {
            position_world_m,
            velocity_world_m_s: Vector3::zeros(),
            acceleration_world_m_s2: Vector3::zeros(),
            jerk_world_m_s3: Vector3::zeros(),
            yaw_rad,
            yaw_rate_rad_s: 0.0,
            yaw_acceleration_rad_s2: 0.0,
        }
    }

    /// This point frozen: same position and yaw, every derivative zero.
    fn held(&self) -> Self {
        Self::at_rest(self.position_world_m, self.yaw_rad)
    }

    fn from_jets(translation: &Jet3, yaw: [f64; 3]) -> Self {
        Self {
            position_world_m: translation[0],
            velocity_world_m_s: translation[1],
            acceleration_world_m_s2: translation[2],
            jerk_world_m_s3: translation[3],
            yaw_rad: yaw[0],
            yaw_rate_rad_s: yaw[1],
            yaw_acceleration_rad_s2: yaw[2],
        }
    }
}

/// A validated reference trajectory, ready to be sampled (see the module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct Reference {
    /// At least one segment, in increasing `start_s`, non-overlapping.
    segments: Vec<Segment>,
}

impl Reference {
    /// Validate `config` ([`ReferenceConfig::validate`]) and build the reference.
    pub fn new(config: &ReferenceConfig) -> Result<Self, TrajectoryError> {
        config.validate()?;
        let segments: Vec<Segment> = config
            .segments
            .iter()
            .enumerate()
            .map(|(i, trajectory)| {
                let next_start_s = config.segments.get(i + 1).map(|next| next.timing().start_s);
                Segment::new(trajectory, next_start_s)
            })
            .collect();
        Ok(Self { segments })
    }

    /// Hover at `position_world_m` [m] with yaw `yaw_rad` [rad] forever.
    pub fn hover(position_world_m: Vector3<f64>, yaw_rad: f64) -> Self {
        Self {
            segments: vec![Segment {
                start_s: 0.0,
                end: None,
                envelope: Envelope { ramp_in_s: 0.0, ramp_out_s: 0.0, duration_s: f64::INFINITY },
                motion: Motion::Hover { position: position_world_m, yaw: YawMotion::Fixed { yaw_rad } },
            }],
        }
    }

    /// The reference at time `time_s` [s] (scenario time). Pure: the same time always gives the same point.
    pub fn sample(&self, time_s: f64) -> ReferencePoint {
        // Index of the first segment starting after `time_s`; the active one, if any, is just before it.
        let next = self.segments.partition_point(|segment| segment.start_s <= time_s);
        let Some(active) = next.checked_sub(1).and_then(|i| self.segments.get(i)) else {
            // Before the first segment starts: hold its initial point.
            return match self.segments.first() {
                Some(first) => first.sample_local(0.0).held(),
                None => ReferencePoint::at_rest(Vector3::zeros(), 0.0),
            };
        };
        let elapsed_s = time_s - active.start_s;
        match active.end {
            Some(End::Stop { duration_s }) if elapsed_s >= duration_s => active.sample_local(duration_s).held(),
            _ => active.sample_local(elapsed_s),
        }
    }

    /// Time the last segment starts [s] (for choosing a sampling horizon).
    pub fn last_start_s(&self) -> f64 {
        self.segments.last().map_or(0.0, |segment| segment.start_s)
    }

    /// Time after which the reference is held for ever [s], or `None` if its last segment never stops.
    pub fn end_s(&self) -> Option<f64> {
        let last = self.segments.last()?;
        match last.end {
            Some(End::Stop { duration_s }) => Some(last.start_s + duration_s),
            _ => None,
        }
    }

    /// Largest speed ‖velocity‖ [m/s] of the reference over `[0, until_s]`, sampled every
    /// [`PEAK_SAMPLE_STEP_S`] (for reports; includes ramps and transitions).
    pub fn peak_speed_m_s(&self, until_s: f64) -> f64 {
        self.peak_of(until_s, |point| point.velocity_world_m_s.norm())
    }

    /// Largest kinematic acceleration ‖acceleration‖ [m/s²] over `[0, until_s]`, sampled every
    /// [`PEAK_SAMPLE_STEP_S`] (for reports and thrust-margin checks; gravity not included).
    pub fn peak_acceleration_m_s2(&self, until_s: f64) -> f64 {
        self.peak_of(until_s, |point| point.acceleration_world_m_s2.norm())
    }

    /// Largest |yaw rate| [rad/s] over `[0, until_s]`, sampled every [`PEAK_SAMPLE_STEP_S`].
    pub fn peak_yaw_rate_rad_s(&self, until_s: f64) -> f64 {
        self.peak_of(until_s, |point| point.yaw_rate_rad_s.abs())
    }

    fn peak_of(&self, until_s: f64, measure: impl Fn(&ReferencePoint) -> f64) -> f64 {
        if until_s.is_nan() || until_s <= 0.0 {
            return measure(&self.sample(0.0));
        }
        // Sample count, capped so a silly horizon cannot hang a report (≈ 1 day at 1 ms).
        let steps = (until_s / PEAK_SAMPLE_STEP_S).ceil().min(1e8) as u64;
        (0..=steps).map(|k| measure(&self.sample((k as f64 * PEAK_SAMPLE_STEP_S).min(until_s)))).fold(0.0, f64::max)
    }
}

/// How a segment's active window ends.
#[derive(Debug, Clone, Copy, PartialEq)]
enum End {
    /// At its own `stop_s`, `duration_s` after its start; then its final point is held.
    Stop { duration_s: f64 },
    /// When the next segment starts (no hold in between).
    NextStart,
}

#[derive(Debug, Clone, PartialEq)]
struct Segment {
    start_s: f64,
    /// `None`: the last segment, running forever.
    end: Option<End>,
    envelope: Envelope,
    motion: Motion,
}

impl Segment {
    fn new(config: &TrajectoryConfig, next_start_s: Option<f64>) -> Self {
        let timing = config.timing();
        let end = match (timing.stop_s, next_start_s) {
            (Some(stop_s), _) => Some(End::Stop { duration_s: stop_s - timing.start_s }),
            (None, Some(_)) => Some(End::NextStart),
            (None, None) => None,
        };
        let duration_s = timing.stop_s.map_or(f64::INFINITY, |stop_s| stop_s - timing.start_s);
        let envelope = Envelope { ramp_in_s: timing.ramp_s, ramp_out_s: timing.ramp_out_s, duration_s };
        Self { start_s: timing.start_s, end, envelope, motion: Motion::new(config) }
    }

    /// The segment's point `elapsed_s` after its start (no hold logic).
    fn sample_local(&self, elapsed_s: f64) -> ReferencePoint {
        self.motion.sample(elapsed_s, &self.envelope)
    }
}

/// A trajectory kind, with derived constants (angular rates instead of periods, vectors instead of arrays).
#[derive(Debug, Clone, PartialEq)]
enum Motion {
    Hover {
        position: Vector3<f64>,
        yaw: YawMotion,
    },
    Step {
        from: Vector3<f64>,
        delta: Vector3<f64>,
        from_yaw_rad: f64,
        delta_yaw_rad: f64,
        /// 0 for a raw step.
        rise_time_s: f64,
        profile: TransitionProfile,
    },
    Circle {
        centre: Vector3<f64>,
        radius_m: f64,
        /// Signed: positive counter-clockwise seen from above.
        angular_rate_rad_s: f64,
        phase_rad: f64,
        yaw: YawMotion,
    },
    Lissajous {
        centre: Vector3<f64>,
        amplitudes_m: Vector3<f64>,
        angular_frequencies_rad_s: Vector3<f64>,
        phases_rad: Vector3<f64>,
        yaw: YawMotion,
    },
    Waypoints {
        /// Strictly increasing, at least one.
        times_s: Vec<f64>,
        positions: Vec<Vector3<f64>>,
        yaws_rad: Vec<f64>,
        profile: TransitionProfile,
    },
}

fn vector(v: [f64; 3]) -> Vector3<f64> {
    Vector3::from(v)
}

impl Motion {
    fn new(config: &TrajectoryConfig) -> Self {
        match config {
            TrajectoryConfig::Hover(c) => {
                Self::Hover { position: vector(c.position_world_m), yaw: YawMotion::new(&c.yaw) }
            }
            TrajectoryConfig::Step(c) => Self::Step {
                from: vector(c.from_world_m),
                delta: vector(c.to_world_m) - vector(c.from_world_m),
                from_yaw_rad: c.from_yaw_rad,
                delta_yaw_rad: c.to_yaw_rad.map_or(0.0, |to| to - c.from_yaw_rad),
                rise_time_s: c.rise_time_s,
                profile: c.profile,
            },
            TrajectoryConfig::Circle(c) => {
                let rate = std::f64::consts::TAU / c.period_s;
                Self::Circle {
                    centre: vector(c.centre_world_m),
                    radius_m: c.radius_m,
                    angular_rate_rad_s: if c.clockwise { -rate } else { rate },
                    phase_rad: c.phase_rad,
                    yaw: YawMotion::new(&c.yaw),
                }
            }
            TrajectoryConfig::Lissajous(c) => Self::lissajous(c),
            TrajectoryConfig::Figure8(c) => Self::lissajous(&c.to_lissajous()),
            TrajectoryConfig::Waypoints(c) => Self::Waypoints {
                times_s: c.waypoints.iter().map(|w| w.time_s).collect(),
                positions: c.waypoints.iter().map(|w| vector(w.position_world_m)).collect(),
                yaws_rad: c.waypoints.iter().map(|w| w.yaw_rad).collect(),
                profile: c.profile,
            },
        }
    }

    fn lissajous(c: &LissajousConfig) -> Self {
        Self::Lissajous {
            centre: vector(c.centre_world_m),
            amplitudes_m: vector(c.amplitudes_m),
            angular_frequencies_rad_s: vector(c.frequencies_hz) * std::f64::consts::TAU,
            phases_rad: vector(c.phases_rad),
            yaw: YawMotion::new(&c.yaw),
        }
    }

    fn sample(&self, elapsed_s: f64, envelope: &Envelope) -> ReferencePoint {
        match self {
            Self::Hover { position, yaw } => {
                let zero = Vector3::zeros();
                ReferencePoint::from_jets(&[*position, zero, zero, zero], yaw.sample(elapsed_s, envelope))
            }
            Self::Step { from, delta, from_yaw_rad, delta_yaw_rad, rise_time_s, profile } => {
                let s: Jet = if *rise_time_s > 0.0 {
                    profile.jet_t(elapsed_s, *rise_time_s)
                } else if elapsed_s > 0.0 {
                    [1.0, 0.0, 0.0, 0.0]
                } else {
                    [0.0; 4]
                };
                let translation = [from + delta * s[0], delta * s[1], delta * s[2], delta * s[3]];
                let yaw = [from_yaw_rad + delta_yaw_rad * s[0], delta_yaw_rad * s[1], delta_yaw_rad * s[2]];
                ReferencePoint::from_jets(&translation, yaw)
            }
            Self::Circle { centre, radius_m, angular_rate_rad_s, phase_rad, yaw } => {
                let w = *angular_rate_rad_s;
                let (sin, cos) = (phase_rad + w * elapsed_s).sin_cos();
                let r = *radius_m;
                let offset = [
                    Vector3::new(r * cos, r * sin, 0.0),
                    Vector3::new(-r * w * sin, r * w * cos, 0.0),
                    Vector3::new(-r * w * w * cos, -r * w * w * sin, 0.0),
                    Vector3::new(r * w * w * w * sin, -r * w * w * w * cos, 0.0),
                ];
                Self::ramped(centre, &offset, envelope, elapsed_s, yaw)
            }
            Self::Lissajous { centre, amplitudes_m, angular_frequencies_rad_s, phases_rad, yaw } => {
                let mut offset = [Vector3::zeros(); 4];
                for axis in 0..3 {
                    let (a, w) = (amplitudes_m[axis], angular_frequencies_rad_s[axis]);
                    let (sin, cos) = (phases_rad[axis] + w * elapsed_s).sin_cos();
                    offset[0][axis] = a * sin;
                    offset[1][axis] = a * w * cos;
                    offset[2][axis] = -a * w * w * sin;
                    offset[3][axis] = -a * w * w * w * cos;
                }
                Self::ramped(centre, &offset, envelope, elapsed_s, yaw)
            }
            Self::Waypoints { times_s, positions, yaws_rad, profile } => {
                Self::sample_waypoints(times_s, positions, yaws_rad, *profile, elapsed_s)
            }
        }
    }

    /// `centre + e·offset`, with the envelope's derivatives carried through the product rule.
    fn ramped(
        centre: &Vector3<f64>,
        offset: &Jet3,
        envelope: &Envelope,
        elapsed_s: f64,
        yaw: &YawMotion,
    ) -> ReferencePoint {
        let mut translation = scale_jet3(envelope.jet(elapsed_s), offset);
        translation[0] += centre;
        ReferencePoint::from_jets(&translation, yaw.sample(elapsed_s, envelope))
    }

    fn sample_waypoints(
        times_s: &[f64],
        positions: &[Vector3<f64>],
        yaws_rad: &[f64],
        profile: TransitionProfile,
        elapsed_s: f64,
    ) -> ReferencePoint {
        // Index of the first waypoint strictly after `elapsed_s`.
        let next = times_s.partition_point(|&t| t <= elapsed_s);
        let at = |i: usize| {
            let position = positions.get(i).copied().unwrap_or_else(Vector3::zeros);
            ReferencePoint::at_rest(position, yaws_rad.get(i).copied().unwrap_or(0.0))
        };
        if next == 0 {
            return at(0);
        }
        let i = next - 1;
        let (Some(t0), Some(t1), Some(p0), Some(p1), Some(y0), Some(y1)) = (
            times_s.get(i),
            times_s.get(next),
            positions.get(i),
            positions.get(next),
            yaws_rad.get(i),
            yaws_rad.get(next),
        ) else {
            // At or after the last waypoint.
            return at(times_s.len().saturating_sub(1));
        };
        let s = profile.jet_t(elapsed_s - t0, t1 - t0);
        let delta = p1 - p0;
        let delta_yaw = y1 - y0;
        let translation = [p0 + delta * s[0], delta * s[1], delta * s[2], delta * s[3]];
        ReferencePoint::from_jets(&translation, [y0 + delta_yaw * s[0], delta_yaw * s[1], delta_yaw * s[2]])
    }
}

/// Yaw motion of hover and periodic trajectories, with derived constants.
#[derive(Debug, Clone, Copy, PartialEq)]
enum YawMotion {
    Fixed { yaw_rad: f64 },
    ConstantRate { initial_yaw_rad: f64, yaw_rate_rad_s: f64 },
    Oscillation { centre_yaw_rad: f64, amplitude_rad: f64, angular_frequency_rad_s: f64, phase_rad: f64 },
}

impl YawMotion {
    fn new(config: &YawConfig) -> Self {
        match *config {
            YawConfig::Fixed { yaw_rad } => Self::Fixed { yaw_rad },
            YawConfig::ConstantRate { initial_yaw_rad, yaw_rate_rad_s } => {
                Self::ConstantRate { initial_yaw_rad, yaw_rate_rad_s }
            }
            YawConfig::Oscillation { centre_yaw_rad, amplitude_rad, period_s, phase_rad } => Self::Oscillation {
                centre_yaw_rad,
                amplitude_rad,
                angular_frequency_rad_s: std::f64::consts::TAU / period_s,
                phase_rad,
            },
        }
    }

    /// `[ψ, ψ̇, ψ̈]` at `elapsed_s`, the motion scaled by the envelope (the rate, or the oscillation amplitude).
    fn sample(&self, elapsed_s: f64, envelope: &Envelope) -> [f64; 3] {
        match *self {
            Self::Fixed { yaw_rad } => [yaw_rad, 0.0, 0.0],
            Self::ConstantRate { initial_yaw_rad, yaw_rate_rad_s } => {
                // ψ̇ = r·e(t), so ψ = ψ0 + r·∫e.
                let e = envelope.jet(elapsed_s);
                [
                    initial_yaw_rad + yaw_rate_rad_s * envelope.integral(elapsed_s),
                    yaw_rate_rad_s * e[0],
                    yaw_rate_rad_s * e[1],
                ]
            }
            Self::Oscillation { centre_yaw_rad, amplitude_rad, angular_frequency_rad_s, phase_rad } => {
                let w = angular_frequency_rad_s;
                let (sin, cos) = (phase_rad + w * elapsed_s).sin_cos();
                let o = [amplitude_rad * sin, amplitude_rad * w * cos, -amplitude_rad * w * w * sin];
                let e = envelope.jet(elapsed_s);
                [centre_yaw_rad + e[0] * o[0], e[1] * o[0] + e[0] * o[1], e[2] * o[0] + 2.0 * e[1] * o[1] + e[0] * o[2]]
            }
        }
    }
}

#[cfg(test)]
mod tests;
