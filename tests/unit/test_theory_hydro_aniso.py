"""Model `hydro-aniso` (two component temperatures): collision integral, equations, conservation, limits.

Physics asserted, no stored numbers: the anisotropic-Gaussian production agrees with a Monte Carlo of
the Boltzmann collision integral; the returned profile satisfies the equations, holds N disks and
dissipates what the floor puts in; the elastic static bed is the isotropic barometric profile of the
dense theory; the model reduces to the dense leading order as 1 - e -> 0; the vertical pressure
relation g h = <Ty> + <(Z-1)(Tx+3Ty)/4> holds; a floor that feeds the vertical component makes Ty > Tx.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from vibrobed.theory import InfeasibleBedError, TheoryInputError, solve
from vibrobed.theory.hydro_aniso import (
    GaussianProduction,
    _AnisoProblem,
    exchange_rate,
    gaussian_production,
    production_series,
)
from vibrobed.theory.transport import Coefficients, dimensional, sonine_a2

FIG1 = dict(N=3.0, g=1.0, e=0.905504, U0=6.0)  # dilute bed of the paper's Fig. 1
FIG2 = dict(N=3.0, g=1.0, e=0.905504, U0=1.0)  # dense bed of Fig. 2
CENTRAL = dict(N=3.2, g=1.0, e=0.95, U0=1.0)


@pytest.fixture(scope="module", params=["fig1", "fig2", "central", "fig1-grad-split"])
def state(request):
    kw = {"fig1": FIG1, "fig2": FIG2, "central": CENTRAL, "fig1-grad-split": FIG1}[request.param]
    return solve(**kw, model="hydro-aniso", flux="grad-split" if request.param.endswith("split") else "moment")


# --- the collision integral ---------------------------------------------------------------------

def _monte_carlo_production(Tx, Ty, e, samples, rng):
    """(Px, Py) and their standard errors for n = chi = sigma = 1, straight from the collision rule.

    C[psi] = (sigma chi/2) n^2 <int dk Theta(k.g)(k.g) [psi(v1') + psi(v2') - psi(v1) - psi(v2)]>,
    v1' = v1 - (1+e)/2 (k.g) k, v2' = v2 + (1+e)/2 (k.g) k, with v1, v2 drawn from the Gaussian and
    k uniform on the circle (int dk = 2 pi <.>_k); P = C[v_i^2]/2.
    """
    sd = np.sqrt([Tx, Ty])
    v1 = rng.standard_normal((samples, 2)) * sd
    v2 = rng.standard_normal((samples, 2)) * sd
    th = rng.uniform(0.0, 2.0 * math.pi, samples)
    k = np.column_stack([np.cos(th), np.sin(th)])
    w = np.einsum("ij,ij->i", k, v1 - v2)
    dv = 0.5 * (1.0 + e) * w[:, None] * k
    v1p, v2p = v1 - dv, v2 + dv
    gain = v1p**2 + v2p**2 - v1**2 - v2**2  # per component
    est = 2.0 * math.pi * 0.5 * 0.5 * (w > 0)[:, None] * w[:, None] * gain  # (2 pi) (sigma chi/2) (1/2)
    return est.mean(axis=0), est.std(axis=0) / math.sqrt(samples), est


@pytest.mark.parametrize("e", [0.9, 0.6])
@pytest.mark.parametrize("r", [0.0, 0.2, 0.45, -0.3])
def test_gaussian_production_agrees_with_a_monte_carlo_of_the_collision_integral(e, r):
    rng = np.random.default_rng(12345)
    Tx, Ty = 1.0 - r, 1.0 + r
    mc, err, _ = _monte_carlo_production(Tx, Ty, e, 1_000_000, rng)
    Px, Py = gaussian_production(Tx, Ty, 1.0, 1.0, e)
    assert abs(Px - mc[0]) < 4.5 * err[0] and abs(Py - mc[1]) < 4.5 * err[1]
    assert err.max() < 0.01 * math.sqrt(math.pi) * (1 + e)  # the check has teeth: errors ~1 % of the scale


def test_exchange_rate_is_the_two_dimensional_grad_value_and_the_monte_carlo_sees_it():
    for e in (1.0, 0.9, 0.5):
        c = production_series(e)
        # Px/K = -(1-e^2)/2 + r (1+e)(7-3e)/8 - (3/32)(1-e^2) r^2 + O(r^3)
        assert c[0] == pytest.approx(-(1 - e * e) / 2, abs=1e-15)
        assert c[1] == pytest.approx(exchange_rate(e), rel=1e-14)
        assert c[2] == pytest.approx(-3 * (1 - e * e) / 32, abs=1e-15)
    assert exchange_rate(0.9) == pytest.approx((1 + 0.9) * (7 - 3 * 0.9) / 8)
    # Monte Carlo of the exchange (Px - Py)/(2 K r) (K = sqrt(pi) T^(3/2), T = 1) from per-sample differences,
    # at an r large enough for a 0.5 % statistical error; the series' rate there is the linear one + O(r^2)
    e, r = 0.8, 0.3
    _, _, est = _monte_carlo_production(1 - r, 1 + r, e, 2_000_000, np.random.default_rng(7))
    diff = (est[:, 0] - est[:, 1]) / (2 * math.sqrt(math.pi) * r)
    err = diff.std() / math.sqrt(diff.size)
    c = production_series(e)
    rate = sum(c[k] * r ** (k - 1) for k in range(1, len(c), 2))
    assert 0 < exchange_rate(e) - rate < 0.05 * exchange_rate(e)  # the O(r^2) correction is small and negative
    assert abs(diff.mean() - rate) < 4.5 * err and err < 0.006 * exchange_rate(e)
    three_d = (1 + e) * (3 - e) / 4  # the d = 3 factor (1+e)(3-e)/4 is not the disks' rate: the Monte Carlo tells
    assert abs(diff.mean() - three_d) > 6 * err


def test_isotropic_production_is_the_cooling_of_model_hydro():
    for e, nu, chi in ((0.9055, 0.02, 1.05), (0.7, 0.3, 2.1)):
        n, T, sigma = 4 * nu / math.pi, 2.7, 1.0
        Px, Py = gaussian_production(T, T, n, chi, e, sigma)
        _, _, Gamma = dimensional(Coefficients(e), nu, n, T, sigma, chi, 0.0)
        assert Px == pytest.approx(Py, rel=1e-14)
        assert -(Px + Py) * (1 + 3 * sonine_a2(e) / 16) == pytest.approx(Gamma, rel=1e-12)
        Sx, Sy = GaussianProduction(e)(T, T, n, chi, sigma, sonine=1 + 3 * sonine_a2(e) / 16)
        assert -(Sx + Sy) == pytest.approx(Gamma, rel=1e-12)


def test_production_series_converges_against_a_direct_angular_quadrature():
    th = np.linspace(0.0, 2 * math.pi, 20001)[:-1]
    for e in (0.95, 0.5):
        for r in (0.1, 0.4, -0.4):
            Tx, Ty = 1 - r, 1 + r
            s = np.sqrt(2 * (Tx * np.cos(th) ** 2 + Ty * np.sin(th) ** 2))
            # P_x = (1/8) sqrt(2/pi) int dtheta [(1+e)^2 cos^2 s^3 - 4 (1+e) Tx cos^2 s]  (n = chi = sigma = 1)
            direct = math.sqrt(2 / math.pi) / 8 * 2 * math.pi * np.mean(
                (1 + e) ** 2 * np.cos(th) ** 2 * s**3 - 4 * (1 + e) * Tx * np.cos(th) ** 2 * s)
            assert gaussian_production(Tx, Ty, 1.0, 1.0, e)[0] == pytest.approx(direct, rel=1e-8)


# --- the solved profile ---------------------------------------------------------------------------

def _bulk(s):
    keep = s.m_samples > 1e-4 * s.N  # leave the last 1e-4 of the mass (rarefied top) out
    return {k: v[keep] for k, v in dict(z=s.z_samples, nu=s.nu_samples, Tx=s.Tx_samples, Ty=s.Ty_samples,
                                         qx=s.qx_samples, q=s.q_samples, m=s.m_samples).items()}


def test_equations_hold_on_the_returned_profile(state):
    s = state
    b = _bulk(s)
    pb = _AnisoProblem(s.N, s.g, s.e, s.sigma, s.closure, True, s.flux_law)
    z, nu, Tx, Ty, qx = b["z"], b["nu"], b["Tx"], b["Ty"], b["qx"]
    qy = b["q"] - qx
    n = nu / pb.area
    st = pb.c.state(nu)
    T = 0.5 * (Tx + Ty)
    kappa, mu = pb.transport(nu, n, T, st.g0, st.dg0)
    if s.heat_flux == "fourier":  # the default heat-flux law has no mu-term
        mu = 0.0 * mu
    Px, Py = pb.production(Tx, Ty, n, st.g0)
    d = lambda f: np.gradient(f, z, edge_order=2)  # noqa: E731
    inner = slice(5, -5)
    Pzz = pb.pressure(nu, Tx, Ty)
    assert np.max(np.abs((d(Pzz) + n * s.g)[inner] / (n * s.g)[inner])) < 1e-4
    assert np.allclose(Pzz, s.g * b["m"], rtol=1e-5)  # Pzz is the weight of the column above (to rtol)
    w = Ty / T
    if s.flux_law == "moment":  # q by the Navier-Stokes law with the vertical streaming factor; the traceless part
        nu_m = 1.5 * math.sqrt(math.pi) / 4 * st.g0 * (1 + s.e) * (7 - 3 * s.e) * n * s.sigma * np.sqrt(T)
        assert np.max(np.abs((qx + qy + w * (kappa * d(T) + mu * d(n)))[inner])) < 1e-4 * s.S
        assert np.max(np.abs(((qy - 3 * qx) / 2 + 3 * n * Ty / (4 * nu_m) * d(Ty - Tx))[inner])) < 1e-4 * s.S
    else:  # Grad's 1/4 : 3/4 split, each component driven by its own gradient
        assert np.max(np.abs((qx + w * (kappa * d(Tx) + mu * d(n)) / 4)[inner])) < 1e-4 * s.S
        assert np.max(np.abs((qy + 3 * w * (kappa * d(Ty) + mu * d(n)) / 4)[inner])) < 1e-4 * s.S
    scale = np.max(np.abs(Px + Py))
    assert np.max(np.abs((d(qx) - Px)[inner])) < 1e-3 * scale
    assert np.max(np.abs((d(qy) - Py)[inner])) < 1e-3 * scale


def test_floor_top_mass_and_energy_balance(state):
    s = state
    assert s.qx_samples[0] == pytest.approx(0.0, abs=1e-9 * s.S)  # the floor does not feed x
    assert s.q_samples[0] == pytest.approx(s.S, rel=1e-6)
    assert abs(s.q_top) < 1e-9 * s.S and abs(s.qx_top) < 1e-9 * s.S
    # the profile's methods (flux(z) is the heat flux: the `flux` argument is the field flux_law)
    assert s.flux(0.0) == pytest.approx(s.S, rel=1e-6) and s.flux_x(0.0) == pytest.approx(0.0, abs=1e-9 * s.S)
    assert s.flux_law in ("moment", "grad-split")
    # S = D, D integrated independently on the profile: to the solver's tolerance (rtol 1e-5)
    assert abs(s.S - s.D) < 1e-5 * s.S
    n = 4 * s.nu_samples / math.pi
    mass = np.trapezoid(n, s.z_samples) if hasattr(np, "trapezoid") else np.trapz(n, s.z_samples)
    assert mass == pytest.approx(s.N, rel=1e-3)  # the samples' trapezoid; exact in the method (p = g m)


def test_balance_tightens_with_the_tolerance():
    loose = solve(**FIG1, model="hydro-aniso", rtol=1e-4)
    tight = solve(**FIG1, model="hydro-aniso", rtol=1e-8)
    assert abs(tight.S - tight.D) < 1e-7 * tight.S
    assert abs(tight.S - tight.D) < abs(loose.S - loose.D)


def test_tolerance_and_grid_convergence():
    ref = solve(**FIG2, model="hydro-aniso", rtol=1e-7)
    devs = []
    for rtol in (1e-4, 1e-5, 1e-6):
        s = solve(**FIG2, model="hydro-aniso", rtol=rtol)
        devs.append(max(abs(getattr(s, k) / getattr(ref, k) - 1) for k in ("T", "Tx", "Ty", "h", "Cpp", "T_floor")))
    assert devs[2] < devs[1] < devs[0] and devs[0] < 1e-4 and devs[2] < 1e-6
    coarse = solve(**FIG2, model="hydro-aniso", nodes=30)  # the mesh is refined to the same tolerance
    assert coarse.T == pytest.approx(ref.T, rel=1e-5) and coarse.h == pytest.approx(ref.h, rel=1e-5)


def test_h_follows_the_vertical_temperature(state):
    s = state
    # integrating dPzz/dz = -n g: g h = <Ty> + <(Z - 1)(Tx + 3 Ty)/4>, the Enskog term small when dilute
    assert s.g * s.h == pytest.approx(s.Ty + s.pressure_term, rel=1e-6)
    assert s.T == pytest.approx(0.5 * (s.Tx + s.Ty), rel=1e-12)
    if s.nu0 < 0.05:
        assert s.pressure_term < 0.05 * s.Ty
    assert s.g * s.h > s.T  # g h / T above 1, as in the simulation, by the anisotropy and the Enskog term


def test_vertical_floor_input_makes_Ty_exceed_Tx(state):
    s = state
    b = _bulk(s)
    assert np.all(b["Ty"] > b["Tx"])
    assert s.Ty > s.Tx and s.Ty_floor > s.Tx_floor
    r_floor = (s.Ty_floor - s.Tx_floor) / (s.Ty_floor + s.Tx_floor)
    r_bulk = 2 * (1 - s.e) / (7 - 3 * s.e)  # Grad's local balance Py = 3 Px, far from the floor
    assert r_floor > r_bulk  # the floor layer is more anisotropic than the bulk
    r = (b["Ty"] - b["Tx"]) / (b["Ty"] + b["Tx"])
    assert np.min(r) < 1.2 * r_bulk


def test_elastic_static_floor_is_the_isotropic_barometric_profile():
    """e = 1, no input: the equations hold the dense theory's isothermal profile, isotropic."""
    from scipy.integrate import solve_ivp

    dense = solve(3.0, 1.0, 0.9, 1.0)  # a dense bed: nu0 ~ 0.3; its profile at its T0
    T = dense.T0
    pb = _AnisoProblem(3.0, 1.0, 1.0, 1.0, "paper", True)
    y0 = [math.log(T), math.log(T), math.log(dense.nu0), 0.0, 0.0, 0.0]
    sol = solve_ivp(pb.rhs, (0.0, math.log(1e4)), y0, method="DOP853", rtol=1e-11, atol=1e-13, dense_output=True)
    assert sol.success
    Y = sol.y
    assert np.max(np.abs(Y[0] - math.log(T))) < 1e-10 and np.max(np.abs(Y[1] - math.log(T))) < 1e-10
    assert np.max(np.abs(Y[3:5])) < 1e-12
    assert pb.pressure(dense.nu0, T, T) == pytest.approx(3.0 * 1.0, rel=1e-12)
    z = Y[5]
    assert np.allclose(np.exp(Y[2]), dense.profile(z), rtol=1e-7)


