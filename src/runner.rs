//! The closed-loop runner: flies one scenario and feeds its estimators.
//!
//! Per physics step: apply due events → sample the reference → controller (on truth or sensors) plus injected
//! excitation → rotors → physics step → sensors → (at each estimator's rate, while airborne) estimator updates →
//! (at the recording rate) one trace sample → crash checks. A crash or a non-finite state ends the flight with
//! outcome `crashed` or `diverged`; everything recorded up to then is kept.

use nalgebra::{Vector3, Vector4};
use quadest_estimator::{Estimator, Inputs, MotorModel, RotorModel, Sample};
use quadest_sim::adaptive::CertaintyEquivalence;
use quadest_sim::controller::{NavState, Setpoint, steps_per_tick};
use quadest_sim::esc::EscTelemetry;
use quadest_sim::mpu6050::dlpf::{Dlpf, DlpfDesign, DlpfSensor};
use quadest_sim::rig::{Rig, RigConfig, RigStep, nav_from_truth};
use quadest_sim::signals::SignalSet;
use quadest_sim::state::RigidState;
use quadest_sim::trajectory::Reference;
use quadest_sim::vehicle::ModelParams;
use quadest_sim::vehicle::VehicleParams;
use quadest_sim::wind::Wind;
use quadest_sim::world::{InitialState, World, WorldConfig};

use crate::scenario::{AttitudeSource, EventSpec, Feedback, InputSource, Scenario};
use crate::sensors::SensorSuite;
use crate::trace::{EstimatorTrace, Trace};

/// How a flight ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// Flew the whole duration.
    Completed,
    /// Hit the ground too hard or flipped.
    Crashed {
        /// When [s].
        time_s: f64,
        /// What happened.
        reason: String,
    },
    /// The state became non-finite or left the arena.
    Diverged {
        /// When [s].
        time_s: f64,
        /// What happened.
        reason: String,
    },
}

impl Outcome {
    /// `completed`, `crashed` or `diverged`.
    pub fn label(&self) -> &'static str {
        match self {
            Outcome::Completed => "completed",
            Outcome::Crashed { .. } => "crashed",
            Outcome::Diverged { .. } => "diverged",
        }
    }
}

impl std::fmt::Display for Outcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Outcome::Completed => write!(f, "completed"),
            Outcome::Crashed { time_s, reason } => write!(f, "crashed at t = {time_s:.3} s: {reason}"),
            Outcome::Diverged { time_s, reason } => write!(f, "diverged at t = {time_s:.3} s: {reason}"),
        }
    }
}

/// Why a scenario could not be run at all (as opposed to a flight that crashed).
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// Building the simulation failed (the scenario was not validated, or an event made the vehicle impossible).
    #[error("cannot build the simulation: {0}")]
    Build(String),
    /// A flight log was asked for but the estimators do not all see the same samples.
    #[error("a flight log needs every estimator to share rate_hz, inputs and attitude ({0})")]
    LogNeedsCommonSamples(String),
}

/// Estimates at one estimator tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EstimatePoint {
    /// Time [s].
    pub time_s: f64,
    /// Estimate a1…a7.
    pub estimate: [f64; 7],
    /// Truth a1…a7 at that time.
    pub truth: [f64; 7],
}

/// Everything one estimator did over a flight.
#[derive(Debug, Clone, PartialEq)]
pub struct EstimatorRun {
    /// Name from the scenario.
    pub name: String,
    /// Law name.
    pub law: String,
    /// Estimates at every tick while airborne.
    pub history: Vec<EstimatePoint>,
    /// Final λmin per block.
    pub lambda_min: [f64; 4],
    /// Final relative standard error of each parameter's least-squares estimate from the monitor's data [1]
    /// (the scale-free verdict's measure; `ExcitationReport::relative_standard_error`), infinite before the
    /// monitor has enough data.
    pub relative_standard_error: [f64; 7],
    /// Which verdict decides "excited" for this estimator.
    pub criterion: quadest_estimator::ExcitationCriterion,
    /// When each block first exceeded its threshold [s].
    pub first_excited_s: [Option<f64>; 4],
    /// True when the estimate became non-finite (the estimator diverged); updates stopped there.
    pub diverged: bool,
    /// Samples that updated the law (the first sample after a start or a gap only primes the filters).
    pub updates: u64,
}

