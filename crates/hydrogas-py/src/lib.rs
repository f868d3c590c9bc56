//! The Python binding of hydrogas-core: every `#[pyclass]` and the mapping
//! of the core's errors onto `hydrogas.errors`. Whole runs and batches
//! release the GIL; a panic comes back as an exception, never a crash.

use hydrogas_core::error::Error;
use hydrogas_core::excitation::{Excitation, Sine, Step, Tabulated, Triangle};
use hydrogas_core::params::{EXTENDED_PARAMETERS, GAS_PARAMETERS, PAPER_PARAMETERS, VALVE_PARAMETERS};
use hydrogas_core::simulate::{self, Job, RunOptions, Trace};
use hydrogas_core::solver;
use hydrogas_core::unit::{AnyUnit, Model};
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::collections::BTreeMap;
use std::panic::{catch_unwind, AssertUnwindSafe};

mod vehicle;

/// Raises `hydrogas.errors.<name>(message, *extra)`.
fn raise(py: Python<'_>, name: &str, message: String, extra: Vec<PyObject>) -> PyErr {
    let build = || -> PyResult<PyErr> {
        let class = py.import("hydrogas.errors")?.getattr(name)?;
        let mut args: Vec<PyObject> = vec![message.clone().into_pyobject(py)?.into_any().unbind()];
        args.extend(extra);
        let instance = class.call1(pyo3::types::PyTuple::new(py, args)?)?;
        Ok(PyErr::from_value(instance))
    };
    build().unwrap_or_else(|e| e)
}

pub(crate) fn to_py_err(py: Python<'_>, err: Error) -> PyErr {
    let message = err.to_string();
    match err {
        Error::Parameter { key, .. } => raise(py, "ParameterError", message, vec![key.into_pyobject(py).unwrap().into_any().unbind()]),
        Error::Excitation { .. } => raise(py, "ExcitationError", message, vec![]),
        Error::Solver(f) => {
            let time = f.time.into_pyobject(py).unwrap().into_any().unbind();
            let state = PyList::new(py, f.state).unwrap().into_any().unbind();
            raise(py, "SolverError", message, vec![time, state])
        }
        Error::Resource { .. } => pyo3::exceptions::PyMemoryError::new_err(message),
    }
}

/// A copy of a NumPy array's values (`what` names it in the error), allocated
/// without aborting when memory runs out: a `MemoryError` of one line instead.
fn copy_in(py: Python<'_>, array: &PyReadonlyArray1<'_, f64>, what: &str) -> PyResult<Vec<f64>> {
    let values = array.as_slice()?;
    let mut out = hydrogas_core::error::try_vec(values.len(), what).map_err(|e| to_py_err(py, e))?;
    out.extend_from_slice(values);
    Ok(out)
}

/// `f(0), ..., f(n - 1)`, into a vector allocated without aborting when memory runs out.
fn try_fill(n: usize, what: &str, f: impl FnMut(usize) -> f64) -> Result<Vec<f64>, Error> {
    let mut out = hydrogas_core::error::try_vec(n, what)?;
    out.extend((0..n).map(f));
    Ok(out)
}

/// A sine's sample times, allocated without aborting when memory runs out.
fn sine_times(sine: &Sine, cycles: usize, points_per_cycle: usize) -> Result<Vec<f64>, Error> {
    let n = cycles.checked_mul(points_per_cycle).and_then(|n| n.checked_add(1)).ok_or_else(|| Error::excitation("too many samples"))?;
    let dt = sine.period() / points_per_cycle as f64;
    let mut times = hydrogas_core::error::try_vec(n, "the sample times")?;
    times.extend((0..n).map(|k| k as f64 * dt));
    Ok(times)
}

/// The first sample index kept when only the last `keep_cycles` cycles are recorded.
fn record_from(cycles: usize, points_per_cycle: usize, keep_cycles: Option<usize>) -> usize {
    keep_cycles.map_or(0, |k| cycles.saturating_sub(k) * points_per_cycle)
}

