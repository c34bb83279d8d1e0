//! Scenario-facing configuration of excitation signals, and its validation.
//!
//! Amplitudes carry the unit of their channel in the field name: `amplitude_n` [N] for the force channels U1–U3,
//! `amplitude_n_m` [N·m] for the torque channel U4. Exactly the one that matches the channel must be given.

use std::fmt;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::prbs;

/// An input channel of the vehicle, as in the paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Channel {
    /// Collective thrust along body z [N] (`u1`).
    U1,
    /// Roll differential thrust [N], acting through the arm length (`u2`).
    U2,
    /// Pitch differential thrust [N], acting through the arm length (`u3`).
    U3,
    /// Yaw torque [N·m] (`u4`).
    U4,
}

impl Channel {
    /// All four channels, in order.
    pub const ALL: [Self; 4] = [Self::U1, Self::U2, Self::U3, Self::U4];

    /// Position of the channel in the input vector `(U1, U2, U3, U4)`: 0…3.
    pub fn index(self) -> usize {
        match self {
            Self::U1 => 0,
            Self::U2 => 1,
            Self::U3 => 2,
            Self::U4 => 3,
        }
    }

    /// Whether the channel is a torque [N·m] (U4) rather than a force [N].
    pub fn is_torque(self) -> bool {
        self == Self::U4
    }

    /// The channel's unit: `"N"` or `"N·m"`.
    pub fn unit(self) -> &'static str {
        if self.is_torque() { "N·m" } else { "N" }
    }
}

impl fmt::Display for Channel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::U1 => "U1",
            Self::U2 => "U2",
            Self::U3 => "U3",
            Self::U4 => "U4",
        })
    }
}

/// The excitation signals added to the commanded inputs U1…U4 (default: none).
///
/// ```yaml
/// signals:
///   - kind: multisine
///     channel: u2
///     start_s: 5.0
///     stop_s: 25.0
///     taper_s: 1.0
///     frequencies_hz: [0.5, 1.1, 2.3, 4.7]
///     amplitudes_n: [0.05, 0.05, 0.04, 0.03]
///   - kind: chirp
///     channel: u4
///     start_s: 25.0
///     stop_s: 40.0
///     amplitude_n_m: 0.002
///     f0_hz: 0.2
///     f1_hz: 8.0
///     sweep: logarithmic
/// ```
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(transparent)]
pub struct SignalSetConfig {
    /// The signals; several may share a channel (they add).
    pub signals: Vec<SignalConfig>,
}

impl SignalSetConfig {
    /// Check every signal for inputs sampled at `sample_rate_hz` [Hz] (the controller rate): frequencies must be
    /// below its Nyquist frequency, PRBS bits and doublet pulses at least one sample long. Errors name the field
    /// path from `signals`, e.g. `signals[2].stop_s`.
    pub fn validate(&self, sample_rate_hz: f64) -> Result<(), SignalError> {
        if !(sample_rate_hz.is_finite() && sample_rate_hz > 0.0) {
            return Err(SignalError::new("sample_rate_hz", SignalProblem::NotPositive { value: sample_rate_hz }));
        }
        for (i, signal) in self.signals.iter().enumerate() {
            signal.validate(&format!("signals[{i}]"), sample_rate_hz)?;
        }
        Ok(())
    }
}

/// One excitation signal, tagged by `kind`. Each is zero outside `[start_s, stop_s)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum SignalConfig {
    /// Sum of sinusoids at chosen frequencies (`kind: multisine`).
    Multisine(MultisineConfig),
    /// Swept sine from `f0_hz` to `f1_hz` over the window (`kind: chirp`).
    Chirp(ChirpConfig),
    /// Pseudo-random binary sequence ±A (`kind: prbs`).
    Prbs(PrbsConfig),
    /// +A for a pulse width, then −A for the same width (`kind: doublet`).
    Doublet(DoubletConfig),
}

/// Fields every signal kind has.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Common {
    pub channel: Channel,
    pub start_s: f64,
    pub stop_s: f64,
    pub taper_s: f64,
}

impl SignalConfig {
    pub(crate) fn common(&self) -> Common {
        let common = |channel, start_s, stop_s, taper_s| Common { channel, start_s, stop_s, taper_s };
        match self {
            Self::Multisine(c) => common(c.channel, c.start_s, c.stop_s, c.taper_s),
            Self::Chirp(c) => common(c.channel, c.start_s, c.stop_s, c.taper_s),
            Self::Prbs(c) => common(c.channel, c.start_s, c.stop_s, c.taper_s),
            Self::Doublet(c) => common(c.channel, c.start_s, c.stop_s, c.taper_s),
        }
    }