/// Tracking and actuation figures of a flight.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FlightStats {
    /// Flown duration [s].
    pub duration_s: f64,
    /// RMS position error against the reference [m].
    pub rms_tracking_error_m: f64,
    /// Largest position error [m].
    pub max_tracking_error_m: f64,
    /// Time spent with any mixer saturation [s].
    pub saturation_s: f64,
    /// Of which with the yaw torque reduced [s].
    pub saturation_yaw_s: f64,
    /// Of which with the roll/pitch torques reduced [s].
    pub saturation_roll_pitch_s: f64,
    /// Of which with the collective thrust clamped [s].
    pub saturation_collective_s: f64,
    /// Peak speed [m/s].
    pub peak_speed_m_s: f64,
}

/// Result of one run.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// How the flight ended.
    pub outcome: Outcome,
    /// Flight figures.
    pub stats: FlightStats,
    /// One entry per estimator, in scenario order.
    pub estimators: Vec<EstimatorRun>,
    /// Recorded signals.
    pub trace: Trace,
    /// Samples fed to the estimators, when [`RunOptions::capture_log`] was set.
    pub log: Vec<LogRow>,
}

struct EstimatorSlot {
    estimator: Estimator,
    divider: u64,
    inputs: InputSource,
    attitude: AttitudeSource,
    run: EstimatorRun,
    /// Sum of the inputs held over the physics steps since this estimator's last sample, and their count: the
    /// sample carries their mean (the inputs change every control step, the estimator samples every `divider`).
    input_sum: Vector4<f64>,
    input_steps: u32,
    /// How this estimator's inputs are made from what the flight controller has.
    input_model: SlotInputModel,
    /// The gyro-DLPF model the inputs pass (U1, U2, U3 in the first filter, U4 in the second), if aligned.
    alignment: Option<Box<(Dlpf, Dlpf)>>,
}

/// An estimator's input model, with its state.
enum SlotInputModel {
    /// The controller's command (or the applied truth): nothing to model.
    Direct,
    /// The mixer's per-rotor thrust commands through the nominal motor model.
    Motor(MotorModel),
    /// ESC telemetry through the nominal rotor constants.
    Rpm(RotorModel),
}

impl EstimatorSlot {
    /// The inputs this estimator sees for the physics step just flown, from the rig's step and the telemetry.
    fn step_inputs(&mut self, rig_step: &RigStep, rpm: Option<&Vector4<f64>>, dt_s: f64) -> Vector4<f64> {
        let u = match (&mut self.input_model, self.inputs) {
            (SlotInputModel::Motor(model), _) => {
                inputs_vector(&model.step(&rig_step.rotors.commanded_thrusts_n.into(), dt_s))
            }
            (SlotInputModel::Rpm(model), _) => match rpm {
                Some(w) => inputs_vector(&model.inputs_from_speeds(&(*w).into())),
                None => Vector4::from_element(f64::NAN),
            },
            (SlotInputModel::Direct, InputSource::Applied) => rig_step.rotors.applied_inputs,
            (SlotInputModel::Direct, _) => rig_step.commanded_inputs,
        };
        match &mut self.alignment {
            Some(filters) => {
                let a = filters.0.push(Vector3::new(u[0], u[1], u[2]));
                let b = filters.1.push(Vector3::new(u[3], 0.0, 0.0));
                Vector4::new(a.x, a.y, a.z, b.x)
            }
            None => u,
        }
    }
}

fn inputs_vector(u: &Inputs) -> Vector4<f64> {
    Vector4::new(u.u1_n, u.u2_n, u.u3_n, u.u4_n_m)
}

fn build(message: impl std::fmt::Display) -> RunError {
    RunError::Build(message.to_string())
}

/// Options of a run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RunOptions {
    /// Seed of the run's random streams (the scenario seed for a single run).
    pub run_seed: u64,
    /// Fill the trace (false: leave it empty, for Monte Carlo and benchmarks).
    pub record: bool,
    /// Keep every sample fed to the estimators ([`RunResult::log`]), for flight-log export. Needs every estimator
    /// to share one rate and one input and attitude source (they then see identical samples).
    pub capture_log: bool,
}

