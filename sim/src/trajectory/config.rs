//! Scenario-facing configuration of reference trajectories, and its validation.
//!
//! Every type here is embedded as-is in the scenario YAML: strict (`deny_unknown_fields`), tagged by `kind`,
//! units and frames in field names. Times inside a trajectory (waypoint times, the step's rise) count from that
//! trajectory's own `start_s`.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::smooth::TransitionProfile;

/// A reference trajectory for the flight controller: a list of trajectories flown one after the other.
///
/// Each entry is active from its `start_s` until its `stop_s`, or until the next entry's `start_s` when it has no
/// `stop_s`. Before the first entry starts the reference holds that entry's initial point; after an entry stops
/// (and until the next starts, or forever for the last) it holds that entry's final point, with zero velocity,
/// acceleration and jerk. Entries must start in increasing order and must not overlap.
///
/// ```yaml
/// reference:
///   - kind: hover
///     position_world_m: [0.0, 0.0, 1.0]
///   - kind: figure8
///     start_s: 3.0
///     stop_s: 23.0
///     ramp_s: 2.0
///     ramp_out_s: 2.0
///     centre_world_m: [0.0, 0.0, 1.0]
///     amplitude_x_m: 1.0
///     amplitude_y_m: 0.5
///     period_s: 8.0
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(transparent)]
pub struct ReferenceConfig {
    /// The trajectories, in order of `start_s` (at least one).
    pub segments: Vec<TrajectoryConfig>,
}

impl ReferenceConfig {
    /// A reference made of one trajectory.
    pub fn single(trajectory: TrajectoryConfig) -> Self {
        Self { segments: vec![trajectory] }
    }

    /// Hover at `position_world_m` [m] with fixed yaw `yaw_rad` [rad], from time 0 on.
    pub fn hover(position_world_m: [f64; 3], yaw_rad: f64) -> Self {
        Self::single(TrajectoryConfig::Hover(HoverConfig {
            yaw: YawConfig::Fixed { yaw_rad },
            ..HoverConfig::new(position_world_m)
        }))
    }

    /// Check every field; errors name the field path from `reference`, e.g. `reference[1].radius_m`.
    pub fn validate(&self) -> Result<(), TrajectoryError> {
        let Some(first) = self.segments.first() else {
            return Err(TrajectoryError::new("reference", TrajectoryProblem::Empty));
        };
        first.validate("reference[0]")?;
        for (i, pair) in self.segments.windows(2).enumerate() {
            let (previous, next) = (&pair[0], &pair[1]);
            let path = format!("reference[{}]", i + 1);
            next.validate(&path)?;
            let (previous_timing, next_timing) = (previous.timing(), next.timing());
            if next_timing.start_s <= previous_timing.start_s {
                return Err(TrajectoryError::new(
                    format!("{path}.start_s"),
                    TrajectoryProblem::NotAfter {
                        value: next_timing.start_s,
                        other: format!("reference[{i}].start_s"),
                        other_value: previous_timing.start_s,
                    },
                ));
            }
            if let Some(stop_s) = previous_timing.stop_s
                && stop_s > next_timing.start_s
            {
                return Err(TrajectoryError::new(
                    format!("reference[{i}].stop_s"),
                    TrajectoryProblem::After {
                        value: stop_s,
                        other: format!("{path}.start_s"),
                        other_value: next_timing.start_s,
                    },
                ));
            }
        }
        Ok(())
    }
}

/// One trajectory of a [`ReferenceConfig`], tagged by `kind`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum TrajectoryConfig {
    /// Hold a position (`kind: hover`), optionally turning or oscillating in yaw.
    Hover(HoverConfig),
    /// Step from one position and yaw to another at `start_s` (`kind: step`), raw or smoothed.
    Step(StepConfig),
    /// Horizontal circle at constant speed (`kind: circle`).
    Circle(CircleConfig),
    /// Independent sinusoid on each world axis (`kind: lissajous`).
    Lissajous(LissajousConfig),
    /// Horizontal figure-8: the 1:2 Lissajous preset (`kind: figure8`).
    Figure8(Figure8Config),
    /// Rest-to-rest motion through timed waypoints (`kind: waypoints`).
    Waypoints(WaypointsConfig),
}

