//! Aerodynamic effects outside the paper's model, each switchable: rotor drag (H-force), induced-inflow damping,
//! translational lift and quadratic body drag.
//!
//! Per rotor i at `r_i` (body frame) turning at ω_i, with the hub's air-relative velocity
//! `v_i = v_air + Ω × r_i` (body frame; `v_air = R_bwᵀ (v − v_wind)`), the rotor-drag model of Förster (2015,
//! "System Identification of the Crazyflie 2.0 Nano Quadrocopter", ETH Zürich) as used by RotorPy:
//!
//! ```text
//! rotor drag (H-force):   F_i,xy = −k_d ω_i v_i,xy           k_d = rotor_drag_ratio_rad_per_m · k_f
//! inflow damping:         F_i,z  = −k_z ω_i v_i,z             k_z = inflow_ratio_rad_per_m · k_f
//! translational lift:     F_i,z  = +k_h (v_i,x² + v_i,y²)     k_h = translational_lift_coefficient_n_per_m2_s2
//! body drag:              F      = −c ⊙ v_air |v_air|         c = body_drag_coefficient_n_per_m2_s2 (body axes)
//! ```
//!
//! and each rotor force acts at its hub, so the torque is `Σ r_i × F_i`. In a rotation these become damping
//! torques: a yaw rate moves every hub tangentially, `Σ r_i × (−k_d ω_i (Ω × r_i))_xy = −k_d (Σ ω_i |r_i|²) r e3`;
//! a roll rate moves the hubs vertically, `−k_z (Σ ω_i y_i²) p` about x (and alike in pitch). None of this is in
//! the regression X = Y·Z, so estimates of a2…a7 absorb it as bias.
//!
//! Translational lift (effective translational lift: the induced velocity through a rotor falls as air crosses its
//! disc, so its thrust grows with the hub's in-plane airspeed) is RotorPy's lumped term (`rotorpy/vehicles/
//! multirotor.py`, `Multirotor.compute_body_wrench`: "Translational lift", coefficient `k_h` [N/(m/s)²]): a thrust
//! k_h (v_i,x² + v_i,y²) added along body z at each hub, as it is there independent of the rotor's speed (a lumped
//! model about hover; it is not meant for idle rotors). In level flight at v it adds 4 k_h v² of thrust and no
//! torque; combined with a yaw rate r the advancing side of the vehicle gains lift, a rolling moment
//! −2 k_h v_x r Σ y_i² (the ±2 v·(Ω × r_i) cross term). The thrust is outside U1, so it biases a1 in forward flight.
//!
//! The coefficients are given relative to the rotor thrust coefficient k_f (so they carry over between vehicles of
//! similar rotors); the defaults are Förster's Crazyflie values, k_d = 1.025e-6 kg/rad and k_z = 7.553e-7 kg/rad
//! with k_f = 2.3e-8 N/(rad/s)², i.e. 44.57 and 32.84 rad/m. RotorPy's AscTec Hummingbird (0.5 kg, R = 0.10 m)
//! gives 21.36 and 41.65 rad/m and a body drag of (0.005, 0.005, 0.01) N/(m/s)². Blade-element scaling
//! (k_d ∝ ρ A R, k_f ∝ ρ A R²) suggests ratios ∝ 1/R, but the two published points differ from that rule by a
//! factor 2: for other vehicles any scaled value is a guess (docs/adaptive-control.md).

use nalgebra::{Vector3, Vector4};
use serde::{Deserialize, Serialize};

/// The `aero:` section. Default: every effect off.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct AeroConfig {
    /// Rotor drag (H-force) on. Default false.
    pub rotor_drag: bool,
    /// Rotor drag coefficient over the thrust coefficient, k_d / k_f [rad/m]. Default 44.57 (Förster 2015,
    /// Crazyflie 2.0).
    pub rotor_drag_ratio_rad_per_m: f64,
    /// Induced-inflow damping (thrust lost to the hub's axial airspeed) on. Default false.
    pub inflow_damping: bool,
    /// Inflow coefficient over the thrust coefficient, k_z / k_f [rad/m]. Default 32.84 (Förster 2015, Crazyflie
    /// 2.0).
    pub inflow_ratio_rad_per_m: f64,
    /// Translational lift (thrust gained with the hub's in-plane airspeed, RotorPy's `k_h` term) on. Default false.
    pub translational_lift: bool,
    /// Translational-lift coefficient per rotor k_h [N/(m/s)²]: each rotor's thrust grows by
    /// k_h (v_i,x² + v_i,y²). Default 3.39e-3 (RotorPy `hummingbird_params.py`, AscTec Hummingbird, 0.5 kg: about 7 %
    /// of its hover thrust per rotor at 5 m/s); RotorPy's Crazyflie Brushless (44 g, Grafe et al. 2026) 1.11e-3, its
    /// Crazyflie 2.0 none (0).
    pub translational_lift_coefficient_n_per_m2_s2: f64,
    /// Quadratic body (parasitic) drag per body axis [N/(m/s)²], `F = −c ⊙ v_air |v_air|`; zero is off.
    /// Default `[0, 0, 0]` (RotorPy's AscTec Hummingbird, 0.5 kg: `[0.005, 0.005, 0.01]`; ½ ρ C_D A with C_D ≈ 1
    /// and the projected area is the usual estimate).
    pub body_drag_coefficient_n_per_m2_s2: [f64; 3],
}

