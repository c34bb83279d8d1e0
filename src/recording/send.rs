//! Sending a [`Trace`] to a stream: one `send_columns` call per series, static geometry and styles once.
//!
//! Samples that are not finite (NaN before a sensor's first sample or before an estimator first runs) are dropped
//! from their own series only, so every series holds exactly its finite samples on the `sim_time` timeline.

use std::sync::Arc;

use rerun::datatypes::Rgba32;
use rerun::external::arrow::array::UInt64Array;
use rerun::{
    AnyValues, Boxes3D, Color, Ellipsoids3D, EntityPath, FillMode, LineStrips3D, Points3D, RecordingStream, Scalars,
    SerializedComponentColumn, SeriesLines, TimeColumn, Transform3D, TransformAxes3D, ViewCoordinates,
};

use super::paths::{self, AXES, LAMBDA_BLOCKS, NUM_PARAMS};
use super::{RecordingError, SIM_TIMELINE};
use crate::trace::{RecordingMeta, Trace};

/// Colour of true values.
const TRUTH_COLOR: Rgba32 = Rgba32::from_rgb(200, 200, 200);
/// Colours of estimators (cycled), measured and commanded series.
const PALETTE: [Rgba32; 6] = [
    Rgba32::from_rgb(230, 120, 20),
    Rgba32::from_rgb(40, 130, 230),
    Rgba32::from_rgb(60, 180, 75),
    Rgba32::from_rgb(190, 80, 200),
    Rgba32::from_rgb(220, 50, 50),
    Rgba32::from_rgb(20, 180, 180),
];
/// Colours of x, y, z.
const AXIS_COLORS: [Rgba32; 3] =
    [Rgba32::from_rgb(220, 60, 60), Rgba32::from_rgb(60, 180, 75), Rgba32::from_rgb(40, 130, 230)];

/// Arm length drawn when the metadata carries none [m].
const FALLBACK_ARM_LENGTH_M: f64 = 0.25;

/// Sends columns of one trace on the `sim_time` timeline.
pub(super) struct Sender<'a> {
    rec: &'a RecordingStream,
    time_s: &'a [f64],
}

impl<'a> Sender<'a> {
    /// A sender for samples taken at `time_s`.
    pub(super) fn new(rec: &'a RecordingStream, time_s: &'a [f64]) -> Self {
        Self { rec, time_s }
    }

    /// The samples whose time and value are finite, as (times, values).
    fn finite<T>(&self, values: impl IntoIterator<Item = T>, keep: impl Fn(&T) -> bool) -> (Vec<f64>, Vec<T>) {
        self.time_s.iter().zip(values).filter(|(t, v)| t.is_finite() && keep(v)).map(|(&t, v)| (t, v)).unzip()
    }

    /// Sends `columns` (one row per entry of `times_s`) on the `sim_time` timeline; nothing when there is no row.
    fn send(
        &self,
        entity: &EntityPath,
        times_s: Vec<f64>,
        columns: rerun::SerializationResult<impl Iterator<Item = SerializedComponentColumn>>,
    ) -> Result<(), RecordingError> {
        if times_s.is_empty() {
            return Ok(());
        }
        let columns = columns.map_err(|source| RecordingError::Serialize { entity: entity.to_string(), source })?;
        let time = TimeColumn::new_duration_secs(SIM_TIMELINE, times_s);
        self.rec
            .send_columns(entity.clone(), [time], columns)
            .map_err(|source| RecordingError::Send { entity: entity.to_string(), source })
    }

    /// Logs static data (geometry, styles) once.
    fn send_static(&self, entity: &EntityPath, data: &dyn rerun::AsComponents) -> Result<(), RecordingError> {
        self.rec
            .log_static(entity.clone(), data)
            .map_err(|source| RecordingError::Send { entity: entity.to_string(), source })
    }

    /// One scalar series: its finite samples, plus a static legend name and colour.
    fn scalars(
        &self,
        entity: &EntityPath,
        label: &str,
        color: Rgba32,
        values: impl IntoIterator<Item = f64>,
    ) -> Result<(), RecordingError> {
        let (times_s, values) = self.finite(values, |v| v.is_finite());
        self.send_static(entity, &SeriesLines::new().with_names([label]).with_colors([Color::from(color)]))?;
        self.send(entity, times_s, Scalars::new(values).columns_of_unit_batches())
    }

