//! Discrete obstacles on level road, from `start` (m) over `length` (m):
//!
//! - bump: `h = H sin(pi u)`, `u = (d - start) / length` in [0, 1] (a half sine up);
//! - pothole: the same downwards;
//! - ramp: `h = H u`, then level at `H`;
//! - step: a rise of `H` smoothed over `length` (default 0.05 m, about a
//!   tyre's contact patch) by the quintic `H (10 u^3 - 15 u^4 + 6 u^5)`,
//!   which is C2: the tyre sees a finite slope (at most `1.875 H / length`)
//!   where a true step would give its damper an infinite speed.
//!
//! The half sine and the ramp keep their kinks at the ends (their slope
//! jumps there), as the shapes are defined.

use super::{finite, positive, Profile, Road};
use crate::error::Error;
use std::f64::consts::PI;

/// The smoothing length of a step when none is given (m).
pub const STEP_SMOOTHING: f64 = 0.05;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    Bump,
    Pothole,
    Ramp,
    Step,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Obstacle {
    pub shape: Shape,
    /// Height `H` (m); a pothole's depth.
    pub height: f64,
    /// Length (m): the bump's, the pothole's, the ramp's, or a step's smoothing length.
    pub length: f64,
    /// Distance (m) where it begins.
    pub start: f64,
}

impl Obstacle {
    /// `kind` one of "bump", "pothole", "ramp", "step"; `length` None for a step's default.
    pub fn new(kind: &str, height: f64, length: Option<f64>, start: f64) -> Result<Self, Error> {
        let shape = match kind {
            "bump" => Shape::Bump,
            "pothole" => Shape::Pothole,
            "ramp" => Shape::Ramp,
            "step" => Shape::Step,
            other => return Err(Error::parameter("road.kind", format!("unknown obstacle '{other}'"))),
        };
        let length = match (shape, length) {
            (Shape::Step, None) => STEP_SMOOTHING,
            (_, None) => return Err(Error::parameter("road.length", "missing")),
            (_, Some(l)) => positive("road.length", l)?,
        };
        let start = finite("road.start", start)?;
        if start < 0.0 {
            return Err(Error::parameter("road.start", format!("must be zero or positive, got {start} m")));
        }
        Ok(Obstacle { shape, height: finite("road.height", height)?, length, start })
    }
}

impl Road for Obstacle {
    fn at(&self, d: f64) -> Profile {
        let (hgt, len) = (self.height, self.length);
        let u = (d - self.start) / len;
        if u < 0.0 {
            return Profile::FLAT;
        }
        match self.shape {
            Shape::Bump | Shape::Pothole => {
                if u > 1.0 {
                    return Profile::FLAT;
                }
                let sign = if self.shape == Shape::Bump { 1.0 } else { -1.0 };
                let k = PI / len;
                let (s, c) = (PI * u).sin_cos();
                Profile { h: sign * hgt * s, slope: sign * hgt * k * c, curvature: -sign * hgt * k * k * s }
            }
            Shape::Ramp => {
                if u > 1.0 {
                    Profile { h: hgt, slope: 0.0, curvature: 0.0 }
                } else {
                    Profile { h: hgt * u, slope: hgt / len, curvature: 0.0 }
                }
            }
            Shape::Step => {
                if u > 1.0 {
                    return Profile { h: hgt, slope: 0.0, curvature: 0.0 };
                }
                let (u2, u3) = (u * u, u * u * u);
                Profile {
                    h: hgt * (10.0 * u3 - 15.0 * u3 * u + 6.0 * u3 * u2),
                    slope: hgt * 30.0 * u2 * (1.0 - u) * (1.0 - u) / len,
                    curvature: hgt * 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (len * len),
                }
            }
        }
    }

    fn shortest_feature(&self) -> f64 {
        self.length
    }

    fn describe(&self) -> String {
        let what = match self.shape {
            Shape::Bump => "bump",
            Shape::Pothole => "pothole",
            Shape::Ramp => "ramp",
            Shape::Step => "step",
        };
        format!("{what} of height {} m and length {} m at {} m", self.height, self.length, self.start)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slopes_and_curvatures_are_the_derivatives_of_the_shapes() {
        for kind in ["bump", "pothole", "ramp", "step"] {
            let o = Obstacle::new(kind, 0.1, Some(0.4), 2.0).unwrap();
            for d in [1.0, 2.05, 2.13, 2.2, 2.31, 2.39, 3.0] {
                let h = 1e-6;
                let (p, m, c) = (o.at(d + h), o.at(d - h), o.at(d));
                assert!(((p.h - m.h) / (2.0 * h) - c.slope).abs() < 1e-6, "{kind} slope at {d}");
                assert!(((p.slope - m.slope) / (2.0 * h) - c.curvature).abs() < 1e-4, "{kind} curvature at {d}");
            }
        }
        // The smoothed step is continuous in its slope at both ends and rises by its height.
        let s = Obstacle::new("step", 0.05, None, 1.0).unwrap();
        assert_eq!(s.at(1.0).slope, 0.0);
        assert!(s.at(1.0 + STEP_SMOOTHING).slope.abs() < 1e-12);
        assert!((s.at(5.0).h - 0.05).abs() < 1e-15);
        assert!(Obstacle::new("bump", 0.1, None, 0.0).unwrap_err().to_string().contains("road.length"));
    }
}
