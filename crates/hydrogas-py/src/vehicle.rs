//! The vehicle half of the binding: `CoreVehicle` from a spec dict,
//! `ride` and `ride_batch` (GIL released, rayon over the jobs), `road_profile`.
//! The dicts' layout is the contract in the vehicle interface (docs/vehicle.md).

use crate::{dicts_or_exceptions, run_released, to_py_err};
use hydrogas_core::error::Error;
use hydrogas_core::road::{class_gd0, Iso8608, Measured, Obstacle, Road, Sine};
use hydrogas_core::solver;
use hydrogas_core::unit::AnyUnit;
use hydrogas_core::vehicle::{self, Hull, Mounting, RideJob, RideOptions, RideResult, Station, Stop, Suspension, Vehicle};
use numpy::{IntoPyArray, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::collections::BTreeMap;

type Res<T> = Result<T, Error>;

/// A value of a dict, by key, as the spec's path names it (`stations[1].tyre_stiffness`).
struct Spec<'a, 'py> {
    d: &'a Bound<'py, PyDict>,
    path: String,
}

impl<'py> Spec<'_, 'py> {
    fn key(&self, k: &str) -> String {
        if self.path.is_empty() { k.to_string() } else { format!("{}.{k}", self.path) }
    }
    fn get(&self, k: &str) -> Option<Bound<'py, PyAny>> {
        self.d.get_item(k).ok().flatten().filter(|v| !v.is_none())
    }
    fn f64(&self, k: &str) -> Res<f64> {
        let v = self.get(k).ok_or_else(|| Error::parameter(&self.key(k), "missing"))?;
        v.extract::<f64>().map_err(|_| Error::parameter(&self.key(k), format!("must be a number, got {v}")))
    }
    fn f64_or(&self, k: &str, default: f64) -> Res<f64> {
        if self.get(k).is_some() { self.f64(k) } else { Ok(default) }
    }
    fn opt_f64(&self, k: &str) -> Res<Option<f64>> {
        if self.get(k).is_some() { self.f64(k).map(Some) } else { Ok(None) }
    }
    fn string(&self, k: &str) -> Res<String> {
        let v = self.get(k).ok_or_else(|| Error::parameter(&self.key(k), "missing"))?;
        v.extract::<String>().map_err(|_| Error::parameter(&self.key(k), format!("must be a string, got {v}")))
    }
    fn string_or(&self, k: &str, default: &str) -> Res<String> {
        if self.get(k).is_some() { self.string(k) } else { Ok(default.to_string()) }
    }
    fn vec(&self, k: &str) -> Res<Vec<f64>> {
        let v = self.get(k).ok_or_else(|| Error::parameter(&self.key(k), "missing"))?;
        v.extract::<Vec<f64>>().map_err(|_| Error::parameter(&self.key(k), "must be a list of numbers"))
    }
    fn dict(&self, k: &str) -> Res<Option<Bound<'py, PyDict>>> {
        match self.get(k) {
            None => Ok(None),
            Some(v) => v.downcast_into::<PyDict>().map(Some).map_err(|_| Error::parameter(&self.key(k), "must be a table (dict)")),
        }
    }
}

fn stop(s: &Spec, k: &str) -> Res<Option<Stop>> {
    let Some(d) = s.dict(k)? else { return Ok(None) };
    let t = Spec { d: &d, path: s.key(k) };
    Ok(Some(Stop { travel: t.f64("travel")?, stiffness: t.f64("stiffness")?, damping: t.f64_or("damping", 0.0)? }))
}