/// One estimator sample as fed, with what the simulator knew at that instant (for flight-log export).
#[derive(Debug, Clone, PartialEq)]
pub struct LogRow {
    /// The sample every estimator was fed.
    pub sample: Sample,
    /// Mocap position [m], world frame.
    pub position_world_m: Vector3<f64>,
    /// Truth a1…a7.
    pub truth: [f64; 7],
    /// Each estimator's estimate after this sample (scenario order; NaN once diverged).
    pub estimates: Vec<[f64; 7]>,
}

/// Physics settings that flights sharing one world must agree on.
fn world_config(scenario: &Scenario) -> WorldConfig {
    WorldConfig {
        dt_s: 1.0 / scenario.physics.rate_hz,
        gravity_m_s2: scenario.physics.gravity_m_s2,
        ground: true,
        solver_iterations: scenario.physics.solver_iterations,
        ..WorldConfig::default()
    }
}

/// Spacing of batched vehicles along world x [m] (they never interact; spacing only keeps the broad phase idle).
pub const BATCH_SPACING_M: f64 = 100.0;

/// One vehicle's flight through a scenario, in a world it may share with other flights.
struct Flight<'s> {
    scenario: &'s Scenario,
    options: RunOptions,
    dt: f64,
    g: f64,
    total_steps: u64,
    vehicle: VehicleParams,
    rig: Rig,
    reference: Reference,
    signals: SignalSet,
    sensors: SensorSuite,
    /// ESC rotor-speed telemetry (`sensors.rpm`), stepped with the rotors' true speeds.
    esc: Option<EscTelemetry>,
    estimators: Vec<EstimatorSlot>,
    events: Vec<(f64, &'s EventSpec)>,
    next_event: usize,
    gusts: Vec<(f64, f64, Vector3<f64>)>,
    record_divider: u64,
    stats: FlightStats,
    sq_error_sum: f64,
    outcome: Option<Outcome>,
    steps_done: u64,
    latest_estimates: Vec<[f64; 7]>,
    latest_lambda: Vec<[f64; 4]>,
    latest_rse: Vec<[f64; 7]>,
    trace: Trace,
    log: Vec<LogRow>,
    // Per-step hand-over from `before_step` to `after_step`.
    truth_before: RigidState,
    setpoint: Setpoint,
    rig_step: Option<RigStep>,
    // Issue 14: the air, and the estimator (index) whose estimates the controller uses.
    wind: Wind,
    adaptation: Option<(usize, CertaintyEquivalence)>,
    latest_excited: Vec<[bool; 4]>,
}

fn event_time(e: &EventSpec) -> f64 {
    match e {
        EventSpec::Payload { time_s, .. }
        | EventSpec::InertiaChange { time_s, .. }
        | EventSpec::MotorDegradation { time_s, .. } => *time_s,
        EventSpec::WindGust { start_s, .. } => *start_s,
    }
}