impl Default for AeroConfig {
    fn default() -> Self {
        Self {
            rotor_drag: false,
            rotor_drag_ratio_rad_per_m: 44.57,
            inflow_damping: false,
            inflow_ratio_rad_per_m: 32.84,
            translational_lift: false,
            translational_lift_coefficient_n_per_m2_s2: 3.39e-3,
            body_drag_coefficient_n_per_m2_s2: [0.0; 3],
        }
    }
}

/// Why an aerodynamic setting is unusable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AeroError {
    /// A coefficient is negative or not finite.
    #[error("aero.{field} must be a finite number ≥ 0, got {value}")]
    Invalid {
        /// Field name.
        field: String,
        /// The offending value.
        value: f64,
    },
}

/// Aerodynamic force and torque on the body [N], [N·m], body frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AeroWrench {
    /// Force at the centre of mass [N], body frame.
    pub force_body_n: Vector3<f64>,
    /// Torque about the centre of mass [N·m], body frame.
    pub torque_body_n_m: Vector3<f64>,
}

impl AeroConfig {
    /// Checks every coefficient (finite, ≥ 0).
    pub fn validate(&self) -> Result<(), AeroError> {
        let mut fields = vec![
            ("rotor_drag_ratio_rad_per_m".to_owned(), self.rotor_drag_ratio_rad_per_m),
            ("inflow_ratio_rad_per_m".to_owned(), self.inflow_ratio_rad_per_m),
            ("translational_lift_coefficient_n_per_m2_s2".to_owned(), self.translational_lift_coefficient_n_per_m2_s2),
        ];
        for (i, c) in self.body_drag_coefficient_n_per_m2_s2.iter().enumerate() {
            fields.push((format!("body_drag_coefficient_n_per_m2_s2[{i}]"), *c));
        }
        match fields.into_iter().find(|(_, v)| !(v.is_finite() && *v >= 0.0)) {
            Some((field, value)) => Err(AeroError::Invalid { field, value }),
            None => Ok(()),
        }
    }

    /// True when no effect is on.
    pub fn is_off(&self) -> bool {
        !self.rotor_drag && !self.inflow_damping && !self.translational_lift && !self.has_body_drag()
    }

    /// True when any body-drag coefficient is non-zero.
    pub fn has_body_drag(&self) -> bool {
        self.body_drag_coefficient_n_per_m2_s2.iter().any(|c| *c > 0.0)
    }

    /// The aerodynamic wrench on a vehicle whose rotors (thrust coefficient `thrust_coefficient_n_per_rad2_s2`, hubs
    /// at `rotor_positions_body_m`) turn at `speeds_rad_s`, moving at `air_velocity_body_m_s` relative to the air
    /// and rotating at `rates_body_rad_s`.
    pub fn wrench(
        &self,
        thrust_coefficient_n_per_rad2_s2: f64,
        rotor_positions_body_m: &[Vector3<f64>; 4],
        speeds_rad_s: &Vector4<f64>,
        air_velocity_body_m_s: &Vector3<f64>,
        rates_body_rad_s: &Vector3<f64>,
    ) -> AeroWrench {
        let mut out = AeroWrench::default();
        let k_d =
            if self.rotor_drag { self.rotor_drag_ratio_rad_per_m * thrust_coefficient_n_per_rad2_s2 } else { 0.0 };
        let k_z =
            if self.inflow_damping { self.inflow_ratio_rad_per_m * thrust_coefficient_n_per_rad2_s2 } else { 0.0 };
        if k_d > 0.0 || k_z > 0.0 {
            for (r, w) in rotor_positions_body_m.iter().zip(speeds_rad_s.iter()) {
                let v = air_velocity_body_m_s + rates_body_rad_s.cross(r);
                let f = Vector3::new(-k_d * w * v.x, -k_d * w * v.y, -k_z * w * v.z);
                out.force_body_n += f;
                out.torque_body_n_m += r.cross(&f);
            }
        }
        if self.translational_lift {
            let k_h = self.translational_lift_coefficient_n_per_m2_s2;
            for r in rotor_positions_body_m {
                let v = air_velocity_body_m_s + rates_body_rad_s.cross(r);
                let f = Vector3::new(0.0, 0.0, k_h * (v.x * v.x + v.y * v.y));
                out.force_body_n += f;
                out.torque_body_n_m += r.cross(&f);
            }
        }
        if self.has_body_drag() {
            let c = Vector3::from(self.body_drag_coefficient_n_per_m2_s2);
            out.force_body_n -= c.component_mul(air_velocity_body_m_s) * air_velocity_body_m_s.norm();
        }
        out
    }
}