fn station(d: &Bound<'_, PyDict>, i: usize) -> Res<Station> {
    let key = format!("stations[{i}]");
    let s = Spec { d, path: key.clone() };
    let sus = s.dict("suspension")?.ok_or_else(|| Error::parameter(&s.key("suspension"), "missing"))?;
    let sp = Spec { d: &sus, path: s.key("suspension") };
    let suspension = match sp.string("kind")?.as_str() {
        "unit" => {
            let values = sp.get("values").ok_or_else(|| Error::parameter(&sp.key("values"), "missing"))?;
            let values: BTreeMap<String, f64> = values.extract().map_err(|_| Error::parameter(&sp.key("values"), "must map dotted keys to numbers (SI)"))?;
            let unit = AnyUnit::build(&values, &sp.string_or("model", "paper")?, &sp.string_or("gas", "polytropic")?).map_err(|e| match e {
                Error::Parameter { key, reason } => Error::parameter(&sp.key(&key), reason),
                other => other,
            })?;
            Suspension::Unit(unit)
        }
        "linear" => Suspension::Linear { stiffness: sp.f64("stiffness")?, damping: sp.f64_or("damping", 0.0)?, static_force: sp.f64("static_force")? },
        other => return Err(Error::parameter(&sp.key("kind"), format!("unknown suspension '{other}' (known: unit, linear)"))),
    };
    let mounting = match s.dict("mounting")? {
        None => Mounting::Direct,
        Some(m) => {
            let mp = Spec { d: &m, path: s.key("mounting") };
            match mp.string("kind")?.as_str() {
                "direct" => Mounting::Direct,
                "trailing_arm" => {
                    let hp = mp.vec("unit_hull_point")?;
                    if hp.len() != 2 {
                        return Err(Error::parameter(&mp.key("unit_hull_point"), "must be [x, z] (m)"));
                    }
                    Mounting::TrailingArm { arm_length: mp.f64("arm_length")?, arm_angle: mp.f64("arm_angle")?, hull_point: [hp[0], hp[1]], arm_point: mp.f64("unit_arm_point")? }
                }
                other => return Err(Error::parameter(&mp.key("kind"), format!("unknown mounting '{other}' (known: direct, trailing_arm)"))),
            }
        }
    };
    Station::new(
        &key,
        s.string_or("name", &format!("station {i}"))?,
        s.f64("x")?,
        suspension,
        mounting,
        s.f64("wheel_mass")?,
        s.f64("tyre_stiffness")?,
        s.f64_or("tyre_damping", 0.0)?,
        stop(&s, "bump_stop")?,
        stop(&s, "rebound_stop")?,
    )?
    .with_contact_length(&key, s.f64_or("tyre_contact_length", 0.0)?)
}

fn vehicle_from(d: &Bound<'_, PyDict>) -> Res<Vehicle> {
    let s = Spec { d, path: String::new() };
    let hull = s.dict("hull")?.ok_or_else(|| Error::parameter("hull", "missing"))?;
    let h = Spec { d: &hull, path: "hull".into() };
    let hull = Hull { mass: h.f64("mass")?, pitch_inertia: h.f64_or("pitch_inertia", 0.0)?, seat_x: h.f64_or("seat_x", 0.0)? };
    let list = s.get("stations").ok_or_else(|| Error::parameter("stations", "missing"))?;
    let list = list.downcast_into::<PyList>().map_err(|_| Error::parameter("stations", "must be a list of tables"))?;
    let mut stations = Vec::new();
    for (i, item) in list.iter().enumerate() {
        let d = item.downcast_into::<PyDict>().map_err(|_| Error::parameter(&format!("stations[{i}]"), "must be a table (dict)"))?;
        stations.push(station(&d, i)?);
    }
    Vehicle::new(s.string_or("name", "vehicle")?, s.f64_or("gravity", 9.81)?, hull, stations)
}

/// A road from its spec; `length` (m) the ISO road's when the spec gives none.
pub(crate) fn road_from(d: &Bound<'_, PyDict>, length: f64) -> Res<Box<dyn Road>> {
    let s = Spec { d, path: "road".into() };
    let kind = s.string("kind")?;
    Ok(match kind.as_str() {
        "sine" => Box::new(Sine::new(s.f64("amplitude")?, s.f64("wavelength")?)?),
        "iso8608" => {
            let gd0 = match (s.get("class"), s.get("gd0")) {
                (Some(_), Some(_)) => return Err(Error::parameter("road.class", "give class or gd0, not both")),
                (Some(_), None) => class_gd0(&s.string("class")?)?,
                (None, Some(_)) => s.f64("gd0")?,
                (None, None) => return Err(Error::parameter("road.class", "missing (or road.gd0)")),
            };
            let seed = match s.get("seed") {
                None => 0,
                Some(v) => v.extract::<u64>().map_err(|_| Error::parameter("road.seed", format!("must be a whole number from 0, got {v}")))?,
            };
            Box::new(Iso8608::new(gd0, s.f64_or("n_min", 0.011)?, s.f64_or("n_max", 2.83)?, seed, s.f64_or("length", length)?)?)
        }
        "bump" | "pothole" | "ramp" | "step" => Box::new(Obstacle::new(&kind, s.f64("height")?, s.opt_f64("length")?, s.f64_or("start", 0.0)?)?),
        "profile" => Box::new(Measured::new(s.vec("distance")?, s.vec("elevation")?)?),
        other => return Err(Error::parameter("road.kind", format!("unknown road '{other}' (known: sine, iso8608, bump, pothole, step, ramp, profile)"))),
    })
}

