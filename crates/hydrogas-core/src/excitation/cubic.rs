//! A motion known at communication points only, as a co-simulation host gives
//! it: over one step `[t0, t1]` a cubic in Taylor form about the step's start,
//! `s(t) = s0 + v0 tau + a0 tau^2 / 2 + j0 tau^3 / 6` with `tau = t - t0`,
//! with `s0`, `v0` the host's displacement and velocity at `t0`. `a0`, `j0`
//! are the host's input derivatives where it gives them, or else those of
//! the cubic Hermite interpolant through the previous point `(t_p, s_p, v_p)`
//! and this one, carried on over the step (exact for any cubic motion; for a
//! sine of angular rate `omega` its error over a step `h` after a step `h`
//! is about `A (omega h)^4 / 6`: 4e-9 m at 2 Hz / 25 mm and 10 ms).

use super::{Excitation, Kinematics};
use crate::error::Error;

/// The cubic motion over one step (extension positive, SI).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cubic {
    pub t0: f64,
    pub t1: f64,
    pub s0: f64,
    pub v0: f64,
    pub a0: f64,
    pub j0: f64,
}

impl Cubic {
    /// The Hermite cubic through `(tp, sp, vp)` and `(t0, s0, v0)` (`tp < t0`),
    /// as a motion over `[t0, t1]`.
    pub fn hermite(prev: (f64, f64, f64), now: (f64, f64, f64), t1: f64) -> Cubic {
        let ((tp, sp, vp), (t0, s0, v0)) = (prev, now);
        let d = t0 - tp;
        // p(-d) = sp and p'(-d) = vp for p(tau) = s0 + v0 tau + c2 tau^2 + c3 tau^3.
        let a = sp - s0 + v0 * d;
        let b = vp - v0;
        let c3 = (2.0 * a / d + b) / (d * d);
        let c2 = (a + c3 * d * d * d) / (d * d);
        Cubic { t0, t1, s0, v0, a0: 2.0 * c2, j0: 6.0 * c3 }
    }

    fn at(&self, tau: f64) -> Kinematics {
        let a = self.a0 + self.j0 * tau;
        let v = self.v0 + tau * (self.a0 + 0.5 * self.j0 * tau);
        let s = self.s0 + tau * (self.v0 + tau * (0.5 * self.a0 + self.j0 * tau / 6.0));
        Kinematics { s, v, a }
    }
}

impl Excitation for Cubic {
    fn kinematics(&self, t: f64) -> Kinematics {
        self.at(t - self.t0)
    }

    /// The ends of the step and the cubic's turning points inside it.
    fn travel(&self) -> (f64, f64) {
        let h = self.t1 - self.t0;
        let mut taus = vec![0.0, h];
        // v(tau) = v0 + a0 tau + j0 tau^2 / 2 = 0.
        let (qa, qb, qc) = (0.5 * self.j0, self.a0, self.v0);
        if qa != 0.0 {
            let disc = qb * qb - 4.0 * qa * qc;
            if disc >= 0.0 {
                taus.push((-qb + disc.sqrt()) / (2.0 * qa));
                taus.push((-qb - disc.sqrt()) / (2.0 * qa));
            }
        } else if qb != 0.0 {
            taus.push(-qc / qb);
        }
        taus.iter().filter(|t| **t >= 0.0 && **t <= h).map(|t| self.at(*t).s).fold((f64::MAX, f64::MIN), |(lo, hi), s| (lo.min(s), hi.max(s)))
    }

    fn rate_scale(&self) -> f64 {
        let h = (self.t1 - self.t0).max(f64::MIN_POSITIVE);
        let (lo, hi) = self.travel();
        let span = (hi - lo).max(1e-9);
        (self.v0.abs() / span).max(1.0 / h).min(1e6)
    }

    fn describe(&self) -> String {
        format!("the input motion over [{}, {}] s", self.t0, self.t1)
    }

    fn validate(&self) -> Result<(), Error> {
        let all = [self.t0, self.t1, self.s0, self.v0, self.a0, self.j0];
        if all.iter().any(|v| !v.is_finite()) {
            return Err(Error::excitation(format!("{}: displacement, velocity and their derivatives must be finite", self.describe())));
        }
        if !(self.t1 > self.t0) {
            return Err(Error::excitation(format!("{}: the step must be positive", self.describe())));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hermite_cubic_reproduces_any_cubic_motion() {
        let p = |t: f64| 0.01 - 0.2 * t + 3.0 * t * t - 40.0 * t * t * t;
        let dp = |t: f64| -0.2 + 6.0 * t - 120.0 * t * t;
        let m = Cubic::hermite((0.01, p(0.01), dp(0.01)), (0.02, p(0.02), dp(0.02)), 0.03);
        for t in [0.02, 0.025, 0.03] {
            let k = m.kinematics(t);
            assert!((k.s - p(t)).abs() < 1e-14 && (k.v - dp(t)).abs() < 1e-12, "{t}: {k:?}");
            assert!((k.a - (6.0 - 240.0 * t)).abs() < 1e-9);
        }
    }

    #[test]
    fn a_sine_carried_on_over_a_step_is_within_the_stated_bound() {
        let (a, w, h) = (0.025, 4.0 * std::f64::consts::PI, 0.01);
        let s = |t: f64| a * f64::sin(w * t);
        let v = |t: f64| a * w * f64::cos(w * t);
        for k in 1..50 {
            let t0 = k as f64 * h;
            let m = Cubic::hermite((t0 - h, s(t0 - h), v(t0 - h)), (t0, s(t0), v(t0)), t0 + h);
            let err = (m.kinematics(t0 + h).s - s(t0 + h)).abs();
            assert!(err < a * (w * h).powi(4) / 6.0, "{err}");
        }
    }

    #[test]
    fn travel_finds_a_turn_inside_the_step() {
        let m = Cubic { t0: 0.0, t1: 1.0, s0: 0.0, v0: 1.0, a0: -2.0, j0: 0.0 };
        let (lo, hi) = m.travel();
        assert!((hi - 0.25).abs() < 1e-15 && lo == 0.0, "{lo} {hi}");
        assert!(Cubic { v0: f64::NAN, ..m }.validate().is_err());
        assert!(Cubic { t1: 0.0, ..m }.validate().is_err());
    }
}
