"""Model `hydro-aniso`: steady granular hydrodynamics with two component temperatures (issue 10).

The floor feeds only the vertical velocity component, so the simulated bed has Ty > Tx (y, here z,
is vertical).  With an isotropic pressure the integral of dp/dz = -n g ties the mean temperature to
g h; here the vertical pressure is carried by Ty, so T and h can separate as they do in the
simulation.  Equations (z up, no mean flow, m = 1, d = 2; T = (Tx + Ty)/2, r = (Ty - Tx)/(Tx + Ty)):

    dPzz/dz = -n g,           Pzz = n Ty + n (Z - 1)(Tx + 3 Ty)/4
    dqx/dz  = Px,             dqy/dz = Py                   (component energies n Tx/2, n Ty/2)
    q = qx + qy = -(Ty/T)(kappa dT/dz + mu dn/dz)            (flux "moment", the default)
    (qy - 3 qx)/2 = -(3 n Ty / (4 nu_m)) d(Ty - Tx)/dz,       nu_m = (3/2) nu_tau
    Px, Py = collisional production of n<cx^2>/2, n<cz^2>/2 for an anisotropic Gaussian:
    Px + Py = -Gamma (the cooling of model `hydro`, times 1 + 3 r^2/16 + ...),
    Px - Py = 2 K r (1+e)(7-3e)/8 + O(r^3),  K = sqrt(pi) sigma chi n^2 T^(3/2)
    (i.e. d[n(Ty - Tx)]/dt = -nu_tau n (Ty - Tx), nu_tau = (sqrt(pi)/4) chi (1+e)(7-3e) n sigma sqrt(T))

* Pressure: the Enskog collisional transfer for an anisotropic Gaussian is (Z - 1) n (T_ij + T delta_ij)/2
  in d = 2 (the angular average of (k.T.k) k_i k_j), with the closure's Z = 1 + 2 nu g0 as in `hydro`
  and the dense model (so that the isotropic limit is theirs; Enskog's own factor is (1+e) nu g0).
* Production: the Boltzmann-Enskog collision integral of v_i v_j for a Gaussian with temperatures
  Tx, Ty reduces to one angular integral, evaluated here as a power series in r (`GaussianProduction`);
  its linear exchange rate (1+e)(7-3e)/8 is the d = 2 value of BDKS's nu_eta* = (3 - 3e + 2d)(1+e)/(4d)
  at the Maxwellian level (d = 3: the familiar (1+e)(3-e)/4).  The trace is scaled by the Sonine
  factor 1 + 3 a2/16 of model `hydro`.  Both are checked against a Monte Carlo of the collision
  integral (tests).
* Fluxes ("moment"): the moment equations of v_z^3 and v_x^2 v_z with the fourth moments of the
  anisotropic Gaussian (gravity cancels against hydrostatics) split the vertical fluxes of the two
  component energies as qx = q/4 - m/2, qy = 3q/4 + m/2 (Grad's 1/4 : 3/4 split of the heat flux plus
  the traceless third moment m, driven by the gradient of Ty - Tx and relaxed at nu_m = (3/2) nu_tau,
  a Monte Carlo result of the literature helper's notes).  For the total q the Chapman-Enskog law of
  model `hydro` is kept (kappa, mu of transport.py at the mean T; a pure moment closure would lose the
  validated mu-term), with the factor Ty/T of vertical streaming (the moment equation gives
  q ~ n Ty dT/dz); `heat_flux="fourier"` drops the mu-term (below).  "grad-split" (an alternative, for sensitivity): qx = -(Ty/T)(kappa/4 dTx/dz +
  mu/4 dn/dz), qy = -(Ty/T)(3 kappa/4 dTy/dz + 3 mu/4 dn/dz).  Both reduce to `hydro`'s flux when
  Tx = Ty.
* Floor, z = 0: qx = 0 (a smooth floor does not change cx), qy = S, the floor input (one function
  argument `floor_input`; by default the input of model `hydro` evaluated with the vertical
  temperature).  Top: qx, qy -> 0 (or the Knudsen cut, as `hydro`).  Mass: int n dz = N.

* Heat-flux law (`heat_flux=`): "fourier" (the default) is q = -(Ty/T) kappa T', the consistent
  Navier-Stokes order of a steady bed; "chapman-enskog" is q = -(Ty/T)(kappa T' + mu n') as above.  In a steady
  state heated by conduction the divergence of q (second order in the gradients) balances the cooling,
  so 1 - e^2 ~ Kn^2; the mu-flux, proportional to the cooling rate (mu* = 2 zeta* kappa*/(2 nu_k* - 3 zeta*)
  + O(a2)), is then of Burnett order, as large as the Burnett terms a Navier-Stokes theory drops.  A theory
  that keeps it but not them is not one order more accurate, and it fails where it matters: with q -> 0
  at the top, the mu-term forces T' = -mu n'/kappa > 0, a temperature that rises through the rarefied
  upper bed (Kn = l g/T of 0.3 and more), which the simulations do not show (docs/theory.md, "The
  heat-flux law").  With Fourier's law T falls monotonically and levels off where q -> 0.

Method: the column mass m above z is the independent variable (as hydro.py), so Pzz = g m exactly
and mass conservation holds by construction; in x = ln(N/m) the six equations for ln Tx, ln Ty, ln nu,
qx, qy, z are a two-point boundary-value problem (floor: qx = 0, qy = S, Pzz = N g, z = 0; top:
qx = qy = 0).  Shooting from the floor, as hydro.py does, fails here: the anisotropy relaxes over
about a mean free path and its growing mode makes the top conditions jump between runaways (Tx -> 0
or Ty -> 0) for floor values 1e-2 apart.  So the problem is solved by collocation (scipy solve_bvp,
4th order, residual tolerance `rtol`), first below the Knudsen point from the leading-order state,
then continued to m = 1e-9 N (the Navier-Stokes top of hydro.py).

Collisions (`collisions=`): "local" (the default) or "nonlocal", Enskog's collisions between heights
(enskog_nonlocal.py, as model `hydro`): Pzz gets dP(z) = P_c - n (Z-1)(Tx+3Ty)/4 and both productions
the factor R(z) = W/(n chi T^(3/2)), the profile and its corrections iterated to a fixed point
(`_AnisoNonlocalCorrection`; docs/theory.md, "Collisions between heights").  "nonlocal-grad": the
same with Grad's heat-flux velocity distribution at each height (f_G [1 + a He3(uz) + b (ux^2-1) uz]
with the kinetic share of the profile's own fluxes) in the pairs' productions instead of the Gaussian:
their correction (enskog_anisotropic.grad_production) is one more field of the fixed point
(docs/theory.md, "Grad's heat flux in the collisions").
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from . import params as P
from .floor_input import kinetic_factor, two_stream_input
from .closures import get_closure
from .hydro import (COLLISIONS, FLOORS, M_TOP, NONLOCAL_MASS_ABOVE, SQRT2, TOPS, HydroError, HydroSolution,
                    check_top, nonlocal_fixed_point, nonlocal_grid, validity_warnings)
from .rest import rest_height
from .transport import Coefficients, sonine_a2

#: Degree of the power series in r of the Gaussian production (|r| <= 0.4: < 1e-8 relative).
SERIES_DEGREE = 15
SQRTPI = math.sqrt(math.pi)

FloorInput = Callable[[float, float, float], float]
#: Closures of the split of the heat flux between the component energies (module docstring).
FLUXES = ("moment", "grad-split")
#: Constitutive laws of the total heat flux q (module docstring): with or without the mu-term.
HEAT_FLUXES = ("chapman-enskog", "fourier")
#: Floor conditions of this model: model hydro's two and the two-stream floor (floor_input.py).
ANISO_FLOORS = ("two-stream",) + FLOORS


def _binom(p: float, k: int) -> float:
    out = 1.0
    for j in range(k):
        out *= (p - j) / (j + 1)
    return out


def _mean_cos_power(k: int) -> float:
    """<cos^k phi> over a uniform angle."""
    return 0.0 if k % 2 else math.comb(k, k // 2) / 2.0**k


def _weighted_series(p: float, degree: int) -> np.ndarray:
    """Coefficients c_k of <cos^2 theta (1 - r cos 2 theta)^p> = sum c_k r^k."""
    return np.array([_binom(p, k) * (-1.0) ** k * 0.5 * (_mean_cos_power(k) + _mean_cos_power(k + 1))
                     for k in range(degree + 1)])


def production_series(e: float, degree: int = SERIES_DEGREE) -> np.ndarray:
    """Power series in r of Px/K for an anisotropic Gaussian (Py/K is the same series at -r).

    Px/K = (1+e)^2 <cos^2 (1-r c)^(3/2)> - 2 (1+e)(1-r) <cos^2 (1-r c)^(1/2)>, c = cos 2 theta,
    from the collision integral of v_x^2/2 with g ~ N(0, 2 diag(Tx, Ty)):
    <Theta(w) w^3> = sqrt(2/pi) s^3 and <Theta(w) w^2 g> = (Sigma k / s^2) <Theta(w) w^3>, w = k.g.
    """
    a = _weighted_series(1.5, degree)
    b = _weighted_series(0.5, degree)
    b_times_1_minus_r = b.copy()
    b_times_1_minus_r[1:] -= b[:-1]
    return (1.0 + e) ** 2 * a - 2.0 * (1.0 + e) * b_times_1_minus_r


def exchange_rate(e: float) -> float:
    """Linear anisotropy exchange (d(Px - Py)/dr at r = 0, over 2K): (1+e)(7-3e)/8 in d = 2."""
    return (1.0 + e) * (7.0 - 3.0 * e) / 8.0


def _polyval(x, c):
    out = c[-1] + 0.0 * x
    for ck in c[-2::-1]:
        out = out * x + ck
    return out


class GaussianProduction:
    """(Px, Py): collisional production of n<cx^2>/2 and n<cz^2>/2 for an anisotropic Gaussian
    (Boltzmann-Enskog with contact value chi; vectorised).  `sonine` scales the trace Px + Py (the
    cooling), leaving the exchange Px - Py alone."""

    def __init__(self, e: float, degree: int = SERIES_DEGREE):
        c = production_series(e, degree)
        self.even, self.odd = c[0::2].copy(), c[1::2].copy()  # Px/K = E(r^2) + r O(r^2); Py/K = E - r O

    def __call__(self, Tx, Ty, n, chi, sigma=1.0, sonine=1.0):
        T = 0.5 * (Tx + Ty)
        r = (Ty - Tx) / (Tx + Ty)
        K = SQRTPI * sigma * chi * n * n * T * np.sqrt(T)
        u = r * r
        half_trace = sonine * _polyval(u, self.even)
        half_diff = r * _polyval(u, self.odd)
        return K * (half_trace + half_diff), K * (half_trace - half_diff)


def gaussian_production(Tx, Ty, n, chi, e, sigma=1.0):
    """(Px, Py) of GaussianProduction, without the Sonine correction."""
    return GaussianProduction(e)(np.asarray(Tx, float), np.asarray(Ty, float), np.asarray(n, float),
                                 np.asarray(chi, float), sigma)


def leading_floor_input(U2: float) -> FloorInput:
    """The floor input of model `hydro` (the paper's S0 with the local floor values), seen by the
    vertical component: S = 2 sqrt(2/pi) Ty^(1/2) <U^2> chi0 n0."""
    k = 2.0 * math.sqrt(2.0 / math.pi) * U2
    return lambda Ty, n0, chi0: k * math.sqrt(Ty) * chi0 * n0


def kinetic_floor_input(U2: float, drive: str, U0: float) -> FloorInput:
    """The kinetic floor input of model `hydro` (floor_input.py: all orders in U0/Ty^(1/2), repeated
    contacts), seen by the vertical component: the leading S0 times kinetic_factor(U0/Ty^(1/2))."""
    lead = leading_floor_input(U2)
    return lambda Ty, n0, chi0: lead(Ty, n0, chi0) * kinetic_factor(drive, U0 / math.sqrt(Ty))


def two_stream_floor_input(N: float, g: float, drive: str, U0: float) -> FloorInput:
    """The two-stream floor (floor_input.py): the weight carried by the contacts, N g = J (<w> + <w'>),
    the incoming half-Maxwellian at T_in and the floor's outgoing image of it, Ty_floor their mixture.
    Depends on Ty_floor only (the contact density is the contact theorem's, N g / Ty_floor); memoised,
    since each value is a root search and the collocation's Jacobian asks again at the same Ty_floor."""
    from functools import lru_cache

    S = lru_cache(maxsize=256)(lambda Ty: two_stream_input(drive, U0, Ty, N, g))
    return lambda Ty, n0, chi0: S(float(Ty))


def rising_floor_input(N: float, g: float, U0: float) -> FloorInput:
    """The exact input of the asymmetric sawtooth, S = N g U0 (every contact at floor speed +U0)."""
    S = N * g * U0
    return lambda Ty, n0, chi0: S


class _AnisoProblem:
    """The ODEs in x = ln(N/m) (x = 0 at the floor) for y = (ln Tx, ln Ty, ln nu, qx/q_scale, qy/q_scale,
    z/z_scale), vectorised."""

    def __init__(self, N, g, e, sigma, closure, dense_transport, flux="moment", heat_flux="chapman-enskog"):
        from .closures import get_closure

        self.N, self.g, self.e, self.sigma = N, g, e, sigma
        self.flux = flux
        self.fourier = heat_flux == "fourier"  # no mu-term (module docstring)
        self.exchange = (1.0 + e) * (7.0 - 3.0 * e)  # nu_tau = (sqrt(pi)/4) chi exchange n sigma sqrt(T)
        self.c = get_closure(closure)
        self.coef = Coefficients(e)
        self.sonine = 1.0 + 3.0 * sonine_a2(e) / 16.0
        self.gaussian = GaussianProduction(e)
        self.dense = dense_transport
        self.nu_lim = self.c.nu_limit if not self.c.ideal_gas_eos else math.inf
        self.area = math.pi * sigma * sigma / 4.0
        self.isothermal = False  # the Knudsen top above the cut
        self.q_scale = self.z_scale = 1.0  # y[3:5] = q / q_scale, y[5] = z / z_scale
        self.corr = None  # _AnisoNonlocalCorrection (collisions "nonlocal"), as functions of x
        self.grad = False  # collisions "nonlocal-grad": Grad's heat-flux velocity distribution in them

    def correction(self, x):
        """(dP, d dP/dx, R, gx, gy) at x = ln(N/m) (vectorised): the nonlocal minus the local vertical
        collisional pressure, the nonlocal/local dissipation ratio and Grad's heat-flux correction of the
        productions (0, 0, 1, 0, 0 for local collisions; gx = gy = 0 but for collisions "nonlocal-grad")."""
        if self.corr is None:
            return 0.0, 0.0, 1.0, 0.0, 0.0
        return self.corr.at(x)

    def pressure(self, nu, Tx, Ty):
        """Pzz = (nu Ty + (f(nu) - nu)(Tx + 3 Ty)/4) / area."""
        st = self.c.state(nu)
        return (nu * Ty + (st.f - nu) * 0.25 * (Tx + 3.0 * Ty)) / self.area

    def production(self, Tx, Ty, n, chi):
        """(Px, Py) with the Sonine-corrected trace (vectorised)."""
        return self.gaussian(Tx, Ty, n, chi, self.sigma, self.sonine)

    def transport(self, nu, n, T, chi, dchi):
        """(kappa, mu) of transport.py, vectorised (its reduced coefficients times its scales); mu = 0 for
        Fourier's law."""
        ks, ms, _ = self.coef.reduced(nu, chi, dchi, self.dense)
        kappa0 = 2.0 * np.sqrt(T) / (SQRTPI * self.sigma)  # transport.scales
        return kappa0 * ks, (0.0 if self.fourier else 1.0) * T * kappa0 * ms / n

    def rhs(self, x, y):
        m = self.N * np.exp(-x)
        Tx, Ty = np.exp(y[0]), np.exp(y[1])
        nu = np.minimum(np.exp(y[2]), NU_CAP * self.nu_lim)
        st = self.c.state(nu)
        n = nu / self.area
        Tw = 0.25 * (Tx + 3.0 * Ty)
        fx = st.f - nu
        F_Tx, F_Ty = 0.25 * fx, nu + 0.75 * fx
        F_nu = Ty + (st.df - 1.0) * Tw
        # Pzz(local) = g m - dP: its derivative d/dm is g + (1/m) d dP/dx
        dP, dP_x, R, gx, gy = self.correction(x)
        ag = self.area * (self.g + dP_x / m)
        if self.isothermal:
            Tx_m = Ty_m = dqx = dqy = 0.0 * x
        else:
            T = 0.5 * (Tx + Ty)
            kappa, mu = self.transport(nu, n, T, st.g0, st.dg0)
            w = Ty / T
            qx, qy = self.q_scale * y[3], self.q_scale * y[4]
            cmu = mu / (self.area * F_nu)  # mu n_m = cmu (ag - F_Tx Tx_m - F_Ty Ty_m)   (d/dz = -n d/dm)
            if self.flux == "moment":
                # q = qx + qy = n w (kappa T_m + mu n_m);  (qy - 3 qx)/2 = m = (3 n^2 Ty/(4 nu_m)) (Ty_m - Tx_m)
                nu_m = 1.5 * 0.25 * SQRTPI * st.g0 * self.exchange * n * self.sigma * np.sqrt(T)
                c_m = 0.75 * n * n * Ty / nu_m
                b1 = (qx + qy) / (n * w) - cmu * ag
                b2 = 0.5 * (qy - 3.0 * qx) / c_m
                a11, a12 = 0.5 * kappa - cmu * F_Tx, 0.5 * kappa - cmu * F_Ty
                a21, a22 = -1.0 + 0.0 * x, 1.0 + 0.0 * x
            else:  # "grad-split": qx = n w (kappa/4 Tx_m + mu/4 n_m), qy = n w (3 kappa/4 Ty_m + 3 mu/4 n_m)
                b1 = qx / (0.25 * n * w) - cmu * ag
                b2 = qy / (0.75 * n * w) - cmu * ag
                a11, a12 = kappa - cmu * F_Tx, -cmu * F_Ty
                a21, a22 = -cmu * F_Tx, kappa - cmu * F_Ty
            det = a11 * a22 - a12 * a21
            Tx_m = (b1 * a22 - a12 * b2) / det
            Ty_m = (a11 * b2 - a21 * b1) / det
            Px, Py = self.production(Tx, Ty, n, st.g0)
            dqx = -(R * Px + gx) / (n * self.q_scale)  # dq/dm = -(1/n) dq/dz
            dqy = -(R * Py + gy) / (n * self.q_scale)
        nu_m = (ag - F_Tx * Tx_m - F_Ty * Ty_m) / F_nu
        # the constraint C = F/(area g m) - 1 = 0 (Pzz = g m) is kept by dC/dx = -HOLD C: zero on the exact
        # solution, it stops the collocation error in nu from accumulating up the column
        F = nu * Ty + fx * Tw
        hold = HOLD * (F - self.area * (self.g * m - dP)) / (F_nu * nu)
        # d/dx = -m d/dm
        return np.array([-m * Tx_m / Tx, -m * Ty_m / Ty, -m * nu_m / nu - hold, -m * dqx, -m * dqy,
                         m / (n * self.z_scale)])


#: Above this floor area fraction the local collisions' solution warns: in the simulated beds beyond it
#: (Fig. 2, the central set up to U0 = 1.24) the nonlocal collisions are 3-7 % closer in T (validation.md, section 7).
DENSE_FLOOR_NU = 0.15
#: Decay rate (per unit ln m) of a violation of Pzz = g m in the collocated solution.
HOLD = 1.0
#: The collocation stage of the nonlocal fixed point (named in its errors).
NONLOCAL_STAGE = "the nonlocal collision terms"
#: Nonlocal collisions: how often a failed step of the fixed point is halved before giving up.
NONLOCAL_HALVINGS = 4
#: Nonlocal collisions: each step's collocation tolerance, in units of the last residual of the fields,
#: at most NONLOCAL_LOOSE_MAX (the early steps need no fine mesh); once that residual is below
#: NONLOCAL_FINE_BELOW, the model's rtol: the mesh is refined once instead of at every step of the tail, and
#: the last step is the fine one (no extra collocation after it).  Measured (bench_hydro_aniso_nonlocal.py,
#: nonlocal-grad): one collocation fewer in five of its six states, T, h, Cpp, Tx, Ty within 1e-5 (9e-6 at
#: Fig. 2, the rest below 2e-6) of the loose tail's, itself converged to ~1e-5 (NONLOCAL_TOL_ANISO).
NONLOCAL_LOOSE = 0.1
NONLOCAL_LOOSE_MAX = 1e-3
NONLOCAL_FINE_BELOW = 3e-3
#: Nonlocal collisions: the fixed point's tolerance (max norm of the change of dP / N g and R).  The
#: collocation's adaptive mesh (rtol 1e-5) puts a noise floor of ~4e-5 on the fields of a dense bed
#: (measured, central U0 = 0.651), which model hydro's 1e-5 would chase; T, h and Cpp are converged to
#: ~1e-5 at this tolerance (measured: within 1.2e-5 of the former 1e-5 fixed point in the eight beds of
#: docs/theory.md's nonlocal table, within 3e-6 in the dense ones).
NONLOCAL_TOL_ANISO = 1e-4
#: Nonlocal collisions: once the fields' residual is below NONLOCAL_RELAX_BELOW, the corrections are
#: those of the profile's density relaxed to the nonlocal hydrostatic balance (`relaxed_density`; to
#: NONLOCAL_RELAX_TOL in ln nu, Anderson mixing NONLOCAL_RELAX_MIXING, at most NONLOCAL_RELAX_ITER
#: steps).  Measured (benchmarks/bench_hydro_aniso_nonlocal.py): Fig. 2 19 -> 9 collocations, central
#: U0 = 0.651 43 -> 22; relaxed from the start, the local profile's layering at its colder floor is far
#: from the nonlocal one (U0 = 0.651: dP/N g ~ 6) and the collocation's mesh blows up.
NONLOCAL_RELAX = True
NONLOCAL_RELAX_BELOW = 0.03
NONLOCAL_RELAX_TOL = 1e-5
NONLOCAL_RELAX_MIXING = 1.0
NONLOCAL_RELAX_ITER = 100
#: Nonlocal collisions: the corrections' grid ends where the bed is dilute (area fraction below
#: NONLOCAL_NU_DILUTE everywhere above; there Enskog's corrections of the local pressure and
#: dissipation are ~nu (sigma/L)^2 < 1e-5 for a scale height L of a few diameters), at least
#: NONLOCAL_Z_MIN diameters up (the floor's missing partners), at most where NONLOCAL_MASS_ABOVE of the
#: bed is above or NONLOCAL_Z_MAX; the pairs see the profile NONLOCAL_MARGIN diameters beyond its end.
NONLOCAL_NU_DILUTE = 1e-3
NONLOCAL_Z_MIN = 5.0
NONLOCAL_MARGIN = 2.0
#: The collision terms of this model: hydro.COLLISIONS and Enskog's between heights for Grad's heat-flux
#: velocity distribution.
ANISO_COLLISIONS = COLLISIONS + ("nonlocal-grad",)
#: Samples (in x) of a profile for resampling it on the corrections' grid.
NONLOCAL_SAMPLES = 20001
#: Area fractions are capped at this fraction of the closure's limit inside Newton iterations.
NU_CAP = 0.9999


class _AnisoNonlocalCorrection:
    """Enskog's collisions between heights in this model (enskog_nonlocal.py), on a uniform z grid from
    the floor: dP(z) = P_c - n (Z - 1)(Tx + 3 Ty)/4, the nonlocal minus the local vertical collisional
    pressure (P_c from the pairs at the weighted temperature (Tx + 3 Ty)/4, the one the local transfer
    carries), and R(z) = W/(n chi T^(3/2)) at T = (Tx + Ty)/2, multiplying the production of both
    components; zero and one above the grid (the dilute top, where collisions are local).

    The grid ends inside the bed (`grid`): the pairs see the profile a margin beyond its end, and P_c is
    the local collisional pressure there (dP = 0 at the end: no artificial free surface where a tall bed
    is still dense), tapered to the local values over the grid's last tenth.

    The collocation sees them as functions of x = ln(N/m), mapped through the z(x) of the profile they
    were computed from (`x_nodes`): that keeps the equations explicit in x (as functions of the unknown
    z they couple every node's Newton step to the layering's steep gradients, and Newton fails), and at
    the fixed point the two coincide.  Cubic splines: the solver's error control needs a smooth
    right-hand side, and d dP/dx is the spline's own derivative (consistent with the constraint); dP and R
    are one spline, evaluated by hand (one search for both, no scipy call overhead in the rhs)."""

    def __init__(self, z, dP, R, x_nodes, grad=None):
        from scipy.interpolate import CubicSpline

        self.z, self.dP, self.R, self.x_nodes = z, dP, R, x_nodes
        # grad: Grad's heat-flux correction of the productions (collisions "nonlocal-grad"), (gx, gy) on z
        columns = [dP, R] + (list(grad) if grad is not None else [])
        c = CubicSpline(x_nodes, np.column_stack(columns)).c  # (4, intervals, columns): powers 3..0
        self._c = [np.ascontiguousarray(c[k, :, j]) for j in range(len(columns)) for k in range(4)]
        self._index = np.arange(x_nodes.size, dtype=float)
        self._floor = self._evaluate(np.zeros(1))  # the floor condition asks for it at every call
        self._floor = tuple(float(np.atleast_1d(a)[0]) for a in self._floor)

    def _evaluate(self, x):
        top = self.x_nodes[-1]
        xc = np.minimum(np.maximum(x, 0.0), top)  # tapered: dP = 0 = dP_x, R = 1 at the last node and above
        # the interval: np.interp's search is fast on the solver's sorted points (np.searchsorted is not)
        i = np.minimum(np.interp(xc, self.x_nodes, self._index).astype(np.intp), self.x_nodes.size - 2)
        t = xc - self.x_nodes[i]
        p0, p1, p2, p3 = (a[i] for a in self._c[:4])
        dP = ((p0 * t + p1) * t + p2) * t + p3
        slope = np.where(x < top, (3.0 * p0 * t + 2.0 * p1) * t + p2, 0.0)
        # R and the Grad fields (tapered to 1 and 0 at the last node, so the clamp holds them above)
        rest = [((a[i] * t + b[i]) * t + c[i]) * t + d[i] for a, b, c, d in zip(*[iter(self._c[4:])] * 4)]
        if len(rest) == 1:
            rest += [0.0, 0.0]
        return (dP, slope, *rest)

    def at(self, x):
        """(dP, d dP/dx, R, gx, gy) at x (vectorised)."""
        if np.ndim(x) == 0 and x == 0.0:
            return self._floor
        return self._evaluate(np.asarray(x, dtype=float))

    @staticmethod
    def samples(pb: _AnisoProblem, sol, x_max: float):
        """(x, z, y) of a profile at NONLOCAL_SAMPLES points of x up to x_max (its dense output)."""
        xs = np.linspace(0.0, min(x_max, float(sol.x[-1])), NONLOCAL_SAMPLES)
        Y = sol.sol(xs)
        return xs, Y[5] * pb.z_scale, Y

    @staticmethod
    def grid(pb: _AnisoProblem, sol):
        """The grid (steps NONLOCAL_DZ sigma from the floor to where the bed is dilute, see
        NONLOCAL_NU_DILUTE), the same extended by the margin, and the x up to which to sample profiles."""
        x_end = float(sol.x[-1])
        xs, zs, Y = _AnisoNonlocalCorrection.samples(pb, sol, x_end)
        z_mass = float(np.interp(-math.log(NONLOCAL_MASS_ABOVE), xs, zs))
        dense = np.nonzero(np.exp(Y[2]) >= NONLOCAL_NU_DILUTE)[0]
        z_dense = float(zs[dense[-1]]) if dense.size else 0.0
        z = nonlocal_grid(min(z_mass, max(z_dense, NONLOCAL_Z_MIN * pb.sigma)), pb.sigma)
        dz = float(z[1] - z[0])
        z_ext = np.arange(z.size + int(round(NONLOCAL_MARGIN * pb.sigma / dz))) * dz
        x_max = float(np.interp(z_ext[-1], zs, xs)) + 1.0  # (a profile of the iteration may sit lower)
        return z, z_ext, x_max

    @staticmethod
    def _local_nu(pb: _AnisoProblem, target, Tx, Ty, nu):
        """nu with the local Pzz area = nu Ty + (f - nu)(Tx + 3 Ty)/4 = target (vectorised Newton from a
        nearby nu, steps limited to a factor 2; the pressure rises with nu up to the cap, where a target
        beyond it stays)."""
        Tw = 0.25 * (Tx + 3.0 * Ty)
        cap = NU_CAP * pb.nu_lim
        nu = np.minimum(nu, cap)
        for _ in range(30):
            st = pb.c.state(nu)
            new = np.clip(nu - (nu * Ty + (st.f - nu) * Tw - target) / (Ty + (st.df - 1.0) * Tw), 0.5 * nu,
                          np.minimum(2.0 * nu, cap))
            done = np.max(np.abs(new - nu) / nu) < 1e-12
            nu = new
            if done:
                break
        return nu

    @staticmethod
    def pressure_correction(pb: _AnisoProblem, z_ext, top: int, nu, Tw):
        """dP = P_c - n (Z - 1) Tw on z_ext[:top + 1], P_c of the pairs on z_ext (returned too) ending at
        z_ext[top] with the local value there."""
        from .enskog_nonlocal import Pairs

        n = nu / pb.area
        P_local = n * (pb.c.state(nu).f / nu - 1.0) * Tw
        pairs = Pairs(z_ext, n, Tw, pb.sigma, pb.c.name)
        return pairs.pressure(top, at_top=float(P_local[top])) - P_local[: top + 1], pairs

    @staticmethod
    def relaxed_density(pb: _AnisoProblem, z_ext, top: int, nu, Tx, Ty, m_top: float):
        """The area fraction (on z_ext) of the nonlocal hydrostatic balance at the profile's temperatures:
        Pzz_local(nu) + dP[nu] = g m below the grid's end (the margin above it kept), m = m_top +
        int_z^z_top n with m_top the profile's mass above the end (m counted down from the floor instead
        would go negative in a dilute top in the first steps).

        This is the stiff part of the fixed point (a dense bed's layering: the local pressure responds to
        a density ripple a diameter long, the nonlocal one hardly), cheap without the collocation: the
        corrections of the relaxed density leave the collocation mostly the temperatures to change.
        Anderson on ln nu; returns None if it does not converge."""
        C = _AnisoNonlocalCorrection
        Tw = 0.25 * (Tx + 3.0 * Ty)
        dz = float(z_ext[1] - z_ext[0])
        margin = nu[top + 1:]

        def picard(u):  # the density the local equation of state gives with the corrections of exp(u)
            nu_full = np.concatenate([np.exp(u), margin])
            dP = C.pressure_correction(pb, z_ext, top, nu_full, Tw)[0]
            m = _mass_above(nu_full[: top + 1] / pb.area, dz, m_top)
            target = np.maximum(pb.area * (pb.g * m - dP), 1e-300)
            return np.log(C._local_nu(pb, target, Tx[: top + 1], Ty[: top + 1], nu_full[: top + 1]))

        try:
            u = nonlocal_fixed_point(lambda u: picard(u) - u, np.log(nu[: top + 1]), "hydro-aniso",
                                     NONLOCAL_RELAX_TOL, NONLOCAL_RELAX_MIXING, NONLOCAL_RELAX_ITER)
        except HydroError:
            return None
        return np.concatenate([np.exp(u), margin])

    @staticmethod
    def fields(pb: _AnisoProblem, samples, z, z_ext, scale: float, relax: bool):
        """The corrections of a profile (its samples) on the grid z, as the fixed point's vector
        (dP/scale, R - 1), and the x of the grid's heights they go with; with `relax` those of the
        profile's relaxed density (`relaxed_density`, if it converges) and its x = ln(m(0)/m)."""
        C = _AnisoNonlocalCorrection
        xs, zs, Y = samples
        Tx, Ty, nu = (np.exp(np.interp(z_ext, zs, Y[i])) for i in range(3))
        nu = np.minimum(nu, NU_CAP * pb.nu_lim)
        top = z.size - 1
        x_nodes = np.interp(z, zs, xs)
        m_top = pb.N * math.exp(-float(x_nodes[-1]))  # the profile's mass above the grid
        relaxed = C.relaxed_density(pb, z_ext, top, nu, Tx, Ty, m_top) if relax else None
        if relaxed is not None:
            nu = relaxed
            m = _mass_above(nu[: top + 1] / pb.area, float(z[1] - z[0]), m_top)
            x_nodes = np.log(m[0] / m)
        Tw, T = 0.25 * (Tx + 3.0 * Ty), 0.5 * (Tx + Ty)
        dP, pairs = C.pressure_correction(pb, z_ext, top, nu, Tw)
        R = pairs.at_temperature(T).dissipation_ratio()[: z.size]
        # taper to the local values over the last tenth of the grid, smoothly (no step, no kink at its top:
        # the rhs divides d dP/dx by the small mass m up there)
        u = np.clip((z[-1] - z) / (0.1 * z[-1]), 0.0, 1.0)
        taper = u * u * (3.0 - 2.0 * u)
        parts = [dP * taper / scale, (R - 1.0) * taper]
        if pb.grad:
            gx, gy = C.grad_correction(pb, z_ext, samples, nu, Tx, Ty)
            p_scale = pb.q_scale / pb.z_scale
            parts += [gx[: z.size] * taper / p_scale, gy[: z.size] * taper / p_scale]
        return np.concatenate(parts), x_nodes

    @staticmethod
    def grad_correction(pb: _AnisoProblem, z_ext, samples, nu, Tx, Ty):
        """Grad's heat-flux distribution in Enskog's collisions between heights minus the Gaussian
        (enskog_anisotropic.grad_production), from the profile's kinetic fluxes (the kinetic share of
        each component's Fourier flux), on z_ext."""
        from .enskog_anisotropic import AnisotropicPairs, grad_production
        from .transport import kinetic_fraction

        xs, zs, Y = samples
        share = kinetic_fraction(pb.coef, nu, pb.c.state(nu).g0)
        qx = np.interp(z_ext, zs, Y[3]) * pb.q_scale * share
        qy = np.interp(z_ext, zs, Y[4]) * pb.q_scale * share
        pairs = AnisotropicPairs(z_ext, nu / pb.area, Tx, Ty, pb.sigma, pb.c.name, pb.e)
        return grad_production(pairs, qx, qy, correction_only=True)

    @classmethod
    def of_vector(cls, z, v, scale: float, x_nodes, p_scale: float = 1.0) -> "_AnisoNonlocalCorrection":
        m = z.size
        grad = None if v.size == 2 * m else (v[2 * m: 3 * m] * p_scale, v[3 * m:] * p_scale)
        return cls(z, v[:m] * scale, 1.0 + v[m: 2 * m], x_nodes, grad)


def _mass_above(n, dz: float, m_top: float):
    """m(z) = m_top + int_z^z_top n dz' on a uniform grid (trapezoid)."""
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (n[1:] + n[:-1]) * dz)])
    return m_top + (cum[-1] - cum)