/// When a trajectory is active, and its amplitude ramps (common to every kind; ramps are 0 for kinds without).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Timing {
    pub start_s: f64,
    pub stop_s: Option<f64>,
    pub ramp_s: f64,
    pub ramp_out_s: f64,
}

impl TrajectoryConfig {
    /// Start, stop and ramps of this trajectory.
    pub(crate) fn timing(&self) -> Timing {
        let ramped = |start_s, stop_s, ramp_s, ramp_out_s| Timing { start_s, stop_s, ramp_s, ramp_out_s };
        match self {
            Self::Hover(c) => ramped(c.start_s, c.stop_s, c.ramp_s, c.ramp_out_s),
            Self::Step(c) => ramped(c.start_s, c.stop_s, 0.0, 0.0),
            Self::Circle(c) => ramped(c.start_s, c.stop_s, c.ramp_s, c.ramp_out_s),
            Self::Lissajous(c) => ramped(c.start_s, c.stop_s, c.ramp_s, c.ramp_out_s),
            Self::Figure8(c) => ramped(c.start_s, c.stop_s, c.ramp_s, c.ramp_out_s),
            Self::Waypoints(c) => ramped(c.start_s, c.stop_s, 0.0, 0.0),
        }
    }

    /// Check this trajectory's fields; `path` names it in errors (e.g. `reference[2]`).
    pub fn validate(&self, path: &str) -> Result<(), TrajectoryError> {
        self.validate_timing(path)?;
        match self {
            Self::Hover(c) => {
                finite3(path, "position_world_m", c.position_world_m)?;
                c.yaw.validate(&format!("{path}.yaw"))
            }
            Self::Step(c) => {
                finite3(path, "from_world_m", c.from_world_m)?;
                finite3(path, "to_world_m", c.to_world_m)?;
                finite(path, "from_yaw_rad", c.from_yaw_rad)?;
                if let Some(to_yaw_rad) = c.to_yaw_rad {
                    finite(path, "to_yaw_rad", to_yaw_rad)?;
                }
                non_negative(path, "rise_time_s", c.rise_time_s)?;
                if let Some(stop_s) = c.stop_s
                    && c.start_s + c.rise_time_s > stop_s
                {
                    return Err(TrajectoryError::new(
                        format!("{path}.rise_time_s"),
                        TrajectoryProblem::DoesNotFit { value: c.rise_time_s, window_s: stop_s - c.start_s },
                    ));
                }
                Ok(())
            }
            Self::Circle(c) => {
                finite3(path, "centre_world_m", c.centre_world_m)?;
                positive(path, "radius_m", c.radius_m)?;
                positive(path, "period_s", c.period_s)?;
                finite(path, "phase_rad", c.phase_rad)?;
                c.yaw.validate(&format!("{path}.yaw"))
            }
            Self::Lissajous(c) => {
                finite3(path, "centre_world_m", c.centre_world_m)?;
                finite3(path, "amplitudes_m", c.amplitudes_m)?;
                for (axis, &f) in c.frequencies_hz.iter().enumerate() {
                    non_negative(path, &format!("frequencies_hz[{axis}]"), f)?;
                }
                finite3(path, "phases_rad", c.phases_rad)?;
                c.yaw.validate(&format!("{path}.yaw"))
            }
            Self::Figure8(c) => {
                finite3(path, "centre_world_m", c.centre_world_m)?;
                finite(path, "amplitude_x_m", c.amplitude_x_m)?;
                finite(path, "amplitude_y_m", c.amplitude_y_m)?;
                positive(path, "period_s", c.period_s)?;
                c.yaw.validate(&format!("{path}.yaw"))
            }
            Self::Waypoints(c) => {
                if c.waypoints.is_empty() {
                    return Err(TrajectoryError::new(format!("{path}.waypoints"), TrajectoryProblem::Empty));
                }
                let mut previous: Option<f64> = None;
                for (i, waypoint) in c.waypoints.iter().enumerate() {
                    let item = format!("{path}.waypoints[{i}]");
                    non_negative(&item, "time_s", waypoint.time_s)?;
                    finite3(&item, "position_world_m", waypoint.position_world_m)?;
                    finite(&item, "yaw_rad", waypoint.yaw_rad)?;
                    if let Some(previous_s) = previous
                        && waypoint.time_s <= previous_s
                    {
                        return Err(TrajectoryError::new(
                            format!("{item}.time_s"),
                            TrajectoryProblem::NotAfter {
                                value: waypoint.time_s,
                                other: format!("waypoints[{}].time_s", i - 1),
                                other_value: previous_s,
                            },
                        ));
                    }
                    previous = Some(waypoint.time_s);
                }
                Ok(())
            }
        }
    }

