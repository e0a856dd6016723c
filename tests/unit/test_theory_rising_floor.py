"""The asymmetric sawtooth's exact source: S = N g U0 (source="rising-floor", the default for that drive).

Every floor contact happens while the floor rises at +U0 (it returns instantly, so it is never met
moving down), and in steady state the mean floor force per unit width is the weight N g: the
floor's work rate is exactly N g U0.  The theory balances it against the dissipation.
"""

import math

import numpy as np
import pytest

from vibrobed.theory import InfeasibleBedError, TheoryInputError, admissible_range, family, scan, solve
from vibrobed.theory import wall
from vibrobed.theory.closures import get_closure
from vibrobed.theory.quadrature import nodes

ASYM = "asymmetric-sawtooth"


def test_auto_source_picks_the_rising_floor_for_the_asymmetric_sawtooth_only():
    assert solve(3.2, 1.0, 0.95, 1.0, drive=ASYM).source == "rising-floor"
    for drive in ("symmetric-sawtooth", "sine"):
        assert solve(3.2, 1.0, 0.95, 1.0, drive=drive).source == "paper"
    assert solve(3.2, 1.0, 0.95, 1.0, drive=ASYM, source="paper").source == "paper"


@pytest.mark.parametrize("N, e, U0", [(3.2, 0.95, 1.0), (1.0, 0.98, 0.3), (16.0, 0.75, 7.0)])
def test_dilute_closed_form(N, e, U0):
    # N g U0 = (sqrt(pi)/2) sigma (1-e^2) N^2 g T0^(1/2)  =>  T0 = (2 U0 / (sqrt(pi) sigma (1-e^2) N))^2
    for g, sigma in ((1.0, 1.0), (7.0, 0.5)):
        s = solve(N, g, e, U0, sigma=sigma, drive=ASYM, model="dilute")
        T0 = (2 * U0 / (math.sqrt(math.pi) * sigma * (1 - e**2) * N)) ** 2
        assert s.T0 == pytest.approx(T0, rel=1e-15)
        assert s.S == N * g * U0
        assert s.D == pytest.approx(s.S, rel=1e-14)
        assert s.nu0 == pytest.approx(math.pi * sigma**2 * N * g / (4 * T0), rel=1e-15)


def test_dilute_drag_closed_form():
    s = solve(2.0, 3.0, U0=1.5, mu=0.2, drive=ASYM, model="dilute")
    assert s.T0 == pytest.approx(3.0 * 1.5 / (2 * 0.2), rel=1e-15)  # N g U0 = 2 mu N T0
    assert s.D == pytest.approx(s.S, rel=1e-15) and s.S == 2.0 * 3.0 * 1.5


@pytest.mark.parametrize("U0", [0.01, 0.3, 2.0])
def test_ideal_closure_equals_the_dilute_closed_form(U0):
    for mu in (None, 0.1):
        a = solve(3.2, 1.0, 0.95, U0, drive=ASYM, closure="ideal", mu=mu)
        b = solve(3.2, 1.0, 0.95, U0, drive=ASYM, model="dilute", mu=mu)
        for k in ("T0", "nu0", "h", "D", "Cpp"):
            assert getattr(a, k) == pytest.approx(getattr(b, k), rel=1e-13), k


CASES = [
    dict(N=3.2, g=1.0, e=0.95, U0=1.0),
    dict(N=3.2, g=1.0, e=0.95, U0=0.0677),  # near the coldest admissible state (nu0 = 0.82)
    dict(N=16.0, g=1.0, e=0.95, U0=1.5, closure="henderson"),
    dict(N=3.0, g=1.0, e=0.9055, U0=1.0, closure="verlet-levesque"),
    dict(N=20.0, g=20.0, e=0.9, U0=5.0, mu=0.1),
]


@pytest.mark.parametrize("case", CASES)
def test_source_is_the_weight_times_U0_and_balances_the_dissipation(case):
    s = solve(**case, drive=ASYM)
    c = get_closure(s.closure)
    assert s.S == pytest.approx(s.N * s.g * s.U0, rel=1e-15)
    # wall pressure p(0) = rho0 T0 Z(nu0) = N g (mass conservation)
    assert s.rho0 * s.T0 * float(c.Z(s.nu0)) == pytest.approx(s.N * s.g, rel=1e-13)
    # dissipation recomputed from the profile by quadrature in z (independent of the nu integrals)
    zq, wq = nodes(0.0, s.z_max * 4, log_map=False, order=400)
    rho = np.asarray(s.density(zq))
    D0 = math.sqrt(math.pi) * s.sigma * (1 - s.e**2) * s.T0**1.5 * float(np.sum(wq * c.g0(rho * math.pi / 4 * s.sigma**2) * rho**2))
    if s.mu is None:
        assert s.D == pytest.approx(s.S, rel=1e-12)
        assert D0 == pytest.approx(s.D, rel=1e-8)
    else:
        assert s.D == pytest.approx(2 * s.mu * s.N * s.T0, rel=1e-15)
        assert s.T0 == pytest.approx(s.g * s.U0 / (2 * s.mu), rel=1e-13)  # explicit with drag
        assert s.D_collisional == pytest.approx(D0, rel=1e-8)