/// A vehicle built from its spec dict (SI units) and settled to static equilibrium.
#[pyclass(module = "hydrogas._core", frozen)]
pub struct CoreVehicle {
    pub(crate) vehicle: Vehicle,
}

#[pymethods]
impl CoreVehicle {
    #[new]
    fn new(py: Python<'_>, spec: &Bound<'_, PyDict>) -> PyResult<Self> {
        vehicle_from(spec).map(|vehicle| CoreVehicle { vehicle }).map_err(|e| to_py_err(py, e))
    }

    /// The static equilibrium: hull heave and pitch from the reference position
    /// (every element at s = 0, tyres touching), and each station's state.
    fn static_state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let st = &self.vehicle.statics;
        let d = PyDict::new(py);
        d.set_item("hull_heave", st.heave)?;
        d.set_item("hull_pitch", st.pitch)?;
        d.set_item("iterations", st.iterations)?;
        let stations = PyList::empty(py);
        for s in &st.stations {
            let e = PyDict::new(py);
            e.set_item("unit_s", s.s)?;
            e.set_item("unit_force", s.force)?;
            e.set_item("wheel_travel", 0.0)?;
            e.set_item("reference_travel", s.travel)?;
            e.set_item("wheel_force", s.wheel_force)?;
            e.set_item("tyre_force", s.tyre_force)?;
            e.set_item("tyre_deflection", s.tyre_deflection)?;
            e.set_item("motion_ratio", s.motion_ratio)?;
            e.set_item("unsprung_mass", s.unsprung_mass)?;
            e.set_item("unit_state", s.unit_state.clone())?;
            stations.append(e)?;
        }
        d.set_item("stations", stations)?;
        Ok(d)
    }

    /// Number of stations.
    fn __len__(&self) -> usize {
        self.vehicle.stations.len()
    }

    /// The front station's position (m ahead of the CG) and each station's.
    fn positions(&self) -> Vec<f64> {
        self.vehicle.stations.iter().map(|s| s.x).collect()
    }
}

fn ride_options(rtol: Option<f64>, atol: Option<f64>, step_budget: Option<usize>, method: Option<&str>) -> PyResult<RideOptions> {
    let d = RideOptions::default();
    let Some(method) = method else {
        return Ok(RideOptions { rtol: rtol.unwrap_or(d.rtol), atol: atol.unwrap_or(d.atol), step_budget: step_budget.unwrap_or(d.step_budget), ..d });
    };
    let m = solver::method_named(method).ok_or_else(|| {
        let known: Vec<String> = solver::METHODS.iter().map(|m| m.name.to_lowercase()).collect();
        pyo3::exceptions::PyValueError::new_err(format!("method: unknown integrator {method:?}; known: {}", known.join(", ")))
    })?;
    Ok(RideOptions { rtol: rtol.unwrap_or(d.rtol), atol: atol.unwrap_or(d.atol), step_budget: step_budget.unwrap_or(d.step_budget), method: m, ..d })
}

/// The road length a ride needs when the spec gives none: the front's travel, the wheelbase and 10 m.
fn needed_length(v: &Vehicle, speed: f64, times: &[f64]) -> f64 {
    let base = v.stations.iter().map(|s| s.x).fold(f64::NEG_INFINITY, f64::max) - v.stations.iter().map(|s| s.x).fold(f64::INFINITY, f64::min);
    (speed.abs() * times.last().copied().unwrap_or(0.0)).max(1.0) + base + 10.0
}

fn result_to_dict<'py>(py: Python<'py>, r: RideResult) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, values) in r.columns {
        d.set_item(name, values.into_pyarray(py))?;
    }
    let meta = PyDict::new(py);
    meta.set_item("valid", r.invalid.is_none())?;
    match &r.invalid {
        Some((t, what, value)) => {
            meta.set_item("invalid_reason", format!("{what} = {value:.6e} at t = {t:.6} s"))?;
            meta.set_item("invalid", (*t, what.clone(), *value))?;
        }
        None => {
            meta.set_item("invalid_reason", py.None())?;
            meta.set_item("invalid", py.None())?;
        }
    }
    let s = r.stats;
    let stats = PyDict::new(py);
    stats.set_item("accepted_steps", s.accepted_steps)?;
    stats.set_item("rejected_steps", s.rejected_steps)?;
    stats.set_item("rhs_evals", s.rhs_evals)?;
    stats.set_item("jacobian_evals", s.jacobian_evals)?;
    meta.set_item("stats", stats)?;
    d.set_item("meta", meta)?;
    Ok(d)
}

