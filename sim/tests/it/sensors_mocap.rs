//! Motion-capture laws: frames arrive at the configured rate, exactly `latency_s` after capture; position and
//! attitude errors have the configured σ; dropouts happen with the configured probability; the velocity
//! differentiators have the documented delay and noise gain.
//!
//! Tolerances: a σ estimate from n independent Gaussian errors has relative σ 1/√(2n); a dropout fraction has σ
//! √(p(1−p)/n); checks are at ≥ 4σ.

use nalgebra::{UnitQuaternion, Vector3};
use quadest_sim::mocap::{Mocap, MocapConfig, MocapSample, MocapVelocityConfig};
use quadest_sim::mpu6050::allan::std_dev;
use quadest_sim::state::RigidState;

fn state(t: f64) -> RigidState {
    let mut s = RigidState::at_rest(t, Vector3::new(0.3 * t, -0.2 * t, 1.0));
    s.velocity_world_m_s = Vector3::new(0.3, -0.2, 0.0);
    s.world_from_body = UnitQuaternion::from_euler_angles(0.1, -0.05, 0.2 * t);
    s
}

fn run(
    cfg: &MocapConfig,
    seconds: f64,
    seed: u64,
    truth: impl Fn(f64) -> RigidState,
) -> Vec<(MocapSample, RigidState)> {
    let physics_hz = 1000.0;
    let mut m = Mocap::new(cfg, physics_hz, seed).expect("valid mocap config");
    let mut history = Vec::new();
    let mut out = Vec::new();
    for k in 1..=(seconds * physics_hz) as u64 {
        let s = truth(k as f64 / physics_hz);
        history.push(s);
        if let Some(f) = m.step(&s) {
            // The true state at the capture instant.
            let captured = *history
                .iter()
                .rev()
                .find(|h| h.time_s == f.measured_time_s)
                .expect("capture instant is a physics step");
            out.push((f, captured));
        }
    }
    out
}

#[test]
fn rate_latency_and_noise_are_as_configured() {
    let cfg = MocapConfig::default();
    let frames = run(&cfg, 40.0, 3, state);
    // 100 Hz for 40 s; the last frame is still in flight (5 ms latency).
    assert!((3999..=4000).contains(&frames.len()), "{}", frames.len());
    for w in frames.windows(2) {
        assert!((w[1].0.measured_time_s - w[0].0.measured_time_s - 0.01).abs() < 1e-9);
    }
    for (f, _) in &frames {
        assert!((f.arrival_time_s - f.measured_time_s - cfg.latency_s).abs() < 1e-9);
    }
    let n = frames.len() as f64;
    let tol = 4.0 / (2.0 * n).sqrt();
    for i in 0..3 {
        let e: Vec<f64> = frames.iter().map(|(f, s)| f.position_world_m[i] - s.position_world_m[i]).collect();
        let sd = std_dev(&e).unwrap();
        println!("position axis {i}: σ {sd:.3e} m (configured {:.3e})", cfg.position_noise_m);
        assert!((sd / cfg.position_noise_m - 1.0).abs() < tol);
        let a: Vec<f64> =
            frames.iter().map(|(f, s)| (s.world_from_body.inverse() * f.world_from_body).scaled_axis()[i]).collect();
        let sd = std_dev(&a).unwrap();
        println!("attitude axis {i}: σ {sd:.3e} rad (configured {:.3e})", cfg.attitude_noise_rad);
        assert!((sd / cfg.attitude_noise_rad - 1.0).abs() < tol);
    }
}

#[test]
fn latency_rounds_up_to_whole_physics_steps() {
    let cfg = MocapConfig { latency_s: 0.0125, ..MocapConfig::ideal() };
    let frames = run(&cfg, 1.0, 0, state);
    for (f, _) in &frames {
        assert!((f.arrival_time_s - f.measured_time_s - 0.013).abs() < 1e-9);
    }
}