    /// Check this signal for inputs sampled at `sample_rate_hz` [Hz]; `path` names it in errors
    /// (e.g. `signals[2]`).
    pub fn validate(&self, path: &str, sample_rate_hz: f64) -> Result<(), SignalError> {
        let common = self.common();
        finite(path, "start_s", common.start_s)?;
        finite(path, "stop_s", common.stop_s)?;
        if common.stop_s <= common.start_s {
            return Err(SignalError::new(
                format!("{path}.stop_s"),
                SignalProblem::NotAfter { value: common.stop_s, other: "start_s".into(), other_value: common.start_s },
            ));
        }
        let window_s = common.stop_s - common.start_s;
        non_negative(path, "taper_s", common.taper_s)?;
        if 2.0 * common.taper_s > window_s {
            return Err(SignalError::new(
                format!("{path}.taper_s"),
                SignalProblem::TapersDoNotFit { value: common.taper_s, window_s },
            ));
        }
        let nyquist = |name: &str, value_hz: f64| below_nyquist(path, name, value_hz, sample_rate_hz);
        match self {
            Self::Multisine(c) => {
                if c.frequencies_hz.is_empty() {
                    return Err(SignalError::new(format!("{path}.frequencies_hz"), SignalProblem::Empty));
                }
                for (k, &f) in c.frequencies_hz.iter().enumerate() {
                    let name = format!("frequencies_hz[{k}]");
                    positive(path, &name, f)?;
                    nyquist(&name, f)?;
                }
                let (name, amplitudes) =
                    amplitudes(path, c.channel, c.amplitudes_n.as_ref(), c.amplitudes_n_m.as_ref())?;
                same_length(path, name, amplitudes.len(), c.frequencies_hz.len())?;
                for (k, &a) in amplitudes.iter().enumerate() {
                    finite(path, &format!("{name}[{k}]"), a)?;
                }
                if let MultisinePhases::Given { phases_rad } = &c.phases {
                    let name = "phases.phases_rad";
                    same_length(path, name, phases_rad.len(), c.frequencies_hz.len())?;
                    for (k, &phase) in phases_rad.iter().enumerate() {
                        finite(path, &format!("{name}[{k}]"), phase)?;
                    }
                }
                Ok(())
            }
            Self::Chirp(c) => {
                amplitude(path, c.channel, c.amplitude_n, c.amplitude_n_m)?;
                match c.sweep {
                    ChirpSweep::Linear => {
                        non_negative(path, "f0_hz", c.f0_hz)?;
                        non_negative(path, "f1_hz", c.f1_hz)?;
                    }
                    ChirpSweep::Logarithmic => {
                        positive(path, "f0_hz", c.f0_hz)?;
                        positive(path, "f1_hz", c.f1_hz)?;
                    }
                }
                nyquist("f0_hz", c.f0_hz)?;
                nyquist("f1_hz", c.f1_hz)?;
                finite(path, "phase_rad", c.phase_rad)
            }
            Self::Prbs(c) => {
                amplitude(path, c.channel, c.amplitude_n, c.amplitude_n_m)?;
                positive(path, "bit_period_s", c.bit_period_s)?;
                at_least_one_sample(path, "bit_period_s", c.bit_period_s, sample_rate_hz)?;
                let bits = (window_s / c.bit_period_s).ceil();
                if bits > prbs::MAX_BITS as f64 {
                    return Err(SignalError::new(
                        format!("{path}.bit_period_s"),
                        SignalProblem::TooManyBits { value: c.bit_period_s, bits, max_bits: prbs::MAX_BITS },
                    ));
                }
                if let PrbsSequence::MaximumLength { order } = c.sequence
                    && !(prbs::MIN_ORDER..=prbs::MAX_ORDER).contains(&order)
                {
                    return Err(SignalError::new(
                        format!("{path}.sequence.order"),
                        SignalProblem::OutOfRange { value: order, min: prbs::MIN_ORDER, max: prbs::MAX_ORDER },
                    ));
                }
                if c.stream.as_deref().is_some_and(str::is_empty) {
                    return Err(SignalError::new(format!("{path}.stream"), SignalProblem::Empty));
                }
                Ok(())
            }
            Self::Doublet(c) => {
                amplitude(path, c.channel, c.amplitude_n, c.amplitude_n_m)?;
                positive(path, "pulse_width_s", c.pulse_width_s)?;
                at_least_one_sample(path, "pulse_width_s", c.pulse_width_s, sample_rate_hz)?;
                if 2.0 * c.pulse_width_s > window_s {
                    return Err(SignalError::new(
                        format!("{path}.pulse_width_s"),
                        SignalProblem::DoubletDoesNotFit { value: c.pulse_width_s, window_s },
                    ));
                }
                Ok(())
            }
        }
    }
}

