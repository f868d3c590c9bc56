//! What the test rig imposes on the unit: its displacement over time.
//! Reported in docs/physics.md section 2's convention, extension positive
//! (`s = -Z`); the models turn it into `Z` themselves.

use crate::error::Error;

mod sine;
mod step;
mod step_motion;
mod tabulated;
mod triangle;

pub use sine::Sine;
pub use step::Step;
pub use step_motion::StepMotion;
pub use tabulated::Tabulated;
pub use triangle::Triangle;

/// Displacement `s` (m), velocity `ds/dt` (m/s) and acceleration (m/s^2) at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kinematics {
    pub s: f64,
    pub v: f64,
    pub a: f64,
}

/// An imposed motion. Implementations must be smooth enough for a stiff
/// solver (continuous acceleration) and cheap: they are called every stage.
pub trait Excitation: Sync {
    fn kinematics(&self, t: f64) -> Kinematics;
    /// Lowest and highest `s` (m) the motion reaches.
    fn travel(&self) -> (f64, f64);
    /// Typical angular rate (rad/s), for the solver's absolute tolerances.
    fn rate_scale(&self) -> f64;
    /// How a message names this motion ("amplitude 0.05 m at 2 Hz").
    fn describe(&self) -> String;
    /// Checks the motion itself, before any unit sees it.
    fn validate(&self) -> Result<(), Error>;
}
