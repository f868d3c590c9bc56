//! Oil chambers of constant bulk modulus: the paper's continuity equations.

/// MODEL.md eqs. (2) and (3): `dP/dt = beta (Q_in - dV/dt) / V` for a chamber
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
}
