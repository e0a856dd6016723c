"""Closures: known expansions and closed forms, analytic derivatives, admissible density range."""

import math

import numpy as np
import pytest

from vibrobed.theory import CLOSURES, NU_CLOSE_PACKING, get_closure
from vibrobed.theory import wall

VIRIAL = ["paper", "verlet-levesque", "henderson"]
NU = np.linspace(1e-3, 0.8, 400)


@pytest.mark.parametrize("name", VIRIAL)
def test_second_virial_coefficient_is_exact(name):
    # Z = 1 + B2 rho + ..., B2 rho = 2 nu for disks, so g0(0) = 1 exactly.
    c = get_closure(name)
    nu = np.array([1e-6, 1e-7])
    assert np.allclose(c.g0(nu), 1.0, atol=1e-5)
    assert np.allclose((c.Z(nu) - 1.0) / nu, 2.0, atol=1e-5)


@pytest.mark.parametrize("name", VIRIAL)
def test_first_order_of_g0_is_25_over_16_close_to_exact_third_virial(name):
    # All three share g0 = 1 + (25/16) nu + O(nu^2); the exact hard-disk value is
    # B3/B2^2 = 4/3 - sqrt(3)/pi, i.e. g0 = 1 + 2(4/3 - sqrt3/pi) nu = 1 + 1.5640 nu.
    c = get_closure(name)
    nu = np.array([1e-4, 2e-4])
    slope = (c.g0(nu) - 1.0) / nu
    # remove the O(nu) remainder by Richardson extrapolation
    first = 2 * slope[0] - slope[1]
    assert first == pytest.approx(25.0 / 16.0, rel=1e-6)
    exact = 2.0 * (4.0 / 3.0 - math.sqrt(3.0) / math.pi)
    assert first == pytest.approx(exact, rel=2e-3)


@pytest.mark.parametrize("name", VIRIAL)
def test_second_order_of_g0_and_virial_series_of_Z(name):
    # g0 = 1 + (25/16) nu + (17/8) nu^2 + O(nu^3) for all three (they differ from O(nu^3) on), so
    # Z = 1 + 2 nu + (25/8) nu^2 + (17/4) nu^3 + ...: against the exact hard-disk virial series
    # 1 + 2 nu + 3.1280 nu^2 + 4.2578 nu^3 (B3/B2^2 = 4/3 - sqrt3/pi, B4/B2^3 = 0.53223).
    c = get_closure(name)
    nu = 1e-3
    second = (float(c.g0(nu)) - 1.0 - 25.0 / 16.0 * nu) / nu**2
    assert second == pytest.approx(17.0 / 8.0, abs=2e-2)
    b3 = 4 * (4.0 / 3.0 - math.sqrt(3.0) / math.pi)
    assert 25.0 / 8.0 == pytest.approx(b3, rel=1e-3)


def test_henderson_equation_of_state_closed_form():
    c = get_closure("henderson")
    assert np.allclose(c.Z(NU), (1.0 + NU**2 / 8.0) / (1.0 - NU) ** 2, rtol=1e-14)


def test_paper_and_verlet_levesque_differ_only_in_the_cubic_term():
    p, vl, h = (get_closure(n) for n in ("paper", "verlet-levesque", "henderson"))
    assert np.allclose(h.g0(NU) - p.g0(NU), NU**3 / (64 * (1 - NU) ** 4), rtol=1e-12)
    assert np.allclose(h.g0(NU) - vl.g0(NU), NU**3 / (128 * (1 - NU) ** 4), rtol=1e-12)
    # the printed formula of the paper, verbatim
    printed = (16 - 7 * NU - NU**3 / (4 * (1 - NU) ** 2)) / (16 * (1 - NU) ** 2)
    assert np.allclose(p.g0(NU), printed, rtol=1e-13)


@pytest.mark.parametrize("name", sorted(CLOSURES))
def test_analytic_derivatives_match_complex_free_central_differences(name):
    c = get_closure(name)
    h = 1e-6
    fd_g0 = (c.g0(NU + h) - c.g0(NU - h)) / (2 * h)
    fd_Z = (c.Z(NU + h) - c.Z(NU - h)) / (2 * h)
    assert np.allclose(c.dg0(NU), fd_g0, rtol=1e-7, atol=1e-9)
    assert np.allclose(c.dZ(NU), fd_Z, rtol=1e-7, atol=1e-9)
    st = c.state(NU)
    assert np.allclose(st.df, st.Z + NU * st.dZ) and np.allclose(st.f, NU * st.Z)


def test_ideal_closure_is_the_ideal_gas():
    c = get_closure("ideal")
    assert np.all(c.Z(NU) == 1.0) and np.all(c.g0(NU) == 1.0) and np.all(c.df(NU) == 1.0)


def test_paper_closure_pressure_has_its_maximum_near_0826():
    c = get_closure("paper")
    assert 0.82 < c.nu_max < 0.83
    assert abs(float(c.df(c.nu_max))) < 1e-9
    assert float(c.df(c.nu_max - 1e-3)) > 0 > float(c.df(c.nu_max + 1e-3))


def test_henderson_limited_by_close_packing():
    assert get_closure("henderson").nu_limit == pytest.approx(NU_CLOSE_PACKING)


@pytest.mark.parametrize("name", VIRIAL)
@pytest.mark.parametrize("mech", [wall.COLLISIONAL, wall.DRAG])
def test_energy_balance_is_monotone_on_the_physical_branch(name, mech):
    nu_lim, _ = wall.limit(name, mech)
    nu = np.linspace(1e-4, nu_lim * (1 - 1e-9), 3000)
    val, dval = wall.log_balance(get_closure(name), mech, nu)
    assert np.all(np.diff(val) > 0) and np.all(dval > 0)
    # beyond the limit the balance turns back (paper, VL) or close packing is reached (Henderson)
    c = get_closure(name)
    if nu_lim < NU_CLOSE_PACKING:
        assert float(wall.log_balance(c, mech, nu_lim + 1e-3)[1]) < 0
    assert nu_lim <= c.nu_max


def test_unknown_closure_named_in_error():
    with pytest.raises(ValueError, match="closure must be one of"):
        get_closure("carnahan")