/// Runs `work` without the GIL and turns a panic into a `HydrogasError`.
pub(crate) fn run_released<T: Send>(py: Python<'_>, work: impl FnOnce() -> T + Send) -> PyResult<T> {
    py.allow_threads(|| catch_unwind(AssertUnwindSafe(work))).map_err(|panic| {
        let what = panic
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_else(|| "unknown panic".into());
        raise(py, "HydrogasError", format!("internal error in the core: {what}"), vec![])
    })
}

/// A unit built from SI values under docs/physics.md's dotted keys, of model
/// "paper" or "extended".
#[pyclass(module = "hydrogas._core", frozen)]
struct CoreUnit {
    unit: AnyUnit,
}

impl CoreUnit {
    fn model(&self) -> &dyn Model {
        self.unit.model()
    }
}

#[pymethods]
impl CoreUnit {
    #[new]
    #[pyo3(signature = (values, model="paper", gas="polytropic"))]
    fn new(py: Python<'_>, values: BTreeMap<String, f64>, model: &str, gas: &str) -> PyResult<Self> {
        let unit = AnyUnit::build(&values, model, gas);
        Ok(CoreUnit { unit: unit.map_err(|e| to_py_err(py, e))? })
    }

    /// The thermal gas keys as the unit holds them, defaults filled in (empty for the polytropic gas).
    fn gas_values(&self) -> BTreeMap<&'static str, f64> {
        use hydrogas_core::components::{gas::Charge, thermal_gas::Equation};
        let mut values = BTreeMap::new();
        if let Charge::Thermal { gas, temperature, .. } = self.unit.charge() {
            values.insert("gas.temperature", *temperature);
            values.insert("gas.wall_temperature", gas.wall_temperature);
            values.insert("gas.time_constant", gas.time_constant);
            if let Equation::Ideal { gamma } = gas.equation {
                values.insert("gas.heat_capacity_ratio", gamma);
            }
        }
        values
    }

    /// `(s_min, s_max)`: the travel (m, extension positive) before a chamber or the gas empties.
    fn stroke(&self) -> (f64, f64) {
        self.model().stroke()
    }

    /// Oil pressure at the static position (Pa).
    fn static_pressure(&self) -> f64 {
        self.model().static_pressure()
    }

    /// Force (N) of the unit held still at each displacement (m).
    fn static_force<'py>(&self, py: Python<'py>, displacement: PyReadonlyArray1<'py, f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let s = copy_in(py, &displacement, "the displacements")?;
        let force = run_released(py, || try_fill(s.len(), "the static forces", |i| self.model().static_force(s[i])))?;
        Ok(force.map_err(|e| to_py_err(py, e))?.into_pyarray(py))
    }

    /// Checks a motion of the core's (`motion_from`) against the unit, computing nothing.
    fn check_motion(&self, py: Python<'_>, kind: &str, params: Vec<f64>) -> PyResult<()> {
        let motion = motion_from(kind, &params).map_err(|e| to_py_err(py, e))?;
        motion.validate().and_then(|_| self.model().check_travel(motion.as_ref())).map_err(|e| to_py_err(py, e))
    }

    /// Checks a sine against the unit, computing nothing.
    fn check_sine(&self, py: Python<'_>, frequency: f64, amplitude: f64) -> PyResult<()> {
        let sine = Sine { frequency, amplitude };
        sine.validate().and_then(|_| self.model().check_travel(&sine)).map_err(|e| to_py_err(py, e))
    }
}

