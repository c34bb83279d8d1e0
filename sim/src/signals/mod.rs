//! Excitation signals injected on the inputs U1…U4.
//!
//! A [`SignalSet`] is built (and validated) from a [`SignalSetConfig`] — multisines, chirps, PRBS and doublets,
//! each on one [`Channel`] and active in its own window `[start_s, stop_s)`, optionally with a cosine taper at
//! both ends — and gives, at any time, the vector of additions to `(U1, U2, U3, U4)` [N, N, N, N·m].
//!
//! [`SignalSet::value`] is a pure function of time: everything random (PRBS bits) is drawn once, at
//! construction, from a named seeded stream ([`crate::rng::stream`]); evaluation allocates nothing and costs a few
//! `sin`/`cos` calls, so it can run at every controller tick of every vehicle. Outside its window a signal is
//! exactly zero.

#![allow(
    rustdoc::broken_intra_doc_links,
    reason = "unit brackets such as [s], [m], [N], [Hz] are units, not links (escaping them would leak into the JSON schema)"
)]

mod config;
mod prbs;

use nalgebra::Vector4;

pub use config::{
    Channel, ChirpConfig, ChirpSweep, DoubletConfig, MultisineConfig, MultisinePhases, PrbsConfig, PrbsSequence,
    SignalConfig, SignalError, SignalProblem, SignalSetConfig,
};

use crate::rng;
use prbs::BitSequence;

/// Several excitation signals, summed per channel.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SignalSet {
    signals: Vec<Signal>,
}

impl SignalSet {
    /// Validate `config` for inputs sampled at `sample_rate_hz` [Hz] (the controller rate, see
    /// [`SignalSetConfig::validate`]) and build the signals. PRBS bits come from
    /// `rng::stream(seed or run_seed, stream name)`.
    pub fn new(config: &SignalSetConfig, sample_rate_hz: f64, run_seed: u64) -> Result<Self, SignalError> {
        config.validate(sample_rate_hz)?;
        let signals = config
            .signals
            .iter()
            .enumerate()
            .map(|(i, signal)| Signal::new(signal, &format!("signals[{i}]"), run_seed))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self { signals })
    }

    /// No signals: [`SignalSet::value`] is zero.
    pub fn empty() -> Self {
        Self::default()
    }

    /// Additions to `(U1, U2, U3, U4)` at `time_s` [s]: [N, N, N, N·m].
    pub fn value(&self, time_s: f64) -> Vector4<f64> {
        let mut total = Vector4::zeros();
        for signal in &self.signals {
            total[signal.channel.index()] += signal.value(time_s);
        }
        total
    }

    /// Per-channel bound of |[`SignalSet::value`]| over all time: the sum of the signals' bounds on each channel
    /// [N, N, N, N·m] (for thrust-margin checks and reports).
    pub fn bound(&self) -> Vector4<f64> {
        let mut total = Vector4::zeros();
        for signal in &self.signals {
            total[signal.channel.index()] += signal.bound();
        }
        total
    }

    /// The signals, in configuration order.
    pub fn signals(&self) -> &[Signal] {
        &self.signals
    }

    /// Whether there are no signals.
    pub fn is_empty(&self) -> bool {
        self.signals.is_empty()
    }
}

/// One built excitation signal on one channel.
#[derive(Debug, Clone, PartialEq)]
pub struct Signal {
    channel: Channel,
    start_s: f64,
    stop_s: f64,
    taper_s: f64,
    waveform: Waveform,
}

#[derive(Debug, Clone, PartialEq)]
enum Waveform {
    /// `Σ A_k cos(ω_k τ + φ_k)`.
    Multisine { components: Vec<Sinusoid> },
    /// `A sin(phase(τ) + φ0)`.
    Chirp { amplitude: f64, sweep: Sweep, phase_rad: f64 },
    /// `±A` by bit `⌊τ / bit_period⌋`.
    Prbs { amplitude: f64, bit_period_s: f64, bits: BitSequence },
    /// `+A` on `[0, w)`, `−A` on `[w, 2w)`.
    Doublet { amplitude: f64, pulse_width_s: f64 },
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Sinusoid {
    amplitude: f64,
    angular_frequency_rad_s: f64,
    phase_rad: f64,
}

/// Phase law of a chirp, with derived constants.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Sweep {
    /// `phase(τ) = ω0 τ + ½ α τ²`.
    Linear { angular_frequency_rad_s: f64, angular_rate_rad_s2: f64 },
    /// `phase(τ) = scale·(exp(rate·τ) − 1)`, `rate = ln(f1/f0)/T`, `scale = ω0/rate`.
    Exponential { scale_rad: f64, rate_per_s: f64 },
}

