//! quadest-estimator: online estimation of the seven quadrotor model parameters a1…a7.
//!
//! The estimator never sees ground truth. It is fed one measurement [`Sample`] at a time (gyro body rates,
//! attitude, world velocity, optionally the accelerometer's specific force, the inputs U1…U4 and g) and keeps
//! an estimate of
//!
//! ```text
//! Z = (a1 … a7)ᵀ,   a1 = 1/m,   a2 = l/Jx,  a3 = (Jy − Jz)/Jx,
//!                               a4 = l/Jy,  a5 = (Jz − Jx)/Jy,
//!                               a6 = 1/Jz,  a7 = (Jx − Jy)/Jz
//! ```
//!
//! in the rigid-body model (DESIGN §2; body rates p, q, r; U1 collective thrust \[N\], U2, U3 differential thrust
//! \[N\] acting through the arm l, U4 yaw torque \[N·m\]):
//!
//! ```text
//! v̇ = a1 · R e3 · U1 − g e3
//! ṗ = a2 U2 + a3 q r,   q̇ = a4 U3 + a5 p r,   ṙ = a6 U4 + a7 p q
//! ```
//!
//! # Pipeline
//!
//! 1. [`filter`]: every signal passes the same first-order filter 1/(k s + 1) (paper eq. 3). The discretisation
//!    keeps the identity X = Y·Z (paper eq. 4–6) exact in discrete time; configurations that would silently bias
//!    the estimate are refused.
//! 2. [`regressor`]: builds the filtered regression X = Y·Z from a sample ([`Regression`]).
//! 3. [`law`]: one of seven estimation laws behind the [`EstimationLaw`] trait: the paper's `adaptive` law
//!    (eq. 7, 9, 12), `finite_time`, `rls`, `gradient`, `drem`, `batch_ls` and `iv` (instrumental variables).
//! 4. [`excitation`]: the online persistent-excitation check (the paper's contribution (3)), per block.
//! 5. [`terms`] (optional): model terms real flights need — a trim and a damping column per rotational axis, a
//!    translational drag column, band-limited regression — projected out exactly before the law.
//! 6. [`estimator`]: [`Estimator`] ties them together and reports [`Diagnostics`] every sample.
//!
//! [`input_model`] turns what a flight controller has (per-rotor commands, ESC rotor-speed telemetry) into the
//! inputs U1…U4 through the estimator's own nominal rotor model.
//!
//! # Block structure
//!
//! The information matrix P = ∫ e^{−ℓ(t−r)} YᵀY dr is block-diagonal with the four blocks of [`BlockId`]:
//! {a1}, {a2, a3}, {a4, a5}, {a6, a7}. Every law solves the four blocks as independent 1×1 / 2×2
//! subproblems with fixed-size nalgebra types and no heap allocation per update.
//!
//! # Embedding
//!
//! The crate is `no_std` (with `alloc`) when built without its default `std` feature; enable `libm` then for the
//! maths (`quadest-estimator = { default-features = false, features = ["libm"] }`). Nothing allocates per sample.
//! `serde` and `schemars` features give the configuration types the scenario files' form.
//! `examples/flight_controller_loop.rs` feeds it from a plain loop, with a law of its own.
//!
//! # Where the paper is wrong (and what this crate does)
//!
//! * Theorem 1 needs λmin(P) > σ > 0; its proof writes λmax. The convergence rate μ = 2σ/λmax(Γ⁻¹) holds with
//!   σ a lower bound of λmin(P).
//! * Its value a6 = 4.10 is l/Jz; its definition (and ours, with U4 a torque) is a6 = 1/Jz = 16.39 for the
//!   Table 1 vehicle.
//! * Its roll/pitch equations attach the wrong inertia ratios to the axes; we use Euler's equations (the sign
//!   of a3/a5 flips against its Table values).
//! * Its rotational rows use Euler-angle rates; those rows are only exact at hover. The body-rate form is the
//!   default; the Euler-rate form ([`RegressorForm::EulerRates`]) exists to show the bias.

#![cfg_attr(not(any(feature = "std", test)), no_std)]

extern crate alloc;

#[cfg(not(any(feature = "std", feature = "libm")))]
compile_error!("quadest-estimator needs its `std` feature (default) or, without it, its `libm` feature for the maths");

pub mod bounds;
pub mod error;
pub mod estimator;
pub mod excitation;
pub mod filter;
pub mod information;
pub mod input_model;
pub mod law;
pub mod linalg;
pub mod regressor;
pub mod terms;