fn trace_to_dict<'py>(py: Python<'py>, trace: Trace) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let columns = [
        ("time", trace.time),
        ("displacement", trace.displacement),
        ("velocity", trace.velocity),
        ("force", trace.force),
        ("damping_force", trace.damping_force),
        ("p1", trace.p1),
        ("p2", trace.p2),
        ("p_gas", trace.p_gas),
        ("x_float", trace.x_float),
        ("v_float", trace.v_float),
        ("flow", trace.flow),
        ("power_loss", trace.power_loss),
    ];
    for (name, values) in columns {
        d.set_item(name, values.into_pyarray(py))?;
    }
    if !trace.gas_temperature.is_empty() {
        d.set_item("gas_temperature", trace.gas_temperature.into_pyarray(py))?;
    }
    match &trace.invalid {
        Some(bad) => d.set_item("invalid", (bad.time, bad.quantity, bad.value, bad.lowest_time, bad.lowest))?,
        None => d.set_item("invalid", py.None())?,
    }
    let [(t1, p1), (t2, p2)] = trace.lowest_pressures;
    d.set_item("lowest_pressures", ((t1, p1), (t2, p2)))?;
    let s = trace.stats;
    let stats = PyDict::new(py);
    stats.set_item("accepted_steps", s.accepted_steps)?;
    stats.set_item("rejected_steps", s.rejected_steps)?;
    stats.set_item("rhs_evals", s.rhs_evals)?;
    stats.set_item("jacobian_evals", s.jacobian_evals)?;
    stats.set_item("decompositions", s.decompositions)?;
    stats.set_item("linear_solves", s.linear_solves)?;
    d.set_item("stats", stats)?;
    Ok(d)
}

fn run_options(rtol: f64, atol: Option<f64>, step_budget: usize, method: &str) -> PyResult<RunOptions> {
    let method = solver::method_named(method).ok_or_else(|| {
        let known: Vec<String> = solver::METHODS.iter().map(|m| m.name.to_lowercase()).collect();
        pyo3::exceptions::PyValueError::new_err(format!("method: unknown integrator {method:?}; known: {}", known.join(", ")))
    })?;
    Ok(RunOptions { rtol, atol: atol.unwrap_or(simulate::DEFAULT_ATOL), step_budget, method })
}

/// The integrators a run may name, the default first.
#[pyfunction]
fn solver_methods() -> Vec<String> {
    solver::METHODS.iter().map(|m| m.name.to_lowercase()).collect()
}

/// Runs one sine of `cycles` periods sampled `points_per_cycle` times a period;
/// returns the traces as a dict of arrays (plus `stats`).
#[pyfunction]
#[pyo3(signature = (unit, frequency, amplitude, cycles, points_per_cycle, rtol, atol=None, step_budget=2_000_000, method="rodas4p", keep_cycles=None))]
#[allow(clippy::too_many_arguments)]
fn simulate_sine<'py>(
    py: Python<'py>,
    unit: &CoreUnit,
    frequency: f64,
    amplitude: f64,
    cycles: usize,
    points_per_cycle: usize,
    rtol: f64,
    atol: Option<f64>,
    step_budget: usize,
    method: &str,
    keep_cycles: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let sine = Sine { frequency, amplitude };
    let opts = run_options(rtol, atol, step_budget, method)?;
    let from = record_from(cycles, points_per_cycle, keep_cycles);
    let result = run_released(py, || {
        sine.validate()?;
        simulate::simulate_recording(unit.model(), &sine, &sine_times(&sine, cycles, points_per_cycle)?, &opts, from)
    })?;
    trace_to_dict(py, result.map_err(|e| to_py_err(py, e))?)
}

/// The core's motion `kind` from its numbers: "triangle" `(peak_velocity, amplitude, rounding)`,
/// "step" `(height, rise_time, delay)`, "sine" `(frequency, amplitude)`.
fn motion_from(kind: &str, params: &[f64]) -> Result<Box<dyn Excitation>, Error> {
    let want = |n: usize| -> Result<(), Error> {
        if params.len() == n {
            Ok(())
        } else {
            Err(Error::excitation(format!("a {kind} takes {n} numbers, got {}", params.len())))
        }
    };
    let motion: Box<dyn Excitation> = match kind {
        "triangle" => {
            want(3)?;
            Box::new(Triangle { peak_velocity: params[0], amplitude: params[1], rounding: params[2] })
        }
        "step" => {
            want(3)?;
            Box::new(Step { height: params[0], rise_time: params[1], delay: params[2] })
        }
        "sine" => {
            want(2)?;
            Box::new(Sine { frequency: params[0], amplitude: params[1] })
        }
        other => return Err(Error::excitation(format!("unknown motion '{other}' (known: sine, triangle, step)"))),
    };
    motion.validate()?;
    Ok(motion)
}

