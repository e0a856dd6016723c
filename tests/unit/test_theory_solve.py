"""solve(): exact limits, conservation laws, the energy balance, symmetries, input errors."""

import math

import numpy as np
import pytest

from vibrobed.theory import (
    InfeasibleBedError,
    TheoryInputError,
    admissible_range,
    get_closure,
    rest_height,
    scan,
    solve,
)

CENTRAL = dict(N=3.2, g=1.0, e=0.95)
KEYS = ("T0", "nu0", "rho0", "h", "S", "D", "Cpp", "epsilon", "x")


# --- the low-density theory ---------------------------------------------------------------------
@pytest.mark.parametrize("N,g,e,U0", [(3.2, 1.0, 0.95, 1.0), (0.65, 25.0, 0.75, 3.0), (16.0, 0.04, 0.99, 0.2)])
def test_dilute_model_is_kumaran_closed_form(N, g, e, U0):
    s = solve(N, g, e, U0, model="dilute")
    T0 = 4 * math.sqrt(2) / math.pi * U0**2 / (N * (1 - e**2))
    assert s.T0 == pytest.approx(T0, rel=1e-15)
    z = np.linspace(0, 5 * s.z_max, 7)
    rho = N * g / T0 * np.exp(-g * z / T0)
    assert np.allclose(s.density(z), rho, rtol=1e-14, atol=0)
    assert s.h == pytest.approx(T0 / g, rel=1e-15)
    assert s.D == pytest.approx(math.sqrt(math.pi) / 2 * (1 - e**2) * N**2 * g * math.sqrt(T0), rel=1e-14)
    assert s.S == pytest.approx(s.D, rel=1e-14)
    assert s.Cpp == pytest.approx(math.sqrt(math.pi / 2) * (1 + e), rel=1e-14)
    assert s.epsilon == pytest.approx(math.pi * N * (1 - e**2) / (4 * math.sqrt(2)), rel=1e-14)


@pytest.mark.parametrize("mu", [None, 0.1])
@pytest.mark.parametrize("U0", [0.3, 1.0, 30.0])
def test_ideal_closure_equals_dilute_model_to_round_off(U0, mu):
    d = solve(3.2, 1.0, 0.95, U0, model="dilute", mu=mu)
    i = solve(3.2, 1.0, 0.95, U0, closure="ideal", mu=mu)
    for k in KEYS:
        assert getattr(i, k) == pytest.approx(getattr(d, k), rel=5e-14), k
    z = np.linspace(0, d.z_max, 9)
    assert np.allclose(i.profile(z), d.profile(z), rtol=5e-14)


@pytest.mark.parametrize("closure", ["paper", "verlet-levesque", "henderson"])
def test_dense_tends_to_dilute_as_the_bed_thins(closure):
    # at fixed U0, nu0 ~ N^2: the dense corrections vanish linearly in nu0
    errs = []
    for N in (1e-1, 1e-2, 1e-3):
        a = solve(N, 1.0, 0.95, 1.0, closure=closure)
        b = solve(N, 1.0, 0.95, 1.0, model="dilute")
        errs.append(abs(a.T0 / b.T0 - 1) / b.nu0)
        assert abs(a.h / b.h - 1) < 10 * b.nu0 and abs(a.Cpp / b.Cpp - 1) < 10 * b.nu0
    assert errs[-1] < 10 and np.ptp(errs[1:]) < 0.05 * errs[-1]  # the O(nu0) coefficient converges


def test_dilute_drag_closed_form():
    U0, g, mu = 5.0, 20.0, 0.1
    s = solve(20.0, g, U0=U0, mu=mu, model="dilute")
    T0 = (math.sqrt(2 / math.pi) * U0**2 * g / mu) ** (2 / 3)
    assert s.T0 == pytest.approx(T0, rel=1e-14)
    assert s.D == pytest.approx(2 * mu * 20.0 * T0, rel=1e-14) and s.S == pytest.approx(s.D, rel=1e-13)
    assert math.isnan(s.Cpp) and s.e is None


# --- the dense bed: balances -------------------------------------------------------------------
CASES = [
    dict(N=3.2, g=1.0, e=0.95, U0=1.0),
    dict(N=3.2, g=1.0, e=0.95, U0=0.2),
    dict(N=16.0, g=1.0, e=0.95, U0=2.0, closure="henderson"),
    dict(N=3.0, g=1.0, e=0.9055, U0=1.0, closure="verlet-levesque", drive="sine"),
    dict(N=20.0, g=20.0, U0=5.0, mu=0.1),
]


@pytest.mark.parametrize("case", CASES)
def test_energy_balance_and_wall_pressure_hold_at_the_solution(case):
    s = solve(**case)
    assert s.S == pytest.approx(s.D, rel=1e-12)
    c = get_closure(s.closure)
    # p(0) = rho0 T0 Z(nu0) carries the weight of the whole bed, N g
    assert s.rho0 * s.T0 * float(c.Z(s.nu0)) == pytest.approx(case["N"] * case["g"], rel=1e-13)
    if s.mu is not None:
        assert s.D == pytest.approx(2 * s.mu * s.N * s.T0, rel=1e-14)


