//! The MTS rig's sine.

use super::{Excitation, Kinematics};
use crate::error::Error;
use std::f64::consts::PI;

/// The MTS rig's sine, MODEL.md section 5: `s(t) = A sin(2 pi f t)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sine {
    /// `f` (Hz).
    pub frequency: f64,
    /// `A` (m).
    pub amplitude: f64,
}

impl Sine {
    pub fn omega(&self) -> f64 {
        2.0 * PI * self.frequency
    }

    pub fn period(&self) -> f64 {
        1.0 / self.frequency
    }

    /// `cycles * points_per_cycle + 1` evenly spaced instants from 0 to `cycles` periods.
    pub fn sample_times(&self, cycles: usize, points_per_cycle: usize) -> Vec<f64> {
        let dt = self.period() / points_per_cycle as f64;
        (0..=cycles * points_per_cycle).map(|k| k as f64 * dt).collect()
    }
}

impl Excitation for Sine {
    fn kinematics(&self, t: f64) -> Kinematics {
        let w = self.omega();
        let (sin, cos) = (w * t).sin_cos();
        Kinematics { s: self.amplitude * sin, v: self.amplitude * w * cos, a: -self.amplitude * w * w * sin }
    }

    fn travel(&self) -> (f64, f64) {
        (-self.amplitude, self.amplitude)
    }

    fn rate_scale(&self) -> f64 {
        self.omega()
    }

    fn describe(&self) -> String {
        format!("amplitude {} m at {} Hz", self.amplitude, self.frequency)
    }

    fn validate(&self) -> Result<(), Error> {
        if !(self.frequency.is_finite() && self.frequency > 0.0) {
            return Err(Error::excitation(format!("frequency must be positive and finite, got {} Hz", self.frequency)));
        }
        if !(self.amplitude.is_finite() && self.amplitude >= 0.0) {
            return Err(Error::excitation(format!("amplitude must be zero or positive and finite, got {} m", self.amplitude)));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn velocity_and_acceleration_are_the_derivatives_of_displacement() {
        let sine = Sine { frequency: 3.0, amplitude: 0.02 };
        let h = 1e-6;
        for t in [0.0, 0.05, 0.111] {
            let k = sine.kinematics(t);
            let (p, m) = (sine.kinematics(t + h), sine.kinematics(t - h));
            assert!(((p.s - m.s) / (2.0 * h) - k.v).abs() < 1e-7);
            assert!(((p.v - m.v) / (2.0 * h) - k.a).abs() < 1e-5);
        }
    }

    #[test]
    fn rejects_a_frequency_that_is_not_positive() {
        assert!(Sine { frequency: 0.0, amplitude: 0.01 }.validate().is_err());
        assert!(Sine { frequency: 1.0, amplitude: f64::NAN }.validate().is_err());
    }
}
