//! Configuration errors shared by the sensor models (MPU-6050, motion capture, attitude filter).

/// A sensor configuration that cannot be simulated, naming the offending field and why.
///
/// Field names are paths inside the sensor's configuration (e.g. `gyro.noise_density_rad_s_sqrt_hz`).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SensorConfigError {
    /// A value that must be finite and ≥ 0 is not.
    #[error("{field}: {value} must be finite and non-negative")]
    Negative {
        /// Field path.
        field: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A value that must be finite and > 0 is not.
    #[error("{field}: {value} must be finite and positive")]
    NotPositive {
        /// Field path.
        field: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A value outside its allowed interval.
    #[error("{field}: {value} is outside the allowed range [{min}, {max}]")]
    OutOfRange {
        /// Field path.
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// Smallest allowed value.
        min: f64,
        /// Largest allowed value.
        max: f64,
    },
    /// A sensor would produce samples faster than the physics steps that drive it.
    #[error(
        "{field}: output rate {rate_hz} Hz is above the physics rate {physics_rate_hz} Hz \
         (at most one sample per physics step)"
    )]
    RateAbovePhysics {
        /// Field path (the setting that determines the rate).
        field: &'static str,
        /// Resulting output rate \[Hz\].
        rate_hz: f64,
        /// Physics rate \[Hz\].
        physics_rate_hz: f64,
    },
    /// `DLPF_CFG` outside 0–6 (7 is reserved in the datasheet).
    #[error("dlpf_cfg: {value} is not a valid DLPF_CFG (0–6; 7 is reserved)")]
    DlpfCfg {
        /// The rejected register value.
        value: u8,
    },
    /// A full-scale range the device does not offer.
    #[error("{field}: {value} is not a supported full-scale range (supported: {supported:?})")]
    UnsupportedFullScale {
        /// Field path.
        field: &'static str,
        /// The rejected range.
        value: u32,
        /// The ranges the device offers.
        supported: &'static [u32],
    },
    /// The physics rate passed alongside the configuration is not a finite positive number.
    #[error("physics_rate_hz: {value} must be finite and positive")]
    PhysicsRate {
        /// The rejected rate \[Hz\].
        value: f64,
    },
}

/// `Ok` when `value` is finite and ≥ 0.
pub(crate) fn non_negative(field: &'static str, value: f64) -> Result<(), SensorConfigError> {
    if value.is_finite() && value >= 0.0 { Ok(()) } else { Err(SensorConfigError::Negative { field, value }) }
}

/// `Ok` when `value` is finite and > 0.
pub(crate) fn positive(field: &'static str, value: f64) -> Result<(), SensorConfigError> {
    if value.is_finite() && value > 0.0 { Ok(()) } else { Err(SensorConfigError::NotPositive { field, value }) }
}

/// `Ok` when `value` lies in `[min, max]`.
pub(crate) fn in_range(field: &'static str, value: f64, min: f64, max: f64) -> Result<(), SensorConfigError> {
    if value.is_finite() && (min..=max).contains(&value) {
        Ok(())
    } else {
        Err(SensorConfigError::OutOfRange { field, value, min, max })
    }
}

/// `Ok` when `physics_rate_hz` is finite and positive.
pub(crate) fn physics_rate(physics_rate_hz: f64) -> Result<(), SensorConfigError> {
    if physics_rate_hz.is_finite() && physics_rate_hz > 0.0 {
        Ok(())
    } else {
        Err(SensorConfigError::PhysicsRate { value: physics_rate_hz })
    }
}
