//! A unit moved by a motion of its main piston that a larger system gives
//! it: the same equations the rig runs (`PaperUnit::rhs_at`,
//! `ExtendedUnit::rhs_with` and their Jacobians are what the rig's
//! `PaperSystem` and `ExtendedSystem` call), with the motion as an input
//! `(Z, dZ/dt, d2Z/dt2)` rather than a function of time, and the partial
//! derivatives that system's Jacobian needs:
//! `d f / d y`, `d f / d Z`, `d f / d(dZ/dt)` of the unit's own equations and
//! the compressive load `F_c` (docs/physics.md section 3) with its partials in
//! `y`, `Z`, `dZ/dt` and `d2Z/dt2`. A vehicle (`crate::vehicle`) composes
//! its stations' units through this trait; there is no second copy of a
//! unit's physics anywhere.
//!
//! States are slices (4 or 5 states: a thermal charge adds its temperature);
//! each call hands them to the models' fixed-size code.

use super::extended::{self, ExtendedUnit};
use super::paper::{self, PaperUnit};
use super::{AnyUnit, Model};
use crate::error::Error;
use crate::excitation::{Kinematics, Sine};

/// The main piston's motion in the equations' sign: travel `Z` into the
/// compression chamber (compression positive, `Z = -s`) and its rates.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Travel {
    pub z: f64,
    pub zd: f64,
    pub zdd: f64,
}

impl Travel {
    /// The travel of a rig's motion `s(t)` (extension positive).
    pub fn of(k: Kinematics) -> Travel {
        Travel { z: -k.s, zd: -k.v, zdd: -k.a }
    }

    /// The same motion in the reported sign.
    pub fn kinematics(&self) -> Kinematics {
        Kinematics { s: -self.z, v: -self.zd, a: -self.zdd }
    }
}

/// The compressive load `F_c` (N, pushing the mounts apart) and its
/// partials in the motion; those in the states come in [`Partials::load_by_y`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Load {
    pub force: f64,
    pub by_z: f64,
    pub by_zd: f64,
    pub by_zdd: f64,
}

/// Where [`Driven::jacobian`] writes: `jac` row-major `n x n`, the rest `n` each.
pub struct Partials<'a> {
    /// `d f_i / d y_j` at `jac[i * n + j]`.
    pub jac: &'a mut [f64],
    /// `d f / d Z`.
    pub by_z: &'a mut [f64],
    /// `d f / d(dZ/dt)`.
    pub by_zd: &'a mut [f64],
    /// `d F_c / d y`.
    pub load_by_y: &'a mut [f64],
}

/// What a vehicle's sample reports of a unit at one state and travel ([`Driven::sample`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UnitSample {
    /// The chambers' and the gas's pressures (Pa), as `Outputs` gives them.
    pub p1: f64,
    pub p2: f64,
    pub p_gas: f64,
    /// `Outputs::power_loss` (W).
    pub power_loss: f64,
    /// [`Driven::stored_energy`] (J).
    pub stored_energy: f64,
    /// [`Driven::mass_error_power`] (W).
    pub mass_error_power: f64,
}

