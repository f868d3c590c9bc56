//! A sine road `h = A sin(2 pi d / a)` from `d = 0`: at speed `v` a wheel
//! meets it at `f = v / a` (docs/physics.md section 5). Its slope jumps from 0 to
//! `2 pi A / a` at `d = 0` (the tyre feels the start as a velocity step, a
//! transient that a steady-state reading leaves out).

use super::{positive, Profile, Road};
use crate::error::Error;
use std::f64::consts::PI;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sine {
    /// Amplitude `A` (m).
    pub amplitude: f64,
    /// Wavelength `a` (m).
    pub wavelength: f64,
}

impl Sine {
    pub fn new(amplitude: f64, wavelength: f64) -> Result<Self, Error> {
        if !(amplitude.is_finite() && amplitude >= 0.0) {
            return Err(Error::parameter("road.amplitude", format!("must be zero or positive, got {amplitude}")));
        }
        Ok(Sine { amplitude, wavelength: positive("road.wavelength", wavelength)? })
    }
}

impl Road for Sine {
    fn at(&self, d: f64) -> Profile {
        if d < 0.0 {
            return Profile::FLAT;
        }
        let k = 2.0 * PI / self.wavelength;
        let (s, c) = (k * d).sin_cos();
        Profile { h: self.amplitude * s, slope: self.amplitude * k * c, curvature: -self.amplitude * k * k * s }
    }

    fn shortest_feature(&self) -> f64 {
        self.wavelength
    }

    fn describe(&self) -> String {
        format!("sine road of amplitude {} m and wavelength {} m", self.amplitude, self.wavelength)
    }
}
