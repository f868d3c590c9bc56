//! The paper's hydro-gas unit (model "paper", docs/physics.md section 3): the
//! components of `crate::components` assembled into a 4-state system
//! `y = [P_1, P_2, X, dX/dt]` driven by the imposed main-piston travel `Z(t)`,
//! with the gas temperature `T_N` as a fifth state when the charge is thermal.

use crate::components::chamber::{self, OilChamber};
use crate::components::floating_piston::FloatingPiston;
use crate::components::gas::{Charge, PolytropicGas};
use crate::components::orifice::Orifice;
use crate::error::Error;
use crate::excitation::{Excitation, Kinematics};
use std::cell::Cell;
use crate::params::PaperParameters;
use crate::solver::{self, OdeSystem, SolverFailure, SolverOptions, SolverStats};
use super::statics::{self, Held};
use super::{float_tolerances, Model, Observe, Observing, Outputs, SizedModel};

pub const P1: usize = 0;
pub const P2: usize = 1;
pub const X: usize = 2;
pub const XDOT: usize = 3;
/// The gas temperature, for a thermal charge.
pub const TG: usize = 4;

/// The assembled unit, immutable once built from checked parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperUnit {
    pub params: PaperParameters,
    pub orifice: Orifice,
    pub oil: OilChamber,
    pub float: FloatingPiston,
    pub gas: Charge,
    /// `A_1 = A_p - A_r`, the rebound chamber's annulus.
    pub a1: f64,
    /// `A_2 = A_p`, the compression chamber's full bore.
    pub a2: f64,
}

/// The motion of the main piston in the equations' sign, `Z = -s`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Travel {
    pub(crate) z: f64,
    pub(crate) zd: f64,
}

impl PaperUnit {
    /// The unit with the paper's polytropic gas.
    pub fn new(p: PaperParameters) -> Self {
        let gas = Charge::Polytropic(PolytropicGas::new(p.gas_pressure, p.gas_volume, p.polytropic_index));
        Self::with_charge(p, gas)
    }

    /// The unit with the charge `gas` (of `p`'s pressure and volume).
    pub fn with_charge(p: PaperParameters, gas: Charge) -> Self {
        PaperUnit {
            params: p,
            orifice: Orifice::new(p.orifice_count, p.discharge_coefficient, p.orifice_area, p.oil_density),
            oil: OilChamber { bulk_modulus: p.bulk_modulus },
            float: FloatingPiston::new(p.float_area, p.float_mass, p.float_friction),
            gas,
            a1: p.piston_area - p.rod_area,
            a2: p.piston_area,
        }
    }

    /// Oil pressure of the static position: `P_o + m_f g / A_f` in both chambers.
    pub fn static_pressure(&self) -> f64 {
        self.float.balancing_pressure(self.gas.static_pressure(), self.params.gravity)
    }

    /// Mid-stroke, at rest and in equilibrium (docs/physics.md section 3), the charge at its own temperature.
    pub fn initial_state<const N: usize>(&self) -> [f64; N] {
        let p = self.static_pressure();
        let mut y = [0.0; N];
        y[P1] = p;
        y[P2] = p;
        if let Some(t) = self.gas.initial_temperature() {
            y[TG] = t;
        }
        y
    }

    /// Rebound chamber `V_1 + A_1 Z`, compression chamber `V_2 - A_2 Z + A_f X`, gas `V_o - A_f X`.
    pub fn volumes(&self, z: f64, x: f64) -> [f64; 3] {
        let p = &self.params;
        [
            p.rebound_volume + self.a1 * z,
            p.compression_volume - self.a2 * z + self.float.area * x,
            self.gas.volume_after(self.float.area * x),
        ]
    }

    /// Orifice volume flow `Q` from the compression to the rebound chamber.
    pub fn flow(&self, y: &[f64]) -> f64 {
        self.orifice.flow(y[P2] - y[P1])
    }