/// Runs one of the core's motions (`motion_from`) and samples it at `sample_times` (from 0).
#[pyfunction]
#[pyo3(signature = (unit, kind, params, sample_times, rtol, atol=None, step_budget=2_000_000, method="rodas4p"))]
#[allow(clippy::too_many_arguments)]
fn simulate_motion<'py>(
    py: Python<'py>,
    unit: &CoreUnit,
    kind: &str,
    params: Vec<f64>,
    sample_times: PyReadonlyArray1<'py, f64>,
    rtol: f64,
    atol: Option<f64>,
    step_budget: usize,
    method: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let times = copy_in(py, &sample_times, "the sample times")?;
    let opts = run_options(rtol, atol, step_budget, method)?;
    let motion = motion_from(kind, &params).map_err(|e| to_py_err(py, e))?;
    let result = run_released(py, || simulate::simulate(unit.model(), motion.as_ref(), &times, &opts))?;
    trace_to_dict(py, result.map_err(|e| to_py_err(py, e))?)
}

/// Runs a tabulated displacement `(time, displacement)` and samples it at `sample_times`.
#[pyfunction]
#[pyo3(signature = (unit, time, displacement, sample_times, rtol, atol=None, step_budget=2_000_000, method="rodas4p"))]
#[allow(clippy::too_many_arguments)]
fn simulate_table<'py>(
    py: Python<'py>,
    unit: &CoreUnit,
    time: PyReadonlyArray1<'py, f64>,
    displacement: PyReadonlyArray1<'py, f64>,
    sample_times: PyReadonlyArray1<'py, f64>,
    rtol: f64,
    atol: Option<f64>,
    step_budget: usize,
    method: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let (t, s, times) = (copy_in(py, &time, "the table's times")?, copy_in(py, &displacement, "the table's displacements")?, copy_in(py, &sample_times, "the sample times")?);
    let opts = run_options(rtol, atol, step_budget, method)?;
    let result = run_released(py, || {
        let table = Tabulated::new(t, s)?;
        let (t0, t1) = table.span();
        if times.first().is_some_and(|x| *x < t0) || times.last().is_some_and(|x| *x > t1) {
            return Err(Error::excitation(format!("sample times must lie within the table's {t0} s to {t1} s")));
        }
        unit.model().check_travel(&table)?;
        simulate::simulate(unit.model(), &table, &times, &opts)
    })?;
    trace_to_dict(py, result.map_err(|e| to_py_err(py, e))?)
}