def test_rising_floor_is_hotter_than_the_paper_source_by_about_eps_to_minus_half():
    # dilute: N g U0 / S0 = sqrt(pi/8) eps^(-1/2) with the paper's eps, and T0 ~ S^2
    a = solve(3.2, 1.0, 0.95, 1.0, drive=ASYM, model="dilute")
    p = solve(3.2, 1.0, 0.95, 1.0, drive=ASYM, model="dilute", source="paper")
    assert a.T0 / p.T0 == pytest.approx(math.pi / (8 * p.epsilon), rel=1e-14)
    # the dense central bed: the numbers compared with the simulation in tests/validation
    d = solve(3.2, 1.0, 0.95, 1.0, drive=ASYM)
    assert 2.5 < d.T0 / solve(3.2, 1.0, 0.95, 1.0, drive=ASYM, source="paper").T0 < 2.6


def test_gravity_scales_out():
    # (g, U0) -> (k g, sqrt(k) U0): T0 -> k T0, same nu0, x, Cpp (the rising-floor K ~ sqrt(g)/U0)
    a = solve(3.2, 1.0, 0.95, 0.7, drive=ASYM)
    b = solve(3.2, 25.0, 0.95, 0.7 * 5.0, drive=ASYM)
    assert b.T0 == pytest.approx(25 * a.T0, rel=1e-13)
    for k in ("nu0", "x", "Cpp", "epsilon"):
        assert getattr(b, k) == pytest.approx(getattr(a, k), rel=1e-12), k


@pytest.mark.parametrize("closure", ["paper", "verlet-levesque", "henderson"])
@pytest.mark.parametrize("mech", [wall.RISING_FLOOR, wall.PRESSURE])
def test_balance_increases_up_to_the_closure_limit(closure, mech):
    c = get_closure(closure)
    top, reason = wall.limit(closure, mech)
    # Chi = f^(5/2)/I_D and f contain f' in their derivative: they stop exactly where nu Z peaks
    assert top == pytest.approx(min(c.nu_max, 0.9069), rel=1e-4)
    assert reason == ("close packing" if closure == "henderson" else "nu Z(nu) peaks")
    nu = np.concatenate([np.geomspace(1e-8, 0.05, 200), np.linspace(0.05, top, 20001)[1:-1]])
    v, dv = wall.log_balance(c, mech, nu)
    assert (np.diff(v) > 0).all() and (dv > 0).all()
    # dilute exponents: Chi ~ 2 nu^(1/2), f ~ nu
    assert dv[0] == pytest.approx(wall.DILUTE_SLOPE[mech], rel=1e-6)
    assert math.exp(v[0]) == pytest.approx(2 * 1e-8**0.5 if mech == wall.RISING_FLOOR else 1e-8, rel=1e-6)


@pytest.mark.parametrize("closure", ["paper", "verlet-levesque", "henderson"])
@pytest.mark.parametrize("mu", [None, 0.1])
def test_too_cold_bed_names_the_coldest_admissible_state(closure, mu):
    lim = admissible_range(3.2, 1.0, 0.95, drive=ASYM, closure=closure, mu=mu)
    hot = solve(3.2, 1.0, 0.95, lim["U0_min"] * (1 + 1e-9), drive=ASYM, closure=closure, mu=mu)
    assert hot.T0 == pytest.approx(lim["T0_min"], rel=1e-6)
    assert hot.nu0 == pytest.approx(lim["nu_limit"], rel=1e-3)
    assert lim["U2_min"] == pytest.approx(lim["U0_min"] ** 2, rel=1e-15)
    with pytest.raises(InfeasibleBedError, match="too cold.*source 'rising-floor'") as err:
        solve(3.2, 1.0, 0.95, lim["U0_min"] * (1 - 1e-6), drive=ASYM, closure=closure, mu=mu)
    assert err.value.U0_min == pytest.approx(lim["U0_min"], rel=1e-12)
    assert err.value.T0_min == pytest.approx(lim["T0_min"], rel=1e-12)