    /// Reported force (N, tension positive): `-F_c` with
    /// `F_c = P_2 A_2 - P_1 A_1 + C_v dZ/dt + m_p d2Z/dt2` (docs/physics.md section 3).
    pub fn force(&self, y: &[f64], zd: f64, zdd: f64) -> f64 {
        let p = &self.params;
        -(y[P2] * self.a2 - y[P1] * self.a1 + p.piston_friction * zd + p.piston_mass * zdd)
    }

    /// Always inlined: the rig's system and the driven unit both call it, and a call a stage cost the rig 10 % of its stepping.
    #[inline(always)]
    pub(crate) fn rhs_at<const N: usize>(&self, tr: Travel, y: &[f64; N], dy: &mut [f64; N]) {
        let [v1, v2, vn] = self.volumes(tr.z, y[X]);
        let af = self.float.area;
        [dy[P1], dy[P2]] = self.pressure_rates(tr, y, [v1, v2]);
        dy[X] = y[XDOT];
        let temperature = y.get(TG).copied();
        let (pn, heating) = self.gas.pressure_and_heating(vn, temperature);
        dy[XDOT] = self.float.acceleration(y[P2], pn, y[XDOT], self.params.gravity);
        if let (Some(gas), Some(t)) = (self.gas.thermal(), temperature) {
            dy[TG] = gas.temperature_rate_with(heating, t, vn, -af * y[XDOT]);
        }
    }

    /// The chambers' pressure rates `dP_1/dt`, `dP_2/dt` (continuity, eqs. 2-3) at their
    /// volumes `[V_1, V_2]`: the orifice's flow and the pistons' displacement rates.
    #[inline(always)]
    pub(crate) fn pressure_rates(&self, tr: Travel, y: &[f64], volumes: [f64; 2]) -> [f64; 2] {
        let q = self.flow(y);
        self.oil.pressure_rates(volumes, [q - self.a1 * tr.zd, self.a2 * tr.zd - q - self.float.area * y[XDOT]])
    }

    /// Always inlined: the rig's system and the driven unit both call it, and a call a stage cost the rig 10 % of its stepping.
    #[inline(always)]
    pub(crate) fn jacobian_at<const N: usize>(&self, tr: Travel, y: &[f64; N], j: &mut [[f64; N]; N]) {
        let [v1, v2, vn] = self.volumes(tr.z, y[X]);
        let beta = self.oil.bulk_modulus;
        let af = self.float.area;
        let (q, slope) = self.orifice.flow_and_slope(y[P2] - y[P1]);
        let [inv_v1, inv_v2] = chamber::reciprocals([v1, v2]);
        let dp2 = beta * (self.a2 * tr.zd - q - af * y[XDOT]) * inv_v2;
        let temperature = y.get(TG).copied();
        let gs = self.gas.state(vn, temperature, None);
        // dP_N/dX = -A_f dP_N/dV_N
        let dpn_dx = -af * gs.pressure_by_volume;
        let inv_mf = self.float.inverse_mass();
        *j = [[0.0; N]; N];
        j[P1][P1] = -beta * slope * inv_v1;
        j[P1][P2] = beta * slope * inv_v1;
        j[P2][P1] = beta * slope * inv_v2;
        j[P2][P2] = -beta * slope * inv_v2;
        j[P2][X] = -dp2 * af * inv_v2;
        j[P2][XDOT] = -beta * af * inv_v2;
        j[X][XDOT] = 1.0;
        j[XDOT][P2] = af * inv_mf;
        j[XDOT][X] = -af * dpn_dx * inv_mf;
        j[XDOT][XDOT] = -self.float.friction * inv_mf;
        if let (Some(gas), Some(t)) = (self.gas.thermal(), temperature) {
            let (by_t, by_v, by_dv) = gas.temperature_rate_partials(&gs, t, vn, -af * y[XDOT]);
            j[XDOT][TG] = -af * gs.pressure_by_temperature * inv_mf;
            j[TG][X] = -af * by_v;
            j[TG][XDOT] = -af * by_dv;
            j[TG][TG] = by_t;
        }
    }