def _quasi_elastic_series(closure, model_ref, floor="leading"):
    """hydro-aniso at 1 - e -> 0 with <U^2> scaled by (1-e^2): the leading-order state stays fixed.
    floor "leading": the paper's source, so that the limit is the paper's leading order."""
    ref = solve(3.0, 1.0, 0.9, 1.0, closure=closure, model=model_ref)
    out = []
    for one_minus_e in (1e-2, 1e-3, 1e-4):
        e = 1.0 - one_minus_e
        U2 = ref.U2 * (1.0 - e**2) / (1.0 - 0.9**2)
        lead = solve(3.0, 1.0, e, U2=U2, closure=closure, model=model_ref)
        out.append((lead, solve(3.0, 1.0, e, U2=U2, closure=closure, model="hydro-aniso", floor=floor)))
    return out


def test_quasi_elastic_limit_is_the_dense_leading_order_and_isotropic():
    devs = []
    for lead, a in _quasi_elastic_series("paper", "dense"):
        devs.append((abs(a.T / lead.T0 - 1), abs(a.h / lead.h - 1), a.Ty / a.Tx - 1, (a.T_floor - a.T_min) / a.T))
    for prev, nxt in zip(devs, devs[1:]):
        assert all(0 < y < 0.2 * x for x, y in zip(prev, nxt))  # each decade of 1 - e shrinks them ~10x
    assert max(devs[-1]) < 1e-3
    for lead, a in _quasi_elastic_series("ideal", "dilute"):
        last = (lead, a)
    lead, a = last
    assert a.T == pytest.approx(lead.T0, rel=1e-3) and a.h == pytest.approx(lead.T0 / lead.g, rel=1e-3)


