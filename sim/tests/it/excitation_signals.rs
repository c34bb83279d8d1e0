//! Excitation signals have the content they are configured with.
//!
//! Laws checked:
//! - a multisine's DFT over a whole number of periods has exactly the configured amplitude (and phase, when given)
//!   at each configured frequency and nothing at the other bins; Schroeder phases lower the crest factor;
//! - a chirp's zero crossings follow its analytic phase, and its local frequency sweeps from f0 to f1
//!   (linear and logarithmic);
//! - a PRBS takes only the values ±A, is reproducible from its seed and stream, changes with them, and has mean
//!   ≈ 0 within the sampling error of its bit count (exactly A/(2ⁿ−1) over an m-sequence period);
//! - a doublet integrates to zero;
//! - every signal is exactly zero outside `[start_s, stop_s)`;
//! - `value(t)` is a pure function of `t` (evaluation order does not matter).

use std::f64::consts::{PI, TAU};

use approx::assert_relative_eq;
use nalgebra::Vector4;
use quadest_sim::signals::{
    Channel, ChirpConfig, ChirpSweep, DoubletConfig, MultisineConfig, MultisinePhases, PrbsConfig, PrbsSequence,
    Signal, SignalConfig, SignalSet, SignalSetConfig,
};

const RATE_HZ: f64 = 1000.0;

fn build_one(config: SignalConfig, run_seed: u64) -> SignalSet {
    SignalSet::new(&SignalSetConfig { signals: vec![config] }, RATE_HZ, run_seed).expect("test signal is valid")
}

fn only(set: &SignalSet) -> &Signal {
    &set.signals()[0]
}

fn multisine(phases: MultisinePhases, frequencies_hz: Vec<f64>, amplitudes_n: Vec<f64>) -> SignalConfig {
    SignalConfig::Multisine(MultisineConfig {
        channel: Channel::U2,
        start_s: 0.0,
        stop_s: 10.0,
        taper_s: 0.0,
        frequencies_hz,
        amplitudes_n: Some(amplitudes_n),
        amplitudes_n_m: None,
        phases,
    })
}

fn chirp(sweep: ChirpSweep, f0_hz: f64, f1_hz: f64) -> ChirpConfig {
    ChirpConfig {
        channel: Channel::U1,
        start_s: 2.0,
        stop_s: 12.0,
        taper_s: 0.0,
        amplitude_n: Some(0.3),
        amplitude_n_m: None,
        f0_hz,
        f1_hz,
        sweep,
        phase_rad: 0.0,
    }
}

fn prbs(sequence: PrbsSequence) -> PrbsConfig {
    PrbsConfig {
        channel: Channel::U4,
        start_s: 1.0,
        stop_s: 21.0,
        taper_s: 0.0,
        amplitude_n: None,
        amplitude_n_m: Some(0.002),
        bit_period_s: 0.01,
        sequence,
        stream: None,
        seed: None,
    }
}

/// DFT coefficient `(2/N)·Σ x_n e^{−iωt_n}` of `signal` at `frequency_hz`, over `n` samples at `RATE_HZ` from 0:
/// `(A cos φ, A sin φ)` for a component `A cos(ωt + φ)` completing a whole number of periods.
fn dft(signal: &Signal, frequency_hz: f64, n: u32) -> (f64, f64) {
    let (mut re, mut im) = (0.0, 0.0);
    for k in 0..n {
        let t = f64::from(k) / RATE_HZ;
        let x = signal.value(t);
        let (sin, cos) = (TAU * frequency_hz * t).sin_cos();
        re += x * cos;
        im -= x * sin;
    }
    let scale = 2.0 / f64::from(n);
    (re * scale, im * scale)
}

