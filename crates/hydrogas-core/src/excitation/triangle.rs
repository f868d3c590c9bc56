//! The damper rig's triangle: constant velocity between the turning points,
//! with smoothed turnarounds so that the acceleration stays finite and continuous.

use super::{Excitation, Kinematics};
use crate::error::Error;
use std::f64::consts::PI;

/// A triangle wave of displacement, docs/physics.md section 5: `s` runs from
/// `-A` to `A` and back at the constant speed `v`, except within `delta = r A`
/// of each turning point, where it turns around on a quarter-period of a sine:
/// over the turnaround time `2 tau`, `tau = pi delta / (2 v)`,
///
/// `s = A - delta + delta cos(pi u / 2)`, `ds/dt = -v sin(pi u / 2)`,
/// `d2s/dt2 = -(pi v / (2 tau)) cos(pi u / 2)`, `u = (t - t_top) / tau` in `[-1, 1]`,
///
/// (and its mirror image at `-A`). The velocity is continuous and so is the
/// acceleration (zero where the turnaround meets the constant speed); the
/// largest acceleration is `pi v^2 / (2 delta)`. The period is
/// `4 (A - delta) / v + 4 tau`. With `r = 1` there is no constant-speed part and the
/// motion is exactly the sine `A sin(v t / A)`. Starts at `s = 0` moving up, as the sine does.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Triangle {
    /// `v` (m/s), the constant speed.
    pub peak_velocity: f64,
    /// `A` (m), half the stroke.
    pub amplitude: f64,
    /// `r` in (0, 1]: the fraction of `A` each turnaround takes.
    pub rounding: f64,
}

impl Triangle {
    fn delta(&self) -> f64 {
        self.rounding * self.amplitude
    }

    /// `tau` (s): half of one turnaround's time.
    pub fn turnaround_half_time(&self) -> f64 {
        PI * self.delta() / (2.0 * self.peak_velocity)
    }

    /// Time (s) of one constant-speed run between two turnarounds.
    fn run_time(&self) -> f64 {
        2.0 * (self.amplitude - self.delta()) / self.peak_velocity
    }

    pub fn period(&self) -> f64 {
        2.0 * self.run_time() + 4.0 * self.turnaround_half_time()
    }

    pub fn frequency(&self) -> f64 {
        1.0 / self.period()
    }

    /// The first half period (`s >= 0`): up at `v`, turn, down at `v` to 0.
    fn half(&self, p: f64) -> Kinematics {
        let (v, tau, run) = (self.peak_velocity, self.turnaround_half_time(), self.run_time());
        let top = self.amplitude - self.delta();
        if p < 0.5 * run {
            Kinematics { s: v * p, v, a: 0.0 }
        } else if p < 0.5 * run + 2.0 * tau {
            let u = (p - 0.5 * run - tau) / tau;
            let (sin, cos) = (0.5 * PI * u).sin_cos();
            Kinematics { s: top + self.delta() * cos, v: -v * sin, a: -0.5 * PI * v / tau * cos }
        } else {
            Kinematics { s: top - v * (p - 0.5 * run - 2.0 * tau), v: -v, a: 0.0 }
        }
    }
}

impl Excitation for Triangle {
    fn kinematics(&self, t: f64) -> Kinematics {
        let period = self.period();
        let p = t - period * (t / period).floor();
        if p < 0.5 * period {
            self.half(p)
        } else {
            let k = self.half(p - 0.5 * period);
            Kinematics { s: -k.s, v: -k.v, a: -k.a }
        }
    }

    fn travel(&self) -> (f64, f64) {
        (-self.amplitude, self.amplitude)
    }

    fn rate_scale(&self) -> f64 {
        2.0 * PI / self.period()
    }

    fn describe(&self) -> String {
        format!("triangle of amplitude {} m at {} m/s", self.amplitude, self.peak_velocity)
    }