@pytest.mark.parametrize("case", CASES)
def test_profile_is_inverse_of_height_and_decays_exponentially(case):
    s = solve(**case)
    assert s.profile(0.0) == pytest.approx(s.nu0, rel=1e-14)
    nu = s.nu0 * np.geomspace(1e-9, 1, 50)
    assert np.allclose(s.profile(s.height(nu)), nu, rtol=1e-11)
    z = np.linspace(0, s.z_max, 200)
    assert np.all(np.diff(s.profile(z)) < 0)
    far = 40 * s.decay_length + s.z_max
    assert s.profile(far) == pytest.approx(s.nu0 * math.exp(s.tail_offset - far / s.decay_length), rel=1e-10)
    assert s.profile(-1.0) == 0.0


def test_gravity_scales_out():
    # (g, U0) -> (k g, sqrt(k) U0): T0 -> k T0, same profile in z, same x and Cpp
    a = solve(3.2, 1.0, 0.95, 0.7)
    b = solve(3.2, 25.0, 0.95, 0.7 * 5.0)
    assert b.T0 == pytest.approx(25 * a.T0, rel=1e-13)
    for k in ("nu0", "h", "x", "Cpp", "epsilon"):
        assert getattr(b, k) == pytest.approx(getattr(a, k), rel=1e-12), k


def test_drives_only_change_the_mean_square_floor_velocity():
    a = solve(3.2, 1.0, 0.95, U0=1.0, drive="sine")
    b = solve(3.2, 1.0, 0.95, U2=0.5)
    # with the paper's source the asymmetric sawtooth is the symmetric one (<U^2> = U0^2); its own
    # exact source (the default, source="auto") is in test_theory_rising_floor.py
    c = solve(3.2, 1.0, 0.95, U0=1.0, drive="asymmetric-sawtooth", source="paper")
    d = solve(3.2, 1.0, 0.95, U0=1.0)
    assert a.T0 == pytest.approx(b.T0, rel=1e-15) and c.T0 == d.T0
    assert a.epsilon == pytest.approx(1.0 / a.T0)  # epsilon = U0^2 / T0 with the sine's amplitude


def test_denser_bed_is_colder_and_below_the_exponential():
    s = solve(3.0, 1.0, 0.9055, 1.0)  # Fig. 2 parameters
    d = solve(3.0, 1.0, 0.9055, 1.0, model="dilute")
    assert s.nu0 < d.nu0 and s.T0 < d.T0 * 1.5
    # excluded volume pushes the bed up: its centre of mass exceeds T0/g
    assert s.h > s.T0 / s.g


# --- rest height ---------------------------------------------------------------------------------
def test_rest_height_rows_of_close_packing():
    r = math.sqrt(3) / 2
    assert rest_height(1.0) == 0.0 and rest_height(0.65) == 0.0
    assert rest_height(2.0) == pytest.approx(r / 2)
    assert rest_height(3.2) == pytest.approx(r * (0 + 1 + 2 + 0.2 * 3) / 3.2)
    assert rest_height(0.8, sigma=2.0) == pytest.approx(2 * r * (0.6 * 1) / 1.6)  # 1.6 layers of diameter 2
    for n in (2.0, 3.0, 7.0):  # continuous across full rows
        assert rest_height(n - 1e-12) == pytest.approx(rest_height(n), abs=1e-9)
    assert np.allclose(rest_height(np.array([1.0, 2.0])), [0.0, r / 2])


# --- infeasible beds -----------------------------------------------------------------------------
def test_too_cold_bed_names_the_coldest_admissible_state():
    lim = admissible_range(3.2, 1.0, 0.95)
    with pytest.raises(InfeasibleBedError, match=r"too cold/heavy.*coldest admissible state has T0 = 0\.15") as ex:
        solve(3.2, 1.0, 0.95, 0.9 * float(lim["U0_min"]))
    assert ex.value.T0_min == pytest.approx(float(lim["T0_min"]))
    s = solve(3.2, 1.0, 0.95, float(lim["U0_min"]) * (1 + 1e-10))
    assert s.T0 == pytest.approx(float(lim["T0_min"]), rel=1e-4)
    assert s.nu0 == pytest.approx(lim["nu_limit"], rel=1e-4)
    assert any("fluid range" in w for w in s.warnings)


def test_too_heavy_bed_for_henderson_stops_at_close_packing():
    with pytest.raises(InfeasibleBedError, match="close packing"):
        solve(3.2, 1.0, 0.95, 0.01, closure="henderson")


def test_scan_coerces_infeasible_states():
    df = scan(3.2, 1.0, 0.95, np.array([0.01, 1.0]))
    assert list(df.feasible) == [False, True] and math.isnan(df.T0[0])
    with pytest.raises(InfeasibleBedError, match="state #0"):
        scan(3.2, 1.0, 0.95, np.array([0.01, 1.0]), errors="raise")


