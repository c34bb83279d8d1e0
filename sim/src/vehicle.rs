//! Physical vehicle parameters and the seven model parameters a1…a7 they imply (as the estimator crate's
//! [`Parameters`], the one definition of the vector).
//!
//! Rigid-body truth (Euler's equations in body rates p, q, r; DESIGN.md §2):
//!
//! ```text
//! v̇ = a1 · R e3 · U1 − g e3
//! ṗ = a2 · U2 + a3 · q r      a2 = l/Jx   a3 = (Jy − Jz)/Jx
//! q̇ = a4 · U3 + a5 · p r      a4 = l/Jy   a5 = (Jz − Jx)/Jy
//! ṙ = a6 · U4 + a7 · p q      a6 = 1/Jz   a7 = (Jx − Jy)/Jz
//! a1 = 1/m
//! ```
//!
//! U1 is the collective thrust [N] along body z, U2 and U3 are roll and pitch differential thrusts [N] acting
//! through the arm length l (torques l·U2 about body x and l·U3 about body y), U4 is the yaw torque [N·m].

use nalgebra::Vector3;
use quadest_estimator::Parameters;
use serde::{Deserialize, Serialize};

/// Physical parameters of one quadrotor. Defaults are the paper's Table 1 vehicle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct VehicleParams {
    /// Total mass [kg]. Default 0.25 (paper Table 1).
    pub mass_kg: f64,
    /// Arm length l from the centre of mass to each rotor axis [m]. Default 0.25 (paper Table 1).
    pub arm_length_m: f64,
    /// Principal moments of inertia `[Jx, Jy, Jz]` about the body axes [kg·m²]. Default `[0.033, 0.033, 0.061]`
    /// (paper Table 1).
    pub inertia_kg_m2: [f64; 3],
    /// Height of the centre of mass above the bottom of the landing gear [m] (sets the contact box). Default 0.05.
    pub landing_gear_height_m: f64,
}

impl Default for VehicleParams {
    fn default() -> Self {
        Self { mass_kg: 0.25, arm_length_m: 0.25, inertia_kg_m2: [0.033, 0.033, 0.061], landing_gear_height_m: 0.05 }
    }
}

/// Why a set of vehicle parameters is physically impossible.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VehicleError {
    /// A quantity that must be a positive finite number is not.
    #[error("{field} must be a positive finite number, got {value}")]
    NotPositive {
        /// Field name, e.g. `mass_kg`.
        field: &'static str,
        /// The offending value.
        value: f64,
    },
    /// Principal moments of a rigid body satisfy `Jx + Jy ≥ Jz` (and cyclic); these do not.
    #[error(
        "inertia_kg_m2 {inertia:?} violates the triangle inequality of a rigid body: {lhs_name} = {lhs} < {rhs_name} = {rhs}"
    )]
    TriangleInequality {
        /// The offending inertia `[Jx, Jy, Jz]`.
        inertia: [f64; 3],
        /// Left-hand side, e.g. `Jx + Jy`.
        lhs_name: &'static str,
        /// Its value [kg·m²].
        lhs: f64,
        /// Right-hand side, e.g. `Jz`.
        rhs_name: &'static str,
        /// Its value [kg·m²].
        rhs: f64,
    },
}

impl VehicleError {
    /// The offending field, e.g. `mass_kg` or `inertia_kg_m2`.
    pub fn field(&self) -> &'static str {
        match self {
            VehicleError::NotPositive { field, .. } => field.split(' ').next().unwrap_or(field),
            VehicleError::TriangleInequality { .. } => "inertia_kg_m2",
        }
    }
}

impl VehicleParams {
    /// Checks that the vehicle is physically possible: positive mass, arm and gear height, positive principal
    /// moments that satisfy the triangle inequality of a rigid body.
    pub fn validate(&self) -> Result<(), VehicleError> {
        let positive = |field: &'static str, value: f64| {
            if value.is_finite() && value > 0.0 { Ok(()) } else { Err(VehicleError::NotPositive { field, value }) }
        };
        positive("mass_kg", self.mass_kg)?;
        positive("arm_length_m", self.arm_length_m)?;
        positive("landing_gear_height_m", self.landing_gear_height_m)?;
        for (field, value) in ["inertia_kg_m2[0] (Jx)", "inertia_kg_m2[1] (Jy)", "inertia_kg_m2[2] (Jz)"]
            .into_iter()
            .zip(self.inertia_kg_m2)
        {
            positive(field, value)?;
        }
        let [jx, jy, jz] = self.inertia_kg_m2;
        // A relative slack of 1e-12 accepts planar bodies (Jz = Jx + Jy exactly) despite round-off.
        let slack = 1e-12 * (jx + jy + jz);
        for (lhs_name, lhs, rhs_name, rhs) in
            [("Jx + Jy", jx + jy, "Jz", jz), ("Jy + Jz", jy + jz, "Jx", jx), ("Jz + Jx", jz + jx, "Jy", jy)]
        {
            if lhs + slack < rhs {
                return Err(VehicleError::TriangleInequality {
                    inertia: self.inertia_kg_m2,
                    lhs_name,
                    lhs,
                    rhs_name,
                    rhs,
                });
            }
        }
        Ok(())
    }

    /// Principal inertia as a vector `(Jx, Jy, Jz)` [kg·m²].
    pub fn inertia_vector_kg_m2(&self) -> Vector3<f64> {
        Vector3::from(self.inertia_kg_m2)
    }

    /// Ground-truth model parameters a1…a7 (DESIGN.md §2).
    pub fn model_params(&self) -> Parameters {
        let [jx, jy, jz] = self.inertia_kg_m2;
        let l = self.arm_length_m;
        Parameters::from([1.0 / self.mass_kg, l / jx, (jy - jz) / jx, l / jy, (jz - jx) / jy, 1.0 / jz, (jx - jy) / jz])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn table1_vehicle_truth_matches_design() {
        let a = VehicleParams::default().model_params();
        let expected = [4.0, 7.576, -0.848, 7.576, 0.848, 16.39, 0.0];
        for (i, (got, want)) in a.iter().zip(expected).enumerate() {
            // DESIGN.md quotes four significant figures: compare to half a unit in the last quoted digit.
            assert!((got - want).abs() <= 5e-4 * want.abs().max(1.0), "a{} = {got}, want {want}", i + 1);
        }
        assert_relative_eq!(a[0], 4.0, max_relative = 1e-15);
        assert_eq!(a[6], 0.0);
    }

    #[test]
    fn impossible_vehicles_are_rejected_with_the_field() {
        let mut v = VehicleParams { mass_kg: 0.0, ..Default::default() };
        assert!(v.validate().unwrap_err().to_string().contains("mass_kg"));
        v = VehicleParams { mass_kg: -1.0, ..Default::default() };
        assert!(v.validate().unwrap_err().to_string().contains("mass_kg"));
        v = VehicleParams { inertia_kg_m2: [0.01, 0.01, 0.05], ..Default::default() };
        let msg = v.validate().unwrap_err().to_string();
        assert!(msg.contains("triangle") && msg.contains("Jx + Jy"), "{msg}");
        v = VehicleParams { inertia_kg_m2: [0.01, f64::NAN, 0.01], ..Default::default() };
        assert!(v.validate().unwrap_err().to_string().contains("Jy"));
        assert!(VehicleParams::default().validate().is_ok());
    }
}
