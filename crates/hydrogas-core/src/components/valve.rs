//! Flow passages between the two chambers: the piston's fixed orifices and
//! any number of directional valves (check valves, blow-off valves), each a
//! turbulent orifice with a laminar transition, passing mass at the upstream
//! density.
//!
//! Mass flow from the compression to the rebound chamber, `dp = P_2 - P_1`:
//! `m_dot = C_d A(dp) sqrt(2 rho_up) dp / (dp^2 + p_cr^2)^(1/4)`: the square-root
//! law above the transition pressure `p_cr` and laminar (linear) below it, the
//! form of Simscape's orifices, with `p_cr = (rho / 2) (Re_cr nu / (C_d D_h))^2`
//! from a critical Reynolds number (Merritt, Hydraulic Control Systems, 1967, ch. 3).
//! `rho_up` blends the two chambers' densities smoothly across `dp = 0`.

/// Smallest transition pressure (Pa): the paper model's regularisation.
pub const MIN_TRANSITION: f64 = 1.0;

/// How a passage opens.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Opening {
    /// Always open, both ways (the piston orifices).
    Fixed,
    /// Opens with the pressure drop in its own direction (`sign` = +1 for
    /// compression, flow 2 -> 1; -1 for rebound): shut below `cracking`, fully
    /// open at `full` (a check valve: a small band; a blow-off valve: its
    /// cracking pressure and a progressive opening), `leak` of the area always open.
    Directional { sign: f64, cracking: f64, full: f64, leak: f64 },
}

/// One passage: what it lets through at a pressure drop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Passage {
    /// `C_d A` of the passage fully open (m^2).
    pub flow_area: f64,
    /// `p_cr` (Pa).
    pub transition: f64,
    pub opening: Opening,
}

/// Quintic smoothstep on [0, 1] and its derivative: C2, so the solver sees no kink.
fn smoothstep(x: f64) -> (f64, f64) {
    if x <= 0.0 {
        (0.0, 0.0)
    } else if x >= 1.0 {
        (1.0, 0.0)
    } else {
        (x * x * x * (x * (6.0 * x - 15.0) + 10.0), 30.0 * x * x * (x - 1.0) * (x - 1.0))
    }
}

/// Mass flow and its partial derivatives.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Flow {
    /// `m_dot` (kg/s), compression to rebound chamber positive.
    pub mass: f64,
    /// `d m_dot / d dp` at fixed densities.
    pub by_dp: f64,
    /// `d m_dot / d rho_1`, `d m_dot / d rho_2`.
    pub by_rho1: f64,
    pub by_rho2: f64,
}

impl Passage {
    /// `p_cr` of a round hole of area `area` (one orifice's: the Reynolds
    /// number and the hydraulic diameter `D_h = sqrt(4 A / pi)` are each hole's,
    /// however many there are) at the critical Reynolds number `re`, for an oil
    /// of density `rho` and kinematic viscosity `nu`. The speed through each of
    /// `n` equal holes is `Q / (n A)`, so the transition pressure does not depend on `n`.
    pub fn transition_pressure(area: f64, discharge: f64, re: f64, rho: f64, nu: f64) -> f64 {
        let diameter = (4.0 * area / std::f64::consts::PI).sqrt();
        (0.5 * rho * (re * nu / (discharge * diameter)).powi(2)).max(MIN_TRANSITION)
    }

    /// Open fraction of the area and its derivative in `dp`.
    fn open_fraction(&self, dp: f64) -> (f64, f64) {
        match self.opening {
            Opening::Fixed => (1.0, 0.0),
            Opening::Directional { sign, cracking, full, leak } => {
                let span = full - cracking;
                let (s, ds) = smoothstep((sign * dp - cracking) / span);
                (leak + (1.0 - leak) * s, (1.0 - leak) * ds * sign / span)
            }
        }
    }