def test_quasi_elastic_limit_of_the_two_stream_floor():
    # the default floor tends to the leading input with the contact theorem's density N g / T (not the
    # paper's g0 rho0: a dense bed's limit is the leading order with that source), isotropic
    devs = []
    for _, a in _quasi_elastic_series("paper", "dense", floor="two-stream"):
        S0_contact = 4.0 * a.U2 * a.N * a.g / math.sqrt(2.0 * math.pi * a.Ty_floor)
        devs.append((abs(a.S / S0_contact - 1), a.Ty / a.Tx - 1, (a.T_floor - a.T_min) / a.T))
        assert a.floor == "two-stream" and a.D == pytest.approx(a.S, rel=1e-5)
    for prev, nxt in zip(devs, devs[1:]):
        assert all(0 < y < 0.2 * x for x, y in zip(prev, nxt))
    assert max(devs[-1]) < 1e-3


def test_floor_input_is_one_argument():
    S = 12.0
    s = solve(**FIG1, model="hydro-aniso", floor_input=lambda Ty, n0, chi0: S)
    assert s.S == S and s.D == pytest.approx(S, rel=1e-5)
    default = solve(**FIG1, model="hydro-aniso", floor="leading")
    # floor "leading" is model hydro's input 2 sqrt(2/pi) T^(1/2) <U^2> chi0 n0 with the vertical T
    chi0 = float(_AnisoProblem(3.0, 1.0, FIG1["e"], 1.0, "paper", True).c.g0(default.nu0))
    assert default.S == pytest.approx(2 * math.sqrt(2 / math.pi) * math.sqrt(default.Ty_floor) * 36.0 * chi0
                                      * default.rho0, rel=1e-9)
    assert s.T < default.T  # less input (12 < 13.75), a colder bed
    asym = solve(**CENTRAL, model="hydro-aniso", drive="asymmetric-sawtooth")
    assert asym.S == pytest.approx(CENTRAL["N"] * CENTRAL["g"] * CENTRAL["U0"], rel=1e-14)