    /// `df/dZ` and `df/d(dZ/dt)` of the two pressures, given `dy = f(y)`: the
    /// imposed motion enters only the chambers.
    pub(crate) fn travel_partials(&self, tr: Travel, y: &[f64], dy: &[f64]) -> ([f64; 2], [f64; 2]) {
        let [v1, v2, _] = self.volumes(tr.z, y[X]);
        let beta = self.oil.bulk_modulus;
        let by_z = [-dy[P1] * self.a1 / v1, dy[P2] * self.a2 / v2];
        let by_zd = [-beta * self.a1 / v1, beta * self.a2 / v2];
        (by_z, by_zd)
    }

    /// The first quantity of `y` (at main-piston travel `z`) that leaves the
    /// model's validity, with its value: an absolute pressure below zero
    /// (docs/physics.md section 6: real oil cavitates first) or a volume at zero.
    pub fn invalid_quantity(&self, z: f64, y: &[f64]) -> Option<(&'static str, f64)> {
        let [v1, v2, vn] = self.volumes(z, y[X]);
        // Asked at every sample and step: the common answer without naming anything.
        if y[P1] > 0.0 && y[P2] > 0.0 && v1 > 0.0 && v2 > 0.0 && vn > 0.0 {
            return None;
        }
        let checks = [("p1", y[P1]), ("p2", y[P2]), ("rebound_volume", v1), ("compression_volume", v2), ("gas_volume", vn)];
        checks.into_iter().find(|(_, v)| !(*v > 0.0))
    }

    /// True when [`Self::invalid_quantity`] and the driven unit's `emptied` both have nothing
    /// to say at travel `z`: both pressures above zero and each volume above a millionth of its
    /// size at mid-stroke (`solver::vanishing_volume`'s test, which implies theirs above zero).
    pub fn sound_at(&self, z: f64, y: &[f64]) -> bool {
        let p = &self.params;
        let [v1, v2, vn] = self.volumes(z, y[X]);
        y[P1] > 0.0 && y[P2] > 0.0 && v1 > 1e-6 * p.rebound_volume && v2 > 1e-6 * p.compression_volume && vn > 1e-6 * p.gas_volume
    }

    /// What a vehicle's sample reports of the unit at travel `z`, `dZ/dt = zd`: the numbers of
    /// [`Model::outputs`], [`Self::stored_energy`] and [`Self::mass_error_power`] to the bit,
    /// the gas pressure and the chambers' oil energies `w(P_i)` worked out once for all three.
    pub fn sample_at(&self, y: &[f64], z: f64, zd: f64) -> super::driven::UnitSample {
        let p = &self.params;
        let [v1, v2, vn] = self.volumes(z, y[X]);
        let temperature = y.get(TG).copied();
        let (p_gas, heat) = self.gas.pressure_and_heat_flow(vn, temperature);
        let q = self.flow(y);
        let p0 = self.static_pressure();
        let (w1, w2) = (self.oil.energy_density(y[P1], p0), self.oil.energy_density(y[P2], p0));
        super::driven::UnitSample {
            p1: y[P1],
            p2: y[P2],
            p_gas,
            power_loss: q * (y[P2] - y[P1]) + p.piston_friction * zd * zd + p.float_friction * y[XDOT] * y[XDOT] + heat,
            stored_energy: v1 * w1 + v2 * w2 + self.gas.stored_energy_at(vn, temperature, p_gas) + self.float.energy(y[X], y[XDOT], p.gravity),
            mass_error_power: q * (w2 - w1),
        }
    }

    /// Which volume, if any, has emptied at travel `z`.
    pub fn domain_error_at(&self, z: f64, y: &[f64]) -> Option<String> {
        let names = ["rebound chamber", "compression chamber", "gas"];
        let volumes = self.volumes(z, y[X]);
        volumes.iter().zip(names).find(|(v, _)| !(**v > 0.0)).map(|(v, name)| format!("{name} volume reached {v:.3e} m^3"))
    }

    /// The stroke this unit allows, as `(s_min, s_max)` (m, extension positive).
    pub fn stroke(&self) -> (f64, f64) {
        super::stroke(&self.params)
    }

    /// Checks that `excitation` stays inside [`Self::stroke`].
    pub fn check_travel(&self, excitation: &dyn Excitation) -> Result<(), Error> {
        super::check_travel(&self.params, excitation)
    }