    fn validate_timing(&self, path: &str) -> Result<(), TrajectoryError> {
        let timing = self.timing();
        finite(path, "start_s", timing.start_s)?;
        non_negative(path, "ramp_s", timing.ramp_s)?;
        non_negative(path, "ramp_out_s", timing.ramp_out_s)?;
        match timing.stop_s {
            Some(stop_s) => {
                finite(path, "stop_s", stop_s)?;
                if stop_s <= timing.start_s {
                    return Err(TrajectoryError::new(
                        format!("{path}.stop_s"),
                        TrajectoryProblem::NotAfter {
                            value: stop_s,
                            other: "start_s".into(),
                            other_value: timing.start_s,
                        },
                    ));
                }
                let window_s = stop_s - timing.start_s;
                if timing.ramp_s + timing.ramp_out_s > window_s {
                    return Err(TrajectoryError::new(
                        format!("{path}.ramp_s"),
                        TrajectoryProblem::RampsDoNotFit {
                            ramp_s: timing.ramp_s,
                            ramp_out_s: timing.ramp_out_s,
                            window_s,
                        },
                    ));
                }
            }
            None if timing.ramp_out_s > 0.0 => {
                return Err(TrajectoryError::new(
                    format!("{path}.ramp_out_s"),
                    TrajectoryProblem::NeedsStop { value: timing.ramp_out_s },
                ));
            }
            None => {}
        }
        Ok(())
    }
}

/// Hold a position (`kind: hover`).
///
/// ```yaml
/// kind: hover
/// position_world_m: [0.0, 0.0, 1.0]
/// yaw: {kind: constant_rate, yaw_rate_rad_s: 0.5}
/// ramp_s: 2.0
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct HoverConfig {
    /// Position held, world ENU [m] (required).
    pub position_world_m: [f64; 3],
    /// Yaw reference while hovering (default: fixed at 0 rad).
    #[serde(default)]
    pub yaw: YawConfig,
    /// Time this trajectory becomes active [s] (default 0).
    #[serde(default)]
    pub start_s: f64,
    /// Time it stops [s]; the last point is held after it (default: none, runs until the next trajectory).
    #[serde(default)]
    pub stop_s: Option<f64>,
    /// Ramp-in of the yaw motion (rate or oscillation amplitude) after `start_s` [s] (default 0: none).
    #[serde(default)]
    pub ramp_s: f64,
    /// Ramp-out of the yaw motion before `stop_s` [s] (default 0: none; needs `stop_s`).
    #[serde(default)]
    pub ramp_out_s: f64,
}

impl HoverConfig {
    /// Hover at `position_world_m` [m] from time 0, yaw fixed at 0, no stop, no ramps.
    pub fn new(position_world_m: [f64; 3]) -> Self {
        Self { position_world_m, yaw: YawConfig::default(), start_s: 0.0, stop_s: None, ramp_s: 0.0, ramp_out_s: 0.0 }
    }
}