    /// Recording name and the properties `scenario` (name, yaml, seed) and `run` (outcome, samples).
    pub(super) fn properties(&self, meta: &RecordingMeta, samples: usize) -> Result<(), RecordingError> {
        let properties = EntityPath::properties().to_string();
        let send_error = |source| RecordingError::Send { entity: properties.clone(), source };
        self.rec.send_recording_name(format!("{} (seed {})", meta.scenario_name, meta.seed)).map_err(send_error)?;
        let scenario = AnyValues::default()
            .with_component::<rerun::components::Text>("name", [meta.scenario_name.as_str()])
            .with_component::<rerun::components::Text>("yaml", [meta.scenario_yaml.as_str()])
            .with_component_from_data("seed", Arc::new(UInt64Array::from(vec![meta.seed])));
        self.rec.send_property("scenario", &scenario).map_err(send_error)?;
        let run = AnyValues::default()
            .with_component::<rerun::components::Text>("outcome", [meta.outcome.as_str()])
            .with_component_from_data("samples", Arc::new(UInt64Array::from(vec![samples as u64])))
            .with_component::<rerun::components::Text>("quadest_version", [env!("CARGO_PKG_VERSION")]);
        self.rec.send_property("run", &run).map_err(send_error)
    }

    /// `world/**`: frame convention, vehicle body (static) and pose, flown and reference paths.
    pub(super) fn world(&self, trace: &Trace, meta: &RecordingMeta) -> Result<(), RecordingError> {
        self.send_static(&paths::world(), &ViewCoordinates::RIGHT_HAND_Z_UP())?;
        self.vehicle_body(meta)?;

        let poses = trace.position_world_m.iter().zip(&trace.world_from_body_xyzw);
        let (times_s, poses) = self.finite(poses, |(p, q)| all_finite(*p) && all_finite(*q));
        let pose = Transform3D::update_fields()
            .with_many_translation(poses.iter().map(|(p, _)| to_f32(p)))
            .with_many_quaternion(poses.iter().map(|(_, q)| rerun::Quaternion::from_xyzw(to_f32(q))));
        self.send(&paths::vehicle(), times_s, pose.columns_of_unit_batches())?;

        let radius = (0.01 * arm_length_m(meta)) as f32;
        self.send_static(
            &paths::trajectory(),
            &LineStrips3D::new(finite_runs(&trace.position_world_m))
                .with_radii([radius])
                .with_colors([Color::from(PALETTE[0])]),
        )?;
        self.send_static(
            &paths::reference(),
            &LineStrips3D::new(finite_runs(&trace.reference_position_world_m))
                .with_radii([radius])
                .with_colors([Color::from(TRUTH_COLOR)]),
        )?;

        let setpoint = paths::reference_setpoint();
        let (times_s, setpoints) = self.finite(&trace.reference_position_world_m, |p| all_finite(*p));
        self.send_static(
            &setpoint,
            &Points3D::update_fields().with_radii([3.0 * radius]).with_colors([Color::from(TRUTH_COLOR)]),
        )?;
        let points = Points3D::new(setpoints.into_iter().map(to_f32));
        self.send(&setpoint, times_s, points.columns_of_unit_batches())
    }

    /// Static body drawing in the body frame (FLU): axes, centre box, arms, rotor discs labelled 1…4.
    fn vehicle_body(&self, meta: &RecordingMeta) -> Result<(), RecordingError> {
        let arm = arm_length_m(meta);
        self.send_static(&paths::vehicle(), &TransformAxes3D::new(arm as f32))?;
        let half = [0.25 * arm, 0.25 * arm, 0.08 * arm];
        self.send_static(
            &paths::vehicle_part("body"),
            &Boxes3D::from_half_sizes([to_f32(&half)])
                .with_colors([Color::from(TRUTH_COLOR)])
                .with_fill_mode(FillMode::Solid),
        )?;
        let rotors: Vec<[f32; 3]> = meta.rotor_positions_body_m.iter().map(to_f32).collect();
        if rotors.iter().all(|r| r.iter().all(|&c| c == 0.0)) || !rotors.iter().flatten().all(|c| c.is_finite()) {
            return Ok(()); // No (usable) rotor geometry: the box and axes show the pose.
        }
        self.send_static(
            &paths::vehicle_part("arms"),
            &LineStrips3D::new(rotors.iter().map(|&r| vec![[0.0_f32; 3], r]))
                .with_radii([(0.03 * arm) as f32])
                .with_colors([Color::from(TRUTH_COLOR)]),
        )?;
        let prop_radius = (0.4 * arm) as f32;
        self.send_static(
            &paths::vehicle_part("rotors"),
            &Ellipsoids3D::from_centers_and_half_sizes(
                rotors.iter().copied(),
                rotors.iter().map(|_| [prop_radius, prop_radius, 0.05 * prop_radius]),
            )
            .with_labels((1..=rotors.len()).map(|k| k.to_string()))
            .with_colors(PALETTE.iter().take(rotors.len()).map(|&c| Color::from(c)))
            .with_fill_mode(FillMode::Solid),
        )
    }

