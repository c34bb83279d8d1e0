//! Shared synthetic data for the integration tests: the exact model integrated by the test itself, a seeded
//! pseudo-random generator, and small helpers. Never used by the crate itself.

#![allow(dead_code)]

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use quadest_estimator::{Diagnostics, Estimator, EstimatorConfig, Inputs, Parameters, Sample};
use std::f64::consts::TAU;

/// Standard gravity used by the synthetic data [m/s²].
pub const G: f64 = 9.81;

/// a1…a7 from the physical parameters (DESIGN §2).
pub fn parameters(mass_kg: f64, arm_m: f64, jx: f64, jy: f64, jz: f64) -> Parameters {
    Parameters::from_column_slice(&[
        1.0 / mass_kg,
        arm_m / jx,
        (jy - jz) / jx,
        arm_m / jy,
        (jz - jx) / jy,
        1.0 / jz,
        (jx - jy) / jz,
    ])
}

/// The paper's Table 1 vehicle: a1 = 4, a2 = a4 = 7.576, a3 = −0.848, a5 = 0.848, a6 = 16.39, a7 = 0.
pub fn table1() -> Parameters {
    parameters(0.25, 0.25, 0.033, 0.033, 0.061)
}

/// An asymmetric vehicle with a7 ≠ 0: m 0.5 kg, l 0.2 m, J = (0.030, 0.045, 0.070) kg·m².
pub fn asymmetric() -> Parameters {
    parameters(0.5, 0.2, 0.030, 0.045, 0.070)
}

/// A smooth multisine Σ aᵢ sin(2π fᵢ t + φᵢ).
#[derive(Clone, Copy, Debug)]
pub struct Multisine(pub &'static [(f64, f64, f64)]);

impl Multisine {
    pub fn at(&self, t: f64) -> f64 {
        self.0.iter().map(|(a, f, phase)| a * (TAU * f * t + phase).sin()).sum()
    }
}

/// Prescribed body rates and collective thrust of the discrete generator.
#[derive(Clone, Copy, Debug)]
pub struct Profile {
    pub p: fn(f64) -> f64,
    pub q: fn(f64) -> f64,
    pub r: fn(f64) -> f64,
    /// U1 relative to the hover thrust g/a1.
    pub thrust_ratio: fn(f64) -> f64,
}

fn rich_p(t: f64) -> f64 {
    Multisine(&[(0.5, 0.9, 0.0), (0.3, 2.3, 1.0)]).at(t)
}
fn rich_q(t: f64) -> f64 {
    Multisine(&[(0.4, 1.3, 0.5), (0.3, 3.1, 0.0)]).at(t)
}
fn rich_r(t: f64) -> f64 {
    Multisine(&[(0.5, 0.7, 2.0), (0.2, 1.7, 0.0)]).at(t)
}
fn rich_thrust(t: f64) -> f64 {
    1.0 + Multisine(&[(0.3, 0.6, 0.0), (0.15, 1.9, 0.3)]).at(t)
}

/// Every block persistently excited: multisine rates of ≈ 0.5 rad/s, thrust ±45 % about hover.
pub const RICH: Profile = Profile { p: rich_p, q: rich_q, r: rich_r, thrust_ratio: rich_thrust };

fn segment_p(t: f64) -> f64 {
    if (0.0..2.0).contains(&t) {
        0.8 * (std::f64::consts::FRAC_PI_2 * t).sin().powi(2) * (TAU * 1.3 * t).sin()
    } else {
        0.0
    }
}
fn segment_q(t: f64) -> f64 {
    segment_p(t - 2.0)
}
fn constant_r(_: f64) -> f64 {
    0.5
}
fn hover(_: f64) -> f64 {
    1.0
}

/// p ≠ 0 only on [0, 2) s, q ≠ 0 only on [2, 4) s, r ≡ 0.5 rad/s: p·q ≡ 0 and, from ṙ = a6 U4 + a7 p q, U4 ≡ 0.
/// The roll and pitch blocks are excited (q·r and p·r are not zero, each in one segment), the yaw block never.
pub const NO_YAW: Profile = Profile { p: segment_p, q: segment_q, r: constant_r, thrust_ratio: hover };

/// Where the discrete generator starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum History {
    /// Everything zero before the first sample (consistent with the paper's zero filter start).
    Zero,
    /// Moving at the first sample: v₋₁ = (1, −0.5, 0.2) m/s, rates from the profile.
    Moving,
}

