//! Unit tests of excitation signals: validation messages, Schroeder phases, taper, set summation. Spectral and
//! statistical checks are in `sim/tests/it/excitation_signals.rs`.

use super::*;
use approx::assert_relative_eq;

const RATE_HZ: f64 = 1000.0;

fn doublet(channel: Channel, start_s: f64, stop_s: f64) -> DoubletConfig {
    DoubletConfig {
        channel,
        start_s,
        stop_s,
        taper_s: 0.0,
        amplitude_n: (!channel.is_torque()).then_some(1.0),
        amplitude_n_m: channel.is_torque().then_some(1.0),
        pulse_width_s: 0.5,
    }
}

fn error_of(signals: Vec<SignalConfig>) -> String {
    match SignalSet::new(&SignalSetConfig { signals }, RATE_HZ, 0) {
        Ok(_) => panic!("expected a validation error"),
        Err(error) => error.to_string(),
    }
}

fn multisine(frequencies_hz: Vec<f64>, amplitudes_n: Vec<f64>) -> MultisineConfig {
    MultisineConfig {
        channel: Channel::U1,
        start_s: 0.0,
        stop_s: 10.0,
        taper_s: 0.0,
        frequencies_hz,
        amplitudes_n: Some(amplitudes_n),
        amplitudes_n_m: None,
        phases: MultisinePhases::Schroeder {},
    }
}

#[test]
fn validation_errors_name_the_field_and_the_reason() {
    let ok = SignalConfig::Doublet(doublet(Channel::U2, 0.0, 2.0));
    assert_eq!(
        error_of(vec![ok.clone(), ok.clone(), SignalConfig::Doublet(doublet(Channel::U1, 3.0, 1.0))]),
        "signals[2].stop_s (1.0) must be after start_s (3.0)"
    );
    assert_eq!(
        error_of(vec![SignalConfig::Doublet(DoubletConfig { taper_s: 1.5, ..doublet(Channel::U1, 0.0, 2.0) })]),
        "signals[0].taper_s (1.5) must be at most half the window from start_s to stop_s (2.0 s)"
    );
    assert_eq!(
        error_of(vec![SignalConfig::Doublet(doublet(Channel::U1, 0.0, 0.9))]),
        "signals[0].pulse_width_s (0.5): both pulses must fit in the window from start_s to stop_s (0.9 s)"
    );
    assert_eq!(
        error_of(vec![SignalConfig::Multisine(multisine(vec![1.0, 600.0], vec![1.0, 1.0]))]),
        "signals[0].frequencies_hz[1] (600.0 Hz) must be below the Nyquist frequency (500.0 Hz) of the 1000.0 Hz \
         sample rate"
    );
    assert_eq!(
        error_of(vec![SignalConfig::Multisine(multisine(vec![1.0, 2.0], vec![1.0]))]),
        "signals[0].amplitudes_n has 1 entries but frequencies_hz has 2"
    );
    assert_eq!(
        error_of(vec![SignalConfig::Multisine(multisine(vec![], vec![]))]),
        "signals[0].frequencies_hz must not be empty"
    );
    assert_eq!(
        error_of(vec![SignalConfig::Multisine(MultisineConfig {
            phases: MultisinePhases::Given { phases_rad: vec![0.0] },
            ..multisine(vec![1.0, 2.0], vec![1.0, 1.0])
        })]),
        "signals[0].phases.phases_rad has 1 entries but frequencies_hz has 2"
    );
    // Units follow the channel.
    let mut torque = doublet(Channel::U4, 0.0, 2.0);
    torque.amplitude_n = Some(0.1);
    assert_eq!(
        error_of(vec![SignalConfig::Doublet(torque)]),
        "signals[0].amplitude_n does not match channel U4 (unit N·m); give amplitude_n_m instead"
    );
    let mut missing = doublet(Channel::U3, 0.0, 2.0);
    missing.amplitude_n = None;
    assert_eq!(
        error_of(vec![SignalConfig::Doublet(missing)]),
        "signals[0].amplitude_n is required for channel U3 (unit N)"
    );
    let chirp = ChirpConfig {
        channel: Channel::U1,
        start_s: 0.0,
        stop_s: 5.0,
        taper_s: 0.0,
        amplitude_n: Some(1.0),
        amplitude_n_m: None,
        f0_hz: 0.0,
        f1_hz: 5.0,
        sweep: ChirpSweep::Logarithmic,
        phase_rad: 0.0,
    };
    assert_eq!(error_of(vec![SignalConfig::Chirp(chirp.clone())]), "signals[0].f0_hz (0.0) must be positive");
    // A linear chirp may start at 0 Hz.
    let linear = ChirpConfig { sweep: ChirpSweep::Linear, ..chirp };
    assert!(SignalSet::new(&SignalSetConfig { signals: vec![SignalConfig::Chirp(linear)] }, RATE_HZ, 0).is_ok());

    let prbs = PrbsConfig {
        channel: Channel::U2,
        start_s: 0.0,
        stop_s: 10.0,
        taper_s: 0.0,
        amplitude_n: Some(0.1),
        amplitude_n_m: None,
        bit_period_s: 0.0005,
        sequence: PrbsSequence::default(),
        stream: None,
        seed: None,
    };
    assert_eq!(
        error_of(vec![SignalConfig::Prbs(prbs.clone())]),
        "signals[0].bit_period_s (0.0005 s) must be at least one sample period (0.001 s)"
    );
    assert_eq!(
        error_of(vec![SignalConfig::Prbs(PrbsConfig {
            bit_period_s: 0.01,
            sequence: PrbsSequence::MaximumLength { order: 40 },
            ..prbs.clone()
        })]),
        "signals[0].sequence.order (40) must be in 2..=24"
    );
    // Exactly one sample period is accepted.
    let one_sample = PrbsConfig { bit_period_s: 0.001, ..prbs };
    assert!(SignalSet::new(&SignalSetConfig { signals: vec![SignalConfig::Prbs(one_sample)] }, RATE_HZ, 0).is_ok());

    let error = SignalSetConfig::default().validate(0.0).unwrap_err();
    assert_eq!(error.to_string(), "sample_rate_hz (0.0) must be positive");
    let error = SignalSet::new(
        &SignalSetConfig { signals: vec![SignalConfig::Doublet(doublet(Channel::U1, 3.0, 1.0))] },
        RATE_HZ,
        0,
    )
    .unwrap_err()
    .prefixed("excitation");
    assert_eq!(error.field, "excitation.signals[0].stop_s");
}