def test_scan_matches_solve_state_by_state():
    U0 = np.geomspace(0.18, 50, 40)
    df = scan(3.2, 1.0, 0.95, U0, warnings=True)
    for k in (0, 13, 39):
        s = solve(3.2, 1.0, 0.95, U0[k])
        for key in KEYS:
            assert df[key][k] == pytest.approx(getattr(s, key), rel=1e-13), key
        assert df.warnings[k] == "; ".join(s.warnings)
    many = scan(np.array([[3.2], [16.0]]), 1.0, np.array([0.95, 0.75]), 1.0)
    assert len(many) == 4 and many.N.tolist() == [3.2, 3.2, 16.0, 16.0]


# --- diagnostics ---------------------------------------------------------------------------------
def test_validity_warnings():
    assert solve(3.2, 1.0, 0.95, 1.0).warnings == ()
    assert any("sqrt(2) pi N sigma" in w for w in solve(0.65, 1.0, 0.95, 1.0).warnings)
    assert any("epsilon" in w for w in solve(16.0, 1.0, 0.95, 2.0).warnings)
    assert any("close packing" in w for w in solve(20, 20, U0=5, mu=0.1, model="dilute").warnings)


# --- bad input -----------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "kwargs,match",
    [
        (dict(N=3.2, g=1, e=1.2, U0=1), r"e \(coefficient of restitution\) must be in \(0, 1\]"),
        (dict(N=3.2, g=1, e=0.0, U0=1), r"e .* must be in \(0, 1\]"),
        (dict(N=3.2, g=1, e=1.0, U0=1), "e = 1 .* no steady state"),
        (dict(N=0, g=1, e=0.9, U0=1), r"N \(disks per unit width\) must be > 0"),
        (dict(N=-1, g=1, e=0.9, U0=1), r"N .* must be > 0"),
        (dict(N=3.2, g=-1, e=0.9, U0=1), r"g \(gravity.*must be > 0"),
        (dict(N=3.2, g=1, e=0.9, U0=-1), r"U0 .* must be > 0"),
        (dict(N=3.2, g=1, e=0.9, U0=0), r"U0 .* must be > 0"),
        (dict(N=3.2, g=1, e=0.9), "exactly one of U0"),
        (dict(N=3.2, g=1, e=0.9, U0=1, U2=1), "exactly one of U0"),
        (dict(N=3.2, g=1, e=0.9, U2=-1), r"U2 .* must be > 0"),
        (dict(N=3.2, g=1, U0=1), "e .* is required unless mu"),
        (dict(N=3.2, g=1, e=0.9, U0=1, mu=-0.1), r"mu .* must be >= 0"),
        (dict(N=3.2, g=1, e=0.9, U0=1, sigma=0), r"sigma .* must be > 0"),
        (dict(N=3.2, g=1, e=0.9, U0=1, closure="vdw"), "closure must be one of"),
        (dict(N=3.2, g=1, e=0.9, U0=1, drive="square"), "drive must be one of"),
        (dict(N=3.2, g=1, e=0.9, U0=1, model="exact"), "model must be one of"),
        (dict(N=float("nan"), g=1, e=0.9, U0=1), "N must be finite"),
        (dict(N=[1, 2], g=1, e=0.9, U0=1), "N must be a scalar"),
        (dict(N="three", g=1, e=0.9, U0=1), "N must be a real number"),
    ],
)
def test_bad_input_names_the_parameter_and_range(kwargs, match):
    with pytest.raises(TheoryInputError, match=match):
        solve(**kwargs)


def test_solution_is_frozen_and_serialisable():
    import dataclasses
    import json

    s = solve(3.2, 1.0, 0.95, 1.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.T0 = 1.0
    d = json.loads(json.dumps(s.to_dict()))
    assert d["T0"] == s.T0 and d["mu"] is None and d["closure"] == "paper"


@pytest.mark.parametrize("mu", [None, 0.3])
def test_length_unit_scales_out(mu):
    # sigma -> l sigma, N -> N/l, g -> l g, U0 -> l U0, mu fixed (a rate): T0 -> l^2 T0, heights -> l,
    # D -> l D, and nu0, x, Cpp unchanged (dimensional analysis with a fixed time unit)
    lam = 2.5
    a = solve(3.2, 1.0, 0.95, 0.8, mu=mu)
    b = solve(3.2 / lam, lam * 1.0, 0.95, lam * 0.8, sigma=lam, mu=mu)
    assert b.T0 == pytest.approx(lam**2 * a.T0, rel=1e-12)
    assert b.h == pytest.approx(lam * a.h, rel=1e-12) and b.h0 == pytest.approx(lam * a.h0, rel=1e-12)
    assert b.D == pytest.approx(lam * a.D, rel=1e-12)
    for k in ("nu0", "x", "epsilon"):
        assert getattr(b, k) == pytest.approx(getattr(a, k), rel=1e-12), k
    if mu is None:
        assert b.Cpp == pytest.approx(a.Cpp, rel=1e-12)
    assert b.profile(lam * 2.0) == pytest.approx(a.profile(2.0), rel=1e-11)
