//! A vehicle driven over a road at a constant speed from static
//! equilibrium, sampled into named columns (SI units), with the powers of an
//! energy balance and the units' validity watched at every step.
//!
//! Powers per station (W): `road_power = F_t dh/dt` (what the road does on
//! the tyre), `tyre_power` (the tyre's dissipation: `F_t d' - d/dt(k_t d^2/2)`,
//! `d` its deflection, `c_t d'^2` in contact), `stop_power` (likewise the
//! stops'), `unit_power` (the element's: a unit's `power_loss`, a linear
//! damper's `c (ds/dt)^2`), `unit_mass_error_power` (the paper model's oil-mass
//! error, `PaperUnit::mass_error_power`; 0 otherwise). `energy_stored` (J, from
//! static): kinetic, gravity, tyre and stop elastic energy, a linear spring's,
//! and a unit's own (`Driven::stored_energy`: its oil's elastic energy, its gas,
//! its floating piston, its end stops). The road's work then equals the losses,
//! the mass error's power and the change of stored energy to the integrator's
//! accuracy (docs/vehicle.md section 6.7).

use super::system::{StationEval, VehicleSystem};
use super::{Suspension, Vehicle};
use crate::error::Error;
use crate::unit::Travel;
use crate::road::Road;
use crate::solver::{integrate, integrate_esdirk, Esdirk, Newton, SolverOptions, SolverStats, Tableau, Watch, RODAS4};
use rayon::prelude::*;

/// Default relative tolerance of a ride. Against a run at `rtol` 1e-8 (a
/// quarter vehicle on the BMR unit, ISO class D, 30 km/h, 20 s) the r.m.s. of
/// the seat acceleration, wheel travel, unit and tyre force are within 1e-5 of
/// it, and every sample within 1.3 % of the signal's r.m.s.
pub const RIDE_RTOL: f64 = 3e-4;
/// Default absolute tolerance of a ride (relative to the states' scales, [`RideOptions::atol`]).
/// The quarter vehicle's accuracy above is measured with these defaults.
pub const RIDE_ATOL: f64 = 1e-6;

/// Default integrator of a ride: RODAS4, not the rig's RODAS4P. On a vehicle the units' flow
/// reversals set the steps (docs/vehicle.md section 8.1), and there RODAS4 takes fewer of them at
/// errors as small: on `bmr-pitch`, ISO D, 1 km at 30 km/h, 92,100 steps against 119,200, the seat
/// acceleration's largest sample error 2.9 % of its r.m.s. for both (at `rtol` 3e-4; at 1e-3
/// 6.0 % against 9.9 %, at 1e-4 1.0 % against 1.4 %). The linear twin alone takes more (31,000
/// against 24,500 at the same run).
pub const RIDE_METHOD: &Tableau = &RODAS4;

/// Solver settings of a ride.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RideOptions {
    pub rtol: f64,
    /// Absolute tolerance relative to each state's scale: 1 m for the bodies'
    /// travels, 1 m/s for their speeds (`atol` 1e-6: 1 um, 1 um/s), the
    /// unit's own scales for its states (1e-6 of the gas pressure for its pressures).
    pub atol: f64,
    pub step_budget: usize,
    pub method: &'static Tableau,
    /// An implicit method in `method`'s place (`solver::integrate_esdirk`), with its iterations'
    /// settings: an experiment, slower than RODAS4 at equal error (docs/vehicle.md section 8.1); `None` by default.
    pub implicit: Option<(&'static Esdirk, Newton)>,
}

impl Default for RideOptions {
    fn default() -> Self {
        RideOptions { rtol: RIDE_RTOL, atol: RIDE_ATOL, step_budget: 5_000_000, method: RIDE_METHOD, implicit: None }
    }
}

/// The columns of one ride, one value per sample.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RideResult {
    pub columns: Vec<(String, Vec<f64>)>,
    pub stats: SolverStats,
    /// The first instant a unit left its model's validity: `(time, "stations[i].p1", value)`.
    pub invalid: Option<(f64, String, f64)>,
}

