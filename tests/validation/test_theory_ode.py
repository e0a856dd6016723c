"""The quadrature solution against an independent ODE integration of the momentum balance.

Integrates d ln p / dz = -rho g / p upward from the wall with scipy's DOP853 at tight tolerance,
inverting the equation of state p = rho T0 Z(nu) by root-finding at every step (no use of the
quadrature, of z(nu) or of f'), together with the mass, the first moment and the dissipation
integral.  Agreement to 1e-9 relative checks p(0) = N g (mass conservation), the profile, the
centre of mass, and S0 = D0.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from vibrobed.theory import get_closure, solve

CASES = [
    dict(N=3.2, g=1.0, e=0.95, U0=1.0),
    dict(N=3.2, g=1.0, e=0.95, U0=0.18),  # near the coldest admissible state
    dict(N=3.0, g=1.0, e=0.9055, U0=1.0, closure="verlet-levesque"),
    dict(N=16.0, g=1.0, e=0.95, U0=1.5, closure="henderson"),
    dict(N=20.0, g=20.0, e=0.9, U0=5.0, mu=0.1),
    # the asymmetric sawtooth's source N g U0 (source="auto" -> "rising-floor")
    dict(N=3.2, g=1.0, e=0.95, U0=1.0, drive="asymmetric-sawtooth"),
    dict(N=3.2, g=1.0, e=0.95, U0=0.0677, drive="asymmetric-sawtooth"),  # nu0 = 0.823, near the nu Z peak 0.826
    dict(N=16.0, g=1.0, e=0.95, U0=1.5, closure="henderson", drive="asymmetric-sawtooth"),
    dict(N=20.0, g=20.0, e=0.9, U0=5.0, mu=0.1, drive="asymmetric-sawtooth"),
]


def integrate_bed(s, c):
    T0, sigma = s.T0, s.sigma
    area = math.pi * sigma**2 / 4
    top = min(c.nu_limit, 0.95)

    def nu_of_p(p):  # invert f(nu) = nu Z(nu) = area p / T0
        q = area * p / T0
        return brentq(lambda v: float(c.f(v)) - q, 0.0, min(q, top), xtol=1e-300, rtol=1e-15, maxiter=500)

    def rhs(z, y):
        p = math.exp(y[0])
        nu = nu_of_p(p)
        rho = nu / area
        return [-rho * s.g / p, rho, z * rho, float(c.g0(nu)) * rho**2]

    L = T0 / s.g
    p0 = s.rho0 * T0 * float(c.Z(s.nu0))  # wall pressure of the solver's wall density
    z_end = s.height(1e-12 * s.nu0)
    sol = solve_ivp(rhs, (0.0, z_end), [math.log(p0), 0.0, 0.0, 0.0], method="DOP853", rtol=1e-13,
                    atol=[1e-14, 1e-14 * s.N, 1e-14 * s.N * s.h, 1e-14 * s.rho0**2 * L],
                    dense_output=True)
    assert sol.success
    M, Mz, ID = sol.y[1:, -1]
    rho_end = nu_of_p(math.exp(sol.y[0, -1])) / area
    # ideal-gas tail above z_end (nu < 1e-12 nu0 there)
    M += rho_end * L
    Mz += rho_end * L * (z_end + L)
    ID += rho_end**2 * L / 2
    return sol, nu_of_p, M, Mz, ID


@pytest.mark.parametrize("case", CASES)
def test_quadrature_solution_matches_ode_integration(case):
    s = solve(**case)
    c = get_closure(s.closure)
    sol, nu_of_p, M, Mz, ID = integrate_bed(s, c)
    # mass conservation: the bed holds N disks per unit width
    assert M == pytest.approx(s.N, rel=1e-12)
    # centre of mass
    assert Mz / M == pytest.approx(s.h, rel=1e-11)
    # profile at many heights
    z = np.linspace(0, s.z_max, 25)
    nu_ode = np.array([nu_of_p(math.exp(sol.sol(zz)[0])) for zz in z])
    assert np.allclose(s.profile(z), nu_ode, rtol=1e-11, atol=0)
    # the energy balance with the ODE's dissipation integral
    if s.mu is None:
        D0 = math.sqrt(math.pi) * s.sigma * (1 - s.e**2) * s.T0**1.5 * ID
        assert D0 == pytest.approx(s.D, rel=1e-11)
        assert D0 == pytest.approx(s.S, rel=1e-11)
    else:
        assert s.D_collisional == pytest.approx(math.sqrt(math.pi) * s.sigma * (1 - s.e**2) * s.T0**1.5 * ID, rel=1e-11)
