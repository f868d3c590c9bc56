"""The unit as a co-simulation FMU (FMI 3.0 and 2.0), run by three importers:
FMPy and libcosim (libcosimpy, FMI 2), both from the package registry, and a
small C importer compiled here against the standard's own headers
(crates/hydrogas-fmu/c/harness.c). Truth: hydrogas.simulate of the same run,
FMPy's validation, and the FMU against itself (state restored, serialised,
reset, a second instance)."""

import json
import math
import shutil
import subprocess
import sys
import textwrap
import zipfile
from pathlib import Path

import numpy as np
import pytest

import hydrogas as hg

import fmpy  # noqa: E402
from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi2 import FMU2Slave  # noqa: E402
from fmpy.fmi3 import FMU3Slave  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
F, A, CYCLES = 2.0, 0.025, 5
W = 2 * math.pi * F
STOP = CYCLES / F

UNITS = {
    "paper": lambda: hg.load_unit("bmr"),
    "extended": lambda: hg.load_unit("bmr-extended"),
    "real-gas": lambda: hg.load_unit("bmr-extended", overrides={"gas.model": "real", "gas.time_constant": "0.05 s"}),
}


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    """name -> version -> (unit, path of its FMU)."""
    folder = tmp_path_factory.mktemp("fmus")
    out = {}
    for name, make in UNITS.items():
        unit = make()
        out[name] = {v: (unit, hg.export_fmu(unit, folder / f"{name}-{v}.fmu", fmi_version=v)) for v in (3, 2)}
    return out


def sine_input(h):
    t = np.arange(0.0, STOP + h / 2, h)
    return np.array(list(zip(t, A * np.sin(W * t), A * W * np.cos(W * t))),
                    dtype=[("time", float), ("displacement", float), ("velocity", float)])


def reference(unit, h):
    return hg.simulate(unit, hg.Sine(F, A), cycles=CYCLES, points_per_cycle=int(round(1 / (F * h))))


@pytest.mark.parametrize("version", [3, 2])
@pytest.mark.parametrize("name", list(UNITS))
def test_fmpy_finds_no_problem_in_the_fmu(fmus, name, version, capsys):
    unit, path = fmus[name][version]
    assert validate_fmu(str(path)) == []
    fmpy.dump(str(path))
    assert "Co-Simulation" in capsys.readouterr().out
    with zipfile.ZipFile(path) as z:
        platform = "x86_64-linux" if version == 3 else "linux64"
        assert f"binaries/{platform}/hydrogas.so" in z.namelist()
        assert "resources/unit.txt" in z.namelist()


@pytest.mark.parametrize("version", [3, 2])
def test_every_parameter_of_the_unit_is_a_parameter_of_the_fmu_with_its_unit_and_description(fmus, version):
    unit, path = fmus["extended"][version]
    md = read_model_description(str(path))
    by_name = {v.name: v for v in md.modelVariables}
    tables = hg.parameter_table("extended") + hg.parameters.gas_parameter_table()
    for spec in tables:
        v = by_name[spec.key]
        assert v.causality == "parameter" and v.variability == "fixed", spec.key
        assert v.description, spec.key
        if spec.unit not in ("1", ""):
            assert v.unit == spec.unit, spec.key
            assert any(u.name == spec.unit for u in md.unitDefinitions), spec.unit
        if spec.key in unit.values and math.isfinite(unit.values[spec.key]):
            assert float(v.start) == pytest.approx(unit.values[spec.key], rel=1e-15), spec.key
    for name in ("model", "gas.model"):
        expected = "structuralParameter" if version == 3 else "parameter"
        assert by_name[name].causality == expected and by_name[name].type == "String"
    assert {v.name for v in md.modelVariables if v.causality == "input"} == {"displacement", "velocity"}
    outputs = {v.name for v in md.modelVariables if v.causality == "output"}
    assert outputs == {"force", "damping_force", "p1", "p2", "p_gas", "x_float", "gas_temperature", "valid"}
    assert by_name["valid"].type == "Boolean"
    assert md.defaultExperiment.stopTime == "2.5" and md.defaultExperiment.stepSize == "0.001"
    cs = md.coSimulation
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate and cs.canHandleVariableCommunicationStepSize


def sine_at(t):
    """The host's own input signal, at any time: displacement, velocity, acceleration, jerk."""
    return A * math.sin(W * t), A * W * math.cos(W * t), -A * W**2 * math.sin(W * t), -A * W**3 * math.cos(W * t)


