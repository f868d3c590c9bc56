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

impl From<SolverFailure> for Error {
    fn from(failure: SolverFailure) -> Self {
        Error::Solver(failure)
    }
}