impl RideResult {
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.columns.iter().find(|(n, _)| n == name).map(|(_, v)| v.as_slice())
    }
}

/// Per-station column names, `{name}_{i}`.
pub const STATION_COLUMNS: [&str; 19] = [
    "road", "wheel", "wheel_travel", "unit_s", "unit_force", "p1", "p2", "p_gas", "tyre_force", "motion_ratio", "stop_force",
    "unit_power", "tyre_power", "stop_power", "road_power", "wheel_force", "unit_velocity", "contact", "unit_mass_error_power",
];
/// Vehicle columns.
pub const VEHICLE_COLUMNS: [&str; 9] =
    ["time", "distance", "hull_heave", "hull_pitch", "hull_heave_acc", "hull_pitch_acc", "seat_acc", "energy_stored", "hull_heave_rate"];
/// The places in [`STATION_COLUMNS`] of what a unit itself reports: `p1`, `p2`, `p_gas`, `unit_power`, `unit_mass_error_power`.
const UNIT_COLUMNS: [usize; 5] = [5, 6, 7, 11, 18];
/// `energy_stored`'s place in [`VEHICLE_COLUMNS`].
const ENERGY_COLUMN: usize = 7;

struct Recorder<'a> {
    sys: &'a VehicleSystem<'a>,
    /// Which columns (in [`column_names`]' order) are recorded; the others are never filled.
    keep: Vec<bool>,
    /// Each unit's own energy at the static state (0 for a linear element).
    unit_energy0: Vec<f64>,
    /// The kept columns' places in [`column_names`]' order.
    kept: Vec<usize>,
    /// Every column's value at the sample being recorded; the kept ones are copied out of it.
    row: Vec<f64>,
    /// The kept columns' values, one row of `kept.len()` a sample, in sample order: a sample
    /// appends its row at once (one store a value, not a push with its checks a column), and
    /// [`Recorder::columns`] hands them over a column each.
    rows: Vec<f64>,
    invalid: Option<(f64, String, f64)>,
    /// Why the ride must end at the step just watched (a chamber emptied).
    halt: Option<String>,
    dy: Vec<f64>,
    evals: Vec<StationEval>,
}

impl Recorder<'_> {
    /// Marks the first instant a unit leaves its model's validity, and (once a unit's chamber or
    /// gas has emptied: docs/vehicle.md section 8.2) why the ride must end here: one pass over
    /// the stations, each unit's travel worked out once.
    fn watch_validity(&mut self, t: f64, y: &[f64]) {
        for (i, st) in self.sys.vehicle.stations.iter().enumerate() {
            if let Suspension::Unit(u) = &st.suspension {
                let e = self.sys.linkage(i, y);
                let o = self.sys.offsets[i] + 2;
                let yu = &y[o..o + u.driven().states()];
                if u.driven().sound(yu, -e.s) {
                    continue;
                }
                if self.invalid.is_none() {
                    if let Some((q, v)) = u.driven().model().invalid_quantity(-e.s, yu) {
                        self.invalid = Some((t, format!("stations[{i}].{q}"), v));
                    }
                }
                if let Some(why) = u.driven().emptied(yu, -e.s) {
                    self.halt = Some(format!("station {i}: {why}"));
                    return;
                }
            }
        }
    }
}

impl Recorder<'_> {
    /// The kept columns, each its values in sample order.
    fn columns(&self) -> Vec<Vec<f64>> {
        let n = self.kept.len();
        let samples = self.rows.len() / n;
        (0..n).map(|j| (0..samples).map(|r| self.rows[r * n + j]).collect()).collect()
    }
}

/// Elastic energy (J) of the stops at `w`.
fn stop_energy(st: &super::Station, w: f64) -> f64 {
    st.bump.stored_energy(w) + st.rebound.stored_energy(w)
}