    /// Force (N) of the unit held still at displacement `s` (m, extension
    /// positive): the gas spring with the oil compressed by the same pressure;
    /// NaN where there is no equilibrium ([`Self::held`] says why).
    pub fn static_force(&self, s: f64) -> f64 {
        self.held(s).map_or(f64::NAN, |h| -h.pressure * self.params.rod_area)
    }

    /// Energy (J) the unit holds at travel `z` and state `y`: the oil's elastic energy in
    /// each chamber (`V_i w(P_i)`, `components::chamber`, from the static pressure), the
    /// charge's (`Charge::stored_energy`) and the floating piston's kinetic and potential energy.
    ///
    /// With the continuity equations (2) and (3) and eq. (4), the power `F_c dZ/dt` put into
    /// the unit (without the piston's own inertia) is exactly: the losses (`Outputs::power_loss`:
    /// orifice `Q (P_2 - P_1)`, frictions, a thermal charge's heat to its wall), plus the rate of
    /// this energy, plus [`Self::mass_error_power`] (docs/vehicle.md section 6.7).
    pub fn stored_energy(&self, z: f64, y: &[f64]) -> f64 {
        let [v1, v2, vn] = self.volumes(z, y[X]);
        let p0 = self.static_pressure();
        v1 * self.oil.energy_density(y[P1], p0)
            + v2 * self.oil.energy_density(y[P2], p0)
            + self.gas.stored_energy(vn, y.get(TG).copied())
            + self.float.energy(y[X], y[XDOT], self.params.gravity)
    }

    /// The power (W) the paper model's oil-mass error takes out of its energy balance:
    /// `Q (w(P_2) - w(P_1))`. Eqs. (2)-(3) move the volume `Q` out of one chamber and into
    /// the other at another density (physics.md section 6), so oil mass, and the elastic
    /// energy it carries, `w` per unit volume, appears in one chamber as it leaves the
    /// other. It is about `Q (P_2 - P_1) P / beta`, 0.8 % of the orifice's loss at 10 MPa.
    pub fn mass_error_power(&self, y: &[f64]) -> f64 {
        let p0 = self.static_pressure();
        self.flow(y) * (self.oil.energy_density(y[P2], p0) - self.oil.energy_density(y[P1], p0))
    }

    /// The unit held still at displacement `s` (`unit::statics`): held still,
    /// `P_1 = P_2 = P` and the two continuity equations add to
    /// `V_oil dP / beta = -dV_oil`, so the oil fills `V_oil,0 exp(-(P - P_0) / beta)`.
    pub fn held(&self, s: f64) -> Result<Held, Error> {
        let p0 = self.static_pressure();
        let v_oil0 = self.params.rebound_volume + self.params.compression_volume;
        let beta = self.oil.bulk_modulus;
        let oil = |pressure: f64| {
            let v = v_oil0 * (-(pressure - p0) / beta).exp();
            (v, -v / beta)
        };
        statics::held(&self.params, &self.float, &self.gas, oil, s)
    }

    /// At rest and in equilibrium at travel `z` (at mid-stroke, docs/physics.md
    /// section 3's start); off mid-stroke a thermal charge at the wall's temperature.
    pub fn initial_state_at<const N: usize>(&self, z: f64) -> [f64; N] {
        let mut y = self.initial_state();
        if z != 0.0 {
            let h = self.held(-z).unwrap_or(Held { pressure: f64::NAN, x: f64::NAN, pressure_by_s: f64::NAN });
            (y[P1], y[P2], y[X]) = (h.pressure, h.pressure, h.x);
            if let Some(gas) = self.gas.thermal() {
                y[TG] = gas.wall_temperature;
            }
        }
        y
    }
}

/// A [`PaperUnit`] driven by an excitation: the ODE system the solver sees.
pub struct PaperSystem<'a, E: Excitation + ?Sized> {
    unit: &'a PaperUnit,
    excitation: &'a E,
    /// The last instant's motion: a step asks for the same instant up to four
    /// times (last stages, next step's rhs, Jacobian and f_t), and each ask
    /// costs a sine and a cosine.
    last: Cell<(f64, Kinematics)>,
}