def test_kinetic_floor_is_the_leading_input_times_the_kinetic_factor_of_the_vertical_temperature():
    from vibrobed.theory.floor_input import kinetic_factor

    kin = solve(**FIG1, model="hydro-aniso", floor="kinetic")
    chi0 = float(_AnisoProblem(3.0, 1.0, FIG1["e"], 1.0, "paper", True).c.g0(kin.nu0))
    lead_S = 2 * math.sqrt(2 / math.pi) * math.sqrt(kin.Ty_floor) * 36.0 * chi0 * kin.rho0
    assert kin.S == pytest.approx(lead_S * kinetic_factor("symmetric-sawtooth", 6.0 / math.sqrt(kin.Ty_floor)),
                                  rel=1e-9)
    assert kin.floor == "kinetic" and kin.S > solve(**FIG1, model="hydro-aniso", floor="leading").S  # K > 1 at ~0.5
    assert solve(**FIG1, model="hydro-aniso").floor == "two-stream"  # the default
    asym = solve(**CENTRAL, model="hydro-aniso", drive="asymmetric-sawtooth", floor="kinetic")
    assert asym.S == pytest.approx(CENTRAL["N"] * CENTRAL["g"] * CENTRAL["U0"], rel=1e-14)
    with pytest.raises(TheoryInputError, match="floor"):
        solve(**FIG1, model="hydro-aniso", floor="maxwell")


