"""Collision rate = Enskog with the true contact value.

In 2D the virial theorem gives Z - 1 = 2 phi g(sigma) and Enskog's rate per disk is
omega = 2 sigma n g(sigma) sqrt(pi T / m) (n = number density, the mean relative speed of two
Maxwellian disks is sqrt(pi T / m)). Eliminating g(sigma): omega = 4 (Z - 1) sqrt(T / pi) / sigma,
an identity of equilibrium hard disks that holds at every density.
"""

import math

import pytest

from vibrobed.simulation import Simulation


@pytest.mark.parametrize("phi", [0.05, 0.3, 0.6])
def test_collision_rate_equals_enskog_with_measured_contact_value(phi):
    sim = Simulation({"system": {"kind": "box", "n_disks": 2000, "phi": phi},
                      "physics": {"T": 1.7}, "run": {"seed": 5, "equilibrate": 30.0, "duration": 60.0 / phi**0.5, "sample_every": 5.0}})
    s = sim.run_config()
    g_contact = (s["Z"] - 1.0) / (2.0 * phi)
    n = 4 * phi / math.pi
    enskog = 2.0 * n * g_contact * math.sqrt(math.pi * s["T"])
    assert s["collision_rate"] == pytest.approx(enskog, rel=0.005)
