"""The rig records of issue 16, made from an independent model run (the SciPy
reference of tests/reference, which does not import hydrogas) by the project's
own generator (`hydrogas.rig.synth.rig_record`): an LVDT's 10 um of white noise
at 512 samples/s, 1 % force noise, a displacement channel reading 0.5 % long,
the clock started 0.37 s early. Shared by the tests and benchmarks/rig_validation.py."""

import math
from functools import lru_cache

import numpy as np

from reference import road, scipy_model as ref

import hydrogas as hg
from hydrogas.rig.synth import rig_record

TRUTH = {"orifice.discharge_coefficient": 0.65, "gas.pressure": 10e6, "oil.bulk_modulus": 1.3e9}
PARAMS = list(TRUTH)
#: A wrong start, as a user would have.
START = {"orifice.discharge_coefficient": 0.6, "gas.pressure": "9.5 MPa", "oil.bulk_modulus": 1.1e9}
SCALE = 1.005
POINTS = [(f, a) for f in (1.0, 2.0, 3.0) for a in (0.01, 0.02, 0.03)]
CYCLES = 5


@lru_cache(maxsize=None)
def sine_run(frequency: float, amplitude: float):
    """The reference model's run, sampled finely (1024 points a cycle) for the generator to resample."""
    return ref.simulate_sine(ref.BMR, frequency, amplitude, cycles=CYCLES, points_per_cycle=1024, rtol=1e-9,
                             method="LSODA")


def sine_record(frequency, amplitude, seed, lag=0.0, displacement_noise=10e-6, force_noise=0.01, source=None):
    r = sine_run(frequency, amplitude)
    return rig_record(r["time"], r["displacement"], r["force"], rate=512.0, displacement_noise=displacement_noise,
                      force_noise=force_noise, displacement_scale=SCALE, lag=lag, clock=0.37, seed=seed,
                      source=source or f"bmr_{frequency:g}hz_{amplitude * 1e3:g}mm.dat")


def nine_records(seed=0, points=POINTS, **kw):
    return [sine_record(f, a, 1000 * seed + i, **kw) for i, (f, a) in enumerate(points)]


#: The random-road drive: ISO 8608 class D at 10 m/s over a rig's 0.5-12 Hz, its peak travel 40 mm.
ROAD = dict(speed=10.0, road_class="D", stroke=0.04, band=(0.5, 12.0), seed=1)


@lru_cache(maxsize=None)
def road_run(duration: float = 30.0):
    d = road.Drive(duration, **ROAD)
    t = np.arange(int(duration * 2048) + 1) / 2048
    return ref.simulate_motion(ref.BMR, d.position, d.velocity, d.acceleration, t, rtol=1e-8, method="LSODA")


def road_record(duration=30.0, seed=7, **kw):
    r = road_run(duration)
    return rig_record(r["time"], r["displacement"], r["force"], rate=512.0, displacement_noise=10e-6,
                      force_noise=0.01, displacement_scale=SCALE, seed=seed, source="road_iso8608_D.dat", **kw)


def start_unit():
    return hg.load_unit("bmr", overrides=START)


def write(record, path):
    hg.write_mts793(path, record.time, record.displacement, record.force)
    return path


def relative_errors(result):
    out = {k: result.estimate(k).value / TRUTH[k] - 1 for k in PARAMS}
    out["rig.displacement_scale"] = result.estimate("rig.displacement_scale").value / SCALE - 1
    return out


def covers(result, intervals=None):
    """Which fitted keys' 95 % intervals hold the truth."""
    truth = dict(TRUTH, **{"rig.displacement_scale": SCALE})
    out = {}
    for e in result.estimates:
        if e.key not in truth:
            continue
        lo, hi = (e.low, e.high) if intervals is None else result.jacobian_intervals[e.key]
        out[e.key] = lo <= truth[e.key] <= hi
    return out


__all__ = ["CYCLES", "PARAMS", "POINTS", "ROAD", "SCALE", "START", "TRUTH", "covers", "math", "nine_records",
           "relative_errors", "road_record", "sine_record", "start_unit", "write"]