impl<'a, E: Excitation + ?Sized> PaperSystem<'a, E> {
    pub fn new(unit: &'a PaperUnit, excitation: &'a E) -> Self {
        PaperSystem { unit, excitation, last: Cell::new((f64::NAN, excitation.kinematics(0.0))) }
    }

    fn travel(&self, t: f64) -> (Travel, f64) {
        let (t_last, k_last) = self.last.get();
        let k = if t == t_last {
            k_last
        } else {
            let k = self.excitation.kinematics(t);
            self.last.set((t, k));
            k
        };
        (Travel { z: -k.s, zd: -k.v }, -k.a)
    }
}

/// `N` is 4, or 5 with a thermal charge.
impl<E: Excitation + ?Sized, const N: usize> OdeSystem<N> for PaperSystem<'_, E> {
    fn rhs(&self, t: f64, y: &[f64; N], dy: &mut [f64; N]) {
        self.unit.rhs_at(self.travel(t).0, y, dy);
    }

    fn jacobian(&self, t: f64, y: &[f64; N], jac: &mut [[f64; N]; N]) {
        self.unit.jacobian_at(self.travel(t).0, y, jac);
    }

    fn time_derivative(&self, t: f64, y: &[f64; N], f: &[f64; N], dfdt: &mut [f64; N]) {
        let (tr, zdd) = self.travel(t);
        let (by_z, by_zd) = self.unit.travel_partials(tr, y, f);
        *dfdt = [0.0; N];
        for i in 0..2 {
            dfdt[i] = by_z[i] * tr.zd + by_zd[i] * zdd;
        }
    }

    fn collapse_reason(&self, t: f64, y: &[f64; N]) -> Option<String> {
        let p = &self.unit.params;
        let volumes = self.unit.volumes(self.travel(t).0.z, y[X]);
        solver::vanishing_volume(&volumes, &["rebound chamber", "compression chamber", "gas"], &[p.rebound_volume, p.compression_volume, p.gas_volume])
    }

    fn domain_error(&self, t: f64, y: &[f64; N]) -> Option<String> {
        self.unit.domain_error_at(self.travel(t).0.z, y)
    }
}

impl Model for PaperUnit {
    fn absolute_tolerances(&self, _excitation: &dyn Excitation, atol: f64, _rtol: f64) -> Vec<f64> {
        let p = self.gas.static_pressure();
        let (dx, dv) = float_tolerances(&self.params, self.params.bulk_modulus, atol * p);
        let mut tol = vec![atol * p, atol * p, dx, dv];
        tol.extend(self.gas.initial_temperature().map(|t| atol * t));
        tol
    }

    fn check_travel(&self, excitation: &dyn Excitation) -> Result<(), Error> {
        PaperUnit::check_travel(self, excitation)
    }

    fn stroke(&self) -> (f64, f64) {
        PaperUnit::stroke(self)
    }

    fn static_force(&self, s: f64) -> f64 {
        PaperUnit::static_force(self, s)
    }

    fn static_pressure(&self) -> f64 {
        PaperUnit::static_pressure(self)
    }

    fn outputs(&self, y: &[f64], k: Kinematics) -> Outputs {
        let (zd, zdd) = (-k.v, -k.a);
        let q = self.flow(y);
        let p = &self.params;
        let vn = self.gas.volume_after(self.float.area * y[X]);
        let temperature = y.get(TG).copied();
        let (p_gas, heat) = self.gas.pressure_and_heat_flow(vn, temperature);
        Outputs {
            force: self.force(y, zd, zdd),
            p1: y[P1],
            p2: y[P2],
            p_gas,
            x_float: y[X],
            v_float: y[XDOT],
            gas_temperature: temperature,
            flow: q,
            power_loss: q * (y[P2] - y[P1]) + p.piston_friction * zd * zd + p.float_friction * y[XDOT] * y[XDOT] + heat,
            invalid: PaperUnit::invalid_quantity(self, -k.s, y),
        }
    }