/// Sum of sinusoids `Σ A_k cos(2π f_k (t − start_s) + φ_k)` (`kind: multisine`).
///
/// For a clean spectrum choose frequencies that are integer multiples of `1/(stop_s − start_s)`: each then
/// completes a whole number of periods in the window.
///
/// ```yaml
/// kind: multisine
/// channel: u3
/// start_s: 5.0
/// stop_s: 25.0
/// taper_s: 1.0
/// frequencies_hz: [0.5, 1.0, 2.0, 4.0]
/// amplitudes_n: [0.05, 0.05, 0.05, 0.05]
/// phases: {kind: schroeder}
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MultisineConfig {
    /// Channel the signal is added to (required).
    pub channel: Channel,
    /// Start of the active window [s] (default 0).
    #[serde(default)]
    pub start_s: f64,
    /// End of the active window [s], after `start_s` (required).
    pub stop_s: f64,
    /// Length of the cosine taper at each end of the window [s] (default 0: none).
    #[serde(default)]
    pub taper_s: f64,
    /// Frequencies [Hz], each > 0 and below the Nyquist frequency of the controller rate (required, non-empty).
    pub frequencies_hz: Vec<f64>,
    /// Amplitude of each frequency [N], for channels U1–U3 (one per frequency).
    #[serde(default)]
    pub amplitudes_n: Option<Vec<f64>>,
    /// Amplitude of each frequency [N·m], for channel U4 (one per frequency).
    #[serde(default)]
    pub amplitudes_n_m: Option<Vec<f64>>,
    /// Phases of the components (default `schroeder`).
    #[serde(default)]
    pub phases: MultisinePhases,
}

// Field-less kinds are empty-brace variants (`Schroeder {}`) so that `deny_unknown_fields` applies to them: serde
// silently ignores extra fields on unit variants of internally tagged enums. (A `//` comment: doc comments end up
// in the JSON schema.)
/// Phases of a multisine's components, tagged by `kind`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum MultisinePhases {
    /// Schroeder phases `φ_k = −2π Σ_{l<k} (k − l)·p_l`, `p_l = A_l²/ΣA²`, for a low crest factor
    /// (`kind: schroeder`; exact design for harmonically related frequencies, a good heuristic otherwise).
    /// The default.
    Schroeder {},
    /// All phases zero (`kind: zero`): every component peaks together at the window start (highest crest factor).
    Zero {},
    /// Explicit phases (`kind: given`).
    Given {
        /// Phase of each component [rad] (one per frequency).
        phases_rad: Vec<f64>,
    },
}

impl Default for MultisinePhases {
    /// Schroeder phases.
    fn default() -> Self {
        Self::Schroeder {}
    }
}

/// Swept sine `A·sin(φ(t − start_s) + phase_rad)` whose instantaneous frequency `φ'/2π` goes from `f0_hz` at
/// `start_s` to `f1_hz` at `stop_s` (`kind: chirp`).
///
/// ```yaml
/// kind: chirp
/// channel: u1
/// start_s: 2.0
/// stop_s: 22.0
/// taper_s: 0.5
/// amplitude_n: 0.3
/// f0_hz: 0.2
/// f1_hz: 5.0
/// sweep: logarithmic
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ChirpConfig {
    /// Channel the signal is added to (required).
    pub channel: Channel,
    /// Start of the active window [s] (default 0).
    #[serde(default)]
    pub start_s: f64,
    /// End of the active window [s], after `start_s` (required).
    pub stop_s: f64,
    /// Length of the cosine taper at each end of the window [s] (default 0: none).
    #[serde(default)]
    pub taper_s: f64,
    /// Amplitude [N], for channels U1–U3.
    #[serde(default)]
    pub amplitude_n: Option<f64>,
    /// Amplitude [N·m], for channel U4.
    #[serde(default)]
    pub amplitude_n_m: Option<f64>,
    /// Instantaneous frequency at `start_s` [Hz] (required; ≥ 0 linear, > 0 logarithmic).
    pub f0_hz: f64,
    /// Instantaneous frequency at `stop_s` [Hz] (required; may be below `f0_hz` for a downward sweep).
    pub f1_hz: f64,
    /// How the frequency moves from `f0_hz` to `f1_hz` (default `linear`).
    #[serde(default)]
    pub sweep: ChirpSweep,
    /// Phase at `start_s` [rad] (default 0: the chirp starts at zero).
    #[serde(default)]
    pub phase_rad: f64,
}

