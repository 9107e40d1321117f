//! Error type for invalid physical parameters.

use std::fmt;

/// A physical parameter is outside its admissible range (for example a
/// non-positive smoothing length or reference density).
///
/// Constructors of the `sph` structs return this instead of panicking, so that
/// a bad value in an input script becomes a clear message.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParamError {
    message: String,
}

impl ParamError {
    /// An error with the given message.
    pub fn new(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
        }
    }

    /// The message describing what is wrong.
    pub fn message(&self) -> &str {
        &self.message
    }
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for ParamError {}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn require_positive(name: &str, value: f64) -> Result<f64, ParamError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ParamError::new(format!(
            "{name} must be a finite number > 0, got {value}"
        )))
    }
}

/// Checks that `value` is finite and not negative.
pub(crate) fn require_non_negative(name: &str, value: f64) -> Result<f64, ParamError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(ParamError::new(format!(
            "{name} must be a finite number >= 0, got {value}"
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positive_and_non_negative_checks() {
        assert_eq!(require_positive("h", 0.5), Ok(0.5));
        assert!(require_positive("h", 0.0).is_err());
        assert!(require_positive("h", f64::NAN).is_err());
        assert!(require_positive("h", f64::INFINITY).is_err());
        assert_eq!(require_non_negative("c", 0.0), Ok(0.0));
        assert!(require_non_negative("c", -1e-300).is_err());
        let e = require_positive("rho0", -1.0).unwrap_err();
        assert_eq!(e.to_string(), "rho0 must be a finite number > 0, got -1");
    }
}