def test_knudsen_top_differs_little_for_a_thick_bed():
    ns = solve(**FIG1, model="hydro-aniso", heat_flux="chapman-enskog")
    kn = solve(**FIG1, model="hydro-aniso", heat_flux="chapman-enskog", top="knudsen")
    assert abs(kn.S - kn.D) < 1e-5 * kn.S
    for k in ("T", "Tx", "Ty", "h"):
        assert getattr(kn, k) == pytest.approx(getattr(ns, k), rel=0.02)
    above = kn.m_samples < 0.99 * kn.knudsen_mass  # isothermal and frozen above the cut
    assert np.ptp(kn.Tx_samples[above]) < 1e-9 * kn.T and np.ptp(kn.Ty_samples[above]) < 1e-9 * kn.T


def test_interface_and_json():
    s = solve(**FIG1, model="hydro-aniso")
    d = json.loads(json.dumps(s.to_dict()))
    for key in ("T", "Tx", "Ty", "T_floor", "h", "h0", "x", "Cpp", "D", "S", "nu0", "epsilon", "T0"):
        assert d[key] is not None
    assert d["model"] == "hydro-aniso"
    assert s.epsilon == pytest.approx(s.U0**2 / s.T)
    assert s.profile(0.0) == pytest.approx(s.nu0) and s.profile(-1.0) == 0.0
    assert s.temperature_x(0.0) == pytest.approx(s.Tx_floor) and s.temperature_y(0.0) == pytest.approx(s.Ty_floor)
    z = np.array([1.0, 50.0, 100.0])
    assert np.allclose(s.temperature(z), 0.5 * (s.temperature_x(z) + s.temperature_y(z)), rtol=1e-3)
    with pytest.raises(AttributeError):
        s.Tx = 1.0  # frozen