impl<'s> Flight<'s> {
    fn new(
        scenario: &'s Scenario,
        options: RunOptions,
        world: &mut World,
        origin_world_m: Vector3<f64>,
    ) -> Result<Self, RunError> {
        let physics_rate_hz = scenario.physics.rate_hz;
        let g = scenario.physics.gravity_m_s2;
        let vehicle = scenario.vehicle.clone();
        let [x0, y0, z0] = scenario.initial.position_m;
        let z_start = if scenario.initial.in_air { z0 } else { vehicle.landing_gear_height_m };
        let initial = InitialState {
            world_from_body: nalgebra::UnitQuaternion::from_euler_angles(0.0, 0.0, scenario.initial.yaw_rad),
            ..InitialState::at_rest(Vector3::new(x0, y0, z_start))
        };
        let rig_config = RigConfig {
            vehicle: vehicle.clone(),
            rotors: scenario.rotors.clone(),
            controller: scenario.controller.gains.clone(),
            controller_params: scenario.controller.model.nominal_params(&vehicle),
            initial,
            start_in_hover: scenario.initial.in_air,
            aero: scenario.aero.clone(),
        };
        let rig = Rig::new(world, &rig_config, origin_world_m).map_err(build)?;
        let reference = match &scenario.excitation.reference {
            Some(config) => Reference::new(config).map_err(build)?,
            None => Reference::hover(
                Vector3::new(x0, y0, z0.max(vehicle.landing_gear_height_m + 0.5)),
                scenario.initial.yaw_rad,
            ),
        };
        let signals =
            SignalSet::new(&scenario.excitation.signals, scenario.controller.gains.rate_loop_hz, options.run_seed)
                .map_err(build)?;
        let truth0 = *world.state(rig.id()).map_err(build)?;
        let sensors =
            SensorSuite::new(&scenario.sensors, physics_rate_hz, g, options.run_seed, &truth0).map_err(build)?;
        let esc = match &scenario.sensors.rpm {
            Some(config) => Some(
                EscTelemetry::new(config, physics_rate_hz, options.run_seed, &rig.rotors().output().speeds_rad_s)
                    .map_err(build)?,
            ),
            None => None,
        };

        let mut estimators = Vec::with_capacity(scenario.estimators.len());
        for spec in &scenario.estimators {
            let config = spec
                .to_config(physics_rate_hz)
                .map_err(|(f, r)| build(format!("estimator {}: {f}: {r}", spec.name)))?;
            estimators.push(EstimatorSlot {
                estimator: Estimator::new(&config).map_err(build)?,
                divider: steps_per_tick("rate_hz", spec.rate_hz, physics_rate_hz).map_err(build)?,
                inputs: spec.inputs,
                attitude: spec.attitude,
                run: EstimatorRun {
                    name: spec.name.clone(),
                    law: spec.law.name().to_owned(),
                    history: Vec::new(),
                    lambda_min: [0.0; 4],
                    relative_standard_error: [f64::INFINITY; 7],
                    criterion: spec.excitation.criterion(),
                    first_excited_s: [None; 4],
                    diverged: false,
                    updates: 0,
                },
                input_sum: Vector4::zeros(),
                input_steps: 0,
                input_model: match (spec.inputs, &spec.rotor_model) {
                    (InputSource::MotorModel, Some(m)) => {
                        SlotInputModel::Motor(MotorModel::new(RotorModel::new(&m.to_config()).map_err(build)?))
                    }
                    (InputSource::Rpm, Some(m)) => SlotInputModel::Rpm(RotorModel::new(&m.to_config()).map_err(build)?),
                    (InputSource::MotorModel | InputSource::Rpm, None) => {
                        return Err(build(format!(
                            "estimator {}: inputs: {} needs rotor_model",
                            spec.name,
                            spec.inputs.name()
                        )));
                    }
                    _ => SlotInputModel::Direct,
                },
                alignment: match &spec.input_alignment {
                    Some(a) => {
                        let design = DlpfDesign::cached(DlpfSensor::Gyro, a.gyro_dlpf_cfg).ok_or_else(|| {
                            build(format!(
                                "estimator {}: no gyro DLPF design for DLPF_CFG {}",
                                spec.name, a.gyro_dlpf_cfg
                            ))
                        })?;
                        let hover = rig.rotors().output().applied_inputs;
                        let (mut f0, mut f1) = (Dlpf::new(design), Dlpf::new(design));
                        f0.settle_at(Vector3::new(hover[0], hover[1], hover[2]));
                        f1.settle_at(Vector3::new(hover[3], 0.0, 0.0));
                        Some(Box::new((f0, f1)))
                    }
                    None => None,
                },
            });
        }
        if options.capture_log {
            if estimators.is_empty() {
                return Err(RunError::LogNeedsCommonSamples("the scenario has no estimator".into()));
            }
            let first = &estimators[0];
            if let Some(other) = estimators
                .iter()
                .find(|e| e.divider != first.divider || e.inputs != first.inputs || e.attitude != first.attitude)
            {
                return Err(RunError::LogNeedsCommonSamples(format!(
                    "{} differs from {}",
                    other.run.name, first.run.name
                )));
            }
        }
        let record_divider =
            steps_per_tick("recording.rate_hz", scenario.recording.rate_hz, physics_rate_hz).map_err(build)?;
        let mut trace = Trace::default();
        if options.record {
            trace.estimators = estimators
                .iter()
                .map(|e| EstimatorTrace { name: e.run.name.clone(), law: e.run.law.clone(), ..Default::default() })
                .collect();
        }
        let mut events: Vec<(f64, &EventSpec)> = scenario.events.iter().map(|e| (event_time(e), e)).collect();
        events.sort_by(|a, b| a.0.total_cmp(&b.0));
        let n = estimators.len();
        let adaptation = match &scenario.controller.use_estimates {
            Some(name) => {
                let k = estimators
                    .iter()
                    .position(|e| &e.run.name == name)
                    .ok_or_else(|| build(format!("controller.use_estimates: no estimator {name:?}")))?;
                let nominal = scenario.controller.model.nominal_params(&vehicle);
                Some((k, CertaintyEquivalence::new(&scenario.controller.adaptation, nominal).map_err(build)?))
            }
            None => None,
        };
        let wind = Wind::new(&scenario.wind, 1.0 / physics_rate_hz, options.run_seed).map_err(build)?;
        Ok(Self {
            scenario,
            options,
            dt: 1.0 / physics_rate_hz,
            g,
            total_steps: (scenario.duration_s * physics_rate_hz).round() as u64,
            vehicle,
            rig,
            reference,
            signals,
            sensors,
            esc,
            estimators,
            events,
            next_event: 0,
            gusts: Vec::new(),
            record_divider,
            stats: FlightStats::default(),
            sq_error_sum: 0.0,
            outcome: None,
            steps_done: 0,
            latest_estimates: vec![[f64::NAN; 7]; n],
            latest_lambda: vec![[f64::NAN; 4]; n],
            latest_rse: vec![[f64::NAN; 7]; n],
            trace,
            log: Vec::new(),
            truth_before: truth0,
            setpoint: Setpoint::hold(truth0.position_world_m),
            rig_step: None,
            wind,
            adaptation,
            latest_excited: vec![[false; 4]; n],
        })
    }