#[test]
fn multisine_spectrum_has_exactly_the_configured_lines() {
    // Frequencies on the 0.1 Hz grid of the 10 s window.
    let frequencies = vec![0.3, 1.1, 2.7, 7.5];
    let amplitudes = vec![0.2, 0.1, 0.05, 0.3];
    let given = vec![0.4, -1.0, 2.5, 0.0];
    for phases in
        [MultisinePhases::Schroeder {}, MultisinePhases::Zero {}, MultisinePhases::Given { phases_rad: given.clone() }]
    {
        let set = build_one(multisine(phases.clone(), frequencies.clone(), amplitudes.clone()), 0);
        let signal = only(&set);
        for (i, (&f, &a)) in frequencies.iter().zip(&amplitudes).enumerate() {
            let (re, im) = dft(signal, f, 10_000);
            assert!((re.hypot(im) - a).abs() < 1e-9, "{phases:?}: amplitude at {f} Hz is {}", re.hypot(im));
            if let MultisinePhases::Given { phases_rad } = &phases {
                assert!((im.atan2(re) - phases_rad[i]).abs() < 1e-9, "phase at {f} Hz");
            }
        }
        // No energy at any other bin up to 20 Hz.
        for bin in 1..=200 {
            let f = f64::from(bin) * 0.1;
            if frequencies.iter().any(|&g| (g - f).abs() < 1e-9) {
                continue;
            }
            let (re, im) = dft(signal, f, 10_000);
            assert!(re.hypot(im) < 1e-9, "{phases:?}: leakage {} at {f} Hz", re.hypot(im));
        }
    }
}

/// Peak over RMS of a signal sampled over its 10 s window.
fn crest_factor(signal: &Signal) -> f64 {
    let samples: Vec<f64> = (0..10_000).map(|k| signal.value(f64::from(k) / RATE_HZ)).collect();
    let peak = samples.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let rms = (samples.iter().map(|x| x * x).sum::<f64>() / samples.len() as f64).sqrt();
    peak / rms
}

#[test]
fn schroeder_phases_lower_the_crest_factor() {
    // 20 equal harmonics of 0.5 Hz: zero phases give the worst case √(2N) ≈ 6.3.
    let frequencies: Vec<f64> = (1..=20).map(|k| 0.5 * f64::from(k)).collect();
    let amplitudes = vec![0.01; 20];
    let zero =
        crest_factor(only(&build_one(multisine(MultisinePhases::Zero {}, frequencies.clone(), amplitudes.clone()), 0)));
    let schroeder =
        crest_factor(only(&build_one(multisine(MultisinePhases::Schroeder {}, frequencies, amplitudes), 0)));
    assert_relative_eq!(zero, 40.0_f64.sqrt(), epsilon = 1e-6);
    assert!(schroeder < 2.0, "Schroeder crest factor {schroeder}");
}

/// Analytic chirp phase `φ(τ)` [rad] at `tau` into a window of length `d` [s].
fn analytic_phase(sweep: ChirpSweep, f0: f64, f1: f64, d: f64, tau: f64) -> f64 {
    match sweep {
        ChirpSweep::Linear => TAU * (f0 * tau + 0.5 * (f1 - f0) * tau * tau / d),
        ChirpSweep::Logarithmic => TAU * f0 * d * ((f1 / f0).powf(tau / d) - 1.0) / (f1 / f0).ln(),
    }
}

fn analytic_frequency(sweep: ChirpSweep, f0: f64, f1: f64, d: f64, tau: f64) -> f64 {
    match sweep {
        ChirpSweep::Linear => f0 + (f1 - f0) * tau / d,
        ChirpSweep::Logarithmic => f0 * (f1 / f0).powf(tau / d),
    }
}

#[test]
fn chirp_crossings_follow_the_analytic_phase_and_sweep_f0_to_f1() {
    for (sweep, f0, f1) in [
        // End phases 95.3π, 63.4π and 87.3π: no crossing sits on the excluded end of the window.
        (ChirpSweep::Linear, 0.5, 9.03),
        (ChirpSweep::Logarithmic, 0.3, 12.0),
        (ChirpSweep::Linear, 8.0, 0.73),
    ] {
        let config = chirp(sweep, f0, f1);
        let (start, d) = (config.start_s, config.stop_s - config.start_s);
        let set = build_one(SignalConfig::Chirp(config), 0);
        let signal = only(&set);
        // Sample at 20 kHz (well above 2·f1) and locate sign changes by linear interpolation.
        let fs = 20_000.0;
        let n = (d * fs) as u32;
        let mut crossings = Vec::new();
        let mut previous = signal.value(start + 0.5 / fs);
        for k in 1..n {
            let t = start + (f64::from(k) + 0.5) / fs;
            let x = signal.value(t);
            if (x > 0.0) != (previous > 0.0) {
                crossings.push(t - 1.0 / fs * x / (x - previous));
            }
            previous = x;
        }
        // sin φ changes sign at φ = π, 2π, …: as many crossings as whole multiples of π the phase passes.
        let expected = (analytic_phase(sweep, f0, f1, d, d) / PI).floor() as usize;
        assert_eq!(crossings.len(), expected, "{sweep:?} {f0}→{f1} Hz");
        // And the i-th crossing is where the analytic phase reaches iπ.
        for (i, &t) in crossings.iter().enumerate() {
            let phase = analytic_phase(sweep, f0, f1, d, t - start);
            assert!((phase - PI * (i + 1) as f64).abs() < 1e-3, "{sweep:?}: crossing {} at phase {phase}", i + 1);
        }
        // Local frequency 1/(2·Δt) between consecutive crossings matches the law at the midpoint.
        for pair in crossings.windows(2) {
            let midpoint = 0.5 * (pair[0] + pair[1]) - start;
            let measured = 0.5 / (pair[1] - pair[0]);
            let expected = analytic_frequency(sweep, f0, f1, d, midpoint);
            assert!(
                (measured / expected - 1.0).abs() < 0.01,
                "{sweep:?} at τ = {midpoint}: {measured} vs {expected} Hz"
            );
        }
    }
}