def _nonlocal_fixed_point(pb: _AnisoProblem, sol, collocate, rtol: float):
    """The profile solved with its own nonlocal corrections: an Anderson-accelerated fixed point on the
    correction fields (as model hydro's), from the local profile `sol`; each step re-collocates from the
    last profile, to a tolerance NONLOCAL_LOOSE times the last residual (at most NONLOCAL_LOOSE_MAX: the
    early steps need no fine mesh), rtol once that residual is below NONLOCAL_FINE_BELOW and at the end.
    Returns (profile, number of collocations)."""
    C = _AnisoNonlocalCorrection
    z, z_ext, x_max = C.grid(pb, sol)
    scale = pb.N * pb.g
    state = {"sol": sol, "samples": C.samples(pb, sol, x_max), "calls": 0, "tol": rtol, "residual": math.inf}
    v0, state["x_nodes"] = C.fields(pb, state["samples"], z, z_ext, scale, False)
    state["v"] = np.zeros_like(v0)
    p_scale = pb.q_scale / pb.z_scale

    def solve_with(v, tol, depth=0):
        """Collocate with corrections v from the last profile (state); where Newton fails (the first step
        changes the floor pressure by a third in a dense bed), reach v in halves from the last v."""
        pb.corr = C.of_vector(z, v, scale, state["x_nodes"], p_scale)
        try:
            new = collocate(state["sol"].x, state["sol"].y, NONLOCAL_STAGE, tol)
        except HydroError:
            if depth >= NONLOCAL_HALVINGS:
                raise
            solve_with(0.5 * (state["v"] + v), tol, depth + 1)
            solve_with(v, tol, depth + 1)
            return
        state.update(sol=new, samples=C.samples(pb, new, x_max), v=v, calls=state["calls"] + 1, tol=tol)

    def residual(v, relax):
        loose = min(max(rtol, NONLOCAL_LOOSE * state["residual"]), NONLOCAL_LOOSE_MAX)
        solve_with(v, rtol if state["residual"] < NONLOCAL_FINE_BELOW else loose)
        fields, state["x_nodes"] = C.fields(pb, state["samples"], z, z_ext, scale, relax)
        f = fields - v
        state["residual"] = float(np.max(np.abs(f)))
        return f

    # the last residual evaluated is the returned corrections': state["sol"] is their profile.  Two stages:
    # the profile's own corrections to NONLOCAL_RELAX_BELOW (relaxed, the layering at temperatures still
    # far off can be far from the one the collocation reaches), then those of its relaxed density
    # (a new fixed-point map: Anderson starts afresh)
    v = nonlocal_fixed_point(lambda v: residual(v, False), v0, "hydro-aniso",
                             NONLOCAL_RELAX_BELOW if NONLOCAL_RELAX else NONLOCAL_TOL_ANISO)
    if NONLOCAL_RELAX:
        v, state["x_nodes"] = C.fields(pb, state["samples"], z, z_ext, scale, True)
        v = nonlocal_fixed_point(lambda v: residual(v, True), v, "hydro-aniso", NONLOCAL_TOL_ANISO)
    if state["tol"] > rtol:  # (converged in a loose step: the profile to the model's tolerance)
        solve_with(v, rtol)
    return state["sol"], state["calls"]