/// The gas charge alone under the rod's sine `s = A sin(2 pi f t)` (its volume
/// `V_o + A_r s`), with heat transfer through `time_constant` (s; infinite for
/// none), an ideal gas of ratio `gamma` or (`gamma` None) real nitrogen: a
/// dict of time, displacement, force (`-P A_r`), pressure, temperature.
#[pyfunction]
#[pyo3(signature = (pressure, volume, rod_area, gamma, time_constant, temperature, frequency, amplitude, cycles, points_per_cycle, rtol=1e-9, atol=None, step_budget=2_000_000, method="rodas4p"))]
#[allow(clippy::too_many_arguments)]
fn gas_loop<'py>(
    py: Python<'py>,
    pressure: f64,
    volume: f64,
    rod_area: f64,
    gamma: Option<f64>,
    time_constant: f64,
    temperature: f64,
    frequency: f64,
    amplitude: f64,
    cycles: usize,
    points_per_cycle: usize,
    rtol: f64,
    atol: Option<f64>,
    step_budget: usize,
    method: &str,
) -> PyResult<Bound<'py, PyDict>> {
    use hydrogas_core::components::thermal_gas::{Equation, GasUnderVolume, ThermalGas};
    let run = run_options(rtol, atol.or(Some(rtol)), step_budget, method)?;
    use hydrogas_core::solver::{samples, solve, SolverOptions};
    let checks = [("gas.pressure", pressure), ("gas.volume", volume), ("piston.rod_area", rod_area), ("temperature", temperature), ("frequency", frequency)];
    if let Some((key, v)) = checks.iter().find(|(_, v)| !(v.is_finite() && *v > 0.0)) {
        return Err(to_py_err(py, Error::parameter(key, format!("must be positive and finite, got {v}"))));
    }
    let equation = match gamma {
        Some(gamma) if !(gamma > 1.0 && gamma.is_finite()) => {
            return Err(to_py_err(py, Error::parameter("gamma", format!("the heat capacity ratio must exceed 1, got {gamma}"))));
        }
        Some(gamma) => Equation::Ideal { gamma },
        None => Equation::Nitrogen,
    };
    if !(time_constant > 0.0) {
        return Err(to_py_err(py, Error::parameter("time_constant", format!("must be positive, got {time_constant} s"))));
    }
    if !(amplitude >= 0.0 && rod_area * amplitude < volume) {
        return Err(to_py_err(py, Error::excitation(format!("amplitude {amplitude} m would empty the gas volume"))));
    }
    let gas = ThermalGas::charged(equation, pressure, volume, temperature, temperature, time_constant)
        .ok_or_else(|| to_py_err(py, Error::parameter("gas.pressure", format!("no nitrogen density at {pressure} Pa and {temperature} K"))))?;
    let omega = 2.0 * std::f64::consts::PI * frequency;
    let sine = Sine { frequency, amplitude };
    let times = sine_times(&sine, cycles, points_per_cycle).map_err(|e| to_py_err(py, e))?;
    let out = run_released(py, || {
        let sys = GasUnderVolume {
            gas,
            volume: |t: f64| {
                let (s, c) = (omega * t).sin_cos();
                (volume + rod_area * amplitude * s, rod_area * amplitude * omega * c, -rod_area * amplitude * omega * omega * s)
            },
        };
        let mut cols: [Vec<f64>; 5] = Default::default();
        for c in cols.iter_mut() {
            *c = hydrogas_core::error::try_vec(times.len(), "the gas loop's traces")?;
        }
        let opts = SolverOptions { rtol: run.rtol, step_budget: run.step_budget, method: run.method, ..Default::default() };
        let result = solve(&sys, 0.0, [temperature], &[run.atol * temperature], &times, &opts, samples(|_, t, y: &[f64; 1]| {
            let s = amplitude * (omega * t).sin();
            let p = gas.pressure(y[0], volume + rod_area * s);
            for (c, v) in cols.iter_mut().zip([t, s, -p * rod_area, p, y[0]]) {
                c.push(v);
            }
        }));
        result.map(|_| cols).map_err(Error::from)
    })?;
    let cols = out.map_err(|e| to_py_err(py, e))?;
    let d = PyDict::new(py);
    for (name, values) in ["time", "displacement", "force", "pressure", "temperature"].into_iter().zip(cols) {
        d.set_item(name, values.into_pyarray(py))?;
    }
    Ok(d)
}

/// Runs many sines in parallel over the cores; a list of dicts, or of the
/// exception each failed point raised.
#[pyfunction]
#[pyo3(signature = (unit, sines, cycles, points_per_cycle, rtol, atol=None, step_budget=2_000_000, method="rodas4p", keep_cycles=None))]
#[allow(clippy::too_many_arguments)]
fn simulate_sine_batch<'py>(
    py: Python<'py>,
    unit: &CoreUnit,
    sines: Vec<(f64, f64)>,
    cycles: usize,
    points_per_cycle: usize,
    rtol: f64,
    atol: Option<f64>,
    step_budget: usize,
    method: &str,
    keep_cycles: Option<usize>,
) -> PyResult<Vec<PyObject>> {
    let opts = run_options(rtol, atol, step_budget, method)?;
    let sines: Vec<Sine> = sines.into_iter().map(|(frequency, amplitude)| Sine { frequency, amplitude }).collect();
    let results = run_released(py, || {
        let mut checked: Vec<Result<(), Error>> = sines.iter().map(|s| s.validate()).collect();
        let mut jobs: Vec<Job> = Vec::with_capacity(sines.len());
        for (s, c) in sines.iter().zip(checked.iter_mut()) {
            let times = checked_sine_times(s, c, cycles, points_per_cycle);
            jobs.push(Job { excitation: s as &dyn Excitation, times });
        }
        let from = record_from(cycles, points_per_cycle, keep_cycles);
        let runs = simulate::simulate_batch_recording(unit.model(), &jobs, &opts, from);
        checked.into_iter().zip(runs).map(|(c, r)| c.and(r)).collect::<Vec<_>>()
    })?;
    dicts_or_exceptions(py, results, trace_to_dict)
}

