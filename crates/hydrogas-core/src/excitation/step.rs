//! A displacement step, as a rig gives one: a smooth rise of finite time.

use super::{Excitation, Kinematics};
use crate::error::Error;

/// A step of displacement `h` from rest at `s = 0`, docs/physics.md section 5:
/// held until `delay`, then rising over `rise_time` on the quintic smoothstep
/// `s = h S(x)`, `S(x) = 10 x^3 - 15 x^4 + 6 x^5`, `x = (t - delay) / rise_time`,
/// whose velocity and acceleration are zero at both ends (so the acceleration
/// is continuous: a stiff solver sees no jump), then held at `h`. The largest speed
/// is `15 h / (8 rise_time)`, the largest acceleration `10 sqrt(3) h / (3 rise_time^2)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    /// `h` (m), extension positive.
    pub height: f64,
    /// Rise time (s).
    pub rise_time: f64,
    /// Time at rest before the rise (s).
    pub delay: f64,
}

impl Excitation for Step {
    fn kinematics(&self, t: f64) -> Kinematics {
        let x = (t - self.delay) / self.rise_time;
        if x <= 0.0 {
            return Kinematics { s: 0.0, v: 0.0, a: 0.0 };
        }
        if x >= 1.0 {
            return Kinematics { s: self.height, v: 0.0, a: 0.0 };
        }
        let (h, tr) = (self.height, self.rise_time);
        let s = x * x * x * (10.0 + x * (-15.0 + 6.0 * x));
        let ds = 30.0 * x * x * (1.0 - x) * (1.0 - x);
        let dds = 60.0 * x * (1.0 - x) * (1.0 - 2.0 * x);
        Kinematics { s: h * s, v: h * ds / tr, a: h * dds / (tr * tr) }
    }

    fn travel(&self) -> (f64, f64) {
        (self.height.min(0.0), self.height.max(0.0))
    }

    fn rate_scale(&self) -> f64 {
        std::f64::consts::PI / self.rise_time
    }

    fn describe(&self) -> String {
        format!("step of {} m over {} s", self.height, self.rise_time)
    }

    fn validate(&self) -> Result<(), Error> {
        if !self.height.is_finite() {
            return Err(Error::excitation(format!("the step's height must be finite, got {} m", self.height)));
        }
        if !(self.rise_time.is_finite() && self.rise_time > 0.0) {
            return Err(Error::excitation(format!("the step's rise time must be positive and finite, got {} s", self.rise_time)));
        }
        if !(self.delay.is_finite() && self.delay >= 0.0) {
            return Err(Error::excitation(format!("the step's delay must be zero or positive, got {} s", self.delay)));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rise_is_smooth_and_its_derivatives_agree() {
        let step = Step { height: -0.02, rise_time: 0.05, delay: 0.01 };
        let h = 1e-7;
        for i in 0..=120 {
            let t = i as f64 * 0.0007;
            let (k, p, m) = (step.kinematics(t), step.kinematics(t + h), step.kinematics(t - h));
            assert!(((p.s - m.s) / (2.0 * h) - k.v).abs() < 1e-7, "v at {t}");
            assert!(((p.v - m.v) / (2.0 * h) - k.a).abs() < 1e-4, "a at {t}");
        }
        // Ends: at rest, then held at h; the peaks as stated.
        assert_eq!(step.kinematics(0.0).s, 0.0);
        assert_eq!(step.kinematics(1.0).s, -0.02);
        let mid = step.kinematics(0.01 + 0.025);
        assert!((mid.s + 0.01).abs() < 1e-15 && (mid.v - 15.0 * -0.02 / (8.0 * 0.05)).abs() < 1e-14);
        let x = (3.0 - 3f64.sqrt()) / 6.0;
        let steepest = step.kinematics(0.01 + x * 0.05).a;
        assert!((steepest - 10.0 * 3f64.sqrt() / 3.0 * -0.02 / 0.0025).abs() < 1e-9, "{steepest}");
        assert_eq!(step.travel(), (-0.02, 0.0));
    }

    #[test]
    fn the_unit_settles_on_its_static_force_at_the_new_position() {
        // After the rise the unit is held: the orifice flow dies away and the force
        // comes to the static force at the new position (the static curve, a second
        // computation). The extended model conserves the oil's mass and gets there
        // exactly; the paper model's pressure-rate continuity does not integrate to
        // the mass balance and settles 2e-4 of the load off (docs/physics.md section 6).
        use crate::params::{ExtendedParameters, PaperParameters};
        use crate::simulate::{simulate, RunOptions};
        use crate::unit::{ExtendedUnit, Model, PaperUnit};
        let paper = PaperUnit::new(PaperParameters::bmr());
        let extended = ExtendedUnit::new(ExtendedParameters::neutral(PaperParameters::bmr()));
        let step = Step { height: 0.02, rise_time: 0.05, delay: 0.01 };
        let times: Vec<f64> = (0..=3000).map(|i| i as f64 * 1e-3).collect();
        for (unit, tol) in [(&extended as &dyn Model, 2e-5), (&paper as &dyn Model, 5e-4)] {
            let trace = simulate(unit, &step, &times, &RunOptions::default()).unwrap();
            let tail = &trace.force[2500..];
            let settled = tail.iter().sum::<f64>() / tail.len() as f64;
            let expected = unit.static_force(0.02);
            assert!((settled / expected - 1.0).abs() < tol, "{settled} vs {expected}");
            assert!((trace.force[0] / unit.static_force(0.0) - 1.0).abs() < 1e-9);
        }
    }

    #[test]
    fn rejects_what_is_not_a_step() {
        assert!(Step { height: f64::NAN, rise_time: 0.1, delay: 0.0 }.validate().is_err());
        assert!(Step { height: 0.01, rise_time: 0.0, delay: 0.0 }.validate().is_err());
        assert!(Step { height: 0.01, rise_time: 0.1, delay: -1.0 }.validate().is_err());
    }
}