    /// True once the flight has flown its duration or ended early.
    fn is_done(&self) -> bool {
        self.outcome.is_some() || self.steps_done >= self.total_steps
    }

    /// Everything before the physics step: due events, reference, controller, excitation, rotors → wrench.
    fn before_step(&mut self, world: &mut World) -> Result<(), RunError> {
        let id = self.rig.id();
        let t = self.steps_done as f64 * self.dt;
        while self.next_event < self.events.len() && self.events[self.next_event].0 <= t + 0.5 * self.dt {
            match self.events[self.next_event].1 {
                EventSpec::Payload { mass_change_kg, inertia_change_kg_m2, .. } => {
                    self.vehicle.mass_kg += mass_change_kg;
                    for (j, d) in self.vehicle.inertia_kg_m2.iter_mut().zip(inertia_change_kg_m2) {
                        *j += d;
                    }
                    world.set_params(id, &self.vehicle).map_err(build)?;
                }
                EventSpec::InertiaChange { inertia_kg_m2, .. } => {
                    self.vehicle.inertia_kg_m2 = *inertia_kg_m2;
                    world.set_params(id, &self.vehicle).map_err(build)?;
                }
                EventSpec::MotorDegradation { rotor, efficiency, .. } => {
                    self.rig.rotors_mut().set_efficiency(*rotor, *efficiency)
                }
                EventSpec::WindGust { start_s, duration_s, force_world_n, .. } => {
                    self.gusts.push((*start_s, start_s + duration_s, Vector3::from(*force_world_n)))
                }
            }
            self.next_event += 1;
        }
        let wind: Vector3<f64> = self.gusts.iter().filter(|(a, b, _)| t >= *a && t < *b).map(|(_, _, f)| f).sum();
        self.setpoint = self.reference.sample(t).into();
        self.truth_before = *world.state(id).map_err(build)?;
        let nav = match self.scenario.controller.feedback {
            Feedback::Truth => nav_from_truth(&self.truth_before),
            Feedback::Sensors => {
                let m = self.sensors.latest();
                NavState {
                    position_world_m: m.position_world_m,
                    velocity_world_m_s: m.velocity_world_m_s,
                    world_from_body: m.mocap_world_from_body,
                    angular_velocity_body_rad_s: m.gyro_body_rad_s,
                }
            }
        };
        let injected: Vector4<f64> = self.signals.value(t);
        let air_world_m_s = self.wind.velocity_world_m_s();
        self.wind.step();
        self.rig_step = Some(
            self.rig.command_in_wind(world, &nav, &self.setpoint, &injected, &wind, &air_world_m_s).map_err(build)?,
        );
        Ok(())
    }

