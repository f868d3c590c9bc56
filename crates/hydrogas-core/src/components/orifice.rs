//! The piston orifices: turbulent flow from the compression to the rebound chamber.

/// Pressure drop (Pa) below which the square root of the orifice law is
/// rounded off, so its slope stays finite at zero drop. At 100 Pa the flow
/// moves by 2.5e-5 relative; the loop's forces by far less.
pub const REGULARISATION_PRESSURE: f64 = 1.0;

/// Turbulent orifice, docs/physics.md eq. (1):
/// `Q = n C_d A_o sign(dp) sqrt(2 |dp| / rho)`, `dp = P_2 - P_1`,
/// regularised as `Q = K dp / (dp^2 + dp_r^2)^(1/4)`, `K = n C_d A_o sqrt(2/rho)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orifice {
    /// `K = n C_d A_o sqrt(2 / rho)`, in m^3/s per sqrt(Pa).
    pub flow_coefficient: f64,
    /// `dp_r` (Pa).
    pub regularisation: f64,
}

impl Orifice {
    pub fn new(count: f64, discharge_coefficient: f64, area: f64, density: f64) -> Self {
        Orifice {
            flow_coefficient: count * discharge_coefficient * area * (2.0 / density).sqrt(),
            regularisation: REGULARISATION_PRESSURE,
        }
    }

    /// Volume flow `Q` (m^3/s) for the drop `dp = P_2 - P_1` (Pa).
    pub fn flow(&self, dp: f64) -> f64 {
        let r2 = self.regularisation * self.regularisation;
        self.flow_coefficient * dp / (dp * dp + r2).sqrt().sqrt()
    }

    /// `dQ/d(dp) = K (dp^2/2 + dp_r^2) / (dp^2 + dp_r^2)^(5/4)`.
    pub fn flow_slope(&self, dp: f64) -> f64 {
        self.flow_and_slope(dp).1
    }

    /// [`Self::flow`] and [`Self::flow_slope`] from one fourth root and one
    /// division, as the Jacobian needs both.
    pub fn flow_and_slope(&self, dp: f64) -> (f64, f64) {
        let r2 = self.regularisation * self.regularisation;
        let s = dp * dp + r2;
        let k_over_root = self.flow_coefficient / s.sqrt().sqrt();
        (dp * k_over_root, (0.5 * dp * dp + r2) * k_over_root / s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bmr() -> Orifice {
        Orifice::new(1.0, 0.65, 2.37583e-5, 870.0)
    }

    #[test]
    fn matches_the_square_root_law_away_from_zero() {
        let o = bmr();
        for dp in [1e3, 1e5, -3e6] {
            let exact = 0.65 * 2.37583e-5 * f64::signum(dp) * (2.0 * f64::abs(dp) / 870.0).sqrt();
            assert!((o.flow(dp) / exact - 1.0).abs() < 1e-6, "{dp}");
        }
    }

    #[test]
    fn flow_and_slope_together_are_each_alone() {
        let o = bmr();
        for dp in [-1e6, -3.0, 0.0, 0.4, 2e5] {
            let (q, slope) = o.flow_and_slope(dp);
            assert!((q - o.flow(dp)).abs() <= 1e-15 * q.abs());
            let r2 = o.regularisation * o.regularisation;
            let direct = o.flow_coefficient * (0.5 * dp * dp + r2) / ((dp * dp + r2) * (dp * dp + r2).powf(0.25));
            assert!((slope / direct - 1.0).abs() < 1e-14, "{dp}");
        }
    }

    #[test]
    fn slope_matches_finite_differences() {
        let o = bmr();
        for dp in [-1e6, -30.0, -0.5, 0.0, 0.7, 2.0, 50.0, 4e5] {
            let h = 1e-6 * (1.0 + f64::abs(dp));
            let fd = (o.flow(dp + h) - o.flow(dp - h)) / (2.0 * h);
            assert!((o.flow_slope(dp) - fd).abs() <= 1e-6 * fd.abs(), "{dp}: {} vs {fd}", o.flow_slope(dp));
        }
    }
}
