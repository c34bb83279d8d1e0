//! Rerun recording of a run: a [`Trace`] sent as columns on the `sim_time` timeline, with the scenario as
//! recording properties and a blueprint built in code.
//!
//! [`record`] sends to a stream the caller owns (a viewer, a file, or [`RecordingStream::disabled`], which costs
//! nothing); [`write_rrd`] writes one self-contained `.rrd` file — recording store and blueprint store together —
//! atomically. Every sample is on the `sim_time` duration timeline only: data goes out with `send_columns` and
//! static logs, which never add the wall-clock `log_time` or the `log_tick` timelines.
//!
//! Entity tree (`{i}` = 1…7, `{k}` = 1…4, `{axis}` = x, y, z, `{estimator}` = the scenario's estimator name):
//!
//! | path | what |
//! |---|---|
//! | `world` | ENU view coordinates (z up) |
//! | `world/vehicle` | pose per sample (translation + quaternion), body axes; static `body`, `arms`, `rotors` |
//! | `world/trajectory`, `world/reference` | flown and reference paths (static line strips) |
//! | `world/reference/setpoint` | reference position per sample |
//! | `params/a{i}/truth`, `params/a{i}/{estimator}`, `params/a{i}/{estimator}/error` | true value, estimate, estimate − truth |
//! | `excitation/{estimator}/{block}/lambda_min` | λmin of the blocks `a1`, `a2_a3`, `a4_a5`, `a6_a7` of P |
//! | `estimators/{estimator}/active` | 1 while the estimator is fed (airborne), else 0 |
//! | `sensors/gyro/{axis}`, `truth/rates/{axis}` | gyro reading and true body rate |
//! | `sensors/accel/{axis}`, `truth/specific_force/{axis}` | accelerometer reading and true specific force |
//! | `truth/velocity/{axis}` | true velocity, world frame |
//! | `inputs/commanded/U{k}`, `inputs/applied/U{k}` | commanded (with excitation) and applied inputs |
//! | `motors/{k}/speed` | rotor speed |
//!
//! Recording properties: `scenario` (`name`, `yaml`, `seed`) and `run` (`outcome`, `samples`,
//! `quadest_version`), plus the recording name `"{scenario} (seed {seed})"`.
//!
//! Non-finite samples (NaN before a sensor's first reading or an estimator's first update) are left out of their
//! own series, so a series may hold fewer samples than the trace; the other series are unaffected.

mod blueprint;
mod paths;
mod send;

use std::fs;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use rerun::RecordingStream;
use rerun::blueprint::BlueprintActivation;
use rerun::external::re_log_encoding::EncodeError;

pub use self::blueprint::blueprint;
use crate::trace::{RecordingMeta, Trace};

/// Name of the only timeline of a recording: simulated time, a duration in seconds from the start of the run.
pub const SIM_TIMELINE: &str = "sim_time";

/// Prefix of the rerun application id (`quadest_{scenario}`).
pub const APPLICATION_ID_PREFIX: &str = "quadest";