/// Step from one position and yaw to another at `start_s` (`kind: step`).
///
/// With `rise_time_s = 0` the step is raw: the reference jumps at `start_s` and its derivatives stay zero (the
/// controller's saturation limits the response). With `rise_time_s > 0` it is a rest-to-rest transition of that
/// duration, shaped by `profile`, with analytic velocity, acceleration and jerk.
///
/// ```yaml
/// kind: step
/// from_world_m: [0.0, 0.0, 1.0]
/// to_world_m: [0.5, 0.0, 1.0]
/// start_s: 2.0
/// rise_time_s: 0.8
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StepConfig {
    /// Position before the step, world ENU [m] (required).
    pub from_world_m: [f64; 3],
    /// Position after the step, world ENU [m] (required).
    pub to_world_m: [f64; 3],
    /// Yaw before the step [rad] (default 0).
    #[serde(default)]
    pub from_yaw_rad: f64,
    /// Yaw after the step [rad] (default: `from_yaw_rad`, no yaw step). Not wrapped: the yaw moves by
    /// `to_yaw_rad − from_yaw_rad`, possibly more than a turn.
    #[serde(default)]
    pub to_yaw_rad: Option<f64>,
    /// Duration of the smoothed transition [s] (default 0: raw step).
    #[serde(default)]
    pub rise_time_s: f64,
    /// Shape of the smoothed transition (default `minimum_snap`).
    #[serde(default)]
    pub profile: TransitionProfile,
    /// Time of the step [s] (default 0); the reference holds `from_world_m` before it.
    #[serde(default)]
    pub start_s: f64,
    /// Time this trajectory stops [s] (default: none); must leave room for `rise_time_s`.
    #[serde(default)]
    pub stop_s: Option<f64>,
}

impl StepConfig {
    /// A raw step from `from_world_m` to `to_world_m` [m] at `start_s` [s], yaw 0.
    pub fn new(from_world_m: [f64; 3], to_world_m: [f64; 3], start_s: f64) -> Self {
        Self {
            from_world_m,
            to_world_m,
            from_yaw_rad: 0.0,
            to_yaw_rad: None,
            rise_time_s: 0.0,
            profile: TransitionProfile::default(),
            start_s,
            stop_s: None,
        }
    }
}

/// Horizontal circle at constant speed (`kind: circle`): position
/// `centre + r·(cos θ, sin θ, 0)`, `θ = phase_rad ± 2π·(t − start_s)/period_s` (+ counter-clockwise seen from
/// above, − with `clockwise`). The plane of the circle is at the centre's height.
///
/// With `ramp_s` the radius grows smoothly from 0 (the reference starts at the centre and spirals out); with
/// `ramp_out_s` it shrinks back to the centre before `stop_s`.
///
/// ```yaml
/// kind: circle
/// centre_world_m: [0.0, 0.0, 1.5]
/// radius_m: 1.0
/// period_s: 6.0
/// ramp_s: 3.0
/// yaw: {kind: fixed, yaw_rad: 0.0}
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CircleConfig {
    /// Centre of the circle, world ENU [m]; its z is the height of the plane (required).
    pub centre_world_m: [f64; 3],
    /// Radius [m], > 0 (required).
    pub radius_m: f64,
    /// Time for one revolution [s], > 0 (required).
    pub period_s: f64,
    /// Fly clockwise seen from above (default false: counter-clockwise, positive about world z).
    #[serde(default)]
    pub clockwise: bool,
    /// Angle of the starting point about the centre, from world +x [rad] (default 0).
    #[serde(default)]
    pub phase_rad: f64,
    /// Yaw reference (default: fixed at 0 rad).
    #[serde(default)]
    pub yaw: YawConfig,
    /// Time this trajectory becomes active [s] (default 0).
    #[serde(default)]
    pub start_s: f64,
    /// Time it stops [s]; the last point is held after it (default: none).
    #[serde(default)]
    pub stop_s: Option<f64>,
    /// Ramp-in of the radius (and of the yaw motion) after `start_s` [s] (default 0: none).
    #[serde(default)]
    pub ramp_s: f64,
    /// Ramp-out of the radius (and of the yaw motion) before `stop_s` [s] (default 0: none; needs `stop_s`).
    #[serde(default)]
    pub ramp_out_s: f64,
}

