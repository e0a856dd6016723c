"""Equilibrium velocities of elastic disks are Maxwellian (each component Gaussian, variance T),
starting from Gaussian velocities on a lattice: test after the dynamics has mixed them."""

import numpy as np
import pytest
from scipy import stats

from vibrobed.simulation import Simulation


def test_velocity_components_are_gaussian_with_variance_T():
    sim = Simulation({"system": {"kind": "box", "n_disks": 2000, "phi": 0.4},
                      "physics": {"T": 0.8}, "run": {"seed": 2}})
    # Start from a non-Gaussian distribution with the same energy: every speed equal.
    v = sim.velocities()
    speed = np.linalg.norm(v, axis=1, keepdims=True)
    v = v / speed * np.sqrt(2 * 0.8)
    v -= v.mean(axis=0)
    state = sim.get_state()
    state["vx"], state["vy"] = v[:, 0].copy(), v[:, 1].copy()
    sim.set_state(state)
    u = []
    for k in range(1, 6):
        sim.run(until=20.0 * k)  # ~20 mean free times apart: nearly independent samples
        u.append(sim.velocities().ravel())
    u = np.concatenate(u)
    T = sim.temperature()
    assert stats.kstest(u / np.sqrt(T), "norm").pvalue > 1e-3
    # Fourth moment of a Gaussian: <u^4> = 3 T^2 (a speed-only distribution would give 2 T^2 in 2D).
    assert np.mean(u**4) / (3 * T**2) == pytest.approx(1.0, abs=0.03)