    /// Sensors beside truth, inputs, motors and true velocity.
    pub(super) fn signals(&self, trace: &Trace) -> Result<(), RecordingError> {
        for (k, &axis) in AXES.iter().enumerate() {
            self.scalars(&paths::gyro(axis), &format!("gyro {axis}"), PALETTE[0], column(&trace.gyro_body_rad_s, k))?;
            self.scalars(
                &paths::rates_truth(axis),
                &format!("true rate {axis}"),
                TRUTH_COLOR,
                column(&trace.rates_true_body_rad_s, k),
            )?;
            self.scalars(&paths::accel(axis), &format!("accel {axis}"), PALETTE[0], column(&trace.accel_body_m_s2, k))?;
            self.scalars(
                &paths::specific_force_truth(axis),
                &format!("true specific force {axis}"),
                TRUTH_COLOR,
                column(&trace.specific_force_true_body_m_s2, k),
            )?;
            self.scalars(
                &paths::velocity_truth(axis),
                &format!("v{axis}"),
                AXIS_COLORS[k],
                column(&trace.velocity_world_m_s, k),
            )?;
        }
        for (k, &motor_color) in PALETTE[..4].iter().enumerate() {
            self.scalars(
                &paths::input_commanded(k),
                &format!("U{} commanded", k + 1),
                PALETTE[1],
                column(&trace.inputs_commanded, k),
            )?;
            self.scalars(
                &paths::input_applied(k),
                &format!("U{} applied", k + 1),
                PALETTE[0],
                column(&trace.inputs_applied, k),
            )?;
            self.scalars(
                &paths::motor_speed(k),
                &format!("motor {}", k + 1),
                motor_color,
                column(&trace.rotor_speeds_rad_s, k),
            )?;
        }
        Ok(())
    }

    /// True parameters, estimates, their errors, λmin per block and whether each estimator was fed.
    pub(super) fn estimators(&self, trace: &Trace) -> Result<(), RecordingError> {
        for i in 0..NUM_PARAMS {
            self.scalars(&paths::param_truth(i), "truth", TRUTH_COLOR, column(&trace.truth_params, i))?;
        }
        for (e, estimator) in trace.estimators.iter().enumerate() {
            let name = estimator.name.as_str();
            let color = PALETTE[e % PALETTE.len()];
            for i in 0..NUM_PARAMS {
                self.scalars(&paths::param_estimate(i, name), name, color, column(&estimator.estimates, i))?;
                let errors = estimator.estimates.iter().zip(&trace.truth_params).map(|(est, truth)| est[i] - truth[i]);
                self.scalars(&paths::param_error(i, name), &format!("{name} error"), color, errors)?;
            }
            for (b, &block) in LAMBDA_BLOCKS.iter().enumerate() {
                self.scalars(
                    &paths::lambda_min(name, block),
                    &format!("λmin {block}"),
                    PALETTE[b % PALETTE.len()],
                    column(&estimator.lambda_min_blocks, b),
                )?;
            }
            let active = estimator.active.iter().map(|&fed| if fed { 1.0 } else { 0.0 });
            self.scalars(&paths::estimator_active(name), name, color, active)?;
        }
        Ok(())
    }
}

/// Component `k` of every row.
fn column<const N: usize>(rows: &[[f64; N]], k: usize) -> impl Iterator<Item = f64> + '_ {
    rows.iter().map(move |row| row[k])
}

/// True when every component is finite.
fn all_finite(values: &[f64]) -> bool {
    values.iter().all(|v| v.is_finite())
}

/// Narrowing for the viewer's f32 geometry (positions, quaternions); numerics stay f64.
fn to_f32<const N: usize>(values: &[f64; N]) -> [f32; N] {
    values.map(|v| v as f32)
}

/// The points split into runs of finite samples (a non-finite sample breaks the line).
fn finite_runs(points: &[[f64; 3]]) -> Vec<Vec<[f32; 3]>> {
    let mut runs = Vec::new();
    let mut run = Vec::new();
    for p in points {
        if all_finite(p) {
            run.push(to_f32(p));
        } else if !run.is_empty() {
            runs.push(std::mem::take(&mut run));
        }
    }
    if !run.is_empty() {
        runs.push(run);
    }
    runs
}

/// Arm length to size the drawing: the metadata's, else the largest rotor distance, else a fallback.
fn arm_length_m(meta: &RecordingMeta) -> f64 {
    if meta.arm_length_m.is_finite() && meta.arm_length_m > 0.0 {
        return meta.arm_length_m;
    }
    let from_rotors =
        meta.rotor_positions_body_m.iter().map(|r| r.iter().map(|c| c * c).sum::<f64>().sqrt()).fold(0.0, f64::max);
    if from_rotors.is_finite() && from_rotors > 0.0 { from_rotors } else { FALLBACK_ARM_LENGTH_M }
}