class FMU2SineHost(FMU2Slave):
    """An FMI 2 host that knows its input's derivatives: before each step it
    sets the acceleration and jerk of the sine at the step's start
    (fmi2SetRealInputDerivatives on the velocity, orders 1 and 2). FMPy's
    own set_input_derivatives gives order 1 only, as a backward difference
    of its table, and zero at the first point."""

    velocity_vr = None

    def doStep(self, currentCommunicationPoint, communicationStepSize, noSetFMUStatePriorToCurrentPoint=True):
        _, _, acceleration, jerk = sine_at(currentCommunicationPoint)
        self.setRealInputDerivatives([self.velocity_vr] * 2, [1, 2], [acceleration, jerk])
        return super().doStep(currentCommunicationPoint, communicationStepSize, noSetFMUStatePriorToCurrentPoint)


def run_with_host_inputs(path, version, h, output):
    """fmpy.simulate_fmu with the table's inputs at the communication points,
    and the host's knowledge of its input within a step: FMI 2 the input
    derivatives, FMI 3 the input at the step's end, set in the step's
    intermediate update (the FMU asks for it)."""
    md = read_model_description(str(path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    folder = extract(str(path))
    if version == 2:
        fmu = FMU2SineHost(guid=md.guid, unzipDirectory=folder, modelIdentifier="hydrogas", instanceName="host")
        fmu.velocity_vr = vr["velocity"]
        fmu.instantiate()
    else:
        fmu = FMU3Slave(guid=md.guid, unzipDirectory=folder, modelIdentifier="hydrogas", instanceName="host")
        asked = []

        def intermediate_update(env, time, set_requested, get_allowed, finished, can_return_early, early, early_time):
            asked.append(time)
            if set_requested:
                fmu.setFloat64([vr["displacement"], vr["velocity"]], list(sine_at(time)[:2]))

        fmu.instantiate(intermediateUpdate=intermediate_update)
    res = fmpy.simulate_fmu(folder, stop_time=STOP, output_interval=h, input=sine_input(h), output=output,
                            fmu_instance=fmu, model_description=md, fmi_type="CoSimulation")
    fmu.freeInstance()
    if version == 3:  # asked once a step, at the step's end
        assert np.allclose(asked, res["time"][1:], atol=1e-12)
    return res


@pytest.mark.parametrize("h", [1e-3, 1e-2])
@pytest.mark.parametrize("version", [3, 2])
@pytest.mark.parametrize("name", list(UNITS))
def test_fmpy_runs_the_fmu_to_the_force_of_simulate_at_every_point(fmus, name, version, h):
    unit, path = fmus[name][version]
    res = run_with_host_inputs(path, version, h, ["force", "damping_force", "valid"])
    ref = reference(unit, h)
    assert len(res) == len(ref.force)
    assert np.allclose(res["time"], ref.time, atol=1e-12)
    ptp = np.ptp(ref.force)
    # Every communication point, the first step's end included, within
    # 0.1 % of the loop's peak-to-peak (measured: at most 1.6e-4).
    err = np.abs(res["force"] - ref.force) / ptp
    assert err[0] < 1e-9 and err.max() < 1e-3, (err.max(), res["time"][np.argmax(err)])
    assert np.abs(res["damping_force"] - ref.damping_force).max() / ptp < 1e-3
    assert res["valid"].all()


@pytest.mark.parametrize("version", [3, 2])
@pytest.mark.parametrize("name", list(UNITS))
def test_fmpy_with_its_input_table_alone_at_1_ms_steps_gives_the_force_of_simulate_at_every_point(fmus, name, version):
    # No derivatives, no intermediate update: the FMU extrapolates each step
    # from the points it has seen (the first from one point: a line). At 1 ms
    # that is within 0.1 % everywhere; at 10 ms the first step's end is not
    # (about 0.37 %: the README says why and what a host does about it).
    unit, path = fmus[name][version]
    h = 1e-3
    res = fmpy.simulate_fmu(str(path), stop_time=STOP, output_interval=h, input=sine_input(h), output=["force"])
    ref = reference(unit, h)
    err = np.abs(res["force"] - ref.force) / np.ptp(ref.force)
    assert err.max() < 1e-3, (err.max(), res["time"][np.argmax(err)])


def harness(tmp_path_factory):
    exe = tmp_path_factory.getbasetemp() / "fmu-harness"
    if not exe.exists():
        headers = Path(fmpy.__file__).parent / "c-code"
        src = ROOT / "crates" / "hydrogas-fmu" / "c" / "harness.c"
        cc = shutil.which("cc") or shutil.which("gcc")
        subprocess.run([cc, "-O2", "-std=c11", "-Wall", "-Werror", f"-I{headers}", "-o", str(exe), str(src), "-ldl", "-lm"], check=True)
    return exe


def run_harness(exe, path, version, h, repeats=None):
    folder = Path(extract(str(path)))
    md = read_model_description(str(path))
    token = md.guid
    platform = "x86_64-linux" if version == 3 else "linux64"
    lib = folder / "binaries" / platform / "hydrogas.so"
    args = [str(exe), str(version), str(lib), str(folder / "resources") + "/", token, str(F), str(A), str(CYCLES), str(h)]
    if repeats:
        args.append(str(repeats))
    out = subprocess.run(args, check=True, capture_output=True, text=True).stdout
    return np.loadtxt(out.splitlines()) if not repeats else float(out)


@pytest.mark.parametrize("version", [3, 2])
@pytest.mark.parametrize("name", ["paper", "real-gas"])
def test_a_compiled_importer_gets_the_same_run(fmus, tmp_path_factory, name, version):
    unit, path = fmus[name][version]
    h = 1e-3
    table = run_harness(harness(tmp_path_factory), path, version, h)
    res = fmpy.simulate_fmu(str(path), stop_time=STOP, output_interval=h, input=sine_input(h), output=["force"])
    ref = reference(unit, h)
    ptp = np.ptp(ref.force)
    assert np.allclose(table[:, 0], res["time"], atol=1e-9)
    # Two importers, one FMU: the same run to the solver's own accuracy (their
    # inputs differ in the last digits, C's sine against NumPy's, which may
    # move a step of the solver; the defaults' accuracy is about 1e-4).
    assert np.abs(table[:, 1] - res["force"]).max() / ptp < 1e-4
    assert np.abs(table[:, 1] - ref.force).max() / ptp < 1e-3


def run_libcosim(path, h):
    """The FMU run by a second importer from the package registry: libcosim,
    the Open Simulation Platform's compiled C++ co-simulation master (over
    the FMI Library), as libcosimpy ships it. FMI 2 only (libcosim reads FMI
    1 and 2). Its override manipulator sets the inputs at the start of each
    step, as FMPy's table does; it gives neither input derivatives nor
    intermediate updates. Returns the force at every communication point."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.WARNING)
    execution = CosimExecution.from_step_size(step_size=round(h * 1e9))  # ns
    slave = execution.add_local_slave(CosimLocalSlave(fmu_path=str(path), instance_name="unit"))
    vr = {(v.name.decode() if isinstance(v.name, bytes) else v.name): v.reference for v in execution.slave_variables(slave)}
    inputs, force = [vr["displacement"], vr["velocity"]], vr["force"]
    overrides = CosimManipulator.create_override()
    execution.add_manipulator(overrides)
    last = CosimObserver.create_last_value()
    execution.add_observer(last)
    execution.real_initial_value(slave, inputs[0], 0.0)
    execution.real_initial_value(slave, inputs[1], A * W)
    out = []
    for _, s, v in sine_input(h)[:-1]:  # the table FMPy's runs take, point by point
        overrides.slave_real_values(slave, inputs, [float(s), float(v)])
        assert execution.step()
        out.append(last.last_real_values(slave, [force])[0])
    assert execution.status().current_time == round(STOP * 1e9)
    return np.array(out)


@pytest.mark.parametrize("h", [1e-3, 1e-2])
@pytest.mark.parametrize("name", list(UNITS))
def test_a_second_importer_from_the_registry_libcosim_gets_the_same_run(fmus, name, h):
    unit, path = fmus[name][2]
    forces = run_libcosim(path, h)
    res = fmpy.simulate_fmu(str(path), stop_time=STOP, output_interval=h, input=sine_input(h), output=["force"])
    ref = reference(unit, h)
    ptp = np.ptp(ref.force)
    # The same FMU, the same inputs at the same points: libcosim's run is
    # FMPy's to the solver's own accuracy. Not to the bit: libcosim counts
    # time in integer nanoseconds, FMPy in floating seconds, and communication
    # times a last digit apart can move a discrete choice of the adaptive
    # solver (how far it looks ahead); measured at most 7.8e-5 apart (extended, 1 ms).
    assert len(forces) == len(res) - 1
    assert np.abs(forces - res["force"][1:]).max() / ptp < 1e-4
    err = np.abs(forces - ref.force[1:]) / ptp
    if h == 1e-3:
        # At 1 ms every point within 0.1 % of simulate.
        assert err.max() < 1e-3, err.max()
    else:
        # At 10 ms the inputs at the points alone allow 0.1 % from the second
        # point on: the first step knows one point (the README says why;
        # libcosim has no way to tell the FMU more). Measured 3.7e-3 there.
        assert err[0] < 5e-3 and err[1:].max() < 1e-3, (err[0], err[1:].max())


def _slave(path, version, name="a"):
    md = read_model_description(str(path))
    folder = extract(str(path))
    cls = FMU3Slave if version == 3 else FMU2Slave
    fmu = cls(guid=md.guid, unzipDirectory=folder, modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    fmu.instantiate()
    return fmu, {v.name: v.valueReference for v in md.modelVariables}


def _start(fmu, version, vr, params=None):
    get, set_ = (fmu.getFloat64, fmu.setFloat64) if version == 3 else (fmu.getReal, fmu.setReal)
    if version == 2:
        fmu.setupExperiment(startTime=0.0)
    for key, value in (params or {}).items():
        set_([vr[key]], [value])
    fmu.enterInitializationMode()
    set_([vr["displacement"], vr["velocity"]], [0.0, A * W])
    fmu.exitInitializationMode()
    return get, set_


def _run(fmu, get, set_, vr, k0, k1, h=1e-3):
    out = []
    for k in range(k0, k1):
        t = k * h
        set_([vr["displacement"], vr["velocity"]], [A * math.sin(W * t), A * W * math.cos(W * t)])
        fmu.doStep(t, h)
        out.append(get([vr["force"], vr["p1"], vr["p2"], vr["x_float"]]))
    return np.array(out)


@pytest.mark.parametrize("version", [3, 2])
def test_a_state_taken_after_two_cycles_gives_the_same_run_again_restored_serialised_or_in_another_instance(fmus, version):
    _, path = fmus["extended"][version]
    fmu, vr = _slave(path, version)
    get, set_ = _start(fmu, version, vr)
    _run(fmu, get, set_, vr, 0, 1000)  # two cycles of 1 ms steps
    getstate = fmu.getFMUState if version == 3 else fmu.getFMUstate
    setstate = fmu.setFMUState if version == 3 else fmu.setFMUstate
    serialise = fmu.serializeFMUState if version == 3 else fmu.serializeFMUstate
    deserialise = fmu.deserializeFMUState if version == 3 else fmu.deSerializeFMUstate
    state = getstate()
    first = _run(fmu, get, set_, vr, 1000, 2500)
    setstate(state)
    again = _run(fmu, get, set_, vr, 1000, 2500)
    np.testing.assert_array_equal(first, again)
    blob = bytes(serialise(state))
    setstate(deserialise(blob))
    np.testing.assert_array_equal(first, _run(fmu, get, set_, vr, 1000, 2500))
    # A second instance of the same FMU in this process takes the state too.
    other, vr2 = _slave(path, version, "b")
    get2, set2 = _start(other, version, vr2)
    (other.setFMUState if version == 3 else other.setFMUstate)((other.deserializeFMUState if version == 3 else other.deSerializeFMUstate)(blob))
    np.testing.assert_array_equal(first, _run(other, get2, set2, vr2, 1000, 2500))
    # Reset: back to the start, the same run as the first.
    fmu.reset()
    get, set_ = _start(fmu, version, vr)
    head = _run(fmu, get, set_, vr, 0, 1000)
    fresh, vr3 = _slave(path, version, "c")
    get3, set3 = _start(fresh, version, vr3)
    np.testing.assert_array_equal(head, _run(fresh, get3, set3, vr3, 0, 1000))
    for f in (fmu, other, fresh):
        f.terminate()
        f.freeInstance()


@pytest.mark.parametrize("version", [3, 2])
def test_instances_with_their_own_parameters_run_side_by_side_as_each_alone(fmus, version):
    unit, path = fmus["paper"][version]
    stiff = {"gas.pressure": 12e6}
    a, vra = _slave(path, version, "a")
    b, vrb = _slave(path, version, "b")
    ga, sa = _start(a, version, vra)
    gb, sb = _start(b, version, vrb, stiff)
    ra, rb = [], []
    for k in range(0, 1000, 100):  # interleaved
        ra.append(_run(a, ga, sa, vra, k, k + 100))
        rb.append(_run(b, gb, sb, vrb, k, k + 100))
    ra, rb = np.concatenate(ra)[:, 0], np.concatenate(rb)[:, 0]
    ref_a = reference(unit, 1e-3).force[1:1001]
    ref_b = reference(unit.with_overrides({"gas.pressure": "12 MPa"}), 1e-3).force[1:1001]
    assert np.abs(ra - ref_a).max() / np.ptp(ref_a) < 1e-3
    assert np.abs(rb - ref_b).max() / np.ptp(ref_b) < 1e-3
    assert np.abs(ra - rb).max() > 1e3  # 12 MPa carries about 10 kN more


def test_start_values_and_the_structural_model_parameter_reach_the_unit(fmus):
    unit, path = fmus["paper"][3]
    h = 1e-3
    res = fmpy.simulate_fmu(str(path), stop_time=1.0, output_interval=h, input=sine_input(h), output=["force"],
                            start_values={"model": "extended", "orifice.discharge_coefficient": 0.7})
    ref = hg.simulate(unit.with_overrides({"model": "extended", "orifice.discharge_coefficient": 0.7}), hg.Sine(F, A),
                      cycles=2, points_per_cycle=500)
    assert np.abs(res["force"] - ref.force).max() / np.ptp(ref.force) < 1e-3


BAD_CALLS = textwrap.dedent(
    """
    import json, math, sys
    from fmpy import extract, read_model_description
    from fmpy.fmi1 import FMICallException
    from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE
    from fmpy.fmi3 import FMU3Slave, fmi3LogMessageCallback
    import fmpy.fmi2 as f2

    path, version = sys.argv[1], int(sys.argv[2])
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    folder = extract(path)
    messages = []
    cls = FMU3Slave if version == 3 else FMU2Slave
    fmu = cls(guid=md.guid, unzipDirectory=folder, modelIdentifier="hydrogas", instanceName="bad")
    if version == 3:
        fmu.instantiate(logMessage=lambda env, status, category, message: messages.append(message.decode()))
        get, set_ = fmu.getFloat64, fmu.setFloat64
    else:
        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(lambda env, name, status, category, message: messages.append(message.decode()))
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(f2.calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(f2.free)
        fmu.instantiate(callbacks=cb)
        get, set_ = fmu.getReal, fmu.setReal
    results = {}

    def attempt(name, call):
        before = len(messages)
        try:
            call()
            results[name] = [0, messages[before:]]
        except FMICallException as e:
            results[name] = [e.status, messages[before:]]

    attempt("doStep before initialisation", lambda: fmu.doStep(0.0, 1e-3))
    attempt("parameter out of range", lambda: set_([vr["orifice.discharge_coefficient"]], [1.5]))
    attempt("negative parameter", lambda: set_([vr["gas.volume"]], [-1.0]))
    attempt("unknown value reference (set)", lambda: set_([99999], [1.0]))
    if version == 2:
        fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    set_([vr["displacement"], vr["velocity"]], [0.0, 0.1])
    fmu.exitInitializationMode()
    attempt("unknown value reference (get)", lambda: get([99999]))
    attempt("NaN input", lambda: set_([vr["displacement"]], [float("nan")]))
    attempt("displacement beyond the stroke", lambda: set_([vr["displacement"]], [0.5]))
    attempt("zero step", lambda: fmu.doStep(0.0, 0.0))
    attempt("negative step", lambda: fmu.doStep(0.0, -1e-3))
    attempt("parameter after initialisation", lambda: set_([vr["gas.pressure"]], [12e6]))
    attempt("good step", lambda: fmu.doStep(0.0, 1e-3))
    set_([vr["displacement"], vr["velocity"]], [0.19, 20.0])
    attempt("step carried beyond the stroke", lambda: fmu.doStep(1e-3, 1e-3))
    set_([vr["displacement"], vr["velocity"]], [1e-4, 0.1])  # where the good step took it
    attempt("good step after the bad ones", lambda: fmu.doStep(1e-3, 1e-3))
    force = get([vr["force"]])[0]
    fmu.terminate()
    fmu.freeInstance()
    print(json.dumps({"results": results, "force": force}))
    """
)


@pytest.mark.parametrize("version", [3, 2])
def test_bad_calls_return_error_or_discard_with_a_message_and_the_host_lives_on(fmus, version, tmp_path):
    _, path = fmus["paper"][version]
    script = tmp_path / "bad_calls.py"
    script.write_text(BAD_CALLS)
    done = subprocess.run([sys.executable, str(script), str(path), str(version)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout.splitlines()[-1])
    results = report["results"]
    expected = {
        "doStep before initialisation": (3, "initialised"),
        "parameter out of range": (3, "orifice.discharge_coefficient"),
        "negative parameter": (3, "gas.volume"),
        "unknown value reference (set)": (3, "99999"),
        "unknown value reference (get)": (3, "99999"),
        "NaN input": (3, "finite"),
        "displacement beyond the stroke": (3, "stroke"),
        "zero step": (3, "step size"),
        "negative step": (3, "step size"),
        "parameter after initialisation": (3, "before initialisation"),
        "step carried beyond the stroke": (2, "stroke"),
    }
    for name, (status, word) in expected.items():
        got, messages = results[name]
        assert got == status, (name, got, messages)
        assert any(word in m for m in messages), (name, messages)
    assert results["good step"][0] == 0 and results["good step after the bad ones"][0] == 0
    assert math.isfinite(report["force"]) and -60e3 < report["force"] < -40e3


def test_export_refuses_what_is_not_an_fmu(bmr, tmp_path):
    with pytest.raises(hg.ParameterError):
        hg.export_fmu(bmr, tmp_path / "u.fmu", fmi_version=1)
    with pytest.raises(hg.HydrogasError):
        hg.export_fmu(bmr, tmp_path / "u.zip")
    assert not list(tmp_path.iterdir())


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "hydrogas", *args], capture_output=True, text=True)


@pytest.mark.parametrize("version", ["3", "2"])
def test_the_command_line_writes_the_unit_with_its_overrides_as_an_fmu(tmp_path, version):
    out = tmp_path / "unit.fmu"
    r = _cli("fmu", "--unit", "bmr", "--set", "gas.pressure=12 MPa", "--fmi", version, "--output", str(out))
    assert r.returncode == 0, r.stderr
    assert str(out) in r.stdout
    md = read_model_description(str(out))
    assert md.fmiVersion == f"{version}.0"
    start = {v.name: v.start for v in md.modelVariables}
    assert float(start["gas.pressure"]) == 12e6 and float(start["oil.density"]) == 870.0
    assert validate_fmu(str(out)) == []


@pytest.mark.parametrize("args, says", [
    (["--output", "unit.zip"], "ends in .fmu"),
    (["--fmi", "1", "--output", "unit.fmu"], "invalid choice"),
    (["--set", "oil.density=-1", "--output", "unit.fmu"], "oil.density"),
    (["--unit", "nosuch", "--output", "unit.fmu"], "nosuch"),
])
def test_bad_fmu_commands_are_one_line_with_exit_2_and_no_file(tmp_path, args, says):
    r = subprocess.run([sys.executable, "-m", "hydrogas", "fmu", *args], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 2
    assert says in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert not list(tmp_path.iterdir())


def test_a_unit_with_a_named_valve_carries_its_keys_and_runs_as_simulate(tmp_path):
    unit = hg.load_unit("bmr-extended", overrides={
        "valve.blow.direction": "rebound", "valve.blow.area": "1e-5 m^2",
        "valve.blow.cracking_pressure": "1 MPa", "valve.blow.full_open_pressure": "2 MPa"})
    path = hg.export_fmu(unit, tmp_path / "valve.fmu")
    assert validate_fmu(str(path)) == []
    start = {v.name: float(v.start) for v in read_model_description(str(path)).modelVariables if v.name.startswith("valve.")}
    assert start["valve.blow.direction"] == -1 and start["valve.blow.cracking_pressure"] == 1e6
    assert start["valve.blow.discharge_coefficient"] == unit["valve.blow.discharge_coefficient"]  # the core's default
    h = 1e-3
    res = fmpy.simulate_fmu(str(path), stop_time=1.0, output_interval=h, input=sine_input(h), output=["force"])
    ref = hg.simulate(unit, hg.Sine(F, A), cycles=2, points_per_cycle=500)
    assert np.abs(res["force"] - ref.force).max() / np.ptp(ref.force) < 1e-3