    fn invalid_quantity(&self, z: f64, y: &[f64]) -> Option<(&'static str, f64)> {
        PaperUnit::invalid_quantity(self, z, y)
    }

    /// The paper's continuity equations (docs/physics.md section 3, eqs. 1-2)
    /// keep `V_i dP_i / beta = (Q_in - dV_i/dt) dt` in each chamber: with the
    /// density `rho(P) = rho_o exp((P - P_o) / beta)` that is `d m_i / dt =
    /// rho(P_i) Q_in`, so the orifice flow `Q` leaves the compression chamber at
    /// `rho(P_2)` and arrives at `rho(P_1)`, and the oil's mass changes by
    /// `(rho(P_1) - rho(P_2)) Q` (section 6). An extra oil volume `dV` (at the
    /// static pressure) held still raises the common pressure by `dV / C`, `C =
    /// -dV_N/dP_N + V_oil / beta` the charge's and the oil's compliance, and moves
    /// the static force `-P A_r` by `A_r dV / C`.
    fn oil_drift(&self) -> Option<f64> {
        let p = &self.params;
        let (_, slope) = self.gas.held(self.gas.volume_after(0.0));
        let compliance = -1.0 / slope + (p.rebound_volume + p.compression_volume) / p.bulk_modulus;
        Some(p.rod_area / compliance)
    }

    /// `sum V_i exp((P_i - P_o) / beta)`, the oil's mass over its density at the static pressure `P_o`.
    fn oil_volume(&self, z: f64, y: &[f64]) -> Option<f64> {
        let [v1, v2, _] = self.volumes(z, y[X]);
        let (p0, beta) = (self.static_pressure(), self.params.bulk_modulus);
        Some(v1 + v2 + v1 * ((y[P1] - p0) / beta).exp_m1() + v2 * ((y[P2] - p0) / beta).exp_m1())
    }

    sized_model_methods!();
}

impl SizedModel for PaperUnit {
    fn charge_states(&self) -> usize {
        self.gas.states()
    }

    fn rest_at<const N: usize>(&self, z: f64) -> [f64; N] {
        self.initial_state_at(z)
    }

