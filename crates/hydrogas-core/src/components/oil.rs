//! The oil as a barotropic fluid: liquid of constant bulk modulus with
//! entrained air, in the form fluid-power tools use (the liquid's exponential
//! density law plus a polytropic free-air volume; e.g. Simscape's isothermal
//! liquid with entrained air, and Gholizadeh, Burton and Schoenau, Int. J.
//! Fluid Power 12(1), 2011, for the air-release models it simplifies).
//!
//! Per unit mass of liquid the mixture occupies
//! `v(P) = exp(-(P - P_s) / beta) / rho_s + c_a ((p_atm - p_v) / (P - p_v))^(1/n)`,
//! `c_a = alpha / ((1 - alpha) rho_L(p_atm))`, `alpha` the air volume fraction at
//! atmospheric pressure. The free air expands without bound as `P` falls to the
//! vapour pressure `p_v`, so no finite density maps below it: the floor of
//! cavitation. With `alpha = 0` it is the liquid alone, `P = P_s + beta ln(rho / rho_s)`.

/// The oil's equation of state and what the chambers need of it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Oil {
    /// `rho_s` (kg/m^3), the liquid's density at `P_s`.
    pub density: f64,
    /// `beta` (Pa), the liquid's bulk modulus.
    pub bulk_modulus: f64,
    /// `P_s` (Pa), the pressure at which the liquid has `rho_s` (the static pressure).
    pub reference_pressure: f64,
    /// `c_a` (m^3 of free air at atmospheric pressure per kg of liquid).
    pub air_volume: f64,
    /// `n`, the air's polytropic index.
    pub air_index: f64,
    /// `p_atm` (Pa).
    pub atmospheric_pressure: f64,
    /// `p_v` (Pa), the floor.
    pub vapour_pressure: f64,
}

impl Oil {
    /// A liquid with the air fraction `alpha` (at `p_atm`) entrained.
    pub fn new(density: f64, bulk_modulus: f64, reference_pressure: f64, alpha: f64, air_index: f64, p_atm: f64, p_v: f64) -> Self {
        let liquid_at_atm = density * (-(reference_pressure - p_atm) / bulk_modulus).exp();
        Oil {
            density,
            bulk_modulus,
            reference_pressure,
            air_volume: alpha / ((1.0 - alpha) * liquid_at_atm),
            air_index,
            atmospheric_pressure: p_atm,
            vapour_pressure: p_v,
        }
    }

    fn has_air(&self) -> bool {
        self.air_volume > 0.0
    }

    /// The free air's volume term `c_a ((p_atm - p_v)/(P - p_v))^(1/n)` and its derivative in `P`.
    fn air(&self, p: f64) -> (f64, f64) {
        let above = p - self.vapour_pressure;
        let v = self.air_volume * ((self.atmospheric_pressure - self.vapour_pressure) / above).powf(1.0 / self.air_index);
        (v, -v / (self.air_index * above))
    }

    /// `v(P)` (m^3/kg) and `dv/dP`.
    pub fn specific_volume(&self, p: f64) -> (f64, f64) {
        let liquid = (-(p - self.reference_pressure) / self.bulk_modulus).exp() / self.density;
        let (mut v, mut dv) = (liquid, -liquid / self.bulk_modulus);
        if self.has_air() {
            let (a, da) = self.air(p);
            v += a;
            dv += da;
        }
        (v, dv)
    }

    /// Effective bulk modulus `-v / (dv/dP)` (Pa) at `P`.
    pub fn effective_bulk_modulus(&self, p: f64) -> f64 {
        let (v, dv) = self.specific_volume(p);
        -v / dv
    }

