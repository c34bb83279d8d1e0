//! Smooth scalar transitions and the ramp envelope, with analytic derivatives.
//!
//! A *jet* is a value and its first three time derivatives, `[f, f', f'', f''']`; the controller's feed-forward
//! needs all four for position (position, velocity, acceleration, jerk).

use nalgebra::Vector3;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A scalar and its first three derivatives `[f, f', f'', f''']` (units: those of `f` per second^k).
pub(crate) type Jet = [f64; 4];

/// A vector (world frame) and its first three derivatives: position, velocity, acceleration, jerk.
pub(crate) type Jet3 = [Vector3<f64>; 4];

/// Shape of a rest-to-rest transition (steps and waypoint segments): a polynomial `s(x)` on `x ∈ [0, 1]` with
/// `s(0) = 0`, `s(1) = 1` and vanishing derivatives at both ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum TransitionProfile {
    /// Quintic `10x³ − 15x⁴ + 6x⁵` (the minimum-jerk rest-to-rest motion): velocity and acceleration are zero at
    /// both ends, so they are continuous through every knot; jerk jumps there (by `60·Δ/T³`). Peak speed
    /// `1.875·Δ/T`.
    MinimumJerk,
    /// Septic `35x⁴ − 84x⁵ + 70x⁶ − 20x⁷` (the minimum-snap rest-to-rest motion): velocity, acceleration and
    /// jerk are zero at both ends, so the jerk feed-forward is continuous too. Peak speed `2.1875·Δ/T`. The
    /// default.
    #[default]
    MinimumSnap,
}

impl TransitionProfile {
    /// `[s, ds/dx, d²s/dx², d³s/dx³]` at `x`, clamped: `x ≤ 0` gives `[0, 0, 0, 0]`, `x ≥ 1` gives `[1, 0, 0, 0]`.
    pub(crate) fn jet_x(self, x: f64) -> Jet {
        if x <= 0.0 {
            return [0.0; 4];
        }
        if x >= 1.0 {
            return [1.0, 0.0, 0.0, 0.0];
        }
        match self {
            Self::MinimumJerk => {
                let (x2, x3) = (x * x, x * x * x);
                [
                    x3 * (10.0 + x * (-15.0 + 6.0 * x)),
                    30.0 * x2 * (1.0 - x) * (1.0 - x),
                    x * (60.0 + x * (-180.0 + 120.0 * x)),
                    60.0 + x * (-360.0 + 360.0 * x),
                ]
            }
            Self::MinimumSnap => septic_jet(x),
        }
    }

    /// The transition over a duration `duration_s > 0`, as a jet in time at `elapsed_s` since its start.
    pub(crate) fn jet_t(self, elapsed_s: f64, duration_s: f64) -> Jet {
        scale_jet(self.jet_x(elapsed_s / duration_s), 1.0 / duration_s)
    }
}

/// The septic smoothstep and its derivatives in `x`, for `0 < x < 1`.
fn septic_jet(x: f64) -> Jet {
    let (x2, x3) = (x * x, x * x * x);
    let one_minus = 1.0 - x;
    [
        x2 * x2 * (35.0 + x * (-84.0 + x * (70.0 - 20.0 * x))),
        140.0 * x3 * one_minus * one_minus * one_minus,
        x2 * (420.0 + x * (-1680.0 + x * (2100.0 - 840.0 * x))),
        x * (840.0 + x * (-5040.0 + x * (8400.0 - 4200.0 * x))),
    ]
}

/// `∫₀ˣ s(u) du` of the septic smoothstep, clamped to `[0, 1]` in `x` (`0.5` at `x = 1`).
fn septic_integral(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    let x5 = x * x * x * x * x;
    x5 * (7.0 + x * (-14.0 + x * (10.0 - 2.5 * x)))
}

/// A jet in `x` turned into a jet in time when `x = rate · t`: the k-th derivative is multiplied by `rateᵏ`.
fn scale_jet(jet: Jet, rate: f64) -> Jet {
    [jet[0], jet[1] * rate, jet[2] * rate * rate, jet[3] * rate * rate * rate]
}

/// Leibniz rule: the jet of the product `a·b`.
pub(crate) fn mul_jet(a: Jet, b: Jet) -> Jet {
    [
        a[0] * b[0],
        a[1] * b[0] + a[0] * b[1],
        a[2] * b[0] + 2.0 * a[1] * b[1] + a[0] * b[2],
        a[3] * b[0] + 3.0 * a[2] * b[1] + 3.0 * a[1] * b[2] + a[0] * b[3],
    ]
}

/// Leibniz rule: the jet of `e·o` for a scalar envelope `e` and a vector motion `o`.
pub(crate) fn scale_jet3(e: Jet, o: &Jet3) -> Jet3 {
    [
        o[0] * e[0],
        o[1] * e[0] + o[0] * e[1],
        o[2] * e[0] + o[1] * (2.0 * e[1]) + o[0] * e[2],
        o[3] * e[0] + o[2] * (3.0 * e[1]) + o[1] * (3.0 * e[2]) + o[0] * e[3],
    ]
}

/// Amplitude envelope of a segment: rises from 0 to 1 over `ramp_in_s` after the segment's start and falls back
/// to 0 over the last `ramp_out_s` before its stop, each with the septic (C³) smoothstep, so the envelope's
/// derivatives up to the third are continuous and enter velocity, acceleration and jerk through the product rule.
///
/// Validation guarantees the two ramps do not overlap (`ramp_in_s + ramp_out_s ≤ duration_s`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Envelope {
    /// Ramp-in duration [s]; 0 for none.
    pub ramp_in_s: f64,
    /// Ramp-out duration [s]; 0 for none.
    pub ramp_out_s: f64,
    /// Segment duration [s]; `f64::INFINITY` when the segment has no stop (then `ramp_out_s` is 0).
    pub duration_s: f64,
}

