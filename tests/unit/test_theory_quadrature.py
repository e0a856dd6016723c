"""Accuracy of the fixed Gauss-Legendre rule: the basis of the 1e-9 convergence claim."""

import numpy as np
import pytest
from scipy.integrate import quad

from vibrobed.theory import evaluate, get_closure, solve
from vibrobed.theory import quadrature, wall

NU0 = np.array([1e-8, 1e-3, 0.05, 0.3, 0.6, 0.8, 0.82])


@pytest.mark.parametrize("name", ["paper", "verlet-levesque", "henderson"])
def test_bed_integrals_converged_against_doubled_order(name):
    c = get_closure(name)
    nu0 = NU0 if name != "henderson" else np.append(NU0, 0.905)
    a = np.array(wall.bed_integrals(c, nu0, order=quadrature.DEFAULT_ORDER))
    b = np.array(wall.bed_integrals(c, nu0, order=2 * quadrature.DEFAULT_ORDER))
    assert np.max(np.abs(a / b - 1)) < 1e-13


@pytest.mark.parametrize("name", ["paper", "henderson"])
def test_bed_integrals_against_adaptive_quadrature(name):
    c = get_closure(name)
    ID, Ih, IR = wall.bed_integrals(c, NU0)
    for k, nu0 in enumerate(NU0):
        qd = quad(lambda s: float(c.g0(s) * s * c.df(s)), 0, nu0, epsabs=0, epsrel=1e-13, limit=200)[0]
        qh = quad(lambda s: float(c.Z(s) * c.df(s)), 0, nu0, epsabs=0, epsrel=1e-13, limit=200)[0]
        qr = quad(lambda s: float(2 * c.g0(s)), 0, nu0, epsabs=0, epsrel=1e-13, limit=200)[0]
        assert ID[k] == pytest.approx(qd, rel=1e-12)
        assert Ih[k] == pytest.approx(qh, rel=1e-12)
        assert IR[k] == pytest.approx(qr, rel=1e-12)


@pytest.mark.parametrize("U0", [0.175, 0.3, 1.0, 10.0])
def test_solution_converged_to_1e9_against_doubled_order(U0):
    base = solve(3.2, 1.0, 0.95, U0)
    fine = evaluate(3.2, 1.0, 0.95, U0, order=2 * quadrature.DEFAULT_ORDER)
    for key in ("T0", "nu0", "h", "S", "D", "Cpp"):
        assert getattr(base, key) == pytest.approx(float(fine[key]), rel=1e-11), key