@dataclass(frozen=True)
class HydroAnisoSolution(HydroSolution):
    """Steady state of model `hydro-aniso` (see HydroSolution for the shared fields).

    Tx, Ty: number-weighted mean component temperatures (T = (Tx + Ty)/2); Tx_floor, Ty_floor: at
    z = 0; qx_top, qy_top: residual component fluxes at the top (solver tolerance);
    pressure_term: <(Z - 1)(Tx + 3 Ty)/4> (the Enskog part of g h = <Ty> + pressure_term).
    """

    flux_law: str = "moment"  # the `flux` argument (not `flux`: that is HydroSolution.flux(z), the heat flux)
    heat_flux: str = "chapman-enskog"
    Tx: float = math.nan
    Ty: float = math.nan
    Tx_floor: float = math.nan
    Ty_floor: float = math.nan
    qx_top: float = math.nan
    pressure_term: float = math.nan
    model: str = "hydro-aniso"
    Tx_samples: np.ndarray = field(default=None, repr=False, compare=False)
    Ty_samples: np.ndarray = field(default=None, repr=False, compare=False)
    qx_samples: np.ndarray = field(default=None, repr=False, compare=False)

    def temperature_x(self, z):
        """Horizontal temperature Tx(z) (vectorised)."""
        return self._interp(z, self.Tx_samples, log=True)

    def temperature_y(self, z):
        """Vertical temperature Ty(z) (vectorised)."""
        return self._interp(z, self.Ty_samples, log=True)

    def flux_x(self, z):
        """Vertical flux of the horizontal energy n Tx/2 (vectorised); the vertical one is flux - flux_x."""
        return self._interp(z, self.qx_samples)