/// Why a run could not be recorded.
#[derive(Debug, thiserror::Error)]
pub enum RecordingError {
    /// A trace column does not have one entry per time sample.
    #[error("trace column `{column}` has {len} samples but `time_s` has {expected}")]
    ColumnLength {
        /// Column name (e.g. `estimators[rls].estimates`).
        column: String,
        /// Its length.
        len: usize,
        /// Number of time samples.
        expected: usize,
    },
    /// An estimator name cannot be an entity path component of its own.
    #[error("estimator name {name:?} cannot be recorded: {reason}")]
    EstimatorName {
        /// The name.
        name: String,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// rerun could not serialise the data of an entity.
    #[error("cannot serialise the data for {entity}: {source}")]
    Serialize {
        /// Entity path.
        entity: String,
        /// rerun's reason.
        source: rerun::SerializationError,
    },
    /// The stream refused the data of an entity.
    #[error("cannot send the data for {entity}: {source}")]
    Send {
        /// Entity path.
        entity: String,
        /// rerun's reason.
        source: rerun::RecordingStreamError,
    },
    /// The blueprint could not be built.
    #[error("cannot build the blueprint: {source}")]
    Blueprint {
        /// rerun's reason.
        source: rerun::RecordingStreamError,
    },
    /// The recording stream for a file could not be created.
    #[error("cannot create a recording stream for {path}: {source}")]
    Stream {
        /// Final file path.
        path: PathBuf,
        /// rerun's reason.
        source: rerun::RecordingStreamError,
    },
    /// Recording into the stream for a file failed.
    #[error("cannot record {path}: {source}")]
    Record {
        /// Final file path.
        path: PathBuf,
        /// What failed.
        source: Box<RecordingError>,
    },
    /// The recording could not be encoded as `.rrd`.
    #[error("cannot encode {path}: {source}")]
    Encode {
        /// Final file path.
        path: PathBuf,
        /// rerun's reason.
        source: EncodeError,
    },
    /// The path names no file.
    #[error("{path} does not name a file")]
    NoFileName {
        /// The path given.
        path: PathBuf,
    },
    /// The parent directory could not be created.
    #[error("cannot create directory {path}: {source}")]
    CreateDir {
        /// Directory path.
        path: PathBuf,
        /// I/O reason.
        source: std::io::Error,
    },
    /// The temporary file could not be written (it has been removed).
    #[error("cannot write {path} (through temporary file {temp}): {source}")]
    Write {
        /// Final file path.
        path: PathBuf,
        /// Temporary file path, in the same directory.
        temp: PathBuf,
        /// I/O reason.
        source: std::io::Error,
    },
    /// The complete temporary file could not be renamed to its final path (it has been removed).
    #[error("cannot move {temp} to {path}: {source}")]
    Rename {
        /// Final file path.
        path: PathBuf,
        /// Temporary file path, in the same directory.
        temp: PathBuf,
        /// I/O reason.
        source: std::io::Error,
    },
}

/// Rerun application id of a scenario's recordings: `quadest_{scenario}` (`quadest` without a name); rerun
/// normalises characters it does not accept to `-` (and then appends a short hash).
///
/// The viewer keys its default blueprint by application id, so each scenario keeps its own layout.
pub fn application_id(meta: &RecordingMeta) -> rerun::ApplicationId {
    if meta.scenario_name.is_empty() {
        rerun::ApplicationId::from(APPLICATION_ID_PREFIX)
    } else {
        rerun::ApplicationId::new_or_unknown(format!("{APPLICATION_ID_PREFIX}_{}", meta.scenario_name))
    }
}

/// Recording id derived from the scenario name and seed only (`{scenario}-seed-{seed}`), so re-runs of one
/// scenario and seed carry the same id. One viewer merges files with equal ids into one recording: to compare two
/// runs of the same scenario and seed (e.g. before and after a code change), open them in separate viewers.
pub fn recording_id(meta: &RecordingMeta) -> String {
    format!("{}-seed-{}", meta.scenario_name, meta.seed)
}

/// Sends `trace` and `meta` to `rec`: properties, static geometry, every series as columns, and the blueprint.
///
/// Returns at once after checking the trace when `rec` is disabled. Sending never adds `log_time`/`log_tick`; the
/// stream's own settings for them do not matter. The blueprint is skipped when the `RERUN` environment variable
/// turns logging off (rerun would then build no blueprint store).
///
/// # Errors
/// [`RecordingError::ColumnLength`] or [`RecordingError::EstimatorName`] for an inconsistent trace; rerun's
/// serialisation or stream errors otherwise.
pub fn record(rec: &RecordingStream, trace: &Trace, meta: &RecordingMeta) -> Result<(), RecordingError> {
    check(trace)?;
    if !rec.is_enabled() {
        return Ok(());
    }
    let sender = send::Sender::new(rec, &trace.time_s);
    sender.properties(meta, trace.len())?;
    sender.world(trace, meta)?;
    sender.signals(trace)?;
    sender.estimators(trace)?;
    if rerun::decide_logging_enabled(true) {
        blueprint(trace)
            .send(rec, BlueprintActivation { make_active: true, make_default: true })
            .map_err(|source| RecordingError::Blueprint { source })?;
    }
    Ok(())
}

/// Writes `trace` as one `.rrd` file at `path` (recording and blueprint stores together) and returns `path`.
///
/// The parent directory is created if needed. The file is encoded in memory, written and synced to a temporary
/// file in the same directory, then renamed over `path`, so a failure leaves no partial file (and no temporary
/// file). The stream is enabled whatever the `RERUN` environment variable says: writing a file was asked for.
///
/// # Errors
/// [`RecordingError::Record`] wrapping a [`record`] error; otherwise an error naming `path` (and the temporary
/// file) with the encoding or I/O reason.
pub fn write_rrd(path: &Path, trace: &Trace, meta: &RecordingMeta) -> Result<PathBuf, RecordingError> {
    let bytes = encode(path, trace, meta)?;
    write_atomically(path, &bytes)
}

/// Writes `bytes` to `path` through a synced temporary file in the same directory and a rename, creating the
/// directory if needed; a failure leaves neither a partial file nor the temporary one.
pub(crate) fn write_atomically(path: &Path, bytes: &[u8]) -> Result<PathBuf, RecordingError> {
    let file_name = path.file_name().ok_or_else(|| RecordingError::NoFileName { path: path.to_path_buf() })?;
    let dir = match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
    };
    fs::create_dir_all(dir).map_err(|source| RecordingError::CreateDir { path: dir.to_path_buf(), source })?;

