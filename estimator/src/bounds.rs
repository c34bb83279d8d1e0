//! Optional per-parameter bounds: a box the estimate is projected onto after every update.
//!
//! Projection is componentwise clamping. For the laws with a diagonal gain Γ this is the Γ⁻¹-weighted projection
//! onto the box, so the Lyapunov argument of Theorem 1 survives it (V = ½Z̃ᵀΓ⁻¹Z̃ does not grow when the true Z
//! lies in the box). Typical use: `a1 ≥ 0` so a physically impossible negative 1/m cannot appear.

use crate::error::ConfigError;
use crate::{PARAMETER_COUNT, PARAMETER_NAMES, Parameters};
use alloc::format;

/// Bounds of one parameter, each side optional (`None` = unbounded on that side). Default: unbounded.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ParameterBounds {
    /// Lower bound \[unit of the parameter\], finite when given. Default `None`.
    pub lower: Option<f64>,
    /// Upper bound \[unit of the parameter\], finite when given. Default `None`.
    pub upper: Option<f64>,
}

/// Validated bounds of all seven parameters (±∞ where unbounded).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    lower: Parameters,
    upper: Parameters,
}

impl Default for Bounds {
    fn default() -> Self {
        Self::unbounded()
    }
}

impl Bounds {
    /// No bounds on any parameter.
    pub fn unbounded() -> Self {
        Bounds { lower: Parameters::repeat(f64::NEG_INFINITY), upper: Parameters::repeat(f64::INFINITY) }
    }

    /// Validates per-parameter bounds (finite when given, lower ≤ upper). Errors name the field
    /// `bounds[i].lower` / `bounds[i].upper`.
    pub fn new(bounds: &[ParameterBounds; PARAMETER_COUNT]) -> Result<Self, ConfigError> {
        let mut out = Self::unbounded();
        for (i, b) in bounds.iter().enumerate() {
            if let Some(lo) = b.lower {
                if !lo.is_finite() {
                    return Err(ConfigError::out_of_range(format!("bounds[{i}].lower"), "finite", lo));
                }
                out.lower[i] = lo;
            }
            if let Some(hi) = b.upper {
                if !hi.is_finite() {
                    return Err(ConfigError::out_of_range(format!("bounds[{i}].upper"), "finite", hi));
                }
                out.upper[i] = hi;
            }
            if out.lower[i] > out.upper[i] {
                return Err(ConfigError::InvertedBounds {
                    parameter: PARAMETER_NAMES[i],
                    lower: out.lower[i],
                    upper: out.upper[i],
                });
            }
        }
        Ok(out)
    }

    /// Lower bounds (−∞ where unbounded).
    pub fn lower(&self) -> &Parameters {
        &self.lower
    }

    /// Upper bounds (+∞ where unbounded).
    pub fn upper(&self) -> &Parameters {
        &self.upper
    }

    /// Checks that `z` lies inside the bounds; the error names the first parameter outside.
    pub fn check(&self, z: &Parameters) -> Result<(), ConfigError> {
        for i in 0..PARAMETER_COUNT {
            let v = z[i];
            if !v.is_finite() {
                return Err(ConfigError::out_of_range(format!("initial_estimate[{i}]"), "finite", v));
            }
            if v < self.lower[i] || v > self.upper[i] {
                return Err(ConfigError::InitialEstimateOutOfBounds {
                    parameter: PARAMETER_NAMES[i],
                    value: v,
                    lower: self.lower[i],
                    upper: self.upper[i],
                });
            }
        }
        Ok(())
    }

    /// Clamps `z` into the bounds.
    pub fn project(&self, z: &mut Parameters) {
        for i in 0..PARAMETER_COUNT {
            z[i] = z[i].clamp(self.lower[i], self.upper[i]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validation_and_projection() {
        let mut b = [ParameterBounds::default(); PARAMETER_COUNT];
        b[0].lower = Some(0.0);
        let bounds = Bounds::new(&b).unwrap();
        let mut z = Parameters::repeat(-1.0);
        assert!(bounds.check(&z).is_err());
        bounds.project(&mut z);
        assert_eq!(z[0], 0.0);
        assert_eq!(z[1], -1.0);
        b[2] = ParameterBounds { lower: Some(1.0), upper: Some(0.0) };
        assert!(matches!(Bounds::new(&b), Err(ConfigError::InvertedBounds { parameter: "a3", .. })));
        b[2] = ParameterBounds { lower: Some(f64::NAN), upper: None };
        assert_eq!(Bounds::new(&b).unwrap_err().to_string(), "bounds[2].lower must be finite, got NaN");
    }
}