impl Sweep {
    fn phase_rad(self, elapsed_s: f64) -> f64 {
        match self {
            Self::Linear { angular_frequency_rad_s, angular_rate_rad_s2 } => {
                elapsed_s * (angular_frequency_rad_s + 0.5 * angular_rate_rad_s2 * elapsed_s)
            }
            Self::Exponential { scale_rad, rate_per_s } => scale_rad * (rate_per_s * elapsed_s).exp_m1(),
        }
    }
}

impl Signal {
    /// Build one validated signal; `path` names it in errors and in the default PRBS stream name.
    fn new(config: &SignalConfig, path: &str, run_seed: u64) -> Result<Self, SignalError> {
        use std::f64::consts::TAU;
        let common = config.common();
        let window_s = common.stop_s - common.start_s;
        let waveform = match config {
            SignalConfig::Multisine(c) => {
                let (_, amplitudes) =
                    config::amplitudes(path, c.channel, c.amplitudes_n.as_ref(), c.amplitudes_n_m.as_ref())?;
                let phases = multisine_phases(&c.phases, amplitudes);
                let components = c
                    .frequencies_hz
                    .iter()
                    .zip(amplitudes)
                    .zip(phases)
                    .map(|((&f, &amplitude), phase_rad)| Sinusoid {
                        amplitude,
                        angular_frequency_rad_s: TAU * f,
                        phase_rad,
                    })
                    .collect();
                Waveform::Multisine { components }
            }
            SignalConfig::Chirp(c) => {
                let amplitude = config::amplitude(path, c.channel, c.amplitude_n, c.amplitude_n_m)?;
                let ratio_ln = (c.f1_hz / c.f0_hz).ln();
                let sweep = match c.sweep {
                    // A logarithmic sweep between equal frequencies is a constant-frequency linear one.
                    ChirpSweep::Logarithmic if ratio_ln.abs() > 1e-12 => {
                        let rate_per_s = ratio_ln / window_s;
                        Sweep::Exponential { scale_rad: TAU * c.f0_hz / rate_per_s, rate_per_s }
                    }
                    _ => Sweep::Linear {
                        angular_frequency_rad_s: TAU * c.f0_hz,
                        angular_rate_rad_s2: TAU * (c.f1_hz - c.f0_hz) / window_s,
                    },
                };
                Waveform::Chirp { amplitude, sweep, phase_rad: c.phase_rad }
            }
            SignalConfig::Prbs(c) => {
                let amplitude = config::amplitude(path, c.channel, c.amplitude_n, c.amplitude_n_m)?;
                // Validation bounds this by prbs::MAX_BITS.
                let bits_needed = (window_s / c.bit_period_s).ceil() as usize;
                let default_name;
                let name = match &c.stream {
                    Some(name) => name.as_str(),
                    None => {
                        default_name = format!("excitation/{path}/prbs");
                        default_name.as_str()
                    }
                };
                let mut stream = rng::stream(c.seed.unwrap_or(run_seed), name);
                let bits = match c.sequence {
                    PrbsSequence::MaximumLength { order } => {
                        BitSequence::maximum_length(order, bits_needed, &mut stream).ok_or_else(|| SignalError {
                            field: format!("{path}.sequence.order"),
                            problem: SignalProblem::OutOfRange {
                                value: order,
                                min: prbs::MIN_ORDER,
                                max: prbs::MAX_ORDER,
                            },
                        })?
                    }
                    PrbsSequence::Random {} => BitSequence::random(bits_needed, &mut stream),
                };
                Waveform::Prbs { amplitude, bit_period_s: c.bit_period_s, bits }
            }
            SignalConfig::Doublet(c) => Waveform::Doublet {
                amplitude: config::amplitude(path, c.channel, c.amplitude_n, c.amplitude_n_m)?,
                pulse_width_s: c.pulse_width_s,
            },
        };
        Ok(Self {
            channel: common.channel,
            start_s: common.start_s,
            stop_s: common.stop_s,
            taper_s: common.taper_s,
            waveform,
        })
    }

