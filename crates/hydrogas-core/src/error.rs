//! The core's error kinds, one variant each; the binding maps every variant
//! onto its own Python exception.

use crate::solver::SolverFailure;

#[derive(Clone, Debug, PartialEq)]
pub enum Error {
    /// A parameter value (or key) that cannot describe a unit.
    Parameter { key: String, reason: String },
    /// An excitation that is malformed or drives the unit beyond its stroke.
    Excitation { reason: String },
    /// The integrator could not go on.
    Solver(SolverFailure),
}

impl Error {
    pub fn parameter(key: &str, reason: impl Into<String>) -> Self {
        Error::Parameter { key: key.to_string(), reason: reason.into() }
    }
    pub fn excitation(reason: impl Into<String>) -> Self {
        Error::Excitation { reason: reason.into() }
    }
}

/// A number as a person writes it in a message: six significant digits, no
/// float noise (`173.14999999999998` is `173.15`).
pub fn human(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    let rounded: f64 = format!("{x:.5e}").parse().unwrap_or(x);
    format!("{rounded}")
}

impl std::fmt::Display for Error {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Error::Parameter { key, reason } => write!(f, "parameter '{key}': {reason}"),
            Error::Excitation { reason } => write!(f, "excitation: {reason}"),
            Error::Solver(failure) => write!(f, "{failure}"),
        }
    }
}

impl std::error::Error for Error {}

#[cfg(test)]
mod tests {
    #[test]
    fn numbers_in_messages_lose_their_float_noise() {
        assert_eq!(super::human(173.14999999999998), "173.15");
        assert_eq!(super::human(-100.0 + 273.15), "173.15");
        assert_eq!(super::human(1e7), "10000000");
        assert_eq!(super::human(2.37583e-5), "0.0000237583");
    }
}

impl From<SolverFailure> for Error {
    fn from(failure: SolverFailure) -> Self {
        Error::Solver(failure)
    }
}