/// A unit as a part of a larger stiff system.
pub trait Driven: Sync {
    /// The unit as the rig sees it (outputs, validity, stroke).
    fn model(&self) -> &dyn Model;
    /// Its number of states (4, or 5 with a thermal charge).
    fn states(&self) -> usize;
    /// Force (N, tension positive) held still at `s` and its slope `dF/ds`
    /// (N/m), from the one static solver (`unit::statics`); an error where
    /// the unit has no equilibrium.
    fn static_curve(&self, s: f64) -> Result<(f64, f64), Error>;
    /// The displacements `(s_min, s_max)` over which the gas spring alone
    /// carries a static load: the stroke's ends (`Model::stroke`), or the end
    /// stops' first touch where the unit has stops. A load held on an end stop
    /// is not carried within the stroke (docs/vehicle.md section 3.5).
    fn static_stroke(&self) -> (f64, f64) {
        self.model().stroke()
    }
    /// The state at rest and in equilibrium at `s`.
    fn static_state(&self, s: f64) -> Result<Vec<f64>, Error>;
    /// Energy (J) the unit holds at state `y` and travel `z` (the models' `stored_energy`).
    fn stored_energy(&self, y: &[f64], z: f64) -> f64;
    /// Power (W) a model that does not conserve its oil's mass takes out of its energy
    /// balance (the paper model's `mass_error_power`); 0 for one that does.
    fn mass_error_power(&self, _y: &[f64]) -> f64 {
        0.0
    }
    /// `dy = f(y, Z, dZ/dt)`; returns the compressive load `F_c` at `tr`.
    fn rhs(&self, y: &[f64], tr: Travel, dy: &mut [f64]) -> f64;
    /// The compressive load `F_c` at `y` and `tr` alone, as [`Self::rhs`] returns it (a
    /// vehicle's samples need the forces, not the unit's rates).
    fn load(&self, y: &[f64], tr: Travel) -> f64;
    /// The partials of [`Self::rhs`] into `p`; returns the load with its partials in the motion.
    fn jacobian(&self, y: &[f64], tr: Travel, p: Partials<'_>) -> Load;
    /// Puts a state that integrates the travel back on the travel (the extended model's `zeta`).
    fn project(&self, _y: &mut [f64], _tr: Travel) {}
    /// As `OdeSystem::relative_weights`.
    fn relative_weights(&self) -> Vec<f64>;
    /// Absolute tolerances of the states (as `Model::absolute_tolerances`).
    fn tolerances(&self, atol: f64, rtol: f64) -> Vec<f64>;
    /// Why `y` at travel `z` lies outside the model's domain, if it does.
    fn domain_error(&self, y: &[f64], z: f64) -> Option<String>;
    /// Which volume, if any, has gone to zero at `y` and travel `z` (below a millionth of its
    /// size at mid-stroke, `solver::vanishing_volume`: the rig's reason when its steps collapse
    /// there). The paper model keeps no oil mass (docs/physics.md section 6): its compression
    /// chamber can drain under a vehicle, and nothing past that instant is physics.
    fn emptied(&self, _y: &[f64], _z: f64) -> Option<String> {
        None
    }
    /// True when neither `Model::invalid_quantity` nor [`Self::emptied`] has anything to say
    /// at `y` and travel `z` (a vehicle asks both after every step and at every sample, and
    /// this is the common answer); false when either may, or when the model cannot tell cheaply.
    fn sound(&self, _y: &[f64], _z: f64) -> bool {
        false
    }
    /// The sample's pressures, power loss, stored energy and mass-error power at `y` and `tr`:
    /// the numbers `Model::outputs`, [`Self::stored_energy`] and [`Self::mass_error_power`]
    /// give, which a model may work out together (their gas pressure and oil energies shared).
    fn sample(&self, y: &[f64], tr: Travel) -> UnitSample {
        let out = self.model().outputs(y, tr.kinematics());
        UnitSample {
            p1: out.p1,
            p2: out.p2,
            p_gas: out.p_gas,
            power_loss: out.power_loss,
            stored_energy: self.stored_energy(y, tr.z),
            mass_error_power: self.mass_error_power(y),
        }
    }
}

/// The unit's three volumes, as [`Driven::emptied`] names them.
const VOLUME_NAMES: [&str; 3] = ["rebound chamber", "compression chamber", "gas"];

/// The tolerances ask no motion of either model: any will do.
const ANY_MOTION: Sine = Sine { frequency: 1.0, amplitude: 0.0 };

fn arr<const N: usize>(y: &[f64]) -> &[f64; N] {
    y.try_into().expect("one value a state")
}

fn flatten<const N: usize>(j: &[[f64; N]; N], out: &mut [f64]) {
    for (i, row) in j.iter().enumerate() {
        out[i * N..(i + 1) * N].copy_from_slice(row);
    }
}

impl PaperUnit {
    fn driven_rhs<const N: usize>(&self, y: &[f64], tr: Travel, dy: &mut [f64]) {
        let mut d = [0.0; N];
        self.rhs_at(paper::Travel { z: tr.z, zd: tr.zd }, arr::<N>(y), &mut d);
        dy.copy_from_slice(&d);
    }