    /// Everything after the physics step: sensors, statistics, estimators, trace, crash checks.
    fn after_step(&mut self, world: &World) -> Result<(), RunError> {
        let Some(rig_step) = self.rig_step.take() else {
            return Ok(());
        };
        let dt = self.dt;
        let g = self.g;
        let truth = *world.state(self.rig.id()).map_err(build)?;
        self.steps_done += 1;
        let steps_done = self.steps_done;
        let t_after = truth.time_s;
        self.sensors.step(&truth);

        let stats = &mut self.stats;
        let err = (truth.position_world_m - self.setpoint.position_world_m).norm();
        self.sq_error_sum += err * err;
        stats.max_tracking_error_m = stats.max_tracking_error_m.max(err);
        stats.peak_speed_m_s = stats.peak_speed_m_s.max(truth.velocity_world_m_s.norm());
        let saturation = rig_step.rotors.saturation;
        if saturation.any() {
            stats.saturation_s += dt;
        }
        if saturation.yaw {
            stats.saturation_yaw_s += dt;
        }
        if saturation.roll_pitch {
            stats.saturation_roll_pitch_s += dt;
        }
        if saturation.collective {
            stats.saturation_collective_s += dt;
        }

        // Airborne decision, from what the flight controller knows: all sensors delivering, thrust commanded above
        // half the nominal weight and the mocap altitude clear of the ground.
        let m = *self.sensors.latest();
        let airborne = m.complete
            && rig_step.commanded_inputs[0] > 0.5 * self.scenario.vehicle.mass_kg * g
            && m.position_world_m.z > self.scenario.vehicle.landing_gear_height_m + 0.05;

        let truth_params: [f64; 7] = self.vehicle.model_params().into();
        let mut fed: Option<Sample> = None;
        let rpm = self.esc.as_mut().map(|esc| *esc.step(&rig_step.rotors.speeds_rad_s));
        for (k, slot) in self.estimators.iter_mut().enumerate() {
            let u = slot.step_inputs(&rig_step, rpm.as_ref(), dt);
            slot.input_sum += u;
            slot.input_steps += 1;
            if !airborne || slot.run.diverged {
                slot.input_sum = Vector4::zeros();
                slot.input_steps = 0;
                continue;
            }
            if !steps_done.is_multiple_of(slot.divider) {
                continue;
            }
            let u = slot.input_sum / f64::from(slot.input_steps);
            slot.input_sum = Vector4::zeros();
            slot.input_steps = 0;
            let sample = Sample {
                time_s: t_after,
                body_rates_rad_s: m.gyro_body_rad_s,
                world_from_body: match slot.attitude {
                    AttitudeSource::Mocap => m.mocap_world_from_body,
                    AttitudeSource::AttitudeFilter => m.filter_world_from_body,
                },
                velocity_world_m_s: m.velocity_world_m_s,
                specific_force_body_m_s2: Some(m.accel_body_m_s2),
                inputs: Inputs { u1_n: u[0], u2_n: u[1], u3_n: u[2], u4_n_m: u[3] },
                gravity_m_s2: g,
            };
            fed = Some(sample);
            match slot.estimator.update(&sample) {
                Ok(d) => {
                    let estimate: [f64; 7] = d.estimate.into();
                    if estimate.iter().all(|v| v.is_finite()) {
                        slot.run.history.push(EstimatePoint { time_s: t_after, estimate, truth: truth_params });
                        slot.run.lambda_min = d.excitation.lambda_min;
                        slot.run.relative_standard_error = d.excitation.relative_standard_error;
                        slot.run.updates = d.updates;
                        slot.run.first_excited_s = d.excitation.first_excited_s;
                        self.latest_estimates[k] = estimate;
                        self.latest_lambda[k] = d.excitation.lambda_min;
                        self.latest_rse[k] = d.excitation.relative_standard_error;
                        self.latest_excited[k] = d.excitation.excited;
                    } else {
                        slot.run.diverged = true;
                    }
                }
                Err(_) => slot.run.diverged = true,
            }
        }
        if let Some((k, ce)) = &mut self.adaptation {
            let slot = &self.estimators[*k];
            let usable = airborne && !slot.run.diverged && !slot.run.history.is_empty();
            let estimate = usable.then(|| ModelParams::from(self.latest_estimates[*k]));
            let excited = if usable { self.latest_excited[*k] } else { [false; 4] };
            self.rig.controller_mut().set_params(ce.step(t_after, dt, estimate.as_ref(), excited));
        }
        if self.options.capture_log
            && let Some(sample) = fed
        {
            let estimates = self
                .estimators
                .iter()
                .zip(&self.latest_estimates)
                .map(|(e, est)| if e.run.diverged { [f64::NAN; 7] } else { *est })
                .collect();
            self.log.push(LogRow { sample, position_world_m: m.position_world_m, truth: truth_params, estimates });
        }

        if self.options.record && steps_done.is_multiple_of(self.record_divider) {
            let trace = &mut self.trace;
            let q = truth.world_from_body.quaternion().coords;
            let out = &rig_step.rotors;
            trace.time_s.push(t_after);
            trace.position_world_m.push(truth.position_world_m.into());
            trace.world_from_body_xyzw.push([q.x, q.y, q.z, q.w]);
            trace.velocity_world_m_s.push(truth.velocity_world_m_s.into());
            trace.reference_position_world_m.push(self.setpoint.position_world_m.into());
            trace.rates_true_body_rad_s.push(truth.angular_velocity_body_rad_s.into());
            trace.gyro_body_rad_s.push(m.gyro_body_rad_s.into());
            trace.specific_force_true_body_m_s2.push(truth.specific_force_body_m_s2(g).into());
            trace.accel_body_m_s2.push(m.accel_body_m_s2.into());
            trace.inputs_commanded.push(rig_step.commanded_inputs.into());
            trace.inputs_applied.push(out.applied_inputs.into());
            trace.rotor_speeds_rad_s.push(out.speeds_rad_s.into());
            trace.rotor_speeds_telemetry_rad_s.push(rpm.map_or([f64::NAN; 4], Into::into));
            trace.truth_params.push(truth_params);
            for (k, et) in trace.estimators.iter_mut().enumerate() {
                et.estimates.push(self.latest_estimates[k]);
                et.lambda_min_blocks.push(self.latest_lambda[k]);
                et.relative_standard_error.push(self.latest_rse[k]);
                et.active.push(airborne && !self.estimators[k].run.diverged);
            }
        }
        self.outcome = self.check_safety(&truth, t_after);
        Ok(())
    }

