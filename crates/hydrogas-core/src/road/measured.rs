//! A measured profile: elevation samples at distances (any spacing), as the
//! natural cubic spline the rig's tabulated motion uses
//! (`excitation::Tabulated`, the same code): elevation, slope and curvature
//! continuous. Shifted to start at zero elevation (the vehicle stands level
//! at `d = 0`); level at the last sample's elevation past the end.

use super::{Profile, Road};
use crate::error::Error;
use crate::excitation::{Excitation, Tabulated};

#[derive(Clone, Debug, PartialEq)]
pub struct Measured {
    spline: Tabulated,
    start: f64,
    end: f64,
    /// The first sample's elevation, taken off every sample.
    offset: f64,
    /// Twice the closest spacing of the samples (m).
    shortest: f64,
}

impl Measured {
    /// The spline through `(distance, elevation)` (m): at least four samples,
    /// distance strictly increasing, from zero or more.
    pub fn new(distance: Vec<f64>, elevation: Vec<f64>) -> Result<Self, Error> {
        let relabel = |e: Error| match e {
            Error::Excitation { reason } => Error::parameter("road.profile", reason.replace("time", "distance").replace(" s ", " m ")),
            other => other,
        };
        if distance.first().is_some_and(|d| *d < 0.0) {
            return Err(Error::parameter("road.distance", format!("must start at zero or more, got {} m", distance[0])));
        }
        let offset = elevation.first().copied().unwrap_or(0.0);
        let shortest = 2.0 * distance.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
        let shifted: Vec<f64> = elevation.iter().map(|e| e - offset).collect();
        let spline = Tabulated::new(distance, shifted).map_err(relabel)?;
        let (start, end) = spline.span();
        Ok(Measured { spline, start, end, offset, shortest })
    }
}

impl Road for Measured {
    fn at(&self, d: f64) -> Profile {
        if d < self.start {
            return Profile::FLAT;
        }
        if d > self.end {
            return Profile { h: self.spline.kinematics(self.end).s, slope: 0.0, curvature: 0.0 };
        }
        let k = self.spline.kinematics(d);
        Profile { h: k.s, slope: k.v, curvature: k.a }
    }

    fn shortest_feature(&self) -> f64 {
        self.shortest
    }

    fn describe(&self) -> String {
        format!("measured profile over {} m to {} m (offset {} m)", self.start, self.end, self.offset)
    }
}