    fn driven_jacobian<const N: usize>(&self, y: &[f64], tr: Travel, p: &mut Partials<'_>) {
        let t = paper::Travel { z: tr.z, zd: tr.zd };
        let y: &[f64; N] = arr(y);
        let mut j = [[0.0; N]; N];
        self.jacobian_at(t, y, &mut j);
        flatten(&j, p.jac);
        // `travel_partials` needs the pressures' rates alone, not the gas's (a power and its log).
        let [v1, v2, _] = self.volumes(t.z, y[paper::X]);
        let mut f = [0.0; N];
        [f[paper::P1], f[paper::P2]] = self.pressure_rates(t, y, [v1, v2]);
        let (by_z, by_zd) = self.travel_partials(t, y, &f);
        p.by_z.fill(0.0);
        p.by_zd.fill(0.0);
        p.by_z[..2].copy_from_slice(&by_z);
        p.by_zd[..2].copy_from_slice(&by_zd);
    }
}

impl Driven for PaperUnit {
    fn model(&self) -> &dyn Model {
        self
    }
    fn states(&self) -> usize {
        4 + self.gas.states()
    }
    fn static_curve(&self, s: f64) -> Result<(f64, f64), Error> {
        let h = self.held(s)?;
        let ar = self.params.rod_area;
        Ok((-h.pressure * ar, -h.pressure_by_s * ar))
    }
    fn static_state(&self, s: f64) -> Result<Vec<f64>, Error> {
        self.held(s)?;
        Ok(match self.states() {
            4 => self.initial_state_at::<4>(-s).to_vec(),
            _ => self.initial_state_at::<5>(-s).to_vec(),
        })
    }
    fn stored_energy(&self, y: &[f64], z: f64) -> f64 {
        PaperUnit::stored_energy(self, z, y)
    }
    fn mass_error_power(&self, y: &[f64]) -> f64 {
        PaperUnit::mass_error_power(self, y)
    }
    fn rhs(&self, y: &[f64], tr: Travel, dy: &mut [f64]) -> f64 {
        match y.len() {
            4 => self.driven_rhs::<4>(y, tr, dy),
            _ => self.driven_rhs::<5>(y, tr, dy),
        }
        -self.force(y, tr.zd, tr.zdd)
    }
    fn load(&self, y: &[f64], tr: Travel) -> f64 {
        -self.force(y, tr.zd, tr.zdd)
    }
    fn jacobian(&self, y: &[f64], tr: Travel, mut p: Partials<'_>) -> Load {
        match y.len() {
            4 => self.driven_jacobian::<4>(y, tr, &mut p),
            _ => self.driven_jacobian::<5>(y, tr, &mut p),
        }
        // F_c = P_2 A_2 - P_1 A_1 + C_v dZ/dt + m_p d2Z/dt2
        p.load_by_y.fill(0.0);
        p.load_by_y[paper::P1] = -self.a1;
        p.load_by_y[paper::P2] = self.a2;
        Load { force: -self.force(y, tr.zd, tr.zdd), by_z: 0.0, by_zd: self.params.piston_friction, by_zdd: self.params.piston_mass }
    }
    fn relative_weights(&self) -> Vec<f64> {
        vec![1.0; self.states()]
    }
    fn tolerances(&self, atol: f64, rtol: f64) -> Vec<f64> {
        self.absolute_tolerances(&ANY_MOTION, atol, rtol)
    }
    fn domain_error(&self, y: &[f64], z: f64) -> Option<String> {
        self.domain_error_at(z, y)
    }
    fn emptied(&self, y: &[f64], z: f64) -> Option<String> {
        let p = &self.params;
        crate::solver::vanishing_volume(&self.volumes(z, y[paper::X]), &VOLUME_NAMES, &[p.rebound_volume, p.compression_volume, p.gas_volume])
            .map(|why| format!("{why} (the paper model keeps no oil mass: docs/physics.md section 6)"))
    }
    fn sound(&self, y: &[f64], z: f64) -> bool {
        self.sound_at(z, y)
    }
    fn sample(&self, y: &[f64], tr: Travel) -> UnitSample {
        self.sample_at(y, tr.z, tr.zd)
    }
}

impl ExtendedUnit {
    fn driven_rhs<const N: usize>(&self, e: &extended::Eval, y: &[f64], tr: Travel, dy: &mut [f64]) {
        let mut d = [0.0; N];
        self.rhs_with(e, tr.zd, arr::<N>(y), &mut d);
        dy.copy_from_slice(&d);
    }

    fn driven_jacobian<const N: usize>(&self, e: &extended::Eval, y: &[f64], p: &mut Partials<'_>) {
        let mut j = [[0.0; N]; N];
        self.jacobian_with(e, arr::<N>(y), &mut j);
        flatten(&j, p.jac);
    }