/// `d/dt` of the stops' elastic energy at `(w, w')`.
fn stop_energy_rate(st: &super::Station, w: f64, wd: f64) -> f64 {
    let b = (w - st.bump.compression).max(0.0);
    let r = (-w - st.rebound.rebound).max(0.0);
    st.bump.stiffness * b * wd - st.rebound.stiffness * r * wd
}

impl Watch<Vec<f64>> for Recorder<'_> {
    fn sample(&mut self, _k: usize, t: f64, y: &Vec<f64>) {
        let sys = self.sys;
        let v = sys.vehicle;
        let evals = &mut self.evals;
        evals.clear();
        sys.evaluate_with(t, y, &mut self.dy, false, |_, e| evals.push(*e));
        let (zb, th, vb, om) = sys.hull(y);
        let (acc, pitch_acc) = if sys.nh == 4 { (self.dy[2], self.dy[3]) } else { (self.dy[1], 0.0) };
        let g = v.gravity;
        let mut energy = 0.5 * v.hull.mass * vb * vb + 0.5 * v.hull.pitch_inertia * om * om + v.hull.mass * g * zb;
        let nv = VEHICLE_COLUMNS.len();
        let nsc = STATION_COLUMNS.len();
        // What a sample need not work out: the energy when `energy_stored` is not kept, a
        // station's own series when none of them is (ride-limit keeps the seat's alone).
        let with_energy = self.keep[ENERGY_COLUMN];
        for (i, (st, e)) in v.stations.iter().zip(self.evals.iter()).enumerate() {
            if !with_energy && !self.keep[nv + i * nsc..nv + (i + 1) * nsc].iter().any(|k| *k) {
                continue;
            }
            let stat = &v.statics.stations[i];
            let o = sys.offsets[i];
            let (zw, vw) = (y[o], y[o + 1]);
            let mu = stat.unsprung_mass;
            energy += 0.5 * mu * vw * vw + mu * g * zw;
            let d0 = stat.tyre_deflection;
            energy += 0.5 * st.tyre_stiffness * (e.deflection.max(0.0).powi(2) - d0 * d0);
            energy += stop_energy(st, e.w);
            // A unit's own numbers only for the energy or a column of them (the pressures, its
            // power loss and mass error): a run asking travels and forces alone skips them.
            let kept = &self.keep[nv + i * nsc..nv + (i + 1) * nsc];
            let unit_wanted = with_energy || UNIT_COLUMNS.iter().any(|k| kept[*k]);
            let (p1, p2, p_gas, unit_power, mass_error) = match &st.suspension {
                Suspension::Unit(_) if !unit_wanted => (f64::NAN, f64::NAN, f64::NAN, f64::NAN, f64::NAN),
                Suspension::Unit(u) => {
                    let n = u.driven().states();
                    let yu = &y[o + 2..o + 2 + n];
                    let us = u.driven().sample(yu, Travel { z: -e.s, zd: -e.sd, zdd: 0.0 });
                    energy += us.stored_energy - self.unit_energy0[i];
                    (us.p1, us.p2, us.p_gas, us.power_loss, us.mass_error_power)
                }
                Suspension::Linear { stiffness, damping, static_force } => {
                    energy += static_force * (e.s - stat.s) + 0.5 * stiffness * (e.s * e.s - stat.s * stat.s);
                    (f64::NAN, f64::NAN, f64::NAN, damping * e.sd * e.sd, 0.0)
                }
            };
            let tyre_power = e.tyre * e.deflection_rate - st.tyre_stiffness * e.deflection.max(0.0) * e.deflection_rate;
            let stop_power = e.stop * e.wd - stop_energy_rate(st, e.w, e.wd);
            let values = [
                e.road.h,
                zw,
                e.w,
                e.s,
                e.tension,
                p1,
                p2,
                p_gas,
                e.tyre,
                e.ratio,
                e.stop,
                unit_power,
                tyre_power,
                stop_power,
                e.tyre * e.road_rate,
                e.wheel_force,
                e.sd,
                if e.contact { 1.0 } else { 0.0 },
                mass_error,
            ];
            self.row[nv + i * nsc..nv + (i + 1) * nsc].copy_from_slice(&values);
        }
        let values = [t, sys.speed * t, zb, th, acc, pitch_acc, acc + v.hull.seat_x * pitch_acc, energy, vb];
        self.row[..nv].copy_from_slice(&values);
        let (row, kept) = (&self.row, &self.kept);
        self.rows.extend(kept.iter().map(|k| row[*k]));
        self.watch_validity(t, y);
    }

    fn step(&mut self, t: f64, y: &Vec<f64>) {
        self.watch_validity(t, y);
    }

    fn halt(&mut self) -> Option<String> {
        self.halt.take()
    }
}