    /// Crash and divergence checks on the true state.
    fn check_safety(&self, truth: &RigidState, t: f64) -> Option<Outcome> {
        let safety = &self.scenario.safety;
        if !truth.is_finite() {
            return Some(Outcome::Diverged { time_s: t, reason: "the vehicle state became non-finite".into() });
        }
        if truth.position_world_m.norm() > safety.max_distance_m {
            return Some(Outcome::Diverged {
                time_s: t,
                reason: format!("left the {} m arena", safety.max_distance_m),
            });
        }
        // cos(tilt) is the world z component of the body z axis; compare cosines (no acos per step).
        let cos_tilt = (truth.world_from_body * Vector3::z()).z;
        if cos_tilt < safety.max_tilt_deg.to_radians().cos() {
            let tilt_deg = cos_tilt.clamp(-1.0, 1.0).acos().to_degrees();
            return Some(Outcome::Crashed { time_s: t, reason: format!("tilted {tilt_deg:.0}° (flipped)") });
        }
        let gear_clearance_m = truth.position_world_m.z - self.vehicle.landing_gear_height_m;
        let impact = -self.truth_before.velocity_world_m_s.z;
        if gear_clearance_m < 0.01 && impact > safety.crash_speed_m_s {
            return Some(Outcome::Crashed { time_s: t, reason: format!("hit the ground at {impact:.2} m/s") });
        }
        None
    }

    fn finish(self) -> RunResult {
        let mut stats = self.stats;
        stats.duration_s = self.steps_done as f64 * self.dt;
        stats.rms_tracking_error_m =
            if self.steps_done > 0 { (self.sq_error_sum / self.steps_done as f64).sqrt() } else { 0.0 };
        RunResult {
            outcome: self.outcome.unwrap_or(Outcome::Completed),
            stats,
            estimators: self.estimators.into_iter().map(|e| e.run).collect(),
            trace: self.trace,
            log: self.log,
        }
    }
}