/// Frequency law of a chirp.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ChirpSweep {
    /// `f(τ) = f0 + (f1 − f0)·τ/T` (`linear`, the default).
    #[default]
    Linear,
    /// `f(τ) = f0·(f1/f0)^(τ/T)`: equal time per octave (`logarithmic`).
    Logarithmic,
}

/// Pseudo-random binary sequence: `+A` or `−A`, constant over each bit of `bit_period_s` counted from `start_s`
/// (`kind: prbs`).
///
/// The bits are drawn once, when the signal is built, from the named random stream
/// `rng::stream(seed or run seed, stream)`: the same seed gives the same sequence, and the value at a time is a
/// pure function of that time.
///
/// ```yaml
/// kind: prbs
/// channel: u2
/// start_s: 5.0
/// stop_s: 25.0
/// amplitude_n: 0.04
/// bit_period_s: 0.02
/// sequence: {kind: maximum_length, order: 10}
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PrbsConfig {
    /// Channel the signal is added to (required).
    pub channel: Channel,
    /// Start of the active window [s] (default 0).
    #[serde(default)]
    pub start_s: f64,
    /// End of the active window [s], after `start_s` (required).
    pub stop_s: f64,
    /// Length of the cosine taper at each end of the window [s] (default 0: none).
    #[serde(default)]
    pub taper_s: f64,
    /// Amplitude [N], for channels U1–U3.
    #[serde(default)]
    pub amplitude_n: Option<f64>,
    /// Amplitude [N·m], for channel U4.
    #[serde(default)]
    pub amplitude_n_m: Option<f64>,
    /// Duration of one bit [s] (the inverse of the clock rate), at least one controller sample (required).
    pub bit_period_s: f64,
    /// How the bits are generated (default: maximum-length sequence of order 10).
    #[serde(default)]
    pub sequence: PrbsSequence,
    /// Name of the random stream the bits are drawn from (default `excitation/signals[i]/prbs`, `i` the
    /// signal's index; set it to keep a sequence when signals are inserted or reordered).
    #[serde(default)]
    pub stream: Option<String>,
    /// Seed used instead of the run seed (default: none, the run seed). Fixes the input design across Monte Carlo
    /// runs while noise still varies.
    #[serde(default)]
    pub seed: Option<u64>,
}

// `Random {}` has braces for strict parsing (see `MultisinePhases`).
/// How a PRBS's bits are generated, tagged by `kind`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum PrbsSequence {
    /// Maximum-length LFSR sequence (m-sequence) of period `2^order − 1` bits (`kind: maximum_length`); the
    /// random stream picks the initial register state (a cyclic shift). Over whole periods it has one more `+A`
    /// bit than `−A` bits and a flat spectrum.
    MaximumLength {
        /// Register length, 2…24 (required with this kind; the default sequence has order 10, period 1023 bits).
        order: u32,
    },
    /// Independent fair random bits (`kind: random`).
    Random {},
}

impl Default for PrbsSequence {
    /// Maximum-length sequence of order 10 (period 1023 bits).
    fn default() -> Self {
        Self::MaximumLength { order: 10 }
    }
}