/// The sample times of sine `s` whose check is `c`: none where the sine was
/// refused, and none where its times cannot be laid out (`c` then holds why).
fn checked_sine_times(s: &Sine, c: &mut Result<(), Error>, cycles: usize, points_per_cycle: usize) -> Vec<f64> {
    match c {
        Ok(()) => sine_times(s, cycles, points_per_cycle).unwrap_or_else(|e| {
            *c = Err(e);
            vec![]
        }),
        Err(_) => vec![],
    }
}

/// The runs of a batch for Python: each run's dict (by `to_dict`), or the
/// exception a failed run raised (returned, not raised).
pub(crate) fn dicts_or_exceptions<'py, T>(py: Python<'py>, results: Vec<Result<T, Error>>, to_dict: impl Fn(Python<'py>, T) -> PyResult<Bound<'py, PyDict>>) -> PyResult<Vec<PyObject>> {
    results
        .into_iter()
        .map(|r| match r {
            Ok(v) => Ok(to_dict(py, v)?.into_any().unbind()),
            Err(e) => Ok(to_py_err(py, e).into_value(py).into_any()),
        })
        .collect()
}

/// Runs sine `i` on unit `i` for every `i`, in parallel over the cores (one
/// batch of many units: a sweep's chunk of designs); a list of dicts, or of the
/// exception each failed run raised.
#[pyfunction]
#[pyo3(signature = (units, sines, cycles, points_per_cycle, rtol, atol=None, step_budget=2_000_000, method="rodas4p", keep_cycles=None))]
#[allow(clippy::too_many_arguments)]
fn simulate_units_batch<'py>(
    py: Python<'py>,
    units: Vec<Py<CoreUnit>>,
    sines: Vec<(f64, f64)>,
    cycles: usize,
    points_per_cycle: usize,
    rtol: f64,
    atol: Option<f64>,
    step_budget: usize,
    method: &str,
    keep_cycles: Option<usize>,
) -> PyResult<Vec<PyObject>> {
    if units.len() != sines.len() {
        return Err(pyo3::exceptions::PyValueError::new_err("units and sines must have one length"));
    }
    let opts = run_options(rtol, atol, step_budget, method)?;
    let models: Vec<&CoreUnit> = units.iter().map(|u| u.get()).collect();
    let sines: Vec<Sine> = sines.into_iter().map(|(frequency, amplitude)| Sine { frequency, amplitude }).collect();
    let results = run_released(py, || {
        let mut checked: Vec<Result<(), Error>> = sines.iter().map(|s| s.validate()).collect();
        let mut jobs: Vec<(&dyn Model, Job)> = Vec::with_capacity(sines.len());
        for ((u, s), c) in models.iter().zip(&sines).zip(checked.iter_mut()) {
            let times = checked_sine_times(s, c, cycles, points_per_cycle);
            jobs.push((u.model(), Job { excitation: s as &dyn Excitation, times }));
        }
        let from = record_from(cycles, points_per_cycle, keep_cycles);
        let runs = simulate::simulate_units_batch(&jobs, &opts, from);
        checked.into_iter().zip(runs).map(|(c, r)| c.and(r)).collect::<Vec<_>>()
    })?;
    dicts_or_exceptions(py, results, trace_to_dict)
}

