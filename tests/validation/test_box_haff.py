"""Homogeneous cooling of inelastic disks: Haff's law T(t) = T0 / (1 + t/t0)^2.

Each collision loses (1 - e^2)/4 v_n^2 and <v_n^2> over collisions of Maxwellian disks is 4T, so
dT/dt = -(1 - e^2) omega(T) T / 2 with omega = omega0 sqrt(T/T0); integrating gives Haff's law with
t0 = 4 / ((1 - e^2) omega0). omega0 is the elastic collision rate at T0, taken from the
published equation of state (Liu, arXiv:2010.10624) through omega = 4 (Z - 1) sqrt(T/pi).
Homogeneous regime: phi = 0.1, N = 4000 (box ~ 180 sigma) until T has dropped to T0/4; for
e = 0.9 the known small departures (non-Gaussian a2 < 0, growing velocity correlations) slow the
cooling by about 1-2% by then, which the bounds allow; e = 0.99 is much closer to Haff.
"""

import math

import numpy as np
import pytest

from vibrobed import _engine
from vibrobed.simulation import Simulation


def liu_fluid_Z(eta: float) -> float:
    return (1 + eta**2 / 8 + eta**3 / 18 - 4 * eta**4 / 21) / (1 - eta) ** 2


@pytest.mark.parametrize("e,tol_early,tol_late", [(0.99, 0.004, 0.006), (0.9, 0.012, 0.035)])
def test_haff_cooling(e, tol_early, tol_late):
    phi, n = 0.1, 4000
    omega0 = 4 * (liu_fluid_Z(phi) - 1) / math.sqrt(math.pi)
    t0 = 4 / ((1 - e * e) * omega0)
    # Equilibrate elastically, then continue the same configuration with restitution e.
    sim = Simulation({"system": {"kind": "box", "n_disks": n, "phi": phi}, "run": {"seed": 4}})
    sim.run(until=30.0)
    p, v = sim.positions(), sim.velocities()
    v = v / math.sqrt(sim.temperature())
    eng = _engine.Engine("box", sim.width, sim.height, 0.0, e, 1.0, 0.0, x=p[:, 0].copy(), y=p[:, 1].copy(),
                         vx=v[:, 0].copy(), vy=v[:, 1].copy(), r=sim.radii())
    for f, tol in [(0.25, tol_early), (0.5, tol_early), (1.0, tol_late)]:
        eng.run_until(f * t0)
        u = eng.velocities()
        T = 0.5 * np.mean(np.sum((u - u.mean(axis=0)) ** 2, axis=1))
        assert T * (1 + f) ** 2 == pytest.approx(1.0, abs=tol), f
    # Not exponential cooling: at t = t0 exp(-2 t/t0) would give 0.135, Haff 0.25.
    assert T == pytest.approx(0.25, rel=0.05)