def test_scan_is_vectorised_and_matches_solve():
    lim = admissible_range(3.2, 1.0, 0.95, drive=ASYM)["U0_min"]
    U0 = np.concatenate([[0.5 * lim], lim * (1 + np.geomspace(1e-10, 1e4, 40))])
    for mu in (None, 0.05):
        u = U0 if mu is None else U0 * admissible_range(3.2, 1.0, 0.95, drive=ASYM, mu=mu)["U0_min"] / lim
        df = scan(3.2, 1.0, 0.95, U0=u, drive=ASYM, mu=mu)
        assert (df.source == "rising-floor").all()
        assert not df.feasible[0] and np.isnan(df.T0[0]) and np.isnan(df.S[0])
        ok = df[df.feasible]
        assert len(ok) == 40
        assert np.allclose(ok.S, 3.2 * ok.U0, rtol=1e-15)
        assert np.allclose(ok.D, ok.S, rtol=1e-12)
        assert (np.diff(ok.T0) > 0).all() and (np.diff(ok.nu0) < 0).all()
        for row in ok.iloc[::7].itertuples():
            s = solve(3.2, 1.0, 0.95, row.U0, drive=ASYM, mu=mu)
            assert s.T0 == pytest.approx(row.T0, rel=1e-12) and s.nu0 == pytest.approx(row.nu0, rel=1e-12)


def test_paper_source_is_the_old_behaviour():
    # source="paper": S0 = 2 sqrt(2/pi) T0^(1/2) <U^2> g0 rho0 with <U^2> = U0^2 -- the symmetric sawtooth
    U0 = np.array([0.3, 1.0, 4.0])
    a = scan(3.2, 1.0, 0.95, U0=U0, drive=ASYM, source="paper")
    b = scan(3.2, 1.0, 0.95, U0=U0)
    for k in ("T0", "nu0", "h", "S", "D", "Cpp"):
        assert np.array_equal(a[k], b[k]), k
    s = solve(3.2, 1.0, 0.95, 1.0, drive=ASYM, source="paper")
    assert s.T0 == pytest.approx(5.5815008393, rel=1e-10)  # docs/theory.md, the central bed
    g0 = float(get_closure("paper").g0(s.nu0))
    assert s.S == pytest.approx(2 * math.sqrt(2 / math.pi) * math.sqrt(s.T0) * 1.0 * g0 * s.rho0, rel=1e-14)


def test_family_with_the_asymmetric_drive_spans_the_admissible_range():
    fam = family(n=20, drive=ASYM)
    assert fam.feasible.all() and (fam.source == "rising-floor").all()
    assert np.allclose(fam.S, fam.N * fam.g * fam.U0, rtol=1e-15)
    central = fam[fam.set == "central"]
    assert central.x.max() > 250  # up to a dilute bed h ~ 300 sigma
    assert central.nu0.max() > 0.8


@pytest.mark.parametrize("kwargs, match", [
    (dict(source="exact"), "source must be one of"),
    (dict(source="rising-floor", drive="sine"), "source 'rising-floor'.*asymmetric-sawtooth"),
    (dict(source="rising-floor", drive="symmetric-sawtooth"), "drive 'symmetric-sawtooth'"),
])
def test_bad_source_names_the_parameter(kwargs, match):
    with pytest.raises(TheoryInputError, match=match):
        solve(3.2, 1.0, 0.95, 1.0, **kwargs)
    with pytest.raises(TheoryInputError, match=match):
        scan(3.2, 1.0, 0.95, U0=[1.0, 2.0], **kwargs)


@pytest.mark.parametrize("U0", [0.08, 0.5, 1.0, 5.0])
def test_states_are_those_of_the_paper_source_at_the_same_temperature(U0):
    # The source only changes which T0 a given U0 reaches: the state (profile, x, Cpp) is a function
    # of T0 alone, so Cpp(x) is the same curve for both sources (the paper's Sec. 5 statement).
    a = solve(3.2, 1.0, 0.95, U0, drive=ASYM)
    g0 = float(get_closure("paper").g0(a.nu0))
    U2 = a.D / (2 * math.sqrt(2 / math.pi) * math.sqrt(a.T0) * g0 * a.rho0)  # S0(T0) = D0(T0)
    b = solve(3.2, 1.0, 0.95, U2=U2)
    for k in ("T0", "nu0", "h", "x", "D", "Cpp"):
        assert getattr(b, k) == pytest.approx(getattr(a, k), rel=1e-11), k
