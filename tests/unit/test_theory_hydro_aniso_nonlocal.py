"""Model `hydro-aniso` with collisions="nonlocal": Enskog's collisions between heights, two temperatures.

Physics asserted on the converged state (recomputed from the returned profile, not stored numbers):
the contact theorem n(0) Ty(0) = N g (no partner below the floor carries weight), the nonlocal
hydrostatic balance n Ty + P_c[n, (Tx + 3 Ty)/4] = g m, the dissipation the nonlocal collisions give
on the profile equal to the floor input (S = D), the layered bottom of a dense bed, the dilute beds
nearly unchanged, and clear errors for a bad option.  collisions="nonlocal-grad" (Grad's heat-flux
distribution in the same collisions): its energy balance (the dissipation with Grad's correction),
the contact theorem, and the dense Fig. 2 bed warmed to its simulated T and h.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from vibrobed.theory import TheoryInputError, solve
from vibrobed.theory.enskog_nonlocal import Pairs
from vibrobed.theory.hydro import HydroError
from vibrobed.theory.hydro_aniso import _AnisoProblem

FIG2 = dict(N=3.0, g=1.0, e=0.9055035818640249, U0=1.0)  # the dense bed of Fig. 2 (nu0 ~ 0.4 nonlocal)
DILUTE = dict(N=3.2, g=1.0, e=0.95, U0=3.3)  # the McNamara-Luding central set's dilute bed
FIG1 = dict(N=3.0, g=1.0, e=0.9055035818640249, U0=6.0)


@pytest.fixture(scope="module")
def dense():
    return solve(**FIG2, model="hydro-aniso", collisions="nonlocal")


@pytest.fixture(scope="module")
def dense_local():
    return solve(**FIG2, model="hydro-aniso")


def _grid_profile(s, z_max=30.0):
    z = np.arange(0.0, z_max, 1.0 / 40.0)
    return z, s.density(z), s.temperature_x(z), s.temperature_y(z)


def test_contact_theorem_floor_balance(dense, dense_local):
    # the floor carries the weight through kinetic contacts only: n(0) Ty(0) = N g
    n0 = 4.0 * dense.nu0 / math.pi
    # to the discretisation of the collision integrals (Newton's third law holds to ~1e-3 on the grid)
    assert n0 * dense.Ty_floor == pytest.approx(FIG2["N"] * FIG2["g"], rel=3e-3)
    assert dense.collisions == "nonlocal" and dense.nonlocal_iterations >= 2
    # the local model puts the Enskog pressure at the floor too: far from the contact theorem there
    assert 4.0 * dense_local.nu0 / math.pi * dense_local.Ty_floor < 0.8 * FIG2["N"] * FIG2["g"]
    assert dense_local.collisions == "local" and dense_local.nonlocal_iterations == 0


def test_energy_balance(dense):
    assert dense.D == pytest.approx(dense.S, rel=1e-5)
    assert abs(dense.q_top) < 1e-5 * dense.S


def test_nonlocal_hydrostatic_balance_of_the_returned_profile(dense):
    # Enskog's collisional pressure from the profile itself, at the pairs' (Tx + 3 Ty)/4: Pzz = g m
    z, n, Tx, Ty = _grid_profile(dense)
    P_c = Pairs(z, n, 0.25 * (Tx + 3.0 * Ty)).pressure()
    m = np.interp(z, dense.z_samples, dense.m_samples)
    inner = z < 25.0  # away from the end of the recomputation grid
    residual = (n * Ty + P_c - FIG2["g"] * m)[inner] / (FIG2["N"] * FIG2["g"])
    assert np.max(np.abs(residual)) < 2e-3
    # the local collisional pressure would not balance it: the correction is large near the floor
    pb = _AnisoProblem(FIG2["N"], FIG2["g"], FIG2["e"], 1.0, "paper", True)
    P_local = pb.pressure(n * math.pi / 4.0, Tx, Ty) - n * Ty
    assert np.max(np.abs(P_local - P_c)[inner]) > 0.2 * FIG2["N"] * FIG2["g"]


def test_dissipation_is_the_nonlocal_one_and_balances_the_input(dense):
    # recompute D = int R (-(Px + Py)) dz with R = W/(n chi T^(3/2)) of the profile's pairs at T
    z, n, Tx, Ty = _grid_profile(dense, z_max=float(dense.z_samples[-1]))
    T = 0.5 * (Tx + Ty)
    pairs = Pairs(z, n, T)
    R = pairs.dissipation_weight() / (n * pairs.chi_local * T**1.5)
    pb = _AnisoProblem(FIG2["N"], FIG2["g"], FIG2["e"], 1.0, "paper", True)
    chi = pb.c.state(n * math.pi / 4.0).g0
    Px, Py = pb.production(Tx, Ty, n, chi)
    D_nonlocal = float(np.trapezoid(-R * (Px + Py), z))
    D_local = float(np.trapezoid(-(Px + Py), z))
    assert D_nonlocal == pytest.approx(dense.S, rel=1e-3)  # on the recomputation grid, not the solver's
    assert R[0] < 0.7 and D_local > 1.05 * D_nonlocal  # the local rate overcounts the dense bottom


def test_layered_bottom(dense, dense_local):
    # a contact peak at the floor and a dip a diameter above it, then a second layer; the local model has
    # its minimum at the floor (no layer)
    z = np.arange(0.0, 3.0, 0.01)
    nu = dense.profile(z)
    i_dip = int(np.argmin(nu[z < 1.2]))
    assert 0.5 < z[i_dip] < 1.1
    assert nu[0] > 1.3 * nu[i_dip]
    assert nu[(z > 1.2) & (z < 2.0)].max() > 1.05 * nu[i_dip]
    nu_local = dense_local.profile(z)
    assert int(np.argmin(nu_local[z < 1.2])) == 0


@pytest.mark.parametrize("bed", [DILUTE, FIG1], ids=["central-U3.3", "fig1"])
def test_dilute_beds_change_by_less_than_a_percent(bed):
    a = solve(**bed, model="hydro-aniso")
    b = solve(**bed, model="hydro-aniso", collisions="nonlocal")
    for name in ("T", "h", "Cpp", "Tx", "Ty"):
        assert getattr(b, name) == pytest.approx(getattr(a, name), rel=0.01), name
    assert b.D == pytest.approx(b.S, rel=1e-5)


def test_bad_collisions_option_is_a_clear_error():
    with pytest.raises(TheoryInputError, match="collisions"):
        solve(**FIG2, model="hydro-aniso", collisions="nearby")
    with pytest.raises(TheoryInputError, match="ideal closure"):
        solve(**FIG2, model="hydro-aniso", collisions="nonlocal", closure="ideal")


TALL = dict(N=3.0, g=1.0, e=0.9909559393216522, U0=6.0)  # the eps = 0.03 bed, h ~ 1200 sigma


def test_tall_bed_cut_inside_the_bed():
    # the corrections' grid ends at its 200 sigma cap, where the bed is still nearly as dense as at the
    # floor: the pairs see the profile beyond the cut and P_c is the local pressure there, so the cut
    # leaves no free surface (before: no convergence)
    a = solve(**TALL, model="hydro-aniso")
    b = solve(**TALL, model="hydro-aniso", collisions="nonlocal")
    for name in ("T", "h", "Cpp", "Tx", "Ty"):  # dilute: measured 0.05 %
        assert getattr(b, name) == pytest.approx(getattr(a, name), rel=2e-3), name
    assert b.D == pytest.approx(b.S, rel=1e-5)
    # the floor's missing partners: the contact theorem holds nonlocally (measured 1e-5), locally the
    # Enskog pressure at the floor takes 0.37 % of the weight
    g_N = TALL["N"] * TALL["g"]
    assert 4.0 * b.nu0 / math.pi * b.Ty_floor == pytest.approx(g_N, rel=1e-3)
    assert 4.0 * a.nu0 / math.pi * a.Ty_floor < (1.0 - 2e-3) * g_N
    # smooth across the cut: the nonlocal/local density ratio does not jump there (measured 4e-6)
    z = np.array([190.0, 199.5, 200.5, 210.0])
    ratio = b.profile(z) / a.profile(z)
    assert np.max(np.abs(np.diff(ratio))) < 5e-5


def test_densest_asymmetric_bed():
    # central set, asymmetric sawtooth U0 = 0.36 (nu0 ~ 0.59, a layered bottom): solved since the
    # corrections of the relaxed density take the stiff layering out of the fixed point
    s = solve(N=3.2, g=1.0, e=0.95, U0=0.36, drive="asymmetric-sawtooth", model="hydro-aniso",
              collisions="nonlocal")
    assert s.nu0 > 0.5
    # the contact theorem to the grid's Newton's third law at a sharper contact peak (measured -3.1e-3)
    assert 4.0 * s.nu0 / math.pi * s.Ty_floor == pytest.approx(3.2, rel=5e-3)
    assert s.D == pytest.approx(s.S, rel=1e-5)


def test_the_local_solution_of_a_dense_floor_points_to_the_nonlocal_collisions():
    from vibrobed.theory import solve

    dense = solve(N=3.2, g=1.0, e=0.95, U0=0.92, model="hydro-aniso")  # nu0 = 0.23
    dilute = solve(N=3.2, g=1.0, e=0.95, U0=2.31, model="hydro-aniso")  # nu0 = 0.06
    assert any("collisions='nonlocal'" in w for w in dense.warnings)
    assert not any("nonlocal" in w for w in dilute.warnings)


# collisions "nonlocal-grad": Grad's heat-flux velocity distribution in the collisions between heights
@pytest.fixture(scope="module")
def dense_grad():
    return solve(**FIG2, model="hydro-aniso", collisions="nonlocal-grad")


def test_grad_energy_balance_and_contact_theorem(dense_grad):
    s = dense_grad
    assert s.collisions == "nonlocal-grad" and s.nonlocal_iterations >= 2
    # the dissipation includes Grad's correction of the productions: the input is balanced by it
    assert s.D == pytest.approx(s.S, rel=1e-4)
    assert abs(s.q_top) < 1e-5 * s.S
    assert 4.0 * s.nu0 / math.pi * s.Ty_floor == pytest.approx(FIG2["N"] * FIG2["g"], rel=3e-3)


def test_grad_heat_flux_warms_the_dense_bed_towards_the_simulation(dense, dense_grad):
    # The upward kinetic flux (qy > 0) of the Grad distribution, across the bottom's density gradient,
    # hands the vertical component's energy to x beyond the Gaussian (docs/validation.md, section 9):
    # the bed is warmer and its floor layer's Ty lower.  Simulated (validation.md section 7, full run):
    # T = 3.068 +- 0.002, h = 5.132 +- 0.003; the Gaussian nonlocal model is 4 % too cold.
    assert dense_grad.T > 1.03 * dense.T
    assert dense_grad.Ty_floor < dense.Ty_floor - 0.1
    assert dense_grad.T == pytest.approx(3.068, rel=0.015)
    assert dense_grad.h == pytest.approx(5.132, rel=0.015)


def test_grad_option_errors():
    with pytest.raises(TheoryInputError, match="ideal closure"):
        solve(**FIG2, model="hydro-aniso", collisions="nonlocal-grad", closure="ideal")
    with pytest.raises(TheoryInputError, match="collisions"):  # the isotropic model has no component fluxes
        solve(**FIG2, model="hydro", collisions="nonlocal-grad")


def test_a_failed_nonlocal_stage_is_a_clear_error_naming_it(monkeypatch):
    """Where the fixed point's collocation fails (the densest central beds: U0 <= 0.43), the error names
    the stage and why, not the local model's 'too cold/heavy' (forced here: the real failure takes ~20 s)."""
    import scipy.integrate

    from vibrobed.theory import hydro_aniso

    real_bvp, real_fixed_point, inside = scipy.integrate.solve_bvp, hydro_aniso._nonlocal_fixed_point, []

    def failing_bvp(*args, **kwargs):
        out = real_bvp(*args, **kwargs)
        if inside:
            out.success, out.message = False, "The maximum number of mesh nodes is exceeded."
        return out

    def fixed_point(*args, **kwargs):
        inside.append(True)
        return real_fixed_point(*args, **kwargs)

    monkeypatch.setattr(scipy.integrate, "solve_bvp", failing_bvp)
    monkeypatch.setattr(hydro_aniso, "_nonlocal_fixed_point", fixed_point)
    with pytest.raises(HydroError, match="the nonlocal collision terms.*too dense for Enskog's collisions between"):
        solve(**FIG2, model="hydro-aniso", collisions="nonlocal")