/// `(key, symbol, SI unit, description, default)` rows: the paper model's
/// (default NaN: required), the extended model's extras, the thermal gas
/// models' keys, and a valve's keys (`valve.<name>.<key>`).
#[pyfunction]
fn parameter_table(which: &str) -> PyResult<Vec<(&'static str, &'static str, &'static str, &'static str, f64, f64)>> {
    Ok(match which {
        "paper" => PAPER_PARAMETERS.iter().map(|s| (s.key, s.symbol, s.unit, s.description, f64::NAN, s.upper_limit())).collect(),
        "extended" => EXTENDED_PARAMETERS.iter().map(|(s, d)| (s.key, s.symbol, s.unit, s.description, *d, s.upper_limit())).collect(),
        "gas" => GAS_PARAMETERS.iter().map(|(s, d)| (s.key, s.symbol, s.unit, s.description, *d, s.upper_limit())).collect(),
        "valve" => VALVE_PARAMETERS.iter().map(|(s, d)| (s.key, s.symbol, s.unit, s.description, *d, s.upper_limit())).collect(),
        other => return Err(pyo3::exceptions::PyValueError::new_err(format!("no parameter table '{other}'"))),
    })
}

/// Real-gas nitrogen at densities `rho` (kg/m^3) and temperatures (K), by
/// the exact equation of state and by the table the units run on: a dict of
/// pressure (Pa), internal_energy (J/kg), cv (J/(kg K)), and the table's
/// table_pressure and table_cv.
#[pyfunction]
fn nitrogen_properties<'py>(py: Python<'py>, rho: PyReadonlyArray1<'py, f64>, temperature: PyReadonlyArray1<'py, f64>) -> PyResult<Bound<'py, PyDict>> {
    use hydrogas_core::components::{nitrogen, nitrogen_table};
    let (rho, temperature) = (rho.as_slice()?, temperature.as_slice()?);
    if rho.len() != temperature.len() {
        return Err(pyo3::exceptions::PyValueError::new_err("rho and temperature must have one length"));
    }
    let column = |f: &dyn Fn(f64, f64) -> f64| try_fill(rho.len(), "the nitrogen properties", |i| f(rho[i], temperature[i])).map_err(|e| to_py_err(py, e));
    let d = PyDict::new(py);
    d.set_item("pressure", column(&nitrogen::pressure)?.into_pyarray(py))?;
    d.set_item("internal_energy", column(&nitrogen::internal_energy)?.into_pyarray(py))?;
    d.set_item("cv", column(&nitrogen::isochoric_heat_capacity)?.into_pyarray(py))?;
    d.set_item("table_pressure", column(&nitrogen_table::pressure)?.into_pyarray(py))?;
    d.set_item("table_cv", column(&|r, t| nitrogen::R * nitrogen_table::heat_capacity(r, t))?.into_pyarray(py))?;
    Ok(d)
}

/// Where real-gas nitrogen is taken (the reference equation's table): `((T_lo, T_hi) K, (P_lo, P_hi) Pa)`.
#[pyfunction]
fn nitrogen_range() -> ((f64, f64), (f64, f64)) {
    use hydrogas_core::components::nitrogen;
    (nitrogen::TEMPERATURE_RANGE, nitrogen::PRESSURE_RANGE)
}

/// The solver's default `(rtol, atol)`.
#[pyfunction]
fn default_tolerances() -> (f64, f64) {
    (simulate::DEFAULT_RTOL, simulate::DEFAULT_ATOL)
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<CoreUnit>()?;
    m.add_class::<vehicle::CoreVehicle>()?;
    m.add_function(wrap_pyfunction!(vehicle::ride, m)?)?;
    m.add_function(wrap_pyfunction!(vehicle::ride_batch, m)?)?;
    m.add_function(wrap_pyfunction!(vehicle::road_profile, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_sine, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_sine_batch, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_units_batch, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_table, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_motion, m)?)?;
    m.add_function(wrap_pyfunction!(gas_loop, m)?)?;
    m.add_function(wrap_pyfunction!(parameter_table, m)?)?;
    m.add_function(wrap_pyfunction!(nitrogen_properties, m)?)?;
    m.add_function(wrap_pyfunction!(default_tolerances, m)?)?;
    m.add_function(wrap_pyfunction!(nitrogen_range, m)?)?;
    m.add_function(wrap_pyfunction!(solver_methods, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    // A ride's solver defaults, for the record of what ran (hydrogas.ride.run).
    let ride = hydrogas_core::vehicle::RideOptions::default();
    m.add("RIDE_DEFAULTS", (ride.method.name, ride.rtol, ride.atol, ride.step_budget))?;
    Ok(())
}
