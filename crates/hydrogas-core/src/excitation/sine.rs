//! The MTS rig's sine.

use super::{Excitation, Kinematics};
use crate::error::{human, Error};

/// The frequencies a sine may have (Hz): from a period of under three hours
/// to 1 kHz, far past what a suspension rig drives (a sine outside is a slip of units).
pub const FREQUENCY_RANGE: (f64, f64) = (1e-4, 1e3);
use std::f64::consts::PI;

/// The MTS rig's sine, docs/physics.md section 5: `s(t) = A sin(2 pi f t)`.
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

/// `(sin 2 pi u, cos 2 pi u)` for a phase `u` in turns. Whole turns and
/// quarter turns come off exactly (a float minus its nearest integer, or
/// quarter, is exact), so the result does not lose digits as `u` grows; what
/// is left, `|x| <= pi/4`, goes to the Taylor series of sine and cosine
/// through `x^15` and `x^16`, whose first omitted terms are below 6e-17 there.
/// It is the rig's clock: a solve asks it four times a step and once a
/// sample, and this form costs two thirds of the C library's `sincos`.
pub fn sin_cos_turns(u: f64) -> (f64, f64) {
    // Adding and taking away 1.5 * 2^52 rounds to the nearest integer, exactly,
    // for |v| < 2^51 (a call to `round` costs as much as the rest here).
    const ROUND: f64 = 6_755_399_441_055_744.0;
    let quarters = (4.0 * u + ROUND) - ROUND;
    let x = 2.0 * PI * (u - 0.25 * quarters);
    let quarter = quarters - 4.0 * ((0.25 * quarters + ROUND) - ROUND);
    let z = x * x;
    // The series' coefficients in z = x^2: 1/n! with alternating signs.
    const S: [f64; 7] = [
        -1.0 / 6.0,
        1.0 / 120.0,
        -1.0 / 5040.0,
        1.0 / 362_880.0,
        -1.0 / 39_916_800.0,
        1.0 / 6_227_020_800.0,
        -1.0 / 1_307_674_368_000.0,
    ];
    const C: [f64; 8] = [
        -0.5,
        1.0 / 24.0,
        -1.0 / 720.0,
        1.0 / 40_320.0,
        -1.0 / 3_628_800.0,
        1.0 / 479_001_600.0,
        -1.0 / 87_178_291_200.0,
        1.0 / 20_922_789_888_000.0,
    ];
    // Estrin's scheme: pairs of terms first, so each chain is half as long.
    let z2 = z * z;
    let sp = [S[0] + S[1] * z, S[2] + S[3] * z, S[4] + S[5] * z, S[6]];
    let sin = x + x * z * (sp[0] + z2 * (sp[1] + z2 * (sp[2] + z2 * sp[3])));
    let cp = [C[0] + C[1] * z, C[2] + C[3] * z, C[4] + C[5] * z, C[6] + C[7] * z];
    let cos = 1.0 + z * (cp[0] + z2 * (cp[1] + z2 * (cp[2] + z2 * cp[3])));
    // Turn back the q quarter turns taken off: (sin, cos) of x + q pi/2 is
    // (s, c), (c, -s), (-s, -c), (-c, s) for q = 0..3.
    let q = quarter as i64 & 3;
    let (a, b) = if q & 1 == 0 { (sin, cos) } else { (cos, sin) };
    let sign_a = if q & 2 == 0 { 1.0 } else { -1.0 };
    let sign_b = if (q + 1) & 2 == 0 { 1.0 } else { -1.0 };
    (sign_a * a, sign_b * b)
}

impl Excitation for Sine {
    fn kinematics(&self, t: f64) -> Kinematics {
        let w = self.omega();
        let (sin, cos) = sin_cos_turns(self.frequency * t);
        Kinematics { s: self.amplitude * sin, v: self.amplitude * w * cos, a: -self.amplitude * w * w * sin }
    }

    fn travel(&self) -> (f64, f64) {
        (-self.amplitude, self.amplitude)
    }

    fn rate_scale(&self) -> f64 {
        self.omega()
    }

    fn describe(&self) -> String {
        format!("amplitude {} m at {} Hz", human(self.amplitude), human(self.frequency))
    }

    fn validate(&self) -> Result<(), Error> {
        if !(self.frequency.is_finite() && self.frequency > 0.0) {
            return Err(Error::excitation(format!("frequency must be positive and finite, got {} Hz", human(self.frequency))));
        }
        let (lo, hi) = FREQUENCY_RANGE;
        if !(lo..=hi).contains(&self.frequency) {
            return Err(Error::excitation(format!(
                "frequency must lie in [{}, {}] Hz (the plausibility bounds of a rig's sine), got {} Hz",
                human(lo),
                human(hi),
                human(self.frequency)
            )));
        }
        if !(self.amplitude.is_finite() && self.amplitude >= 0.0) {
            return Err(Error::excitation(format!("amplitude must be zero or positive and finite, got {} m", human(self.amplitude))));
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
    fn the_phase_in_turns_gives_the_c_library_sine_and_cosine() {
        // Against std's sin_cos of the same angle, reduced to one turn first
        // (2 pi u itself loses digits as u grows): 1e-15 over 2e5 phases,
        // negative ones, the quarter turns themselves, and a year at 5 Hz.
        let mut phases: Vec<f64> = (-100_000..100_000).map(|i| i as f64 * 1.37e-4).collect();
        phases.extend((-8..=8).map(|q| q as f64 * 0.25));
        phases.push(5.0 * 3.15e7 + 0.3);
        for u in phases {
            let (s, c) = sin_cos_turns(u);
            let (s0, c0) = (2.0 * PI * (u - u.round())).sin_cos();
            assert!((s - s0).abs() < 1e-15 && (c - c0).abs() < 1e-15, "{u}: ({s}, {c}) vs ({s0}, {c0})");
        }
        assert_eq!(sin_cos_turns(0.25), (1.0, 0.0));
    }

    #[test]
    fn rejects_a_frequency_that_is_not_positive() {
        assert!(Sine { frequency: 0.0, amplitude: 0.01 }.validate().is_err());
        let err = Sine { frequency: 1e9, amplitude: 0.01 }.validate().unwrap_err().to_string();
        assert!(err.contains("[0.0001, 1000] Hz") && err.contains("got 1e9 Hz"), "{err}");
        assert!(Sine { frequency: 1.0, amplitude: f64::NAN }.validate().is_err());
    }
}