#[test]
fn schroeder_phases_match_the_closed_form_for_equal_amplitudes() {
    let n = 7;
    let phases = schroeder_phases(&vec![0.3; n]);
    for (i, phase) in phases.iter().enumerate() {
        let k = (i + 1) as f64;
        assert_relative_eq!(*phase, -std::f64::consts::PI * k * (k - 1.0) / n as f64, epsilon = 1e-12);
    }
}

#[test]
fn taper_is_a_raised_cosine_at_both_ends() {
    let config = DoubletConfig { taper_s: 0.2, pulse_width_s: 0.5, ..doublet(Channel::U1, 1.0, 2.0) };
    let set = SignalSet::new(&SignalSetConfig { signals: vec![SignalConfig::Doublet(config)] }, RATE_HZ, 0).unwrap();
    let signal = &set.signals()[0];
    assert_eq!(signal.value(1.0), 0.0);
    assert_relative_eq!(signal.value(1.1), 0.5, epsilon = 1e-12);
    assert_relative_eq!(signal.value(1.3), 1.0);
    assert_relative_eq!(signal.value(1.9), -0.5, epsilon = 1e-12);
    assert_eq!(signal.value(2.0), 0.0);
}

#[test]
fn set_sums_per_channel_and_is_zero_when_empty() {
    let signals = vec![
        SignalConfig::Doublet(doublet(Channel::U2, 0.0, 1.0)),
        SignalConfig::Doublet(doublet(Channel::U2, 0.0, 1.0)),
        SignalConfig::Doublet(doublet(Channel::U4, 0.0, 1.0)),
    ];
    let set = SignalSet::new(&SignalSetConfig { signals }, RATE_HZ, 0).unwrap();
    assert_eq!(set.value(0.25), Vector4::new(0.0, 2.0, 0.0, 1.0));
    assert_eq!(set.value(0.75), Vector4::new(0.0, -2.0, 0.0, -1.0));
    assert_eq!(set.bound(), Vector4::new(0.0, 2.0, 0.0, 1.0));
    assert_eq!(SignalSet::empty().value(0.5), Vector4::zeros());
    assert!(SignalSet::empty().is_empty());
    assert_eq!(set.value(f64::NAN), Vector4::zeros());
}