#[test]
fn dropouts_happen_at_the_configured_rate() {
    let p = 0.1;
    let cfg = MocapConfig { dropout_probability: p, ..MocapConfig::default() };
    let physics_hz = 1000.0;
    let mut m = Mocap::new(&cfg, physics_hz, 9).unwrap();
    let mut received = 0_u64;
    for k in 1..=100_000 {
        received += u64::from(m.step(&state(k as f64 / physics_hz)).is_some());
    }
    let n = m.frames_captured() as f64;
    let dropped = m.frames_dropped() as f64;
    assert_eq!(received + m.frames_dropped(), m.frames_captured());
    let sigma = (p * (1.0 - p) / n).sqrt();
    println!("dropped {dropped} of {n} ({:.4}, expected {p} ± {sigma:.4})", dropped / n);
    assert!((dropped / n - p).abs() < 5.0 * sigma);
}

#[test]
fn differentiators_have_the_documented_delay_and_noise() {
    // Delay: under constant acceleration a, p = ½ a t², an estimator with DC delay D reads v = a (t − D) once
    // settled (exact for both differentiators). Noise: at rest, σ_v matches the documented gain; the filtered
    // difference's samples are correlated, so its σ estimate is given the looser 10 % (≈ 6σ for 10⁴ frames
    // with a correlation time of a few frames).
    let a = 2.0;
    for velocity in [
        MocapVelocityConfig::FilteredDifference { cutoff_hz: 10.0 },
        MocapVelocityConfig::FilteredDifference { cutoff_hz: 3.0 },
        MocapVelocityConfig::LinearFit { window_samples: 5 },
        MocapVelocityConfig::LinearFit { window_samples: 11 },
    ] {
        let cfg = MocapConfig { velocity: velocity.clone(), ..MocapConfig::ideal() };
        let frames = run(&cfg, 3.0, 0, |t| {
            let mut s = RigidState::at_rest(t, Vector3::new(0.5 * a * t * t, 0.0, 0.0));
            s.velocity_world_m_s = Vector3::new(a * t, 0.0, 0.0);
            s
        });
        let (f, _) = frames.last().unwrap();
        let v = f.velocity_world_m_s.unwrap().x;
        let delay = f.measured_time_s - v / a;
        println!("{velocity:?}: delay {:.3} ms (documented {:.3} ms)", delay * 1e3, cfg.velocity_delay_s() * 1e3);
        assert!((delay - cfg.velocity_delay_s()).abs() < 1e-6);

        let cfg = MocapConfig { velocity, ..MocapConfig::default() };
        let frames = run(&cfg, 100.0, 4, |t| RigidState::at_rest(t, Vector3::zeros()));
        let vx: Vec<f64> = frames.iter().filter_map(|(f, _)| f.velocity_world_m_s.map(|v| v.x)).collect();
        let sd = std_dev(&vx).unwrap();
        println!("   noise σ {sd:.4e} m/s (documented {:.4e})", cfg.velocity_noise_m_s());
        assert!((sd / cfg.velocity_noise_m_s() - 1.0).abs() < 0.10);
    }
}

#[test]
fn direct_velocity_is_truth_plus_noise_and_seeds_reproduce() {
    let cfg = MocapConfig { velocity: MocapVelocityConfig::Direct { noise_m_s: 0.01 }, ..MocapConfig::default() };
    let frames = run(&cfg, 50.0, 5, state);
    let e: Vec<f64> = frames.iter().map(|(f, s)| f.velocity_world_m_s.unwrap().y - s.velocity_world_m_s.y).collect();
    let sd = std_dev(&e).unwrap();
    assert!((sd / 0.01 - 1.0).abs() < 4.0 / (2.0 * e.len() as f64).sqrt());
    let again = run(&cfg, 50.0, 5, state);
    assert!(frames.iter().zip(&again).all(|(a, b)| a.0 == b.0));
    let other = run(&cfg, 50.0, 6, state);
    assert!(frames.iter().zip(&other).any(|(a, b)| a.0 != b.0));
}