/// Doublet: `+A` for `pulse_width_s` from `start_s`, then `−A` for `pulse_width_s`, then zero until `stop_s`
/// (`kind: doublet`). Its integral is zero (without taper).
///
/// ```yaml
/// kind: doublet
/// channel: u4
/// start_s: 10.0
/// stop_s: 11.0
/// amplitude_n_m: 0.003
/// pulse_width_s: 0.25
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DoubletConfig {
    /// Channel the signal is added to (required).
    pub channel: Channel,
    /// Start of the active window and of the first pulse [s] (default 0).
    #[serde(default)]
    pub start_s: f64,
    /// End of the active window [s], at least `start_s + 2·pulse_width_s` (required).
    pub stop_s: f64,
    /// Length of the cosine taper at each end of the window [s] (default 0: none); it softens the first edge and,
    /// if `stop_s` is right after the second pulse, the last.
    #[serde(default)]
    pub taper_s: f64,
    /// Amplitude of the first pulse [N], for channels U1–U3 (negative: the negative pulse first).
    #[serde(default)]
    pub amplitude_n: Option<f64>,
    /// Amplitude of the first pulse [N·m], for channel U4.
    #[serde(default)]
    pub amplitude_n_m: Option<f64>,
    /// Width of each pulse [s], at least one controller sample (required).
    pub pulse_width_s: f64,
}

/// An invalid field of an excitation-signal configuration: which field, and what is wrong with it.
///
/// Displays as e.g. `signals[2].stop_s (1.0) must be after start_s (3.0)`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field} {problem}")]
pub struct SignalError {
    /// Path of the offending field, e.g. `signals[2].frequencies_hz[0]`.
    pub field: String,
    /// What is wrong with it.
    pub problem: SignalProblem,
}

impl SignalError {
    fn new(field: impl Into<String>, problem: SignalProblem) -> Self {
        Self { field: field.into(), problem }
    }

    /// The same error with `prefix.` in front of the field path (for embedding in a larger document).
    #[must_use]
    pub fn prefixed(mut self, prefix: &str) -> Self {
        self.field = format!("{prefix}.{}", self.field);
        self
    }
}

/// What is wrong with a field (see [`SignalError`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SignalProblem {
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
    /// A list or name that must not be empty.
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
    /// A list whose length must match another's.
    #[error("has {len} entries but {other} has {other_len}")]
    LengthMismatch {
        /// Entries given.
        len: usize,
        /// The list it must match.
        other: String,
        /// That list's length.
        other_len: usize,
    },
    /// A frequency at or above half the sample rate (it would alias).
    #[error(
        "({value_hz:?} Hz) must be below the Nyquist frequency ({nyquist_hz:?} Hz) of the {sample_rate_hz:?} Hz sample rate"
    )]
    AboveNyquist {
        /// The frequency given [Hz].
        value_hz: f64,
        /// Half the sample rate [Hz].
        nyquist_hz: f64,
        /// The sample rate [Hz].
        sample_rate_hz: f64,
    },
    /// A duration shorter than one sample period (the samples would skip it).
    #[error("({value_s:?} s) must be at least one sample period ({sample_period_s:?} s)")]
    ShorterThanSample {
        /// The duration given [s].
        value_s: f64,
        /// One over the sample rate [s].
        sample_period_s: f64,
    },
    /// Tapers at both ends longer than the window.
    #[error("({value:?}) must be at most half the window from start_s to stop_s ({window_s:?} s)")]
    TapersDoNotFit {
        /// The taper given [s].
        value: f64,
        /// `stop_s − start_s` [s].
        window_s: f64,
    },
    /// A doublet longer than its window.
    #[error("({value:?}): both pulses must fit in the window from start_s to stop_s ({window_s:?} s)")]
    DoubletDoesNotFit {
        /// The pulse width given [s].
        value: f64,
        /// `stop_s − start_s` [s].
        window_s: f64,
    },
    /// A PRBS whose window holds more bits than are stored.
    #[error("({value:?}) gives {bits:?} bits over the window, more than the {max_bits} supported")]
    TooManyBits {
        /// The bit period given [s].
        value: f64,
        /// Bits needed to cover the window.
        bits: f64,
        /// Largest supported count.
        max_bits: usize,
    },
    /// An integer outside its range.
    #[error("({value}) must be in {min}..={max}")]
    OutOfRange {
        /// The value given.
        value: u32,
        /// Smallest allowed.
        min: u32,
        /// Largest allowed.
        max: u32,
    },
    /// An amplitude given in the unit of the other kind of channel.
    #[error("does not match channel {channel} (unit {unit}); give {expected} instead")]
    WrongUnit {
        /// The signal's channel.
        channel: Channel,
        /// That channel's unit.
        unit: &'static str,
        /// The field to use instead.
        expected: &'static str,
    },
    /// An amplitude missing for the channel.
    #[error("is required for channel {channel} (unit {unit})")]
    Missing {
        /// The signal's channel.
        channel: Channel,
        /// That channel's unit.
        unit: &'static str,
    },
}