    let temp = dir.join(temp_file_name(file_name));
    if let Err(source) = write_synced(&temp, bytes) {
        remove_quietly(&temp);
        return Err(RecordingError::Write { path: path.to_path_buf(), temp, source });
    }
    if let Err(source) = fs::rename(&temp, path) {
        remove_quietly(&temp);
        return Err(RecordingError::Rename { path: path.to_path_buf(), temp, source });
    }
    Ok(path.to_path_buf())
}

/// Records into an in-memory stream and encodes it as `.rrd` bytes.
fn encode(path: &Path, trace: &Trace, meta: &RecordingMeta) -> Result<Vec<u8>, RecordingError> {
    let (rec, storage) = rerun::RecordingStreamBuilder::new(application_id(meta))
        .recording_id(recording_id(meta))
        .enabled(true)
        .memory()
        .map_err(|source| RecordingError::Stream { path: path.to_path_buf(), source })?;
    rec.set_log_time_enabled(false);
    rec.set_log_tick_enabled(false);
    record(&rec, trace, meta)
        .map_err(|source| RecordingError::Record { path: path.to_path_buf(), source: source.into() })?;
    storage.drain_as_bytes().map_err(|source| RecordingError::Encode { path: path.to_path_buf(), source })
}

/// Checks that every column has one entry per time sample and that estimator names are usable path components.
fn check(trace: &Trace) -> Result<(), RecordingError> {
    let expected = trace.len();
    let length = |column: &str, len: usize| {
        if len == expected {
            Ok(())
        } else {
            Err(RecordingError::ColumnLength { column: column.to_owned(), len, expected })
        }
    };
    length("position_world_m", trace.position_world_m.len())?;
    length("world_from_body_xyzw", trace.world_from_body_xyzw.len())?;
    length("velocity_world_m_s", trace.velocity_world_m_s.len())?;
    length("reference_position_world_m", trace.reference_position_world_m.len())?;
    length("rates_true_body_rad_s", trace.rates_true_body_rad_s.len())?;
    length("gyro_body_rad_s", trace.gyro_body_rad_s.len())?;
    length("specific_force_true_body_m_s2", trace.specific_force_true_body_m_s2.len())?;
    length("accel_body_m_s2", trace.accel_body_m_s2.len())?;
    length("inputs_commanded", trace.inputs_commanded.len())?;
    length("inputs_applied", trace.inputs_applied.len())?;
    length("rotor_speeds_rad_s", trace.rotor_speeds_rad_s.len())?;
    length("truth_params", trace.truth_params.len())?;

    let mut seen = std::collections::HashSet::new();
    for estimator in &trace.estimators {
        let name = &estimator.name;
        let invalid = |reason| Err(RecordingError::EstimatorName { name: name.clone(), reason });
        if name.is_empty() {
            return invalid("empty");
        }
        if name == paths::TRUTH {
            return invalid("`truth` is the path of the true parameters");
        }
        if !seen.insert(name.as_str()) {
            return invalid("two estimators have this name");
        }
        length(&format!("estimators[{name}].estimates"), estimator.estimates.len())?;
        length(&format!("estimators[{name}].lambda_min_blocks"), estimator.lambda_min_blocks.len())?;
        length(&format!("estimators[{name}].active"), estimator.active.len())?;
    }
    Ok(())
}

/// A hidden temporary name beside the final file, unique per process and call.
fn temp_file_name(file_name: &std::ffi::OsStr) -> PathBuf {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let mut name = std::ffi::OsString::from(".");
    name.push(file_name);
    name.push(format!(".{}.{n}.tmp", std::process::id()));
    PathBuf::from(name)
}

/// Creates `path` (which must not exist), writes `bytes` and syncs them to disk.
fn write_synced(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut file = fs::OpenOptions::new().write(true).create_new(true).open(path)?;
    file.write_all(bytes)?;
    file.sync_all()
}

/// Best-effort clean-up of a temporary file after a failure: the original error is the one reported, and a file
/// that cannot be removed right after being created is left (hidden, named after the process) rather than masking it.
fn remove_quietly(path: &Path) {
    let _ignored = fs::remove_file(path);
}
