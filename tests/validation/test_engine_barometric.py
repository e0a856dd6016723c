"""Undriven elastic bed on a static floor: equilibrium under gravity.

Checks (n = 100 disks on width 50, i.e. 2 layers, hot enough to stay fluid):
- the kinetic temperature is the same low and high in the bed (equilibrium);
- the dilute top follows the barometric law rho ~ exp(-g z / T);
- away from the floor's contact layer the profile follows the local-density (hydrostatic)
  solution dp/dz = -rho g with the published hard-disk equation of state p = rho T Z(nu)
  (Liu, arXiv:2010.10624), and does so better than the ideal-gas barometric profile.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from vibrobed.simulation import Simulation

N_DISKS, WIDTH, G = 100, 50.0, 1.0


def liu_Z(nu):
    return (1 + nu**2 / 8 + nu**3 / 18 - 4 * nu**4 / 21) / (1 - nu) ** 2


def hydrostatic_profile(T, n_per_width, z_max=80.0, eos=liu_Z):
    """Area fraction nu(z) with d(rho T Z)/dz = -rho g and the integral of rho equal to N."""
    def rhs(z, y):
        nu = max(y[0], 1e-300)
        d = 1e-6 * nu
        dp = ((nu + d) * eos(nu + d) - (nu - d) * eos(nu - d)) / (2 * d) * T * 4 / math.pi
        return [-(4 * nu / math.pi) * G / dp]

    z = np.linspace(0.0, z_max, 8001)

    def solve(nu0):
        return solve_ivp(rhs, [0, z_max], [nu0], dense_output=True, rtol=1e-10, atol=1e-14)

    def excess(nu0):
        return np.trapezoid(solve(nu0).sol(z)[0] * 4 / math.pi, z) - n_per_width

    return solve(brentq(excess, 1e-6, 0.8)).sol


@pytest.fixture(scope="module")
def equilibrium():
    sim = Simulation({"system": {"kind": "bed", "n_disks": N_DISKS, "width": WIDTH},
                      "physics": {"e": 1.0, "tc": 0.0, "T": 6.0, "g": G}, "drive": {"waveform": "static"},
                      "run": {"seed": 1}})
    sim.run(until=100.0)
    bins = np.linspace(0.0, 40.0, 81)
    counts = np.zeros(80)
    t_low, t_high = [], []
    n_samples = 4000
    for k in range(n_samples):
        sim.run(until=100.0 + 0.5 * (k + 1), sync=False)
        z = sim.positions()[:, 1] - 0.5
        v = sim.velocities()
        counts += np.histogram(z, bins)[0]
        low = z < np.median(z)
        t_low.append(0.5 * np.mean(np.sum(v[low] ** 2, axis=1)))
        t_high.append(0.5 * np.mean(np.sum(v[~low] ** 2, axis=1)))
    rho = counts / n_samples / WIDTH / np.diff(bins)
    zc = 0.5 * (bins[1:] + bins[:-1])
    T = sim.kinetic_energy() / N_DISKS  # conserved total energy: T fluctuates little
    return dict(zc=zc, rho=rho, T_low=np.mean(t_low), T_high=np.mean(t_high), T=0.5 * (np.mean(t_low) + np.mean(t_high)))


def test_temperature_is_uniform_in_height(equilibrium):
    assert equilibrium["T_high"] == pytest.approx(equilibrium["T_low"], rel=0.03)


def test_dilute_top_is_barometric(equilibrium):
    zc, rho, T = equilibrium["zc"], equilibrium["rho"], equilibrium["T"]
    sel = (zc > 10) & (zc < 20)
    slope = np.polyfit(zc[sel], np.log(rho[sel]), 1)[0]
    assert slope == pytest.approx(-G / T, rel=0.06)


def test_profile_follows_hard_disk_hydrostatics_better_than_ideal_gas(equilibrium):
    zc, rho, T = equilibrium["zc"], equilibrium["rho"], equilibrium["T"]
    nu = rho * math.pi / 4
    sel = (zc > 1.5) & (zc < 12)  # above the floor's contact layer, where the bed is still dense
    dense = hydrostatic_profile(T, N_DISKS / WIDTH)(zc[sel])[0]
    ideal = hydrostatic_profile(T, N_DISKS / WIDTH, eos=lambda nu: 1.0 + 0 * nu)(zc[sel])[0]
    err_dense = np.mean(np.abs(nu[sel] / dense - 1))
    err_ideal = np.mean(np.abs(nu[sel] / ideal - 1))
    print(f"dense {err_dense:.3f} ideal {err_ideal:.3f}")
    # The local-density solution misses the floor's layering (excess density in the contact
    # layer, not a fluid-EOS effect), which costs a few % of the disks above it.
    assert err_dense < 0.07
    assert err_dense < 0.25 * err_ideal