    /// The flow at `dp = P_2 - P_1` between densities `rho1`, `rho2`.
    pub fn flow(&self, dp: f64, rho1: f64, rho2: f64) -> Flow {
        let (open, d_open) = self.open_fraction(dp);
        if open == 0.0 && d_open == 0.0 {
            return Flow::default();
        }
        let pc2 = self.transition * self.transition;
        let s = dp * dp + pc2;
        // r = s^(-1/4): one square root pair and one division serve every power of s below.
        let r = 1.0 / s.sqrt().sqrt();
        let (r2, r4) = (r * r, r * r * r * r);
        let shape = dp * r; // dp / (dp^2 + p_cr^2)^(1/4)
        let d_shape = (0.5 * dp * dp + pc2) * r4 * r;
        // Upstream density: rho_2 for dp >> p_cr, rho_1 for dp << -p_cr.
        let w = 0.5 * (1.0 + dp * r2);
        let dw = 0.5 * pc2 * r4 * r2;
        let rho_up = w * rho2 + (1.0 - w) * rho1;
        let root_rho = (2.0 * rho_up).sqrt();
        let k = self.flow_area * root_rho;
        let mass = k * open * shape;
        // d m_dot / d rho_up = m_dot / (2 rho_up) = m_dot / root_rho^2
        let by_rho_up = mass / (root_rho * root_rho);
        Flow {
            mass,
            by_dp: k * (open * d_shape + d_open * shape) + by_rho_up * dw * (rho2 - rho1),
            by_rho1: by_rho_up * (1.0 - w),
            by_rho2: by_rho_up * w,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(sign: f64) -> Passage {
        Passage { flow_area: 0.7 * 1e-5, transition: 50.0, opening: Opening::Directional { sign, cracking: 2e4, full: 6e4, leak: 0.0 } }
    }

    #[test]
    fn a_check_valve_passes_no_reverse_flow() {
        for dp in [1e5, 1e6, 5e6] {
            let forward = check(1.0).flow(dp, 870.0, 875.0).mass;
            let reverse = check(1.0).flow(-dp, 870.0, 875.0).mass;
            assert!(forward > 0.0 && reverse.abs() <= 1e-6 * forward, "{dp}: {forward} {reverse}");
            assert!(check(-1.0).flow(-dp, 870.0, 875.0).mass < 0.0);
        }
    }

    #[test]
    fn square_root_law_above_the_transition_and_linear_below() {
        let p = Passage { flow_area: 1e-5, transition: 1000.0, opening: Opening::Fixed };
        let turbulent = p.flow(1e6, 870.0, 870.0).mass;
        assert!((turbulent / (1e-5 * (2.0 * 870.0 * 1e6f64).sqrt()) - 1.0).abs() < 1e-6);
        let a = p.flow(1.0, 870.0, 870.0).mass;
        let b = p.flow(2.0, 870.0, 870.0).mass;
        assert!((b / a - 2.0).abs() < 1e-5, "laminar: {}", b / a);
    }

    #[test]
    fn partials_match_finite_differences() {
        let passages = [check(1.0), check(-1.0), Passage { flow_area: 1e-5, transition: 300.0, opening: Opening::Fixed }];
        for p in passages {
            for dp in [-7e4, -3e4, -10.0, 0.0, 25.0, 3e4, 4.5e4, 7e4, 2e6] {
                let (r1, r2) = (869.0, 874.0);
                let f = p.flow(dp, r1, r2);
                let h = 1e-3 + 1e-7 * f64::abs(dp);
                let fd = (p.flow(dp + h, r1, r2).mass - p.flow(dp - h, r1, r2).mass) / (2.0 * h);
                let tol = 1e-6 * fd.abs().max(f.by_dp.abs()) + 1e-15;
                assert!((fd - f.by_dp).abs() <= tol, "{dp}: {fd} vs {}", f.by_dp);
                let fd1 = (p.flow(dp, r1 + 1e-4, r2).mass - p.flow(dp, r1 - 1e-4, r2).mass) / 2e-4;
                let fd2 = (p.flow(dp, r1, r2 + 1e-4).mass - p.flow(dp, r1, r2 - 1e-4).mass) / 2e-4;
                let rounding = 1e-10 * f.mass.abs(); // eps |m_dot| / 1e-4 of the difference step
                assert!((fd1 - f.by_rho1).abs() <= 1e-6 * fd1.abs() + rounding, "{dp}: {fd1} vs {}", f.by_rho1);
                assert!((fd2 - f.by_rho2).abs() <= 1e-6 * fd2.abs() + rounding, "{dp}: {fd2} vs {}", f.by_rho2);
            }
        }
    }
}
