//! The nitrogen charge: the paper's polytropic gas, and [`Charge`], the gas
//! as a unit holds it (polytropic, or with its temperature as a state).

use super::thermal_gas::{GasState, ThermalGas};

/// docs/physics.md eqs. (5) and (6): `P_N = P_o (V_o / V_N)^kappa`, `V_N = V_o - A_f X`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PolytropicGas {
    /// `P_o` (Pa), at the static position.
    pub pressure: f64,
    /// `V_o` (m^3), at the static position.
    pub volume: f64,
    /// `kappa`.
    pub index: f64,
    /// `ln P_o + kappa ln V_o`, so that `P_N = exp(this - kappa ln V_N)`.
    log_scale: f64,
}

impl PolytropicGas {
    pub fn new(pressure: f64, volume: f64, index: f64) -> Self {
        PolytropicGas { pressure, volume, index, log_scale: pressure.ln() + index * volume.ln() }
    }

    /// `V_N` (m^3) once the oil has displaced `displaced = A_f X` (m^3) into the gas side.
    pub fn volume_after(&self, displaced: f64) -> f64 {
        self.volume - displaced
    }

    /// `P_N` (Pa) at the gas volume `v` (m^3).
    pub fn pressure_at(&self, v: f64) -> f64 {
        // One logarithm and one exponential, no division: the same number as
        // powf to 1e-15, at two thirds of its cost, on the path of every stage.
        (self.log_scale - self.index * v.ln()).exp()
    }

    /// `dP_N/dV_N = -kappa P_N / V_N`.
    pub fn pressure_slope(&self, v: f64, p: f64) -> f64 {
        -self.index * p / v
    }

    /// Energy stored (J) compressing from `V_o` to `v`: `-int P dV`.
    pub fn stored_energy(&self, v: f64) -> f64 {
        self.stored_energy_with(v, self.pressure_at(v))
    }

    /// [`Self::stored_energy`] with the pressure `p = P_N(v)` known:
    /// `(P_N V_N - P_o V_o) / (kappa - 1)`, or `P_o V_o ln(V_o / V_N)` at `kappa = 1`.
    pub fn stored_energy_with(&self, v: f64, p: f64) -> f64 {
        let k = self.index;
        if (k - 1.0).abs() < 1e-12 {
            self.pressure * self.volume * (self.volume / v).ln()
        } else {
            (p * v - self.pressure * self.volume) / (k - 1.0)
        }
    }
}

/// The gas charge under the floating piston, of volume `V_o` at the static position.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Charge {
    Polytropic(PolytropicGas),
    /// The energy equation (`components::thermal_gas`); its temperature is one more state.
    Thermal { gas: ThermalGas, pressure: f64, volume: f64, temperature: f64 },
}

impl Charge {
    /// `V_N` (m^3) once the oil has displaced `displaced = A_f X` (m^3) into the gas side.
    pub fn volume_after(&self, displaced: f64) -> f64 {
        match self {
            Charge::Polytropic(g) => g.volume_after(displaced),
            Charge::Thermal { volume, .. } => volume - displaced,
        }
    }

    /// `P_o` (Pa), the pressure at the static position.
    pub fn static_pressure(&self) -> f64 {
        match self {
            Charge::Polytropic(g) => g.pressure,
            Charge::Thermal { pressure, .. } => *pressure,
        }
    }

    /// The states the charge adds to a unit: none, or its temperature.
    pub fn states(&self) -> usize {
        match self {
            Charge::Polytropic(_) => 0,
            Charge::Thermal { .. } => 1,
        }
    }

    pub fn thermal(&self) -> Option<&ThermalGas> {
        match self {
            Charge::Polytropic(_) => None,
            Charge::Thermal { gas, .. } => Some(gas),
        }
    }

    /// The temperature (K) at the static position, for a charge that has one.
    pub fn initial_temperature(&self) -> Option<f64> {
        match self {
            Charge::Polytropic(_) => None,
            Charge::Thermal { temperature, .. } => Some(*temperature),
        }
    }

