"""Elastic hard disks reproduce the published equation of state of the fluid branch.

Reference: H. Liu, "Global equation of state and phase transitions of the hard disc systems",
arXiv:2010.10624 (2020), Eq. 1 (stable fluid), fitted to the high-precision molecular dynamics
data of Kolafa & Rottner (Mol. Phys. 104, 3435 (2006)) and Mak (PRE 73, 065104 (2006)):
    Z = (1 + eta^2/8 + eta^3/18 - 4 eta^4/21) / (1 - eta)^2.
Finite size: N = 2000 in NVT shifts Z by O(1/N) (well below 0.1% in the fluid); near the
fluid-hexatic region (eta = 0.65) the canonical finite-size effects discussed by Kolafa & Rottner
and the fit's own accuracy are larger, hence the wider bound there.
"""

import pytest

from vibrobed.simulation import Simulation


def liu_fluid_Z(eta: float) -> float:
    return (1 + eta**2 / 8 + eta**3 / 18 - 4 * eta**4 / 21) / (1 - eta) ** 2


@pytest.mark.parametrize(
    "phi,duration,tol",
    [(0.1, 1000.0, 0.003), (0.3, 300.0, 0.003), (0.5, 150.0, 0.003), (0.6, 100.0, 0.003), (0.65, 100.0, 0.006)],
)
def test_compressibility_factor_matches_published_eos(phi, duration, tol):
    sim = Simulation({"system": {"kind": "box", "n_disks": 2000, "phi": phi},
                      "run": {"seed": 11, "equilibrate": 40.0, "duration": duration, "sample_every": duration / 50}})
    s = sim.run_config()
    ref = liu_fluid_Z(phi)
    assert s["Z_err"] < 0.4 * tol * ref  # the run is long enough to resolve the tolerance
    assert abs(s["Z"] / ref - 1.0) < tol, (s["Z"], s["Z_err"], ref)