    /// `F_c` of the chambers `e` with the friction, the piston's inertia and the end stops at `tr`.
    fn load_of(&self, e: &extended::Eval, tr: Travel) -> f64 {
        let b = &self.params.base;
        e.c2.pressure * self.a2 - e.c1.pressure * self.a1 + b.piston_friction * tr.zd + b.piston_mass * tr.zdd + self.stops.force(tr.z, tr.zd).0
    }
}

impl Driven for ExtendedUnit {
    fn model(&self) -> &dyn Model {
        self
    }
    fn states(&self) -> usize {
        4 + self.gas.states()
    }
    fn static_stroke(&self) -> (f64, f64) {
        let (lo, hi) = self.model().stroke();
        (lo.max(-self.stops.compression), hi.min(self.stops.rebound))
    }
    fn static_curve(&self, s: f64) -> Result<(f64, f64), Error> {
        let h = self.held(s)?;
        let (stop_by_z, _) = self.stops.force_partials(-s, 0.0);
        Ok((-self.static_load(&h, s), -h.pressure_by_s * self.params.base.rod_area + stop_by_z))
    }
    fn static_state(&self, s: f64) -> Result<Vec<f64>, Error> {
        self.held(s)?;
        Ok(match self.states() {
            4 => self.initial_state_at::<4>(-s).to_vec(),
            _ => self.initial_state_at::<5>(-s).to_vec(),
        })
    }
    fn stored_energy(&self, y: &[f64], z: f64) -> f64 {
        ExtendedUnit::stored_energy(self, z, y)
    }
    fn rhs(&self, y: &[f64], tr: Travel, dy: &mut [f64]) -> f64 {
        let e = self.evaluate(y, None);
        match y.len() {
            4 => self.driven_rhs::<4>(&e, y, tr, dy),
            _ => self.driven_rhs::<5>(&e, y, tr, dy),
        }
        self.load_of(&e, tr)
    }
    fn load(&self, y: &[f64], tr: Travel) -> f64 {
        self.load_of(&self.evaluate(y, None), tr)
    }
    fn jacobian(&self, y: &[f64], tr: Travel, mut p: Partials<'_>) -> Load {
        let e = self.evaluate(y, None);
        match y.len() {
            4 => self.driven_jacobian::<4>(&e, y, &mut p),
            _ => self.driven_jacobian::<5>(&e, y, &mut p),
        }
        // The motion enters the equations only as d zeta / dt = dZ/dt.
        p.by_z.fill(0.0);
        p.by_zd.fill(0.0);
        p.by_zd[extended::ZETA] = 1.0;
        // F_c = P_2 A_2 - P_1 A_1 + ...: chamber 1 holds m_1,0 + q in V_1 + A_1 zeta,
        // chamber 2 m_2,0 - q in V_2 - A_2 zeta + A_f X.
        let (dp1_dm1, dp1_dv1) = e.c1.partials();
        let (dp2_dm2, dp2_dv2) = e.c2.partials();
        p.load_by_y.fill(0.0);
        p.load_by_y[extended::Q] = -self.a2 * dp2_dm2 - self.a1 * dp1_dm1;
        p.load_by_y[extended::X] = self.a2 * dp2_dv2 * self.float.area;
        p.load_by_y[extended::ZETA] = -self.a2 * dp2_dv2 * self.a2 - self.a1 * dp1_dv1 * self.a1;
        let b = &self.params.base;
        let (stop_z, stop_zd) = self.stops.force_partials(tr.z, tr.zd);
        Load { force: self.load_of(&e, tr), by_z: stop_z, by_zd: b.piston_friction + stop_zd, by_zdd: b.piston_mass }
    }
    fn project(&self, y: &mut [f64], tr: Travel) {
        y[extended::ZETA] = tr.z;
    }
    fn relative_weights(&self) -> Vec<f64> {
        match self.states() {
            4 => ExtendedUnit::relative_weights_of::<4>().to_vec(),
            _ => ExtendedUnit::relative_weights_of::<5>().to_vec(),
        }
    }
    fn tolerances(&self, atol: f64, rtol: f64) -> Vec<f64> {
        self.absolute_tolerances(&ANY_MOTION, atol, rtol)
    }
    fn domain_error(&self, y: &[f64], _z: f64) -> Option<String> {
        self.domain_error_of(y)
    }
    fn emptied(&self, y: &[f64], _z: f64) -> Option<String> {
        let b = &self.params.base;
        crate::solver::vanishing_volume(&self.volumes(y), &VOLUME_NAMES, &[b.rebound_volume, b.compression_volume, b.gas_volume])
    }
}

impl AnyUnit {
    /// The unit as a part of a larger system.
    pub fn driven(&self) -> &dyn Driven {
        match self {
            AnyUnit::Paper(u) => u,
            AnyUnit::Extended(u) => u.as_ref(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{ExtendedParameters, PaperParameters};
    use crate::solver::OdeSystem;
    use crate::unit::{ExtendedSystem, PaperSystem};
    use std::collections::BTreeMap;

    fn units() -> Vec<AnyUnit> {
        let mut rich: BTreeMap<String, f64> = PaperParameters::bmr().to_map();
        for (k, v) in [("oil.air_fraction", 0.01), ("end_stop.compression_travel", 0.01), ("end_stop.stiffness", 1e7), ("end_stop.damping", 1e6)] {
            rich.insert(k.to_string(), v);
        }
        let mut thermal: BTreeMap<String, f64> = PaperParameters::bmr().to_map();
        thermal.insert("gas.time_constant".to_string(), 2.0);
        vec![
            AnyUnit::Paper(PaperUnit::new(PaperParameters::bmr())),
            AnyUnit::build(&thermal, "paper", "thermal").unwrap(),
            AnyUnit::Extended(Box::new(ExtendedUnit::new(ExtendedParameters::from_map(&rich).unwrap()))),
        ]
    }

    /// Perturbed states near the static one at `s`.
    fn near(u: &dyn Driven, s: f64) -> Vec<f64> {
        let mut y = u.static_state(s).unwrap();
        let tol = u.tolerances(1e-3, 0.0);
        for (i, v) in y.iter_mut().enumerate() {
            *v += tol[i] * (1.0 + i as f64 * 0.37);
        }
        y
    }

    #[test]
    fn the_driven_unit_is_the_rig_s_unit() {
        // The rig's system at an instant and the driven unit at that instant's motion agree exactly.
        let sine = Sine { frequency: 2.0, amplitude: 0.02 };
        for unit in units() {
            let u = unit.driven();
            for t in [0.03, 0.11] {
                let k = crate::excitation::Excitation::kinematics(&sine, t);
                let tr = Travel::of(k);
                let mut y = near(u, k.s);
                u.project(&mut y, tr);
                let mut dy = vec![0.0; y.len()];
                let load = u.rhs(&y, tr, &mut dy);
                let mut rig = vec![0.0; y.len()];
                match (&unit, y.len()) {
                    (AnyUnit::Paper(p), 4) => OdeSystem::<4>::rhs(&PaperSystem::new(p, &sine), t, arr(&y), rig.as_mut_slice().try_into().unwrap()),
                    (AnyUnit::Paper(p), _) => OdeSystem::<5>::rhs(&PaperSystem::new(p, &sine), t, arr(&y), rig.as_mut_slice().try_into().unwrap()),
                    (AnyUnit::Extended(e), _) => OdeSystem::<4>::rhs(&ExtendedSystem::new(e, &sine), t, arr(&y), rig.as_mut_slice().try_into().unwrap()),
                }
                assert_eq!(dy, rig);
                let out = u.model().outputs(&y, k);
                assert!((out.force + load).abs() <= 1e-6 * load.abs(), "{} vs {load}", out.force);
            }
        }
    }

    #[test]
    fn partials_match_finite_differences() {
        for unit in units() {
            let u = unit.driven();
            let n = u.states();
            for (s, zd, zdd) in [(0.0, 0.3, 2.0), (-0.02, -0.5, -7.0), (0.015, 0.1, 0.0)] {
                let y = near(u, s);
                let tr = Travel { z: -s, zd, zdd };
                let (mut jac, mut bz, mut bzd, mut lby) = (vec![0.0; n * n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
                let load = u.jacobian(&y, tr, Partials { jac: &mut jac, by_z: &mut bz, by_zd: &mut bzd, load_by_y: &mut lby });
                let eval = |y: &[f64], tr: Travel| {
                    let mut d = vec![0.0; n];
                    let f = u.rhs(y, tr, &mut d);
                    d.push(f);
                    d
                };
                let base = eval(&y, tr);
                let check = |what: &str, fd: &[f64], an: &[f64], scale: f64| {
                    for r in 0..=n {
                        let tol = 2e-4 * fd[r].abs().max(an[r].abs()) + 1e-12 * base[r].abs().max(1.0) / scale;
                        assert!((fd[r] - an[r]).abs() <= tol, "{what} row {r} at s {s}: {} vs {}", an[r], fd[r]);
                    }
                };
                let tol = u.tolerances(1e-6, 0.0);
                for c in 0..n {
                    let h = tol[c].max(1e-12);
                    let (mut yp, mut ym) = (y.clone(), y.clone());
                    yp[c] += h;
                    ym[c] -= h;
                    let (fp, fm) = (eval(&yp, tr), eval(&ym, tr));
                    let fd: Vec<f64> = (0..=n).map(|r| (fp[r] - fm[r]) / (2.0 * h)).collect();
                    let mut an: Vec<f64> = (0..n).map(|r| jac[r * n + c]).collect();
                    an.push(lby[c]);
                    check(&format!("y{c}"), &fd, &an, h);
                }
                for (what, bump) in [("z", 0), ("zd", 1), ("zdd", 2)] {
                    let h = [1e-9, 1e-6, 1e-4][bump];
                    let shift = |d: f64| {
                        let mut t = tr;
                        match bump {
                            0 => t.z += d,
                            1 => t.zd += d,
                            _ => t.zdd += d,
                        }
                        t
                    };
                    let (fp, fm) = (eval(&y, shift(h)), eval(&y, shift(-h)));
                    let fd: Vec<f64> = (0..=n).map(|r| (fp[r] - fm[r]) / (2.0 * h)).collect();
                    let (mut an, lb) = match bump {
                        0 => (bz.clone(), load.by_z),
                        1 => (bzd.clone(), load.by_zd),
                        _ => (vec![0.0; n], load.by_zdd),
                    };
                    an.push(lb);
                    check(what, &fd, &an, h);
                }
            }
        }
    }

    #[test]
    fn a_sample_is_the_outputs_the_stored_energy_and_the_mass_error_each_alone() {
        for unit in units() {
            let u = unit.driven();
            for (s, zd) in [(0.0, 0.3), (-0.02, -0.5), (0.015, 0.1)] {
                let mut y = near(u, s);
                let tr = Travel { z: -s, zd, zdd: 0.0 };
                u.project(&mut y, tr);
                let out = u.model().outputs(&y, tr.kinematics());
                let got = u.sample(&y, tr);
                let each = UnitSample {
                    p1: out.p1,
                    p2: out.p2,
                    p_gas: out.p_gas,
                    power_loss: out.power_loss,
                    stored_energy: u.stored_energy(&y, tr.z),
                    mass_error_power: u.mass_error_power(&y),
                };
                assert_eq!(got, each);
            }
        }
    }

    #[test]
    fn a_sound_state_is_one_with_nothing_to_report() {
        for unit in units() {
            let u = unit.driven();
            let y0 = near(u, 0.0);
            // Pressures below zero, a chamber or the gas nearly empty (in travel and in the float's place).
            let (lo, hi) = u.model().stroke();
            let mut cases = vec![(y0.clone(), 0.0), (y0.clone(), -lo * 0.999_999_9), (y0.clone(), -hi * 0.999_999_9), (y0.clone(), -lo * 1.1)];
            for k in 0..2 {
                let mut y = y0.clone();
                y[k] = -1.0;
                cases.push((y, 0.0));
            }
            let mut loud = 0;
            for (y, z) in cases {
                let quiet = u.model().invalid_quantity(z, &y).is_none() && u.emptied(&y, z).is_none();
                loud += usize::from(!quiet);
                assert!(!u.sound(&y, z) || quiet, "{y:?} at {z}");
                if let AnyUnit::Paper(_) = unit {
                    assert_eq!(u.sound(&y, z), quiet, "{y:?} at {z}");
                }
            }
            // (The extended model keeps the default, never sound; its volumes follow its own travel state.)
            assert!(loud >= if let AnyUnit::Paper(_) = unit { 5 } else { 0 }, "{loud}");
        }
    }

    #[test]
    fn the_static_curve_slope_is_the_derivative_of_its_force() {
        for unit in units() {
            let u = unit.driven();
            for s in [-0.04, 0.0, 0.02] {
                let (f, slope) = u.static_curve(s).unwrap();
                assert!((f - u.model().static_force(s)).abs() <= 1e-9 * f.abs());
                let h = 1e-6;
                let fd = (u.static_curve(s + h).unwrap().0 - u.static_curve(s - h).unwrap().0) / (2.0 * h);
                assert!((fd / slope - 1.0).abs() < 1e-5, "{s}: {slope} vs {fd}");
            }
            // Past the stroke there is no equilibrium, and the solver says so.
            let (lo, _) = u.model().stroke();
            assert!(u.static_curve(lo * 1.2).is_err());
        }
    }
}