    fn validate(&self) -> Result<(), Error> {
        if !(self.peak_velocity.is_finite() && self.peak_velocity > 0.0) {
            return Err(Error::excitation(format!("the triangle's velocity must be positive and finite, got {} m/s", self.peak_velocity)));
        }
        if !(self.amplitude.is_finite() && self.amplitude > 0.0) {
            return Err(Error::excitation(format!("the triangle's amplitude must be positive and finite, got {} m", self.amplitude)));
        }
        if !(self.rounding > 0.0 && self.rounding <= 1.0) {
            return Err(Error::excitation(format!("the triangle's rounding must lie in (0, 1], got {}", self.rounding)));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::excitation::Sine;

    fn triangle() -> Triangle {
        Triangle { peak_velocity: 0.2, amplitude: 0.025, rounding: 0.2 }
    }

    #[test]
    fn velocity_and_acceleration_are_the_derivatives_of_displacement() {
        let tr = triangle();
        let h = 1e-7;
        for i in 0..400 {
            let t = i as f64 * tr.period() / 173.0;
            let (k, p, m) = (tr.kinematics(t), tr.kinematics(t + h), tr.kinematics(t - h));
            assert!(((p.s - m.s) / (2.0 * h) - k.v).abs() < 1e-6, "v at {t}");
            assert!(((p.v - m.v) / (2.0 * h) - k.a).abs() < 1e-4 * (1.0 + k.a.abs()), "a at {t}: {} vs {}", (p.v - m.v) / (2.0 * h), k.a);
        }
    }

    #[test]
    fn speed_is_constant_between_the_turnarounds_and_every_seam_is_continuous() {
        let tr = triangle();
        let (run, tau, period) = (tr.run_time(), tr.turnaround_half_time(), tr.period());
        // Period: 4 (A - delta) / v + 2 pi delta / v.
        assert!((period - (4.0 * 0.02 / 0.2 + 2.0 * PI * 0.005 / 0.2)).abs() < 1e-15);
        for t in [0.1 * run, 0.45 * run, 0.5 * run + 2.0 * tau + 0.3 * run] {
            assert_eq!(tr.kinematics(t).v.abs(), 0.2);
            assert_eq!(tr.kinematics(t).a, 0.0);
        }
        let seams = [0.5 * run, 0.5 * run + 2.0 * tau, 1.5 * run + 2.0 * tau, 1.5 * run + 4.0 * tau, period];
        for t in seams {
            let (l, r) = (tr.kinematics(t - 1e-12), tr.kinematics(t + 1e-12));
            assert!((l.s - r.s).abs() < 1e-12 && (l.v - r.v).abs() < 1e-9 && (l.a - r.a).abs() < 1e-6, "{t}: {l:?} {r:?}");
        }
        let peak = tr.kinematics(0.5 * run + tau);
        assert!((peak.s - 0.025).abs() < 1e-15 && peak.v.abs() < 1e-15);
        assert!((peak.a + 0.2 * 0.2 / 0.005).abs() < 1e-9, "largest acceleration v^2 / delta: {}", peak.a);
    }

    #[test]
    fn full_rounding_is_the_sine_of_the_same_peak_velocity() {
        let tr = Triangle { peak_velocity: 0.3, amplitude: 0.02, rounding: 1.0 };
        let sine = Sine { frequency: 0.3 / (2.0 * PI * 0.02), amplitude: 0.02 };
        assert!((tr.period() - sine.period()).abs() < 1e-15);
        for i in 0..200 {
            let t = i as f64 * 0.0037;
            let (a, b) = (tr.kinematics(t), sine.kinematics(t));
            assert!((a.s - b.s).abs() < 1e-14 && (a.v - b.v).abs() < 1e-12 && (a.a - b.a).abs() < 1e-9, "{t}: {a:?} {b:?}");
        }
    }

    #[test]
    fn at_constant_speed_the_paper_damping_reaches_the_steady_orifice_law() {
        // docs/physics.md section 5: at a constant extension speed v, once the flow has
        // settled, Q = A_1 v through the orifice, P_1 - P_2 = (rho / 2) (Q / (n C_d A_o))^2,
        // the floating piston moves at A_r v / A_f, and the force less the static force is
        // (P_1 - P_2) A_1 + C_v v + f_f v (A_r / A_f)^2.
        use crate::params::PaperParameters;
        use crate::simulate::{simulate, RunOptions};
        use crate::unit::PaperUnit;
        // A stiff oil: with the BMR's 1.3 GPa the chambers' compression adds 0.75 % to the flow
        // (V_1 dP/dt / beta, the gas spring's pressure changing with travel), 1.5 % to the drop.
        let p = PaperParameters { bulk_modulus: 1.3e12, ..PaperParameters::bmr() };
        let unit = PaperUnit::new(p);
        let tr = Triangle { peak_velocity: 0.2, amplitude: 0.04, rounding: 0.1 };
        let n = 2000;
        let times: Vec<f64> = (0..=2 * n).map(|i| i as f64 * tr.period() / n as f64).collect();
        let trace = simulate(&unit, &tr, &times, &RunOptions::default()).unwrap();
        let a1 = p.piston_area - p.rod_area;
        let v = 0.2;
        let q = a1 * v;
        let dp = 0.5 * p.oil_density * (q / (p.orifice_count * p.discharge_coefficient * p.orifice_area)).powi(2);
        let expected = dp * a1 + p.piston_friction * v + p.float_friction * v * (p.rod_area / p.float_area).powi(2);
        // Second cycle, the middle of the rising run (s = 0, moving up at v) and of the falling one.
        let rise = n; // t = one period: s = 0, rising
        assert!((trace.velocity[rise] - v).abs() < 1e-12);
        let got = trace.damping_force[rise];
        assert!((got / expected - 1.0).abs() < 5e-3, "rebound at constant speed: {got} N vs {expected} N");
        // Falling at v through s = 0 (half a period on): compression, Q = -A_1 v,
        // the same drop the other way and the frictions opposing the motion.
        let fall = n + n / 2;
        assert!((trace.velocity[fall] + v).abs() < 1e-12);
        assert!((trace.damping_force[fall] / -expected - 1.0).abs() < 5e-3, "{} vs {}", trace.damping_force[fall], -expected);
    }

    #[test]
    fn rejects_what_is_not_a_triangle() {
        assert!(Triangle { peak_velocity: 0.0, ..triangle() }.validate().is_err());
        assert!(Triangle { amplitude: -1.0, ..triangle() }.validate().is_err());
        assert!(Triangle { rounding: 0.0, ..triangle() }.validate().is_err());
        assert!(Triangle { rounding: 1.5, ..triangle() }.validate().is_err());
        assert!(triangle().validate().is_ok());
    }
}