/// Samples that satisfy the *discrete* model of the default regressor alignment
/// ([`RegressorAlignment::Interval`](quadest_estimator::RegressorAlignment::Interval)) exactly: with d_n the
/// backward difference, the inputs held over each interval and the measured factors (R e3, rate products) by
/// their trapezoidal mean,
///
/// ```text
/// (v_n − v_{n−1})/dt = a1 ½(R_n−1 + R_n) e3 U1_n − g e3,   (p_n − p_{n−1})/dt = a2 U2_n + a3 ½(q r|n−1 + q r|n),  …
/// ```
///
/// The rates follow `profile`; U2…U4 are solved from the discrete rotational equations, the velocity is
/// integrated from the discrete translational one, the attitude by the exact exponential map of the rates. Before
/// the first sample everything is zero under [`History::Zero`] (as the paper's zero filter start assumes, R e3
/// too); under [`History::Moving`] the vehicle is level and turning at the profile's rates. The specific force
/// is what an accelerometer reads, a1 U1_n e3.
pub fn discrete(z: &Parameters, dt: f64, n: usize, profile: &Profile, history: History) -> Vec<Sample> {
    discrete_with_terms(z, dt, n, profile, history, &Vector3::zeros(), &Vector3::zeros())
}

/// [`discrete`] with a constant trim c \[rad/s²\] and a rate damping d \[1/s\] per rotational axis outside the
/// paper's model: (p_n − p_{n−1})/dt = a2 U2_n + a3 ½(q r|n−1 + q r|n) + c_x − d_x ½(p_n−1 + p_n), and alike.
pub fn discrete_with_terms(
    z: &Parameters,
    dt: f64,
    n: usize,
    profile: &Profile,
    history: History,
    trim: &Vector3<f64>,
    damping: &Vector3<f64>,
) -> Vec<Sample> {
    let mut out = Vec::with_capacity(n);
    let rates = |t: f64| Vector3::new((profile.p)(t), (profile.q)(t), (profile.r)(t));
    let products = |w: &Vector3<f64>| Vector3::new(w.y * w.z, w.x * w.z, w.x * w.y);
    let gains = Vector3::new(z[1], z[3], z[5]);
    let ratios = Vector3::new(z[2], z[4], z[6]);
    let (mut v_prev, mut w_prev, mut body_z_prev) = match history {
        History::Zero => (Vector3::zeros(), Vector3::zeros(), Vector3::zeros()),
        History::Moving => (Vector3::new(1.0, -0.5, 0.2), rates(-dt), Vector3::z()),
    };
    let mut attitude = UnitQuaternion::identity();
    for i in 0..n {
        let t = i as f64 * dt;
        let w = rates(t);
        let d = (w - w_prev) / dt;
        let c_mean = (products(&w) + products(&w_prev)) * 0.5;
        let w_mean = (w + w_prev) * 0.5;
        let u = (d - ratios.component_mul(&c_mean) - trim + damping.component_mul(&w_mean)).component_div(&gains);
        if i > 0 {
            attitude *= UnitQuaternion::from_scaled_axis(w * dt);
        }
        let u1 = (profile.thrust_ratio)(t) * G / z[0];
        let body_z = attitude * Vector3::z();
        let v = v_prev + ((body_z + body_z_prev) * (0.5 * z[0] * u1) - Vector3::z() * G) * dt;
        out.push(Sample {
            time_s: t,
            body_rates_rad_s: w,
            world_from_body: attitude,
            velocity_world_m_s: v,
            specific_force_body_m_s2: Some(Vector3::z() * (z[0] * u1)),
            inputs: Inputs { u1_n: u1, u2_n: u.x, u3_n: u.y, u4_n_m: u.z },
            gravity_m_s2: G,
        });
        v_prev = v;
        w_prev = w;
        body_z_prev = body_z;
    }
    out
}

/// Smooth input histories of the continuous generator.
pub struct InputProfile {
    pub u: fn(&Parameters, f64) -> Inputs,
}

fn rich_inputs(z: &Parameters, t: f64) -> Inputs {
    Inputs {
        u1_n: G / z[0] * rich_thrust(t),
        u2_n: Multisine(&[(0.35, 0.9, 0.0), (0.25, 2.3, 1.0)]).at(t),
        u3_n: Multisine(&[(0.3, 1.3, 0.5), (0.25, 3.1, 0.0)]).at(t),
        u4_n_m: Multisine(&[(0.15, 0.7, 2.0), (0.1, 1.7, 0.0)]).at(t),
    }
}

/// Multisine inputs exciting every block.
pub const RICH_INPUTS: InputProfile = InputProfile { u: rich_inputs };