    /// `P` (Pa) at the specific volume `v`, starting Newton's method from `guess`;
    /// with the derivative `dv/dP` there.
    pub fn pressure(&self, v: f64, guess: f64) -> (f64, f64) {
        if !self.has_air() {
            let p = self.reference_pressure - self.bulk_modulus * (v * self.density).ln();
            return (p, -v / self.bulk_modulus);
        }
        // Newton in u = ln(P - p_v): the air term is exponential in u, and no u is out of range.
        let pv = self.vapour_pressure;
        let mut u = (guess - pv).max(1e-6 * self.atmospheric_pressure).ln();
        let mut polish = false;
        for _ in 0..100 {
            let p = pv + u.exp();
            let (vp, dv) = self.specific_volume(p);
            let step = ((vp - v) / (dv * (p - pv))).clamp(-2.0, 2.0);
            u -= step;
            // Quadratic convergence: one step after 1e-8 lands at rounding, so
            // that P is a smooth function of v to the last digits (the solver
            // and the Jacobian's finite-difference check both see that).
            if polish {
                break;
            }
            polish = step.abs() < 1e-8;
        }
        let p = pv + u.exp();
        (p, self.specific_volume(p).1)
    }

    /// Specific enthalpy `h(P) = int v dP` (J/kg, to a constant): a throttle
    /// from `P_up` to `P_down` dissipates `m_dot (h(P_up) - h(P_down))`.
    pub fn enthalpy(&self, p: f64) -> f64 {
        let liquid = -self.bulk_modulus / self.density * (-(p - self.reference_pressure) / self.bulk_modulus).exp();
        if !self.has_air() {
            return liquid;
        }
        let n = self.air_index;
        let scale = self.air_volume * (self.atmospheric_pressure - self.vapour_pressure).powf(1.0 / n);
        let above = p - self.vapour_pressure;
        let air = if (n - 1.0).abs() < 1e-12 { scale * above.ln() } else { scale * above.powf(1.0 - 1.0 / n) / (1.0 - 1.0 / n) };
        liquid + air
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn aerated() -> Oil {
        Oil::new(870.0, 1.3e9, 1.0e7, 0.01, 1.2, 101_325.0, 2000.0)
    }

    #[test]
    fn pressure_inverts_the_specific_volume_down_to_the_floor() {
        let oil = aerated();
        for p in [2000.5, 2100.0, 5e4, 1e5, 1e6, 1e7, 6e7] {
            let (v, _) = oil.specific_volume(p);
            for guess in [1e7, 3000.0, p * 1.01] {
                let (back, _) = oil.pressure(v, guess);
                assert!(((back - p) / (p - 2000.0)).abs() < 1e-9, "{p} from {guess}: {back}");
            }
        }
        // Any density at all stays above the vapour pressure.
        for v in [1.0 / 870.0 * 1.5, 1.0, 100.0] {
            assert!(oil.pressure(v, 1e7).0 > 2000.0);
        }
    }

    #[test]
    fn the_effective_bulk_modulus_falls_with_pressure_and_tends_to_beta() {
        let oil = aerated();
        let b = |p| oil.effective_bulk_modulus(p);
        assert!(b(1e5) < b(1e6) && b(1e6) < b(1e7) && b(1e7) < 1.3e9);
        assert!(b(6e7) > 0.99 * 1.3e9);
        let liquid = Oil::new(870.0, 1.3e9, 1.0e7, 0.0, 1.2, 101_325.0, 0.0);
        assert!((liquid.effective_bulk_modulus(3e5) - 1.3e9).abs() < 1e-3);
    }

    #[test]
    fn derivative_and_enthalpy_agree_with_finite_differences() {
        for oil in [aerated(), Oil::new(870.0, 1.3e9, 1.0e7, 0.0, 1.0, 101_325.0, 0.0), Oil::new(870.0, 1.3e9, 1e7, 0.02, 1.0, 101_325.0, 0.0)] {
            for p in [5e4, 2e6, 1.2e7] {
                let h = 1e-3 * p;
                let fd = (oil.specific_volume(p + h).0 - oil.specific_volume(p - h).0) / (2.0 * h);
                let dv = oil.specific_volume(p).1;
                assert!((fd / dv - 1.0).abs() < 1e-6, "{p}");
                let dh = (oil.enthalpy(p + h) - oil.enthalpy(p - h)) / (2.0 * h);
                assert!((dh / oil.specific_volume(p).0 - 1.0).abs() < 1e-6, "{p}");
            }
        }
    }
}
