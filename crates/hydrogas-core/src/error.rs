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
    /// The run needs more memory than could be had.
    Resource { reason: String },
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
/// float noise (`173.14999999999998` is `173.15`), positional from 1e-5 to
/// 1e8 and in e-notation outside (`1e13`, not fourteen digits; `1e300`, not 301).
pub fn human(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".into();
    }
    let sci = format!("{x:.5e}");
    let (mantissa, exponent) = sci.split_once('e').expect("e-notation");
    let exponent: i32 = exponent.parse().expect("an exponent");
    if (-5..8).contains(&exponent) {
        let rounded: f64 = sci.parse().unwrap_or(x);
        format!("{rounded}")
    } else {
        let m = mantissa.trim_end_matches('0').trim_end_matches('.');
        format!("{m}e{exponent}")
    }
}

impl std::fmt::Display for Error {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Error::Parameter { key, reason } => write!(f, "parameter '{key}': {reason}"),
            Error::Excitation { reason } => write!(f, "excitation: {reason}"),
            Error::Solver(failure) => write!(f, "{failure}"),
            Error::Resource { reason } => write!(f, "{reason}"),
        }
    }
}

impl std::error::Error for Error {}

/// Allocates an empty vector with room for `n` values, or says how much it could not have.
pub fn try_vec<T>(n: usize, what: &str) -> Result<Vec<T>, Error> {
    let mut v = Vec::new();
    v.try_reserve_exact(n).map_err(|_| Error::Resource {
        reason: format!("out of memory: {what} needs {} bytes for {n} values", human((n * std::mem::size_of::<T>()) as f64)),
    })?;
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_as_a_person_writes_them() {
        assert_eq!(human(1e13), "1e13");
        assert_eq!(human(1e300), "1e300");
        assert_eq!(human(173.14999999999998), "173.15");
        assert_eq!(human(-2.5e-7), "-2.5e-7");
        assert_eq!(human(0.025), "0.025");
        assert_eq!(human(10e6), "10000000");
        assert_eq!(human(1e9), "1e9");
        assert_eq!(human(123456.0), "123456");
        assert_eq!(human(f64::NAN), "NaN");
        assert_eq!(human(-100.0 + 273.15), "173.15");
        assert_eq!(human(2.37583e-5), "0.0000237583");
    }

    #[test]
    fn an_impossible_allocation_is_an_error_not_an_abort() {
        let err = try_vec::<f64>(usize::MAX / 16, "the trace").unwrap_err();
        assert!(matches!(err, Error::Resource { .. }) && err.to_string().contains("out of memory"), "{err}");
    }
}

impl From<SolverFailure> for Error {
    fn from(failure: SolverFailure) -> Self {
        Error::Solver(failure)
    }
}
