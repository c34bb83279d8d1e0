//! PX4 ULog files, read with PX4's own parser, the `px4-ulog` crate (`docs/real-flights.md` § PX4).
//!
//! Topics (instance 0; times from each message's `timestamp` [µs], the gyro's `timestamp_sample` when present):
//! - body rates: `vehicle_angular_velocity.xyz[0..2]`, else `sensor_combined.gyro_rad[0..2]` [rad/s, FRD], or the
//!   one [`GyroTopic`] names. They differ: `vehicle_angular_velocity` is PX4's bias-corrected rate after its
//!   low-pass (`IMU_GYRO_CUTOFF`, and the notch filters), whose delay the regressor does not model;
//!   `sensor_combined.gyro_rad` is the gyro before those filters;
//! - attitude: `vehicle_attitude.q[0..3]` (w, x, y, z; Hamilton; rotates FRD body vectors into NED), optional;
//! - velocity: `vehicle_local_position.vx/vy/vz` [m/s, NED], optional;
//! - accelerometer: `sensor_combined.accelerometer_m_s2[0..2]` [m/s², FRD, −g on z at rest], optional;
//! - motor outputs: for a `rotor_speed` model `esc_status.esc[i].esc_rpm` [rpm]; for a `command_curve` model
//!   `actuator_motors.control[i]` (normalised 0…1, NaN when disarmed), else `actuator_outputs.output[i]` (PWM µs);
//! - battery: `battery_status.voltage_v` [V], optional.
//!
//! Conversions: body FRD → FLU (x, −y, −z); world NED → ENU (e, n, −d); attitude
//! q_ENU_FLU = q_ENU_NED ⊗ q_NED_FRD ⊗ q_FRD_FLU ([`super::ned_frd_to_enu_flu`]). The accelerometer's −g on z (FRD)
//! becomes +g on z (FLU).

use px4_ulog::full_parser::{Completeness, MultiId, SomeVec, read_file};
use px4_ulog::stream_parser::LogParser;

use super::{Channels, ImportError, Imported, Series, assemble, frd_to_flu, ned_frd_to_enu_flu, ned_to_enu};
use crate::vehicle_file::{RotorModelSpec, VehicleFile};

/// The import's note on body rates from `vehicle_angular_velocity`.
const GYRO_FILTERED_NOTE: &str = "body rates from `vehicle_angular_velocity`: PX4's filtered rate (IMU_GYRO_CUTOFF \
     low-pass and notches, whose delay the regressor does not model; `quadest import px4 --gyro sensor-combined` \
     takes the gyro before them)";
/// The import's note on body rates from `sensor_combined`.
const GYRO_RAW_NOTE: &str = "body rates from `sensor_combined.gyro_rad`: the gyro before PX4's rate filters";

/// The first 7 bytes of every ULog file.
const ULOG_MAGIC: [u8; 7] = [0x55, 0x4c, 0x6f, 0x67, 0x01, 0x12, 0x35];

/// The ULog header: magic (7 bytes), version (1 byte), start time [µs] (8 bytes).
const ULOG_HEADER_BYTES: usize = 16;

/// Where a ULog that the parser refused goes wrong: walks the record framing (u16 payload size, u8 type, payload)
/// after the 16-byte header and feeds one record at a time to a fresh parser, so the first record the parser
/// rejects, or the one the end of the file cuts, is named with its byte offset. `None` when every record parses
/// (the failure is then not tied to one record).
fn locate_failure(bytes: &[u8]) -> Option<String> {
    let mut parser = LogParser::default();
    let header = bytes.get(..ULOG_HEADER_BYTES)?;
    if let Err(e) = parser.consume_bytes(header) {
        return Some(format!("byte 0: the ULog header is refused: {}", e.description));
    }
    let mut offset = ULOG_HEADER_BYTES;
    while offset < bytes.len() {
        let Some(&[lo, hi, kind]) = bytes.get(offset..offset + 3) else {
            return Some(format!(
                "byte {offset}: the file ends inside a message header ({} of 3 bytes; truncated log)",
                bytes.len() - offset
            ));
        };
        let end = offset + 3 + usize::from(u16::from_le_bytes([lo, hi]));
        let shown_kind =
            if kind.is_ascii_graphic() { format!("'{}'", char::from(kind)) } else { format!("0x{kind:02x}") };
        let Some(record) = bytes.get(offset..end) else {
            return Some(format!(
                "byte {offset}: the file ends inside a message (type {shown_kind}, {} bytes, {} present; truncated log: \
                 power loss or SD card pulled?)",
                end - offset,
                bytes.len() - offset
            ));
        };
        if let Err(e) = parser.consume_bytes(record) {
            return Some(format!(
                "byte {offset}: message of type {shown_kind} ({} bytes) refused: {}",
                end - offset,
                e.description
            ));
        }
        offset = end;
    }
    None
}

