//! The gas charge with heat transfer: the energy equation of an ideal gas
//! exchanging heat with a wall at `T_w` through a thermal time constant `tau`
//! (Pourmovahed and Otis, J. Dyn. Sys. Meas. Control 112(1), 1990):
//!
//! `m c_v dT/dt = -P dV/dt + m c_v (T_w - T) / tau`, with `P = m R T / V` and
//! `c_v = R / (gamma - 1)`, so `dT/dt = -(gamma - 1) T (dV/dt) / V + (T_w - T) / tau`.
//!
//! Slow motion (`omega tau << 1`) is isothermal, fast motion adiabatic (the
//! polytropic law with `kappa = gamma`); in between the spring rate depends on
//! the frequency and the loop encloses area (thermal damping).

use crate::solver::OdeSystem;

/// The gas and its heat exchange.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThermalGas {
    /// `gamma = c_p / c_v`.
    pub gamma: f64,
    /// `tau` (s); infinite for no heat transfer.
    pub time_constant: f64,
    /// `T_w` (K), also the charge temperature at the static state.
    pub wall_temperature: f64,
    /// `m R` (J/K) = `P_o V_o / T_w`.
    pub mass_r: f64,
}

impl ThermalGas {
    pub fn pressure(&self, temperature: f64, volume: f64) -> f64 {
        self.mass_r * temperature / volume
    }

    /// `dT/dt` for the volume `v` changing at `dv`.
    pub fn temperature_rate(&self, t: f64, v: f64, dv: f64) -> f64 {
        let exchange = if self.time_constant.is_finite() { (self.wall_temperature - t) / self.time_constant } else { 0.0 };
        -(self.gamma - 1.0) * t * dv / v + exchange
    }
}

/// The gas alone under an imposed volume history `V(t)`: a one-state system (`T`).
pub struct GasUnderVolume<F: Fn(f64) -> (f64, f64, f64)> {
    pub gas: ThermalGas,
    /// `V(t)`, `dV/dt`, `d2V/dt2`.
    pub volume: F,
}

impl<F: Fn(f64) -> (f64, f64, f64)> OdeSystem<1> for GasUnderVolume<F> {
    fn rhs(&self, t: f64, y: &[f64; 1], dy: &mut [f64; 1]) {
        let (v, dv, _) = (self.volume)(t);
        dy[0] = self.gas.temperature_rate(y[0], v, dv);
    }

    fn jacobian(&self, t: f64, _y: &[f64; 1], j: &mut [[f64; 1]; 1]) {
        let (v, dv, _) = (self.volume)(t);
        let exchange = if self.gas.time_constant.is_finite() { 1.0 / self.gas.time_constant } else { 0.0 };
        j[0][0] = -(self.gas.gamma - 1.0) * dv / v - exchange;
    }

    fn time_derivative(&self, t: f64, y: &[f64; 1], _f: &[f64; 1], d: &mut [f64; 1]) {
        let (v, dv, d2v) = (self.volume)(t);
        d[0] = -(self.gas.gamma - 1.0) * y[0] * (d2v * v - dv * dv) / (v * v);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::{samples, solve, SolverOptions};

    fn run(tau: f64, omega: f64, cycles: f64) -> Vec<(f64, f64)> {
        let gas = ThermalGas { gamma: 1.4, time_constant: tau, wall_temperature: 300.0, mass_r: 1e7 * 1.351e-3 / 300.0 };
        let (v0, eps) = (1.351e-3, 0.1);
        let sys = GasUnderVolume {
            gas,
            volume: move |t: f64| {
                let (s, c) = (omega * t).sin_cos();
                (v0 * (1.0 - eps * s), -v0 * eps * omega * c, v0 * eps * omega * omega * s)
            },
        };
        let end = cycles * 2.0 * std::f64::consts::PI / omega;
        let times: Vec<f64> = (0..=400).map(|i| end * i as f64 / 400.0).collect();
        let mut out = vec![];
        let opts = SolverOptions { rtol: 1e-11, ..Default::default() };
        solve(&sys, 0.0, [300.0], &[1e-9], &times, &opts, samples(|_, t, y: &[f64; 1]| {
            let (s, _) = (omega * t).sin_cos();
            out.push((v0 * (1.0 - eps * s), gas.pressure(y[0], v0 * (1.0 - eps * s))));
        }))
        .unwrap();
        out
    }

    #[test]
    fn without_heat_transfer_it_is_adiabatic_and_a_closed_cycle_returns_to_its_start() {
        let out = run(f64::INFINITY, 10.0, 3.0);
        let (v0, p0) = out[0];
        for (v, p) in &out {
            let adiabatic = p0 * (v0 / v).powf(1.4);
            assert!((p / adiabatic - 1.0).abs() < 1e-9, "{p} vs {adiabatic}");
        }
        let (v_end, p_end) = *out.last().unwrap();
        assert!((v_end / v0 - 1.0).abs() < 1e-12 && (p_end / p0 - 1.0).abs() < 1e-9);
    }

    #[test]
    fn a_short_time_constant_is_isothermal() {
        let out = run(1e-6, 1.0, 2.0);
        let (v0, p0) = out[0];
        for (v, p) in &out[10..] {
            assert!((p * v / (p0 * v0) - 1.0).abs() < 1e-4, "{p}");
        }
    }
}