def _initial_guess(pb: _AnisoProblem, x, T0, S0):
    """Isothermal profile at the leading-order T0 with the bulk (Grad) anisotropy, q falling with m."""
    r = 2.0 * (1.0 - pb.e) / (7.0 - 3.0 * pb.e)  # Py = 3 Px: the local balance of Grad's 1/4 : 3/4 split
    Tx, Ty = T0 * (1.0 - r), T0 * (1.0 + r)
    m = pb.N * np.exp(-x)
    nu = np.array([_isotropic_nu(pb, pb.area * pb.g * mk / T0) for mk in m])
    z = np.concatenate([[0.0], np.cumsum(0.5 * (m[1:] / nu[1:] + m[:-1] / nu[:-1]) * np.diff(x))]) * pb.area
    return np.vstack([np.full_like(x, math.log(Tx)), np.full_like(x, math.log(Ty)), np.log(nu),
                      0.25 * (S0 / pb.q_scale) * (m / pb.N) * (1.0 - m / pb.N), 0.75 * (S0 / pb.q_scale) * (m / pb.N),
                      z / pb.z_scale])


def _hydro_profile_guess(pb: _AnisoProblem, kw: dict):
    """Initial guess from model hydro's isotropic profile, with q split 1:3 and the bulk anisotropy."""
    from .hydro import solve_hydro

    h = solve_hydro(**kw)
    r = 2.0 * (1.0 - pb.e) / (7.0 - 3.0 * pb.e)
    xs = np.log(pb.N / h.m_samples)

    def guess(x):
        lnT = np.interp(x, xs, np.log(h.T_samples))
        q = np.interp(x, xs, h.q_samples) / pb.q_scale
        return np.vstack([lnT + math.log(1.0 - r), lnT + math.log(1.0 + r), np.interp(x, xs, np.log(h.nu_samples)),
                          0.25 * q, 0.75 * q, np.interp(x, xs, h.z_samples) / pb.z_scale])

    return guess


