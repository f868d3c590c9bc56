//! Units: the components assembled into models that the solver can run.
//! Model "paper" is docs/physics.md section 3 as written; model "extended" conserves
//! oil mass and adds entrained air, valves and end stops. Both sit behind one
//! [`Model`] interface (states as slices, each model its own number), so any
//! unit runs any excitation.

/// The [`Model`] methods of a [`SizedModel`] (`solve`, `state_count`,
/// `rest_state`, `solve_from`), to write inside its `impl Model`.
macro_rules! sized_model_methods {
    () => {
        fn solve(
            &self,
            excitation: &dyn Excitation,
            atol: &[f64],
            times: &[f64],
            opts: &SolverOptions,
            observer: &mut dyn Observe,
        ) -> Result<SolverStats, SolverFailure> {
            super::solve_sized(self, excitation, atol, times, opts, observer)
        }

        fn state_count(&self) -> usize {
            super::state_count_sized(self)
        }

        fn rest_state(&self, s: f64) -> Vec<f64> {
            super::rest_state_sized(self, s)
        }

        fn solve_from(
            &self,
            excitation: &dyn Excitation,
            t0: f64,
            y0: &[f64],
            atol: &[f64],
            times: &[f64],
            opts: &SolverOptions,
            observer: &mut dyn Observe,
        ) -> Result<SolverStats, SolverFailure> {
            super::solve_from_sized(self, excitation, t0, y0, atol, times, opts, observer)
        }
    };
}

pub mod driven;
pub mod extended;
#[cfg(test)]
mod gas_tests;
pub mod paper;
pub mod statics;

pub use extended::{ExtendedSystem, ExtendedUnit};
pub use paper::{PaperSystem, PaperUnit};
pub use driven::{Driven, Load, Travel};
pub use statics::Held;

use crate::error::Error;
use crate::excitation::{Excitation, Kinematics};
use crate::components::gas::{Charge, PolytropicGas};
use crate::components::thermal_gas::ThermalGas;
use crate::params::{ExtendedParameters, GasParameters, PaperParameters};
use std::collections::BTreeMap;
use crate::solver::{Observer, SolverFailure, SolverOptions, SolverStats};

/// What a run's recorder sees of a model's states, whatever their number.
pub trait Observe {
    fn sample(&mut self, k: usize, t: f64, y: &[f64]);
    fn step(&mut self, t: f64, y: &[f64]);
}

/// Hands a solver's fixed-size states to an [`Observe`].
pub(crate) struct Observing<'a>(pub &'a mut dyn Observe);

impl<const N: usize> Observer<N> for Observing<'_> {
    fn sample(&mut self, k: usize, t: f64, y: &[f64; N]) {
        self.0.sample(k, t, y)
    }
    fn step(&mut self, t: f64, y: &[f64; N]) {
        self.0.step(t, y)
    }
}

/// What a run reports at a sample besides the motion (SI units).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Outputs {
    /// Force, tension positive (N).
    pub force: f64,
    pub p1: f64,
    pub p2: f64,
    pub p_gas: f64,
    pub x_float: f64,
    pub v_float: f64,
    /// Gas temperature (K), for a charge that has one.
    pub gas_temperature: Option<f64>,
    /// Volume flow from the compression to the rebound chamber (m^3/s).
    pub flow: f64,
    /// Power dissipated in the passages, frictions and end stops (W).
    pub power_loss: f64,
    /// The first quantity outside the model's validity here, with its value.
    pub invalid: Option<(&'static str, f64)>,
}