pub use bounds::{Bounds, ParameterBounds};
pub use error::{ConfigError, SampleError, StructureError};
pub use estimator::{Diagnostics, Estimator, EstimatorConfig};
pub use excitation::{ExcitationConfig, ExcitationCriterion, ExcitationMonitor, ExcitationReport};
pub use filter::{FilterConfig, FilterDiscretisation, FilterInitialisation};
pub use information::Information;
pub use input_model::{MotorModel, RotorLayout, RotorModel, RotorModelConfig};
pub use law::{
    AdaptiveConfig, BatchLsConfig, DremConfig, EstimationLaw, FiniteTimeConfig, Gain, GradientConfig, IvConfig, Law,
    LawConfig, LawKind, LawSetup, MIN_CONDITIONING, RlsConfig, TimeStep,
};
pub use regressor::{
    BlockStats, Inputs, Regression, RegressorAlignment, RegressorConfig, RegressorForm, Sample, TranslationalRows,
    TranslationalSource,
};
pub use terms::{BandConfig, Damping, ModelTerms, ModelTermsConfig, TermColumns, TermEstimate, Trim};

use nalgebra::SVector;

/// Number of estimated parameters (a1…a7).
pub const PARAMETER_COUNT: usize = 7;

/// The parameter vector Z = (a1 … a7)ᵀ. Units: a1 \[1/kg\], a2 and a4 \[m/(kg·m²)\], a3, a5, a7 \[1\],
/// a6 \[1/(kg·m²)\].
pub type Parameters = SVector<f64, PARAMETER_COUNT>;

/// Parameter names, index i holds the name of Z\[i\]: `["a1", …, "a7"]`.
pub const PARAMETER_NAMES: [&str; PARAMETER_COUNT] = ["a1", "a2", "a3", "a4", "a5", "a6", "a7"];

/// Number of independent blocks of the information matrix P.
pub const BLOCK_COUNT: usize = 4;

/// One block of the block-diagonal information matrix P: the parameters that share regressor rows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BlockId {
    /// {a1}: the translational rows (collective thrust).
    Thrust,
    /// {a2, a3}: the roll row ṗ = a2 U2 + a3 q r.
    Roll,
    /// {a4, a5}: the pitch row q̇ = a4 U3 + a5 p r.
    Pitch,
    /// {a6, a7}: the yaw row ṙ = a6 U4 + a7 p q.
    Yaw,
}

impl BlockId {
    /// All blocks in order (thrust, roll, pitch, yaw); index i of every per-block array refers to `ALL[i]`.
    pub const ALL: [BlockId; BLOCK_COUNT] = [BlockId::Thrust, BlockId::Roll, BlockId::Pitch, BlockId::Yaw];

    /// Stable lower-case name: `"thrust"`, `"roll"`, `"pitch"`, `"yaw"` (for reports and logs).
    pub fn name(self) -> &'static str {
        match self {
            BlockId::Thrust => "thrust",
            BlockId::Roll => "roll",
            BlockId::Pitch => "pitch",
            BlockId::Yaw => "yaw",
        }
    }

    /// Position of this block in [`BlockId::ALL`] and in every per-block array.
    pub fn index(self) -> usize {
        match self {
            BlockId::Thrust => 0,
            BlockId::Roll => 1,
            BlockId::Pitch => 2,
            BlockId::Yaw => 3,
        }
    }

    /// Indices into [`Parameters`] of the block's members (`Thrust` → `[0]`, `Roll` → `[1, 2]`, …).
    pub fn parameters(self) -> &'static [usize] {
        match self {
            BlockId::Thrust => &[0],
            BlockId::Roll => &[1, 2],
            BlockId::Pitch => &[3, 4],
            BlockId::Yaw => &[5, 6],
        }
    }

    /// The block containing parameter `index` (0-based, a1 is 0); `None` for `index >= 7`.
    pub fn of_parameter(index: usize) -> Option<BlockId> {
        match index {
            0 => Some(BlockId::Thrust),
            1 | 2 => Some(BlockId::Roll),
            3 | 4 => Some(BlockId::Pitch),
            5 | 6 => Some(BlockId::Yaw),
            _ => None,
        }
    }
}

impl core::fmt::Display for BlockId {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_partition_the_parameters() {
        let mut seen = [false; PARAMETER_COUNT];
        for block in BlockId::ALL {
            assert_eq!(BlockId::ALL[block.index()], block);
            for &i in block.parameters() {
                assert!(!seen[i]);
                seen[i] = true;
                assert_eq!(BlockId::of_parameter(i), Some(block));
            }
        }
        assert!(seen.iter().all(|&s| s));
        assert_eq!(BlockId::of_parameter(7), None);
    }
}