impl CircleConfig {
    /// A counter-clockwise circle from time 0, yaw fixed at 0, no ramps.
    pub fn new(centre_world_m: [f64; 3], radius_m: f64, period_s: f64) -> Self {
        Self {
            centre_world_m,
            radius_m,
            period_s,
            clockwise: false,
            phase_rad: 0.0,
            yaw: YawConfig::default(),
            start_s: 0.0,
            stop_s: None,
            ramp_s: 0.0,
            ramp_out_s: 0.0,
        }
    }

    /// Speed along the circle once ramped in [m/s]: `2π·radius_m/period_s`.
    pub fn speed_m_s(&self) -> f64 {
        std::f64::consts::TAU * self.radius_m / self.period_s
    }
}

/// Independent sinusoid on each world axis (`kind: lissajous`): position
/// `centre + (A_i · sin(2π f_i (t − start_s) + φ_i))_i` for `i ∈ {x, y, z}`.
///
/// A zero frequency or amplitude keeps that axis at `centre + A·sin φ`. With ramps the amplitudes grow from 0 and
/// shrink back to 0 smoothly.
///
/// ```yaml
/// kind: lissajous
/// centre_world_m: [0.0, 0.0, 1.5]
/// amplitudes_m: [1.0, 0.8, 0.3]
/// frequencies_hz: [0.1, 0.15, 0.25]
/// phases_rad: [0.0, 1.5708, 0.0]
/// ramp_s: 4.0
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LissajousConfig {
    /// Centre of the motion, world ENU [m] (required).
    pub centre_world_m: [f64; 3],
    /// Amplitude per world axis x, y, z [m] (required).
    pub amplitudes_m: [f64; 3],
    /// Frequency per world axis [Hz], ≥ 0 (required).
    pub frequencies_hz: [f64; 3],
    /// Phase per world axis [rad] (default 0, 0, 0).
    #[serde(default)]
    pub phases_rad: [f64; 3],
    /// Yaw reference (default: fixed at 0 rad).
    #[serde(default)]
    pub yaw: YawConfig,
    /// Time this trajectory becomes active [s] (default 0).
    #[serde(default)]
    pub start_s: f64,
    /// Time it stops [s]; the last point is held after it (default: none).
    #[serde(default)]
    pub stop_s: Option<f64>,
    /// Ramp-in of the amplitudes (and of the yaw motion) after `start_s` [s] (default 0: none).
    #[serde(default)]
    pub ramp_s: f64,
    /// Ramp-out of the amplitudes (and of the yaw motion) before `stop_s` [s] (default 0: none; needs `stop_s`).
    #[serde(default)]
    pub ramp_out_s: f64,
}

impl LissajousConfig {
    /// Upper bound of the speed once ramped in [m/s]: `‖(2π f_i A_i)_i‖`, reached when the axes' velocity peaks
    /// coincide (e.g. the figure-8 at its centre).
    pub fn speed_bound_m_s(&self) -> f64 {
        let mut sum = 0.0;
        for (a, f) in self.amplitudes_m.iter().zip(&self.frequencies_hz) {
            let v = std::f64::consts::TAU * f * a;
            sum += v * v;
        }
        sum.sqrt()
    }
}

