//! The one shape of a validation error in the root package: the field path that is wrong, and why.
//!
//! Section checks return a [`FieldError`] with the field relative to their section; the caller puts it under its
//! own path ([`FieldError::under`]) and finally into the file's error (`ScenarioError::Invalid`, located in the
//! text), so every message reads `file: section.field: reason`.

/// A field path (e.g. `vehicle.mass_kg`, `estimators[0].rate_hz`) and why its value is rejected.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{field}: {reason}")]
pub struct FieldError {
    /// Field path.
    pub field: String,
    /// Why it is rejected.
    pub reason: String,
}

impl FieldError {
    /// `field` rejected for `reason`.
    pub fn new(field: impl Into<String>, reason: impl Into<String>) -> Self {
        Self { field: field.into(), reason: reason.into() }
    }

    /// The same error seen from the section holding `prefix`: field `prefix.field`.
    pub fn under(self, prefix: &str) -> Self {
        Self { field: format!("{prefix}.{}", self.field), reason: self.reason }
    }
}

/// The `(field, reason)` pairs of the `estimators:` section's conversion.
impl From<(String, String)> for FieldError {
    fn from((field, reason): (String, String)) -> Self {
        Self { field, reason }
    }
}