    /// `(P_N, dP_N/dV_N)` of the unit held still at gas volume `v`: the
    /// polytropic law, or the charge at the wall's temperature (a unit held
    /// still long enough is isothermal).
    pub fn held(&self, v: f64) -> (f64, f64) {
        match self {
            Charge::Polytropic(g) => {
                let p = g.pressure_at(v);
                (p, g.pressure_slope(v, p))
            }
            Charge::Thermal { gas, .. } => {
                let s = gas.state(gas.wall_temperature, v);
                (s.pressure, s.pressure_by_volume)
            }
        }
    }

    /// Energy (J) the charge holds at volume `v` (and temperature `t`) over its static
    /// state (`V_o`, its own temperature): the polytropic gas's `-int P dV`, a thermal
    /// charge's internal energy (its heat to the wall is then a loss, not stored).
    pub fn stored_energy(&self, v: f64, t: Option<f64>) -> f64 {
        match (self, t) {
            (Charge::Polytropic(g), _) => g.stored_energy(v),
            (Charge::Thermal { gas, volume, temperature, .. }, Some(t)) => gas.internal_energy(t, v) - gas.internal_energy(*temperature, *volume),
            (Charge::Thermal { .. }, None) => panic!("a thermal charge needs its temperature"),
        }
    }

    /// [`Self::stored_energy`] with the pressure `p` at `(v, t)` known (the polytropic gas's power spared).
    pub fn stored_energy_at(&self, v: f64, t: Option<f64>, p: f64) -> f64 {
        match self {
            Charge::Polytropic(g) => g.stored_energy_with(v, p),
            Charge::Thermal { .. } => self.stored_energy(v, t),
        }
    }

    /// `P_N` (Pa) at volume `v` and, for a thermal charge, temperature `t`.
    pub fn pressure(&self, v: f64, t: Option<f64>) -> f64 {
        self.pressure_and_heating(v, t).0
    }

    /// `P_N` and the heating number `b` (0 for the polytropic gas) at `(v, t)`.
    pub fn pressure_and_heating(&self, v: f64, t: Option<f64>) -> (f64, f64) {
        match (self, t) {
            (Charge::Thermal { gas, .. }, Some(t)) => gas.pressure_and_heating(t, v),
            (Charge::Polytropic(g), _) => (g.pressure_at(v), 0.0),
            (Charge::Thermal { .. }, None) => panic!("a thermal charge needs its temperature"),
        }
    }

    /// `P_N` (Pa) and the heat flow (W) from the gas to its wall at `(v, t)`
    /// (none for the polytropic gas), as a reported sample needs them.
    pub fn pressure_and_heat_flow(&self, v: f64, t: Option<f64>) -> (f64, f64) {
        match (self, t) {
            (Charge::Thermal { gas, .. }, Some(t)) => gas.pressure_and_heat_flow(t, v),
            _ => (self.pressure(v, t), 0.0),
        }
    }

    /// Pressure and heating partials at `(v, t)`; `known` is the pressure
    /// there if the caller has it (it spares the polytropic gas its power).
    /// For the polytropic gas: the pressure and its volume slope alone.
    pub fn state(&self, v: f64, t: Option<f64>, known: Option<f64>) -> GasState {
        match (self, t) {
            (Charge::Thermal { gas, .. }, Some(t)) => gas.state(t, v),
            (Charge::Polytropic(g), _) => {
                let p = known.unwrap_or_else(|| g.pressure_at(v));
                GasState {
                    pressure: p,
                    pressure_by_volume: g.pressure_slope(v, p),
                    pressure_by_temperature: 0.0,
                    heating: 0.0,
                    heating_by_volume: 0.0,
                    heating_by_temperature: 0.0,
                }
            }
            (Charge::Thermal { .. }, None) => panic!("a thermal charge needs its temperature"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stored_energy_is_the_integral_of_pressure() {
        for index in [1.0, 1.35] {
            let gas = PolytropicGas::new(1e7, 1.351e-3, index);
            let v_end = 1.0e-3;
            let n = 20_000;
            let dv = (gas.volume - v_end) / n as f64;
            // midpoint rule of int_{v_end}^{V_o} P dV
            let work: f64 = (0..n).map(|i| gas.pressure_at(v_end + (i as f64 + 0.5) * dv) * dv).sum();
            assert!((gas.stored_energy(v_end) / work - 1.0).abs() < 1e-8);
        }
    }
}