/// Horizontal figure-8 (`kind: figure8`): the Lissajous preset with frequencies 1:2,
/// `x = centre_x + A_x sin(2π t/T)`, `y = centre_y + A_y sin(4π t/T)`, z constant.
///
/// It starts at the centre heading diagonally. Its peak speed, at the centre, is
/// `(2π/T)·√(A_x² + 4A_y²)` ([`Figure8Config::peak_speed_m_s`]).
///
/// ```yaml
/// kind: figure8
/// centre_world_m: [0.0, 0.0, 1.0]
/// amplitude_x_m: 1.0
/// amplitude_y_m: 0.5
/// period_s: 8.0
/// ramp_s: 2.0
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Figure8Config {
    /// Centre (crossing point) of the figure, world ENU [m] (required).
    pub centre_world_m: [f64; 3],
    /// Half-length of the figure along world x [m] (required).
    pub amplitude_x_m: f64,
    /// Half-width of each lobe along world y [m] (required).
    pub amplitude_y_m: f64,
    /// Time to fly the whole figure once [s], > 0 (required).
    pub period_s: f64,
    /// Yaw reference (default: fixed at 0 rad).
    #[serde(default)]
    pub yaw: YawConfig,
    /// Time this trajectory becomes active [s] (default 0).
    #[serde(default)]
    pub start_s: f64,
    /// Time it stops [s]; the last point is held after it (default: none).
    #[serde(default)]
    pub stop_s: Option<f64>,
    /// Ramp-in of the amplitudes (and of the yaw motion) after `start_s` [s] (default 0: none).
    #[serde(default)]
    pub ramp_s: f64,
    /// Ramp-out of the amplitudes (and of the yaw motion) before `stop_s` [s] (default 0: none; needs `stop_s`).
    #[serde(default)]
    pub ramp_out_s: f64,
}

impl Figure8Config {
    /// A figure-8 from time 0, yaw fixed at 0, no ramps.
    pub fn new(centre_world_m: [f64; 3], amplitude_x_m: f64, amplitude_y_m: f64, period_s: f64) -> Self {
        Self {
            centre_world_m,
            amplitude_x_m,
            amplitude_y_m,
            period_s,
            yaw: YawConfig::default(),
            start_s: 0.0,
            stop_s: None,
            ramp_s: 0.0,
            ramp_out_s: 0.0,
        }
    }

    /// The equivalent Lissajous trajectory (frequencies `1/T`, `2/T`, 0; zero phases).
    pub fn to_lissajous(&self) -> LissajousConfig {
        let f = 1.0 / self.period_s;
        LissajousConfig {
            centre_world_m: self.centre_world_m,
            amplitudes_m: [self.amplitude_x_m, self.amplitude_y_m, 0.0],
            frequencies_hz: [f, 2.0 * f, 0.0],
            phases_rad: [0.0; 3],
            yaw: self.yaw.clone(),
            start_s: self.start_s,
            stop_s: self.stop_s,
            ramp_s: self.ramp_s,
            ramp_out_s: self.ramp_out_s,
        }
    }

    /// Peak speed once ramped in [m/s]: `(2π/T)·√(A_x² + 4A_y²)`, reached at the centre.
    pub fn peak_speed_m_s(&self) -> f64 {
        let omega = std::f64::consts::TAU / self.period_s;
        omega * self.amplitude_x_m.hypot(2.0 * self.amplitude_y_m)
    }
}