/// A unit model as the simulation sees it.
pub trait Model: Sync {
    /// Absolute tolerances of the states for a run under `excitation`.
    fn absolute_tolerances(&self, excitation: &dyn Excitation, atol: f64, rtol: f64) -> Vec<f64>;
    fn check_travel(&self, excitation: &dyn Excitation) -> Result<(), Error>;
    /// `(s_min, s_max)` (m, extension positive) before a chamber or the gas empties.
    fn stroke(&self) -> (f64, f64);
    /// Force (N) of the unit held still at displacement `s` (m).
    fn static_force(&self, s: f64) -> f64;
    /// Oil pressure at the static position (Pa).
    fn static_pressure(&self) -> f64;
    fn outputs(&self, y: &[f64], k: Kinematics) -> Outputs;
    /// The first quantity outside the model's validity at travel `z`, with its value.
    fn invalid_quantity(&self, z: f64, y: &[f64]) -> Option<(&'static str, f64)>;
    /// For a model that does not conserve its oil mass (the paper's): the
    /// force (N) by which an extra 1 m^3 of oil moves the unit's static force.
    /// None for a model that conserves it by construction.
    fn oil_drift(&self) -> Option<f64> {
        None
    }
    /// The chambers' oil at travel `z` and state `y`, as the volume it would
    /// fill at the static pressure (m^3): its mass over the density there.
    fn oil_volume(&self, _z: f64, _y: &[f64]) -> Option<f64> {
        None
    }
    /// Integrates the unit under `excitation` from its initial state.
    fn solve(
        &self,
        excitation: &dyn Excitation,
        atol: &[f64],
        times: &[f64],
        opts: &SolverOptions,
        observer: &mut dyn Observe,
    ) -> Result<SolverStats, SolverFailure>;
    /// How many states a solve of this unit carries (4, or 5 with a thermal charge).
    fn state_count(&self) -> usize;
    /// The state at rest in static equilibrium at displacement `s` (m,
    /// extension positive): where [`Model::solve`] starts for a motion that starts at `s`.
    fn rest_state(&self, s: f64) -> Vec<f64>;
    /// Integrates the unit under `excitation` from state `y0` (of
    /// [`Model::state_count`] values) at time `t0` through `times` (all `>= t0`):
    /// a run continued from where another left it (a co-simulation step).
    #[allow(clippy::too_many_arguments)]
    fn solve_from(
        &self,
        excitation: &dyn Excitation,
        t0: f64,
        y0: &[f64],
        atol: &[f64],
        times: &[f64],
        opts: &SolverOptions,
        observer: &mut dyn Observe,
    ) -> Result<SolverStats, SolverFailure>;
}

/// A unit model whose state has 4 values, or 5 with a thermal charge: the
/// [`Model`] methods that pick that size are written once, in
/// [`state_count_sized`], [`rest_state_sized`], [`solve_sized`] and
/// [`solve_from_sized`]; a model says only how to start and integrate at a size.
pub(crate) trait SizedModel {
    /// The states the gas charge adds (0 or 1).
    fn charge_states(&self) -> usize;
    /// The rest state of `N` values at piston travel `z`.
    fn rest_at<const N: usize>(&self, z: f64) -> [f64; N];
    /// Integrates the model's system of `N` states from `y0` at `t0`.
    #[allow(clippy::too_many_arguments)]
    fn integrate<const N: usize>(
        &self,
        excitation: &dyn Excitation,
        t0: f64,
        y0: [f64; N],
        atol: &[f64; N],
        times: &[f64],
        opts: &SolverOptions,
        observer: Observing,
    ) -> Result<SolverStats, SolverFailure>;
}

/// [`Model::state_count`] of a [`SizedModel`].
pub(crate) fn state_count_sized<M: SizedModel>(m: &M) -> usize {
    4 + m.charge_states()
}

/// [`Model::rest_state`] of a [`SizedModel`].
pub(crate) fn rest_state_sized<M: SizedModel>(m: &M, s: f64) -> Vec<f64> {
    match m.charge_states() {
        0 => m.rest_at::<4>(-s).to_vec(),
        _ => m.rest_at::<5>(-s).to_vec(),
    }
}

/// [`Model::solve`] of a [`SizedModel`]: from rest at the excitation's start.
pub(crate) fn solve_sized<M: SizedModel>(
    m: &M,
    excitation: &dyn Excitation,
    atol: &[f64],
    times: &[f64],
    opts: &SolverOptions,
    observer: &mut dyn Observe,
) -> Result<SolverStats, SolverFailure> {
    let z0 = -excitation.kinematics(0.0).s;
    let observer = Observing(observer);
    match m.charge_states() {
        0 => m.integrate::<4>(excitation, 0.0, m.rest_at(z0), fixed(atol), times, opts, observer),
        _ => m.integrate::<5>(excitation, 0.0, m.rest_at(z0), fixed(atol), times, opts, observer),
    }
}

/// [`Model::solve_from`] of a [`SizedModel`].
#[allow(clippy::too_many_arguments)]
pub(crate) fn solve_from_sized<M: SizedModel>(
    m: &M,
    excitation: &dyn Excitation,
    t0: f64,
    y0: &[f64],
    atol: &[f64],
    times: &[f64],
    opts: &SolverOptions,
    observer: &mut dyn Observe,
) -> Result<SolverStats, SolverFailure> {
    let observer = Observing(observer);
    match m.charge_states() {
        0 => m.integrate::<4>(excitation, t0, state_array(t0, y0)?, fixed(atol), times, opts, observer),
        _ => m.integrate::<5>(excitation, t0, state_array(t0, y0)?, fixed(atol), times, opts, observer),
    }
}

/// A state of `N` values from a slice of any length (a wrong length is the caller's
/// error, reported as a failure at `t0`, not a panic).
pub(crate) fn state_array<const N: usize>(t0: f64, y0: &[f64]) -> Result<[f64; N], SolverFailure> {
    y0.try_into().map_err(|_| SolverFailure { time: t0, state: y0.to_vec(), reason: format!("a state of {} values, not {N}", y0.len()) })
}

/// A unit of either model, as the parameter file chose.
#[derive(Clone, Debug, PartialEq)]
pub enum AnyUnit {
    Paper(PaperUnit),
    Extended(Box<ExtendedUnit>),
}

impl AnyUnit {
    /// The unit of `model` ("paper" or "extended") with gas model `gas`
    /// ([`crate::params::GAS_MODELS`]) from SI values under docs/physics.md's dotted keys.
    pub fn build(values: &BTreeMap<String, f64>, model: &str, gas: &str) -> Result<AnyUnit, Error> {
        let gas_params = GasParameters::from_map(values, gas)?;
        let mut values = values.clone();
        if gas_params != GasParameters::Polytropic {
            // The paper's table asks for an index the thermal charge has no use for.
            values.entry("gas.polytropic_index".to_string()).or_insert(1.0);
        }
        match model {
            "paper" => {
                let p = PaperParameters::from_map(&values)?;
                Ok(AnyUnit::Paper(PaperUnit::with_charge(p, charge(&p, &gas_params)?)))
            }
            "extended" => {
                let p = ExtendedParameters::from_map(&values)?;
                let gas = charge(&p.base, &gas_params)?;
                Ok(AnyUnit::Extended(Box::new(ExtendedUnit::with_charge(p, gas))))
            }
            other => Err(Error::parameter("model", format!("unknown model '{other}' (known: paper, extended)"))),
        }
    }