type Topic = std::collections::HashMap<String, SomeVec>;

/// Times [s] and the values of each requested field.
type Fields = (Vec<f64>, Vec<Vec<f64>>);

fn as_f64(v: &SomeVec) -> Vec<f64> {
    match v {
        SomeVec::Int8(v) => v.iter().map(|&x| f64::from(x)).collect(),
        SomeVec::UInt8(v) => v.iter().map(|&x| f64::from(x)).collect(),
        SomeVec::Int16(v) => v.iter().map(|&x| f64::from(x)).collect(),
        SomeVec::UInt16(v) => v.iter().map(|&x| f64::from(x)).collect(),
        SomeVec::Int32(v) => v.iter().map(|&x| f64::from(x)).collect(),
        SomeVec::UInt32(v) => v.iter().map(|&x| f64::from(x)).collect(),
        SomeVec::Int64(v) => v.iter().map(|&x| x as f64).collect(),
        SomeVec::UInt64(v) => v.iter().map(|&x| x as f64).collect(),
        SomeVec::Float(v) => v.iter().map(|&x| f64::from(x)).collect(),
        SomeVec::Double(v) => v.clone(),
        SomeVec::Bool(v) => v.iter().map(|&x| f64::from(u8::from(x))).collect(),
        SomeVec::Char(v) => v.iter().map(|&x| f64::from(u32::from(x))).collect(),
    }
}

struct Log<'a> {
    path: &'a str,
    messages: &'a std::collections::HashMap<String, std::collections::HashMap<MultiId, Topic>>,
}

impl Log<'_> {
    fn topic(&self, name: &str) -> Option<&Topic> {
        self.messages.get(name).and_then(|m| m.get(&MultiId::new(0)))
    }

    fn missing(&self, what: String, needed_for: &str) -> ImportError {
        let mut topics: Vec<&String> = self.messages.keys().collect();
        topics.sort();
        let shown: Vec<String> = topics.iter().take(40).map(|s| format!("`{s}`")).collect();
        ImportError::Missing {
            path: self.path.to_owned(),
            what,
            needed_for: needed_for.to_owned(),
            hint: format!("; the log has topics {}{}", shown.join(", "), if topics.len() > 40 { ", …" } else { "" }),
        }
    }

    /// Times [s] and fields of `topic` (each field converted to f64), or which field is missing.
    fn fields(&self, topic: &str, fields: &[String], time_field: &str) -> Result<Option<Fields>, ImportError> {
        let Some(t) = self.topic(topic) else { return Ok(None) };
        let time = t
            .get(time_field)
            .or_else(|| t.get("timestamp"))
            .ok_or_else(|| self.missing(format!("field `{topic}.timestamp`"), "the sample times"))?;
        let times: Vec<f64> = as_f64(time).into_iter().map(|us| us * 1e-6).collect();
        let mut out = Vec::with_capacity(fields.len());
        for f in fields {
            let v = t.get(f).ok_or_else(|| self.missing(format!("field `{topic}.{f}`"), "the import"))?;
            let v = as_f64(v);
            if v.len() != times.len() {
                return Err(ImportError::Corrupt {
                    path: self.path.to_owned(),
                    position: format!("message `{topic}`"),
                    message: format!("field `{f}` has {} values for {} timestamps", v.len(), times.len()),
                });
            }
            out.push(v);
        }
        Ok(Some((times, out)))
    }

    fn vector3(
        &self,
        topic: &str,
        fields: [&str; 3],
        time_field: &str,
        convert: fn([f64; 3]) -> [f64; 3],
    ) -> Result<Option<Series<[f64; 3]>>, ImportError> {
        let names: Vec<String> = fields.iter().map(|s| (*s).to_owned()).collect();
        Ok(self.fields(topic, &names, time_field)?.map(|(t, v)| {
            Series::from_pairs(
                &format!("{topic}.{}", fields.join(",")),
                t.iter().enumerate().map(|(i, &t)| (t, convert([v[0][i], v[1][i], v[2][i]]))),
            )
        }))
    }
}