/// Rest-to-rest motion through timed waypoints (`kind: waypoints`).
///
/// Between consecutive waypoints position and yaw follow the `profile` transition, so the reference passes each
/// waypoint at its time with zero velocity and acceleration (and zero jerk with `minimum_snap`), and all of them
/// are continuous. Before the first waypoint's time the reference holds it; after the last it holds the last.
///
/// ```yaml
/// kind: waypoints
/// start_s: 1.0
/// waypoints:
///   - {time_s: 0.0, position_world_m: [0.0, 0.0, 1.0]}
///   - {time_s: 3.0, position_world_m: [1.0, 0.0, 1.5], yaw_rad: 1.57}
///   - {time_s: 6.0, position_world_m: [0.0, 0.0, 1.0]}
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WaypointsConfig {
    /// Waypoints in increasing time (at least one).
    pub waypoints: Vec<WaypointConfig>,
    /// Shape of each transition (default `minimum_snap`).
    #[serde(default)]
    pub profile: TransitionProfile,
    /// Time this trajectory becomes active [s] (default 0); waypoint times count from it.
    #[serde(default)]
    pub start_s: f64,
    /// Time it stops [s] (default: none). A stop before the last waypoint's time freezes the reference mid-way.
    #[serde(default)]
    pub stop_s: Option<f64>,
}

/// One waypoint of a [`WaypointsConfig`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WaypointConfig {
    /// Time the waypoint is reached, after the trajectory's `start_s` [s], ≥ 0 (required).
    pub time_s: f64,
    /// Position, world ENU [m] (required).
    pub position_world_m: [f64; 3],
    /// Yaw at the waypoint [rad] (default 0). Not wrapped: going from 3.0 to −3.0 turns 6 rad; write 3.28 to turn
    /// the short way.
    #[serde(default)]
    pub yaw_rad: f64,
}

/// Yaw reference of hover, circle, Lissajous and figure-8 trajectories, tagged by `kind`.
///
/// Yaw is reported unwrapped (a constant rate keeps increasing past π); the controller wraps the yaw error.
/// The trajectory's ramps scale the yaw motion too: the rate ramps from 0 to `yaw_rate_rad_s`, the oscillation
/// amplitude from 0 to `amplitude_rad`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum YawConfig {
    /// Constant yaw (`kind: fixed`).
    Fixed {
        /// Yaw angle [rad] (default 0).
        #[serde(default)]
        yaw_rad: f64,
    },
    /// Constant yaw rate, for yaw excitation (`kind: constant_rate`).
    ConstantRate {
        /// Yaw at the trajectory's start [rad] (default 0).
        #[serde(default)]
        initial_yaw_rad: f64,
        /// Yaw rate [rad/s] (required; positive turns counter-clockwise seen from above).
        yaw_rate_rad_s: f64,
    },
    /// Sinusoidal yaw `centre + A·sin(2π (t − start_s)/T + φ)` (`kind: oscillation`).
    Oscillation {
        /// Mean yaw [rad] (default 0).
        #[serde(default)]
        centre_yaw_rad: f64,
        /// Amplitude [rad] (required).
        amplitude_rad: f64,
        /// Period [s], > 0 (required).
        period_s: f64,
        /// Phase [rad] (default 0).
        #[serde(default)]
        phase_rad: f64,
    },
}

impl Default for YawConfig {
    /// Fixed yaw of 0 rad (facing world +x).
    fn default() -> Self {
        Self::Fixed { yaw_rad: 0.0 }
    }
}

impl YawConfig {
    /// Check the fields; `path` names this yaw block in errors (e.g. `reference[0].yaw`).
    pub fn validate(&self, path: &str) -> Result<(), TrajectoryError> {
        match self {
            Self::Fixed { yaw_rad } => finite(path, "yaw_rad", *yaw_rad),
            Self::ConstantRate { initial_yaw_rad, yaw_rate_rad_s } => {
                finite(path, "initial_yaw_rad", *initial_yaw_rad)?;
                finite(path, "yaw_rate_rad_s", *yaw_rate_rad_s)
            }
            Self::Oscillation { centre_yaw_rad, amplitude_rad, period_s, phase_rad } => {
                finite(path, "centre_yaw_rad", *centre_yaw_rad)?;
                finite(path, "amplitude_rad", *amplitude_rad)?;
                positive(path, "period_s", *period_s)?;
                finite(path, "phase_rad", *phase_rad)
            }
        }
    }
}

