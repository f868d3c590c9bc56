//! The thermal charges inside both unit models: their Jacobian entries, and
//! the limits in which they must give back the polytropic gas.

use super::{AnyUnit, ExtendedSystem, Model, PaperSystem};
use crate::excitation::Sine;
use crate::params::PaperParameters;
use crate::simulate::{simulate, RunOptions, Trace};
use crate::solver::OdeSystem;
use std::collections::BTreeMap;

fn build(model: &str, gas: &str, extra: &[(&str, f64)]) -> AnyUnit {
    let mut m: BTreeMap<String, f64> = PaperParameters::bmr().to_map();
    for (k, v) in extra {
        m.insert(k.to_string(), *v);
    }
    AnyUnit::build(&m, model, gas).unwrap()
}

/// Central differences of `sys`'s right-hand side against its Jacobian, in
/// the columns of the floating piston and the gas temperature (where the gas enters).
fn check_gas_columns<S: OdeSystem<5>>(sys: &S, y: [f64; 5], steps: [f64; 5], cols: [usize; 3], rows: [usize; 2]) {
    let mut j = [[0.0; 5]; 5];
    sys.jacobian(0.05, &y, &mut j);
    for c in cols {
        let (mut yp, mut ym) = (y, y);
        yp[c] += steps[c];
        ym[c] -= steps[c];
        let (mut fp, mut fm) = ([0.0; 5], [0.0; 5]);
        sys.rhs(0.05, &yp, &mut fp);
        sys.rhs(0.05, &ym, &mut fm);
        for r in rows {
            let fd = (fp[r] - fm[r]) / (2.0 * steps[c]);
            let rounding = 32.0 * f64::EPSILON * fp[r].abs().max(fm[r].abs()) / steps[c];
            assert!((fd - j[r][c]).abs() <= 1e-5 * fd.abs().max(j[r][c].abs()) + rounding, "J[{r}][{c}]: {} vs {fd}", j[r][c]);
        }
    }
}

#[test]
fn the_thermal_jacobian_entries_match_finite_differences() {
    let sine = Sine { frequency: 3.0, amplitude: 0.03 };
    for gas in ["thermal", "real"] {
        let extra = [("gas.time_constant", 0.7), ("gas.wall_temperature", 300.0)];
        let AnyUnit::Paper(paper) = build("paper", gas, &extra) else { unreachable!() };
        let sys = PaperSystem::new(&paper, &sine);
        let p0 = paper.static_pressure();
        // [P1, P2, X, dX/dt, T]
        for y in [[p0, p0 + 2e5, 0.01, 0.4, 318.0], [p0 - 1e6, p0, -0.02, -0.7, 281.0]] {
            check_gas_columns(&sys, y, [0.0, 0.0, 1e-7, 1e-5, 1e-4], [2, 3, 4], [3, 4]);
        }
        let AnyUnit::Extended(ext) = build("extended", gas, &extra) else { unreachable!() };
        let sys = ExtendedSystem::new(ext.as_ref(), &sine);
        // [q, X, dX/dt, zeta, T]
        for y in [[0.0, 0.01, 0.4, 0.02, 318.0], [0.0, -0.02, -0.7, -0.03, 281.0]] {
            check_gas_columns(&sys, y, [0.0, 1e-7, 1e-5, 0.0, 1e-4], [1, 2, 4], [2, 4]);
        }
    }
}

fn run(unit: &dyn Model, f: f64, a: f64, cycles: usize, rtol: f64) -> Trace {
    let sine = Sine { frequency: f, amplitude: a };
    let opts = RunOptions { rtol, atol: rtol * 1e-2, ..Default::default() };
    simulate(unit, &sine, &sine.sample_times(cycles, 200), &opts).unwrap()
}

fn worst_gap(a: &Trace, b: &Trace) -> f64 {
    let range = a.force.iter().fold(f64::MIN, |m, f| m.max(*f)) - a.force.iter().fold(f64::MAX, |m, f| m.min(*f));
    a.force.iter().zip(&b.force).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / range
}

#[test]
fn an_ideal_charge_without_heat_transfer_is_the_polytropic_gas_of_its_ratio() {
    for model in ["paper", "extended"] {
        let poly = build(model, "polytropic", &[("gas.polytropic_index", 1.35)]);
        let thermal = build(model, "thermal", &[("gas.time_constant", f64::INFINITY), ("gas.heat_capacity_ratio", 1.35)]);
        let gap = worst_gap(&run(poly.model(), 3.0, 0.03, 3, 1e-8), &run(thermal.model(), 3.0, 0.03, 3, 1e-8));
        assert!(gap < 1e-6, "{model}: {gap}");
    }
}

#[test]
fn a_vanishing_time_constant_is_the_isothermal_gas() {
    let iso = build("paper", "polytropic", &[("gas.polytropic_index", 1.0)]);
    let thermal = build("paper", "thermal", &[("gas.time_constant", 1e-6)]);
    let (a, b) = (run(iso.model(), 1.0, 0.03, 2, 1e-7), run(thermal.model(), 1.0, 0.03, 2, 1e-7));
    assert!(worst_gap(&a, &b) < 1e-4, "{}", worst_gap(&a, &b)); // measured 3.5e-6
    // and it holds its charge at the wall's temperature
    assert!(b.gas_temperature.iter().all(|t| (t - 293.15).abs() < 1e-3), "{:?}", b.gas_temperature.iter().fold(0.0_f64, |m, t| m.max((t - 293.15).abs())));
}

#[test]
fn a_real_charge_is_stiffer_than_the_ideal_one_at_the_same_charge() {
    // At 10 MPa nitrogen is near its Boyle point: small differences, but the
    // rate at 40 MPa is well above the ideal gas's (Z rises with density).
    let force_swing = |gas: &str, p: f64| {
        let extra = [("gas.time_constant", f64::INFINITY), ("gas.pressure", p)];
        let unit = build("paper", gas, &extra);
        let t = run(unit.model(), 2.0, 0.02, 2, 1e-7);
        t.force.iter().fold(f64::MIN, |m, f| m.max(*f)) - t.force.iter().fold(f64::MAX, |m, f| m.min(*f))
    };
    let (ideal, real) = (force_swing("thermal", 40e6), force_swing("real", 40e6));
    assert!(real > 1.05 * ideal, "{real} vs {ideal}");
}