    /// The signal at `time_s` [s], in its channel's unit [N or N·m]: exactly 0 outside `[start_s, stop_s)`.
    pub fn value(&self, time_s: f64) -> f64 {
        // Written so that NaN is outside too.
        if !(time_s >= self.start_s && time_s < self.stop_s) {
            return 0.0;
        }
        let elapsed_s = time_s - self.start_s;
        let raw = match &self.waveform {
            Waveform::Multisine { components } => components
                .iter()
                .map(|c| c.amplitude * (c.angular_frequency_rad_s * elapsed_s + c.phase_rad).cos())
                .sum(),
            Waveform::Chirp { amplitude, sweep, phase_rad } => {
                amplitude * (sweep.phase_rad(elapsed_s) + phase_rad).sin()
            }
            Waveform::Prbs { amplitude, bit_period_s, bits } => {
                // `elapsed_s ≥ 0`, so the cast floors; a value past usize::MAX saturates (and wraps in `bit`).
                let k = (elapsed_s / bit_period_s) as usize;
                if bits.bit(k) { *amplitude } else { -amplitude }
            }
            Waveform::Doublet { amplitude, pulse_width_s } => {
                if elapsed_s < *pulse_width_s {
                    *amplitude
                } else if elapsed_s < 2.0 * pulse_width_s {
                    -amplitude
                } else {
                    0.0
                }
            }
        };
        if self.taper_s > 0.0 { raw * self.taper(elapsed_s) } else { raw }
    }

    /// Cosine taper weight in `[0, 1]`: `½(1 − cos(π·d/taper))` within `taper_s` of either end (`d` the distance
    /// to that end), 1 in between.
    fn taper(&self, elapsed_s: f64) -> f64 {
        let weight = |distance_s: f64| {
            if distance_s < self.taper_s {
                0.5 * (1.0 - (std::f64::consts::PI * distance_s / self.taper_s).cos())
            } else {
                1.0
            }
        };
        weight(elapsed_s) * weight(self.stop_s - self.start_s - elapsed_s)
    }

    /// Bound of |value| over all time, in the channel's unit: Σ|A_k| for a multisine, |A| otherwise.
    pub fn bound(&self) -> f64 {
        match &self.waveform {
            Waveform::Multisine { components } => components.iter().map(|c| c.amplitude.abs()).sum(),
            Waveform::Chirp { amplitude, .. }
            | Waveform::Prbs { amplitude, .. }
            | Waveform::Doublet { amplitude, .. } => amplitude.abs(),
        }
    }

    /// The channel the signal is added to.
    pub fn channel(&self) -> Channel {
        self.channel
    }

    /// Start of the active window [s].
    pub fn start_s(&self) -> f64 {
        self.start_s
    }

    /// End of the active window [s] (exclusive).
    pub fn stop_s(&self) -> f64 {
        self.stop_s
    }

    /// Number of distinct PRBS bits stored (the m-sequence period, or the bits covering the window for random
    /// bits); `None` for other kinds.
    pub fn prbs_len(&self) -> Option<usize> {
        match &self.waveform {
            Waveform::Prbs { bits, .. } => Some(bits.len()),
            _ => None,
        }
    }
}

/// Phases of a multisine's components [rad].
fn multisine_phases(phases: &MultisinePhases, amplitudes: &[f64]) -> Vec<f64> {
    match phases {
        MultisinePhases::Zero {} => vec![0.0; amplitudes.len()],
        MultisinePhases::Given { phases_rad } => phases_rad.clone(),
        MultisinePhases::Schroeder {} => schroeder_phases(amplitudes),
    }
}

/// Schroeder's phases for components of the given amplitudes: `φ_k = −2π Σ_{l<k} (k − l)·p_l` with power
/// fractions `p_l = A_l² / Σ A²` (equal amplitudes: `φ_k = −π k(k−1)/N`, `k` from 1).
fn schroeder_phases(amplitudes: &[f64]) -> Vec<f64> {
    let total_power: f64 = amplitudes.iter().map(|a| a * a).sum();
    let count = amplitudes.len() as f64;
    let fractions: Vec<f64> =
        amplitudes.iter().map(|a| if total_power > 0.0 { a * a / total_power } else { 1.0 / count }).collect();
    (0..fractions.len())
        .map(|k| {
            let sum: f64 = fractions.iter().take(k).enumerate().map(|(l, p)| (k - l) as f64 * p).sum();
            -std::f64::consts::TAU * sum
        })
        .collect()
}

#[cfg(test)]
mod tests;