def _extended_guess(sol, x_end, k, g_scaled):
    """A solution continued above its top sol.x[-1] to x_end: isothermal, no flux (initial guess)."""
    x0 = sol.x[-1]
    x = np.concatenate([sol.x, np.linspace(x0, x_end, 30 * k)[1:]])
    y = sol.sol(np.minimum(x, x0))
    above = x > x0
    y[3:5, above] = 0.0
    y[5, above] = y[5, ~above][-1] + (x[above] - x0) * np.exp(y[1, above]) / g_scaled
    return x, y


def _isotropic_nu(pb, target):
    from .hydro import _invert_f

    nu = _invert_f(pb.c, target, pb.nu_lim)
    return nu if math.isfinite(nu) else NU_CAP * pb.nu_lim


def solve_hydro_aniso(N, g, e, U0=None, *, sigma=1.0, drive="symmetric-sawtooth", closure="paper", U2=None,
                      source="auto", top="navier-stokes", transport="enskog", rtol=1e-5,
                      floor: str = "two-stream", floor_input: FloorInput | None = None, flux: str = "moment",
                      nodes: int = 120, heat_flux: str = "fourier", collisions: str = "local") -> HydroAnisoSolution:
    """Solve model `hydro-aniso` for one bed (module docstring; docs/theory.md).

    floor: "two-stream" (the default: the incoming and the outgoing stream at the floor, the weight
    carried by their contacts; floor_input.py), "kinetic" (the Maxwellian half-flux at Ty_floor with
    the contact value chi0 n0, all orders in U0/Ty^(1/2)) or "leading" (the paper's S0 with the local
    floor values, model `hydro`'s default), all seen by the vertical temperature; the asymmetric
    sawtooth's input is N g U0 in each.
    floor_input: None (the input `floor` and `source` select), or a
    callable floor_input(Ty_floor, n0, chi0) -> S, the energy input per unit width for the vertical
    temperature, number density and contact value at the floor.  rtol: tolerance of the collocation
    solver (scipy solve_bvp, 4th order; T, h, Cpp converge to ~1e-6 at the default 1e-5, and
    S = D and Pzz = g m hold to ~1e-5); nodes: its initial mesh.
    heat_flux: "fourier" (the default: no mu-term, the consistent Navier-Stokes order of a steady bed;
    module docstring) or "chapman-enskog" (q = -(Ty/T)(kappa T' + mu n')).
    The defaults (fourier, two-stream) are the pair closest to our simulations wherever the model holds
    (docs/validation.md, section 7).
    collisions: "local" (the default: every collision at one height) or "nonlocal" (Enskog's collisions
    between disks a diameter apart, enskog_nonlocal.py, as in model `hydro`: the vertical pressure gets
    dP(z) = P_c - n (Z-1)(Tx+3Ty)/4 and both productions the factor R(z), iterated to a fixed point;
    the floor's contact density is then n0 itself, so a floor input's chi0 argument is 1), or
    "nonlocal-grad" (the same, the velocities at each height Grad's heat-flux distribution instead of
    Gaussian; 0.7-1.4 s CPU per state, benchmarks/bench_hydro_aniso_nonlocal.py).
    """
    from scipy.integrate import solve_bvp

    from .solver import InfeasibleBedError, solve

    N = float(P.positive("N", N, "disks per unit width"))
    g = float(P.positive("g", g, "gravity; it confines the bed"))
    sigma = float(P.positive("sigma", sigma, "disk diameter"))
    if e is None:
        raise P.TheoryInputError("e (coefficient of restitution, in (0, 1)) is required for model 'hydro-aniso'")
    e = float(P.restitution(e))
    if e >= 1.0:
        raise P.TheoryInputError("e = 1 has no steady state in model 'hydro-aniso' (nothing dissipates);"
                                 " use e in (0, 1)")
    closure = P.closure_name(closure)
    top = P.choice("top", top, TOPS)
    transport = P.choice("transport", transport, ("enskog", "dilute"))
    rtol = float(P.positive("rtol", rtol, "collocation tolerance"))
    if isinstance(nodes, bool) or not isinstance(nodes, int) or nodes < 12:
        raise P.TheoryInputError(f"nodes (initial collocation mesh) must be an integer >= 12, got {nodes!r}")
    U0, U2 = P.mean_square_floor_velocity(U0, U2, drive)
    U0, U2 = float(U0), float(U2)
    src = P.source_name(source, drive)
    floor = P.choice("floor", floor, ANISO_FLOORS)
    if floor_input is None:
        if src == "rising-floor":
            floor_input = rising_floor_input(N, g, U0)
        elif floor == "two-stream":
            floor_input = two_stream_floor_input(N, g, drive, U0)
        elif floor == "kinetic":
            floor_input = kinetic_floor_input(U2, drive, U0)
        else:
            floor_input = leading_floor_input(U2)
        floor_name = src if src == "rising-floor" or floor == "leading" else floor
    elif callable(floor_input):
        floor_name = getattr(floor_input, "__name__", "")
        floor_name = floor_name if floor_name and not floor_name.startswith("<") else "custom"  # a lambda
    else:
        raise P.TheoryInputError(f"floor_input must be None or a callable (Ty, n0, chi0) -> S, got {floor_input!r}")

    flux = P.choice("flux", flux, FLUXES)
    heat_flux = P.choice("heat_flux", heat_flux, HEAT_FLUXES)
    collisions = P.choice("collisions", collisions, ANISO_COLLISIONS)
    nonlocal_collisions = collisions != "local"
    if nonlocal_collisions and get_closure(closure).ideal_gas_eos:
        raise P.TheoryInputError(f"collisions {collisions!r} needs a dense closure (paper, verlet-levesque, henderson):"
                                 " the ideal closure has no excluded area for collisions between heights to act on")
    # the steep (or unbounded) Navier-Stokes top is the mu-term's: Fourier's law has T' -> 0 where q -> 0
    top_warning = check_top(e, top, False, "hydro-aniso") if heat_flux == "chapman-enskog" else None
    pb = _AnisoProblem(N, g, e, sigma, closure, transport == "enskog", flux, heat_flux)
    pb.grad = collisions == "nonlocal-grad"
    try:
        lead = solve(N, g, e, U0, sigma=sigma, drive=drive, closure=closure, source=source)
    except InfeasibleBedError:
        lead = None
    guess = lead if lead is not None else solve(N, g, e, U0, sigma=sigma, drive=drive, model="dilute", source=source)
    T0, S0 = guess.T0, guess.S

    x_top = -math.log(M_TOP)
    if top == "knudsen" and 1.0 / (2.0 * SQRT2 * sigma) >= 0.5 * N:
        raise HydroError(f"top 'knudsen': half the bed (N sigma = {N * sigma:g}) or more is above the Knudsen point;"
                         " use top 'navier-stokes'")
    ag_N = pb.area * g * N

    def bc(ya, yb):
        Tx, Ty, nu = math.exp(ya[0]), math.exp(ya[1]), min(math.exp(ya[2]), NU_CAP * pb.nu_lim)
        n0 = nu / pb.area
        # (a Newton trial step may carry NaN or an underflowed Ty: no input there, the collocation judges it)
        physical = math.isfinite(nu) and math.isfinite(Ty) and Ty > 0.0
        S = floor_input(Ty, n0, _contact_value(pb, nu)) if physical else math.nan
        dP0 = float(pb.correction(0.0)[0])  # ~0: no partner below the floor (the contact theorem)
        return np.array([ya[3], ya[4] - S / S0, (pb.pressure(nu, Tx, Ty) + dP0) * pb.area / ag_N - 1.0, ya[5], yb[3],
                         yb[4]])

    pb.q_scale, pb.z_scale = S0, T0 / g

    def collocate(x, y, stage, tol=rtol):
        with np.errstate(all="ignore"):  # Newton's trial steps may leave the physical range; judged below
            try:
                out = solve_bvp(pb.rhs, bc, x, y, tol=tol, bc_tol=tol, max_nodes=50000)
            except ArithmeticError as err:  # a trial step overflowed (e.g. exp of a runaway ln T): no profile
                out = type("Failed", (), {"success": False, "message": f"{type(err).__name__} in a Newton step"})()
        if not out.success:
            why = (" the floor layer is too dense for Enskog's collisions between heights (as in the densest"
                   " central beds, U0 <= 0.43: docs/validation.md, section 7)"
                   if stage == NONLOCAL_STAGE else
                   f" the bed may be too cold/heavy for closure {closure!r} (as in model 'hydro'), or too rarefied")
            raise HydroError(f"model 'hydro-aniso': no steady profile found for N = {N:g}, g = {g:g}, e = {e:g},"
                             f" U0 = {U0:g} ({stage}: {out.message});{why}")
        return out

    # 1. the bed below the Knudsen point, from the leading order; 2. (Navier-Stokes top) continued to m_top.
    # If Newton fails: again on a 4x finer mesh, from model hydro's profile (thick beds, where the
    # leading order is far off), and up the rarefied top in smaller steps.
    x_K = math.log(N / min(0.5 * N, 1.0 / (2.0 * SQRT2 * sigma)))

    def attempt(k, guess):
        x = np.linspace(0.0, x_K, k * nodes // 3)
        sol = collocate(x, guess(x), "below the Knudsen point")
        if top == "navier-stokes":
            steps = (x_top,) if k == 1 else (x_K + 2.0, x_K + 6.0, x_K + 12.0, x_top)
            for x_end in steps:
                sol = collocate(*_extended_guess(sol, min(x_end, x_top), k, g * pb.z_scale), "the rarefied top")
        return sol

    try:
        sol = attempt(1, lambda x: _initial_guess(pb, x, T0, S0))
    except HydroError as first:
        try:
            hydro_guess = _hydro_profile_guess(pb, dict(N=N, g=g, e=e, U0=U0, sigma=sigma, drive=drive, closure=closure,
                                                        source=source, transport=transport))
        except (HydroError, ArithmeticError):  # no hydro profile either (or hydro.py fails on it)
            raise first from None
        sol = attempt(4, hydro_guess)
    iterations = 0
    if nonlocal_collisions:
        sol, iterations = _nonlocal_fixed_point(pb, sol, collocate, rtol)
    x_end = sol.x[-1]
    xs = np.union1d(np.linspace(0.0, x_end, 4001), np.linspace(0.0, min(1.0, x_end), 1001))  # the floor layer finer
    if nonlocal_collisions:  # the layers within a few diameters of the floor, also on the corrections'
        # grid (steps sigma/40 in z: the floor layer of a tall bed is a sliver of x, 1e-3 at h ~ 1200 sigma)
        xs = np.union1d(np.union1d(xs, np.linspace(0.0, min(3.0, x_end), 6001)), pb.corr.x_nodes)
    Y = sol.sol(xs)
    parts_x, parts_y = [xs], [Y]
    if top == "knudsen":  # isothermal above the cut, with the anisotropy frozen
        from scipy.integrate import solve_ivp

        pb.isothermal = True
        iso = solve_ivp(pb.rhs, (x_end, x_top), Y[:, -1], method="DOP853", rtol=1e-10, atol=1e-12, dense_output=True)
        pb.isothermal = False
        x2 = np.linspace(x_end, x_top, 1001)
        parts_x.append(x2[1:])
        parts_y.append(iso.sol(x2)[:, 1:])
    meta = dict(U0=U0, U2=U2, drive=drive, closure=closure, source=floor_name, floor=floor, top=top, flux=flux,
                heat_flux=heat_flux, collisions=collisions, nonlocal_iterations=iterations,
                top_warning=top_warning,
                T0_leading=math.nan if lead is None else lead.T0)
    return _solution(pb, np.concatenate(parts_x), np.concatenate(parts_y, axis=1), x_end, floor_input, meta)


def _contact_value(pb: _AnisoProblem, nu0) -> float:
    """The factor of n0 in the floor's contact density: chi0 with local collisions; 1 with nonlocal ones,
    whose n0 is the contact density itself (n0 Ty0 = N g at convergence)."""
    return 1.0 if pb.corr is not None else float(pb.c.state(nu0).g0)


def _solution(pb: _AnisoProblem, x, Y, x_end, floor_input, meta) -> HydroAnisoSolution:
    """Mean values, integrals and samples of a solved profile (x = ln(N/m) increasing; conduction up to
    x_end, isothermal above)."""
    from scipy.integrate import simpson

    N, g, e, sigma = pb.N, pb.g, pb.e, pb.sigma
    m = N * np.exp(-x)
    Tx, Ty, nu = np.exp(Y[0]), np.exp(Y[1]), np.exp(Y[2])
    qx, qy, z = Y[3] * pb.q_scale, Y[4] * pb.q_scale, Y[5] * pb.z_scale
    st = pb.c.state(nu)
    Tw = 0.25 * (Tx + 3.0 * Ty)
    T = 0.5 * (Tx + Ty)
    m_top = m[-1]

    def mass_mean(v):  # (1/N) int v dm over the whole column; isothermal above m_top
        return (simpson(v * m, x=x) + v[-1] * m_top) / N

    Tx_mean, Ty_mean = mass_mean(Tx), mass_mean(Ty)
    T_mean = 0.5 * (Tx_mean + Ty_mean)
    h = (simpson(z * m, x=x) + (z[-1] + Ty[-1] / g) * m_top) / N
    n = nu / pb.area
    dP, _, R, gx, gy = pb.correction(x)
    pressure_term = mass_mean((st.Z - 1.0) * Tw + dP / n)
    nu0 = float(nu[0])
    S = float(floor_input(float(Ty[0]), nu0 / pb.area, _contact_value(pb, nu0)))
    # the dissipation, integrated on the profile (dz = m dx / n): S - D checks the energy balance
    Px, Py = pb.production(Tx, Ty, n, st.g0)
    Px, Py = R * Px + gx, R * Py + gy  # (gx, gy: collisions "nonlocal-grad")
    conducting = x <= x_end  # (the Knudsen top dissipates nothing above its cut)
    D = float(simpson((-(Px + Py) * m / n)[conducting], x=x[conducting]))
    q = qx + qy
    i_min = int(np.argmin(T))
    h0 = float(rest_height(N, sigma))
    U0, U2 = meta["U0"], meta["U2"]
    eps = U0**2 / T_mean
    warns = validity_warnings(eps, nu0, None)
    r_max = float(np.max(np.abs((Ty - Tx) / (Tx + Ty))))
    if r_max > 0.4:
        warns.append(f"anisotropy (Ty - Tx)/(Tx + Ty) reaches {r_max:.3g}: beyond the Grad-order closure")
    if meta.get("top_warning"):
        warns.append(meta["top_warning"])
    if meta["collisions"] == "local" and nu0 > DENSE_FLOOR_NU:
        warns.append(f"nu0 = {nu0:.3g}: a dense floor layer, whose collisions the local terms overcount;"
                     " collisions='nonlocal' is closer to the simulations there (docs/validation.md, section 7)")
    return HydroAnisoSolution(
        N=N, g=g, e=e, U0=U0, U2=U2, sigma=sigma, drive=meta["drive"], closure=meta["closure"],
        source=meta["source"], floor=meta["floor"], top=meta["top"], flux_law=meta["flux"],
        heat_flux=meta["heat_flux"], T=float(T_mean), T_floor=float(T[0]),
        T_min=float(T[i_min]),
        z_T_min=float(z[i_min]), nu0=nu0, rho0=nu0 / pb.area, h=float(h), h0=h0, x=2.0 * (float(h) - h0) / sigma,
        S=S, D=D, q_top=float(q[-1]), Cpp=D / ((1.0 - e) * N**2 * sigma * g * math.sqrt(T_mean / 2.0)), epsilon=eps,
        T0_leading=meta["T0_leading"], knudsen_mass=1.0 / (2.0 * SQRT2 * sigma),
        warnings=tuple(warns), z_samples=z, nu_samples=nu, T_samples=T, q_samples=q, m_samples=m,
        Tx=float(Tx_mean), Ty=float(Ty_mean), Tx_floor=float(Tx[0]), Ty_floor=float(Ty[0]), qx_top=float(qx[-1]),
        pressure_term=float(pressure_term), collisions=meta["collisions"],
        nonlocal_iterations=meta["nonlocal_iterations"], Tx_samples=Tx, Ty_samples=Ty, qx_samples=qx,
    )