def test_cli_json_has_the_component_temperatures():
    from click.testing import CliRunner

    from vibrobed.cli import main

    res = CliRunner().invoke(main, ["theory", "--N", "3", "--g", "1", "--e", "0.905504", "--U0", "6",
                                    "--model", "hydro-aniso", "--json"])
    assert res.exit_code == 0, res.output
    d = json.loads(res.output)
    s = solve(**FIG1, model="hydro-aniso")
    assert d["model"] == "hydro-aniso" and d["Tx"] == pytest.approx(s.Tx) and d["Ty"] == pytest.approx(s.Ty)


def test_errors_name_the_parameter():
    with pytest.raises(TheoryInputError, match="e = 1"):
        solve(3.0, 1.0, 1.0, 1.0, model="hydro-aniso")
    with pytest.raises(TheoryInputError, match="floor_input"):
        solve(**FIG1, model="hydro-aniso", floor_input=3.0)
    with pytest.raises(TheoryInputError, match="mu"):
        solve(**FIG1, model="hydro-aniso", mu=0.1)
    with pytest.raises(TheoryInputError, match="top"):
        solve(**FIG1, model="hydro-aniso", top="lid")
    with pytest.raises(TheoryInputError, match="flux"):
        solve(**FIG1, model="hydro-aniso", flux="fourier")
    with pytest.raises(TheoryInputError, match="nodes"):
        solve(**FIG1, model="hydro-aniso", nodes=2.5)
    with pytest.raises(TheoryInputError, match="rtol"):
        solve(**FIG1, model="hydro-aniso", rtol=0.0)
    with pytest.raises(InfeasibleBedError, match="too cold"):
        solve(3.2, 1.0, 0.95, 0.1, model="hydro-aniso")


def test_a_bed_the_collocation_cannot_solve_is_a_clear_error_not_an_overflow():
    # the coldest central-set bed of the full plan (U0 = 0.19, nu0 ~ 0.6) with the kinetic floor: Newton's
    # trial steps overflow (the two-stream floor's hotter bed is solved)
    with pytest.raises(InfeasibleBedError, match="no steady profile found"):
        solve(3.2, 1.0, 0.95, 0.1903588244, model="hydro-aniso", floor="kinetic")