#[derive(Clone, Copy)]
struct State {
    v: Vector3<f64>,
    q: Quaternion<f64>,
    w: Vector3<f64>,
}

fn derivative(z: &Parameters, s: &State, u: &Inputs) -> State {
    let attitude = UnitQuaternion::from_quaternion(s.q);
    let w = s.w;
    State {
        v: attitude * Vector3::z() * (z[0] * u.u1_n) - Vector3::z() * G,
        q: s.q * Quaternion::from_parts(0.0, w) * 0.5,
        w: Vector3::new(
            z[1] * u.u2_n + z[2] * w.y * w.z,
            z[3] * u.u3_n + z[4] * w.x * w.z,
            z[5] * u.u4_n_m + z[6] * w.x * w.y,
        ),
    }
}

fn add(s: &State, d: &State, h: f64) -> State {
    State { v: s.v + d.v * h, q: s.q + d.q * h, w: s.w + d.w * h }
}

/// Samples of the *continuous* model (Euler's equations, quaternion kinematics), integrated with RK4 at
/// dt/`substeps` and sampled every dt; inputs evaluated continuously. Starts at rest, level.
pub fn continuous(z: &Parameters, dt: f64, n: usize, substeps: usize, inputs: &InputProfile) -> Vec<Sample> {
    let mut s = State { v: Vector3::zeros(), q: Quaternion::identity(), w: Vector3::zeros() };
    let h = dt / substeps as f64;
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let t0 = i as f64 * dt;
        if i > 0 {
            for k in 0..substeps {
                let t = t0 - dt + k as f64 * h;
                let k1 = derivative(z, &s, &(inputs.u)(z, t));
                let k2 = derivative(z, &add(&s, &k1, h / 2.0), &(inputs.u)(z, t + h / 2.0));
                let k3 = derivative(z, &add(&s, &k2, h / 2.0), &(inputs.u)(z, t + h / 2.0));
                let k4 = derivative(z, &add(&s, &k3, h), &(inputs.u)(z, t + h));
                s.v += (k1.v + k2.v * 2.0 + k3.v * 2.0 + k4.v) * (h / 6.0);
                s.q += (k1.q + k2.q * 2.0 + k3.q * 2.0 + k4.q) * (h / 6.0);
                s.w += (k1.w + k2.w * 2.0 + k3.w * 2.0 + k4.w) * (h / 6.0);
                s.q = s.q.normalize();
            }
        }
        let u = (inputs.u)(z, t0);
        let attitude = UnitQuaternion::from_quaternion(s.q);
        out.push(Sample {
            time_s: t0,
            body_rates_rad_s: s.w,
            world_from_body: attitude,
            velocity_world_m_s: s.v,
            specific_force_body_m_s2: Some(Vector3::z() * (z[0] * u.u1_n)),
            inputs: u,
            gravity_m_s2: G,
        });
    }
    out
}

/// Runs `samples` through an estimator built from `config`, calling `each` after every sample.
pub fn run(config: &EstimatorConfig, samples: &[Sample], mut each: impl FnMut(&Estimator, &Diagnostics)) -> Estimator {
    let mut e = Estimator::new(config).expect("valid config");
    for s in samples {
        let d = *e.update(s).expect("valid sample");
        each(&e, &d);
    }
    e
}

/// Largest relative error max_i |ẑ_i − z_i| / max(|z_i|, 1).
pub fn max_relative_error(estimate: &Parameters, truth: &Parameters) -> f64 {
    (0..7).map(|i| (estimate[i] - truth[i]).abs() / truth[i].abs().max(1.0)).fold(0.0, f64::max)
}

/// xorshift64* with Box–Muller: a small seeded generator, so the tests need no `rand`.
pub struct Rng {
    state: u64,
    spare: Option<f64>,
}

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng { state: seed.max(1), spare: None }
    }

    /// Uniform in (0, 1).
    pub fn uniform(&mut self) -> f64 {
        self.state ^= self.state >> 12;
        self.state ^= self.state << 25;
        self.state ^= self.state >> 27;
        let x = self.state.wrapping_mul(0x2545_F491_4F6C_DD1D);
        ((x >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    /// Standard normal.
    pub fn normal(&mut self) -> f64 {
        if let Some(s) = self.spare.take() {
            return s;
        }
        let (u1, u2) = (self.uniform(), self.uniform());
        let radius = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (TAU * u2).sin_cos();
        self.spare = Some(radius * s);
        radius * c
    }
}