    /// The gas charge, as built from the parameters (defaults filled in).
    pub fn charge(&self) -> &Charge {
        match self {
            AnyUnit::Paper(u) => &u.gas,
            AnyUnit::Extended(u) => &u.gas,
        }
    }

    pub fn model(&self) -> &dyn Model {
        match self {
            AnyUnit::Paper(u) => u,
            AnyUnit::Extended(u) => u.as_ref(),
        }
    }
}

/// The charge of a unit of parameters `p` under gas model `gas`.
fn charge(p: &PaperParameters, gas: &GasParameters) -> Result<Charge, Error> {
    match *gas {
        GasParameters::Polytropic => Ok(Charge::Polytropic(PolytropicGas::new(p.gas_pressure, p.gas_volume, p.polytropic_index))),
        GasParameters::Thermal { equation, temperature, wall_temperature, time_constant } => {
            let gas = ThermalGas::charged(equation, p.gas_pressure, p.gas_volume, temperature, wall_temperature, time_constant)
                .ok_or_else(|| Error::parameter("gas.pressure", format!("no nitrogen density at {} Pa and {temperature} K", p.gas_pressure)))?;
            Ok(Charge::Thermal { gas, pressure: p.gas_pressure, volume: p.gas_volume, temperature })
        }
    }
}

/// A state's tolerances as the fixed-size array a solver of `N` states takes.
pub(crate) fn fixed<const N: usize>(atol: &[f64]) -> &[f64; N] {
    atol.try_into().expect("one tolerance a state")
}

/// Absolute tolerances `(dX, dX/dt)` of the floating piston's travel and
/// speed, worth the oil pressure `dp` each: a travel `dX` moves the
/// compression chamber's wall and its pressure by `beta A_f dX / V_2`, and a
/// speed `omega_f dX` carries the same energy, `omega_f` being the piston's
/// natural frequency on that oil column (`k = beta A_f^2 / V_2`; about 500 Hz
/// in the BMR unit). The force is made of pressures, so a tolerance on these
/// states tighter than that buys nothing the user sees.
pub(crate) fn float_tolerances(p: &PaperParameters, bulk_modulus: f64, dp: f64) -> (f64, f64) {
    let dx = dp * p.compression_volume / (bulk_modulus * p.float_area);
    let omega = (bulk_modulus * p.float_area * p.float_area / (p.compression_volume * p.float_mass)).sqrt();
    (dx, omega * dx)
}

/// The stroke, from the quasi-static kinematics (floating piston follows
/// `A_f X = A_r Z`): compression ends where the gas or the compression chamber
/// would empty, extension where the rebound chamber would.
pub(crate) fn stroke(p: &PaperParameters) -> (f64, f64) {
    let a1 = p.piston_area - p.rod_area;
    let z_gas = p.gas_volume / p.rod_area;
    let z_compression = p.compression_volume / a1;
    (-z_gas.min(z_compression), p.rebound_volume / a1)
}

/// Checks that `excitation` stays inside the stroke of a unit of parameters `p`.
pub(crate) fn check_travel(p: &PaperParameters, excitation: &dyn Excitation) -> Result<(), Error> {
    let (s_lo, s_hi) = stroke(p);
    let (lo, hi) = excitation.travel();
    if lo <= s_lo {
        let a1 = p.piston_area - p.rod_area;
        let what = if p.gas_volume / p.rod_area <= p.compression_volume / a1 { "gas volume" } else { "compression chamber" };
        return Err(Error::excitation(format!(
            "{}: compression to {} m would empty the {what} (the stroke ends at {s_lo:.4} m)",
            excitation.describe(),
            crate::error::human(lo)
        )));
    }
    if hi >= s_hi {
        return Err(Error::excitation(format!(
            "{}: extension to {} m would empty the rebound chamber (the stroke ends at {s_hi:.4} m)",
            excitation.describe(),
            crate::error::human(hi)
        )));
    }
    Ok(())
}
