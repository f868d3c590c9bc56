//! Units on a vehicle (docs/vehicle.md): wheel stations under a hull, driven
//! over a road, in one stiff system on the same integrator as the rig.
//!
//! Signs: `z` up from each body's static position, pitch `theta` nose-up, a
//! hull point `x` ahead of the CG moves `z_b + x theta` (small angles);
//! wheel travel `w = z_w - z_b - x theta` positive in bump; the element's
//! `s` (extension positive) falls as `w` rises; forces on bodies positive up.
//!
//! - [`geometry`]: direct mounting or trailing arm, the motion ratio `ds/dw`.
//! - [`Station`]: road wheel (unsprung mass, point-contact tyre that only
//!   pushes), suspension element (a unit of either model, any gas, or a
//!   linear spring and damper), bump and rebound stops (the end stops' law,
//!   `components::end_stop`).
//! - [`Vehicle`]: hull (heave; pitch when it has a pitch inertia) and its
//!   stations, settled to static equilibrium by a Newton solve when built.
//! - [`system`]: the stiff system and its block-structured stage solve.
//! - [`ride`]: a run over a road at a speed, sampled into named columns.
//!
//! The piston's mass `m_p` (the `m_p d2Z/dt2` of docs/physics.md's force) moves
//! with the wheel end of the unit: it is lumped into the station's unsprung
//! mass as `m_p r_0^2` (`r_0` the static motion ratio; exact for direct
//! mounting), and the unit's force is taken without its inertia term, so no
//! body's acceleration appears on the right-hand side of another's.

pub mod geometry;
pub mod ride;
mod statics;
pub mod system;

pub use geometry::{Linkage, Mounting};
pub use ride::{column_names, ride, ride_batch, ride_batch_keeping, ride_batch_reporting, ride_keeping, RideJob, RideOptions, RideResult, RIDE_ATOL, RIDE_METHOD, RIDE_RTOL};

use crate::components::end_stop::EndStops;
use crate::error::Error;
use crate::unit::AnyUnit;

/// What carries a station's share of the hull.
#[derive(Clone, Debug, PartialEq)]
pub enum Suspension {
    /// A hydro-gas unit of either model and any gas.
    Unit(AnyUnit),
    /// A linear spring and damper at the element (a torsion bar and a damper):
    /// tension `F = F_0 + k s + c ds/dt`, `F_0` at `s = 0`.
    Linear { stiffness: f64, damping: f64, static_force: f64 },
}

impl Suspension {
    /// Its number of states.
    pub fn states(&self) -> usize {
        match self {
            Suspension::Unit(u) => u.driven().states(),
            Suspension::Linear { .. } => 0,
        }
    }

    /// Tension (N) held still at `s` and `dF/ds`.
    fn static_curve(&self, s: f64) -> Result<(f64, f64), Error> {
        match self {
            Suspension::Unit(u) => u.driven().static_curve(s),
            Suspension::Linear { stiffness, static_force, .. } => Ok((static_force + stiffness * s, *stiffness)),
        }
    }

    /// The piston's mass that rides with the wheel (kg).
    fn moving_mass(&self) -> f64 {
        match self {
            Suspension::Unit(AnyUnit::Paper(u)) => u.params.piston_mass,
            Suspension::Unit(AnyUnit::Extended(u)) => u.params.base.piston_mass,
            Suspension::Linear { .. } => 0.0,
        }
    }
}

/// A bump or rebound stop: contact from `travel` (m of wheel travel from
/// static) with the Hunt-Crossley law of `components::end_stop`
/// (`k d + c d dd/dt`, `c` in N s/m^2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stop {
    pub travel: f64,
    pub stiffness: f64,
    pub damping: f64,
}

/// One wheel station.
#[derive(Clone, Debug, PartialEq)]
pub struct Station {
    pub name: String,
    /// Position ahead of the hull's CG (m).
    pub x: f64,
    pub suspension: Suspension,
    pub mounting: Mounting,
    pub wheel_mass: f64,
    pub tyre_stiffness: f64,
    pub tyre_damping: f64,
    /// The tyre's contact length (m) over which it averages the road (`road::averaged`);
    /// 0, the default, a point contact.
    pub contact_length: f64,
    /// Bump stop in `w`: `EndStops` with only its compression side.
    pub bump: EndStops,
    /// Rebound stop in `w`: only its rebound side.
    pub rebound: EndStops,
}