/// What a recording of `scenario` (whose file text is `yaml`) shows before it is flown: name, text, seed and the
/// vehicle's rotor positions; the outcome is left empty for the run to fill in.
pub fn recording_meta(scenario: &Scenario, yaml: &str) -> crate::trace::RecordingMeta {
    let rotors = quadest_sim::rotor::Mixer::new(&scenario.rotors, scenario.vehicle.arm_length_m);
    crate::trace::RecordingMeta {
        scenario_name: scenario.name.clone(),
        scenario_yaml: yaml.to_owned(),
        seed: scenario.seed,
        outcome: String::new(),
        // A validated scenario always has a mixer; without one the drawing falls back to the body box.
        rotor_positions_body_m: rotors.map_or([[0.0; 3]; 4], |m| m.rotor_positions_body_m().map(|p| p.into())),
        arm_length_m: scenario.vehicle.arm_length_m,
    }
}

/// Names of the scenario's estimators, in the order of the run's trace.
pub fn estimator_names(scenario: &Scenario) -> Vec<String> {
    scenario.estimators.iter().map(|e| e.name.clone()).collect()
}

/// Flies `scenario` (already validated) once, alone in its world.
pub fn run(scenario: &Scenario, options: RunOptions) -> Result<RunResult, RunError> {
    run_observed(scenario, options, &mut |_| {})
}

/// [`run`], handing `observer` the trace each time a recording sample has been added to it (never when
/// [`RunOptions::record`] is off) — e.g. to stream the recording while the vehicle flies.
pub fn run_observed(
    scenario: &Scenario,
    options: RunOptions,
    observer: &mut dyn FnMut(&Trace),
) -> Result<RunResult, RunError> {
    let mut results = fly_batch(&[(scenario, options)], &[Vector3::zeros()], &mut |_, trace| observer(trace))?;
    results.pop().ok_or_else(|| build("no result"))
}

/// Flies several runs side by side in one rapier world (Monte Carlo batching). `origins_world_m[i]` places run
/// `i`; vehicles never interact, so each result is the same as flying that run alone at the same origin. All runs
/// must share the physics settings (rate, gravity, solver iterations) of the first.
pub fn run_batch(
    runs: &[(&Scenario, RunOptions)],
    origins_world_m: &[Vector3<f64>],
) -> Result<Vec<RunResult>, RunError> {
    fly_batch(runs, origins_world_m, &mut |_, _| {})
}

/// [`run_batch`], handing `observer` (run index, trace) each time a recording sample was added to a run's trace.
fn fly_batch(
    runs: &[(&Scenario, RunOptions)],
    origins_world_m: &[Vector3<f64>],
    observer: &mut dyn FnMut(usize, &Trace),
) -> Result<Vec<RunResult>, RunError> {
    let Some((first, _)) = runs.first() else {
        return Ok(Vec::new());
    };
    if origins_world_m.len() != runs.len() {
        return Err(build(format!("{} origins for {} runs", origins_world_m.len(), runs.len())));
    }
    let config = world_config(first);
    if let Some((odd, _)) = runs.iter().find(|(s, _)| world_config(s) != config) {
        return Err(build(format!("run {} has other physics settings than run {} in one batch", odd.name, first.name)));
    }
    let mut world = World::new(config).map_err(build)?;
    let mut flights = Vec::with_capacity(runs.len());
    for ((scenario, options), origin) in runs.iter().zip(origins_world_m) {
        flights.push(Flight::new(scenario, *options, &mut world, *origin)?);
    }
    loop {
        let mut active = 0;
        for flight in flights.iter_mut() {
            if flight.is_done() {
                continue;
            }
            flight.before_step(&mut world)?;
            active += 1;
        }
        if active == 0 {
            break;
        }
        world.step();
        for (index, flight) in flights.iter_mut().enumerate() {
            let was_running = flight.rig_step.is_some();
            let samples = flight.trace.len();
            flight.after_step(&world)?;
            if flight.trace.len() != samples {
                observer(index, &flight.trace);
            }
            if was_running && flight.is_done() {
                world.retire(flight.rig.id()).map_err(build)?;
            }
        }
    }
    Ok(flights.into_iter().map(Flight::finish).collect())
}

/// Ground-truth parameters of the scenario's vehicle before any event.
pub fn initial_truth(vehicle: &VehicleParams) -> [f64; 7] {
    vehicle.model_params().into()
}