/// Which topic gives the body rates.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum GyroTopic {
    /// `vehicle_angular_velocity` when the log has it, else `sensor_combined` (default).
    #[default]
    Auto,
    /// `vehicle_angular_velocity.xyz`: PX4's filtered, bias-corrected body rate (the controller's input).
    VehicleAngularVelocity,
    /// `sensor_combined.gyro_rad`: the gyro before PX4's rate filters.
    SensorCombined,
}

/// Imports a PX4 ULog with `vehicle`'s rotor model (see the module documentation), the body rates from
/// [`GyroTopic::Auto`].
///
/// # Errors
/// As [`import_with`].
pub fn import(path: &std::path::Path, vehicle: &VehicleFile) -> Result<Imported, ImportError> {
    import_with(path, vehicle, GyroTopic::Auto)
}

/// Imports a PX4 ULog with `vehicle`'s rotor model, the body rates from `gyro`.
///
/// # Errors
/// [`ImportError::Corrupt`] for a file without the ULog magic or version, or one the parser refuses, truncated or with a malformed record
/// (naming the byte offset of the record at fault and the parser's reason); [`ImportError::Missing`] naming a missing topic or field; as
/// [`assemble`].
pub fn import_with(path: &std::path::Path, vehicle: &VehicleFile, gyro: GyroTopic) -> Result<Imported, ImportError> {
    let shown = path.display().to_string();
    let bytes = std::fs::metadata(path).map_err(|source| ImportError::Read { path: shown.clone(), source })?.len();
    if bytes > super::MAX_INPUT_BYTES {
        return Err(ImportError::TooLarge { path: shown, bytes });
    }
    let corrupt = |position: String, message: String| ImportError::Corrupt { path: shown.clone(), position, message };
    let mut header = [0_u8; ULOG_HEADER_BYTES];
    let got = std::fs::File::open(path)
        .and_then(|mut f| {
            let mut n = 0;
            while n < header.len() {
                match std::io::Read::read(&mut f, &mut header[n..])? {
                    0 => break,
                    k => n += k,
                }
            }
            Ok(n)
        })
        .map_err(|source| ImportError::Read { path: shown.clone(), source })?;
    if let Some(i) = (0..ULOG_MAGIC.len()).find(|&i| i >= got || header[i] != ULOG_MAGIC[i]) {
        return Err(corrupt(
            format!("byte {i}"),
            "not a ULog file (no ULog magic `ULog\\x01\\x12\\x35` at the start)".into(),
        ));
    }
    if got < ULOG_HEADER_BYTES {
        return Err(corrupt(
            format!("byte {got}"),
            format!("the file ends inside the {ULOG_HEADER_BYTES}-byte ULog header (truncated log)"),
        ));
    }
    // The version byte follows the magic; ULog defines versions 0 and 1.
    if header[7] > 1 {
        return Err(corrupt("byte 7".into(), format!("unknown ULog version {} (versions 0 and 1 exist)", header[7])));
    }
    // Say which record a refused file fails at (a second pass, only on failure); the located message carries the
    // parser's own reason, so `message` is only used when no single record is to blame.
    let locate = |fallback: String, message: String| -> ImportError {
        match std::fs::read(path).ok().as_deref().and_then(locate_failure) {
            Some(located) => match located.split_once(": ") {
                Some((position, what)) => corrupt(position.to_owned(), what.to_owned()),
                None => corrupt(fallback, message),
            },
            None => corrupt(fallback, message),
        }
    };
    // The parser panics on some hostile inputs rather than returning an error: contain that to an error.
    let parsed = std::panic::catch_unwind(|| read_file(&shown))
        .map_err(|_| locate("byte 0".into(), "the ULog parser gave up on this file (not a ULog, or corrupt)".into()))?
        .map_err(|e| match e.kind() {
            std::io::ErrorKind::NotFound | std::io::ErrorKind::PermissionDenied => {
                ImportError::Read { path: shown.clone(), source: e }
            }
            _ => locate("byte 0".into(), format!("not a readable ULog: {e}")),
        })?;
    match &parsed.completeness {
        Completeness::Complete => {}
        Completeness::Truncated => {
            return Err(locate(
                format!("byte {bytes}"),
                "the file ends inside a message (truncated log: power loss or SD card pulled?)".into(),
            ));
        }
        Completeness::MalformedRecord(what) => {
            return Err(locate("data section".into(), format!("malformed record: {what}")));
        }
    }
    if parsed.messages.is_empty() {
        return Err(corrupt(
            format!("byte {bytes}"),
            "the log ends before its first data message (no topic was logged; truncated log?)".into(),
        ));
    }
    let log = Log { path: &shown, messages: &parsed.messages };

    let filtered =
        || log.vector3("vehicle_angular_velocity", ["xyz[0]", "xyz[1]", "xyz[2]"], "timestamp_sample", frd_to_flu);
    let raw = || log.vector3("sensor_combined", ["gyro_rad[0]", "gyro_rad[1]", "gyro_rad[2]"], "timestamp", frd_to_flu);
    let (rates, gyro_note) = match gyro {
        GyroTopic::Auto => match filtered()? {
            Some(s) => (Some(s), GYRO_FILTERED_NOTE),
            None => (raw()?, GYRO_RAW_NOTE),
        },
        GyroTopic::VehicleAngularVelocity => (filtered()?, GYRO_FILTERED_NOTE),
        GyroTopic::SensorCombined => (raw()?, GYRO_RAW_NOTE),
    };
    let wanted = match gyro {
        GyroTopic::Auto => "topic `vehicle_angular_velocity` or `sensor_combined`",
        GyroTopic::VehicleAngularVelocity => "topic `vehicle_angular_velocity` (asked for by the gyro choice)",
        GyroTopic::SensorCombined => "topic `sensor_combined` (asked for by the gyro choice)",
    };
    let rates = rates.ok_or_else(|| log.missing(wanted.into(), "body rates"))?;
    let attitude = log
        .fields("vehicle_attitude", &["q[0]", "q[1]", "q[2]", "q[3]"].map(String::from), "timestamp")?
        .map(|(t, v)| {
            Series::from_pairs(
                "vehicle_attitude.q",
                t.iter().enumerate().map(|(i, &t)| (t, ned_frd_to_enu_flu([v[0][i], v[1][i], v[2][i], v[3][i]]))),
            )
        });
    let velocity = log.vector3("vehicle_local_position", ["vx", "vy", "vz"], "timestamp", ned_to_enu)?;
    let accel = log.vector3(
        "sensor_combined",
        ["accelerometer_m_s2[0]", "accelerometer_m_s2[1]", "accelerometer_m_s2[2]"],
        "timestamp",
        frd_to_flu,
    )?;
    let n = vehicle.rotors.len();
    let (topic, fields, scale): (&str, Vec<String>, f64) = match vehicle.rotor_model {
        RotorModelSpec::RotorSpeed { .. } => {
            ("esc_status", (0..n).map(|i| format!("esc[{i}].esc_rpm")).collect(), 2.0 * std::f64::consts::PI / 60.0)
        }
        RotorModelSpec::CommandCurve { .. }
            if log.topic("actuator_motors").is_some() || log.topic("actuator_outputs").is_none() =>
        {
            ("actuator_motors", (0..n).map(|i| format!("control[{i}]")).collect(), 1.0)
        }
        RotorModelSpec::CommandCurve { .. } => {
            ("actuator_outputs", (0..n).map(|i| format!("output[{i}]")).collect(), 1.0)
        }
    };
    let (times, values) = log
        .fields(topic, &fields, "timestamp")?
        .ok_or_else(|| log.missing(format!("topic `{topic}`"), &format!("the inputs ({})", vehicle.input_kind())))?;
    let motors = Series::from_pairs(
        &format!("{topic}.{}", fields.join(",")),
        times.iter().enumerate().map(|(i, &t)| (t, values.iter().map(|v| v[i] * scale).collect())),
    );
    let battery = log
        .fields("battery_status", &["voltage_v".to_owned()], "timestamp")?
        .map(|(t, v)| Series::from_pairs("battery_status.voltage_v", t.into_iter().zip(v[0].iter().copied())));
    let channels = Channels {
        gyro_rad_s: rates,
        world_from_body: attitude,
        velocity_world_m_s: velocity,
        specific_force_body_m_s2: accel,
        motors,
        battery_v: battery,
    };
    let mut imported = assemble(&shown, &channels, vehicle)?;
    imported.notes.insert(0, "PX4 ULog: body FRD → FLU, world NED → ENU, attitude q_NED_FRD → q_ENU_FLU".into());
    imported.notes.insert(1, gyro_note.into());
    Ok(imported)
}