impl Envelope {
    /// `[e, ė, ë, e⃛]` at `elapsed_s` since the segment's start.
    pub(crate) fn jet(&self, elapsed_s: f64) -> Jet {
        let rise = if self.ramp_in_s > 0.0 {
            scale_jet(TransitionProfile::MinimumSnap.jet_x(elapsed_s / self.ramp_in_s), 1.0 / self.ramp_in_s)
        } else {
            [1.0, 0.0, 0.0, 0.0]
        };
        if self.ramp_out_s > 0.0 {
            // x = (duration − t)/ramp_out decreases with time: odd derivatives change sign.
            let fall = scale_jet(
                TransitionProfile::MinimumSnap.jet_x((self.duration_s - elapsed_s) / self.ramp_out_s),
                -1.0 / self.ramp_out_s,
            );
            mul_jet(rise, fall)
        } else {
            rise
        }
    }

    /// `∫₀ᵗ e(u) du` [s] at `t = elapsed_s` (clamped to `[0, duration_s]`): the yaw angle gained by a ramped
    /// constant yaw rate, per unit rate.
    pub(crate) fn integral(&self, elapsed_s: f64) -> f64 {
        let t = elapsed_s.clamp(0.0, self.duration_s);
        let ramp_in = if self.ramp_in_s > 0.0 { self.ramp_in_s * septic_integral(t / self.ramp_in_s) } else { 0.0 };
        let fall_start = self.duration_s - self.ramp_out_s;
        let flat = (t.min(fall_start) - self.ramp_in_s).max(0.0);
        let ramp_out = if self.ramp_out_s > 0.0 && t > fall_start {
            self.ramp_out_s * (0.5 - septic_integral((self.duration_s - t) / self.ramp_out_s))
        } else {
            0.0
        };
        ramp_in + flat + ramp_out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Central difference of component `k` of `f` at `x`, compared with component `k + 1`.
    fn check_jet(f: impl Fn(f64) -> Jet, lo: f64, hi: f64, tolerance: f64) {
        let h = 1e-5;
        for i in 1..200 {
            let x = lo + (hi - lo) * (f64::from(i) + 0.37) / 200.0;
            let (jm, j0, jp) = (f(x - h), f(x), f(x + h));
            for k in 0..3 {
                let fd = (jp[k] - jm[k]) / (2.0 * h);
                assert!((fd - j0[k + 1]).abs() < tolerance, "x {x} order {k}: fd {fd} vs {}", j0[k + 1]);
            }
        }
    }

    #[test]
    fn profiles_are_rest_to_rest_with_consistent_derivatives() {
        for profile in [TransitionProfile::MinimumJerk, TransitionProfile::MinimumSnap] {
            check_jet(|x| profile.jet_x(x), 0.0, 1.0, 1e-6);
            assert_eq!(profile.jet_x(0.0)[0], 0.0);
            assert_eq!(profile.jet_x(1.0)[0], 1.0);
            // Velocity and acceleration vanish at both ends (inside the interval, approaching the knots).
            for x in [1e-9, 1.0 - 1e-9] {
                let jet = profile.jet_x(x);
                assert!(jet[1].abs() < 1e-12 && jet[2].abs() < 1e-6, "{profile:?} at {x}: {jet:?}");
            }
            // Symmetry: s(x) + s(1 − x) = 1.
            for x in [0.1, 0.25, 0.5, 0.8] {
                approx::assert_relative_eq!(profile.jet_x(x)[0] + profile.jet_x(1.0 - x)[0], 1.0, epsilon = 1e-14);
            }
        }
        // Minimum snap also starts and ends with zero jerk.
        assert!(TransitionProfile::MinimumSnap.jet_x(1e-9)[3].abs() < 1e-6);
        assert!(TransitionProfile::MinimumSnap.jet_x(1.0 - 1e-9)[3].abs() < 1e-6);
        // Peak speeds quoted in the docs.
        approx::assert_relative_eq!(TransitionProfile::MinimumJerk.jet_x(0.5)[1], 1.875);
        approx::assert_relative_eq!(TransitionProfile::MinimumSnap.jet_x(0.5)[1], 2.1875);
    }

    #[test]
    fn envelope_derivatives_and_integral_are_consistent() {
        let envelope = Envelope { ramp_in_s: 1.5, ramp_out_s: 0.7, duration_s: 4.0 };
        check_jet(|t| envelope.jet(t), 0.0, 4.0, 1e-5);
        let h = 1e-5;
        for i in 0..100 {
            let t = 4.0 * (f64::from(i) + 0.5) / 100.0;
            let fd = (envelope.integral(t + h) - envelope.integral(t - h)) / (2.0 * h);
            assert!((fd - envelope.jet(t)[0]).abs() < 1e-8, "t {t}");
        }
        approx::assert_relative_eq!(envelope.integral(4.0), 0.75 + (4.0 - 2.2) + 0.35, epsilon = 1e-12);
        assert_eq!(envelope.jet(0.0), [0.0; 4]);
        assert_eq!(envelope.jet(4.0), [0.0; 4]);
        assert_eq!(envelope.jet(2.0), [1.0, 0.0, 0.0, 0.0]);
    }
}