/// The PRBS value at the centre of each bit.
fn bits_of(signal: &Signal, start_s: f64, bit_period_s: f64, count: usize) -> Vec<f64> {
    (0..count).map(|k| signal.value(start_s + (k as f64 + 0.5) * bit_period_s)).collect()
}

#[test]
fn prbs_is_plus_or_minus_a_reproducible_and_zero_mean() {
    let amplitude = 0.002;
    for sequence in [PrbsSequence::Random {}, PrbsSequence::MaximumLength { order: 9 }, PrbsSequence::default()] {
        let config = prbs(sequence);
        let bit_count = 2000; // 20 s at 10 ms
        let one = build_one(SignalConfig::Prbs(config.clone()), 7);
        let again = build_one(SignalConfig::Prbs(config.clone()), 7);
        let other = build_one(SignalConfig::Prbs(config.clone()), 8);
        // Every sample, not only bit centres, is ±A.
        for k in 0..20_000 {
            let t = 1.0 + f64::from(k) * 1e-3;
            let x = only(&one).value(t);
            assert!(x == amplitude || x == -amplitude, "{sequence:?} at {t}: {x}");
            assert_eq!(x, only(&again).value(t));
        }
        let bits = bits_of(only(&one), 1.0, 0.01, bit_count);
        assert_ne!(bits, bits_of(only(&other), 1.0, 0.01, bit_count), "{sequence:?}: seed 8 gives seed 7's bits");
        let mean = bits.iter().sum::<f64>() / bit_count as f64;
        match sequence {
            PrbsSequence::Random {} => {
                // Fair independent bits: the mean's standard deviation is A/√N; allow 4σ.
                assert!(mean.abs() < 4.0 * amplitude / (bit_count as f64).sqrt(), "mean {mean}");
            }
            PrbsSequence::MaximumLength { order } => {
                // Over one period an m-sequence has one more +A than −A bit.
                let period = (1_usize << order) - 1;
                assert_eq!(only(&one).prbs_len(), Some(period.min(bit_count)));
                let period_bits = &bits[..period.min(bit_count)];
                let period_mean = period_bits.iter().sum::<f64>() / period_bits.len() as f64;
                if period <= bit_count {
                    assert_relative_eq!(period_mean.abs(), amplitude / period as f64, epsilon = 1e-15);
                    // And it repeats with its period.
                    assert_eq!(bits[..bit_count - period], bits[period..]);
                }
                assert!(period_mean.abs() < 4.0 * amplitude / (period_bits.len() as f64).sqrt());
            }
        }
    }
}

#[test]
fn prbs_stream_and_seed_overrides_select_the_sequence() {
    let bits =
        |config: PrbsConfig, run_seed| bits_of(only(&build_one(SignalConfig::Prbs(config), run_seed)), 1.0, 0.01, 500);
    let base = prbs(PrbsSequence::Random {});
    // The default stream name depends on the signal's index: moving it changes its bits unless `stream` is set.
    let named = PrbsConfig { stream: Some("excitation/roll-prbs".into()), ..base.clone() };
    let doublet = SignalConfig::Doublet(DoubletConfig {
        channel: Channel::U1,
        start_s: 0.0,
        stop_s: 1.0,
        taper_s: 0.0,
        amplitude_n: Some(1.0),
        amplitude_n_m: None,
        pulse_width_s: 0.1,
    });
    let second = |config: PrbsConfig| {
        let set =
            SignalSet::new(&SignalSetConfig { signals: vec![doublet.clone(), SignalConfig::Prbs(config)] }, RATE_HZ, 3)
                .unwrap();
        bits_of(&set.signals()[1], 1.0, 0.01, 500)
    };
    assert_ne!(bits(base.clone(), 3), second(base.clone()));
    assert_eq!(bits(named.clone(), 3), second(named));
    // A fixed seed ignores the run seed.
    let fixed = PrbsConfig { seed: Some(99), ..base };
    assert_eq!(bits(fixed.clone(), 1), bits(fixed, 2));
}