/// The names of a ride's columns for `stations` stations, in the order a result holds them:
/// [`VEHICLE_COLUMNS`], then [`STATION_COLUMNS`] of each station suffixed `_i`.
pub fn column_names(stations: usize) -> Vec<String> {
    let mut names: Vec<String> = VEHICLE_COLUMNS.iter().map(|s| s.to_string()).collect();
    for i in 0..stations {
        names.extend(STATION_COLUMNS.iter().map(|c| format!("{c}_{i}")));
    }
    names
}

/// Which of [`column_names`] `keep` names (`time` always); an unknown name is an error naming it.
pub fn kept_columns(stations: usize, keep: Option<&[String]>) -> Result<Vec<bool>, Error> {
    let names = column_names(stations);
    let Some(keep) = keep else { return Ok(vec![true; names.len()]) };
    let mut out: Vec<bool> = names.iter().map(|n| n == "time").collect();
    for k in keep {
        match names.iter().position(|n| n == k) {
            Some(j) => out[j] = true,
            None => {
                return Err(Error::parameter(
                    "columns",
                    format!("'{k}' is not a column of this ride ({} and, for each of its {stations} stations, {} suffixed _0 to _{})", VEHICLE_COLUMNS.join(", "), STATION_COLUMNS.join(", "), stations.max(1) - 1),
                ))
            }
        }
    }
    Ok(out)
}

/// Drives `vehicle` over `road` at `speed` (m/s) from static equilibrium,
/// sampled at `times` (s, increasing from 0).
pub fn ride(vehicle: &Vehicle, road: &dyn Road, speed: f64, times: &[f64], opts: &RideOptions) -> Result<RideResult, Error> {
    ride_keeping(vehicle, road, speed, times, opts, None)
}

