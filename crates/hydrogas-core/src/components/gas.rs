//! The nitrogen charge as a polytropic gas.

/// MODEL.md eqs. (5) and (6): `P_N = P_o (V_o / V_N)^kappa`, `V_N = V_o - A_f X`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PolytropicGas {
    /// `P_o` (Pa), at the static position.
    pub pressure: f64,
    /// `V_o` (m^3), at the static position.
    pub volume: f64,
    /// `kappa`.
    pub index: f64,
}

impl PolytropicGas {
    /// `V_N` (m^3) once the oil has displaced `displaced = A_f X` (m^3) into the gas side.
    pub fn volume_after(&self, displaced: f64) -> f64 {
        self.volume - displaced
    }

    /// `P_N` (Pa) at the gas volume `v` (m^3).
    pub fn pressure_at(&self, v: f64) -> f64 {
        // exp(kappa ln(.)) is the same number as powf, at two thirds of its cost here.
        self.pressure * (self.index * (self.volume / v).ln()).exp()
    }

    /// `dP_N/dV_N = -kappa P_N / V_N`.
    pub fn pressure_slope(&self, v: f64, p: f64) -> f64 {
        -self.index * p / v
    }

    /// Energy stored (J) compressing from `V_o` to `v`: `-int P dV`.
    pub fn stored_energy(&self, v: f64) -> f64 {
        let k = self.index;
        if (k - 1.0).abs() < 1e-12 {
            self.pressure * self.volume * (self.volume / v).ln()
        } else {
            (self.pressure_at(v) * v - self.pressure * self.volume) / (k - 1.0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stored_energy_is_the_integral_of_pressure() {
        for index in [1.0, 1.35] {
            let gas = PolytropicGas { pressure: 1e7, volume: 1.351e-3, index };
            let v_end = 1.0e-3;
            let n = 20_000;
            let dv = (gas.volume - v_end) / n as f64;
            // midpoint rule of int_{v_end}^{V_o} P dV
            let work: f64 = (0..n).map(|i| gas.pressure_at(v_end + (i as f64 + 0.5) * dv) * dv).sum();
            assert!((gas.stored_energy(v_end) / work - 1.0).abs() < 1e-8);
        }
    }
}
