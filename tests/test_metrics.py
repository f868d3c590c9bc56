"""Loop metrics against loops whose answers are known in closed form."""

import math

import numpy as np
import pytest

import hydrogas as hg


def linear_loop(k, c, f0=0.0, frequency=2.0, amplitude=0.03, points=720, start_cycle=4):
    omega = 2 * math.pi * frequency
    t = (start_cycle + np.linspace(0, 1, points + 1)) / frequency
    s = amplitude * np.sin(omega * t)
    v = amplitude * omega * np.cos(omega * t)
    force = f0 + k * s + c * v
    return t, s, v, force, c * v


def test_a_spring_and_damper_loop_gives_its_closed_forms():
    k, c, f, a = 2.5e5, 3.0e4, 2.0, 0.03
    omega = 2 * math.pi * f
    m = hg.cycle_metrics(*linear_loop(k, c, f0=-5e4, frequency=f, amplitude=a), frequency=f, amplitude=a)
    assert m["energy_per_cycle"] == pytest.approx(math.pi * c * omega * a**2, rel=1e-9)
    assert m["equivalent_damping"] == pytest.approx(c, rel=1e-9)
    assert m["storage_stiffness"] == pytest.approx(k, rel=1e-9)
    assert m["loss_stiffness"] == pytest.approx(c * omega, rel=1e-9)
    assert m["dynamic_stiffness"] == pytest.approx(math.hypot(k, c * omega), rel=1e-9)
    assert m["loss_angle"] == pytest.approx(math.degrees(math.atan2(c * omega, k)), rel=1e-9)
    # Peak force of F0 + k s + c v is F0 + A sqrt(k^2 + (c omega)^2), reached between samples
    # at most half a sample away: within (pi/720)^2/2 of the amplitude.
    amp = a * math.hypot(k, c * omega)
    assert m["peak_force_rebound"] == pytest.approx(-5e4 + amp, abs=amp * 1e-5)
    assert m["peak_force_compression"] == pytest.approx(-5e4 - amp, abs=amp * 1e-5)
    assert m["peak_damping_force_rebound"] == pytest.approx(c * a * omega, rel=1e-12)
    assert m["peak_velocity_compression"] == pytest.approx(-a * omega, rel=1e-12)


def test_a_pure_spring_dissipates_nothing():
    m = hg.cycle_metrics(*linear_loop(3e5, 0.0, f0=-5e4), frequency=2.0, amplitude=0.03)
    assert abs(m["energy_per_cycle"]) < 1e-9 * 3e5 * 0.03**2
    assert m["loss_angle"] == pytest.approx(0.0, abs=1e-9)
    assert m["dynamic_stiffness"] == pytest.approx(3e5, rel=1e-9)


def test_the_loop_area_of_a_simulated_cycle_is_its_dissipated_energy(bmr):
    # Independent of the metric's formula: the orifice and friction losses of the same cycle.
    c = hg.simulate(bmr, hg.Sine(3.0, 0.02), points_per_cycle=2000).last_cycle()
    m = hg.cycle_metrics(c.time, c.displacement, c.velocity, c.force, c.damping_force, 3.0, 0.02)
    losses = np.trapezoid(c.flow * (c.p2 - c.p1) + bmr["piston.friction"] * c.velocity**2 + bmr["floating_piston.friction"] * c.v_float**2, c.time)
    assert m["energy_per_cycle"] == pytest.approx(losses, rel=5e-3)