#[test]
fn doublet_integrates_to_zero() {
    let config = DoubletConfig {
        channel: Channel::U3,
        start_s: 4.0,
        stop_s: 6.0,
        taper_s: 0.0,
        amplitude_n: Some(0.7),
        amplitude_n_m: None,
        pulse_width_s: 0.35,
    };
    let set = build_one(SignalConfig::Doublet(config), 0);
    let signal = only(&set);
    // Midpoint rule at 10 kHz over the window: exact for a piecewise-constant signal whose edges are on the grid.
    let dt = 1e-4;
    let integral: f64 = (0..20_000).map(|k| signal.value(4.0 + (f64::from(k) + 0.5) * dt) * dt).sum();
    assert!(integral.abs() < 1e-12, "integral {integral}");
    assert_eq!(signal.value(4.1), 0.7);
    assert_eq!(signal.value(4.5), -0.7);
    assert_eq!(signal.value(4.8), 0.0);
}

fn every_kind() -> Vec<SignalConfig> {
    vec![
        multisine(MultisinePhases::Schroeder {}, vec![0.5, 1.5], vec![0.1, 0.1]),
        SignalConfig::Chirp(ChirpConfig { taper_s: 1.0, ..chirp(ChirpSweep::Logarithmic, 0.5, 5.0) }),
        SignalConfig::Prbs(prbs(PrbsSequence::default())),
        SignalConfig::Prbs(PrbsConfig { taper_s: 0.5, ..prbs(PrbsSequence::Random {}) }),
        SignalConfig::Doublet(DoubletConfig {
            channel: Channel::U4,
            start_s: 3.0,
            stop_s: 3.5,
            taper_s: 0.0,
            amplitude_n: None,
            amplitude_n_m: Some(0.01),
            pulse_width_s: 0.25,
        }),
    ]
}

#[test]
fn every_signal_is_exactly_zero_outside_its_window() {
    for config in every_kind() {
        let set = build_one(config.clone(), 5);
        let signal = only(&set);
        let (start, stop) = (signal.start_s(), signal.stop_s());
        for t in [
            f64::NEG_INFINITY,
            -1.0,
            0.0,
            start - 1e-3,
            start - 1e-12,
            stop,
            stop + 1e-12,
            stop + 1.0,
            1e9,
            f64::INFINITY,
        ] {
            if t < start || t >= stop {
                assert_eq!(signal.value(t), 0.0, "{config:?} at {t}");
                assert_eq!(set.value(t), Vector4::zeros());
            }
        }
        assert!((0..1000).any(|k| signal.value(start + (stop - start) * (f64::from(k) + 0.5) / 1000.0) != 0.0));
        // The channel gets it, the others do not.
        let t = start + 0.3 * (stop - start);
        let value = set.value(t);
        for channel in Channel::ALL {
            let expected = if channel == signal.channel() { signal.value(t) } else { 0.0 };
            assert_eq!(value[channel.index()], expected);
        }
    }
}

#[test]
fn value_is_a_pure_function_of_time() {
    let set = SignalSet::new(&SignalSetConfig { signals: every_kind() }, RATE_HZ, 11).unwrap();
    let times: Vec<f64> = (0..5000).map(|k| f64::from(k) * 4.3e-3).collect();
    let forward: Vec<Vector4<f64>> = times.iter().map(|&t| set.value(t)).collect();
    let backward: Vec<Vector4<f64>> = times.iter().rev().map(|&t| set.value(t)).collect();
    assert!(forward.iter().eq(backward.iter().rev()));
    // A clone (another vehicle with the same seed) gives the same values.
    let clone = set.clone();
    assert!(times.iter().all(|&t| clone.value(t) == set.value(t)));
}