    fn integrate<const N: usize>(
        &self,
        excitation: &dyn Excitation,
        t0: f64,
        y0: [f64; N],
        atol: &[f64; N],
        times: &[f64],
        opts: &SolverOptions,
        observer: Observing,
    ) -> Result<SolverStats, SolverFailure> {
        solver::solve::<N, _>(&PaperSystem::new(self, excitation), t0, y0, atol, times, opts, observer)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::excitation::Sine;

    fn bmr() -> PaperUnit {
        PaperUnit::new(PaperParameters::bmr())
    }

    fn states() -> Vec<[f64; 4]> {
        let p0 = bmr().static_pressure();
        vec![[p0, p0, 0.0, 0.0], [p0 - 2e5, p0 + 3e5, 0.01, 0.3], [8e6, 8e6 + 0.4, -0.02, -0.5], [-2e6, 1.5e7, 0.03, 1.0]]
    }

    #[test]
    fn analytic_jacobian_matches_finite_differences() {
        let unit = bmr();
        let sys = PaperSystem::new(&unit, &Sine { frequency: 2.0, amplitude: 0.025 });
        let step = [1e-4, 1e-4, 1e-9, 1e-7];
        for y in states() {
            for t in [0.0, 0.13, 0.31] {
                let mut j = [[0.0; 4]; 4];
                sys.jacobian(t, &y, &mut j);
                for c in 0..4 {
                    let h = if c < 2 { step[c] + 1e-7 * (y[P2] - y[P1]).abs() } else { step[c] };
                    let (mut yp, mut ym) = (y, y);
                    yp[c] += h;
                    ym[c] -= h;
                    let (mut fp, mut fm) = ([0.0; 4], [0.0; 4]);
                    sys.rhs(t, &yp, &mut fp);
                    sys.rhs(t, &ym, &mut fm);
                    for r in 0..4 {
                        let fd = (fp[r] - fm[r]) / (2.0 * h);
                        let rounding = 8.0 * f64::EPSILON * fp[r].abs().max(fm[r].abs()) / h;
                        let tol = 1e-5 * fd.abs().max(j[r][c].abs()) + rounding;
                        assert!((fd - j[r][c]).abs() <= tol, "J[{r}][{c}] at {y:?}: {} vs {fd}", j[r][c]);
                    }
                }
            }
        }
    }

    #[test]
    fn time_derivative_matches_finite_differences() {
        let unit = bmr();
        let sys = PaperSystem::new(&unit, &Sine { frequency: 3.0, amplitude: 0.04 });
        for y in states() {
            for t in [0.01, 0.2] {
                let (mut d, mut f) = ([0.0; 4], [0.0; 4]);
                sys.rhs(t, &y, &mut f);
                sys.time_derivative(t, &y, &f, &mut d);
                let h = 1e-7;
                let (mut fp, mut fm) = ([0.0; 4], [0.0; 4]);
                sys.rhs(t + h, &y, &mut fp);
                sys.rhs(t - h, &y, &mut fm);
                for r in 0..4 {
                    let fd = (fp[r] - fm[r]) / (2.0 * h);
                    assert!((fd - d[r]).abs() <= 1e-5 * fd.abs() + 1e-6, "{r}: {} vs {fd}", d[r]);
                }
            }
        }
    }

    #[test]
    fn the_initial_state_is_an_equilibrium_with_the_static_load() {
        let unit = bmr();
        let y = unit.initial_state::<4>();
        let mut dy = [0.0; 4];
        unit.rhs_at(Travel { z: 0.0, zd: 0.0 }, &y, &mut dy);
        assert!(dy[P1] == 0.0 && dy[P2] == 0.0 && dy[X] == 0.0 && dy[XDOT].abs() < 1e-9, "{dy:?}");
        let f = unit.force(&y, 0.0, 0.0);
        assert!((f - (-50_280.176)).abs() < 0.01, "{f}");
        assert!((unit.static_force(0.0) / f - 1.0).abs() < 1e-14);
    }

    #[test]
    fn static_force_satisfies_the_summed_continuity_equation() {
        // The quasi-static state must carry as little oil volume as d V_oil = -V_oil dP / beta says:
        // integrate that ODE in Z independently (RK4) and compare.
        let unit = bmr();
        let p = unit.params;
        let af = unit.float.area;
        let (mut z, mut x) = (0.0, 0.0);
        let dz = 1e-5;
        // dX/dZ = A_r / (A_f + V_oil P'(X) / beta)
        let f = |z: f64, x: f64| {
            let vn = unit.gas.volume_after(af * x);
            let dpdx = -af * unit.gas.held(vn).1;
            let v_oil = p.rebound_volume + p.compression_volume - p.rod_area * z + af * x;
            p.rod_area / (af + v_oil * dpdx / p.bulk_modulus)
        };
        while z < 0.05 - 1e-12 {
            let k1 = f(z, x);
            let k2 = f(z + dz / 2.0, x + dz / 2.0 * k1);
            let k3 = f(z + dz / 2.0, x + dz / 2.0 * k2);
            let k4 = f(z + dz, x + dz * k3);
            x += dz / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            z += dz;
        }
        let expected = -unit.float.balancing_pressure(unit.gas.held(unit.gas.volume_after(af * x)).0, p.gravity) * p.rod_area;
        let got = unit.static_force(-0.05);
        assert!((got / expected - 1.0).abs() < 1e-9, "{got} vs {expected}");
    }

    #[test]
    fn stroke_limits_name_what_would_empty() {
        let unit = bmr();
        let (lo, hi) = unit.stroke();
        assert!((lo + 0.001351 / 0.005026).abs() < 1e-12);
        assert!((hi - 0.000520 / (0.007697 - 0.005026)).abs() < 1e-12);
        let err = unit.check_travel(&Sine { frequency: 1.0, amplitude: 0.3 }).unwrap_err().to_string();
        assert!(err.contains("gas volume") && err.contains("amplitude 0.3"), "{err}");
        assert!(unit.check_travel(&Sine { frequency: 1.0, amplitude: 0.05 }).is_ok());
    }
}