/// Pick the amplitude field matching `channel` out of the force and torque variants.
fn pick<T>(
    path: &str,
    channel: Channel,
    names: (&'static str, &'static str),
    force: Option<T>,
    torque: Option<T>,
) -> Result<(&'static str, T), SignalError> {
    let (force_name, torque_name) = names;
    let unit = channel.unit();
    let (wanted_name, wanted, other_name, other) = if channel.is_torque() {
        (torque_name, torque, force_name, force)
    } else {
        (force_name, force, torque_name, torque)
    };
    if other.is_some() {
        return Err(SignalError::new(
            format!("{path}.{other_name}"),
            SignalProblem::WrongUnit { channel, unit, expected: wanted_name },
        ));
    }
    match wanted {
        Some(value) => Ok((wanted_name, value)),
        None => Err(SignalError::new(format!("{path}.{wanted_name}"), SignalProblem::Missing { channel, unit })),
    }
}

/// The amplitude of a single-amplitude signal, in the channel's unit, checked finite.
pub(crate) fn amplitude(
    path: &str,
    channel: Channel,
    amplitude_n: Option<f64>,
    amplitude_n_m: Option<f64>,
) -> Result<f64, SignalError> {
    let (name, value) = pick(path, channel, ("amplitude_n", "amplitude_n_m"), amplitude_n, amplitude_n_m)?;
    finite(path, name, value)?;
    Ok(value)
}

/// The per-frequency amplitudes of a multisine, in the channel's unit, with the field name they came from.
pub(crate) fn amplitudes<'a>(
    path: &str,
    channel: Channel,
    amplitudes_n: Option<&'a Vec<f64>>,
    amplitudes_n_m: Option<&'a Vec<f64>>,
) -> Result<(&'static str, &'a [f64]), SignalError> {
    pick(path, channel, ("amplitudes_n", "amplitudes_n_m"), amplitudes_n, amplitudes_n_m)
        .map(|(name, values)| (name, values.as_slice()))
}

fn finite(path: &str, name: &str, value: f64) -> Result<(), SignalError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(SignalError::new(format!("{path}.{name}"), SignalProblem::NotFinite { value }))
    }
}

fn positive(path: &str, name: &str, value: f64) -> Result<(), SignalError> {
    finite(path, name, value)?;
    if value > 0.0 {
        Ok(())
    } else {
        Err(SignalError::new(format!("{path}.{name}"), SignalProblem::NotPositive { value }))
    }
}

fn non_negative(path: &str, name: &str, value: f64) -> Result<(), SignalError> {
    finite(path, name, value)?;
    if value >= 0.0 {
        Ok(())
    } else {
        Err(SignalError::new(format!("{path}.{name}"), SignalProblem::Negative { value }))
    }
}

fn same_length(path: &str, name: &str, len: usize, frequencies: usize) -> Result<(), SignalError> {
    if len == frequencies {
        Ok(())
    } else {
        Err(SignalError::new(
            format!("{path}.{name}"),
            SignalProblem::LengthMismatch { len, other: "frequencies_hz".into(), other_len: frequencies },
        ))
    }
}

fn below_nyquist(path: &str, name: &str, value_hz: f64, sample_rate_hz: f64) -> Result<(), SignalError> {
    let nyquist_hz = 0.5 * sample_rate_hz;
    if value_hz < nyquist_hz {
        Ok(())
    } else {
        Err(SignalError::new(
            format!("{path}.{name}"),
            SignalProblem::AboveNyquist { value_hz, nyquist_hz, sample_rate_hz },
        ))
    }
}

fn at_least_one_sample(path: &str, name: &str, value_s: f64, sample_rate_hz: f64) -> Result<(), SignalError> {
    let sample_period_s = 1.0 / sample_rate_hz;
    // A relative slack of 1e-9 accepts e.g. 0.001 s at 1000 Hz despite rounding.
    if value_s >= sample_period_s * (1.0 - 1e-9) {
        Ok(())
    } else {
        Err(SignalError::new(format!("{path}.{name}"), SignalProblem::ShorterThanSample { value_s, sample_period_s }))
    }
}