/// Drives `vehicle` over `road` (a spec dict) at `speed` (m/s), sampled at
/// `times` (s, from 0): a dict of columns (arrays) and "meta"; `columns` the
/// full names of the columns to record (all by default; `time` always).
#[pyfunction]
#[pyo3(signature = (vehicle, road, speed, times, rtol=None, atol=None, method=None, step_budget=None, columns=None))]
#[allow(clippy::too_many_arguments)]
pub fn ride<'py>(
    py: Python<'py>,
    vehicle: &CoreVehicle,
    road: &Bound<'py, PyDict>,
    speed: f64,
    times: PyReadonlyArray1<'py, f64>,
    rtol: Option<f64>,
    atol: Option<f64>,
    method: Option<&str>,
    step_budget: Option<usize>,
    columns: Option<Vec<String>>,
) -> PyResult<Bound<'py, PyDict>> {
    let opts = ride_options(rtol, atol, step_budget, method)?;
    let times = times.as_slice()?.to_vec();
    let road = road_from(road, needed_length(&vehicle.vehicle, speed, &times)).map_err(|e| to_py_err(py, e))?;
    let v = &vehicle.vehicle;
    let keep = columns.as_deref();
    let result = run_released(py, || vehicle::ride_keeping(v, road.as_ref(), speed, &times, &opts, keep))?;
    result_to_dict(py, result.map_err(|e| to_py_err(py, e))?)
}

/// Many rides of one vehicle in parallel over the cores: `jobs` a list of
/// `(road, speed, times)`; a list of result dicts, or of the exception each failed job raised.
/// `progress`, a callable, is called with no arguments as each ride ends.
#[pyfunction]
#[pyo3(signature = (vehicle, jobs, rtol=None, atol=None, method=None, step_budget=None, columns=None, progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn ride_batch<'py>(
    py: Python<'py>,
    vehicle: &CoreVehicle,
    jobs: Vec<(Bound<'py, PyDict>, f64, PyReadonlyArray1<'py, f64>)>,
    rtol: Option<f64>,
    atol: Option<f64>,
    method: Option<&str>,
    step_budget: Option<usize>,
    columns: Option<Vec<String>>,
    progress: Option<PyObject>,
) -> PyResult<Vec<PyObject>> {
    let opts = ride_options(rtol, atol, step_budget, method)?;
    let v = &vehicle.vehicle;
    // The callback takes the GIL for a moment as a ride ends; what it raises cannot stop the
    // other rides, so it is dropped (a progress bar's failure is not the batch's).
    let done = || {
        if let Some(cb) = &progress {
            Python::with_gil(|py| {
                let _ = cb.call0(py);
            });
        }
    };
    let mut built: Vec<Res<(Box<dyn Road>, f64, Vec<f64>)>> = Vec::new();
    for (road, speed, times) in &jobs {
        let times = times.as_slice()?.to_vec();
        built.push(road_from(road, needed_length(v, *speed, &times)).map(|r| (r, *speed, times)));
    }
    let results = run_released(py, || {
        let ok: Vec<RideJob> = built.iter().filter_map(|b| b.as_ref().ok()).map(|(r, s, t)| RideJob { road: r.as_ref(), speed: *s, times: t.clone() }).collect();
        let mut runs = vehicle::ride_batch_reporting(v, &ok, &opts, columns.as_deref(), &done).into_iter();
        built.iter().map(|b| match b {
            Ok(_) => runs.next().expect("one run a job"),
            Err(e) => Err(e.clone()),
        }).collect::<Vec<_>>()
    })?;
    dicts_or_exceptions(py, results, result_to_dict)
}

/// The road of `road` (a spec dict) at `distance` (m): a dict of h, slope, curvature.
#[pyfunction]
pub fn road_profile<'py>(py: Python<'py>, road: &Bound<'py, PyDict>, distance: PyReadonlyArray1<'py, f64>) -> PyResult<Bound<'py, PyDict>> {
    let d = distance.as_slice()?.to_vec();
    let length = d.iter().copied().fold(1.0, f64::max) + 1.0;
    let road = road_from(road, length).map_err(|e| to_py_err(py, e))?;
    let (mut h, mut s, mut c) = (Vec::with_capacity(d.len()), Vec::with_capacity(d.len()), Vec::with_capacity(d.len()));
    for x in &d {
        let p = road.at(*x);
        h.push(p.h);
        s.push(p.slope);
        c.push(p.curvature);
    }
    let out = PyDict::new(py);
    out.set_item("h", h.into_pyarray(py))?;
    out.set_item("slope", s.into_pyarray(py))?;
    out.set_item("curvature", c.into_pyarray(py))?;
    Ok(out)
}