/// [`ride`] recording only the columns `keep` names (all with `None`; `time` always): the
/// others are never stored, so a long run holds only what it keeps.
pub fn ride_keeping(vehicle: &Vehicle, road: &dyn Road, speed: f64, times: &[f64], opts: &RideOptions, keep: Option<&[String]>) -> Result<RideResult, Error> {
    debug_assert_eq!(VEHICLE_COLUMNS[ENERGY_COLUMN], "energy_stored");
    debug_assert_eq!(UNIT_COLUMNS.map(|k| STATION_COLUMNS[k]), ["p1", "p2", "p_gas", "unit_power", "unit_mass_error_power"]);
    let keep = kept_columns(vehicle.stations.len(), keep)?;
    if !(speed.is_finite() && speed > 0.0) {
        return Err(Error::parameter("speed", format!("must be positive, got {speed} m/s")));
    }
    if times.iter().any(|t| !t.is_finite()) || times.windows(2).any(|w| w[1] < w[0]) || times.first().is_some_and(|t| *t < 0.0) {
        return Err(Error::parameter("times", "sample times must be finite, increasing and from 0"));
    }
    for (name, v) in [("rtol", opts.rtol), ("atol", opts.atol)] {
        if !(v.is_finite() && v > 0.0 && v < 1.0) {
            return Err(Error::parameter(name, format!("must lie in (0, 1), got {v}")));
        }
    }
    let sys = VehicleSystem::new(vehicle, road, speed);
    let mut atol = vec![opts.atol; sys.dim];
    for (i, st) in vehicle.stations.iter().enumerate() {
        if let Suspension::Unit(u) = &st.suspension {
            let o = sys.offsets[i] + 2;
            // A unit's states to what moves its pressures by rtol of the charge's (its
            // pressures themselves are held to rtol of their size): the floating piston's
            // travel and speed need no more, and at the default atol they took 2.3 times the steps.
            let tol = u.driven().tolerances(opts.atol.max(opts.rtol), opts.rtol);
            atol[o..o + tol.len()].copy_from_slice(&tol);
        }
    }
    let n = vehicle.stations.len();
    let ncols = VEHICLE_COLUMNS.len() + n * STATION_COLUMNS.len();
    let kept: Vec<usize> = (0..ncols).filter(|k| keep[*k]).collect();
    let rows = Vec::with_capacity(times.len() * kept.len());
    let y0 = sys.initial_state();
    let unit_energy0 = vehicle
        .stations
        .iter()
        .enumerate()
        .map(|(i, st)| match &st.suspension {
            Suspension::Unit(u) => {
                let o = sys.offsets[i] + 2;
                u.driven().stored_energy(&y0[o..o + u.driven().states()], -vehicle.statics.stations[i].s)
            }
            Suspension::Linear { .. } => 0.0,
        })
        .collect();
    debug_assert_eq!(keep.len(), ncols);
    let mut rec = Recorder {
        sys: &sys,
        keep: keep.clone(),
        unit_energy0,
        kept,
        row: vec![f64::NAN; ncols],
        rows,
        invalid: None,
        halt: None,
        dy: vec![0.0; sys.dim],
        evals: Vec::with_capacity(n),
    };
    // A step at most an eighth of the time a wheel takes to cross the road's shortest feature.
    let h_max = road.shortest_feature() / (8.0 * speed);
    let solver = SolverOptions { rtol: opts.rtol, step_budget: opts.step_budget, method: opts.method, h_max, ..SolverOptions::default() };
    let stats = match &opts.implicit {
        None => integrate(&sys, 0.0, sys.initial_state(), &atol, times, &solver, &mut rec)?,
        Some((method, newton)) => integrate_esdirk(&sys, 0.0, sys.initial_state(), &atol, times, &solver, method, newton, &mut rec)?,
    };
    let invalid = rec.invalid.take();
    let names = column_names(n);
    let columns = rec.kept.iter().map(|k| names[*k].clone()).zip(rec.columns()).collect();
    Ok(RideResult { columns, stats, invalid })
}

/// One ride of a batch.
pub struct RideJob<'a> {
    pub road: &'a dyn Road,
    pub speed: f64,
    pub times: Vec<f64>,
}

/// Runs the rides in parallel over the machine's cores; each keeps its own result.
pub fn ride_batch(vehicle: &Vehicle, jobs: &[RideJob<'_>], opts: &RideOptions) -> Vec<Result<RideResult, Error>> {
    ride_batch_keeping(vehicle, jobs, opts, None)
}

/// [`ride_batch`] recording only the columns `keep` names ([`ride_keeping`]).
pub fn ride_batch_keeping(vehicle: &Vehicle, jobs: &[RideJob<'_>], opts: &RideOptions, keep: Option<&[String]>) -> Vec<Result<RideResult, Error>> {
    ride_batch_reporting(vehicle, jobs, opts, keep, &|| {})
}

/// [`ride_batch_keeping`] calling `done` as each ride ends (from the thread that ran it, in
/// the order they end), so that a caller can show a long batch's progress.
pub fn ride_batch_reporting(
    vehicle: &Vehicle,
    jobs: &[RideJob<'_>],
    opts: &RideOptions,
    keep: Option<&[String]>,
    done: &(dyn Fn() + Sync),
) -> Vec<Result<RideResult, Error>> {
    jobs.par_iter()
        .map(|j| {
            let run = ride_keeping(vehicle, j.road, j.speed, &j.times, opts, keep);
            done();
            run
        })
        .collect()
}