/// An invalid field of a reference-trajectory configuration: which field, and what is wrong with it.
///
/// Displays as e.g. `reference[1].stop_s (1.0) must be after start_s (3.0)`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field} {problem}")]
pub struct TrajectoryError {
    /// Path of the offending field, e.g. `reference[2].waypoints[3].time_s`.
    pub field: String,
    /// What is wrong with it.
    pub problem: TrajectoryProblem,
}

impl TrajectoryError {
    fn new(field: impl Into<String>, problem: TrajectoryProblem) -> Self {
        Self { field: field.into(), problem }
    }

    /// The same error with `prefix.` in front of the field path (for embedding in a larger document).
    #[must_use]
    pub fn prefixed(mut self, prefix: &str) -> Self {
        self.field = format!("{prefix}.{}", self.field);
        self
    }
}

/// What is wrong with a field (see [`TrajectoryError`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrajectoryProblem {
    /// A NaN or infinite number.
    #[error("({value:?}) must be finite")]
    NotFinite {
        /// The value given.
        value: f64,
    },
    /// A value that must be strictly positive.
    #[error("({value:?}) must be positive")]
    NotPositive {
        /// The value given.
        value: f64,
    },
    /// A value that must not be negative.
    #[error("({value:?}) must not be negative")]
    Negative {
        /// The value given.
        value: f64,
    },
    /// A list that must have at least one element.
    #[error("must not be empty")]
    Empty,
    /// A time that must come strictly after another.
    #[error("({value:?}) must be after {other} ({other_value:?})")]
    NotAfter {
        /// The value given [s].
        value: f64,
        /// The field it must come after.
        other: String,
        /// That field's value [s].
        other_value: f64,
    },
    /// A time that must not come after another.
    #[error("({value:?}) must not be after {other} ({other_value:?})")]
    After {
        /// The value given [s].
        value: f64,
        /// The field it must not come after.
        other: String,
        /// That field's value [s].
        other_value: f64,
    },
    /// A ramp-out without a stop time to end at.
    #[error("({value:?}) needs stop_s to be set")]
    NeedsStop {
        /// The value given [s].
        value: f64,
    },
    /// Ramp-in and ramp-out longer than the trajectory's active window.
    #[error(
        "({ramp_s:?}) plus ramp_out_s ({ramp_out_s:?}) must fit in the window from start_s to stop_s ({window_s:?} s)"
    )]
    RampsDoNotFit {
        /// Ramp-in [s].
        ramp_s: f64,
        /// Ramp-out [s].
        ramp_out_s: f64,
        /// `stop_s − start_s` [s].
        window_s: f64,
    },
    /// A duration longer than the trajectory's active window.
    #[error("({value:?}) must fit in the window from start_s to stop_s ({window_s:?} s)")]
    DoesNotFit {
        /// The value given [s].
        value: f64,
        /// `stop_s − start_s` [s].
        window_s: f64,
    },
}

fn finite(path: &str, name: &str, value: f64) -> Result<(), TrajectoryError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(TrajectoryError::new(format!("{path}.{name}"), TrajectoryProblem::NotFinite { value }))
    }
}

fn finite3(path: &str, name: &str, value: [f64; 3]) -> Result<(), TrajectoryError> {
    for (i, &v) in value.iter().enumerate() {
        finite(path, &format!("{name}[{i}]"), v)?;
    }
    Ok(())
}

fn positive(path: &str, name: &str, value: f64) -> Result<(), TrajectoryError> {
    finite(path, name, value)?;
    if value > 0.0 {
        Ok(())
    } else {
        Err(TrajectoryError::new(format!("{path}.{name}"), TrajectoryProblem::NotPositive { value }))
    }
}

fn non_negative(path: &str, name: &str, value: f64) -> Result<(), TrajectoryError> {
    finite(path, name, value)?;
    if value >= 0.0 {
        Ok(())
    } else {
        Err(TrajectoryError::new(format!("{path}.{name}"), TrajectoryProblem::Negative { value }))
    }
}
