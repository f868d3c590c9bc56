//! Oil chambers of constant bulk modulus: the paper's continuity equations.

/// docs/physics.md eqs. (2) and (3): `dP/dt = beta (Q_in - dV/dt) / V` for a chamber
/// of volume `V` whose walls move at `dV/dt` and that receives the volume flow `Q_in`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OilChamber {
    /// `beta` (Pa).
    pub bulk_modulus: f64,
}

impl OilChamber {
    /// `dP/dt` (Pa/s) for `V` (m^3) and the net inflow `Q_in - dV/dt` (m^3/s).
    pub fn pressure_rate(&self, volume: f64, net_inflow: f64) -> f64 {
        self.bulk_modulus * net_inflow / volume
    }

    /// [`Self::pressure_rate`] of two chambers with one division (`1/V_1 = V_2 / (V_1 V_2)`):
    /// the unit asks for both at every stage.
    pub fn pressure_rates(&self, volumes: [f64; 2], net_inflows: [f64; 2]) -> [f64; 2] {
        let [inv1, inv2] = reciprocals(volumes);
        [self.bulk_modulus * net_inflows[0] * inv1, self.bulk_modulus * net_inflows[1] * inv2]
    }
}

/// `[1/V_1, 1/V_2]` from one division, for the right-hand side and the Jacobian alike.
pub fn reciprocals(volumes: [f64; 2]) -> [f64; 2] {
    let inv = 1.0 / (volumes[0] * volumes[1]);
    [volumes[1] * inv, volumes[0] * inv]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_chambers_at_once_are_each_chamber_alone() {
        let oil = OilChamber { bulk_modulus: 1.3e9 };
        let [a, b] = oil.pressure_rates([5.2e-4, 1.039e-3], [-2.1e-4, 3.3e-4]);
        assert!((a / oil.pressure_rate(5.2e-4, -2.1e-4) - 1.0).abs() < 1e-15);
        assert!((b / oil.pressure_rate(1.039e-3, 3.3e-4) - 1.0).abs() < 1e-15);
    }
}