impl Station {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        key: &str,
        name: String,
        x: f64,
        suspension: Suspension,
        mounting: Mounting,
        wheel_mass: f64,
        tyre_stiffness: f64,
        tyre_damping: f64,
        bump: Option<Stop>,
        rebound: Option<Stop>,
    ) -> Result<Station, Error> {
        let k = |name: &str| format!("{key}.{name}");
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 { Ok(v) } else { Err(Error::parameter(&k(name), format!("must be positive, got {v}"))) }
        };
        let non_negative = |name: &str, v: f64| {
            if v.is_finite() && v >= 0.0 { Ok(v) } else { Err(Error::parameter(&k(name), format!("must be zero or positive, got {v}"))) }
        };
        if !x.is_finite() {
            return Err(Error::parameter(&k("x"), format!("must be finite, got {x}")));
        }
        positive("wheel_mass", wheel_mass)?;
        positive("tyre_stiffness", tyre_stiffness)?;
        non_negative("tyre_damping", tyre_damping)?;
        if let Suspension::Linear { stiffness, damping, static_force } = suspension {
            positive("suspension.stiffness", stiffness)?;
            non_negative("suspension.damping", damping)?;
            if !static_force.is_finite() {
                return Err(Error::parameter(&k("suspension.static_force"), "must be finite"));
            }
        }
        mounting.validate(&k("mounting"))?;
        let stop = |name: &str, s: Option<Stop>| -> Result<Option<Stop>, Error> {
            if let Some(s) = s {
                positive(&format!("{name}.travel"), s.travel)?;
                positive(&format!("{name}.stiffness"), s.stiffness)?;
                non_negative(&format!("{name}.damping"), s.damping)?;
            }
            Ok(s)
        };
        let bump = stop("bump_stop", bump)?
            .map_or(EndStops::NONE, |s| EndStops { compression: s.travel, rebound: f64::INFINITY, stiffness: s.stiffness, damping: s.damping });
        let rebound = stop("rebound_stop", rebound)?
            .map_or(EndStops::NONE, |s| EndStops { compression: f64::INFINITY, rebound: s.travel, stiffness: s.stiffness, damping: s.damping });
        Ok(Station { name, x, suspension, mounting, wheel_mass, tyre_stiffness, tyre_damping, contact_length: 0.0, bump, rebound })
    }

    /// The station with a tyre that averages the road over `length` (m, zero or positive;
    /// docs/vehicle.md section 3.1); `key` names the station in messages.
    pub fn with_contact_length(mut self, key: &str, length: f64) -> Result<Station, Error> {
        if !(length.is_finite() && length >= 0.0) {
            return Err(Error::parameter(&format!("{key}.tyre_contact_length"), format!("must be zero (a point contact) or positive, got {length} m")));
        }
        self.contact_length = length;
        Ok(self)
    }
}

/// The hull: mass, pitch inertia (0 for heave alone: a quarter vehicle),
/// and the driver's seat (m ahead of the CG) where the seat acceleration is read.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hull {
    pub mass: f64,
    pub pitch_inertia: f64,
    pub seat_x: f64,
}

/// A station at static equilibrium.
#[derive(Clone, Debug, PartialEq)]
pub struct StationStatic {
    /// Wheel travel (m, bump positive) from the reference position (element at `s = 0`).
    pub travel: f64,
    /// The element's displacement `s` (m).
    pub s: f64,
    /// The element's tension (N).
    pub force: f64,
    pub motion_ratio: f64,
    /// The force between wheel and hull (N, up on the hull).
    pub wheel_force: f64,
    pub tyre_force: f64,
    pub tyre_deflection: f64,
    /// Unsprung mass with the piston's share (kg).
    pub unsprung_mass: f64,
    /// The unit's states at rest (empty for a linear element).
    pub unit_state: Vec<f64>,
}

/// The vehicle at static equilibrium, from its reference position.
#[derive(Clone, Debug, PartialEq)]
pub struct Statics {
    /// Hull heave (m) and pitch (rad) from the reference position.
    pub heave: f64,
    pub pitch: f64,
    pub stations: Vec<StationStatic>,
    /// Newton iterations taken.
    pub iterations: usize,
}

/// A hull on its wheel stations, settled under gravity.
#[derive(Clone, Debug, PartialEq)]
pub struct Vehicle {
    pub name: String,
    pub gravity: f64,
    pub hull: Hull,
    pub stations: Vec<Station>,
    pub statics: Statics,
}

impl Vehicle {
    /// Checks the vehicle and settles it to static equilibrium; errors name the key.
    pub fn new(name: String, gravity: f64, hull: Hull, stations: Vec<Station>) -> Result<Vehicle, Error> {
        if !(gravity.is_finite() && gravity > 0.0) {
            return Err(Error::parameter("gravity", format!("must be positive, got {gravity}")));
        }
        if !(hull.mass.is_finite() && hull.mass > 0.0) {
            return Err(Error::parameter("hull.mass", format!("must be positive, got {} kg", hull.mass)));
        }
        if !(hull.pitch_inertia.is_finite() && hull.pitch_inertia >= 0.0) {
            return Err(Error::parameter("hull.pitch_inertia", format!("must be zero (heave only) or positive, got {}", hull.pitch_inertia)));
        }
        if !hull.seat_x.is_finite() {
            return Err(Error::parameter("hull.seat_x", "must be finite"));
        }
        if stations.is_empty() {
            return Err(Error::parameter("stations", "a vehicle needs at least one station"));
        }
        if hull.pitch_inertia == 0.0 && stations.len() > 1 {
            return Err(Error::parameter("hull.pitch_inertia", format!("must be positive for {} stations (zero is a quarter vehicle: one station)", stations.len())));
        }
        if hull.pitch_inertia > 0.0 {
            let (lo, hi) = stations.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), s| (l.min(s.x), h.max(s.x)));
            if !(lo < 0.0 && hi > 0.0) {
                return Err(Error::parameter(
                    "stations",
                    format!("a hull in pitch needs stations both ahead of and behind its CG (x from {lo} m to {hi} m)"),
                ));
            }
        }
        let statics = statics::settle(gravity, &hull, &stations)?;
        Ok(Vehicle { name, gravity, hull, stations, statics })
    }

    /// Whether the hull pitches (a pitch-plane vehicle) or only heaves (a quarter vehicle).
    pub fn pitches(&self) -> bool {
        self.hull.pitch_inertia > 0.0
    }

    /// Position (m ahead of the CG) of the front station, the one whose distance along the road is the run's.
    pub fn front(&self) -> f64 {
        self.stations.iter().map(|s| s.x).fold(f64::NEG_INFINITY, f64::max)
    }
}

#[cfg(test)]
mod tests;
