"""The Monte Carlo of Enskog's kinetic equation (docs/scripts/enskog_monte_carlo.py, docs/validation.md
section 7) at its exact limit: an elastic bed on a thermal floor at T0 relaxes to Enskog's equilibrium,
Maxwellian and isotropic at T0, with the floor's incoming flux the half-Maxwellian and the density of
the self-consistent nonlocal hydrostatic balance; and it is reproducible."""

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "docs" / "scripts"))
import enskog_monte_carlo as em  # noqa: E402

N, T0, DISKS, DURATION = 0.5, 4.0, 4000, 120.0


@pytest.fixture(scope="module")
def equilibrium():
    return em.solve_enskog(N, 1.0, 0.0, "static", DISKS, DURATION, 11, start=em.equilibrium_start(N, T0, DISKS, 11),
                           thermal_floor=T0)


def test_the_thermal_floor_equilibrium_is_maxwellian_at_its_temperature(equilibrium):
    r = equilibrium
    zs, cx, cz = r["snapshots"]
    # the test disks' energy is conserved on average only: at 4000 disks T and Tx/Ty wander by ~1 %
    # (seeds 11-14: T/T0 1.006, 1.006, 1.020, 1.001; Tx/Ty 1.003-1.022)
    assert r["T"] == pytest.approx(T0, rel=0.03)
    assert r["Tx"] / r["Ty"] == pytest.approx(1.0, abs=0.035)
    for c in (cx, cz):  # the Gaussian's kurtosis
        assert np.mean(c**4) / (3.0 * np.mean(c**2) ** 2) == pytest.approx(1.0, abs=0.02)
    assert r["T_in"] / r["T"] == pytest.approx(1.0, abs=0.02)  # the half-Maxwellian flux at the floor
    assert r["D"] == 0.0  # elastic pairs lose nothing


def test_the_density_is_enskogs_equilibrium(equilibrium):
    r = equilibrium
    zs = r["snapshots"][0]
    grid = np.arange(0.0, 40.0 + 1e-9, em.DZ)
    n_eq = em.enskog_equilibrium(N, r["T"], grid)
    edges = np.arange(0.05, 8.05 + 1e-9, 0.5)
    n_mc = np.histogram(zs, edges)[0] * N / (zs.size * 0.5)
    n_bin = np.array([n_eq[(grid >= a) & (grid < b)].mean() for a, b in zip(edges[:-1], edges[1:])])
    np.testing.assert_allclose(n_mc, n_bin, rtol=0.04)
    # and the collisional force matters here: the ideal-gas barometric profile at T is far off
    ideal = np.exp(-0.5 * (edges[1:] + edges[:-1]) / r["T"])
    ideal *= n_mc[0] / ideal[0]
    assert np.max(np.abs(n_mc / ideal - 1.0)) > 0.1


def test_same_seed_same_result():
    a = em.solve_enskog(N, 0.9, 0.0, "static", 300, 8.0, 5, start=(np.full(300, 1.0), np.ones(300), np.ones(300)),
                        thermal_floor=T0)
    b = em.solve_enskog(N, 0.9, 0.0, "static", 300, 8.0, 5, start=(np.full(300, 1.0), np.ones(300), np.ones(300)),
                        thermal_floor=T0)
    assert a["T"] == b["T"] and a["h"] == b["h"] and a["D"] == b["D"] > 0.0
